//! Tournament sessions: starting a tournament into a directory, or resuming an interrupted one,
//! and playing what is left of it.
//!
//! A session loads every entrant's plugin (naming those that are not installed, or leaving them
//! out with [`StartOptions::skip_missing`]), creates each strategy once so that a bad
//! configuration stops the tournament before it starts, refuses to mix results of plugins that
//! changed since the tournament started, records itself in `manifest.json`, and plays the pending
//! matches on a thread pool, appending each to the [`Store`] as it finishes. What happens is told
//! to a [`Progress`], which can also stop the session after any match; the directory then stays
//! resumable. Writing the report is left to the caller.

use std::{
    collections::BTreeSet,
    fmt,
    path::{Path, PathBuf},
    time::{Duration, Instant},
};

use arena_host::game::{Entrant, GameError};
use arena_host::plugin::{PluginError, PluginHost};
use arena_results::{MatchRow, Outcome, Shard, files};
use arena_world::{ScenarioError, World};
use plugins_sdk::{MatchInfo, Side};

use crate::{
    ConfigError, ScheduledMatch, Tournament, config, identity, isolation, manifest,
    runner::{self, PoolError},
    schedule,
    store::{DirLock, Store, StoreError},
};

/// Where a new tournament goes when no output directory is given: `runs/<name>`.
pub const DEFAULT_RUNS_DIR: &str = "runs";

/// Why a session could not start, or stopped early. Each message says what to do about it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// The configuration file cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The directory to resume holds no usable tournament configuration.
    #[error("{} is not a tournament directory to resume", dir.display())]
    NotATournament {
        /// The directory.
        dir: PathBuf,
        /// Why its configuration cannot be used.
        #[source]
        source: ConfigError,
    },
    /// A result file or the manifest cannot be used; among them, a new tournament into a
    /// directory that already holds results ([`StoreError::Exists`]).
    #[error(transparent)]
    Store(#[from] StoreError),
    /// An entrant's plugin is there but cannot be loaded.
    #[error("entrant `{entrant}` (plugin `{plugin}`)")]
    Plugin {
        /// The entrant's name.
        entrant: String,
        /// Its `plugin` entry.
        plugin: String,
        /// Why it cannot be loaded.
        #[source]
        source: Box<PluginError>,
    },
    /// Some entrants' plugins are not installed, and they were not to be left out.
    #[error(
        "{missing}\n  hint: build or install them, or rerun with --skip-missing to play the other {} entrant(s)",
        missing.playable()
    )]
    Missing {
        /// The entrants without a plugin.
        missing: MissingPlugins,
    },
    /// Some entrants of the tournament to resume have no plugin installed.
    #[error(
        "cannot resume {}: {missing}\n  hint: install the plugins it was started with",
        dir.display()
    )]
    MissingOnResume {
        /// The directory.
        dir: PathBuf,
        /// The entrants without a plugin.
        missing: MissingPlugins,
    },
    /// Leaving out the entrants without a plugin leaves a tournament that cannot be played.
    #[error("after leaving out the missing entrants")]
    NothingLeft {
        /// What is wrong with what is left.
        #[source]
        source: ConfigError,
    },
    /// The first instance, on which every strategy is tried before play, cannot be generated.
    #[error("generating the first instance")]
    FirstInstance {
        /// Why.
        #[source]
        source: ScenarioError,
    },
    /// An entrant's plugin refused its configuration before play.
    #[error(
        "entrant `{entrant}` (plugin `{plugin}`) refused its configuration: {message}\n  hint: fix `config` of this entrant in the tournament file"
    )]
    Refused {
        /// The entrant's name.
        entrant: String,
        /// Its `plugin` entry.
        plugin: String,
        /// The plugin's message.
        message: String,
    },
    /// The configuration, a library or the arena changed since the tournament started.
    #[error(
        "cannot resume {}: it is not the tournament that was started there\n{}\n  hint: results of different configurations, libraries or arenas must not be mixed; restore what changed, leave a changed entrant out with --exclude, or start a new tournament in another directory",
        dir.display(),
        identity::describe(differences)
    )]
    Changed {
        /// The directory.
        dir: PathBuf,
        /// What changed.
        differences: Vec<identity::Difference>,
    },
    /// Nothing was recorded in the directory before it was interrupted, and what it needs to
    /// resume is not there.
    #[error(
        "cannot resume {}: the run was interrupted before it recorded anything ({} is missing)\n  hint: start it again: arena tournament CONFIG --out {}",
        dir.display(),
        missing,
        dir.display()
    )]
    NothingRecorded {
        /// The directory.
        dir: PathBuf,
        /// The file that is missing.
        missing: String,
    },
    /// `--exclude` names no entrant of the tournament.
    #[error(
        "--exclude {name}: not an entrant of the tournament in {}; its entrants are: {}",
        dir.display(),
        entrants.join(", ")
    )]
    NoSuchEntrant {
        /// The directory.
        dir: PathBuf,
        /// The name given.
        name: String,
        /// The tournament's entrants.
        entrants: Vec<String>,
    },
    /// `--shard K/N` with K ≥ N or N = 0.
    #[error("--shard {shard}: the index must be below the count (0 ..= {})", shard.count.saturating_sub(1))]
    BadShard {
        /// What was asked.
        shard: Shard,
    },
    /// A match could not be played at all (not a strategy fault, which is a forfeit).
    #[error("match {id} could not be played")]
    Match {
        /// Its key.
        id: String,
        /// Why.
        #[source]
        source: GameError,
    },
    /// The worker threads could not be started.
    #[error(transparent)]
    Pool(#[from] PoolError),
}

