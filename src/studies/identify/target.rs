//! What is identified and from what: the published numbers ([`Target`]), our predictions
//! of them ([`Estimate`]) and the unknowns ([`Unknown`]).

use crate::check;
use crate::error::{ConfigError, DataError, Error, Result};

/// How a target's residual is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `ln(ours / printed)`: a positive quantity, whose relative error matters.
    Log,
    /// `ours − printed`: a signed quantity.
    Linear,
}

/// The model discrepancy a target is allowed (added in quadrature to its precision and to
/// our standard error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discrepancy {
    /// None: only precision and standard error.
    None,
    /// A fraction of the printed value.
    Relative(f64),
    /// An absolute amount, in the target's unit.
    Absolute(f64),
}

/// One published number.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub(super) name: String,
    pub(super) value: f64,
    precision: f64,
    pub(super) scale: Scale,
    discrepancy: Discrepancy,
}

impl Target {
    /// A target with an explicit precision (absolute, `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] (`value`, `precision`), [`ConfigError::Negative`] (`precision`),
    /// [`ConfigError::NotPositive`] (`value`) on the log scale.
    pub fn new(name: impl Into<String>, value: f64, precision: f64, scale: Scale) -> Result<Self> {
        check::finite("value", value)?;
        if scale == Scale::Log {
            check::positive("value", value)?;
        }
        check::non_negative("precision", precision)?;
        Ok(Self {
            name: name.into(),
            value,
            precision,
            scale,
            discrepancy: Discrepancy::None,
        })
    }

    /// A target as printed: `"0.0515"` is 0.0515 with precision 5×10⁻⁵ (half a unit of
    /// the last digit), `"1.0655e-5"` is 1.0655×10⁻⁵ ± 5×10⁻¹⁰, `"93"` is 93 ± 0.5.
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`] if `printed` is not a decimal number; the errors of
    /// [`Target::new`].
    pub fn printed(name: impl Into<String>, printed: &str, scale: Scale) -> Result<Self> {
        let text = printed.trim();
        let bad = || {
            Error::Data(DataError::Parse {
                what: "printed number",
                text: printed.to_string(),
            })
        };
        let value: f64 = text.parse().map_err(|_| bad())?;
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().map_err(|_| bad())?),
            None => (text, 0),
        };
        let decimals = mantissa.find('.').map_or(0, |i| mantissa.len() - i - 1) as i32;
        let precision = 0.5 * 10f64.powi(exponent - decimals);
        Self::new(name, value, precision, scale)
    }

    /// Allow a model discrepancy.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`discrepancy`).
    pub fn with_discrepancy(self, discrepancy: Discrepancy) -> Result<Self> {
        match discrepancy {
            Discrepancy::Relative(v) | Discrepancy::Absolute(v) => {
                check::non_negative("discrepancy", v)?;
            }
            Discrepancy::None => {}
        }
        Ok(Self {
            discrepancy,
            ..self
        })
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The printed value.
    pub fn value(&self) -> f64 {
        self.value
    }
    /// The printing precision.
    pub fn precision(&self) -> f64 {
        self.precision
    }
    /// The scale.
    pub fn scale(&self) -> Scale {
        self.scale
    }
    /// The allowed discrepancy.
    pub fn discrepancy(&self) -> Discrepancy {
        self.discrepancy
    }

    /// The allowed discrepancy as an absolute amount.
    fn discrepancy_abs(&self) -> f64 {
        match self.discrepancy {
            Discrepancy::None => 0.0,
            Discrepancy::Relative(f) => f * self.value.abs(),
            Discrepancy::Absolute(a) => a,
        }
    }

    /// `(residual, s)` of a prediction; `s` in the residual's own scale.
    pub(super) fn residual(&self, ours: Estimate) -> (f64, f64) {
        let d = self.discrepancy_abs();
        match self.scale {
            Scale::Log => {
                if !(ours.value > 0.0 && ours.value.is_finite()) {
                    return (f64::INFINITY, f64::NAN);
                }
                let s = ((self.precision / self.value).powi(2)
                    + (ours.se / ours.value).powi(2)
                    + (d / self.value).powi(2))
                .sqrt();
                ((ours.value / self.value).ln() / s, s)
            }
            Scale::Linear => {
                let s = (self.precision.powi(2) + ours.se.powi(2) + d.powi(2)).sqrt();
                ((ours.value - self.value) / s, s)
            }
        }
    }
}

/// A prediction: value and standard error (0 for a deterministic number).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub se: f64,
}

impl Estimate {
    /// A deterministic prediction.
    pub fn exact(value: f64) -> Self {
        Self { value, se: 0.0 }
    }
    /// A prediction with a standard error.
    pub fn new(value: f64, se: f64) -> Self {
        Self { value, se }
    }
}

/// One unknown value, with its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub(super) name: String,
    pub(super) initial: f64,
    lower: f64,
    upper: f64,
    pub(super) log: bool,
}

impl Unknown {
    fn new(name: String, initial: f64, lower: f64, upper: f64, log: bool) -> Result<Self> {
        check::finite("initial", initial)?;
        check::finite("lower", lower)?;
        check::finite("upper", upper)?;
        if log {
            check::positive("lower", lower)?;
        }
        if !(lower < upper) {
            return Err(Error::Config(ConfigError::EmptyInterval {
                start: lower,
                end: upper,
            }));
        }
        if !(initial >= lower && initial <= upper) {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "initial",
                value: initial,
                range: "[lower, upper]",
            }));
        }
        Ok(Self {
            name,
            initial,
            lower,
            upper,
            log,
        })
    }

    /// A positive unknown fitted in `ln u` (its uncertainty is a factor).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`]; [`ConfigError::NotPositive`] (`lower`); [`ConfigError::EmptyInterval`]
    /// unless `lower < upper`; [`ConfigError::OutOfRange`] (`initial`) outside the bounds.
    pub fn log(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Result<Self> {
        Self::new(name.into(), initial, lower, upper, true)
    }

    /// An unknown fitted in `u`.
    ///
    /// # Errors
    ///
    /// As [`Unknown::log`], without the positivity of `lower`.
    pub fn linear(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Result<Self> {
        Self::new(name.into(), initial, lower, upper, false)
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub(super) fn to_internal(&self, u: f64) -> f64 {
        if self.log {
            u.ln()
        } else {
            u
        }
    }
    pub(super) fn to_external(&self, z: f64) -> f64 {
        if self.log {
            z.exp()
        } else {
            z
        }
    }
    pub(super) fn inside(&self, u: f64) -> bool {
        u >= self.lower && u <= self.upper
    }
    /// The default simplex step and difference step in internal coordinates.
    pub(super) fn steps(&self) -> (f64, f64) {
        if self.log {
            (0.2, 1e-2)
        } else {
            let w = self.upper - self.lower;
            (0.1 * w, 1e-3 * w)
        }
    }
}
