//! The trajectory prediction model of the paper (§III-C, eq. 14–19, SPEC §8).
//!
//! A team-level planner keeps the history of every enemy it has learned about ([`Tracker`]),
//! rolls each one out over T_p steps with the second-order model of eq. 14, corrects every
//! predicted point with the potential field of eq. 15 around the obstacles' covering circles,
//! clusters all predicted points with Ward linkage cut by silhouette score ([`crate::cluster`]),
//! and takes the cluster centres (eq. 16) as the most likely enemy locations: the search subgoal
//! is the nearest centre (eq. 17), the escape subgoal the nearest of random free candidates
//! farther than d4 from every centre (eq. 18–19).

use glam::Vec2;
use plugins_sdk::{Circle, EnemyInfo, IntelMode, MapInfo, Params, Rect, TeamView};

use crate::cluster::{Clustering, ward_silhouette};
use crate::geometry::{in_window, line_of_sight, to_glam};
use crate::planner::Planner;

/// What the team knows of one enemy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Track {
    /// Enemy id.
    pub id: u32,
    /// Last known position.
    pub pos: Vec2,
    /// Last known velocity.
    pub vel: Vec2,
    /// The velocity known before that (for the acceleration of eq. 14); equal to `vel` when
    /// there is no earlier observation.
    pub prev_vel: Vec2,
    /// Last known heading.
    pub heading: f32,
    /// Step of the last observation.
    pub seen: u32,
    /// Whether it has ever been seen to turn or move (an enemy that never does, such as a
    /// standing one, keeps its attack sector where it is).
    pub active: bool,
}

/// The history of the enemies, updated from each step's team view.
#[derive(Clone, Debug, Default)]
pub struct Tracker {
    tracks: Vec<Track>,
}

impl Tracker {
    /// An empty tracker.
    pub fn new() -> Tracker {
        Tracker::default()
    }

    /// The current tracks, in id order.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The track of enemy `id`, if any.
    pub fn get(&self, id: u32) -> Option<&Track> {
        self.tracks
            .binary_search_by_key(&id, |t| t.id)
            .ok()
            .map(|k| &self.tracks[k])
    }

    /// Folds in what the team learns this step: team intel first, then each agent's own
    /// perception. In `global` intel mode an enemy absent from the intel is dead and dropped; in
    /// `local` mode a track is dropped when an ally's window holds its last position in line of
    /// sight but the enemy is not seen there, and the oldest tracks go when more are kept than
    /// enemies live.
    pub fn update(&mut self, view: &TeamView, params: &Params, rects: &[Rect]) {
        let step = view.step;
        let observe = |e: &EnemyInfo, tracks: &mut Vec<Track>| {
            let pos = to_glam(e.pos);
            let vel = to_glam(e.vel);
            if !pos.is_finite() || !vel.is_finite() {
                return;
            }
            match tracks.binary_search_by_key(&e.id, |t| t.id) {
                Ok(k) => {
                    let t = &mut tracks[k];
                    if t.seen == step {
                        return;
                    }
                    t.prev_vel = if t.seen + 1 == step { t.vel } else { vel };
                    t.active |= (e.heading - t.heading).abs() > 1e-4
                        || pos.distance_squared(t.pos) > 1e-6
                        || vel.length_squared() > 1e-6;
                    t.vel = vel;
                    t.pos = pos;
                    t.heading = e.heading;
                    t.seen = step;
                }
                Err(k) => tracks.insert(
                    k,
                    Track {
                        id: e.id,
                        pos,
                        vel,
                        prev_vel: vel,
                        heading: e.heading,
                        seen: step,
                        active: vel.length_squared() > 1e-6,
                    },
                ),
            }
        };
        for e in view.intel.iter() {
            observe(e, &mut self.tracks);
        }
        for a in view.agents.iter() {
            for e in a.enemies.iter() {
                observe(e, &mut self.tracks);
            }
        }
        match params.intel {
            IntelMode::Global => self.tracks.retain(|t| t.seen == step),
            IntelMode::Local => {
                self.tracks.retain(|t| {
                    t.seen == step
                        || !view.agents.iter().any(|a| {
                            let me = to_glam(a.me.pos);
                            in_window(me, t.pos, params) && line_of_sight(me, t.pos, rects)
                        })
                });
                let alive = view.enemies_alive as usize;
                while self.tracks.len() > alive {
                    let oldest = self
                        .tracks
                        .iter()
                        .enumerate()
                        .min_by_key(|(_, t)| t.seen)
                        .map(|(k, _)| k)
                        .expect("non-empty");
                    self.tracks.remove(oldest);
                }
            }
        }
    }
}

