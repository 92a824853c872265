use crate::error::ConfigError;
use core::f64::consts::{PI, TAU};

use crate::check;
use crate::error::{Error, Result};
use crate::excitation::Harmonic;

use super::{next_on_lattice, MeshStiffness};

/// Square-wave mesh stiffness (Eq. 2.18, Fig. 2.1): the double-tooth level during the
/// first `double_fraction · period` of each period (starting at `phase`), the
/// single-tooth level for the rest.
///
/// With `x = (s − phase) mod period` and `f` the double-tooth fraction:
/// `k(s) = k_double` for `x < f · period`, `k_single` otherwise (N/m). The mean over a
/// period is `f k_double + (1 − f) k_single`; the switch points are
/// `phase + n · period` and `phase + n · period + f · period`. The argument `s` is a
/// roll angle (rad) or a time at constant speed (s); `period` is in the same unit.
///
/// Eq. 2.18 names the levels `k1`, `k2` and calls `φm` the single-tooth duration in
/// Section 2.2 but the double-tooth one in Section 3.2.1; this type names the levels,
/// so no order is implied.
///
/// # Example
///
/// ```
/// use geardyn::mesh::{MeshStiffness, SquareWave};
///
/// // Table 3.3 levels, contact ratio 1.6, mesh period 1 ms
/// let k = SquareWave::from_contact_ratio(1.6e8, 0.9e8, 1.0e-3, 1.6)?;
/// assert_eq!(k.stiffness(0.1e-3), 1.6e8);
/// assert_eq!(k.stiffness(0.7e-3), 0.9e8);
/// assert!((k.mean() - (0.6 * 1.6e8 + 0.4 * 0.9e8)).abs() < 1e-6);
/// let w = k.next_switch(0.1e-3).unwrap();
/// assert!((w - 0.6e-3).abs() < 1e-18);
/// let jumps: Vec<f64> = k.switches(0.0, 2.0e-3).collect();
/// assert_eq!(jumps.len(), 3); // 0.6, 1.0, 1.6 ms
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SquareWave {
    double_tooth: f64,
    single_tooth: f64,
    period: f64,
    double_fraction: f64,
    phase: f64,
}

impl SquareWave {
    /// Levels `double_tooth > 0`, `single_tooth > 0`, `period > 0`, `double_fraction ∈ (0, 1)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) naming `double_tooth`,
    /// `single_tooth` or `period`; [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`double_fraction`) outside
    /// `(0, 1)`.
    pub fn new(
        double_tooth: f64,
        single_tooth: f64,
        period: f64,
        double_fraction: f64,
    ) -> Result<Self> {
        check::positive("double_tooth", double_tooth)?;
        check::positive("single_tooth", single_tooth)?;
        check::positive("period", period)?;
        check::open_range("double_fraction", double_fraction, 0.0, 1.0, "(0, 1)")?;
        Ok(Self {
            double_tooth,
            single_tooth,
            period,
            double_fraction,
            phase: 0.0,
        })
    }
    /// As [`SquareWave::new`] with the contact ratio `ε ∈ (1, 2)`: double-tooth fraction `ε − 1`.
    ///
    /// # Errors
    ///
    /// As [`SquareWave::new`]; [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`contact_ratio`) outside `(1, 2)`.
    pub fn from_contact_ratio(
        double_tooth: f64,
        single_tooth: f64,
        period: f64,
        contact_ratio: f64,
    ) -> Result<Self> {
        check::open_range("contact_ratio", contact_ratio, 1.0, 2.0, "(1, 2)")?;
        Self::new(double_tooth, single_tooth, period, contact_ratio - 1.0)
    }
    /// Shift the pattern so that a double-tooth interval starts at `phase` (finite).
    ///
    /// The phase is stored reduced to `[0, period)` (the same pattern, better conditioned);
    /// [`SquareWave::phase`] returns the reduced value.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`phase`).
    pub fn with_phase(self, phase: f64) -> Result<Self> {
        check::finite("phase", phase)?;
        let mut p = phase.rem_euclid(self.period);
        let inside = p < self.period;
        if !inside {
            p = 0.0;
        }
        Ok(Self { phase: p, ..self })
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
    /// Start of a double-tooth interval, in `[0, period)`.
    pub fn phase(&self) -> f64 {
        self.phase
    }
    /// The switch points in the open interval `(s0, s1)`, increasing (each one is
    /// [`MeshStiffness::next_switch`] of the previous one). Empty if `s1 <= s0` or either
    /// is not finite.
    pub fn switches(&self, s0: f64, s1: f64) -> impl Iterator<Item = f64> + '_ {
        let first = if s1.is_finite() {
            self.next_switch(s0)
        } else {
            None
        };
        core::iter::successors(first, move |&w| self.next_switch(w)).take_while(move |&w| w < s1)
    }
}

