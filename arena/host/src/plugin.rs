//! The plugin host: finding, loading and checking strategy plugins, and in-process strategies.
//!
//! A plugin named `rush` is the file `libstrategy_rush.so` (platform prefix and suffix) in the
//! search path: the directory of the running executable first, then every directory of
//! `ARENA_PLUGIN_PATH` (separated like `PATH`). A path containing a separator or ending in the
//! platform's library suffix is loaded as given.
//!
//! Loading opens the library with abi_stable's `RawLibrary` and reads the root module the plugin
//! exported under its crate-named symbol (one library per path; the same
//! library can create any number of strategies, each with its own configuration) and refuses,
//! with a short message naming both versions, plugins built against an incompatible SDK or
//! with `panic = "abort"`.

use std::{
    env,
    ffi::OsStr,
    path::{Path, PathBuf},
    sync::Arc,
};

pub use crate::libcheck::check_library;
use crate::worker::{WorkerConfig, WorkerSource};
use abi_stable::library::{AbiHeaderRef, LibHeader, LibraryError, RawLibrary};
use abi_stable::std_types::RResult;
use plugins_sdk::{
    MatchInfo, PluginInfo, ROOT_MODULE_SYMBOL, ROOT_SYMBOL_PREFIX, SDK_VERSION, Strategy,
    StrategyBox, StrategyError, StrategyModRef, root_symbol,
};

/// File-name stem shared by all strategy plugins: `{DLL_PREFIX}strategy_{name}{DLL_SUFFIX}`.
pub const FILE_STEM: &str = "strategy_";

/// Set this environment variable to print abi_stable's full layout report on an ABI mismatch.
pub const ABI_DEBUG_VAR: &str = "ARENA_ABI_DEBUG";

/// Environment variable listing extra plugin directories.
pub const PLUGIN_PATH_VAR: &str = "ARENA_PLUGIN_PATH";

/// A plugin that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PluginError {
    /// No plugin of that name in the search path.
    #[error(
        "unknown strategy plugin `{name}`: no {file} in {searched}\n  hint: `arena plugins` lists what is installed; build the workspace's plugins with `cargo build --release`, or add their directory to {PLUGIN_PATH_VAR}"
    )]
    NotFound {
        /// The name asked for.
        name: String,
        /// The file name looked for.
        file: String,
        /// The directories searched, joined.
        searched: String,
    },
    /// The file could not be opened as a dynamic library or holds no Swarm Arena root module.
    #[error("cannot load plugin {path}: {message}")]
    Open {
        /// The file.
        path: PathBuf,
        /// Why (first line of the loader's message).
        message: String,
    },
    /// Built against an SDK this arena cannot use.
    #[error(
        "incompatible plugin {path}: built against plugins-sdk {plugin_sdk}, this arena uses plugins-sdk {host_sdk}{details}\n  hint: rebuild the plugin against plugins-sdk {host_sdk}"
    )]
    Incompatible {
        /// The file.
        path: PathBuf,
        /// SDK version the plugin was built with.
        plugin_sdk: String,
        /// SDK version of this arena.
        host_sdk: &'static str,
        /// A few lines of abi_stable's diagnosis (never its full dump).
        details: String,
    },
    /// No worker process could start and load the plugin (see [`crate::worker`]).
    #[error("cannot load plugin {path} in a worker process: {message}")]
    Worker {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// Built with `panic = "abort"`.
    #[error(
        "refused plugin {path} ({name} {version}, plugins-sdk {sdk}): built with panic = \"abort\", so one panic would kill the whole run\n  hint: remove `panic = \"abort\"` from the plugin's Cargo profile (the default `unwind` is required)"
    )]
    PanicAbort {
        /// The file.
        path: PathBuf,
        /// Plugin name.
        name: String,
        /// Plugin version.
        version: String,
        /// Its SDK version.
        sdk: String,
    },
}

/// Something that creates strategies: a loaded plugin or an in-process Rust type.
pub trait StrategySource: Send + Sync {
    /// Who it is.
    fn info(&self) -> &PluginInfo;
    /// Creates the strategy for one side of one match; the error says whether the strategy
    /// refused (e.g. its configuration) or panicked, and why.
    fn create(&self, info: &MatchInfo) -> Result<StrategyBox, StrategyError>;
    /// Where it was loaded from (`None` in-process).
    fn path(&self) -> Option<&Path> {
        None
    }
    /// Whether every call of its strategies returns within the match's hang limit (plus a
    /// moment) because the source enforces it, as a worker process does; a match between such
    /// sources needs no watchdog thread.
    fn bounded(&self) -> bool {
        false
    }
}

