//! Gaussian kernel density estimates, 1-D and 2-D, with their bandwidth rules.

use core::f64::consts::PI;

use crate::check;
use crate::error::Result;
use crate::limits::MAX_GRID_NODES;

use super::super::{quantile_sorted, sorted};
use super::*;
use crate::ensemble::check_pairs;

/// The kernel of [`Kde1d`] and [`Kde2d`] is cut off at this many bandwidths.
///
/// The Gaussian mass beyond ±8 bandwidths is `erfc(8/√2) ≈ 1.2e-15`, so the cut-off
/// changes a density by less than that relative amount of its total mass.
pub const KDE_CUTOFF: f64 = 8.0;

/// Bandwidth rule of a 1-D Gaussian KDE ([`Kde1d`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bandwidth {
    /// Silverman's rule of thumb, `h = 0.9 min(σ, IQR/1.34) n^(−1/5)` (σ the sample
    /// standard deviation, IQR by type-7 quartiles). If `IQR = 0` (heavy ties) `σ` is
    /// used alone.
    Silverman,
    /// Scott's rule, `h = σ n^(−1/5)` (the factor `n^(−1/(d+4))` times σ, as SciPy's
    /// `gaussian_kde`; the normal-reference optimum would be `1.06 σ n^(−1/5)`).
    Scott,
    /// A given bandwidth `h > 0`.
    Fixed(f64),
}

/// Bandwidth rule of a 2-D Gaussian KDE with a diagonal bandwidth matrix ([`Kde2d`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bandwidth2d {
    /// Scott's rule in two dimensions, `h_i = σ_i n^(−1/6)` (for `d = 2` it coincides
    /// with Silverman's normal-reference rule `(4/(d+2))^(1/(d+4)) σ_i n^(−1/(d+4))`).
    Scott,
    /// As [`Bandwidth2d::Scott`] with the robust scale `min(σ_i, IQR_i/1.34)` per axis
    /// (`σ_i` alone if `IQR_i = 0`).
    Robust,
    /// Given bandwidths `(h_x, h_y)`, both `> 0`.
    Fixed(f64, f64),
}

