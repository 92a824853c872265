use crate::error::Result;
use crate::excitation::Harmonic;

use super::MeshStiffness;

/// Square-wave mesh stiffness (Eq. 2.18, Fig. 2.1): the double-tooth level during the
/// first `double_fraction · period` of each period (starting at `phase`), the
/// single-tooth level for the rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareWave {
    double_tooth: f64,
    single_tooth: f64,
    period: f64,
    double_fraction: f64,
    phase: f64,
}

impl SquareWave {
    /// Levels `double_tooth > 0`, `single_tooth > 0`, `period > 0`, `double_fraction ∈ (0, 1)`.
    pub fn new(
        double_tooth: f64,
        single_tooth: f64,
        period: f64,
        double_fraction: f64,
    ) -> Result<Self> {
        todo!()
    }
    /// As [`SquareWave::new`] with the contact ratio `ε ∈ (1, 2)`: double-tooth fraction `ε − 1`.
    pub fn from_contact_ratio(
        double_tooth: f64,
        single_tooth: f64,
        period: f64,
        contact_ratio: f64,
    ) -> Result<Self> {
        todo!()
    }
    /// Shift the pattern so that a double-tooth interval starts at `phase` (finite).
    pub fn with_phase(self, phase: f64) -> Result<Self> {
        todo!()
    }
    /// Double-tooth level.
    pub fn double_tooth(&self) -> f64 {
        self.double_tooth
    }
    /// Single-tooth level.
    pub fn single_tooth(&self) -> f64 {
        self.single_tooth
    }
    /// Fraction of a period with two tooth pairs in contact.
    pub fn double_fraction(&self) -> f64 {
        self.double_fraction
    }
    /// Start of a double-tooth interval.
    pub fn phase(&self) -> f64 {
        self.phase
    }
    /// The switch points in the open interval `(s0, s1)`, increasing.
    pub fn switches(&self, s0: f64, s1: f64) -> impl Iterator<Item = f64> + '_ {
        let _ = (s0, s1);
        core::iter::empty()
    }
}

impl MeshStiffness for SquareWave {
    fn stiffness(&self, s: f64) -> f64 {
        todo!()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn mean(&self) -> f64 {
        todo!()
    }
    fn next_switch(&self, s: f64) -> Option<f64> {
        todo!()
    }
}

/// Fourier-series mesh stiffness `k(s) = k0 + Σ_j a_j cos(ω_j s + φ_j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierStiffness {
    mean: f64,
    period: f64,
    harmonics: Vec<Harmonic>,
}

impl FourierStiffness {
    /// `mean > 0`, `period > 0`, harmonics whose frequencies are integer multiples of
    /// `2π/period` and whose amplitudes sum to less than `mean` (so `k > 0`).
    pub fn new(mean: f64, period: f64, harmonics: &[Harmonic]) -> Result<Self> {
        todo!()
    }
    /// The first `n` harmonics of a square wave's Fourier series.
    pub fn from_square_wave(square: &SquareWave, n: usize) -> Result<Self> {
        todo!()
    }
    /// The harmonics.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }
}

impl MeshStiffness for FourierStiffness {
    fn stiffness(&self, s: f64) -> f64 {
        todo!()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn mean(&self) -> f64 {
        self.mean
    }
    fn next_switch(&self, _s: f64) -> Option<f64> {
        None
    }
}

/// How a tabulated stiffness is interpolated between its nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Piecewise constant: the value of the node at or before `s`.
    Step,
    /// Piecewise linear, periodic (the last node joins the first one period later).
    Linear,
}

/// A user-tabulated periodic mesh stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedStiffness {
    period: f64,
    nodes: Vec<f64>,
    values: Vec<f64>,
    interpolation: Interpolation,
}

impl TabulatedStiffness {
    /// Nodes strictly increasing in `[0, period)`, starting at 0; values `> 0`; at least two
    /// nodes; equal lengths.
    pub fn new(
        period: f64,
        nodes: &[f64],
        values: &[f64],
        interpolation: Interpolation,
    ) -> Result<Self> {
        todo!()
    }
}

impl MeshStiffness for TabulatedStiffness {
    fn stiffness(&self, s: f64) -> f64 {
        todo!()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn mean(&self) -> f64 {
        todo!()
    }
    fn next_switch(&self, s: f64) -> Option<f64> {
        todo!()
    }
}
