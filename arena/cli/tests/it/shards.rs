//! Shards, `arena merge` and a resume that cannot mix, end to end: shards merged give the rows
//! of a one-process run and a directory `arena report` and `--resume` accept; merge refuses
//! overlapping shards, shards of another configuration and edited ones, and reports missing
//! matches; `--resume` refuses an edited configuration, a changed library, rows of another
//! tournament and a directory another process holds, finishes without an `--exclude`d entrant,
//! and a directory interrupted before its first row can be restarted or resumed. Tournaments
//! are tiny (rush and idle at V3/V5).

use std::{
    fs::OpenOptions,
    io::Write as _,
    path::{Path, PathBuf},
    process::Output,
};

use crate::common::{
    arena_output as run, assert_ok as ok, canonical, deps_dir, errors, rows, text,
};
use arena_results::{Manifest, MatchRow, files};

/// A round robin of rush and idle (and `extra` entrants) at V3 and V5 over `seeds` instances.
pub fn config(dir: &Path, name: &str, seeds: u32, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
format = "round-robin"
scales = [3, 5]
[seeds.evaluation]
start = 7000
count = {seeds}
[[entrants]]
name = "rush"
plugin = "rush"
[[entrants]]
name = "idle"
plugin = "idle"
{extra}"#
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write config");
    path
}

/// The manifest of a directory.
pub fn manifest(dir: &Path) -> Manifest {
    serde_json::from_str(&std::fs::read_to_string(dir.join(files::MANIFEST)).expect("manifest"))
        .expect("manifest parses")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Plays `cfg` in one process into `out`.
pub fn one_process(cfg: &Path, out: &Path) -> Vec<MatchRow> {
    ok(&run(&[
        "tournament",
        s(cfg),
        "--out",
        s(out),
        "--no-report",
        "--quiet",
    ]));
    canonical(rows(out))
}

fn shard(cfg: &Path, k: u32, n: u32, out: &Path) -> Output {
    run(&[
        "tournament",
        s(cfg),
        "--shard",
        &format!("{k}/{n}"),
        "--out",
        s(out),
        "--no-report",
        "--quiet",
    ])
}

fn refused(out: &Output, needle: &str) {
    assert!(!out.status.success(), "should fail: {}", text(out));
    let e = errors(out);
    assert!(e.contains(needle), "stderr lacks {needle:?}:\n{e}");
}

/// Keeps the header and the first `keep` rows of a matches.csv: an interrupted run.
fn cut(dir: &Path, keep: usize) {
    let path = dir.join(files::MATCHES);
    let text = std::fs::read_to_string(&path).expect("csv");
    let kept: Vec<&str> = text.lines().take(keep + 1).collect();
    std::fs::write(&path, format!("{}\n", kept.join("\n"))).expect("write");
}

#[test]
fn shards_merge_into_the_one_process_tournament() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = config(tmp.path(), "sh", 4, "");
    let full = one_process(&cfg, &tmp.path().join("full"));
    assert_eq!(full.len(), 2 * 4 * 2);
    let dirs: Vec<PathBuf> = (0..3).map(|k| tmp.path().join(format!("s{k}"))).collect();
    let mut sizes = Vec::new();
    for (k, d) in dirs.iter().enumerate() {
        ok(&shard(&cfg, k as u32, 3, d));
        let m = manifest(d);
        assert_eq!(m.shard.map(|s| (s.index, s.count)), Some((k as u32, 3)));
        assert_eq!(rows(d).len(), m.matches_total);
        sizes.push(m.matches_total);
        assert_eq!(m.identity, manifest(&tmp.path().join("full")).identity);
    }
    assert_eq!(sizes.iter().sum::<usize>(), full.len(), "{sizes:?}");
    assert!(sizes.iter().all(|&n| n >= 4), "balanced: {sizes:?}");

    let merged = tmp.path().join("merged");
    let mut args = vec!["merge", s(&merged)];
    args.extend(dirs.iter().map(|d| s(d)));
    let out = run(&args);
    ok(&out);
    assert!(text(&out).contains("16 of 16 matches"), "{}", text(&out));
    assert_eq!(canonical(rows(&merged)), full);
    assert_eq!(manifest(&merged).sessions.len(), 3);
    assert_eq!(manifest(&merged).shard, None);
    ok(&run(&["report", s(&merged)]));
    assert!(merged.join(files::REPORT).is_file());
    // A complete merged directory resumes to nothing.
    let before = std::fs::read(merged.join(files::MATCHES)).expect("csv");
    ok(&run(&["tournament", "--resume", s(&merged), "--no-report"]));
    assert_eq!(
        std::fs::read(merged.join(files::MATCHES)).expect("csv"),
        before
    );

    // Two shards of three: the missing matches are named, and --resume plays them.
    let part = tmp.path().join("part");
    let out = run(&["merge", s(&part), s(&dirs[0]), s(&dirs[2])]);
    ok(&out);
    let missing = sizes[1];
    assert!(
        errors(&out).contains(&format!("{missing} match(es) missing")),
        "{}",
        errors(&out)
    );
    assert!(errors(&out).contains("--resume"), "{}", errors(&out));
    assert_eq!(rows(&part).len(), full.len() - missing);
    ok(&run(&[
        "tournament",
        "--resume",
        s(&part),
        "--no-report",
        "--quiet",
    ]));
    assert_eq!(canonical(rows(&part)), full);

    // Refusals: an overlap, a shard of another configuration, an edited shard, a full OUT.
    refused(
        &run(&["merge", s(&tmp.path().join("o")), s(&dirs[0]), s(&dirs[0])]),
        "named twice",
    );
    let half = tmp.path().join("half");
    ok(&shard(&cfg, 0, 2, &half));
    refused(
        &run(&["merge", s(&tmp.path().join("o1")), s(&dirs[0]), s(&half)]),
        "more than one shard",
    );
    let other_cfg = config(tmp.path(), "sh", 5, "");
    let other = tmp.path().join("other");
    ok(&shard(&other_cfg, 1, 3, &other));
    let out = run(&["merge", s(&tmp.path().join("o2")), s(&dirs[0]), s(&other)]);
    refused(&out, "not shards of one tournament");
    refused(&out, "tournament.toml");
    let edited = dirs[1].join(files::CONFIG);
    let original = std::fs::read_to_string(&edited).expect("toml");
    std::fs::write(&edited, original.replace("count = 4", "count = 40")).expect("edit");
    refused(
        &run(&["merge", s(&tmp.path().join("o3")), s(&dirs[0]), s(&dirs[1])]),
        "was edited",
    );
    std::fs::write(&edited, original).expect("restore");
    refused(&run(&["merge", s(&merged), s(&dirs[0])]), "already holds");
    refused(&shard(&cfg, 3, 3, &tmp.path().join("bad")), "0 ..= N-1");
}

