//! `idle`: every agent stands still, facing where it spawned facing. The naive floor every real
//! strategy must crush.

use plugins_sdk::{Command, MatchInfo, PluginConfig, RVec, Strategy, TeamView};

/// Stands still.
pub struct Idle;

impl Strategy for Idle {
    const NAME: &'static str = "idle";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "every agent stands still (naive baseline)";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        // No keys: any setting is refused, so a typo never passes silently.
        PluginConfig::parse(Self::NAME, info.config.as_str(), &[])?;
        Ok(Idle)
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        out.extend(
            view.agents
                .iter()
                .map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)),
        );
        Ok(())
    }
}

plugins_sdk::export_strategy!(Idle);
