use core::cell::Cell;

use nalgebra::{Matrix2, Vector2};

use super::normal::BivariateNormal;
use super::transition;
use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::integrate::{Rk4, Rk4Stepper, StepOutcome, Stepper, TimeGrid};
use crate::system::{Linearisation, Linearise, State, System};

/// The thesis's tentative analytical solution (Section 4.3.1), corrected: a Gaussian
/// density whose mean is the deterministic-load response and whose covariance is that of
/// the model linearised along it.
///
/// 1. Deterministic-load solve (Eq. 4.17): the drift without noise, integrated by RK4 with
///    steps no longer than `step`, landing on every known discontinuity and output time;
///    this is `μ1(t)`, `μ2(t)` (Eqs. 4.13–4.14).
/// 2. Coefficients frozen along it (Eqs. 4.15–4.18): on each step, `(λ_G1, λ_G2)` from
///    [`Linearise::linearise`] at the step's mid time and mid mean state.
/// 3. Covariance of the linearised model `ẍ + λ_G1 ẋ + λ_G2 x = f + ξ`: the Lyapunov
///    equation `Ṗ = A P + P Aᵀ + B Bᵀ`, `A = [[0, 1], [−λ_G2, −λ_G1]]`, `B Bᵀ = diag(0, r)`,
///    propagated exactly over each step of frozen coefficients,
///    `P ← Φ P Φᵀ + Q` with the closed-form `Φ` and `Q = r ∫₀^Δt [h, h']ᵀ[h, h'] ds` of
///    [`super::transition`] — the corrected Eqs. 4.19–4.31 (contact, under- or over-damped)
///    and 4.32–4.38 (no contact), which the thesis prints with a spurious `v²` and
///    from `P = 0` at each step instead of propagating `P`.
///
/// For a linear model with piecewise-constant coefficients the covariance is exact to
/// rounding whatever the step.
///
/// That is [`GaussianForm::Thesis`], the default. [`GaussianForm::Statistical`]
/// (statistical, or equivalent, linearisation) instead propagates mean and covariance
/// together, with the state-dependent restoring term replaced by its expectations over the
/// current Gaussian ([`Linearise::equivalent`]); see [`GaussianForm`].
///
/// ```
/// use geardyn::excitation::{Constant, WhiteNoise};
/// use geardyn::mesh::{Backlash, ConstantStiffness, ViscousDamping};
/// use geardyn::nalgebra::Matrix2;
/// use geardyn::pi::Gaussian;
/// use geardyn::system::{LoadInput, State, WenYang};
///
/// // ẍ + 0.5 ẋ + x = ξ, r = 1: stationary variances r/(2ck) = 1 and r/(2c) = 1.
/// let sys = WenYang::new(ConstantStiffness::new(1.0)?, ViscousDamping::new(0.5)?, Backlash::new(0.0)?, Constant::new(0.0)?)
///     .with_noise(WhiteNoise::from_intensity(1.0)?);
/// let sol = Gaussian::new(0.1)?.solve(&sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &[80.0])?;
/// let p = &sol.points()[0];
/// assert!((p.var_x() - 1.0).abs() < 1e-6 && (p.var_v() - 1.0).abs() < 1e-6);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    step: f64,
    form: GaussianForm,
    max_steps: usize,
}

