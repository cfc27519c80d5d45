//! Writing the report of a tournament directory: `report.md`, the tidy CSVs under `tables/`
//! and the plots under `plots/`.

use std::{
    fmt::Write as _,
    path::{Path, PathBuf},
};

use serde::Serialize;

use crate::{
    data::{self, DataError, Tournament},
    plots,
    sprt::SprtSpec,
    tables::{self, BT_PRIOR_DRAWS},
};

use arena_results::files;

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The tournament directory could not be read.
    #[error(transparent)]
    Data(#[from] DataError),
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

/// Markdown-escapes a cell (pipes).
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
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
    let table1 = tables::table1(&t, false);
    let table1_by_sweep = tables::table1(&t, true);
    let pairwise = tables::pairwise(&t);
    let by_scale = tables::by_scale(&t);
    let by_sweep = tables::by_sweep(&t);
    let ratings = tables::ratings(&t);
    let sprt_spec = opts.sprt;
    let sprts = tables::sprts(&t, sprt_spec);
    let faults = tables::faults(&t);
    let team_rows = tables::team_rows(&t);

    let mut tables_written = Vec::new();
    macro_rules! csv_out {
        ($name:expr, $rows:expr) => {{
            let p = tables_dir.join($name);
            write_csv(&p, $rows)?;
            tables_written.push(p);
        }};
    }
    csv_out!("table1.csv", &table1);
    csv_out!("table1_by_sweep.csv", &table1_by_sweep);
    csv_out!("pairwise.csv", &pairwise);
    csv_out!("by_scale.csv", &by_scale);
    csv_out!("by_sweep.csv", &by_sweep);
    csv_out!("ratings.csv", &ratings);
    csv_out!("sprt.csv", &sprts);
    csv_out!("faults.csv", &faults);
    csv_out!("team_results.csv", &team_rows);
    csv_out!("matches_sorted.csv", &t.rows);

    let names = tables::entrants(&t);
    let methods = tables::methods(&t);
    let mut plots_written = Vec::new();
    let plot_err = |e: Box<dyn std::error::Error>| write_err(&plots_dir, e);
    if !t.rows.is_empty() {
        plots_written
            .extend(plots::pairwise_heatmap(&plots_dir, &names, &pairwise).map_err(plot_err)?);
        plots_written
            .extend(plots::winrate_vs_scale(&plots_dir, &methods, &by_scale).map_err(plot_err)?);
        plots_written.extend(
            plots::decision_time_vs_scale(&plots_dir, &methods, &by_scale).map_err(plot_err)?,
        );
        plots_written.extend(
            plots::sweep(&plots_dir, &t.manifest.sweep_axes, &methods, &by_sweep)
                .map_err(plot_err)?,
        );
    }

    let md = markdown(
        &t,
        &Sections {
            table1: &table1,
            pairwise: &pairwise,
            by_sweep: &by_sweep,
            ratings: &ratings,
            sprts: &sprts,
            sprt_spec,
            faults: &faults,
            plots: &plots_written,
        },
    );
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

struct Sections<'a> {
    table1: &'a [tables::Table1Row],
    pairwise: &'a [tables::PairwiseRow],
    by_sweep: &'a [tables::SweepRow],
    ratings: &'a [tables::RatingRow],
    sprts: &'a [tables::SprtRow],
    sprt_spec: SprtSpec,
    faults: &'a [tables::FaultRow],
    plots: &'a [PathBuf],
}

fn plot_link(out: &mut String, plots: &[PathBuf], stem: &str, alt: &str) {
    let png = format!("{stem}.png");
    if plots
        .iter()
        .any(|p| p.file_name().is_some_and(|f| f == png.as_str()))
    {
        let _ = writeln!(
            out,
            "\n![{alt}]({dir}/{png}) ([SVG]({dir}/{stem}.svg))\n",
            dir = files::PLOTS_DIR
        );
    }
}

