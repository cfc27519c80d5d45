//! A one-step model of what an enemy will do, and who it can hit.
//!
//! The model: an enemy that has been seen to move or turn aims at the nearest of our agents
//! (as naive and rule-based chasers do) and steps toward it at full speed unless the arena would
//! cut that move; one that never moved or turned stays where it is, facing where it faces. After
//! the moves, it fires at the nearest of us inside its sector and in sight (SPEC §4), so an agent
//! is exposed only when no ally is nearer to it inside that sector.

use glam::Vec2;
use plugins_sdk::{EnemyInfo, Params};

use crate::geometry::{heading_of, in_sector, line_of_sight, to_glam, unit};
use crate::planner::Planner;

/// Angular safety margin on the enemy's sector half-angle, rad.
pub const SECTOR_MARGIN: f32 = 0.08;
/// Safety margin on the enemy's attack radius, m.
pub const RANGE_MARGIN: f32 = 0.04;

/// Where an enemy will be and face after its next move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnemyModel {
    /// Enemy id.
    pub id: u32,
    /// Its position now.
    pub pos: Vec2,
    /// Its predicted position after the move.
    pub next: Vec2,
    /// Its predicted heading.
    pub heading: f32,
    /// Whether it has ever moved or turned (a chaser, modelled as aiming at our nearest).
    pub active: bool,
}

impl EnemyModel {
    /// Predicts a tracked enemy (its last known state) against our `team`, as [`Self::predict`].
    pub fn from_track(
        t: &crate::predict::Track,
        team: &[Vec2],
        planner: &Planner,
        params: &Params,
    ) -> EnemyModel {
        let e = EnemyInfo {
            id: t.id,
            pos: crate::geometry::to_sdk(t.pos),
            vel: crate::geometry::to_sdk(t.vel),
            heading: t.heading,
        };
        EnemyModel::predict(&e, t.active, team, planner, params)
    }

    /// Predicts enemy `e` against our `team` (current positions); `active` says whether it has
    /// ever moved or turned.
    pub fn predict(
        e: &EnemyInfo,
        active: bool,
        team: &[Vec2],
        planner: &Planner,
        params: &Params,
    ) -> EnemyModel {
        let pos = to_glam(e.pos);
        if !active {
            return EnemyModel {
                id: e.id,
                pos,
                next: pos,
                heading: e.heading,
                active,
            };
        }
        let aim = team
            .iter()
            .copied()
            .min_by(|a, b| a.distance_squared(pos).total_cmp(&b.distance_squared(pos)));
        let Some(aim) = aim else {
            return EnemyModel {
                id: e.id,
                pos,
                next: pos,
                heading: e.heading,
                active,
            };
        };
        let heading = heading_of(aim - pos, e.heading);
        let step = (params.max_speed * params.dt).min(pos.distance(aim));
        let next = pos + unit(heading) * step;
        EnemyModel {
            id: e.id,
            pos,
            // The arena cuts a move at the first contact (no sliding): an enemy pressed on an
            // obstacle stays, one short of it still closes the gap.
            next: planner.cut_move(pos, next),
            heading,
            active,
        }
    }

    /// Whether an agent at `p` is inside this enemy's predicted sector (with the safety margins)
    /// and in sight.
    pub fn covers(&self, p: Vec2, params: &Params, planner: &Planner) -> bool {
        in_sector(
            self.next,
            self.heading,
            p,
            params.attack_radius + RANGE_MARGIN,
            0.5 * params.attack_angle + SECTOR_MARGIN,
        ) && line_of_sight(self.next, p, planner.rects())
    }

    /// Whether an agent at `p` would be the one this enemy shoots: it covers `p` and covers no
    /// ally of `others` nearer to it.
    pub fn threatens(&self, p: Vec2, others: &[Vec2], params: &Params, planner: &Planner) -> bool {
        if !self.covers(p, params, planner) {
            return false;
        }
        let d2 = p.distance_squared(self.next);
        !others
            .iter()
            .any(|o| o.distance_squared(self.next) < d2 && self.covers(*o, params, planner))
    }

    /// Whether an agent ending this step at `p` is trapped by this (active) enemy on the next
    /// step: it will then be the nearest of us to the enemy (no agent of `others` nearer), so the
    /// enemy turns onto it and steps toward it (or stays, if this step's move was blocked), and
    /// from where it stands it can neither back out of range in one step nor step sideways out
    /// of the sector ([`dodge_distance`]). Such an agent takes the enemy's next shot unless the
    /// enemy dies first.
    pub fn traps(&self, p: Vec2, others: &[Vec2], params: &Params, planner: &Planner) -> bool {
        if !self.active {
            return false;
        }
        let step = params.max_speed * params.dt;
        let blocked = self.next.distance_squared(self.pos) < 1e-4;
        let its_step = if blocked { 0.0 } else { step };
        let d2 = p.distance_squared(self.next);
        let far = params.attack_radius + RANGE_MARGIN + its_step - step;
        let near = if blocked {
            step / (0.5 * params.attack_angle + SECTOR_MARGIN).sin()
        } else {
            dodge_distance(params)
        } - RANGE_MARGIN;
        if d2 > far * far || d2 < near * near {
            return false;
        }
        line_of_sight(self.next, p, planner.rects())
            && !others.iter().any(|o| o.distance_squared(self.next) < d2)
    }

