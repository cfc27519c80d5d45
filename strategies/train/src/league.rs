//! A league (issue 18): frozen snapshots of the learner beside the fixed opponents.
//!
//! At every validation point the trainer saves the current actor and it joins the league (the
//! newest [`LeagueState::add`]'s `size` kept). Each pair of episodes (the same instance in both
//! colours) picks its opponent among the fixed ones and the snapshots with prioritised
//! fictitious self-play weights `(1 − s)² + FLOOR`, where `s` is the learner's score (win 1,
//! draw ½, loss 0) over its last [`WINDOW`] training episodes against that opponent ([`PRIOR`]
//! before any): opponents that still beat the learner are met more often, none is dropped.
//! The draw is seeded by the run's seed and the pair's index, so a run (and a resumed run) is
//! fixed by its seed.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Training episodes per opponent that its score is averaged over.
pub const WINDOW: usize = 20;
/// The score assumed against an opponent not met yet.
pub const PRIOR: f64 = 0.5;
/// Weight every opponent keeps however well the learner does against it.
pub const FLOOR: f64 = 0.05;

/// One snapshot of the learner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Its name in the logs and scores (`self@<episode>`).
    pub name: String,
    /// Its actor weights (manifest beside it).
    pub weights: PathBuf,
}

/// What the league holds between episodes (checkpointed with the run).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LeagueState {
    /// The snapshots, oldest first.
    pub members: Vec<Member>,
    /// The learner's recent training scores per opponent name, oldest first.
    pub scores: Vec<(String, Vec<f64>)>,
}

impl LeagueState {
    /// Adds a snapshot, dropping the oldest beyond `size` (and its scores); returns the dropped
    /// one.
    pub fn add(&mut self, member: Member, size: usize) -> Option<Member> {
        self.members.push(member);
        let dropped = (self.members.len() > size.max(1)).then(|| self.members.remove(0))?;
        self.scores.retain(|(n, _)| *n != dropped.name);
        Some(dropped)
    }

    /// Records the learner's score (1 win, ½ draw, 0 loss) in one episode against `name`.
    pub fn record(&mut self, name: &str, score: f64) {
        let i = match self.scores.iter().position(|(n, _)| n == name) {
            Some(i) => i,
            None => {
                self.scores.push((name.to_owned(), Vec::new()));
                self.scores.len() - 1
            }
        };
        let s = &mut self.scores[i].1;
        s.push(score);
        if s.len() > WINDOW {
            s.remove(0);
        }
    }

    /// The learner's mean recent score against `name` ([`PRIOR`] before any).
    pub fn score(&self, name: &str) -> f64 {
        match self.scores.iter().find(|(n, _)| n == name) {
            Some((_, s)) if !s.is_empty() => s.iter().sum::<f64>() / s.len() as f64,
            _ => PRIOR,
        }
    }

    /// The sampling weight of each of `names`.
    pub fn weights(&self, names: &[String]) -> Vec<f64> {
        names
            .iter()
            .map(|n| (1.0 - self.score(n)).powi(2) + FLOOR)
            .collect()
    }

    /// The index into `names` that episode pair `pair` of a run seeded `seed` plays.
    pub fn pick(&self, names: &[String], seed: u64, pair: u64) -> usize {
        let w = self.weights(names);
        let total: f64 = w.iter().sum();
        let mut rng = ChaCha8Rng::seed_from_u64(
            seed ^ pair.wrapping_add(1).wrapping_mul(0xD1B5_4A32_D192_ED03),
        );
        let mut x = rng.random::<f64>() * total;
        for (i, wi) in w.iter().enumerate() {
            if x < *wi {
                return i;
            }
            x -= wi;
        }
        names.len().saturating_sub(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn member(ep: u64) -> Member {
        Member {
            name: format!("self@{ep}"),
            weights: PathBuf::from(format!("ep{ep}.safetensors")),
        }
    }

    #[test]
    fn keeps_the_newest_snapshots() {
        let mut l = LeagueState::default();
        assert_eq!(l.add(member(1), 2), None);
        assert_eq!(l.add(member(2), 2), None);
        l.record("self@1", 0.0);
        l.record("self@2", 1.0);
        assert_eq!(l.add(member(3), 2), Some(member(1)));
        assert_eq!(l.members, vec![member(2), member(3)]);
        let scored: Vec<&str> = l.scores.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(scored, ["self@2"], "a dropped snapshot's scores go with it");
    }

    #[test]
    fn scores_are_a_moving_window_with_a_prior() {
        let mut l = LeagueState::default();
        assert_eq!(l.score("rush"), PRIOR);
        for _ in 0..WINDOW {
            l.record("rush", 0.0);
        }
        l.record("rush", 1.0);
        assert!((l.score("rush") - 1.0 / WINDOW as f64).abs() < 1e-12);
        assert_eq!(l.scores[0].1.len(), WINDOW);
    }

    #[test]
    fn opponents_that_still_win_are_met_more_often_and_the_draw_is_seeded() {
        let mut l = LeagueState::default();
        let names = vec!["idle".to_owned(), "rush".to_owned()];
        for _ in 0..WINDOW {
            l.record("idle", 1.0);
            l.record("rush", 0.0);
        }
        let w = l.weights(&names);
        assert!((w[0] - FLOOR).abs() < 1e-12 && (w[1] - 1.0 - FLOOR).abs() < 1e-12);
        let picks: Vec<usize> = (0..400).map(|p| l.pick(&names, 7, p)).collect();
        let rush = picks.iter().filter(|&&i| i == 1).count();
        assert!(
            (340..400).contains(&rush),
            "rush has 1.05/1.10 of the weight: {rush}/400"
        );
        assert!(picks.contains(&0), "idle keeps its floor");
        let again: Vec<usize> = (0..400).map(|p| l.pick(&names, 7, p)).collect();
        assert_eq!(picks, again, "seeded");
        let other: Vec<usize> = (0..400).map(|p| l.pick(&names, 8, p)).collect();
        assert_ne!(picks, other, "another seed, another draw");
    }
}
