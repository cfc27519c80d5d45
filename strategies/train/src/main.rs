//! `arena-train`: trains the learned strategies; `arena-train drl --scale 9 --vs rush`.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result};
use arena_train::drl::{TrainConfig, opponent, train};
use clap::{Parser, Subcommand};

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
    Drl(DrlArgs),
    /// Evaluate saved DRL weights: win rate over validation instances, both colours.
    EvalDrl(EvalArgs),
    /// Cross-train HRL (or HRL/FB with --no-feedback): double DQN task allocation over MADDPG
    /// path planning.
    Hrl(hrl_cli::HrlArgs),
    /// Evaluate saved HRL weights on test instances, both colours.
    EvalHrl(hrl_cli::EvalHrlArgs),
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponent strategy: `idle`, `rush` or a plugin.
    #[arg(long, default_value = "rush")]
    vs: String,
    /// Actor weights (manifest beside it). Default: models/drl/v<scale>.safetensors.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Test instances, each played in both colours.
    #[arg(long, default_value_t = 100)]
    instances: u64,
    /// First test seed (default 2 000 000: disjoint from the training seeds and from the
    /// validation seeds 1 000 000 .. that choose the shipped weights).
    #[arg(long, default_value_t = 2_000_000)]
    seed0: u64,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    plugin_dir: Option<PathBuf>,
}

fn eval(a: EvalArgs) -> Result<()> {
    use learning::store::{Manifest, load_weights, manifest_path};
    let model = a
        .model
        .unwrap_or_else(|| PathBuf::from(format!("models/drl/v{}.safetensors", a.scale)));
    let man = Manifest::read(&manifest_path(&model))?;
    man.check_layout()?;
    let net = load_weights(
        &model,
        man.input_dim,
        &man.hidden,
        man.output_dim,
        &learning::burn::tensor::Device::flex(),
    )?;
    let mut host = arena::plugin::PluginHost::default();
    if let Some(d) = a.plugin_dir {
        host.prepend(d);
    }
    let opp = opponent(&host, &a.vs, String::new())?;
    let cfg = TrainConfig::new(a.scale, model.clone());
    let mut m = learning::maddpg::Maddpg::new(cfg.maddpg.clone(), 0);
    m.set_actor(net);
    let t0 = std::time::Instant::now();
    let r = arena_train::drl::evaluate_detailed(
        &mut m,
        a.scale,
        cfg.params,
        &opp,
        a.seed0,
        a.instances,
    )?;
    println!(
        "{} (trained V{} vs {}) at V{} vs {}: {} matches, {} wins, {} draws, {} losses, win rate {:.1}% (draws ½: {:.1}%), {:.1} s",
        model.display(),
        man.scale,
        man.opponent,
        a.scale,
        a.vs,
        r.matches,
        r.wins,
        r.draws,
        r.losses,
        100.0 * r.wins as f64 / r.matches.max(1) as f64,
        100.0 * (r.wins as f64 + 0.5 * r.draws as f64) / r.matches.max(1) as f64,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

#[derive(clap::Args, Debug)]
struct DrlArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponent strategy: `idle`, `rush` (in-process) or any plugin name or path.
    #[arg(long, default_value = "rush")]
    vs: String,
    /// The opponent's configuration file (TOML).
    #[arg(long, value_name = "FILE")]
    vs_config: Option<PathBuf>,
    /// Training episodes (matches of up to T steps).
    #[arg(long, default_value_t = 200)]
    episodes: u64,
    /// Distinct training instances (seeds train-seed0 ..).
    #[arg(long, default_value_t = 100)]
    instances: u64,
    /// First training seed.
    #[arg(long, default_value_t = 0)]
    train_seed0: u64,
    /// Validation instances per evaluation (each played in both colours).
    #[arg(long, default_value_t = 20)]
    eval_instances: u64,
    /// Evaluate every this many episodes (0: only at the end).
    #[arg(long, default_value_t = 20)]
    eval_every: u64,
    /// Checkpoint every this many episodes (0: only at the end).
    #[arg(long, default_value_t = 20)]
    checkpoint_every: u64,
    /// Learner seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Team steps between gradient updates.
    #[arg(long, default_value_t = 2)]
    update_every: u64,
    /// Exploration noise decays linearly over this many team steps.
    #[arg(long, default_value_t = 200_000)]
    noise_decay_steps: u64,
    /// Output weights (the manifest goes beside it as .json, the curve as .curve.csv, the
    /// checkpoint in .checkpoint/). Default: models/drl/v<scale>.safetensors.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Resume from the checkpoint of --out.
    #[arg(long)]
    resume: bool,
    /// Scenario parameter overrides (TOML, any subset of SPEC's).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    plugin_dir: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Ship the last actor instead of the one of the best validation point.
    #[arg(long)]
    keep_last: bool,
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    let a = match cli.command {
        Cmd::Drl(a) => a,
        Cmd::EvalDrl(e) => return eval(e),
        Cmd::Hrl(h) => return hrl_cli::run_train(h),
        Cmd::EvalHrl(h) => return hrl_cli::run_eval(h),
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/drl/v{}.safetensors", a.scale)));
    let mut cfg = TrainConfig::new(a.scale, out);
    if let Some(p) = &a.params {
        cfg.params = arena::sim::load_params(p)
            .with_context(|| format!("loading parameters from {}", p.display()))?;
    }
    cfg.episodes = a.episodes;
    cfg.instances = a.instances;
    cfg.train_seed0 = a.train_seed0;
    cfg.eval_instances = a.eval_instances;
    cfg.eval_every = a.eval_every;
    cfg.checkpoint_every = a.checkpoint_every;
    cfg.seed = a.seed;
    cfg.update_every = a.update_every;
    cfg.maddpg.noise_decay_steps = a.noise_decay_steps;
    cfg.resume = a.resume;
    cfg.progress = !a.quiet;
    cfg.keep_best = !a.keep_last;
    cfg.command = std::env::args().collect::<Vec<_>>().join(" ");
    let config = match &a.vs_config {
        Some(p) => std::fs::read_to_string(p)
            .with_context(|| format!("reading the opponent configuration {}", p.display()))?,
        None => String::new(),
    };
    cfg.opponent_name = if config.is_empty() {
        a.vs.clone()
    } else {
        format!("{} ({})", a.vs, arena::game::config_hash(&config))
    };
    let mut host = arena::plugin::PluginHost::default();
    if let Some(d) = a.plugin_dir {
        host.prepend(d);
    }
    let opp = opponent(&host, &a.vs, config)?;
    let report = train(&cfg, opp)?;
    let sps = report.env_steps as f64 / report.train_wall_s.max(1e-9);
    println!(
        "trained {} episodes, {} team steps, {} updates in {:.1} s ({sps:.0} team steps/s incl. updates)",
        cfg.episodes, report.env_steps, report.updates, report.train_wall_s
    );
    if let Some(p) = report.curve.last() {
        println!(
            "validation: win rate {:.1}% (draws ½), return {:.2} ± {:.2}",
            100.0 * p.win_rate,
            p.return_mean,
            p.return_sd
        );
    }
    println!("wrote {} and its manifest", cfg.out.display());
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
