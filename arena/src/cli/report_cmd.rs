//! `arena report DIR`: writes the report of a tournament directory (also done at the end of
//! `arena tournament`).

use std::{path::PathBuf, process::ExitCode};

use anyhow::Result;
use clap::Args;

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A directory written by `arena tournament`.
    #[arg(value_name = "DIR")]
    dir: PathBuf,
}

pub fn run(args: ReportArgs) -> Result<ExitCode> {
    let s = reports::write_report(&args.dir)?;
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
