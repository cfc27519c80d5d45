//! n matches stepped together (the vector environment): one flat array per quantity, laid out
//! `[match][team][slot]`, filled in Rust with no per-agent work in Python. A match that ends is
//! started again at once on the next seed (its final step's rewards and flags are in the arrays
//! of that step; the observations are already the new match's first ones).

use rayon::prelude::*;

use learning::obs::OBS_DIM;
use plugins_sdk::{EndReason, Side, Winner};

use crate::episode::{ACTION_DIM, EnvSpec, Episode, EpisodeError};

/// Per match, how its last step ended it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ended {
    /// The match ended this step (and was reset).
    pub done: bool,
    /// +1: the first team played from outside won, −1 it lost, 0 draw (only when done).
    pub result: i8,
    /// Steps the match lasted (only when done).
    pub steps: u32,
    /// 0 elimination, 1 mutual elimination, 2 step limit, 3 forfeit (only when done).
    pub reason: u8,
}

/// n episodes of one [`EnvSpec`] and the flat arrays of their last step.
pub struct Batch {
    episodes: Vec<Episode>,
    autoreset: bool,
    next_seed: u64,
    slots: usize,
    teams: usize,
    /// Observations, `[match][slot][OBS_DIM]`.
    pub obs: Vec<f32>,
    /// Alive now, `[match][slot]`.
    pub alive: Vec<bool>,
    /// Rewards of the last step.
    pub reward: Vec<f32>,
    /// Done by elimination (own or the match's).
    pub terminated: Vec<bool>,
    /// Done by the step limit.
    pub truncated: Vec<bool>,
    /// Kills of the last step.
    pub kills: Vec<u32>,
    /// Collision events of the last step.
    pub collided: Vec<bool>,
    /// R_l terms of the last step.
    pub r_l: Vec<f32>,
    /// Per match and team: r_env of the last step, `[match][team]`.
    pub r_env: Vec<f32>,
    /// Per match.
    pub ended: Vec<Ended>,
}

fn reason_code(r: EndReason) -> u8 {
    match r {
        EndReason::Elimination => 0,
        EndReason::MutualElimination => 1,
        EndReason::StepLimit => 2,
        EndReason::Forfeit => 3,
    }
}

impl Batch {
    /// `n` episodes of `spec`; `autoreset` restarts an ended match on the next seed.
    pub fn new(n: usize, spec: EnvSpec, autoreset: bool) -> Batch {
        let slots = spec.slots();
        let teams = spec.teams().len();
        Batch {
            teams,
            episodes: (0..n).map(|_| Episode::new(spec.clone())).collect(),
            autoreset,
            next_seed: 0,
            slots,
            obs: vec![0.0; n * slots * OBS_DIM],
            alive: vec![false; n * slots],
            reward: vec![0.0; n * slots],
            terminated: vec![false; n * slots],
            truncated: vec![false; n * slots],
            kills: vec![0; n * slots],
            collided: vec![false; n * slots],
            r_l: vec![0.0; n * slots],
            r_env: vec![0.0; n * teams],
            ended: vec![Ended::default(); n],
        }
    }

    /// The episodes.
    pub fn episodes(&self) -> &[Episode] {
        &self.episodes
    }

    /// Teams played from outside per match.
    pub fn teams(&self) -> usize {
        self.teams
    }

    /// Agent slots per match (teams × N).
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Starts match i on seed `seed + i`; later matches take `seed + n`, `seed + n + 1`, … in
    /// the order they end (lowest index first within a step).
    pub fn reset(&mut self, seed: u64) -> Result<(), EpisodeError> {
        self.episodes
            .par_iter_mut()
            .enumerate()
            .try_for_each(|(i, e)| e.reset(seed + i as u64).map(|_| ()))?;
        self.next_seed = seed + self.episodes.len() as u64;
        self.ended.fill(Ended::default());
        for i in 0..self.episodes.len() {
            self.gather(i);
        }
        Ok(())
    }

    /// Steps every match with `actions` (`[match][slot][ACTION_DIM]`).
    pub fn step(&mut self, actions: &[f32]) -> Result<(), EpisodeError> {
        let per = self.slots * ACTION_DIM;
        let expected = per * self.episodes.len();
        if actions.len() != expected {
            return Err(EpisodeError::ActionShape {
                expected,
                got: actions.len(),
            });
        }
        self.episodes
            .par_iter_mut()
            .zip(actions.par_chunks(per.max(1)))
            .try_for_each(|(e, a)| e.step(a).map(|_| ()))?;
        for i in 0..self.episodes.len() {
            self.gather(i);
            let data = self.episodes[i].data();
            self.ended[i] = match data.outcome {
                Some(o) => {
                    let first = self.episodes[i].teams()[0];
                    Ended {
                        done: true,
                        result: match o.winner {
                            Winner::Draw => 0,
                            Winner::Blue if first == Side::Blue => 1,
                            Winner::Red if first == Side::Red => 1,
                            _ => -1,
                        },
                        steps: data.step,
                        reason: reason_code(o.reason),
                    }
                }
                None => Ended::default(),
            };
            if self.ended[i].done && self.autoreset {
                let seed = self.next_seed;
                self.next_seed += 1;
                self.episodes[i].reset(seed)?;
                let (s, k) = (self.slots, i * self.slots);
                let d = self.episodes[i].data();
                self.obs[k * OBS_DIM..(k + s) * OBS_DIM].copy_from_slice(&d.obs);
                self.alive[k..k + s].copy_from_slice(&d.alive);
            }
        }
        Ok(())
    }

    fn gather(&mut self, i: usize) {
        let (s, k) = (self.slots, i * self.slots);
        let d = self.episodes[i].data();
        self.obs[k * OBS_DIM..(k + s) * OBS_DIM].copy_from_slice(&d.obs);
        self.alive[k..k + s].copy_from_slice(&d.alive);
        self.reward[k..k + s].copy_from_slice(&d.reward);
        self.terminated[k..k + s].copy_from_slice(&d.terminated);
        self.truncated[k..k + s].copy_from_slice(&d.truncated);
        self.kills[k..k + s].copy_from_slice(&d.kills);
        self.collided[k..k + s].copy_from_slice(&d.collided);
        self.r_l[k..k + s].copy_from_slice(&d.r_l);
        let t = self.teams;
        self.r_env[i * t..(i + 1) * t].copy_from_slice(&d.r_env);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::Params;

    #[test]
    fn ended_matches_restart_on_the_next_seeds() {
        let mut b = Batch::new(2, EnvSpec::both(3, Params::default()), true);
        b.reset(10).expect("reset");
        let seeds = |b: &Batch| b.episodes().iter().map(Episode::seed).collect::<Vec<_>>();
        assert_eq!(seeds(&b), vec![10, 11]);
        // Standing still ends by the step limit: both at once, reset on 12 and 13.
        let zeros = vec![-1.0; 2 * b.slots() * ACTION_DIM];
        let mut ended = 0;
        for _ in 0..Params::default().max_steps {
            b.step(&zeros).expect("step");
            if b.ended.iter().any(|e| e.done) {
                ended += 1;
                assert!(b.ended.iter().all(|e| e.done && e.reason == 2));
                assert!(b.truncated.iter().all(|&t| t));
                break;
            }
        }
        assert_eq!(ended, 1);
        assert_eq!(seeds(&b), vec![12, 13]);
        assert!(
            b.alive.iter().all(|&a| a),
            "the new matches' agents are all alive"
        );
    }
}
