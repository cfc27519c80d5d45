//! The host refuses plugins it cannot drive safely: built against an SDK whose type layouts
//! differ from the arena's, against an SDK version abi_stable does not accept, or with
//! `panic = "abort"`. Tests of what `arena_host::plugin::load_path` accepts or refuses belong here.
//!
//! Each test writes a throwaway plugin crate (its own cargo workspace, with the main workspace's
//! `Cargo.lock` so that `cargo build --offline` resolves the crates already downloaded), builds
//! it, and loads the library. The SDK variants are copies of `plugins-sdk` with one thing
//! changed, and the frozen sources of plugins-sdk 0.1 (`tests/fixtures/plugins-sdk-0.1`). Builds share target directories under the system temp dir, so abi_stable compiles
//! once per panic strategy and later runs are incremental.

use std::{
    ffi::OsString,
    fs,
    path::{Path, PathBuf},
    process,
};

use arena_host::plugin::{PluginError, load_path};
use plugins_sdk::SDK_VERSION;

/// The most lines a refusal may have: short enough to read, never abi_stable's full dump.
const MAX_MESSAGE_LINES: usize = 15;

/// The root of the main workspace (`/work/main`).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate lives inside the workspace")
        .to_owned()
}

/// The real SDK crate.
fn real_sdk() -> PathBuf {
    workspace_root().join("plugins-sdk")
}

/// The sources of plugins-sdk 0.1, frozen as released (see its README).
fn sdk_0_1_sources() -> PathBuf {
    workspace_root().join("tests/fixtures/plugins-sdk-0.1/src")
}

/// A cargo target directory kept between runs (under the system temp dir), one per build flavour.
fn shared_target_dir(flavour: &str) -> PathBuf {
    std::env::temp_dir()
        .join("swarm-arena-abi-tests")
        .join(flavour)
}

/// The cargo that runs these tests, so that the plugin is built by the same toolchain.
fn cargo() -> OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| option_env!("CARGO").unwrap_or("cargo").into())
}

/// Whether an environment variable set for (or inherited by) the outer `cargo test` would
/// change what the inner build does or where it puts it.
fn confuses_inner_build(key: &str) -> bool {
    const PREFIXES: &[&str] = &[
        "CARGO_PKG_",
        "CARGO_MANIFEST_",
        "CARGO_CRATE_",
        "CARGO_BIN_",
        "CARGO_BUILD_",
        "CARGO_PROFILE_",
        "CARGO_TARGET_",
        "CARGO_PRIMARY_PACKAGE",
        "CARGO_MAKEFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_LLVM_COV",
        "__CARGO_",
    ];
    PREFIXES.iter().any(|p| key.starts_with(p))
        || matches!(
            key,
            "RUSTFLAGS" | "RUSTDOCFLAGS" | "MAKEFLAGS" | "MFLAGS" | "RUSTC_WORKSPACE_WRAPPER"
        )
}

/// Copies a directory tree (regular files and directories only).
fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap_or_else(|e| panic!("create {}: {e}", to.display()));
    let entries = fs::read_dir(from).unwrap_or_else(|e| panic!("read {}: {e}", from.display()));
    for entry in entries {
        let entry = entry.unwrap_or_else(|e| panic!("read {}: {e}", from.display()));
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if src.is_dir() {
            copy_tree(&src, &dst);
        } else {
            fs::copy(&src, &dst)
                .unwrap_or_else(|e| panic!("copy {} to {}: {e}", src.display(), dst.display()));
        }
    }
}

/// Writes a file, creating its directory.
fn write(path: &Path, text: &str) {
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir).unwrap_or_else(|e| panic!("create {}: {e}", dir.display()));
    }
    fs::write(path, text).unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
}

