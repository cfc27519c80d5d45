//! Training the single-layer DRL strategy (shared MADDPG actor) against one opponent or a mix.
//!
//! The opponent is one strategy or a mix of k (`--vs expert,heuristic`). Episode e plays
//! opponent ⌊e/2⌋ mod k on training instance ⌊e/(2k)⌋ mod `instances` (seeds `train_seed0 ..`),
//! the learner blue on even episodes and red on odd ones: every instance is played in both
//! colours against every opponent of the mix, one after the other (with k = 1 this is the
//! single-opponent schedule). Every `eval_every` episodes the deterministic actor plays every
//! validation instance (seeds from [`EVAL_SEED0`], disjoint from training seeds) in both
//! colours against every opponent; the learning curve gets the win rate (draws ½, the mean over
//! the opponents, each opponent's own at the end of the row) and the mean ± sd of the learner's
//! return across all those matches (the paper's Fig. 4 style).
//!
//! With a league ([`TrainConfig::league`], [`crate::league`]) each pair of episodes (one
//! instance, both colours, instance ⌊e/2⌋ mod `instances`) plays an opponent drawn among the
//! mix and the learner's own snapshots, by how often it still beats the learner; validation
//! plays the mix only.
//!
//! Per-agent training reward at each step (ours, see docs/learning.md):
//! `r_i = r_env + ε1·r_a,i + κ·(d_i(t) − d_i(t+1)) + w_k·(kills_i − died_i)`, with r_env the
//! team's eliminations minus losses of the step (SPEC §5), r_a,i = −1 on a collision event, a
//! potential-based shaping term on the distance d_i to the nearest enemy of the team intel,
//! κ = [`SHAPING`] per metre, and a per-agent term crediting the agent's own eliminations and
//! charging its own loss, w_k = [`TrainConfig::kill_weight`] (default [`KILL_WEIGHT`]; 0 gives
//! the first shipped set's reward).

use std::{
    path::{Path, PathBuf},
    sync::Arc,
    time::Instant,
};

use anyhow::{Context, Result, bail};
use arena_host::env::TrainEnv;
use arena_host::game::Entrant;
use learning::{
    drl::{DrlAction, DrlCodec, DrlFeatures, DrlGoal, DrlInput, EXTRA_DIM},
    maddpg::{ACTION_DIM, Maddpg, MaddpgConfig, TeamTransition},
    obs::{K_ALLIES, OBS_LAYOUT_VERSION},
    store::{Manifest, git_commit, manifest_path, save_weights},
};
use plugins_sdk::{Command, Params, Side, TeamView};
use serde::{Deserialize, Serialize};

pub use crate::common::{EVAL_SEED0, EvalCounts, schedule};
use crate::common::{RunConfig, write_curve};
use crate::imitation::{
    FitStats, Imitation, ImitationConfig, LowerUpdate, command_for, compare, create_teacher,
    target_of, teach as teach_commands,
};
use crate::league::{LeagueState, Member};
/// One row of the learning curve (the curve file's format, [`arena_results::curve`]).
pub use arena_results::curve::CurvePoint;
/// Shaping weight κ per metre of approach to the nearest known enemy.
pub const SHAPING: f32 = 0.1;
/// Default weight of the per-agent kill/death term: +w per enemy the agent's own shots
/// eliminated, −w when the agent itself is eliminated.
pub const KILL_WEIGHT: f32 = 1.0;

/// What to train.
#[derive(Clone, Debug)]
pub struct TrainConfig {
    /// What every run has (scale, instances, schedule, output …); `run.out` is the output
    /// weights path, e.g. `models/drl/v9.safetensors` (manifest beside it, `.json`).
    pub run: RunConfig,
    /// Opponent description for the manifest.
    pub opponent_name: String,
    /// Weight w_k of the per-agent kill/death reward term (0: team-shared r_env only).
    pub kill_weight: f32,
    /// MADDPG hyper-parameters.
    pub maddpg: MaddpgConfig,
    /// The imitation warm start (DAgger onto a teacher's commands, [`crate::imitation`]);
    /// `None`: RL from scratch (the paper's).
    pub imitation: Option<ImitationConfig>,
    /// What the actor's goal slot holds ([`DrlGoal::Enemy`]: the paper's).
    pub goal: DrlGoal,
    /// Which features the actor sees ([`DrlFeatures::Base`]: the paper's); the actor's input
    /// width follows it (set it with [`TrainConfig::set_features`]).
    pub features: DrlFeatures,
    /// What the actor's heading output is relative to ([`DrlAction::Own`]: the paper's).
    pub action: DrlAction,
    /// A league of this many snapshots of the learner beside the fixed opponents
    /// ([`crate::league`]); `None`: the fixed schedule over the fixed opponents.
    pub league: Option<usize>,
    /// Start the actor from these trained weights (manifest beside them; its goal slot,
    /// features, heading reference and widths must be the run's); the critic starts untrained.
    /// `None`: a seeded initialisation.
    pub init: Option<PathBuf>,
}

