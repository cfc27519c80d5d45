//! Worker processes: each plugin runs in a child process of the arena, so that a plugin that
//! exits, aborts, crashes, runs out of memory or hangs costs one match (a recorded fault), never
//! the arena.
//!
//! A [`WorkerSource`] is a [`StrategySource`] like a loaded plugin: the match is played by the
//! parent on the one [`crate::stepper::Stepper`], and each `create` and `decide` call is sent to
//! a worker process (`arena worker`, see [`serve`]) over a Unix socket pair (the worker's stdin
//! and stdout, which it moves off the standard streams before the plugin runs) in a compact
//! binary protocol ([`wire`]). Every call has a deadline, the hang limit of the match: a worker that does not
//! answer in time is killed (SIGKILL, then reaped), and the call is a [`FaultKind::Hang`]. A
//! worker that dies (exit, abort, signal, out of memory, stack overflow) or breaks the protocol
//! is a [`FaultKind::Crash`] whose message gives the exit code or signal. Either way the next
//! match gets a fresh worker. Each strategy of a match has its own worker; a worker serves one
//! strategy at a time and goes back to its source's pool when the match ends.
//!
//! Limits ([`Limits`]): the worker's address space (`RLIMIT_AS`, so a huge allocation fails in
//! the worker), its CPU time per match (`RLIMIT_CPU`, SIGXCPU when passed), its own working
//! directory, and its stdout/stderr sent to a log file instead of the arena's output. With
//! [`WorkerConfig::sandbox`] the worker also enters the sandbox of [`sandbox`] before loading the
//! plugin.
//!
//! Results are the same as in-process for well-behaved plugins: views and commands cross bit for
//! bit, and the strategy is created from the same `MatchInfo`.

mod child;
pub mod sandbox;
pub mod wire;

use std::{
    cell::RefCell,
    ffi::OsString,
    fs::OpenOptions,
    os::unix::process::ExitStatusExt,
    path::{Path, PathBuf},
    process::{Child, ExitStatus, Stdio},
    sync::{Arc, Mutex, PoisonError},
    time::{Duration, Instant},
};

use abi_stable::{
    sabi_trait::TD_Opaque,
    std_types::{RErr, ROk, RResult, RVec},
};
use plugins_sdk::{
    Command, DebugSink, FfiStrategy, FfiStrategy_TO, MatchInfo, PluginInfo, SDK_VERSION,
    StrategyBox, StrategyError, TeamView,
};

pub use child::serve;
use wire::{Channel, PROTOCOL_VERSION, WireError};

use crate::{
    plugin::{PluginError, StrategySource, check_library},
    result::FaultKind,
};

/// The message tags of the protocol.
mod msg {
    /// Parent → worker: protocol version, plugin path, limits, sandbox.
    pub const INIT: u8 = 1;
    /// Parent → worker: create a strategy from a `MatchInfo`.
    pub const CREATE: u8 = 2;
    /// Parent → worker: decide on a `TeamView`.
    pub const DECIDE: u8 = 3;
    /// Parent → worker: drop the strategy (the match is over).
    pub const END: u8 = 4;
    /// Parent → worker: the debug marks of the last decision.
    pub const DEBUG: u8 = 5;
    /// Worker → parent: the plugin is loaded; its `PluginInfo`.
    pub const READY: u8 = 0x81;
    /// Worker → parent: the plugin cannot be loaded; why.
    pub const LOAD_FAILED: u8 = 0x82;
    /// Worker → parent: the strategy was created.
    pub const CREATED: u8 = 0x83;
    /// Worker → parent: `new` failed; the `StrategyError`.
    pub const CREATE_FAILED: u8 = 0x84;
    /// Worker → parent: the commands, then 0 or 1 and a `StrategyError`.
    pub const DECIDED: u8 = 0x85;
    /// Worker → parent: the strategy was dropped.
    pub const ENDED: u8 = 0x86;
    /// Worker → parent: the debug marks, then 0 or 1 and a `StrategyError`.
    pub const DEBUGGED: u8 = 0x87;
}

