//! `mlp`: plays any actor exported from Python (or anywhere else) as safetensors weights with a
//! JSON manifest, inference only. The observation is the Rust encoder's ([`learning::obs`], the
//! goal slot set to the nearest intel enemy, as [`learning::drl::DrlCodec`] does) and the two
//! outputs per agent map to speed and heading as in [`learning::action`], so a policy trained in
//! `swarm_arena`'s Python environment sees here exactly what it saw there.
//!
//! **Configuration** (TOML): `model = "path/to/policy.safetensors"`; its manifest is the same
//! path with the extension `.json` (see [`model`] for the format, `docs/python.md` for
//! exporting from numpy or PyTorch). A missing key, file or an incompatible manifest (another
//! observation layout, shapes that do not chain, an unknown activation) refuses the strategy at
//! creation with a message that says what to fix.

pub mod model;

use std::path::PathBuf;

use learning::drl::DrlCodec;
use plugins_sdk::{Command, MatchInfo, PluginConfig, RVec, Strategy, TeamView};

use crate::model::MlpModel;

/// What to write when the model key is missing.
const NEEDS_MODEL: &str = "the mlp strategy needs a model: pass its configuration, e.g. --blue-config 'model = \"path/to/policy.safetensors\"' (the manifest policy.json must sit beside it; see docs/python.md, \"Export to a plugin\")";

/// The MLP strategy of one side of one match.
pub struct Mlp {
    codec: DrlCodec,
    model: MlpModel,
    obs: Vec<f32>,
    actions: Vec<f32>,
    cmds: Vec<Command>,
}

impl Mlp {
    /// The strategy for a match, with an already loaded model.
    pub fn with_model(info: &MatchInfo, model: MlpModel) -> Mlp {
        Mlp {
            codec: DrlCodec::new(&info.map, &info.params, info.scale),
            model,
            obs: Vec::new(),
            actions: Vec::new(),
            cmds: Vec::new(),
        }
    }
}

/// The plugin's configuration (TOML, read by the SDK's `PluginConfig`): the weights file `model`
/// (its manifest beside it with the extension `.json`), unknown keys refused.
fn parse_config(text: &str) -> Result<Option<PathBuf>, String> {
    let cfg = PluginConfig::parse("mlp", text, &["model"]).map_err(|e| e.to_string())?;
    cfg.get_opt("model").map_err(|e| e.to_string())
}

impl Strategy for Mlp {
    const NAME: &'static str = "mlp";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str =
        "an actor exported from Python (safetensors + JSON manifest); config: model = \"path\"";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let path = parse_config(info.config.as_str())?.ok_or_else(|| NEEDS_MODEL.to_owned())?;
        let model = MlpModel::load(&path).map_err(|e| e.to_string())?;
        Ok(Mlp::with_model(info, model))
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        self.codec.observe(view, &mut self.obs);
        self.model.forward_rows(&self.obs, &mut self.actions);
        self.codec.commands(view, &self.actions, &mut self.cmds);
        out.extend(self.cmds.iter().copied());
        Ok(())
    }
}

plugins_sdk::export_strategy!(Mlp);

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{MapInfo, Params, Side};

    #[test]
    fn a_missing_model_key_names_the_fix() {
        let info = MatchInfo {
            scale: 3,
            side: Side::Blue,
            seed: 0,
            params: Params::default(),
            map: MapInfo {
                width: 30.0,
                height: 20.0,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: "".into(),
        };
        let err = match Mlp::new(&info) {
            Err(e) => e,
            Ok(_) => panic!("an empty configuration must be refused"),
        };
        assert!(err.contains("model = "), "{err}");
        let err = parse_config("modell = 1").expect_err("unknown key refused");
        assert!(err.contains("allowed key"), "{err}");
    }
}
