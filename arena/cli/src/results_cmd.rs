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
    /// A finished `configs/generalization-paper.toml` run directory (Fig. 5 against the
    /// paper's baselines).
    #[arg(long, value_name = "DIR")]
    generalization_paper: Option<PathBuf>,
    /// A finished `configs/generalization-paper-authors.toml` run directory (the same under the
    /// authors' rules).
    #[arg(long, value_name = "DIR")]
    generalization_paper_authors: Option<PathBuf>,
    /// A finished `configs/robustness-paper.toml` run directory (Fig. 5_0 against the paper's
    /// baselines).
    #[arg(long, value_name = "DIR")]
    robustness_paper: Option<PathBuf>,
    /// A finished `configs/robustness-paper-authors.toml` run directory (the same under the
    /// authors' rules).
    #[arg(long, value_name = "DIR")]
    robustness_paper_authors: Option<PathBuf>,
    /// The learning-curve figure to link as Fig. 4 (a path relative to the page).
    #[arg(long, value_name = "PATH")]
    fig4: Option<String>,
    /// The page to write into: the generated part replaces the one between its markers (or is
    /// appended), the rest of the page is kept.
    #[arg(long, value_name = "FILE", default_value = "docs/results.md")]
    out: PathBuf,
}

pub fn run(a: ResultsArgs) -> Result<ExitCode> {
    let inputs = Inputs {
        table1: a.table1,
        generalization: a.generalization,
        robustness: a.robustness,
        generalization_paper: a.generalization_paper,
        generalization_paper_authors: a.generalization_paper_authors,
        robustness_paper: a.robustness_paper,
        robustness_paper_authors: a.robustness_paper_authors,
        table1_paper: a.table1_paper,
        table1_paper_authors: a.table1_paper_authors,
        fig4: a.fig4,
    };
    let runs = [
        &inputs.table1,
        &inputs.generalization,
        &inputs.robustness,
        &inputs.generalization_paper,
        &inputs.generalization_paper_authors,
        &inputs.robustness_paper,
        &inputs.robustness_paper_authors,
        &inputs.table1_paper,
        &inputs.table1_paper_authors,
    ];
    if runs.iter().all(|r| r.is_none()) {
        bail!(
            "nothing to report: pass at least one of --table1, --table1-paper, --table1-paper-authors, --generalization, --generalization-paper, --generalization-paper-authors, --robustness, --robustness-paper, --robustness-paper-authors with a directory written by `arena tournament`"
        );
    }
    write(&inputs, &a.out).with_context(|| format!("writing {}", a.out.display()))?;
    outln!("wrote {}", a.out.display())?;
    Ok(ExitCode::SUCCESS)
}
