//! Every match of a tournament: each pairing × scale × sweep point × instance, played twice with
//! colours swapped. A match's seed depends only on its instance seed and scale, so it does not
//! change with the job order, and both colours (and every sweep point) of an instance share the
//! same map: the colour swap and the sweep are paired comparisons.

use arena_results::{Colour, match_id};

use arena_world::rng::mix64;

use crate::Tournament;

/// One match to play.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScheduledMatch {
    /// Its key (`A|B|V<scale>|<sweep>|<instance>|<colour>`), unique in the tournament.
    pub id: String,
    /// Entrant A (index into the configuration's entrants).
    pub a: usize,
    /// Entrant B.
    pub b: usize,
    /// Agents per team.
    pub scale: u32,
    /// Sweep point index.
    pub sweep: usize,
    /// Instance seed.
    pub instance: u64,
    /// Which entrant plays blue.
    pub colour: Colour,
    /// The simulation seed.
    pub seed: u64,
}

impl ScheduledMatch {
    /// `(blue, red)` entrant indices.
    pub fn sides(&self) -> (usize, usize) {
        match self.colour {
            Colour::ABlue => (self.a, self.b),
            Colour::BBlue => (self.b, self.a),
        }
    }
}

/// The simulation seed of an instance at a scale.
pub fn match_seed(instance: u64, scale: u32) -> u64 {
    mix64(instance ^ mix64(0x5343_414c_4500 + u64::from(scale)))
}

/// The whole schedule, in a fixed order: sweep point, scale, instance, pairing, colour.
pub fn schedule(t: &Tournament) -> Vec<ScheduledMatch> {
    let names = t.entrant_names();
    let mut out = Vec::with_capacity(
        t.sweep.len() * t.config.scales.len() * t.instances.len() * t.pairings.len() * 2,
    );
    for (si, point) in t.sweep.iter().enumerate() {
        for &scale in &t.config.scales {
            for &instance in &t.instances {
                for &(a, b) in &t.pairings {
                    for colour in Colour::BOTH {
                        out.push(ScheduledMatch {
                            id: match_id(names[a], names[b], scale, &point.label, instance, colour),
                            a,
                            b,
                            scale,
                            sweep: si,
                            instance,
                            colour,
                            seed: match_seed(instance, scale),
                        });
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};

    use super::*;
    use crate::config::parse;

    const RR: &str = r#"
format = "round-robin"
mirror = true
scales = [3, 7, 20]
[seeds.evaluation]
start = 500
count = 5
[[sweep]]
param = "sensor_noise"
values = [0.0, 0.03]
[[entrants]]
name = "a"
plugin = "idle"
[[entrants]]
name = "b"
plugin = "rush"
[[entrants]]
name = "c"
plugin = "rush"
config = { speed = 1.0 }
"#;

    #[test]
    fn every_pairing_scale_seed_and_colour_exactly_once() {
        let t = parse(RR, "rr").expect("valid");
        let s = schedule(&t);
        // 3 pairs + 3 mirrors, 3 scales, 5 seeds, 2 sweep points, 2 colours.
        assert_eq!(s.len(), 6 * 3 * 5 * 2 * 2);
        let ids: BTreeSet<&str> = s.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(ids.len(), s.len(), "keys are unique");
        let mut seen: BTreeMap<(usize, usize, u32, usize, u64), Vec<Colour>> = BTreeMap::new();
        for m in &s {
            seen.entry((m.a, m.b, m.scale, m.sweep, m.instance))
                .or_default()
                .push(m.colour);
        }
        let mut expected = 0;
        for &(a, b) in &t.pairings {
            for &scale in &t.config.scales {
                for sweep in 0..t.sweep.len() {
                    for instance in 500..505 {
                        let colours = &seen[&(a, b, scale, sweep, instance)];
                        assert_eq!(colours, &vec![Colour::ABlue, Colour::BBlue]);
                        expected += 1;
                    }
                }
            }
        }
        assert_eq!(seen.len(), expected, "nothing outside the product");
    }

    #[test]
    fn colours_swap_sides_and_share_the_seed() {
        let t = parse(RR, "rr").expect("valid");
        let s = schedule(&t);
        for pair in s.chunks(2) {
            assert_eq!(pair[0].seed, pair[1].seed);
            assert_eq!(pair[0].sides(), (pair[1].sides().1, pair[1].sides().0));
            assert_eq!(pair[0].seed, match_seed(pair[0].instance, pair[0].scale));
        }
        // Different scales of the same instance get different seeds.
        assert_ne!(match_seed(500, 3), match_seed(500, 7));
    }

    #[test]
    fn gauntlet_candidate_is_always_a() {
        let text = RR.replace("mirror = true", "").replace(
            "format = \"round-robin\"",
            "format = \"gauntlet\"\ncandidates = [\"c\"]",
        );
        let t = parse(&text, "g").expect("valid");
        let s = schedule(&t);
        assert!(s.iter().all(|m| m.a == 2 && m.b != 2));
        assert_eq!(s.len(), 2 * 3 * 5 * 2 * 2);
    }
}