/// An entrant whose plugin is not installed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingPlugin {
    /// The entrant's name.
    pub entrant: String,
    /// Its `plugin` entry.
    pub plugin: String,
    /// The file that was looked for.
    pub file: String,
}

/// The entrants of a tournament whose plugin is not installed, and where they were looked for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingPlugins {
    /// The entrants without a plugin, in configuration order.
    pub missing: Vec<MissingPlugin>,
    /// Entrants of the tournament, with or without a plugin.
    pub entrants: usize,
    /// The plugin search path.
    pub searched: Vec<PathBuf>,
}

impl MissingPlugins {
    /// Entrants that have a plugin.
    pub fn playable(&self) -> usize {
        self.entrants - self.missing.len()
    }

    /// The names of the entrants without a plugin.
    pub fn names(&self) -> Vec<String> {
        self.missing.iter().map(|m| m.entrant.clone()).collect()
    }
}

impl fmt::Display for MissingPlugins {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} of {} entrants have no plugin installed:",
            self.missing.len(),
            self.entrants
        )?;
        for m in &self.missing {
            writeln!(
                f,
                "  - `{}` needs plugin `{}` ({})",
                m.entrant, m.plugin, m.file
            )?;
        }
        if self.searched.is_empty() {
            write!(f, "  searched: (empty search path)")
        } else {
            let dirs: Vec<String> = self
                .searched
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            write!(f, "  searched: {}", dirs.join(", "))
        }
    }
}

/// Something a session tells its caller without stopping.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Notice {
    /// Entrants without a plugin are left out ([`StartOptions::skip_missing`]).
    Skipped(MissingPlugins),
    /// The result files of the resumed directory were repaired (see [`crate::store`]).
    Repaired {
        /// The directory.
        dir: PathBuf,
        /// Bytes of a torn last line cut off.
        torn_bytes: usize,
        /// Unreadable or repeated rows dropped.
        dropped_rows: usize,
        /// Fault records of unfinished matches dropped.
        dropped_faults: usize,
    },
}

impl fmt::Display for Notice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Notice::Skipped(missing) => {
                write!(f, "{missing}\n  --skip-missing: playing without them")
            }
            Notice::Repaired {
                dir,
                torn_bytes,
                dropped_rows,
                dropped_faults,
            } => write!(
                f,
                "repaired {}: cut a torn line of {torn_bytes} bytes, dropped {dropped_rows} row(s) and {dropped_faults} fault record(s) of unfinished matches",
                dir.display()
            ),
        }
    }
}

