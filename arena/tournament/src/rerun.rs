//! Playing recorded tournament matches again, this time with a replay, for the HTML report's
//! embedded viewers. A tournament stores no replays, but a match is a pure function of its seed,
//! scale, parameters and strategies (the configuration in `tournament.toml`), so playing it again
//! gives the same match — unless a plugin changed since, or a fault depended on the wall clock
//! (a hang). The re-played row is compared with the recorded one and any difference is reported.

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

use arena_host::{
    game::{Entrant, config_hash, play_guarded},
    plugin::PluginHost,
    replay::{Replay, read_replay},
};
use arena_results::{FaultRecord, MatchRow, PROVENANCE_COLUMNS, TIMING_COLUMNS, files};
use reports::highlights::{self, Highlight};

use crate::{ConfigError, ScheduledMatch, Tournament, config, runner, schedule::schedule};

/// One chosen match played again.
#[derive(Debug)]
pub struct Rerun {
    /// Why it was chosen, with its recorded row.
    pub highlight: Highlight,
    /// Its match key as a file name ([`safe_key`]).
    pub key: String,
    /// Its recorded faults.
    pub faults: Vec<FaultRecord>,
    /// The replay of the re-played match.
    pub replay: Replay,
    /// Where the replay file is, relative to the tournament directory.
    pub replay_file: String,
    /// Warnings (plain text): the re-played outcome differs from the CSV, a plugin changed.
    pub warnings: Vec<String>,
}

/// The chosen matches played again, and notes on what could not be (plain text).
#[derive(Debug, Default)]
pub struct Reruns {
    /// The re-played matches, in page order.
    pub matches: Vec<Rerun>,
    /// Notes: the cap, matches that could not be re-played, …
    pub notes: Vec<String>,
}

/// Replays could not be made at all (a single match that cannot be re-played is a note in the
/// page instead).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RerunError {
    /// The tournament directory's results could not be read.
    #[error(transparent)]
    Data(#[from] reports::data::DataError),
    /// Its `tournament.toml` could not be read.
    #[error("{0}\n  hint: the HTML report re-plays matches from the directory's tournament.toml")]
    Config(#[from] ConfigError),
    /// A file or directory could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// A match key as a file name: letters, digits, `-` and `.` kept, anything else `_`, plus eight
/// hex digits of the key's hash so that two keys never share a file.
pub fn safe_key(match_id: &str) -> String {
    let mut s: String = match_id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.push('-');
    s.push_str(&config_hash(match_id)[..8]);
    s
}

/// The columns in which a re-played row differs from the recorded one (wall-clock and
/// provenance columns left out), as `column: recorded X, re-played Y`.
pub fn differences(recorded: &MatchRow, replayed: &MatchRow) -> Vec<String> {
    let as_map = |r: &MatchRow| match serde_json::to_value(r) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => serde_json::Map::new(),
    };
    let (a, b) = (as_map(recorded), as_map(replayed));
    let mut out = Vec::new();
    for (k, va) in &a {
        if TIMING_COLUMNS.contains(&k.as_str()) || PROVENANCE_COLUMNS.contains(&k.as_str()) {
            continue;
        }
        let vb = b.get(k).unwrap_or(&serde_json::Value::Null);
        let same = match (va.as_f64(), vb.as_f64()) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
            _ => va == vb,
        };
        if !same {
            out.push(format!("{k}: recorded {va}, re-played {vb}"));
        }
    }
    out
}

/// Reads a replay whose last line may be torn (the thread of a match abandoned by the watchdog
/// may still be writing): the file is cut after its last complete line first.
fn read_tolerant(path: &Path) -> Result<Replay, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    if let Some(end) = bytes.iter().rposition(|b| *b == b'\n')
        && end + 1 < bytes.len()
    {
        std::fs::write(path, &bytes[..=end]).map_err(|e| e.to_string())?;
    }
    read_replay(path).map_err(|e| e.to_string())
}

