//! Worker processes on the command line: the hidden `arena worker` subcommand that serves one
//! plugin to a parent `arena` (see `arena_host::worker`), and the `--in-process` / `--sandbox`
//! flags of the commands that play matches.

use anyhow::{Context, Result};
use arena_host::{
    plugin::{Isolation, PluginHost},
    worker::WorkerConfig,
};
use clap::Args;

/// Where strategies run: worker processes unless `--in-process`.
#[derive(Args, Debug, Clone, Default)]
pub struct IsolationArgs {
    /// Load plugins into this process instead of worker processes: a little faster, but a
    /// plugin that crashes, exits or never returns takes the whole run with it.
    #[arg(long)]
    pub in_process: bool,
    /// Run each plugin's worker in the sandbox (Linux: no writes outside its directory, no
    /// network; see docs/security.md).
    #[arg(long, conflicts_with = "in_process")]
    pub sandbox: bool,
}

/// `host`, set to run strategies as `args` say.
pub fn host(host: &PluginHost, args: &IsolationArgs) -> Result<PluginHost> {
    let mut host = host.clone();
    if args.in_process {
        host.set_isolation(Isolation::InProcess);
    } else {
        let mut cfg = WorkerConfig::current_exe()
            .context("cannot find the arena executable to start worker processes")?;
        cfg.sandbox = args.sandbox;
        if args.sandbox {
            // A sandboxed worker writes only in a directory of its own.
            let dir = std::env::temp_dir().join(format!("arena-worker-{}", std::process::id()));
            cfg.dir = Some(dir);
        }
        host.set_isolation(Isolation::Worker(cfg));
    }
    Ok(host)
}

/// `arena worker`: serves the worker protocol on stdin/stdout and exits.
pub fn serve() -> ! {
    arena_host::worker::serve()
}
