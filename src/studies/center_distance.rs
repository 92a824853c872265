//! Center-distance studies (Section 2.5.1.3, Figs. 2.16–2.17): the distribution of the
//! center distance of Eq. 2.23 over the paths of an ensemble, beside a deterministic
//! reference.

use crate::analysis::{fraction_above, Boxplot, MomentEstimate, Proportion};
use crate::error::Result;

/// The center distances of every path of one ensemble (Eq. 2.23, e.g. by
/// [`CenterDistance::of_saved`](crate::analysis::CenterDistance::of_saved)) beside the
/// reference distance of a deterministic run (the constant load S1 of Section 2.5): the
/// five-number summary of Fig. 2.17's boxplot, the mean with its standard error, and the
/// fraction of paths above the reference (93 of the thesis's 100 at μ = 0.04).
///
/// # Example
///
/// ```
/// use geardyn::studies::CenterDistanceSummary;
/// let s = CenterDistanceSummary::new(vec![0.3, 0.5, 0.4, 0.6, 0.2], 0.35)?;
/// assert_eq!(s.five(), [0.2, 0.3, 0.4, 0.5, 0.6]);
/// assert_eq!(s.above().successes(), 3);
/// assert_eq!(s.above_first(2)?.successes(), 1); // 0.5 of 0.3, 0.5
/// assert!((s.moments().mean() - 0.4).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CenterDistanceSummary {
    distances: Vec<f64>,
    reference: f64,
    five: [f64; 5],
    moments: MomentEstimate,
    above: (u64, u64),
}

impl CenterDistanceSummary {
    /// The summary of `distances` (one per path, in path order) against `reference`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) with fewer than two distances,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite distance
    /// or reference.
    pub fn new(distances: Vec<f64>, reference: f64) -> Result<Self> {
        let moments = MomentEstimate::from_samples(&distances)?;
        let b = Boxplot::from_samples(&distances)?;
        let above = fraction_above(&distances, reference)?;
        Ok(Self {
            five: [b.min(), b.q1(), b.median(), b.q3(), b.max()],
            moments,
            above: (above.successes(), above.trials()),
            distances,
            reference,
        })
    }
    /// The distances, one per path.
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }
    /// The reference distance.
    pub fn reference(&self) -> f64 {
        self.reference
    }
    /// Minimum, first quartile, median, third quartile, maximum (quartiles by
    /// [`quantile`](crate::analysis::quantile), type 7): Fig. 2.17's boxes.
    pub fn five(&self) -> [f64; 5] {
        self.five
    }
    /// Mean and standard deviation of the distances, with standard errors.
    pub fn moments(&self) -> &MomentEstimate {
        &self.moments
    }
    /// The fraction of all paths whose distance is above the reference.
    pub fn above(&self) -> Proportion {
        Proportion::new(self.above.0, self.above.1)
    }
    /// The fraction of the first `n` paths (all of them if fewer) above the reference —
    /// the thesis counts its first 100 realisations.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) for `n = 0`.
    pub fn above_first(&self, n: usize) -> Result<Proportion> {
        fraction_above(
            &self.distances[..n.min(self.distances.len())],
            self.reference,
        )
    }
}
