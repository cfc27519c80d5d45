//! The arena's geometric rules (docs/rules.md) on glam vectors: thin wrappers over the SDK's
//! `plugins_sdk::rules`, the one definition the arena itself plays by, plus the toolkit's own
//! helpers (conversions, advantage, grown obstacles).

use glam::Vec2;
use plugins_sdk::{Params, Rect, Side, Vec2f};

/// The SDK vector as a glam vector.
#[inline]
pub fn to_glam(v: Vec2f) -> Vec2 {
    Vec2::new(v.x, v.y)
}

/// The glam vector as an SDK vector.
#[inline]
pub fn to_sdk(v: Vec2) -> Vec2f {
    Vec2f::new(v.x, v.y)
}

/// The unit vector of heading `angle` (rad).
#[inline]
pub fn unit(angle: f32) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c, s)
}

/// The heading (rad, in [−π, π]) of `d`, or `fallback` when `d` is (nearly) zero.
pub fn heading_of(d: Vec2, fallback: f32) -> f32 {
    if d.length_squared() > 1e-12 {
        d.y.atan2(d.x)
    } else {
        fallback
    }
}

/// The paper's advantage `Adv = cos θ` of an agent at `pos` facing `heading` over a target at
/// `target`: θ is the angle between the heading and the line to the target (SPEC §2: the heading
/// stands in for the velocity). A target at the agent's own position gives 1.
pub fn advantage(pos: Vec2, heading: f32, target: Vec2) -> f32 {
    let d = target - pos;
    let len = d.length();
    if len <= 1e-6 {
        1.0
    } else {
        unit(heading).dot(d) / len
    }
}

/// Whether `target` lies in the sector of a shooter at `pos` facing `heading`:
/// [`plugins_sdk::in_sector`] (the arena's own test, bounds inclusive with its 1e-6 tolerance
/// on the cosine; a target at the shooter's own position counts as inside) on glam vectors.
#[inline]
pub fn in_sector(pos: Vec2, heading: f32, target: Vec2, radius: f32, half_angle: f32) -> bool {
    plugins_sdk::in_sector(to_sdk(pos), heading, to_sdk(target), radius, half_angle)
}

/// Whether `p` lies in the observation window of an agent at `centre`:
/// [`plugins_sdk::in_window`] (the arena's own test, borders inclusive) on glam vectors.
#[inline]
pub fn in_window(centre: Vec2, p: Vec2, params: &Params) -> bool {
    plugins_sdk::in_window(to_sdk(centre), to_sdk(p), params)
}

/// Line of sight between two centres: [`plugins_sdk::line_of_sight`] (the arena's own test,
/// touching a rectangle blocks) on glam vectors. Pass the raw obstacles
/// ([`crate::planner::Planner::rects`] or `MapInfo::rects`).
#[inline]
pub fn line_of_sight(a: Vec2, b: Vec2, rects: &[Rect]) -> bool {
    plugins_sdk::line_of_sight(to_sdk(a), to_sdk(b), rects)
}

/// Whether the segment `a`–`b` meets `r` (touching counts): [`plugins_sdk::segment_touches_rect`]
/// on glam vectors. The planner tests moves against obstacles grown with [`inflate`] with it.
#[inline]
pub fn segment_touches(a: Vec2, b: Vec2, r: &Rect) -> bool {
    plugins_sdk::segment_touches_rect(to_sdk(a), to_sdk(b), r)
}

/// `r` grown by `m` on every side (a square-cornered grown obstacle: a conservative stand-in
/// for the rounded rectangle a disk of radius `m` sweeps around it).
#[inline]
pub fn inflate(r: &Rect, m: f32) -> Rect {
    Rect {
        min: Vec2f::new(r.min.x - m, r.min.y - m),
        max: Vec2f::new(r.max.x + m, r.max.y + m),
    }
}

/// Whether `p` lies in `r` or on its border, on a glam vector.
#[inline]
pub fn rect_contains(r: &Rect, p: Vec2) -> bool {
    r.contains(to_sdk(p))
}

