//! Obstacle-aware path planning on the static map.
//!
//! The arena cuts a move at the first contact with an obstacle or wall and does not slide
//! (docs/rules.md), so a potential field that pushes an agent into a rectangle stalls it there.
//! The planner instead keeps the agent's centre out of every rectangle grown by the body radius
//! plus a margin: a straight line to the goal when that is clear, otherwise the shortest path on a
//! visibility graph whose nodes are the corners of the grown rectangles (precomputed once per
//! match). [`Planner::avoid`] then bends the step away from nearby allies without ever choosing a
//! step that would touch an obstacle.

use glam::Vec2;
use plugins_sdk::{MapInfo, Params, Rect};

use crate::geometry::{heading_of, inflate, rect_contains, segment_touches, to_sdk, unit};

/// Extra clearance beyond the body radius kept from obstacles while planning, m: with it the
/// centre stays farther than ρ2 + ρ3 from every covering circle (no collision event).
pub const DEFAULT_MARGIN: f32 = 0.16;

/// How far corner nodes sit outside the grown rectangles, m, so that a path along an edge is
/// clear of it.
const NODE_OFFSET: f32 = 0.02;

/// Margin of the fallback planner for narrow gaps, m.
const FALLBACK_MARGIN: f32 = 0.03;

/// A planner for one static map.
#[derive(Clone, Debug)]
pub struct Planner {
    /// Rectangles grown by body radius + margin (planning clearance).
    soft: Vec<Rect>,
    /// Rectangles grown by the body radius plus a hair (where the arena would cut a move).
    hard: Vec<Rect>,
    /// The raw rectangles (line of sight).
    raw: Vec<Rect>,
    /// Visibility-graph nodes (corners of the soft rectangles that are free).
    nodes: Vec<Vec2>,
    /// Node-to-node distances, `f32::INFINITY` where not visible; row-major `nodes.len()²`.
    adj: Vec<f32>,
    /// Lower-left and upper-right bounds of a free centre with planning clearance.
    lo: Vec2,
    hi: Vec2,
    /// Bounds of a centre the arena accepts (body radius from the walls).
    hard_lo: Vec2,
    hard_hi: Vec2,
    /// Body radius.
    body: f32,
    /// The same map with a hair of margin, used where the margin closes every way (obstacles
    /// may stand only 0.8 m apart, less than twice the planning clearance).
    fallback: Option<Box<Planner>>,
}

impl Planner {
    /// A planner for `map` with the body radius of `params` and [`DEFAULT_MARGIN`].
    pub fn new(map: &MapInfo, params: &Params) -> Planner {
        Planner::with_margin(map, params.body_radius, DEFAULT_MARGIN)
    }

    /// A planner keeping `body + margin` from obstacles and walls.
    pub fn with_margin(map: &MapInfo, body: f32, margin: f32) -> Planner {
        let raw: Vec<Rect> = map.rects.to_vec();
        let clear = body + margin;
        let soft: Vec<Rect> = raw.iter().map(|r| inflate(r, clear)).collect();
        let hard: Vec<Rect> = raw.iter().map(|r| inflate(r, body + 0.005)).collect();
        let size = Vec2::new(map.width, map.height);
        let (lo, hi) = (Vec2::splat(clear), size - Vec2::splat(clear));
        let (hard_lo, hard_hi) = (Vec2::splat(body + 0.005), size - Vec2::splat(body + 0.005));
        let mut p = Planner {
            soft,
            hard,
            raw,
            nodes: Vec::new(),
            adj: Vec::new(),
            lo,
            hi,
            hard_lo,
            hard_hi,
            body,
            fallback: None,
        };
        let mut nodes = Vec::new();
        for r in &p.soft {
            let o = NODE_OFFSET;
            for c in [
                Vec2::new(r.min.x - o, r.min.y - o),
                Vec2::new(r.max.x + o, r.min.y - o),
                Vec2::new(r.min.x - o, r.max.y + o),
                Vec2::new(r.max.x + o, r.max.y + o),
            ] {
                if p.in_bounds(c) && !p.soft.iter().any(|s| rect_contains(s, c)) {
                    nodes.push(c);
                }
            }
        }
        let n = nodes.len();
        let mut adj = vec![f32::INFINITY; n * n];
        for i in 0..n {
            for j in (i + 1)..n {
                if p.segment_clear(nodes[i], nodes[j]) {
                    let d = nodes[i].distance(nodes[j]);
                    adj[i * n + j] = d;
                    adj[j * n + i] = d;
                }
            }
        }
        p.nodes = nodes;
        p.adj = adj;
        if margin > FALLBACK_MARGIN {
            p.fallback = Some(Box::new(Planner::with_margin(map, body, FALLBACK_MARGIN)));
        }
        p
    }

