//! Probability densities: normalised histograms, Gaussian kernel density estimates (1-D,
//! 2-D), marginals.

use crate::error::ConfigError;
use core::f64::consts::PI;

use crate::ensemble::{Bins, Bins2d, Histogram, Histogram2d};
use crate::error::{check, Error, Result};
use crate::limits::MAX_GRID_NODES;

use super::{check_same_len, check_samples, check_samples_min, quantile_sorted, sorted};

/// The kernel of [`Kde1d`] and [`Kde2d`] is cut off at this many bandwidths.
///
/// The Gaussian mass beyond ±8 bandwidths is `erfc(8/√2) ≈ 1.2e-15`, so the cut-off
/// changes a density by less than that relative amount of its total mass.
pub const KDE_CUTOFF: f64 = 8.0;

/// A uniform grid of `n >= 2` points from `low` to `high` inclusive.
///
/// ```
/// use geardyn::analysis::UniformGrid;
/// let g = UniformGrid::new(-1.0, 1.0, 5)?;
/// assert_eq!(g.points(), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
/// assert_eq!(g.spacing(), 0.5);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct UniformGrid {
    low: f64,
    high: f64,
    n: usize,
}

impl UniformGrid {
    /// `2 <= n <=` [`MAX_GRID_NODES`] points, `low < high` finite with a finite width, and a
    /// spacing that is a normal number of at least `ε · max(|low|, |high|)` (the points are
    /// distinct).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad range (`high − low` for an
    /// infinite width), [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`points`) for `n < 2` or
    /// above the limit, [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`spacing`) for a zero or subnormal spacing.
    pub fn new(low: f64, high: f64, n: usize) -> Result<Self> {
        if n < 2 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "points",
                value: n,
                min: 2,
            }));
        }
        check::size("points", n, MAX_GRID_NODES)?;
        check::spacing(low, high, n - 1)?;
        Ok(Self { low, high, n })
    }
    /// First point.
    pub fn low(&self) -> f64 {
        self.low
    }
    /// Last point.
    pub fn high(&self) -> f64 {
        self.high
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Always `false` (a grid has at least two points).
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Spacing `(high − low) / (n − 1)`.
    pub fn spacing(&self) -> f64 {
        (self.high - self.low) / (self.n - 1) as f64
    }
    /// Point `i`: `low + i · spacing` (the last one is `high` exactly).
    pub fn point(&self, i: usize) -> f64 {
        if i + 1 == self.n {
            self.high
        } else {
            self.low + i as f64 * self.spacing()
        }
    }
    /// All points.
    pub fn points(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.point(i)).collect()
    }
    /// Trapezoid weights (`spacing/2` at the ends, `spacing` inside).
    fn weight(&self, i: usize) -> f64 {
        let h = self.spacing();
        if i == 0 || i + 1 == self.n {
            0.5 * h
        } else {
            h
        }
    }
    /// Index range of the points within `[x − r, x + r]`.
    fn window(&self, x: f64, r: f64) -> core::ops::Range<usize> {
        let h = self.spacing();
        let lo = ((x - r - self.low) / h).ceil().max(0.0);
        let hi = ((x + r - self.low) / h).floor() + 1.0;
        let hi = hi.min(self.n as f64);
        if !(hi > lo) {
            return 0..0;
        }
        (lo as usize)..(hi as usize)
    }
}

/// A density sampled on a [`UniformGrid`]; integrals are by the trapezoid rule (the exact
/// integral of the piecewise-linear interpolant).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Density1d {
    grid: UniformGrid,
    values: Vec<f64>,
}

