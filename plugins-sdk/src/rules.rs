//! The rules' geometry (`docs/rules.md` §2–§4), defined once: the simulation itself calls these
//! functions, so a strategy that uses them sees exactly the edges the arena applies.
//!
//! | function | rule | edges |
//! |---|---|---|
//! | [`wrap_angle`] | commanded headings (§2) | [−π, π] is kept as it is (π stays π, −π stays −π) |
//! | [`reduce_angle`] | — (the toolkit's older wrap) | reduces every angle: π becomes −π, in-range angles round |
//! | [`in_sector`], [`in_attack_sector`] | who can shoot whom (§4) | radius and angle inclusive; a target on the shooter counts |
//! | [`in_window`] | who perceives whom (§3) | borders inclusive |
//! | [`line_of_sight`], [`segment_touches_rect`] | obstacles block sight (§3, §4) | touching a rectangle blocks |
//!
//! Angles are radians counter-clockwise from +x; `π` means [`std::f32::consts::PI`].
//!
//! ```
//! use plugins_sdk::{AgentView, MatchInfo, Vec2f, in_attack_sector, line_of_sight, wrap_angle};
//!
//! /// Whether this agent, standing still and turned toward `enemy`, would fire at it: the
//! /// arena's own sector and sight tests.
//! fn could_hit(info: &MatchInfo, a: &AgentView, enemy: Vec2f) -> bool {
//!     let facing = (enemy - a.me.pos).angle(); // atan2: already in [−π, π]
//!     in_attack_sector(a.me.pos, facing, enemy, &info.params)
//!         && line_of_sight(a.me.pos, enemy, &info.map.rects)
//! }
//!
//! /// The current heading turned by `delta`, as the arena will read it.
//! fn turned(a: &AgentView, delta: f32) -> f32 {
//!     wrap_angle(a.me.heading + delta)
//! }
//! # let _ = (could_hit, turned);
//! ```

use std::f32::consts::{PI, TAU};

use crate::{Params, Rect, Vec2f};

/// Tolerance on the cosine in [`in_sector`], so that a target computed to lie exactly on the
/// sector's edge counts as inside despite rounding.
pub const SECTOR_COS_TOLERANCE: f32 = 1e-6;

/// Wraps an angle to [−π, π] the way the arena wraps a commanded heading.
///
/// An angle already in [−π, π] is returned unchanged, bit for bit (so π stays π and −π stays
/// −π; both mean the same heading). Any other finite angle becomes the equivalent one in
/// [−π, π]. NaN and infinities give NaN (the arena rejects such a command as a fault before
/// wrapping).
///
/// ```
/// use plugins_sdk::wrap_angle;
/// use std::f32::consts::PI;
/// assert_eq!(wrap_angle(PI), PI);
/// assert_eq!(wrap_angle(-PI), -PI);
/// assert_eq!(wrap_angle(1.0), 1.0);
/// assert!((wrap_angle(1.5 * PI) + 0.5 * PI).abs() < 1e-6);
/// assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-6);
/// ```
#[inline]
pub fn wrap_angle(a: f32) -> f32 {
    if (-PI..=PI).contains(&a) {
        return a;
    }
    reduce_angle(a)
}

/// Reduces an angle to [−π, π] by computing `(a + π) mod 2π − π` for *every* angle, also one
/// already in [−π, π]; prefer [`wrap_angle`], the arena's wrap.
///
/// The difference lies in the last bits: π becomes −π, and the sum `a + π` rounds an angle in
/// [−π, π] to the `f32` grid of that sum, by up to 2.4e-7 rad (about half of uniformly drawn
/// angles move). Outside [−π, π] it is [`wrap_angle`] exactly. The expert and heuristic
/// strategies wrap their candidate headings with this one (it was the toolkit's own wrap) and their
/// recorded matches depend on that rounding, which is why it is kept.
///
/// ```
/// use plugins_sdk::rules::reduce_angle;
/// use std::f32::consts::PI;
/// assert_eq!(reduce_angle(PI), -PI);
/// assert_eq!(reduce_angle(-PI), -PI);
/// assert_ne!(reduce_angle(0.1), 0.1); // rounded through 0.1 + π
/// assert!((reduce_angle(0.1) - 0.1).abs() < 1.2e-7);
/// ```
#[inline]
pub fn reduce_angle(a: f32) -> f32 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w < -PI { w + TAU } else { w }
}

