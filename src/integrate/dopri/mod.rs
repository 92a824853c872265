use crate::check::{interval, positive};
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::system::{State, System};

use super::event::sign;
use super::rk4::check_state;
use super::{all_finite, merge_distance, Clock, Event, Landing, StepOutcome, Stepper, TimeGrid};

mod events;
mod options;
mod tableau;

pub use options::{DormandPrinceOptions, Tolerances};
use tableau::*;

/// Adaptive Dormand–Prince 5(4) with FSAL, dense output of order 4, steps that land on
/// known discontinuities, and event location on the dense output.
///
/// # Method
///
/// The 5(4) pair of Dormand & Prince with the local-extrapolation (order 5) solution, the
/// error norm `sqrt(mean_i (err_i / (atol + rtol max(|x_i|, |x_new,i|)))²)`, Hairer's PI
/// step controller (safety 0.9, step ratio within `[0.2, 10]`, β = 0.04), Hairer's
/// initial-step heuristic and the fourth-order continuous extension of Hairer's `contd5`
/// (Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, §II.4–II.6).
///
/// # Discontinuities
///
/// Steps are clipped to end exactly on [`System::next_discontinuity`] and on `t_end`
/// (a step within 1 % of such a target is stretched to it; the [`Clock`] plans the
/// landing as for every stepper, with no merge distance, and merges the discontinuities
/// within the crate's merge distance `4 ε |t|` of a time landed on: `h = 0`). After landing on a
/// discontinuity the first-same-as-last derivative is evaluated afresh (just after the
/// jump) and [`StepOutcome::Discontinuity`] is returned.
///
/// # Events
///
/// After each accepted step every event function is evaluated at the step end. A sign
/// change in the allowed direction is located on the dense output by a bracketing
/// Illinois/bisection solver to a bracket of `4 ε |t|` (or until the secant puts the root
/// within that of a probe past it); the located time is the end of the
/// bracket *past* the root, so the event function there already has its new sign. The
/// earliest event of the step (lowest index on a tie) cuts the step. The step is then
/// taken again from its start, and the crossing located once more on the map from the
/// step length to the event value at the end of that fresh step, to the same bracket:
/// the accepted step ran past the event, where the vector field may change (a contact
/// opening or closing), so its dense output there is a polynomial across a kink, while
/// the fresh step sees the side before the event only. (At backlash contacts at
/// rtol 1e-10 this takes the energy error of an event from up to 4.8e-7 to rounding;
/// it costs three to four extra steps per event.) The derivative is re-evaluated at the
/// event and [`StepOutcome::Event`] is returned; [`DormandPrince::dense`] then covers the
/// fresh step. Restart rule: a value that is exactly zero (or NaN)
/// keeps the sign the function had before, so a crossing counts only when the function
/// reaches the strict opposite sign, and the root just located is never found again.
/// A function that crosses zero twice within one step is not seen (limit `max_step`).
/// A terminal event makes every later [`Stepper::step`] return
/// [`StepOutcome::Finished`].
///
/// # Non-finite states
///
/// A trial step that produces NaN or ∞ is rejected and retried with a smaller step (it may
/// be an overflow of a too-long step); if the step size then falls below `4 ε |t|`, the
/// error is [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) with the end time of the last non-finite trial.
///
/// # Example
///
/// ```
/// use geardyn::integrate::{
///     DormandPrince, DormandPrinceOptions, StepOutcome, Stepper, Threshold, Tolerances,
/// };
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
/// let options = DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-12)?);
///
/// // States on a grid, from the dense output.
/// let dp = DormandPrince::new(&sys, 0.0, State::<2>::new(1.0, 0.0), 3.0, options)?;
/// let xs = dp.dense_to_grid(&[0.0, 1.0, 2.0, 3.0])?;
/// assert!((xs[2][0] - 2.0_f64.cos()).abs() < 1e-8);
///
/// // Drive the stepper by hand and locate the first zero of x (t = π/2).
/// let mut dp = DormandPrince::new(&sys, 0.0, State::<2>::new(1.0, 0.0), 3.0, options)?
///     .with_event(Threshold::backlash(0, 0.0)[0]);
/// loop {
///     match dp.step()? {
///         StepOutcome::Event { index: 0 } => break,
///         StepOutcome::Finished => unreachable!("x crosses zero before t = 3"),
///         _ => {}
///     }
/// }
/// assert!((dp.t() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
/// # Ok(())
/// # }
/// ```
pub struct DormandPrince<'a, S, const N: usize> {
    system: &'a S,
    t: f64,
    x: State<N>,
    t_end: f64,
    options: DormandPrinceOptions,
    events: Vec<Box<dyn Event<N> + 'a>>,
    /// Sign of each event function at the current time (0: not yet known).
    event_sign: Vec<i8>,
    /// The derivative at `(t, x)` (first same as last).
    f: State<N>,
    /// Proposed next step.
    h: f64,
    /// Previous error norm of the PI controller.
    err_old: f64,
    clock: Clock,
    finished: bool,
    /// The time [`Stepper::advance_to`] lands on (`+∞` otherwise).
    land: f64,
    /// The state was changed through [`Stepper::state_mut`]: the next step starts afresh.
    dirty: bool,
    /// The last step: start, length, state at its start and end, stages.
    step_t0: f64,
    step_h: f64,
    /// End of the interval on which the dense output is valid (the step end, or the event
    /// time after a cut).
    step_valid_end: f64,
    y0: State<N>,
    y1: State<N>,
    k: [State<N>; 7],
    accepted: usize,
    rejected: usize,
    evaluations: usize,
}

