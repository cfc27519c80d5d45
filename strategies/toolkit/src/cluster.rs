//! Ward agglomerative clustering (kodama) with the number of clusters chosen by silhouette score
//! (paper §III-C, ref. pang2023cross).

use glam::Vec2;
use kodama::{Method, linkage};

/// A partition of points into clusters.
#[derive(Clone, Debug, PartialEq)]
pub struct Clustering {
    /// Cluster label of each input point, 0..centres.len().
    pub labels: Vec<usize>,
    /// Centre (mean, eq. 16) of each cluster.
    pub centres: Vec<Vec2>,
    /// Mean silhouette score of the chosen cut (0 where it is not defined: fewer than 3 points
    /// or a single tight cluster).
    pub silhouette: f32,
}

/// Points whose spread (largest distance to their mean) is below this form one cluster, m.
pub const TIGHT_SPREAD: f32 = 0.5;

/// Clusters `points` with Ward linkage and cuts the dendrogram at the number of clusters in
/// 2..=`max_clusters` with the highest mean silhouette. Fewer than 3 points, or points all within
/// [`TIGHT_SPREAD`] of their mean, give one cluster; no points give none.
pub fn ward_silhouette(points: &[Vec2], max_clusters: usize) -> Clustering {
    let n = points.len();
    if n == 0 {
        return Clustering {
            labels: Vec::new(),
            centres: Vec::new(),
            silhouette: 0.0,
        };
    }
    let mean = points.iter().copied().sum::<Vec2>() / n as f32;
    let spread = points.iter().map(|p| p.distance(mean)).fold(0.0, f32::max);
    let kmax = max_clusters.min(n - 1);
    if n < 3 || spread < TIGHT_SPREAD || kmax < 2 {
        return Clustering {
            labels: vec![0; n],
            centres: vec![mean],
            silhouette: 0.0,
        };
    }
    let mut dist = vec![0.0f32; n * n];
    let mut condensed = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in (i + 1)..n {
            let d = points[i].distance(points[j]);
            dist[i * n + j] = d;
            dist[j * n + i] = d;
            condensed.push(d);
        }
    }
    let dendrogram = linkage(&mut condensed, n, Method::Ward);
    let steps = dendrogram.steps();
    let mut best: Option<(f32, Vec<usize>, usize)> = None;
    for k in 2..=kmax {
        let (labels, count) = cut(n, steps, k);
        let s = silhouette(&dist, n, &labels, count);
        if best.as_ref().is_none_or(|(b, _, _)| s > *b) {
            best = Some((s, labels, count));
        }
    }
    let (score, labels, count) = best.expect("kmax >= 2");
    let mut sums = vec![Vec2::ZERO; count];
    let mut sizes = vec![0usize; count];
    for (p, &l) in points.iter().zip(&labels) {
        sums[l] += *p;
        sizes[l] += 1;
    }
    let centres = sums
        .iter()
        .zip(&sizes)
        .map(|(s, &c)| *s / c as f32)
        .collect();
    Clustering {
        labels,
        centres,
        silhouette: score,
    }
}

/// Labels (0..k, in order of first appearance) of the `n` observations after the first `n − k`
/// merges of a kodama dendrogram, and the number of clusters.
fn cut(n: usize, steps: &[kodama::Step<f32>], k: usize) -> (Vec<usize>, usize) {
    let mut parent: Vec<usize> = (0..(2 * n)).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (i, s) in steps.iter().take(n - k).enumerate() {
        let new = n + i;
        let a = find(&mut parent, s.cluster1);
        let b = find(&mut parent, s.cluster2);
        parent[a] = new;
        parent[b] = new;
    }
    let mut map = vec![usize::MAX; 2 * n];
    let mut labels = Vec::with_capacity(n);
    let mut next = 0;
    for j in 0..n {
        let r = find(&mut parent, j);
        if map[r] == usize::MAX {
            map[r] = next;
            next += 1;
        }
        labels.push(map[r]);
    }
    (labels, next)
}

