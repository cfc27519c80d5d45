//! The actor's output and the command it stands for (paper eq. 6).
//!
//! The actor ends in tanh, so its two outputs `u = (u₀, u₁)` lie in [−1, 1]. They map to
//! speed `‖v‖ = (u₀ + 1)/2 · max_speed` ∈ [0, max_speed] and to a heading *relative to the
//! agent's current heading*, `ψ' = ψ + π·u₁` wrapped to [−π, π]: the observation is in the
//! agent's own frame, so the action is too (u₁ = 0 keeps the course), and every absolute
//! heading in [−π, π] is reachable.

use std::f32::consts::PI;

/// Outputs of the actor per agent: `u = (u₀, u₁)`.
pub const ACTION_DIM: usize = 2;

/// Wraps an angle to [−π, π], [−π, π] kept as it is: the SDK's definition, the arena's own
/// wrap of commanded headings.
pub use plugins_sdk::wrap_angle;

/// Speed and absolute heading of the actor output `u` for an agent heading `psi`.
pub fn to_command(u: [f32; 2], psi: f32, max_speed: f32) -> (f32, f32) {
    let u0 = u[0].clamp(-1.0, 1.0);
    let u1 = u[1].clamp(-1.0, 1.0);
    let speed = 0.5 * (u0 + 1.0) * max_speed;
    (speed, wrap_angle(psi + PI * u1))
}

/// The actor output that stands for `speed` and absolute `heading` (inverse of [`to_command`]).
pub fn from_command(speed: f32, heading: f32, psi: f32, max_speed: f32) -> [f32; 2] {
    let u0 = (2.0 * speed / max_speed.max(1e-6) - 1.0).clamp(-1.0, 1.0);
    let u1 = wrap_angle(heading - psi) / PI;
    [u0, u1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_and_round_trip() {
        assert_eq!(to_command([-1.0, 0.0], 0.5, 2.0), (0.0, 0.5));
        let (s, h) = to_command([1.0, 0.5], 0.0, 2.0);
        assert_eq!(s, 2.0);
        assert!((h - PI / 2.0).abs() < 1e-6);
        let (_, h) = to_command([0.0, 0.75], 3.0, 2.0);
        assert!((-PI..=PI).contains(&h));
        let u = from_command(1.2, -2.0, 1.0, 2.0);
        let (s, h) = to_command(u, 1.0, 2.0);
        assert!((s - 1.2).abs() < 1e-5 && (h + 2.0).abs() < 1e-5);
    }
}
