//! SPEC §3: observation windows, line of sight, message loss, sensor noise and team intel.

use plugins_sdk::{Params, Rect};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::math::{Vec2, to_sdk};

/// Whether the segment between two centres crosses no obstacle (touching an edge blocks):
/// [`plugins_sdk::line_of_sight`], the one definition shared with the plugins, on the arena's
/// vectors. (Until the SDK had it this was parry2d's `Aabb` ray cast behind a bounding-box
/// reject; `tests/rules_geometry.rs` checks that the two agree on random and edge-case scenes.)
#[inline]
pub fn line_of_sight(a: Vec2, b: Vec2, rects: &[Rect]) -> bool {
    plugins_sdk::line_of_sight(to_sdk(a), to_sdk(b), rects)
}

/// Whether `other` lies in the observation window of an agent at `me` (axis-aligned rectangle
/// of length d1 along x and width d2 along y, centred on the agent; borders inclusive):
/// [`plugins_sdk::in_window`] on the arena's vectors.
#[inline]
pub fn in_window(me: Vec2, other: Vec2, params: &Params) -> bool {
    plugins_sdk::in_window(to_sdk(me), to_sdk(other), params)
}

/// Multiplicative Gaussian sensor error on a perceived enemy (SPEC §3): the offset from the
/// observer and the velocity are each multiplied component-wise by (1 + N(0, σ²)).
/// With σ = 0 no random number is drawn.
pub fn sense(observer: Vec2, pos: Vec2, vel: Vec2, sigma: f32, rng: &mut impl Rng) -> (Vec2, Vec2) {
    if sigma == 0.0 {
        return (pos, vel);
    }
    let mut n =
        || 1.0 + sigma * <StandardNormal as Distribution<f32>>::sample(&StandardNormal, rng);
    let off = pos - observer;
    let p = observer + Vec2::new(off.x * n(), off.y * n());
    let v = Vec2::new(vel.x * n(), vel.y * n());
    (p, v)
}

/// Whether one message arrives under loss rate λ (draws nothing when λ = 0).
pub fn delivered(loss: f32, rng: &mut impl Rng) -> bool {
    loss <= 0.0 || rng.random::<f32>() >= loss
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::Vec2f;

    #[test]
    fn los_blocked_by_rect_not_elsewhere() {
        let r = [Rect {
            min: Vec2f::new(4.0, 4.0),
            max: Vec2f::new(6.0, 6.0),
        }];
        assert!(!line_of_sight(Vec2::new(3.0, 5.0), Vec2::new(7.0, 5.0), &r));
        assert!(line_of_sight(Vec2::new(3.0, 7.0), Vec2::new(7.0, 7.0), &r));
        // Segment that stops short of the rectangle.
        assert!(line_of_sight(Vec2::new(1.0, 5.0), Vec2::new(3.9, 5.0), &r));
        // Diagonal that clips a corner.
        assert!(!line_of_sight(Vec2::new(3.0, 5.5), Vec2::new(5.0, 6.3), &r));
        // Diagonal that passes just above the corner.
        assert!(line_of_sight(Vec2::new(3.0, 5.5), Vec2::new(5.5, 7.0), &r));
    }

    #[test]
    fn window_borders() {
        let p = Params::default();
        let me = Vec2::new(10.0, 10.0);
        assert!(in_window(me, Vec2::new(12.5, 12.5), &p));
        assert!(!in_window(me, Vec2::new(12.51, 10.0), &p));
        assert!(!in_window(me, Vec2::new(10.0, 7.4), &p));
    }

    #[test]
    fn noise_free_sensing_is_exact() {
        let mut rng = crate::rng::stream(1, crate::rng::Stream::Noise);
        let (p, v) = sense(
            Vec2::ZERO,
            Vec2::new(1.0, 2.0),
            Vec2::new(0.5, 0.0),
            0.0,
            &mut rng,
        );
        assert_eq!((p, v), (Vec2::new(1.0, 2.0), Vec2::new(0.5, 0.0)));
    }

    #[test]
    fn noise_has_the_right_spread() {
        let mut rng = crate::rng::stream(2, crate::rng::Stream::Noise);
        let n = 20_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let (p, _) = sense(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::ZERO, 0.05, &mut rng);
            s += (p.x - 1.0) as f64;
            s2 += ((p.x - 1.0) as f64).powi(2);
        }
        let mean = s / n as f64;
        let sd = (s2 / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 0.002, "mean {mean}");
        assert!((sd - 0.05).abs() < 0.002, "sd {sd}");
    }
}