/// Wins, draws and losses per entrant (per candidate in a gauntlet) so far.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tally {
    names: Vec<String>,
    counts: Vec<[u32; 3]>,
    gauntlet: bool,
}

impl Tally {
    /// An empty tally of a tournament's entrants (its candidates in a gauntlet).
    pub fn new(t: &Tournament) -> Tally {
        let gauntlet = t.config.format == config::Format::Gauntlet;
        let names: Vec<String> = if gauntlet {
            t.config.candidates.clone()
        } else {
            t.entrant_names().iter().map(|s| (*s).to_owned()).collect()
        };
        Tally {
            counts: vec![[0; 3]; names.len()],
            names,
            gauntlet,
        }
    }

    /// Counts a match.
    pub fn add(&mut self, r: &MatchRow) {
        let mut bump = |name: &str, o: Outcome| {
            if let Some(i) = self.names.iter().position(|n| n == name) {
                self.counts[i][o as usize] += 1;
            }
        };
        bump(&r.entrant_a, r.outcome_a());
        if !self.gauntlet && r.entrant_a != r.entrant_b {
            bump(&r.entrant_b, r.outcome_b());
        }
    }

    /// Each entrant's name with its wins, draws and losses.
    pub fn entries(&self) -> impl Iterator<Item = (&str, [u32; 3])> + '_ {
        self.names
            .iter()
            .map(String::as_str)
            .zip(self.counts.iter().copied())
    }
}

/// One line: `W/D/L  rush 3/1/0 · idle 0/1/3`.
impl fmt::Display for Tally {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .entries()
            .map(|(n, [w, d, l])| format!("{n} {w}/{d}/{l}"))
            .collect();
        write!(f, "W/D/L  {}", parts.join(" · "))
    }
}

/// What a session is about to play, told to [`Progress::started`].
#[derive(Debug)]
pub struct Plan<'a> {
    /// Tournament name.
    pub name: &'a str,
    /// Its directory.
    pub dir: &'a Path,
    /// Matches of the whole tournament.
    pub matches_total: usize,
    /// Matches recorded by earlier sessions.
    pub done: usize,
    /// Matches this session is to play.
    pub to_play: usize,
    /// Worker threads.
    pub jobs: usize,
    /// The tally of the matches already recorded.
    pub tally: &'a Tally,
    /// The slice of the schedule this directory plays (`None`: all of it).
    pub shard: Option<Shard>,
    /// Entrants left out with `--exclude`, and how many of the pending matches that leaves out.
    pub excluded: (&'a [String], usize),
    /// The estimated wall time of the matches to play, when asked for ([`StartOptions::estimate`]).
    pub estimate: Option<Estimate>,
}

/// How long the matches to play are expected to take, from one sample match per scale played
/// before the session starts (and not recorded).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Seconds of one match at each scale, as sampled on one thread.
    pub per_scale_s: Vec<(u32, f64)>,
    /// Expected wall time of the pending matches on the session's threads (assuming they
    /// scale linearly, which `arena bench` measures).
    pub wall: Duration,
}

/// Whether a session goes on after a match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Play on.
    Continue,
    /// Stop after this match; the tournament stays resumable.
    Stop,
}

/// Told what a session does, on the thread that called [`start`] or [`resume`]. Every method
/// does nothing by default; `()` is a progress that wants to hear nothing.
pub trait Progress {
    /// Something worth telling the user, before play begins.
    fn notice(&mut self, notice: &Notice) {
        let _ = notice;
    }

    /// Play begins.
    fn started(&mut self, plan: &Plan<'_>) {
        let _ = plan;
    }

