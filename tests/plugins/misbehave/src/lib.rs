//! `misbehave`: a test-only plugin that does, on purpose, what no plugin should, chosen by its
//! configuration. Run it only in worker processes (`arena tournament` and `arena match` without
//! `--in-process`): most of these end the process that runs them.
//!
//! ```toml
//! act = "segfault"   # see below
//! at_step = 3        # first step that misbehaves (default 0); before it, it stands still
//! ```
//!
//! | `act` | what it does at `at_step` |
//! |---|---|
//! | `exit0`, `exit1` | `exit(0)`, `exit(1)` |
//! | `abort` | `abort()` |
//! | `segfault` | writes through a null pointer |
//! | `stack_overflow` | recurses without end |
//! | `huge_alloc` | allocates 1 TiB |
//! | `leak` | allocates 32 MiB per step (touching one byte in 256 KiB), never freed |
//! | `spin` | busy-loops forever in `decide` |
//! | `hang_new` | sleeps forever in `new` (no `at_step`) |
//! | `abort_new` | `abort()`s in `new` (no `at_step`) |
//! | `chdir` | changes the working directory to `/`, then plays like idle |
//! | `close_fds` | closes every file descriptor from 0 to 1023 |
//! | `print` | prints to stdout and stderr every step, then plays like idle |
//! | `panic_drop` | plays like idle and panics when dropped at the end of the match |
//! | `write_file` | writes the file `path` (a key of its configuration); an error if it cannot |
//! | `socket` | opens a TCP socket on 127.0.0.1; an error if it cannot |
//! | `abort_debug` | plays like idle, and `abort()`s when asked for its debug marks |
//!
//! Its file is `libmock_misbehave.so`, outside the `strategy_*` naming scheme, so `arena
//! plugins` never lists (or loads) it.

use std::{hint::black_box, time::Duration};

use plugins_sdk::{Command, DebugSink, MatchInfo, RVec, Strategy, TeamView};

/// A strategy that misbehaves on purpose.
pub struct Misbehave {
    act: String,
    path: String,
    at_step: u32,
    leaked: Vec<Vec<u8>>,
}

fn value<'a>(config: &'a str, key: &str) -> Option<&'a str> {
    config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == key).then(|| v.trim().trim_matches('"'))
    })
}

/// Recurses with a frame the optimiser cannot remove until the stack runs out.
#[allow(unconditional_recursion)]
fn recurse(depth: u64) -> u64 {
    let frame = black_box([depth; 64]);
    recurse(black_box(frame[7] + 1)) + frame[3]
}

impl Strategy for Misbehave {
    const NAME: &'static str = "misbehave";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DESCRIPTION: &'static str = "test-only plugin that misbehaves at the process level";

    fn new(info: &MatchInfo) -> Result<Self, String> {
        let cfg = info.config.as_str();
        let act = value(cfg, "act").unwrap_or("print").to_owned();
        if act == "abort_new" {
            std::process::abort();
        }
        if act == "hang_new" {
            loop {
                std::thread::sleep(Duration::from_secs(3600));
            }
        }
        let at_step = value(cfg, "at_step")
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        Ok(Misbehave {
            act,
            path: value(cfg, "path").unwrap_or("misbehave.txt").to_owned(),
            at_step,
            leaked: Vec::new(),
        })
    }

    fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
        out.extend(
            view.agents
                .iter()
                .map(|a| Command::stand(a.me.id, a.me.pos, a.me.heading)),
        );
        if self.act == "print" {
            println!("misbehave prints to stdout at step {}", view.step);
            eprintln!("misbehave prints to stderr at step {}", view.step);
        }
        if view.step < self.at_step {
            return Ok(());
        }
        match self.act.as_str() {
            "exit0" => std::process::exit(0),
            "exit1" => std::process::exit(1),
            "abort" => std::process::abort(),
            "segfault" => {
                // SAFETY: none; faulting is the point of this test plugin.
                unsafe { black_box(std::ptr::null_mut::<u64>()).write_volatile(1) };
            }
            "stack_overflow" => {
                black_box(recurse(0));
            }
            "huge_alloc" => {
                let v = black_box(vec![1u8; 1 << 40]);
                black_box(v.len());
            }
            "leak" => {
                let mut block = vec![0u8; 32 << 20];
                for i in (0..block.len()).step_by(256 << 10) {
                    block[i] = 1;
                }
                self.leaked.push(black_box(block));
            }
            "spin" => loop {
                std::hint::spin_loop();
            },
            "chdir" => {
                std::env::set_current_dir("/").map_err(|e| e.to_string())?;
            }
            "write_file" => {
                std::fs::write(&self.path, "misbehave was here")
                    .map_err(|e| format!("cannot write {}: {e}", self.path))?;
            }
            "socket" => {
                std::net::TcpListener::bind("127.0.0.1:0")
                    .map_err(|e| format!("cannot open a socket: {e}"))?;
            }
            "close_fds" => {
                for fd in 0..1024 {
                    // SAFETY: none; breaking the host's descriptors is the point.
                    unsafe { libc::close(fd) };
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn debug(&self, sink: &mut DebugSink) {
        if self.act == "abort_debug" {
            std::process::abort();
        }
        let _ = sink;
    }
}

impl Drop for Misbehave {
    fn drop(&mut self) {
        if self.act == "panic_drop" {
            panic!("misbehave panics in Drop");
        }
    }
}

plugins_sdk::export_strategy!(Misbehave);
