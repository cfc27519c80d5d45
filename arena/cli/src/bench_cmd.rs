//! `arena bench`: a short self-benchmark of this machine to size a tournament before it is
//! submitted to a cluster (docs/cluster.md): world steps/s at V5/V9/V20, matches/s and decision
//! time per strategy pair, and the 1 → N thread scaling of a batch of matches, with the machine
//! (CPU model, cores, memory) recorded. `--json` prints the same as one JSON object.
//!
//! Every measurement plays whole matches through the same code as a tournament
//! (`arena_host::game::play` on loaded plugins), each for about `--seconds` of wall time (at
//! least one match), so the default run takes about half a minute.

use std::{
    process::ExitCode,
    sync::Arc,
    time::{Duration, Instant},
};

use anyhow::{Context, Result};
use arena_host::{
    game::{Entrant, MatchSpec, play},
    plugin::{PluginHost, StrategySource},
};
use clap::Args;
use plugins_sdk::Params;
use serde::Serialize;

use crate::commands::outln;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Wall time of each measurement, seconds (at least one match each).
    #[arg(long, value_name = "S", default_value_t = 1.5)]
    seconds: f64,
    /// Strategies to measure against the reference `rush` (default: every installed plugin).
    #[arg(long, value_name = "PLUGIN", value_delimiter = ',')]
    plugins: Vec<String>,
    /// Threads to try for the scaling table (default: 1, 2, 4, … up to the CPUs).
    #[arg(long, value_name = "N", value_delimiter = ',')]
    threads: Vec<usize>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

/// The machine measured.
#[derive(Debug, Serialize)]
struct MachineInfo {
    hostname: String,
    cpu_model: String,
    cpus: usize,
    memory_gib: f64,
    os: String,
    arch: String,
}

/// World steps per second at one scale.
#[derive(Debug, Serialize)]
struct WorldRate {
    scale: u32,
    steps_per_s: f64,
    matches: usize,
}

/// One strategy pair at V9.
#[derive(Debug, Serialize)]
struct PairRate {
    blue: String,
    red: String,
    scale: u32,
    matches: usize,
    matches_per_s: f64,
    mean_steps: f64,
    /// Mean decision time per team-step of the blue strategy, s.
    blue_decide_s: f64,
    /// Of the red strategy, s.
    red_decide_s: f64,
}

/// Decision time of one plugin (as blue against rush at V9).
#[derive(Debug, Serialize)]
struct DecideTime {
    plugin: String,
    version: String,
    mean_s: f64,
    max_s: f64,
}

/// Matches/s of one batch on a number of threads.
#[derive(Debug, Serialize)]
struct ThreadRate {
    threads: usize,
    matches: usize,
    matches_per_s: f64,
    speedup: f64,
}

/// Everything `arena bench` measured.
#[derive(Debug, Serialize)]
struct Bench {
    arena_version: String,
    machine: MachineInfo,
    /// What the world-steps rows play.
    world_method: String,
    world: Vec<WorldRate>,
    pairs: Vec<PairRate>,
    decide: Vec<DecideTime>,
    /// Plugins left out of the pair and decide tables because every match they played was
    /// their fault (e.g. `mlp` without a model): name and the first fault's message.
    left_out: Vec<(String, String)>,
    threads: Vec<ThreadRate>,
    seconds_per_measurement: f64,
    elapsed_s: f64,
}

fn machine() -> MachineInfo {
    let m = arena_tournament::manifest::machine();
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let cpu_model = cpuinfo
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned());
    let memory_gib = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemTotal:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / (1024.0 * 1024.0));
    MachineInfo {
        hostname: m.hostname,
        cpu_model,
        cpus: m.cpus,
        memory_gib,
        os: m.os,
        arch: m.arch,
    }
}

fn entrant(host: &PluginHost, name: &str) -> Result<Entrant> {
    let p = host
        .load(name)
        .with_context(|| format!("loading plugin `{name}` for the benchmark"))?;
    let source: Arc<dyn StrategySource> = p;
    Ok(Entrant::new(source))
}

