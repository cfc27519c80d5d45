//! The HRL cross-trainer: the reward assembly of HRL and HRL/FB, and a short seeded run is
//! reproducible, writes what it promises and resumes.

use arena_train::hrl::{HrlTrainConfig, SECTOR_EXPOSURE, sector_reward, train, upper_reward};
use learning::hrl::{LOWER_DIM, UPPER_DIM};
use learning::store::{Manifest, manifest_path};

use crate::common::{named, tempdirs};

fn short(dir: &std::path::Path, seed: u64) -> HrlTrainConfig {
    let mut cfg = HrlTrainConfig::new(3, dir.join("v3"));
    cfg.run.episodes = 2;
    cfg.run.instances = 2;
    cfg.run.eval_instances = 1;
    cfg.run.eval_every = 1;
    cfg.run.checkpoint_every = 1;
    cfg.run.seed = seed;
    cfg.run.update_every = 4;
    cfg.maddpg.warmup = 50;
    cfg.dqn.warmup = 10;
    cfg.run.params.max_steps = 100;
    cfg.opponent_names = vec!["rush".into()];
    cfg
}

#[test]
fn the_feedback_term_is_in_hrl_and_not_in_hrl_fb() {
    assert_eq!(upper_reward(1.0, -0.25, true), 0.75);
    assert_eq!(upper_reward(1.0, -0.25, false), 1.0);
    assert_eq!(upper_reward(0.0, -0.5, false), 0.0);
}

fn facing(heading: f32, enemy_x: f32, enemy_heading: f32) -> plugins_sdk::AgentView {
    use plugins_sdk::{AgentState, AgentView, EnemyInfo, RVec, Task, Vec2f};
    AgentView {
        me: AgentState {
            id: 0,
            pos: Vec2f::new(5.0, 5.0),
            vel: Vec2f::ZERO,
            heading,
        },
        task: Task::Chase,
        subgoal: Vec2f::new(5.0, 5.0),
        allies: RVec::new(),
        enemies: [EnemyInfo {
            id: 0,
            pos: Vec2f::new(enemy_x, 5.0),
            vel: Vec2f::ZERO,
            heading: enemy_heading,
        }]
        .into_iter()
        .collect(),
    }
}

#[test]
fn a_step_budget_stops_the_run_before_its_episodes() {
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = short(dir.path(), 5);
    cfg.run.episodes = 50;
    cfg.run.eval_every = 0;
    cfg.max_env_steps = Some(150);
    let r = train(&cfg, &[named("rush")]).expect("train");
    // Episodes last at most 100 steps: the run stops in the episode that crosses 150.
    assert!(
        r.env_steps >= 150 && r.env_steps < 250,
        "{} steps",
        r.env_steps
    );
    assert!(
        r.episodes >= 2 && r.episodes < 50,
        "{} episodes",
        r.episodes
    );
    cfg.max_env_steps = Some(0);
    let e = train(&cfg, &[named("rush")]).expect_err("a zero budget is refused");
    assert!(e.to_string().contains("--max-env-steps"), "{e}");
}

#[test]
fn the_sector_term_rewards_a_shot_and_punishes_exposure_more() {
    use std::f32::consts::PI;
    let p = plugins_sdk::Params::default();
    // In front of me, facing away: I can shoot, it cannot.
    assert_eq!(sector_reward(&facing(0.0, 5.8, 0.0), &p), 1.0);
    // Head on: both can shoot, which scores below nothing.
    assert_eq!(
        sector_reward(&facing(0.0, 5.8, PI), &p),
        1.0 - SECTOR_EXPOSURE
    );
    // Behind me and facing me: only it can shoot.
    assert_eq!(sector_reward(&facing(0.0, 4.2, 0.0), &p), -SECTOR_EXPOSURE);
    // Out of range (ρ1 = 1 m) in front: nothing.
    assert_eq!(sector_reward(&facing(0.0, 6.2, PI), &p), 0.0);
    // In range but off my sector (turned away by 90°): only its shot counts.
    assert_eq!(
        sector_reward(&facing(PI / 2.0, 5.8, PI), &p),
        -SECTOR_EXPOSURE
    );
}

