//! What a sweep returns: the response at each speed, the branches and jumps, the noisy
//! spread.

use crate::ensemble::Moments;
use crate::error::{ConfigError, Error, Result};
use crate::system::State;

/// The largest number of speeds of one sweep.
use super::*;

/// Where the response stands against the backlash gap `|δ| ≤ b` over the measurement
/// window (the drive flank is `δ > b`, the far flank `δ < −b`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// `δ > b` at every sample: the teeth stay in contact on the drive flank.
    Kept,
    /// `−b ≤ δ ≤ b` at some sample (the gap entered, contact lost), never `δ < −b`.
    Lost,
    /// `δ < −b` at some sample: the far (back-side) flank is hit.
    FarFlank,
}

impl Contact {
    /// Classify a window whose smallest DTE sample is `min_dte`, for a half-gap `b`.
    fn of(min_dte: f64, b: f64) -> Self {
        if min_dte > b {
            Contact::Kept
        } else if min_dte >= -b {
            Contact::Lost
        } else {
            Contact::FarFlank
        }
    }
    /// Whether contact was lost (the gap entered, or the far flank hit).
    pub fn lost(self) -> bool {
        self != Contact::Kept
    }
}

/// The statistics of one response window: the dynamic transmission error (DTE) and the
/// mesh force, both about their window means.
///
/// For `n` samples `x_j` of the DTE, uniformly spaced over whole forcing periods,
/// `rms = √((1/n) Σ (x_j − x̄)²)` and `peak_to_peak = max x_j − min x_j`. The **static
/// mesh force** is the window mean `F̄` of the mesh-force observable: over whole periods of
/// a periodic (or a long window of a stationary) response the mean acceleration vanishes,
/// so `F̄` is the mean load (up to the sampling: the midpoint rule of a force that jumps
/// at the stiffness switches, 0.5 % for REF-1 at 32 samples per period). The **dynamic factor** is `max F_j / F̄`, the peak dynamic
/// mesh force over the static one (1 for a rigid pair, `1 + amplitude/F̄` otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowStats {
    /// Window mean of the DTE, `x̄`.
    pub dte_mean: f64,
    /// RMS of the DTE about its mean.
    pub dte_rms: f64,
    /// Peak-to-peak DTE.
    pub dte_peak_to_peak: f64,
    /// Smallest DTE sample.
    pub dte_min: f64,
    /// Static mesh force `F̄` (the window mean; the mean load).
    pub force_mean: f64,
    /// RMS of the mesh force about `F̄` (the dynamic mesh force).
    pub force_rms: f64,
    /// Largest mesh force.
    pub force_max: f64,
    /// Dynamic factor `max F / F̄`.
    pub dynamic_factor: f64,
    /// Contact against the gap `|δ| ≤ b`.
    pub contact: Contact,
}

impl WindowStats {
    /// The statistics of the samples `dte[j]`, `force[j]` (same length, at least one),
    /// the contact judged against the half-gap `b`: two passes over each series (the mean,
    /// then the squares about it), in sample order, so a path's numbers do not depend on
    /// where it runs.
    pub(super) fn of<I, J>(dte: impl Fn() -> I, force: impl Fn() -> J, b: f64) -> Self
    where
        I: Iterator<Item = f64>,
        J: Iterator<Item = f64>,
    {
        let (x, f) = (Series::of(dte), Series::of(force));
        Self {
            dte_mean: x.mean,
            dte_rms: x.rms,
            dte_peak_to_peak: x.max - x.min,
            dte_min: x.min,
            force_mean: f.mean,
            force_rms: f.rms,
            force_max: f.max,
            dynamic_factor: f.max / f.mean,
            contact: Contact::of(x.min, b),
        }
    }
}

/// Mean, RMS about the mean (`√((1/n) Σ (x − x̄)²)`), min and max of one series.
struct Series {
    mean: f64,
    rms: f64,
    min: f64,
    max: f64,
}

