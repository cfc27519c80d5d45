//! What fixes a tournament's results, and the checks that keep results of different
//! tournaments apart: the SHA-256 of the resolved configuration and of every entrant's library,
//! the arena's version, and the tournament id hashed from them ([`Identity`]).
//!
//! The identity is written into `manifest.json` before the first row, every row carries the id,
//! `--resume` refuses a directory whose configuration, libraries or arena changed
//! ([`compare`]), and `arena merge` refuses shards whose identities differ.

use std::{fmt, io::Read, path::Path};

use arena_results::{EntrantInfo, Identity};
use sha2::{Digest, Sha256};

/// The version of this arena (every crate of the workspace shares it).
pub const ARENA_VERSION: &str = env!("CARGO_PKG_VERSION");

/// SHA-256 of bytes, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

/// SHA-256 of a file's contents, lower-case hex, read in blocks.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(format!("{:x}", h.finalize()))
}

/// The identity of a tournament whose resolved configuration is `config_text` and whose
/// entrants are `entrants` (in configuration order), played by this arena.
pub fn of(config_text: &str, entrants: &[EntrantInfo]) -> Identity {
    let config_sha256 = sha256_hex(config_text.as_bytes());
    let mut h = Sha256::new();
    h.update(format!("arena {ARENA_VERSION}\nconfig {config_sha256}\n"));
    for e in entrants {
        h.update(format!(
            "entrant {} {} {} {} {}\n",
            e.name,
            e.plugin_name,
            e.version,
            e.config_hash,
            e.sha256.as_deref().unwrap_or("in-process")
        ));
    }
    let full = format!("{:x}", h.finalize());
    Identity {
        tournament_id: full[..16].to_owned(),
        config_sha256,
        arena_version: ARENA_VERSION.to_owned(),
    }
}

/// One thing that differs between two records of a tournament.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Difference {
    /// The record predates identities (an older arena wrote it).
    NoIdentity,
    /// The resolved configuration differs.
    Config {
        /// SHA-256 recorded.
        then: String,
        /// SHA-256 now.
        now: String,
    },
    /// The arena's version differs.
    ArenaVersion {
        /// Recorded.
        then: String,
        /// Now.
        now: String,
    },
    /// An entrant is in one record only.
    Entrant {
        /// Its name.
        name: String,
    },
    /// An entrant's plugin version, library or configuration differs.
    Library {
        /// The entrant.
        name: String,
        /// As recorded.
        then: Box<EntrantInfo>,
        /// As now.
        now: Box<EntrantInfo>,
    },
}

fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Difference::NoIdentity => {
                write!(f, "it was written by an arena that recorded no identity")
            }
            Difference::Config { then, now } => write!(
                f,
                "the resolved configuration (tournament.toml) changed: sha256 {} then, {} now",
                short(then),
                short(now)
            ),
            Difference::ArenaVersion { then, now } => {
                write!(f, "the arena's version changed: {then} then, {now} now")
            }
            Difference::Entrant { name } => {
                write!(f, "entrant `{name}` is not in both")
            }
            Difference::Library { name, then, now } => {
                let lib = |e: &EntrantInfo| {
                    e.sha256
                        .as_deref()
                        .map_or("in-process".to_owned(), |s| short(s).to_owned())
                };
                if then.version != now.version {
                    write!(
                        f,
                        "entrant `{name}`: plugin {} changed version, {} then, {} now",
                        now.plugin_name, then.version, now.version
                    )
                } else if then.config_hash != now.config_hash {
                    write!(
                        f,
                        "entrant `{name}`: its configuration changed (hash {} then, {} now)",
                        then.config_hash, now.config_hash
                    )
                } else {
                    write!(
                        f,
                        "entrant `{name}`: the library {} changed (sha256 {} then, {} now; same version {})",
                        now.path,
                        lib(then),
                        lib(now),
                        now.version
                    )
                }
            }
        }
    }
}

