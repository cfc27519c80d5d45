//! Helpers shared by the end-to-end tests of the `arena` binary.

use std::{
    path::{Path, PathBuf},
    process::{Command, Output},
};

use arena_results::{MatchRow, files};

/// Where cargo put the plugin cdylibs (dev-dependencies of `arena`): next to this test executable.
pub fn deps_dir() -> PathBuf {
    std::env::current_exe()
        .expect("current_exe")
        .parent()
        .expect("parent")
        .to_owned()
}

/// The `arena` binary, loading plugins from [`deps_dir`].
pub fn arena_cmd() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_arena"));
    c.arg("--plugin-dir").arg(deps_dir());
    c
}

/// Runs `arena` with `args` and returns what it did, whatever its exit status.
pub fn arena_output(args: &[&str]) -> Output {
    arena_cmd().args(args).output().expect("arena runs")
}

/// Panics, showing the exit status, stdout and stderr, unless `out` is a success.
pub fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// What a command printed on stdout.
pub fn text(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// What a command printed on stderr.
pub fn errors(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The test plugin `mock-faulty` (tests/plugins/faulty), in [`deps_dir`].
pub fn faulty_plugin() -> PathBuf {
    deps_dir().join(format!(
        "{}mock_faulty{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ))
}

/// Width and height of a PNG image, read from its IHDR chunk.
pub fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(
        bytes.len() > 24 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "not a PNG"
    );
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    (be(16), be(20))
}

/// The rows of a directory's matches.csv, every line readable.
pub fn rows(dir: &Path) -> Vec<MatchRow> {
    let text = std::fs::read_to_string(dir.join(files::MATCHES)).expect("matches.csv");
    let (rows, bad) = reports::data::parse_rows(&text);
    assert_eq!(bad, 0, "every line of {} parses", dir.display());
    rows
}

/// Rows sorted by key with the wall-clock columns cleared: what must not depend on `--jobs`,
/// shards or worker processes.
pub fn canonical(mut rows: Vec<MatchRow>) -> Vec<MatchRow> {
    rows.sort_by(|a, b| a.match_id.cmp(&b.match_id));
    for r in &mut rows {
        r.blue_ti_mean_s = 0.0;
        r.red_ti_mean_s = 0.0;
        r.blue_ti_max_s = 0.0;
        r.red_ti_max_s = 0.0;
    }
    rows
}
