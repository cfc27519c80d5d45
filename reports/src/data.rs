//! Loading a tournament directory: the manifest, the match rows and the fault records.

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

use arena_results::{Colour, FaultRecord, Manifest, MatchRow, files};

/// A tournament directory that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// A file could not be read.
    #[error(
        "cannot read {path}: {source}\n  hint: is this a directory written by `arena tournament`?"
    )]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file's contents are not what the arena writes.
    #[error("invalid {path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Everything a report is made from.
#[derive(Clone, Debug)]
pub struct Tournament {
    /// The manifest.
    pub manifest: Manifest,
    /// The finished matches, sorted by match key.
    pub rows: Vec<MatchRow>,
    /// The fault records, sorted by match key.
    pub faults: Vec<FaultRecord>,
    /// Lines of `matches.csv` that could not be read (a torn last line after a kill).
    pub skipped_lines: usize,
}

fn read(path: &Path) -> Result<String, DataError> {
    std::fs::read_to_string(path).map_err(|source| DataError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Reads the match rows of a CSV text, skipping (and counting) rows that do not parse.
pub fn parse_rows(text: &str) -> (Vec<MatchRow>, usize) {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows = Vec::new();
    let mut bad = 0;
    for r in reader.deserialize::<MatchRow>() {
        match r {
            Ok(row) => rows.push(row),
            Err(_) => bad += 1,
        }
    }
    (rows, bad)
}

/// Loads a tournament directory.
pub fn load(dir: &Path) -> Result<Tournament, DataError> {
    let manifest_path = dir.join(files::MANIFEST);
    let manifest: Manifest =
        serde_json::from_str(&read(&manifest_path)?).map_err(|e| DataError::Invalid {
            path: manifest_path.clone(),
            message: e.to_string(),
        })?;
    let matches_path = dir.join(files::MATCHES);
    let text = read(&matches_path)?;
    let (mut rows, skipped_lines) = parse_rows(&text);
    rows.sort_by(|a, b| a.match_id.cmp(&b.match_id));
    rows.dedup_by(|a, b| a.match_id == b.match_id);
    let faults_path = dir.join(files::FAULTS);
    let mut faults: Vec<FaultRecord> = match std::fs::read_to_string(&faults_path) {
        Ok(t) => t
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect(),
        Err(_) => Vec::new(),
    };
    faults.sort_by(|a, b| (&a.match_id, &a.side).cmp(&(&b.match_id, &b.side)));
    Ok(Tournament {
        manifest,
        rows,
        faults,
        skipped_lines,
    })
}

/// One instance played in both colours: A's pair score and the two rows.
#[derive(Clone, Debug)]
pub struct Pair<'a> {
    /// A's score: the mean of its two match scores.
    pub score_a: f64,
    /// The row with A blue.
    pub a_blue: &'a MatchRow,
    /// The row with B blue.
    pub b_blue: &'a MatchRow,
}

/// Groups rows into colour-swapped pairs (same pairing, scale, sweep point and instance);
/// instances with only one colour finished are left out. Mirror matches are left out too.
pub fn pairs(rows: &[MatchRow]) -> Vec<Pair<'_>> {
    type Key<'a> = (&'a str, &'a str, u32, &'a str, u64);
    let mut by: BTreeMap<Key<'_>, [Option<&MatchRow>; 2]> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.entrant_a != r.entrant_b) {
        let slot = by
            .entry((&r.entrant_a, &r.entrant_b, r.scale, &r.sweep, r.instance))
            .or_default();
        slot[usize::from(r.colour == Colour::BBlue)] = Some(r);
    }
    by.into_values()
        .filter_map(|[a, b]| {
            let (a, b) = (a?, b?);
            Some(Pair {
                score_a: (a.outcome_a().score() + b.outcome_a().score()) / 2.0,
                a_blue: a,
                b_blue: b,
            })
        })
        .collect()
}

/// A sweep label split into `(parameter, value)` pairs (empty for the base point).
pub fn sweep_values(label: &str) -> Vec<(String, String)> {
    if label == arena_results::BASE_SWEEP {
        return Vec::new();
    }
    label
        .split(';')
        .filter_map(|kv| {
            let (k, v) = kv.split_once('=')?;
            Some((k.to_owned(), v.to_owned()))
        })
        .collect()
}

/// Orders sweep labels by their values, numerically where they are numbers.
pub fn sweep_order(a: &str, b: &str) -> std::cmp::Ordering {
    let (va, vb) = (sweep_values(a), sweep_values(b));
    for ((_, x), (_, y)) in va.iter().zip(&vb) {
        let o = match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(x), Ok(y)) => x.total_cmp(&y),
            _ => x.cmp(y),
        };
        if o.is_ne() {
            return o;
        }
    }
    a.cmp(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_results::Winner;

    fn row(instance: u64, colour: Colour, winner: Winner) -> MatchRow {
        MatchRow {
            match_id: arena_results::match_id("a", "b", 3, "base", instance, colour),
            entrant_a: "a".into(),
            entrant_b: "b".into(),
            scale: 3,
            sweep: "base".into(),
            instance,
            colour,
            winner,
            ..MatchRow::default()
        }
    }

    #[test]
    fn pairs_join_both_colours_of_an_instance() {
        let rows = vec![
            // Instance 1: A wins as blue, draws as red → 0.75.
            row(1, Colour::ABlue, Winner::Blue),
            row(1, Colour::BBlue, Winner::Draw),
            // Instance 2: blue wins both times, i.e. one win each → 0.5.
            row(2, Colour::BBlue, Winner::Blue),
            row(2, Colour::ABlue, Winner::Blue),
            // Instance 3: only one colour finished → left out.
            row(3, Colour::ABlue, Winner::Red),
        ];
        let p = pairs(&rows);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].score_a, 0.75);
        assert_eq!(p[1].score_a, 0.5);
        assert_eq!(p[1].a_blue.colour, Colour::ABlue);
        assert_eq!(p[1].b_blue.colour, Colour::BBlue);
    }

    #[test]
    fn sweep_labels_sort_by_value() {
        let mut v = vec!["x=0.2;y=a", "x=0.05;y=b", "x=0.05;y=a", "x=0.1;y=a"];
        v.sort_by(|a, b| sweep_order(a, b));
        assert_eq!(v, ["x=0.05;y=a", "x=0.05;y=b", "x=0.1;y=a", "x=0.2;y=a"]);
        assert_eq!(sweep_values("base"), Vec::<(String, String)>::new());
    }
}