/// The environment variable that sets how long the arena polls for a worker's answer before it
/// blocks, in microseconds (default [`wire::DEFAULT_SPIN`]; 0 blocks at once).
pub const SPIN_ENV: &str = "ARENA_WORKER_SPIN_US";

/// How long to poll for a worker's answer: [`SPIN_ENV`] when it holds a number of
/// microseconds, else [`wire::DEFAULT_SPIN`].
fn answer_spin() -> Duration {
    std::env::var(SPIN_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
        .map_or(wire::DEFAULT_SPIN, Duration::from_micros)
}

/// The subcommand of the arena executable that runs [`serve`].
pub const WORKER_SUBCOMMAND: &str = "worker";

/// Default address-space limit of a worker, MiB (virtual memory, not resident memory: thread
/// stacks and allocator arenas count, so it is far above what a strategy uses).
pub const DEFAULT_ADDRESS_SPACE_MB: u64 = 8192;

/// Default CPU-time limit of a worker per match, s (a match of 300 steps within the real-time
/// budget of δt = 0.1 s uses at most 30 s of one core).
pub const DEFAULT_CPU_SECONDS_PER_MATCH: u64 = 300;

/// How long a worker may take to start and load its plugin.
pub const DEFAULT_LOAD_TIMEOUT: Duration = Duration::from_secs(60);

/// Per-worker resource limits; 0 means no limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Address space (`RLIMIT_AS`), MiB.
    pub address_space_mb: u64,
    /// CPU time (user + system) per match (`RLIMIT_CPU` from the start of each match), s.
    pub cpu_seconds_per_match: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            address_space_mb: DEFAULT_ADDRESS_SPACE_MB,
            cpu_seconds_per_match: DEFAULT_CPU_SECONDS_PER_MATCH,
        }
    }
}

/// How to start workers.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// The executable that serves the worker protocol (the `arena` binary).
    pub program: PathBuf,
    /// Its arguments (`["worker"]`).
    pub args: Vec<OsString>,
    /// The worker's working directory (created if missing); `None`: the arena's.
    pub dir: Option<PathBuf>,
    /// Where the worker's stdout and stderr go (appended); `None`: the arena's stderr.
    pub log: Option<PathBuf>,
    /// Resource limits.
    pub limits: Limits,
    /// Enter the sandbox ([`sandbox`]) before loading the plugin (needs `dir`).
    pub sandbox: bool,
    /// How long starting a worker and loading its plugin may take.
    pub load_timeout: Duration,
}

impl WorkerConfig {
    /// Workers served by `program worker`, default limits, no directory or log of their own.
    pub fn new(program: PathBuf) -> WorkerConfig {
        WorkerConfig {
            program,
            args: vec![WORKER_SUBCOMMAND.into()],
            dir: None,
            log: None,
            limits: Limits::default(),
            sandbox: false,
            load_timeout: DEFAULT_LOAD_TIMEOUT,
        }
    }

    /// Workers served by the running executable (`arena worker`).
    pub fn current_exe() -> std::io::Result<WorkerConfig> {
        Ok(WorkerConfig::new(std::env::current_exe()?))
    }
}

thread_local! {
    /// The last process-level fault (crash or killed hang) a worker strategy reported on this
    /// thread, with its message: the stepper reads it to classify the `StrategyError` that went
    /// with it, which a plugin cannot forge.
    static PROCESS_FAULT: RefCell<Option<(FaultKind, String)>> = const { RefCell::new(None) };
}

/// Records a process-level fault for [`fault_kind`] and returns the error that carries it.
fn process_fault(kind: FaultKind, message: String) -> StrategyError {
    PROCESS_FAULT.with(|f| *f.borrow_mut() = Some((kind, message.clone())));
    StrategyError::error(message)
}

