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
//! - Critic-only features (training): the [`K_INTEL`] nearest enemies of the team intel in the
//!   agent's frame, plus the living fractions of both teams.

use plugins_sdk::{AgentView, Command, EnemyInfo, MapInfo, Params, Task, TeamView, Vec2f};
use serde::{Deserialize, Serialize};
use toolkit::geometry::{to_glam, to_sdk};
use toolkit::planner::Planner;

use crate::action::{ACTION_DIM, to_command};
use crate::obs::{OBS_DIM, ObsEncoder, to_local};

/// Intel enemies in the critic-only features.
pub const K_INTEL: usize = 4;
/// Floats per intel slot: mask, offset (2), relative velocity (2).
pub const INTEL_FEATURES: usize = 5;
/// Width of the critic-only features.
pub const EXTRA_DIM: usize = K_INTEL * INTEL_FEATURES + 2;
/// Intel offsets are divided by this, m.
pub const INTEL_SCALE: f32 = 10.0;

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

impl DrlGoal {
    /// Every choice, the default first.
    pub const ALL: [DrlGoal; 3] = [DrlGoal::Enemy, DrlGoal::Waypoint, DrlGoal::Focus];

    /// The name used on the command line and in manifests.
    pub fn name(self) -> &'static str {
        match self {
            DrlGoal::Enemy => "enemy",
            DrlGoal::Waypoint => "waypoint",
            DrlGoal::Focus => "focus",
        }
    }
}

impl std::str::FromStr for DrlGoal {
    type Err = String;

    /// The choice named `s` ([`DrlGoal::name`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        DrlGoal::ALL
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = DrlGoal::ALL.iter().map(|g| g.name()).collect();
                format!(
                    "unknown goal slot {s:?}: expected one of {}",
                    names.join(", ")
                )
            })
    }
}

/// Encodes team views and decodes actor outputs for one match.
#[derive(Clone, Debug)]
pub struct DrlCodec {
    /// The observation encoder of the match.
    pub encoder: ObsEncoder,
    params: Params,
    scale: u32,
    goal: DrlGoal,
    /// The planner of [`DrlGoal::Waypoint`] and [`DrlGoal::Focus`] (`None`: [`DrlGoal::Enemy`]).
    planner: Option<Planner>,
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

    /// A codec whose goal slot holds `goal`.
    pub fn with_goal(map: &MapInfo, params: &Params, scale: u32, goal: DrlGoal) -> Self {
        Self {
            encoder: ObsEncoder::new(map, params, scale),
            params: *params,
            scale,
            goal,
            planner: (goal != DrlGoal::Enemy).then(|| Planner::new(map, params)),
        }
    }

    /// What the goal slot holds.
    pub fn goal_kind(&self) -> DrlGoal {
        self.goal
    }

    /// The goal fed to agent `a` ([`DrlGoal`]): the nearest enemy of the team intel, or the
    /// planner's next waypoint toward it or toward the enemy nearest the team's centroid;
    /// `None` without intel.
    pub fn goal(&self, view: &TeamView, a: &AgentView) -> Option<Vec2f> {
        let from = match self.goal {
            DrlGoal::Focus => {
                let n = view.agents.len().max(1) as f32;
                view.agents
                    .iter()
                    .fold(Vec2f::new(0.0, 0.0), |c, x| c + x.me.pos * (1.0 / n))
            }
            DrlGoal::Enemy | DrlGoal::Waypoint => a.me.pos,
        };
        let enemy = nearest_enemy(&view.intel, from)?.pos;
        Some(match &self.planner {
            Some(p) => to_sdk(p.next_waypoint(to_glam(a.me.pos), to_glam(enemy))),
            None => enemy,
        })
    }

    /// Observations of every living agent, row by row in `view.agents` order.
    pub fn observe(&self, view: &TeamView, out: &mut Vec<f32>) {
        out.clear();
        out.resize(view.agents.len() * OBS_DIM, 0.0);
        for (i, a) in view.agents.iter().enumerate() {
            let goal = self.goal(view, a);
            self.encoder.encode(
                a,
                goal,
                view.enemies_alive,
                &mut out[i * OBS_DIM..(i + 1) * OBS_DIM],
            );
        }
    }

    /// Critic-only features of every living agent, row by row in `view.agents` order.
    pub fn extra(&self, view: &TeamView, out: &mut Vec<f32>) {
        out.clear();
        out.resize(view.agents.len() * EXTRA_DIM, 0.0);
        let n = self.scale.max(1) as f32;
        for (i, a) in view.agents.iter().enumerate() {
            let row = &mut out[i * EXTRA_DIM..(i + 1) * EXTRA_DIM];
            let p = a.me.pos;
            let mut intel: Vec<&EnemyInfo> = view.intel.iter().collect();
            intel.sort_by(|x, y| {
                x.pos
                    .distance(p)
                    .total_cmp(&y.pos.distance(p))
                    .then(x.id.cmp(&y.id))
            });
            for (s, e) in intel.iter().take(K_INTEL).enumerate() {
                let d = to_local(e.pos - p, a.me.heading);
                let v = to_local(e.vel - a.me.vel, a.me.heading);
                let f = &mut row[s * INTEL_FEATURES..(s + 1) * INTEL_FEATURES];
                f[0] = 1.0;
                f[1] = d.x / INTEL_SCALE;
                f[2] = d.y / INTEL_SCALE;
                f[3] = v.x / self.params.max_speed;
                f[4] = v.y / self.params.max_speed;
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

    /// Commands for `view.agents` from actor outputs (`2` per agent, same order).
    pub fn commands(&self, view: &TeamView, actions: &[f32], out: &mut Vec<Command>) {
        out.clear();
        let h = self.params.subtask_steps.max(1) as f32;
        for (i, a) in view.agents.iter().enumerate() {
            let u = [actions[i * ACTION_DIM], actions[i * ACTION_DIM + 1]];
            let (speed, heading) = to_command(u, a.me.heading, self.params.max_speed);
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
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        };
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
        let mut rects = RVec::new();
        // A wall between agent 0 at (2, 5) and the enemy at (10, 5).
        rects.push(plugins_sdk::Rect {
            min: Vec2f::new(5.0, 2.0),
            max: Vec2f::new(6.0, 8.0),
        });
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects,
            circles: RVec::new(),
        };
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
        let open = MapInfo {
            rects: RVec::new(),
            ..map
        };
        let c = DrlCodec::with_goal(&open, &p, 2, DrlGoal::Waypoint);
        assert_eq!(c.goal(&v, &v.agents[0]), Some(Vec2f::new(10.0, 5.0)));
    }

    #[test]
    fn focus_goal_is_the_enemy_nearest_the_team_for_every_agent() {
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        };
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
