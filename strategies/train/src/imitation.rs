//! The imitation warm start of HRL and DRL (DAgger, Ross et al. 2011): a teacher strategy — any
//! plugin, by default `heuristic` — runs for the learner's own side on the learner's own team
//! view every step, and the learner's networks are regressed onto what it does (DRL: its actor
//! onto the teacher's commands relative to the agent's own heading, as the DRL action is; HRL:
//! both layers):
//!
//! - the lower actor onto the teacher's commands, converted to the actor's output space
//!   ([`learning::action::from_command`] relative to the waypoint heading the runtime uses,
//!   [`learning::hrl::HrlRuntime::reference_heading`]), by [`learning::maddpg::Maddpg::imitate`];
//! - the upper Q-network onto the teacher's declared task at each decision step, by DQfD's
//!   large-margin loss ([`learning::dqn::Dqn::imitate`]); a declared task that the HRL mask does
//!   not allow there is counted ([`FitStats::infeasible`]) and not learned from.
//!
//! The executed action mixes teacher and learner: each agent, each step (each window for the
//! task), takes the teacher's with probability β, which decays linearly from 1 to 0 over the
//! DAgger episodes ([`ImitationConfig::dagger_episodes`]); every state visited is labelled by
//! the teacher and aggregated into the data set (a ring of [`ImitationConfig::buffer`] samples per
//! layer). During those episodes the actor learns only by imitation (its critic and the upper
//! Q-network's TD updates run, so both value the cloned policy when RL takes over); afterwards
//! RL fine-tuning runs as without imitation, plus the imitation step with a weight λ decaying
//! linearly from [`ImitationConfig::weight`] to 0 over [`ImitationConfig::fade_episodes`].
//! With [`ImitationConfig::only`] there is no RL phase: after the β schedule the teacher keeps
//! labelling the learner's own states (pure DAgger).

use arena_host::game::Entrant;
use learning::action::from_command;
use learning::replay::Replay;
use plugins_sdk::{Command, TeamView};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How the imitation warm start runs.
#[derive(Clone, Debug, PartialEq)]
pub struct ImitationConfig {
    /// The teacher's name (for the manifest and the log).
    pub teacher: String,
    /// Episodes of DAgger: β decays linearly 1 → 0 over them, and the actor learns only by
    /// imitation during them.
    pub dagger_episodes: u64,
    /// The imitation weight λ when RL fine-tuning starts (the actor's RL loss has weight 1).
    pub weight: f32,
    /// Episodes of RL fine-tuning over which λ decays linearly to 0 (the teacher is no longer
    /// consulted after them).
    pub fade_episodes: u64,
    /// DQfD margin of the upper layer's imitation loss.
    pub margin: f32,
    /// Samples kept per layer (the aggregated data set, oldest dropped first).
    pub buffer: usize,
    /// Mini-batch of one imitation step.
    pub batch: usize,
    /// Imitation mini-batches of the lower actor at each of its update points (1: one).
    pub lower_steps: u32,
    /// The share of each lower mini-batch drawn from the labelled states in contact (an enemy
    /// in the agent's view), kept in a ring of their own; 0: every sample drawn from the whole
    /// data set alike (the shipped models'). In contact is where the clones are farthest from
    /// the teacher and only about a tenth of the states.
    pub engaged_share: f32,
    /// Imitation only (pure DAgger): after the β schedule the teacher keeps labelling every
    /// state and the actor keeps learning only by imitation (β stays 0); no RL fine-tuning.
    pub only: bool,
    /// HRL only: in contact (an enemy in the agent's view) a lower-layer label is kept only when
    /// the teacher's declared task is the learner's and, for a chase or support, its declared
    /// subgoal lies within [`CONSISTENT_GOAL`] of the learner's, so the actor is not regressed
    /// onto a command meant for another target than the one its observation holds.
    pub consistent: bool,
    /// HRL only: in contact, the teacher's heading is replaced by its canonical form
    /// ([`learning::hrl::HrlRuntime::canonical_heading`]): the heading nearest the waypoint
    /// direction among those the one-step enemy model scores as the teacher's own.
    pub canonical: bool,
    /// HRL's intent layout only: the intent block of a training row holds the teacher's moves
    /// for the allies decided before the agent (teacher forcing) instead of the moves they
    /// executed, so that the block and the teacher's label, which assumes the teacher's own
    /// earlier moves, agree.
    pub teacher_intents: bool,
    /// The factor of the lower actor's learning rate for its imitation steps at the run's last
    /// episode; it falls linearly from 1 at the first (1: a constant rate, as the shipped models
    /// were trained). Adam's step does not shrink with the loss, so a constant rate leaves the
    /// fit as noisy as its last mini-batches; a falling one settles it.
    pub lr_end: f32,
    /// HRL with a binned actor: twins of the teacher (other seeds) that label every state too,
    /// each shown the enemies [`ImitationConfig::label_jitter`] off; the binned actor's label is
    /// the mixture of the soft labels round the teacher's heading and theirs, so the teacher's
    /// choice in contact, which moves by about as much as the clones miss it when the enemies
    /// move by a centimetre, is taught as the spread it has at the learner's resolution (0: the
    /// teacher's heading alone, as the shipped models were trained).
    pub label_twins: usize,
    /// The standard deviation of the enemy-position offset the label twins are shown, m.
    pub label_jitter: f32,
}

