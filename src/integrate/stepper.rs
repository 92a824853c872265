//! The stepping contract shared by every integrator.

use crate::error::ConfigError;
use crate::error::{Error, Result};
use crate::limits::MAX_SAMPLES;
use crate::system::State;

use super::{TimeGrid, Trajectory};

/// What one call of [`Stepper::step`] did. One enum for every stepper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StepOutcome {
    /// An ordinary step (possibly shortened to land on the stop time).
    Step,
    /// The step ended on a known discontinuity of the system.
    Discontinuity,
    /// The step was cut at a located event (index into the events, in the order added;
    /// [`crate::integrate::DormandPrince`] only).
    Event {
        /// Which event.
        index: usize,
    },
    /// The stop time (or a terminal event) had been reached: no step was taken.
    Finished,
}

/// A run of an integrator, driven one step at a time: the one contract of
/// [`crate::integrate::Rk4Stepper`], [`crate::integrate::DormandPrince`] and
/// [`crate::integrate::sde::Stepper`] (every SDE scheme).
///
/// A stepper sits at a time [`Stepper::t`] with a state [`Stepper::state`] and runs toward
/// its stop time [`Stepper::stop_time`] (before or after `t` for a stepper that runs
/// backward). Each [`Stepper::step`] takes one step and says what it did
/// ([`StepOutcome`]); the steps land on every known discontinuity of the system (tracked by
/// a [`crate::integrate::Clock`]) and on the stop time. [`Stepper::advance_to`] lands on an
/// intermediate time. [`Stepper::state_mut`] changes the state in place (a velocity
/// reversed at an impact): the next step is then a fresh start (caches such as the
/// first-same-as-last derivative of Dormand–Prince are rebuilt). [`Stepper::solve`] and
/// [`Stepper::solve_to_grid`] are provided on top.
///
/// Observers ([`crate::integrate::Observer`], [`crate::integrate::observe`]) read a
/// stepper's steps: Poincaré sections, threshold crossings and center distances
/// ([`crate::analysis::Hyperplane::crossings`], [`crate::analysis::CenterDistance::observer`])
/// work the same on an ODE run and on an SDE path.
///
/// # Example
///
/// A ball dropped from height 1 that bounces with restitution 0.5, the impact applied
/// through [`Stepper::state_mut`]:
///
/// ```
/// use geardyn::integrate::{Rk4, StepOutcome, Stepper};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Falling;
/// impl System<2> for Falling {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -1.0;
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out.copy_from_slice(x.as_slice());
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// let mut run = Rk4::new(1e-3)?.stepper(&Falling, 0.0, State::<2>::new(1.0, 0.0), 3.0)?;
/// let mut bounces = 0;
/// while run.step()? != StepOutcome::Finished {
///     let x = run.state_mut();
///     if x[0] < 0.0 && x[1] < 0.0 {
///         x[1] = -0.5 * x[1];
///         bounces += 1;
///     }
/// }
/// assert_eq!(bounces, 2); // at t = √2 and √2 + √2 (within a step)
/// assert_eq!(run.t(), 3.0);
///
/// // The same flow backward in time: from (t, x) = (1, (0.5, -1)) back to t = 0.
/// let back = Rk4::new(1e-3)?.stepper(&Falling, 1.0, State::<2>::new(0.5, -1.0), 0.0)?;
/// let path = back.solve()?;
/// let x0 = path.x.last().unwrap();
/// assert!((x0[0] - 1.0).abs() < 1e-12 && x0[1].abs() < 1e-12);
/// # Ok(())
/// # }
/// ```
pub trait Stepper<const N: usize> {
    /// Current time.
    fn t(&self) -> f64;

    /// Current state.
    fn state(&self) -> &State<N>;

    /// The current state, to change in place. The next step starts afresh from it.
    fn state_mut(&mut self) -> &mut State<N>;

    /// The time the run stops at.
    fn stop_time(&self) -> f64;

    /// Move the stop time (on the side of the current time the stepper runs to).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) if `t` is not finite or lies behind the current time.
    fn set_stop_time(&mut self, t: f64) -> Result<()>;

    /// Whether the run has reached its stop time (or stopped at a terminal event).
    fn is_finished(&self) -> bool;

    /// One step toward the stop time.
    ///
    /// # Errors
    ///
    /// The integrator's: a state that becomes non-finite, a step below the resolution of
    /// `t`, a spent step budget.
    fn step(&mut self) -> Result<StepOutcome>;

    /// Step until the time is exactly `t` (between the current and the stop time), landing
    /// on it and on every discontinuity before it.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) for a `t` outside that range; those of [`Stepper::step`].
    fn advance_to(&mut self, t: f64) -> Result<()>;

    /// The state at `t` within the last step by the stepper's own interpolant (the dense
    /// output of [`crate::integrate::DormandPrince`]); `None` outside the last step and
    /// for a stepper without one (RK4, the SDE schemes: observers interpolate the step's
    /// ends by cubic Hermite). [`crate::integrate::observe`] passes it to the observers.
    fn interpolate(&self, t: f64) -> Option<State<N>> {
        let _ = t;
        None
    }

    /// Run to the stop time, recording the current time and state and every step's end.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`samples`) for more than [`MAX_SAMPLES`] samples; those of
    /// [`Stepper::step`].
    fn solve(mut self) -> Result<Trajectory<N>>
    where
        Self: Sized,
    {
        let mut out = Trajectory {
            t: vec![self.t()],
            x: vec![*self.state()],
        };
        while self.step()? != StepOutcome::Finished {
            if out.t.len() >= MAX_SAMPLES {
                return Err(Error::Config(ConfigError::TooLarge {
                    name: "samples",
                    value: out.t.len() as u128 + 1,
                    limit: MAX_SAMPLES as u128,
                }));
            }
            out.t.push(self.t());
            out.x.push(*self.state());
        }
        Ok(out)
    }

    /// The states at the times of `grid` ([`TimeGrid`] contract), which must lie between
    /// the current and the stop time; each is landed on with [`Stepper::advance_to`]. A
    /// stepper that runs backward visits the grid from its last time; the states are
    /// returned in the grid's order either way.
    ///
    /// # Errors
    ///
    /// Those of [`TimeGrid::check`] and [`Stepper::advance_to`].
    fn solve_to_grid<G: AsRef<[f64]> + ?Sized>(mut self, grid: &G) -> Result<Vec<State<N>>>
    where
        Self: Sized,
    {
        let grid = grid.as_ref();
        TimeGrid::check(grid)?;
        let backward = self.stop_time() < self.t();
        let mut out = Vec::with_capacity(grid.len());
        let mut visit = |t: f64| -> Result<()> {
            self.advance_to(t)?;
            out.push(*self.state());
            Ok(())
        };
        if backward {
            grid.iter().rev().try_for_each(|&t| visit(t))?;
            out.reverse();
        } else {
            grid.iter().try_for_each(|&t| visit(t))?;
        }
        Ok(out)
    }
}
