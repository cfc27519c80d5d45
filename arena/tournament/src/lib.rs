//! # arena-tournament: many matches, resumably
//!
//! Tournaments: many matches between named entrants over scales, instances and scenario
//! sweeps, played in parallel and recorded so that an interrupted run can be resumed.
//!
//! - [`config`]: the TOML configuration, validated and resolved.
//! - [`schedule`]: every match of a tournament, with its key and seed.
//! - [`runner`]: playing matches on a rayon pool, results independent of the thread count.
//! - [`store`]: the append-only `matches.csv` and `faults.jsonl`, and their repair on resume.
//! - [`identity`]: the SHA-256 of the configuration and libraries, and the tournament id.
//! - [`manifest`]: `manifest.json` (identity, versions, commit, machine, sessions).
//! - [`merge`]: joining the directories of a tournament's shards into one.
//! - [`rerun`]: playing recorded matches again with a replay, for the HTML report's viewers.
//! - [`isolation`]: the `[isolation]` table: worker processes or in-process, limits, sandbox.
//! - [`session`]: starting or resuming a tournament directory and playing it, with progress.
//!
//! The file formats are defined once in [`arena_results`].
#![deny(missing_docs)]

pub mod config;
pub mod identity;
pub mod isolation;
pub mod manifest;
pub mod merge;
pub mod rerun;
pub mod runner;
pub mod schedule;
pub mod session;
pub mod store;

pub use config::{ConfigError, Tournament, TournamentConfig};
pub use schedule::{ScheduledMatch, schedule};
pub use session::{SessionError, SessionSummary};
