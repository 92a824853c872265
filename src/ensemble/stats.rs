//! Streaming, mergeable statistics on an output grid.

use crate::error::{check, Error, Result};

use super::exact::{fast_two_sum, two_sum, ExactSum};

/// Exact moments of one observable at one output time: count, `Σx`, `Σx²`, min, max.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Moments {
    count: u64,
    sum: ExactSum,
    sum_sq: ExactSum,
    min: f64,
    max: f64,
}

impl Default for Moments {
    fn default() -> Self {
        Self {
            count: 0,
            sum: ExactSum::default(),
            sum_sq: ExactSum::default(),
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Moments {
    /// Add one finite sample.
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        self.sum.add(x);
        // x² exactly, as a double-double: keeps the variance exact even when |mean| ≫ std
        let (p, e) = two_prod(x, x);
        self.sum_sq.add(p);
        self.sum_sq.add(e);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }
    /// Merge another accumulator (exact: the result does not depend on the grouping).
    pub fn merge(&mut self, other: &Moments) {
        self.count += other.count;
        self.sum.merge(&other.sum);
        self.sum_sq.merge(&other.sum_sq);
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }
    /// Number of samples.
    pub fn count(&self) -> u64 {
        self.count
    }
    /// Sample mean (NaN without samples).
    pub fn mean(&self) -> f64 {
        let (h, l) = self.sum.to_double_double();
        dd_div(h, l, self.count as f64).0
    }
    /// Unbiased sample variance `(Σx² − (Σx)²/n) / (n − 1)`, evaluated in double-double
    /// from the exact sums (NaN with fewer than two samples).
    pub fn variance(&self) -> f64 {
        if self.count < 2 {
            return f64::NAN;
        }
        let n = self.count as f64;
        let (s1h, s1l) = self.sum.to_double_double();
        let (s2h, s2l) = self.sum_sq.to_double_double();
        let (sqh, sql) = dd_mul(s1h, s1l, s1h, s1l);
        let (qh, ql) = dd_div(sqh, sql, n);
        let (dh, dl) = dd_add(s2h, s2l, -qh, -ql);
        (dd_div(dh, dl, n - 1.0).0).max(0.0)
    }
    /// Sample standard deviation.
    pub fn std(&self) -> f64 {
        self.variance().sqrt()
    }
    /// Standard error of the mean, `s / √n`.
    pub fn standard_error(&self) -> f64 {
        (self.variance() / self.count as f64).sqrt()
    }
    /// Smallest sample (+∞ without samples).
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Largest sample (−∞ without samples).
    pub fn max(&self) -> f64 {
        self.max
    }
    pub(crate) fn sum(&self) -> &ExactSum {
        &self.sum
    }
}

/// A fixed-bin histogram on `[low, high)` with `bins` bins, plus under- and overflow
/// counts.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Histogram {
    low: f64,
    high: f64,
    counts: Vec<u64>,
    underflow: u64,
    overflow: u64,
}

impl Histogram {
    /// An empty histogram; `low < high` finite, `bins >= 1`.
    pub fn new(low: f64, high: f64, bins: usize) -> Result<Self> {
        check::interval(low, high)?;
        if bins == 0 {
            return Err(Error::TooFew {
                name: "bins",
                value: 0,
                min: 1,
            });
        }
        Ok(Self {
            low,
            high,
            counts: vec![0; bins],
            underflow: 0,
            overflow: 0,
        })
    }
    /// Bin index of `x`, or `None` outside `[low, high)`.
    #[inline]
    pub fn bin(&self, x: f64) -> Option<usize> {
        let u = (x - self.low) / (self.high - self.low) * self.counts.len() as f64;
        if u >= 0.0 && u < self.counts.len() as f64 {
            Some(u as usize)
        } else {
            None
        }
    }
    /// Count one sample.
    #[inline]
    pub fn push(&mut self, x: f64) {
        match self.bin(x) {
            Some(i) => self.counts[i] += 1,
            None if x < self.low => self.underflow += 1,
            None => self.overflow += 1,
        }
    }
    /// Merge a histogram with the same bins.
    pub fn merge(&mut self, other: &Histogram) -> Result<()> {
        if other.counts.len() != self.counts.len()
            || other.low.to_bits() != self.low.to_bits()
            || other.high.to_bits() != self.high.to_bits()
        {
            return Err(Error::InvalidComposition {
                reason: "histograms with different bins cannot be merged",
            });
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.underflow += other.underflow;
        self.overflow += other.overflow;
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
    /// Total samples, inside or outside the range.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.underflow + self.overflow
    }
    /// `[low, high)`.
    pub fn range(&self) -> (f64, f64) {
        (self.low, self.high)
    }
    /// Bin width.
    pub fn width(&self) -> f64 {
        (self.high - self.low) / self.counts.len() as f64
    }
    /// Bin centres.
    pub fn centers(&self) -> Vec<f64> {
        let w = self.width();
        (0..self.counts.len())
            .map(|i| self.low + (i as f64 + 0.5) * w)
            .collect()
    }
    /// The density estimate per bin: `count / (total · width)` (integrates to the fraction
    /// of samples inside the range).
    pub fn density(&self) -> Vec<f64> {
        let norm = self.total() as f64 * self.width();
        self.counts.iter().map(|&c| c as f64 / norm).collect()
    }
}

/// A fixed-bin 2-D histogram over `[x_low, x_high) × [y_low, y_high)`, with a count of the
/// samples outside.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Histogram2d {
    x: Histogram,
    y: Histogram,
    counts: Vec<u64>,
    outside: u64,
}

impl Histogram2d {
    /// An empty 2-D histogram.
    pub fn new(x: (f64, f64, usize), y: (f64, f64, usize)) -> Result<Self> {
        let hx = Histogram::new(x.0, x.1, x.2)?;
        let hy = Histogram::new(y.0, y.1, y.2)?;
        let n = x.2.checked_mul(y.2).ok_or(Error::OutOfRange {
            name: "bins",
            value: f64::INFINITY,
            range: "x bins × y bins < usize::MAX",
        })?;
        Ok(Self {
            x: hx,
            y: hy,
            counts: vec![0; n],
            outside: 0,
        })
    }
    /// Count one sample.
    #[inline]
    pub fn push(&mut self, x: f64, y: f64) {
        match (self.x.bin(x), self.y.bin(y)) {
            (Some(i), Some(j)) => self.counts[i * self.y.counts.len() + j] += 1,
            _ => self.outside += 1,
        }
    }
    /// Merge a histogram with the same bins.
    pub fn merge(&mut self, other: &Histogram2d) -> Result<()> {
        if self.x.range() != other.x.range()
            || self.y.range() != other.y.range()
            || self.counts.len() != other.counts.len()
        {
            return Err(Error::InvalidComposition {
                reason: "2-D histograms with different bins cannot be merged",
            });
        }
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
    /// Number of bins `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.x.counts.len(), self.y.counts.len())
    }
    /// The x and y bin centres.
    pub fn centers(&self) -> (Vec<f64>, Vec<f64>) {
        (self.x.centers(), self.y.centers())
    }
    /// Density per cell: `count / (total · cell area)`.
    pub fn density(&self) -> Vec<f64> {
        let total = self.counts.iter().sum::<u64>() + self.outside;
        let norm = total as f64 * self.x.width() * self.y.width();
        self.counts.iter().map(|&c| c as f64 / norm).collect()
    }
}

// Double-double helpers (Dekker / Knuth), enough for the variance.
/// `a · b = p + e` exactly (Dekker's product with Veltkamp splitting: no FMA needed, exact
/// for `|a|, |b| < 2^996` and products that neither overflow nor underflow).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    #[inline]
    fn split(x: f64) -> (f64, f64) {
        let c = 134_217_729.0 * x; // 2^27 + 1
        let hi = c - (c - x);
        (hi, x - hi)
    }
    let p = a * b;
    if !p.is_finite() || p == 0.0 {
        return (p, 0.0);
    }
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, e)
}

