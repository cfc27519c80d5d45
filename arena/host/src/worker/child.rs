//! The worker process: `arena worker` calls [`serve`], which loads one plugin and answers the
//! parent's requests until its channel closes.
//!
//! Before anything of the plugin runs, the worker moves its channel off the standard streams
//! (stdin becomes `/dev/null`, stdout goes where stderr goes: the entrant's log), so a plugin
//! that prints cannot corrupt the protocol; applies its limits (address space); and, when asked,
//! its sandbox. A watchdog thread ends the worker when its parent has gone.

use std::{
    os::fd::{FromRawFd, OwnedFd, RawFd},
    path::PathBuf,
    time::Duration,
};

use plugins_sdk::{Command, DebugSink, RVec, StrategyBox, TeamView};

use super::{
    msg,
    wire::{Channel, PROTOCOL_VERSION, WireError},
};
use crate::plugin::{PluginError, StrategySource, load_path};

/// What the parent's first message sets up.
#[derive(Debug)]
struct Init {
    path: PathBuf,
    address_space: u64,
    sandbox: bool,
}

/// Exit code of a worker whose channel broke (the parent reads it as a crash).
pub const EXIT_CHANNEL: i32 = 3;

/// Runs the worker on this process's stdin and stdout and exits; never returns.
pub fn serve() -> ! {
    let code = match run() {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("arena worker: {e}");
            EXIT_CHANNEL
        }
    };
    std::process::exit(code)
}

/// Duplicates `fd` above the standard streams, close-on-exec.
fn lift(fd: RawFd) -> std::io::Result<OwnedFd> {
    // SAFETY: F_DUPFD_CLOEXEC returns a new descriptor that this function then owns.
    let new = unsafe { libc::fcntl(fd, libc::F_DUPFD_CLOEXEC, 10) };
    if new < 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: `new` was just created and is owned by nobody else.
    Ok(unsafe { OwnedFd::from_raw_fd(new) })
}

