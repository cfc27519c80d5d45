//! SPEC rules on hand-built scenarios: line of sight blocks perception but not communication,
//! attack sectors, hit rate ≈ ε (a statistical bound that can fail), simultaneous kills, the
//! outcome rules, the Re. accounting, and the authors' fire rules (`fire = "chase-only"`,
//! `fire_order = "blue-first"`).

use arena_world::{
    Params, Scenario, StepEvents, World,
    combat::{EndReason, Outcome, Winner},
    scenario::{Spawn, covering_circles},
};
use glam::Vec2;
use plugins_sdk::{Command, FireOrder, FireRule, Rect, Side, Task, TeamView, Vec2f};

/// A scenario with the given obstacles and spawns (position, heading).
fn scenario(
    seed: u64,
    rects: Vec<Rect>,
    blue: &[(f32, f32, f32)],
    red: &[(f32, f32, f32)],
) -> Scenario {
    assert_eq!(blue.len(), red.len(), "both teams have N agents");
    let (circles, circle_ranges) = covering_circles(&rects, 0.3);
    let spawn = |v: &[(f32, f32, f32)]| {
        v.iter()
            .map(|&(x, y, h)| Spawn {
                pos: Vec2::new(x, y),
                heading: h,
            })
            .collect()
    };
    Scenario {
        seed,
        scale: blue.len() as u32,
        rects,
        circles,
        circle_ranges,
        spawns: [spawn(blue), spawn(red)],
    }
}

fn stand(world: &World, side: Side) -> Vec<Command> {
    world.agents[side as usize]
        .iter()
        .filter(|a| a.alive)
        .map(|a| Command::stand(a.id, Vec2f::new(a.pos.x, a.pos.y), a.heading))
        .collect()
}

/// One step in which every living agent of both teams stands still.
fn step_standing(world: &mut World, ev: &mut StepEvents) -> Option<Outcome> {
    let (b, r) = (stand(world, Side::Blue), stand(world, Side::Red));
    world.step([&b, &r], ev)
}

