//! Probability of a safety interval (Table 2.5).

use crate::error::{check, Result};

use super::check_samples;

/// A proportion `k / n` of `n` Bernoulli trials, with its binomial standard error
/// `√(p (1 − p) / n)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Proportion {
    successes: u64,
    trials: u64,
}

impl Proportion {
    pub(crate) fn new(successes: u64, trials: u64) -> Self {
        Self { successes, trials }
    }
    /// Number of successes `k`.
    pub fn successes(&self) -> u64 {
        self.successes
    }
    /// Number of trials `n`.
    pub fn trials(&self) -> u64 {
        self.trials
    }
    /// `p = k / n`.
    pub fn fraction(&self) -> f64 {
        self.successes as f64 / self.trials as f64
    }
    /// `100 p` (%).
    pub fn percent(&self) -> f64 {
        100.0 * self.fraction()
    }
    /// Binomial standard error `√(p (1 − p) / n)` (0 for `p ∈ {0, 1}`: use a Wilson or
    /// exact interval when that matters).
    pub fn standard_error(&self) -> f64 {
        let p = self.fraction();
        (p * (1.0 - p) / self.trials as f64).sqrt()
    }
}

/// The fraction of `samples` in the safety interval `[a, b]` (both ends included), with
/// its binomial standard error — Table 2.5 (e.g. `δ ∈ [0.04, 0.055]` mm).
///
/// From a density on a grid, [`Density1d::probability`](super::Density1d::probability)
/// and [`HistogramDensity::probability`](super::HistogramDensity::probability) integrate
/// it instead.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
/// (`samples`), [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `b <= a`.
///
/// # Example
///
/// ```
/// use geardyn::analysis::interval_probability;
/// let p = interval_probability(&[0.0, 0.045, 0.05, 0.055, 0.07], 0.04, 0.055)?;
/// assert_eq!(p.successes(), 3);
/// assert_eq!(p.percent(), 60.0);
/// assert!((p.standard_error() - (0.6f64 * 0.4 / 5.0).sqrt()).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn interval_probability(samples: &[f64], a: f64, b: f64) -> Result<Proportion> {
    check_samples("samples", samples)?;
    check::interval(a, b)?;
    let k = samples.iter().filter(|&&x| x >= a && x <= b).count();
    Ok(Proportion::new(k as u64, samples.len() as u64))
}
