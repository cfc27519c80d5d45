//! MADDPG (paper eq. 23–25) with parameter sharing, for any team size N.
//!
//! - **Actor** π(z_i): one network shared by every agent of the team, on its own fixed-size
//!   observation z_i ([`crate::obs`]); tanh outputs ([`crate::action`]). Decentralised: a model
//!   trained at V9 runs unchanged at V20.
//! - **Centralised critic** Q(z_i, e_i, a_i, a_{N(i)}): also shared, it sees the agent's own
//!   observation, `e_i` (training-only features that the actor never gets — the trainer fills
//!   them from the team's global intel), the agent's action and the actions of the
//!   [`crate::obs::K_ALLIES`] allies in its ally slots (zeros for empty slots). Conditioning on the
//!   neighbours' actions is what makes the critic centralised in MADDPG's sense while keeping its
//!   input size independent of N. In the target (eq. 24) the neighbours' next actions come from
//!   the target actor on their own next observations, which is why transitions are stored per
//!   team step ([`TeamTransition`]).
//! - Target networks with polyak averaging τ; Gaussian exploration noise decaying linearly.
//! - Adam (lr 1e-3, SPEC §8) with ε = 1e-8 (burn's default is 1e-5; 1e-8 is the PyTorch default
//!   the paper's setting implies), gradient clipping per tensor (burn clips each parameter tensor
//!   by its own norm, not by the global norm).

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::mlp::{HIDDEN, Head, Mlp, rows, to_vec};
use crate::replay::Replay;
use crate::store::{StoreError, load_weights, save_weights};
use std::path::Path;

/// Action width (speed, relative heading), defined with the action mapping.
pub use crate::action::ACTION_DIM;

/// Hyper-parameters (defaults are SPEC §8's and the authors' τ).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaddpgConfig {
    /// Observation width of the actor.
    pub obs_dim: usize,
    /// Width of the critic-only features `e_i`.
    pub extra_dim: usize,
    /// Ally slots whose actions the critic sees.
    pub k_allies: usize,
    /// Hidden widths of both networks.
    pub hidden: Vec<usize>,
    /// Actor learning rate.
    pub lr_actor: f64,
    /// Critic learning rate.
    pub lr_critic: f64,
    /// Discount γ.
    pub gamma: f32,
    /// Polyak factor τ of the target networks.
    pub tau: f32,
    /// Mini-batch of agent transitions.
    pub batch: usize,
    /// Replay capacity in agent transitions.
    pub buffer: usize,
    /// Exploration noise σ at the start (on the tanh outputs).
    pub noise_start: f32,
    /// Exploration noise σ after `noise_decay_steps`.
    pub noise_end: f32,
    /// Steps (calls of [`Maddpg::explore`]) over which σ decays linearly.
    pub noise_decay_steps: u64,
    /// Per-tensor gradient norm clip (`None`: no clipping).
    pub grad_clip: Option<f32>,
    /// Adam ε.
    pub adam_epsilon: f32,
    /// Team steps in the buffer before updates start.
    pub warmup: usize,
    /// Heading bins of the actor ([`crate::heading_bins`]); `0`, the default, is the paper's
    /// continuous actor; it shapes a new actor, and the learner reads an actor's head off its
    /// output width. A binned actor learns by imitation only: [`Maddpg::update`] leaves it alone
    /// (its critic still learns).
    #[serde(default)]
    pub heading_bins: usize,
}

impl MaddpgConfig {
    /// SPEC §8 settings for the given input widths.
    pub fn new(obs_dim: usize, extra_dim: usize, k_allies: usize) -> Self {
        Self {
            obs_dim,
            extra_dim,
            k_allies,
            hidden: HIDDEN.to_vec(),
            lr_actor: 1e-3,
            lr_critic: 1e-3,
            gamma: 0.99,
            tau: 0.01,
            batch: 64,
            buffer: 100_000,
            noise_start: 0.3,
            noise_end: 0.05,
            noise_decay_steps: 200_000,
            grad_clip: Some(1.0),
            adam_epsilon: 1e-8,
            warmup: 200,
            heading_bins: 0,
        }
    }

    /// Actor output width ([`ACTION_DIM`], or `1 + heading_bins` for a binned actor).
    pub fn actor_outputs(&self) -> usize {
        crate::heading_bins::outputs(self.heading_bins)
    }

    /// Critic input width: observation, extra features, own action, ally actions.
    pub fn critic_input(&self) -> usize {
        self.obs_dim + self.extra_dim + ACTION_DIM * (1 + self.k_allies)
    }
}