/// A strategy plugin loaded from a dynamic library.
pub struct LoadedPlugin {
    path: PathBuf,
    module: StrategyModRef,
    info: PluginInfo,
}

impl StrategySource for LoadedPlugin {
    fn info(&self) -> &PluginInfo {
        &self.info
    }
    fn create(&self, info: &MatchInfo) -> Result<StrategyBox, StrategyError> {
        self.module.create()(info).into_result()
    }
    fn path(&self) -> Option<&Path> {
        Some(&self.path)
    }
}

/// A strategy driven in-process, without a dynamic library (unit tests, training).
pub struct InProcess {
    info: PluginInfo,
    create: fn(&MatchInfo) -> RResult<StrategyBox, StrategyError>,
}

impl InProcess {
    /// Wraps the Rust strategy type `S`.
    pub fn new<S: Strategy>() -> InProcess {
        InProcess {
            info: plugins_sdk::plugin_info::<S>(cfg!(panic = "unwind")),
            create: plugins_sdk::create_boxed::<S>,
        }
    }
}

impl StrategySource for InProcess {
    fn info(&self) -> &PluginInfo {
        &self.info
    }
    fn create(&self, info: &MatchInfo) -> Result<StrategyBox, StrategyError> {
        (self.create)(info).into_result()
    }
}

/// The platform file name of plugin `name`.
pub fn file_name(name: &str) -> String {
    format!(
        "{}{}{}{}",
        env::consts::DLL_PREFIX,
        FILE_STEM,
        name.replace('-', "_"),
        env::consts::DLL_SUFFIX
    )
}

/// The plugin name of a file name, if it follows the naming scheme.
pub fn name_of_file(file: &str) -> Option<&str> {
    file.strip_prefix(env::consts::DLL_PREFIX)?
        .strip_prefix(FILE_STEM)?
        .strip_suffix(env::consts::DLL_SUFFIX)
}

/// Whether a plugin reference is a path to a library rather than a plugin name: it contains a
/// path separator or ends with the platform's library suffix (`.so`).
pub fn is_path(name_or_path: &str) -> bool {
    name_or_path.contains(std::path::MAIN_SEPARATOR)
        || name_or_path.contains('/')
        || name_or_path.ends_with(env::consts::DLL_SUFFIX)
}

/// The default search path: the executable's directory, then `ARENA_PLUGIN_PATH`.
pub fn default_search_path() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(dir) = env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_owned))
    {
        dirs.push(dir);
    }
    if let Some(extra) = env::var_os(PLUGIN_PATH_VAR) {
        dirs.extend(env::split_paths(&extra).filter(|p| !p.as_os_str().is_empty()));
    }
    dirs
}

/// Where the strategies of a plugin run.
#[derive(Clone, Debug, Default)]
pub enum Isolation {
    /// In this process: the library is loaded here (fastest; a plugin that crashes or never
    /// returns takes the process down or leaves a thread behind).
    #[default]
    InProcess,
    /// In worker processes ([`crate::worker`]): the library is loaded only there.
    Worker(WorkerConfig),
}

/// Finds and loads plugins.
#[derive(Clone, Debug)]
pub struct PluginHost {
    search_path: Vec<PathBuf>,
    isolation: Isolation,
}

impl Default for PluginHost {
    fn default() -> Self {
        PluginHost {
            search_path: default_search_path(),
            isolation: Isolation::InProcess,
        }
    }
}

impl PluginHost {
    /// A host searching exactly `dirs`, in order.
    pub fn with_search_path(dirs: Vec<PathBuf>) -> PluginHost {
        PluginHost {
            search_path: dirs,
            isolation: Isolation::InProcess,
        }
    }

    /// Where [`PluginHost::source`] runs strategies.
    pub fn isolation(&self) -> &Isolation {
        &self.isolation
    }

    /// Sets where [`PluginHost::source`] runs strategies.
    pub fn set_isolation(&mut self, isolation: Isolation) {
        self.isolation = isolation;
    }

    /// The strategies of the plugin a name or path refers to, run as [`PluginHost::isolation`]
    /// says: loaded here, or in worker processes started with that configuration.
    pub fn source(&self, name_or_path: &str) -> Result<Arc<dyn StrategySource>, PluginError> {
        match &self.isolation {
            Isolation::InProcess => Ok(self.load(name_or_path)?),
            Isolation::Worker(config) => self.source_in_worker(name_or_path, config.clone()),
        }
    }

    /// The strategies of the plugin a name or path refers to, in worker processes started
    /// with `config`.
    pub fn source_in_worker(
        &self,
        name_or_path: &str,
        config: WorkerConfig,
    ) -> Result<Arc<dyn StrategySource>, PluginError> {
        let path = self.resolve(name_or_path)?;
        Ok(Arc::new(WorkerSource::start(&path, config)?))
    }

