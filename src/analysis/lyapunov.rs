//! The largest Lyapunov exponent (Benettin's method, two trajectories or the variational
//! equation).

use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::integrate::{Rk4, Stepper};
use crate::limits::{DEFAULT_MAX_STEPS, MAX_SAMPLES};
use crate::system::{State, System};

/// How [`Benettin`] follows the growth of a perturbation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LyapunovMethod {
    /// Two trajectories, the reference and a perturbed one at a small finite separation.
    #[default]
    TwoTrajectory,
    /// The reference and a tangent vector `v`, `v̇ = J(t, x) v`, with the Jacobian–vector
    /// product by a central difference `[a(t, x + εv) − a(t, x − εv)] / (2ε)`,
    /// `ε = ∛ε_mach (1 + ‖x‖∞) / ‖v‖∞` (three drift evaluations per stage).
    Tangent,
}

/// The largest Lyapunov exponent of a deterministic system by Benettin's method with
/// periodic renormalisation (future work of Section 5.2.3).
///
/// # Method
///
/// After a transient `t_tr` (the reference alone), a perturbation of direction `u`
/// (`(1, …, 1)/√N`) starts beside the reference `x`: either a perturbed trajectory
/// `y = x + d0 u` ([`LyapunovMethod::TwoTrajectory`], the default) with
/// `d0 = s (1 + ‖x‖∞)`, `s` the relative separation (default `1e-8`), or a unit tangent
/// vector ([`LyapunovMethod::Tangent`]). Both are integrated with classical RK4 (step
/// `h`, steps landing on every known discontinuity of the system, stages one-sided there
/// as in [`Rk4`]) over intervals of length `τ`. At the end of interval `k` the growth
/// `g_k = d_k / d0` of the separation (Euclidean norm) is recorded and the perturbation is
/// renormalised to its initial size, `d0` recomputed from the current `‖x‖∞`. After
/// `K = round(T/τ)` intervals
///
/// `λ₁ ≈ (1 / (K τ)) Σ_k ln g_k`.
///
/// The running estimate after each interval is the convergence history. The error is of
/// order `1/(K τ)` (the transient of the direction and the bounded oscillation of the
/// norm within an orbit) plus the RK4 error of the flow, `O(h⁴)`. Making `d0` relative to
/// `‖x‖∞` keeps the perturbation resolvable when the reference itself grows (an unstable
/// linear system). The Euclidean norm does not change the limit, but rescale the state
/// if components differ by orders of magnitude (δ in m, δ̇ in m/s), so that the
/// perturbation is small in every component. The norm is evaluated scaled by the largest
/// component (`‖d‖ = ‖d‖∞ ‖d / ‖d‖∞‖`), so that it does not overflow before the state
/// does: an unstable system can be followed until its reference trajectory itself
/// leaves the `f64` range, which is then reported as [`RunError::NonFiniteState`](crate::RunError::NonFiniteState).
///
/// # Step budget
///
/// The RK4 steps of the reference (transient and averaging time) are limited to
/// [`Benettin::max_steps`] (default [`DEFAULT_MAX_STEPS`]): a request that needs more
/// nominal steps is refused before any step ([`RunError::TooManySteps`](crate::RunError::TooManySteps)), and so is one with
/// more than [`MAX_SAMPLES`] renormalisation intervals ([`ConfigError::TooLarge`](crate::ConfigError::TooLarge)).
///
/// # Example
///
/// A damped linear oscillator `ẍ + c ẋ + k x = 0` (underdamped) has `λ₁ = −c/2`:
///
/// ```
/// use geardyn::analysis::{Benettin, LyapunovMethod};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Oscillator { c: f64, k: f64 }
/// impl System<2> for Oscillator {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -self.c * x[1] - self.k * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
///
/// let sys = Oscillator { c: 0.4, k: 9.0 };
/// let x0 = State::<2>::new(1.0, 0.0);
/// let est = Benettin::new(0.01, 1.0, 500.0)?.estimate(&sys, 0.0, x0)?;
/// assert!((est.exponent() + 0.2).abs() < 1e-2);
/// assert_eq!(est.history().len(), 500);
/// let tangent = Benettin::new(0.01, 1.0, 500.0)?.method(LyapunovMethod::Tangent).estimate(&sys, 0.0, x0)?;
/// assert!((tangent.exponent() - est.exponent()).abs() < 1e-6);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Benettin {
    step: f64,
    interval: f64,
    duration: f64,
    transient: f64,
    separation: f64,
    method: LyapunovMethod,
    max_steps: usize,
}

