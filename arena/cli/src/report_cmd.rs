//! `arena report DIR`: writes the report of a tournament directory (also done at the end of
//! `arena tournament`), optionally with other SPRT hypotheses, and with `--html` the
//! self-contained `report.html` with replay viewers of chosen matches.

use crate::commands::outln;
use std::{path::PathBuf, process::ExitCode};

use anyhow::{Result, bail};
use arena_host::plugin::PluginHost;
use arena_tournament::rerun;
use clap::Args;
use reports::{
    ReportOptions, ReportSummary,
    highlights::{self, DEFAULT_MAX_REPLAYS},
    html::ReplaySection,
    sprt::SprtSpec,
};

/// Height of an embedded replay viewer, px (docs/viewer.md: the viewer needs about 780 px).
pub const VIEWER_HEIGHT_PX: u32 = 800;

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A directory written by `arena tournament`.
    #[arg(value_name = "DIR")]
    dir: PathBuf,
    /// SPRT null hypothesis: A is this many Elo points better than B.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    sprt_elo0: f64,
    /// SPRT alternative: A is this many Elo points better than B (more than --sprt-elo0).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    sprt_elo1: f64,
    /// SPRT false-positive rate α.
    #[arg(long, default_value_t = 0.05)]
    sprt_alpha: f64,
    /// SPRT false-negative rate β.
    #[arg(long, default_value_t = 0.05)]
    sprt_beta: f64,
    /// Also write DIR/report.html: tables, plots and replay viewers of chosen matches (the
    /// closest, the longest, every fault), re-played into DIR/replays/. Self-contained.
    #[arg(long)]
    html: bool,
    /// At most this many replays in report.html (0: none).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_REPLAYS, requires = "html")]
    max_replays: usize,
    #[command(flatten)]
    isolation: crate::worker_cmd::IsolationArgs,
}

/// Writes `report.html` of a directory whose report (plots) was just written: re-plays the
/// chosen matches and embeds their viewers. Returns the page's path and the viewers embedded.
pub fn write_html(
    host: &PluginHost,
    dir: &std::path::Path,
    opts: &ReportOptions,
    max_replays: usize,
) -> Result<(PathBuf, usize)> {
    // Without replays the page is still worth writing: say why in it and on stderr.
    let section = match rerun::replay_highlights(dir, host, max_replays) {
        Ok(reruns) => embed(reruns),
        Err(e) => {
            let why = format!("no replays in report.html: {e}");
            eprintln!("warning: {why}");
            ReplaySection {
                embeds: Vec::new(),
                notes: vec![why],
            }
        }
    };
    for e in &section.embeds {
        for w in &e.warnings {
            eprintln!("warning: {}: {w}", e.match_id);
        }
    }
    let path = reports::html::write_html(dir, opts, &section)?;
    Ok((path, section.embeds.len()))
}

/// The report's replay section: each re-played match's viewer (made by the viewer crate) with
/// the reports' prose around it.
fn embed(reruns: rerun::Reruns) -> ReplaySection {
    let mut section = ReplaySection {
        embeds: Vec::new(),
        notes: reruns.notes,
    };
    for r in reruns.matches {
        let id = &r.highlight.row.match_id;
        let title = highlights::viewer_title(&r.highlight.row);
        match arena_viewer::viewer_fragment(&r.replay, &title, VIEWER_HEIGHT_PX) {
            Ok(fragment) => section.embeds.push(highlights::embed(
                &r.highlight,
                &r.key,
                &r.faults,
                r.replay_file,
                r.warnings,
                fragment,
            )),
            Err(e) => section.notes.push(format!(
                "The replay of match {id} could not be encoded: {e}"
            )),
        }
    }
    section
}

fn print_summary(s: &ReportSummary) -> Result<()> {
    outln!(
        "report of {} of {} matches: {} ({} tables, {} plots)",
        s.matches,
        s.matches_total,
        s.report.display(),
        s.tables.len(),
        s.plots.len()
    )?;
    Ok(())
}

pub fn run(host: &PluginHost, args: ReportArgs) -> Result<ExitCode> {
    if args.sprt_elo1 <= args.sprt_elo0 {
        bail!(
            "--sprt-elo1 ({}) must be greater than --sprt-elo0 ({})",
            args.sprt_elo1,
            args.sprt_elo0
        );
    }
    for (name, v) in [
        ("--sprt-alpha", args.sprt_alpha),
        ("--sprt-beta", args.sprt_beta),
    ] {
        if !(v > 0.0 && v < 0.5) {
            bail!("{name} must be in (0, 0.5), got {v}");
        }
    }
    let opts = ReportOptions {
        sprt: SprtSpec {
            elo0: args.sprt_elo0,
            elo1: args.sprt_elo1,
            alpha: args.sprt_alpha,
            beta: args.sprt_beta,
        },
    };
    let s = reports::write_report_with(&args.dir, &opts)?;
    print_summary(&s)?;
    if args.html {
        let host = &crate::worker_cmd::host(host, &args.isolation)?;
        let (path, n) = write_html(host, &args.dir, &opts, args.max_replays)?;
        outln!("html report with {n} replay viewer(s): {}", path.display())?;
        // Exit at once: a strategy thread abandoned by the watchdog during a re-played hang
        // must not keep the process alive.
        std::process::exit(0)
    }
    Ok(ExitCode::SUCCESS)
}
