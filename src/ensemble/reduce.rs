//! Reductions of an ensemble's paths (what a run keeps of each finished path) and the
//! observer of its progress.

use crate::error::{ConfigError, MergeError};
use crate::error::{Error, Result};

use super::EnsembleStats;

/// One finished path's outputs, handed to a [`Reduction`]: its index and its observables
/// (the system's, then the added ones) at every output time.
#[derive(Debug, Clone, Copy)]
pub struct PathOutputs<'a> {
    pub(crate) index: u64,
    pub(crate) times: &'a [f64],
    pub(crate) observables: usize,
    /// `values[g * observables + k]`: observable `k` at `times[g]`.
    pub(crate) values: &'a [f64],
}

impl<'a> PathOutputs<'a> {
    /// The path's index.
    pub fn index(&self) -> u64 {
        self.index
    }
    /// The output times.
    pub fn times(&self) -> &'a [f64] {
        self.times
    }
    /// Observables per output time.
    pub fn observables(&self) -> usize {
        self.observables
    }
    /// The observables at output time `g` (`None` beyond the last).
    pub fn at(&self, g: usize) -> Option<&'a [f64]> {
        self.values
            .get(g * self.observables..(g + 1) * self.observables)
    }
    /// Observable `k` at every output time, in time order.
    pub fn series(&self, k: usize) -> impl Iterator<Item = f64> + 'a {
        let n = self.observables;
        self.values
            .chunks_exact(n.max(1))
            .filter_map(move |row| row.get(k).copied())
    }
}

/// What a run keeps of its paths: a mergeable accumulator that sees every finished path
/// once ([`Reduction::push_path`]) and merges exactly with another over a disjoint set of
/// paths ([`Reduction::merge`]), so that its result does not depend on the threads, the
/// batch size or a split into shards — provided both are exact (integer counts, or
/// [`super::ExactSum`]s; a plain floating-point sum would depend on the order).
///
/// [`EnsembleStats`] is the default reduction ([`super::Ensemble::run`]); [`Exceedance`]
/// counts level crossings and first-passage times; [`super::Ensemble::run_with`] runs any
/// in its place (pair them for several), and then computes nothing else. Paths excluded
/// as non-finite ([`super::NonFinitePolicy::Exclude`]) are not pushed.
///
/// ```
/// use geardyn::ensemble::{PathOutputs, Reduction};
///
/// /// How many paths end with observable 0 positive.
/// #[derive(Debug, Clone, Default)]
/// struct PositiveAtEnd(u64);
///
/// impl Reduction for PositiveAtEnd {
///     fn push_path(&mut self, path: &PathOutputs<'_>) {
///         let last = path.times().len() - 1;
///         self.0 += u64::from(path.at(last).is_some_and(|row| row[0] > 0.0));
///     }
///     fn merge(&mut self, other: &Self) -> geardyn::Result<()> {
///         self.0 += other.0;
///         Ok(())
///     }
/// }
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = geardyn::ensemble::EnsembleConfig::new(16, 0.0, &[0.002], 1e-5)?;
/// let (_, positive) = geardyn::ensemble::Ensemble::new(&ref1, geardyn::integrate::sde::Sra1, config)
///     .run_with(PositiveAtEnd::default())?;
/// assert!(positive.0 <= 16);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub trait Reduction: Clone + Send + Sync {
    /// Check, before anything runs, that the reduction fits a run with `outputs` output
    /// times and `observables` observables (the default accepts any).
    ///
    /// # Errors
    ///
    /// Whatever the reduction refuses (e.g. [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for an observable
    /// it reads that does not exist).
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        let _ = (outputs, observables);
        Ok(())
    }
    /// Add one finished path.
    fn push_path(&mut self, path: &PathOutputs<'_>);
    /// Merge the reduction of another, disjoint set of paths of the same run.
    ///
    /// # Errors
    ///
    /// [`MergeError::ShardMismatch`](crate::MergeError::ShardMismatch) if the two are not reductions of the same kind (their
    /// parameters differ); nothing is merged on an error.
    fn merge(&mut self, other: &Self) -> Result<()>;
}

impl Reduction for EnsembleStats {
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        if self.grid().len() != outputs || self.names().len() != observables {
            return Err(Error::Merge(MergeError::ShardMismatch { what: "grid" }));
        }
        Ok(())
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        EnsembleStats::push_path(self, path.values);
    }
    /// The sums of `other` added (same run, checked by its fingerprint); the path ranges
    /// are not touched (use [`EnsembleStats::merge`] for shards).
    fn merge(&mut self, other: &Self) -> Result<()> {
        if let Some(what) = self.mismatch(other) {
            return Err(Error::Merge(MergeError::ShardMismatch { what }));
        }
        self.absorb(other)
    }
}

/// Two reductions of one run, each seeing every path: `(a, b)` reduces as `a` and `b`
/// would in two runs of the same configuration (nest pairs for more, `(a, (b, c))`).
/// A merge changes neither on an error.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig, Exceedance};
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(8, 0.0, &[0.001, 0.002], 1e-5)?;
/// let ensemble = Ensemble::new(&ref1, geardyn::integrate::sde::Sra1, config);
/// let high = Exceedance::new(0, 1.2e-4, 2)?;
/// let low = Exceedance::new(0, 0.8e-4, 2)?;
/// let (_, (a, b)) = ensemble.run_with((high.clone(), low.clone()))?;
/// assert_eq!(a, ensemble.run_with(high)?.1);
/// assert_eq!(b, ensemble.run_with(low)?.1);
/// # Ok::<(), geardyn::Error>(())
/// ```
impl<A: Reduction, B: Reduction> Reduction for (A, B) {
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        self.0.check(outputs, observables)?;
        self.1.check(outputs, observables)
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        self.0.push_path(path);
        self.1.push_path(path);
    }
    fn merge(&mut self, other: &Self) -> Result<()> {
        let mut a = self.0.clone();
        a.merge(&other.0)?;
        self.1.merge(&other.1)?;
        self.0 = a;
        Ok(())
    }
}