/// Scale of sorted samples: `(σ, IQR/1.34)`.
fn scales(s: &[f64]) -> (f64, f64) {
    // All samples equal (exactly: the sorted ends agree): no scale, whatever rounding
    // the mean below would leave.
    if s.first() == s.last() {
        return (0.0, 0.0);
    }
    let n = s.len() as f64;
    let mean = s.iter().sum::<f64>() / n;
    let var = if s.len() > 1 {
        s.iter().map(|&x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let iqr = quantile_sorted(s, 0.75) - quantile_sorted(s, 0.25);
    (var.sqrt(), iqr / 1.34)
}

fn robust(sigma: f64, iqr: f64) -> f64 {
    let m = sigma.min(iqr);
    if m > 0.0 {
        m
    } else {
        sigma
    }
}

/// A bandwidth: finite and a normal number (`>= f64::MIN_POSITIVE`), so that `1/h` and
/// every density value are finite.
fn check_bandwidth(name: &'static str, h: f64) -> Result<f64> {
    check::positive(name, h)?;
    check::in_range(
        name,
        h,
        f64::MIN_POSITIVE,
        f64::MAX,
        true,
        "[f64::MIN_POSITIVE, f64::MAX]",
    )
}

/// Gaussian kernel density estimate in one dimension,
/// `p̂(x) = (1 / (n h)) Σ_i φ((x − x_i) / h)`, `φ` the standard normal density.
///
/// # Evaluation
///
/// Samples are kept sorted; a point or a grid is evaluated exactly except that each
/// kernel is cut off at [`KDE_CUTOFF`] = 8 bandwidths (relative error below `1.2e-15` of
/// the total mass). On a [`UniformGrid`] the cost is `n × (points within ±8h)` kernel
/// evaluations: for 10⁵ samples with Silverman's bandwidth on a 200-point grid spanning
/// ±5σ, about 3 × 10⁶ exponentials.
///
/// # Integral
///
/// On a grid that extends 8 bandwidths beyond the samples, the trapezoid integral of the
/// estimate equals 1 up to the cut-off (1e-15) and the trapezoid error, which for a
/// smooth, fully decayed integrand is of order `exp(−2π² h² / Δ²)` (spectral), i.e. below
/// 1e-12 once the spacing `Δ < h / 1.2`.
///
/// # Example
///
/// ```
/// use geardyn::analysis::{Bandwidth, Kde1d, UniformGrid};
/// let samples = [-1.0, -0.2, 0.0, 0.3, 1.1];
/// let kde = Kde1d::new(&samples, Bandwidth::Fixed(0.5))?;
/// let grid = UniformGrid::new(-6.0, 6.0, 241)?;
/// let p = kde.on_grid(&grid);
/// assert!((p.integral() - 1.0).abs() < 1e-12);
/// assert!((p.values()[120] - kde.density(0.0)).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Kde1d {
    pub(super) samples: Vec<f64>,
    pub(super) h: f64,
}

impl Kde1d {
    /// An estimator from `samples` with the bandwidth from `rule`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) for no sample (two for a rule), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`samples`) for a non-finite sample, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive)
    /// (`bandwidth`) for a zero, negative or NaN fixed bandwidth, or a rule that gives zero
    /// (all samples equal, compared exactly), [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`bandwidth`) for a
    /// subnormal one (below `f64::MIN_POSITIVE`, where `1/h` overflows).
    pub fn new(samples: &[f64], rule: Bandwidth) -> Result<Self> {
        check::samples("samples", samples)?;
        let s = sorted(samples);
        let n = s.len() as f64;
        let h = match rule {
            Bandwidth::Fixed(h) => h,
            Bandwidth::Silverman | Bandwidth::Scott => {
                check::samples_min("samples", samples, 2)?;
                let (sigma, iqr) = scales(&s);
                let scale = if rule == Bandwidth::Silverman {
                    0.9 * robust(sigma, iqr)
                } else {
                    sigma
                };
                scale * n.powf(-0.2)
            }
        };
        let h = check_bandwidth("bandwidth", h)?;
        Ok(Self { samples: s, h })
    }
    /// The bandwidth `h`.
    pub fn bandwidth(&self) -> f64 {
        self.h
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }
    /// Always `false` (an estimator has samples).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
    /// `p̂(x)` (0 for a non-finite `x`).
    pub fn density(&self, x: f64) -> f64 {
        if !x.is_finite() {
            return 0.0;
        }
        let r = KDE_CUTOFF * self.h;
        let lo = self.samples.partition_point(|&s| s < x - r);
        let hi = self.samples.partition_point(|&s| s <= x + r);
        let inv = 1.0 / self.h;
        let sum: f64 = self.samples[lo..hi]
            .iter()
            .map(|&s| {
                let u = (x - s) * inv;
                (-0.5 * u * u).exp()
            })
            .sum();
        // normalised as `on_grid` does (the product `sum · inv` could overflow)
        sum * (inv / (self.samples.len() as f64 * (2.0 * PI).sqrt()))
    }
    /// `p̂` at every point of `grid`.
    pub fn on_grid(&self, grid: &UniformGrid) -> Density1d {
        let mut values = vec![0.0; grid.len()];
        let r = KDE_CUTOFF * self.h;
        let inv = 1.0 / self.h;
        for &s in &self.samples {
            for i in grid.window(s, r) {
                let u = (grid.point(i) - s) * inv;
                values[i] += (-0.5 * u * u).exp();
            }
        }
        let norm = inv / (self.samples.len() as f64 * (2.0 * PI).sqrt());
        for v in &mut values {
            *v *= norm;
        }
        Density1d {
            grid: *grid,
            values,
        }
    }
}

/// Gaussian kernel density estimate in two dimensions with a diagonal bandwidth matrix,
/// `p̂(x, y) = (1 / (n h_x h_y)) Σ_i φ((x − x_i)/h_x) φ((y − y_i)/h_y)` — the joint δ–δ̇
/// density of Fig. 2.18.
///
/// The kernel is cut off at [`KDE_CUTOFF`] bandwidths along each axis. Because the
/// kernel is a product, the x marginal of the estimate is exactly the 1-D estimate of
/// the x samples with bandwidth `h_x` ([`Density2d::marginal_x`] reproduces it up to the
/// trapezoid error along y).
///
/// # Example
///
/// ```
/// use geardyn::analysis::{Bandwidth, Bandwidth2d, Kde1d, Kde2d, UniformGrid};
/// let pairs = [(0.0, 1.0), (0.5, -0.5), (-0.4, 0.2), (0.1, 0.0)];
/// let kde = Kde2d::new(&pairs, Bandwidth2d::Fixed(0.4, 0.6))?;
/// let gx = UniformGrid::new(-4.0, 4.5, 171)?;
/// let gy = UniformGrid::new(-5.5, 6.0, 231)?;
/// let p = kde.on_grid(&gx, &gy)?;
/// assert!((p.integral() - 1.0).abs() < 1e-12);
/// let xs: Vec<f64> = pairs.iter().map(|p| p.0).collect();
/// let px = Kde1d::new(&xs, Bandwidth::Fixed(0.4))?.on_grid(&gx);
/// assert!(p.marginal_x().l1_distance(&px)? < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Kde2d {
    pub(super) pairs: Vec<(f64, f64)>,
    pub(super) hx: f64,
    pub(super) hy: f64,
}

