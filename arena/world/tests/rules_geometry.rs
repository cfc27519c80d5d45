//! The rules' geometry has one definition, in the SDK (`plugins_sdk::rules`); the simulation
//! calls it through thin wrappers on glam vectors. These property tests pin it to the forms the
//! arena used before (parry2d's `Aabb` ray cast for line of sight, the glam sector and window
//! tests, the wrap of commanded headings), copied here as references, on random scenes rich in
//! edge cases: points on rectangle borders and corners, segments along edges, zero-length
//! segments, targets exactly on sector borders and at the radius, headings ±π and unwrapped.
//! The golden test (`cargo test -p arena-tests golden`) checks the same on whole matches.

use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

use arena_world::combat::in_sector;
use arena_world::math::{Vec2, to_sdk, wrap_angle};
use arena_world::perception::{in_window, line_of_sight};
use parry2d::bounding_volume::Aabb;
use parry2d::query::{Ray, RayCast};
use plugins_sdk::{Params, Rect, Vec2f};
use proptest::prelude::*;

/// The arena's line of sight before the SDK had one: a bounding-box reject, then parry2d's ray
/// cast against each rectangle's `Aabb` over t ∈ [0, 1].
fn parry_line_of_sight(a: Vec2, b: Vec2, rects: &[Rect]) -> bool {
    let d = b - a;
    let ray = Ray::new(a, d);
    !rects.iter().any(|r| {
        let (lo, hi) = (a.min(b), a.max(b));
        if hi.x < r.min.x || lo.x > r.max.x || hi.y < r.min.y || lo.y > r.max.y {
            return false;
        }
        Aabb::new(Vec2::new(r.min.x, r.min.y), Vec2::new(r.max.x, r.max.y))
            .intersects_local_ray(&ray, 1.0)
    })
}

/// The arena's sector test before the SDK had one (glam vectors).
fn glam_in_sector(pos: Vec2, heading: f32, target: Vec2, radius: f32, half_angle: f32) -> bool {
    let d = target - pos;
    let dist2 = d.length_squared();
    if dist2 > radius * radius {
        return false;
    }
    if dist2 == 0.0 {
        return true;
    }
    let (s, c) = heading.sin_cos();
    Vec2::new(c, s).dot(d) / dist2.sqrt() >= half_angle.cos() - 1e-6
}

/// The arena's window test before the SDK had one.
fn glam_in_window(me: Vec2, other: Vec2, params: &Params) -> bool {
    let d = other - me;
    d.x.abs() <= 0.5 * params.window_length && d.y.abs() <= 0.5 * params.window_width
}

/// The arena's heading wrap before the SDK had one.
fn old_wrap_angle(a: f32) -> f32 {
    if (-PI..=PI).contains(&a) {
        return a;
    }
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w < -PI { w + TAU } else { w }
}

/// A rectangle on a coarse grid (so that borders are shared with the points below), or with
/// arbitrary corners.
fn rect() -> impl Strategy<Value = Rect> {
    let grid = (0i32..12, 0i32..12, 1i32..6, 1i32..6).prop_map(|(x, y, w, h)| {
        let (x, y) = (x as f32 * 0.5, y as f32 * 0.5);
        Rect {
            min: Vec2f::new(x, y),
            max: Vec2f::new(x + w as f32 * 0.5, y + h as f32 * 0.5),
        }
    });
    let free =
        (0.0f32..6.0, 0.0f32..6.0, 0.01f32..3.0, 0.01f32..3.0).prop_map(|(x, y, w, h)| Rect {
            min: Vec2f::new(x, y),
            max: Vec2f::new(x + w, y + h),
        });
    prop_oneof![grid, free]
}

