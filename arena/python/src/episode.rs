//! One match driven from outside, one decision round at a time, on the [`Stepper`] every match
//! uses: the controlled teams' actions come in as actor outputs (two floats per agent slot,
//! decoded by [`DrlCodec::commands`]), the opponent (when there is one) decides through its
//! plugin as in a match, and the observations going out are [`DrlCodec::observe`]'s, the same
//! code the `mlp` plugin runs, so Python and the plugin see identical observations.
//!
//! Every per-agent array is laid out `[team][slot]` with one slot per agent id (`0..N`); a dead
//! agent's slot holds zeros and `alive = false`.

use std::sync::Arc;

use arena_host::{
    env::team_step,
    game::{DecisionTime, Entrant, MatchResult, StrategyId, TeamReport, config_hash},
    plugin::StrategySource,
    replay::{FORMAT_VERSION, Frame, Header, Record, ReplayError, ReplayWriter},
    stepper::Stepper,
};
use arena_world::{ScenarioError, StepEvents, combat::Outcome, world::CommandFault};
use learning::drl::DrlCodec;
use learning::obs::OBS_DIM;
use plugins_sdk::{Command, EndReason, Params, Side, StrategyBox};

/// Floats per agent in an action: the actor's `u` of `learning::action::to_command`.
pub use learning::action::ACTION_DIM;

/// The name recorded in replays for a team played from Python.
pub const LEARNER_NAME: &str = "python";

/// Why a match could not go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EpisodeError {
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
    /// The actions decode to commands the rules refuse (NaN or infinite values).
    #[error("invalid actions: {0}; actions must be finite floats (values are clamped to [-1, 1])")]
    Actions(#[from] CommandFault),
    /// The actions array has the wrong size.
    #[error("expected {expected} action floats (teams × N × {ACTION_DIM}), got {got}")]
    ActionShape {
        /// Floats expected.
        expected: usize,
        /// Floats given.
        got: usize,
    },
    /// `step` before `reset`, or after the match ended.
    #[error("step called without a running match; call reset first")]
    NotRunning,
    /// The replay could not be written.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// Nothing recorded to write.
    #[error(
        "no replay recorded: create the environment with render_mode=\"replay\" and reset it first"
    )]
    NoRecording,
}

/// What a match is: scale, parameters, the teams played from outside and the opponent.
#[derive(Clone)]
pub struct EnvSpec {
    /// Agents per team.
    pub scale: u32,
    /// Parameters in force.
    pub params: Params,
    /// The side played from outside when there is an opponent.
    pub learner: Side,
    /// The other side's strategy; `None` plays both teams from outside (blue, then red).
    pub opponent: Option<Entrant>,
    /// Keep every frame so a replay can be written.
    pub record: bool,
}

impl EnvSpec {
    /// An environment against `opponent` (a loaded plugin or an in-process strategy).
    pub fn against(scale: u32, params: Params, learner: Side, opponent: Entrant) -> EnvSpec {
        EnvSpec {
            scale,
            params,
            learner,
            opponent: Some(opponent),
            record: false,
        }
    }

    /// An environment whose two teams are both played from outside.
    pub fn both(scale: u32, params: Params) -> EnvSpec {
        EnvSpec {
            scale,
            params,
            learner: Side::Blue,
            opponent: None,
            record: false,
        }
    }

    /// The teams played from outside, in array order.
    pub fn teams(&self) -> Vec<Side> {
        match self.opponent {
            Some(_) => vec![self.learner],
            None => vec![Side::Blue, Side::Red],
        }
    }

    /// Agent slots in one array: teams × N.
    pub fn slots(&self) -> usize {
        self.teams().len() * self.scale as usize
    }
}

