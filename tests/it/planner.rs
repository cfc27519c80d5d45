//! The strategies' shared planner (`strategies/toolkit`) on real arena instances and the arena's
//! own kinematics: an agent it drives reaches goals across the obstacle belt without one cut
//! move or covering-circle contact (the arena cuts a move at contact, with no sliding).

use arena_world::math::to_sdk;

use arena_world::{StepEvents, World};
use glam::Vec2;
use plugins_sdk::{Command, Params, Side, Task};
use toolkit::planner::Planner;

#[test]
fn planner_crosses_every_instance_without_a_collision_event() {
    let mut params = Params::default();
    params.hit_probability = 0.0;
    let goals = [
        Vec2::new(27.0, 10.0),
        Vec2::new(24.0, 2.0),
        Vec2::new(24.0, 18.0),
        Vec2::new(15.0, 10.0),
    ];
    let mut reached = 0;
    for seed in 0..24u64 {
        let goal_raw = goals[seed as usize % goals.len()];
        let mut world = World::new(seed, 1, params).expect("instance");
        let map = world.scenario.map_info(&params);
        let planner = Planner::new(&map, &params);
        let goal = planner.nearest_free(goal_raw);
        let mut events = StepEvents::default();
        let step = params.max_speed * params.dt;
        for _ in 0..params.max_steps {
            let me = world.agents[0][0];
            let pos = Vec2::new(me.pos.x, me.pos.y);
            if pos.distance(goal) < 0.05 {
                reached += 1;
                break;
            }
            let (heading, len) = planner.steer(pos, goal, step, me.heading);
            let blue = [Command {
                id: 0,
                speed: len / params.dt,
                heading,
                task: Task::Search,
                subgoal: to_sdk(goal),
            }];
            let red_agent = world.agents[1][0];
            let red = [Command::stand(0, to_sdk(red_agent.pos), red_agent.heading)];
            let _ = world.step([&blue, &red], &mut events);
            let now = world.agents[0][0].pos;
            let near_red = now.distance(world.agents[1][0].pos) < 2.0 * params.body_radius + 0.01;
            assert!(
                near_red || !events.collisions.contains(&(Side::Blue, 0)),
                "seed {seed}: collision event at {now} on the way to {goal}"
            );
        }
    }
    // Every goal is reachable (rules.md keeps 0.8 m gaps); 300 steps cover any detour.
    assert_eq!(reached, 24, "goals reached");
}
