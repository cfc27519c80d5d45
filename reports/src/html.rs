//! The HTML report, `report.html`: everything `report.md` holds (tables, plots, faults) in one
//! self-contained page — the plots are PNG `data:` URIs, the stylesheet and the small script are
//! inline, nothing is fetched — plus embedded replay viewers of chosen matches.
//!
//! The viewers are HTML fragments made by the caller (the arena re-plays the matches and wraps
//! each replay in an `<iframe srcdoc>`); this module only places them, so that the reports crate
//! stays independent of the arena.
//!
//! Test hook: after the page and its frames load, `<output id="report-state">` carries
//! `data-viewers` (embedded viewers), `data-rendered` (viewers whose `#viewer-state` reports a
//! drawn step) and `data-drawn` (agents drawn in all of them).

use std::{
    fmt::Write as _,
    path::{Path, PathBuf},
};

use base64::Engine as _;

use crate::{
    ReportError, ReportOptions,
    data::{self, Tournament},
    plots,
    report::fmt_time,
    sprt::SprtSpec,
    tables::{self, BT_PRIOR_DRAWS},
};

use arena_results::files;

/// One embedded replay viewer.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayEmbed {
    /// The match key (as in `matches.csv`).
    pub match_id: String,
    /// Its section id (letters, digits, `-` and `_`), for links.
    pub anchor: String,
    /// Heading (plain text).
    pub title: String,
    /// Why this match is shown, and its result (plain text).
    pub why: String,
    /// Warnings, e.g. the re-played outcome differs from the CSV row (plain text).
    pub warnings: Vec<String>,
    /// Where its replay file is, relative to the report (plain text).
    pub replay_file: String,
    /// The viewer: trusted HTML (an `<iframe srcdoc>`).
    pub fragment: String,
}

/// The replay section of the page.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplaySection {
    /// The viewers, in page order.
    pub embeds: Vec<ReplayEmbed>,
    /// Notes shown above them (plain text): the cap, matches that could not be re-played, …
    pub notes: Vec<String>,
}

/// Escapes text for HTML content and attribute values.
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

