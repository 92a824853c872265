//! Ensembles over MPI (feature `mpi`): every process (rank) of a communicator runs its
//! contiguous range of the ensemble's paths, and the exact accumulators are reduced to
//! rank 0 and sent back to every rank.
//!
//! The statistics are exact sums ([`super::ExactSum`]), so the result is bit-identical to
//! one process's [`Ensemble::run`] for any number of ranks, more ranks than paths
//! included (the ranks without paths contribute nothing), whatever the order of the
//! merges.
//!
//! Every rank takes part in every collective whatever happens, so no rank is left
//! waiting:
//! 1. the ranks exchange the identity of their run (seed, path range, non-finite policy,
//!    output grid, observables, histograms, quantile sketches, start time, step, scheme,
//!    system, initial state, tag; a 64-bit hash of each) and refuse, on every rank and
//!    before any path runs, a run whose identity differs from rank 0's
//!    ([`MergeError::RankMismatch`] with the lowest such rank and the first field);
//! 2. each rank runs its paths, then the ranks exchange their outcome: if any failed, every
//!    rank returns the same error — [`RunError::NonFinitePath`] with the smallest failing
//!    index over all ranks and its time, or the error of the rank with the lowest failing
//!    range (itself there, [`RunError::OnRank`] with its message elsewhere);
//! 3. the statistics (JSON, as the shard files) are merged up a binomial tree to rank 0
//!    (`⌈log₂ ranks⌉` rounds) and broadcast.
//!
//! ```no_run
//! use geardyn::ensemble::{mpi, Ensemble, EnsembleConfig};
//! use geardyn::integrate::sde::Sra1;
//! use geardyn::presets;
//!
//! let universe = ::mpi::initialize().expect("MPI initialised once");
//! let world = universe.world();
//! let ref1 = presets::ref1()?;
//! let config = EnsembleConfig::new(10_000, 0.0, &[0.01, 0.05], presets::REF1_DT)?.seed(1);
//! let run = mpi::run(Ensemble::new(&ref1, Sra1, config), &world)?;
//! println!("rank paths {:?}: δ mean {}", run.range(), run.stats().moments(0, 1).mean());
//! # Ok::<(), geardyn::Error>(())
//! ```

use std::time::Instant;

use ::mpi::traits::{Communicator, CommunicatorCollectives, Destination, Root, Source};

use super::checkpoint::{identity, IDENTITY_FIELDS};
use super::{Ensemble, EnsembleStats};
use crate::error::{DataError, Error, MergeError, Result, RunError};
use crate::integrate::sde::SdeScheme;
use crate::system::StochasticSystem;

/// The paths `start..end` of rank `rank` of `ranks`: the contiguous range
/// `[start + ⌊r n / p⌋, start + ⌊(r + 1) n / p⌋)`, `n = end − start`, `p = ranks` — the
/// ranges tile `start..end` in rank order, and are empty for some ranks when there are
/// more ranks than paths.
///
/// ```
/// use geardyn::ensemble::mpi::rank_range;
/// assert_eq!(rank_range(0, 10, 0, 3), (0, 3));
/// assert_eq!(rank_range(0, 10, 2, 3), (6, 10));
/// assert_eq!(rank_range(5, 7, 0, 4), (5, 5)); // more ranks than paths: empty
/// assert_eq!(rank_range(5, 7, 1, 4), (5, 6));
/// ```
pub fn rank_range(start: u64, end: u64, rank: usize, ranks: usize) -> (u64, u64) {
    let n = u128::from(end.saturating_sub(start));
    let p = ranks.max(1) as u128;
    let at = |r: u128| start + (r.min(p) * n / p) as u64;
    (at(rank as u128), at(rank as u128 + 1))
}

/// A distributed run as one rank sees it: the statistics of the whole run (the same on
/// every rank) and this rank's share of the work.
#[derive(Debug, Clone, PartialEq)]
pub struct Distributed {
    stats: EnsembleStats,
    range: (u64, u64),
    run_seconds: f64,
    reduce_seconds: f64,
    bytes: usize,
}