impl<S, const N: usize> core::fmt::Debug for DormandPrince<'_, S, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DormandPrince")
            .field("t", &self.t)
            .field("x", &self.x)
            .field("t_end", &self.t_end)
            .field("h", &self.h)
            .field("options", &self.options)
            .field("events", &self.events)
            .field("finished", &self.finished)
            .finish()
    }
}

impl<'a, S: System<N>, const N: usize> DormandPrince<'a, S, N> {
    /// A stepper from `(t0, x0)` to `t_end`. Evaluates the drift at `t0` (and once more
    /// for the automatic first step).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad interval,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`x0`) for a non-finite initial state,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for a bad `initial_step` or
    /// `max_step` (`max_step = ∞` is allowed), [`ConfigError::TooFew`](crate::ConfigError::TooFew) for `max_steps = 0`,
    /// [`RunError::TooManySteps`](crate::RunError::TooManySteps) if steps of at most `max_step` cannot cover the span within
    /// `max_steps`,
    /// [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) if the drift at `(t0, x0)` is not finite.
    pub fn new(
        system: &'a S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
        options: DormandPrinceOptions,
    ) -> Result<Self> {
        interval(t0, t_end)?;
        check_state(&x0)?;
        if let Some(h) = options.initial_step {
            positive("initial_step", h)?;
        }
        if options.max_step.is_nan() {
            return Err(Error::Config(ConfigError::NotFinite {
                name: "max_step",
                value: options.max_step,
            }));
        }
        if !(options.max_step > 0.0) {
            return Err(Error::Config(ConfigError::NotPositive {
                name: "max_step",
                value: options.max_step,
            }));
        }
        if options.max_steps == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "max_steps",
                value: 0,
                min: 1,
            }));
        }
        if options.max_step.is_finite() {
            // steps no longer than `max_step` cannot cover the span within the budget
            crate::check::step_budget(t_end - t0, options.max_step, options.max_steps, t_end)?;
        }
        let clock = Clock::forward(system, t0, merge_distance(0.0, t0, t_end));
        let mut dp = Self {
            system,
            t: t0,
            x: x0,
            t_end,
            options,
            events: Vec::new(),
            event_sign: Vec::new(),
            f: State::zeros(),
            h: 0.0,
            err_old: 1e-4,
            clock,
            finished: false,
            land: f64::INFINITY,
            dirty: false,
            step_t0: t0,
            step_h: 0.0,
            step_valid_end: t0,
            y0: x0,
            y1: x0,
            k: [State::zeros(); 7],
            accepted: 0,
            rejected: 0,
            evaluations: 0,
        };
        dp.f = dp.derivative_at_start(t0, &x0);
        if !all_finite(&dp.f) {
            return Err(Error::Run(RunError::NonFiniteState { time: t0 }));
        }
        dp.h = match options.initial_step {
            Some(h) => h,
            None => dp.initial_step(),
        }
        .min(options.max_step);
        Ok(dp)
    }

    /// Add an event to locate. Its sign at the current time is recorded now.
    pub fn with_event(mut self, event: impl Event<N> + 'a) -> Self {
        self.event_sign.push(sign(event.value(self.t, &self.x)));
        self.events.push(Box::new(event));
        self
    }
    /// The step size the controller proposes for the next step.
    pub fn step_size(&self) -> f64 {
        self.h
    }
    /// The interval `[start, end]` of the last step on which [`DormandPrince::dense`] is
    /// valid (`end` is the event time after a cut; `[t0, t0]` before the first step).
    pub fn last_step(&self) -> (f64, f64) {
        (self.step_t0, self.step_valid_end)
    }
    /// Accepted steps so far.
    pub fn accepted_steps(&self) -> usize {
        self.accepted
    }
    /// Rejected trial steps so far.
    pub fn rejected_steps(&self) -> usize {
        self.rejected
    }
    /// Drift evaluations so far (including the first-step heuristic).
    pub fn drift_evaluations(&self) -> usize {
        self.evaluations
    }

    #[inline]
    fn eval(&mut self, t: f64, x: &State<N>, out: &mut State<N>) {
        self.evaluations += 1;
        let c = self.system.coeffs(t);
        self.system.drift(t, &c, x, out);
    }

    /// The derivative at `(t, x)`, just after `t` if `t` is a discontinuity.
    fn derivative_at_start(&mut self, t: f64, x: &State<N>) -> State<N> {
        // the step's length is not known yet: nudged by the room to the next target
        let room = (self.clock.next().min(self.t_end) - t).max(0.0);
        let ts = Clock::stage_times(t, t + room, room, self.clock.at_start(), false).0;
        let mut f = State::zeros();
        self.eval(ts, x, &mut f);
        f
    }

    #[inline]
    fn scale(&self, a: f64, b: f64) -> f64 {
        let tol = self.options.tolerances;
        tol.atol + tol.rtol * a.abs().max(b.abs())
    }

    /// RMS norm of `v` scaled by the tolerances at `x` (Hairer's `hinit`).
    fn norm(&self, v: &State<N>, x: &State<N>) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let r = v[i] / self.scale(x[i], x[i]);
            if r.is_finite() {
                s += r * r;
            } else if v[i] != 0.0 {
                return f64::INFINITY;
            }
        }
        (s / N.max(1) as f64).sqrt()
    }

    /// Hairer's initial-step heuristic (order 5).
    fn initial_step(&mut self) -> f64 {
        let t0 = self.t;
        let x0 = self.x;
        let f0 = self.f;
        let room = self.clock.next().min(self.t_end) - t0;
        let d0 = self.norm(&x0, &x0);
        let d1 = self.norm(&f0, &x0);
        let mut h0 = if !(d0 >= 1e-10 && d1 >= 1e-10 && d1.is_finite()) {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.options.max_step).min(0.5 * room);
        let x1 = x0 + f0 * h0;
        let mut f1 = State::zeros();
        self.eval(t0 + h0, &x1, &mut f1);
        let d2 = self.norm(&(f1 - f0), &x0) / h0;
        let der12 = d1.max(d2);
        let h1 = if !(der12 > 1e-15 && der12.is_finite()) {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        let h = (100.0 * h0).min(h1).min(self.options.max_step);
        if h > 0.0 && h.is_finite() {
            h
        } else {
            h0
        }
    }

    /// One step ([`Stepper::step`]): an accepted step, possibly cut at an event.
    fn step_once(&mut self) -> Result<StepOutcome> {
        if self.is_finished() {
            self.finished = true;
            return Ok(StepOutcome::Finished);
        }
        if !(self.t < self.land) {
            return Ok(StepOutcome::Finished);
        }
        if self.dirty {
            self.restart()?;
        }
        let mut h = self.h.min(self.options.max_step);
        let mut last_rejected = false;
        let mut non_finite_at: Option<f64> = None;
        let t = self.t;
        let x = self.x;
        loop {
            if self.accepted + self.rejected >= self.options.max_steps {
                return Err(Error::Run(RunError::TooManySteps {
                    time: t,
                    max_steps: self.options.max_steps,
                }));
            }
            if !(h > merge_distance(0.0, t, t)) {
                return Err(match non_finite_at {
                    Some(time) => Error::Run(RunError::NonFiniteState { time }),
                    None => Error::Run(RunError::StepSizeTooSmall { time: t, step: h }),
                });
            }
            // a step that would end within 1 % of its step before the next target or
            // discontinuity is stretched onto it
            let target = self.t_end.min(self.land);
            let reach = self.clock.next().min(target);
            let nominal = if t + 1.01 * h >= reach { reach } else { t + h };
            let Landing {
                end: t_new,
                switch: on_switch,
            } = self.clock.plan(nominal, target, 0.0);
            let dt = t_new - t;
            self.k[0] = self.f;
            let (x_new, err) = self.trial(t, &x, dt, on_switch);
            if !err.is_finite() || !all_finite(&x_new) {
                self.rejected += 1;
                non_finite_at = Some(t_new);
                h = dt * FAC_MIN;
                last_rejected = true;
                continue;
            }
            if err > 1.0 {
                self.rejected += 1;
                non_finite_at = None;
                h = dt * (SAFETY * err.powf(-EXPO1)).max(FAC_MIN);
                last_rejected = true;
                continue;
            }
            // Accepted.
            self.accepted += 1;
            let fac = (SAFETY * err.max(1e-300).powf(-EXPO1) * self.err_old.powf(BETA))
                .clamp(FAC_MIN, FAC_MAX);
            let mut h_new = dt * fac;
            if last_rejected {
                h_new = h_new.min(dt);
            }
            self.h = h_new.min(self.options.max_step);
            self.err_old = err.max(1e-4);
            self.step_t0 = t;
            self.step_h = dt;
            self.step_valid_end = t_new;
            self.y0 = x;
            self.y1 = x_new;
            self.t = t_new;
            self.x = x_new;
            if !self.events.is_empty() {
                if let Some(outcome) = self.handle_events(on_switch)? {
                    return Ok(outcome);
                }
            }
            return Ok(self.finish_step(on_switch));
        }
    }

    /// After an accepted step ending at `self.t` (not cut): the next derivative.
    fn finish_step(&mut self, on_switch: bool) -> StepOutcome {
        if on_switch {
            let merge = merge_distance(0.0, self.t, self.t);
            self.clock.landed(self.system, self.t, merge);
            let x = self.x;
            self.f = self.derivative_at_start(self.t, &x);
            StepOutcome::Discontinuity
        } else {
            self.clock.left();
            self.f = self.k[6];
            StepOutcome::Step
        }
    }

    /// One trial step of length `h` from `(t, x)` with `k[0] = f(t, x)`; returns the
    /// fifth-order solution and the error norm. Fills `k[1..7]`.
    #[inline]
    fn trial(&mut self, t: f64, x: &State<N>, h: f64, on_switch: bool) -> (State<N>, f64) {
        let t_last = Clock::stage_times(t, t + h, h, false, on_switch).1;
        let [k1, mut k2, mut k3, mut k4, mut k5, mut k6, mut k7] = self.k;
        let y = x + k1 * (h * A21);
        self.eval(t + C2 * h, &y, &mut k2);
        let y = x + (k1 * A31 + k2 * A32) * h;
        self.eval(t + C3 * h, &y, &mut k3);
        let y = x + (k1 * A41 + k2 * A42 + k3 * A43) * h;
        self.eval(t + C4 * h, &y, &mut k4);
        let y = x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h;
        self.eval(t + C5 * h, &y, &mut k5);
        let y = x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h;
        // Stages 6 and 7 share the time t + h: one coefficient evaluation.
        let c = self.system.coeffs(t_last);
        self.system.drift(t_last, &c, &y, &mut k6);
        let x_new = x + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
        self.system.drift(t_last, &c, &x_new, &mut k7);
        self.evaluations += 2;
        let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let mut s = 0.0;
        for i in 0..N {
            let sk = self.scale(x[i], x_new[i]);
            let r = e[i] / sk;
            if r.is_finite() {
                s += r * r;
            } else if e[i] != 0.0 {
                s = f64::INFINITY;
            }
        }
        self.k = [k1, k2, k3, k4, k5, k6, k7];
        (x_new, (s / N.max(1) as f64).sqrt())
    }

    /// Dense output of the last step at `t`, no range check.
    #[inline]
    fn dense_unchecked(&self, t: f64) -> State<N> {
        if t == self.step_t0 {
            return self.y0;
        }
        if t == self.t {
            return self.x;
        }
        let h = self.step_h;
        let theta = (t - self.step_t0) / h;
        let theta1 = 1.0 - theta;
        let k = &self.k;
        let ydiff = self.y1 - self.y0;
        let bspl = k[0] * h - ydiff;
        let r4 = ydiff - k[6] * h - bspl;
        let r5 = (k[0] * D1 + k[2] * D3 + k[3] * D4 + k[4] * D5 + k[5] * D6 + k[6] * D7) * h;
        self.y0 + (ydiff + (bspl + (r4 + r5 * theta1) * theta) * theta1) * theta
    }

    /// Dense output at `t` within the last step (see [`DormandPrince::last_step`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) if `t` lies outside the last step (or is NaN).
    pub fn dense(&self, t: f64) -> Result<State<N>> {
        if self.dirty {
            return if t == self.t {
                Ok(self.x)
            } else {
                Err(Error::Config(ConfigError::TimeOutOfRange {
                    time: t,
                    start: self.t,
                    end: self.t,
                }))
            };
        }
        if t >= self.step_t0 && t <= self.step_valid_end {
            Ok(self.dense_unchecked(t))
        } else {
            Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.step_t0,
                end: self.step_valid_end,
            }))
        }
    }

    /// Run to the end and return the states at `grid` ([`TimeGrid`] contract, within
    /// `[t, t_end]`), interpolated by the dense output. ([`Stepper::solve_to_grid`] lands
    /// the steps on the grid instead.)
    ///
    /// Each grid value comes from the dense output of the step containing it (the state
    /// itself at a step end). The grid does not influence the steps, and integration stops
    /// once the last grid time is reached. If a terminal event stops integration first,
    /// the result holds only the grid times up to the event.
    ///
    /// # Errors
    ///
    /// Those of [`TimeGrid::check`], [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) for a time outside
    /// `[t, t_end]` (`t` the current time), and those of [`Stepper::step`].
    pub fn dense_to_grid<G: AsRef<[f64]> + ?Sized>(mut self, grid: &G) -> Result<Vec<State<N>>> {
        let grid = grid.as_ref();
        TimeGrid::check(grid)?;
        for &g in [grid[0], grid[grid.len() - 1]].iter() {
            if !(g >= self.t && g <= self.t_end) {
                return Err(Error::Config(ConfigError::TimeOutOfRange {
                    time: g,
                    start: self.t,
                    end: self.t_end,
                }));
            }
        }
        let mut out = Vec::with_capacity(grid.len());
        let mut next = 0;
        while next < grid.len() && grid[next] <= self.t {
            out.push(self.x);
            next += 1;
        }
        while next < grid.len() {
            if self.step()? == StepOutcome::Finished {
                break;
            }
            while next < grid.len() && grid[next] <= self.t {
                out.push(self.dense_unchecked(grid[next]));
                next += 1;
            }
        }
        Ok(out)
    }
}

