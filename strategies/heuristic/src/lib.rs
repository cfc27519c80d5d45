//! `heuristic`: the evolutionary attack strategy of SPEC §8 (the paper's Heuristic, ref.
//! liu2022evolutionary), a documented reconstruction (design and parameters in
//! `strategies/heuristic/README.md`).
//!
//! Each step, every agent with an enemy in reach evolves a small population of candidate next
//! moves (speed, heading) within one step of reach: Gaussian mutation around the fittest, with
//! elitist selection, over a few generations. A candidate's fitness is the expected hits it can
//! make from its next position and heading, minus the expected hits the enemies can make on it,
//! minus a collision risk, plus a small positional term (angular advantage and closing distance)
//! that guides the search between shots. With nothing in reach the agent approaches the nearest
//! predicted enemy location along the toolkit's planner. Randomness comes from a ChaCha8 stream
//! seeded with the match seed of `MatchInfo`, so a match is reproducible.

use glam::Vec2;
use plugins_sdk::{AgentView, Command, MapInfo, MatchInfo, Params, RVec, Strategy, Task, TeamView};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toolkit::{
    geometry::enemy_spawn_x,
    geometry::{advantage, heading_of, line_of_sight, to_glam, to_sdk, unit},
    planner::Planner,
    predict::{Prediction, Tracker, prediction_stale},
    team::{
        cohesive, decided_positions, nearest_first, others_planned, ring_slot, slot_or_centre,
        undecided_positions,
    },
    threat::EnemyModel,
};

/// An enemy this close counts as in reach even out of sight, m (it may round a corner this
/// step).
pub const CORNER_REACH: f32 = 2.0;
/// Steps in contact after which the threat weight is multiplied by [`IMPATIENT_THREAT`].
pub const PATIENCE: u32 = 40;
/// Threat weight factor of an agent in contact for more than [`PATIENCE`] steps.
pub const IMPATIENT_THREAT: f32 = 0.6;
/// Within this distance of its goal an agent heads for the goal itself, not its ring slot, m.
pub const SLOT_NEAR: f32 = 3.0;
/// Cohesion radius of the approach (as the Expert's), m.
pub const COHESION_RADIUS: f32 = 2.5;

mod config;
mod evolve;
mod fitness;

pub use config::{Config, MAX_SMOOTH};
pub use evolve::{Evolution, evolve, gauss};
pub use fitness::{Scene, Weights, fitness};

/// The height of agent `id`'s lane when the team sweeps the enemy side: N lanes across the map.
pub fn lane_of(id: u32, scale: u32, map: &MapInfo) -> f32 {
    (id as f32 + 0.5) / scale.max(1) as f32 * map.height
}

/// Where an agent that knows of no enemy heads: the free point nearest its lane at the enemy
/// spawn column `enemy_x`, or, once within 1 m of it, a random free point of the map.
pub fn sweep_goal(
    planner: &Planner,
    rng: &mut ChaCha8Rng,
    map: &MapInfo,
    enemy_x: f32,
    lane: f32,
    me: Vec2,
) -> Vec2 {
    let g = planner.nearest_free(Vec2::new(enemy_x, lane));
    if me.distance(g) > 1.0 {
        g
    } else {
        planner.nearest_free(Vec2::new(
            rng.random::<f32>() * map.width,
            rng.random::<f32>() * map.height,
        ))
    }
}

/// The Heuristic strategy of SPEC §8.
pub struct Heuristic {
    config: Config,
    /// The stream of `smooth`'s offsets, apart from `rng` so that the search draws the same.
    smooth_rng: ChaCha8Rng,
    /// Scratch: the scene copies of `smooth`, one enemy list each.
    copies: Vec<Vec<EnemyModel>>,
    params: Params,
    map: MapInfo,
    planner: Planner,
    tracker: Tracker,
    prediction: Prediction,
    predicted_at: Option<(u32, usize)>,
    rng: ChaCha8Rng,
    evolution: Evolution,
    weights: Weights,
    scale: u32,
    enemy_x: f32,
    /// Centroid of the living agents this step.
    centroid: Vec2,
    /// Whether we have more agents alive than the enemy this step.
    ahead: bool,
    /// Our agents' positions this step, in view order.
    team: Vec<Vec2>,
    /// Next positions as decided so far this step (current positions for the rest).
    planned: Vec<Vec2>,
    /// Which agents are decided this step.
    decided: Vec<bool>,
    /// Ids of the enemies the agents decided so far this step will shoot at (one per shot).
    shots: Vec<u32>,
    /// View index of the agent being decided.
    current: usize,
    /// One-step models of the known enemies.
    models: Vec<EnemyModel>,
    /// Consecutive steps each agent (by id) has spent with an enemy in reach.
    engaged: Vec<u32>,
    /// Scratch: (speed, heading, fitness) of the population.
    pop: Vec<(f32, f32, f32)>,
}

