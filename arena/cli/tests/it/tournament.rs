//! `arena tournament` and `arena report` end to end: identical results for any `--jobs`, a run
//! killed with SIGKILL (after its first row, against a plugin slowed on purpose so that the kill
//! comes before the end) and resumed gives the same rows as an uninterrupted one, missing
//! plugins are named (and `--skip-missing` plays the rest), and the report's numbers agree with
//! the CSV. Tournaments are tiny (V3/V5, idle and rush) to keep CI fast.

use std::{
    path::{Path, PathBuf},
    process::Stdio,
    time::{Duration, Instant},
};

use crate::common::{
    arena_cmd as arena, arena_output as run, assert_ok as ok, canonical, faulty_plugin, rows,
};
use arena_results::{Manifest, MatchRow, Outcome, files};

/// A round robin of rush and idle at the given scales over `seeds` instances.
fn config(dir: &Path, name: &str, scales: &str, seeds: u32, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
format = "round-robin"
scales = {scales}
[seeds.training]
start = 0
count = 100
[seeds.evaluation]
start = 5000
count = {seeds}
{extra}
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write config");
    path
}

fn manifest(dir: &Path) -> Manifest {
    serde_json::from_str(&std::fs::read_to_string(dir.join(files::MANIFEST)).expect("manifest"))
        .expect("manifest parses")
}

#[test]
fn jobs_one_and_two_give_identical_results() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = config(tmp.path(), "jobs", "[3, 5]", 6, "");
    let (d1, d2) = (tmp.path().join("j1"), tmp.path().join("j2"));
    for (d, j) in [(&d1, "1"), (&d2, "2")] {
        ok(&run(&[
            "tournament",
            cfg.to_str().expect("utf8"),
            "--out",
            d.to_str().expect("utf8"),
            "--jobs",
            j,
            "--no-report",
        ]));
    }
    let (r1, r2) = (canonical(rows(&d1)), canonical(rows(&d2)));
    assert_eq!(
        r1.len(),
        2 * 6 * 2,
        "one pairing × 2 scales × 6 seeds × 2 colours"
    );
    assert_eq!(r1, r2);
    // The outcomes are not all the same, so the comparison has something to compare.
    let winners: std::collections::BTreeSet<&str> = r1.iter().map(|r| r.winner.as_str()).collect();
    assert!(winners.len() > 1, "{winners:?}");
    assert_eq!(manifest(&d2).sessions[0].jobs, 2);
}

/// A round robin at V3 (150 steps) of rush against `slow`, the test plugin `faulty` standing
/// still and sleeping `sleep_ms` in every decide call: each match lasts at least its steps ×
/// `sleep_ms` however fast the machine, so a run of `seeds` instances can be killed before it
/// ends.
fn slow_config(dir: &Path, name: &str, seeds: u32, sleep_ms: u32) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
format = "round-robin"
scales = [3]
[seeds.training]
start = 0
count = 100
[seeds.evaluation]
start = 5000
count = {seeds}
[params]
max_steps = 150
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "slow"
plugin = {plugin:?}
config = {{ fault = "slow", sleep_ms = {sleep_ms} }}
"#,
        plugin = faulty_plugin().display().to_string()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write config");
    path
}

/// The rows of a matches.csv that may be cut short (a torn last line does not count).
fn rows_on_disk(csv: &Path) -> usize {
    std::fs::read_to_string(csv).map_or(0, |t| reports::data::parse_rows(&t).0.len())
}