#[test]
fn resume_refuses_to_mix_and_leaves_out_excluded_entrants() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // The third entrant's library is a copy, so that the test can change or remove it.
    let lib = tmp.path().join(format!(
        "{}strategy_rush{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    let built = deps_dir().join(lib.file_name().expect("name"));
    std::fs::copy(&built, &lib).expect("copy the rush library");
    let extra = format!("[[entrants]]\nname = \"copy\"\nplugin = {:?}\n", s(&lib));
    let cfg = config(tmp.path(), "mix", 2, &extra);
    let dir = tmp.path().join("mix");
    ok(&run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&dir),
        "--no-report",
        "--quiet",
    ]));
    let full = canonical(rows(&dir));
    assert_eq!(full.len(), 3 * 2 * 2 * 2);
    let id = manifest(&dir).identity.tournament_id;
    assert_eq!(id.len(), 16);
    assert!(rows(&dir).iter().all(|r| r.tournament == id));
    let entrant = |name: &str| {
        manifest(&dir)
            .entrants
            .into_iter()
            .find(|e| e.name == name)
            .expect("entrant")
    };
    assert_eq!(entrant("copy").sha256.map(|h| h.len()), Some(64));
    let resume = |extra: &[&str]| {
        let mut a = vec!["tournament", "--resume", s(&dir), "--no-report", "--quiet"];
        a.extend(extra);
        run(&a)
    };

    // An edited tournament.toml.
    cut(&dir, 10);
    let toml = dir.join(files::CONFIG);
    let original = std::fs::read_to_string(&toml).expect("toml");
    std::fs::write(&toml, original.replace("count = 2", "count = 3")).expect("edit");
    refused(&resume(&[]), "tournament.toml) changed");
    std::fs::write(&toml, &original).expect("restore");

    // The same library version with other bytes.
    let mut f = OpenOptions::new().append(true).open(&lib).expect("open");
    f.write_all(b"not the library that played").expect("append");
    drop(f);
    let out = resume(&[]);
    refused(&out, "entrant `copy`: the library");
    refused(&out, "--exclude");
    std::fs::copy(&built, &lib).expect("restore the library");

    // Rows of another tournament.
    let csv = dir.join(files::MATCHES);
    let kept = std::fs::read_to_string(&csv).expect("csv");
    let foreign = kept
        .lines()
        .nth(1)
        .expect("a row")
        .replace(&id, "0123456789abcdef");
    std::fs::write(&csv, format!("{kept}{foreign}\n")).expect("append");
    refused(&resume(&[]), "do not belong to this tournament");
    std::fs::write(&csv, &kept).expect("restore");

    // A directory another process holds.
    let lock = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(dir.join(files::LOCK))
        .expect("lock file");
    lock.try_lock().expect("the test holds the lock");
    refused(&resume(&[]), "in use by another arena process");
    lock.unlock().expect("unlock");
    drop(lock);

    // Without the copy's library: refused, unless it is left out.
    std::fs::remove_file(&lib).expect("rm");
    refused(&resume(&[]), "`copy` needs plugin");
    let out = resume(&["--exclude", "copy"]);
    ok(&out);
    let left = full
        .iter()
        .filter(|r| r.entrant_a == "copy" || r.entrant_b == "copy")
        .filter(|r| !canonical(rows(&dir)).contains(r))
        .count();
    assert!(left > 0, "the cut left some of copy's matches to play");
    assert!(
        text_has(
            &out,
            &format!("left out with --exclude: copy; {left} match(es)")
        ),
        "{}",
        text(&out)
    );
    let now = canonical(rows(&dir));
    assert_eq!(now.len(), full.len() - left);
    assert!(now.iter().all(|r| full.contains(r)), "the same results");
    assert_eq!(manifest(&dir).excluded, ["copy"]);
    refused(&resume(&["--exclude", "nobody"]), "not an entrant");
}

