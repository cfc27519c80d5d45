//! SPEC §4: sector attacks and the outcome rules.

use plugins_sdk::Side;
use serde::{Deserialize, Serialize};

use crate::math::{Vec2, to_sdk};

/// Whether `target` lies in the attack sector of a shooter at `pos` facing `heading`:
/// [`plugins_sdk::in_sector`] (the one definition, shared with the plugins) on the arena's
/// vectors. Within `radius` and within `half_angle` of the heading, both bounds inclusive (the
/// angle with a 1e-6 tolerance on its cosine); a target at the shooter's own position counts
/// as inside.
#[inline]
pub fn in_sector(pos: Vec2, heading: f32, target: Vec2, radius: f32, half_angle: f32) -> bool {
    plugins_sdk::in_sector(to_sdk(pos), heading, to_sdk(target), radius, half_angle)
}

/// One shot fired this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shot {
    /// The shooter's team.
    pub side: Side,
    /// Shooter id.
    pub shooter: u32,
    /// Target id (in the other team).
    pub target: u32,
    /// Whether it hit (and eliminated the target).
    pub hit: bool,
}

/// Who won and why a match ended: one definition in the SDK, shared with the host and the
/// results files.
pub use plugins_sdk::{EndReason, Winner};

/// A decided outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Outcome {
    /// Who won.
    pub winner: Winner,
    /// Why the match ended.
    pub reason: EndReason,
}

/// The outcome after a step, if the match is over: `alive` is indexed by side, `steps_done`
/// counts completed steps.
pub fn outcome(alive: [usize; 2], steps_done: u32, max_steps: u32) -> Option<Outcome> {
    let [b, r] = alive;
    let o = |winner, reason| Some(Outcome { winner, reason });
    match (b, r) {
        (0, 0) => o(Winner::Draw, EndReason::MutualElimination),
        (_, 0) => o(Winner::Blue, EndReason::Elimination),
        (0, _) => o(Winner::Red, EndReason::Elimination),
        _ if steps_done >= max_steps => {
            let w = match b.cmp(&r) {
                std::cmp::Ordering::Greater => Winner::Blue,
                std::cmp::Ordering::Less => Winner::Red,
                std::cmp::Ordering::Equal => Winner::Draw,
            };
            o(w, EndReason::StepLimit)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_4;

    #[test]
    fn sector_edges() {
        let p = Vec2::new(5.0, 5.0);
        // Straight ahead, at the radius: inside.
        assert!(in_sector(p, 0.0, p + Vec2::new(1.0, 0.0), 1.0, FRAC_PI_4));
        // Just beyond the radius: outside.
        assert!(!in_sector(
            p,
            0.0,
            p + Vec2::new(1.001, 0.0),
            1.0,
            FRAC_PI_4
        ));
        // Exactly on the 45° edge: inside; a little beyond: outside.
        let edge = Vec2::new(FRAC_PI_4.cos(), FRAC_PI_4.sin()) * 0.9;
        assert!(in_sector(p, 0.0, p + edge, 1.0, FRAC_PI_4));
        assert!(!in_sector(p, 0.0, p + Vec2::new(0.3, 0.5), 1.0, FRAC_PI_4));
        // Behind: outside.
        assert!(!in_sector(p, 0.0, p + Vec2::new(-0.5, 0.0), 1.0, FRAC_PI_4));
        // Heading wraps around ±π.
        assert!(in_sector(
            p,
            std::f32::consts::PI,
            p + Vec2::new(-0.5, 0.01),
            1.0,
            FRAC_PI_4
        ));
        assert!(in_sector(
            p,
            -std::f32::consts::PI,
            p + Vec2::new(-0.5, -0.01),
            1.0,
            FRAC_PI_4
        ));
        // Coincident target counts.
        assert!(in_sector(p, 1.0, p, 1.0, FRAC_PI_4));
    }

    #[test]
    fn outcome_rules() {
        assert_eq!(
            outcome([0, 0], 10, 300).map(|o| o.winner),
            Some(Winner::Draw)
        );
        assert_eq!(
            outcome([2, 0], 10, 300),
            Some(Outcome {
                winner: Winner::Blue,
                reason: EndReason::Elimination
            })
        );
        assert_eq!(
            outcome([0, 1], 10, 300).map(|o| o.winner),
            Some(Winner::Red)
        );
        assert_eq!(outcome([2, 3], 299, 300), None);
        assert_eq!(
            outcome([2, 3], 300, 300),
            Some(Outcome {
                winner: Winner::Red,
                reason: EndReason::StepLimit
            })
        );
        assert_eq!(
            outcome([3, 3], 300, 300).map(|o| o.winner),
            Some(Winner::Draw)
        );
        assert_eq!(
            outcome([4, 3], 300, 300).map(|o| o.winner),
            Some(Winner::Blue)
        );
    }
}
