//! Parallel rollouts: K episodes played at once on a rayon pool, each by a [`Frozen`] copy of
//! the networks taken when the K start (with its own random stream, seeded by the run's seed and
//! the episode's index), which records what the episode would have handed the learners. The
//! records are then applied to the learners on the calling thread in episode order
//! ([`apply`]), with the same updates per team step as the live loop. A run is therefore
//! determined by its seed and K, whatever the number of threads; it differs from the live loop
//! (K = 0) in that the networks an episode plays with lag the updates by up to K episodes.

use learning::dqn::{DqnTransition, masked_argmax};
use learning::hrl::{HrlSubgoals, LowerLayout};
use learning::maddpg::{Actor, TeamTransition};
use learning::mlp::{Head, Mlp, rows, to_vec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::hrl::Learners;
use crate::hrl_episode::{Brain, Live};
use crate::imitation::FitStats;

/// What an episode handed its brain, in order.
enum Event {
    Upper(DqnTransition),
    Decided,
    Lower(TeamTransition),
    LowerLabel(Vec<f32>, [f32; 2], bool),
    UpperLabel(Vec<f32>, Vec<bool>, usize),
}

/// Frozen copies of both networks that play one episode and record what it gives.
pub(crate) struct Frozen {
    upper: Mlp,
    lower: Actor,
    upper_dim: usize,
    subgoals: HrlSubgoals,
    epsilon: f32,
    sigma: f32,
    rng: ChaCha8Rng,
    events: Vec<Event>,
    fit: FitStats,
    explores: u64,
    perturbs: u64,
}

impl Frozen {
    /// Copies of `l`'s networks and its exploration rates now; `seed` fixes the episode's own
    /// exploration and mixing draws.
    pub(crate) fn new(l: &Learners, seed: u64) -> Self {
        Self {
            upper: l.upper.network().clone(),
            lower: l.lower.actor(),
            upper_dim: l.upper.cfg.obs_dim,
            subgoals: l.subgoals,
            epsilon: l.upper.epsilon(),
            sigma: l.lower.noise(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            events: Vec::new(),
            fit: FitStats::default(),
            explores: 0,
            perturbs: 0,
        }
    }
}

/// The random stream of episode `ep` of a run seeded `seed`.
pub(crate) fn episode_seed(seed: u64, ep: u64) -> u64 {
    seed ^ ep.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

impl Brain for Frozen {
    fn lower_layout(&self) -> LowerLayout {
        LowerLayout::from_dim(self.lower.net.input_dim()).unwrap_or_default()
    }
    fn subgoals(&self) -> HrlSubgoals {
        self.subgoals
    }
    fn upper_greedy(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        let q = to_vec(self.upper.forward(
            rows(obs.to_vec(), 1, self.upper_dim, self.lower.device()),
            Head::Linear,
        ));
        masked_argmax(&q, mask)
    }
    fn upper_explore(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        self.explores += 1;
        let allowed: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
        if allowed.is_empty() {
            return None;
        }
        if self.rng.random::<f32>() < self.epsilon {
            Some(allowed[self.rng.random_range(0..allowed.len())])
        } else {
            self.upper_greedy(obs, mask)
        }
    }
    fn lower_greedy(&mut self, obs: &[f32], n: usize) -> Vec<f32> {
        self.lower.act(obs, n)
    }
    fn lower_perturb(&mut self, mut a: Vec<f32>) -> Vec<f32> {
        self.perturbs += 1;
        if self.sigma > 0.0
            && let Ok(normal) = Normal::new(0.0f32, self.sigma)
        {
            for x in &mut a {
                *x = (*x + normal.sample(&mut self.rng)).clamp(-1.0, 1.0);
            }
        }
        a
    }
    fn coin(&mut self, beta: f32) -> bool {
        beta > 0.0 && self.rng.random::<f32>() < beta
    }
    fn fit(&mut self) -> &mut FitStats {
        &mut self.fit
    }
    fn upper_transition(&mut self, t: DqnTransition) {
        self.events.push(Event::Upper(t));
    }
    fn decided(&mut self) {
        self.events.push(Event::Decided);
    }
    fn lower_transition(&mut self, t: TeamTransition) {
        self.events.push(Event::Lower(t));
    }
    fn lower_label(&mut self, obs: &[f32], target: [f32; 2], engaged: bool) {
        self.events
            .push(Event::LowerLabel(obs.to_vec(), target, engaged));
    }
    fn upper_label(&mut self, obs: &[f32], mask: &[bool], label: usize) {
        self.events
            .push(Event::UpperLabel(obs.to_vec(), mask.to_vec(), label));
    }
}

/// Hands what `f` recorded to `live` in order (stores, updates and imitation steps as the live
/// loop would have made them), advances the learners' exploration schedules by the draws the
/// episode made and adds its fit to the teacher.
pub(crate) fn apply(f: Frozen, live: &mut Live<'_>) {
    live.l.upper.explore_steps += f.explores;
    live.l.lower.explore_steps += f.perturbs;
    live.fit().add(&f.fit);
    for e in f.events {
        match e {
            Event::Upper(t) => live.upper_transition(t),
            Event::Decided => live.decided(),
            Event::Lower(t) => live.lower_transition(t),
            Event::LowerLabel(o, t, e) => live.lower_label(&o, t, e),
            Event::UpperLabel(o, m, l) => live.upper_label(&o, &m, l),
        }
    }
}
