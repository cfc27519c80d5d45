//! The `arena` binary end to end: `match` (table, `--json` and `--trace`), `plugins`, and the
//! errors a user sees for an unknown plugin or a bad parameter file.

use crate::common::arena_output as arena;

#[test]
fn match_json_has_winner_and_metrics_and_is_reproducible() {
    let args = [
        "match", "--blue", "rush", "--red", "idle", "--scale", "5", "--seed", "7", "--json",
    ];
    let out = arena(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert!(
        matches!(v["winner"].as_str(), Some("blue" | "red" | "draw")),
        "{v}"
    );
    for team in ["blue", "red"] {
        for key in [
            "survivors",
            "eliminations",
            "re",
            "collisions",
            "decision",
            "real_time",
        ] {
            assert!(!v[team][key].is_null(), "{team}.{key} missing in {v}");
        }
    }
    assert_eq!(v["blue"]["strategy"]["name"], "rush");
    assert_eq!(v["scale"], 5);
    let again: serde_json::Value = serde_json::from_slice(&arena(&args).stdout).expect("json");
    for key in ["winner", "reason", "steps"] {
        assert_eq!(v[key], again[key]);
    }
    assert_eq!(v["blue"]["re"], again["blue"]["re"]);
}

#[test]
fn match_table_names_the_outcome() {
    let out = arena(&[
        "match", "--blue", "idle", "--red", "idle", "--scale", "3", "--seed", "1",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("draw") && text.contains("step_limit") && text.contains("Ti. mean"),
        "{text}"
    );
}

#[test]
fn unknown_plugin_is_named_with_a_hint() {
    let out = arena(&["match", "--blue", "nosuch", "--red", "idle"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown strategy plugin `nosuch`") && err.contains("arena plugins"),
        "{err}"
    );
    assert!(err.lines().count() < 8, "short message: {err}");
}

#[test]
fn bad_parameter_file_names_the_key() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("p.toml");
    std::fs::write(&path, "hit_probabilty = 0.4\n").expect("write");
    let out = arena(&[
        "match",
        "--blue",
        "idle",
        "--red",
        "idle",
        "--config",
        path.to_str().expect("utf-8"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("hit_probabilty") && err.contains("p.toml"),
        "{err}"
    );
}

#[test]
fn plugins_lists_idle_and_rush() {
    let out = arena(&["plugins"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("idle") && text.contains("rush") && text.contains("0.1.0"),
        "{text}"
    );
    // The path column starts at the same place on every row, however long the descriptions.
    let header = text
        .lines()
        .find(|l| l.starts_with("name "))
        .unwrap_or_else(|| panic!("no header: {text}"));
    let col = header.find("path").expect("path column");
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("name "))
        .skip(1)
        .filter(|l| !l.contains("REFUSED"))
        .collect();
    assert!(rows.len() >= 2, "{text}");
    for row in rows {
        assert!(
            row.get(col - 2..col) == Some("  ") && row[col..].starts_with('/'),
            "path not at column {col}: {row:?}"
        );
    }
}

#[test]
fn match_trace_holds_every_decide_call() {
    let dir = tempfile::tempdir().expect("tempdir");
    let trace = dir.path().join("t.jsonl");
    let out = arena(&[
        "match",
        "--blue",
        "rush",
        "--red",
        "idle",
        "--scale",
        "3",
        "--seed",
        "2",
        "--json",
        "--trace",
        trace.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let steps = v["steps"].as_u64().expect("steps") as usize;
    let lines = arena_host::trace::read_trace(&trace).expect("trace reads");
    assert_eq!(lines.len(), 2 * steps);
    for l in &lines {
        assert_eq!(l.commands.len(), l.view.agents.len(), "step {}", l.step);
    }
    let first = &lines[0];
    assert_eq!((first.step, first.side), (0, plugins_sdk::Side::Blue));
    assert_eq!(first.view.agents.len(), 3);
    // rush chases the nearest enemy of the team intel: its subgoal is one of them.
    let intel: Vec<_> = first.view.intel.iter().map(|e| e.pos).collect();
    assert!(
        first.commands.iter().all(|c| intel.contains(&c.subgoal)),
        "{first:?}"
    );
}
