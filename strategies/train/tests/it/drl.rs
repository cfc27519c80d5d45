//! The DRL trainer: a short seeded run is reproducible, writes what it promises, and resumes.

use arena_train::drl::{TrainConfig, train};
use learning::store::{Manifest, load_weights, manifest_path};

use crate::common::{named, tempdirs};

fn short(dir: &std::path::Path, seed: u64) -> TrainConfig {
    let mut cfg = TrainConfig::new(3, dir.join("v3.safetensors"));
    cfg.run.episodes = 2;
    cfg.run.instances = 2;
    cfg.run.eval_instances = 1;
    cfg.run.eval_every = 1;
    cfg.run.checkpoint_every = 1;
    cfg.run.seed = seed;
    cfg.run.update_every = 4;
    cfg.maddpg.warmup = 50;
    cfg.run.params.max_steps = 120;
    cfg.opponent_name = "rush".into();
    cfg
}

fn rush() -> arena_host::game::Entrant {
    named("rush")
}

#[test]
fn seeded_training_is_deterministic_and_writes_its_outputs() {
    let [a, b, c] = tempdirs();
    let ra = train(&short(a.path(), 5), rush()).expect("train a");
    let rb = train(&short(b.path(), 5), rush()).expect("train b");
    assert!(ra.updates > 0, "the run must have updated the networks");
    assert_eq!(ra.actor_params, rb.actor_params, "same seed, same weights");
    assert_eq!(ra.env_steps, rb.env_steps);
    assert_eq!(
        ra.curve
            .iter()
            .map(|p| (p.win_rate, p.return_mean))
            .collect::<Vec<_>>(),
        rb.curve
            .iter()
            .map(|p| (p.win_rate, p.return_mean))
            .collect::<Vec<_>>()
    );
    let rc = train(&short(c.path(), 6), rush()).expect("train c");
    assert_ne!(
        ra.actor_params, rc.actor_params,
        "another seed, other weights"
    );

    // Outputs: weights + manifest that load back, the curve with one row per evaluation.
    let cfg = short(a.path(), 5);
    let m = Manifest::read(&manifest_path(&cfg.run.out)).expect("manifest");
    m.check_layout().expect("layout");
    assert_eq!((m.scale, m.opponent.as_str()), (3, "rush"));
    assert!(
        (1..=2).contains(&m.episodes),
        "the best validation point is episode 1 or 2"
    );
    let net = shipped_actor(&cfg.run.out);
    assert_eq!(net.flat_params(), ra.actor_params);
    assert!(cfg.checkpoint_dir().join("best_actor.safetensors").exists());
    let curve = std::fs::read_to_string(cfg.curve_path()).expect("curve");
    assert_eq!(curve.lines().count(), 1 + 2);

    // Resume: one more episode from the checkpoint continues the counters.
    let mut more = short(a.path(), 5);
    more.run.episodes = 3;
    more.run.resume = true;
    let rr = train(&more, rush()).expect("resume");
    assert!(rr.env_steps > ra.env_steps && rr.updates > ra.updates);
    assert_eq!(rr.curve.len(), 3);
    assert_eq!(m.drl_goal, Some(learning::drl::DrlGoal::Enemy), "recorded");

    // Resuming with the other goal slot would mix two observations in one actor: refused.
    more.run.episodes = 4;
    more.goal = learning::drl::DrlGoal::Waypoint;
    let e = train(&more, rush()).expect_err("another --goal on resume");
    assert!(format!("{e:#}").contains("--goal enemy"), "{e:#}");

    // The waypoint goal slot trains, and its manifest says so.
    let w = tempfile::tempdir().expect("dir");
    let mut wp = short(w.path(), 5);
    wp.goal = learning::drl::DrlGoal::Waypoint;
    let rw = train(&wp, rush()).expect("train with the waypoint goal");
    let mw = Manifest::read(&manifest_path(&wp.run.out)).expect("manifest");
    assert_eq!(mw.drl_goal, Some(learning::drl::DrlGoal::Waypoint));
    assert_ne!(
        rw.actor_params, ra.actor_params,
        "the same seed with another goal slot learns from other observations"
    );

    // The team features train a wider actor (here with other hidden widths), its manifest
    // says so, and a resume with other widths or the base features is refused.
    let t = tempfile::tempdir().expect("dir");
    let mut team = short(t.path(), 5);
    team.set_features(learning::drl::DrlFeatures::Team);
    team.action = learning::drl::DrlAction::Goal;
    team.maddpg.hidden = vec![16, 8];
    train(&team, rush()).expect("train with the team features");
    let mt = Manifest::read(&manifest_path(&team.run.out)).expect("manifest");
    assert_eq!(mt.drl_features, Some(learning::drl::DrlFeatures::Team));
    assert_eq!(mt.drl_action, Some(learning::drl::DrlAction::Goal));
    assert_eq!(mt.hidden, vec![16, 8]);
    assert_eq!(
        mt.input_dim,
        learning::obs::OBS_DIM + learning::drl::TEAM_DIM
    );
    mt.check_layout_dim(mt.drl_input().obs_dim())
        .expect("the manifest's own width");
    assert_eq!(
        shipped_actor(&team.run.out).input_dim(),
        mt.input_dim,
        "weights as wide as the manifest says"
    );
    team.run.episodes = 3;
    team.run.resume = true;
    team.maddpg.hidden = vec![16, 16];
    let e = train(&team, rush()).expect_err("other --hidden on resume");
    assert!(format!("{e:#}").contains("--hidden 16,8"), "{e:#}");
    team.maddpg.hidden = vec![16, 8];
    team.action = learning::drl::DrlAction::Own;
    let e = train(&team, rush()).expect_err("another --action on resume");
    assert!(format!("{e:#}").contains("--action goal"), "{e:#}");
    team.action = learning::drl::DrlAction::Goal;
    team.set_features(learning::drl::DrlFeatures::Base);
    let e = train(&team, rush()).expect_err("another --features on resume");
    assert!(format!("{e:#}").contains("--features team"), "{e:#}");
}

