//! # learning: the machinery the learned strategies share
//!
//! - [`obs`]: the fixed-size per-agent observation (paper eq. 5, 10), identical for V3–V20.
//! - [`mlp`]: the [128, 64, 32] ReLU networks of SPEC §8 on burn's `flex` CPU backend.
//! - [`replay`]: a ring replay buffer with seeded sampling.
//! - [`maddpg`]: MADDPG with one actor shared by a team and a centralised critic.
//! - [`dqn`]: double DQN with a target network and action masking.
//! - [`hrl`]: the two-layer HRL runtime (task masks, subgoals, both observations).
//! - [`shield`]: an optional one-step safety shield over a learned team's commands.
//! - [`guard`]: an optional wall guard that turns learned steps an obstacle would cut.
//! - [`action`]: mapping the actor's tanh outputs to speed and heading.
//! - [`heading_bins`]: the binned heading head (an actor whose heading is a distribution over bins).
//! - [`store`]: saving and loading networks as safetensors with a JSON manifest.
//!
//! The crate depends on the plugin SDK, the strategy toolkit and burn only (not on the arena), so strategy plugins can
//! use it for inference. Without its default feature `burn`, only [`obs`], [`action`], [`drl`]
//! and [`replay`] are built (no burn): what the Python front and the `mlp` plugin need.
//! See `docs/learning.md` for the design.
#![deny(missing_docs)]

pub mod action;
#[cfg(feature = "burn")]
pub mod dqn;
pub mod drl;
pub mod guard;
pub mod heading_bins;
#[cfg(feature = "burn")]
pub mod hrl;
#[cfg(feature = "burn")]
pub mod maddpg;
#[cfg(feature = "burn")]
pub mod mlp;
pub mod obs;
pub mod replay;
pub mod shield;
#[cfg(feature = "burn")]
pub mod store;
#[cfg(feature = "burn")]
pub use burn;
