//! Fixed-bin histograms in one and two dimensions: the ensemble's accumulators and the
//! normalised histogram densities of samples.

use crate::check;
use crate::error::{ConfigError, Error, MergeError, Result};

use super::super::bins::{Bins, Bins2d};
use super::super::moments::add_counts;
/// Pairs: at least one, each coordinate finite (`samples`).
pub(crate) fn check_pairs(pairs: &[(f64, f64)]) -> Result<()> {
    check::at_least("samples", pairs.len(), 1)?;
    for &(a, b) in pairs {
        check::finite("samples", a)?;
        check::finite("samples", b)?;
    }
    Ok(())
}

/// A fixed-bin histogram on `[low, high)` with `bins` bins, plus under- and overflow
/// counts (and a count of NaN samples, which fall in no bin), and the density it estimates:
/// `count / (total · width)` per bin, so that `Σ density · width` is the fraction of the
/// samples inside the range (1 when the range covers every sample;
/// [`Histogram::renormalised`] makes it 1 over the range).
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
///
/// // the normalised histogram of samples (the last bin takes `x = high`)
/// let p = Histogram::from_samples(&[0.1, 0.2, 0.6, 0.7, 0.8], 0.0, 1.0, 2)?;
/// assert_eq!(p.density(), [0.8, 1.2]);
/// assert!((p.integral() - 1.0).abs() < 1e-15);
/// assert!((p.probability(0.25, 0.75)? - 0.5).abs() < 1e-15); // 0.8·0.25 + 1.2·0.25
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
    /// Histogram of `samples` with `bins` equal bins on `[low, high)`, the last bin also
    /// taking `x = high` ([`Bins::index_closed`]); samples below `low` count as underflow,
    /// those above `high` as overflow.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`samples` empty, `bins` zero), [`ConfigError::NotFinite`]
    /// (`samples`), those of [`Histogram::new`] for a bad range.
    pub fn from_samples(samples: &[f64], low: f64, high: f64, bins: usize) -> Result<Self> {
        check::samples("samples", samples)?;
        let b = Bins::new(low, high, bins)?;
        let mut h = Self::empty(b);
        for &x in samples {
            match b.index_closed(x) {
                Some(i) => h.counts[i] += 1,
                None if x < low => h.underflow += 1,
                None => h.overflow += 1,
            }
        }
        Ok(h)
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
    /// Samples in no bin that are neither below nor above the range: NaN samples (and, in
    /// a marginal of a [`Histogram2d`], the pairs outside its rectangle).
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
    /// Bin edges (`bins + 1` values, [`Bins::edges`]).
    pub fn edges(&self) -> Vec<f64> {
        self.bins().edges()
    }
    /// The density estimate per bin: `count / (total · width)` (integrates to the fraction
    /// of samples inside the range; [`Bins::density`]; NaN without samples).
    pub fn density(&self) -> Vec<f64> {
        self.bins().density(&self.counts, self.total())
    }
    /// `Σ density · width`: the fraction of the samples inside the range.
    pub fn integral(&self) -> f64 {
        self.density().iter().sum::<f64>() * self.width()
    }
    /// `∫_a^b` of the piecewise-constant density (bins partly inside count by overlap).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] for a non-finite bound, [`ConfigError::EmptyInterval`] if
    /// `b <= a`.
    pub fn probability(&self, a: f64, b: f64) -> Result<f64> {
        check::interval(a, b)?;
        let edges = self.edges();
        Ok(self
            .density()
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
    /// The same bins with the samples inside the range only (under- and overflow and NaN
    /// counts dropped): a density of integral 1.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`samples`) if no sample lies inside the range.
    pub fn renormalised(&self) -> Result<Self> {
        if self.counts.iter().all(|&c| c == 0) {
            return Err(Error::Config(ConfigError::TooFew {
                name: "samples",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self {
            underflow: 0,
            overflow: 0,
            nan: 0,
            ..self.clone()
        })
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
/// assert_eq!(h.marginal_x().counts(), [1, 3]); // the pair outside counts in the total
/// assert_eq!(Histogram2d::from_pairs(&[(0.2, 0.2), (2.0, 0.5)], (0.0, 1.0, 2), (0.0, 1.0, 2))?, {
///     let mut g = Histogram2d::new((0.0, 1.0, 2), (0.0, 1.0, 2))?;
///     g.push(0.2, 0.2);
///     g.push(2.0, 0.5);
///     g
/// });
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
    /// Histogram of the pairs `(x, y)` on `[x.0, x.1) × [y.0, y.1)` with `x.2 × y.2` cells
    /// (upper edges inclusive, [`Bins2d::index_closed`]); pairs outside count as
    /// [`Histogram2d::outside`].
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] for no pairs, [`ConfigError::NotFinite`] (`samples`) for a
    /// non-finite coordinate, those of [`Histogram2d::new`] for bad axes.
    pub fn from_pairs(
        pairs: &[(f64, f64)],
        x: (f64, f64, usize),
        y: (f64, f64, usize),
    ) -> Result<Self> {
        check_pairs(pairs)?;
        let mut h = Self::new(x, y)?;
        let bins = h.bins();
        for &(a, b) in pairs {
            match bins.index_closed(a, b) {
                Some(k) => h.counts[k] += 1,
                None => h.outside += 1,
            }
        }
        Ok(h)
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
    /// Cell widths `(wx, wy)`.
    pub fn widths(&self) -> (f64, f64) {
        self.bins().widths()
    }
    /// Density per cell: `count / (total · cell area)` ([`Bins2d::density`]).
    pub fn density(&self) -> Vec<f64> {
        self.bins().density(&self.counts, self.total())
    }
    /// `Σ density · cell area`: the fraction of the pairs inside.
    pub fn integral(&self) -> f64 {
        self.counts.iter().sum::<u64>() as f64 / self.total() as f64
    }
    /// The marginal histogram of x: the counts summed over y; the pairs outside the
    /// rectangle count in its total as samples in no bin ([`Histogram::nan`]), so that
    /// its density is the 2-D density integrated over y.
    pub fn marginal_x(&self) -> Histogram {
        let (counts, _) = self.bins().marginals(&self.counts);
        self.marginal(&self.x, counts)
    }
    /// The marginal histogram of y (as [`Histogram2d::marginal_x`]).
    pub fn marginal_y(&self) -> Histogram {
        let (_, counts) = self.bins().marginals(&self.counts);
        self.marginal(&self.y, counts)
    }
    fn marginal(&self, axis: &Histogram, counts: Vec<u64>) -> Histogram {
        Histogram {
            counts,
            nan: self.outside,
            ..axis.clone()
        }
    }
}
