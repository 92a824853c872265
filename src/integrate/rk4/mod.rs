use crate::check::{self, finite, positive};
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::limits::DEFAULT_MAX_STEPS;
use crate::system::{State, System};

use super::{
    all_finite, check_fixed_steps, check_recorded_samples, first_non_finite, merge_distance, Clock,
    Landing, StepOutcome, Stepper, TimeGrid, Trajectory,
};

mod kernel;
#[cfg(test)]
mod tests;

use kernel::*;

/// Classical fixed-step fourth-order Runge–Kutta. Steps are shortened to land exactly on
/// every known discontinuity of the system and on every requested output time.
///
/// Each step of [`Rk4::solve`] and [`Rk4::solve_to_grid`] goes from `t` to the earliest of
/// `t + h`, the next discontinuity after `t` (see
/// [`System::next_discontinuity`]) and the next output time (or the end). A step that
/// would leave a remainder shorter than the crate's merge distance `1e-12 h + 4 ε |t|`
/// ([`Clock`]) before such a target is stretched to land on it, so no sliver steps
/// appear. The time-only coefficients are
/// computed once per distinct stage time (three times per step).
///
/// # Step budget
///
/// A run stops with [`RunError::TooManySteps`](crate::RunError::TooManySteps) after [`Rk4::max_steps`] steps (default
/// [`DEFAULT_MAX_STEPS`]); one whose span alone needs more nominal steps is refused
/// before the first step. [`Rk4::solve`] records every step and so also refuses more than
/// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) samples; [`Rk4::solve_to_grid`] keeps only the grid's.
///
/// # Contact kinks
///
/// The steps land on the known discontinuities of the system (stiffness switches), which
/// are times, but not on the state-dependent kinks of the vector field — the contact
/// points `|x| = b` of a backlash. A step across a kink has a local error of order
/// `h²` instead of `h⁵`, so on an impacting orbit the error does not fall as `h⁴`: it
/// falls irregularly, depending on where the crossings fall within the steps. Measured on
/// a forced backlash oscillator with 31 contacts (`tests/integrate.rs`,
/// `rk4_order_drops_across_contact_kinks`): orders 2.35, 1.34, 2.46, 2.62 per halving of
/// `h` from 0.02 to 0.00125 (2.1 fitted), against 3.94 without backlash. For an error that
/// falls with the tolerance on such orbits use [`crate::integrate::DormandPrince`] with
/// [`crate::integrate::Threshold::backlash`] events, which locate every contact and
/// restart the step there (`docs/schemes.md`).
///
/// # Example
///
/// ```
/// use geardyn::integrate::Rk4;
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Oscillator { c: f64, k: f64 }
///
/// impl System<2> for Oscillator {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -self.c * x[1] - self.k * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out[0] = x[0];
///         out[1] = x[1];
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// let sys = Oscillator { c: 0.0, k: 1.0 };
/// let rk4 = Rk4::new(0.01)?;
/// let path = rk4.solve(&sys, 0.0, State::<2>::new(1.0, 0.0), 1.0)?;
/// assert_eq!(path.len(), 101);
/// assert_eq!(*path.t.last().unwrap(), 1.0);
/// assert!((path.x[100][0] - 1.0_f64.cos()).abs() < 1e-9);
///
/// // Output on a grid that is not a multiple of the step: the steps land on it.
/// let xs = rk4.solve_to_grid(&sys, State::<2>::new(1.0, 0.0), &[0.0, 0.123, 0.5])?;
/// assert!((xs[1][0] - 0.123_f64.cos()).abs() < 1e-10);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    step: f64,
    land_on_discontinuities: bool,
    equal_steps: bool,
    max_steps: usize,
}

impl Rk4 {
    /// Nominal step `h > 0`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) if `step` is NaN or infinite, [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) if it is
    /// zero or negative.
    pub fn new(step: f64) -> Result<Self> {
        positive("step", step)?;
        Ok(Self {
            step,
            land_on_discontinuities: true,
            equal_steps: false,
            max_steps: DEFAULT_MAX_STEPS,
        })
    }

    /// The step budget of one call of [`Rk4::solve`] or [`Rk4::solve_to_grid`] (`>= 1`;
    /// default [`DEFAULT_MAX_STEPS`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }

