//! SPEC §1: an instance (obstacles, their covering circles, spawns) from (seed, N, params).

use plugins_sdk::{Circle, MapInfo, Params, Rect, Side, Vec2f};
use rand::Rng;

use super::rng::{Stream, stream};
use crate::math::Vec2;

/// Attempts per obstacle or spawn before generation gives up.
const MAX_TRIES: usize = 10_000;

/// An instance that cannot be generated with the given parameters.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The spawn zone is too small for N collision-free agents.
    #[error(
        "cannot place {n} collision-free {side} agents in the spawn zone; lower the scale or widen the zone"
    )]
    Spawn {
        /// Team.
        side: &'static str,
        /// Agents requested.
        n: u32,
    },
    /// Obstacles cannot be placed without overlap.
    #[error(
        "cannot place {count} non-overlapping obstacles in the obstacle zone; lower obstacles_max or obstacle_side_max"
    )]
    Obstacles {
        /// Obstacles requested.
        count: u32,
    },
    /// N is outside what the arena supports.
    #[error(
        "scale {0} is not supported: use 1 to 64 agents per team (the paper's range is V3 to V20)"
    )]
    Scale(u32),
}

/// Where and how an agent starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spawn {
    /// Position, m.
    pub pos: Vec2,
    /// Heading, rad (toward the field's centre).
    pub heading: f32,
}

/// One fully determined instance.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The seed it was generated from.
    pub seed: u64,
    /// Agents per team.
    pub scale: u32,
    /// Obstacles.
    pub rects: Vec<Rect>,
    /// Covering circles of all obstacles (radius ρ3), grouped by rectangle in order.
    pub circles: Vec<Circle>,
    /// For each rectangle, the range of its circles in `circles`.
    pub circle_ranges: Vec<std::ops::Range<usize>>,
    /// Spawns, indexed by `Side as usize`, agent id order.
    pub spawns: [Vec<Spawn>; 2],
}

impl Scenario {
    /// Generates the instance of (seed, N, params). Deterministic on every platform.
    pub fn generate(seed: u64, scale: u32, params: &Params) -> Result<Scenario, ScenarioError> {
        if !(1..=64).contains(&scale) {
            return Err(ScenarioError::Scale(scale));
        }
        let mut rng = stream(seed, Stream::Scenario);
        let rects = place_obstacles(&mut rng, params)?;
        let (circles, circle_ranges) = covering_circles(&rects, params.cover_radius);
        let blue = place_spawns(&mut rng, params, scale, Side::Blue, &rects)?;
        let red = place_spawns(&mut rng, params, scale, Side::Red, &rects)?;
        Ok(Scenario {
            seed,
            scale,
            rects,
            circles,
            circle_ranges,
            spawns: [blue, red],
        })
    }

    /// The static map as plugins see it.
    pub fn map_info(&self, params: &Params) -> MapInfo {
        MapInfo {
            width: params.field_width,
            height: params.field_height,
            rects: self.rects.iter().copied().collect(),
            circles: self.circles.iter().copied().collect(),
        }
    }
}

