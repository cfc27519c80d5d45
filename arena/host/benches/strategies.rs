//! Criterion benchmarks of the baseline strategies' decide call (SPEC §8; the paper's Python
//! took 37 ms for Expert and 61 ms for Heuristic per team-step at V9).
//!
//! Run with `cargo bench -p arena-host --bench strategies` (results in `docs/performance.md`
//! and `docs/baselines.md`). Each bench plays live V9 matches on SPEC's parameters, seeds from
//! [`SEED`] on: the measured strategy plays blue against the other baseline as red (Expert
//! against Heuristic and the reverse), both loaded from their cdylibs as the arena plays them
//! (the plugin boundary adds a few nanoseconds per call, `boundary/*` in `sim.rs`). One
//! criterion iteration is one blue `decide` of a whole team-step on the current state; only that
//! call is timed, while observing, the red decision and the world step run untimed between
//! iterations, and a finished match restarts on the next seed (untimed). The samples thus cover
//! every phase of a match: approach, search, engagements and the thinned-out end.
//!
//! - `decide/expert_V9`, `decide/heuristic_V9`.

use std::{
    hint::black_box,
    path::PathBuf,
    time::{Duration, Instant},
};

use arena_host::plugin::{LoadedPlugin, StrategySource, file_name, load_path};

use arena_world::{StepEvents, World, rng::strategy_seed};
use criterion::{Criterion, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, Params, RVec, Side, StrategyBox, TeamView};

/// First seed of the benched matches.
const SEED: u64 = 4242;
/// Agents per team.
const SCALE: u32 = 9;

/// A built plugin next to this executable (`target/<profile>/deps`) or in its parent.
fn load_plugin(name: &str) -> LoadedPlugin {
    let exe = std::env::current_exe().expect("path of the bench executable");
    let dir = exe.parent().expect("bench executable has a directory");
    let file = file_name(name);
    let path: PathBuf = [Some(dir), dir.parent()]
        .into_iter()
        .flatten()
        .map(|d| d.join(&file))
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("{file} not found; build the strategy-{name} dev-dependency"));
    load_path(&path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()))
}

fn match_info(world: &World, side: Side) -> MatchInfo {
    MatchInfo {
        scale: world.scenario.scale,
        side,
        seed: strategy_seed(world.scenario.seed, side),
        params: world.params,
        map: world.scenario.map_info(&world.params),
        config: "".into(),
    }
}

/// A live match of `blue` (measured) against `red`.
struct Live<'a> {
    plugins: [&'a LoadedPlugin; 2],
    seed: u64,
    world: World,
    strategies: [StrategyBox; 2],
    views: [TeamView; 2],
    cmds: [RVec<Command>; 2],
    events: StepEvents,
}

impl<'a> Live<'a> {
    fn new(plugins: [&'a LoadedPlugin; 2], seed: u64) -> Self {
        let world = World::new(seed, SCALE, Params::default()).expect("instance");
        let strategies = [Side::Blue, Side::Red].map(|side| {
            plugins[side as usize]
                .create(&match_info(&world, side))
                .expect("strategy creates")
        });
        Live {
            plugins,
            seed,
            world,
            strategies,
            views: [TeamView::default(), TeamView::default()],
            cmds: [RVec::new(), RVec::new()],
            events: StepEvents::default(),
        }
    }

    /// Times one blue decide on the current state, then advances the match (untimed).
    fn timed_step(&mut self) -> Duration {
        if self.world.outcome.is_some() {
            *self = Live::new(self.plugins, self.seed + 1);
        }
        self.world.observe(Side::Blue, &mut self.views[0]);
        self.world.observe(Side::Red, &mut self.views[1]);
        self.cmds[0].clear();
        let t0 = Instant::now();
        let r = self.strategies[0].decide(black_box(&self.views[0]), &mut self.cmds[0]);
        let dt = t0.elapsed();
        assert!(r.is_ok(), "blue decides");
        self.cmds[1].clear();
        assert!(
            self.strategies[1]
                .decide(&self.views[1], &mut self.cmds[1])
                .is_ok(),
            "red decides"
        );
        self.world
            .check_commands(Side::Blue, &self.cmds[0])
            .expect("valid blue commands");
        let _ = self.world.step(
            [self.cmds[0].as_slice(), self.cmds[1].as_slice()],
            &mut self.events,
        );
        dt
    }
}

fn decide(c: &mut Criterion) {
    let mut g = c.benchmark_group("decide");
    let (expert_p, heuristic_p) = (load_plugin("expert"), load_plugin("heuristic"));
    let mut expert = Live::new([&expert_p, &heuristic_p], SEED);
    g.bench_function("expert_V9", |b| {
        b.iter_custom(|iters| (0..iters).map(|_| expert.timed_step()).sum())
    });
    let mut heuristic = Live::new([&heuristic_p, &expert_p], SEED);
    g.bench_function("heuristic_V9", |b| {
        b.iter_custom(|iters| (0..iters).map(|_| heuristic.timed_step()).sum())
    });
    g.finish();
}

criterion_group!(benches, decide);
criterion_main!(benches);
