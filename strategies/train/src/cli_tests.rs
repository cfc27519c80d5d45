//! The command lines: the defaults of every subcommand, the documented commands and the commands
//! recorded in the shipped models' manifests parse, and to the runs they describe.

use std::path::{Path, PathBuf};

use arena_train::common::{EVAL_SEED0, RunConfig};
use clap::Parser;
use learning::hrl::{HrlSubgoals, LowerLayout};
use plugins_sdk::Params;

use crate::{Cli, Cmd, drl_cli, hrl_cli};

fn parse(args: &[&str]) -> Cmd {
    Cli::try_parse_from(std::iter::once("arena-train").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("{args:?}: {e}"))
        .command
}

fn drl(args: &str) -> drl_cli::DrlArgs {
    match parse(
        &["drl"]
            .into_iter()
            .chain(args.split_whitespace())
            .collect::<Vec<_>>(),
    ) {
        Cmd::Drl(a) => a,
        other => panic!("{args}: {other:?}"),
    }
}

fn hrl(args: &str) -> hrl_cli::HrlArgs {
    match parse(
        &["hrl"]
            .into_iter()
            .chain(args.split_whitespace())
            .collect::<Vec<_>>(),
    ) {
        Cmd::Hrl(a) => a,
        other => panic!("{args}: {other:?}"),
    }
}

/// The run every trainer describes without arguments, at `out` with `eval_instances`.
fn default_run(out: &str, eval_instances: u64) -> RunConfig {
    RunConfig {
        scale: 9,
        params: Params::default(),
        episodes: 200,
        instances: 100,
        train_seed0: 0,
        eval_instances,
        eval_every: 20,
        seed: 1,
        update_every: 2,
        checkpoint_every: 20,
        out: PathBuf::from(out),
        resume: false,
        command: String::new(),
        progress: true,
        keep_best: true,
    }
}

/// `cfg` without the process's command line (the test binary's here).
fn without_command(mut cfg: RunConfig) -> RunConfig {
    cfg.command.clear();
    cfg
}

#[test]
fn drl_defaults() {
    let (cfg, config) = drl_cli::train_config(&drl("")).expect("config");
    assert_eq!(
        without_command(cfg.run),
        default_run("models/drl/v9.safetensors", 20)
    );
    assert_eq!(cfg.opponent_name, "rush");
    assert_eq!(cfg.kill_weight, 1.0);
    assert_eq!(cfg.maddpg.noise_decay_steps, 200_000);
    assert!(config.is_empty());
}

#[test]
fn hrl_defaults() {
    let a = hrl("");
    assert_eq!(a.vs, "expert,heuristic");
    let cfg = hrl_cli::train_config(&a);
    assert_eq!(without_command(cfg.run), default_run("models/hrl/v9", 10));
    assert!(cfg.feedback);
    assert_eq!(cfg.maddpg.noise_decay_steps, 150_000);
    assert_eq!(cfg.dqn.epsilon_decay_steps, 100_000);
    assert_eq!((cfg.shaping, cfg.combat, cfg.sector), (0.5, 0.0, 0.0));
    assert_eq!((cfg.max_env_steps, cfg.init), (None, None));
    let fb = hrl_cli::train_config(&hrl("--no-feedback --scale 5"));
    assert!(!fb.feedback);
    assert_eq!(fb.run.out, Path::new("models/hrl-fb/v5"));
}