/// Eq. 15: the potential-field correction of a predicted point against the covering circles it
/// collides with (‖p − c‖ < ρ2 + ρ3), each pushing it out by δt·d3 along the line from the circle.
pub fn correct(p: Vec2, circles: &[Circle], body: f32, dt: f32) -> Vec2 {
    let mut push = Vec2::ZERO;
    for c in circles {
        let centre = to_glam(c.center);
        let reach = body + c.radius;
        let d = p - centre;
        let dist2 = d.length_squared();
        if dist2 < reach * reach && dist2 > 1e-12 {
            let dist = dist2.sqrt();
            push += d / dist * (reach - dist);
        }
    }
    p + push * dt
}

/// Eq. 14–15: the T_p predicted positions of one enemy, from its last known position, velocity
/// and acceleration (v − v_prev)/δt held constant; speeds are capped at `max_speed` and points
/// kept inside the field.
pub fn rollout(track: &Track, steps: u32, params: &Params, map: &MapInfo, out: &mut Vec<Vec2>) {
    let dt = params.dt;
    let acc = (track.vel - track.prev_vel) / dt;
    let (mut p, mut v) = (track.pos, track.vel);
    let lo = Vec2::splat(params.body_radius);
    let hi = Vec2::new(map.width, map.height) - lo;
    for _ in 0..steps {
        p += dt * v + 0.5 * dt * dt * acc;
        v = (v + dt * acc).clamp_length_max(params.max_speed);
        p = correct(p, &map.circles, params.body_radius, dt).clamp(lo, hi);
        out.push(p);
    }
}

/// The team's prediction of where the enemies are likely to be.
#[derive(Clone, Debug, Default)]
pub struct Prediction {
    /// All predicted points (T_p per tracked enemy).
    pub points: Vec<Vec2>,
    /// Their clustering; `centres` are the most likely enemy locations (eq. 16).
    pub clustering: Option<Clustering>,
}

impl Prediction {
    /// Predicts from `tracks` (eq. 14–16): at most `max(2, tracks)` clusters, at most 12.
    pub fn compute(tracks: &[Track], params: &Params, map: &MapInfo) -> Prediction {
        let mut points = Vec::with_capacity(tracks.len() * params.prediction_steps as usize);
        for t in tracks {
            rollout(t, params.prediction_steps.max(1), params, map, &mut points);
        }
        let clustering =
            (!points.is_empty()).then(|| ward_silhouette(&points, tracks.len().clamp(2, 12)));
        Prediction { points, clustering }
    }

    /// The cluster centres (empty without tracks).
    pub fn centres(&self) -> &[Vec2] {
        self.clustering.as_ref().map_or(&[], |c| &c.centres)
    }

    /// Eq. 17: the centre nearest to `pos`.
    pub fn nearest_centre(&self, pos: Vec2) -> Option<Vec2> {
        nearest(self.centres(), pos)
    }
}

/// The point of `points` nearest to `pos`.
pub fn nearest(points: &[Vec2], pos: Vec2) -> Option<Vec2> {
    points
        .iter()
        .copied()
        .min_by(|a, b| a.distance_squared(pos).total_cmp(&b.distance_squared(pos)))
}

