//! # arena: the Swarm Arena simulation, plugin host and match runner
//!
//! - [`sim`]: the rules of `SPEC.md` (world, motion, perception, combat, rewards).
//! - [`plugin`]: loading strategy plugins (cdylib, abi_stable) and in-process strategies.
//! - [`game`]: playing one match between two strategies, with fault handling and a watchdog.
//! - [`replay`]: the JSONL replay format, writer and reader.
//! - [`viewer`]: a self-contained HTML replay viewer and PNG/SVG snapshots of steps.
//! - [`conformance`]: the conformance run of a strategy plugin (`arena check-plugin`).
//! - [`tournament`]: tournaments (configuration, schedule, parallel runner, resumable results).
//! - [`env`]: a gym-like training environment (reset / step / per-agent rewards) for learners.
//!
//! The binary `arena` (see `src/main.rs`) is the command-line front end.
#![deny(missing_docs)]

pub mod conformance;
pub mod env;
pub mod game;
pub mod math;
pub mod plugin;
pub mod replay;
pub mod sim;
pub mod tournament;
pub mod viewer;