/// Takes the channel off fds 0 and 1 and points them at `/dev/null` and stderr.
fn take_channel() -> std::io::Result<Channel> {
    let input = lift(0)?;
    let output = lift(1)?;
    let null = std::fs::File::open("/dev/null")?;
    use std::os::fd::AsRawFd;
    // SAFETY: dup2 onto the standard descriptors, which stay open (now pointing elsewhere).
    unsafe {
        if libc::dup2(null.as_raw_fd(), 0) < 0 || libc::dup2(2, 1) < 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    // The worker waits for requests without polling: between two of its calls the parent
    // plays the other side and steps the world, and a polling worker would take a core from
    // them (on 2 cores, two polling workers and the parent made a V9 match 1.4× slower).
    let mut ch = Channel::new(input, output)?;
    ch.set_spin(std::time::Duration::ZERO);
    Ok(ch)
}

/// Ends this process when its parent goes away (the parent was killed: nobody will ever ask
/// again, and a strategy stuck in a loop must not outlive it).
fn watch_parent() {
    // SAFETY: getppid has no preconditions.
    let parent = unsafe { libc::getppid() };
    let _ = std::thread::Builder::new()
        .name("parent-watch".into())
        .spawn(move || {
            loop {
                std::thread::sleep(Duration::from_millis(250));
                // SAFETY: as above; _exit ends the process without running anything else.
                unsafe {
                    if libc::getppid() != parent {
                        libc::_exit(EXIT_CHANNEL);
                    }
                }
            }
        });
}

fn set_limit(
    resource: libc::__rlimit_resource_t,
    soft: libc::rlim_t,
    hard: libc::rlim_t,
) -> std::io::Result<()> {
    let lim = libc::rlimit {
        rlim_cur: soft,
        rlim_max: hard,
    };
    // SAFETY: a plain struct passed by pointer for the duration of the call.
    if unsafe { libc::setrlimit(resource, &lim) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

fn get_limit(resource: libc::__rlimit_resource_t) -> std::io::Result<(libc::rlim_t, libc::rlim_t)> {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: as above.
    if unsafe { libc::getrlimit(resource, &mut lim) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok((lim.rlim_cur, lim.rlim_max))
}

fn read_init(ch: &mut Channel) -> Result<Init, WireError> {
    let (tag, mut d) = ch.recv(None)?;
    if tag != msg::INIT {
        return Err(WireError::Malformed(format!(
            "expected init, got tag {tag}"
        )));
    }
    let version = d.u32()?;
    if version != PROTOCOL_VERSION {
        return Err(WireError::Malformed(format!(
            "protocol version {version}, this worker speaks {PROTOCOL_VERSION}"
        )));
    }
    Ok(Init {
        path: PathBuf::from(d.string()?),
        address_space: d.u64()?,
        sandbox: d.u8()? != 0,
    })
}

/// Sends the reason a plugin cannot be loaded, by variant, so the parent rebuilds the same error.
fn send_load_error(ch: &mut Channel, e: &PluginError) -> Result<(), WireError> {
    match e {
        PluginError::Open { message, .. } => {
            ch.begin(msg::LOAD_FAILED).u8(0).str(message);
        }
        PluginError::Incompatible {
            plugin_sdk,
            details,
            ..
        } => {
            ch.begin(msg::LOAD_FAILED)
                .u8(1)
                .str(plugin_sdk)
                .str(details);
        }
        PluginError::PanicAbort {
            name, version, sdk, ..
        } => {
            ch.begin(msg::LOAD_FAILED)
                .u8(2)
                .str(name)
                .str(version)
                .str(sdk);
        }
        other => {
            ch.begin(msg::LOAD_FAILED).u8(0).str(&other.to_string());
        }
    }
    ch.send(None)
}

fn run() -> Result<(), WireError> {
    let mut ch = take_channel()?;
    let init = read_init(&mut ch)?;
    // A crashing plugin leaves no core file in the worker's directory.
    let _ = set_limit(libc::RLIMIT_CORE, 0, 0);
    if init.address_space > 0 {
        let (_, hard) = get_limit(libc::RLIMIT_AS)?;
        let soft = init.address_space.min(hard);
        set_limit(libc::RLIMIT_AS, soft, hard)?;
    }
    if init.sandbox {
        let cwd = std::env::current_dir()?;
        if let Err(e) = super::sandbox::enter(&cwd) {
            ch.begin(msg::LOAD_FAILED)
                .u8(0)
                .str(&format!("cannot enter the sandbox: {e}"));
            return ch.send(None);
        }
    }
    // After the sandbox, so that its thread is inside it too.
    watch_parent();
    let plugin = match load_path(&init.path) {
        Ok(p) => p,
        Err(e) => return send_load_error(&mut ch, &e),
    };
    ch.begin(msg::READY).info(plugin.info());
    ch.send(None)?;

    let mut strategy: Option<StrategyBox> = None;
    let mut view = TeamView::default();
    let mut out: RVec<Command> = RVec::new();
    let mut sink = DebugSink::new();
    loop {
        let (tag, mut d) = match ch.recv(None) {
            Ok(m) => m,
            // The parent is done with this worker.
            Err(WireError::Closed) => return Ok(()),
            Err(e) => return Err(e),
        };
        match tag {
            msg::CREATE => {
                let info = d.match_info()?;
                strategy = None;
                match plugin.create(&info) {
                    Ok(s) => {
                        strategy = Some(s);
                        ch.begin(msg::CREATED);
                    }
                    Err(e) => {
                        ch.begin(msg::CREATE_FAILED).error(&e);
                    }
                }
            }
            msg::DECIDE => {
                d.view_into(&mut view)?;
                out.clear();
                let Some(s) = strategy.as_mut() else {
                    return Err(WireError::Malformed("decide before create".into()));
                };
                let r = s.decide(&view, &mut out);
                let mut e = ch.begin(msg::DECIDED);
                e.commands(&out);
                e.outcome(&r);
            }
            msg::DEBUG => {
                let Some(s) = strategy.as_ref() else {
                    return Err(WireError::Malformed("debug before create".into()));
                };
                sink.clear();
                let r = s.debug(&mut sink);
                let mut e = ch.begin(msg::DEBUGGED);
                e.debug_marks(sink.marks());
                e.outcome(&r);
            }
            msg::END => {
                strategy = None;
                ch.begin(msg::ENDED);
            }
            other => {
                return Err(WireError::Malformed(format!("unknown request tag {other}")));
            }
        }
        ch.send(None)?;
    }
}