#[test]
fn seeded_cross_training_is_deterministic_writes_its_outputs_and_resumes() {
    let [a, b] = tempdirs();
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
    fb.run.out = b.path().join("fb");
    train(&fb, &[named("rush")]).expect("train fb");
    let m = Manifest::read(&manifest_path(&fb.upper_path())).expect("manifest");
    assert_eq!(m.algorithm, "hrl-fb");

    let mut more = short(a.path(), 5);
    more.run.episodes = 3;
    more.run.resume = true;
    let rr = train(&more, &[named("rush")]).expect("resume");
    assert!(rr.env_steps > ra.env_steps && rr.lower_updates > ra.lower_updates);
    assert_eq!(rr.curve.len(), 3);
}

/// A short cross-training run (V1 against `idle` on an empty field, 30 episodes of 100 steps)
/// against its own untrained start, both played greedily on the same validation instances: the
/// lower layer must have learned to close on its subgoals (mean approach per agent-step, at most
/// max speed × δt = 0.2 m) and the arena's return Re. (Σ r_env + Σ R_l) must be higher. Measured
/// when the test was written (training seeds 1–5): approach 0.09–0.12 → 0.191–0.199 m, Re.
/// −49.3…−49.0 → −47.9…−47.1; with the trainer's default shaping κ = 0.5 instead of 2 the same
/// run slowed its agents down instead (seeds 1–3: 0.094 → 0.000, 0.107 → 0.078,
/// 0.112 → 0.095 m), which this test catches.
#[test]
fn short_cross_training_beats_its_untrained_start() {
    use arena_train::hrl::{evaluate, evaluate_approach, learners, load_learners};
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = HrlTrainConfig::new(1, dir.path().join("tiny"));
    cfg.run.params.max_steps = 100;
    cfg.run.params.obstacles_min = 0;
    cfg.run.params.obstacles_max = 0;
    cfg.run.episodes = 30;
    cfg.run.instances = 4;
    cfg.run.eval_instances = 1;
    cfg.run.eval_every = 0;
    cfg.run.checkpoint_every = 0;
    cfg.run.keep_best = false;
    cfg.run.seed = 3;
    cfg.run.update_every = 1;
    cfg.shaping = 2.0;
    cfg.maddpg.warmup = 100;
    cfg.maddpg.noise_decay_steps = 3_000;
    cfg.dqn.warmup = 20;
    cfg.dqn.epsilon_decay_steps = 300;
    cfg.opponent_names = vec!["idle".into()];
    let opp = [named("idle")];
    let (n, params) = (cfg.run.scale, cfg.run.params);

    let mut before = learners(&cfg);
    let a0 = evaluate_approach(&mut before, n, params, &opp, 4).expect("evaluate");
    let (_, r0, _) = evaluate(&mut before, n, params, &opp, 4).expect("evaluate");
    train(&cfg, &opp).expect("train");
    let mut after = load_learners(&cfg, &cfg.run.out).expect("trained networks");
    let a1 = evaluate_approach(&mut after, n, params, &opp, 4).expect("evaluate");
    let (_, r1, _) = evaluate(&mut after, n, params, &opp, 4).expect("evaluate");

    assert!(
        a1 >= a0 + 0.05 && a1 >= 0.15,
        "approach per agent-step {a0:.4} m untrained -> {a1:.4} m trained"
    );
    assert!(
        r1 > r0 + 0.5,
        "return Re. {r0:.2} untrained -> {r1:.2} trained"
    );
}

