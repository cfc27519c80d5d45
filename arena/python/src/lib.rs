//! # swarm-arena-python: the arena as a Python (PettingZoo) environment
//!
//! The Rust core of the `swarm_arena` Python package, built by maturin (`pyproject.toml`; the
//! `python` feature adds the PyO3 module, [`bindings`]); without that feature it is a plain Rust
//! library the workspace builds and tests.
//!
//! - [`episode`]: one match driven from outside on `arena_host`'s [`arena_host::stepper::Stepper`]:
//!   actions in, `learning`'s observations, SPEC §5 rewards, terminations and a replay out.
//! - [`batch`]: n matches stepped together into flat arrays (the vector environment).
//! - [`opponent`]: finding the opponent's plugin as `arena` does.
//!
//! See `docs/python.md`.
#![deny(missing_docs)]

pub mod batch;
#[cfg(feature = "python")]
mod bindings;
pub mod episode;
pub mod opponent;
