//! # arena-viewer: seeing a match
//!
//! Seeing a match: a self-contained HTML replay viewer and PNG/SVG snapshots of chosen steps.
//!
//! - [`viewer_html`]: one HTML file (no network, no CDN) that animates a [`Replay`] on a canvas,
//!   with the replay embedded as JSON ([`data::ViewerData`]). See `docs/viewer.md`.
//! - [`viewer_fragment`]: the same page inside an `<iframe srcdoc>`, for embedding in a report.
//! - [`snapshot`]: still pictures of single steps via plotters, for papers.
#![deny(missing_docs)]

pub mod data;
pub mod html;
pub mod snapshot;

use arena_host::replay::Replay;

pub use data::ViewerData;
pub use snapshot::{SnapshotError, SnapshotFormat, render_snapshot, write_snapshots};

/// A default page title: `"V5 seed 0: rush (blue) vs idle (red)"`.
pub fn default_title(replay: &Replay) -> String {
    let h = &replay.header;
    format!(
        "V{} seed {}: {} (blue) vs {} (red)",
        h.scale, h.seed, h.blue.name, h.red.name
    )
}

/// The self-contained viewer page for a replay.
pub fn viewer_html(replay: &Replay, title: &str) -> Result<String, html::PageError> {
    html::page(&ViewerData::from_replay(replay), title)
}

/// The viewer as an HTML fragment (an `<iframe srcdoc>` of [`viewer_html`], `height_px` tall)
/// to place inside another page, e.g. the tournament report.
pub fn viewer_fragment(
    replay: &Replay,
    title: &str,
    height_px: u32,
) -> Result<String, html::PageError> {
    html::iframe(&viewer_html(replay, title)?, title, height_px)
}
