use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};

use super::Signal;

/// A constant signal `s(t) = c`.
///
/// # Example
///
/// ```
/// use geardyn::excitation::{Constant, Signal};
///
/// let load = Constant::new(2.0e4)?;
/// assert_eq!(load.value(0.3), 2.0e4);
/// assert!(Constant::new(f64::NAN).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Constant {
    value: f64,
}

impl Constant {
    /// A constant signal of value `value` (finite).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`value`) if `value` is NaN or infinite.
    pub fn new(value: f64) -> Result<Self> {
        Ok(Self {
            value: check::finite("value", value)?,
        })
    }
    /// The value.
    pub fn get(&self) -> f64 {
        self.value
    }
}

impl Signal for Constant {
    #[inline]
    fn value(&self, _t: f64) -> f64 {
        self.value
    }
}

/// One harmonic `a cos(ω t + φ)` (or `a sin(ω t + φ)`, see [`FourierForm`]).
///
/// Amplitude `a` in the unit of the signal, `ω` in rad/s (or rad per unit of the
/// argument), `φ` in rad.
///
/// # Example
///
/// ```
/// use geardyn::excitation::Harmonic;
///
/// // 80 cos(100 t + π/2), a harmonic of Eq. 3.24
/// let h = Harmonic::new(80.0, 100.0, core::f64::consts::FRAC_PI_2)?;
/// assert_eq!(h.omega(), 100.0);
/// assert!(Harmonic::new(80.0, 0.0, 0.0).is_err()); // ω must be > 0
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Harmonic {
    amplitude: f64,
    omega: f64,
    phase: f64,
}

impl Harmonic {
    /// Amplitude `a` (finite), angular frequency `ω > 0` (rad/s), phase `φ` (finite, rad).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a NaN or infinite `amplitude`, `omega` or `phase`;
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`omega`) for `ω <= 0`.
    pub fn new(amplitude: f64, omega: f64, phase: f64) -> Result<Self> {
        Ok(Self {
            amplitude: check::finite("amplitude", amplitude)?,
            omega: check::positive("omega", omega)?,
            phase: check::finite("phase", phase)?,
        })
    }
    /// Amplitude.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    /// Angular frequency.
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// Phase.
    pub fn phase(&self) -> f64 {
        self.phase
    }
}

/// Whether a Fourier series is written with cosines (Eqs. 2.19, 3.18) or sines (Eq. 3.12).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum FourierForm {
    /// `a0 + Σ a_j cos(ω_j t + φ_j)`.
    Cosine,
    /// `a0 + Σ a_j sin(ω_j t + φ_j)`.
    Sine,
}

/// A finite Fourier series `a0 + Σ a_j cos(ω_j t + φ_j)` (or with sines), with exact
/// derivatives and antiderivative (Eqs. 1.11, 2.19, 3.12, 3.18).
///
/// Cosine form ([`FourierSeries::cosine`]):
///
/// - `s(t) = a0 + Σ a_j cos(ω_j t + φ_j)`
/// - `ṡ(t) = −Σ a_j ω_j sin(ω_j t + φ_j)`
/// - `s̈(t) = −Σ a_j ω_j² cos(ω_j t + φ_j)`
/// - `∫₀ᵗ s = a0 t + Σ (a_j/ω_j) [sin(ω_j t + φ_j) − sin φ_j]`
///
/// Sine form ([`FourierSeries::sine`]): `s(t) = a0 + Σ a_j sin(ω_j t + φ_j)`,
/// `ṡ = Σ a_j ω_j cos(·)`, `s̈ = −Σ a_j ω_j² sin(·)`,
/// `∫₀ᵗ s = a0 t + Σ (a_j/ω_j) [cos φ_j − cos(ω_j t + φ_j)]`.
///
/// The differences of sines (cosines) in the antiderivative are evaluated in product
/// form (`sin x − sin y = 2 cos((x+y)/2) sin((x−y)/2)`), so short intervals lose no
/// digits to cancellation.
///
/// # Example
///
/// ```
/// use core::f64::consts::FRAC_PI_2;
/// use geardyn::excitation::{FourierSeries, Harmonic};
///
/// // the speed profile of Eq. 3.24 (rad/s)
/// let s = FourierSeries::cosine(
///     800.0,
///     &[Harmonic::new(80.0, 100.0, FRAC_PI_2)?, Harmonic::new(20.0, 80.0, FRAC_PI_2)?],
/// )?;
/// assert!((s.eval(0.0) - 800.0).abs() < 1e-12);
/// // ∫₀ᵗ s = 800 t + 0.8 (cos 100t − 1) + 0.25 (cos 80t − 1)
/// let t: f64 = 0.013;
/// let exact = 800.0 * t + 0.8 * ((100.0 * t).cos() - 1.0) + 0.25 * ((80.0 * t).cos() - 1.0);
/// assert!((s.integral(t) - exact).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FourierSeries {
    mean: f64,
    harmonics: Vec<Harmonic>,
    form: FourierForm,
}

