//! Power spectral densities by Welch's method (P. D. Welch, *The use of fast Fourier
//! transform for the estimation of power spectra*, IEEE Trans. Audio Electroacoust. 15,
//! 1967): the series is cut into segments of `L` samples overlapping by `O`, each segment
//! (its mean removed if asked) is multiplied by a window `w`, and the periodograms are
//! averaged.
//!
//! The estimate is the **one-sided density in hertz** `G(f)`, `f ∈ [0, f_s/2]`, in
//! (signal unit)² / Hz, with `∫₀^{f_s/2} G df` the variance (scipy's `welch` with
//! `scaling="density"`): for a segment `x_n`, sample interval `Δ`,
//!
//! `P_k = Δ / U · |Σ_n w_n x_n e^{−2πi kn/L}|²`, `U = Σ_n w_n²`, `f_k = k / (L Δ)`,
//!
//! doubled for `0 < k < L/2` (the negative frequencies folded in). The two-sided density
//! in angular frequency of `docs/conventions.md`, `S(ω)` with `R(τ) = ∫ S(ω) e^{iωτ} dω`
//! over `ω ∈ ℝ`, is `S(2πf) = G(f) / (4π)` for `f > 0` ([`Spectrum::two_sided_angular`]).
//! A white noise of intensity `r` has `G = 2r`.

use std::fmt;
use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::check;
use crate::error::Result;

/// The longest segment [`Welch`] accepts (`2²²` samples).
pub const MAX_SEGMENT: usize = 1 << 22;

/// The data window of a [`Welch`] segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Window {
    /// `w_n = 1`: no leakage reduction (the narrowest main lobe).
    Rectangular,
    /// The periodic Hann window `w_n = (1 − cos(2πn/L)) / 2` (the default; the usual
    /// choice with 50 % overlap).
    Hann,
}

impl Window {
    fn weights(self, len: usize) -> Vec<f64> {
        (0..len)
            .map(|n| match self {
                Window::Rectangular => 1.0,
                Window::Hann => {
                    0.5 * (1.0 - (2.0 * core::f64::consts::PI * n as f64 / len as f64).cos())
                }
            })
            .collect()
    }
}

/// What is removed from each segment before its window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Detrend {
    /// Nothing: the mean shows at `f = 0` and leaks into the lowest bins.
    None,
    /// The segment's mean (the default).
    Mean,
}

/// Welch's estimator of a power spectral density: segment length, overlap, window and
/// detrending, for samples `dt` apart.
///
/// ```
/// use geardyn::analysis::Welch;
/// // a unit sine on bin 25 (4.88 Hz) sampled at 100 Hz: its power A²/2 around 4.88 Hz
/// let dt = 0.01;
/// let f0 = 25.0 / (512.0 * dt);
/// let x: Vec<f64> = (0..4096).map(|n| (2.0 * std::f64::consts::PI * f0 * n as f64 * dt).sin()).collect();
/// let s = Welch::new(512, dt)?.psd(&x)?;
/// assert_eq!(s.segments(), 15); // 50 % overlap
/// assert!((s.variance() - 0.5).abs() < 1e-12);
/// let (f, _) = s.peak_near(5.0, 1.0).unwrap();
/// assert!((f - f0).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Clone)]
pub struct Welch {
    segment: usize,
    overlap: usize,
    window: Window,
    detrend: Detrend,
    dt: f64,
    weights: Vec<f64>,
    power: f64,
    fft: Arc<dyn Fft<f64>>,
}

impl fmt::Debug for Welch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Welch")
            .field("segment", &self.segment)
            .field("overlap", &self.overlap)
            .field("window", &self.window)
            .field("detrend", &self.detrend)
            .field("dt", &self.dt)
            .finish()
    }
}

impl PartialEq for Welch {
    fn eq(&self, other: &Self) -> bool {
        (
            self.segment,
            self.overlap,
            self.window,
            self.detrend,
            self.dt,
        ) == (
            other.segment,
            other.overlap,
            other.window,
            other.detrend,
            other.dt,
        )
    }
}