    /// A match was recorded; `tally` includes it. [`Flow::Stop`] ends the session after it
    /// (matches still being played are dropped, and played again on resume).
    fn recorded(&mut self, row: &MatchRow, tally: &Tally) -> Flow {
        let _ = (row, tally);
        Flow::Continue
    }
}

impl Progress for () {}

/// How to start a tournament.
#[derive(Clone, Debug, Default)]
pub struct StartOptions {
    /// Worker threads (0 counts as 1). Results do not depend on it.
    pub jobs: usize,
    /// Leave out entrants whose plugin is not installed and play the rest, rather than refuse.
    pub skip_missing: bool,
    /// Play only this slice of the schedule ([`schedule::slice`]); `arena merge` joins the
    /// shards' directories.
    pub shard: Option<Shard>,
    /// Estimate the wall time before play ([`Plan::estimate`]).
    pub estimate: bool,
}

/// How to resume a tournament.
#[derive(Clone, Debug, Default)]
pub struct ResumeOptions {
    /// Worker threads (0 counts as 1).
    pub jobs: usize,
    /// Entrants (display names) whose pending matches are not played; their plugins need not be
    /// installed nor unchanged. The summary says what was left out.
    pub exclude: Vec<String>,
    /// Estimate the wall time before play ([`Plan::estimate`]).
    pub estimate: bool,
}

/// What a session did.
#[derive(Clone, Debug)]
pub struct SessionSummary {
    /// Tournament name.
    pub name: String,
    /// Its directory.
    pub dir: PathBuf,
    /// Matches of the whole tournament.
    pub matches_total: usize,
    /// Matches recorded by earlier sessions.
    pub done_before: usize,
    /// Matches this session played and recorded.
    pub played: usize,
    /// Wall-clock time of play.
    pub elapsed: Duration,
    /// Wins, draws and losses over every recorded match.
    pub tally: Tally,
    /// Entrants left out with `--exclude`.
    pub excluded: Vec<String>,
    /// Matches of the directory not recorded because they involve an excluded entrant.
    pub left_out: usize,
    /// The slice of the schedule the directory plays.
    pub shard: Option<Shard>,
}

impl SessionSummary {
    /// Matches recorded in the directory now.
    pub fn recorded(&self) -> usize {
        self.done_before + self.played
    }

    /// Whether every match of the tournament is recorded (false after [`Flow::Stop`]).
    pub fn complete(&self) -> bool {
        self.recorded() >= self.matches_total
    }

    /// Matches played per second of wall-clock time (0 when no time passed).
    pub fn matches_per_sec(&self) -> f64 {
        let secs = self.elapsed.as_secs_f64();
        if secs > 0.0 {
            self.played as f64 / secs
        } else {
            0.0
        }
    }

    /// The directory's `matches.csv`.
    pub fn matches_file(&self) -> PathBuf {
        self.dir.join(files::MATCHES)
    }
}

