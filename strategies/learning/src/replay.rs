//! A fixed-capacity ring replay buffer (SPEC §8: 1e5 transitions) with seeded uniform sampling.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Holds the last `capacity` items pushed; the oldest is overwritten first.
#[derive(Clone, Debug)]
pub struct Replay<T> {
    items: Vec<T>,
    capacity: usize,
    next: usize,
}

impl<T> Replay<T> {
    /// An empty buffer holding at most `capacity` items (at least one).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            items: Vec::with_capacity(capacity.min(1 << 16)),
            capacity,
            next: 0,
        }
    }

    /// Adds an item, replacing the oldest once full.
    pub fn push(&mut self, item: T) {
        if self.items.len() < self.capacity {
            self.items.push(item);
        } else {
            self.items[self.next] = item;
        }
        self.next = (self.next + 1) % self.capacity;
    }

    /// Items held.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether it holds nothing.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Most items it holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The `i`-th item held (storage order, not age order).
    pub fn get(&self, i: usize) -> &T {
        &self.items[i]
    }

    /// `count` indices drawn uniformly with replacement; empty when the buffer is.
    pub fn sample_indices(&self, rng: &mut ChaCha8Rng, count: usize) -> Vec<usize> {
        if self.items.is_empty() {
            return Vec::new();
        }
        (0..count)
            .map(|_| rng.random_range(0..self.items.len()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ring_overwrites_the_oldest() {
        let mut r = Replay::new(3);
        for i in 0..5 {
            r.push(i);
        }
        assert_eq!(r.len(), 3);
        let mut held: Vec<i32> = (0..3).map(|i| *r.get(i)).collect();
        held.sort();
        assert_eq!(held, vec![2, 3, 4]);
    }

    #[test]
    fn sampling_is_seeded_and_in_range() {
        let mut r = Replay::new(100);
        for i in 0..10 {
            r.push(i);
        }
        let a = r.sample_indices(&mut ChaCha8Rng::seed_from_u64(3), 64);
        let b = r.sample_indices(&mut ChaCha8Rng::seed_from_u64(3), 64);
        assert_eq!(a, b);
        assert!(a.iter().all(|&i| i < 10));
        assert!(
            Replay::<u8>::new(4)
                .sample_indices(&mut ChaCha8Rng::seed_from_u64(0), 4)
                .is_empty()
        );
    }
}
