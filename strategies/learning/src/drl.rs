//! The single-layer DRL strategy (SPEC §8, "DRL"): the shared MADDPG actor maps each agent's
//! observation straight to speed and heading. Used by the trainer (with exploration noise) and
//! by the `drl` plugin (deterministic), so both encode and decode identically.
//!
//! - Observation: [`crate::obs`] with the goal slot set from the nearest enemy in the team's intel
//!   (SPEC §3; in the default `global` mode every living enemy), so an agent knows where to go
//!   even when no enemy is inside its own 5 m window: that enemy's position itself
//!   ([`DrlGoal::Enemy`], the paper's), the first waypoint of the static-map planner's path to
//!   it ([`DrlGoal::Waypoint`], ours: the cue for which way round an obstacle, the same the HRL
//!   lower layer gets), or that waypoint toward the enemy nearest the team's centroid
//!   ([`DrlGoal::Focus`]). A model's manifest records which one it was trained with.
//! - Declared task: `Chase` when an enemy is inside the agent's window, else `Search`; declared
//!   subgoal: the point it is heading to, `p + h·δt·v` with the commanded velocity (SPEC §5).
//! - Feature set ([`DrlFeatures`]): the base observation alone ([`DrlFeatures::Base`], the
//!   paper's), or followed by a team block of [`TEAM_DIM`] floats ([`DrlFeatures::Team`], ours):
//!   what the Heuristic teacher decides from and a per-agent window does not hold — the
//!   [`K_INTEL`] nearest enemies of the team intel with their headings, the team's centroid,
//!   the agent's own ring slot around the team's focus enemy, and the head counts. A model's
//!   manifest records which one it was trained with (`drl_features`).
//! - Action reference ([`DrlAction`]): the heading output u₁ is relative to the agent's own
//!   heading ([`DrlAction::Own`], the paper's), or to the direction of its goal slot's point
//!   ([`DrlAction::Goal`], ours, as the HRL lower layer's is to its waypoint: with a planner
//!   goal slot u₁ = 0 follows the planned path round the obstacles), or as that but toward the
//!   nearest enemy in view in contact ([`DrlAction::Face`]). Recorded as `drl_action`.
//! - Critic-only features (training): the [`K_INTEL`] nearest enemies of the team intel in the
//!   agent's frame, plus the living fractions of both teams.

use plugins_sdk::{AgentView, Command, EnemyInfo, MapInfo, Params, Task, TeamView, Vec2f};
use serde::{Deserialize, Serialize};
use toolkit::geometry::{to_glam, to_sdk};
use toolkit::planner::Planner;
use toolkit::team::slot_or_centre;

use crate::action::{ACTION_DIM, to_command};
use crate::obs::{GOAL_SCALE, OBS_DIM, ObsEncoder, to_local};

/// `ALL`, `name` and `FromStr` of a choice enum whose variants have command-line names.
macro_rules! named_choices {
    ($ty:ident, $what:literal, [$($variant:ident => $name:literal),+ $(,)?]) => {
        impl $ty {
            /// Every choice, the default first.
            pub const ALL: [$ty; [$($name),+].len()] = [$($ty::$variant),+];

            /// The name used on the command line and in manifests.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::str::FromStr for $ty {
            type Err = String;

            /// The choice of that name (`name`); the error lists the choices.
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $crate::drl::parse_choice(s, &$ty::ALL, $ty::name, $what)
            }
        }
    };
}
// Re-exported for the HRL's choices (`crate::hrl`, built with the `burn` feature only).
#[cfg(feature = "burn")]
pub(crate) use named_choices;

/// The choice among `all` whose [`name`](DrlGoal::name) is `s`; the error names `what` and
/// lists the choices.
pub(crate) fn parse_choice<T: Copy>(
    s: &str,
    all: &[T],
    name: fn(T) -> &'static str,
    what: &str,
) -> Result<T, String> {
    all.iter().copied().find(|c| name(*c) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|c| name(*c)).collect();
        format!("unknown {what} {s:?}: expected one of {}", names.join(", "))
    })
}