impl Density1d {
    /// A density from its values on `grid` (finite and `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`) if `values.len() != grid.len()`,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`values`) for a non-finite or negative
    /// value.
    pub fn new(grid: UniformGrid, values: Vec<f64>) -> Result<Self> {
        check_same_len("values", values.len(), grid.len())?;
        check_density_values(&values)?;
        Ok(Self { grid, values })
    }
    /// The grid.
    pub fn grid(&self) -> &UniformGrid {
        &self.grid
    }
    /// The grid points.
    pub fn points(&self) -> Vec<f64> {
        self.grid.points()
    }
    /// The values at the grid points.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// `∫ p` over the grid (trapezoid rule).
    pub fn integral(&self) -> f64 {
        self.values
            .iter()
            .enumerate()
            .map(|(i, &v)| v * self.grid.weight(i))
            .sum()
    }
    /// The linear interpolant at `x` (0 outside the grid).
    pub fn at(&self, x: f64) -> f64 {
        let h = self.grid.spacing();
        let u = (x - self.grid.low) / h;
        if !(u >= 0.0 && x <= self.grid.high) {
            return 0.0;
        }
        let i = (u.floor() as usize).min(self.grid.n - 2);
        let f = u - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }
    /// `P(a ≤ X ≤ b) = ∫_a^b p`: the exact integral of the linear interpolant over
    /// `[a, b] ∩ [low, high]` (the density is taken as zero outside the grid).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite bound, [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `b <= a`.
    pub fn probability(&self, a: f64, b: f64) -> Result<f64> {
        check::interval(a, b)?;
        let lo = a.max(self.grid.low);
        let hi = b.min(self.grid.high);
        if !(hi > lo) {
            return Ok(0.0);
        }
        let h = self.grid.spacing();
        let mut total = 0.0;
        for i in 0..self.grid.n - 1 {
            let x0 = self.grid.point(i);
            let x1 = self.grid.point(i + 1);
            let s = lo.max(x0);
            let e = hi.min(x1);
            if e > s {
                // linear interpolant between (x0, v0) and (x1, v1), integrated on [s, e]
                let (v0, v1) = (self.values[i], self.values[i + 1]);
                let f = |x: f64| v0 + (v1 - v0) * (x - x0) / h;
                total += 0.5 * (f(s) + f(e)) * (e - s);
            }
        }
        Ok(total)
    }
    /// `∫ |p − q|` (trapezoid rule) against a density on the same grid.
    ///
    /// # Errors
    ///
    /// [`ConfigError::GridMismatch`](crate::ConfigError::GridMismatch) if the grids differ.
    pub fn l1_distance(&self, other: &Density1d) -> Result<f64> {
        if self.grid != other.grid {
            let axis = |g: &UniformGrid| (g.low, g.spacing(), g.n);
            return Err(Error::Config(ConfigError::GridMismatch {
                axis: "grid",
                expected: axis(&self.grid),
                got: axis(&other.grid),
            }));
        }
        Ok(self
            .values
            .iter()
            .zip(&other.values)
            .enumerate()
            .map(|(i, (p, q))| (p - q).abs() * self.grid.weight(i))
            .sum())
    }
}

/// A joint density on a product of two [`UniformGrid`]s, row-major:
/// `values()[i * ny + j]` at `(x_i, y_j)`. Integrals by the 2-D trapezoid rule.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Density2d {
    x: UniformGrid,
    y: UniformGrid,
    values: Vec<f64>,
}

impl Density2d {
    /// A joint density from its values, row-major (`values[i * ny + j]`, finite and
    /// `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`) if `values.len() != nx · ny`,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`values`) for a non-finite or negative
    /// value.
    pub fn new(x: UniformGrid, y: UniformGrid, values: Vec<f64>) -> Result<Self> {
        check_same_len("values", values.len(), x.len().saturating_mul(y.len()))?;
        check_density_values(&values)?;
        Ok(Self { x, y, values })
    }
    /// The x grid.
    pub fn x_grid(&self) -> &UniformGrid {
        &self.x
    }
    /// The y grid.
    pub fn y_grid(&self) -> &UniformGrid {
        &self.y
    }
    /// The values, row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The value at `(x_i, y_j)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for an index outside the grid.
    pub fn value(&self, i: usize, j: usize) -> Result<f64> {
        super::check_index("i", i, self.x.len())?;
        super::check_index("j", j, self.y.len())?;
        Ok(self.values[i * self.y.len() + j])
    }
    /// `∬ p` (2-D trapezoid rule).
    pub fn integral(&self) -> f64 {
        let ny = self.y.len();
        let mut s = 0.0;
        for i in 0..self.x.len() {
            let wi = self.x.weight(i);
            for j in 0..ny {
                s += self.values[i * ny + j] * wi * self.y.weight(j);
            }
        }
        s
    }
    /// The marginal density of x, `p_X(x_i) = ∫ p(x_i, y) dy` (trapezoid rule along y).
    pub fn marginal_x(&self) -> Density1d {
        let ny = self.y.len();
        let values = (0..self.x.len())
            .map(|i| {
                (0..ny)
                    .map(|j| self.values[i * ny + j] * self.y.weight(j))
                    .sum()
            })
            .collect();
        Density1d {
            grid: self.x,
            values,
        }
    }
    /// The marginal density of y, `p_Y(y_j) = ∫ p(x, y_j) dx` (trapezoid rule along x).
    pub fn marginal_y(&self) -> Density1d {
        let ny = self.y.len();
        let mut values = vec![0.0; ny];
        for i in 0..self.x.len() {
            let wi = self.x.weight(i);
            for (j, v) in values.iter_mut().enumerate() {
                *v += self.values[i * ny + j] * wi;
            }
        }
        Density1d {
            grid: self.y,
            values,
        }
    }
}

