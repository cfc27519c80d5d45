//! `faulty`: a test-only plugin that misbehaves on purpose, chosen by its configuration:
//!
//! ```toml
//! fault = "panic"        # panic | error | nan | wrong_count | wrong_id | duplicate_id | slow | hang | bad_config
//! at_step = 3            # first step that misbehaves (default 0)
//! sleep_ms = 50          # for `slow`: how long each call sleeps
//! ```
//!
//! Before `at_step` it stands still like `idle`. Its file is `libmock_faulty.so`, outside the
//! `strategy_*` naming scheme, so `arena plugins` never lists it.

use std::time::Duration;

use plugins_sdk::{Command, MatchInfo, PluginConfig, RVec, Strategy, TeamView};

/// A strategy that faults on purpose.
pub struct Faulty {
    fault: String,
    at_step: u32,
    sleep_ms: u64,
}

impl Strategy for Faulty {
    const NAME: &'static str = "faulty";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "test-only plugin that faults on purpose";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let cfg = PluginConfig::parse(
            Self::NAME,
            info.config.as_str(),
            &["fault", "at_step", "sleep_ms"],
        )?;
        let fault: String = cfg.get("fault", "panic".to_owned())?;
        if fault == "bad_config" {
            return Err("invalid configuration: fault = \"bad_config\"".to_owned());
        }
        let at_step = cfg.get("at_step", 0)?;
        let sleep_ms = cfg.get("sleep_ms", 50)?;
        Ok(Faulty {
            fault,
            at_step,
            sleep_ms,
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        out.extend(
            view.agents
                .iter()
                .map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)),
        );
        if view.step < self.at_step {
            return Ok(());
        }
        match self.fault.as_str() {
            "panic" => panic!("faulty plugin panics at step {}", view.step),
            "error" => {
                return Err(format!(
                    "faulty plugin returns an error at step {}",
                    view.step
                ));
            }
            "nan" => {
                if let Some(c) = out.first_mut() {
                    c.speed = f32::NAN;
                }
            }
            "wrong_count" => {
                out.pop();
            }
            "wrong_id" => {
                if let Some(c) = out.first_mut() {
                    c.id = 1000;
                }
            }
            "duplicate_id" if out.len() >= 2 => out[1].id = out[0].id,
            "slow" => std::thread::sleep(Duration::from_millis(self.sleep_ms)),
            "hang" => loop {
                std::thread::sleep(Duration::from_secs(3600));
            },
            _ => {}
        }
        Ok(())
    }
}

plugins_sdk::export_strategy!(Faulty);
