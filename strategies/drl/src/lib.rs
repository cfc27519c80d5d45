//! `drl`: the paper's single-layer DRL baseline (SPEC §8) — the shared MADDPG actor maps each
//! agent's observation straight to speed and heading. Inference only; training is
//! `arena-train drl` (see the README's "Retraining").
//!
//! **Weights.** The models shipped in `models/drl/` (V5, V7, V9) are embedded in the plugin at
//! build time with `include_bytes!`, so the plugin needs no files at run time and cannot pick up a
//! stale copy. A match at scale N uses the model trained at the nearest shipped scale (V9 for
//! N ≥ 8). `rules = "authors"` picks the models fine-tuned under the authors' rules instead
//! (`models/drl/authors/`, `configs/params/authors.toml`; `"spec"`, the default, those trained
//! under SPEC's). The configuration overrides both: `model = "path/to/actor.safetensors"` (its
//! manifest `path/to/actor.json` must sit beside it; the observation layout is checked).
//!
//! **Shield** (`shield = true`, off by default; a variant of its own, never Table I's DRL): the
//! learned commands go through [`learning::shield`], which replaces a step near an enemy that
//! its one-step threat model scores clearly worse than an alternative.
//!
//! **Wall guard** (`guard = true`, off by default): the learned commands go through
//! [`learning::guard`], which turns a step an obstacle would cut to the nearest heading it would
//! not (before the shield, when both are on).
//!
//! **Goal slot.** The observation's goal slot holds what the model's manifest names in
//! `drl_goal` (`enemy`, the paper's, when absent; `waypoint`: the planner's next waypoint
//! toward the nearest known enemy; `focus`: the same toward the known enemy nearest the team's
//! centroid; [`learning::drl::DrlGoal`]). Likewise the feature set, `drl_features`
//! (`base`, the paper's, when absent; `team`: the base observation followed by the team block
//! of [`learning::drl::DrlFeatures::Team`]).
//!
//! **Declared task and subgoal.** `Chase` when an enemy is in the agent's window, else `Search`;
//! the subgoal is the point it is heading to, `p + h·δt·v` (SPEC §5).

use std::path::{Path, PathBuf};

use learning::burn::tensor::Device;
use learning::drl::{DrlCodec, DrlInput};
use learning::guard::WallGuard;
use learning::maddpg::Actor;
use learning::shield::Shield;
use learning::store::{Manifest, load_weights, load_weights_bytes, manifest_path, model_rules};
use plugins_sdk::{Command, MatchInfo, RVec, Strategy, TeamView};

/// A shipped model: the rules it was trained under, the scale, its manifest and weights.
struct Shipped {
    rules: &'static str,
    scale: u32,
    manifest: &'static str,
    weights: &'static [u8],
    name: &'static str,
}

macro_rules! shipped {
    ($scale:literal) => {
        shipped!("spec", "", $scale)
    };
    ($scale:literal, "authors") => {
        shipped!("authors", "authors/", $scale)
    };
    ($rules:literal, $dir:literal, $scale:literal) => {
        Shipped {
            rules: $rules,
            scale: $scale,
            manifest: include_str!(concat!("../../../models/drl/", $dir, "v", $scale, ".json")),
            weights: include_bytes!(concat!(
                "../../../models/drl/",
                $dir,
                "v",
                $scale,
                ".safetensors"
            )),
            name: concat!("models/drl/", $dir, "v", $scale),
        }
    };
}

const SHIPPED: [Shipped; 6] = [
    shipped!(5),
    shipped!(7),
    shipped!(9),
    shipped!(5, "authors"),
    shipped!(7, "authors"),
    shipped!(9, "authors"),
];

/// The plugin's configuration (TOML).
#[derive(Debug, Default)]
struct Config {
    /// Weights file overriding the shipped model.
    model: Option<PathBuf>,
    /// Which rules the shipped model was trained under (`spec` when absent).
    rules: Option<String>,
}

/// The DRL strategy of one side of one match.
pub struct Drl {
    codec: DrlCodec,
    actor: Actor,
    shield: Option<Shield>,
    guard: Option<WallGuard>,
    obs: Vec<f32>,
    goals: Vec<Option<plugins_sdk::Vec2f>>,
    cmds: Vec<Command>,
}

/// The shipped model for `rules` (one of [`learning::store::MODEL_RULES`]) and scale N: the nearest trained scale
/// (ties to the larger).
fn shipped_for(rules: &str, scale: u32) -> Option<&'static Shipped> {
    SHIPPED
        .iter()
        .filter(|s| s.rules == rules)
        .min_by_key(|s| (s.scale.abs_diff(scale), u32::MAX - s.scale))
}

