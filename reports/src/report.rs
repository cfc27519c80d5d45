//! Writing the report of a tournament directory: `report.md`, the tidy CSVs under `tables/`
//! and the plots under `plots/`. What `report.md` says is built by [`crate::sections`] and
//! rendered by the template `reports/templates/report.md` ([`crate::templates`]).

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::{
    data::{self, DataError},
    plots,
    sections::{self, ReportTables},
    sprt::SprtSpec,
    tables, templates,
};

use arena_results::files;

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The tournament directory could not be read.
    #[error(transparent)]
    Data(#[from] DataError),
    /// A template did not render (a bug: the templates are built in).
    #[error("cannot render {template}: {message}")]
    Template {
        /// The template.
        template: &'static str,
        /// Why.
        message: String,
    },
    /// An output file could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

/// What was written.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// `report.md`.
    pub report: PathBuf,
    /// The tidy CSVs.
    pub tables: Vec<PathBuf>,
    /// The plots (PNG and SVG).
    pub plots: Vec<PathBuf>,
    /// Matches the report covers.
    pub matches: usize,
    /// Matches the schedule holds.
    pub matches_total: usize,
}

fn write_err(path: &Path, e: impl ToString) -> ReportError {
    ReportError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Writes rows with a header line (also when there are none, so that every table loads).
fn write_csv<T: Serialize + Default>(path: &Path, rows: &[T]) -> Result<(), ReportError> {
    if rows.is_empty() {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(T::default()).map_err(|e| write_err(path, e))?;
        let bytes = w.into_inner().map_err(|e| write_err(path, e))?;
        let text = String::from_utf8_lossy(&bytes);
        let header = text.lines().next().unwrap_or_default();
        return std::fs::write(path, format!("{header}\n")).map_err(|e| write_err(path, e));
    }
    let mut w = csv::Writer::from_path(path).map_err(|e| write_err(path, e))?;
    for r in rows {
        w.serialize(r).map_err(|e| write_err(path, e))?;
    }
    w.flush().map_err(|e| write_err(path, e))
}

/// A decision time in s as ns, µs or ms.
pub fn fmt_time(s: f64) -> String {
    if !s.is_finite() {
        "–".to_owned()
    } else if s < 1e-6 {
        format!("{:.0} ns", s * 1e9)
    } else if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else {
        format!("{:.2} ms", s * 1e3)
    }
}

/// Settings of a report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReportOptions {
    /// The hypotheses and error rates of the "is A better than B" test.
    pub sprt: SprtSpec,
}

/// Reads `dir` and writes the report into it with the default [`ReportOptions`].
pub fn write_report(dir: &Path) -> Result<ReportSummary, ReportError> {
    write_report_with(dir, &ReportOptions::default())
}

/// Reads `dir` and writes the report into it.
pub fn write_report_with(dir: &Path, opts: &ReportOptions) -> Result<ReportSummary, ReportError> {
    let t = data::load(dir)?;
    let tables_dir = dir.join(files::TABLES_DIR);
    let plots_dir = dir.join(files::PLOTS_DIR);
    for d in [&tables_dir, &plots_dir] {
        std::fs::create_dir_all(d).map_err(|e| write_err(d, e))?;
    }
    let tabs = ReportTables::new(&t, opts.sprt);
    let table1_by_sweep = tables::table1(&t, true);
    let by_scale = tables::by_scale(&t);
    let team_rows = tables::team_rows(&t);

    let mut tables_written = Vec::new();
    macro_rules! csv_out {
        ($name:expr, $rows:expr) => {{
            let p = tables_dir.join($name);
            write_csv(&p, $rows)?;
            tables_written.push(p);
        }};
    }
    csv_out!("table1.csv", &tabs.table1);
    csv_out!("table1_by_sweep.csv", &table1_by_sweep);
    csv_out!("pairwise.csv", &tabs.pairwise);
    csv_out!("by_scale.csv", &by_scale);
    csv_out!("by_sweep.csv", &tabs.by_sweep);
    csv_out!("ratings.csv", &tabs.ratings);
    csv_out!("sprt.csv", &tabs.sprts);
    csv_out!("faults.csv", &tabs.faults);
    csv_out!("colour.csv", &tabs.colour);
    csv_out!("team_results.csv", &team_rows);
    csv_out!("matches_sorted.csv", &t.rows);

    let names = tables::entrants(&t);
    let methods = tables::methods(&t);
    let mut plots_written = Vec::new();
    let plot_err = |e: Box<dyn std::error::Error>| write_err(&plots_dir, e);
    if !t.rows.is_empty() {
        plots_written
            .extend(plots::pairwise_heatmap(&plots_dir, &names, &tabs.pairwise).map_err(plot_err)?);
        plots_written
            .extend(plots::winrate_vs_scale(&plots_dir, &methods, &by_scale).map_err(plot_err)?);
        plots_written.extend(
            plots::decision_time_vs_scale(&plots_dir, &methods, &by_scale).map_err(plot_err)?,
        );
        plots_written.extend(
            plots::sweep(&plots_dir, &t.manifest.sweep_axes, &methods, &tabs.by_sweep)
                .map_err(plot_err)?,
        );
    }

    let plot_exists = |stem: &str| {
        let png = format!("{stem}.png");
        plots_written
            .iter()
            .any(|p| p.file_name().is_some_and(|f| f == png.as_str()))
    };
    let doc = sections::build(&t, &tabs, &plot_exists, None);
    let md = templates::markdown(&doc).map_err(|e| ReportError::Template {
        template: "report.md",
        message: format!("{e:#}"),
    })?;
    let report = dir.join(files::REPORT);
    std::fs::write(&report, md).map_err(|e| write_err(&report, e))?;
    Ok(ReportSummary {
        report,
        tables: tables_written,
        plots: plots_written,
        matches: t.rows.len(),
        matches_total: t.manifest.matches_total,
    })
}
