//! `arena plugins`: what the search path holds.

use std::process::ExitCode;

use anyhow::Result;
use arena_host::plugin::PluginHost;

use crate::commands::outln;

pub fn run(host: &PluginHost) -> Result<ExitCode> {
    let found = host.discover();
    outln!("search path:")?;
    for d in host.search_path() {
        outln!("  {}", d.display())?;
    }
    if found.is_empty() {
        outln!(
            "no plugins found (files named {} ...)",
            arena_host::plugin::file_name("NAME")
        )?;
        outln!("hint: build the workspace's plugins with `cargo build --release`")?;
        return Ok(ExitCode::SUCCESS);
    }
    outln!()?;
    outln!(
        "{:<12} {:<9} {:<9} {:<60} path",
        "name",
        "version",
        "sdk",
        "description"
    )?;
    let mut bad = 0;
    for (name, path, info) in found {
        match info {
            Ok(i) => outln!(
                "{:<12} {:<9} {:<9} {:<60} {}",
                i.name.as_str(),
                i.version.as_str(),
                i.sdk_version.as_str(),
                i.description.as_str(),
                path.display()
            )?,
            Err(e) => {
                bad += 1;
                outln!("{name:<12} REFUSED: {e}")?;
            }
        }
    }
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
