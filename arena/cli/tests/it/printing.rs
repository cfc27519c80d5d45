//! What `arena` prints, and what it does when nobody reads it: a stdout pipe closed by its
//! reader (`arena match … | head`) ends the command quietly with success instead of a panic; the
//! match table's columns; `tournament --no-report --no-html`.

use std::{
    path::Path,
    process::{Output, Stdio},
};

use crate::common::{arena_cmd, arena_output, assert_ok, errors, text};

/// Runs `arena` with `args` and a stdout pipe whose reading end is closed before it starts, so
/// its first write to stdout fails (EPIPE); returns the exit status and stderr.
fn with_closed_stdout(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    let child = arena_cmd()
        .args(args)
        .stdin(Stdio::null())
        .stdout(writer)
        .stderr(Stdio::piped())
        .spawn()
        .expect("arena runs");
    child.wait_with_output().expect("arena ends")
}

fn assert_quiet(args: &[&str], out: &Output) {
    let err = errors(out);
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe") && !err.contains("error"),
        "arena {args:?} with a closed stdout said: {err}"
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "arena {args:?} with a closed stdout: {err}"
    );
}

#[test]
fn a_closed_stdout_ends_match_and_plugins_quietly() {
    let json = [
        "match", "--blue", "rush", "--red", "idle", "--scale", "3", "--seed", "2", "--json",
    ];
    let table = &json[..json.len() - 1];
    for args in [&json[..], table, &["plugins"]] {
        let out = with_closed_stdout(args);
        assert_quiet(args, &out);
        assert!(errors(&out).is_empty(), "{args:?}: {}", errors(&out));
    }
}

#[test]
fn a_closed_stdout_keeps_check_plugins_verdict() {
    let args = [
        "check-plugin",
        "rush",
        "--scales",
        "3",
        "--steps",
        "20",
        "--json",
    ];
    let open = arena_output(&args);
    let v: serde_json::Value = serde_json::from_slice(&open.stdout).expect("one JSON object");
    let passed = v["passed"].as_bool().expect("passed");
    let closed = with_closed_stdout(&args);
    let err = errors(&closed);
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    // The exit code still says whether the plugin passed.
    assert_eq!(closed.status.code(), open.status.code(), "{err}");
    assert_eq!(closed.status.code(), Some(if passed { 0 } else { 1 }));
}

fn tiny_tournament(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("tiny.toml");
    std::fs::write(
        &path,
        r#"name = "tiny"
format = "round-robin"
scales = [3]
[seeds.training]
start = 0
count = 10
[seeds.evaluation]
start = 40
count = 2
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#,
    )
    .expect("write config");
    path
}

#[test]
fn a_closed_stdout_still_gets_the_tournament_and_its_report_written() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = tiny_tournament(tmp.path());
    let dir = tmp.path().join("out");
    let args = [
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        dir.to_str().expect("utf8"),
        "--quiet",
        "--no-html",
    ];
    let out = with_closed_stdout(&args);
    assert_quiet(&args, &out);
    let csv = std::fs::read_to_string(dir.join(arena_results::files::MATCHES)).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 4, "header and 2 seeds × 2 colours");
    assert!(dir.join(arena_results::files::REPORT).is_file());
}

#[test]
fn tournament_accepts_no_report_with_no_html() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = tiny_tournament(tmp.path());
    let dir = tmp.path().join("out");
    let out = arena_output(&[
        "tournament",
        cfg.to_str().expect("utf8"),
        "--out",
        dir.to_str().expect("utf8"),
        "--quiet",
        "--no-report",
        "--no-html",
    ]);
    assert_ok(&out);
    assert!(text(&out).contains("played 4 matches"), "{}", text(&out));
    assert!(dir.join(arena_results::files::MATCHES).is_file());
    assert!(
        !dir.join(arena_results::files::REPORT).exists(),
        "no report"
    );
    assert!(!dir.join("report.html").exists(), "no html");
}

#[test]
fn match_table_counts_kills() {
    let out = arena_output(&[
        "match", "--blue", "rush", "--red", "rush", "--scale", "5", "--seed", "3",
    ]);
    assert_ok(&out);
    let text = text(&out);
    let header = text
        .lines()
        .find(|l| l.starts_with("team"))
        .unwrap_or_else(|| panic!("no header in\n{text}"));
    let columns: Vec<&str> = header.split_whitespace().collect();
    assert_eq!(
        columns[..5],
        ["team", "strategy", "survivors", "kills", "Re."]
    );
    assert!(!text.contains("eliminated"), "{text}");
    // Each team's kills are the other team's losses: N minus its survivors.
    let team = |side: &str| -> (u32, u32) {
        let l = text
            .lines()
            .find(|l| l.starts_with(side))
            .unwrap_or_else(|| panic!("no {side} row in\n{text}"));
        let f: Vec<&str> = l.split_whitespace().collect();
        let survivors = f[2].split('/').next().expect("n/N").parse().expect("n");
        (survivors, f[3].parse().expect("kills"))
    };
    let ((blue_left, blue_kills), (red_left, red_kills)) = (team("blue"), team("red"));
    assert_eq!(blue_kills, 5 - red_left, "{text}");
    assert_eq!(red_kills, 5 - blue_left, "{text}");
}
