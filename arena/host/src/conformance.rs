//! The conformance run behind `arena check-plugin`: does a strategy load, play every scale
//! against the baselines without faulting, give the same commands for the same seed, and decide
//! within the time budget?
//!
//! [`check`] plays, for each scale of [`CheckConfig::scales`], one match against every
//! [`Opponent`] in each colour, then replays the first of them with the same seed and compares
//! every command the strategy returned (bit for bit), plus one match with lossy, noisy, local
//! intel. Each decide call of the strategy under test goes through a recording wrapper
//! ([`StrategySource`] around the plugin) that keeps its commands and its wall time, so the
//! timing statistics are the strategy's own, without the host's checks.
//!
//! Before any match, the strategy is created once per scale with the configuration: a refusal
//! is one `config` row and nothing else is played. After the matches, one `behaviour vs …` row
//! per opponent warns of strategic bugs ([`behaviour`]): never fired a shot, never came within
//! attack range, every agent stacked on one point, stuck, and the exchange of hits made and
//! taken. A check that saw no decide call fails: nothing was checked. The result is a
//! [`ConformanceReport`]: one [`Check`] row per question, each [`Status::Pass`],
//! [`Status::Warn`] (worth knowing, not a fault: e.g. not real time) or [`Status::Fail`].

use std::{
    fmt,
    path::{Path, PathBuf},
    sync::{Arc, Mutex},
    time::Instant,
};

use abi_stable::{
    sabi_trait::TD_Opaque,
    std_types::{RResult, RVec},
};
use plugins_sdk::{
    Command, DebugSink, FfiStrategy, FfiStrategy_TO, IntelMode, MatchInfo, Params, PluginInfo,
    Side, StrategyBox, StrategyError, StrategyErrorKind, TeamView, Winner,
};
use serde::Serialize;

use crate::{
    game::{DecisionTime, Entrant, Extras, GameError, MatchResult, MatchSpec, play_guarded_with},
    plugin::{StrategySource, name_of_file},
    stepper::Stepper,
};

pub mod behaviour;

use behaviour::{Summary, Watch};

use arena_world::{ParamsError, validate_params};

/// The scales a conformance run plays by default (the paper's smallest, middle and largest).
pub const DEFAULT_SCALES: [u32; 3] = [3, 9, 20];

/// The plugins a conformance run plays against by default.
pub const DEFAULT_OPPONENTS: [&str; 2] = ["rush", "idle"];

/// A conformance run that could not be carried out (not a failure of the strategy).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConformanceError {
    /// No opponent to play against.
    #[error("a conformance run needs at least one opponent (the baselines rush and idle)")]
    NoOpponents,
    /// No scale to play at.
    #[error("a conformance run needs at least one scale (e.g. 3,9,20)")]
    NoScales,
    /// The parameters are invalid.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// A match could not be played (e.g. the instance cannot be generated).
    #[error("cannot play the V{scale} match {label}: {source}")]
    Game {
        /// Agents per team.
        scale: u32,
        /// Which match.
        label: String,
        /// Why.
        source: GameError,
    },
}

/// What to play.
#[derive(Clone, Debug)]
pub struct CheckConfig {
    /// Agents per team of each round (default [`DEFAULT_SCALES`]).
    pub scales: Vec<u32>,
    /// Match seed, the same for every match of the run.
    pub seed: u64,
    /// Scenario parameters; `max_steps` is the length of each match.
    pub params: Params,
    /// The configuration handed to the strategy under test (TOML text, may be empty).
    pub config: String,
}

impl Default for CheckConfig {
    fn default() -> Self {
        CheckConfig {
            scales: DEFAULT_SCALES.to_vec(),
            seed: 1,
            params: Params::default(),
            config: String::new(),
        }
    }
}

/// A strategy to play against, with the name it is reported under.
#[derive(Clone)]
pub struct Opponent {
    /// Name shown in the report (e.g. `rush`).
    pub name: String,
    /// Where it comes from.
    pub source: Arc<dyn StrategySource>,
}

/// The verdict of one check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// As it should be.
    Pass,
    /// Allowed by the rules but worth fixing (e.g. not real time, close to the hang limit).
    Warn,
    /// The strategy would lose matches by forfeit or break reproducibility.
    Fail,
}

impl Status {
    /// `PASS`, `WARN` or `FAIL`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Pass => "PASS",
            Status::Warn => "WARN",
            Status::Fail => "FAIL",
        }
    }
}

