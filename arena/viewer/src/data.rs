//! The compact JSON the viewer page embeds: a [`Replay`] with short keys, positional arrays and
//! coordinates rounded to the millimetre, so that a V20 match stays small enough to embed several
//! times in one report.

use std::collections::HashMap;

use plugins_sdk::{Side, Task};
use serde::Serialize;

use arena_host::game::{MatchResult, StrategyId};

use arena_host::replay::{FrameAgent, Replay};

/// Version of the embedded payload (`viewer` field), bumped when the page's reader changes.
pub const VIEWER_FORMAT: u32 = 1;

/// Task names in index order: the viewer stores a task as its paper code f + 3.
pub const TASKS: [&str; 4] = ["search", "escape", "support", "chase"];

/// The parameters the viewer draws with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewParams {
    /// Step length δt, s.
    pub dt: f32,
    /// Step limit T.
    pub max_steps: u32,
    /// Body radius ρ2, m.
    pub body_radius: f32,
    /// Attack sector radius ρ1, m.
    pub attack_radius: f32,
    /// Attack sector full angle θ1, rad.
    pub attack_angle: f32,
    /// Observation window length d1 (x extent), m.
    pub window_length: f32,
    /// Observation window width d2 (y extent), m.
    pub window_width: f32,
    /// Covering circle radius ρ3, m.
    pub cover_radius: f32,
    /// Blue spawn x range, m.
    pub blue_spawn: [f32; 2],
    /// Red spawn x range, m.
    pub red_spawn: [f32; 2],
}

/// An agent in a frame: `[side, id, x, y, heading, speed, task, subgoal_x, subgoal_y]` with side
/// 0 = blue, 1 = red and task = f + 3 (index into [`TASKS`]).
pub type ViewAgent = (u8, u32, f32, f32, f32, f32, u8, f32, f32);

/// A shot: `[side, shooter, target, hit]`, hit 1 or 0.
pub type ViewShot = (u8, u32, u32, u8);

/// An agent eliminated in the step that led to a frame: `[side, id, x, y]`.
pub type ViewDead = (u8, u32, f32, f32);

/// A strategy's debug mark on one agent's command: `[side, id, label, [[x, y], …] points,
/// [[x0, y0, x1, y1], …] lines]` (see [`plugins_sdk::Strategy::debug`]).
pub type ViewMark = (u8, u32, String, Vec<[f32; 2]>, Vec<[f32; 4]>);

/// One state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewFrame {
    /// Completed steps.
    pub s: u32,
    /// Living agents, blue then red, by id.
    pub a: Vec<ViewAgent>,
    /// Shots of the step that led here.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub shots: Vec<ViewShot>,
    /// Agents eliminated in that step, where they were hit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dead: Vec<ViewDead>,
    /// Agents with a collision event in that step: `[side, id]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub coll: Vec<(u8, u32)>,
    /// The strategies' debug marks on the commands of that step.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dbg: Vec<ViewMark>,
}

/// Everything the viewer page needs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewerData {
    /// [`VIEWER_FORMAT`].
    pub viewer: u32,
    /// Match seed.
    pub seed: u64,
    /// Agents per team.
    pub scale: u32,
    /// Blue strategy.
    pub blue: StrategyId,
    /// Red strategy.
    pub red: StrategyId,
    /// Field width and height, m.
    pub field: [f32; 2],
    /// Parameters drawn.
    pub params: ViewParams,
    /// Task names by index.
    pub tasks: [&'static str; 4],
    /// Obstacles: `[x_min, y_min, x_max, y_max]`.
    pub rects: Vec<[f32; 4]>,
    /// Covering circles: `[x, y, radius]`.
    pub circles: Vec<[f32; 3]>,
    /// Every state, in order.
    pub frames: Vec<ViewFrame>,
    /// The result, `null` when the replay was cut short.
    pub end: Option<MatchResult>,
}

/// Rounds to the millimetre (or milliradian): what the eye can see, and a third of the bytes.
fn mm(v: f32) -> f32 {
    if v.is_finite() {
        (v * 1000.0).round() / 1000.0
    } else {
        0.0
    }
}

fn side_index(side: Side) -> u8 {
    side as u8
}

/// The viewer's task index (paper code f + 3).
pub fn task_index(task: Task) -> u8 {
    (task.code() + 3) as u8
}

fn agent(a: &FrameAgent) -> ViewAgent {
    (
        side_index(a.side),
        a.id,
        mm(a.pos[0]),
        mm(a.pos[1]),
        mm(a.heading),
        mm(a.speed),
        task_index(a.task),
        mm(a.subgoal[0]),
        mm(a.subgoal[1]),
    )
}