/// Intel enemies in the critic-only features.
pub const K_INTEL: usize = 4;
/// Floats per intel slot: mask, offset (2), relative velocity (2).
pub const INTEL_FEATURES: usize = 5;
/// Width of the critic-only features.
pub const EXTRA_DIM: usize = K_INTEL * INTEL_FEATURES + 2;
/// Intel offsets are divided by this, m.
pub const INTEL_SCALE: f32 = 10.0;
/// Floats per intel slot of the team block: mask, offset (2), relative velocity (2), cos and
/// sin of its heading − ψ.
pub const TEAM_INTEL_FEATURES: usize = 7;
/// Offset, inside the team block, of the centroid's offset (2 floats).
pub const TEAM_CENTROID_OFFSET: usize = K_INTEL * TEAM_INTEL_FEATURES;
/// Offset, inside the team block, of the ring slot: mask, offset (2).
pub const TEAM_SLOT_OFFSET: usize = TEAM_CENTROID_OFFSET + 2;
/// Offset, inside the team block, of the counts: living team-mates / N, ahead in numbers (0/1).
pub const TEAM_COUNT_OFFSET: usize = TEAM_SLOT_OFFSET + 3;
/// Width of the team block of [`DrlFeatures::Team`].
pub const TEAM_DIM: usize = TEAM_COUNT_OFFSET + 2;
/// Within this distance of the focus enemy the ring slot is the enemy itself, m (the
/// Heuristic's `SLOT_NEAR`).
pub const TEAM_SLOT_NEAR: f32 = 3.0;

/// Which features the DRL actor sees (recorded in a model's manifest as `drl_features`; a
/// manifest without it means [`DrlFeatures::Base`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DrlFeatures {
    /// The base observation of [`crate::obs`] alone (the paper's).
    #[default]
    Base,
    /// The base observation followed by the team block ([`TEAM_DIM`] floats): the
    /// [`K_INTEL`] nearest intel enemies (mask, offset / [`INTEL_SCALE`], relative velocity /
    /// max speed, cos and sin of heading − ψ), the team centroid's offset / `GOAL_SCALE`, the
    /// agent's ring slot around the intel enemy nearest the centroid (mask, offset /
    /// `GOAL_SCALE`; the enemy itself within [`TEAM_SLOT_NEAR`]), living team-mates / N and
    /// whether the team is ahead in numbers. All offsets in the agent's own frame.
    Team,
}

impl DrlFeatures {
    /// Width of the actor's input with these features.
    pub fn obs_dim(self) -> usize {
        match self {
            DrlFeatures::Base => OBS_DIM,
            DrlFeatures::Team => OBS_DIM + TEAM_DIM,
        }
    }
}

named_choices!(DrlFeatures, "feature set", [Base => "base", Team => "team"]);

/// What the DRL actor's heading output is relative to (recorded in a model's manifest as
/// `drl_action`; a manifest without it means [`DrlAction::Own`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DrlAction {
    /// The agent's own heading (the paper's: u₁ = 0 keeps the course).
    #[default]
    Own,
    /// The direction from the agent to its goal slot's point (its own heading without one):
    /// u₁ = 0 heads for the goal, along the planned path with a planner goal slot.
    Goal,
    /// As [`DrlAction::Goal`] with no enemy in the agent's view; with one, the direction to
    /// the nearest enemy in view (u₁ = 0 faces it, as the teacher's first candidate move does).
    Face,
}

named_choices!(DrlAction, "action reference", [Own => "own", Goal => "goal", Face => "face"]);

/// What the DRL actor's input and output stand for beyond the fixed base layout: its goal
/// slot, its feature set and its heading reference (all recorded in a model's manifest).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct DrlInput {
    /// What the goal slot holds.
    pub goal: DrlGoal,
    /// Which features follow the base observation.
    pub features: DrlFeatures,
    /// What the heading output is relative to.
    pub action: DrlAction,
}

impl DrlInput {
    /// The input with goal slot `goal`, the base features and the own-heading reference (the
    /// shipped models').
    pub fn goal(goal: DrlGoal) -> Self {
        Self {
            goal,
            ..Self::default()
        }
    }

    /// Width of one agent's input row.
    pub fn obs_dim(self) -> usize {
        self.features.obs_dim()
    }
}

/// What the goal slot of the DRL observation holds (recorded in a model's manifest as
/// `drl_goal`; a manifest without it means [`DrlGoal::Enemy`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DrlGoal {
    /// The nearest intel enemy's position, in a straight line (the paper's).
    #[default]
    Enemy,
    /// The first waypoint of the static-map planner's shortest path to the nearest intel enemy
    /// (the enemy itself when the way is clear).
    Waypoint,
    /// As [`DrlGoal::Waypoint`], toward the intel enemy nearest the centroid of the team's
    /// living agents: one focus for the whole team, as the Heuristic approaches.
    Focus,
}

