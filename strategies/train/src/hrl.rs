//! Cross-training HRL and HRL/FB (paper Algorithm 1, SPEC §5 and §8).
//!
//! Every step the lower layer (shared MADDPG actor over [`learning::hrl::LOWER_DIM`] inputs, or
//! [`learning::hrl::LOWER_DIM_ENGAGE`] with the engagement block)
//! acts with exploration noise and learns from its per-agent reward; every h steps each agent's
//! upper layer (shared double DQN over [`learning::hrl::UPPER_DIM`] inputs) picks a task with
//! ε-greedy among the feasible ones and learns from the window's reward:
//!
//! - lower, per agent and step: `R_l,i + κ·(d_i(t) − d_i(t+1))`, with R_l,i = ε1·r_a + (1 − ε1)·r_b
//!   the arena's term for the agent's declared subgoal (eq. 8, SPEC §5) and a potential-based
//!   shaping term on the distance d_i to its subgoal, κ = [`HrlTrainConfig::shaping`] per metre
//!   (ours: r_b alone moves by about 1 % per step toward a far subgoal), plus, with
//!   [`HrlTrainConfig::combat`] > 0, that weight times the agent's own kills minus 1 if it is
//!   eliminated (ours, off by default: the paper's lower layer only plans paths), plus, with
//!   [`HrlTrainConfig::sector`] > 0, that weight times [`sector_reward`] of the state the step
//!   led to (ours: a dense signal on the angle of approach, which kills alone give rarely);
//! - upper, per agent and window (eq. 13): `R_u,i = r_env + Σ_window R_l,i` for HRL, and
//!   `R_u,i = r_env` for HRL/FB (no feedback from the lower layer), with r_env the team's
//!   eliminations minus losses in the window.
//!
//! Episodes cycle through the opponents and the training instances: episode e plays opponent
//! ⌊e/2⌋ mod k on instance ⌊e/2k⌋ mod `instances`, the learner blue on even episodes and red on
//! odd ones, so every instance is played in both colours against every opponent. Validation and
//! curve as for DRL ([`crate::drl`]): the learning curve holds the mean over the opponents.

use std::{
    path::{Path, PathBuf},
    time::Instant,
};

use anyhow::{Context, Result, bail};
use arena_host::env::TrainEnv;
use arena_host::game::Entrant;
use learning::{
    dqn::{Dqn, DqnConfig},
    drl::EXTRA_DIM,
    hrl::{HrlSubgoals, LOWER_DIM, LowerLayout, TASK_COUNT, UPPER_DIM},
    maddpg::{ACTION_DIM, Maddpg, MaddpgConfig},
    obs::{K_ALLIES, OBS_LAYOUT_VERSION},
    store::{Manifest, git_commit, load_weights, manifest_path, save_weights},
};
use plugins_sdk::{AgentView, Params, Side};
use serde::{Deserialize, Serialize};
use toolkit::geometry::{in_sector, to_glam};

use crate::common::{EVAL_SEED0, EvalCounts, RunConfig, schedule, write_curve};
use crate::curriculum::Curriculum;
use crate::drl::CurvePoint;
use crate::hrl_episode::{EpisodeStats, Feed, Learn, Live, TeachSpec, episode};
use crate::imitation::{FitStats, Imitation, ImitationConfig};
use crate::pipeline::Chain;
use crate::rollout::{Frozen, Slot, add_losses, episode_seed, prepare, run_lower, run_upper};
use rayon::prelude::*;

/// What to train.
#[derive(Clone, Debug)]
pub struct HrlTrainConfig {
    /// What every run has (scale, instances, schedule, output …); `run.out` is the output
    /// stem, e.g. `models/hrl/v9`: the run writes `v9.upper.safetensors`,
    /// `v9.lower.safetensors`, their manifests (`.json`), `v9.curve.csv` and the checkpoint
    /// `v9.checkpoint/`. `run.update_every` spaces the lower layer's updates.
    pub run: RunConfig,
    /// Start both layers from these trained networks (a model stem), e.g. a V9 model fine-tuned
    /// at V5.
    pub init: Option<PathBuf>,
    /// HRL (true: R_u includes Σ R_l) or HRL/FB (false).
    pub feedback: bool,
    /// Shaping weight κ per metre of approach to the subgoal in the lower reward.
    pub shaping: f32,
    /// Weight of the agent's own combat outcome (its kills minus 1 if it is eliminated) in the
    /// lower reward; 0 is the paper's pure path-planning R_l.
    pub combat: f32,
    /// Weight of [`sector_reward`] (enemies I can shoot minus [`SECTOR_EXPOSURE`] times those
    /// that can shoot me, after the step) in the lower reward; 0 is the paper's R_l.
    pub sector: f32,
    /// Stop once this many team steps have been played (the paper's budget: E_c × instances ×
    /// T = 1.8 M), even before the run's episodes.
    pub max_env_steps: Option<u64>,
    /// Opponent names (for the manifest).
    pub opponent_names: Vec<String>,
    /// Lower layer hyper-parameters.
    pub maddpg: MaddpgConfig,
    /// Upper layer hyper-parameters.
    pub dqn: DqnConfig,
    /// The imitation warm start ([`crate::imitation`]); `None`: RL from scratch (the paper's).
    pub imitation: Option<ImitationConfig>,
    /// A curriculum of opponents over the run's opponent list ([`crate::curriculum`]); `None`:
    /// every episode against the whole list (the paper's cross-training).
    pub curriculum: Option<Curriculum>,
    /// Parallel rollouts (`strategies/train/src/rollout.rs`): episodes played K at a time with
    /// frozen networks, their updates applied in episode order as each comes in; 0: one episode
    /// at a time with live updates (the paper's loop).
    pub envs: usize,
    /// Threads of the rollout and validation pool (0: one per core). Results do not depend on it.
    pub threads: usize,
    /// The lower layer's observation ([`LowerLayout::Paper`]: the paper's).
    pub lower_layout: LowerLayout,
    /// Where search subgoals lie ([`HrlSubgoals::Paper`]: the paper's eq. 11).
    pub subgoals: HrlSubgoals,
    /// Team steps at the start of a run (fine-tuning from `init`) in which only the lower
    /// layer's critic learns, so the actor is not pulled by an untrained critic (0: none).
    pub critic_warmup_steps: u64,
    /// Validation plays the learner's commands through the `hrl` plugin's wall guard (on in the
    /// plugin by default), so that the best point is chosen as the model will be deployed;
    /// false: the networks alone.
    pub eval_guard: bool,
}

