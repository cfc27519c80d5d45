//! # plugins-sdk: the contract between Swarm Arena and its strategy plugins
//!
//! A strategy plugin is a crate with `crate-type = ["cdylib", "rlib"]` that depends on this crate
//! alone. It implements [`Strategy`] and exports it with [`export_strategy!`]; the arena loads the
//! library at run time, checks that it was built against a compatible SDK with
//! `panic = "unwind"`, creates one strategy per side and match with [`Strategy::new`], and calls
//! [`Strategy::decide`] once per step. `arena new-plugin NAME` scaffolds such a crate, and the
//! checkout's `docs/authoring-plugins.md` walks from nothing to a tournament.
//!
//! ## What crosses the boundary
//!
//! Everything is `#[repr(C)]` and [`abi_stable::StableAbi`], so the arena checks the layouts when
//! it loads a plugin:
//!
//! - once per match, [`MatchInfo`]: scale N, [`Side`], a seed for the strategy's own random
//!   numbers, the [`Params`] in force, the static [`MapInfo`] (obstacles as [`Rect`]s and their
//!   covering [`Circle`]s) and the strategy's own configuration text;
//! - every step, a [`TeamView`]: one [`AgentView`] per living agent (its exact [`AgentState`],
//!   the allies it hears from as [`AllyInfo`], the enemies it sees as [`EnemyInfo`]) and the team
//!   intel on enemies;
//! - the answer, one [`Command`] per living agent: speed, heading, the declared [`Task`] and
//!   subgoal;
//! - when someone watches (a replay or trace is written), the optional debug marks of
//!   [`Strategy::debug`]: a short label and a few points and lines per agent ([`DebugSink`]).
//!
//! [`PluginConfig`] reads the strategy's own configuration (`key = value` lines, unknown keys
//! refused) without a parser of the plugin's own.
//!
//! Units and frames: positions are metres in the world frame, the same for both sides (origin
//! at the field's lower-left corner, x right, y up; blue starts on the left, red on the right);
//! velocities are m/s; angles are radians counter-clockwise from +x, in [−π, π]; one step lasts
//! [`Params::dt`] (0.1 s).
//!
//! ## The rules a `decide` call must keep
//!
//! Each answer holds exactly one command per agent of [`TeamView::agents`], with that agent's
//! id, and finite numbers. A panic, an `Err`, a wrong count or id, a NaN or a call longer than
//! [`Params::hang_limit`] is a fault: the match is lost by forfeit (the run goes on). A mean
//! decision time over δt marks the team "not real time". Use [`MatchInfo::seed`] as the only
//! source of randomness (no clock, no OS entropy, no state shared between matches), so that the
//! same seed always gives the same match. `arena check-plugin` checks all of this.
//!
//! ## A complete plugin
//!
//! ```
//! use plugins_sdk::{Command, MatchInfo, RVec, Strategy, Task, TeamView, Vec2f};
//!
//! /// Every agent walks east, at a speed read from the configuration.
//! pub struct East {
//!     speed: f32,
//! }
//!
//! impl Strategy for East {
//!     const NAME: &'static str = "east";
//!     const VERSION: &'static str = "0.1.0";
//!     const DESCRIPTION: &'static str = "every agent walks east";
//!
//!     fn new(info: &MatchInfo) -> Result<Self, String> {
//!         // `info.config` is the strategy's own TOML text ("" when none was given).
//!         let speed = match info.config.as_str().trim() {
//!             "" => info.params.max_speed,
//!             other => return Err(format!("east takes no configuration, got `{other}`")),
//!         };
//!         Ok(East { speed })
//!     }
//!
//!     fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
//!         for a in view.agents.iter() {
//!             let goal = a.me.pos + Vec2f::new(1.0, 0.0);
//!             out.push(Command::toward(a.me.id, a.me.pos, goal, self.speed, Task::Search));
//!         }
//!         Ok(())
//!     }
//! }
//!
//! // Once per crate: makes the library loadable by the arena.
//! plugins_sdk::export_strategy!(East);
//! # fn main() {}
//! ```
//!
//! ## Testing a strategy in-process
//!
//! [`create_boxed`] builds the same strategy object the arena gets from the library, so a test
//! can drive it on hand-made views without the arena:
//!
//! ```
//! use plugins_sdk::{
//!     AgentState, AgentView, Command, MapInfo, MatchInfo, Params, RVec, Side, Strategy, Task,
//!     TeamView, Vec2f, create_boxed,
//! };
//!
//! struct Stand;
//! impl Strategy for Stand {
//!     const NAME: &'static str = "stand";
//!     const VERSION: &'static str = "0.1.0";
//!     fn new(_: &MatchInfo) -> Result<Self, String> {
//!         Ok(Stand)
//!     }
//!     fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
//!         out.extend(view.agents.iter().map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)));
//!         Ok(())
//!     }
//! }
//!
//! let params = Params::default();
//! let info = MatchInfo {
//!     scale: 1,
//!     side: Side::Blue,
//!     seed: 7,
//!     params,
//!     map: MapInfo {
//!         width: params.field_width,
//!         height: params.field_height,
//!         rects: RVec::new(),
//!         circles: RVec::new(),
//!     },
//!     config: "".into(),
//! };
//! let mut strategy = create_boxed::<Stand>(&info).into_result().expect("created");
//! let me = AgentState { id: 0, pos: Vec2f::new(3.0, 10.0), vel: Vec2f::ZERO, heading: 0.0 };
//! let view = TeamView {
//!     step: 0,
//!     agents: vec![AgentView {
//!         me,
//!         task: Task::Search,
//!         subgoal: me.pos,
//!         allies: RVec::new(),
//!         enemies: RVec::new(),
//!     }]
//!     .into(),
//!     intel: RVec::new(),
//!     enemies_alive: 1,
//! };
//! let mut out = RVec::new();
//! strategy.decide(&view, &mut out).into_result().expect("no fault");
//! assert_eq!(out.len(), 1);
//! assert_eq!((out[0].id, out[0].speed, out[0].subgoal), (0, 0.0, me.pos));
//! ```
#![deny(missing_docs)]