#[test]
fn every_argument_reaches_the_run() {
    let (cfg, _) = drl_cli::train_config(&drl(
        "--scale 4 --vs idle --episodes 7 --instances 3 --train-seed0 11 --eval-instances 2 \
         --eval-every 5 --checkpoint-every 6 --seed 9 --update-every 3 --noise-decay-steps 1000 \
         --out x/y.safetensors --resume --quiet --keep-last --kill-weight 0.5 --plugin-dir p",
    ))
    .expect("config");
    let run = RunConfig {
        scale: 4,
        episodes: 7,
        instances: 3,
        train_seed0: 11,
        eval_instances: 2,
        eval_every: 5,
        seed: 9,
        update_every: 3,
        checkpoint_every: 6,
        out: PathBuf::from("x/y.safetensors"),
        resume: true,
        progress: false,
        keep_best: false,
        ..default_run("", 0)
    };
    assert_eq!(without_command(cfg.run), run);
    assert_eq!(
        (
            cfg.opponent_name.as_str(),
            cfg.kill_weight,
            cfg.maddpg.noise_decay_steps
        ),
        ("idle", 0.5, 1000)
    );
    assert_eq!(cfg.imitation, None);
    assert_eq!(
        cfg.goal,
        learning::drl::DrlGoal::Enemy,
        "the paper's goal slot by default"
    );
    assert_eq!(
        (
            cfg.features,
            cfg.maddpg.obs_dim,
            cfg.maddpg.hidden.as_slice()
        ),
        (
            learning::drl::DrlFeatures::Base,
            learning::obs::OBS_DIM,
            &learning::mlp::HIDDEN[..]
        ),
        "the paper's features and networks by default"
    );
    assert_eq!(
        cfg.action,
        learning::drl::DrlAction::Own,
        "the paper's heading reference by default"
    );
    let (cfg, _) = drl_cli::train_config(&drl(
        "--imitate expert --dagger-episodes 40 --imitation-weight 0.5 --imitation-fade-episodes 60 \
         --imitation-steps 4 --goal waypoint --league 3 --features team --hidden 256,128 --action goal --engaged-share 0.5 --imitation-buffer 1000000 --imitation-lr-end 0.25",
    ))
    .expect("config");
    assert_eq!(cfg.goal, learning::drl::DrlGoal::Waypoint);
    assert_eq!(cfg.features, learning::drl::DrlFeatures::Team);
    assert_eq!(cfg.maddpg.obs_dim, cfg.input().obs_dim());
    assert_eq!(cfg.maddpg.hidden, vec![256, 128]);
    assert_eq!(cfg.action, learning::drl::DrlAction::Goal);
    assert_eq!(cfg.league, Some(3));
    let im = cfg.imitation.expect("imitation");
    assert_eq!(im.engaged_share, 0.5);
    assert_eq!((im.buffer, im.lr_end), (1_000_000, 0.25));
    assert_eq!(
        (
            im.teacher.as_str(),
            im.dagger_episodes,
            im.weight,
            im.fade_episodes,
            im.lower_steps
        ),
        ("expert", 40, 0.5, 60, 4)
    );
    for bad in [
        "--imitation-steps 0",
        "--goal nearest",
        "--features all",
        "--hidden 64,x",
        "--action enemy",
        "--engaged-share 1.5",
        "--imitation-buffer 100",
        "--imitation-lr-end 0",
        "--imitation-lr-end 1.5",
        "--imitation-lr-end fast",
    ] {
        let mut args = vec!["arena-train", "drl", "--imitate", "expert"];
        args.extend(bad.split(' '));
        assert!(Cli::try_parse_from(args).is_err(), "{bad} refused");
    }
    let e = drl_cli::train_config(&drl("--hidden 64,0")).expect_err("a layer of width 0");
    assert!(e.to_string().contains("at least 1"), "{e}");
    let e = drl_cli::train_config(&drl("--imitate expert --consistent-labels"))
        .expect_err("--consistent-labels is HRL's");
    assert!(e.to_string().contains("arena-train hrl only"), "{e}");
    let e = drl_cli::train_config(&drl("--imitate expert --canonical-labels"))
        .expect_err("--canonical-labels is HRL's");
    assert!(e.to_string().contains("arena-train hrl only"), "{e}");
    assert!(
        Cli::try_parse_from(["arena-train", "drl", "--imitation-only"]).is_err(),
        "--imitation-only needs --imitate"
    );

    let cfg = hrl_cli::train_config(&hrl(
        "--scale 4 --vs idle --episodes 7 --instances 3 --train-seed0 11 --eval-instances 2 \
         --eval-every 5 --checkpoint-every 6 --seed 9 --update-every 3 --noise-decay-steps 1000 \
         --out x/y.safetensors --resume --quiet --keep-last --plugin-dir p --no-feedback \
         --max-env-steps 99 --epsilon-decay-steps 77 --shaping 0.25 --combat 0.5 --sector 2 \
         --init models/hrl/v9",
    ));
    assert_eq!(without_command(cfg.run), run);
    assert!(!cfg.feedback);
    assert_eq!(
        (cfg.maddpg.noise_decay_steps, cfg.dqn.epsilon_decay_steps),
        (1000, 77)
    );
    assert_eq!((cfg.shaping, cfg.combat, cfg.sector), (0.25, 0.5, 2.0));
    assert_eq!(cfg.max_env_steps, Some(99));
    assert_eq!(cfg.init, Some(PathBuf::from("models/hrl/v9")));
    assert_eq!(cfg.imitation, None);
    assert_eq!((cfg.dqn.epsilon_start, cfg.maddpg.noise_start), (1.0, 0.3));

    let a = hrl(
        "--imitate heuristic --dagger-episodes 40 --imitation-weight 0.5 \
         --imitation-fade-episodes 60 --curriculum idle/rush --promote-at 0.6 \
         --epsilon-start 0.1 --noise-start 0.05",
    );
    assert_eq!(
        (a.curriculum.as_deref(), a.promote_at),
        (Some("idle/rush"), 0.6)
    );
    let cfg = hrl_cli::train_config(&a);
    let im = cfg.imitation.expect("imitation");
    assert_eq!(im.teacher, "heuristic");
    assert_eq!(
        (im.dagger_episodes, im.weight, im.fade_episodes),
        (40, 0.5, 60)
    );
    assert_eq!((cfg.dqn.epsilon_start, cfg.maddpg.noise_start), (0.1, 0.05));
    assert_eq!(
        (cfg.lower_layout, cfg.subgoals),
        (LowerLayout::Paper, HrlSubgoals::Paper)
    );
    let cfg = hrl_cli::train_config(&hrl("--lower-obs team --subgoals focus"));
    assert_eq!(
        (cfg.lower_layout, cfg.subgoals),
        (LowerLayout::Team, HrlSubgoals::Focus)
    );
    let cfg = hrl_cli::train_config(&hrl(
        "--lower-obs exposure --imitate heuristic --canonical-labels",
    ));
    assert_eq!(cfg.lower_layout, LowerLayout::Exposure);
    assert!(
        cfg.imitation
            .is_some_and(|im| im.canonical && !im.consistent)
    );
    // A configured teacher: its TOML goes to the plugin and into the manifest's label.
    let a = hrl("--imitate hrl --teacher-config shield=true --teacher-config model=\"m/v9\"");
    assert_eq!(
        a.imitation.teacher_config,
        ["shield=true", "model=\"m/v9\""]
    );
    let im = hrl_cli::train_config(&a).imitation.expect("imitation");
    assert_eq!(im.teacher, "hrl [shield=true; model=\"m/v9\"]");
    assert!(
        Cli::try_parse_from(["arena-train", "hrl", "--teacher-config", "shield=true"]).is_err(),
        "--teacher-config needs --imitate"
    );
    // Validation as deployed, and the rules the run trains under.
    assert!(!hrl_cli::train_config(&hrl("")).eval_guard);
    let a = hrl("--eval-guard --params configs/params/authors.toml");
    assert!(hrl_cli::train_config(&a).eval_guard);
    assert_eq!(
        a.common.params.as_deref(),
        Some(Path::new("configs/params/authors.toml"))
    );
    // The lower layer's widths: SPEC's by default, the upper layer's unchanged.
    let cfg = hrl_cli::train_config(&hrl(""));
    assert_eq!(cfg.maddpg.hidden, learning::mlp::HIDDEN.to_vec());
    let a = hrl("--lower-hidden 256,256,128");
    hrl_cli::check_args(&a).expect("three layers");
    let wide = hrl_cli::train_config(&a);
    assert_eq!(wide.maddpg.hidden, vec![256, 256, 128]);
    assert_eq!(wide.dqn.hidden, cfg.dqn.hidden);
    let e = hrl_cli::check_args(&hrl("--lower-hidden 64,0")).expect_err("a layer of width 0");
    assert!(e.to_string().contains("at least 1"), "{e}");
    // Label twins: with a binned actor only, reaching the imitation configuration.
    let a = hrl(
        "--imitate heuristic --imitation-only --heading-bins 32 --label-twins 3 --label-jitter 0.02",
    );
    hrl_cli::check_args(&a).expect("twins for a binned actor");
    let im = hrl_cli::train_config(&a).imitation.expect("imitation");
    assert_eq!((im.label_twins, im.label_jitter), (3, 0.02));
    let plain = hrl_cli::train_config(&hrl("--imitate heuristic"))
        .imitation
        .expect("imitation");
    assert_eq!((plain.label_twins, plain.label_jitter), (0, 0.1));
    let e = hrl_cli::check_args(&hrl("--imitate heuristic --imitation-only --label-twins 2"))
        .expect_err("a continuous actor");
    assert!(e.to_string().contains("--heading-bins"), "{e}");
    let e = hrl_cli::check_args(&hrl("--label-twins 2")).expect_err("no teacher");
    assert!(e.to_string().contains("--imitate"), "{e}");
    let e = drl_cli::train_config(&drl(
        "--imitate heuristic --imitation-only --heading-bins 32 --label-twins 2",
    ))
    .expect_err("DRL has none");
    assert!(e.to_string().contains("arena-train hrl"), "{e}");
    assert!(Cli::try_parse_from(["arena-train", "hrl", "--label-twins", "17"]).is_err());
    // The binned heading head: reaches the learner's configuration, imitation only.
    assert_eq!(hrl_cli::train_config(&hrl("")).maddpg.heading_bins, 0);
    let a = hrl("--imitate heuristic --imitation-only --heading-bins 32");
    hrl_cli::check_args(&a).expect("32 bins, imitation only");
    assert_eq!(hrl_cli::train_config(&a).maddpg.heading_bins, 32);
    assert_eq!(hrl_cli::train_config(&a).maddpg.actor_outputs(), 33);
    let e = hrl_cli::check_args(&hrl("--imitate heuristic --heading-bins 32"))
        .expect_err("RL on a binned actor");
    assert!(e.to_string().contains("--imitation-only"), "{e}");
    let e = hrl("--imitate heuristic --imitation-only --heading-bins 2")
        .imitation
        .check_heading_bins()
        .expect_err("too few bins");
    assert!(e.to_string().contains("4 to 360"), "{e}");
    let (cfg, _) = drl_cli::train_config(&drl(
        "--imitate heuristic --imitation-only --heading-bins 24",
    ))
    .expect("DRL binned");
    assert_eq!(cfg.maddpg.heading_bins, 24);
    let e = drl_cli::train_config(&drl("--heading-bins 24")).expect_err("DRL RL binned");
    assert!(e.to_string().contains("imitation only"), "{e}");
    // The intent layout: agents in turn, imitation only.
    let a = hrl("--lower-obs intent --imitate heuristic --imitation-only");
    hrl_cli::check_args(&a).expect("intent, imitation only");
    assert_eq!(hrl_cli::train_config(&a).lower_layout, LowerLayout::Intent);
    assert!(
        !hrl_cli::train_config(&a)
            .imitation
            .is_some_and(|im| im.teacher_intents)
    );
    let a = hrl("--lower-obs intent --imitate heuristic --imitation-only --teacher-intents");
    assert!(
        hrl_cli::train_config(&a)
            .imitation
            .is_some_and(|im| im.teacher_intents)
    );
    assert!(
        Cli::try_parse_from(["arena-train", "hrl", "--teacher-intents"]).is_err(),
        "--teacher-intents needs --imitate"
    );
    let e = hrl_cli::check_args(&hrl(
        "--imitate heuristic --imitation-only --teacher-intents",
    ))
    .expect_err("no intent layout");
    assert!(e.to_string().contains("--lower-obs intent"), "{e}");
    let e = drl_cli::train_config(&drl("--imitate heuristic --teacher-intents"))
        .expect_err("DRL has no intent blocks");
    assert!(e.to_string().contains("arena-train hrl"), "{e}");
    let e = hrl_cli::check_args(&hrl("--lower-obs intent --imitate heuristic"))
        .expect_err("RL on the intent layout");
    assert!(e.to_string().contains("--imitation-only"), "{e}");
    for bad in ["--subgoals staging", "--lower-obs all"] {
        let mut args = vec!["arena-train", "hrl"];
        args.extend(bad.split(' '));
        assert!(Cli::try_parse_from(args).is_err(), "{bad} refused");
    }
    assert!(
        Cli::try_parse_from([
            "arena-train",
            "hrl",
            "--vs",
            "rush",
            "--curriculum",
            "idle/rush"
        ])
        .is_err(),
        "--vs and --curriculum exclude each other"
    );
}