    /// Whether an agent at `p` facing `heading` can hit this enemy at its predicted position
    /// (with the range margin taken inward).
    pub fn hittable_from(&self, p: Vec2, heading: f32, params: &Params, planner: &Planner) -> bool {
        in_sector(
            p,
            heading,
            self.next,
            params.attack_radius - RANGE_MARGIN,
            0.5 * params.attack_angle - 0.02,
        ) && line_of_sight(p, self.next, planner.rects())
    }
}

/// Distance from a chasing enemy below which its target can still leave its sector in one step:
/// after the enemy's step of v_max·δt toward it, a sideways step of the same length clears the
/// sector's edge (half-angle θ1/2 plus [`SECTOR_MARGIN`]), m.
pub fn dodge_distance(params: &Params) -> f32 {
    let step = params.max_speed * params.dt;
    step + step / (0.5 * params.attack_angle + SECTOR_MARGIN).sin()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{MapInfo, RVec, Vec2f};

    fn planner() -> Planner {
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        };
        Planner::new(&map, &Params::default())
    }

    fn enemy(x: f32, y: f32, heading: f32) -> EnemyInfo {
        EnemyInfo {
            id: 3,
            pos: Vec2f::new(x, y),
            vel: Vec2f::ZERO,
            heading,
        }
    }

    #[test]
    fn active_enemy_steps_toward_our_nearest() {
        let (p, params) = (planner(), Params::default());
        let team = [Vec2::new(10.0, 10.0), Vec2::new(14.0, 10.0)];
        let m = EnemyModel::predict(&enemy(12.0, 12.0, 0.0), true, &team, &p, &params);
        // Both at the same distance: the first listed wins ties.
        assert!(
            (m.next
                - (Vec2::new(12.0, 12.0) + (team[0] - Vec2::new(12.0, 12.0)).normalize() * 0.2))
                .length()
                < 1e-5
        );
        let m = EnemyModel::predict(&enemy(13.0, 10.5, 0.0), true, &team, &p, &params);
        assert!(m.next.distance(team[1]) < Vec2::new(13.0, 10.5).distance(team[1]));
        let idle = EnemyModel::predict(&enemy(13.0, 10.5, 1.0), false, &team, &p, &params);
        assert_eq!((idle.next, idle.heading), (Vec2::new(13.0, 10.5), 1.0));
    }

    #[test]
    fn only_the_nearest_inside_the_sector_is_threatened() {
        let (p, params) = (planner(), Params::default());
        let m = EnemyModel {
            id: 0,
            pos: Vec2::new(10.0, 10.0),
            next: Vec2::new(10.0, 10.0),
            heading: 0.0,
            active: true,
        };
        let front = Vec2::new(10.6, 10.0);
        let behind_it = Vec2::new(10.9, 10.1);
        assert!(m.threatens(front, &[behind_it], &params, &p));
        assert!(!m.threatens(behind_it, &[front], &params, &p));
        // Outside the sector (at 90°) nobody is threatened, even alone.
        assert!(!m.threatens(Vec2::new(10.0, 10.7), &[], &params, &p));
        // Out of range.
        assert!(!m.threatens(Vec2::new(11.1, 10.0), &[], &params, &p));
        // Hittable from the side, facing it.
        assert!(m.hittable_from(
            Vec2::new(10.0, 10.7),
            -std::f32::consts::FRAC_PI_2,
            &params,
            &p
        ));
        assert!(!m.hittable_from(Vec2::new(10.0, 10.7), 0.0, &params, &p));
    }

    #[test]
    fn the_nearest_in_the_middle_band_is_trapped() {
        let (p, params) = (planner(), Params::default());
        let m = EnemyModel {
            id: 0,
            pos: Vec2::new(9.8, 10.0),
            next: Vec2::new(10.0, 10.0),
            heading: 0.0,
            active: true,
        };
        let dodge = dodge_distance(&params);
        assert!(dodge > 0.4 && dodge < 0.5, "{dodge}");
        // 0.8 m away (any side): trapped, unless an ally is nearer to it.
        assert!(m.traps(Vec2::new(10.0, 10.8), &[], &params, &p));
        assert!(!m.traps(Vec2::new(10.0, 10.8), &[Vec2::new(10.5, 10.0)], &params, &p));
        // Beyond its range (it can back off) or right on it (it can step aside): not trapped.
        assert!(!m.traps(Vec2::new(11.1, 10.0), &[], &params, &p));
        assert!(!m.traps(Vec2::new(10.3, 10.0), &[], &params, &p));
        // One whose move is blocked stays: 0.9 m away I can back out of its range.
        let stuck = EnemyModel { next: m.pos, ..m };
        assert!(!stuck.traps(Vec2::new(9.8, 10.9), &[], &params, &p));
        assert!(stuck.traps(Vec2::new(9.8, 10.6), &[], &params, &p));
        // A standing enemy does not chase.
        let idle = EnemyModel { active: false, ..m };
        assert!(!idle.traps(Vec2::new(10.0, 10.8), &[], &params, &p));
    }
}
