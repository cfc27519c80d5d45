//! The simulation, one module per SPEC.md section:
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

pub mod combat;
pub mod dynamics;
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