#[test]
fn eval_defaults() {
    let Cmd::EvalDrl(d) = parse(&["eval-drl"]) else {
        panic!("eval-drl")
    };
    let Cmd::EvalHrl(h) = parse(&["eval-hrl"]) else {
        panic!("eval-hrl")
    };
    for c in [&d.common, &h.common] {
        assert_eq!(
            (c.scale, c.instances, c.seed0, c.plugin_dir.as_ref()),
            (9, 100, 2_000_000, None)
        );
    }
    assert_eq!((d.vs.as_str(), d.model.as_ref()), ("rush", None));
    assert_eq!(
        (
            h.vs.as_str(),
            h.model.as_ref(),
            h.guard,
            h.common.params.as_ref()
        ),
        ("expert,heuristic", None, false, None)
    );
    let Cmd::EvalHrl(h) = parse(&["eval-hrl", "--guard", "--params", "p.toml"]) else {
        panic!("eval-hrl")
    };
    assert!(h.guard);
    assert_eq!(h.common.params.as_deref(), Some(Path::new("p.toml")));
    assert_eq!((d.common.fit_jitter, h.common.fit_jitter), (0.01, 0.01));
    let Cmd::EvalHrl(h) = parse(&["eval-hrl", "--fit-to", "heuristic", "--fit-jitter", "0.05"])
    else {
        panic!("eval-hrl")
    };
    assert_eq!(h.common.fit_jitter, 0.05);
    assert!(h.common.fit_config.is_empty());
    let Cmd::EvalHrl(h) = parse(&[
        "eval-hrl",
        "--fit-to",
        "heuristic",
        "--fit-config",
        "smooth=8",
        "--fit-config",
        "smooth_sigma=0.1",
    ]) else {
        panic!("eval-hrl")
    };
    assert_eq!(h.common.fit_config, ["smooth=8", "smooth_sigma=0.1"]);
    for bad in ["-1", "x"] {
        assert!(
            Cli::try_parse_from(["arena-train", "eval-hrl", "--fit-jitter", bad]).is_err(),
            "--fit-jitter {bad} refused"
        );
    }
}

