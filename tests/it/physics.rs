//! Physics invariants over many random seeds (proptest): agents never inside an obstacle or
//! outside the field; dead agents never act or appear in any observation.

use arena_world::{Params, StepEvents, World, world::CommandFault};
use plugins_sdk::{Command, Side, Task, TeamView, Vec2f};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

/// Random, often out-of-range commands for every living agent of a side.
fn random_commands(world: &World, side: Side, rng: &mut impl Rng) -> Vec<Command> {
    world.agents[side as usize]
        .iter()
        .filter(|a| a.alive)
        .map(|a| {
            let target = Vec2f::new(rng.random_range(-5.0..35.0), rng.random_range(-5.0..25.0));
            Command {
                id: a.id,
                speed: rng.random_range(-1.0..3.0),
                heading: rng.random_range(-10.0..10.0),
                task: Task::Chase,
                subgoal: target,
            }
        })
        .collect()
}

fn check_invariants(world: &World) -> Result<(), TestCaseError> {
    let p = &world.params;
    let r = p.body_radius;
    for side in 0..2 {
        for a in world.agents[side].iter().filter(|a| a.alive) {
            prop_assert!(
                a.pos.x >= r - 1e-4
                    && a.pos.y >= r - 1e-4
                    && a.pos.x <= p.field_width - r + 1e-4
                    && a.pos.y <= p.field_height - r + 1e-4,
                "agent {side}/{} outside the field at {:?}",
                a.id,
                a.pos
            );
            for rect in &world.scenario.rects {
                let d = rect.distance_to(Vec2f::new(a.pos.x, a.pos.y));
                prop_assert!(
                    d >= r - 1e-4,
                    "agent {side}/{} inside obstacle {rect:?}: distance {d}",
                    a.id
                );
            }
            prop_assert!(a.heading.is_finite() && a.heading.abs() <= std::f32::consts::PI + 1e-6);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn agents_stay_in_the_field_and_out_of_obstacles(seed in any::<u64>(), scale in 3u32..=20, cmd_seed in any::<u64>()) {
        let mut world = World::new(seed, scale, Params::default()).expect("scenario");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cmd_seed);
        let mut events = StepEvents::default();
        let mut views = [TeamView::default(), TeamView::default()];
        check_invariants(&world)?;
        for _ in 0..300 {
            let blue = random_commands(&world, Side::Blue, &mut rng);
            let red = random_commands(&world, Side::Red, &mut rng);
            prop_assert_eq!(world.check_commands(Side::Blue, &blue), Ok(()));
            prop_assert_eq!(world.check_commands(Side::Red, &red), Ok(()));
            let dead_before: Vec<(usize, u32, glam::Vec2)> = (0..2)
                .flat_map(|s| world.agents[s].iter().filter(|a| !a.alive).map(move |a| (s, a.id, a.pos)))
                .collect();
            let done = world.step([&blue, &red], &mut events);
            check_invariants(&world)?;
            // Dead agents never move (never act) ...
            for (s, id, pos) in &dead_before {
                prop_assert_eq!(world.agents[*s][*id as usize].pos, *pos);
            }
            // ... and never appear in observations or team intel.
            for side in [Side::Blue, Side::Red] {
                let (s, e) = (side as usize, 1 - side as usize);
                world.observe(side, &mut views[s]);
                let v = &views[s];
                prop_assert_eq!(v.agents.len(), world.alive(side));
                for a in v.agents.iter() {
                    prop_assert!(world.agents[s][a.me.id as usize].alive);
                    for al in a.allies.iter() {
                        prop_assert!(world.agents[s][al.state.id as usize].alive && al.state.id != a.me.id);
                    }
                    for en in a.enemies.iter() {
                        prop_assert!(world.agents[e][en.id as usize].alive);
                    }
                }
                for en in v.intel.iter() {
                    prop_assert!(world.agents[e][en.id as usize].alive);
                }
                prop_assert_eq!(v.intel.len(), world.alive(side.other()));
            }
            // A command for a dead agent is refused.
            if let Some((s, id, _)) = dead_before.first() {
                let side = if *s == 0 { Side::Blue } else { Side::Red };
                let mut cmds = random_commands(&world, side, &mut rng);
                if let Some(c) = cmds.first_mut() {
                    c.id = *id;
                    prop_assert!(matches!(world.check_commands(side, &cmds), Err(CommandFault::UnknownId(_) | CommandFault::DuplicateId(_))));
                }
            }
            if done.is_some() {
                break;
            }
        }
    }
}
