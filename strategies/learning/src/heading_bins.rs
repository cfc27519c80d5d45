//! The binned heading head: an actor whose heading output is a distribution over bins.
//!
//! The continuous actor ([`crate::action`]) regresses its heading output u₁ onto the teacher's
//! with a loss periodic in 2. A teacher that picks between two good moves — past an enemy's left
//! flank or its right, the choice its search's noise decides — then teaches the circular mean of
//! the two, straight into the enemy's sector. A binned actor instead ends in `1 + B` outputs: the
//! first is the speed (tanh, as u₀), the other `B` are the logits of B equal bins of u₁ over
//! [−1, 1) (bin k centred at −1 + (2k + 1)/B; u₁ = ±1 is the same heading, so the bins wrap). It
//! is trained by cross-entropy onto a soft label (a wrapped Gaussian of [`LABEL_SIGMA_BINS`]
//! bins round the teacher's u₁, so that neighbouring bins share the label's mass), and plays the
//! mode: the most likely bin, refined by the probability-weighted mean offset of it and its two
//! neighbours. The result is the same two outputs `(u₀, u₁)` the continuous actor gives, so
//! everything after the actor is unchanged.
//!
//! A network says which head it has by its output width ([`bins_of`]): [`crate::action::ACTION_DIM`]
//! is the continuous actor, `1 + B` with B in [`MIN_BINS`]…[`MAX_BINS`] a binned one. A binned
//! actor learns by imitation only (its mode is not differentiable: MADDPG's actor step skips it).

use crate::action::ACTION_DIM;

/// Fewest heading bins a binned actor may have.
pub const MIN_BINS: usize = 4;
/// Most heading bins a binned actor may have.
pub const MAX_BINS: usize = 360;
/// Standard deviation of the soft label, in bins.
pub const LABEL_SIGMA_BINS: f32 = 0.75;

/// Actor output width for `bins` heading bins (`0`: the continuous actor).
pub fn outputs(bins: usize) -> usize {
    if bins == 0 { ACTION_DIM } else { 1 + bins }
}

/// The heading bins of an actor with `outputs` outputs: `Some(0)` for the continuous actor,
/// `Some(B)` for a binned one, `None` for a width that is neither.
pub fn bins_of(outputs: usize) -> Option<usize> {
    if outputs == ACTION_DIM {
        Some(0)
    } else {
        let b = outputs.checked_sub(1)?;
        (MIN_BINS..=MAX_BINS).contains(&b).then_some(b)
    }
}

/// Centre of bin `k` of `bins`, in u₁.
pub fn centre(k: usize, bins: usize) -> f32 {
    -1.0 + (2 * k + 1) as f32 / bins as f32
}

/// Wraps `u` (a heading in units of π) into [−1, 1).
fn wrap_unit(u: f32) -> f32 {
    (u + 1.0).rem_euclid(2.0) - 1.0
}

/// The soft label of u₁ = `u1` over `bins` bins (a wrapped Gaussian of [`LABEL_SIGMA_BINS`]
/// bins, summing to 1), written into `out` (length `bins`).
pub fn soft_label(u1: f32, bins: usize, out: &mut [f32]) {
    let b = bins as f32;
    // Position of u1 in bin units, 0 … B (bin k covers [k, k + 1)).
    let x = (wrap_unit(u1) + 1.0) * 0.5 * b;
    let mut sum = 0.0;
    for (k, o) in out.iter_mut().enumerate().take(bins) {
        let c = k as f32 + 0.5;
        let mut d = (x - c).abs() % b;
        d = d.min(b - d);
        let w = (-0.5 * (d / LABEL_SIGMA_BINS).powi(2)).exp();
        *o = w;
        sum += w;
    }
    for o in out.iter_mut().take(bins) {
        *o /= sum.max(f32::MIN_POSITIVE);
    }
}

/// The actions `(u₀, u₁)` of `n` rows of raw binned-actor outputs (`1 + bins` each, row by row):
/// u₀ = tanh of the first, u₁ the mode of the heading logits, refined by the probability-weighted
/// offset of the most likely bin and its two neighbours (wrapped).
pub fn decode(raw: &[f32], n: usize, bins: usize) -> Vec<f32> {
    let w = 1 + bins;
    let mut out = Vec::with_capacity(n * ACTION_DIM);
    for r in 0..n {
        let row = &raw[r * w..(r + 1) * w];
        out.push(row[0].tanh());
        let logits = &row[1..];
        let (k, &top) = logits
            .iter()
            .enumerate()
            .fold((0, &f32::NEG_INFINITY), |best, (i, l)| {
                if *l > *best.1 { (i, l) } else { best }
            });
        let p = |i: usize| (logits[i] - top).exp();
        let (lo, hi) = ((k + bins - 1) % bins, (k + 1) % bins);
        let (pl, p0, ph) = (p(lo), p(k), p(hi));
        let offset = (ph - pl) / (pl + p0 + ph);
        out.push(wrap_unit(centre(k, bins) + offset * 2.0 / bins as f32));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_say_the_head() {
        assert_eq!(bins_of(ACTION_DIM), Some(0));
        assert_eq!(bins_of(outputs(32)), Some(32));
        assert_eq!(bins_of(3), None);
        assert_eq!(bins_of(1), None);
        assert_eq!(outputs(0), ACTION_DIM);
    }

    #[test]
    fn the_label_peaks_at_the_teachers_bin_and_wraps() {
        let mut l = vec![0.0; 16];
        soft_label(centre(5, 16), 16, &mut l);
        let k = (0..16).max_by(|&a, &b| l[a].total_cmp(&l[b])).unwrap();
        assert_eq!(k, 5);
        assert!((l.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        assert!((l[4] - l[6]).abs() < 1e-6);
        // u1 = 1 − tiny is next to bin 0 across the wrap.
        soft_label(0.999, 16, &mut l);
        assert!(l[0] > 0.2 && l[15] > 0.2 && l[8] < 1e-6);
    }

    #[test]
    fn decoding_plays_the_mode_not_the_mean() {
        let bins = 16;
        // Two equal modes at bins 3 and 12 (left and right flank): the continuous mean would be
        // between them; the decoded heading is one of the two, never the middle.
        let mut raw = vec![0.3; 1 + bins];
        raw[1..].fill(-10.0);
        raw[1 + 3] = 5.0;
        raw[1 + 12] = 4.9;
        let a = decode(&raw, 1, bins);
        assert!((a[0] - 0.3f32.tanh()).abs() < 1e-6);
        assert!((a[1] - centre(3, bins)).abs() < 1e-3);
        // A label decodes back to its own u1 within a fraction of a bin.
        for u in [-0.97f32, -0.4, 0.0, 0.33, 0.99] {
            let mut l = vec![0.0; bins];
            soft_label(u, bins, &mut l);
            let mut raw = vec![0.0];
            raw.extend(l.iter().map(|p| p.max(1e-12).ln()));
            let got = decode(&raw, 1, bins)[1];
            let mut d = (got - u).abs();
            d = d.min(2.0 - d);
            assert!(d < 0.5 * 2.0 / bins as f32, "u1 {u} decoded {got}");
        }
    }
}