/// Density values: at least one, each finite and `>= 0`.
fn check_density_values(values: &[f64]) -> Result<()> {
    check_samples("values", values)?;
    for &v in values {
        check::non_negative("values", v)?;
    }
    Ok(())
}

/// A normalised histogram: bin densities `count / (total · width)`, so that
/// `Σ density · width` is the fraction of the samples inside the range (1 when the range
/// covers every sample; [`HistogramDensity::renormalised`] makes it 1 over the range).
///
/// ```
/// use geardyn::analysis::HistogramDensity;
/// let h = HistogramDensity::from_samples(&[0.1, 0.2, 0.6, 0.7, 0.8], 0.0, 1.0, 2)?;
/// assert_eq!(h.density(), &[0.8, 1.2]);
/// assert!((h.integral() - 1.0).abs() < 1e-15);
/// assert!((h.probability(0.25, 0.75)? - 0.5).abs() < 1e-15); // 0.8·0.25 + 1.2·0.25
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct HistogramDensity {
    bins: Bins,
    counts: Vec<u64>,
    total: u64,
    #[cfg_attr(feature = "serde", serde(skip))]
    density: Vec<f64>,
}

/// Counts of a normalised histogram: one per bin, normalised by a `total >= 1` that
/// counts every one of them ([`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`counts`),
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`),
/// [`DataError::CountsExceedTotal`](crate::DataError::CountsExceedTotal)).
fn check_counts(bins: usize, counts: &[u64], total: u64) -> Result<()> {
    check_same_len("counts", counts.len(), bins)?;
    if total == 0 {
        return Err(Error::Config(ConfigError::TooFew {
            name: "samples",
            value: 0,
            min: 1,
        }));
    }
    let sum: u128 = counts.iter().map(|&c| u128::from(c)).sum();
    if sum > u128::from(total) {
        return Err(Error::Data(crate::error::DataError::CountsExceedTotal {
            counts: sum,
            total,
        }));
    }
    Ok(())
}

impl HistogramDensity {
    fn from_counts(bins: Bins, counts: Vec<u64>, total: u64) -> Result<Self> {
        check_counts(bins.len(), &counts, total)?;
        let density = bins.density(&counts, total);
        Ok(Self {
            bins,
            counts,
            total,
            density,
        })
    }

    /// Histogram of `samples` with `bins` equal bins on `[low, high)` (the last bin also
    /// takes `x = high`, [`Bins::index_closed`]); samples outside count in the total only.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples` empty, `bins` zero), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`samples`),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad range.
    pub fn from_samples(samples: &[f64], low: f64, high: f64, bins: usize) -> Result<Self> {
        check_samples("samples", samples)?;
        let b = Bins::new(low, high, bins)?;
        let mut counts = vec![0u64; bins];
        for &x in samples {
            if let Some(i) = b.index_closed(x) {
                counts[i] += 1;
            }
        }
        Self::from_counts(b, counts, samples.len() as u64)
    }

    /// From an ensemble [`Histogram`] (its under- and overflow count in the total): the
    /// same bins, and the same densities as [`Histogram::density`].
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) for an empty histogram.
    pub fn from_histogram(h: &Histogram) -> Result<Self> {
        Self::from_counts(h.bins(), h.counts().to_vec(), h.total())
    }

    /// The same bins normalised over the samples inside the range (integral 1).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) if no sample lies inside the range.
    pub fn renormalised(&self) -> Result<Self> {
        let inside = self.counts.iter().sum();
        Self::from_counts(self.bins, self.counts.clone(), inside)
    }
    /// Its bins.
    pub fn bins(&self) -> Bins {
        self.bins
    }
    /// `[low, high)`.
    pub fn range(&self) -> (f64, f64) {
        self.bins.range()
    }
    /// Bin width.
    pub fn width(&self) -> f64 {
        self.bins.width()
    }
    /// Bin centres ([`Bins::centers`]).
    pub fn centers(&self) -> Vec<f64> {
        self.bins.centers()
    }
    /// Bin edges (`bins + 1` values, [`Bins::edges`]).
    pub fn edges(&self) -> Vec<f64> {
        self.bins.edges()
    }
    /// Density per bin.
    pub fn density(&self) -> &[f64] {
        &self.density
    }
    /// Counts per bin.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }
    /// Samples counted in the normalisation.
    pub fn total(&self) -> u64 {
        self.total
    }
    /// `Σ density · width` (exact for a piecewise-constant density).
    pub fn integral(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.width()
    }
    /// `∫_a^b` of the piecewise-constant density (bins partly inside count by overlap).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite bound, [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `b <= a`.
    pub fn probability(&self, a: f64, b: f64) -> Result<f64> {
        check::interval(a, b)?;
        let edges = self.edges();
        Ok(self
            .density
            .iter()
            .enumerate()
            .map(|(i, &d)| {
                let s = a.max(edges[i]);
                let e = b.min(edges[i + 1]);
                if e > s {
                    d * (e - s)
                } else {
                    0.0
                }
            })
            .sum())
    }
}

