//! The deterministic flow of a drift over one step, forward or backward in time: the
//! characteristics of path integration and the forced responses of its linearised step.
//!
//! An [`Rk4Stepper`] in equal steps per smooth piece ([`Rk4::equal_steps`]), landing on
//! the discontinuities through the crate's [`crate::integrate::Clock`].

use core::cell::RefCell;

use crate::error::Result;
use crate::integrate::{Rk4, Rk4Stepper, StepOutcome, Stepper};
use crate::system::{State, System};

/// The flow map `x(t_from) ↦ x(t_to)` of the drift, either direction: RK4 with every
/// smooth piece of `[t_from, t_to]` (cut at the system's discontinuities) crossed in
/// equal steps no longer than `max_h`, the stages of a step that touches a discontinuity
/// evaluated a few ulp inside its piece ([`crate::integrate::Clock::stage_ends`]).
///
/// The run is set up once (the discontinuities of a backward run are collected once) and
/// cloned for each state mapped.
#[derive(Debug)]
pub(crate) struct Flow<'a, S> {
    run: Rk4Stepper<'a, S, 2>,
    /// The run of the state being mapped, restarted from `run`.
    scratch: RefCell<Rk4Stepper<'a, S, 2>>,
}

impl<'a, S: System<2>> Flow<'a, S> {
    /// The flow of `sys` from `t_from` to `t_to` (`≠ t_from`) in steps no longer than
    /// `max_h` (`<= |t_to − t_from|`).
    ///
    /// # Errors
    ///
    /// Those of [`Rk4::new`] and [`Rk4::stepper`].
    pub(crate) fn new(sys: &'a S, t_from: f64, t_to: f64, max_h: f64) -> Result<Self> {
        let run = Rk4::new(max_h)?
            .equal_steps()
            .stepper(sys, t_from, State::<2>::zeros(), t_to)?;
        Ok(Self {
            scratch: RefCell::new(run.clone()),
            run,
        })
    }

    /// The image of `x`.
    ///
    /// # Errors
    ///
    /// Those of [`Stepper::step`] ([`crate::Error::NonFiniteState`] if the state blows up).
    pub(crate) fn map(&self, x: State<2>) -> Result<State<2>> {
        let mut run = self.scratch.borrow_mut();
        run.clone_from(&self.run);
        *run.state_mut() = x;
        while !run.is_finished() {
            run.step()?;
        }
        Ok(*run.state())
    }

    /// The image of `x` and `∫_{t_from}^{t_to} g(s, x(s)) ds` (signed) along the path, by
    /// Simpson's rule on every step at its stage times ([`crate::integrate::Rk4Stages`]).
    ///
    /// # Errors
    ///
    /// Those of [`Flow::map`].
    pub(crate) fn traced(
        &self,
        x: State<2>,
        g: impl Fn(f64, &State<2>) -> f64,
    ) -> Result<(State<2>, f64)> {
        let mut run = self.scratch.borrow_mut();
        run.clone_from(&self.run);
        *run.state_mut() = x;
        let mut total = 0.0;
        while run.step()? != StepOutcome::Finished {
            if let Some(stages) = run.stages() {
                total += stages.simpson(&g);
            }
        }
        Ok((*run.state(), total))
    }
}
