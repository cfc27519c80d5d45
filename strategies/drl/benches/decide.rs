//! DRL decision time per team step (SPEC §6 "Ti."): one `decide` call for the whole team —
//! encode every living agent's observation, run the shared actor once on the batch, decode the
//! commands. Instances: seed 1, SPEC parameters, the view of the first step (`first`) and of a
//! mid-match step (`engaged`, after 60 steps of both teams played by the rush strategy,
//! `strategy-rush` in-process: the teams have met and the first agents have fallen; the counts
//! are printed once).

use criterion::{Criterion, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, RVec, Side, Strategy, TeamView};
use strategy_drl::Drl;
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
    let mut g = c.benchmark_group("drl_decide");
    for (name, scale, steps) in [
        ("V5/first", 5, 0),
        ("V9/first", 9, 0),
        ("V9/engaged", 9, 60),
        ("V20/first", 20, 0),
    ] {
        let (mi, view) = view_after(scale, steps);
        let mut drl = Drl::new(&mi).expect("drl");
        let mut out = RVec::new();
        g.bench_function(name, |b| {
            b.iter(|| {
                out.clear();
                drl.decide(&view, &mut out).expect("decide");
                std::hint::black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, decide);
criterion_main!(benches);
