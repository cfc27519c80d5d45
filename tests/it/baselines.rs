//! The SPEC §8 baselines (`expert`, `heuristic`) loaded from their plugin libraries: they play
//! without faults at small and large scales and under every SPEC parameter variation (message
//! loss, sensor noise, local intel), are reproducible from the seed, and beat the naive
//! baselines on a few instances (their measured strength is in docs/baselines.md).

use arena_host::game::{MatchResult, MatchSpec, play};

use arena_tests::plugin;
use arena_world::combat::Winner;
use plugins_sdk::{IntelMode, Params, Side};

/// Every variation of SPEC §3 on its own, then all at once.
fn variations() -> Vec<(&'static str, Params)> {
    let base = Params::default();
    let mut loss = base;
    loss.message_loss = 0.3;
    let mut noise = base;
    noise.sensor_noise = 0.05;
    let mut local = base;
    local.intel = IntelMode::Local;
    let mut all = local;
    all.message_loss = 0.2;
    all.sensor_noise = 0.1;
    vec![
        ("default", base),
        ("message_loss", loss),
        ("sensor_noise", noise),
        ("local_intel", local),
        ("all", all),
    ]
}

fn assert_clean(r: &MatchResult, what: &str) {
    assert!(r.faults.is_empty(), "{what}: {:?}", r.faults);
    assert!(r.steps >= 1 && r.steps <= 300, "{what}: {} steps", r.steps);
    for t in [&r.blue, &r.red] {
        assert!(t.re.is_finite(), "{what}: Re. {}", t.re);
        assert!(t.survivors <= r.scale);
    }
}

#[test]
fn both_baselines_play_v3_and_v20_under_every_variation_without_faults() {
    let (expert, heuristic) = (plugin("expert"), plugin("heuristic"));
    for scale in [3, 20] {
        for (k, (name, params)) in variations().into_iter().enumerate() {
            let mut spec = MatchSpec::new(500 + k as u64, scale);
            spec.params = params;
            // Alternate colours so each plugin plays both sides across the variations.
            let (blue, red) = if k % 2 == 0 {
                (&expert, &heuristic)
            } else {
                (&heuristic, &expert)
            };
            let r = play(&spec, blue, red).expect("match runs");
            assert_clean(&r, &format!("V{scale} {name}"));
            assert_eq!(r.team(Side::Blue).strategy.name, blue.id().name);
        }
    }
}

#[test]
fn baselines_are_reproducible_from_the_seed() {
    let mut spec = MatchSpec::new(77, 5);
    spec.params.sensor_noise = 0.05;
    spec.params.message_loss = 0.1;
    let run = || {
        let r = play(&spec, &plugin("heuristic"), &plugin("expert")).expect("match runs");
        (
            r.winner,
            r.steps,
            r.blue.survivors,
            r.red.survivors,
            r.blue.re,
            r.red.re,
            r.blue.collisions,
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn baselines_beat_idle_on_a_few_instances() {
    // A small sample (the full table is in docs/baselines.md): each baseline must eliminate or
    // outlast a team that never moves on most instances, from either side.
    for name in ["expert", "heuristic"] {
        let mut wins = 0;
        for seed in 900..904u64 {
            let spec = MatchSpec::new(seed, 5);
            let r = play(&spec, &plugin(name), &plugin("idle")).expect("match runs");
            assert_clean(&r, name);
            wins += u32::from(r.winner == Winner::Blue);
            let r = play(&spec, &plugin("idle"), &plugin(name)).expect("match runs");
            assert_clean(&r, name);
            wins += u32::from(r.winner == Winner::Red);
        }
        assert!(wins >= 7, "{name} won only {wins} of 8 against idle");
    }
}