impl MeshStiffness for SquareWave {
    /// `k(s)` (Eq. 2.18); NaN for a non-finite `s`.
    #[inline]
    fn stiffness(&self, s: f64) -> f64 {
        let x = (s - self.phase).rem_euclid(self.period);
        if x.is_nan() {
            return f64::NAN;
        }
        if x < self.double_fraction * self.period {
            self.double_tooth
        } else {
            self.single_tooth
        }
    }
    #[inline]
    fn period(&self) -> f64 {
        self.period
    }
    /// `f k_double + (1 − f) k_single`.
    #[inline]
    fn mean(&self) -> f64 {
        self.double_fraction * self.double_tooth + (1.0 - self.double_fraction) * self.single_tooth
    }
    /// The next of `phase + n·period`, `phase + n·period + f·period` strictly after `s`
    /// (O(1)); `None` for a non-finite `s`.
    #[inline]
    fn next_switch(&self, s: f64) -> Option<f64> {
        let a = next_on_lattice(s, self.period, self.phase)?;
        let b = next_on_lattice(
            s,
            self.period,
            self.phase + self.double_fraction * self.period,
        )?;
        Some(a.min(b))
    }
}

/// Largest number of harmonics [`FourierStiffness::from_square_wave`] accepts.
const MAX_SQUARE_WAVE_HARMONICS: usize = 512;
/// Budget (harmonics × grid points) of the positivity certificate of
/// [`FourierStiffness::new`].
const CERTIFICATE_BUDGET: usize = 1 << 24;

/// Fourier-series mesh stiffness `k(s) = k0 + Σ_j a_j cos(ω_j s + φ_j)` (N/m).
///
/// Every `ω_j` is an integer multiple `m_j · 2π/period` (checked to a relative tolerance
/// of 1e-9 and then snapped to the exact multiple, so the series is periodic to rounding).
/// `k` must be positive everywhere: [`FourierStiffness::new`] accepts the series if
/// `Σ|a_j| < k0`, or else if a grid certificate proves `min k > 0` (see there).
///
/// # Example
///
/// ```
/// use geardyn::mesh::{FourierStiffness, MeshStiffness, SquareWave};
///
/// let sq = SquareWave::new(1.6e8, 0.9e8, 1.0e-3, 0.6)?;
/// let k = FourierStiffness::from_square_wave(&sq, 15)?;
/// assert_eq!(k.mean(), sq.mean());
/// assert!((k.stiffness(0.3e-3) - 1.6e8).abs() < 0.05e8);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FourierStiffness {
    mean: f64,
    period: f64,
    harmonics: Vec<Harmonic>,
}

