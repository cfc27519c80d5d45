//! The one place that names the concrete vector type and converts to and from the SDK's.

use plugins_sdk::Vec2f;

/// The vector type of the whole arena (glam's, the one parry2d uses).
pub use glam::Vec2;

/// SDK vector → glam vector.
#[inline]
pub fn to_glam(v: Vec2f) -> Vec2 {
    Vec2::new(v.x, v.y)
}

/// glam vector → SDK vector.
#[inline]
pub fn to_sdk(v: Vec2) -> Vec2f {
    Vec2f::new(v.x, v.y)
}

/// Unit vector of heading `psi`.
#[inline]
pub fn unit(psi: f32) -> Vec2 {
    let (s, c) = psi.sin_cos();
    Vec2::new(c, s)
}

/// Wraps an angle to [−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    if (-PI..=PI).contains(&a) {
        return a;
    }
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w < -PI { w + TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::PI;

    #[test]
    fn wrap_angle_stays_in_range() {
        for k in -50..50 {
            let a = k as f32 * 0.77;
            let w = wrap_angle(a);
            assert!((-PI..=PI).contains(&w), "{a} -> {w}");
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-3
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-3
            );
        }
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(3.0 * PI).abs() - PI).abs() < 1e-5);
    }
}