/// Runs the tournament `cfg` into `out`, waits for its first row, then kills it with SIGKILL
/// (`Child::kill`). Returns the rows on disk after the kill, or `None` when the run ended
/// before it could be killed (the caller then tries a longer one).
fn start_and_kill(cfg: &Path, out: &Path) -> Option<usize> {
    let mut child = arena()
        .args([
            "tournament",
            cfg.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
            "--jobs",
            "2",
            "--no-report",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    let csv = out.join(files::MATCHES);
    let deadline = Instant::now() + Duration::from_secs(120);
    while rows_on_disk(&csv) == 0 {
        if let Some(status) = child.try_wait().expect("try_wait") {
            assert!(status.success(), "the tournament failed: {status}");
            return None;
        }
        assert!(Instant::now() < deadline, "no row within 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("kill -9");
    child.wait().expect("reaped");
    // It may have ended between the last look and the kill: then it recorded its end.
    if manifest(out).sessions[0].finished.is_some() {
        return None;
    }
    Some(rows_on_disk(&csv))
}

#[test]
fn killed_run_resumes_to_the_same_rows() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // 1 ms per call of `slow`: a match lasts ≥ 0.1 s (≥ 100 steps when measured, most the
    // full 150, as rush must cross the field), so 12 matches on 2 jobs take ≥ 0.5 s after the
    // first row. Should a run still end before the kill, the next try is twice as long.
    let (mut seeds, mut tries) = (6, 0);
    let (cfg, killed, total, at_kill) = loop {
        let cfg = slow_config(tmp.path(), &format!("kill{tries}"), seeds, 1);
        let killed = tmp.path().join(format!("killed{tries}"));
        if let Some(at_kill) = start_and_kill(&cfg, &killed) {
            eprintln!("try {tries}: killed after {at_kill} of {} rows", 2 * seeds);
            break (cfg, killed, 2 * seeds as usize, at_kill);
        }
        tries += 1;
        assert!(tries < 4, "every run ended before it could be killed");
        seeds *= 2;
    };
    assert!(
        at_kill >= 1 && at_kill < total,
        "killed mid-run: {at_kill} of {total} rows"
    );
    let csv = killed.join(files::MATCHES);

    let out = run(&[
        "tournament",
        "--resume",
        killed.to_str().expect("utf8"),
        "--jobs",
        "2",
    ]);
    ok(&out);
    let m = manifest(&killed);
    assert_eq!(m.sessions.len(), 2);
    assert!(m.sessions[1].finished.is_some());
    let resumed = rows(&killed);
    assert_eq!(resumed.len(), total, "no row duplicated or missing");
    // Only the missing matches were played again (a torn row, if any, counts as missing).
    assert!(
        m.sessions[1].matches_played <= total - at_kill + 1
            && m.sessions[1].matches_played >= total - at_kill,
        "{} played on resume, {at_kill} were done",
        m.sessions[1].matches_played
    );
    assert!(
        killed.join(files::REPORT).is_file(),
        "resume writes the report"
    );

    let full = tmp.path().join("full");
    ok(&run(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        full.to_str().expect("utf8"),
        "--jobs",
        "2",
        "--no-report",
    ]));
    let full_rows = canonical(rows(&full));
    assert_eq!(canonical(resumed), full_rows);
    // The rows compared are real matches: rush wins some, so they are not all alike.
    assert!(
        full_rows
            .iter()
            .any(|r| r.winner != arena_results::Winner::Draw),
        "{full_rows:?}"
    );
    // Resuming a finished tournament plays nothing and changes nothing.
    let before = std::fs::read(&csv).expect("csv");
    ok(&run(&[
        "tournament",
        "--resume",
        killed.to_str().expect("utf8"),
        "--no-report",
    ]));
    assert_eq!(std::fs::read(&csv).expect("csv"), before);
}

#[test]
fn missing_plugins_are_named_and_can_be_skipped() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let extra = "[[entrants]]\nname = \"Future\"\nplugin = \"not-written-yet\"\nconfig = { variant = \"fb\" }\n[[entrants]]\nname = \"mine\"\nplugin = \"no/such/libstrategy_mine.so\"\n";
    let text =
        std::fs::read_to_string(config(tmp.path(), "miss", "[3]", 2, "")).expect("read") + extra;
    let cfg = tmp.path().join("miss.toml");
    std::fs::write(&cfg, text).expect("write");
    let out_dir = tmp.path().join("out");
    let args = [
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        out_dir.to_str().expect("utf8"),
    ];
    let out = run(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`Future` needs plugin `not-written-yet`"),
        "{err}"
    );
    // A relative library path is taken relative to the configuration file.
    let expected = tmp.path().join("no/such/libstrategy_mine.so");
    assert!(
        err.contains(&format!("`mine` needs plugin `{}`", expected.display())),
        "{err}"
    );
    assert!(err.contains("--skip-missing"), "{err}");
    assert!(!out_dir.join(files::MATCHES).exists(), "nothing written");

    let mut skip = args.to_vec();
    skip.push("--skip-missing");
    ok(&run(&skip));
    assert_eq!(rows(&out_dir).len(), 4);
    assert_eq!(
        manifest(&out_dir).skipped,
        vec!["Future".to_owned(), "mine".to_owned()]
    );
    // A second run into the same directory is refused rather than overwriting results.
    let again = run(&skip);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
}

#[test]
fn bad_configuration_names_the_key() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = config(tmp.path(), "bad", "[3, 40]", 2, "");
    let out = run(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        "/nonexistent/x",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("scales[1]") && err.contains("V40"), "{err}");
}

