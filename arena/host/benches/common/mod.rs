//! What the benches share: finding a built plugin library.

use std::path::PathBuf;

use arena_host::plugin::file_name;

/// A built plugin: next to this executable (`target/<profile>/deps`), or in its parent
/// (`target/<profile>`).
pub fn plugin_file(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("path of the bench executable");
    let dir = exe.parent().expect("bench executable has a directory");
    let file = file_name(name);
    [Some(dir), dir.parent()]
        .into_iter()
        .flatten()
        .map(|d| d.join(&file))
        .find(|p| p.is_file())
        .unwrap_or_else(|| {
            panic!(
                "{file} not found in {} or its parent; build the strategy-{name} dev-dependency",
                dir.display()
            )
        })
}
