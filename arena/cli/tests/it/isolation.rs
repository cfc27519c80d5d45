//! Worker processes end to end: a tournament with a plugin that exits, aborts, segfaults,
//! overflows its stack, allocates 1 TiB, leaks, spins, hangs in `new`, changes directory,
//! closes every fd or prints finishes with every row, each fault of the right kind, the other
//! entrants' results unchanged, and a report; worker and in-process runs of well-behaved
//! plugins give identical rows; damaged libraries get a message instead of SIGBUS.
//! Everything is V3, short matches and a short hang limit, to stay fast.

use std::path::{Path, PathBuf};

use crate::common::{self, arena_cmd, assert_ok as ok, deps_dir, errors, rows, text};
use arena_results::{FaultKind, FaultRecord, MatchRow, files};

/// Runs `arena` with `args`. Without backtraces: a worker that dies of a failed allocation with
/// `RUST_BACKTRACE` set spends longer than the short hang limit of these tests symbolising its
/// backtrace, and would be recorded as a hang.
fn run(args: &[&str]) -> std::process::Output {
    arena_cmd()
        .env("RUST_BACKTRACE", "0")
        .args(args)
        .output()
        .expect("arena runs")
}

/// The test plugin `mock-misbehave` (tests/plugins/misbehave), in [`deps_dir`].
fn misbehave_plugin() -> PathBuf {
    deps_dir().join(format!(
        "{}mock_misbehave{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ))
}

/// What each misbehaviour must be recorded as (`None`: no fault, it plays like idle).
const ACTS: [(&str, Option<FaultKind>); 13] = [
    ("exit0", Some(FaultKind::Crash)),
    ("exit1", Some(FaultKind::Crash)),
    ("abort", Some(FaultKind::Crash)),
    ("segfault", Some(FaultKind::Crash)),
    ("stack_overflow", Some(FaultKind::Crash)),
    ("huge_alloc", Some(FaultKind::Crash)),
    ("leak", Some(FaultKind::Crash)),
    ("close_fds", Some(FaultKind::Crash)),
    ("spin", Some(FaultKind::Hang)),
    ("hang_new", Some(FaultKind::Hang)),
    ("chdir", None),
    ("print", None),
    ("panic_drop", None),
];

/// A gauntlet of `candidates` (rush and the given acts of misbehave) against idle at V3.
fn gauntlet(dir: &Path, name: &str, acts: &[&str]) -> PathBuf {
    let mut text = format!(
        r#"name = "{name}"
format = "gauntlet"
scales = [3]
candidates = {candidates:?}
field = ["idle"]
[seeds.evaluation]
start = 7000
count = 1
[params]
max_steps = 40
hang_limit = 1.0
[isolation]
address_space_mb = 384
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#,
        candidates = std::iter::once("rush")
            .chain(acts.iter().copied())
            .collect::<Vec<_>>()
    );
    for act in acts {
        text.push_str(&format!(
            "[[entrants]]\nname = \"{act}\"\nplugin = {plugin:?}\nconfig = {{ act = \"{act}\" }}\n",
            plugin = misbehave_plugin().display().to_string()
        ));
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write config");
    path
}

fn faults(dir: &Path) -> Vec<FaultRecord> {
    std::fs::read_to_string(dir.join(files::FAULTS))
        .expect("faults.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("fault record"))
        .collect()
}

/// [`common::canonical`] rows, their tournament ids cleared too: rows of different tournaments
/// carry different ids.
fn canonical(rows: Vec<MatchRow>) -> Vec<MatchRow> {
    let mut rows = common::canonical(rows);
    for r in &mut rows {
        r.tournament.clear();
    }
    rows
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf8")
}

#[test]
fn misbehaving_plugins_cost_their_matches_not_the_tournament() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let acts: Vec<&str> = ACTS.iter().map(|(a, _)| *a).collect();
    let cfg = gauntlet(tmp.path(), "misbehave", &acts);
    let out = tmp.path().join("out");
    let r = run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&out),
        "--jobs",
        "2",
        "--no-html",
    ]);
    ok(&r);
    let rows = rows(&out);
    assert_eq!(rows.len(), 2 * (1 + ACTS.len()), "every match recorded");
    assert!(out.join("report.md").is_file(), "a report");
    let faults = faults(&out);
    for (act, kind) in ACTS {
        let mine: Vec<&MatchRow> = rows.iter().filter(|r| r.entrant_a == act).collect();
        assert_eq!(mine.len(), 2, "{act}");
        let theirs: Vec<&FaultRecord> = faults.iter().filter(|f| f.entrant == act).collect();
        match kind {
            Some(k) => {
                assert_eq!(theirs.len(), 2, "{act}: one fault per match: {theirs:?}");
                for f in &theirs {
                    assert_eq!(f.kind, k, "{act}: {}", f.message);
                }
                for r in &mine {
                    assert_eq!(r.reason.as_str(), "forfeit", "{act}");
                    assert_eq!(
                        r.winner.side().map(|s| s.as_str()),
                        Some(if r.blue == "idle" { "blue" } else { "red" }),
                        "{act}"
                    );
                }
            }
            None => assert!(theirs.is_empty(), "{act}: {theirs:?}"),
        }
        if act == "segfault" {
            assert!(
                theirs.iter().all(|f| f.message.contains("SIGSEGV")),
                "{theirs:?}"
            );
        }
        if act == "exit1" {
            assert!(
                theirs
                    .iter()
                    .all(|f| f.message.contains("exited with code 1")),
                "{theirs:?}"
            );
        }
    }
    assert!(
        faults
            .iter()
            .all(|f| f.entrant != "rush" && f.entrant != "idle"),
        "only the misbehaving side faults"
    );
    // The plugin's prints went to its log, not to the arena's output.
    let log = std::fs::read_to_string(out.join("workers").join("13-print.log")).expect("log");
    assert!(log.contains("misbehave prints to stdout"), "{log}");
    assert!(!text(&r).contains("misbehave prints"));
    assert!(!errors(&r).contains("misbehave prints"));

    // Rush against idle is exactly what a tournament without the misbehaving entrants gives.
    let reference_cfg = gauntlet(tmp.path(), "reference", &[]);
    let reference = tmp.path().join("reference");
    ok(&run(&[
        "tournament",
        s(&reference_cfg),
        "--out",
        s(&reference),
        "--no-report",
    ]));
    let with: Vec<MatchRow> = canonical(rows.clone())
        .into_iter()
        .filter(|r| r.entrant_a == "rush")
        .collect();
    assert_eq!(with.len(), 2);
    assert_eq!(with, canonical(self::rows(&reference)));
}