/// The fault kind of a failed `create` or `decide`: [`FaultKind::Crash`] or
/// [`FaultKind::Hang`] where a worker process died or was killed during the call (on this
/// thread), else the kind the strategy reported.
pub fn fault_kind(e: &StrategyError) -> FaultKind {
    PROCESS_FAULT
        .with(|f| {
            let mut f = f.borrow_mut();
            match f.as_ref() {
                Some((_, m)) if m.as_str() == e.message.as_str() => f.take().map(|(k, _)| k),
                _ => None,
            }
        })
        .unwrap_or_else(|| e.kind.into())
}

/// Whether `e` was a worker process's crash or killed hang rather than the strategy's own
/// answer (for callers that only look, such as a preflight): like [`fault_kind`], it consumes the
/// record.
pub fn is_process_fault(e: &StrategyError) -> bool {
    matches!(fault_kind(e), FaultKind::Crash | FaultKind::Hang)
}

/// The name and meaning of the signals a worker is likely to die of.
fn signal_name(sig: i32) -> (&'static str, &'static str) {
    match sig {
        libc::SIGSEGV => ("SIGSEGV", "invalid memory access"),
        libc::SIGABRT => (
            "SIGABRT",
            "abort: a failed allocation, a stack overflow or a panic that could not unwind",
        ),
        libc::SIGBUS => ("SIGBUS", "bus error, e.g. a library truncated while loaded"),
        libc::SIGILL => ("SIGILL", "illegal instruction"),
        libc::SIGFPE => ("SIGFPE", "arithmetic exception"),
        libc::SIGKILL => (
            "SIGKILL",
            "killed, e.g. by the system's out-of-memory killer",
        ),
        libc::SIGXCPU => ("SIGXCPU", "over its CPU time limit per match"),
        libc::SIGTERM => ("SIGTERM", "terminated"),
        libc::SIGSYS => ("SIGSYS", "a system call the sandbox forbids"),
        _ => ("", ""),
    }
}

/// How a worker process ended, in words.
pub fn describe_exit(status: ExitStatus, limits: &Limits) -> String {
    if let Some(code) = status.code() {
        return format!("worker process exited with code {code}");
    }
    match status.signal() {
        Some(sig) => {
            let (name, meaning) = signal_name(sig);
            let mut s = if name.is_empty() {
                format!("worker process was killed by signal {sig}")
            } else {
                format!("worker process was killed by signal {sig} ({name}: {meaning}")
            };
            if sig == libc::SIGXCPU && limits.cpu_seconds_per_match > 0 {
                s.push_str(&format!(
                    " of {} s, cpu_seconds_per_match",
                    limits.cpu_seconds_per_match
                ));
            }
            if sig == libc::SIGABRT && limits.address_space_mb > 0 {
                s.push_str(&format!(
                    "; its address space is limited to {} MiB, address_space_mb",
                    limits.address_space_mb
                ));
            }
            if !name.is_empty() {
                s.push(')');
            }
            s
        }
        None => format!("worker process ended ({status})"),
    }
}

/// One running worker process and its channel.
#[derive(Debug)]
struct Worker {
    child: Child,
    ch: Channel,
}

/// What ended a call to a worker: already classified and described.
#[derive(Debug)]
struct CallFault {
    kind: FaultKind,
    message: String,
}