/// Counters and random-stream position of a learner (checkpoint).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct LearnerState {
    config: MaddpgConfig,
    explore_steps: u64,
    updates: u64,
    rng_seed: [u8; 32],
    rng_stream: u64,
    rng_word_pos: String,
}

/// One team step: every agent of the team, indexed by id (rows of dead agents are unused).
#[derive(Clone, Debug, Default)]
pub struct TeamTransition {
    /// Observations, `n × obs_dim`.
    pub obs: Vec<f32>,
    /// Critic-only features, `n × extra_dim`.
    pub extra: Vec<f32>,
    /// Actions taken (tanh space, after noise), `n × 2`.
    pub actions: Vec<f32>,
    /// Reward of each agent.
    pub rewards: Vec<f32>,
    /// Whether the agent acted this step (alive at its start).
    pub acted: Vec<bool>,
    /// Whether the agent's episode ended (eliminated, or the match decided): no bootstrap.
    pub done: Vec<bool>,
    /// Ally slot occupants at this step: agent ids, −1 for an empty slot, `n × k_allies`.
    pub allies: Vec<i32>,
    /// Next observations, `n × obs_dim` (rows of agents that are done are unused).
    pub next_obs: Vec<f32>,
    /// Next critic-only features, `n × extra_dim`.
    pub next_extra: Vec<f32>,
    /// Ally slot occupants at the next step, `n × k_allies`.
    pub next_allies: Vec<i32>,
}

/// Further heading labels of an imitation mini-batch ([`Maddpg::imitate_at`]): the u₁ of every
/// row one after the other (`headings`) and how many each row has (`counts`, one per row; empty:
/// none for any row).
#[derive(Clone, Copy, Debug, Default)]
pub struct Alternatives<'a> {
    /// The u₁ values, row after row.
    pub headings: &'a [f32],
    /// How many of them each row has.
    pub counts: &'a [u32],
}

/// Losses of one update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Critic mean squared TD error.
    pub critic_loss: f32,
    /// Actor loss −mean Q.
    pub actor_loss: f32,
}

/// The shared actor alone, for inference (plugins) — no autodiff, no optimiser.
#[derive(Clone, Debug)]
pub struct Actor {
    /// The network (`obs_dim → hidden → 2`, tanh head).
    pub net: Mlp,
    device: Device,
}

impl Actor {
    /// Wraps a network living on a plain (non-autodiff) device.
    pub fn new(net: Mlp, device: Device) -> Self {
        Self { net, device }
    }

    /// A fresh seeded actor for `obs_dim` inputs on the flex CPU device.
    pub fn seeded(obs_dim: usize, hidden: &[usize], seed: u64) -> Self {
        let device = Device::flex();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let net = Mlp::new(obs_dim, hidden, ACTION_DIM, &device, &mut rng);
        Self { net, device }
    }

    /// The device it runs on.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Deterministic actions for `n` observations laid out row by row; `n × 2` values in [−1, 1]
    /// (a binned actor's decoded, [`crate::heading_bins::decode`]).
    pub fn act(&self, obs: &[f32], n: usize) -> Vec<f32> {
        if n == 0 {
            return Vec::new();
        }
        let d = obs.len() / n;
        actions_of(&self.net, rows(obs.to_vec(), n, d, &self.device), n)
    }

    /// Heading bins of the network (`0`: the continuous actor).
    pub fn heading_bins(&self) -> usize {
        binned(&self.net)
    }
}

/// Heading bins of actor network `net` by its output width (`0`: continuous).
fn binned(net: &Mlp) -> usize {
    crate::heading_bins::bins_of(net.output_dim()).unwrap_or(0)
}

/// The actions `(u₀, u₁)` of actor `net` on the `n` rows of `x`, `n × 2` values: its tanh
/// outputs, or a binned actor's decoded mode.
fn actions_of(net: &Mlp, x: Tensor<2>, n: usize) -> Vec<f32> {
    match binned(net) {
        0 => to_vec(net.forward(x, Head::Tanh)),
        bins => crate::heading_bins::decode(&to_vec(net.forward(x, Head::Linear)), n, bins),
    }
}

