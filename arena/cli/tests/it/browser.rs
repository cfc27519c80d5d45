//! The replay viewer in a real browser: headless Chromium opens a viewer written by
//! `arena replay` for a `rush` vs `idle` match, at step 0 and scrubbed (through the slider's input
//! event, driven by the `#step=N` hash) to the first step after an elimination; the page's state
//! element must report as many agents drawn per team as the replay holds at that step. A
//! screenshot is saved under the cargo target directory.
//!
//! The tournament's HTML report too: a tiny round robin (rush, idle and the faulting test plugin)
//! writes `report.html`; in Chromium every embedded viewer must render (the parent page's
//! `#report-state` counts the frames whose `#viewer-state` reports a drawn step, and the agents
//! drawn), and a screenshot is saved.
//!
//! A scaffolded plugin's debug labels: `arena new-plugin` makes a crate, cargo builds it (in the
//! newcomer test's shared target directory), it plays a match with a replay, and in Chromium the
//! viewer reports as many labels drawn as the replay holds for that step, and none once the
//! "debug marks" layer is turned off.
//!
//! Without Chromium the test prints why it is skipped and passes, unless `CI` or
//! `ARENA_REQUIRE_BROWSER` is set (to anything but `0`/`false`), where it fails. `ARENA_CHROMIUM`
//! names the browser executable when it is not `chromium`/`chromium-browser`/`google-chrome` on
//! the PATH.

use std::{
    path::{Path, PathBuf},
    process::{Command, Output, Stdio},
    time::{Duration, Instant},
};

use crate::common::{arena_output, errors, faulty_plugin, png_size};
use arena_host::replay::read_replay;

fn arena(args: &[&str]) -> Output {
    let out = arena_output(args);
    assert!(
        out.status.success(),
        "arena {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("ARENA_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ]
    .iter()
    .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
    .find(|p| p.is_file())
}

/// What a Chromium run printed.
struct Run {
    ok: bool,
    stdout: String,
    stderr: String,
}

/// Runs headless Chromium on `url` with extra arguments, killed after 90 s. Output goes to files
/// (a dumped DOM is larger than a pipe's buffer, which would stall a child nobody reads from).
fn chromium(exe: &Path, profile: &Path, extra: &[String], url: &str) -> Run {
    let out_path = profile.join("stdout.txt");
    let err_path = profile.join("stderr.txt");
    let file = |p: &Path| std::fs::File::create(p).expect("chromium output file");
    let mut child = Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(file(&out_path))
        .stderr(file(&err_path))
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait on chromium") {
            break status;
        }
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 90 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let read =
        |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
    Run {
        ok: status.success(),
        stdout: read(&out_path),
        stderr: read(&err_path),
    }
}

/// The `data-*` attributes of the viewer's `<output id="viewer-state">` in a dumped DOM.
fn viewer_state(dom: &str) -> Vec<(String, String)> {
    state_of(dom, "viewer-state")
}

fn attr(state: &[(String, String)], name: &str) -> u32 {
    state
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no data-{name} in {state:?}"))
        .1
        .parse()
        .unwrap_or_else(|e| panic!("data-{name} in {state:?}: {e}"))
}

/// Width and height from a PNG's IHDR chunk.
/// The browser, or `None` (with the reason printed) where the test may be skipped.
fn chromium_or_skip() -> Option<PathBuf> {
    let exe = find_chromium();
    if exe.is_none() {
        let why =
            "headless Chromium not found (install the `chromium` package or set ARENA_CHROMIUM)";
        if flag("CI") || flag("ARENA_REQUIRE_BROWSER") {
            panic!("{why}; CI / ARENA_REQUIRE_BROWSER requires the browser test to run");
        }
        eprintln!("skipping the browser test: {why}");
    }
    exe
}

/// The `data-*` attributes of the element with this id in a dumped DOM.
fn state_of(dom: &str, id: &str) -> Vec<(String, String)> {
    let marker = format!("id=\"{id}\"");
    let start = dom
        .find(&marker)
        .unwrap_or_else(|| panic!("no #{id} in the DOM:\n{dom}"));
    let tag_start = dom[..start].rfind('<').expect("tag start");
    let tag_end = start + dom[start..].find('>').expect("tag end");
    let tag = &dom[tag_start..tag_end];
    let mut attrs = Vec::new();
    let mut rest = tag;
    while let Some(i) = rest.find(" data-") {
        rest = &rest[i + 6..];
        let eq = rest.find("=\"").expect("attribute value");
        let name = rest[..eq].to_owned();
        rest = &rest[eq + 2..];
        let close = rest.find('"').expect("closing quote");
        attrs.push((name, rest[..close].to_owned()));
        rest = &rest[close..];
    }
    attrs
}

