//! Learning sanity check for double DQN with action masking: a six-state chain.
//!
//! States 0..=5, one-hot observations, start in state 1. Action 0 steps left (state 0 is a wall),
//! action 1 steps right, action 2 would jump straight to the goal but is always masked. Reaching
//! state 5 ends the episode with reward +1; every other step costs 0.01. Episodes stop after 20
//! steps. After training, the greedy policy must step right in every non-terminal state (so the
//! goal is reached in 4 steps from the start) and never pick the masked action.

use learning::dqn::{Dqn, DqnConfig, DqnTransition};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STATES: usize = 6;
const MASK: [bool; 3] = [true, true, false];

fn obs(s: usize) -> Vec<f32> {
    let mut o = vec![0.0; STATES];
    o[s] = 1.0;
    o
}

fn step(s: usize, a: usize) -> (usize, f32, bool) {
    let n = match a {
        0 => s.saturating_sub(1),
        1 => s + 1,
        _ => STATES - 1,
    };
    if n == STATES - 1 {
        (n, 1.0, true)
    } else {
        (n, -0.01, false)
    }
}

#[test]
fn double_dqn_solves_the_chain() {
    let mut cfg = DqnConfig::new(STATES, 3);
    cfg.hidden = vec![32, 32];
    cfg.epsilon_decay_steps = 1_500;
    cfg.gamma = 0.9;
    cfg.tau = 0.05;
    let mut dqn = Dqn::new(cfg, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut masked_taken = 0;
    for _ in 0..150 {
        // Random starts in 0..=4 make every state visited.
        let mut s = rng.random_range(0..STATES - 1);
        for _ in 0..20 {
            let a = dqn.explore(&obs(s), &MASK).expect("an allowed action");
            if a == 2 {
                masked_taken += 1;
            }
            let (n, r, done) = step(s, a);
            dqn.remember(DqnTransition {
                obs: obs(s),
                action: a,
                reward: r,
                next_obs: obs(n),
                next_mask: MASK.to_vec(),
                done,
            });
            dqn.update();
            s = n;
            if done {
                break;
            }
        }
    }
    assert_eq!(masked_taken, 0, "a masked action was explored");
    for s in 0..STATES - 1 {
        let q = dqn.q_values(&obs(s));
        assert_eq!(dqn.act(&obs(s), &MASK), Some(1), "state {s}: Q = {q:?}");
    }
    // The greedy rollout from the start reaches the goal in exactly 4 steps.
    let mut s = 1;
    let mut steps = 0;
    while s != STATES - 1 && steps < 20 {
        s = step(s, dqn.act(&obs(s), &MASK).expect("allowed")).0;
        steps += 1;
    }
    assert_eq!(steps, 4);
}