/// Whether `target` lies in the sector of radius `radius` and half-angle `half_angle` of a
/// shooter at `pos` facing `heading`.
///
/// Edges, exactly as the arena decides a shot (§4):
/// - distance: inclusive, `|target − pos|² ≤ radius²`;
/// - angle: inclusive with a tolerance, `cos(angle between heading and target − pos) ≥
///   cos(half_angle) − 1e-6` ([`SECTOR_COS_TOLERANCE`]), so a target exactly on the edge is
///   inside (and one about 1.4e-6 rad beyond a 45° edge still is);
/// - a target at the shooter's own position is inside;
/// - `heading` need not be wrapped (only its sine and cosine are used), so headings π and −π
///   give the same sector.
///
/// The arena's attack sector is `radius = params.attack_radius`, `half_angle =
/// params.attack_angle / 2` ([`in_attack_sector`]).
///
/// ```
/// use plugins_sdk::{Vec2f, in_sector};
/// use std::f32::consts::FRAC_PI_4;
/// let me = Vec2f::new(5.0, 5.0);
/// // Straight ahead at exactly the radius: inside.
/// assert!(in_sector(me, 0.0, Vec2f::new(6.0, 5.0), 1.0, FRAC_PI_4));
/// // Exactly on the 45° edge: inside.
/// let edge = me + Vec2f::from_angle(FRAC_PI_4) * 0.9;
/// assert!(in_sector(me, 0.0, edge, 1.0, FRAC_PI_4));
/// // Behind, or a little beyond the radius: outside.
/// assert!(!in_sector(me, 0.0, Vec2f::new(4.5, 5.0), 1.0, FRAC_PI_4));
/// assert!(!in_sector(me, 0.0, Vec2f::new(6.001, 5.0), 1.0, FRAC_PI_4));
/// ```
#[inline]
pub fn in_sector(pos: Vec2f, heading: f32, target: Vec2f, radius: f32, half_angle: f32) -> bool {
    let d = target - pos;
    let dist2 = d.length_squared();
    if dist2 > radius * radius {
        return false;
    }
    if dist2 == 0.0 {
        return true;
    }
    let cos = Vec2f::from_angle(heading).dot(d) / dist2.sqrt();
    cos >= half_angle.cos() - SECTOR_COS_TOLERANCE
}

/// Whether `target` lies in the attack sector of `params` (radius ρ1 = `attack_radius`, full
/// angle θ1 = `attack_angle`) of a shooter at `pos` facing `heading`: [`in_sector`] with
/// `half_angle = attack_angle / 2`. An agent fires when an enemy is in this sector *and* in
/// [`line_of_sight`].
///
/// ```
/// use plugins_sdk::{Params, Vec2f, in_attack_sector};
/// let p = Params::default(); // 1 m, ±45°
/// let me = Vec2f::new(5.0, 5.0);
/// assert!(in_attack_sector(me, 0.0, Vec2f::new(5.7, 5.6), &p));
/// assert!(!in_attack_sector(me, 0.0, Vec2f::new(5.6, 5.7), &p)); // 49° off the heading
/// ```
#[inline]
pub fn in_attack_sector(pos: Vec2f, heading: f32, target: Vec2f, params: &Params) -> bool {
    in_sector(
        pos,
        heading,
        target,
        params.attack_radius,
        0.5 * params.attack_angle,
    )
}

