//! `arena-train`: trains the learned strategies; `arena-train drl --scale 9 --vs rush`.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result};
use arena_train::drl::{TrainConfig, opponents, train_mix};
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
    /// Evaluate saved DRL weights: win rate over test instances, both colours.
    EvalDrl(EvalArgs),
    /// Cross-train HRL (or HRL/FB with --no-feedback): double DQN task allocation over MADDPG
    /// path planning.
    Hrl(hrl_cli::HrlArgs),
    /// Evaluate saved HRL weights on test instances, both colours.
    EvalHrl(hrl_cli::EvalHrlArgs),
    /// Plot learning curves (Fig. 4 style) from the trainers' curve CSVs.
    PlotCurves(PlotArgs),
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponent strategy: `idle`, `rush` or a plugin; a comma-separated list evaluates
    /// against each in turn.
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
    let mut host = arena_host::plugin::PluginHost::default();
    if let Some(d) = a.plugin_dir {
        host.prepend(d);
    }
    let cfg = TrainConfig::new(a.scale, model.clone());
    let mut m = learning::maddpg::Maddpg::new(cfg.maddpg.clone(), 0);
    m.set_actor(net);
    for opp in opponents(&host, &a.vs, String::new())? {
        let t0 = std::time::Instant::now();
        let r = arena_train::drl::evaluate_detailed(
            &mut m,
            a.scale,
            cfg.params,
            &opp.entrant,
            a.seed0,
            a.instances,
        )?;
        println!(
            "{} (trained V{} vs {}) at V{} vs {}: {r}, {:.1} s",
            model.display(),
            man.scale,
            man.opponent,
            a.scale,
            opp.name,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

#[derive(clap::Args, Debug)]
struct DrlArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponent strategy: `idle`, `rush` (in-process) or any plugin name or path; a
    /// comma-separated mix (`expert,heuristic`) alternates them (see docs/learning.md).
    #[arg(long, default_value = "rush")]
    vs: String,
    /// The opponent's configuration file (TOML; a single opponent only).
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
    /// Weight of the per-agent kill/death reward term (0: the team-shared r_env only).
    #[arg(long, default_value_t = arena_train::drl::KILL_WEIGHT)]
    kill_weight: f32,
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    let a = match cli.command {
        Cmd::Drl(a) => a,
        Cmd::EvalDrl(e) => return eval(e),
        Cmd::Hrl(h) => return hrl_cli::run_train(h),
        Cmd::EvalHrl(h) => return hrl_cli::run_eval(h),
        Cmd::PlotCurves(p) => return plot_curves(p),
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/drl/v{}.safetensors", a.scale)));
    let mut cfg = TrainConfig::new(a.scale, out);
    if let Some(p) = &a.params {
        cfg.params = arena_world::load_params(p)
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
    cfg.kill_weight = a.kill_weight;
    cfg.command = std::env::args().collect::<Vec<_>>().join(" ");
    let config = match &a.vs_config {
        Some(p) => std::fs::read_to_string(p)
            .with_context(|| format!("reading the opponent configuration {}", p.display()))?,
        None => String::new(),
    };
    cfg.opponent_name = if config.is_empty() {
        a.vs.clone()
    } else {
        format!("{} ({})", a.vs, arena_host::game::config_hash(&config))
    };
    let mut host = arena_host::plugin::PluginHost::default();
    if let Some(d) = a.plugin_dir {
        host.prepend(d);
    }
    let opps = opponents(&host, &a.vs, config)?;
    let report = train_mix(&cfg, &opps)?;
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
