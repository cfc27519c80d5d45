//! The paper's two-layer HRL runtime (SPEC §8, paper §III): shared by the `hrl` plugin
//! (deterministic) and the trainer (exploring), so both see, mask and decode identically.
//!
//! - **Upper layer** (double DQN, parameters shared by the team): every h steps each agent picks
//!   one of the four tasks of SPEC §5 from its local observation (paper eq. 10: own state,
//!   visible allies with their declared tasks, visible enemies), infeasible tasks masked:
//!   - chase: some visible enemy with Adv = cos θ > 0;
//!   - support: some ally in communication range declared chasing or escaping;
//!   - escape: some enemy visible;
//!   - search: always.
//! - **Subgoal** of the task (paper eq. 11): chase → the most advantageous visible enemy
//!   (largest own advantage minus its advantage over me), followed as it moves; support → the
//!   nearest such ally, followed; search → the nearest predicted cluster centre (eq. 14–17,
//!   toolkit); escape → the nearest escape candidate farther than d4 from every centre (eq. 18).
//! - **Lower layer** (MADDPG actor, shared): every step speed and heading from the observation
//!   of eq. 5 with the subgoal; the heading output is relative to the direction of the next
//!   waypoint ([`HrlRuntime::commands`]). The goal slot of [`crate::obs`] holds the next waypoint of the
//!   static-map planner's path to the subgoal (ours: the learned layer steers locally, the
//!   visibility graph says which way round an obstacle is shorter), followed by the task and the
//!   subgoal itself.
//!
//! Additions, each off by default (docs/hrl.md): the lower layout [`LowerLayout::Team`]
//! appends the DRL's team block, [`LowerLayout::Exposure`] also the one-step exposure block,
//! the subgoal rule [`HrlSubgoals::Focus`] makes the search subgoal a staging point round the
//! team's focus enemy, and [`HrlSubgoals::FocusWaypoint`] also steers every task by it.
//!
//! The declared task and subgoal of every agent are the chosen task and its subgoal q_i, so the
//! arena's R_l (eq. 8) is computed from the same point the lower layer is steering to.

use glam::Vec2;
use plugins_sdk::{AgentView, Command, MatchInfo, Params, Side, Task, TeamView, Vec2f};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toolkit::geometry::{advantage, enemy_spawn_x, heading_of, in_sector, to_glam, to_sdk};
use toolkit::planner::Planner;
use toolkit::predict::{Prediction, Tracker, escape_candidates, nearest, prediction_stale};

use crate::action::to_command;
use crate::drl::{DrlCodec, TEAM_DIM, TEAM_SLOT_NEAR, named_choices, team_focus};
use crate::maddpg::ACTION_DIM;
use crate::obs::{GOAL_SCALE, K_ALLIES, K_ENEMIES, OBS_DIM, ObsEncoder, to_local};
use crate::shield::{enemy_models, near_models, step_outcome};
use serde::{Deserialize, Serialize};
use toolkit::team::{nearest_first, others_planned, slot_or_centre};
use toolkit::threat::EnemyModel;

/// Number of tasks (SPEC §5).
pub const TASK_COUNT: usize = 4;
/// The tasks in the order of the upper layer's outputs (f = −3, −2, −1, 0).
pub const TASKS: [Task; TASK_COUNT] = [Task::Search, Task::Escape, Task::Support, Task::Chase];
/// Offset of the own-task one-hot in the upper observation.
pub const UPPER_TASK_OFFSET: usize = OBS_DIM;
/// Offset of the ally-task one-hots (one per ally slot of [`crate::obs`]).
pub const UPPER_ALLY_TASK_OFFSET: usize = UPPER_TASK_OFFSET + TASK_COUNT;
/// Offset of the feasibility mask (1 = allowed).
pub const UPPER_MASK_OFFSET: usize = UPPER_ALLY_TASK_OFFSET + K_ALLIES * TASK_COUNT;
/// Offset of the chase margin (own advantage minus the enemy's, of the best chase target).
pub const UPPER_MARGIN_OFFSET: usize = UPPER_MASK_OFFSET + TASK_COUNT;
/// Width of the upper layer's observation.
pub const UPPER_DIM: usize = UPPER_MARGIN_OFFSET + 1;
/// Offset of the task one-hot in the lower observation.
pub const LOWER_TASK_OFFSET: usize = OBS_DIM;
/// Offset of the subgoal (own frame, / [`GOAL_SCALE`]) and its distance in the lower observation.
pub const LOWER_SUBGOAL_OFFSET: usize = LOWER_TASK_OFFSET + TASK_COUNT;
/// Width of the lower layer's observation (the paper's layout, [`LowerLayout::Paper`]).
pub const LOWER_DIM: usize = LOWER_SUBGOAL_OFFSET + 3;
/// Floats per enemy slot in the engagement block ([`LowerLayout::Engage`]).
pub const ENGAGE_FEATURES: usize = 8;
/// Offset of the engagement block in the lower observation of [`LowerLayout::Engage`].
pub const LOWER_ENGAGE_OFFSET: usize = LOWER_DIM;
/// Width of the lower observation of [`LowerLayout::Engage`].
pub const LOWER_DIM_ENGAGE: usize = LOWER_ENGAGE_OFFSET + K_ENEMIES * ENGAGE_FEATURES;

/// Offset of the team block in the lower observation of [`LowerLayout::Team`].
pub const LOWER_TEAM_OFFSET: usize = LOWER_DIM;
/// Width of the lower observation of [`LowerLayout::Team`].
pub const LOWER_DIM_TEAM: usize = LOWER_TEAM_OFFSET + TEAM_DIM;

/// Headings scored per agent in the exposure block ([`LowerLayout::Exposure`]): u₁ = −1 + 2k/16
/// for k = 0 … 15, every 22.5° round the waypoint direction.
pub const EXPOSURE_HEADINGS: usize = 16;
/// Offset of the exposure block in the lower observation of [`LowerLayout::Exposure`] (after
/// the team block).
pub const LOWER_EXPOSURE_OFFSET: usize = LOWER_DIM_TEAM;
/// Width of the lower observation of [`LowerLayout::Exposure`].
pub const LOWER_DIM_EXPOSURE: usize = LOWER_EXPOSURE_OFFSET + 1 + 2 * EXPOSURE_HEADINGS;
/// Weighted hits taken above this are written as this in the exposure block.
pub const EXPOSURE_TAKEN_CAP: f32 = 3.0;

/// Decided allies whose intents the intent block holds ([`LowerLayout::Intent`]).
pub const K_INTENTS: usize = 4;
/// Floats per decided ally in the intent block.
pub const INTENT_FEATURES: usize = 6;
/// Offset of the intent block in the lower observation of [`LowerLayout::Intent`] (after the
/// team block).
pub const LOWER_INTENT_OFFSET: usize = LOWER_DIM_TEAM;
/// Width of the lower observation of [`LowerLayout::Intent`].
pub const LOWER_DIM_INTENT: usize = LOWER_INTENT_OFFSET + 1 + K_INTENTS * INTENT_FEATURES;

/// Which lower observation the actor takes; a model's lower manifest says which by its input
/// width ([`LowerLayout::from_dim`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LowerLayout {
    /// The paper's eq. 5 with the subgoal ([`LOWER_DIM`] floats).
    #[default]
    Paper,
    /// The paper's, then an engagement block (ours, [`LOWER_DIM_ENGAGE`] floats): for each
    /// enemy slot of the base observation (nearest first) its mask, its bearing relative to the
    /// reference heading (cos, sin: the heading that faces it is u₁ = bearing/π), its distance /
    /// the attack radius (at most 4), my advantage over it and its advantage over me (cos θ, SPEC
    /// §8), and whether it is in my attack sector and I in its (1/0): who faces whom, in the
    /// frame the action is in.
    Engage,
    /// The paper's, then the DRL's team block (ours, [`LOWER_DIM_TEAM`] floats,
    /// [`crate::drl::DrlFeatures::Team`]): the 4 intel enemies nearest the agent, the team's
    /// centroid, the agent's ring slot round the team's focus enemy, living team-mates / N and
    /// whether the team is ahead in numbers.
    Team,
    /// The team layout, then a one-step exposure block (ours, [`LOWER_DIM_EXPOSURE`] floats):
    /// 1 when an enemy model lies within [`crate::shield::SHIELD_DISTANCE`] of the agent (else
    /// the block is zeros), then for each of [`EXPOSURE_HEADINGS`] headings at full speed, in
    /// the action's frame, whether the agent could hit an enemy after that step (1/0) and the
    /// weighted hits it would take (capped at [`EXPOSURE_TAKEN_CAP`]), both on the toolkit's
    /// one-step enemy model, with the allies where they stand ([`crate::shield::step_outcome`]:
    /// the predicates the Heuristic's fitness scores its moves with).
    Exposure,
    /// The team layout, then an intent block (ours, [`LOWER_DIM_INTENT`] floats): the agents
    /// decide one after the other, nearest to an enemy first ([`HrlRuntime::decision_order`],
    /// the Heuristic's order), and each sees the moves of the allies decided before it this
    /// step — the share of the team decided so far, then for the [`K_INTENTS`] of them nearest
    /// it a mask, where each will stand after its step and the step itself (own frame, / half
    /// the observation window and / one full-speed step), and whether it can hit an enemy from
    /// there (1/0, on the toolkit's one-step enemy model). What the teacher's team coordination
    /// rests on, which a per-agent actor otherwise cannot see ([`HrlRuntime::act_in_order`]).
    Intent,
}

