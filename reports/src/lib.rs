//! # reports: tables, statistics and plots from Swarm Arena tournaments
//!
//! The arena writes a tournament directory (see [`arena_results::files`]); this crate reads it
//! and writes the report: `report.md`, tidy CSV tables and PNG/SVG plots, and on request
//! `report.html`. It is analysis and rendering only: it depends on the file formats
//! ([`arena_results`]), never on the simulation, the host or the tournament runner.
//!
//! - [`stats`]: Wilson intervals, mean and standard deviation.
//! - [`bt`]: Bradley–Terry ratings on the Elo scale with confidence intervals.
//! - [`sprt`]: a sequential probability ratio test for "is A better than B".
//! - [`data`]: loading a tournament directory, pairing colour-swapped matches.
//! - [`tables`]: the aggregated tables (Table I, pairwise, by scale, sweep, faults).
//! - [`plots`]: the plots.
//! - [`curves`]: learning curves of the trainers (Fig. 4 style), from their curve CSVs.
//! - [`document`]: the report as data (sections of paragraphs, tables, plots, notes).
//! - [`sections`]: building that document from a tournament, once for `report.md` and
//!   `report.html`.
//! - [`templates`]: the template engine (minijinja) and the report's Markdown and HTML
//!   templates; also used by the viewer page and the plugin scaffold.
//! - [`report`]: writing everything.
//! - [`highlights`]: the matches worth watching (closest, longest, faulted).
//! - [`html`]: the self-contained `report.html`, with replay viewers the caller supplies.
#![deny(missing_docs)]

pub mod bt;
pub mod curves;
pub mod data;
pub mod document;
pub mod highlights;
pub mod html;
pub mod plots;
pub mod report;
pub mod reproduction;
pub mod sections;
pub mod sprt;
pub mod stats;
pub mod tables;
pub mod templates;

pub use arena_results::MATCH_CSV_SCHEMA;
pub use report::{ReportError, ReportOptions, ReportSummary, write_report, write_report_with};
