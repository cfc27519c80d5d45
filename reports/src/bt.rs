//! Bradley–Terry ratings on the Elo scale, fitted by the MM algorithm (Hunter 2004), with
//! normal-approximation confidence intervals from the Fisher information.
//!
//! The data are paired: each observation is one instance played twice with colours swapped, and
//! its score is the mean of the two match scores (win 1, draw ½, loss 0), so the colour
//! advantage cancels within the pair. The model is `P(i beats j) = πᵢ / (πᵢ + πⱼ)`; ratings are
//! `400 · log10 πᵢ`, centred so that their mean is 0. A difference of 400 points means 10:1 odds.

/// Scores and counts between `k` players: `score[i][j]` is the total score of `i` against `j`
/// over `count[i][j] = count[j][i]` observations, so `score[i][j] + score[j][i] = count[i][j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// Total score of row against column.
    pub score: Vec<Vec<f64>>,
    /// Observations between row and column.
    pub count: Vec<Vec<f64>>,
}

impl Results {
    /// No results between `k` players.
    pub fn new(k: usize) -> Results {
        Results {
            score: vec![vec![0.0; k]; k],
            count: vec![vec![0.0; k]; k],
        }
    }

    /// Adds one observation of `i` against `j` where `i` scored `s ∈ [0, 1]`.
    pub fn add(&mut self, i: usize, j: usize, s: f64) {
        self.score[i][j] += s;
        self.score[j][i] += 1.0 - s;
        self.count[i][j] += 1.0;
        self.count[j][i] += 1.0;
    }

    /// Players.
    pub fn len(&self) -> usize {
        self.score.len()
    }

    /// Whether there are no players.
    pub fn is_empty(&self) -> bool {
        self.score.is_empty()
    }
}

/// One player's fitted rating.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rating {
    /// Elo-scale rating (mean of all players 0).
    pub elo: f64,
    /// Standard error on the Elo scale (NaN if the comparison graph is not connected).
    pub se: f64,
    /// Lower end of the 95 % interval.
    pub lo: f64,
    /// Upper end of the 95 % interval.
    pub hi: f64,
}

/// Elo points per natural-log unit of strength.
pub const ELO_PER_NAT: f64 = 400.0 / std::f64::consts::LN_10;

/// Fits the model. `prior_draws` adds that many drawn observations between every pair that
/// met, which keeps a perfect record finite (use 0 for the plain maximum-likelihood fit).
pub fn fit(results: &Results, prior_draws: f64) -> Vec<Rating> {
    let k = results.len();
    if k == 0 {
        return Vec::new();
    }
    let mut w = results.score.clone();
    let mut n = results.count.clone();
    for i in 0..k {
        for j in 0..k {
            if i != j && n[i][j] > 0.0 {
                w[i][j] += prior_draws / 2.0;
                n[i][j] += prior_draws;
            }
        }
    }
    let wins: Vec<f64> = (0..k).map(|i| (0..k).map(|j| w[i][j]).sum()).collect();
    let mut pi = vec![1.0f64; k];
    for _ in 0..100_000 {
        let mut next = vec![0.0; k];
        for i in 0..k {
            let denom: f64 = (0..k)
                .filter(|&j| j != i && n[i][j] > 0.0)
                .map(|j| n[i][j] / (pi[i] + pi[j]))
                .sum();
            next[i] = if denom > 0.0 { wins[i] / denom } else { pi[i] };
            next[i] = next[i].max(1e-300);
        }
        let log_mean = next.iter().map(|p| p.ln()).sum::<f64>() / k as f64;
        for p in &mut next {
            *p /= log_mean.exp();
        }
        let change = pi
            .iter()
            .zip(&next)
            .map(|(a, b)| (a.ln() - b.ln()).abs())
            .fold(0.0, f64::max);
        pi = next;
        if change < 1e-12 {
            break;
        }
    }
    let theta: Vec<f64> = pi.iter().map(|p| p.ln()).collect();
    let cov = covariance(&theta, &n);
    theta
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let se = cov
                .as_ref()
                .map(|c| c[i][i].max(0.0).sqrt() * ELO_PER_NAT)
                .unwrap_or(f64::NAN);
            let elo = t * ELO_PER_NAT;
            Rating {
                elo,
                se,
                lo: elo - crate::stats::Z95 * se,
                hi: elo + crate::stats::Z95 * se,
            }
        })
        .collect()
}