/// The differences between a recorded identity with its entrants and another (empty: the
/// same tournament). Entrants named in `skip` are not compared (left out with `--exclude`).
pub fn compare(
    then: (&Identity, &[EntrantInfo]),
    now: (&Identity, &[EntrantInfo]),
    skip: &[String],
) -> Vec<Difference> {
    let (ti, te) = then;
    let (ni, ne) = now;
    if ti.tournament_id.is_empty() {
        return vec![Difference::NoIdentity];
    }
    let mut out = Vec::new();
    if ti.config_sha256 != ni.config_sha256 {
        out.push(Difference::Config {
            then: ti.config_sha256.clone(),
            now: ni.config_sha256.clone(),
        });
    }
    if ti.arena_version != ni.arena_version {
        out.push(Difference::ArenaVersion {
            then: ti.arena_version.clone(),
            now: ni.arena_version.clone(),
        });
    }
    for t in te.iter().filter(|t| !skip.contains(&t.name)) {
        match ne.iter().find(|n| n.name == t.name) {
            None => out.push(Difference::Entrant {
                name: t.name.clone(),
            }),
            Some(n)
                if n.version != t.version
                    || n.config_hash != t.config_hash
                    || n.sha256 != t.sha256 =>
            {
                out.push(Difference::Library {
                    name: t.name.clone(),
                    then: Box::new(t.clone()),
                    now: Box::new(n.clone()),
                });
            }
            Some(_) => {}
        }
    }
    for n in ne.iter().filter(|n| !skip.contains(&n.name)) {
        if !te.iter().any(|t| t.name == n.name) {
            out.push(Difference::Entrant {
                name: n.name.clone(),
            });
        }
    }
    out
}

/// The differences as one message, one per line.
pub fn describe(diffs: &[Difference]) -> String {
    diffs
        .iter()
        .map(|d| format!("  - {d}"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entrant(name: &str, sha: &str) -> EntrantInfo {
        EntrantInfo {
            name: name.into(),
            plugin: name.into(),
            plugin_name: name.into(),
            version: "1.0.0".into(),
            path: format!("/lib/libstrategy_{name}.so"),
            config_hash: "0011".into(),
            sha256: Some(sha.into()),
        }
    }

    #[test]
    fn the_id_follows_config_and_libraries() {
        let es = vec![entrant("a", "aa"), entrant("b", "bb")];
        let id = of("x = 1\n", &es);
        assert_eq!(id.tournament_id.len(), 16);
        assert_eq!(id, of("x = 1\n", &es), "deterministic");
        assert_ne!(id.tournament_id, of("x = 2\n", &es).tournament_id);
        let swapped = vec![entrant("a", "aa"), entrant("b", "bc")];
        let id2 = of("x = 1\n", &swapped);
        assert_ne!(id.tournament_id, id2.tournament_id);
        assert_eq!(id.config_sha256, id2.config_sha256);

        let d = compare((&id, &es), (&id2, &swapped), &[]);
        assert_eq!(d.len(), 1, "{d:?}");
        let msg = d[0].to_string();
        assert!(
            msg.contains("entrant `b`") && msg.contains("library"),
            "{msg}"
        );
        assert!(compare((&id, &es), (&id2, &swapped), &["b".into()]).is_empty());
        let d = compare((&id, &es), (&of("x = 2\n", &es), &es), &[]);
        assert!(d[0].to_string().contains("tournament.toml"), "{d:?}");
        assert_eq!(
            compare((&Identity::default(), &es), (&id, &es), &[]),
            [Difference::NoIdentity]
        );
    }

    #[test]
    fn file_and_bytes_hash_alike() {
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("f");
        std::fs::write(&p, b"abc").expect("write");
        assert_eq!(
            sha256_file(&p).expect("hash"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(sha256_hex(b"abc"), sha256_file(&p).expect("hash"));
    }
}
