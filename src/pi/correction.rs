use super::gaussian::GaussianPoint;
use super::normal::BivariateNormal;
use crate::check;
use crate::error::RunError;
use crate::error::{Error, Result};
use crate::optimise::{nelder_mead, NelderMeadOptions};
use nalgebra::{Matrix2, Vector2};

/// The thesis's modification function (Eqs. 4.57–4.58), periodic with period `T`:
///
/// `η(t) = γ1 (1 + sin ϖτ)` for `τ ∈ [0, T_m)`, `γ2 (1 + sin ϖτ)` for `τ ∈ [T_m, T)`,
///
/// with `τ = (t − t_origin) mod T` the phase in the period (Eq. 4.57 prints `φ(t/N)` for
/// `t ∈ [(N−1)T, NT]`; the phase is what makes `η` periodic, which is what the text says).
/// `ϖ = 0`, `γ1 = γ2 = 1` is no correction.
///
/// ```
/// use geardyn::pi::Eta;
/// let eta = Eta::new(1.1, 0.9, 0.0, 1.0, 0.25, 0.0)?;
/// assert_eq!(eta.value(0.1), 1.1);
/// assert_eq!(eta.value(1.5), 0.9);
/// assert!((eta.penalty() - (1.1 * 0.25 + 0.9 * 0.75)).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eta {
    gamma1: f64,
    gamma2: f64,
    varpi: f64,
    period: f64,
    split: f64,
    origin: f64,
}

impl Eta {
    /// From `γ1`, `γ2`, `ϖ`, the period `T > 0`, the split `T_m ∈ (0, T)` and the origin of
    /// the phase.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite value (also `varpi * period`, the phase over
    /// a period, so that `η` is finite everywhere), [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`period`),
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`split`) outside `(0, T)`.
    pub fn new(
        gamma1: f64,
        gamma2: f64,
        varpi: f64,
        period: f64,
        split: f64,
        origin: f64,
    ) -> Result<Self> {
        check::finite("gamma1", gamma1)?;
        check::finite("gamma2", gamma2)?;
        check::finite("varpi", varpi)?;
        check::positive("period", period)?;
        check::open_range("split", split, 0.0, period, "(0, period)")?;
        check::finite("origin", origin)?;
        check::finite("varpi * period", varpi * period)?;
        Ok(Self {
            gamma1,
            gamma2,
            varpi,
            period,
            split,
            origin,
        })
    }
    /// No correction: `η ≡ 1`.
    ///
    /// # Errors
    ///
    /// As [`Eta::new`].
    pub fn identity(period: f64, split: f64, origin: f64) -> Result<Self> {
        Self::new(1.0, 1.0, 0.0, period, split, origin)
    }
    /// `(γ1, γ2, ϖ)`.
    pub fn parameters(&self) -> [f64; 3] {
        [self.gamma1, self.gamma2, self.varpi]
    }
    /// `η(t)` (Eqs. 4.57–4.58).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        let tau = (t - self.origin).rem_euclid(self.period);
        let g = if tau < self.split {
            self.gamma1
        } else {
            self.gamma2
        };
        g * (1.0 + (self.varpi * tau).sin())
    }
    /// The L1 penalty `Q(η) = |(γ1 T_m + γ2 (T − T_m)) / T|` (Eq. 4.59).
    pub fn penalty(&self) -> f64 {
        ((self.gamma1 * self.split + self.gamma2 * (self.period - self.split)) / self.period).abs()
    }
    fn with(&self, p: &[f64]) -> Self {
        Self {
            gamma1: p[0],
            gamma2: p[1],
            varpi: p[2],
            ..*self
        }
    }
}

/// Options of [`Eta::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct EtaOptions {
    period: f64,
    split: f64,
    origin: f64,
    kappas: Vec<f64>,
    folds: usize,
    varpi_starts: Vec<f64>,
    optimiser: NelderMeadOptions,
}

