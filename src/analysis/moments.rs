//! Moments over time, with the standard error of each.

use crate::check;
use crate::ensemble::{EnsembleStats, Moments};
use crate::error::ConfigError;
use crate::error::{Error, Result};

/// Mean, variance and standard deviation of one observable at one time, each with its
/// standard error.
///
/// # Standard errors
///
/// - mean: `SE(x̄) = s / √n` (any distribution with a finite variance);
/// - variance: `SE(s²) = √((m4 − s⁴ (n − 3)/(n − 1)) / n)`, from the fourth central
///   moment `m4` (Cramér 1946, §27.4; `s² √(2/(n − 1))` for normal samples);
/// - standard deviation: `SE(s) ≈ SE(s²) / (2s)` (the delta method).
///
/// No normality is assumed: [`MomentEstimate::from_samples`] computes `m4` from the
/// samples, [`MomentEstimate::from_moments`] from the accumulator's exact power sums (as
/// [`Moments::std_standard_error`]). An estimate read from a file without `m4` has NaN
/// variance and standard-deviation errors.
///
/// # Example
///
/// ```
/// use geardyn::analysis::MomentEstimate;
/// let m = MomentEstimate::from_samples(&[1.0, 2.0, 3.0, 4.0, 5.0])?;
/// assert_eq!(m.mean(), 3.0);
/// assert_eq!(m.variance(), 2.5);
/// assert!((m.mean_se() - (2.5f64 / 5.0).sqrt()).abs() < 1e-15);
/// // m4 = (16 + 1 + 0 + 1 + 16)/5 = 6.8: SE(s²) = √((6.8 − 6.25 · 2/4)/5)
/// assert!((m.variance_se() - ((6.8 - 6.25 * 0.5) / 5.0f64).sqrt()).abs() < 1e-15);
/// assert!((m.std_se() - m.variance_se() / (2.0 * 2.5f64.sqrt())).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct MomentEstimate {
    count: u64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    mean: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    variance: f64,
    min: f64,
    max: f64,
    /// The biased fourth central moment `m4` (NaN when unknown).
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::serde_io::extended_float", default = "unknown")
    )]
    fourth: f64,
}

#[cfg(feature = "serde")]
fn unknown() -> f64 {
    f64::NAN
}

impl MomentEstimate {
    fn new(count: u64, mean: f64, variance: f64, min: f64, max: f64, fourth: f64) -> Self {
        Self {
            count,
            mean,
            variance,
            min,
            max,
            fourth,
        }
    }

    /// From an ensemble accumulator (exact sums, see [`Moments`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`count`) with fewer than two samples, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`samples`, the mean) if the accumulator holds a NaN or infinite sample (as
    /// [`MomentEstimate::from_samples`]).
    pub fn from_moments(m: &Moments) -> Result<Self> {
        if m.count() < 2 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "count",
                value: usize::try_from(m.count()).unwrap_or(usize::MAX),
                min: 2,
            }));
        }
        if m.non_finite() > 0 {
            return Err(Error::Config(ConfigError::NotFinite {
                name: "samples",
                value: m.mean(),
            }));
        }
        Ok(Self::new(
            m.count(),
            m.mean(),
            m.variance(),
            m.min(),
            m.max(),
            m.fourth_central_moment(),
        ))
    }

    /// From samples (two passes: mean, then `Σ(x − x̄)² / (n − 1)` and `Σ(x − x̄)⁴ / n`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) with fewer than two samples, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`samples`) for a NaN or infinite sample.
    pub fn from_samples(samples: &[f64]) -> Result<Self> {
        check::samples_min("samples", samples, 2)?;
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let ss: f64 = samples.iter().map(|&x| (x - mean) * (x - mean)).sum();
        let m4 = samples.iter().map(|&x| (x - mean).powi(4)).sum::<f64>() / n;
        let min = samples.iter().copied().fold(f64::INFINITY, f64::min);
        let max = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Self::new(
            samples.len() as u64,
            mean,
            ss / (n - 1.0),
            min,
            max,
            m4,
        ))
    }

    /// Number of samples `n`.
    pub fn count(&self) -> u64 {
        self.count
    }
    /// Sample mean `x̄`.
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// Standard error of the mean, `s / √n`.
    pub fn mean_se(&self) -> f64 {
        (self.variance / self.count as f64).sqrt()
    }
    /// Unbiased sample variance `s²`.
    pub fn variance(&self) -> f64 {
        self.variance
    }
    /// Standard error of `s²` from the fourth central moment (see the type's
    /// documentation).
    pub fn variance_se(&self) -> f64 {
        crate::ensemble::variance_se(self.count as f64, self.variance, self.fourth)
    }
    /// The biased fourth central moment `m4 = (1/n) Σ(x − x̄)⁴` (NaN when unknown).
    pub fn fourth_central_moment(&self) -> f64 {
        self.fourth
    }
    /// Sample standard deviation `s`.
    pub fn std(&self) -> f64 {
        self.variance.sqrt()
    }
    /// Standard error of `s`, `SE(s²) / (2s)`.
    pub fn std_se(&self) -> f64 {
        crate::ensemble::std_se(self.count as f64, self.variance, self.fourth)
    }
    /// Smallest sample.
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Largest sample.
    pub fn max(&self) -> f64 {
        self.max
    }
}