/// The actor a run wrote to `out`, read with its manifest's shapes.
fn shipped_actor(out: &std::path::Path) -> learning::mlp::Mlp {
    let m = Manifest::read(&manifest_path(out)).expect("manifest");
    load_weights(out, m.input_dim, &m.hidden, m.output_dim, &burn_device()).expect("weights")
}

fn burn_device() -> learning::burn::tensor::Device {
    learning::burn::tensor::Device::flex()
}

#[test]
fn the_mix_schedule_plays_every_instance_in_both_colours_against_every_opponent() {
    use arena_train::drl::schedule;
    // k = 1 is the single-opponent schedule: instance ⌊e/2⌋.
    assert_eq!(
        (0..6).map(|e| schedule(e, 1, 100)).collect::<Vec<_>>(),
        vec![(0, 0), (0, 0), (0, 1), (0, 1), (0, 2), (0, 2)]
    );
    // k = 2: instance 0 blue/red vs opponent 0, then blue/red vs opponent 1, then instance 1.
    assert_eq!(
        (0..8).map(|e| schedule(e, 2, 100)).collect::<Vec<_>>(),
        vec![
            (0, 0),
            (0, 0),
            (1, 0),
            (1, 0),
            (0, 1),
            (0, 1),
            (1, 1),
            (1, 1)
        ]
    );
    // Every (instance, opponent) pair comes up within one cycle of 2·k·instances episodes.
    let mut seen = std::collections::HashSet::new();
    for e in 0..2 * 3 * 5 {
        seen.insert(schedule(e, 3, 5));
    }
    assert_eq!(seen.len(), 15);
}