/// One row of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    /// What was checked, e.g. `V9 vs rush as red`.
    pub name: String,
    /// The verdict.
    pub status: Status,
    /// What happened, or what went wrong and where.
    pub detail: String,
}

/// Who was checked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SubjectInfo {
    /// Plugin name (its `Strategy::NAME`).
    pub name: String,
    /// Plugin version.
    pub version: String,
    /// The plugins-sdk version it was built against.
    pub sdk_version: String,
    /// Its one-line description.
    pub description: String,
    /// The library file (`None` for an in-process strategy).
    pub path: Option<PathBuf>,
}

/// Decision-time statistics of the strategy under test at one scale, over every match played.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScaleTiming {
    /// Agents per team.
    pub scale: u32,
    /// Statistics of the wall time of one decide call (all agents together), s.
    pub decision: DecisionTime,
}

/// The outcome of a conformance run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConformanceReport {
    /// Who was checked.
    pub plugin: SubjectInfo,
    /// Step length δt, s: the real-time bar for the mean decision time.
    pub dt_s: f64,
    /// Hang limit, s: no single call may take longer.
    pub hang_limit_s: f64,
    /// Steps per match.
    pub max_steps: u32,
    /// The match seed used throughout.
    pub seed: u64,
    /// One row per check, in the order run.
    pub checks: Vec<Check>,
    /// Decision time per scale.
    pub timing: Vec<ScaleTiming>,
}

impl ConformanceReport {
    /// True when no check failed (warnings allowed).
    pub fn passed(&self) -> bool {
        self.count(Status::Fail) == 0
    }

    /// How many checks ended with `status`.
    pub fn count(&self, status: Status) -> usize {
        self.checks.iter().filter(|c| c.status == status).count()
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| c.status == Status::Fail)
    }
}

/// A check row for a plugin that could not even be loaded (the rest of the run is skipped).
pub fn load_failure(path: &Path, message: &str) -> Check {
    Check {
        name: "load".to_owned(),
        status: Status::Fail,
        detail: format!("{}: {message}", path.display()),
    }
}

impl fmt::Display for ConformanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.plugin;
        writeln!(
            f,
            "plugin   {} {} (plugins-sdk {})",
            p.name, p.version, p.sdk_version
        )?;
        if !p.description.is_empty() {
            writeln!(f, "         {}", p.description)?;
        }
        if let Some(path) = &p.path {
            writeln!(f, "file     {}", path.display())?;
        }
        writeln!(
            f,
            "run      seed {}, {} steps per match; budget: mean decision time ≤ δt = {}, every call ≤ hang limit = {}",
            self.seed,
            self.max_steps,
            seconds(self.dt_s),
            seconds(self.hang_limit_s)
        )?;
        writeln!(f)?;
        let width = self
            .checks
            .iter()
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(5)
            .max(5);
        writeln!(f, "{:<width$}  result  detail", "check")?;
        for c in &self.checks {
            writeln!(
                f,
                "{:<width$}  {:<6}  {}",
                c.name,
                c.status.as_str(),
                c.detail
            )?;
        }
        writeln!(f)?;
        let (fails, warns) = (self.count(Status::Fail), self.count(Status::Warn));
        write!(
            f,
            "{}: {} checks, {} failed, {} warning{}",
            if self.passed() { "PASS" } else { "FAIL" },
            self.checks.len(),
            fails,
            warns,
            if warns == 1 { "" } else { "s" }
        )
    }
}

/// A duration in the most readable unit (`12.3 µs`, `4.56 ms`, `1.20 s`).
pub fn seconds(s: f64) -> String {
    let (value, digits, unit) = if s < 1e-3 {
        (s * 1e6, 1, "µs")
    } else if s < 1.0 {
        (s * 1e3, 2, "ms")
    } else {
        (s, 2, "s")
    };
    let text = format!("{value:.digits$}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} {unit}")
}

/// One decide call of the strategy under test, as recorded.
#[derive(Clone, Debug, PartialEq)]
struct Call {
    step: u32,
    commands: Vec<Command>,
    seconds: f64,
}

/// Everything one strategy instance was asked and answered in one match.
type Log = Arc<Mutex<Vec<Call>>>;

/// A [`StrategySource`] that wraps every strategy it creates in a [`Recording`] writing to `log`.
struct Recorder {
    inner: Arc<dyn StrategySource>,
    log: Log,
}

