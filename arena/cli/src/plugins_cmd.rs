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
    // Columns sized to their widest entry; the description, of any length, comes last so that
    // it never pushes the path out of line.
    let rows: Vec<[String; 5]> = found
        .iter()
        .filter_map(|(_, path, info)| {
            let i = info.as_ref().ok()?;
            Some([
                i.name.to_string(),
                i.version.to_string(),
                i.sdk_version.to_string(),
                path.display().to_string(),
                i.description.to_string(),
            ])
        })
        .collect();
    let header = ["name", "version", "sdk", "path", "description"].map(str::to_owned);
    let mut width = [0usize; 4];
    for row in rows.iter().chain([&header]) {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |r: &[String; 5]| {
        format!(
            "{:<w0$}  {:<w1$}  {:<w2$}  {:<w3$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            w0 = width[0],
            w1 = width[1],
            w2 = width[2],
            w3 = width[3]
        )
        .trim_end()
        .to_owned()
    };
    outln!("{}", line(&header))?;
    for row in &rows {
        outln!("{}", line(row))?;
    }
    let mut bad = 0;
    for (name, _, info) in &found {
        if let Err(e) = info {
            bad += 1;
            outln!("{name:<w$}  REFUSED: {e}", w = width[0])?;
        }
    }
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
