//! The exported actor: a JSON manifest describing a stack of dense layers whose weights sit in a
//! safetensors file, and its forward pass.
//!
//! The manifest (`policy.json` beside `policy.safetensors`):
//!
//! ```json
//! {
//!   "format": "swarm-arena-mlp",
//!   "format_version": 1,
//!   "obs_layout_version": 1,
//!   "input_dim": 85,
//!   "output_dim": 2,
//!   "activation": "relu",
//!   "output_activation": "tanh",
//!   "layers": [
//!     {"weight": "layers.0.weight", "bias": "layers.0.bias", "shape": [32, 85]},
//!     {"weight": "layers.1.weight", "bias": "layers.1.bias", "shape": [2, 32]}
//!   ]
//! }
//! ```
//!
//! Each layer is `y = W·x + b` with `W` of shape `[out, in]` (PyTorch's `nn.Linear` layout) and
//! `b` of shape `[out]`, both `float32`; `activation` (`relu`, `tanh` or `identity`) follows every
//! layer but the last, `output_activation` (`tanh` or `identity`) the last. The input is the
//! observation of [`learning::obs`] (`obs_layout_version` must be
//! [`learning::obs::OBS_LAYOUT_VERSION`], `input_dim` [`learning::obs::OBS_DIM`]); the two
//! outputs are the actor's `u` of [`learning::action::to_command`], clamped to [−1, 1] there.
//!
//! The forward pass accumulates each output in `float32`, bias first, then the products in input
//! order, with no fused multiply-add, so a numpy loop doing the same gives the same bits.

use std::path::{Path, PathBuf};

use learning::obs::{OBS_DIM, OBS_LAYOUT_VERSION};
use safetensors::{Dtype, SafeTensors};
use serde::{Deserialize, Serialize};

/// The manifest's `format` value.
pub const FORMAT: &str = "swarm-arena-mlp";
/// The manifest format version this build reads.
pub const FORMAT_VERSION: u32 = 1;
/// Outputs per agent (speed and relative heading): the actor's action width.
pub use learning::action::ACTION_DIM as OUTPUT_DIM;

/// Why a model could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        source: std::io::Error,
    },
    /// The manifest is not valid JSON of the expected shape.
    #[error(
        "{path}: not a valid mlp manifest ({source}); see docs/python.md, \"Export to a plugin\""
    )]
    Manifest {
        /// The file.
        path: PathBuf,
        /// What happened.
        source: serde_json::Error,
    },
    /// The weights file is not valid safetensors.
    #[error("{path}: not a valid safetensors file: {message}")]
    Weights {
        /// The file.
        path: PathBuf,
        /// What happened.
        message: String,
    },
    /// The manifest and the weights do not describe a usable actor.
    #[error("{path}: incompatible model: {message}")]
    Incompatible {
        /// The manifest or weights file.
        path: PathBuf,
        /// What is wrong and how to fix it.
        message: String,
    },
}

/// An activation function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// max(x, 0).
    Relu,
    /// tanh(x).
    Tanh,
    /// x.
    Identity,
}

impl Activation {
    #[inline]
    fn apply(self, x: f32) -> f32 {
        match self {
            Activation::Relu => x.max(0.0),
            Activation::Tanh => x.tanh(),
            Activation::Identity => x,
        }
    }
}

/// One dense layer in the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerSpec {
    /// Name of the weight tensor (`[out, in]`).
    pub weight: String,
    /// Name of the bias tensor (`[out]`).
    pub bias: String,
    /// `[out, in]`.
    pub shape: [usize; 2],
}

/// The JSON manifest of an exported actor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Must be [`FORMAT`].
    pub format: String,
    /// Must be [`FORMAT_VERSION`].
    pub format_version: u32,
    /// The observation layout the actor was trained on.
    pub obs_layout_version: u32,
    /// Input width ([`OBS_DIM`]).
    pub input_dim: usize,
    /// Output width ([`OUTPUT_DIM`]).
    pub output_dim: usize,
    /// After every layer but the last.
    pub activation: Activation,
    /// After the last layer.
    pub output_activation: Activation,
    /// The layers, input first.
    pub layers: Vec<LayerSpec>,
}