named_choices!(DrlGoal, "goal slot", [Enemy => "enemy", Waypoint => "waypoint", Focus => "focus"]);

/// Encodes team views and decodes actor outputs for one match.
#[derive(Clone, Debug)]
pub struct DrlCodec {
    /// The observation encoder of the match.
    pub encoder: ObsEncoder,
    params: Params,
    scale: u32,
    goal: DrlGoal,
    features: DrlFeatures,
    action: DrlAction,
    /// The planner of [`DrlGoal::Waypoint`] and [`DrlGoal::Focus`] (`None`: [`DrlGoal::Enemy`]).
    planner: Option<Planner>,
}

/// The centroid of the team's living agents (the origin for none).
fn centroid(view: &TeamView) -> Vec2f {
    let n = view.agents.len().max(1) as f32;
    view.agents
        .iter()
        .fold(Vec2f::new(0.0, 0.0), |c, x| c + x.me.pos * (1.0 / n))
}

/// The centroid of the team's living agents and the intel enemy nearest it (the team's focus,
/// `None` without intel).
pub(crate) fn team_focus(view: &TeamView) -> (Vec2f, Option<Vec2f>) {
    let c = centroid(view);
    (c, nearest_enemy(&view.intel, c).map(|e| e.pos))
}

/// The intel enemies nearest `p` first, ties by id.
fn intel_by_distance(intel: &[EnemyInfo], p: Vec2f) -> Vec<&EnemyInfo> {
    let mut v: Vec<&EnemyInfo> = intel.iter().collect();
    v.sort_by(|x, y| {
        x.pos
            .distance(p)
            .total_cmp(&y.pos.distance(p))
            .then(x.id.cmp(&y.id))
    });
    v
}

/// The nearest intel enemy to `p`, ties by id.
fn nearest_enemy(intel: &[EnemyInfo], p: Vec2f) -> Option<&EnemyInfo> {
    intel.iter().min_by(|a, b| {
        let (da, db) = (a.pos.distance(p), b.pos.distance(p));
        da.total_cmp(&db).then(a.id.cmp(&b.id))
    })
}

impl DrlCodec {
    /// A codec for a match on `map` with `params` at scale N, goal slot [`DrlGoal::Enemy`].
    pub fn new(map: &MapInfo, params: &Params, scale: u32) -> Self {
        Self::with_goal(map, params, scale, DrlGoal::Enemy)
    }

    /// A codec whose goal slot holds `goal`, base features.
    pub fn with_goal(map: &MapInfo, params: &Params, scale: u32, goal: DrlGoal) -> Self {
        Self::with_input(map, params, scale, DrlInput::goal(goal))
    }

    /// A codec for the actor input `input` (goal slot and feature set).
    pub fn with_input(map: &MapInfo, params: &Params, scale: u32, input: DrlInput) -> Self {
        let goal = input.goal;
        Self {
            encoder: ObsEncoder::new(map, params, scale),
            params: *params,
            scale,
            goal,
            features: input.features,
            action: input.action,
            planner: (goal != DrlGoal::Enemy).then(|| Planner::new(map, params)),
        }
    }

    /// What the goal slot holds.
    pub fn goal_kind(&self) -> DrlGoal {
        self.goal
    }

    /// The goal slot and feature set of this codec.
    pub fn input(&self) -> DrlInput {
        DrlInput {
            goal: self.goal,
            features: self.features,
            action: self.action,
        }
    }

    /// The heading that u₁ = 0 stands for for agent `a` ([`DrlAction`]).
    pub fn reference_heading(&self, view: &TeamView, a: &AgentView) -> f32 {
        let goal = match self.action {
            DrlAction::Own => None,
            DrlAction::Goal | DrlAction::Face => self.goal(view, a),
        };
        self.reference_for(a, goal)
    }

