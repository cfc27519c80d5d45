//! The `hrl` plugin plays whole matches in-process at the smallest and largest scales of the
//! paper (V3, V20) with its shipped models, HRL against HRL/FB: no faults, a finite Re. and
//! survivor counts in range, and the same seed gives the same match.

use std::sync::Arc;

use arena_host::game::{Entrant, MatchSpec, play};
use arena_host::plugin::InProcess;
use strategy_hrl::Hrl;

fn hrl(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<Hrl>()),
        config: config.to_owned(),
    }
}

#[test]
fn shipped_models_play_v3_and_v20_without_faults_and_reproducibly() {
    for scale in [3, 20] {
        let spec = MatchSpec::new(11, scale);
        let (blue, red) = (hrl(""), hrl("variant = \"hrl-fb\""));
        let a = play(&spec, &blue, &red).expect("match");
        assert!(a.faults.is_empty(), "V{scale}: {:?}", a.faults);
        assert!(a.steps > 0 && a.steps <= spec.params.max_steps);
        for t in [&a.blue, &a.red] {
            assert!(t.re.is_finite(), "V{scale}: Re. {}", t.re);
            assert!(t.survivors <= scale);
        }
        let b = play(&spec, &blue, &red).expect("match");
        assert_eq!(
            (a.winner, a.steps, a.blue.eliminations, a.red.eliminations),
            (b.winner, b.steps, b.blue.eliminations, b.red.eliminations),
            "V{scale}: same seed, same match"
        );
    }
}

/// `shield = true` is its own variant: it plays without faults, changes the match (its
/// replacements show), and a value that is not a boolean is refused by name.
#[test]
fn the_shielded_variant_plays_and_differs_and_a_bad_value_is_refused() {
    use plugins_sdk::Strategy;
    let spec = MatchSpec::new(11, 5);
    let rush = Entrant {
        source: Arc::new(InProcess::new::<strategy_rush::Rush>()),
        config: String::new(),
    };
    let plain = play(&spec, &hrl(""), &rush).expect("match");
    let shielded = play(&spec, &hrl("shield = true"), &rush).expect("match");
    assert!(shielded.faults.is_empty(), "{:?}", shielded.faults);
    assert_ne!(
        (plain.steps, plain.blue.eliminations, plain.red.eliminations),
        (
            shielded.steps,
            shielded.blue.eliminations,
            shielded.red.eliminations
        ),
        "the shield changed nothing in a whole V5 match against rush"
    );
    let info = plugins_sdk::MatchInfo {
        scale: 5,
        side: plugins_sdk::Side::Blue,
        seed: 1,
        params: Default::default(),
        map: plugins_sdk::MapInfo {
            width: 30.0,
            height: 20.0,
            rects: plugins_sdk::RVec::new(),
            circles: plugins_sdk::RVec::new(),
        },
        config: "shield = \"yes\"".into(),
    };
    let e = Hrl::new(&info).err().expect("refused");
    assert!(e.contains("shield"), "{e}");
}