/// Whether `other` lies in the observation window of an agent at `me` (§3): the axis-aligned
/// rectangle of length `params.window_length` along x and width `params.window_width` along y,
/// centred on the agent, borders inclusive (`|dx| ≤ length/2` and `|dy| ≤ width/2`). The window
/// does not turn with the heading. Allies are heard inside it; enemies are seen inside it when
/// [`line_of_sight`] also holds.
///
/// ```
/// use plugins_sdk::{Params, Vec2f, in_window};
/// let p = Params::default(); // 5 m × 5 m
/// let me = Vec2f::new(10.0, 10.0);
/// assert!(in_window(me, Vec2f::new(12.5, 7.5), &p)); // on a corner
/// assert!(!in_window(me, Vec2f::new(12.51, 10.0), &p));
/// ```
#[inline]
pub fn in_window(me: Vec2f, other: Vec2f, params: &Params) -> bool {
    let d = other - me;
    d.x.abs() <= 0.5 * params.window_length && d.y.abs() <= 0.5 * params.window_width
}

/// Whether the segment from `a` to `b` meets the rectangle `r`, its border included.
///
/// Touching counts: a segment that grazes an edge, ends on the border, starts or lies inside,
/// or is a single point (`a == b`) in or on `r`, meets it. The test is the classic slab test in
/// `f32` (the one of parry2d's `Aabb` ray cast, which the arena used before): a segment that
/// only grazes a *corner* diagonally, or ends within an ulp of the border, is decided by that
/// arithmetic's rounding, the same way in the arena and here.
///
/// ```
/// use plugins_sdk::{Rect, Vec2f, segment_touches_rect};
/// let r = Rect { min: Vec2f::new(4.0, 4.0), max: Vec2f::new(6.0, 6.0) };
/// let v = Vec2f::new;
/// assert!(segment_touches_rect(v(3.0, 5.0), v(7.0, 5.0), &r)); // through
/// assert!(segment_touches_rect(v(3.0, 6.0), v(7.0, 6.0), &r)); // along the top edge
/// assert!(segment_touches_rect(v(1.0, 5.0), v(4.0, 5.0), &r)); // ends on the border
/// assert!(!segment_touches_rect(v(1.0, 5.0), v(3.9, 5.0), &r)); // stops short
/// assert!(segment_touches_rect(v(5.0, 5.0), v(5.0, 5.0), &r)); // a point inside
/// ```
#[inline]
pub fn segment_touches_rect(a: Vec2f, b: Vec2f, r: &Rect) -> bool {
    // Cheap reject: both ends beyond the same border line.
    if (a.x < r.min.x && b.x < r.min.x)
        || (a.x > r.max.x && b.x > r.max.x)
        || (a.y < r.min.y && b.y < r.min.y)
        || (a.y > r.max.y && b.y > r.max.y)
    {
        return false;
    }
    // Slab test on a + t·(b − a), t ∈ [0, 1]: clip t to each axis' slab [min, max].
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (o, dk, lo, hi) in [(a.x, d.x, r.min.x, r.max.x), (a.y, d.y, r.min.y, r.max.y)] {
        if dk == 0.0 {
            // Parallel to this slab: inside it or never.
            if o < lo || o > hi {
                return false;
            }
        } else {
            let inv = 1.0 / dk;
            let (mut near, mut far) = ((lo - o) * inv, (hi - o) * inv);
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            t0 = t0.max(near);
            t1 = t1.min(far);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Line of sight between two agents' centres `a` and `b` (§3, §4): the segment between them
/// meets none of `rects` ([`segment_touches_rect`]: touching a rectangle blocks). Pass
/// [`crate::MapInfo::rects`]; agents' bodies never block sight, and neither do the covering
/// circles.
///
/// ```
/// use plugins_sdk::{Rect, Vec2f, line_of_sight};
/// let rects = [Rect { min: Vec2f::new(4.0, 4.0), max: Vec2f::new(6.0, 6.0) }];
/// assert!(!line_of_sight(Vec2f::new(3.0, 5.0), Vec2f::new(7.0, 5.0), &rects));
/// assert!(line_of_sight(Vec2f::new(3.0, 7.0), Vec2f::new(7.0, 7.0), &rects));
/// // Grazing the top edge blocks.
/// assert!(!line_of_sight(Vec2f::new(3.0, 6.0), Vec2f::new(7.0, 6.0), &rects));
/// assert!(line_of_sight(Vec2f::new(0.0, 0.0), Vec2f::new(1.0, 1.0), &[]));
/// ```
#[inline]
pub fn line_of_sight(a: Vec2f, b: Vec2f, rects: &[Rect]) -> bool {
    !rects.iter().any(|r| segment_touches_rect(a, b, r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_4;

    fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Rect {
        Rect {
            min: Vec2f::new(x0, y0),
            max: Vec2f::new(x1, y1),
        }
    }

    #[test]
    fn wrap_angle_keeps_the_range_and_the_heading() {
        for k in -200..200 {
            let a = k as f32 * 0.37;
            let w = wrap_angle(a);
            assert!((-PI..=PI).contains(&w), "{a} -> {w}");
            let (u, v) = (Vec2f::from_angle(a), Vec2f::from_angle(w));
            assert!((u - v).length() < 1e-4, "{a} -> {w}");
            if (-PI..=PI).contains(&a) {
                assert_eq!(w.to_bits(), a.to_bits());
            }
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), -PI);
        assert!((wrap_angle(3.0 * PI).abs() - PI).abs() < 1e-5);
        assert!((wrap_angle(TAU)).abs() < 1e-6);
        assert!(wrap_angle(f32::NAN).is_nan());
        assert!(wrap_angle(f32::INFINITY).is_nan());
    }

    #[test]
    fn reduce_angle_is_wrap_angle_outside_the_range_only() {
        for k in -2000..2000 {
            let a = k as f32 * 0.0173;
            let (w, r) = (wrap_angle(a), reduce_angle(a));
            assert!((-PI..=PI).contains(&r), "{a} -> {r}");
            if (-PI..=PI).contains(&a) {
                assert!(
                    (r - a).abs() <= 2.4e-7 || (a == PI && r == -PI),
                    "{a} -> {r}"
                );
            } else {
                assert_eq!(r.to_bits(), w.to_bits(), "{a}");
            }
        }
        assert_eq!(reduce_angle(PI), -PI);
        assert_eq!(reduce_angle(-PI), -PI);
    }

    #[test]
    fn sector_edges() {
        let p = Vec2f::new(5.0, 5.0);
        let v = Vec2f::new;
        assert!(in_sector(p, 0.0, p + v(1.0, 0.0), 1.0, FRAC_PI_4));
        assert!(!in_sector(p, 0.0, p + v(1.001, 0.0), 1.0, FRAC_PI_4));
        let edge = Vec2f::from_angle(FRAC_PI_4) * 0.9;
        assert!(in_sector(p, 0.0, p + edge, 1.0, FRAC_PI_4));
        assert!(!in_sector(
            p,
            0.0,
            p + Vec2f::from_angle(FRAC_PI_4 + 1e-4) * 0.9,
            1.0,
            FRAC_PI_4
        ));
        assert!(!in_sector(p, 0.0, p + v(-0.5, 0.0), 1.0, FRAC_PI_4));
        // Headings ±π give the same sector, facing −x.
        for h in [PI, -PI] {
            assert!(in_sector(p, h, p + v(-0.5, 0.01), 1.0, FRAC_PI_4));
            assert!(in_sector(p, h, p + v(-0.5, -0.01), 1.0, FRAC_PI_4));
            assert!(!in_sector(p, h, p + v(0.5, 0.0), 1.0, FRAC_PI_4));
        }
        // Unwrapped headings work too.
        assert!(in_sector(p, TAU, p + v(0.5, 0.0), 1.0, FRAC_PI_4));
        assert!(in_sector(p, 1.0, p, 1.0, FRAC_PI_4));
        assert!(in_sector(p, 1.0, p, 0.0, 0.0));
    }

    #[test]
    fn attack_sector_uses_half_the_full_angle() {
        let params = Params::default();
        let p = Vec2f::new(5.0, 5.0);
        for k in 0..64 {
            let t = p + Vec2f::from_angle(k as f32 * 0.1) * 0.8;
            assert_eq!(
                in_attack_sector(p, 0.3, t, &params),
                in_sector(p, 0.3, t, 1.0, FRAC_PI_4)
            );
        }
    }

    #[test]
    fn window_borders_are_inclusive() {
        let p = Params::default();
        let me = Vec2f::new(10.0, 10.0);
        assert!(in_window(me, Vec2f::new(12.5, 12.5), &p));
        assert!(in_window(me, Vec2f::new(7.5, 7.5), &p));
        assert!(!in_window(me, Vec2f::new(12.51, 10.0), &p));
        assert!(!in_window(me, Vec2f::new(10.0, 7.4), &p));
        assert!(in_window(me, me, &p));
    }

    #[test]
    fn touching_blocks_sight() {
        let r = [rect(4.0, 4.0, 6.0, 6.0)];
        let v = Vec2f::new;
        assert!(!line_of_sight(v(3.0, 5.0), v(7.0, 5.0), &r));
        assert!(line_of_sight(v(3.0, 7.0), v(7.0, 7.0), &r));
        assert!(line_of_sight(v(1.0, 5.0), v(3.9, 5.0), &r));
        // Corners clipped and missed.
        assert!(!line_of_sight(v(3.0, 5.5), v(5.0, 6.3), &r));
        assert!(line_of_sight(v(3.0, 5.5), v(5.5, 7.0), &r));
        // Along each edge, on either side of the rectangle.
        assert!(!line_of_sight(v(3.0, 4.0), v(7.0, 4.0), &r));
        assert!(!line_of_sight(v(4.0, 0.0), v(4.0, 9.0), &r));
        assert!(!line_of_sight(v(6.0, 9.0), v(6.0, 0.0), &r));
        // Ending on a border, from either end.
        assert!(!line_of_sight(v(0.0, 5.0), v(4.0, 5.0), &r));
        assert!(!line_of_sight(v(6.0, 5.0), v(9.0, 5.0), &r));
        assert!(!line_of_sight(v(5.0, 9.0), v(5.0, 6.0), &r));
        // Inside, and zero-length segments in, on and off the rectangle.
        assert!(!line_of_sight(v(4.5, 4.5), v(5.5, 5.5), &r));
        assert!(!line_of_sight(v(5.0, 5.0), v(5.0, 5.0), &r));
        assert!(!line_of_sight(v(6.0, 6.0), v(6.0, 6.0), &r));
        assert!(line_of_sight(v(6.01, 6.0), v(6.01, 6.0), &r));
        // No rectangles, no obstruction.
        assert!(line_of_sight(v(0.0, 0.0), v(9.0, 9.0), &[]));
    }

    #[test]
    fn a_segment_ending_on_a_border_always_touches_it() {
        // The slab arithmetic (lo − o)·(1/d) with lo == b gives d·(1/d), which must not round
        // above 1 for the ending point to count. (Checked exhaustively over every f32 d with
        // 1.2e-38 ≤ |d| < 1e37 when this was written; this is a spot check.)
        let r = rect(4.0, 4.0, 6.0, 6.0);
        for k in 0..20_000 {
            let ax = -50.0 + k as f32 * 0.002_713;
            if ax >= 4.0 {
                break;
            }
            let a = Vec2f::new(ax, 5.0 + (k % 7) as f32 * 0.1);
            assert!(
                segment_touches_rect(a, Vec2f::new(4.0, 5.0), &r),
                "{a:?} to the left border"
            );
        }
    }
}