impl Worker {
    /// Starts a worker for `path` and waits until it has loaded the plugin.
    fn spawn(path: &Path, cfg: &WorkerConfig) -> Result<(Worker, PluginInfo), PluginError> {
        let fail = |message: String| PluginError::Worker {
            path: path.to_owned(),
            message,
        };
        let (mine, theirs) =
            wire::socket_pair().map_err(|e| fail(format!("cannot create a socket pair: {e}")))?;
        let their_out = theirs
            .try_clone()
            .map_err(|e| fail(format!("cannot duplicate a socket: {e}")))?;
        let mut cmd = std::process::Command::new(&cfg.program);
        cmd.args(&cfg.args)
            .stdin(Stdio::from(theirs))
            .stdout(Stdio::from(their_out))
            // Fewer malloc arenas: each reserves 64 MiB of address space per thread.
            .env("MALLOC_ARENA_MAX", "2");
        match &cfg.log {
            Some(log) => {
                if let Some(parent) = log.parent() {
                    std::fs::create_dir_all(parent)
                        .map_err(|e| fail(format!("cannot create {}: {e}", parent.display())))?;
                }
                let file = OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(log)
                    .map_err(|e| fail(format!("cannot open the log {}: {e}", log.display())))?;
                cmd.stderr(Stdio::from(file));
            }
            None => {
                cmd.stderr(Stdio::inherit());
            }
        }
        if let Some(dir) = &cfg.dir {
            std::fs::create_dir_all(dir)
                .map_err(|e| fail(format!("cannot create {}: {e}", dir.display())))?;
            cmd.current_dir(dir);
        } else if cfg.sandbox {
            return Err(fail(
                "a sandboxed worker needs a working directory of its own".into(),
            ));
        }
        let child = cmd.spawn().map_err(|e| {
            fail(format!(
                "cannot start {} {}: {e}",
                cfg.program.display(),
                WORKER_SUBCOMMAND
            ))
        })?;
        // `cmd` holds the child's ends until it is dropped: the parent must not keep them open.
        drop(cmd);
        let channel = mine.try_clone().and_then(|input| Channel::new(input, mine));
        let mut w = Worker {
            child,
            ch: match channel {
                Ok(ch) => ch,
                Err(e) => return Err(fail(format!("cannot set up the worker's socket: {e}"))),
            },
        };
        w.ch.set_spin(answer_spin());
        if let Err(e) = w.ch.set_timeout(Some(cfg.load_timeout)) {
            w.kill();
            return Err(fail(format!("cannot set the worker's socket timeout: {e}")));
        }
        let deadline = Instant::now().checked_add(cfg.load_timeout);
        let limits = cfg.limits;
        w.ch.begin(msg::INIT)
            .u32(PROTOCOL_VERSION)
            .str(&path.to_string_lossy())
            .u64(limits.address_space_mb.saturating_mul(1 << 20))
            .u8(u8::from(cfg.sandbox));
        let reply = w.ch.send(deadline).and_then(|()| {
            let (tag, mut d) = w.ch.recv(deadline)?;
            match tag {
                msg::READY => Ok(Ok(d.info()?)),
                msg::LOAD_FAILED => {
                    let e = match d.u8()? {
                        1 => PluginError::Incompatible {
                            path: path.to_owned(),
                            plugin_sdk: d.string()?,
                            host_sdk: SDK_VERSION,
                            details: d.string()?,
                        },
                        2 => PluginError::PanicAbort {
                            path: path.to_owned(),
                            name: d.string()?,
                            version: d.string()?,
                            sdk: d.string()?,
                        },
                        _ => PluginError::Open {
                            path: path.to_owned(),
                            message: d.string()?,
                        },
                    };
                    Ok(Err(e))
                }
                other => Err(WireError::Malformed(format!(
                    "unexpected reply tag {other}"
                ))),
            }
        });
        match reply {
            Ok(Ok(info)) => Ok((w, info)),
            Ok(Err(e)) => {
                w.kill();
                Err(e)
            }
            Err(WireError::Timeout) => {
                w.kill();
                Err(fail(format!(
                    "the worker did not load the plugin within {:.0} s and was killed",
                    cfg.load_timeout.as_secs_f64()
                )))
            }
            Err(e) => {
                let death = w.death(&limits);
                Err(fail(format!("while loading the plugin, the {death} ({e})")))
            }
        }
    }

    /// Kills the process (if it still runs) and reaps it.
    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Whether the process has ended (it died while idle).
    fn has_exited(&mut self) -> bool {
        !matches!(self.child.try_wait(), Ok(None))
    }