/// The imitation warm start: a few DAgger episodes with `rush` as the teacher (V2 against idle
/// on an empty field) bring the learner's own greedy choices close to the teacher's on
/// validation states it visits itself, far closer than its untrained start; the data set and
/// the log are written, and the run without a teacher is refused.
#[test]
fn dagger_clones_the_teacher() {
    use arena_train::hrl::{evaluate_fit, learners, load_learners, train_with};
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = HrlTrainConfig::new(2, dir.path().join("dagger"));
    crate::common::short_dagger(&mut cfg.run);
    cfg.maddpg.warmup = 20;
    cfg.dqn.warmup = 10;
    cfg.imitation = Some(crate::common::rush_teacher());
    cfg.opponent_names = vec!["idle".into()];
    let opp = [named("idle")];
    let (n, params) = (cfg.run.scale, cfg.run.params);
    let e = train_with(&cfg, &opp, None).expect_err("no teacher");
    assert!(e.to_string().contains("teacher"), "{e}");

    let mut before = learners(&cfg);
    let f0 = evaluate_fit(&mut before, n, params, &opp, &named("rush"), 1_000_000, 2).expect("fit");
    train_with(&cfg, &opp, Some(named("rush"))).expect("train");
    let mut after = load_learners(&cfg, &cfg.run.out).expect("trained networks");
    let f1 = evaluate_fit(&mut after, n, params, &opp, &named("rush"), 1_000_000, 2).expect("fit");
    crate::common::assert_cloned(&f0, &f1);
    let log = std::fs::read_to_string(cfg.log_path()).expect("training log");
    assert_eq!(log.lines().count(), 1 + 2, "{log}");

    // --imitation-only leaves the lower critic alone, and both layers learn exactly as with it.
    let only_dir = tempfile::tempdir().expect("dir");
    let mut only = cfg.clone();
    only.run.out = only_dir.path().join("dagger");
    if let Some(im) = only.imitation.as_mut() {
        im.only = true;
    }
    train_with(&only, &opp, Some(named("rush"))).expect("imitation only");
    let twin = load_learners(&only, &only.run.out).expect("trained networks");
    assert_eq!(
        twin.lower.actor().net.flat_params(),
        after.lower.actor().net.flat_params(),
        "the lower actor does not depend on its critic during DAgger"
    );
}

/// A curriculum promotes once the validation win rate against its stage reaches the threshold
/// (0 here: at the first evaluation), trains and validates against the next stage from then on,
/// and says so in the log and the manifest.
#[test]
fn a_curriculum_promotes_at_its_threshold() {
    use arena_train::curriculum::Curriculum;
    use arena_train::hrl::train_with;
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = short(dir.path(), 2);
    cfg.run.episodes = 4;
    cfg.run.eval_every = 2;
    let (names, c) = Curriculum::parse("idle/rush", 0.0).expect("curriculum");
    cfg.curriculum = Some(c);
    cfg.opponent_names = names;
    train_with(&cfg, &[named("idle"), named("rush")], None).expect("train");
    let log = std::fs::read_to_string(cfg.log_path()).expect("log");
    let stages: Vec<(String, String)> = log
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[3].to_owned(), f[4].to_owned())
        })
        .collect();
    assert_eq!(
        stages,
        [("0".into(), "idle".into()), ("1".into(), "rush".into())]
    );
    let m = Manifest::read(&manifest_path(&cfg.upper_path())).expect("manifest");
    assert!(
        m.opponent.starts_with("curriculum idle/rush"),
        "{}",
        m.opponent
    );
}

/// Parallel rollouts: a run is fixed by its seed and K whatever the thread count, and it
/// learns (both layers update, as many team steps as the episodes played).
#[test]
fn parallel_rollouts_do_not_depend_on_the_thread_count() {
    let [a, b] = tempdirs();
    let run = |dir: &std::path::Path, threads| {
        let mut cfg = short(dir, 5);
        cfg.run.episodes = 4;
        cfg.run.eval_every = 2;
        cfg.envs = 2;
        cfg.threads = threads;
        train(&cfg, &[named("rush")]).expect("train")
    };
    let (r1, r2) = (run(a.path(), 1), run(b.path(), 2));
    assert!(r1.lower_updates > 0 && r1.upper_updates > 0);
    assert_eq!(r1.params, r2.params, "same seed and K, same weights");
    let points = |r: &arena_train::hrl::HrlReport| {
        r.curve
            .iter()
            .map(|p| (p.episode, p.env_steps, p.win_rate, p.return_mean))
            .collect::<Vec<_>>()
    };
    assert_eq!((r1.env_steps, points(&r1)), (r2.env_steps, points(&r2)));
    assert_eq!(r1.episodes, 4);
}

