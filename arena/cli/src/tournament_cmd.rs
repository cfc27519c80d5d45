//! `arena tournament`: plays a tournament configuration (or resumes an interrupted one) into a
//! directory, with a progress bar, and writes the report (report.md and report.html) at the end.

use std::{
    collections::BTreeSet,
    io::Write as _,
    path::{Path, PathBuf},
    process::ExitCode,
    sync::Arc,
    time::Instant,
};

use anyhow::{Context, Result, bail};
use arena_host::game::Entrant;
use arena_host::plugin::{PluginError, PluginHost, StrategySource};
use arena_results::{MatchRow, Outcome, files};
use arena_tournament::{
    Tournament, config, manifest,
    runner::{self, PoolError},
    schedule,
    store::Store,
};
use arena_world::World;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plugins_sdk::{MatchInfo, Side};

#[derive(Args, Debug)]
pub struct TournamentArgs {
    /// Tournament configuration (TOML; see docs/tournaments.md). Not used with --resume.
    #[arg(value_name = "CONFIG", required_unless_present = "resume")]
    config: Option<PathBuf>,
    /// Worker threads (default: the number of CPUs). Results do not depend on it.
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Output directory (default: `runs/<name>`). It must not hold results yet.
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Finish an interrupted tournament in DIR (its configuration is read from DIR).
    #[arg(long, value_name = "DIR", conflicts_with = "config")]
    resume: Option<PathBuf>,
    /// Leave out entrants whose plugin is not installed and play the rest.
    #[arg(long)]
    skip_missing: bool,
    /// Do not write the report at the end (`arena report DIR` writes it later).
    #[arg(long)]
    no_report: bool,
    /// Write report.md but not report.html (which re-plays a few matches for its viewers).
    #[arg(long, conflicts_with = "no_report")]
    no_html: bool,
    /// At most this many replay viewers in report.html (0: none).
    #[arg(long, value_name = "N", default_value_t = reports::highlights::DEFAULT_MAX_REPLAYS)]
    max_replays: usize,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// W/D/L per method, for the live line.
struct Tally {
    names: Vec<String>,
    counts: Vec<[u32; 3]>,
    gauntlet: bool,
}

impl Tally {
    fn new(t: &Tournament) -> Tally {
        let gauntlet = t.config.format == config::Format::Gauntlet;
        let names: Vec<String> = if gauntlet {
            t.config.candidates.clone()
        } else {
            t.entrant_names().iter().map(|s| (*s).to_owned()).collect()
        };
        Tally {
            counts: vec![[0; 3]; names.len()],
            names,
            gauntlet,
        }
    }

    fn add(&mut self, r: &MatchRow) {
        let mut bump = |name: &str, o: Outcome| {
            if let Some(i) = self.names.iter().position(|n| n == name) {
                self.counts[i][o as usize] += 1;
            }
        };
        bump(&r.entrant_a, r.outcome_a());
        if !self.gauntlet && r.entrant_a != r.entrant_b {
            bump(&r.entrant_b, r.outcome_b());
        }
    }

