//! A gym-like training environment over the simulation, for learned strategies.
//!
//! The learner plays one side; the opponent is any [`StrategySource`] (a loaded plugin or an
//! in-process strategy) driven by the same [`Stepper`] as a match. [`TrainEnv::reset`] starts the instance of
//! a seed and returns the learner's [`TeamView`] (the same SDK view a plugin gets);
//! [`TrainEnv::step`] takes the learner's commands, lets the opponent decide, advances the world
//! and returns per-agent reward terms of SPEC §5 (collision event, R_l from the declared
//! subgoal, eliminations) plus r_env and whether the match is over. Everything is determined by
//! the seed, so the same seed and the same commands give the same trajectory.

use std::sync::Arc;

use plugins_sdk::{Command, MapInfo, MatchInfo, Params, RVec, Side, StrategyBox, TeamView, Winner};

use crate::{game::Entrant, plugin::StrategySource, stepper::Stepper};

use arena_world::{
    ScenarioError, StepEvents, World, combat::Outcome, reward::agent_rl, rng::strategy_seed,
    world::CommandFault,
};

/// Why the environment could not go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// The instance cannot be generated.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The opponent could not be created, failed or answered wrongly.
    #[error("the opponent {name} failed: {message}")]
    Opponent {
        /// Its name.
        name: String,
        /// What happened.
        message: String,
    },
    /// The learner's commands are invalid (SPEC §7 would forfeit the match).
    #[error("the learner's commands are invalid: {0}")]
    Learner(#[from] CommandFault),
    /// `step` before `reset`, or after the match ended.
    #[error("step called without a running match; call reset first")]
    NotRunning,
}

/// The reward terms of one learner agent for one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentStep {
    /// Agent id.
    pub id: u32,
    /// It had a collision event this step (r_a = −1).
    pub collided: bool,
    /// Its R_l term ε1·r_a + (1 − ε1)·r_b from its declared subgoal (SPEC §5).
    pub r_l: f64,
    /// Enemies its shots eliminated this step.
    pub kills: u32,
    /// It was eliminated this step.
    pub eliminated: bool,
}

/// What one step did, from the learner's side.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutcome {
    /// One entry per learner agent that acted this step (alive at its start), in id order.
    pub agents: Vec<AgentStep>,
    /// Enemies eliminated minus allies lost this step (the per-step share of r_env).
    pub r_env: f64,
    /// The match is over (the learner's view is then not refreshed).
    pub done: bool,
    /// The outcome once over.
    pub outcome: Option<Outcome>,
}

impl StepOutcome {
    /// +1 if the learner won, −1 if it lost, 0 for a draw or a match still running.
    pub fn result_for(&self, side: Side) -> f64 {
        match self.outcome.map(|o| o.winner) {
            Some(Winner::Blue) if side == Side::Blue => 1.0,
            Some(Winner::Red) if side == Side::Red => 1.0,
            Some(Winner::Blue) | Some(Winner::Red) => -1.0,
            _ => 0.0,
        }
    }
}

/// The training environment: one match at a time between the learner and an opponent, on the
/// same [`Stepper`] a match uses. The opponent's decide calls are not timed against the hang
/// limit (training must not depend on the machine's speed); its errors and malformed answers
/// end the episode with [`EnvError::Opponent`].
pub struct TrainEnv {
    scale: u32,
    params: Params,
    side: Side,
    opponent: Entrant,
    stepper: Option<Stepper>,
    opp: Option<StrategyBox>,
    map: MapInfo,
    seed: u64,
    empty: TeamView,
    running: bool,
}

impl std::fmt::Debug for TrainEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrainEnv")
            .field("scale", &self.scale)
            .field("side", &self.side)
            .field("seed", &self.seed)
            .field("running", &self.running)
            .finish_non_exhaustive()
    }
}

