//! The match stepper: one match in progress, stepped one decision round at a time. A match
//! (`game::play`, `game::play_guarded`) and the training environment (`env::TrainEnv`) drive
//! the same stepper, so there is one match loop: observe both sides, get each side's commands
//! (from a strategy, checked as SPEC §7 says, or from a learner), advance the world.

use std::time::Instant;

use arena_world::{ScenarioError, StepEvents, World, combat::Outcome, world::CommandFault};
use plugins_sdk::{
    Command, DebugMark, DebugSink, MapInfo, MatchInfo, Params, RVec, Side, StrategyBox,
    StrategyError, TeamView,
};

use crate::{game::Entrant, result::FaultKind};

/// Why a strategy's answer to one decide call was not accepted.
#[derive(Clone, Debug, PartialEq)]
pub struct DecideFault {
    /// What kind of fault.
    pub kind: FaultKind,
    /// What happened.
    pub message: String,
}

/// What one decide call did.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Wall time of the call, s.
    pub seconds: f64,
    /// The fault, if the answer was not accepted.
    pub fault: Option<DecideFault>,
}

/// The fault kind of a malformed answer.
pub fn command_fault_kind(e: &CommandFault) -> FaultKind {
    match e {
        CommandFault::WrongCount { .. } => FaultKind::WrongCount,
        CommandFault::NonFinite { .. } => FaultKind::NonFinite,
        _ => FaultKind::WrongIds,
    }
}

/// One match in progress.
#[derive(Debug)]
pub struct Stepper {
    world: World,
    map: MapInfo,
    views: [TeamView; 2],
    out: [RVec<Command>; 2],
    debug: [DebugSink; 2],
    events: StepEvents,
}

impl Stepper {
    /// The instance of `seed` at scale N, before the first step.
    pub fn new(seed: u64, scale: u32, params: Params) -> Result<Stepper, ScenarioError> {
        let world = World::new(seed, scale, params)?;
        let map = world.scenario.map_info(&params);
        Ok(Stepper {
            world,
            map,
            views: Default::default(),
            out: [RVec::new(), RVec::new()],
            debug: Default::default(),
            events: StepEvents::default(),
        })
    }

    /// The world (read-only).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The static map of the instance.
    pub fn map(&self) -> &MapInfo {
        &self.map
    }

    /// What happened in the last step.
    pub fn events(&self) -> &StepEvents {
        &self.events
    }

    /// What `side`'s strategy gets when it is created, with its configuration text.
    pub fn match_info(&self, side: Side, config: &str) -> MatchInfo {
        MatchInfo {
            scale: self.world.scenario.scale,
            side,
            seed: arena_world::rng::strategy_seed(self.world.scenario.seed, side),
            params: self.world.params,
            map: self.map.clone(),
            config: config.into(),
        }
    }

    /// Creates `entrant`'s strategy for `side`, returning it and how long creation took (s).
    pub fn create(
        &self,
        side: Side,
        entrant: &Entrant,
    ) -> (Result<StrategyBox, StrategyError>, f64) {
        let info = self.match_info(side, &entrant.config);
        let t0 = Instant::now();
        let created = entrant.source.create(&info);
        (created, t0.elapsed().as_secs_f64())
    }

    /// Refreshes both sides' views of the current state.
    pub fn observe(&mut self) {
        for side in [Side::Blue, Side::Red] {
            self.world.observe(side, &mut self.views[side as usize]);
        }
    }

    /// `side`'s view, as of the last [`Stepper::observe`].
    pub fn view(&self, side: Side) -> &TeamView {
        &self.views[side as usize]
    }

    /// Asks `strategy` for `side`'s commands on its current view, timing the call; `in_call` is
    /// told when the call starts (`true`) and ends (`false`), for a watchdog. The answer is
    /// checked: an error, a call over `hang_limit` seconds or malformed commands is a fault.
    pub fn decide(
        &mut self,
        side: Side,
        strategy: &mut StrategyBox,
        hang_limit: f64,
        mut in_call: impl FnMut(bool),
    ) -> Decision {
        let s = side as usize;
        self.out[s].clear();
        in_call(true);
        let t0 = Instant::now();
        let r = strategy.decide(&self.views[s], &mut self.out[s]);
        let seconds = t0.elapsed().as_secs_f64();
        in_call(false);
        let fault = if let abi_stable::std_types::RErr(e) = r {
            Some(DecideFault {
                kind: crate::worker::fault_kind(&e),
                message: e.to_string(),
            })
        } else if seconds > hang_limit {
            Some(DecideFault {
                kind: FaultKind::Hang,
                message: format!(
                    "decide took {seconds:.3} s, over the hang limit of {hang_limit:.3} s"
                ),
            })
        } else {
            self.world
                .check_commands(side, &self.out[s])
                .err()
                .map(|e| DecideFault {
                    kind: command_fault_kind(&e),
                    message: e.to_string(),
                })
        };
        Decision { seconds, fault }
    }

    /// Asks `strategy` for the debug marks of its last decision for `side` (see
    /// [`plugins_sdk::Strategy::debug`]), kept until the next call for that side; `in_call` as
    /// for [`Stepper::decide`]. Marks of agents that got no command this step are dropped. Not
    /// timed as decision time, and never a fault: an error (a panic in `debug`) leaves no marks
    /// and is returned for the caller to show. Only call it when the marks are wanted: a match
    /// nobody records never asks.
    pub fn collect_debug(
        &mut self,
        side: Side,
        strategy: &StrategyBox,
        mut in_call: impl FnMut(bool),
    ) -> Option<StrategyError> {
        let s = side as usize;
        let sink = &mut self.debug[s];
        sink.clear();
        in_call(true);
        let r = strategy.debug(sink);
        in_call(false);
        let out = &self.out[s];
        sink.retain(|m| out.iter().any(|c| c.id == m.id));
        r.into_result().err()
    }

    /// The debug marks `side`'s strategy gave with its last commands, as of the last
    /// [`Stepper::collect_debug`] (empty when never asked).
    pub fn debug_marks(&self, side: Side) -> &[DebugMark] {
        self.debug[side as usize].marks()
    }

    /// Sets `side`'s commands directly (a learner), after checking them as a strategy's would be.
    pub fn set_commands(&mut self, side: Side, commands: &[Command]) -> Result<(), CommandFault> {
        self.world.check_commands(side, commands)?;
        let out = &mut self.out[side as usize];
        out.clear();
        out.extend(commands.iter().copied());
        Ok(())
    }

    /// The commands `side` will play this step.
    pub fn commands(&self, side: Side) -> &[Command] {
        &self.out[side as usize]
    }

    /// Advances the world one step with both sides' commands; the outcome once the match is over.
    pub fn advance(&mut self) -> Option<Outcome> {
        let [blue, red] = &self.out;
        self.world.step([&blue[..], &red[..]], &mut self.events)
    }
}
