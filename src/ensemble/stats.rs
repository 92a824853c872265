//! Streaming, mergeable statistics on an output grid.

use crate::error::{ConfigError, MergeError};
use crate::error::{Error, Result};
use crate::limits::{MAX_HISTOGRAM_COUNTS, MAX_STATISTICS};

use super::binned::{BinnedPdf, PdfRange};
use super::exact::{dd_add, dd_div, dd_mul, two_prod, ExactSum};
use super::moments::{add_counts, Moments};
use super::sketch::QuantileSketch;
use super::summary::Summary;

mod histogram;
#[cfg(test)]
mod tests;
#[cfg(feature = "serde")]
mod validate;

pub(crate) use histogram::check_pairs;
pub use histogram::{Histogram, Histogram2d};

/// A 1-D histogram request: observable index, range and number of bins.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct HistogramSpec {
    pub observable: usize,
    pub low: f64,
    pub high: f64,
    pub bins: usize,
}

impl HistogramSpec {
    fn same(&self, other: &Self) -> bool {
        self.observable == other.observable
            && self.low.to_bits() == other.low.to_bits()
            && self.high.to_bits() == other.high.to_bits()
            && self.bins == other.bins
    }
}

/// A 2-D histogram request.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Histogram2dSpec {
    pub x: HistogramSpec,
    pub y: HistogramSpec,
}

/// A quantile-sketch request: observable index and relative accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct QuantileSpec {
    pub observable: usize,
    pub alpha: f64,
}

impl QuantileSpec {
    fn same(&self, other: &Self) -> bool {
        self.observable == other.observable && self.alpha.to_bits() == other.alpha.to_bits()
    }
}

/// What determines the numbers of an ensemble run besides what [`EnsembleStats`] keeps
/// beside it (seed, output grid, observable names, histogram and quantile requests) and the
/// path range:
/// the start time, the nominal step, the scheme, the system, the initial state and a
/// caller-given tag. Shards merge only when all of these agree bit for bit
/// ([`EnsembleStats::merge`]).
///
/// The system is described by a 64-bit FNV-1a hash of its `Debug` text — its type and
/// every parameter of the crate's systems, to the last bit of each `f64` — which does not
/// depend on the build; a family of systems with random parameters only as `family`. What
/// the library cannot see — a family's parameter laws, the code of an initial sampler or
/// of an added observable — belongs in the tag
/// ([`EnsembleConfig::tag`](super::EnsembleConfig::tag)).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fingerprint {
    pub(super) t0: f64,
    pub(super) step: f64,
    pub(super) scheme: String,
    pub(super) system: String,
    pub(super) initial: String,
    pub(super) tag: String,
}

impl Fingerprint {
    /// The start time.
    pub fn t0(&self) -> f64 {
        self.t0
    }
    /// The nominal step.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// The scheme, as its `Debug` text (e.g. `Sra1`).
    pub fn scheme(&self) -> &str {
        &self.scheme
    }
    /// The system: the hash of its `Debug` text, in hexadecimal (or `family`).
    pub fn system(&self) -> &str {
        &self.system
    }
    /// The initial state: `zero`, `state` and the bits of each component, or `sampler`.
    pub fn initial(&self) -> &str {
        &self.initial
    }
    /// The caller-given tag (empty by default).
    pub fn tag(&self) -> &str {
        &self.tag
    }
    /// The first field in which two fingerprints differ.
    fn difference(&self, other: &Self) -> Option<&'static str> {
        if self.t0.to_bits() != other.t0.to_bits() {
            Some("t0")
        } else if self.step.to_bits() != other.step.to_bits() {
            Some("step")
        } else if self.scheme != other.scheme {
            Some("scheme")
        } else if self.system != other.system {
            Some("system")
        } else if self.initial != other.initial {
            Some("initial state")
        } else if self.tag != other.tag {
            Some("tag")
        } else {
            None
        }
    }
}

