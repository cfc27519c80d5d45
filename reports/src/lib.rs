//! # reports: tables and plots from Swarm Arena results
//!
//! Placeholder crate of the workspace layout; the tournament issue fills it with Table I,
//! ratings and plots. Today it only names the CSV schema version the arena writes.
#![deny(missing_docs)]

/// Version of the per-match CSV schema the reports will read.
pub const MATCH_CSV_SCHEMA: u32 = 1;