/// Parallel rollouts with a teacher: the two layers learn side by side (their records split
/// into one job list each, the imitation mini-batches drawn in the live order), and the run is
/// the same on one thread and on two, the imitation losses in its log included; the DAgger
/// episodes hand the RL fine-tune over within the run, so both schedules and the contact ring
/// are covered.
#[test]
fn parallel_rollouts_with_a_teacher_do_not_depend_on_the_thread_count() {
    use arena_train::hrl::train_with;
    let [a, b] = tempdirs();
    let run = |dir: &std::path::Path, threads| {
        let mut cfg = HrlTrainConfig::new(3, dir.join("v3"));
        crate::common::short_dagger(&mut cfg.run);
        cfg.maddpg.warmup = 20;
        cfg.dqn.warmup = 10;
        let mut im = crate::common::rush_teacher();
        im.dagger_episodes = 4;
        im.fade_episodes = 4;
        im.weight = 0.5;
        im.lower_steps = 2;
        im.engaged_share = 0.25;
        cfg.imitation = Some(im);
        cfg.opponent_names = vec!["rush".into()];
        cfg.envs = 3;
        cfg.threads = threads;
        let r = train_with(&cfg, &[named("rush")], Some(named("rush"))).expect("train");
        let log = std::fs::read_to_string(cfg.log_path()).expect("training log");
        // The wall-time column aside.
        let rows: Vec<String> = log
            .lines()
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(2);
                f.join(",")
            })
            .collect();
        (r, rows)
    };
    let ((r1, log1), (r2, log2)) = (run(a.path(), 1), run(b.path(), 2));
    assert!(r1.lower_updates > 0 && r1.upper_updates > 0);
    assert_eq!(r1.params, r2.params, "same seed and K, same weights");
    assert_eq!(log1, log2);
    assert_eq!(log1.len(), 1 + 2, "{log1:?}");
}

/// A run from a model (`--init`) trains with the model's own subgoal rule, whatever
/// `--subgoals` says, and its manifest names the rule it trained with.
#[test]
fn a_run_from_a_model_keeps_the_models_subgoal_rule() {
    use learning::hrl::HrlSubgoals;
    let [a, b] = tempdirs();
    let mut first = short(a.path(), 7);
    first.subgoals = HrlSubgoals::FocusWaypoint;
    train(&first, &[named("rush")]).expect("train");
    let mut next = short(b.path(), 7);
    next.init = Some(first.run.out.clone());
    assert_eq!(next.subgoals, HrlSubgoals::Paper);
    train(&next, &[named("rush")]).expect("fine-tune");
    let m = Manifest::read(&manifest_path(&next.lower_path())).expect("manifest");
    assert_eq!(m.hrl_subgoals, Some(HrlSubgoals::FocusWaypoint));
}

/// The lower layer's widths (`--lower-hidden`) are the model's: written into its lower
/// manifest, read back from there by evaluation whatever the loading run's own, and a run from
/// the model (`--init`) with other widths is refused, naming the flag that matches.
#[test]
fn the_lower_widths_are_recorded_and_read_back_from_the_model() {
    use arena_train::hrl::load_learners;
    let [a, b] = tempdirs();
    let mut cfg = short(a.path(), 7);
    cfg.maddpg.hidden = vec![24, 12];
    train(&cfg, &[named("rush")]).expect("train");
    let m = Manifest::read(&manifest_path(&cfg.lower_path())).expect("manifest");
    assert_eq!(m.hidden, vec![24, 12]);
    let up = Manifest::read(&manifest_path(&cfg.upper_path())).expect("manifest");
    assert_eq!(
        up.hidden,
        learning::mlp::HIDDEN.to_vec(),
        "the upper layer's unchanged"
    );
    let plain = short(b.path(), 7);
    let l = load_learners(&plain, &cfg.run.out).expect("load with the model's widths");
    assert_eq!(l.lower.cfg.hidden, vec![24, 12]);
    let mut next = short(b.path(), 7);
    next.init = Some(cfg.run.out.clone());
    let e = format!(
        "{:#}",
        train(&next, &[named("rush")]).expect_err("other widths")
    );
    assert!(e.contains("--lower-hidden 24,12"), "{e}");
    next.maddpg.hidden = vec![24, 12];
    train(&next, &[named("rush")]).expect("the model's widths");
}