/// Which Gaussian solution [`Gaussian::solve`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum GaussianForm {
    /// The thesis's form (Section 4.3.1, corrected): mean = the deterministic-load
    /// response, coefficients frozen along it, covariance propagated exactly step by step.
    /// On a path that keeps grazing the backlash edge the frozen stiffness switches between
    /// `kL` and `0` and the linear system can be parametrically unstable (the Chapter 4
    /// case study: `σ1 ~ 1e17` by 0.05 s).
    #[default]
    Thesis,
    /// Statistical (equivalent) linearisation, a Gaussian closure: with `x ~ N(m1, P11)`,
    ///
    /// `ṁ1 = m2`, `ṁ2 = E[a(t, X)]`, `Ṗ = A P + P Aᵀ + B Bᵀ`,
    /// `A = [[0, 1], [−λ_G2, −λ_G1]]`, `λ_G2 = E[∂(G2 x)/∂x]`, `B Bᵀ = diag(0, r)`,
    ///
    /// from [`Linearise::equivalent`] (for the dead zone `k L g(x)`:
    /// `E[g]` and `E[g'] = Φ((m−b)/σ) + Φ((−b−m)/σ)`, [`crate::mesh::Backlash::gaussian_moments`]),
    /// integrated by RK4 on the combined `(m, P)` system with steps no longer than `step`,
    /// landing on every discontinuity and output time. Exact for a linear model (up to the
    /// RK4 error, `O(step⁴)`); for nonlinear models an approximation (the true density is
    /// not Gaussian), but the mean feels the noise and the stiffness is averaged, so it
    /// stays bounded where the frozen form blows up.
    Statistical,
    /// The thesis's tentative solution as printed (Eqs. 4.26–4.31 and 4.36–4.38, with the
    /// errata of the impulse response and the `v²` applied): the mean of
    /// [`GaussianForm::Thesis`], and at each output time `t` the one-step conditional
    /// covariance `r ∫₀^Δt [h, h']ᵀ[h, h'] ds` of the oscillator frozen at `t`
    /// ([`super::transition`]), not propagated — the base on which the thesis fits its
    /// modification function η.
    OneStep(OneStepSpan),
}

/// The `Δt` of [`GaussianForm::OneStep`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OneStepSpan {
    /// A fixed `Δt` (s), the thesis's "time step".
    Fixed(f64),
    /// `Δt = t − t0`: the variance built up since the start by the oscillator frozen at `t`
    /// (its stationary variance once `t − t0` exceeds a few decay times).
    SinceStart,
}

/// The Gaussian solution at one output time.
///
/// With the `serde` feature a point serialises as `{"t", "mean": [μ1, μ2], "cov": [[σ1²,
/// σ12], [σ21, σ2²]], "lin": {"damping", "stiffness"}}` and is read back only if every
/// number is finite and the covariance symmetric within
/// [`SYMMETRY_TOLERANCE`](super::SYMMETRY_TOLERANCE).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct GaussianPoint {
    t: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::vector2"))]
    mean: Vector2<f64>,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::matrix2"))]
    cov: Matrix2<f64>,
    lin: Linearisation,
}

impl GaussianPoint {
    /// The time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// `(μ1, μ2)`: the deterministic-load response (Eq. 4.17); for
    /// [`GaussianForm::Statistical`] the closure mean.
    pub fn mean(&self) -> State<2> {
        self.mean
    }
    /// The covariance `[[σ1², σ12], [σ12, σ2²]]`.
    pub fn covariance(&self) -> Matrix2<f64> {
        self.cov
    }
    /// `σ1²`.
    pub fn var_x(&self) -> f64 {
        self.cov[(0, 0)]
    }
    /// `σ2²`.
    pub fn var_v(&self) -> f64 {
        self.cov[(1, 1)]
    }
    /// `σ1`.
    pub fn std_x(&self) -> f64 {
        self.cov[(0, 0)].max(0.0).sqrt()
    }
    /// `σ2`.
    pub fn std_v(&self) -> f64 {
        self.cov[(1, 1)].max(0.0).sqrt()
    }
    /// `σ12`.
    pub fn cov_xv(&self) -> f64 {
        self.cov[(0, 1)]
    }
    /// The frozen coefficients `(λ_G1, λ_G2)` of the step that ended here (at the start
    /// time: at the initial mean).
    pub fn linearisation(&self) -> Linearisation {
        self.lin
    }
    /// Whether that step was in tooth contact (`λ_G2 ≠ 0`, Eqs. 4.19–4.31) or in the gap
    /// (Eqs. 4.32–4.38).
    pub fn in_contact(&self) -> bool {
        self.lin.stiffness != 0.0
    }
    /// Whether that step's linearised model was over-damped (`4λ_G2 < λ_G1²`, so
    /// `β` of Eq. 4.22 is imaginary and `h = e^{αt} sinh(γt)/γ`).
    pub fn over_damped(&self) -> bool {
        4.0 * self.lin.stiffness < self.lin.damping * self.lin.damping
    }
    /// The bivariate normal density (Eqs. 4.9–4.11 with the `2ρ` term).
    ///
    /// # Errors
    ///
    /// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) at a time where the covariance is singular (e.g. the
    /// start, from a deterministic initial state).
    pub fn normal(&self) -> Result<BivariateNormal> {
        BivariateNormal::from_parts(self.mean, self.cov)
    }
}

