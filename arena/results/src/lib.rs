//! # arena-results: the files of Swarm Arena's results, defined once
//!
//! What a tournament writes into its directory and the reports read: the per-match CSV row
//! ([`MatchRow`]), the fault records ([`FaultRecord`], JSON Lines) and the manifest
//! ([`Manifest`], JSON). Used by the tournament store, the trainer and `reports`.
//!
//! The outcome columns are typed with the SDK's enums ([`Winner`], [`EndReason`], [`FaultKind`],
//! re-exported here), which serialise as the snake_case strings the files hold.
#![deny(missing_docs)]

pub mod curve;

use serde::{Deserialize, Serialize};

pub use plugins_sdk::{EndReason, FaultKind, Winner};

/// Version of the per-match CSV schema ([`MatchRow`]); bump it when a column changes.
/// Schema 3 added the `tournament` column ([`MatchRow::tournament`]); files of schema 2 still
/// read (the column is then empty) but cannot be resumed.
pub const MATCH_CSV_SCHEMA: u32 = 3;

/// File names inside a tournament directory.
pub mod files {
    /// One [`super::MatchRow`] per finished match, appended as each match ends.
    pub const MATCHES: &str = "matches.csv";
    /// One [`super::FaultRecord`] per fault, JSON Lines.
    pub const FAULTS: &str = "faults.jsonl";
    /// The [`super::Manifest`], JSON.
    pub const MANIFEST: &str = "manifest.json";
    /// The resolved tournament configuration, TOML.
    pub const CONFIG: &str = "tournament.toml";
    /// The lock an arena process holds on a tournament directory while it writes to it.
    pub const LOCK: &str = ".arena.lock";
    /// The Markdown report.
    pub const REPORT: &str = "report.md";
    /// The self-contained HTML report (`arena report DIR --html`).
    pub const REPORT_HTML: &str = "report.html";
    /// Replays of the matches the HTML report shows, `<match key as a file name>.jsonl`.
    pub const REPLAYS_DIR: &str = "replays";
    /// Tidy CSV tables of the report.
    pub const TABLES_DIR: &str = "tables";
    /// PNG and SVG plots of the report.
    pub const PLOTS_DIR: &str = "plots";
}

/// Which entrant of a pairing played blue.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Colour {
    /// `entrant_a` blue, `entrant_b` red.
    #[default]
    ABlue,
    /// `entrant_b` blue, `entrant_a` red.
    BBlue,
}

impl Colour {
    /// Both colours, in play order.
    pub const BOTH: [Colour; 2] = [Colour::ABlue, Colour::BBlue];

    /// `"a_blue"` or `"b_blue"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Colour::ABlue => "a_blue",
            Colour::BBlue => "b_blue",
        }
    }
}

/// The sweep label of a tournament without scenario axes.
pub const BASE_SWEEP: &str = "base";

/// One finished match: a row of `matches.csv`, in column order.
///
/// Every column is a pure function of the match key and the strategies, except the
/// [`TIMING_COLUMNS`] (wall-clock decision times), which are last.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MatchRow {
    /// The match key: `A|B|V<scale>|<sweep>|<instance>|<colour>`, unique in the file.
    pub match_id: String,
    /// First entrant of the pairing (the candidate in a gauntlet), display name.
    pub entrant_a: String,
    /// Second entrant of the pairing (the opponent), display name.
    pub entrant_b: String,
    /// Agents per team.
    pub scale: u32,
    /// Sweep point: [`BASE_SWEEP`] or `param=value;param=value` in axis order.
    pub sweep: String,
    /// The instance seed from the configuration's seed set.
    pub instance: u64,
    /// Which entrant played blue.
    pub colour: Colour,
    /// The match seed handed to the simulation (`arena match --seed` reproduces it).
    pub seed: u64,
    /// Display name of the blue entrant.
    pub blue: String,
    /// Display name of the red entrant.
    pub red: String,
    /// Who won: `blue`, `red` or `draw`.
    pub winner: Winner,
    /// Why the match ended: `elimination`, `mutual_elimination`, `step_limit` or `forfeit`.
    pub reason: EndReason,
    /// Completed steps.
    pub steps: u32,
    /// Blue agents alive at the end.
    pub blue_survivors: u32,
    /// Red agents alive at the end.
    pub red_survivors: u32,
    /// Red agents blue eliminated.
    pub blue_eliminations: u32,
    /// Blue agents red eliminated.
    pub red_eliminations: u32,
    /// Blue's episode return Re.
    pub blue_re: f64,
    /// Red's episode return Re.
    pub red_re: f64,
    /// Blue's collision events.
    pub blue_collisions: u64,
    /// Red's collision events.
    pub red_collisions: u64,
    /// Blue's faults (details in `faults.jsonl`).
    pub blue_faults: u32,
    /// Red's faults.
    pub red_faults: u32,
    /// Blue's decide calls.
    pub blue_calls: u32,
    /// Red's decide calls.
    pub red_calls: u32,
    /// The id of the tournament that played the row ([`Identity::tournament_id`]), so that rows
    /// of another tournament are refused on resume and merge. Empty in files of schema 2.
    #[serde(default)]
    pub tournament: String,
    /// Blue's mean decision time per team-step (one decide call), s. Wall clock.
    pub blue_ti_mean_s: f64,
    /// Red's mean decision time per team-step, s. Wall clock.
    pub red_ti_mean_s: f64,
    /// Blue's longest decide call, s. Wall clock.
    pub blue_ti_max_s: f64,
    /// Red's longest decide call, s. Wall clock.
    pub red_ti_max_s: f64,
}

