//! The ensemble runner.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rand_chacha::ChaCha8Rng;

use crate::check;
use crate::error::{ConfigError, Error, Result, RunError};
use crate::limits::MAX_SAMPLES;
use crate::system::{State, StochasticSystem, SystemFamily};

use super::path_rng;
use super::reduce::{Control, Every, Nothing, Progress, Reduction};
use super::stats::{check_sizes, EnsembleStats, Fingerprint};
use crate::integrate::sde::SdeScheme;

mod config;
mod family;
mod kernel;
mod schedule;

pub use config::{EnsembleConfig, NonFinitePolicy, SavePaths, SavedPath};
use kernel::Scratch;
use schedule::Dispenser;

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
                    return Err(crate::ConfigError::NotIncreasing {
                        name: "saved path indices",
                        index: k,
                        value: p.index as f64,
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

/// What a run (or one worker's share of it) has gathered.
struct Partial<const N: usize, R> {
    reduction: R,
    /// Paths excluded as non-finite ([`NonFinitePolicy::Exclude`]).
    excluded: u64,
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

    /// The default statistics of this run with no path in them, after every check
    /// [`Ensemble::run`] makes before anything runs: the reduction it runs, and what a
    /// shard of it must agree with.
    pub(crate) fn statistics(&self) -> Result<EnsembleStats> {
        let names = self.validate(&Nothing, true)?;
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

    /// Run the ensemble and compute its default statistics: the moments of every
    /// observable at every output time, with the histograms and quantile sketches the
    /// configuration asks for ([`EnsembleStats`]).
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
        let stats = self.statistics()?;
        let names = stats.names().to_vec();
        let run = self.reduce(names, stats)?;
        let mut stats = run.reduction;
        stats.add_range(self.config.start, self.config.end);
        stats.add_excluded(run.excluded);
        Ok(EnsembleResult {
            stats,
            saved: run.saved,
        })
    }

    /// Run the ensemble and reduce its paths with `reduction` alone (an empty
    /// accumulator: each worker starts from a copy of it, and the copies are merged at the
    /// end): the default statistics of [`Ensemble::run`] are not computed, nor the
    /// histograms and quantiles of the configuration. The reduction sees every path that
    /// [`Ensemble::run`] would summarise, once; the saved paths
    /// ([`EnsembleConfig::save`]) come with it, by increasing index.
    ///
    /// # Errors
    ///
    /// Those of [`Ensemble::run`] but the statistics' own (histogram observables, sizes),
    /// and those of [`Reduction::check`] (before anything runs) and [`Reduction::merge`].
    pub fn run_with<R: Reduction>(&self, reduction: R) -> Result<(Vec<SavedPath<N>>, R)> {
        let names = self.validate(&reduction, false)?;
        let run = self.reduce(names, reduction)?;
        Ok((run.saved, run.reduction))
    }

    /// Run the paths of the configuration's range through `reduction` (checked by
    /// [`Ensemble::validate`]; `names` are the observables').
    fn reduce<R: Reduction>(&self, names: Vec<String>, reduction: R) -> Result<Partial<N, R>> {
        let c = &self.config;
        let nt = c.grid.len();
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
                saved: Vec::new(),
                excluded: 0,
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
            a.reduction.merge(&b.reduction)?;
            a.excluded += b.excluded;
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
        partial.saved.sort_by_key(|p| p.index);
        Ok(partial)
    }

    /// Everything checked before a run (with the default `statistics` or without); the
    /// observables' names.
    fn validate<R: Reduction>(&self, reduction: &R, statistics: bool) -> Result<Vec<String>> {
        match &self.source {
            Source::Shared(sys) => self.scheme.check(*sys)?,
            Source::Family(build) => {
                let first = build(&mut path_rng(self.config.seed, self.config.start))?;
                self.scheme.check(&first)?;
            }
        }
        let names = self.names();
        check::at_least("observables", names.len(), 1)?;
        let c = &self.config;
        if statistics {
            let specs_2d = c.histograms_2d.iter().flat_map(|s| [&s.x, &s.y]);
            for spec in c.histograms.iter().chain(specs_2d) {
                if spec.observable >= names.len() {
                    return Err(Error::Config(ConfigError::IndexOutOfRange {
                        name: "histogram observable",
                        index: spec.observable,
                        len: names.len(),
                    }));
                }
            }
            if let Some(q) = c.quantiles.iter().find(|q| q.observable >= names.len()) {
                return Err(Error::Config(ConfigError::IndexOutOfRange {
                    name: "quantile observable",
                    index: q.observable,
                    len: names.len(),
                }));
            }
        }
        let nt = c.grid.len();
        reduction.check(nt, names.len())?;
        if statistics {
            check_sizes(
                nt,
                names.len(),
                &c.histograms,
                &c.histograms_2d,
                &c.quantiles,
            )?;
        }
        check::product(
            "saved paths × output times",
            &[self.saved_count(), nt],
            MAX_SAMPLES,
        )?;
        let t_end = c.grid[nt - 1];
        check::step_budget(t_end - c.t0, c.step, c.max_steps, t_end)?;
        Ok(names)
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
}