impl FourierStiffness {
    /// `mean > 0`, `period > 0`, harmonics whose frequencies are integer multiples of
    /// `2π/period` and whose amplitudes sum to less than `mean` (so `k > 0`).
    ///
    /// If `Σ|a_j| >= mean`, positivity is certified instead on a grid of `M` points
    /// (`M = 32 · max m_j + 64`, spacing `h`): with `Lk = Σ|a_j| ω_j` a Lipschitz bound of
    /// `k`, the series is accepted iff `min_i (k(s_i) + k(s_{i+1}) − Lk h) / 2 > 0`, a
    /// rigorous lower bound of `min k` (up to rounding). The certificate is skipped (and
    /// the series rejected) when it would cost more than 2²⁴ harmonic evaluations.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for `mean` or `period`;
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`omega`) for a frequency that is not a positive integer
    /// multiple of `2π/period`; [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`harmonics`, value = the certified
    /// lower bound of `k`, or `Σ|a_j|` when no certificate was tried) when `k > 0` cannot
    /// be established.
    pub fn new(mean: f64, period: f64, harmonics: &[Harmonic]) -> Result<Self> {
        check::positive("mean", mean)?;
        check::positive("period", period)?;
        let w0 = TAU / period;
        if !w0.is_finite() {
            return Err(Error::Config(ConfigError::NotFinite {
                name: "period",
                value: w0,
            }));
        }
        let mut snapped = Vec::with_capacity(harmonics.len());
        let mut max_m = 0.0_f64;
        let mut amp_sum = 0.0_f64;
        let mut lip = 0.0_f64;
        for h in harmonics {
            let ratio = h.omega() / w0;
            let m = ratio.round();
            let integer = m >= 1.0 && (ratio - m).abs() <= 1e-9 * m;
            if !integer {
                return Err(Error::Config(ConfigError::OutOfRange {
                    name: "omega",
                    value: h.omega(),
                    range: "positive integer multiples of 2π/period (rel. tol. 1e-9)",
                }));
            }
            let omega = m * w0;
            max_m = max_m.max(m);
            amp_sum += h.amplitude().abs();
            lip += h.amplitude().abs() * omega;
            snapped.push(Harmonic::new(
                h.amplitude(),
                omega,
                h.phase().rem_euclid(TAU),
            )?);
        }
        let dominated = amp_sum < mean;
        if !dominated {
            let (certified, value) = match Self::certify(mean, period, &snapped, max_m, lip) {
                Some(bound) => (bound > 0.0, bound),
                None => (false, amp_sum),
            };
            if !certified {
                return Err(Error::Config(ConfigError::OutOfRange {
                    name: "harmonics",
                    value,
                    range: "k(s) > 0 for all s (Σ|a_j| < mean, or a certified minimum > 0)",
                }));
            }
        }
        Ok(Self {
            mean,
            period,
            harmonics: snapped,
        })
    }

    /// The certified lower bound of `k` on a grid, or `None` if over budget.
    fn certify(mean: f64, period: f64, hs: &[Harmonic], max_m: f64, lip: f64) -> Option<f64> {
        let affordable = max_m < 1.0e6 && lip.is_finite();
        if !affordable {
            return None;
        }
        let points = 32 * (max_m as usize) + 64;
        if points.saturating_mul(hs.len().max(1)) > CERTIFICATE_BUDGET {
            return None;
        }
        let h = period / points as f64;
        let eval = |s: f64| {
            mean + hs
                .iter()
                .map(|hj| hj.amplitude() * (hj.omega() * s + hj.phase()).cos())
                .sum::<f64>()
        };
        let first = eval(0.0);
        let mut prev = first;
        let mut bound = f64::INFINITY;
        for i in 1..=points {
            let cur = if i == points {
                first
            } else {
                eval(i as f64 * h)
            };
            bound = bound.min(0.5 * (prev + cur - lip * h));
            prev = cur;
        }
        Some(bound)
    }

    /// The first `n` harmonics of a square wave's Fourier series.
    ///
    /// With `Δk = k_double − k_single`, `f` the double-tooth fraction, `ω0 = 2π/period` and
    /// `p` the phase, the square wave is
    /// `k̄ + Σ_{m≥1} (2Δk/(mπ)) sin(mπf) cos(m ω0 s − m ω0 p − mπf)`, `k̄ = f k_double +
    /// (1 − f) k_single`; harmonics `m = 1..=n` are kept (some amplitudes may be zero).
    ///
    /// The truncated series overshoots (Gibbs) and may dip below `min(k_double,
    /// k_single)`; it is validated by [`FourierStiffness::new`], so a series that cannot
    /// be shown positive is an error rather than a negative stiffness.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`n`) for `n = 0`; [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`n`) for `n > 512`;
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`harmonics`) if positivity cannot be certified.
    pub fn from_square_wave(square: &SquareWave, n: usize) -> Result<Self> {
        check::at_least("n", n, 1)?;
        if n > MAX_SQUARE_WAVE_HARMONICS {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "n",
                value: n as f64,
                range: "[1, 512]",
            }));
        }
        let period = square.period;
        let w0 = TAU / period;
        let dk = square.double_tooth - square.single_tooth;
        let f = square.double_fraction;
        // phase in cycles, so that m·ω0·p reduces exactly modulo 2π
        let p_cycles = square.phase / period;
        let mut hs = Vec::with_capacity(n);
        for m in 1..=n {
            let mf = m as f64;
            let amplitude = 2.0 * dk / (mf * PI) * (mf * PI * f).sin();
            let phase = -TAU * (mf * p_cycles).rem_euclid(1.0) - mf * PI * f;
            hs.push(Harmonic::new(amplitude, mf * w0, phase.rem_euclid(TAU))?);
        }
        Self::new(square.mean(), period, &hs)
    }
    /// The harmonics (frequencies snapped to exact multiples of `2π/period`, phases
    /// reduced to `[0, 2π)`).
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }
}

