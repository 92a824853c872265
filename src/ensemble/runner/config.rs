//! The configuration of a run: paths, grid, step, seed, what to keep; its stored form.

use crate::check;
use crate::error::{ConfigError, Error, Result};
use crate::integrate::merge_distance;
use crate::integrate::TimeGrid;
use crate::limits::DEFAULT_MAX_STEPS;
use crate::system::State;

use super::super::stats::{Histogram2dSpec, HistogramSpec, QuantileSpec};

/// What to do with a path whose state becomes NaN or infinite.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig, NonFinitePolicy};
/// use geardyn::integrate::sde::EulerMaruyama;
/// use geardyn::{presets, Error, RunError};
///
/// // a step far above REF-1's stability limit (h ω ≈ 6): every path overflows
/// let config = EnsembleConfig::new(8, 0.0, &[0.2], 2e-4)?;
/// let sys = presets::ref1()?;
/// let stop = Ensemble::new(&sys, EulerMaruyama, config.clone()).run();
/// assert!(matches!(stop, Err(Error::Run(RunError::NonFinitePath { index: 0, .. }))));
/// let exclude = config.non_finite(NonFinitePolicy::Exclude);
/// let stats = Ensemble::new(&sys, EulerMaruyama, exclude).run()?.into_stats();
/// assert_eq!((stats.paths(), stats.excluded()), (0, 8));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum NonFinitePolicy {
    /// Stop the run with [`RunError::NonFinitePath`](crate::RunError::NonFinitePath) naming the path and the time (the
    /// smallest failing path index, whatever the thread count): the end of the step where
    /// its state first went non-finite, or the output time where an observable did.
    #[default]
    Stop,
    /// Exclude the path from every statistic and count it ([`EnsembleStats::excluded`](crate::ensemble::EnsembleStats::excluded)).
    Exclude,
}

/// Which whole paths to keep (states at every output time), for phase portraits and
/// Poincaré sections. Statistics never need them.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig, SavePaths};
/// use geardyn::integrate::sde::Sra1;
///
/// let times = [1e-3, 2e-3, 3e-3];
/// let config = EnsembleConfig::new(16, 0.0, &times, 1e-5)?.save(SavePaths::Indices(vec![3, 7]));
/// let result = Ensemble::new(&geardyn::presets::ref1()?, Sra1, config).run()?;
/// let saved = result.saved();
/// assert_eq!(saved.iter().map(|p| p.index).collect::<Vec<_>>(), [3, 7]);
/// assert_eq!(saved[0].states.len(), times.len()); // δ, δ̇ at each output time
/// assert_eq!(result.stats().paths(), 16); // statistics over every path all the same
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SavePaths {
    /// None (the default: memory independent of the number of paths).
    #[default]
    None,
    /// Every path.
    All,
    /// The first `k` paths of the run's range.
    First(usize),
    /// The paths with these indices.
    Indices(Vec<u64>),
}

/// One saved path: its index and its states at the output times.
///
/// With the `serde` feature it serialises as `{"index": i, "states": [[...], ...]}`; a
/// document read back holds finite states of `N` components.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SavedPath<const N: usize> {
    /// Path index.
    pub index: u64,
    /// State at each output time.
    #[cfg_attr(
        feature = "serde",
        serde(serialize_with = "crate::serde_io::serialize_states")
    )]
    pub states: Vec<State<N>>,
}

#[cfg(feature = "serde")]
impl<'de, const N: usize> serde::Deserialize<'de> for SavedPath<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        struct Raw {
            index: u64,
            states: Vec<Vec<f64>>,
        }
        let raw = Raw::deserialize(d)?;
        let read = || -> Result<Self> {
            let states = crate::serde_io::states("states", raw.states)?;
            crate::check::states("states", &states)?;
            Ok(Self {
                index: raw.index,
                states,
            })
        };
        read().map_err(|e| crate::serde_io::refused("saved path", e))
    }
}