impl Distributed {
    /// The statistics of every path of the run.
    pub fn stats(&self) -> &EnsembleStats {
        &self.stats
    }
    /// Take the statistics.
    pub fn into_stats(self) -> EnsembleStats {
        self.stats
    }
    /// This rank's paths (empty when there are more ranks than paths).
    pub fn range(&self) -> (u64, u64) {
        self.range
    }
    /// Wall-clock seconds this rank spent on its paths.
    pub fn run_seconds(&self) -> f64 {
        self.run_seconds
    }
    /// Wall-clock seconds of the reduction and broadcast, as this rank saw them.
    pub fn reduce_seconds(&self) -> f64 {
        self.reduce_seconds
    }
    /// The size in bytes of the reduced statistics sent back to every rank.
    pub fn bytes(&self) -> usize {
        self.bytes
    }
}

/// FNV-1a, 64 bits, of a text.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `text` broadcast from `root` (its length, then its bytes).
fn broadcast_text<C: Communicator>(comm: &C, root: usize, text: &[u8]) -> Vec<u8> {
    let process = comm.process_at_rank(root as i32);
    let mut len = text.len() as u64;
    process.broadcast_into(&mut len);
    let mut buf = if comm.rank() as usize == root {
        text.to_vec()
    } else {
        vec![0u8; len as usize]
    };
    process.broadcast_into(&mut buf[..]);
    buf
}

/// Every rank's outcome: the same error on every rank if any rank failed. Each rank's
/// `(status, index, time bits)`: 0 ok, 1 non-finite path `index` at `time`, 2 another
/// error at its range's start `index`.
fn agree<C: Communicator>(comm: &C, local: Option<(u64, u64, &Error)>) -> Result<()> {
    let size = comm.size() as usize;
    let mine: [u64; 3] = match local {
        None => [0, u64::MAX, 0],
        Some((status, index, _)) => [status, index, 0],
    };
    let mine = match local {
        Some((1, _, Error::Run(RunError::NonFinitePath { time, .. }))) => {
            [mine[0], mine[1], time.to_bits()]
        }
        _ => mine,
    };
    let mut all = vec![0u64; 3 * size];
    comm.all_gather_into(&mine[..], &mut all[..]);
    let outcomes: Vec<&[u64]> = all.chunks_exact(3).collect();
    // another error first (as a single process reports it), then the smallest index
    let winner = (0..size)
        .filter(|&r| outcomes[r][0] != 0)
        .min_by_key(|&r| (outcomes[r][0] != 2, outcomes[r][1]));
    let Some(w) = winner else { return Ok(()) };
    if outcomes[w][0] == 1 {
        return Err(Error::Run(RunError::NonFinitePath {
            index: outcomes[w][1],
            time: f64::from_bits(outcomes[w][2]),
        }));
    }
    let me = comm.rank() as usize;
    let message = match (me == w, local) {
        (true, Some((_, _, e))) => e.to_string(),
        _ => String::new(),
    };
    let message = broadcast_text(comm, w, message.as_bytes());
    match (me == w, local) {
        (true, Some((_, _, e))) => Err(e.clone()),
        _ => Err(Error::Run(RunError::OnRank {
            rank: w,
            message: String::from_utf8_lossy(&message).into_owned(),
        })),
    }
}

/// The first rank and field in which the ranks' identities differ from rank 0's.
fn check_identity<C: Communicator>(comm: &C, fields: &[u64]) -> Result<()> {
    let size = comm.size() as usize;
    let k = fields.len();
    let mut all = vec![0u64; k * size];
    comm.all_gather_into(fields, &mut all[..]);
    let root = &all[..k];
    for (rank, other) in all.chunks_exact(k).enumerate().skip(1) {
        if let Some(i) = (0..k).find(|&i| other[i] != root[i]) {
            return Err(MergeError::RankMismatch {
                rank,
                what: IDENTITY_FIELDS[i],
            }
            .into());
        }
    }
    Ok(())
}

/// A message of the reduction: `0` no paths, `1` and the statistics' JSON, `2` and an
/// error's message.
fn encode(part: &Result<Option<EnsembleStats>>) -> Vec<u8> {
    match part {
        Ok(None) => vec![0],
        Ok(Some(stats)) => match serde_json::to_vec(stats) {
            Ok(mut v) => {
                v.insert(0, 1);
                v
            }
            Err(e) => [&[2u8][..], e.to_string().as_bytes()].concat(),
        },
        Err(e) => [&[2u8][..], e.to_string().as_bytes()].concat(),
    }
}

