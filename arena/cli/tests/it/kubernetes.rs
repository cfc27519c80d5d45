//! The Kubernetes manifests' commands, run here (there is no cluster): the shard command of
//! `configs/cluster/kubernetes/tournament-job.yaml` once per index with `JOB_COMPLETION_INDEX`
//! set as the Indexed Job sets it, then the command of `merge-job.yaml`, with the environment
//! the manifests give their containers (paths moved to a temporary directory). The merged rows
//! must equal a one-process run. Running a shard's command twice resumes it.

use std::{collections::BTreeMap, path::Path, process::Command};

use crate::common::deps_dir;
use crate::common::{canonical, rows};
use crate::shards::{config, manifest, one_process};

fn cluster_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/cluster")
}

/// The one `args` line and the `env` values of the container of a Job manifest.
fn container(yaml: &str) -> (String, BTreeMap<String, String>) {
    let lines: Vec<&str> = yaml.lines().collect();
    let args = lines
        .iter()
        .position(|l| l.trim() == "args:")
        .and_then(|i| lines.get(i + 1))
        .and_then(|l| l.trim().strip_prefix("- "))
        .expect("an args list with one shell line")
        .to_owned();
    let mut env = BTreeMap::new();
    for (i, l) in lines.iter().enumerate() {
        if let Some(name) = l.trim().strip_prefix("- name: ")
            && let Some(v) = lines
                .get(i + 1)
                .and_then(|v| v.trim().strip_prefix("value: "))
        {
            env.insert(name.to_owned(), v.trim_matches('"').to_owned());
        }
    }
    (args, env)
}

fn field(yaml: &str, key: &str) -> String {
    yaml.lines()
        .find_map(|l| l.trim().strip_prefix(&format!("{key}: ")))
        .unwrap_or_else(|| panic!("no `{key}:` in the manifest"))
        .trim()
        .to_owned()
}

/// Runs a container's shell line as `sh -c` with its environment, the results volume at
/// `results` and the configuration at `cfg`.
fn run_line(line: &str, env: &BTreeMap<String, String>, cfg: &Path, results: &Path, index: &str) {
    let mut c = Command::new("/bin/sh");
    c.arg("-c").arg(line);
    for (k, v) in env {
        let v = v
            .replace("/config/tournament.toml", cfg.to_str().expect("utf-8"))
            .replace("/results", results.to_str().expect("utf-8"));
        c.env(k, v);
    }
    c.env("JOB_COMPLETION_INDEX", index)
        .env("ARENA_CLUSTER_DIR", cluster_dir())
        .env("ARENA", env!("CARGO_BIN_EXE_arena"))
        .env("ARENA_PLUGIN_DIR", deps_dir());
    let out = c.output().expect("sh runs");
    assert!(
        out.status.success(),
        "{line} (index {index}) failed: {:?}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_indexed_job_command_plays_the_shards_and_the_merge_job_joins_them() {
    let dir = cluster_dir().join("kubernetes");
    let job = std::fs::read_to_string(dir.join("tournament-job.yaml")).expect("job manifest");
    let merge = std::fs::read_to_string(dir.join("merge-job.yaml")).expect("merge manifest");
    assert_eq!(field(&job, "completionMode"), "Indexed");
    let n: u32 = field(&job, "completions").parse().expect("completions");
    let (shard_line, shard_env) = container(&job);
    let (merge_line, merge_env) = container(&merge);
    assert!(shard_line.contains("$JOB_COMPLETION_INDEX"), "{shard_line}");
    assert_eq!(
        shard_env["ARENA_SHARDS"],
        n.to_string(),
        "ARENA_SHARDS = completions"
    );
    assert_eq!(merge_env["ARENA_SHARDS"], n.to_string());
    assert_eq!(merge_env["ARENA_RESULTS"], shard_env["ARENA_RESULTS"]);

    let tmp = tempfile::tempdir().expect("tempdir");
    let cfg = config(tmp.path(), "k8s", 3, "");
    let full = one_process(&cfg, &tmp.path().join("full"));
    let results = tmp.path().join("results");
    for k in 0..n {
        run_line(&shard_line, &shard_env, &cfg, &results, &k.to_string());
    }
    // A retried pod resumes its shard and plays nothing more.
    run_line(&shard_line, &shard_env, &cfg, &results, "0");
    let root = results.join("tournament");
    assert_eq!(
        manifest(&root.join(format!("shard-0-of-{n}")))
            .sessions
            .len(),
        2
    );
    run_line(&merge_line, &merge_env, &cfg, &results, "");
    let merged = root.join("merged");
    assert_eq!(canonical(rows(&merged)), full);
    assert!(merged.join(arena_results::files::REPORT).is_file());
}
