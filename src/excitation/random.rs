// NaN-safe negated comparisons (`!(x < max)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{check, Error, Result};
use crate::special::normal_cdf;

/// The distribution of a parameter drawn once per path: the "statistical model" of an
/// internal factor (friction coefficient, damping, stiffness level, backlash; Sections
/// 1.1.5 and 1.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ParameterLaw {
    /// Always the same value.
    Fixed(f64),
    /// Uniform on `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal `N(mean, std²)` truncated to `[low, high]` by rejection (the physical range).
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal.
        std: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Log-normal with the given mean and coefficient of variation (always positive).
    LogNormal {
        /// Mean.
        mean: f64,
        /// Coefficient of variation `std / mean`.
        cv: f64,
    },
}

/// A random parameter: a validated [`ParameterLaw`] that draws from an injected RNG.
///
/// ```
/// use geardyn::excitation::RandomParameter;
/// use rand::SeedableRng;
/// let mu = RandomParameter::uniform(0.02, 0.08)?;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
/// let x = mu.sample(&mut rng);
/// assert!((0.02..0.08).contains(&x));
/// assert_eq!(mu.mean(), 0.05);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomParameter {
    law: ParameterLaw,
}

impl RandomParameter {
    /// A fixed value (finite).
    pub fn fixed(value: f64) -> Result<Self> {
        check::finite("value", value)?;
        Ok(Self {
            law: ParameterLaw::Fixed(value),
        })
    }
    /// Uniform on `[low, high)`, `low < high`, both finite.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] (`low`, `high`); [`Error::EmptyInterval`] if `high <= low`.
    pub fn uniform(low: f64, high: f64) -> Result<Self> {
        bounds(low, high)?;
        Ok(Self {
            law: ParameterLaw::Uniform { low, high },
        })
    }
    /// `N(mean, std²)` truncated to `[low, high]`; `std > 0`; the interval must hold at
    /// least 1e-6 of the normal's mass (so rejection terminates quickly).
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] (`mean`, `low`, `high`); [`Error::NotFinite`] /
    /// [`Error::NotPositive`] (`std`); [`Error::EmptyInterval`] if `high <= low`;
    /// [`Error::OutOfRange`] (`truncation mass`) below 1e-6.
    pub fn truncated_normal(mean: f64, std: f64, low: f64, high: f64) -> Result<Self> {
        check::finite("mean", mean)?;
        check::positive("std", std)?;
        bounds(low, high)?;
        let mass =
            normal_cdf(standardize(high, mean, std)) - normal_cdf(standardize(low, mean, std));
        if !(mass >= 1e-6) {
            return Err(Error::OutOfRange {
                name: "truncation mass",
                value: mass,
                range: "[1e-6, 1]",
            });
        }
        Ok(Self {
            law: ParameterLaw::TruncatedNormal {
                mean,
                std,
                low,
                high,
            },
        })
    }
    /// Log-normal with mean `> 0` and coefficient of variation `cv > 0`.
    pub fn log_normal(mean: f64, cv: f64) -> Result<Self> {
        check::positive("mean", mean)?;
        check::positive("cv", cv)?;
        Ok(Self {
            law: ParameterLaw::LogNormal { mean, cv },
        })
    }
    /// The law.
    pub fn law(&self) -> ParameterLaw {
        self.law
    }
    /// The exact mean of the law.
    pub fn mean(&self) -> f64 {
        match self.law {
            ParameterLaw::Fixed(v) => v,
            // Halves first: `low + high` may overflow.
            ParameterLaw::Uniform { low, high } => 0.5 * low + 0.5 * high,
            ParameterLaw::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                let (a, b) = (standardize(low, mean, std), standardize(high, mean, std));
                let z = normal_cdf(b) - normal_cdf(a);
                let r = (normal_pdf(a) - normal_pdf(b)) / z;
                // halves first: `mean + std · r` lies in [low, high] but its terms may
                // overflow separately
                (2.0 * (0.5 * mean + (0.5 * std) * r)).clamp(low, high)
            }
            ParameterLaw::LogNormal { mean, .. } => mean,
        }
    }
    /// Draw a value. Uniform: one `f64` from `rng`; normal laws: standard normals until one
    /// falls in range (truncated) or exactly one (log-normal); fixed: nothing.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self.law {
            ParameterLaw::Fixed(v) => v,
            ParameterLaw::Uniform { low, high } => {
                let u: f64 = rand::RngExt::random(rng);
                let span = high - low;
                let x = if span.is_finite() {
                    low + span * u
                } else {
                    // `high − low` overflows only for bounds of opposite signs, where
                    // the convex combination cannot.
                    low * (1.0 - u) + high * u
                };
                // Rounding may land on `high`; the interval is half-open.
                if x < high {
                    x
                } else {
                    high.next_down().max(low)
                }
            }
            ParameterLaw::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => loop {
                let z: f64 = StandardNormal.sample(rng);
                // halves first: `mean + std z` may overflow although it lies in range
                let x = 2.0 * (0.5 * mean + (0.5 * std) * z);
                if (low..=high).contains(&x) {
                    break x;
                }
            },
            ParameterLaw::LogNormal { mean, cv } => {
                // ln(1 + cv²), without overflowing cv² for a large cv.
                let s2 = if cv < 1.0 {
                    (cv * cv).ln_1p()
                } else {
                    2.0 * cv.ln() + (cv * cv).recip().ln_1p()
                };
                let m = mean.ln() - 0.5 * s2;
                let z: f64 = StandardNormal.sample(rng);
                (m + s2.sqrt() * z).exp()
            }
        }
    }
}

/// `low < high`, both finite, each named as the constructors name it.
fn bounds(low: f64, high: f64) -> Result<()> {
    check::finite("low", low)?;
    check::finite("high", high)?;
    if high > low {
        Ok(())
    } else {
        Err(Error::EmptyInterval {
            start: low,
            end: high,
        })
    }
}

/// `(x − mean) / std`, without overflow of the difference (halves then) and without the
/// `0/0` that halving a subnormal `std` would give.
fn standardize(x: f64, mean: f64, std: f64) -> f64 {
    let d = x - mean;
    if d.is_finite() {
        d / std
    } else {
        (0.5 * x - 0.5 * mean) / (0.5 * std)
    }
}

fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * core::f64::consts::PI).sqrt()
}
