// NaN-safe negated comparisons (`!(x < max)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::ConfigError;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::check;
use crate::error::{Error, Result};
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
    /// Normal `N(mean, std²)` truncated to `[low, high]` (the physical range).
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
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`low`, `high`); [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `high <= low`.
    pub fn uniform(low: f64, high: f64) -> Result<Self> {
        bounds(low, high)?;
        Ok(Self {
            law: ParameterLaw::Uniform { low, high },
        })
    }
    /// `N(mean, std²)` truncated to `[low, high]`; `std > 0`; the interval must hold at
    /// least 1e-6 of the normal's mass (an interval further out in a tail is rejected as a
    /// likely mistake of units or sign; sampling itself would cope with it).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`mean`, `low`, `high`); [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`std`); [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `high <= low`;
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`truncation mass`) below 1e-6.
    pub fn truncated_normal(mean: f64, std: f64, low: f64, high: f64) -> Result<Self> {
        check::finite("mean", mean)?;
        check::positive("std", std)?;
        bounds(low, high)?;
        let mass =
            normal_cdf(standardize(high, mean, std)) - normal_cdf(standardize(low, mean, std));
        if !(mass >= 1e-6) {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "truncation mass",
                value: mass,
                range: "[1e-6, 1]",
            }));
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
    /// Draw a value. Uniform: one `f64` from `rng`; log-normal: one standard normal;
    /// truncated normal: an exact rejection sampler whose proposal suits the interval
    /// (Robert 1995: the normal itself, a uniform, or a translated exponential in a tail),
    /// so every draw costs a bounded expected number of random numbers however little
    /// mass the interval holds; fixed: nothing.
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
            } => {
                let z = truncated_standard_normal(
                    standardize(low, mean, std),
                    standardize(high, mean, std),
                    rng,
                );
                let d = std * z;
                let x = if d.is_finite() {
                    mean + d
                } else {
                    // halves: `std z` overflows although `mean + std z` lies in range
                    2.0 * (0.5 * mean + (0.5 * std) * z)
                };
                // rounding of the map back may step just outside the bounds
                x.clamp(low, high)
            }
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
        Err(Error::Config(ConfigError::EmptyInterval {
            start: low,
            end: high,
        }))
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

/// A standard normal conditioned on `[a, b]` (`a < b`, either may be infinite), by the
/// rejection sampler of Robert (1995), "Simulation of truncated normal variables",
/// *Statistics and Computing* 5, 121–125. The proposal is chosen by the interval:
///
/// - it holds 0 and is wider than `√(2π)`: the standard normal itself;
/// - it holds 0 and is narrower: uniform on `[a, b]`, accepted with `exp(−z²/2)`;
/// - it lies in a tail, `0 ≤ a`: uniform on `[a, b]`, accepted with `exp((a² − z²)/2)`,
///   when the interval is short; otherwise `a + Exp(λ)` with the optimal rate
///   `λ = (a + √(a² + 4))/2`, accepted with `exp(−(z − λ)²/2)` (the case `b ≤ 0` by
///   symmetry).
///
/// Each choice keeps the acceptance rate bounded away from zero for any interval of
/// positive mass, so the expected cost does not grow as the mass shrinks.
fn truncated_standard_normal<R: Rng + ?Sized>(a: f64, b: f64, rng: &mut R) -> f64 {
    // a uniform on (0, 1], safe under `ln`
    let open = |rng: &mut R| 1.0 - rand::RngExt::random::<f64>(rng);
    if a < 0.0 && b > 0.0 {
        if b - a >= (2.0 * core::f64::consts::PI).sqrt() {
            loop {
                let z: f64 = StandardNormal.sample(rng);
                if (a..=b).contains(&z) {
                    return z;
                }
            }
        }
        loop {
            let z = a + (b - a) * (1.0 - open(rng));
            if open(rng) <= (-0.5 * z * z).exp() {
                return z.clamp(a, b);
            }
        }
    }
    // a tail: reflect `b ≤ 0` onto `0 ≤ a`
    let (sign, a, b) = if a >= 0.0 {
        (1.0, a, b)
    } else {
        (-1.0, -b, -a)
    };
    let root = (a * a + 4.0).sqrt();
    let uniform_is_better =
        b - a < 2.0 * 0.5f64.exp() / (a + root) * (0.25 * (a * a - a * root)).exp();
    let z = if uniform_is_better {
        loop {
            let z = a + (b - a) * (1.0 - open(rng));
            // (a² − z²)/2 = (a − z)(a + z)/2, without cancellation
            if open(rng) <= (0.5 * (a - z) * (a + z)).exp() {
                break z.clamp(a, b);
            }
        }
    } else {
        let lambda = 0.5 * (a + root);
        loop {
            let z = a - open(rng).ln() / lambda;
            if z <= b && open(rng) <= (-0.5 * (z - lambda) * (z - lambda)).exp() {
                break z;
            }
        }
    };
    sign * z
}

fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * core::f64::consts::PI).sqrt()
}