    /// Puts `dir` in front of the search path.
    pub fn prepend(&mut self, dir: PathBuf) {
        self.search_path.insert(0, dir);
    }

    /// The directories searched, in order.
    pub fn search_path(&self) -> &[PathBuf] {
        &self.search_path
    }

    /// The file a name or path refers to.
    pub fn resolve(&self, name_or_path: &str) -> Result<PathBuf, PluginError> {
        if is_path(name_or_path) {
            return Ok(PathBuf::from(name_or_path));
        }
        let file = file_name(name_or_path);
        self.search_path
            .iter()
            .map(|d| d.join(&file))
            .find(|p| p.is_file())
            .ok_or_else(|| PluginError::NotFound {
                name: name_or_path.to_owned(),
                file,
                searched: if self.search_path.is_empty() {
                    "(empty search path)".to_owned()
                } else {
                    self.search_path
                        .iter()
                        .map(|d| d.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                },
            })
    }

    /// Loads the plugin a name or path refers to.
    pub fn load(&self, name_or_path: &str) -> Result<Arc<LoadedPlugin>, PluginError> {
        load_path(&self.resolve(name_or_path)?).map(Arc::new)
    }

    /// Every plugin file in the search path (first occurrence of each name), with the result of
    /// loading it.
    pub fn discover(&self) -> Vec<(String, PathBuf, Result<PluginInfo, PluginError>)> {
        let mut found: Vec<(String, PathBuf, Result<PluginInfo, PluginError>)> = Vec::new();
        for dir in &self.search_path {
            let Ok(entries) = std::fs::read_dir(dir) else {
                continue;
            };
            let mut files: Vec<PathBuf> =
                entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
            files.sort();
            for path in files {
                let Some(name) = path
                    .file_name()
                    .and_then(OsStr::to_str)
                    .and_then(name_of_file)
                else {
                    continue;
                };
                if found.iter().any(|(n, _, _)| n == name) {
                    continue;
                }
                let info = load_path(&path).map(|p| p.info);
                found.push((name.to_owned(), path, info));
            }
        }
        found
    }
}

/// Loads one plugin file and checks it (the file itself first, see [`check_library`]; then ABI
/// and SDK version, `panic = "unwind"`).
pub fn load_path(path: &Path) -> Result<LoadedPlugin, PluginError> {
    check_library(path)?;
    let header = lib_header(path).map_err(|e| PluginError::Open {
        path: path.to_owned(),
        message: match &e {
            LibraryError::GetSymbolError { .. } => format!(
                "not a Swarm Arena plugin (no root module `{}` exported; a plugin's file keeps the name cargo gave it, lib<crate>.so)",
                symbol_of_path(path).unwrap_or_else(|| format!("{ROOT_SYMBOL_PREFIX}<crate>"))
            ),
            other => first_lines(&other.to_string(), 3),
        },
    })?;
    let plugin_sdk = header.version_strings().version.to_string();
    let incompatible = |details: String| PluginError::Incompatible {
        path: path.to_owned(),
        plugin_sdk: plugin_sdk.clone(),
        host_sdk: SDK_VERSION,
        details,
    };
    let module = header
        .init_root_module::<StrategyModRef>()
        .map_err(|e| match e {
            LibraryError::IncompatibleVersionNumber { .. } => incompatible(
                " (SDK versions are compatible only with the same major version, and for 0.x the same minor)"
                    .to_owned(),
            ),
            LibraryError::AbiInstability(err) => {
                let dump = err.to_string();
                if env::var_os(ABI_DEBUG_VAR).is_some() {
                    eprintln!("abi_stable's full report for {}:\n{dump}", path.display());
                }
                incompatible(abi_summary(&dump))
            }
            other => incompatible(format!("\n  {}", first_lines(&other.to_string(), 4))),
        })?;
    let info = (module.info())();
    if !info.panic_unwind {
        return Err(PluginError::PanicAbort {
            path: path.to_owned(),
            name: info.name.to_string(),
            version: info.version.to_string(),
            sdk: info.sdk_version.to_string(),
        });
    }

    Ok(LoadedPlugin {
        path: path.to_owned(),
        module,
        info,
    })
}

/// The root-module symbol a plugin file must export: [`ROOT_SYMBOL_PREFIX`] and the crate name,
/// which is the file name without the platform's prefix and suffix (`libstrategy_rush.so` →
/// `swarm_arena_strategy_root_strategy_rush`).
fn symbol_of_path(path: &Path) -> Option<String> {
    let file = path.file_name()?.to_str()?;
    let stem = file.strip_suffix(env::consts::DLL_SUFFIX).unwrap_or(file);
    let stem = stem.strip_prefix(env::consts::DLL_PREFIX).unwrap_or(stem);
    Some(root_symbol(stem))
}

/// Opens the library (leaked: plugins stay loaded for the life of the process) and finds its
/// root module: the crate-named symbol of [`plugins_sdk::export_strategy!`], or abi_stable's
/// fixed one that plugins of SDK 0.1 exported (they are then refused by the version check).
fn lib_header(path: &Path) -> Result<&'static LibHeader, LibraryError> {
    let raw = RawLibrary::load_at(path)?;
    let legacy = format!("{ROOT_MODULE_SYMBOL}\0");
    let named = symbol_of_path(path).map(|sym| format!("{sym}\0"));
    // SAFETY: the symbol, when present, is the `LibHeader` static that `export_strategy!` (or
    // abi_stable's own export) writes; `upgrade` checks its abi_stable header before anything
    // else is read from it.
    let found = match named.map(|n| unsafe { raw.get::<AbiHeaderRef>(n.as_bytes()) }) {
        Some(Ok(sym)) => *sym,
        _ => *unsafe { raw.get::<AbiHeaderRef>(legacy.as_bytes()) }?,
    };
    let lib = found.upgrade()?;
    std::mem::forget(raw);
    Ok(lib)
}

