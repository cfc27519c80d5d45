//! The fitness of one candidate move: benefit − threat − collision risk (+ positional guidance).

use glam::Vec2;
use plugins_sdk::{EnemyInfo, Params};
use toolkit::{
    geometry::{advantage, in_sector, line_of_sight, to_glam, unit},
    planner::Planner,
};

/// Weights of the fitness terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Weight of the expected hits enemies make on me (benefit has weight 1).
    pub threat: f32,
    /// Penalty per ally within 2ρ2 of the candidate position.
    pub ally_contact: f32,
    /// Penalty for a move the arena would cut (obstacle or wall contact).
    pub blocked: f32,
    /// Weight of the angular-advantage term (mine − its, over enemies within reach).
    pub advantage: f32,
    /// Weight per metre of distance to the nearest enemy beyond the attack radius.
    pub closing: f32,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            threat: 1.0,
            ally_contact: 0.3,
            blocked: 5.0,
            advantage: 0.08,
            closing: 0.5,
        }
    }
}

/// An enemy as the fitness sees it: where it will be after its move, its heading, whether it
/// is likely to aim at me (I am the nearest of my team to it).
#[derive(Clone, Copy, Debug)]
struct Foe {
    next: Vec2,
    heading: f32,
    /// Distance from it to the nearest of my allies (other than me).
    nearest_ally: f32,
    /// Whether it has been seen to move or turn (a standing enemy keeps its sector fixed).
    active: bool,
}

/// What one agent's fitness evaluations share in a step.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    params: &'a Params,
    planner: &'a Planner,
    me: Vec2,
    foes: Vec<Foe>,
    allies: Vec<Vec2>,
    /// The planner's next waypoint toward the nearest enemy (the enemy itself when in sight).
    waypoint: Vec2,
}

impl<'a> Scene<'a> {
    /// The scene of an agent at `me` with `enemies` in reach, `allies` in communication range,
    /// and the positions of the whole `team` (to judge whom an enemy will aim at).
    pub fn new(
        params: &'a Params,
        planner: &'a Planner,
        me: Vec2,
        enemies: &[EnemyInfo],
        active: &[bool],
        allies: &[Vec2],
        team: &[Vec2],
    ) -> Scene<'a> {
        let foes: Vec<Foe> = enemies
            .iter()
            .zip(active)
            .map(|(e, &active)| {
                let p = to_glam(e.pos);
                let nearest_ally = team
                    .iter()
                    .filter(|t| t.distance_squared(me) > 1e-8)
                    .map(|t| t.distance(p))
                    .fold(f32::INFINITY, f32::min);
                Foe {
                    next: p + to_glam(e.vel) * params.dt,
                    heading: e.heading,
                    nearest_ally,
                    active,
                }
            })
            .collect();
        let nearest = foes
            .iter()
            .map(|f: &Foe| f.next)
            .min_by(|a, b| a.distance_squared(me).total_cmp(&b.distance_squared(me)))
            .unwrap_or(me);
        Scene {
            params,
            planner,
            me,
            foes,
            allies: allies.to_vec(),
            waypoint: planner.next_waypoint(me, nearest),
        }
    }
}

/// Fitness of moving at `speed` with `heading` this step.
///
/// - benefit: ε if an enemy (at its predicted next position) lies in my sector and sight;
/// - threat: for each enemy in range and sight of the new position, ε × the chance it shoots
///   me: for an enemy never seen to move or turn, 1 inside its current sector and 0 outside;
///   for an active one, 1 when I would be the nearest of my team to it (it can turn onto me in
///   one step), 0.3 when someone else is nearer but I am in its current sector, 0.05 otherwise;
/// - collision risk: a cut move, allies within 2ρ2;
/// - guidance: advantage cos θ (mine minus its, its counted only when it would aim at me)
///   toward enemies within reach, and distance to the nearest one beyond attack range.
pub fn fitness(scene: &Scene<'_>, w: &Weights, speed: f32, heading: f32) -> f32 {
    let p = scene.params;
    let next = scene.me + unit(heading) * speed * p.dt;
    if !scene.planner.move_ok(scene.me, next) && speed > 0.0 {
        return -w.blocked;
    }
    let rects = scene.planner.rects();
    let half = 0.5 * p.attack_angle;
    let eps = p.hit_probability;
    let mut benefit: f32 = 0.0;
    let mut threat = 0.0;
    let mut guide = 0.0;
    let mut nearest = f32::INFINITY;
    for f in &scene.foes {
        let d = next.distance(f.next);
        nearest = nearest.min(d);
        let sight = d <= p.attack_radius && line_of_sight(next, f.next, rects);
        if sight && in_sector(next, heading, f.next, p.attack_radius, half) {
            benefit = eps;
        }
        let aims_at_me = d <= f.nearest_ally;
        let in_its_sector = in_sector(f.next, f.heading, next, p.attack_radius, half);
        if sight {
            let chance = match (f.active, aims_at_me, in_its_sector) {
                (false, _, true) => 1.0,
                (false, _, false) => 0.0,
                (true, true, _) => 1.0,
                (true, false, true) => 0.3,
                (true, false, false) => 0.05,
            };
            threat += eps * chance;
        }
        let theirs = if aims_at_me || !f.active {
            advantage(f.next, f.heading, next)
        } else {
            -1.0
        };
        guide += (advantage(next, heading, f.next) - theirs) / (1.0 + d);
    }
    let mut contact = 0.0;
    for a in &scene.allies {
        if a.distance_squared(next) < (2.0 * p.body_radius).powi(2) {
            contact += 1.0;
        }
    }
    benefit - w.threat * threat - w.ally_contact * contact + w.advantage * guide
        - w.closing * closing(scene, next, nearest)
}

/// Distance still to close: to the nearest enemy beyond 0.85 ρ1 when the way is straight, else
/// along the planner's path (its next waypoint plus the straight rest), so that a wall between
/// agent and enemy does not trap the search in a local optimum.
fn closing(scene: &Scene<'_>, next: Vec2, nearest: f32) -> f32 {
    let keep = scene.params.attack_radius * 0.85;
    let wp = scene.waypoint;
    let target = scene
        .foes
        .iter()
        .map(|f| f.next)
        .min_by(|a, b| a.distance_squared(scene.me).total_cmp(&b.distance_squared(scene.me)))
        .unwrap_or(wp);
    if wp.distance_squared(target) < 1e-6 {
        (nearest - keep).max(0.0)
    } else {
        next.distance(wp) + wp.distance(target) - keep
    }
}

