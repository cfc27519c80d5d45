//! The evolutionary core shared by `heuristic` and `heuristic-paper`: a population of candidate
//! moves (speed, heading), Gaussian mutation of the elite, annealed over a few generations.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Parameters of the evolutionary search (see the README for their reasons).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evolution {
    /// Candidates per generation.
    pub population: usize,
    /// Generations per step.
    pub generations: usize,
    /// Survivors kept unchanged into the next generation (elitism).
    pub elite: usize,
    /// Initial standard deviation of the heading mutation, rad.
    pub sigma_heading: f32,
    /// Initial standard deviation of the speed mutation, as a fraction of max speed.
    pub sigma_speed: f32,
    /// Factor applied to both deviations after each generation.
    pub anneal: f32,
    /// An enemy within this distance (and line of sight) puts the agent in evolutionary mode, m.
    pub reach: f32,
}

impl Default for Evolution {
    fn default() -> Self {
        Evolution {
            population: 24,
            generations: 6,
            elite: 4,
            sigma_heading: 0.6,
            sigma_speed: 0.35,
            anneal: 0.6,
            reach: 3.0,
        }
    }
}

/// Evolves candidate moves (speed, heading) and returns the fittest of the last generation.
///
/// The population (`pop`, reused scratch of (speed, heading, fitness)) starts with `seeds`,
/// topped up with uniform random moves (speed in [0, `vmax`], heading in [−π, π]) to
/// `ev.population`; each generation evaluates `fitness(speed, heading)`, sorts best first
/// (stable, so ties keep the earlier candidate), keeps `ev.elite` and replaces the others by
/// Gaussian mutations of the elite, the deviations multiplied by `ev.anneal` each generation.
/// All randomness comes from `rng`, so the result is reproducible.
pub fn evolve(
    rng: &mut ChaCha8Rng,
    pop: &mut Vec<(f32, f32, f32)>,
    ev: &Evolution,
    vmax: f32,
    seeds: &[(f32, f32)],
    mut fitness: impl FnMut(f32, f32) -> f32,
) -> (f32, f32) {
    pop.clear();
    for &(s, h) in seeds {
        pop.push((s, h, 0.0));
    }
    while pop.len() < ev.population {
        let s = rng.random::<f32>() * vmax;
        let h = (rng.random::<f32>() * 2.0 - 1.0) * std::f32::consts::PI;
        pop.push((s, h, 0.0));
    }
    let (mut sh, mut ss) = (ev.sigma_heading, ev.sigma_speed * vmax);
    for g in 0..ev.generations {
        for c in pop.iter_mut() {
            c.2 = fitness(c.0, c.1);
        }
        pop.sort_by(|x, y| y.2.total_cmp(&x.2));
        if g + 1 == ev.generations {
            break;
        }
        // Children of the elite replace the rest.
        for k in ev.elite..ev.population {
            let parent = pop[k % ev.elite];
            let ns = (parent.0 + gauss(rng) * ss).clamp(0.0, vmax);
            let nh = parent.1 + gauss(rng) * sh;
            pop[k] = (ns, nh, 0.0);
        }
        sh *= ev.anneal;
        ss *= ev.anneal;
    }
    (pop[0].0, pop[0].1)
}

/// A standard normal draw (Box–Muller), from the strategy's own stream.
pub fn gauss(rng: &mut ChaCha8Rng) -> f32 {
    let u1: f32 = rng.random::<f32>().max(1e-7);
    let u2: f32 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}
