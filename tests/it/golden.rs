//! The golden test: behaviour is unchanged by refactors. Two fixed tournaments
//! (`tests/golden/*.toml`: every built-in strategy pairing at V3/V5/V9, and a noisy one with
//! message loss, sensor noise and local intel) are played through the library and every row of
//! their results, timing columns aside, must equal the rows recorded in `tests/golden/*.csv`
//! before the crates were split (issue 19).
//!
//! When a rule change is the point of a commit, regenerate with `ARENA_GOLDEN_WRITE=1 cargo test
//! -p arena-tests golden` and say so in the commit and in `docs/rules.md`.

use std::{collections::BTreeMap, path::PathBuf, sync::Arc};

use arena_host::{game::Entrant, plugin::StrategySource};
use arena_results::{PROVENANCE_COLUMNS, TIMING_COLUMNS};
use arena_tests::host;
use arena_tournament::{config, runner, schedule};

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden")
}

/// Plays the tournament of `name.toml` and returns its rows as CSV records without the timing
/// columns, keyed by match id, with the header.
fn play(name: &str) -> (Vec<String>, BTreeMap<String, Vec<String>>) {
    let t = config::load(&golden_dir().join(format!("{name}.toml"))).expect("golden config");
    let h = host();
    let entrants: Vec<Entrant> = t
        .config
        .entrants
        .iter()
        .map(|e| {
            let p = h.load(&e.plugin).unwrap_or_else(|err| panic!("{err}"));
            let source: Arc<dyn StrategySource> = p;
            Entrant {
                source,
                config: e.config_text(),
            }
        })
        .collect();
    let matches = schedule::schedule(&t);
    let mut w = csv::Writer::from_writer(Vec::new());
    runner::play_all::<runner::PoolError>(&t, &entrants, &matches, 2, |m, r| {
        let r = r.expect("the match plays");
        w.serialize(runner::row_of(&t, m, &r)).expect("row");
        Ok(())
    })
    .expect("pool");
    let text = w.into_inner().expect("csv");
    records(&String::from_utf8(text).expect("utf-8"))
}

/// The header and the rows of a CSV text, timing and provenance columns (the tournament id,
/// added after the golden files were recorded) dropped, keyed by `match_id`.
fn records(text: &str) -> (Vec<String>, BTreeMap<String, Vec<String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .expect("header")
        .iter()
        .map(str::to_owned)
        .collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| {
            let c = header[i].as_str();
            !TIMING_COLUMNS.contains(&c) && !PROVENANCE_COLUMNS.contains(&c)
        })
        .collect();
    let mut rows = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.expect("record");
        let row: Vec<String> = keep.iter().map(|&i| rec[i].to_owned()).collect();
        rows.insert(row[0].clone(), row);
    }
    (keep.iter().map(|&i| header[i].clone()).collect(), rows)
}

fn check(name: &str) {
    let (header, played) = play(name);
    let path = golden_dir().join(format!("{name}.csv"));
    if std::env::var_os("ARENA_GOLDEN_WRITE").is_some() {
        let mut w = csv::Writer::from_path(&path).expect("write golden");
        w.write_record(&header).expect("header");
        for row in played.values() {
            w.write_record(row).expect("row");
        }
        w.flush().expect("flush");
        eprintln!("rewrote {}", path.display());
        return;
    }
    let text = std::fs::read_to_string(&path).expect("golden csv");
    let (want_header, want) = records(&text);
    assert_eq!(header, want_header, "the results' columns changed");
    let mut diffs = Vec::new();
    for (id, row) in &want {
        match played.get(id) {
            None => diffs.push(format!("{id}: not played")),
            Some(got) if got != row => {
                let cols: Vec<String> = header
                    .iter()
                    .zip(row.iter().zip(got))
                    .filter(|(_, (a, b))| a != b)
                    .map(|(c, (a, b))| format!("{c}: golden {a}, now {b}"))
                    .collect();
                diffs.push(format!("{id}: {}", cols.join("; ")));
            }
            Some(_) => {}
        }
    }
    diffs.extend(
        played
            .keys()
            .filter(|k| !want.contains_key(*k))
            .map(|k| format!("{k}: played but not in the golden file")),
    );
    assert!(
        diffs.is_empty(),
        "{} of {} golden rows of {name} differ:\n{}",
        diffs.len(),
        want.len(),
        diffs
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(want.len() >= 80, "the golden file {name} is too small");
}

#[test]
fn golden_tournament_is_unchanged() {
    check("golden");
}

#[test]
fn golden_noisy_tournament_is_unchanged() {
    check("golden-noisy");
}