impl StrategySource for Recorder {
    fn info(&self) -> &PluginInfo {
        self.inner.info()
    }
    fn create(&self, info: &MatchInfo) -> Result<StrategyBox, StrategyError> {
        let inner = self.inner.create(info)?;
        Ok(FfiStrategy_TO::from_value(
            Recording {
                inner,
                log: self.log.clone(),
            },
            TD_Opaque,
        ))
    }
    fn path(&self) -> Option<&Path> {
        self.inner.path()
    }
    fn bounded(&self) -> bool {
        self.inner.bounded()
    }
}

/// A strategy object that forwards to the real one and records its answer and time.
struct Recording {
    inner: StrategyBox,
    log: Log,
}

impl FfiStrategy for Recording {
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> RResult<(), StrategyError> {
        let t0 = Instant::now();
        let r = self.inner.decide(view, out);
        let seconds = t0.elapsed().as_secs_f64();
        if let Ok(mut log) = self.log.lock() {
            log.push(Call {
                step: view.step,
                commands: out.to_vec(),
                seconds,
            });
        }
        r
    }

    fn debug(&self, sink: &mut DebugSink) -> RResult<(), StrategyError> {
        self.inner.debug(sink)
    }
}

/// One recorded match.
struct Played {
    result: MatchResult,
    calls: Vec<Call>,
    watch: Watch,
}

/// Plays the subject on `side` against `opponent`, recording the subject's calls.
fn play_recorded(
    subject: &Arc<dyn StrategySource>,
    config: &str,
    opponent: &Opponent,
    side: Side,
    spec: &MatchSpec,
    label: &str,
) -> Result<Played, ConformanceError> {
    let log: Log = Arc::default();
    let me = Entrant {
        source: Arc::new(Recorder {
            inner: subject.clone(),
            log: log.clone(),
        }),
        config: config.to_owned(),
    };
    let them = Entrant::new(opponent.source.clone());
    let (blue, red) = match side {
        Side::Blue => (&me, &them),
        Side::Red => (&them, &me),
    };
    let watch = Arc::new(Mutex::new(Watch::new(
        side,
        &format!("V{} as {}", spec.scale, side.as_str()),
        &spec.params,
    )));
    let hook = watch.clone();
    let extras = Extras {
        on_step: Some(Box::new(move |stepper: &Stepper| {
            if let Ok(mut w) = hook.lock() {
                w.step(stepper);
            }
        })),
        ..Extras::default()
    };
    let result =
        play_guarded_with(spec, blue, red, extras).map_err(|source| ConformanceError::Game {
            scale: spec.scale,
            label: label.to_owned(),
            source,
        })?;
    // A call abandoned by the watchdog may still be running; take what was logged so far.
    let calls = log.lock().map(|l| l.clone()).unwrap_or_default();
    let watch = watch
        .lock()
        .map(|w| w.clone())
        .unwrap_or_else(|e| e.into_inner().clone());
    Ok(Played {
        result,
        calls,
        watch,
    })
}

/// The check row of one match, judged from the subject's side.
fn match_check(name: String, side: Side, opponent: &str, r: &MatchResult) -> Check {
    let mine: Vec<_> = r.faults.iter().filter(|f| f.side == side).collect();
    if let Some(f) = mine.first() {
        return Check {
            name,
            status: Status::Fail,
            detail: format!(
                "fault at step {}: {:?}: {} (a forfeit in a real match)",
                f.step, f.kind, f.message
            ),
        };
    }
    if let Some(f) = r.faults.first() {
        return Check {
            name,
            status: Status::Fail,
            detail: format!(
                "the opponent {opponent} faulted at step {}: {:?}: {} (not this plugin's fault: check the opponent's build)",
                f.step, f.kind, f.message
            ),
        };
    }
    let verdict = if r.winner == Winner::Draw {
        "draw"
    } else if r.winner == Winner::from_side(Some(side)) {
        "won"
    } else {
        "lost"
    };
    let (us, them) = (r.team(side), r.team(side.other()));
    Check {
        name,
        status: Status::Pass,
        detail: format!(
            "no fault; {verdict} by {} after {} steps ({}/{} alive vs {}/{})",
            r.reason.as_str().replace('_', " "),
            r.steps,
            us.survivors,
            r.scale,
            them.survivors,
            r.scale
        ),
    }
}