impl HrlTrainConfig {
    /// SPEC defaults for scale N (10 validation instances per opponent).
    pub fn new(scale: u32, out: PathBuf) -> Self {
        let mut maddpg = MaddpgConfig::new(LOWER_DIM, EXTRA_DIM, K_ALLIES);
        maddpg.warmup = 300;
        let mut dqn = DqnConfig::new(UPPER_DIM, TASK_COUNT);
        dqn.epsilon_decay_steps = 100_000;
        dqn.warmup = 500;
        Self {
            run: RunConfig {
                eval_instances: 10,
                ..RunConfig::new(scale, out)
            },
            init: None,
            feedback: true,
            shaping: 0.5,
            combat: 0.0,
            sector: 0.0,
            max_env_steps: None,
            opponent_names: Vec::new(),
            maddpg,
            dqn,
            imitation: None,
            curriculum: None,
            envs: 0,
            threads: 0,
            lower_layout: LowerLayout::Paper,
            subgoals: HrlSubgoals::Paper,
            critic_warmup_steps: 0,
            eval_guard: false,
        }
    }

    /// `out` with `suffix` appended to the file name (`models/hrl/v9` + `.upper.safetensors`).
    pub fn path(&self, suffix: &str) -> PathBuf {
        stem_file(&self.run.out, suffix)
    }

    /// The upper layer's weights.
    pub fn upper_path(&self) -> PathBuf {
        self.path(".upper.safetensors")
    }

    /// The lower layer's weights.
    pub fn lower_path(&self) -> PathBuf {
        self.path(".lower.safetensors")
    }

    /// The checkpoint directory.
    pub fn checkpoint_dir(&self) -> PathBuf {
        self.path(".checkpoint")
    }

    /// The learning-curve CSV.
    pub fn curve_path(&self) -> PathBuf {
        self.path(".curve.csv")
    }

    /// The training log (one row per validation point: curriculum stage, β, λ and the fit to
    /// the teacher, [`crate::imitation::FitStats`]).
    pub fn log_path(&self) -> PathBuf {
        self.path(".train.csv")
    }
}

