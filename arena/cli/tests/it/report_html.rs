//! `arena report DIR --html` end to end: a tiny round robin of rush, idle and the test plugin
//! `mock-faulty` (which returns an error at step 5, so all its matches are forfeits), then the
//! HTML report: self-contained (nothing fetched from the network), holding the numbers of
//! matches.csv, with one replay viewer per chosen match (closest, longest, every fault, capped),
//! each re-played into `replays/` with the recorded outcome.

use std::{
    collections::BTreeSet,
    path::{Path, PathBuf},
    process::Output,
};

use arena_host::replay::read_replay;

use crate::common::{arena_output as run, assert_ok, faulty_plugin};
use arena_results::{EndReason, MatchRow, Outcome, Winner, files};
use arena_tournament::rerun::safe_key;

/// Asserts that `out` is a success and returns its stdout.
fn ok(out: &Output) -> String {
    assert_ok(out);
    crate::common::text(out)
}

/// rush, idle and a plugin that errors at step 5, at V3 on one instance: 6 matches, 4 faulted.
fn tournament(dir: &Path) -> PathBuf {
    let faulty = faulty_plugin();
    let text = format!(
        r#"name = "html"
format = "round-robin"
scales = [3]
[seeds.evaluation]
start = 5000
count = 1
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
[[entrants]]
name = "broken"
plugin = {faulty:?}
config = {{ fault = "error", at_step = 5 }}
"#
    );
    let cfg = dir.join("html.toml");
    std::fs::write(&cfg, text).expect("write config");
    let out = dir.join("html");
    ok(&run(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
        "--no-report",
        "--quiet",
    ]));
    out
}

fn rows(dir: &Path) -> Vec<MatchRow> {
    let text = std::fs::read_to_string(dir.join(files::MATCHES)).expect("matches.csv");
    reports::data::parse_rows(&text).0
}

fn viewers(html: &str) -> usize {
    html.matches("<iframe class=\"arena-replay\"").count()
}

/// Nothing in the page (the viewers' srcdoc included, where quotes are escaped) loads from the
/// network.
fn assert_self_contained(html: &str) {
    for bad in [
        "src=\"http",
        "href=\"http",
        "src=&quot;http",
        "href=&quot;http",
        "url(http",
        "url(&quot;http",
        "@import",
        "<link ",
        "&lt;link ",
    ] {
        assert!(!html.contains(bad), "report.html holds {bad:?}");
    }
    assert!(!html.contains("http://") && !html.contains("https://"));
}

