//! The fixed-size per-agent observation shared by the learned strategies (paper eq. 5 and 10).
//!
//! One vector of [`OBS_DIM`] floats per agent, the same layout for every scale (V3–V20), so that
//! one policy with shared parameters runs for any N. Everything relative is expressed in the
//! agent's own frame: x along its heading ψ, y to its left (rotation by −ψ). Slots that hold no
//! neighbour are all zeros with their mask at 0; filled slots have mask 1 and are ordered
//! nearest first (ties by id).
//!
//! | offset | floats | what |
//! |---|---|---|
//! | 0 | 2 | own position, world frame, scaled to [−1, 1] over the field |
//! | 2 | 2 | cos ψ, sin ψ (own heading in the world frame, so walls can be located) |
//! | 4 | 2 | own velocity, own frame, / max speed |
//! | 6 | 3 | goal: offset in own frame / [`GOAL_SCALE`], distance / [`GOAL_SCALE`] (zeros if none) |
//! | 9 | 2 | living allies in view / [`K_ALLIES`], living enemies in the match / N |
//! | 11 | 7 × [`K_ALLIES`] | allies: mask, offset (2), relative velocity (2), cos and sin of its heading − ψ |
//! | 39 | 7 × [`K_ENEMIES`] | enemies: same fields as allies |
//! | 67 | 3 × [`M_OBSTACLES`] | covering circles in the window: mask, offset (2) |
//!
//! Offsets are divided by half the observation window (2.5 m by default), velocities by the
//! maximum speed, so every feature is of order one. The layout is versioned by
//! [`OBS_LAYOUT_VERSION`]; a saved model records the version it was trained with and loading
//! refuses a mismatch.

use plugins_sdk::{AgentView, MapInfo, Params, Vec2f};

/// Version of the observation layout below. Bump it on any change of order, scale or size.
pub const OBS_LAYOUT_VERSION: u32 = 1;
/// Ally slots.
pub const K_ALLIES: usize = 4;
/// Enemy slots.
pub const K_ENEMIES: usize = 4;
/// Obstacle-circle slots.
pub const M_OBSTACLES: usize = 6;
/// Floats per neighbour slot (allies and enemies).
pub const NEIGHBOUR_FEATURES: usize = 7;
/// Floats per obstacle slot.
pub const OBSTACLE_FEATURES: usize = 3;
/// Offset of the own-state block.
pub const OWN_OFFSET: usize = 0;
/// Offset of the goal block (3 floats).
pub const GOAL_OFFSET: usize = 6;
/// Offset of the count block (2 floats).
pub const COUNT_OFFSET: usize = 9;
/// Offset of the first ally slot.
pub const ALLY_OFFSET: usize = 11;
/// Offset of the first enemy slot.
pub const ENEMY_OFFSET: usize = ALLY_OFFSET + K_ALLIES * NEIGHBOUR_FEATURES;
/// Offset of the first obstacle slot.
pub const OBSTACLE_OFFSET: usize = ENEMY_OFFSET + K_ENEMIES * NEIGHBOUR_FEATURES;
/// Length of one observation vector.
pub const OBS_DIM: usize = OBSTACLE_OFFSET + M_OBSTACLES * OBSTACLE_FEATURES;
/// Goal offsets and distances are divided by this, m.
pub const GOAL_SCALE: f32 = 10.0;