    /// The step budget.
    pub fn step_budget(&self) -> usize {
        self.max_steps
    }

    /// Step blindly across discontinuities (to show what landing on them buys).
    pub fn ignoring_discontinuities(self) -> Self {
        Self {
            land_on_discontinuities: false,
            ..self
        }
    }

    /// The nominal step.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// Whether the drivers land on the system's known discontinuities (the default).
    pub fn lands_on_discontinuities(&self) -> bool {
        self.land_on_discontinuities
    }

    /// Divide every smooth piece of a run into equal steps: a piece from `a` (the start, a
    /// discontinuity or a time landed on) to `b` (the next discontinuity, the stop time or
    /// the time of [`Stepper::advance_to`], whichever comes first) is crossed in
    /// `n = ⌈|b − a| / h⌉` steps of exactly `(b − a) / n`, ending at `a + i (b − a) / n`
    /// and, the last, on `b`. The default instead takes steps of `h` and shortens the
    /// last one before `b`.
    ///
    /// This is how path integration follows its characteristics (`crate::pi`): the
    /// sub-steps of a step never shrink to a sliver before a switch, and the step count
    /// depends only on the lengths of the pieces.
    ///
    /// ```
    /// use geardyn::integrate::{Rk4, Stepper};
    /// use geardyn::system::{State, System};
    ///
    /// #[derive(Debug)]
    /// struct Drift;
    /// impl System<1> for Drift {
    ///     type Coeffs = ();
    ///     const OBSERVABLES: &'static [&'static str] = &["x"];
    ///     fn coeffs(&self, _t: f64) {}
    ///     fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
    ///         out[0] = 1.0;
    ///     }
    ///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
    ///         out[0] = x[0];
    ///     }
    /// }
    ///
    /// # fn main() -> geardyn::Result<()> {
    /// // 1 in steps of at most 0.4: three steps of 1/3 (not 0.4, 0.4, 0.2).
    /// let run = Rk4::new(0.4)?.equal_steps().stepper(&Drift, 0.0, State::<1>::zeros(), 1.0)?;
    /// let path = run.solve()?;
    /// assert_eq!(path.t, vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
    /// # Ok(())
    /// # }
    /// ```
    pub fn equal_steps(self) -> Self {
        Self {
            equal_steps: true,
            ..self
        }
    }

    /// Whether every smooth piece is crossed in equal steps ([`Rk4::equal_steps`]).
    pub fn takes_equal_steps(&self) -> bool {
        self.equal_steps
    }

    /// One RK4 step of size `h` from `(t, x)`, in place. No checks, no discontinuity
    /// handling: the stages are evaluated at `t`, `t + h/2` (twice) and `t + h`.
    #[inline]
    pub fn step<S: System<N>, const N: usize>(&self, system: &S, t: f64, h: f64, x: &mut State<N>) {
        raw_step(system, t, t, h, t + h, x);
    }

