//! One network's update chain as pool tasks: job lists run in the order they are pushed, one list
//! at a time, on whichever thread of the pool is free, without any thread blocking.
//!
//! The parallel rollouts ([`crate::rollout`]) split each episode's record into one job list per
//! layer; each layer's lists must run in episode order, but nothing ties the lower layer's list
//! of an episode to the upper layer's. With a [`Chain`] per layer the lower layer can start on
//! episode i + 1 while the upper one is still on episode i (and the other way round), and a
//! thread that has nothing of its layer to do plays the rollouts still waiting; the networks are
//! those of the sequential replay, since each one still takes its own lists in order.

use std::collections::VecDeque;
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Locks `m`, a poisoned lock included (a panicking task ends the run through its scope anyway,
/// or, for a rollout, as the error its slot holds).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// What a chain has still to run, and what it has run.
struct Queue<J> {
    lists: VecDeque<Vec<J>>,
    running: bool,
    /// The losses of the imitation steps run so far, in order.
    losses: Vec<f32>,
}

/// The update chain of one network `N` taking jobs `J`: `run` applies a job and returns the loss
/// of an imitation step (`None` for any other job).
pub(crate) struct Chain<'n, N, J> {
    net: Mutex<&'n mut N>,
    queue: Mutex<Queue<J>>,
    run: fn(&mut N, J) -> Option<f32>,
}

impl<'n, N: Send, J: Send> Chain<'n, N, J> {
    /// A chain over `net`.
    pub(crate) fn new(net: &'n mut N, run: fn(&mut N, J) -> Option<f32>) -> Self {
        Self {
            net: Mutex::new(net),
            queue: Mutex::new(Queue {
                lists: VecDeque::new(),
                running: false,
                losses: Vec::new(),
            }),
            run,
        }
    }

    /// Queues `list` after the lists pushed before it, starting a task on `scope` to run the
    /// queue unless one is running it. The scope returns once the queue is empty.
    pub(crate) fn push<'s>(&'s self, scope: &rayon::ScopeFifo<'s>, list: Vec<J>)
    where
        'n: 's,
    {
        let mut q = lock(&self.queue);
        q.lists.push_back(list);
        if !q.running {
            q.running = true;
            scope.spawn_fifo(move |_| self.drain());
        }
    }

    /// Runs the queued lists until none is left.
    fn drain(&self) {
        loop {
            let list = {
                let mut q = lock(&self.queue);
                match q.lists.pop_front() {
                    Some(next) => next,
                    None => {
                        q.running = false;
                        return;
                    }
                }
            };
            let mut net = lock(&self.net);
            let losses: Vec<f32> = list
                .into_iter()
                .filter_map(|job| (self.run)(&mut net, job))
                .collect();
            drop(net);
            lock(&self.queue).losses.extend(losses);
        }
    }

    /// The losses of the imitation steps run since the last call, in order.
    pub(crate) fn take_losses(&self) -> Vec<f32> {
        std::mem::take(&mut lock(&self.queue).losses)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lists of two chains run in push order on each chain, whatever the pool's size, and
    /// their losses come back in that order.
    #[test]
    fn each_chain_runs_its_lists_in_order() {
        fn run(net: &mut Vec<u32>, job: u32) -> Option<f32> {
            net.push(job);
            job.is_multiple_of(2).then_some(job as f32)
        }
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let (la, lb) = {
                let ca = Chain::new(&mut a, run);
                let cb = Chain::new(&mut b, run);
                // The scope returns once every task spawned on it, the chains' included, is done.
                pool.scope_fifo(|s| {
                    for i in 0..50u32 {
                        ca.push(s, vec![3 * i, 3 * i + 1, 3 * i + 2]);
                        cb.push(s, vec![i]);
                    }
                });
                (ca.take_losses(), cb.take_losses())
            };
            assert_eq!(a, (0..150).collect::<Vec<_>>(), "{threads} threads");
            assert_eq!(b, (0..50).collect::<Vec<_>>());
            let even = |v: &[u32]| {
                v.iter()
                    .filter(|&&j| j.is_multiple_of(2))
                    .map(|&j| j as f32)
                    .collect::<Vec<_>>()
            };
            assert_eq!(la, even(&a));
            assert_eq!(lb, even(&b));
        }
    }
}
