//! DRL decision time per team step (SPEC §6 "Ti."): one `decide` call for the whole team —
//! encode every living agent's observation, run the shared actor once on the batch, decode the
//! commands. Instances: seed 1, SPEC parameters, the view of the first step (`first`) and of a
//! mid-match step where agents see each other (`engaged`, after 60 steps of both teams rushing).

use criterion::{Criterion, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, RVec, Side, Strategy, TeamView};
use strategy_drl::Drl;

fn view_after(scale: u32, steps: u32) -> (MatchInfo, TeamView) {
    let params = plugins_sdk::Params::default();
    let mut world = arena_world::World::new(1, scale, params).expect("instance");
    let map = world.scenario.map_info(&params);
    let mut views: [TeamView; 2] = Default::default();
    let mut out: [RVec<Command>; 2] = [RVec::new(), RVec::new()];
    let mut ev = arena_world::StepEvents::default();
    for _ in 0..steps {
        for s in [Side::Blue, Side::Red] {
            world.observe(s, &mut views[s as usize]);
            out[s as usize].clear();
            toward_nearest(&views[s as usize], &mut out[s as usize]);
        }
        world.step([&out[0], &out[1]], &mut ev);
    }
    world.observe(Side::Blue, &mut views[0]);
    (info(scale, Side::Blue, &map), views[0].clone())
}

/// Every agent heads for the nearest intel enemy at full speed (rush's rule, inline: a second
/// plugin rlib cannot be linked next to strategy-drl).
fn toward_nearest(view: &TeamView, out: &mut RVec<Command>) {
    for a in view.agents.iter() {
        let target = view
            .intel
            .iter()
            .min_by(|x, y| {
                x.pos
                    .distance(a.me.pos)
                    .total_cmp(&y.pos.distance(a.me.pos))
            })
            .map_or(a.me.pos, |e| e.pos);
        out.push(Command::toward(
            a.me.id,
            a.me.pos,
            target,
            2.0,
            plugins_sdk::Task::Chase,
        ));
    }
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