/// What the last `reset` or `step` produced, per slot (`[team][id]`) unless said otherwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepData {
    /// Observations, [`OBS_DIM`] floats per slot (zeros for dead agents).
    pub obs: Vec<f32>,
    /// The agent is alive now (after the step).
    pub alive: Vec<bool>,
    /// The agent was alive at the start of the step (it acted); all false after `reset`.
    pub acted: Vec<bool>,
    /// Reward of the step: the team's r_env share plus the agent's R_l (SPEC §5); 0 if it did
    /// not act.
    pub reward: Vec<f32>,
    /// The agent's R_l term of the step.
    pub r_l: Vec<f32>,
    /// It had a collision event this step.
    pub collided: Vec<bool>,
    /// Enemies its shots eliminated this step.
    pub kills: Vec<u32>,
    /// It is done because it was eliminated or the match ended by elimination.
    pub terminated: Vec<bool>,
    /// It is done because the match reached the step limit alive.
    pub truncated: Vec<bool>,
    /// Per team: enemies eliminated minus allies lost this step.
    pub r_env: Vec<f32>,
    /// Steps completed.
    pub step: u32,
    /// The outcome once the match is over.
    pub outcome: Option<Outcome>,
}

impl StepData {
    fn sized(slots: usize, teams: usize) -> StepData {
        StepData {
            obs: vec![0.0; slots * OBS_DIM],
            alive: vec![false; slots],
            acted: vec![false; slots],
            reward: vec![0.0; slots],
            r_l: vec![0.0; slots],
            collided: vec![false; slots],
            kills: vec![0; slots],
            terminated: vec![false; slots],
            truncated: vec![false; slots],
            r_env: vec![0.0; teams],
            step: 0,
            outcome: None,
        }
    }

    fn clear(&mut self) {
        self.obs.fill(0.0);
        self.alive.fill(false);
        self.acted.fill(false);
        self.reward.fill(0.0);
        self.r_l.fill(0.0);
        self.collided.fill(false);
        self.kills.fill(0);
        self.terminated.fill(false);
        self.truncated.fill(false);
        self.r_env.fill(0.0);
        self.outcome = None;
    }
}

/// Frames kept for a replay.
struct Recording {
    header: Header,
    frames: Vec<Frame>,
    times: [Vec<f64>; 2],
}

/// One match in progress between the teams played from outside and the opponent.
pub struct Episode {
    spec: EnvSpec,
    teams: Vec<Side>,
    stepper: Option<Stepper>,
    opponent: Option<StrategyBox>,
    codec: Option<DrlCodec>,
    seed: u64,
    running: bool,
    data: StepData,
    team_cmds: Vec<Vec<Command>>,
    rows: Vec<f32>,
    row_actions: Vec<f32>,
    recording: Option<Recording>,
}

impl Episode {
    /// An episode of `spec`, not started (call [`Episode::reset`]).
    pub fn new(spec: EnvSpec) -> Episode {
        let teams = spec.teams();
        let data = StepData::sized(spec.slots(), teams.len());
        Episode {
            team_cmds: vec![Vec::new(); teams.len()],
            teams,
            spec,
            stepper: None,
            opponent: None,
            codec: None,
            seed: 0,
            running: false,
            data,
            rows: Vec::new(),
            row_actions: Vec::new(),
            recording: None,
        }
    }

    /// What this episode plays.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The teams played from outside, in array order.
    pub fn teams(&self) -> &[Side] {
        &self.teams
    }

    /// The result of the last `reset` or `step`.
    pub fn data(&self) -> &StepData {
        &self.data
    }

    /// The seed of the current match.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The match in progress (read-only), once reset.
    pub fn stepper(&self) -> Option<&Stepper> {
        self.stepper.as_ref()
    }

    fn opponent_name(&self) -> String {
        self.spec
            .opponent
            .as_ref()
            .map(|e| e.id().name)
            .unwrap_or_default()
    }

    fn ids(&self) -> [StrategyId; 2] {
        let learner = StrategyId {
            name: LEARNER_NAME.to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            config_hash: config_hash(""),
        };
        match &self.spec.opponent {
            None => [learner.clone(), learner],
            Some(e) if self.spec.learner == Side::Blue => [learner, e.id()],
            Some(e) => [e.id(), learner],
        }
    }

