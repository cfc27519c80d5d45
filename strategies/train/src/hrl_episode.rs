//! One HRL episode (paper Algorithm 1's inner loop) against a [`Brain`]: what plays and what
//! learns are behind one trait, so the same loop trains with live updates ([`Live`]: the
//! learners themselves, updated as the episode goes), collects with frozen networks on another
//! thread ([`crate::rollout::Frozen`]: parallel rollouts, the updates applied afterwards in
//! episode order) and evaluates.

use anyhow::{Context, Result};
use arena_host::env::TrainEnv;
use arena_host::game::Entrant;
use learning::{
    dqn::DqnTransition,
    drl::EXTRA_DIM,
    guard::WallGuard,
    hrl::{HrlRuntime, HrlSubgoals, LowerLayout, TASK_COUNT, UPPER_DIM, task_index},
    maddpg::{ACTION_DIM, TeamTransition},
    obs::K_ALLIES,
};
use plugins_sdk::{Command, RVec, TeamView};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hrl::{Learners, sector_reward, upper_reward};
use crate::imitation::{
    FitStats, Imitation, LowerUpdate, command_for, compare, create_teacher, jittered, target_of,
    teach as teach_commands,
};

/// How an episode learns.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Learn {
    pub feedback: bool,
    pub shaping: f32,
    pub combat: f32,
    pub sector: f32,
}

/// The teacher side of one episode.
#[derive(Clone, Copy)]
pub(crate) struct TeachSpec<'a> {
    /// The teacher.
    pub teacher: &'a Entrant,
    /// Probability that an agent executes the teacher's action.
    pub beta: f32,
    /// A DAgger episode: the actor explores only through the mixing with the teacher.
    pub dagger: bool,
    /// Keep only labels consistent with the learner's own task and subgoal in contact
    /// ([`crate::imitation::ImitationConfig::consistent`]).
    pub consistent: bool,
    /// Label the canonical form of the teacher's heading in contact
    /// ([`crate::imitation::ImitationConfig::canonical`]).
    pub canonical: bool,
    /// Under the intent layout, show the teacher's moves in the intent blocks
    /// ([`crate::imitation::ImitationConfig::teacher_intents`]).
    pub teacher_intents: bool,
    /// Label twins of the teacher ([`crate::imitation::ImitationConfig::label_twins`]; 0: none).
    pub label_twins: usize,
    /// The enemy-position jitter the label twins are shown, m.
    pub label_jitter: f32,
}

/// What plays an episode and what becomes of what it learns.
pub(crate) trait Brain {
    /// The greedy allowed task.
    fn upper_greedy(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize>;
    /// An ε-greedy allowed task (advances ε's schedule).
    fn upper_explore(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize>;
    /// The lower observation the actor takes.
    fn lower_layout(&self) -> LowerLayout;
    /// Where search subgoals lie.
    fn subgoals(&self) -> HrlSubgoals;
    /// Whether its commands go through the `hrl` plugin's wall guard ([`WallGuard`]) before
    /// they are played, as the plugin deploys the model (greedy evaluation only).
    fn guard(&self) -> bool {
        false
    }
    /// Greedy actor outputs of `n` rows.
    fn lower_greedy(&mut self, obs: &[f32], n: usize) -> Vec<f32>;
    /// Exploration noise on actor outputs (advances σ's schedule).
    fn lower_perturb(&mut self, a: Vec<f32>) -> Vec<f32>;
    /// True with probability `beta` (the agent executes the teacher's action).
    fn coin(&mut self, beta: f32) -> bool;
    /// The fit to the teacher so far.
    fn fit(&mut self) -> &mut FitStats;
    /// A finished upper-layer window.
    fn upper_transition(&mut self, t: DqnTransition);
    /// Tasks were decided this step (the upper layer's update point).
    fn decided(&mut self);
    /// One team step of the lower layer (its update point).
    fn lower_transition(&mut self, t: TeamTransition);
    /// A lower state labelled by the teacher (and the label twins' u₁, `alts`); `engaged`: an
    /// enemy in the agent's view.
    fn lower_label(&mut self, obs: &[f32], target: [f32; 2], alts: &[f32], engaged: bool);
    /// An upper decision labelled by the teacher.
    fn upper_label(&mut self, obs: &[f32], mask: &[bool], label: usize);
}

/// The learners themselves, updated as the episode goes (the paper's training loop), with the
/// imitation data set and its steps when a teacher is consulted.
pub(crate) struct Live<'a> {
    pub l: &'a mut Learners,
    pub feed: Feed<'a>,
}

/// Everything an episode's updates use besides the networks: the imitation data set (when a
/// teacher is active), the episode's schedule and the run's step count.
pub(crate) struct Feed<'a> {
    pub im: Option<&'a mut Imitation>,
    /// Imitation weight λ of this episode.
    pub weight: f32,
    /// A DAgger episode: the actor's own updates are held back (its critic learns).
    pub dagger: bool,
    pub update_every: u64,
    /// Team steps so far (the lower layer updates every `update_every`).
    pub steps: &'a mut u64,
    /// Fit statistics when there is no imitation data set.
    pub scratch: FitStats,
}

