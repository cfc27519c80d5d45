//! HRL decision time per team step (SPEC §6 "Ti."), averaged over whole windows: each iteration
//! is one `decide` call on the view with its step counter advanced by one, so every h-th call
//! runs the upper layer for every agent and refreshes the trajectory prediction (eq. 14–19),
//! the others run the lower layer only — the mean is the per-team-step cost of a match.
//! Instances: seed 1, SPEC parameters, the view of the first step (`first`) and of a mid-match
//! step where agents see each other (`engaged`, after 60 steps of both teams rushing).

use criterion::{Criterion, criterion_group, criterion_main};
use plugins_sdk::{Command, MatchInfo, RVec, Side, Strategy, TeamView};
use strategy_hrl::Hrl;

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
/// plugin rlib cannot be linked next to strategy-hrl).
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
    let mut g = c.benchmark_group("hrl_decide");
    for (name, scale, steps) in [
        ("V5/first", 5, 0),
        ("V9/first", 9, 0),
        ("V9/engaged", 9, 60),
        ("V20/first", 20, 0),
    ] {
        let (mi, view) = view_after(scale, steps);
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
