//! Equal-width bins, 1-D and 2-D: the binning, centres, edges and densities of the
//! histograms ([`super::Histogram`], [`super::Histogram2d`]) and of the densities of a
//! quantile sketch ([`super::BinnedPdf`]).

use crate::check;
use crate::error::{ConfigError, Error, Result};
use crate::limits::MAX_BINS;

/// Validate a histogram's range and bins before anything is allocated.
pub(crate) fn check_bins(low: f64, high: f64, bins: usize) -> Result<()> {
    if bins == 0 {
        return Err(Error::Config(ConfigError::TooFew {
            name: "bins",
            value: 0,
            min: 1,
        }));
    }
    check::size("bins", bins, MAX_BINS)?;
    check::spacing(low, high, bins)?;
    Ok(())
}

/// `n` equal bins on `[low, high)`: bin `i` is `[low + i w, low + (i + 1) w)` with
/// `w = (high − low) / n`.
///
/// ```
/// use geardyn::ensemble::Bins;
/// let b = Bins::new(0.0, 1.0, 4)?;
/// assert_eq!(b.index(0.3), Some(1));
/// assert_eq!((b.index(1.0), b.index_closed(1.0)), (None, Some(3)));
/// assert_eq!(b.centers(), [0.125, 0.375, 0.625, 0.875]);
/// assert_eq!(b.density(&[1, 1, 2, 0], 4), [1.0, 1.0, 2.0, 0.0]);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Bins {
    low: f64,
    high: f64,
    n: usize,
}

impl Bins {
    /// Bins on `[low, high)`: `low < high` finite with a finite width, `1 <= bins <=`
    /// [`MAX_BINS`], and a bin width that is a normal number of at least
    /// `ε · max(|low|, |high|)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`bins` 0), [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`bins` above the limit),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad range (`high − low` for an
    /// infinite width), [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`spacing`) for a zero or subnormal bin width.
    pub fn new(low: f64, high: f64, bins: usize) -> Result<Self> {
        check_bins(low, high, bins)?;
        Ok(Self::unchecked(low, high, bins))
    }
    /// Bins already validated (a histogram's own).
    pub(crate) fn unchecked(low: f64, high: f64, n: usize) -> Self {
        Self { low, high, n }
    }
    /// `[low, high)`.
    pub fn range(&self) -> (f64, f64) {
        (self.low, self.high)
    }
    /// Number of bins.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Always `false` (there is at least one bin).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// Bin width `(high − low) / n`.
    pub fn width(&self) -> f64 {
        (self.high - self.low) / self.n as f64
    }
    /// Bin index of `x`, or `None` outside `[low, high)` (NaN included).
    #[inline]
    pub fn index(&self, x: f64) -> Option<usize> {
        let u = (x - self.low) / (self.high - self.low) * self.n as f64;
        if u >= 0.0 && u < self.n as f64 {
            Some(u as usize)
        } else {
            None
        }
    }
    /// Bin index of `x` on `[low, high]`: as [`Bins::index`], with `x = high` in the last
    /// bin.
    #[inline]
    pub fn index_closed(&self, x: f64) -> Option<usize> {
        if x == self.high {
            Some(self.n - 1)
        } else {
            self.index(x)
        }
    }
    /// Bin centres `low + (i + ½) w`.
    pub fn centers(&self) -> Vec<f64> {
        let w = self.width();
        (0..self.n)
            .map(|i| self.low + (i as f64 + 0.5) * w)
            .collect()
    }
    /// Bin edges (`n + 1` values, `low + i w`, the last one `high`).
    pub fn edges(&self) -> Vec<f64> {
        let w = self.width();
        (0..=self.n)
            .map(|i| {
                if i == self.n {
                    self.high
                } else {
                    self.low + i as f64 * w
                }
            })
            .collect()
    }
    /// The density estimate per bin, `count / (total · width)`: it integrates to the
    /// fraction of the `total` samples that `counts` holds.
    pub fn density(&self, counts: &[u64], total: u64) -> Vec<f64> {
        let norm = total as f64 * self.width();
        counts.iter().map(|&c| c as f64 / norm).collect()
    }
}