impl TrainConfig {
    /// SPEC defaults for scale N.
    pub fn new(scale: u32, out: PathBuf) -> Self {
        let mut maddpg = MaddpgConfig::new(DrlFeatures::Base.obs_dim(), EXTRA_DIM, K_ALLIES);
        maddpg.warmup = 300;
        Self {
            run: RunConfig::new(scale, out),
            opponent_name: String::new(),
            kill_weight: KILL_WEIGHT,
            maddpg,
            imitation: None,
            goal: DrlGoal::Enemy,
            features: DrlFeatures::Base,
            action: DrlAction::Own,
            league: None,
            init: None,
        }
    }

    /// Sets the actor's feature set and the input width of its networks to match.
    pub fn set_features(&mut self, features: DrlFeatures) {
        self.features = features;
        self.maddpg.obs_dim = features.obs_dim();
    }

    /// The actor's input: goal slot and feature set.
    pub fn input(&self) -> DrlInput {
        DrlInput {
            goal: self.goal,
            features: self.features,
            action: self.action,
        }
    }

    /// Directory of the checkpoint of this run.
    pub fn checkpoint_dir(&self) -> PathBuf {
        self.run.out.with_extension("checkpoint")
    }

    /// Path of the learning-curve CSV.
    pub fn curve_path(&self) -> PathBuf {
        self.run.out.with_extension("curve.csv")
    }
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainReport {
    /// Learning curve (one point per evaluation).
    pub curve: Vec<CurvePoint>,
    /// Team steps played.
    pub env_steps: u64,
    /// Updates made.
    pub updates: u64,
    /// Wall time of the training part (evaluations excluded), s.
    pub train_wall_s: f64,
    /// Final actor parameters (for determinism checks).
    pub actor_params: Vec<Vec<f32>>,
}

/// Progress kept in the checkpoint beside the learner's own state.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunState {
    episode: u64,
    env_steps: u64,
    train_wall_s: f64,
    curve: Vec<CurvePoint>,
    #[serde(default)]
    best: Option<(f64, u64)>,
    /// Per evaluation, the win rate against each opponent of the mix (curve order).
    #[serde(default)]
    per_opponent: Vec<Vec<f64>>,
    /// The actor's goal slot (a checkpoint from before it existed: the paper's).
    #[serde(default)]
    goal: DrlGoal,
    /// The actor's feature set (a checkpoint from before it existed: the paper's).
    #[serde(default)]
    features: DrlFeatures,
    /// The actor's heading reference (a checkpoint from before it existed: the paper's).
    #[serde(default)]
    action: DrlAction,
    /// The networks' hidden widths (absent in checkpoints from before it was recorded).
    #[serde(default)]
    hidden: Option<Vec<usize>>,
    /// The league's snapshots and scores (empty without `--league`).
    #[serde(default)]
    league: LeagueState,
}

/// One opponent of the training mix: its name (for the curve's columns) and the entrant.
#[derive(Clone)]
pub struct Opponent {
    /// Name as given to `--vs`.
    pub name: String,
    /// The strategy and its configuration.
    pub entrant: Entrant,
}

impl std::fmt::Debug for Opponent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Opponent")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// Validation of one actor against a mix: per-opponent win rates and the pooled returns.
#[derive(Clone, Debug, PartialEq)]
pub struct MixEval {
    /// Mean over the opponents of the win rate (draws ½).
    pub win_rate: f64,
    /// Win rate (draws ½) against each opponent, in mix order.
    pub per_opponent: Vec<f64>,
    /// Mean learner return over all matches.
    pub return_mean: f64,
    /// Its standard deviation over all matches.
    pub return_sd: f64,
}

/// Rows laid out by agent id (N rows); agents that are not alive keep zero rows.
struct ById {
    obs: Vec<f32>,
    extra: Vec<f32>,
    allies: Vec<i32>,
    dist: Vec<f32>,
}