impl EtaOptions {
    /// The family's period `T`, split `T_m` and phase origin; κ candidates
    /// `{0, 1e-4, 1e-3, 1e-2, 1e-1}`, 5 folds, `ϖ` started at `0, π/T, 2π/T, 4π/T`.
    ///
    /// # Errors
    ///
    /// As [`Eta::new`].
    pub fn new(period: f64, split: f64, origin: f64) -> Result<Self> {
        Eta::identity(period, split, origin)?;
        let w = core::f64::consts::PI / period;
        Ok(Self {
            period,
            split,
            origin,
            kappas: vec![0.0, 1e-4, 1e-3, 1e-2, 1e-1],
            folds: 5,
            varpi_starts: vec![0.0, w, 2.0 * w, 4.0 * w],
            optimiser: NelderMeadOptions::default(),
        })
    }
    /// The candidate penalty weights κ (non-negative).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) for none, [`ConfigError::Negative`](crate::ConfigError::Negative) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`kappa`).
    pub fn kappas(self, kappas: &[f64]) -> Result<Self> {
        check::at_least("kappas", kappas.len(), 1)?;
        for &k in kappas {
            check::non_negative("kappa", k)?;
        }
        Ok(Self {
            kappas: kappas.to_vec(),
            ..self
        })
    }
    /// Number of contiguous cross-validation folds (`>= 2`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`folds`).
    pub fn folds(self, folds: usize) -> Result<Self> {
        check::at_least("folds", folds, 2)?;
        Ok(Self { folds, ..self })
    }
    /// Starting values of `ϖ` for the multi-start optimisation.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) for none, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`varpi`).
    pub fn varpi_starts(self, starts: &[f64]) -> Result<Self> {
        check::at_least("varpi_starts", starts.len(), 1)?;
        for &w in starts {
            check::finite("varpi", w)?;
        }
        Ok(Self {
            varpi_starts: starts.to_vec(),
            ..self
        })
    }
    /// The budget of objective evaluations of each start of the simplex search (default
    /// 4000); a search that runs out returns its best point.
    pub fn max_evals(self, max_evals: usize) -> Self {
        Self {
            optimiser: NelderMeadOptions {
                max_evals,
                ..self.optimiser
            },
            ..self
        }
    }
}

/// A fitted [`Eta`] with its regression diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct EtaFit {
    /// The fitted function.
    pub eta: Eta,
    /// The κ chosen by cross-validation.
    pub kappa: f64,
    /// The training risk `ε` (Eq. 4.39 as the mean relative error over the window).
    pub training_error: f64,
    /// The training risk of `η ≡ 1` (no correction), for comparison.
    pub uncorrected_error: f64,
    /// Cross-validated risk of each κ candidate, `(κ, ε_cv)`.
    pub cross_validation: Vec<(f64, f64)>,
}

/// The discrete risk of Eq. 4.39, `(1/M) Σ |ζ_j − η(t_j) χ_j| / |ζ_j|` over `idx`.
fn risk(eta: &Eta, t: &[f64], chi: &[f64], zeta: &[f64], idx: &[usize]) -> f64 {
    let s: f64 = idx
        .iter()
        .map(|&j| ((zeta[j] - eta.value(t[j]) * chi[j]) / zeta[j]).abs())
        .sum();
    s / idx.len().max(1) as f64
}