/// Copies the SDK sources `src` to `dest` with crate version `version`, its manifest written
/// without workspace inheritance (it mirrors plugins-sdk/Cargo.toml), and returns the copy's
/// directory.
fn copy_sdk(src: &Path, dest: &Path, version: &str) -> PathBuf {
    copy_tree(src, &dest.join("src"));
    write(
        &dest.join("Cargo.toml"),
        &format!(
            r#"[package]
name = "plugins-sdk"
version = "{version}"
edition = "2024"
publish = false

[lib]
name = "plugins_sdk"

[features]
default = []
serde = ["dep:serde"]

[dependencies]
abi_stable = "0.11.3"
serde = {{ version = "1", features = ["derive"], optional = true }}
toml = "1"
"#
        ),
    );
    dest.to_owned()
}

/// Replaces the single occurrence of `from` in `text`, failing if the SDK no longer has it.
fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "the SDK copy no longer contains exactly one {from:?}; update this test's layout patch"
    );
    text.replacen(from, to, 1)
}

/// Changes the layout of `Command` in an SDK copy: one more `f32` field at the end.
fn add_field_to_command(sdk: &Path) {
    let path = sdk.join("src/types.rs");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    let text = replace_once(
        &text,
        "    pub subgoal: Vec2f,\n}\n\nimpl Command {",
        "    pub subgoal: Vec2f,\n    /// Not in the host's SDK.\n    pub extra: f32,\n}\n\nimpl Command {",
    );
    let text = replace_once(
        &text,
        "subgoal: pos,\n",
        "subgoal: pos,\n            extra: 0.0,\n",
    );
    let text = replace_once(
        &text,
        "subgoal: target,\n",
        "subgoal: target,\n            extra: 0.0,\n",
    );
    write(&path, &text);
}

/// Writes a minimal plugin crate, its own workspace, named `lib_name`, depending on the SDK at
/// `sdk`, with `profile` appended to its manifest; returns the crate's directory.
fn write_plugin(dir: &Path, lib_name: &str, sdk: &Path, profile: &str) -> PathBuf {
    let sdk = sdk.display().to_string().replace('\\', "/");
    write(
        &dir.join("Cargo.toml"),
        &format!(
            r#"[package]
name = "{lib_name}"
version = "0.0.1"
edition = "2024"
publish = false

[workspace]

[lib]
crate-type = ["cdylib"]

[dependencies]
plugins-sdk = {{ path = "{sdk}" }}
{profile}"#
        ),
    );
    write(
        &dir.join("src/lib.rs"),
        r#"//! A throwaway strategy plugin: every agent stands still.

use plugins_sdk::{Command, MatchInfo, RVec, Strategy, TeamView};

/// Stands still.
pub struct Probe;

impl Strategy for Probe {
    const NAME: &'static str = "abi-probe";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    fn new(_info: &MatchInfo) -> Result<Self, String> {
        Ok(Probe)
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        out.extend(view.agents.iter().map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)));
        Ok(())
    }
}

plugins_sdk::export_strategy!(Probe);
"#,
    );
    let lock = workspace_root().join("Cargo.lock");
    fs::copy(&lock, dir.join("Cargo.lock"))
        .unwrap_or_else(|e| panic!("copy {}: {e}", lock.display()));
    dir.to_owned()
}

