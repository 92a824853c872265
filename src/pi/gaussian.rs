use crate::error::{ConfigError, RunError};
use nalgebra::{Matrix2, Vector2};

use super::normal::BivariateNormal;
use super::{flow, transition};
use crate::error::{check, Error, Result};
use crate::system::{Equivalent, Linearisation, Linearise, State};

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianPoint {
    t: f64,
    mean: Vector2<f64>,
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
#[derive(Debug, Clone, PartialEq)]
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
        for (i, &t) in times.iter().enumerate() {
            check::finite("times", t)?;
            if t < t0 {
                return Err(Error::Config(ConfigError::TimeOutOfRange {
                    time: t,
                    start: t0,
                    end: f64::INFINITY,
                }));
            }
            if i > 0 && t < times[i - 1] {
                return Err(Error::Config(ConfigError::NotIncreasing {
                    name: "times",
                    index: i,
                    value: t,
                }));
            }
        }
        if let Some(&last) = times.last() {
            check::step_budget(last - t0, self.step, self.max_steps, last)?;
        }
        if self.form == GaussianForm::Statistical {
            return self.solve_statistical(sys, t0, mean0, [a, b, d], r, times);
        }
        let one_step = match self.form {
            GaussianForm::OneStep(OneStepSpan::Fixed(dt)) => {
                Some(Some(check::positive("one-step span", dt)?))
            }
            GaussianForm::OneStep(OneStepSpan::SinceStart) => Some(None),
            _ => None,
        };
        let mut mu = mean0;
        let mut p = Matrix2::new(a, b, b, d);
        let mut lin = sys.linearise(t0, mu[0], mu[1]);
        let mut t = t0;
        let mut steps = 0;
        let mut points = Vec::with_capacity(times.len());
        for &target in times {
            while t < target {
                let merge = 1e-12 * self.step + 16.0 * f64::EPSILON * t.abs();
                let mut t_next = (t + self.step).min(target);
                if let Some(disc) = sys.next_discontinuity(t) {
                    if disc > t && disc < t_next {
                        t_next = disc;
                    }
                }
                if target - t_next <= merge {
                    t_next = target;
                }
                self.count_step(t, t_next, &mut steps)?;
                let h = t_next - t;
                let mu_new = flow(sys, t, t_next, mu, h, &[]);
                let mid = 0.5 * (mu + mu_new);
                lin = sys.linearise(t + 0.5 * h, mid[0], mid[1]);
                if one_step.is_none() {
                    let tr = transition(lin.damping, lin.stiffness, r, h);
                    p = tr.phi * p * tr.phi.transpose() + tr.cov;
                    p = 0.5 * (p + p.transpose());
                }
                mu = mu_new;
                t = t_next;
                if !(mu.iter().all(|v| v.is_finite()) && p.iter().all(|v| v.is_finite())) {
                    return Err(Error::Run(RunError::NonFiniteState { time: t }));
                }
            }
            let cov = match one_step {
                None => p,
                Some(span) => {
                    let dt = span.unwrap_or(target - t0);
                    let at = sys.linearise(target, mu[0], mu[1]);
                    if dt > 0.0 {
                        transition(at.damping, at.stiffness, r, dt).cov
                    } else {
                        Matrix2::new(a, b, b, d)
                    }
                }
            };
            if !cov.iter().all(|v| v.is_finite()) {
                return Err(Error::Run(RunError::NonFiniteState { time: target }));
            }
            points.push(GaussianPoint {
                t: target,
                mean: Vector2::new(mu[0], mu[1]),
                cov,
                lin,
            });
        }
        Ok(GaussianSolution { points, steps })
    }
}

