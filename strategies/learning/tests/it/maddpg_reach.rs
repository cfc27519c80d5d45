//! Learning sanity check for MADDPG: the shared actor learns to reach a goal in an empty field.
//!
//! Three agents, each with its own goal 1–3 m away, move with the arena's first-order dynamics
//! (eq. 7) and get the eq.-8 reward −‖q − p(t)‖ / ‖q − p(0)‖ each step. After a short training
//! run the deterministic actor must end episodes much closer to the goal than where they began,
//! and much closer than the untrained actor does.

use learning::action::to_command;
use learning::maddpg::{Actor, Maddpg, MaddpgConfig, TeamTransition};
use learning::obs::{K_ALLIES, OBS_DIM, ObsEncoder};
use plugins_sdk::{AgentState, AgentView, AllyInfo, MapInfo, Params, RVec, Task, Vec2f};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 3;
const STEPS: usize = 25;

struct Field {
    pos: [Vec2f; N],
    heading: [f32; N],
    vel: [Vec2f; N],
    goal: [Vec2f; N],
    start_dist: [f32; N],
}

impl Field {
    fn new(rng: &mut ChaCha8Rng) -> Self {
        let mut f = Field {
            pos: [Vec2f::ZERO; N],
            heading: [0.0; N],
            vel: [Vec2f::ZERO; N],
            goal: [Vec2f::ZERO; N],
            start_dist: [0.0; N],
        };
        for i in 0..N {
            f.pos[i] = Vec2f::new(8.0 + 7.0 * i as f32, 10.0);
            f.heading[i] = rng.random_range(-3.1..3.1);
            let r = rng.random_range(1.0..3.0);
            let a: f32 = rng.random_range(-3.1..3.1);
            f.goal[i] = f.pos[i] + Vec2f::new(a.cos(), a.sin()) * r;
            f.start_dist[i] = r;
        }
        f
    }

    fn views(&self) -> Vec<AgentView> {
        (0..N)
            .map(|i| AgentView {
                me: AgentState {
                    id: i as u32,
                    pos: self.pos[i],
                    vel: self.vel[i],
                    heading: self.heading[i],
                },
                task: Task::Search,
                subgoal: self.goal[i],
                allies: RVec::<AllyInfo>::new(),
                enemies: RVec::new(),
            })
            .collect()
    }

    fn observe(&self, enc: &ObsEncoder) -> Vec<f32> {
        let mut obs = vec![0.0; N * OBS_DIM];
        for (i, v) in self.views().iter().enumerate() {
            enc.encode(
                v,
                Some(self.goal[i]),
                0,
                &mut obs[i * OBS_DIM..(i + 1) * OBS_DIM],
            );
        }
        obs
    }

    fn step(&mut self, actions: &[f32]) -> Vec<f32> {
        (0..N)
            .map(|i| {
                let (speed, heading) =
                    to_command([actions[2 * i], actions[2 * i + 1]], self.heading[i], 2.0);
                self.heading[i] = heading;
                self.vel[i] = Vec2f::new(heading.cos(), heading.sin()) * speed;
                self.pos[i] = self.pos[i] + self.vel[i] * 0.1;
                -self.pos[i].distance(self.goal[i]) / self.start_dist[i]
            })
            .collect()
    }

    fn mean_ratio(&self) -> f32 {
        (0..N)
            .map(|i| self.pos[i].distance(self.goal[i]) / self.start_dist[i])
            .sum::<f32>()
            / N as f32
    }
}

fn evaluate(actor: &Actor, enc: &ObsEncoder, seed: u64) -> f32 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut total = 0.0;
    let episodes = 10;
    for _ in 0..episodes {
        let mut f = Field::new(&mut rng);
        for _ in 0..STEPS {
            let a = actor.act(&f.observe(enc), N);
            f.step(&a);
        }
        total += f.mean_ratio();
    }
    total / episodes as f32
}

#[test]
fn actor_learns_to_reach_a_goal() {
    let map = MapInfo {
        width: 30.0,
        height: 20.0,
        rects: RVec::new(),
        circles: RVec::new(),
    };
    let enc = ObsEncoder::new(&map, &Params::default(), N as u32);
    let mut cfg = MaddpgConfig::new(OBS_DIM, 0, K_ALLIES);
    cfg.noise_decay_steps = 3_000;
    cfg.warmup = 100;
    let mut m = Maddpg::new(cfg, 11);
    let before = evaluate(&m.actor(), &enc, 999);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _episode in 0..200 {
        let mut f = Field::new(&mut rng);
        let mut obs = f.observe(&enc);
        for t in 0..STEPS {
            let a = m.explore(&obs, N);
            let rewards = f.step(&a);
            let next = f.observe(&enc);
            let last = t + 1 == STEPS;
            m.remember(TeamTransition {
                obs: obs.clone(),
                extra: Vec::new(),
                actions: a,
                rewards,
                acted: vec![true; N],
                done: vec![last; N],
                allies: vec![-1; N * K_ALLIES],
                next_obs: next.clone(),
                next_extra: Vec::new(),
                next_allies: vec![-1; N * K_ALLIES],
            });
            m.update();
            obs = next;
        }
    }
    let after = evaluate(&m.actor(), &enc, 999);
    eprintln!("mean final distance / start distance: before {before:.3}, after {after:.3}");
    assert!(
        after < 0.35,
        "the trained actor should end near its goal, got ratio {after:.3}"
    );
    assert!(
        after < 0.5 * before,
        "training should at least halve the ratio ({before:.3} → {after:.3})"
    );
}