/// Eq. 18: up to `count` random free points (planner clearance) farther than `d4` from every
/// centre, drawn with `uniform` (values in [0, 1)) from the whole field; gives up after
/// `50 × count` draws so it always ends.
pub fn escape_candidates(
    centres: &[Vec2],
    d4: f32,
    count: u32,
    planner: &Planner,
    map: &MapInfo,
    uniform: &mut dyn FnMut() -> f32,
) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(count as usize);
    for _ in 0..(50 * count.max(1)) {
        if out.len() >= count as usize {
            break;
        }
        let p = Vec2::new(uniform() * map.width, uniform() * map.height);
        if planner.is_free(p) && centres.iter().all(|c| c.distance(p) > d4) {
            out.push(p);
        }
    }
    out
}

/// Whether a prediction made at step `at` from `count` tracks (`predicted_at`, `None` before the
/// first) is due for a refresh at `step` with `tracks` tracks: never made, the number of tracks
/// changed, or `period` steps (at least one) have passed.
pub fn prediction_stale(
    predicted_at: Option<(u32, usize)>,
    tracks: usize,
    step: u32,
    period: u32,
) -> bool {
    match predicted_at {
        None => true,
        Some((at, count)) => count != tracks || step >= at + period.max(1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{AgentState, AgentView, RVec, Rect, Vec2f};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn empty_map() -> MapInfo {
        MapInfo {
            width: 30.0,
            height: 20.0,
            rects: RVec::new(),
            circles: RVec::new(),
        }
    }

    fn track(pos: Vec2, vel: Vec2, prev: Vec2) -> Track {
        Track {
            id: 0,
            pos,
            vel,
            prev_vel: prev,
            heading: 0.0,
            seen: 0,
            active: true,
        }
    }

    #[test]
    fn rollout_is_the_second_order_model() {
        let params = Params::default();
        let t = track(
            Vec2::new(5.0, 5.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.5, 0.0),
        );
        let mut out = Vec::new();
        rollout(&t, 3, &params, &empty_map(), &mut out);
        // a = (1 − 0.5)/0.1 = 5 m/s²: p1 = 5 + 0.1·1 + 0.5·0.01·5 = 5.125; v1 = 1.5;
        // p2 = 5.125 + 0.15 + 0.025 = 5.3; v2 = 2.0 (the cap); p3 = 5.3 + 0.2 + 0.025 = 5.525.
        let xs: Vec<f32> = out.iter().map(|p| p.x).collect();
        for (x, want) in xs.iter().zip([5.125, 5.3, 5.525]) {
            assert!((x - want).abs() < 1e-4, "{xs:?}");
        }
        assert!(out.iter().all(|p| (p.y - 5.0).abs() < 1e-6));
    }

    #[test]
    fn correction_pushes_out_of_covering_circles_only_when_colliding() {
        let circles = [Circle {
            center: Vec2f::new(10.0, 10.0),
            radius: 0.3,
            rect: 0,
        }];
        let p = Vec2::new(10.4, 10.0);
        // d3 = 0.6 − 0.4 = 0.2, pushed by δt·d3 = 0.02 along +x.
        let q = correct(p, &circles, 0.3, 0.1);
        assert!((q - Vec2::new(10.42, 10.0)).length() < 1e-5, "{q}");
        let far = Vec2::new(11.0, 10.0);
        assert_eq!(correct(far, &circles, 0.3, 0.1), far);
    }

    #[test]
    fn prediction_centres_follow_the_enemies() {
        let params = Params::default();
        let tracks = [
            track(
                Vec2::new(25.0, 5.0),
                Vec2::new(-2.0, 0.0),
                Vec2::new(-2.0, 0.0),
            ),
            Track {
                id: 1,
                ..track(Vec2::new(25.0, 15.0), Vec2::ZERO, Vec2::ZERO)
            },
        ];
        let pr = Prediction::compute(&tracks, &params, &empty_map());
        assert_eq!(pr.points.len(), 20);
        assert_eq!(pr.centres().len(), 2, "{:?}", pr.centres());
        // The moving enemy's predicted points run from 24.8 to 23.0: centre 23.9.
        let c = pr.nearest_centre(Vec2::new(20.0, 5.0)).expect("centre");
        assert!((c - Vec2::new(23.9, 5.0)).length() < 1e-3, "{c}");
        let c = pr.nearest_centre(Vec2::new(25.0, 19.0)).expect("centre");
        assert!((c - Vec2::new(25.0, 15.0)).length() < 1e-4, "{c}");
    }

    #[test]
    fn escape_candidates_are_free_and_far_from_every_centre() {
        let params = Params::default();
        let mut map = empty_map();
        map.rects = vec![Rect {
            min: Vec2f::new(10.0, 5.0),
            max: Vec2f::new(20.0, 15.0),
        }]
        .into();
        let planner = Planner::new(&map, &params);
        let centres = [Vec2::new(5.0, 5.0), Vec2::new(25.0, 15.0)];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut u = || rng.random::<f32>();
        let cs = escape_candidates(&centres, 3.0, 10, &planner, &map, &mut u);
        assert_eq!(cs.len(), 10);
        for c in &cs {
            assert!(planner.is_free(*c));
            assert!(centres.iter().all(|x| x.distance(*c) > 3.0));
        }
        // Same seed, same candidates.
        let mut rng2 = ChaCha8Rng::seed_from_u64(3);
        let mut u2 = || rng2.random::<f32>();
        assert_eq!(
            cs,
            escape_candidates(&centres, 3.0, 10, &planner, &map, &mut u2)
        );
    }

    fn view(step: u32, intel: &[(u32, Vec2)], agent: Vec2) -> TeamView {
        TeamView {
            step,
            agents: vec![AgentView {
                me: AgentState {
                    id: 0,
                    pos: Vec2f::new(agent.x, agent.y),
                    vel: Vec2f::ZERO,
                    heading: 0.0,
                },
                task: Default::default(),
                subgoal: Vec2f::ZERO,
                allies: RVec::new(),
                enemies: RVec::new(),
            }]
            .into(),
            intel: intel
                .iter()
                .map(|&(id, p)| EnemyInfo {
                    id,
                    pos: Vec2f::new(p.x, p.y),
                    vel: Vec2f::new(1.0, 0.0),
                    heading: 0.0,
                })
                .collect::<Vec<_>>()
                .into(),
            enemies_alive: intel.len() as u32,
        }
    }

    #[test]
    fn tracker_keeps_history_and_drops_the_dead() {
        let params = Params::default();
        let mut tr = Tracker::new();
        tr.update(
            &view(
                0,
                &[(0, Vec2::new(20.0, 5.0)), (2, Vec2::new(22.0, 5.0))],
                Vec2::ZERO,
            ),
            &params,
            &[],
        );
        assert_eq!(tr.tracks().len(), 2);
        tr.update(
            &view(1, &[(2, Vec2::new(22.1, 5.0))], Vec2::ZERO),
            &params,
            &[],
        );
        assert_eq!(tr.tracks().len(), 1);
        assert_eq!(tr.tracks()[0].id, 2);
        assert_eq!(tr.tracks()[0].seen, 1);
        // Local intel: a track out of every window survives a step unseen; one inside is dropped.
        let mut local = params;
        local.intel = IntelMode::Local;
        let mut tr = Tracker::new();
        tr.update(
            &view(0, &[(0, Vec2::new(20.0, 5.0))], Vec2::ZERO),
            &local,
            &[],
        );
        let mut v = view(1, &[], Vec2::ZERO);
        v.enemies_alive = 1;
        tr.update(&v, &local, &[]);
        assert_eq!(tr.tracks().len(), 1);
        let mut v = view(2, &[], Vec2::new(19.0, 5.0));
        v.enemies_alive = 1;
        tr.update(&v, &local, &[]);
        assert!(tr.tracks().is_empty());
    }

    #[test]
    fn a_prediction_is_stale_when_new_when_tracks_change_or_after_its_period() {
        assert!(prediction_stale(None, 0, 0, 5));
        assert!(!prediction_stale(Some((10, 2)), 2, 14, 5));
        assert!(prediction_stale(Some((10, 2)), 2, 15, 5));
        assert!(prediction_stale(Some((10, 2)), 3, 11, 5));
        assert!(prediction_stale(Some((10, 2)), 2, 11, 0));
    }
}
