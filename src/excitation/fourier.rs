use crate::error::Result;

use super::Signal;

/// A constant signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant {
    value: f64,
}

impl Constant {
    /// A constant signal of value `value` (finite).
    pub fn new(value: f64) -> Result<Self> {
        todo!()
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    amplitude: f64,
    omega: f64,
    phase: f64,
}

impl Harmonic {
    /// Amplitude `a` (finite), angular frequency `ω > 0` (rad/s), phase `φ` (finite, rad).
    pub fn new(amplitude: f64, omega: f64, phase: f64) -> Result<Self> {
        todo!()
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
pub enum FourierForm {
    /// `a0 + Σ a_j cos(ω_j t + φ_j)`.
    Cosine,
    /// `a0 + Σ a_j sin(ω_j t + φ_j)`.
    Sine,
}

/// A finite Fourier series `a0 + Σ a_j cos(ω_j t + φ_j)` (or with sines), with exact
/// derivatives and antiderivative.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierSeries {
    mean: f64,
    harmonics: Vec<Harmonic>,
    form: FourierForm,
}

impl FourierSeries {
    /// `a0 + Σ a_j cos(ω_j t + φ_j)`.
    pub fn cosine(mean: f64, harmonics: &[Harmonic]) -> Result<Self> {
        todo!()
    }
    /// `a0 + Σ a_j sin(ω_j t + φ_j)`.
    pub fn sine(mean: f64, harmonics: &[Harmonic]) -> Result<Self> {
        todo!()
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
    /// Value at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        todo!()
    }
    /// Exact first derivative at `t`.
    pub fn derivative(&self, t: f64) -> f64 {
        todo!()
    }
    /// Exact second derivative at `t`.
    pub fn second_derivative(&self, t: f64) -> f64 {
        todo!()
    }
    /// Exact antiderivative `∫₀ᵗ s(τ) dτ` (zero at `t = 0`).
    pub fn integral(&self, t: f64) -> f64 {
        todo!()
    }
}

impl Signal for FourierSeries {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.eval(t)
    }
}