/// The rows of `view` by agent id; also leaves the agents' goals in `goals` and their
/// observations in `scratch.0`, both in `view.agents` order, for the step that acts on `view`.
fn by_id(
    codec: &DrlCodec,
    view: &TeamView,
    n: usize,
    scratch: &mut (Vec<f32>, Vec<f32>),
    goals: &mut Vec<Option<plugins_sdk::Vec2f>>,
) -> ById {
    codec.goals(view, goals);
    codec.observe_with(view, goals, &mut scratch.0);
    codec.extra(view, &mut scratch.1);
    let slots = codec.ally_slots(view, K_ALLIES);
    let d = codec.obs_dim();
    let mut out = ById {
        obs: vec![0.0; n * d],
        extra: vec![0.0; n * EXTRA_DIM],
        allies: vec![-1; n * K_ALLIES],
        dist: vec![0.0; n],
    };
    for (i, a) in view.agents.iter().enumerate() {
        let id = a.me.id as usize;
        out.obs[id * d..(id + 1) * d].copy_from_slice(&scratch.0[i * d..(i + 1) * d]);
        out.extra[id * EXTRA_DIM..(id + 1) * EXTRA_DIM]
            .copy_from_slice(&scratch.1[i * EXTRA_DIM..(i + 1) * EXTRA_DIM]);
        out.allies[id * K_ALLIES..(id + 1) * K_ALLIES]
            .copy_from_slice(&slots[i * K_ALLIES..(i + 1) * K_ALLIES]);
        out.dist[id] = codec.enemy_distance(view, a).unwrap_or(0.0);
    }
    out
}

/// The teacher side of one training episode ([`crate::imitation`]).
struct Teach<'a> {
    /// The teacher and the aggregated data set.
    im: &'a mut Imitation,
    /// Probability that an agent executes the teacher's action this episode.
    beta: f32,
    /// Imitation weight λ of this episode.
    weight: f32,
    /// A DAgger episode: the actor acts greedily (it explores only through the mixing with the
    /// teacher) and learns only by imitation; its critic learns.
    dagger: bool,
}

