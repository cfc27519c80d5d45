//! The arguments both trainers (`drl`, `hrl`) and both evaluations (`eval-drl`, `eval-hrl`)
//! share, each defined once and flattened into the subcommands.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plugins_sdk::Params;

use arena_host::plugin::PluginHost;
use arena_train::common::RunConfig;

/// Arguments of every training run (`arena-train drl`, `arena-train hrl`).
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct CommonTrainArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    pub scale: u32,
    /// Training episodes (matches of up to T steps).
    #[arg(long, default_value_t = 200)]
    pub episodes: u64,
    /// Distinct training instances (seeds train-seed0 ..).
    #[arg(long, default_value_t = 100)]
    pub instances: u64,
    /// First training seed.
    #[arg(long, default_value_t = 0)]
    pub train_seed0: u64,
    /// Evaluate every this many episodes (0: only at the end).
    #[arg(long, default_value_t = 20)]
    pub eval_every: u64,
    /// Checkpoint every this many episodes (0: only at the end).
    #[arg(long, default_value_t = 20)]
    pub checkpoint_every: u64,
    /// Learner seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Team steps between gradient updates (HRL: of the lower layer).
    #[arg(long, default_value_t = 2)]
    pub update_every: u64,
    /// Resume from the checkpoint of --out.
    #[arg(long)]
    pub resume: bool,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    pub plugin_dir: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Ship the last networks instead of those of the best validation point.
    #[arg(long)]
    pub keep_last: bool,
    /// Scenario parameter overrides (TOML, any subset of SPEC's, as `arena match --config`
    /// takes them), for training and validation, e.g. `configs/params/authors.toml` (the
    /// authors' rules).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

impl CommonTrainArgs {
    /// The run these arguments describe, writing to `out` with `eval_instances` validation
    /// instances (the trainers' defaults differ) and the process's command line.
    pub fn run_config(&self, out: PathBuf, eval_instances: u64) -> RunConfig {
        RunConfig {
            episodes: self.episodes,
            instances: self.instances,
            train_seed0: self.train_seed0,
            eval_instances,
            eval_every: self.eval_every,
            seed: self.seed,
            update_every: self.update_every,
            checkpoint_every: self.checkpoint_every,
            resume: self.resume,
            command: std::env::args().collect::<Vec<_>>().join(" "),
            progress: !self.quiet,
            keep_best: !self.keep_last,
            ..RunConfig::new(self.scale, out)
        }
    }

    /// The parameters in force: SPEC's, or `--params` over them.
    pub fn params(&self) -> Result<Params> {
        params_from(self.params.as_deref())
    }

    /// The plugin host, `--plugin-dir` searched first.
    pub fn host(&self) -> PluginHost {
        host(self.plugin_dir.clone())
    }
}

/// Arguments of every evaluation on test seeds (`arena-train eval-drl`, `arena-train eval-hrl`).
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct CommonEvalArgs {
    /// Agents per team N.
    #[arg(long, default_value_t = 9)]
    pub scale: u32,
    /// Test instances, each played in both colours.
    #[arg(long, default_value_t = 100)]
    pub instances: u64,
    /// First test seed (default 2 000 000: disjoint from the training seeds and from the
    /// validation seeds 1 000 000 .. that choose the shipped weights).
    #[arg(long, default_value_t = 2_000_000)]
    pub seed0: u64,
    /// Extra plugin directory (searched first).
    #[arg(long, value_name = "DIR")]
    pub plugin_dir: Option<PathBuf>,
    /// Scenario parameter overrides (TOML, any subset of SPEC's), e.g.
    /// `configs/params/authors.toml`.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// With --fit-to: the standard deviation of the offset the third twin sees every enemy
    /// position moved by, m (how much the teacher's choice changes between states a learner can
    /// hardly tell apart; the smallest sensor noise of Fig. 5_0 by default).
    #[arg(long, default_value_t = 0.01, value_name = "M", value_parser = jitter_metres)]
    pub fit_jitter: f32,
    /// With --fit-to: one line of the teacher's configuration (TOML `key = value`, as
    /// `--teacher-config`), repeatable, e.g. `--fit-to heuristic --fit-config smooth=8`.
    #[arg(long, value_name = "KEY=VALUE")]
    pub fit_config: Vec<String>,
}

/// A jitter in metres, 0 to 100 (`--fit-jitter`, `--label-jitter`).
fn jitter_metres(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(m) if (0.0..=100.0).contains(&m) => Ok(m),
        Ok(m) => Err(format!("{m} m: give a jitter from 0 to 100 m")),
        Err(_) => Err(format!("{s:?} is not a number of metres")),
    }
}

