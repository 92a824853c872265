//! The train/test protocol of the fitted correction `η` (Section 4.4, Eqs. 4.57–4.60):
//! Gaussian solutions of the model, `η` fitted to a short Monte Carlo training ensemble
//! (its own seed) on one window, and the Eq. 4.60 errors of each method on a later test
//! window against an independent Monte Carlo reference.

use crate::analysis::relative_average_error;
use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, Moments};
use crate::error::{ConfigError, Error, Result};
use crate::integrate::sde::Sra1;
use crate::pi::{
    Correction, CorrectionFit, EtaFit, EtaOptions, Gaussian, GaussianForm, GaussianPoint,
    GaussianSolution, OneStepSpan, Training,
};
use crate::system::{Linearise, State, StochasticSystem};
use nalgebra::Matrix2;
use std::time::Instant;

/// An output grid with a training window and a later test window (Section 4.4.1: η is
/// trained on `[0.25, 0.3] s` and tested on `[0.35, 0.4] s`).
///
/// ```
/// use geardyn::studies::Windows;
/// let grid: Vec<f64> = (0..=40).map(|i| i as f64 * 0.01).collect();
/// let w = Windows::new(grid, (0.1, 0.2), (0.3, 0.4))?;
/// assert_eq!((w.train().len(), w.test().len()), (11, 11));
/// assert_eq!(w.test_times()[0], 0.3);
/// assert!(Windows::new(vec![0.0, 0.1], (0.0, 0.1), (0.05, 0.2)).is_err()); // overlapping
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Windows {
    grid: Vec<f64>,
    train: Vec<usize>,
    test: Vec<usize>,
}

/// Tolerance of a grid time on a window's end (s).
const EDGE: f64 = 1e-9;

impl Windows {
    /// The grid times in `[train.0, train.1]` and in `[test.0, test.1]` (each end within
    /// `1e-9` s), the test window after the training window.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::NotIncreasing`] for a grid that is not
    /// finite and increasing, [`ConfigError::EmptyInterval`] for a window with its ends
    /// reversed or a test window that starts before the training window ends,
    /// [`ConfigError::TooFew`] for a window with fewer than 2 grid times.
    pub fn new(grid: Vec<f64>, train: (f64, f64), test: (f64, f64)) -> Result<Self> {
        check::times("grid", &grid)?;
        check::interval(train.0, train.1)?;
        check::interval(test.0, test.1)?;
        // The test window after the training window.
        check::interval(train.1, test.0)?;
        let pick = |(a, b): (f64, f64)| -> Vec<usize> {
            (0..grid.len())
                .filter(|&i| grid[i] >= a - EDGE && grid[i] <= b + EDGE)
                .collect()
        };
        let (train, test) = (pick(train), pick(test));
        for (name, w) in [("train", &train), ("test", &test)] {
            check::at_least(name, w.len(), 2)?;
        }
        Ok(Self { grid, train, test })
    }
    /// The output times.
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }
    /// Indices into [`Windows::grid`] of the training window.
    pub fn train(&self) -> &[usize] {
        &self.train
    }
    /// Indices into [`Windows::grid`] of the test window.
    pub fn test(&self) -> &[usize] {
        &self.test
    }
    /// The times of the training window.
    pub fn train_times(&self) -> Vec<f64> {
        self.train.iter().map(|&i| self.grid[i]).collect()
    }
    /// The times of the test window.
    pub fn test_times(&self) -> Vec<f64> {
        self.test.iter().map(|&i| self.grid[i]).collect()
    }
}

/// The four moments of the response Eq. 4.60 compares, `μ1 = E x`, `μ2 = E ẋ`, `σ1`,
/// `σ2`, as series over the times `t`, from any method: a Monte Carlo ensemble, a Gaussian
/// solution, the corrected solution, or the user's own. (One observable's estimates with
/// their standard errors over time are [`analysis::MomentSeries`](crate::analysis::MomentSeries).)
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ResponseMoments {
    /// The times (s).
    pub t: Vec<f64>,
    /// `μ1`.
    pub mean_x: Vec<f64>,
    /// `μ2`.
    pub mean_v: Vec<f64>,
    /// `σ1`.
    pub std_x: Vec<f64>,
    /// `σ2`.
    pub std_v: Vec<f64>,
}

