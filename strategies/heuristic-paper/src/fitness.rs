//! The paper's fitness of one candidate move: expected hits made − expected hits taken −
//! collision risk, all at unit weight.

use glam::Vec2;
use plugins_sdk::{FireOrder, Params, Side};
use toolkit::{geometry::unit, planner::Planner, threat::EnemyModel};

/// The three terms of a candidate's fitness (each at weight 1 in [`Terms::total`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    /// Expected hits I make from the candidate: ε if some enemy's predicted position is in my
    /// sector and sight (one shot per step, SPEC §4), else 0.
    pub hits_made: f32,
    /// Expected hits the enemies make on me there: ε for every enemy whose predicted sector and
    /// sight contain the candidate position.
    pub hits_taken: f32,
    /// Collision risk: 1 if the move would be a collision event of SPEC §2 (the move is cut by
    /// a wall or an obstacle, or it ends within 2ρ2 of another agent or within ρ2 + ρ3 of a
    /// covering circle), else 0.
    pub collision: f32,
}

impl Terms {
    /// The fitness: `hits_made − hits_taken − collision`.
    pub fn total(&self) -> f32 {
        self.hits_made - self.hits_taken - self.collision
    }
}

/// Whose shots resolve first this step (`fire_order`, SPEC §4 and the authors' rule).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Order {
    /// All shots at once (SPEC): the expected hits are ε per shot either way.
    #[default]
    Together,
    /// My side's shots resolve first: an enemy I hit first fires only if it survives.
    MeFirst,
    /// The enemy's shots resolve first: I fire only if I survive the enemies covering me.
    ThemFirst,
}

impl Order {
    /// The order for `side` under `params.fire_order`.
    pub fn of(params: &Params, side: Side) -> Order {
        match (params.fire_order, side) {
            (FireOrder::Simultaneous, _) => Order::Together,
            (FireOrder::BlueFirst, Side::Blue) => Order::MeFirst,
            (FireOrder::BlueFirst, Side::Red) => Order::ThemFirst,
        }
    }
}

/// What one agent's fitness evaluations share in a step.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    params: &'a Params,
    /// Whose shots resolve first.
    order: Order,
    planner: &'a Planner,
    me: Vec2,
    foes: &'a [EnemyModel],
    /// Other agents a candidate may touch: allies (current positions) and enemies (predicted).
    bodies: Vec<Vec2>,
    /// Centres of the covering circles near enough to matter this step.
    circles: Vec<Vec2>,
}

impl<'a> Scene<'a> {
    /// The scene of an agent at `me` against the enemy models `foes`, with its allies at
    /// `allies` and the map's covering circles centred at `circles` (only those within reach of
    /// one step are kept), shots resolving in `order`.
    pub fn new(
        params: &'a Params,
        order: Order,
        planner: &'a Planner,
        me: Vec2,
        foes: &'a [EnemyModel],
        allies: &[Vec2],
        circles: &[Vec2],
    ) -> Scene<'a> {
        let near = params.body_radius + params.cover_radius + params.max_speed * params.dt;
        Scene {
            params,
            order,
            planner,
            me,
            foes,
            bodies: allies
                .iter()
                .copied()
                .chain(foes.iter().map(|f| f.next))
                .collect(),
            circles: circles
                .iter()
                .copied()
                .filter(|c| c.distance_squared(me) <= near * near)
                .collect(),
        }
    }

    /// Where a move at `speed` with `heading` ends after one step.
    pub fn next(&self, speed: f32, heading: f32) -> Vec2 {
        self.me + unit(heading) * speed * self.params.dt
    }
}