/// Mean silhouette of a labelling over a full distance matrix (symmetric, as
/// [`ward_silhouette`] builds it); a point alone in its cluster scores 0 (the usual convention).
///
/// Each point's summed distance to each cluster is accumulated over that cluster's members in
/// ascending order, as a loop over the point's row would, but a member's whole row at a time
/// (the matrix is symmetric, so row j holds every point's distance to j): the same additions in
/// the same order, so the same bits, in contiguous slices the compiler vectorises.
pub fn silhouette(dist: &[f32], n: usize, labels: &[usize], count: usize) -> f32 {
    let mut sizes = vec![0usize; count];
    for &l in labels {
        sizes[l] += 1;
    }
    // sums[c * n + i]: Σ over members j of cluster c, ascending, of d(i, j).
    let mut sums = vec![0.0f32; count * n];
    for (j, &l) in labels.iter().enumerate() {
        let row = &dist[j * n..(j + 1) * n];
        for (s, &d) in sums[l * n..(l + 1) * n].iter_mut().zip(row) {
            *s += d;
        }
    }
    let mut total = 0.0f32;
    for (i, &li) in labels.iter().enumerate() {
        if sizes[li] <= 1 {
            continue;
        }
        let a = sums[li * n + i] / (sizes[li] - 1) as f32;
        let b = (0..count)
            .filter(|&c| c != li && sizes[c] > 0)
            .map(|c| sums[c * n + i] / sizes[c] as f32)
            .fold(f32::INFINITY, f32::min);
        let m = a.max(b);
        if m > 0.0 && b.is_finite() {
            total += (b - a) / m;
        }
    }
    total / n as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn blob(rng: &mut ChaCha8Rng, c: Vec2, r: f32, n: usize) -> Vec<Vec2> {
        (0..n)
            .map(|_| c + Vec2::new(rng.random_range(-r..r), rng.random_range(-r..r)))
            .collect()
    }

    #[test]
    fn three_separated_blobs_give_three_clusters_at_their_centres() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let cs = [
            Vec2::new(3.0, 3.0),
            Vec2::new(20.0, 5.0),
            Vec2::new(12.0, 17.0),
        ];
        let mut pts = Vec::new();
        for c in cs {
            pts.extend(blob(&mut rng, c, 0.8, 15));
        }
        let cl = ward_silhouette(&pts, 8);
        assert_eq!(cl.centres.len(), 3, "{cl:?}");
        for c in cs {
            let near = cl
                .centres
                .iter()
                .map(|x| x.distance(c))
                .fold(f32::INFINITY, f32::min);
            assert!(near < 0.4, "{c} vs {:?}", cl.centres);
        }
        // Points of one blob share a label, blobs differ.
        for b in 0..3 {
            let l = cl.labels[b * 15];
            assert!(cl.labels[b * 15..(b + 1) * 15].iter().all(|&x| x == l));
        }
        assert!(cl.silhouette > 0.8, "{}", cl.silhouette);
    }

    #[test]
    fn two_blobs_give_two_even_with_room_for_more() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut pts = blob(&mut rng, Vec2::new(5.0, 10.0), 1.0, 20);
        pts.extend(blob(&mut rng, Vec2::new(25.0, 10.0), 1.0, 20));
        let cl = ward_silhouette(&pts, 10);
        assert_eq!(cl.centres.len(), 2);
        assert!(
            cl.centres
                .iter()
                .any(|c| c.distance(Vec2::new(5.0, 10.0)) < 0.5)
        );
        assert!(
            cl.centres
                .iter()
                .any(|c| c.distance(Vec2::new(25.0, 10.0)) < 0.5)
        );
    }

    #[test]
    fn hand_computed_cut_and_silhouette() {
        // Four points on a line: {0, 1} and {10, 11}. Silhouette of that cut, by hand:
        // point 0: a = 1, b = (10 + 11)/2 = 10.5, s = 9.5/10.5; point 1: a = 1, b = 9.5, s = 8.5/9.5;
        // symmetric for the other pair.
        let pts = [0.0, 1.0, 10.0, 11.0].map(|x| Vec2::new(x, 0.0));
        let cl = ward_silhouette(&pts, 3);
        assert_eq!(cl.labels, vec![0, 0, 1, 1]);
        let want = (9.5 / 10.5 + 8.5 / 9.5) / 2.0;
        assert!((cl.silhouette - want).abs() < 1e-5, "{}", cl.silhouette);
        assert_eq!(cl.centres, vec![Vec2::new(0.5, 0.0), Vec2::new(10.5, 0.0)]);
    }

    /// The row-by-row silhouette (each point's row scattered into per-cluster sums), the
    /// definition [`silhouette`] must reproduce bit for bit.
    fn silhouette_by_rows(dist: &[f32], n: usize, labels: &[usize], count: usize) -> f32 {
        let mut sizes = vec![0usize; count];
        for &l in labels {
            sizes[l] += 1;
        }
        let mut sums = vec![0.0f32; count];
        let mut total = 0.0f32;
        for i in 0..n {
            sums.iter_mut().for_each(|s| *s = 0.0);
            for (j, &d) in dist[i * n..(i + 1) * n].iter().enumerate() {
                sums[labels[j]] += d;
            }
            let li = labels[i];
            if sizes[li] <= 1 {
                continue;
            }
            let a = sums[li] / (sizes[li] - 1) as f32;
            let b = (0..count)
                .filter(|&c| c != li && sizes[c] > 0)
                .map(|c| sums[c] / sizes[c] as f32)
                .fold(f32::INFINITY, f32::min);
            let m = a.max(b);
            if m > 0.0 && b.is_finite() {
                total += (b - a) / m;
            }
        }
        total / n as f32
    }

    #[test]
    fn silhouette_equals_the_row_by_row_definition_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for trial in 0..300 {
            let n = rng.random_range(3..120);
            let count = rng.random_range(1..13).min(n);
            let pts: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(rng.random_range(0.0..30.0), rng.random_range(0.0..20.0)))
                .collect();
            let mut dist = vec![0.0f32; n * n];
            for i in 0..n {
                for j in (i + 1)..n {
                    let d = pts[i].distance(pts[j]);
                    dist[i * n + j] = d;
                    dist[j * n + i] = d;
                }
            }
            let labels: Vec<usize> = (0..n).map(|_| rng.random_range(0..count)).collect();
            let (fast, slow) = (
                silhouette(&dist, n, &labels, count),
                silhouette_by_rows(&dist, n, &labels, count),
            );
            assert_eq!(
                fast.to_bits(),
                slow.to_bits(),
                "trial {trial}: {fast} vs {slow}"
            );
        }
    }

    #[test]
    fn degenerate_inputs() {
        assert!(ward_silhouette(&[], 5).centres.is_empty());
        let one = ward_silhouette(&[Vec2::new(1.0, 2.0)], 5);
        assert_eq!(one.centres, vec![Vec2::new(1.0, 2.0)]);
        // Ten copies of one point (a standing enemy): one cluster at it.
        let same = vec![Vec2::new(4.0, 4.0); 10];
        let cl = ward_silhouette(&same, 5);
        assert_eq!(cl.centres, vec![Vec2::new(4.0, 4.0)]);
        assert!(cl.centres.iter().all(|c| c.is_finite()));
    }

    #[test]
    fn standing_enemies_each_get_their_cluster() {
        // Three standing enemies, T_p = 10 identical predictions each.
        let es = [
            Vec2::new(24.0, 3.0),
            Vec2::new(26.0, 10.0),
            Vec2::new(23.0, 16.0),
        ];
        let pts: Vec<Vec2> = es
            .iter()
            .flat_map(|&e| std::iter::repeat_n(e, 10))
            .collect();
        let cl = ward_silhouette(&pts, 9);
        assert_eq!(cl.centres.len(), 3);
        for e in es {
            assert!(cl.centres.contains(&e));
        }
        assert!((cl.silhouette - 1.0).abs() < 1e-6);
    }
}
