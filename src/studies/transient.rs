//! Transient durations of periodically forced responses (Figs. 2.6 and 2.8): the settling
//! rule of [`Settling`] on stroboscopic samples, one per forcing period, so that the
//! steady ripple of the mesh does not count as transient.

use crate::analysis::{Settling, TransientDuration};
use crate::check;
use crate::error::Result;

/// [`Settling`] applied to every `every`-th sample of a series (from the first): on a
/// uniform grid of spacing `h` with `every = round(T / h)` the samples one period `T`
/// apart (a stroboscopic section), on which a periodic steady state is constant.
///
/// # Example
///
/// `1 + e^{−t} + 0.5 sin(2π t / T)` leaves the band ±5 % of 1 in every period to the end,
/// but its samples one period apart settle at `ln 20`, to one period:
///
/// ```
/// use geardyn::analysis::{FinalLevel, Settling};
/// use geardyn::studies::StroboscopicSettling;
/// let (h, period) = (1e-3, 0.1);
/// let t: Vec<f64> = (0..=20_000).map(|i| h * i as f64).collect();
/// let x: Vec<f64> = t
///     .iter()
///     .map(|&t| 1.0 + (-t).exp() + 0.5 * (2.0 * std::f64::consts::PI * t / period).sin())
///     .collect();
/// let rule = Settling::relative(0.05)?.with_final_level(FinalLevel::Given(1.0))?;
/// assert!(rule.duration(&t, &x)?.duration().unwrap() > 19.9); // the last zero crossing
/// let strobe = StroboscopicSettling::from_period(rule, period, h)?;
/// assert_eq!(strobe.every(), 100);
/// let d = strobe.duration(&t, &x)?.duration().unwrap();
/// assert!((d - 20f64.ln()).abs() <= period);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StroboscopicSettling {
    settling: Settling,
    every: usize,
}

impl StroboscopicSettling {
    /// The rule `settling` on every `every`-th sample (`every = 1`: every sample).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`every`) for `every = 0`.
    pub fn new(settling: Settling, every: usize) -> Result<Self> {
        if every == 0 {
            return Err(crate::Error::Config(crate::ConfigError::TooFew {
                name: "every",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self { settling, every })
    }
    /// One sample per `period` of a grid of spacing `spacing`: `every = round(period /
    /// spacing)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`period`,
    /// `spacing`), [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`every`) when the
    /// period is shorter than half the spacing, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge)
    /// (`every`) when the ratio exceeds [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES).
    pub fn from_period(settling: Settling, period: f64, spacing: f64) -> Result<Self> {
        check::positive("period", period)?;
        check::positive("spacing", spacing)?;
        let ratio = (period / spacing).round();
        let limit = crate::limits::MAX_SAMPLES;
        if ratio > limit as f64 {
            return Err(crate::Error::Config(crate::ConfigError::TooLarge {
                name: "every",
                value: if ratio < 1e38 {
                    ratio as u128
                } else {
                    u128::MAX
                },
                limit: limit as u128,
            }));
        }
        Self::new(settling, ratio as usize)
    }
    /// The stride between the samples used.
    pub fn every(&self) -> usize {
        self.every
    }
    /// The transient duration of `values` at `times` from every
    /// [`every`](Self::every)-th sample.
    ///
    /// # Errors
    ///
    /// Those of [`Settling::duration`] on the strobed samples (too few of them among them).
    pub fn duration(&self, times: &[f64], values: &[f64]) -> Result<TransientDuration> {
        check::same_len("values", values.len(), times.len())?;
        let t: Vec<f64> = times.iter().step_by(self.every).copied().collect();
        let x: Vec<f64> = values.iter().step_by(self.every).copied().collect();
        self.settling.duration(&t, &x)
    }
}