/// The expected score of a player rated `diff` Elo points above its opponent.
pub fn expected_score(diff: f64) -> f64 {
    1.0 / (1.0 + 10f64.powf(-diff / 400.0))
}

/// Covariance of θ under the sum-zero constraint: the pseudo-inverse of the Fisher information,
/// `(I + J/k)⁻¹ − J/k` (valid when the comparison graph is connected).
fn covariance(theta: &[f64], n: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let k = theta.len();
    let mut info = vec![vec![0.0; k]; k];
    for i in 0..k {
        for j in 0..k {
            if i != j && n[i][j] > 0.0 {
                let p = 1.0 / (1.0 + (theta[j] - theta[i]).exp());
                let v = n[i][j] * p * (1.0 - p);
                info[i][j] -= v;
                info[i][i] += v;
            }
        }
    }
    let jk = 1.0 / k as f64;
    for row in &mut info {
        for v in row.iter_mut() {
            *v += jk;
        }
    }
    let mut inv = invert(info)?;
    for row in &mut inv {
        for v in row.iter_mut() {
            *v -= jk;
        }
    }
    Some(inv)
}

/// Gauss–Jordan inverse with partial pivoting; `None` if singular.
fn invert(mut a: Vec<Vec<f64>>) -> Option<Vec<Vec<f64>>> {
    let k = a.len();
    let mut inv: Vec<Vec<f64>> = (0..k)
        .map(|i| (0..k).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for col in 0..k {
        let pivot = (col..k).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for j in 0..k {
            a[col][j] /= d;
            inv[col][j] /= d;
        }
        for r in 0..k {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for j in 0..k {
                        a[r][j] -= f * a[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected results of known strengths: the fit must give them back.
    #[test]
    fn recovers_known_strengths_from_expected_matrix() {
        let truth = [-150.0, 0.0, 50.0, 100.0];
        let mean = truth.iter().sum::<f64>() / 4.0;
        let mut r = Results::new(4);
        for i in 0..4 {
            for j in 0..4 {
                if i < j {
                    let p = expected_score(truth[i] - truth[j]);
                    r.score[i][j] = 1000.0 * p;
                    r.score[j][i] = 1000.0 * (1.0 - p);
                    r.count[i][j] = 1000.0;
                    r.count[j][i] = 1000.0;
                }
            }
        }
        let fit = fit(&r, 0.0);
        for (f, t) in fit.iter().zip(truth) {
            assert!(
                (f.elo - (t - mean)).abs() < 1e-6,
                "{} vs {}",
                f.elo,
                t - mean
            );
            assert!(f.se > 0.0 && f.se < 20.0, "{}", f.se);
            assert!(f.lo < f.elo && f.elo < f.hi);
        }
    }

    /// Random games drawn from known strengths: the truth lies within the intervals.
    #[test]
    fn sampled_games_land_inside_the_intervals() {
        let truth = [-200.0, -50.0, 0.0, 250.0];
        let mean = truth.iter().sum::<f64>() / 4.0;
        let mut r = Results::new(4);
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..4 {
            for j in (i + 1)..4 {
                let p = expected_score(truth[i] - truth[j]);
                for _ in 0..400 {
                    r.add(i, j, f64::from(u8::from(uniform() < p)));
                }
            }
        }
        let fit = fit(&r, 0.0);
        for (f, t) in fit.iter().zip(truth) {
            let t = t - mean;
            assert!(
                f.lo - 10.0 < t && t < f.hi + 10.0,
                "{t} not in [{}, {}]",
                f.lo,
                f.hi
            );
        }
        assert!(fit[3].elo > fit[2].elo && fit[2].elo > fit[0].elo);
    }

    #[test]
    fn perfect_record_stays_finite_with_prior() {
        let mut r = Results::new(2);
        for _ in 0..10 {
            r.add(0, 1, 1.0);
        }
        let fit = fit(&r, 1.0);
        assert!(fit[0].elo.is_finite() && fit[0].elo > 100.0, "{:?}", fit);
        assert!((fit[0].elo + fit[1].elo).abs() < 1e-9);
    }
}
