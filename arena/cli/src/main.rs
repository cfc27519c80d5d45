//! Entry point of the `arena` command-line tool: parses arguments and runs a subcommand.

mod check_plugin_cmd;
mod commands;
mod match_cmd;
mod new_plugin_cmd;
mod plugins_cmd;
mod replay_cmd;
mod report_cmd;
mod results_cmd;
mod tournament_cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    match commands::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