/// Result of [`Benettin::estimate`].
///
/// With the `serde` feature an estimate serialises as `{"exponent": λ, "history": [[t,
/// λ(t)], ...]}` and is read back only if the history is non-empty, its times finite and
/// strictly increasing, its estimates finite, and the exponent its last estimate.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct LyapunovEstimate {
    exponent: f64,
    history: Vec<(f64, f64)>,
}

impl LyapunovEstimate {
    /// The estimate of the largest exponent (1/time unit).
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    /// The running estimate after each renormalisation: `(t, λ(t))`.
    pub fn history(&self) -> &[(f64, f64)] {
        &self.history
    }
}

#[cfg(feature = "serde")]
impl LyapunovEstimate {
    /// The invariants of an estimate [`Benettin::estimate`] returns (checked on reading).
    fn validate(&self) -> Result<()> {
        let (times, values): (Vec<f64>, Vec<f64>) = self.history.iter().copied().unzip();
        check::times("history times", &times)?;
        check::samples("history estimates", &values)?;
        let last = values[values.len() - 1];
        if self.exponent.to_bits() != last.to_bits() {
            return Err(Error::Data(crate::error::DataError::NotLastEstimate {
                estimate: self.exponent,
                last,
            }));
        }
        Ok(())
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(LyapunovEstimate, "Lyapunov estimate");

impl Benettin {
    /// RK4 step `h > 0`, renormalisation interval `τ >= h`, averaging time `T >= τ`; no
    /// transient, two trajectories at the default relative separation `1e-8`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`step`, `interval`, `duration`),
    /// [`ConfigError::StepLargerThanHorizon`](crate::ConfigError::StepLargerThanHorizon) if `h > τ` or `τ > T`.
    pub fn new(step: f64, interval: f64, duration: f64) -> Result<Self> {
        check::positive("step", step)?;
        check::positive("interval", interval)?;
        check::positive("duration", duration)?;
        if step > interval {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step,
                horizon: interval,
                what: "the renormalisation interval",
            }));
        }
        if interval > duration {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step: interval,
                horizon: duration,
                what: "the averaging time",
            }));
        }
        Ok(Self {
            step,
            interval,
            duration,
            transient: 0.0,
            separation: 1e-8,
            method: LyapunovMethod::TwoTrajectory,
            max_steps: DEFAULT_MAX_STEPS,
        })
    }
    /// The budget of RK4 steps of the reference trajectory (`>= 1`; default
    /// [`DEFAULT_MAX_STEPS`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }
    /// Integrate the reference alone for `transient >= 0` first.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`transient`).
    pub fn transient(self, transient: f64) -> Result<Self> {
        check::non_negative("transient", transient)?;
        Ok(Self { transient, ..self })
    }
    /// The relative separation `s > 0` of the two trajectories:
    /// `d0 = s (1 + ‖x‖∞)` at every renormalisation.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`separation`).
    pub fn separation(self, s: f64) -> Result<Self> {
        check::positive("separation", s)?;
        Ok(Self {
            separation: s,
            ..self
        })
    }
    /// The method.
    pub fn method(self, method: LyapunovMethod) -> Self {
        Self { method, ..self }
    }
    /// Number of renormalisation intervals, `max(1, round(T/τ))` (at most 10¹²).
    pub fn intervals(&self) -> usize {
        let k = (self.duration / self.interval).round();
        if k >= 1e12 {
            1_000_000_000_000
        } else if k >= 1.0 {
            k as usize
        } else {
            1
        }
    }

    /// Estimate the largest exponent from `(t0, x0)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`t0`, `x0`), [`RunError::TooManySteps`](crate::RunError::TooManySteps) /
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`intervals`) for a request beyond the step budget or the sample
    /// limit (before any step), [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) if a trajectory becomes
    /// non-finite (the reference, or the perturbed one, left the `f64` range),
    /// [`RunError::StepSizeTooSmall`](crate::RunError::StepSizeTooSmall) if a step no longer advances time,
    /// [`RunError::TrajectoriesMerged`](crate::RunError::TrajectoriesMerged) if the separation vanishes
    /// (the two trajectories merged: increase the separation).
    pub fn estimate<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
    ) -> Result<LyapunovEstimate> {
        check::finite("t0", t0)?;
        check::states("x0", &[x0])?;
        let k_total = check::size("intervals", self.intervals(), MAX_SAMPLES)?;
        let span = self.transient + k_total as f64 * self.interval;
        check::step_budget(span, self.step, self.max_steps, t0 + span)?;
        let mut x = x0;
        let mut t = t0;
        if self.transient > 0.0 {
            let t1 = t0 + self.transient;
            let h = Rk4::new(self.step.min(self.transient))?.max_steps(self.max_steps)?;
            x = *h.solve_to_grid(system, x, &[t0, t1])?.last().unwrap_or(&x);
            t = t1;
        }
        let u = State::<N>::repeat(1.0 / (N.max(1) as f64).sqrt());
        let mut history = Vec::with_capacity(k_total.min(1 << 20));
        let mut sum_log = 0.0;
        let start = t;
        let end = start + k_total as f64 * self.interval;
        let rk4 = Rk4::new(self.step)?.max_steps(self.max_steps)?;
        let mut reference = rk4.stepper(system, start, x, end)?;
        match self.method {
            LyapunovMethod::TwoTrajectory => {
                // the perturbed trajectory: its steps do not count against the budget
                let free = rk4.max_steps(usize::MAX)?;
                let mut perturbed = free.stepper(system, start, x, end)?;
                let mut v = u; // the unit direction of y − x
                for k in 1..=k_total {
                    let t_next = start + k as f64 * self.interval;
                    let d0 = self.separation * (1.0 + reference.state().amax());
                    *perturbed.state_mut() = reference.state() + v * d0;
                    reference.advance_to(t_next)?;
                    perturbed.advance_to(t_next)?;
                    let diff = perturbed.state() - reference.state();
                    let d = scaled_norm(&diff);
                    if !(d > 0.0) {
                        return Err(Error::Run(RunError::TrajectoriesMerged { time: t_next }));
                    }
                    v = diff / d;
                    sum_log += (d / d0).ln();
                    history.push((t_next, sum_log / (t_next - start)));
                }
            }
            LyapunovMethod::Tangent => {
                let mut run = reference.with_tangent(u)?;
                for k in 1..=k_total {
                    let t_next = start + k as f64 * self.interval;
                    run.advance_to(t_next)?;
                    let d = run.tangent().map_or(f64::NAN, scaled_norm);
                    if !(d > 0.0 && d.is_finite()) {
                        return Err(Error::Run(RunError::TangentDegenerate {
                            time: t_next,
                            norm: d,
                        }));
                    }
                    if let Some(v) = run.tangent_mut() {
                        *v /= d;
                    }
                    sum_log += d.ln();
                    history.push((t_next, sum_log / (t_next - start)));
                }
            }
        }
        let exponent = history.last().map_or(f64::NAN, |h| h.1);
        Ok(LyapunovEstimate { exponent, history })
    }
}

/// The Euclidean norm, scaled by the largest component when that lies outside
/// `[1e-150, 1e150]`, so that it neither overflows beyond `1e154` nor underflows
/// (`nalgebra`'s `norm` squares the components first); 0 for a zero vector, non-finite
/// only for a non-finite component.
#[inline]
fn scaled_norm<const N: usize>(v: &State<N>) -> f64 {
    let m = v.amax();
    if (1e-150..=1e150).contains(&m) {
        v.norm()
    } else if m > 0.0 && m.is_finite() {
        m * (v / m).norm()
    } else {
        m
    }
}
