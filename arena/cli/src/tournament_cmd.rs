//! `arena tournament`: plays a tournament configuration (or one shard of it, or resumes an
//! interrupted one) into a directory with a progress bar, and writes the report (report.md and
//! report.html) at the end. Before play it prints the match count and an estimated wall time,
//! and a tournament of more than [`CONFIRM_ABOVE`] matches needs `--yes`. The session itself
//! (loading plugins, checks, playing, recording) is [`arena_tournament::session`]'s.

use std::{path::PathBuf, process::ExitCode, time::Duration};

use anyhow::{Context, Result};
use arena_host::plugin::PluginHost;
use arena_results::{MatchRow, Shard};
use arena_tournament::session::{
    self, Flow, Notice, Plan, Progress, ResumeOptions, StartOptions, Tally,
};

/// A tournament with more matches to play than this starts only with `--yes` (an hour or more
/// of a 2-core machine for the cheapest strategies; see docs/cluster.md to cut it into shards).
pub const CONFIRM_ABOVE: usize = 100_000;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::commands::{outln, unless_stdout_closed};

#[derive(Args, Debug)]
pub struct TournamentArgs {
    /// Tournament configuration (TOML; see docs/tournaments.md). Not used with --resume.
    #[arg(value_name = "CONFIG", required_unless_present = "resume")]
    config: Option<PathBuf>,
    /// Worker threads (default: the number of CPUs). Results do not depend on it.
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Output directory (default: `runs/<name>`). It must not hold results yet.
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Finish an interrupted tournament in DIR (its configuration is read from DIR).
    #[arg(long, value_name = "DIR", conflicts_with = "config")]
    resume: Option<PathBuf>,
    /// Leave out entrants whose plugin is not installed and play the rest.
    #[arg(long)]
    skip_missing: bool,
    /// Play only shard K of N (0-based, e.g. `--shard 2/8`): a fixed slice of the schedule,
    /// balanced by expected cost. Join the shards' directories with `arena merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard, conflicts_with = "resume")]
    shard: Option<Shard>,
    /// With --resume: do not play the pending matches of this entrant (repeatable); its plugin
    /// need not be installed. The summary says what was left out.
    #[arg(long, value_name = "ENTRANT", requires = "resume")]
    exclude: Vec<String>,
    /// Start even a tournament of more than 100 000 matches to play.
    #[arg(long, short = 'y')]
    yes: bool,
    /// Do not write the report at the end (`arena report DIR` writes it later); implies --no-html.
    #[arg(long)]
    no_report: bool,
    /// Write report.md but not report.html (which re-plays a few matches for its viewers).
    #[arg(long)]
    no_html: bool,
    /// At most this many replay viewers in report.html (0: none).
    #[arg(long, value_name = "N", default_value_t = reports::highlights::DEFAULT_MAX_REPLAYS)]
    max_replays: usize,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    isolation: crate::worker_cmd::IsolationArgs,
}

