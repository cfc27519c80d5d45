//! Traces: what each strategy saw and answered, step by step, as JSON Lines, for offline study
//! of a strategy (`arena match --trace FILE`).
//!
//! One line per side and decide call, in play order (blue then red each step): a [`TraceStep`]
//! with the step, the side, the [`TeamView`] exactly as the strategy got it, the commands it
//! returned, its debug marks and the fault, if the answer was refused. Read it back with
//! [`read_trace`], or with any JSON tool (`jq 'select(.side == "blue") | .commands'`).

use std::{
    fs::File,
    io::{BufRead, BufReader, BufWriter, Write},
    path::{Path, PathBuf},
};

use plugins_sdk::{Command, DebugMark, Side, TeamView};
use serde::{Deserialize, Serialize};

/// One line of a trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceStep {
    /// Step index t (the view's `step`).
    pub step: u32,
    /// Whose call.
    pub side: Side,
    /// What the strategy was given.
    pub view: TeamView,
    /// What it answered (as returned, before the host's checks).
    pub commands: Vec<Command>,
    /// Its debug marks for these commands (absent when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub debug: Vec<DebugMark>,
    /// Why the answer was refused (a fault: the match ends here), if it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
}

/// The borrowed form written for every call, without copying the view.
#[derive(Serialize)]
struct TraceLine<'a> {
    step: u32,
    side: Side,
    view: &'a TeamView,
    commands: &'a [Command],
    #[serde(skip_serializing_if = "<[DebugMark]>::is_empty")]
    debug: &'a [DebugMark],
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<&'a str>,
}

/// A trace that cannot be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TraceError {
    /// File system error.
    #[error("trace {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line is not a trace step.
    #[error("trace {path}, line {line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// serde's message.
        message: String,
    },
}

/// Writes a trace line by line.
pub struct TraceWriter {
    path: PathBuf,
    out: BufWriter<File>,
}

impl TraceWriter {
    /// Creates (truncates) the file.
    pub fn create(path: &Path) -> Result<TraceWriter, TraceError> {
        let file = File::create(path).map_err(|source| TraceError::Io {
            path: path.to_owned(),
            source,
        })?;
        Ok(TraceWriter {
            path: path.to_owned(),
            out: BufWriter::new(file),
        })
    }

    /// Appends the line of one decide call.
    pub fn write(
        &mut self,
        side: Side,
        view: &TeamView,
        commands: &[Command],
        debug: &[DebugMark],
        fault: Option<&str>,
    ) -> Result<(), TraceError> {
        let line = TraceLine {
            step: view.step,
            side,
            view,
            commands,
            debug,
            fault,
        };
        let io = |source| TraceError::Io {
            path: self.path.clone(),
            source,
        };
        serde_json::to_writer(&mut self.out, &line).map_err(|e| io(e.into()))?;
        self.out.write_all(b"\n").map_err(io)?;
        // As the replay does: a match abandoned by the watchdog leaves every line on disk.
        self.out.flush().map_err(io)
    }