/// Plays the report's chosen matches of the tournament in `dir` again with replays written to
/// `dir/replays/`. At most `max_replays` are chosen ([`reports::highlights::choose`]). Matches
/// that cannot be re-played (a plugin that no longer loads, a key not in the schedule) and
/// re-played outcomes that differ from the CSV become notes and warnings, not errors.
pub fn replay_highlights(
    dir: &Path,
    host: &PluginHost,
    max_replays: usize,
) -> Result<Reruns, RerunError> {
    let data = reports::data::load(dir)?;
    let chosen = highlights::choose(&data, max_replays);
    let mut section = Reruns::default();
    if max_replays == 0 {
        section
            .notes
            .push("Replays were turned off (--max-replays 0).".to_owned());
        return Ok(section);
    }
    if chosen.chosen.is_empty() {
        section
            .notes
            .push("No finished matches, so no replays.".to_owned());
        return Ok(section);
    }
    section.notes.push(format!(
        "Each match below was played again from its seed, scale, parameters and entrants (matches are deterministic), with a replay; the re-played result is checked against matches.csv. Shown: the closest decisive match, the longest match and every faulted match, at most {} in all.",
        chosen.cap
    ));
    if chosen.faulted_shown < chosen.faulted_total {
        section.notes.push(format!(
            "{} of {} faulted matches are shown (cap of {} replays; one per entrant and fault kind first, then spread over pairings and scales); all faults are in the table above and in {}.",
            chosen.faulted_shown,
            chosen.faulted_total,
            chosen.cap,
            files::FAULTS
        ));
    }

    let t: Tournament = config::load(&dir.join(files::CONFIG))?;
    let by_id: BTreeMap<String, ScheduledMatch> = schedule(&t)
        .into_iter()
        .map(|m| (m.id.clone(), m))
        .collect();
    // Load every entrant once; keep why a plugin failed to load.
    let loaded: Vec<Result<Entrant, String>> = t
        .config
        .entrants
        .iter()
        .enumerate()
        .map(|(i, e)| {
            crate::isolation::source(host, &t.config.isolation, dir, i, e)
                .map(|source| Entrant {
                    source,
                    config: e.config_text(),
                })
                .map_err(|err| err.to_string())
        })
        .collect();
    // Entrants whose plugin version or configuration differ from the manifest's.
    let mut changed: BTreeMap<usize, String> = BTreeMap::new();
    for (i, (c, e)) in t.config.entrants.iter().zip(&loaded).enumerate() {
        let Ok(e) = e else { continue };
        let Some(then) = data.manifest.entrants.iter().find(|x| x.name == c.name) else {
            continue;
        };
        let info = e.source.info();
        let (version, hash) = (info.version.to_string(), config_hash(&e.config));
        if then.version != version || then.config_hash != hash {
            changed.insert(
                i,
                format!(
                    "Entrant `{}` is now {} {} (config {hash}), but the tournament ran {} {} (config {}): this replay may not be the recorded match.",
                    c.name, info.name, version, then.plugin_name, then.version, then.config_hash
                ),
            );
        }
    }

    let replays_dir = dir.join(files::REPLAYS_DIR);
    std::fs::create_dir_all(&replays_dir).map_err(|source| RerunError::Io {
        path: replays_dir.clone(),
        source,
    })?;
    for h in &chosen.chosen {
        let id = &h.row.match_id;
        let Some(m) = by_id.get(id) else {
            section.notes.push(format!(
                "Match {id} is not in the schedule of {} (was the configuration edited?): not re-played.",
                files::CONFIG
            ));
            continue;
        };
        let (blue, red) = m.sides();
        let (eb, er) = match (&loaded[blue], &loaded[red]) {
            (Ok(b), Ok(r)) => (b, r),
            (Err(e), _) | (_, Err(e)) => {
                section
                    .notes
                    .push(format!("Match {id} could not be re-played: {e}"));
                continue;
            }
        };
        let file = format!("{}.jsonl", safe_key(id));
        let path = replays_dir.join(&file);
        let mut spec = runner::match_spec(&t, m);
        spec.replay = Some(path.clone());
        let result = match play_guarded(&spec, eb, er) {
            Ok(r) => r,
            Err(e) => {
                section
                    .notes
                    .push(format!("Match {id} could not be re-played: {e}"));
                continue;
            }
        };
        let replayed = runner::row_of(&t, m, &result);
        let mut warnings: Vec<String> = [blue, red]
            .iter()
            .filter_map(|i| changed.get(i).cloned())
            .collect();
        let diffs = differences(&h.row, &replayed);
        if !diffs.is_empty() {
            warnings.push(format!(
                "The re-played match differs from the recorded one ({}); the viewer shows the re-played match. A plugin may have changed since the tournament, or a fault depended on the wall clock.",
                diffs.join("; ")
            ));
        }
        let mut replay = match read_tolerant(&path) {
            Ok(r) => r,
            Err(e) => {
                section.notes.push(format!(
                    "The replay of match {id} could not be read back ({e}): not shown."
                ));
                continue;
            }
        };
        // A match the watchdog ended (a hang) leaves its replay without the end record: the
        // result is known here, so the viewer still shows it.
        if replay.end.is_none() {
            replay.end = Some(result.clone());
        }
        let faults: Vec<FaultRecord> = data
            .faults
            .iter()
            .filter(|f| &f.match_id == id)
            .cloned()
            .collect();
        section.matches.push(Rerun {
            highlight: h.clone(),
            key: safe_key(id),
            faults,
            replay,
            replay_file: format!("{}/{file}", files::REPLAYS_DIR),
            warnings,
        });
    }
    Ok(section)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_keys_are_file_names_and_distinct() {
        let a = safe_key("rush|idle|V3|message_loss=0.1;intel=global|5000|a_blue");
        assert!(
            a.starts_with("rush_idle_V3_message_loss_0.1_intel_global_5000_a_blue-"),
            "{a}"
        );
        assert!(
            a.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-._".contains(c))
        );
        // Keys that map to the same characters still get different names.
        assert_ne!(safe_key("a|b"), safe_key("a;b"));
    }

    #[test]
    fn differences_ignore_wall_clock_columns() {
        let a = MatchRow {
            steps: 120,
            blue_re: 1.5,
            blue_ti_mean_s: 1e-5,
            ..MatchRow::default()
        };
        let mut b = a.clone();
        b.blue_ti_mean_s = 3e-5;
        b.red_ti_max_s = 1.0;
        b.tournament = "0123456789abcdef".into();
        assert!(differences(&a, &b).is_empty());
        b.steps = 118;
        b.winner = arena_results::Winner::Red;
        let d = differences(&a, &b);
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(d.iter().any(|s| s == "steps: recorded 120, re-played 118"));
    }
}