/// Where screenshots go: `target/tmp/browser/`.
fn screenshot_dir() -> PathBuf {
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&shots).expect("screenshot dir");
    shots
}

#[test]
fn viewer_renders_the_replay_agents_in_chromium() {
    let Some(exe) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let jsonl = dir.path().join("match.jsonl");
    let html = dir.path().join("match.html");
    let s = |p: &Path| p.to_str().expect("utf-8 path").to_owned();
    arena(&[
        "match",
        "--blue",
        "rush",
        "--red",
        "idle",
        "--seed",
        "0",
        "--replay",
        &s(&jsonl),
    ]);
    arena(&["replay", &s(&jsonl), "--out", &s(&html)]);

    let replay = read_replay(&jsonl).expect("replay reads");
    let count = |step: u32| {
        let f = replay
            .frames
            .iter()
            .find(|f| f.step == step)
            .expect("frame of step");
        let blue = f
            .agents
            .iter()
            .filter(|a| a.side == plugins_sdk::Side::Blue)
            .count() as u32;
        (blue, f.agents.len() as u32 - blue)
    };
    // Scrub to the first state after an elimination, so the expected counts differ from step 0
    // (the last step when nobody fell).
    let last = replay.frames.last().expect("frames").step;
    let scrub_to = replay
        .frames
        .iter()
        .find(|f| !f.events.eliminated.is_empty())
        .map_or(last, |f| f.step);
    assert!(scrub_to > 0);

    let profile = tempfile::tempdir().expect("profile dir");
    let url = |step: u32| format!("file://{}#step={step}", html.display());
    for step in [0, scrub_to] {
        let out = chromium(&exe, profile.path(), &["--dump-dom".to_owned()], &url(step));
        assert!(out.ok, "chromium --dump-dom failed: {}", out.stderr);
        let state = viewer_state(&out.stdout);
        let (blue, red) = count(step);
        assert_eq!(attr(&state, "step"), step, "{state:?}");
        assert_eq!(
            attr(&state, "blue"),
            blue,
            "blue agents drawn at step {step}"
        );
        assert_eq!(attr(&state, "red"), red, "red agents drawn at step {step}");
        assert_eq!(attr(&state, "drawn"), blue + red, "{state:?}");
    }

    let png = screenshot_dir().join(format!("viewer-step-{scrub_to}.png"));
    let _ = std::fs::remove_file(&png);
    let out = chromium(
        &exe,
        profile.path(),
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=1300,1000".to_owned(),
        ],
        &format!("{}&layers=sectors,ids", url(scrub_to)),
    );
    assert!(out.ok, "chromium --screenshot failed: {}", out.stderr);
    let bytes = std::fs::read(&png).expect("screenshot written");
    assert_eq!(png_size(&bytes), (1300, 1000));
    // A blank page compresses to a few kB; the drawn field does not.
    assert!(
        bytes.len() > 30_000,
        "screenshot looks blank ({} bytes)",
        bytes.len()
    );
    eprintln!("screenshot saved to {}", png.display());
}