/// MADDPG learner: online and target actor and critic with their optimisers and replay.
pub struct Maddpg {
    /// Hyper-parameters.
    pub cfg: MaddpgConfig,
    actor: Mlp,
    critic: Mlp,
    actor_target: Mlp,
    critic_target: Mlp,
    actor_infer: Mlp,
    actor_opt: ModuleOptimizer,
    critic_opt: ModuleOptimizer,
    replay: Replay<TeamTransition>,
    rng: ChaCha8Rng,
    dev: Device,
    plain: Device,
    /// Calls of [`Maddpg::explore`] so far (drives the noise schedule).
    pub explore_steps: u64,
    /// Updates done so far.
    pub updates: u64,
}

impl std::fmt::Debug for Maddpg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Maddpg")
            .field("cfg", &self.cfg)
            .field("explore_steps", &self.explore_steps)
            .field("updates", &self.updates)
            .finish_non_exhaustive()
    }
}

fn optimizer(cfg: &MaddpgConfig) -> ModuleOptimizer {
    crate::mlp::adam(cfg.adam_epsilon, cfg.grad_clip)
}

impl Maddpg {
    /// A learner with networks drawn from `seed` (the same seed gives the same learner).
    pub fn new(cfg: MaddpgConfig, seed: u64) -> Self {
        let plain = Device::flex();
        let dev = plain.clone().autodiff();
        let mut init = ChaCha8Rng::seed_from_u64(seed);
        let actor = Mlp::new(
            cfg.obs_dim,
            &cfg.hidden,
            cfg.actor_outputs(),
            &dev,
            &mut init,
        );
        let critic = Mlp::new(cfg.critic_input(), &cfg.hidden, 1, &dev, &mut init);
        let actor_target = actor.valid();
        let critic_target = critic.valid();
        let actor_infer = actor.valid();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        Self {
            actor_opt: optimizer(&cfg),
            critic_opt: optimizer(&cfg),
            replay: Replay::new(cfg.buffer),
            cfg,
            actor,
            critic,
            actor_target,
            critic_target,
            actor_infer,
            rng,
            dev,
            plain,
            explore_steps: 0,
            updates: 0,
        }
    }

    /// Transitions (team steps) held in the replay buffer.
    pub fn replay_len(&self) -> usize {
        self.replay.len()
    }

    /// The current actor as an inference-only copy.
    pub fn actor(&self) -> Actor {
        Actor::new(self.actor_infer.clone(), self.plain.clone())
    }

    /// The online critic (for checkpoints).
    pub fn critic(&self) -> &Mlp {
        &self.critic
    }

    /// Replaces the online and target networks (loading a checkpoint); networks may come from
    /// any device, they are moved to the learner's.
    pub fn set_networks(&mut self, actor: Mlp, critic: Mlp) {
        self.actor = actor.to_device(&self.dev).train();
        self.critic = critic.to_device(&self.dev).train();
        self.actor_target = self.actor.valid();
        self.critic_target = self.critic.valid();
        self.actor_infer = self.actor.valid();
    }