fn place_obstacles(rng: &mut impl Rng, p: &Params) -> Result<Vec<Rect>, ScenarioError> {
    let count = rng.random_range(p.obstacles_min..=p.obstacles_max);
    let mut rects: Vec<Rect> = Vec::with_capacity(count as usize);
    let gap = p.obstacle_gap;
    for _ in 0..count {
        let mut placed = false;
        for _ in 0..MAX_TRIES {
            let w = rng.random_range(p.obstacle_side_min..=p.obstacle_side_max);
            let h = rng.random_range(p.obstacle_side_min..=p.obstacle_side_max);
            let (x_lo, x_hi) = (p.obstacle_x_min, p.obstacle_x_max - w);
            let (y_lo, y_hi) = (gap, p.field_height - gap - h);
            if x_hi < x_lo || y_hi < y_lo {
                continue;
            }
            let x = rng.random_range(x_lo..=x_hi);
            let y = rng.random_range(y_lo..=y_hi);
            let r = Rect {
                min: Vec2f::new(x, y),
                max: Vec2f::new(x + w, y + h),
            };
            let clear = rects.iter().all(|o| {
                r.min.x >= o.max.x + gap
                    || o.min.x >= r.max.x + gap
                    || r.min.y >= o.max.y + gap
                    || o.min.y >= r.max.y + gap
            });
            if clear {
                rects.push(r);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(ScenarioError::Obstacles { count });
        }
    }
    Ok(rects)
}

/// Covers each rectangle with a grid of circles of radius `r`: cells of at most r√2 per side,
/// one circle per cell centre, so every point of the rectangle is within `r` of a centre.
pub fn covering_circles(rects: &[Rect], r: f32) -> (Vec<Circle>, Vec<std::ops::Range<usize>>) {
    let mut circles = Vec::new();
    let mut ranges = Vec::with_capacity(rects.len());
    let cell = r * std::f32::consts::SQRT_2;
    for (i, rect) in rects.iter().enumerate() {
        let start = circles.len();
        let (w, h) = (rect.max.x - rect.min.x, rect.max.y - rect.min.y);
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let (sx, sy) = (w / nx as f32, h / ny as f32);
        for iy in 0..ny {
            for ix in 0..nx {
                circles.push(Circle {
                    center: Vec2f::new(
                        rect.min.x + (ix as f32 + 0.5) * sx,
                        rect.min.y + (iy as f32 + 0.5) * sy,
                    ),
                    radius: r,
                    rect: i as u32,
                });
            }
        }
        ranges.push(start..circles.len());
    }
    (circles, ranges)
}

fn place_spawns(
    rng: &mut impl Rng,
    p: &Params,
    n: u32,
    side: Side,
    rects: &[Rect],
) -> Result<Vec<Spawn>, ScenarioError> {
    let (x_lo, x_hi) = match side {
        Side::Blue => (p.blue_spawn_x_min, p.blue_spawn_x_max),
        Side::Red => (p.red_spawn_x_min, p.red_spawn_x_max),
    };
    let r = p.body_radius;
    let centre = Vec2::new(0.5 * p.field_width, 0.5 * p.field_height);
    let mut out: Vec<Spawn> = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let mut placed = false;
        for _ in 0..MAX_TRIES {
            let pos = Vec2::new(
                rng.random_range(x_lo..=x_hi),
                rng.random_range(r..=p.field_height - r),
            );
            let free_of_agents = out.iter().all(|s| s.pos.distance(pos) >= 2.0 * r + 0.05);
            let free_of_obstacles = rects
                .iter()
                .all(|o| o.distance_to(crate::math::to_sdk(pos)) >= r + 0.05);
            if free_of_agents && free_of_obstacles {
                let d = centre - pos;
                out.push(Spawn {
                    pos,
                    heading: d.y.atan2(d.x),
                });
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(ScenarioError::Spawn {
                side: side.as_str(),
                n,
            });
        }
    }
    Ok(out)
}

/// Whether `p` is a free position for an agent centre (inside the field, clear of obstacles).
pub fn is_free(p: Vec2, params: &Params, rects: &[Rect]) -> bool {
    let r = params.body_radius;
    p.x >= r
        && p.y >= r
        && p.x <= params.field_width - r
        && p.y <= params.field_height - r
        && rects
            .iter()
            .all(|o| o.distance_to(crate::math::to_sdk(p)) >= r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_scenario_and_spec_ranges() {
        let p = Params::default();
        for seed in 0..200 {
            let a = Scenario::generate(seed, 9, &p).expect("generates");
            assert_eq!(a, Scenario::generate(seed, 9, &p).expect("generates"));
            assert!((4..=8).contains(&a.rects.len()));
            for r in &a.rects {
                let (w, h) = (r.max.x - r.min.x, r.max.y - r.min.y);
                assert!((1.0..=3.0).contains(&w) && (1.0..=3.0).contains(&h));
                assert!(r.min.x >= 8.0 && r.max.x <= 22.0);
            }
            for s in &a.spawns[0] {
                assert!((0.5..=7.5).contains(&s.pos.x));
            }
            for s in &a.spawns[1] {
                assert!((22.5..=29.5).contains(&s.pos.x));
            }
        }
    }

    #[test]
    fn circles_cover_their_rectangle() {
        let r = Rect {
            min: Vec2f::new(1.0, 2.0),
            max: Vec2f::new(3.7, 3.1),
        };
        let (circles, ranges) = covering_circles(&[r], 0.3);
        assert_eq!(ranges, vec![0..circles.len()]);
        for i in 0..=40 {
            for j in 0..=40 {
                let p = Vec2f::new(1.0 + 2.7 * i as f32 / 40.0, 2.0 + 1.1 * j as f32 / 40.0);
                let best = circles
                    .iter()
                    .map(|c| c.center.distance(p))
                    .fold(f32::INFINITY, f32::min);
                assert!(best <= 0.3 + 1e-5, "{p:?} uncovered ({best})");
            }
        }
    }

    #[test]
    fn unsupported_scale_is_an_error() {
        assert!(matches!(
            Scenario::generate(1, 0, &Params::default()),
            Err(ScenarioError::Scale(0))
        ));
    }
}
