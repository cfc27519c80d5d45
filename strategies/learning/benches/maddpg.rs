//! Cost of the learning machinery on its own: one MADDPG update (critic + actor + polyak, batch
//! 64, V9-shaped team transitions with the DRL critic features) and one batched actor forward
//! pass for a team of 9 and of 18 agents.

use criterion::{Criterion, criterion_group, criterion_main};
use learning::drl::EXTRA_DIM;
use learning::maddpg::{Maddpg, MaddpgConfig, TeamTransition};
use learning::obs::{K_ALLIES, OBS_DIM};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 9;

fn transition(rng: &mut ChaCha8Rng) -> TeamTransition {
    let mut v = |len: usize| {
        (0..len)
            .map(|_| rng.random_range(-1.0f32..1.0))
            .collect::<Vec<_>>()
    };
    let obs = v(N * OBS_DIM);
    let extra = v(N * EXTRA_DIM);
    let actions = v(N * 2);
    let rewards = v(N);
    let next_obs = v(N * OBS_DIM);
    let next_extra = v(N * EXTRA_DIM);
    let allies: Vec<i32> = (0..N * K_ALLIES)
        .map(|i| ((i / K_ALLIES + 1 + i % K_ALLIES) % N) as i32)
        .collect();
    TeamTransition {
        obs,
        extra,
        actions,
        rewards,
        acted: vec![true; N],
        done: vec![false; N],
        allies: allies.clone(),
        next_obs,
        next_extra,
        next_allies: allies,
    }
}

fn bench(c: &mut Criterion) {
    let mut cfg = MaddpgConfig::new(OBS_DIM, EXTRA_DIM, K_ALLIES);
    cfg.warmup = 1;
    let mut m = Maddpg::new(cfg, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..500 {
        m.remember(transition(&mut rng));
    }
    c.bench_function("maddpg_update/V9_batch64", |b| {
        b.iter(|| std::hint::black_box(m.update()))
    });
    let actor = m.actor();
    for n in [9usize, 18] {
        let obs: Vec<f32> = (0..n * OBS_DIM).map(|i| (i as f32 * 0.01).sin()).collect();
        c.bench_function(&format!("actor_forward/{n}_agents"), |b| {
            b.iter(|| std::hint::black_box(actor.act(&obs, n)))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
