//! The `drl` plugin plays whole matches in-process: no faults, reproducible, and its
//! configuration points it at other weights: the same weights from a file play the same match,
//! other weights other commands.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arena_host::game::{Entrant, MatchResult, MatchSpec, play};
use arena_host::plugin::InProcess;
use arena_host::replay::{Frame, FrameAgent, read_replay};
use learning::drl::{DrlFeatures, DrlGoal, DrlInput};
use learning::maddpg::Actor;
use learning::mlp::HIDDEN;
use learning::obs::{OBS_DIM, OBS_LAYOUT_VERSION};
use learning::store::{Manifest, manifest_path, save_weights};
use plugins_sdk::Side;
use strategy_drl::Drl;

fn drl(config: &str) -> Entrant {
    Entrant {
        source: Arc::new(InProcess::new::<Drl>()),
        config: config.to_owned(),
    }
}

/// The opponent: the rush strategy itself (`strategy-rush`, linked beside `strategy-drl` and
/// played in-process).
fn rush() -> Entrant {
    Entrant::new(Arc::new(InProcess::new::<strategy_rush::Rush>()))
}

#[test]
fn plays_without_faults_and_reproducibly() {
    for scale in [5, 9, 12] {
        let spec = MatchSpec::new(3, scale);
        let a = play(&spec, &drl(""), &rush()).expect("match");
        assert!(a.faults.is_empty(), "V{scale}: {:?}", a.faults);
        assert!(a.steps > 0);
        let b = play(&spec, &drl(""), &rush()).expect("match");
        assert_eq!(
            (a.winner, a.steps, a.blue.eliminations),
            (b.winner, b.steps, b.blue.eliminations)
        );
    }
}

/// Where the shipped models live (the plugin embeds them at build time).
fn shipped(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/drl")
        .join(file)
}

/// Copies a shipped model and its manifest into `dir` as `name.safetensors`/`name.json`.
fn copy_shipped(stem: &str, dir: &Path, name: &str) -> PathBuf {
    let to = dir.join(format!("{name}.safetensors"));
    std::fs::copy(shipped(&format!("{stem}.safetensors")), &to).expect("copy weights");
    std::fs::copy(shipped(&format!("{stem}.json")), manifest_path(&to)).expect("copy manifest");
    to
}

/// An untrained actor (seed 77) with a manifest that passes the layout check.
fn write_random(dir: &Path) -> PathBuf {
    write_random_with(dir, "random", None)
}

/// [`write_random`] as `name`, its manifest naming `goal` as the goal slot.
fn write_random_with(dir: &Path, name: &str, goal: Option<DrlGoal>) -> PathBuf {
    write_random_input(dir, name, goal, None, OBS_DIM)
}

/// An untrained actor `width` floats wide as `name`, its manifest naming `goal` and
/// `features`.
fn write_random_input(
    dir: &Path,
    name: &str,
    goal: Option<DrlGoal>,
    features: Option<DrlFeatures>,
    width: usize,
) -> PathBuf {
    let path = dir.join(format!("{name}.safetensors"));
    let actor = Actor::seeded(width, &HIDDEN, 77);
    save_weights(&actor.net, &path).expect("save");
    Manifest {
        algorithm: "maddpg".into(),
        network: "actor".into(),
        obs_layout_version: OBS_LAYOUT_VERSION,
        input_dim: width,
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
        drl_goal: goal,
        drl_features: features,
        drl_action: None,
        hrl_subgoals: None,
    }
    .write(&manifest_path(&path))
    .expect("manifest");
    path
}

fn model_config(path: &Path) -> String {
    format!("model = {:?}", path.display().to_string())
}

/// Plays drl (blue, configured with `config`) against rush at V5, seed 4, with a replay,
/// and returns the result and every frame: each agent's position, heading, commanded speed,
/// task and subgoal at every step, i.e. what drl's commands did.
fn match_frames(config: &str, replay: &Path) -> (MatchResult, Vec<Frame>) {
    let mut spec = MatchSpec::new(4, 5);
    spec.replay = Some(replay.to_owned());
    let result = play(&spec, &drl(config), &rush()).expect("match");
    assert!(result.faults.is_empty(), "{config}: {:?}", result.faults);
    let frames = read_replay(replay).expect("replay").frames;
    assert_eq!(frames.len(), result.steps as usize + 1, "{config}");
    (result, frames)
}

/// Blue's agents (drl's) in a frame.
fn blue(frame: &Frame) -> Vec<FrameAgent> {
    frame
        .agents
        .iter()
        .copied()
        .filter(|a| a.side == Side::Blue)
        .collect()
}

