use crate::error::check::{self, finite, positive};
use crate::error::{Error, Result};
use crate::limits::{DEFAULT_MAX_STEPS, MAX_SAMPLES};
use crate::system::{State, System};

use super::{all_finite, first_non_finite, inside, Switches, Trajectory};

/// Largest number of samples reserved up front by [`Rk4::solve`].
const MAX_RESERVE: usize = 1 << 20;

/// Classical fixed-step fourth-order Runge–Kutta. Steps are shortened to land exactly on
/// every known discontinuity of the system and on every requested output time.
///
/// Each step of [`Rk4::solve`] and [`Rk4::solve_to_grid`] goes from `t` to the earliest of
/// `t + h`, the next discontinuity after `t` (see
/// [`System::next_discontinuity`]) and the next output time (or the end). A step that
/// would leave a remainder shorter than about `1e-12 h + 16 ε |t|` before such a target is
/// stretched to land on it, so no sliver steps appear. The time-only coefficients are
/// computed once per distinct stage time (three times per step).
///
/// # Step budget
///
/// A run stops with [`Error::TooManySteps`] after [`Rk4::max_steps`] steps (default
/// [`DEFAULT_MAX_STEPS`]); one whose span alone needs more nominal steps is refused
/// before the first step. [`Rk4::solve`] records every step and so also refuses more than
/// [`MAX_SAMPLES`] samples; [`Rk4::solve_to_grid`] keeps only the grid's.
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
    max_steps: usize,
}

impl Rk4 {
    /// Nominal step `h > 0`.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] if `step` is NaN or infinite, [`Error::NotPositive`] if it is
    /// zero or negative.
    pub fn new(step: f64) -> Result<Self> {
        positive("step", step)?;
        Ok(Self {
            step,
            land_on_discontinuities: true,
            max_steps: DEFAULT_MAX_STEPS,
        })
    }

    /// The step budget of one call of [`Rk4::solve`] or [`Rk4::solve_to_grid`] (`>= 1`;
    /// default [`DEFAULT_MAX_STEPS`]).
    ///
    /// # Errors
    ///
    /// [`Error::TooFew`] (`max_steps`) for 0.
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

    /// One RK4 step of size `h` from `(t, x)`, in place. No checks, no discontinuity
    /// handling: the stages are evaluated at `t`, `t + h/2` (twice) and `t + h`.
    #[inline]
    pub fn step<S: System<N>, const N: usize>(&self, system: &S, t: f64, h: f64, x: &mut State<N>) {
        raw_step(system, t, t, h, t + h, x);
    }