    /// The raw obstacle rectangles (for line-of-sight tests).
    pub fn rects(&self) -> &[Rect] {
        &self.raw
    }

    /// The visibility-graph nodes.
    pub fn nodes(&self) -> &[Vec2] {
        &self.nodes
    }

    fn in_bounds(&self, p: Vec2) -> bool {
        p.x >= self.lo.x && p.y >= self.lo.y && p.x <= self.hi.x && p.y <= self.hi.y
    }

    /// Whether a centre at `p` keeps the planning clearance from every obstacle and wall.
    pub fn is_free(&self, p: Vec2) -> bool {
        self.in_bounds(p) && !self.soft.iter().any(|s| rect_contains(s, p))
    }

    /// Whether a centre at `p` is where the arena lets a body be (no contact).
    pub fn is_reachable(&self, p: Vec2) -> bool {
        p.x >= self.hard_lo.x
            && p.y >= self.hard_lo.y
            && p.x <= self.hard_hi.x
            && p.y <= self.hard_hi.y
            && !self.hard.iter().any(|s| rect_contains(s, p))
    }

    /// Whether a straight move from `a` to `b` would not be cut by the arena (no contact with a
    /// grown rectangle, `b` inside the walls).
    pub fn move_ok(&self, a: Vec2, b: Vec2) -> bool {
        let inside = |p: Vec2| {
            p.x >= self.hard_lo.x
                && p.y >= self.hard_lo.y
                && p.x <= self.hard_hi.x
                && p.y <= self.hard_hi.y
        };
        inside(b) && !self.hard.iter().any(|h| segment_touches(a, b, h))
    }

    /// Where a straight move from `a` toward `b` ends in the arena: cut at the first contact of
    /// the body (a disk, so rounded at obstacle corners) with an obstacle or a wall, found to
    /// about 1 cm. `a` itself is taken as free.
    pub fn cut_move(&self, a: Vec2, b: Vec2) -> Vec2 {
        let free = |p: Vec2| {
            p.x >= self.hard_lo.x
                && p.y >= self.hard_lo.y
                && p.x <= self.hard_hi.x
                && p.y <= self.hard_hi.y
                && self
                    .raw
                    .iter()
                    .all(|r| r.distance_to(to_sdk(p)) >= self.body)
        };
        let n = ((a.distance(b) / 0.01).ceil() as usize).max(1);
        let mut last = a;
        for k in 1..=n {
            let p = a.lerp(b, k as f32 / n as f32);
            if !free(p) {
                return last;
            }
            last = p;
        }
        b
    }

    /// Whether the straight segment `a`–`b` keeps the planning clearance. A rectangle whose
    /// clearance zone already holds `a` is tested with the body radius only, so an agent that
    /// drifted into a margin can still leave it.
    pub fn segment_clear(&self, a: Vec2, b: Vec2) -> bool {
        self.soft.iter().zip(&self.hard).all(|(s, h)| {
            if rect_contains(s, a) {
                !segment_touches(a, b, h)
            } else {
                !segment_touches(a, b, s)
            }
        })
    }

