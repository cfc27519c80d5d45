//! The state of a match and its step function, in SPEC order: commands → motion (§2) →
//! collision events (§2) → sector attacks (§4; simultaneous unless `fire_order` says blue first)
//! → rewards (§5) → outcome (§4).

use plugins_sdk::{
    AgentState, AgentView, AllyInfo, Command, EnemyInfo, FireOrder, FireRule, IntelMode, Params,
    Side, Task, TeamView,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::combat::{Outcome, Shot, in_sector, outcome};
use super::dynamics::{cut_move, touches_cover};
use super::perception::{delivered, in_window, line_of_sight, sense};
use super::reward::{TeamReward, agent_rl};
use super::rng::{Stream, stream};
use super::scenario::{Scenario, ScenarioError};
use crate::math::{Vec2, to_glam, to_sdk, wrap_angle};

/// One agent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    /// Id within its team.
    pub id: u32,
    /// Position, m.
    pub pos: Vec2,
    /// Velocity of its last step (actual displacement / δt), m/s.
    pub vel: Vec2,
    /// Last commanded heading, rad.
    pub heading: f32,
    /// Last commanded (clamped) speed, m/s.
    pub speed: f32,
    /// Declared task.
    pub task: Task,
    /// Declared subgoal.
    pub subgoal: Vec2,
    /// Alive flag; dead agents never act or appear.
    pub alive: bool,
}

impl Agent {
    fn state(&self) -> AgentState {
        AgentState {
            id: self.id,
            pos: to_sdk(self.pos),
            vel: to_sdk(self.vel),
            heading: self.heading,
        }
    }
}

/// What a team's answer got wrong (SPEC §7).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CommandFault {
    /// Not one command per living agent.
    #[error("returned {got} commands for {expected} living agents")]
    WrongCount {
        /// Living agents.
        expected: usize,
        /// Commands returned.
        got: usize,
    },
    /// A command for an agent that does not exist or is dead.
    #[error("returned a command for agent id {0}, which is not a living agent of the team")]
    UnknownId(u32),
    /// Two commands for one agent.
    #[error("returned two commands for agent id {0}")]
    DuplicateId(u32),
    /// NaN or infinite speed, heading or subgoal.
    #[error("returned a non-finite {field} ({value}) for agent id {id}")]
    NonFinite {
        /// Agent id.
        id: u32,
        /// `speed`, `heading` or `subgoal`.
        field: &'static str,
        /// The value as printed.
        value: String,
    },
}

/// What happened during one step (for replays and metrics).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepEvents {
    /// Every shot fired.
    pub shots: Vec<Shot>,
    /// Agents eliminated this step, (side, id).
    pub eliminated: Vec<(Side, u32)>,
    /// Agents with a collision event this step, (side, id).
    pub collisions: Vec<(Side, u32)>,
}

impl StepEvents {
    /// Whether shot `i` of [`StepEvents::shots`] eliminated its target: it hit, and no earlier
    /// shot of this step hit the same target (the first hit in shot order is credited, SPEC §4).
    /// Shots are in blue-then-red, id order; under `fire_order = "blue-first"` a red agent
    /// eliminated by blue's shots has no shot, so the credit is the same in both orders.
    pub fn is_kill(&self, i: usize) -> bool {
        let shot = &self.shots[i];
        shot.hit
            && !self.shots[..i]
                .iter()
                .any(|s| s.hit && s.side == shot.side && s.target == shot.target)
    }

    /// The shots that eliminated their targets (see [`StepEvents::is_kill`]).
    pub fn kills(&self) -> impl Iterator<Item = &Shot> {
        (0..self.shots.len())
            .filter(|&i| self.is_kill(i))
            .map(|i| &self.shots[i])
    }

    fn clear(&mut self) {
        self.shots.clear();
        self.eliminated.clear();
        self.collisions.clear();
    }
}