impl Heuristic {
    fn refresh_prediction(&mut self, step: u32) {
        let n = self.tracker.tracks().len();
        let stale = prediction_stale(self.predicted_at, n, step, self.params.subtask_steps);
        if stale {
            self.prediction = Prediction::compute(self.tracker.tracks(), &self.params, &self.map);
            self.predicted_at = Some((step, n));
        }
    }

    fn approach_goal(&mut self, id: u32, me: Vec2) -> Vec2 {
        // The known enemy nearest to the team, approached on the agent's own ring slot.
        let c = self.centroid;
        if let Some(t) = self.tracker.tracks().iter().min_by(|a, b| {
            a.pos
                .distance_squared(c)
                .total_cmp(&b.pos.distance_squared(c))
        }) {
            return self
                .planner
                .nearest_free(slot_or_centre(me, t.pos, id, self.scale, SLOT_NEAR));
        }
        if let Some(c) = self.prediction.nearest_centre(me) {
            return self.planner.nearest_free(c);
        }
        sweep_goal(
            &self.planner,
            &mut self.rng,
            &self.map,
            self.enemy_x,
            lane_of(id, self.scale, &self.map),
            me,
        )
    }

    fn decide_agent(&mut self, a: &AgentView) -> Command {
        let id = a.me.id;
        let me = to_glam(a.me.pos);
        let dt = self.params.dt;
        let max_step = self.params.max_speed * dt;
        let allies: Vec<Vec2> = a.allies.iter().map(|x| to_glam(x.state.pos)).collect();
        let near: Vec<EnemyModel> = self
            .models
            .iter()
            .filter(|m| {
                let d = m.pos.distance(me);
                // One close behind a corner may step into sight this step.
                d <= self.evolution.reach
                    && (d <= CORNER_REACH || line_of_sight(me, m.pos, self.planner.rects()))
            })
            .copied()
            .collect();
        if near.is_empty() {
            if let Some(e) = self.engaged.get_mut(id as usize) {
                *e = 0;
            }
            let goal = self.approach_goal(id, me);
            let rejoin = self
                .planner
                .nearest_free(ring_slot(self.centroid, id, self.scale));
            // With nothing ever located (local intel) the agents sweep their own lanes instead.
            let (toward, scale) = if self.tracker.tracks().is_empty() {
                (goal, 1.0)
            } else {
                cohesive(
                    me,
                    self.centroid,
                    rejoin,
                    goal,
                    self.team.len(),
                    COHESION_RADIUS,
                )
            };
            let (h, len) = self
                .planner
                .steer(me, toward, max_step * scale, a.me.heading);
            let h = self.planner.avoid(me, h, len, &allies, 0.9);
            return Command {
                id,
                speed: len / dt,
                heading: h,
                task: Task::Search,
                subgoal: to_sdk(goal),
            };
        }
        let shields = decided_positions(&self.planned, &self.decided);
        let mates = others_planned(&self.planned, self.current);
        let undecided = undecided_positions(&self.team, &self.decided, self.current);
        // A long engagement without a decision is a stalemate: accept trades after PATIENCE
        // steps in contact by weighing the threat less, unless ahead in numbers (the step limit
        // then wins it, and an even trade could only lose the lead).
        let slot = id as usize;
        if slot >= self.engaged.len() {
            self.engaged.resize(slot + 1, 0);
        }
        self.engaged[slot] += 1;
        let mut weights = self.weights;
        let impatient = self.engaged[slot] > PATIENCE && !self.ahead;
        if impatient {
            weights.threat *= IMPATIENT_THREAT;
        }
        let scene = Scene::new(&self.params, &self.planner, me, &near, &shields, &mates)
            .with_team_fire(&self.shots, &undecided, impatient);
        let closest = near
            .iter()
            .min_by(|x, y| {
                x.next
                    .distance_squared(me)
                    .total_cmp(&y.next.distance_squared(me))
            })
            .copied()
            .expect("non-empty");
        let nearest = closest.next;
        let face = heading_of(nearest - me, a.me.heading);
        let ev = self.evolution;
        let vmax = self.params.max_speed;
        // Seeds: stand facing the nearest enemy, rush it, back away, keep the last heading,
        // then random moves.
        let seeds = [
            (0.0, face),
            (vmax, face),
            (vmax, face + std::f32::consts::PI),
            (vmax, a.me.heading),
            (0.5 * vmax, face + 1.2),
            (0.5 * vmax, face - 1.2),
        ];
        let (speed, heading) = if self.config.smooth == 0 {
            evolve(&mut self.rng, &mut self.pop, &ev, vmax, &seeds, |s, h| {
                fitness(&scene, &weights, s, h)
            })
        } else {
            let sigma = self.config.smooth_sigma;
            self.copies.resize_with(self.config.smooth, Vec::new);
            for copy in &mut self.copies {
                copy.clear();
                for m in &near {
                    let d =
                        Vec2::new(gauss(&mut self.smooth_rng), gauss(&mut self.smooth_rng)) * sigma;
                    copy.push(EnemyModel {
                        pos: m.pos + d,
                        next: m.next + d,
                        ..*m
                    });
                }
            }
            let scenes: Vec<Scene<'_>> = self
                .copies
                .iter()
                .map(|foes| {
                    Scene::new(&self.params, &self.planner, me, foes, &shields, &mates)
                        .with_team_fire(&self.shots, &undecided, impatient)
                })
                .collect();
            let k = scenes.len() as f32;
            evolve(&mut self.rng, &mut self.pop, &ev, vmax, &seeds, |s, h| {
                scenes
                    .iter()
                    .map(|sc| fitness(sc, &weights, s, h))
                    .sum::<f32>()
                    / k
            })
        };
        // reduce_angle, not wrap_angle: it rounds in-range headings too, and the recorded
        // matches (tests/golden) were played with that rounding.
        let heading = plugins_sdk::rules::reduce_angle(heading);
        let next = me + unit(heading) * speed * dt;
        let task = if next.distance(nearest) > me.distance(nearest) + 0.5 * max_step
            && advantage(nearest, closest.heading, me) > 0.0
        {
            Task::Escape
        } else {
            Task::Chase
        };
        Command {
            id,
            speed,
            heading,
            task,
            subgoal: to_sdk(if task == Task::Chase { nearest } else { next }),
        }
    }
}