impl CommonEvalArgs {
    /// The parameters in force: SPEC's, or `--params` over them.
    pub fn params(&self) -> Result<Params> {
        params_from(self.params.as_deref())
    }

    /// The plugin host, `--plugin-dir` searched first.
    pub fn host(&self) -> PluginHost {
        host(self.plugin_dir.clone())
    }
}

/// SPEC's parameters, or those of the TOML file at `path` over them.
fn params_from(path: Option<&Path>) -> Result<Params> {
    match path {
        None => Ok(Params::default()),
        Some(p) => arena_world::load_params(p)
            .with_context(|| format!("loading parameters from {}", p.display())),
    }
}

fn host(dir: Option<PathBuf>) -> PluginHost {
    let mut host = PluginHost::default();
    if let Some(d) = dir {
        host.prepend(d);
    }
    host
}

/// The imitation warm start's arguments (`arena-train drl`, `arena-train hrl`).
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct ImitationArgs {
    /// Imitation warm start (DAgger) from this teacher (`heuristic`, any plugin name): the
    /// learner's networks regressed onto the teacher run for the learner's own side
    /// (docs/hrl.md, docs/learning.md).
    #[arg(long, value_name = "TEACHER")]
    pub imitate: Option<String>,
    /// One line of the teacher's configuration (TOML `key = value`, as `arena match
    /// --blue-config` takes it), repeatable, e.g. `--imitate hrl --teacher-config shield=true
    /// --teacher-config 'model="models/hrl/clone/v9"'`: that model with its safety shield
    /// (needs --imitate).
    #[arg(long, value_name = "KEY=VALUE", requires = "imitate")]
    pub teacher_config: Vec<String>,
    /// DAgger episodes: β (the chance an agent executes the teacher's action) decays 1 → 0
    /// over them, and the actor learns only by imitation during them.
    #[arg(long, default_value_t = 300)]
    pub dagger_episodes: u64,
    /// Weight λ of the imitation term when RL fine-tuning starts (it fades linearly to 0).
    #[arg(long, default_value_t = 1.0)]
    pub imitation_weight: f32,
    /// RL episodes over which the imitation weight fades to 0.
    #[arg(long, default_value_t = 1000)]
    pub imitation_fade_episodes: u64,
    /// Imitation only (pure DAgger): after the β schedule the teacher keeps labelling and the
    /// actor keeps learning only by imitation, with no RL fine-tuning (needs --imitate).
    #[arg(long, requires = "imitate")]
    pub imitation_only: bool,
    /// Imitation mini-batches of the (lower) actor at each of its update points: more fitting
    /// per labelled state (1: one, as the shipped models were trained).
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub imitation_steps: u32,
    /// The share of each imitation mini-batch of the (lower) actor drawn from the labelled
    /// states in contact (an enemy in the agent's view), kept apart (0: drawn from all states
    /// alike, as the shipped models were trained; 0 ≤ F ≤ 1).
    #[arg(long, default_value_t = 0.0, value_name = "F", value_parser = unit_fraction)]
    pub engaged_share: f32,
    /// HRL: in contact, keep a lower-layer label only when the teacher's declared task (and,
    /// for chase and support, its subgoal) is the learner's own (needs --imitate).
    #[arg(long, requires = "imitate")]
    pub consistent_labels: bool,
    /// HRL: in contact, label the heading nearest the waypoint direction among those the
    /// one-step enemy model scores as the teacher's own (needs --imitate).
    #[arg(long, requires = "imitate")]
    pub canonical_labels: bool,
    /// The (lower) actor's heading as a distribution over this many bins, trained by
    /// cross-entropy on the teacher's heading and played at its mode, so that a teacher choosing
    /// between two moves is not averaged into the one between them (`learning::heading_bins`;
    /// 0: the paper's continuous actor). Needs --imitation-only.
    #[arg(long, default_value_t = 0, value_name = "B")]
    pub heading_bins: usize,
    /// HRL with `--lower-obs intent`: in training, the intent block holds the teacher's moves
    /// for the allies decided before the agent (teacher forcing), the moves its label assumes,
    /// instead of the executed ones (needs --imitate).
    #[arg(long, requires = "imitate")]
    pub teacher_intents: bool,
    /// Labelled samples kept per layer, the aggregated data set the imitation mini-batches are
    /// drawn from (oldest dropped first; 200 000 as the shipped models were trained, about the
    /// last 200 episodes at V5). At least the mini-batch (128).
    #[arg(long, default_value_t = 200_000, value_name = "N", value_parser = clap::value_parser!(u64).range(128..=50_000_000))]
    pub imitation_buffer: u64,
    /// The factor of the (lower) actor's imitation learning rate at the run's last episode,
    /// falling linearly from 1 at the first, e.g. 0.1 (1: constant, as the shipped models were
    /// trained; 0 < F ≤ 1).
    #[arg(long, default_value_t = 1.0, value_name = "F", value_parser = lr_factor)]
    pub imitation_lr_end: f32,
    /// HRL with --heading-bins: this many twins of the teacher (other seeds), each shown the
    /// enemies --label-jitter off, label every state too, and the binned actor learns the
    /// mixture of their headings and the teacher's (0: the teacher's heading alone).
    #[arg(long, default_value_t = 0, value_name = "K", value_parser = clap::value_parser!(u16).range(0..=16))]
    pub label_twins: u16,
    /// The standard deviation of the enemy-position offset the label twins are shown, m (10 cm
    /// by default: of 1, 5, 10 and 20 cm the one measured best, docs/results.md).
    #[arg(long, default_value_t = 0.1, value_name = "M", value_parser = jitter_metres)]
    pub label_jitter: f32,
}

