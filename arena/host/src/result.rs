//! What one match produced (SPEC §6, §7): who played, the faults, the decision times and the
//! per-team metrics. The match stepper ([`crate::game`]) fills it; replays ([`crate::replay`])
//! and tournaments record it.

use plugins_sdk::{EndReason, Side, Winner};
use serde::{Deserialize, Serialize};

/// Who played: name, version and a hash of the configuration.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StrategyId {
    /// Plugin name.
    pub name: String,
    /// Plugin version.
    pub version: String,
    /// FNV-1a 64 of the configuration text, hex (stable across platforms and releases).
    pub config_hash: String,
}

/// FNV-1a 64-bit hash of a configuration, as 16 hex digits.
pub fn config_hash(config: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in config.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What kind of fault a strategy committed (SPEC §7); defined in the SDK, shared with the
/// results files.
pub use plugins_sdk::FaultKind;

/// A recorded fault: the match is a forfeit for that side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    /// The side at fault.
    pub side: Side,
    /// Its strategy name.
    pub strategy: String,
    /// The step of the call (0 for creation and the first decision).
    pub step: u32,
    /// What kind.
    pub kind: FaultKind,
    /// What happened.
    pub message: String,
}

/// Decision time of one team over a match: wall time of one decide call (all agents together).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DecisionTime {
    /// Calls measured.
    pub calls: u32,
    /// Mean, s ("Ti.").
    pub mean_s: f64,
    /// 99th percentile (nearest rank), s.
    pub p99_s: f64,
    /// Maximum, s.
    pub max_s: f64,
}

impl DecisionTime {
    /// Statistics of a list of call durations in seconds.
    pub fn of(times: &[f64]) -> DecisionTime {
        if times.is_empty() {
            return DecisionTime::default();
        }
        let mut sorted = times.to_vec();
        sorted.sort_by(f64::total_cmp);
        let rank = ((0.99 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
        DecisionTime {
            calls: times.len() as u32,
            mean_s: times.iter().sum::<f64>() / times.len() as f64,
            p99_s: sorted[rank - 1],
            max_s: sorted[sorted.len() - 1],
        }
    }
}

/// One team's metrics of a match (SPEC §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeamReport {
    /// Who played.
    pub strategy: StrategyId,
    /// Living agents at the end.
    pub survivors: u32,
    /// Enemies it eliminated.
    pub eliminations: u32,
    /// Episode return Re. (SPEC §5).
    pub re: f64,
    /// Collision events (agent-steps with one).
    pub collisions: u64,
    /// Decision time.
    pub decision: DecisionTime,
    /// False when the mean decision time exceeded δt (flagged, not a fault).
    pub real_time: bool,
}

/// The result of one match.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchResult {
    /// Who won (`"blue"`, `"red"` or `"draw"` in JSON).
    pub winner: Winner,
    /// Why it ended.
    pub reason: EndReason,
    /// Match seed.
    pub seed: u64,
    /// Agents per team.
    pub scale: u32,
    /// Completed steps.
    pub steps: u32,
    /// Blue's metrics.
    pub blue: TeamReport,
    /// Red's metrics.
    pub red: TeamReport,
    /// Faults (empty unless `reason` is `forfeit`).
    pub faults: Vec<Fault>,
}

impl MatchResult {
    /// One side's report.
    pub fn team(&self, side: Side) -> &TeamReport {
        match side {
            Side::Blue => &self.blue,
            Side::Red => &self.red,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decision_time_stats() {
        let t: Vec<f64> = (1..=100).map(|i| i as f64).collect();
        let d = DecisionTime::of(&t);
        assert_eq!(d.calls, 100);
        assert_eq!(d.p99_s, 99.0);
        assert_eq!(d.max_s, 100.0);
        assert!((d.mean_s - 50.5).abs() < 1e-12);
        assert_eq!(DecisionTime::of(&[]).calls, 0);
    }

    #[test]
    fn config_hash_is_stable() {
        assert_eq!(config_hash(""), "cbf29ce484222325");
        assert_ne!(config_hash("a = 1"), config_hash("a = 2"));
    }
}
