//! A sequential probability ratio test for "is A better than B" from paired scores.
//!
//! Each observation is the score of A in one colour-swapped pair (mean of two match scores,
//! so one of 0, ¼, ½, ¾, 1). H0: A is `elo0` points better than B; H1: `elo1` points better
//! (`elo1 > elo0`). The log-likelihood ratio uses the normal approximation of the generalised
//! SPRT (the one used by chess-engine testing): `LLR = n (s1 − s0)(2 x̄ − s0 − s1) / (2 v)`,
//! with `x̄` and `v` the sample mean and variance of the scores and `s0`, `s1` the expected
//! scores under H0 and H1. Stop when the LLR leaves `[ln(β/(1−α)), ln((1−β)/α)]`.

use crate::bt::expected_score;

/// The hypotheses and error rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SprtSpec {
    /// Elo difference under H0.
    pub elo0: f64,
    /// Elo difference under H1.
    pub elo1: f64,
    /// False-positive rate (accepting H1 when H0 holds).
    pub alpha: f64,
    /// False-negative rate.
    pub beta: f64,
}

impl Default for SprtSpec {
    /// H0: no better (0 Elo), H1: 50 Elo better, α = β = 0.05.
    fn default() -> Self {
        SprtSpec {
            elo0: 0.0,
            elo1: 50.0,
            alpha: 0.05,
            beta: 0.05,
        }
    }
}

/// What the test says so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The LLR crossed the upper bound: A is better (H1).
    AcceptH1,
    /// The LLR crossed the lower bound: A is not better (H0).
    AcceptH0,
    /// Keep playing.
    Continue,
}

impl Verdict {
    /// A short description.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::AcceptH1 => "A better (H1)",
            Verdict::AcceptH0 => "not better (H0)",
            Verdict::Continue => "undecided",
        }
    }
}

/// The state of the test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sprt {
    /// Observations.
    pub n: usize,
    /// Log-likelihood ratio.
    pub llr: f64,
    /// Lower bound `ln(β/(1−α))`.
    pub lower: f64,
    /// Upper bound `ln((1−β)/α)`.
    pub upper: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// Smallest variance used, so that identical scores (e.g. every pair won) give a finite LLR.
pub const MIN_VARIANCE: f64 = 1e-3;

/// Runs the test on A's pair scores.
pub fn sprt(scores: &[f64], spec: SprtSpec) -> Sprt {
    let lower = (spec.beta / (1.0 - spec.alpha)).ln();
    let upper = ((1.0 - spec.beta) / spec.alpha).ln();
    let n = scores.len();
    if n == 0 {
        return Sprt {
            n,
            llr: 0.0,
            lower,
            upper,
            verdict: Verdict::Continue,
        };
    }
    let nf = n as f64;
    let mean = scores.iter().sum::<f64>() / nf;
    let var = (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / nf).max(MIN_VARIANCE);
    let (s0, s1) = (expected_score(spec.elo0), expected_score(spec.elo1));
    let llr = nf * (s1 - s0) * (2.0 * mean - s0 - s1) / (2.0 * var);
    let verdict = if llr >= upper {
        Verdict::AcceptH1
    } else if llr <= lower {
        Verdict::AcceptH0
    } else {
        Verdict::Continue
    };
    Sprt {
        n,
        llr,
        lower,
        upper,
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_walds() {
        let s = sprt(&[], SprtSpec::default());
        assert!((s.upper - (0.95f64 / 0.05).ln()).abs() < 1e-12);
        assert!((s.lower + (0.95f64 / 0.05).ln()).abs() < 1e-12);
        assert_eq!(s.verdict, Verdict::Continue);
    }

    #[test]
    fn clear_cases_decide_and_balanced_ones_do_not() {
        let strong = vec![1.0, 0.75, 1.0, 1.0, 0.5, 1.0, 0.75, 1.0, 1.0, 1.0];
        assert_eq!(
            sprt(&strong, SprtSpec::default()).verdict,
            Verdict::AcceptH1
        );
        let weak: Vec<f64> = strong.iter().map(|s| 1.0 - s).collect();
        assert_eq!(sprt(&weak, SprtSpec::default()).verdict, Verdict::AcceptH0);
        let even = vec![0.5, 0.25, 0.75, 0.5];
        let s = sprt(&even, SprtSpec::default());
        assert_eq!(s.verdict, Verdict::Continue, "{s:?}");
        // The LLR for a mean score halfway between s0 and s1 is zero.
        let mid = (expected_score(0.0) + expected_score(50.0)) / 2.0;
        let s = sprt(&[mid - 0.1, mid + 0.1], SprtSpec::default());
        assert!(s.llr.abs() < 1e-9, "{s:?}");
    }
}