/// The configuration of an ensemble run: paths, time grid, step, seed and what to keep.
///
/// With the `serde` feature a configuration serialises field by field and is read back
/// through its builder ([`EnsembleConfig::new`], [`EnsembleConfig::shard`], …), so a
/// document holds only what the builder accepts (and saved path indices sorted, each
/// once, as [`EnsembleConfig::save`] keeps them).
///
/// ```
/// use geardyn::ensemble::{EnsembleConfig, NonFinitePolicy};
///
/// let times: Vec<f64> = (1..=10).map(|i| i as f64 * 1e-2).collect();
/// let config = EnsembleConfig::new(10_000, 0.0, &times, 1e-6)?
///     .seed(42)
///     .non_finite(NonFinitePolicy::Exclude)
///     .histogram(0, -1e-4, 3e-4, 50)? // δ, range fixed before the run
///     .quantiles(0, 0.005)?; // δ's quantiles and density, no range needed
/// assert_eq!((config.paths(), config.master_seed()), (10_000, 42));
/// // one shard of a run split across processes: paths 2500..5000 of the same ensemble
/// let shard = config.clone().shard(2500, 5000)?;
/// assert_eq!((shard.paths(), shard.range()), (2500, (2500, 5000)));
/// assert!(config.clone().shard(5000, 2500).is_err()); // an empty range
/// assert!(EnsembleConfig::new(10, 0.0, &times, 0.02).is_err()); // step above the spacing
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EnsembleConfig {
    pub(super) start: u64,
    pub(super) end: u64,
    pub(super) t0: f64,
    pub(super) grid: Vec<f64>,
    pub(super) step: f64,
    pub(super) seed: u64,
    pub(super) batch: usize,
    pub(super) threads: Option<usize>,
    pub(super) policy: NonFinitePolicy,
    pub(super) save: SavePaths,
    pub(super) histograms: Vec<HistogramSpec>,
    pub(super) histograms_2d: Vec<Histogram2dSpec>,
    pub(super) quantiles: Vec<QuantileSpec>,
    pub(super) max_steps: usize,
    pub(super) tag: String,
}