impl LowerLayout {
    /// Floats per agent.
    pub fn dim(self) -> usize {
        match self {
            LowerLayout::Paper => LOWER_DIM,
            LowerLayout::Engage => LOWER_DIM_ENGAGE,
            LowerLayout::Team => LOWER_DIM_TEAM,
            LowerLayout::Exposure => LOWER_DIM_EXPOSURE,
            LowerLayout::Intent => LOWER_DIM_INTENT,
        }
    }

    /// Whether the layout carries the DRL's team block.
    pub fn has_team_block(self) -> bool {
        matches!(
            self,
            LowerLayout::Team | LowerLayout::Exposure | LowerLayout::Intent
        )
    }

    /// Whether the agents decide one after the other, each seeing the decided allies' moves
    /// ([`LowerLayout::Intent`]).
    pub fn sequential(self) -> bool {
        self == LowerLayout::Intent
    }

    /// The layout of a lower network with `dim` inputs.
    pub fn from_dim(dim: usize) -> Option<Self> {
        [
            LowerLayout::Paper,
            LowerLayout::Engage,
            LowerLayout::Team,
            LowerLayout::Exposure,
            LowerLayout::Intent,
        ]
        .into_iter()
        .find(|l| l.dim() == dim)
    }
}

/// Where the search task's subgoal lies (a model's lower manifest says which in
/// `hrl_subgoals`; absent means [`HrlSubgoals::Paper`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HrlSubgoals {
    /// The paper's eq. 11: the nearest predicted cluster centre.
    #[default]
    Paper,
    /// Ours: once the team intel holds an enemy, the agent's ring slot round the intel enemy
    /// nearest the team's centroid (the Heuristic's approach point: one focus for the team, a
    /// staging point rather than the enemy's position), followed as that enemy moves; before
    /// that, the paper's.
    Focus,
    /// Ours: the search subgoals of [`HrlSubgoals::Focus`], and the lower layer steers by the
    /// team's focus whatever the task: its waypoint (the goal slot of its observation and the
    /// direction its heading output is relative to) is the next point of the planned path to
    /// the agent's ring slot round the focus (the focus itself within
    /// [`crate::drl::TEAM_SLOT_NEAR`]), the DRL's goal; the task and its subgoal stay in their
    /// slots of the observation. Before any enemy is known, the task's subgoal as under `focus`.
    #[serde(rename = "focus-waypoint")]
    FocusWaypoint,
}

named_choices!(
    HrlSubgoals,
    "subgoal rule",
    [Paper => "paper", Focus => "focus", FocusWaypoint => "focus-waypoint"]
);

impl HrlSubgoals {
    /// Whether search subgoals stage round the team's focus.
    pub fn stages_search(self) -> bool {
        self != HrlSubgoals::Paper
    }
}

/// The absolute heading of exposure heading `k` (u₁ = −1 + 2k/[`EXPOSURE_HEADINGS`]) for an
/// agent whose reference heading is `psi` ([`LowerLayout::Exposure`], canonical labels).
fn exposure_heading(k: usize, psi: f32) -> f32 {
    let u1 = -1.0 + 2.0 * k as f32 / EXPOSURE_HEADINGS as f32;
    to_command([1.0, u1], psi, 1.0).1
}

/// The output index of a task.
pub fn task_index(t: Task) -> usize {
    match t {
        Task::Search => 0,
        Task::Escape => 1,
        Task::Support => 2,
        Task::Chase => 3,
    }
}

/// Picks a task for an agent: `(agent id, upper observation, feasibility mask) → task index`.
pub type TaskChooser<'a> = dyn FnMut(u32, &[f32], &[bool; TASK_COUNT]) -> usize + 'a;

/// What an agent is doing in the current window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assignment {
    /// The task.
    pub task: Task,
    /// The enemy (chase) or ally (support) it follows.
    pub target: Option<u32>,
    /// The subgoal q_i, world frame.
    pub goal: Vec2,
}

/// One upper-layer decision, for the trainer's replay.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Agent id.
    pub id: u32,
    /// Its upper observation ([`UPPER_DIM`]).
    pub obs: Vec<f32>,
    /// Its feasibility mask.
    pub mask: [bool; TASK_COUNT],
    /// The task index chosen.
    pub action: usize,
}

/// The HRL runtime of one side of one match.
#[derive(Clone, Debug)]
pub struct HrlRuntime {
    encoder: ObsEncoder,
    drl: DrlCodec,
    params: Params,
    map: plugins_sdk::MapInfo,
    planner: Planner,
    tracker: Tracker,
    prediction: Prediction,
    predicted_at: Option<(u32, usize)>,
    candidates: Vec<Vec2>,
    rng: ChaCha8Rng,
    enemy_x: f32,
    scale: u32,
    assigned: Vec<Option<Assignment>>,
    /// The waypoint toward each agent's subgoal at the last [`HrlRuntime::lower_obs`], by id.
    waypoints: Vec<Option<Vec2>>,
    lower_layout: LowerLayout,
    subgoals: HrlSubgoals,
    /// The intel enemy nearest the team's centroid at the last [`HrlRuntime::observe`].
    focus: Option<Vec2>,
}

/// The visible enemy agent `a` would chase: the largest own advantage minus the enemy's
/// advantage over `a`, among those with own advantage > 0 (ties: nearest, then id); with that
/// margin.
fn chase_target(a: &AgentView) -> Option<(u32, Vec2, f32)> {
    let me = to_glam(a.me.pos);
    let mut best: Option<(u32, Vec2, f32, f32)> = None;
    for e in a.enemies.iter() {
        let p = to_glam(e.pos);
        let mine = advantage(me, a.me.heading, p);
        if mine <= 0.0 {
            continue;
        }
        let margin = mine - advantage(p, e.heading, me);
        let d = me.distance(p);
        let better = match best {
            None => true,
            Some((bid, _, bm, bd)) => {
                margin > bm || (margin == bm && (d < bd || (d == bd && e.id < bid)))
            }
        };
        if better {
            best = Some((e.id, p, margin, d));
        }
    }
    best.map(|(id, p, m, _)| (id, p, m))
}

/// The nearest ally of `a` declared chasing or escaping (ties by id).
fn support_target(a: &AgentView) -> Option<(u32, Vec2)> {
    let me = to_glam(a.me.pos);
    a.allies
        .iter()
        .filter(|x| matches!(x.task, Task::Chase | Task::Escape))
        .map(|x| (x.state.id, to_glam(x.state.pos)))
        .min_by(|x, y| {
            x.1.distance(me)
                .total_cmp(&y.1.distance(me))
                .then(x.0.cmp(&y.0))
        })
}

/// Which tasks agent `a` may pick now (indices as [`TASKS`]).
pub fn feasible(a: &AgentView) -> [bool; TASK_COUNT] {
    [
        true,
        !a.enemies.is_empty(),
        support_target(a).is_some(),
        chase_target(a).is_some(),
    ]
}

impl HrlRuntime {
    /// The runtime for one side of the match `info` describes.
    pub fn new(info: &MatchInfo) -> Self {
        let n = info.scale.max(1) as usize;
        Self {
            encoder: ObsEncoder::new(&info.map, &info.params, info.scale),
            drl: DrlCodec::new(&info.map, &info.params, info.scale),
            params: info.params,
            map: info.map.clone(),
            planner: Planner::new(&info.map, &info.params),
            tracker: Tracker::new(),
            prediction: Prediction::default(),
            predicted_at: None,
            candidates: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(info.seed ^ 0x4852_4c00),
            enemy_x: enemy_spawn_x(&info.params, info.side),
            scale: info.scale,
            assigned: vec![None; n],
            waypoints: vec![None; n],
            lower_layout: LowerLayout::Paper,
            subgoals: HrlSubgoals::Paper,
            focus: None,
        }
    }