/// Rotates a world-frame vector into the frame of an agent with heading `psi`
/// (x along the heading, y to its left).
#[inline]
pub fn to_local(v: Vec2f, psi: f32) -> Vec2f {
    let (s, c) = psi.sin_cos();
    Vec2f::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

/// Rotates an own-frame vector back into the world frame (inverse of [`to_local`]).
#[inline]
pub fn to_world(v: Vec2f, psi: f32) -> Vec2f {
    let (s, c) = psi.sin_cos();
    Vec2f::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Encodes agent views into fixed-size vectors; holds the few numbers of the scenario it needs.
#[derive(Clone, Debug)]
pub struct ObsEncoder {
    width: f32,
    height: f32,
    half_window: Vec2f,
    max_speed: f32,
    scale: f32,
    circles: Vec<Vec2f>,
}

impl ObsEncoder {
    /// An encoder for one match: the map (covering circles), parameters and scale N.
    pub fn new(map: &MapInfo, params: &Params, scale: u32) -> Self {
        Self {
            width: map.width,
            height: map.height,
            half_window: Vec2f::new(0.5 * params.window_length, 0.5 * params.window_width),
            max_speed: params.max_speed.max(1e-6),
            scale: scale.max(1) as f32,
            circles: map.circles.iter().map(|c| c.center).collect(),
        }
    }

    /// Writes the observation of `view` into `out` (length [`OBS_DIM`]). `goal` is the point the
    /// policy is asked to reach (the HRL subgoal), `None` for none; `enemies_alive` is the team
    /// view's count of living enemies.
    pub fn encode(
        &self,
        view: &AgentView,
        goal: Option<Vec2f>,
        enemies_alive: u32,
        out: &mut [f32],
    ) {
        assert_eq!(
            out.len(),
            OBS_DIM,
            "observation buffer must hold OBS_DIM floats"
        );
        out.fill(0.0);
        let me = view.me;
        let psi = me.heading;
        let p = me.pos;
        let mut o = OWN_OFFSET;
        out[o] = 2.0 * p.x / self.width - 1.0;
        out[o + 1] = 2.0 * p.y / self.height - 1.0;
        out[o + 2] = psi.cos();
        out[o + 3] = psi.sin();
        let v = to_local(me.vel, psi);
        out[o + 4] = v.x / self.max_speed;
        out[o + 5] = v.y / self.max_speed;
        if let Some(g) = goal {
            o = GOAL_OFFSET;
            let d = to_local(g - p, psi);
            out[o] = d.x / GOAL_SCALE;
            out[o + 1] = d.y / GOAL_SCALE;
            out[o + 2] = d.length() / GOAL_SCALE;
        }
        out[COUNT_OFFSET] = view.allies.len() as f32 / K_ALLIES as f32;
        out[COUNT_OFFSET + 1] = enemies_alive as f32 / self.scale;

        let allies = nearest(
            view.allies
                .iter()
                .map(|a| (a.state.id, a.state.pos, a.state.vel, a.state.heading)),
            p,
            K_ALLIES,
        );
        for (slot, n) in allies.iter().enumerate() {
            self.neighbour(
                me.pos,
                me.vel,
                psi,
                n,
                &mut out[ALLY_OFFSET + slot * NEIGHBOUR_FEATURES..],
            );
        }
        let enemies = nearest(
            view.enemies.iter().map(|e| (e.id, e.pos, e.vel, e.heading)),
            p,
            K_ENEMIES,
        );
        for (slot, n) in enemies.iter().enumerate() {
            self.neighbour(
                me.pos,
                me.vel,
                psi,
                n,
                &mut out[ENEMY_OFFSET + slot * NEIGHBOUR_FEATURES..],
            );
        }
        let circles = self.nearest_circles(p);
        for (slot, c) in circles.iter().enumerate() {
            let d = to_local(*c - p, psi);
            let s = &mut out[OBSTACLE_OFFSET + slot * OBSTACLE_FEATURES..];
            s[0] = 1.0;
            s[1] = d.x / self.half_window.x;
            s[2] = d.y / self.half_window.y;
        }
    }

    /// The ids of the allies in the ally slots of `view`'s observation, nearest first
    /// (the same order [`ObsEncoder::encode`] uses), at most [`K_ALLIES`].
    pub fn ally_slots(&self, view: &AgentView) -> Vec<u32> {
        nearest(
            view.allies
                .iter()
                .map(|a| (a.state.id, a.state.pos, a.state.vel, a.state.heading)),
            view.me.pos,
            K_ALLIES,
        )
        .iter()
        .map(|n| n.0)
        .collect()
    }

    /// The ids of the enemies in the enemy slots of `view`'s observation, nearest first (the
    /// same order [`ObsEncoder::encode`] uses), at most [`K_ENEMIES`].
    pub fn enemy_slots(&self, view: &AgentView) -> Vec<u32> {
        nearest(
            view.enemies.iter().map(|e| (e.id, e.pos, e.vel, e.heading)),
            view.me.pos,
            K_ENEMIES,
        )
        .iter()
        .map(|n| n.0)
        .collect()
    }

    fn neighbour(&self, pos: Vec2f, vel: Vec2f, psi: f32, n: &Neighbour, s: &mut [f32]) {
        let (_, q, w, h) = *n;
        let d = to_local(q - pos, psi);
        let dv = to_local(w - vel, psi);
        s[0] = 1.0;
        s[1] = d.x / self.half_window.x;
        s[2] = d.y / self.half_window.y;
        s[3] = dv.x / self.max_speed;
        s[4] = dv.y / self.max_speed;
        s[5] = (h - psi).cos();
        s[6] = (h - psi).sin();
    }

    /// Centres of the nearest covering circles inside the observation window, nearest first.
    fn nearest_circles(&self, p: Vec2f) -> Vec<Vec2f> {
        let mut best: Vec<(f32, usize)> = Vec::with_capacity(M_OBSTACLES + 1);
        for (i, c) in self.circles.iter().enumerate() {
            let d = *c - p;
            if d.x.abs() > self.half_window.x || d.y.abs() > self.half_window.y {
                continue;
            }
            let d2 = d.x * d.x + d.y * d.y;
            let at = best.partition_point(|&(e, j)| (e, j) < (d2, i));
            if at < M_OBSTACLES {
                best.insert(at, (d2, i));
                best.truncate(M_OBSTACLES);
            }
        }
        best.into_iter().map(|(_, i)| self.circles[i]).collect()
    }
}

/// (id, position, velocity, heading).
type Neighbour = (u32, Vec2f, Vec2f, f32);

/// The `k` nearest of `items` to `p`, nearest first, ties broken by id.
fn nearest(items: impl Iterator<Item = Neighbour>, p: Vec2f, k: usize) -> Vec<Neighbour> {
    let mut all: Vec<(f32, Neighbour)> = items
        .map(|n| {
            let d = n.1 - p;
            (d.x * d.x + d.y * d.y, n)
        })
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.0.cmp(&b.1.0)));
    all.truncate(k);
    all.into_iter().map(|(_, n)| n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, AllyInfo, Circle, EnemyInfo, RVec, Task};
    use std::f32::consts::FRAC_PI_2;

    fn state(id: u32, x: f32, y: f32, heading: f32) -> AgentState {
        AgentState {
            id,
            pos: Vec2f::new(x, y),
            vel: Vec2f::ZERO,
            heading,
        }
    }

    fn ally(id: u32, x: f32, y: f32) -> AllyInfo {
        AllyInfo {
            state: state(id, x, y, 0.0),
            task: Task::Search,
            subgoal: Vec2f::new(x, y),
        }
    }

    fn enemy(id: u32, x: f32, y: f32, heading: f32) -> EnemyInfo {
        EnemyInfo {
            id,
            pos: Vec2f::new(x, y),
            vel: Vec2f::new(1.0, 0.0),
            heading,
        }
    }

    fn map(circles: &[(f32, f32)]) -> MapInfo {
        MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: circles
                .iter()
                .map(|&(x, y)| Circle {
                    center: Vec2f::new(x, y),
                    radius: 0.3,
                    rect: 0,
                })
                .collect(),
        }
    }

    fn view(me: AgentState, allies: Vec<AllyInfo>, enemies: Vec<EnemyInfo>) -> AgentView {
        AgentView {
            me,
            task: Task::Search,
            subgoal: me.pos,
            allies: allies.into_iter().collect(),
            enemies: enemies.into_iter().collect(),
        }
    }

    fn encode(enc: &ObsEncoder, v: &AgentView, goal: Option<Vec2f>) -> Vec<f32> {
        let mut out = vec![f32::NAN; OBS_DIM];
        enc.encode(v, goal, 5, &mut out);
        out
    }

    #[test]
    fn layout_is_consistent() {
        assert_eq!(OBS_DIM, 85);
        assert_eq!(ENEMY_OFFSET, 39);
        assert_eq!(OBSTACLE_OFFSET, 67);
    }

    #[test]
    fn empty_scene_has_zero_masks() {
        let enc = ObsEncoder::new(&map(&[]), &Params::default(), 5);
        let o = encode(&enc, &view(state(0, 15.0, 10.0, 0.0), vec![], vec![]), None);
        assert!(o.iter().all(|x| x.is_finite()));
        // Centre of the field maps to (0, 0); heading 0 to (1, 0).
        assert_eq!(&o[0..4], &[0.0, 0.0, 1.0, 0.0]);
        for s in 0..K_ALLIES {
            assert_eq!(o[ALLY_OFFSET + s * NEIGHBOUR_FEATURES], 0.0);
        }
        for s in 0..K_ENEMIES {
            assert_eq!(o[ENEMY_OFFSET + s * NEIGHBOUR_FEATURES], 0.0);
        }
        assert!(o[OBSTACLE_OFFSET..].iter().all(|&x| x == 0.0));
        assert_eq!(o[COUNT_OFFSET + 1], 1.0);
    }

    #[test]
    fn neighbours_are_ordered_nearest_first_and_truncated() {
        let enc = ObsEncoder::new(&map(&[]), &Params::default(), 9);
        // Six allies at distances 2.0, 0.5, 1.5, 1.0, 2.2, 1.0 (the two at 1.0: ids 3 and 7).
        let allies = vec![
            ally(1, 12.0, 10.0),
            ally(2, 10.5, 10.0),
            ally(5, 11.5, 10.0),
            ally(7, 10.0, 11.0),
            ally(4, 12.2, 10.0),
            ally(3, 11.0, 10.0),
        ];
        let v = view(state(0, 10.0, 10.0, 0.0), allies, vec![]);
        let o = encode(&enc, &v, None);
        assert_eq!(enc.ally_slots(&v), vec![2, 3, 7, 5]);
        let xs: Vec<f32> = (0..K_ALLIES)
            .map(|s| o[ALLY_OFFSET + s * NEIGHBOUR_FEATURES + 1] * 2.5)
            .collect();
        assert!((xs[0] - 0.5).abs() < 1e-6 && (xs[1] - 1.0).abs() < 1e-6);
        assert!(xs[2].abs() < 1e-6, "id 7 sits straight above: x offset 0");
        assert!((xs[3] - 1.5).abs() < 1e-6);
        for s in 0..K_ALLIES {
            assert_eq!(o[ALLY_OFFSET + s * NEIGHBOUR_FEATURES], 1.0);
        }
        assert_eq!(o[COUNT_OFFSET], 6.0 / K_ALLIES as f32);
    }

    #[test]
    fn offsets_are_in_the_agents_frame() {
        let enc = ObsEncoder::new(&map(&[(10.0, 12.0)]), &Params::default(), 5);
        // Facing +y: an enemy 1 m to the north is straight ahead (+x local), a circle 2 m north too;
        // an ally 1 m to the east is on the right (−y local).
        let me = state(0, 10.0, 10.0, FRAC_PI_2);
        let v = view(
            me,
            vec![ally(1, 11.0, 10.0)],
            vec![enemy(0, 10.0, 11.0, -FRAC_PI_2)],
        );
        let o = encode(&enc, &v, Some(Vec2f::new(10.0, 15.0)));
        let e = &o[ENEMY_OFFSET..ENEMY_OFFSET + NEIGHBOUR_FEATURES];
        assert_eq!(e[0], 1.0);
        assert!((e[1] - 1.0 / 2.5).abs() < 1e-6 && e[2].abs() < 1e-6);
        // Enemy faces me: relative heading π.
        assert!((e[5] + 1.0).abs() < 1e-6 && e[6].abs() < 1e-5);
        // Its velocity (1, 0) world is (0, −1) in my frame.
        assert!(e[3].abs() < 1e-6 && (e[4] + 0.5).abs() < 1e-6);
        let a = &o[ALLY_OFFSET..ALLY_OFFSET + NEIGHBOUR_FEATURES];
        assert!(a[1].abs() < 1e-6 && (a[2] + 1.0 / 2.5).abs() < 1e-6);
        let c = &o[OBSTACLE_OFFSET..OBSTACLE_OFFSET + OBSTACLE_FEATURES];
        assert_eq!(c[0], 1.0);
        assert!((c[1] - 2.0 / 2.5).abs() < 1e-6 && c[2].abs() < 1e-6);
        // Goal 5 m ahead.
        assert!((o[GOAL_OFFSET] - 0.5).abs() < 1e-6 && o[GOAL_OFFSET + 1].abs() < 1e-6);
        assert!((o[GOAL_OFFSET + 2] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn circles_outside_the_window_are_masked() {
        // Window half extents 2.5 m: (13, 10) is outside, (12, 12) inside, (12.4, 10) inside.
        let enc = ObsEncoder::new(
            &map(&[(13.0, 10.0), (12.0, 12.0), (12.4, 10.0)]),
            &Params::default(),
            5,
        );
        let o = encode(&enc, &view(state(0, 10.0, 10.0, 0.0), vec![], vec![]), None);
        let slot = |s: usize| &o[OBSTACLE_OFFSET + s * OBSTACLE_FEATURES..][..OBSTACLE_FEATURES];
        assert_eq!(slot(0)[0], 1.0);
        assert!(
            (slot(0)[1] * 2.5 - 2.4).abs() < 1e-5,
            "nearest first: (12.4, 10)"
        );
        assert_eq!(slot(1)[0], 1.0);
        assert!((slot(1)[2] * 2.5 - 2.0).abs() < 1e-5);
        assert_eq!(slot(2), &[0.0, 0.0, 0.0]);
    }

    #[test]
    fn frames_round_trip() {
        let v = Vec2f::new(0.3, -1.7);
        for psi in [-3.0f32, -1.0, 0.0, 0.5, 2.9] {
            let w = to_world(to_local(v, psi), psi);
            assert!((w.x - v.x).abs() < 1e-5 && (w.y - v.y).abs() < 1e-5);
        }
    }

    #[test]
    fn same_layout_for_every_scale() {
        let me = state(0, 5.0, 5.0, 0.3);
        for n in [3u32, 9, 20] {
            let enc = ObsEncoder::new(&map(&[(6.0, 5.0)]), &Params::default(), n);
            let allies: Vec<AllyInfo> =
                (1..n).map(|i| ally(i, 5.0 + 0.1 * i as f32, 6.0)).collect();
            let o = encode(&enc, &view(me, allies, vec![]), None);
            assert_eq!(o.len(), OBS_DIM);
            let filled = (0..K_ALLIES)
                .filter(|s| o[ALLY_OFFSET + s * NEIGHBOUR_FEATURES] == 1.0)
                .count();
            assert_eq!(filled, (n as usize - 1).min(K_ALLIES));
        }
    }
}