impl MeshStiffness for FourierStiffness {
    /// `k0 + Σ a_j cos(ω_j s + φ_j)`.
    #[inline]
    fn stiffness(&self, s: f64) -> f64 {
        let x = s.rem_euclid(self.period);
        let mut k = self.mean;
        for h in &self.harmonics {
            k += h.amplitude() * (h.omega() * x + h.phase()).cos();
        }
        k
    }
    #[inline]
    fn period(&self) -> f64 {
        self.period
    }
    #[inline]
    fn mean(&self) -> f64 {
        self.mean
    }
    #[inline]
    fn next_switch(&self, _s: f64) -> Option<f64> {
        None
    }
}

/// A constant mesh stiffness `k > 0` (N/m): a pair without time-varying mesh stiffness,
/// or a linear oscillator built from the gear models.
///
/// It has no switch, its mean is `k`, and its period is reported as `+∞` (every period
/// is one; none is distinguished).
///
/// ```
/// use geardyn::mesh::{ConstantStiffness, MeshStiffness};
/// let k = ConstantStiffness::new(2.0e8)?;
/// assert_eq!((k.stiffness(0.3), k.mean(), k.next_switch(0.0)), (2.0e8, 2.0e8, None));
/// assert!(ConstantStiffness::new(0.0).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantStiffness {
    k: f64,
}

impl ConstantStiffness {
    /// The stiffness `k > 0`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`stiffness`).
    pub fn new(k: f64) -> Result<Self> {
        Ok(Self {
            k: check::positive("stiffness", k)?,
        })
    }
}

impl MeshStiffness for ConstantStiffness {
    #[inline]
    fn stiffness(&self, _s: f64) -> f64 {
        self.k
    }
    #[inline]
    fn period(&self) -> f64 {
        f64::INFINITY
    }
    #[inline]
    fn mean(&self) -> f64 {
        self.k
    }
    #[inline]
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

/// A user-tabulated periodic mesh stiffness (N/m), e.g. from a finite-element or
/// measured mesh-stiffness curve.
///
/// Nodes `0 = x_0 < x_1 < … < x_{n−1} < P` with values `k_i > 0`; `s` is reduced modulo
/// `P`. [`Interpolation::Step`]: `k = k_i` on `[x_i, x_{i+1})`; mean `Σ k_i (x_{i+1} −
/// x_i) / P` with `x_n = P`. [`Interpolation::Linear`]: linear between nodes, the last
/// node joined to `(P, k_0)`; mean `Σ (k_i + k_{i+1})/2 · (x_{i+1} − x_i) / P` with
/// `k_n = k_0` (both exact). [`MeshStiffness::next_switch`] returns the next node
/// (`x_i + j P`) strictly after `s` in both cases (a jump of the value or of the slope).
///
/// # Example
///
/// ```
/// use geardyn::mesh::{Interpolation, MeshStiffness, TabulatedStiffness};
///
/// let k = TabulatedStiffness::new(1.0, &[0.0, 0.5], &[2.0, 4.0], Interpolation::Linear)?;
/// assert_eq!(k.stiffness(0.25), 3.0);
/// assert_eq!(k.stiffness(1.75), 3.0); // periodic: back to 2 at s = 1
/// assert_eq!(k.mean(), 3.0);
/// assert_eq!(k.next_switch(0.6), Some(1.0));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedStiffness {
    period: f64,
    nodes: Vec<f64>,
    values: Vec<f64>,
    interpolation: Interpolation,
    mean: f64,
}

