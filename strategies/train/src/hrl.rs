//! Cross-training HRL and HRL/FB (paper Algorithm 1, SPEC §5 and §8).
//!
//! Every step the lower layer (shared MADDPG actor over [`learning::hrl::LOWER_DIM`] inputs)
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
    dqn::{Dqn, DqnConfig, DqnTransition},
    drl::EXTRA_DIM,
    hrl::{HrlRuntime, LOWER_DIM, TASK_COUNT, UPPER_DIM},
    maddpg::{ACTION_DIM, Maddpg, MaddpgConfig, TeamTransition},
    obs::{K_ALLIES, OBS_LAYOUT_VERSION},
    store::{Manifest, git_commit, load_weights, manifest_path, save_weights},
};
use plugins_sdk::{AgentView, Command, Params, Side, TeamView};
use serde::{Deserialize, Serialize};
use toolkit::geometry::{in_sector, to_glam};

use crate::common::{EVAL_SEED0, EvalCounts, RunConfig, schedule, write_curve};
use crate::drl::CurvePoint;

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
        }
    }

    /// `out` with `suffix` appended to the file name (`models/hrl/v9` + `.upper.safetensors`).
    pub fn path(&self, suffix: &str) -> PathBuf {
        let mut s = self.run.out.clone().into_os_string();
        s.push(suffix);
        PathBuf::from(s)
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
}

/// Both layers of a learner.
pub struct Learners {
    /// Lower layer (path planning).
    pub lower: Maddpg,
    /// Upper layer (task allocation).
    pub upper: Dqn,
}