/// A normalised 2-D histogram: cell densities `count / (total · cell area)`, row-major
/// (`density()[i * ny + j]`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct HistogramDensity2d {
    bins: Bins2d,
    counts: Vec<u64>,
    total: u64,
}

impl HistogramDensity2d {
    fn from_counts(bins: Bins2d, counts: Vec<u64>, total: u64) -> Result<Self> {
        check_counts(bins.len(), &counts, total)?;
        Ok(Self {
            bins,
            counts,
            total,
        })
    }

    /// Histogram of the pairs `(x, y)` on `[x.0, x.1) × [y.0, y.1)` with `x.2 × y.2` cells
    /// (upper edges inclusive, [`Bins2d::index_closed`]); pairs outside count in the total
    /// only.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) for no pairs or zero bins, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`samples`) for
    /// a non-finite coordinate, those of [`Bins2d::new`] for bad ranges or more than
    /// [`MAX_BINS`](crate::limits::MAX_BINS) cells (checked before anything is allocated).
    pub fn from_pairs(
        pairs: &[(f64, f64)],
        x: (f64, f64, usize),
        y: (f64, f64, usize),
    ) -> Result<Self> {
        check_pairs(pairs)?;
        let bins = Bins2d::new(x, y)?;
        let mut counts = vec![0u64; bins.len()];
        for &(a, b) in pairs {
            if let Some(k) = bins.index_closed(a, b) {
                counts[k] += 1;
            }
        }
        Self::from_counts(bins, counts, pairs.len() as u64)
    }

    /// From an ensemble [`Histogram2d`] (samples outside count in the total): the same
    /// cells, and the same densities as [`Histogram2d::density`].
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) for an empty histogram.
    pub fn from_histogram(h: &Histogram2d) -> Result<Self> {
        Self::from_counts(h.bins(), h.counts().to_vec(), h.total())
    }
    /// Its cells.
    pub fn bins(&self) -> Bins2d {
        self.bins
    }
    /// Cell widths `(wx, wy)`.
    pub fn widths(&self) -> (f64, f64) {
        self.bins.widths()
    }
    /// Number of cells `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        self.bins.shape()
    }
    /// Cell centres along x and along y ([`Bins2d::centers`]).
    pub fn centers(&self) -> (Vec<f64>, Vec<f64>) {
        self.bins.centers()
    }
    /// Counts, row-major.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }
    /// Density per cell, row-major ([`Bins2d::density`]).
    pub fn density(&self) -> Vec<f64> {
        self.bins.density(&self.counts, self.total)
    }
    /// `Σ density · cell area` (the fraction of the pairs inside).
    pub fn integral(&self) -> f64 {
        self.counts.iter().sum::<u64>() as f64 / self.total as f64
    }
    /// Marginal histogram density of x (sum over y times `wy`).
    pub fn marginal_x(&self) -> HistogramDensity {
        let (counts, _) = self.bins.marginals(&self.counts);
        HistogramDensity::from_counts(self.bins.x(), counts, self.total)
            .expect("total > 0 by construction")
    }
    /// Marginal histogram density of y (sum over x times `wx`).
    pub fn marginal_y(&self) -> HistogramDensity {
        let (_, counts) = self.bins.marginals(&self.counts);
        HistogramDensity::from_counts(self.bins.y(), counts, self.total)
            .expect("total > 0 by construction")
    }
}

