//! Fixed-bin histograms in one and two dimensions.

use crate::error::{MergeError, Result};

use super::super::bins::{Bins, Bins2d};
use super::super::moments::add_counts;
/// A fixed-bin histogram on `[low, high)` with `bins` bins, plus under- and overflow
/// counts (and a count of NaN samples, which fall in no bin).
///
/// ```
/// use geardyn::ensemble::Histogram;
/// let mut h = Histogram::new(0.0, 1.0, 4)?;
/// for x in [0.1, 0.3, 0.35, 0.9, 1.0, -0.5, f64::NAN] {
///     h.push(x);
/// }
/// assert_eq!(h.counts(), [1, 2, 0, 1]);
/// assert_eq!((h.underflow(), h.overflow(), h.nan(), h.total()), (1, 1, 1, 7));
/// // density per bin: count / (total · width), over every sample pushed
/// assert_eq!(h.density()[1], 2.0 / (7.0 * 0.25));
/// let mut other = Histogram::new(0.0, 1.0, 4)?;
/// other.push(0.6);
/// h.merge(&other)?;
/// assert_eq!(h.counts(), [1, 2, 1, 1]);
/// assert!(h.merge(&Histogram::new(0.0, 2.0, 4)?).is_err()); // other bins
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Histogram {
    pub(super) low: f64,
    pub(super) high: f64,
    pub(super) counts: Vec<u64>,
    pub(super) underflow: u64,
    pub(super) overflow: u64,
    pub(super) nan: u64,
}

impl Histogram {
    /// An empty histogram: `low < high` finite with a finite width, `1 <= bins <=`
    /// [`MAX_BINS`](crate::limits::MAX_BINS), and a bin width that is a normal number of at least
    /// `ε · max(|low|, |high|)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`bins` 0), [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`bins` above the limit),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad range (`high − low` for an
    /// infinite width), [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`spacing`) for a zero or subnormal bin width.
    pub fn new(low: f64, high: f64, bins: usize) -> Result<Self> {
        let b = Bins::new(low, high, bins)?;
        Ok(Self::empty(b))
    }
    fn empty(b: Bins) -> Self {
        let (low, high) = b.range();
        Self {
            low,
            high,
            counts: vec![0; b.len()],
            underflow: 0,
            overflow: 0,
            nan: 0,
        }
    }
    /// Its bins.
    #[inline]
    pub fn bins(&self) -> Bins {
        Bins::unchecked(self.low, self.high, self.counts.len())
    }
    /// Bin index of `x`, or `None` outside `[low, high)` ([`Bins::index`]).
    #[inline]
    pub fn bin(&self, x: f64) -> Option<usize> {
        self.bins().index(x)
    }
    /// Count one sample.
    #[inline]
    pub fn push(&mut self, x: f64) {
        match self.bin(x) {
            Some(i) => self.counts[i] += 1,
            None if x < self.low => self.underflow += 1,
            None if x.is_nan() => self.nan += 1,
            None => self.overflow += 1,
        }
    }
    /// Merge a histogram with the same bins.
    ///
    /// # Errors
    ///
    /// [`MergeError::BinsMismatch`] for different bins, [`MergeError::CountOverflow`] if a
    /// merged count would exceed `2^63` (nothing merged).
    pub fn merge(&mut self, other: &Histogram) -> Result<()> {
        if other.counts.len() != self.counts.len()
            || other.low.to_bits() != self.low.to_bits()
            || other.high.to_bits() != self.high.to_bits()
        {
            return Err(MergeError::BinsMismatch {
                axis: "",
                expected: (self.low, self.high, self.counts.len()),
                got: (other.low, other.high, other.counts.len()),
            }
            .into());
        }
        add_counts(self.total(), other.total())?;
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.underflow += other.underflow;
        self.overflow += other.overflow;
        self.nan += other.nan;
        Ok(())
    }
    /// The counts per bin.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }
    /// Samples below `low`.
    pub fn underflow(&self) -> u64 {
        self.underflow
    }
    /// Samples at or above `high`.
    pub fn overflow(&self) -> u64 {
        self.overflow
    }
    /// NaN samples.
    pub fn nan(&self) -> u64 {
        self.nan
    }
    /// Total samples, inside or outside the range (NaN ones included).
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.underflow + self.overflow + self.nan
    }
    /// `[low, high)`.
    pub fn range(&self) -> (f64, f64) {
        (self.low, self.high)
    }
    /// Bin width.
    pub fn width(&self) -> f64 {
        self.bins().width()
    }
    /// Bin centres ([`Bins::centers`]).
    pub fn centers(&self) -> Vec<f64> {
        self.bins().centers()
    }
    /// The density estimate per bin: `count / (total · width)` (integrates to the fraction
    /// of samples inside the range; [`Bins::density`]).
    pub fn density(&self) -> Vec<f64> {
        self.bins().density(&self.counts, self.total())
    }
}