/// A run with the team layout and the focus rule writes both into its lower manifest (width and
/// `hrl_subgoals`), loads back with them, and refuses to resume under the paper's rule.
#[test]
fn the_team_layout_and_focus_rule_are_recorded_and_kept_on_resume() {
    use arena_train::hrl::load_learners;
    use learning::hrl::{HrlSubgoals, LOWER_DIM_TEAM, LowerLayout};
    let dir = tempfile::tempdir().expect("dir");
    let mut cfg = short(dir.path(), 7);
    cfg.lower_layout = LowerLayout::Team;
    cfg.subgoals = HrlSubgoals::Focus;
    train(&cfg, &[named("rush")]).expect("train");
    let m = Manifest::read(&manifest_path(&cfg.lower_path())).expect("manifest");
    m.check_layout_dim(LOWER_DIM_TEAM).expect("team width");
    assert_eq!(m.hrl_subgoals, Some(HrlSubgoals::Focus));
    let up = Manifest::read(&manifest_path(&cfg.upper_path())).expect("manifest");
    up.check_layout_dim(UPPER_DIM)
        .expect("upper width unchanged");
    // Loaded with the paper's settings, the model still plays with its own.
    let plain = short(dir.path(), 7);
    let l = load_learners(&plain, &cfg.run.out).expect("load");
    assert_eq!(l.subgoals, HrlSubgoals::Focus);
    assert_eq!(l.lower.cfg.obs_dim, LOWER_DIM_TEAM);
    // A paper-recipe run writes no subgoal rule at all (its manifests are as before).
    let paper_dir = tempfile::tempdir().expect("dir");
    let paper = short(paper_dir.path(), 7);
    train(&paper, &[named("rush")]).expect("train paper");
    let pm = Manifest::read(&manifest_path(&paper.lower_path())).expect("manifest");
    assert_eq!(pm.hrl_subgoals, None);
    // Resuming under another rule is refused, naming the flag to resume with.
    let mut other = cfg.clone();
    other.subgoals = HrlSubgoals::Paper;
    other.run.episodes = 3;
    other.run.resume = true;
    let e = format!(
        "{:#}",
        train(&other, &[named("rush")]).expect_err("other rule")
    );
    assert!(e.contains("--subgoals focus"), "{e}");
}

/// The trainer's greedy evaluation is the `hrl` plugin's play: on the same instances, both
/// colours, the shipped V5 model wins, draws and loses the same matches as the plugin does
/// through the arena, with the wall guard (the plugin's default; the trainer's
/// `--eval-guard`) and without it.
#[test]
fn greedy_evaluation_with_and_without_the_guard_is_the_plugins_play() {
    use arena_host::game::{Entrant, MatchSpec, play};
    use arena_train::common::EvalCounts;
    use arena_train::hrl::{evaluate_detailed, load_learners};
    use plugins_sdk::{Side, Winner};
    use std::sync::Arc;

    let stem = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hrl/v5");
    let cfg = HrlTrainConfig::new(5, stem.clone());
    let mut l = load_learners(&cfg, &stem).expect("the shipped V5 model loads");
    let opp = named("rush");
    for guard in [false, true] {
        let plugin = Entrant {
            source: Arc::new(arena_host::plugin::InProcess::new::<strategy_hrl::Hrl>()),
            config: format!("model = {:?}\nguard = {guard}", stem.display().to_string()),
        };
        for seed in 1_000_010..1_000_013 {
            let ours = evaluate_detailed(&mut l, 5, cfg.run.params, &opp, seed, 1, guard)
                .expect("evaluation");
            let mut theirs = EvalCounts::default();
            for side in [Side::Blue, Side::Red] {
                let (blue, red) = match side {
                    Side::Blue => (&plugin, &opp),
                    Side::Red => (&opp, &plugin),
                };
                let r = play(&MatchSpec::new(seed, 5), blue, red).expect("match");
                theirs.add(match (r.winner, side) {
                    (Winner::Draw, _) => 0.0,
                    (Winner::Blue, Side::Blue) | (Winner::Red, Side::Red) => 1.0,
                    _ => -1.0,
                });
            }
            assert_eq!(ours, theirs, "seed {seed}, guard {guard}");
        }
    }
}

