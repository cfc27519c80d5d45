//! End-to-end tests of the `arena` binary, one test binary (`cargo test -p arena-cli`), one
//! module per concern; helpers in [`common`].

mod bench;
mod browser;
mod cli;
mod common;
mod isolation;
mod kubernetes;
mod newcomer;
mod printing;
mod replay_cli;
mod report_html;
mod results_cli;
mod shards;
mod slurm;
mod tournament;
