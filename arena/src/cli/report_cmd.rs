//! `arena report DIR`: writes the report of a tournament directory (also done at the end of
//! `arena tournament`), optionally with other SPRT hypotheses.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Result, bail};
use clap::Args;
use reports::{ReportOptions, sprt::SprtSpec};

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
}

pub fn run(args: ReportArgs) -> Result<ExitCode> {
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
    println!(
        "report of {} of {} matches: {} ({} tables, {} plots)",
        s.matches,
        s.matches_total,
        s.report.display(),
        s.tables.len(),
        s.plots.len()
    );
    Ok(ExitCode::SUCCESS)
}
