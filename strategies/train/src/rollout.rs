//! Parallel rollouts: K episodes played at once on a rayon pool, each by a [`Frozen`] copy of
//! the networks taken when the K start (with its own random stream, seeded by the run's seed and
//! the episode's index), which records what the episode would have handed the learners. The
//! records are applied to the learners in episode order ([`prepare`]), each as soon as it is in
//! ([`Slot`]), with the same updates per team step as the live loop, the two layers' networks
//! learning side by side on the pool. A run is therefore determined by its seed and K, whatever
//! the number of threads; it differs from the live loop (K = 0) in that the networks an episode
//! plays with lag the updates by up to K episodes.

use std::panic::AssertUnwindSafe;
use std::sync::Mutex;
use std::time::Duration;

use anyhow::{Result, anyhow};
use learning::dqn::{Dqn, DqnTransition, masked_argmax};
use learning::hrl::{HrlSubgoals, LowerLayout};
use learning::maddpg::{Actor, Maddpg, TeamTransition};
use learning::mlp::{Head, Mlp, rows, to_vec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::hrl::Learners;
use crate::hrl_episode::{Brain, Feed};
use crate::imitation::{FitStats, Imitation, LowerBatch, LowerUpdate, UpperBatch};
use crate::pipeline::lock;

/// What an episode handed its brain, in order.
enum Event {
    Upper(DqnTransition),
    Decided,
    Lower(TeamTransition),
    LowerLabel(Vec<f32>, [f32; 2], Vec<f32>, bool),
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
    guard: bool,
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
            guard: false,
        }
    }

    /// The same brain, its commands turned by the `hrl` plugin's wall guard when `guard` (a
    /// greedy evaluation as the plugin deploys the model).
    pub(crate) fn with_guard(mut self, guard: bool) -> Self {
        self.guard = guard;
        self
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
    fn guard(&self) -> bool {
        self.guard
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
    fn lower_label(&mut self, obs: &[f32], target: [f32; 2], alts: &[f32], engaged: bool) {
        self.events.push(Event::LowerLabel(
            obs.to_vec(),
            target,
            alts.to_vec(),
            engaged,
        ));
    }
    fn upper_label(&mut self, obs: &[f32], mask: &[bool], label: usize) {
        self.events
            .push(Event::UpperLabel(obs.to_vec(), mask.to_vec(), label));
    }
}

/// What the lower layer's networks do with a record, in order.
pub(crate) enum LowerJob {
    /// The exploration draws the episode made (σ's schedule).
    Explored(u64),
    Remember(TeamTransition),
    Update(LowerUpdate),
    Imitate(LowerBatch, f32),
}

/// What the upper layer's network does with a record, in order.
pub(crate) enum UpperJob {
    /// The exploration draws the episode made (ε's schedule).
    Explored(u64),
    Remember(DqnTransition),
    Update,
    Imitate(UpperBatch, f32),
}

/// One episode's record as one job list per layer.
pub(crate) struct Prepared {
    pub(crate) lower: Vec<LowerJob>,
    pub(crate) upper: Vec<UpperJob>,
}

/// Splits what `f` recorded into the jobs the live loop would have made of it (stores, updates
/// and imitation steps, and the advance of the exploration schedules by the draws the episode
/// made), one list per layer, and adds its fit to the teacher and its labels to `feed`.
///
/// This runs on the applying thread in episode order: the imitation mini-batches are drawn here
/// (the one sampling stream of the data set is drawn in the live loop's order and the data set
/// changes only here). Each layer's networks then take their own lists in order
/// ([`run_lower`], [`run_upper`], on a [`crate::pipeline::Chain`] each); nothing one layer's jobs
/// touch is touched by the other's, so the networks, and the loss sums added in each layer's
/// order ([`add_losses`]), are those of the sequential replay, whatever the pool's size.
pub(crate) fn prepare(f: Frozen, feed: &mut Feed<'_>) -> Prepared {
    let mut lower = vec![LowerJob::Explored(f.perturbs)];
    let mut upper = vec![UpperJob::Explored(f.explores)];
    feed.fit().add(&f.fit);
    for e in f.events {
        match e {
            Event::Upper(t) => upper.push(UpperJob::Remember(t)),
            Event::Decided => {
                upper.push(UpperJob::Update);
                if let Some(batch) = feed.im.as_mut().and_then(|im| im.upper_batch()) {
                    upper.push(UpperJob::Imitate(batch, feed.weight));
                }
            }
            Event::Lower(t) => {
                lower.push(LowerJob::Remember(t));
                if feed.count_step() {
                    lower.push(LowerJob::Update(LowerUpdate::of(
                        feed.dagger,
                        feed.im.as_deref(),
                    )));
                    if let Some(im) = feed.im.as_mut() {
                        for batch in im.lower_batches() {
                            lower.push(LowerJob::Imitate(batch, feed.weight));
                        }
                    }
                }
            }
            Event::LowerLabel(o, t, a, e) => feed.lower_label(&o, t, &a, e),
            Event::UpperLabel(o, m, l) => feed.upper_label(&o, &m, l),
        }
    }
    Prepared { lower, upper }
}

/// Runs one of the lower layer's jobs; the loss of an imitation step.
pub(crate) fn run_lower(lower: &mut Maddpg, job: LowerJob) -> Option<f32> {
    match job {
        LowerJob::Explored(n) => lower.explore_steps += n,
        LowerJob::Remember(t) => lower.remember(t),
        LowerJob::Update(u) => u.run(lower),
        LowerJob::Imitate(b, w) => return Some(b.apply(lower, w)),
    }
    None
}

/// Runs one of the upper layer's jobs; the loss of an imitation step.
pub(crate) fn run_upper(upper: &mut Dqn, job: UpperJob) -> Option<f32> {
    match job {
        UpperJob::Explored(n) => upper.explore_steps += n,
        UpperJob::Remember(t) => upper.remember(t),
        UpperJob::Update => {
            upper.update();
        }
        UpperJob::Imitate(b, w) => return Some(b.apply(upper, w)),
    }
    None
}

/// Adds the imitation steps' losses of both layers, each in its order, to the data set's fit
/// (an imitation step exists only while the teacher is active, so there is a data set).
pub(crate) fn add_losses(imitation: Option<&mut Imitation>, lower: Vec<f32>, upper: Vec<f32>) {
    if let Some(im) = imitation {
        for loss in lower {
            im.stats.add_lower_loss(loss);
        }
        for loss in upper {
            im.stats.add_upper_loss(loss);
        }
    }
}

/// A result one pool task hands another: filled once by the task that plays an episode, taken
/// by the one that applies it.
pub(crate) struct Slot<T>(Mutex<Option<Result<T>>>);

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Self(Mutex::new(None))
    }
}

