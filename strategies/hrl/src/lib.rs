//! `hrl`: the paper's bidirectional hierarchical RL (SPEC §8, paper §III) and its HRL/FB ablation.
//! Inference only; training is `arena-train hrl` (README, "Retraining").
//!
//! Every h steps each agent's upper layer (a double-DQN Q-network shared by the team) picks one
//! of the four tasks among the feasible ones; the task fixes the subgoal (search and escape from
//! the toolkit's trajectory prediction); every step the lower layer (a MADDPG actor shared by the
//! team) outputs speed and heading toward it. Every agent declares its task and subgoal. The
//! runtime is [`learning::hrl`].
//!
//! **Configuration** (TOML, all keys optional):
//! - `variant = "hrl"` (default) or `"hrl-fb"`: which shipped model family;
//! - `scale = 9`: the shipped scale to use (default: the nearest to the match's N; the
//!   generalisation preset pins 9);
//! - `rules = "spec"` (default) or `"authors"`: the shipped models trained under SPEC's rules,
//!   or those fine-tuned under the authors' rules (`configs/params/authors.toml`,
//!   `models/hrl*/authors/`) for the tournaments played under them;
//! - `model = "path/stem"`: own weights instead, `stem.upper.safetensors` and
//!   `stem.lower.safetensors` with their manifests (`stem.upper.json`, `stem.lower.json`) beside
//!   them, as `arena-train hrl --out stem` writes them;
//! - `shield = true` (default false): the learned commands go through [`learning::shield`], which
//!   replaces a step near an enemy that its one-step threat model scores clearly worse than an
//!   alternative — a variant of its own, reported apart, never Table I's HRL;
//! - `guard = false` (default true, chosen on the validation seeds: docs/results.md, "The wall
//!   guard"): without it the learned commands do not go through [`learning::guard`], which
//!   turns a step an obstacle would cut to the nearest heading it would not (before the
//!   shield, when both are on).
//!
//! The shipped models (`models/hrl/`, `models/hrl-fb/`, V5, V7, V9, and their `authors/`
//! counterparts) are embedded at build time
//! with `include_bytes!`, so the plugin needs no files at run time.

use std::path::{Path, PathBuf};

use learning::burn::tensor::Device;
use learning::guard::WallGuard;
use learning::hrl::{HrlRuntime, HrlSubgoals, LOWER_DIM, LowerLayout, TASK_COUNT, UPPER_DIM};
use learning::maddpg::{ACTION_DIM, Actor};
use learning::mlp::{Head, Mlp, rows, to_vec};
use learning::shield::Shield;
use learning::store::{Manifest, load_weights, load_weights_bytes, manifest_path, model_rules};
use plugins_sdk::{Command, MatchInfo, RVec, Strategy, TeamView};

/// One shipped network: its manifest and weights.
struct Net {
    manifest: &'static str,
    weights: &'static [u8],
    name: &'static str,
}

/// A shipped model: variant, scale, the rules it was trained under, upper and lower networks.
struct Shipped {
    variant: &'static str,
    scale: u32,
    rules: &'static str,
    upper: Net,
    lower: Net,
}

macro_rules! shipped {
    ($variant:literal, $scale:literal) => {
        shipped!($variant, $scale, "spec", "")
    };
    ($variant:literal, $scale:literal, "authors") => {
        shipped!($variant, $scale, "authors", "authors/")
    };
    ($variant:literal, $scale:literal, $rules:literal, $dir:literal) => {
        Shipped {
            variant: $variant,
            scale: $scale,
            rules: $rules,
            upper: Net {
                manifest: include_str!(concat!(
                    "../../../models/",
                    $variant,
                    "/",
                    $dir,
                    "v",
                    $scale,
                    ".upper.json"
                )),
                weights: include_bytes!(concat!(
                    "../../../models/",
                    $variant,
                    "/",
                    $dir,
                    "v",
                    $scale,
                    ".upper.safetensors"
                )),
                name: concat!("models/", $variant, "/", $dir, "v", $scale, ".upper"),
            },
            lower: Net {
                manifest: include_str!(concat!(
                    "../../../models/",
                    $variant,
                    "/",
                    $dir,
                    "v",
                    $scale,
                    ".lower.json"
                )),
                weights: include_bytes!(concat!(
                    "../../../models/",
                    $variant,
                    "/",
                    $dir,
                    "v",
                    $scale,
                    ".lower.safetensors"
                )),
                name: concat!("models/", $variant, "/", $dir, "v", $scale, ".lower"),
            },
        }
    };
}

