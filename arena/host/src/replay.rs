//! Replays: a match's full per-step state and events as JSON Lines, with a reader.
//!
//! Line 1 is a [`Header`] (format version, seed, scale, parameters, map, strategies); then one
//! [`Frame`] per state, starting with the initial state (step 0, no events) and one after every
//! step; the last line is the [`crate::game::MatchResult`] once the match is over. Every line is
//! an object with a `"type"` field: `"header"`, `"frame"` or `"end"`.
//!
//! A frame's `fallen` list (the agents eliminated in its step, where they were hit) and its
//! `debug` list (the strategies' debug marks on the commands of its step, [`FrameMark`]) were
//! added after format 1 shipped; both are optional and left out when empty, so older replays
//! still read (see `docs/viewer.md`).

use std::{
    fs::File,
    io::{BufRead, BufReader, BufWriter, Write},
    path::{Path, PathBuf},
};

use plugins_sdk::{Circle, DebugMark, Params, Rect, Side, Task};
use serde::{Deserialize, Serialize};

use crate::result::{MatchResult, StrategyId};

use arena_world::{Agent, StepEvents, World};

/// Version of the replay format, bumped on incompatible changes.
pub const FORMAT_VERSION: u32 = 1;

/// The first line of a replay.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`FORMAT_VERSION`] of the writer.
    pub format: u32,
    /// Match seed.
    pub seed: u64,
    /// Agents per team.
    pub scale: u32,
    /// Parameters in force.
    pub params: Params,
    /// Obstacles.
    pub rects: Vec<Rect>,
    /// Covering circles.
    pub circles: Vec<Circle>,
    /// Blue strategy.
    pub blue: StrategyId,
    /// Red strategy.
    pub red: StrategyId,
}

/// One living agent in a frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameAgent {
    /// Team.
    pub side: Side,
    /// Id within the team.
    pub id: u32,
    /// Position, m.
    pub pos: [f32; 2],
    /// Heading, rad.
    pub heading: f32,
    /// Speed commanded, m/s.
    pub speed: f32,
    /// Declared task.
    pub task: Task,
    /// Declared subgoal, m.
    pub subgoal: [f32; 2],
}

impl FrameAgent {
    fn of(side: Side, a: &Agent) -> FrameAgent {
        FrameAgent {
            side,
            id: a.id,
            pos: a.pos.into(),
            heading: a.heading,
            speed: a.speed,
            task: a.task,
            subgoal: a.subgoal.into(),
        }
    }
}

/// The state after `step` completed steps and what happened during the last one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Completed steps.
    pub step: u32,
    /// Living agents, blue then red, by id.
    pub agents: Vec<FrameAgent>,
    /// Shots, eliminations and collision events of the step that led here.
    pub events: StepEvents,
    /// The agents eliminated in the step that led here, as they were when hit (position after
    /// that step's move). Absent from replays written before this field existed (read as empty);
    /// viewers then fall back to the previous frame's position.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fallen: Vec<FrameAgent>,
    /// The debug marks the strategies attached to the commands of the step that led here (the
    /// labels, points and lines of [`plugins_sdk::Strategy::debug`]), blue then red. Absent when
    /// no strategy gave any, and in replays written before this field existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub debug: Vec<FrameMark>,
}

/// One agent's debug mark in a frame: [`DebugMark`] with its side, coordinates as `[x, y]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameMark {
    /// Team.
    pub side: Side,
    /// Agent id.
    pub id: u32,
    /// The label (absent when empty).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Points, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<[f32; 2]>,
    /// Segments `[[x0, y0], [x1, y1]]`, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lines: Vec<[[f32; 2]; 2]>,
}

impl FrameMark {
    /// `side`'s mark `m`.
    pub fn of(side: Side, m: &DebugMark) -> FrameMark {
        FrameMark {
            side,
            id: m.id,
            label: m.label.to_string(),
            points: m.points.iter().map(|&p| p.into()).collect(),
            lines: m
                .lines
                .iter()
                .map(|l| [l.from.into(), l.to.into()])
                .collect(),
        }
    }
}

impl Frame {
    /// The frame of a world's current state.
    pub fn of(world: &World, events: &StepEvents) -> Frame {
        let agents = [Side::Blue, Side::Red]
            .into_iter()
            .flat_map(|side| {
                world.agents[side as usize]
                    .iter()
                    .filter(|a| a.alive)
                    .map(move |a| FrameAgent::of(side, a))
            })
            .collect();
        let fallen = events
            .eliminated
            .iter()
            .filter_map(|&(side, id)| {
                world.agents[side as usize]
                    .get(id as usize)
                    .map(|a| FrameAgent::of(side, a))
            })
            .collect();
        Frame {
            step: world.step,
            agents,
            events: events.clone(),
            fallen,
            debug: Vec::new(),
        }
    }
}