impl<T> Slot<T> {
    /// Hands over `value`.
    pub(crate) fn fill(&self, value: Result<T>) {
        *lock(&self.0) = Some(value);
    }

    /// Waits for the value, running other pool tasks (the rollouts still to play) meanwhile;
    /// to be called on a thread of the pool the filling task was spawned on.
    pub(crate) fn wait(&self) -> Result<T> {
        loop {
            if let Some(v) = lock(&self.0).take() {
                return v;
            }
            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                // Nothing left to run here: the episode is being played on another thread.
                std::thread::sleep(Duration::from_micros(100));
            }
        }
    }
}

/// `f()`, with a panic turned into an error (so that a [`Slot`] is always filled).
pub(crate) fn guarded<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".to_string());
        Err(anyhow!("a rollout panicked: {what}"))
    })
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arena_host::env::TrainEnv;
    use arena_host::game::Entrant;
    use arena_host::plugin::InProcess;
    use plugins_sdk::Side;

    use super::*;
    use crate::hrl::{HrlTrainConfig, learners};
    use crate::hrl_episode::{Learn, Live, TeachSpec, episode};
    use crate::imitation::{Imitation, ImitationConfig};
    use crate::pipeline::Chain;

    fn rush() -> Entrant {
        Entrant {
            source: Arc::new(InProcess::new::<strategy_rush::Rush>()),
            config: String::new(),
        }
    }

    /// The live loop's definition of applying a record: each event through the [`Brain`]
    /// methods of [`Live`], one after the other (what [`prepare`] and the chains replaced).
    fn replay(f: Frozen, live: &mut Live<'_>) {
        live.l.upper.explore_steps += f.explores;
        live.l.lower.explore_steps += f.perturbs;
        live.fit().add(&f.fit);
        for e in f.events {
            match e {
                Event::Upper(t) => live.upper_transition(t),
                Event::Decided => live.decided(),
                Event::Lower(t) => live.lower_transition(t),
                Event::LowerLabel(o, t, a, e) => live.lower_label(&o, t, &a, e),
                Event::UpperLabel(o, m, l) => live.upper_label(&o, &m, l),
            }
        }
    }

    /// [`prepare`] with the lower layer's jobs run on the applying thread and the upper layer's
    /// on a [`Chain`] of pool tasks, as the trainer does, on two threads, leaves both layers' networks,
    /// the step count and the fit sums exactly as the event-by-event replay does, with RL
    /// updates and imitation steps (two a point, a contact share) in the same records.
    #[test]
    fn prepared_jobs_on_a_chain_are_the_event_by_event_replay() {
        let mut cfg = HrlTrainConfig::new(3, "unused".into());
        cfg.run.params.max_steps = 60;
        cfg.run.params.obstacles_min = 0;
        cfg.run.params.obstacles_max = 0;
        cfg.maddpg.warmup = 20;
        cfg.dqn.warmup = 10;
        let mut im_cfg = ImitationConfig::new("rush");
        im_cfg.batch = 4;
        im_cfg.lower_steps = 2;
        im_cfg.engaged_share = 0.25;
        let teacher = rush();
        let learn = Learn {
            feedback: cfg.feedback,
            shaping: cfg.shaping,
            combat: cfg.combat,
            sector: cfg.sector,
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("pool");
        let run = |parallel: bool| {
            let mut l = learners(&cfg);
            let mut im = Imitation::new(im_cfg.clone(), rush(), 7);
            let mut steps = 0;
            for ep in 0..3u64 {
                let mut brain = Frozen::new(&l, episode_seed(7, ep));
                let mut env = TrainEnv::new(3, cfg.run.params, Side::Blue, rush());
                let teach = TeachSpec {
                    teacher: &teacher,
                    beta: 0.5,
                    dagger: false,
                    consistent: false,
                    canonical: false,
                    teacher_intents: false,
                    label_twins: 1,
                    label_jitter: 0.01,
                };
                episode(&mut env, ep, &mut brain, Some(learn), Some(teach)).expect("episode");
                let mut feed = Feed {
                    im: Some(&mut im),
                    weight: 0.5,
                    dagger: false,
                    update_every: 1,
                    steps: &mut steps,
                    scratch: FitStats::default(),
                };
                if parallel {
                    let p = prepare(brain, &mut feed);
                    let Learners { lower, upper, .. } = &mut l;
                    let chain = Chain::new(upper, run_upper);
                    let mut lower_losses = Vec::new();
                    pool.scope_fifo(|c| {
                        chain.push(c, p.upper);
                        for job in p.lower {
                            lower_losses.extend(run_lower(lower, job));
                        }
                    });
                    add_losses(Some(&mut im), lower_losses, chain.take_losses());
                } else {
                    replay(brain, &mut Live { l: &mut l, feed });
                }
            }
            (
                l.lower.actor().net.flat_params(),
                l.lower.critic().flat_params(),
                l.upper.network().flat_params(),
                l.lower.updates,
                l.upper.updates,
                steps,
                im.stats,
            )
        };
        let (a, b) = (run(true), run(false));
        assert!(
            a.3 > 0 && a.4 > 0 && a.6.updates > 0 && a.6.upper_updates > 0,
            "{:?}",
            (a.3, a.4, a.5, a.6)
        );
        assert_eq!(a, b);
    }
}