/// The reduction that keeps nothing (the checks of a run of [`EnsembleStats`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Nothing;

impl Reduction for Nothing {
    fn push_path(&mut self, _path: &PathOutputs<'_>) {}
    fn merge(&mut self, _other: &Self) -> Result<()> {
        Ok(())
    }
}

/// Exceedances of a level by one observable, on the output grid: at each output time the
/// number of paths above the level, and the distribution of the first output time at
/// which a path is above it (its first-passage time, resolved to the grid), with the
/// paths that never are. Integer counts: exact, so bit-identical for any threads, batches
/// and shards.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig, Exceedance};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::presets;
///
/// let ref1 = presets::ref1()?;
/// let grid = [0.002, 0.004, 0.006];
/// let config = EnsembleConfig::new(32, 0.0, &grid, 1e-5)?.seed(3);
/// // δ (observable 0) beyond the half-gap 5e-5: teeth in contact
/// let (_, contact) = Ensemble::new(&ref1, Sra1, config)
///     .run_with(Exceedance::new(0, 5e-5, grid.len())?)?;
/// assert_eq!(contact.paths(), 32);
/// assert_eq!(contact.first_passage().iter().sum::<u64>() + contact.never(), 32);
/// assert!(contact.above()[2] <= 32);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Exceedance {
    observable: usize,
    level: f64,
    above: Vec<u64>,
    first: Vec<u64>,
    never: u64,
    paths: u64,
}

impl Exceedance {
    /// Exceedances of `level` (finite) by observable `observable` on a grid of `outputs`
    /// (`>= 1`) times: a path is above when its value is strictly greater.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`level`), [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`outputs`), [`ConfigError::TooLarge`](crate::ConfigError::TooLarge)
    /// beyond [`crate::limits::MAX_SAMPLES`] outputs.
    pub fn new(observable: usize, level: f64, outputs: usize) -> Result<Self> {
        crate::check::finite("level", level)?;
        if outputs == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "outputs",
                value: 0,
                min: 1,
            }));
        }
        crate::check::size("outputs", outputs, crate::limits::MAX_SAMPLES)?;
        Ok(Self {
            observable,
            level,
            above: vec![0; outputs],
            first: vec![0; outputs],
            never: 0,
            paths: 0,
        })
    }
    /// The observable's index.
    pub fn observable(&self) -> usize {
        self.observable
    }
    /// The level.
    pub fn level(&self) -> f64 {
        self.level
    }
    /// Paths above the level at each output time.
    pub fn above(&self) -> &[u64] {
        &self.above
    }
    /// Paths whose first output time above the level is each output time.
    pub fn first_passage(&self) -> &[u64] {
        &self.first
    }
    /// Paths never above the level at an output time.
    pub fn never(&self) -> u64 {
        self.never
    }
    /// Paths seen.
    pub fn paths(&self) -> u64 {
        self.paths
    }
    /// The fraction of the paths above the level at output time `g` (NaN without paths
    /// or beyond the grid).
    pub fn fraction_above(&self, g: usize) -> f64 {
        match self.above.get(g) {
            Some(&k) if self.paths > 0 => k as f64 / self.paths as f64,
            _ => f64::NAN,
        }
    }
}

impl Reduction for Exceedance {
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        if self.observable >= observables {
            return Err(Error::Config(ConfigError::IndexOutOfRange {
                name: "exceedance observable",
                index: self.observable,
                len: observables,
            }));
        }
        if self.above.len() != outputs {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "exceedance outputs",
                got: self.above.len(),
                expected: outputs,
            }));
        }
        Ok(())
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        let mut first = None;
        for (g, v) in path
            .series(self.observable)
            .enumerate()
            .take(self.above.len())
        {
            if v > self.level {
                self.above[g] += 1;
                first.get_or_insert(g);
            }
        }
        match first {
            Some(g) => self.first[g] += 1,
            None => self.never += 1,
        }
        self.paths += 1;
    }
    fn merge(&mut self, other: &Self) -> Result<()> {
        if self.observable != other.observable
            || self.level.to_bits() != other.level.to_bits()
            || self.above.len() != other.above.len()
        {
            return Err(Error::Merge(MergeError::ShardMismatch {
                what: "exceedance",
            }));
        }
        let sum = |a: u64, b: u64| {
            a.checked_add(b)
                .ok_or(Error::Merge(MergeError::CountOverflow {
                    a,
                    b,
                    limit: u64::MAX,
                }))
        };
        let above: Vec<u64> = self
            .above
            .iter()
            .zip(&other.above)
            .map(|(a, b)| sum(*a, *b))
            .collect::<Result<_>>()?;
        let first: Vec<u64> = self
            .first
            .iter()
            .zip(&other.first)
            .map(|(a, b)| sum(*a, *b))
            .collect::<Result<_>>()?;
        let never = sum(self.never, other.never)?;
        let paths = sum(self.paths, other.paths)?;
        *self = Self {
            above,
            first,
            never,
            paths,
            ..self.clone()
        };
        Ok(())
    }
}

/// How often the observer of a run is called: after every `n`-th finished batch
/// (`n >= 1`; 0 is read as 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Every(pub u64);

/// The progress of a run, as its observer sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Paths finished.
    pub done: u64,
    /// Paths of the run.
    pub total: u64,
}

/// What the observer of a run asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Control {
    /// Go on.
    #[default]
    Continue,
    /// Stop: no new batch starts, and the run returns [`RunError::Cancelled`](crate::RunError::Cancelled).
    Cancel,
}
