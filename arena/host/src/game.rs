//! Playing one match between two strategies on the [`crate::stepper::Stepper`]: fault handling
//! (SPEC §7), decision-time metrics (SPEC §6), replays, and a watchdog for calls that never
//! return.

use std::{
    path::PathBuf,
    sync::{Arc, Mutex, mpsc},
    time::{Duration, Instant},
};

use plugins_sdk::{EndReason, Params, Side, StrategyBox, Winner};

pub use crate::result::{
    DecisionTime, Fault, FaultKind, MatchResult, StrategyId, TeamReport, config_hash,
};
use crate::{
    plugin::StrategySource,
    replay::{Frame, FrameMark, Header, Record, ReplayError, ReplayWriter},
    stepper::Stepper,
    trace::{TraceError, TraceWriter},
};
use arena_world::{ScenarioError, StepEvents, combat::Outcome};

/// One side's strategy for a match: where it comes from and its configuration.
#[derive(Clone)]
pub struct Entrant {
    /// Creates the strategy.
    pub source: Arc<dyn StrategySource>,
    /// Its configuration (TOML text, may be empty), handed to the plugin in [`MatchInfo`].
    pub config: String,
}

impl Entrant {
    /// An entrant with an empty configuration.
    pub fn new(source: Arc<dyn StrategySource>) -> Entrant {
        Entrant {
            source,
            config: String::new(),
        }
    }

    /// The identity recorded in results.
    pub fn id(&self) -> StrategyId {
        let info = self.source.info();
        StrategyId {
            name: info.name.to_string(),
            version: info.version.to_string(),
            config_hash: config_hash(&self.config),
        }
    }
}

/// A match that could not be played at all (not a strategy fault).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GameError {
    /// The instance cannot be generated.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The replay could not be written.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The trace could not be written.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The match thread could not be started or died outside a strategy call.
    #[error("match thread failed: {0}")]
    Thread(String),
}

/// What to play.
#[derive(Clone, Debug)]
pub struct MatchSpec {
    /// Match seed: fixes the instance, the hit rolls, message loss and sensor noise.
    pub seed: u64,
    /// Agents per team.
    pub scale: u32,
    /// Parameters.
    pub params: Params,
    /// Write a replay here.
    pub replay: Option<PathBuf>,
}

impl MatchSpec {
    /// SPEC's parameters, no replay.
    pub fn new(seed: u64, scale: u32) -> MatchSpec {
        MatchSpec {
            seed,
            scale,
            params: Params::default(),
            replay: None,
        }
    }
}

/// A function called after every step with the stepper (the views and commands of that step,
/// the world after it, its events and debug marks).
pub type StepHook = Box<dyn FnMut(&Stepper) + Send>;

/// What else a match may produce besides its result and replay; nothing by default.
#[derive(Default)]
pub struct Extras {
    /// Write every decide call's view, commands and debug marks to this JSONL file
    /// ([`crate::trace`]).
    pub trace: Option<PathBuf>,
    /// Ask the strategies for their debug marks ([`Stepper::collect_debug`]) even without a
    /// replay or trace, e.g. for `on_step`. They are asked anyway when either is written.
    pub debug: bool,
    /// Called after every step.
    pub on_step: Option<StepHook>,
}

/// Progress shared with the watchdog.
#[derive(Clone, Debug, Default)]
struct Snapshot {
    step: u32,
    alive: [u32; 2],
    eliminations: [u32; 2],
    re: [f64; 2],
    collisions: [u64; 2],
    time_sum: [f64; 2],
    time_max: [f64; 2],
    calls: [u32; 2],
    /// The side inside a call and when it started.
    in_call: Option<(Side, Instant)>,
}

fn decision_from_snapshot(s: &Snapshot, side: usize, extra: Option<f64>) -> DecisionTime {
    let calls = s.calls[side] + u32::from(extra.is_some());
    let sum = s.time_sum[side] + extra.unwrap_or(0.0);
    let max = s.time_max[side].max(extra.unwrap_or(0.0));
    DecisionTime {
        calls,
        mean_s: if calls > 0 { sum / calls as f64 } else { 0.0 },
        p99_s: max,
        max_s: max,
    }
}

/// Plays one match in the calling thread. A call that never returns blocks it: use
/// [`play_guarded`] where that matters.
pub fn play(spec: &MatchSpec, blue: &Entrant, red: &Entrant) -> Result<MatchResult, GameError> {
    play_inner(spec, [blue, red], None, Extras::default())
}

/// [`play`] with [`Extras`]: a trace, debug marks, a function called after each step.
pub fn play_with(
    spec: &MatchSpec,
    blue: &Entrant,
    red: &Entrant,
    extras: Extras,
) -> Result<MatchResult, GameError> {
    play_inner(spec, [blue, red], None, extras)
}

