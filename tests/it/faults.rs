//! SPEC §7: every fault kind of a strategy becomes a recorded forfeit (which side, step,
//! message), and the match and the process go on.

use std::{
    sync::Arc,
    time::{Duration, Instant},
};

use arena_host::{
    game::{Entrant, MatchResult, MatchSpec, play, play_guarded},
    plugin::InProcess,
};

use arena_tests::{faulty, plugin};
use plugins_sdk::{
    Command, EndReason, FaultKind, MatchInfo, RVec, Side, Strategy, TeamView, Winner,
};

fn spec(seed: u64) -> MatchSpec {
    MatchSpec::new(seed, 5)
}

fn assert_forfeit(r: &MatchResult, side: Side, kind: FaultKind, step: u32) {
    assert_forfeit_by(r, side, kind, step, "faulty");
}

fn assert_forfeit_by(r: &MatchResult, side: Side, kind: FaultKind, step: u32, strategy: &str) {
    assert_eq!(r.reason, EndReason::Forfeit, "{r:?}");
    assert_eq!(r.winner, Winner::from_side(Some(side.other())));
    assert_eq!(r.faults.len(), 1, "{:?}", r.faults);
    let f = &r.faults[0];
    assert_eq!((f.side, f.kind, f.step), (side, kind, step), "{f:?}");
    assert_eq!(f.strategy, strategy);
    assert!(!f.message.is_empty());
}

#[test]
fn panic_is_a_forfeit_and_the_process_goes_on() {
    let r = play(
        &spec(1),
        &faulty("fault = \"panic\"\nat_step = 3"),
        &plugin("idle"),
    )
    .expect("match runs");
    assert_forfeit(&r, Side::Blue, FaultKind::Panic, 3);
    assert_eq!(
        r.faults[0].message, "panicked: faulty plugin panics at step 3",
        "the panic's own message, once"
    );
    assert_eq!(r.steps, 3);
    // The same plugin library keeps working in the same process.
    let again = play(&spec(2), &faulty("fault = \"none\""), &plugin("idle")).expect("match runs");
    assert!(again.faults.is_empty());
    assert_eq!(again.reason, EndReason::StepLimit);
}

#[test]
fn every_bad_answer_kind_is_recorded() {
    let cases = [
        ("error", FaultKind::Error),
        ("nan", FaultKind::NonFinite),
        ("wrong_count", FaultKind::WrongCount),
        ("wrong_id", FaultKind::WrongIds),
        ("duplicate_id", FaultKind::WrongIds),
    ];
    for (fault, kind) in cases {
        let cfg = format!("fault = \"{fault}\"\nat_step = 2");
        let r = play(&spec(3), &plugin("rush"), &faulty(&cfg)).expect("match runs");
        assert_forfeit(&r, Side::Red, kind, 2);
    }
}

#[test]
fn bad_configuration_is_a_forfeit_at_creation() {
    let r = play(&spec(4), &faulty("fault = \"bad_config\""), &plugin("idle")).expect("match runs");
    assert_forfeit(&r, Side::Blue, FaultKind::Error, 0);
    assert!(
        r.faults[0].message.contains("invalid configuration"),
        "{}",
        r.faults[0].message
    );
}

#[test]
fn both_sides_at_fault_is_a_draw() {
    let r = play(
        &spec(5),
        &faulty("fault = \"panic\""),
        &faulty("fault = \"nan\""),
    )
    .expect("match runs");
    assert_eq!((r.winner, r.reason), (Winner::Draw, EndReason::Forfeit));
    assert_eq!(r.faults.len(), 2);
}

#[test]
fn a_slow_call_over_the_hang_limit_is_a_fault() {
    let mut s = spec(6);
    s.params.hang_limit = 0.05;
    let r = play(
        &s,
        &faulty("fault = \"slow\"\nsleep_ms = 120\nat_step = 1"),
        &plugin("idle"),
    )
    .expect("match runs");
    assert_forfeit(&r, Side::Blue, FaultKind::Hang, 1);
}

#[test]
fn slow_but_under_the_limit_is_flagged_not_real_time() {
    let mut s = spec(7);
    s.params.max_steps = 3;
    let r = play(
        &s,
        &faulty("fault = \"slow\"\nsleep_ms = 120"),
        &plugin("idle"),
    )
    .expect("match runs");
    assert!(r.faults.is_empty(), "{:?}", r.faults);
    assert!(!r.blue.real_time, "mean {} s", r.blue.decision.mean_s);
    assert!(r.red.real_time);
    assert!(r.blue.decision.mean_s >= 0.12);
}

#[test]
fn a_hung_call_is_abandoned_by_the_watchdog() {
    let mut s = spec(8);
    s.params.hang_limit = 0.2;
    let t0 = Instant::now();
    let r = play_guarded(
        &s,
        &plugin("idle"),
        &faulty("fault = \"hang\"\nat_step = 4"),
    )
    .expect("match runs");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "watchdog took {:?}",
        t0.elapsed()
    );
    assert_forfeit(&r, Side::Red, FaultKind::Hang, 4);
    assert!(
        r.faults[0].message.contains("abandoned"),
        "{}",
        r.faults[0].message
    );
    // The next guarded match in this process is unaffected.
    let ok = play_guarded(&spec(9), &plugin("rush"), &plugin("idle")).expect("match runs");
    assert!(ok.faults.is_empty());
}

/// Fails on purpose, in-process, as its configuration says: `new_panics` panics in `new`,
/// `lies` returns an error whose text looks like a panic on the first step.
struct Pretender {
    lies: bool,
}

impl Strategy for Pretender {
    const NAME: &'static str = "pretender";
    const VERSION: &'static str = "0.0.0";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        match info.config.as_str() {
            "new_panics" => panic!("pretender cannot start"),
            other => Ok(Pretender {
                lies: other == "lies",
            }),
        }
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        if self.lies {
            return Err("panicked: not really, this is an ordinary error".to_owned());
        }
        out.extend(
            view.agents
                .iter()
                .map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)),
        );
        Ok(())
    }
}

fn pretender(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<Pretender>()),
        config: config.to_owned(),
    }
}

/// The kind crosses the boundary as a value, not read back from the message: an error whose
/// text starts like a panic is still an error.
#[test]
fn the_fault_kind_is_typed_not_read_from_the_message() {
    let r = play(&spec(10), &plugin("idle"), &pretender("lies")).expect("match runs");
    assert_forfeit_by(&r, Side::Red, FaultKind::Error, 0, "pretender");
    assert_eq!(
        r.faults[0].message,
        "panicked: not really, this is an ordinary error"
    );
}

#[test]
fn a_panic_in_new_is_a_panic_at_creation() {
    let r = play(&spec(11), &pretender("new_panics"), &plugin("idle")).expect("match runs");
    assert_forfeit_by(&r, Side::Blue, FaultKind::Panic, 0, "pretender");
    assert_eq!(
        r.faults[0].message,
        "could not create the strategy: panicked: pretender cannot start"
    );
    assert_eq!(r.steps, 0);
}
