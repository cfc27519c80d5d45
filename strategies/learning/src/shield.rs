//! A one-step safety shield over a learned team's commands (issue 18's optional variant,
//! `shield = true` in the `hrl` and `drl` plugins; never part of Table I's HRL or DRL).
//!
//! Near an enemy, each agent's learned step is scored the way the Expert scores its own steps,
//! on the toolkit's one-step enemy model ([`toolkit::threat`]): ε if after the step it can hit
//! an enemy, minus w · ε for every enemy that would shoot it (covers it with no ally nearer) and
//! for every active enemy that traps it for the next step, w = [`EXPOSURE_WEIGHT`] for an active
//! enemy (an even trade is allowed) and [`STATIC_EXPOSURE_WEIGHT`] for one that never moved. The same score is
//! computed for a fixed set of alternative steps ([`HEADINGS`] headings × full speed, half speed,
//! standing). When the learned step scores more than [`TOLERANCE`] below the best, the shield
//! replaces it with the best-scoring alternative (ties: the heading nearest the learned one);
//! otherwise the learned command goes out unchanged. Far from every enemy
//! ([`SHIELD_DISTANCE`]) nothing is checked. Agents are taken in id order; the positions that
//! count as allies are the already-shielded next positions of those before and the current ones
//! of those after.

use glam::Vec2;
use plugins_sdk::{Command, MatchInfo, Params, TeamView};
use toolkit::geometry::{to_glam, unit};
use toolkit::planner::Planner;
use toolkit::predict::Tracker;
use toolkit::team::others_planned;
use toolkit::threat::EnemyModel;

/// An agent farther than this from every known enemy is not checked, m.
pub const SHIELD_DISTANCE: f32 = 2.5;
/// Weight of a hit an agent takes from an active enemy (one seen to move or turn) against the
/// hits it makes: 1, so an even trade of shots is allowed and only a step that is worse than
/// trading (exposed without a shot of its own, or trapped) is replaced.
pub const EXPOSURE_WEIGHT: f32 = 1.0;
/// Weight of a hit an agent takes from an enemy that has never moved or turned: its sector stays
/// where it is, so it can always be flanked and no trade with it is needed.
pub const STATIC_EXPOSURE_WEIGHT: f32 = 2.2;
/// How far below the best alternative the learned step may score before it is replaced, in
/// expected hits.
pub const TOLERANCE: f32 = 0.05;
/// Alternative headings tried per agent.
pub const HEADINGS: usize = 16;
/// A track not seen for this many steps is left out of the enemy models.
pub const STALE_STEPS: u32 = 10;

/// The shield of one side of one match: it keeps its own enemy tracks.
#[derive(Clone, Debug)]
pub struct Shield {
    params: Params,
    planner: Planner,
    tracker: Tracker,
    /// Commands replaced so far.
    pub replaced: u64,
    /// Commands checked so far (an agent near an enemy).
    pub checked: u64,
}

impl Shield {
    /// The shield for the side of the match `info` describes.
    pub fn new(info: &MatchInfo) -> Self {
        Self {
            params: info.params,
            planner: Planner::new(&info.map, &info.params),
            tracker: Tracker::new(),
            replaced: 0,
            checked: 0,
        }
    }

    /// Score of agent at `p` stepping with `speed`, `heading`: hits made minus weighted hits
    /// taken, with `others` the allies' positions after the step.
    fn score(
        &self,
        me: Vec2,
        speed: f32,
        heading: f32,
        models: &[EnemyModel],
        others: &[Vec2],
    ) -> f32 {
        let (hit, taken) = step_outcome(
            &self.planner,
            &self.params,
            me,
            speed,
            heading,
            models,
            others,
        );
        let eps = self.params.hit_probability;
        let made = if hit { eps } else { 0.0 };
        made - eps * taken
    }