/// A binned lower actor (`--heading-bins`) and the intent layout (`--lower-obs intent`, the
/// agents deciding in turn; trained with the executed and with the teacher's intents) each
/// clone their teacher by pure DAgger, are saved with what they
/// are in the manifest (output and input width), load back as such, and the `hrl` plugin plays
/// them as the trainer's evaluation does.
#[test]
fn binned_and_intent_actors_clone_save_load_and_play_in_the_plugin() {
    use arena_host::game::{Entrant, MatchSpec, play};
    use arena_train::common::EvalCounts;
    use arena_train::hrl::{evaluate_detailed, evaluate_fit, learners, load_learners, train_with};
    use learning::hrl::LowerLayout;
    use plugins_sdk::{Side, Winner};
    use std::sync::Arc;

    for (bins, layout, teacher_intents) in [
        (16, LowerLayout::Team, false),
        (0, LowerLayout::Intent, false),
        (0, LowerLayout::Intent, true),
    ] {
        let dir = tempfile::tempdir().expect("dir");
        let mut cfg = HrlTrainConfig::new(2, dir.path().join("m"));
        crate::common::short_dagger(&mut cfg.run);
        cfg.maddpg.warmup = 20;
        cfg.dqn.warmup = 10;
        cfg.maddpg.heading_bins = bins;
        cfg.lower_layout = layout;
        let mut im = crate::common::rush_teacher();
        im.only = true;
        im.teacher_intents = teacher_intents;
        cfg.imitation = Some(im);
        cfg.opponent_names = vec!["idle".into()];
        let opp = [named("idle")];
        let (n, params) = (cfg.run.scale, cfg.run.params);
        let mut before = learners(&cfg);
        let f0 =
            evaluate_fit(&mut before, n, params, &opp, &named("rush"), 1_000_000, 2).expect("fit");
        train_with(&cfg, &opp, Some(named("rush"))).expect("train");
        let m = Manifest::read(&manifest_path(&cfg.lower_path())).expect("lower manifest");
        assert_eq!(
            (m.input_dim, m.output_dim),
            (layout.dim(), learning::heading_bins::outputs(bins))
        );
        // Loaded from a configuration that says neither: the manifest does.
        let plain = HrlTrainConfig::new(2, cfg.run.out.clone());
        let mut after = load_learners(&plain, &cfg.run.out).expect("trained networks");
        assert_eq!(after.lower.actor().heading_bins(), bins);
        let f1 =
            evaluate_fit(&mut after, n, params, &opp, &named("rush"), 1_000_000, 2).expect("fit");
        crate::common::assert_cloned(&f0, &f1);

        let plugin = Entrant {
            source: Arc::new(arena_host::plugin::InProcess::new::<strategy_hrl::Hrl>()),
            config: format!(
                "model = {:?}\nguard = false",
                cfg.run.out.display().to_string()
            ),
        };
        let foe = named("rush");
        for seed in 1_000_010..1_000_012 {
            let ours =
                evaluate_detailed(&mut after, 2, params, &foe, seed, 1, false).expect("evaluation");
            let mut theirs = EvalCounts::default();
            for side in [Side::Blue, Side::Red] {
                let (blue, red) = match side {
                    Side::Blue => (&plugin, &foe),
                    Side::Red => (&foe, &plugin),
                };
                let mut spec = MatchSpec::new(seed, 2);
                spec.params = params;
                let r = play(&spec, blue, red).expect("match");
                theirs.add(match (r.winner, side) {
                    (Winner::Draw, _) => 0.0,
                    (Winner::Blue, Side::Blue) | (Winner::Red, Side::Red) => 1.0,
                    _ => -1.0,
                });
            }
            assert_eq!(
                ours, theirs,
                "bins {bins}, {layout:?}, teacher intents {teacher_intents}, seed {seed}"
            );
        }
    }
}

/// A lower manifest whose output width is neither the continuous actor's nor a binned one's is
/// refused when the model is loaded, naming the width.
#[test]
fn a_lower_actor_of_another_output_width_is_refused() {
    use arena_train::hrl::load_learners;
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hrl/v5");
    let dir = tempfile::tempdir().expect("dir");
    let stem = dir.path().join("v5");
    for part in ["upper", "lower"] {
        for ext in ["safetensors", "json"] {
            let from = format!("{}.{part}.{ext}", shipped.display());
            let to = format!("{}.{part}.{ext}", stem.display());
            std::fs::copy(&from, &to).expect("copy the shipped model");
        }
    }
    let lower = manifest_path(&std::path::PathBuf::from(format!(
        "{}.lower.safetensors",
        stem.display()
    )));
    let mut m = Manifest::read(&lower).expect("lower manifest");
    m.output_dim = 3;
    m.write(&lower).expect("rewrite");
    let cfg = HrlTrainConfig::new(5, stem.clone());
    let e = load_learners(&cfg, &stem).err().expect("refused");
    assert!(e.to_string().contains("3 outputs is no lower actor"), "{e}");
}
