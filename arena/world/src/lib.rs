//! # arena-world: the rules of Swarm Arena
//!
//! The simulation of `docs/rules.md`, one module per section, with no plugin loading, no
//! command line and no reports (it depends on the SDK, glam, parry2d, serde, toml and rand only):
//!
//! | module | SPEC | what |
//! |---|---|---|
//! | [`params`] | all | loading and validating [`Params`] (defaults are SPEC's) |
//! | [`scenario`] | §1 | obstacles, covering circles, spawns from (seed, N, params) |
//! | [`dynamics`] | §2 | first-order motion cut at walls and obstacles, collision events |
//! | [`perception`] | §3 | observation windows, line of sight, message loss, sensor noise, intel |
//! | [`combat`] | §4 | sector attacks resolved simultaneously, outcome rules |
//! | [`reward`] | §5 | R_l, r_env and the episode return Re. from declared tasks and subgoals |
//! | [`world`] | — | the state of a match and its step function |
//! | [`math`] | — | the vector type and conversions to and from the SDK's |
//! | [`rng`] | — | the independent random streams of a match seed |

#![deny(missing_docs)]

pub mod combat;
pub mod dynamics;
pub mod math;
pub mod params;
pub mod perception;
pub mod reward;
pub mod rng;
pub mod scenario;
pub mod world;

pub use params::{ParamsError, load_params, validate_params};
pub use plugins_sdk::{IntelMode, Params};
pub use scenario::{Scenario, ScenarioError};
pub use world::{Agent, StepEvents, World};
