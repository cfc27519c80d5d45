//! All integration tests, built into one test binary. Each module says what belongs in it.

mod abi;
mod architecture;
mod baselines;
mod conformance;
mod determinism;
mod faults;
mod fuzz;
mod golden;
mod physics;
mod planner;
mod rules;
mod tournament;
