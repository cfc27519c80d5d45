//! Playing a tournament's matches on a rayon pool. Each match is a pure function of its seed,
//! scale, parameters and strategies, so the results do not depend on the number of threads or
//! the order in which matches finish; only the wall-clock decision times differ.

use std::sync::{
    Arc,
    atomic::{AtomicBool, Ordering},
    mpsc,
};

use arena_results::{FaultRecord, MatchRow};

use arena_host::game::{Entrant, GameError, MatchResult, MatchSpec, play_guarded};

use crate::{ScheduledMatch, Tournament};

/// What a scheduled match plays (no replay): its seed, scale and sweep point's parameters.
pub fn match_spec(t: &Tournament, m: &ScheduledMatch) -> MatchSpec {
    MatchSpec {
        seed: m.seed,
        scale: m.scale,
        params: t.sweep[m.sweep].params,
        replay: None,
    }
}

/// Plays one scheduled match under the watchdog.
pub fn play_match(
    t: &Tournament,
    entrants: &[Entrant],
    m: &ScheduledMatch,
) -> Result<MatchResult, GameError> {
    let (blue, red) = m.sides();
    play_guarded(&match_spec(t, m), &entrants[blue], &entrants[red])
}

/// The CSV row of a played match, without the tournament id (the session stamps it).
pub fn row_of(t: &Tournament, m: &ScheduledMatch, r: &MatchResult) -> MatchRow {
    let names = t.entrant_names();
    let (blue, red) = m.sides();
    let faults =
        |side: plugins_sdk::Side| r.faults.iter().filter(|f| f.side == side).count() as u32;
    MatchRow {
        match_id: m.id.clone(),
        entrant_a: names[m.a].to_owned(),
        entrant_b: names[m.b].to_owned(),
        scale: m.scale,
        sweep: t.sweep[m.sweep].label.clone(),
        instance: m.instance,
        colour: m.colour,
        seed: m.seed,
        blue: names[blue].to_owned(),
        red: names[red].to_owned(),
        winner: r.winner,
        reason: r.reason,
        steps: r.steps,
        blue_survivors: r.blue.survivors,
        red_survivors: r.red.survivors,
        blue_eliminations: r.blue.eliminations,
        red_eliminations: r.red.eliminations,
        blue_re: r.blue.re,
        red_re: r.red.re,
        blue_collisions: r.blue.collisions,
        red_collisions: r.red.collisions,
        blue_faults: faults(plugins_sdk::Side::Blue),
        red_faults: faults(plugins_sdk::Side::Red),
        blue_calls: r.blue.decision.calls,
        red_calls: r.red.decision.calls,
        tournament: String::new(),
        blue_ti_mean_s: r.blue.decision.mean_s,
        red_ti_mean_s: r.red.decision.mean_s,
        blue_ti_max_s: r.blue.decision.max_s,
        red_ti_max_s: r.red.decision.max_s,
    }
}

/// The fault records of a played match.
pub fn faults_of(t: &Tournament, m: &ScheduledMatch, r: &MatchResult) -> Vec<FaultRecord> {
    let (blue, red) = m.sides();
    r.faults
        .iter()
        .map(|f| {
            let e = if f.side == plugins_sdk::Side::Blue {
                blue
            } else {
                red
            };
            FaultRecord {
                match_id: m.id.clone(),
                side: f.side.as_str().to_owned(),
                entrant: t.config.entrants[e].name.clone(),
                plugin: f.strategy.clone(),
                step: f.step,
                kind: f.kind,
                message: f.message.clone(),
            }
        })
        .collect()
}

/// A pool could not be built.
#[derive(Debug, thiserror::Error)]
#[error("cannot start {jobs} worker thread(s): {message}")]
pub struct PoolError {
    /// Threads asked for.
    pub jobs: usize,
    /// Why.
    pub message: String,
}

/// Plays `matches` on `jobs` threads, handing each result to `sink` on the calling thread as it
/// finishes (in completion order). Stops early when `sink` fails and returns its error.
pub fn play_all<E: From<PoolError>>(
    t: &Tournament,
    entrants: &[Entrant],
    matches: &[ScheduledMatch],
    jobs: usize,
    mut sink: impl FnMut(&ScheduledMatch, Result<MatchResult, GameError>) -> Result<(), E>,
) -> Result<(), E> {
    let jobs = jobs.max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("tournament-{i}"))
        .build()
        .map_err(|e| PoolError {
            jobs,
            message: e.to_string(),
        })?;
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::sync_channel::<(usize, Result<MatchResult, GameError>)>(jobs * 4);
    std::thread::scope(|scope| {
        let stop2 = stop.clone();
        scope.spawn(move || {
            use rayon::prelude::*;
            pool.install(|| {
                (0..matches.len())
                    .into_par_iter()
                    .for_each_with(tx, |tx, i| {
                        if stop2.load(Ordering::Relaxed) {
                            return;
                        }
                        let r = play_match(t, entrants, &matches[i]);
                        if tx.send((i, r)).is_err() {
                            stop2.store(true, Ordering::Relaxed);
                        }
                    });
            });
        });
        // `rx` moves into this closure, so an early return drops it and unblocks the workers.
        for (i, r) in rx {
            if let Err(e) = sink(&matches[i], r) {
                stop.store(true, Ordering::Relaxed);
                return Err(e);
            }
        }
        Ok(())
    })
}