impl Manifest {
    /// Checks what this build can play: format, observation layout, widths and chaining.
    pub fn check(&self, path: &Path) -> Result<(), ModelError> {
        let bad = |message: String| ModelError::Incompatible {
            path: path.to_owned(),
            message,
        };
        if self.format != FORMAT || self.format_version != FORMAT_VERSION {
            return Err(bad(format!(
                "format {:?} version {} but this plugin reads {FORMAT:?} version {FORMAT_VERSION}; export it again with swarm_arena.export_mlp",
                self.format, self.format_version
            )));
        }
        if self.obs_layout_version != OBS_LAYOUT_VERSION || self.input_dim != OBS_DIM {
            return Err(bad(format!(
                "trained on observation layout v{} ({} floats) but this build encodes v{OBS_LAYOUT_VERSION} ({OBS_DIM} floats); retrain it on this version's environment",
                self.obs_layout_version, self.input_dim
            )));
        }
        if self.output_dim != OUTPUT_DIM {
            return Err(bad(format!(
                "output_dim is {} but the actor must output {OUTPUT_DIM} values (speed, relative heading)",
                self.output_dim
            )));
        }
        if self.output_activation == Activation::Relu {
            return Err(bad(
                "output_activation must be \"tanh\" or \"identity\" (outputs live in [-1, 1])"
                    .to_owned(),
            ));
        }
        let Some(last) = self.layers.last() else {
            return Err(bad("the manifest lists no layers".to_owned()));
        };
        let mut width = self.input_dim;
        for (i, l) in self.layers.iter().enumerate() {
            if l.shape[1] != width {
                return Err(bad(format!(
                    "layer {i} ({}) takes {} inputs but the previous width is {width}",
                    l.weight, l.shape[1]
                )));
            }
            width = l.shape[0];
        }
        if last.shape[0] != self.output_dim {
            return Err(bad(format!(
                "the last layer outputs {} values, output_dim is {}",
                last.shape[0], self.output_dim
            )));
        }
        Ok(())
    }
}

/// One loaded dense layer.
#[derive(Clone, Debug)]
struct Dense {
    /// Row-major `[out, in]`.
    w: Vec<f32>,
    b: Vec<f32>,
    inputs: usize,
}

/// A loaded actor.
#[derive(Clone, Debug)]
pub struct MlpModel {
    layers: Vec<Dense>,
    activation: Activation,
    output_activation: Activation,
    scratch: [Vec<f32>; 2],
}

/// The manifest path of a weights path: the same path with the extension `.json`.
pub fn manifest_path(weights: &Path) -> PathBuf {
    weights.with_extension("json")
}

fn read(path: &Path) -> Result<Vec<u8>, ModelError> {
    std::fs::read(path).map_err(|source| ModelError::Io {
        path: path.to_owned(),
        source,
    })
}

