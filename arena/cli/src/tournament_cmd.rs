//! `arena tournament`: plays a tournament configuration (or resumes an interrupted one) into a
//! directory with a progress bar, and writes the report (report.md and report.html) at the end.
//! The session itself (loading plugins, checks, playing, recording) is
//! [`arena_tournament::session`]'s.

use std::{path::PathBuf, process::ExitCode};

use anyhow::Result;
use arena_host::plugin::PluginHost;
use arena_results::MatchRow;
use arena_tournament::session::{self, Flow, Notice, Plan, Progress, StartOptions, Tally};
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
            eprintln!(
                "{}: {} matches ({} done, {} to play) on {} thread(s) → {}",
                plan.name,
                plan.matches_total,
                plan.done,
                plan.to_play,
                plan.jobs,
                plan.dir.display()
            );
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
        (Some(dir), _) => session::resume(dir, jobs, host, &mut bar),
        (None, Some(config)) => {
            let options = StartOptions {
                jobs,
                skip_missing: args.skip_missing,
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
    unless_stdout_closed(outln!(
        "{}: played {} matches in {:.1} s ({:.1} matches/s); {} of {} in {}\n{}",
        s.name,
        s.played,
        s.elapsed.as_secs_f64(),
        s.matches_per_sec(),
        s.recorded(),
        s.matches_total,
        s.matches_file().display(),
        s.tally
    ))?;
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
