//! The subcommands of `arena`.

use std::{
    fmt,
    io::{self, Write as _},
    path::PathBuf,
    process::ExitCode,
};

use anyhow::Result;

use crate::{
    bench_cmd, check_plugin_cmd, match_cmd, merge_cmd, new_plugin_cmd, plugins_cmd, replay_cmd,
    report_cmd, results_cmd, tournament_cmd,
};
use clap::{Parser, Subcommand};

/// Swarm Arena: red-vs-blue swarm confrontation between strategy plugins.
#[derive(Parser, Debug)]
#[command(name = "arena", version, about, long_about = None)]
struct Cli {
    /// Extra directory to search for plugins first (before the executable's directory and
    /// ARENA_PLUGIN_PATH).
    #[arg(long, global = true, value_name = "DIR")]
    plugin_dir: Option<PathBuf>,

    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Play one match between two strategies and print the outcome and per-team metrics.
    Match(match_cmd::MatchArgs),
    /// List the strategy plugins found in the search path.
    Plugins,
    /// Write a replay as a self-contained HTML viewer, or snapshots of chosen steps (PNG/SVG).
    Replay(replay_cmd::ReplayArgs),
    /// Scaffold a new strategy plugin crate that builds as it is (see docs/authoring-plugins.md).
    NewPlugin(new_plugin_cmd::NewPluginArgs),
    /// Conformance run of a plugin: matches at V3, V9, V20 vs rush and idle, faults,
    /// determinism, decision time; exit code 0 when nothing failed, 1 otherwise.
    CheckPlugin(check_plugin_cmd::CheckPluginArgs),
    /// Play a tournament (every pairing × scale × instance × colour) in parallel into a
    /// directory, resumable after an interruption, and write its report.
    Tournament(tournament_cmd::TournamentArgs),
    /// Write the report (report.md, tidy CSVs, plots; with --html also report.html with replay
    /// viewers) of a tournament directory.
    Report(report_cmd::ReportArgs),
    /// Join the directories of a tournament's shards (`tournament --shard K/N`) into one that
    /// `report` reads and `tournament --resume` completes; refuses shards of different
    /// configurations, libraries or arenas, and overlapping shards.
    Merge(merge_cmd::MergeArgs),
    /// Self-benchmark of this machine (world steps/s, matches/s and decide time per strategy,
    /// thread scaling) to size a tournament for a cluster; --json for scripts.
    Bench(bench_cmd::BenchArgs),
    /// Write the paper-reproduction page (Table I beside the paper's numbers, Fig. 5, Fig. 5_0)
    /// from finished table1 / generalization / robustness runs.
    Results(results_cmd::ResultsArgs),
    /// Serve one plugin to a parent arena over stdin/stdout (started by the arena itself).
    #[command(hide = true)]
    Worker,
}

/// Parses the command line and runs the subcommand.
pub fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    let mut host = arena_host::plugin::PluginHost::default();
    if let Some(dir) = cli.plugin_dir {
        host.prepend(dir);
    }
    match cli.command {
        Command::Match(args) => match_cmd::run(&host, args),
        Command::Plugins => plugins_cmd::run(&host),
        Command::Replay(args) => replay_cmd::run(args),
        Command::NewPlugin(args) => new_plugin_cmd::run(args),
        Command::CheckPlugin(args) => check_plugin_cmd::run(&host, args),
        Command::Tournament(args) => tournament_cmd::run(&host, args),
        Command::Report(args) => report_cmd::run(&host, args),
        Command::Results(args) => results_cmd::run(args),
        Command::Worker => crate::worker_cmd::serve(),
        Command::Merge(args) => merge_cmd::run(args),
        Command::Bench(args) => bench_cmd::run(&host, args),
    }
}

/// Standard output was closed by its reader (`arena match … | head`): the command stops printing
/// and `arena` exits quietly with success, as other Unix tools do.
#[derive(Debug)]
pub struct StdoutClosed;

impl fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Whether `err` is (or was caused by) [`StdoutClosed`].
pub fn is_stdout_closed(err: &anyhow::Error) -> bool {
    err.chain().any(|e| e.is::<StdoutClosed>())
}

/// `Ok` where `printed` failed only because stdout's reader has gone: for commands whose result
/// is more than what they print (a tournament's files, check-plugin's exit code).
pub fn unless_stdout_closed(printed: Result<()>) -> Result<()> {
    match printed {
        Err(e) if is_stdout_closed(&e) => Ok(()),
        r => r,
    }
}

/// Writes to standard output and flushes; a closed pipe is [`StdoutClosed`] rather than the
/// panic of `println!`.
pub fn write_out(args: fmt::Arguments<'_>) -> Result<()> {
    let mut out = io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            io::ErrorKind::BrokenPipe => anyhow::Error::new(StdoutClosed),
            _ => anyhow::Error::new(e).context("cannot write to standard output"),
        })
}

/// `println!` that returns a `Result` (see [`write_out`]) instead of panicking on a closed pipe.
macro_rules! outln {
    () => {
        $crate::commands::write_out(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::commands::write_out(format_args!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use outln;