impl ResponseMoments {
    /// Of an ensemble (observables 0 and 1 the state) at the grid indices `idx`.
    pub fn of_ensemble(s: &EnsembleStats, idx: &[usize]) -> Self {
        let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { idx.iter().map(|&i| f(i)).collect() };
        Self {
            t: col(&|i| s.grid()[i]),
            mean_x: col(&|i| s.moments(0, i).mean()),
            mean_v: col(&|i| s.moments(1, i).mean()),
            std_x: col(&|i| s.moments(0, i).std()),
            std_v: col(&|i| s.moments(1, i).std()),
        }
    }
    /// Of a Gaussian solution at the point indices `idx`.
    pub fn of_gaussian(sol: &GaussianSolution, idx: &[usize]) -> Self {
        Self::of_points(idx.iter().map(|&i| sol.points()[i]), |p| {
            [p.mean()[0], p.mean()[1], p.std_x(), p.std_v()]
        })
    }
    /// Of the corrected solution (Eqs. 4.40–4.42: `base`'s moments times their `η`) at
    /// the point indices `idx`.
    pub fn of_corrected(c: &Correction, base: &GaussianSolution, idx: &[usize]) -> Self {
        Self::of_points(idx.iter().map(|&i| base.points()[i]), |p| {
            let m = c.moments(p);
            [m[0], m[1], m[2], m[3]]
        })
    }
    fn of_points(
        points: impl Iterator<Item = GaussianPoint>,
        f: impl Fn(&GaussianPoint) -> [f64; 4],
    ) -> Self {
        let mut s = Self::default();
        for p in points {
            let m = f(&p);
            s.t.push(p.t());
            s.mean_x.push(m[0]);
            s.mean_v.push(m[1]);
            s.std_x.push(m[2]);
            s.std_v.push(m[3]);
        }
        s
    }
    /// The series `[μ1, μ2, σ1, σ2]`.
    pub fn columns(&self) -> [&[f64]; 4] {
        [&self.mean_x, &self.mean_v, &self.std_x, &self.std_v]
    }
    /// The series `[μ1, μ2, σ1, σ2]`, by value.
    pub fn into_columns(self) -> [Vec<f64>; 4] {
        [self.mean_x, self.mean_v, self.std_x, self.std_v]
    }
    /// The average over the times of each of `[μ1, μ2, σ1, σ2]`.
    pub fn window_average(&self) -> [f64; 4] {
        self.columns()
            .map(|c| c.iter().sum::<f64>() / c.len().max(1) as f64)
    }
    /// Eq. 4.60 of each moment against `reference`: `(100/M) Σ |m − m_ref| / |m_ref|` (%,
    /// [`relative_average_error`]).
    ///
    /// ```
    /// use geardyn::studies::ResponseMoments;
    /// let r = ResponseMoments { t: vec![0.0, 1.0], mean_x: vec![1.0, 2.0], mean_v: vec![1.0; 2],
    ///     std_x: vec![1.0; 2], std_v: vec![4.0; 2] };
    /// let m = ResponseMoments { mean_x: vec![1.1, 2.0], std_v: vec![5.0, 3.0], ..r.clone() };
    /// let e = m.relative_errors(&r)?;
    /// assert!((e[0] - 5.0).abs() < 1e-12 && e[1] == 0.0 && (e[3] - 25.0).abs() < 1e-12);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`relative_average_error`]: series of different lengths, non-finite values, a
    /// zero reference value.
    pub fn relative_errors(&self, reference: &Self) -> Result<[f64; 4]> {
        let (m, r) = (self.columns(), reference.columns());
        let mut e = [0.0; 4];
        for k in 0..4 {
            e[k] = relative_average_error(m[k], r[k])?;
        }
        Ok(e)
    }
}

/// The Gaussian solutions the protocol compares: the thesis's frozen-path form, its
/// one-step covariance as printed, and statistical linearisation (the base `η` corrects).
#[derive(Debug, Clone)]
pub struct GaussianSolutions {
    /// [`GaussianForm::Thesis`] (it may diverge: the error is kept).
    pub frozen: Result<GaussianSolution>,
    /// [`GaussianForm::OneStep`] since the start (Eqs. 4.29–4.31 as printed).
    pub one_step: Result<GaussianSolution>,
    /// [`GaussianForm::Statistical`].
    pub statistical: GaussianSolution,
    /// Wall clock of the frozen-form solve (s).
    pub frozen_seconds: f64,
    /// Wall clock of the statistical solve (s).
    pub statistical_seconds: f64,
}

