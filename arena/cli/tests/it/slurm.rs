//! A tournament on a real Slurm: the test starts a single-node cluster of its own (munged,
//! slurmctld and slurmd on localhost, `select/cons_tres`, `proctrack/linuxproc`, every file in a
//! temporary directory, its own ports), submits `configs/cluster/slurm/submit-tournament.sh`
//! (an array job of shards and a dependent merge + report job), waits for the merge job, and
//! checks that the merged `matches.csv` equals a one-process run of the same configuration
//! (timing columns aside).
//!
//! It installs nothing: without Slurm and munge (Debian: `apt-get install slurm-wlm munge`,
//! `.ci/slurm.sh`), or when not root (slurmd runs jobs as their user), it prints why it is
//! skipped and passes, unless `ARENA_REQUIRE_SLURM` is set (to anything but `0`/`false`), as
//! `.ci/run` does, where it fails.

use std::{
    net::TcpListener,
    path::{Path, PathBuf},
    process::{Child, Command, Stdio},
    time::{Duration, Instant},
};

use crate::common::deps_dir;
use crate::common::{canonical, rows};
use crate::shards::{config, manifest, one_process};

const SHARDS: u32 = 3;

fn required() -> bool {
    std::env::var("ARENA_REQUIRE_SLURM").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

/// A program in PATH or the system directories.
fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    path.split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin", "/usr/local/sbin"])
        .map(|d| Path::new(d).join(program))
        .find(|p| p.is_file())
}

/// Why the test cannot run here, if it cannot.
fn unavailable() -> Option<String> {
    let missing: Vec<&str> = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "scontrol",
        "sinfo",
    ]
    .into_iter()
    .filter(|p| find(p).is_none())
    .collect();
    if !missing.is_empty() {
        return Some(format!(
            "not installed: {} (Debian: apt-get install slurm-wlm munge, or .ci/slurm.sh)",
            missing.join(", ")
        ));
    }
    let uid = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_default();
    (uid != "0").then(|| format!("slurmd must run as root here, and uid is {uid}"))
}

/// The daemons, killed (and reaped) when the test ends, however it ends.
struct Cluster {
    daemons: Vec<Child>,
    dir: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for d in &mut self.daemons {
            let _ = d.kill();
            let _ = d.wait();
        }
    }
}

impl Cluster {
    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    fn cmd(&self, program: &str) -> Command {
        let mut c = Command::new(find(program).unwrap_or_else(|| PathBuf::from(program)));
        c.env("SLURM_CONF", self.conf());
        c
    }

