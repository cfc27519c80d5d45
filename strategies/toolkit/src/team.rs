//! Team-level movement shared by the strategies: moving as one body.

use glam::Vec2;

/// Where an agent of a team moving as one body toward `goal` should head this step, and the
/// fraction of its full step to take.
///
/// An agent farther than `radius + 0.25·√alive` from the team's `centroid` rejoins it (full
/// step toward its ring slot `rejoin` around the centroid, so stragglers do not pile onto one
/// point); one ahead of the centroid along the way to the goal slows down
/// (down to 35 % of a step when it leads by `radius`), so that the team meets the enemy together
/// and outnumbers it where it fights.
pub fn cohesive(
    me: Vec2,
    centroid: Vec2,
    rejoin: Vec2,
    goal: Vec2,
    alive: usize,
    radius: f32,
) -> (Vec2, f32) {
    let reach = radius + 0.25 * (alive as f32).sqrt();
    if alive > 1 && me.distance(centroid) > reach {
        return (rejoin, 1.0);
    }
    let dir = (goal - centroid).normalize_or_zero();
    let lead = (me - centroid).dot(dir);
    (goal, (1.0 - lead / radius).clamp(0.35, 1.0))
}

/// The slot of agent `id` of `n` on a ring of radius `0.45·√n` around `centre`, so that a team
/// heading for one point does not pile onto it.
pub fn ring_slot(centre: Vec2, id: u32, n: u32) -> Vec2 {
    let ring = 0.45 * (n as f32).sqrt();
    let a = std::f32::consts::TAU * id as f32 / n.max(1) as f32;
    centre + crate::geometry::unit(a) * ring
}

/// The goal of agent `id` of `n` at `me` heading for `centre`: its [`ring_slot`] while it is
/// farther than `near` from the centre, the centre itself once within it (a slot behind a wall
/// would otherwise hold an agent short of an enemy it cannot see).
pub fn slot_or_centre(me: Vec2, centre: Vec2, id: u32, n: u32, near: f32) -> Vec2 {
    if me.distance(centre) <= near {
        centre
    } else {
        ring_slot(centre, id, n)
    }
}

/// The planned next positions of the teammates already decided this step (`decided[k]`): the
/// only ones known to stand there next step, so the only ones that can shield an agent.
pub fn decided_positions(planned: &[Vec2], decided: &[bool]) -> Vec<Vec2> {
    planned
        .iter()
        .zip(decided)
        .filter(|(_, d)| **d)
        .map(|(p, _)| *p)
        .collect()
}

/// The indices of `team` in the order its agents decide a step: nearest to an enemy first (by
/// the squared distance to the nearest of `enemies`), ties and agents with no enemy known by
/// index — so that those behind know where the front will be (an enemy shoots the nearest of
/// us in its sector). The Expert's, the Heuristic's and the HRL intent layout's order.
pub fn nearest_first<I>(team: &[Vec2], enemies: I) -> Vec<usize>
where
    I: IntoIterator<Item = Vec2> + Clone,
{
    let mut keyed: Vec<(f32, usize)> = team
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let d = enemies
                .clone()
                .into_iter()
                .map(|e| e.distance_squared(*p))
                .fold(f32::INFINITY, f32::min);
            (d, k)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    keyed.into_iter().map(|(_, k)| k).collect()
}

/// The planned positions of every teammate but the one at index `current`.
pub fn others_planned(planned: &[Vec2], current: usize) -> Vec<Vec2> {
    planned
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != current)
        .map(|(_, p)| *p)
        .collect()
}

/// The positions (`team`) of the teammates not yet decided this step, the one at index
/// `current` excepted.
pub fn undecided_positions(team: &[Vec2], decided: &[bool], current: usize) -> Vec<Vec2> {
    team.iter()
        .zip(decided)
        .enumerate()
        .filter(|(k, (_, d))| !**d && *k != current)
        .map(|(_, (p, _))| *p)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stragglers_rejoin_and_leaders_wait() {
        let c = Vec2::new(5.0, 10.0);
        let goal = Vec2::new(25.0, 10.0);
        let slot = ring_slot(c, 1, 5);
        let (to, f) = cohesive(Vec2::new(5.0, 2.0), c, slot, goal, 5, 2.5);
        assert_eq!((to, f), (slot, 1.0));
        let (to, f) = cohesive(Vec2::new(6.5, 10.0), c, slot, goal, 5, 2.5);
        assert_eq!(to, goal);
        assert!((f - 0.4).abs() < 1e-5, "{f}");
        let (_, f) = cohesive(Vec2::new(4.0, 10.0), c, slot, goal, 5, 2.5);
        assert_eq!(f, 1.0);
        // Alone: always straight to the goal at full step.
        assert_eq!(
            cohesive(Vec2::new(0.0, 0.0), c, slot, goal, 1, 2.5),
            (goal, 1.0)
        );
    }

    #[test]
    fn slot_far_away_centre_up_close() {
        let c = Vec2::new(10.0, 10.0);
        assert_eq!(
            slot_or_centre(Vec2::new(0.0, 0.0), c, 2, 9, 3.0),
            ring_slot(c, 2, 9)
        );
        assert_eq!(slot_or_centre(Vec2::new(11.0, 11.0), c, 2, 9, 3.0), c);
    }

    #[test]
    fn ring_slots_are_distinct_and_at_the_radius() {
        let c = Vec2::new(10.0, 10.0);
        let slots: Vec<Vec2> = (0..9).map(|i| ring_slot(c, i, 9)).collect();
        for (i, a) in slots.iter().enumerate() {
            assert!((a.distance(c) - 1.35).abs() < 1e-4);
            for b in &slots[i + 1..] {
                assert!(a.distance(*b) > 0.9);
            }
        }
    }

    #[test]
    fn the_agent_nearest_an_enemy_decides_first_ties_by_index() {
        let team = [
            Vec2::new(0.0, 0.0),
            Vec2::new(5.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        let enemies = [Vec2::new(6.0, 0.0), Vec2::new(-1.0, 0.0)];
        // 1 is 1 m from the first enemy; 0 is 1 m from the second (tie: index); then 3, then 2.
        assert_eq!(nearest_first(&team, enemies), vec![0, 1, 3, 2]);
        // With no enemy known the view order stays.
        assert_eq!(nearest_first(&team, []), vec![0, 1, 2, 3]);
    }

    #[test]
    fn decided_others_and_undecided_split_the_team() {
        let team = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
        ];
        let planned = [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(2.0, 1.0),
        ];
        let decided = [true, false, false];
        assert_eq!(decided_positions(&planned, &decided), vec![planned[0]]);
        assert_eq!(others_planned(&planned, 1), vec![planned[0], planned[2]]);
        assert_eq!(undecided_positions(&team, &decided, 1), vec![team[2]]);
    }
}