    /// A stepper from `(t0, x0)` toward `t_end`, forward (`t_end > t0`) or backward in
    /// time (`t_end < t0`, steps of `−h`); see [`Stepper`].
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite `t0`, `t_end` or `x0`, [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval)
    /// for `t_end = t0`, [`ConfigError::StepLargerThanHorizon`](crate::ConfigError::StepLargerThanHorizon) if `h > |t_end − t0|`,
    /// [`RunError::TooManySteps`](crate::RunError::TooManySteps) if the span needs more nominal steps than the budget (or,
    /// backward, holds more discontinuities).
    pub fn stepper<'a, S: System<N>, const N: usize>(
        &self,
        system: &'a S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
    ) -> Result<Rk4Stepper<'a, S, N>> {
        finite("start", t0)?;
        finite("end", t_end)?;
        if t0 == t_end {
            return Err(Error::Config(ConfigError::EmptyInterval {
                start: t0,
                end: t_end,
            }));
        }
        check_state(&x0)?;
        let span = (t_end - t0).abs();
        self.check_steps(span, t_end, "the interval t_end − t0")?;
        self.make(system, t0, x0, t_end)
    }

    /// The stepper, inputs checked.
    fn make<'a, S: System<N>, const N: usize>(
        &self,
        system: &'a S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
    ) -> Result<Rk4Stepper<'a, S, N>> {
        let forward = t_end > t0;
        let clock = if self.land_on_discontinuities {
            let merge = merge_distance(self.step, t0, t_end);
            Clock::new(system, t0, t_end, merge, self.max_steps)?
        } else {
            Clock::disabled(forward)
        };
        Ok(Rk4Stepper {
            rk4: *self,
            system,
            t: t0,
            x: x0,
            t_end,
            dir: if forward { 1.0 } else { -1.0 },
            clock,
            anchor: t0,
            n: 0.0,
            piece: Piece::default(),
            steps: 0,
            tangent: None,
            stages: None,
        })
    }

    /// Integrate from `(t0, x0)` to `t1`, recording `t0` and every step end (including the
    /// steps that end on a discontinuity): [`Stepper::solve`] of the stepper from `(t0, x0)`
    /// after the checks below. The last sample is at `t1` exactly.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad interval,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`x0`) for a non-finite initial state,
    /// [`ConfigError::StepLargerThanHorizon`](crate::ConfigError::StepLargerThanHorizon) if `h > t1 − t0`, [`RunError::TooManySteps`](crate::RunError::TooManySteps) if the
    /// span needs more nominal steps than the budget (before any step) or the budget is
    /// spent, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`samples`) for more than [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) recorded
    /// samples, [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) (with the step end time) if the state becomes
    /// NaN or infinite, [`RunError::StepSizeTooSmall`](crate::RunError::StepSizeTooSmall) if `t + h` no longer advances `t`.
    /// (A backward run is made with [`Rk4::stepper`].)
    pub fn solve<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        t1: f64,
    ) -> Result<Trajectory<N>> {
        crate::check::interval(t0, t1)?;
        check_state(&x0)?;
        self.check_steps(t1 - t0, t1, "the interval t1 − t0")?;
        check_recorded_samples(self.step, t1 - t0)?;
        self.make(system, t0, x0, t1)?.solve()
    }

    /// The states at the times of `grid` ([`TimeGrid`] contract; `grid[0]` is the start
    /// time, where the state is `x0`): [`Stepper::solve_to_grid`] of the stepper from
    /// `(grid[0], x0)`.
    ///
    /// The steps land exactly on every grid time; after a grid time the next step again
    /// has the nominal length (unless a discontinuity or the next grid time is closer).
    /// A grid of one time returns `[x0]`.
    ///
    /// # Errors
    ///
    /// Those of [`TimeGrid::check`], [`ConfigError::StepLargerThanHorizon`](crate::ConfigError::StepLargerThanHorizon) if `h` exceeds the
    /// grid's span, and the errors of [`Rk4::solve`] (the sample limit apart).
    pub fn solve_to_grid<S: System<N>, G: AsRef<[f64]> + ?Sized, const N: usize>(
        &self,
        system: &S,
        x0: State<N>,
        grid: &G,
    ) -> Result<Vec<State<N>>> {
        let grid = grid.as_ref();
        TimeGrid::check(grid)?;
        check_state(&x0)?;
        let t0 = grid[0];
        let t_last = grid[grid.len() - 1];
        if grid.len() == 1 {
            return Ok(vec![x0]);
        }
        self.check_steps(t_last - t0, t_last, "the span of the grid")?;
        self.make(system, t0, x0, t_last)?.solve_to_grid(grid)
    }

    fn check_steps(&self, span: f64, end: f64, what: &'static str) -> Result<()> {
        check_fixed_steps(self.step, span, self.max_steps, end, what)
    }
}

/// A run of [`Rk4`] from `(t0, x0)` toward a stop time, forward or backward in time
/// (made by [`Rk4::stepper`]; the contract is [`Stepper`]).
///
/// Step ends are `anchor ± n h` (one rounding each, no drift from summing steps); the
/// anchor moves to every discontinuity and every target landed on. Steps are shortened
/// to land on the discontinuities the [`Clock`] reports, on the stop time and on the
/// times of [`Stepper::advance_to`]. With [`Rk4::equal_steps`] every piece between two
/// such times is crossed in equal steps instead.
///
/// [`Rk4Stepper::stages`] shows the last step at its stage times (start, RK4 midpoint,
/// end), for quadratures along the path by Simpson's rule.
#[derive(Debug)]
pub struct Rk4Stepper<'a, S, const N: usize> {
    rk4: Rk4,
    system: &'a S,
    t: f64,
    x: State<N>,
    t_end: f64,
    /// `+1` forward, `−1` backward.
    dir: f64,
    clock: Clock,
    anchor: f64,
    n: f64,
    /// The piece being crossed ([`Rk4::equal_steps`]).
    piece: Piece,
    steps: usize,
    /// The tangent vector of the variational equation, if followed.
    tangent: Option<State<N>>,
    /// The last step at its stage times.
    stages: Option<Rk4Stages<N>>,
}