/// Both layers of a learner.
pub struct Learners {
    /// Lower layer (path planning).
    pub lower: Maddpg,
    /// Upper layer (task allocation).
    pub upper: Dqn,
    /// The subgoal rule the runtime plays them with.
    pub subgoals: HrlSubgoals,
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct HrlReport {
    /// Learning curve.
    pub curve: Vec<CurvePoint>,
    /// Episodes played (fewer than asked when the step budget ran out first).
    pub episodes: u64,
    /// Team steps played.
    pub env_steps: u64,
    /// Lower-layer updates.
    pub lower_updates: u64,
    /// Upper-layer updates.
    pub upper_updates: u64,
    /// Training wall time (evaluations excluded), s.
    pub train_wall_s: f64,
    /// Shipped parameters of both networks (upper first), for determinism checks.
    pub params: Vec<Vec<f32>>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunState {
    episode: u64,
    env_steps: u64,
    train_wall_s: f64,
    curve: Vec<CurvePoint>,
    best: Option<(f64, u64)>,
    /// Current curriculum stage and the episode it started at.
    #[serde(default)]
    stage: usize,
    #[serde(default)]
    stage_start: u64,
    /// The run's subgoal rule (absent in checkpoints from before it existed: the paper's).
    #[serde(default)]
    subgoals: HrlSubgoals,
}

/// One step's share of an agent's upper-layer reward (eq. 13): the team's r_env of the step plus,
/// for HRL (`feedback`), the agent's own lower-layer term R_l,i; HRL/FB drops the feedback.
pub fn upper_reward(r_env: f32, r_l: f32, feedback: bool) -> f32 {
    if feedback { r_env + r_l } else { r_env }
}

/// Weight of being inside an enemy's attack sector against having one in mine, in
/// [`sector_reward`]: above 1, so that a head-on approach (both sectors) scores below a flank.
pub const SECTOR_EXPOSURE: f32 = 2.0;

/// The sector term of agent `a`'s view (ours, SPEC §4 geometry): 1 if some visible enemy is in
/// its attack sector, minus [`SECTOR_EXPOSURE`] per visible enemy that has `a` in its own sector.
/// Visibility already implies line of sight (SPEC §3), and the sector radius is inside the window.
pub fn sector_reward(a: &AgentView, params: &Params) -> f32 {
    let me = to_glam(a.me.pos);
    let (r, half) = (params.attack_radius, params.attack_angle * 0.5);
    let can_hit = a
        .enemies
        .iter()
        .any(|e| in_sector(me, a.me.heading, to_glam(e.pos), r, half));
    let exposed = a
        .enemies
        .iter()
        .filter(|e| in_sector(to_glam(e.pos), e.heading, me, r, half))
        .count();
    f32::from(u8::from(can_hit)) - SECTOR_EXPOSURE * exposed as f32
}

/// Plays the deterministic learner on the instances of `seeds` against every
/// opponent, both colours (with `teacher`, which only watches, its fit to the learner's states;
/// with `guard`, its commands through the `hrl` plugin's wall guard, as deployed),
/// the matches in parallel on the current rayon pool, each with frozen copies of the networks;
/// the episodes' stats in a fixed order (opponent, instance, colour), whatever the thread count.
#[allow(clippy::too_many_arguments)]
fn play_greedy(
    l: &Learners,
    scale: u32,
    params: Params,
    opponents: &[&Entrant],
    seeds: std::ops::Range<u64>,
    teacher: Option<&Entrant>,
    guard: bool,
    pool: Option<&rayon::ThreadPool>,
) -> Result<Vec<(EpisodeStats, FitStats)>> {
    let mut jobs = Vec::new();
    for opp in opponents {
        for seed in seeds.clone() {
            for side in [Side::Blue, Side::Red] {
                let brain = Frozen::new(l, 0).with_guard(guard);
                jobs.push(((*opp).clone(), seed, side, brain));
            }
        }
    }
    let play = move || {
        jobs.into_par_iter()
            .map(|(opp, seed, side, mut brain)| {
                let mut env = TrainEnv::new(scale, params, side, opp);
                let teach = teacher.map(|t| TeachSpec {
                    teacher: t,
                    beta: 0.0,
                    dagger: false,
                    consistent: false,
                    canonical: false,
                    teacher_intents: false,
                    label_twins: 0,
                    label_jitter: 0.0,
                });
                let e = episode(&mut env, seed, &mut brain, None, teach)?;
                Ok((e, *crate::hrl_episode::Brain::fit(&mut brain)))
            })
            .collect()
    };
    match pool {
        Some(p) => p.install(play),
        None => play(),
    }
}

/// The deterministic learner on `instances` validation instances from [`EVAL_SEED0`] against
/// every opponent, both colours: (win rate with draws ½, mean return, sd), averaged over all
/// matches.
pub fn evaluate(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponents: &[Entrant],
    instances: u64,
) -> Result<(f64, f64, f64)> {
    evaluate_in(None, l, scale, params, opponents, instances, false)
}

/// [`evaluate`] on `pool` (`None`: the current rayon pool), with `guard`: through the wall
/// guard.
fn evaluate_in(
    pool: Option<&rayon::ThreadPool>,
    l: &Learners,
    scale: u32,
    params: Params,
    opponents: &[Entrant],
    instances: u64,
    guard: bool,
) -> Result<(f64, f64, f64)> {
    let (mut score, mut returns) = (0.0, Vec::new());
    let opps: Vec<&Entrant> = opponents.iter().collect();
    for (e, _) in play_greedy(
        l,
        scale,
        params,
        &opps,
        EVAL_SEED0..EVAL_SEED0 + instances,
        None,
        guard,
        pool,
    )? {
        score += 0.5 * (e.result + 1.0);
        returns.push(e.ret);
    }
    let k = returns.len().max(1) as f64;
    let mean = returns.iter().sum::<f64>() / k;
    let var = returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / k;
    Ok((score / k, mean, var.sqrt()))
}

/// Mean approach of the deterministic learner's agents to their subgoals, in metres per
/// agent-step (the distance shaping of the lower reward without its weight; at most
/// max speed × δt, 0.2 m by default), over `instances` validation instances from
/// [`EVAL_SEED0`] against every opponent, both colours.
pub fn evaluate_approach(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponents: &[Entrant],
    instances: u64,
) -> Result<f64> {
    let (mut sum, mut n) = (0.0, 0u64);
    let opps: Vec<&Entrant> = opponents.iter().collect();
    for (e, _) in play_greedy(
        l,
        scale,
        params,
        &opps,
        EVAL_SEED0..EVAL_SEED0 + instances,
        None,
        false,
        None,
    )? {
        sum += e.approach;
        n += e.approach_steps;
    }
    Ok(sum / n.max(1) as f64)
}

/// How close the deterministic learner's choices are to `teacher`'s on the states the learner
/// itself visits ([`crate::imitation::FitStats`]: heading and speed error of the lower layer,
/// task agreement of the upper one, and how often the teacher's task is one the HRL mask does
/// not allow), on instances `seed0 .. seed0 + instances` against every opponent, both colours.
/// The teacher only watches: the learner's own actions are played.
pub fn evaluate_fit(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponents: &[Entrant],
    teacher: &Entrant,
    seed0: u64,
    instances: u64,
) -> Result<crate::imitation::FitStats> {
    let opps: Vec<&Entrant> = opponents.iter().collect();
    let mut fit = FitStats::default();
    for (_, f) in play_greedy(
        l,
        scale,
        params,
        &opps,
        seed0..seed0 + instances,
        Some(teacher),
        false,
        None,
    )? {
        fit.add(&f);
    }
    Ok(fit)
}

/// Win / draw / loss counts of the deterministic learner on instances `seed0 ..`, both colours
/// (with `guard`, its commands through the `hrl` plugin's wall guard, as deployed).
pub fn evaluate_detailed(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    seed0: u64,
    instances: u64,
    guard: bool,
) -> Result<EvalCounts> {
    let mut c = EvalCounts::default();
    for (e, _) in play_greedy(
        l,
        scale,
        params,
        &[opponent],
        seed0..seed0 + instances,
        None,
        guard,
        None,
    )? {
        c.add(e.result);
    }
    Ok(c)
}

/// Fresh learners for `cfg` (the lower buffer holds 1e5 agent transitions, SPEC §8).
pub fn learners(cfg: &HrlTrainConfig) -> Learners {
    let mut mcfg = cfg.maddpg.clone();
    mcfg.obs_dim = cfg.lower_layout.dim();
    mcfg.buffer = mcfg.buffer.div_ceil(cfg.run.scale.max(1) as usize);
    Learners {
        lower: Maddpg::new(mcfg, cfg.run.seed),
        upper: Dqn::new(cfg.dqn.clone(), cfg.run.seed.wrapping_add(1_000_003)),
        subgoals: cfg.subgoals,
    }
}

/// `stem` with `suffix` appended to its file name (`models/hrl/v9` + `.lower.safetensors`).
fn stem_file(stem: &Path, suffix: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Loads shipped or saved weights (`stem.upper.safetensors`, `stem.lower.safetensors`) into
/// learners for evaluation.
/// The lower layer's layout is the one its manifest's input width says and the subgoal rule
/// the one it names, when it has one (else `cfg`'s).
pub fn load_learners(cfg: &HrlTrainConfig, stem: &Path) -> Result<Learners> {
    let up = stem_file(stem, ".upper.safetensors");
    let lo = stem_file(stem, ".lower.safetensors");
    let mut cfg = cfg.clone();
    if let Ok(m) = Manifest::read(&manifest_path(&lo)) {
        cfg.lower_layout = LowerLayout::from_dim(m.input_dim).with_context(|| {
            format!(
                "{}: {} inputs is no lower layout of this build ({LOWER_DIM}, {}, {}, {} or {})",
                lo.display(),
                m.input_dim,
                LowerLayout::Engage.dim(),
                LowerLayout::Team.dim(),
                LowerLayout::Exposure.dim(),
                LowerLayout::Intent.dim()
            )
        })?;
        cfg.subgoals = m.hrl_subgoals.unwrap_or_default();
        cfg.maddpg.hidden = m.hidden.clone();
        cfg.maddpg.heading_bins = learning::heading_bins::bins_of(m.output_dim).with_context(|| {
            format!(
                "{}: {} outputs is no lower actor of this build ({ACTION_DIM}, or 1 + heading bins)",
                lo.display(),
                m.output_dim
            )
        })?;
    }
    let mut l = learners(&cfg);
    set_networks(&mut l, &cfg, &up, &lo)?;
    Ok(l)
}

/// The subgoal rule the model at `stem` plays with: its lower manifest's (the paper's when the
/// manifest names none); `None` without a readable manifest (then [`load_learners`] plays it
/// with the run's own).
fn model_subgoals_of(stem: &Path) -> Option<HrlSubgoals> {
    Manifest::read(&manifest_path(&stem_file(stem, ".lower.safetensors")))
        .ok()
        .map(|m| m.hrl_subgoals.unwrap_or_default())
}

/// Replaces both layers' networks with the weights in `up` (upper Q-network) and `lo` (lower
/// actor), shaped as `cfg` says.
fn set_networks(l: &mut Learners, cfg: &HrlTrainConfig, up: &Path, lo: &Path) -> Result<()> {
    let dev = l.lower.actor().device().clone();
    let q = load_weights(up, UPPER_DIM, &cfg.dqn.hidden, TASK_COUNT, &dev)
        .with_context(|| format!("reading {}", up.display()))?;
    let a = load_weights(
        lo,
        cfg.lower_layout.dim(),
        &cfg.maddpg.hidden,
        cfg.maddpg.actor_outputs(),
        &dev,
    )
    .with_context(|| {
        format!(
            "reading {} as a lower actor with {} outputs (--heading-bins {}; the model's manifest says which it has)",
            lo.display(),
            cfg.maddpg.actor_outputs(),
            cfg.maddpg.heading_bins
        )
    })?;
    l.upper.set_network(q);
    l.lower.set_actor(a);
    Ok(())
}

/// The learners as episode `ep` updates them, with its imitation schedule `(β, λ, DAgger)` when
/// a teacher is active: the actor is held (only its critic learns) in DAgger episodes and during
/// the critic warm-up of a fine-tune.
fn live_learners<'a>(
    cfg: &HrlTrainConfig,
    l: &'a mut Learners,
    imitation: &'a mut Option<Imitation>,
    steps: &'a mut u64,
    ep: u64,
    schedule: Option<(f32, f32, bool)>,
) -> Live<'a> {
    Live {
        l,
        feed: feed(cfg, imitation, steps, ep, schedule),
    }
}

/// What episode `ep`'s updates use besides the networks (`schedule`: its β, λ and DAgger flag
/// while the teacher is active).
fn feed<'a>(
    cfg: &HrlTrainConfig,
    imitation: &'a mut Option<Imitation>,
    steps: &'a mut u64,
    ep: u64,
    schedule: Option<(f32, f32, bool)>,
) -> Feed<'a> {
    let (_, weight, dagger) = schedule.unwrap_or((0.0, 0.0, false));
    if let Some(im) = imitation.as_mut() {
        im.lr_scale = im.cfg.lr_scale_at(ep, cfg.run.episodes);
    }
    Feed {
        im: imitation.as_mut().filter(|im| im.cfg.active(ep)),
        weight,
        dagger: dagger || *steps < cfg.critic_warmup_steps,
        update_every: cfg.run.update_every,
        steps,
        scratch: FitStats::default(),
    }
}