/// The actor and the input (goal slot, feature set) its manifest says it was trained with.
fn load_actor(config: &Config, scale: u32) -> Result<(Actor, DrlInput), String> {
    let device = Device::flex();
    let (manifest, net) = match &config.model {
        Some(_) if config.rules.is_some() => {
            return Err("drl: `model` replaces the shipped models; drop `rules`".into());
        }
        Some(path) => {
            let mpath = manifest_path(path);
            let manifest = Manifest::read(&mpath).map_err(|e| {
                format!(
                    "model = {:?}: its manifest {} is needed beside it: {e}",
                    path,
                    mpath.display()
                )
            })?;
            manifest
                .check_layout_dim(manifest.drl_input().obs_dim())
                .map_err(|e| format!("model = {path:?}: {e}"))?;
            let net = load_weights(
                Path::new(path),
                manifest.input_dim,
                &manifest.hidden,
                manifest.output_dim,
                &device,
            );
            (manifest, net)
        }
        None => {
            let rules = model_rules("drl", config.rules.as_deref())?;
            let s = shipped_for(rules, scale).ok_or("drl: no shipped model")?;
            let manifest =
                Manifest::parse(s.manifest, Path::new(s.name)).map_err(|e| e.to_string())?;
            manifest
                .check_layout_dim(manifest.drl_input().obs_dim())
                .map_err(|e| e.to_string())?;
            let net = load_weights_bytes(
                s.weights,
                s.name,
                manifest.input_dim,
                &manifest.hidden,
                manifest.output_dim,
                &device,
            );
            (manifest, net)
        }
    };
    let net = net.map_err(|e| e.to_string())?;
    Ok((Actor::new(net, device), manifest.drl_input()))
}

impl Strategy for Drl {
    const NAME: &'static str = "drl";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "single-layer MADDPG actor shared by the team (paper's DRL baseline); config: model = \"path\", rules = \"spec\"|\"authors\", shield = true|false, guard = true|false";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let cfg = plugins_sdk::PluginConfig::parse(
            Self::NAME,
            info.config.as_str(),
            &["model", "rules", "shield", "guard"],
        )?;
        let config = Config {
            model: cfg.get_opt("model")?,
            rules: cfg.get_opt("rules")?,
        };
        let (actor, input) = load_actor(&config, info.scale)?;
        let shield = cfg.get("shield", false)?.then(|| Shield::new(info));
        let guard = cfg.get("guard", false)?.then(|| WallGuard::new(info));
        Ok(Drl {
            codec: DrlCodec::with_input(&info.map, &info.params, info.scale, input),
            actor,
            shield,
            guard,
            obs: Vec::new(),
            goals: Vec::new(),
            cmds: Vec::new(),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.codec.goals(view, &mut self.goals);
        self.codec.observe_with(view, &self.goals, &mut self.obs);
        let actions = self.actor.act(&self.obs, view.agents.len());
        self.codec
            .commands_with(view, &self.goals, &actions, &mut self.cmds);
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

plugins_sdk::export_strategy!(Drl);

#[cfg(test)]
mod tests {
    use super::*;
    use learning::store::MODEL_RULES;

    #[test]
    fn nearest_shipped_scale_per_rules() {
        for rules in MODEL_RULES {
            let scale = |n| shipped_for(rules, n).map(|s| s.scale);
            assert_eq!(scale(3), Some(5));
            assert_eq!(scale(6), Some(7));
            assert_eq!(scale(8), Some(9));
            assert_eq!(scale(20), Some(9));
        }
        assert_eq!(
            shipped_for("authors", 9).map(|s| s.name),
            Some("models/drl/authors/v9")
        );
        assert!(shipped_for("paper", 9).is_none());
    }

    #[test]
    fn shipped_models_load_and_bad_rules_are_refused() {
        for s in &SHIPPED {
            let c = Config {
                rules: Some(s.rules.into()),
                ..Config::default()
            };
            let (a, input) = load_actor(&c, s.scale).expect("shipped model loads");
            assert_eq!(a.net.input_dim(), input.obs_dim(), "{}", s.name);
        }
        let bad = Config {
            rules: Some("spek".into()),
            ..Config::default()
        };
        let Err(e) = load_actor(&bad, 9) else {
            panic!("unknown rules accepted")
        };
        assert!(e.contains("unknown rules \"spek\""), "{e}");
        let both = Config {
            rules: Some("authors".into()),
            model: Some("m.safetensors".into()),
        };
        let Err(e) = load_actor(&both, 9) else {
            panic!("model and rules both accepted")
        };
        assert!(e.contains("drop `rules`"), "{e}");
    }
}