    /// Integrate from `(t0, x0)` to `t1`, recording `t0` and every step end (including the
    /// steps that end on a discontinuity). The last sample is at `t1` exactly.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] / [`Error::EmptyInterval`] for a bad interval,
    /// [`Error::NotFinite`] (`x0`) for a non-finite initial state,
    /// [`Error::StepLargerThanHorizon`] if `h > t1 − t0`, [`Error::TooManySteps`] if the
    /// span needs more nominal steps than the budget (before any step) or the budget is
    /// spent, [`Error::TooLarge`] (`samples`) for more than [`MAX_SAMPLES`] recorded
    /// samples, [`Error::NonFiniteState`] (with the step end time) if the state becomes
    /// NaN or infinite, [`Error::StepSizeTooSmall`] if `t + h` no longer advances `t`.
    pub fn solve<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        t1: f64,
    ) -> Result<Trajectory<N>> {
        crate::error::check::interval(t0, t1)?;
        check_state(&x0)?;
        self.check_horizon(t1 - t0, "the interval t1 − t0")?;
        check::step_budget(t1 - t0, self.step, self.max_steps, t1)?;
        let estimate = ((t1 - t0) / self.step).ceil() + 1.0;
        if !(estimate <= MAX_SAMPLES as f64) {
            return Err(Error::TooLarge {
                name: "samples",
                value: estimate as u128,
                limit: MAX_SAMPLES as u128,
            });
        }
        let cap = (estimate as usize + 1).min(MAX_RESERVE);
        let mut out = Trajectory {
            t: Vec::with_capacity(cap),
            x: Vec::with_capacity(cap),
        };
        out.t.push(t0);
        out.x.push(x0);
        let mut t = t0;
        let mut x = x0;
        let mut sw = self.switches(system, t0, t1);
        let mut steps = 0;
        let mut full = false;
        self.advance(system, &mut t, &mut x, t1, &mut sw, &mut steps, |t, x| {
            if out.t.len() < MAX_SAMPLES {
                out.t.push(t);
                out.x.push(*x);
            } else {
                full = true;
            }
        })?;
        if full {
            // more steps than estimated (steps shortened to land on discontinuities)
            return Err(Error::TooLarge {
                name: "samples",
                value: steps as u128 + 1,
                limit: MAX_SAMPLES as u128,
            });
        }
        Ok(out)
    }

    /// The states at the times of `grid` (increasing; `grid[0]` is the start time, where the
    /// state is `x0`).
    ///
    /// The steps land exactly on every grid time; after a grid time the next step again
    /// has the nominal length (unless a discontinuity or the next grid time is closer).
    /// A grid of one time returns `[x0]`.
    ///
    /// # Errors
    ///
    /// [`Error::TooFew`] for an empty grid, [`Error::NotFinite`] (`grid`) for a non-finite
    /// grid time, [`Error::NotIncreasing`] if the grid is not strictly increasing,
    /// [`Error::StepLargerThanHorizon`] if `h` exceeds the grid's span, and the errors of
    /// [`Rk4::solve`] (the sample limit apart).
    pub fn solve_to_grid<S: System<N>, const N: usize>(
        &self,
        system: &S,
        x0: State<N>,
        grid: &[f64],
    ) -> Result<Vec<State<N>>> {
        check_grid(grid)?;
        check_state(&x0)?;
        let t0 = grid[0];
        let t_last = grid[grid.len() - 1];
        if grid.len() > 1 {
            self.check_horizon(t_last - t0, "the span of the grid")?;
        }
        check::step_budget(t_last - t0, self.step, self.max_steps, t_last)?;
        let mut out = Vec::with_capacity(grid.len());
        out.push(x0);
        let mut t = t0;
        let mut x = x0;
        let mut sw = self.switches(system, t0, t_last);
        let mut steps = 0;
        for &target in &grid[1..] {
            self.advance(
                system,
                &mut t,
                &mut x,
                target,
                &mut sw,
                &mut steps,
                |_, _| {},
            )?;
            out.push(x);
        }
        Ok(out)
    }

    fn check_horizon(&self, horizon: f64, what: &'static str) -> Result<()> {
        if self.step > horizon {
            Err(Error::StepLargerThanHorizon {
                step: self.step,
                horizon,
                what,
            })
        } else {
            Ok(())
        }
    }

    #[inline]
    fn merge_distance(&self, t: f64) -> f64 {
        1e-12 * self.step + 16.0 * f64::EPSILON * t.abs()
    }

    fn switches<S: System<N>, const N: usize>(&self, system: &S, t0: f64, t1: f64) -> Switches {
        if self.land_on_discontinuities {
            Switches::new(system, t0, self.merge_distance(t0.abs().max(t1.abs())))
        } else {
            Switches {
                next: f64::INFINITY,
                at_start: false,
            }
        }
    }

    /// Integrate from `*t` to `target` (`> *t`), calling `on_step` after every step and
    /// counting the steps in `steps` against the budget.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn advance<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t: &mut f64,
        x: &mut State<N>,
        target: f64,
        sw: &mut Switches,
        steps: &mut usize,
        mut on_step: impl FnMut(f64, &State<N>),
    ) -> Result<()> {
        let merge = self.merge_distance(target);
        // Step ends are `anchor + n h` (one rounding each, no drift from summing steps);
        // the anchor moves to every discontinuity landed on.
        let mut anchor = *t;
        let mut n: f64 = 0.0;
        while *t < target {
            let d = sw.next;
            let mut t_next = (anchor + (n + 1.0) * self.step).min(d).min(target);
            if target - t_next <= merge {
                t_next = target;
            } else if d - t_next <= merge {
                t_next = d;
            }
            let on_switch = self.land_on_discontinuities && d <= t_next + merge;
            if !(t_next > *t) {
                return Err(Error::StepSizeTooSmall {
                    time: *t,
                    step: self.step,
                });
            }
            if *steps >= self.max_steps {
                return Err(Error::TooManySteps {
                    time: *t,
                    max_steps: self.max_steps,
                });
            }
            *steps += 1;
            let h = t_next - *t;
            let t_first = if sw.at_start { *t + inside(*t, h) } else { *t };
            let t_last = if on_switch {
                t_next - inside(t_next, h)
            } else {
                t_next
            };
            raw_step(system, *t, t_first, h, t_last, x);
            *t = t_next;
            if !all_finite(x) {
                return Err(Error::NonFiniteState { time: t_next });
            }
            if on_switch {
                sw.landed(system, t_next, merge);
                anchor = t_next;
                n = 0.0;
            } else {
                sw.at_start = false;
                n += 1.0;
            }
            on_step(t_next, x);
        }
        Ok(())
    }
}

/// An RK4 step of length `h` from `t`, with the first stage evaluated at `t_first` and the
/// last at `t_last` (both equal to the step ends except at a discontinuity).
#[inline(always)]
fn raw_step<S: System<N>, const N: usize>(
    system: &S,
    t: f64,
    t_first: f64,
    h: f64,
    t_last: f64,
    x: &mut State<N>,
) {
    let mut k1 = State::<N>::zeros();
    let mut k2 = State::<N>::zeros();
    let mut k3 = State::<N>::zeros();
    let mut k4 = State::<N>::zeros();
    let c = system.coeffs(t_first);
    system.drift(t_first, &c, x, &mut k1);
    let t_mid = t + 0.5 * h;
    let c = system.coeffs(t_mid);
    let y = *x + k1 * (0.5 * h);
    system.drift(t_mid, &c, &y, &mut k2);
    let y = *x + k2 * (0.5 * h);
    system.drift(t_mid, &c, &y, &mut k3);
    let c = system.coeffs(t_last);
    let y = *x + k3 * h;
    system.drift(t_last, &c, &y, &mut k4);
    *x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
}

/// `x0` must be finite.
pub(crate) fn check_state<const N: usize>(x0: &State<N>) -> Result<()> {
    match first_non_finite(x0) {
        Some(value) => Err(Error::NotFinite { name: "x0", value }),
        None => Ok(()),
    }
}

/// A grid must be non-empty, finite and strictly increasing.
pub(crate) fn check_grid(grid: &[f64]) -> Result<()> {
    if grid.is_empty() {
        return Err(Error::TooFew {
            name: "grid",
            value: 0,
            min: 1,
        });
    }
    for (i, &g) in grid.iter().enumerate() {
        finite("grid", g)?;
        if i > 0 && !(g > grid[i - 1]) {
            return Err(Error::NotIncreasing {
                name: "grid",
                index: i,
                value: g,
            });
        }
    }
    Ok(())
}