#[test]
fn worker_and_in_process_runs_give_identical_rows() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = tmp.path().join("same.toml");
    std::fs::write(
        &cfg,
        r#"name = "same"
format = "round-robin"
mirror = true
scales = [3, 5]
[seeds.evaluation]
start = 300
count = 2
[params]
sensor_noise = 0.05
message_loss = 0.1
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#,
    )
    .expect("config");
    let (w, p) = (tmp.path().join("worker"), tmp.path().join("inproc"));
    ok(&run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&w),
        "--no-report",
    ]));
    ok(&run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&p),
        "--no-report",
        "--in-process",
    ]));
    let (a, b) = (canonical(rows(&w)), canonical(rows(&p)));
    assert_eq!(a.len(), 3 * 2 * 2 * 2);
    assert_eq!(a, b);
    assert!(w.join("workers").is_dir() && !p.join("workers").exists());

    // One match, both ways, as JSON: the same result but for the timings.
    let one = |extra: &[&str]| {
        let mut args = vec![
            "match", "--blue", "rush", "--red", "rush", "--scale", "5", "--json",
        ];
        args.extend_from_slice(extra);
        let r = run(&args);
        ok(&r);
        let mut v: serde_json::Value = serde_json::from_str(&text(&r)).expect("json");
        for side in ["blue", "red"] {
            v[side]["decision"] = serde_json::Value::Null;
        }
        v
    };
    assert_eq!(one(&[]), one(&["--in-process"]));
}