/// Plays one episode; with `learn`, explores, stores transitions and updates; with `teach`, the
/// teacher labels every state and is mixed in (DAgger).
/// Returns (learner's summed mean-per-agent reward, result +1/0/−1, steps).
#[allow(clippy::too_many_arguments)]
fn episode(
    env: &mut TrainEnv,
    seed: u64,
    m: &mut Maddpg,
    input: DrlInput,
    learn: bool,
    update_every: u64,
    kill_weight: f32,
    steps_so_far: &mut u64,
    mut teach: Option<&mut Teach<'_>>,
) -> Result<(f64, f64, u64)> {
    let n = env.scale() as usize;
    let params = *env.params();
    let mut view = env.reset(seed).context("reset")?.clone();
    let mut teacher = match teach.as_ref() {
        Some(t) => Some(create_teacher(&t.im.teacher, &env.match_info())?),
        None => None,
    };
    let mut teacher_cmds = plugins_sdk::RVec::new();
    let codec = DrlCodec::with_input(env.map(), &params, env.scale(), input);
    let d = codec.obs_dim();
    let mut scratch = (Vec::new(), Vec::new());
    let mut cmds: Vec<Command> = Vec::new();
    let mut goals = Vec::new();
    let mut cur = by_id(&codec, &view, n, &mut scratch, &mut goals);
    let mut total = 0.0f64;
    let mut steps = 0u64;
    loop {
        // `scratch.0` and `goals` hold `view`'s observations and goals (`by_id`).
        let rows = view.agents.len();
        let greedy = !learn || teach.as_ref().is_some_and(|t| t.dagger);
        let mut acts = if greedy {
            m.act(&scratch.0, rows)
        } else {
            m.explore(&scratch.0, rows)
        };
        if let (Some(t), Some(tb)) = (teach.as_deref_mut(), teacher.as_mut()) {
            teach_commands(tb, &view, &mut teacher_cmds)?;
            for (i, a) in view.agents.iter().enumerate() {
                let Some(c) = command_for(&teacher_cmds, a.me.id) else {
                    continue;
                };
                let reference = codec.reference_for(a, goals[i]);
                let target = target_of(c, reference, params.max_speed);
                let row = i * ACTION_DIM..(i + 1) * ACTION_DIM;
                t.im.push_lower(
                    &scratch.0[i * d..(i + 1) * d],
                    target,
                    !a.enemies.is_empty(),
                );
                let u = [acts[row.start], acts[row.start + 1]];
                compare(
                    &mut t.im.stats,
                    u,
                    reference,
                    c,
                    params.max_speed,
                    !a.enemies.is_empty(),
                );
                if t.im.coin(t.beta) {
                    acts[row].copy_from_slice(&target);
                }
            }
        }
        codec.commands_with(&view, &goals, &acts, &mut cmds);
        let out = env.step(&cmds).context("step")?;
        steps += 1;
        *steps_so_far += 1;
        let next_view = if out.done {
            None
        } else {
            Some(env.view().clone())
        };
        let next = next_view
            .as_ref()
            .map(|v| by_id(&codec, v, n, &mut scratch, &mut goals));
        let mut rewards = vec![0.0f32; n];
        let mut acted = vec![false; n];
        let mut done = vec![true; n];
        let mut actions = vec![0.0f32; n * ACTION_DIM];
        for (i, a) in view.agents.iter().enumerate() {
            let id = a.me.id as usize;
            actions[id * ACTION_DIM..(id + 1) * ACTION_DIM]
                .copy_from_slice(&acts[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
        }
        for s in &out.agents {
            let id = s.id as usize;
            acted[id] = true;
            let alive_next = !s.eliminated && !out.done;
            done[id] = !alive_next;
            let shaping = match &next {
                Some(nx) if alive_next => SHAPING * (cur.dist[id] - nx.dist[id]),
                _ => 0.0,
            };
            let r_a = if s.collided { -1.0 } else { 0.0 };
            let own = s.kills as f32 - if s.eliminated { 1.0 } else { 0.0 };
            rewards[id] =
                out.r_env as f32 + params.avoidance_weight * r_a + shaping + kill_weight * own;
        }
        let active = out.agents.len().max(1) as f64;
        total += rewards.iter().map(|&r| r as f64).sum::<f64>() / active;
        if learn {
            let (next_obs, next_extra, next_allies) = match &next {
                Some(nx) => (nx.obs.clone(), nx.extra.clone(), nx.allies.clone()),
                None => (
                    vec![0.0; n * d],
                    vec![0.0; n * EXTRA_DIM],
                    vec![-1; n * K_ALLIES],
                ),
            };
            m.remember(TeamTransition {
                obs: cur.obs.clone(),
                extra: cur.extra.clone(),
                actions,
                rewards,
                acted,
                done,
                allies: cur.allies.clone(),
                next_obs,
                next_extra,
                next_allies,
            });
            if (*steps_so_far).is_multiple_of(update_every.max(1)) {
                let t = teach.as_deref_mut();
                let dagger = t.as_ref().is_some_and(|t| t.dagger);
                LowerUpdate::of(dagger, t.as_ref().map(|t| &*t.im)).run(m);
                if let Some(t) = t {
                    t.im.step_lower(m, t.weight);
                }
            }
        }
        let Some(v) = next_view else {
            return Ok((total, out.result_for(env.side()), steps));
        };
        view = v;
        if let Some(nx) = next {
            cur = nx;
        }
    }
}

/// Plays every validation instance in both colours with the deterministic actor; the return
/// counts the per-agent kill/death term with weight `kill_weight`.
/// Returns (win rate with draws ½, the returns of every match).
fn validate(
    m: &mut Maddpg,
    input: DrlInput,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    instances: u64,
    kill_weight: f32,
) -> Result<(f64, Vec<f64>)> {
    let mut score = 0.0;
    let mut returns = Vec::new();
    let mut dummy = 0u64;
    for i in 0..instances {
        for side in [Side::Blue, Side::Red] {
            let mut env = TrainEnv::new(scale, params, side, opponent.clone());
            let (ret, result, _) = episode(
                &mut env,
                EVAL_SEED0 + i,
                m,
                input,
                false,
                1,
                kill_weight,
                &mut dummy,
                None,
            )?;
            score += 0.5 * (result + 1.0);
            returns.push(ret);
        }
    }
    Ok((score / returns.len().max(1) as f64, returns))
}

fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let k = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / k;
    let var = xs.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / k;
    (mean, var.sqrt())
}

/// Plays every validation instance in both colours with the deterministic actor, with the
/// default reward ([`KILL_WEIGHT`]).
/// Returns (win rate with draws ½, mean return, sd of return).
pub fn evaluate(
    m: &mut Maddpg,
    input: DrlInput,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    instances: u64,
) -> Result<(f64, f64, f64)> {
    let (wr, returns) = validate(m, input, scale, params, opponent, instances, KILL_WEIGHT)?;
    let (mean, sd) = mean_sd(&returns);
    Ok((wr, mean, sd))
}

/// [`evaluate`] against every opponent of a mix: the win rate is the mean over the opponents,
/// the return's mean and sd are over all matches.
pub fn evaluate_mix(
    m: &mut Maddpg,
    input: DrlInput,
    scale: u32,
    params: Params,
    opponents: &[Opponent],
    instances: u64,
    kill_weight: f32,
) -> Result<MixEval> {
    let mut per_opponent = Vec::with_capacity(opponents.len());
    let mut all = Vec::new();
    for o in opponents {
        let (wr, returns) = validate(m, input, scale, params, &o.entrant, instances, kill_weight)
            .with_context(|| format!("validating against {}", o.name))?;
        per_opponent.push(wr);
        all.extend(returns);
    }
    let (return_mean, return_sd) = mean_sd(&all);
    Ok(MixEval {
        win_rate: per_opponent.iter().sum::<f64>() / per_opponent.len().max(1) as f64,
        per_opponent,
        return_mean,
        return_sd,
    })
}

/// One episode of the deterministic actor without learning (evaluation), the teacher watching
/// when `teach` is given.
fn play_greedy(
    env: &mut TrainEnv,
    seed: u64,
    m: &mut Maddpg,
    input: DrlInput,
    teach: Option<&mut Teach<'_>>,
) -> Result<(f64, f64, u64)> {
    let mut steps = 0u64;
    episode(env, seed, m, input, false, 1, 0.0, &mut steps, teach)
}

/// Win / draw / loss counts of the deterministic actor on instances `seed0 ..`, both colours.
pub fn evaluate_detailed(
    m: &mut Maddpg,
    input: DrlInput,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    seed0: u64,
    instances: u64,
) -> Result<EvalCounts> {
    let mut c = EvalCounts::default();
    for i in 0..instances {
        for side in [Side::Blue, Side::Red] {
            let mut env = TrainEnv::new(scale, params, side, opponent.clone());
            let (_, result, _) = play_greedy(&mut env, seed0 + i, m, input, None)?;
            c.add(result);
        }
    }
    Ok(c)
}

/// How close the deterministic actor's choices are to `teacher`'s on the states the actor visits
/// itself against `opponent` (instances `seed0 ..`, both colours; [`FitStats`]).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_fit(
    m: &mut Maddpg,
    input: DrlInput,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    teacher: &Entrant,
    seed0: u64,
    instances: u64,
) -> Result<FitStats> {
    let name = teacher.id().name.to_string();
    let mut im = Imitation::new(ImitationConfig::new(&name), teacher.clone(), 0);
    for i in 0..instances {
        for side in [Side::Blue, Side::Red] {
            let mut env = TrainEnv::new(scale, params, side, opponent.clone());
            let mut teach = Teach {
                im: &mut im,
                beta: 0.0,
                weight: 0.0,
                dagger: false,
            };
            play_greedy(&mut env, seed0 + i, m, input, Some(&mut teach))?;
        }
    }
    Ok(im.stats.take())
}