/// Starts the tournament of the configuration file `config` in `out` (default
/// `runs/<name>`, see [`DEFAULT_RUNS_DIR`]) and plays it (or its shard,
/// [`StartOptions::shard`]). Nothing is written before every entrant's plugin is loaded and has
/// accepted its configuration. The directory is locked ([`DirLock`]) for the session; its
/// manifest with the tournament's identity is written before its first row. A directory that
/// already holds rows is refused ([`StoreError::Exists`]); one killed before its first row is
/// started again.
pub fn start(
    config: &Path,
    out: Option<&Path>,
    options: &StartOptions,
    host: &PluginHost,
    progress: &mut dyn Progress,
) -> Result<SessionSummary, SessionError> {
    if let Some(shard) = options.shard
        && shard.index >= shard.count
    {
        return Err(SessionError::BadShard { shard });
    }
    let mut t = config::load(config)?;
    let dir = out.map_or_else(|| Path::new(DEFAULT_RUNS_DIR).join(&t.name), Path::to_owned);
    let (loaded, missing) = load_entrants(host, &t, &t, &dir)?;
    let mut skipped = Vec::new();
    if !missing.missing.is_empty() {
        if !options.skip_missing {
            return Err(SessionError::Missing { missing });
        }
        skipped = missing.names();
        progress.notice(&Notice::Skipped(missing));
        t = t
            .without(&skipped)
            .map_err(|source| SessionError::NothingLeft { source })?;
    }
    let entrants: Vec<Entrant> = loaded.into_iter().flatten().collect();
    preflight(&t, &entrants)?;
    std::fs::create_dir_all(&dir).map_err(|source| StoreError::Io {
        path: dir.clone(),
        source,
    })?;
    let lock = DirLock::acquire(&dir)?;
    if crate::store::holds_rows(&dir) {
        return Err(StoreError::Exists {
            path: dir.join(files::MATCHES),
            dir: dir.display().to_string(),
        }
        .into());
    }
    let text = t.to_toml();
    let infos = manifest::entrant_infos(&t, &entrants);
    let id = identity::of(&text, &infos);
    let scope = schedule::slice(&schedule::schedule(&t), options.shard);
    let mf = manifest::new_manifest(&t, infos, id, options.shard, skipped, scope.len());
    // The manifest (with the identity) first, then the configuration, then the rows: a run
    // killed in between leaves no row, so it can be started again, and resumed once both
    // files are there.
    manifest::write(&dir, &mf)?;
    let config_path = dir.join(files::CONFIG);
    crate::store::replace(&config_path, text.as_bytes())?;
    let store = Store::create(&dir)?;
    play(
        Session {
            t,
            dir,
            entrants,
            store,
            mf,
            recovered: Vec::new(),
            scope,
            excluded: Vec::new(),
            left_out: 0,
            _lock: lock,
        },
        options.jobs,
        options.estimate,
        progress,
    )
}

/// Resumes the interrupted tournament in `dir` (its configuration is read from there) on `jobs`
/// threads (0 counts as 1) and plays the matches it has not recorded; a finished tournament
/// plays nothing. See [`resume_with`].
pub fn resume(
    dir: &Path,
    jobs: usize,
    host: &PluginHost,
    progress: &mut dyn Progress,
) -> Result<SessionSummary, SessionError> {
    let options = ResumeOptions {
        jobs,
        ..ResumeOptions::default()
    };
    resume_with(dir, &options, host, progress)
}