/// The right-hand side of the Gaussian closure: `y = (m1, m2, P11, P12, P22)`.
fn closure_rhs<S: Linearise>(
    sys: &S,
    r: f64,
    t: f64,
    y: &[f64; 5],
) -> Option<([f64; 5], Equivalent)> {
    let eq = sys.equivalent(t, &State::<2>::new(y[0], y[1]), y[2])?;
    let (c, k) = (eq.lin.damping, eq.lin.stiffness);
    Some((
        [
            y[1],
            eq.accel,
            2.0 * y[3],
            y[4] - k * y[2] - c * y[3],
            -2.0 * k * y[3] - 2.0 * c * y[4] + r,
        ],
        eq,
    ))
}

impl Gaussian {
    /// Count a step from `t` to `t_next` against the budget; a step that does not advance
    /// the time is an error (it would never end).
    #[inline]
    fn count_step(&self, t: f64, t_next: f64, steps: &mut usize) -> Result<()> {
        if !(t_next > t) {
            return Err(Error::Run(RunError::StepSizeTooSmall {
                time: t,
                step: self.step,
            }));
        }
        if *steps >= self.max_steps {
            return Err(Error::Run(RunError::TooManySteps {
                time: t,
                max_steps: self.max_steps,
            }));
        }
        *steps += 1;
        Ok(())
    }

    fn solve_statistical<S: Linearise>(
        &self,
        sys: &S,
        t0: f64,
        mean0: State<2>,
        cov0: [f64; 3],
        r: f64,
        times: &[f64],
    ) -> Result<GaussianSolution> {
        let unsupported = Error::Config(ConfigError::NotSupported {
            method: "statistical linearisation",
            reason: "the model's Linearise::equivalent returns None; implement it or use GaussianForm::Thesis",
        });
        let mut y = [mean0[0], mean0[1], cov0[0], cov0[1], cov0[2]];
        let mut lin = match sys.equivalent(t0, &mean0, cov0[0]) {
            Some(eq) => eq.lin,
            None => return Err(unsupported),
        };
        let mut t = t0;
        let mut steps = 0;
        let mut points = Vec::with_capacity(times.len());
        let add = |y: &[f64; 5], k: &[f64; 5], h: f64| -> [f64; 5] {
            core::array::from_fn(|i| y[i] + h * k[i])
        };
        for &target in times {
            while t < target {
                let merge = 1e-12 * self.step + 16.0 * f64::EPSILON * t.abs();
                let mut t_next = (t + self.step).min(target);
                if let Some(disc) = sys.next_discontinuity(t) {
                    if disc > t && disc < t_next {
                        t_next = disc;
                    }
                }
                if target - t_next <= merge {
                    t_next = target;
                }
                self.count_step(t, t_next, &mut steps)?;
                let h = t_next - t;
                // Stages a few ulp inside the smooth piece [t, t_next].
                let nudge = (8.0 * f64::EPSILON * t.abs().max(t_next.abs())).min(0.25 * h);
                let clampt = |s: f64| s.clamp(t + nudge, t_next - nudge);
                let stage = |s: f64, y: &[f64; 5]| closure_rhs(sys, r, clampt(s), y);
                let Some((k1, _)) = stage(t, &y) else {
                    return Err(unsupported);
                };
                let Some((k2, _)) = stage(t + 0.5 * h, &add(&y, &k1, 0.5 * h)) else {
                    return Err(unsupported);
                };
                let Some((k3, _)) = stage(t + 0.5 * h, &add(&y, &k2, 0.5 * h)) else {
                    return Err(unsupported);
                };
                let Some((k4, eq)) = stage(t_next, &add(&y, &k3, h)) else {
                    return Err(unsupported);
                };
                for i in 0..5 {
                    y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
                lin = eq.lin;
                t = t_next;
                if !y.iter().all(|v| v.is_finite()) {
                    return Err(Error::Run(RunError::NonFiniteState { time: t }));
                }
            }
            points.push(GaussianPoint {
                t: target,
                mean: Vector2::new(y[0], y[1]),
                cov: Matrix2::new(y[2], y[3], y[3], y[4]),
                lin,
            });
        }
        Ok(GaussianSolution { points, steps })
    }
}
