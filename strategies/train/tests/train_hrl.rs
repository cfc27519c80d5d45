//! The HRL cross-trainer: the reward assembly of HRL and HRL/FB, and a short seeded run is
//! reproducible, writes what it promises and resumes.

use arena_train::drl::opponent;
use arena_train::hrl::{HrlTrainConfig, train, upper_reward};
use learning::hrl::{LOWER_DIM, UPPER_DIM};
use learning::store::{Manifest, manifest_path};

fn short(dir: &std::path::Path, seed: u64) -> HrlTrainConfig {
    let mut cfg = HrlTrainConfig::new(3, dir.join("v3"));
    cfg.episodes = 2;
    cfg.instances = 2;
    cfg.eval_instances = 1;
    cfg.eval_every = 1;
    cfg.checkpoint_every = 1;
    cfg.seed = seed;
    cfg.update_every = 4;
    cfg.maddpg.warmup = 50;
    cfg.dqn.warmup = 10;
    cfg.params.max_steps = 100;
    cfg.opponent_names = vec!["rush".into()];
    cfg
}

fn named(name: &str) -> arena::game::Entrant {
    opponent(&arena::plugin::PluginHost::default(), name, String::new()).expect("opponent")
}

#[test]
fn the_feedback_term_is_in_hrl_and_not_in_hrl_fb() {
    assert_eq!(upper_reward(1.0, -0.25, true), 0.75);
    assert_eq!(upper_reward(1.0, -0.25, false), 1.0);
    assert_eq!(upper_reward(0.0, -0.5, false), 0.0);
}

#[test]
fn seeded_cross_training_is_deterministic_writes_its_outputs_and_resumes() {
    let (a, b) = (
        tempfile::tempdir().expect("dir"),
        tempfile::tempdir().expect("dir"),
    );
    let ra = train(&short(a.path(), 5), &[named("rush")]).expect("train a");
    let rb = train(&short(b.path(), 5), &[named("rush")]).expect("train b");
    assert!(
        ra.lower_updates > 0 && ra.upper_updates > 0,
        "both layers updated"
    );
    assert_eq!(ra.params, rb.params, "same seed, same weights");
    assert_eq!(ra.env_steps, rb.env_steps);

    let cfg = short(a.path(), 5);
    for (path, dim) in [(cfg.upper_path(), UPPER_DIM), (cfg.lower_path(), LOWER_DIM)] {
        assert!(path.exists(), "{} written", path.display());
        let m = Manifest::read(&manifest_path(&path)).expect("manifest");
        m.check_layout_dim(dim).expect("layout");
        assert_eq!((m.algorithm.as_str(), m.scale), ("hrl", 3));
    }
    assert_eq!(
        std::fs::read_to_string(cfg.curve_path())
            .expect("curve")
            .lines()
            .count(),
        1 + 2
    );
    let mut fb = short(b.path(), 5);
    fb.feedback = false;
    fb.out = b.path().join("fb");
    train(&fb, &[named("rush")]).expect("train fb");
    let m = Manifest::read(&manifest_path(&fb.upper_path())).expect("manifest");
    assert_eq!(m.algorithm, "hrl-fb");

    let mut more = short(a.path(), 5);
    more.episodes = 3;
    more.resume = true;
    let rr = train(&more, &[named("rush")]).expect("resume");
    assert!(rr.env_steps > ra.env_steps && rr.lower_updates > ra.lower_updates);
    assert_eq!(rr.curve.len(), 3);
}
