//! `expert-paper`: a port of the rule agent in the paper's authors' published code (All_fun.py,
//! `IIFDS.assign`), on the toolkit's planner and trajectory prediction. It is the plain rule,
//! with none of our Expert's additions (no look-ahead engagement, no standing still, no volleys,
//! no holding, no cohesion). Function by function in `strategies/expert-paper/README.md`.
//!
//! Every step, for every agent, in view order:
//! 1. an enemy in view: take the nearest; **chase** it if
//!    `cos(v_i, p_e − p_i) ≥ cos(v_e, p_i − p_e)` ([`chase::chases`]; with `mean_field = true`
//!    the team-averaged test [`chase::mean_field_chases`]), else **escape** to the nearest of
//!    random free candidates farther than d4 from every predicted cluster centre, kept until
//!    reached;
//! 2. none in view: **support** the nearest ally that declared chase or escape, toward its
//!    position;
//! 3. otherwise **search** toward the predicted cluster centre nearest to the agent, recomputed
//!    on a task change, every h steps, or within [`SEARCH_REACHED`] of it;
//!
//! and moves at full speed along the toolkit's planner, heading along the motion.

#![deny(missing_docs)]

pub mod chase;

use glam::Vec2;
use plugins_sdk::{
    AgentView, Command, IntelMode, MapInfo, MatchInfo, Params, RVec, Strategy, Task, TeamView,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toolkit::{
    geometry::{enemy_spawn_x, to_glam, to_sdk, unit},
    planner::Planner,
    predict::{Prediction, Tracker, escape_candidates, nearest, prediction_stale},
};

use chase::{Body, chases, mean_field_chases};

/// Distance to a search subgoal under which it is recomputed, m (the authors' `threshold2`).
pub const SEARCH_REACHED: f32 = 0.4;
/// Distance to an escape subgoal under which a new one is drawn, m (the authors' `threshold3`).
pub const ESCAPE_REACHED: f32 = 0.4;
/// The nearest ally closer than this is steered away from, m (the authors' planner treats the
/// nearest other vehicle as an obstacle, `IIFDS.getvNext` with `num_com = 1`; enemies are left
/// out here because our agents fire along their heading, see the README).
pub const AVOID_RADIUS: f32 = 0.9;
/// Escape goal when no candidate is found: this far straight away from the enemy, m (ours; the
/// authors' `find_safe_spot` then returns nothing).
pub const ESCAPE_FALLBACK: f32 = 3.0;

/// The plugin's configuration (TOML).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Config {
    /// The authors' team-averaged chase test (their blue side) instead of the per-agent one.
    pub mean_field: bool,
}

impl Config {
    /// Parses the configuration text; empty (or blank) text is the default.
    pub fn parse(text: &str) -> Result<Config, String> {
        let cfg = plugins_sdk::PluginConfig::parse("expert-paper", text, &["mean_field"])?;
        Ok(Config {
            mean_field: cfg.get("mean_field", false)?,
        })
    }
}

/// What one agent remembers between steps: the task it declared last and its subgoal.
#[derive(Clone, Copy, Debug)]
struct Memory {
    task: Option<Task>,
    goal: Vec2,
}

/// The authors' rule agent.
pub struct ExpertPaper {
    config: Config,
    params: Params,
    map: MapInfo,
    planner: Planner,
    tracker: Tracker,
    prediction: Prediction,
    predicted_at: Option<(u32, usize)>,
    rng: ChaCha8Rng,
    memory: Vec<Memory>,
    /// Enemy spawn zone centre x, for searching before anything is known.
    enemy_x: f32,
}

/// The body of one of our agents.
fn agent_body(a: &AgentView) -> Body {
    Body {
        pos: to_glam(a.me.pos),
        vel: to_glam(a.me.vel),
        heading: a.me.heading,
    }
}

impl ExpertPaper {
    /// The configuration in force.
    pub fn config(&self) -> Config {
        self.config
    }

    fn refresh_prediction(&mut self, step: u32) {
        let n = self.tracker.tracks().len();
        if prediction_stale(self.predicted_at, n, step, self.params.subtask_steps) {
            self.prediction = Prediction::compute(self.tracker.tracks(), &self.params, &self.map);
            self.predicted_at = Some((step, n));
        }
    }