/// `K/N` with K < N.
fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}`: write the shard as K/N, e.g. 0/4"))?;
    let index: u32 = k
        .trim()
        .parse()
        .map_err(|_| format!("`{k}`: the shard index K must be a number"))?;
    let count: u32 = n
        .trim()
        .parse()
        .map_err(|_| format!("`{n}`: the shard count N must be a number"))?;
    if count == 0 || index >= count {
        return Err(format!(
            "`{s}`: K must be in 0 ..= N-1 (Slurm's SLURM_ARRAY_TASK_ID and Kubernetes' JOB_COMPLETION_INDEX count from 0)"
        ));
    }
    Ok(Shard { index, count })
}

/// A duration as `2 h 05 min`, `3 min 20 s` or `4.2 s`.
pub fn human(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

/// The session's progress on stderr: a line saying what is to be played, then a bar with the
/// live W/D/L tally (hidden with `--quiet`).
struct Bar {
    quiet: bool,
    bar: Option<ProgressBar>,
}

impl Progress for Bar {
    fn notice(&mut self, notice: &Notice) {
        eprintln!("{notice}");
    }

    fn started(&mut self, plan: &Plan<'_>) {
        if !self.quiet {
            let shard = plan
                .shard
                .map(|s| format!(" (shard {s})"))
                .unwrap_or_default();
            eprintln!(
                "{}{shard}: {} matches ({} done, {} to play) on {} thread(s) → {}",
                plan.name,
                plan.matches_total,
                plan.done,
                plan.to_play,
                plan.jobs,
                plan.dir.display()
            );
            let (excluded, left_out) = plan.excluded;
            if !excluded.is_empty() {
                eprintln!(
                    "left out with --exclude: {} ({left_out} pending match(es) not played)",
                    excluded.join(", ")
                );
            }
            if let Some(e) = &plan.estimate {
                let per: Vec<String> = e
                    .per_scale_s
                    .iter()
                    .map(|(v, s)| format!("V{v} {s:.3} s"))
                    .collect();
                eprintln!(
                    "estimated wall time: {} on {} thread(s) (one sample match per scale: {})",
                    human(e.wall),
                    plan.jobs,
                    per.join(", ")
                );
            }
        }
        let pb = if self.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::with_draw_target(
                Some(plan.matches_total as u64),
                ProgressDrawTarget::stderr(),
            )
        };
        pb.set_style(
            ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {wide_bar:.cyan/blue} {pos}/{len} ({per_sec}, ETA {eta})\n{msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        pb.set_prefix(plan.name.to_owned());
        pb.set_position(plan.done as u64);
        pb.reset_eta();
        pb.set_message(plan.tally.to_string());
        self.bar = Some(pb);
    }

    fn recorded(&mut self, _row: &MatchRow, tally: &Tally) -> Flow {
        if let Some(pb) = &self.bar {
            pb.inc(1);
            pb.set_message(tally.to_string());
        }
        Flow::Continue
    }
}

pub fn run(host: &PluginHost, args: TournamentArgs) -> Result<ExitCode> {
    let host = &crate::worker_cmd::host(host, &args.isolation)?;
    let jobs = args
        .jobs
        .map(|j| j as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut bar = Bar {
        quiet: args.quiet,
        bar: None,
    };
    let played = match (&args.resume, &args.config) {
        (Some(dir), _) => {
            let options = ResumeOptions {
                jobs,
                exclude: args.exclude.clone(),
                estimate: !args.quiet,
            };
            session::resume_with(dir, &options, host, &mut bar)
        }
        (None, Some(config)) => {
            confirm_size(config, args.shard, args.yes)?;
            let options = StartOptions {
                jobs,
                skip_missing: args.skip_missing,
                shard: args.shard,
                estimate: !args.quiet,
            };
            session::start(config, args.out.as_deref(), &options, host, &mut bar)
        }
        // clap requires CONFIG unless --resume is given.
        (None, None) => anyhow::bail!("a CONFIG file is needed"),
    };
    if let Some(pb) = &bar.bar {
        pb.finish_and_clear();
    }
    let s = played?;

    // The summary is printed for whoever reads stdout; the report is written even if nobody
    // reads it any more (`arena tournament … | head -1`).
    let shard = s.shard.map(|k| format!(" (shard {k})")).unwrap_or_default();
    unless_stdout_closed(outln!(
        "{}{shard}: played {} matches in {:.1} s ({:.1} matches/s); {} of {} in {}\n{}",
        s.name,
        s.played,
        s.elapsed.as_secs_f64(),
        s.matches_per_sec(),
        s.recorded(),
        s.matches_total,
        s.matches_file().display(),
        s.tally
    ))?;
    if !s.excluded.is_empty() {
        unless_stdout_closed(outln!(
            "left out with --exclude: {}; {} match(es) of the directory not played",
            s.excluded.join(", "),
            s.left_out
        ))?;
    }
    if !args.no_report {
        let summary = reports::write_report(&s.dir)?;
        unless_stdout_closed(outln!("report: {}", summary.report.display()))?;
        if !args.no_html {
            let (path, n) = super::report_cmd::write_html(
                host,
                &s.dir,
                &reports::ReportOptions::default(),
                args.max_replays,
            )?;
            unless_stdout_closed(outln!(
                "html report with {n} replay viewer(s): {}",
                path.display()
            ))?;
        }
    }
    // Exit at once: a strategy thread abandoned by the watchdog must not keep the process alive.
    std::process::exit(0)
}

/// Refuses, without `--yes`, a tournament (or shard) of more than [`CONFIRM_ABOVE`] matches.
fn confirm_size(config: &std::path::Path, shard: Option<Shard>, yes: bool) -> Result<()> {
    if yes {
        return Ok(());
    }
    let t = arena_tournament::config::load(config)
        .with_context(|| format!("reading {}", config.display()))?;
    let all = arena_tournament::schedule(&t);
    let n = match shard {
        Some(s) => arena_tournament::schedule::slice(&all, Some(s)).len(),
        None => all.len(),
    };
    if n > CONFIRM_ABOVE {
        anyhow::bail!(
            "{}: {n} matches to play{} (more than {CONFIRM_ABOVE})\n  hint: rerun with --yes to start it, or cut it into shards for a cluster (--shard K/N, see docs/cluster.md); `arena bench` measures this machine's speed",
            t.name,
            shard.map(|s| format!(" in shard {s}")).unwrap_or_default()
        );
    }
    Ok(())
}
