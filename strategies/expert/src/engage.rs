//! How a chasing agent moves against its target (the "path planning" half of a chase): a fixed
//! set of candidate steps judged by rules on the toolkit's one-step enemy model.

use glam::Vec2;
use plugins_sdk::Params;
use toolkit::{
    geometry::{heading_of, line_of_sight, unit},
    planner::Planner,
    threat::{EnemyModel, RANGE_MARGIN},
};

/// Within this distance of its target an agent picks its step by the engagement rules; farther
/// away it follows the planner's path, m.
pub const ENGAGE_DISTANCE: f32 = 2.2;
/// Distance of the flank staging point from the target, m (just outside its range after a step).
pub const STAGING_DISTANCE: f32 = 1.15;
/// Angle of the staging point off the target's heading, rad (well outside its sector).
pub const STAGING_ANGLE: f32 = 1.9;
/// Second choice of staging angle off the target's heading when the first is blocked, rad.
pub const STAGING_ANGLE_WIDE: f32 = 2.6;
/// Steps of a chase after which a trade of shots is accepted rather than waiting for a safe
/// step.
pub const PATIENCE: u32 = 40;
/// Allies within this distance of me count as the group I can fall back onto, m.
pub const GROUP_DISTANCE: f32 = 2.5;
/// Centre distance below which two bodies collide (2ρ2 with the default radius), plus a hair, m.
const CONTACT: f32 = 0.62;
/// Headings tried per step.
const HEADINGS: usize = 16;
/// Weight of the hits I take: above 1, so that an even trade of shots (one on one) ranks below
/// waiting for a volley or a free shot.
pub const EXPOSURE_WEIGHT: f32 = 2.2;
/// Weight of the hits I take while we are ahead in numbers (a trade only risks the lead).
pub const AHEAD_EXPOSURE: f32 = 3.0;
/// Weight of the hits I take once a chase has lasted [`PATIENCE`] steps (a trade then beats a
/// stalemate that would end in a draw).
pub const IMPATIENT_EXPOSURE: f32 = 0.8;
/// Expected shots a trapped agent takes per shot of the enemy's next step (it keeps firing until
/// it dies).
pub const TRAP_WEIGHT: f32 = 1.0;
/// Tie-break penalty for a step into an ally's body, in expected hits.
const CROWD_PENALTY: f32 = 0.05;
/// Tie-break bonus for standing, in expected hits.
const STAND_BONUS: f32 = 0.0002;
/// Tie-break weight per metre to the step's goal, in expected hits.
const GOAL_WEIGHT: f32 = 0.01;

/// Heading and speed for one step of a chase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engagement {
    /// Heading, rad.
    pub heading: f32,
    /// Speed, m/s.
    pub speed: f32,
}

/// What the engagement rules need to know.
#[derive(Clone, Copy, Debug)]
pub struct Situation<'a> {
    /// Scenario parameters.
    pub params: &'a Params,
    /// The static map's planner.
    pub planner: &'a Planner,
    /// My position.
    pub me: Vec2,
    /// My heading.
    pub heading: f32,
    /// The target's model.
    pub target: &'a EnemyModel,
    /// Models of every enemy near me (the target included).
    pub near: &'a [EnemyModel],
    /// The next positions of the allies already decided this step (they may shield me).
    pub allies: &'a [Vec2],
    /// The positions of all my other agents (planned where decided, else current).
    pub team: &'a [Vec2],
    /// Positions of the allies still to decide this step (they may join a volley).
    pub undecided: &'a [Vec2],
    /// Ids of the enemies that the allies decided before me will shoot at this step (one entry
    /// per shot).
    pub shots: &'a [u32],
    /// Whether this chase has lasted [`PATIENCE`] steps or more: a target that no safe step can
    /// reach (one that keeps turning onto me, or a stuck one facing me) is then traded with.
    pub impatient: bool,
    /// Whether we have more agents alive than the enemy: hits taken then weigh
    /// [`AHEAD_EXPOSURE`] (the lead wins at the step limit).
    pub ahead: bool,
}