    /// Writes the online networks (safetensors), both optimiser states (burnpack) and the
    /// learner's counters and random-stream position (JSON) into `dir`. The replay buffer is not
    /// saved: a resumed run refills it, so it is not bit-identical to an uninterrupted one.
    pub fn save_checkpoint(&self, dir: &Path) -> Result<(), StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Io {
            path: dir.to_owned(),
            source,
        })?;
        save_weights(&self.actor.valid(), &dir.join("actor.safetensors"))?;
        save_weights(&self.critic.valid(), &dir.join("critic.safetensors"))?;
        save_weights(&self.actor_target, &dir.join("actor_target.safetensors"))?;
        save_weights(&self.critic_target, &dir.join("critic_target.safetensors"))?;
        let opt_err = |what: &str, e: String| StoreError::Weights {
            what: dir.join(what).display().to_string(),
            message: e,
        };
        self.actor_opt
            .save(dir.join("actor_optim.bpk"))
            .map_err(|e| opt_err("actor_optim.bpk", format!("{e:?}")))?;
        self.critic_opt
            .save(dir.join("critic_optim.bpk"))
            .map_err(|e| opt_err("critic_optim.bpk", format!("{e:?}")))?;
        let state = LearnerState {
            config: self.cfg.clone(),
            explore_steps: self.explore_steps,
            updates: self.updates,
            rng_seed: self.rng.get_seed(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos().to_string(),
        };
        let path = dir.join("learner.json");
        let text = serde_json::to_string_pretty(&state).map_err(|source| StoreError::Manifest {
            path: path.clone(),
            source,
        })?;
        std::fs::write(&path, text).map_err(|source| StoreError::Io { path, source })
    }

    /// Restores what [`Maddpg::save_checkpoint`] wrote (the configuration in the checkpoint
    /// wins over `self`'s).
    pub fn load_checkpoint(&mut self, dir: &Path) -> Result<(), StoreError> {
        let path = dir.join("learner.json");
        let text = std::fs::read_to_string(&path).map_err(|source| StoreError::Io {
            path: path.clone(),
            source,
        })?;
        let st: LearnerState =
            serde_json::from_str(&text).map_err(|source| StoreError::Manifest {
                path: path.clone(),
                source,
            })?;
        let c = st.config.clone();
        let (ci, h) = (c.critic_input(), c.hidden.clone());
        let actor = load_weights(
            &dir.join("actor.safetensors"),
            c.obs_dim,
            &h,
            c.actor_outputs(),
            &self.dev,
        )?;
        let critic = load_weights(&dir.join("critic.safetensors"), ci, &h, 1, &self.dev)?;
        let at = load_weights(
            &dir.join("actor_target.safetensors"),
            c.obs_dim,
            &h,
            c.actor_outputs(),
            &self.plain,
        )?;
        let ct = load_weights(
            &dir.join("critic_target.safetensors"),
            ci,
            &h,
            1,
            &self.plain,
        )?;
        self.cfg = c;
        self.actor = actor;
        self.critic = critic;
        self.actor_target = at;
        self.critic_target = ct;
        self.actor_infer = self.actor.valid();
        let opt_err = |what: &str, e: String| StoreError::Weights {
            what: dir.join(what).display().to_string(),
            message: e,
        };
        self.actor_opt = optimizer(&self.cfg)
            .load(dir.join("actor_optim.bpk"))
            .map_err(|e| opt_err("actor_optim.bpk", format!("{e:?}")))?;
        self.critic_opt = optimizer(&self.cfg)
            .load(dir.join("critic_optim.bpk"))
            .map_err(|e| opt_err("critic_optim.bpk", format!("{e:?}")))?;
        self.explore_steps = st.explore_steps;
        self.updates = st.updates;
        let mut rng = ChaCha8Rng::from_seed(st.rng_seed);
        rng.set_stream(st.rng_stream);
        rng.set_word_pos(st.rng_word_pos.parse().unwrap_or(0));
        self.rng = rng;
        Ok(())
    }

    /// Replaces the online, target and inference actor (e.g. to evaluate saved weights).
    pub fn set_actor(&mut self, actor: Mlp) {
        self.actor = actor.to_device(&self.dev).train();
        self.actor_target = self.actor.valid();
        self.actor_infer = self.actor.valid();
    }

    /// Exploration σ now.
    pub fn noise(&self) -> f32 {
        let c = &self.cfg;
        let f = (self.explore_steps as f32 / c.noise_decay_steps.max(1) as f32).min(1.0);
        c.noise_start + (c.noise_end - c.noise_start) * f
    }

    /// Deterministic actions of the current actor for `n` observation rows.
    pub fn act(&self, obs: &[f32], n: usize) -> Vec<f32> {
        if n == 0 {
            return Vec::new();
        }
        let d = self.cfg.obs_dim;
        actions_of(&self.actor_infer, rows(obs.to_vec(), n, d, &self.plain), n)
    }

    /// Actions with Gaussian exploration noise (σ = [`Maddpg::noise`]), clamped to [−1, 1];
    /// advances the noise schedule by one step.
    pub fn explore(&mut self, obs: &[f32], n: usize) -> Vec<f32> {
        let a = self.act(obs, n);
        self.perturb(a)
    }

    /// Adds Gaussian exploration noise (σ = [`Maddpg::noise`]) to deterministic actions `a`,
    /// clamped to [−1, 1]; advances the noise schedule by one step (what [`Maddpg::explore`]
    /// does after [`Maddpg::act`], for callers that also need the greedy actions).
    pub fn perturb(&mut self, mut a: Vec<f32>) -> Vec<f32> {
        let sigma = self.noise();
        if sigma > 0.0 {
            let normal = Normal::new(0.0f32, sigma)
                .unwrap_or_else(|_| Normal::new(0.0, 1.0).expect("unit normal"));
            for x in &mut a {
                *x = (*x + normal.sample(&mut self.rng)).clamp(-1.0, 1.0);
            }
        }
        self.explore_steps += 1;
        a
    }

    /// Stores one team step.
    pub fn remember(&mut self, t: TeamTransition) {
        if t.acted.iter().any(|&a| a) {
            self.replay.push(t);
        }
    }

    /// Whether the buffer holds enough agent transitions for a batch.
    pub fn ready(&self) -> bool {
        self.replay.len() >= self.cfg.warmup.max(1)
    }

    /// One critic and one actor update on a mini-batch (eq. 23–25), then the polyak step.
    /// Returns `None` while the buffer is too small.
    pub fn update(&mut self) -> Option<UpdateStats> {
        self.update_parts(true)
    }

    /// One update of the critic alone (the actor is left as it is; the targets still follow by
    /// polyak averaging): used while the actor is being cloned from a teacher
    /// ([`Maddpg::imitate`]), so that the critic has learned the values of the cloned policy
    /// when the actor's own updates start.
    pub fn update_critic(&mut self) -> Option<UpdateStats> {
        self.update_parts(false)
    }

    /// One supervised step of the actor toward the actor outputs `targets` of `n` observation
    /// rows (behaviour cloning, DAgger), loss `weight × mean[(u₀ − u₀*)² + (1 − cos π(u₁ − u₁*))]`:
    /// squared error on the speed output, and on the heading output a loss periodic in 2 (u₁ = ±1
    /// are the same heading, ψ ± π), so that a teacher turning about is not averaged into going
    /// straight. A binned actor ([`MaddpgConfig::heading_bins`], known by its output width)
    /// instead takes the squared error on tanh of its speed output plus the cross-entropy of its
    /// heading logits against the soft label of u₁* ([`crate::heading_bins::soft_label`]). Then
    /// the polyak step of the target actor. Returns the unweighted loss.
    pub fn imitate(&mut self, obs: &[f32], targets: &[f32], n: usize, weight: f32) -> f32 {
        self.imitate_at(
            obs,
            targets,
            Alternatives::default(),
            n,
            weight,
            self.cfg.lr_actor,
        )
    }

    /// [`Maddpg::imitate`] with the actor's learning rate `lr` for this step instead of
    /// [`MaddpgConfig::lr_actor`] (a falling imitation rate), and for a binned actor further
    /// headings per row (`alts`): its label is then the mean of the soft labels round the
    /// target's u₁ and round each of them (a continuous actor ignores them).
    pub fn imitate_at(
        &mut self,
        obs: &[f32],
        targets: &[f32],
        alts: Alternatives<'_>,
        n: usize,
        weight: f32,
        lr: f64,
    ) -> f32 {
        if n == 0 {
            return 0.0;
        }
        let d = self.cfg.obs_dim;
        let x = rows(obs.to_vec(), n, d, &self.dev);
        let bins = binned(&self.actor);
        let loss = if bins == 0 {
            let t = rows(targets.to_vec(), n, ACTION_DIM, &self.dev);
            let diff = self.actor.forward(x, Head::Tanh) - t;
            let speed = diff.clone().slice([0..n, 0..1]).square();
            let heading = diff
                .slice([0..n, 1..2])
                .mul_scalar(std::f32::consts::PI)
                .cos()
                .neg()
                .add_scalar(1.0);
            (speed + heading).mean()
        } else {
            let raw = self.actor.forward(x, Head::Linear);
            let speed_t: Vec<f32> = (0..n).map(|r| targets[r * ACTION_DIM]).collect();
            let mut labels = vec![0.0f32; n * bins];
            let mut scratch = vec![0.0f32; bins];
            let mut next_alt = 0usize;
            for r in 0..n {
                let row = &mut labels[r * bins..(r + 1) * bins];
                crate::heading_bins::soft_label(targets[r * ACTION_DIM + 1], bins, row);
                let k = alts.counts.get(r).map_or(0, |&c| c as usize);
                if k > 0 {
                    for &u in &alts.headings[next_alt..next_alt + k] {
                        crate::heading_bins::soft_label(u, bins, &mut scratch);
                        for (l, s) in row.iter_mut().zip(&scratch) {
                            *l += s;
                        }
                    }
                    let share = 1.0 / (k + 1) as f32;
                    row.iter_mut().for_each(|l| *l *= share);
                    next_alt += k;
                }
            }
            let speed = (raw.clone().slice([0..n, 0..1]).tanh() - rows(speed_t, n, 1, &self.dev))
                .square()
                .mean();
            let logp = burn::tensor::activation::log_softmax(raw.slice([0..n, 1..1 + bins]), 1);
            let ce = (logp * rows(labels, n, bins, &self.dev))
                .sum_dim(1)
                .neg()
                .mean();
            speed + ce
        };
        let loss_v = to_vec(loss.clone().inner())[0];
        let grads = GradientsParams::from_grads(loss.mul_scalar(weight).backward(), &self.actor);
        let actor = std::mem::replace(&mut self.actor, self.actor_target.clone());
        self.actor = self.actor_opt.step(lr, actor, grads);
        let at = std::mem::replace(&mut self.actor_target, self.actor_infer.clone());
        self.actor_target = at.soft_update(&self.actor, self.cfg.tau);
        self.actor_infer = self.actor.valid();
        loss_v
    }

    fn update_parts(&mut self, actor_step: bool) -> Option<UpdateStats> {
        if !self.ready() {
            return None;
        }
        let c = self.cfg.clone();
        let (d, e, k, b) = (c.obs_dim, c.extra_dim, c.k_allies, c.batch);
        // Sample (team step, acting agent) pairs.
        let mut picks = Vec::with_capacity(b);
        while picks.len() < b {
            let i = self.rng.random_range(0..self.replay.len());
            let t = self.replay.get(i);
            let acting: Vec<usize> = (0..t.acted.len()).filter(|&j| t.acted[j]).collect();
            if acting.is_empty() {
                continue;
            }
            picks.push((i, acting[self.rng.random_range(0..acting.len())]));
        }
        let mut obs = Vec::with_capacity(b * d);
        let mut extra = Vec::with_capacity(b * e);
        let mut act = Vec::with_capacity(b * ACTION_DIM);
        let mut ally_act = Vec::with_capacity(b * ACTION_DIM * k);
        let mut reward = Vec::with_capacity(b);
        let mut notdone = Vec::with_capacity(b);
        let mut next_rows = vec![0.0f32; b * (1 + k) * d];
        let mut next_mask = vec![0.0f32; b * k];
        let mut next_extra = Vec::with_capacity(b * e);
        for (r, &(i, j)) in picks.iter().enumerate() {
            let t = self.replay.get(i);
            obs.extend_from_slice(&t.obs[j * d..(j + 1) * d]);
            extra.extend_from_slice(&t.extra[j * e..(j + 1) * e]);
            act.extend_from_slice(&t.actions[j * ACTION_DIM..(j + 1) * ACTION_DIM]);
            for s in 0..k {
                let a = t.allies[j * k + s];
                if a >= 0 {
                    let a = a as usize;
                    ally_act.extend_from_slice(&t.actions[a * ACTION_DIM..(a + 1) * ACTION_DIM]);
                } else {
                    ally_act.extend_from_slice(&[0.0; ACTION_DIM]);
                }
            }
            reward.push(t.rewards[j]);
            let live = !t.done[j];
            notdone.push(if live { 1.0 } else { 0.0 });
            next_extra.extend_from_slice(&t.next_extra[j * e..(j + 1) * e]);
            if live {
                next_rows[r * d..(r + 1) * d].copy_from_slice(&t.next_obs[j * d..(j + 1) * d]);
                for s in 0..k {
                    let a = t.next_allies[j * k + s];
                    if a >= 0 {
                        let a = a as usize;
                        let row = b + r * k + s;
                        next_rows[row * d..(row + 1) * d]
                            .copy_from_slice(&t.next_obs[a * d..(a + 1) * d]);
                        next_mask[r * k + s] = 1.0;
                    }
                }
            }
        }

        // Target y = r + γ (1 − done) Q'(z', e', π'(z'), π'(z'_allies)).
        let next_a = actions_of(
            &self.actor_target,
            rows(next_rows, b * (1 + k), d, &self.plain),
            b * (1 + k),
        );
        let mut next_in = Vec::with_capacity(b * c.critic_input());
        for r in 0..b {
            let row = &self.replay.get(picks[r].0).next_obs;
            let j = picks[r].1;
            next_in.extend_from_slice(&row[j * d..(j + 1) * d]);
            next_in.extend_from_slice(&next_extra[r * e..(r + 1) * e]);
            next_in.extend_from_slice(&next_a[r * ACTION_DIM..(r + 1) * ACTION_DIM]);
            for s in 0..k {
                let m = next_mask[r * k + s];
                let at = (b + r * k + s) * ACTION_DIM;
                next_in.extend(next_a[at..at + ACTION_DIM].iter().map(|x| x * m));
            }
        }
        let q_next = to_vec(self.critic_target.forward(
            rows(next_in, b, c.critic_input(), &self.plain),
            Head::Linear,
        ));
        let y: Vec<f32> = (0..b)
            .map(|r| reward[r] + c.gamma * notdone[r] * q_next[r])
            .collect();

        // Critic step (eq. 23).
        let obs_t = rows(obs, b, d, &self.dev);
        let extra_t = rows(extra, b, e, &self.dev);
        let act_t = rows(act, b, ACTION_DIM, &self.dev);
        let ally_t = rows(ally_act, b, ACTION_DIM * k, &self.dev);
        let y_t = rows(y, b, 1, &self.dev);
        let mut parts = vec![obs_t.clone()];
        if e > 0 {
            parts.push(extra_t.clone());
        }
        parts.push(act_t);
        if k > 0 {
            parts.push(ally_t.clone());
        }
        let q = self.critic.forward(Tensor::cat(parts, 1), Head::Linear);
        let critic_loss = (q - y_t).square().mean();
        let critic_loss_v = to_vec(critic_loss.clone().inner())[0];
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critic);
        let critic = std::mem::replace(&mut self.critic, self.critic_target.clone());
        self.critic = self.critic_opt.step(c.lr_critic, critic, grads);

        if !actor_step || binned(&self.actor) > 0 {
            let ct = std::mem::replace(&mut self.critic_target, self.actor_infer.clone());
            self.critic_target = ct.soft_update(&self.critic, c.tau);
            let at = std::mem::replace(&mut self.actor_target, self.actor_infer.clone());
            self.actor_target = at.soft_update(&self.actor, c.tau);
            self.updates += 1;
            return Some(UpdateStats {
                critic_loss: critic_loss_v,
                actor_loss: 0.0,
            });
        }

        // Actor step (eq. 25): maximise Q(z, e, π(z), a_allies).
        let a = self.actor.forward(obs_t.clone(), Head::Tanh);
        let mut parts = vec![obs_t];
        if e > 0 {
            parts.push(extra_t);
        }
        parts.push(a);
        if k > 0 {
            parts.push(ally_t);
        }
        let q = self.critic.forward(Tensor::cat(parts, 1), Head::Linear);
        let actor_loss = q.mean().neg();
        let actor_loss_v = to_vec(actor_loss.clone().inner())[0];
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
        let actor = std::mem::replace(&mut self.actor, self.actor_target.clone());
        self.actor = self.actor_opt.step(c.lr_actor, actor, grads);

        // Polyak step of the targets, refresh of the inference copy.
        let at = std::mem::replace(&mut self.actor_target, self.actor_infer.clone());
        self.actor_target = at.soft_update(&self.actor, c.tau);
        let ct = std::mem::replace(&mut self.critic_target, self.actor_infer.clone());
        self.critic_target = ct.soft_update(&self.critic, c.tau);
        self.actor_infer = self.actor.valid();
        self.updates += 1;
        Some(UpdateStats {
            critic_loss: critic_loss_v,
            actor_loss: actor_loss_v,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Behaviour cloning reaches its targets, a teacher turning about (u₁ = ±1) included, and
    /// the critic-only update leaves the actor as it is.
    #[test]
    fn imitation_fits_the_targets_and_critic_updates_leave_the_actor() {
        let mut cfg = MaddpgConfig::new(3, 0, 0);
        cfg.hidden = vec![32, 32];
        cfg.warmup = 1;
        cfg.batch = 8;
        let mut m = Maddpg::new(cfg, 4);
        // Three states, three commands: slow straight on, full speed turning about, half left.
        let obs = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let targets = [-0.8, 0.0, 0.9, 0.99, 0.0, 0.5];
        let first = m.imitate(&obs, &targets, 3, 1.0);
        let mut last = first;
        for _ in 0..300 {
            last = m.imitate(&obs, &targets, 3, 1.0);
        }
        assert!(last < 0.05 * first, "loss {first} -> {last}");
        let a = m.act(&obs, 3);
        let heading_err =
            |x: f32, y: f32| crate::action::wrap_angle(std::f32::consts::PI * (x - y)).abs();
        for r in 0..3 {
            assert!(
                (a[2 * r] - targets[2 * r]).abs() < 0.1,
                "speed row {r}: {a:?}"
            );
            assert!(
                heading_err(a[2 * r + 1], targets[2 * r + 1]) < 0.3,
                "heading row {r}: {a:?}"
            );
        }
        m.remember(final_step(&obs[..3]));
        let before = m.actor().net.flat_params();
        let critic = m.critic().flat_params();
        assert!(m.update_critic().is_some());
        assert_eq!(m.actor().net.flat_params(), before);
        assert_ne!(m.critic().flat_params(), critic);
    }

    /// A one-agent team step that ends the episode, from observation `obs`, reward 1.
    fn final_step(obs: &[f32]) -> TeamTransition {
        TeamTransition {
            obs: obs.to_vec(),
            extra: vec![],
            actions: vec![0.0, 0.0],
            rewards: vec![1.0],
            acted: vec![true],
            done: vec![true],
            allies: vec![],
            next_obs: vec![0.0; obs.len()],
            next_extra: vec![],
            next_allies: vec![],
        }
    }

    /// Trained on one state whose label has a second heading, the binned actor keeps a share of
    /// its mass round that heading as well as round the target's; without it, almost none.
    #[test]
    fn a_binned_actor_learns_the_mixture_of_its_alternative_labels() {
        let obs = [1.0, 0.0, 0.0];
        let targets = [0.5, 0.25];
        let bins = 24;
        // The probability mass within two bins of heading u₁ after training on one state.
        let mass_near = |alts: &[f32], u: f32| {
            let mut cfg = MaddpgConfig::new(3, 0, 0);
            cfg.hidden = vec![32, 32];
            cfg.heading_bins = bins;
            let mut m = Maddpg::new(cfg, 4);
            let counts = [alts.len() as u32];
            for _ in 0..300 {
                let a = Alternatives {
                    headings: alts,
                    counts: &counts,
                };
                m.imitate_at(&obs, &targets, a, 1, 1.0, 1e-3);
            }
            let x = rows(obs.to_vec(), 1, 3, &m.actor().device);
            let raw = to_vec(m.actor().net.forward(x, Head::Linear));
            let logits = &raw[1..];
            let top = logits.iter().copied().fold(f32::MIN, f32::max);
            let p: Vec<f32> = logits.iter().map(|l| (l - top).exp()).collect();
            let z: f32 = p.iter().sum();
            (0..bins)
                .filter(|&k| {
                    let d = (crate::heading_bins::centre(k, bins) - u).rem_euclid(2.0);
                    d.min(2.0 - d) <= 2.0 * 2.0 / bins as f32 + 1e-4
                })
                .map(|k| p[k] / z)
                .sum::<f32>()
        };
        let (alone, mixed) = (mass_near(&[], -0.75), mass_near(&[-0.75], -0.75));
        assert!(alone < 0.05, "without the alternative: {alone}");
        assert!(mixed > 0.3, "with it: {mixed}");
        assert!(
            mass_near(&[-0.75], 0.25) > 0.3,
            "the target keeps its share"
        );
    }

    /// A teacher that in one state turns left half the time and right the other half (two
    /// flanks, u₁ = ±0.25, 45° either side): the continuous actor learns the circular mean,
    /// straight on; the binned actor plays one of the two flanks. Its RL update leaves it
    /// alone.
    #[test]
    fn a_binned_actor_plays_a_mode_of_a_two_flank_teacher() {
        let heading_err =
            |x: f32, y: f32| crate::action::wrap_angle(std::f32::consts::PI * (x - y)).abs();
        let obs = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let targets = [0.5, 0.25, 0.5, -0.25];
        let fit = |bins: usize| {
            let mut cfg = MaddpgConfig::new(3, 0, 0);
            cfg.hidden = vec![32, 32];
            cfg.heading_bins = bins;
            cfg.warmup = 1;
            cfg.batch = 4;
            let mut m = Maddpg::new(cfg, 4);
            for _ in 0..300 {
                m.imitate(&obs, &targets, 2, 1.0);
            }
            m
        };
        let continuous = fit(0).act(&obs[..3], 1);
        assert!(heading_err(continuous[1], 0.0) < 0.3, "{continuous:?}");
        let mut binned = fit(24);
        assert_eq!(binned.actor().heading_bins(), 24);
        let a = binned.act(&obs[..3], 1);
        assert!((a[0] - 0.5).abs() < 0.1, "speed {a:?}");
        let flank = heading_err(a[1], 0.25).min(heading_err(a[1], -0.25));
        assert!(flank < 0.2, "binned heading {a:?} is no flank");
        binned.remember(final_step(&obs[..3]));
        let before = binned.actor().net.flat_params();
        assert!(binned.update().is_some());
        assert_eq!(binned.actor().net.flat_params(), before);
    }
}