/// A smooth piece crossed in equal steps ([`Rk4::equal_steps`]): its end, its number of
/// steps and their (signed) length.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    end: f64,
    count: f64,
    h: f64,
}

impl Default for Piece {
    fn default() -> Self {
        Self {
            end: f64::NAN,
            count: 0.0,
            h: 0.0,
        }
    }
}

impl<S, const N: usize> Clone for Rk4Stepper<'_, S, N> {
    fn clone(&self) -> Self {
        Self {
            rk4: self.rk4,
            system: self.system,
            t: self.t,
            x: self.x,
            t_end: self.t_end,
            dir: self.dir,
            clock: self.clock.clone(),
            anchor: self.anchor,
            n: self.n,
            piece: self.piece,
            steps: self.steps,
            tangent: self.tangent,
            stages: self.stages,
        }
    }

    /// Reuses the clock's allocation: a run restarted from a template many times
    /// (`template.clone_from`) does not allocate.
    fn clone_from(&mut self, source: &Self) {
        self.rk4 = source.rk4;
        self.system = source.system;
        self.t = source.t;
        self.x = source.x;
        self.t_end = source.t_end;
        self.dir = source.dir;
        self.clock.clone_from(&source.clock);
        self.anchor = source.anchor;
        self.n = source.n;
        self.piece = source.piece;
        self.steps = source.steps;
        self.tangent = source.tangent;
        self.stages = source.stages;
    }
}

/// One step of an [`Rk4Stepper`] seen at its stage times ([`Rk4Stepper::stages`]).
///
/// RK4 evaluates its first stage at the start `(t₀, x₀)`, its second and third at the
/// mid time `t₀ + h/2` — the third at `x_m = x₀ + (h/2) k₂`, the method's estimate of the
/// state there — and its last at the end. With the end state `x₁` that gives Simpson's
/// rule for an integral along the path, `∫ g(s, x(s)) ds ≈ h/6 (g(t₀, x₀) + 4 g(t_m, x_m)
/// + g(t₁, x₁))` ([`Rk4Stages::simpson`]), at no extra drift evaluation. `x_m` is only a
/// second-order estimate of `x(t_m)` (local error `O(h³)`), so the rule is exact for a `g`
/// that does not depend on the state and converges at second order in `h` for one that
/// does: on `ẋ = −x` below the error is `(h²/12) ∫ x ds` to leading order, 7.2e-6 at
/// `h = 0.01`.
///
/// ```
/// use geardyn::integrate::{Rk4, StepOutcome, Stepper};
/// use geardyn::system::{State, System};
///
/// /// `ẋ = −x`.
/// #[derive(Debug)]
/// struct Decay;
/// impl System<1> for Decay {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
///         out[0] = -x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
///         out[0] = x[0];
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// // ∫₀² e^{−s} ds = 1 − e^{−2} along x(s) = e^{−s}.
/// let mut run = Rk4::new(0.01)?.stepper(&Decay, 0.0, State::<1>::new(1.0), 2.0)?;
/// let mut integral = 0.0;
/// while run.step()? != StepOutcome::Finished {
///     integral += run.stages().unwrap().simpson(|_, x| x[0]);
/// }
/// let exact = 1.0 - (-2.0f64).exp();
/// let leading = 0.01f64.powi(2) / 12.0 * exact; // (h²/12) ∫ x ds
/// assert!(((integral - exact) / leading - 1.0).abs() < 0.05);
/// // a g that does not depend on the state is integrated exactly
/// let mut run = Rk4::new(0.01)?.stepper(&Decay, 0.0, State::<1>::new(1.0), 2.0)?;
/// let mut t2 = 0.0;
/// while run.step()? != StepOutcome::Finished {
///     t2 += run.stages().unwrap().simpson(|t, _| t * t);
/// }
/// assert!((t2 - 8.0 / 3.0).abs() < 1e-12);
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Stages<const N: usize> {
    /// The step (negative backward in time).
    pub h: f64,
    /// The times of the first stage, the mid stages and the last stage: the step's start,
    /// `t₀ + h/2` and its end, the first and last nudged inside the step at a
    /// discontinuity ([`Clock::stage_ends`]).
    pub t: [f64; 3],
    /// The state at the start, the third stage's state `x₀ + (h/2) k₂` and the state at
    /// the end.
    pub x: [State<N>; 3],
}