/// One step of a chase (SPEC §8's Expert, motion part), or of any move near an enemy.
/// Candidates: standing facing the target, and full and half steps in 16 headings; a step the
/// arena would cut is never taken. Each is scored in expected hits on the toolkit's one-step
/// enemy model:
///
/// - \+ ε if I can hit the target from it;
/// - − [`EXPOSURE_WEIGHT`] · ε per enemy that will shoot me there (its sector, no decided ally
///   nearer to it inside that sector); the weight is above 1 so that an even trade ranks below
///   waiting for a volley or a free shot;
/// - − [`TRAP_WEIGHT`] · ε · (1 − ε)^k per active enemy that will turn onto me next step with no
///   way out ([`EnemyModel::traps`]), k the shots the team puts on it this step (decided allies
///   aiming at it, undecided ones within a step of its range, and mine);
/// - \+ ε · (1 − (1 − ε)^j) when I hit a target that stays put (or once impatient) and it
///   shoots me: my cover lets the j undecided allies within a step of its range fire with me;
/// - tie-breaks far below one expected hit: a step into an ally's body costs; standing when it
///   changes nothing; then progress (along the planner's path) toward the goal: the allies
///   behind me when I am the one it chases (drawing it into their fire), else the flank
///   staging point ([`STAGING_DISTANCE`] from it, [`STAGING_ANGLE`] off its heading on a free
///   side in its sight) or, when a decided ally draws its fire, the target itself.
///
/// Beyond [`ENGAGE_DISTANCE`] the agent follows the planner's path to the target. After
/// [`PATIENCE`] steps of a chase the exposure weighs [`IMPATIENT_EXPOSURE`], the trap term is
/// dropped and everyone closes in on the target (a trade beats a draw at the step limit).
pub fn engage(s: &Situation<'_>) -> Engagement {
    let p = s.params;
    let dt = p.dt;
    let max_step = p.max_speed * dt;
    let t = s.target;
    let face = heading_of(t.next - s.me, s.heading);
    if s.me.distance(t.pos) > ENGAGE_DISTANCE {
        let (h, len) = s.planner.steer(s.me, t.next, max_step, s.heading);
        return Engagement {
            heading: h,
            speed: len / dt,
        };
    }
    let side = {
        let rel = s.me - t.next;
        let f = unit(t.heading);
        if f.perp_dot(rel) >= 0.0 { 1.0 } else { -1.0 }
    };
    // The staging point: on my side first, then the other, then farther round (behind it);
    // the first one that is free and in sight of the target (an enemy pinned on an obstacle
    // corner leaves only some sides open).
    let staging = [
        side * STAGING_ANGLE,
        -side * STAGING_ANGLE,
        side * STAGING_ANGLE_WIDE,
        -side * STAGING_ANGLE_WIDE,
        std::f32::consts::PI,
    ]
    .iter()
    .map(|a| t.next + unit(t.heading + a) * STAGING_DISTANCE)
    .find(|q| s.planner.is_free(*q) && line_of_sight(*q, t.next, s.planner.rects()))
    .unwrap_or_else(|| {
        s.planner
            .nearest_free(t.next + unit(t.heading + side * STAGING_ANGLE) * STAGING_DISTANCE)
    });
    // An ally already decided and in the target's sector draws its fire: close in behind it
    // (safe steps only, so never nearer to the target than that ally) instead of going round.
    let shielded = s.allies.iter().any(|a| t.covers(*a, p, s.planner));
    let approach = if shielded { t.next } else { staging };

    let eps = p.hit_probability;
    // I am the one it chases (the nearest of us to it): falling back onto the allies behind me
    // draws it into their fire.
    let d_me = s.me.distance_squared(t.next);
    let bait = !s.team.iter().any(|a| a.distance_squared(t.next) < d_me);
    let group: Vec<Vec2> = s
        .team
        .iter()
        .copied()
        .filter(|a| a.distance(s.me) < GROUP_DISTANCE && a.distance(t.next) > s.me.distance(t.next))
        .collect();
    let rally =
        (!group.is_empty()).then(|| group.iter().copied().sum::<Vec2>() / group.len() as f32);
    // After a stand-off has lasted, everyone closes in on it (a volley beats a draw).
    let goal = match rally {
        _ if s.impatient => t.next,
        Some(r) if bait => r,
        _ => approach,
    };
    // Shots already aimed at an enemy this step by the allies decided before me.
    // Progress toward the goal is measured along the planner's path (its next waypoint, then
    // straight), so that an obstacle between me and the goal makes no local optimum.
    let waypoint = s.planner.next_waypoint(s.me, goal);
    let to_goal = |q: Vec2| q.distance(waypoint) + waypoint.distance(goal);
    // ... and those the allies still to decide can join (they are within one step of its range).
    let reach = p.attack_radius - RANGE_MARGIN + max_step;
    let shots_at = |m: &EnemyModel| {
        let decided = s.shots.iter().filter(|&&x| x == m.id).count();
        let joining = s
            .undecided
            .iter()
            .filter(|a| a.distance_squared(m.next) <= reach * reach)
            .count();
        (decided + joining) as i32
    };
    let stuck = t.next.distance_squared(t.pos) < 1e-4;
    let joiners = s
        .undecided
        .iter()
        .filter(|a| a.distance_squared(t.next) <= reach * reach)
        .count() as i32;
    let exposure_weight = if s.impatient {
        IMPATIENT_EXPOSURE
    } else if s.ahead {
        AHEAD_EXPOSURE
    } else {
        EXPOSURE_WEIGHT
    };
    let mut best: Option<(f32, Engagement)> = None;
    let mut consider = |heading: f32, len: f32| {
        let next = s.me + unit(heading) * len;
        if len > 0.0 && !s.planner.move_ok(s.me, next) {
            return;
        }
        let hits = t.hittable_from(next, heading, p, s.planner);
        // Expected hits: the one I make, the ones enemies make on me this step, and the shot of
        // an enemy that will turn onto me next step with no way out, if it survives this one.
        let gain = if hits { eps } else { 0.0 };
        let mut exposure = 0.0;
        let mut trap = 0.0;
        let mut volley = 0.0;
        // Leading a volley: against a target that stays put (blocked, or a stand-off that has
        // lasted), the one of us it shoots covers the allies behind it, who can then all step in
        // and fire with it (it fires once); the team gains their extra kill chance.
        if hits && (stuck || s.impatient) && t.threatens(next, s.allies, p, s.planner) {
            volley = eps * (1.0 - (1.0 - eps).powi(joiners));
        }
        for m in s.near {
            if m.threatens(next, s.allies, p, s.planner) {
                exposure += eps;
            }
            if !s.impatient && m.traps(next, s.team, p, s.planner) {
                let k = shots_at(m) + i32::from(hits && m.id == t.id);
                trap += TRAP_WEIGHT * eps * (1.0 - eps).powi(k);
            }
        }
        // Tie-breaks, far below one expected hit: no step into an ally's body (a collision
        // event), standing when it changes nothing, then toward the goal.
        let crowded = s
            .team
            .iter()
            .any(|a| a.distance_squared(next) < CONTACT * CONTACT);
        let score = gain - exposure_weight * exposure - trap + volley
            - if crowded { CROWD_PENALTY } else { 0.0 }
            + if len == 0.0 { STAND_BONUS } else { 0.0 }
            - GOAL_WEIGHT * to_goal(next);
        if best.is_none_or(|(b, _)| score > b) {
            best = Some((
                score,
                Engagement {
                    heading,
                    speed: len / dt,
                },
            ));
        }
    };
    consider(face, 0.0);
    for k in 0..HEADINGS {
        let h = face + std::f32::consts::TAU * k as f32 / HEADINGS as f32;
        // reduce_angle (not wrap_angle): the recorded matches depend on its rounding.
        let h = plugins_sdk::rules::reduce_angle(h);
        consider(h, max_step);
        consider(h, 0.5 * max_step);
    }
    best.map(|(_, e)| e).unwrap_or(Engagement {
        heading: face,
        speed: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{MapInfo, RVec};

    fn planner() -> Planner {
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        };
        Planner::new(&map, &Params::default())
    }

    fn standing(x: f32, y: f32, heading: f32) -> EnemyModel {
        EnemyModel {
            id: 0,
            pos: Vec2::new(x, y),
            next: Vec2::new(x, y),
            heading,
            active: false,
        }
    }

    fn situation<'a>(
        params: &'a Params,
        planner: &'a Planner,
        me: Vec2,
        target: &'a EnemyModel,
        near: &'a [EnemyModel],
    ) -> Situation<'a> {
        Situation {
            params,
            planner,
            me,
            heading: 0.0,
            target,
            near,
            allies: &[],
            team: &[],
            undecided: &[],
            shots: &[],
            impatient: false,
            ahead: false,
        }
    }

    #[test]
    fn behind_a_standing_enemy_keep_firing_out_of_its_sector() {
        let (params, planner) = (Params::default(), planner());
        let t = standing(10.0, 10.0, 0.0);
        let me = Vec2::new(9.2, 10.0);
        let e = engage(&situation(&params, &planner, me, &t, &[t]));
        let next = me + unit(e.heading) * e.speed * params.dt;
        assert!(
            t.hittable_from(next, e.heading, &params, &planner),
            "no shot from {next}"
        );
        assert!(
            !t.covers(next, &params, &planner),
            "in its sector at {next}"
        );
    }

    #[test]
    fn in_front_of_a_standing_enemy_go_round_not_in() {
        let (params, planner) = (Params::default(), planner());
        // It faces -x; I am 1.3 m in front of it, out of its range.
        let t = standing(10.0, 10.0, std::f32::consts::PI);
        let me = Vec2::new(8.7, 10.0);
        let e = engage(&situation(&params, &planner, me, &t, &[t]));
        let next = me + unit(e.heading) * e.speed * params.dt;
        assert!(
            !t.covers(next, &params, &planner),
            "stepped into its sector: {next}"
        );
        assert!(e.speed > 0.0);
        // A few more steps bring me off its heading and then into a safe shot.
        let mut p = me;
        let mut h = 0.0;
        let mut shot = false;
        let near = [t];
        for _ in 0..30 {
            let mut s = situation(&params, &planner, p, &t, &near);
            s.heading = h;
            let e = engage(&s);
            p += unit(e.heading) * e.speed * params.dt;
            h = e.heading;
            assert!(!t.covers(p, &params, &planner), "entered its sector at {p}");
            if t.hittable_from(p, h, &params, &planner) {
                shot = true;
                break;
            }
        }
        assert!(shot, "never reached a safe shot (at {p})");
    }

    fn chaser(x: f32, y: f32, toward: Vec2) -> EnemyModel {
        let pos = Vec2::new(x, y);
        let heading = heading_of(toward - pos, 0.0);
        EnemyModel {
            id: 0,
            pos,
            next: pos + unit(heading) * 0.2,
            heading,
            active: true,
        }
    }

    #[test]
    fn the_chasers_nearest_backs_off_instead_of_trading() {
        let (params, planner) = (Params::default(), planner());
        // It comes at me from 1.2 m: standing, I would be in its sector 1 m from it after its
        // step.
        let me = Vec2::new(10.0, 10.0);
        let t = chaser(11.2, 10.0, me);
        assert!(t.covers(me, &params, &planner));
        let e = engage(&situation(&params, &planner, me, &t, &[t]));
        let next = me + unit(e.heading) * e.speed * params.dt;
        assert!(
            !t.covers(next, &params, &planner),
            "stepped into its fire at {next}"
        );
        assert!(next.distance(t.next) > params.attack_radius);
    }

    #[test]
    fn a_flanker_steps_in_off_its_heading_while_it_chases_another() {
        let (params, planner) = (Params::default(), planner());
        // It chases the bait at (10, 10) from (11.3, 10); I stand 1.1 m off its path, beside it.
        let bait = Vec2::new(10.0, 10.0);
        let t = chaser(11.3, 10.0, bait);
        let me = Vec2::new(11.0, 11.1);
        let team = [bait + Vec2::new(-0.2, 0.0)];
        let near = [t];
        let mut s = situation(&params, &planner, me, &t, &near);
        s.team = &team;
        s.allies = &team;
        let e = engage(&s);
        let next = me + unit(e.heading) * e.speed * params.dt;
        assert!(
            t.hittable_from(next, e.heading, &params, &planner),
            "no shot from {next}"
        );
        assert!(!t.threatens(next, &team, &params, &planner));
    }

    #[test]
    fn far_away_the_planner_path_is_followed() {
        let (params, planner) = (Params::default(), planner());
        let t = standing(20.0, 10.0, 0.0);
        let e = engage(&situation(
            &params,
            &planner,
            Vec2::new(5.0, 10.0),
            &t,
            &[t],
        ));
        assert!((e.speed - params.max_speed).abs() < 1e-5);
        assert!(e.heading.abs() < 1e-5);
    }
}