    fn line(&self) -> String {
        let parts: Vec<String> = self
            .names
            .iter()
            .zip(&self.counts)
            .map(|(n, [w, d, l])| format!("{n} {w}/{d}/{l}"))
            .collect();
        format!("W/D/L  {}", parts.join(" · "))
    }
}

/// An entrant whose plugin is not installed.
struct Missing {
    name: String,
    plugin: String,
    file: String,
}

/// Loads every entrant's plugin; returns the loaded ones (`None` where missing) and the missing.
fn load_entrants(
    host: &PluginHost,
    t: &Tournament,
) -> Result<(Vec<Option<Entrant>>, Vec<Missing>)> {
    let mut loaded = Vec::new();
    let mut missing = Vec::new();
    for e in &t.config.entrants {
        match host.load(&e.plugin) {
            Ok(p) => {
                let source: Arc<dyn StrategySource> = p;
                loaded.push(Some(Entrant {
                    source,
                    config: e.config_text(),
                }));
            }
            Err(PluginError::Open { path, .. }) if !path.exists() => {
                missing.push(Missing {
                    name: e.name.clone(),
                    plugin: e.plugin.clone(),
                    file: path.display().to_string(),
                });
                loaded.push(None);
            }
            Err(PluginError::NotFound { file, .. }) => {
                missing.push(Missing {
                    name: e.name.clone(),
                    plugin: e.plugin.clone(),
                    file,
                });
                loaded.push(None);
            }
            Err(err) => {
                return Err(err)
                    .with_context(|| format!("entrant `{}` (plugin `{}`)", e.name, e.plugin));
            }
        }
    }
    Ok((loaded, missing))
}

fn missing_message(missing: &[Missing], host: &PluginHost, total: usize) -> String {
    let list: Vec<String> = missing
        .iter()
        .map(|m| format!("  - `{}` needs plugin `{}` ({})", m.name, m.plugin, m.file))
        .collect();
    let searched: Vec<String> = host
        .search_path()
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    format!(
        "{} of {total} entrants have no plugin installed:\n{}\n  searched: {}",
        missing.len(),
        list.join("\n"),
        if searched.is_empty() {
            "(empty search path)".to_owned()
        } else {
            searched.join(", ")
        }
    )
}

/// Creates each entrant's strategy once, so that a bad plugin configuration stops the
/// tournament before it starts rather than forfeiting every match.
fn preflight(t: &Tournament, entrants: &[Entrant]) -> Result<()> {
    let scale = t.config.scales[0];
    let params = t.sweep[0].params;
    let seed = schedule::match_seed(t.instances[0], scale);
    let world = World::new(seed, scale, params).context("generating the first instance")?;
    let map = world.scenario.map_info(&params);
    for (c, e) in t.config.entrants.iter().zip(entrants) {
        let info = MatchInfo {
            scale,
            side: Side::Blue,
            seed,
            params,
            map: map.clone(),
            config: e.config.as_str().into(),
        };
        if let Err(msg) = e.source.create(&info) {
            bail!(
                "entrant `{}` (plugin `{}`) refused its configuration: {msg}\n  hint: fix `config` of this entrant in the tournament file",
                c.name,
                c.plugin
            );
        }
    }
    Ok(())
}

pub fn run(host: &PluginHost, args: TournamentArgs) -> Result<ExitCode> {
    let jobs = args
        .jobs
        .map(|j| j as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let (t, dir, entrants, mut store, mut mf, recovered) = match &args.resume {
        Some(dir) => {
            let t = config::load(&dir.join(files::CONFIG)).with_context(|| {
                format!("{} is not a tournament directory to resume", dir.display())
            })?;
            let mf = manifest::read(dir)?;
            let (loaded, missing) = load_entrants(host, &t)?;
            if !missing.is_empty() {
                bail!(
                    "cannot resume {}: {}\n  hint: install the plugins it was started with",
                    dir.display(),
                    missing_message(&missing, host, loaded.len())
                );
            }
            let entrants: Vec<Entrant> = loaded.into_iter().flatten().collect();
            for (now, then) in manifest::entrant_infos(&t, &entrants)
                .iter()
                .zip(&mf.entrants)
            {
                if now.version != then.version || now.config_hash != then.config_hash {
                    bail!(
                        "cannot resume {}: entrant `{}` is now {} {} (config {}), but the tournament started with {} (config {})\n  hint: results of different versions must not be mixed; start a new tournament",
                        dir.display(),
                        now.name,
                        now.plugin_name,
                        now.version,
                        now.config_hash,
                        then.version,
                        then.config_hash
                    );
                }
            }
            let (store, rec) = Store::resume(dir)?;
            if rec.torn_bytes > 0 || rec.dropped_rows > 0 || rec.dropped_faults > 0 {
                eprintln!(
                    "repaired {}: cut a torn line of {} bytes, dropped {} row(s) and {} fault record(s) of unfinished matches",
                    dir.display(),
                    rec.torn_bytes,
                    rec.dropped_rows,
                    rec.dropped_faults
                );
            }
            (t, dir.clone(), entrants, store, mf, rec.rows)
        }
        None => {
            let path = args.config.as_ref().context("a CONFIG file is needed")?;
            let mut t = config::load(path)?;
            let (loaded, missing) = load_entrants(host, &t)?;
            let mut skipped = Vec::new();
            if !missing.is_empty() {
                let msg = missing_message(&missing, host, loaded.len());
                if !args.skip_missing {
                    bail!(
                        "{msg}\n  hint: build or install them, or rerun with --skip-missing to play the other {} entrant(s)",
                        loaded.len() - missing.len()
                    );
                }
                eprintln!("{msg}\n  --skip-missing: playing without them");
                skipped = missing.iter().map(|m| m.name.clone()).collect();
                t = t
                    .without(&skipped)
                    .context("after leaving out the missing entrants")?;
            }
            let entrants: Vec<Entrant> = loaded.into_iter().flatten().collect();
            preflight(&t, &entrants)?;
            let dir = args
                .out
                .clone()
                .unwrap_or_else(|| Path::new("runs").join(&t.name));
            let store = Store::create(&dir)?;
            std::fs::write(dir.join(files::CONFIG), t.to_toml())
                .with_context(|| format!("writing {}", dir.join(files::CONFIG).display()))?;
            let total = schedule::schedule(&t).len();
            let mf = manifest::new_manifest(&t, &entrants, skipped, total);
            (t, dir, entrants, store, mf, Vec::new())
        }
    };

    let all = schedule::schedule(&t);
    let done: BTreeSet<&str> = recovered.iter().map(|r| r.match_id.as_str()).collect();
    let pending: Vec<_> = all
        .iter()
        .filter(|m| !done.contains(m.id.as_str()))
        .cloned()
        .collect();
    mf.matches_total = all.len();
    mf.sessions.push(manifest::session(jobs));
    manifest::write(&dir, &mf)?;

    let mut tally = Tally::new(&t);
    for r in &recovered {
        tally.add(r);
    }
    if !args.quiet {
        eprintln!(
            "{}: {} matches ({} done, {} to play) on {jobs} thread(s) → {}",
            t.name,
            all.len(),
            done.len(),
            pending.len(),
            dir.display()
        );
    }
    let pb = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(all.len() as u64), ProgressDrawTarget::stderr())
    };
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {wide_bar:.cyan/blue} {pos}/{len} ({per_sec}, ETA {eta})\n{msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_prefix(t.name.clone());
    pb.set_position(done.len() as u64);
    pb.reset_eta();
    pb.set_message(tally.line());

    let start = Instant::now();
    let mut played = 0usize;
    runner::play_all::<anyhow::Error>(&t, &entrants, &pending, jobs, |m, result| {
        let r = result.with_context(|| format!("match {} could not be played", m.id))?;
        let row = runner::row_of(&t, m, &r);
        store.append(&row, &runner::faults_of(&t, m, &r))?;
        tally.add(&row);
        played += 1;
        pb.inc(1);
        pb.set_message(tally.line());
        Ok(())
    })
    .map_err(|e| match e.downcast::<PoolError>() {
        Ok(p) => anyhow::Error::new(p),
        Err(e) => e,
    })?;
    store.sync()?;
    let secs = start.elapsed().as_secs_f64();
    if let Some(s) = mf.sessions.last_mut() {
        s.finished = Some(manifest::now());
        s.matches_played = played;
    }
    manifest::write(&dir, &mf)?;
    pb.finish_and_clear();
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: played {played} matches in {secs:.1} s ({:.1} matches/s); {} of {} in {}",
        t.name,
        if secs > 0.0 {
            played as f64 / secs
        } else {
            0.0
        },
        done.len() + played,
        all.len(),
        dir.join(files::MATCHES).display()
    )?;
    writeln!(out, "{}", tally.line())?;
    if !args.no_report {
        let summary = reports::write_report(&dir)?;
        writeln!(out, "report: {}", summary.report.display())?;
        if !args.no_html {
            out.flush()?;
            let (path, n) = super::report_cmd::write_html(
                host,
                &dir,
                &reports::ReportOptions::default(),
                args.max_replays,
            )?;
            writeln!(
                out,
                "html report with {n} replay viewer(s): {}",
                path.display()
            )?;
        }
    }
    out.flush()?;
    drop(out);
    // Exit at once: a strategy thread abandoned by the watchdog must not keep the process alive.
    std::process::exit(0)
}