    /// The same runtime placing search subgoals by `rule`.
    pub fn with_subgoals(mut self, rule: HrlSubgoals) -> Self {
        self.subgoals = rule;
        self
    }

    /// The subgoal rule.
    pub fn subgoals(&self) -> HrlSubgoals {
        self.subgoals
    }

    /// The same runtime writing lower observations of `layout`.
    pub fn with_lower_layout(mut self, layout: LowerLayout) -> Self {
        self.lower_layout = layout;
        self
    }

    /// The lower observation's layout.
    pub fn lower_layout(&self) -> LowerLayout {
        self.lower_layout
    }

    /// A runtime for the learner of a training match (`side`, `seed` as the arena would pass).
    pub fn for_training(
        map: &plugins_sdk::MapInfo,
        params: &Params,
        scale: u32,
        side: Side,
        seed: u64,
    ) -> Self {
        Self::new(&MatchInfo {
            scale,
            side,
            seed,
            params: *params,
            map: map.clone(),
            config: Default::default(),
        })
    }

    /// The codec of the critic-only features and ally slots (shared with DRL).
    pub fn drl_codec(&self) -> &DrlCodec {
        &self.drl
    }

    /// The current assignment of agent `id`.
    pub fn assignment(&self, id: u32) -> Option<Assignment> {
        self.assigned.get(id as usize).copied().flatten()
    }

    /// Whether the upper layer decides at `step` (every h steps, SPEC §5).
    pub fn decision_step(&self, step: u32) -> bool {
        step.is_multiple_of(self.params.subtask_steps.max(1))
    }

    /// Folds in this step's view: the enemy tracks and, when stale, the prediction and the escape
    /// candidates (recomputed every h steps or when the number of tracks changes).
    pub fn observe(&mut self, view: &TeamView) {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        self.refresh_focus(view);
        let n = self.tracker.tracks().len();
        if prediction_stale(self.predicted_at, n, view.step, self.params.subtask_steps) {
            self.prediction = Prediction::compute(self.tracker.tracks(), &self.params, &self.map);
            let rng = &mut self.rng;
            let mut uniform = || rng.random::<f32>();
            self.candidates = escape_candidates(
                self.prediction.centres(),
                self.params.escape_distance,
                self.params.escape_candidates,
                &self.planner,
                &self.map,
                &mut uniform,
            );
            self.predicted_at = Some((view.step, n));
        }
    }

    /// The upper observation of agent `a` (length [`UPPER_DIM`]).
    pub fn upper_obs(&self, view: &TeamView, a: &AgentView, out: &mut [f32]) {
        assert_eq!(
            out.len(),
            UPPER_DIM,
            "upper observation holds UPPER_DIM floats"
        );
        let goal = self.drl.goal(view, a);
        self.encoder
            .encode(a, goal, view.enemies_alive, &mut out[..OBS_DIM]);
        out[OBS_DIM..].fill(0.0);
        if let Some(s) = self.assignment(a.me.id) {
            out[UPPER_TASK_OFFSET + task_index(s.task)] = 1.0;
        }
        for (slot, id) in self.encoder.ally_slots(a).into_iter().enumerate() {
            if let Some(x) = a.allies.iter().find(|x| x.state.id == id) {
                out[UPPER_ALLY_TASK_OFFSET + slot * TASK_COUNT + task_index(x.task)] = 1.0;
            }
        }
        for (k, ok) in feasible(a).into_iter().enumerate() {
            out[UPPER_MASK_OFFSET + k] = if ok { 1.0 } else { 0.0 };
        }
        out[UPPER_MARGIN_OFFSET] = chase_target(a).map_or(0.0, |(_, _, m)| m * 0.5);
    }

    /// Under the focus rules ([`HrlSubgoals::stages_search`]), takes the team's focus from
    /// `view` (nothing to do under the paper's rule).
    fn refresh_focus(&mut self, view: &TeamView) {
        if self.subgoals.stages_search() {
            self.focus = team_focus(view).1.map(to_glam);
        }
    }

    /// The search subgoal: the nearest predicted centre, or (no enemy ever located) a lane of the
    /// enemy's spawn zone; under the focus rules with an enemy in the intel, the agent's
    /// ring slot round the team's focus.
    fn search_goal(&self, a: &AgentView) -> Vec2 {
        let me = to_glam(a.me.pos);
        if let Some(slot) = self.focus_slot(a).filter(|_| self.subgoals.stages_search()) {
            return slot;
        }
        self.prediction.nearest_centre(me).unwrap_or_else(|| {
            let lane = (a.me.id as f32 + 0.5) / self.scale.max(1) as f32 * self.map.height;
            self.planner.nearest_free(Vec2::new(self.enemy_x, lane))
        })
    }

    /// The escape subgoal: the nearest candidate, or 3 m straight away from the nearest visible
    /// enemy when none was found.
    fn escape_goal(&self, a: &AgentView) -> Vec2 {
        let me = to_glam(a.me.pos);
        if let Some(c) = nearest(&self.candidates, me) {
            return c;
        }
        let away = a
            .enemies
            .iter()
            .map(|e| to_glam(e.pos))
            .min_by(|x, y| x.distance(me).total_cmp(&y.distance(me)))
            .map_or(Vec2::X, |e| (me - e).normalize_or(Vec2::X));
        self.planner
            .nearest_free(me + away * self.params.escape_distance)
    }

    /// Gives agent `a` task `TASKS[k]` (an infeasible task falls back to search) and its subgoal.
    pub fn assign(&mut self, a: &AgentView, k: usize) {
        let task = TASKS[k.min(TASK_COUNT - 1)];
        let assignment = match task {
            Task::Chase => chase_target(a).map(|(id, p, _)| Assignment {
                task,
                target: Some(id),
                goal: p,
            }),
            Task::Support => support_target(a).map(|(id, p)| Assignment {
                task,
                target: Some(id),
                goal: p,
            }),
            Task::Escape => (!a.enemies.is_empty()).then(|| Assignment {
                task,
                target: None,
                goal: self.escape_goal(a),
            }),
            Task::Search => None,
        }
        .unwrap_or_else(|| Assignment {
            task: Task::Search,
            target: None,
            goal: self.search_goal(a),
        });
        if let Some(slot) = self.assigned.get_mut(a.me.id as usize) {
            *slot = Some(assignment);
        }
    }

    /// Every agent without an assignment, or all of them at a decision step, picks a task with
    /// `choose(agent id, upper_obs, mask) → task index`. Returns the decisions made.
    pub fn decide_tasks(&mut self, view: &TeamView, choose: &mut TaskChooser<'_>) -> Vec<Decision> {
        let all = self.decision_step(view.step);
        let mut out = Vec::new();
        let mut obs = vec![0.0; UPPER_DIM];
        for a in view.agents.iter() {
            if !all && self.assignment(a.me.id).is_some() {
                continue;
            }
            self.upper_obs(view, a, &mut obs);
            let mask = feasible(a);
            let k = choose(a.me.id, &obs, &mask);
            self.assign(a, k);
            out.push(Decision {
                id: a.me.id,
                obs: obs.clone(),
                mask,
                action: k,
            });
        }
        out
    }

    /// As [`HrlRuntime::decide_tasks`], greedy, with one batched evaluation of the upper layer:
    /// `q(rows, n)` returns the `n × TASK_COUNT` Q-values of `n` stacked upper observations.
    pub fn decide_tasks_greedy(
        &mut self,
        view: &TeamView,
        q: &mut dyn FnMut(&[f32], usize) -> Vec<f32>,
    ) {
        let all = self.decision_step(view.step);
        let deciding: Vec<&AgentView> = view
            .agents
            .iter()
            .filter(|a| all || self.assignment(a.me.id).is_none())
            .collect();
        if deciding.is_empty() {
            return;
        }
        let mut obs = vec![0.0; deciding.len() * UPPER_DIM];
        for (i, a) in deciding.iter().enumerate() {
            self.upper_obs(view, a, &mut obs[i * UPPER_DIM..(i + 1) * UPPER_DIM]);
        }
        let values = q(&obs, deciding.len());
        for (i, a) in deciding.iter().enumerate() {
            let row = &values[i * TASK_COUNT..(i + 1) * TASK_COUNT];
            let k = crate::dqn::masked_argmax(row, &feasible(a)).unwrap_or(0);
            self.assign(a, k);
        }
    }

