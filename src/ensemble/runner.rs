//! The ensemble runner.

use crate::error::{ConfigError, RunError};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{check, Error, Result};
use crate::integrate::sde::{
    snap_tol, step_lanes_per_path, FixedSteps, Increment, Lanes, SdeScheme,
};
use crate::integrate::TimeGrid;
use crate::limits::{DEFAULT_MAX_STEPS, MAX_SAMPLES};
use crate::system::{State, StochasticSystem, SystemFamily};

use super::path_rng;
use super::reduce::{Control, Every, Nothing, PathOutputs, Progress, Reduction};
use super::stats::{
    check_sizes, EnsembleStats, Fingerprint, Histogram2dSpec, HistogramSpec, QuantileSpec,
};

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
    /// Exclude the path from every statistic and count it ([`EnsembleStats::excluded`]).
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
            crate::integrate::check_states("states", &states)?;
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
    quantiles: Vec<QuantileSpec>,
    max_steps: usize,
    tag: String,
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
        if step > spacing + snap_tol(step, last, last) {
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
    /// version of the caller's model. It goes into the shards' [`Fingerprint`], so shards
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
    /// [`Ensemble::run`]). Indices are kept sorted, each once.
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
    /// Those of [`Histogram::new`](super::Histogram::new) (checked before anything is
    /// allocated). The observable index is checked by [`Ensemble::run`], and the total
    /// counts over the output times against
    /// [`MAX_HISTOGRAM_COUNTS`](crate::limits::MAX_HISTOGRAM_COUNTS).
    pub fn histogram(
        mut self,
        observable: usize,
        low: f64,
        high: f64,
        bins: usize,
    ) -> Result<Self> {
        super::check_bins(low, high, bins)?;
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
    /// Those of [`Histogram2d::new`](super::Histogram2d::new) (checked before anything is
    /// allocated), as for [`EnsembleConfig::histogram`].
    pub fn histogram_2d(
        mut self,
        x: (usize, f64, f64, usize),
        y: (usize, f64, f64, usize),
    ) -> Result<Self> {
        super::check_bins(x.1, x.2, x.3)?;
        super::check_bins(y.1, y.2, y.3)?;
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
    /// at every output time ([`QuantileSketch`](super::QuantileSketch): quantiles and a
    /// density without choosing a range; [`EnsembleStats::summary_at`]).
    ///
    /// # Errors
    ///
    /// Those of [`QuantileSketch::new`](super::QuantileSketch::new). The observable index
    /// is checked by [`Ensemble::run`], and the sketches' buckets at their cap
    /// ([`MAX_SKETCH_BUCKETS`](crate::limits::MAX_SKETCH_BUCKETS) per sign) with the
    /// histograms' counts against
    /// [`MAX_HISTOGRAM_COUNTS`](crate::limits::MAX_HISTOGRAM_COUNTS).
    pub fn quantiles(mut self, observable: usize, alpha: f64) -> Result<Self> {
        super::sketch::check_alpha(alpha)?;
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
                return Err(Error::Data(crate::error::DataError::IndicesNotIncreasing {
                    index: i,
                    value: v[i],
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

/// Observables at or beyond this magnitude (`2^512 ≈ 1.3e154`) are treated as non-finite:
/// their squares and products would overflow the exact sums.
const STATISTICS_BOUND: f64 = 1.340_780_792_994_259_7e154;

/// A 64-bit FNV-1a hash of `value`'s `Debug` text, streamed (no string is built).
fn debug_hash<T: core::fmt::Debug + ?Sized>(value: &T) -> u64 {
    struct Fnv(u64);
    impl core::fmt::Write for Fnv {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            for b in s.bytes() {
                self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
            Ok(())
        }
    }
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    // a `Debug` implementation that fails leaves a hash of what it wrote
    let _ = core::fmt::write(&mut h, format_args!("{value:?}"));
    h.0
}

/// Steps per block of pre-drawn normals.
const BLOCK: usize = 32;

/// The smallest batch the [`Dispenser`] hands out near the end of a run (unless the
/// configured batch is smaller).
const MIN_TAIL_BATCH: u64 = 32;

/// Hands out consecutive path ranges to the workers: whole batches while plenty of paths
/// remain, then ranges that shrink with what is left (about `1/(2 × workers)` of it, at
/// least [`MIN_TAIL_BATCH`] paths), so that the workers finish at nearly the same time
/// (guided self-scheduling). Which ranges a worker gets never changes the numbers.
struct Dispenser {
    next: AtomicU64,
    end: u64,
    batch: u64,
    workers: u64,
}

impl Dispenser {
    fn new(start: u64, end: u64, batch: u64, workers: u64) -> Self {
        Self {
            next: AtomicU64::new(start),
            end,
            batch: batch.max(1),
            workers: workers.max(1),
        }
    }

    /// The next range of paths, or `None` once every path is taken.
    fn claim(&self) -> Option<(u64, u64)> {
        let mut a = self.next.load(Ordering::Relaxed);
        loop {
            if a >= self.end {
                return None;
            }
            let left = self.end - a;
            let size = if self.workers == 1 {
                self.batch
            } else {
                left.div_ceil(2 * self.workers)
                    .clamp(MIN_TAIL_BATCH.min(self.batch), self.batch)
            }
            .min(left);
            match self
                .next
                .compare_exchange_weak(a, a + size, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return Some((a, a + size)),
                Err(now) => a = now,
            }
        }
    }

    /// Hand out nothing more (after an error).
    fn stop(&self) {
        self.next.store(self.end, Ordering::Relaxed);
    }
}

/// Fill the first `per_path` normals of each path's block from its own stream, in the
/// order of its draws: normal `j` of path `p` goes to row `j`, `normals[j * stride + p]`.
/// Kept out of line: inlined into the step loop's function it ran short of registers.
#[inline(never)]
fn draw_blocks(normals: &mut [f64], stride: usize, per_path: usize, rngs: &mut [ChaCha8Rng]) {
    let normals = &mut normals[..per_path * stride];
    for (p, rng) in rngs.iter_mut().enumerate() {
        for x in normals[p..].iter_mut().step_by(stride) {
            *x = StandardNormal.sample(rng);
        }
    }
}

/// One worker's buffers, reused from batch to batch.
struct Scratch<const N: usize, const M: usize> {
    /// The batch's streams and path indices, in the order its paths run (grouped by
    /// switching times in a family batch).
    rngs: Vec<ChaCha8Rng>,
    indices: Vec<u64>,
    lanes: Lanes<N, M>,
    failed: Vec<Option<f64>>,
    records: Vec<f64>,
    save: Vec<bool>,
    saved: Vec<Vec<State<N>>>,
}

impl<const N: usize, const M: usize> Default for Scratch<N, M> {
    fn default() -> Self {
        Self {
            rngs: Vec::new(),
            indices: Vec::new(),
            lanes: Lanes::default(),
            failed: Vec::new(),
            records: Vec::new(),
            save: Vec::new(),
            saved: Vec::new(),
        }
    }
}

/// The systems of a lockstep batch's paths.
trait BatchSystems<S> {
    /// The system of path `p` of the batch.
    fn get(&self, p: usize) -> &S;
    /// Advance every path of `lanes` from `t` to `t + h`.
    fn step<Sch: SdeScheme, const N: usize, const M: usize>(
        &self,
        scheme: &Sch,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>;
}

/// One system for every path: the scheme's lane kernels, which compute the time-only
/// coefficients once per batch step.
struct SharedSystem<'s, S>(&'s S);

impl<S> BatchSystems<S> for SharedSystem<'_, S> {
    #[inline]
    fn get(&self, _p: usize) -> &S {
        self.0
    }
    #[inline]
    fn step<Sch: SdeScheme, const N: usize, const M: usize>(
        &self,
        scheme: &Sch,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        scheme.step_lanes(self.0, t, h, lanes);
    }
}

/// One system per path (`self[p]` for path `p`): each path stepped alone with its own
/// system, exactly as in a batch of its own.
impl<S> BatchSystems<S> for [S] {
    #[inline]
    fn get(&self, p: usize) -> &S {
        &self[p]
    }
    #[inline]
    fn step<Sch: SdeScheme, const N: usize, const M: usize>(
        &self,
        scheme: &Sch,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        step_lanes_per_path(scheme, self, t, h, lanes);
    }
}

/// `v` reordered so that its `k`-th element is the `order[k]`-th of `v` (`order` is a
/// permutation).
fn permute<T>(v: Vec<T>, order: &[usize]) -> Vec<T> {
    let mut slots: Vec<Option<T>> = v.into_iter().map(Some).collect();
    order
        .iter()
        .map(|&p| {
            slots[p]
                .take()
                .expect("a permutation takes each element once")
        })
        .collect()
}

type Watcher<'a> = Box<dyn Fn(Progress) -> Control + Sync + 'a>;
type Observer<'a, const N: usize> = Box<dyn Fn(f64, &State<N>) -> f64 + Sync + 'a>;
type Sampler<'a, const N: usize> = Box<dyn Fn(&mut ChaCha8Rng) -> State<N> + Sync + 'a>;
type Builder<'a, S> = Box<dyn Fn(&mut ChaCha8Rng) -> Result<S> + Sync + 'a>;

/// Where the paths' system comes from.
enum Source<'a, S> {
    /// One system shared by every path (lockstep batches).
    Shared(&'a S),
    /// A system drawn per path from its own stream (random parameters).
    Family(Builder<'a, S>),
}

/// A Monte Carlo ensemble of a stochastic system under a scheme. Built with
/// [`Ensemble::new`], configured with the builder methods, run with [`Ensemble::run`].
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::system::State;
/// use rand_distr::{Distribution, Normal};
///
/// let sys = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(200, 0.0, &[5e-3, 1e-2], 1e-6)?.seed(3);
/// let start = Normal::new(0.0, 1e-5).unwrap();
/// let result = Ensemble::new(&sys, Sra1, config)
///     // each path's start drawn from its own stream (the same for any thread count)
///     .initial_sampler(move |rng| State::<2>::new(start.sample(rng), 0.0))
///     // an observable of the user's, summarised beside δ and δ̇
///     .observable("delta_um", |_, x| x[0] * 1e6)
///     .run()?;
/// let s = result.stats();
/// let (delta, um) = (s.moments_at("delta", 1e-2)?, s.moments_at("delta_um", 1e-2)?);
/// assert!((um.mean() - 1e6 * delta.mean()).abs() <= 1e-9 * um.mean().abs());
/// # Ok::<(), geardyn::Error>(())
/// ```
pub struct Ensemble<'a, S, Sch, const N: usize, const M: usize> {
    source: Source<'a, S>,
    /// The system's description in the shards' fingerprint.
    system: String,
    scheme: Sch,
    config: EnsembleConfig,
    initial: Option<State<N>>,
    sampler: Option<Sampler<'a, N>>,
    observers: Vec<(String, Observer<'a, N>)>,
    watcher: Option<(u64, Watcher<'a>)>,
}

impl<S, Sch: core::fmt::Debug, const N: usize, const M: usize> core::fmt::Debug
    for Ensemble<'_, S, Sch, N, M>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Ensemble")
            .field("scheme", &self.scheme)
            .field("config", &self.config)
            .field("initial", &self.initial)
            .field("observers", &self.observers.len())
            .finish_non_exhaustive()
    }
}

/// The result of a run: the statistics and any saved paths.
///
/// With the `serde` feature it serialises as `{"stats": …, "saved": [...]}`; a document
/// read back is validated: the statistics as [`EnsembleStats`] are, the saved paths by
/// increasing index, each a path of the statistics' ranges with one state per output time.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EnsembleResult<const N: usize> {
    stats: EnsembleStats,
    saved: Vec<SavedPath<N>>,
}

#[cfg(feature = "serde")]
impl<'de, const N: usize> serde::Deserialize<'de> for EnsembleResult<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(bound = "")]
        struct Raw<const N: usize> {
            stats: EnsembleStats,
            saved: Vec<SavedPath<N>>,
        }
        let raw = Raw::<N>::deserialize(d)?;
        let read = || -> Result<Self> {
            let nt = raw.stats.grid().len();
            for (k, p) in raw.saved.iter().enumerate() {
                if k > 0 && p.index <= raw.saved[k - 1].index {
                    return Err(crate::error::DataError::IndicesNotIncreasing {
                        index: k,
                        value: p.index,
                    }
                    .into());
                }
                if !raw
                    .stats
                    .ranges()
                    .iter()
                    .any(|&(a, b)| (a..b).contains(&p.index))
                {
                    return Err(ConfigError::IndexOutOfRange {
                        name: "saved path",
                        index: p.index as usize,
                        len: raw.stats.ranges().last().map_or(0, |r| r.1 as usize),
                    }
                    .into());
                }
                check::same_len("saved path states", p.states.len(), nt)?;
            }
            Ok(Self {
                stats: raw.stats,
                saved: raw.saved,
            })
        };
        read().map_err(|e| crate::serde_io::refused("ensemble result", e))
    }
}

impl<const N: usize> EnsembleResult<N> {
    /// The statistics.
    pub fn stats(&self) -> &EnsembleStats {
        &self.stats
    }
    /// Take the statistics (e.g. to merge shards).
    pub fn into_stats(self) -> EnsembleStats {
        self.stats
    }
    /// The saved paths, by increasing index.
    pub fn saved(&self) -> &[SavedPath<N>] {
        &self.saved
    }
}

struct Partial<const N: usize, R> {
    stats: EnsembleStats,
    reduction: R,
    saved: Vec<SavedPath<N>>,
    failure: Option<(u64, f64)>,
    /// The error of the first failed batch (by its first path), if any.
    error: Option<(u64, Error)>,
}

impl<'a, S, Sch, const N: usize, const M: usize> Ensemble<'a, S, Sch, N, M>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
{
    /// An ensemble of `system` integrated by `scheme`. Start state: zero unless
    /// [`Ensemble::initial_state`] or [`Ensemble::initial_sampler`] says otherwise.
    ///
    /// A hash of the system's `Debug` text (its type and every parameter) goes into the
    /// statistics' [`Fingerprint`], so that shards of different systems do not merge.
    pub fn new(system: &'a S, scheme: Sch, config: EnsembleConfig) -> Self {
        let description = format!("{:016x}", debug_hash(system));
        Self::with_source(Source::Shared(system), scheme, config, description)
    }

    /// An ensemble whose paths each draw their own system from `family` (parameters drawn
    /// once per path, the "statistical model"). Path `i`'s stream serves the family first,
    /// then the initial-state sampler, then the increments. Every member is checked by
    /// the scheme ([`SdeScheme::check`]); an error of the family or of the check stops the
    /// run with the error of the lowest failing path.
    ///
    /// Paths run in lockstep batches of up to [`EnsembleConfig::batch_size`] paths, one
    /// system per path: a batch draws its members in path order, then groups those whose
    /// discontinuity schedules on `[t0, t_end]` are identical — the answers of
    /// [`System::next_discontinuity`](crate::system::System::next_discontinuity) along the
    /// chain of discontinuities from `t0` and at the output times, compared bit for bit —
    /// since only such paths share their step times. Each group runs in lockstep (a
    /// member whose schedule matches no other's runs alone); each path is stepped with its
    /// own system by [`SdeScheme::step_batch`], so the numbers are those of one path per
    /// batch, for any batch size, thread count and shard split. A parameter that does not
    /// move the discontinuities (a damping, a noise intensity) keeps the whole batch in
    /// one group; a speed or mesh period drawn from a continuous law leaves every path
    /// alone.
    ///
    /// ```
    /// use geardyn::ensemble::{Ensemble, EnsembleConfig};
    /// use geardyn::integrate::sde::Sra1;
    /// use geardyn::excitation::{FourierSeries, Harmonic, RandomParameter, WhiteNoise};
    /// use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
    /// use geardyn::presets::*;
    /// use geardyn::system::{Family, LoadInput, WenYang};
    ///
    /// // REF-1 with a damping drawn per path within ±50 % of its own
    /// let damping = RandomParameter::uniform(0.5 * REF1_DAMPING, 1.5 * REF1_DAMPING)?;
    /// let family = Family::new(move |rng: &mut dyn rand::Rng| {
    ///     let k = SquareWave::new(REF1_K_DOUBLE, REF1_K_SINGLE, REF1_MESH_PERIOD, REF1_DOUBLE_FRACTION)?;
    ///     let load = FourierSeries::cosine(REF1_F0, &[Harmonic::new(REF1_F1, REF1_OMEGA, 0.0)?])?;
    ///     let c = ViscousDamping::new(damping.sample(rng))?;
    ///     Ok(WenYang::new(k, c, Backlash::new(REF1_BACKLASH)?, load)
    ///         .with_noise(WhiteNoise::from_intensity(REF1_INTENSITY)?))
    /// });
    /// let config = EnsembleConfig::new(64, 0.0, &[1e-2], 1e-6)?.seed(9);
    /// let stats = Ensemble::family(&family, Sra1, config.clone()).run()?.into_stats();
    /// let one = Ensemble::family(&family, Sra1, config.batch_size(1)?).run()?.into_stats();
    /// assert_eq!(stats, one); // lockstep batches change nothing
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn family<F>(family: &'a F, scheme: Sch, config: EnsembleConfig) -> Self
    where
        F: SystemFamily<System = S> + Sync,
    {
        let builder: Builder<'a, S> = Box::new(move |rng: &mut ChaCha8Rng| family.sample(rng));
        // a family's parameter laws are code, which the library cannot see: the tag says
        // what they are
        Self::with_source(
            Source::Family(builder),
            scheme,
            config,
            "family".to_string(),
        )
    }

    fn with_source(
        source: Source<'a, S>,
        scheme: Sch,
        config: EnsembleConfig,
        system: String,
    ) -> Self {
        Self {
            source,
            system,
            scheme,
            config,
            initial: None,
            sampler: None,
            observers: Vec::new(),
            watcher: None,
        }
    }
    /// Every path starts at `x0`.
    pub fn initial_state(mut self, x0: State<N>) -> Self {
        self.initial = Some(x0);
        self.sampler = None;
        self
    }
    /// Path `i` starts at `sampler(rng_i)`, drawn from its own stream before any increment.
    pub fn initial_sampler(
        mut self,
        sampler: impl Fn(&mut ChaCha8Rng) -> State<N> + Sync + 'a,
    ) -> Self {
        self.sampler = Some(Box::new(sampler));
        self.initial = None;
        self
    }
    /// Add a user observable, summarised like the system's own (which come first).
    pub fn observable(mut self, name: &str, f: impl Fn(f64, &State<N>) -> f64 + Sync + 'a) -> Self {
        self.observers.push((name.to_string(), Box::new(f)));
        self
    }
    /// Call `observer` with the run's [`Progress`] after every `every`-th finished batch
    /// (from the worker threads; batches finish in any order, so `done` is what has
    /// finished so far). When it returns [`Control::Cancel`], no new batch starts and
    /// [`Ensemble::run`] returns [`RunError::Cancelled`](crate::RunError::Cancelled) with the paths finished by then (the
    /// batches already running finish first). Observing never changes the numbers.
    ///
    /// ```
    /// use geardyn::ensemble::{Control, Ensemble, EnsembleConfig, Every};
    /// use geardyn::integrate::sde::Sra1;
    /// use geardyn::{presets, Error, RunError};
    ///
    /// let ref1 = presets::ref1()?;
    /// let config = EnsembleConfig::new(64, 0.0, &[0.001], 1e-5)?.batch_size(8)?.threads(1)?;
    /// let run = Ensemble::new(&ref1, Sra1, config)
    ///     .observer(Every(2), |p| if p.done >= 32 { Control::Cancel } else { Control::Continue })
    ///     .run();
    /// assert!(matches!(run, Err(Error::Run(RunError::Cancelled { paths_done: 32 }))));
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn observer(
        mut self,
        every: Every,
        observer: impl Fn(Progress) -> Control + Sync + 'a,
    ) -> Self {
        self.watcher = Some((every.0.max(1), Box::new(observer)));
        self
    }
    /// Call `progress(paths done, paths total)` after each batch (from worker threads):
    /// [`Ensemble::observer`] with [`Every`]`(1)` that never cancels.
    pub fn progress(self, progress: &'a (dyn Fn(u64, u64) + Sync)) -> Self {
        self.observer(Every(1), move |p| {
            progress(p.done, p.total);
            Control::Continue
        })
    }

    fn names(&self) -> Vec<String> {
        S::OBSERVABLES
            .iter()
            .map(|s| s.to_string())
            .chain(self.observers.iter().map(|(n, _)| n.clone()))
            .collect()
    }

    /// What the statistics' numbers depend on besides seed, grid, observables and
    /// histograms.
    fn fingerprint(&self) -> Fingerprint {
        let c = &self.config;
        let initial = match (&self.sampler, self.initial) {
            (Some(_), _) => "sampler".to_string(),
            (None, Some(x0)) => {
                let bits: Vec<String> =
                    x0.iter().map(|v| format!("{:016x}", v.to_bits())).collect();
                format!("state {}", bits.join(" "))
            }
            (None, None) => "zero".to_string(),
        };
        Fingerprint {
            t0: c.t0,
            step: c.step,
            scheme: format!("{:?}", self.scheme),
            system: self.system.clone(),
            initial,
            tag: c.tag.clone(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EnsembleConfig {
        &self.config
    }

    /// Run only the paths `start..end` from now on (a shard of the same ensemble; used by
    /// the distributed and checkpointed runs).
    #[cfg(feature = "serde")]
    pub(crate) fn set_range(&mut self, start: u64, end: u64) -> Result<()> {
        self.config = self.config.clone().shard(start, end)?;
        Ok(())
    }

    /// The statistics of no path of this run, after every check [`Ensemble::run`] makes
    /// before anything runs: what a shard of it must agree with.
    #[cfg(feature = "serde")]
    pub(crate) fn empty_stats(&self) -> Result<EnsembleStats> {
        let names = self.validate(&Nothing)?;
        let c = &self.config;
        EnsembleStats::new(
            &c.grid,
            names,
            c.seed,
            self.fingerprint(),
            &c.histograms,
            &c.histograms_2d,
            &c.quantiles,
        )
    }

    /// Run the ensemble.
    ///
    /// # Errors
    ///
    /// Before anything runs: [`ConfigError::SchemeNotApplicable`](crate::ConfigError::SchemeNotApplicable) if the scheme does not apply
    /// to the system's noise, [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for a histogram of a
    /// non-existent observable, [`RunError::TooManySteps`](crate::RunError::TooManySteps) if the span needs more nominal
    /// steps than the budget ([`EnsembleConfig::max_steps`]), [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) if the
    /// statistics or the saved states would exceed the limits of [`crate::limits`].
    /// While running: [`RunError::TooManySteps`](crate::RunError::TooManySteps) when the budget is spent,
    /// [`RunError::NonFinitePath`](crate::RunError::NonFinitePath) under [`NonFinitePolicy::Stop`].
    pub fn run(&self) -> Result<EnsembleResult<N>> {
        self.run_with(Nothing).map(|(result, _)| result)
    }

    /// Run the ensemble and also reduce its paths with `reduction` (an empty accumulator:
    /// each worker starts from a copy of it, and the copies are merged at the end). The
    /// statistics are those of [`Ensemble::run`]; the reduction sees every path that
    /// enters them, once.
    ///
    /// # Errors
    ///
    /// Those of [`Ensemble::run`], and those of [`Reduction::check`] (before anything
    /// runs) and [`Reduction::merge`].
    pub fn run_with<R: Reduction>(&self, reduction: R) -> Result<(EnsembleResult<N>, R)> {
        let names = self.validate(&reduction)?;
        let c = &self.config;
        let nt = c.grid.len();
        let fingerprint = self.fingerprint();
        // The batch's records (`paths × output times × observables`) stay within the
        // sample limit; the batch size never changes the numbers.
        let per_path = (nt * names.len()).max(1);
        let batch = c.batch.min((MAX_SAMPLES / per_path).max(1)) as u64;
        let done = AtomicU64::new(0);
        let batches = AtomicU64::new(0);
        let cancelled = AtomicBool::new(false);
        let empty = || -> Result<Partial<N, R>> {
            Ok(Partial {
                reduction: reduction.clone(),
                stats: EnsembleStats::new(
                    &c.grid,
                    names.clone(),
                    c.seed,
                    fingerprint.clone(),
                    &c.histograms,
                    &c.histograms_2d,
                    &c.quantiles,
                )?,
                saved: Vec::new(),
                failure: None,
                error: None,
            })
        };
        // One worker: claim batches until none is left, folding them into one
        // accumulator and reusing one set of buffers. After an error no new batch is
        // handed out; every batch before the failed one was handed out already and
        // finishes, so the error reported (that of the lowest failed batch) does not
        // depend on the threads.
        let worker = |dispenser: &Dispenser| -> Result<Partial<N, R>> {
            let mut acc = empty()?;
            let mut scratch = Scratch::default();
            while let Some((a, b)) = dispenser.claim() {
                if let Err(e) = self.run_batch(a, b, names.len(), &mut acc, &mut scratch) {
                    dispenser.stop();
                    acc.error = Some((a, e));
                    break;
                }
                let finished = done.fetch_add(b - a, Ordering::Relaxed) + b - a;
                if let Some((every, watch)) = &self.watcher {
                    let k = batches.fetch_add(1, Ordering::Relaxed) + 1;
                    let progress = Progress {
                        done: finished,
                        total: c.paths(),
                    };
                    if k.is_multiple_of(*every) && watch(progress) == Control::Cancel {
                        cancelled.store(true, Ordering::Relaxed);
                        dispenser.stop();
                    }
                }
            }
            Ok(acc)
        };
        let merge = |a: Result<Partial<N, R>>, b: Result<Partial<N, R>>| -> Result<Partial<N, R>> {
            let (mut a, b) = (a?, b?);
            a.stats.absorb(&b.stats)?;
            a.reduction.merge(&b.reduction)?;
            a.saved.extend(b.saved);
            a.failure = match (a.failure, b.failure) {
                (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
                (x, y) => x.or(y),
            };
            a.error = match (a.error, b.error) {
                (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
                (x, y) => x.or(y),
            };
            Ok(a)
        };
        let mut partial = self.execute(batch, &empty, &worker, &merge)?;
        if let Some((_, e)) = partial.error.take() {
            return Err(e);
        }
        if cancelled.load(Ordering::Relaxed) {
            return Err(Error::Run(RunError::Cancelled {
                paths_done: done.load(Ordering::Relaxed),
            }));
        }
        if let Some((index, time)) = partial.failure {
            return Err(Error::Run(RunError::NonFinitePath { index, time }));
        }
        let mut saved = partial.saved;
        saved.sort_by_key(|p| p.index);
        let mut stats = partial.stats;
        stats.add_range(c.start, c.end);
        Ok((EnsembleResult { stats, saved }, partial.reduction))
    }

    /// Everything checked before a run; the observables' names.
    fn validate<R: Reduction>(&self, reduction: &R) -> Result<Vec<String>> {
        match &self.source {
            Source::Shared(sys) => self.scheme.check(*sys)?,
            Source::Family(build) => {
                let first = build(&mut path_rng(self.config.seed, self.config.start))?;
                self.scheme.check(&first)?;
            }
        }
        let names = self.names();
        if names.is_empty() {
            return Err(Error::Config(ConfigError::TooFew {
                name: "observables",
                value: 0,
                min: 1,
            }));
        }
        for spec in self
            .config
            .histograms
            .iter()
            .chain(self.config.histograms_2d.iter().flat_map(|s| [&s.x, &s.y]))
        {
            if spec.observable >= names.len() {
                return Err(Error::Config(ConfigError::IndexOutOfRange {
                    name: "histogram observable",
                    index: spec.observable,
                    len: names.len(),
                }));
            }
        }
        let c = &self.config;
        if let Some(q) = c.quantiles.iter().find(|q| q.observable >= names.len()) {
            return Err(Error::Config(ConfigError::IndexOutOfRange {
                name: "quantile observable",
                index: q.observable,
                len: names.len(),
            }));
        }
        let nt = c.grid.len();
        reduction.check(nt, names.len())?;
        check_sizes(
            nt,
            names.len(),
            &c.histograms,
            &c.histograms_2d,
            &c.quantiles,
        )?;
        check::product(
            "saved paths × output times",
            &[self.saved_count(), nt],
            MAX_SAMPLES,
        )?;
        let t_end = c.grid[nt - 1];
        check::step_budget(t_end - c.t0, c.step, c.max_steps, t_end)?;
        Ok(names)
    }

    /// One worker per thread, each claiming batches from a shared [`Dispenser`] until the
    /// paths run out, so a thread slowed down by anything else on the machine simply
    /// takes fewer batches; one accumulator per worker (memory `O(threads × grid ×
    /// observables²)`), merged at the end.
    #[cfg(feature = "rayon")]
    fn execute<R, E, F, G>(
        &self,
        batch: u64,
        empty: &E,
        worker: &F,
        merge: &G,
    ) -> Result<Partial<N, R>>
    where
        R: Send,
        E: Fn() -> Result<Partial<N, R>> + Sync,
        F: Fn(&Dispenser) -> Result<Partial<N, R>> + Sync,
        G: Fn(Result<Partial<N, R>>, Result<Partial<N, R>>) -> Result<Partial<N, R>> + Sync,
    {
        use rayon::prelude::*;
        let c = &self.config;
        let work = || {
            let workers = rayon::current_num_threads().max(1);
            let dispenser = Dispenser::new(c.start, c.end, batch, workers as u64);
            (0..workers)
                .into_par_iter()
                .with_max_len(1)
                .map(|_| worker(&dispenser))
                .reduce(empty, merge)
        };
        match c.threads {
            Some(k) => rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .map_err(|_| Error::Run(RunError::ThreadsUnavailable { threads: k }))?
                .install(work),
            None => work(),
        }
    }

    #[cfg(not(feature = "rayon"))]
    fn execute<R, E, F, G>(
        &self,
        batch: u64,
        _empty: &E,
        worker: &F,
        _merge: &G,
    ) -> Result<Partial<N, R>>
    where
        E: Fn() -> Result<Partial<N, R>>,
        F: Fn(&Dispenser) -> Result<Partial<N, R>>,
        G: Fn(Result<Partial<N, R>>, Result<Partial<N, R>>) -> Result<Partial<N, R>>,
    {
        let c = &self.config;
        worker(&Dispenser::new(c.start, c.end, batch, 1))
    }

    /// How many paths of the run's range are saved.
    fn saved_count(&self) -> usize {
        let c = &self.config;
        let paths = usize::try_from(c.paths()).unwrap_or(usize::MAX);
        match &self.config.save {
            SavePaths::None => 0,
            SavePaths::All => paths,
            SavePaths::First(k) => (*k).min(paths),
            SavePaths::Indices(v) => v.iter().filter(|&&i| i >= c.start && i < c.end).count(),
        }
    }

    fn wants_saved(&self, index: u64) -> bool {
        match &self.config.save {
            SavePaths::None => false,
            SavePaths::All => true,
            SavePaths::First(k) => index - self.config.start < *k as u64,
            SavePaths::Indices(v) => v.binary_search(&index).is_ok(),
        }
    }

    /// Integrate paths `a..b` in lockstep and add them to `acc`.
    fn run_batch<R: Reduction>(
        &self,
        a: u64,
        b: u64,
        n_obs: usize,
        acc: &mut Partial<N, R>,
        scratch: &mut Scratch<N, M>,
    ) -> Result<()> {
        let c = &self.config;
        scratch.rngs.clear();
        scratch.rngs.extend((a..b).map(|i| path_rng(c.seed, i)));
        scratch.indices.clear();
        scratch.indices.extend(a..b);
        match &self.source {
            Source::Shared(sys) => self.run_paths(
                &SharedSystem(*sys),
                0..(b - a) as usize,
                n_obs,
                scratch,
                acc,
            ),
            Source::Family(build) => self.run_family(build, n_obs, scratch, acc),
        }
    }

    /// Integrate the paths of `scratch` (a batch), each with its own member of the family
    /// drawn from its own stream, in path order, and checked by the scheme. The members
    /// are grouped by their switching times ([`Ensemble::group`]) and each group runs in
    /// lockstep. When a member cannot be drawn (or is refused), the paths before it run
    /// first, so that the error reported is that of the lowest failing path, as when each
    /// path is a batch of its own.
    fn run_family<R: Reduction>(
        &self,
        build: &Builder<'a, S>,
        n_obs: usize,
        scratch: &mut Scratch<N, M>,
        acc: &mut Partial<N, R>,
    ) -> Result<()> {
        let mut members = Vec::with_capacity(scratch.rngs.len());
        let mut failure = None;
        for rng in scratch.rngs.iter_mut() {
            match build(rng).and_then(|m| self.scheme.check(&m).map(|()| m)) {
                Ok(m) => members.push(m),
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
        scratch.rngs.truncate(members.len());
        scratch.indices.truncate(members.len());
        let (members, groups) = self.group(members, scratch);
        for range in groups {
            self.run_paths(&members[range.clone()], range, n_obs, scratch, acc)?;
        }
        failure.map_or(Ok(()), Err)
    }

    /// Group a family batch's members by their discontinuity schedules
    /// ([`Ensemble::schedule`]): members whose schedules are equal bit for bit step through
    /// the same times and share a lockstep batch (a hash of each schedule finds the
    /// candidates, a walk of both confirms). The members, and the streams and indices of
    /// `scratch`, are reordered so that each group is contiguous, groups in the order of
    /// their first member and paths in their order within a group; the groups' ranges.
    fn group(&self, members: Vec<S>, scratch: &mut Scratch<N, M>) -> (Vec<S>, Vec<Range<usize>>) {
        use std::hash::{DefaultHasher, Hash, Hasher};
        let n = members.len();
        // a schedule longer than the step budget is compared with none
        let keys: Vec<Option<u64>> = members
            .iter()
            .map(|m| {
                let mut h = DefaultHasher::new();
                let len = self.schedule(m).inspect(|d| d.hash(&mut h)).count();
                (len < self.schedule_cap()).then(|| h.finish())
            })
            .collect();
        let mut firsts: Vec<usize> = Vec::new();
        let mut ids = Vec::with_capacity(n);
        for p in 0..n {
            let same = |&q: &usize| {
                keys[p].is_some()
                    && keys[q] == keys[p]
                    && self.schedule(&members[q]).eq(self.schedule(&members[p]))
            };
            ids.push(firsts.iter().position(same).unwrap_or_else(|| {
                firsts.push(p);
                firsts.len() - 1
            }));
        }
        let mut members = members;
        if !ids.is_sorted() {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&p| ids[p]);
            members = permute(members, &order);
            scratch.rngs = permute(core::mem::take(&mut scratch.rngs), &order);
            scratch.indices = permute(core::mem::take(&mut scratch.indices), &order);
            ids.sort_unstable();
        }
        let mut groups = Vec::with_capacity(firsts.len());
        let mut from = 0;
        for p in 1..=n {
            if p == n || ids[p] != ids[from] {
                groups.push(from..p);
                from = p;
            }
        }
        (members, groups)
    }

    /// What decides the step times of a path of `sys` (its steps land on the system's
    /// discontinuities): the answers of
    /// [`System::next_discontinuity`](crate::system::System::next_discontinuity), as bits,
    /// just before `t0`, at every output time (where a step may land next to a
    /// discontinuity), and at `t0` and along the chain of discontinuities that follows, up
    /// to the first beyond `t_end + step` (one more than the step budget at most). Under
    /// its contract (the first discontinuity strictly after `t`) the answers anywhere on
    /// the span follow from these, so members with equal schedules step through the same
    /// times. Computed as it is read: no memory, one call per item.
    fn schedule<'s>(&'s self, sys: &'s S) -> impl Iterator<Item = Option<u64>> + 's {
        let c = &self.config;
        let limit = c.grid[c.grid.len() - 1] + c.step;
        let at = move |t: f64| sys.next_discontinuity(t);
        let probes = core::iter::once(c.t0.next_down()).chain(c.grid.iter().copied());
        let chain = core::iter::successors(Some((c.t0, at(c.t0))), move |&(t, d)| match d {
            Some(d) if d > t && d <= limit => Some((d, at(d))),
            _ => None,
        });
        probes
            .map(at)
            .chain(chain.map(|(_, d)| d))
            .map(|d| d.map(f64::to_bits))
            .take(self.schedule_cap())
    }

    /// The most items of a [`Ensemble::schedule`]: one probe before `t0`, one per output
    /// time, and a chain of one more than the step budget; a schedule that reaches it is
    /// compared with none.
    fn schedule_cap(&self) -> usize {
        let c = &self.config;
        c.max_steps.saturating_add(c.grid.len() + 2)
    }

    /// Fold the finished paths with indices `indices` into `acc` (or record their failure).
    #[allow(clippy::too_many_arguments)]
    fn finish_paths<R: Reduction>(
        &self,
        indices: &[u64],
        n_obs: usize,
        failed: &[Option<f64>],
        records: &[f64],
        save: &[bool],
        saved: &mut [Vec<State<N>>],
        acc: &mut Partial<N, R>,
    ) {
        let c = &self.config;
        let (n, nt) = (failed.len(), c.grid.len());
        for (p, &index) in indices.iter().enumerate().take(n) {
            let record = &records[p * nt * n_obs..(p + 1) * nt * n_obs];
            // a non-finite state, or an observable at some output time that is non-finite
            // or so large that its products in the exact sums would overflow
            let bad_output = record
                .chunks_exact(n_obs)
                .position(|row| !row.iter().all(|v| v.abs() < STATISTICS_BOUND));
            if failed[p].is_some() || bad_output.is_some() {
                let time = failed[p].unwrap_or_else(|| c.grid[bad_output.unwrap_or(nt - 1)]);
                match c.policy {
                    NonFinitePolicy::Stop => {
                        acc.failure = match acc.failure {
                            Some(f) if f.0 < index => Some(f),
                            _ => Some((index, time)),
                        };
                    }
                    NonFinitePolicy::Exclude => acc.stats.add_excluded(1),
                }
                continue;
            }
            acc.stats.push_path(record);
            acc.reduction.push_path(&PathOutputs {
                index,
                times: &c.grid,
                observables: n_obs,
                values: record,
            });
            if save[p] {
                acc.saved.push(SavedPath {
                    index,
                    states: core::mem::take(&mut saved[p]),
                });
            }
        }
    }

    /// Integrate the paths `range` of `scratch` in lockstep, path `p` of the range with
    /// the system `systems.get(p)` (whose step times are all those of the first), and add
    /// them to `acc`.
    fn run_paths<R: Reduction, B: BatchSystems<S> + ?Sized>(
        &self,
        systems: &B,
        range: Range<usize>,
        n_obs: usize,
        scratch: &mut Scratch<N, M>,
        acc: &mut Partial<N, R>,
    ) -> Result<()> {
        let c = &self.config;
        let n = range.len();
        let nt = c.grid.len();
        let Scratch {
            rngs,
            indices,
            lanes,
            failed,
            records,
            save,
            saved,
        } = scratch;
        let (rngs, indices) = (&mut rngs[range.clone()], &indices[range]);
        // Normals are drawn per path in blocks of BLOCK steps, in the order
        // `Increment::sample` would draw them, so the numbers match a single-path run.
        let per_step = Increment::<M>::normals_per_step(Sch::NEEDS_I10);
        let per_path = BLOCK * per_step;
        lanes.reset(n, per_path);
        failed.clear();
        failed.resize(n, None);
        for (p, rng) in rngs.iter_mut().enumerate() {
            let x = match (&self.sampler, self.initial) {
                (Some(f), _) => f(rng),
                (None, Some(x0)) => x0,
                (None, None) => State::<N>::zeros(),
            };
            if !x.iter().all(|v| v.is_finite()) {
                failed[p] = Some(c.t0);
            }
            lanes.set_state(p, &x);
        }
        records.clear();
        records.resize(n * nt * n_obs, 0.0);
        save.clear();
        save.extend(indices.iter().map(|&i| self.wants_saved(i)));
        saved.clear();
        saved.extend(save.iter().map(|&s| {
            if s {
                Vec::with_capacity(nt)
            } else {
                Vec::new()
            }
        }));
        let sys_obs = S::OBSERVABLES.len();
        let mut used = BLOCK;
        let sys = systems.get(0);
        let mut clock = FixedSteps::new(sys, c.t0, c.step, c.grid[nt - 1]);
        let mut steps = 0usize;
        for (g, &target) in c.grid.iter().enumerate() {
            while let Some((t, h, _)) = clock.next(sys, target)? {
                steps += 1;
                if steps > c.max_steps {
                    return Err(Error::Run(RunError::TooManySteps {
                        time: t,
                        max_steps: c.max_steps,
                    }));
                }
                if used == BLOCK {
                    let (normals, stride) = lanes.normals_mut();
                    draw_blocks(normals, stride, per_path, rngs);
                    used = 0;
                }
                lanes.set_row(used * per_step);
                systems.step(&self.scheme, t, h, lanes);
                used += 1;
                // one branch per batch step
                if !lanes.all_finite() {
                    for (p, f) in failed.iter_mut().enumerate() {
                        if f.is_none() && !lanes.state(p).iter().all(|v| v.is_finite()) {
                            *f = Some(clock.t);
                        }
                    }
                }
            }
            for p in 0..n {
                let x = &lanes.state(p);
                let row = &mut records[(p * nt + g) * n_obs..(p * nt + g + 1) * n_obs];
                systems.get(p).observe(target, x, &mut row[..sys_obs]);
                for (k, (_, f)) in self.observers.iter().enumerate() {
                    row[sys_obs + k] = f(target, x);
                }
                if save[p] {
                    saved[p].push(*x);
                }
            }
        }
        self.finish_paths(indices, n_obs, failed, records, save, saved, acc);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{Dispenser, Ensemble, EnsembleConfig, Scratch};
    use crate::ensemble::path_rng;
    use crate::excitation::Constant;
    use crate::integrate::sde::Sra1;
    use crate::mesh::{Backlash, SquareWave, ViscousDamping};
    use crate::system::WenYang;

    /// A family batch's members are grouped by their switching times, not their other
    /// parameters: groups in the order of their first member, paths in order within a
    /// group, each stream and index moved with its member.
    #[test]
    fn family_members_are_grouped_by_their_switching_times() {
        let member = |period: f64, damping: f64| {
            WenYang::new(
                SquareWave::new(2.0, 1.0, period, 0.5).unwrap(),
                ViscousDamping::new(damping).unwrap(),
                Backlash::new(0.0).unwrap(),
                Constant::new(1.0).unwrap(),
            )
        };
        // (period, damping) of paths 10..17; 20 and 40 first switch beyond the span
        // (t_end = 3), at different times
        let params = [
            (1.0, 1.0),
            (1.25, 1.0),
            (1.0, 2.0),
            (20.0, 1.0),
            (1.25, 3.0),
            (1.0, 1.0),
            (40.0, 1.0),
        ];
        let members: Vec<_> = params.iter().map(|&(p, c)| member(p, c)).collect();
        let config = EnsembleConfig::new(7, 0.0, &[1.0, 3.0], 0.01).unwrap();
        let first = member(1.0, 1.0);
        let ensemble = Ensemble::new(&first, Sra1, config);
        let mut scratch = Scratch::<2, 1> {
            indices: (10..17).collect(),
            rngs: (10..17).map(|i| path_rng(0, i)).collect(),
            ..Scratch::default()
        };
        let (members, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..3, 3..5, 5..6, 6..7]);
        assert_eq!(scratch.indices, vec![10, 12, 15, 11, 14, 13, 16]);
        for (k, &i) in scratch.indices.iter().enumerate() {
            assert_eq!(scratch.rngs[k], path_rng(0, i));
            let (period, damping) = params[(i - 10) as usize];
            assert_eq!(
                format!("{:?}", members[k]),
                format!("{:?}", member(period, damping))
            );
        }
        // already in order: nothing moves
        let members: Vec<_> = [1.0, 1.0, 2.0].iter().map(|&p| member(p, 1.0)).collect();
        scratch.indices = vec![0, 1, 2];
        let (_, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..2, 2..3]);
        assert_eq!(scratch.indices, vec![0, 1, 2]);
        // more discontinuities on the span than the step budget: compared with none
        let config = EnsembleConfig::new(2, 0.0, &[1.0, 3.0], 0.01).unwrap();
        let ensemble = Ensemble::new(&first, Sra1, config.max_steps(4).unwrap());
        let members: Vec<_> = [1.0, 1.0].iter().map(|&p| member(p, 1.0)).collect();
        let (_, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..1, 1..2]);
    }

    /// The claimed ranges tile `start..end` in order, none larger than the batch, and with
    /// several workers the tail shrinks (but not below the floor unless the batch is).
    #[test]
    fn dispenser_tiles_the_range_and_shrinks_the_tail() {
        for (start, end, batch, workers) in [
            (0, 2000, 256, 2),
            (7, 2000, 256, 1),
            (0, 5, 256, 4),
            (3, 100, 1, 2),
            (0, 1_000_000, 256, 8),
            (0, 1000, 13, 3),
        ] {
            let d = Dispenser::new(start, end, batch, workers);
            let mut at = start;
            let mut sizes = Vec::new();
            while let Some((a, b)) = d.claim() {
                assert_eq!(a, at);
                assert!(b > a && b - a <= batch);
                sizes.push(b - a);
                at = b;
            }
            assert_eq!(at, end);
            assert_eq!(d.claim(), None);
            let floor = super::MIN_TAIL_BATCH.min(batch);
            let (last, body) = sizes.split_last().unwrap();
            assert!(body.iter().all(|&s| s >= floor) && *last >= 1);
            if workers == 1 {
                assert!(body.iter().all(|&s| s == batch));
            }
        }
        let sizes: Vec<u64> = {
            let d = Dispenser::new(0, 2000, 256, 2);
            std::iter::from_fn(|| d.claim().map(|(a, b)| b - a)).collect()
        };
        assert_eq!(sizes[0], 256);
        assert_eq!(*sizes.iter().rev().nth(1).unwrap(), 32);
        let d = Dispenser::new(0, 100, 8, 2);
        d.stop();
        assert_eq!(d.claim(), None);
    }
}
