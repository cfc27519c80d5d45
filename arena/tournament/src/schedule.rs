//! Every match of a tournament: each pairing × scale × sweep point × instance, played twice with
//! colours swapped. A match's seed depends only on its instance seed and scale, so it does not
//! change with the job order, and both colours (and every sweep point) of an instance share the
//! same map: the colour swap and the sweep are paired comparisons.

use std::{cmp::Reverse, collections::BinaryHeap};

use arena_results::{Colour, Shard, match_id};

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

/// The expected cost of a match relative to others: perception, combat and most strategies
/// grow with the square of the agents per team, so a V20 match weighs 44 V3 matches.
pub fn expected_cost(m: &ScheduledMatch) -> u64 {
    u64::from(m.scale) * u64::from(m.scale)
}

/// The shard (0-based) of each match of `all`, for `count` shards: matches in decreasing
/// [`expected_cost`] (ties by match id) each go to the shard with the least cost so far (ties
/// to the lowest index). A pure function of the match ids and scales, so every shard of a
/// tournament computes the same partition on its own, and the shards' costs differ by at most
/// one match's.
pub fn shard_assignment(all: &[ScheduledMatch], count: u32) -> Vec<u32> {
    let count = count.max(1);
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&i, &j| {
        expected_cost(&all[j])
            .cmp(&expected_cost(&all[i]))
            .then_with(|| all[i].id.cmp(&all[j].id))
    });
    let mut loads: BinaryHeap<(Reverse<u64>, Reverse<u32>)> =
        (0..count).map(|k| (Reverse(0), Reverse(k))).collect();
    let mut out = vec![0; all.len()];
    for i in order {
        if let Some((Reverse(load), Reverse(k))) = loads.pop() {
            out[i] = k;
            loads.push((Reverse(load + expected_cost(&all[i])), Reverse(k)));
        }
    }
    out
}

/// The matches of `all` that shard `shard` plays (in schedule order); `None` is all of them.
pub fn slice(all: &[ScheduledMatch], shard: Option<Shard>) -> Vec<ScheduledMatch> {
    match shard {
        None => all.to_vec(),
        Some(s) => all
            .iter()
            .zip(shard_assignment(all, s.count))
            .filter(|(_, k)| *k == s.index)
            .map(|(m, _)| m.clone())
            .collect(),
    }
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
    fn shards_partition_the_schedule_with_balanced_cost() {
        let t = parse(RR, "rr").expect("valid");
        let all = schedule(&t);
        let total: u64 = all.iter().map(expected_cost).sum();
        let max_cost = all.iter().map(expected_cost).max().unwrap_or(0);
        for n in [1u32, 2, 3, 7] {
            let mut seen = BTreeSet::new();
            let mut costs = Vec::new();
            for k in 0..n {
                let part = slice(&all, Some(Shard { index: k, count: n }));
                costs.push(part.iter().map(expected_cost).sum::<u64>());
                for m in part {
                    assert!(seen.insert(m.id), "a match in two shards");
                }
            }
            assert_eq!(seen.len(), all.len(), "every match in some shard ({n})");
            assert_eq!(costs.iter().sum::<u64>(), total);
            let (lo, hi) = (costs.iter().min(), costs.iter().max());
            assert!(
                hi.zip(lo).is_some_and(|(h, l)| h - l <= max_cost),
                "{n} shards: costs {costs:?}"
            );
        }
        // The same partition whatever the schedule's order.
        let mut rev = all.clone();
        rev.reverse();
        let s = Shard { index: 1, count: 3 };
        let a: BTreeSet<String> = slice(&all, Some(s)).into_iter().map(|m| m.id).collect();
        let b: BTreeSet<String> = slice(&rev, Some(s)).into_iter().map(|m| m.id).collect();
        assert_eq!(a, b);
        assert_eq!(slice(&all, None), all);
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