    /// Moves the subgoals of followed targets (chase: the enemy, support: the ally; search under
    /// [`HrlSubgoals::Focus`]: the ring slot round the focus) to where they
    /// are now; a target out of sight keeps its last known point (chase falls back to the team
    /// intel first).
    pub fn follow_targets(&mut self, view: &TeamView) {
        // The trainer follows on the next view before observing it: the focus is this view's.
        self.refresh_focus(view);
        for a in view.agents.iter() {
            let Some(mut s) = self.assignment(a.me.id) else {
                continue;
            };
            match (s.task, s.target) {
                (Task::Chase, Some(t)) => {
                    if let Some(e) = a
                        .enemies
                        .iter()
                        .find(|e| e.id == t)
                        .or_else(|| view.intel.iter().find(|e| e.id == t))
                    {
                        s.goal = to_glam(e.pos);
                    }
                }
                (Task::Support, Some(t)) => {
                    if let Some(x) = a.allies.iter().find(|x| x.state.id == t) {
                        s.goal = to_glam(x.state.pos);
                    }
                }
                (Task::Search, _) if self.subgoals.stages_search() => {
                    s.goal = self.search_goal(a);
                }
                _ => {}
            }
            self.assigned[a.me.id as usize] = Some(s);
        }
    }

    /// The lower observations of every living agent, row by row in `view.agents` order
    /// ([`LowerLayout::dim`] each: [`LOWER_DIM`] in the paper's layout).
    pub fn lower_obs(&mut self, view: &TeamView, out: &mut Vec<f32>) {
        let dim = self.lower_layout.dim();
        out.clear();
        out.resize(view.agents.len() * dim, 0.0);
        let team = self.lower_layout.has_team_block().then(|| team_focus(view));
        let exposure = (self.lower_layout == LowerLayout::Exposure).then(|| self.team_models(view));
        for (i, a) in view.agents.iter().enumerate() {
            let row = &mut out[i * dim..(i + 1) * dim];
            let me = to_glam(a.me.pos);
            let s = self.assignment(a.me.id);
            let wp = s.map(|s| self.planner.next_waypoint(me, self.steer_goal(a, s.goal)));
            if let Some(slot) = self.waypoints.get_mut(a.me.id as usize) {
                *slot = wp;
            }
            let waypoint = wp.map(to_sdk);
            self.encoder
                .encode(a, waypoint, view.enemies_alive, &mut row[..OBS_DIM]);
            if let Some(s) = s {
                row[LOWER_TASK_OFFSET + task_index(s.task)] = 1.0;
                let d = to_local(to_sdk(s.goal) - a.me.pos, a.me.heading);
                row[LOWER_SUBGOAL_OFFSET] = d.x / GOAL_SCALE;
                row[LOWER_SUBGOAL_OFFSET + 1] = d.y / GOAL_SCALE;
                row[LOWER_SUBGOAL_OFFSET + 2] = d.length() / GOAL_SCALE;
            }
            if self.lower_layout == LowerLayout::Engage {
                let psi = wp.map_or(a.me.heading, |w| heading_of(w - me, a.me.heading));
                self.engagement(a, psi, &mut row[LOWER_ENGAGE_OFFSET..]);
            }
            if let Some((centroid, focus)) = team {
                self.drl
                    .team_block(view, a, centroid, focus, &mut row[LOWER_TEAM_OFFSET..]);
            }
            if let Some((positions, models)) = &exposure {
                let psi = wp.map_or(a.me.heading, |w| heading_of(w - me, a.me.heading));
                let others = others_planned(positions, i);
                self.exposure(me, psi, models, &others, &mut row[LOWER_EXPOSURE_OFFSET..]);
            }
        }
    }

    /// The canonical form of a teacher's heading for agent `a` moving at `speed` (trainer
    /// labels, `--canonical-labels`): near an enemy model (within
    /// [`crate::shield::SHIELD_DISTANCE`]) the heading among the exposure block's
    /// [`EXPOSURE_HEADINGS`] (at `speed`) nearest the agent's waypoint direction whose one-step
    /// outcome (hit or not, weighted hits taken) is the teacher's own; `heading` unchanged far
    /// from every enemy or when no such heading has the teacher's outcome. The teacher's choice
    /// among moves its model scores alike is its search's noise; this makes the label a function
    /// of the state. Call after [`HrlRuntime::lower_obs`] on `view` (it reads the waypoints).
    pub fn canonical_heading(
        &self,
        view: &TeamView,
        a: &AgentView,
        speed: f32,
        heading: f32,
    ) -> f32 {
        let (positions, models) = self.team_models(view);
        let me = to_glam(a.me.pos);
        let near = near_models(&models, me);
        if near.is_empty() {
            return heading;
        }
        let i = view.agents.iter().position(|x| x.me.id == a.me.id);
        let others = others_planned(&positions, i.unwrap_or(usize::MAX));
        let outcome =
            |h: f32| step_outcome(&self.planner, &self.params, me, speed, h, &near, &others);
        let want = outcome(heading);
        let psi = self.reference_heading(a);
        // Slots by distance from the waypoint direction: u₁ = 0, then ±1/8, ±2/8, …
        let half = EXPOSURE_HEADINGS / 2;
        let mut order: Vec<usize> = (0..EXPOSURE_HEADINGS).collect();
        order.sort_by_key(|&k| k.abs_diff(half));
        order
            .into_iter()
            .map(|k| exposure_heading(k, psi))
            .find(|&h| {
                let got = outcome(h);
                got.0 == want.0 && (got.1 - want.1).abs() < 1e-6
            })
            .unwrap_or(heading)
    }

    /// Where the team's agents stand (in `view.agents` order) and the one-step models of the
    /// enemies the tracks hold, against them (the exposure block's and the canonical labels').
    fn team_models(&self, view: &TeamView) -> (Vec<Vec2>, Vec<EnemyModel>) {
        let positions: Vec<Vec2> = view.agents.iter().map(|a| to_glam(a.me.pos)).collect();
        let models = enemy_models(
            &self.tracker,
            view.step,
            &positions,
            &self.planner,
            &self.params,
        );
        (positions, models)
    }

    /// The point agent `a`'s lower layer steers by when its subgoal is `goal`: `goal`, or under
    /// [`HrlSubgoals::FocusWaypoint`] with a focus, its ring slot round the focus.
    fn steer_goal(&self, a: &AgentView, goal: Vec2) -> Vec2 {
        match self.subgoals {
            HrlSubgoals::FocusWaypoint => self.focus_slot(a).unwrap_or(goal),
            _ => goal,
        }
    }

    /// Agent `a`'s ring slot round the team's focus (the focus itself within
    /// [`TEAM_SLOT_NEAR`]), moved to the nearest free point; `None` without a focus.
    fn focus_slot(&self, a: &AgentView) -> Option<Vec2> {
        self.focus.map(|t| {
            self.planner.nearest_free(slot_or_centre(
                to_glam(a.me.pos),
                t,
                a.me.id,
                self.scale,
                TEAM_SLOT_NEAR,
            ))
        })
    }

    /// The exposure block of the agent at `me` whose reference heading is `psi`
    /// ([`LowerLayout::Exposure`]), `others` the allies where they stand.
    fn exposure(
        &self,
        me: Vec2,
        psi: f32,
        models: &[EnemyModel],
        others: &[Vec2],
        out: &mut [f32],
    ) {
        let near = near_models(models, me);
        if near.is_empty() {
            return;
        }
        out[0] = 1.0;
        let speed = self.params.max_speed;
        for k in 0..EXPOSURE_HEADINGS {
            let heading = exposure_heading(k, psi);
            let (hit, taken) = step_outcome(
                &self.planner,
                &self.params,
                me,
                speed,
                heading,
                &near,
                others,
            );
            out[1 + 2 * k] = f32::from(u8::from(hit));
            out[2 + 2 * k] = taken.min(EXPOSURE_TAKEN_CAP);
        }
    }

    /// The engagement block of agent `a` whose reference heading is `psi`
    /// ([`LowerLayout::Engage`]).
    fn engagement(&self, a: &AgentView, psi: f32, out: &mut [f32]) {
        let me = to_glam(a.me.pos);
        let (r, half) = (self.params.attack_radius, 0.5 * self.params.attack_angle);
        for (slot, id) in self.encoder.enemy_slots(a).into_iter().enumerate() {
            let Some(e) = a.enemies.iter().find(|e| e.id == id) else {
                continue;
            };
            let p = to_glam(e.pos);
            let bearing = heading_of(p - me, a.me.heading) - psi;
            let s = &mut out[slot * ENGAGE_FEATURES..(slot + 1) * ENGAGE_FEATURES];
            s[0] = 1.0;
            s[1] = bearing.cos();
            s[2] = bearing.sin();
            s[3] = (me.distance(p) / r.max(1e-3)).min(4.0);
            s[4] = advantage(me, a.me.heading, p);
            s[5] = advantage(p, e.heading, me);
            s[6] = f32::from(u8::from(in_sector(me, a.me.heading, p, r, half)));
            s[7] = f32::from(u8::from(in_sector(p, e.heading, me, r, half)));
        }
    }