    /// The free point nearest to `p` (clamped inside the walls, pushed out of grown rectangles).
    pub fn nearest_free(&self, p: Vec2) -> Vec2 {
        let mut q = p.clamp(self.lo, self.hi);
        for _ in 0..4 {
            let Some(s) = self.soft.iter().find(|s| rect_contains(s, q)) else {
                return q;
            };
            // Push out through the nearest side.
            let cands = [
                Vec2::new(s.min.x - 0.01, q.y),
                Vec2::new(s.max.x + 0.01, q.y),
                Vec2::new(q.x, s.min.y - 0.01),
                Vec2::new(q.x, s.max.y + 0.01),
            ];
            q = cands
                .into_iter()
                .filter(|c| self.in_bounds(*c))
                .min_by(|a, b| a.distance_squared(q).total_cmp(&b.distance_squared(q)))
                .unwrap_or(q);
        }
        q
    }

    /// The shortest obstacle-free path from `start` to `goal` (goal moved to the nearest free
    /// point) as waypoints, `goal` last; `start` itself is not included.
    pub fn path(&self, start: Vec2, goal: Vec2) -> Vec<Vec2> {
        let goal = self.nearest_free(goal);
        if self.segment_clear(start, goal) {
            return vec![goal];
        }
        let n = self.nodes.len();
        // Dijkstra over nodes 0..n, start = n, goal = n + 1 (dense, n ≤ 4 × obstacles).
        let mut dist = vec![f32::INFINITY; n + 2];
        let mut prev = vec![usize::MAX; n + 2];
        let mut done = vec![false; n + 2];
        dist[n] = 0.0;
        loop {
            let mut u = usize::MAX;
            let mut best = f32::INFINITY;
            for (k, &d) in dist.iter().enumerate() {
                if !done[k] && d < best {
                    best = d;
                    u = k;
                }
            }
            if u == usize::MAX || u == n + 1 {
                break;
            }
            done[u] = true;
            if u == n {
                for v in 0..n {
                    if self.segment_clear(start, self.nodes[v]) {
                        let nd = start.distance(self.nodes[v]);
                        if nd < dist[v] {
                            dist[v] = nd;
                            prev[v] = n;
                        }
                    }
                }
                continue;
            }
            for v in 0..n {
                let w = self.adj[u * n + v];
                if w.is_finite() && best + w < dist[v] {
                    dist[v] = best + w;
                    prev[v] = u;
                }
            }
            // A node's edge to the goal is tested only once the node is settled: nodes farther
            // than the goal are never settled, so their tests are never needed.
            let c = self.nodes[u];
            if self.segment_clear(c, goal) {
                let to_goal = c.distance(goal);
                if best + to_goal < dist[n + 1] {
                    dist[n + 1] = best + to_goal;
                    prev[n + 1] = u;
                }
            }
        }
        if !dist[n + 1].is_finite() {
            // The margin closes every way: plan through the narrow gaps with a hair of margin;
            // if even that fails (not on arena maps), head straight.
            return match &self.fallback {
                Some(f) => f.path(start, goal),
                None => vec![goal],
            };
        }
        let mut out = vec![goal];
        let mut k = prev[n + 1];
        while k != n && k != usize::MAX {
            out.push(self.nodes[k]);
            k = prev[k];
        }
        out.reverse();
        out
    }

    /// Length of [`Planner::path`] from `start`.
    pub fn path_length(&self, start: Vec2, goal: Vec2) -> f32 {
        let mut len = 0.0;
        let mut at = start;
        for w in self.path(start, goal) {
            len += at.distance(w);
            at = w;
        }
        len
    }

    /// The first waypoint on the way from `start` to `goal`.
    pub fn next_waypoint(&self, start: Vec2, goal: Vec2) -> Vec2 {
        self.path(start, goal).first().copied().unwrap_or(goal)
    }

    /// Heading and speed for one step of at most `max_step` metres from `pos` toward `goal`
    /// along the planned path; `fallback` is the heading when already there.
    pub fn steer(&self, pos: Vec2, goal: Vec2, max_step: f32, fallback: f32) -> (f32, f32) {
        let path = self.path(pos, goal);
        let mut w = path[0];
        // Skip a waypoint that is already (almost) reached.
        if pos.distance(w) < 0.05 && path.len() > 1 {
            w = path[1];
        }
        let d = w - pos;
        let len = d.length();
        (heading_of(d, fallback), len.min(max_step))
    }

