//! SPEC §2: first-order motion cut at contact with walls and obstacles, and collision events.

use parry2d::math::Pose;
use parry2d::query::{ShapeCastOptions, cast_shapes};
use parry2d::shape::{Ball, Cuboid};
use plugins_sdk::{Params, Rect};

use crate::math::{Vec2, to_sdk};

/// How far short of contact a cut move stops, m (keeps agents strictly outside obstacles
/// despite rounding).
pub const CONTACT_SKIN: f32 = 1e-3;

/// Result of moving one disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Move {
    /// New centre.
    pub pos: Vec2,
    /// Whether a wall or an obstacle cut the move (an agent–obstacle collision event).
    pub cut: bool,
}

/// Moves a disk of radius `r` from `p` by `d`, stopping at the first contact with the field's
/// walls or an obstacle. Agents do not block each other.
pub fn cut_move(p: Vec2, d: Vec2, r: f32, params: &Params, rects: &[Rect]) -> Move {
    let len = d.length();
    if len == 0.0 {
        return Move { pos: p, cut: false };
    }
    let mut t = 1.0f32;
    let mut cut = false;
    // Walls: the centre stays in [r, W − r] × [r, H − r].
    let (lo, hi) = (
        Vec2::splat(r),
        Vec2::new(params.field_width - r, params.field_height - r),
    );
    for axis in 0..2 {
        let (pa, da) = (p[axis], d[axis]);
        let bound = if da > 0.0 { hi[axis] } else { lo[axis] };
        if da != 0.0 {
            let ta = ((bound - pa) / da).max(0.0);
            if ta < t {
                t = ta;
                cut = true;
            }
        }
    }
    // Obstacles: shape cast of the ball against each rectangle near the path.
    let ball = Ball::new(r);
    let reach = r + len;
    for rect in rects {
        if rect.distance_to(to_sdk(p)) > reach {
            continue;
        }
        let half = Vec2::new(
            0.5 * (rect.max.x - rect.min.x),
            0.5 * (rect.max.y - rect.min.y),
        );
        let centre = Vec2::new(rect.min.x, rect.min.y) + half;
        let opts = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: 0.0,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        let hit = cast_shapes(
            &Pose::from_translation(p),
            d,
            &ball,
            &Pose::from_translation(centre),
            Vec2::ZERO,
            &Cuboid::new(half),
            opts,
        );
        if let Ok(Some(hit)) = hit {
            let toi = (hit.time_of_impact - CONTACT_SKIN / len).max(0.0);
            if toi < t {
                t = toi;
                cut = true;
            }
        }
    }
    Move {
        pos: p + d * t,
        cut,
    }
}

/// Whether an agent at `p` touches a covering circle: ‖p − c‖ < ρ2 + ρ3 for some circle of a
/// rectangle near `p` (SPEC §2 collision event).
pub fn touches_cover(p: Vec2, params: &Params, scenario: &super::Scenario) -> bool {
    let reach = params.body_radius + params.cover_radius;
    scenario
        .rects
        .iter()
        .zip(&scenario.circle_ranges)
        .any(|(rect, range)| {
            rect.distance_to(to_sdk(p)) < reach
                && scenario.circles[range.clone()].iter().any(|c| {
                    Vec2::new(c.center.x, c.center.y).distance_squared(p)
                        < (params.body_radius + c.radius).powi(2)
                })
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::Vec2f;

    fn wall_rect() -> Rect {
        Rect {
            min: Vec2f::new(10.0, 5.0),
            max: Vec2f::new(11.0, 15.0),
        }
    }

    #[test]
    fn free_move_is_exact() {
        let p = Params::default();
        let m = cut_move(
            Vec2::new(5.0, 5.0),
            Vec2::new(0.2, 0.0),
            0.3,
            &p,
            &[wall_rect()],
        );
        assert_eq!(
            m,
            Move {
                pos: Vec2::new(5.2, 5.0),
                cut: false
            }
        );
    }

    #[test]
    fn obstacle_cuts_the_move_at_contact() {
        let p = Params::default();
        let m = cut_move(
            Vec2::new(9.6, 10.0),
            Vec2::new(0.2, 0.0),
            0.3,
            &p,
            &[wall_rect()],
        );
        assert!(m.cut);
        assert!((m.pos.x - 9.7).abs() < 2.0 * CONTACT_SKIN, "{m:?}");
        assert!(m.pos.x <= 9.7);
    }

    #[test]
    fn walls_cut_the_move() {
        let p = Params::default();
        let m = cut_move(Vec2::new(0.35, 10.0), Vec2::new(-0.2, 0.0), 0.3, &p, &[]);
        assert!(m.cut);
        assert!((m.pos.x - 0.3).abs() < 1e-6);
        let m = cut_move(Vec2::new(15.0, 19.65), Vec2::new(0.1, 0.2), 0.3, &p, &[]);
        assert!(m.cut && (m.pos.y - 19.7).abs() < 1e-5 && m.pos.x < 15.1);
    }

    #[test]
    fn touching_agent_can_leave() {
        let p = Params::default();
        let at = cut_move(
            Vec2::new(9.6, 10.0),
            Vec2::new(0.2, 0.0),
            0.3,
            &p,
            &[wall_rect()],
        )
        .pos;
        let m = cut_move(at, Vec2::new(-0.2, 0.0), 0.3, &p, &[wall_rect()]);
        assert!(!m.cut);
        assert!((m.pos.x - (at.x - 0.2)).abs() < 1e-6);
    }
}
