//! `manifest.json`: the tournament's identity (the SHA-256 of its configuration and libraries,
//! see [`crate::identity`]), the arena and plugin versions, the git commit, the machine and the
//! start and end of every session (the first run and each resume) of a tournament directory.

use std::{path::Path, process::Command};

use arena_results::{EntrantInfo, Identity, Machine, Manifest, Session, Shard, files};

use arena_host::game::{Entrant, config_hash};

use crate::{
    Tournament,
    store::{StoreError, replace},
};

/// The current UTC time, RFC 3339 with seconds.
pub fn now() -> String {
    chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true)
}

/// `git rev-parse HEAD` of the working directory, or `unknown`.
pub fn git_commit() -> String {
    Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// This machine.
pub fn machine() -> Machine {
    let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .map(|s| s.trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned());
    Machine {
        hostname,
        os: std::env::consts::OS.to_owned(),
        arch: std::env::consts::ARCH.to_owned(),
        cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// A new session record (not finished).
pub fn session(jobs: usize) -> Session {
    Session {
        started: now(),
        finished: None,
        jobs,
        matches_played: 0,
        machine: machine(),
        git_commit: git_commit(),
        arena_version: crate::identity::ARENA_VERSION.to_owned(),
    }
}

/// The entrant records of loaded entrants, with each library's SHA-256 (a library that can no
/// longer be read gets none, and so never matches a recorded one).
pub fn entrant_infos(t: &Tournament, entrants: &[Entrant]) -> Vec<EntrantInfo> {
    // Entrants often share a library (two configurations of one plugin): hash each file once.
    let mut hashes: std::collections::HashMap<&std::path::Path, Option<String>> =
        std::collections::HashMap::new();
    t.config
        .entrants
        .iter()
        .zip(entrants)
        .map(|(c, e)| {
            let info = e.source.info();
            EntrantInfo {
                name: c.name.clone(),
                plugin: c.plugin.clone(),
                plugin_name: info.name.to_string(),
                version: info.version.to_string(),
                path: e
                    .source
                    .path()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "(in-process)".to_owned()),
                config_hash: config_hash(&e.config),
                sha256: e.source.path().and_then(|p| {
                    hashes
                        .entry(p)
                        .or_insert_with(|| crate::identity::sha256_file(p).ok())
                        .clone()
                }),
            }
        })
        .collect()
}

/// The manifest of a new tournament (or of one shard of it).
pub fn new_manifest(
    t: &Tournament,
    entrants: Vec<EntrantInfo>,
    identity: Identity,
    shard: Option<Shard>,
    skipped: Vec<String>,
    matches_total: usize,
) -> Manifest {
    Manifest {
        schema: reports::MATCH_CSV_SCHEMA,
        tournament: t.name.clone(),
        format: t.config.format.as_str().to_owned(),
        entrants,
        candidates: t.config.candidates.clone(),
        skipped,
        scales: t.config.scales.clone(),
        sweep_axes: t.sweep_axes(),
        seed_set: t.config.play.clone(),
        matches_total,
        sessions: Vec::new(),
        identity,
        shard,
        excluded: Vec::new(),
    }
}

/// Reads `manifest.json` of a directory.
pub fn read(dir: &Path) -> Result<Manifest, StoreError> {
    let path = dir.join(files::MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|source| StoreError::Io {
        path: path.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| StoreError::Io {
        path,
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })
}

/// Writes `manifest.json` atomically.
pub fn write(dir: &Path, m: &Manifest) -> Result<(), StoreError> {
    let text = serde_json::to_string_pretty(m).unwrap_or_default();
    replace(&dir.join(files::MANIFEST), format!("{text}\n").as_bytes())
}