impl Eta {
    /// Fit `η` so that `η(t) χ(t) ≈ ζ(t)` — `χ` the tentative (Gaussian) series, `ζ` the
    /// Monte Carlo one, at times `t` — by minimising `ε + κ Q(η)` (Eqs. 4.39, 4.59) with
    /// a Nelder–Mead simplex search from several `ϖ` starts, κ chosen by K-fold cross-validation on
    /// contiguous blocks of the window, then refitted on the whole window.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) for series of different lengths, [`ConfigError::TooFew`](crate::ConfigError::TooFew) for
    /// fewer than `2 × folds` points, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for non-finite data,
    /// [`RunError::ZeroReference`](crate::RunError::ZeroReference) (`zeta`) for a zero Monte Carlo value.
    ///
    /// ```
    /// use geardyn::pi::{Eta, EtaOptions};
    ///
    /// // a tentative series χ that the reference ζ exceeds by 20 % in the first quarter of
    /// // each period and falls short of by 20 % in the rest: η recovers both levels
    /// let truth = Eta::new(1.2, 0.8, 0.0, 1.0, 0.25, 0.0)?;
    /// let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.01).collect();
    /// let chi: Vec<f64> = t.iter().map(|t| 2.0 + t.sin()).collect();
    /// let zeta: Vec<f64> = t.iter().zip(&chi).map(|(&t, c)| truth.value(t) * c).collect();
    /// let fit = Eta::fit(&t, &chi, &zeta, &EtaOptions::new(1.0, 0.25, 0.0)?)?;
    /// assert!(fit.uncorrected_error > 0.15 && fit.training_error < 0.02);
    /// assert!(Eta::fit(&t, &chi, &zeta[1..], &EtaOptions::new(1.0, 0.25, 0.0)?).is_err());
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn fit(t: &[f64], chi: &[f64], zeta: &[f64], opts: &EtaOptions) -> Result<EtaFit> {
        for (name, s) in [("chi", chi), ("zeta", zeta)] {
            check::same_len(name, s.len(), t.len())?;
        }
        let min = opts.folds.saturating_mul(2);
        check::at_least("training points", t.len(), min)?;
        for j in 0..t.len() {
            check::finite("t", t[j])?;
            check::finite("chi", chi[j])?;
            check::finite("zeta", zeta[j])?;
            if zeta[j] == 0.0 {
                return Err(Error::Run(RunError::ZeroReference {
                    name: "zeta",
                    index: j,
                }));
            }
        }
        let base = Eta::identity(opts.period, opts.split, opts.origin)?;
        let all: Vec<usize> = (0..t.len()).collect();
        let fit_on = |idx: &[usize], kappa: f64| -> Result<Eta> {
            // γ start: the mean ratio ζ/χ.
            let ratios: Vec<f64> = idx
                .iter()
                .filter(|&&j| chi[j] != 0.0)
                .map(|&j| zeta[j] / chi[j])
                .collect();
            let g0 = if ratios.is_empty() {
                1.0
            } else {
                ratios.iter().sum::<f64>() / ratios.len() as f64
            };
            let mut best: Option<(f64, Eta)> = None;
            for &w0 in &opts.varpi_starts {
                let obj = |p: &[f64]| {
                    let e = base.with(p);
                    risk(&e, t, chi, zeta, idx) + kappa * e.penalty()
                };
                let step_w = if w0 == 0.0 {
                    core::f64::consts::PI / opts.period
                } else {
                    0.25 * w0
                };
                let m = nelder_mead(
                    obj,
                    &[g0, g0, w0],
                    &[0.1 * g0.abs().max(1e-3), 0.1 * g0.abs().max(1e-3), step_w],
                    opts.optimiser,
                )?;
                if best.as_ref().is_none_or(|b| m.f < b.0) {
                    best = Some((m.f, base.with(&m.x)));
                }
            }
            Ok(best.map_or(base, |b| b.1))
        };
        let n = t.len();
        let mut cv = Vec::with_capacity(opts.kappas.len());
        for &kappa in &opts.kappas {
            let mut err = 0.0;
            for f in 0..opts.folds {
                let (a, b) = (f * n / opts.folds, (f + 1) * n / opts.folds);
                let train: Vec<usize> = (0..n).filter(|j| *j < a || *j >= b).collect();
                let test: Vec<usize> = (a..b).collect();
                let e = fit_on(&train, kappa)?;
                err += risk(&e, t, chi, zeta, &test);
            }
            cv.push((kappa, err / opts.folds as f64));
        }
        let kappa = cv
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0.0, |c| c.0);
        let eta = fit_on(&all, kappa)?;
        Ok(EtaFit {
            training_error: risk(&eta, t, chi, zeta, &all),
            uncorrected_error: risk(&base, t, chi, zeta, &all),
            eta,
            kappa,
            cross_validation: cv,
        })
    }
}

/// The corrections of Eqs. 4.40–4.42 (and, where needed, of the means): each moment of
/// the Gaussian solution multiplied by its `η`, `σ̃1 = σ1 η1`, `σ̃2 = σ2 η2`,
/// `σ̃12 = σ12 η12`, `μ̃i = μi ημi`. A missing `η` is no correction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Correction {
    /// `η` of `μ1`.
    pub mean_x: Option<Eta>,
    /// `η` of `μ2`.
    pub mean_v: Option<Eta>,
    /// `η1` of `σ1` (Eq. 4.40).
    pub std_x: Option<Eta>,
    /// `η2` of `σ2` (Eq. 4.41).
    pub std_v: Option<Eta>,
    /// `η12` of `σ12` (Eq. 4.42).
    pub cov_xv: Option<Eta>,
}