/// The first difference between two recorded runs, if any.
fn first_difference(a: &[Call], b: &[Call]) -> Option<String> {
    let same = |x: f32, y: f32| x.to_bits() == y.to_bits();
    for (ca, cb) in a.iter().zip(b) {
        if ca.commands.len() != cb.commands.len() {
            return Some(format!(
                "step {}: {} commands in the first run, {} in the second",
                ca.step,
                ca.commands.len(),
                cb.commands.len()
            ));
        }
        for (x, y) in ca.commands.iter().zip(&cb.commands) {
            let field = if x.id != y.id {
                Some(format!("id {} vs {}", x.id, y.id))
            } else if !same(x.speed, y.speed) {
                Some(format!("speed {} vs {}", x.speed, y.speed))
            } else if !same(x.heading, y.heading) {
                Some(format!("heading {} vs {}", x.heading, y.heading))
            } else if x.task != y.task {
                Some(format!("task {} vs {}", x.task.as_str(), y.task.as_str()))
            } else if !same(x.subgoal.x, y.subgoal.x) || !same(x.subgoal.y, y.subgoal.y) {
                Some(format!(
                    "subgoal ({}, {}) vs ({}, {})",
                    x.subgoal.x, x.subgoal.y, y.subgoal.x, y.subgoal.y
                ))
            } else {
                None
            };
            if let Some(field) = field {
                return Some(format!("step {}, agent {}: {field}", ca.step, x.id));
            }
        }
    }
    (a.len() != b.len()).then(|| {
        format!(
            "the first run made {} decide calls, the second {}",
            a.len(),
            b.len()
        )
    })
}

fn determinism_check(scale: u32, opponent: &str, first: &[Call], second: &[Call]) -> Check {
    let name = format!("V{scale} determinism (same seed twice vs {opponent})");
    if first.is_empty() || second.is_empty() {
        return Check {
            name,
            status: Status::Fail,
            detail: "no decide call was made, so nothing was compared (see the failures above)"
                .to_owned(),
        };
    }
    match first_difference(first, second) {
        Some(diff) => Check {
            name,
            status: Status::Fail,
            detail: format!(
                "commands differ at {diff}: use only MatchInfo::seed for randomness, no clock, no HashMap iteration order, no state shared between matches"
            ),
        },
        None => Check {
            name,
            status: Status::Pass,
            detail: format!(
                "{} decide calls, {} commands identical bit for bit",
                first.len(),
                first.iter().map(|c| c.commands.len()).sum::<usize>()
            ),
        },
    }
}

fn timing_check(scale: u32, d: &DecisionTime, params: &Params) -> Check {
    let (dt, hang) = (params.dt as f64, params.hang_limit as f64);
    let stats = format!(
        "mean {}, p99 {}, max {} over {} calls",
        seconds(d.mean_s),
        seconds(d.p99_s),
        seconds(d.max_s),
        d.calls
    );
    let (status, verdict) = if d.calls == 0 {
        (Status::Fail, "no decide call completed".to_owned())
    } else if d.max_s > hang {
        (
            Status::Fail,
            format!(
                "a call took longer than the hang limit {} (a forfeit)",
                seconds(hang)
            ),
        )
    } else if d.mean_s > dt {
        (
            Status::Warn,
            format!(
                "mean over δt = {}: matches are flagged not real time",
                seconds(dt)
            ),
        )
    } else if d.max_s > 0.5 * hang {
        (
            Status::Warn,
            format!(
                "max over half the hang limit {}: a slower machine may forfeit",
                seconds(hang)
            ),
        )
    } else {
        (
            Status::Pass,
            format!(
                "mean ≤ δt = {}, max ≤ hang limit {}",
                seconds(dt),
                seconds(hang)
            ),
        )
    };
    Check {
        name: format!("V{scale} decision time"),
        status,
        detail: format!("{stats}; {verdict}"),
    }
}

fn info_check(info: &PluginInfo, path: Option<&Path>) -> Check {
    let mut notes = Vec::new();
    let stem = path
        .and_then(Path::file_name)
        .and_then(|f| f.to_str())
        .and_then(name_of_file);
    if let Some(stem) = stem
        && stem != info.name.as_str().replace('-', "_")
    {
        notes.push(format!(
            "its file is named for `{stem}` but it calls itself `{}`: results will show `{}`",
            info.name, info.name
        ));
    }
    if info.description.is_empty() {
        notes.push("no DESCRIPTION: `arena plugins` shows an empty line".to_owned());
    }
    Check {
        name: "load".to_owned(),
        status: if notes.is_empty() {
            Status::Pass
        } else {
            Status::Warn
        },
        detail: if notes.is_empty() {
            format!(
                "loaded {} {}, plugins-sdk {}, panic = unwind",
                info.name, info.version, info.sdk_version
            )
        } else {
            notes.join("; ")
        },
    }
}

