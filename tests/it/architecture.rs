//! `docs/ARCHITECTURE.md` matches the code: its crate table names every workspace member with
//! its path, and the workspace crates each one depends on (normal dependencies, as
//! `cargo metadata` reports them) — no more, no fewer.

use std::{
    collections::{BTreeMap, BTreeSet},
    path::{Path, PathBuf},
    process::Command,
};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_owned()
}

/// One crate: its path relative to the workspace root and its workspace dependencies.
type Crates = BTreeMap<String, (String, BTreeSet<String>)>;

/// The workspace as cargo sees it.
fn from_cargo() -> Crates {
    let root = workspace_root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(&root)
        .args([
            "metadata",
            "--no-deps",
            "--format-version",
            "1",
            "--offline",
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let packages = meta["packages"].as_array().expect("packages");
    let names: BTreeSet<String> = packages
        .iter()
        .map(|p| p["name"].as_str().expect("name").to_owned())
        .collect();
    let root = root.canonicalize().expect("root");
    packages
        .iter()
        .map(|p| {
            let manifest = PathBuf::from(p["manifest_path"].as_str().expect("manifest_path"));
            let dir = manifest.parent().expect("dir").canonicalize().expect("dir");
            let rel = dir
                .strip_prefix(&root)
                .expect("member inside the workspace")
                .to_string_lossy()
                .replace('\\', "/");
            let deps = p["dependencies"]
                .as_array()
                .expect("dependencies")
                .iter()
                .filter(|d| d["kind"].is_null())
                .filter_map(|d| d["name"].as_str())
                .filter(|n| names.contains(*n))
                .map(str::to_owned)
                .collect();
            (p["name"].as_str().expect("name").to_owned(), (rel, deps))
        })
        .collect()
}

/// The backticked words of a table cell.
fn ticked(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_owned())
        .collect()
}

/// The crate table of ARCHITECTURE.md: `| `crate` | `path/` | job | `dep`, `dep` |`.
fn from_doc() -> Crates {
    let text = std::fs::read_to_string(workspace_root().join("docs/ARCHITECTURE.md"))
        .expect("docs/ARCHITECTURE.md");
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with("Crates"))
        .expect("a `## Crates` section");
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split(" | ").collect();
            assert_eq!(cells.len(), 4, "a crate row has 4 columns: {l}");
            let name = ticked(cells[0]).into_iter().next().expect("crate name");
            let path = ticked(cells[1])
                .into_iter()
                .next()
                .expect("crate path")
                .trim_end_matches('/')
                .to_owned();
            (name, (path, ticked(cells[3]).into_iter().collect()))
        })
        .collect()
}

#[test]
fn architecture_crate_table_matches_cargo_metadata() {
    let (cargo, doc) = (from_cargo(), from_doc());
    let mut problems = Vec::new();
    for (name, (path, deps)) in &cargo {
        match doc.get(name) {
            None => problems.push(format!("`{name}` ({path}) is not in the table")),
            Some((p, d)) => {
                if p != path {
                    problems.push(format!("`{name}`: the table says {p}/, cargo says {path}/"));
                }
                if d != deps {
                    problems.push(format!(
                        "`{name}`: the table says it depends on {d:?}, cargo says {deps:?}"
                    ));
                }
            }
        }
    }
    for name in doc.keys().filter(|n| !cargo.contains_key(*n)) {
        problems.push(format!("`{name}` is in the table but not in the workspace"));
    }
    assert!(
        problems.is_empty(),
        "docs/ARCHITECTURE.md is out of date:\n{}",
        problems.join("\n")
    );
}

/// The crates nothing of which the rules may pull in.
const NOT_IN_THE_WORLD: [&str; 7] = [
    "clap",
    "plotters",
    "indicatif",
    "rayon",
    "csv",
    "chrono",
    "reports",
];

#[test]
fn the_world_crate_builds_without_cli_reports_or_threads() {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(workspace_root())
        .args([
            "tree",
            "-p",
            "arena-world",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--offline",
        ])
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tree = String::from_utf8_lossy(&out.stdout);
    let names: BTreeSet<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(names.contains("parry2d"), "the tree was read: {tree}");
    let found: Vec<&str> = NOT_IN_THE_WORLD
        .iter()
        .copied()
        .filter(|n| names.contains(n))
        .collect();
    assert!(
        found.is_empty(),
        "arena-world depends on {found:?}:\n{tree}"
    );
}