impl EnsembleConfig {
    /// `paths >= 1` paths from `t0` (finite), statistics at the output times `grid`
    /// (non-empty, finite, strictly increasing, `grid[0] >= t0`), nominal step
    /// `0 < step <=` the smallest spacing of `t0, grid[0], grid[1], …` (zero spacing between
    /// `t0` and `grid[0]` excepted). Seed 0, batches of 256 paths, all cores, a budget of
    /// [`DEFAULT_MAX_STEPS`] steps per path, no tag.
    pub fn new(paths: u64, t0: f64, grid: &[f64], step: f64) -> Result<Self> {
        if paths == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "paths",
                value: 0,
                min: 1,
            }));
        }
        check::finite("t0", t0)?;
        // every time finite before the order is checked (a NaN is reported as such)
        for &g in grid {
            check::finite("grid", g)?;
        }
        TimeGrid::check(grid)?;
        if grid[0] < t0 {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: grid[0],
                start: t0,
                end: grid[grid.len() - 1],
            }));
        }
        check::positive("step", step)?;
        let mut spacing = f64::INFINITY;
        if grid[0] > t0 {
            spacing = grid[0] - t0;
        }
        for w in grid.windows(2) {
            spacing = spacing.min(w[1] - w[0]);
        }
        // a spacing equal to the step up to the rounding of the grid's times (a grid built
        // as `i · step`) is one step, snapped onto the output time as the stepper does
        let last = grid[grid.len() - 1];
        if step > spacing + merge_distance(step, last, last) {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step,
                horizon: spacing,
                what: "the smallest spacing of t0 and the output times",
            }));
        }
        Ok(Self {
            start: 0,
            end: paths,
            t0,
            grid: grid.to_vec(),
            step,
            seed: 0,
            batch: 256,
            threads: None,
            policy: NonFinitePolicy::Stop,
            save: SavePaths::None,
            histograms: Vec::new(),
            histograms_2d: Vec::new(),
            quantiles: Vec::new(),
            max_steps: DEFAULT_MAX_STEPS,
            tag: String::new(),
        })
    }
    /// The step budget of each path (`>= 1`; default [`DEFAULT_MAX_STEPS`]): a run whose
    /// span `grid[last] − t0` needs more nominal steps is refused before anything runs,
    /// and one whose steps (shortened to land on discontinuities and output times) exceed
    /// it stops with [`RunError::TooManySteps`](crate::RunError::TooManySteps). It never changes the numbers.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }
    /// A text that describes what the statistics depend on and the library cannot see —
    /// a family's parameter laws, an initial sampler, the code of added observables, the
    /// version of the caller's model. It goes into the shards' [`Fingerprint`](crate::ensemble::Fingerprint), so shards
    /// with different tags do not merge.
    pub fn tag(self, tag: impl Into<String>) -> Self {
        Self {
            tag: tag.into(),
            ..self
        }
    }
    /// The step budget of each path.
    pub fn step_budget(&self) -> usize {
        self.max_steps
    }
    /// The tag.
    pub fn description(&self) -> &str {
        &self.tag
    }
    /// The master seed.
    pub fn seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }
    /// Run only the paths `start..end` of the master seed (a shard); `start < end`.
    pub fn shard(self, start: u64, end: u64) -> Result<Self> {
        if start >= end {
            return Err(Error::Config(ConfigError::EmptyInterval {
                start: start as f64,
                end: end as f64,
            }));
        }
        Ok(Self { start, end, ..self })
    }
    /// Paths per lockstep batch (`>= 1`, default 256); it changes speed, never the
    /// numbers. On several threads the last batches of a run are smaller (down to 32
    /// paths), so that the threads finish together.
    pub fn batch_size(self, batch: usize) -> Result<Self> {
        if batch == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "batch_size",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self { batch, ..self })
    }
    /// Worker threads (`>= 1`; default: rayon's global pool, one per core). Without the
    /// `rayon` feature the run is single-threaded whatever this says. It changes speed,
    /// never the numbers.
    pub fn threads(self, threads: usize) -> Result<Self> {
        if threads == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "threads",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self {
            threads: Some(threads),
            ..self
        })
    }
    /// What to do with non-finite paths.
    pub fn non_finite(self, policy: NonFinitePolicy) -> Self {
        Self { policy, ..self }
    }
    /// Which whole paths to keep (at most
    /// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) states in all, checked by
    /// [`Ensemble::run`](crate::ensemble::Ensemble::run)). Indices are kept sorted, each once.
    pub fn save(self, save: SavePaths) -> Self {
        let save = match save {
            SavePaths::Indices(mut v) => {
                v.sort_unstable();
                v.dedup();
                SavePaths::Indices(v)
            }
            other => other,
        };
        Self { save, ..self }
    }
    /// Request a fixed-bin histogram of observable `observable` on `[low, high)` with
    /// `bins` bins at every output time.
    ///
    /// # Errors
    ///
    /// Those of [`Histogram::new`](crate::ensemble::Histogram::new) (checked before anything is
    /// allocated). The observable index is checked by [`Ensemble::run`](crate::ensemble::Ensemble::run), and the total
    /// counts over the output times against
    /// [`MAX_HISTOGRAM_COUNTS`](crate::limits::MAX_HISTOGRAM_COUNTS).
    pub fn histogram(
        mut self,
        observable: usize,
        low: f64,
        high: f64,
        bins: usize,
    ) -> Result<Self> {
        crate::ensemble::check_bins(low, high, bins)?;
        self.histograms.push(HistogramSpec {
            observable,
            low,
            high,
            bins,
        });
        Ok(self)
    }
    /// Request a 2-D histogram of observables `x.0` and `y.0`, each `(index, low, high, bins)`.
    ///
    /// # Errors
    ///
    /// Those of [`Histogram2d::new`](crate::ensemble::Histogram2d::new) (checked before anything is
    /// allocated), as for [`EnsembleConfig::histogram`].
    pub fn histogram_2d(
        mut self,
        x: (usize, f64, f64, usize),
        y: (usize, f64, f64, usize),
    ) -> Result<Self> {
        crate::ensemble::check_bins(x.1, x.2, x.3)?;
        crate::ensemble::check_bins(y.1, y.2, y.3)?;
        check::product("x bins × y bins", &[x.3, y.3], crate::limits::MAX_BINS)?;
        let spec = |s: (usize, f64, f64, usize)| HistogramSpec {
            observable: s.0,
            low: s.1,
            high: s.2,
            bins: s.3,
        };
        self.histograms_2d.push(Histogram2dSpec {
            x: spec(x),
            y: spec(y),
        });
        Ok(self)
    }
    /// Request a quantile sketch of observable `observable` with relative accuracy `alpha`
    /// at every output time ([`QuantileSketch`](crate::ensemble::QuantileSketch): quantiles and a
    /// density without choosing a range; [`EnsembleStats::summary_at`](crate::ensemble::EnsembleStats::summary_at)).
    ///
    /// # Errors
    ///
    /// Those of [`QuantileSketch::new`](crate::ensemble::QuantileSketch::new). The observable index
    /// is checked by [`Ensemble::run`](crate::ensemble::Ensemble::run), and the sketches' buckets at their cap
    /// ([`MAX_SKETCH_BUCKETS`](crate::limits::MAX_SKETCH_BUCKETS) per sign) with the
    /// histograms' counts against
    /// [`MAX_HISTOGRAM_COUNTS`](crate::limits::MAX_HISTOGRAM_COUNTS).
    pub fn quantiles(mut self, observable: usize, alpha: f64) -> Result<Self> {
        crate::ensemble::sketch::check_alpha(alpha)?;
        self.quantiles.push(QuantileSpec { observable, alpha });
        Ok(self)
    }
    /// Number of paths in this run.
    pub fn paths(&self) -> u64 {
        self.end - self.start
    }
    /// The path range.
    pub fn range(&self) -> (u64, u64) {
        (self.start, self.end)
    }
    /// The output grid.
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }
    /// The nominal step.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// The start time.
    pub fn t0(&self) -> f64 {
        self.t0
    }
    /// The master seed.
    pub fn master_seed(&self) -> u64 {
        self.seed
    }
    /// The policy for non-finite paths.
    pub fn policy(&self) -> NonFinitePolicy {
        self.policy
    }
}