const SHIPPED: [Shipped; 12] = [
    shipped!("hrl", 5),
    shipped!("hrl", 7),
    shipped!("hrl", 9),
    shipped!("hrl-fb", 5),
    shipped!("hrl-fb", 7),
    shipped!("hrl-fb", 9),
    shipped!("hrl", 5, "authors"),
    shipped!("hrl", 7, "authors"),
    shipped!("hrl", 9, "authors"),
    shipped!("hrl-fb", 5, "authors"),
    shipped!("hrl-fb", 7, "authors"),
    shipped!("hrl-fb", 9, "authors"),
];

/// The plugin's configuration (TOML).
#[derive(Debug, Default)]
struct Config {
    variant: Option<String>,
    scale: Option<u32>,
    rules: Option<String>,
    model: Option<PathBuf>,
}

/// The HRL strategy of one side of one match.
pub struct Hrl {
    runtime: HrlRuntime,
    upper: Mlp,
    lower: Actor,
    shield: Option<Shield>,
    guard: Option<WallGuard>,
    device: Device,
    obs: Vec<f32>,
    cmds: Vec<Command>,
}

/// The shipped model of `variant` for `rules` nearest to `scale` (ties to the larger).
fn shipped_for(variant: &str, rules: &str, scale: u32) -> Option<&'static Shipped> {
    SHIPPED
        .iter()
        .filter(|s| s.variant == variant && s.rules == rules)
        .min_by_key(|s| (s.scale.abs_diff(scale), u32::MAX - s.scale))
}

fn check(m: &Manifest, dim: usize, outputs: usize, what: &str) -> Result<(), String> {
    // A lower network says its layout by its input width (the paper's or with the engagement
    // block); any other width is refused below, naming the one the paper's layout needs.
    let dim = match LowerLayout::from_dim(m.input_dim) {
        Some(l) if dim == LOWER_DIM => l.dim(),
        _ => dim,
    };
    m.check_layout_dim(dim)
        .map_err(|e| format!("{what}: {e}"))?;
    // A lower actor says its head by its output width: the continuous one's, or a binned one's.
    let binned = outputs == ACTION_DIM && learning::heading_bins::bins_of(m.output_dim).is_some();
    if m.output_dim != outputs && !binned {
        return Err(format!(
            "{what}: {} outputs, this build needs {outputs}; retrain it (README, \"Retraining\")",
            m.output_dim
        ));
    }
    Ok(())
}

fn load_file(
    stem: &Path,
    part: &str,
    dim: usize,
    outputs: usize,
    device: &Device,
) -> Result<(Mlp, Manifest), String> {
    let path = PathBuf::from(format!("{}.{part}.safetensors", stem.display()));
    let mpath = manifest_path(&path);
    let m = Manifest::read(&mpath).map_err(|e| {
        format!(
            "model = {:?}: the {part} network's manifest {} is needed beside it: {e}",
            stem,
            mpath.display()
        )
    })?;
    check(&m, dim, outputs, &path.display().to_string())?;
    let net = load_weights(&path, m.input_dim, &m.hidden, m.output_dim, device)
        .map_err(|e| e.to_string())?;
    Ok((net, m))
}

fn load_shipped(
    net: &Net,
    dim: usize,
    outputs: usize,
    device: &Device,
) -> Result<(Mlp, Manifest), String> {
    let m = Manifest::parse(net.manifest, Path::new(net.name)).map_err(|e| e.to_string())?;
    check(&m, dim, outputs, net.name)?;
    let mlp = load_weights_bytes(
        net.weights,
        net.name,
        m.input_dim,
        &m.hidden,
        m.output_dim,
        device,
    )
    .map_err(|e| e.to_string())?;
    Ok((mlp, m))
}

