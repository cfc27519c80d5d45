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

/// Wraps an angle to [−π, π], keeping [−π, π] as it is: the SDK's definition, the one the
/// plugins get.
pub use plugins_sdk::wrap_angle;
