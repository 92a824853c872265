//! Transient duration: settling into a band around the final level (Section 1.1.3).

use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};

/// How the final (steady) level `L` of a signal is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FinalLevel {
    /// The last sample.
    Last,
    /// The mean of the samples at times `>= t` (a final window).
    MeanAfter(f64),
    /// A given level.
    Given(f64),
}

/// The settling rule of Section 1.1.3: a response is transient while it varies beyond a
/// band (±5 % by default) around its final level; the transient duration is the time
/// after which it stays inside.
///
/// With the final level `L` ([`FinalLevel`], default [`FinalLevel::Last`]) and the band
/// half-width `w` (relative: `w = fraction · |L|`, default fraction 0.05; or absolute),
/// the settling time is the first sample time `t_k` such that `|x_j − L| <= w` for every
/// `j >= k`. It is a sample time, so it is exact to one sample spacing.
///
/// # Example
///
/// `1 + e^{−a t}` settles into ±5 % of 1 at `ln(20) / a`:
///
/// ```
/// use geardyn::analysis::Settling;
/// let a = 2.0;
/// let t: Vec<f64> = (0..=20_000).map(|i| 1e-3 * i as f64).collect();
/// let x: Vec<f64> = t.iter().map(|&t| 1.0 + (-a * t).exp()).collect();
/// let d = Settling::default().duration(&t, &x)?;
/// assert!((d.duration().unwrap() - 20f64.ln() / a).abs() <= 1e-3);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling {
    band: Band,
    level: FinalLevel,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Band {
    Relative(f64),
    Absolute(f64),
}

impl Default for Settling {
    /// ±5 % of the last value.
    fn default() -> Self {
        Self {
            band: Band::Relative(0.05),
            level: FinalLevel::Last,
        }
    }
}

impl Settling {
    /// A relative band `±fraction · |L|`, `fraction > 0`, final level the last sample.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`fraction`).
    pub fn relative(fraction: f64) -> Result<Self> {
        check::positive("fraction", fraction)?;
        Ok(Self {
            band: Band::Relative(fraction),
            level: FinalLevel::Last,
        })
    }
    /// An absolute band `±half_width`, `half_width > 0`, final level the last sample.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`half_width`).
    pub fn absolute(half_width: f64) -> Result<Self> {
        check::positive("half_width", half_width)?;
        Ok(Self {
            band: Band::Absolute(half_width),
            level: FinalLevel::Last,
        })
    }
    /// Use `level` as the final level.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite time or level.
    pub fn with_final_level(self, level: FinalLevel) -> Result<Self> {
        match level {
            FinalLevel::MeanAfter(t) => {
                check::finite("final window start", t)?;
            }
            FinalLevel::Given(l) => {
                check::finite("final level", l)?;
            }
            FinalLevel::Last => {}
        }
        Ok(Self { level, ..self })
    }

    /// The transient duration of the series `values` at `times` (strictly increasing).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) for bad times
    /// or values, [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`),
    /// [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) if a [`FinalLevel::MeanAfter`] window holds no sample,
    /// [`RunError::ZeroReference`](crate::RunError::ZeroReference) (`final level`) for a relative band around `L = 0`.
    pub fn duration(&self, times: &[f64], values: &[f64]) -> Result<TransientDuration> {
        check::times("times", times)?;
        check::samples("values", values)?;
        check::same_len("values", values.len(), times.len())?;
        let n = values.len();
        let level = match self.level {
            FinalLevel::Last => values[n - 1],
            FinalLevel::Given(l) => l,
            FinalLevel::MeanAfter(t) => {
                let k = times.partition_point(|&s| s < t);
                if k == n {
                    return Err(Error::Config(ConfigError::TimeOutOfRange {
                        time: t,
                        start: times[0],
                        end: times[n - 1],
                    }));
                }
                values[k..].iter().sum::<f64>() / (n - k) as f64
            }
        };
        let half_width = match self.band {
            Band::Absolute(w) => w,
            Band::Relative(f) => {
                if level == 0.0 {
                    return Err(Error::Run(RunError::ZeroReference {
                        name: "final level",
                        index: n - 1,
                    }));
                }
                f * level.abs()
            }
        };
        // first index after the last sample outside the band
        let index = match values
            .iter()
            .rposition(|&x| !((x - level).abs() <= half_width))
        {
            None => Some(0),
            Some(j) if j + 1 < n => Some(j + 1),
            Some(_) => None,
        };
        Ok(TransientDuration {
            start: times[0],
            settled: index.map(|i| times[i]),
            index,
            level,
            half_width,
        })
    }
}

/// Result of [`Settling::duration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientDuration {
    start: f64,
    settled: Option<f64>,
    index: Option<usize>,
    level: f64,
    half_width: f64,
}

impl TransientDuration {
    /// The settling time (absolute), `None` if the last sample is outside the band (only
    /// possible with a final level other than [`FinalLevel::Last`]).
    pub fn settling_time(&self) -> Option<f64> {
        self.settled
    }
    /// The transient duration, settling time minus the first sample time.
    pub fn duration(&self) -> Option<f64> {
        self.settled.map(|t| t - self.start)
    }
    /// Index of the settling sample.
    pub fn index(&self) -> Option<usize> {
        self.index
    }
    /// The final level `L`.
    pub fn level(&self) -> f64 {
        self.level
    }
    /// The band half-width `w`.
    pub fn half_width(&self) -> f64 {
        self.half_width
    }
}