/// Both networks for `config` at match scale N, and the subgoal rule the lower one's manifest
/// names (absent: the paper's).
fn load(config: &Config, scale: u32, device: &Device) -> Result<(Mlp, Mlp, HrlSubgoals), String> {
    let both = |(upper, _): (Mlp, Manifest), (lower, m): (Mlp, Manifest)| {
        (upper, lower, m.hrl_subgoals.unwrap_or_default())
    };
    if let Some(stem) = &config.model {
        if config.variant.is_some() || config.scale.is_some() || config.rules.is_some() {
            return Err(
                "hrl: `model` replaces the shipped models; drop `variant`, `scale` and `rules`"
                    .into(),
            );
        }
        return Ok(both(
            load_file(stem, "upper", UPPER_DIM, TASK_COUNT, device)?,
            load_file(stem, "lower", LOWER_DIM, ACTION_DIM, device)?,
        ));
    }
    let variant = config.variant.as_deref().unwrap_or("hrl");
    if !matches!(variant, "hrl" | "hrl-fb") {
        return Err(format!(
            "hrl: unknown variant {variant:?}; use variant = \"hrl\" or \"hrl-fb\""
        ));
    }
    let rules = model_rules("hrl", config.rules.as_deref())?;
    let want = config.scale.unwrap_or(scale);
    let s = shipped_for(variant, rules, want)
        .ok_or_else(|| format!("hrl: no shipped {variant} model"))?;
    if config.scale.is_some_and(|k| k != s.scale) {
        return Err(format!(
            "hrl: no shipped {variant} model for scale {want}; shipped scales are 5, 7 and 9"
        ));
    }
    Ok(both(
        load_shipped(&s.upper, UPPER_DIM, TASK_COUNT, device)?,
        load_shipped(&s.lower, LOWER_DIM, ACTION_DIM, device)?,
    ))
}

impl Strategy for Hrl {
    const NAME: &'static str = "hrl";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "the paper's bidirectional HRL: double-DQN task allocation over MADDPG path planning; config: variant = \"hrl\"|\"hrl-fb\", scale = N, rules = \"spec\"|\"authors\", model = \"stem\", shield = true|false, guard = true (default)|false";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let cfg = plugins_sdk::PluginConfig::parse(
            Self::NAME,
            info.config.as_str(),
            &["variant", "scale", "rules", "model", "shield", "guard"],
        )?;
        let config = Config {
            variant: cfg.get_opt("variant")?,
            scale: cfg.get_opt("scale")?,
            rules: cfg.get_opt("rules")?,
            model: cfg.get_opt("model")?,
        };
        let device = Device::flex();
        let (upper, lower, subgoals) = load(&config, info.scale, &device)?;
        let layout = LowerLayout::from_dim(lower.input_dim()).unwrap_or_default();
        Ok(Hrl {
            runtime: HrlRuntime::new(info)
                .with_lower_layout(layout)
                .with_subgoals(subgoals),
            upper,
            lower: Actor::new(lower, device.clone()),
            shield: cfg.get("shield", false)?.then(|| Shield::new(info)),
            guard: cfg.get("guard", true)?.then(|| WallGuard::new(info)),
            device,
            obs: Vec::new(),
            cmds: Vec::new(),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.runtime.observe(view);
        let (upper, device) = (&self.upper, &self.device);
        self.runtime.decide_tasks_greedy(view, &mut |obs, n| {
            to_vec(upper.forward(rows(obs.to_vec(), n, UPPER_DIM, device), Head::Linear))
        });
        self.runtime.follow_targets(view);
        self.runtime.lower_obs(view, &mut self.obs);
        let actions = if self.runtime.lower_layout().sequential() {
            let lower = &self.lower;
            self.runtime
                .act_in_order(view, &mut self.obs, &mut |_, row| {
                    let u = lower.act(row, 1);
                    [u[0], u[1]]
                })
        } else {
            self.lower.act(&self.obs, view.agents.len())
        };
        self.runtime.commands(view, &actions, &mut self.cmds);
        if let Some(guard) = self.guard.as_mut() {
            guard.apply(view, &mut self.cmds);
        }
        if let Some(shield) = self.shield.as_mut() {
            shield.apply(view, &mut self.cmds);
        }
        out.extend(self.cmds.iter().copied());
        Ok(())
    }
}

plugins_sdk::export_strategy!(Hrl);

#[cfg(test)]
mod tests {
    use super::*;
    use learning::store::MODEL_RULES;

