//! The wall guard (`guard = true` in the `hrl` and `drl` plugins, off by default): a learned step
//! that the arena would cut short at an obstacle or a wall is turned to the nearest heading
//! whose step it would not cut.
//!
//! The arena stops a move at its first contact and does not slide (docs/rules.md), and a learned
//! heading is a function of the observation, which does not change while the agent stands still:
//! a clone whose heading points into an obstacle stays pressed against it for the rest of the
//! match (the draws of the DAgger clones against idle, docs/results.md). The guard keeps the
//! speed, task and subgoal and changes only the heading, by the smallest turn of
//! [`GUARD_TURNS`] steps of π/[`GUARD_TURNS`] each way (the turn to the left first at equal
//! size) that lets at least [`FREE_SHARE`] of the step through; a step that no heading frees,
//! and every step that is not cut, goes out unchanged. Unlike the shield it looks at obstacles
//! only, never at enemies.

use glam::Vec2;
use plugins_sdk::{Command, MatchInfo, TeamView};
use std::f32::consts::PI;
use toolkit::geometry::{to_glam, unit};
use toolkit::planner::Planner;

/// Turns tried each way, in steps of π/`GUARD_TURNS` (the last one turns the agent about).
pub const GUARD_TURNS: usize = 16;
/// The share of a step that must get through for it not to count as cut.
pub const FREE_SHARE: f32 = 0.5;

/// The wall guard of one side of one match.
#[derive(Clone, Debug)]
pub struct WallGuard {
    planner: Planner,
    dt: f32,
    /// Commands turned so far.
    pub turned: u64,
}

impl WallGuard {
    /// The guard for the side of the match `info` describes.
    pub fn new(info: &MatchInfo) -> Self {
        Self {
            planner: Planner::new(&info.map, &info.params),
            dt: info.params.dt,
            turned: 0,
        }
    }

    /// Whether a step from `me` with `speed` and `heading` gets at least [`FREE_SHARE`] of its
    /// length through.
    fn free(&self, me: Vec2, speed: f32, heading: f32) -> bool {
        let len = speed * self.dt;
        let end = self.planner.cut_move(me, me + unit(heading) * len);
        end.distance(me) >= FREE_SHARE * len
    }

    /// Turns every command of `cmds` (one per agent of `view`, any order) whose step would be cut;
    /// call after the learned layer (and before the shield, if any).
    pub fn apply(&mut self, view: &TeamView, cmds: &mut [Command]) {
        for c in cmds.iter_mut() {
            if c.speed <= 0.0 {
                continue;
            }
            let Some(a) = view.agents.iter().find(|a| a.me.id == c.id) else {
                continue;
            };
            let me = to_glam(a.me.pos);
            if self.free(me, c.speed, c.heading) {
                continue;
            }
            let turn = (1..=GUARD_TURNS)
                .flat_map(|k| {
                    let d = PI * k as f32 / GUARD_TURNS as f32;
                    [d, -d]
                })
                .map(|d| plugins_sdk::wrap_angle(c.heading + d))
                .find(|&h| self.free(me, c.speed, h));
            if let Some(h) = turn {
                c.heading = h;
                self.turned += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, AgentView, MapInfo, Params, RVec, Rect, Side, Task, Vec2f};

    fn info() -> MatchInfo {
        MatchInfo {
            scale: 1,
            side: Side::Blue,
            seed: 1,
            params: Params::default(),
            map: MapInfo {
                width: 20.0,
                height: 20.0,
                rects: vec![Rect {
                    min: Vec2f::new(10.0, 5.0),
                    max: Vec2f::new(12.0, 15.0),
                }]
                .into_iter()
                .collect(),
                circles: RVec::new(),
            },
            config: Default::default(),
        }
    }

    fn view(x: f32, y: f32) -> TeamView {
        TeamView {
            step: 3,
            enemies_alive: 1,
            agents: vec![AgentView {
                me: AgentState {
                    id: 0,
                    pos: Vec2f::new(x, y),
                    vel: Vec2f::ZERO,
                    heading: 0.0,
                },
                task: Task::Search,
                subgoal: Vec2f::new(x, y),
                allies: RVec::new(),
                enemies: RVec::new(),
            }]
            .into_iter()
            .collect(),
            intel: RVec::new(),
        }
    }

    fn cmd(heading: f32, speed: f32) -> Command {
        Command {
            id: 0,
            speed,
            heading,
            task: Task::Search,
            subgoal: Vec2f::new(0.0, 0.0),
        }
    }

    #[test]
    fn a_step_into_an_obstacle_is_turned_along_it_a_free_step_is_kept() {
        let mut g = WallGuard::new(&info());
        // Pressed against the obstacle's left face (body radius 0.3), heading straight into it.
        let v = view(9.7, 10.0);
        let mut cmds = [cmd(0.0, 2.0)];
        g.apply(&v, &mut cmds);
        let h = cmds[0].heading;
        assert!(h.abs() > 0.3 && h.abs() <= PI, "turned off the face: {h}");
        assert!(
            g.free(Vec2::new(9.7, 10.0), 2.0, h),
            "the new step gets through"
        );
        assert_eq!(
            (cmds[0].speed, g.turned),
            (2.0, 1),
            "speed kept, one turn counted"
        );
        // The smallest turn that frees the step: no smaller one would have.
        for k in 1..GUARD_TURNS {
            let d = PI * k as f32 / GUARD_TURNS as f32;
            if d + 1e-4 < h.abs() {
                assert!(!g.free(Vec2::new(9.7, 10.0), 2.0, d));
                assert!(!g.free(Vec2::new(9.7, 10.0), 2.0, -d));
            }
        }
        // Away from the obstacle, or standing still, nothing changes.
        for (x, c) in [
            (5.0, cmd(0.0, 2.0)),
            (9.7, cmd(0.0, 0.0)),
            (9.7, cmd(PI, 2.0)),
        ] {
            let mut cmds = [c];
            g.apply(&view(x, 10.0), &mut cmds);
            assert_eq!(cmds[0].heading, c.heading);
        }
        assert_eq!(g.turned, 1);
    }
}