fn dd_add(ah: f64, al: f64, bh: f64, bl: f64) -> (f64, f64) {
    let (s, e) = two_sum(ah, bh);
    let e = e + al + bl;
    fast_two_sum(s, e)
}

fn dd_mul(ah: f64, al: f64, bh: f64, bl: f64) -> (f64, f64) {
    let (p, e) = two_prod(ah, bh);
    let e = e + ah * bl + al * bh;
    fast_two_sum(p, e)
}

fn dd_div(ah: f64, al: f64, b: f64) -> (f64, f64) {
    let q1 = ah / b;
    let (p, e) = two_prod(q1, b);
    let r = ((ah - p) - e + al) / b;
    fast_two_sum(q1, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_match_two_pass_values() {
        let xs: Vec<f64> = (0..1000).map(|i| 1.0e6 + (i as f64 * 0.37).sin()).collect();
        let mut m = Moments::default();
        xs.iter().for_each(|&x| m.push(x));
        let mean = xs.iter().sum::<f64>() / 1000.0;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 999.0;
        assert!((m.mean() - mean).abs() < 1e-9);
        assert!(
            (m.variance() - var).abs() < 1e-12 * var.max(1.0),
            "{} {}",
            m.variance(),
            var
        );
    }

    #[test]
    fn histogram_counts_and_density() {
        let mut h = Histogram::new(0.0, 1.0, 4).unwrap();
        for x in [0.1, 0.3, 0.3, 0.9, -1.0, 1.0, 2.0] {
            h.push(x);
        }
        assert_eq!(h.counts(), &[1, 2, 0, 1]);
        assert_eq!((h.underflow(), h.overflow(), h.total()), (1, 2, 7));
        assert!(Histogram::new(1.0, 1.0, 3).is_err());
        assert!(Histogram::new(0.0, 1.0, 0).is_err());
    }
}

/// A 1-D histogram request: observable index, range and number of bins.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct HistogramSpec {
    pub observable: usize,
    pub low: f64,
    pub high: f64,
    pub bins: usize,
}