/// How near the teacher's declared subgoal must lie to the learner's for a consistent label, m.
pub const CONSISTENT_GOAL: f32 = 0.5;

impl ImitationConfig {
    /// Defaults for teacher `teacher`.
    pub fn new(teacher: &str) -> Self {
        Self {
            teacher: teacher.to_owned(),
            dagger_episodes: 300,
            weight: 1.0,
            fade_episodes: 1_000,
            margin: 0.8,
            buffer: 200_000,
            batch: 128,
            lower_steps: 1,
            engaged_share: 0.0,
            only: false,
            consistent: false,
            canonical: false,
            teacher_intents: false,
            lr_end: 1.0,
            label_twins: 0,
            label_jitter: 0.1,
        }
    }

    /// β in episode `ep`: the probability that an agent executes the teacher's action.
    pub fn beta(&self, ep: u64) -> f32 {
        if ep >= self.dagger_episodes {
            0.0
        } else {
            1.0 - ep as f32 / self.dagger_episodes as f32
        }
    }

    /// Whether episode `ep` is a DAgger episode (the actor learns only by imitation).
    pub fn dagger(&self, ep: u64) -> bool {
        self.only || ep < self.dagger_episodes
    }

    /// λ in episode `ep`: 1 during DAgger, then [`ImitationConfig::weight`] decaying linearly to
    /// 0 over [`ImitationConfig::fade_episodes`].
    pub fn weight_at(&self, ep: u64) -> f32 {
        if self.dagger(ep) {
            return 1.0;
        }
        let k = ep - self.dagger_episodes;
        if k >= self.fade_episodes {
            0.0
        } else {
            self.weight * (1.0 - k as f32 / self.fade_episodes.max(1) as f32)
        }
    }

    /// The factor of the lower actor's imitation learning rate in episode `ep` of a run of
    /// `episodes`: 1 at the first, [`ImitationConfig::lr_end`] at the last, linear between.
    pub fn lr_scale_at(&self, ep: u64, episodes: u64) -> f32 {
        let last = episodes.saturating_sub(1).max(1);
        let t = (ep.min(last) as f32) / last as f32;
        1.0 + (self.lr_end - 1.0) * t
    }

    /// Whether the teacher is consulted in episode `ep` (β > 0 or λ > 0).
    pub fn active(&self, ep: u64) -> bool {
        self.dagger(ep) || self.weight_at(ep) > 0.0
    }
}

/// One labelled lower-layer state.
#[derive(Clone, Debug)]
struct LowerSample {
    obs: Vec<f32>,
    target: [f32; 2],
    /// The label twins' u₁ ([`ImitationConfig::label_twins`]; empty without).
    alts: Vec<f32>,
}

/// One labelled upper-layer decision.
#[derive(Clone, Debug)]
struct UpperSample {
    obs: Vec<f32>,
    mask: Vec<bool>,
    label: usize,
}

/// How close the learner's own greedy choices are to the teacher's on the states visited (the
/// measure of what the HRL observations let the networks express), summed since the last
/// [`FitStats::take`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitStats {
    /// Agent-steps compared.
    pub steps: u64,
    /// Σ |heading of the learner − heading of the teacher|, rad (wrapped to [0, π]).
    pub heading_err: f64,
    /// Σ |speed of the learner − speed of the teacher|, m/s.
    pub speed_err: f64,
    /// Agent-steps with a heading error under 30°.
    pub heading_close: u64,
    /// Agent-steps compared with some enemy in the agent's view (engaged).
    pub engaged_steps: u64,
    /// Σ heading error over the engaged agent-steps, rad.
    pub engaged_heading_err: f64,
    /// Task decisions compared (teacher's task allowed by the mask).
    pub decisions: u64,
    /// Decisions where the learner's greedy task is the teacher's.
    pub agree: u64,
    /// Decisions where the teacher's declared task was not allowed by the HRL mask.
    pub infeasible: u64,
    /// Σ of the lower layer's imitation losses of the steps taken.
    pub lower_loss: f64,
    /// Lower imitation steps taken.
    pub updates: u64,
    /// Σ of the upper layer's imitation losses of the steps taken.
    pub upper_loss: f64,
    /// Upper imitation steps taken.
    pub upper_updates: u64,
}

