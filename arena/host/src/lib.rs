//! # arena-host: strategies meet the world
//!
//! - [`plugin`]: finding and loading strategy plugins (cdylib, abi_stable), and in-process
//!   strategies.
//! - [`game`]: the match stepper: playing one match between two strategies, with fault handling
//!   and a watchdog (`play`, `play_guarded`).
//! - [`stepper`]: one match in progress, stepped a decision round at a time (the one match loop).
//! - [`result`]: what a match produced (winner, per-team metrics, decision times, faults).
//! - [`replay`]: the JSONL replay format, writer and reader.
//! - [`trace`]: the JSONL trace of every decide call's view and answer (`arena match --trace`).
//! - [`env`]: a gym-like training environment (reset / step / per-agent rewards) for learners.
//! - [`conformance`]: the conformance run of a strategy plugin (`arena check-plugin`).
//! - [`worker`]: worker processes, so a plugin that crashes or hangs costs a match, not the
//!   arena (`arena worker` serves them).
//!
//! It depends on the rules ([`arena_world`]) and the SDK; nothing of the command line,
//! tournaments or reports.
#![deny(missing_docs)]

pub mod conformance;
pub mod env;
pub mod game;
mod libcheck;
pub mod plugin;
pub mod replay;
pub mod result;
pub mod stepper;
pub mod trace;
pub mod worker;
