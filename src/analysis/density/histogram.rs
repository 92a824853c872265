//! Normalised histograms, 1-D and 2-D.

use crate::check;
use crate::ensemble::{Bins, Bins2d, Histogram, Histogram2d};
use crate::error::{ConfigError, Error, Result};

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
    check::same_len("counts", counts.len(), bins)?;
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
    pub(super) fn from_counts(bins: Bins, counts: Vec<u64>, total: u64) -> Result<Self> {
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
        check::samples("samples", samples)?;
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
    pub(super) fn from_counts(bins: Bins2d, counts: Vec<u64>, total: u64) -> Result<Self> {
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

pub(super) fn check_pairs(pairs: &[(f64, f64)]) -> Result<()> {
    check::at_least("samples", pairs.len(), 1)?;
    for &(a, b) in pairs {
        check::finite("samples", a)?;
        check::finite("samples", b)?;
    }
    Ok(())
}
