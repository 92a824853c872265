//! Parameter sweeps with a Monte Carlo ensemble per parameter value (Section 2.4's two
//! friction coefficients, Fig. 2.16's six): the system built from each value by a closure,
//! each ensemble reduced by the caller as soon as it has run (so saved paths of one value
//! are dropped before the next runs).

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig, EnsembleResult, EnsembleStats};
#[cfg(feature = "serde")]
use crate::error::DataError;
use crate::error::{ConfigError, Error, Result};
use crate::integrate::sde::SdeScheme;
use crate::system::{State, StochasticSystem};

/// How every path of a sweep's ensembles starts.
pub enum Start<'a, S, const N: usize> {
    /// Every path at this state (as [`Ensemble::initial_state`]).
    At(State<N>),
    /// Path `i` at `sampler(system, rng_i)`, drawn from its own stream before any increment
    /// (as [`Ensemble::initial_sampler`]), from the system of the parameter value.
    Sampled(&'a (dyn Fn(&S, &mut ChaCha8Rng) -> State<N> + Sync)),
}

impl<S, const N: usize> core::fmt::Debug for Start<'_, S, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Start::At(x) => f.debug_tuple("At").field(x).finish(),
            Start::Sampled(_) => f.write_str("Sampled(..)"),
        }
    }
}

/// One parameter value of a sweep and what its ensemble was reduced to.
///
/// With the `serde` feature it is read back only with a finite parameter value and a
/// finite wall clock `≥ 0` (the value `T` checks itself as it is read).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct SweepPoint<T> {
    /// The parameter value.
    pub parameter: f64,
    /// The caller's reduction of the ensemble at this value.
    pub value: T,
    /// Wall-clock seconds of the ensemble and its reduction.
    pub seconds: f64,
}

#[cfg(feature = "serde")]
impl<T: serde::Serialize> serde::Serialize for SweepPoint<T> {
    fn serialize<Se: serde::Serializer>(&self, s: Se) -> core::result::Result<Se::Ok, Se::Error> {
        SweepPoint::<T>::serialize(self, s)
    }
}

#[cfg(feature = "serde")]
impl<'de, T: serde::Deserialize<'de>> serde::Deserialize<'de> for SweepPoint<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        let p = SweepPoint::<T>::deserialize(d)?;
        let bad = |what: &'static str, value: f64| {
            crate::serde_io::refused(
                "sweep point",
                DataError::Inadmissible { what, value }.into(),
            )
        };
        if !p.parameter.is_finite() {
            return Err(bad("sweep parameter", p.parameter));
        }
        if !(p.seconds.is_finite() && p.seconds >= 0.0) {
            return Err(bad("seconds", p.seconds));
        }
        Ok(p)
    }
}

/// A parameter sweep: for each value `p`, a system `build(p)`, one Monte Carlo ensemble of
/// it under the same configuration (paths, grid, step, seed: path `i` draws the same
/// stream at every value, common random numbers), reduced by the caller.
///
/// # Example
///
/// The diffusion `dx = λ dt + σ dW` from rest has `Var x(t) = σ² t` exactly: a sweep
/// over `σ`.
///
/// ```
/// use geardyn::ensemble::EnsembleConfig;
/// use geardyn::integrate::sde::EulerMaruyama;
/// use geardyn::nalgebra::SMatrix;
/// use geardyn::studies::{EnsembleSweep, Start};
/// use geardyn::system::{NoiseKind, State, StochasticSystem, System};
///
/// #[derive(Debug)]
/// struct Diffusion { sigma: f64 }
/// impl System<1> for Diffusion {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) { out[0] = 1.0; }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) { out[0] = x[0]; }
/// }
/// impl StochasticSystem<1, 1> for Diffusion {
///     fn noise_kind(&self) -> NoiseKind { NoiseKind::Additive }
///     fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
///         out[(0, 0)] = self.sigma;
///     }
/// }
///
/// let config = EnsembleConfig::new(4000, 0.0, &[1.0], 0.1)?.seed(5);
/// let sweep = EnsembleSweep::new(config).start(Start::At(State::<1>::zeros()));
/// let points = sweep.run(&[1.0, 2.0], |sigma| Ok(Diffusion { sigma }), EulerMaruyama, |_, _, r| {
///     Ok(r.stats().moments(0, 0).variance())
/// })?;
/// for p in &points {
///     let exact = p.parameter * p.parameter; // σ² t at t = 1
///     // the sample variance of 4000 normals has a relative standard error √(2/3999)
///     assert!((p.value - exact).abs() < 4.0 * (2.0f64 / 3999.0).sqrt() * exact);
/// }
/// # Ok::<(), geardyn::Error>(())
/// ```
pub struct EnsembleSweep<'a, S, const N: usize> {
    config: EnsembleConfig,
    start: Start<'a, S, N>,
    progress: Option<&'a (dyn Fn(usize, u64, u64) + Sync)>,
}

