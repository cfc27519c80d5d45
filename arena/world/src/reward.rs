//! SPEC §5: the lower-layer reward R_l, the confrontation reward r_env per h-step window, the
//! upper-layer reward R_u and the episode return Re., computed by the arena for each team from
//! the declared subgoals, identically for every strategy.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// The rewards of one team over one completed h-step window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowReward {
    /// Enemies eliminated minus allies lost in the window.
    pub r_env: f64,
    /// Σ of R_l over the window's steps.
    pub sum_rl: f64,
}

impl WindowReward {
    /// HRL's upper-layer reward (eq. 13): r_env + Σ R_l.
    pub fn r_u(&self) -> f64 {
        self.r_env + self.sum_rl
    }

    /// HRL/FB's upper-layer reward: r_env alone (no lower-layer feedback).
    pub fn r_u_without_feedback(&self) -> f64 {
        self.r_env
    }
}

/// One agent's lower-layer reward terms for a step.
///
/// `r_a` is −1 on a collision event; `r_b = −‖q − p(t)‖ / ‖q − p(t0)‖` with `t0` the start of
/// the window. The denominator is guarded (ours, docs/rules.md): it is at least `guard`
/// (the body radius), so an agent whose window started on its subgoal is not punished without
/// bound for declaring it.
pub fn agent_rl(
    collided: bool,
    subgoal: Vec2,
    pos: Vec2,
    window_start: Vec2,
    eps1: f64,
    guard: f32,
) -> f64 {
    let r_a = if collided { -1.0 } else { 0.0 };
    let num = subgoal.distance(pos) as f64;
    let den = (subgoal.distance(window_start).max(guard)) as f64;
    let r_b = -num / den;
    eps1 * r_a + (1.0 - eps1) * r_b
}

/// Accumulates one team's rewards over a match.
#[derive(Clone, Debug, Default)]
pub struct TeamReward {
    /// Per agent id: its position at the start of the current window.
    pub window_start: Vec<Vec2>,
    /// The running window.
    pub current: WindowReward,
    /// Completed windows, in order.
    pub windows: Vec<WindowReward>,
    /// R_l of the last step.
    pub last_rl: f64,
    /// Episode return so far: Σ r_env + Σ R_l.
    pub re: f64,
}

impl TeamReward {
    /// Adds one step's R_l and r_env (eliminations made minus losses).
    pub fn add_step(&mut self, rl: f64, r_env: f64) {
        self.last_rl = rl;
        self.current.sum_rl += rl;
        self.current.r_env += r_env;
        self.re += rl + r_env;
    }

    /// Closes the running window (at the end of every h-th step and at the end of the match).
    pub fn close_window(&mut self) {
        self.windows.push(std::mem::take(&mut self.current));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rl_terms() {
        let q = Vec2::new(10.0, 0.0);
        // Halfway there, no collision: r_b = -0.5, weighted by 1 - eps1.
        let r = agent_rl(false, q, Vec2::new(5.0, 0.0), Vec2::ZERO, 0.5, 0.3);
        assert!((r - (-0.25)).abs() < 1e-9);
        // Collision adds eps1 * -1.
        let r = agent_rl(true, q, Vec2::new(5.0, 0.0), Vec2::ZERO, 0.5, 0.3);
        assert!((r - (-0.75)).abs() < 1e-9);
        // Zero denominator is guarded.
        let r = agent_rl(false, q, q + Vec2::new(0.3, 0.0), q, 0.5, 0.3);
        assert!(r.is_finite() && (r - (-0.5)).abs() < 1e-6);
    }

    #[test]
    fn re_sums_windows() {
        let mut t = TeamReward::default();
        t.add_step(-0.5, 1.0);
        t.add_step(-0.25, 0.0);
        t.close_window();
        t.add_step(-1.0, -1.0);
        t.close_window();
        assert_eq!(t.windows.len(), 2);
        assert!((t.windows[0].r_u() - 0.25).abs() < 1e-12);
        assert_eq!(t.windows[0].r_u_without_feedback(), 1.0);
        let total: f64 = t.windows.iter().map(|w| w.r_u()).sum();
        assert!((t.re - total).abs() < 1e-12);
    }
}
