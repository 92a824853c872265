//! Monte Carlo ensembles: many paths of a stochastic system, advanced in lockstep
//! batches, summarised by streaming statistics on an output grid.
//!
//! # Reproducibility contract
//!
//! Path `i` draws every random number from its own stream,
//! `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(i)`: first whatever the initial-state
//! sampler draws, then, step by step, the normals of [`crate::integrate::sde::Increment::sample`].
//! All paths share the time grid, so a path's numbers do not depend on which batch or
//! thread runs it. Every sum the statistics keep is exact ([`ExactSum`]), so the results
//! are bit-identical for any number of threads, any batch size and any split into shards
//! `[0, a) + [a, n)` merged afterwards.
//!
//! # Example
//!
//! ```
//! use geardyn::ensemble::{Ensemble, EnsembleConfig};
//! use geardyn::integrate::sde::Sra1;
//! use geardyn::presets;
//! use geardyn::system::State;
//!
//! let ref1 = presets::ref1()?;
//! let grid = [0.005, 0.01];
//! let config = EnsembleConfig::new(64, 0.0, &grid, 1e-5)?.seed(7);
//! let result = Ensemble::new(&ref1, Sra1, config).initial_state(State::<2>::zeros()).run()?;
//! let x = result.stats().moments(0, 1); // observable 0 (δ) at grid[1]
//! assert_eq!(x.count(), 64);
//! assert!(x.mean() > 5.0e-5); // the load has closed the gap
//! # Ok::<(), geardyn::Error>(())
//! ```

mod binned;
mod bins;
#[cfg(feature = "serde")]
mod checkpoint;
mod exact;
mod moments;
#[cfg(feature = "mpi")]
pub mod mpi;
pub(crate) use moments::{std_se, variance_se};
mod reduce;
mod runner;
mod sketch;
mod splitting;
mod stats;
mod summary;

pub use binned::{BinnedPdf, PdfRange};
pub(crate) use bins::check_bins;
pub use bins::{Bins, Bins2d};
#[cfg(feature = "serde")]
pub use checkpoint::Checkpoint;
pub use exact::ExactSum;
pub use moments::Moments;
pub use reduce::{Control, Every, Exceedance, PathOutputs, Progress, Reduction};
pub use runner::{Ensemble, EnsembleConfig, EnsembleResult, NonFinitePolicy, SavePaths, SavedPath};
pub use sketch::{QuantileSketch, SketchPdf};
pub use splitting::{RareEvent, Splitting};
pub(crate) use stats::check_pairs;
pub use stats::{EnsembleStats, Fingerprint, Histogram, Histogram2d};
pub use summary::Summary;

/// The RNG of path `index` under master seed `seed`: ChaCha8 seeded from `seed`, on stream
/// `index`.
///
/// ```
/// use geardyn::ensemble::path_rng;
/// use rand::Rng;
/// let mut a = path_rng(1, 5);
/// let mut b = path_rng(1, 5);
/// assert_eq!(a.next_u64(), b.next_u64());
/// ```
pub fn path_rng(seed: u64, index: u64) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}