#[test]
fn tournament_html_report_renders_its_viewers_in_chromium() {
    let Some(exe) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let faulty = faulty_plugin();
    let cfg = dir.path().join("t.toml");
    std::fs::write(
        &cfg,
        format!(
            "name = \"browser\"\nformat = \"round-robin\"\nscales = [3]\n[seeds.evaluation]\nstart = 5000\ncount = 1\n\
             [[entrants]]\nname = \"rush\"\nplugin = \"rush\"\n[[entrants]]\nname = \"idle\"\nplugin = \"idle\"\n\
             [[entrants]]\nname = \"broken\"\nplugin = {faulty:?}\nconfig = {{ fault = \"panic\", at_step = 8 }}\n"
        ),
    )
    .expect("config");
    let out = dir.path().join("out");
    let s = |p: &Path| p.to_str().expect("utf-8 path").to_owned();
    // `arena tournament` writes report.html by default.
    arena(&["tournament", &s(&cfg), "--out", &s(&out), "--quiet"]);
    let html_path = out.join("report.html");
    let html = std::fs::read_to_string(&html_path).expect("report.html written by default");
    let viewers = html.matches("<iframe class=\"arena-replay\"").count() as u32;
    // Closest and/or longest of rush vs idle, and the 4 forfeits of `broken`.
    assert!((5..=6).contains(&viewers), "{viewers} viewers");

    let profile = tempfile::tempdir().expect("profile dir");
    let url = format!("file://{}", html_path.display());
    let run = chromium(&exe, profile.path(), &["--dump-dom".to_owned()], &url);
    assert!(run.ok, "chromium --dump-dom failed: {}", run.stderr);
    assert!(run.stdout.contains("<h2 id=\"table1\">Table I</h2>"));
    let state = state_of(&run.stdout, "report-state");
    assert_eq!(attr(&state, "viewers"), viewers, "{state:?}");
    assert_eq!(
        attr(&state, "rendered"),
        viewers,
        "every viewer drew: {state:?}"
    );
    // Each viewer opens at step 0, where all 3 + 3 agents of its V3 match are alive.
    assert_eq!(attr(&state, "drawn"), 6 * viewers, "{state:?}");

    let png = screenshot_dir().join("report.png");
    let _ = std::fs::remove_file(&png);
    let run = chromium(
        &exe,
        profile.path(),
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=1300,2600".to_owned(),
        ],
        &url,
    );
    assert!(run.ok, "chromium --screenshot failed: {}", run.stderr);
    let bytes = std::fs::read(&png).expect("screenshot written");
    assert_eq!(png_size(&bytes), (1300, 2600));
    assert!(
        bytes.len() > 60_000,
        "screenshot looks blank ({} bytes)",
        bytes.len()
    );
    eprintln!("screenshot saved to {}", png.display());
}

#[test]
fn a_scaffolded_plugins_debug_labels_are_drawn_in_chromium() {
    let Some(exe) = chromium_or_skip() else {
        return;
    };
    let tmp = tempfile::tempdir().expect("tempdir");
    let s = |p: &Path| p.to_str().expect("utf-8 path").to_owned();
    let name = format!("{}-labels", crate::newcomer::plugin_name());
    let crate_dir = tmp.path().join(&name);
    arena(&["new-plugin", &name, "--path", &s(&crate_dir)]);
    let out = crate::newcomer::cargo(&crate_dir, &["build"]);
    assert!(out.status.success(), "cargo build: {}", errors(&out));
    let file = arena_host::plugin::file_name(&name);
    let lib = tmp.path().join(&file);
    std::fs::copy(
        crate::newcomer::target_dir().join("debug").join(&file),
        &lib,
    )
    .expect("built library");

    let jsonl = tmp.path().join("labels.jsonl");
    let html = tmp.path().join("labels.html");
    // Through a worker process (the default): the marks cross the worker protocol.
    arena(&[
        "match",
        "--blue",
        &s(&lib),
        "--red",
        "idle",
        "--scale",
        "3",
        "--seed",
        "0",
        "--replay",
        &s(&jsonl),
    ]);
    arena(&["replay", &s(&jsonl), "--out", &s(&html)]);
    let replay = read_replay(&jsonl).expect("replay reads");
    let frame = replay.frames.iter().find(|f| f.step == 1).expect("step 1");
    let labelled = frame.debug.iter().filter(|m| !m.label.is_empty()).count() as u32;
    // The scaffold labels every agent ("chase #k" or "search").
    assert_eq!(labelled, 3, "{:?}", frame.debug);

    let profile = tempfile::tempdir().expect("profile dir");
    for (hash, want) in [("#step=1", labelled), ("#step=1&hide=debug", 0)] {
        let url = format!("file://{}{hash}", html.display());
        let out = chromium(&exe, profile.path(), &["--dump-dom".to_owned()], &url);
        assert!(out.ok, "chromium --dump-dom failed: {}", out.stderr);
        let state = viewer_state(&out.stdout);
        assert_eq!(attr(&state, "step"), 1, "{state:?}");
        assert_eq!(attr(&state, "marks"), frame.debug.len() as u32, "{state:?}");
        assert_eq!(attr(&state, "labels"), want, "{hash}: {state:?}");
    }
    let png = screenshot_dir().join("viewer-labels.png");
    let _ = std::fs::remove_file(&png);
    let out = chromium(
        &exe,
        profile.path(),
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=1300,1000".to_owned(),
        ],
        &format!("file://{}#step=20", html.display()),
    );
    assert!(out.ok, "chromium --screenshot failed: {}", out.stderr);
    eprintln!("screenshot saved to {}", png.display());
}