/// Resumes the interrupted tournament (or shard) in `dir` and plays the matches it has not
/// recorded. Refused while another process holds the directory's lock, when a plugin is
/// missing, when `tournament.toml`, an entrant's library (SHA-256), plugin version or
/// configuration, or the arena's version differ from those the tournament started with (the
/// message names each), and when `matches.csv` holds rows of another tournament. Entrants in
/// [`ResumeOptions::exclude`] are neither loaded nor checked, and their pending matches are
/// left out.
pub fn resume_with(
    dir: &Path,
    options: &ResumeOptions,
    host: &PluginHost,
    progress: &mut dyn Progress,
) -> Result<SessionSummary, SessionError> {
    if !dir.is_dir() {
        return Err(SessionError::NotATournament {
            dir: dir.to_owned(),
            source: ConfigError::Read {
                path: dir.display().to_string(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such directory"),
            },
        });
    }
    let lock = DirLock::acquire(dir)?;
    let config_path = dir.join(files::CONFIG);
    let nothing_recorded = |missing: &str| SessionError::NothingRecorded {
        dir: dir.to_owned(),
        missing: missing.to_owned(),
    };
    let have_rows = crate::store::holds_rows(dir);
    if !dir.join(files::MANIFEST).is_file() && !have_rows {
        return Err(nothing_recorded(files::MANIFEST));
    }
    if !config_path.is_file() && !have_rows {
        return Err(nothing_recorded(files::CONFIG));
    }
    let text =
        std::fs::read_to_string(&config_path).map_err(|source| SessionError::NotATournament {
            dir: dir.to_owned(),
            source: ConfigError::Read {
                path: config_path.display().to_string(),
                source,
            },
        })?;
    let t = config::load(&config_path).map_err(|source| SessionError::NotATournament {
        dir: dir.to_owned(),
        source,
    })?;
    let mut mf = manifest::read(dir)?;
    let names: Vec<String> = t.entrant_names().iter().map(|s| (*s).to_owned()).collect();
    let mut excluded = mf.excluded.clone();
    for name in &options.exclude {
        if !names.contains(name) {
            return Err(SessionError::NoSuchEntrant {
                dir: dir.to_owned(),
                name: name.clone(),
                entrants: names,
            });
        }
        if !excluded.contains(name) {
            excluded.push(name.clone());
        }
    }
    // Only this session's exclusions spare an entrant the checks; earlier ones are recorded.
    let play_t = if options.exclude.is_empty() {
        t.clone()
    } else {
        t.without(&options.exclude)
            .map_err(|source| SessionError::NothingLeft { source })?
    };
    let (loaded, missing) = load_entrants(host, &play_t, &t, dir)?;
    if !missing.missing.is_empty() {
        return Err(SessionError::MissingOnResume {
            dir: dir.to_owned(),
            missing,
        });
    }
    let entrants: Vec<Entrant> = loaded.into_iter().flatten().collect();
    let now_infos = manifest::entrant_infos(&play_t, &entrants);
    let now_id = identity::of(&text, &now_infos);
    let differences = identity::compare(
        (&mf.identity, &mf.entrants),
        (&now_id, &now_infos),
        &options.exclude,
    );
    if !differences.is_empty() {
        return Err(SessionError::Changed {
            dir: dir.to_owned(),
            differences,
        });
    }
    let full = schedule::slice(&schedule::schedule(&t), mf.shard);
    let ids: BTreeSet<&str> = full.iter().map(|m| m.id.as_str()).collect();
    let (store, rec) = Store::resume(dir, &mf.identity.tournament_id, &ids)?;
    if rec.torn_bytes > 0 || rec.dropped_rows > 0 || rec.dropped_faults > 0 {
        progress.notice(&Notice::Repaired {
            dir: dir.to_owned(),
            torn_bytes: rec.torn_bytes,
            dropped_rows: rec.dropped_rows,
            dropped_faults: rec.dropped_faults,
        });
    }
    // The matches to hold: the directory's slice, less those of excluded entrants.
    let playable: BTreeSet<String> = schedule::schedule(&play_t)
        .into_iter()
        .map(|m| m.id)
        .collect();
    let scope: Vec<ScheduledMatch> = schedule::schedule(&play_t)
        .into_iter()
        .filter(|m| ids.contains(m.id.as_str()))
        .collect();
    let done: BTreeSet<&str> = rec.rows.iter().map(|r| r.match_id.as_str()).collect();
    let left_out = full
        .iter()
        .filter(|m| !playable.contains(&m.id) && !done.contains(m.id.as_str()))
        .count();
    mf.excluded = excluded.clone();
    mf.matches_total = full.len();
    play(
        Session {
            t: play_t,
            dir: dir.to_owned(),
            entrants,
            store,
            mf,
            recovered: rec.rows,
            scope,
            excluded,
            left_out,
            _lock: lock,
        },
        options.jobs,
        options.estimate,
        progress,
    )
}

/// A tournament ready to play: loaded, checked, its files open.
struct Session {
    /// The tournament as played (without entrants excluded on resume).
    t: Tournament,
    dir: PathBuf,
    entrants: Vec<Entrant>,
    store: Store,
    mf: arena_results::Manifest,
    recovered: Vec<MatchRow>,
    /// The matches of `t` this directory holds (its shard).
    scope: Vec<ScheduledMatch>,
    excluded: Vec<String>,
    left_out: usize,
    _lock: DirLock,
}

/// Why play ended before every pending match was recorded.
enum Halt {
    Stop,
    Failed(SessionError),
}

impl From<SessionError> for Halt {
    fn from(e: SessionError) -> Halt {
        Halt::Failed(e)
    }
}

impl From<PoolError> for Halt {
    fn from(e: PoolError) -> Halt {
        Halt::Failed(e.into())
    }
}

/// Plays the pending matches of `s`, recording the session in the manifest.
fn play(
    s: Session,
    jobs: usize,
    estimate: bool,
    progress: &mut dyn Progress,
) -> Result<SessionSummary, SessionError> {
    let Session {
        t,
        dir,
        entrants,
        mut store,
        mut mf,
        recovered,
        scope,
        excluded,
        left_out,
        _lock,
    } = s;
    let jobs = jobs.max(1);
    let done: BTreeSet<&str> = recovered.iter().map(|r| r.match_id.as_str()).collect();
    let pending: Vec<_> = scope
        .iter()
        .filter(|m| !done.contains(m.id.as_str()))
        .cloned()
        .collect();
    let matches_total = mf.matches_total;
    let id = mf.identity.tournament_id.clone();
    mf.sessions.push(manifest::session(jobs));
    manifest::write(&dir, &mf)?;

    let mut tally = Tally::new(&t);
    for r in &recovered {
        tally.add(r);
    }
    let estimate = if estimate && !pending.is_empty() {
        Some(estimate_wall(&t, &entrants, &pending, jobs))
    } else {
        None
    };
    progress.started(&Plan {
        name: &t.name,
        dir: &dir,
        matches_total,
        done: done.len(),
        to_play: pending.len(),
        jobs,
        tally: &tally,
        shard: mf.shard,
        excluded: (&excluded, left_out),
        estimate,
    });

    let start = Instant::now();
    let mut played = 0usize;
    let outcome = runner::play_all::<Halt>(&t, &entrants, &pending, jobs, |m, result| {
        let r = result.map_err(|source| SessionError::Match {
            id: m.id.clone(),
            source,
        })?;
        let mut row = runner::row_of(&t, m, &r);
        row.tournament.clone_from(&id);
        store
            .append(&row, &runner::faults_of(&t, m, &r))
            .map_err(SessionError::from)?;
        tally.add(&row);
        played += 1;
        match progress.recorded(&row, &tally) {
            Flow::Continue => Ok(()),
            Flow::Stop => Err(Halt::Stop),
        }
    });
    match outcome {
        Ok(()) | Err(Halt::Stop) => {}
        Err(Halt::Failed(e)) => return Err(e),
    }
    store.sync()?;
    let elapsed = start.elapsed();
    let summary = SessionSummary {
        name: t.name.clone(),
        dir,
        matches_total,
        done_before: done.len(),
        played,
        elapsed,
        tally,
        excluded,
        left_out,
        shard: mf.shard,
    };
    if let Some(s) = mf.sessions.last_mut() {
        // A stopped session is an interrupted one: no end, as after a kill.
        if summary.complete() || summary.recorded() + left_out >= matches_total {
            s.finished = Some(manifest::now());
        }
        s.matches_played = played;
    }
    manifest::write(&summary.dir, &mf)?;
    Ok(summary)
}

/// Plays the first pending match of each scale once on this thread (not recorded) and scales
/// the times up to the pending matches on `jobs` threads.
fn estimate_wall(
    t: &Tournament,
    entrants: &[Entrant],
    pending: &[ScheduledMatch],
    jobs: usize,
) -> Estimate {
    let mut per_scale_s = Vec::new();
    let mut total = 0.0;
    for &scale in &t.config.scales {
        let at: Vec<&ScheduledMatch> = pending.iter().filter(|m| m.scale == scale).collect();
        let Some(first) = at.first() else { continue };
        let clock = Instant::now();
        let _ = runner::play_match(t, entrants, first);
        let secs = clock.elapsed().as_secs_f64();
        per_scale_s.push((scale, secs));
        total += secs * at.len() as f64;
    }
    Estimate {
        per_scale_s,
        wall: Duration::from_secs_f64(total / jobs.max(1) as f64),
    }
}

/// Loads every entrant's plugin; returns the loaded ones (`None` where missing) and the missing.
/// Workers' directories and logs are numbered by each entrant's place in `numbering` (the whole
/// configuration, when `t` leaves some out), so they stay where earlier sessions put them.
fn load_entrants(
    host: &PluginHost,
    t: &Tournament,
    numbering: &Tournament,
    dir: &Path,
) -> Result<(Vec<Option<Entrant>>, MissingPlugins), SessionError> {
    let mut loaded = Vec::new();
    let mut missing = Vec::new();
    for (i, e) in t.config.entrants.iter().enumerate() {
        let place = numbering
            .config
            .entrants
            .iter()
            .position(|f| f.name == e.name)
            .unwrap_or(i);
        let file = match isolation::source(host, &t.config.isolation, dir, place, e) {
            Ok(source) => {
                loaded.push(Some(Entrant {
                    source,
                    config: e.config_text(),
                }));
                continue;
            }
            Err(PluginError::Open { path, .. }) if !path.exists() => path.display().to_string(),
            Err(PluginError::NotFound { file, .. }) => file,
            Err(source) => {
                return Err(SessionError::Plugin {
                    entrant: e.name.clone(),
                    plugin: e.plugin.clone(),
                    source: Box::new(source),
                });
            }
        };
        missing.push(MissingPlugin {
            entrant: e.name.clone(),
            plugin: e.plugin.clone(),
            file,
        });
        loaded.push(None);
    }
    let missing = MissingPlugins {
        missing,
        entrants: loaded.len(),
        searched: host.search_path().to_vec(),
    };
    Ok((loaded, missing))
}

/// Creates each entrant's strategy once, so that a bad plugin configuration stops the
/// tournament before it starts rather than forfeiting every match.
fn preflight(t: &Tournament, entrants: &[Entrant]) -> Result<(), SessionError> {
    let scale = t.config.scales[0];
    let params = t.sweep[0].params;
    let seed = schedule::match_seed(t.instances[0], scale);
    let world =
        World::new(seed, scale, params).map_err(|source| SessionError::FirstInstance { source })?;
    let map = world.scenario.map_info(&params);
    for (c, e) in t.config.entrants.iter().zip(entrants) {
        let info = MatchInfo {
            scale,
            side: Side::Blue,
            seed,
            params,
            map: map.clone(),
            config: e.config.as_str().into(),
        };
        // A worker that crashed or was killed in `new` is no refusal: the matches record it.
        if let Err(refusal) = e.source.create(&info)
            && !arena_host::worker::is_process_fault(&refusal)
        {
            return Err(SessionError::Refused {
                entrant: c.name.clone(),
                plugin: c.plugin.clone(),
                message: refusal.to_string(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn missing(n: usize, of: usize) -> MissingPlugins {
        MissingPlugins {
            missing: (0..n)
                .map(|i| MissingPlugin {
                    entrant: format!("e{i}"),
                    plugin: format!("p{i}"),
                    file: format!("libstrategy_p{i}.so"),
                })
                .collect(),
            entrants: of,
            searched: vec![PathBuf::from("/a"), PathBuf::from("/b")],
        }
    }

    #[test]
    fn missing_plugins_are_listed_with_the_search_path() {
        let m = missing(2, 5);
        assert_eq!(
            m.to_string(),
            "2 of 5 entrants have no plugin installed:\n  - `e0` needs plugin `p0` (libstrategy_p0.so)\n  - `e1` needs plugin `p1` (libstrategy_p1.so)\n  searched: /a, /b"
        );
        assert_eq!(m.playable(), 3);
        let e = SessionError::Missing { missing: m };
        assert!(
            e.to_string()
                .ends_with("rerun with --skip-missing to play the other 3 entrant(s)"),
            "{e}"
        );
        let empty = MissingPlugins {
            searched: Vec::new(),
            ..missing(1, 2)
        };
        assert!(empty.to_string().ends_with("searched: (empty search path)"));
    }
}
