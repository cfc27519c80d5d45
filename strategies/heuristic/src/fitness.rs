//! The fitness of one candidate move: benefit − threat − collision risk (+ guidance).

use glam::Vec2;
use plugins_sdk::Params;
use plugins_sdk::rules::reduce_angle;
use toolkit::{
    geometry::{heading_of, unit},
    planner::Planner,
    threat::{EnemyModel, RANGE_MARGIN},
};

/// Weights of the fitness terms (benefit has weight 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Weight of the expected hits enemies make on me.
    pub threat: f32,
    /// Penalty per ally within 2ρ2 of the candidate position.
    pub ally_contact: f32,
    /// Penalty for a move the arena would cut (obstacle or wall contact).
    pub blocked: f32,
    /// Weight per metre still to close to the nearest enemy (beyond 0.85 ρ1, along the path).
    pub closing: f32,
    /// Weight of being off the nearest enemy's heading (0 in front of it, 1 behind it).
    pub flank: f32,
    /// Weight of the expected hit taken next step when trapped as a chaser's nearest.
    pub trap: f32,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            threat: 2.2,
            ally_contact: 0.3,
            blocked: 5.0,
            closing: 0.3,
            flank: 0.15,
            trap: 1.0,
        }
    }
}

/// What one agent's fitness evaluations share in a step.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    params: &'a Params,
    planner: &'a Planner,
    me: Vec2,
    foes: &'a [EnemyModel],
    /// Next positions of allies decided before me (they may shield me).
    shields: &'a [Vec2],
    /// Positions of all my other agents (planned where decided).
    mates: &'a [Vec2],
    /// The nearest enemy's predicted position and the planner's next waypoint toward it.
    target: Vec2,
    target_heading: f32,
    waypoint: Vec2,
    /// Ids of the enemies the allies decided before me will shoot at (one entry per shot).
    shots: &'a [u32],
    /// Current positions of the allies still to decide (they may join a volley).
    undecided: &'a [Vec2],
    /// Whether a stand-off has lasted: lead volleys even against a moving target.
    impatient: bool,
}

impl<'a> Scene<'a> {
    /// The scene of an agent at `me` against the enemy models `foes` (non-empty), with the
    /// next positions of the allies decided before it (`shields`) and of all its other agents
    /// (`mates`).
    pub fn new(
        params: &'a Params,
        planner: &'a Planner,
        me: Vec2,
        foes: &'a [EnemyModel],
        shields: &'a [Vec2],
        mates: &'a [Vec2],
    ) -> Scene<'a> {
        let t = foes
            .iter()
            .min_by(|a, b| {
                a.next
                    .distance_squared(me)
                    .total_cmp(&b.next.distance_squared(me))
            })
            .copied();
        let (target, target_heading) = t.map_or((me, 0.0), |t| (t.next, t.heading));
        Scene {
            params,
            planner,
            me,
            foes,
            shields,
            mates,
            target,
            target_heading,
            waypoint: planner.next_waypoint(me, target),
            shots: &[],
            undecided: &[],
            impatient: false,
        }
    }

    /// The same scene knowing the team's fire this step: the enemies the allies decided before
    /// me will shoot at (`shots`, one id per shot) and the allies still to decide
    /// (`undecided`, current positions), and whether the stand-off has lasted (`impatient`).
    pub fn with_team_fire(
        mut self,
        shots: &'a [u32],
        undecided: &'a [Vec2],
        impatient: bool,
    ) -> Scene<'a> {
        self.shots = shots;
        self.undecided = undecided;
        self.impatient = impatient;
        self
    }

    /// Shots the team can put on `m` this step besides mine: the decided allies aiming at it
    /// and the undecided ones within a step of its range.
    fn team_shots(&self, m: &EnemyModel) -> i32 {
        let p = self.params;
        let reach = p.attack_radius - RANGE_MARGIN + p.max_speed * p.dt;
        let decided = self.shots.iter().filter(|&&x| x == m.id).count();
        (decided + self.joiners(m, reach)) as i32
    }

    fn joiners(&self, m: &EnemyModel, reach: f32) -> usize {
        self.undecided
            .iter()
            .filter(|a| a.distance_squared(m.next) <= reach * reach)
            .count()
    }
}

