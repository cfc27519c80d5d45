//! The `hrl` and `eval-hrl` subcommands of `arena-train`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use arena_train::hrl::{HrlTrainConfig, evaluate_detailed, load_learners, train};

/// Opponents from a comma-separated list of names (the DRL trainer's parser: no empty or
/// repeated names).
fn opponents(
    host: &arena_host::plugin::PluginHost,
    names: &str,
) -> Result<(Vec<String>, Vec<arena_host::game::Entrant>)> {
    let opps = arena_train::drl::opponents(host, names, String::new())?;
    Ok(opps.into_iter().map(|o| (o.name, o.entrant)).unzip())
}

fn host(dir: Option<PathBuf>) -> arena_host::plugin::PluginHost {
    let mut host = arena_host::plugin::PluginHost::default();
    if let Some(d) = dir {
        host.prepend(d);
    }
    host
}

/// Cross-train HRL (or HRL/FB with --no-feedback).
#[derive(clap::Args, Debug)]
pub struct HrlArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponents, comma-separated (`idle`, `rush` in-process; any other name is a plugin):
    /// episodes alternate between them.
    #[arg(long, default_value = "expert,heuristic")]
    vs: String,
    /// Train HRL/FB: the upper reward without the lower layer's feedback Σ R_l.
    #[arg(long)]
    no_feedback: bool,
    /// Training episodes (matches of up to T steps).
    #[arg(long, default_value_t = 200)]
    episodes: u64,
    /// Stop once this many team steps have been played (the paper's budget is 1800000 =
    /// 60 × 100 instances × 300 steps), even before --episodes.
    #[arg(long, value_name = "STEPS")]
    max_env_steps: Option<u64>,
    /// Distinct training instances (seeds train-seed0 ..).
    #[arg(long, default_value_t = 100)]
    instances: u64,
    /// First training seed.
    #[arg(long, default_value_t = 0)]
    train_seed0: u64,
    /// Validation instances per opponent and evaluation (each in both colours).
    #[arg(long, default_value_t = 10)]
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
    /// Team steps between lower-layer updates.
    #[arg(long, default_value_t = 2)]
    update_every: u64,
    /// Lower-layer exploration noise decays linearly over this many team steps.
    #[arg(long, default_value_t = 150_000)]
    noise_decay_steps: u64,
    /// Upper-layer ε decays linearly over this many task decisions (agents × windows).
    #[arg(long, default_value_t = 100_000)]
    epsilon_decay_steps: u64,
    /// Shaping weight κ per metre of approach to the subgoal in the lower reward.
    #[arg(long, default_value_t = 0.5)]
    shaping: f32,
    /// Weight of the agent's own kills minus its elimination in the lower reward (0: the
    /// paper's pure path-planning R_l).
    #[arg(long, default_value_t = 0.0)]
    combat: f32,
    /// Weight of the sector term in the lower reward: after each step, 1 if an enemy is in my
    /// attack sector, minus 2 per enemy that has me in its sector (0: the paper's R_l).
    #[arg(long, default_value_t = 0.0)]
    sector: f32,
    /// Output stem (writes STEM.upper.safetensors, STEM.lower.safetensors, manifests,
    /// STEM.curve.csv, STEM.checkpoint/). Default: models/hrl/v<scale> (models/hrl-fb/… with
    /// --no-feedback).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Resume from the checkpoint of --out.
    #[arg(long)]
    resume: bool,
    /// Start both layers from these trained networks (a stem, e.g. models/hrl/v9): a V9 model
    /// fine-tuned at another scale.
    #[arg(long, value_name = "STEM")]
    init: Option<PathBuf>,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    plugin_dir: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Ship the last networks instead of those of the best validation point.
    #[arg(long)]
    keep_last: bool,
}