/// The columns that measure wall-clock time and so differ between runs of the same match.
pub const TIMING_COLUMNS: [&str; 4] = [
    "blue_ti_mean_s",
    "red_ti_mean_s",
    "blue_ti_max_s",
    "red_ti_max_s",
];

/// The columns that say which tournament a row belongs to rather than how the match went.
pub const PROVENANCE_COLUMNS: [&str; 1] = ["tournament"];

/// The header line of `matches.csv` (without the newline).
pub fn match_csv_header() -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(true)
        .from_writer(Vec::new());
    // Serialising one row writes the header derived from the struct fields.
    let _ = w.serialize(MatchRow::default());
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes)
        .lines()
        .next()
        .unwrap_or_default()
        .to_owned()
}

/// The match key of a pairing, scale, sweep point, instance and colour.
pub fn match_id(
    a: &str,
    b: &str,
    scale: u32,
    sweep: &str,
    instance: u64,
    colour: Colour,
) -> String {
    format!("{a}|{b}|V{scale}|{sweep}|{instance}|{}", colour.as_str())
}

/// How a match went for one entrant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// It won.
    Win,
    /// Nobody won.
    Draw,
    /// It lost.
    Loss,
}

impl Outcome {
    /// 1 for a win, ½ for a draw, 0 for a loss.
    pub fn score(self) -> f64 {
        match self {
            Outcome::Win => 1.0,
            Outcome::Draw => 0.5,
            Outcome::Loss => 0.0,
        }
    }
}

impl MatchRow {
    /// Whether entrant A played blue.
    pub fn a_is_blue(&self) -> bool {
        self.colour == Colour::ABlue
    }

    /// The outcome for entrant A.
    pub fn outcome_a(&self) -> Outcome {
        match (self.winner, self.a_is_blue()) {
            (Winner::Blue, true) | (Winner::Red, false) => Outcome::Win,
            (Winner::Blue, false) | (Winner::Red, true) => Outcome::Loss,
            (Winner::Draw, _) => Outcome::Draw,
        }
    }

    /// The outcome for entrant B.
    pub fn outcome_b(&self) -> Outcome {
        match self.outcome_a() {
            Outcome::Win => Outcome::Loss,
            Outcome::Loss => Outcome::Win,
            Outcome::Draw => Outcome::Draw,
        }
    }

    /// Entrant A's (Re., mean decision time s, calls), from its side's columns.
    pub fn metrics_a(&self) -> TeamMetrics {
        if self.a_is_blue() {
            self.blue_metrics()
        } else {
            self.red_metrics()
        }
    }

    /// Entrant B's metrics.
    pub fn metrics_b(&self) -> TeamMetrics {
        if self.a_is_blue() {
            self.red_metrics()
        } else {
            self.blue_metrics()
        }
    }

    fn blue_metrics(&self) -> TeamMetrics {
        TeamMetrics {
            re: self.blue_re,
            ti_mean_s: self.blue_ti_mean_s,
            calls: self.blue_calls,
            faults: self.blue_faults,
        }
    }

    fn red_metrics(&self) -> TeamMetrics {
        TeamMetrics {
            re: self.red_re,
            ti_mean_s: self.red_ti_mean_s,
            calls: self.red_calls,
            faults: self.red_faults,
        }
    }
}