/// `η` fitted on the statistical base and, where it succeeds, on the one-step base.
#[derive(Debug, Clone)]
pub struct CorrectionFits {
    /// On the statistical-linearisation solution.
    pub statistical: CorrectionFit,
    /// On the one-step solution as printed (`None` where that solution or its fit failed).
    pub one_step: Option<CorrectionFit>,
    /// Wall clock of the statistical-base fit (s).
    pub seconds: f64,
}

/// One fitted `η` (Eq. 4.58): its parameters `(γ1, γ2, ϖ)`, the cross-validated `κ`, and
/// the training risk with and without it (Eq. 4.39).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EtaSummary {
    /// Which moment: `mu1`, `mu2`, `sigma1` or `sigma2`.
    pub moment: String,
    /// `(γ1, γ2, ϖ)`.
    pub parameters: [f64; 3],
    /// The `κ` cross-validation chose.
    pub kappa: f64,
    /// Training risk with `η`.
    pub training_error: f64,
    /// Training risk of `η ≡ 1`.
    pub uncorrected_error: f64,
}

impl EtaSummary {
    /// The fits of a [`CorrectionFit`], in the order `mu1`, `mu2`, `sigma1`, `sigma2`.
    pub fn of(fit: &CorrectionFit) -> Vec<Self> {
        let one = |moment: &str, f: &Option<EtaFit>| {
            f.as_ref().map(|f| Self {
                moment: moment.to_string(),
                parameters: f.eta.parameters(),
                kappa: f.kappa,
                training_error: f.training_error,
                uncorrected_error: f.uncorrected_error,
            })
        };
        [
            one("mu1", &fit.mean_x),
            one("mu2", &fit.mean_v),
            one("sigma1", &fit.std_x),
            one("sigma2", &fit.std_v),
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

/// The Eq. 4.60 errors (%) of each method on the test window, `[μ1, μ2, σ1, σ2]`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CorrectionReport {
    /// Monte Carlo reference paths.
    pub reference_paths: u64,
    /// The reference's moments on the test window.
    pub reference: ResponseMoments,
    /// The frozen-path form (`None`: it diverged).
    pub frozen: Option<[f64; 4]>,
    /// Statistical linearisation.
    pub statistical: [f64; 4],
    /// Statistical linearisation with `η`.
    pub corrected: [f64; 4],
    /// The one-step form as printed (`None`: it or its fit failed).
    pub one_step: Option<[f64; 4]>,
    /// The one-step form with `η` (the thesis's method).
    pub one_step_corrected: Option<[f64; 4]>,
    /// The Monte Carlo standard errors relative to the reference (%), averaged over the
    /// window: `se(μ)/|μ|` for the means and `se(σ)/σ` for the standard deviations, `se(σ)`
    /// from the fourth central moment ([`Moments::std_standard_error`]: no normality
    /// assumed; for normal samples it is `≈ 1/√(2(N − 1))`).
    pub standard_error: [f64; 4],
    /// The fitted `η`s of the statistical base.
    pub eta: Vec<EtaSummary>,
}

impl CorrectionReport {
    /// The Eq. 4.60 errors of another method's moments on the test window.
    ///
    /// # Errors
    ///
    /// As [`ResponseMoments::relative_errors`].
    pub fn errors_of(&self, m: &ResponseMoments) -> Result<[f64; 4]> {
        m.relative_errors(&self.reference)
    }
    /// The mean errors of `m` in units of the reference's σ (%): `(100/M) Σ |μ − μ_ref| /
    /// σ_ref` for `μ1` and `μ2` (where a mean is below its Monte Carlo noise, Eq. 4.60 is
    /// not informative).
    pub fn mean_over_sigma(&self, m: &ResponseMoments) -> [f64; 2] {
        let r = &self.reference;
        let z = |a: &[f64], b: &[f64], s: &[f64]| -> f64 {
            a.iter()
                .zip(b)
                .zip(s)
                .map(|((a, b), s)| ((a - b) / s).abs())
                .sum::<f64>()
                / r.t.len() as f64
                * 100.0
        };
        [
            z(&m.mean_x, &r.mean_x, &r.std_x),
            z(&m.mean_v, &r.mean_v, &r.std_v),
        ]
    }
}

/// `η` fitted to a training ensemble (its grid the training window of `windows`) on top of
/// `base` (a solution on `windows`' grid; Eqs. 4.57–4.59): on `σ1`, `σ2`, and on the means
/// too when `correct_means`.
///
/// # Errors
///
/// [`ConfigError::LengthMismatch`] if the training ensemble's grid is not the training
/// window or `base` is not on the grid; as [`Correction::fit`].
pub fn fit_correction(
    windows: &Windows,
    base: &GaussianSolution,
    training: &EnsembleStats,
    eta: &EtaOptions,
    correct_means: bool,
) -> Result<CorrectionFit> {
    check::same_len("training grid", training.grid().len(), windows.train.len())?;
    check::same_len("base", base.points().len(), windows.grid.len())?;
    let all: Vec<usize> = (0..training.grid().len()).collect();
    let m = ResponseMoments::of_ensemble(training, &all);
    let pts: Vec<GaussianPoint> = windows.train.iter().map(|&i| base.points()[i]).collect();
    let means = correct_means;
    Correction::fit(
        &pts,
        &Training {
            mean_x: means.then_some(&m.mean_x[..]),
            mean_v: means.then_some(&m.mean_v[..]),
            std_x: Some(&m.std_x),
            std_v: Some(&m.std_v),
            cov_xv: None,
        },
        eta,
    )
}

/// The protocol: windows, SRA1 step of the Monte Carlo runs, step of the Gaussian
/// solutions, the training ensemble (paths, seed) and the `η` options.
///
/// Every ensemble starts at rest at `t = 0`, as the Gaussian solutions do.
///
/// ```
/// use geardyn::studies::{CorrectionProtocol, Windows};
/// use geardyn::pi::EtaOptions;
/// let grid: Vec<f64> = (0..=1500).map(|i| 0.25 + i as f64 * 1e-4).collect();
/// let w = Windows::new(grid, (0.25, 0.3), (0.35, 0.4))?;
/// let p = CorrectionProtocol::new(w, 2.5e-7, 1e-6, EtaOptions::new(2.5e-3, 1.5e-3, 0.25)?)?
///     .training(1000, 5)?;
/// assert_eq!((p.training_paths(), p.windows().test().len()), (1000, 501));
/// // Then: p.gaussian(&sys)?, p.train(&sys)?, a reference ensemble on
/// // p.ensemble_config(paths, p.windows().grid(), seed)?, p.fit_all(..)?, p.evaluate(..)?
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct CorrectionProtocol {
    windows: Windows,
    dt: f64,
    gauss_step: f64,
    eta: EtaOptions,
    training_paths: u64,
    training_seed: u64,
    correct_means: bool,
}

impl CorrectionProtocol {
    /// The protocol on `windows`, SRA1 step `dt`, Gaussian step `gauss_step`; 1000
    /// training paths of seed 5; `η` on the standard deviations only.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotPositive`] / [`ConfigError::NotFinite`] for a bad step.
    pub fn new(windows: Windows, dt: f64, gauss_step: f64, eta: EtaOptions) -> Result<Self> {
        check::positive("dt", dt)?;
        check::positive("gauss_step", gauss_step)?;
        Ok(Self {
            windows,
            dt,
            gauss_step,
            eta,
            training_paths: 1000,
            training_seed: 5,
            correct_means: false,
        })
    }
    /// The training ensemble: `paths` paths (at least 2) of `seed`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`training paths`) below 2.
    pub fn training(self, paths: u64, seed: u64) -> Result<Self> {
        if paths < 2 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "training paths",
                value: paths as usize,
                min: 2,
            }));
        }
        Ok(Self {
            training_paths: paths,
            training_seed: seed,
            ..self
        })
    }
    /// Fit `η` to the means too (the thesis corrects the standard deviations only).
    pub fn correct_means(self, yes: bool) -> Self {
        Self {
            correct_means: yes,
            ..self
        }
    }
    /// The windows.
    pub fn windows(&self) -> &Windows {
        &self.windows
    }
    /// The SRA1 step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The Gaussian step (s).
    pub fn gauss_step(&self) -> f64 {
        self.gauss_step
    }
    /// The training paths.
    pub fn training_paths(&self) -> u64 {
        self.training_paths
    }

    /// The Gaussian solution of `form` from rest at `times`.
    ///
    /// # Errors
    ///
    /// As [`Gaussian::solve`].
    pub fn solve<S: Linearise>(
        &self,
        sys: &S,
        form: GaussianForm,
        times: &[f64],
    ) -> Result<GaussianSolution> {
        Gaussian::new(self.gauss_step)?.with_form(form).solve(
            sys,
            0.0,
            State::<2>::zeros(),
            Matrix2::zeros(),
            times,
        )
    }

    /// The three Gaussian solutions on the grid (frozen and statistical timed).
    ///
    /// # Errors
    ///
    /// As [`Gaussian::solve`] for the statistical form (the other two keep theirs).
    pub fn gaussian<S: Linearise>(&self, sys: &S) -> Result<GaussianSolutions> {
        let grid = self.windows.grid();
        let t = Instant::now();
        let frozen = self.solve(sys, GaussianForm::Thesis, grid);
        let frozen_seconds = t.elapsed().as_secs_f64();
        let one_step = self.solve(sys, GaussianForm::OneStep(OneStepSpan::SinceStart), grid);
        let t = Instant::now();
        let statistical = self.solve(sys, GaussianForm::Statistical, grid)?;
        let statistical_seconds = t.elapsed().as_secs_f64();
        Ok(GaussianSolutions {
            frozen,
            one_step,
            statistical,
            frozen_seconds,
            statistical_seconds,
        })
    }

    /// An ensemble configuration from rest on `grid` with the protocol's step and `seed`.
    ///
    /// # Errors
    ///
    /// As [`EnsembleConfig::new`].
    pub fn ensemble_config(&self, paths: u64, grid: &[f64], seed: u64) -> Result<EnsembleConfig> {
        Ok(EnsembleConfig::new(paths, 0.0, grid, self.dt)?.seed(seed))
    }

    /// The training ensemble on the training window, and its wall clock (s).
    ///
    /// # Errors
    ///
    /// As [`Ensemble::run`].
    pub fn train<S>(&self, sys: &S) -> Result<(EnsembleStats, f64)>
    where
        S: StochasticSystem<2, 1> + Sync,
    {
        let t = Instant::now();
        let grid = self.windows.train_times();
        let cfg = self.ensemble_config(self.training_paths, &grid, self.training_seed)?;
        let stats = Ensemble::new(sys, Sra1, cfg)
            .initial_state(State::<2>::zeros())
            .run()?
            .into_stats();
        Ok((stats, t.elapsed().as_secs_f64()))
    }

    /// `η` fitted to the training ensemble (its grid the training window) on top of
    /// `base` (Eqs. 4.57–4.59): on `σ1`, `σ2`, and the means too if asked for.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`] if the training ensemble's grid is not the training
    /// window; as [`Correction::fit`].
    pub fn fit(&self, base: &GaussianSolution, training: &EnsembleStats) -> Result<CorrectionFit> {
        fit_correction(&self.windows, base, training, &self.eta, self.correct_means)
    }

    /// `η` on the statistical base (timed) and on the one-step base.
    ///
    /// # Errors
    ///
    /// As [`CorrectionProtocol::fit`] on the statistical base.
    pub fn fit_all(
        &self,
        sol: &GaussianSolutions,
        training: &EnsembleStats,
    ) -> Result<CorrectionFits> {
        let t = Instant::now();
        let statistical = self.fit(&sol.statistical, training)?;
        let seconds = t.elapsed().as_secs_f64();
        let one_step = sol
            .one_step
            .as_ref()
            .ok()
            .and_then(|base| self.fit(base, training).ok());
        Ok(CorrectionFits {
            statistical,
            one_step,
            seconds,
        })
    }

    /// The Eq. 4.60 errors of each method on the test window against `reference` (an
    /// ensemble on the protocol's grid, independent of the training one).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`] if the reference is not on the protocol's grid; as
    /// [`ResponseMoments::relative_errors`].
    pub fn evaluate(
        &self,
        sol: &GaussianSolutions,
        fits: &CorrectionFits,
        reference: &EnsembleStats,
    ) -> Result<CorrectionReport> {
        let w = &self.windows;
        check::same_len("reference grid", reference.grid().len(), w.grid.len())?;
        let test = &w.test[..];
        let r = ResponseMoments::of_ensemble(reference, test);
        let of = |base: &GaussianSolution| ResponseMoments::of_gaussian(base, test);
        let corrected =
            |c: &CorrectionFit, base| ResponseMoments::of_corrected(&c.correction(), base, test);
        let frozen = sol
            .frozen
            .as_ref()
            .ok()
            .map(|s| of(s).relative_errors(&r))
            .transpose()?;
        let (one_step, one_step_corrected) = match (sol.one_step.as_ref().ok(), &fits.one_step) {
            (Some(base), Some(c)) => (
                Some(of(base).relative_errors(&r)?),
                Some(corrected(c, base).relative_errors(&r)?),
            ),
            _ => (None, None),
        };
        Ok(CorrectionReport {
            reference_paths: reference.paths(),
            frozen,
            statistical: of(&sol.statistical).relative_errors(&r)?,
            corrected: corrected(&fits.statistical, &sol.statistical).relative_errors(&r)?,
            one_step,
            one_step_corrected,
            standard_error: relative_standard_errors(|k, i| reference.moments(k, i), test),
            eta: EtaSummary::of(&fits.statistical),
            reference: r,
        })
    }
}