    /// Bends a step of `len` metres in direction `heading` away from `others` (allies) within
    /// `radius`, keeping the step free of obstacles; returns the new heading. The bend is a
    /// blend of the desired direction and a repulsion that grows as an ally nears contact, when it
    /// may turn the agent away for a step.
    pub fn avoid(&self, pos: Vec2, heading: f32, len: f32, others: &[Vec2], radius: f32) -> f32 {
        let want = unit(heading);
        let mut push = Vec2::ZERO;
        for &o in others {
            let d = pos - o;
            let dist = d.length();
            if dist < radius && dist > 1e-6 {
                push += d / dist * ((radius - dist) / radius);
            }
        }
        if push == Vec2::ZERO {
            return heading;
        }
        // Weak pushes blend in; a push from an ally nearly in contact dominates (it may slow
        // progress for a step but keeps bodies apart).
        let strength = push.length();
        let dir = (want + push * (1.5 + 4.0 * strength)).normalize_or(want);
        let h = heading_of(dir, heading);
        if len <= 0.0 || self.move_ok(pos, pos + dir * len) {
            h
        } else {
            heading
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plugins_sdk::{RVec, Rect, Vec2f};

    fn map(rects: &[(f32, f32, f32, f32)]) -> MapInfo {
        MapInfo {
            width: 30.0,
            height: 20.0,
            rects: rects
                .iter()
                .map(|&(x0, y0, x1, y1)| Rect {
                    min: Vec2f::new(x0, y0),
                    max: Vec2f::new(x1, y1),
                })
                .collect::<Vec<_>>()
                .into(),
            circles: RVec::new(),
        }
    }

    #[test]
    fn a_cut_move_stops_at_contact_and_rounds_corners() {
        let m = map(&[(10.0, 10.0, 12.0, 12.0)]);
        let p = Planner::new(&m, &Params::default());
        // Straight at the left face from 0.4 m: the body stops about 0.3 m from it.
        let end = p.cut_move(Vec2::new(9.6, 11.0), Vec2::new(9.9, 11.0));
        assert!((end.x - 9.7).abs() < 0.011 && end.y == 11.0, "{end}");
        // Nothing in the way: the whole move.
        let free = Vec2::new(5.0, 5.2);
        assert_eq!(p.cut_move(Vec2::new(5.0, 5.0), free), free);
        // Diagonally past the corner (10, 10): the square-grown box would block this, the
        // disk does not touch the corner.
        let (a, b) = (Vec2::new(9.65, 9.85), Vec2::new(9.85, 9.65));
        assert!(!p.move_ok(a, b));
        assert_eq!(p.cut_move(a, b), b);
        // Into the wall: stopped one body radius from it.
        let w = p.cut_move(Vec2::new(0.5, 5.0), Vec2::new(0.1, 5.0));
        assert!(w.x >= 0.3 && w.x < 0.32, "{w}");
    }

    /// Plays the agent's own kinematics (SPEC §2, docs/rules.md): a step of at most
    /// max_speed·δt along the commanded heading, cut (no move, no sliding) at contact.
    /// Returns the steps needed to come within 0.05 m of the goal, or None.
    fn drive(m: &MapInfo, start: Vec2, goal: Vec2, limit: u32) -> Option<u32> {
        let params = Params::default();
        let p = Planner::new(m, &params);
        let step = params.max_speed * params.dt;
        let grown: Vec<Rect> = m
            .rects
            .iter()
            .map(|r| inflate(r, params.body_radius))
            .collect();
        let mut pos = start;
        for t in 0..limit {
            if pos.distance(goal) < 0.05 {
                return Some(t);
            }
            let (h, s) = p.steer(pos, goal, step, 0.0);
            assert!(h.is_finite() && s.is_finite());
            let next = pos + unit(h) * s;
            let blocked = grown.iter().any(|g| segment_touches(pos, next, g))
                || next.x < params.body_radius
                || next.y < params.body_radius
                || next.x > m.width - params.body_radius
                || next.y > m.height - params.body_radius;
            assert!(!blocked, "step {t}: move {pos} -> {next} would be cut");
            pos = next;
        }
        None
    }

    #[test]
    fn straight_line_when_clear() {
        let m = map(&[(10.0, 2.0, 12.0, 4.0)]);
        let p = Planner::new(&m, &Params::default());
        let path = p.path(Vec2::new(2.0, 10.0), Vec2::new(28.0, 10.0));
        assert_eq!(path, vec![Vec2::new(28.0, 10.0)]);
    }

    #[test]
    fn reaches_a_goal_behind_a_wall() {
        // A tall wall straight between agent and goal.
        let m = map(&[(14.0, 3.0, 16.0, 17.0)]);
        let steps = drive(&m, Vec2::new(5.0, 10.0), Vec2::new(25.0, 10.0), 300).expect("reaches");
        // Straight-line distance is 20 m = 100 steps; the detour is longer but bounded.
        assert!((100..200).contains(&steps), "{steps}");
    }

    #[test]
    fn reaches_a_goal_through_a_maze_of_rectangles() {
        let m = map(&[
            (10.0, 0.9, 12.0, 9.0),
            (10.0, 9.8, 12.0, 19.1),
            (15.0, 5.0, 17.0, 15.0),
            (19.0, 0.9, 20.0, 14.0),
        ]);
        for (s, g) in [
            (Vec2::new(3.0, 10.0), Vec2::new(27.0, 10.0)),
            (Vec2::new(27.0, 2.0), Vec2::new(3.0, 18.0)),
            (Vec2::new(13.5, 10.0), Vec2::new(21.0, 3.0)),
        ] {
            assert!(drive(&m, s, g, 400).is_some(), "{s} -> {g}");
        }
    }

    #[test]
    fn goal_inside_an_obstacle_is_moved_out() {
        let m = map(&[(14.0, 8.0, 16.0, 12.0)]);
        let p = Planner::new(&m, &Params::default());
        let g = p.nearest_free(Vec2::new(15.0, 10.0));
        assert!(p.is_free(g), "{g}");
        assert!(g.distance(Vec2::new(15.0, 10.0)) < 1.6);
        assert!(drive(&m, Vec2::new(5.0, 10.0), g, 300).is_some());
    }

    #[test]
    fn agent_touching_an_obstacle_can_leave() {
        let m = map(&[(14.0, 8.0, 16.0, 12.0)]);
        // Centre 0.31 m from the left face: inside the margin, outside the body contact.
        let start = Vec2::new(14.0 - 0.31, 10.0);
        assert!(drive(&m, start, Vec2::new(20.0, 10.0), 200).is_some());
    }

    #[test]
    fn avoidance_bends_away_from_an_ally_but_keeps_progress() {
        let m = map(&[]);
        let p = Planner::new(&m, &Params::default());
        let pos = Vec2::new(5.0, 5.0);
        // An ally ahead and to the left, not yet close: bend right, keep going forward.
        let h = p.avoid(pos, 0.0, 0.2, &[Vec2::new(5.6, 5.3)], 0.8);
        let dir = unit(h);
        assert!(dir.x > 0.0, "still forward: {dir}");
        assert!(dir.y < 0.0, "bent away from the ally: {dir}");
        // Nearly in contact: the step takes it away from the ally.
        let ally = Vec2::new(5.3, 5.1);
        let h = p.avoid(pos, 0.0, 0.2, &[ally], 0.8);
        assert!((pos + unit(h) * 0.2).distance(ally) > pos.distance(ally));
        assert_eq!(p.avoid(pos, 0.0, 0.2, &[Vec2::new(9.0, 5.0)], 0.8), 0.0);
    }
}
