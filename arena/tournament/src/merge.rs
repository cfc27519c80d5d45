//! `arena merge`: joining the directories of a tournament's shards (`--shard K/N`) into one
//! tournament directory that `arena report` reads and `arena tournament --resume` completes.
//!
//! Shards are refused unless they are of one tournament: the same resolved configuration, the
//! same libraries (SHA-256) and the same arena version ([`crate::identity`]). A match recorded
//! in two shards is refused as an overlap, rows of another tournament are refused, and a shard
//! still being written (its lock held) is refused. Matches no shard recorded are reported; the
//! merged directory is written anyway, and `--resume` plays them.

use std::{
    collections::{BTreeMap, BTreeSet},
    path::{Path, PathBuf},
};

use arena_results::{FaultRecord, Manifest, MatchRow, files, match_csv_header};

use crate::{
    config, identity, manifest, schedule,
    store::{self, DirLock, StoreError},
};

/// Why shards cannot be merged. Each message names the directories and what differs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No shard directories were given.
    #[error("nothing to merge: name the shard directories")]
    NoShards,
    /// A directory cannot be read as a tournament directory.
    #[error("{}: not a tournament directory", dir.display())]
    NotATournament {
        /// The directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: StoreError,
    },
    /// Its configuration cannot be used.
    #[error("{}: its tournament.toml cannot be used", dir.display())]
    Config {
        /// The directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: config::ConfigError,
    },
    /// A directory's `tournament.toml` is not the one its manifest recorded.
    #[error(
        "{}: tournament.toml was edited after the run started (its SHA-256 is not the manifest's)\n  hint: restore it, or play that shard again",
        dir.display()
    )]
    Edited {
        /// The directory.
        dir: PathBuf,
    },
    /// Two directories are not shards of one tournament.
    #[error(
        "{} and {} are not shards of one tournament:\n{}\n  hint: every shard must be played with the same configuration, plugin libraries and arena",
        first.display(),
        other.display(),
        identity::describe(differences)
    )]
    Different {
        /// The first directory.
        first: PathBuf,
        /// The one that differs from it.
        other: PathBuf,
        /// What differs.
        differences: Vec<identity::Difference>,
    },
    /// The same match is recorded in two directories.
    #[error(
        "{count} match(es) are in more than one shard, e.g. `{id}` in {} and {}\n  hint: the shards overlap (cut with different --shard counts, or one directory given twice); merge each match's directory once",
        first.display(),
        second.display()
    )]
    Overlap {
        /// One such match.
        id: String,
        /// How many.
        count: usize,
        /// Where it was first seen.
        first: PathBuf,
        /// Where it was seen again.
        second: PathBuf,
    },
    /// A directory is named twice.
    #[error("{} is named twice\n  hint: name each shard directory once", dir.display())]
    Twice {
        /// The directory.
        dir: PathBuf,
    },
    /// The output directory already holds results, or cannot be written.
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// What a merge did.
#[derive(Clone, Debug)]
pub struct MergeSummary {
    /// The merged directory.
    pub out: PathBuf,
    /// Shard directories merged.
    pub shards: usize,
    /// Rows written.
    pub rows: usize,
    /// Matches of the whole tournament.
    pub matches_total: usize,
    /// Matches no shard recorded, in schedule order (`--resume` plays them).
    pub missing: Vec<String>,
    /// The tournament's id.
    pub tournament_id: String,
}

/// One shard directory, read and checked.
struct Part {
    dir: PathBuf,
    manifest: Manifest,
    config: String,
    rows: Vec<MatchRow>,
    faults: Vec<FaultRecord>,
    _lock: DirLock,
}

/// The committed rows of a directory (up to the last newline, each match once) and the fault
/// records of those matches.
fn committed(dir: &Path) -> Result<(Vec<MatchRow>, Vec<FaultRecord>), StoreError> {
    let path = dir.join(files::MATCHES);
    let bytes = std::fs::read(&path).map_err(|source| StoreError::Io {
        path: path.clone(),
        source,
    })?;
    let keep = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    let text = String::from_utf8_lossy(&bytes[..keep]).into_owned();
    if let Some(h) = text.lines().next()
        && h != match_csv_header()
    {
        return Err(StoreError::Schema {
            path,
            expected: arena_results::MATCH_CSV_SCHEMA,
        });
    }
    let (all, _) = reports::data::parse_rows(&text);
    let mut seen = BTreeSet::new();
    let rows: Vec<MatchRow> = all
        .into_iter()
        .filter(|r| seen.insert(r.match_id.clone()))
        .collect();
    let faults = std::fs::read_to_string(dir.join(files::FAULTS)).unwrap_or_default();
    let mut kept: Vec<FaultRecord> = Vec::new();
    for line in faults.lines() {
        if let Ok(f) = serde_json::from_str::<FaultRecord>(line)
            && seen.contains(&f.match_id)
            && !kept.contains(&f)
        {
            kept.push(f);
        }
    }
    Ok((rows, kept))
}