fn tensor(
    st: &SafeTensors<'_>,
    name: &str,
    shape: &[usize],
    path: &Path,
) -> Result<Vec<f32>, ModelError> {
    let t = st.tensor(name).map_err(|e| ModelError::Incompatible {
        path: path.to_owned(),
        message: format!("tensor {name:?} of the manifest: {e}"),
    })?;
    if t.dtype() != Dtype::F32 {
        return Err(ModelError::Incompatible {
            path: path.to_owned(),
            message: format!(
                "tensor {name:?} is {:?}; save the weights as float32",
                t.dtype()
            ),
        });
    }
    if t.shape() != shape {
        return Err(ModelError::Incompatible {
            path: path.to_owned(),
            message: format!(
                "tensor {name:?} has shape {:?}, the manifest says {shape:?}",
                t.shape()
            ),
        });
    }
    Ok(t.data()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}

impl MlpModel {
    /// Loads `weights` (safetensors) and its manifest beside it ([`manifest_path`]).
    pub fn load(weights: &Path) -> Result<MlpModel, ModelError> {
        let mpath = manifest_path(weights);
        let text = read(&mpath)?;
        let manifest: Manifest =
            serde_json::from_slice(&text).map_err(|source| ModelError::Manifest {
                path: mpath.clone(),
                source,
            })?;
        manifest.check(&mpath)?;
        let bytes = read(weights)?;
        MlpModel::from_parts(&manifest, &bytes, weights)
    }

    /// The model of a checked `manifest` over safetensors `bytes` (`path` names them in errors).
    pub fn from_parts(
        manifest: &Manifest,
        bytes: &[u8],
        path: &Path,
    ) -> Result<MlpModel, ModelError> {
        manifest.check(path)?;
        let st = SafeTensors::deserialize(bytes).map_err(|e| ModelError::Weights {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        let layers = manifest
            .layers
            .iter()
            .map(|l| {
                Ok(Dense {
                    w: tensor(&st, &l.weight, &l.shape, path)?,
                    b: tensor(&st, &l.bias, &l.shape[..1], path)?,
                    inputs: l.shape[1],
                })
            })
            .collect::<Result<Vec<_>, ModelError>>()?;
        Ok(MlpModel {
            layers,
            activation: manifest.activation,
            output_activation: manifest.output_activation,
            scratch: [Vec::new(), Vec::new()],
        })
    }

    /// The actor's output for one observation (length [`OBS_DIM`]) into `out` (length
    /// [`OUTPUT_DIM`]).
    pub fn forward(&mut self, obs: &[f32], out: &mut [f32]) {
        let [a, b] = &mut self.scratch;
        a.clear();
        a.extend_from_slice(obs);
        let n = self.layers.len();
        for (k, l) in self.layers.iter().enumerate() {
            let act = if k + 1 == n {
                self.output_activation
            } else {
                self.activation
            };
            b.clear();
            for (j, &bias) in l.b.iter().enumerate() {
                let row = &l.w[j * l.inputs..(j + 1) * l.inputs];
                let mut acc = bias;
                for (w, x) in row.iter().zip(a.iter()) {
                    acc += w * x;
                }
                b.push(act.apply(acc));
            }
            std::mem::swap(a, b);
        }
        out.copy_from_slice(&a[..out.len()]);
    }

    /// The outputs of every row of `obs` (rows of [`OBS_DIM`]) into `out` (rows of
    /// [`OUTPUT_DIM`]).
    pub fn forward_rows(&mut self, obs: &[f32], out: &mut Vec<f32>) {
        let rows = obs.len() / OBS_DIM;
        out.clear();
        out.resize(rows * OUTPUT_DIM, 0.0);
        for r in 0..rows {
            let (x, y) = (
                &obs[r * OBS_DIM..(r + 1) * OBS_DIM],
                &mut out[r * OUTPUT_DIM..(r + 1) * OUTPUT_DIM],
            );
            self.forward(x, y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use safetensors::tensor::TensorView;

    fn manifest(hidden: usize) -> Manifest {
        Manifest {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            obs_layout_version: OBS_LAYOUT_VERSION,
            input_dim: OBS_DIM,
            output_dim: OUTPUT_DIM,
            activation: Activation::Relu,
            output_activation: Activation::Identity,
            layers: vec![
                LayerSpec {
                    weight: "l0.w".into(),
                    bias: "l0.b".into(),
                    shape: [hidden, OBS_DIM],
                },
                LayerSpec {
                    weight: "l1.w".into(),
                    bias: "l1.b".into(),
                    shape: [OUTPUT_DIM, hidden],
                },
            ],
        }
    }

    fn bytes(v: &[f32]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    /// Writes a model whose first layer copies inputs 0 and 1 (relu) and whose second sums them.
    fn write(dir: &Path, m: &Manifest) -> PathBuf {
        let h = m.layers[0].shape[0];
        let mut w0 = vec![0.0f32; h * OBS_DIM];
        w0[0] = 1.0;
        w0[OBS_DIM + 1] = 1.0;
        let b0 = vec![0.0f32; h];
        let mut w1 = vec![0.0f32; OUTPUT_DIM * h];
        w1[0] = 1.0;
        w1[1] = 1.0;
        w1[h] = -1.0;
        let b1 = vec![0.5f32, 0.25];
        let data = [
            ("l0.w", bytes(&w0), vec![h, OBS_DIM]),
            ("l0.b", bytes(&b0), vec![h]),
            ("l1.w", bytes(&w1), vec![OUTPUT_DIM, h]),
            ("l1.b", bytes(&b1), vec![OUTPUT_DIM]),
        ];
        let views: Vec<(&str, TensorView<'_>)> = data
            .iter()
            .map(|(n, b, s)| (*n, TensorView::new(Dtype::F32, s.clone(), b).expect("view")))
            .collect();
        let path = dir.join("policy.safetensors");
        safetensors::serialize_to_file(views, None, &path).expect("write");
        std::fs::write(manifest_path(&path), serde_json::to_vec(m).expect("json")).expect("write");
        path
    }

    #[test]
    fn loads_and_computes_the_layers() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = write(dir.path(), &manifest(4));
        let mut model = MlpModel::load(&path).expect("loads");
        let mut obs = vec![0.0f32; OBS_DIM];
        obs[0] = 0.5;
        obs[1] = -2.0; // relu cuts it
        let mut out = [0.0f32; 2];
        model.forward(&obs, &mut out);
        assert_eq!(out, [0.5 + 0.5, 0.25 - 0.5]);
        let mut rows = Vec::new();
        model.forward_rows(&[obs.clone(), obs].concat(), &mut rows);
        assert_eq!(rows, vec![1.0, -0.25, 1.0, -0.25]);
    }

    #[test]
    fn incompatible_models_are_refused_with_the_reason() {
        let dir = tempfile::tempdir().expect("tmp");
        let mut m = manifest(4);
        m.obs_layout_version += 1;
        let path = write(dir.path(), &m);
        let e = MlpModel::load(&path).expect_err("layout").to_string();
        assert!(e.contains("observation layout"), "{e}");

        let mut m = manifest(4);
        m.layers[1].shape = [OUTPUT_DIM, 5];
        let e = m.check(Path::new("x.json")).expect_err("chain").to_string();
        assert!(e.contains("takes 5 inputs"), "{e}");

        let m = manifest(4);
        let path = write(dir.path(), &m);
        let mut wrong = m.clone();
        wrong.layers[0].weight = "nope".into();
        std::fs::write(
            manifest_path(&path),
            serde_json::to_vec(&wrong).expect("json"),
        )
        .expect("write");
        let e = MlpModel::load(&path).expect_err("name").to_string();
        assert!(e.contains("\"nope\""), "{e}");

        let e = MlpModel::load(&dir.path().join("missing.safetensors"))
            .expect_err("missing")
            .to_string();
        assert!(e.contains("missing.json"), "{e}");
    }
}
