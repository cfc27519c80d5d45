//! Criterion benchmarks of worker processes against in-process plugins: what a `decide` call and
//! a whole match cost when the strategy runs in a worker process.
//!
//! Run with `cargo bench -p arena-host --bench worker` (results in `docs/performance.md`). The
//! bench executable serves as its own worker: started with the argument `worker` it runs
//! [`arena_host::worker::serve`] instead of the benchmarks, as `arena worker` does.
//!
//! - `worker/decide_rush_V9_dylib` and `worker/decide_rush_V9_worker`: one `decide` of the rush
//!   plugin (loaded from its cdylib in this process, or in a worker process) on the blue V9 view
//!   of step 0 of seed 1, nine commands back; the difference is the per-call overhead of a
//!   worker (encoding the view, two pipe hops, decoding the commands).
//! - `worker/decide_empty_worker`: the same with an empty view (no agents): the protocol's
//!   floor.
//! - `worker/match_rush_vs_rush_V9_dylib` and `..._worker`: a whole V9 match of rush against
//!   rush (SPEC's parameters, seed 1) through [`arena_host::game::play_guarded`], both sides in
//!   process or both in worker processes.

mod common;

use std::{hint::black_box, sync::Arc};

use arena_host::{
    game::{Entrant, MatchSpec, play_guarded},
    plugin::{StrategySource, load_path},
    worker::{WORKER_SUBCOMMAND, WorkerConfig, WorkerSource},
};
use arena_world::{World, rng::strategy_seed};
use common::plugin_file;
use criterion::{Criterion, SamplingMode};
use plugins_sdk::{Command, MatchInfo, Params, RVec, Side, TeamView};

const SEED: u64 = 1;

fn worker_source(name: &str) -> WorkerSource {
    let exe = std::env::current_exe().expect("bench executable");
    WorkerSource::start(&plugin_file(name), WorkerConfig::new(exe)).expect("worker starts")
}

fn decide(c: &mut Criterion) {
    let mut world = World::new(SEED, 9, Params::default()).expect("instance");
    let info = MatchInfo {
        scale: 9,
        side: Side::Blue,
        seed: strategy_seed(SEED, Side::Blue),
        params: world.params,
        map: world.scenario.map_info(&world.params),
        config: "".into(),
    };
    let mut view = TeamView::default();
    world.observe(Side::Blue, &mut view);
    let empty = TeamView::default();
    let dylib_plugin = load_path(&plugin_file("rush")).expect("rush loads");
    let worker_plugin = worker_source("rush");
    let mut dylib = dylib_plugin.create(&info).expect("creates");
    let mut worker = worker_plugin.create(&info).expect("creates in the worker");
    let mut out: RVec<Command> = RVec::with_capacity(64);
    let mut again: RVec<Command> = RVec::with_capacity(64);
    assert!(dylib.decide(&view, &mut out).is_ok());
    assert!(worker.decide(&view, &mut again).is_ok());
    assert_eq!(out.len(), 9);
    assert_eq!(
        out, again,
        "the worker answers bit for bit what the dylib answers"
    );

    let mut g = c.benchmark_group("worker");
    g.bench_function("decide_rush_V9_dylib", |b| {
        b.iter(|| {
            out.clear();
            black_box(dylib.decide(black_box(&view), &mut out))
        });
    });
    g.bench_function("decide_rush_V9_worker", |b| {
        b.iter(|| {
            out.clear();
            black_box(worker.decide(black_box(&view), &mut out))
        });
    });
    g.bench_function("decide_empty_worker", |b| {
        b.iter(|| {
            out.clear();
            black_box(worker.decide(black_box(&empty), &mut out))
        });
    });
    g.finish();
}

fn matches(c: &mut Criterion) {
    let dylib: Arc<dyn StrategySource> =
        Arc::new(load_path(&plugin_file("rush")).expect("rush loads"));
    let worker: Arc<dyn StrategySource> = Arc::new(worker_source("rush"));
    let spec = MatchSpec::new(SEED, 9);
    let (d, w) = (Entrant::new(dylib), Entrant::new(worker));
    let a = play_guarded(&spec, &d, &d).expect("plays");
    let b = play_guarded(&spec, &w, &w).expect("plays");
    assert_eq!(
        (
            a.winner,
            a.reason,
            a.steps,
            a.blue.survivors,
            a.red.survivors
        ),
        (
            b.winner,
            b.reason,
            b.steps,
            b.blue.survivors,
            b.red.survivors
        )
    );
    eprintln!("match: {} steps, {:?} by {:?}", a.steps, a.winner, a.reason);
    let mut g = c.benchmark_group("worker");
    g.sampling_mode(SamplingMode::Flat).sample_size(20);
    g.bench_function("match_rush_vs_rush_V9_dylib", |b| {
        b.iter(|| black_box(play_guarded(&spec, &d, &d).expect("plays")));
    });
    g.bench_function("match_rush_vs_rush_V9_worker", |b| {
        b.iter(|| black_box(play_guarded(&spec, &w, &w).expect("plays")));
    });
    g.finish();
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some(WORKER_SUBCOMMAND) {
        arena_host::worker::serve();
    }
    let mut c = Criterion::default().configure_from_args();
    decide(&mut c);
    matches(&mut c);
    c.final_summary();
}