/// Trains against one opponent, writing checkpoints, the learning curve, the final weights
/// and their manifest.
pub fn train(cfg: &TrainConfig, opponent: Entrant) -> Result<TrainReport> {
    train_mix(
        cfg,
        &[Opponent {
            name: cfg.opponent_name.clone(),
            entrant: opponent,
        }],
    )
}

/// Trains against a mix of opponents (see the module docs for the schedule), writing
/// checkpoints, the learning curve, the final weights and their manifest.
pub fn train_mix(cfg: &TrainConfig, opponents: &[Opponent]) -> Result<TrainReport> {
    train_mix_with(cfg, opponents, None)
}

/// As [`train_mix`], with the imitation warm start's teacher (required when
/// [`TrainConfig::imitation`] is set): during the DAgger episodes each agent executes the
/// teacher's command with probability β (1 → 0), every state is labelled and the actor learns
/// only by imitation while its critic learns; then RL fine-tuning with the imitation term's
/// weight fading to 0 ([`crate::imitation`]). The data set is not checkpointed: a resumed run
/// starts it again empty.
pub fn train_mix_with(
    cfg: &TrainConfig,
    opponents: &[Opponent],
    teacher: Option<Entrant>,
) -> Result<TrainReport> {
    let run = &cfg.run;
    if opponents.is_empty() {
        bail!("no opponent to train against");
    }
    let mut imitation = match (&cfg.imitation, teacher) {
        (Some(c), Some(t)) => Some(Imitation::new(c.clone(), t, run.seed)),
        (Some(c), None) => bail!("imitation of {} asked for without a teacher", c.teacher),
        (None, _) => None,
    };
    run.prepare()?;
    let k = opponents.len() as u64;
    let names: Vec<String> = opponents.iter().map(|o| o.name.clone()).collect();
    // The commit of the tree the run starts from (the manifest records it).
    let commit = git_commit();
    let mut mcfg = cfg.maddpg.clone();
    // The buffer counts team steps: hold 1e5 agent transitions (SPEC §8).
    mcfg.buffer = mcfg.buffer.div_ceil(run.scale as usize);
    let mut m = Maddpg::new(mcfg, run.seed);
    if let (Some(p), false) = (&cfg.init, run.resume) {
        m.set_actor(load_init(cfg, p).with_context(|| format!("starting from {}", p.display()))?);
    }
    let mut state = RunState {
        episode: 0,
        env_steps: 0,
        train_wall_s: 0.0,
        curve: Vec::new(),
        best: None,
        per_opponent: Vec::new(),
        goal: cfg.goal,
        features: cfg.features,
        action: cfg.action,
        hidden: Some(cfg.maddpg.hidden.clone()),
        league: LeagueState::default(),
    };
    let ck = cfg.checkpoint_dir();
    if run.resume {
        let p = ck.join("run.json");
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        state = serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?;
        // One actor cannot mix observations, actions or networks of two kinds.
        let refuse = |flag: &str, started: &str, asked: &str| -> Result<()> {
            if started == asked {
                return Ok(());
            }
            bail!(
                "{}: the run was started with --{flag} {started}, not {asked}: resume with \
                 --{flag} {started} or start a new run with another --out",
                p.display()
            )
        };
        if let Some(h) = &state.hidden {
            refuse("hidden", &widths(h), &widths(&cfg.maddpg.hidden))?;
        }
        refuse("goal", state.goal.name(), cfg.goal.name())?;
        refuse("features", state.features.name(), cfg.features.name())?;
        refuse("action", state.action.name(), cfg.action.name())?;
        m.load_checkpoint(&ck)
            .with_context(|| format!("resuming from {}", ck.display()))?;
    }
    let bar = run.progress_bar(state.episode, "");
    let save_checkpoint = |m: &Maddpg, state: &RunState| -> Result<()> {
        m.save_checkpoint(&ck)
            .with_context(|| format!("writing checkpoint {}", ck.display()))?;
        let p = ck.join("run.json");
        std::fs::write(&p, serde_json::to_string_pretty(state)?)
            .with_context(|| format!("writing {}", p.display()))?;
        Ok(())
    };
    while state.episode < run.episodes {
        let ep = state.episode;
        let side = RunConfig::side(ep);
        let (opp, instance) = match cfg.league {
            None => {
                let (o, instance) = schedule(ep, k, run.instances);
                (opponents[o].clone(), instance)
            }
            Some(_) => {
                let pair = ep / 2;
                let mut names = names.clone();
                names.extend(state.league.members.iter().map(|x| x.name.clone()));
                let i = state.league.pick(&names, run.seed, pair);
                let opp = match opponents.get(i) {
                    Some(o) => o.clone(),
                    None => snapshot_opponent(&state.league.members[i - opponents.len()]),
                };
                (opp, pair % run.instances.max(1))
            }
        };
        let opp = &opp;
        let seed = run.train_seed0 + instance;
        let mut env = TrainEnv::new(run.scale, run.params, side, opp.entrant.clone());
        let t0 = Instant::now();
        if let Some(im) = imitation.as_mut() {
            im.lr_scale = im.cfg.lr_scale_at(ep, run.episodes);
        }
        let mut teach = imitation
            .as_mut()
            .filter(|im| im.cfg.active(ep))
            .map(|im| Teach {
                beta: im.cfg.beta(ep),
                weight: im.cfg.weight_at(ep),
                dagger: im.cfg.dagger(ep),
                im,
            });
        let (_, result, _) = episode(
            &mut env,
            seed,
            &mut m,
            cfg.input(),
            true,
            run.update_every,
            cfg.kill_weight,
            &mut state.env_steps,
            teach.as_mut(),
        )
        .with_context(|| format!("training episode {ep} against {}", opp.name))?;
        if cfg.league.is_some() {
            state.league.record(&opp.name, 0.5 * (result + 1.0));
        }
        state.train_wall_s += t0.elapsed().as_secs_f64();
        state.episode += 1;
        bar.inc(1);
        let last = state.episode == run.episodes;
        if run.evaluates_after(state.episode, last) {
            let ev = evaluate_mix(
                &mut m,
                cfg.input(),
                run.scale,
                run.params,
                opponents,
                run.eval_instances,
                cfg.kill_weight,
            )?;
            let (wr, mean, sd) = (ev.win_rate, ev.return_mean, ev.return_sd);
            state.per_opponent.push(ev.per_opponent);
            state.curve.push(CurvePoint {
                episode: state.episode,
                env_steps: state.env_steps,
                updates: m.updates,
                wall_s: state.train_wall_s,
                win_rate: wr,
                return_mean: mean,
                return_sd: sd,
                noise: m.noise(),
            });
            let fit = match imitation.as_mut() {
                Some(im) => {
                    let f = im.stats.take();
                    format!(
                        " fit: heading {:.0}° (engaged {:.0}°), speed {:.2} m/s",
                        f.heading_err_deg(),
                        f.engaged_heading_err_deg(),
                        f.speed_err()
                    )
                }
                None => String::new(),
            };
            bar.set_message(format!(
                "val win {:.0}% return {mean:.1}±{sd:.1}{fit}",
                100.0 * wr
            ));
            if !fit.is_empty() && !run.progress {
                eprintln!("episode {}: val win {:.1}%{fit}", state.episode, 100.0 * wr);
            }
            write_curve(&cfg.curve_path(), &state.curve, &names, &state.per_opponent)?;
            if let Some(size) = cfg.league {
                let dir = ck.join("league");
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
                let weights = dir.join(format!("ep{}.safetensors", state.episode));
                save_weights(&m.actor().net, &weights)
                    .with_context(|| format!("writing {}", weights.display()))?;
                actor_manifest(cfg, &state, m.updates, &commit, state.episode, Some(wr))
                    .write(&manifest_path(&weights))
                    .with_context(|| format!("writing the manifest of {}", weights.display()))?;
                state.league.add(
                    Member {
                        name: format!("self@{}", state.episode),
                        weights,
                    },
                    size,
                );
            }
            if run.keep_best && state.best.is_none_or(|(b, _)| wr > b) {
                state.best = Some((wr, state.episode));
                std::fs::create_dir_all(&ck)
                    .with_context(|| format!("creating {}", ck.display()))?;
                save_weights(&m.actor().net, &ck.join("best_actor.safetensors"))
                    .context("writing the best actor")?;
            }
        }
        if run.checkpoints_after(state.episode, last) {
            save_checkpoint(&m, &state)?;
        }
    }
    bar.finish();
    let mut actor = m.actor();
    let mut shipped_win_rate = state.curve.last().map(|p| p.win_rate);
    let mut shipped_episode = state.episode;
    if let (true, Some((wr, ep))) = (run.keep_best, state.best) {
        let best = ck.join("best_actor.safetensors");
        let net = learning::store::load_weights(
            &best,
            cfg.maddpg.obs_dim,
            &cfg.maddpg.hidden,
            cfg.maddpg.actor_outputs(),
            actor.device(),
        )
        .with_context(|| format!("reading {}", best.display()))?;
        actor = learning::maddpg::Actor::new(net, actor.device().clone());
        shipped_win_rate = Some(wr);
        shipped_episode = ep;
    }
    save_weights(&actor.net, &run.out).with_context(|| format!("writing {}", run.out.display()))?;
    let manifest = actor_manifest(
        cfg,
        &state,
        m.updates,
        &commit,
        shipped_episode,
        shipped_win_rate,
    );
    let mpath = manifest_path(&run.out);
    manifest
        .write(&mpath)
        .with_context(|| format!("writing {}", mpath.display()))?;
    Ok(TrainReport {
        curve: state.curve,
        env_steps: state.env_steps,
        updates: m.updates,
        train_wall_s: state.train_wall_s,
        actor_params: actor.net.flat_params(),
    })
}