impl<S, const N: usize> core::fmt::Debug for EnsembleSweep<'_, S, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("EnsembleSweep")
            .field("config", &self.config)
            .field("start", &self.start)
            .finish_non_exhaustive()
    }
}

impl<'a, S, const N: usize> EnsembleSweep<'a, S, N> {
    /// A sweep whose ensembles all run under `config`, every path from rest (the zero state).
    pub fn new(config: EnsembleConfig) -> Self {
        Self {
            config,
            start: Start::At(State::zeros()),
            progress: None,
        }
    }
    /// How the paths start.
    pub fn start(self, start: Start<'a, S, N>) -> Self {
        Self { start, ..self }
    }
    /// Report progress as `progress(value index, paths done, paths)`: once with no path
    /// done as each value's ensemble starts, then from the worker threads as its batches
    /// finish (possibly out of order).
    pub fn progress(self, progress: &'a (dyn Fn(usize, u64, u64) + Sync)) -> Self {
        Self {
            progress: Some(progress),
            ..self
        }
    }
    /// The configuration every ensemble runs under.
    pub fn config(&self) -> &EnsembleConfig {
        &self.config
    }

    /// Build the system of every value of `params` (in order), run its ensemble under
    /// `scheme` and reduce it by `reduce(p, &system, result)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] (`parameter`) for a non-finite value, and any error of
    /// `build`, [`Ensemble::run`] or `reduce`.
    pub fn run<Sch, B, R, T, const M: usize>(
        &self,
        params: &[f64],
        mut build: B,
        scheme: Sch,
        reduce: R,
    ) -> Result<Vec<SweepPoint<T>>>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
        B: FnMut(f64) -> Result<S>,
        R: FnMut(f64, &S, EnsembleResult<N>) -> Result<T>,
    {
        self.run_points(
            params,
            |p| Ok((build(p)?, None)),
            scheme,
            |_, _, _, _| Ok(self.config.clone()),
            reduce,
        )
    }

    /// The one procedure of every sweep (of [`EnsembleSweep::run`] and
    /// [`PdfEnsemble::sweep`](super::PdfEnsemble::sweep)): for each value `p` (index `i`),
    /// `build(p)` gives the system and, optionally, the state every path starts at (else
    /// the sweep's [`Start`]); `configure(i, p, &system, start)` gives the configuration
    /// of its ensemble (e.g. with histograms whose ranges a pilot run chose); the ensemble
    /// runs under `scheme` with the sweep's progress hook and is reduced by
    /// `reduce(p, &system, result)`. The wall clock of a point covers all three.
    pub(crate) fn run_points<Sch, B, C, R, T, const M: usize>(
        &self,
        params: &[f64],
        mut build: B,
        scheme: Sch,
        mut configure: C,
        mut reduce: R,
    ) -> Result<Vec<SweepPoint<T>>>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
        B: FnMut(f64) -> Result<(S, Option<State<N>>)>,
        C: FnMut(usize, f64, &S, Option<State<N>>) -> Result<EnsembleConfig>,
        R: FnMut(f64, &S, EnsembleResult<N>) -> Result<T>,
    {
        params
            .iter()
            .try_for_each(|&p| check::finite("parameter", p).map(|_| ()))?;
        let mut points = Vec::with_capacity(params.len());
        for (i, &p) in params.iter().enumerate() {
            let clock = Instant::now();
            let (system, x0) = build(p)?;
            let config = configure(i, p, &system, x0)?;
            let paths = config.paths();
            let ensemble = Ensemble::new(&system, scheme, config);
            let ensemble = match (x0, &self.start) {
                (Some(x0), _) => ensemble.initial_state(x0),
                (None, Start::At(x0)) => ensemble.initial_state(*x0),
                (None, Start::Sampled(sampler)) => {
                    let system = &system;
                    ensemble.initial_sampler(move |rng| sampler(system, rng))
                }
            };
            let report = |done, total| {
                if let Some(progress) = self.progress {
                    progress(i, done, total);
                }
            };
            report(0, paths);
            let result = ensemble.progress(&report).run()?;
            let value = reduce(p, &system, result)?;
            points.push(SweepPoint {
                parameter: p,
                value,
                seconds: clock.elapsed().as_secs_f64(),
            });
        }
        Ok(points)
    }
}

