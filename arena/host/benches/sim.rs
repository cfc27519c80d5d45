//! Criterion benchmarks of the simulation core, the plugin boundary and whole matches.
//!
//! Run with `cargo bench -p arena-host --bench sim` (results and the machine they came from are in
//! `docs/performance.md`). Every instance uses seed [`SEED`] and SPEC's default parameters
//! unless a name says otherwise. Groups:
//!
//! - `world_step/V5`, `/V9`, `/V20`: one [`World::step`] with the idle strategy's commands
//!   (every living agent: speed 0, its own heading). Nobody moves, so this is the fixed cost of
//!   a step: command application, collision events, sector tests, rewards and the outcome.
//! - `world_step_moving/V9`, `/V20`: one [`World::step`] with the rush strategy's commands
//!   (every living agent at full speed toward the nearest enemy of the team intel, every living
//!   enemy under SPEC's global intel), so motion, obstacle shape casts, line-of-sight tests and
//!   shots are exercised. Rush has no obstacle avoidance, so most of its agents end up pressed
//!   against an obstacle and shape-cast into it every step (the share of cut moves is printed
//!   once per bench): close to the worst case for motion.
//! - `world_step_moving_open/V9`, `/V20`: the same on an instance without obstacles
//!   (`obstacles_min = obstacles_max = 0`): motion, wall cuts, contacts and combat without
//!   shape casts; agents meet in the middle, fight and are eliminated.
//! - `check_commands/V9`, `/V20`: [`World::check_commands`] of blue's rush commands on the
//!   first step (the host runs it once per side and step).
//! - `observe/V9`, `/V20`: [`World::observe`] for blue into a reused [`TeamView`], over the
//!   states of the `world_step_moving` matches (views hold allies and, once they meet, enemies).
//! - `boundary/*`: one `decide` call. `decide_idle_dylib` goes through the idle plugin loaded
//!   from its cdylib, `decide_idle_inprocess` through the same `sabi_trait` object created
//!   in-process by [`InProcess`], `decide_idle_direct` calls the Rust `Strategy::decide`
//!   directly (no vtable, no `catch_unwind`); all three get the V9 view of step 0 and write
//!   nine commands. `decide_empty` is a dylib call with an empty view (zero agents), the
//!   purest measure of the per-call overhead, and `decide_empty_direct` its direct baseline.
//! - `match/*`: a full match through [`arena_host::game::play`] with both sides the rush plugin
//!   loaded from its cdylib (two `observe`, two `decide`, two `check_commands` and one `step`
//!   per step): `rush_vs_rush_V9_300_nohit` sets `hit_probability = 0`, so nobody is
//!   eliminated and all 300 steps run; `rush_vs_rush_V9_default` and `rush_vs_rush_V20_default`
//!   use SPEC's parameters and end at an elimination or the step limit (steps and outcome are
//!   printed once).
//!
//! Live steps only: the step and observe benches first record one match of the strategy
//! against itself (its start, the commands of every step and the state before every step; the
//! strategies are the `strategy-idle` and `strategy-rush` crates, in-process) up to its
//! outcome, then replay it
//! from a clone of the start, starting over (untimed) when the recording ends, so no sample
//! is taken on a finished match. A run of consecutive steps (or observes) is timed as a whole,
//! so neither the timer, the command generation nor the restart is in the measurement.
//!
//! The plugins of `boundary/*_dylib` and `match/*` are the `strategy-idle` and `strategy-rush`
//! dev-dependencies' cdylibs, which cargo builds into `target/<profile>/deps` next to this
//! executable; they are looked up in the executable's directory, then its parent.

mod common;

use std::{
    hint::black_box,
    sync::Arc,
    time::{Duration, Instant},
};

use arena_host::{
    game::{Entrant, MatchSpec, play},
    plugin::{InProcess, LoadedPlugin, StrategySource, load_path},
};

use arena_world::{StepEvents, World, rng::strategy_seed};
use common::plugin_file;
use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, Params, RVec, Side, Strategy, StrategyBox, TeamView};

/// Seed of every instance.
const SEED: u64 = 1;

fn load_plugin(name: &str) -> LoadedPlugin {
    let path = plugin_file(name);
    load_path(&path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()))
}

fn new_world(scale: u32, params: Params) -> World {
    World::new(SEED, scale, params).expect("instance generates")
}

fn match_info(world: &World, side: Side) -> MatchInfo {
    MatchInfo {
        scale: world.scenario.scale,
        side,
        seed: strategy_seed(SEED, side),
        params: world.params,
        map: world.scenario.map_info(&world.params),
        config: "".into(),
    }
}

/// Which strategy commands both teams of a recorded match.
#[derive(Clone, Copy)]
enum Policy {
    /// [`strategy_idle::Idle`]: speed 0, own heading.
    Idle,
    /// [`strategy_rush::Rush`]: full speed toward the nearest enemy of the team intel.
    Rush,
}

