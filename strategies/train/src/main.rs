//! `arena-train`: trains the learned strategies; `arena-train drl --scale 9 --vs rush`.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

/// mimalloc's per-thread heaps: the layers' updates and the rollouts allocate on several
/// threads at once (docs/results.md, "Training throughput").
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[cfg(test)]
mod cli_tests;
mod common_cli;
mod drl_cli;
mod hrl_cli;

/// Swarm Arena trainer.
#[derive(Parser, Debug)]
#[command(name = "arena-train", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Train the single-layer DRL strategy (shared MADDPG actor).
    Drl(drl_cli::DrlArgs),
    /// Evaluate saved DRL weights: win rate over test instances, both colours.
    EvalDrl(drl_cli::EvalArgs),
    /// Cross-train HRL (or HRL/FB with --no-feedback): double DQN task allocation over MADDPG
    /// path planning.
    Hrl(hrl_cli::HrlArgs),
    /// Evaluate saved HRL weights on test instances, both colours.
    EvalHrl(hrl_cli::EvalHrlArgs),
    /// Plot learning curves (Fig. 4 style) from the trainers' curve CSVs.
    PlotCurves(PlotArgs),
}

fn run() -> Result<()> {
    match Cli::parse().command {
        Cmd::Drl(a) => drl_cli::run_train(a),
        Cmd::EvalDrl(e) => drl_cli::run_eval(e),
        Cmd::Hrl(h) => hrl_cli::run_train(h),
        Cmd::EvalHrl(h) => hrl_cli::run_eval(h),
        Cmd::PlotCurves(p) => plot_curves(p),
    }
}

#[derive(clap::Args, Debug)]
struct PlotArgs {
    /// Output path without extension: writes PREFIX.png and PREFIX.svg.
    #[arg(long, value_name = "PREFIX")]
    out: PathBuf,
    /// Title above the plot.
    #[arg(long, default_value = "Learning curves")]
    title: String,
    /// Curves as LABEL=CSV (the trainers' `<out>.curve.csv`), one or more.
    #[arg(required = true, value_name = "LABEL=CSV")]
    curves: Vec<String>,
}

fn plot_curves(a: PlotArgs) -> Result<()> {
    let mut curves = Vec::with_capacity(a.curves.len());
    for spec in &a.curves {
        let Some((label, path)) = spec.split_once('=') else {
            anyhow::bail!("{spec:?}: expected LABEL=CSV, e.g. DRL=models/drl/v9.curve.csv");
        };
        let points = reports::curves::read_curve(std::path::Path::new(path))
            .with_context(|| format!("reading the curve {label:?}"))?;
        curves.push(reports::curves::Curve {
            label: label.to_owned(),
            points,
        });
    }
    if let Some(dir) = a.out.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let files = reports::curves::plot_curves(&a.out, &a.title, &curves)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("plotting {}", a.out.display()))?;
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