/// The statistics of an ensemble on its output grid: for every output time and observable
/// the exact moments (count, mean, variance, skewness, kurtosis, min, max), the covariance
/// of every pair of observables, the requested fixed-bin histograms and the requested
/// quantile sketches ([`QuantileSketch`], [`EnsembleStats::summary_at`]). Memory is
/// `O(grid × observables²)`, independent of the number of paths.
///
/// Two shards of the same run (the same seed, grid, observables, histograms, quantile
/// sketches and [`Fingerprint`], disjoint path ranges) merge exactly: the merged statistics are
/// bit-identical to one run over the union.
///
/// With the `serde` feature the statistics serialise, and every state the library writes
/// reads back equal (a shard whose paths were all excluded included: its empty moments'
/// `±∞` bounds are written as the strings `"inf"`, `"-inf"`). A document read back is
/// validated — lengths, ranges, counts, digits, bins — and refused with the reason if it
/// could not have been written by the library.
///
/// # Example
///
/// REF-1 in two shards of 32 paths: the merged statistics are those of one run of 64, read
/// by observable name and output time.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::presets;
///
/// let ref1 = presets::ref1()?;
/// let times = [0.5e-3, 1.0e-3];
/// let config = EnsembleConfig::new(64, 0.0, &times, 1e-5)?
///     .seed(7)
///     .histogram(0, -2e-4, 4e-4, 30)?;
/// let run = |c: EnsembleConfig| Ensemble::new(&ref1, Sra1, c).run().map(|r| r.into_stats());
/// let whole = run(config.clone())?;
/// let mut merged = run(config.clone().shard(0, 32)?)?;
/// merged.merge(&run(config.shard(32, 64)?)?)?;
/// assert_eq!(merged, whole);
///
/// let delta = whole.moments_at("delta", 1.0e-3)?;
/// assert_eq!(delta.count(), 64);
/// assert!(delta.mean() > 0.0 && delta.standard_error() < delta.std());
/// assert_eq!(whole.time_index(0.1e-3 * 5.0)?, 0); // up to rounding
/// assert!(whole.time_index(0.7e-3).is_err()); // not an output time
/// let h = whole.histogram(0, 1);
/// assert_eq!(h.total(), 64);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct EnsembleStats {
    grid: Vec<f64>,
    names: Vec<String>,
    seed: u64,
    fingerprint: Fingerprint,
    ranges: Vec<(u64, u64)>,
    excluded: u64,
    moments: Vec<Moments>,
    cross: Vec<ExactSum>,
    histogram_specs: Vec<HistogramSpec>,
    histograms: Vec<Histogram>,
    histogram_2d_specs: Vec<Histogram2dSpec>,
    histograms_2d: Vec<Histogram2d>,
    quantile_specs: Vec<QuantileSpec>,
    sketches: Vec<QuantileSketch>,
}

/// The number of unordered pairs of `n` observables.
#[inline]
fn pairs(n: usize) -> usize {
    n * n.saturating_sub(1) / 2
}

/// The accumulator sizes of a run — exact sums and histogram counts — checked against the
/// limits before anything is allocated.
pub(crate) fn check_sizes(
    nt: usize,
    no: usize,
    specs: &[HistogramSpec],
    specs_2d: &[Histogram2dSpec],
    quantile_specs: &[QuantileSpec],
) -> Result<()> {
    let at_most = |name: &'static str, value: u128, limit: usize| {
        if value > limit as u128 {
            return Err(Error::Config(ConfigError::TooLarge {
                name,
                value,
                limit: limit as u128,
            }));
        }
        Ok(())
    };
    // output times × (4 sums per moment + one per pair)
    let per_time = (4 * no as u128).saturating_add(pairs(no) as u128);
    let sums = (nt as u128).saturating_mul(per_time);
    at_most(
        "output times × (4 × observables + observable pairs)",
        sums,
        MAX_STATISTICS,
    )?;
    let bins = specs
        .iter()
        .map(|s| s.bins as u128)
        .chain(specs_2d.iter().map(|s| s.x.bins as u128 * s.y.bins as u128))
        .fold(0u128, u128::saturating_add);
    let counts = (nt as u128).saturating_mul(bins);
    at_most(
        "output times × histogram bins",
        counts,
        MAX_HISTOGRAM_COUNTS,
    )?;
    // every sketch at its cap: 2 stores of MAX_SKETCH_BUCKETS
    let cap = 2 * crate::limits::MAX_SKETCH_BUCKETS as u128;
    let buckets = (nt as u128)
        .saturating_mul(quantile_specs.len() as u128)
        .saturating_mul(cap);
    at_most(
        "output times × (histogram bins + 2 × sketch buckets per quantile sketch)",
        counts.saturating_add(buckets),
        MAX_HISTOGRAM_COUNTS,
    )?;
    Ok(())
}