#[test]
fn line_of_sight_blocks_perception_but_not_communication() {
    let wall = Rect {
        min: Vec2f::new(10.8, 8.0),
        max: Vec2f::new(11.6, 12.0),
    };
    // Blue 0 at (10, 10); blue 1 behind the wall at (12.4, 10); red 0 behind the wall, red 1 in the open.
    let sc = scenario(
        1,
        vec![wall],
        &[(10.0, 10.0, 0.0), (12.4, 10.0, 0.0)],
        &[(12.4, 10.5, 0.0), (10.0, 12.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, Params::default());
    let mut v = TeamView::default();
    world.observe(Side::Blue, &mut v);
    let me = &v.agents[0];
    assert_eq!(
        me.allies.iter().map(|a| a.state.id).collect::<Vec<_>>(),
        vec![1],
        "ally behind the wall is known"
    );
    assert_eq!(
        me.enemies.iter().map(|e| e.id).collect::<Vec<_>>(),
        vec![1],
        "enemy behind the wall is not seen"
    );
    // Blue 1 sees red 0 next to it.
    assert!(v.agents[1].enemies.iter().any(|e| e.id == 0));
}

#[test]
fn message_loss_drops_allies_at_the_configured_rate() {
    let mut params = Params::default();
    params.message_loss = 0.3;
    let sc = scenario(
        2,
        vec![],
        &[(5.0, 10.0, 0.0), (6.0, 10.0, 0.0)],
        &[(25.0, 10.0, 0.0), (26.0, 10.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, params);
    let mut v = TeamView::default();
    let (mut got, trials) = (0usize, 5000usize);
    for _ in 0..trials {
        world.observe(Side::Blue, &mut v);
        got += v.agents.iter().map(|a| a.allies.len()).sum::<usize>();
    }
    let rate = 1.0 - got as f64 / (2 * trials) as f64;
    // 10 000 messages: sd of the rate ≈ 0.0046; 5 sd bound.
    assert!((rate - 0.3).abs() < 0.023, "observed loss rate {rate}");
}

#[test]
fn local_intel_only_reports_perceived_enemies() {
    let mut params = Params::default();
    params.intel = plugins_sdk::IntelMode::Local;
    let sc = scenario(
        3,
        vec![],
        &[(5.0, 10.0, 0.0), (5.0, 3.0, 0.0)],
        &[(7.0, 10.0, 0.0), (25.0, 10.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, params);
    let mut v = TeamView::default();
    world.observe(Side::Blue, &mut v);
    assert_eq!(v.intel.iter().map(|e| e.id).collect::<Vec<_>>(), vec![0]);
    // Global mode knows both.
    params.intel = plugins_sdk::IntelMode::Global;
    let sc = scenario(
        3,
        vec![],
        &[(5.0, 10.0, 0.0), (5.0, 3.0, 0.0)],
        &[(7.0, 10.0, 0.0), (25.0, 10.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, params);
    world.observe(Side::Blue, &mut v);
    assert_eq!(v.intel.len(), 2);
}

#[test]
fn hit_rate_matches_epsilon() {
    for eps in [0.5f32, 0.2] {
        let mut params = Params::default();
        params.hit_probability = eps;
        let (mut shots, mut hits) = (0u32, 0u32);
        for seed in 0..4000u64 {
            // Blue faces red at 0.5 m; red faces away, so only blue can shoot.
            let sc = scenario(seed, vec![], &[(10.0, 10.0, 0.0)], &[(10.5, 10.0, 0.0)]);
            let mut world = World::from_scenario(sc, params);
            let mut ev = StepEvents::default();
            step_standing(&mut world, &mut ev);
            assert_eq!(ev.shots.len(), 1, "exactly blue's shot");
            shots += 1;
            hits += u32::from(ev.shots[0].hit);
            assert_eq!(ev.shots[0].hit, !world.agents[1][0].alive);
        }
        let rate = hits as f64 / shots as f64;
        let sd = (eps as f64 * (1.0 - eps as f64) / shots as f64).sqrt();
        assert!(
            (rate - eps as f64).abs() < 4.0 * sd,
            "ε = {eps}: hit rate {rate} over {shots} shots"
        );
    }
}

#[test]
fn sector_edges_decide_who_shoots() {
    let mut params = Params::default();
    params.hit_probability = 1.0;
    // Red straight ahead at 1.0 m (on the radius): shot. Red at 1.05 m: not shot.
    for (dx, expect) in [(1.0f32, 1usize), (1.05, 0)] {
        let sc = scenario(4, vec![], &[(10.0, 10.0, 0.0)], &[(10.0 + dx, 10.0, 0.0)]);
        let mut world = World::from_scenario(sc, params);
        let mut ev = StepEvents::default();
        step_standing(&mut world, &mut ev);
        assert_eq!(ev.shots.len(), expect, "dx = {dx}");
    }
    // At 40° off the heading (inside θ1/2 = 45°): shot; at 50°: not.
    for (deg, expect) in [(40.0f32, 1usize), (50.0, 0)] {
        let a = deg.to_radians();
        let sc = scenario(
            5,
            vec![],
            &[(10.0, 10.0, 0.0)],
            &[(10.0 + 0.8 * a.cos(), 10.0 + 0.8 * a.sin(), 0.0)],
        );
        let mut world = World::from_scenario(sc, params);
        let mut ev = StepEvents::default();
        step_standing(&mut world, &mut ev);
        assert_eq!(ev.shots.len(), expect, "{deg}°");
    }
    // No shot through an obstacle.
    let wall = Rect {
        min: Vec2f::new(10.4, 9.0),
        max: Vec2f::new(10.6, 11.0),
    };
    let sc = scenario(6, vec![wall], &[(10.0, 10.0, 0.0)], &[(10.95, 10.0, 0.0)]);
    let mut world = World::from_scenario(sc, params);
    let mut ev = StepEvents::default();
    step_standing(&mut world, &mut ev);
    assert!(ev.shots.is_empty());
}

#[test]
fn simultaneous_kills_and_mutual_elimination_draw() {
    let mut params = Params::default();
    params.hit_probability = 1.0;
    let sc = scenario(
        7,
        vec![],
        &[(10.0, 10.0, 0.0)],
        &[(10.5, 10.0, std::f32::consts::PI)],
    );
    let mut world = World::from_scenario(sc, params);
    let mut ev = StepEvents::default();
    let out = step_standing(&mut world, &mut ev).expect("match over");
    assert_eq!(ev.shots.len(), 2);
    assert_eq!(ev.eliminated.len(), 2);
    assert_eq!(
        (out.winner, out.reason),
        (Winner::Draw, EndReason::MutualElimination)
    );
    // r_env: one kill, one loss each → 0.
    assert_eq!(world.rewards[0].windows.last().map(|w| w.r_env), Some(0.0));
}

#[test]
fn elimination_wins_and_shots_pick_the_nearest_enemy() {
    let mut params = Params::default();
    params.hit_probability = 1.0;
    // Two reds in blue 0's sector; the nearer (red 1) is shot. Blue 1 is far away.
    let sc = scenario(
        8,
        vec![],
        &[(10.0, 10.0, 0.0), (2.0, 2.0, 0.0)],
        &[(10.9, 10.0, 0.0), (10.4, 10.1, 0.0)],
    );
    let mut world = World::from_scenario(sc, params);
    let mut ev = StepEvents::default();
    assert!(step_standing(&mut world, &mut ev).is_none());
    assert_eq!(
        ev.shots
            .iter()
            .map(|s| (s.shooter, s.target))
            .collect::<Vec<_>>(),
        vec![(0, 1)]
    );
    let out = step_standing(&mut world, &mut ev).expect("red wiped out");
    assert_eq!(
        (out.winner, out.reason),
        (Winner::Blue, EndReason::Elimination)
    );
    assert_eq!(world.eliminations, [2, 0]);
}

#[test]
fn step_limit_more_survivors_wins() {
    let mut params = Params::default();
    params.max_steps = 3;
    let sc = scenario(
        9,
        vec![],
        &[(3.0, 3.0, 0.0), (3.0, 6.0, 0.0)],
        &[(27.0, 3.0, 0.0), (27.0, 6.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, params);
    let mut ev = StepEvents::default();
    let mut last = None;
    for _ in 0..3 {
        last = step_standing(&mut world, &mut ev);
    }
    let out = last.expect("limit reached");
    assert_eq!(
        (out.winner, out.reason),
        (Winner::Draw, EndReason::StepLimit)
    );
}

#[test]
fn re_accounts_declared_subgoals_and_collisions() {
    // One blue agent walks at 1 m/s toward a subgoal 5 m ahead; r_b after one step is
    // -(4.9 / 5.0); no collision. Re. after the step = (1 - ε1) · r_b.
    let sc = scenario(10, vec![], &[(5.0, 10.0, 0.0)], &[(25.0, 10.0, 0.0)]);
    let mut world = World::from_scenario(sc, Params::default());
    let mut ev = StepEvents::default();
    let b = vec![Command {
        id: 0,
        speed: 1.0,
        heading: 0.0,
        task: Task::Search,
        subgoal: Vec2f::new(10.0, 10.0),
    }];
    let r = stand(&world, Side::Red);
    world.step([&b, &r], &mut ev);
    let expect = 0.5 * -(4.9f64 / 5.0);
    assert!(
        (world.rewards[0].re - expect).abs() < 1e-5,
        "Re. {} vs {expect}",
        world.rewards[0].re
    );
    // Walking into the wall is a collision event: r_a = -1 weighted by ε1.
    let sc = scenario(
        11,
        vec![],
        &[(0.35, 10.0, std::f32::consts::PI)],
        &[(25.0, 10.0, 0.0)],
    );
    let mut world = World::from_scenario(sc, Params::default());
    let b = vec![Command {
        id: 0,
        speed: 2.0,
        heading: std::f32::consts::PI,
        task: Task::Escape,
        subgoal: Vec2f::new(0.35, 10.0),
    }];
    let r = stand(&world, Side::Red);
    world.step([&b, &r], &mut ev);
    assert_eq!(ev.collisions, vec![(Side::Blue, 0)]);
    assert_eq!(world.collisions, [1, 0]);
}

/// Every living agent of `side` stands still declaring `task`.
fn stand_declaring(world: &World, side: Side, task: Task) -> Vec<Command> {
    stand(world, side)
        .into_iter()
        .map(|c| Command { task, ..c })
        .collect()
}

/// Blue at (10, 10) facing east and red 0.5 m east of it facing west: each is in the other's
/// sector and sight.
fn face_to_face(params: Params) -> World {
    let sc = scenario(
        12,
        vec![],
        &[(10.0, 10.0, 0.0)],
        &[(10.5, 10.0, std::f32::consts::PI)],
    );
    World::from_scenario(sc, params)
}

#[test]
fn chase_only_fire_needs_a_declared_chase() {
    let mut params = Params::default();
    params.hit_probability = 1.0;
    params.fire = FireRule::ChaseOnly;
    let shooters = |blue: Task, red: Task, params: Params| {
        let mut world = face_to_face(params);
        let mut ev = StepEvents::default();
        let b = stand_declaring(&world, Side::Blue, blue);
        let r = stand_declaring(&world, Side::Red, red);
        world.step([&b, &r], &mut ev);
        ev.shots
            .iter()
            .map(|s| (s.side, s.shooter, s.target))
            .collect::<Vec<_>>()
    };
    // Searching (or escaping, supporting) next to an enemy in the sector: no shot.
    for task in [Task::Search, Task::Escape, Task::Support] {
        assert_eq!(shooters(task, task, params), vec![], "{task:?}");
    }
    // Declaring chase, the agent fires, at the nearest enemy in its sector and sight.
    assert_eq!(
        shooters(Task::Chase, Task::Search, params),
        vec![(Side::Blue, 0, 0)]
    );
    assert_eq!(
        shooters(Task::Search, Task::Chase, params),
        vec![(Side::Red, 0, 0)]
    );
    // Under the default rule the task does not matter: both fire while searching.
    params.fire = FireRule::Auto;
    assert_eq!(
        shooters(Task::Search, Task::Search, params),
        vec![(Side::Blue, 0, 0), (Side::Red, 0, 0)]
    );
}

#[test]
fn blue_first_a_red_agent_killed_by_blue_does_not_fire() {
    let mut params = Params::default();
    params.hit_probability = 1.0;
    let play = |params: Params| {
        let mut world = face_to_face(params);
        let mut ev = StepEvents::default();
        let out = step_standing(&mut world, &mut ev).expect("a sure hit ends the match");
        (world, ev, out)
    };
    // Simultaneous (default): both fire and both die.
    let (world, ev, out) = play(params);
    assert_eq!(ev.shots.len(), 2);
    assert_eq!(world.eliminations, [1, 1]);
    assert_eq!(out.winner, Winner::Draw);
    // Blue first: blue's shot eliminates red, which does not fire; blue survives and wins.
    params.fire_order = FireOrder::BlueFirst;
    let (world, ev, out) = play(params);
    assert_eq!(
        ev.shots
            .iter()
            .map(|s| (s.side, s.shooter))
            .collect::<Vec<_>>(),
        vec![(Side::Blue, 0)]
    );
    assert!(ev.is_kill(0));
    assert_eq!(ev.eliminated, vec![(Side::Red, 0)]);
    assert_eq!(world.eliminations, [1, 0]);
    assert!(world.agents[0][0].alive);
    assert_eq!(
        (out.winner, out.reason),
        (Winner::Blue, EndReason::Elimination)
    );
    // r_env credits blue's kill only.
    assert_eq!(world.rewards[0].windows.last().map(|w| w.r_env), Some(1.0));
    assert_eq!(world.rewards[1].windows.last().map(|w| w.r_env), Some(-1.0));
    // A red agent that blue misses still fires in the same step.
    params.hit_probability = 0.0;
    let mut world = face_to_face(params);
    let mut ev = StepEvents::default();
    assert!(step_standing(&mut world, &mut ev).is_none());
    assert_eq!(
        ev.shots
            .iter()
            .map(|s| (s.side, s.shooter))
            .collect::<Vec<_>>(),
        vec![(Side::Blue, 0), (Side::Red, 0)]
    );
}