/// Plays matches of `blue` against `red` at `scale` with `params` (seeds 1, 2, …) for about
/// `secs` (at least one); returns the results and the wall time.
fn run_for(
    blue: &Entrant,
    red: &Entrant,
    scale: u32,
    params: Params,
    secs: f64,
) -> Result<(Vec<arena_host::game::MatchResult>, Duration)> {
    let start = Instant::now();
    let mut out = Vec::new();
    let mut seed = 1u64;
    while out.is_empty() || start.elapsed().as_secs_f64() < secs {
        let spec = MatchSpec {
            seed,
            scale,
            params,
            replay: None,
        };
        out.push(play(&spec, blue, red).context("a benchmark match could not be played")?);
        seed += 1;
    }
    Ok((out, start.elapsed()))
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// A small round robin of `rush` against itself at V9, as a tournament (for the thread
/// scaling, through the tournament runner).
fn scaling_tournament(matches: usize) -> Result<arena_tournament::Tournament> {
    let instances = matches.div_ceil(2).max(1);
    let text = format!(
        "name = \"bench\"\nformat = \"round-robin\"\nmirror = true\nscales = [9]\n[seeds.evaluation]\nstart = 1\ncount = {instances}\n[[entrants]]\nname = \"rush\"\nplugin = \"rush\"\n"
    );
    Ok(arena_tournament::config::parse(&text, "bench")?)
}

fn thread_levels(cpus: usize, asked: &[usize]) -> Vec<usize> {
    if !asked.is_empty() {
        return asked.iter().copied().filter(|&n| n > 0).collect();
    }
    let mut v = vec![1];
    while v.last().is_some_and(|&n| n * 2 <= cpus) {
        v.push(v[v.len() - 1] * 2);
    }
    if v.last() != Some(&cpus) {
        v.push(cpus);
    }
    v
}

pub fn run(host: &PluginHost, args: BenchArgs) -> Result<ExitCode> {
    let started = Instant::now();
    let secs = args.seconds.max(0.0);
    let machine = machine();
    let rush = entrant(host, "rush").context(
        "`arena bench` measures against the `rush` plugin; build it (cargo build --release -p strategy-rush) or point --plugin-dir at it",
    )?;
    if !args.json {
        eprintln!(
            "arena bench: {} ({} CPUs, {:.1} GiB), about {secs} s per measurement",
            machine.cpu_model, machine.cpus, machine.memory_gib
        );
    }

    // World steps/s: rush against rush with hit_probability = 0, so every match runs all
    // max_steps steps with everybody moving (two decide calls of rush per step included).
    let mut nohit = Params::default();
    nohit.hit_probability = 0.0;
    let mut world = Vec::new();
    for scale in [5u32, 9, 20] {
        let (rs, wall) = run_for(&rush, &rush, scale, nohit, secs)?;
        let steps: u64 = rs.iter().map(|r| u64::from(r.steps)).sum();
        world.push(WorldRate {
            scale,
            steps_per_s: steps as f64 / wall.as_secs_f64(),
            matches: rs.len(),
        });
    }

    // Pairs: each plugin against rush at V9 with SPEC's parameters.
    let names: Vec<String> = if args.plugins.is_empty() {
        host.discover()
            .into_iter()
            .filter(|(_, _, info)| info.is_ok())
            .map(|(n, _, _)| n)
            .collect()
    } else {
        args.plugins.clone()
    };
    let mut pairs = Vec::new();
    let mut decide = Vec::new();
    let mut left_out = Vec::new();
    for name in &names {
        let e = entrant(host, name)?;
        let (rs, wall) = run_for(&e, &rush, 9, Params::default(), secs)?;
        let own_fault = |r: &arena_host::result::MatchResult| {
            r.faults
                .iter()
                .find(|f| f.side == plugins_sdk::Side::Blue)
                .map(|f| f.message.clone())
        };
        if !rs.is_empty() && rs.iter().all(|r| own_fault(r).is_some()) {
            let why = own_fault(&rs[0]).unwrap_or_default();
            left_out.push((name.clone(), why));
            continue;
        }
        let info = e.source.info();
        pairs.push(PairRate {
            blue: name.clone(),
            red: "rush".to_owned(),
            scale: 9,
            matches: rs.len(),
            matches_per_s: rs.len() as f64 / wall.as_secs_f64(),
            mean_steps: mean(rs.iter().map(|r| f64::from(r.steps))),
            blue_decide_s: mean(rs.iter().map(|r| r.blue.decision.mean_s)),
            red_decide_s: mean(rs.iter().map(|r| r.red.decision.mean_s)),
        });
        decide.push(DecideTime {
            plugin: name.clone(),
            version: info.version.to_string(),
            mean_s: mean(rs.iter().map(|r| r.blue.decision.mean_s)),
            max_s: rs.iter().map(|r| r.blue.decision.max_s).fold(0.0, f64::max),
        });
    }

    // Thread scaling: the same batch of rush-against-rush V9 matches on 1 … N threads, through
    // the tournament runner. The batch is sized so that one thread takes about `secs`.
    let one = pairs
        .iter()
        .find(|p| p.blue == "rush")
        .map_or(20.0, |p| p.matches_per_s);
    let batch = ((one * secs) as usize).max(4);
    let t = scaling_tournament(batch)?;
    let matches = arena_tournament::schedule(&t);
    let entrants = vec![rush.clone()];
    let mut threads = Vec::new();
    let mut base = 0.0;
    for n in thread_levels(machine.cpus, &args.threads) {
        let clock = Instant::now();
        arena_tournament::runner::play_all::<anyhow::Error>(&t, &entrants, &matches, n, |_, r| {
            r.map(|_| ())
                .context("a benchmark match could not be played")
        })?;
        let rate = matches.len() as f64 / clock.elapsed().as_secs_f64();
        if n == 1 || base == 0.0 {
            base = rate;
        }
        threads.push(ThreadRate {
            threads: n,
            matches: matches.len(),
            matches_per_s: rate,
            speedup: rate / base,
        });
    }

    let bench = Bench {
        arena_version: arena_tournament::identity::ARENA_VERSION.to_owned(),
        machine,
        world_method: "rush vs rush, hit_probability = 0 (all max_steps steps, everybody moving; two rush decide calls per step included)".to_owned(),
        world,
        pairs,
        decide,
        left_out,
        threads,
        seconds_per_measurement: secs,
        elapsed_s: started.elapsed().as_secs_f64(),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&bench)?)?;
    } else {
        print_tables(&bench)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print_tables(b: &Bench) -> Result<()> {
    let m = &b.machine;
    outln!(
        "machine: {} — {} ({} CPUs, {:.1} GiB, {} {})",
        m.hostname,
        m.cpu_model,
        m.cpus,
        m.memory_gib,
        m.os,
        m.arch
    )?;
    outln!()?;
    outln!("world steps/s ({})", b.world_method)?;
    outln!("{:>6} {:>14} {:>8}", "scale", "steps/s", "matches")?;
    for w in &b.world {
        outln!(
            "{:>6} {:>14.0} {:>8}",
            format!("V{}", w.scale),
            w.steps_per_s,
            w.matches
        )?;
    }
    outln!()?;
    outln!("matches/s per strategy pair (V9, SPEC parameters, one thread)")?;
    outln!(
        "{:<20} {:<8} {:>10} {:>8} {:>10} {:>14}",
        "blue",
        "red",
        "matches/s",
        "matches",
        "mean steps",
        "blue decide"
    )?;
    for p in &b.pairs {
        outln!(
            "{:<20} {:<8} {:>10.2} {:>8} {:>10.0} {:>11.1} µs",
            p.blue,
            p.red,
            p.matches_per_s,
            p.matches,
            p.mean_steps,
            p.blue_decide_s * 1e6
        )?;
    }
    outln!()?;
    outln!("decide time per plugin (as blue against rush at V9, per team-step)")?;
    outln!(
        "{:<20} {:<10} {:>12} {:>12}",
        "plugin",
        "version",
        "mean",
        "max"
    )?;
    for d in &b.decide {
        outln!(
            "{:<20} {:<10} {:>9.1} µs {:>9.1} µs",
            d.plugin,
            d.version,
            d.mean_s * 1e6,
            d.max_s * 1e6
        )?;
    }
    outln!()?;
    for (name, why) in &b.left_out {
        outln!("left out: {name} (every match was its fault: {why})")?;
    }
    if !b.left_out.is_empty() {
        outln!()?;
    }
    outln!("thread scaling (rush vs rush V9, tournament runner)")?;
    outln!(
        "{:>8} {:>8} {:>10} {:>8}",
        "threads",
        "matches",
        "matches/s",
        "speedup"
    )?;
    for t in &b.threads {
        outln!(
            "{:>8} {:>8} {:>10.2} {:>7.2}×",
            t.threads,
            t.matches,
            t.matches_per_s,
            t.speedup
        )?;
    }
    outln!()?;
    outln!("took {:.1} s", b.elapsed_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_levels_double_up_to_the_cpus() {
        assert_eq!(thread_levels(1, &[]), [1]);
        assert_eq!(thread_levels(2, &[]), [1, 2]);
        assert_eq!(thread_levels(6, &[]), [1, 2, 4, 6]);
        assert_eq!(thread_levels(8, &[]), [1, 2, 4, 8]);
        assert_eq!(thread_levels(8, &[3, 0]), [3]);
    }
}
