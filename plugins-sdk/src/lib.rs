//! # plugins-sdk: the contract between Swarm Arena and its strategy plugins
//!
//! A strategy plugin is a `cdylib` crate that depends on this crate alone. It implements
//! [`Strategy`] and exports it with [`export_strategy!`]; the arena loads it at run time, checks
//! that it was built against a compatible SDK with `panic = "unwind"`, creates one strategy per
//! side and match, and calls [`Strategy::decide`] once per step.
//!
//! Everything that crosses the boundary is `#[repr(C)]` and [`abi_stable::StableAbi`]:
//! [`MatchInfo`] (scale, side, seed, [`Params`], static [`MapInfo`], configuration), the
//! [`TeamView`] (one [`AgentView`] per living agent plus team intel) and the per-agent
//! [`Command`] (speed, heading, declared [`Task`] and subgoal). Coordinates are metres in the
//! world frame (origin at the field's lower-left corner, x right, y up) for both sides; angles
//! are radians, counter-clockwise from +x.
//!
//! ```
//! use plugins_sdk::{Command, MatchInfo, RVec, Strategy, TeamView, Task};
//!
//! /// Every agent walks east at half speed.
//! pub struct East;
//!
//! impl Strategy for East {
//!     const NAME: &'static str = "east";
//!     const VERSION: &'static str = "0.1.0";
//!     fn new(_info: &MatchInfo) -> Result<Self, String> {
//!         Ok(East)
//!     }
//!     fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
//!         for a in view.agents.iter() {
//!             let goal = a.me.pos + plugins_sdk::Vec2f::new(0.5, 0.0);
//!             out.push(Command { id: a.me.id, speed: 1.0, heading: 0.0, task: Task::Search, subgoal: goal });
//!         }
//!         Ok(())
//!     }
//! }
//!
//! plugins_sdk::export_strategy!(East);
//! # fn main() {}
//! ```
#![deny(missing_docs)]

#[allow(non_local_definitions)] // emitted by #[sabi_trait]
mod ffi;
mod geometry;
mod params;
mod strategy;
mod types;

pub use abi_stable;
pub use abi_stable::std_types::{RString, RVec};
pub use ffi::{
    FfiStrategy, FfiStrategy_TO, ROOT_MODULE_SYMBOL, StrategyBox, StrategyMod, StrategyModRef,
};
pub use geometry::{Circle, Rect, Vec2f};
pub use params::{IntelMode, Params};
pub use strategy::{Strategy, create_boxed, plugin_info};
pub use types::{
    AgentState, AgentView, AllyInfo, Command, EnemyInfo, MapInfo, MatchInfo, PluginInfo, Side,
    Task, TeamView,
};

/// The version of this SDK (its crate version). Plugins carry the one they were built against.
pub const SDK_VERSION: &str = env!("CARGO_PKG_VERSION");