/// A 2-D histogram request.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Histogram2dSpec {
    pub x: HistogramSpec,
    pub y: HistogramSpec,
}

/// The statistics of an ensemble on its output grid: for every output time and observable
/// the exact moments (count, mean, variance, min, max), the covariance of every pair of
/// observables, and the requested fixed-bin histograms. Memory is
/// `O(grid × observables²)`, independent of the number of paths.
///
/// Two shards of the same run (same seed, grid, observables and histograms, disjoint path
/// ranges) merge exactly: the merged statistics are bit-identical to one run over the
/// union.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EnsembleStats {
    grid: Vec<f64>,
    names: Vec<String>,
    seed: u64,
    ranges: Vec<(u64, u64)>,
    excluded: u64,
    moments: Vec<Moments>,
    cross: Vec<ExactSum>,
    histogram_specs: Vec<HistogramSpec>,
    histograms: Vec<Histogram>,
    histogram_2d_specs: Vec<Histogram2dSpec>,
    histograms_2d: Vec<Histogram2d>,
}

impl EnsembleStats {
    pub(crate) fn new(
        grid: &[f64],
        names: Vec<String>,
        seed: u64,
        histogram_specs: &[HistogramSpec],
        histogram_2d_specs: &[Histogram2dSpec],
    ) -> Result<Self> {
        let nt = grid.len();
        let no = names.len();
        let mut histograms = Vec::with_capacity(nt * histogram_specs.len());
        for s in histogram_specs {
            let h = Histogram::new(s.low, s.high, s.bins)?;
            histograms.extend(core::iter::repeat_n(h, nt));
        }
        let mut histograms_2d = Vec::with_capacity(nt * histogram_2d_specs.len());
        for s in histogram_2d_specs {
            let h = Histogram2d::new((s.x.low, s.x.high, s.x.bins), (s.y.low, s.y.high, s.y.bins))?;
            histograms_2d.extend(core::iter::repeat_n(h, nt));
        }
        Ok(Self {
            grid: grid.to_vec(),
            seed,
            ranges: Vec::new(),
            excluded: 0,
            moments: vec![Moments::default(); nt * no],
            cross: vec![ExactSum::default(); nt * no * no.saturating_sub(1) / 2],
            histogram_specs: histogram_specs.to_vec(),
            histograms,
            histogram_2d_specs: histogram_2d_specs.to_vec(),
            histograms_2d,
            names,
        })
    }

    #[inline]
    fn pair_index(&self, i: usize, j: usize) -> usize {
        // pairs (i, j), i < j, in row order
        let n = self.names.len();
        i * (2 * n - i - 1) / 2 + (j - i - 1)
    }

    /// Add one path's record: `record[t * n_obs + k]` = observable `k` at `grid[t]`.
    pub(crate) fn push_path(&mut self, record: &[f64]) {
        let no = self.names.len();
        let npairs = no * no.saturating_sub(1) / 2;
        for (t, row) in record.chunks_exact(no).enumerate() {
            for (k, &x) in row.iter().enumerate() {
                self.moments[t * no + k].push(x);
            }
            let base = t * npairs;
            let mut p = 0;
            for i in 0..no {
                for j in i + 1..no {
                    let (hi, lo) = two_prod(row[i], row[j]);
                    self.cross[base + p].add(hi);
                    self.cross[base + p].add(lo);
                    p += 1;
                }
            }
        }
        let nt = self.grid.len();
        for (h, spec) in self.histogram_specs.iter().enumerate() {
            for t in 0..nt {
                self.histograms[h * nt + t].push(record[t * no + spec.observable]);
            }
        }
        for (h, spec) in self.histogram_2d_specs.iter().enumerate() {
            for t in 0..nt {
                self.histograms_2d[h * nt + t].push(
                    record[t * no + spec.x.observable],
                    record[t * no + spec.y.observable],
                );
            }
        }
    }

    pub(crate) fn add_range(&mut self, start: u64, end: u64) {
        if start < end {
            self.ranges.push((start, end));
            normalize_ranges(&mut self.ranges);
        }
    }

    pub(crate) fn add_excluded(&mut self, n: u64) {
        self.excluded += n;
    }