    /// Flushes to disk.
    pub fn finish(mut self) -> Result<(), TraceError> {
        self.out.flush().map_err(|source| TraceError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// Reads a trace file.
pub fn read_trace(path: &Path) -> Result<Vec<TraceStep>, TraceError> {
    let file = File::open(path).map_err(|source| TraceError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut steps = Vec::new();
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|source| TraceError::Io {
            path: path.to_owned(),
            source,
        })?;
        if line.trim().is_empty() {
            continue;
        }
        steps.push(serde_json::from_str(&line).map_err(|e| TraceError::Parse {
            path: path.to_owned(),
            line: i + 1,
            message: e.to_string(),
        })?);
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use plugins_sdk::{DebugSink, MatchInfo, RVec, Strategy, Task, Vec2f};

    use super::*;
    use crate::{
        game::{Entrant, Extras, MatchSpec, play, play_with},
        plugin::InProcess,
        replay::read_replay,
    };

    /// Walks east labelling every agent with the step; panics in `debug` from step 5 when its
    /// configuration says `panic`.
    struct Marker {
        step: u32,
        ids: Vec<(u32, Vec2f)>,
        panic: bool,
    }

    impl Strategy for Marker {
        const NAME: &'static str = "marker";
        const VERSION: &'static str = "0.0.0";
        fn new(info: &MatchInfo) -> Result<Self, String> {
            Ok(Marker {
                step: 0,
                ids: Vec::new(),
                panic: info.config.as_str() == "panic",
            })
        }
        fn decide(&mut self, view: &TeamView, out: &mut RVec<Command>) -> Result<(), String> {
            self.step = view.step;
            self.ids.clear();
            for a in view.agents.iter() {
                let goal = a.me.pos + Vec2f::new(1.0, 0.0);
                self.ids.push((a.me.id, goal));
                out.push(Command::toward(a.me.id, a.me.pos, goal, 1.0, Task::Search));
            }
            Ok(())
        }
        fn debug(&self, sink: &mut DebugSink) {
            assert!(!(self.panic && self.step >= 5), "debug gave up");
            for &(id, goal) in &self.ids {
                sink.label(id, format!("t{}", self.step)).point(id, goal);
            }
            // An id that is not in the team: the host drops it.
            sink.label(999, "ghost");
        }
    }

    fn entrant(config: &str) -> Entrant {
        Entrant {
            source: Arc::new(InProcess::new::<Marker>()),
            config: config.to_owned(),
        }
    }

    fn idle() -> Entrant {
        Entrant::new(Arc::new(InProcess::new::<strategy_idle::Idle>()))
    }

    fn spec(steps: u32) -> MatchSpec {
        let mut spec = MatchSpec::new(3, 3);
        spec.params.max_steps = steps;
        spec
    }

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("arena-host-{}-{name}", std::process::id()))
    }

    #[test]
    fn a_trace_holds_every_call_with_views_commands_and_marks() {
        let path = temp("trace.jsonl");
        let extras = Extras {
            trace: Some(path.clone()),
            ..Extras::default()
        };
        let r = play_with(&spec(12), &entrant(""), &idle(), extras).expect("plays");
        let lines = read_trace(&path).expect("reads");
        let _ = std::fs::remove_file(&path);
        assert_eq!(lines.len(), 2 * r.steps as usize);
        for (i, l) in lines.iter().enumerate() {
            assert_eq!(l.step, (i / 2) as u32);
            assert_eq!(l.side, if i % 2 == 0 { Side::Blue } else { Side::Red });
            assert_eq!(l.view.step, l.step);
            assert_eq!(l.commands.len(), l.view.agents.len());
            assert!(l.fault.is_none());
            if l.side == Side::Blue {
                let labels: Vec<_> = l.debug.iter().map(|m| m.label.as_str()).collect();
                let want = format!("t{}", l.step);
                assert_eq!(labels, vec![want.as_str(); 3], "the ghost id is dropped");
            } else {
                assert!(l.debug.is_empty(), "idle draws nothing");
            }
        }
    }

    #[test]
    fn a_replay_records_the_marks_of_the_step_that_led_to_each_frame() {
        let path = temp("replay.jsonl");
        let mut s = spec(6);
        s.replay = Some(path.clone());
        play(&s, &entrant(""), &idle()).expect("plays");
        let replay = read_replay(&path).expect("reads");
        let _ = std::fs::remove_file(&path);
        assert!(replay.frames[0].debug.is_empty());
        for f in &replay.frames[1..] {
            assert_eq!(f.debug.len(), 3, "step {}", f.step);
            assert!(f.debug.iter().all(|m| m.side == Side::Blue));
            assert_eq!(f.debug[0].label, format!("t{}", f.step - 1));
            assert_eq!(f.debug[0].points.len(), 1);
        }
    }

    #[test]
    fn watching_never_changes_a_match_even_when_debug_panics() {
        let same = |r: &crate::game::MatchResult| {
            (
                r.winner,
                r.reason,
                r.steps,
                r.blue.survivors,
                r.red.survivors,
                r.faults.len(),
            )
        };
        for config in ["", "panic"] {
            let plain = play(&spec(30), &entrant(config), &idle()).expect("plays");
            let extras = Extras {
                debug: true,
                ..Extras::default()
            };
            let watched = play_with(&spec(30), &entrant(config), &idle(), extras).expect("plays");
            assert_eq!(same(&plain), same(&watched), "{config:?}");
            assert!(watched.faults.is_empty(), "{:?}", watched.faults);
        }
    }
}
