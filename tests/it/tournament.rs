//! Tournaments through the library, with the faulty test plugin: every scheduled match is
//! played and recorded exactly once, each fault becomes a record in `faults.jsonl` tied to its
//! match, and the report's fault table and win rates follow from them.

use arena_results::{FaultRecord, files};
use arena_tests::{faulty, plugin};
use arena_tournament::{config, manifest, runner, schedule, store::Store};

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
    std::fs::write(dir.join(files::CONFIG), t.to_toml()).expect("config");
    let mut mf = manifest::new_manifest(&t, &entrants, Vec::new(), matches.len());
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
        assert_eq!(r.reason, "forfeit", "{}", r.match_id);
        let faulty_blue = r.blue == "faulty";
        assert_eq!(r.winner, if faulty_blue { "red" } else { "blue" });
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
            (f.entrant.as_str(), f.kind.as_str(), f.step),
            ("faulty", "error", 2)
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
