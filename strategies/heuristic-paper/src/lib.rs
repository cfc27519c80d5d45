//! `heuristic-paper`: the paper's evolutionary heuristic (SPEC §8, ref. liu2022evolutionary) as
//! described there and nothing more (design in `strategies/heuristic-paper/README.md`).
//!
//! Each step, every agent with an enemy within `reach` and in sight evolves a small population
//! of candidate next moves (speed, heading) with the evolutionary core of `heuristic`
//! ([`strategy_heuristic::evolve`]) and takes the fittest, where the fitness is exactly three
//! terms at unit weights: expected hits made − expected hits taken − collision risk
//! ([`fitness`]). An agent with no enemy in reach heads for the nearest known enemy along the
//! toolkit's planner. None of `heuristic`'s extras (trap and volley terms, threat weight,
//! guidance terms, shielding and decide order, patience, cohesion) are used.

#![deny(missing_docs)]

use glam::Vec2;
use plugins_sdk::{AgentView, Command, MapInfo, MatchInfo, Params, RVec, Strategy, Task, TeamView};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use strategy_heuristic::{Evolution, evolve, lane_of, sweep_goal};
use toolkit::{
    geometry::{advantage, enemy_spawn_x, heading_of, line_of_sight, to_glam, to_sdk, unit},
    planner::Planner,
    predict::Tracker,
    threat::EnemyModel,
};

mod config;
mod fitness;

pub use config::{Config, KEYS};
pub use fitness::{Order, Scene, Terms, fitness, terms};

/// Radius within which an approaching agent steers around its allies, m (as `heuristic`).
pub const AVOID_RADIUS: f32 = 0.9;

/// The default `reach`: an enemy this close can be in range after one step of either side,
/// ρ1 + 2·v_max·δt.
pub fn default_reach(params: &Params) -> f32 {
    params.attack_radius + 2.0 * params.max_speed * params.dt
}

/// The paper's Heuristic of SPEC §8, with its three fitness terms only.
pub struct HeuristicPaper {
    params: Params,
    map: MapInfo,
    planner: Planner,
    tracker: Tracker,
    rng: ChaCha8Rng,
    evolution: Evolution,
    /// Every move at full speed (config `full_speed`, default true).
    full_speed: bool,
    /// Whose shots resolve first (the expected hits follow `fire_order`).
    order: Order,
    scale: u32,
    enemy_x: f32,
    /// Centres of the map's covering circles.
    circles: Vec<Vec2>,
    /// Our agents' positions this step, in view order.
    team: Vec<Vec2>,
    /// One-step models of the known enemies.
    models: Vec<EnemyModel>,
    /// Scratch: (speed, heading, fitness) of the population.
    pop: Vec<(f32, f32, f32)>,
}

impl HeuristicPaper {
    /// Where an agent with no enemy in reach heads: the nearest known enemy, else a sweep of
    /// the enemy spawn zone along its own lane, then random free points.
    fn approach_goal(&mut self, id: u32, me: Vec2) -> Vec2 {
        if let Some(t) = self.tracker.tracks().iter().min_by(|a, b| {
            a.pos
                .distance_squared(me)
                .total_cmp(&b.pos.distance_squared(me))
        }) {
            return self.planner.nearest_free(t.pos);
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
                m.pos.distance(me) <= self.evolution.reach
                    && line_of_sight(me, m.pos, self.planner.rects())
            })
            .copied()
            .collect();
        let Some(closest) = near
            .iter()
            .min_by(|x, y| {
                x.next
                    .distance_squared(me)
                    .total_cmp(&y.next.distance_squared(me))
            })
            .copied()
        else {
            let goal = self.approach_goal(id, me);
            let (h, len) = self.planner.steer(me, goal, max_step, a.me.heading);
            let h = self.planner.avoid(me, h, len, &allies, AVOID_RADIUS);
            return Command {
                id,
                speed: len / dt,
                heading: h,
                task: Task::Search,
                subgoal: to_sdk(goal),
            };
        };
        let scene = Scene::new(
            &self.params,
            self.order,
            &self.planner,
            me,
            &near,
            &allies,
            &self.circles,
        );
        let nearest = closest.next;
        let face = heading_of(nearest - me, a.me.heading);
        let vmax = self.params.max_speed;
        // Seeds: full speed at the nearest enemy first (ties keep the earlier candidate, so a
        // scene with no shot either way closes in), stand facing it, back away, keep the last
        // heading, two half-speed flank moves; the rest uniform random.
        let seeds = [
            (vmax, face),
            (0.0, face),
            (vmax, face + std::f32::consts::PI),
            (vmax, a.me.heading),
            (0.5 * vmax, face + 1.2),
            (0.5 * vmax, face - 1.2),
        ];
        let ev = self.evolution;
        let seeds = &seeds[..seeds.len().min(ev.population)];
        let full = self.full_speed;
        // At full speed the search still draws speeds (the same random stream either way) but
        // every candidate is scored, and played, at v_max.
        let (speed, heading) = evolve(&mut self.rng, &mut self.pop, &ev, vmax, seeds, |s, h| {
            fitness(&scene, if full { vmax } else { s }, h)
        });
        let speed = if full { vmax } else { speed };
        let heading = plugins_sdk::rules::wrap_angle(heading);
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

impl Strategy for HeuristicPaper {
    const NAME: &'static str = "heuristic-paper";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "the paper's evolutionary heuristic: per-step population of next moves scored by hits made - hits taken - collision risk, unit weights, no extras (SPEC §8); config keys: population, generations, elite, sigma_heading, sigma_speed, anneal, reach, full_speed, fire_order_aware";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let params = info.params;
        let config = Config::parse(info.config.as_str())?;
        let evolution = config.resolve(default_reach(&params))?;
        Ok(HeuristicPaper {
            planner: Planner::new(&info.map, &params),
            map: info.map.clone(),
            enemy_x: enemy_spawn_x(&params, info.side),
            params,
            tracker: Tracker::new(),
            rng: ChaCha8Rng::seed_from_u64(info.seed),
            evolution,
            full_speed: config.full_speed(),
            order: if config.fire_order_aware() {
                Order::of(&params, info.side)
            } else {
                Order::Together
            },
            scale: info.scale,
            circles: info.map.circles.iter().map(|c| to_glam(c.center)).collect(),
            team: Vec::new(),
            models: Vec::new(),
            pop: Vec::with_capacity(evolution.population),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        self.team.clear();
        self.team
            .extend(view.agents.iter().map(|a| to_glam(a.me.pos)));
        self.models.clear();
        self.models.extend(
            self.tracker
                .tracks()
                .iter()
                .map(|t| EnemyModel::from_track(t, &self.team, &self.planner, &self.params)),
        );
        // Every agent decides on its own, in view order (ids ascending).
        for a in view.agents.iter() {
            let cmd = self.decide_agent(a);
            out.push(cmd);
        }
        Ok(())
    }
}

plugins_sdk::export_strategy!(HeuristicPaper);