impl<const N: usize> Rk4Stages<N> {
    /// Simpson's rule on the step, `h/6 (g(t₀, x₀) + 4 g(t_m, x_m) + g(t₁, x₁))` at the
    /// stage times and states (signed: negative for a step backward in time over a
    /// positive `g`).
    #[inline]
    pub fn simpson(&self, g: impl Fn(f64, &State<N>) -> f64) -> f64 {
        let [t0, tm, t1] = self.t;
        let [x0, xm, x1] = &self.x;
        self.h / 6.0 * (g(t0, x0) + 4.0 * g(tm, xm) + g(t1, x1))
    }
}

impl<S: System<N>, const N: usize> Rk4Stepper<'_, S, N> {
    /// Steps taken so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The integrator.
    pub fn rk4(&self) -> &Rk4 {
        &self.rk4
    }

    /// Also follow a tangent vector `v` (from `v0`) by the variational equation
    /// `v̇ = J(t, x) v`, `J` the Jacobian of the drift ([`System::jvp_into`]), stepped by the
    /// same RK4 stages as the state: the flow of the linearisation, as the Lyapunov
    /// exponent needs it.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`v0`) for a non-finite component.
    pub fn with_tangent(mut self, v0: State<N>) -> Result<Self> {
        if let Some(value) = first_non_finite(&v0) {
            return Err(Error::Config(ConfigError::NotFinite { name: "v0", value }));
        }
        self.tangent = Some(v0);
        Ok(self)
    }

    /// The tangent vector, if followed ([`Rk4Stepper::with_tangent`]).
    pub fn tangent(&self) -> Option<&State<N>> {
        self.tangent.as_ref()
    }

    /// The tangent vector, to change in place (renormalise it).
    pub fn tangent_mut(&mut self) -> Option<&mut State<N>> {
        self.tangent.as_mut()
    }

    /// The last step at its stage times ([`Rk4Stages`]); `None` before the first step.
    pub fn stages(&self) -> Option<&Rk4Stages<N>> {
        self.stages.as_ref()
    }

    /// The end of the next step of a run in equal steps ([`Rk4::equal_steps`]): the
    /// piece toward the next discontinuity `d` or `target` is planned when one starts
    /// (or the one planned no longer ends there).
    #[inline]
    fn equal_step_end(&mut self, target: f64, d: f64, merge: f64) -> f64 {
        let end = if self.dir * (target - d) <= merge {
            target
        } else {
            d
        };
        if self.n == 0.0 || self.n >= self.piece.count || end != self.piece.end {
            self.anchor = self.t;
            self.n = 0.0;
            let len = end - self.t;
            let count = (len.abs() / self.rk4.step).ceil().max(1.0);
            self.piece = Piece {
                end,
                count,
                h: len / count,
            };
        }
        if self.n + 1.0 >= self.piece.count {
            self.piece.end
        } else {
            self.anchor + (self.n + 1.0) * self.piece.h
        }
    }

    /// Whether `a` lies strictly before `b` in the direction of the run.
    #[inline]
    fn before(&self, a: f64, b: f64) -> bool {
        if self.dir > 0.0 {
            a < b
        } else {
            a > b
        }
    }

    /// Step until `target` (ahead of `t`, not past the stop time).
    fn advance(&mut self, target: f64) -> Result<()> {
        self.anchor = self.t;
        self.n = 0.0;
        while self.step_toward(target)? != StepOutcome::Finished {}
        Ok(())
    }

    /// One step toward `target`: nominal, or shortened to land on the next discontinuity or
    /// on `target`.
    #[inline]
    fn step_toward(&mut self, target: f64) -> Result<StepOutcome> {
        if !self.before(self.t, target) {
            return Ok(StepOutcome::Finished);
        }
        let h = self.rk4.step;
        let merge = merge_distance(h, self.t, target);
        let nominal = if self.rk4.equal_steps {
            self.equal_step_end(target, self.clock.next(), merge)
        } else {
            self.anchor + (self.n + 1.0) * (self.dir * h)
        };
        let Landing {
            end: t_next,
            switch: on_switch,
        } = self.clock.plan(nominal, target, merge);
        if !self.before(self.t, t_next) {
            return Err(Error::Run(RunError::StepSizeTooSmall {
                time: self.t,
                step: h,
            }));
        }
        if self.steps >= self.rk4.max_steps {
            return Err(Error::Run(RunError::TooManySteps {
                time: self.t,
                max_steps: self.rk4.max_steps,
            }));
        }
        self.steps += 1;
        let (t_first, t_last) = Clock::stage_ends(self.t, t_next, self.clock.at_start(), on_switch);
        let h = if self.rk4.equal_steps && t_next == nominal {
            self.piece.h
        } else {
            t_next - self.t
        };
        let x0 = self.x;
        let (mid, finite) = match self.tangent {
            None => {
                let mid = raw_step(self.system, self.t, t_first, h, t_last, &mut self.x);
                (mid, all_finite(&self.x))
            }
            Some(v) => {
                let mut xv = (self.x, v);
                let mid = raw_step_tangent(self.system, self.t, t_first, h, t_last, &mut xv);
                (self.x, self.tangent) = (xv.0, Some(xv.1));
                (mid.0, all_finite(&xv.0) && all_finite(&xv.1))
            }
        };
        self.stages = Some(Rk4Stages {
            h,
            t: [t_first, self.t + 0.5 * h, t_last],
            x: [x0, mid, self.x],
        });
        self.t = t_next;
        if !finite {
            return Err(Error::Run(RunError::NonFiniteState { time: t_next }));
        }
        if on_switch {
            self.clock.landed(self.system, t_next, merge);
            self.anchor = t_next;
            self.n = 0.0;
            Ok(StepOutcome::Discontinuity)
        } else {
            self.clock.left();
            if t_next == target {
                self.anchor = t_next;
                self.n = 0.0;
            } else {
                self.n += 1.0;
            }
            Ok(StepOutcome::Step)
        }
    }
}