#[test]
fn a_crashing_plugin_in_arena_match_is_a_fault_and_prints_stay_off_stdout() {
    let plugin = misbehave_plugin();
    let r = run(&[
        "match",
        "--blue",
        s(&plugin),
        "--blue-config",
        "act = \"segfault\"\nat_step = 2",
        "--red",
        "idle",
        "--json",
    ]);
    ok(&r);
    let v: serde_json::Value = serde_json::from_str(&text(&r)).expect("json on stdout");
    assert_eq!(v["faults"][0]["kind"], "crash", "{v}");
    assert_eq!(v["faults"][0]["step"], 2, "{v}");
    assert_eq!(v["winner"], "red");

    let r = run(&[
        "match",
        "--blue",
        s(&plugin),
        "--blue-config",
        "act = \"print\"",
        "--red",
        "idle",
        "--json",
    ]);
    ok(&r);
    let v: serde_json::Value =
        serde_json::from_str(&text(&r)).expect("stdout is only the JSON object");
    assert_eq!(v["faults"].as_array().map(Vec::len), Some(0), "{v}");
    assert!(errors(&r).contains("misbehave prints to stdout"));
}

#[test]
fn damaged_libraries_get_a_message_not_a_crash() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let whole =
        std::fs::read(deps_dir().join(arena_host::plugin::file_name("idle"))).expect("idle");
    let cut = tmp.path().join(arena_host::plugin::file_name("cut"));
    std::fs::write(&cut, &whole[..whole.len() / 3]).expect("write");
    // Old enough not to count as being written.
    std::fs::File::options()
        .write(true)
        .open(&cut)
        .and_then(|f| {
            f.set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(60))
        })
        .expect("mtime");
    for args in [
        vec!["match", "--blue", s(&cut), "--red", "idle"],
        vec!["match", "--blue", s(&cut), "--red", "idle", "--in-process"],
        vec!["check-plugin", s(&cut)],
        vec!["check-plugin", s(&cut), "--in-process"],
    ] {
        let r = run(&args);
        let all = format!("{}{}", text(&r), errors(&r));
        assert!(
            r.status.code().is_some_and(|c| c == 1 || c == 2),
            "{args:?}: {:?} {all}",
            r.status
        );
        assert!(all.contains("truncated"), "{args:?}: {all}");
    }
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_arena"))
        .args(["--plugin-dir", s(tmp.path()), "plugins"])
        .output()
        .expect("runs");
    assert_eq!(r.status.code(), Some(1), "{}", errors(&r));
    assert!(
        text(&r).contains("cut") && text(&r).contains("truncated"),
        "{}",
        text(&r)
    );
}

#[test]
fn the_sandbox_stops_writes_outside_and_sockets_or_says_why_not() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let target = tmp.path().join("outside.txt");
    let plugin = misbehave_plugin();
    let play = |config: &str, sandbox: bool| {
        let mut args = vec![
            "match",
            "--blue",
            s(&plugin),
            "--blue-config",
            config,
            "--red",
            "idle",
            "--json",
        ];
        if sandbox {
            args.push("--sandbox");
        }
        run(&args)
    };
    let write = format!("act = \"write_file\"\npath = {:?}", s(&target));
    // Without the sandbox the plugin can write anywhere the user can.
    let free = play(&write, false);
    ok(&free);
    assert!(target.is_file(), "the unsandboxed write happened");
    std::fs::remove_file(&target).expect("remove");

    let boxed = play(&write, true);
    if !boxed.status.success() {
        // A kernel without Landlock: the worker refuses to run the plugin unsandboxed, and says so.
        let e = errors(&boxed);
        assert!(e.contains("does not enforce Landlock"), "{e}");
        eprintln!("note: no Landlock on this kernel; the sandbox refused to start, as it should");
        return;
    }
    let v: serde_json::Value = serde_json::from_str(&text(&boxed)).expect("json");
    assert_eq!(v["faults"][0]["kind"], "error", "{v}");
    assert!(!target.exists(), "the sandbox stopped the write");

    let net = play("act = \"socket\"", true);
    ok(&net);
    let v: serde_json::Value = serde_json::from_str(&text(&net)).expect("json");
    assert_eq!(v["faults"][0]["kind"], "error", "{v}");
    let m = v["faults"][0]["message"]
        .as_str()
        .unwrap_or_default()
        .to_owned();
    assert!(m.contains("cannot open a socket"), "{m}");
    ok(&play("act = \"socket\"", false));
}

