//! The multilayer perceptron of SPEC §8 ([128, 64, 32] hidden units, ReLU) and its helpers:
//! seeded initialisation, conversion between tensors and plain rows, polyak averaging.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::{Device, Tensor, TensorData, activation};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The hidden layer widths of SPEC §8.
pub const HIDDEN: [usize; 3] = [128, 64, 32];

/// What the last layer does to its output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Head {
    /// No activation (critics, Q-networks).
    Linear,
    /// tanh, so every output lies in [−1, 1] (actors).
    Tanh,
}

/// A fully connected network: `input → hidden… → output`, ReLU between layers.
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers, input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// A new network with weights drawn from `rng` (uniform in ±1/√fan_in, as PyTorch's and
    /// burn's default for linear layers), on `device`. The same seed gives the same weights on
    /// every machine and thread count.
    pub fn new(
        input: usize,
        hidden: &[usize],
        output: usize,
        device: &Device,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let mut sizes = vec![input];
        sizes.extend_from_slice(hidden);
        sizes.push(output);
        let layers = sizes
            .windows(2)
            .map(|w| {
                let (i, o) = (w[0], w[1]);
                let k = 1.0 / (i as f32).sqrt();
                let wv: Vec<f32> = (0..i * o).map(|_| rng.random_range(-k..k)).collect();
                let bv: Vec<f32> = (0..o).map(|_| rng.random_range(-k..k)).collect();
                Linear {
                    weight: Param::from_tensor(Tensor::from_data(
                        TensorData::new(wv, [i, o]),
                        device,
                    )),
                    bias: Some(Param::from_tensor(Tensor::from_data(
                        TensorData::new(bv, [o]),
                        device,
                    ))),
                }
            })
            .collect();
        Self { layers }
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.layers[0].weight.dims()[0]
    }

    /// Output width.
    pub fn output_dim(&self) -> usize {
        self.layers[self.layers.len() - 1].weight.dims()[1]
    }

    /// Forward pass of a batch `[rows, input]` → `[rows, output]`.
    pub fn forward(&self, x: Tensor<2>, head: Head) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut x = x;
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i < last {
                x = activation::relu(x);
            }
        }
        match head {
            Head::Linear => x,
            Head::Tanh => activation::tanh(x),
        }
    }

    /// Every parameter value as plain floats, layer by layer (weight then bias).
    pub fn flat_params(&self) -> Vec<Vec<f32>> {
        let mut out = Vec::new();
        for l in &self.layers {
            out.push(to_vec(l.weight.val()));
            if let Some(b) = &l.bias {
                out.push(to_vec(b.val()));
            }
        }
        out
    }

    /// Polyak averaging: `self ← τ·online + (1 − τ)·self`, parameter by parameter. `self` is a
    /// target network without gradients; `online` may live on an autodiff device.
    pub fn soft_update(self, online: &Mlp, tau: f32) -> Mlp {
        let layers = self
            .layers
            .into_iter()
            .zip(&online.layers)
            .map(|(t, o)| {
                let w =
                    t.weight.val().mul_scalar(1.0 - tau) + o.weight.val().inner().mul_scalar(tau);
                let bias = match (t.bias, &o.bias) {
                    (Some(tb), Some(ob)) => Some(Param::from_tensor(
                        tb.val().mul_scalar(1.0 - tau) + ob.val().inner().mul_scalar(tau),
                    )),
                    _ => None,
                };
                Linear {
                    weight: Param::from_tensor(w),
                    bias,
                }
            })
            .collect();
        Mlp { layers }.no_grad()
    }
}

/// Adam with `epsilon` and burn's per-tensor gradient-norm clipping (`None`: no clipping), the
/// optimiser of every learner here (docs/learning.md).
pub fn adam(epsilon: f32, grad_clip: Option<f32>) -> burn::optim::ModuleOptimizer {
    burn::optim::AdamConfig::new()
        .with_epsilon(epsilon)
        .with_grad_clipping(grad_clip.map(burn::optim::grad_clipping::GradientClippingConfig::Norm))
        .init()
}

/// A float tensor's values, row-major.
pub fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    let data = t.into_data();
    match data.as_slice::<f32>() {
        Ok(s) => s.to_vec(),
        Err(_) => data
            .convert::<f32>()
            .as_slice::<f32>()
            .map(<[f32]>::to_vec)
            .unwrap_or_default(),
    }
}

/// A `[rows, cols]` tensor on `device` from row-major values.
pub fn rows(values: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values, [rows, cols]), device)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn shapes_and_heads() {
        let dev = Device::flex();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let m = Mlp::new(5, &HIDDEN, 2, &dev, &mut rng);
        assert_eq!((m.input_dim(), m.output_dim()), (5, 2));
        let x = rows((0..15).map(|i| i as f32 * 3.0).collect(), 3, 5, &dev);
        let y = to_vec(m.forward(x, Head::Tanh));
        assert_eq!(y.len(), 6);
        assert!(y.iter().all(|v| (-1.0..=1.0).contains(v)));
    }

    #[test]
    fn seeded_init_is_reproducible() {
        let dev = Device::flex();
        let a = Mlp::new(4, &[8], 1, &dev, &mut ChaCha8Rng::seed_from_u64(7));
        let b = Mlp::new(4, &[8], 1, &dev, &mut ChaCha8Rng::seed_from_u64(7));
        let c = Mlp::new(4, &[8], 1, &dev, &mut ChaCha8Rng::seed_from_u64(8));
        assert_eq!(a.flat_params(), b.flat_params());
        assert_ne!(a.flat_params(), c.flat_params());
    }

    #[test]
    fn soft_update_moves_by_tau() {
        let dev = Device::flex();
        let t = Mlp::new(2, &[3], 1, &dev, &mut ChaCha8Rng::seed_from_u64(1));
        let o = Mlp::new(
            2,
            &[3],
            1,
            &dev.clone().autodiff(),
            &mut ChaCha8Rng::seed_from_u64(2),
        );
        let (tp, op) = (t.flat_params(), o.flat_params());
        let u = t.soft_update(&o, 0.25).flat_params();
        for ((a, b), c) in tp.iter().zip(&op).zip(&u) {
            for ((x, y), z) in a.iter().zip(b).zip(c) {
                assert!((0.75 * x + 0.25 * y - z).abs() < 1e-6);
            }
        }
    }
}