    /// After its channel failed: how the process ended (waiting a moment for it to finish
    /// dying), or, if it still runs, that it was killed.
    fn death(&mut self, limits: &Limits) -> String {
        let t0 = Instant::now();
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) => return describe_exit(status, limits),
                Ok(None) if t0.elapsed() < Duration::from_millis(500) => {
                    std::thread::sleep(Duration::from_millis(2));
                }
                _ => {
                    self.kill();
                    return "worker process broke its channel to the arena and was killed"
                        .to_owned();
                }
            }
        }
    }

    /// Classifies a failed call: a timeout kills the worker (hang), anything else is a crash.
    fn fault(&mut self, e: WireError, what: &str, hang: Duration, limits: &Limits) -> CallFault {
        match e {
            // A worker that died by itself just before the deadline crashed; it did not hang.
            WireError::Timeout if matches!(self.child.try_wait(), Ok(Some(_))) => {
                let death = self.death(limits);
                CallFault {
                    kind: FaultKind::Crash,
                    message: format!("{death} during {what}"),
                }
            }
            WireError::Timeout => {
                self.kill();
                CallFault {
                    kind: FaultKind::Hang,
                    message: format!(
                        "{what} did not return within the hang limit of {:.3} s; its worker process was killed",
                        hang.as_secs_f64()
                    ),
                }
            }
            WireError::Malformed(m) => {
                self.kill();
                CallFault {
                    kind: FaultKind::Crash,
                    message: format!(
                        "worker process sent a malformed answer to {what} ({m}) and was killed"
                    ),
                }
            }
            other => {
                let death = self.death(limits);
                let detail = match other {
                    WireError::Io(e) => format!(" ({e})"),
                    _ => String::new(),
                };
                CallFault {
                    kind: FaultKind::Crash,
                    message: format!("{death} during {what}{detail}"),
                }
            }
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // An idle worker exits when its channel closes; one that does not is killed.
        if !self.has_exited() {
            self.kill();
        }
    }
}

/// The workers of one plugin: the idle ones, and how to start more.
#[derive(Debug)]
struct Pool {
    path: PathBuf,
    config: WorkerConfig,
    idle: Mutex<Vec<Worker>>,
}

impl Pool {
    /// An idle worker that is still alive, or a new one.
    fn lease(&self) -> Result<Worker, PluginError> {
        loop {
            let w = self.idle.lock().ok().and_then(|mut v| v.pop());
            match w {
                Some(mut w) => {
                    if !w.has_exited() {
                        return Ok(w);
                    }
                }
                None => return Worker::spawn(&self.path, &self.config).map(|(w, _)| w),
            }
        }
    }

    fn give_back(&self, w: Worker) {
        if let Ok(mut v) = self.idle.lock() {
            v.push(w);
        }
    }
}

/// A plugin served by worker processes (see the module docs).
#[derive(Debug)]
pub struct WorkerSource {
    pool: Arc<Pool>,
    info: PluginInfo,
}

impl WorkerSource {
    /// Checks the library file, starts a first worker and loads the plugin there; the plugin is
    /// never loaded into this process. Errors are those of loading in-process (the worker's
    /// own), or [`PluginError::Worker`] when no worker could be started.
    pub fn start(path: &Path, config: WorkerConfig) -> Result<WorkerSource, PluginError> {
        check_library(path)?;
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
        let (worker, info) = Worker::spawn(&path, &config)?;
        Ok(WorkerSource {
            pool: Arc::new(Pool {
                path,
                config,
                idle: Mutex::new(vec![worker]),
            }),
            info,
        })
    }

    /// How workers are started and limited.
    pub fn config(&self) -> &WorkerConfig {
        &self.pool.config
    }
}

/// The hang limit of a match as a duration ([`Duration::MAX`] when it does not fit one).
fn hang_of(info: &MatchInfo) -> Duration {
    Duration::try_from_secs_f64(f64::from(info.params.hang_limit)).unwrap_or(Duration::MAX)
}

