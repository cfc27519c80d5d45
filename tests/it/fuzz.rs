//! Fuzzing (proptest) of the files the arena reads back: a replay file, a tournament
//! configuration and a tournament directory's `matches.csv` on `--resume`, cut short, with bytes
//! changed or lines inserted, are read or refused with an error, never a panic (and a resume that
//! is accepted ends with every match recorded once). The parameter table's fuzz lives with the
//! parameters (`arena_world::params`' tests). Few cases, to stay fast in CI.

use std::sync::OnceLock;

use std::path::{Path, PathBuf};

use arena_host::game::{MatchSpec, play};
use arena_host::replay::read_replay;
use arena_results::files;
use arena_tournament::{config, session};
use proptest::prelude::*;

/// The bytes of one real replay (V3 rush against idle, 30 steps).
fn replay_bytes() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("r.jsonl");
        let mut spec = MatchSpec::new(3, 3);
        spec.params.max_steps = 30;
        spec.replay = Some(path.clone());
        play(
            &spec,
            &arena_tests::plugin("rush"),
            &arena_tests::plugin("idle"),
        )
        .expect("plays");
        std::fs::read(&path).expect("replay written")
    })
}

fn read(bytes: &[u8]) -> Result<usize, String> {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("f.jsonl");
    std::fs::write(&path, bytes).expect("write");
    read_replay(&path)
        .map(|r| r.frames.len())
        .map_err(|e| e.to_string())
}

#[test]
fn the_real_replay_reads() {
    assert_eq!(read(replay_bytes()), Ok(31), "the start and 30 steps");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_damaged_replay_is_read_or_refused(
        cut in 0.0f64..1.0,
        flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..4),
        junk in proptest::option::of("[ -~]{0,40}"),
    ) {
        let bytes = damage(replay_bytes().to_vec(), cut, &flips, junk.as_deref());
        match read(&bytes) {
            Ok(frames) => prop_assert!(frames <= 31),
            Err(message) => prop_assert!(!message.is_empty()),
        }
    }
}

/// Damages `bytes`: cut at a fraction, a few bytes replaced, an optional junk line inserted
/// after the first line.
fn damage(mut bytes: Vec<u8>, cut: f64, flips: &[(f64, u8)], junk: Option<&str>) -> Vec<u8> {
    bytes.truncate((bytes.len() as f64 * cut) as usize);
    for &(at, b) in flips {
        if !bytes.is_empty() {
            let i = ((bytes.len() - 1) as f64 * at) as usize;
            bytes[i] = b;
        }
    }
    if let Some(j) = junk {
        let at = bytes.iter().position(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.splice(at..at, format!("{j}\n").into_bytes());
    }
    bytes
}

/// A small tournament: rush against idle, V3, 3 instances, both colours (6 matches).
const SMALL: &str = r#"
name = "fuzz"
format = "round-robin"
scales = [3]
[seeds.evaluation]
start = 40
count = 3
[params]
max_steps = 40
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#;

/// The bundled default configuration and the small one above.
fn config_texts() -> [&'static str; 2] {
    [include_str!("../../configs/default.toml"), SMALL]
}

/// A finished run of [`SMALL`], played once: its directory.
fn finished_run() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().expect("tempdir");
        let cfg = tmp.path().join("fuzz.toml");
        std::fs::write(&cfg, SMALL).expect("config");
        let out = tmp.path().join("run");
        let s = session::start(
            &cfg,
            Some(&out),
            &session::StartOptions::default(),
            &arena_tests::host(),
            &mut (),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(s.complete(), "the small tournament finishes");
        (tmp, out)
    })
    .1
}

/// Copies a finished run's files into `to`.
fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read run") {
        let e = e.expect("entry");
        if e.file_type().expect("type").is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).expect("copy");
        }
    }
}

/// The match ids of a `matches.csv` (its first column), header left out.
fn match_ids(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("matches.csv");
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let mut ids: Vec<String> = r
        .records()
        .map(|rec| rec.expect("a well-formed row after resume")[0].to_owned())
        .collect();
    ids.sort();
    ids
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_damaged_tournament_config_parses_or_is_refused(
        which in 0usize..2,
        cut in 0.0f64..=1.0,
        flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..4),
        junk in proptest::option::of("[ -~]{0,40}"),
    ) {
        let bytes = damage(config_texts()[which].as_bytes().to_vec(), cut, &flips, junk.as_deref());
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = config::parse(&text, "fuzz") {
            prop_assert!(!e.to_string().is_empty());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn a_damaged_matches_csv_resumes_to_every_match_once_or_is_refused(
        cut in 0.0f64..=1.0,
        flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..3),
        junk in proptest::option::of("[ -~]{0,60}"),
    ) {
        let run = finished_run();
        let full = match_ids(&run.join(files::MATCHES));
        let tmp = tempfile::tempdir().expect("tempdir");
        let dir = tmp.path().join("run");
        copy_run(run, &dir);
        let csv_path = dir.join(files::MATCHES);
        let bytes = std::fs::read(&csv_path).expect("matches.csv");
        std::fs::write(&csv_path, damage(bytes, cut, &flips, junk.as_deref())).expect("write");
        match session::resume(&dir, 1, &arena_tests::host(), &mut ()) {
            Ok(s) => {
                prop_assert!(s.complete());
                prop_assert_eq!(match_ids(&csv_path), full.clone());
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
