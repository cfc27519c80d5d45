//! The append-only result files of a tournament directory: `matches.csv` (one
//! [`MatchRow`] per finished match) and `faults.jsonl` (one [`FaultRecord`] per fault).
//!
//! Each match is written as soon as it finishes: its fault records first, then its CSV row, each
//! with one `write` call on an unbuffered file, so the data is in the kernel once `append`
//! returns and survives the process being killed; the files are also synced to disk at most
//! every [`SYNC_INTERVAL`]. The CSV row is the commit point: on resume, a torn last line (no
//! newline) is cut off, unreadable or repeated rows are dropped, and fault records of matches
//! without a row are discarded, so those matches are simply played again.

use std::{
    collections::BTreeSet,
    fs::{File, OpenOptions},
    io::Write,
    path::{Path, PathBuf},
    time::{Duration, Instant},
};

use arena_results::{FaultRecord, MatchRow, files, match_csv_header};

/// How often appended data is synced to disk (power-loss safety).
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// A result file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StoreError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A new tournament would overwrite results.
    #[error(
        "{path} already holds tournament results\n  hint: finish it with `arena tournament --resume {dir}`, or choose another `--out` directory"
    )]
    Exists {
        /// The file.
        path: PathBuf,
        /// Its directory.
        dir: String,
    },
    /// Another arena process is writing to the directory.
    #[error(
        "{dir} is in use by another arena process (it holds the lock {lock})\n  hint: wait for that run to end; two runs must never write one directory"
    )]
    Locked {
        /// The directory.
        dir: String,
        /// Its lock file.
        lock: PathBuf,
    },
    /// Rows of another tournament, or of matches this directory does not play, are in the file.
    #[error(
        "{path} holds {count} row(s) that do not belong to this tournament (id {expected}), e.g. `{example}`\n  hint: they came from another tournament or another shard; remove them, or start a new tournament in another directory"
    )]
    Foreign {
        /// The file.
        path: PathBuf,
        /// This tournament's id.
        expected: String,
        /// How many rows are foreign.
        count: usize,
        /// The first one: its match id and tournament id.
        example: String,
    },
    /// The CSV header is not this arena's schema.
    #[error(
        "{path} has a different column layout (schema {expected} expected)\n  hint: it was written by another arena version; start a new tournament in another directory"
    )]
    Schema {
        /// The file.
        path: PathBuf,
        /// The expected schema version.
        expected: u32,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_owned(),
        source,
    }
}

/// An exclusive lock on a tournament directory, held while a process writes to it (released
/// when dropped, or when the process dies). The lock is `flock(2)` on [`files::LOCK`], so it
/// holds between processes of one machine and on file systems that support it across machines.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

impl DirLock {
    /// Locks `dir` (which must exist), or fails with [`StoreError::Locked`] at once when
    /// another process holds it.
    pub fn acquire(dir: &Path) -> Result<DirLock, StoreError> {
        let lock = dir.join(files::LOCK);
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock)
            .map_err(io(&lock))?;
        match file.try_lock() {
            Ok(()) => Ok(DirLock { _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(StoreError::Locked {
                dir: dir.display().to_string(),
                lock,
            }),
            Err(std::fs::TryLockError::Error(e)) => Err(io(&lock)(e)),
        }
    }
}

/// Whether `dir` holds at least one committed row (a complete line after the header of its
/// `matches.csv`). A directory killed before its first row holds none and may be restarted.
pub fn holds_rows(dir: &Path) -> bool {
    std::fs::read(dir.join(files::MATCHES)).is_ok_and(|b| {
        b.iter()
            .position(|c| *c == b'\n')
            .is_some_and(|i| b[i + 1..].contains(&b'\n'))
    })
}

/// The open result files.
#[derive(Debug)]
pub struct Store {
    matches_path: PathBuf,
    faults_path: PathBuf,
    matches: File,
    faults: File,
    last_sync: Instant,
}

/// One row as a CSV line (with newline).
pub fn csv_line(row: &MatchRow) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    // Serialising plain fields into memory cannot fail.
    let _ = w.serialize(row);
    w.into_inner().unwrap_or_default()
}

fn append_file(path: &Path) -> Result<File, StoreError> {
    OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(io(path))
}

/// What [`Store::resume`] found and repaired.
#[derive(Clone, Debug, Default)]
pub struct Recovered {
    /// The finished matches, in file order.
    pub rows: Vec<MatchRow>,
    /// Bytes of a torn last line that were cut off.
    pub torn_bytes: usize,
    /// Unreadable or repeated rows dropped.
    pub dropped_rows: usize,
    /// Fault records dropped (torn, or of a match without a row).
    pub dropped_faults: usize,
}

