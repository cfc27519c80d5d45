//! `arena results`: the paper-reproduction page (Table I beside the paper's, Fig. 5, Fig. 5_0)
//! from finished tournament directories, into `docs/results.md` (between markers, the rest of
//! the page is kept).

use crate::commands::outln;
use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result, bail};
use clap::Args;
use reports::reproduction::{Inputs, write};

#[derive(Args, Debug)]
pub struct ResultsArgs {
    /// A finished `configs/table1.toml` run directory.
    #[arg(long, value_name = "DIR")]
    table1: Option<PathBuf>,
    /// A finished `configs/generalization.toml` run directory.
    #[arg(long, value_name = "DIR")]
    generalization: Option<PathBuf>,
    /// A finished `configs/robustness.toml` run directory.
    #[arg(long, value_name = "DIR")]
    robustness: Option<PathBuf>,
    /// A finished `configs/table1-paper.toml` run directory (Table I on the paper's terms).
    #[arg(long, value_name = "DIR")]
    table1_paper: Option<PathBuf>,
    /// A finished `configs/table1-paper-authors.toml` run directory (the same under the
    /// authors' rules).
    #[arg(long, value_name = "DIR")]
    table1_paper_authors: Option<PathBuf>,
    /// The learning-curve figure to link as Fig. 4 (a path relative to the page).
    #[arg(long, value_name = "PATH")]
    fig4: Option<String>,
    /// The page to write into: the generated part replaces the one between its markers (or is
    /// appended), the rest of the page is kept.
    #[arg(long, value_name = "FILE", default_value = "docs/results.md")]
    out: PathBuf,
}

pub fn run(a: ResultsArgs) -> Result<ExitCode> {
    if a.table1.is_none()
        && a.generalization.is_none()
        && a.robustness.is_none()
        && a.table1_paper.is_none()
        && a.table1_paper_authors.is_none()
    {
        bail!(
            "nothing to report: pass at least one of --table1 DIR, --generalization DIR, --robustness DIR, --table1-paper DIR, --table1-paper-authors DIR (directories written by `arena tournament`)"
        );
    }
    let inputs = Inputs {
        table1: a.table1,
        generalization: a.generalization,
        robustness: a.robustness,
        table1_paper: a.table1_paper,
        table1_paper_authors: a.table1_paper_authors,
        fig4: a.fig4,
    };
    write(&inputs, &a.out).with_context(|| format!("writing {}", a.out.display()))?;
    outln!("wrote {}", a.out.display())?;
    Ok(ExitCode::SUCCESS)
}