/// The Monte Carlo standard errors relative to the estimate (%), averaged over the times
/// `idx`, of `[μ1, μ2, σ1, σ2]` from the moments of coordinate `k` at time `i`
/// (`moments(k, i)`): `100 se(μ)/|μ|` and `100 se(σ)/σ`, `se(σ)` from the fourth central
/// moment ([`Moments::std_standard_error`]).
fn relative_standard_errors<'a>(
    moments: impl Fn(usize, usize) -> &'a Moments,
    idx: &[usize],
) -> [f64; 4] {
    let avg = |f: &dyn Fn(&Moments) -> f64, k: usize| {
        idx.iter().map(|&i| f(moments(k, i))).sum::<f64>() / idx.len() as f64
    };
    let mean = |m: &Moments| (m.standard_error() / m.mean()).abs() * 100.0;
    let std = |m: &Moments| m.std_standard_error() / m.std() * 100.0;
    [avg(&mean, 0), avg(&mean, 1), avg(&std, 0), avg(&std, 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` samples at the midpoints `(j + ½)/n` of `[0, 1]`, and the same scaled by `a`
    /// and shifted by `a`: uniform samples, whose fourth central moment is `1.8 σ⁴`.
    fn uniform(n: usize, a: f64) -> [Moments; 2] {
        let mut m = [Moments::default(), Moments::default()];
        for j in 0..n {
            let u = (j as f64 + 0.5) / n as f64;
            m[0].push(u);
            m[1].push(a + a * u);
        }
        m
    }

    #[test]
    fn standard_errors_of_sigma_from_the_fourth_moment() {
        // Uniform samples: Var(s²) = (μ4 − σ⁴ (n − 3)/(n − 1)) / n → 0.8 σ⁴ / n, so
        // se(s)/s = √0.8 / (2√n) = 0.632 of the normal-theory 1/√(2(n − 1)).
        let n = 10_000;
        let m = uniform(n, 3.0);
        let at = [0usize, 1, 2];
        let se = relative_standard_errors(|k, _| &m[k], &at);
        let nf = n as f64;
        let exact = 100.0 * 0.8f64.sqrt() / (2.0 * nf.sqrt());
        for k in [2, 3] {
            assert!((se[k] / exact - 1.0).abs() < 1e-3, "{} vs {exact}", se[k]);
            assert!((se[k] / (100.0 / (2.0 * (nf - 1.0)).sqrt()) - 0.4f64.sqrt()).abs() < 1e-3);
        }
        // The means: se(μ)/|μ| with σ = 1/√12 (times a) and μ = ½ (times 3a/2 = 4.5).
        let mean_x = 100.0 / 12f64.sqrt() / nf.sqrt() / 0.5;
        let mean_v = 100.0 * 3.0 / 12f64.sqrt() / nf.sqrt() / 4.5;
        assert!((se[0] / mean_x - 1.0).abs() < 1e-3, "{}", se[0]);
        assert!((se[1] / mean_v - 1.0).abs() < 1e-3, "{}", se[1]);
    }
}