/// Plays one match on its own thread under a watchdog: if one decide call runs longer than the
/// hang limit, the match is recorded as a forfeit for that side at once and the stuck thread is
/// abandoned (an in-process call cannot be interrupted; it goes on until it returns or the
/// process exits). Between two [bounded](StrategySource::bounded) sources (worker processes,
/// which enforce the hang limit themselves) the match is played on the calling thread, without
/// a watchdog and without abandoning anything.
pub fn play_guarded(
    spec: &MatchSpec,
    blue: &Entrant,
    red: &Entrant,
) -> Result<MatchResult, GameError> {
    play_guarded_with(spec, blue, red, Extras::default())
}

/// [`play_guarded`] with [`Extras`] (moved to the match thread).
pub fn play_guarded_with(
    spec: &MatchSpec,
    blue: &Entrant,
    red: &Entrant,
    extras: Extras,
) -> Result<MatchResult, GameError> {
    if blue.source.bounded() && red.source.bounded() {
        return play_inner(spec, [blue, red], None, extras);
    }
    let shared = Arc::new(Mutex::new(Snapshot::default()));
    let (tx, rx) = mpsc::channel();
    let (spec2, b, r, sh) = (spec.clone(), blue.clone(), red.clone(), shared.clone());
    std::thread::Builder::new()
        .name(format!("match-{}", spec.seed))
        .spawn(move || {
            let _ = tx.send(play_inner(&spec2, [&b, &r], Some(&sh), extras));
        })
        .map_err(|e| GameError::Thread(e.to_string()))?;
    let limit = Duration::try_from_secs_f32(spec.params.hang_limit).unwrap_or(Duration::MAX);
    let entrants = [blue, red];
    loop {
        match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(result) => return result,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(GameError::Thread(
                    "the match thread ended without a result".to_owned(),
                ));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        let snap = shared.lock().map(|s| s.clone()).unwrap_or_default();
        let Some((side, since)) = snap.in_call else {
            continue;
        };
        let elapsed = since.elapsed();
        if elapsed <= limit {
            continue;
        }
        let s = side as usize;
        let fault = Fault {
            side,
            strategy: entrants[s].id().name,
            step: snap.step,
            kind: FaultKind::Hang,
            message: format!(
                "decide did not return within the hang limit of {:.3} s (waited {:.3} s); its thread was abandoned",
                limit.as_secs_f64(),
                elapsed.as_secs_f64()
            ),
        };
        let team = |t: usize| TeamReport {
            strategy: entrants[t].id(),
            survivors: snap.alive[t],
            eliminations: snap.eliminations[t],
            re: snap.re[t],
            collisions: snap.collisions[t],
            decision: decision_from_snapshot(&snap, t, (t == s).then_some(elapsed.as_secs_f64())),
            real_time: true,
        };
        let (mut blue_r, mut red_r) = (team(0), team(1));
        for r in [&mut blue_r, &mut red_r] {
            r.real_time = r.decision.mean_s <= spec.params.dt as f64;
        }
        return Ok(MatchResult {
            winner: Winner::from_side(Some(side.other())),
            reason: EndReason::Forfeit,
            seed: spec.seed,
            scale: spec.scale,
            steps: snap.step,
            blue: blue_r,
            red: red_r,
            faults: vec![fault],
        });
    }
}

