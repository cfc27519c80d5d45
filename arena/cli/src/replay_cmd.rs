//! `arena replay`: turn a replay file into a self-contained HTML viewer, or into PNG/SVG
//! snapshots of chosen steps.

use crate::commands::outln;
use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result, bail};
use arena_host::replay::read_replay;
use arena_viewer::{self as viewer, SnapshotFormat, snapshot::SnapshotLayers};
use clap::{Args, ValueEnum};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Format {
    Png,
    Svg,
}

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// Replay file (JSON Lines) written by `arena match --replay FILE`.
    file: PathBuf,
    /// Where to write the HTML viewer [default: FILE with extension .html; none when only
    /// --frames is given].
    #[arg(long, value_name = "HTML")]
    out: Option<PathBuf>,
    /// Page title [default: "V<N> seed <S>: <blue> (blue) vs <red> (red)"].
    #[arg(long)]
    title: Option<String>,
    /// Write snapshots of these steps (comma-separated, `end` = last step), e.g. 0,50,100,end.
    #[arg(long, value_name = "STEPS")]
    frames: Option<String>,
    /// Image format of the snapshots.
    #[arg(long, value_enum, default_value = "png")]
    format: Format,
    /// Directory for the snapshots (created if missing).
    #[arg(long, value_name = "DIR", default_value = ".")]
    out_dir: PathBuf,
    /// Layers drawn on the snapshots, comma-separated, from: subgoals, trails, sectors, windows,
    /// covers, shots.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "subgoals,trails,sectors,shots"
    )]
    show: String,
}

/// Parses `0,50,end` against the replay's last step.
fn parse_steps(list: &str, last: u32) -> Result<Vec<u32>> {
    let steps = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s {
            "end" | "last" => Ok(last),
            n => n.parse::<u32>().with_context(|| {
                format!("--frames: {n:?} is not a step number; give e.g. --frames 0,50,end")
            }),
        })
        .collect::<Result<Vec<_>>>()?;
    if steps.is_empty() {
        bail!("--frames is empty; give e.g. --frames 0,50,end");
    }
    Ok(steps)
}

pub fn run(args: ReplayArgs) -> Result<ExitCode> {
    let replay = read_replay(&args.file)?;
    let Some(last) = replay.frames.last().map(|f| f.step) else {
        bail!("replay {} holds no frames", args.file.display());
    };
    let title = args
        .title
        .clone()
        .unwrap_or_else(|| viewer::default_title(&replay));
    let html_out = match (&args.out, &args.frames) {
        (Some(out), _) => Some(out.clone()),
        (None, None) => Some(args.file.with_extension("html")),
        (None, Some(_)) => None,
    };
    if let Some(out) = html_out {
        if out == args.file {
            bail!(
                "the viewer would overwrite the replay {}; give --out another file",
                out.display()
            );
        }
        let page = viewer::viewer_html(&replay, &title).context("encoding the replay")?;
        std::fs::write(&out, page)
            .with_context(|| format!("cannot write the viewer to {}", out.display()))?;
        outln!("viewer written to {}", out.display())?;
    }
    if let Some(list) = &args.frames {
        let steps = parse_steps(list, last)?;
        let layers = SnapshotLayers::parse(&args.show).context("--show")?;
        std::fs::create_dir_all(&args.out_dir)
            .with_context(|| format!("cannot create {}", args.out_dir.display()))?;
        let format = match args.format {
            Format::Png => SnapshotFormat::Png,
            Format::Svg => SnapshotFormat::Svg,
        };
        for path in viewer::write_snapshots(&replay, &steps, format, layers, &args.out_dir)? {
            outln!("snapshot written to {}", path.display())?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_parse_numbers_and_end() {
        assert_eq!(
            parse_steps("0, 50,end", 300).expect("valid"),
            vec![0, 50, 300]
        );
        let err = parse_steps("0,fifty", 300).expect_err("not a number");
        assert!(format!("{err:#}").contains("\"fifty\""), "{err:#}");
        assert!(parse_steps(" , ", 300).is_err());
    }
}