impl<S: System<N>, const N: usize> Stepper<N> for Rk4Stepper<'_, S, N> {
    fn t(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &State<N> {
        &self.x
    }

    fn state_mut(&mut self) -> &mut State<N> {
        &mut self.x
    }

    fn stop_time(&self) -> f64 {
        self.t_end
    }

    fn set_stop_time(&mut self, t: f64) -> Result<()> {
        if !t.is_finite() || self.before(t, self.t) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.t,
                end: self.t_end,
            }));
        }
        if self.dir < 0.0 && self.clock.is_enabled() && t < self.t_end {
            // backward past the discontinuities collected so far: collect afresh
            let merge = merge_distance(self.rk4.step, self.t, t);
            let at_start = self.clock.at_start();
            self.clock = Clock::new(self.system, self.t, t, merge, self.rk4.max_steps)?;
            if !at_start {
                self.clock.left();
            }
        }
        self.t_end = t;
        Ok(())
    }

    fn is_finished(&self) -> bool {
        !self.before(self.t, self.t_end)
    }

    fn step(&mut self) -> Result<StepOutcome> {
        self.step_toward(self.t_end)
    }

    fn advance_to(&mut self, t: f64) -> Result<()> {
        if !(t.is_finite() && !self.before(t, self.t) && !self.before(self.t_end, t)) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.t,
                end: self.t_end,
            }));
        }
        self.advance(t)
    }
}

/// `x0` must be finite.
pub(crate) fn check_state<const N: usize>(x0: &State<N>) -> Result<()> {
    match first_non_finite(x0) {
        Some(value) => Err(Error::Config(ConfigError::NotFinite { name: "x0", value })),
        None => Ok(()),
    }
}