impl FitStats {
    /// Mean heading error, degrees.
    pub fn heading_err_deg(&self) -> f64 {
        self.heading_err.to_degrees() / self.steps.max(1) as f64
    }
    /// Mean speed error, m/s.
    pub fn speed_err(&self) -> f64 {
        self.speed_err / self.steps.max(1) as f64
    }
    /// Fraction of agent-steps with the heading within 30° of the teacher's.
    pub fn heading_close(&self) -> f64 {
        self.heading_close as f64 / self.steps.max(1) as f64
    }
    /// Mean heading error over the agent-steps with an enemy in view, degrees.
    pub fn engaged_heading_err_deg(&self) -> f64 {
        self.engaged_heading_err.to_degrees() / self.engaged_steps.max(1) as f64
    }
    /// Fraction of the agent-steps compared that had an enemy in view.
    pub fn engaged_share(&self) -> f64 {
        self.engaged_steps as f64 / self.steps.max(1) as f64
    }
    /// Fraction of the (allowed) teacher task choices the learner's greedy choice matches.
    pub fn agreement(&self) -> f64 {
        self.agree as f64 / self.decisions.max(1) as f64
    }
    /// Fraction of the teacher's task choices the mask did not allow.
    pub fn infeasible_rate(&self) -> f64 {
        self.infeasible as f64 / (self.decisions + self.infeasible).max(1) as f64
    }
    /// Adds one agent-step: heading difference `dh` (rad, ≥ 0), speed difference `ds` (m/s),
    /// and whether an enemy was in the agent's view.
    pub fn add_step(&mut self, dh: f32, ds: f32, engaged: bool) {
        self.steps += 1;
        self.heading_err += f64::from(dh);
        self.speed_err += f64::from(ds);
        if dh < 30f32.to_radians() {
            self.heading_close += 1;
        }
        if engaged {
            self.engaged_steps += 1;
            self.engaged_heading_err += f64::from(dh);
        }
    }
    /// Adds `o`'s sums to these.
    pub fn add(&mut self, o: &FitStats) {
        self.steps += o.steps;
        self.heading_err += o.heading_err;
        self.speed_err += o.speed_err;
        self.heading_close += o.heading_close;
        self.engaged_steps += o.engaged_steps;
        self.engaged_heading_err += o.engaged_heading_err;
        self.decisions += o.decisions;
        self.agree += o.agree;
        self.infeasible += o.infeasible;
        self.lower_loss += o.lower_loss;
        self.updates += o.updates;
        self.upper_loss += o.upper_loss;
        self.upper_updates += o.upper_updates;
    }

    /// Adds one lower imitation step's loss.
    pub fn add_lower_loss(&mut self, loss: f32) {
        self.lower_loss += f64::from(loss);
        self.updates += 1;
    }
    /// Adds one upper imitation step's loss.
    pub fn add_upper_loss(&mut self, loss: f32) {
        self.upper_loss += f64::from(loss);
        self.upper_updates += 1;
    }

    /// Returns the sums and starts again from zero.
    pub fn take(&mut self) -> FitStats {
        std::mem::take(self)
    }
}

/// One drawn imitation mini-batch of the lower actor ([`Imitation::lower_batches`]).
#[derive(Clone, Debug)]
pub struct LowerBatch {
    obs: Vec<f32>,
    targets: Vec<f32>,
    /// The label twins' u₁ of every row, one after the other, and how many each row has.
    alts: Vec<f32>,
    alt_counts: Vec<u32>,
    rows: usize,
    /// The factor of the actor's learning rate for this step ([`Imitation::lr_scale`] when
    /// drawn).
    lr_scale: f32,
}

impl LowerBatch {
    /// The imitation step on `lower` with weight `weight`; returns the unweighted loss.
    pub fn apply(&self, lower: &mut learning::maddpg::Maddpg, weight: f32) -> f32 {
        let lr = lower.cfg.lr_actor * f64::from(self.lr_scale);
        lower.imitate_at(
            &self.obs,
            &self.targets,
            learning::maddpg::Alternatives {
                headings: &self.alts,
                counts: &self.alt_counts,
            },
            self.rows,
            weight,
            lr,
        )
    }
}

/// One drawn imitation mini-batch of the upper Q-network ([`Imitation::upper_batch`]).
#[derive(Clone, Debug)]
pub struct UpperBatch {
    obs: Vec<f32>,
    masks: Vec<bool>,
    labels: Vec<usize>,
    margin: f32,
}

impl UpperBatch {
    /// The imitation step on `upper` with weight `weight`; returns the unweighted loss.
    pub fn apply(&self, upper: &mut learning::dqn::Dqn, weight: f32) -> f32 {
        upper.imitate(&self.obs, &self.masks, &self.labels, weight, self.margin)
    }
}

/// What an update point does to the lower layer's networks, besides the imitation steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LowerUpdate {
    /// Nothing (a pure-DAgger episode: the actor learns only by imitation, and no RL phase
    /// follows for which the critic would learn).
    Nothing,
    /// The critic alone (a DAgger episode, or the critic warm-up of a fine-tune).
    Critic,
    /// The critic and the actor (eq. 23–25).
    Full,
}

impl LowerUpdate {
    /// The update of an episode that is a DAgger one (`dagger`) or not, with the imitation
    /// data set `im` when a teacher is active: in a DAgger episode the critic learns the cloned
    /// policy's values for the RL phase that follows; with [`ImitationConfig::only`] there is no
    /// such phase, and the actor's imitation steps never read the critic, so it is left alone.
    pub(crate) fn of(dagger: bool, im: Option<&Imitation>) -> Self {
        match (dagger, im) {
            (true, Some(im)) if !im.trains_critic() => Self::Nothing,
            (true, _) => Self::Critic,
            (false, _) => Self::Full,
        }
    }