/// One entrant's numbers from a match row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TeamMetrics {
    /// Episode return Re.
    pub re: f64,
    /// Mean decision time per team-step, s.
    pub ti_mean_s: f64,
    /// Decide calls.
    pub calls: u32,
    /// Faults.
    pub faults: u32,
}

/// One strategy fault in a tournament: a line of `faults.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    /// The match key (as in `matches.csv`).
    pub match_id: String,
    /// `blue` or `red`.
    pub side: String,
    /// Display name of the entrant at fault.
    pub entrant: String,
    /// Its plugin name.
    pub plugin: String,
    /// Step of the faulty call.
    pub step: u32,
    /// Fault kind: `panic`, `error`, `wrong_count`, `wrong_ids`, `non_finite` or `hang`.
    pub kind: FaultKind,
    /// What happened.
    pub message: String,
}

/// One entrant as it was loaded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EntrantInfo {
    /// Display name.
    pub name: String,
    /// Plugin name (or path) from the configuration.
    pub plugin: String,
    /// The plugin's own name.
    pub plugin_name: String,
    /// The plugin's version.
    pub version: String,
    /// The library file loaded.
    pub path: String,
    /// FNV-1a hash of its configuration text.
    pub config_hash: String,
    /// SHA-256 of the library file, hex (`None` for an in-process strategy, and in manifests
    /// written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha256: Option<String>,
}

/// The machine a session ran on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// Host name.
    pub hostname: String,
    /// Operating system.
    pub os: String,
    /// CPU architecture.
    pub arch: String,
    /// Logical CPUs.
    pub cpus: usize,
}

/// One run of `arena tournament` on the directory (the first run, then each resume).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// Start, RFC 3339 UTC.
    pub started: String,
    /// End, RFC 3339 UTC; `null` while running or if it was interrupted.
    pub finished: Option<String>,
    /// Worker threads.
    pub jobs: usize,
    /// Matches it played.
    pub matches_played: usize,
    /// The machine.
    pub machine: Machine,
    /// `git rev-parse HEAD` of the working directory (or `unknown`).
    pub git_commit: String,
    /// Version of the arena binary.
    pub arena_version: String,
}

/// `manifest.json`: what a tournament is and where its results came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MATCH_CSV_SCHEMA`] of `matches.csv`.
    pub schema: u32,
    /// Tournament name.
    pub tournament: String,
    /// `round-robin` or `gauntlet`.
    pub format: String,
    /// The entrants that play, in configuration order.
    pub entrants: Vec<EntrantInfo>,
    /// Gauntlet candidates (the "methods"); empty for a round robin.
    pub candidates: Vec<String>,
    /// Entrants of the configuration left out with `--skip-missing`.
    pub skipped: Vec<String>,
    /// Scales played.
    pub scales: Vec<u32>,
    /// Names of the swept parameters, in axis order.
    pub sweep_axes: Vec<String>,
    /// Name of the seed set played.
    pub seed_set: String,
    /// Matches the schedule holds (the shard's slice in a shard directory).
    pub matches_total: usize,
    /// Every run on this directory (of every shard, in a merged directory).
    pub sessions: Vec<Session>,
    /// What fixes the tournament's results, recorded before its first row (empty in manifests
    /// written before it was recorded).
    #[serde(default)]
    pub identity: Identity,
    /// The slice of the schedule this directory plays (`None`: all of it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Entrants left out on resume with `--exclude`: their pending matches are not played.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub excluded: Vec<String>,
}

/// What fixes a tournament's results: the resolved configuration, the arena and the entrants'
/// libraries (their SHA-256 is in [`EntrantInfo::sha256`]), hashed into the tournament's id.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Identity {
    /// The tournament's id: a hash of the other fields and of every entrant's plugin version,
    /// library SHA-256 and configuration hash. Every row carries it ([`MatchRow::tournament`]);
    /// the shards of one tournament share it.
    pub tournament_id: String,
    /// SHA-256 of the resolved configuration (`tournament.toml`), hex.
    pub config_sha256: String,
    /// Version of the arena that started the tournament.
    pub arena_version: String,
}

