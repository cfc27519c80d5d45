//! `arena_host::conformance` (what `arena check-plugin` runs) on real plugin libraries: the baselines
//! pass, and the test-only `faulty` plugin fails with the fault named, whatever it does wrong.

use std::sync::Arc;

use arena_host::conformance::{CheckConfig, ConformanceReport, Opponent, Status, check};

use arena_host::plugin::{StrategySource, load_path};
use arena_tests::{host, library_path};

fn opponents() -> Vec<Opponent> {
    ["rush", "idle"]
        .into_iter()
        .map(|name| {
            let source: Arc<dyn StrategySource> =
                host().load(name).unwrap_or_else(|e| panic!("{e}"));
            Opponent {
                name: name.to_owned(),
                source,
            }
        })
        .collect()
}

fn short(config: &str, steps: u32, scales: &[u32]) -> CheckConfig {
    let mut cfg = CheckConfig::default();
    cfg.params.max_steps = steps;
    cfg.scales = scales.to_vec();
    cfg.config = config.to_owned();
    cfg
}

fn check_faulty(cfg: &CheckConfig) -> ConformanceReport {
    let faulty = load_path(&library_path("mock_faulty")).unwrap_or_else(|e| panic!("{e}"));
    check(Arc::new(faulty), &opponents(), cfg).expect("the run completes")
}

/// The match rows (not determinism, timing or behaviour).
fn match_rows(r: &ConformanceReport) -> Vec<&arena_host::conformance::Check> {
    r.checks
        .iter()
        .filter(|c| {
            c.name.contains(" vs ")
                && !c.name.contains("determinism")
                && !c.name.starts_with("behaviour")
        })
        .collect()
}

/// Every row passes, except that a decision-time row may warn for a reason of speed (a mean
/// over δt, a call over half the hang limit): that depends on how fast and how busy the machine
/// is, not on the plugin; and a behaviour row may warn (the baselines are naive on purpose).
fn assert_clean_but_for_timing(r: &ConformanceReport) {
    for c in &r.checks {
        let timing_warning = c.name.ends_with(" decision time")
            && c.status == Status::Warn
            && (c.detail.contains("not real time")
                || c.detail.contains("a slower machine may forfeit"));
        let behaviour_warning = c.name.starts_with("behaviour vs ") && c.status == Status::Warn;
        assert!(
            c.status == Status::Pass || timing_warning || behaviour_warning,
            "{} {}: {}\n{r}",
            c.name,
            c.status.as_str(),
            c.detail
        );
    }
}

#[test]
fn the_baselines_pass_at_every_default_scale() {
    for name in ["rush", "idle"] {
        let subject = host().load(name).unwrap_or_else(|e| panic!("{e}"));
        let r = check(subject, &opponents(), &CheckConfig::default()).expect("runs");
        assert!(r.passed(), "{r}");
        assert_clean_but_for_timing(&r);
        assert_eq!(r.plugin.name, name);
        assert!(r.plugin.path.as_ref().is_some_and(|p| p.is_file()));
        assert_eq!(match_rows(&r).len(), 3 * 4 + 1, "{r}");
        let vs_idle = r
            .checks
            .iter()
            .find(|c| c.name == "behaviour vs idle")
            .expect("behaviour row");
        // Idle never moves and nobody walks into its sector when its opponent is idle too.
        if name == "idle" {
            assert_eq!(vs_idle.status, Status::Warn, "{r}");
            assert!(vs_idle.detail.contains("never fired a shot"), "{r}");
        }
    }
}

#[test]
fn every_fault_kind_fails_the_check_with_its_kind_and_step() {
    let cases = [
        ("panic", "Panic"),
        ("error", "Error"),
        ("nan", "NonFinite"),
        ("wrong_count", "WrongCount"),
        ("wrong_id", "WrongIds"),
        ("duplicate_id", "WrongIds"),
    ];
    for (fault, kind) in cases {
        let mut cfg = short(&format!("fault = \"{fault}\"\nat_step = 2"), 10, &[3]);
        // Not a test of the hang limit: a panic's hook (a backtrace symbolised under
        // RUST_BACKTRACE=1 on a busy machine) may take longer than the default 1 s.
        cfg.params.hang_limit = 30.0;
        let r = check_faulty(&cfg);
        assert!(!r.passed(), "{fault}: {r}");
        let rows = match_rows(&r);
        assert_eq!(rows.len(), 5, "{r}");
        for c in rows {
            assert_eq!(c.status, Status::Fail, "{fault}: {c:?}");
            let want = format!("fault at step 2: {kind}");
            assert!(c.detail.contains(&want), "{fault}: {}", c.detail);
        }
        assert!(r.to_string().contains("FAIL: "), "{r}");
    }
}

#[test]
fn a_rejected_configuration_fails_at_creation() {
    let r = check_faulty(&short("fault = \"bad_config\"", 10, &[3]));
    assert!(!r.passed());
    // One row says so, once, and nothing is played.
    let failures: Vec<_> = r.failures().collect();
    assert_eq!(failures.len(), 1, "{r}");
    assert_eq!(failures[0].name, "config", "{r}");
    assert!(failures[0].detail.contains("invalid configuration"), "{r}");
    assert!(r.timing.is_empty(), "{r}");
}

#[test]
fn a_clean_configuration_of_the_same_plugin_passes() {
    // `fault = "none"` stands still: proves the failures above come from the configuration.
    let r = check_faulty(&short("fault = \"none\"", 10, &[3]));
    assert!(r.passed(), "{r}");
}

#[test]
fn slow_but_under_the_hang_limit_is_a_warning_not_a_failure() {
    let r = check_faulty(&short("fault = \"slow\"\nsleep_ms = 110", 2, &[3]));
    assert!(r.passed(), "{r}");
    let timing = r
        .checks
        .iter()
        .find(|c| c.name == "V3 decision time")
        .expect("timing row");
    assert_eq!(timing.status, Status::Warn, "{r}");
    assert!(timing.detail.contains("not real time"), "{}", timing.detail);
    assert!(r.timing[0].decision.mean_s >= 0.11);
}

#[test]
fn a_call_over_the_hang_limit_fails() {
    let mut cfg = short("fault = \"slow\"\nsleep_ms = 150\nat_step = 1", 3, &[3]);
    cfg.params.hang_limit = 0.1;
    let r = check_faulty(&cfg);
    assert!(!r.passed());
    for c in match_rows(&r) {
        assert!(c.detail.contains("fault at step 1: Hang"), "{}", c.detail);
    }
}
