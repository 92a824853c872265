//! Step-size checks of a Monte Carlo ensemble: one observable's moments at one time from
//! ensembles at the steps `2h`, `h` and `h/2`, with the observed order of convergence.

use std::time::Instant;

use crate::ensemble::{Ensemble, EnsembleConfig, Moments};
use crate::error::{check, Result};
use crate::integrate::sde::SdeScheme;
use crate::system::{State, StochasticSystem};

use super::sensitivity::output_index;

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

/// A step check: an ensemble of one system at each of the steps `2h`, `h` and `h/2` (the
/// same seed; the paths are not common to the steps, since each step draws its own
/// increments), and the moments of one observable at one output time from each.
///
/// # Example
///
/// ```
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::StepCheck;
/// use geardyn::system::State;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let check = StepCheck::new(2e-5, 32, &[0.002], 0.002)?.seed(5);
/// let r = check.run(&ref1, Sra1, State::<2>::zeros())?;
/// assert_eq!(r.steps, [4e-5, 2e-5, 1e-5]);
/// assert!(r.moments.iter().all(|m| m.count() == 32));
/// // the means at the three steps agree within a few standard errors
/// assert!(r.mean_difference_in_se(0, 2).abs() < 5.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StepCheck {
    step: f64,
    paths: u64,
    grid: Vec<f64>,
    time: f64,
    output: usize,
    seed: u64,
    observable: usize,
}

/// The result of a [`StepCheck`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepCheckResult {
    /// The steps `2h`, `h`, `h/2`.
    pub steps: [f64; 3],
    /// The output time of the moments (s).
    pub time: f64,
    /// The moments of the observable at that time, one per step.
    pub moments: [Moments; 3],
    /// Wall-clock seconds of each run.
    pub seconds: [f64; 3],
}

impl StepCheckResult {
    /// The observed order of the mean ([`observed_order`]).
    pub fn mean_order(&self) -> f64 {
        let [a, b, c] = &self.moments;
        observed_order(a.mean(), b.mean(), c.mean())
    }
    /// The observed order of the standard deviation ([`observed_order`]).
    pub fn std_order(&self) -> f64 {
        let [a, b, c] = &self.moments;
        observed_order(a.std(), b.std(), c.std())
    }
    /// The difference of the means at steps `i` and `j` (indices of
    /// [`StepCheckResult::steps`]) in standard errors of the difference, the ensembles
    /// being independent: `(x̄_i − x̄_j) / √(se_i² + se_j²)`. NaN for an index beyond 2.
    pub fn mean_difference_in_se(&self, i: usize, j: usize) -> f64 {
        match (self.moments.get(i), self.moments.get(j)) {
            (Some(a), Some(b)) => {
                (a.mean() - b.mean()) / a.standard_error().hypot(b.standard_error())
            }
            _ => f64::NAN,
        }
    }
    /// As [`StepCheckResult::mean_difference_in_se`] for the standard deviations, with
    /// their fourth-moment errors ([`Moments::std_standard_error`]).
    pub fn std_difference_in_se(&self, i: usize, j: usize) -> f64 {
        match (self.moments.get(i), self.moments.get(j)) {
            (Some(a), Some(b)) => {
                (a.std() - b.std()) / a.std_standard_error().hypot(b.std_standard_error())
            }
            _ => f64::NAN,
        }
    }
}

impl StepCheck {
    /// A check around the step `h` with `paths` paths per step on the output times
    /// `grid`, the moments at the output time `time`. Defaults: seed 0, observable 0.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) /
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`step`), those of
    /// [`EnsembleConfig::new`] at the coarsest and finest step, and
    /// [`ConfigError::NotAnOutputTime`](crate::ConfigError::NotAnOutputTime) if `time` is
    /// not on `grid`.
    pub fn new(h: f64, paths: u64, grid: &[f64], time: f64) -> Result<Self> {
        check::positive("step", h)?;
        EnsembleConfig::new(paths, 0.0, grid, 2.0 * h)?;
        EnsembleConfig::new(paths, 0.0, grid, 0.5 * h)?;
        let output = output_index(grid, time)?;
        Ok(Self {
            step: h,
            paths,
            grid: grid.to_vec(),
            time,
            output,
            seed: 0,
            observable: 0,
        })
    }
    /// The seed of every run.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The observable checked (an index of the system's observables).
    pub fn observable(mut self, observable: usize) -> Self {
        self.observable = observable;
        self
    }
    /// Run the three ensembles of `system` from `x0` under `scheme`.
    ///
    /// # Errors
    ///
    /// Those of [`Ensemble::run`], and
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange)
    /// (`observable`) for an observable the system does not have.
    pub fn run<S, Sch, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        x0: State<N>,
    ) -> Result<StepCheckResult>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        let names = S::OBSERVABLES.len();
        if self.observable >= names {
            return Err(crate::Error::Config(crate::ConfigError::IndexOutOfRange {
                name: "observable",
                index: self.observable,
                len: names,
            }));
        }
        let steps = [2.0 * self.step, self.step, 0.5 * self.step];
        let mut moments: [Moments; 3] = Default::default();
        let mut seconds = [0.0; 3];
        for (k, &h) in steps.iter().enumerate() {
            let start = Instant::now();
            let config = EnsembleConfig::new(self.paths, 0.0, &self.grid, h)?.seed(self.seed);
            let result = Ensemble::new(system, scheme, config)
                .initial_state(x0)
                .run()?;
            moments[k] = result.stats().moments(self.observable, self.output).clone();
            seconds[k] = start.elapsed().as_secs_f64();
        }
        Ok(StepCheckResult {
            steps,
            time: self.time,
            moments,
            seconds,
        })
    }
}