/// The manifest of an actor of the run `cfg` taken after `episodes` (validation win rate `win`).
fn actor_manifest(
    cfg: &TrainConfig,
    state: &RunState,
    updates: u64,
    commit: &str,
    episodes: u64,
    win: Option<f64>,
) -> Manifest {
    let run = &cfg.run;
    Manifest {
        algorithm: "maddpg".into(),
        network: "actor".into(),
        obs_layout_version: OBS_LAYOUT_VERSION,
        input_dim: cfg.maddpg.obs_dim,
        hidden: cfg.maddpg.hidden.clone(),
        output_dim: cfg.maddpg.actor_outputs(),
        scale: run.scale,
        opponent: cfg.opponent_name.clone(),
        seed: run.seed,
        train_seeds: run.train_seeds(),
        eval_seeds: run.eval_seeds(),
        episodes,
        env_steps: state.env_steps,
        updates,
        git_commit: commit.to_owned(),
        wall_time_s: state.train_wall_s,
        command: run.command.clone(),
        eval_win_rate: win,
        drl_goal: Some(cfg.goal),
        drl_features: Some(cfg.features),
        drl_action: Some(cfg.action),
        hrl_subgoals: None,
    }
}

/// A league member as an opponent: the `drl` strategy, in-process, on the snapshot's weights.
fn snapshot_opponent(member: &Member) -> Opponent {
    Opponent {
        name: member.name.clone(),
        entrant: Entrant {
            source: Arc::new(arena_host::plugin::InProcess::new::<strategy_drl::Drl>()),
            config: format!("model = {:?}", member.weights.display().to_string()),
        },
    }
}