/// How an episode learns.
#[derive(Clone, Copy, Debug)]
struct Learn {
    update_every: u64,
    feedback: bool,
    shaping: f32,
    combat: f32,
    sector: f32,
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

/// Per-id rows of the lower layer's inputs.
struct Rows {
    obs: Vec<f32>,
    extra: Vec<f32>,
    allies: Vec<i32>,
    dist: Vec<f32>,
}

fn rows_by_id(rt: &mut HrlRuntime, view: &TeamView, n: usize) -> (Rows, Vec<f32>) {
    let mut lo = Vec::new();
    rt.lower_obs(view, &mut lo);
    let mut extra = Vec::new();
    rt.drl_codec().extra(view, &mut extra);
    let slots = rt.drl_codec().ally_slots(view, K_ALLIES);
    let mut r = Rows {
        obs: vec![0.0; n * LOWER_DIM],
        extra: vec![0.0; n * EXTRA_DIM],
        allies: vec![-1; n * K_ALLIES],
        dist: vec![0.0; n],
    };
    for (i, a) in view.agents.iter().enumerate() {
        let id = a.me.id as usize;
        r.obs[id * LOWER_DIM..(id + 1) * LOWER_DIM]
            .copy_from_slice(&lo[i * LOWER_DIM..(i + 1) * LOWER_DIM]);
        r.extra[id * EXTRA_DIM..(id + 1) * EXTRA_DIM]
            .copy_from_slice(&extra[i * EXTRA_DIM..(i + 1) * EXTRA_DIM]);
        r.allies[id * K_ALLIES..(id + 1) * K_ALLIES]
            .copy_from_slice(&slots[i * K_ALLIES..(i + 1) * K_ALLIES]);
        r.dist[id] = rt.goal_distance(a);
    }
    (r, lo)
}

/// An upper-layer decision waiting for its window to end.
struct Pending {
    obs: Vec<f32>,
    action: usize,
    reward: f32,
}

/// What one episode gave the learner.
#[derive(Clone, Copy, Debug, Default)]
struct EpisodeStats {
    /// Σ per step of r_env + the mean over agents of R_l,i.
    ret: f64,
    /// +1 win, 0 draw, −1 loss.
    result: f64,
    /// Σ over agent-steps of the approach to the subgoal d(t) − d(t+1), m.
    approach: f64,
    /// Agent-steps summed in `approach` (the agent alive after the step).
    approach_steps: u64,
}

/// Plays one episode; with `learn = Some`, explores, stores transitions of both layers and
/// updates them.
fn episode(
    env: &mut TrainEnv,
    seed: u64,
    l: &mut Learners,
    learn: Option<Learn>,
    steps_so_far: &mut u64,
) -> Result<EpisodeStats> {
    let n = env.scale() as usize;
    let params = *env.params();
    let mut view = env.reset(seed).context("reset")?.clone();
    let mut rt = HrlRuntime::new(&env.match_info());
    let mut pending: Vec<Option<Pending>> = (0..n).map(|_| None).collect();
    let mut cmds: Vec<Command> = Vec::new();
    let mut stats = EpisodeStats::default();
    loop {
        rt.observe(&view);
        let upper = &mut l.upper;
        let decisions = rt.decide_tasks(&view, &mut |o, m| {
            let pick = if learn.is_some() {
                upper.explore(o, m)
            } else {
                upper.act(o, m)
            };
            pick.unwrap_or(0)
        });
        if learn.is_some() {
            for d in &decisions {
                let id = d.id as usize;
                if let Some(p) = pending[id].take() {
                    l.upper.remember(DqnTransition {
                        obs: p.obs,
                        action: p.action,
                        reward: p.reward,
                        next_obs: d.obs.clone(),
                        next_mask: d.mask.to_vec(),
                        done: false,
                    });
                }
                pending[id] = Some(Pending {
                    obs: d.obs.clone(),
                    action: d.action,
                    reward: 0.0,
                });
            }
            if !decisions.is_empty() {
                l.upper.update();
            }
        }
        rt.follow_targets(&view);
        let (cur, lo) = rows_by_id(&mut rt, &view, n);
        let k = view.agents.len();
        let acts = if learn.is_some() {
            l.lower.explore(&lo, k)
        } else {
            l.lower.act(&lo, k)
        };
        rt.commands(&view, &acts, &mut cmds);
        let out = env.step(&cmds).context("step")?;
        *steps_so_far += 1;
        let next_view = (!out.done).then(|| env.view().clone());
        let next = next_view.as_ref().map(|v| {
            rt.follow_targets(v);
            rows_by_id(&mut rt, v, n).0
        });
        let mut rewards = vec![0.0f32; n];
        let mut acted = vec![false; n];
        let mut done = vec![true; n];
        let mut actions = vec![0.0f32; n * ACTION_DIM];
        for (i, a) in view.agents.iter().enumerate() {
            let id = a.me.id as usize;
            actions[id * ACTION_DIM..(id + 1) * ACTION_DIM]
                .copy_from_slice(&acts[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
        }
        let mut r_l_sum = 0.0f64;
        for s in &out.agents {
            let id = s.id as usize;
            acted[id] = true;
            let alive_next = !s.eliminated && !out.done;
            done[id] = !alive_next;
            if let (Some(nx), true) = (&next, alive_next) {
                stats.approach += f64::from(cur.dist[id] - nx.dist[id]);
                stats.approach_steps += 1;
            }
            let shaping = match (&next, learn) {
                (Some(nx), Some(c)) if alive_next => c.shaping * (cur.dist[id] - nx.dist[id]),
                _ => 0.0,
            };
            let combat = learn.map_or(0.0, |c| {
                c.combat * (s.kills as f32 - if s.eliminated { 1.0 } else { 0.0 })
            });
            let sector = match (&next_view, learn) {
                (Some(v), Some(c)) if alive_next && c.sector != 0.0 => v
                    .agents
                    .iter()
                    .find(|x| x.me.id == s.id)
                    .map_or(0.0, |x| c.sector * sector_reward(x, &params)),
                _ => 0.0,
            };
            rewards[id] = s.r_l as f32 + shaping + combat + sector;
            r_l_sum += s.r_l;
            if let (Some(c), Some(p)) = (learn, pending[id].as_mut()) {
                p.reward += upper_reward(out.r_env as f32, s.r_l as f32, c.feedback);
                if !alive_next {
                    let p = pending[id].take().expect("pending decision");
                    l.upper.remember(DqnTransition {
                        obs: p.obs,
                        action: p.action,
                        reward: p.reward,
                        next_obs: vec![0.0; UPPER_DIM],
                        next_mask: vec![true; TASK_COUNT],
                        done: true,
                    });
                }
            }
        }
        stats.ret += out.r_env + r_l_sum / out.agents.len().max(1) as f64;
        if let Some(c) = learn {
            let (next_obs, next_extra, next_allies) = match &next {
                Some(nx) => (nx.obs.clone(), nx.extra.clone(), nx.allies.clone()),
                None => (
                    vec![0.0; n * LOWER_DIM],
                    vec![0.0; n * EXTRA_DIM],
                    vec![-1; n * K_ALLIES],
                ),
            };
            l.lower.remember(TeamTransition {
                obs: cur.obs,
                extra: cur.extra,
                actions,
                rewards,
                acted,
                done,
                allies: cur.allies,
                next_obs,
                next_extra,
                next_allies,
            });
            if (*steps_so_far).is_multiple_of(c.update_every.max(1)) {
                l.lower.update();
            }
        }
        match next_view {
            Some(v) => view = v,
            None => {
                stats.result = out.result_for(env.side());
                return Ok(stats);
            }
        }
    }
}

/// Plays the deterministic learner on instances `seed0 .. seed0 + instances` against every
/// opponent, both colours, handing each episode's stats to `f`.
fn play_greedy(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponents: &[&Entrant],
    seed0: u64,
    instances: u64,
    mut f: impl FnMut(EpisodeStats),
) -> Result<()> {
    let mut dummy = 0;
    for opp in opponents {
        for i in 0..instances {
            for side in [Side::Blue, Side::Red] {
                let mut env = TrainEnv::new(scale, params, side, (*opp).clone());
                f(episode(&mut env, seed0 + i, l, None, &mut dummy)?);
            }
        }
    }
    Ok(())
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
    let (mut score, mut returns) = (0.0, Vec::new());
    let opps: Vec<&Entrant> = opponents.iter().collect();
    play_greedy(l, scale, params, &opps, EVAL_SEED0, instances, |e| {
        score += 0.5 * (e.result + 1.0);
        returns.push(e.ret);
    })?;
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
    play_greedy(l, scale, params, &opps, EVAL_SEED0, instances, |e| {
        sum += e.approach;
        n += e.approach_steps;
    })?;
    Ok(sum / n.max(1) as f64)
}

/// Win / draw / loss counts of the deterministic learner on instances `seed0 ..`, both colours.
pub fn evaluate_detailed(
    l: &mut Learners,
    scale: u32,
    params: Params,
    opponent: &Entrant,
    seed0: u64,
    instances: u64,
) -> Result<EvalCounts> {
    let mut c = EvalCounts::default();
    play_greedy(l, scale, params, &[opponent], seed0, instances, |e| {
        c.add(e.result)
    })?;
    Ok(c)
}

/// Fresh learners for `cfg` (the lower buffer holds 1e5 agent transitions, SPEC §8).
pub fn learners(cfg: &HrlTrainConfig) -> Learners {
    let mut mcfg = cfg.maddpg.clone();
    mcfg.buffer = mcfg.buffer.div_ceil(cfg.run.scale.max(1) as usize);
    Learners {
        lower: Maddpg::new(mcfg, cfg.run.seed),
        upper: Dqn::new(cfg.dqn.clone(), cfg.run.seed.wrapping_add(1_000_003)),
    }
}

/// Loads shipped or saved weights (`stem.upper.safetensors`, `stem.lower.safetensors`) into
/// learners for evaluation.
pub fn load_learners(cfg: &HrlTrainConfig, stem: &Path) -> Result<Learners> {
    let mut l = learners(cfg);
    let dev = l.lower.actor().device().clone();
    let up = PathBuf::from(format!("{}.upper.safetensors", stem.display()));
    let lo = PathBuf::from(format!("{}.lower.safetensors", stem.display()));
    let q = load_weights(&up, UPPER_DIM, &cfg.dqn.hidden, TASK_COUNT, &dev)
        .with_context(|| format!("reading {}", up.display()))?;
    let a = load_weights(&lo, LOWER_DIM, &cfg.maddpg.hidden, ACTION_DIM, &dev)
        .with_context(|| format!("reading {}", lo.display()))?;
    l.upper.set_network(q);
    l.lower.set_actor(a);
    Ok(l)
}

/// Cross-trains, writing checkpoints, the learning curve, both networks and their manifests.
pub fn train(cfg: &HrlTrainConfig, opponents: &[Entrant]) -> Result<HrlReport> {
    let run = &cfg.run;
    if cfg.max_env_steps == Some(0) {
        bail!("--max-env-steps must be at least 1 (leave it out for no step budget)");
    }
    if opponents.is_empty() {
        bail!("no opponent: pass --vs NAME[,NAME…]");
    }
    run.prepare()?;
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
        update_every: run.update_every,
        feedback: cfg.feedback,
        shaping: cfg.shaping,
        combat: cfg.combat,
        sector: cfg.sector,
    };
    let k = opponents.len() as u64;
    let budget_left = |steps: u64| cfg.max_env_steps.is_none_or(|b| steps < b);
    while state.episode < run.episodes && budget_left(state.env_steps) {
        let ep = state.episode;
        let side = RunConfig::side(ep);
        let (o, instance) = schedule(ep, k, run.instances);
        let opp = &opponents[o];
        let seed = run.train_seed0 + instance;
        let mut env = TrainEnv::new(run.scale, run.params, side, opp.clone());
        let t0 = Instant::now();
        episode(&mut env, seed, &mut l, Some(learn), &mut state.env_steps)
            .with_context(|| format!("training episode {ep} (seed {seed}, {side:?})"))?;
        state.train_wall_s += t0.elapsed().as_secs_f64();
        state.episode += 1;
        bar.inc(1);
        let last = state.episode == run.episodes || !budget_left(state.env_steps);
        if run.evaluates_after(state.episode, last) {
            let (wr, mean, sd) =
                evaluate(&mut l, run.scale, run.params, opponents, run.eval_instances)?;
            state.curve.push(CurvePoint {
                episode: state.episode,
                env_steps: state.env_steps,
                updates: l.lower.updates,
                wall_s: state.train_wall_s,
                win_rate: wr,
                return_mean: mean,
                return_sd: sd,
                noise: l.upper.epsilon(),
            });
            bar.set_message(format!(
                "val win {:.0}% return {mean:.1}±{sd:.1} ε {:.2}",
                100.0 * wr,
                l.upper.epsilon()
            ));
            write_curve(&cfg.curve_path(), &state.curve, &[], &[])?;
            if run.keep_best && state.best.is_none_or(|(b, _)| wr > b) {
                state.best = Some((wr, state.episode));
                std::fs::create_dir_all(&ck)
                    .with_context(|| format!("creating {}", ck.display()))?;
                save_weights(l.upper.network(), &ck.join("best_upper.safetensors"))
                    .context("writing the best upper network")?;
                save_weights(&l.lower.actor().net, &ck.join("best_lower.safetensors"))
                    .context("writing the best lower network")?;
            }
        }
        if run.checkpoints_after(state.episode, last) {
            save_checkpoint(&l, &state)?;
        }
    }
    bar.finish();
    let mut shipped_win_rate = state.curve.last().map(|p| p.win_rate);
    let mut shipped_episode = state.episode;
    if let (true, Some((wr, ep))) = (run.keep_best, state.best) {
        let dev = l.lower.actor().device().clone();
        let up = ck.join("best_upper.safetensors");
        let lo = ck.join("best_lower.safetensors");
        let q = load_weights(&up, UPPER_DIM, &cfg.dqn.hidden, TASK_COUNT, &dev)
            .with_context(|| format!("reading {}", up.display()))?;
        let a = load_weights(&lo, LOWER_DIM, &cfg.maddpg.hidden, ACTION_DIM, &dev)
            .with_context(|| format!("reading {}", lo.display()))?;
        l.upper.set_network(q);
        l.lower.set_actor(a);
        shipped_win_rate = Some(wr);
        shipped_episode = ep;
    }
    let algorithm = if cfg.feedback { "hrl" } else { "hrl-fb" };
    let manifest = |network: &str, input_dim, hidden: &[usize], output_dim, updates| Manifest {
        algorithm: algorithm.into(),
        network: network.into(),
        obs_layout_version: OBS_LAYOUT_VERSION,
        input_dim,
        hidden: hidden.to_vec(),
        output_dim,
        scale: run.scale,
        opponent: cfg.opponent_names.join(","),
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
                LOWER_DIM,
                &cfg.maddpg.hidden,
                ACTION_DIM,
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