/// One line of a replay file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)]
pub enum Record {
    /// First line.
    Header(Header),
    /// A state.
    Frame(Frame),
    /// Last line.
    End(MatchResult),
}

/// A replay that cannot be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// File system error.
    #[error("replay {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line is not a valid record.
    #[error("replay {path}, line {line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// serde's message.
        message: String,
    },
    /// The file does not start with a header or has a newer format.
    #[error("replay {path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Writes a replay line by line.
pub struct ReplayWriter {
    path: PathBuf,
    out: BufWriter<File>,
}

impl ReplayWriter {
    /// Creates (truncates) the file.
    pub fn create(path: &Path) -> Result<ReplayWriter, ReplayError> {
        let file = File::create(path).map_err(|source| ReplayError::Io {
            path: path.to_owned(),
            source,
        })?;
        Ok(ReplayWriter {
            path: path.to_owned(),
            out: BufWriter::new(file),
        })
    }

    /// Appends one record and hands it to the OS, so that a match abandoned by the watchdog (a
    /// hang: its thread never finishes the replay) or a killed process leaves every state up to
    /// the last one on disk. One write per step costs nothing next to encoding the frame.
    pub fn write(&mut self, record: &Record) -> Result<(), ReplayError> {
        let io = |source| ReplayError::Io {
            path: self.path.clone(),
            source,
        };
        serde_json::to_writer(&mut self.out, record).map_err(|e| io(e.into()))?;
        self.out.write_all(b"\n").map_err(io)?;
        self.out.flush().map_err(io)
    }

    /// Flushes to disk.
    pub fn finish(mut self) -> Result<(), ReplayError> {
        self.out.flush().map_err(|source| ReplayError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// A replay read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// First line.
    pub header: Header,
    /// Every frame, in order.
    pub frames: Vec<Frame>,
    /// The result, absent if the match was cut short (e.g. the process was killed).
    pub end: Option<MatchResult>,
}

/// Reads a replay file.
pub fn read_replay(path: &Path) -> Result<Replay, ReplayError> {
    let file = File::open(path).map_err(|source| ReplayError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut header = None;
    let mut frames = Vec::new();
    let mut end = None;
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|source| ReplayError::Io {
            path: path.to_owned(),
            source,
        })?;
        if line.trim().is_empty() {
            continue;
        }
        let rec: Record = serde_json::from_str(&line).map_err(|e| ReplayError::Parse {
            path: path.to_owned(),
            line: i + 1,
            message: e.to_string(),
        })?;
        match rec {
            Record::Header(h) if header.is_none() => {
                if h.format > FORMAT_VERSION {
                    return Err(ReplayError::Format {
                        path: path.to_owned(),
                        message: format!(
                            "format {} is newer than this arena's {FORMAT_VERSION}; upgrade the arena",
                            h.format
                        ),
                    });
                }
                header = Some(h);
            }
            Record::Header(_) => {
                return Err(ReplayError::Format {
                    path: path.to_owned(),
                    message: format!("second header at line {}", i + 1),
                });
            }
            _ if header.is_none() => {
                return Err(ReplayError::Format {
                    path: path.to_owned(),
                    message: "first line is not a header".to_owned(),
                });
            }
            Record::Frame(f) => frames.push(f),
            Record::End(r) => end = Some(r),
        }
    }
    let header = header.ok_or_else(|| ReplayError::Format {
        path: path.to_owned(),
        message: "empty file".to_owned(),
    })?;
    Ok(Replay {
        header,
        frames,
        end,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_without_fallen_still_read_and_empty_fallen_is_not_written() {
        let old = r#"{"type":"frame","step":3,"agents":[],"events":{"shots":[],"eliminated":[],"collisions":[]}}"#;
        let Record::Frame(f) = serde_json::from_str(old).expect("old frame parses") else {
            panic!("not a frame");
        };
        assert!(f.fallen.is_empty());
        let again = serde_json::to_string(&Record::Frame(f)).expect("serializes");
        assert!(!again.contains("fallen"), "{again}");
        assert!(!again.contains("debug"), "{again}");
    }

    #[test]
    fn debug_marks_round_trip() {
        let mut sink = plugins_sdk::DebugSink::new();
        sink.label(2, "focus → #1")
            .line(2, [1.0, 2.0].into(), [3.0, 4.0].into());
        let mark = FrameMark::of(Side::Red, &sink.marks()[0]);
        let text = serde_json::to_string(&mark).expect("serializes");
        assert_eq!(
            text,
            r#"{"side":"red","id":2,"label":"focus → #1","lines":[[[1.0,2.0],[3.0,4.0]]]}"#
        );
        let back: FrameMark = serde_json::from_str(&text).expect("reads");
        assert_eq!(back, mark);
    }
}