/// The three terms of moving at `speed` with `heading` this step, on the toolkit's one-step
/// enemy model (each active enemy aims at our nearest and steps toward it; a standing one stays
/// put).
pub fn terms(scene: &Scene<'_>, speed: f32, heading: f32) -> Terms {
    let p = scene.params;
    let next = scene.next(speed, heading);
    let eps = p.hit_probability;
    // My one shot goes to the first enemy in my sector and sight.
    let target = scene
        .foes
        .iter()
        .position(|f| f.hittable_from(next, heading, p, scene.planner));
    let hit = target.is_some();
    let exposed = scene
        .foes
        .iter()
        .filter(|f| f.covers(next, p, scene.planner))
        .count() as f32;
    // The expected hits under the fire order in force: with simultaneous fire every shot is
    // fired; when my side fires first, the enemy I shoot at fires back only if it survives
    // (1 − ε); when the enemy fires first, I fire only if none of those covering me hit me.
    let (made, taken) = match scene.order {
        Order::Together => (f32::from(u8::from(hit)), exposed),
        Order::MeFirst => {
            let shot_back = target.is_some_and(|t| scene.foes[t].covers(next, p, scene.planner));
            (
                f32::from(u8::from(hit)),
                exposed - if shot_back { eps } else { 0.0 },
            )
        }
        Order::ThemFirst => (
            f32::from(u8::from(hit)) * (1.0 - eps).powf(exposed),
            exposed,
        ),
    };
    let cut = speed > 0.0 && !scene.planner.move_ok(scene.me, next);
    let touch = (2.0 * p.body_radius).powi(2);
    let graze = (p.body_radius + p.cover_radius).powi(2);
    let collides = cut
        || scene
            .bodies
            .iter()
            .any(|b| b.distance_squared(next) < touch)
        || scene
            .circles
            .iter()
            .any(|c| c.distance_squared(next) < graze);
    Terms {
        hits_made: eps * made,
        hits_taken: eps * taken,
        collision: if collides { 1.0 } else { 0.0 },
    }
}