/// The Gaussian solution at the requested output times.
///
/// With the `serde` feature a solution serialises as `{"points": [...], "steps"}` and is
/// read back only if every point is valid and their times do not decrease.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct GaussianSolution {
    points: Vec<GaussianPoint>,
    steps: usize,
}

impl GaussianSolution {
    /// One point per requested time, in order.
    pub fn points(&self) -> &[GaussianPoint] {
        &self.points
    }
    /// Number of propagation steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// A series over the output times, e.g. `sol.series(|p| p.std_v())`.
    pub fn series(&self, f: impl Fn(&GaussianPoint) -> f64) -> Vec<f64> {
        self.points.iter().map(f).collect()
    }
}

#[cfg(feature = "serde")]
impl GaussianPoint {
    /// The invariants of a point the solver returns (checked on reading).
    fn validate(&self) -> Result<()> {
        check::finite("t", self.t)?;
        for (name, v) in [
            ("mean[0]", self.mean[0]),
            ("mean[1]", self.mean[1]),
            ("cov[0][0]", self.cov[(0, 0)]),
            ("cov[0][1]", self.cov[(0, 1)]),
            ("cov[1][0]", self.cov[(1, 0)]),
            ("cov[1][1]", self.cov[(1, 1)]),
            ("damping", self.lin.damping),
            ("stiffness", self.lin.stiffness),
        ] {
            check::finite(name, v)?;
        }
        super::normal::check_symmetric("cov", &self.cov)
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(GaussianPoint, "Gaussian point");

#[cfg(feature = "serde")]
impl GaussianSolution {
    /// The invariants of a solution the solver returns (checked on reading; each point is
    /// checked as it is read): times that do not decrease (a time asked for twice is
    /// there twice).
    fn validate(&self) -> Result<()> {
        for (index, w) in self.points.windows(2).enumerate() {
            if w[1].t < w[0].t {
                return Err(Error::Config(crate::ConfigError::Decreasing {
                    name: "times",
                    index: index + 1,
                    value: w[1].t,
                }));
            }
        }
        Ok(())
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(GaussianSolution, "Gaussian solution");

impl Gaussian {
    /// A solver whose steps are no longer than `step`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`step`).
    pub fn new(step: f64) -> Result<Self> {
        Ok(Self {
            step: check::positive("step", step)?,
            form: GaussianForm::Thesis,
            max_steps: crate::limits::DEFAULT_MAX_STEPS,
        })
    }

    /// The step budget of one [`Gaussian::solve`] (`>= 1`; default
    /// [`DEFAULT_MAX_STEPS`](crate::limits::DEFAULT_MAX_STEPS)): a span that needs more
    /// nominal steps is refused before the first, and a run whose steps (shortened at
    /// discontinuities and report times) exceed it stops with [`RunError::TooManySteps`](crate::RunError::TooManySteps).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }

    /// The same solver computing `form`.
    pub fn with_form(self, form: GaussianForm) -> Self {
        Self { form, ..self }
    }

    /// The form computed.
    pub fn form(&self) -> GaussianForm {
        self.form
    }

    /// The largest step.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Solve from the initial mean and covariance at `t0` and report at `times`
    /// (non-decreasing, `>= t0`).
    ///
    /// The steps run on the distinct times after `t0` (a [`TimeGrid`] starting at `t0`),
    /// landing on each; a time equal to `t0` reports the initial mean and covariance, and a
    /// time given more than once is reported once per mention (the same point). No time
    /// gives an empty solution.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for non-finite input, [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`times`) for
    /// decreasing times, [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) for a time before `t0`,
    /// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) for an initial covariance that is not positive
    /// semi-definite, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`intensity`) / [`ConfigError::Negative`](crate::ConfigError::Negative) for a bad
    /// noise intensity, [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) if the mean or covariance blows up,
    /// [`ConfigError::NotSupported`](crate::ConfigError::NotSupported) for [`GaussianForm::Statistical`] on a model whose
    /// [`Linearise::equivalent`] returns `None`, [`RunError::TooManySteps`](crate::RunError::TooManySteps) beyond the step
    /// budget ([`Gaussian::max_steps`]), [`RunError::StepSizeTooSmall`](crate::RunError::StepSizeTooSmall) if a step no longer
    /// advances the time.
    pub fn solve<S: Linearise>(
        &self,
        sys: &S,
        t0: f64,
        mean0: State<2>,
        cov0: Matrix2<f64>,
        times: &[f64],
    ) -> Result<GaussianSolution> {
        check::finite("t0", t0)?;
        check::finite("mean0[0]", mean0[0])?;
        check::finite("mean0[1]", mean0[1])?;
        let r = check::non_negative("intensity", sys.intensity())?;
        let cov0 = initial_covariance(cov0)?;
        let (grid, index) = output_times(t0, times)?;
        check::step_budget(grid.end() - t0, self.step, self.max_steps, grid.end())?;
        let (at_grid, steps) = match self.form {
            GaussianForm::Statistical => self.solve_statistical(sys, &grid, mean0, cov0, r)?,
            GaussianForm::Thesis => self.solve_frozen(sys, &grid, mean0, cov0, r, None)?,
            GaussianForm::OneStep(span) => {
                let span = match span {
                    OneStepSpan::Fixed(dt) => Some(check::positive("one-step span", dt)?),
                    OneStepSpan::SinceStart => None,
                };
                self.solve_frozen(sys, &grid, mean0, cov0, r, Some(span))?
            }
        };
        let points = index.iter().map(|&k| at_grid[k]).collect();
        Ok(GaussianSolution { points, steps })
    }

    /// The RK4 run of `sys` from `(grid[0], x0)` to the end of `grid` (`None` for a grid
    /// of one time): steps no longer than [`Gaussian::step`], landing on every
    /// discontinuity and grid time, within the step budget.
    fn run<'a, Sy: System<N>, const N: usize>(
        &self,
        sys: &'a Sy,
        grid: &TimeGrid,
        x0: State<N>,
    ) -> Result<Option<Rk4Stepper<'a, Sy, N>>> {
        if grid.len() == 1 {
            return Ok(None);
        }
        let span = grid.end() - grid.start();
        let rk4 = Rk4::new(self.step.min(span))?.max_steps(self.max_steps)?;
        rk4.stepper(sys, grid.start(), x0, grid.end()).map(Some)
    }

    /// [`GaussianForm::Thesis`] and [`GaussianForm::OneStep`] (`one_step`: its span, `None`
    /// for [`OneStepSpan::SinceStart`]) at the times of `grid`, and the steps taken.
    fn solve_frozen<S: Linearise>(
        &self,
        sys: &S,
        grid: &TimeGrid,
        mean0: State<2>,
        cov0: Matrix2<f64>,
        r: f64,
        one_step: Option<Option<f64>>,
    ) -> Result<(Vec<GaussianPoint>, usize)> {
        let t0 = grid.start();
        let mut frozen = Frozen {
            sys,
            r,
            t0,
            cov0,
            one_step,
            p: cov0,
            lin: sys.linearise(t0, mean0[0], mean0[1]),
        };
        let mut points = vec![frozen.point(t0, &mean0)?];
        let Some(mut run) = self.run(sys, grid, mean0)? else {
            return Ok((points, 0));
        };
        through(&mut run, grid, &mut frozen, &mut points)?;
        Ok((points, run.steps()))
    }

    /// [`GaussianForm::Statistical`] at the times of `grid`, and the steps taken.
    fn solve_statistical<S: Linearise>(
        &self,
        sys: &S,
        grid: &TimeGrid,
        mean0: State<2>,
        cov0: Matrix2<f64>,
        r: f64,
    ) -> Result<(Vec<GaussianPoint>, usize)> {
        let unsupported = || {
            Error::Config(ConfigError::NotSupported {
            method: "statistical linearisation",
            reason: "the model's Linearise::equivalent returns None; implement it or use GaussianForm::Thesis",
        })
        };
        let t0 = grid.start();
        let Some(eq) = sys.equivalent(t0, &mean0, cov0[(0, 0)]) else {
            return Err(unsupported());
        };
        let closure = Closure {
            sys,
            r,
            lin: Cell::new(eq.lin),
            unsupported: Cell::new(false),
        };
        let y0 = State::<5>::from([mean0[0], mean0[1], cov0[(0, 0)], cov0[(0, 1)], cov0[(1, 1)]]);
        let mut report = &closure;
        let mut points = vec![report.point(t0, &y0)?];
        let Some(mut run) = self.run(&closure, grid, y0)? else {
            return Ok((points, 0));
        };
        match through(&mut run, grid, &mut report, &mut points) {
            Err(_) if closure.unsupported.get() => Err(unsupported()),
            Err(e) => Err(e),
            Ok(()) => Ok((points, run.steps())),
        }
    }
}

/// The initial covariance, symmetrised.
///
/// # Errors
///
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite entry, [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) if it is
/// not positive semi-definite.
fn initial_covariance(cov0: Matrix2<f64>) -> Result<Matrix2<f64>> {
    let (a, b, d) = (
        cov0[(0, 0)],
        0.5 * (cov0[(0, 1)] + cov0[(1, 0)]),
        cov0[(1, 1)],
    );
    for (name, v) in [("cov0[0][0]", a), ("cov0[0][1]", b), ("cov0[1][1]", d)] {
        check::finite(name, v)?;
    }
    if a < 0.0 || d < 0.0 || a * d - b * b < -1e-12 * (a * d).max(f64::MIN_POSITIVE) {
        return Err(Error::Run(RunError::SingularCovariance {
            s11: a,
            s12: b,
            s22: d,
        }));
    }
    Ok(Matrix2::new(a, b, b, d))
}

/// The output times of [`Gaussian::solve`] (non-decreasing, `>= t0`) as a [`TimeGrid`]
/// of `t0` and the distinct later times, with the grid index of each requested time.
///
/// # Errors
///
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`times`), [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) for a time before `t0`,
/// [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`times`, the index of the first decreasing time).
fn output_times(t0: f64, times: &[f64]) -> Result<(TimeGrid, Vec<usize>)> {
    let mut distinct = Vec::with_capacity(times.len() + 1);
    distinct.push(t0);
    let mut index = Vec::with_capacity(times.len());
    for (i, &t) in times.iter().enumerate() {
        check::finite("times", t)?;
        if t < t0 {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: t0,
                end: f64::INFINITY,
            }));
        }
        let last = distinct[distinct.len() - 1];
        if t < last {
            return Err(Error::Config(ConfigError::NotIncreasing {
                name: "times",
                index: i,
                value: t,
            }));
        }
        if t > last {
            distinct.push(t);
        }
        index.push(distinct.len() - 1);
    }
    Ok((TimeGrid::from_vec(distinct)?, index))
}