    /// [`DrlCodec::reference_heading`] for agent `a` whose goal is `goal` (as
    /// [`DrlCodec::goal`] gives it).
    pub fn reference_for(&self, a: &AgentView, goal: Option<Vec2f>) -> f32 {
        let psi = a.me.heading;
        let toward = |p: Vec2f| toolkit::geometry::heading_of(to_glam(p - a.me.pos), psi);
        if self.action == DrlAction::Face {
            let nearest = a.enemies.iter().min_by(|x, y| {
                x.pos
                    .distance(a.me.pos)
                    .total_cmp(&y.pos.distance(a.me.pos))
                    .then(x.id.cmp(&y.id))
            });
            if let Some(e) = nearest {
                return toward(e.pos);
            }
        }
        match (self.action, goal) {
            (DrlAction::Goal | DrlAction::Face, Some(g)) => toward(g),
            _ => psi,
        }
    }

    /// The goal of every living agent ([`DrlCodec::goal`]) into `out`, in `view.agents` order:
    /// computed once a step, for [`DrlCodec::observe_with`] and [`DrlCodec::commands_with`].
    pub fn goals(&self, view: &TeamView, out: &mut Vec<Option<Vec2f>>) {
        out.clear();
        out.extend(view.agents.iter().map(|a| self.goal(view, a)));
    }

    /// Width of one agent's row of [`DrlCodec::observe`].
    pub fn obs_dim(&self) -> usize {
        self.features.obs_dim()
    }

    /// The goal fed to agent `a` ([`DrlGoal`]): the nearest enemy of the team intel, or the
    /// planner's next waypoint toward it or toward the enemy nearest the team's centroid;
    /// `None` without intel.
    pub fn goal(&self, view: &TeamView, a: &AgentView) -> Option<Vec2f> {
        let from = match self.goal {
            DrlGoal::Focus => centroid(view),
            DrlGoal::Enemy | DrlGoal::Waypoint => a.me.pos,
        };
        let enemy = nearest_enemy(&view.intel, from)?.pos;
        Some(match &self.planner {
            Some(p) => to_sdk(p.next_waypoint(to_glam(a.me.pos), to_glam(enemy))),
            None => enemy,
        })
    }

    /// Observations of every living agent, row by row in `view.agents` order
    /// ([`DrlCodec::obs_dim`] floats a row).
    pub fn observe(&self, view: &TeamView, out: &mut Vec<f32>) {
        let mut goals = Vec::with_capacity(view.agents.len());
        self.goals(view, &mut goals);
        self.observe_with(view, &goals, out);
    }

    /// [`DrlCodec::observe`] with the agents' goals already computed ([`DrlCodec::goals`]).
    pub fn observe_with(&self, view: &TeamView, goals: &[Option<Vec2f>], out: &mut Vec<f32>) {
        let d = self.obs_dim();
        out.clear();
        out.resize(view.agents.len() * d, 0.0);
        let team = (self.features == DrlFeatures::Team).then(|| team_focus(view));
        for (i, a) in view.agents.iter().enumerate() {
            let goal = goals[i];
            let row = &mut out[i * d..(i + 1) * d];
            self.encoder
                .encode(a, goal, view.enemies_alive, &mut row[..OBS_DIM]);
            if let Some((c, focus)) = team {
                self.team_block(view, a, c, focus, &mut row[OBS_DIM..]);
            }
        }
    }

    /// The team block of [`DrlFeatures::Team`] for agent `a` into `out` ([`TEAM_DIM`] floats,
    /// zeroed by the caller): `c` is the team's centroid, `focus` the intel enemy nearest it
    /// ([`team_focus`]). Also the team block of the HRL's lower layout `team`.
    pub(crate) fn team_block(
        &self,
        view: &TeamView,
        a: &AgentView,
        c: Vec2f,
        focus: Option<Vec2f>,
        out: &mut [f32],
    ) {
        let (p, psi) = (a.me.pos, a.me.heading);
        let n = self.scale.max(1) as f32;
        for (s, e) in intel_by_distance(&view.intel, p)
            .into_iter()
            .take(K_INTEL)
            .enumerate()
        {
            let f = &mut out[s * TEAM_INTEL_FEATURES..(s + 1) * TEAM_INTEL_FEATURES];
            self.intel_slot(a, e, f);
            f[5] = (e.heading - psi).cos();
            f[6] = (e.heading - psi).sin();
        }
        let d = to_local(c - p, psi);
        out[TEAM_CENTROID_OFFSET] = d.x / GOAL_SCALE;
        out[TEAM_CENTROID_OFFSET + 1] = d.y / GOAL_SCALE;
        if let Some(t) = focus {
            let slot = slot_or_centre(to_glam(p), to_glam(t), a.me.id, self.scale, TEAM_SLOT_NEAR);
            let d = to_local(to_sdk(slot) - p, psi);
            out[TEAM_SLOT_OFFSET] = 1.0;
            out[TEAM_SLOT_OFFSET + 1] = d.x / GOAL_SCALE;
            out[TEAM_SLOT_OFFSET + 2] = d.y / GOAL_SCALE;
        }
        out[TEAM_COUNT_OFFSET] = view.agents.len() as f32 / n;
        out[TEAM_COUNT_OFFSET + 1] = if view.agents.len() > view.enemies_alive as usize {
            1.0
        } else {
            0.0
        };
    }