fn decode(message: &[u8], from: usize) -> Result<Option<EnsembleStats>> {
    match message.split_first() {
        Some((0, _)) => Ok(None),
        Some((1, json)) => serde_json::from_slice(json).map(Some).map_err(|e| {
            Error::Data(DataError::Unreadable {
                what: "reduced statistics",
                source: crate::error::Cause::new(e),
            })
        }),
        _ => Err(Error::Run(RunError::OnRank {
            rank: from,
            message: String::from_utf8_lossy(message.get(1..).unwrap_or_default()).into_owned(),
        })),
    }
}

/// `b` merged into `a` (either may hold no paths).
fn combine(
    a: Result<Option<EnsembleStats>>,
    b: Result<Option<EnsembleStats>>,
) -> Result<Option<EnsembleStats>> {
    match (a?, b?) {
        (Some(mut x), Some(y)) => {
            x.merge(&y)?;
            Ok(Some(x))
        }
        (x, y) => Ok(x.or(y)),
    }
}

/// Run `ensemble` over the ranks of `comm`, each rank its [`rank_range`] of the
/// ensemble's paths, and return on every rank the statistics of all of them
/// (bit-identical to [`Ensemble::run`]'s in one process) with this rank's share. Every
/// rank must call it with the same configuration; saved paths are not kept.
///
/// # Errors
///
/// The same on every rank: [`MergeError::RankMismatch`] if a rank's configuration
/// differs from rank 0's (before any path runs); [`RunError::NonFinitePath`] with the
/// smallest failing index of all ranks; any other error of [`Ensemble::run`] on the rank
/// with the lowest failing range, and [`RunError::OnRank`] with its message on the
/// others.
pub fn run<S, Sch, C, const N: usize, const M: usize>(
    mut ensemble: Ensemble<'_, S, Sch, N, M>,
    comm: &C,
) -> Result<Distributed>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
    C: Communicator,
{
    let (rank, size) = (comm.rank() as usize, comm.size() as usize);
    let (start, end) = ensemble.config().range();
    let range = rank_range(start, end, rank, size);
    // 1. the same run everywhere, checked before any path runs
    let checked = identity(&ensemble);
    let local = checked.as_ref().err().map(|e| (2, range.0, e));
    agree(comm, local)?;
    let hashes: Vec<u64> = checked?.0.iter().map(|f| fnv(f)).collect();
    check_identity(comm, &hashes)?;
    // 2. this rank's paths
    let timer = Instant::now();
    let part = if range.0 < range.1 {
        ensemble
            .set_range(range.0, range.1)
            .and_then(|()| ensemble.run())
            .map(|r| Some(r.into_stats()))
    } else {
        Ok(None)
    };
    let run_seconds = timer.elapsed().as_secs_f64();
    let local = part.as_ref().err().map(|e| match e {
        Error::Run(RunError::NonFinitePath { index, .. }) => (1, *index, e),
        _ => (2, range.0, e),
    });
    agree(comm, local)?;
    // 3. a binomial tree to rank 0: in round `s`, rank `r` with `r mod 2s = s` sends to
    //    `r − s`, and rank `r` with `r mod 2s = 0` merges what `r + s` sends
    let timer = Instant::now();
    let mut acc = part;
    let mut step = 1;
    while step < size {
        if rank % (2 * step) == step {
            comm.process_at_rank((rank - step) as i32)
                .send(&encode(&acc)[..]);
            break;
        }
        if rank % (2 * step) == 0 && rank + step < size {
            let (message, _) = comm
                .process_at_rank((rank + step) as i32)
                .receive_vec::<u8>();
            acc = combine(acc, decode(&message, rank + step));
        }
        step *= 2;
    }
    let root_message = if rank == 0 { encode(&acc) } else { Vec::new() };
    let message = broadcast_text(comm, 0, &root_message);
    let reduce_seconds = timer.elapsed().as_secs_f64();
    let stats = decode(&message, 0)?.ok_or(Error::Merge(MergeError::NoPathRange))?;
    Ok(Distributed {
        stats,
        range,
        run_seconds,
        reduce_seconds,
        bytes: message.len(),
    })
}
