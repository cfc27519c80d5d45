//! `heuristic-paper` plays whole matches in-process: reproducible for a seed, no faults at V3
//! and V9 against idle and rush, and its configuration is checked at creation.

use std::sync::Arc;

use arena_host::game::{Entrant, MatchResult, MatchSpec, play};
use arena_host::plugin::InProcess;
use plugins_sdk::{MapInfo, MatchInfo, Params, RVec, Side, Strategy, TeamView};
use strategy_heuristic_paper::HeuristicPaper;

fn paper(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<HeuristicPaper>()),
        config: config.to_owned(),
    }
}

fn idle() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<strategy_idle::Idle>()))
}

fn rush() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<strategy_rush::Rush>()))
}

/// Everything of a result but the wall-clock decision times.
fn summary(r: &MatchResult) -> String {
    let team = |t: &arena_host::result::TeamReport| {
        format!(
            "{} {} {} {} {}",
            t.strategy.name, t.survivors, t.eliminations, t.re, t.collisions
        )
    };
    format!(
        "{:?} {:?} {} | {} | {}",
        r.winner,
        r.reason,
        r.steps,
        team(&r.blue),
        team(&r.red)
    )
}

#[test]
fn same_seed_same_match() {
    let spec = MatchSpec::new(11, 5);
    let a = play(&spec, &paper(""), &rush()).expect("match");
    let b = play(&spec, &paper(""), &rush()).expect("match");
    assert!(a.faults.is_empty(), "{:?}", a.faults);
    assert_eq!(summary(&a), summary(&b));
}

#[test]
fn plays_v3_and_v9_against_idle_and_rush_without_faults() {
    for scale in [3, 9] {
        for seed in [1, 2] {
            let spec = MatchSpec::new(seed, scale);
            for (name, other) in [("idle", idle()), ("rush", rush())] {
                let blue = play(&spec, &paper(""), &other).expect("match");
                assert!(
                    blue.faults.is_empty(),
                    "V{scale} vs {name}: {:?}",
                    blue.faults
                );
                let red = play(&spec, &other, &paper("")).expect("match");
                assert!(
                    red.faults.is_empty(),
                    "V{scale} {name} vs: {:?}",
                    red.faults
                );
                assert!(blue.steps > 0 && red.steps > 0);
            }
        }
    }
}

#[test]
fn a_configured_search_plays_and_a_bad_configuration_is_a_fault() {
    let spec = MatchSpec::new(4, 3);
    let r = play(
        &spec,
        &paper("population = 8\ngenerations = 3\nelite = 2"),
        &idle(),
    )
    .expect("match");
    assert!(r.faults.is_empty(), "{:?}", r.faults);
    let r = play(&spec, &paper("closing = 0.3"), &idle()).expect("match");
    assert_eq!(r.faults.len(), 1, "{:?}", r.faults);
    let msg = format!("{:?}", r.faults[0]);
    assert!(
        msg.contains("closing") && msg.contains("heuristic-paper"),
        "{msg}"
    );
}

#[test]
fn creation_refuses_unknown_keys_with_the_allowed_ones() {
    let info = MatchInfo {
        scale: 2,
        side: Side::Blue,
        seed: 1,
        params: Params::default(),
        map: MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        },
        config: "trap = 1".into(),
    };
    let e = HeuristicPaper::new(&info).err().expect("refused");
    assert!(
        e.contains("trap") && e.contains(strategy_heuristic_paper::KEYS),
        "{e}"
    );
    let mut ok = info.clone();
    ok.config = "".into();
    let mut s = HeuristicPaper::new(&ok).expect("empty config");
    let view = TeamView {
        step: 0,
        agents: RVec::new(),
        intel: RVec::new(),
        enemies_alive: 0,
    };
    let mut out = RVec::new();
    s.decide(&view, &mut out).expect("decides");
    assert!(out.is_empty());
}

/// Records the speed of every evolved move (task chase or escape) of the wrapped strategy.
static EVOLVED_SPEEDS: std::sync::Mutex<Vec<(String, f32)>> = std::sync::Mutex::new(Vec::new());

struct Recording {
    inner: HeuristicPaper,
    tag: String,
}

impl Strategy for Recording {
    const NAME: &'static str = "heuristic-paper-recording";
    const VERSION: &'static str = "0";
    const DESCRIPTION: &'static str = "heuristic-paper, recording its evolved moves' speeds";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        Ok(Recording {
            inner: HeuristicPaper::new(info)?,
            tag: info.config.to_string(),
        })
    }

    fn decide(
        &mut self,
        view: &TeamView,
        out: &mut RVec<plugins_sdk::Command>,
    ) -> Result<(), String> {
        self.inner.decide(view, out)?;
        let mut log = EVOLVED_SPEEDS.lock().expect("log");
        for c in out.iter() {
            if matches!(c.task, plugins_sdk::Task::Chase | plugins_sdk::Task::Escape) {
                log.push((self.tag.clone(), c.speed));
            }
        }
        Ok(())
    }
}

#[test]
fn evolved_moves_are_at_full_speed_unless_configured_otherwise() {
    let vmax = Params::default().max_speed;
    for (config, tag) in [("", ""), ("full_speed = false", "full_speed = false")] {
        let entrant = Entrant {
            source: Arc::new(InProcess::new::<Recording>()),
            config: config.to_owned(),
        };
        for seed in [1, 2, 3] {
            let r = play(&MatchSpec::new(seed, 5), &entrant, &rush()).expect("match");
            assert!(r.faults.is_empty(), "{:?}", r.faults);
        }
        let log = EVOLVED_SPEEDS.lock().expect("log");
        let speeds: Vec<f32> = log
            .iter()
            .filter(|(t, _)| t == tag)
            .map(|(_, s)| *s)
            .collect();
        assert!(
            speeds.len() > 20,
            "{config:?}: {} evolved moves",
            speeds.len()
        );
        let slow = speeds.iter().filter(|&&s| s < vmax - 1e-4).count();
        if config.is_empty() {
            assert_eq!(slow, 0, "default: every evolved move at {vmax} m/s");
        } else {
            assert!(slow > 0, "{config}: no evolved move below full speed");
        }
    }
}
