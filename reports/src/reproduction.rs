//! The paper-reproduction page: Table I with our numbers beside the paper's, Fig. 5 (V9 models
//! at V10–V20), Fig. 5_0 (message loss × sensor noise), all computed from finished tournament
//! directories (`configs/table1.toml`, `generalization.toml`, `robustness.toml`, and for Table I
//! on the paper's terms `table1-paper.toml`, `table1-paper-authors.toml`), never typed by hand.
//! `arena results` writes it (README, "Reproducing the paper").

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::data::{Tournament, load};
use crate::report::ReportError;
use crate::tables::{Table1Row, table1};

/// The paper's Table I win rates (%), SPEC §9: (method, opponent, [V5, V7, V9]).
pub const PAPER_TABLE1: [(&str, &str, [f64; 3]); 10] = [
    ("HRL", "Expert", [82.0, 84.0, 85.0]),
    ("HRL", "Heuristic", [84.0, 82.0, 81.0]),
    ("HRL/FB", "Expert", [53.0, 54.0, 56.0]),
    ("HRL/FB", "Heuristic", [59.0, 54.0, 52.0]),
    ("DRL", "Expert", [46.0, 47.0, 50.0]),
    ("DRL", "Heuristic", [46.0, 49.0, 47.0]),
    ("Expert", "Expert", [51.0, 50.0, 51.0]),
    ("Expert", "Heuristic", [52.0, 48.0, 46.0]),
    ("Heuristic", "Expert", [48.0, 52.0, 54.0]),
    ("Heuristic", "Heuristic", [49.0, 51.0, 50.0]),
];

/// The paper's win rate (%) of `method` against `opponent` at `scale`, if it reports one.
pub fn paper_win_rate(method: &str, opponent: &str, scale: u32) -> Option<f64> {
    let col = match scale {
        5 => 0,
        7 => 1,
        9 => 2,
        _ => return None,
    };
    PAPER_TABLE1
        .iter()
        .find(|(m, o, _)| *m == method && *o == opponent)
        .map(|(_, _, v)| v[col])
}

/// The opponent's name without the preset's " (opp.)" suffix.
fn base_name(s: &str) -> &str {
    s.strip_suffix(" (opp.)").unwrap_or(s)
}

/// The paper's name for an entrant: without " (opp.)" and then without " (paper)" (the
/// paper-terms presets' `Expert (paper)`, `Expert (paper) (opp.)` are the paper's Expert).
fn paper_name(s: &str) -> &str {
    let s = base_name(s);
    s.strip_suffix(" (paper)").unwrap_or(s)
}

/// Which run directories to read; any may be absent (its section then says so).
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// A finished `configs/table1.toml` run.
    pub table1: Option<PathBuf>,
    /// A finished `configs/generalization.toml` run.
    pub generalization: Option<PathBuf>,
    /// A finished `configs/robustness.toml` run.
    pub robustness: Option<PathBuf>,
    /// A finished `configs/generalization-paper.toml` run (Fig. 5 against the paper's
    /// baselines, SPEC's rules).
    pub generalization_paper: Option<PathBuf>,
    /// A finished `configs/generalization-paper-authors.toml` run (the same, authors' rules).
    pub generalization_paper_authors: Option<PathBuf>,
    /// A finished `configs/robustness-paper.toml` run (Fig. 5_0 against the paper's baselines,
    /// SPEC's rules).
    pub robustness_paper: Option<PathBuf>,
    /// A finished `configs/robustness-paper-authors.toml` run (the same, authors' rules).
    pub robustness_paper_authors: Option<PathBuf>,
    /// A finished `configs/table1-paper.toml` run (Table I on the paper's terms, SPEC's rules).
    pub table1_paper: Option<PathBuf>,
    /// A finished `configs/table1-paper-authors.toml` run (the same under the authors' rules).
    pub table1_paper_authors: Option<PathBuf>,
    /// The learning-curve figure (Fig. 4) to link, relative to the page.
    pub fig4: Option<String>,
}