/// A point relative to `r`: anywhere, on a corner, on a border, a hair inside or outside a
/// border, or on the coarse grid.
fn point_near(r: Rect) -> impl Strategy<Value = Vec2> {
    let (lo, hi) = (r.min, r.max);
    prop_oneof![
        (-1.0f32..9.0, -1.0f32..9.0).prop_map(|(x, y)| Vec2::new(x, y)),
        (0usize..4).prop_map(move |k| {
            let c = [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)][k];
            Vec2::new(c.0, c.1)
        }),
        (0usize..4, 0.0f32..1.0).prop_map(move |(k, s)| {
            let x = lo.x + s * (hi.x - lo.x);
            let y = lo.y + s * (hi.y - lo.y);
            [
                Vec2::new(x, lo.y),
                Vec2::new(hi.x, y),
                Vec2::new(x, hi.y),
                Vec2::new(lo.x, y),
            ][k]
        }),
        (
            0usize..4,
            0.0f32..1.0,
            prop_oneof![Just(-1e-6f32), Just(1e-6f32)]
        )
            .prop_map(move |(k, s, e)| {
                let x = lo.x + s * (hi.x - lo.x);
                let y = lo.y + s * (hi.y - lo.y);
                [
                    Vec2::new(x, lo.y + e),
                    Vec2::new(hi.x + e, y),
                    Vec2::new(x, hi.y + e),
                    Vec2::new(lo.x + e, y),
                ][k]
            }),
        (-2i32..18, -2i32..18).prop_map(|(x, y)| Vec2::new(x as f32 * 0.5, y as f32 * 0.5)),
    ]
}

/// A scene: one to three rectangles and a segment whose ends are drawn near the first one;
/// one case in eight is a zero-length segment.
fn scene() -> impl Strategy<Value = (Vec<Rect>, Vec2, Vec2)> {
    (rect(), prop::collection::vec(rect(), 0..3)).prop_flat_map(|(r, more)| {
        let mut rects = vec![r];
        rects.extend(more);
        (
            Just(rects),
            point_near(r),
            point_near(r),
            prop::bool::weighted(0.125),
        )
            .prop_map(|(rects, a, b, point)| (rects, a, if point { a } else { b }))
    })
}

