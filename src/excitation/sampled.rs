// NaN-safe negated comparisons (`!(x < max)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::check;
use crate::error::Result;

use super::{Signal, WhiteNoise};

/// How a sampled noise realisation is read between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Zero-order hold: each sample is held over its interval (the signal jumps at
    /// every sample time, which is reported as a discontinuity).
    ZeroOrder,
    /// Linear interpolation between consecutive samples (kinks at the sample times).
    Linear,
}

/// A random signal sampled on a uniform grid: the input of the thesis's
/// "Runge–Kutta & MC" runs, where an ODE solver is driven by a realisation of the load
/// noise held over a sample interval `h`.
///
/// A zero-order-hold signal of per-sample standard deviation `s` has the equivalent
/// white-noise intensity `r = s² h` (so does the linearly interpolated one): as `h → 0`
/// with `s² h` fixed, the response converges to the response to white noise of
/// intensity `r` (see `tests/stochastic_excitation.rs`).
///
/// Outside its sample range the signal is zero.
///
/// ```
/// use geardyn::excitation::{Hold, SampledNoise, Signal, WhiteNoise};
/// use rand::SeedableRng;
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let noise = WhiteNoise::from_intensity(2.5e3)?;
/// let xi = SampledNoise::generate(noise, 1e-4, 0.01, Hold::ZeroOrder, &mut rng)?;
/// assert!((xi.per_sample_std() - 5.0e3).abs() < 1e-9); // s = sqrt(r / h)
/// assert_eq!(xi.value(0.5e-4), xi.samples()[0]);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SampledNoise {
    start: f64,
    interval: f64,
    values: Vec<f64>,
    hold: Hold,
    std: f64,
}

impl SampledNoise {
    /// A signal from given samples at `start + i · interval`: `start` finite,
    /// `interval > 0`, samples finite (at least one; two for linear interpolation).
    pub fn new(start: f64, interval: f64, values: Vec<f64>, hold: Hold) -> Result<Self> {
        check::finite("start", start)?;
        check::positive("interval", interval)?;
        let min = match hold {
            Hold::ZeroOrder => 1,
            Hold::Linear => 2,
        };
        check::at_least("values", values.len(), min)?;
        for &v in &values {
            check::finite("values", v)?;
        }
        let std = (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt();
        Ok(Self {
            start,
            interval,
            values,
            hold,
            std,
        })
    }

    /// A realisation of `noise` on `[0, duration]`: independent normal samples of standard
    /// deviation `s = √(r / interval)` every `interval`, enough to cover `duration` (at
    /// least two). Draws exactly `samples().len()` standard normals from `rng`, in time
    /// order.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`interval`, `duration`);
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) for more than [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) samples;
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`intensity / interval`) if the per-sample variance `r / h`
    /// overflows.
    pub fn generate<R: Rng + ?Sized>(
        noise: WhiteNoise,
        interval: f64,
        duration: f64,
        hold: Hold,
        rng: &mut R,
    ) -> Result<Self> {
        check::positive("interval", interval)?;
        check::positive("duration", duration)?;
        // At least one interval, even when `duration / interval` underflows to zero.
        let count = (duration / interval).ceil().max(1.0);
        let n = check::sample_count("samples (duration / interval + 1)", count)?;
        let s = check::finite("intensity / interval", noise.intensity() / interval)?.sqrt();
        let values = (0..n)
            .map(|_| {
                let z: f64 = StandardNormal.sample(rng);
                s * z
            })
            .collect();
        let mut signal = Self::new(0.0, interval, values, hold)?;
        signal.std = s;
        Ok(signal)
    }

    /// The samples.
    pub fn samples(&self) -> &[f64] {
        &self.values
    }
    /// The sample interval `h`.
    pub fn interval(&self) -> f64 {
        self.interval
    }
    /// The time of the first sample.
    pub fn start(&self) -> f64 {
        self.start
    }
    /// How the signal is read between samples.
    pub fn hold(&self) -> Hold {
        self.hold
    }
    /// The per-sample standard deviation `s`: for a generated realisation the `√(r/h)` it
    /// was drawn with, for given samples their root mean square.
    pub fn per_sample_std(&self) -> f64 {
        self.std
    }
    /// The equivalent white-noise intensity `r = s² h`.
    pub fn equivalent_intensity(&self) -> f64 {
        let s = self.per_sample_std();
        s * s * self.interval
    }
}

impl Signal for SampledNoise {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        let u = (t - self.start) / self.interval;
        if !(u >= 0.0) {
            return 0.0;
        }
        let i = u.floor();
        let n = self.values.len();
        match self.hold {
            Hold::ZeroOrder => {
                if i < n as f64 {
                    self.values[i as usize]
                } else {
                    0.0
                }
            }
            Hold::Linear => {
                if i + 1.0 < n as f64 {
                    let k = i as usize;
                    let w = u - i;
                    self.values[k] + w * (self.values[k + 1] - self.values[k])
                } else if i + 1.0 == n as f64 && u == i {
                    self.values[n - 1]
                } else {
                    0.0
                }
            }
        }
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let last = match self.hold {
            Hold::ZeroOrder => self.values.len() as f64,
            Hold::Linear => (self.values.len() - 1) as f64,
        };
        let u = (t - self.start) / self.interval;
        if !(u < last) {
            return None;
        }
        let mut k = if u < 0.0 { 0.0 } else { u.floor() + 1.0 };
        let mut next = self.start + k * self.interval;
        while next <= t && k <= last {
            k += 1.0;
            next = self.start + k * self.interval;
        }
        (k <= last).then_some(next)
    }
}

/// The sum of two signals, e.g. a deterministic load plus a sampled noise realisation.
///
/// ```
/// use geardyn::excitation::{Constant, Signal, Sum};
/// let s = Sum(Constant::new(1.0)?, Constant::new(2.0)?);
/// assert_eq!(s.value(0.3), 3.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Sum<A, B>(pub A, pub B);

impl<A: Signal, B: Signal> Signal for Sum<A, B> {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.0.value(t) + self.1.value(t)
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        match (self.0.next_discontinuity(t), self.1.next_discontinuity(t)) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, None) => a,
            (None, b) => b,
        }
    }
}
