//! The cost accounting of Table 4.2: the wall clock of one Monte Carlo sample over the
//! horizon (`H`), of the Gaussian solve (`H1`), of one training sample (`H2`) and of the
//! fit of `η`, and from them the cost of each method at `N_m` samples and of Monte Carlo
//! alone at a given accuracy.

use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig};
use crate::error::{ConfigError, Error, Result};
use crate::integrate::sde::Sra1;
use crate::pi::{Gaussian, GaussianForm};
use crate::system::{Linearise, State, StochasticSystem};
use nalgebra::Matrix2;
use std::time::Instant;

/// The measured unit costs of Table 4.2 (wall clock, s).
///
/// ```
/// use geardyn::studies::Costs;
/// // Table 4.2's own: H = 671.368 s, H1 = 11.3 s, H2 = 125.284 s, no fit cost.
/// let c = Costs { sample: 671.368, gaussian: 11.3, training_sample: 125.284, ..Costs::default() };
/// assert!((c.monte_carlo(100.0) - 67136.8).abs() < 1e-9);
/// assert!((c.proposed(100.0) - 12539.7).abs() < 1e-9);
/// assert!((c.saving(100.0) - 81.32).abs() < 0.01);
/// assert_eq!(Costs::paths_for_std(0.05), 200.0); // 1 / (2 · 0.05²)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Costs {
    /// The horizon the costs are for (s of model time).
    pub horizon: f64,
    /// Threads the Monte Carlo run used.
    pub threads: usize,
    /// Paths the per-sample cost was measured over.
    pub paths: u64,
    /// `H`: one Monte Carlo sample over the horizon, all threads busy.
    pub sample: f64,
    /// `H1`: the Gaussian solve over the horizon (statistical form, one thread).
    pub gaussian: f64,
    /// The thesis's frozen-path Gaussian solve over the horizon (one thread).
    pub gaussian_frozen: f64,
    /// `H2`: one training sample (over the training window's span).
    pub training_sample: f64,
    /// The fit of `η`.
    pub fit: f64,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(Costs, "costs");

impl Costs {
    /// The invariants of costs the library writes (checked on reading): a finite
    /// horizon and finite costs (s), none negative.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> crate::Result<()> {
        let all = [
            self.horizon,
            self.sample,
            self.gaussian,
            self.gaussian_frozen,
            self.training_sample,
            self.fit,
        ];
        match all.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            Some(&value) => Err(crate::DataError::Inadmissible {
                what: "cost",
                value,
            }
            .into()),
            None => Ok(()),
        }
    }

    /// The Monte Carlo method at `n` samples: `H N_m`.
    pub fn monte_carlo(&self, n: f64) -> f64 {
        self.sample * n
    }
    /// The corrected method at `n` training samples: `H1 + H2 N_m + fit`.
    pub fn proposed(&self, n: f64) -> f64 {
        self.gaussian + self.training_sample * n + self.fit
    }
    /// The saving of the corrected method over Monte Carlo at `n` samples (%):
    /// `100 (1 − proposed / MC)`.
    pub fn saving(&self, n: f64) -> f64 {
        100.0 * (1.0 - self.proposed(n) / self.monte_carlo(n))
    }
    /// The Monte Carlo samples whose standard deviation has the relative standard error
    /// `rel` (`≈ 1/√(2N)` for a normal sample): `⌈1 / (2 rel²)⌉`.
    pub fn paths_for_std(rel: f64) -> f64 {
        (1.0 / (2.0 * rel * rel)).ceil()
    }
}

/// How the unit costs are measured: a Monte Carlo run of `paths` paths from rest over
/// `[0, horizon]` (SRA1 step `dt`, `seed`, batches of 64 paths), and the Gaussian solves
/// with step `gauss_step`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostStudy {
    horizon: f64,
    paths: u64,
    dt: f64,
    gauss_step: f64,
    seed: u64,
    batch: usize,
}

impl CostStudy {
    /// The measurement over `[0, horizon]` with `paths` paths (seed 6).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotPositive`] / [`ConfigError::NotFinite`] for a bad horizon or
    /// step, [`ConfigError::TooFew`] (`cost paths`) for no path.
    pub fn new(horizon: f64, paths: u64, dt: f64, gauss_step: f64) -> Result<Self> {
        check::positive("horizon", horizon)?;
        check::positive("dt", dt)?;
        check::positive("gauss_step", gauss_step)?;
        if paths == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "cost paths",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self {
            horizon,
            paths,
            dt,
            gauss_step,
            seed: 6,
            batch: 64,
        })
    }
    /// The seed of the timed Monte Carlo run.
    pub fn seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }
    /// Measure `H`, `H1` and the frozen solve; `H2` is the training run's wall clock
    /// `training.0` over its `training.1` paths, the fit's cost `fit`.
    ///
    /// # Errors
    ///
    /// As [`Ensemble::run`], and [`Gaussian::solve`] of the statistical form (the frozen
    /// form is timed whether or not it diverges).
    pub fn measure<S>(&self, sys: &S, training: (f64, u64), fit: f64) -> Result<Costs>
    where
        S: StochasticSystem<2, 1> + Linearise + Sync,
    {
        let grid = [self.horizon];
        let t = Instant::now();
        let cfg = EnsembleConfig::new(self.paths, 0.0, &grid, self.dt)?
            .seed(self.seed)
            .batch_size(self.batch)?;
        let _ = Ensemble::new(sys, Sra1, cfg)
            .initial_state(State::<2>::zeros())
            .run()?;
        let mc = t.elapsed().as_secs_f64();
        let solve = |form| {
            Gaussian::new(self.gauss_step).map(|g| {
                g.with_form(form)
                    .solve(sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &grid)
            })
        };
        let t = Instant::now();
        solve(GaussianForm::Statistical)??;
        let gaussian = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let _ = solve(GaussianForm::Thesis)?;
        let gaussian_frozen = t.elapsed().as_secs_f64();
        Ok(Costs {
            horizon: self.horizon,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            paths: self.paths,
            sample: mc / self.paths as f64,
            gaussian,
            gaussian_frozen,
            training_sample: training.0 / training.1.max(1) as f64,
            fit,
        })
    }
}