/// The x coordinate of the middle of the enemy's spawn zone, for a team playing `side`, m.
pub fn enemy_spawn_x(params: &Params, side: Side) -> f32 {
    match side {
        Side::Blue => 0.5 * (params.red_spawn_x_min + params.red_spawn_x_max),
        Side::Red => 0.5 * (params.blue_spawn_x_min + params.blue_spawn_x_max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn advantage_is_cos_of_heading_to_target() {
        let p = Vec2::ZERO;
        assert!((advantage(p, 0.0, Vec2::new(2.0, 0.0)) - 1.0).abs() < 1e-6);
        assert!((advantage(p, PI, Vec2::new(2.0, 0.0)) + 1.0).abs() < 1e-6);
        assert!(advantage(p, FRAC_PI_2, Vec2::new(2.0, 0.0)).abs() < 1e-6);
        assert!((advantage(p, FRAC_PI_4, Vec2::new(1.0, 0.0)) - FRAC_PI_4.cos()).abs() < 1e-6);
        assert_eq!(advantage(p, 1.0, p), 1.0);
    }

    #[test]
    fn wrappers_are_the_sdk_rules_on_glam_vectors() {
        let params = Params::default();
        let p = Vec2::new(10.0, 10.0);
        // Sector: inclusive radius and edge, coincident target inside.
        assert!(in_sector(p, 0.0, p + Vec2::new(1.0, 0.0), 1.0, FRAC_PI_4));
        assert!(!in_sector(
            p,
            0.0,
            p + Vec2::new(1.001, 0.0),
            1.0,
            FRAC_PI_4
        ));
        assert!(in_sector(p, 0.0, p + unit(FRAC_PI_4) * 0.9, 1.0, FRAC_PI_4));
        assert!(!in_sector(
            p,
            0.0,
            p + unit(FRAC_PI_4 + 0.01) * 0.9,
            1.0,
            FRAC_PI_4
        ));
        assert!(in_sector(p, 2.0, p, 1.0, FRAC_PI_4));
        // Window: centred, borders inclusive.
        assert!(in_window(p, Vec2::new(12.5, 7.5), &params));
        assert!(!in_window(p, Vec2::new(12.51, 10.0), &params));
        // Line of sight and grown boxes: touching blocks.
        let b = Rect {
            min: Vec2f::new(1.0, 1.0),
            max: Vec2f::new(2.0, 2.0),
        };
        assert!(segment_touches(
            Vec2::new(0.0, 2.0),
            Vec2::new(3.0, 2.0),
            &b
        ));
        assert!(!segment_touches(
            Vec2::new(0.0, 2.01),
            Vec2::new(3.0, 2.01),
            &b
        ));
        assert!(segment_touches(
            Vec2::new(0.0, 2.01),
            Vec2::new(3.0, 2.01),
            &inflate(&b, 0.02)
        ));
        assert!(!line_of_sight(Vec2::ZERO, Vec2::new(3.0, 3.0), &[b]));
        assert!(line_of_sight(
            Vec2::new(0.0, 3.0),
            Vec2::new(3.0, 3.0),
            &[b]
        ));
        assert!(rect_contains(&inflate(&b, 0.5), Vec2::new(0.5, 2.5)));
        // The toolkit's wrap reduces every angle: π becomes −π (the arena keeps π).
        assert_eq!(plugins_sdk::rules::reduce_angle(PI), -PI);
        assert_eq!(plugins_sdk::wrap_angle(PI), PI);
        for a in [-10.0f32, -1.0, 3.0, 7.0, 100.0] {
            assert!((unit(plugins_sdk::rules::reduce_angle(a)) - unit(a)).length() < 1e-4);
        }
    }

    #[test]
    fn the_enemy_spawns_on_the_other_side() {
        let p = Params::default();
        assert_eq!(
            enemy_spawn_x(&p, Side::Blue),
            0.5 * (p.red_spawn_x_min + p.red_spawn_x_max)
        );
        assert_eq!(
            enemy_spawn_x(&p, Side::Red),
            0.5 * (p.blue_spawn_x_min + p.blue_spawn_x_max)
        );
        assert_ne!(enemy_spawn_x(&p, Side::Blue), enemy_spawn_x(&p, Side::Red));
    }
}
