//! Analysers (layer 5): what the thesis computes from responses.
//!
//! Every analyser reads numbers that were already computed — ensemble statistics, saved
//! paths, trajectories, plain sample slices — or observes the steps of any stepper of
//! [`crate::integrate`] ([`crate::integrate::Observer`]: [`Hyperplane::crossings`],
//! [`CenterDistance::observer`], on ODE runs and SDE paths alike). Where the analysis is
//! defined by the dynamics itself (Poincaré sections at exact times, the largest Lyapunov
//! exponent, the center distance from the dense output) it runs a stepper of
//! [`crate::integrate`] on a [`System`](crate::system::System).
//!
//! | concept | items | thesis |
//! |---|---|---|
//! | moments with standard errors | [`MomentEstimate`], [`MomentSeries`] | Figs. 2.8, 3.3–3.7 |
//! | PDFs: histograms, Gaussian KDE (1-D, 2-D), marginals | [`Histogram`](crate::ensemble::Histogram), [`Histogram2d`](crate::ensemble::Histogram2d), [`Kde1d`], [`Kde2d`], [`Density1d`], [`Density2d`] | Figs. 2.9–2.12, 2.18–2.20 |
//! | phase portraits, Poincaré sections | [`phase_portrait`], [`Stroboscopic`], [`Hyperplane`], [`Section`] | Figs. 2.13–2.15 |
//! | center distance, boxplots | [`center_distance`], [`CenterDistance`], [`Boxplot`], [`quantile`], [`fraction_above`] | Eq. 2.23, Figs. 2.16–2.17 |
//! | transient duration | [`Settling`], [`TransientDuration`] | Section 1.1.3 |
//! | level crossings: Rice's formula, Poisson survival | [`CrossingRate`], [`poisson_survival`], [`poisson_survival_series`] | beyond the thesis |
//! | power spectral densities (Welch), mesh harmonics | [`Welch`], [`Spectrum`], [`WelchPsd`] | beyond the thesis |
//! | safety-interval probability | [`interval_probability`], [`Proportion`], [`Density1d::probability`] | Table 2.5 |
//! | sensitivity | [`relative_noise_intensity`], [`increase_rates`] | Eqs. 3.28–3.31, Table 3.4 |
//! | largest Lyapunov exponent | [`Benettin`] (bifurcation diagrams: [`crate::studies::Bifurcation`]) | Section 5.2.3 |
//! | error metrics | [`relative_average_error`], [`l1_distance`], [`ks_two_sample`], [`ks_statistic`] | Eq. 4.60 |
//!
//! `docs/analysis.md` gives every formula, convention and the test that validates it.
//!
//! # Bad input
//!
//! No analyser panics on user input: empty or non-finite samples, a non-positive
//! bandwidth, a window outside the data, mismatched lengths and out-of-range indices are
//! named [`Error`] variants.

mod center;
mod crossing;
mod density;
mod lyapunov;
mod metrics;
mod moments;
mod poincare;
mod psd;
mod safety;
mod sensitivity;
mod spectrum;
mod transient;

pub use center::{
    center_distance, fraction_above, quantile, Boxplot, CenterDistance, CenterDistanceObserver,
};
pub use crossing::{poisson_survival, poisson_survival_series, CrossingRate};
pub use density::{
    Bandwidth, Bandwidth2d, Density1d, Density2d, Kde1d, Kde2d, UniformGrid, KDE_CUTOFF,
};
pub use lyapunov::{Benettin, LyapunovEstimate, LyapunovMethod};
pub use metrics::{
    ks_critical_value, ks_statistic, ks_two_sample, l1_distance, relative_average_error,
};
pub use moments::{MomentEstimate, MomentSeries};
pub use poincare::{
    phase_portrait, Crossings, Hyperplane, Section, Stroboscopic, StroboscopicObserver,
};
pub use psd::WelchPsd;
pub use safety::{interval_probability, Proportion};
pub use sensitivity::{increase_rates, relative_noise_intensity, IncreaseRates};
pub use spectrum::{Detrend, Line, Spectrum, Welch, Window, MAX_SEGMENT};
pub use transient::{FinalLevel, Settling, TransientDuration};

use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};

/// A closed time window `[start, end]`, `start < end`.
///
/// When a window selects samples of a series, it must lie within the series' time span
/// (up to a slack of `1e-9` of the span, so that a grid built as `i · Δt` still covers a
/// window written with round decimal numbers) and contain at least one sample.
///
/// ```
/// use geardyn::analysis::TimeWindow;
/// let w = TimeWindow::new(0.35, 0.4)?;
/// assert!(w.contains(0.375) && !w.contains(0.41));
/// assert!(TimeWindow::new(0.4, 0.35).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    start: f64,
    end: f64,
}

impl TimeWindow {
    /// The window `[start, end]`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] for a non-finite end, [`ConfigError::EmptyInterval`] if
    /// `end <= start`.
    pub fn new(start: f64, end: f64) -> Result<Self> {
        check::interval(start, end)?;
        Ok(Self { start, end })
    }
    /// Start time.
    pub fn start(&self) -> f64 {
        self.start
    }
    /// End time.
    pub fn end(&self) -> f64 {
        self.end
    }
    /// Whether `t ∈ [start, end]`.
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start && t <= self.end
    }

    /// The index range of the samples of `times` (validated increasing) inside the window.
    pub(crate) fn select(&self, times: &[f64]) -> Result<core::ops::Range<usize>> {
        check::times("times", times)?;
        let first = times[0];
        let last = times[times.len() - 1];
        let slack = 1e-9 * (last - first).abs();
        if self.start < first - slack || self.start > last {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: self.start,
                start: first,
                end: last,
            }));
        }
        if self.end > last + slack {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: self.end,
                start: first,
                end: last,
            }));
        }
        let lo = times.partition_point(|&t| t < self.start - slack);
        let hi = times.partition_point(|&t| t <= self.end + slack);
        if hi <= lo {
            return Err(Error::Config(ConfigError::TooFew {
                name: "samples in window",
                value: 0,
                min: 1,
            }));
        }
        Ok(lo..hi)
    }
}

/// Sorted copy of finite samples (total order).
pub(crate) fn sorted(xs: &[f64]) -> Vec<f64> {
    let mut v = xs.to_vec();
    v.sort_unstable_by(f64::total_cmp);
    v
}

/// Quantile of type 7 (Hyndman & Fan) of sorted, non-empty data: linear interpolation
/// between the order statistics at `h = (n − 1) p`.
pub(crate) fn quantile_sorted(s: &[f64], p: f64) -> f64 {
    let n = s.len();
    if n == 1 {
        return s[0];
    }
    let h = (n - 1) as f64 * p;
    let lo = h.floor();
    let i = lo as usize;
    if i + 1 >= n {
        return s[n - 1];
    }
    let f = h - lo;
    if f == 0.0 {
        return s[i];
    }
    let d = s[i + 1] - s[i];
    if d.is_finite() {
        s[i] + f * d
    } else {
        // the difference overflows: the convex combination does not
        s[i] * (1.0 - f) + s[i + 1] * f
    }
}