/// One slice of a tournament's schedule: shard `index` of `count` (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 ..= count - 1`.
    pub index: u32,
    /// How many shards the schedule is cut into (≥ 1).
    pub count: u32,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_lists_every_column_with_timing_last() {
        let header = match_csv_header();
        let cols: Vec<&str> = header.split(',').collect();
        assert_eq!(cols[0], "match_id");
        assert_eq!(&cols[cols.len() - 4..], &TIMING_COLUMNS);
        assert_eq!(cols[cols.len() - 5], PROVENANCE_COLUMNS[0]);
        assert_eq!(cols.len(), 30);
    }

    /// A `matches.csv` of schema 2 (no `tournament` column) still reads, with an empty id.
    #[test]
    fn rows_of_schema_2_still_read() {
        let old_header = match_csv_header().replace(",tournament", "");
        let text = format!(
            "{old_header}\nm,a,b,3,base,1,a_blue,9,a,b,blue,elimination,10,3,0,3,0,1.5,-1.5,0,0,0,0,10,10,1e-6,1e-6,2e-6,2e-6\n"
        );
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<MatchRow> = r.deserialize().collect::<Result<_, _>>().expect("reads");
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0].steps, rows[0].tournament.as_str()), (10, ""));
        assert_eq!(rows[0].blue_ti_max_s, 2e-6);
    }

    #[test]
    fn outcomes_follow_colour() {
        let mut r = MatchRow::default();
        r.winner = Winner::Blue;
        assert_eq!(r.outcome_a(), Outcome::Win);
        r.colour = Colour::BBlue;
        assert_eq!(r.outcome_a(), Outcome::Loss);
        assert_eq!(r.outcome_b(), Outcome::Win);
        r.winner = Winner::Draw;
        assert_eq!(r.outcome_b(), Outcome::Draw);
    }

    /// The CSV cells of a row's winner and reason, and the row read back.
    fn csv_round_trip(winner: Winner, reason: EndReason) -> (String, String, MatchRow) {
        let row = MatchRow {
            winner,
            reason,
            ..MatchRow::default()
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(&row).expect("serialise");
        let text = String::from_utf8(w.into_inner().expect("csv")).expect("utf-8");
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().expect("header").clone();
        let rec = r.records().next().expect("one row").expect("record");
        let cell = |name: &str| {
            let i = header.iter().position(|h| h == name).expect(name);
            rec[i].to_owned()
        };
        let back: MatchRow = rec.deserialize(Some(&header)).expect("deserialise");
        (cell("winner"), cell("reason"), back)
    }

    /// The typed columns write exactly the strings the files held when they were strings.
    #[test]
    fn outcome_columns_are_the_old_strings() {
        let winners = [
            (Winner::Blue, "blue"),
            (Winner::Red, "red"),
            (Winner::Draw, "draw"),
        ];
        let reasons = [
            (EndReason::Elimination, "elimination"),
            (EndReason::MutualElimination, "mutual_elimination"),
            (EndReason::StepLimit, "step_limit"),
            (EndReason::Forfeit, "forfeit"),
        ];
        for (w, name) in winners {
            let (cell, _, back) = csv_round_trip(w, EndReason::Forfeit);
            assert_eq!((cell.as_str(), back.winner), (name, w));
            assert_eq!(w.as_str(), name);
        }
        for (e, name) in reasons {
            let (_, cell, back) = csv_round_trip(Winner::Draw, e);
            assert_eq!((cell.as_str(), back.reason), (name, e));
            assert_eq!(e.as_str(), name);
        }
    }

    #[test]
    fn fault_kinds_are_the_old_strings() {
        let names = [
            "panic",
            "error",
            "wrong_count",
            "wrong_ids",
            "non_finite",
            "hang",
            "crash",
        ];
        for (kind, name) in FaultKind::ALL.into_iter().zip(names) {
            let rec = FaultRecord {
                match_id: "m".into(),
                side: "blue".into(),
                entrant: "e".into(),
                plugin: "p".into(),
                step: 0,
                kind,
                message: String::new(),
            };
            let line = serde_json::to_string(&rec).expect("json");
            assert!(line.contains(&format!("\"kind\":\"{name}\"")), "{line}");
            assert_eq!(kind.as_str(), name);
            let back: FaultRecord = serde_json::from_str(&line).expect("read back");
            assert_eq!(back.kind, kind);
        }
        let unknown = r#"{"match_id":"m","side":"red","entrant":"e","plugin":"p","step":1,"kind":"meltdown","message":""}"#;
        assert!(serde_json::from_str::<FaultRecord>(unknown).is_err());
    }
}