fn read_part(dir: &Path) -> Result<Part, MergeError> {
    let not = |source| MergeError::NotATournament {
        dir: dir.to_owned(),
        source,
    };
    if !dir.is_dir() {
        return Err(not(StoreError::Io {
            path: dir.to_owned(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such directory"),
        }));
    }
    let lock = DirLock::acquire(dir).map_err(not)?;
    let manifest = manifest::read(dir).map_err(not)?;
    let config_path = dir.join(files::CONFIG);
    let config = std::fs::read_to_string(&config_path).map_err(|source| {
        not(StoreError::Io {
            path: config_path,
            source,
        })
    })?;
    if identity::sha256_hex(config.as_bytes()) != manifest.identity.config_sha256 {
        return Err(if manifest.identity.tournament_id.is_empty() {
            MergeError::Different {
                first: dir.to_owned(),
                other: dir.to_owned(),
                differences: vec![identity::Difference::NoIdentity],
            }
        } else {
            MergeError::Edited {
                dir: dir.to_owned(),
            }
        });
    }
    let (rows, faults) = committed(dir).map_err(not)?;
    Ok(Part {
        dir: dir.to_owned(),
        manifest,
        config,
        rows,
        faults,
        _lock: lock,
    })
}

/// Merges the shard directories `dirs` into `out` (created; it must not hold results). See
/// the module documentation for what is refused.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<MergeSummary, MergeError> {
    let mut seen = BTreeSet::new();
    for d in dirs {
        if !seen.insert(std::fs::canonicalize(d).unwrap_or_else(|_| d.clone())) {
            return Err(MergeError::Twice { dir: d.clone() });
        }
    }
    let parts = dirs
        .iter()
        .map(|d| read_part(d))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = parts.first() else {
        return Err(MergeError::NoShards);
    };
    let fm = &first.manifest;
    for p in &parts[1..] {
        let m = &p.manifest;
        let mut differences = identity::compare(
            (&fm.identity, &fm.entrants),
            (&m.identity, &m.entrants),
            &[],
        );
        if differences.is_empty() && m.identity.tournament_id != fm.identity.tournament_id {
            differences.push(identity::Difference::NoIdentity);
        }
        if !differences.is_empty() {
            return Err(MergeError::Different {
                first: first.dir.clone(),
                other: p.dir.clone(),
                differences,
            });
        }
    }
    let id = fm.identity.tournament_id.clone();
    let t = config::parse(&first.config, &fm.tournament).map_err(|source| MergeError::Config {
        dir: first.dir.clone(),
        source,
    })?;
    let all = schedule::schedule(&t);
    let ids: BTreeSet<&str> = all.iter().map(|m| m.id.as_str()).collect();

    // Every row belongs to the tournament, and to one shard only.
    let mut by_id: BTreeMap<&str, (&MatchRow, &Part)> = BTreeMap::new();
    let mut overlap: Option<(String, PathBuf, PathBuf)> = None;
    let mut overlaps = 0usize;
    for p in &parts {
        store::check_rows(&p.dir.join(files::MATCHES), &p.rows, &id, &ids)?;
        for r in &p.rows {
            if let Some((_, q)) = by_id.get(r.match_id.as_str()) {
                overlaps += 1;
                if overlap.is_none() {
                    overlap = Some((r.match_id.clone(), q.dir.clone(), p.dir.clone()));
                }
            } else {
                by_id.insert(&r.match_id, (r, p));
            }
        }
    }
    if let Some((id, first, second)) = overlap {
        return Err(MergeError::Overlap {
            id,
            count: overlaps,
            first,
            second,
        });
    }

    std::fs::create_dir_all(out).map_err(|source| StoreError::Io {
        path: out.to_owned(),
        source,
    })?;
    let _lock = DirLock::acquire(out)?;
    if store::holds_rows(out) {
        return Err(StoreError::Exists {
            path: out.join(files::MATCHES),
            dir: out.display().to_string(),
        }
        .into());
    }
    let mut merged = fm.clone();
    merged.shard = None;
    merged.matches_total = all.len();
    merged.sessions = parts
        .iter()
        .flat_map(|p| p.manifest.sessions.iter().cloned())
        .collect();
    merged.excluded = parts
        .iter()
        .flat_map(|p| p.manifest.excluded.iter().cloned())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    manifest::write(out, &merged)?;
    store::replace(&out.join(files::CONFIG), first.config.as_bytes())?;
    // Rows and faults in schedule order.
    let mut csv = format!("{}\n", match_csv_header()).into_bytes();
    let mut faults = String::new();
    let mut missing = Vec::new();
    let mut rows = 0;
    for m in &all {
        match by_id.get(m.id.as_str()) {
            Some((r, p)) => {
                csv.extend(store::csv_line(r));
                rows += 1;
                for f in p.faults.iter().filter(|f| f.match_id == m.id) {
                    // A struct of strings and numbers always serialises.
                    faults.push_str(&serde_json::to_string(f).unwrap_or_default());
                    faults.push('\n');
                }
            }
            None => missing.push(m.id.clone()),
        }
    }
    store::replace(&out.join(files::FAULTS), faults.as_bytes())?;
    store::replace(&out.join(files::MATCHES), &csv)?;
    Ok(MergeSummary {
        out: out.to_owned(),
        shards: parts.len(),
        rows,
        matches_total: all.len(),
        missing,
        tournament_id: id,
    })
}
