//! The `hrl` and `eval-hrl` subcommands of `arena-train`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use arena_train::hrl::{HrlTrainConfig, evaluate_detailed, load_learners, train};

use crate::common_cli::{CommonEvalArgs, CommonTrainArgs};

/// Opponents from a comma-separated list of names (the DRL trainer's parser: no empty or
/// repeated names).
fn opponents(
    host: &arena_host::plugin::PluginHost,
    names: &str,
) -> Result<(Vec<String>, Vec<arena_host::game::Entrant>)> {
    let opps = arena_train::drl::opponents(host, names, String::new())?;
    Ok(opps.into_iter().map(|o| (o.name, o.entrant)).unzip())
}

/// Cross-train HRL (or HRL/FB with --no-feedback).
#[derive(clap::Args, Debug)]
pub struct HrlArgs {
    #[command(flatten)]
    pub(crate) common: CommonTrainArgs,
    /// Opponents, comma-separated (`idle`, `rush` in-process; any other name is a plugin):
    /// episodes alternate between them.
    #[arg(long, default_value = "expert,heuristic")]
    pub(crate) vs: String,
    /// Train HRL/FB: the upper reward without the lower layer's feedback Σ R_l.
    #[arg(long)]
    pub(crate) no_feedback: bool,
    /// Stop once this many team steps have been played (the paper's budget is 1800000 =
    /// 60 × 100 instances × 300 steps), even before --episodes.
    #[arg(long, value_name = "STEPS")]
    pub(crate) max_env_steps: Option<u64>,
    /// Validation instances per opponent and evaluation (each in both colours).
    #[arg(long, default_value_t = 10)]
    pub(crate) eval_instances: u64,
    /// Lower-layer exploration noise decays linearly over this many team steps.
    #[arg(long, default_value_t = 150_000)]
    pub(crate) noise_decay_steps: u64,
    /// Upper-layer ε decays linearly over this many task decisions (agents × windows).
    #[arg(long, default_value_t = 100_000)]
    pub(crate) epsilon_decay_steps: u64,
    /// Shaping weight κ per metre of approach to the subgoal in the lower reward.
    #[arg(long, default_value_t = 0.5)]
    pub(crate) shaping: f32,
    /// Weight of the agent's own kills minus its elimination in the lower reward (0: the
    /// paper's pure path-planning R_l).
    #[arg(long, default_value_t = 0.0)]
    pub(crate) combat: f32,
    /// Weight of the sector term in the lower reward: after each step, 1 if an enemy is in my
    /// attack sector, minus 2 per enemy that has me in its sector (0: the paper's R_l).
    #[arg(long, default_value_t = 0.0)]
    pub(crate) sector: f32,
    /// Output stem (writes STEM.upper.safetensors, STEM.lower.safetensors, manifests,
    /// STEM.curve.csv, STEM.checkpoint/). Default: models/hrl/v<scale> (models/hrl-fb/… with
    /// --no-feedback).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Start both layers from these trained networks (a stem, e.g. models/hrl/v9): a V9 model
    /// fine-tuned at another scale.
    #[arg(long, value_name = "STEM")]
    pub(crate) init: Option<PathBuf>,
}

/// The run `a` describes (without its opponents).
pub fn train_config(a: &HrlArgs) -> HrlTrainConfig {
    let c = &a.common;
    let dir = if a.no_feedback { "hrl-fb" } else { "hrl" };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/{dir}/v{}", c.scale)));
    let mut cfg = HrlTrainConfig::new(c.scale, out.clone());
    cfg.run = c.run_config(out, a.eval_instances);
    cfg.feedback = !a.no_feedback;
    cfg.maddpg.noise_decay_steps = a.noise_decay_steps;
    cfg.dqn.epsilon_decay_steps = a.epsilon_decay_steps;
    cfg.shaping = a.shaping;
    cfg.combat = a.combat;
    cfg.sector = a.sector;
    cfg.max_env_steps = a.max_env_steps;
    cfg.init = a.init.clone();
    cfg
}

/// Runs `arena-train hrl`.
pub fn run_train(a: HrlArgs) -> Result<()> {
    let mut cfg = train_config(&a);
    let (names, opps) = opponents(&a.common.host(), &a.vs)?;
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
    #[command(flatten)]
    pub(crate) common: CommonEvalArgs,
    /// Opponents, comma-separated; each is reported apart.
    #[arg(long, default_value = "expert,heuristic")]
    pub(crate) vs: String,
    /// Model stem (STEM.upper.safetensors, STEM.lower.safetensors). Default: models/hrl/v<scale>.
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
}

/// Runs `arena-train eval-hrl`.
pub fn run_eval(a: EvalHrlArgs) -> Result<()> {
    let c = &a.common;
    let stem = a
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/hrl/v{}", c.scale)));
    let cfg = HrlTrainConfig::new(c.scale, stem.clone());
    let man_path = learning::store::manifest_path(&cfg.upper_path());
    let man = learning::store::Manifest::read(&man_path)
        .with_context(|| format!("reading {}", man_path.display()))?;
    man.check_layout_dim(learning::hrl::UPPER_DIM)?;
    let mut l = load_learners(&cfg, &stem)?;
    let (names, opps) = opponents(&c.host(), &a.vs)?;
    for (name, opp) in names.iter().zip(&opps) {
        let t0 = std::time::Instant::now();
        let r = evaluate_detailed(&mut l, c.scale, cfg.run.params, opp, c.seed0, c.instances)?;
        println!(
            "{} ({} trained V{} vs {}) at V{} vs {}: {r}, {:.1} s",
            stem.display(),
            man.algorithm,
            man.scale,
            man.opponent,
            c.scale,
            name,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