fn play_inner(
    spec: &MatchSpec,
    entrants: [&Entrant; 2],
    shared: Option<&Mutex<Snapshot>>,
    mut extras: Extras,
) -> Result<MatchResult, GameError> {
    let params = spec.params;
    let mut trace = extras
        .trace
        .as_deref()
        .map(TraceWriter::create)
        .transpose()?;
    let want_debug = extras.debug || trace.is_some() || spec.replay.is_some();
    let mut stepper = Stepper::new(spec.seed, spec.scale, params)?;
    let ids = entrants.map(Entrant::id);
    let mut replay = match &spec.replay {
        Some(path) => {
            let world = stepper.world();
            let mut w = ReplayWriter::create(path)?;
            w.write(&Record::Header(Header {
                format: crate::replay::FORMAT_VERSION,
                seed: spec.seed,
                scale: spec.scale,
                params,
                rects: world.scenario.rects.clone(),
                circles: world.scenario.circles.clone(),
                blue: ids[0].clone(),
                red: ids[1].clone(),
            }))?;
            w.write(&Record::Frame(Frame::of(world, &StepEvents::default())))?;
            Some(w)
        }
        None => None,
    };
    let hang = params.hang_limit as f64;
    let mut times: [Vec<f64>; 2] = [
        Vec::with_capacity(params.max_steps as usize),
        Vec::with_capacity(params.max_steps as usize),
    ];
    let mut faults: Vec<Fault> = Vec::new();
    let enter = |side: Option<Side>| {
        if let Some(sh) = shared
            && let Ok(mut s) = sh.lock()
        {
            s.in_call = side.map(|sd| (sd, Instant::now()));
        }
    };

    // Creation (a failure is a fault at step 0).
    let mut strategies: [Option<StrategyBox>; 2] = [None, None];
    for side in [Side::Blue, Side::Red] {
        let s = side as usize;
        enter(Some(side));
        let (created, dt) = stepper.create(side, entrants[s]);
        enter(None);
        // A bounded source (a worker) enforces the hang limit itself, from after it has a
        // worker process: starting one is not the strategy's time.
        match created {
            Ok(b) if dt <= hang || entrants[s].source.bounded() => strategies[s] = Some(b),
            Ok(_) => faults.push(Fault {
                side,
                strategy: ids[s].name.clone(),
                step: 0,
                kind: FaultKind::Hang,
                message: format!(
                    "creating the strategy took {dt:.3} s, over the hang limit of {hang:.3} s"
                ),
            }),
            Err(e) => faults.push(Fault {
                side,
                strategy: ids[s].name.clone(),
                step: 0,
                kind: crate::worker::fault_kind(&e),
                message: format!("could not create the strategy: {e}"),
            }),
        }
    }

    let mut outcome: Option<Outcome> = None;
    while faults.is_empty() && outcome.is_none() {
        stepper.observe();
        for side in [Side::Blue, Side::Red] {
            let s = side as usize;
            let Some(strategy) = strategies[s].as_mut() else {
                continue;
            };
            let d = stepper.decide(side, strategy, hang, |start| enter(start.then_some(side)));
            times[s].push(d.seconds);
            if want_debug && d.fault.is_none() {
                // A failing debug call costs only its marks (see Strategy::debug).
                let _ = stepper.collect_debug(side, strategy, |start| enter(start.then_some(side)));
            }
            if let Some(t) = trace.as_mut() {
                let marks = if d.fault.is_none() {
                    stepper.debug_marks(side)
                } else {
                    &[]
                };
                let fault = d.fault.as_ref().map(|f| f.message.as_str());
                t.write(
                    side,
                    stepper.view(side),
                    stepper.commands(side),
                    marks,
                    fault,
                )?;
            }
            if let Some(f) = d.fault {
                faults.push(Fault {
                    side,
                    strategy: ids[s].name.clone(),
                    step: stepper.world().step,
                    kind: f.kind,
                    message: f.message,
                });
            }
        }
        if !faults.is_empty() {
            break;
        }
        outcome = stepper.advance();
        if let Some(hook) = extras.on_step.as_mut() {
            hook(&stepper);
        }
        let world = stepper.world();
        if let Some(w) = replay.as_mut() {
            let mut frame = Frame::of(world, stepper.events());
            for side in [Side::Blue, Side::Red] {
                let marks = stepper.debug_marks(side).iter();
                frame.debug.extend(marks.map(|m| FrameMark::of(side, m)));
            }
            w.write(&Record::Frame(frame))?;
        }
        if let Some(sh) = shared
            && let Ok(mut snap) = sh.lock()
        {
            snap.step = world.step;
            for s in 0..2 {
                snap.alive[s] = world.agents[s].iter().filter(|a| a.alive).count() as u32;
                snap.eliminations[s] = world.eliminations[s];
                snap.re[s] = world.rewards[s].re;
                snap.collisions[s] = world.collisions[s];
                snap.calls[s] = times[s].len() as u32;
                snap.time_sum[s] = times[s].iter().sum();
                snap.time_max[s] = times[s].iter().copied().fold(0.0, f64::max);
            }
        }
    }
    let world = stepper.world();
    let outcome = if faults.is_empty() {
        outcome.unwrap_or(Outcome {
            winner: Winner::Draw,
            reason: EndReason::StepLimit,
        })
    } else {
        let blue_fault = faults.iter().any(|f| f.side == Side::Blue);
        let red_fault = faults.iter().any(|f| f.side == Side::Red);
        let winner = match (blue_fault, red_fault) {
            (true, true) => Winner::Draw,
            (true, false) => Winner::Red,
            _ => Winner::Blue,
        };
        Outcome {
            winner,
            reason: EndReason::Forfeit,
        }
    };
    let team = |s: usize| {
        let decision = DecisionTime::of(&times[s]);
        TeamReport {
            strategy: ids[s].clone(),
            survivors: world.agents[s].iter().filter(|a| a.alive).count() as u32,
            eliminations: world.eliminations[s],
            re: world.rewards[s].re,
            collisions: world.collisions[s],
            real_time: decision.mean_s <= params.dt as f64,
            decision,
        }
    };
    let result = MatchResult {
        winner: outcome.winner,
        reason: outcome.reason,
        seed: spec.seed,
        scale: spec.scale,
        steps: world.step,
        blue: team(0),
        red: team(1),
        faults,
    };
    if let Some(mut w) = replay {
        w.write(&Record::End(result.clone()))?;
        w.finish()?;
    }
    if let Some(t) = trace {
        t.finish()?;
    }
    Ok(result)
}