    /// Starts the instance of `seed` (the same instance `arena match --seed` plays).
    pub fn reset(&mut self, seed: u64) -> Result<&StepData, EpisodeError> {
        let (scale, params) = (self.spec.scale, self.spec.params);
        let mut stepper = Stepper::new(seed, scale, params)?;
        self.running = false;
        self.opponent = None;
        if let Some(entrant) = &self.spec.opponent {
            let (created, _) = stepper.create(self.spec.learner.other(), entrant);
            let opp = created.map_err(|e| EpisodeError::Opponent {
                name: entrant.id().name,
                message: e.to_string(),
            })?;
            self.opponent = Some(opp);
        }
        stepper.observe();
        self.codec = Some(DrlCodec::new(stepper.map(), &params, scale));
        self.recording = self.spec.record.then(|| {
            let world = stepper.world();
            let [blue, red] = self.ids();
            Recording {
                header: Header {
                    format: FORMAT_VERSION,
                    seed,
                    scale,
                    params,
                    rects: world.scenario.rects.clone(),
                    circles: world.scenario.circles.clone(),
                    blue,
                    red,
                },
                frames: vec![Frame::of(world, &StepEvents::default())],
                times: [Vec::new(), Vec::new()],
            }
        });
        self.stepper = Some(stepper);
        self.seed = seed;
        self.running = true;
        self.data.clear();
        self.data.step = 0;
        self.write_obs();
        Ok(&self.data)
    }

    /// Writes the current views' observations and alive flags into the slots.
    fn write_obs(&mut self) {
        let (Some(stepper), Some(codec)) = (&self.stepper, &self.codec) else {
            return;
        };
        let n = self.spec.scale as usize;
        for (t, &side) in self.teams.iter().enumerate() {
            let view = stepper.view(side);
            codec.observe(view, &mut self.rows);
            for (i, a) in view.agents.iter().enumerate() {
                let k = t * n + a.me.id as usize;
                self.data.obs[k * OBS_DIM..(k + 1) * OBS_DIM]
                    .copy_from_slice(&self.rows[i * OBS_DIM..(i + 1) * OBS_DIM]);
                self.data.alive[k] = true;
            }
        }
    }

    /// Plays one step with `actions` (teams × N × [`ACTION_DIM`] floats, dead agents' slots
    /// ignored).
    pub fn step(&mut self, actions: &[f32]) -> Result<&StepData, EpisodeError> {
        let expected = self.spec.slots() * ACTION_DIM;
        if actions.len() != expected {
            return Err(EpisodeError::ActionShape {
                expected,
                got: actions.len(),
            });
        }
        if !self.running {
            return Err(EpisodeError::NotRunning);
        }
        let (Some(stepper), Some(codec)) = (self.stepper.as_mut(), self.codec.as_ref()) else {
            return Err(EpisodeError::NotRunning);
        };
        let n = self.spec.scale as usize;
        self.data.clear();
        for (t, &side) in self.teams.iter().enumerate() {
            let view = stepper.view(side);
            self.row_actions.clear();
            for a in view.agents.iter() {
                let k = t * n + a.me.id as usize;
                self.row_actions
                    .extend_from_slice(&actions[k * ACTION_DIM..(k + 1) * ACTION_DIM]);
                self.data.acted[k] = true;
            }
            codec.commands(view, &self.row_actions, &mut self.team_cmds[t]);
            stepper.set_commands(side, &self.team_cmds[t])?;
        }
        if let Some(opp) = self.opponent.as_mut() {
            let other = self.spec.learner.other();
            let d = stepper.decide(other, opp, f64::INFINITY, |_| {});
            if let Some(f) = d.fault {
                self.running = false;
                let name = self.opponent_name();
                return Err(EpisodeError::Opponent {
                    name,
                    message: f.message,
                });
            }
            if let Some(r) = self.recording.as_mut() {
                r.times[other as usize].push(d.seconds);
            }
        }
        let outcome = stepper.advance();
        let (world, events) = (stepper.world(), stepper.events());
        let over = outcome.map(|o| o.reason);
        for (t, &side) in self.teams.iter().enumerate() {
            let (agents, r_env) = team_step(world, events, side, &self.team_cmds[t]);
            self.data.r_env[t] = r_env as f32;
            for a in agents {
                let k = t * n + a.id as usize;
                self.data.r_l[k] = a.r_l as f32;
                self.data.reward[k] = (r_env + a.r_l) as f32;
                self.data.collided[k] = a.collided;
                self.data.kills[k] = a.kills;
                let truncated = !a.eliminated && over == Some(EndReason::StepLimit);
                self.data.truncated[k] = truncated;
                self.data.terminated[k] = a.eliminated || (over.is_some() && !truncated);
            }
        }
        if let Some(r) = self.recording.as_mut() {
            r.frames.push(Frame::of(world, events));
        }
        self.data.step = world.step;
        self.data.outcome = outcome;
        self.running = outcome.is_none();
        stepper.observe();
        self.write_obs();
        Ok(&self.data)
    }