impl TabulatedStiffness {
    /// Nodes strictly increasing in `[0, period)`, starting at 0; values `> 0`; at least two
    /// nodes; equal lengths.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`period`); [`ConfigError::TooFew`](crate::ConfigError::TooFew)
    /// (`nodes`, min 2); [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`); [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`nodes`); [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`nodes`) if the first node is not 0 or the last
    /// is not `< period`; [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`nodes`); [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`values`).
    pub fn new(
        period: f64,
        nodes: &[f64],
        values: &[f64],
        interpolation: Interpolation,
    ) -> Result<Self> {
        check::positive("period", period)?;
        check::at_least("nodes", nodes.len(), 2)?;
        if values.len() != nodes.len() {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "values",
                got: values.len(),
                expected: nodes.len(),
            }));
        }
        for &x in nodes {
            check::finite("nodes", x)?;
        }
        if nodes[0] != 0.0 {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "nodes",
                value: nodes[0],
                range: "first node = 0",
            }));
        }
        for (i, w) in nodes.windows(2).enumerate() {
            let increasing = w[1] > w[0];
            if !increasing {
                return Err(Error::Config(ConfigError::NotIncreasing {
                    name: "nodes",
                    index: i + 1,
                    value: w[1],
                }));
            }
        }
        let last = nodes[nodes.len() - 1];
        let below = last < period;
        if !below {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "nodes",
                value: last,
                range: "[0, period)",
            }));
        }
        for &v in values {
            check::positive("values", v)?;
        }
        let n = nodes.len();
        let mut mean = 0.0;
        for i in 0..n {
            let (x1, v1) = if i + 1 < n {
                (nodes[i + 1], values[i + 1])
            } else {
                (period, values[0])
            };
            let w = (x1 - nodes[i]) / period;
            mean += match interpolation {
                Interpolation::Step => values[i] * w,
                Interpolation::Linear => (0.5 * values[i] + 0.5 * v1) * w,
            };
        }
        Ok(Self {
            period,
            nodes: nodes.to_vec(),
            values: values.to_vec(),
            interpolation,
            mean,
        })
    }
    /// The nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }
    /// The values at the nodes.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }
}

impl MeshStiffness for TabulatedStiffness {
    /// Interpolated `k(s mod P)` (O(log n), allocation-free); NaN for a non-finite `s`.
    #[inline]
    fn stiffness(&self, s: f64) -> f64 {
        let x = s.rem_euclid(self.period);
        if x.is_nan() {
            return f64::NAN;
        }
        let n = self.nodes.len();
        let i = self.nodes.partition_point(|&xi| xi <= x).saturating_sub(1);
        let (Some(&xi), Some(&vi)) = (self.nodes.get(i), self.values.get(i)) else {
            return f64::NAN;
        };
        match self.interpolation {
            Interpolation::Step => vi,
            Interpolation::Linear => {
                let (x1, v1) = if i + 1 < n {
                    (self.nodes[i + 1], self.values[i + 1])
                } else {
                    (self.period, self.values[0])
                };
                let u = ((x - xi) / (x1 - xi)).clamp(0.0, 1.0);
                vi + (v1 - vi) * u
            }
        }
    }
    #[inline]
    fn period(&self) -> f64 {
        self.period
    }
    #[inline]
    fn mean(&self) -> f64 {
        self.mean
    }
    /// The next node `x_i + j·P` strictly after `s` (O(log n)); `None` for a non-finite `s`.
    #[inline]
    fn next_switch(&self, s: f64) -> Option<f64> {
        if !s.is_finite() {
            return None;
        }
        let n = self.nodes.len();
        let cycles = (s / self.period).floor();
        let base = cycles * self.period;
        let x = s - base;
        let start = self.nodes.partition_point(|&xi| xi <= x);
        // global node index j ↦ (cycles + j / n) P + x_{j mod n}; try a few in case
        // rounding put the first candidate at or before s
        for j in start..start + n + 2 {
            let c = (cycles + (j / n) as f64) * self.period + self.nodes[j % n];
            if c > s {
                return Some(c);
            }
        }
        Some(s.next_up())
    }
}

/// The stored form of a [`SquareWave`], read back through its constructor.
#[cfg(feature = "serde")]
mod stored {
    use super::*;

    #[derive(serde::Deserialize)]
    pub(super) struct Raw {
        double_tooth: f64,
        single_tooth: f64,
        period: f64,
        double_fraction: f64,
        phase: f64,
    }

    crate::serde_io::constructed_deserialize!(SquareWave, Raw, "square wave", |r| {
        let w = SquareWave::new(r.double_tooth, r.single_tooth, r.period, r.double_fraction)?;
        // stored reduced, as `with_phase` keeps it
        check::in_range("phase", r.phase, 0.0, r.period, false, "[0, period)")?;
        w.with_phase(r.phase)
    });
}