/// What a Gaussian solution follows along an RK4 run of its moment equations
/// ([`through`]).
trait Moments<const N: usize> {
    /// After each step from `(t0, x0)` to `(t1, x1)`.
    ///
    /// # Errors
    ///
    /// [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) if a moment the run does not step blows up.
    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>) -> Result<()> {
        let _ = (t0, x0, t1, x1);
        Ok(())
    }

    /// The solution at an output time `t` where the run's state is `x`.
    ///
    /// # Errors
    ///
    /// [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) for a covariance that is not finite.
    fn point(&self, t: f64, x: &State<N>) -> Result<GaussianPoint>;
}

/// Step `run` to every time of `grid` after its first (each landed on), `moments` seeing
/// every step; push the solution at each time to `points`.
fn through<S: System<N>, M: Moments<N>, const N: usize>(
    run: &mut Rk4Stepper<'_, S, N>,
    grid: &TimeGrid,
    moments: &mut M,
    points: &mut Vec<GaussianPoint>,
) -> Result<()> {
    for t in grid.iter().skip(1) {
        run.set_stop_time(t)?;
        loop {
            let (ta, xa) = (run.t(), *run.state());
            if run.step()? == StepOutcome::Finished {
                break;
            }
            moments.step(ta, &xa, run.t(), run.state())?;
        }
        points.push(moments.point(t, run.state())?);
    }
    Ok(())
}