/// The fits behind a [`Correction`] (see [`Correction::fit`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CorrectionFit {
    /// Fit of `μ1`, if asked for.
    pub mean_x: Option<EtaFit>,
    /// Fit of `μ2`, if asked for.
    pub mean_v: Option<EtaFit>,
    /// Fit of `σ1`.
    pub std_x: Option<EtaFit>,
    /// Fit of `σ2`.
    pub std_v: Option<EtaFit>,
    /// Fit of `σ12`, if asked for.
    pub cov_xv: Option<EtaFit>,
}

impl CorrectionFit {
    /// The correction these fits define.
    pub fn correction(&self) -> Correction {
        Correction {
            mean_x: self.mean_x.as_ref().map(|f| f.eta),
            mean_v: self.mean_v.as_ref().map(|f| f.eta),
            std_x: self.std_x.as_ref().map(|f| f.eta),
            std_v: self.std_v.as_ref().map(|f| f.eta),
            cov_xv: self.cov_xv.as_ref().map(|f| f.eta),
        }
    }
}

/// Monte Carlo moments on the training window, at the times of the Gaussian points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Training<'a> {
    /// `μ1` by Monte Carlo (fitted if `Some`).
    pub mean_x: Option<&'a [f64]>,
    /// `μ2` by Monte Carlo (fitted if `Some`).
    pub mean_v: Option<&'a [f64]>,
    /// `σ1` by Monte Carlo (fitted if `Some`).
    pub std_x: Option<&'a [f64]>,
    /// `σ2` by Monte Carlo (fitted if `Some`).
    pub std_v: Option<&'a [f64]>,
    /// `σ12` by Monte Carlo (fitted if `Some`).
    pub cov_xv: Option<&'a [f64]>,
}

impl Correction {
    /// Fit every moment given in `mc` against the Gaussian solution at the same times
    /// (Section 4.4.1, step 4 of Section 4.3.3).
    ///
    /// # Errors
    ///
    /// As [`Eta::fit`].
    pub fn fit(
        points: &[GaussianPoint],
        mc: &Training<'_>,
        opts: &EtaOptions,
    ) -> Result<CorrectionFit> {
        let t: Vec<f64> = points.iter().map(|p| p.t()).collect();
        let one = |data: Option<&[f64]>, f: fn(&GaussianPoint) -> f64| -> Result<Option<EtaFit>> {
            match data {
                None => Ok(None),
                Some(z) => {
                    let chi: Vec<f64> = points.iter().map(f).collect();
                    Eta::fit(&t, &chi, z, opts).map(Some)
                }
            }
        };
        Ok(CorrectionFit {
            mean_x: one(mc.mean_x, |p| p.mean()[0])?,
            mean_v: one(mc.mean_v, |p| p.mean()[1])?,
            std_x: one(mc.std_x, GaussianPoint::std_x)?,
            std_v: one(mc.std_v, GaussianPoint::std_v)?,
            cov_xv: one(mc.cov_xv, GaussianPoint::cov_xv)?,
        })
    }

    /// The corrected moments `[μ̃1, μ̃2, σ̃1, σ̃2, σ̃12]` at a Gaussian point (Eqs. 4.40–4.42).
    pub fn moments(&self, p: &GaussianPoint) -> [f64; 5] {
        let t = p.t();
        let e = |eta: &Option<Eta>| eta.map_or(1.0, |e| e.value(t));
        let m = p.mean();
        [
            m[0] * e(&self.mean_x),
            m[1] * e(&self.mean_v),
            p.std_x() * e(&self.std_x),
            p.std_v() * e(&self.std_v),
            p.cov_xv() * e(&self.cov_xv),
        ]
    }

    /// The corrected density at a Gaussian point (Eqs. 4.9–4.11 with the corrected moments).
    ///
    /// # Errors
    ///
    /// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) if the corrected covariance is not positive definite.
    pub fn apply(&self, p: &GaussianPoint) -> Result<BivariateNormal> {
        let [m1, m2, s1, s2, s12] = self.moments(p);
        BivariateNormal::from_parts(
            Vector2::new(m1, m2),
            Matrix2::new(s1 * s1, s12, s12, s2 * s2),
        )
    }
}