    /// Applies it to `lower`.
    pub(crate) fn run(self, lower: &mut learning::maddpg::Maddpg) {
        match self {
            Self::Nothing => {}
            Self::Critic => {
                lower.update_critic();
            }
            Self::Full => {
                lower.update();
            }
        }
    }
}

/// The teacher and the aggregated data set of a run.
pub struct Imitation {
    /// Configuration.
    pub cfg: ImitationConfig,
    /// The teacher strategy.
    pub teacher: Entrant,
    lower: Replay<LowerSample>,
    /// The labelled lower states in contact (filled only with [`ImitationConfig::engaged_share`]).
    engaged: Replay<LowerSample>,
    upper: Replay<UpperSample>,
    rng: ChaCha8Rng,
    /// Fit since the last log line.
    pub stats: FitStats,
    /// The factor of the lower actor's learning rate the mini-batches drawn now carry (the
    /// trainers set it each episode from [`ImitationConfig::lr_scale_at`]; 1 at first).
    pub lr_scale: f32,
}

impl Imitation {
    /// An empty data set for `teacher`; `seed` fixes the mini-batch sampling.
    pub fn new(cfg: ImitationConfig, teacher: Entrant, seed: u64) -> Self {
        Self {
            lower: Replay::new(cfg.buffer),
            engaged: Replay::new(if cfg.engaged_share > 0.0 {
                (cfg.buffer / 2).max(1)
            } else {
                1
            }),
            upper: Replay::new(cfg.buffer),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x494d_4954),
            cfg,
            teacher,
            stats: FitStats::default(),
            lr_scale: 1.0,
        }
    }

    /// Lower-layer samples held.
    pub fn lower_len(&self) -> usize {
        self.lower.len()
    }

    /// Upper-layer samples held.
    pub fn upper_len(&self) -> usize {
        self.upper.len()
    }

    /// Adds a labelled lower state; `engaged`: an enemy was in the agent's view.
    pub fn push_lower(&mut self, obs: &[f32], target: [f32; 2], engaged: bool) {
        self.push_lower_with(obs, target, &[], engaged);
    }

    /// [`Imitation::push_lower`] with the label twins' u₁ (`alts`,
    /// [`ImitationConfig::label_twins`]).
    pub fn push_lower_with(&mut self, obs: &[f32], target: [f32; 2], alts: &[f32], engaged: bool) {
        let s = LowerSample {
            obs: obs.to_vec(),
            target,
            alts: alts.to_vec(),
        };
        if engaged && self.cfg.engaged_share > 0.0 {
            self.engaged.push(s.clone());
        }
        self.lower.push(s);
    }

    /// Labelled lower states in contact held (0 without [`ImitationConfig::engaged_share`]).
    pub fn engaged_len(&self) -> usize {
        self.engaged.len()
    }

    /// Adds a labelled upper decision.
    pub fn push_upper(&mut self, obs: &[f32], mask: &[bool], label: usize) {
        self.upper.push(UpperSample {
            obs: obs.to_vec(),
            mask: mask.to_vec(),
            label,
        });
    }

    /// [`ImitationConfig::lower_steps`] imitation steps of the lower actor with weight `weight`,
    /// one mini-batch each (nothing before a batch is held).
    pub fn step_lower(&mut self, lower: &mut learning::maddpg::Maddpg, weight: f32) {
        for batch in self.lower_batches() {
            let loss = batch.apply(lower, weight);
            self.stats.add_lower_loss(loss);
        }
    }

    /// The mini-batches of the next [`Imitation::step_lower`], drawn now (none before a batch
    /// is held): what the step would sample, so that the step itself can run elsewhere.
    pub fn lower_batches(&mut self) -> Vec<LowerBatch> {
        let b = self.cfg.batch.max(1);
        if self.lower.len() < b {
            return Vec::new();
        }
        // Samples from the contact ring: none until it holds any.
        let from_engaged = if self.engaged.is_empty() {
            0
        } else {
            ((self.cfg.engaged_share.clamp(0.0, 1.0) * b as f32).round() as usize).min(b)
        };
        let steps = self.cfg.lower_steps.max(1) as usize;
        let mut batches = Vec::with_capacity(steps);
        for _ in 0..steps {
            let mut batch = LowerBatch {
                obs: Vec::new(),
                targets: Vec::with_capacity(b * 2),
                alts: Vec::new(),
                alt_counts: Vec::with_capacity(b),
                rows: b,
                lr_scale: self.lr_scale,
            };
            let mut add = |s: &LowerSample| {
                batch.obs.extend_from_slice(&s.obs);
                batch.targets.extend_from_slice(&s.target);
                batch.alts.extend_from_slice(&s.alts);
                batch.alt_counts.push(s.alts.len() as u32);
            };
            for i in self.lower.sample_indices(&mut self.rng, b - from_engaged) {
                add(self.lower.get(i));
            }
            if from_engaged > 0 {
                for i in self.engaged.sample_indices(&mut self.rng, from_engaged) {
                    add(self.engaged.get(i));
                }
            }
            batches.push(batch);
        }
        batches
    }

    /// One imitation step of the upper Q-network with weight `weight`, on half a batch (there
    /// are h times fewer decisions than steps).
    pub fn step_upper(&mut self, upper: &mut learning::dqn::Dqn, weight: f32) {
        if let Some(batch) = self.upper_batch() {
            let loss = batch.apply(upper, weight);
            self.stats.add_upper_loss(loss);
        }
    }

    /// The mini-batch of the next [`Imitation::step_upper`], drawn now (`None` before half a
    /// batch is held).
    pub fn upper_batch(&mut self) -> Option<UpperBatch> {
        let b = (self.cfg.batch / 2).max(1);
        if self.upper.len() < b {
            return None;
        }
        let mut batch = UpperBatch {
            obs: Vec::new(),
            masks: Vec::new(),
            labels: Vec::with_capacity(b),
            margin: self.cfg.margin,
        };
        for i in self.upper.sample_indices(&mut self.rng, b) {
            let s = self.upper.get(i);
            batch.obs.extend_from_slice(&s.obs);
            batch.masks.extend_from_slice(&s.mask);
            batch.labels.push(s.label);
        }
        Some(batch)
    }

    /// Whether a DAgger episode's update points update the lower critic (there is an RL phase
    /// to come: not [`ImitationConfig::only`]).
    fn trains_critic(&self) -> bool {
        !self.cfg.only
    }

    /// Whether an agent executes the teacher's action, with probability `beta`.
    pub fn coin(&mut self, beta: f32) -> bool {
        beta > 0.0 && self.rng.random::<f32>() < beta
    }
}