/// A heading: ±π, the axes, any wrapped angle, or an unwrapped one.
fn heading() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(PI),
        Just(-PI),
        Just(0.0f32),
        Just(FRAC_PI_2),
        Just(-FRAC_PI_2),
        -PI..=PI,
        -20.0f32..20.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn line_of_sight_agrees_with_the_parry_ray_cast((rects, a, b) in scene()) {
        let ours = line_of_sight(a, b, &rects);
        prop_assert_eq!(ours, parry_line_of_sight(a, b, &rects), "{:?} → {:?} with {:?}", a, b, rects);
        // The SDK's own entry point gives the same answer as the arena's wrapper.
        prop_assert_eq!(ours, plugins_sdk::line_of_sight(to_sdk(a), to_sdk(b), &rects));
        // Reversed, the segment is the same set of points and both forms still agree. (The
        // answer itself may differ from the forward one when the segment only grazes a corner:
        // the slab arithmetic rounds differently from each end, in parry2d as in the SDK.)
        prop_assert_eq!(line_of_sight(b, a, &rects), parry_line_of_sight(b, a, &rects));
    }

    #[test]
    fn zero_length_segments_are_blocked_exactly_in_or_on_a_rect(r in rect(), p in rect().prop_flat_map(point_near)) {
        let inside = r.contains(to_sdk(p));
        prop_assert_eq!(line_of_sight(p, p, &[r]), !inside);
        prop_assert_eq!(parry_line_of_sight(p, p, &[r]), !inside);
    }

    #[test]
    fn sector_agrees_with_the_glam_form(
        px in 0.0f32..30.0, py in 0.0f32..20.0, h in heading(),
        off in prop_oneof![Just(0.0f32), Just(1.0f32), Just(-1.0f32), -1.5f32..1.5],
        k in prop_oneof![Just(1.0f32), Just(0.0f32), 0.0f32..1.2],
        half in prop_oneof![Just(FRAC_PI_4), Just(FRAC_PI_2), 0.0f32..PI],
        radius in prop_oneof![Just(1.0f32), 0.1f32..3.0],
    ) {
        // The target sits at angle h + off·half (so off = ±1 is exactly on a border) and at
        // k·radius (so k = 1 is exactly at the radius, k = 0 on the shooter).
        let pos = Vec2::new(px, py);
        let (s, c) = (h + off * half).sin_cos();
        let target = pos + Vec2::new(c, s) * (k * radius);
        let ours = in_sector(pos, h, target, radius, half);
        prop_assert_eq!(ours, glam_in_sector(pos, h, target, radius, half));
        prop_assert_eq!(ours, plugins_sdk::in_sector(to_sdk(pos), h, to_sdk(target), radius, half));
        // Headings h and wrap(h) (π and −π among them) give the same sector up to the rounding
        // of sin and cos: only targets within 1e-4 rad of a border may differ.
        if ours != in_sector(pos, wrap_angle(h), target, radius, half) {
            prop_assert!((off.abs() - 1.0).abs() * half < 1e-4, "h {}, off {}", h, off);
        }
        // Away from the borders the answer is the plain geometric one: the angle between the
        // heading and the target (off·half, taken around the circle) against half.
        let d = (target - pos).length();
        let apart = wrap_angle(off * half).abs();
        if k > 0.0 && (apart - half).abs() > 1e-3 && (d - radius).abs() > 1e-4 {
            prop_assert_eq!(ours, apart < half && d <= radius);
        }
    }

    #[test]
    fn window_agrees_with_the_glam_form(
        mx in 0.0f32..30.0, my in 0.0f32..20.0,
        dx in prop_oneof![Just(2.5f32), Just(-2.5f32), -4.0f32..4.0],
        dy in prop_oneof![Just(2.5f32), Just(-2.5f32), -4.0f32..4.0],
    ) {
        let p = Params::default();
        let me = Vec2::new(mx, my);
        let other = me + Vec2::new(dx, dy);
        prop_assert_eq!(in_window(me, other, &p), glam_in_window(me, other, &p));
        prop_assert_eq!(
            plugins_sdk::in_window(to_sdk(me), to_sdk(other), &p),
            glam_in_window(me, other, &p)
        );
    }

    #[test]
    fn wrap_angle_is_the_arena_wrap(a in prop_oneof![
        Just(PI), Just(-PI), Just(TAU), Just(-TAU), Just(3.0 * PI), Just(0.0f32),
        -PI..=PI, -1000.0f32..1000.0,
    ]) {
        let w = wrap_angle(a);
        prop_assert_eq!(w.to_bits(), old_wrap_angle(a).to_bits());
        prop_assert!((-PI..=PI).contains(&w), "{} → {}", a, w);
    }
}

#[test]
fn on_border_cases_of_the_old_unit_tests() {
    let r = [Rect {
        min: Vec2f::new(4.0, 4.0),
        max: Vec2f::new(6.0, 6.0),
    }];
    for (a, b) in [
        ((3.0, 5.0), (7.0, 5.0)),
        ((3.0, 7.0), (7.0, 7.0)),
        ((1.0, 5.0), (3.9, 5.0)),
        ((3.0, 5.5), (5.0, 6.3)),
        ((3.0, 5.5), (5.5, 7.0)),
        ((3.0, 6.0), (7.0, 6.0)),
        ((0.0, 5.0), (4.0, 5.0)),
        ((6.0, 6.0), (6.0, 6.0)),
        ((6.0, 7.0), (7.0, 6.0)),
    ] {
        let (a, b) = (Vec2::new(a.0, a.1), Vec2::new(b.0, b.1));
        assert_eq!(
            line_of_sight(a, b, &r),
            parry_line_of_sight(a, b, &r),
            "{a} → {b}"
        );
    }
}