/// A match in progress.
#[derive(Clone, Debug)]
pub struct World {
    /// Parameters in force.
    pub params: Params,
    /// The instance.
    pub scenario: Scenario,
    /// Agents per side (`Side as usize`), indexed by id.
    pub agents: [Vec<Agent>; 2],
    /// Completed steps.
    pub step: u32,
    /// Reward accounting per side.
    pub rewards: [TeamReward; 2],
    /// Collision events per side so far.
    pub collisions: [u64; 2],
    /// Eliminations made per side so far.
    pub eliminations: [u32; 2],
    /// The outcome once decided.
    pub outcome: Option<Outcome>,
    combat_rng: ChaCha8Rng,
    comms_rng: ChaCha8Rng,
    noise_rng: ChaCha8Rng,
    collided: [Vec<bool>; 2],
}

impl World {
    /// Starts a match on the instance of (seed, N, params).
    pub fn new(seed: u64, scale: u32, params: Params) -> Result<World, ScenarioError> {
        let scenario = Scenario::generate(seed, scale, &params)?;
        Ok(World::from_scenario(scenario, params))
    }

    /// Starts a match on a given instance.
    pub fn from_scenario(scenario: Scenario, params: Params) -> World {
        let agents = [0, 1].map(|s| {
            scenario.spawns[s]
                .iter()
                .enumerate()
                .map(|(i, sp)| Agent {
                    id: i as u32,
                    pos: sp.pos,
                    vel: Vec2::ZERO,
                    heading: sp.heading,
                    speed: 0.0,
                    task: Task::Search,
                    subgoal: sp.pos,
                    alive: true,
                })
                .collect::<Vec<_>>()
        });
        let n = scenario.scale as usize;
        let seed = scenario.seed;
        World {
            params,
            rewards: [TeamReward::default(), TeamReward::default()],
            collisions: [0; 2],
            eliminations: [0; 2],
            outcome: None,
            combat_rng: stream(seed, Stream::Combat),
            comms_rng: stream(seed, Stream::Comms),
            noise_rng: stream(seed, Stream::Noise),
            collided: [vec![false; n], vec![false; n]],
            agents,
            step: 0,
            scenario,
        }
    }

    /// Living agents of a side.
    pub fn alive(&self, side: Side) -> usize {
        self.agents[side as usize]
            .iter()
            .filter(|a| a.alive)
            .count()
    }

    /// Checks that `cmds` holds exactly one finite command per living agent of `side`.
    pub fn check_commands(&self, side: Side, cmds: &[Command]) -> Result<(), CommandFault> {
        let team = &self.agents[side as usize];
        let expected = team.iter().filter(|a| a.alive).count();
        if cmds.len() != expected {
            return Err(CommandFault::WrongCount {
                expected,
                got: cmds.len(),
            });
        }
        let mut seen = [0u64; 1];
        let mut seen_big = Vec::new();
        for c in cmds {
            match team.get(c.id as usize) {
                Some(a) if a.alive => {}
                _ => return Err(CommandFault::UnknownId(c.id)),
            }
            let dup = if team.len() <= 64 {
                let bit = 1u64 << c.id;
                let d = seen[0] & bit != 0;
                seen[0] |= bit;
                d
            } else {
                let d = seen_big.contains(&c.id);
                seen_big.push(c.id);
                d
            };
            if dup {
                return Err(CommandFault::DuplicateId(c.id));
            }
            let bad = |field, value: String| CommandFault::NonFinite {
                id: c.id,
                field,
                value,
            };
            if !c.speed.is_finite() {
                return Err(bad("speed", c.speed.to_string()));
            }
            if !c.heading.is_finite() {
                return Err(bad("heading", c.heading.to_string()));
            }
            if !c.subgoal.is_finite() {
                return Err(bad(
                    "subgoal",
                    format!("({}, {})", c.subgoal.x, c.subgoal.y),
                ));
            }
        }
        Ok(())
    }

