//! The HTML report, `report.html`: everything `report.md` holds (tables, plots, faults) in one
//! self-contained page — the plots are PNG `data:` URIs, the stylesheet and the small script are
//! inline, nothing is fetched — plus embedded replay viewers of chosen matches.
//!
//! The viewers are HTML fragments made by the caller (the arena re-plays the matches and wraps
//! each replay in an `<iframe srcdoc>`); this module only places them, so that the reports crate
//! stays independent of the arena.
//!
//! The page is the same [`crate::document::Document`] as `report.md` (built by
//! [`crate::sections`]) with a replay section added, rendered by the template
//! `reports/templates/report.html` ([`crate::templates`]).
//!
//! Test hook: after the page and its frames load, `<output id="report-state">` carries
//! `data-viewers` (embedded viewers), `data-rendered` (viewers whose `#viewer-state` reports a
//! drawn step) and `data-drawn` (agents drawn in all of them).

use std::path::{Path, PathBuf};

use base64::Engine as _;

use crate::{
    ReportError, ReportOptions,
    data::{self, Tournament},
    document::Replay,
    sections::{self, ReportTables},
    templates,
};

use arena_results::files;

/// The replay section of the page.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplaySection {
    /// The viewers, in page order.
    pub embeds: Vec<Replay>,
    /// Notes shown above them (plain text): the cap, matches that could not be re-played, …
    pub notes: Vec<String>,
}

/// Escapes text for HTML content and attribute values: the escaper of every HTML template
/// (see [`crate::templates`]).
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Reads `dir` (after [`crate::write_report_with`] wrote its plots) and writes
/// `dir/report.html` with the given replay viewers.
pub fn write_html(
    dir: &Path,
    opts: &ReportOptions,
    replays: &ReplaySection,
) -> Result<PathBuf, ReportError> {
    let t = data::load(dir)?;
    let page = render(&t, opts, &dir.join(files::PLOTS_DIR), replays)?;
    let path = dir.join(files::REPORT_HTML);
    std::fs::write(&path, page).map_err(|e| ReportError::Write {
        path: path.clone(),
        message: e.to_string(),
    })?;
    Ok(path)
}

/// A `data:` URI of a PNG, or `None` when the file is missing.
fn png_uri(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    Some(format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ))
}

/// The page: the report's [`crate::document::Document`] with the replay section, its plots
/// inlined from `plots_dir`, rendered by the HTML template.
pub fn render(
    t: &Tournament,
    opts: &ReportOptions,
    plots_dir: &Path,
    replays: &ReplaySection,
) -> Result<String, ReportError> {
    let tabs = ReportTables::new(t, opts.sprt);
    let exists = |stem: &str| plots_dir.join(format!("{stem}.png")).is_file();
    let mut doc = sections::build(t, &tabs, &exists, Some(replays));
    for p in doc.plots_mut() {
        p.data_uri = png_uri(&plots_dir.join(format!("{}.png", p.stem)));
    }
    templates::html(&doc).map_err(|e| ReportError::Template {
        template: "report.html",
        message: format!("{e:#}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_covers_markup_and_quotes() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }
}