/// Cross-trains, writing checkpoints, the learning curve, both networks and their manifests.
pub fn train(cfg: &HrlTrainConfig, opponents: &[Entrant]) -> Result<HrlReport> {
    train_with(cfg, opponents, None)
}

/// One row of the training log ([`HrlTrainConfig::log_path`]).
fn log_row(
    path: &Path,
    p: &CurvePoint,
    stage: usize,
    stage_names: &str,
    beta: f32,
    weight: f32,
    fit: &crate::imitation::FitStats,
) -> Result<()> {
    use std::io::Write;
    let fresh = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    if fresh {
        writeln!(
            f,
            "episode,env_steps,wall_s,stage,opponents,win_rate,beta,imitation_weight,heading_err_deg,heading_within_30deg,engaged_share,engaged_heading_err_deg,speed_err,task_agreement,teacher_task_masked,lower_imitation_loss,upper_imitation_loss"
        )?;
    }
    writeln!(
        f,
        "{},{},{:.1},{stage},{stage_names},{:.4},{beta:.3},{weight:.3},{:.2},{:.4},{:.4},{:.2},{:.4},{:.4},{:.4},{:.5},{:.5}",
        p.episode,
        p.env_steps,
        p.wall_s,
        p.win_rate,
        fit.heading_err_deg(),
        fit.heading_close(),
        fit.engaged_share(),
        fit.engaged_heading_err_deg(),
        fit.speed_err(),
        fit.agreement(),
        fit.infeasible_rate(),
        fit.lower_loss / fit.updates.max(1) as f64,
        fit.upper_loss / fit.upper_updates.max(1) as f64,
    )
    .with_context(|| format!("writing {}", path.display()))
}