impl StrategySource for WorkerSource {
    fn info(&self) -> &PluginInfo {
        &self.info
    }

    fn path(&self) -> Option<&Path> {
        Some(&self.pool.path)
    }

    fn bounded(&self) -> bool {
        true
    }

    fn create(&self, info: &MatchInfo) -> Result<StrategyBox, StrategyError> {
        let limits = self.pool.config.limits;
        let mut w = self.pool.lease().map_err(|e| {
            process_fault(
                FaultKind::Crash,
                format!("no worker process for the strategy: {e}"),
            )
        })?;
        if let Err(e) = allow_cpu(w.child.id(), limits.cpu_seconds_per_match) {
            w.kill();
            return Err(process_fault(
                FaultKind::Crash,
                format!("cannot set the worker's CPU limit for the match: {e}"),
            ));
        }
        let hang = hang_of(info);
        let deadline = Instant::now().checked_add(hang);
        let reply = (|| -> Result<Option<StrategyError>, WireError> {
            w.ch.set_timeout(deadline.map(|_| hang))?;
            w.ch.begin(msg::CREATE).match_info(info)?;
            w.ch.send(deadline)?;
            let (tag, mut d) = w.ch.recv(deadline)?;
            match tag {
                msg::CREATED => Ok(None),
                msg::CREATE_FAILED => Ok(Some(d.error()?)),
                other => Err(WireError::Malformed(format!("reply tag {other}"))),
            }
        })();
        match reply {
            Ok(None) => Ok(FfiStrategy_TO::from_value(
                WorkerStrategy {
                    pool: self.pool.clone(),
                    worker: Mutex::new(Ok(w)),
                    hang,
                },
                TD_Opaque,
            )),
            Ok(Some(e)) => {
                self.pool.give_back(w);
                Err(e)
            }
            Err(e) => {
                let f = w.fault(e, "new", hang, &limits);
                Err(process_fault(f.kind, f.message))
            }
        }
    }
}

/// CPU seconds process `pid` has used so far (user + system, all its threads), rounded up, from
/// `/proc/<pid>/stat`.
fn cpu_used(pid: u32) -> std::io::Result<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
    let bad = || std::io::Error::other(format!("unexpected /proc/{pid}/stat"));
    // After the command name in parentheses: state (field 3) … utime (14), stime (15).
    let rest = stat.rsplit_once(')').ok_or_else(bad)?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| -> std::io::Result<u64> {
        fields
            .get(i)
            .and_then(|f| f.parse::<u64>().ok())
            .ok_or_else(bad)
    };
    let ticks = tick(11)? + tick(12)?;
    // SAFETY: sysconf reads a constant of the system.
    let hz = u64::try_from(unsafe { libc::sysconf(libc::_SC_CLK_TCK) })
        .ok()
        .filter(|&h| h > 0)
        .unwrap_or(100);
    Ok(ticks.div_ceil(hz))
}

