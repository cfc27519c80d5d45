//! The newcomer path end to end, through the `arena` binary: `new-plugin` scaffolds a crate into a
//! temporary directory, cargo builds and tests it, `check-plugin` passes it, and it plays
//! matches. Also what `new-plugin` refuses, and `check-plugin` failing a bad plugin (exit 1).
//!
//! The scaffolded crate builds in its own target directory, shared across runs
//! ([`target_dir`]), so abi_stable is compiled once per machine, not once per run.

use std::{
    path::{Path, PathBuf},
    process::{Command, Output},
};

use crate::common::{arena_cmd, errors, faulty_plugin, text};

/// Where the scaffolded crates are built: `/tmp/swarm-arena-newcomer-target` on Linux.
pub(crate) fn target_dir() -> PathBuf {
    std::env::temp_dir().join("swarm-arena-newcomer-target")
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().expect("the command starts");
    eprintln!(
        "$ {cmd:?}\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn arena(args: &[&str]) -> Output {
    run(arena_cmd().args(args))
}

pub(crate) fn cargo(dir: &Path, args: &[&str]) -> Output {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    run(Command::new(cargo)
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target_dir()))
}

fn utf8(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A plugin name of this checkout: concurrent runs from other checkouts (each with its own SDK
/// path) never overwrite each other's library in the shared target directory.
pub(crate) fn plugin_name() -> String {
    let hash = arena_host::game::config_hash(env!("CARGO_MANIFEST_DIR"));
    format!("newbie-{}", &hash[..8])
}

#[test]
fn scaffold_build_check_and_play() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let name = plugin_name();
    let crate_dir = tmp.path().join(&name);

    // 1. Scaffold.
    let out = arena(&["new-plugin", &name, "--path", utf8(&crate_dir)]);
    assert!(out.status.success(), "{}", errors(&out));
    let file = arena_host::plugin::file_name(&name);
    assert!(
        text(&out).contains("cargo build --release") && text(&out).contains(&file),
        "the next steps name the build command and the library: {}",
        text(&out)
    );
    for f in [
        "Cargo.toml",
        "Cargo.lock",
        "src/lib.rs",
        "tests/strategy.rs",
        "README.md",
    ] {
        assert!(crate_dir.join(f).is_file(), "{f} missing");
    }

    // 2. Its own in-process tests pass, and it builds.
    let out = cargo(&crate_dir, &["test", "--quiet"]);
    assert!(out.status.success(), "cargo test: {}", errors(&out));
    assert!(
        text(&out).contains("5 passed"),
        "the scaffold's tests ran: {}",
        text(&out)
    );
    let out = cargo(&crate_dir, &["build"]);
    assert!(out.status.success(), "cargo build: {}", errors(&out));
    // Copy the library out of the shared target directory before using it.
    let lib_dir = tmp.path().join("lib");
    std::fs::create_dir(&lib_dir).expect("mkdir");
    let lib = lib_dir.join(&file);
    std::fs::copy(target_dir().join("debug").join(&file), &lib).expect("built library");

    // 3. The conformance run passes.
    let out = arena(&["check-plugin", utf8(&lib)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let report = text(&out);
    assert!(
        report.contains(&format!("plugin   {name} 0.1.0")),
        "{report}"
    );
    assert!(report.contains("PASS: 22 checks, 0 failed"), "{report}");

    // 4. It plays a match by path, and by name from a plugin directory.
    let out = arena(&[
        "match",
        "--blue",
        utf8(&lib),
        "--red",
        "rush",
        "--scale",
        "5",
        "--seed",
        "3",
        "--json",
    ]);
    assert!(out.status.success(), "{}", errors(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["blue"]["strategy"]["name"].as_str(), Some(name.as_str()));
    assert_eq!(v["faults"].as_array().map(Vec::len), Some(0), "{v}");
    assert_eq!(v["steps"].as_u64().map(|s| s > 0), Some(true), "{v}");
    let out = run(arena_cmd().env("ARENA_PLUGIN_PATH", &lib_dir).args([
        "match",
        "--red",
        &name,
        "--blue",
        "idle",
        "--red-config",
        "speed = 0.5",
    ]));
    assert!(out.status.success(), "{}", errors(&out));
    assert!(text(&out).contains(&name), "{}", text(&out));

    // 5. It plays a small tournament against rush and idle, given by a path relative to the
    //    configuration file, and the report names it.
    let config = format!(
        r#"name = "newcomer"
format = "round-robin"
scales = [3]

[seeds.evaluation]
start = 1000000
count = 2

[[entrants]]
name = "mine"
plugin = "lib/{file}"
config = {{ speed = 0.9 }}

[[entrants]]
name = "rush"
plugin = "rush"

[[entrants]]
name = "idle"
plugin = "idle"
"#
    );
    let config_path = tmp.path().join("tournament.toml");
    std::fs::write(&config_path, config).expect("write tournament.toml");
    let runs = tmp.path().join("runs");
    let out = arena(&[
        "tournament",
        utf8(&config_path),
        "--out",
        utf8(&runs),
        "--jobs",
        "2",
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", errors(&out));
    let csv = std::fs::read_to_string(runs.join("matches.csv")).expect("matches.csv");
    // 3 pairings × 1 scale × 2 instances × 2 colours, plus the header.
    assert_eq!(csv.lines().count(), 1 + 12, "{csv}");
    assert_eq!(
        csv.lines().skip(1).filter(|l| l.contains("mine")).count(),
        8,
        "{csv}"
    );
    let report = std::fs::read_to_string(runs.join("report.md")).expect("report.md");
    assert!(report.contains("mine"), "{report}");
}

#[test]
fn new_plugin_refuses_bad_names_and_existing_directories() {
    let tmp = tempfile::tempdir().expect("tempdir");
    for bad in ["My-Bot", "my bot", "9lives", ""] {
        let out = arena(&["new-plugin", bad, "--path", utf8(&tmp.path().join("x"))]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let err = errors(&out);
        assert!(
            err.contains("plugin name") && err.contains("lowercase"),
            "{bad}: {err}"
        );
        assert!(!tmp.path().join("x").exists(), "{bad}: nothing written");
    }

    let existing = tmp.path().join("mine");
    std::fs::create_dir(&existing).expect("mkdir");
    std::fs::write(existing.join("notes.txt"), "keep me").expect("write");
    let out = arena(&["new-plugin", "mine", "--path", utf8(&existing)]);
    assert_eq!(out.status.code(), Some(2));
    let err = errors(&out);
    assert!(
        err.contains("already exists") && err.contains("--force"),
        "{err}"
    );
    assert!(!existing.join("Cargo.toml").exists(), "nothing written");

    let out = arena(&["new-plugin", "mine", "--path", utf8(&existing), "--force"]);
    assert!(out.status.success(), "{}", errors(&out));
    assert!(existing.join("src/lib.rs").is_file());
    assert_eq!(
        std::fs::read_to_string(existing.join("notes.txt")).expect("kept"),
        "keep me"
    );

    let out = arena(&[
        "new-plugin",
        "other",
        "--path",
        utf8(&tmp.path().join("other")),
        "--sdk",
        utf8(tmp.path()),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        errors(&out).contains("no plugins-sdk crate there"),
        "{}",
        errors(&out)
    );
}

#[test]
fn check_plugin_fails_a_faulty_plugin_with_exit_code_1() {
    let faulty = faulty_plugin();
    let out = arena(&[
        "check-plugin",
        utf8(&faulty),
        "--config",
        "fault = \"nan\"\nat_step = 4",
        "--steps",
        "20",
        "--scales",
        "3,5",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", errors(&out));
    let report = text(&out);
    assert!(
        report.contains("FAIL    fault at step 4: NonFinite") && report.contains("FAIL: "),
        "{report}"
    );

    let out = arena(&[
        "check-plugin",
        utf8(&faulty),
        "--config",
        "fault = \"none\"",
        "--steps",
        "20",
        "--scales",
        "3",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", errors(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["passed"], true, "{v}");
    assert_eq!(v["plugin"]["name"], "faulty");
    assert_eq!(v["max_steps"], 20);
    let checks = v["checks"].as_array().expect("checks");
    assert!(checks.iter().all(|c| c["status"] != "fail"), "{v}");
}

#[test]
fn check_plugin_refuses_a_bad_configuration_once_and_warns_idle() {
    // A key the plugin does not know: one row, one message, exit 1, no match played.
    let out = arena(&[
        "check-plugin",
        utf8(&faulty_plugin()),
        "--config",
        "speed = 0.8",
        "--scales",
        "3,9,20",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", errors(&out));
    let report = text(&out);
    assert_eq!(report.matches("unknown key `speed`").count(), 1, "{report}");
    assert!(report.contains("config  FAIL"), "{report}");
    assert!(report.contains("FAIL: 2 checks, 1 failed"), "{report}");
    assert!(
        !report.contains("decide calls"),
        "nothing was played: {report}"
    );

    // The idle baseline passes, with a warning that it never fired.
    let out = arena(&["check-plugin", "idle", "--steps", "60", "--scales", "3"]);
    assert_eq!(out.status.code(), Some(0), "{}", errors(&out));
    let report = text(&out);
    let row = report
        .lines()
        .find(|l| l.starts_with("behaviour vs idle"))
        .unwrap_or_else(|| panic!("no behaviour row: {report}"));
    assert!(
        row.contains("WARN") && row.contains("never fired a shot"),
        "{row}"
    );
}

#[test]
fn check_plugin_fails_a_file_that_is_no_plugin() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let fake = tmp.path().join("libstrategy_fake.so");
    std::fs::write(&fake, "not a library").expect("write");
    let out = arena(&["check-plugin", utf8(&fake)]);
    assert_eq!(out.status.code(), Some(1), "{}", errors(&out));
    assert!(
        text(&out).contains("load   FAIL") && text(&out).contains("libstrategy_fake.so"),
        "{}",
        text(&out)
    );
    // An unknown name is a usage error (2), with the usual hint.
    let out = arena(&["check-plugin", "nosuch"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(errors(&out).contains("unknown strategy plugin `nosuch`"));
}
