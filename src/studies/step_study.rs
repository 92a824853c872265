//! Step studies of a Monte Carlo ensemble: the same ensemble (paths, seed) at several
//! steps, each summarised by the moments of chosen observables at one time and averaged
//! over the output grid, with the observed order of convergence where three steps halve
//! (Chapter 3's step check at `2h, h, h/2`; Section 4.4's `2 dt, dt, dt/2` check of the
//! Monte Carlo reference).

use std::time::Instant;

use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, Moments};
use crate::error::{ConfigError, DataError, Error, Result};
use crate::integrate::sde::SdeScheme;
use crate::system::{State, StochasticSystem};

use crate::check::data::{lengths, non_negative};
use crate::integrate::grid::output_index;

/// The largest number of steps of a [`StepStudy`] (each runs a whole ensemble).
pub const MAX_STEP_LEVELS: usize = 64;

/// The observed order of convergence of a quantity computed at the steps `2h`, `h` and
/// `h/2`: `p = log2(|q(2h) − q(h)| / |q(h) − q(h/2)|)`, exact when `q(h) = q0 + C hᵖ`
/// (Richardson; e.g. Roache, *Verification and Validation in Computational Science and
/// Engineering*, 1998, Eq. 5.4.1). NaN when either difference is zero or not finite; with
/// Monte Carlo estimates it means something only where the differences exceed their
/// standard errors.
///
/// ```
/// use geardyn::studies::observed_order;
/// let q = |h: f64| 3.0 + 5.0 * h * h;
/// assert!((observed_order(q(0.2), q(0.1), q(0.05)) - 2.0).abs() < 1e-12);
/// ```
pub fn observed_order(coarse: f64, middle: f64, fine: f64) -> f64 {
    let (a, b) = ((coarse - middle).abs(), (middle - fine).abs());
    if a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite() {
        (a / b).log2()
    } else {
        f64::NAN
    }
}

/// A step study: an ensemble of one system at each step of a list (the same paths count
/// and seed; the paths are not common to the steps, since each step draws its own
/// increments), summarised per observable asked for by
///
/// - the moments at one output time ([`StepStudy::at`], optional), and
/// - the averages over the output grid of the means, their standard errors and the
///   standard deviations, `(1/n) Σᵢ q(tᵢ)` (a window of a stationary response).
///
/// # Example
///
/// ```
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::StepStudy;
/// use geardyn::system::State;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let study = StepStudy::new(&[4e-5, 2e-5, 1e-5], 32, &[0.001, 0.002])?.at(0.002)?.seed(5);
/// let r = study.run(&ref1, Sra1, State::<2>::zeros())?;
/// assert_eq!(r.levels.len(), 3);
/// assert!(r.levels.iter().all(|l| l.at[0].count() == 32));
/// // the means at the coarsest and finest step agree within a few standard errors
/// assert!(r.mean_difference_in_se(0, 2, 0).abs() < 5.0);
/// assert_eq!(r.orders(0).len(), 1); // 4e-5, 2e-5, 1e-5 halve
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StepStudy {
    steps: Vec<f64>,
    paths: u64,
    grid: Vec<f64>,
    time: Option<(f64, usize)>,
    seed: u64,
    observables: Vec<usize>,
}

/// One step of a [`StepStudy`]; the vectors hold one entry per observable asked for, in
/// that order.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct StepLevel {
    /// The step (s).
    pub dt: f64,
    /// Wall clock of the run (s).
    pub seconds: f64,
    /// The moments at the study's time (empty without one).
    pub at: Vec<Moments>,
    /// The average over the output grid of the means.
    pub mean: Vec<f64>,
    /// The average over the output grid of the means' standard errors.
    pub mean_se: Vec<f64>,
    /// The average over the output grid of the standard deviations.
    pub std: Vec<f64>,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(StepLevel, "step level");