impl Feed<'_> {
    /// Counts one team step; true at the lower layer's update points (every `update_every`).
    pub(crate) fn count_step(&mut self) -> bool {
        *self.steps += 1;
        (*self.steps).is_multiple_of(self.update_every.max(1))
    }

    /// The fit to the teacher: the data set's when there is one.
    pub(crate) fn fit(&mut self) -> &mut FitStats {
        match self.im.as_mut() {
            Some(im) => &mut im.stats,
            None => &mut self.scratch,
        }
    }

    /// A lower state labelled by the teacher, into the data set.
    pub(crate) fn lower_label(
        &mut self,
        obs: &[f32],
        target: [f32; 2],
        alts: &[f32],
        engaged: bool,
    ) {
        if let Some(im) = self.im.as_mut() {
            im.push_lower_with(obs, target, alts, engaged);
        }
    }

    /// An upper decision labelled by the teacher, into the data set.
    pub(crate) fn upper_label(&mut self, obs: &[f32], mask: &[bool], label: usize) {
        if let Some(im) = self.im.as_mut() {
            im.push_upper(obs, mask, label);
        }
    }
}

impl Brain for Live<'_> {
    fn lower_layout(&self) -> LowerLayout {
        LowerLayout::from_dim(self.l.lower.cfg.obs_dim).unwrap_or_default()
    }
    fn subgoals(&self) -> HrlSubgoals {
        self.l.subgoals
    }
    fn upper_greedy(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        self.l.upper.act(obs, mask)
    }
    fn upper_explore(&mut self, obs: &[f32], mask: &[bool]) -> Option<usize> {
        self.l.upper.explore(obs, mask)
    }
    fn lower_greedy(&mut self, obs: &[f32], n: usize) -> Vec<f32> {
        self.l.lower.act(obs, n)
    }
    fn lower_perturb(&mut self, a: Vec<f32>) -> Vec<f32> {
        self.l.lower.perturb(a)
    }
    fn coin(&mut self, beta: f32) -> bool {
        self.feed.im.as_mut().is_some_and(|im| im.coin(beta))
    }
    fn fit(&mut self) -> &mut FitStats {
        self.feed.fit()
    }
    fn upper_transition(&mut self, t: DqnTransition) {
        self.l.upper.remember(t);
    }
    fn decided(&mut self) {
        self.l.upper.update();
        if let Some(im) = self.feed.im.as_mut() {
            im.step_upper(&mut self.l.upper, self.feed.weight);
        }
    }
    fn lower_transition(&mut self, t: TeamTransition) {
        self.l.lower.remember(t);
        if self.feed.count_step() {
            LowerUpdate::of(self.feed.dagger, self.feed.im.as_deref()).run(&mut self.l.lower);
            if let Some(im) = self.feed.im.as_mut() {
                im.step_lower(&mut self.l.lower, self.feed.weight);
            }
        }
    }
    fn lower_label(&mut self, obs: &[f32], target: [f32; 2], alts: &[f32], engaged: bool) {
        self.feed.lower_label(obs, target, alts, engaged);
    }
    fn upper_label(&mut self, obs: &[f32], mask: &[bool], label: usize) {
        self.feed.upper_label(obs, mask, label);
    }
}

/// Per-id rows of the lower layer's inputs.
struct Rows {
    obs: Vec<f32>,
    extra: Vec<f32>,
    allies: Vec<i32>,
    dist: Vec<f32>,
}