/// The teacher's command for agent `id` in `commands`.
pub fn command_for(commands: &[Command], id: u32) -> Option<&Command> {
    commands.iter().find(|c| c.id == id)
}

/// The actor output that stands for the teacher's command `c` of an agent whose reference
/// heading (u₁ = 0) is `psi`, clamped inside tanh's range so the regression target is reachable.
pub fn target_of(c: &Command, psi: f32, max_speed: f32) -> [f32; 2] {
    let [u0, u1] = from_command(c.speed.clamp(0.0, max_speed), c.heading, psi, max_speed);
    [u0.clamp(-0.995, 0.995), u1.clamp(-0.995, 0.995)]
}

/// Creates the teacher for the learner's side of the match `info` describes (the teacher sees
/// the learner's own view, so it gets the learner's match information and its own
/// configuration).
pub fn create_teacher(
    teacher: &Entrant,
    info: &plugins_sdk::MatchInfo,
) -> anyhow::Result<plugins_sdk::StrategyBox> {
    let mut info = info.clone();
    info.config = teacher.config.as_str().into();
    teacher
        .source
        .create(&info)
        .map_err(|e| anyhow::anyhow!("creating the teacher {}: {e}", teacher.id().name))
}

/// Adds to `f` how far the actor output `u` (reference heading `psi`) is from the teacher's
/// command `c`, as the commands they stand for.
pub fn compare(
    f: &mut FitStats,
    u: [f32; 2],
    psi: f32,
    c: &Command,
    max_speed: f32,
    engaged: bool,
) {
    let (speed, heading) = learning::action::to_command(u, psi, max_speed);
    f.add_step(
        plugins_sdk::wrap_angle(heading - c.heading).abs(),
        (speed - c.speed.clamp(0.0, max_speed)).abs(),
        engaged,
    );
}

/// The teacher's commands for `view`.
pub fn teach(
    teacher: &mut plugins_sdk::StrategyBox,
    view: &TeamView,
    out: &mut plugins_sdk::RVec<Command>,
) -> anyhow::Result<()> {
    out.clear();
    teacher
        .decide(view, out)
        .into_result()
        .map_err(|e| anyhow::anyhow!("the teacher failed: {e}"))
}

/// What the twin of [`teacher_noise`] differs from the teacher in.
#[derive(Clone)]
pub enum Twin {
    /// Its strategy seed only.
    Seed,
    /// Its seed, and it is created afresh every step, so it decides on the current view alone
    /// (no tracks, contact counters or plans of earlier steps): how much of the teacher's choice
    /// a learner that sees only the present could not know.
    Memoryless,
    /// Its seed, and every enemy position it is shown moves by a Gaussian offset of this
    /// standard deviation (m; one offset per enemy and step, the same in every agent's view and
    /// in the intel): how much the teacher's choice changes between states a learner can hardly
    /// tell apart.
    Jitter(f32),
    /// Not the teacher but this student (a trained model as its plugin plays it): its fit to
    /// the teacher on the teacher's states, against its fit on its own (how much of its error
    /// comes from states the teacher's play does not reach).
    Student(Entrant),
}

