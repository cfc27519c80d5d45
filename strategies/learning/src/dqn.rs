//! Double DQN with a target network and action masking (paper eq. 20–21), for the HRL upper
//! layer's discrete task choice.
//!
//! Double DQN: the online network picks the next action, the target network values it,
//! `y = r + γ (1 − done) Q'(s', argmax_{a ∈ mask(s')} Q(s', a))`. Masked actions are never chosen,
//! neither when acting nor in the target. The target network follows by polyak averaging τ.

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::Device;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::mlp::{HIDDEN, Head, Mlp, rows, to_vec};
use crate::replay::Replay;
use crate::store::{StoreError, load_weights, save_weights};
use std::path::Path;

/// Counters and random-stream position of a learner (checkpoint).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct DqnState {
    config: DqnConfig,
    explore_steps: u64,
    updates: u64,
    rng_seed: [u8; 32],
    rng_stream: u64,
    rng_word_pos: String,
}

fn optimizer(cfg: &DqnConfig) -> ModuleOptimizer {
    crate::mlp::adam(cfg.adam_epsilon, cfg.grad_clip)
}

/// Hyper-parameters (SPEC §8 defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DqnConfig {
    /// Observation width.
    pub obs_dim: usize,
    /// Number of discrete actions.
    pub actions: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Learning rate.
    pub lr: f64,
    /// Discount γ.
    pub gamma: f32,
    /// Polyak factor of the target network.
    pub tau: f32,
    /// Mini-batch.
    pub batch: usize,
    /// Replay capacity.
    pub buffer: usize,
    /// ε of ε-greedy at the start.
    pub epsilon_start: f32,
    /// ε after `epsilon_decay_steps`.
    pub epsilon_end: f32,
    /// Steps (calls of [`Dqn::explore`]) over which ε decays linearly.
    pub epsilon_decay_steps: u64,
    /// Transitions in the buffer before updates start.
    pub warmup: usize,
    /// Per-tensor gradient norm clip.
    pub grad_clip: Option<f32>,
    /// Adam ε.
    pub adam_epsilon: f32,
}

impl DqnConfig {
    /// SPEC §8 settings for `obs_dim` inputs and `actions` outputs.
    pub fn new(obs_dim: usize, actions: usize) -> Self {
        Self {
            obs_dim,
            actions,
            hidden: HIDDEN.to_vec(),
            lr: 1e-3,
            gamma: 0.99,
            tau: 0.01,
            batch: 64,
            buffer: 100_000,
            epsilon_start: 1.0,
            epsilon_end: 0.05,
            epsilon_decay_steps: 20_000,
            warmup: 64,
            grad_clip: Some(10.0),
            adam_epsilon: 1e-8,
        }
    }
}

/// One transition.
#[derive(Clone, Debug, PartialEq)]
pub struct DqnTransition {
    /// Observation.
    pub obs: Vec<f32>,
    /// Action taken.
    pub action: usize,
    /// Reward.
    pub reward: f32,
    /// Next observation.
    pub next_obs: Vec<f32>,
    /// Which actions are allowed in the next state.
    pub next_mask: Vec<bool>,
    /// Terminal: no bootstrap.
    pub done: bool,
}

/// The index of the largest value among the allowed ones (`None` if none is allowed).
/// Ties go to the lowest index.
pub fn masked_argmax(q: &[f32], mask: &[bool]) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, (&v, &ok)) in q.iter().zip(mask).enumerate() {
        if ok && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    best.map(|(i, _)| i)
}

/// Double DQN learner.
pub struct Dqn {
    /// Hyper-parameters.
    pub cfg: DqnConfig,
    q: Mlp,
    target: Mlp,
    infer: Mlp,
    opt: ModuleOptimizer,
    replay: Replay<DqnTransition>,
    rng: ChaCha8Rng,
    dev: Device,
    plain: Device,
    /// Calls of [`Dqn::explore`].
    pub explore_steps: u64,
    /// Updates done.
    pub updates: u64,
}

