//! The `hrl` and `eval-hrl` subcommands of `arena-train`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use arena_train::curriculum::Curriculum;
use arena_train::hrl::{
    HrlTrainConfig, evaluate_detailed, evaluate_fit, load_learners, train_with,
};
use learning::hrl::{HrlSubgoals, LowerLayout};

use crate::common_cli::{CommonEvalArgs, CommonTrainArgs, ImitationArgs, choice_parser};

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
    #[command(flatten)]
    pub(crate) imitation: ImitationArgs,
    /// A curriculum of opponents instead of --vs: stages separated by `/`, opponents of a stage
    /// by `,` (e.g. `idle/rush/expert-paper/heuristic-paper/expert,heuristic`).
    #[arg(long, value_name = "STAGES", conflicts_with = "vs")]
    pub(crate) curriculum: Option<String>,
    /// Validation win rate (draws ½) against the current stage that promotes to the next.
    #[arg(long, default_value_t = 0.7)]
    pub(crate) promote_at: f64,
    /// Upper-layer ε at the start of its decay (lower it to fine-tune trained or imitated
    /// networks).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) epsilon_start: f32,
    /// Lower-layer exploration σ at the start of its decay.
    #[arg(long, default_value_t = 0.3)]
    pub(crate) noise_start: f32,
    /// Parallel rollouts: play K episodes at once with frozen networks and apply their updates
    /// afterwards in episode order (0: one episode at a time with live updates, the paper's
    /// loop). A run is fixed by its seed and K, whatever --threads.
    #[arg(long, default_value_t = 0, value_name = "K")]
    pub(crate) envs: usize,
    /// Threads for the rollouts and the validation matches (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub(crate) threads: usize,
    /// The lower layer's observation: `paper` (eq. 5 with the subgoal), `engage` (the same
    /// with an engagement block per enemy slot: bearing from the reference heading, distance,
    /// both advantages, both sector flags), `team` (the same with the DRL's team block:
    /// intel enemies, centroid, ring slot round the team's focus), `exposure` (the team
    /// layout with a one-step exposure block: per heading, hit or not and hits taken) or
    /// `intent` (the team layout with an intent block: the agents decide nearest to an enemy
    /// first, each seeing the moves of the allies decided before it; docs/hrl.md).
    #[arg(long, value_enum, default_value_t = LowerObs::Paper)]
    pub(crate) lower_obs: LowerObs,
    /// Where the search task's subgoal lies: `paper` (eq. 11, the nearest predicted cluster
    /// centre), `focus` (the agent's ring slot round the intel enemy nearest the team's
    /// centroid, once one is known) or `focus-waypoint` (those search subgoals, and the lower
    /// layer steers by that ring slot whatever the task; docs/hrl.md).
    #[arg(long, default_value = "paper", value_parser = choice_parser::<HrlSubgoals>(HrlSubgoals::ALL.map(HrlSubgoals::name)))]
    pub(crate) subgoals: HrlSubgoals,
    /// Team steps at the start in which only the lower layer's critic learns (for fine-tuning
    /// with --init: the loaded actor is not pulled by a fresh critic).
    #[arg(long, default_value_t = 0, value_name = "STEPS")]
    pub(crate) critic_warmup_steps: u64,
    /// Validation plays through the `hrl` plugin's wall guard (the plugin's default), so that
    /// the exported best point is the best as deployed, not the best of the networks alone.
    #[arg(long)]
    pub(crate) eval_guard: bool,
    /// Hidden layer widths of the lower layer's actor and critic, comma-separated (SPEC §8's
    /// 128,64,32 by default; the upper Q-network keeps them). Recorded in the lower manifest;
    /// the `hrl` plugin builds the network from there. With --init, the model's.
    #[arg(long, value_delimiter = ',', default_values_t = learning::mlp::HIDDEN, value_name = "W,W,…")]
    pub(crate) lower_hidden: Vec<usize>,
}

/// `--lower-obs`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LowerObs {
    /// The paper's lower observation.
    Paper,
    /// With the engagement block.
    Engage,
    /// With the DRL's team block.
    Team,
    /// With the DRL's team block and the one-step exposure block.
    Exposure,
    /// With the DRL's team block and the intent block (agents decide in turn).
    Intent,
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
    cfg.dqn.epsilon_start = a.epsilon_start;
    cfg.maddpg.noise_start = a.noise_start;
    cfg.envs = a.envs;
    cfg.critic_warmup_steps = a.critic_warmup_steps;
    cfg.eval_guard = a.eval_guard;
    cfg.threads = a.threads;
    cfg.lower_layout = match a.lower_obs {
        LowerObs::Paper => LowerLayout::Paper,
        LowerObs::Engage => LowerLayout::Engage,
        LowerObs::Team => LowerLayout::Team,
        LowerObs::Exposure => LowerLayout::Exposure,
        LowerObs::Intent => LowerLayout::Intent,
    };
    cfg.subgoals = a.subgoals;
    cfg.imitation = a.imitation.config();
    cfg.maddpg.heading_bins = a.imitation.heading_bins;
    cfg.maddpg.hidden = a.lower_hidden.clone();
    cfg
}