/// A fixed-bin 2-D histogram over `[x_low, x_high) × [y_low, y_high)`, with a count of the
/// samples outside (a NaN coordinate counts as outside).
///
/// ```
/// use geardyn::ensemble::Histogram2d;
/// let mut h = Histogram2d::new((0.0, 1.0, 2), (0.0, 1.0, 2))?;
/// for (x, y) in [(0.2, 0.2), (0.7, 0.2), (0.7, 0.8), (0.7, 0.9), (2.0, 0.5)] {
///     h.push(x, y);
/// }
/// // cells in row order of x: (x0, y0), (x0, y1), (x1, y0), (x1, y1)
/// assert_eq!(h.counts(), [1, 0, 1, 2]);
/// assert_eq!((h.outside(), h.total()), (1, 5));
/// assert_eq!(h.density()[3], 2.0 / (5.0 * 0.25));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Histogram2d {
    pub(super) x: Histogram,
    pub(super) y: Histogram,
    pub(super) counts: Vec<u64>,
    pub(super) outside: u64,
}

impl Histogram2d {
    /// An empty 2-D histogram; each axis `(low, high, bins)` as in [`Histogram::new`], and
    /// at most [`MAX_BINS`](crate::limits::MAX_BINS) cells in all (checked before anything is allocated).
    ///
    /// # Errors
    ///
    /// Those of [`Histogram::new`] for either axis, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`x bins × y bins`)
    /// for too many cells.
    pub fn new(x: (f64, f64, usize), y: (f64, f64, usize)) -> Result<Self> {
        let b = Bins2d::new(x, y)?;
        Ok(Self {
            x: Histogram::empty(b.x()),
            y: Histogram::empty(b.y()),
            counts: vec![0; b.len()],
            outside: 0,
        })
    }
    /// Its cells.
    #[inline]
    pub fn bins(&self) -> Bins2d {
        Bins2d::unchecked(self.x.bins(), self.y.bins())
    }
    /// Count one sample.
    #[inline]
    pub fn push(&mut self, x: f64, y: f64) {
        match self.bins().index(x, y) {
            Some(k) => self.counts[k] += 1,
            None => self.outside += 1,
        }
    }
    /// Merge a histogram with the same bins.
    ///
    /// # Errors
    ///
    /// [`MergeError::BinsMismatch`] for different bins, [`MergeError::CountOverflow`] if a
    /// merged count would exceed `2^63` (nothing merged).
    pub fn merge(&mut self, other: &Histogram2d) -> Result<()> {
        if self.x.range() != other.x.range()
            || self.y.range() != other.y.range()
            || self.shape() != other.shape()
        {
            let bins = |h: &Histogram| (h.low, h.high, h.counts.len());
            let (axis, a, b) = if bins(&self.x) != bins(&other.x) {
                ("x", &self.x, &other.x)
            } else {
                ("y", &self.y, &other.y)
            };
            return Err(MergeError::BinsMismatch {
                axis,
                expected: bins(a),
                got: bins(b),
            }
            .into());
        }
        add_counts(self.total(), other.total())?;
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.outside += other.outside;
        Ok(())
    }
    /// Counts, row-major: `counts()[i * ny + j]` for x bin `i`, y bin `j`.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }
    /// Samples outside the rectangle.
    pub fn outside(&self) -> u64 {
        self.outside
    }
    /// Total samples, inside or outside.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.outside
    }
    /// Number of bins `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.x.counts.len(), self.y.counts.len())
    }
    /// The x and y bin centres ([`Bins2d::centers`]).
    pub fn centers(&self) -> (Vec<f64>, Vec<f64>) {
        self.bins().centers()
    }
    /// Density per cell: `count / (total · cell area)` ([`Bins2d::density`]).
    pub fn density(&self) -> Vec<f64> {
        self.bins().density(&self.counts, self.total())
    }
}
