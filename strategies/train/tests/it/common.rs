//! Helpers shared by the trainer tests.

use arena_host::game::Entrant;
use arena_train::common::RunConfig;
use arena_train::imitation::{FitStats, ImitationConfig};

/// `N` fresh temporary directories (removed when dropped).
pub fn tempdirs<const N: usize>() -> [tempfile::TempDir; N] {
    std::array::from_fn(|_| tempfile::tempdir().expect("dir"))
}

/// The opponent the trainers would play for `name` (`idle` and `rush` in-process).
pub fn named(name: &str) -> Entrant {
    arena_train::drl::opponent(
        &arena_host::plugin::PluginHost::default(),
        name,
        String::new(),
    )
    .unwrap_or_else(|e| panic!("opponent {name}: {e}"))
}

/// The learner's fit to the teacher after a short DAgger run (`after`) is less than half its
/// untrained start's (`before`), in heading (and under 20°) and in speed.
pub fn assert_cloned(before: &FitStats, after: &FitStats) {
    assert!(after.steps > 0 && before.steps > 0);
    assert!(
        after.heading_err_deg() < 0.5 * before.heading_err_deg() && after.heading_err_deg() < 20.0,
        "heading error {:.1}° untrained -> {:.1}° after DAgger",
        before.heading_err_deg(),
        after.heading_err_deg()
    );
    assert!(
        after.speed_err() < 0.5 * before.speed_err(),
        "speed error {:.3} -> {:.3} m/s",
        before.speed_err(),
        after.speed_err()
    );
}

/// The run of a short DAgger test: 8 episodes of at most 60 steps on 4 empty-field instances,
/// validation every 4 on one instance, an update every step, no checkpoints, the last networks
/// shipped.
pub fn short_dagger(run: &mut RunConfig) {
    run.params.max_steps = 60;
    run.params.obstacles_min = 0;
    run.params.obstacles_max = 0;
    run.episodes = 8;
    run.instances = 4;
    run.eval_instances = 1;
    run.eval_every = 4;
    run.checkpoint_every = 0;
    run.keep_best = false;
    run.update_every = 1;
}

/// Imitation of `rush` over all 8 DAgger episodes of [`short_dagger`], mini-batches of 32.
pub fn rush_teacher() -> ImitationConfig {
    let mut im = ImitationConfig::new("rush");
    im.dagger_episodes = 8;
    im.batch = 32;
    im
}
