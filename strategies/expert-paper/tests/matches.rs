//! `expert-paper` in whole matches, linked in-process (`arena_host::plugin::InProcess`): it plays
//! idle and rush at V3 and V9 without faults, a seed fixes the match, and a bad configuration is
//! a fault at creation that names the key.

use std::sync::Arc;

use arena_host::game::{Entrant, MatchSpec, play};
use arena_host::plugin::InProcess;
use arena_host::result::MatchResult;
use plugins_sdk::{Side, Winner};
use strategy_expert_paper::ExpertPaper;
use strategy_idle::Idle;
use strategy_rush::Rush;

fn paper(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<ExpertPaper>()),
        config: config.to_owned(),
    }
}

fn idle() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<Idle>()))
}

fn rush() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<Rush>()))
}

/// What a match decided, without its wall times.
fn outcome(r: &MatchResult) -> (Winner, u32, [u32; 2], [u32; 2], [u64; 2], [f64; 2]) {
    (
        r.winner,
        r.steps,
        [r.blue.survivors, r.red.survivors],
        [r.blue.eliminations, r.red.eliminations],
        [r.blue.collisions, r.red.collisions],
        [r.blue.re, r.red.re],
    )
}

#[test]
fn plays_idle_and_rush_at_v3_and_v9_without_faults() {
    for scale in [3, 9] {
        for (name, other) in [("idle", idle()), ("rush", rush())] {
            for config in ["", "mean_field = true"] {
                for seed in [11, 12] {
                    let spec = MatchSpec::new(seed, scale);
                    // Both colours.
                    for blue in [true, false] {
                        let r = if blue {
                            play(&spec, &paper(config), &other)
                        } else {
                            play(&spec, &other, &paper(config))
                        }
                        .expect("match runs");
                        assert!(
                            r.faults.is_empty(),
                            "V{scale} vs {name} ({config:?}, seed {seed}): {:?}",
                            r.faults
                        );
                        assert!(r.steps > 0);
                    }
                }
            }
        }
    }
}

#[test]
fn it_beats_idle() {
    // Not a strength claim (docs/baselines.md has those), only that the rule attacks: idle
    // never moves, so a team that chases it down wins these seeds.
    for seed in [21, 22, 23] {
        let r = play(&MatchSpec::new(seed, 5), &paper(""), &idle()).expect("match runs");
        assert_eq!(r.winner, Winner::Blue, "seed {seed}: {:?}", outcome(&r));
    }
}

#[test]
fn a_seed_fixes_the_match() {
    for config in ["", "mean_field = true"] {
        let spec = MatchSpec::new(31, 5);
        let a = play(&spec, &paper(config), &rush()).expect("match runs");
        let b = play(&spec, &paper(config), &rush()).expect("match runs");
        assert_eq!(outcome(&a), outcome(&b));
        let mirror = play(&spec, &paper(config), &paper(config)).expect("match runs");
        let again = play(&spec, &paper(config), &paper(config)).expect("match runs");
        assert_eq!(outcome(&mirror), outcome(&again));
    }
}

#[test]
fn a_bad_configuration_is_a_fault_at_creation_naming_the_key() {
    for (config, needle) in [
        ("mean_feld = true", "mean_feld"),
        ("mean_field = \"yes\"", "mean_field"),
        ("not toml", "invalid expert-paper configuration"),
    ] {
        let r = play(&MatchSpec::new(41, 3), &paper(config), &idle()).expect("match runs");
        assert_eq!(r.faults.len(), 1, "{config:?}: {:?}", r.faults);
        let f = &r.faults[0];
        assert_eq!(f.side, Side::Blue);
        assert_eq!(r.steps, 0);
        assert!(
            f.message.contains(needle) && f.message.contains("allowed key: mean_field"),
            "{config:?}: {}",
            f.message
        );
    }
}