/// The `arena-train` commands of README.md, docs/learning.md, docs/hrl.md and docs/results.md
/// (placeholders filled in, optional flags spelled out).
#[test]
fn the_documented_commands_parse() {
    for line in [
        "drl --scale 9 --vs expert,heuristic --plugin-dir target/release --episodes 2000 \
         --eval-every 200 --eval-instances 20 --noise-decay-steps 400000 \
         --out models/drl/v9.safetensors",
        "drl --scale 9 --vs expert,heuristic --plugin-dir target/release --episodes 2600 \
         --eval-every 200 --eval-instances 20 --checkpoint-every 200 --noise-decay-steps 400000 \
         --out models/drl/v9.safetensors",
        "drl --scale 9 --vs rush --episodes 4 --eval-every 0 --eval-instances 2",
        "eval-drl --scale 9 --vs expert,heuristic,rush --plugin-dir target/release",
        "eval-drl --scale 5 --vs expert,heuristic,rush --plugin-dir target/release --instances 100",
        "eval-drl --model old/v9.safetensors --vs expert,heuristic,rush",
        "eval-drl --scale 5 --model runs/wp/v5.safetensors --vs rush --fit-to heuristic --seed0 1000010 --instances 10",
        "hrl --scale 9 --vs expert,heuristic --no-feedback",
        "hrl --scale 9 --vs idle,rush,expert-paper,heuristic-paper \
         --params configs/params/authors.toml --imitate heuristic --init models/hrl/v9 \
         --imitation-only --dagger-episodes 1200 --episodes 1600 --eval-every 200 \
         --eval-instances 8 --eval-guard --checkpoint-every 200 --envs 8 --threads 2 \
         --plugin-dir target/release --lower-obs team --subgoals focus-waypoint \
         --out models/hrl/authors/v9 --quiet",
        "hrl --scale 9 --vs expert,heuristic --plugin-dir target/release --episodes 100000 \
         --max-env-steps 1800000 --eval-every 200 --noise-decay-steps 600000 \
         --epsilon-decay-steps 1000000 --out models/hrl/v9",
        "hrl --scale 9 --vs expert,heuristic --no-feedback --episodes 100000 \
         --max-env-steps 1800000 --eval-every 200 --checkpoint-every 100 \
         --noise-decay-steps 600000 --epsilon-decay-steps 1000000 --plugin-dir target/release \
         --out runs/full/hrl/v9 --resume --keep-last",
        "hrl --scale 5 --init models/hrl/v9 --shaping 0.5 --combat 1 --sector 0.5",
        "hrl --scale 9 --vs idle,rush,expert-paper,heuristic-paper --imitate heuristic \
         --dagger-episodes 1000 --imitation-only --episodes 1600 --eval-every 200 \
         --eval-instances 8 --checkpoint-every 200 --plugin-dir target/release \
         --lower-obs team --subgoals focus-waypoint --out models/hrl/v9 --quiet",
        "eval-hrl --scale 9 --model models/hrl/v9 --plugin-dir target/release",
        "eval-hrl --seed0 1000000 --instances 100",
    ] {
        parse(&line.split_whitespace().collect::<Vec<_>>());
    }
    parse(&[
        "plot-curves",
        "--out",
        "docs/img/drl_curves",
        "--title",
        "DRL (MADDPG) vs expert+heuristic",
        "DRL V5=models/drl/v5.curve.csv",
        "DRL V9=models/drl/v9.curve.csv",
    ]);
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The manifests of the shipped models (those the plugins embed: SPEC's rules and the authors'),
/// with their paths.
fn shipped_manifests() -> Vec<(PathBuf, learning::store::Manifest)> {
    let mut out = Vec::new();
    for dir in [
        "drl",
        "hrl",
        "hrl-fb",
        "drl/authors",
        "hrl/authors",
        "hrl-fb/authors",
    ] {
        let dir = repo().join("models").join(dir);
        let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for e in entries {
            let path = e.expect("entry").path();
            if path.extension().is_some_and(|x| x == "json") {
                let m = learning::store::Manifest::read(&path)
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                out.push((path, m));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// The command each shipped model was trained with still parses, and describes the run its
/// manifest records (scale, opponents, seeds, algorithm).
#[test]
fn the_shipped_models_commands_describe_their_runs() {
    let manifests = shipped_manifests();
    assert!(manifests.len() >= 34, "{} manifests", manifests.len());
    for (path, m) in manifests {
        let what = path.display();
        // The models the plugins ship for the authors' rules were trained under them (the
        // parameter file is read from the repository, the tests' directory being the crate's).
        let authors = path.parent().is_some_and(|d| d.ends_with("authors"));
        let params = repo().join("configs/params/authors.toml");
        let rules = authors.then_some(params.as_path());
        let params = params.display().to_string();
        let args: Vec<&str> = m
            .command
            .split_whitespace()
            .skip(1)
            .map(|a| match a {
                "configs/params/authors.toml" => params.as_str(),
                a => a,
            })
            .collect();
        let run = match parse(&args) {
            Cmd::Drl(a) => {
                assert_eq!(a.common.params.as_deref(), rules, "{what}");
                let (cfg, _) = drl_cli::train_config(&a).expect("config");
                assert_eq!(m.algorithm, "maddpg", "{what}");
                assert_eq!(cfg.opponent_name, m.opponent, "{what}");
                // The run wrote this manifest, or this model is a copy of the one it wrote
                // (a model shipped at another scale, docs/results.md "Copies across scales"):
                // then manifest and weights are those of the original, byte for byte.
                let wrote = cfg.run.out.with_extension("json");
                if wrote != path.strip_prefix(repo()).expect("in repo") {
                    for ext in ["json", "safetensors"] {
                        let original = repo().join(cfg.run.out.with_extension(ext));
                        let read = |p: &std::path::Path| {
                            std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                        };
                        assert!(
                            read(&original) == read(&path.with_extension(ext)),
                            "{what}: its command wrote {}, and it is no copy of that",
                            original.display()
                        );
                    }
                }
                cfg.run
            }
            Cmd::Hrl(a) => {
                let cfg = hrl_cli::train_config(&a);
                let algorithm = if cfg.feedback { "hrl" } else { "hrl-fb" };
                assert_eq!(m.algorithm, algorithm, "{what}");
                // The label is the opponents, then what an imitation run imitated.
                let label = match &cfg.imitation {
                    Some(im) => format!("{}; imitating {}", a.vs, im.teacher),
                    None => a.vs.clone(),
                };
                assert!(m.opponent.starts_with(&label), "{what}: {}", m.opponent);
                assert_eq!(m.hrl_subgoals.unwrap_or_default(), cfg.subgoals, "{what}");
                assert_eq!(a.common.params.as_deref(), rules, "{what}");
                cfg.run
            }
            other => panic!("{what}: {other:?}"),
        };
        assert_eq!(run.scale, m.scale, "{what}");
        assert_eq!(run.seed, m.seed, "{what}");
        assert_eq!(run.train_seeds(), m.train_seeds, "{what}");
        assert_eq!(run.eval_seeds(), m.eval_seeds, "{what}");
        assert_eq!(run.eval_seeds()[0], EVAL_SEED0);
    }
}

/// `arena-train plot-curves` reads the shipped learning curves, DRL's and HRL's side by side.
#[test]
fn the_shipped_curves_plot() {
    let dir = tempfile::tempdir().expect("dir");
    let prefix = dir.path().join("fig4");
    let curve = |label: &str, stem: &str| {
        format!(
            "{label}={}",
            repo().join(format!("models/{stem}.curve.csv")).display()
        )
    };
    let Cmd::PlotCurves(p) = parse(&[
        "plot-curves",
        "--out",
        prefix.to_str().expect("utf-8 path"),
        &curve("HRL V9", "hrl/v9"),
        &curve("HRL/FB V9", "hrl-fb/v9"),
        &curve("DRL V5", "drl/v5"),
        &curve("DRL V7", "drl/v7"),
        &curve("DRL V9", "drl/v9"),
    ]) else {
        panic!("plot-curves")
    };
    crate::plot_curves(p).expect("plotted");
    for ext in ["png", "svg"] {
        assert!(prefix.with_extension(ext).is_file(), "{ext}");
    }
}
