//! Tournaments through the library, with the faulty test plugin: every scheduled match is
//! played and recorded exactly once, each fault becomes a record in `faults.jsonl` tied to its
//! match, and the report's fault table and win rates follow from them. Sessions
//! ([`arena_tournament::session`]): a tournament stopped after a few matches and resumed records
//! the same rows as one played at once.

use std::path::Path;

use arena_results::{EndReason, FaultKind, FaultRecord, Manifest, MatchRow, Winner, files};
use arena_tests::{faulty, plugin};
use arena_tournament::{
    SessionError, config, identity, manifest, runner, schedule,
    session::{self, Flow, Plan, Progress, StartOptions, Tally},
    store::{Store, StoreError},
};

const CONFIG: &str = r#"
name = "faults"
format = "gauntlet"
candidates = ["faulty"]
scales = [3, 4]
[seeds.evaluation]
start = 77
count = 3
[[entrants]]
name = "faulty"
plugin = "mock_faulty"
config = { fault = "error", at_step = 2 }
[[entrants]]
name = "idle"
plugin = "idle"
"#;

#[test]
fn faults_are_recorded_per_match_and_reported() {
    let t = config::parse(CONFIG, "faults").expect("valid");
    let entrants = vec![faulty(&t.config.entrants[0].config_text()), plugin("idle")];
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path();
    let matches = schedule::schedule(&t);
    assert_eq!(matches.len(), 2 * 3 * 2);
    let mut store = Store::create(dir).expect("store");
    let text = t.to_toml();
    std::fs::write(dir.join(files::CONFIG), &text).expect("config");
    let infos = manifest::entrant_infos(&t, &entrants);
    let id = identity::of(&text, &infos);
    let mut mf = manifest::new_manifest(&t, infos, id, None, Vec::new(), matches.len());
    mf.sessions.push(manifest::session(2));
    runner::play_all::<runner::PoolError>(&t, &entrants, &matches, 2, |m, r| {
        let r = r.expect("plays");
        store
            .append(&runner::row_of(&t, m, &r), &runner::faults_of(&t, m, &r))
            .expect("append");
        Ok(())
    })
    .expect("pool");
    manifest::write(dir, &mf).expect("manifest");

    let text = std::fs::read_to_string(dir.join(files::MATCHES)).expect("csv");
    let (rows, bad) = reports::data::parse_rows(&text);
    assert_eq!(bad, 0);
    let mut ids: Vec<&str> = rows.iter().map(|r| r.match_id.as_str()).collect();
    ids.sort_unstable();
    let mut want: Vec<&str> = matches.iter().map(|m| m.id.as_str()).collect();
    want.sort_unstable();
    assert_eq!(ids, want, "every scheduled match exactly once");
    for r in &rows {
        assert_eq!(r.reason, EndReason::Forfeit, "{}", r.match_id);
        let faulty_blue = r.blue == "faulty";
        assert_eq!(
            r.winner,
            if faulty_blue {
                Winner::Red
            } else {
                Winner::Blue
            }
        );
        assert_eq!(
            (r.blue_faults, r.red_faults),
            if faulty_blue { (1, 0) } else { (0, 1) }
        );
    }

    let faults: Vec<FaultRecord> = std::fs::read_to_string(dir.join(files::FAULTS))
        .expect("faults")
        .lines()
        .map(|l| serde_json::from_str(l).expect("record"))
        .collect();
    assert_eq!(faults.len(), rows.len(), "one fault per match");
    for f in &faults {
        assert!(ids.contains(&f.match_id.as_str()));
        assert_eq!(
            (f.entrant.as_str(), f.kind, f.step),
            ("faulty", FaultKind::Error, 2)
        );
    }

    let summary = reports::write_report(dir).expect("report");
    assert_eq!(summary.matches, 12);
    let md = std::fs::read_to_string(&summary.report).expect("report.md");
    assert!(md.contains("| faulty | error | 12 |"), "{md}");
    assert!(md.contains("| faulty | V3 | "), "{md}");
    assert!(
        md.contains("| 0.00 [0.00, 0.39] | 0/0/6 | 6 |"),
        "Wilson for 0/6:\n{md}"
    );
}

/// Rush and idle, round robin at V3 and V4 over 5 instances: 2 × 5 × 2 = 20 matches.
const SMALL: &str = r#"
name = "small"
format = "round-robin"
scales = [3, 4]
[seeds.training]
start = 0
count = 100
[seeds.evaluation]
start = 300
count = 5
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
"#;

/// Asks to stop once `after` matches are recorded; remembers what the session said it would do.
struct StopAfter {
    after: usize,
    seen: usize,
    plan: Option<(usize, usize, usize)>,
}

impl Progress for StopAfter {
    fn started(&mut self, plan: &Plan<'_>) {
        self.plan = Some((plan.matches_total, plan.done, plan.to_play));
    }

