//! Probability of a safety interval (Table 2.5).

use crate::check;
use crate::error::{ConfigError, Result};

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
    /// `k` successes of `n` trials.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`trials`) if `n = 0`,
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`successes`) if `k > n`.
    pub fn from_counts(successes: u64, trials: u64) -> Result<Self> {
        if trials == 0 {
            return Err(ConfigError::TooFew {
                name: "trials",
                value: 0,
                min: 1,
            }
            .into());
        }
        if successes > trials {
            return Err(ConfigError::OutOfRange {
                name: "successes",
                value: successes as f64,
                range: "[0, trials]",
            }
            .into());
        }
        Ok(Self { successes, trials })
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
    /// The Wilson score interval at `z` standard normal quantiles (1.96 for 95 %):
    /// `(p + z²/2n ± z √(p(1 − p)/n + z²/4n²)) / (1 + z²/n)`, clipped to `[0, 1]`. Unlike
    /// `p ± z·SE` it keeps its coverage near `p = 0` and `p = 1`: for `k = 0` its upper end
    /// is `z² / (n + z²)`.
    ///
    /// ```
    /// use geardyn::analysis::Proportion;
    /// let (lo, hi) = Proportion::from_counts(0, 10)?.wilson(1.96)?;
    /// assert_eq!(lo, 0.0);
    /// assert!((hi - 1.96f64.powi(2) / (10.0 + 1.96f64.powi(2))).abs() < 1e-15);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`z`) unless `z` is
    /// finite and positive.
    pub fn wilson(&self, z: f64) -> Result<(f64, f64)> {
        check::positive("z", z)?;
        let (p, n) = (self.fraction(), self.trials as f64);
        let z2 = z * z;
        let d = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / d;
        let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / d;
        Ok(((centre - half).max(0.0), (centre + half).min(1.0)))
    }
}

/// The fraction of `samples` in the safety interval `[a, b]` (both ends included), with
/// its binomial standard error — Table 2.5 (e.g. `δ ∈ [0.04, 0.055]` mm).
///
/// From a density on a grid, [`Density1d::probability`](super::Density1d::probability)
/// and [`Histogram::probability`](crate::ensemble::Histogram::probability) integrate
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
    check::samples("samples", samples)?;
    check::interval(a, b)?;
    let k = samples.iter().filter(|&&x| x >= a && x <= b).count();
    Ok(Proportion::new(k as u64, samples.len() as u64))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Wilson ends are the roots `π` of its defining equation
    /// `(p − π)² = z² π (1 − π) / n`.
    #[test]
    fn wilson_ends_solve_the_score_equation() {
        for (k, n, z) in [
            (0, 10, 1.96),
            (3, 10, 1.96),
            (50, 100, 2.58),
            (97, 100, 1.0),
        ] {
            let p = Proportion::from_counts(k, n).unwrap();
            let (lo, hi) = p.wilson(z).unwrap();
            assert!(lo <= p.fraction() && p.fraction() <= hi);
            for pi in [lo, hi] {
                let lhs = (p.fraction() - pi).powi(2);
                let rhs = z * z * pi * (1.0 - pi) / n as f64;
                assert!((lhs - rhs).abs() < 1e-14, "k {k} n {n}: {lhs} vs {rhs}");
            }
        }
        let (lo, hi) = Proportion::from_counts(5, 10)
            .unwrap()
            .wilson(1.96)
            .unwrap();
        assert!((lo + hi - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_counts_and_quantiles_are_refused() {
        assert!(Proportion::from_counts(0, 0).is_err());
        assert!(Proportion::from_counts(11, 10).is_err());
        let p = Proportion::from_counts(1, 10).unwrap();
        for z in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(p.wilson(z).is_err());
        }
    }
}
