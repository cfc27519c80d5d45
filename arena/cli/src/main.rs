//! Entry point of the `arena` command-line tool: parses arguments and runs a subcommand.

mod bench_cmd;
mod check_plugin_cmd;
mod commands;
mod match_cmd;
mod merge_cmd;
mod new_plugin_cmd;
mod plugins_cmd;
mod replay_cmd;
mod report_cmd;
mod results_cmd;
mod tournament_cmd;
mod worker_cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    match commands::run() {
        Ok(code) => code,
        // The reader of stdout has gone (`arena match … | head`): nothing more to say.
        Err(err) if commands::is_stdout_closed(&err) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
