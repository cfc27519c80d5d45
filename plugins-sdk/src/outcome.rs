//! How a match ends and how a strategy can fault: the outcome enums the world, the host and the
//! results files share (one definition each).
//!
//! With the `serde` feature they serialise as the snake_case strings of the results files
//! (`blue`, `mutual_elimination`, `wrong_count`, …); [`Winner::as_str`], [`EndReason::as_str`]
//! and [`FaultKind::as_str`] (and their `Display`) give the same strings.

use std::fmt;

use abi_stable::StableAbi;

use crate::{Side, StrategyErrorKind};

/// Who won a match.
///
/// The default is [`Winner::Draw`]: a match where nothing happens is a draw at the step limit.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Winner {
    /// Blue won.
    Blue,
    /// Red won.
    Red,
    /// Nobody won.
    #[default]
    Draw,
}

impl Winner {
    /// The winner for a side, `Draw` for none.
    pub fn from_side(side: Option<Side>) -> Winner {
        match side {
            Some(Side::Blue) => Winner::Blue,
            Some(Side::Red) => Winner::Red,
            None => Winner::Draw,
        }
    }

    /// The side that won, `None` for a draw.
    pub fn side(self) -> Option<Side> {
        match self {
            Winner::Blue => Some(Side::Blue),
            Winner::Red => Some(Side::Red),
            Winner::Draw => None,
        }
    }

    /// `"blue"`, `"red"` or `"draw"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Winner::Blue => "blue",
            Winner::Red => "red",
            Winner::Draw => "draw",
        }
    }
}

impl fmt::Display for Winner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a match ended.
///
/// The default is [`EndReason::StepLimit`]: a match where nothing happens ends at the step limit.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EndReason {
    /// One team eliminated the other.
    Elimination,
    /// Both teams were wiped out in the same step.
    MutualElimination,
    /// The step limit was reached (more survivors wins, equal is a draw).
    #[default]
    StepLimit,
    /// A strategy faulted (see [`FaultKind`]) and forfeited.
    Forfeit,
}

impl EndReason {
    /// `"elimination"`, `"mutual_elimination"`, `"step_limit"` or `"forfeit"`.
    pub fn as_str(self) -> &'static str {
        match self {
            EndReason::Elimination => "elimination",
            EndReason::MutualElimination => "mutual_elimination",
            EndReason::StepLimit => "step_limit",
            EndReason::Forfeit => "forfeit",
        }
    }
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What kind of fault a strategy committed; any fault forfeits the match.
///
/// A strategy reports the first two itself (as the [`StrategyErrorKind`] of a failed call, which
/// converts with `From`); the host judges the others.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FaultKind {
    /// It panicked (caught at the boundary).
    Panic,
    /// It returned an error (or could not be created, e.g. bad configuration).
    Error,
    /// Not one command per living agent.
    WrongCount,
    /// A command for an unknown, dead or repeated agent id.
    WrongIds,
    /// A NaN or infinite value.
    NonFinite,
    /// One call took longer than the hang limit.
    Hang,
    /// The worker process running it died during a call (exit, abort, signal, out of memory,
    /// stack overflow) or broke the worker protocol; only with worker processes.
    Crash,
}

impl FaultKind {
    /// Every kind, in declaration order.
    pub const ALL: [FaultKind; 7] = [
        FaultKind::Panic,
        FaultKind::Error,
        FaultKind::WrongCount,
        FaultKind::WrongIds,
        FaultKind::NonFinite,
        FaultKind::Hang,
        FaultKind::Crash,
    ];

    /// `"panic"`, `"error"`, `"wrong_count"`, `"wrong_ids"`, `"non_finite"`, `"hang"` or
    /// `"crash"`.
    pub fn as_str(self) -> &'static str {
        match self {
            FaultKind::Panic => "panic",
            FaultKind::Error => "error",
            FaultKind::WrongCount => "wrong_count",
            FaultKind::WrongIds => "wrong_ids",
            FaultKind::NonFinite => "non_finite",
            FaultKind::Hang => "hang",
            FaultKind::Crash => "crash",
        }
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<StrategyErrorKind> for FaultKind {
    fn from(kind: StrategyErrorKind) -> FaultKind {
        match kind {
            StrategyErrorKind::Panic => FaultKind::Panic,
            StrategyErrorKind::Error => FaultKind::Error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winner_and_side_round_trip() {
        for w in [Winner::Blue, Winner::Red, Winner::Draw] {
            assert_eq!(Winner::from_side(w.side()), w);
        }
        assert_eq!(Winner::from_side(Some(Side::Red)).as_str(), "red");
    }

    #[test]
    fn strategy_error_kinds_map_to_fault_kinds() {
        assert_eq!(FaultKind::from(StrategyErrorKind::Panic), FaultKind::Panic);
        assert_eq!(FaultKind::from(StrategyErrorKind::Error), FaultKind::Error);
    }

    #[test]
    fn display_is_the_snake_case_name() {
        assert_eq!(
            EndReason::MutualElimination.to_string(),
            "mutual_elimination"
        );
        assert_eq!(FaultKind::WrongIds.to_string(), "wrong_ids");
        assert_eq!(Winner::Draw.to_string(), "draw");
    }
}
