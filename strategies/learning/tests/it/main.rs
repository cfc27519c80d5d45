//! Learning sanity checks of the `learning` crate, one test binary (`cargo test -p learning
//! --test it`), one module per learner: each trains on a toy problem it must solve.

mod dqn_chain;
mod maddpg_reach;