fn rows_by_id(rt: &mut HrlRuntime, view: &TeamView, n: usize) -> (Rows, Vec<f32>) {
    let dim = rt.lower_layout().dim();
    let mut lo = Vec::new();
    rt.lower_obs(view, &mut lo);
    let mut extra = Vec::new();
    rt.drl_codec().extra(view, &mut extra);
    let slots = rt.drl_codec().ally_slots(view, K_ALLIES);
    let mut r = Rows {
        obs: vec![0.0; n * dim],
        extra: vec![0.0; n * EXTRA_DIM],
        allies: vec![-1; n * K_ALLIES],
        dist: vec![0.0; n],
    };
    for (i, a) in view.agents.iter().enumerate() {
        let id = a.me.id as usize;
        r.obs[id * dim..(id + 1) * dim].copy_from_slice(&lo[i * dim..(i + 1) * dim]);
        r.extra[id * EXTRA_DIM..(id + 1) * EXTRA_DIM]
            .copy_from_slice(&extra[i * EXTRA_DIM..(i + 1) * EXTRA_DIM]);
        r.allies[id * K_ALLIES..(id + 1) * K_ALLIES]
            .copy_from_slice(&slots[i * K_ALLIES..(i + 1) * K_ALLIES]);
        r.dist[id] = rt.goal_distance(a);
    }
    (r, lo)
}

/// How the lower layer's states are labelled by the teacher in one step of an episode.
struct Labels<'a> {
    /// The teacher's commands for the learner's view (`None`: no teacher consulted).
    teacher: Option<&'a [Command]>,
    /// The label twins' commands, one list per twin (empty: none).
    twins: &'a [RVec<Command>],
    beta: f32,
    canonical: bool,
    consistent: bool,
    vmax: f32,
}

impl Labels<'_> {
    /// Agent `i` of `view`, whose lower observation is `row` and greedy output `greedy`:
    /// labels its state with the teacher's command, counts the fit, and with probability β
    /// replaces its executed output `act` by the teacher's.
    #[allow(clippy::too_many_arguments)]
    fn consult<B: Brain>(
        &self,
        brain: &mut B,
        rt: &HrlRuntime,
        view: &TeamView,
        i: usize,
        row: &[f32],
        greedy: &[f32],
        act: &mut [f32],
    ) {
        let Some(tc) = self.teacher else {
            return;
        };
        let a = &view.agents[i];
        let Some(c) = command_for(tc, a.me.id) else {
            return;
        };
        let psi = rt.reference_heading(a);
        let target = if self.canonical {
            let mut c = *c;
            c.heading = rt.canonical_heading(view, a, c.speed, c.heading);
            target_of(&c, psi, self.vmax)
        } else {
            target_of(c, psi, self.vmax)
        };
        let engaged = !a.enemies.is_empty();
        if !self.consistent || label_consistent(rt.assignment(a.me.id), c, engaged) {
            let alts: Vec<f32> = self
                .twins
                .iter()
                .filter_map(|t| command_for(t, a.me.id))
                .map(|c| target_of(c, psi, self.vmax)[1])
                .collect();
            brain.lower_label(row, target, &alts, engaged);
        }
        compare(
            brain.fit(),
            [greedy[0], greedy[1]],
            psi,
            c,
            self.vmax,
            engaged,
        );
        if brain.coin(self.beta) {
            act.copy_from_slice(&target);
        }
    }
}

/// An upper-layer decision waiting for its window to end.
struct Pending {
    obs: Vec<f32>,
    action: usize,
    reward: f32,
}

/// What one episode gave the learner.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct EpisodeStats {
    /// Σ per step of r_env + the mean over agents of R_l,i.
    pub ret: f64,
    /// +1 win, 0 draw, −1 loss.
    pub result: f64,
    /// Σ over agent-steps of the approach to the subgoal d(t) − d(t+1), m.
    pub approach: f64,
    /// Agent-steps summed in `approach` (the agent alive after the step).
    pub approach_steps: u64,
    /// Team steps played.
    pub steps: u64,
}

/// Whether the teacher's command `c` is meant for the learner's own assignment `s`: always out
/// of contact; in contact the same task and, for a chase or support, a declared subgoal within
/// [`crate::imitation::CONSISTENT_GOAL`] of the learner's.
pub(crate) fn label_consistent(
    s: Option<learning::hrl::Assignment>,
    c: &Command,
    engaged: bool,
) -> bool {
    if !engaged {
        return true;
    }
    let Some(s) = s else {
        return false;
    };
    if s.task != c.task {
        return false;
    }
    match s.task {
        plugins_sdk::Task::Chase | plugins_sdk::Task::Support => {
            toolkit::geometry::to_glam(c.subgoal).distance(s.goal)
                <= crate::imitation::CONSISTENT_GOAL
        }
        _ => true,
    }
}

