//! The `drl` plugin plays whole matches in-process: no faults, reproducible, and its
//! configuration can point it at other weights.

use std::sync::Arc;

use arena_host::game::{Entrant, MatchSpec, play};
use arena_host::plugin::InProcess;
use learning::maddpg::Actor;
use learning::mlp::HIDDEN;
use learning::obs::{OBS_DIM, OBS_LAYOUT_VERSION};
use learning::store::{Manifest, manifest_path, save_weights};
use plugins_sdk::{Command, MatchInfo, RVec, Strategy, Task, TeamView};
use strategy_drl::Drl;

/// Heads for the nearest intel enemy (rush's rule; a second plugin rlib cannot be linked here).
struct Toward;
impl Strategy for Toward {
    const NAME: &'static str = "toward";
    const VERSION: &'static str = "0";
    fn new(_: &MatchInfo) -> Result<Self, String> {
        Ok(Toward)
    }
    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        for a in view.agents.iter() {
            let t = view
                .intel
                .iter()
                .min_by(|x, y| {
                    x.pos
                        .distance(a.me.pos)
                        .total_cmp(&y.pos.distance(a.me.pos))
                })
                .map_or(a.me.pos, |e| e.pos);
            out.push(Command::toward(a.me.id, a.me.pos, t, 2.0, Task::Chase));
        }
        Ok(())
    }
}

fn drl(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<Drl>()),
        config: config.to_owned(),
    }
}

fn toward() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<Toward>()))
}

#[test]
fn plays_without_faults_and_reproducibly() {
    for scale in [5, 9, 12] {
        let spec = MatchSpec::new(3, scale);
        let a = play(&spec, &drl(""), &toward()).expect("match");
        assert!(a.faults.is_empty(), "V{scale}: {:?}", a.faults);
        assert!(a.steps > 0);
        let b = play(&spec, &drl(""), &toward()).expect("match");
        assert_eq!(
            (a.winner, a.steps, a.blue.eliminations),
            (b.winner, b.steps, b.blue.eliminations)
        );
    }
}

#[test]
fn configured_model_is_used_and_bad_configuration_is_refused() {
    let dir = tempfile::tempdir().expect("dir");
    let path = dir.path().join("other.safetensors");
    let actor = Actor::seeded(OBS_DIM, &HIDDEN, 77);
    save_weights(&actor.net, &path).expect("save");
    Manifest {
        algorithm: "maddpg".into(),
        network: "actor".into(),
        obs_layout_version: OBS_LAYOUT_VERSION,
        input_dim: OBS_DIM,
        hidden: HIDDEN.to_vec(),
        output_dim: 2,
        scale: 5,
        opponent: "none".into(),
        seed: 77,
        train_seeds: [0, 0],
        eval_seeds: [0, 0],
        episodes: 0,
        env_steps: 0,
        updates: 0,
        git_commit: "test".into(),
        wall_time_s: 0.0,
        command: "test".into(),
        eval_win_rate: None,
    }
    .write(&manifest_path(&path))
    .expect("manifest");
    let cfg = format!("model = {:?}", path.display().to_string());
    let spec = MatchSpec::new(4, 5);
    let custom = play(&spec, &drl(&cfg), &toward()).expect("match");
    assert!(custom.faults.is_empty(), "{:?}", custom.faults);

    let bad = play(&spec, &drl("modle = \"x\""), &toward()).expect("match");
    assert_eq!(bad.faults.len(), 1);
    assert!(
        bad.faults[0].message.contains("model"),
        "{}",
        bad.faults[0].message
    );
    let missing = play(
        &spec,
        &drl("model = \"/nonexistent/a.safetensors\""),
        &toward(),
    )
    .expect("match");
    assert!(
        missing.faults[0].message.contains("manifest"),
        "{}",
        missing.faults[0].message
    );
}
