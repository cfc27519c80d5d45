//! `arena-train` end to end: the real binary trains a tiny DRL job (V3, two short episodes) and
//! a tiny HRL job (V3, one episode), writes every file it promises and exits 0; `eval-drl` and
//! `eval-hrl` read those weights back; bad input exits 1 with a message that names it.

use std::{
    path::Path,
    process::{Command, Output},
};

use learning::hrl::{LOWER_DIM, UPPER_DIM};
use learning::obs::OBS_DIM;
use learning::store::{Manifest, manifest_path};

/// Runs `arena-train` with `args` and returns what it did, whatever its exit status.
fn train_cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_arena-train"))
        .args(args)
        .output()
        .expect("arena-train runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Panics, showing the exit status, stdout and stderr, unless `out` is a success.
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status,
        stdout(out),
        stderr(out)
    );
}

/// Panics unless `out` failed with exit code 1 and an `error: ` line containing `want`.
fn assert_refused(out: &Output, want: &str) {
    assert_eq!(out.status.code(), Some(1), "stdout: {}", stdout(out));
    let err = stderr(out);
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(want), "{want:?} not in {err}");
}

fn utf8(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A learning curve: its header and the number of evaluation rows.
fn curve(path: &Path) -> (String, usize) {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("curve {}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_owned();
    (header, lines.count())
}

fn nonempty(path: &Path) {
    let len = std::fs::metadata(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .len();
    assert!(len > 0, "{} is empty", path.display());
}

#[test]
fn drl_trains_a_tiny_job_that_eval_drl_reads_back() {
    let dir = tempfile::tempdir().expect("dir");
    let params = dir.path().join("short.toml");
    std::fs::write(&params, "max_steps = 60\n").expect("params");
    let model = dir.path().join("v3.safetensors");
    let out = train_cli(&[
        "drl",
        "--scale",
        "3",
        "--vs",
        "idle",
        "--episodes",
        "2",
        "--instances",
        "1",
        "--eval-instances",
        "1",
        "--eval-every",
        "1",
        "--checkpoint-every",
        "1",
        "--update-every",
        "4",
        "--seed",
        "4",
        "--params",
        utf8(&params),
        "--out",
        utf8(&model),
        "--quiet",
    ]);
    assert_ok(&out);
    let text = stdout(&out);
    assert!(text.contains("trained 2 episodes"), "{text}");
    assert!(text.contains("validation: win rate"), "{text}");
    assert!(
        text.contains(&format!("wrote {} and its manifest", model.display())),
        "{text}"
    );

    nonempty(&model);
    let m = Manifest::read(&manifest_path(&model)).expect("manifest");
    m.check_layout().expect("layout");
    assert_eq!(
        (m.algorithm.as_str(), m.scale, m.opponent.as_str(), m.seed),
        ("maddpg", 3, "idle", 4)
    );
    assert_eq!((m.input_dim, m.output_dim), (OBS_DIM, 2));
    assert!(m.env_steps > 0 && m.env_steps <= 2 * 60, "{}", m.env_steps);
    assert!(m.command.contains("drl --scale 3"), "{}", m.command);
    let (header, rows) = curve(&model.with_extension("curve.csv"));
    assert!(header.starts_with("episode,env_steps,updates,"), "{header}");
    assert_eq!(rows, 2, "one row per evaluation");
    assert!(model.with_extension("checkpoint").is_dir(), "checkpoint");

    let eval = train_cli(&[
        "eval-drl",
        "--scale",
        "3",
        "--vs",
        "idle",
        "--model",
        utf8(&model),
        "--instances",
        "1",
    ]);
    assert_ok(&eval);
    let text = stdout(&eval);
    assert!(
        text.contains("(trained V3 vs idle) at V3 vs idle: 2 matches"),
        "{text}"
    );
}

#[test]
fn drl_bad_input_exits_1_and_names_it() {
    let dir = tempfile::tempdir().expect("dir");
    let model = dir.path().join("x.safetensors");
    let common = ["--scale", "3", "--episodes", "1", "--quiet", "--out"];
    let mut args = vec!["drl", "--vs", "no-such-opponent"];
    args.extend(common);
    args.push(utf8(&model));
    assert_refused(
        &train_cli(&args),
        "loading the opponent plugin \"no-such-opponent\"",
    );

    let params = dir.path().join("bad.toml");
    std::fs::write(&params, "max_stepz = 60\n").expect("params");
    let mut args = vec!["drl", "--vs", "idle", "--params", utf8(&params)];
    args.extend(common);
    args.push(utf8(&model));
    let out = train_cli(&args);
    assert_refused(&out, "loading parameters from");
    assert!(stderr(&out).contains("max_stepz"), "{}", stderr(&out));
    assert!(!model.exists(), "nothing written");

    assert_refused(
        &train_cli(&[
            "eval-drl",
            "--model",
            utf8(&dir.path().join("missing.safetensors")),
        ]),
        "missing.json",
    );
}

#[test]
fn hrl_trains_a_tiny_job_that_eval_hrl_reads_back() {
    let dir = tempfile::tempdir().expect("dir");
    let stem = dir.path().join("v3");
    let out = train_cli(&[
        "hrl",
        "--scale",
        "3",
        "--vs",
        "idle",
        "--episodes",
        "1",
        "--instances",
        "1",
        "--eval-instances",
        "1",
        "--eval-every",
        "1",
        "--checkpoint-every",
        "1",
        "--update-every",
        "4",
        "--out",
        utf8(&stem),
        "--quiet",
        "--no-feedback",
    ]);
    assert_ok(&out);
    let text = stdout(&out);
    assert!(text.contains("trained 1 episodes"), "{text}");
    let (upper, lower) = (
        dir.path().join("v3.upper.safetensors"),
        dir.path().join("v3.lower.safetensors"),
    );
    assert!(
        text.contains(&format!(
            "wrote {} and {} with their manifests",
            upper.display(),
            lower.display()
        )),
        "{text}"
    );
    for (path, dim) in [(&upper, UPPER_DIM), (&lower, LOWER_DIM)] {
        nonempty(path);
        let m = Manifest::read(&manifest_path(path)).expect("manifest");
        m.check_layout_dim(dim).expect("layout");
        assert_eq!(
            (m.algorithm.as_str(), m.scale, m.opponent.as_str()),
            ("hrl-fb", 3, "idle")
        );
    }
    let (header, rows) = curve(&dir.path().join("v3.curve.csv"));
    assert!(header.starts_with("episode,env_steps,"), "{header}");
    assert_eq!(rows, 1, "one row per evaluation");
    assert!(dir.path().join("v3.checkpoint").is_dir(), "checkpoint");

    let eval = train_cli(&[
        "eval-hrl",
        "--scale",
        "3",
        "--vs",
        "idle",
        "--model",
        utf8(&stem),
        "--instances",
        "1",
    ]);
    assert_ok(&eval);
    let text = stdout(&eval);
    assert!(
        text.contains("(hrl-fb trained V3 vs idle) at V3 vs idle: 2 matches"),
        "{text}"
    );

    // Bad input: a model stem with nothing there.
    let missing = dir.path().join("nothing");
    let out = train_cli(&["eval-hrl", "--model", utf8(&missing)]);
    assert_refused(&out, "nothing.upper.json");
}
