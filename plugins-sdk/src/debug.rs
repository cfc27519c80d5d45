//! The debug channel: a short label and a few points or lines a strategy attaches to its agents'
//! commands, so that its reasoning ("focus → #3", a planned path) shows in the replay viewer and
//! in `arena match --trace`.
//!
//! The host asks for them with [`crate::Strategy::debug`] right after a successful
//! [`crate::Strategy::decide`], and only when someone looks (a replay or a trace is being
//! written); otherwise the method is never called and the channel costs nothing. Marks never
//! change a match: `debug` takes `&self`, and a failing `debug` call only loses that step's
//! marks.
//!
//! ```
//! use plugins_sdk::{DebugSink, Vec2f};
//!
//! let mut sink = DebugSink::new();
//! sink.label(3, "focus → #1")
//!     .line(3, Vec2f::new(1.0, 1.0), Vec2f::new(4.0, 2.0))
//!     .point(3, Vec2f::new(4.0, 2.0));
//! let m = &sink.marks()[0];
//! assert_eq!((m.id, m.label.as_str(), m.points.len(), m.lines.len()), (3, "focus → #1", 1, 1));
//! ```

use abi_stable::{
    StableAbi,
    std_types::{RString, RVec},
};

use crate::Vec2f;

/// The longest label kept, in characters; longer ones are cut (with `…`).
pub const MAX_LABEL_CHARS: usize = 40;

/// The most points, and separately the most lines, kept per agent and step; more are ignored.
pub const MAX_SHAPES: usize = 8;

/// A line segment to draw, m, world frame.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DebugLine {
    /// Start point.
    pub from: Vec2f,
    /// End point.
    pub to: Vec2f,
}

/// What a strategy shows about one agent's command in one step.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DebugMark {
    /// The agent (the id of its [`crate::Command`]).
    pub id: u32,
    /// A short label, at most [`MAX_LABEL_CHARS`] characters (empty: none).
    pub label: RString,
    /// Points to mark, m, at most [`MAX_SHAPES`].
    pub points: RVec<Vec2f>,
    /// Segments to draw, m, at most [`MAX_SHAPES`].
    pub lines: RVec<DebugLine>,
}

/// Where [`crate::Strategy::debug`] writes its marks: one [`DebugMark`] per agent it describes.
///
/// Every method takes the agent id first and returns the sink, so calls chain. Non-finite
/// coordinates are dropped, labels are cut at [`MAX_LABEL_CHARS`] characters, shapes beyond
/// [`MAX_SHAPES`] are ignored: a mark can never fault a strategy.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, Default, PartialEq)]
pub struct DebugSink {
    marks: RVec<DebugMark>,
}

impl DebugSink {
    /// An empty sink.
    pub fn new() -> DebugSink {
        DebugSink::default()
    }

    /// The mark of agent `id`, created empty on first use.
    fn mark(&mut self, id: u32) -> &mut DebugMark {
        let i = match self.marks.iter().position(|m| m.id == id) {
            Some(i) => i,
            None => {
                self.marks.push(DebugMark {
                    id,
                    ..DebugMark::default()
                });
                self.marks.len() - 1
            }
        };
        &mut self.marks[i]
    }

    /// Sets agent `id`'s label (replacing an earlier one), cut at [`MAX_LABEL_CHARS`].
    pub fn label(&mut self, id: u32, text: impl AsRef<str>) -> &mut DebugSink {
        let text = text.as_ref();
        let label = if text.chars().count() > MAX_LABEL_CHARS {
            let mut cut: String = text.chars().take(MAX_LABEL_CHARS - 1).collect();
            cut.push('…');
            cut
        } else {
            text.to_owned()
        };
        self.mark(id).label = label.into();
        self
    }

    /// Marks point `p` for agent `id` (e.g. a waypoint).
    pub fn point(&mut self, id: u32, p: Vec2f) -> &mut DebugSink {
        let m = self.mark(id);
        if p.is_finite() && m.points.len() < MAX_SHAPES {
            m.points.push(p);
        }
        self
    }

    /// Draws the segment `from`–`to` for agent `id` (e.g. to its target, or one leg of a path).
    pub fn line(&mut self, id: u32, from: Vec2f, to: Vec2f) -> &mut DebugSink {
        let m = self.mark(id);
        if from.is_finite() && to.is_finite() && m.lines.len() < MAX_SHAPES {
            m.lines.push(DebugLine { from, to });
        }
        self
    }

    /// Draws a path through `points` for agent `id`, as consecutive segments (at most
    /// [`MAX_SHAPES`] of them).
    pub fn path(&mut self, id: u32, points: &[Vec2f]) -> &mut DebugSink {
        for w in points.windows(2) {
            self.line(id, w[0], w[1]);
        }
        self
    }

    /// The marks written so far, in the order agents were first named.
    pub fn marks(&self) -> &[DebugMark] {
        &self.marks
    }

    /// Keeps only the marks `keep` accepts (the host drops marks of agents not in the team).
    pub fn retain(&mut self, keep: impl FnMut(&DebugMark) -> bool) {
        self.marks.retain(keep);
    }

    /// Empties the sink, keeping its memory for the next step.
    pub fn clear(&mut self) {
        self.marks.clear();
    }

    /// Whether no mark was written.
    pub fn is_empty(&self) -> bool {
        self.marks.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_hold_and_bad_numbers_are_dropped() {
        let mut s = DebugSink::new();
        let long = "x".repeat(100);
        s.label(1, &long);
        for i in 0..20 {
            s.point(1, Vec2f::new(i as f32, 0.0));
            s.line(1, Vec2f::ZERO, Vec2f::new(i as f32, 1.0));
        }
        s.point(1, Vec2f::new(f32::NAN, 0.0));
        let m = &s.marks()[0];
        assert_eq!(m.label.chars().count(), MAX_LABEL_CHARS);
        assert!(m.label.ends_with('…'));
        assert_eq!((m.points.len(), m.lines.len()), (MAX_SHAPES, MAX_SHAPES));
        assert!(m.points.iter().all(|p| p.is_finite()));
    }

    #[test]
    fn one_mark_per_agent_and_a_label_replaces_the_last() {
        let mut s = DebugSink::new();
        s.label(2, "a").label(5, "b").label(2, "c");
        s.path(
            5,
            &[Vec2f::ZERO, Vec2f::new(1.0, 0.0), Vec2f::new(1.0, 1.0)],
        );
        let ids: Vec<_> = s.marks().iter().map(|m| m.id).collect();
        assert_eq!(ids, [2, 5]);
        assert_eq!(s.marks()[0].label.as_str(), "c");
        assert_eq!(s.marks()[1].lines.len(), 2);
        s.clear();
        assert!(s.is_empty());
    }
}
