//! Helpers shared by the integration tests (`tests/it/`): locating the plugins that `cargo test`
//! built as dev-dependencies, and building entrants from them.

use std::{path::PathBuf, sync::Arc};

use arena_host::game::Entrant;

use arena_host::plugin::{PluginHost, StrategySource, load_path};

/// The directory holding the test executable (`target/<profile>/deps`), where cargo put the
/// cdylibs of the plugin dev-dependencies.
pub fn deps_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.parent().expect("exe has a parent").to_owned()
}

/// A host that searches the test executable's directory and the profile directory above it.
pub fn host() -> PluginHost {
    let deps = deps_dir();
    let mut dirs = vec![deps.clone()];
    if let Some(profile) = deps.parent() {
        dirs.push(profile.to_owned());
    }
    PluginHost::with_search_path(dirs)
}

/// The path of a dev-dependency plugin library by its crate library name (e.g. `mock_faulty`).
pub fn library_path(lib_name: &str) -> PathBuf {
    deps_dir().join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        lib_name,
        std::env::consts::DLL_SUFFIX
    ))
}

/// An entrant for a user-facing plugin loaded by name (`idle`, `rush`).
pub fn plugin(name: &str) -> Entrant {
    let p = host().load(name).unwrap_or_else(|e| panic!("{e}"));
    let source: Arc<dyn StrategySource> = p;
    Entrant::new(source)
}

/// An entrant for the test-only faulty plugin with the given configuration.
pub fn faulty(config: &str) -> Entrant {
    let p = load_path(&library_path("mock_faulty")).unwrap_or_else(|e| panic!("{e}"));
    Entrant {
        source: Arc::new(p),
        config: config.to_owned(),
    }
}