/// `view` with every enemy position moved by a Gaussian offset of standard deviation `sigma`,
/// one per enemy id (drawn from `rng` in id order of first appearance).
pub(crate) fn jittered(view: &TeamView, sigma: f32, rng: &mut ChaCha8Rng) -> TeamView {
    use rand_distr::{Distribution, Normal};
    let normal = Normal::new(0.0f32, sigma.max(0.0)).expect("a standard deviation ≥ 0");
    let mut offsets: Vec<(u32, plugins_sdk::Vec2f)> = Vec::new();
    let mut offset_of = |id: u32, rng: &mut ChaCha8Rng| {
        if let Some((_, o)) = offsets.iter().find(|(i, _)| *i == id) {
            return *o;
        }
        let o = plugins_sdk::Vec2f::new(normal.sample(rng), normal.sample(rng));
        offsets.push((id, o));
        o
    };
    let mut v = view.clone();
    for e in v.intel.iter_mut() {
        let o = offset_of(e.id, rng);
        e.pos = plugins_sdk::Vec2f::new(e.pos.x + o.x, e.pos.y + o.y);
    }
    for a in v.agents.iter_mut() {
        for e in a.enemies.iter_mut() {
            let o = offset_of(e.id, rng);
            e.pos = plugins_sdk::Vec2f::new(e.pos.x + o.x, e.pos.y + o.y);
        }
    }
    v
}