impl TrainEnv {
    /// An environment where the learner plays `side` at scale N against `opponent`.
    pub fn new(scale: u32, params: Params, side: Side, opponent: Entrant) -> Self {
        Self {
            scale,
            params,
            side,
            opponent,
            stepper: None,
            opp: None,
            map: MapInfo {
                width: params.field_width,
                height: params.field_height,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            seed: 0,
            empty: TeamView::default(),
            running: false,
        }
    }

    /// An environment against an in-process or loaded strategy with an empty configuration.
    pub fn against(
        scale: u32,
        params: Params,
        side: Side,
        source: Arc<dyn StrategySource>,
    ) -> Self {
        Self::new(scale, params, side, Entrant::new(source))
    }

    /// The learner's side.
    pub fn side(&self) -> Side {
        self.side
    }

    /// Agents per team.
    pub fn scale(&self) -> u32 {
        self.scale
    }

    /// Parameters in force.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The static map of the current instance.
    pub fn map(&self) -> &MapInfo {
        &self.map
    }

    /// The world (read-only), once reset.
    pub fn world(&self) -> Option<&World> {
        self.stepper.as_ref().map(Stepper::world)
    }

    /// What the learner would get as its [`MatchInfo`] in a real match of this seed.
    pub fn match_info(&self) -> MatchInfo {
        MatchInfo {
            scale: self.scale,
            side: self.side,
            seed: strategy_seed(self.seed, self.side),
            params: self.params,
            map: self.map.clone(),
            config: Default::default(),
        }
    }

    /// Starts the instance of `seed` and returns the learner's first view.
    pub fn reset(&mut self, seed: u64) -> Result<&TeamView, EnvError> {
        let mut stepper = Stepper::new(seed, self.scale, self.params)?;
        self.map = stepper.map().clone();
        self.seed = seed;
        let (created, _) = stepper.create(self.side.other(), &self.opponent);
        let opp = created.map_err(|e| EnvError::Opponent {
            name: self.opponent.id().name,
            message: e.to_string(),
        })?;
        stepper.observe();
        self.opp = Some(opp);
        self.stepper = Some(stepper);
        self.running = true;
        Ok(self.view())
    }

    /// The learner's current view (refreshed by `reset` and by every `step` that did not end
    /// the match).
    pub fn view(&self) -> &TeamView {
        match &self.stepper {
            Some(s) => s.view(self.side),
            None => &self.empty,
        }
    }

    /// Plays one step with the learner's `commands` (one per living agent, as in a match).
    pub fn step(&mut self, commands: &[Command]) -> Result<StepOutcome, EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        let (Some(stepper), Some(opp)) = (self.stepper.as_mut(), self.opp.as_mut()) else {
            return Err(EnvError::NotRunning);
        };
        let me = self.side;
        let other = me.other();
        stepper.set_commands(me, commands)?;
        let d = stepper.decide(other, opp, f64::INFINITY, |_| {});
        if let Some(f) = d.fault {
            self.running = false;
            return Err(EnvError::Opponent {
                name: self.opponent.id().name,
                message: f.message,
            });
        }
        let outcome = stepper.advance();
        let (agents, r_env) = team_step(stepper.world(), stepper.events(), me, commands);
        let done = outcome.is_some();
        if done {
            self.running = false;
        } else {
            stepper.observe();
        }
        Ok(StepOutcome {
            agents,
            r_env,
            done,
            outcome,
        })
    }
}

