//! Criterion benchmark of tournament throughput: matches per second at V9, rush against rush,
//! on 1 and 2 worker threads, through the same path `arena tournament` uses
//! ([`runner::play_all`]: rayon pool, watchdog thread per match, CSV row per result).
//!
//! Run with `cargo bench -p arena-tournament --bench tournament` (numbers in
//! `docs/performance.md`). One iteration plays [`INSTANCES`] instances × 2 colours = 16 matches
//! on SPEC's parameters; the throughput is reported in matches (elements) per second.

use std::{path::PathBuf, sync::Arc};

use arena_host::game::Entrant;

use arena_host::plugin::{StrategySource, file_name, load_path};

use arena_tournament::{config, runner, schedule};
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};

/// Instances per iteration.
const INSTANCES: u32 = 8;

fn plugin(name: &str) -> Entrant {
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe.parent().expect("parent").to_owned();
    let candidates: Vec<PathBuf> = [Some(deps.clone()), deps.parent().map(PathBuf::from)]
        .into_iter()
        .flatten()
        .map(|d| d.join(file_name(name)))
        .collect();
    let path = candidates
        .iter()
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("plugin {name} not built: {candidates:?}"));
    let p = load_path(path).unwrap_or_else(|e| panic!("{e}"));
    let source: Arc<dyn StrategySource> = Arc::new(p);
    Entrant::new(source)
}

fn bench(c: &mut Criterion) {
    let text = format!(
        r#"format = "round-robin"
scales = [9]
[seeds.evaluation]
start = 1
count = {INSTANCES}
[[entrants]]
name = "rush-a"
plugin = "rush"
[[entrants]]
name = "rush-b"
plugin = "rush"
"#
    );
    let t = config::parse(&text, "bench").expect("valid bench tournament");
    let matches = schedule::schedule(&t);
    let entrants = vec![plugin("rush"), plugin("rush")];
    let mut group = c.benchmark_group("tournament");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.throughput(Throughput::Elements(matches.len() as u64));
    for jobs in [1usize, 2] {
        group.bench_function(format!("rush_vs_rush_V9/jobs{jobs}"), |b| {
            b.iter(|| {
                let mut rows = 0usize;
                runner::play_all::<runner::PoolError>(&t, &entrants, &matches, jobs, |m, r| {
                    let r = r.expect("match plays");
                    let line = arena_tournament::store::csv_line(&runner::row_of(&t, m, &r));
                    rows += usize::from(!line.is_empty());
                    Ok(())
                })
                .expect("pool");
                assert_eq!(rows, matches.len());
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