/// As [`train`], with the imitation warm start's teacher (required when
/// [`HrlTrainConfig::imitation`] is set). With a curriculum, `opponents` is the list its stages
/// index.
pub fn train_with(
    cfg: &HrlTrainConfig,
    opponents: &[Entrant],
    teacher: Option<Entrant>,
) -> Result<HrlReport> {
    // A run from a model trains with the model's own subgoal rule (the one it plays with), and
    // records that one.
    let adopted;
    let cfg = match cfg.init.as_deref().and_then(model_subgoals_of) {
        Some(rule) if rule != cfg.subgoals => {
            eprintln!(
                "note: {} plays --subgoals {}; the run trains with it, not with --subgoals {}",
                cfg.init
                    .as_deref()
                    .map_or_else(String::new, |p| p.display().to_string()),
                rule.name(),
                cfg.subgoals.name()
            );
            let mut c = cfg.clone();
            c.subgoals = rule;
            adopted = c;
            &adopted
        }
        _ => cfg,
    };
    // A model's lower widths are its own: a run from it must train those.
    if let Some(stem) = &cfg.init
        && let Ok(m) = Manifest::read(&manifest_path(&stem_file(stem, ".lower.safetensors")))
        && m.hidden != cfg.maddpg.hidden
    {
        let w = |h: &[usize]| h.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
        bail!(
            "--init {}: its lower networks are {} wide, the run's {}: pass --lower-hidden {}",
            stem.display(),
            w(&m.hidden),
            w(&cfg.maddpg.hidden),
            w(&m.hidden)
        );
    }
    let run = &cfg.run;
    if cfg.max_env_steps == Some(0) {
        bail!("--max-env-steps must be at least 1 (leave it out for no step budget)");
    }
    if opponents.is_empty() {
        bail!("no opponent: pass --vs NAME[,NAME…]");
    }
    let curriculum = cfg
        .curriculum
        .clone()
        .unwrap_or_else(|| Curriculum::single(opponents.len()));
    if let Some(i) = curriculum
        .stages
        .iter()
        .flatten()
        .find(|&&i| i >= opponents.len())
    {
        bail!(
            "the curriculum names opponent {i}, but only {} are given",
            opponents.len()
        );
    }
    let mut imitation = match (&cfg.imitation, teacher) {
        (Some(c), Some(t)) => Some(Imitation::new(c.clone(), t, run.seed)),
        (Some(c), None) => bail!("imitation of {} asked for without a teacher", c.teacher),
        (None, _) => None,
    };
    run.prepare()?;
    if !run.resume && cfg.log_path().exists() {
        std::fs::remove_file(cfg.log_path())
            .with_context(|| format!("removing the old {}", cfg.log_path().display()))?;
    }
    let commit = git_commit();
    let mut l = match (&cfg.init, run.resume) {
        (Some(stem), false) => {
            load_learners(cfg, stem).with_context(|| format!("starting from {}", stem.display()))?
        }
        _ => learners(cfg),
    };
    let mut state = RunState {
        episode: 0,
        env_steps: 0,
        train_wall_s: 0.0,
        curve: Vec::new(),
        best: None,
        stage: 0,
        stage_start: 0,
        subgoals: cfg.subgoals,
    };
    let ck = cfg.checkpoint_dir();
    if run.resume {
        l.lower
            .load_checkpoint(&ck.join("lower"))
            .with_context(|| format!("resuming the lower layer from {}", ck.display()))?;
        l.upper
            .load_checkpoint(&ck, "upper_")
            .with_context(|| format!("resuming the upper layer from {}", ck.display()))?;
        let p = ck.join("run.json");
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        state = serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?;
        if state.subgoals != cfg.subgoals {
            bail!(
                "{} was trained with --subgoals {}; resume with --subgoals {} (or start a new run)",
                ck.display(),
                state.subgoals.name(),
                state.subgoals.name()
            );
        }
    }
    let bar = run.progress_bar(state.episode, "(eta {eta}) ");
    let save_checkpoint = |l: &Learners, state: &RunState| -> Result<()> {
        l.lower
            .save_checkpoint(&ck.join("lower"))
            .with_context(|| format!("writing checkpoint {}", ck.display()))?;
        l.upper
            .save_checkpoint(&ck, "upper_")
            .with_context(|| format!("writing checkpoint {}", ck.display()))?;
        let p = ck.join("run.json");
        std::fs::write(&p, serde_json::to_string_pretty(state)?)
            .with_context(|| format!("writing {}", p.display()))?;
        Ok(())
    };
    let learn = Learn {
        feedback: cfg.feedback,
        shaping: cfg.shaping,
        combat: cfg.combat,
        sector: cfg.sector,
    };
    let stage_names = |stage: usize| -> String {
        curriculum
            .opponents(stage)
            .iter()
            .map(|&i| {
                cfg.opponent_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| opponents[i].id().name)
            })
            .collect::<Vec<_>>()
            .join("+")
    };
    let budget_left = |steps: u64| cfg.max_env_steps.is_none_or(|b| steps < b);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads)
        .build()
        .context("starting the rollout threads")?;
    let teacher_entrant = imitation.as_ref().map(|im| im.teacher.clone());
    let im_cfg = imitation.as_ref().map(|im| im.cfg.clone());
    while state.episode < run.episodes && budget_left(state.env_steps) {
        // The episodes of this round: one (live updates), or K played at once.
        let ep0 = state.episode;
        let count = if cfg.envs == 0 {
            1
        } else {
            (cfg.envs as u64).min(run.episodes - ep0)
        };
        let stage_opps = curriculum.opponents(state.stage).to_vec();
        let k = stage_opps.len() as u64;
        let jobs: Vec<(u64, Side, Entrant, u64)> = (ep0..ep0 + count)
            .map(|ep| {
                let (o, instance) = schedule(ep - state.stage_start, k, run.instances);
                (
                    ep,
                    RunConfig::side(ep),
                    opponents[stage_opps[o]].clone(),
                    run.train_seed0 + instance,
                )
            })
            .collect();
        let schedule_of = |ep: u64| {
            im_cfg
                .as_ref()
                .filter(|c| c.active(ep))
                .map(|c| (c.beta(ep), c.weight_at(ep), c.dagger(ep)))
        };
        let spec = |ep: u64| {
            schedule_of(ep)
                .zip(teacher_entrant.as_ref())
                .map(|((beta, _, dagger), t)| TeachSpec {
                    teacher: t,
                    beta,
                    dagger,
                    consistent: im_cfg.as_ref().is_some_and(|c| c.consistent),
                    canonical: im_cfg.as_ref().is_some_and(|c| c.canonical),
                    teacher_intents: im_cfg.as_ref().is_some_and(|c| c.teacher_intents),
                    label_twins: im_cfg.as_ref().map_or(0, |c| c.label_twins),
                    label_jitter: im_cfg.as_ref().map_or(0.0, |c| c.label_jitter),
                })
        };
        // Counts an episode whose updates are made or queued; true when it is the run's last.
        let count_episode = |state: &mut RunState| -> bool {
            state.episode += 1;
            bar.inc(1);
            state.episode == run.episodes || !budget_left(state.env_steps)
        };
        // Whether the episode just counted is followed by a validation or a checkpoint (which
        // need the learners to hold every update so far).
        let due = |state: &RunState, last: bool| {
            run.evaluates_after(state.episode, last) || run.checkpoints_after(state.episode, last)
        };
        // What follows the episode just counted once the learners hold its updates: validation,
        // the log, the best networks, promotion and checkpoints. Returns its wall time (not
        // training time).
        let after_episode = |l: &mut Learners,
                             imitation: &mut Option<Imitation>,
                             state: &mut RunState,
                             ep: u64,
                             last: bool|
         -> Result<f64> {
            let t_after = Instant::now();
            if run.evaluates_after(state.episode, last) {
                let eval_opps: Vec<Entrant> =
                    stage_opps.iter().map(|&i| opponents[i].clone()).collect();
                let (wr, mean, sd) = evaluate_in(
                    Some(&pool),
                    l,
                    run.scale,
                    run.params,
                    &eval_opps,
                    run.eval_instances,
                    cfg.eval_guard,
                )?;
                let point = CurvePoint {
                    episode: state.episode,
                    env_steps: state.env_steps,
                    updates: l.lower.updates,
                    wall_s: state.train_wall_s,
                    win_rate: wr,
                    return_mean: mean,
                    return_sd: sd,
                    noise: l.upper.epsilon(),
                };
                let (beta, weight) = schedule_of(ep).map_or((0.0, 0.0), |(b, w, _)| (b, w));
                let fit = imitation
                    .as_mut()
                    .map(|im| im.stats.take())
                    .unwrap_or_default();
                log_row(
                    &cfg.log_path(),
                    &point,
                    state.stage,
                    &stage_names(state.stage),
                    beta,
                    weight,
                    &fit,
                )?;
                state.curve.push(point);
                bar.set_message(format!(
                    "stage {} val win {:.0}% return {mean:.1}±{sd:.1} ε {:.2} heading err {:.0}°",
                    state.stage,
                    100.0 * wr,
                    l.upper.epsilon(),
                    fit.heading_err_deg()
                ));
                write_curve(&cfg.curve_path(), &state.curve, &[], &[])?;
                // Only points against the final stage compete for the shipped networks.
                if run.keep_best
                    && curriculum.last(state.stage)
                    && state.best.is_none_or(|(b, _)| wr > b)
                {
                    state.best = Some((wr, state.episode));
                    std::fs::create_dir_all(&ck)
                        .with_context(|| format!("creating {}", ck.display()))?;
                    save_weights(l.upper.network(), &ck.join("best_upper.safetensors"))
                        .context("writing the best upper network")?;
                    save_weights(&l.lower.actor().net, &ck.join("best_lower.safetensors"))
                        .context("writing the best lower network")?;
                }
                if curriculum.promotes(state.stage, wr) {
                    state.stage += 1;
                    state.stage_start = state.episode;
                }
            }
            if run.checkpoints_after(state.episode, last) {
                save_checkpoint(l, state)?;
            }
            Ok(t_after.elapsed().as_secs_f64())
        };
        let t0 = Instant::now();
        if cfg.envs == 0 {
            let (ep, side, opp, seed) = jobs[0].clone();
            let mut env = TrainEnv::new(run.scale, run.params, side, opp);
            let mut live = live_learners(
                cfg,
                &mut l,
                &mut imitation,
                &mut state.env_steps,
                ep,
                schedule_of(ep),
            );
            episode(&mut env, seed, &mut live, Some(learn), spec(ep))
                .with_context(|| format!("training episode {ep} (seed {seed}, {side:?})"))?;
            state.train_wall_s += t0.elapsed().as_secs_f64();
            let last = count_episode(&mut state);
            after_episode(&mut l, &mut imitation, &mut state, ep, last)?;
        } else {
            // The K episodes are played on the pool while their records are applied in episode
            // order as soon as each is in: the lower layer's jobs on this thread, the upper
            // layer's on a chain of pool tasks, so that each layer runs ahead of the other and
            // the rollouts still to play fill the gaps (a thread waiting for a record or a job
            // runs them). Before a validation or a checkpoint, and at the round's end, both
            // layers finish their jobs (the inner scope's end). The same learners as applying
            // all K after all K, one event at a time, whatever the pool's size.
            let brains: Vec<Frozen> = jobs
                .iter()
                .map(|j| Frozen::new(&l, episode_seed(run.seed, j.0)))
                .collect();
            let slots: Vec<Slot<Frozen>> = jobs.iter().map(|_| Slot::default()).collect();
            let (base, mut outside_training) = (state.train_wall_s, 0.0);
            let applied: Result<()> = pool.scope_fifo(|s| {
                for (((ep, side, opp, seed), mut brain), slot) in
                    jobs.iter().zip(brains).zip(&slots)
                {
                    let teach = spec(*ep);
                    s.spawn_fifo(move |_| {
                        slot.fill(crate::rollout::guarded(|| {
                            let mut env = TrainEnv::new(run.scale, run.params, *side, opp.clone());
                            episode(&mut env, *seed, &mut brain, Some(learn), teach).with_context(
                                || format!("training episode {ep} (seed {seed}, {side:?})"),
                            )?;
                            Ok(brain)
                        }));
                    });
                }
                let mut records = jobs.iter().zip(&slots).peekable();
                while records.peek().is_some() {
                    // One stretch of episodes, up to one followed by a validation or a
                    // checkpoint, or the round's last.
                    let (mut ep, mut last, mut lower_losses) = (0, false, Vec::new());
                    let (stretch, upper_losses) = {
                        let Learners { lower, upper, .. } = &mut l;
                        let upper_chain = Chain::new(upper, run_upper);
                        let stretch: Result<()> = rayon::scope_fifo(|c| {
                            for (job, slot) in records.by_ref() {
                                let f = slot.wait()?;
                                ep = job.0;
                                let mut feed = feed(
                                    cfg,
                                    &mut imitation,
                                    &mut state.env_steps,
                                    ep,
                                    schedule_of(ep),
                                );
                                let p = prepare(f, &mut feed);
                                upper_chain.push(c, p.upper);
                                lower_losses.extend(
                                    p.lower.into_iter().filter_map(|j| run_lower(lower, j)),
                                );
                                last = count_episode(&mut state);
                                if due(&state, last) {
                                    break;
                                }
                            }
                            Ok(())
                        });
                        (stretch, upper_chain.take_losses())
                    };
                    add_losses(imitation.as_mut(), lower_losses, upper_losses);
                    stretch?;
                    state.train_wall_s = base + t0.elapsed().as_secs_f64() - outside_training;
                    outside_training +=
                        after_episode(&mut l, &mut imitation, &mut state, ep, last)?;
                }
                Ok(())
            });
            state.train_wall_s = base + t0.elapsed().as_secs_f64() - outside_training;
            applied?;
        }
    }
    bar.finish();
    let mut shipped_win_rate = state.curve.last().map(|p| p.win_rate);
    let mut shipped_episode = state.episode;
    if let (true, Some((wr, ep))) = (run.keep_best, state.best) {
        set_networks(
            &mut l,
            cfg,
            &ck.join("best_upper.safetensors"),
            &ck.join("best_lower.safetensors"),
        )?;
        shipped_win_rate = Some(wr);
        shipped_episode = ep;
    }
    let algorithm = if cfg.feedback { "hrl" } else { "hrl-fb" };
    // The opponents as trained: the mix, or the curriculum's stages, and the teacher.
    let mut opponent_label = match &cfg.curriculum {
        Some(c) => format!(
            "curriculum {} (promote at {})",
            (0..c.stages.len())
                .map(|i| stage_names(i).replace('+', ","))
                .collect::<Vec<_>>()
                .join("/"),
            c.threshold
        ),
        None => cfg.opponent_names.join(","),
    };
    if let Some(im) = &cfg.imitation {
        let schedule = if im.only {
            format!("imitation only, β over {} episodes", im.dagger_episodes)
        } else {
            format!(
                "{} DAgger episodes, λ {} fading over {}",
                im.dagger_episodes, im.weight, im.fade_episodes
            )
        };
        let filter = match (im.consistent, im.canonical) {
            (true, true) => ", consistent and canonical labels",
            (true, false) => ", consistent labels",
            (false, true) => ", canonical labels",
            (false, false) => "",
        };
        let intents = if im.teacher_intents {
            ", the teacher's intents"
        } else {
            ""
        };
        opponent_label.push_str(&format!(
            "; imitating {} ({schedule}{filter}{intents})",
            im.teacher
        ));
    }
    let manifest = |network: &str, input_dim, hidden: &[usize], output_dim, updates| Manifest {
        algorithm: algorithm.into(),
        network: network.into(),
        obs_layout_version: OBS_LAYOUT_VERSION,
        input_dim,
        hidden: hidden.to_vec(),
        output_dim,
        scale: run.scale,
        opponent: opponent_label.clone(),
        seed: run.seed,
        train_seeds: run.train_seeds(),
        eval_seeds: run.eval_seeds(),
        episodes: shipped_episode,
        env_steps: state.env_steps,
        updates,
        git_commit: commit.clone(),
        wall_time_s: state.train_wall_s,
        command: run.command.clone(),
        eval_win_rate: shipped_win_rate,
        drl_goal: None,
        drl_features: None,
        drl_action: None,
        hrl_subgoals: (cfg.subgoals != HrlSubgoals::Paper).then_some(cfg.subgoals),
    };
    let actor = l.lower.actor();
    for (path, net, m) in [
        (
            cfg.upper_path(),
            l.upper.network(),
            manifest(
                "upper",
                UPPER_DIM,
                &cfg.dqn.hidden,
                TASK_COUNT,
                l.upper.updates,
            ),
        ),
        (
            cfg.lower_path(),
            &actor.net,
            manifest(
                "lower",
                cfg.lower_layout.dim(),
                &cfg.maddpg.hidden,
                cfg.maddpg.actor_outputs(),
                l.lower.updates,
            ),
        ),
    ] {
        save_weights(net, &path).with_context(|| format!("writing {}", path.display()))?;
        let mp = manifest_path(&path);
        m.write(&mp)
            .with_context(|| format!("writing {}", mp.display()))?;
    }
    let mut params = l.upper.network().flat_params();
    params.extend(actor.net.flat_params());
    Ok(HrlReport {
        episodes: state.episode,
        curve: state.curve,
        env_steps: state.env_steps,
        lower_updates: l.lower.updates,
        upper_updates: l.upper.updates,
        train_wall_s: state.train_wall_s,
        params,
    })
}