pub mod config;
mod debug;
#[allow(non_local_definitions)] // emitted by #[sabi_trait]
mod ffi;
mod geometry;
mod outcome;
mod params;
pub mod rules;
mod strategy;
mod types;

pub use abi_stable;
pub use abi_stable::std_types::{RString, RVec};
pub use config::{ConfigError, PluginConfig};
pub use debug::{DebugLine, DebugMark, DebugSink, MAX_LABEL_CHARS, MAX_SHAPES};
pub use ffi::{
    FfiStrategy, FfiStrategy_TO, ROOT_MODULE_SYMBOL, ROOT_SYMBOL_PREFIX, StrategyBox, StrategyMod,
    StrategyModRef, root_symbol,
};
pub use geometry::{Circle, Rect, Vec2f};
pub use outcome::{EndReason, FaultKind, Winner};
pub use params::{FireOrder, FireRule, IntelMode, Params};
pub use rules::{
    in_attack_sector, in_sector, in_window, line_of_sight, segment_touches_rect, wrap_angle,
};
pub use strategy::{Strategy, create_boxed, plugin_info};
pub use types::{
    AgentState, AgentView, AllyInfo, Command, EnemyInfo, MapInfo, MatchInfo, PluginInfo, Side,
    StrategyError, StrategyErrorKind, Task, TeamView,
};

/// The version of this SDK (its crate version). Plugins carry the one they were built against.
pub const SDK_VERSION: &str = env!("CARGO_PKG_VERSION");

// The authoring guide's Rust examples, compiled and run as this crate's doctests
// (`cargo test -p plugins-sdk --doc`), so the guide cannot drift from the SDK.
#[cfg(doctest)]
#[doc = include_str!("../../docs/authoring-plugins.md")]
mod authoring_guide {}