    /// Checks and, where the learned step is clearly worse than an alternative, replaces the
    /// speed and heading of `cmds` (one per agent of `view`, any order); tasks and subgoals are
    /// kept. Call once per step, after the learned layer decided.
    pub fn apply(&mut self, view: &TeamView, cmds: &mut [Command]) {
        self.tracker
            .update(view, &self.params, self.planner.rects());
        let team: Vec<Vec2> = view.agents.iter().map(|a| to_glam(a.me.pos)).collect();
        let models = enemy_models(&self.tracker, view.step, &team, &self.planner, &self.params);
        if models.is_empty() {
            return;
        }
        let mut next = team.clone();
        let mut order: Vec<usize> = (0..view.agents.len()).collect();
        order.sort_by_key(|&i| view.agents[i].me.id);
        for i in order {
            let a = &view.agents[i];
            let me = team[i];
            let Some(c) = cmds.iter_mut().find(|c| c.id == a.me.id) else {
                continue;
            };
            let near = near_models(&models, me);
            let step = |speed: f32, heading: f32| {
                self.planner
                    .cut_move(me, me + unit(heading) * speed * self.params.dt)
            };
            if near.is_empty() {
                next[i] = step(c.speed, c.heading);
                continue;
            }
            self.checked += 1;
            let others = others_planned(&next, i);
            let learned = self.score(me, c.speed, c.heading, &near, &others);
            let v = self.params.max_speed;
            let mut best: Option<(f32, f32, f32, f32)> = None;
            for k in 0..HEADINGS {
                let h = plugins_sdk::wrap_angle(
                    c.heading + std::f32::consts::TAU * k as f32 / HEADINGS as f32,
                );
                for speed in [v, 0.5 * v, 0.0] {
                    let s = self.score(me, speed, h, &near, &others);
                    let turn = plugins_sdk::wrap_angle(h - c.heading).abs();
                    let better = match best {
                        None => true,
                        Some((bs, bt, _, _)) => {
                            s > bs + 1e-6 || ((s - bs).abs() <= 1e-6 && turn < bt)
                        }
                    };
                    if better {
                        best = Some((s, turn, speed, h));
                    }
                }
            }
            if let Some((s, _, speed, h)) = best
                && s > learned + TOLERANCE
            {
                c.speed = speed;
                c.heading = h;
                self.replaced += 1;
            }
            next[i] = step(c.speed, c.heading);
        }
    }
}

/// The one-step models of the enemies `tracker` holds, against our `team` (current positions),
/// leaving out tracks not seen for more than [`STALE_STEPS`] steps before `step`.
pub fn enemy_models(
    tracker: &Tracker,
    step: u32,
    team: &[Vec2],
    planner: &Planner,
    params: &Params,
) -> Vec<EnemyModel> {
    tracker
        .tracks()
        .iter()
        .filter(|t| step.saturating_sub(t.seen) <= STALE_STEPS)
        .map(|t| EnemyModel::from_track(t, team, planner, params))
        .collect()
}

/// The models of `models` within [`SHIELD_DISTANCE`] of `me`: the enemies a step near `me` is
/// checked against.
pub fn near_models(models: &[EnemyModel], me: Vec2) -> Vec<EnemyModel> {
    models
        .iter()
        .filter(|m| m.pos.distance(me) <= SHIELD_DISTANCE)
        .copied()
        .collect()
}