impl<S: System<N>, const N: usize> DormandPrince<'_, S, N> {
    /// A fresh start at the current `(t, x)` after [`Stepper::state_mut`]: the derivative
    /// evaluated anew, the dense output reduced to the current point, the event signs
    /// recorded at the new state (the step size proposal is kept).
    fn restart(&mut self) -> Result<()> {
        self.dirty = false;
        let (t, x) = (self.t, self.x);
        if let Some(value) = super::first_non_finite(&x) {
            return Err(Error::Config(ConfigError::NotFinite {
                name: "state",
                value,
            }));
        }
        self.f = self.derivative_at_start(t, &x);
        if !all_finite(&self.f) {
            return Err(Error::Run(RunError::NonFiniteState { time: t }));
        }
        self.step_t0 = t;
        self.step_valid_end = t;
        self.step_h = 0.0;
        self.y0 = x;
        self.y1 = x;
        self.update_signs(None);
        Ok(())
    }
}

impl<S: System<N>, const N: usize> Stepper<N> for DormandPrince<'_, S, N> {
    fn t(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &State<N> {
        &self.x
    }

    /// The state, to change in place: the next step re-evaluates the derivative there
    /// (first same as last is dropped), [`DormandPrince::dense`] covers only the current
    /// time until then, and the event signs are taken at the new state.
    fn state_mut(&mut self) -> &mut State<N> {
        self.dirty = true;
        self.step_t0 = self.t;
        self.step_valid_end = self.t;
        &mut self.x
    }

    fn stop_time(&self) -> f64 {
        self.t_end
    }

    fn set_stop_time(&mut self, t: f64) -> Result<()> {
        if !(t.is_finite() && t >= self.t) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.t,
                end: self.t_end,
            }));
        }
        self.t_end = t;
        Ok(())
    }

    /// Whether the end time or a terminal event has been reached.
    fn is_finished(&self) -> bool {
        self.finished || !(self.t < self.t_end)
    }

    /// An accepted step, possibly cut at an event.
    ///
    /// # Errors
    ///
    /// [`RunError::TooManySteps`](crate::RunError::TooManySteps) when the budget `max_steps` (accepted + rejected) is spent,
    /// [`RunError::StepSizeTooSmall`](crate::RunError::StepSizeTooSmall) when the controller's step falls below `4 ε |t|`,
    /// [`RunError::NonFiniteState`](crate::RunError::NonFiniteState) as described in the type's documentation.
    fn step(&mut self) -> Result<StepOutcome> {
        self.step_once()
    }

    /// Steps land on `t` as on the end time; a terminal event before `t` stops the run
    /// there.
    /// The dense output of the last step ([`DormandPrince::dense`]).
    fn interpolate(&self, t: f64) -> Option<State<N>> {
        self.dense(t).ok()
    }

    fn advance_to(&mut self, t: f64) -> Result<()> {
        if !(t >= self.t && t <= self.t_end) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.t,
                end: self.t_end,
            }));
        }
        self.land = t;
        let run = loop {
            match self.step_once() {
                Ok(StepOutcome::Finished) => break Ok(()),
                Ok(_) => {}
                Err(e) => break Err(e),
            }
        };
        self.land = f64::INFINITY;
        run
    }
}
