//! What both trainers share: the run configuration ([`RunConfig`]), the episode schedule, the
//! validation seeds, the evaluation counts and the learning-curve file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use arena_results::curve::CurvePoint;
use plugins_sdk::{Params, Side};

/// First validation seed; validation seeds are `EVAL_SEED0 ..`, training seeds start at 0.
pub const EVAL_SEED0: u64 = 1_000_000;

/// What every training run has, whichever the trainer: the instances it trains and validates
/// on, its schedule of evaluations and checkpoints, and where it writes.
#[derive(Clone, Debug, PartialEq)]
pub struct RunConfig {
    /// Agents per team.
    pub scale: u32,
    /// Scenario parameters.
    pub params: Params,
    /// Training episodes.
    pub episodes: u64,
    /// Distinct training instances (SPEC §8: 100).
    pub instances: u64,
    /// First training seed.
    pub train_seed0: u64,
    /// Validation instances per opponent and evaluation (each played in both colours).
    pub eval_instances: u64,
    /// Evaluate every this many episodes (0: only at the end).
    pub eval_every: u64,
    /// Learner seed (network initialisation, noise, sampling).
    pub seed: u64,
    /// Team steps between gradient updates (HRL: of the lower layer).
    pub update_every: u64,
    /// Write a checkpoint every this many episodes (0: only at the end).
    pub checkpoint_every: u64,
    /// Where the run writes: the weights path (DRL, `models/drl/v9.safetensors`) or the model
    /// stem (HRL, `models/hrl/v9`); the manifests, the curve and the checkpoint go beside it.
    pub out: PathBuf,
    /// Resume from the checkpoint of `out`.
    pub resume: bool,
    /// The command line, for the manifest.
    pub command: String,
    /// Show a progress bar.
    pub progress: bool,
    /// Ship the networks of the best validation point instead of the last ones.
    pub keep_best: bool,
}

impl RunConfig {
    /// SPEC defaults for scale N (20 validation instances).
    pub fn new(scale: u32, out: PathBuf) -> Self {
        Self {
            scale,
            params: Params::default(),
            episodes: 200,
            instances: 100,
            train_seed0: 0,
            eval_instances: 20,
            eval_every: 20,
            seed: 1,
            update_every: 2,
            checkpoint_every: 20,
            out,
            resume: false,
            command: String::new(),
            progress: false,
            keep_best: true,
        }
    }

    /// Refuses a run that cannot play, and creates the directory of `out`.
    pub fn prepare(&self) -> Result<()> {
        if self.scale == 0 {
            bail!("--scale must be at least 1");
        }
        if let Some(dir) = self.out.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        Ok(())
    }

    /// The learner's colour in episode `ep`: blue on even episodes, red on odd ones.
    pub fn side(ep: u64) -> Side {
        if ep.is_multiple_of(2) {
            Side::Blue
        } else {
            Side::Red
        }
    }

    /// Whether the run evaluates after `episodes` episodes (`last`: the run's final one).
    pub fn evaluates_after(&self, episodes: u64, last: bool) -> bool {
        last || (self.eval_every > 0 && episodes.is_multiple_of(self.eval_every))
    }

    /// Whether the run writes a checkpoint after `episodes` episodes (`last`: the final one).
    pub fn checkpoints_after(&self, episodes: u64, last: bool) -> bool {
        last || (self.checkpoint_every > 0 && episodes.is_multiple_of(self.checkpoint_every))
    }

    /// The first and last training seed (for the manifest).
    pub fn train_seeds(&self) -> [u64; 2] {
        [
            self.train_seed0,
            self.train_seed0 + self.instances.max(1) - 1,
        ]
    }

    /// The first and last validation seed (for the manifest).
    pub fn eval_seeds(&self) -> [u64; 2] {
        [EVAL_SEED0, EVAL_SEED0 + self.eval_instances.max(1) - 1]
    }

    /// The progress bar of the run (hidden without [`RunConfig::progress`]), at `position`
    /// episodes; `extra` goes between the count and the message.
    pub fn progress_bar(&self, position: u64, extra: &str) -> indicatif::ProgressBar {
        if !self.progress {
            return indicatif::ProgressBar::hidden();
        }
        let b = indicatif::ProgressBar::new(self.episodes);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} episodes {extra}{{msg}}"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_position(position);
        b
    }
}

/// The training schedule: episode `ep` against a mix of `k` opponents over `instances`
/// instances plays (opponent index, instance index) = (⌊ep/2⌋ mod k, ⌊ep/(2k)⌋ mod instances);
/// the colour is blue on even episodes ([`RunConfig::side`]).
pub fn schedule(ep: u64, k: u64, instances: u64) -> (usize, u64) {
    let k = k.max(1);
    (((ep / 2) % k) as usize, (ep / (2 * k)) % instances.max(1))
}

/// Counts of a detailed evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EvalCounts {
    /// Matches played.
    pub matches: u64,
    /// Learner wins.
    pub wins: u64,
    /// Draws.
    pub draws: u64,
    /// Learner losses.
    pub losses: u64,
}

impl EvalCounts {
    /// Counts one match of result +1 (win), 0 (draw) or −1 (loss).
    pub fn add(&mut self, result: f64) {
        self.matches += 1;
        match result {
            r if r > 0.0 => self.wins += 1,
            r if r < 0.0 => self.losses += 1,
            _ => self.draws += 1,
        }
    }
}

impl std::fmt::Display for EvalCounts {
    /// `N matches, W wins, D draws, L losses, win rate x% (draws ½: y%)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.matches.max(1) as f64;
        write!(
            f,
            "{} matches, {} wins, {} draws, {} losses, win rate {:.1}% (draws ½: {:.1}%)",
            self.matches,
            self.wins,
            self.draws,
            self.losses,
            100.0 * self.wins as f64 / n,
            100.0 * (self.wins as f64 + 0.5 * self.draws as f64) / n
        )
    }
}

/// Writes the learning-curve CSV ([`arena_results::curve`]); with two or more opponents in
/// `names` each row ends with one `win_rate_<name>` column per opponent, from `per_opponent`.
pub fn write_curve(
    path: &Path,
    curve: &[CurvePoint],
    names: &[String],
    per_opponent: &[Vec<f64>],
) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let split: &[String] = if names.len() > 1 { names } else { &[] };
    arena_results::curve::write(f, curve, split, per_opponent)
        .with_context(|| format!("writing {}", path.display()))
}
