//! `arena match`: one match, printed as a table or as one JSON object.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result, bail};
use arena_host::game::{Entrant, Extras, MatchResult, MatchSpec, TeamReport, play_guarded_with};
use arena_host::plugin::PluginHost;
use arena_world::{Params, load_params};
use clap::Args;

use crate::commands::outln;

#[derive(Args, Debug)]
pub struct MatchArgs {
    /// Blue strategy: a plugin name (`idle`, `rush`, …) or a path to a plugin library.
    #[arg(long)]
    blue: String,
    /// Red strategy: a plugin name or a path.
    #[arg(long)]
    red: String,
    /// Agents per team (the paper uses V3 … V20).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=64))]
    scale: u32,
    /// Match seed: fixes the instance and every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// TOML file overriding scenario parameters (any subset of SPEC's; see docs/rules.md).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Blue's own configuration: TOML text, or @FILE to read it from a file.
    #[arg(long, value_name = "TOML|@FILE", default_value = "")]
    blue_config: String,
    /// Red's own configuration: TOML text, or @FILE.
    #[arg(long, value_name = "TOML|@FILE", default_value = "")]
    red_config: String,
    /// Write the match's replay (JSON Lines) to this file.
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    /// Write what each strategy saw and answered at every step (its view, commands and debug
    /// marks) to this file, one JSON object per line (see docs/authoring-plugins.md).
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    isolation: crate::worker_cmd::IsolationArgs,
}

fn strategy_config(arg: &str) -> Result<String> {
    match arg.strip_prefix('@') {
        Some(path) => std::fs::read_to_string(path)
            .with_context(|| format!("cannot read strategy configuration {path}")),
        None => Ok(arg.to_owned()),
    }
}

fn entrant(host: &PluginHost, name: &str, config: &str) -> Result<Entrant> {
    let source = host.source(name)?;
    Ok(Entrant {
        source,
        config: strategy_config(config)?,
    })
}

pub fn run(host: &PluginHost, args: MatchArgs) -> Result<ExitCode> {
    let host = &crate::worker_cmd::host(host, &args.isolation)?;
    let params = match &args.config {
        Some(path) => load_params(path)?,
        None => Params::default(),
    };
    let blue = entrant(host, &args.blue, &args.blue_config).context("blue strategy")?;
    let red = entrant(host, &args.red, &args.red_config).context("red strategy")?;
    for (what, file) in [("replay", &args.replay), ("trace", &args.trace)] {
        if let Some(p) = file
            && let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty())
            && !dir.is_dir()
        {
            bail!("{what} directory {} does not exist", dir.display());
        }
    }
    let spec = MatchSpec {
        seed: args.seed,
        scale: args.scale,
        params,
        replay: args.replay.clone(),
    };
    let extras = Extras {
        trace: args.trace.clone(),
        ..Extras::default()
    };
    let result = play_guarded_with(&spec, &blue, &red, extras)?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&result)?)?;
    } else {
        print_table(&result, &params)?;
        if let Some(p) = &args.replay {
            outln!("replay written to {}", p.display())?;
        }
        if let Some(p) = &args.trace {
            outln!("trace written to {}", p.display())?;
        }
    }
    // Exit at once: a strategy thread abandoned by the watchdog must not keep the process alive.
    std::process::exit(0)
}

fn print_table(r: &MatchResult, params: &Params) -> Result<()> {
    let outcome = match r.winner.side() {
        None => "draw".to_owned(),
        Some(side) => format!("{} ({}) wins", side.as_str(), r.team(side).strategy.name),
    };
    outln!(
        "V{} seed {}: {} by {} after {} of {} steps",
        r.scale,
        r.seed,
        outcome,
        r.reason,
        r.steps,
        params.max_steps
    )?;
    outln!()?;
    // `kills`: enemy agents the team's shots eliminated; survivors show the team's own losses.
    outln!(
        "{:<5} {:<12} {:>9} {:>5} {:>9} {:>10} {:>11} {:>11} {:>11}",
        "team",
        "strategy",
        "survivors",
        "kills",
        "Re.",
        "collisions",
        "Ti. mean",
        "Ti. p99",
        "Ti. max"
    )?;
    for (side, t) in [("blue", &r.blue), ("red", &r.red)] {
        row(side, t, r.scale)?;
    }
    if r.faults.is_empty() {
        outln!("\nfaults: none")?;
    } else {
        outln!("\nfaults:")?;
        for f in &r.faults {
            outln!(
                "  {} ({}) at step {}: {:?}: {}",
                f.side.as_str(),
                f.strategy,
                f.step,
                f.kind,
                f.message
            )?;
        }
    }
    for (side, t) in [("blue", &r.blue), ("red", &r.red)] {
        if !t.real_time {
            outln!(
                "note: {side} is not real time (mean decision time over δt = {} s)",
                params.dt
            )?;
        }
    }
    Ok(())
}

fn row(side: &str, t: &TeamReport, n: u32) -> Result<()> {
    let us = |s: f64| format!("{:.1} µs", s * 1e6);
    outln!(
        "{:<5} {:<12} {:>9} {:>5} {:>9.2} {:>10} {:>11} {:>11} {:>11}",
        side,
        t.strategy.name,
        format!("{}/{}", t.survivors, n),
        t.eliminations,
        t.re,
        t.collisions,
        us(t.decision.mean_s),
        us(t.decision.p99_s),
        us(t.decision.max_s)
    )
}