    /// Distance from agent `a` to its subgoal (0 without one).
    pub fn goal_distance(&self, a: &AgentView) -> f32 {
        self.assignment(a.me.id)
            .map_or(0.0, |s| s.goal.distance(to_glam(a.me.pos)))
    }

    /// The heading the lower layer's u₁ = 0 stands for: toward the agent's waypoint (its own
    /// heading when it has none or stands on it).
    pub fn reference_heading(&self, a: &AgentView) -> f32 {
        let me = to_glam(a.me.pos);
        match self.waypoints.get(a.me.id as usize).copied().flatten() {
            Some(w) => heading_of(w - me, a.me.heading),
            None => a.me.heading,
        }
    }

    /// The order in which the agents of `view` decide under [`LowerLayout::Intent`]: view
    /// indices, nearest to a known enemy first (ties and agents with no enemy known by index),
    /// as the Heuristic decides its agents.
    pub fn decision_order(&self, view: &TeamView) -> Vec<usize> {
        let team: Vec<Vec2> = view.agents.iter().map(|a| to_glam(a.me.pos)).collect();
        nearest_first(&team, self.tracker.tracks().iter().map(|t| t.pos))
    }

    /// Writes the intent block of agent `i` of `view` into its lower-observation `row`
    /// ([`LowerLayout::Intent`]; [`HrlRuntime::lower_obs`] ran on `view`): `decided` are the view
    /// indices of the allies decided before it, `actions` the actor outputs of the whole view
    /// (`2` per agent, view order; only the decided rows are read), `models` the enemies' one-step
    /// models this step.
    fn intent_block(
        &self,
        view: &TeamView,
        i: usize,
        decided: &[usize],
        actions: &[f32],
        models: &[EnemyModel],
        row: &mut [f32],
    ) {
        let out = &mut row[LOWER_INTENT_OFFSET..LOWER_DIM_INTENT];
        out.fill(0.0);
        let me = &view.agents[i];
        let p = to_glam(me.me.pos);
        let others = view.agents.len().saturating_sub(1).max(1);
        out[0] = decided.len() as f32 / others as f32;
        let mut near: Vec<usize> = decided.iter().copied().filter(|&j| j != i).collect();
        near.sort_by(|&a, &b| {
            let da = to_glam(view.agents[a].me.pos).distance_squared(p);
            let db = to_glam(view.agents[b].me.pos).distance_squared(p);
            da.total_cmp(&db).then(a.cmp(&b))
        });
        let step = (self.params.max_speed * self.params.dt).max(1e-6);
        let half = 0.5 * self.params.window_length.max(1e-3);
        for (slot, &j) in near.iter().take(K_INTENTS).enumerate() {
            let a = &view.agents[j];
            let from = to_glam(a.me.pos);
            let u = [actions[j * ACTION_DIM], actions[j * ACTION_DIM + 1]];
            let (speed, heading) = to_command(u, self.reference_heading(a), self.params.max_speed);
            let to = self.planner.cut_move(
                from,
                from + toolkit::geometry::unit(heading) * speed * self.params.dt,
            );
            let at = to_local(to_sdk(to - p), me.me.heading);
            let mv = to_local(to_sdk(to - from), me.me.heading);
            let hit = models
                .iter()
                .any(|m| m.hittable_from(to, heading, &self.params, &self.planner));
            let s = &mut out[1 + slot * INTENT_FEATURES..1 + (slot + 1) * INTENT_FEATURES];
            s[0] = 1.0;
            s[1] = at.x / half;
            s[2] = at.y / half;
            s[3] = mv.x / step;
            s[4] = mv.y / step;
            s[5] = f32::from(u8::from(hit));
        }
    }

    /// The actor outputs of every agent of `view` (`2` each, view order) under a sequential
    /// layout ([`LowerLayout::sequential`]): in [`HrlRuntime::decision_order`], each agent's
    /// intent block is written into its row of `rows` (the lower observations of
    /// [`HrlRuntime::lower_obs`]) from the outputs decided so far, then `act(i, row)` gives its
    /// output. Under any other layout `act` is called in view order on the rows as they are.
    pub fn act_in_order(
        &self,
        view: &TeamView,
        rows: &mut [f32],
        act: &mut dyn FnMut(usize, &[f32]) -> [f32; ACTION_DIM],
    ) -> Vec<f32> {
        let dim = self.lower_layout.dim();
        let k = view.agents.len();
        let mut actions = vec![0.0f32; k * ACTION_DIM];
        let sequential = self.lower_layout.sequential();
        let (order, models) = if sequential {
            (self.decision_order(view), self.team_models(view).1)
        } else {
            ((0..k).collect(), Vec::new())
        };
        for (done, &i) in order.iter().enumerate() {
            let row = &mut rows[i * dim..(i + 1) * dim];
            if sequential {
                self.intent_block(view, i, &order[..done], &actions, &models, row);
            }
            let u = act(i, row);
            actions[i * ACTION_DIM..(i + 1) * ACTION_DIM].copy_from_slice(&u);
        }
        actions
    }