#[test]
fn a_mix_validates_against_each_opponent_and_records_the_mix() {
    use arena_train::drl::{opponents, train_mix};
    let dir = tempfile::tempdir().expect("dir");
    let host = arena_host::plugin::PluginHost::default();
    let mix = opponents(&host, "rush, idle", String::new()).expect("mix");
    assert_eq!(
        mix.iter().map(|o| o.name.as_str()).collect::<Vec<_>>(),
        ["rush", "idle"]
    );
    let mut cfg = short(dir.path(), 5);
    cfg.run.episodes = 4;
    cfg.run.eval_every = 2;
    cfg.opponent_name = "rush,idle".into();
    let r = train_mix(&cfg, &mix).expect("train");
    assert_eq!(r.curve.len(), 2);
    let m = Manifest::read(&manifest_path(&cfg.run.out)).expect("manifest");
    assert_eq!(m.opponent, "rush,idle");
    let curve = std::fs::read_to_string(cfg.curve_path()).expect("curve");
    let mut lines = curve.lines();
    assert_eq!(
        lines.next(),
        Some(
            "episode,env_steps,updates,wall_s,win_rate,return_mean,return_sd,noise,win_rate_rush,win_rate_idle"
        )
    );
    for (line, p) in lines.zip(&r.curve) {
        let f: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("number"))
            .collect();
        assert_eq!(f.len(), 10);
        // The curve's win rate is the mean of the two opponents' (4-decimal rounding).
        assert!((f[4] - 0.5 * (f[8] + f[9])).abs() < 2e-4, "{line}");
        assert!((f[4] - p.win_rate).abs() < 1e-4);
    }

    for bad in ["rush,", "rush,rush", ""] {
        assert!(opponents(&host, bad, String::new()).is_err(), "{bad:?}");
    }
    assert!(
        opponents(&host, "rush,idle", "x = 1".into()).is_err(),
        "a configuration belongs to one opponent"
    );
}

#[test]
fn eval_counts_read_as_the_eval_commands_print_them() {
    let c = arena_train::drl::EvalCounts {
        matches: 8,
        wins: 3,
        draws: 2,
        losses: 3,
    };
    assert_eq!(
        c.to_string(),
        "8 matches, 3 wins, 2 draws, 3 losses, win rate 37.5% (draws ½: 50.0%)"
    );
}

/// The imitation warm start of DRL: a few DAgger episodes with `rush` as the teacher (V2 against
/// idle on an empty field) bring the actor's own greedy choices close to the teacher's on
/// validation states it visits itself, far closer than its untrained start; asking for
/// imitation without a teacher is refused.
#[test]
fn dagger_clones_the_teacher() {
    use arena_train::drl::{Opponent, evaluate_fit, train_mix_with};
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = TrainConfig::new(2, dir.path().join("v2.safetensors"));
    crate::common::short_dagger(&mut cfg.run);
    cfg.maddpg.warmup = 20;
    cfg.imitation = Some(crate::common::rush_teacher());
    cfg.opponent_name = "idle".into();
    let opp = [Opponent {
        name: "idle".into(),
        entrant: named("idle"),
    }];
    let (n, params) = (cfg.run.scale, cfg.run.params);
    let e = train_mix_with(&cfg, &opp, None).expect_err("no teacher");
    assert!(e.to_string().contains("teacher"), "{e}");

    let fit = |m: &mut learning::maddpg::Maddpg| {
        evaluate_fit(
            m,
            learning::drl::DrlInput::default(),
            n,
            params,
            &named("idle"),
            &named("rush"),
            1_000_000,
            2,
        )
        .expect("fit")
    };
    let mut before = learning::maddpg::Maddpg::new(cfg.maddpg.clone(), cfg.run.seed);
    let f0 = fit(&mut before);
    train_mix_with(&cfg, &opp, Some(named("rush"))).expect("train");
    let net = shipped_actor(&cfg.run.out);
    let mut after = learning::maddpg::Maddpg::new(cfg.maddpg.clone(), 0);
    after.set_actor(net);
    let f1 = fit(&mut after);
    crate::common::assert_cloned(&f0, &f1);

    // --imitation-only: the same DAgger episodes leave the critic alone (no RL phase reads it;
    // the actor's imitation steps never do), so no MADDPG update is made, and the actor learns
    // exactly as with the critic trained beside it.
    let only_dir = tempfile::tempdir().expect("dir");
    let mut only = cfg.clone();
    only.run.out = only_dir.path().join("v2.safetensors");
    if let Some(im) = only.imitation.as_mut() {
        im.only = true;
    }
    let r = train_mix_with(&only, &opp, Some(named("rush"))).expect("imitation only");
    assert_eq!(r.updates, 0, "no critic or actor-critic update");
    let with_critic = shipped_actor(&cfg.run.out).flat_params();
    assert_eq!(
        r.actor_params, with_critic,
        "the DAgger episodes' actor does not depend on the critic"
    );
}