/// Fitness of moving at `speed` with `heading` this step, on the toolkit's one-step enemy
/// model (each enemy aims at our nearest and steps toward it; a standing one stays put):
///
/// - benefit: ε if an enemy's predicted position lies in my sector and sight;
/// - threat: ε for each enemy that would shoot me there (I am in its predicted sector and no
///   ally decided before me is nearer to it inside that sector);
/// - trap: for each active enemy that will turn onto me next step with no way out
///   ([`EnemyModel::traps`]), ε·(1 − ε)^k, k the team's shots on it this step (mine included):
///   the hit I take next step if it survives this one;
/// - volley: if I hit an enemy that stays put (or once impatient) and I am the one it shoots,
///   ε·(1 − (1 − ε)^j), j the allies still to decide that can join under my cover;
/// - collision risk: a cut move, allies within 2ρ2;
/// - guidance: the distance still to close to the nearest enemy (along the planner's path when
///   a wall is in the way), and how far off that enemy's heading I stand.
pub fn fitness(scene: &Scene<'_>, w: &Weights, speed: f32, heading: f32) -> f32 {
    let p = scene.params;
    let next = scene.me + unit(heading) * speed * p.dt;
    if speed > 0.0 && !scene.planner.move_ok(scene.me, next) {
        return -w.blocked;
    }
    let eps = p.hit_probability;
    // The enemy I shoot: the nearest one in my sector and sight (SPEC §4).
    let hit = scene
        .foes
        .iter()
        .filter(|f| f.hittable_from(next, heading, p, scene.planner))
        .min_by(|a, b| {
            a.next
                .distance_squared(next)
                .total_cmp(&b.next.distance_squared(next))
        });
    let benefit = if hit.is_some() { eps } else { 0.0 };
    let mut threat = 0.0;
    let mut trap = 0.0;
    for f in scene.foes {
        if f.threatens(next, scene.shields, p, scene.planner) {
            threat += eps;
        }
        // The shot of a chaser that will turn onto me next step with no way out, if it
        // survives this step's fire.
        if !scene.impatient && f.traps(next, scene.mates, p, scene.planner) {
            let k = scene.team_shots(f) + i32::from(hit.is_some_and(|h| h.id == f.id));
            trap += eps * (1.0 - eps).powi(k);
        }
    }
    // Leading a volley: against a target that stays put (or once a stand-off has lasted), the
    // one of us it shoots covers the allies behind it, who can all fire with it.
    let mut volley = 0.0;
    if let Some(h) = hit {
        let stuck = h.next.distance_squared(h.pos) < 1e-4;
        if (stuck || scene.impatient) && h.threatens(next, scene.shields, p, scene.planner) {
            let reach = p.attack_radius - RANGE_MARGIN + p.max_speed * p.dt;
            volley = eps * (1.0 - (1.0 - eps).powi(scene.joiners(h, reach) as i32));
        }
    }
    let contact = scene
        .mates
        .iter()
        .filter(|a| a.distance_squared(next) < (2.0 * p.body_radius).powi(2))
        .count() as f32;
    let off = reduce_angle(heading_of(next - scene.target, 0.0) - scene.target_heading).abs();
    let flank = (1.0 - off.cos()) * 0.5;
    benefit + volley
        - w.threat * threat
        - w.trap * trap
        - w.ally_contact * contact
        - w.closing * closing(scene, next)
        + w.flank * flank
}

