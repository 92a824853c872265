//! Probability densities on uniform grids: Gaussian kernel density estimates (1-D, 2-D),
//! marginals. (Normalised histograms are [`crate::ensemble::Histogram`] and
//! [`crate::ensemble::Histogram2d`].)

mod grid;
mod kde;
#[cfg(feature = "serde")]
mod stored;

pub use grid::{Density1d, Density2d, UniformGrid};
pub use kde::{Bandwidth, Bandwidth2d, Kde1d, Kde2d, KDE_CUTOFF};