#[test]
fn a_league_adds_the_learners_snapshots_as_opponents_and_is_seeded() {
    let run = |dir: &std::path::Path| {
        let mut cfg = short(dir, 5);
        cfg.run.episodes = 6;
        cfg.run.eval_every = 2;
        cfg.run.checkpoint_every = 2;
        cfg.league = Some(2);
        let opps = [arena_train::drl::Opponent {
            name: "rush".into(),
            entrant: rush(),
        }];
        let r = arena_train::drl::train_mix(&cfg, &opps).expect("league run");
        (cfg, r)
    };
    let [a, b] = tempdirs();
    let (cfg, ra) = run(a.path());
    let (_, rb) = run(b.path());
    assert_eq!(
        ra.actor_params, rb.actor_params,
        "same seed, same league run"
    );
    let text = std::fs::read_to_string(cfg.checkpoint_dir().join("run.json")).expect("run.json");
    let state: serde_json::Value = serde_json::from_str(&text).expect("json");
    let members: Vec<&str> = state["league"]["members"]
        .as_array()
        .expect("members")
        .iter()
        .map(|m| m["name"].as_str().expect("name"))
        .collect();
    assert_eq!(members, ["self@4", "self@6"], "the newest two snapshots");
    // The snapshot met in episodes 4–5 was played (it has a score), and its weights load.
    let scored: Vec<&str> = state["league"]["scores"]
        .as_array()
        .expect("scores")
        .iter()
        .map(|s| s[0].as_str().expect("name"))
        .collect();
    assert!(scored.contains(&"rush"), "{scored:?}");
    let snap = cfg.checkpoint_dir().join("league/ep4.safetensors");
    let m = Manifest::read(&manifest_path(&snap)).expect("snapshot manifest");
    m.check_layout().expect("layout");
    load_weights(&snap, m.input_dim, &m.hidden, m.output_dim, &burn_device()).expect("weights");
}

/// `--init` starts the actor from a trained model: with no update made (imitation only, no
/// data set yet: one episode shorter than a batch) the weights written are the model's own;
/// a model of another input is refused with the flags that would match.
#[test]
fn a_run_from_a_model_starts_from_its_actor_and_refuses_another_input() {
    let [a, b, c] = tempdirs();
    let first = short(a.path(), 5);
    train(&first, rush()).expect("train");
    let mut next = short(b.path(), 6);
    next.run.episodes = 1;
    next.run.eval_every = 0;
    next.run.keep_best = false;
    next.run.params.max_steps = 5;
    next.init = Some(first.run.out.clone());
    let r = train(&next, rush()).expect("from the model");
    assert_eq!(r.updates, 0);
    assert_eq!(
        r.actor_params,
        shipped_actor(&first.run.out).flat_params(),
        "the model's actor, untouched"
    );
    let mut other = short(c.path(), 6);
    other.set_features(learning::drl::DrlFeatures::Team);
    other.init = Some(first.run.out.clone());
    let e = train(&other, rush()).expect_err("another input");
    let msg = format!("{e:#}");
    assert!(msg.contains("--features base"), "{msg}");
}
