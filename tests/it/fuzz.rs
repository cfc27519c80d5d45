//! Fuzzing (proptest) of the files the arena reads back: a replay file cut short, with bytes
//! changed or lines inserted, is read or refused with an error, never a panic. The parameter
//! table's fuzz lives with the parameters (`arena_world::params`' tests). Few cases, to stay
//! fast in CI.

use std::sync::OnceLock;

use arena_host::game::{MatchSpec, play};
use arena_host::replay::read_replay;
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
        let mut bytes = replay_bytes().to_vec();
        bytes.truncate((bytes.len() as f64 * cut) as usize);
        for (at, b) in flips {
            if !bytes.is_empty() {
                let i = ((bytes.len() - 1) as f64 * at) as usize;
                bytes[i] = b;
            }
        }
        if let Some(j) = junk {
            let at = bytes.iter().position(|&b| b == b'\n').map_or(0, |i| i + 1);
            let line = format!("{j}\n");
            bytes.splice(at..at, line.into_bytes());
        }
        match read(&bytes) {
            Ok(frames) => prop_assert!(frames <= 31),
            Err(message) => prop_assert!(!message.is_empty()),
        }
    }
}
