//! `arena results` end to end: from five tiny finished tournaments (rush entered as `HRL`,
//! idle as `Expert` or `Expert (paper) (opp.)`, so the paper's numbers apply) it writes the
//! reproduction page into an existing page between its markers, keeping the hand-written text,
//! with Table I's numbers (against the strong baselines, and on the paper's terms under both
//! rule sets) as matches.csv has them and the figures copied beside the page; bad input exits 2
//! and says why.

use std::path::{Path, PathBuf};

use crate::common::{arena_output as run, assert_ok, errors, png_size, text};
use arena_results::{MatchRow, Outcome, files};
use reports::reproduction::{BEGIN, END};

/// Writes a round robin of `HRL` (rush) against `Expert` (idle) and runs it into `dir/name`
/// (with its report, which draws the plots the page copies).
fn tournament(dir: &Path, name: &str, scales: &str, seeds: u32, extra: &str) -> PathBuf {
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(
        &config,
        format!(
            r#"name = "{name}"
format = "round-robin"
scales = {scales}
[seeds.training]
start = 0
count = 10
[seeds.evaluation]
start = 7000
count = {seeds}
{extra}
[[entrants]]
name = "HRL"
plugin = "rush"
[[entrants]]
name = "Expert"
plugin = "idle"
"#
        ),
    )
    .expect("write config");
    let out = dir.join(name);
    assert_ok(&run(&[
        "tournament",
        config.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
        "--jobs",
        "2",
    ]));
    out
}

/// Writes a gauntlet of `HRL` (rush) against `Expert (paper) (opp.)` (idle) at V5 on 2
/// instances, as `configs/table1-paper*.toml` name them, and runs it into `dir/name`.
fn paper_tournament(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(
        &config,
        format!(
            r#"name = "{name}"
format = "gauntlet"
candidates = ["HRL"]
field = ["Expert (paper) (opp.)"]
scales = [5]
[seeds.training]
start = 0
count = 10
[seeds.evaluation]
start = 7000
count = 2
[[entrants]]
name = "HRL"
plugin = "rush"
[[entrants]]
name = "Expert (paper) (opp.)"
plugin = "idle"
{extra}
"#
        ),
    )
    .expect("write config");
    let out = dir.join(name);
    assert_ok(&run(&[
        "tournament",
        config.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
        "--jobs",
        "2",
    ]));
    out
}

/// HRL's wins, draws and losses in a run's rows.
fn hrl_wdl(rows: &[MatchRow]) -> (u32, u32, u32) {
    let (mut w, mut d, mut l) = (0, 0, 0);
    for r in rows {
        let outcome = if r.entrant_a == "HRL" {
            r.outcome_a()
        } else {
            r.outcome_b()
        };
        match outcome {
            Outcome::Win => w += 1,
            Outcome::Draw => d += 1,
            Outcome::Loss => l += 1,
        }
    }
    (w, d, l)
}

fn rows(dir: &Path) -> Vec<MatchRow> {
    let text = std::fs::read_to_string(dir.join(files::MATCHES)).expect("matches.csv");
    reports::data::parse_rows(&text).0
}