    /// Merge the statistics of another shard of the same run.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidComposition`] if the two differ in seed, grid, observables or
    /// histograms, or if their path ranges overlap.
    pub fn merge(&mut self, other: &EnsembleStats) -> Result<()> {
        let same_grid = self.grid.len() == other.grid.len()
            && self
                .grid
                .iter()
                .zip(&other.grid)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if self.seed != other.seed
            || !same_grid
            || self.names != other.names
            || self.histogram_specs != other.histogram_specs
            || self.histogram_2d_specs != other.histogram_2d_specs
        {
            return Err(Error::InvalidComposition {
                reason: "only shards of the same run (seed, grid, observables, histograms) merge",
            });
        }
        for &(a, b) in &other.ranges {
            if self.ranges.iter().any(|&(c, d)| a < d && c < b) {
                return Err(Error::InvalidComposition {
                    reason: "the shards' path ranges overlap",
                });
            }
        }
        for (a, b) in self.moments.iter_mut().zip(&other.moments) {
            a.merge(b);
        }
        for (a, b) in self.cross.iter_mut().zip(&other.cross) {
            a.merge(b);
        }
        for (a, b) in self.histograms.iter_mut().zip(&other.histograms) {
            a.merge(b)?;
        }
        for (a, b) in self.histograms_2d.iter_mut().zip(&other.histograms_2d) {
            a.merge(b)?;
        }
        self.ranges.extend_from_slice(&other.ranges);
        normalize_ranges(&mut self.ranges);
        self.excluded += other.excluded;
        Ok(())
    }

    /// The output grid.
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }
    /// The observable names, in index order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Index of the observable called `name`.
    pub fn observable(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// The master seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// The path index ranges covered, sorted and coalesced.
    pub fn ranges(&self) -> &[(u64, u64)] {
        &self.ranges
    }
    /// Number of paths summarised (excluded paths not counted).
    pub fn paths(&self) -> u64 {
        self.moments.first().map_or(0, Moments::count)
    }
    /// Number of paths excluded because they became non-finite.
    pub fn excluded(&self) -> u64 {
        self.excluded
    }
    /// Moments of observable `k` at `grid[t]`.
    ///
    /// # Panics
    ///
    /// If `k` or `t` is out of range (indices come from the caller's own configuration).
    pub fn moments(&self, k: usize, t: usize) -> &Moments {
        &self.moments[t * self.names.len() + k]
    }
    /// Mean of observable `k` over time.
    pub fn mean_series(&self, k: usize) -> Vec<f64> {
        (0..self.grid.len())
            .map(|t| self.moments(k, t).mean())
            .collect()
    }
    /// Standard deviation of observable `k` over time.
    pub fn std_series(&self, k: usize) -> Vec<f64> {
        (0..self.grid.len())
            .map(|t| self.moments(k, t).std())
            .collect()
    }
    /// Unbiased sample covariance of observables `i` and `j` at `grid[t]`.
    pub fn covariance(&self, i: usize, j: usize, t: usize) -> f64 {
        if i == j {
            return self.moments(i, t).variance();
        }
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        let n = self.paths();
        if n < 2 {
            return f64::NAN;
        }
        let npairs = self.names.len() * (self.names.len() - 1) / 2;
        let sxy = self.cross[t * npairs + self.pair_index(a, b)].to_double_double();
        let sx = self.moments(a, t).sum().to_double_double();
        let sy = self.moments(b, t).sum().to_double_double();
        let nf = n as f64;
        let prod = dd_mul(sx.0, sx.1, sy.0, sy.1);
        let q = dd_div(prod.0, prod.1, nf);
        let d = dd_add(sxy.0, sxy.1, -q.0, -q.1);
        dd_div(d.0, d.1, nf - 1.0).0
    }
    /// Correlation coefficient of observables `i` and `j` at `grid[t]`.
    pub fn correlation(&self, i: usize, j: usize, t: usize) -> f64 {
        self.covariance(i, j, t) / (self.moments(i, t).std() * self.moments(j, t).std())
    }
    /// The `h`-th requested 1-D histogram at `grid[t]`.
    pub fn histogram(&self, h: usize, t: usize) -> &Histogram {
        &self.histograms[h * self.grid.len() + t]
    }
    /// The `h`-th requested 2-D histogram at `grid[t]`.
    pub fn histogram_2d(&self, h: usize, t: usize) -> &Histogram2d {
        &self.histograms_2d[h * self.grid.len() + t]
    }
}

fn normalize_ranges(r: &mut Vec<(u64, u64)>) {
    r.sort_unstable();
    let mut out: Vec<(u64, u64)> = Vec::with_capacity(r.len());
    for &(a, b) in r.iter() {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    *r = out;
}