/// Refuses the combinations of `a` that cannot train: a binned actor or the intent layout
/// with RL (neither gives MADDPG what it needs: a differentiable action, the next state's
/// intent blocks).
pub(crate) fn check_args(a: &HrlArgs) -> Result<()> {
    a.imitation.check_heading_bins()?;
    a.imitation.check_label_twins()?;
    if a.lower_hidden.is_empty() || a.lower_hidden.contains(&0) {
        anyhow::bail!(
            "--lower-hidden {:?}: every layer needs a width of at least 1 (e.g. --lower-hidden 128,64,32)",
            a.lower_hidden
        );
    }
    if a.imitation.teacher_intents && a.lower_obs != LowerObs::Intent {
        anyhow::bail!(
            "--teacher-intents fills the intent blocks of --lower-obs intent; add --lower-obs intent or drop it"
        );
    }
    if a.lower_obs == LowerObs::Intent && !a.imitation.imitation_only {
        anyhow::bail!(
            "--lower-obs intent: the agents decide in turn, so a next state's intent blocks are not known when the critic needs them; train it by imitation only (--imitate NAME --imitation-only)"
        );
    }
    Ok(())
}

/// Runs `arena-train hrl`.
pub fn run_train(a: HrlArgs) -> Result<()> {
    check_args(&a)?;
    let mut cfg = train_config(&a);
    cfg.run.params = a.common.params()?;
    let host = a.common.host();
    let (names, opps) = match &a.curriculum {
        Some(spec) => {
            let (names, c) = Curriculum::parse(spec, a.promote_at)?;
            cfg.curriculum = Some(c);
            opponents(&host, &names.join(","))?
        }
        None => opponents(&host, &a.vs)?,
    };
    cfg.opponent_names = names;
    let teacher = a.imitation.teacher(&host)?;
    let r = train_with(&cfg, &opps, teacher)?;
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
    /// Also measure, on the same matches, how close the model's own choices are to this
    /// teacher's on the states it visits (heading and speed error, task agreement).
    #[arg(long, value_name = "TEACHER")]
    pub(crate) fit_to: Option<String>,
    /// Play the model's commands through the `hrl` plugin's wall guard, as the plugin deploys
    /// it by default (without: the networks alone).
    #[arg(long)]
    pub(crate) guard: bool,
}

/// Runs `arena-train eval-hrl`.
pub fn run_eval(a: EvalHrlArgs) -> Result<()> {
    let c = &a.common;
    let stem = a
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("models/hrl/v{}", c.scale)));
    let mut cfg = HrlTrainConfig::new(c.scale, stem.clone());
    cfg.run.params = c.params()?;
    let man_path = learning::store::manifest_path(&cfg.upper_path());
    let man = learning::store::Manifest::read(&man_path)
        .with_context(|| format!("reading {}", man_path.display()))?;
    man.check_layout_dim(learning::hrl::UPPER_DIM)?;
    let mut l = load_learners(&cfg, &stem)?;
    let (names, opps) = opponents(&c.host(), &a.vs)?;
    // With --fit-to: the model as the `hrl` plugin plays it (guarded as this evaluation is), to
    // watch the teacher's states.
    let student = match &a.fit_to {
        Some(_) => Some(
            arena_train::drl::opponent(
                &c.host(),
                "hrl",
                format!(
                    "model = {:?}\nguard = {}",
                    stem.display().to_string(),
                    a.guard
                ),
            )
            .context("loading the model as the hrl plugin")?,
        ),
        None => None,
    };
    for (name, opp) in names.iter().zip(&opps) {
        let t0 = std::time::Instant::now();
        let r = evaluate_detailed(
            &mut l,
            c.scale,
            cfg.run.params,
            opp,
            c.seed0,
            c.instances,
            a.guard,
        )?;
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
        if let Some(t) = &a.fit_to {
            let params = cfg.run.params;
            crate::common_cli::fit_report(
                c,
                params,
                t,
                name,
                opp,
                student.as_ref(),
                true,
                |teacher| {
                    evaluate_fit(
                        &mut l,
                        c.scale,
                        params,
                        std::slice::from_ref(opp),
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