    /// The match result once over (decision times are those of the opponent's plugin; a team
    /// played from outside has none), as a replay's last line records it.
    pub fn result(&self) -> Option<MatchResult> {
        let (stepper, outcome) = (self.stepper.as_ref()?, self.data.outcome?);
        let world = stepper.world();
        let ids = self.ids();
        let times = self.recording.as_ref().map(|r| &r.times);
        let team = |s: usize| {
            let decision = times.map(|t| DecisionTime::of(&t[s])).unwrap_or_default();
            TeamReport {
                strategy: ids[s].clone(),
                survivors: world.agents[s].iter().filter(|a| a.alive).count() as u32,
                eliminations: world.eliminations[s],
                re: world.rewards[s].re,
                collisions: world.collisions[s],
                real_time: decision.mean_s <= self.spec.params.dt as f64,
                decision,
            }
        };
        Some(MatchResult {
            winner: outcome.winner,
            reason: outcome.reason,
            seed: self.seed,
            scale: self.spec.scale,
            steps: world.step,
            blue: team(0),
            red: team(1),
            faults: Vec::new(),
        })
    }

    /// Writes the match so far as an arena replay (JSON Lines, `arena replay` and the viewer
    /// read it): header, every frame, and the result once the match is over.
    pub fn write_replay(&self, path: &std::path::Path) -> Result<(), EpisodeError> {
        let r = self.recording.as_ref().ok_or(EpisodeError::NoRecording)?;
        let mut w = ReplayWriter::create(path)?;
        w.write(&Record::Header(r.header.clone()))?;
        for f in &r.frames {
            w.write(&Record::Frame(f.clone()))?;
        }
        if let Some(result) = self.result() {
            w.write(&Record::End(result))?;
        }
        w.finish()?;
        Ok(())
    }
}