/// Both teams of a match on `world`, each strategy created in-process with its side's
/// [`MatchInfo`] as the host creates it.
fn teams(world: &World, policy: Policy) -> [StrategyBox; 2] {
    let source = match policy {
        Policy::Idle => InProcess::new::<strategy_idle::Idle>(),
        Policy::Rush => InProcess::new::<strategy_rush::Rush>(),
    };
    [Side::Blue, Side::Red].map(|side| {
        source
            .create(&match_info(world, side))
            .expect("strategy creates")
    })
}

/// The commands of `side`'s strategy on the current state of `world`.
fn commands(world: &mut World, side: Side, team: &mut StrategyBox) -> Vec<Command> {
    let mut view = TeamView::default();
    world.observe(side, &mut view);
    let mut out = RVec::new();
    let r = team.decide(&view, &mut out);
    assert!(r.is_ok(), "{side:?} decides");
    out.to_vec()
}

/// One match from its start up to its outcome.
struct Recording {
    /// The world before the first step.
    start: World,
    /// The commands of every step, per side.
    cmds: Vec<[Vec<Command>; 2]>,
    /// The world before every step (`states[k]` is the state `cmds[k]` was computed from).
    states: Vec<World>,
    /// The world after the last step.
    end: World,
}

impl Recording {
    fn new(scale: u32, params: Params, policy: Policy) -> Recording {
        let start = new_world(scale, params);
        let mut world = start.clone();
        let mut teams = teams(&world, policy);
        let (mut cmds, mut states) = (Vec::new(), Vec::new());
        let mut events = StepEvents::default();
        while world.outcome.is_none() {
            let c =
                [Side::Blue, Side::Red].map(|s| commands(&mut world, s, &mut teams[s as usize]));
            for s in [Side::Blue, Side::Red] {
                world
                    .check_commands(s, &c[s as usize])
                    .expect("valid commands");
            }
            states.push(world.clone());
            world.step([&c[0], &c[1]], &mut events);
            cmds.push(c);
        }
        let r = Recording {
            start,
            cmds,
            states,
            end: world,
        };
        // Replaying the commands from the start reproduces the match (the benches rely on it).
        let mut w = r.start.clone();
        for c in &r.cmds {
            w.step([&c[0], &c[1]], &mut events);
        }
        assert!(w.agents == r.end.agents && w.outcome == r.end.outcome);
        r
    }

    /// Moves per step (agents alive after the step with a commanded speed > 0) and how many
    /// of them were cut short by a wall or an obstacle (displacement below the commanded one).
    fn motion_stats(&self) -> (f64, f64) {
        let (mut moves, mut cut) = (0usize, 0usize);
        for after in self.states.iter().skip(1).chain([&self.end]) {
            for a in after.agents.iter().flatten() {
                if a.alive && a.speed > 0.0 {
                    moves += 1;
                    cut += usize::from(a.vel.length() < a.speed * (1.0 - 1e-4));
                }
            }
        }
        let per = |n: usize| n as f64 / self.cmds.len() as f64;
        (per(moves), per(cut))
    }

    fn describe(&self, name: &str) {
        let (moves, cut) = self.motion_stats();
        eprintln!(
            "{name}: {} live steps ({:?}), {moves:.1} moves per step, {cut:.1} of them cut",
            self.cmds.len(),
            self.end.outcome.map(|o| (o.winner, o.reason)),
        );
    }
}

/// Times `iters` live steps replayed from `rec`, continuing at `*k` in `world`.
fn replay_steps(
    rec: &Recording,
    world: &mut World,
    k: &mut usize,
    events: &mut StepEvents,
    iters: u64,
) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters as usize;
    while left > 0 {
        if *k == rec.cmds.len() {
            *world = rec.start.clone();
            *k = 0;
        }
        let n = left.min(rec.cmds.len() - *k);
        let t0 = Instant::now();
        for c in &rec.cmds[*k..*k + n] {
            black_box(world.step([&c[0], &c[1]], events));
        }
        total += t0.elapsed();
        *k += n;
        left -= n;
    }
    total
}

fn world_step(c: &mut Criterion) {
    let params = Params::default();
    let open = Params {
        obstacles_min: 0,
        obstacles_max: 0,
        ..params
    };
    let cases: [(&str, Params, Policy, &[u32]); 3] = [
        ("world_step", params, Policy::Idle, &[5, 9, 20]),
        ("world_step_moving", params, Policy::Rush, &[9, 20]),
        ("world_step_moving_open", open, Policy::Rush, &[9, 20]),
    ];
    for (group, params, policy, scales) in cases {
        let mut g = c.benchmark_group(group);
        for &scale in scales {
            let rec = Recording::new(scale, params, policy);
            rec.describe(&format!("{group}/V{scale}"));
            g.bench_function(BenchmarkId::from_parameter(format!("V{scale}")), |b| {
                let (mut world, mut k) = (rec.start.clone(), 0);
                let mut events = StepEvents::default();
                b.iter_custom(|iters| replay_steps(&rec, &mut world, &mut k, &mut events, iters));
            });
        }
        g.finish();
    }
}