/// Runs `arena-train hrl`.
pub fn run_train(a: HrlArgs) -> Result<()> {
    let dir = if a.no_feedback { "hrl-fb" } else { "hrl" };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/{dir}/v{}", a.scale)));
    let mut cfg = HrlTrainConfig::new(a.scale, out);
    cfg.feedback = !a.no_feedback;
    cfg.episodes = a.episodes;
    cfg.instances = a.instances;
    cfg.train_seed0 = a.train_seed0;
    cfg.eval_instances = a.eval_instances;
    cfg.eval_every = a.eval_every;
    cfg.checkpoint_every = a.checkpoint_every;
    cfg.seed = a.seed;
    cfg.update_every = a.update_every;
    cfg.maddpg.noise_decay_steps = a.noise_decay_steps;
    cfg.dqn.epsilon_decay_steps = a.epsilon_decay_steps;
    cfg.shaping = a.shaping;
    cfg.combat = a.combat;
    cfg.sector = a.sector;
    cfg.max_env_steps = a.max_env_steps;
    cfg.resume = a.resume;
    cfg.init = a.init.clone();
    cfg.progress = !a.quiet;
    cfg.keep_best = !a.keep_last;
    cfg.command = std::env::args().collect::<Vec<_>>().join(" ");
    let host = host(a.plugin_dir);
    let (names, opps) = opponents(&host, &a.vs)?;
    cfg.opponent_names = names;
    let r = train(&cfg, &opps)?;
    let sps = r.env_steps as f64 / r.train_wall_s.max(1e-9);
    println!(
        "trained {} episodes, {} team steps, {} lower and {} upper updates in {:.1} s ({sps:.0} team steps/s incl. updates)",
        r.episodes, r.env_steps, r.lower_updates, r.upper_updates, r.train_wall_s
    );
    if let Some(p) = r.curve.last() {
        println!(
            "validation: win rate {:.1}% (draws ½), return {:.2} ± {:.2}",
            100.0 * p.win_rate,
            p.return_mean,
            p.return_sd
        );
    }
    println!(
        "wrote {} and {} with their manifests",
        cfg.upper_path().display(),
        cfg.lower_path().display()
    );
    Ok(())
}

/// Evaluate saved HRL weights on test instances, both colours.
#[derive(clap::Args, Debug)]
pub struct EvalHrlArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    scale: u32,
    /// Opponents, comma-separated; each is reported apart.
    #[arg(long, default_value = "expert,heuristic")]
    vs: String,
    /// Model stem (STEM.upper.safetensors, STEM.lower.safetensors). Default: models/hrl/v<scale>.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Test instances, each played in both colours.
    #[arg(long, default_value_t = 100)]
    instances: u64,
    /// First test seed (default 2 000 000: disjoint from training and validation seeds).
    #[arg(long, default_value_t = 2_000_000)]
    seed0: u64,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    plugin_dir: Option<PathBuf>,
}

/// Runs `arena-train eval-hrl`.
pub fn run_eval(a: EvalHrlArgs) -> Result<()> {
    let stem = a
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/hrl/v{}", a.scale)));
    let cfg = HrlTrainConfig::new(a.scale, stem.clone());
    let man_path = learning::store::manifest_path(&cfg.upper_path());
    let man = learning::store::Manifest::read(&man_path)
        .with_context(|| format!("reading {}", man_path.display()))?;
    man.check_layout_dim(learning::hrl::UPPER_DIM)?;
    let mut l = load_learners(&cfg, &stem)?;
    let host = host(a.plugin_dir);
    let (names, opps) = opponents(&host, &a.vs)?;
    for (name, opp) in names.iter().zip(&opps) {
        let t0 = std::time::Instant::now();
        let r = evaluate_detailed(&mut l, a.scale, cfg.params, opp, a.seed0, a.instances)?;
        println!(
            "{} ({} trained V{} vs {}) at V{} vs {}: {r}, {:.1} s",
            stem.display(),
            man.algorithm,
            man.scale,
            man.opponent,
            a.scale,
            name,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
