//! HRL decision time per team step (SPEC §6 "Ti."), averaged over whole windows: each iteration
//! is one `decide` call on the view with its step counter advanced by one, so every h-th call
//! runs the upper layer for every agent and refreshes the trajectory prediction (eq. 14–19),
//! the others run the lower layer only — the mean is the per-team-step cost of a match.
//! Instances: seed 1, SPEC parameters, the view of the first step (`first`) and of a mid-match
//! step (`engaged`, after 60 steps of both teams played by the rush strategy, `strategy-rush`
//! in-process: the teams have met and the first agents have fallen; the counts are printed
//! once). The `/paper` cases play the paper recipe's networks (`models/hrl/paper-recipe`, its
//! 1.8 M-step V9 run) on the same views, without the team block and the focus subgoals of the
//! shipped clones.

use criterion::{Criterion, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, RVec, Side, Strategy, TeamView};
use strategy_hrl::Hrl;
use strategy_rush::Rush;

/// Blue's view after `steps` steps of rush against rush, and blue's match information.
fn view_after(scale: u32, steps: u32) -> (MatchInfo, TeamView) {
    let params = plugins_sdk::Params::default();
    let mut world = arena_world::World::new(1, scale, params).expect("instance");
    let map = world.scenario.map_info(&params);
    let mut rush = [Side::Blue, Side::Red].map(|s| Rush::new(&info(scale, s, &map)).expect("rush"));
    let mut views: [TeamView; 2] = Default::default();
    let mut out: [RVec<Command>; 2] = [RVec::new(), RVec::new()];
    let mut ev = arena_world::StepEvents::default();
    for _ in 0..steps {
        for s in [Side::Blue, Side::Red] {
            let i = s as usize;
            world.observe(s, &mut views[i]);
            out[i].clear();
            rush[i]
                .decide(&views[i], &mut out[i])
                .expect("rush decides");
        }
        world.step([&out[0], &out[1]], &mut ev);
    }
    world.observe(Side::Blue, &mut views[0]);
    let view = views[0].clone();
    if steps > 0 {
        let seen: usize = view.agents.iter().map(|a| a.enemies.len()).sum();
        eprintln!(
            "V{scale} after {steps} steps: {} blue and {} red agents alive, {seen} enemies in blue's windows",
            view.agents.len(),
            view.enemies_alive
        );
    }
    (info(scale, Side::Blue, &map), view)
}

fn info(scale: u32, side: Side, map: &plugins_sdk::MapInfo) -> MatchInfo {
    MatchInfo {
        scale,
        side,
        seed: 1,
        params: plugins_sdk::Params::default(),
        map: map.clone(),
        config: Default::default(),
    }
}

fn decide(c: &mut Criterion) {
    let mut g = c.benchmark_group("hrl_decide");
    // `paper`: the paper recipe's networks with their paper layout and subgoals, on the same
    // view: the cost of the team block and focus subgoals by difference.
    let paper = format!(
        "model = \"{}/../../models/hrl/paper-recipe\"",
        env!("CARGO_MANIFEST_DIR")
    );
    for (name, scale, steps, config) in [
        ("V5/first", 5, 0, ""),
        ("V9/first", 9, 0, ""),
        ("V9/first/paper", 9, 0, paper.as_str()),
        ("V9/engaged", 9, 60, ""),
        ("V9/engaged/paper", 9, 60, paper.as_str()),
        ("V20/first", 20, 0, ""),
    ] {
        let (mut mi, view) = view_after(scale, steps);
        mi.config = config.into();
        let mut hrl = Hrl::new(&mi).expect("hrl");
        let mut out = RVec::new();
        let mut v = view.clone();
        g.bench_function(name, |b| {
            b.iter(|| {
                v.step += 1;
                out.clear();
                hrl.decide(&v, &mut out).expect("decide");
                std::hint::black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, decide);
criterion_main!(benches);