impl FourierSeries {
    /// `a0 + Σ a_j cos(ω_j t + φ_j)` (Eqs. 2.19, 3.18, 3.24).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`mean`) for a non-finite `a0`; [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`harmonics`) if `|a0| + Σ|a_j|`, `Σ|a_j| ω_j`, `Σ|a_j| ω_j²` or `Σ|a_j|/ω_j`
    /// overflows (the signal, a derivative or the antiderivative would not be finite).
    pub fn cosine(mean: f64, harmonics: &[Harmonic]) -> Result<Self> {
        Self::build(mean, harmonics, FourierForm::Cosine)
    }
    /// `a0 + Σ a_j sin(ω_j t + φ_j)` (Eq. 3.12).
    ///
    /// # Errors
    ///
    /// As [`FourierSeries::cosine`].
    pub fn sine(mean: f64, harmonics: &[Harmonic]) -> Result<Self> {
        Self::build(mean, harmonics, FourierForm::Sine)
    }

    fn build(mean: f64, harmonics: &[Harmonic], form: FourierForm) -> Result<Self> {
        check::finite("mean", mean)?;
        let mut sum = mean.abs();
        let mut d1 = 0.0_f64;
        let mut d2 = 0.0_f64;
        let mut int = 0.0_f64;
        for h in harmonics {
            let a = h.amplitude.abs();
            sum += a;
            d1 += a * h.omega;
            d2 += a * h.omega * h.omega;
            int += a / h.omega;
        }
        for value in [sum, d1, d2, 2.0 * int] {
            if !value.is_finite() {
                return Err(Error::Config(ConfigError::NotFinite {
                    name: "harmonics",
                    value,
                }));
            }
        }
        Ok(Self {
            mean,
            harmonics: harmonics.to_vec(),
            form,
        })
    }

