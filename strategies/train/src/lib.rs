//! # arena-train: training the learned strategies
//!
//! The library behind the `arena-train` binary: [`drl`] trains the single-layer DRL strategy
//! (shared MADDPG actor) in the arena's [`arena_host::env::TrainEnv`] against any opponent strategy,
//! with periodic validation, a learning-curve CSV, checkpoints and resume; [`hrl`] cross-trains
//! HRL and HRL/FB (paper Algorithm 1); [`common`] holds what both share (the run
//! configuration, the schedule, the learning-curve file). See `docs/learning.md` and the
//! README's "Retraining" section.
#![deny(missing_docs)]

pub mod common;
pub mod curriculum;
pub mod drl;
pub mod hrl;
mod hrl_episode;
pub mod imitation;
pub mod league;
mod pipeline;
mod rollout;