impl ImitationArgs {
    /// The teacher `--imitate` names, loaded from `host` (`None` without `--imitate`).
    pub fn teacher(&self, host: &PluginHost) -> anyhow::Result<Option<arena_host::game::Entrant>> {
        self.imitate
            .as_ref()
            .map(|t| {
                arena_train::drl::opponent(host, t, self.teacher_config.join("\n"))
                    .with_context(|| format!("loading the teacher {t:?}"))
            })
            .transpose()
    }

    /// Refuses `--heading-bins` where it cannot work: a width no binned actor has, or a run
    /// that would update the actor by RL (a binned actor's mode has no gradient).
    pub fn check_heading_bins(&self) -> anyhow::Result<()> {
        let bins = self.heading_bins;
        if bins == 0 {
            return Ok(());
        }
        let (lo, hi) = (
            learning::heading_bins::MIN_BINS,
            learning::heading_bins::MAX_BINS,
        );
        if !(lo..=hi).contains(&bins) {
            anyhow::bail!(
                "--heading-bins {bins}: use 0 (the continuous actor) or {lo} to {hi} bins"
            );
        }
        if !self.imitation_only {
            anyhow::bail!(
                "--heading-bins {bins}: a binned actor learns by imitation only; add --imitate NAME --imitation-only, or drop --heading-bins"
            );
        }
        Ok(())
    }

    /// Refuses `--label-twins` where its labels would be thrown away: without a teacher or
    /// without a binned actor (a continuous actor learns one heading per state).
    pub fn check_label_twins(&self) -> anyhow::Result<()> {
        let k = self.label_twins;
        if k == 0 {
            return Ok(());
        }
        if self.imitate.is_none() {
            anyhow::bail!("--label-twins {k}: the twins are the teacher's; add --imitate NAME");
        }
        if self.heading_bins == 0 {
            anyhow::bail!(
                "--label-twins {k}: only a binned actor learns the spread of several headings; add --heading-bins B (e.g. 32) and --imitation-only, or drop --label-twins"
            );
        }
        Ok(())
    }

    /// The imitation configuration these arguments ask for (`None` without `--imitate`).
    pub fn config(&self) -> Option<arena_train::imitation::ImitationConfig> {
        self.imitate.as_ref().map(|t| {
            // The label names the teacher's configuration too.
            let teacher = if self.teacher_config.is_empty() {
                t.clone()
            } else {
                format!("{t} [{}]", self.teacher_config.join("; "))
            };
            let mut im = arena_train::imitation::ImitationConfig::new(&teacher);
            im.dagger_episodes = self.dagger_episodes;
            im.weight = self.imitation_weight;
            im.fade_episodes = self.imitation_fade_episodes;
            im.only = self.imitation_only;
            im.lower_steps = self.imitation_steps;
            im.engaged_share = self.engaged_share;
            im.consistent = self.consistent_labels;
            im.canonical = self.canonical_labels;
            im.teacher_intents = self.teacher_intents;
            im.buffer = self.imitation_buffer as usize;
            im.lr_end = self.imitation_lr_end;
            im.label_twins = usize::from(self.label_twins);
            im.label_jitter = self.label_jitter;
            im
        })
    }
}