/// The reward terms of `side`'s agents for the step that `world` and `events` just played with
/// `side`'s `commands` (one [`AgentStep`] per commanded agent, in id order), and `side`'s share of
/// r_env for the step (enemies eliminated minus allies lost). [`TrainEnv::step`] uses it for the
/// learner; a caller stepping a [`Stepper`] itself (both teams from outside) uses it per side.
pub fn team_step(
    world: &World,
    events: &StepEvents,
    side: Side,
    commands: &[Command],
) -> (Vec<AgentStep>, f64) {
    let me = side;
    let other = me.other();
    let s = me as usize;
    let p = world.params;
    let mut agents: Vec<AgentStep> = commands
        .iter()
        .map(|c| {
            let a = &world.agents[s][c.id as usize];
            let collided = events
                .collisions
                .iter()
                .any(|&(sd, id)| sd == me && id == c.id);
            let start = world.rewards[s].window_start[c.id as usize];
            AgentStep {
                id: c.id,
                collided,
                r_l: agent_rl(
                    collided,
                    a.subgoal,
                    a.pos,
                    start,
                    p.avoidance_weight as f64,
                    p.body_radius,
                ),
                kills: 0,
                eliminated: !a.alive,
            }
        })
        .collect();
    agents.sort_by_key(|a| a.id);
    // Each elimination is credited to the shot the world credits it to.
    for shot in events.kills().filter(|s| s.side == me) {
        if let Some(a) = agents.iter_mut().find(|a| a.id == shot.shooter) {
            a.kills += 1;
        }
    }
    let lost = events.eliminated.iter().filter(|(sd, _)| *sd == me).count() as f64;
    let won = events
        .eliminated
        .iter()
        .filter(|(sd, _)| *sd == other)
        .count() as f64;
    (agents, won - lost)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plugin::InProcess;
    use plugins_sdk::{Strategy, Task, Vec2f};

    /// Every agent walks east at full speed, declaring a point 1 m ahead.
    struct East;
    impl Strategy for East {
        const NAME: &'static str = "east";
        const VERSION: &'static str = "0";
        fn new(_: &MatchInfo) -> Result<Self, String> {
            Ok(East)
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            for a in view.agents.iter() {
                out.push(Command {
                    id: a.me.id,
                    speed: 2.0,
                    heading: 0.0,
                    task: Task::Search,
                    subgoal: a.me.pos + Vec2f::new(1.0, 0.0),
                });
            }
            Ok(())
        }
    }

    fn east(view: &TeamView) -> Vec<Command> {
        view.agents
            .iter()
            .map(|a| Command {
                id: a.me.id,
                speed: 2.0,
                heading: 0.0,
                task: Task::Chase,
                subgoal: a.me.pos + Vec2f::new(1.0, 0.0),
            })
            .collect()
    }

    fn run(seed: u64) -> (Vec<StepOutcome>, Vec<Vec2f>) {
        let mut env = TrainEnv::against(
            5,
            Params::default(),
            Side::Blue,
            Arc::new(InProcess::new::<East>()),
        );
        let mut view = env.reset(seed).expect("reset").clone();
        let mut outs = Vec::new();
        for _ in 0..400 {
            let o = env.step(&east(&view)).expect("step");
            let done = o.done;
            outs.push(o);
            if done {
                break;
            }
            view = env.view().clone();
        }
        let pos = env.world().expect("world").agents[0]
            .iter()
            .map(|a| arena_world::math::to_sdk(a.pos))
            .collect();
        (outs, pos)
    }

    #[test]
    fn same_seed_same_trajectory() {
        let (a, pa) = run(3);
        let (b, pb) = run(3);
        assert_eq!(a, b);
        assert_eq!(pa, pb);
        let (_, pc) = run(4);
        assert_ne!(pa, pc);
    }

    #[test]
    fn episode_ends_and_rewards_match_the_world() {
        let (outs, _) = run(7);
        let last = outs.last().expect("steps");
        assert!(last.done && last.outcome.is_some());
        assert!(outs.len() <= Params::default().max_steps as usize);
        // Every step reports exactly the agents that acted, with finite R_l ≤ 0.
        for o in &outs {
            assert!(o.agents.iter().all(|a| a.r_l.is_finite() && a.r_l <= 0.0));
        }
        // r_env summed over the episode equals (kills credited) − (own eliminations).
        let kills: u32 = outs.iter().flat_map(|o| &o.agents).map(|a| a.kills).sum();
        let deaths = outs
            .iter()
            .flat_map(|o| &o.agents)
            .filter(|a| a.eliminated)
            .count();
        let r_env: f64 = outs.iter().map(|o| o.r_env).sum();
        assert_eq!(r_env, kills as f64 - deaths as f64);
    }

    /// The environment is the match loop: a learner that plays a strategy's own commands gets
    /// exactly the match `game::play` plays between the same strategies.
    #[test]
    fn a_learner_playing_a_strategy_replays_the_match() {
        use crate::game::{MatchSpec, play};
        let source: Arc<dyn StrategySource> = Arc::new(InProcess::new::<East>());
        for (seed, side) in [(11, Side::Blue), (12, Side::Red)] {
            let mut env = TrainEnv::against(4, Params::default(), side, source.clone());
            env.reset(seed).expect("reset");
            let mut learner = source.create(&env.match_info()).expect("create");
            let mut out = RVec::new();
            loop {
                out.clear();
                learner
                    .decide(env.view(), &mut out)
                    .into_result()
                    .expect("decides");
                if env.step(&out).expect("step").done {
                    break;
                }
            }
            let world = env.world().expect("world");
            let e = Entrant::new(source.clone());
            let r = play(&MatchSpec::new(seed, 4), &e, &e).expect("plays");
            assert_eq!(world.step, r.steps, "seed {seed}");
            assert_eq!(world.rewards[0].re, r.blue.re, "seed {seed}");
            assert_eq!(world.rewards[1].re, r.red.re, "seed {seed}");
            assert_eq!(
                world.eliminations,
                [r.blue.eliminations, r.red.eliminations]
            );
            assert_eq!(world.outcome.map(|o| o.winner), Some(r.winner));
        }
    }

    #[test]
    fn step_without_reset_and_bad_commands_are_errors() {
        let mut env = TrainEnv::against(
            3,
            Params::default(),
            Side::Red,
            Arc::new(InProcess::new::<East>()),
        );
        assert!(matches!(env.step(&[]), Err(EnvError::NotRunning)));
        env.reset(1).expect("reset");
        assert!(matches!(env.step(&[]), Err(EnvError::Learner(_))));
    }
}