    fn output(&self, program: &str, args: &[&str]) -> String {
        let out = self
            .cmd(program)
            .args(args)
            .output()
            .expect("slurm command");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// The logs, for a failure message.
    fn logs(&self) -> String {
        let mut s = String::new();
        for f in ["slurmctld.log", "slurmd.log", "munged.log"] {
            let t = std::fs::read_to_string(self.dir.join(f)).unwrap_or_default();
            let tail: Vec<&str> = t.lines().rev().take(15).collect();
            s.push_str(&format!("--- {f} (last lines)\n"));
            for l in tail.into_iter().rev() {
                s.push_str(l);
                s.push('\n');
            }
        }
        s
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn spawn(c: &mut Command, log: &Path) -> Child {
    let out = std::fs::File::create(log).expect("log");
    let err = out.try_clone().expect("log");
    c.stdout(Stdio::from(out))
        .stderr(Stdio::from(err))
        .spawn()
        .expect("daemon starts")
}

/// Starts munged, slurmctld and slurmd in `dir` and waits until the node is idle.
fn start(dir: &Path) -> Cluster {
    let p = |f: &str| dir.join(f).display().to_string();
    for d in ["state", "spool"] {
        std::fs::create_dir_all(dir.join(d)).expect("mkdir");
    }
    let mut key = vec![0u8; 1024];
    std::io::Read::read_exact(
        &mut std::fs::File::open("/dev/urandom").expect("/dev/urandom"),
        &mut key,
    )
    .expect("random key");
    std::fs::write(dir.join("munge.key"), key).expect("key");
    let mut perms = std::fs::metadata(dir.join("munge.key"))
        .expect("key")
        .permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o400);
    std::fs::set_permissions(dir.join("munge.key"), perms).expect("chmod");
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().split('.').next().unwrap_or("localhost").to_owned())
        .unwrap_or_else(|_| "localhost".to_owned());
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let conf = format!(
        "ClusterName=arenatest
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort={ctld}
SlurmdPort={slurmd}
AuthType=auth/munge
AuthInfo=socket={sock}
CredType=cred/munge
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={ctld_pid}
SlurmdPidFile={d_pid}
SlurmctldLogFile={ctld_log}
SlurmdLogFile={d_log}
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/builtin
MinJobAge=600
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
",
        ctld = free_port(),
        slurmd = free_port(),
        sock = p("munge.sock"),
        state = p("state"),
        spool = p("spool"),
        ctld_pid = p("slurmctld.pid"),
        d_pid = p("slurmd.pid"),
        ctld_log = p("slurmctld.log"),
        d_log = p("slurmd.log"),
    );
    std::fs::write(dir.join("slurm.conf"), conf).expect("slurm.conf");
    let mut cluster = Cluster {
        daemons: Vec::new(),
        dir: dir.to_owned(),
    };
    let munged = spawn(
        Command::new(find("munged").expect("munged")).args([
            "--foreground",
            "--force",
            &format!("--key-file={}", p("munge.key")),
            &format!("--socket={}", p("munge.sock")),
            &format!("--pid-file={}", p("munged.pid")),
            &format!("--log-file={}", p("munged.log")),
            &format!("--seed-file={}", p("munge.seed")),
        ]),
        &dir.join("munged.out"),
    );
    cluster.daemons.push(munged);
    let deadline = Instant::now() + Duration::from_secs(20);
    while !dir.join("munge.sock").exists() {
        assert!(
            Instant::now() < deadline,
            "munged did not start\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let ctld = spawn(
        cluster
            .cmd("slurmctld")
            .args(["-D", "-i", "-f", &p("slurm.conf")]),
        &dir.join("slurmctld.out"),
    );
    cluster.daemons.push(ctld);
    let slurmd = spawn(
        cluster
            .cmd("slurmd")
            .args(["-D", "-f", &p("slurm.conf"), "-N", &host]),
        &dir.join("slurmd.out"),
    );
    cluster.daemons.push(slurmd);
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let state = cluster.output("sinfo", &["-h", "-o", "%T"]);
        if state.trim() == "idle" {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the node is not idle after 60 s (sinfo: {state:?})\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    cluster
}

/// The state of a job (`COMPLETED`, `PENDING`, …) from `scontrol show job`.
fn job_state(cluster: &Cluster, id: &str) -> String {
    let out = cluster.output("scontrol", &["show", "job", "-o", id]);
    out.split_whitespace()
        .find_map(|w| w.strip_prefix("JobState="))
        .unwrap_or("UNKNOWN")
        .to_owned()
}

#[test]
fn a_tournament_on_slurm_merges_to_the_one_process_run() {
    if let Some(why) = unavailable() {
        assert!(!required(), "ARENA_REQUIRE_SLURM is set, but {why}");
        eprintln!("skipping the Slurm test: {why}");
        return;
    }
    let tmp = tempfile::tempdir().expect("tempdir");
    let cluster = start(&tmp.path().join("slurm"));
    let cfg = config(tmp.path(), "slurm", 3, "");
    let full = one_process(&cfg, &tmp.path().join("full"));
    let root = tmp.path().join("runs");
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/cluster/slurm/submit-tournament.sh");
    let out = Command::new(&script)
        .args([
            cfg.to_str().expect("utf-8"),
            root.to_str().expect("utf-8"),
            &SHARDS.to_string(),
        ])
        .env("SLURM_CONF", cluster.conf())
        .env("ARENA", env!("CARGO_BIN_EXE_arena"))
        .env("ARENA_PLUGIN_DIR", deps_dir())
        .env(
            "PATH",
            format!(
                "/usr/bin:/bin:/usr/sbin:{}",
                std::env::var("PATH").unwrap_or_default()
            ),
        )
        .output()
        .expect("submit script runs");
    let printed = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "submit failed: {printed}\n{}\n{}",
        String::from_utf8_lossy(&out.stderr),
        cluster.logs()
    );
    let job = |key: &str| {
        printed
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .unwrap_or_else(|| panic!("no {key} in {printed}"))
            .to_owned()
    };
    let (array, merge) = (job("ARRAY_JOB="), job("MERGE_JOB="));
    let deadline = Instant::now() + Duration::from_secs(180);
    loop {
        let state = job_state(&cluster, &merge);
        if state == "COMPLETED" {
            break;
        }
        let logs = || {
            let mut s = String::new();
            for entry in std::fs::read_dir(root.join("logs"))
                .into_iter()
                .flatten()
                .flatten()
            {
                s.push_str(&format!(
                    "--- {}\n{}\n",
                    entry.path().display(),
                    std::fs::read_to_string(entry.path()).unwrap_or_default()
                ));
            }
            s
        };
        assert!(
            ![
                "FAILED",
                "CANCELLED",
                "TIMEOUT",
                "NODE_FAIL",
                "OUT_OF_MEMORY"
            ]
            .contains(&state.as_str()),
            "merge job {merge} {state}\n{}\n{}",
            logs(),
            cluster.logs()
        );
        assert!(
            Instant::now() < deadline,
            "merge job {merge} still {state} after 180 s (array {array}: {})\n{}\n{}",
            job_state(&cluster, &array),
            logs(),
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(300));
    }
    for k in 0..SHARDS {
        let shard = manifest(&root.join(format!("shard-{k}-of-{SHARDS}")));
        assert_eq!(shard.shard.map(|s| s.index), Some(k));
    }
    let merged = root.join("merged");
    assert_eq!(
        canonical(rows(&merged)),
        full,
        "merged on Slurm = one process"
    );
    assert_eq!(manifest(&merged).sessions.len(), SHARDS as usize);
    assert!(
        merged.join(arena_results::files::REPORT).is_file(),
        "the merge job wrote the report"
    );
    drop(cluster);
}