impl Store {
    /// Starts the result files of a new tournament in `dir` (created if needed); a
    /// `matches.csv` without rows (a run killed before its first) is started again.
    pub fn create(dir: &Path) -> Result<Store, StoreError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let matches_path = dir.join(files::MATCHES);
        if holds_rows(dir) {
            return Err(StoreError::Exists {
                path: matches_path,
                dir: dir.display().to_string(),
            });
        }
        let faults_path = dir.join(files::FAULTS);
        std::fs::write(&matches_path, format!("{}\n", match_csv_header()))
            .map_err(io(&matches_path))?;
        std::fs::write(&faults_path, "").map_err(io(&faults_path))?;
        Ok(Store {
            matches: append_file(&matches_path)?,
            faults: append_file(&faults_path)?,
            matches_path,
            faults_path,
            last_sync: Instant::now(),
        })
    }

    /// Reopens the result files of `dir` after an interruption, repairing them. Every row must
    /// carry `tournament_id` and be one of `scope` (the match ids the directory plays), or the
    /// resume is refused ([`StoreError::Foreign`]). A missing `matches.csv` (a run killed
    /// before it wrote one) is started empty.
    pub fn resume(
        dir: &Path,
        tournament_id: &str,
        scope: &BTreeSet<&str>,
    ) -> Result<(Store, Recovered), StoreError> {
        let matches_path = dir.join(files::MATCHES);
        let faults_path = dir.join(files::FAULTS);
        let bytes = match std::fs::read(&matches_path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(io(&matches_path)(e)),
        };
        let header = match_csv_header();
        let mut rec = Recovered::default();
        let keep = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
        rec.torn_bytes = bytes.len() - keep;
        let text = String::from_utf8_lossy(&bytes[..keep]).into_owned();
        let mut lines = text.lines();
        match lines.next() {
            Some(h) if h == header => {}
            None => {}
            Some(_) => {
                return Err(StoreError::Schema {
                    path: matches_path,
                    expected: reports::MATCH_CSV_SCHEMA,
                });
            }
        }
        let (rows, bad) = reports::data::parse_rows(&text);
        check_rows(&matches_path, &rows, tournament_id, scope)?;
        let mut seen = BTreeSet::new();
        for r in rows {
            if seen.insert(r.match_id.clone()) {
                rec.rows.push(r);
            } else {
                rec.dropped_rows += 1;
            }
        }
        rec.dropped_rows += bad;
        if rec.torn_bytes > 0 || rec.dropped_rows > 0 || keep == 0 {
            let mut out = format!("{header}\n").into_bytes();
            for r in &rec.rows {
                out.extend(csv_line(r));
            }
            replace(&matches_path, &out)?;
        }
        // Faults: keep readable records of committed matches, once each.
        let ftext = match std::fs::read_to_string(&faults_path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(io(&faults_path)(e)),
        };
        let mut kept: Vec<String> = Vec::new();
        let complete = ftext.rfind('\n').map_or("", |i| &ftext[..=i]);
        rec.dropped_faults += usize::from(complete.len() < ftext.len());
        for line in complete.lines() {
            match serde_json::from_str::<FaultRecord>(line) {
                Ok(f) if seen.contains(&f.match_id) && !kept.iter().any(|k| k == line) => {
                    kept.push(line.to_owned());
                }
                _ => rec.dropped_faults += 1,
            }
        }
        if rec.dropped_faults > 0 {
            let mut out = kept.join("\n");
            if !out.is_empty() {
                out.push('\n');
            }
            replace(&faults_path, out.as_bytes())?;
        }
        Ok((
            Store {
                matches: append_file(&matches_path)?,
                faults: append_file(&faults_path)?,
                matches_path,
                faults_path,
                last_sync: Instant::now(),
            },
            rec,
        ))
    }

    /// Appends one finished match: its faults, then its row.
    pub fn append(&mut self, row: &MatchRow, faults: &[FaultRecord]) -> Result<(), StoreError> {
        if !faults.is_empty() {
            let mut buf = Vec::new();
            for f in faults {
                // A struct of strings and numbers always serialises.
                let _ = serde_json::to_writer(&mut buf, f);
                buf.push(b'\n');
            }
            self.faults.write_all(&buf).map_err(io(&self.faults_path))?;
        }
        self.matches
            .write_all(&csv_line(row))
            .map_err(io(&self.matches_path))?;
        if self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.sync()?;
        }
        Ok(())
    }

    /// Syncs both files to disk.
    pub fn sync(&mut self) -> Result<(), StoreError> {
        self.faults.sync_data().map_err(io(&self.faults_path))?;
        self.matches.sync_data().map_err(io(&self.matches_path))?;
        self.last_sync = Instant::now();
        Ok(())
    }
}

/// Refuses rows that carry another tournament's id or a match id outside `scope`.
pub fn check_rows(
    path: &Path,
    rows: &[MatchRow],
    tournament_id: &str,
    scope: &BTreeSet<&str>,
) -> Result<(), StoreError> {
    let foreign: Vec<&MatchRow> = rows
        .iter()
        .filter(|r| r.tournament != tournament_id || !scope.contains(r.match_id.as_str()))
        .collect();
    match foreign.first() {
        None => Ok(()),
        Some(r) => Err(StoreError::Foreign {
            path: path.to_owned(),
            expected: tournament_id.to_owned(),
            count: foreign.len(),
            example: format!(
                "{}` of tournament `{}",
                r.match_id,
                if r.tournament.is_empty() {
                    "(none)"
                } else {
                    &r.tournament
                }
            ),
        }),
    }
}