/// [`GaussianForm::Thesis`] (and [`GaussianForm::OneStep`]) along the mean, the
/// deterministic-load response stepped by RK4 on the model itself: after each step, the
/// coefficients frozen at its mid time and mid mean (Eqs. 4.15–4.18) and the covariance
/// propagated exactly over it, `P ← Φ P Φᵀ + Q` ([`transition`]).
struct Frozen<'a, S> {
    sys: &'a S,
    r: f64,
    t0: f64,
    cov0: Matrix2<f64>,
    /// The span of [`GaussianForm::OneStep`] (`None` inside: since the start); `None`
    /// for the propagated covariance.
    one_step: Option<Option<f64>>,
    p: Matrix2<f64>,
    lin: Linearisation,
}

impl<S: Linearise> Moments<2> for Frozen<'_, S> {
    fn step(&mut self, t0: f64, mu0: &State<2>, t1: f64, mu1: &State<2>) -> Result<()> {
        let h = t1 - t0;
        let mid = 0.5 * (mu0 + mu1);
        self.lin = self.sys.linearise(t0 + 0.5 * h, mid[0], mid[1]);
        if self.one_step.is_none() {
            let tr = transition(self.lin.damping, self.lin.stiffness, self.r, h);
            let p = tr.phi * self.p * tr.phi.transpose() + tr.cov;
            self.p = 0.5 * (p + p.transpose());
            if !self.p.iter().all(|v| v.is_finite()) {
                return Err(Error::Run(RunError::NonFiniteState { time: t1 }));
            }
        }
        Ok(())
    }

    fn point(&self, t: f64, mu: &State<2>) -> Result<GaussianPoint> {
        let cov = match self.one_step {
            None => self.p,
            Some(span) => {
                let dt = span.unwrap_or(t - self.t0);
                let at = self.sys.linearise(t, mu[0], mu[1]);
                if dt > 0.0 {
                    transition(at.damping, at.stiffness, self.r, dt).cov
                } else {
                    self.cov0
                }
            }
        };
        if !cov.iter().all(|v| v.is_finite()) {
            return Err(Error::Run(RunError::NonFiniteState { time: t }));
        }
        Ok(GaussianPoint {
            t,
            mean: Vector2::new(mu[0], mu[1]),
            cov,
            lin: self.lin,
        })
    }
}

