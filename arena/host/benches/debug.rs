//! What the debug channel costs: whole V9 matches (300 steps, `hit_probability = 0` so nobody
//! falls and every step runs) through [`arena_host::game::play_with`], both sides in-process.
//!
//! Run with `cargo bench -p arena-host --bench debug` (numbers in `docs/performance.md`).
//!
//! - `debug_channel/rush_unwatched`: the `strategy-rush` crate, no replay or trace, so the host
//!   never asks for marks: the plain match.
//! - `debug_channel/rush_asked`: the same with `Extras::debug`: every step the host calls each
//!   side's `debug` through the ABI object, which rush does not implement (the SDK's default
//!   writes nothing).
//! - `debug_channel/labelled_unwatched`: [`Labelled`], a rush that remembers its targets and
//!   labels each command ("chase #3" and a line to the target), without anybody asking: what a
//!   labelling strategy costs when nobody watches.
//! - `debug_channel/labelled_asked`: the same, asked every step: the label text, the sink and the
//!   host's filtering.

use std::{hint::black_box, sync::Arc};

use arena_host::{
    game::{Entrant, Extras, MatchSpec, play_with},
    plugin::InProcess,
};
use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use plugins_sdk::{
    Command, DebugSink, EnemyInfo, MatchInfo, Params, RVec, Strategy, Task, TeamView, Vec2f,
};

/// Rush with debug marks: heads for the nearest enemy of the team intel, remembering it.
struct Labelled {
    speed: f32,
    centre: Vec2f,
    last: Vec<(u32, Vec2f, Option<EnemyInfo>)>,
}

impl Strategy for Labelled {
    const NAME: &'static str = "labelled";
    const VERSION: &'static str = "0.0.0";
    fn new(info: &MatchInfo) -> Result<Self, String> {
        Ok(Labelled {
            speed: info.params.max_speed,
            centre: Vec2f::new(0.5 * info.map.width, 0.5 * info.map.height),
            last: Vec::new(),
        })
    }
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.last.clear();
        for a in view.agents.iter() {
            let me = a.me.pos;
            let target = view
                .intel
                .iter()
                .min_by(|x, y| me.distance(x.pos).total_cmp(&me.distance(y.pos)))
                .copied();
            self.last.push((a.me.id, me, target));
            out.push(match target {
                Some(e) => Command::toward(a.me.id, me, e.pos, self.speed, Task::Chase),
                None => Command::toward(a.me.id, me, self.centre, self.speed, Task::Search),
            });
        }
        Ok(())
    }
    fn debug(&self, sink: &mut DebugSink) {
        for &(id, me, target) in &self.last {
            if let Some(e) = target {
                sink.label(id, format!("chase #{}", e.id))
                    .line(id, me, e.pos);
            }
        }
    }
}

fn debug_channel(c: &mut Criterion) {
    let rush = Entrant::new(Arc::new(InProcess::new::<strategy_rush::Rush>()));
    let labelled = Entrant::new(Arc::new(InProcess::new::<Labelled>()));
    let spec = MatchSpec {
        params: Params {
            hit_probability: 0.0,
            ..Params::default()
        },
        ..MatchSpec::new(1, 9)
    };
    let asked = || Extras {
        debug: true,
        ..Extras::default()
    };
    let mut g = c.benchmark_group("debug_channel");
    g.sampling_mode(SamplingMode::Flat).sample_size(20);
    for (name, entrant, ask) in [
        ("rush_unwatched", &rush, false),
        ("rush_asked", &rush, true),
        ("labelled_unwatched", &labelled, false),
        ("labelled_asked", &labelled, true),
    ] {
        let extras = || if ask { asked() } else { Extras::default() };
        let r = play_with(&spec, entrant, entrant, extras()).expect("match plays");
        assert_eq!(r.steps, spec.params.max_steps, "{name}");
        g.bench_function(name, |b| {
            b.iter(|| black_box(play_with(&spec, entrant, entrant, extras()).expect("plays")));
        });
    }
    g.finish();
}

criterion_group!(benches, debug_channel);
criterion_main!(benches);
