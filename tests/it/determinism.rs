//! Determinism: the same seed gives an identical replay; results do not depend on how many
//! matches run in parallel; the replay reader reads what the writer wrote.

use arena_host::game::{MatchResult, MatchSpec, play};

use arena_host::replay::read_replay;
use arena_tests::plugin;

/// A result with the wall-clock fields zeroed, for comparison.
fn timeless(mut r: MatchResult) -> MatchResult {
    for t in [&mut r.blue, &mut r.red] {
        t.decision = Default::default();
        t.real_time = true;
    }
    r
}

#[test]
fn same_seed_same_replay() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut frames = Vec::new();
    for name in ["a.jsonl", "b.jsonl"] {
        let mut s = MatchSpec::new(11, 7);
        s.params.sensor_noise = 0.03;
        s.params.message_loss = 0.1;
        s.replay = Some(dir.path().join(name));
        let r = play(&s, &plugin("rush"), &plugin("rush")).expect("match runs");
        let replay = read_replay(&dir.path().join(name)).expect("replay reads back");
        assert_eq!(replay.header.seed, 11);
        assert_eq!(replay.header.scale, 7);
        assert_eq!(
            replay.frames.len() as u32,
            r.steps + 1,
            "initial frame plus one per step"
        );
        assert_eq!(replay.frames[0].agents.len(), 14);
        assert_eq!(replay.end.as_ref().map(|e| e.winner), Some(r.winner));
        frames.push((replay.frames, timeless(r)));
    }
    assert_eq!(frames[0], frames[1]);
    // A different seed gives a different match.
    let other = play(&MatchSpec::new(12, 7), &plugin("rush"), &plugin("rush")).expect("match runs");
    assert_ne!(timeless(other), frames[0].1);
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let seeds: Vec<u64> = (20..26).collect();
    let run = |seed: u64| {
        timeless(
            play(&MatchSpec::new(seed, 5), &plugin("rush"), &plugin("idle")).expect("match runs"),
        )
    };
    let sequential: Vec<MatchResult> = seeds.iter().map(|&s| run(s)).collect();
    let parallel: Vec<MatchResult> = std::thread::scope(|scope| {
        let halves: Vec<_> = seeds
            .chunks(3)
            .map(|chunk| scope.spawn(move || chunk.iter().map(|&s| run(s)).collect::<Vec<_>>()))
            .collect();
        halves
            .into_iter()
            .flat_map(|h| h.join().expect("thread"))
            .collect()
    });
    assert_eq!(sequential, parallel);
}

#[test]
fn truncated_replay_reads_without_end_and_garbage_is_named() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("m.jsonl");
    let mut s = MatchSpec::new(13, 3);
    s.replay = Some(path.clone());
    play(&s, &plugin("rush"), &plugin("idle")).expect("match runs");
    let text = std::fs::read_to_string(&path).expect("read");
    let lines: Vec<&str> = text.lines().collect();
    let cut = dir.path().join("cut.jsonl");
    std::fs::write(&cut, lines[..lines.len() - 1].join("\n")).expect("write");
    let r = read_replay(&cut).expect("truncated replay still reads");
    assert!(r.end.is_none());
    let bad = dir.path().join("bad.jsonl");
    std::fs::write(&bad, format!("{}\nnot json\n", lines[0])).expect("write");
    let e = read_replay(&bad).expect_err("garbage line");
    assert!(e.to_string().contains("line 2"), "{e}");
}
