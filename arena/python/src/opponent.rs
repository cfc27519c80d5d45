//! Finding the opponent's plugin the way `arena` does: `plugin_dir` first (the `--plugin-dir`
//! of the command line), then the running executable's directory, then `ARENA_PLUGIN_PATH`.

use std::{path::Path, sync::Arc};

use arena_host::plugin::{PLUGIN_PATH_VAR, PluginError, PluginHost, StrategySource};

/// An opponent that cannot be used, with what to do about it.
#[derive(Debug, thiserror::Error)]
#[error(
    "{source}\n  hint (Python): pass plugin_dir=\"path/to/dir\" to swarm_arena.parallel_env / vector_env, or set {PLUGIN_PATH_VAR} to the directory holding the plugin (`cargo build --release -p strategy-<name>` puts it in target/release)"
)]
pub struct OpponentError {
    /// The host's own message.
    #[source]
    pub source: PluginError,
}

/// Loads the plugin `name` (or a path to a plugin library).
pub fn load(
    name: &str,
    plugin_dir: Option<&Path>,
) -> Result<Arc<dyn StrategySource>, OpponentError> {
    let mut host = PluginHost::default();
    if let Some(dir) = plugin_dir {
        host.prepend(dir.to_owned());
    }
    let plugin = host.load(name).map_err(|source| OpponentError { source })?;
    Ok(plugin)
}
