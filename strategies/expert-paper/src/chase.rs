//! The chase-or-escape test of the authors' rule agent (All_fun.py, `IIFDS.assign`, with
//! `IIFDS.cos_cal`): an agent chases the nearest visible enemy when
//! `cos(v_i, p_e − p_i) ≥ cos(v_e, p_i − p_e)`, strictly, with no tolerance; otherwise it escapes.

use glam::Vec2;
use toolkit::geometry::unit;

/// Below this speed, m/s, a body's direction of motion is its heading (see [`Body::direction`]).
pub const STILL_SPEED: f32 = 1e-6;

/// What the chase test needs of one body (ours or an enemy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Position, m.
    pub pos: Vec2,
    /// Velocity, m/s.
    pub vel: Vec2,
    /// Heading, rad.
    pub heading: f32,
}

impl Body {
    /// The direction the test uses: the velocity, or the unit heading when the body stands
    /// (speed below [`STILL_SPEED`]: on the first step, or after a move cut by an obstacle).
    /// The authors' bodies never stand (always full speed), and `cos_cal` of a zero velocity
    /// would be NaN there (a failed `≥`, so an escape); ours can, so the heading stands in.
    pub fn direction(&self) -> Vec2 {
        if self.vel.length() < STILL_SPEED {
            unit(self.heading)
        } else {
            self.vel
        }
    }
}

/// The cosine of the angle between `a` and `b` (All_fun.py, `IIFDS.cos_cal`). Where either is
/// (nearly) zero there is no angle: 1 when `b` is zero (the target stands on me, as the
/// toolkit's `advantage` counts it), 0 when `a` is.
pub fn cos_between(a: Vec2, b: Vec2) -> f32 {
    let (la, lb) = (a.length(), b.length());
    if lb <= 1e-6 {
        1.0
    } else if la <= 1e-6 {
        0.0
    } else {
        a.dot(b) / (la * lb)
    }
}

/// The per-agent test: whether `me` chases `enemy` (`cos(v_i, p_e − p_i) ≥ cos(v_e, p_i − p_e)`).
pub fn chases(me: &Body, enemy: &Body) -> bool {
    cos_between(me.direction(), enemy.pos - me.pos)
        >= cos_between(enemy.direction(), me.pos - enemy.pos)
}

/// The team-averaged ("mean-field") test of the authors' blue side: the mean position and
/// velocity of `allies` (the agent itself included) against the mean position and velocity of
/// the `enemies` the agent sees. Each body's velocity is its [`Body::direction`] (velocity, or
/// unit heading when it stands). `None` without enemies or allies.
pub fn mean_field_chases(allies: &[Body], enemies: &[Body]) -> Option<bool> {
    let mean = |bs: &[Body]| -> Option<Body> {
        if bs.is_empty() {
            return None;
        }
        let n = bs.len() as f32;
        let pos = bs.iter().map(|b| b.pos).sum::<Vec2>() / n;
        let vel = bs.iter().map(|b| b.direction()).sum::<Vec2>() / n;
        Some(Body {
            pos,
            vel,
            heading: 0.0,
        })
    };
    let (us, them) = (mean(allies)?, mean(enemies)?);
    // Averaged directions may cancel out; `cos_between` then gives 0 (no `heading` fallback).
    Some(cos_between(us.vel, them.pos - us.pos) >= cos_between(them.vel, us.pos - them.pos))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    fn body(x: f32, y: f32, vx: f32, vy: f32, heading: f32) -> Body {
        Body {
            pos: Vec2::new(x, y),
            vel: Vec2::new(vx, vy),
            heading,
        }
    }

    #[test]
    fn chase_when_my_angle_is_at_least_as_good() {
        // I move toward it, it moves away: chase.
        assert!(chases(
            &body(0.0, 0.0, 2.0, 0.0, 0.0),
            &body(2.0, 0.0, 2.0, 0.0, 0.0)
        ));
        // It moves toward me, I move away: escape.
        assert!(!chases(
            &body(0.0, 0.0, -2.0, 0.0, PI),
            &body(2.0, 0.0, -2.0, 0.0, PI)
        ));
        // Head-on: equal cosines, and `≥` chases (no tolerance either way).
        assert!(chases(
            &body(0.0, 0.0, 2.0, 0.0, 0.0),
            &body(2.0, 0.0, -2.0, 0.0, PI)
        ));
        // A hair worse than the enemy: escape (no tolerance).
        let me = body(0.0, 0.0, 2.0, 0.01, 0.0);
        let e = body(2.0, 0.0, -2.0, 0.0, PI);
        assert!(!chases(&me, &e));
    }

    #[test]
    fn a_standing_body_uses_its_heading() {
        // I stand facing it; it moves across: my cos 1 against its 0.
        let me = body(0.0, 0.0, 0.0, 0.0, 0.0);
        let e = body(2.0, 0.0, 0.0, 2.0, FRAC_PI_2);
        assert!(chases(&me, &e));
        // I stand facing away; it stands facing me: escape.
        let me = body(0.0, 0.0, 0.0, 0.0, PI);
        let e = body(2.0, 0.0, 0.0, 0.0, PI);
        assert!(!chases(&me, &e));
    }

    #[test]
    fn the_mean_field_test_averages_both_sides() {
        // Agent 0 alone would escape (it moves away from the enemy, which moves across), but the
        // team on average moves at the enemy: the team chases.
        let us = [
            body(0.0, 0.0, -2.0, 0.0, PI),
            body(-1.0, 1.0, 2.0, 0.0, 0.0),
            body(-1.0, -1.0, 2.0, 0.0, 0.0),
        ];
        let them = [body(2.0, 0.0, 0.0, 2.0, FRAC_PI_2)];
        assert!(!chases(&us[0], &them[0]));
        assert_eq!(mean_field_chases(&us, &them), Some(true));
        let away = [body(0.0, 0.0, -2.0, 0.0, PI)];
        let coming = [body(2.0, 0.0, -2.0, 0.0, PI)];
        assert_eq!(mean_field_chases(&away, &coming), Some(false));
        assert_eq!(mean_field_chases(&us, &[]), None);
    }
}