/// Leaving an entrant out on resume keeps the others' worker directories and logs where the
/// first session put them (numbered by their place in the whole configuration).
#[test]
fn excluding_an_entrant_keeps_the_others_worker_logs() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // rush, idle and then a second idle: excluding `idle` must not renumber `last`.
    let cfg = config(
        tmp.path(),
        "ex",
        1,
        "[[entrants]]\nname = \"last\"\nplugin = \"idle\"\n",
    );
    let dir = tmp.path().join("ex");
    ok(&run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&dir),
        "--no-report",
        "--quiet",
    ]));
    let names = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.join("workers"))
            .expect("workers directory")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let before = names(&dir);
    assert!(before.contains(&"2-last.log".to_owned()), "{before:?}");
    cut(&dir, 2);
    ok(&run(&[
        "tournament",
        "--resume",
        s(&dir),
        "--exclude",
        "idle",
        "--no-report",
        "--quiet",
    ]));
    assert_eq!(names(&dir), before, "no worker directory or log renumbered");
}

fn text_has(out: &Output, needle: &str) -> bool {
    text(out).contains(needle)
}

#[test]
fn a_run_interrupted_before_its_first_row_restarts_or_resumes() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = config(tmp.path(), "early", 2, "");
    let full = one_process(&cfg, &tmp.path().join("full"));

    // Killed after the header, before anything else: resume says so, a new start works.
    let dir = tmp.path().join("early");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(
        dir.join(files::MATCHES),
        arena_results::match_csv_header() + "\n",
    )
    .expect("header");
    refused(
        &run(&["tournament", "--resume", s(&dir)]),
        "interrupted before it recorded anything",
    );
    ok(&run(&[
        "tournament",
        s(&cfg),
        "--out",
        s(&dir),
        "--no-report",
        "--quiet",
    ]));
    assert_eq!(canonical(rows(&dir)), full);

    // Killed after the manifest and configuration, before matches.csv: resume plays it all.
    std::fs::remove_file(dir.join(files::MATCHES)).expect("rm");
    std::fs::remove_file(dir.join(files::FAULTS)).expect("rm");
    ok(&run(&[
        "tournament",
        "--resume",
        s(&dir),
        "--no-report",
        "--quiet",
    ]));
    assert_eq!(canonical(rows(&dir)), full);
}

#[test]
fn a_large_tournament_asks_for_yes_and_a_small_one_prints_an_estimate() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let big = config(tmp.path(), "big", 30_000, "");
    let out = run(&["tournament", s(&big), "--out", s(&tmp.path().join("big"))]);
    refused(&out, "120000 matches to play");
    refused(&out, "--yes");
    assert!(!tmp.path().join("big").exists(), "nothing written");

    let small = config(tmp.path(), "small", 1, "");
    let out = run(&[
        "tournament",
        s(&small),
        "--out",
        s(&tmp.path().join("small")),
        "--no-report",
    ]);
    ok(&out);
    let e = errors(&out);
    assert!(e.contains("small: 4 matches"), "{e}");
    assert!(
        e.contains("estimated wall time") && e.contains("V3 ") && e.contains("V5 "),
        "{e}"
    );
}