/// Allows worker `pid` the next match's `seconds` of CPU time from now (its `RLIMIT_CPU` soft
/// limit, SIGXCPU when passed; 0: no limit is set). Set by the parent with `prlimit`, so that
/// it also holds in the sandbox, which refuses the worker any change of its own limits.
fn allow_cpu(pid: u32, seconds: u64) -> std::io::Result<()> {
    if seconds == 0 {
        return Ok(());
    }
    let pid = libc::pid_t::try_from(pid).map_err(std::io::Error::other)?;
    let mut old = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: prlimit reads the limit of a child we own into a struct we pass.
    if unsafe { libc::prlimit(pid, libc::RLIMIT_CPU, std::ptr::null(), &mut old) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    let new = libc::rlimit {
        rlim_cur: cpu_used(pid as u32)?
            .saturating_add(seconds)
            .min(old.rlim_max),
        rlim_max: old.rlim_max,
    };
    // SAFETY: as above, setting it from a struct we pass.
    if unsafe { libc::prlimit(pid, libc::RLIMIT_CPU, &new, std::ptr::null_mut()) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// One strategy living in a worker process, for one side of one match.
struct WorkerStrategy {
    pool: Arc<Pool>,
    /// The worker, or why it is gone (what killed it, as a fault of that kind); behind a mutex
    /// only because `debug` takes `&self` (`decide` and `drop` reach it with `get_mut`, no lock).
    worker: Mutex<Result<Worker, (FaultKind, String)>>,
    hang: Duration,
}

impl FfiStrategy for WorkerStrategy {
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> RResult<(), StrategyError> {
        let slot = self
            .worker
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner);
        let w = match slot {
            Ok(w) => w,
            Err((kind, message)) => return RErr(process_fault(*kind, message.clone())),
        };
        let deadline = Instant::now().checked_add(self.hang);
        let reply = (|| -> Result<Option<StrategyError>, WireError> {
            w.ch.begin(msg::DECIDE).view(view);
            w.ch.send(deadline)?;
            let (tag, mut d) = w.ch.recv(deadline)?;
            if tag != msg::DECIDED {
                return Err(WireError::Malformed(format!("reply tag {tag}")));
            }
            d.commands_into(out)?;
            d.outcome()
        })();
        match reply {
            Ok(None) => ROk(()),
            Ok(Some(e)) => RErr(e),
            Err(e) => {
                let what = format!("decide at step {}", view.step);
                let limits = self.pool.config.limits;
                let f = w.fault(e, &what, self.hang, &limits);
                *slot = Err((f.kind, f.message.clone()));
                RErr(process_fault(f.kind, f.message))
            }
        }
    }

    fn debug(&self, sink: &mut DebugSink) -> RResult<(), StrategyError> {
        let mut slot = self.worker.lock().unwrap_or_else(PoisonError::into_inner);
        let w = match &mut *slot {
            Ok(w) => w,
            Err((_, message)) => return RErr(StrategyError::error(message.clone())),
        };
        let deadline = Instant::now().checked_add(self.hang);
        let reply = (|| -> Result<Option<StrategyError>, WireError> {
            w.ch.begin(msg::DEBUG);
            w.ch.send(deadline)?;
            let (tag, mut d) = w.ch.recv(deadline)?;
            if tag != msg::DEBUGGED {
                return Err(WireError::Malformed(format!("reply tag {tag}")));
            }
            d.debug_marks_into(sink)?;
            d.outcome()
        })();
        match reply {
            Ok(None) => ROk(()),
            Ok(Some(e)) => {
                sink.clear();
                RErr(e)
            }
            Err(e) => {
                // Marks are never a fault, but a worker that fails to give them is not trusted
                // again: it is killed, and the next decide records why as its fault.
                sink.clear();
                let limits = self.pool.config.limits;
                let f = w.fault(e, "debug marks", self.hang, &limits);
                let message = f.message.clone();
                *slot = Err((f.kind, f.message));
                RErr(StrategyError::error(message))
            }
        }
    }
}

impl Drop for WorkerStrategy {
    fn drop(&mut self) {
        let slot = self
            .worker
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner);
        let Ok(mut w) = std::mem::replace(slot, Err((FaultKind::Crash, String::new()))) else {
            return;
        };
        // The strategy is dropped in the worker; a worker that does not confirm in time (its
        // strategy's Drop hangs or crashes) is not used again.
        let grace = self.hang.max(Duration::from_secs(1));
        let deadline = Instant::now().checked_add(grace);
        w.ch.begin(msg::END);
        let ended =
            w.ch.set_timeout(Some(grace))
                .map_err(WireError::from)
                .and_then(|()| {
                    w.ch.send(deadline)?;
                    w.ch.recv(deadline).map(|(tag, _)| tag == msg::ENDED)
                });
        if matches!(ended, Ok(true)) {
            self.pool.give_back(w);
        } else {
            w.kill();
        }
    }
}