impl StepLevel {
    /// The invariants of a level the library writes (checked on reading).
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(DataError::Inadmissible {
                what: "step",
                value: self.dt,
            }
            .into());
        }
        check::data::seconds(self.seconds)?;
        let n = self.mean.len();
        lengths("step level", n, &[self.mean_se.len(), self.std.len()])?;
        if !self.at.is_empty() {
            lengths("step level moments", n, &[self.at.len()])?;
        }
        non_negative("mean standard error", &self.mean_se)?;
        non_negative("standard deviation", &self.std)
    }
}

/// The result of a [`StepStudy`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct StepStudyResult {
    /// The observables summarised (indices of the system's observables).
    pub observables: Vec<usize>,
    /// The time of [`StepLevel::at`], if one was asked for (s).
    pub time: Option<f64>,
    /// One level per step, in the order of the steps.
    pub levels: Vec<StepLevel>,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(StepStudyResult, "step study");

/// The observed orders of one observable over three steps that halve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOrder {
    /// The indices of the three levels (steps `2h, h, h/2`).
    pub levels: [usize; 3],
    /// [`observed_order`] of the mean at the study's time (NaN without one).
    pub mean: f64,
    /// [`observed_order`] of the standard deviation at the study's time (NaN without one).
    pub std: f64,
    /// [`observed_order`] of the grid average of the means.
    pub window_mean: f64,
    /// [`observed_order`] of the grid average of the standard deviations.
    pub window_std: f64,
}

impl StepStudyResult {
    /// The invariants of a result the library writes (checked on reading).
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> Result<()> {
        if let Some(t) = self.time {
            if !t.is_finite() {
                return Err(DataError::Inadmissible {
                    what: "step study time",
                    value: t,
                }
                .into());
            }
        }
        for l in &self.levels {
            l.validate()?;
            lengths("step level", self.observables.len(), &[l.mean.len()])?;
            lengths(
                "step level moments",
                if self.time.is_some() {
                    self.observables.len()
                } else {
                    0
                },
                &[l.at.len()],
            )?;
        }
        Ok(())
    }

    /// The observed orders of the `k`-th observable asked for, for every three
    /// consecutive levels whose steps halve (`2h, h, h/2` up to rounding).
    pub fn orders(&self, k: usize) -> Vec<StepOrder> {
        let halves = |a: f64, b: f64| (a - 2.0 * b).abs() <= 1e-12 * a;
        self.levels
            .windows(3)
            .enumerate()
            .filter(|(_, w)| halves(w[0].dt, w[1].dt) && halves(w[1].dt, w[2].dt))
            .filter(|(_, w)| w.iter().all(|l| k < l.mean.len()))
            .map(|(i, w)| {
                let at = |f: fn(&Moments) -> f64| match w.iter().all(|l| k < l.at.len()) {
                    true => observed_order(f(&w[0].at[k]), f(&w[1].at[k]), f(&w[2].at[k])),
                    false => f64::NAN,
                };
                StepOrder {
                    levels: [i, i + 1, i + 2],
                    mean: at(Moments::mean),
                    std: at(Moments::std),
                    window_mean: observed_order(w[0].mean[k], w[1].mean[k], w[2].mean[k]),
                    window_std: observed_order(w[0].std[k], w[1].std[k], w[2].std[k]),
                }
            })
            .collect()
    }
    /// The moments of the `k`-th observable at the study's time at levels `i` and `j`.
    fn pair(&self, i: usize, j: usize, k: usize) -> Option<(&Moments, &Moments)> {
        let m = |l: usize| self.levels.get(l).and_then(|l| l.at.get(k));
        m(i).zip(m(j))
    }
    /// The difference of the means of the `k`-th observable at the study's time at
    /// levels `i` and `j`, in standard errors of the difference, the ensembles being
    /// independent: `(x̄_i − x̄_j) / √(se_i² + se_j²)`. NaN for a level or observable
    /// beyond the result, or without a study time.
    pub fn mean_difference_in_se(&self, i: usize, j: usize, k: usize) -> f64 {
        self.pair(i, j, k).map_or(f64::NAN, |(a, b)| {
            (a.mean() - b.mean()) / a.standard_error().hypot(b.standard_error())
        })
    }
    /// As [`StepStudyResult::mean_difference_in_se`] for the standard deviations, with
    /// their fourth-moment errors ([`Moments::std_standard_error`]).
    pub fn std_difference_in_se(&self, i: usize, j: usize, k: usize) -> f64 {
        self.pair(i, j, k).map_or(f64::NAN, |(a, b)| {
            (a.std() - b.std()) / a.std_standard_error().hypot(b.std_standard_error())
        })
    }
}