impl std::fmt::Debug for Dqn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dqn")
            .field("cfg", &self.cfg)
            .field("updates", &self.updates)
            .finish_non_exhaustive()
    }
}

impl Dqn {
    /// A learner whose network is drawn from `seed`.
    pub fn new(cfg: DqnConfig, seed: u64) -> Self {
        let plain = Device::flex();
        let dev = plain.clone().autodiff();
        let mut init = ChaCha8Rng::seed_from_u64(seed);
        let q = Mlp::new(cfg.obs_dim, &cfg.hidden, cfg.actions, &dev, &mut init);
        let target = q.valid();
        let infer = q.valid();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        let opt = optimizer(&cfg);
        Self {
            replay: Replay::new(cfg.buffer),
            cfg,
            q,
            target,
            infer,
            opt,
            rng,
            dev,
            plain,
            explore_steps: 0,
            updates: 0,
        }
    }

    /// The online network without gradients (for saving and inference).
    pub fn network(&self) -> &Mlp {
        &self.infer
    }

    /// Replaces the online, target and inference networks (e.g. to evaluate saved weights).
    pub fn set_network(&mut self, q: Mlp) {
        self.q = q.to_device(&self.dev).train();
        self.target = self.q.valid();
        self.infer = self.q.valid();
    }

    /// Writes the online and target networks (safetensors), the optimiser state (burnpack) and
    /// the counters and random-stream position (JSON) into `dir`, with file names starting with
    /// `prefix`. The replay buffer is not saved (a resumed run refills it).
    pub fn save_checkpoint(&self, dir: &Path, prefix: &str) -> Result<(), StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Io {
            path: dir.to_owned(),
            source,
        })?;
        save_weights(&self.infer, &dir.join(format!("{prefix}q.safetensors")))?;
        save_weights(
            &self.target,
            &dir.join(format!("{prefix}q_target.safetensors")),
        )?;
        let opt = format!("{prefix}q_optim.bpk");
        self.opt
            .save(dir.join(&opt))
            .map_err(|e| StoreError::Weights {
                what: dir.join(&opt).display().to_string(),
                message: format!("{e:?}"),
            })?;
        let state = DqnState {
            config: self.cfg.clone(),
            explore_steps: self.explore_steps,
            updates: self.updates,
            rng_seed: self.rng.get_seed(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos().to_string(),
        };
        let path = dir.join(format!("{prefix}dqn.json"));
        let text = serde_json::to_string_pretty(&state).map_err(|source| StoreError::Manifest {
            path: path.clone(),
            source,
        })?;
        std::fs::write(&path, text).map_err(|source| StoreError::Io { path, source })
    }

    /// Restores what [`Dqn::save_checkpoint`] wrote with the same `prefix` (the configuration in
    /// the checkpoint wins).
    pub fn load_checkpoint(&mut self, dir: &Path, prefix: &str) -> Result<(), StoreError> {
        let path = dir.join(format!("{prefix}dqn.json"));
        let text = std::fs::read_to_string(&path).map_err(|source| StoreError::Io {
            path: path.clone(),
            source,
        })?;
        let st: DqnState = serde_json::from_str(&text).map_err(|source| StoreError::Manifest {
            path: path.clone(),
            source,
        })?;
        let c = st.config.clone();
        let q = load_weights(
            &dir.join(format!("{prefix}q.safetensors")),
            c.obs_dim,
            &c.hidden,
            c.actions,
            &self.dev,
        )?;
        let target = load_weights(
            &dir.join(format!("{prefix}q_target.safetensors")),
            c.obs_dim,
            &c.hidden,
            c.actions,
            &self.plain,
        )?;
        let opt = format!("{prefix}q_optim.bpk");
        self.opt = optimizer(&c)
            .load(dir.join(&opt))
            .map_err(|e| StoreError::Weights {
                what: dir.join(&opt).display().to_string(),
                message: format!("{e:?}"),
            })?;
        self.cfg = c;
        self.q = q;
        self.infer = self.q.valid();
        self.target = target;
        self.explore_steps = st.explore_steps;
        self.updates = st.updates;
        let mut rng = ChaCha8Rng::from_seed(st.rng_seed);
        rng.set_stream(st.rng_stream);
        rng.set_word_pos(st.rng_word_pos.parse().unwrap_or(0));
        self.rng = rng;
        Ok(())
    }

    /// Q-values of one observation.
    pub fn q_values(&self, obs: &[f32]) -> Vec<f32> {
        to_vec(self.infer.forward(
            rows(obs.to_vec(), 1, self.cfg.obs_dim, &self.plain),
            Head::Linear,
        ))
    }

    /// The greedy allowed action (`None` if `mask` allows none).
    pub fn act(&self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        masked_argmax(&self.q_values(obs), mask)
    }

    /// ε now.
    pub fn epsilon(&self) -> f32 {
        let c = &self.cfg;
        let f = (self.explore_steps as f32 / c.epsilon_decay_steps.max(1) as f32).min(1.0);
        c.epsilon_start + (c.epsilon_end - c.epsilon_start) * f
    }

    /// ε-greedy among the allowed actions; advances the ε schedule.
    pub fn explore(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        let eps = self.epsilon();
        self.explore_steps += 1;
        let allowed: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
        if allowed.is_empty() {
            return None;
        }
        if self.rng.random::<f32>() < eps {
            Some(allowed[self.rng.random_range(0..allowed.len())])
        } else {
            self.act(obs, mask)
        }
    }

    /// Stores a transition.
    pub fn remember(&mut self, t: DqnTransition) {
        self.replay.push(t);
    }

    /// One supervised step toward a teacher's choices (DQfD's large-margin loss, Hester et al.
    /// 2018): for each of `n` observations with allowed actions `masks` (`n × actions`) and the
    /// teacher's action `labels[r]` (which must be allowed), the loss is
    /// `max_{a allowed} [Q(s, a) + margin·(a ≠ a_E)] − Q(s, a_E)`, zero once the teacher's action
    /// leads every other allowed one by `margin`; the step is weighted by `weight`. The target
    /// network follows by polyak averaging. Returns the unweighted mean loss.
    pub fn imitate(
        &mut self,
        obs: &[f32],
        masks: &[bool],
        labels: &[usize],
        weight: f32,
        margin: f32,
    ) -> f32 {
        let n = labels.len();
        if n == 0 {
            return 0.0;
        }
        let (d, na) = (self.cfg.obs_dim, self.cfg.actions);
        let mut onehot = vec![0.0f32; n * na];
        let mut offset = vec![0.0f32; n * na];
        for (r, &l) in labels.iter().enumerate() {
            onehot[r * na + l] = 1.0;
            for a in 0..na {
                offset[r * na + a] = if !masks[r * na + a] {
                    -1e6
                } else if a == l {
                    0.0
                } else {
                    margin
                };
            }
        }
        let q = self
            .q
            .forward(rows(obs.to_vec(), n, d, &self.dev), Head::Linear);
        let q_e = (q.clone() * rows(onehot, n, na, &self.dev)).sum_dim(1);
        let top = (q + rows(offset, n, na, &self.dev)).max_dim(1);
        let loss = (top - q_e).mean();
        let loss_v = to_vec(loss.clone().inner())[0];
        let grads = GradientsParams::from_grads(loss.mul_scalar(weight).backward(), &self.q);
        let q = std::mem::replace(&mut self.q, self.infer.clone());
        self.q = self.opt.step(self.cfg.lr, q, grads);
        let t = std::mem::replace(&mut self.target, self.infer.clone());
        self.target = t.soft_update(&self.q, self.cfg.tau);
        self.infer = self.q.valid();
        loss_v
    }

    /// One gradient step on a mini-batch; `None` during warm-up. Returns the TD loss.
    pub fn update(&mut self) -> Option<f32> {
        if self.replay.len() < self.cfg.warmup.max(1) {
            return None;
        }
        let c = self.cfg.clone();
        let (d, na, b) = (c.obs_dim, c.actions, c.batch);
        let idx = self.replay.sample_indices(&mut self.rng, b);
        let mut obs = Vec::with_capacity(b * d);
        let mut next = Vec::with_capacity(b * d);
        let mut onehot = vec![0.0f32; b * na];
        for (r, &i) in idx.iter().enumerate() {
            let t = self.replay.get(i);
            obs.extend_from_slice(&t.obs);
            next.extend_from_slice(&t.next_obs);
            onehot[r * na + t.action] = 1.0;
        }
        let q_next_online = to_vec(
            self.infer
                .forward(rows(next.clone(), b, d, &self.plain), Head::Linear),
        );
        let q_next_target = to_vec(
            self.target
                .forward(rows(next, b, d, &self.plain), Head::Linear),
        );
        let y: Vec<f32> = idx
            .iter()
            .enumerate()
            .map(|(r, &i)| {
                let t = self.replay.get(i);
                let row = &q_next_online[r * na..(r + 1) * na];
                let boot = match (t.done, masked_argmax(row, &t.next_mask)) {
                    (false, Some(a)) => q_next_target[r * na + a],
                    _ => 0.0,
                };
                t.reward + c.gamma * boot
            })
            .collect();
        let q = self.q.forward(rows(obs, b, d, &self.dev), Head::Linear);
        let q_a = (q * rows(onehot, b, na, &self.dev)).sum_dim(1);
        let loss = (q_a - rows(y, b, 1, &self.dev)).square().mean();
        let loss_v = to_vec(loss.clone().inner())[0];
        let grads = GradientsParams::from_grads(loss.backward(), &self.q);
        let q = std::mem::replace(&mut self.q, self.infer.clone());
        self.q = self.opt.step(c.lr, q, grads);
        let t = std::mem::replace(&mut self.target, self.infer.clone());
        self.target = t.soft_update(&self.q, c.tau);
        self.infer = self.q.valid();
        self.updates += 1;
        Some(loss_v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masked_argmax_skips_masked_and_breaks_ties_low() {
        assert_eq!(
            masked_argmax(&[1.0, 5.0, 3.0], &[true, false, true]),
            Some(2)
        );
        assert_eq!(masked_argmax(&[2.0, 2.0], &[true, true]), Some(0));
        assert_eq!(masked_argmax(&[2.0, 2.0], &[false, false]), None);
    }
}

#[cfg(test)]
mod imitation_tests {
    use super::*;

    /// The margin loss makes the teacher's allowed choice the greedy one, and goes to zero once
    /// it leads by the margin.
    #[test]
    fn imitation_makes_the_teachers_choice_greedy() {
        let mut cfg = DqnConfig::new(2, 3);
        cfg.hidden = vec![16];
        let mut q = Dqn::new(cfg, 2);
        let obs = [1.0, 0.0, 0.0, 1.0];
        // State 0: the teacher picks 2; state 1: it picks 0 with action 2 masked.
        let masks = [true, true, true, true, true, false];
        let labels = [2, 0];
        let first = q.imitate(&obs, &masks, &labels, 1.0, 0.5);
        let mut last = first;
        for _ in 0..300 {
            last = q.imitate(&obs, &masks, &labels, 1.0, 0.5);
        }
        assert!(last < 0.01, "loss {first} -> {last}");
        assert_eq!(q.act(&obs[..2], &masks[..3]), Some(2));
        assert_eq!(q.act(&obs[2..], &masks[3..]), Some(0));
    }
}