    /// Advances one step with checked commands for both sides (see [`World::check_commands`]).
    /// Returns the outcome if the match is now over.
    pub fn step(&mut self, cmds: [&[Command]; 2], events: &mut StepEvents) -> Option<Outcome> {
        events.clear();
        let p = self.params;
        let h = p.subtask_steps.max(1);
        if self.step.is_multiple_of(h) {
            for s in 0..2 {
                self.rewards[s].window_start = self.agents[s].iter().map(|a| a.pos).collect();
            }
        }
        // Commands and motion (§2).
        for s in 0..2 {
            for c in cmds[s] {
                let a = &mut self.agents[s][c.id as usize];
                a.speed = c.speed.clamp(0.0, p.max_speed);
                a.heading = wrap_angle(c.heading);
                a.task = c.task;
                a.subgoal = to_glam(c.subgoal);
                let (sin, cos) = a.heading.sin_cos();
                let d = Vec2::new(cos, sin) * (p.dt * a.speed);
                let m = cut_move(a.pos, d, p.body_radius, &p, &self.scenario.rects);
                a.vel = (m.pos - a.pos) / p.dt;
                a.pos = m.pos;
                self.collided[s][c.id as usize] = m.cut;
            }
        }
        // Collision events (§2): cut moves, agent–agent contacts, covering circles.
        let min_d2 = (2.0 * p.body_radius).powi(2);
        for s in 0..2 {
            for i in 0..self.agents[s].len() {
                let a = self.agents[s][i];
                if !a.alive {
                    continue;
                }
                let mut hit = self.collided[s][i] || touches_cover(a.pos, &p, &self.scenario);
                if !hit {
                    hit = (0..2).any(|t| {
                        self.agents[t].iter().any(|b| {
                            b.alive
                                && !(t == s && b.id == a.id)
                                && b.pos.distance_squared(a.pos) < min_d2
                        })
                    });
                }
                self.collided[s][i] = hit;
                if hit {
                    events.collisions.push((side_of(s), a.id));
                }
            }
            self.collisions[s] += events
                .collisions
                .iter()
                .filter(|(side, _)| *side as usize == s)
                .count() as u64;
        }
        // Sector attacks (§4): every agent or only chasers fire (`fire`); the shots resolve all
        // at once, or blue's first so that a red agent they eliminate does not fire (`fire_order`).
        let half = 0.5 * p.attack_angle;
        let mut lost = [0u32; 2];
        let mut resolved = 0;
        for s in 0..2 {
            if s == 1 && p.fire_order == FireOrder::BlueFirst {
                resolve_shots(&mut self.agents, events, resolved, &mut lost);
                resolved = events.shots.len();
            }
            let e = 1 - s;
            let fires = |a: &Agent| match p.fire {
                FireRule::Auto => true,
                FireRule::ChaseOnly => a.task == Task::Chase,
            };
            for a in self.agents[s].iter().filter(|a| a.alive && fires(a)) {
                let target = self.agents[e]
                    .iter()
                    .filter(|b| {
                        b.alive
                            && in_sector(a.pos, a.heading, b.pos, p.attack_radius, half)
                            && line_of_sight(a.pos, b.pos, &self.scenario.rects)
                    })
                    .min_by(|x, y| {
                        x.pos
                            .distance_squared(a.pos)
                            .total_cmp(&y.pos.distance_squared(a.pos))
                    });
                if let Some(b) = target {
                    let hit = self.combat_rng.random::<f32>() < p.hit_probability;
                    events.shots.push(Shot {
                        side: side_of(s),
                        shooter: a.id,
                        target: b.id,
                        hit,
                    });
                }
            }
        }
        resolve_shots(&mut self.agents, events, resolved, &mut lost);
        // Rewards (§5) over the agents that acted this step.
        for s in 0..2 {
            let rl: f64 = cmds[s]
                .iter()
                .map(|c| {
                    let a = &self.agents[s][c.id as usize];
                    let start = self.rewards[s].window_start[c.id as usize];
                    agent_rl(
                        self.collided[s][c.id as usize],
                        a.subgoal,
                        a.pos,
                        start,
                        p.avoidance_weight as f64,
                        p.body_radius,
                    )
                })
                .sum();
            let r_env = lost[1 - s] as f64 - lost[s] as f64;
            self.eliminations[s] += lost[1 - s];
            self.rewards[s].add_step(rl, r_env);
        }
        self.step += 1;
        let out = outcome(
            [self.alive(Side::Blue), self.alive(Side::Red)],
            self.step,
            p.max_steps,
        );
        if self.step.is_multiple_of(h) || out.is_some() {
            for r in &mut self.rewards {
                r.close_window();
            }
        }
        self.outcome = out;
        out
    }