impl Kde2d {
    /// An estimator from the pairs `(x_i, y_i)` with the bandwidths from `rule`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) for no pair (two for a rule), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`samples`), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) / [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange)
    /// (`bandwidth_x`, `bandwidth_y`) for a bad fixed bandwidth (as for [`Kde1d::new`]) or
    /// a rule that gives zero, [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`bandwidth_x * bandwidth_y`) if the
    /// kernel's area is not a finite normal number.
    pub fn new(pairs: &[(f64, f64)], rule: Bandwidth2d) -> Result<Self> {
        check_pairs(pairs)?;
        let (hx, hy) = match rule {
            Bandwidth2d::Fixed(hx, hy) => (hx, hy),
            Bandwidth2d::Scott | Bandwidth2d::Robust => {
                check::at_least("samples", pairs.len(), 2)?;
                let n = pairs.len() as f64;
                let f = n.powf(-1.0 / 6.0);
                let sx = sorted(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
                let sy = sorted(&pairs.iter().map(|p| p.1).collect::<Vec<_>>());
                let (ax, ix) = scales(&sx);
                let (ay, iy) = scales(&sy);
                if rule == Bandwidth2d::Scott {
                    (ax * f, ay * f)
                } else {
                    (robust(ax, ix) * f, robust(ay, iy) * f)
                }
            }
        };
        let hx = check_bandwidth("bandwidth_x", hx)?;
        let hy = check_bandwidth("bandwidth_y", hy)?;
        check_bandwidth("bandwidth_x * bandwidth_y", hx * hy)?;
        let mut pairs = pairs.to_vec();
        pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self { pairs, hx, hy })
    }
    /// The bandwidths `(h_x, h_y)`.
    pub fn bandwidths(&self) -> (f64, f64) {
        (self.hx, self.hy)
    }
    /// The pairs, sorted by `x`.
    pub(crate) fn pairs(&self) -> &[(f64, f64)] {
        &self.pairs
    }
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }
    /// Always `false`.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
    /// `p̂(x, y)` (0 for a non-finite argument).
    pub fn density(&self, x: f64, y: f64) -> f64 {
        if !(x.is_finite() && y.is_finite()) {
            return 0.0;
        }
        let rx = KDE_CUTOFF * self.hx;
        let ry = KDE_CUTOFF * self.hy;
        let lo = self.pairs.partition_point(|p| p.0 < x - rx);
        let hi = self.pairs.partition_point(|p| p.0 <= x + rx);
        let sum: f64 = self.pairs[lo..hi]
            .iter()
            .filter(|p| (p.1 - y).abs() <= ry)
            .map(|p| {
                let u = (x - p.0) / self.hx;
                let v = (y - p.1) / self.hy;
                (-0.5 * (u * u + v * v)).exp()
            })
            .sum();
        sum / (self.pairs.len() as f64 * 2.0 * PI * self.hx * self.hy)
    }
    /// `p̂` on the product grid `gx × gy`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`nx * ny`) for more than [`MAX_GRID_NODES`] points in all
    /// (checked before anything is allocated).
    pub fn on_grid(&self, gx: &UniformGrid, gy: &UniformGrid) -> Result<Density2d> {
        let ny = gy.len();
        let n = check::product("nx * ny", &[gx.len(), ny], MAX_GRID_NODES)?;
        let mut values = vec![0.0; n];
        let rx = KDE_CUTOFF * self.hx;
        let ry = KDE_CUTOFF * self.hy;
        let mut wy = Vec::new();
        for &(a, b) in &self.pairs {
            let jr = gy.window(b, ry);
            if jr.is_empty() {
                continue;
            }
            wy.clear();
            wy.extend(jr.clone().map(|j| {
                let v = (gy.point(j) - b) / self.hy;
                (-0.5 * v * v).exp()
            }));
            for i in gx.window(a, rx) {
                let u = (gx.point(i) - a) / self.hx;
                let wx = (-0.5 * u * u).exp();
                let row = &mut values[i * ny + jr.start..i * ny + jr.end];
                for (v, &w) in row.iter_mut().zip(&wy) {
                    *v += wx * w;
                }
            }
        }
        let norm = 1.0 / (self.pairs.len() as f64 * 2.0 * PI * self.hx * self.hy);
        for v in &mut values {
            *v *= norm;
        }
        Ok(Density2d {
            x: *gx,
            y: *gy,
            values,
        })
    }
}