    /// A fresh escape goal for an agent at `me` fleeing an enemy at `enemy` (find_safe_point.py,
    /// `FindSafeSpot.find_safe_spot`): the nearest of random free candidates farther than d4
    /// from every predicted centre.
    fn escape_goal(&mut self, me: Vec2, enemy: Vec2) -> Vec2 {
        let rng = &mut self.rng;
        let mut uniform = || rng.random::<f32>();
        let candidates = escape_candidates(
            self.prediction.centres(),
            self.params.escape_distance,
            self.params.escape_candidates,
            &self.planner,
            &self.map,
            &mut uniform,
        );
        nearest(&candidates, me).unwrap_or_else(|| {
            self.planner
                .nearest_free(me + (me - enemy).normalize_or_zero() * ESCAPE_FALLBACK)
        })
    }

    /// A search goal with nothing predicted (ours: the authors' agents see ±10 m and start with
    /// a goal): the enemy's spawn zone at my own height, then random free points.
    fn blind_search_goal(&mut self, me: Vec2) -> Vec2 {
        let g = self.planner.nearest_free(Vec2::new(self.enemy_x, me.y));
        if me.distance(g) > 1.0 {
            return g;
        }
        let p = Vec2::new(
            self.rng.random::<f32>() * self.map.width,
            self.rng.random::<f32>() * self.map.height,
        );
        self.planner.nearest_free(p)
    }

    /// The task and goal of agent `k` of `view` (All_fun.py, `IIFDS.assign`).
    fn assign(&mut self, view: &TeamView, k: usize) -> (Task, Vec2) {
        let a = &view.agents[k];
        let me = agent_body(a);
        let mem = self.memory[a.me.id as usize];
        let global = self.params.intel == IntelMode::Global;

        // 1. An enemy in view: chase the nearest, or escape.
        let visible: Vec<Body> = a
            .enemies
            .iter()
            .filter(|e| e.pos.is_finite() && e.vel.is_finite() && e.heading.is_finite())
            .map(|e| Body {
                pos: to_glam(e.pos),
                vel: to_glam(e.vel),
                heading: e.heading,
            })
            .collect();
        let target = visible.iter().min_by(|x, y| {
            me.pos
                .distance_squared(x.pos)
                .total_cmp(&me.pos.distance_squared(y.pos))
        });
        if let Some(&e) = target {
            let chase = if self.config.mean_field {
                let mut allies: Vec<Body> = if global {
                    view.agents.iter().map(agent_body).collect()
                } else {
                    a.allies
                        .iter()
                        .map(|x| Body {
                            pos: to_glam(x.state.pos),
                            vel: to_glam(x.state.vel),
                            heading: x.state.heading,
                        })
                        .collect()
                };
                if !global {
                    allies.push(me);
                }
                mean_field_chases(&allies, &visible).unwrap_or_else(|| chases(&me, &e))
            } else {
                chases(&me, &e)
            };
            if chase {
                return (Task::Chase, e.pos);
            }
            let keep =
                mem.task == Some(Task::Escape) && me.pos.distance(mem.goal) >= ESCAPE_REACHED;
            let goal = if keep {
                mem.goal
            } else {
                self.escape_goal(me.pos, e.pos)
            };
            return (Task::Escape, goal);
        }

        // 2. Support the nearest ally that declared chase or escape on the previous step.
        let fighting = |t: Task| matches!(t, Task::Chase | Task::Escape);
        let helped: Option<Vec2> = if global {
            view.agents
                .iter()
                .filter(|x| x.me.id != a.me.id && fighting(x.task))
                .map(|x| to_glam(x.me.pos))
                .min_by(|p, q| {
                    me.pos
                        .distance_squared(*p)
                        .total_cmp(&me.pos.distance_squared(*q))
                })
        } else {
            a.allies
                .iter()
                .filter(|x| fighting(x.task))
                .map(|x| to_glam(x.state.pos))
                .min_by(|p, q| {
                    me.pos
                        .distance_squared(*p)
                        .total_cmp(&me.pos.distance_squared(*q))
                })
        };
        if let Some(goal) = helped {
            return (Task::Support, goal);
        }

        // 3. Search toward the nearest predicted cluster centre.
        let recompute = mem.task != Some(Task::Search)
            || view.step.is_multiple_of(self.params.subtask_steps.max(1))
            || me.pos.distance(mem.goal) < SEARCH_REACHED;
        let goal = if recompute {
            match self.prediction.nearest_centre(me.pos) {
                Some(c) => self.planner.nearest_free(c),
                None => self.blind_search_goal(me.pos),
            }
        } else {
            mem.goal
        };
        (Task::Search, goal)
    }

