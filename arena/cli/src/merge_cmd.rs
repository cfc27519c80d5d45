//! `arena merge OUT DIR...`: joins the directories of a tournament's shards into one tournament
//! directory (see [`arena_tournament::merge`]), and says which matches are missing.

use std::{path::PathBuf, process::ExitCode};

use anyhow::Result;
use clap::Args;

use crate::commands::outln;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The merged tournament directory to write (created; it must not hold results yet).
    #[arg(value_name = "OUT")]
    out: PathBuf,
    /// The shard directories (`arena tournament CONFIG --shard K/N --out DIR`).
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
}

/// How many missing match ids are listed.
const LIST_MISSING: usize = 5;

pub fn run(args: MergeArgs) -> Result<ExitCode> {
    let s = arena_tournament::merge::merge(&args.out, &args.dirs)?;
    outln!(
        "merged {} shard director{} of tournament {}: {} of {} matches → {}",
        s.shards,
        if s.shards == 1 { "y" } else { "ies" },
        s.tournament_id,
        s.rows,
        s.matches_total,
        s.out.display()
    )?;
    if !s.missing.is_empty() {
        let shown: Vec<&str> = s
            .missing
            .iter()
            .take(LIST_MISSING)
            .map(String::as_str)
            .collect();
        eprintln!(
            "{} match(es) missing (no shard recorded them), e.g. {}\n  hint: play them with `arena tournament --resume {}`",
            s.missing.len(),
            shown.join(", "),
            s.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
