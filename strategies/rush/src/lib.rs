//! `rush`: every agent heads straight for the nearest known enemy at full speed, with no
//! planning and no obstacle avoidance. The naive baseline every real strategy must crush.

use plugins_sdk::{
    Command, EnemyInfo, MatchInfo, PluginConfig, RVec, Strategy, Task, TeamView, Vec2f,
};

/// Heads for the nearest known enemy.
pub struct Rush {
    max_speed: f32,
    centre: Vec2f,
}

impl Strategy for Rush {
    const NAME: &'static str = "rush";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str =
        "every agent heads straight for the nearest known enemy (naive baseline)";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        // No keys: any setting is refused, so a typo never passes silently.
        PluginConfig::parse(Self::NAME, info.config.as_str(), &[])?;
        Ok(Rush {
            max_speed: info.params.max_speed,
            centre: Vec2f::new(0.5 * info.map.width, 0.5 * info.map.height),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        for a in view.agents.iter() {
            let me = a.me.pos;
            // Team intel first; in `local` intel mode it may be empty, then the agent's own view.
            let nearest = |list: &[EnemyInfo]| {
                list.iter()
                    .map(|e| e.pos)
                    .min_by(|x, y| me.distance(*x).total_cmp(&me.distance(*y)))
            };
            let cmd = match nearest(&view.intel).or_else(|| nearest(&a.enemies)) {
                Some(target) => Command::toward(a.me.id, me, target, self.max_speed, Task::Chase),
                None => Command::toward(a.me.id, me, self.centre, self.max_speed, Task::Search),
            };
            out.push(cmd);
        }
        Ok(())
    }
}

plugins_sdk::export_strategy!(Rush);