/// The teacher's disagreement with itself: the teacher plays `opponent` (its own commands
/// executed) while twins, created with another strategy seed and differing as each of `twins`
/// says, watch the same views; each twin's commands are compared with the teacher's as a
/// learner's would be ([`FitStats`]: heading and speed error, and the engaged share), one
/// [`FitStats`] per twin in `twins`' order. The matches are played once for all the twins. A
/// stochastic teacher (the Heuristic's evolutionary search) cannot be cloned more closely than
/// [`Twin::Seed`]'s on average; a [`Twin::Student`] watches in the same way.
pub fn teacher_noise(
    teacher: &Entrant,
    opponent: &Entrant,
    scale: u32,
    params: plugins_sdk::Params,
    seed0: u64,
    instances: u64,
    twins: &[Twin],
) -> anyhow::Result<Vec<FitStats>> {
    use anyhow::Context;
    let mut fits = vec![FitStats::default(); twins.len()];
    for i in 0..instances {
        for side in [plugins_sdk::Side::Blue, plugins_sdk::Side::Red] {
            let mut env = arena_host::env::TrainEnv::new(scale, params, side, opponent.clone());
            env.reset(seed0 + i).context("reset")?;
            let info = env.match_info();
            let mut me = create_teacher(teacher, &info)?;
            let mut twin_info = info.clone();
            twin_info.seed ^= 0x5eed_7717;
            // Per twin: the strategy, its jitter's generator and its commands.
            let mut watchers = twins
                .iter()
                .map(|kind| {
                    let rng = ChaCha8Rng::seed_from_u64(twin_info.seed ^ 0x6a17_7e55);
                    let strategy = match kind {
                        Twin::Student(s) => create_teacher(s, &twin_info)
                            .context("creating the student (the model as its plugin)")?,
                        _ => create_teacher(teacher, &twin_info)?,
                    };
                    Ok((kind, strategy, rng, plugins_sdk::RVec::new()))
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let mut a = plugins_sdk::RVec::new();
            loop {
                let view = env.view().clone();
                teach(&mut me, &view, &mut a)?;
                for ((kind, twin, rng, b), f) in watchers.iter_mut().zip(fits.iter_mut()) {
                    match kind {
                        Twin::Seed | Twin::Student(_) => teach(twin, &view, b)?,
                        Twin::Memoryless => {
                            *twin = create_teacher(teacher, &twin_info)?;
                            teach(twin, &view, b)?;
                        }
                        Twin::Jitter(sigma) => teach(twin, &jittered(&view, *sigma, rng), b)?,
                    }
                    for agent in view.agents.iter() {
                        let (Some(x), Some(y)) =
                            (command_for(&a, agent.me.id), command_for(b, agent.me.id))
                        else {
                            continue;
                        };
                        f.add_step(
                            plugins_sdk::wrap_angle(x.heading - y.heading).abs(),
                            (x.speed - y.speed).abs(),
                            !agent.enemies.is_empty(),
                        );
                    }
                }
                if env.step(&a).context("step")?.done {
                    break;
                }
            }
        }
    }
    Ok(fits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_and_weight_schedules() {
        let mut c = ImitationConfig::new("heuristic");
        c.dagger_episodes = 10;
        c.fade_episodes = 4;
        c.weight = 0.5;
        assert_eq!(c.beta(0), 1.0);
        assert_eq!(c.beta(5), 0.5);
        assert_eq!(c.beta(10), 0.0);
        assert_eq!(c.weight_at(3), 1.0);
        assert_eq!(c.weight_at(10), 0.5);
        assert_eq!(c.weight_at(12), 0.25);
        assert_eq!(c.weight_at(14), 0.0);
        assert!(c.active(13) && !c.active(14));
        c.only = true;
        assert_eq!((c.beta(5), c.beta(10), c.beta(500)), (0.5, 0.0, 0.0));
        assert!(c.dagger(500) && c.active(500));
        assert_eq!(c.weight_at(500), 1.0);
    }

    #[test]
    fn a_jittered_view_moves_each_enemy_by_one_offset_everywhere() {
        use plugins_sdk::{AgentState, AgentView, EnemyInfo, RVec, Task, Vec2f};
        let enemy = |id, x| EnemyInfo {
            id,
            pos: Vec2f::new(x, 1.0),
            vel: Vec2f::ZERO,
            heading: 0.0,
        };
        let agent = |id, enemies: Vec<EnemyInfo>| AgentView {
            me: AgentState {
                id,
                pos: Vec2f::new(0.0, id as f32),
                vel: Vec2f::ZERO,
                heading: 0.0,
            },
            task: Task::Search,
            subgoal: Vec2f::ZERO,
            allies: RVec::new(),
            enemies: enemies.into_iter().collect(),
        };
        let view = TeamView {
            step: 3,
            agents: vec![
                agent(0, vec![enemy(7, 5.0), enemy(8, 6.0)]),
                agent(1, vec![enemy(8, 6.0)]),
            ]
            .into_iter()
            .collect(),
            intel: vec![enemy(7, 5.0), enemy(8, 6.0)].into_iter().collect(),
            enemies_alive: 2,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let v = jittered(&view, 0.01, &mut rng);
        let off = |e: &EnemyInfo, x: f32| (e.pos.x - x, e.pos.y - 1.0);
        let (o7, o8) = (off(&v.intel[0], 5.0), off(&v.intel[1], 6.0));
        assert_ne!(o7, (0.0, 0.0));
        assert_ne!(o7, o8, "one offset per enemy");
        assert!(o7.0.abs() < 0.06 && o7.1.abs() < 0.06, "{o7:?}");
        assert_eq!(off(&v.agents[0].enemies[0], 5.0), o7);
        assert_eq!(off(&v.agents[0].enemies[1], 6.0), o8);
        assert_eq!(
            off(&v.agents[1].enemies[0], 6.0),
            o8,
            "the same in every view"
        );
        assert_eq!(
            v.agents[1].me, view.agents[1].me,
            "the agents are not moved"
        );
        assert_eq!(jittered(&view, 0.0, &mut rng), view);
    }

    /// The teacher's twins watched in one pass give what each gives watched alone; a twin shown
    /// the enemies off disagrees with a deterministic teacher, one with another seed does not.
    #[test]
    fn the_teachers_twins_in_one_pass_are_each_as_alone_and_a_student_watches_as_they_do() {
        let entrant = |s: std::sync::Arc<dyn arena_host::plugin::StrategySource>| Entrant {
            source: s,
            config: String::new(),
        };
        let rush = entrant(std::sync::Arc::new(arena_host::plugin::InProcess::new::<
            strategy_rush::Rush,
        >()));
        let idle = entrant(std::sync::Arc::new(arena_host::plugin::InProcess::new::<
            strategy_idle::Idle,
        >()));
        let noise = |twins: &[Twin]| {
            teacher_noise(&rush, &idle, 3, plugins_sdk::Params::default(), 7, 1, twins)
                .expect("teacher noise")
        };
        let both = noise(&[Twin::Seed, Twin::Jitter(0.5)]);
        assert_eq!(both.len(), 2);
        assert_eq!(both[0], noise(&[Twin::Seed])[0]);
        assert_eq!(both[1], noise(&[Twin::Jitter(0.5)])[0]);
        assert!(both[0].steps > 0 && both[0].steps == both[1].steps);
        assert_eq!(both[0].heading_err, 0.0, "rush is deterministic");
        assert!(
            both[1].heading_err > 0.0,
            "the jittered twin heads elsewhere"
        );
        // The student watches in the teacher's place: rush as its own student fits exactly,
        // idle (standing still) does not.
        let same = noise(&[Twin::Student(rush.clone())])[0];
        assert_eq!(same, both[0]);
        let other = noise(&[Twin::Student(idle.clone())])[0];
        assert_eq!(other.steps, same.steps);
        assert!(other.speed_err > 0.0, "idle stands where rush runs");
    }

    #[test]
    fn the_imitation_learning_rate_falls_linearly_to_its_end_factor() {
        let mut c = ImitationConfig::new("heuristic");
        assert_eq!(c.lr_scale_at(0, 100), 1.0);
        assert_eq!(c.lr_scale_at(99, 100), 1.0, "constant by default");
        c.lr_end = 0.1;
        assert_eq!(c.lr_scale_at(0, 101), 1.0);
        assert!((c.lr_scale_at(50, 101) - 0.55).abs() < 1e-6);
        assert!((c.lr_scale_at(100, 101) - 0.1).abs() < 1e-6);
        assert!(
            (c.lr_scale_at(500, 101) - 0.1).abs() < 1e-6,
            "held after the last"
        );
        assert_eq!(c.lr_scale_at(0, 1), 1.0, "a one-episode run");
    }

    #[test]
    fn a_smaller_learning_rate_factor_moves_the_actor_less() {
        use learning::maddpg::{Maddpg, MaddpgConfig};
        let teacher = Entrant {
            source: std::sync::Arc::new(arena_host::plugin::InProcess::new::<strategy_rush::Rush>()),
            config: String::new(),
        };
        let moved = |scale: f32| {
            let mut cfg = ImitationConfig::new("rush");
            cfg.batch = 4;
            let mut im = Imitation::new(cfg, teacher.clone(), 1);
            im.lr_scale = scale;
            let mut m = Maddpg::new(MaddpgConfig::new(6, 0, 0), 1);
            for k in 0..8 {
                im.push_lower(&[k as f32 * 0.1; 6], [0.5, -0.5], false);
            }
            let before = m.actor().net.flat_params();
            im.step_lower(&mut m, 1.0);
            let after = m.actor().net.flat_params();
            before
                .iter()
                .flatten()
                .zip(after.iter().flatten())
                .map(|(a, b)| f64::from((a - b).abs()))
                .sum::<f64>()
        };
        let (full, tenth) = (moved(1.0), moved(0.1));
        assert!(tenth > 0.0 && tenth < 0.2 * full, "{tenth} against {full}");
    }

    #[test]
    fn lower_steps_take_that_many_mini_batches() {
        use learning::maddpg::{Maddpg, MaddpgConfig};
        let teacher = Entrant {
            source: std::sync::Arc::new(arena_host::plugin::InProcess::new::<strategy_rush::Rush>()),
            config: String::new(),
        };
        let mut cfg = ImitationConfig::new("rush");
        cfg.batch = 4;
        cfg.lower_steps = 3;
        let mut im = Imitation::new(cfg, teacher, 1);
        let mut m = Maddpg::new(MaddpgConfig::new(6, 0, 0), 1);
        im.step_lower(&mut m, 1.0);
        assert_eq!(im.stats.updates, 0, "nothing before a batch is held");
        for k in 0..8 {
            im.push_lower(&[k as f32 * 0.1; 6], [0.5, -0.5], false);
        }
        let before = m.actor().net.flat_params();
        im.step_lower(&mut m, 1.0);
        assert_eq!(im.stats.updates, 3);
        assert_ne!(m.actor().net.flat_params(), before, "the actor learned");
        assert_eq!(im.engaged_len(), 0, "no contact ring without a share");
    }

    #[test]
    fn an_engaged_share_draws_the_contact_states_apart() {
        use learning::maddpg::{Maddpg, MaddpgConfig};
        let teacher = Entrant {
            source: std::sync::Arc::new(arena_host::plugin::InProcess::new::<strategy_rush::Rush>()),
            config: String::new(),
        };
        // One labelled state in contact among 63 out of it, with the opposite target: with
        // the whole batch drawn from the contact ring the actor moves toward its target; drawn
        // from all states alike it moves away from it.
        let contact = [1.0f32; 6];
        let run = |share: f32| {
            let mut cfg = ImitationConfig::new("rush");
            cfg.batch = 8;
            cfg.engaged_share = share;
            let mut im = Imitation::new(cfg, teacher.clone(), 1);
            let mut m = Maddpg::new(MaddpgConfig::new(6, 0, 0), 1);
            for k in 0..63 {
                im.push_lower(&[k as f32 * 0.01; 6], [-0.9, -0.9], false);
            }
            im.push_lower(&contact, [0.9, 0.9], true);
            let before = m.actor().act(&contact, 1);
            for _ in 0..30 {
                im.step_lower(&mut m, 1.0);
            }
            (im.engaged_len(), before, m.actor().act(&contact, 1))
        };
        let (held, before, after) = run(1.0);
        assert_eq!(held, 1);
        assert!(
            after[0] > before[0] && after[1] > before[1],
            "{before:?} → {after:?}"
        );
        let (held, before, after) = run(0.0);
        assert_eq!(held, 0);
        assert!(after[0] < before[0], "{before:?} → {after:?}");
    }

    #[test]
    fn a_target_stands_for_the_teacher_command() {
        let c = Command {
            id: 0,
            speed: 1.5,
            heading: 2.0,
            task: plugins_sdk::Task::Chase,
            subgoal: plugins_sdk::Vec2f::ZERO,
        };
        let u = target_of(&c, 0.5, 2.0);
        let (s, h) = learning::action::to_command(u, 0.5, 2.0);
        assert!((s - 1.5).abs() < 1e-5 && (h - 2.0).abs() < 1e-5);
        // Turning about: clamped inside tanh's range, within a degree of the heading.
        let back = Command {
            heading: 0.5 + std::f32::consts::PI,
            ..c
        };
        let u = target_of(&back, 0.5, 2.0);
        let (_, h) = learning::action::to_command(u, 0.5, 2.0);
        assert!(plugins_sdk::wrap_angle(h - back.heading).abs() < 1f32.to_radians());
    }
}