/// The stored form of an [`EnsembleConfig`], read back through its builder.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct RawEnsembleConfig {
    start: u64,
    end: u64,
    t0: f64,
    grid: Vec<f64>,
    step: f64,
    seed: u64,
    batch: usize,
    threads: Option<usize>,
    policy: NonFinitePolicy,
    save: SavePaths,
    histograms: Vec<HistogramSpec>,
    histograms_2d: Vec<Histogram2dSpec>,
    max_steps: usize,
    tag: String,
}

#[cfg(feature = "serde")]
impl RawEnsembleConfig {
    /// The configuration the builder makes of the stored fields.
    fn build(self) -> Result<EnsembleConfig> {
        if let SavePaths::Indices(v) = &self.save {
            if let Some(i) = (1..v.len()).find(|&i| v[i] <= v[i - 1]) {
                return Err(Error::Config(crate::ConfigError::NotIncreasing {
                    name: "saved path indices",
                    index: i,
                    value: v[i] as f64,
                }));
            }
        }
        let mut c = EnsembleConfig::new(self.end, self.t0, &self.grid, self.step)?
            .shard(self.start, self.end)?
            .seed(self.seed)
            .batch_size(self.batch)?
            .non_finite(self.policy)
            .save(self.save)
            .max_steps(self.max_steps)?
            .tag(self.tag);
        if let Some(n) = self.threads {
            c = c.threads(n)?;
        }
        for h in self.histograms {
            c = c.histogram(h.observable, h.low, h.high, h.bins)?;
        }
        for h in self.histograms_2d {
            let axis = |s: HistogramSpec| (s.observable, s.low, s.high, s.bins);
            c = c.histogram_2d(axis(h.x), axis(h.y))?;
        }
        Ok(c)
    }
}

#[cfg(feature = "serde")]
crate::serde_io::constructed_deserialize!(
    EnsembleConfig,
    RawEnsembleConfig,
    "ensemble configuration",
    RawEnsembleConfig::build
);