/// The fitness of a candidate: [`terms`] summed at unit weights.
pub fn fitness(scene: &Scene<'_>, speed: f32, heading: f32) -> f32 {
    terms(scene, speed, heading).total()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{MapInfo, RVec, Rect, Vec2f};
    use std::f32::consts::PI;

    fn planner(rects: &[Rect]) -> Planner {
        let map = MapInfo {
            width: 30.0,
            height: 20.0,
            rects: rects.to_vec().into(),
            circles: RVec::new(),
        };
        Planner::new(&map, &Params::default())
    }

    fn standing(id: u32, x: f32, y: f32, heading: f32) -> EnemyModel {
        EnemyModel {
            id,
            pos: Vec2::new(x, y),
            next: Vec2::new(x, y),
            heading,
            active: false,
        }
    }

    /// A hand-made scene where each term can be switched on alone: the fitness is exactly
    /// hits made − hits taken − collision risk, at unit weights, with ε = 0.5.
    #[test]
    fn fitness_is_the_three_terms_at_unit_weights() {
        let params = Params::default();
        let planner = planner(&[]);
        // Enemy A at (10, 10) facing +x; enemy B at (10, 11.6) facing down (−y).
        let foes = [
            standing(1, 10.0, 10.0, 0.0),
            standing(2, 10.0, 11.6, -PI / 2.0),
        ];
        let me = Vec2::new(9.3, 10.0);
        let s = Scene::new(&params, Order::Together, &planner, me, &foes, &[], &[]);
        // Standing behind A, facing it: one free shot, nobody covers me.
        let t = terms(&s, 0.0, 0.0);
        assert_eq!(
            t,
            Terms {
                hits_made: 0.5,
                hits_taken: 0.0,
                collision: 0.0
            }
        );
        assert_eq!(fitness(&s, 0.0, 0.0), 0.5);
        // Facing away: no shot, fitness 0.
        assert_eq!(fitness(&s, 0.0, PI), 0.0);
        // In front of A (it faces +x), facing it: a trade, 0.5 − 0.5.
        let front = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(10.7, 10.0),
            &foes,
            &[],
            &[],
        );
        let t = terms(&front, 0.0, PI);
        assert_eq!((t.hits_made, t.hits_taken, t.collision), (0.5, 0.5, 0.0));
        assert_eq!(fitness(&front, 0.0, PI), 0.0);
        // At (10, 10.8): 90° off A's heading (outside its sector), 0.8 m straight below B
        // (inside its sector): one exposure; facing −x I hit nobody.
        // Under the authors' blue-first rule the same face-off is worth more to blue (its
        // target shoots back only if it survives) and less to red (it shoots only if it
        // survives).
        let first = Scene::new(
            &params,
            Order::MeFirst,
            &planner,
            Vec2::new(10.7, 10.0),
            &foes,
            &[],
            &[],
        );
        let t = terms(&first, 0.0, PI);
        assert_eq!((t.hits_made, t.hits_taken), (0.5, 0.25));
        let second = Scene::new(
            &params,
            Order::ThemFirst,
            &planner,
            Vec2::new(10.7, 10.0),
            &foes,
            &[],
            &[],
        );
        let t = terms(&second, 0.0, PI);
        assert_eq!((t.hits_made, t.hits_taken), (0.25, 0.5));
        let mut bf = params;
        bf.fire_order = FireOrder::BlueFirst;
        assert_eq!(Order::of(&bf, Side::Blue), Order::MeFirst);
        assert_eq!(Order::of(&bf, Side::Red), Order::ThemFirst);
        assert_eq!(Order::of(&params, Side::Red), Order::Together);
        let below_b = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(10.0, 10.8),
            &foes,
            &[],
            &[],
        );
        let t = terms(&below_b, 0.0, PI);
        assert_eq!((t.hits_made, t.hits_taken, t.collision), (0.0, 0.5, 0.0));
        assert_eq!(fitness(&below_b, 0.0, PI), -0.5);
        // Facing B from there: a hit on B, a hit taken from B.
        assert_eq!(fitness(&below_b, 0.0, PI / 2.0), 0.0);
        // A second enemy on A's spot, facing the same way, doubles the exposure (not the shot:
        // one shot per step).
        let twins = [standing(1, 10.0, 10.0, 0.0), standing(3, 10.0, 10.0, 0.0)];
        let s2 = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(10.7, 10.0),
            &twins,
            &[],
            &[],
        );
        let t = terms(&s2, 0.0, PI);
        assert_eq!((t.hits_made, t.hits_taken), (0.5, 1.0));
        assert_eq!(fitness(&s2, 0.0, PI), -0.5);
        // An ally 0.4 m ahead of my shooting spot: a collision event, −1 on top of the shot.
        let ally = [Vec2::new(9.3, 10.4)];
        let crowded = Scene::new(&params, Order::Together, &planner, me, &foes, &ally, &[]);
        let t = terms(&crowded, 0.0, 0.0);
        assert_eq!((t.hits_made, t.hits_taken, t.collision), (0.5, 0.0, 1.0));
        assert_eq!(fitness(&crowded, 0.0, 0.0), -0.5);
        // Collision counts once however many bodies are touched (a collision event is 0 or 1).
        let two = [Vec2::new(9.3, 10.4), Vec2::new(9.3, 9.6)];
        let s3 = Scene::new(&params, Order::Together, &planner, me, &foes, &two, &[]);
        assert_eq!(terms(&s3, 0.0, 0.0).collision, 1.0);
        // No guidance term: far from every enemy, every move scores the same.
        let far = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(3.0, 3.0),
            &foes,
            &[],
            &[],
        );
        for (sp, h) in [(0.0, 0.0), (2.0, 0.3), (1.0, -2.0), (2.0, PI)] {
            assert_eq!(fitness(&far, sp, h), 0.0);
        }
    }

    #[test]
    fn walls_obstacles_and_covering_circles_are_collision_risk() {
        let params = Params::default();
        let rect = Rect {
            min: Vec2f::new(12.0, 12.0),
            max: Vec2f::new(13.0, 13.0),
        };
        let planner = planner(&[rect]);
        let foes = [standing(1, 25.0, 5.0, 0.0)];
        // A step into the bottom wall is cut.
        let s = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(5.0, 0.35),
            &foes,
            &[],
            &[],
        );
        assert_eq!(fitness(&s, 2.0, -PI / 2.0), -1.0);
        assert_eq!(fitness(&s, 2.0, PI / 2.0), 0.0);
        // Within ρ2 + ρ3 of a covering circle, without touching the rectangle.
        let circles = [Vec2::new(12.25, 12.25)];
        let s = Scene::new(
            &params,
            Order::Together,
            &planner,
            Vec2::new(11.68, 12.25),
            &foes,
            &[],
            &circles,
        );
        assert_eq!(terms(&s, 0.0, 0.0).collision, 1.0);
        assert_eq!(terms(&s, 2.0, PI).collision, 0.0);
    }
}