/// What one step of the agent at `me` with `speed`, `heading` meets on the enemy `models`, with
/// `others` the allies' positions after the step: whether it can hit an enemy from where it
/// ends, and the weighted hits it takes ([`EXPOSURE_WEIGHT`] for each active enemy that would
/// shoot or trap it, [`STATIC_EXPOSURE_WEIGHT`] for each that never moved). The shield's score
/// and the HRL's exposure block ([`crate::hrl::LowerLayout::Exposure`]) are both made of it.
pub fn step_outcome(
    planner: &Planner,
    params: &Params,
    me: Vec2,
    speed: f32,
    heading: f32,
    models: &[EnemyModel],
    others: &[Vec2],
) -> (bool, f32) {
    let p = planner.cut_move(me, me + unit(heading) * speed * params.dt);
    let hit = models
        .iter()
        .any(|m| m.hittable_from(p, heading, params, planner));
    let taken: f32 = models
        .iter()
        .filter(|m| m.threatens(p, others, params, planner) || m.traps(p, others, params, planner))
        .map(|m| {
            if m.active {
                EXPOSURE_WEIGHT
            } else {
                STATIC_EXPOSURE_WEIGHT
            }
        })
        .sum();
    (hit, taken)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, AgentView, EnemyInfo, MapInfo, RVec, Side, Task, Vec2f};
    use std::f32::consts::PI;

    fn info() -> MatchInfo {
        MatchInfo {
            scale: 1,
            side: Side::Blue,
            seed: 1,
            params: Params::default(),
            map: MapInfo {
                width: 20.0,
                height: 20.0,
                rects: RVec::new(),
                circles: RVec::new(),
            },
            config: Default::default(),
        }
    }

    /// Me at `me` (x, y, heading), one standing enemy at `enemy` (x, y, heading), in view.
    fn view(step: u32, me: (f32, f32, f32), enemy: (f32, f32, f32)) -> TeamView {
        let e = EnemyInfo {
            id: 0,
            pos: Vec2f::new(enemy.0, enemy.1),
            vel: Vec2f::ZERO,
            heading: enemy.2,
        };
        TeamView {
            step,
            enemies_alive: 1,
            agents: vec![AgentView {
                me: AgentState {
                    id: 0,
                    pos: Vec2f::new(me.0, me.1),
                    vel: Vec2f::ZERO,
                    heading: me.2,
                },
                task: Task::Chase,
                subgoal: Vec2f::new(enemy.0, enemy.1),
                allies: RVec::new(),
                enemies: vec![e].into_iter().collect(),
            }]
            .into_iter()
            .collect(),
            intel: vec![e].into_iter().collect(),
        }
    }

    fn cmd(speed: f32, heading: f32) -> [Command; 1] {
        [Command {
            id: 0,
            speed,
            heading,
            task: Task::Chase,
            subgoal: Vec2f::ZERO,
        }]
    }

    #[test]
    fn a_charge_into_a_facing_enemys_sector_is_replaced_a_safe_wait_is_kept() {
        // A standing enemy at (10, 10) facing +x; I stand 1.1 m in front of it, just out of
        // its 1 m range.
        let v = view(0, (11.1, 10.0, PI), (10.0, 10.0, 0.0));
        // Waiting where I am: out of its range and nothing better within one step.
        let mut s = Shield::new(&info());
        let mut c = cmd(0.0, PI);
        s.apply(&v, &mut c);
        assert_eq!((c[0].speed, c[0].heading), (0.0, PI));
        assert_eq!((s.checked, s.replaced), (1, 0));
        // Charging it head-on: a shot of mine for one of its, weighted 2.2; replaced by a step
        // that stays out of its sector.
        let mut s = Shield::new(&info());
        let mut c = cmd(2.0, PI);
        s.apply(&v, &mut c);
        assert_eq!((s.checked, s.replaced), (1, 1));
        let me = Vec2::new(11.1, 10.0);
        let p = me + unit(c[0].heading) * c[0].speed * Params::default().dt;
        assert!(
            p.distance(Vec2::new(10.0, 10.0)) > 1.0,
            "the replacement ends out of the enemy's range: {p}"
        );
    }

    #[test]
    fn far_from_every_enemy_nothing_is_checked() {
        let mut s = Shield::new(&info());
        let v = view(0, (2.0, 2.0, 0.0), (15.0, 15.0, 0.0));
        let mut c = cmd(1.0, 0.3);
        s.apply(&v, &mut c);
        assert_eq!((c[0].speed, c[0].heading), (1.0, 0.3));
        assert_eq!(s.checked, 0);
    }
}
