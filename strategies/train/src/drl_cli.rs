//! The `drl` and `eval-drl` subcommands of `arena-train`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use arena_train::drl::{TrainConfig, opponents, train_mix_with};
use learning::drl::{DrlAction, DrlFeatures, DrlGoal};

use crate::common_cli::{CommonEvalArgs, CommonTrainArgs, ImitationArgs, choice_parser};

/// Train the single-layer DRL strategy (shared MADDPG actor).
#[derive(clap::Args, Debug)]
pub struct DrlArgs {
    #[command(flatten)]
    pub(crate) common: CommonTrainArgs,
    /// Opponent strategy: `idle`, `rush` (in-process) or any plugin name or path; a
    /// comma-separated mix (`expert,heuristic`) alternates them (see docs/learning.md).
    #[arg(long, default_value = "rush")]
    pub(crate) vs: String,
    /// The opponent's configuration file (TOML; a single opponent only).
    #[arg(long, value_name = "FILE")]
    pub(crate) vs_config: Option<PathBuf>,
    /// Validation instances per opponent and evaluation (each played in both colours).
    #[arg(long, default_value_t = 20)]
    pub(crate) eval_instances: u64,
    /// Exploration noise decays linearly over this many team steps.
    #[arg(long, default_value_t = 200_000)]
    pub(crate) noise_decay_steps: u64,
    /// Output weights (the manifest goes beside it as .json, the curve as .curve.csv, the
    /// checkpoint in .checkpoint/). Default: models/drl/v<scale>.safetensors.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Start the actor from these trained weights (e.g. models/drl/v9.safetensors; the run's
    /// --goal, --features, --action and --hidden must be the model's); the critic starts
    /// untrained.
    #[arg(long, value_name = "WEIGHTS")]
    pub(crate) init: Option<PathBuf>,
    /// Weight of the per-agent kill/death reward term (0: the team-shared r_env only).
    #[arg(long, default_value_t = arena_train::drl::KILL_WEIGHT)]
    pub(crate) kill_weight: f32,
    /// What the actor's goal slot holds: `enemy` (the nearest known enemy in a straight line,
    /// the paper's), `waypoint` (the first waypoint of the static-map planner's path to it) or
    /// `focus` (the same toward the known enemy nearest the team's centroid).
    /// Recorded in the manifest; the `drl` plugin and `eval-drl` read it from there.
    #[arg(long, default_value = "enemy", value_parser = choice_parser::<DrlGoal>(DrlGoal::ALL.map(DrlGoal::name)))]
    pub(crate) goal: DrlGoal,
    /// Which features the actor sees: `base` (the per-agent observation, the paper's) or
    /// `team` (followed by the team block: the nearest known enemies with their headings, the
    /// team's centroid, the agent's ring slot around the team's focus enemy, the head counts;
    /// docs/learning.md). Recorded in the manifest; the `drl` plugin and `eval-drl` read it.
    #[arg(long, default_value = "base", value_parser = choice_parser::<DrlFeatures>(DrlFeatures::ALL.map(DrlFeatures::name)))]
    pub(crate) features: DrlFeatures,
    /// What the actor's heading output is relative to: `own` (the agent's heading, the
    /// paper's), `goal` (the direction of the goal slot's point: with `--goal waypoint` or
    /// `focus`, output 0 follows the planned path round the obstacles) or `face` (as `goal`,
    /// but toward the nearest enemy in view when there is one). Recorded in the manifest; the
    /// `drl` plugin and `eval-drl` read it.
    #[arg(long, default_value = "own", value_parser = choice_parser::<DrlAction>(DrlAction::ALL.map(DrlAction::name)))]
    pub(crate) action: DrlAction,
    /// Hidden layer widths of the actor and its critic, comma-separated (SPEC §8's 128,64,32 by
    /// default). Recorded in the manifest; the `drl` plugin builds the network from there.
    #[arg(long, value_delimiter = ',', default_values_t = learning::mlp::HIDDEN, value_name = "W,W,…")]
    pub(crate) hidden: Vec<usize>,
    /// A league: keep this many snapshots of the learner (one per validation point) beside the
    /// --vs opponents, and pick each episode pair's opponent by how often it still beats the
    /// learner (docs/learning.md, "League"; 0: off, the fixed schedule).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub(crate) league: usize,
    #[command(flatten)]
    pub(crate) imitation: ImitationArgs,
}