fn markdown(t: &Tournament, s: &Sections<'_>) -> String {
    let m = &t.manifest;
    let mut o = String::new();
    let _ = writeln!(o, "# Tournament report: {}\n", m.tournament);
    let _ = writeln!(
        o,
        "Format **{}**; scales {}; seed set `{}`; {} of {} matches played{}.\n",
        m.format,
        m.scales
            .iter()
            .map(|s| format!("V{s}"))
            .collect::<Vec<_>>()
            .join(", "),
        m.seed_set,
        t.rows.len(),
        m.matches_total,
        if t.rows.len() < m.matches_total {
            " (**incomplete**: run `arena tournament --resume` on this directory)"
        } else {
            ""
        }
    );
    if !m.sweep_axes.is_empty() {
        let _ = writeln!(o, "Scenario axes swept: {}.\n", m.sweep_axes.join(", "));
    }
    if !m.skipped.is_empty() {
        let _ = writeln!(
            o,
            "Entrants left out (plugin missing, `--skip-missing`): {}.\n",
            m.skipped.join(", ")
        );
    }
    if t.skipped_lines > 0 {
        let _ = writeln!(
            o,
            "{} unreadable line(s) of matches.csv were ignored.\n",
            t.skipped_lines
        );
    }
    let _ = writeln!(
        o,
        "| entrant | plugin | version | config hash |\n|---|---|---|---|"
    );
    for e in &m.entrants {
        let _ = writeln!(
            o,
            "| {} | {} | {} | `{}` |",
            cell(&e.name),
            cell(&e.plugin_name),
            e.version,
            e.config_hash
        );
    }
    for (i, sess) in m.sessions.iter().enumerate() {
        let _ = writeln!(
            o,
            "{}Session {}: {} → {}, {} job(s), {} matches, arena {}, commit `{}`, {} ({} {}, {} CPUs).",
            if i == 0 { "\n" } else { "" },
            i + 1,
            sess.started,
            sess.finished.as_deref().unwrap_or("interrupted"),
            sess.jobs,
            sess.matches_played,
            sess.arena_version,
            sess.git_commit,
            sess.machine.hostname,
            sess.machine.os,
            sess.machine.arch,
            sess.machine.cpus
        );
    }

    let _ = writeln!(
        o,
        "\n## Table I\n\nPer opponent × method × scale: Re. is the method's episode return \
         (mean ± sd over matches), Ti. its mean wall-clock decision time per team-step, W.R. its \
         win rate (wins / matches, draws are not wins) with a Wilson 95 % interval, and W/D/L \
         its wins, draws and losses. Both colours of every instance are included{}.\n",
        if m.sweep_axes.is_empty() {
            ""
        } else {
            ", and every sweep point pooled (per sweep point: `tables/table1_by_sweep.csv`)"
        }
    );
    let mut opponents: Vec<&str> = Vec::new();
    for r in s.table1 {
        if !opponents.contains(&r.opponent.as_str()) {
            opponents.push(&r.opponent);
        }
    }
    for opp in opponents {
        let _ = writeln!(o, "### vs {}\n", cell(opp));
        let _ = writeln!(
            o,
            "| method | scale | Re. | Ti. | W.R. [95 % CI] | W/D/L | n |\n|---|---|---|---|---|---|---|"
        );
        for r in s.table1.iter().filter(|r| r.opponent == opp) {
            let _ = writeln!(
                o,
                "| {} | V{} | {:.2} ± {:.2} | {} | {:.2} [{:.2}, {:.2}] | {}/{}/{} | {} |",
                cell(&r.method),
                r.scale,
                r.re_mean,
                r.re_sd,
                fmt_time(r.ti_mean_s),
                r.win_rate,
                r.win_rate_lo,
                r.win_rate_hi,
                r.wins,
                r.draws,
                r.losses,
                r.n
            );
        }
        o.push('\n');
    }

    let names = tables::entrants(t);
    let _ = writeln!(
        o,
        "## Pairwise win rates\n\nWin rate of the row entrant against the column entrant, all \
         scales and sweep points pooled (blank: they did not meet).\n"
    );
    let _ = writeln!(
        o,
        "| | {} |\n|---|{}",
        names
            .iter()
            .map(|n| cell(n))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(names.len())
    );
    for r in &names {
        let cells: Vec<String> = names
            .iter()
            .map(|c| {
                s.pairwise
                    .iter()
                    .find(|p| &p.row == r && &p.column == c)
                    .map(|p| format!("{:.2}", p.win_rate))
                    .unwrap_or_default()
            })
            .collect();
        let _ = writeln!(o, "| **{}** | {} |", cell(r), cells.join(" | "));
    }
    plot_link(&mut o, s.plots, "pairwise", "pairwise win-rate heatmap");

    let _ = writeln!(
        o,
        "## Ratings\n\nBradley–Terry ratings on the Elo scale (mean 0; +400 means 10:1 odds), \
         fitted to the colour-swapped pairs (each instance's two matches are one observation \
         scoring the mean of their results), with {BT_PRIOR_DRAWS} virtual drawn pair per \
         pairing so that a perfect record stays finite. Intervals: ±1.96 standard errors from \
         the Fisher information.\n"
    );
    let _ = writeln!(
        o,
        "| rank | entrant | Elo | 95 % CI | pairs |\n|---|---|---|---|---|"
    );
    for (i, r) in s.ratings.iter().enumerate() {
        let _ = writeln!(
            o,
            "| {} | {} | {:+.0} | [{:+.0}, {:+.0}] | {} |",
            i + 1,
            cell(&r.entrant),
            r.elo,
            r.elo_lo,
            r.elo_hi,
            r.pairs
        );
    }
    let _ = writeln!(
        o,
        "\n### Is A better than B? (SPRT)\n\nSequential probability ratio test on A's pair \
         scores, H0: A − B = {:+} Elo, H1: A − B = {:+} Elo, α = {}, β = {}; bounds \
         [{:.2}, {:.2}] (other hypotheses: `arena report DIR --sprt-elo0 … --sprt-elo1 …`).\n",
        s.sprt_spec.elo0,
        s.sprt_spec.elo1,
        s.sprt_spec.alpha,
        s.sprt_spec.beta,
        (s.sprt_spec.beta / (1.0 - s.sprt_spec.alpha)).ln(),
        ((1.0 - s.sprt_spec.beta) / s.sprt_spec.alpha).ln()
    );
    let _ = writeln!(
        o,
        "| A | B | pairs | A's mean pair score | LLR | verdict |\n|---|---|---|---|---|---|"
    );
    for r in s.sprts {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {:.3} | {:.2} | {} |",
            cell(&r.a),
            cell(&r.b),
            r.pairs,
            r.score_a,
            r.llr,
            r.verdict
        );
    }

    let _ = writeln!(
        o,
        "\n## Win rate vs scale\n\nEach method against all its opponents, with Wilson 95 % bands."
    );
    plot_link(&mut o, s.plots, "winrate_vs_scale", "win rate vs scale");
    let _ = writeln!(
        o,
        "## Decision time vs scale\n\nMean wall-clock decision time per team-step (log scale)."
    );
    plot_link(
        &mut o,
        s.plots,
        "decision_time_vs_scale",
        "decision time vs scale",
    );

    if !m.sweep_axes.is_empty() {
        let _ = writeln!(
            o,
            "## Scenario sweep\n\nWin rate of each method per sweep point (all opponents and \
             scales pooled).\n\n| method | sweep point | W.R. [95 % CI] | Re. mean | n |\n|---|---|---|---|---|"
        );
        for r in s.by_sweep {
            let _ = writeln!(
                o,
                "| {} | {} | {:.2} [{:.2}, {:.2}] | {:.2} | {} |",
                cell(&r.method),
                cell(&r.sweep),
                r.win_rate,
                r.win_rate_lo,
                r.win_rate_hi,
                r.re_mean,
                r.n
            );
        }
        if m.sweep_axes.len() >= 2 {
            for meth in tables::methods(t) {
                plot_link(
                    &mut o,
                    s.plots,
                    &format!("sweep_{}", plots::slug(&meth)),
                    &format!("sweep heatmap of {meth}"),
                );
            }
        } else {
            plot_link(&mut o, s.plots, "sweep", "win rate over the sweep");
        }
    }

    let _ = writeln!(o, "## Faults\n");
    if s.faults.is_empty() {
        let _ = writeln!(o, "No strategy faulted.");
    } else {
        let _ = writeln!(
            o,
            "Every fault forfeits the match (SPEC §7); all records are in `{}`.\n\n| entrant | kind | count | first match | message |\n|---|---|---|---|---|",
            files::FAULTS
        );
        for f in s.faults {
            let _ = writeln!(
                o,
                "| {} | {} | {} | `{}` | {} |",
                cell(&f.entrant),
                f.kind,
                f.count,
                f.example_match,
                cell(&f.example_message.replace('\n', " "))
            );
        }
    }
    let _ = writeln!(
        o,
        "\n## Files\n\n- `{}`: one row per match (schema {}), `{}`: fault records, `{}`: how this ran.\n- `{}/`: tidy CSVs (table1, table1_by_sweep, pairwise, by_scale, by_sweep, ratings, sprt, faults, team_results, matches_sorted).\n- `{}/`: PNG and SVG plots.",
        files::MATCHES,
        arena_results::MATCH_CSV_SCHEMA,
        files::FAULTS,
        files::MANIFEST,
        files::TABLES_DIR,
        files::PLOTS_DIR
    );
    o
}