/// The report's Table I against numbers computed here from matches.csv.
#[test]
fn report_numbers_match_the_csv() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let sweep = "[[sweep]]\nparam = \"message_loss\"\nvalues = [0.0, 0.2]\n";
    let cfg = config(tmp.path(), "rep", "[3, 5]", 4, sweep);
    let dir = tmp.path().join("rep");
    let out = run(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("report.md"));
    let rows = rows(&dir);
    assert_eq!(
        rows.len(),
        2 * 2 * 4 * 2,
        "sweep × scales × seeds × colours"
    );
    let md = std::fs::read_to_string(dir.join(files::REPORT)).expect("report.md");

    // Table I of report.md pools the sweep points: rush against idle at V5, from the rows.
    let v5: Vec<&MatchRow> = rows.iter().filter(|r| r.scale == 5).collect();
    let summary = |sel: &[&MatchRow]| {
        let (mut w, mut d, mut l) = (0u32, 0u32, 0u32);
        let mut re = Vec::new();
        for r in sel {
            match r.outcome_a() {
                Outcome::Win => w += 1,
                Outcome::Draw => d += 1,
                Outcome::Loss => l += 1,
            }
            re.push(r.metrics_a().re);
        }
        let (mean, sd) = reports::stats::mean_sd(&re);
        (w, d, l, mean, sd)
    };
    let (w, d, l, mean, sd) = summary(&v5);
    let n = v5.len();
    assert_eq!(n, 16);
    let (lo, hi) = reports::stats::wilson(f64::from(w), n as f64, reports::stats::Z95);
    let line = format!("| rush | V5 | {mean:.2} ± {sd:.2} |");
    let row = md
        .lines()
        .find(|l| l.starts_with(&line))
        .unwrap_or_else(|| panic!("no Table I row starting {line:?} in\n{md}"));
    let wr = format!(
        "| {:.2} [{lo:.2}, {hi:.2}] | {w}/{d}/{l} | {n} |",
        f64::from(w) / n as f64
    );
    assert!(row.ends_with(&wr), "{row:?} should end with {wr:?}");

    // The per-sweep-point tidy table agrees with the rows of one sweep point.
    let sel: Vec<&MatchRow> = v5
        .iter()
        .copied()
        .filter(|r| r.sweep == "message_loss=0.2")
        .collect();
    let (w, _, _, mean, _) = summary(&sel);
    let t1 = std::fs::read_to_string(dir.join("tables/table1_by_sweep.csv")).expect("csv");
    let mut reader = csv::Reader::from_reader(t1.as_bytes());
    let recs: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("record")).collect();
    let hit = recs
        .iter()
        .find(|r| &r[0] == "idle" && &r[1] == "rush" && &r[2] == "5" && &r[3] == "message_loss=0.2")
        .expect("table1_by_sweep row");
    assert_eq!(&hit[4], "8");
    assert_eq!(hit[8].parse::<u32>().expect("wins"), w);
    assert!((hit[5].parse::<f64>().expect("re") - mean).abs() < 1e-9);

    // Every plot exists as PNG and SVG, and the sweep section is there.
    for p in [
        "pairwise",
        "winrate_vs_scale",
        "decision_time_vs_scale",
        "sweep",
    ] {
        for ext in ["png", "svg"] {
            let f = dir.join(files::PLOTS_DIR).join(format!("{p}.{ext}"));
            assert!(
                std::fs::metadata(&f)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                f.display()
            );
        }
    }
    assert!(md.contains("## Scenario sweep"));
    assert!(md.contains("## Ratings"));
    assert!(md.contains("No strategy faulted."));

    // `arena report` rewrites the same report from the directory alone.
    std::fs::remove_file(dir.join(files::REPORT)).expect("rm");
    ok(&run(&["report", dir.to_str().expect("utf8")]));
    assert_eq!(
        std::fs::read_to_string(dir.join(files::REPORT)).expect("again"),
        md
    );
}