/// Distance still to close: to the nearest enemy beyond 0.85 ρ1 when the way is straight, else
/// along the planner's path (its next waypoint plus the straight rest), so that a wall between
/// agent and enemy does not trap the search in a local optimum.
fn closing(scene: &Scene<'_>, next: Vec2) -> f32 {
    let keep = scene.params.attack_radius * 0.85;
    let wp = scene.waypoint;
    if wp.distance_squared(scene.target) < 1e-6 {
        (next.distance(scene.target) - keep).max(0.0)
    } else {
        (next.distance(wp) + wp.distance(scene.target) - keep).max(0.0)
    }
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

    #[test]
    fn hitting_from_behind_beats_a_frontal_duel() {
        let (params, planner) = (Params::default(), planner());
        let foes = [standing(10.0, 10.0, 0.0)];
        let w = Weights::default();
        // Behind it (it faces +x), standing, facing it: a free shot.
        let behind = Scene::new(&params, &planner, Vec2::new(9.3, 10.0), &foes, &[], &[]);
        let f_behind = fitness(&behind, &w, 0.0, 0.0);
        // In front of it, facing it: a trade.
        let front = Scene::new(&params, &planner, Vec2::new(10.7, 10.0), &foes, &[], &[]);
        let f_front = fitness(&front, &w, 0.0, std::f32::consts::PI);
        assert!(f_behind > f_front + 0.4, "{f_behind} vs {f_front}");
        assert!(f_behind > 0.4);
    }

    #[test]
    fn cut_moves_and_contacts_are_penalised() {
        let (params, planner) = (Params::default(), planner());
        let foes = [standing(20.0, 10.0, 0.0)];
        let w = Weights::default();
        // Next to the bottom wall, a step into it is cut.
        let s = Scene::new(&params, &planner, Vec2::new(5.0, 0.35), &foes, &[], &[]);
        assert_eq!(
            fitness(&s, &w, 2.0, -std::f32::consts::FRAC_PI_2),
            -w.blocked
        );
        let mates = [Vec2::new(5.2, 5.0)];
        let s = Scene::new(&params, &planner, Vec2::new(5.0, 5.0), &foes, &[], &mates);
        let into = fitness(&s, &w, 2.0, 0.0);
        let s2 = Scene::new(&params, &planner, Vec2::new(5.0, 5.0), &foes, &[], &[]);
        assert!((fitness(&s2, &w, 2.0, 0.0) - into - w.ally_contact).abs() < 1e-5);
    }

    #[test]
    fn being_trapped_costs_less_when_the_team_fires_on_it() {
        let (params, planner) = (Params::default(), planner());
        // A chaser stepping toward me; standing 0.8 m from it off its heading I hit it now,
        // and next step it turns onto me with no way out.
        let foes = [EnemyModel {
            id: 4,
            pos: Vec2::new(10.0, 9.8),
            next: Vec2::new(10.0, 10.0),
            heading: std::f32::consts::FRAC_PI_2,
            active: true,
        }];
        let w = Weights::default();
        let me = Vec2::new(9.2, 10.0);
        let alone = Scene::new(&params, &planner, me, &foes, &[], &[]);
        let shots = [4, 4];
        let backed =
            Scene::new(&params, &planner, me, &foes, &[], &[]).with_team_fire(&shots, &[], false);
        let (fa, fb) = (
            fitness(&alone, &w, 0.0, 0.0),
            fitness(&backed, &w, 0.0, 0.0),
        );
        // Alone: ε·(1 − ε) = 0.25 for the trap; with two more shots on it: 0.0625.
        assert!(
            (fb - fa - w.trap * (0.25 - 0.0625)).abs() < 1e-4,
            "{fa} {fb}"
        );
    }

    #[test]
    fn a_nearer_decided_ally_in_its_sector_shields_me() {
        let (params, planner) = (Params::default(), planner());
        let foes = [standing(10.0, 10.0, 0.0)];
        let w = Weights::default();
        let me = Vec2::new(10.9, 10.1);
        let alone = Scene::new(&params, &planner, me, &foes, &[], &[]);
        let shield = [Vec2::new(10.6, 10.0)];
        // (The shield is left out of `mates` so that its contact penalty does not blur the test.)
        let shielded = Scene::new(&params, &planner, me, &foes, &shield, &[]);
        let h = std::f32::consts::PI;
        assert!(fitness(&shielded, &w, 0.0, h) > fitness(&alone, &w, 0.0, h) + 0.4);
    }
}
