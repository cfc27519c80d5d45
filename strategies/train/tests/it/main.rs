//! Tests of the trainers, one test binary (`cargo test -p arena-train --test it`), one module
//! per concern; helpers in [`common`].

mod cli;
mod common;
mod drl;
mod hrl;
