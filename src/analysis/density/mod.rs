//! Probability densities: normalised histograms, Gaussian kernel density estimates (1-D,
//! 2-D), marginals.

mod grid;
mod histogram;
mod kde;
#[cfg(feature = "serde")]
mod stored;

pub use grid::{Density1d, Density2d, UniformGrid};
pub use histogram::{HistogramDensity, HistogramDensity2d};
pub use kde::{Bandwidth, Bandwidth2d, Kde1d, Kde2d, KDE_CUTOFF};