impl Series {
    fn of<I: Iterator<Item = f64>>(series: impl Fn() -> I) -> Self {
        let (mut n, mut sum, mut min, mut max) = (0usize, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for x in series() {
            n += 1;
            sum += x;
            min = min.min(x);
            max = max.max(x);
        }
        let mean = sum / n as f64;
        let ss: f64 = series().map(|x| (x - mean) * (x - mean)).sum();
        Self {
            mean,
            rms: (ss / n as f64).sqrt(),
            min,
            max,
        }
    }
}

/// One speed of a deterministic sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponsePoint<const N: usize> {
    /// The speed (the caller's unit: a mesh frequency, a shaft speed).
    pub speed: f64,
    /// The forcing (stroboscopic) period at this speed.
    pub period: f64,
    /// The statistics over the measurement window.
    pub stats: WindowStats,
    /// The period of the stroboscopic response in forcing periods (`Some(1)`: period one,
    /// `Some(2)`: period doubled, …), `None` if it is not periodic within
    /// [`SpeedSweep::max_period`] at [`SpeedSweep::period_tolerance`].
    pub response_period: Option<usize>,
    /// The state at the end of the window (phase 0 of the forcing): the attractor the next
    /// speed is continued from.
    pub attractor: State<N>,
}

/// A jump of a deterministic sweep: consecutive speeds whose DTE RMS differ by more than
/// the factor asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// The speed before the jump (in the sweep's order).
    pub from: f64,
    /// The speed after it.
    pub to: f64,
    /// DTE RMS before.
    pub rms_before: f64,
    /// DTE RMS after.
    pub rms_after: f64,
}

/// One deterministic sweep, its points in the order visited.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch<const N: usize> {
    /// The direction.
    pub direction: SweepDirection,
    /// The points, in the order visited.
    pub points: Vec<ResponsePoint<N>>,
}

impl<const N: usize> Branch<N> {
    /// The jumps: consecutive points whose DTE RMS differ by a factor above `ratio > 1`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`] (`ratio`) unless `ratio > 1` and finite.
    pub fn jumps(&self, ratio: f64) -> Result<Vec<Jump>> {
        if !(ratio > 1.0 && ratio.is_finite()) {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "ratio",
                value: ratio,
                range: "(1, ∞)",
            }));
        }
        Ok(self
            .points
            .windows(2)
            .filter_map(|w| {
                let (a, b) = (w[0].stats.dte_rms, w[1].stats.dte_rms);
                (a.max(b) > ratio * a.min(b)).then_some(Jump {
                    from: w[0].speed,
                    to: w[1].speed,
                    rms_before: a,
                    rms_after: b,
                })
            })
            .collect())
    }
    /// The points in increasing speed.
    pub fn by_speed(&self) -> Vec<&ResponsePoint<N>> {
        let mut v: Vec<_> = self.points.iter().collect();
        if self.direction == SweepDirection::Down {
            v.reverse();
        }
        v
    }
}

/// Mean, standard deviation and standard error of the mean of a quantity over the paths of
/// one speed's ensemble.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Mean over the paths.
    pub mean: f64,
    /// Sample standard deviation between the paths.
    pub std: f64,
    /// Standard error of the mean, `std / √paths`.
    pub se: f64,
}

impl Spread {
    pub(super) fn of(m: &Moments) -> Self {
        Self {
            mean: m.mean(),
            std: m.std(),
            se: m.standard_error(),
        }
    }
}

/// The Gaussian estimate at one speed ([`SpeedSweep::gaussian`]), from the linearised
/// Gaussian solution's mean `μ(t)` and standard deviation `σ(t)` of `δ` on the window's
/// sample times: `rms = √(⟨σ²⟩ + ⟨(μ − ⟨μ⟩)²⟩)`, `⟨·⟩` the window average — the root of
/// the expected mean square of `δ` about the window mean of `μ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianRms {
    /// Window mean of `μ`.
    pub mean: f64,
    /// Window average of `σ`.
    pub std: f64,
    /// The RMS estimate.
    pub rms: f64,
}

/// One speed of a stochastic sweep: the window statistics of each path, as mean ± std
/// (and standard error) over the paths.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisyPoint {
    /// The speed.
    pub speed: f64,
    /// The forcing period.
    pub period: f64,
    /// The seed of this speed's ensemble (derived from the sweep's seed and the index).
    pub seed: u64,
    /// Paths.
    pub paths: u64,
    /// DTE RMS of a path about its window mean.
    pub dte_rms: Spread,
    /// DTE peak to peak.
    pub dte_peak_to_peak: Spread,
    /// Window mean DTE.
    pub dte_mean: Spread,
    /// RMS mesh force about its window mean.
    pub force_rms: Spread,
    /// Largest mesh force.
    pub force_max: Spread,
    /// Dynamic factor `max F / F̄` of a path.
    pub dynamic_factor: Spread,
    /// Fraction of the paths that lose contact (enter the gap or hit the far flank).
    pub contact_lost: f64,
    /// Fraction of the paths that hit the far flank.
    pub far_flank: f64,
}