/// The `behaviour vs {opponent}` row: a warning per strategic bug found, else the numbers.
fn behaviour_check(opponent: &str, summary: &Summary, params: &Params) -> Check {
    let name = format!("behaviour vs {opponent}");
    let warnings = summary.warnings(opponent, params);
    if summary.matches == 0 {
        return Check {
            name,
            status: Status::Fail,
            detail: "no match ended without a fault, so nothing was judged".to_owned(),
        };
    }
    if !warnings.is_empty() {
        return Check {
            name,
            status: Status::Warn,
            detail: format!("{}; {}", warnings.join("; "), summary.exchange()),
        };
    }
    Check {
        name,
        status: Status::Pass,
        detail: format!(
            "{} over {} matches, {} shots, closest approach {:.1} m",
            summary.exchange(),
            summary.matches,
            summary.shots,
            summary.closest.unwrap_or(f32::INFINITY)
        ),
    }
}

/// Creates the strategy once per scale with the configuration, before any match: the first
/// refusal is the `config` row (one message for the whole run), or `None` when every creation
/// succeeds. A creation that runs past the hang limit is abandoned and reported.
fn config_check(
    subject: &Arc<dyn StrategySource>,
    cfg: &CheckConfig,
) -> Result<Option<Check>, ConformanceError> {
    for &scale in &cfg.scales {
        let stepper =
            Stepper::new(cfg.seed, scale, cfg.params).map_err(|e| ConformanceError::Game {
                scale,
                label: "configuration check".to_owned(),
                source: e.into(),
            })?;
        let info = stepper.match_info(Side::Blue, &cfg.config);
        let (tx, rx) = std::sync::mpsc::channel();
        let source = subject.clone();
        std::thread::spawn(move || {
            // Whether a failure is the worker process dying is known only on this thread (the
            // fault record is thread-local), so it travels with the error.
            let r = source
                .create(&info)
                .map(drop)
                .map_err(|e| (crate::worker::is_process_fault(&e), e));
            let _ = tx.send(r);
        });
        let limit = std::time::Duration::from_secs_f32(cfg.params.hang_limit.max(0.001));
        let fail = |detail: String| {
            Some(Check {
                name: "config".to_owned(),
                status: Status::Fail,
                detail,
            })
        };
        match rx.recv_timeout(limit) {
            Ok(Ok(())) => {}
            Ok(Err((false, e))) if e.kind == StrategyErrorKind::Error => {
                return Ok(fail(format!(
                    "refused at V{scale}: {}; nothing else was played",
                    e.message
                )));
            }
            Ok(Err((_, e))) => {
                return Ok(fail(format!(
                    "creating the strategy at V{scale} failed: {e}; nothing else was played"
                )));
            }
            Err(_) => {
                return Ok(fail(format!(
                    "creating the strategy at V{scale} did not return within the hang limit of {}; nothing else was played",
                    seconds(cfg.params.hang_limit as f64)
                )));
            }
        }
    }
    Ok(None)
}

/// The parameters of the noisy match: local intel, message loss and sensor noise, so a strategy
/// meets empty intel lists and perturbed positions.
pub fn noisy_params(base: &Params) -> Params {
    let mut p = *base;
    p.intel = IntelMode::Local;
    p.message_loss = 0.2;
    p.sensor_noise = 0.05;
    p
}