impl Welch {
    /// Segments of `segment` samples (`8 ..=` [`MAX_SEGMENT`]; a power of two is fastest)
    /// of a series sampled every `dt` (s, > 0), with the defaults: 50 % overlap, the
    /// [`Window::Hann`] window, the segment mean removed.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`segment`),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`dt`).
    pub fn new(segment: usize, dt: f64) -> Result<Self> {
        check::at_least("segment", segment, 8)?;
        check::size("segment", segment, MAX_SEGMENT)?;
        check::positive("dt", dt)?;
        let fft = FftPlanner::new().plan_fft_forward(segment);
        let mut w = Self {
            segment,
            overlap: segment / 2,
            window: Window::Hann,
            detrend: Detrend::Mean,
            dt,
            weights: Vec::new(),
            power: 0.0,
            fft,
        };
        w.set_window(Window::Hann);
        Ok(w)
    }
    fn set_window(&mut self, window: Window) {
        self.window = window;
        self.weights = window.weights(self.segment);
        self.power = self.weights.iter().map(|w| w * w).sum();
    }
    /// Consecutive segments share `overlap` samples (`< segment`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`overlap`) for `overlap >= segment`.
    pub fn overlap(mut self, overlap: usize) -> Result<Self> {
        check::size("overlap", overlap, self.segment - 1)?;
        self.overlap = overlap;
        Ok(self)
    }
    /// The data window.
    pub fn window(mut self, window: Window) -> Self {
        self.set_window(window);
        self
    }
    /// What is removed from each segment.
    pub fn detrend(mut self, detrend: Detrend) -> Self {
        self.detrend = detrend;
        self
    }
    /// The segment length `L`.
    pub fn segment(&self) -> usize {
        self.segment
    }
    /// The sample interval `Δ` (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The number of frequency bins, `⌊L/2⌋ + 1`.
    pub fn bins(&self) -> usize {
        self.segment / 2 + 1
    }
    /// The bin spacing `1 / (L Δ)` (Hz).
    pub fn resolution(&self) -> f64 {
        1.0 / (self.segment as f64 * self.dt)
    }
    /// The number of segments in `samples` samples: `1 + ⌊(n − L) / (L − O)⌋`, 0 when
    /// `n < L`.
    pub fn segments_in(&self, samples: usize) -> usize {
        if samples < self.segment {
            0
        } else {
            1 + (samples - self.segment) / (self.segment - self.overlap)
        }
    }
    /// The average one-sided periodogram of the segments of `x` written into `out`
    /// (`bins()` long); returns the number of segments (at least one: the caller checks
    /// the length). The segment buffer and the FFT's scratch are allocated once per call,
    /// not per segment.
    pub(crate) fn average_into(&self, x: &[f64], out: &mut [f64]) -> usize {
        let (l, step) = (self.segment, self.segment - self.overlap);
        let zero = Complex::new(0.0, 0.0);
        let mut buf = Vec::with_capacity(l);
        let mut scratch = vec![zero; self.fft.get_inplace_scratch_len()];
        let count = self.segments_in(x.len());
        out.iter_mut().for_each(|o| *o = 0.0);
        let scale = self.dt / self.power;
        for s in 0..count {
            let seg = &x[s * step..s * step + l];
            let mean = match self.detrend {
                Detrend::Mean => seg.iter().sum::<f64>() / l as f64,
                Detrend::None => 0.0,
            };
            buf.clear();
            buf.extend(
                seg.iter()
                    .zip(&self.weights)
                    .map(|(v, w)| Complex::new((v - mean) * w, 0.0)),
            );
            self.fft.process_with_scratch(&mut buf, &mut scratch);
            for (k, o) in out.iter_mut().enumerate() {
                let fold = if k == 0 || 2 * k == l { 1.0 } else { 2.0 };
                *o += fold * scale * buf[k].norm_sqr();
            }
        }
        let n = count as f64;
        out.iter_mut().for_each(|o| *o /= n);
        count
    }
    /// The one-sided density of one series (a path, a trajectory's observable).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) for fewer samples than one segment,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`samples`) for a non-finite sample.
    pub fn psd(&self, x: &[f64]) -> Result<Spectrum> {
        self.check_series(x.len())?;
        check::samples("samples", x)?;
        let mut density = vec![0.0; self.bins()];
        let segments = self.average_into(x, &mut density);
        Ok(Spectrum {
            resolution: self.resolution(),
            density,
            std_error: None,
            segments: segments as u64,
            series: 1,
            nyquist: self.segment.is_multiple_of(2),
        })
    }
    fn check_series(&self, len: usize) -> Result<()> {
        check::at_least("samples", len, self.segment)?;
        Ok(())
    }
}