impl Strategy for Heuristic {
    const NAME: &'static str = "heuristic";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "evolutionary attack: per-step population of next moves scored by hits made - hits taken - collision risk (SPEC §8)";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        // Unknown keys are refused, so a typo never passes silently.
        let config = Config::parse(info.config.as_str())?;
        let params = info.params;
        let enemy_x = enemy_spawn_x(&params, info.side);
        let evolution = Evolution::default();
        Ok(Heuristic {
            config,
            smooth_rng: ChaCha8Rng::seed_from_u64(info.seed ^ 0x5300_7e11),
            copies: Vec::new(),
            planner: Planner::new(&info.map, &params),
            map: info.map.clone(),
            params,
            tracker: Tracker::new(),
            prediction: Prediction::default(),
            predicted_at: None,
            rng: ChaCha8Rng::seed_from_u64(info.seed),
            evolution,
            weights: Weights::default(),
            scale: info.scale,
            enemy_x,
            pop: Vec::with_capacity(evolution.population),
            centroid: Vec2::ZERO,
            ahead: false,
            team: Vec::new(),
            planned: Vec::new(),
            decided: Vec::new(),
            shots: Vec::new(),
            current: 0,
            models: Vec::new(),
            engaged: vec![0; info.scale as usize],
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        self.refresh_prediction(view.step);
        self.team.clear();
        self.team
            .extend(view.agents.iter().map(|a| to_glam(a.me.pos)));
        self.ahead = view.agents.len() > view.enemies_alive as usize;
        self.centroid = self.team.iter().copied().sum::<Vec2>() / self.team.len().max(1) as f32;
        self.planned.clear();
        self.planned.extend_from_slice(&self.team);
        self.models.clear();
        self.models.extend(
            self.tracker
                .tracks()
                .iter()
                .map(|t| EnemyModel::from_track(t, &self.team, &self.planner, &self.params)),
        );
        // Nearest to an enemy first, so that the ones behind know where the front will be.
        let order = nearest_first(&self.team, self.models.iter().map(|m| m.pos));
        self.decided.clear();
        self.decided.resize(self.team.len(), false);
        self.shots.clear();
        let start = out.len();
        for k in order {
            self.current = k;
            let cmd = self.decide_agent(&view.agents[k]);
            self.planned[k] = self.team[k] + unit(cmd.heading) * cmd.speed * self.params.dt;
            self.decided[k] = true;
            // Whom it will shoot: the nearest enemy in its sector after the move (SPEC §4).
            let at = self.planned[k];
            let shot = self
                .models
                .iter()
                .filter(|m| m.hittable_from(at, cmd.heading, &self.params, &self.planner))
                .min_by(|x, y| {
                    x.next
                        .distance_squared(at)
                        .total_cmp(&y.next.distance_squared(at))
                });
            if let Some(m) = shot {
                self.shots.push(m.id);
            }
            out.push(cmd);
        }
        out[start..].sort_by_key(|c| c.id);
        Ok(())
    }
}

plugins_sdk::export_strategy!(Heuristic);

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, EnemyInfo, RVec, Side, Vec2f};

    fn info(seed: u64) -> MatchInfo {
        MatchInfo {
            scale: 2,
            side: Side::Red,
            seed,
            params: Params::default(),
            map: MapInfo {
                width: 30.0,
                height: 20.0,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: "".into(),
        }
    }

    fn view() -> TeamView {
        let e = EnemyInfo {
            id: 4,
            pos: Vec2f::new(11.0, 10.0),
            vel: Vec2f::new(-1.0, 0.0),
            heading: std::f32::consts::PI,
        };
        let agent = |id: u32, x: f32, y: f32| AgentView {
            me: AgentState {
                id,
                pos: Vec2f::new(x, y),
                vel: Vec2f::ZERO,
                heading: 0.0,
            },
            task: Task::Search,
            subgoal: Vec2f::new(x, y),
            allies: RVec::new(),
            enemies: vec![e].into(),
        };
        TeamView {
            step: 0,
            agents: vec![agent(0, 9.5, 10.0), agent(1, 3.0, 3.0)].into(),
            intel: vec![e].into(),
            enemies_alive: 1,
        }
    }

    #[test]
    fn same_seed_same_commands_one_per_agent() {
        let run = |seed| {
            let mut h = Heuristic::new(&info(seed)).expect("creates");
            let mut out = RVec::new();
            h.decide(&view(), &mut out).expect("decides");
            out.into_vec()
        };
        let a = run(5);
        assert_eq!(a, run(5));
        assert_eq!(a.iter().map(|c| c.id).collect::<Vec<_>>(), vec![0, 1]);
        // Agent 0 has the enemy in reach: it evolves a move and declares a chase of it (or an
        // escape); agent 1 is far away and searches.
        assert!(matches!(a[0].task, Task::Chase | Task::Escape));
        assert_eq!(a[1].task, Task::Search);
        assert!(
            a.iter()
                .all(|c| c.speed.is_finite() && c.heading.is_finite())
        );
    }

    #[test]
    fn an_unknown_key_is_refused() {
        let mut i = info(1);
        i.config = "population = 3".into();
        assert!(Heuristic::new(&i).is_err());
    }

    #[test]
    fn smoothing_changes_only_the_search_in_contact() {
        let run = |config: &str| {
            let mut i = info(5);
            i.config = config.into();
            let mut h = Heuristic::new(&i).expect("creates");
            let mut out = RVec::new();
            h.decide(&view(), &mut out).expect("decides");
            out.into_vec()
        };
        let plain = run("");
        let smooth = run("smooth = 8\nsmooth_sigma = 0.05");
        assert_eq!(smooth, run("smooth = 8\nsmooth_sigma = 0.05"));
        // Agent 1 has nothing in reach: it searches exactly as without smoothing.
        assert_eq!(smooth[1], plain[1]);
        assert!(matches!(smooth[0].task, Task::Chase | Task::Escape));
        assert!(smooth[0].speed.is_finite() && smooth[0].heading.is_finite());
    }
}