impl EnsembleStats {
    pub(crate) fn new(
        grid: &[f64],
        names: Vec<String>,
        seed: u64,
        fingerprint: Fingerprint,
        histogram_specs: &[HistogramSpec],
        histogram_2d_specs: &[Histogram2dSpec],
        quantile_specs: &[QuantileSpec],
    ) -> Result<Self> {
        let nt = grid.len();
        let no = names.len();
        check_sizes(nt, no, histogram_specs, histogram_2d_specs, quantile_specs)?;
        let mut sketches = Vec::with_capacity(nt * quantile_specs.len());
        for s in quantile_specs {
            sketches.extend(core::iter::repeat_n(QuantileSketch::new(s.alpha)?, nt));
        }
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
            fingerprint,
            ranges: Vec::new(),
            excluded: 0,
            moments: vec![Moments::default(); nt * no],
            cross: vec![ExactSum::default(); nt * pairs(no)],
            histogram_specs: histogram_specs.to_vec(),
            histograms,
            histogram_2d_specs: histogram_2d_specs.to_vec(),
            histograms_2d,
            quantile_specs: quantile_specs.to_vec(),
            sketches,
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
        let npairs = pairs(no);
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
        for (q, spec) in self.quantile_specs.iter().enumerate() {
            for t in 0..nt {
                self.sketches[q * nt + t].push(record[t * no + spec.observable]);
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

    /// The first thing in which `other` is not a shard of the same run.
    pub(crate) fn mismatch(&self, other: &EnsembleStats) -> Option<&'static str> {
        let same_grid = self.grid.len() == other.grid.len()
            && self
                .grid
                .iter()
                .zip(&other.grid)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        let same_1d = self.histogram_specs.len() == other.histogram_specs.len()
            && self
                .histogram_specs
                .iter()
                .zip(&other.histogram_specs)
                .all(|(a, b)| a.same(b));
        let same_2d = self.histogram_2d_specs.len() == other.histogram_2d_specs.len()
            && self
                .histogram_2d_specs
                .iter()
                .zip(&other.histogram_2d_specs)
                .all(|(a, b)| a.x.same(&b.x) && a.y.same(&b.y));
        let same_quantiles = self.quantile_specs.len() == other.quantile_specs.len()
            && self
                .quantile_specs
                .iter()
                .zip(&other.quantile_specs)
                .all(|(a, b)| a.same(b));
        if self.seed != other.seed {
            Some("seed")
        } else if !same_grid {
            Some("output grid")
        } else if self.names != other.names {
            Some("observables")
        } else if !(same_1d && same_2d) {
            Some("histograms")
        } else if !same_quantiles {
            Some("quantile sketches")
        } else {
            self.fingerprint.difference(&other.fingerprint)
        }
    }

    /// Add the sums of another accumulator of the same run (sizes already agree), with
    /// every count checked before anything changes.
    pub(crate) fn absorb(&mut self, other: &EnsembleStats) -> Result<()> {
        if self.moments.len() != other.moments.len()
            || self.cross.len() != other.cross.len()
            || self.histograms.len() != other.histograms.len()
            || self.histograms_2d.len() != other.histograms_2d.len()
            || self.sketches.len() != other.sketches.len()
        {
            let sizes = [
                ("moments", self.moments.len(), other.moments.len()),
                ("cross sums", self.cross.len(), other.cross.len()),
                ("histograms", self.histograms.len(), other.histograms.len()),
                (
                    "2-D histograms",
                    self.histograms_2d.len(),
                    other.histograms_2d.len(),
                ),
                (
                    "quantile sketches",
                    self.sketches.len(),
                    other.sketches.len(),
                ),
            ];
            let (what, expected, got) = sizes.into_iter().find(|s| s.1 != s.2).unwrap_or(sizes[0]);
            return Err(MergeError::SizeMismatch {
                what,
                expected,
                got,
            }
            .into());
        }
        // every moment counts the same paths, every histogram too: one check covers all
        let excluded = add_counts(self.excluded, other.excluded)?;
        add_counts(self.paths(), other.paths())?;
        add_counts(
            add_counts(self.paths(), self.excluded)?,
            add_counts(other.paths(), other.excluded)?,
        )?;
        for (a, b) in self.moments.iter_mut().zip(&other.moments) {
            a.merge(b)?;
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
        for (a, b) in self.sketches.iter_mut().zip(&other.sketches) {
            a.merge(b)?;
        }
        self.excluded = excluded;
        Ok(())
    }

    /// Merge the statistics of another shard of the same run.
    ///
    /// # Errors
    ///
    /// Nothing is merged on an error:
    /// [`MergeError::ShardMismatch`](crate::MergeError::ShardMismatch) if the two differ in seed, output grid, observables,
    /// histograms, quantile sketches or anything of their [`Fingerprint`] (start time, step, scheme, system,
    /// initial state, tag); [`MergeError::NoPathRange`] if either has no path range,
    /// [`MergeError::RangesOverlap`] if their path ranges overlap (a shard merged twice, or
    /// with itself), [`MergeError::CountOverflow`] if a merged count would exceed `2^63`.
    pub fn merge(&mut self, other: &EnsembleStats) -> Result<()> {
        if let Some(what) = self.mismatch(other) {
            return Err(Error::Merge(MergeError::ShardMismatch { what }));
        }
        if self.ranges.is_empty() || other.ranges.is_empty() {
            return Err(MergeError::NoPathRange.into());
        }
        for &(a, b) in &other.ranges {
            if let Some(&first) = self.ranges.iter().find(|&&(c, d)| a < d && c < b) {
                return Err(MergeError::RangesOverlap {
                    first,
                    second: (a, b),
                }
                .into());
            }
        }
        self.absorb(other)?;
        self.ranges.extend_from_slice(&other.ranges);
        normalize_ranges(&mut self.ranges);
        Ok(())
    }

    /// What the shard's numbers depend on besides its seed, grid, observables, histograms
    /// and path range.
    pub fn fingerprint(&self) -> &Fingerprint {
        &self.fingerprint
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
    /// The index of the output time `t`: the grid time equal to `t` up to rounding
    /// (`|t − grid[i]| <= 4 ε max(|t|, |grid[i]|)`, so `0.1 * 3.0` finds the output time
    /// `0.3`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotAnOutputTime`](crate::ConfigError::NotAnOutputTime) (with the
    /// nearest output time) for any other `t`, NaN included.
    pub fn time_index(&self, t: f64) -> Result<usize> {
        crate::integrate::grid::output_index(&self.grid, t)
    }
    /// Moments of the observable called `name` at the output time `t` (by name and time;
    /// [`EnsembleStats::moments`] takes indices).
    ///
    /// # Errors
    ///
    /// [`ConfigError::UnknownName`](crate::ConfigError::UnknownName) for a name that is not
    /// an observable of the run, those of [`EnsembleStats::time_index`].
    pub fn moments_at(&self, name: &str, t: f64) -> Result<&Moments> {
        let k = self.observable_index(name)?;
        Ok(self.moments(k, self.time_index(t)?))
    }
    /// The index of the observable `name`, or [`ConfigError::UnknownName`].
    fn observable_index(&self, name: &str) -> Result<usize> {
        self.observable(name).ok_or_else(|| {
            ConfigError::UnknownName {
                what: "observable",
                name: name.to_string(),
            }
            .into()
        })
    }
    /// The `q`-th requested quantile sketch at `grid[t]`.
    ///
    /// # Panics
    ///
    /// If `q` or `t` is out of range, as [`EnsembleStats::moments`].
    pub fn sketch(&self, q: usize, t: usize) -> &QuantileSketch {
        &self.sketches[q * self.grid.len() + t]
    }
    /// The quantile sketch of the observable `name` at the output time `t` (the first
    /// requested for it, if there are several).
    ///
    /// # Errors
    ///
    /// [`ConfigError::UnknownName`](crate::ConfigError::UnknownName) for a name that is not
    /// an observable of the run, [`ConfigError::NotRequested`](crate::ConfigError::NotRequested)
    /// if no sketch of it was requested
    /// ([`EnsembleConfig::quantiles`](super::EnsembleConfig::quantiles)), those of
    /// [`EnsembleStats::time_index`].
    pub fn sketch_at(&self, name: &str, t: f64) -> Result<&QuantileSketch> {
        let k = self.observable_index(name)?;
        let q = self
            .quantile_specs
            .iter()
            .position(|s| s.observable == k)
            .ok_or_else(|| ConfigError::NotRequested {
                what: "quantile sketch",
                name: name.to_string(),
            })?;
        Ok(self.sketch(q, self.time_index(t)?))
    }
    /// The [`Summary`] of the observable `name` at the output time `t`: its moments and
    /// the quantiles [`Summary::LEVELS`] and the density of its quantile sketch.
    ///
    /// # Errors
    ///
    /// Those of [`EnsembleStats::sketch_at`].
    pub fn summary_at(&self, name: &str, t: f64) -> Result<Summary> {
        self.summary_with(name, t, &Summary::LEVELS)
    }
    /// As [`EnsembleStats::summary_at`], with the quantiles `levels` (strictly increasing,
    /// in `[0, 1]`).
    ///
    /// # Errors
    ///
    /// Those of [`EnsembleStats::sketch_at`] and [`Summary::new`].
    pub fn summary_with(&self, name: &str, t: f64, levels: &[f64]) -> Result<Summary> {
        let sketch = self.sketch_at(name, t)?;
        let moments = self.moments_at(name, t)?;
        Summary::new(
            name,
            self.grid[self.time_index(t)?],
            moments,
            sketch,
            levels,
        )
    }
    /// The density of the observable `name` at the output time `t` on `bins` uniform bins
    /// over a range the library chooses by `range` — no range fixed before the run and no
    /// saved paths: the quantile sketch's counts spread over the bins
    /// ([`QuantileSketch::binned_pdf`], [`BinnedPdf`] for the error bound per bin).
    ///
    /// ```
    /// use geardyn::ensemble::{Ensemble, EnsembleConfig, PdfRange};
    /// use geardyn::integrate::sde::Sra1;
    /// use geardyn::presets;
    ///
    /// // REF-1's δ at 2 ms: no histogram range chosen before the run, no paths saved
    /// let config = EnsembleConfig::new(500, 0.0, &[1e-3, 2e-3], 1e-6)?
    ///     .seed(7)
    ///     .quantiles(0, 0.002)?;
    /// let stats = Ensemble::new(&presets::ref1()?, Sra1, config).run()?.into_stats();
    /// let pdf = stats.pdf_at("delta", 2e-3, 30, PdfRange::Central(0.99))?;
    /// assert!(pdf.outside() <= 0.01);
    /// assert!((pdf.integral() + pdf.outside() - 1.0).abs() < 1e-12);
    /// let all = stats.pdf_at("delta", 2e-3, 30, PdfRange::Support)?;
    /// assert_eq!(all.outside(), 0.0);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// Those of [`EnsembleStats::sketch_at`] and [`QuantileSketch::binned_pdf`].
    pub fn pdf_at(&self, name: &str, t: f64, bins: usize, range: PdfRange) -> Result<BinnedPdf> {
        self.sketch_at(name, t)?.binned_pdf(bins, range)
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
    ///
    /// # Panics
    ///
    /// If an index is out of range, as [`EnsembleStats::moments`].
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
    ///
    /// # Panics
    ///
    /// If `h` or `t` is out of range, as [`EnsembleStats::moments`].
    pub fn histogram(&self, h: usize, t: usize) -> &Histogram {
        &self.histograms[h * self.grid.len() + t]
    }
    /// The `h`-th requested 2-D histogram at `grid[t]`.
    ///
    /// # Panics
    ///
    /// If `h` or `t` is out of range, as [`EnsembleStats::moments`].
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