impl ViewerData {
    /// Converts a replay. Eliminated agents are placed where the replay's `fallen` list says; for
    /// replays written before that field existed, at their position in the previous frame.
    pub fn from_replay(replay: &Replay) -> ViewerData {
        let h = &replay.header;
        let p = &h.params;
        let mut frames = Vec::with_capacity(replay.frames.len());
        let mut previous: HashMap<(u8, u32), [f32; 2]> = HashMap::new();
        for f in &replay.frames {
            let fallen: HashMap<(u8, u32), [f32; 2]> = f
                .fallen
                .iter()
                .map(|a| ((side_index(a.side), a.id), a.pos))
                .collect();
            let dead = f
                .events
                .eliminated
                .iter()
                .filter_map(|&(side, id)| {
                    let k = (side_index(side), id);
                    fallen
                        .get(&k)
                        .or_else(|| previous.get(&k))
                        .map(|p| (k.0, id, mm(p[0]), mm(p[1])))
                })
                .collect();
            frames.push(ViewFrame {
                s: f.step,
                a: f.agents.iter().map(agent).collect(),
                shots: f
                    .events
                    .shots
                    .iter()
                    .map(|s| (side_index(s.side), s.shooter, s.target, u8::from(s.hit)))
                    .collect(),
                dead,
                coll: f
                    .events
                    .collisions
                    .iter()
                    .map(|&(side, id)| (side_index(side), id))
                    .collect(),
                dbg: f
                    .debug
                    .iter()
                    .map(|m| {
                        (
                            side_index(m.side),
                            m.id,
                            m.label.clone(),
                            m.points.iter().map(|p| [mm(p[0]), mm(p[1])]).collect(),
                            m.lines
                                .iter()
                                .map(|[a, b]| [mm(a[0]), mm(a[1]), mm(b[0]), mm(b[1])])
                                .collect(),
                        )
                    })
                    .collect(),
            });
            previous = f
                .agents
                .iter()
                .map(|a| ((side_index(a.side), a.id), a.pos))
                .collect();
        }
        ViewerData {
            viewer: VIEWER_FORMAT,
            seed: h.seed,
            scale: h.scale,
            blue: h.blue.clone(),
            red: h.red.clone(),
            field: [p.field_width, p.field_height],
            params: ViewParams {
                dt: p.dt,
                max_steps: p.max_steps,
                body_radius: p.body_radius,
                attack_radius: p.attack_radius,
                attack_angle: p.attack_angle,
                window_length: p.window_length,
                window_width: p.window_width,
                cover_radius: p.cover_radius,
                blue_spawn: [p.blue_spawn_x_min, p.blue_spawn_x_max],
                red_spawn: [p.red_spawn_x_min, p.red_spawn_x_max],
            },
            tasks: TASKS,
            rects: h
                .rects
                .iter()
                .map(|r| [mm(r.min.x), mm(r.min.y), mm(r.max.x), mm(r.max.y)])
                .collect(),
            circles: h
                .circles
                .iter()
                .map(|c| [mm(c.center.x), mm(c.center.y), c.radius])
                .collect(),
            frames,
            end: replay.end.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arena_host::replay::{Frame, FrameMark, Header};
    use arena_world::{StepEvents, combat::Shot};
    use plugins_sdk::Params;

    fn agent(side: Side, id: u32, x: f32) -> FrameAgent {
        FrameAgent {
            side,
            id,
            pos: [x, 1.0],
            heading: 0.0,
            speed: 0.0,
            task: Task::Chase,
            subgoal: [x, 1.0],
        }
    }

    fn replay(fallen: Vec<FrameAgent>) -> Replay {
        let who = StrategyId {
            name: "t".into(),
            version: "0".into(),
            config_hash: String::new(),
        };
        let events = StepEvents {
            shots: vec![Shot {
                side: Side::Blue,
                shooter: 0,
                target: 0,
                hit: true,
            }],
            eliminated: vec![(Side::Red, 0)],
            collisions: vec![],
        };
        Replay {
            header: Header {
                format: 1,
                seed: 0,
                scale: 1,
                params: Params::default(),
                rects: vec![],
                circles: vec![],
                blue: who.clone(),
                red: who,
            },
            frames: vec![
                Frame {
                    step: 0,
                    agents: vec![agent(Side::Blue, 0, 1.0), agent(Side::Red, 0, 2.0)],
                    events: StepEvents::default(),
                    fallen: vec![],
                    debug: vec![],
                },
                Frame {
                    step: 1,
                    agents: vec![agent(Side::Blue, 0, 1.1)],
                    events,
                    fallen,
                    debug: vec![FrameMark {
                        side: Side::Blue,
                        id: 0,
                        label: "focus → #0".into(),
                        points: vec![[2.0, 1.0]],
                        lines: vec![[[1.1, 1.0], [2.000_4, 1.0]]],
                    }],
                },
            ],
            end: None,
        }
    }

    #[test]
    fn the_fallen_are_placed_where_recorded_or_else_where_last_seen() {
        let recorded = ViewerData::from_replay(&replay(vec![agent(Side::Red, 0, 1.8)]));
        assert_eq!(recorded.frames[1].dead, vec![(1, 0, 1.8, 1.0)]);
        // A replay from before `fallen` existed: the previous frame's position.
        let old = ViewerData::from_replay(&replay(vec![]));
        assert_eq!(old.frames[1].dead, vec![(1, 0, 2.0, 1.0)]);
        assert_eq!(old.frames[1].shots, vec![(0, 0, 0, 1)]);
        assert_eq!(old.frames[1].a.len(), 1);
        assert!(old.end.is_none());
        assert!(old.frames[0].dbg.is_empty());
        assert_eq!(
            old.frames[1].dbg,
            vec![(
                0,
                0,
                "focus → #0".to_owned(),
                vec![[2.0, 1.0]],
                vec![[1.1, 1.0, 2.0, 1.0]]
            )]
        );
    }

    #[test]
    fn task_indices_follow_the_paper_codes() {
        for (i, t) in [Task::Search, Task::Escape, Task::Support, Task::Chase]
            .into_iter()
            .enumerate()
        {
            assert_eq!(task_index(t) as usize, i);
            assert_eq!(TASKS[i], t.as_str());
        }
    }

    #[test]
    fn rounding_keeps_millimetres_and_drops_non_finite() {
        assert_eq!(mm(11.846_485), 11.846);
        assert_eq!(mm(-0.133_891), -0.134);
        assert_eq!(mm(f32::NAN), 0.0);
    }
}