/// Cells `x × y` of two [`Bins`], numbered row-major: cell `(i, j)` is `i · ny + j`.
///
/// ```
/// use geardyn::ensemble::{Bins, Bins2d};
/// let c = Bins2d::new((0.0, 1.0, 2), (0.0, 2.0, 4))?;
/// assert_eq!(c.index(0.7, 0.2), Some(4));
/// assert_eq!(c.density(&[0, 0, 0, 0, 2, 0, 0, 0], 2), [0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0]);
/// assert_eq!(c.x(), Bins::new(0.0, 1.0, 2)?);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Bins2d {
    x: Bins,
    y: Bins,
}

impl Bins2d {
    /// Cells of the axes `(low, high, bins)`, each as in [`Bins::new`], at most
    /// [`MAX_BINS`] in all.
    ///
    /// # Errors
    ///
    /// Those of [`Bins::new`] for either axis, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`x bins × y bins`) for
    /// too many cells.
    pub fn new(x: (f64, f64, usize), y: (f64, f64, usize)) -> Result<Self> {
        let x = Bins::new(x.0, x.1, x.2)?;
        let y = Bins::new(y.0, y.1, y.2)?;
        check::product("x bins × y bins", &[x.n, y.n], MAX_BINS)?;
        Ok(Self { x, y })
    }
    /// Cells of two validated axes.
    pub(crate) fn unchecked(x: Bins, y: Bins) -> Self {
        Self { x, y }
    }
    /// The x axis.
    pub fn x(&self) -> Bins {
        self.x
    }
    /// The y axis.
    pub fn y(&self) -> Bins {
        self.y
    }
    /// Number of cells `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.x.n, self.y.n)
    }
    /// Number of cells `nx · ny`.
    pub fn len(&self) -> usize {
        self.x.n * self.y.n
    }
    /// Always `false` (there is at least one cell).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Cell widths `(wx, wy)`.
    pub fn widths(&self) -> (f64, f64) {
        (self.x.width(), self.y.width())
    }
    /// The x and y bin centres.
    pub fn centers(&self) -> (Vec<f64>, Vec<f64>) {
        (self.x.centers(), self.y.centers())
    }
    /// Cell of `(x, y)`, or `None` outside `[x_low, x_high) × [y_low, y_high)`.
    #[inline]
    pub fn index(&self, x: f64, y: f64) -> Option<usize> {
        match (self.x.index(x), self.y.index(y)) {
            (Some(i), Some(j)) => Some(i * self.y.n + j),
            _ => None,
        }
    }
    /// Cell of `(x, y)` with the upper edges included ([`Bins::index_closed`]).
    #[inline]
    pub fn index_closed(&self, x: f64, y: f64) -> Option<usize> {
        match (self.x.index_closed(x), self.y.index_closed(y)) {
            (Some(i), Some(j)) => Some(i * self.y.n + j),
            _ => None,
        }
    }
    /// Density per cell, `count / (total · wx · wy)`.
    pub fn density(&self, counts: &[u64], total: u64) -> Vec<f64> {
        let norm = total as f64 * self.x.width() * self.y.width();
        counts.iter().map(|&c| c as f64 / norm).collect()
    }
    /// Counts summed over y (the x marginal) and over x (the y marginal).
    pub fn marginals(&self, counts: &[u64]) -> (Vec<u64>, Vec<u64>) {
        let ny = self.y.n;
        let mx = (0..self.x.n)
            .map(|i| counts[i * ny..(i + 1) * ny].iter().sum())
            .collect();
        let mut my = vec![0u64; ny];
        for (k, &c) in counts.iter().enumerate() {
            my[k % ny] += c;
        }
        (mx, my)
    }
}

/// The stored forms: bins `{low, high, n}` and cells `{x, y}`, read back through
/// [`Bins::new`] and [`Bins2d::new`].
#[cfg(feature = "serde")]
mod stored {
    use super::{Bins, Bins2d};

    #[derive(serde::Deserialize)]
    pub(super) struct RawBins {
        low: f64,
        high: f64,
        n: usize,
    }

    #[derive(serde::Deserialize)]
    pub(super) struct RawBins2d {
        x: RawBins,
        y: RawBins,
    }

    crate::serde_io::constructed_deserialize!(Bins, RawBins, "bins", |r| Bins::new(
        r.low, r.high, r.n
    ));
    crate::serde_io::constructed_deserialize!(Bins2d, RawBins2d, "bins", |r| Bins2d::new(
        (r.x.low, r.x.high, r.x.n),
        (r.y.low, r.y.high, r.y.n)
    ));
}
