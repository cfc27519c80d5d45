//! `arena replay` end to end: the HTML viewer is self-contained and embeds every frame of the
//! replay `arena match --replay` wrote; `--frames` writes PNG and SVG snapshots of the chosen
//! steps; bad input gives errors that name the problem.

use std::{
    path::{Path, PathBuf},
    process::Output,
};

use crate::common::{arena_output as arena, png_size};
use arena_host::replay::read_replay;

fn ok(args: &[&str]) -> Output {
    let out = arena(args);
    assert!(
        out.status.success(),
        "arena {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Plays rush vs idle (seed 0, V5) with a replay in `dir`.
fn replay_in(dir: &Path) -> PathBuf {
    let path = dir.join("m.jsonl");
    ok(&[
        "match",
        "--blue",
        "rush",
        "--red",
        "idle",
        "--seed",
        "0",
        "--replay",
        s(&path),
    ]);
    path
}

/// The JSON embedded in a viewer page.
fn embedded(page: &str) -> serde_json::Value {
    let open = "<script type=\"application/json\" id=\"replay-data\">";
    let start = page.find(open).expect("data block") + open.len();
    let end = start + page[start..].find("</script>").expect("end of data block");
    serde_json::from_str(&page[start..end]).expect("embedded JSON parses")
}

#[test]
fn html_viewer_is_self_contained_and_embeds_every_frame() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jsonl = replay_in(dir.path());
    // No --out: the page goes next to the replay.
    let out = ok(&["replay", s(&jsonl)]);
    let html = dir.path().join("m.html");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("m.html"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let page = std::fs::read_to_string(&html).expect("viewer written");
    for remote in ["http://", "https://", "<link", "@import", " src="] {
        assert!(
            !page.contains(remote),
            "page refers to {remote:?}: not self-contained"
        );
    }
    assert!(page.contains("<canvas id=\"field\""));

    let replay = read_replay(&jsonl).expect("replay");
    let data = embedded(&page);
    let frames = data["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), replay.frames.len());
    assert_eq!(data["scale"], 5);
    assert_eq!(data["blue"]["name"], "rush");
    assert_eq!(
        data["end"]["steps"],
        replay.end.as_ref().expect("end").steps
    );
    assert_eq!(
        data["rects"].as_array().map(Vec::len),
        Some(replay.header.rects.len())
    );
    let mut fallen = 0;
    for (f, v) in replay.frames.iter().zip(frames) {
        assert_eq!(v["s"], f.step);
        assert_eq!(v["a"].as_array().map(Vec::len), Some(f.agents.len()));
        let shots = v["shots"].as_array().map_or(0, Vec::len);
        assert_eq!(shots, f.events.shots.len(), "shots at step {}", f.step);
        // Every elimination has a place where the agent fell, the one the replay recorded.
        let dead = v["dead"].as_array().cloned().unwrap_or_default();
        assert_eq!(dead.len(), f.events.eliminated.len(), "step {}", f.step);
        for (d, a) in dead.iter().zip(&f.fallen) {
            assert_eq!(d[1], a.id);
            let x = d[2].as_f64().expect("x");
            assert!((x - f64::from(a.pos[0])).abs() < 1e-3, "{d} vs {a:?}");
        }
        fallen += dead.len();
    }
    let survivors = replay
        .end
        .as_ref()
        .map(|e| e.blue.survivors + e.red.survivors);
    assert_eq!(Some(10 - fallen as u32), survivors);
}

#[test]
fn frames_write_png_and_svg_snapshots_of_the_chosen_steps() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jsonl = replay_in(dir.path());
    let last = read_replay(&jsonl)
        .expect("replay")
        .frames
        .last()
        .expect("frames")
        .step;
    let pngs = dir.path().join("png");
    ok(&[
        "replay",
        s(&jsonl),
        "--frames",
        "0,50,end",
        "--out-dir",
        s(&pngs),
    ]);
    // Only --frames: no HTML page.
    assert!(!dir.path().join("m.html").exists());
    for step in [0, 50, last] {
        let p = pngs.join(format!("step-{step:04}.png"));
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let (w, h) = png_size(&bytes);
        assert!(w > 1000 && h > 600 && w > h, "{w}×{h}");
        assert!(bytes.len() > 20_000, "{} looks blank", p.display());
    }
    let svgs = dir.path().join("svg");
    ok(&[
        "replay",
        s(&jsonl),
        "--frames",
        "50",
        "--format",
        "svg",
        "--out-dir",
        s(&svgs),
        "--show",
        "windows,covers",
    ]);
    let svg = std::fs::read_to_string(svgs.join("step-0050.svg")).expect("svg written");
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    assert!(svg.contains("step 50"), "caption names the step");
    assert!(
        svg.contains("observation window"),
        "legend lists the windows shown"
    );
}

#[test]
fn bad_replay_arguments_name_the_problem() {
    let dir = tempfile::tempdir().expect("tempdir");
    let jsonl = replay_in(dir.path());
    let err = |args: &[&str]| {
        let out = arena(args);
        assert!(!out.status.success(), "arena {args:?} should fail");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let out_dir = dir.path().join("x");
    let e = err(&[
        "replay",
        s(&jsonl),
        "--frames",
        "9999",
        "--out-dir",
        s(&out_dir),
    ]);
    assert!(
        e.contains("step 9999 is not in the replay") && e.contains("0..=300"),
        "{e}"
    );
    let e = err(&[
        "replay",
        s(&jsonl),
        "--frames",
        "0,ten",
        "--out-dir",
        s(&out_dir),
    ]);
    assert!(e.contains("\"ten\""), "{e}");
    let e = err(&[
        "replay",
        s(&jsonl),
        "--frames",
        "0",
        "--show",
        "sector",
        "--out-dir",
        s(&out_dir),
    ]);
    assert!(e.contains("\"sector\"") && e.contains("sectors"), "{e}");
    let missing = dir.path().join("nope.jsonl");
    let e = err(&["replay", s(&missing)]);
    assert!(e.contains("nope.jsonl"), "{e}");
    let garbage = dir.path().join("g.jsonl");
    std::fs::write(&garbage, "not json\n").expect("write");
    let e = err(&["replay", s(&garbage)]);
    assert!(e.contains("line 1"), "{e}");
}