impl StepStudy {
    /// A study at each step of `steps` (at most [`MAX_STEP_LEVELS`]) with `paths` paths
    /// per step on the output times `grid`. Defaults: seed 0, observable 0, no study time
    /// (grid averages only).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`steps`) without a step, [`ConfigError::TooLarge`]
    /// (`steps`) above [`MAX_STEP_LEVELS`], and those of [`EnsembleConfig::new`] at each
    /// step (a step not positive or not finite, a bad grid).
    pub fn new(steps: &[f64], paths: u64, grid: &[f64]) -> Result<Self> {
        check::at_least("steps", steps.len(), 1)?;
        check::size("steps", steps.len(), MAX_STEP_LEVELS)?;
        for &h in steps {
            check::positive("step", h)?;
            EnsembleConfig::new(paths, 0.0, grid, h)?;
        }
        Ok(Self {
            steps: steps.to_vec(),
            paths,
            grid: grid.to_vec(),
            time: None,
            seed: 0,
            observables: vec![0],
        })
    }
    /// Report the moments at the output time `time` too.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotAnOutputTime`] if `time` is not on the grid.
    pub fn at(mut self, time: f64) -> Result<Self> {
        self.time = Some((time, output_index(&self.grid, time)?));
        Ok(self)
    }
    /// The seed of every run.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The observables summarised (indices of the system's observables, checked when the
    /// study runs).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`observables`) for none.
    pub fn observables(mut self, observables: &[usize]) -> Result<Self> {
        check::at_least("observables", observables.len(), 1)?;
        self.observables = observables.to_vec();
        Ok(self)
    }
    /// Run the ensembles of `system` from `x0` under `scheme`, one per step.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`] (`observable`) for an observable the system does
    /// not have (before anything runs), and those of [`Ensemble::run`].
    pub fn run<S, Sch, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        x0: State<N>,
    ) -> Result<StepStudyResult>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        let names = S::OBSERVABLES.len();
        if let Some(&k) = self.observables.iter().find(|&&k| k >= names) {
            return Err(Error::Config(ConfigError::IndexOutOfRange {
                name: "observable",
                index: k,
                len: names,
            }));
        }
        let levels = self
            .steps
            .iter()
            .map(|&h| {
                let clock = Instant::now();
                let config = EnsembleConfig::new(self.paths, 0.0, &self.grid, h)?.seed(self.seed);
                let result = Ensemble::new(system, scheme, config)
                    .initial_state(x0)
                    .run()?;
                let mut level = self.level(h, result.stats());
                level.seconds = clock.elapsed().as_secs_f64();
                Ok(level)
            })
            .collect::<Result<_>>()?;
        Ok(StepStudyResult {
            observables: self.observables.clone(),
            time: self.time.map(|(t, _)| t),
            levels,
        })
    }

    /// The summary of the ensemble at step `h`.
    fn level(&self, h: f64, s: &EnsembleStats) -> StepLevel {
        let n = self.grid.len() as f64;
        let avg = |f: &dyn Fn(usize) -> f64| (0..self.grid.len()).map(f).sum::<f64>() / n;
        let per = |g: fn(&Moments) -> f64| -> Vec<f64> {
            self.observables
                .iter()
                .map(|&k| avg(&|i| g(s.moments(k, i))))
                .collect()
        };
        StepLevel {
            dt: h,
            seconds: 0.0,
            at: self.time.map_or_else(Vec::new, |(_, i)| {
                self.observables
                    .iter()
                    .map(|&k| s.moments(k, i).clone())
                    .collect()
            }),
            mean: per(Moments::mean),
            mean_se: per(Moments::standard_error),
            std: per(Moments::std),
        }
    }
}
