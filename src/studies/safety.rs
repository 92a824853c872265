//! Safety-interval tables (Table 2.5): the probability that a response lies in its
//! admissible interval, for each parameter value.

use crate::analysis::{interval_probability, Proportion};
use crate::check;
use crate::error::Result;

/// The admissible intervals `[low, high]` of Table 2.5, one per column, each applied to
/// the samples of its own observable (δ, δ̇, …) at each parameter value: a row of
/// probabilities with binomial standard errors.
///
/// # Example
///
/// ```
/// use geardyn::studies::SafetyTable;
/// let table = SafetyTable::new(&[(0.04, 0.055), (-16.0, 16.0)])?;
/// let delta = [0.03, 0.045, 0.05, 0.06];
/// let velocity = [-20.0, 0.0, 3.0, 15.0];
/// let row = table.row(&[&delta, &velocity])?;
/// assert_eq!((row[0].successes(), row[1].successes()), (2, 3));
/// assert_eq!(row[1].percent(), 75.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SafetyTable {
    intervals: Vec<(f64, f64)>,
}

impl SafetyTable {
    /// A table of the intervals `intervals`, both ends included.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`intervals`) without an
    /// interval, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) or
    /// [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bound that
    /// is not finite or `high <= low`.
    pub fn new(intervals: &[(f64, f64)]) -> Result<Self> {
        if intervals.is_empty() {
            return Err(crate::Error::Config(crate::ConfigError::TooFew {
                name: "intervals",
                value: 0,
                min: 1,
            }));
        }
        for &(low, high) in intervals {
            check::finite("interval bound", low)?;
            check::finite("interval bound", high)?;
            check::interval(low, high)?;
        }
        Ok(Self {
            intervals: intervals.to_vec(),
        })
    }
    /// The intervals.
    pub fn intervals(&self) -> &[(f64, f64)] {
        &self.intervals
    }
    /// One row: the fraction of `samples[j]` in interval `j`, for every interval.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`samples`)
    /// unless there is one sample set per interval, and those of
    /// [`interval_probability`].
    pub fn row(&self, samples: &[&[f64]]) -> Result<Vec<Proportion>> {
        check::same_len("samples", samples.len(), self.intervals.len())?;
        self.intervals
            .iter()
            .zip(samples)
            .map(|(&(low, high), x)| interval_probability(x, low, high))
            .collect()
    }
}