    /// Fills `view` with what `side` knows now (SPEC §3). Draws message-loss and sensor-noise
    /// numbers from their own streams, so the same seed gives the same views.
    pub fn observe(&mut self, side: Side, view: &mut TeamView) {
        let p = self.params;
        let (s, e) = (side as usize, 1 - side as usize);
        view.step = self.step;
        view.enemies_alive = self.agents[e].iter().filter(|a| a.alive).count() as u32;
        view.intel.clear();
        let living = self.agents[s].iter().filter(|a| a.alive).count();
        view.agents.truncate(living);
        let mut k = 0;
        for i in 0..self.agents[s].len() {
            let me = self.agents[s][i];
            if !me.alive {
                continue;
            }
            if k == view.agents.len() {
                view.agents.push(AgentView {
                    me: me.state(),
                    task: me.task,
                    subgoal: to_sdk(me.subgoal),
                    allies: Default::default(),
                    enemies: Default::default(),
                });
            }
            let v = &mut view.agents[k];
            k += 1;
            v.me = me.state();
            v.task = me.task;
            v.subgoal = to_sdk(me.subgoal);
            v.allies.clear();
            v.enemies.clear();
            for b in self.agents[s].iter() {
                if b.alive
                    && b.id != me.id
                    && in_window(me.pos, b.pos, &p)
                    && delivered(p.message_loss, &mut self.comms_rng)
                {
                    v.allies.push(AllyInfo {
                        state: b.state(),
                        task: b.task,
                        subgoal: to_sdk(b.subgoal),
                    });
                }
            }
            for b in self.agents[e].iter() {
                if b.alive
                    && in_window(me.pos, b.pos, &p)
                    && line_of_sight(me.pos, b.pos, &self.scenario.rects)
                {
                    let (pos, vel) =
                        sense(me.pos, b.pos, b.vel, p.sensor_noise, &mut self.noise_rng);
                    v.enemies.push(EnemyInfo {
                        id: b.id,
                        pos: to_sdk(pos),
                        vel: to_sdk(vel),
                        heading: b.heading,
                    });
                }
            }
        }
        match p.intel {
            IntelMode::Global => {
                for b in self.agents[e].iter().filter(|b| b.alive) {
                    let observer = self.agents[s]
                        .iter()
                        .filter(|a| a.alive)
                        .min_by(|x, y| {
                            x.pos
                                .distance_squared(b.pos)
                                .total_cmp(&y.pos.distance_squared(b.pos))
                        })
                        .map_or(b.pos, |a| a.pos);
                    let (pos, vel) =
                        sense(observer, b.pos, b.vel, p.sensor_noise, &mut self.noise_rng);
                    view.intel.push(EnemyInfo {
                        id: b.id,
                        pos: to_sdk(pos),
                        vel: to_sdk(vel),
                        heading: b.heading,
                    });
                }
            }
            IntelMode::Local => {
                for a in view.agents.iter() {
                    for en in a.enemies.iter() {
                        if view.intel.iter().any(|x| x.id == en.id) {
                            continue;
                        }
                        if delivered(p.message_loss, &mut self.comms_rng) {
                            view.intel.push(*en);
                        }
                    }
                }
                view.intel.sort_by_key(|x| x.id);
            }
        }
    }
}

/// Eliminates the targets of the shots from index `from` on that are kills
/// ([`StepEvents::is_kill`]), recording them in `events.eliminated` and `lost` (per side).
fn resolve_shots(
    agents: &mut [Vec<Agent>; 2],
    events: &mut StepEvents,
    from: usize,
    lost: &mut [u32; 2],
) {
    for i in from..events.shots.len() {
        if !events.is_kill(i) {
            continue;
        }
        let shot = events.shots[i];
        let e = 1 - shot.side as usize;
        let b = &mut agents[e][shot.target as usize];
        b.alive = false;
        b.vel = Vec2::ZERO;
        lost[e] += 1;
        events.eliminated.push((side_of(e), b.id));
    }
}

fn side_of(s: usize) -> Side {
    if s == 0 { Side::Blue } else { Side::Red }
}