#[test]
fn html_report_is_self_contained_with_the_csv_numbers_and_replays() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tournament(tmp.path());
    let d = dir.to_str().expect("utf8");
    let stdout = ok(&run(&["report", d, "--html"]));
    assert!(stdout.contains("report.html"), "{stdout}");
    let html = std::fs::read_to_string(dir.join(files::REPORT_HTML)).expect("report.html");
    assert_self_contained(&html);

    let rows = rows(&dir);
    assert_eq!(rows.len(), 3 * 2, "3 pairings × 2 colours");
    let faulted: Vec<&MatchRow> = rows
        .iter()
        .filter(|r| r.blue_faults + r.red_faults > 0)
        .collect();
    assert_eq!(faulted.len(), 4, "every match of `broken` is a forfeit");

    // Table I: rush against idle, W/D/L and n from the rows.
    let vs: Vec<&MatchRow> = rows
        .iter()
        .filter(|r| r.entrant_a == "rush" && r.entrant_b == "idle")
        .collect();
    let count = |o: Outcome| vs.iter().filter(|r| r.outcome_a() == o).count();
    let wdl = format!(
        "<td class=\"num\">{}/{}/{}</td><td class=\"num\">{}</td></tr>",
        count(Outcome::Win),
        count(Outcome::Draw),
        count(Outcome::Loss),
        vs.len()
    );
    let table1_row = html
        .lines()
        .find(|l| l.starts_with("<tr><td>rush</td><td>V3</td>") && l.ends_with(&wdl))
        .unwrap_or_else(|| panic!("no Table I row of rush ending {wdl:?}"));
    let (mean, sd) =
        reports::stats::mean_sd(&vs.iter().map(|r| r.metrics_a().re).collect::<Vec<_>>());
    assert!(
        table1_row.contains(&format!("{mean:.2} ± {sd:.2}")),
        "{table1_row}"
    );
    // The fault table: `broken` faulted once in each of its 4 matches.
    assert!(
        html.contains("<tr><td>broken</td><td>error</td><td class=\"num\">4</td>"),
        "fault table row missing"
    );
    // The plots are inline PNGs.
    assert!(html.matches("<img src=\"data:image/png;base64,").count() >= 3);

    // Viewers: the closest decisive match and the longest (maybe the same one), then the 4
    // faulted matches.
    let clean: Vec<&MatchRow> = rows
        .iter()
        .filter(|r| r.blue_faults + r.red_faults == 0)
        .collect();
    let margin = clean
        .iter()
        .filter(|r| r.winner != Winner::Draw)
        .map(|r| r.blue_survivors.abs_diff(r.red_survivors))
        .min()
        .expect("rush beats idle at least once");
    let longest = rows.iter().map(|r| r.steps).max().expect("rows");
    let plural = |n: u32, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    assert!(html.contains(&format!(
        "Closest decisive match (won by {})",
        plural(margin, "survivor")
    )));
    assert!(html.contains(&format!("Longest match ({})", plural(longest, "step"))));
    let both = html.contains("<h3>Closest + longest");
    let expected = faulted.len() + if both { 1 } else { 2 };
    assert_eq!(viewers(&html), expected);
    assert!(
        !html.contains("differs from the recorded one"),
        "a re-played match differs"
    );

    // Each faulted match was re-played into replays/ with the recorded outcome.
    for r in &faulted {
        let path = dir
            .join(files::REPLAYS_DIR)
            .join(format!("{}.jsonl", safe_key(&r.match_id)));
        let replay = read_replay(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let end = replay.end.expect("an end record");
        assert_eq!(end.winner, r.winner, "{}", r.match_id);
        assert_eq!(end.steps, r.steps, "{}", r.match_id);
        assert_eq!(end.faults.len() as u32, r.blue_faults + r.red_faults);
        assert!(html.contains(&format!("replays/{}.jsonl", safe_key(&r.match_id))));
    }
    let files_written: BTreeSet<PathBuf> = std::fs::read_dir(dir.join(files::REPLAYS_DIR))
        .expect("replays dir")
        .map(|e| e.expect("entry").path())
        .collect();
    assert_eq!(files_written.len(), expected);

    // A cap of 3 keeps the closest/longest first and says how many faults were left out.
    let capped = tmp.path().join("capped");
    std::fs::create_dir_all(&capped).expect("mkdir");
    for f in [
        files::MATCHES,
        files::FAULTS,
        files::MANIFEST,
        files::CONFIG,
    ] {
        std::fs::copy(dir.join(f), capped.join(f)).expect("copy");
    }
    ok(&run(&[
        "report",
        capped.to_str().expect("utf8"),
        "--html",
        "--max-replays",
        "3",
    ]));
    let html3 = std::fs::read_to_string(capped.join(files::REPORT_HTML)).expect("capped html");
    assert_eq!(viewers(&html3), 3);
    let shown = 3 - if both { 1 } else { 2 };
    assert!(
        html3.contains(&format!(
            "{shown} of {} faulted matches are shown (cap of 3 replays",
            faulted.len()
        )),
        "cap note missing"
    );

    // Without tournament.toml nothing can be re-played: the page is still written, and says so.
    std::fs::remove_file(capped.join(files::CONFIG)).expect("rm config");
    let out = run(&["report", capped.to_str().expect("utf8"), "--html"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no replays in report.html"));
    let bare = std::fs::read_to_string(capped.join(files::REPORT_HTML)).expect("bare html");
    assert_eq!(viewers(&bare), 0);
    assert!(bare.contains("no replays in report.html") && bare.contains(files::CONFIG));

    // A changed plugin version and a recorded row that the re-play does not reproduce are
    // both warned about, in the page and on stderr.
    let edited = tmp.path().join("edited");
    std::fs::create_dir_all(&edited).expect("mkdir");
    for f in [files::FAULTS, files::CONFIG] {
        std::fs::copy(dir.join(f), edited.join(f)).expect("copy");
    }
    let manifest = std::fs::read_to_string(dir.join(files::MANIFEST)).expect("manifest");
    let mut m: arena_results::Manifest = serde_json::from_str(&manifest).expect("parses");
    let idle = m
        .entrants
        .iter_mut()
        .find(|e| e.name == "idle")
        .expect("idle");
    idle.version = "0.0.1-old".into();
    std::fs::write(
        edited.join(files::MANIFEST),
        serde_json::to_string(&m).expect("json"),
    )
    .expect("write manifest");
    let target = faulted[0].match_id.clone();
    let mut w = csv::Writer::from_path(edited.join(files::MATCHES)).expect("csv");
    for r in &rows {
        let mut r = r.clone();
        if r.match_id == target {
            r.blue_collisions += 7;
        }
        w.serialize(&r).expect("row");
    }
    w.flush().expect("flush");
    drop(w);
    let out = run(&["report", edited.to_str().expect("utf8"), "--html"]);
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let html = std::fs::read_to_string(edited.join(files::REPORT_HTML)).expect("edited html");
    assert_eq!(viewers(&html), expected, "warnings do not drop viewers");
    let recorded = faulted[0].blue_collisions + 7;
    let diff = format!(
        "blue_collisions: recorded {recorded}, re-played {}",
        faulted[0].blue_collisions
    );
    assert!(html.contains(&diff), "no {diff:?} warning in the page");
    assert!(
        stderr.contains(&diff) && stderr.contains(&target),
        "{stderr}"
    );
    assert!(
        html.contains("Entrant `idle` is now idle 0.1.0") && html.contains("ran idle 0.0.1-old"),
        "no version warning in the page"
    );
}

/// A hang (a decide call that never returns) is re-played too: the watchdog abandons the match
/// thread with its replay unflushed, and the viewer is still embedded, with the recorded result.
#[test]
fn a_hung_match_is_replayed_and_embedded() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let faulty = faulty_plugin();
    let text = format!(
        r#"name = "hang"
format = "round-robin"
scales = [3]
[seeds.evaluation]
start = 7
count = 1
[params]
hang_limit = 0.3
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "stuck"
plugin = {faulty:?}
config = {{ fault = "hang", at_step = 3 }}
"#
    );
    let cfg = tmp.path().join("hang.toml");
    std::fs::write(&cfg, text).expect("write config");
    let dir = tmp.path().join("hang");
    // `arena tournament` writes report.html at the end by default.
    let stdout = ok(&run(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        dir.to_str().expect("utf8"),
        "--quiet",
    ]));
    assert!(
        stdout.contains("html report with 2 replay viewer(s)"),
        "{stdout}"
    );
    let html = std::fs::read_to_string(dir.join(files::REPORT_HTML)).expect("report.html");
    assert_eq!(viewers(&html), 2);
    assert!(!html.contains("could not"), "a replay was not shown");
    assert!(!html.contains("differs from the recorded one"));
    for r in rows(&dir) {
        assert_eq!(r.reason, EndReason::Forfeit);
        assert!(html.contains(&format!("faulted at step {}: hang", r.steps)));
        let path = dir
            .join(files::REPLAYS_DIR)
            .join(format!("{}.jsonl", safe_key(&r.match_id)));
        let replay = read_replay(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!replay.frames.is_empty());
    }
}