/// Loads an opponent once for many episodes: the shared source of [`Entrant`]s.
pub fn entrant(source: Arc<dyn StrategySource>, config: &str) -> Entrant {
    Entrant {
        source,
        config: config.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_host::{
        game::{MatchSpec, play},
        plugin::InProcess,
        replay::read_replay,
    };
    use learning::obs::GOAL_OFFSET;
    use plugins_sdk::{MatchInfo, RVec, Strategy, TeamView};
    use std::f32::consts::PI;

    /// The tests' actor: full speed towards the goal slot (the nearest intel enemy).
    fn actor(obs: &[f32]) -> [f32; 2] {
        let g = &obs[GOAL_OFFSET..GOAL_OFFSET + 2];
        [1.0, g[1].atan2(g[0]) / PI]
    }

    /// The same actor as a strategy that encodes its own views, as the `mlp` plugin does.
    struct Charge {
        codec: DrlCodec,
        obs: Vec<f32>,
        cmds: Vec<Command>,
    }

    impl Strategy for Charge {
        const NAME: &'static str = "charge";
        const VERSION: &'static str = "0";
        fn new(info: &MatchInfo) -> Result<Self, String> {
            Ok(Charge {
                codec: DrlCodec::new(&info.map, &info.params, info.scale),
                obs: Vec::new(),
                cmds: Vec::new(),
            })
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            self.codec.observe(view, &mut self.obs);
            let u: Vec<f32> = self.obs.chunks(OBS_DIM).flat_map(actor).collect();
            self.codec.commands(view, &u, &mut self.cmds);
            out.extend(self.cmds.iter().copied());
            Ok(())
        }
    }

    fn source<S: Strategy>() -> Arc<dyn StrategySource> {
        Arc::new(InProcess::new::<S>())
    }

    /// Actions of every living slot from the episode's own observations.
    fn act(d: &StepData) -> Vec<f32> {
        let mut a = vec![0.0; d.alive.len() * ACTION_DIM];
        for (k, &alive) in d.alive.iter().enumerate() {
            if alive {
                a[k * ACTION_DIM..(k + 1) * ACTION_DIM]
                    .copy_from_slice(&actor(&d.obs[k * OBS_DIM..(k + 1) * OBS_DIM]));
            }
        }
        a
    }

    fn run(ep: &mut Episode, seed: u64) -> Vec<StepData> {
        let mut out = vec![ep.reset(seed).expect("reset").clone()];
        loop {
            let a = act(ep.data());
            let d = ep.step(&a).expect("step").clone();
            let over = d.outcome.is_some();
            out.push(d);
            if over {
                return out;
            }
        }
    }

    /// Acting on the episode's observations plays exactly the match a plugin computing its own
    /// observations plays: the observations are the same.
    #[test]
    fn observations_from_outside_are_the_plugins_own() {
        let rush = entrant(source::<strategy_rush::Rush>(), "");
        let charge = Entrant::new(source::<Charge>());
        for (seed, side) in [(3, Side::Blue), (4, Side::Red)] {
            let mut spec = EnvSpec::against(5, Params::default(), side, rush.clone());
            spec.record = true;
            let mut ep = Episode::new(spec);
            run(&mut ep, seed);
            let r = ep.result().expect("over");
            let (blue, red) = match side {
                Side::Blue => (&charge, &rush),
                Side::Red => (&rush, &charge),
            };
            let m = play(&MatchSpec::new(seed, 5), blue, red).expect("plays");
            assert_eq!((r.winner, r.reason, r.steps), (m.winner, m.reason, m.steps));
            for (a, b) in [(&r.blue, &m.blue), (&r.red, &m.red)] {
                assert_eq!(
                    (a.survivors, a.eliminations, a.re, a.collisions),
                    (b.survivors, b.eliminations, b.re, b.collisions)
                );
            }
            let dir = tempfile::tempdir().expect("tmp");
            let path = dir.path().join("r.jsonl");
            ep.write_replay(&path).expect("writes");
            let replay = read_replay(&path).expect("reads");
            assert_eq!(replay.frames.len() as u32, r.steps + 1);
            assert_eq!(replay.end.map(|e| e.steps), Some(r.steps));
        }
    }

    #[test]
    fn both_teams_from_outside_rewards_and_flags_add_up() {
        let mut ep = Episode::new(EnvSpec::both(4, Params::default()));
        let steps = run(&mut ep, 9);
        assert_eq!(ep.teams(), &[Side::Blue, Side::Red]);
        let last = steps.last().expect("steps");
        let world = ep.stepper().expect("running").world();
        let r_env: Vec<f32> = (0..2)
            .map(|t| steps.iter().map(|d| d.r_env[t]).sum())
            .collect();
        let e = world.eliminations;
        assert_eq!(
            r_env,
            vec![e[0] as f32 - e[1] as f32, e[1] as f32 - e[0] as f32]
        );
        // Each agent that acted in the last step is done exactly one way; the dead are not alive.
        for k in 0..8 {
            if last.acted[k] {
                assert!(last.terminated[k] ^ last.truncated[k], "slot {k}");
            }
            if !last.alive[k] {
                assert!(
                    last.obs[k * OBS_DIM..(k + 1) * OBS_DIM]
                        .iter()
                        .all(|&x| x == 0.0)
                );
            }
        }
        let kills: u32 = steps.iter().flat_map(|d| &d.kills).sum();
        assert_eq!(kills, e[0] + e[1]);
        // Same seed, same trajectory; another seed, another one.
        let again = run(&mut ep, 9);
        assert_eq!(steps, again);
        assert_ne!(steps, run(&mut ep, 10));
    }

    #[test]
    fn wrong_sizes_and_steps_without_reset_are_errors() {
        let mut ep = Episode::new(EnvSpec::both(3, Params::default()));
        assert!(matches!(ep.step(&[0.0; 12]), Err(EpisodeError::NotRunning)));
        ep.reset(1).expect("reset");
        assert!(matches!(
            ep.step(&[0.0; 5]),
            Err(EpisodeError::ActionShape { expected: 12, .. })
        ));
        assert!(matches!(
            ep.step(&[f32::NAN; 12]),
            Err(EpisodeError::Actions(_))
        ));
        assert!(matches!(
            ep.write_replay(std::path::Path::new("x")),
            Err(EpisodeError::NoRecording)
        ));
    }
}