    fn recorded(&mut self, _row: &MatchRow, _tally: &Tally) -> Flow {
        self.seen += 1;
        if self.seen >= self.after {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}

/// Keeps the notices a session gives.
struct Notices(Vec<String>);

impl Progress for Notices {
    fn notice(&mut self, notice: &session::Notice) {
        self.0.push(notice.to_string());
    }
}

fn csv_rows(dir: &Path) -> Vec<MatchRow> {
    let text = std::fs::read_to_string(dir.join(files::MATCHES)).expect("matches.csv");
    let (rows, bad) = reports::data::parse_rows(&text);
    assert_eq!(bad, 0);
    rows
}

/// Rows by key, without the wall-clock columns: what must not depend on interruptions.
fn canonical(mut rows: Vec<MatchRow>) -> Vec<MatchRow> {
    rows.sort_by(|a, b| a.match_id.cmp(&b.match_id));
    for r in &mut rows {
        (r.blue_ti_mean_s, r.red_ti_mean_s) = (0.0, 0.0);
        (r.blue_ti_max_s, r.red_ti_max_s) = (0.0, 0.0);
    }
    rows
}

fn read_manifest(dir: &Path) -> Manifest {
    manifest::read(dir).expect("manifest")
}

#[test]
fn a_session_stopped_and_resumed_records_what_one_uninterrupted_run_does() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = tmp.path().join("small.toml");
    std::fs::write(&cfg, SMALL).expect("config");
    let host = arena_tests::host();
    let options = StartOptions {
        jobs: 2,
        skip_missing: false,
        ..StartOptions::default()
    };

    let stopped_dir = tmp.path().join("stopped");
    let mut stop = StopAfter {
        after: 7,
        seen: 0,
        plan: None,
    };
    let first = session::start(&cfg, Some(&stopped_dir), &options, &host, &mut stop)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(stop.plan, Some((20, 0, 20)));
    assert_eq!((first.matches_total, first.played), (20, 7));
    assert!(!first.complete());
    assert_eq!(
        csv_rows(&stopped_dir).len(),
        7,
        "the matches in flight are dropped"
    );
    let m = read_manifest(&stopped_dir);
    assert_eq!(m.sessions.len(), 1);
    assert_eq!(m.sessions[0].matches_played, 7);
    assert!(
        m.sessions[0].finished.is_none(),
        "a stopped session has no end"
    );

    // A second start into the directory is refused, pointing at resume.
    let again = session::start(&cfg, Some(&stopped_dir), &options, &host, &mut ());
    match again {
        Err(e @ SessionError::Store(StoreError::Exists { .. })) => {
            assert!(e.to_string().contains("--resume"), "{e}")
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(csv_rows(&stopped_dir).len(), 7, "nothing overwritten");

    let mut watch = StopAfter {
        after: usize::MAX,
        seen: 0,
        plan: None,
    };
    let resumed =
        session::resume(&stopped_dir, 1, &host, &mut watch).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(watch.plan, Some((20, 7, 13)));
    assert_eq!((resumed.done_before, resumed.played), (7, 13));
    assert!(resumed.complete());
    let m = read_manifest(&stopped_dir);
    assert_eq!(m.sessions.len(), 2);
    assert_eq!(m.sessions[1].matches_played, 13);
    assert!(m.sessions[1].finished.is_some());

    let full_dir = tmp.path().join("full");
    let full = session::start(&cfg, Some(&full_dir), &options, &host, &mut ())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((full.played, full.recorded()), (20, 20));
    let full_rows = canonical(csv_rows(&full_dir));
    assert_eq!(canonical(csv_rows(&stopped_dir)), full_rows);
    assert_eq!(
        resumed.tally, full.tally,
        "the tally covers earlier sessions"
    );
    let counted: u32 = full
        .tally
        .entries()
        .map(|(_, c)| c.iter().sum::<u32>())
        .sum();
    assert_eq!(counted, 40, "each match counts for both entrants");
    // The comparison has something to compare: the matches do not all end alike.
    let steps: std::collections::BTreeSet<u32> = full_rows.iter().map(|r| r.steps).collect();
    assert!(steps.len() > 1, "{steps:?}");

    // Resuming a finished tournament plays nothing and changes nothing.
    let before = std::fs::read(stopped_dir.join(files::MATCHES)).expect("csv");
    let nothing =
        session::resume(&stopped_dir, 2, &host, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((nothing.played, nothing.recorded()), (0, 20));
    assert_eq!(
        std::fs::read(stopped_dir.join(files::MATCHES)).expect("csv"),
        before
    );
}

#[test]
fn a_session_names_missing_plugins_and_writes_nothing() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = tmp.path().join("missing.toml");
    let text = format!("{SMALL}[[entrants]]\nname = \"later\"\nplugin = \"not-built-yet\"\n");
    std::fs::write(&cfg, text).expect("config");
    let out = tmp.path().join("out");
    let host = arena_tests::host();
    let err = session::start(&cfg, Some(&out), &StartOptions::default(), &host, &mut ())
        .expect_err("a plugin is missing");
    let msg = err.to_string();
    assert!(
        msg.starts_with("1 of 3 entrants have no plugin installed:")
            && msg.contains("`later` needs plugin `not-built-yet`")
            && msg.contains("--skip-missing to play the other 2 entrant(s)"),
        "{msg}"
    );
    assert!(!out.exists(), "nothing written");
    let options = StartOptions {
        jobs: 1,
        skip_missing: true,
        ..StartOptions::default()
    };
    let mut notices = Notices(Vec::new());
    let s = session::start(&cfg, Some(&out), &options, &host, &mut notices)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.played, 20);
    assert_eq!(notices.0.len(), 1, "{:?}", notices.0);
    assert!(
        notices.0[0].contains("`later` needs plugin") && notices.0[0].contains("playing without"),
        "{}",
        notices.0[0]
    );
    assert_eq!(read_manifest(&out).skipped, vec!["later".to_owned()]);
}