/// Builds the plugin crate at `dir` (library `lib_name`) into `target` and returns a private copy
/// of its library inside `dir`, so that a concurrent build cannot replace it before it is loaded.
fn build_plugin(dir: &Path, lib_name: &str, target: &Path) -> PathBuf {
    let mut cmd = process::Command::new(cargo());
    cmd.current_dir(dir).args(["build", "--offline", "--quiet"]);
    for (key, _) in std::env::vars_os() {
        if key.to_str().is_some_and(confuses_inner_build) {
            cmd.env_remove(&key);
        }
    }
    // After the removals: an outer CARGO_TARGET_DIR is one of them.
    cmd.env("CARGO_TARGET_DIR", target);
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {:?}: {e}", cargo()));
    assert!(
        out.status.success(),
        "building the test plugin in {} failed ({}):\n{}",
        dir.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let file = format!(
        "{}{lib_name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let built = target.join("debug").join(&file);
    let private = dir.join(&file);
    fs::copy(&built, &private).unwrap_or_else(|e| panic!("copy {}: {e}", built.display()));
    private
}

/// Loads the library and returns the refusal, failing if the host accepted it.
fn refusal(lib: &Path) -> (PluginError, String) {
    match load_path(lib) {
        Ok(_) => panic!("the host loaded {} but must refuse it", lib.display()),
        Err(e) => {
            let msg = e.to_string();
            println!("--- refusal of {} ---\n{msg}\n---", lib.display());
            assert!(
                msg.lines().count() <= MAX_MESSAGE_LINES,
                "refusal longer than {MAX_MESSAGE_LINES} lines:\n{msg}"
            );
            (e, msg)
        }
    }
}

/// Builds a plugin against a copy of the SDK sources `src` with crate version `version`, changed
/// by `patch`, into the shared unwind target dir, and returns the host's refusal.
fn refusal_for_sdk_sources(
    lib_name: &str,
    src: &Path,
    version: &str,
    patch: fn(&Path),
) -> (PluginError, String) {
    let tmp = tempfile::tempdir().expect("create a temp dir");
    let ws = tmp.path().join(lib_name);
    let sdk = copy_sdk(src, &ws.join("plugins-sdk"), version);
    patch(&sdk);
    write_plugin(&ws, lib_name, &sdk, "");
    let lib = build_plugin(&ws, lib_name, &shared_target_dir("unwind"));
    refusal(&lib)
}

/// [`refusal_for_sdk_sources`] with the host's own SDK sources.
fn refusal_for_sdk_copy(lib_name: &str, version: &str, patch: fn(&Path)) -> (PluginError, String) {
    refusal_for_sdk_sources(lib_name, &real_sdk().join("src"), version, patch)
}

/// Checks that a refusal is an SDK incompatibility naming `plugin_sdk_version` and the host's.
fn assert_incompatible_versions(err: PluginError, msg: &str, plugin_sdk_version: &str) {
    match err {
        PluginError::Incompatible {
            plugin_sdk,
            host_sdk,
            ..
        } => {
            assert_eq!(plugin_sdk, plugin_sdk_version);
            assert_eq!(host_sdk, SDK_VERSION);
        }
        other => panic!("expected Incompatible, got {other:?}"),
    }
    assert!(
        msg.contains(&format!("built against plugins-sdk {plugin_sdk_version}"))
            && msg.contains(&format!("uses plugins-sdk {SDK_VERSION}")),
        "the refusal must name both SDK versions:\n{msg}"
    );
}

#[test]
fn refuses_plugin_built_against_sdk_with_another_layout() {
    let (err, msg) = refusal_for_sdk_copy("strategy_abi_layout", SDK_VERSION, add_field_to_command);
    match err {
        PluginError::Incompatible {
            plugin_sdk,
            host_sdk,
            ..
        } => {
            assert_eq!(plugin_sdk, SDK_VERSION);
            assert_eq!(host_sdk, SDK_VERSION);
        }
        other => panic!("expected Incompatible, got {other:?}"),
    }
    assert!(
        msg.contains(&format!("built against plugins-sdk {SDK_VERSION}"))
            && msg.contains(&format!("uses plugins-sdk {SDK_VERSION}")),
        "the refusal must name both SDK versions:\n{msg}"
    );
    assert!(
        msg.contains("layout"),
        "the refusal must say the type layouts differ:\n{msg}"
    );
}

/// Builds a plugin against an SDK copy that differs from the host's only in its crate version and
/// checks that the host refuses it, naming both versions.
fn assert_refuses_sdk_version(lib_name: &str, plugin_sdk_version: &str) {
    assert_ne!(
        plugin_sdk_version, SDK_VERSION,
        "pick a version other than the host's"
    );
    let (err, msg) = refusal_for_sdk_copy(lib_name, plugin_sdk_version, |_| {});
    assert_incompatible_versions(err, &msg, plugin_sdk_version);
}

/// A plugin built against the real plugins-sdk 0.1 (frozen in `tests/fixtures/plugins-sdk-0.1`),
/// whose root module sits under abi_stable's fixed symbol rather than a crate-named one: the host
/// still finds it and refuses it by its version, naming both (an older 0.x minor fails
/// abi_stable's library version check).
#[test]
fn refuses_plugin_built_against_sdk_0_1() {
    let sources = sdk_0_1_sources();
    let export = fs::read_to_string(sources.join("strategy.rs")).expect("SDK 0.1 strategy.rs");
    assert!(
        export.contains(&format!(
            "export_name = \"{}\"",
            plugins_sdk::ROOT_MODULE_SYMBOL
        )) && !export.contains(plugins_sdk::ROOT_SYMBOL_PREFIX),
        "the SDK 0.1 fixture must export abi_stable's fixed root symbol, as SDK 0.1 did"
    );
    assert_ne!(SDK_VERSION, "0.1.0", "the host's SDK is newer than 0.1");
    let (err, msg) = refusal_for_sdk_sources("strategy_abi_sdk01", &sources, "0.1.0", |_| {});
    // Not `Open` ("not a Swarm Arena plugin"): the host found the old root module.
    assert_incompatible_versions(err, &msg, "0.1.0");
    assert!(
        msg.contains("hint: rebuild the plugin against plugins-sdk"),
        "the refusal must say how to fix it:\n{msg}"
    );
}

/// A newer 0.x minor passes abi_stable's library version check (it only refuses an older minor)
/// but not its layout check, which compares the types' package versions.
#[test]
fn refuses_plugin_built_against_sdk_with_another_minor_version() {
    assert_refuses_sdk_version("strategy_abi_minor", "0.4.0");
}

/// Another major version fails abi_stable's library version check itself.
#[test]
fn refuses_plugin_built_against_sdk_with_another_major_version() {
    assert_refuses_sdk_version("strategy_abi_major", "1.0.0");
}

#[test]
fn refuses_plugin_built_with_panic_abort() {
    let lib_name = "strategy_abi_abort";
    let tmp = tempfile::tempdir().expect("create a temp dir");
    let ws = write_plugin(
        &tmp.path().join(lib_name),
        lib_name,
        &real_sdk(),
        "\n[profile.dev]\npanic = \"abort\"\n",
    );
    let lib = build_plugin(&ws, lib_name, &shared_target_dir("abort"));
    let (err, msg) = refusal(&lib);
    match err {
        PluginError::PanicAbort { name, sdk, .. } => {
            assert_eq!(name, "abi-probe");
            assert_eq!(sdk, SDK_VERSION);
        }
        other => panic!("expected PanicAbort, got {other:?}"),
    }
    assert!(
        msg.contains("panic = \"abort\""),
        "the refusal must name the panic strategy:\n{msg}"
    );
    assert!(
        msg.contains("hint:") && msg.contains("unwind"),
        "the refusal must say how to fix it:\n{msg}"
    );
}

/// A plugin file renamed away from cargo's `lib<crate>.so` no longer names its root module:
/// it is refused with a message that says which symbol was looked for and why.
#[test]
fn a_renamed_plugin_file_is_refused_with_the_symbol_it_lacks() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let renamed = tmp.path().join(format!(
        "{}strategy_renamed{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    fs::copy(arena_tests::library_path("strategy_rush"), &renamed).expect("copy rush");
    let (err, msg) = refusal(&renamed);
    assert!(matches!(err, PluginError::Open { .. }), "{err:?}");
    assert!(
        msg.contains("swarm_arena_strategy_root_strategy_renamed") && msg.contains("lib<crate>"),
        "{msg}"
    );
    // The same bytes under cargo's name load.
    let named = tmp.path().join(
        arena_tests::library_path("strategy_rush")
            .file_name()
            .expect("name"),
    );
    fs::copy(arena_tests::library_path("strategy_rush"), &named).expect("copy rush");
    assert!(load_path(&named).is_ok());
}
