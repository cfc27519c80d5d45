//! The arena's geometric rules (docs/rules.md) as plain functions on glam vectors.

use glam::Vec2;
use plugins_sdk::{Params, Rect, Side, Vec2f};

/// The SDK vector as a glam vector.
pub fn to_glam(v: Vec2f) -> Vec2 {
    Vec2::new(v.x, v.y)
}

/// The glam vector as an SDK vector.
pub fn to_sdk(v: Vec2) -> Vec2f {
    Vec2f::new(v.x, v.y)
}

/// The unit vector of heading `angle` (rad).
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

/// `a` wrapped to [−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let mut x = (a + PI).rem_euclid(TAU) - PI;
    if x < -PI {
        x += TAU;
    }
    x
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

/// Whether `target` lies in the attack sector of a shooter at `pos` facing `heading`: within
/// `radius` and within `half_angle` of the heading, bounds inclusive with the arena's 1e-6
/// tolerance on the cosine; a target at the shooter's own position counts as inside.
pub fn in_sector(pos: Vec2, heading: f32, target: Vec2, radius: f32, half_angle: f32) -> bool {
    let d = target - pos;
    let dist2 = d.length_squared();
    if dist2 > radius * radius {
        return false;
    }
    if dist2 == 0.0 {
        return true;
    }
    unit(heading).dot(d) / dist2.sqrt() >= half_angle.cos() - 1e-6
}

/// Whether `p` lies in the axis-aligned observation window of length `length` (x extent) and
/// width `width` (y extent) centred on `centre`, borders inclusive.
pub fn in_window(centre: Vec2, p: Vec2, length: f32, width: f32) -> bool {
    (p.x - centre.x).abs() <= 0.5 * length && (p.y - centre.y).abs() <= 0.5 * width
}

/// An axis-aligned box given by its corners, on glam vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The box of an SDK rectangle.
    pub fn of(r: &Rect) -> Aabb {
        Aabb {
            min: to_glam(r.min),
            max: to_glam(r.max),
        }
    }

    /// The box grown by `m` on every side.
    pub fn inflate(self, m: f32) -> Aabb {
        Aabb {
            min: self.min - Vec2::splat(m),
            max: self.max + Vec2::splat(m),
        }
    }

    /// Whether `p` is inside or on the border.
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Whether `p` is strictly inside.
    pub fn contains_strict(&self, p: Vec2) -> bool {
        p.x > self.min.x && p.x < self.max.x && p.y > self.min.y && p.y < self.max.y
    }

    /// Distance from `p` to the box (0 inside).
    pub fn distance(&self, p: Vec2) -> f32 {
        let d = (self.min - p).max(p - self.max).max(Vec2::ZERO);
        d.length()
    }

    /// Whether the segment `a`–`b` touches the box (slab test, touching counts).
    pub fn hits_segment(&self, a: Vec2, b: Vec2) -> bool {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for k in 0..2 {
            let (o, dk, lo, hi) = (a[k], d[k], self.min[k], self.max[k]);
            if dk.abs() < 1e-12 {
                if o < lo || o > hi {
                    return false;
                }
            } else {
                let inv = 1.0 / dk;
                let (mut ta, mut tb) = ((lo - o) * inv, (hi - o) * inv);
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                }
                t0 = t0.max(ta);
                t1 = t1.min(tb);
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// Line of sight between two centres (SPEC §3): the segment touches no rectangle.
pub fn line_of_sight(a: Vec2, b: Vec2, rects: &[Aabb]) -> bool {
    !rects.iter().any(|r| r.hits_segment(a, b))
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
    fn sector_bounds_are_inclusive_like_the_arena() {
        let p = Vec2::ZERO;
        assert!(in_sector(p, 0.0, Vec2::new(1.0, 0.0), 1.0, FRAC_PI_4));
        assert!(!in_sector(p, 0.0, Vec2::new(1.001, 0.0), 1.0, FRAC_PI_4));
        let edge = unit(FRAC_PI_4) * 0.9;
        assert!(in_sector(p, 0.0, edge, 1.0, FRAC_PI_4));
        assert!(!in_sector(
            p,
            0.0,
            unit(FRAC_PI_4 + 0.01) * 0.9,
            1.0,
            FRAC_PI_4
        ));
        assert!(!in_sector(p, 0.0, Vec2::new(-0.5, 0.0), 1.0, FRAC_PI_4));
        assert!(in_sector(p, 2.0, p, 1.0, FRAC_PI_4));
    }

    #[test]
    fn window_is_centred_and_inclusive() {
        let c = Vec2::new(10.0, 10.0);
        assert!(in_window(c, Vec2::new(12.5, 7.5), 5.0, 5.0));
        assert!(!in_window(c, Vec2::new(12.51, 10.0), 5.0, 5.0));
        assert!(!in_window(c, Vec2::new(10.0, 12.6), 5.0, 5.0));
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for a in [-10.0f32, -PI, -1.0, 0.0, 3.0, PI, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!((-PI..=PI).contains(&w), "{a} -> {w}");
            assert!((unit(w) - unit(a)).length() < 1e-4);
        }
    }

    #[test]
    fn segment_box_test_touching_blocks() {
        let b = Aabb {
            min: Vec2::new(1.0, 1.0),
            max: Vec2::new(2.0, 2.0),
        };
        assert!(b.hits_segment(Vec2::new(0.0, 1.5), Vec2::new(3.0, 1.5)));
        assert!(b.hits_segment(Vec2::new(0.0, 2.0), Vec2::new(3.0, 2.0)));
        assert!(!b.hits_segment(Vec2::new(0.0, 2.01), Vec2::new(3.0, 2.01)));
        assert!(!b.hits_segment(Vec2::new(0.0, 0.0), Vec2::new(0.9, 0.9)));
        assert!(b.hits_segment(Vec2::new(0.0, 0.0), Vec2::new(3.0, 3.0)));
        assert!(!line_of_sight(
            Vec2::new(0.0, 0.0),
            Vec2::new(3.0, 3.0),
            &[b]
        ));
        assert!(line_of_sight(
            Vec2::new(0.0, 3.0),
            Vec2::new(3.0, 3.0),
            &[b]
        ));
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
