//! Saving and loading networks: safetensors weights (burn-store) plus a JSON manifest that says
//! what the weights are (algorithm, observation layout, shapes) and how they were made (scale,
//! opponent, seeds, steps, git commit, wall time).

use std::path::{Path, PathBuf};

use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::Device;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::mlp::Mlp;
use crate::obs::{OBS_DIM, OBS_LAYOUT_VERSION};

/// Why a model could not be saved or loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StoreError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        source: std::io::Error,
    },
    /// The manifest is not valid JSON of the expected shape.
    #[error("{path}: not a valid model manifest: {source}")]
    Manifest {
        /// The file.
        path: PathBuf,
        /// What happened.
        source: serde_json::Error,
    },
    /// The weights could not be read or written as safetensors.
    #[error("{what}: safetensors error: {message}")]
    Weights {
        /// The file or buffer.
        what: String,
        /// What happened.
        message: String,
    },
    /// The model was trained for another observation layout.
    #[error(
        "the model uses observation layout v{found} ({found_dim} floats) but this build encodes v{expected} ({expected_dim} floats); retrain it (see README, \"Retraining\")"
    )]
    Layout {
        /// Layout of the model.
        found: u32,
        /// Its observation width.
        found_dim: usize,
        /// Layout of this build.
        expected: u32,
        /// Width of this build.
        expected_dim: usize,
    },
}

/// What a saved model is and how it was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// `"maddpg"` or `"dqn"`.
    pub algorithm: String,
    /// What the weights file holds (`"actor"`, `"critic"`, `"q"`).
    pub network: String,
    /// [`OBS_LAYOUT_VERSION`] at training time.
    pub obs_layout_version: u32,
    /// Input width.
    pub input_dim: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Output width.
    pub output_dim: usize,
    /// Team size N it was trained at.
    pub scale: u32,
    /// The opponent it was trained against (plugin name and configuration).
    pub opponent: String,
    /// Learner seed.
    pub seed: u64,
    /// Training instance seeds, `[first, last]` inclusive.
    pub train_seeds: [u64; 2],
    /// Validation instance seeds, `[first, last]` inclusive (disjoint from the training seeds).
    pub eval_seeds: [u64; 2],
    /// Training episodes after which these weights were taken (the best validation point when
    /// the trainer keeps the best).
    pub episodes: u64,
    /// Environment (team) steps of the whole run.
    pub env_steps: u64,
    /// Gradient updates of the whole run.
    pub updates: u64,
    /// `git rev-parse HEAD` of the tree that trained it (`"unknown"` outside git).
    pub git_commit: String,
    /// Training wall time, s.
    pub wall_time_s: f64,
    /// The command line that produced it.
    pub command: String,
    /// Validation win rate (draws ½) of these weights, if evaluated.
    pub eval_win_rate: Option<f64>,
    /// The DRL actor's goal slot ([`crate::drl::DrlGoal`]); absent (the paper's
    /// [`crate::drl::DrlGoal::Enemy`]) in manifests written before it existed and in the HRL's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drl_goal: Option<crate::drl::DrlGoal>,
    /// The DRL actor's feature set ([`crate::drl::DrlFeatures`]); absent (the paper's
    /// [`crate::drl::DrlFeatures::Base`]) in manifests written before it existed and in the HRL's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drl_features: Option<crate::drl::DrlFeatures>,
    /// The DRL actor's heading reference ([`crate::drl::DrlAction`]); absent (the paper's
    /// [`crate::drl::DrlAction::Own`]) in manifests written before it existed and in the HRL's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drl_action: Option<crate::drl::DrlAction>,
    /// The HRL's subgoal rule ([`crate::hrl::HrlSubgoals`]), in its lower manifest; absent (the
    /// paper's [`crate::hrl::HrlSubgoals::Paper`]) in manifests written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hrl_subgoals: Option<crate::hrl::HrlSubgoals>,
}

impl Manifest {
    /// Refuses a model made for another observation layout.
    pub fn check_layout(&self) -> Result<(), StoreError> {
        self.check_layout_dim(OBS_DIM)
    }

    /// Refuses a model made for another observation layout or an input of another width than
    /// `expected_dim` (the HRL layers add fields to the base observation).
    pub fn check_layout_dim(&self, expected_dim: usize) -> Result<(), StoreError> {
        if self.obs_layout_version != OBS_LAYOUT_VERSION || self.input_dim != expected_dim {
            return Err(StoreError::Layout {
                found: self.obs_layout_version,
                found_dim: self.input_dim,
                expected: OBS_LAYOUT_VERSION,
                expected_dim,
            });
        }
        Ok(())
    }