/// The non-empty lines of a message, at most `n`, joined.
fn first_lines(s: &str, n: usize) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .take(n)
        .collect::<Vec<_>>()
        .join(" ")
}

/// abi_stable's layout diagnosis reduced to its `Error:` lines (at most 5), each with the type it
/// is about, as an indented block. Set `ARENA_ABI_DEBUG=1` to see the full report.
pub fn abi_summary(dump: &str) -> String {
    let mut lines: Vec<String> = Vec::new();
    let mut expecting_type = false;
    let mut current_type: Option<&str> = None;
    let mut only_versions = true;
    for l in dump.lines().map(str::trim) {
        if l.starts_with("Layout of expected type:") {
            expecting_type = true;
        } else if expecting_type && let Some(t) = l.strip_prefix("type:") {
            current_type = Some(t.trim());
            expecting_type = false;
        } else if let Some(e) = l.strip_prefix("Error:") {
            only_versions &= e.contains("package version");
            let line = match current_type {
                Some(t) => format!("{t}: {e}"),
                None => e.to_owned(),
            };
            let line: String = line.chars().take(160).collect();
            if !lines.contains(&line) {
                lines.push(line);
            }
        }
    }
    if lines.is_empty() {
        return format!(
            " (type layouts differ; set {ABI_DEBUG_VAR}=1 for abi_stable's full report)"
        );
    }
    if only_versions {
        return " (SDK versions differ)".to_owned();
    }
    let total = lines.len();
    lines.truncate(5);
    let mut out = String::from(" (type layouts differ):");
    for l in &lines {
        out.push_str("\n    ");
        out.push_str(l);
    }
    if total > lines.len() {
        out.push_str(&format!("\n    … and {} more", total - lines.len()));
    }
    out.push_str(&format!(
        "\n  (set {ABI_DEBUG_VAR}=1 for abi_stable's full report)"
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_round_trip() {
        let f = file_name("rush");
        assert_eq!(name_of_file(&f), Some("rush"));
        assert_eq!(name_of_file("libother.so"), None);
    }

    #[test]
    fn unknown_name_lists_the_search_path_and_a_hint() {
        let host = PluginHost::with_search_path(vec![PathBuf::from("/nonexistent-dir")]);
        let e = host.resolve("nosuch").expect_err("not found");
        let msg = e.to_string();
        assert!(
            msg.contains("nosuch")
                && msg.contains("/nonexistent-dir")
                && msg.contains("arena plugins"),
            "{msg}"
        );
    }

    #[test]
    fn abi_summary_keeps_only_error_lines() {
        let dump = "Layout of expected type:\n  --- x\n  type:Command\nnoise\nError:a\n  Error:b\nlots of layout\nError:a\n";
        let s = abi_summary(dump);
        assert!(
            s.contains("Command: a") && s.contains("type layouts differ"),
            "{s}"
        );
        assert!(
            s.contains("Command: b")
                && !s.contains("noise")
                && s.matches("Command: a").count() == 1,
            "{s}"
        );
        let versions = abi_summary(
            "Error:incompatible package versions\nError:incompatible package versions\n",
        );
        assert_eq!(versions, " (SDK versions differ)");
    }
}
