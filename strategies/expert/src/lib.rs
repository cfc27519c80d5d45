//! `expert`: the rule-based hierarchical task allocation and path planning of SPEC §8 (the
//! paper's Expert, ref. hou2023hierarchical), on the toolkit's planner and trajectory predictor.
//!
//! Every step, for every agent (docs in `strategies/expert/README.md`):
//! 1. **Chase** the nearest visible enemy if my advantage over it (cos of the angle between my
//!    heading and the line to it) is at least its advantage over me; else **escape** to the
//!    nearest random free candidate farther than d4 from every predicted cluster centre
//!    (eq. 18–19). A chase, once begun, holds while its target stays visible.
//! 2. With no enemy visible, **support** the nearest ally in communication range that is chasing
//!    or escaping; with none in range, the nearest of the team's fights.
//! 3. Otherwise **search** toward the nearest predicted cluster centre (eq. 17), recomputed when
//!    the task changes, every h steps, or within 0.4 m of it.
//!
//! Motion goes through the toolkit's planner (never a move the arena would cut) with avoidance
//! of allies; near an enemy every move (chase, search or support) is scored in expected hits
//! made and taken, now and next step ([`engage`]), so that the team meets a chaser in volleys;
//! an agent an enemy comes at from one side holds for it ([`HOLD_DISTANCE`]), and stand-offs
//! are traded out only when we are not ahead in numbers ([`PATIENCE`], [`STALL_STEPS`]).