    /// The DRL actor input these weights were trained for (absent fields: the paper's).
    pub fn drl_input(&self) -> crate::drl::DrlInput {
        crate::drl::DrlInput {
            goal: self.drl_goal.unwrap_or_default(),
            features: self.drl_features.unwrap_or_default(),
            action: self.drl_action.unwrap_or_default(),
        }
    }

    /// Reads a manifest file.
    pub fn read(path: &Path) -> Result<Manifest, StoreError> {
        let text = std::fs::read_to_string(path).map_err(|source| StoreError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses manifest text (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Manifest, StoreError> {
        serde_json::from_str(text).map_err(|source| StoreError::Manifest {
            path: path.to_owned(),
            source,
        })
    }

    /// Writes it as pretty JSON.
    pub fn write(&self, path: &Path) -> Result<(), StoreError> {
        let text = serde_json::to_string_pretty(self).map_err(|source| StoreError::Manifest {
            path: path.to_owned(),
            source,
        })?;
        std::fs::write(path, text + "\n").map_err(|source| StoreError::Io {
            path: path.to_owned(),
            source,
        })
    }
}

/// The rule sets the `hrl` and `drl` plugins ship models for (their `rules` key): SPEC's (the
/// default) and the authors' (`configs/params/authors.toml`, models under `models/*/authors/`).
pub const MODEL_RULES: [&str; 2] = ["spec", "authors"];

/// The rule set a `plugin`'s `rules` key names (SPEC's when absent); any other value is refused
/// with the two it may take.
pub fn model_rules<'a>(plugin: &str, rules: Option<&'a str>) -> Result<&'a str, String> {
    let rules = rules.unwrap_or(MODEL_RULES[0]);
    if MODEL_RULES.contains(&rules) {
        Ok(rules)
    } else {
        Err(format!(
            "{plugin}: unknown rules {rules:?}; use rules = \"spec\" (SPEC's, the default) or \"authors\" (models trained under configs/params/authors.toml)"
        ))
    }
}

/// The manifest path that goes with a weights path: `x.safetensors` → `x.json`.
pub fn manifest_path(weights: &Path) -> PathBuf {
    weights.with_extension("json")
}

/// Writes `net`'s weights as safetensors.
pub fn save_weights(net: &Mlp, path: &Path) -> Result<(), StoreError> {
    let mut store = SafetensorsStore::from_file(path).overwrite(true);
    net.save_into(&mut store).map_err(|e| StoreError::Weights {
        what: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The weights of `net` as safetensors bytes.
pub fn weights_bytes(net: &Mlp) -> Result<Vec<u8>, StoreError> {
    let mut store = SafetensorsStore::from_bytes(None);
    net.save_into(&mut store).map_err(|e| StoreError::Weights {
        what: "buffer".into(),
        message: e.to_string(),
    })?;
    store.get_bytes().map_err(|e| StoreError::Weights {
        what: "buffer".into(),
        message: e.to_string(),
    })
}

fn template(input: usize, hidden: &[usize], output: usize, device: &Device) -> Mlp {
    Mlp::new(
        input,
        hidden,
        output,
        device,
        &mut ChaCha8Rng::seed_from_u64(0),
    )
}

/// Loads a network of the given shape from a safetensors file onto `device`.
pub fn load_weights(
    path: &Path,
    input: usize,
    hidden: &[usize],
    output: usize,
    device: &Device,
) -> Result<Mlp, StoreError> {
    let bytes = std::fs::read(path).map_err(|source| StoreError::Io {
        path: path.to_owned(),
        source,
    })?;
    load_weights_bytes(
        &bytes,
        &path.display().to_string(),
        input,
        hidden,
        output,
        device,
    )
}

/// Loads a network of the given shape from safetensors bytes (`what` names them in errors).
pub fn load_weights_bytes(
    bytes: &[u8],
    what: &str,
    input: usize,
    hidden: &[usize],
    output: usize,
    device: &Device,
) -> Result<Mlp, StoreError> {
    let mut net = template(input, hidden, output, device);
    let mut store = SafetensorsStore::from_bytes(Some(bytes.to_vec()));
    let result = net.load_from(&mut store).map_err(|e| StoreError::Weights {
        what: what.to_owned(),
        message: e.to_string(),
    })?;
    if !result.errors.is_empty() || !result.missing.is_empty() {
        return Err(StoreError::Weights {
            what: what.to_owned(),
            message: format!(
                "does not fit a {input}→{hidden:?}→{output} network: {:?} {:?}",
                result.errors, result.missing
            ),
        });
    }
    Ok(net)
}

/// `git rev-parse HEAD` in the current directory, or `"unknown"`.
pub fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mlp::{HIDDEN, Head, rows, to_vec};

    #[test]
    fn round_trip_is_bit_exact() {
        let dev = Device::flex();
        let net = Mlp::new(
            OBS_DIM,
            &HIDDEN,
            2,
            &dev,
            &mut ChaCha8Rng::seed_from_u64(42),
        );
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("actor.safetensors");
        save_weights(&net, &path).expect("save");
        let back = load_weights(&path, OBS_DIM, &HIDDEN, 2, &dev).expect("load");
        let (a, b) = (net.flat_params(), back.flat_params());
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            let xb: Vec<u32> = x.iter().map(|v| v.to_bits()).collect();
            let yb: Vec<u32> = y.iter().map(|v| v.to_bits()).collect();
            assert_eq!(xb, yb);
        }
        let input: Vec<f32> = (0..3 * OBS_DIM).map(|i| (i as f32 * 0.37).sin()).collect();
        let ya = to_vec(net.forward(rows(input.clone(), 3, OBS_DIM, &dev), Head::Tanh));
        let yb = to_vec(back.forward(rows(input, 3, OBS_DIM, &dev), Head::Tanh));
        assert_eq!(ya, yb);
        // In-memory bytes load the same.
        let bytes = weights_bytes(&net).expect("bytes");
        let mem = load_weights_bytes(&bytes, "mem", OBS_DIM, &HIDDEN, 2, &dev).expect("load bytes");
        assert_eq!(mem.flat_params(), a);
    }

    #[test]
    fn wrong_shape_is_refused() {
        let dev = Device::flex();
        let net = Mlp::new(4, &[8], 2, &dev, &mut ChaCha8Rng::seed_from_u64(1));
        let bytes = weights_bytes(&net).expect("bytes");
        assert!(load_weights_bytes(&bytes, "mem", 5, &[8], 2, &dev).is_err());
    }

    #[test]
    fn manifest_round_trip_and_layout_check() {
        let m = Manifest {
            algorithm: "maddpg".into(),
            network: "actor".into(),
            obs_layout_version: OBS_LAYOUT_VERSION,
            input_dim: OBS_DIM,
            hidden: HIDDEN.to_vec(),
            output_dim: 2,
            scale: 9,
            opponent: "rush".into(),
            seed: 1,
            train_seeds: [0, 99],
            eval_seeds: [1_000_000, 1_000_019],
            episodes: 3,
            env_steps: 900,
            updates: 800,
            git_commit: "abc".into(),
            wall_time_s: 1.5,
            command: "arena-train drl".into(),
            eval_win_rate: Some(0.5),
            drl_goal: Some(crate::drl::DrlGoal::Waypoint),
            drl_features: None,
            drl_action: None,
            hrl_subgoals: None,
        };
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("m.json");
        m.write(&p).expect("write");
        let back = Manifest::read(&p).expect("read");
        assert_eq!(back, m);
        assert!(back.check_layout().is_ok());
        // A manifest from before `drl_goal` existed reads as the paper's goal slot.
        let text = std::fs::read_to_string(&p).expect("text");
        let without: String = text
            .lines()
            .filter(|l| !l.contains("drl_goal"))
            .collect::<Vec<_>>()
            .join("\n")
            .replace("\"eval_win_rate\": 0.5,", "\"eval_win_rate\": 0.5");
        let older = Manifest::parse(&without, &p).expect("an older manifest parses");
        assert_eq!(older.drl_goal, None);
        assert_eq!(older.drl_input(), crate::drl::DrlInput::default());
        let team = Manifest {
            drl_features: Some(crate::drl::DrlFeatures::Team),
            drl_action: Some(crate::drl::DrlAction::Goal),
            ..m.clone()
        };
        team.write(&p).expect("write");
        let back = Manifest::read(&p).expect("read");
        assert_eq!(back.drl_input().features, crate::drl::DrlFeatures::Team);
        assert_eq!(back.drl_input().goal, crate::drl::DrlGoal::Waypoint);
        assert_eq!(back.drl_input().action, crate::drl::DrlAction::Goal);
        let old = Manifest {
            obs_layout_version: 0,
            ..m
        };
        let err = old
            .check_layout()
            .expect_err("old layout refused")
            .to_string();
        assert!(err.contains("retrain"), "{err}");
    }
}