    /// Full speed toward `goal` along the planner's path, bent away from the nearest ally within
    /// [`AVOID_RADIUS`]; slower only where the full step would be cut by an obstacle.
    fn motion(&self, view: &TeamView, k: usize, goal: Vec2) -> (f32, f32) {
        let a = &view.agents[k];
        let me = to_glam(a.me.pos);
        let max_step = self.params.max_speed * self.params.dt;
        let (h0, len) = self.planner.steer(me, goal, max_step, a.me.heading);
        let others = view
            .agents
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, x)| to_glam(x.me.pos));
        let nearest_other = nearest(&others.collect::<Vec<_>>(), me);
        let h = match nearest_other {
            Some(o) => self.planner.avoid(me, h0, max_step, &[o], AVOID_RADIUS),
            None => h0,
        };
        let full = |h: f32| self.planner.move_ok(me, me + unit(h) * max_step);
        if full(h) {
            (h, self.params.max_speed)
        } else if full(h0) {
            (h0, self.params.max_speed)
        } else {
            (h0, len / self.params.dt)
        }
    }
}

impl Strategy for ExpertPaper {
    const NAME: &'static str = "expert-paper";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "the paper's authors' rule agent (IIFDS.assign): chase/escape/support/search at full speed; config: mean_field = true|false";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let config = Config::parse(info.config.as_str())?;
        let params = info.params;
        Ok(ExpertPaper {
            config,
            planner: Planner::new(&info.map, &params),
            map: info.map.clone(),
            params,
            tracker: Tracker::new(),
            prediction: Prediction::default(),
            predicted_at: None,
            rng: ChaCha8Rng::seed_from_u64(info.seed),
            memory: vec![
                Memory {
                    task: None,
                    goal: Vec2::ZERO,
                };
                info.scale as usize
            ],
            enemy_x: enemy_spawn_x(&params, info.side),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        self.refresh_prediction(view.step);
        for k in 0..view.agents.len() {
            let id = view.agents[k].me.id;
            if id as usize >= self.memory.len() {
                return Err(format!("agent id {id} out of range"));
            }
            let (task, goal) = self.assign(view, k);
            self.memory[id as usize] = Memory {
                task: Some(task),
                goal,
            };
            let (heading, speed) = self.motion(view, k, goal);
            out.push(Command {
                id,
                speed,
                heading,
                task,
                subgoal: to_sdk(goal),
            });
        }
        Ok(())
    }
}

plugins_sdk::export_strategy!(ExpertPaper);

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, EnemyInfo, Side, Vec2f};
    use std::f32::consts::PI;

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

    fn agent(
        id: u32,
        pos: (f32, f32),
        vel: (f32, f32),
        heading: f32,
        enemies: &[EnemyInfo],
    ) -> AgentView {
        AgentView {
            me: AgentState {
                id,
                pos: Vec2f::new(pos.0, pos.1),
                vel: Vec2f::new(vel.0, vel.1),
                heading,
            },
            task: Task::Search,
            subgoal: Vec2f::new(pos.0, pos.1),
            allies: RVec::new(),
            enemies: enemies.to_vec().into(),
        }
    }

    fn enemy(id: u32, pos: (f32, f32), vel: (f32, f32), heading: f32) -> EnemyInfo {
        EnemyInfo {
            id,
            pos: Vec2f::new(pos.0, pos.1),
            vel: Vec2f::new(vel.0, vel.1),
            heading,
        }
    }

    #[test]
    fn configuration_keys_are_checked() {
        assert_eq!(Config::parse("").expect("empty"), Config::default());
        assert!(Config::parse("mean_field = true").expect("ok").mean_field);
        assert!(!Config::parse("mean_field = false").expect("ok").mean_field);
        let e = Config::parse("mean_feld = true").expect_err("unknown key");
        assert!(
            e.contains("mean_feld") && e.contains("allowed key: mean_field"),
            "{e}"
        );
        let e = Config::parse("mean_field = 1").expect_err("wrong type");
        assert!(e.contains("invalid expert-paper configuration"), "{e}");
        assert!(ExpertPaper::new(&info(3, "x = 1")).is_err());
        assert!(
            ExpertPaper::new(&info(3, "mean_field = true"))
                .expect("ok")
                .config()
                .mean_field
        );
    }

    /// Agent 0 moves at an enemy that moves away: chase. Agent 1 moves away from an enemy that
    /// comes at it: escape. Agent 2 sees nothing: support the nearest ally that declared chase or
    /// escape on the previous step (agent 1, escape; agent 0 declared search).
    fn fight_view() -> TeamView {
        let e0 = enemy(0, (7.0, 5.0), (2.0, 0.0), 0.0);
        let e1 = enemy(1, (7.0, 15.0), (-2.0, 0.0), PI);
        let mut a1 = agent(1, (5.0, 15.0), (-2.0, 0.0), PI, &[e1]);
        a1.task = Task::Escape;
        TeamView {
            step: 1,
            agents: vec![
                agent(0, (5.0, 5.0), (2.0, 0.0), 0.0, &[e0]),
                a1,
                agent(2, (5.0, 12.0), (0.0, 0.0), 0.0, &[]),
            ]
            .into(),
            intel: vec![e0, e1].into(),
            enemies_alive: 2,
        }
    }

    #[test]
    fn tasks_follow_the_rule() {
        let mut ex = ExpertPaper::new(&info(3, "")).expect("creates");
        let view = fight_view();
        let mut out = RVec::new();
        ex.decide(&view, &mut out).expect("decides");
        let tasks: Vec<Task> = out.iter().map(|c| c.task).collect();
        assert_eq!(tasks, vec![Task::Chase, Task::Escape, Task::Support]);
        assert_eq!(out[0].subgoal, Vec2f::new(7.0, 5.0));
        assert_eq!(out[2].subgoal, Vec2f::new(5.0, 15.0));
        let esc = to_glam(out[1].subgoal);
        assert!(
            ex.prediction
                .centres()
                .iter()
                .all(|c| c.distance(esc) > Params::default().escape_distance)
        );
        for c in out.iter() {
            // Full speed along the heading, always.
            assert_eq!(c.speed, Params::default().max_speed);
            assert!(c.heading.is_finite() && c.subgoal.is_finite());
        }
        // The escape goal is kept on the next step (not reached), the chase follows its target.
        let mut out2 = RVec::new();
        let mut v2 = fight_view();
        v2.step = 2;
        ex.decide(&v2, &mut out2).expect("decides");
        assert_eq!(out2[1].task, Task::Escape);
        assert_eq!(out2[1].subgoal, out[1].subgoal);
    }

    #[test]
    fn mean_field_makes_the_escaping_agent_chase_with_its_team() {
        // Agent 1 alone escapes; with the team-averaged test the team's average (two agents
        // moving at the enemies, one away) against the enemy it sees decides.
        let mut ex = ExpertPaper::new(&info(3, "mean_field = true")).expect("creates");
        let e1 = enemy(1, (7.0, 15.0), (0.0, 2.0), PI / 2.0);
        let view = TeamView {
            step: 1,
            agents: vec![
                agent(0, (4.0, 14.0), (2.0, 0.0), 0.0, &[]),
                agent(1, (5.0, 15.0), (-2.0, 0.0), PI, &[e1]),
                agent(2, (4.0, 16.0), (2.0, 0.0), 0.0, &[]),
            ]
            .into(),
            intel: vec![e1].into(),
            enemies_alive: 1,
        };
        let mut out = RVec::new();
        ex.decide(&view, &mut out).expect("decides");
        assert_eq!(out[1].task, Task::Chase);
        let mut solo = ExpertPaper::new(&info(3, "")).expect("creates");
        out.clear();
        solo.decide(&view, &mut out).expect("decides");
        assert_eq!(out[1].task, Task::Escape);
    }

    #[test]
    fn with_nothing_in_view_and_no_fight_it_searches_at_full_speed() {
        let mut ex = ExpertPaper::new(&info(2, "")).expect("creates");
        let e = enemy(0, (25.0, 10.0), (0.0, 0.0), PI);
        let view = TeamView {
            step: 0,
            agents: vec![
                agent(0, (5.0, 10.0), (0.0, 0.0), 0.0, &[]),
                agent(1, (5.0, 12.0), (0.0, 0.0), 0.0, &[]),
            ]
            .into(),
            intel: vec![e].into(),
            enemies_alive: 1,
        };
        let mut out = RVec::new();
        ex.decide(&view, &mut out).expect("decides");
        for c in out.iter() {
            assert_eq!(c.task, Task::Search);
            assert_eq!(c.speed, Params::default().max_speed);
            // The only enemy stands: every predicted point, so the centre, is where it is.
            assert!(to_glam(c.subgoal).distance(Vec2::new(25.0, 10.0)) < 1e-3);
        }
    }
}