#[test]
fn results_writes_the_page_from_finished_runs() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let table1 = tournament(tmp.path(), "t1", "[5]", 2, "");
    let general = tournament(tmp.path(), "gen", "[3, 5]", 1, "");
    let sweep = "[[sweep]]\nparam = \"message_loss\"\nvalues = [0.0, 0.2]\n\
                 [[sweep]]\nparam = \"sensor_noise\"\nvalues = [0.0, 0.05]\n";
    let robust = tournament(tmp.path(), "rob", "[3]", 1, sweep);
    let paper = paper_tournament(tmp.path(), "t1p", "");
    // The authors' rules, as configs/table1-paper-authors.toml inlines them.
    let authors_rules = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/params/authors.toml"),
    )
    .expect("configs/params/authors.toml");
    let authors = paper_tournament(tmp.path(), "t1pa", &format!("[params]\n{authors_rules}"));

    // An existing page: hand-written text around an old generated part.
    let docs = tmp.path().join("docs");
    std::fs::create_dir_all(&docs).expect("docs");
    let page = docs.join("results.md");
    std::fs::write(
        &page,
        format!(
            "# Results\n\nhand-written intro\n\n{BEGIN}\nstale numbers\n{END}\nhand-written tail\n"
        ),
    )
    .expect("page");
    let out = run(&[
        "results",
        "--table1",
        table1.to_str().expect("utf8"),
        "--generalization",
        general.to_str().expect("utf8"),
        "--robustness",
        robust.to_str().expect("utf8"),
        "--table1-paper",
        paper.to_str().expect("utf8"),
        "--table1-paper-authors",
        authors.to_str().expect("utf8"),
        "--fig4",
        "img/curves.png",
        "--out",
        page.to_str().expect("utf8"),
    ]);
    assert_ok(&out);
    assert_eq!(out.status.code(), Some(0));
    assert!(
        text(&out).contains(&format!("wrote {}", page.display())),
        "{}",
        text(&out)
    );
    let md = std::fs::read_to_string(&page).expect("page written");
    assert!(
        md.starts_with("# Results\n\nhand-written intro\n\n"),
        "{md}"
    );
    assert!(md.ends_with(&format!("{END}\nhand-written tail\n")), "{md}");
    assert_eq!(md.matches(BEGIN).count(), 1, "{md}");
    assert!(!md.contains("stale numbers"), "{md}");

    // Table I: HRL against Expert at V5, counted here from matches.csv, beside the paper's 82 %.
    let t1 = rows(&table1);
    assert_eq!(t1.len(), 2 * 2, "2 seeds × 2 colours");
    assert!(
        md.contains(&format!(
            "From `{}` (4 matches, configuration `t1`).",
            table1.display()
        )),
        "{md}"
    );
    let (w, d, l) = hrl_wdl(&t1);
    let rate = 100.0 * f64::from(w) / 4.0;
    let row = md
        .lines()
        .find(|line| line.starts_with("| Expert | HRL | V5 |"))
        .unwrap_or_else(|| panic!("no Table I row of HRL vs Expert at V5 in\n{md}"));
    assert!(row.contains(&format!("| {rate:.1} [")), "{row}");
    assert!(row.contains(&format!("| 82 | {w} / {d} / {l} |")), "{row}");
    assert!(
        md.contains(&format!(
            "- vs Expert V5: HRL ≥ 80 %: {} ({rate:.1} %)",
            if rate >= 80.0 { "met" } else { "missed" }
        )),
        "{md}"
    );
    assert!(md.contains("- vs Heuristic V5: HRL not played"), "{md}");

    // Table I on the paper's terms: each run in its own subsection, HRL against the paper's
    // Expert beside the paper's 82 %, counted here from each run's matches.csv.
    let (_, terms) = md
        .split_once("### Table I on the paper's terms\n")
        .unwrap_or_else(|| panic!("no paper-terms section in\n{md}"));
    let (terms, _) = terms.split_once("### Fig.").expect("Fig. sections follow");
    let (spec_part, authors_part) = terms
        .split_once("#### The authors' rules")
        .unwrap_or_else(|| panic!("no authors' rules subsection in\n{terms}"));
    assert!(spec_part.contains("#### SPEC's rules\n"), "{terms}");
    for (part, dir, name) in [(spec_part, &paper, "t1p"), (authors_part, &authors, "t1pa")] {
        let played = rows(dir);
        assert_eq!(played.len(), 2 * 2, "{name}: 2 seeds × 2 colours");
        assert!(
            part.contains(&format!(
                "From `{}` (4 matches, configuration `{name}`).",
                dir.display()
            )),
            "{name}\n{part}"
        );
        let (w, d, l) = hrl_wdl(&played);
        let rate = 100.0 * f64::from(w) / 4.0;
        let row = part
            .lines()
            .find(|line| line.starts_with("| Expert (paper) | HRL | V5 |"))
            .unwrap_or_else(|| panic!("{name}: no row of HRL vs Expert (paper) at V5 in\n{part}"));
        assert!(row.contains(&format!("| {rate:.1} [")), "{row}");
        assert!(row.contains(&format!("| 82 | {w} / {d} / {l} |")), "{row}");
        assert!(
            part.contains(&format!(
                "- vs Expert V5: HRL ≥ 80 %: {} ({rate:.1} %)",
                if rate >= 80.0 { "met" } else { "missed" }
            )),
            "{name}\n{part}"
        );
    }

    // Fig. 4 is linked as given; Fig. 5 has a column per scale; Fig. 5_0 a row per sweep point.
    assert!(md.contains("![learning curves](img/curves.png)"), "{md}");
    assert!(md.contains("| method | opponent | V3 | V5 |"), "{md}");
    assert!(
        md.lines().any(|l| l.starts_with("| HRL | Expert |")),
        "{md}"
    );
    for point in [
        "message_loss=0.0;sensor_noise=0.0",
        "message_loss=0.0;sensor_noise=0.05",
        "message_loss=0.2;sensor_noise=0.0",
        "message_loss=0.2;sensor_noise=0.05",
    ] {
        assert!(
            md.contains(&format!("| HRL | {point} | 2 |")),
            "{point}\n{md}"
        );
    }
    assert!(
        md.contains("Target (the paper's Fig. 5_0): HRL ≥ 73 % at every point"),
        "{md}"
    );
    for fig in ["fig5.png", "fig5_0_hrl.png"] {
        let bytes = std::fs::read(docs.join("img").join(fig)).expect("figure copied");
        let (w, h) = png_size(&bytes);
        assert!(w > 100 && h > 100, "{fig}: {w}×{h}");
    }
}

#[test]
fn results_without_runs_or_with_a_bad_run_exits_2_and_says_why() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let page = tmp.path().join("results.md");
    let page_arg = page.to_str().expect("utf8");

    let out = run(&["results", "--out", page_arg]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = errors(&out);
    assert!(err.contains("nothing to report"), "{err}");
    assert!(err.contains("--table1,"), "{err}");
    assert!(
        err.contains("--robustness-paper-authors with a directory"),
        "{err}"
    );

    let empty = tmp.path().join("not-a-run");
    std::fs::create_dir_all(&empty).expect("dir");
    let out = run(&[
        "results",
        "--table1",
        empty.to_str().expect("utf8"),
        "--out",
        page_arg,
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = errors(&out);
    assert!(err.contains(&format!("writing {page_arg}")), "{err}");
    let manifest = empty.join(files::MANIFEST);
    assert!(
        err.contains(&format!("cannot read {}", manifest.display())),
        "{err}"
    );
    assert!(err.contains("written by `arena tournament`"), "{err}");
    assert!(!page.exists(), "nothing written");
}