/// The CPU limit per match holds with and without the sandbox: a worker that spins past
/// `cpu_seconds_per_match` (well within the hang limit) is a `crash` fault by SIGXCPU. The
/// arena sets the limit on the worker from outside (`prlimit`), since the sandbox refuses the
/// worker any change of its own limits.
#[test]
fn a_spinning_worker_is_stopped_by_its_cpu_limit_in_and_out_of_the_sandbox() {
    let tmp = tempfile::tempdir().expect("tempdir");
    for sandbox in [false, true] {
        let cfg = tmp.path().join(format!("cpu-{sandbox}.toml"));
        std::fs::write(
            &cfg,
            format!(
                r#"name = "cpu"
format = "gauntlet"
scales = [3]
candidates = ["spin"]
field = ["idle"]
[seeds.evaluation]
start = 7000
count = 1
[params]
max_steps = 20
hang_limit = 60.0
[isolation]
cpu_seconds_per_match = 1
sandbox = {sandbox}
[[entrants]]
name = "idle"
plugin = "idle"
[[entrants]]
name = "spin"
plugin = {plugin:?}
config = {{ act = "spin" }}
"#,
                plugin = misbehave_plugin().display().to_string()
            ),
        )
        .expect("config");
        let out = tmp.path().join(format!("out-{sandbox}"));
        let r = run(&["tournament", s(&cfg), "--out", s(&out), "--no-report"]);
        if sandbox && !r.status.success() && errors(&r).contains("does not enforce Landlock") {
            eprintln!("note: no Landlock on this kernel; the sandboxed half was not run");
            continue;
        }
        ok(&r);
        let faults = faults(&out);
        assert_eq!(faults.len(), 2, "sandbox {sandbox}: {faults:?}");
        for f in &faults {
            assert_eq!(f.kind, FaultKind::Crash, "sandbox {sandbox}: {}", f.message);
            assert!(
                f.message.contains("SIGXCPU"),
                "sandbox {sandbox}: {}",
                f.message
            );
        }
    }
}

/// A worker that dies while asked for its debug marks (only while a replay is written) costs its
/// match as a `crash`, and the fault says what it was doing and how it died.
#[test]
fn a_worker_dying_in_debug_is_a_crash_that_says_why() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let plugin = misbehave_plugin();
    let replay = tmp.path().join("m.jsonl");
    let r = run(&[
        "match",
        "--blue",
        s(&plugin),
        "--blue-config",
        "act = \"abort_debug\"",
        "--red",
        "idle",
        "--json",
        "--replay",
        s(&replay),
    ]);
    ok(&r);
    let v: serde_json::Value = serde_json::from_str(&text(&r)).expect("json on stdout");
    assert_eq!(v["faults"][0]["kind"], "crash", "{v}");
    let m = v["faults"][0]["message"].as_str().unwrap_or_default();
    assert!(m.contains("debug marks") && m.contains("SIGABRT"), "{m}");
    assert_eq!(v["winner"], "red", "{v}");
}

/// `check-plugin`'s up-front configuration check tells a worker that dies in `new` from a
/// strategy that refuses its configuration.
#[test]
fn check_plugin_reports_a_crash_in_new_as_a_crash_not_a_refusal() {
    let plugin = misbehave_plugin();
    let r = run(&[
        "check-plugin",
        s(&plugin),
        "--config",
        "act = \"abort_new\"",
    ]);
    assert!(!r.status.success(), "the check fails");
    let all = format!("{}{}", text(&r), errors(&r));
    assert!(all.contains("creating the strategy at V"), "{all}");
    assert!(all.contains("SIGABRT"), "{all}");
    assert!(!all.contains("refused at V"), "{all}");
}