/// The statistics of an ensemble with at least `min` finite paths, or
/// [`ConfigError::TooFew`] (`finite paths`): a reduction for [`EnsembleSweep::run`] under
/// [`NonFinitePolicy::Exclude`](crate::ensemble::NonFinitePolicy::Exclude), where paths
/// that blew up (a step too large for the stiffest mode) are left out.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::enough_paths;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(4, 0.0, &[0.001], 1e-5)?.seed(1);
/// let result = Ensemble::new(&ref1, Sra1, config).run()?;
/// let stats = enough_paths(result.clone(), 2)?.into_stats();
/// assert_eq!(stats.paths(), 4);
/// assert!(enough_paths(result, 5).unwrap_err().is_config());
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::TooFew`] (`finite paths`) when fewer than `min` paths stayed finite.
pub fn enough_paths<const N: usize>(
    result: EnsembleResult<N>,
    min: u64,
) -> Result<EnsembleResult<N>> {
    let paths = result.stats().paths();
    if paths < min {
        return Err(Error::Config(ConfigError::TooFew {
            name: "finite paths",
            value: usize::try_from(paths).unwrap_or(usize::MAX),
            min: usize::try_from(min).unwrap_or(usize::MAX),
        }));
    }
    Ok(result)
}

/// Histogram ranges chosen from pilot statistics: for each `(observable, output index)`
/// of `targets`, the range `[min(lo), max(hi)]` over the pilot ensembles `pilots` with
/// `lo = min(sample min, mean − sigmas·std)` and `hi = max(sample max, mean + sigmas·std)`
/// — every pilot sample inside, and `sigmas` standard deviations either side of every
/// pilot mean (Figs. 2.9–2.12 on common axes for both friction coefficients).
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::pilot_ranges;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(16, 0.0, &[0.002], 1e-5)?.seed(1);
/// let pilot = Ensemble::new(&ref1, Sra1, config).run()?.into_stats();
/// let [(low, high)] = pilot_ranges(&[pilot.clone()], &[(0, 0)], 5.0)?[..] else { unreachable!() };
/// let m = pilot.moments(0, 0);
/// assert!(low <= m.min() && high >= m.max());
/// assert!((low - (m.mean() - 5.0 * m.std())).abs() < 1e-15 * m.std().max(1.0));
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::TooFew`] (`pilots`) without a pilot, [`ConfigError::IndexOutOfRange`]
/// for a target outside a pilot's observables or grid, [`ConfigError::NotPositive`]
/// (`sigmas`), [`ConfigError::NotFinite`] (`pilot range`) when a pilot has a non-finite
/// moment (fewer than two finite paths) or the range is empty.
pub fn pilot_ranges(
    pilots: &[EnsembleStats],
    targets: &[(usize, usize)],
    sigmas: f64,
) -> Result<Vec<(f64, f64)>> {
    check::positive("sigmas", sigmas)?;
    check::at_least("pilots", pilots.len(), 1)?;
    let in_range = check::index;
    targets
        .iter()
        .map(|&(k, ti)| {
            let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
            for s in pilots {
                in_range("observable", k, s.names().len())?;
                in_range("output index", ti, s.grid().len())?;
                let m = s.moments(k, ti);
                low = low.min(m.min()).min(m.mean() - sigmas * m.std());
                high = high.max(m.max()).max(m.mean() + sigmas * m.std());
            }
            check::finite("pilot range", low)?;
            check::finite("pilot range", high)?;
            if high <= low {
                return Err(Error::Config(ConfigError::NotFinite {
                    name: "pilot range",
                    value: high - low,
                }));
            }
            Ok((low, high))
        })
        .collect()
}