/// The moments of one ensemble observable at every output time, with standard errors
/// (see [`MomentEstimate`] for the formulas).
///
/// # Example
///
/// ```
/// use geardyn::analysis::MomentSeries;
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::presets;
/// use geardyn::system::State;
///
/// let ref1 = presets::ref1()?;
/// let grid = [0.002, 0.004];
/// let config = EnsembleConfig::new(32, 0.0, &grid, 1e-5)?.seed(3);
/// let result = Ensemble::new(&ref1, Sra1, config).initial_state(State::<2>::zeros()).run()?;
/// let delta = MomentSeries::from_stats(result.stats(), 0)?;
/// assert_eq!(delta.times(), &grid);
/// assert!(delta.mean_se()[1] > 0.0 && delta.mean_se()[1] < delta.std()[1]);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct MomentSeries {
    times: Vec<f64>,
    estimates: Vec<MomentEstimate>,
}

/// The invariants of the estimates the library makes (checked on reading): at least two
/// samples, finite extremes `min <= max`, a mean that is not NaN (it may overflow to
/// `±∞`), a variance that is not negative (it is NaN when a square overflows).
#[cfg(feature = "serde")]
impl MomentEstimate {
    fn validate(&self) -> Result<()> {
        use crate::error::DataError;
        if self.count < 2 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "count",
                value: usize::try_from(self.count).unwrap_or(usize::MAX),
                min: 2,
            }));
        }
        if !(self.min.is_finite() && self.max.is_finite() && self.min <= self.max) {
            return Err(Error::Data(DataError::InvalidExtremes {
                name: "samples",
                min: self.min,
                max: self.max,
            }));
        }
        if self.mean.is_nan() {
            return Err(Error::Data(DataError::NaN { name: "mean" }));
        }
        if self.variance < 0.0 {
            return Err(Error::Config(ConfigError::Negative {
                name: "variance",
                value: self.variance,
            }));
        }
        Ok(())
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(MomentEstimate, "moment estimate");

/// The invariants of a series the library makes (checked on reading; each estimate is
/// checked as it is read): output times finite and strictly increasing, one estimate
/// each.
#[cfg(feature = "serde")]
impl MomentSeries {
    fn validate(&self) -> Result<()> {
        crate::check::times("times", &self.times)?;
        crate::check::same_len("estimates", self.estimates.len(), self.times.len())
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(MomentSeries, "moment series");

impl MomentSeries {
    /// Observable `k` of the ensemble statistics, at every output time.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) (`observable`) if `k` is not an observable of `stats`,
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`count`) if fewer than two paths were summarised.
    pub fn from_stats(stats: &EnsembleStats, k: usize) -> Result<Self> {
        check::index("observable", k, stats.names().len())?;
        let estimates = (0..stats.grid().len())
            .map(|t| MomentEstimate::from_moments(stats.moments(k, t)))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            times: stats.grid().to_vec(),
            estimates,
        })
    }
    /// The output times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// The estimate at each output time.
    pub fn estimates(&self) -> &[MomentEstimate] {
        &self.estimates
    }
    fn map(&self, f: impl Fn(&MomentEstimate) -> f64) -> Vec<f64> {
        self.estimates.iter().map(f).collect()
    }
    /// Mean over time.
    pub fn mean(&self) -> Vec<f64> {
        self.map(MomentEstimate::mean)
    }
    /// Standard error of the mean over time.
    pub fn mean_se(&self) -> Vec<f64> {
        self.map(MomentEstimate::mean_se)
    }
    /// Variance over time.
    pub fn variance(&self) -> Vec<f64> {
        self.map(MomentEstimate::variance)
    }
    /// Standard error of the variance over time.
    pub fn variance_se(&self) -> Vec<f64> {
        self.map(MomentEstimate::variance_se)
    }
    /// Standard deviation over time.
    pub fn std(&self) -> Vec<f64> {
        self.map(MomentEstimate::std)
    }
    /// Standard error of the standard deviation over time.
    pub fn std_se(&self) -> Vec<f64> {
        self.map(MomentEstimate::std_se)
    }
}