fn check_pairs(pairs: &[(f64, f64)]) -> Result<()> {
    if pairs.is_empty() {
        return Err(Error::Config(ConfigError::TooFew {
            name: "samples",
            value: 0,
            min: 1,
        }));
    }
    for &(a, b) in pairs {
        check::finite("samples", a)?;
        check::finite("samples", b)?;
    }
    Ok(())
}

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
    samples: Vec<f64>,
    h: f64,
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
        check_samples("samples", samples)?;
        let s = sorted(samples);
        let n = s.len() as f64;
        let h = match rule {
            Bandwidth::Fixed(h) => h,
            Bandwidth::Silverman | Bandwidth::Scott => {
                check_samples_min("samples", samples, 2)?;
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
    pairs: Vec<(f64, f64)>,
    hx: f64,
    hy: f64,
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
                if pairs.len() < 2 {
                    return Err(Error::Config(ConfigError::TooFew {
                        name: "samples",
                        value: pairs.len(),
                        min: 2,
                    }));
                }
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

/// The stored forms of the densities and estimators, each read back through its
/// constructor: a grid through [`UniformGrid::new`], a density through
/// [`Density1d::new`] / [`Density2d::new`], a histogram density through the checks of its
/// counts (the densities are recomputed from them), a KDE through the checks of its
/// samples and bandwidth (with the samples as they were kept: sorted).
#[cfg(feature = "serde")]
mod stored {
    use super::*;
    use crate::error::DataError;
    use crate::serde_io::constructed_deserialize;

    #[derive(serde::Deserialize)]
    pub(super) struct RawGrid {
        low: f64,
        high: f64,
        n: usize,
    }
    constructed_deserialize!(UniformGrid, RawGrid, "uniform grid", |r| UniformGrid::new(
        r.low, r.high, r.n
    ));

    #[derive(serde::Deserialize)]
    pub(super) struct RawDensity1d {
        grid: UniformGrid,
        values: Vec<f64>,
    }
    constructed_deserialize!(Density1d, RawDensity1d, "density", |r| Density1d::new(
        r.grid, r.values
    ));

    #[derive(serde::Deserialize)]
    pub(super) struct RawDensity2d {
        x: UniformGrid,
        y: UniformGrid,
        values: Vec<f64>,
    }
    constructed_deserialize!(Density2d, RawDensity2d, "density", |r| Density2d::new(
        r.x, r.y, r.values
    ));

    #[derive(serde::Deserialize)]
    pub(super) struct RawCounts<B> {
        bins: B,
        counts: Vec<u64>,
        total: u64,
    }
    constructed_deserialize!(
        HistogramDensity,
        RawCounts<Bins>,
        "histogram density",
        |r| HistogramDensity::from_counts(r.bins, r.counts, r.total)
    );
    constructed_deserialize!(
        HistogramDensity2d,
        RawCounts<Bins2d>,
        "histogram density",
        |r| HistogramDensity2d::from_counts(r.bins, r.counts, r.total)
    );

    /// `xs` sorted (as [`sorted`] keeps samples), else [`DataError::NotSorted`].
    fn check_sorted(name: &'static str, xs: impl Iterator<Item = f64>) -> Result<()> {
        let mut prev = f64::NEG_INFINITY;
        for (index, x) in xs.enumerate() {
            if prev.total_cmp(&x).is_gt() {
                return Err(Error::Data(DataError::NotSorted {
                    name,
                    index,
                    value: x,
                }));
            }
            prev = x;
        }
        Ok(())
    }

    #[derive(serde::Deserialize)]
    pub(super) struct RawKde1d {
        samples: Vec<f64>,
        h: f64,
    }
    constructed_deserialize!(Kde1d, RawKde1d, "kernel density estimate", |r| {
        let kde = Kde1d::new(&r.samples, Bandwidth::Fixed(r.h))?;
        check_sorted("samples", r.samples.iter().copied())?;
        Ok(Kde1d {
            samples: r.samples,
            ..kde
        })
    });

    #[derive(serde::Deserialize)]
    pub(super) struct RawKde2d {
        pairs: Vec<(f64, f64)>,
        hx: f64,
        hy: f64,
    }
    constructed_deserialize!(Kde2d, RawKde2d, "kernel density estimate", |r| {
        let kde = Kde2d::new(&r.pairs, Bandwidth2d::Fixed(r.hx, r.hy))?;
        check_sorted("samples", r.pairs.iter().map(|p| p.0))?;
        Ok(Kde2d {
            pairs: r.pairs,
            ..kde
        })
    });
}