    /// The first [`INTEL_FEATURES`] floats of an intel slot of agent `a` holding enemy `e`:
    /// mask, offset / [`INTEL_SCALE`], relative velocity / max speed, in `a`'s frame.
    fn intel_slot(&self, a: &AgentView, e: &EnemyInfo, f: &mut [f32]) {
        let d = to_local(e.pos - a.me.pos, a.me.heading);
        let v = to_local(e.vel - a.me.vel, a.me.heading);
        f[0] = 1.0;
        f[1] = d.x / INTEL_SCALE;
        f[2] = d.y / INTEL_SCALE;
        f[3] = v.x / self.params.max_speed;
        f[4] = v.y / self.params.max_speed;
    }

    /// Critic-only features of every living agent, row by row in `view.agents` order.
    pub fn extra(&self, view: &TeamView, out: &mut Vec<f32>) {
        out.clear();
        out.resize(view.agents.len() * EXTRA_DIM, 0.0);
        let n = self.scale.max(1) as f32;
        for (i, a) in view.agents.iter().enumerate() {
            let row = &mut out[i * EXTRA_DIM..(i + 1) * EXTRA_DIM];
            for (s, e) in intel_by_distance(&view.intel, a.me.pos)
                .into_iter()
                .take(K_INTEL)
                .enumerate()
            {
                self.intel_slot(a, e, &mut row[s * INTEL_FEATURES..(s + 1) * INTEL_FEATURES]);
            }
            row[K_INTEL * INTEL_FEATURES] = view.agents.len() as f32 / n;
            row[K_INTEL * INTEL_FEATURES + 1] = view.enemies_alive as f32 / n;
        }
    }

    /// The ally-slot occupants of every living agent as agent ids (−1 for empty), row by row,
    /// `k` per agent.
    pub fn ally_slots(&self, view: &TeamView, k: usize) -> Vec<i32> {
        let mut out = vec![-1; view.agents.len() * k];
        for (i, a) in view.agents.iter().enumerate() {
            for (s, id) in self.encoder.ally_slots(a).into_iter().take(k).enumerate() {
                out[i * k + s] = id as i32;
            }
        }
        out
    }

    /// Commands for `view.agents` from actor outputs (`2` per agent, same order): speed
    /// `(u₀ + 1)/2 · max_speed`, heading [`DrlCodec::reference_heading`] `+ π·u₁`.
    pub fn commands(&self, view: &TeamView, actions: &[f32], out: &mut Vec<Command>) {
        let mut goals = Vec::new();
        if self.action != DrlAction::Own {
            self.goals(view, &mut goals);
        } else {
            goals.resize(view.agents.len(), None);
        }
        self.commands_with(view, &goals, actions, out);
    }

    /// [`DrlCodec::commands`] with the agents' goals already computed ([`DrlCodec::goals`]).
    pub fn commands_with(
        &self,
        view: &TeamView,
        goals: &[Option<Vec2f>],
        actions: &[f32],
        out: &mut Vec<Command>,
    ) {
        out.clear();
        let h = self.params.subtask_steps.max(1) as f32;
        for (i, a) in view.agents.iter().enumerate() {
            let u = [actions[i * ACTION_DIM], actions[i * ACTION_DIM + 1]];
            let (speed, heading) =
                to_command(u, self.reference_for(a, goals[i]), self.params.max_speed);
            let v = Vec2f::new(heading.cos(), heading.sin()) * speed;
            let task = if a.enemies.is_empty() {
                Task::Search
            } else {
                Task::Chase
            };
            out.push(Command {
                id: a.me.id,
                speed,
                heading,
                task,
                subgoal: a.me.pos + v * (h * self.params.dt),
            });
        }
    }