    #[test]
    fn nearest_shipped_scale_per_variant_and_rules() {
        for rules in MODEL_RULES {
            assert_eq!(shipped_for("hrl", rules, 3).map(|s| s.scale), Some(5));
            assert_eq!(shipped_for("hrl", rules, 8).map(|s| s.scale), Some(9));
            assert_eq!(shipped_for("hrl-fb", rules, 20).map(|s| s.scale), Some(9));
            assert!(shipped_for("drl", rules, 9).is_none());
        }
        let authors = shipped_for("hrl", "authors", 5).expect("authors' V5");
        assert_eq!(authors.upper.name, "models/hrl/authors/v5.upper");
        assert!(shipped_for("hrl", "paper", 5).is_none());
    }

    /// A lower actor's output width names its head: the continuous one's (2) and a binned
    /// one's (1 + B) load; any other width is refused, naming it.
    #[test]
    fn a_lower_actor_is_checked_by_its_output_width() {
        let s = shipped_for("hrl", "spec", 5).expect("V5");
        let mut m = Manifest::parse(s.lower.manifest, Path::new(s.lower.name)).expect("manifest");
        for ok in [ACTION_DIM, learning::heading_bins::outputs(32)] {
            m.output_dim = ok;
            check(&m, LOWER_DIM, ACTION_DIM, "lower").expect("a lower actor's width");
        }
        m.output_dim = 3;
        let e = check(&m, LOWER_DIM, ACTION_DIM, "lower").expect_err("3 outputs");
        assert!(e.contains("3 outputs"), "{e}");
        // The upper network's width is exact.
        let mut u = Manifest::parse(s.upper.manifest, Path::new(s.upper.name)).expect("manifest");
        u.output_dim = 1 + 32;
        assert!(check(&u, UPPER_DIM, TASK_COUNT, "upper").is_err());
    }

    #[test]
    fn every_shipped_model_loads_and_bad_configurations_are_refused() {
        let dev = Device::flex();
        for (v, rules) in [
            ("hrl", None),
            ("hrl-fb", None),
            ("hrl", Some("authors")),
            ("hrl-fb", Some("authors")),
        ] {
            for k in [5, 7, 9] {
                let c = Config {
                    variant: Some(v.into()),
                    scale: Some(k),
                    rules: rules.map(str::to_string),
                    model: None,
                };
                let (u, l, rule) = load(&c, 3, &dev).expect("shipped model loads");
                // Every shipped model has the team block and steers by the team's focus
                // (V7 and V9 were trained so, V5 and V7 now ship V9's copies), but for HRL's V5
                // under the authors' rules, fine-tuned from the V5 clone with focus subgoals
                // (docs/hrl.md, "Shipped"; docs/results.md, "Copies across scales").
                let want = if k == 5 && v == "hrl" && rules.is_some() {
                    (LowerLayout::Team.dim(), HrlSubgoals::Focus)
                } else {
                    (LowerLayout::Team.dim(), HrlSubgoals::FocusWaypoint)
                };
                assert_eq!(u.input_dim(), UPPER_DIM);
                assert_eq!((l.input_dim(), rule), want, "{v} v{k}");
            }
        }
        // The paper recipe's networks, kept beside the shipped ones, load by path.
        for v in ["hrl", "hrl-fb"] {
            let c = Config {
                model: Some(PathBuf::from(format!(
                    "{}/../../models/{v}/paper-recipe",
                    env!("CARGO_MANIFEST_DIR")
                ))),
                ..Config::default()
            };
            let (u, l, rule) = load(&c, 9, &dev).expect("paper recipe loads");
            assert_eq!(
                (u.input_dim(), l.input_dim(), rule),
                (UPPER_DIM, LOWER_DIM, HrlSubgoals::Paper)
            );
        }
        let refused = [
            (
                Config {
                    variant: Some("hrl-xx".into()),
                    ..Config::default()
                },
                "unknown variant",
            ),
            (
                Config {
                    scale: Some(6),
                    ..Config::default()
                },
                "shipped scales",
            ),
            (
                Config {
                    rules: Some("spek".into()),
                    ..Config::default()
                },
                "unknown rules \"spek\"",
            ),
            (
                Config {
                    rules: Some("authors".into()),
                    model: Some("/some/stem".into()),
                    ..Config::default()
                },
                "drop `variant`, `scale` and `rules`",
            ),
            (
                Config {
                    model: Some("/nonexistent/stem".into()),
                    ..Config::default()
                },
                "manifest",
            ),
        ];
        for (bad, why) in refused {
            let e = load(&bad, 9, &dev).map(|_| ()).unwrap_err();
            assert!(e.contains(why), "{bad:?}: {e}");
        }
    }
}