/// The opponents of a comma-separated mix (`expert,heuristic`), each with `config` (which only
/// a single opponent may have: configurations are per plugin).
pub fn opponents(
    host: &arena_host::plugin::PluginHost,
    mix: &str,
    config: String,
) -> Result<Vec<Opponent>> {
    let names: Vec<&str> = mix.split(',').map(str::trim).collect();
    if names.iter().any(|n| n.is_empty()) {
        bail!("--vs {mix:?}: empty opponent name (expected e.g. `expert,heuristic`)");
    }
    if names.len() > 1 && !config.is_empty() {
        bail!("--vs-config applies to a single opponent, not to the mix {mix:?}");
    }
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            bail!("--vs {mix:?}: {n} appears twice");
        }
    }
    names
        .into_iter()
        .map(|n| {
            Ok(Opponent {
                name: n.to_owned(),
                entrant: opponent(host, n, config.clone())?,
            })
        })
        .collect()
}

/// Hidden widths as `--hidden` takes them (`128,64,32`).
fn widths(h: &[usize]) -> String {
    h.iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The actor of a trained model for `--init`, refused when its manifest's input, heading
/// reference or widths are not the run's (the flags that would match are named).
fn load_init(cfg: &TrainConfig, path: &Path) -> Result<learning::mlp::Mlp> {
    let mpath = manifest_path(path);
    let m = Manifest::read(&mpath).with_context(|| format!("reading {}", mpath.display()))?;
    let input = m.drl_input();
    if m.algorithm != "maddpg"
        || input.goal != cfg.goal
        || input.features != cfg.features
        || input.action != cfg.action
        || m.hidden != cfg.maddpg.hidden
        || m.output_dim != cfg.maddpg.actor_outputs()
    {
        bail!(
            "{} is a {} actor trained with --goal {} --features {} --action {} --hidden {} \
             --heading-bins {}; train from it with the same flags",
            path.display(),
            m.algorithm,
            input.goal.name(),
            input.features.name(),
            input.action.name(),
            widths(&m.hidden),
            learning::heading_bins::bins_of(m.output_dim).unwrap_or(0)
        );
    }
    Ok(learning::store::load_weights(
        path,
        cfg.maddpg.obs_dim,
        &cfg.maddpg.hidden,
        cfg.maddpg.actor_outputs(),
        &learning::burn::tensor::Device::flex(),
    )?)
}

/// An opponent from a name: `idle` and `rush` in-process, anything else a plugin from `host`.
pub fn opponent(
    host: &arena_host::plugin::PluginHost,
    name: &str,
    config: String,
) -> Result<Entrant> {
    let source: Arc<dyn arena_host::plugin::StrategySource> = match name {
        "idle" => Arc::new(arena_host::plugin::InProcess::new::<strategy_idle::Idle>()),
        "rush" => Arc::new(arena_host::plugin::InProcess::new::<strategy_rush::Rush>()),
        other => host
            .load(other)
            .with_context(|| format!("loading the opponent plugin {other:?} (build it with `cargo build --release -p strategy-{other}`, or pass --plugin-dir)"))?,
    };
    Ok(Entrant { source, config })
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_host::game::{MatchSpec, play};
    use plugins_sdk::Strategy;

    /// The `idle` and `rush` opponents are the strategy crates themselves (`strategy-idle`,
    /// `strategy-rush`), both linked into this one binary (each plugin's root symbol carries
    /// its crate's name, so two plugin rlibs no longer clash) and played in-process.
    #[test]
    fn idle_and_rush_are_the_strategy_crates_linked_together_and_played_in_process() {
        let host = arena_host::plugin::PluginHost::default();
        let idle = opponent(&host, "idle", String::new()).expect("idle");
        let rush = opponent(&host, "rush", String::new()).expect("rush");
        for (e, name, description) in [
            (
                &idle,
                "idle",
                <strategy_idle::Idle as Strategy>::DESCRIPTION,
            ),
            (
                &rush,
                "rush",
                <strategy_rush::Rush as Strategy>::DESCRIPTION,
            ),
        ] {
            let info = e.source.info();
            assert_eq!(
                (info.name.as_str(), info.description.as_str()),
                (name, description)
            );
            assert!(e.source.path().is_none(), "{name} is in-process");
        }

        let spec = MatchSpec::new(3, 5);
        // Nobody moves: the spawn areas are far apart, so no shot, a draw at the step limit.
        let still = play(&spec, &idle, &idle).expect("idle vs idle");
        assert!(still.faults.is_empty(), "{:?}", still.faults);
        assert_eq!(
            (still.steps, still.blue.eliminations, still.red.eliminations),
            (spec.params.max_steps, 0, 0)
        );
        // Rush walks into the standing team: shots are fired, agents fall.
        for (blue, red) in [(&rush, &idle), (&idle, &rush)] {
            let r = play(&spec, blue, red).expect("rush vs idle");
            assert!(r.faults.is_empty(), "{:?}", r.faults);
            assert!(
                r.blue.eliminations + r.red.eliminations > 0,
                "no elimination in {} steps",
                r.steps
            );
        }
    }
}