const CSS: &str = r#"
:root { color-scheme: light; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #1d2330; background: #f4f6f9; }
main { max-width: 1120px; margin: 0 auto; padding: 24px 28px 60px; background: #fff; min-height: 100vh; box-shadow: 0 0 0 1px #e2e6ec; }
h1 { font-size: 26px; margin: 0 0 6px; }
h2 { font-size: 20px; margin: 36px 0 10px; padding-bottom: 4px; border-bottom: 2px solid #e2e6ec; }
h3 { font-size: 16px; margin: 22px 0 8px; }
a { color: #1f63c6; text-decoration: none; }
a:hover { text-decoration: underline; }
p.lead { color: #4a5263; margin-top: 0; }
nav.toc { margin: 14px 0 4px; padding: 8px 12px; background: #f4f6f9; border-radius: 6px; font-size: 14px; }
nav.toc a { margin-right: 14px; white-space: nowrap; }
table.data { border-collapse: collapse; margin: 8px 0 14px; font-size: 14px; font-variant-numeric: tabular-nums; }
table.data th, table.data td { padding: 4px 10px; border-bottom: 1px solid #e2e6ec; text-align: left; vertical-align: top; }
table.data thead th { background: #eef1f5; border-bottom: 2px solid #cfd5de; font-weight: 600; }
table.data tbody tr:nth-child(even) { background: #fafbfc; }
table.data td.num, table.data th.num { text-align: right; white-space: nowrap; }
table.data td.msg { max-width: 520px; overflow-wrap: anywhere; }
table.matrix td.num { min-width: 64px; text-align: center; }
code { font: 13px ui-monospace, "DejaVu Sans Mono", monospace; background: #f1f3f6; padding: 1px 4px; border-radius: 3px; }
figure { margin: 12px 0 20px; }
figure img { max-width: 100%; height: auto; border: 1px solid #e2e6ec; border-radius: 4px; }
figcaption { color: #4a5263; font-size: 13px; }
.note { color: #4a5263; font-size: 14px; }
.warn { background: #fff4e0; border-left: 4px solid #f0a500; padding: 6px 10px; margin: 6px 0; }
.replay { margin: 18px 0 30px; }
.replay .why { margin: 0 0 6px; }
.muted { color: #7a8293; }
"#;

const SCRIPT: &str = r#"
(function () {
  var out = document.getElementById("report-state");
  var frames = Array.prototype.slice.call(document.querySelectorAll("iframe.arena-replay"));
  function update() {
    var rendered = 0, drawn = 0;
    frames.forEach(function (f) {
      try {
        var s = f.contentDocument && f.contentDocument.getElementById("viewer-state");
        if (s && s.dataset.step !== undefined) {
          rendered += 1;
          drawn += Number(s.dataset.drawn || 0);
        }
      } catch (e) { /* a browser that isolates srcdoc frames: nothing to count */ }
    });
    out.dataset.viewers = String(frames.length);
    out.dataset.rendered = String(rendered);
    out.dataset.drawn = String(drawn);
  }
  frames.forEach(function (f) { f.addEventListener("load", update); });
  window.addEventListener("load", update);
  update();
})();
"#;

/// Reads `dir` (after [`crate::write_report_with`] wrote its plots) and writes
/// `dir/report.html` with the given replay viewers.
pub fn write_html(
    dir: &Path,
    opts: &ReportOptions,
    replays: &ReplaySection,
) -> Result<PathBuf, ReportError> {
    let t = data::load(dir)?;
    let page = render(&t, opts, &dir.join(files::PLOTS_DIR), replays);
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

fn figure(o: &mut String, plots_dir: &Path, stem: &str, caption: &str) {
    if let Some(uri) = png_uri(&plots_dir.join(format!("{stem}.png"))) {
        let _ = writeln!(
            o,
            "<figure><img src=\"{uri}\" alt=\"{c}\"><figcaption>{c} (also <code>{d}/{s}.svg</code>)</figcaption></figure>",
            c = escape(caption),
            d = files::PLOTS_DIR,
            s = escape(stem)
        );
    }
}

/// A table header row; columns whose name starts with `#` are numeric (right-aligned).
fn thead(o: &mut String, cols: &[&str]) {
    o.push_str("<thead><tr>");
    for c in cols {
        match c.strip_prefix('#') {
            Some(c) => {
                let _ = write!(o, "<th class=\"num\">{}</th>", escape(c));
            }
            None => {
                let _ = write!(o, "<th>{}</th>", escape(c));
            }
        }
    }
    o.push_str("</tr></thead>\n");
}

/// A text cell.
fn td(s: &str) -> String {
    format!("<td>{}</td>", escape(s))
}

/// A numeric cell.
fn tn(s: &str) -> String {
    format!("<td class=\"num\">{}</td>", escape(s))
}

/// Red (0) through white (½) to blue (1), as the pairwise heatmap.
fn heat(v: f64) -> String {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    let (r, g, b) = if v < 0.5 {
        let t = v / 0.5;
        (
            mix(214.0, 255.0, t),
            mix(96.0, 255.0, t),
            mix(77.0, 255.0, t),
        )
    } else {
        let t = (v - 0.5) / 0.5;
        (
            mix(255.0, 49.0, t),
            mix(255.0, 130.0, t),
            mix(255.0, 189.0, t),
        )
    };
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The page.
pub fn render(
    t: &Tournament,
    opts: &ReportOptions,
    plots_dir: &Path,
    replays: &ReplaySection,
) -> String {
    let m = &t.manifest;
    let table1 = tables::table1(t, false);
    let pairwise = tables::pairwise(t);
    let by_sweep = tables::by_sweep(t);
    let ratings = tables::ratings(t);
    let sprt_spec: SprtSpec = opts.sprt;
    let sprts = tables::sprts(t, sprt_spec);
    let faults = tables::faults(t);
    let names = tables::entrants(t);

    let mut o = String::with_capacity(64 * 1024);
    let title = format!("Tournament report: {}", m.tournament);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<meta name=\"generator\" content=\"Swarm Arena report\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n<h1 id=\"top\">{}</h1>\n",
        escape(&title),
        escape(&title)
    );
    let scales = m
        .scales
        .iter()
        .map(|s| format!("V{s}"))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        o,
        "<p class=\"lead\">Format <b>{}</b>; scales {}; seed set <code>{}</code>; {} of {} matches played{}.</p>",
        escape(&m.format),
        escape(&scales),
        escape(&m.seed_set),
        t.rows.len(),
        m.matches_total,
        if t.rows.len() < m.matches_total {
            " (<b>incomplete</b>: run <code>arena tournament --resume</code> on this directory)"
        } else {
            ""
        }
    );
    if !m.sweep_axes.is_empty() {
        let _ = writeln!(
            o,
            "<p>Scenario axes swept: {}.</p>",
            escape(&m.sweep_axes.join(", "))
        );
    }
    if !m.skipped.is_empty() {
        let _ = writeln!(
            o,
            "<p>Entrants left out (plugin missing, <code>--skip-missing</code>): {}.</p>",
            escape(&m.skipped.join(", "))
        );
    }
    if t.skipped_lines > 0 {
        let _ = writeln!(
            o,
            "<p class=\"warn\">{} unreadable line(s) of matches.csv were ignored.</p>",
            t.skipped_lines
        );
    }
    let mut toc = vec![
        ("entrants", "Entrants"),
        ("table1", "Table I"),
        ("pairwise", "Pairwise"),
        ("ratings", "Ratings"),
        ("sprt", "SPRT"),
        ("winrate-vs-scale", "Win rate vs scale"),
        ("decision-time", "Decision time"),
    ];
    if !m.sweep_axes.is_empty() {
        toc.push(("sweep", "Sweep"));
    }
    toc.extend([
        ("faults", "Faults"),
        ("replays", "Replays"),
        ("files", "Files"),
    ]);
    o.push_str("<nav class=\"toc\">");
    for (id, label) in &toc {
        let _ = write!(o, "<a href=\"#{id}\">{label}</a>");
    }
    o.push_str("</nav>\n");

    // Entrants and sessions.
    o.push_str("<h2 id=\"entrants\">Entrants</h2>\n<table class=\"data\">");
    thead(&mut o, &["entrant", "plugin", "version", "config hash"]);
    o.push_str("<tbody>\n");
    for e in &m.entrants {
        let _ = writeln!(
            o,
            "<tr>{}{}{}<td><code>{}</code></td></tr>",
            td(&e.name),
            td(&e.plugin_name),
            td(&e.version),
            escape(&e.config_hash)
        );
    }
    o.push_str("</tbody></table>\n");
    if !m.sessions.is_empty() {
        o.push_str("<ul class=\"note\">\n");
        for (i, sess) in m.sessions.iter().enumerate() {
            let _ = writeln!(
                o,
                "<li>Session {}: {} → {}, {} job(s), {} matches, arena {}, commit <code>{}</code>, {} ({} {}, {} CPUs).</li>",
                i + 1,
                escape(&sess.started),
                escape(sess.finished.as_deref().unwrap_or("interrupted")),
                sess.jobs,
                sess.matches_played,
                escape(&sess.arena_version),
                escape(&sess.git_commit),
                escape(&sess.machine.hostname),
                escape(&sess.machine.os),
                escape(&sess.machine.arch),
                sess.machine.cpus
            );
        }
        o.push_str("</ul>\n");
    }

    // Table I.
    let _ = writeln!(
        o,
        "<h2 id=\"table1\">Table I</h2>\n<p>Per opponent × method × scale: Re. is the method's episode return (mean ± sd over matches), Ti. its mean wall-clock decision time per team-step, W.R. its win rate (wins / matches, draws are not wins) with a Wilson 95 % interval, and W/D/L its wins, draws and losses. Both colours of every instance are included{}.</p>",
        if m.sweep_axes.is_empty() {
            ""
        } else {
            ", and every sweep point pooled (per sweep point: <code>tables/table1_by_sweep.csv</code>)"
        }
    );
    let mut opponents: Vec<&str> = Vec::new();
    for r in &table1 {
        if !opponents.contains(&r.opponent.as_str()) {
            opponents.push(&r.opponent);
        }
    }
    for opp in opponents {
        let _ = writeln!(o, "<h3>vs {}</h3>\n<table class=\"data\">", escape(opp));
        thead(
            &mut o,
            &[
                "method",
                "scale",
                "#Re.",
                "#Ti.",
                "#W.R. [95 % CI]",
                "#W/D/L",
                "#n",
            ],
        );
        o.push_str("<tbody>\n");
        for r in table1.iter().filter(|r| r.opponent == opp) {
            let _ = writeln!(
                o,
                "<tr>{}{}{}{}{}{}{}</tr>",
                td(&r.method),
                td(&format!("V{}", r.scale)),
                tn(&format!("{:.2} ± {:.2}", r.re_mean, r.re_sd)),
                tn(&fmt_time(r.ti_mean_s)),
                tn(&format!(
                    "{:.2} [{:.2}, {:.2}]",
                    r.win_rate, r.win_rate_lo, r.win_rate_hi
                )),
                tn(&format!("{}/{}/{}", r.wins, r.draws, r.losses)),
                tn(&r.n.to_string())
            );
        }
        o.push_str("</tbody></table>\n");
    }

    // Pairwise.
    o.push_str("<h2 id=\"pairwise\">Pairwise win rates</h2>\n<p>Win rate of the row entrant against the column entrant, all scales and sweep points pooled (blank: they did not meet; cells coloured red 0, white ½, blue 1).</p>\n<table class=\"data matrix\"><thead><tr><th></th>");
    for n in &names {
        let _ = write!(o, "<th class=\"num\">{}</th>", escape(n));
    }
    o.push_str("</tr></thead><tbody>\n");
    for r in &names {
        let _ = write!(o, "<tr><th>{}</th>", escape(r));
        for c in &names {
            match pairwise.iter().find(|p| &p.row == r && &p.column == c) {
                Some(p) => {
                    let _ = write!(
                        o,
                        "<td class=\"num\" style=\"background:{}\" title=\"{}/{}/{} of {}\">{:.2}</td>",
                        heat(p.win_rate),
                        p.wins,
                        p.draws,
                        p.losses,
                        p.n,
                        p.win_rate
                    );
                }
                None => o.push_str("<td></td>"),
            }
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</tbody></table>\n");
    figure(&mut o, plots_dir, "pairwise", "Pairwise win-rate heatmap");

    // Ratings and SPRT.
    let _ = writeln!(
        o,
        "<h2 id=\"ratings\">Ratings</h2>\n<p>Bradley–Terry ratings on the Elo scale (mean 0; +400 means 10:1 odds), fitted to the colour-swapped pairs (each instance's two matches are one observation scoring the mean of their results), with {BT_PRIOR_DRAWS} virtual drawn pair per pairing so that a perfect record stays finite. Intervals: ±1.96 standard errors from the Fisher information.</p>\n<table class=\"data\">"
    );
    thead(&mut o, &["#rank", "entrant", "#Elo", "#95 % CI", "#pairs"]);
    o.push_str("<tbody>\n");
    for (i, r) in ratings.iter().enumerate() {
        let _ = writeln!(
            o,
            "<tr>{}{}{}{}{}</tr>",
            tn(&(i + 1).to_string()),
            td(&r.entrant),
            tn(&format!("{:+.0}", r.elo)),
            tn(&format!("[{:+.0}, {:+.0}]", r.elo_lo, r.elo_hi)),
            tn(&r.pairs.to_string())
        );
    }
    o.push_str("</tbody></table>\n");
    let _ = writeln!(
        o,
        "<h3 id=\"sprt\">Is A better than B? (SPRT)</h3>\n<p>Sequential probability ratio test on A's pair scores, H0: A − B = {:+} Elo, H1: A − B = {:+} Elo, α = {}, β = {}; bounds [{:.2}, {:.2}] (other hypotheses: <code>arena report DIR --sprt-elo0 … --sprt-elo1 …</code>).</p>\n<table class=\"data\">",
        sprt_spec.elo0,
        sprt_spec.elo1,
        sprt_spec.alpha,
        sprt_spec.beta,
        (sprt_spec.beta / (1.0 - sprt_spec.alpha)).ln(),
        ((1.0 - sprt_spec.beta) / sprt_spec.alpha).ln()
    );
    thead(
        &mut o,
        &[
            "A",
            "B",
            "#pairs",
            "#A's mean pair score",
            "#LLR",
            "verdict",
        ],
    );
    o.push_str("<tbody>\n");
    for r in &sprts {
        let _ = writeln!(
            o,
            "<tr>{}{}{}{}{}{}</tr>",
            td(&r.a),
            td(&r.b),
            tn(&r.pairs.to_string()),
            tn(&format!("{:.3}", r.score_a)),
            tn(&format!("{:.2}", r.llr)),
            td(&r.verdict)
        );
    }
    o.push_str("</tbody></table>\n");

    // Plots over scale.
    o.push_str("<h2 id=\"winrate-vs-scale\">Win rate vs scale</h2>\n<p>Each method against all its opponents, with Wilson 95 % bands.</p>\n");
    figure(&mut o, plots_dir, "winrate_vs_scale", "Win rate vs scale");
    o.push_str("<h2 id=\"decision-time\">Decision time vs scale</h2>\n<p>Mean wall-clock decision time per team-step (log scale).</p>\n");
    figure(
        &mut o,
        plots_dir,
        "decision_time_vs_scale",
        "Decision time vs scale",
    );

    // Sweep.
    if !m.sweep_axes.is_empty() {
        o.push_str("<h2 id=\"sweep\">Scenario sweep</h2>\n<p>Win rate of each method per sweep point (all opponents and scales pooled).</p>\n<table class=\"data\">");
        thead(
            &mut o,
            &[
                "method",
                "sweep point",
                "#W.R. [95 % CI]",
                "#Re. mean",
                "#n",
            ],
        );
        o.push_str("<tbody>\n");
        for r in &by_sweep {
            let _ = writeln!(
                o,
                "<tr>{}{}{}{}{}</tr>",
                td(&r.method),
                td(&r.sweep),
                tn(&format!(
                    "{:.2} [{:.2}, {:.2}]",
                    r.win_rate, r.win_rate_lo, r.win_rate_hi
                )),
                tn(&format!("{:.2}", r.re_mean)),
                tn(&r.n.to_string())
            );
        }
        o.push_str("</tbody></table>\n");
        if m.sweep_axes.len() >= 2 {
            for meth in tables::methods(t) {
                figure(
                    &mut o,
                    plots_dir,
                    &format!("sweep_{}", plots::slug(&meth)),
                    &format!("Sweep heatmap of {meth}"),
                );
            }
        } else {
            figure(&mut o, plots_dir, "sweep", "Win rate over the sweep");
        }
    }

    // Faults.
    o.push_str("<h2 id=\"faults\">Faults</h2>\n");
    if faults.is_empty() {
        o.push_str("<p>No strategy faulted.</p>\n");
    } else {
        let _ = writeln!(
            o,
            "<p>Every fault forfeits the match (SPEC §7); all records are in <code>{}</code>.</p>\n<table class=\"data\">",
            files::FAULTS
        );
        thead(
            &mut o,
            &["entrant", "kind", "#count", "first match", "message"],
        );
        o.push_str("<tbody>\n");
        for f in &faults {
            let link = replays
                .embeds
                .iter()
                .find(|e| e.match_id == f.example_match)
                .map(|e| format!(" <a href=\"#{}\">(replay)</a>", escape(&e.anchor)))
                .unwrap_or_default();
            let _ = writeln!(
                o,
                "<tr>{}{}{}<td><code>{}</code>{link}</td><td class=\"msg\">{}</td></tr>",
                td(&f.entrant),
                td(&f.kind),
                tn(&f.count.to_string()),
                escape(&f.example_match),
                escape(&f.example_message.replace('\n', " "))
            );
        }
        o.push_str("</tbody></table>\n");
    }

    // Replays.
    o.push_str("<h2 id=\"replays\">Replays</h2>\n");
    if replays.embeds.is_empty() && replays.notes.is_empty() {
        o.push_str("<p class=\"note\">No replays embedded.</p>\n");
    }
    for n in &replays.notes {
        let _ = writeln!(o, "<p class=\"note\">{}</p>", escape(n));
    }
    if !replays.embeds.is_empty() {
        o.push_str("<ul>\n");
        for e in &replays.embeds {
            let _ = writeln!(
                o,
                "<li><a href=\"#{}\">{}</a></li>",
                escape(&e.anchor),
                escape(&e.title)
            );
        }
        o.push_str("</ul>\n");
    }
    for e in &replays.embeds {
        let _ = writeln!(
            o,
            "<section class=\"replay\" id=\"{}\">\n<h3>{}</h3>\n<p class=\"why\">{} <span class=\"muted\">Replay file: <code>{}</code>.</span></p>",
            escape(&e.anchor),
            escape(&e.title),
            escape(&e.why),
            escape(&e.replay_file)
        );
        for w in &e.warnings {
            let _ = writeln!(o, "<p class=\"warn\">{}</p>", escape(w));
        }
        o.push_str(&e.fragment);
        o.push_str("\n</section>\n");
    }

    // Files.
    let _ = writeln!(
        o,
        "<h2 id=\"files\">Files</h2>\n<ul>\n<li><code>{}</code>: one row per match (schema {}), <code>{}</code>: fault records, <code>{}</code>: how this ran.</li>\n<li><code>{}/</code>: tidy CSVs (table1, table1_by_sweep, pairwise, by_scale, by_sweep, ratings, sprt, faults, team_results, matches_sorted).</li>\n<li><code>{}/</code>: PNG and SVG plots; <code>{}/</code>: the replays embedded above (JSON Lines, <code>arena replay FILE</code> opens one on its own).</li>\n<li><code>{}</code>: the same report in Markdown.</li>\n</ul>",
        files::MATCHES,
        arena_results::MATCH_CSV_SCHEMA,
        files::FAULTS,
        files::MANIFEST,
        files::TABLES_DIR,
        files::PLOTS_DIR,
        files::REPLAYS_DIR,
        files::REPORT
    );
    let _ = write!(
        o,
        "</main>\n<output id=\"report-state\" hidden></output>\n<script>{SCRIPT}</script>\n</body>\n</html>\n"
    );
    o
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

    #[test]
    fn heat_matches_the_heatmap_ends() {
        assert_eq!(heat(0.0), "#d6604d");
        assert_eq!(heat(0.5), "#ffffff");
        assert_eq!(heat(1.0), "#3182bd");
        assert_eq!(heat(f64::NAN), "#ffffff");
    }
}