fn pct(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

fn loaded(dir: &Option<PathBuf>) -> Result<Option<(PathBuf, Tournament)>, ReportError> {
    match dir {
        Some(d) => Ok(Some((d.clone(), load(d)?))),
        None => Ok(None),
    }
}

fn seeds_line(t: &Tournament, dir: &Path) -> String {
    let n = t.rows.len();
    format!(
        "From `{}` ({} matches, configuration `{}`).\n",
        dir.display(),
        n,
        t.manifest.tournament
    )
}

/// Table I: ours (W.R. with Wilson 95 % interval, W/D/L, Re., Ti.) and the paper's W.R.
fn table1_section(out: &mut String, dir: &Path, t: &Tournament) {
    out.push_str("### Table I\n\n");
    table1_table(out, dir, t);
}

/// The body of a Table I section: where it comes from, the table and the targets. Opponents
/// are shown without " (opp.)"; the paper's numbers are looked up under [`paper_name`].
fn table1_table(out: &mut String, dir: &Path, t: &Tournament) {
    let rows = table1(t, false);
    out.push_str(&seeds_line(t, dir));
    out.push_str(
        "\n| opponent | method | scale | W.R. % (95 % CI) | paper W.R. % | W / D / L | Re. | Ti. (ms) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let opp = base_name(&r.opponent);
        let paper = paper_win_rate(paper_name(&r.method), paper_name(opp), r.scale)
            .map_or_else(|| "—".to_string(), |v| format!("{v:.0}"));
        let _ = writeln!(
            out,
            "| {opp} | {} | V{} | {} [{}, {}] | {paper} | {} / {} / {} | {:.1} ± {:.1} | {:.3} |",
            r.method,
            r.scale,
            pct(r.win_rate),
            pct(r.win_rate_lo),
            pct(r.win_rate_hi),
            r.wins,
            r.draws,
            r.losses,
            r.re_mean,
            r.re_sd,
            1000.0 * r.ti_mean_s
        );
    }
    out.push('\n');
    targets(out, &rows);
}

/// The paper's claims, checked cell by cell on Table I.
fn targets(out: &mut String, rows: &[Table1Row]) {
    let wr = |m: &str, o: &str, s: u32| {
        rows.iter()
            .find(|r| paper_name(&r.method) == m && paper_name(&r.opponent) == o && r.scale == s)
            .map(|r| r.win_rate)
    };
    out.push_str("Targets (the paper's claims), per opponent and scale:\n\n");
    for o in ["Expert", "Heuristic"] {
        for s in [5, 7, 9] {
            let (h, fb, d) = (wr("HRL", o, s), wr("HRL/FB", o, s), wr("DRL", o, s));
            let Some(h) = h else {
                let _ = writeln!(out, "- vs {o} V{s}: HRL not played");
                continue;
            };
            let order = match (fb, d) {
                (Some(fb), Some(d)) => format!(
                    "; HRL > HRL/FB > DRL: {} ({} > {} > {})",
                    if h > fb && fb > d { "yes" } else { "no" },
                    pct(h),
                    pct(fb),
                    pct(d)
                ),
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "- vs {o} V{s}: HRL ≥ 80 %: {} ({} %){order}",
                if h >= 0.8 { "met" } else { "missed" },
                pct(h)
            );
        }
    }
    out.push('\n');
}

/// Table I on the paper's terms: the blue methods against the paper's own baselines, under
/// SPEC's rules and under the authors' rules, each beside the paper's numbers.
fn table1_paper_section(
    out: &mut String,
    spec: Option<(PathBuf, Tournament)>,
    authors: Option<(PathBuf, Tournament)>,
) {
    out.push_str(
        "### Table I on the paper's terms\n\nThe blue methods against the paper's own baselines as its authors wrote them (`expert-paper`, `heuristic-paper`: docs/baselines.md), beside the paper's numbers; the Table I above plays our stronger baselines.\n\n",
    );
    for (title, run, flag) in [
        ("SPEC's rules", spec, "--table1-paper"),
        (
            "The authors' rules (`configs/params/authors.toml`)",
            authors,
            "--table1-paper-authors",
        ),
    ] {
        let _ = writeln!(out, "#### {title}\n");
        match run {
            Some((d, t)) => table1_table(out, &d, &t),
            None => {
                let _ = writeln!(out, "Not run (pass {flag} DIR).\n");
            }
        }
    }
}

/// Fig. 5: win rate per method, opponent and scale of the generalisation run.
fn generalization_section(out: &mut String, dir: &Path, t: &Tournament, fig: &Figure) {
    let rows = table1(t, false);
    let _ = writeln!(out, "{}\n", fig.heading);
    out.push_str(&seeds_line(t, dir));
    let scales: Vec<u32> = {
        let mut s: Vec<u32> = rows.iter().map(|r| r.scale).collect();
        s.sort_unstable();
        s.dedup();
        s
    };
    let _ = write!(out, "\nWin rate %:\n\n| method | opponent |");
    for s in &scales {
        let _ = write!(out, " V{s} |");
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(scales.len()));
    out.push('\n');
    let mut by: BTreeMap<(usize, String), BTreeMap<u32, f64>> = BTreeMap::new();
    let order: Vec<String> = rows.iter().map(|r| r.method.clone()).collect();
    for r in &rows {
        let k = order.iter().position(|m| *m == r.method).unwrap_or(0);
        by.entry((k, format!("{}|{}", r.method, base_name(&r.opponent))))
            .or_default()
            .insert(r.scale, r.win_rate);
    }
    for ((_, key), cells) in &by {
        let (m, o) = key.split_once('|').unwrap_or((key, ""));
        let _ = write!(out, "| {m} | {o} |");
        for s in &scales {
            let _ = write!(out, " {} |", cells.get(s).map_or("—".into(), |v| pct(*v)));
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "\n![Fig. 5: win rate vs scale with 95 % bands](img/{})\n\n(`{}`)\n",
        fig.image,
        dir.join(fig.source).display()
    );
}

/// Fig. 5_0: win rate of each method per sweep point (opponents pooled).
fn robustness_section(out: &mut String, dir: &Path, t: &Tournament, fig: &Figure) {
    let rows = table1(t, true);
    let _ = writeln!(out, "{}\n", fig.heading);
    out.push_str(&seeds_line(t, dir));
    let mut cells: BTreeMap<(String, String), (u32, u32)> = BTreeMap::new();
    for r in &rows {
        let c = cells
            .entry((r.method.clone(), r.sweep.clone()))
            .or_default();
        c.0 += r.wins;
        c.1 += r.n;
    }
    out.push_str("\n| method | sweep point | matches | W.R. % |\n|---|---|---|---|\n");
    for ((m, s), (w, n)) in &cells {
        let _ = writeln!(
            out,
            "| {m} | {s} | {n} | {} |",
            pct(*w as f64 / (*n).max(1) as f64)
        );
    }
    // The paper's claim: ≥ 73 % with message loss < 10 % and sensor noise ≤ 5 %.
    let axis = |sweep: &str, name: &str| {
        sweep.split(';').find_map(|kv| {
            let (k, v) = kv.split_once('=')?;
            (k == name).then(|| v.parse::<f64>().ok()).flatten()
        })
    };
    let inside: Vec<(&String, f64)> = cells
        .iter()
        .filter(|((m, sw), _)| {
            m == "HRL"
                && axis(sw, "message_loss").is_some_and(|l| l < 0.1)
                && axis(sw, "sensor_noise").is_some_and(|n| n <= 0.05)
        })
        .map(|((_, sw), (w, n))| (sw, *w as f64 / (*n).max(1) as f64))
        .collect();
    if let Some((sw, worst)) = inside.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
        let _ = writeln!(
            out,
            "\nTarget (the paper's Fig. 5_0): HRL ≥ 73 % at every point with message loss < 10 % and sensor noise ≤ 5 %: {} (lowest {} % at {sw}).",
            if *worst >= 0.73 { "met" } else { "missed" },
            pct(*worst)
        );
    }
    let _ = writeln!(
        out,
        "\n![Fig. 5_0: HRL win rate over message loss × sensor noise](img/{})\n\n(`{}`; the other methods' heatmaps beside it)\n",
        fig.image,
        dir.join(fig.source).display()
    );
}

/// One figure section of the page: its heading, the plot it copies from its run and the name
/// of the copy under `img/`.
struct Figure {
    heading: &'static str,
    source: &'static str,
    image: &'static str,
    run: fn(&Inputs) -> &Option<PathBuf>,
    flag: &'static str,
    generalization: bool,
}

/// The Fig. 5 and Fig. 5_0 sections, in page order.
const FIGURES: [Figure; 6] = [
    Figure {
        heading: "### Fig. 5: V9 models at V10–V20",
        source: "plots/winrate_vs_scale.png",
        image: "fig5.png",
        run: |i| &i.generalization,
        flag: "--generalization",
        generalization: true,
    },
    Figure {
        heading: "### Fig. 5_0: message loss × sensor noise",
        source: "plots/sweep_HRL.png",
        image: "fig5_0_hrl.png",
        run: |i| &i.robustness,
        flag: "--robustness",
        generalization: false,
    },
    Figure {
        heading: "### Fig. 5 on the paper's terms, SPEC's rules: V9 models at V10–V20 against `expert-paper` and `heuristic-paper`",
        source: "plots/winrate_vs_scale.png",
        image: "fig5_paper.png",
        run: |i| &i.generalization_paper,
        flag: "--generalization-paper",
        generalization: true,
    },
    Figure {
        heading: "### Fig. 5 on the paper's terms, the authors' rules: V9 models at V10–V20 against `expert-paper` and `heuristic-paper`",
        source: "plots/winrate_vs_scale.png",
        image: "fig5_paper_authors.png",
        run: |i| &i.generalization_paper_authors,
        flag: "--generalization-paper-authors",
        generalization: true,
    },
    Figure {
        heading: "### Fig. 5_0 on the paper's terms, SPEC's rules: message loss × sensor noise against `expert-paper` and `heuristic-paper`",
        source: "plots/sweep_HRL.png",
        image: "fig5_0_hrl_paper.png",
        run: |i| &i.robustness_paper,
        flag: "--robustness-paper",
        generalization: false,
    },
    Figure {
        heading: "### Fig. 5_0 on the paper's terms, the authors' rules: message loss × sensor noise against `expert-paper` and `heuristic-paper`",
        source: "plots/sweep_HRL.png",
        image: "fig5_0_hrl_paper_authors.png",
        run: |i| &i.robustness_paper_authors,
        flag: "--robustness-paper-authors",
        generalization: false,
    },
];

/// Renders the page from the runs in `inputs`.
pub fn render(inputs: &Inputs) -> Result<String, ReportError> {
    let mut out = String::from(
        "## Reproduction of the paper's results\n\nGenerated by `arena results` from finished tournament runs (README, \"Reproducing the paper\"); do not edit by hand.\n\n",
    );
    match loaded(&inputs.table1)? {
        Some((d, t)) => table1_section(&mut out, &d, &t),
        None => out.push_str("### Table I\n\nNot run (pass --table1 DIR).\n\n"),
    }
    let spec = loaded(&inputs.table1_paper)?;
    let authors = loaded(&inputs.table1_paper_authors)?;
    table1_paper_section(&mut out, spec, authors);
    if let Some(f) = &inputs.fig4 {
        let _ = writeln!(
            out,
            "### Fig. 4: learning curves\n\n![learning curves]({f})\n"
        );
    }
    for fig in &FIGURES {
        match loaded((fig.run)(inputs))? {
            Some((d, t)) if fig.generalization => generalization_section(&mut out, &d, &t, fig),
            Some((d, t)) => robustness_section(&mut out, &d, &t, fig),
            None => {
                let _ = writeln!(out, "{}\n\nNot run (pass {} DIR).\n", fig.heading, fig.flag);
            }
        }
    }
    Ok(out)
}

/// The line before the generated part of a page.
pub const BEGIN: &str = "<!-- BEGIN generated by `arena results` -->";
/// The line after it.
pub const END: &str = "<!-- END generated by `arena results` -->";

/// `page` with the generated part between [`BEGIN`] and [`END`] replaced by `generated` (added
/// at the end when the markers are absent), so hand-written text around it is kept.
pub fn splice(page: &str, generated: &str) -> String {
    let block = format!("{BEGIN}\n{}\n{END}\n", generated.trim_end());
    match (page.find(BEGIN), page.find(END)) {
        (Some(b), Some(e)) if e > b => {
            let after = &page[e + END.len()..];
            format!(
                "{}{block}{}",
                &page[..b],
                after.strip_prefix('\n').unwrap_or(after)
            )
        }
        _ if page.is_empty() => block,
        _ => format!("{}\n\n{block}", page.trim_end()),
    }
}

/// The figures the page shows, copied from the runs into `img/` beside the page:
/// (run, file in the run, name under `img/`).
fn figures(inputs: &Inputs) -> Vec<(PathBuf, &'static str)> {
    FIGURES
        .iter()
        .filter_map(|f| {
            (f.run)(inputs)
                .as_ref()
                .map(|d| (d.join(f.source), f.image))
        })
        .collect()
}

/// Renders the generated part and writes it into `path` ([`splice`]: the rest of an existing
/// page is kept), copying its figures into `img/` beside it.
pub fn write(inputs: &Inputs, path: &Path) -> Result<(), ReportError> {
    let generated = render(inputs)?;
    let img = path.parent().unwrap_or(Path::new(".")).join("img");
    for (from, name) in figures(inputs) {
        if !from.exists() {
            continue;
        }
        let err = |e: std::io::Error| ReportError::Write {
            path: img.join(name),
            message: e.to_string(),
        };
        std::fs::create_dir_all(&img).map_err(err)?;
        std::fs::copy(&from, img.join(name)).map_err(err)?;
    }
    let page = match std::fs::read_to_string(path) {
        Ok(p) => p,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => {
            return Err(ReportError::Write {
                path: path.to_owned(),
                message: e.to_string(),
            });
        }
    };
    std::fs::write(path, splice(&page, &generated)).map_err(|e| ReportError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_numbers_are_spec_section_9() {
        assert_eq!(paper_win_rate("HRL", "Expert", 9), Some(85.0));
        assert_eq!(paper_win_rate("HRL/FB", "Heuristic", 5), Some(59.0));
        assert_eq!(paper_win_rate("DRL", "Expert", 7), Some(47.0));
        assert_eq!(paper_win_rate("HRL", "Expert", 10), None);
        assert_eq!(base_name("Expert (opp.)"), "Expert");
        assert_eq!(paper_name("Expert (paper) (opp.)"), "Expert");
        assert_eq!(paper_name("Heuristic (paper)"), "Heuristic");
        assert_eq!(paper_name("HRL/FB"), "HRL/FB");
    }

    #[test]
    fn splicing_keeps_the_hand_written_text() {
        let first = splice("# Results\n\nhand text\n", "gen 1");
        assert!(first.starts_with("# Results\n\nhand text\n\n"));
        assert!(first.contains("gen 1"));
        let second = splice(&format!("{first}tail\n"), "gen 2");
        assert!(
            second.contains("hand text") && second.contains("gen 2") && second.ends_with("tail\n")
        );
        assert!(!second.contains("gen 1"));
        assert_eq!(splice("", "g"), format!("{BEGIN}\ng\n{END}\n"));
    }

    #[test]
    fn a_missing_run_is_reported_not_invented() {
        let page = render(&Inputs::default()).expect("render");
        assert!(page.contains("Not run (pass --table1 DIR)"));
        assert!(page.contains("Not run (pass --table1-paper DIR)"));
        assert!(page.contains("Not run (pass --table1-paper-authors DIR)"));
        assert!(!page.contains("| HRL |"));
        let err = render(&Inputs {
            table1: Some("/nonexistent/run".into()),
            ..Inputs::default()
        });
        assert!(err.is_err());
        let err = render(&Inputs {
            table1_paper_authors: Some("/nonexistent/run".into()),
            ..Inputs::default()
        });
        assert!(err.is_err());
    }
}