    /// Commands for `view.agents` from lower-layer outputs (`2` per agent, same order; call
    /// [`HrlRuntime::lower_obs`] on the same view first), each declaring its task and subgoal.
    /// Speed `(u₀ + 1)/2 · max_speed`; heading `ψ_w + π·u₁` relative to the direction of the
    /// waypoint ψ_w (ours: u₁ = 0 heads along the planned path, the learned part is the
    /// deviation from it — avoidance, the angle of approach).
    pub fn commands(&self, view: &TeamView, actions: &[f32], out: &mut Vec<Command>) {
        out.clear();
        for (i, a) in view.agents.iter().enumerate() {
            let u = [actions[i * ACTION_DIM], actions[i * ACTION_DIM + 1]];
            let (speed, heading) = to_command(u, self.reference_heading(a), self.params.max_speed);
            let (task, subgoal) = match self.assignment(a.me.id) {
                Some(s) => (s.task, to_sdk(s.goal)),
                None => (Task::Search, a.me.pos),
            };
            out.push(Command {
                id: a.me.id,
                speed,
                heading,
                task,
                subgoal: if subgoal.x.is_finite() && subgoal.y.is_finite() {
                    subgoal
                } else {
                    Vec2f::new(a.me.pos.x, a.me.pos.y)
                },
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, AllyInfo, EnemyInfo, MapInfo, RVec};
    use std::f32::consts::PI;

    fn info() -> MatchInfo {
        MatchInfo {
            scale: 3,
            side: Side::Blue,
            seed: 5,
            params: Params::default(),
            map: MapInfo {
                width: 30.0,
                height: 20.0,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: Default::default(),
        }
    }

    fn agent(id: u32, x: f32, y: f32, heading: f32) -> AgentView {
        AgentView {
            me: AgentState {
                id,
                pos: Vec2f::new(x, y),
                vel: Vec2f::ZERO,
                heading,
            },
            task: Task::Search,
            subgoal: Vec2f::new(x, y),
            allies: RVec::new(),
            enemies: RVec::new(),
        }
    }

    fn enemy(id: u32, x: f32, y: f32, heading: f32) -> EnemyInfo {
        EnemyInfo {
            id,
            pos: Vec2f::new(x, y),
            vel: Vec2f::ZERO,
            heading,
        }
    }

    fn view(agents: Vec<AgentView>, intel: Vec<EnemyInfo>) -> TeamView {
        TeamView {
            step: 0,
            enemies_alive: intel.len() as u32,
            agents: agents.into_iter().collect(),
            intel: intel.into_iter().collect(),
        }
    }

    #[test]
    fn the_exposure_layout_scores_each_heading_on_the_enemy_model() {
        let mut rt = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Exposure);
        assert_eq!(rt.lower_layout().dim(), LOWER_DIM_EXPOSURE);
        assert_eq!(
            LowerLayout::from_dim(LOWER_DIM_EXPOSURE),
            Some(LowerLayout::Exposure)
        );
        // Agent 0 stands 0.8 m in front of a standing enemy that faces it; agent 1 is far from
        // every enemy.
        let (a, b) = (agent(0, 5.0, 5.0, 0.0), agent(1, 20.0, 15.0, 0.0));
        let intel = vec![enemy(4, 5.8, 5.0, PI)];
        let v = view(vec![a.clone(), b.clone()], intel);
        rt.observe(&v);
        rt.assign(&a, 0);
        rt.assign(&b, 0);
        let mut out = Vec::new();
        rt.lower_obs(&v, &mut out);
        assert_eq!(out.len(), 2 * LOWER_DIM_EXPOSURE);
        // The part before the block is the team layout's.
        let mut team = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Team);
        team.observe(&v);
        team.assign(&a, 0);
        team.assign(&b, 0);
        let mut base = Vec::new();
        team.lower_obs(&v, &mut base);
        for i in 0..2 {
            assert_eq!(
                out[i * LOWER_DIM_EXPOSURE..i * LOWER_DIM_EXPOSURE + LOWER_DIM_TEAM],
                base[i * LOWER_DIM_TEAM..(i + 1) * LOWER_DIM_TEAM]
            );
        }
        let block = &out[LOWER_EXPOSURE_OFFSET..LOWER_DIM_EXPOSURE];
        assert_eq!(block[0], 1.0, "an enemy is near");
        // The slots whose heading is nearest to the enemy's bearing (0) and to its opposite.
        let psi = rt.reference_heading(&a);
        let slot_heading = |k: usize| {
            plugins_sdk::wrap_angle(psi + PI * (-1.0 + 2.0 * k as f32 / EXPOSURE_HEADINGS as f32))
        };
        let nearest = |target: f32| {
            (0..EXPOSURE_HEADINGS)
                .min_by(|&x, &y| {
                    let dx = plugins_sdk::wrap_angle(slot_heading(x) - target).abs();
                    let dy = plugins_sdk::wrap_angle(slot_heading(y) - target).abs();
                    dx.total_cmp(&dy)
                })
                .expect("slots")
        };
        let (toward, away) = (nearest(0.0), nearest(PI));
        assert_eq!(block[1 + 2 * toward], 1.0, "stepping at it, it can be hit");
        assert_eq!(
            block[2 + 2 * toward],
            crate::shield::STATIC_EXPOSURE_WEIGHT,
            "and it covers me, never having moved"
        );
        assert_eq!(block[1 + 2 * away], 0.0, "stepping away, out of my range");
        assert!(block.iter().all(|x| (0.0..=EXPOSURE_TAKEN_CAP).contains(x)));
        // Far from every enemy the block is zeros.
        let far = &out[LOWER_DIM_EXPOSURE + LOWER_EXPOSURE_OFFSET..2 * LOWER_DIM_EXPOSURE];
        assert!(far.iter().all(|&x| x == 0.0), "{far:?}");
    }

    #[test]
    fn the_intent_layout_decides_nearest_first_and_shows_the_decided_moves() {
        let mut rt = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Intent);
        assert_eq!(
            LowerLayout::from_dim(LOWER_DIM_INTENT),
            Some(LowerLayout::Intent)
        );
        assert!(LowerLayout::Intent.sequential() && !LowerLayout::Team.sequential());
        // Agent 1 stands nearest the enemy, agent 0 next, agent 2 far away.
        let (a, b, c) = (
            agent(0, 5.0, 5.0, 0.0),
            agent(1, 6.0, 5.0, 0.0),
            agent(2, 20.0, 15.0, 0.0),
        );
        let v = view(
            vec![a.clone(), b.clone(), c.clone()],
            vec![enemy(4, 8.0, 5.0, PI)],
        );
        rt.observe(&v);
        for x in [&a, &b, &c] {
            rt.assign(x, 0);
        }
        assert_eq!(rt.decision_order(&v), vec![1, 0, 2]);
        let mut rows = Vec::new();
        rt.lower_obs(&v, &mut rows);
        let before = rows.clone();
        let mut seen: Vec<(usize, Vec<f32>)> = Vec::new();
        // Every agent goes full speed along its waypoint direction (u = (1, 0)).
        let acts = rt.act_in_order(&v, &mut rows, &mut |i, row| {
            seen.push((i, row[LOWER_INTENT_OFFSET..LOWER_DIM_INTENT].to_vec()));
            [1.0, 0.0]
        });
        assert_eq!(acts, vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 0, 2]);
        // The first to decide sees nobody decided; the second sees the first's move.
        assert!(seen[0].1.iter().all(|&x| x == 0.0), "{:?}", seen[0].1);
        let block = &seen[1].1;
        assert_eq!(block[0], 0.5, "one of the two others decided");
        assert_eq!(block[1], 1.0, "its slot is filled");
        let p = rt.params;
        let (speed, heading) = to_command([1.0, 0.0], rt.reference_heading(&b), p.max_speed);
        let to = to_glam(b.me.pos) + toolkit::geometry::unit(heading) * speed * p.dt;
        let at = to_local(to_sdk(to - to_glam(a.me.pos)), a.me.heading);
        let half = 0.5 * p.window_length;
        assert!((block[2] - at.x / half).abs() < 1e-5 && (block[3] - at.y / half).abs() < 1e-5);
        assert!((block[4].hypot(block[5]) - 1.0).abs() < 1e-4, "a full step");
        // The last sees both, the nearer first; the part before the block is the team layout's.
        assert_eq!(seen[2].1[0], 1.0);
        assert_eq!((seen[2].1[1], seen[2].1[1 + INTENT_FEATURES]), (1.0, 1.0));
        for i in 0..3 {
            let r = i * LOWER_DIM_INTENT..i * LOWER_DIM_INTENT + LOWER_INTENT_OFFSET;
            assert_eq!(rows[r.clone()], before[r]);
        }
    }

