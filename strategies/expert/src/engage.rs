//! How a chasing agent moves against its target (the "path planning" half of a chase).

use glam::Vec2;
use plugins_sdk::{EnemyInfo, Params};
use toolkit::{
    geometry::{heading_of, in_sector, line_of_sight, to_glam, unit, wrap_angle},
    planner::Planner,
};

/// Distance kept from a target in range, m: close enough that a step of the target keeps it in
/// range, far enough to stay out of its body (no collision event).
pub const HOLD_DISTANCE: f32 = 0.85;
/// Angle off the target's heading beyond which an approach is safe (outside its sector with a
/// margin), rad.
pub const FLANK_ANGLE: f32 = 1.25;
/// Radius of the orbit around a target while flanking it, m (outside its attack radius plus
/// one step of ours).
pub const ORBIT_RADIUS: f32 = 1.45;

/// Heading and speed for one step of a chase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engagement {
    /// Heading, rad.
    pub heading: f32,
    /// Speed, m/s.
    pub speed: f32,
}

/// One step of a chase of `target` by an agent at `me` facing `heading`; `others` are the other
/// enemies in view (their sectors are avoided while flanking), `allies` the allies in
/// communication range.
///
/// An enemy fires at the nearest of us in its sector, so only the one of us nearest to it is at
/// risk; the others may close in freely as long as they stay farther than that one.
/// - I am not the nearest: face it and close in to just beyond the nearest ally's distance (at
///   least 0.5 m), firing once in range.
/// - I am the nearest, it is in range and sight: face it and stand (a shot every step).
/// - I am the nearest and it is coming at me: hold still facing it, so it enters my range no
///   later than I enter its and my allies catch up.
/// - I am the nearest and it faces me without coming (standing, stuck): orbit it outside its
///   range until I am off its heading by [`FLANK_ANGLE`], then close in from there.
/// - Otherwise: the planner's path to it.
pub fn engage(
    planner: &Planner,
    params: &Params,
    me: Vec2,
    heading: f32,
    target: &EnemyInfo,
    others: &[EnemyInfo],
    allies: &[Vec2],
) -> Engagement {
    let dt = params.dt;
    let max_step = params.max_speed * dt;
    let centre = to_glam(target.pos);
    let ep = centre + to_glam(target.vel) * dt;
    let to = ep - me;
    let d = to.length();
    let face = heading_of(to, heading);
    let los = line_of_sight(me, ep, planner.rects());
    let nearest_ally = allies
        .iter()
        .map(|a| a.distance(centre))
        .fold(f32::INFINITY, f32::min);
    let aimed_at_me = me.distance(centre) <= nearest_ally;
    let near = d < params.attack_radius + 4.0 * max_step;
    let close_to = |keep: f32| {
        let step = (d - keep).clamp(0.0, max_step);
        let ok = step == 0.0 || planner.move_ok(me, me + unit(face) * step);
        Engagement {
            heading: face,
            speed: if ok { step / dt } else { 0.0 },
        }
    };
    if near && los && !aimed_at_me {
        return close_to((nearest_ally + 0.12).clamp(0.65, HOLD_DISTANCE));
    }
    if d <= params.attack_radius * 0.97 && los {
        return close_to(HOLD_DISTANCE);
    }
    let from = me - centre;
    let bearing = heading_of(from, 0.0);
    let off = wrap_angle(bearing - target.heading);
    let exposed = off.abs() < FLANK_ANGLE;
    let tv = to_glam(target.vel);
    let coming = tv.length() > 0.3 * params.max_speed
        && tv.dot(from.normalize_or_zero()) > 0.5 * tv.length();
    if exposed && near && los {
        if coming {
            return Engagement {
                heading: face,
                speed: 0.0,
            };
        }
        // Orbit toward the side I am already on.
        let side = if off >= 0.0 { 1.0 } else { -1.0 };
        for s in [side, -side] {
            let w = centre + unit(bearing + s * 0.7) * ORBIT_RADIUS;
            let threatened = others.iter().any(|o| {
                in_sector(
                    to_glam(o.pos),
                    o.heading,
                    w,
                    params.attack_radius + 0.35,
                    0.5 * params.attack_angle + 0.3,
                )
            });
            if planner.is_free(w) && !threatened && planner.segment_clear(me, w) {
                let step = me.distance(w).min(max_step);
                return Engagement {
                    heading: heading_of(w - me, heading),
                    speed: step / dt,
                };
            }
        }
    }
    let (h, len) = planner.steer(me, ep, max_step, heading);
    Engagement {
        heading: h,
        speed: len / dt,
    }
}