/// Seeds of the label twins and of their jitter: the episode's, mixed with this.
const TWIN_SEED: u64 = 0x7717_5eed_0b5e_55ed;

/// Plays one episode with `brain`; with `learn = Some`, explores and hands the transitions of
/// both layers to the brain; with `teach = Some` also consults the teacher every step (its
/// commands for the learner's own view), mixes its actions in with probability β and hands the
/// labelled states to the brain ([`crate::imitation`]).
pub(crate) fn episode<B: Brain>(
    env: &mut TrainEnv,
    seed: u64,
    brain: &mut B,
    learn: Option<Learn>,
    teach: Option<TeachSpec<'_>>,
) -> Result<EpisodeStats> {
    let n = env.scale() as usize;
    let params = *env.params();
    let vmax = params.max_speed;
    let mut view = env.reset(seed).context("reset")?.clone();
    let mut rt = HrlRuntime::new(&env.match_info())
        .with_lower_layout(brain.lower_layout())
        .with_subgoals(brain.subgoals());
    let dim = rt.lower_layout().dim();
    let mut teacher = match &teach {
        Some(t) => Some(create_teacher(t.teacher, &env.match_info())?),
        None => None,
    };
    let beta = teach.map_or(0.0, |t| t.beta);
    let consistent = teach.is_some_and(|t| t.consistent);
    let canonical = teach.is_some_and(|t| t.canonical);
    let teacher_intents = teach.is_some_and(|t| t.teacher_intents);
    // While the actor is being cloned its exploration is the mixing with the teacher.
    let dagger = teach.is_some_and(|t| t.dagger);
    let explore = learn.is_some() && !dagger;
    let mut tcmds: RVec<Command> = RVec::new();
    // The label twins: the teacher under other seeds, shown the enemies a little off.
    let (twins_n, jitter) = teach.map_or((0, 0.0), |t| (t.label_twins, t.label_jitter));
    let mut twins = Vec::with_capacity(twins_n);
    if let Some(t) = &teach {
        for k in 0..twins_n {
            let mut info = env.match_info();
            info.seed ^= TWIN_SEED.wrapping_mul(k as u64 + 1);
            twins.push(create_teacher(t.teacher, &info)?);
        }
    }
    let mut twin_cmds: Vec<RVec<Command>> = (0..twins_n).map(|_| RVec::new()).collect();
    let mut jitter_rng = ChaCha8Rng::seed_from_u64(seed ^ TWIN_SEED);
    let mut pending: Vec<Option<Pending>> = (0..n).map(|_| None).collect();
    let mut cmds: Vec<Command> = Vec::new();
    let mut guard = brain.guard().then(|| WallGuard::new(&env.match_info()));
    let mut stats = EpisodeStats::default();
    loop {
        rt.observe(&view);
        if let Some(tb) = teacher.as_mut() {
            teach_commands(tb, &view, &mut tcmds)?;
        }
        for (tw, out) in twins.iter_mut().zip(twin_cmds.iter_mut()) {
            let shown = jittered(&view, jitter, &mut jitter_rng);
            teach_commands(tw, &shown, out)?;
        }
        let tc: &[Command] = &tcmds;
        let consult = teacher.is_some();
        let decisions = rt.decide_tasks(&view, &mut |id, o, m| {
            // The greedy choice is needed to count agreement with the teacher, or to act on;
            // exploring without a teacher draws its own.
            let greedy = if consult || !explore {
                brain.upper_greedy(o, m)
            } else {
                None
            };
            let mut pick = None;
            if let Some(c) = command_for(tc, id).filter(|_| consult) {
                let label = task_index(c.task);
                if m[label] {
                    let f = brain.fit();
                    f.decisions += 1;
                    if greedy == Some(label) {
                        f.agree += 1;
                    }
                    brain.upper_label(o, m, label);
                    if brain.coin(beta) {
                        pick = Some(label);
                    }
                } else {
                    brain.fit().infeasible += 1;
                }
            }
            pick.or_else(|| {
                if explore {
                    brain.upper_explore(o, m)
                } else {
                    greedy
                }
            })
            .unwrap_or(0)
        });
        if learn.is_some() {
            for d in &decisions {
                let id = d.id as usize;
                if let Some(p) = pending[id].take() {
                    brain.upper_transition(DqnTransition {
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
                brain.decided();
            }
        }
        rt.follow_targets(&view);
        let (mut cur, mut lo) = rows_by_id(&mut rt, &view, n);
        let k = view.agents.len();
        let labels = Labels {
            teacher: consult.then_some(&tcmds[..]),
            twins: &twin_cmds,
            beta,
            canonical,
            consistent,
            vmax,
        };
        let acts = if rt.lower_layout().sequential() {
            // One agent after the other, each seeing the moves decided before it: the executed
            // ones (the teacher's where the coin gave it the teacher's), or with teacher_intents
            // the teacher's own wherever it has a command.
            let mut executed = vec![0.0f32; k * ACTION_DIM];
            let shown = rt.act_in_order(&view, &mut lo, &mut |i, row| {
                let greedy = brain.lower_greedy(row, 1);
                let mut act = if explore {
                    brain.lower_perturb(greedy.clone())
                } else {
                    greedy.clone()
                };
                labels.consult(brain, &rt, &view, i, row, &greedy, &mut act);
                executed[i * ACTION_DIM..(i + 1) * ACTION_DIM].copy_from_slice(&act);
                let a = &view.agents[i];
                match labels.teacher.and_then(|tc| command_for(tc, a.me.id)) {
                    Some(c) if teacher_intents => target_of(c, rt.reference_heading(a), vmax),
                    _ => [act[0], act[1]],
                }
            });
            debug_assert!(teacher_intents || shown == executed);
            for (i, a) in view.agents.iter().enumerate() {
                let id = a.me.id as usize;
                cur.obs[id * dim..(id + 1) * dim].copy_from_slice(&lo[i * dim..(i + 1) * dim]);
            }
            executed
        } else {
            let greedy = brain.lower_greedy(&lo, k);
            let mut acts = if explore {
                brain.lower_perturb(greedy.clone())
            } else {
                greedy.clone()
            };
            for i in 0..k {
                let r = i * ACTION_DIM..(i + 1) * ACTION_DIM;
                labels.consult(
                    brain,
                    &rt,
                    &view,
                    i,
                    &lo[i * dim..(i + 1) * dim],
                    &greedy[r.clone()],
                    &mut acts[r],
                );
            }
            acts
        };
        rt.commands(&view, &acts, &mut cmds);
        if let Some(g) = guard.as_mut() {
            g.apply(&view, &mut cmds);
        }
        let out = env.step(&cmds).context("step")?;
        stats.steps += 1;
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
                    brain.upper_transition(DqnTransition {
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
        if learn.is_some() {
            let (next_obs, next_extra, next_allies) = match &next {
                Some(nx) => (nx.obs.clone(), nx.extra.clone(), nx.allies.clone()),
                None => (
                    vec![0.0; n * dim],
                    vec![0.0; n * EXTRA_DIM],
                    vec![-1; n * K_ALLIES],
                ),
            };
            brain.lower_transition(TeamTransition {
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;
    use learning::hrl::Assignment;
    use plugins_sdk::{Task, Vec2f};

    fn cmd(task: Task, x: f32, y: f32) -> Command {
        Command {
            id: 0,
            speed: 1.0,
            heading: 0.0,
            task,
            subgoal: Vec2f::new(x, y),
        }
    }

    #[test]
    fn a_label_is_consistent_with_the_learners_own_task_and_target() {
        let chase = Some(Assignment {
            task: Task::Chase,
            target: Some(3),
            goal: Vec2::new(5.0, 5.0),
        });
        // Out of contact every label is kept.
        assert!(label_consistent(None, &cmd(Task::Escape, 0.0, 0.0), false));
        // In contact: same task and target kept, another target or task dropped.
        assert!(label_consistent(chase, &cmd(Task::Chase, 5.3, 5.0), true));
        assert!(!label_consistent(chase, &cmd(Task::Chase, 6.0, 5.0), true));
        assert!(!label_consistent(chase, &cmd(Task::Escape, 5.0, 5.0), true));
        assert!(!label_consistent(None, &cmd(Task::Chase, 5.0, 5.0), true));
        let escape = Some(Assignment {
            task: Task::Escape,
            target: None,
            goal: Vec2::new(1.0, 1.0),
        });
        assert!(label_consistent(escape, &cmd(Task::Escape, 9.0, 9.0), true));
    }
}
