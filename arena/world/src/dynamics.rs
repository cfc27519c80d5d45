//! SPEC §2: first-order motion cut at contact with walls and obstacles, and collision events.

use parry2d::bounding_volume::Aabb;
use parry2d::query::{Ray, RayCast};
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
    // Obstacles: cast of the disk against each rectangle near the path.
    let reach = r + len;
    for rect in rects {
        if rect.distance_squared_to(to_sdk(p)) > reach * reach {
            continue;
        }
        if let Some(hit) = disk_cast_rect(p, d, r, rect) {
            let toi = (hit - CONTACT_SKIN / len).max(0.0);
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

/// Time of impact in [0, 1] of a disk of radius `r` moving from `p` by `d` against a rectangle,
/// or `None` if it does not touch it during the move.
///
/// The disk touches the rectangle exactly when its centre enters the rectangle grown by `r`
/// (a rounded rectangle): the union of two cross boxes, cast with parry2d's AABB ray cast, and
/// four corner circles, solved in closed form. A disk already overlapping the rectangle is
/// stopped at once if it moves toward it and free if it moves away. (This replaced a generic
/// GJK shape cast that cost ~0.5 µs per call; the unit tests check both agree.)
pub fn disk_cast_rect(p: Vec2, d: Vec2, r: f32, rect: &Rect) -> Option<f32> {
    let (lo, hi) = (
        Vec2::new(rect.min.x, rect.min.y),
        Vec2::new(rect.max.x, rect.max.y),
    );
    let closest = p.clamp(lo, hi);
    let off = p - closest;
    if off.length_squared() < r * r {
        return (off.dot(d) < 0.0 || off == Vec2::ZERO).then_some(0.0);
    }
    let ray = Ray::new(p, d);
    let boxes = [
        Aabb::new(Vec2::new(lo.x - r, lo.y), Vec2::new(hi.x + r, hi.y)),
        Aabb::new(Vec2::new(lo.x, lo.y - r), Vec2::new(hi.x, hi.y + r)),
    ];
    let mut best: Option<f32> = None;
    let mut keep = |t: f32| {
        if best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    for b in &boxes {
        if let Some(t) = b.cast_local_ray(&ray, 1.0, true) {
            keep(t);
        }
    }
    let a = d.length_squared();
    for c in [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)] {
        let m = p - c;
        let b = m.dot(d);
        let cc = m.length_squared() - r * r;
        let disc = b * b - a * cc;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            if (0.0..=1.0).contains(&t) {
                keep(t);
            }
        }
    }
    best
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
            rect.distance_squared_to(to_sdk(p)) < reach * reach
                && scenario.circles[range.clone()].iter().any(|c| {
                    Vec2::new(c.center.x, c.center.y).distance_squared(p)
                        < (params.body_radius + c.radius).powi(2)
                })
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d::math::Pose;
    use parry2d::query::{ShapeCastOptions, cast_shapes};
    use parry2d::shape::{Ball, Cuboid};
    use proptest::prelude::*;

    /// parry2d's generic shape cast of a ball against a cuboid: the reference for `disk_cast_rect`.
    fn parry_cast(p: Vec2, d: Vec2, r: f32, rect: &Rect) -> Option<f32> {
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
        cast_shapes(
            &Pose::from_translation(p),
            d,
            &Ball::new(r),
            &Pose::from_translation(centre),
            Vec2::ZERO,
            &Cuboid::new(half),
            opts,
        )
        .ok()
        .flatten()
        .map(|h| h.time_of_impact)
    }

    /// The first fraction of the move `d` from `p` at which a disk of radius `r` touches `rect`,
    /// in f64: a scan of 4096 steps, then bisection (exact to rounding unless the contact is a
    /// graze shorter than a scan step).
    fn exact_cast(p: Vec2, d: Vec2, r: f64, rect: &Rect) -> Option<f64> {
        let dist = |t: f64| {
            let x = f64::from(p.x) + f64::from(d.x) * t;
            let y = f64::from(p.y) + f64::from(d.y) * t;
            let cx = x.clamp(f64::from(rect.min.x), f64::from(rect.max.x));
            let cy = y.clamp(f64::from(rect.min.y), f64::from(rect.max.y));
            (x - cx).hypot(y - cy)
        };
        const STEPS: u32 = 4096;
        let first = (0..=STEPS).find(|&i| dist(f64::from(i) / f64::from(STEPS)) <= r)?;
        if first == 0 {
            return Some(0.0);
        }
        let (mut lo, mut hi) = (
            f64::from(first - 1) / f64::from(STEPS),
            f64::from(first) / f64::from(STEPS),
        );
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if dist(mid) <= r {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    #[test]
    fn closed_form_cast_is_exact_where_parry_is_off_by_a_millimetre() {
        // A case proptest found: parry's toi is 0.73315, the exact first contact 0.733781.
        let rect = Rect {
            min: Vec2f::new(9.0, 9.0),
            max: Vec2f::new(9.0 + 2.979_653_1, 9.0 + 1.868_905_4),
        };
        let p = Vec2::new(8.509_086, 11.528_341);
        let d = Vec2::new((-0.258_127_54f32).cos(), (-0.258_127_54f32).sin()) * 1.918_907_9;
        let ours = disk_cast_rect(p, d, 0.3, &rect).expect("contact");
        let exact = exact_cast(p, d, 0.3, &rect).expect("contact");
        assert!(
            (f64::from(ours) - exact).abs() < 1e-5,
            "ours {ours}, exact {exact}"
        );
    }

    proptest! {
        #[test]
        fn closed_form_cast_agrees_with_parry(
            px in 5.0f32..15.0, py in 5.0f32..15.0, ang in -3.2f32..3.2, len in 0.01f32..3.0,
            w in 1.0f32..3.0, h in 1.0f32..3.0,
        ) {
            let rect = Rect { min: Vec2f::new(9.0, 9.0), max: Vec2f::new(9.0 + w, 9.0 + h) };
            let p = Vec2::new(px, py);
            // Start outside the grown rectangle (the arena never starts a move overlapping).
            prop_assume!(rect.distance_to(Vec2f::new(px, py)) > 0.3 + 1e-3);
            let d = Vec2::new(ang.cos(), ang.sin()) * len;
            let ours = disk_cast_rect(p, d, 0.3, &rect);
            let reference = parry_cast(p, d, 0.3, &rect);
            match (ours, reference) {
                // parry's cast is iterative and can be off by about a millimetre near a corner:
                // where it disagrees, ours must match the exact (f64) first contact instead.
                (Some(a), Some(b)) => prop_assert!(
                    (a - b).abs() * len < 1e-3
                        || exact_cast(p, d, 0.3, &rect)
                            .is_some_and(|e| (f64::from(a) - e).abs() * f64::from(len) < 1e-4),
                    "ours {a}, parry {b}, exact {:?}", exact_cast(p, d, 0.3, &rect)
                ),
                (None, None) => {}
                // Grazing contacts may differ by rounding: accept only near-tangent cases.
                (a, b) => {
                    let t = a.or(b).unwrap_or(1.0);
                    let q = p + d * t;
                    prop_assert!((rect.distance_to(Vec2f::new(q.x, q.y)) - 0.3).abs() < 1e-3, "ours {a:?}, parry {b:?}");
                }
            }
        }
    }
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
