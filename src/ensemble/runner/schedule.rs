//! Scheduling of batches over the worker threads.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::Result;
#[cfg(feature = "rayon")]
use crate::error::{Error, RunError};
use crate::integrate::sde::SdeScheme;
use crate::system::StochasticSystem;

use super::{Ensemble, Partial};

/// The smallest batch the [`Dispenser`] hands out near the end of a run (unless the
/// configured batch is smaller).
const MIN_TAIL_BATCH: u64 = 32;

/// Hands out consecutive path ranges to the workers: whole batches while plenty of paths
/// remain, then ranges that shrink with what is left (about `1/(2 × workers)` of it, at
/// least [`MIN_TAIL_BATCH`] paths), so that the workers finish at nearly the same time
/// (guided self-scheduling). Which ranges a worker gets never changes the numbers.
pub(super) struct Dispenser {
    next: AtomicU64,
    end: u64,
    batch: u64,
    workers: u64,
}

impl Dispenser {
    pub(super) fn new(start: u64, end: u64, batch: u64, workers: u64) -> Self {
        Self {
            next: AtomicU64::new(start),
            end,
            batch: batch.max(1),
            workers: workers.max(1),
        }
    }

    /// The next range of paths, or `None` once every path is taken.
    pub(super) fn claim(&self) -> Option<(u64, u64)> {
        let mut a = self.next.load(Ordering::Relaxed);
        loop {
            if a >= self.end {
                return None;
            }
            let left = self.end - a;
            let size = if self.workers == 1 {
                self.batch
            } else {
                left.div_ceil(2 * self.workers)
                    .clamp(MIN_TAIL_BATCH.min(self.batch), self.batch)
            }
            .min(left);
            match self
                .next
                .compare_exchange_weak(a, a + size, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return Some((a, a + size)),
                Err(now) => a = now,
            }
        }
    }

    /// Hand out nothing more (after an error).
    pub(super) fn stop(&self) {
        self.next.store(self.end, Ordering::Relaxed);
    }
}

impl<'a, S, Sch, const N: usize, const M: usize> Ensemble<'a, S, Sch, N, M>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
{
    /// One worker per thread, each claiming batches from a shared [`Dispenser`] until the
    /// paths run out, so a thread slowed down by anything else on the machine simply
    /// takes fewer batches; one accumulator per worker (memory `O(threads × grid ×
    /// observables²)`), merged at the end.
    #[cfg(feature = "rayon")]
    pub(super) fn execute<R, E, F, G>(
        &self,
        batch: u64,
        empty: &E,
        worker: &F,
        merge: &G,
    ) -> Result<Partial<N, R>>
    where
        R: Send,
        E: Fn() -> Result<Partial<N, R>> + Sync,
        F: Fn(&Dispenser) -> Result<Partial<N, R>> + Sync,
        G: Fn(Result<Partial<N, R>>, Result<Partial<N, R>>) -> Result<Partial<N, R>> + Sync,
    {
        use rayon::prelude::*;
        let c = &self.config;
        let work = || {
            let workers = rayon::current_num_threads().max(1);
            let dispenser = Dispenser::new(c.start, c.end, batch, workers as u64);
            (0..workers)
                .into_par_iter()
                .with_max_len(1)
                .map(|_| worker(&dispenser))
                .reduce(empty, merge)
        };
        match c.threads {
            Some(k) => rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .map_err(|_| Error::Run(RunError::ThreadsUnavailable { threads: k }))?
                .install(work),
            None => work(),
        }
    }

    #[cfg(not(feature = "rayon"))]
    pub(super) fn execute<R, E, F, G>(
        &self,
        batch: u64,
        _empty: &E,
        worker: &F,
        _merge: &G,
    ) -> Result<Partial<N, R>>
    where
        E: Fn() -> Result<Partial<N, R>>,
        F: Fn(&Dispenser) -> Result<Partial<N, R>>,
        G: Fn(Result<Partial<N, R>>, Result<Partial<N, R>>) -> Result<Partial<N, R>>,
    {
        let c = &self.config;
        worker(&Dispenser::new(c.start, c.end, batch, 1))
    }
}

#[cfg(test)]
mod tests {
    use super::{Dispenser, MIN_TAIL_BATCH};

    /// The claimed ranges tile `start..end` in order, none larger than the batch, and with
    /// several workers the tail shrinks (but not below the floor unless the batch is).
    #[test]
    fn dispenser_tiles_the_range_and_shrinks_the_tail() {
        for (start, end, batch, workers) in [
            (0, 2000, 256, 2),
            (7, 2000, 256, 1),
            (0, 5, 256, 4),
            (3, 100, 1, 2),
            (0, 1_000_000, 256, 8),
            (0, 1000, 13, 3),
        ] {
            let d = Dispenser::new(start, end, batch, workers);
            let mut at = start;
            let mut sizes = Vec::new();
            while let Some((a, b)) = d.claim() {
                assert_eq!(a, at);
                assert!(b > a && b - a <= batch);
                sizes.push(b - a);
                at = b;
            }
            assert_eq!(at, end);
            assert_eq!(d.claim(), None);
            let floor = MIN_TAIL_BATCH.min(batch);
            let (last, body) = sizes.split_last().unwrap();
            assert!(body.iter().all(|&s| s >= floor) && *last >= 1);
            if workers == 1 {
                assert!(body.iter().all(|&s| s == batch));
            }
        }
        let sizes: Vec<u64> = {
            let d = Dispenser::new(0, 2000, 256, 2);
            std::iter::from_fn(|| d.claim().map(|(a, b)| b - a)).collect()
        };
        assert_eq!(sizes[0], 256);
        assert_eq!(*sizes.iter().rev().nth(1).unwrap(), 32);
        let d = Dispenser::new(0, 100, 8, 2);
        d.stop();
        assert_eq!(d.claim(), None);
    }
}