#[test]
fn configured_model_is_used() {
    let dir = tempfile::tempdir().expect("dir");
    let replay = |name: &str| dir.path().join(format!("{name}.jsonl"));
    let (shipped_v5, shipped_frames) = match_frames("", &replay("shipped"));

    // A copy of the shipped V5 model, configured by path, plays exactly like the embedded one,
    // and the same configured model plays the same match twice.
    let same = model_config(&copy_shipped("v5", dir.path(), "same"));
    let (copy, copy_frames) = match_frames(&same, &replay("copy"));
    assert_eq!(
        copy_frames, shipped_frames,
        "the shipped V5 weights from a file"
    );
    assert_eq!(
        (copy.winner, copy.steps, copy.blue.re),
        (shipped_v5.winner, shipped_v5.steps, shipped_v5.blue.re)
    );
    let (_, again) = match_frames(&same, &replay("again"));
    assert_eq!(again, copy_frames, "same model, same match");

    // Other weights change drl's very first commands (the frame after step 1 holds the
    // commanded speed and heading of every agent), so the configuration is what plays.
    let others = [
        // (v7 and v9 ship copies of v5; its first distillation round is another network.)
        (
            "the V5 model's first round",
            copy_shipped("round1/v5", dir.path(), "round1"),
        ),
        ("an untrained actor", write_random(dir.path())),
    ];
    let mut seen = vec![blue(&shipped_frames[1])];
    for (what, path) in others {
        let (_, frames) = match_frames(&model_config(&path), &replay("other"));
        assert_ne!(
            frames, shipped_frames,
            "{what}: the same match as the shipped V5"
        );
        let first = blue(&frames[1]);
        assert!(
            !seen.contains(&first),
            "{what} commanded what another model did at step 1: {first:?}"
        );
        seen.push(first);
    }
}

#[test]
fn manifest_goal_slot_is_what_plays() {
    let dir = tempfile::tempdir().expect("dir");
    let replay = |name: &str| dir.path().join(format!("{name}.jsonl"));
    let play_goal = |name: &str, goal| {
        let path = write_random_with(dir.path(), name, goal);
        match_frames(&model_config(&path), &replay(name)).1
    };
    // Without `drl_goal` the manifest means the paper's goal slot.
    let absent = play_goal("absent", None);
    let enemy = play_goal("enemy", Some(DrlGoal::Enemy));
    assert_eq!(absent, enemy, "no drl_goal = enemy");
    // The same weights fed the planner's waypoint instead play another match (seed 4's map has
    // obstacles between the teams).
    let waypoint = play_goal("waypoint", Some(DrlGoal::Waypoint));
    assert_ne!(waypoint, enemy, "the goal slot the manifest names is used");
}

#[test]
fn manifest_feature_set_is_what_plays() {
    let dir = tempfile::tempdir().expect("dir");
    let replay = |name: &str| dir.path().join(format!("{name}.jsonl"));
    let team = DrlInput {
        features: DrlFeatures::Team,
        ..DrlInput::default()
    };
    let wide = write_random_input(
        dir.path(),
        "team",
        None,
        Some(DrlFeatures::Team),
        team.obs_dim(),
    );
    let (_, frames) = match_frames(&model_config(&wide), &replay("team"));
    let base = match_frames(&model_config(&write_random(dir.path())), &replay("base")).1;
    assert_ne!(frames, base, "a team-features actor plays its own match");
    // A manifest naming the team features beside base-wide weights is refused, naming both
    // widths.
    let wrong = write_random_input(dir.path(), "wrong", None, Some(DrlFeatures::Team), OBS_DIM);
    let spec = MatchSpec::new(4, 5);
    let bad = play(&spec, &drl(&model_config(&wrong)), &rush()).expect("match");
    assert_eq!(bad.faults.len(), 1);
    let msg = &bad.faults[0].message;
    assert!(
        msg.contains(&OBS_DIM.to_string()) && msg.contains(&team.obs_dim().to_string()),
        "{msg}"
    );
}

#[test]
fn bad_configuration_is_refused() {
    let spec = MatchSpec::new(4, 5);
    let bad = play(&spec, &drl("modle = \"x\""), &rush()).expect("match");
    assert_eq!(bad.faults.len(), 1);
    assert!(
        bad.faults[0].message.contains("model"),
        "{}",
        bad.faults[0].message
    );
    let missing = play(
        &spec,
        &drl("model = \"/nonexistent/a.safetensors\""),
        &rush(),
    )
    .expect("match");
    assert!(
        missing.faults[0].message.contains("manifest"),
        "{}",
        missing.faults[0].message
    );
}