/// The run `a` describes and the opponent's configuration text (read from `--vs-config`).
pub fn train_config(a: &DrlArgs) -> Result<(TrainConfig, String)> {
    let c = &a.common;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/drl/v{}.safetensors", c.scale)));
    let mut cfg = TrainConfig::new(c.scale, out.clone());
    cfg.run = c.run_config(out, a.eval_instances);
    cfg.run.params = c.params()?;
    cfg.maddpg.noise_decay_steps = a.noise_decay_steps;
    cfg.kill_weight = a.kill_weight;
    cfg.goal = a.goal;
    cfg.set_features(a.features);
    cfg.action = a.action;
    if a.hidden.is_empty() || a.hidden.contains(&0) {
        anyhow::bail!(
            "--hidden {:?}: every layer needs a width of at least 1 (e.g. --hidden 128,64,32)",
            a.hidden
        );
    }
    cfg.maddpg.hidden = a.hidden.clone();
    cfg.league = (a.league > 0).then_some(a.league);
    if a.imitation.canonical_labels {
        anyhow::bail!(
            "--canonical-labels rewrites the HRL lower layer's labels in its waypoint frame; \
             DRL has none: drop it (it applies to arena-train hrl only)"
        );
    }
    if a.imitation.consistent_labels {
        anyhow::bail!(
            "--consistent-labels filters the HRL lower layer's labels by its task and subgoal; \
             DRL has neither: drop it (it applies to arena-train hrl only)"
        );
    }
    if a.imitation.teacher_intents {
        anyhow::bail!(
            "--teacher-intents fills the HRL intent layout's blocks; DRL has none: drop it (it \
             applies to arena-train hrl --lower-obs intent only)"
        );
    }
    if a.imitation.label_twins > 0 {
        anyhow::bail!(
            "--label-twins: the DRL trainer has no label twins; drop it (it applies to arena-train hrl --heading-bins B only)"
        );
    }
    a.imitation.check_heading_bins()?;
    cfg.maddpg.heading_bins = a.imitation.heading_bins;
    cfg.imitation = a.imitation.config();
    cfg.init = a.init.clone();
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
    Ok((cfg, config))
}

/// Runs `arena-train drl`.
pub fn run_train(a: DrlArgs) -> Result<()> {
    let (cfg, config) = train_config(&a)?;
    let host = a.common.host();
    let opps = opponents(&host, &a.vs, config)?;
    let teacher = a.imitation.teacher(&host)?;
    let report = train_mix_with(&cfg, &opps, teacher)?;
    let sps = report.env_steps as f64 / report.train_wall_s.max(1e-9);
    println!(
        "trained {} episodes, {} team steps, {} updates in {:.1} s ({sps:.0} team steps/s incl. updates)",
        cfg.run.episodes, report.env_steps, report.updates, report.train_wall_s
    );
    if let Some(p) = report.curve.last() {
        println!(
            "validation: win rate {:.1}% (draws ½), return {:.2} ± {:.2}",
            100.0 * p.win_rate,
            p.return_mean,
            p.return_sd
        );
    }
    println!("wrote {} and its manifest", cfg.run.out.display());
    Ok(())
}

/// Evaluate saved DRL weights: win rate over test instances, both colours.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub(crate) common: CommonEvalArgs,
    /// Opponent strategy: `idle`, `rush` or a plugin; a comma-separated list evaluates
    /// against each in turn.
    #[arg(long, default_value = "rush")]
    pub(crate) vs: String,
    /// Actor weights (manifest beside it). Default: models/drl/v<scale>.safetensors.
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// Also measure how close the actor's own choices are to this teacher's on the states it
    /// visits (heading and speed error), beside the teacher's disagreement with itself.
    #[arg(long, value_name = "TEACHER")]
    pub(crate) fit_to: Option<String>,
}

/// Runs `arena-train eval-drl`.
pub fn run_eval(a: EvalArgs) -> Result<()> {
    use learning::store::{Manifest, load_weights, manifest_path};
    let c = &a.common;
    let model = a
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/drl/v{}.safetensors", c.scale)));
    let man = Manifest::read(&manifest_path(&model))?;
    let input = man.drl_input();
    man.check_layout_dim(input.obs_dim())
        .with_context(|| format!("{}", model.display()))?;
    let net = load_weights(
        &model,
        man.input_dim,
        &man.hidden,
        man.output_dim,
        &learning::burn::tensor::Device::flex(),
    )?;
    let mut cfg = TrainConfig::new(c.scale, model.clone());
    cfg.run.params = c.params()?;
    cfg.set_features(input.features);
    let mut m = learning::maddpg::Maddpg::new(cfg.maddpg.clone(), 0);
    m.set_actor(net);
    // With --fit-to: the actor as the `drl` plugin plays it (networks alone), to watch the
    // teacher's states.
    let student = match &a.fit_to {
        Some(_) => Some(
            arena_train::drl::opponent(
                &c.host(),
                "drl",
                format!("model = {:?}", model.display().to_string()),
            )
            .context("loading the model as the drl plugin")?,
        ),
        None => None,
    };
    for opp in opponents(&c.host(), &a.vs, String::new())? {
        let t0 = std::time::Instant::now();
        let r = arena_train::drl::evaluate_detailed(
            &mut m,
            input,
            c.scale,
            cfg.run.params,
            &opp.entrant,
            c.seed0,
            c.instances,
        )?;
        println!(
            "{} (trained V{} vs {}) at V{} vs {}: {r}, {:.1} s",
            model.display(),
            man.scale,
            man.opponent,
            c.scale,
            opp.name,
            t0.elapsed().as_secs_f64()
        );
        if let Some(t) = &a.fit_to {
            let params = cfg.run.params;
            crate::common_cli::fit_report(
                c,
                params,
                t,
                &opp.name,
                &opp.entrant,
                student.as_ref(),
                false,
                |teacher| {
                    arena_train::drl::evaluate_fit(
                        &mut m,
                        input,
                        c.scale,
                        params,
                        &opp.entrant,
                        teacher,
                        c.seed0,
                        c.instances,
                    )
                },
            )?;
        }
    }
    Ok(())
}
