//! `arena check-plugin`: the conformance run of one plugin (see `arena_host::conformance`), printed as
//! a pass/fail table or as JSON; exit code 0 when nothing failed, 1 otherwise.

use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, Result, bail};
use arena_host::conformance::{self, CheckConfig, DEFAULT_OPPONENTS, Opponent};
use arena_host::plugin::{PluginError, PluginHost};
use arena_world::{Params, load_params};
use clap::Args;

use crate::commands::{outln, unless_stdout_closed};

#[derive(Args, Debug)]
pub struct CheckPluginArgs {
    /// The plugin: a name (`my-swarm`) or the path of its library
    /// (`target/release/libstrategy_my_swarm.so`).
    #[arg(value_name = "PATH_OR_NAME")]
    plugin: String,
    /// The plugin's own configuration: TOML text, or @FILE to read it from a file.
    #[arg(long, value_name = "TOML|@FILE", default_value = "")]
    config: String,
    /// TOML file overriding scenario parameters (any subset of SPEC's; see docs/rules.md).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Match seed used for every match of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Steps per match (default: the parameters' max_steps, 300 in SPEC).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    steps: Option<u32>,
    /// Scales to play, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "3,9,20",
          value_parser = clap::value_parser!(u32).range(1..=64))]
    scales: Vec<u32>,
    /// Print the report as one JSON object instead of a table.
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

fn opponents(host: &PluginHost) -> Result<Vec<Opponent>> {
    let mut out = Vec::new();
    let mut missing = Vec::new();
    for name in DEFAULT_OPPONENTS {
        match host.source(name) {
            Ok(source) => {
                out.push(Opponent {
                    name: name.to_owned(),
                    source,
                });
            }
            Err(e) => missing.push(format!("  {name}: {e}")),
        }
    }
    if !missing.is_empty() {
        bail!(
            "check-plugin plays against the baseline plugins {}, and some cannot be loaded:\n{}\n  hint: build them in the Swarm Arena checkout with `cargo build --release` (they land next to target/release/arena), or point --plugin-dir at the directory holding libstrategy_rush.so and libstrategy_idle.so",
            DEFAULT_OPPONENTS.join(" and "),
            missing.join("\n")
        );
    }
    Ok(out)
}

pub fn run(host: &PluginHost, args: CheckPluginArgs) -> Result<ExitCode> {
    let host = &crate::worker_cmd::host(host, &args.isolation)?;
    let mut params = match &args.params {
        Some(path) => load_params(path)?,
        None => Params::default(),
    };
    if let Some(steps) = args.steps {
        params.max_steps = steps;
    }
    let config = strategy_config(&args.config)?;
    let path = host.resolve(&args.plugin)?;
    let subject = match host.source(&path.to_string_lossy()) {
        Ok(p) => p,
        Err(e @ PluginError::Open { .. })
        | Err(e @ PluginError::Incompatible { .. })
        | Err(e @ PluginError::PanicAbort { .. })
        | Err(e @ PluginError::Worker { .. }) => {
            let check = conformance::load_failure(&path, &e.to_string());
            let printed = if args.json {
                let v = serde_json::json!({ "passed": false, "plugin": null, "checks": [check] });
                outln!("{}", serde_json::to_string_pretty(&v)?)
            } else {
                outln!(
                    "check  result  detail\nload   FAIL    {}\n\nFAIL: the plugin cannot be loaded, nothing else was checked",
                    check.detail
                )
            };
            // The exit code says the outcome even when the reader of stdout has gone.
            unless_stdout_closed(printed)?;
            return Ok(ExitCode::from(1));
        }
        Err(e) => return Err(e.into()),
    };
    let opponents = opponents(host)?;
    let cfg = CheckConfig {
        scales: args.scales,
        seed: args.seed,
        params,
        config,
    };
    let report = conformance::check(subject, &opponents, &cfg)?;
    if args.json {
        let mut v = serde_json::to_value(&report)?;
        if let Some(obj) = v.as_object_mut() {
            obj.insert("passed".to_owned(), report.passed().into());
        }
        unless_stdout_closed(outln!("{}", serde_json::to_string_pretty(&v)?))?;
    } else {
        unless_stdout_closed(outln!("{report}"))?;
    }
    // Exit at once: a strategy thread abandoned by the watchdog must not keep the process alive.
    std::process::exit(if report.passed() { 0 } else { 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(clap::Parser)]
    struct Wrap {
        #[command(flatten)]
        args: CheckPluginArgs,
    }

    #[test]
    fn default_scales_are_the_librarys() {
        use clap::Parser;
        let w = Wrap::try_parse_from(["check-plugin", "x"]).expect("parses");
        assert_eq!(
            w.args.scales,
            arena_host::conformance::DEFAULT_SCALES.to_vec()
        );
        let w = Wrap::try_parse_from(["check-plugin", "x", "--scales", "5,7"]).expect("parses");
        assert_eq!(w.args.scales, vec![5, 7]);
        assert!(Wrap::try_parse_from(["check-plugin", "x", "--scales", "0"]).is_err());
    }

    #[test]
    fn missing_baselines_are_named_with_a_hint() {
        let host = PluginHost::with_search_path(vec![PathBuf::from("/nonexistent-plugins")]);
        let Err(e) = opponents(&host) else {
            panic!("no plugins there")
        };
        let msg = format!("{e:#}");
        for part in [
            "rush:",
            "idle:",
            "/nonexistent-plugins",
            "--plugin-dir",
            "cargo build --release",
        ] {
            assert!(msg.contains(part), "{part} missing in: {msg}");
        }
    }
}