    #[test]
    fn the_canonical_heading_keeps_the_teachers_outcome_nearest_the_waypoint() {
        let mut rt = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Exposure);
        let (a, b) = (agent(0, 5.0, 5.0, 0.0), agent(1, 20.0, 15.0, 0.0));
        let v = view(vec![a.clone(), b.clone()], vec![enemy(4, 5.8, 5.0, PI)]);
        rt.observe(&v);
        rt.assign(&a, 0);
        rt.assign(&b, 0);
        let mut out = Vec::new();
        rt.lower_obs(&v, &mut out);
        let params = Params::default();
        let planner = Planner::new(&info().map, &params);
        let models = enemy_models(
            &rt.tracker,
            v.step,
            &[Vec2::new(5.0, 5.0), Vec2::new(20.0, 15.0)],
            &planner,
            &params,
        );
        let others = [Vec2::new(20.0, 15.0)];
        let outcome = |h: f32| {
            step_outcome(
                &planner,
                &params,
                Vec2::new(5.0, 5.0),
                2.0,
                h,
                &models,
                &others,
            )
        };
        let psi = rt.reference_heading(&a);
        let u1_of = |h: f32| plugins_sdk::wrap_angle(h - psi) / PI;
        for teacher in [0.3, -0.2, 2.0, PI - 0.1, -1.7] {
            let h = rt.canonical_heading(&v, &a, 2.0, teacher);
            let (got, want) = (outcome(h), outcome(teacher));
            assert_eq!(got.0, want.0, "teacher {teacher}: the same hit");
            assert!(
                (got.1 - want.1).abs() < 1e-6,
                "teacher {teacher}: the same hits taken"
            );
            // A slot heading, and no slot nearer the waypoint direction has that outcome.
            let k = ((u1_of(h) + 1.0) * EXPOSURE_HEADINGS as f32 / 2.0).round();
            assert!((u1_of(h) - (-1.0 + 2.0 * k / EXPOSURE_HEADINGS as f32)).abs() < 1e-4);
            for j in 0..EXPOSURE_HEADINGS {
                let u = -1.0 + 2.0 * j as f32 / EXPOSURE_HEADINGS as f32;
                if u.abs() + 1e-4 < u1_of(h).abs() {
                    let o = outcome(plugins_sdk::wrap_angle(psi + PI * u));
                    assert!(
                        o.0 != want.0 || (o.1 - want.1).abs() >= 1e-6,
                        "slot {j} is nearer"
                    );
                }
            }
        }
        // Far from every enemy the teacher's heading stands.
        assert_eq!(rt.canonical_heading(&v, &b, 2.0, 0.7), 0.7);
    }

    #[test]
    fn the_focus_waypoint_rule_steers_every_task_by_the_teams_focus() {
        // Agent 0 sees enemy 4 ahead and chases it; the team's focus is enemy 5, the intel enemy
        // nearest the centroid of agents 0 and 1.
        let mut a = agent(0, 5.0, 5.0, 0.0);
        a.enemies = vec![enemy(4, 6.5, 5.0, 0.0)].into_iter().collect();
        let b = agent(1, 5.0, 15.0, 0.0);
        let v = view(
            vec![a.clone(), b.clone()],
            vec![enemy(4, 6.5, 5.0, 0.0), enemy(5, 8.0, 10.0, 0.0)],
        );
        let mut focus = HrlRuntime::new(&info()).with_subgoals(HrlSubgoals::Focus);
        let mut steer = HrlRuntime::new(&info()).with_subgoals(HrlSubgoals::FocusWaypoint);
        let mut rows = [Vec::new(), Vec::new()];
        for (rt, out) in [&mut focus, &mut steer].into_iter().zip(&mut rows) {
            rt.observe(&v);
            rt.assign(&a, task_index(Task::Chase));
            rt.assign(&b, 0);
            rt.lower_obs(&v, out);
        }
        let chased = steer.assignment(0).expect("assigned");
        assert_eq!((chased.task, chased.target), (Task::Chase, Some(4)));
        assert_eq!(
            focus.assignment(0),
            steer.assignment(0),
            "the same task and subgoal"
        );
        let bearing = |p: Vec2| heading_of(p - Vec2::new(5.0, 5.0), 0.0);
        let slot = slot_or_centre(
            Vec2::new(5.0, 5.0),
            Vec2::new(8.0, 10.0),
            0,
            3,
            TEAM_SLOT_NEAR,
        );
        assert!((focus.reference_heading(&a) - bearing(Vec2::new(6.5, 5.0))).abs() < 1e-4);
        assert!((steer.reference_heading(&a) - bearing(slot)).abs() < 1e-4);
        // The subgoal slots still hold the chased enemy under both rules.
        let sub = LOWER_SUBGOAL_OFFSET..LOWER_SUBGOAL_OFFSET + 3;
        assert_eq!(rows[0][sub.clone()], rows[1][sub]);
        assert_eq!(
            "focus-waypoint".parse::<HrlSubgoals>(),
            Ok(HrlSubgoals::FocusWaypoint)
        );
        assert_eq!(
            serde_json::to_string(&HrlSubgoals::FocusWaypoint).expect("json"),
            "\"focus-waypoint\""
        );
    }

    #[test]
    fn masks_follow_what_is_visible() {
        let lone = agent(0, 5.0, 5.0, 0.0);
        assert_eq!(feasible(&lone), [true, false, false, false]);
        // An enemy behind me: escape allowed, chase not (Adv ≤ 0).
        let mut behind = agent(0, 5.0, 5.0, 0.0);
        behind.enemies.push(enemy(0, 3.0, 5.0, 0.0));
        assert_eq!(feasible(&behind), [true, true, false, false]);
        // In front: chase allowed too.
        let mut ahead = agent(0, 5.0, 5.0, 0.0);
        ahead.enemies.push(enemy(0, 7.0, 5.0, 0.0));
        assert_eq!(feasible(&ahead), [true, true, false, true]);
        // An ally declared chasing: support allowed; one declared searching is not enough.
        let mut mate = agent(0, 5.0, 5.0, 0.0);
        let ally = |task| AllyInfo {
            state: AgentState {
                id: 1,
                pos: Vec2f::new(6.0, 6.0),
                vel: Vec2f::ZERO,
                heading: 0.0,
            },
            task,
            subgoal: Vec2f::new(6.0, 6.0),
        };
        mate.allies.push(ally(Task::Search));
        assert!(!feasible(&mate)[2]);
        mate.allies[0] = ally(Task::Chase);
        assert!(feasible(&mate)[2]);
    }

    #[test]
    fn chase_picks_the_most_advantageous_enemy_not_the_nearest() {
        let mut a = agent(0, 5.0, 5.0, 0.0);
        // Nearest enemy faces me (margin 1 − 1 = 0); a farther one shows me its back (1 + 1).
        a.enemies.push(enemy(0, 6.0, 5.0, std::f32::consts::PI));
        a.enemies.push(enemy(1, 8.0, 5.0, 0.0));
        let (id, _, m) = chase_target(&a).expect("a target");
        assert_eq!(id, 1);
        assert!((m - 2.0).abs() < 1e-5);
    }

    #[test]
    fn each_task_maps_to_its_subgoal_and_infeasible_ones_fall_back_to_search() {
        let mut rt = HrlRuntime::new(&info());
        let mut a = agent(0, 5.0, 5.0, 0.0);
        a.enemies.push(enemy(7, 8.0, 6.0, 0.0));
        let v = view(vec![a.clone()], vec![enemy(7, 8.0, 6.0, 0.0)]);
        rt.observe(&v);
        rt.assign(&a, task_index(Task::Chase));
        let s = rt.assignment(0).expect("assigned");
        assert_eq!((s.task, s.target), (Task::Chase, Some(7)));
        assert_eq!(s.goal, Vec2::new(8.0, 6.0));
        // Search goes to the nearest predicted centre.
        rt.assign(&a, task_index(Task::Search));
        let s = rt.assignment(0).expect("assigned");
        assert_eq!(s.task, Task::Search);
        let centre = rt
            .prediction
            .nearest_centre(Vec2::new(5.0, 5.0))
            .expect("centre");
        assert_eq!(s.goal, centre);
        // Escape: farther than d4 from every centre.
        rt.assign(&a, task_index(Task::Escape));
        let s = rt.assignment(0).expect("assigned");
        assert_eq!(s.task, Task::Escape);
        for c in rt.prediction.centres() {
            assert!(c.distance(s.goal) > Params::default().escape_distance);
        }
        // Support with no ally to support: search instead.
        rt.assign(&a, task_index(Task::Support));
        assert_eq!(rt.assignment(0).map(|s| s.task), Some(Task::Search));
        // The chase subgoal follows the target.
        rt.assign(&a, task_index(Task::Chase));
        let mut moved = a.clone();
        moved.enemies[0].pos = Vec2f::new(9.0, 7.0);
        let v2 = view(vec![moved], vec![enemy(7, 9.0, 7.0, 0.0)]);
        rt.follow_targets(&v2);
        assert_eq!(rt.assignment(0).map(|s| s.goal), Some(Vec2::new(9.0, 7.0)));
    }

    #[test]
    fn the_chooser_never_sees_a_masked_task_chosen_and_windows_are_h_steps() {
        let mut rt = HrlRuntime::new(&info());
        let lone = agent(0, 5.0, 5.0, 0.0);
        let mut v = view(vec![lone], vec![enemy(0, 25.0, 5.0, 0.0)]);
        rt.observe(&v);
        let masked = |_: u32, _: &[f32], m: &[bool; TASK_COUNT]| {
            crate::dqn::masked_argmax(&[0.0, 5.0, 9.0, 7.0], m).unwrap_or(0)
        };
        let d = rt.decide_tasks(&v, &mut { masked });
        assert_eq!(d.len(), 1);
        assert_eq!(
            d[0].action, 0,
            "only search is allowed with nothing in view"
        );
        assert_eq!(
            d[0].obs[UPPER_MASK_OFFSET..UPPER_MASK_OFFSET + 4],
            [1.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(d[0].obs[UPPER_TASK_OFFSET..UPPER_TASK_OFFSET + 4], [0.0; 4]);
        for step in 1..5 {
            v.step = step;
            assert!(rt.decide_tasks(&v, &mut { masked }).is_empty());
        }
        v.step = 5;
        let d = rt.decide_tasks(&v, &mut { masked });
        assert_eq!(d.len(), 1);
        assert_eq!(
            d[0].obs[UPPER_TASK_OFFSET], 1.0,
            "own current task is observed"
        );
    }

    #[test]
    fn the_batched_greedy_choice_equals_one_agent_at_a_time() {
        let mut a = agent(0, 5.0, 5.0, 0.0);
        a.enemies.push(enemy(3, 7.0, 5.0, 0.0));
        let b = agent(1, 9.0, 15.0, 0.0);
        let v = view(vec![a, b], vec![enemy(3, 7.0, 5.0, 0.0)]);
        // Q favours chase, then support, escape, search (fixed, as a network would give).
        let prefs = [0.0, 1.0, 2.0, 3.0];
        let mut one = HrlRuntime::new(&info());
        one.observe(&v);
        one.decide_tasks(&v, &mut |_, _, m| {
            crate::dqn::masked_argmax(&prefs, m).unwrap_or(0)
        });
        let mut batch = HrlRuntime::new(&info());
        batch.observe(&v);
        batch.decide_tasks_greedy(&v, &mut |_, n| prefs.repeat(n));
        for id in [0, 1] {
            assert_eq!(one.assignment(id), batch.assignment(id));
        }
        assert_eq!(batch.assignment(0).map(|s| s.task), Some(Task::Chase));
        assert_eq!(batch.assignment(1).map(|s| s.task), Some(Task::Search));
    }

    #[test]
    fn the_engagement_block_says_who_faces_whom_in_the_action_frame() {
        let mut rt = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Engage);
        assert_eq!(rt.lower_layout().dim(), LOWER_DIM_ENGAGE);
        assert_eq!(LowerLayout::from_dim(LOWER_DIM), Some(LowerLayout::Paper));
        assert_eq!(
            LowerLayout::from_dim(LOWER_DIM_ENGAGE),
            Some(LowerLayout::Engage)
        );
        assert_eq!(LowerLayout::from_dim(LOWER_DIM + 1), None);
        // I head east; the enemy 0.8 m north of me faces me (heading south): it can shoot me, I
        // cannot shoot it; my subgoal (search) lies east, so the enemy's bearing from the
        // reference heading is +90°.
        let mut a = agent(0, 5.0, 5.0, 0.0);
        a.enemies.push(enemy(4, 5.0, 5.8, -PI / 2.0));
        let v = view(vec![a.clone()], vec![enemy(4, 5.0, 5.8, -PI / 2.0)]);
        rt.observe(&v);
        rt.assigned[0] = Some(Assignment {
            task: Task::Search,
            target: None,
            goal: Vec2::new(15.0, 5.0),
        });
        let mut out = Vec::new();
        rt.lower_obs(&v, &mut out);
        assert_eq!(out.len(), LOWER_DIM_ENGAGE);
        let s = &out[LOWER_ENGAGE_OFFSET..LOWER_ENGAGE_OFFSET + ENGAGE_FEATURES];
        let r = Params::default().attack_radius;
        let want = [1.0, 0.0, 1.0, 0.8 / r, 0.0, 1.0, 0.0, 1.0];
        for (k, (x, y)) in s.iter().zip(want).enumerate() {
            assert!((x - y).abs() < 1e-5, "feature {k}: {s:?}");
        }
        // Empty slots stay zero; the paper's part is the paper's layout.
        assert!(
            out[LOWER_ENGAGE_OFFSET + ENGAGE_FEATURES..]
                .iter()
                .all(|&x| x == 0.0)
        );
        let mut paper = HrlRuntime::new(&info());
        paper.observe(&v);
        paper.assigned[0] = rt.assigned[0];
        let mut base = Vec::new();
        paper.lower_obs(&v, &mut base);
        assert_eq!(base[..], out[..LOWER_DIM]);
    }

    #[test]
    fn the_team_layout_appends_the_drl_team_block() {
        use crate::drl::{DrlFeatures, DrlInput};
        let mut rt = HrlRuntime::new(&info()).with_lower_layout(LowerLayout::Team);
        assert_eq!(rt.lower_layout().dim(), LOWER_DIM_TEAM);
        assert_eq!(
            LowerLayout::from_dim(LOWER_DIM_TEAM),
            Some(LowerLayout::Team)
        );
        let (a, b) = (agent(0, 5.0, 5.0, 0.3), agent(1, 6.0, 8.0, -0.2));
        let intel = vec![enemy(4, 15.0, 6.0, 3.0), enemy(5, 17.0, 12.0, 2.5)];
        let v = view(vec![a.clone(), b.clone()], intel);
        rt.observe(&v);
        rt.assign(&a, 0);
        rt.assign(&b, 0);
        let mut out = Vec::new();
        rt.lower_obs(&v, &mut out);
        assert_eq!(out.len(), 2 * LOWER_DIM_TEAM);
        // The block is the DRL's team block, row by row; the paper's part is unchanged.
        let drl = DrlCodec::with_input(
            &info().map,
            &Params::default(),
            3,
            DrlInput {
                features: DrlFeatures::Team,
                ..DrlInput::default()
            },
        );
        let mut team = Vec::new();
        drl.observe(&v, &mut team);
        let d = drl.obs_dim();
        let mut paper = HrlRuntime::new(&info());
        paper.observe(&v);
        paper.assign(&a, 0);
        paper.assign(&b, 0);
        let mut base = Vec::new();
        paper.lower_obs(&v, &mut base);
        for i in 0..2 {
            let row = &out[i * LOWER_DIM_TEAM..(i + 1) * LOWER_DIM_TEAM];
            assert_eq!(row[..LOWER_DIM], base[i * LOWER_DIM..(i + 1) * LOWER_DIM]);
            assert_eq!(row[LOWER_TEAM_OFFSET..], team[i * d + OBS_DIM..(i + 1) * d]);
            assert_eq!(
                row[LOWER_TEAM_OFFSET], 1.0,
                "the nearest intel slot is filled"
            );
        }
    }

    #[test]
    fn the_focus_rule_stages_search_round_the_teams_focus_and_follows_it() {
        let a = agent(0, 5.0, 5.0, 0.0);
        let far = view(vec![a.clone()], vec![enemy(4, 20.0, 10.0, 0.0)]);
        let mut paper = HrlRuntime::new(&info());
        let mut focus = HrlRuntime::new(&info()).with_subgoals(HrlSubgoals::Focus);
        assert_eq!(focus.subgoals(), HrlSubgoals::Focus);
        for rt in [&mut paper, &mut focus] {
            rt.observe(&far);
            rt.assign(&a, 0);
        }
        let slot = |e: Vec2| slot_or_centre(Vec2::new(5.0, 5.0), e, 0, 3, TEAM_SLOT_NEAR);
        let g = focus.assignment(0).expect("assigned").goal;
        assert!(g.distance(slot(Vec2::new(20.0, 10.0))) < 1e-4, "{g}");
        assert!(paper.assignment(0).expect("assigned").goal.distance(g) > 0.1);
        // The staging point moves with the focus enemy; the paper's search goal stays put.
        let moved = view(vec![a.clone()], vec![enemy(4, 18.0, 14.0, 0.0)]);
        let before = paper.assignment(0).expect("assigned").goal;
        for rt in [&mut paper, &mut focus] {
            rt.observe(&moved);
            rt.follow_targets(&moved);
        }
        let g = focus.assignment(0).expect("assigned").goal;
        assert!(g.distance(slot(Vec2::new(18.0, 14.0))) < 1e-4, "{g}");
        assert_eq!(paper.assignment(0).expect("assigned").goal, before);
        // Following a view not yet observed (the trainer's next view) uses that view's focus.
        let again = view(vec![a.clone()], vec![enemy(4, 16.0, 3.0, 0.0)]);
        focus.follow_targets(&again);
        let g = focus.assignment(0).expect("assigned").goal;
        assert!(g.distance(slot(Vec2::new(16.0, 3.0))) < 1e-4, "{g}");
        // Without intel the focus rule searches as the paper's does.
        let none = view(vec![a.clone()], Vec::new());
        let mut blind = HrlRuntime::new(&info()).with_subgoals(HrlSubgoals::Focus);
        let mut blind_paper = HrlRuntime::new(&info());
        for rt in [&mut blind, &mut blind_paper] {
            rt.observe(&none);
            rt.assign(&a, 0);
        }
        assert_eq!(blind.assignment(0), blind_paper.assignment(0));
        assert_eq!("focus".parse::<HrlSubgoals>(), Ok(HrlSubgoals::Focus));
        assert!("near".parse::<HrlSubgoals>().is_err());
    }

    #[test]
    fn lower_observation_carries_waypoint_task_and_subgoal() {
        let mut rt = HrlRuntime::new(&info());
        let a = agent(0, 5.0, 5.0, 0.0);
        let v = view(vec![a.clone()], vec![enemy(0, 15.0, 5.0, 0.0)]);
        rt.observe(&v);
        rt.assign(&a, 0);
        let mut out = Vec::new();
        rt.lower_obs(&v, &mut out);
        assert_eq!(out.len(), LOWER_DIM);
        assert_eq!(out[LOWER_TASK_OFFSET], 1.0);
        let g = rt.assignment(0).expect("assigned").goal;
        assert!(
            (out[LOWER_SUBGOAL_OFFSET + 2] - g.distance(Vec2::new(5.0, 5.0)) / 10.0).abs() < 1e-5
        );
        // Empty field: the waypoint is the subgoal itself.
        assert!((out[crate::obs::GOAL_OFFSET + 2] - out[LOWER_SUBGOAL_OFFSET + 2]).abs() < 1e-5);
        let mut cmds = Vec::new();
        rt.commands(&v, &[1.0, 0.0], &mut cmds);
        assert_eq!(cmds[0].task, Task::Search);
        assert_eq!(cmds[0].subgoal, to_sdk(g));
        assert_eq!(cmds[0].speed, 2.0);
    }
}