/// A learning-rate factor in (0, 1] (`--imitation-lr-end`).
fn lr_factor(s: &str) -> Result<f32, String> {
    let f: f32 = s
        .parse()
        .map_err(|_| format!("{s:?} is not a number: give a factor from 0 (excluded) to 1"))?;
    if f > 0.0 && f <= 1.0 {
        Ok(f)
    } else {
        Err(format!(
            "{f} is not a learning-rate factor: give a number above 0 and at most 1"
        ))
    }
}

/// A fraction in [0, 1] (`--engaged-share`).
fn unit_fraction(s: &str) -> Result<f32, String> {
    let f: f32 = s
        .parse()
        .map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if (0.0..=1.0).contains(&f) {
        Ok(f)
    } else {
        Err(format!("{f} is not a share: give a number from 0 to 1"))
    }
}

/// `--fit-to TEACHER` of an evaluation against `opp` (named `name`): loads the teacher, measures
/// the model's fit with `fit` and the teacher's disagreement with itself on the same instances,
/// and, given the model as its plugin plays it (`student`), the model's fit on the teacher's
/// states; prints them all ([`print_fit`]).
#[allow(clippy::too_many_arguments)]
pub fn fit_report(
    c: &CommonEvalArgs,
    params: plugins_sdk::Params,
    teacher: &str,
    name: &str,
    opp: &arena_host::game::Entrant,
    student: Option<&arena_host::game::Entrant>,
    tasks: bool,
    fit: impl FnOnce(&arena_host::game::Entrant) -> anyhow::Result<arena_train::imitation::FitStats>,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let t = arena_train::drl::opponent(&c.host(), teacher, c.fit_config.join("\n"))
        .with_context(|| format!("loading the teacher {teacher:?}"))?;
    let f = fit(&t)?;
    use arena_train::imitation::Twin;
    let (twins, labels): (Vec<Twin>, Vec<String>) = [
        (Twin::Seed, "against itself with another seed".to_string()),
        (
            Twin::Memoryless,
            "against itself created afresh every step (no memory)".to_string(),
        ),
        (
            Twin::Jitter(c.fit_jitter),
            format!(
                "against itself shown the enemies {} cm off (σ)",
                100.0 * c.fit_jitter
            ),
        ),
    ]
    .into_iter()
    .chain(student.map(|s| {
        (
            Twin::Student(s.clone()),
            "against the model (as its plugin plays it)".to_string(),
        )
    }))
    .unzip();
    let noise = arena_train::imitation::teacher_noise(
        &t,
        opp,
        c.scale,
        params,
        c.seed0,
        c.instances,
        &twins,
    )?;
    let floors: Vec<(String, arena_train::imitation::FitStats)> =
        labels.into_iter().zip(noise).collect();
    print_fit(teacher, name, &floors, &f, tasks);
    Ok(())
}

/// Prints what `--fit-to` measured against opponent `name`: the teacher's disagreement with
/// its twins on its own states (`floors`: whom it is compared with, its [`FitStats`]; the first,
/// itself with another seed, is the floor a stochastic teacher leaves) and the model's fit to it on its
/// own states (`fit`), with the upper layer's task agreement when `tasks` (HRL).
pub fn print_fit(
    teacher: &str,
    name: &str,
    floors: &[(String, arena_train::imitation::FitStats)],
    fit: &arena_train::imitation::FitStats,
    tasks: bool,
) {
    let line = |f: &arena_train::imitation::FitStats| {
        format!(
            "heading error {:.1}° (within 30°: {:.1}%; {:.1}° over the {:.1}% with an enemy in view), speed error {:.3} m/s",
            f.heading_err_deg(),
            100.0 * f.heading_close(),
            f.engaged_heading_err_deg(),
            100.0 * f.engaged_share(),
            f.speed_err()
        )
    };
    for (label, noise) in floors {
        println!(
            "  {teacher} {label} vs {name} (its own states): {}",
            line(noise)
        );
    }
    let upper = if tasks {
        format!(
            ", task agreement {:.1}% of {} decisions, teacher's task masked in {:.1}%",
            100.0 * fit.agreement(),
            fit.decisions,
            100.0 * fit.infeasible_rate()
        )
    } else {
        String::new()
    };
    println!(
        "  fit to {teacher} vs {name}: {} agent-steps, {}{upper}",
        fit.steps,
        line(fit)
    );
}

/// The parser of a choice among `names` (listed by `--help` and in errors), each parsed by
/// `T`'s own `FromStr` (`--goal`, `--features`, `--action`, `--subgoals`).
pub(crate) fn choice_parser<T>(
    names: impl IntoIterator<Item = &'static str>,
) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr<Err = String> + Clone + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}