/// Runs the conformance matches of `subject` against `opponents` (see the module docs).
pub fn check(
    subject: Arc<dyn StrategySource>,
    opponents: &[Opponent],
    cfg: &CheckConfig,
) -> Result<ConformanceReport, ConformanceError> {
    if opponents.is_empty() {
        return Err(ConformanceError::NoOpponents);
    }
    if cfg.scales.is_empty() {
        return Err(ConformanceError::NoScales);
    }
    validate_params(&cfg.params)?;
    let info = subject.info().clone();
    let mut checks = vec![info_check(&info, subject.path())];
    let mut timing = Vec::new();
    let report = |checks: Vec<Check>, timing: Vec<ScaleTiming>| ConformanceReport {
        plugin: SubjectInfo {
            name: info.name.to_string(),
            version: info.version.to_string(),
            sdk_version: info.sdk_version.to_string(),
            description: info.description.to_string(),
            path: subject.path().map(Path::to_owned),
        },
        dt_s: cfg.params.dt as f64,
        hang_limit_s: cfg.params.hang_limit as f64,
        max_steps: cfg.params.max_steps,
        seed: cfg.seed,
        checks,
        timing,
    };
    if let Some(refused) = config_check(&subject, cfg)? {
        checks.push(refused);
        return Ok(report(checks, timing));
    }
    let mut summaries = vec![Summary::default(); opponents.len()];
    for &scale in &cfg.scales {
        let spec = MatchSpec {
            seed: cfg.seed,
            scale,
            params: cfg.params,
            replay: None,
        };
        let mut times: Vec<f64> = Vec::new();
        let mut reference: Option<Vec<Call>> = None;
        for (opponent, summary) in opponents.iter().zip(&mut summaries) {
            for side in [Side::Blue, Side::Red] {
                let label = format!("vs {} as {}", opponent.name, side.as_str());
                let played = play_recorded(&subject, &cfg.config, opponent, side, &spec, &label)?;
                checks.push(match_check(
                    format!("V{scale} {label}"),
                    side,
                    &opponent.name,
                    &played.result,
                ));
                times.extend(played.calls.iter().map(|c| c.seconds));
                // A match cut short by a fault says nothing about strategy; its row fails.
                if played.result.faults.is_empty() {
                    summary.add(&played.watch);
                }
                reference.get_or_insert(played.calls);
            }
        }
        let first = &opponents[0];
        let again = play_recorded(
            &subject,
            &cfg.config,
            first,
            Side::Blue,
            &spec,
            "determinism rerun",
        )?;
        times.extend(again.calls.iter().map(|c| c.seconds));
        checks.push(determinism_check(
            scale,
            &first.name,
            reference.as_deref().unwrap_or_default(),
            &again.calls,
        ));
        let decision = DecisionTime::of(&times);
        checks.push(timing_check(scale, &decision, &cfg.params));
        timing.push(ScaleTiming { scale, decision });
    }
    for (opponent, summary) in opponents.iter().zip(&summaries) {
        checks.push(behaviour_check(&opponent.name, summary, &cfg.params));
    }
    // One match with lossy, noisy, local intel at the middle scale.
    let scale = cfg.scales[cfg.scales.len() / 2];
    let params = noisy_params(&cfg.params);
    let spec = MatchSpec {
        seed: cfg.seed,
        scale,
        params,
        replay: None,
    };
    let first = &opponents[0];
    let label = format!(
        "vs {} with local intel, λ = {}, σ = {}",
        first.name, params.message_loss, params.sensor_noise
    );
    let played = play_recorded(&subject, &cfg.config, first, Side::Blue, &spec, &label)?;
    checks.push(match_check(
        format!("V{scale} {label}"),
        Side::Blue,
        &first.name,
        &played.result,
    ));
    Ok(report(checks, timing))
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicU32, Ordering};

    use plugins_sdk::{RVec, Strategy, Task};

    use super::*;
    use crate::plugin::InProcess;

    // The real baselines, linked in-process: their root-module symbols are named after their
    // crates, so their rlibs link together.
    use strategy_idle::Idle;
    use strategy_rush::Rush;

    fn opponents() -> Vec<Opponent> {
        vec![
            Opponent {
                name: "rush".to_owned(),
                source: Arc::new(InProcess::new::<Rush>()),
            },
            Opponent {
                name: "idle".to_owned(),
                source: Arc::new(InProcess::new::<Idle>()),
            },
        ]
    }

    fn short(steps: u32, scales: &[u32]) -> CheckConfig {
        let mut cfg = CheckConfig::default();
        cfg.params.max_steps = steps;
        cfg.scales = scales.to_vec();
        cfg
    }

    #[test]
    fn rush_passes_every_check() {
        let r = check(
            Arc::new(InProcess::new::<Rush>()),
            &opponents(),
            &CheckConfig::default(),
        )
        .expect("runs");
        assert!(r.passed(), "{r}");
        // load + per scale (4 matches + determinism + timing) + behaviour per opponent + the
        // noisy match.
        assert_eq!(r.checks.len(), 1 + 3 * 6 + 2 + 1, "{r}");
        assert_eq!(r.count(Status::Fail), 0);
        assert_eq!(r.timing.len(), 3);
        for t in &r.timing {
            // 4 matches + the rerun, each at most max_steps calls, at least one call each.
            assert!(
                t.decision.calls >= 5 && t.decision.calls <= 5 * 300,
                "{t:?}"
            );
            assert!(t.decision.max_s >= t.decision.mean_s);
        }
        // The decision-time rows may warn on a slow or busy machine (a mean over δt, a call
        // over half the hang limit): that depends on the machine, not on the strategy. Every
        // other row must pass outright, and the summary must count what the rows say.
        for c in &r.checks {
            if c.name.ends_with(" decision time") {
                assert!(
                    c.status == Status::Pass
                        || (c.status == Status::Warn
                            && (c.detail.contains("not real time")
                                || c.detail.contains("a slower machine may forfeit"))),
                    "{c:?}"
                );
            } else if c.name.starts_with("behaviour vs ") {
                // Rush is naive on purpose: against itself its agents pile up against the same
                // obstacle (it has no avoidance), which the row reports; it always trades hits.
                assert!(c.detail.contains("hits made"), "{c:?}");
                assert_ne!(c.status, Status::Fail, "{c:?}");
            } else {
                assert_eq!(c.status, Status::Pass, "{c:?}");
            }
        }
        let text = r.to_string();
        assert!(text.starts_with("plugin   rush"), "{text}");
        let summary = format!(
            "PASS: {} checks, 0 failed, {} warning",
            r.checks.len(),
            r.count(Status::Warn)
        );
        assert!(text.contains(&summary), "{summary:?} not in {text}");
    }

    /// Stands still but turns by a process-wide counter: a different answer on every rerun.
    struct Drifting;
    static CALLS: AtomicU32 = AtomicU32::new(0);

    impl Strategy for Drifting {
        const NAME: &'static str = "drifting";
        const VERSION: &'static str = "0.0.0";
        const DESCRIPTION: &'static str = "keeps state between matches";
        fn new(_: &MatchInfo) -> Result<Self, String> {
            Ok(Drifting)
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            let turn = CALLS.fetch_add(1, Ordering::Relaxed) as f32 * 1e-3;
            out.extend(view.agents.iter().map(|a| Command {
                heading: turn,
                ..Command::stand(a.me.id, a.me.pos, a.me.heading)
            }));
            Ok(())
        }
    }

    #[test]
    fn state_shared_between_matches_fails_determinism() {
        let r = check(
            Arc::new(InProcess::new::<Drifting>()),
            &opponents(),
            &short(20, &[3]),
        )
        .expect("runs");
        assert!(!r.passed(), "{r}");
        let failed: Vec<_> = r.failures().collect();
        assert_eq!(failed.len(), 1, "{r}");
        assert!(failed[0].name.contains("determinism"), "{r}");
        assert!(failed[0].detail.contains("step 0, agent 0: heading"), "{r}");
    }

    /// Answers one command too few once the team has lost nobody and the step reaches 5.
    struct Short;

    impl Strategy for Short {
        const NAME: &'static str = "short";
        const VERSION: &'static str = "0.0.0";
        const DESCRIPTION: &'static str = "forgets one agent at step 5";
        fn new(_: &MatchInfo) -> Result<Self, String> {
            Ok(Short)
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            let skip = usize::from(view.step >= 5);
            out.extend(
                view.agents
                    .iter()
                    .skip(skip)
                    .map(|a| Command::toward(a.me.id, a.me.pos, a.me.pos, 0.0, Task::Search)),
            );
            Ok(())
        }
    }

    #[test]
    fn a_wrong_count_fails_every_match_and_names_the_step() {
        let r = check(
            Arc::new(InProcess::new::<Short>()),
            &opponents(),
            &short(20, &[3, 9]),
        )
        .expect("runs");
        assert!(!r.passed());
        let matches: Vec<_> = r
            .checks
            .iter()
            .filter(|c| {
                c.name.contains(" vs ")
                    && !c.name.contains("determinism")
                    && !c.name.starts_with("behaviour")
            })
            .collect();
        assert_eq!(matches.len(), 2 * 4 + 1, "{r}");
        for c in matches {
            assert_eq!(c.status, Status::Fail, "{c:?}");
            assert!(
                c.detail.contains("fault at step 5: WrongCount"),
                "{}",
                c.detail
            );
        }
        // The faults are reproducible, so determinism still holds.
        assert!(
            r.checks
                .iter()
                .filter(|c| c.name.contains("determinism"))
                .all(|c| c.status == Status::Pass),
            "{r}"
        );
    }

    #[test]
    fn idle_is_warned_that_it_never_fired_nor_came_close() {
        let r = check(
            Arc::new(InProcess::new::<Idle>()),
            &opponents(),
            &short(120, &[3]),
        )
        .expect("runs");
        assert!(r.passed(), "warnings only: {r}");
        let row = |name: &str| {
            r.checks
                .iter()
                .find(|c| c.name == name)
                .unwrap_or_else(|| panic!("no {name} row in {r}"))
        };
        let vs_idle = row("behaviour vs idle");
        assert_eq!(vs_idle.status, Status::Warn, "{r}");
        for part in [
            "never fired a shot in 2 matches",
            "never came within attack range ρ1 = 1 m of idle",
            // The first step is the first one watched.
            "stuck: no agent moved 0.5 m and no hit for 119 steps from step 1 (V3 as blue)",
            "hits made 0, taken 0 (no hits either way)",
        ] {
            assert!(
                vs_idle.detail.contains(part),
                "{part:?} not in {}",
                vs_idle.detail
            );
        }
        let vs_rush = row("behaviour vs rush");
        assert_eq!(vs_rush.status, Status::Warn, "{r}");
        // Rush walks into idle's sectors, so idle does fire; it is still stuck where it stands.
        assert!(vs_rush.detail.contains("stuck: "), "{}", vs_rush.detail);
        assert!(
            !vs_rush.detail.contains("never fired"),
            "{}",
            vs_rush.detail
        );
        assert!(r.to_string().contains("behaviour vs idle"), "{r}");
    }

    /// Refuses every configuration but the empty one.
    struct Picky;

    impl Strategy for Picky {
        const NAME: &'static str = "picky";
        const VERSION: &'static str = "0.0.0";
        const DESCRIPTION: &'static str = "takes no configuration";
        fn new(info: &MatchInfo) -> Result<Self, String> {
            plugins_sdk::PluginConfig::parse("picky", info.config.as_str(), &[])?;
            Ok(Picky)
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            out.extend(
                view.agents
                    .iter()
                    .map(|a| Command::stand(a.me.id, a.me.pos, 0.0)),
            );
            Ok(())
        }
    }

    #[test]
    fn a_refused_configuration_is_one_row_and_nothing_is_played() {
        let mut cfg = short(20, &[3, 9]);
        cfg.config = "speed = 0.8".to_owned();
        let r = check(Arc::new(InProcess::new::<Picky>()), &opponents(), &cfg).expect("runs");
        assert!(!r.passed(), "{r}");
        assert_eq!(r.checks.len(), 2, "load and config only: {r}");
        let c = &r.checks[1];
        assert_eq!((c.name.as_str(), c.status), ("config", Status::Fail));
        assert_eq!(
            c.detail,
            "refused at V3: invalid picky configuration: unknown key `speed` (picky takes no configuration); nothing else was played"
        );
        let text = r.to_string();
        assert_eq!(text.matches("unknown key").count(), 1, "{text}");
        assert!(r.timing.is_empty());
    }

    #[test]
    fn no_decide_call_is_a_failure_not_a_pass() {
        let c = determinism_check(3, "rush", &[], &[]);
        assert_eq!(c.status, Status::Fail);
        assert!(c.detail.contains("no decide call"), "{}", c.detail);
        let b = behaviour_check("rush", &Summary::default(), &Params::default());
        assert_eq!(b.status, Status::Fail);
    }

    #[test]
    fn timing_verdicts() {
        let p = Params::default();
        let d = |mean_s, max_s| DecisionTime {
            calls: 10,
            mean_s,
            p99_s: max_s,
            max_s,
        };
        assert_eq!(timing_check(3, &d(1e-4, 1e-3), &p).status, Status::Pass);
        assert_eq!(timing_check(3, &d(0.2, 0.3), &p).status, Status::Warn);
        assert_eq!(timing_check(3, &d(0.01, 0.7), &p).status, Status::Warn);
        assert_eq!(timing_check(3, &d(0.01, 1.5), &p).status, Status::Fail);
        assert_eq!(
            timing_check(3, &DecisionTime::default(), &p).status,
            Status::Fail
        );
    }

    #[test]
    fn empty_inputs_are_errors() {
        let subject: Arc<dyn StrategySource> = Arc::new(InProcess::new::<Idle>());
        assert!(matches!(
            check(subject.clone(), &[], &CheckConfig::default()),
            Err(ConformanceError::NoOpponents)
        ));
        assert!(matches!(
            check(subject, &opponents(), &short(10, &[])),
            Err(ConformanceError::NoScales)
        ));
    }

    #[test]
    fn durations_read_well() {
        assert_eq!(seconds(12.34e-6), "12.3 µs");
        assert_eq!(seconds(4.561e-3), "4.56 ms");
        assert_eq!(seconds(0.1), "100 ms");
        assert_eq!(seconds(1.0), "1 s");
        assert_eq!(seconds(1.25), "1.25 s");
        assert_eq!(seconds(20e-6), "20 µs");
    }
}