    /// The constant term `a0`.
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// The harmonics.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }
    /// The form.
    pub fn form(&self) -> FourierForm {
        self.form
    }
    /// `Σ|a_j|`, the largest possible deviation of `s(t)` from `a0`.
    #[inline]
    pub fn amplitude_sum(&self) -> f64 {
        self.harmonics.iter().map(|h| h.amplitude.abs()).sum()
    }
    /// Value at `t`: `a0 + Σ a_j cos(ω_j t + φ_j)` (or `sin`).
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        let mut v = self.mean;
        match self.form {
            FourierForm::Cosine => {
                for h in &self.harmonics {
                    v += h.amplitude * (h.omega * t + h.phase).cos();
                }
            }
            FourierForm::Sine => {
                for h in &self.harmonics {
                    v += h.amplitude * (h.omega * t + h.phase).sin();
                }
            }
        }
        v
    }
    /// Exact first derivative at `t`: `−Σ a_j ω_j sin(ω_j t + φ_j)` (cosine form) or
    /// `Σ a_j ω_j cos(ω_j t + φ_j)` (sine form).
    #[inline]
    pub fn derivative(&self, t: f64) -> f64 {
        let mut v = 0.0;
        match self.form {
            FourierForm::Cosine => {
                for h in &self.harmonics {
                    v -= h.amplitude * h.omega * (h.omega * t + h.phase).sin();
                }
            }
            FourierForm::Sine => {
                for h in &self.harmonics {
                    v += h.amplitude * h.omega * (h.omega * t + h.phase).cos();
                }
            }
        }
        v
    }
    /// Exact second derivative at `t`: `−Σ a_j ω_j² cos(ω_j t + φ_j)` (or `sin`).
    #[inline]
    pub fn second_derivative(&self, t: f64) -> f64 {
        let mut v = 0.0;
        match self.form {
            FourierForm::Cosine => {
                for h in &self.harmonics {
                    v -= h.amplitude * h.omega * h.omega * (h.omega * t + h.phase).cos();
                }
            }
            FourierForm::Sine => {
                for h in &self.harmonics {
                    v -= h.amplitude * h.omega * h.omega * (h.omega * t + h.phase).sin();
                }
            }
        }
        v
    }
    /// Exact antiderivative `∫₀ᵗ s(τ) dτ` (zero at `t = 0`).
    #[inline]
    pub fn integral(&self, t: f64) -> f64 {
        self.integral_between(0.0, t)
    }
    /// Exact definite integral `∫_{t0}^{t1} s(τ) dτ` (negative if `t1 < t0`).
    ///
    /// Each harmonic contributes `(2 a_j/ω_j) cos(ω_j (t0+t1)/2 + φ_j) sin(ω_j (t1−t0)/2)`
    /// (cosine form) or `(2 a_j/ω_j) sin(ω_j (t0+t1)/2 + φ_j) sin(ω_j (t1−t0)/2)` (sine
    /// form), the product form of the difference of the antiderivative at both ends.
    #[inline]
    pub fn integral_between(&self, t0: f64, t1: f64) -> f64 {
        let dt = t1 - t0;
        let mid = 0.5 * t0 + 0.5 * t1;
        let mut v = self.mean * dt;
        match self.form {
            FourierForm::Cosine => {
                for h in &self.harmonics {
                    v += 2.0 * h.amplitude / h.omega
                        * (h.omega * mid + h.phase).cos()
                        * (0.5 * h.omega * dt).sin();
                }
            }
            FourierForm::Sine => {
                for h in &self.harmonics {
                    v += 2.0 * h.amplitude / h.omega
                        * (h.omega * mid + h.phase).sin()
                        * (0.5 * h.omega * dt).sin();
                }
            }
        }
        v
    }
}

impl Signal for FourierSeries {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.eval(t)
    }
}

/// The stored forms of the signals, read back through their constructors.
#[cfg(feature = "serde")]
mod stored {
    use super::*;
    use crate::serde_io::constructed_deserialize;

    #[derive(serde::Deserialize)]
    pub(super) struct RawConstant {
        value: f64,
    }
    constructed_deserialize!(Constant, RawConstant, "constant", |r| Constant::new(
        r.value
    ));

    #[derive(serde::Deserialize)]
    pub(super) struct RawHarmonic {
        amplitude: f64,
        omega: f64,
        phase: f64,
    }
    constructed_deserialize!(Harmonic, RawHarmonic, "harmonic", |r| Harmonic::new(
        r.amplitude,
        r.omega,
        r.phase
    ));

    #[derive(serde::Deserialize)]
    pub(super) struct RawSeries {
        mean: f64,
        harmonics: Vec<Harmonic>,
        form: FourierForm,
    }
    constructed_deserialize!(FourierSeries, RawSeries, "Fourier series", |r| {
        FourierSeries::build(r.mean, &r.harmonics, r.form)
    });
}
