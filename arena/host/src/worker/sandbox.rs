//! The optional sandbox of a worker process (Linux), entered by the worker after its limits and
//! before it loads the plugin, so the plugin's library constructors already run inside it.
//!
//! What it stops:
//! - **Writes outside the worker's directory** (Landlock): creating, writing, truncating,
//!   renaming or removing any file or directory elsewhere is refused (`EACCES`); only
//!   `/dev/null` may also be written. Reading stays allowed everywhere (a plugin reads its own
//!   library, models and the system's libraries).
//! - **Network** (seccomp): `socket` is refused (`EPERM`) for every address family, and so is
//!   `io_uring` (which could open sockets without the `socket` call).
//! - **Reaching other processes** (seccomp): signals to any process but itself (`kill`,
//!   `tgkill` with another pid, `tkill`, `pidfd_send_signal`), `ptrace`,
//!   `process_vm_readv`/`writev`, and `execve` are refused, and so is raising its own limits
//!   (`setrlimit`, `prlimit64` with a new limit).
//!
//! What it does not stop: reading any file the user can read (a plugin can read your home
//! directory, it just cannot send it anywhere or write it outside its directory); using CPU,
//! memory and threads up to the worker's limits (and forking: the sandbox does not cap processes);
//! writing its log without bound; side channels and timing; a kernel exploit. Landlock needs Linux
//! 5.13 or later with Landlock enabled: where it is missing the worker refuses to start (it never
//! runs a plugin unsandboxed when the sandbox was asked for).

use std::path::Path;

/// Why the sandbox could not be entered.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SandboxError(String);

/// Restricts this process as the module docs say; `dir` is the only place it may write.
#[cfg(target_os = "linux")]
pub fn enter(dir: &Path) -> Result<(), SandboxError> {
    restrict_files(dir)?;
    restrict_syscalls()
}

/// Not Linux: no sandbox, and asking for one is an error.
#[cfg(not(target_os = "linux"))]
pub fn enter(_dir: &Path) -> Result<(), SandboxError> {
    Err(SandboxError(
        "the sandbox is available on Linux only".to_owned(),
    ))
}

#[cfg(target_os = "linux")]
fn restrict_files(dir: &Path) -> Result<(), SandboxError> {
    use landlock::{
        ABI, AccessFs, Ruleset, RulesetAttr, RulesetCreatedAttr, RulesetStatus, path_beneath_rules,
    };
    let abi = ABI::V3;
    let fail = |e: landlock::RulesetError| SandboxError(format!("landlock: {e}"));
    let status = Ruleset::default()
        .handle_access(AccessFs::from_write(abi))
        .map_err(fail)?
        .create()
        .map_err(fail)?
        .add_rules(path_beneath_rules([dir], AccessFs::from_write(abi)))
        .map_err(fail)?
        .add_rules(path_beneath_rules(["/dev/null"], AccessFs::WriteFile))
        .map_err(fail)?
        .restrict_self()
        .map_err(fail)?;
    if status.ruleset == RulesetStatus::NotEnforced {
        return Err(SandboxError(
            "this kernel does not enforce Landlock (Linux 5.13 or later with Landlock enabled is needed), so writes outside the worker's directory could not be prevented".to_owned(),
        ));
    }
    Ok(())
}

#[cfg(target_os = "linux")]
fn restrict_syscalls() -> Result<(), SandboxError> {
    use std::collections::BTreeMap;

    use seccompiler::{
        BpfProgram, SeccompAction, SeccompCmpArgLen, SeccompCmpOp, SeccompCondition, SeccompFilter,
        SeccompRule,
    };
    let fail = |e: &dyn std::fmt::Display| SandboxError(format!("seccomp: {e}"));
    // SAFETY: getpid has no preconditions.
    let me = unsafe { libc::getpid() } as u64;
    let arg_ne = |index: u8, value: u64| -> Result<SeccompRule, SandboxError> {
        SeccompRule::new(vec![
            SeccompCondition::new(index, SeccompCmpArgLen::Dword, SeccompCmpOp::Ne, value)
                .map_err(|e| fail(&e))?,
        ])
        .map_err(|e| fail(&e))
    };
    let always: Vec<SeccompRule> = Vec::new();
    let mut rules: BTreeMap<i64, Vec<SeccompRule>> = BTreeMap::new();
    for sys in [
        libc::SYS_socket,
        libc::SYS_io_uring_setup,
        libc::SYS_io_uring_enter,
        libc::SYS_io_uring_register,
        libc::SYS_tkill,
        libc::SYS_pidfd_send_signal,
        libc::SYS_ptrace,
        libc::SYS_process_vm_readv,
        libc::SYS_process_vm_writev,
        libc::SYS_execve,
        libc::SYS_execveat,
        libc::SYS_setrlimit,
    ] {
        rules.insert(sys, always.clone());
    }
    // Signals only to itself; limits may be read, not set.
    rules.insert(libc::SYS_kill, vec![arg_ne(0, me)?]);
    rules.insert(libc::SYS_tgkill, vec![arg_ne(0, me)?]);
    rules.insert(
        libc::SYS_prlimit64,
        vec![
            SeccompRule::new(vec![
                SeccompCondition::new(2, SeccompCmpArgLen::Qword, SeccompCmpOp::Ne, 0)
                    .map_err(|e| fail(&e))?,
            ])
            .map_err(|e| fail(&e))?,
        ],
    );
    let arch = std::env::consts::ARCH
        .try_into()
        .map_err(|e: seccompiler::BackendError| fail(&e))?;
    let filter = SeccompFilter::new(
        rules,
        SeccompAction::Allow,
        SeccompAction::Errno(libc::EPERM as u32),
        arch,
    )
    .map_err(|e| fail(&e))?;
    let program: BpfProgram = filter
        .try_into()
        .map_err(|e: seccompiler::BackendError| fail(&e))?;
    seccompiler::apply_filter_all_threads(&program).map_err(|e| fail(&e))
}
