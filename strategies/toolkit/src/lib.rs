//! Shared building blocks of the Swarm Arena strategies (SPEC §8), on glam:
//!
//! - [`geometry`]: the arena's rules as predicates (advantage cos θ, attack sector, observation
//!   window, line of sight) and the conversions between the SDK's `Vec2f` and glam's `Vec2`;
//! - [`planner`]: an obstacle-aware planner (visibility graph over obstacles inflated by the body
//!   radius plus a margin) that never asks for a move the arena would cut, with local avoidance
//!   of allies;
//! - [`predict`]: the trajectory prediction model of the paper (eq. 14–19): enemy tracks, the
//!   second-order rollout with potential-field correction, and the search and escape subgoals;
//! - [`threat`]: a one-step model of each enemy (it aims at our nearest) and who it can hit;
//! - [`team`]: moving as one body (cohesion, ring slots around a shared goal);
//! - [`cluster`]: Ward agglomerative clustering (kodama) with the cut chosen by silhouette score.
//!
//! The crate depends on the SDK, glam and kodama only; randomness (escape candidates) comes from
//! a closure the caller backs with its own seeded generator.

#![deny(missing_docs)]

pub mod cluster;
pub mod geometry;
pub mod planner;
pub mod predict;
pub mod team;
pub mod threat;

pub use glam::Vec2;