    /// Distance from agent `a` to the nearest intel enemy (`None` without intel).
    pub fn enemy_distance(&self, view: &TeamView, a: &AgentView) -> Option<f32> {
        nearest_enemy(&view.intel, a.me.pos).map(|e| e.pos.distance(a.me.pos))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, RVec};

    /// A 30 × 20 m field without obstacles.
    fn open_map() -> MapInfo {
        MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        }
    }

    /// [`open_map`] with a wall between agent 0 of [`team`] at (2, 5) and the enemy at (10, 5).
    fn walled_map() -> MapInfo {
        let mut rects = RVec::new();
        rects.push(plugins_sdk::Rect {
            min: Vec2f::new(5.0, 2.0),
            max: Vec2f::new(6.0, 8.0),
        });
        MapInfo {
            rects,
            ..open_map()
        }
    }

    fn team() -> TeamView {
        let agent = |id: u32, x: f32| AgentView {
            me: AgentState {
                id,
                pos: Vec2f::new(x, 5.0),
                vel: Vec2f::ZERO,
                heading: 0.0,
            },
            task: Task::Search,
            subgoal: Vec2f::new(x, 5.0),
            allies: RVec::new(),
            enemies: RVec::new(),
        };
        TeamView {
            step: 0,
            agents: vec![agent(0, 2.0), agent(2, 4.0)].into_iter().collect(),
            intel: vec![
                EnemyInfo {
                    id: 0,
                    pos: Vec2f::new(20.0, 5.0),
                    vel: Vec2f::ZERO,
                    heading: 3.0,
                },
                EnemyInfo {
                    id: 1,
                    pos: Vec2f::new(10.0, 5.0),
                    vel: Vec2f::ZERO,
                    heading: 3.0,
                },
            ]
            .into_iter()
            .collect(),
            enemies_alive: 2,
        }
    }

    #[test]
    fn goal_is_the_nearest_intel_enemy_and_commands_declare_the_heading_point() {
        let map = open_map();
        let c = DrlCodec::new(&map, &Params::default(), 2);
        let v = team();
        assert_eq!(c.goal(&v, &v.agents[0]), Some(Vec2f::new(10.0, 5.0)));
        let mut obs = Vec::new();
        c.observe(&v, &mut obs);
        assert_eq!(obs.len(), 2 * OBS_DIM);
        // Goal 8 m straight ahead for agent 0.
        assert!((obs[crate::obs::GOAL_OFFSET] - 0.8).abs() < 1e-6);
        let mut extra = Vec::new();
        c.extra(&v, &mut extra);
        assert_eq!(extra.len(), 2 * EXTRA_DIM);
        assert_eq!(extra[0], 1.0);
        assert!((extra[1] - 0.8).abs() < 1e-6, "nearest intel first");
        let mut cmds = Vec::new();
        // Full speed, keep heading.
        c.commands(&v, &[1.0, 0.0, -1.0, 0.0], &mut cmds);
        assert_eq!(cmds[0].speed, 2.0);
        assert!((cmds[0].subgoal.x - 3.0).abs() < 1e-6, "2 + h·δt·2 = 3");
        assert_eq!(cmds[1].speed, 0.0);
        assert_eq!(cmds[1].subgoal, Vec2f::new(4.0, 5.0));
        assert_eq!(cmds[1].id, 2);
    }

    #[test]
    fn waypoint_goal_goes_round_an_obstacle_and_equals_the_enemy_when_clear() {
        let map = walled_map();
        let p = Params::default();
        let c = DrlCodec::with_goal(&map, &p, 2, DrlGoal::Waypoint);
        assert_eq!(c.goal_kind(), DrlGoal::Waypoint);
        let v = team();
        let g = c.goal(&v, &v.agents[0]).expect("intel gives a goal");
        assert!(
            (g.x - 5.0).abs() < 1.0 && !(2.0..=8.0).contains(&g.y),
            "first waypoint at a corner of the wall, got {g:?}"
        );
        let straight = DrlCodec::new(&map, &p, 2);
        assert_eq!(straight.goal_kind(), DrlGoal::Enemy);
        assert_eq!(straight.goal(&v, &v.agents[0]), Some(Vec2f::new(10.0, 5.0)));
        let c = DrlCodec::with_goal(&open_map(), &p, 2, DrlGoal::Waypoint);
        assert_eq!(c.goal(&v, &v.agents[0]), Some(Vec2f::new(10.0, 5.0)));
    }

    #[test]
    fn focus_goal_is_the_enemy_nearest_the_team_for_every_agent() {
        let map = open_map();
        let p = Params::default();
        let mut v = team();
        // Agents at x = 2 and 16 (centroid 9); enemies at 1, 10 and 20.
        v.agents[1].me.pos = Vec2f::new(16.0, 5.0);
        v.intel.push(EnemyInfo {
            id: 2,
            pos: Vec2f::new(1.0, 5.0),
            vel: Vec2f::ZERO,
            heading: 0.0,
        });
        let own = DrlCodec::with_goal(&map, &p, 2, DrlGoal::Waypoint);
        assert_eq!(own.goal(&v, &v.agents[0]), Some(Vec2f::new(1.0, 5.0)));
        let focus = DrlCodec::with_goal(&map, &p, 2, DrlGoal::Focus);
        assert_eq!(focus.goal_kind(), DrlGoal::Focus);
        for a in v.agents.iter() {
            assert_eq!(
                focus.goal(&v, a),
                Some(Vec2f::new(10.0, 5.0)),
                "agent {}",
                a.me.id
            );
        }
    }

    #[test]
    fn team_features_follow_the_base_observation_and_base_is_unchanged() {
        let map = open_map();
        let p = Params::default();
        let v = team();
        let base = DrlCodec::new(&map, &p, 2);
        let input = DrlInput {
            features: DrlFeatures::Team,
            ..DrlInput::default()
        };
        let teamc = DrlCodec::with_input(&map, &p, 2, input);
        assert_eq!(teamc.input(), input);
        assert_eq!(
            (base.obs_dim(), teamc.obs_dim()),
            (OBS_DIM, OBS_DIM + TEAM_DIM)
        );
        let (mut a, mut b) = (Vec::new(), Vec::new());
        base.observe(&v, &mut a);
        teamc.observe(&v, &mut b);
        let d = teamc.obs_dim();
        assert_eq!(b.len(), 2 * d);
        for i in 0..2 {
            assert_eq!(
                &b[i * d..i * d + OBS_DIM],
                &a[i * OBS_DIM..(i + 1) * OBS_DIM],
                "agent {i}: the base part is the base observation"
            );
        }
        // Agent 0 at (2, 5) heading 0; intel at (10, 5) then (20, 5), both heading 3.
        let t = &b[OBS_DIM..d];
        assert_eq!(t[0], 1.0);
        assert!(
            (t[1] - 0.8).abs() < 1e-6 && t[2].abs() < 1e-6,
            "nearest intel first"
        );
        assert!((t[5] - 3f32.cos()).abs() < 1e-6 && (t[6] - 3f32.sin()).abs() < 1e-6);
        assert_eq!(t[TEAM_INTEL_FEATURES], 1.0);
        assert!((t[TEAM_INTEL_FEATURES + 1] - 1.8).abs() < 1e-6);
        assert_eq!(
            t[2 * TEAM_INTEL_FEATURES],
            0.0,
            "two enemies known: slot 3 empty"
        );
        // Centroid (3, 5): 1 m ahead.
        assert!((t[TEAM_CENTROID_OFFSET] - 0.1).abs() < 1e-6);
        // Focus: the enemy nearest the centroid, (10, 5), 8 m away: agent 0's ring slot at
        // angle 0 on a ring of 0.45·√2 m.
        assert_eq!(t[TEAM_SLOT_OFFSET], 1.0);
        let ring = 0.45 * 2f32.sqrt();
        assert!((t[TEAM_SLOT_OFFSET + 1] - (8.0 + ring) / GOAL_SCALE).abs() < 1e-5);
        assert!(t[TEAM_SLOT_OFFSET + 2].abs() < 1e-5);
        assert_eq!(t[TEAM_COUNT_OFFSET], 1.0, "both of 2 alive");
        assert_eq!(t[TEAM_COUNT_OFFSET + 1], 0.0, "2 against 2: not ahead");
        // Without intel the intel slots and the ring slot are empty.
        let mut blind = v.clone();
        blind.intel = RVec::new();
        teamc.observe(&blind, &mut b);
        let t = &b[OBS_DIM..d];
        assert!(t[..TEAM_CENTROID_OFFSET].iter().all(|&x| x == 0.0));
        assert_eq!(&t[TEAM_SLOT_OFFSET..TEAM_SLOT_OFFSET + 3], &[0.0; 3]);
    }

    #[test]
    fn goal_reference_heads_u1_zero_for_the_goal_point() {
        let map = walled_map();
        let p = Params::default();
        let mut v = team();
        v.agents[0].me.heading = 2.0;
        let input = DrlInput {
            goal: DrlGoal::Waypoint,
            action: DrlAction::Goal,
            ..DrlInput::default()
        };
        let c = DrlCodec::with_input(&map, &p, 2, input);
        let g = c.goal(&v, &v.agents[0]).expect("a waypoint");
        let toward = (g.y - 5.0).atan2(g.x - 2.0);
        assert!((c.reference_heading(&v, &v.agents[0]) - toward).abs() < 1e-6);
        let mut cmds = Vec::new();
        c.commands(&v, &[1.0, 0.0, 1.0, 0.5], &mut cmds);
        assert!(
            (cmds[0].heading - toward).abs() < 1e-6,
            "u₁ = 0: along the path"
        );
        // The paper's reference keeps the agent's own course for u₁ = 0.
        let own = DrlCodec::with_goal(&map, &p, 2, DrlGoal::Waypoint);
        assert_eq!(own.reference_heading(&v, &v.agents[0]), 2.0);
        own.commands(&v, &[1.0, 0.0, 1.0, 0.5], &mut cmds);
        assert!((cmds[0].heading - 2.0).abs() < 1e-6);
        // Facing: the goal's direction out of contact, the nearest enemy in view in contact.
        let face = DrlCodec::with_input(
            &map,
            &p,
            2,
            DrlInput {
                action: DrlAction::Face,
                ..input
            },
        );
        assert!((face.reference_heading(&v, &v.agents[0]) - toward).abs() < 1e-6);
        let mut seen = v.clone();
        for (id, y) in [(7, 7.0), (8, 3.5)] {
            seen.agents[0].enemies.push(EnemyInfo {
                id,
                pos: Vec2f::new(2.0, y),
                vel: Vec2f::ZERO,
                heading: 0.0,
            });
        }
        let down = -std::f32::consts::FRAC_PI_2;
        assert!((face.reference_heading(&seen, &seen.agents[0]) - down).abs() < 1e-6);
        assert!((c.reference_heading(&seen, &seen.agents[0]) - toward).abs() < 1e-6);
        // Without intel there is no goal: the own heading.
        v.intel = RVec::new();
        assert_eq!(c.reference_heading(&v, &v.agents[0]), 2.0);
        assert_eq!(face.reference_heading(&v, &v.agents[0]), 2.0);
        for a in DrlAction::ALL {
            let text = serde_json::to_string(&a).expect("serialises");
            assert_eq!(text, format!("\"{}\"", a.name()));
            assert_eq!(a.name().parse::<DrlAction>(), Ok(a));
        }
        assert!("enemy".parse::<DrlAction>().is_err());
    }

    #[test]
    fn feature_names_round_trip_through_serde() {
        for f in DrlFeatures::ALL {
            let text = serde_json::to_string(&f).expect("serialises");
            assert_eq!(text, format!("\"{}\"", f.name()));
            assert_eq!(
                serde_json::from_str::<DrlFeatures>(&text).expect("parses"),
                f
            );
            assert_eq!(f.name().parse::<DrlFeatures>(), Ok(f));
        }
        let e = "all".parse::<DrlFeatures>().expect_err("unknown");
        assert!(e.contains("base, team"), "{e}");
    }

    #[test]
    fn goal_names_round_trip_through_serde() {
        for g in DrlGoal::ALL {
            let text = serde_json::to_string(&g).expect("serialises");
            assert_eq!(text, format!("\"{}\"", g.name()));
            assert_eq!(serde_json::from_str::<DrlGoal>(&text).expect("parses"), g);
            assert_eq!(g.name().parse::<DrlGoal>(), Ok(g));
        }
        let e = "nearest".parse::<DrlGoal>().expect_err("unknown");
        assert!(e.contains("enemy, waypoint, focus"), "{e}");
    }
}
