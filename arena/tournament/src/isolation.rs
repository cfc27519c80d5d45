//! Where a tournament's strategies run: the `[isolation]` table of the configuration.
//!
//! ```toml
//! [isolation]
//! mode = "worker"               # or "in-process"
//! sandbox = false               # Linux: no writes outside the worker's directory, no network
//! address_space_mb = 8192       # each worker's address space (0: no limit)
//! cpu_seconds_per_match = 300   # each worker's CPU time per match (0: no limit)
//! ```
//!
//! In worker mode each entrant's strategies run in worker processes ([`arena_host::worker`]) whose
//! working directory is `workers/<n>-<entrant>/` in the tournament directory and whose output goes
//! to `workers/<n>-<entrant>.log`. Worker mode applies only when the host is set to run workers
//! (the `arena` command line does so unless `--in-process` is given); a library host left in
//! process plays in process whatever the table says.

use std::{path::Path, sync::Arc};

use arena_host::{
    plugin::{Isolation, PluginError, PluginHost, StrategySource},
    worker::{DEFAULT_ADDRESS_SPACE_MB, DEFAULT_CPU_SECONDS_PER_MATCH, Limits},
};
use serde::{Deserialize, Serialize};

use crate::{ConfigError, config::EntrantConfig};

/// The directory of a tournament that holds its workers' directories and logs.
pub const WORKERS_DIR: &str = "workers";

/// Where the strategies run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Each entrant's strategies in worker processes.
    #[default]
    Worker,
    /// In the arena's own process (faster; a crashing plugin ends the tournament).
    InProcess,
}

/// The `[isolation]` table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IsolationConfig {
    /// `worker` or `in-process`.
    pub mode: Mode,
    /// Run each worker in the sandbox (Linux; see docs/security.md).
    pub sandbox: bool,
    /// Address-space limit of each worker, MiB (0: none).
    pub address_space_mb: u64,
    /// CPU-time limit of each worker per match, s (0: none).
    pub cpu_seconds_per_match: u64,
}

impl Default for IsolationConfig {
    fn default() -> Self {
        IsolationConfig {
            mode: Mode::Worker,
            sandbox: false,
            address_space_mb: DEFAULT_ADDRESS_SPACE_MB,
            cpu_seconds_per_match: DEFAULT_CPU_SECONDS_PER_MATCH,
        }
    }
}

impl IsolationConfig {
    /// Whether it is the default (then it is not written into the resolved configuration).
    pub fn is_default(&self) -> bool {
        *self == IsolationConfig::default()
    }

    /// Checks the values.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let invalid = |key: &str, message: &str| ConfigError::Invalid {
            key: format!("isolation.{key}"),
            message: message.to_owned(),
        };
        if self.sandbox && self.mode == Mode::InProcess {
            return Err(invalid(
                "sandbox",
                "the sandbox needs worker processes; set mode = \"worker\" or sandbox = false",
            ));
        }
        if self.address_space_mb != 0 && !(256..=(1 << 24)).contains(&self.address_space_mb) {
            return Err(invalid(
                "address_space_mb",
                "must be 0 (no limit) or between 256 and 16777216 MiB",
            ));
        }
        if self.cpu_seconds_per_match > 86_400 {
            return Err(invalid(
                "cpu_seconds_per_match",
                "must be at most 86400 s (0: no limit)",
            ));
        }
        Ok(())
    }
}

/// The file-system name of entrant `index`: its position and its name with anything but
/// letters, digits, `.`, `_` and `-` replaced (`HRL/FB` → `2-HRL_FB`).
pub fn entrant_dir_name(index: usize, name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{index}-{safe}")
}

/// The strategies of entrant `index` of a tournament in `dir`, run as the host and the
/// `[isolation]` table say (see the module docs).
pub fn source(
    host: &PluginHost,
    iso: &IsolationConfig,
    dir: &Path,
    index: usize,
    entrant: &EntrantConfig,
) -> Result<Arc<dyn StrategySource>, PluginError> {
    match host.isolation() {
        Isolation::Worker(base) if iso.mode == Mode::Worker => {
            let workers = dir.join(WORKERS_DIR);
            let name = entrant_dir_name(index, &entrant.name);
            let mut cfg = base.clone();
            cfg.dir = Some(workers.join(&name));
            cfg.log = Some(workers.join(format!("{name}.log")));
            cfg.limits = Limits {
                address_space_mb: iso.address_space_mb,
                cpu_seconds_per_match: iso.cpu_seconds_per_match,
            };
            cfg.sandbox |= iso.sandbox;
            host.source_in_worker(&entrant.plugin, cfg)
        }
        _ => Ok(host.load(&entrant.plugin)?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_optional_and_checked() {
        let d: IsolationConfig = toml::from_str("").expect("empty");
        assert!(d.is_default());
        let c: IsolationConfig =
            toml::from_str("mode = \"in-process\"\naddress_space_mb = 0").expect("parses");
        assert_eq!(c.mode, Mode::InProcess);
        assert!(c.validate().is_ok());
        let bad = IsolationConfig { sandbox: true, ..c };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("isolation.sandbox")
        );
        let small = IsolationConfig {
            address_space_mb: 10,
            ..IsolationConfig::default()
        };
        assert!(
            small
                .validate()
                .unwrap_err()
                .to_string()
                .contains("isolation.address_space_mb")
        );
        assert!(toml::from_str::<IsolationConfig>("memory = 3").is_err());
    }

    #[test]
    fn entrant_directories_are_safe_and_distinct() {
        assert_eq!(entrant_dir_name(2, "HRL/FB"), "2-HRL_FB");
        assert_ne!(entrant_dir_name(0, "a/b"), entrant_dir_name(1, "a_b"));
        assert_eq!(entrant_dir_name(0, "../x"), "0-.._x");
    }
}