/// Replaces a file's contents atomically (write a sibling, then rename).
pub fn replace(path: &Path, contents: &[u8]) -> Result<(), StoreError> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(contents).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_results::Colour;

    fn row(id: &str) -> MatchRow {
        let (rows, _) = reports::data::parse_rows(&format!(
            "{}\n{id},a,b,3,base,1,a_blue,9,a,b,blue,elimination,10,3,0,3,0,1.5,-1.5,0,0,0,0,10,10,T1,1e-6,1e-6,2e-6,2e-6\n",
            match_csv_header()
        ));
        rows.into_iter().next().expect("a row")
    }

    fn fault(id: &str) -> FaultRecord {
        FaultRecord {
            match_id: id.into(),
            side: "red".into(),
            entrant: "b".into(),
            plugin: "b".into(),
            step: 0,
            kind: arena_results::FaultKind::Error,
            message: "boom".into(),
        }
    }

    #[test]
    fn torn_lines_and_orphan_faults_are_repaired() {
        let dir = tempfile::tempdir().expect("tempdir");
        {
            let mut s = Store::create(dir.path()).expect("create");
            s.append(&row("m1"), &[fault("m1")]).expect("append");
            s.append(&row("m2"), &[]).expect("append");
        }
        assert!(matches!(
            Store::create(dir.path()),
            Err(StoreError::Exists { .. })
        ));
        // Simulate a kill in the middle of writing m3: its fault is written, its row is torn.
        let mpath = dir.path().join(files::MATCHES);
        let mut m = OpenOptions::new().append(true).open(&mpath).expect("open");
        let line = csv_line(&row("m3"));
        m.write_all(&line[..line.len() / 2]).expect("torn write");
        let fpath = dir.path().join(files::FAULTS);
        let mut f = OpenOptions::new().append(true).open(&fpath).expect("open");
        writeln!(f, "{}", serde_json::to_string(&fault("m3")).expect("json")).expect("w");
        write!(f, "{{\"match_id\":\"m4").expect("torn fault");
        drop((m, f));

        let scope: BTreeSet<&str> = ["m1", "m2", "m3"].into();
        assert!(matches!(
            Store::resume(dir.path(), "T2", &scope),
            Err(StoreError::Foreign { count: 2, .. })
        ));
        let narrow: BTreeSet<&str> = ["m1"].into();
        assert!(matches!(
            Store::resume(dir.path(), "T1", &narrow),
            Err(StoreError::Foreign { count: 1, .. })
        ));
        let (mut s, rec) = Store::resume(dir.path(), "T1", &scope).expect("resume");
        assert_eq!(rec.rows.len(), 2);
        assert_eq!(rec.rows[1].match_id, "m2");
        assert_eq!(rec.torn_bytes, line.len() / 2);
        assert_eq!(rec.dropped_faults, 2, "the orphan and the torn record");
        s.append(&row("m3"), &[fault("m3")])
            .expect("append after resume");
        drop(s);
        let text = std::fs::read_to_string(&mpath).expect("read");
        let (rows, bad) = reports::data::parse_rows(&text);
        assert_eq!(bad, 0);
        let ids: Vec<&str> = rows.iter().map(|r| r.match_id.as_str()).collect();
        assert_eq!(ids, ["m1", "m2", "m3"]);
        assert_eq!(rows[0].colour, Colour::ABlue);
        let faults = std::fs::read_to_string(&fpath).expect("read");
        assert_eq!(faults.lines().count(), 2, "{faults}");
        assert!(faults.ends_with('\n'));
    }

    #[test]
    fn a_locked_directory_is_refused_and_a_rowless_one_restarts() {
        let dir = tempfile::tempdir().expect("tempdir");
        let held = DirLock::acquire(dir.path()).expect("lock");
        let e = DirLock::acquire(dir.path()).expect_err("held");
        assert!(
            e.to_string().contains("in use by another arena process"),
            "{e}"
        );
        drop(held);
        DirLock::acquire(dir.path()).expect("free again");

        // A header and a torn first row: nothing committed, so a new start may overwrite it.
        let line = csv_line(&row("m1"));
        let mut text = format!("{}\n", match_csv_header()).into_bytes();
        text.extend(&line[..10]);
        std::fs::write(dir.path().join(files::MATCHES), &text).expect("write");
        assert!(!holds_rows(dir.path()));
        let mut s = Store::create(dir.path()).expect("restart");
        s.append(&row("m1"), &[]).expect("append");
        assert!(holds_rows(dir.path()));
        assert!(matches!(
            Store::create(dir.path()),
            Err(StoreError::Exists { .. })
        ));
    }
}