/// A one-sided power spectral density `G(f_k)` on the bins `f_k = k · df`, from
/// [`Welch::psd`] (one series) or [`WelchPsd`](super::WelchPsd) (the average over an
/// ensemble's paths, with its standard error).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Spectrum {
    resolution: f64,
    density: Vec<f64>,
    std_error: Option<Vec<f64>>,
    segments: u64,
    series: u64,
    /// Whether the last bin is the Nyquist bin (an even segment), not folded.
    nyquist: bool,
}

/// A spectral line found by [`Spectrum::harmonics`]: the largest bin within the search
/// half-width of `order · f_mesh + sideband · f_side`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Line {
    /// The harmonic of the mesh frequency (1, 2, …).
    pub order: u32,
    /// The sideband: −1, 0 (the harmonic itself) or +1.
    pub sideband: i32,
    /// The nominal frequency (Hz).
    pub nominal: f64,
    /// The frequency of the largest bin near it (Hz).
    pub frequency: f64,
    /// `G` at that bin.
    pub density: f64,
}

impl Spectrum {
    pub(crate) fn from_parts(
        welch: &Welch,
        density: Vec<f64>,
        std_error: Option<Vec<f64>>,
        segments: u64,
        series: u64,
    ) -> Self {
        Self {
            resolution: welch.resolution(),
            density,
            std_error,
            segments,
            series,
            nyquist: welch.segment.is_multiple_of(2),
        }
    }
    /// The bin spacing `df` (Hz).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// The frequencies `f_k = k df` (Hz).
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.density.len())
            .map(|k| k as f64 * self.resolution)
            .collect()
    }
    /// `G(f_k)`, (signal unit)² / Hz.
    pub fn density(&self) -> &[f64] {
        &self.density
    }
    /// The standard error of each `G(f_k)` over the series averaged (`None` for one
    /// series).
    pub fn std_error(&self) -> Option<&[f64]> {
        self.std_error.as_deref()
    }
    /// Segments per series.
    pub fn segments(&self) -> u64 {
        self.segments
    }
    /// The series averaged (paths).
    pub fn series(&self) -> u64 {
        self.series
    }
    /// The two-sided density in angular frequency, `S(ω_k) = G(f_k) / (4π)` at
    /// `ω_k = 2π f_k` (at `f = 0` and the Nyquist bin, which are not folded,
    /// `G / (2π)`).
    pub fn two_sided_angular(&self) -> Vec<f64> {
        let last = self.density.len() - 1;
        self.density
            .iter()
            .enumerate()
            .map(|(k, g)| {
                let unfolded = k == 0 || (k == last && self.nyquist);
                g / if unfolded { 2.0 } else { 4.0 } / core::f64::consts::PI
            })
            .collect()
    }
    /// `Σ_k G(f_k) df`: the variance of the series (of its deviations from the segment
    /// means, with [`Detrend::Mean`]), the Parseval sum of the windowed segments.
    pub fn variance(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution
    }
    /// The largest bin within `half_width` (Hz) of `f`: `(f_k, G(f_k))`, or `None` when no
    /// bin lies there.
    pub fn peak_near(&self, f: f64, half_width: f64) -> Option<(f64, f64)> {
        if !(f.is_finite() && half_width.is_finite() && half_width >= 0.0) {
            return None;
        }
        let lo = ((f - half_width) / self.resolution).ceil().max(0.0);
        let hi = ((f + half_width) / self.resolution).floor();
        if !(hi >= lo) || lo as usize >= self.density.len() {
            return None;
        }
        let hi = (hi as usize).min(self.density.len() - 1);
        (lo as usize..=hi)
            .map(|k| (k as f64 * self.resolution, self.density[k]))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
    /// The lines of a gear mesh: for each harmonic `n = 1 ..= orders` of the mesh
    /// frequency `f_mesh`, the largest bin within `half_width` of `n f_mesh` and, with a
    /// modulating frequency `f_side` (a shaft's rotation), of its sidebands
    /// `n f_mesh ± f_side`. Lines beyond the last bin are left out.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`f_mesh`, `f_side`,
    /// `half_width`).
    pub fn harmonics(
        &self,
        f_mesh: f64,
        orders: u32,
        f_side: Option<f64>,
        half_width: f64,
    ) -> Result<Vec<Line>> {
        check::positive("f_mesh", f_mesh)?;
        check::positive("half_width", half_width)?;
        if let Some(s) = f_side {
            check::positive("f_side", s)?;
        }
        let mut lines = Vec::new();
        for order in 1..=orders {
            let centre = f64::from(order) * f_mesh;
            let sides: &[i32] = if f_side.is_some() { &[-1, 0, 1] } else { &[0] };
            for &sideband in sides {
                let nominal = centre + f64::from(sideband) * f_side.unwrap_or(0.0);
                if let Some((frequency, density)) = self.peak_near(nominal, half_width) {
                    lines.push(Line {
                        order,
                        sideband,
                        nominal,
                        frequency,
                        density,
                    });
                }
            }
        }
        Ok(lines)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(a: f64, f: f64, dt: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a * (2.0 * PI * f * i as f64 * dt).sin())
            .collect()
    }

    #[test]
    fn a_sine_on_a_bin_puts_its_power_in_its_bin() {
        let (dt, l) = (0.01, 256);
        let f0 = 20.0 / (l as f64 * dt); // bin 20
        let x = sine(3.0, f0, dt, 4 * l);
        let w = Welch::new(l, dt)
            .unwrap()
            .window(Window::Rectangular)
            .overlap(0)
            .unwrap();
        let s = w.psd(&x).unwrap();
        assert_eq!(s.segments(), 4);
        for (k, g) in s.density().iter().enumerate() {
            let expected = if k == 20 { 4.5 / s.resolution() } else { 0.0 };
            assert!(
                (g - expected).abs() < 1e-9 * 4.5 / s.resolution(),
                "bin {k}: {g}"
            );
        }
        // Hann: the power spreads over bins 19–21, the sum stays A²/2
        let s = Welch::new(l, dt).unwrap().psd(&x).unwrap();
        assert!((s.variance() - 4.5).abs() < 1e-12);
        let g = s.density();
        assert!((g[19] / g[20] - 0.25).abs() < 1e-12 && (g[21] / g[20] - 0.25).abs() < 1e-12);
    }

    #[test]
    fn white_noise_is_flat_at_twice_its_intensity() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        // samples of variance s² every Δ: a held signal of intensity r = s² Δ, G = 2r
        let (dt, s2) = (1e-3, 4.0f64);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let x: Vec<f64> = (0..1 << 18)
            .map(|_| s2.sqrt() * Distribution::<f64>::sample(&StandardNormal, &mut rng))
            .collect();
        let s = Welch::new(1024, dt).unwrap().psd(&x).unwrap();
        let g = s.density();
        let interior = &g[1..g.len() - 1];
        let mean = interior.iter().sum::<f64>() / interior.len() as f64;
        // ~511 segments × 511 bins, each bin χ² with ~2·511·0.9 degrees of freedom
        let se = 2.0 * s2 * dt / (interior.len() as f64 * 511.0 * 0.9).sqrt();
        assert!(
            (mean - 2.0 * s2 * dt).abs() < 4.0 * se,
            "{mean} vs {}",
            2.0 * s2 * dt
        );
    }

    #[test]
    fn harmonics_and_sidebands_are_found() {
        let dt = 1e-3;
        let n = 1 << 16;
        let (fm, fs) = (100.0, 7.0);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                ((2.0 * PI * fm * t).sin() + 0.5 * (2.0 * PI * 2.0 * fm * t).sin())
                    * (1.0 + 0.3 * (2.0 * PI * fs * t).cos())
            })
            .collect();
        let s = Welch::new(4096, dt).unwrap().psd(&x).unwrap();
        let lines = s.harmonics(fm, 2, Some(fs), 1.0).unwrap();
        assert_eq!(lines.len(), 6);
        for l in &lines {
            assert!((l.frequency - l.nominal).abs() <= s.resolution(), "{l:?}");
        }
        // the carrier above its sidebands (amplitude 1 against 0.15)
        assert!(lines[1].density > 10.0 * lines[0].density);
        assert!(s.harmonics(0.0, 2, None, 1.0).is_err());
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(Welch::new(4, 0.1).is_err());
        assert!(Welch::new(16, 0.0).is_err());
        assert!(Welch::new(16, f64::NAN).is_err());
        assert!(Welch::new(MAX_SEGMENT + 1, 0.1).is_err());
        assert!(Welch::new(16, 0.1).unwrap().overlap(16).is_err());
        let w = Welch::new(16, 0.1).unwrap();
        assert!(w.psd(&[0.0; 15]).is_err());
        let mut x = vec![0.0; 32];
        x[3] = f64::NAN;
        assert!(w.psd(&x).is_err());
        let s = w.psd(&[1.0; 32]).unwrap();
        assert!(s.peak_near(f64::NAN, 1.0).is_none());
        assert!(s.peak_near(1e9, 1.0).is_none());
    }
}