use glam::Vec2;
use plugins_sdk::{
    AgentView, Command, EnemyInfo, MapInfo, MatchInfo, Params, RVec, Strategy, Task, TeamView,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toolkit::{
    geometry::enemy_spawn_x,
    geometry::{advantage, heading_of, to_glam, to_sdk, unit},
    planner::Planner,
    predict::{Prediction, Tracker, escape_candidates, nearest, prediction_stale},
    team::{
        cohesive, decided_positions, nearest_first, others_planned, ring_slot, slot_or_centre,
        undecided_positions,
    },
    threat::EnemyModel,
};

mod engage;

pub use engage::{Engagement, PATIENCE, Situation, engage};

/// Distance to a search subgoal under which it is recomputed, m (SPEC §8).
pub const SEARCH_REACHED: f32 = 0.4;
/// How much worse my advantage (cos θ) may be than the enemy's for me to still chase it. An agent
/// turns on the spot in one step, so a small deficit is one step's turn away; 1.0 makes the
/// comparison escape only from an enemy behind me (my cos θ < 0) that faces me, the paper's
/// escape condition `Adv < 0` (§III-C).
pub const ADVANTAGE_TOLERANCE: f32 = 1.0;
/// A searching agent farther than this (plus 0.25 m × √N) from the team's centroid rejoins it;
/// one ahead of it by this much slows down, m.
pub const COHESION_RADIUS: f32 = 2.5;
/// Within this distance of a search centre an agent heads for the centre itself, not its ring
/// slot around it, m.
pub const SLOT_NEAR: f32 = 3.0;
/// Steps without an elimination after which a stand-off is traded out by every agent near an
/// enemy (searching and supporting ones too), when we are not ahead in numbers.
pub const STALL_STEPS: u32 = 120;
/// A searching or supporting agent holds, facing it, when an enemy comes at it from within this
/// distance, m.
pub const HOLD_DISTANCE: f32 = 4.0;
/// Cosine of the widest angle between the bearings of enemies coming at an agent under which it
/// still holds.
pub const HOLD_SPREAD_COS: f32 = 0.5;
/// Allies closer than this are steered away from, m.
pub const ALLY_AVOID_RADIUS: f32 = 0.9;

/// What one agent remembers between steps.
#[derive(Clone, Copy, Debug)]
struct Memory {
    task: Task,
    goal: Vec2,
    since: u32,
    target: Option<u32>,
}

/// The Expert strategy of SPEC §8.
pub struct Expert {
    params: Params,
    map: MapInfo,
    planner: Planner,
    tracker: Tracker,
    prediction: Prediction,
    predicted_at: Option<(u32, usize)>,
    candidates: Vec<Vec2>,
    rng: ChaCha8Rng,
    memory: Vec<Memory>,
    scale: u32,
    /// Enemy spawn zone centre x, for searching before anything is known.
    enemy_x: f32,
    /// Centroid of the living agents this step.
    centroid: Vec2,
    /// Living agents this step.
    alive: usize,
    /// Living enemies this step.
    enemies_alive: usize,
    /// Whether team intel is global (SPEC §3). Under local intel the agents sweep lanes apart,
    /// so holding for the team and joining far fights are left out.
    global: bool,
    /// Our agents' positions this step, in view order.
    team: Vec<Vec2>,
    /// Our agents' next positions as decided so far this step (current positions for the rest).
    planned: Vec<Vec2>,
    /// Which agents (by view index) are decided this step.
    decided: Vec<bool>,
    /// View index of the agent being decided.
    current: usize,
    /// View indices in this step's decision order.
    order: Vec<usize>,
    /// One-step models of the known enemies.
    models: Vec<EnemyModel>,
    /// Living agents on both sides at the last step where that changed, and that step.
    last_change: (usize, usize, u32),
    /// Whether nobody has been eliminated for [`STALL_STEPS`] steps while we are not ahead in
    /// numbers: every move near an enemy then accepts trades (a draw at the step limit is no
    /// win).
    stalled: bool,
    /// Position and chased enemy of each of our agents that chased on the previous step.
    fights: Vec<(u32, Vec2, Vec2)>,
    /// Ids of the enemies the agents decided so far this step will shoot at (one per shot).
    shots: Vec<u32>,
}

impl Expert {
    fn refresh_prediction(&mut self, step: u32) {
        let n = self.tracker.tracks().len();
        let stale = prediction_stale(self.predicted_at, n, step, self.params.subtask_steps);
        if !stale {
            return;
        }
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
        self.predicted_at = Some((step, n));
    }

    /// A search goal when no enemy has ever been located: sweep the enemy's spawn zone, one lane
    /// per agent, then random free points.
    fn blind_search_goal(&mut self, id: u32, pos: Vec2) -> Vec2 {
        let lane = (id as f32 + 0.5) / self.scale.max(1) as f32 * self.map.height;
        let g = self.planner.nearest_free(Vec2::new(self.enemy_x, lane));
        if pos.distance(g) > 1.0 {
            return g;
        }
        let p = Vec2::new(
            self.rng.random::<f32>() * self.map.width,
            self.rng.random::<f32>() * self.map.height,
        );
        self.planner.nearest_free(p)
    }

    fn decide_agent(&mut self, step: u32, a: &AgentView) -> Command {
        let id = a.me.id;
        let me = to_glam(a.me.pos);
        let heading = a.me.heading;
        let mem = self.memory[id as usize];
        let max_step = self.params.max_speed * self.params.dt;
        let allies: Vec<Vec2> = a.allies.iter().map(|x| to_glam(x.state.pos)).collect();

        // 1. An enemy in view: chase or escape.
        let visible = |e: &EnemyInfo| e.pos.is_finite() && e.vel.is_finite();
        let nearest_enemy = a
            .enemies
            .iter()
            .filter(|e| visible(e))
            .min_by(|x, y| {
                me.distance_squared(to_glam(x.pos))
                    .total_cmp(&me.distance_squared(to_glam(y.pos)))
            })
            .copied();
        if let Some(e) = nearest_enemy {
            let target = if mem.task == Task::Chase {
                // Hold the chase on its target while that one stays visible.
                mem.target
                    .and_then(|t| a.enemies.iter().find(|x| x.id == t && visible(x)).copied())
                    .unwrap_or(e)
            } else {
                e
            };
            let ep = to_glam(target.pos);
            let mine = advantage(me, heading, ep);
            let theirs = advantage(ep, target.heading, me);
            let keep = mem.task == Task::Chase && mem.target.is_some();
            if keep || mine >= theirs - ADVANTAGE_TOLERANCE {
                let tm = self
                    .models
                    .iter()
                    .find(|m| m.id == target.id)
                    .copied()
                    .unwrap_or_else(|| {
                        EnemyModel::predict(&target, true, &self.team, &self.planner, &self.params)
                    });
                // A stand-off is traded out only when not ahead in numbers: ahead, the step limit
                // wins it, and an even trade could only lose the lead.
                let impatient = (mem.task == Task::Chase && step >= mem.since + PATIENCE
                    || self.stalled)
                    && self.alive <= self.enemies_alive;
                let Engagement { heading: h, speed } = self.engagement(me, heading, &tm, impatient);
                self.memory[id as usize] = Memory {
                    task: Task::Chase,
                    goal: ep,
                    since: if mem.task == Task::Chase {
                        mem.since
                    } else {
                        step
                    },
                    target: Some(target.id),
                };
                return Command {
                    id,
                    speed,
                    heading: h,
                    task: Task::Chase,
                    subgoal: to_sdk(ep),
                };
            }
            // Escape (eq. 19): the nearest candidate, kept for the subtask unless reached.
            let goal = if mem.task == Task::Escape
                && step < mem.since + self.params.subtask_steps
                && me.distance(mem.goal) > SEARCH_REACHED
            {
                mem.goal
            } else {
                nearest(&self.candidates, me).unwrap_or_else(|| {
                    self.planner
                        .nearest_free(me + (me - ep).normalize_or_zero() * 3.0)
                })
            };
            let since = if mem.task == Task::Escape && goal == mem.goal {
                mem.since
            } else {
                step
            };
            self.memory[id as usize] = Memory {
                task: Task::Escape,
                goal,
                since,
                target: None,
            };
            return self.go(id, me, heading, goal, max_step, &allies, Task::Escape);
        }

        // 2. Support the nearest ally that is chasing or escaping.
        let helped = a
            .allies
            .iter()
            .filter(|x| matches!(x.task, Task::Chase | Task::Escape))
            .min_by(|x, y| {
                me.distance_squared(to_glam(x.state.pos))
                    .total_cmp(&me.distance_squared(to_glam(y.state.pos)))
            });
        if let Some(ally) = helped {
            // Head for what the ally is after (its subgoal) when chasing, else the ally.
            let goal = if ally.task == Task::Chase && ally.subgoal.is_finite() {
                to_glam(ally.subgoal)
            } else {
                to_glam(ally.state.pos)
            };
            self.memory[id as usize] = Memory {
                task: Task::Support,
                goal,
                since: step,
                target: None,
            };
            return self.go(id, me, heading, goal, max_step, &allies, Task::Support);
        }
        // ... or, with none in my window, the nearest of the team's fights (the team coordinates
        // beyond the window, so that it does not split between a fight and a search).
        let fight = self.fights.iter().filter(|f| f.0 != id).min_by(|x, y| {
            me.distance_squared(x.1)
                .total_cmp(&me.distance_squared(y.1))
        });
        if let Some(&(_, _, goal)) = fight.filter(|_| self.global) {
            self.memory[id as usize] = Memory {
                task: Task::Support,
                goal,
                since: step,
                target: None,
            };
            return self.go(id, me, heading, goal, max_step, &allies, Task::Support);
        }

        // 3. Search toward the nearest predicted cluster centre.
        let recompute = mem.task != Task::Search
            || step >= mem.since + self.params.subtask_steps
            || me.distance(mem.goal) < SEARCH_REACHED;
        let (goal, since) = if recompute {
            let g = match self.prediction.nearest_centre(self.centroid) {
                // Each agent aims at its own slot on a ring around the centre, so that the team
                // does not pile onto one point.
                Some(c) => self
                    .planner
                    .nearest_free(slot_or_centre(me, c, id, self.scale, SLOT_NEAR)),
                None => self.blind_search_goal(id, me),
            };
            (g, step)
        } else {
            (mem.goal, mem.since)
        };
        self.memory[id as usize] = Memory {
            task: Task::Search,
            goal,
            since,
            target: None,
        };
        // Search as one body (ours): an agent far from the team's centroid rejoins it first, and
        // one ahead of it slows down, so that the team meets enemies together and outnumbers
        // them where it fights.
        let rejoin = self
            .planner
            .nearest_free(ring_slot(self.centroid, id, self.scale));
        // With nothing ever located (local intel) the agents sweep their own lanes instead.
        let (toward, scale) = if self.prediction.centres().is_empty() {
            (goal, 1.0)
        } else {
            cohesive(me, self.centroid, rejoin, goal, self.alive, COHESION_RADIUS)
        };
        self.go_scaled(
            id,
            me,
            heading,
            toward,
            goal,
            max_step * scale,
            &allies,
            Task::Search,
        )
    }

    /// One step of the engagement rules ([`engage`]) of the agent being decided, at `me` facing
    /// `heading`, against the enemy model `tm`.
    fn engagement(&self, me: Vec2, heading: f32, tm: &EnemyModel, impatient: bool) -> Engagement {
        let mut near: Vec<EnemyModel> = self
            .models
            .iter()
            .filter(|m| m.pos.distance(me) < 3.0 && m.id != tm.id)
            .copied()
            .collect();
        near.push(*tm);
        // Only allies already decided this step can shield me (their next positions are known);
        // the others may still move away.
        let others = decided_positions(&self.planned, &self.decided);
        let mates = others_planned(&self.planned, self.current);
        let undecided = undecided_positions(&self.team, &self.decided, self.current);
        engage(&Situation {
            params: &self.params,
            planner: &self.planner,
            me,
            heading,
            target: tm,
            near: &near,
            allies: &others,
            team: &mates,
            undecided: &undecided,
            shots: &self.shots,
            impatient,
            ahead: self.alive > self.enemies_alive,
        })
    }

    /// Like [`Expert::go`] toward `toward`, declaring `subgoal`.
    #[allow(clippy::too_many_arguments)]
    fn go_scaled(
        &self,
        id: u32,
        me: Vec2,
        heading: f32,
        toward: Vec2,
        subgoal: Vec2,
        max_step: f32,
        allies: &[Vec2],
        task: Task,
    ) -> Command {
        let mut c = self.go(id, me, heading, toward, max_step, allies, task);
        c.subgoal = to_sdk(subgoal);
        c
    }

    #[allow(clippy::too_many_arguments)]
    fn go(
        &self,
        id: u32,
        me: Vec2,
        heading: f32,
        goal: Vec2,
        max_step: f32,
        allies: &[Vec2],
        task: Task,
    ) -> Command {
        // Near an enemy every move (search and support too) follows the engagement rules
        // against the nearest one, so that no agent walks into a sector on its way.
        if task != Task::Escape {
            let nearest = self.models.iter().min_by(|x, y| {
                x.next
                    .distance_squared(me)
                    .total_cmp(&y.next.distance_squared(me))
            });
            if let Some(m) = nearest.filter(|m| m.next.distance(me) < engage::ENGAGE_DISTANCE) {
                let e = self.engagement(me, heading, m, self.stalled);
                return Command {
                    id,
                    speed: e.speed,
                    heading: e.heading,
                    task,
                    subgoal: to_sdk(goal),
                };
            }
            // An enemy coming at us: hold, facing it, and let it meet the team's volley rather
            // than walk into it one by one.
            // Not when they come from several sides (holding would let them close round us).
            let coming = |m: &&EnemyModel| {
                m.active
                    && m.next.distance(me) < HOLD_DISTANCE
                    && m.next.distance_squared(me) < m.pos.distance_squared(me)
            };
            let one_side = |m: &EnemyModel| {
                let d = (m.next - me).normalize_or_zero();
                self.models
                    .iter()
                    .filter(coming)
                    .all(|o| (o.next - me).normalize_or_zero().dot(d) > HOLD_SPREAD_COS)
            };
            if let Some(m) = nearest
                .filter(coming)
                .filter(|m| self.global && !self.stalled && one_side(m))
            {
                return Command {
                    id,
                    speed: 0.0,
                    heading: heading_of(m.next - me, heading),
                    task,
                    subgoal: to_sdk(goal),
                };
            }
        }
        let (h, len) = self.planner.steer(me, goal, max_step, heading);
        let h = self.planner.avoid(me, h, len, allies, ALLY_AVOID_RADIUS);
        Command {
            id,
            speed: len / self.params.dt,
            heading: h,
            task,
            subgoal: to_sdk(goal),
        }
    }
}

impl Strategy for Expert {
    const NAME: &'static str = "expert";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "rule-based task allocation (chase/escape/support/search) with trajectory prediction (SPEC §8)";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        // No keys: any setting is refused, so a typo never passes silently.
        plugins_sdk::PluginConfig::parse(Self::NAME, info.config.as_str(), &[])?;
        let params = info.params;
        let enemy_x = enemy_spawn_x(&params, info.side);
        Ok(Expert {
            planner: Planner::new(&info.map, &params),
            map: info.map.clone(),
            params,
            tracker: Tracker::new(),
            prediction: Prediction::default(),
            predicted_at: None,
            candidates: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(info.seed),
            memory: vec![
                Memory {
                    task: Task::Search,
                    goal: Vec2::ZERO,
                    since: 0,
                    target: None,
                };
                info.scale as usize
            ],
            scale: info.scale,
            enemy_x,
            centroid: Vec2::ZERO,
            alive: 0,
            enemies_alive: 0,
            global: params.intel == plugins_sdk::IntelMode::Global,
            fights: Vec::new(),
            last_change: (usize::MAX, usize::MAX, 0),
            stalled: false,
            team: Vec::new(),
            planned: Vec::new(),
            decided: Vec::new(),
            current: 0,
            order: Vec::new(),
            models: Vec::new(),
            shots: Vec::new(),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        self.refresh_prediction(view.step);
        let n = view.agents.len().max(1) as f32;
        self.alive = view.agents.len();
        self.enemies_alive = view.enemies_alive as usize;
        if self.last_change.0 != self.alive || self.last_change.1 != self.enemies_alive {
            self.last_change = (self.alive, self.enemies_alive, view.step);
        }
        self.stalled =
            view.step >= self.last_change.2 + STALL_STEPS && self.alive <= self.enemies_alive;
        self.fights.clear();
        for a in view.agents.iter() {
            if let Some(m) = self.memory.get(a.me.id as usize)
                && m.task == Task::Chase
            {
                self.fights.push((a.me.id, to_glam(a.me.pos), m.goal));
            }
        }
        self.centroid = view.agents.iter().map(|a| to_glam(a.me.pos)).sum::<Vec2>() / n;
        self.team.clear();
        self.team
            .extend(view.agents.iter().map(|a| to_glam(a.me.pos)));
        self.planned.clear();
        self.planned.extend_from_slice(&self.team);
        self.models.clear();
        self.models.extend(
            self.tracker
                .tracks()
                .iter()
                .map(|t| EnemyModel::from_track(t, &self.team, &self.planner, &self.params)),
        );
        // Agents nearest to an enemy decide first, so that those behind know where the front
        // will be (an enemy shoots the nearest of us in its sector).
        self.order = nearest_first(&self.team, self.models.iter().map(|m| m.pos));
        self.decided.clear();
        self.decided.resize(self.team.len(), false);
        self.shots.clear();
        let start = out.len();
        for i in 0..self.order.len() {
            let k = self.order[i];
            let a = &view.agents[k];
            if a.me.id as usize >= self.memory.len() {
                return Err(format!("agent id {} out of range", a.me.id));
            }
            self.current = k;
            let cmd = self.decide_agent(view.step, a);
            self.planned[k] = self.team[k] + unit(cmd.heading) * cmd.speed * self.params.dt;
            // Whom it will shoot: the nearest enemy in its sector after the move (SPEC §4).
            let shot = self
                .models
                .iter()
                .filter(|m| {
                    m.hittable_from(self.planned[k], cmd.heading, &self.params, &self.planner)
                })
                .min_by(|x, y| {
                    x.next
                        .distance_squared(self.planned[k])
                        .total_cmp(&y.next.distance_squared(self.planned[k]))
                });
            if let Some(m) = shot {
                self.shots.push(m.id);
            }
            self.decided[k] = true;
            out.push(cmd);
        }
        out[start..].sort_by_key(|c| c.id);
        Ok(())
    }
}

plugins_sdk::export_strategy!(Expert);

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, RVec, Side, Vec2f};

    fn info(scale: u32, config: &str) -> MatchInfo {
        MatchInfo {
            scale,
            side: Side::Blue,
            seed: 7,
            params: Params::default(),
            map: MapInfo {
                width: 30.0,
                height: 20.0,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: config.into(),
        }
    }

    fn agent(id: u32, x: f32, y: f32, heading: f32, enemies: Vec<EnemyInfo>) -> AgentView {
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
            enemies: enemies.into(),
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

    #[test]
    fn a_configuration_is_refused() {
        assert!(Expert::new(&info(3, "x = 1")).is_err());
        assert!(Expert::new(&info(3, "")).is_ok());
    }

    #[test]
    fn one_command_per_agent_with_tasks_by_the_rules() {
        let mut ex = Expert::new(&info(3, "")).expect("creates");
        // Agent 0 faces an enemy 2 m ahead that faces away: chase. Agent 1 has an enemy right
        // behind it, facing it: escape. Agent 2 sees nothing and has no ally: search.
        let e0 = enemy(0, 7.0, 5.0, 0.0);
        let e1 = enemy(1, 4.0, 15.0, 0.0);
        let e2 = enemy(2, 25.0, 10.0, std::f32::consts::PI);
        let view = TeamView {
            step: 0,
            agents: vec![
                agent(0, 5.0, 5.0, 0.0, vec![e0]),
                agent(1, 5.0, 15.0, 0.0, vec![e1]),
                agent(2, 5.0, 10.0, 0.0, vec![]),
            ]
            .into(),
            intel: vec![e0, e1, e2].into(),
            enemies_alive: 3,
        };
        let mut out = RVec::new();
        ex.decide(&view, &mut out).expect("decides");
        let ids: Vec<u32> = out.iter().map(|c| c.id).collect();
        assert_eq!(ids, vec![0, 1, 2]);
        let tasks: Vec<Task> = out.iter().map(|c| c.task).collect();
        assert_eq!(tasks, vec![Task::Chase, Task::Escape, Task::Search]);
        for c in out.iter() {
            assert!(c.speed.is_finite() && c.heading.is_finite() && c.subgoal.is_finite());
        }
        // The chase declares its target, the escape a candidate farther than d4 from every
        // predicted centre.
        assert_eq!(out[0].subgoal, e0.pos);
        let esc = to_glam(out[1].subgoal);
        assert!(
            ex.prediction
                .centres()
                .iter()
                .all(|c| c.distance(esc) > Params::default().escape_distance)
        );
    }

    /// Three agents abreast, an enemy beyond their windows coming at them: step `step` of it.
    fn approach(step: u32, x: f32, intel: plugins_sdk::IntelMode) -> (MatchInfo, TeamView) {
        let mut i = info(3, "");
        i.params.intel = intel;
        let e = EnemyInfo {
            id: 0,
            pos: Vec2f::new(x, 10.0),
            vel: Vec2f::new(-2.0, 0.0),
            heading: std::f32::consts::PI,
        };
        let view = TeamView {
            step,
            agents: vec![
                agent(0, 8.0, 10.0, 0.0, vec![]),
                agent(1, 8.0, 10.8, 0.0, vec![]),
                agent(2, 8.0, 9.2, 0.0, vec![]),
            ]
            .into(),
            intel: vec![e].into(),
            enemies_alive: 3,
        };
        (i, view)
    }

    #[test]
    fn the_team_holds_for_an_enemy_coming_at_it_under_global_intel() {
        for (intel, holds) in [
            (plugins_sdk::IntelMode::Global, true),
            (plugins_sdk::IntelMode::Local, false),
        ] {
            let (i, _) = approach(0, 12.0, intel);
            let mut ex = Expert::new(&i).expect("creates");
            let mut out = RVec::new();
            for (step, x) in [(0, 12.2), (1, 12.0)] {
                out.clear();
                let (_, view) = approach(step, x, intel);
                ex.decide(&view, &mut out).expect("decides");
            }
            for c in out.iter() {
                assert_ne!(c.task, Task::Chase, "no enemy in its window");
                assert_eq!(
                    c.speed == 0.0,
                    holds,
                    "{intel:?}: agent {} at {}",
                    c.id,
                    c.speed
                );
            }
        }
    }
}