fn check_commands(c: &mut Criterion) {
    let mut g = c.benchmark_group("check_commands");
    for scale in [9, 20] {
        let mut world = new_world(scale, Params::default());
        let [mut blue, _] = teams(&world, Policy::Rush);
        let cmds = commands(&mut world, Side::Blue, &mut blue);
        assert_eq!(cmds.len(), scale as usize);
        g.bench_function(BenchmarkId::from_parameter(format!("V{scale}")), |b| {
            b.iter(|| world.check_commands(Side::Blue, black_box(&cmds)));
        });
    }
    g.finish();
}

fn observe(c: &mut Criterion) {
    let mut g = c.benchmark_group("observe");
    for scale in [9, 20] {
        let mut rec = Recording::new(scale, Params::default(), Policy::Rush);
        let mut view = TeamView::default();
        g.bench_function(BenchmarkId::from_parameter(format!("V{scale}")), |b| {
            let mut k = 0;
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut left = iters as usize;
                while left > 0 {
                    if k == rec.states.len() {
                        k = 0;
                    }
                    let n = left.min(rec.states.len() - k);
                    let t0 = Instant::now();
                    for w in &mut rec.states[k..k + n] {
                        w.observe(Side::Blue, black_box(&mut view));
                    }
                    total += t0.elapsed();
                    k += n;
                    left -= n;
                }
                total
            });
        });
    }
    g.finish();
}

fn boundary(c: &mut Criterion) {
    let mut world = new_world(9, Params::default());
    let info = match_info(&world, Side::Blue);
    let mut view = TeamView::default();
    world.observe(Side::Blue, &mut view);
    assert_eq!(view.agents.len(), 9);
    let empty = TeamView::default();

    let plugin = load_plugin("idle");
    let mut dylib = plugin.create(&info).expect("idle plugin creates");
    let mut inproc = InProcess::new::<strategy_idle::Idle>()
        .create(&info)
        .expect("in-process idle creates");
    let mut direct = <strategy_idle::Idle as Strategy>::new(&info).expect("idle creates");
    let mut out: RVec<Command> = RVec::with_capacity(64);

    // Each target is checked once up front (the benches may be filtered away).
    assert!(dylib.decide(&view, &mut out).is_ok() && out.len() == 9);
    out.clear();
    assert!(inproc.decide(&view, &mut out).is_ok() && out.len() == 9);
    out.clear();
    assert!(direct.decide(&view, &mut out).is_ok() && out.len() == 9);
    out.clear();
    assert!(dylib.decide(&empty, &mut out).is_ok() && out.is_empty());

    let mut g = c.benchmark_group("boundary");
    g.bench_function("decide_idle_dylib", |b| {
        b.iter(|| {
            out.clear();
            let r = dylib.decide(black_box(&view), &mut out);
            black_box(r)
        });
    });
    g.bench_function("decide_idle_inprocess", |b| {
        b.iter(|| {
            out.clear();
            let r = inproc.decide(black_box(&view), &mut out);
            black_box(r)
        });
    });
    g.bench_function("decide_idle_direct", |b| {
        b.iter(|| {
            out.clear();
            let r = direct.decide(black_box(&view), &mut out);
            black_box(r)
        });
    });
    g.bench_function("decide_empty", |b| {
        b.iter(|| {
            out.clear();
            let r = dylib.decide(black_box(&empty), &mut out);
            black_box(r)
        });
    });
    g.bench_function("decide_empty_direct", |b| {
        b.iter(|| {
            out.clear();
            let r = direct.decide(black_box(&empty), &mut out);
            black_box(r)
        });
    });
    g.finish();
}

fn matches(c: &mut Criterion) {
    let rush: Arc<dyn StrategySource> = Arc::new(load_plugin("rush"));
    let entrant = Entrant::new(rush);
    let nohit = Params {
        hit_probability: 0.0,
        ..Params::default()
    };
    let cases = [
        ("rush_vs_rush_V9_300_nohit", 9, nohit),
        ("rush_vs_rush_V9_default", 9, Params::default()),
        ("rush_vs_rush_V20_default", 20, Params::default()),
    ];
    let mut g = c.benchmark_group("match");
    g.sampling_mode(SamplingMode::Flat).sample_size(20);
    for (name, scale, params) in cases {
        let spec = MatchSpec {
            params,
            ..MatchSpec::new(SEED, scale)
        };
        let r = play(&spec, &entrant, &entrant).expect("match plays");
        assert!(r.faults.is_empty(), "{:?}", r.faults);
        if params.hit_probability == 0.0 {
            assert_eq!(r.steps, params.max_steps);
        }
        eprintln!(
            "match/{name}: {} steps, {:?} by {:?}, eliminations {}/{}",
            r.steps, r.winner, r.reason, r.blue.eliminations, r.red.eliminations
        );
        g.bench_function(name, |b| {
            b.iter(|| black_box(play(&spec, &entrant, &entrant).expect("match plays")));
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    world_step,
    check_commands,
    observe,
    boundary,
    matches
);
criterion_main!(benches);