/// The moment equations of the Gaussian closure ([`GaussianForm::Statistical`]) as a
/// system on `y = (m1, m2, P11, P12, P22)`:
///
/// `ṁ1 = m2`, `ṁ2 = E[a]`, `Ṗ11 = 2 P12`, `Ṗ12 = P22 − λ_G2 P11 − λ_G1 P12`,
/// `Ṗ22 = −2 λ_G2 P12 − 2 λ_G1 P22 + r`,
///
/// the expectations from [`Linearise::equivalent`], the discontinuities the model's. The
/// linearisation of the last drift evaluation (the last stage of a step) is kept for the
/// report; a model without `equivalent` makes the drift NaN and is flagged.
#[derive(Debug)]
struct Closure<'a, S> {
    sys: &'a S,
    r: f64,
    lin: Cell<Linearisation>,
    unsupported: Cell<bool>,
}

impl<S: Linearise> System<5> for Closure<'_, S> {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["m1", "m2", "P11", "P12", "P22"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, t: f64, _c: &(), y: &State<5>, out: &mut State<5>) {
        let Some(eq) = self.sys.equivalent(t, &State::<2>::new(y[0], y[1]), y[2]) else {
            self.unsupported.set(true);
            out.fill(f64::NAN);
            return;
        };
        let (c, k) = (eq.lin.damping, eq.lin.stiffness);
        out[0] = y[1];
        out[1] = eq.accel;
        out[2] = 2.0 * y[3];
        out[3] = y[4] - k * y[2] - c * y[3];
        out[4] = -2.0 * k * y[3] - 2.0 * c * y[4] + self.r;
        self.lin.set(eq.lin);
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.sys.next_discontinuity(t)
    }
    fn observe(&self, _t: f64, y: &State<5>, out: &mut [f64]) {
        out.copy_from_slice(y.as_slice());
    }
}

impl<S: Linearise> Moments<5> for &Closure<'_, S> {
    fn point(&self, t: f64, y: &State<5>) -> Result<GaussianPoint> {
        Ok(GaussianPoint {
            t,
            mean: Vector2::new(y[0], y[1]),
            cov: Matrix2::new(y[2], y[3], y[3], y[4]),
            lin: self.lin.get(),
        })
    }
}
