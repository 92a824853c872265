//! The deterministic flow of a drift over one step, forward or backward in time: the
//! characteristics of path integration and the forced responses of its linearised step.
//!
//! An [`Rk4Stepper`] in equal steps per smooth piece ([`Rk4::equal_steps`]), landing on
//! the discontinuities through the crate's [`crate::integrate::Clock`].

use core::cell::RefCell;

use crate::error::Result;
use crate::integrate::{Rk4, Rk4Stepper, Stepper};
use crate::system::{State, System};

/// The flow map `x(t_from) ↦ x(t_to)` of the drift, either direction: RK4 with every
/// smooth piece of `[t_from, t_to]` (cut at the system's discontinuities) crossed in
/// equal steps no longer than `max_h`, the stages of a step that touches a discontinuity
/// evaluated a few ulp inside its piece ([`crate::integrate::Clock::stage_ends`]).
///
/// The run is set up once (the discontinuities of a backward run are collected once) and
/// restarted from that template for each state mapped.
#[derive(Debug)]
pub(crate) struct Flow<'a, S, const N: usize = 2> {
    run: Rk4Stepper<'a, S, N>,
    /// The run of the state being mapped, restarted from `run`.
    scratch: RefCell<Rk4Stepper<'a, S, N>>,
}

impl<'a, S: System<N>, const N: usize> Flow<'a, S, N> {
    /// The flow of `sys` from `t_from` to `t_to` (`≠ t_from`) in steps no longer than
    /// `max_h` (`<= |t_to − t_from|`).
    ///
    /// # Errors
    ///
    /// Those of [`Rk4::new`] and [`Rk4::stepper`].
    pub(crate) fn new(sys: &'a S, t_from: f64, t_to: f64, max_h: f64) -> Result<Self> {
        let run = Rk4::new(max_h)?
            .equal_steps()
            .stepper(sys, t_from, State::<N>::zeros(), t_to)?;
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
    pub(crate) fn map(&self, x: State<N>) -> Result<State<N>> {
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
        x: State<N>,
        g: impl Fn(f64, &State<N>) -> f64,
    ) -> Result<(State<N>, f64)> {
        let mut run = self.scratch.borrow_mut();
        run.clone_from(&self.run);
        *run.state_mut() = x;
        let mut total = 0.0;
        while !run.is_finished() {
            run.step()?;
            if let Some(stages) = run.stages() {
                total += stages.simpson(&g);
            }
        }
        Ok((*run.state(), total))
    }
}

/// Five copies of a two-dimensional system side by side, `(x₁, …, x₅)`: the five backward
/// flows of a central-difference Jacobian in one run. RK4 acts component by component and
/// the steps depend on the time alone, so each copy gets the bits of its own run; the
/// time-only coefficients are computed once per stage for all five.
#[derive(Debug)]
pub(crate) struct Five<'a, S>(pub(crate) &'a S);

impl<S: System<2>> System<10> for Five<'_, S> {
    type Coeffs = S::Coeffs;
    const OBSERVABLES: &'static [&'static str] =
        &["x1", "v1", "x2", "v2", "x3", "v3", "x4", "v4", "x5", "v5"];
    fn coeffs(&self, t: f64) -> S::Coeffs {
        self.0.coeffs(t)
    }
    #[inline]
    fn drift(&self, t: f64, c: &S::Coeffs, x: &State<10>, out: &mut State<10>) {
        let mut o = State::<2>::zeros();
        for i in 0..5 {
            self.0
                .drift(t, c, &State::<2>::new(x[2 * i], x[2 * i + 1]), &mut o);
            out[2 * i] = o[0];
            out[2 * i + 1] = o[1];
        }
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.0.next_discontinuity(t)
    }
    fn observe(&self, _t: f64, x: &State<10>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

/// `(x₁, …, x₅)` stacked for [`Five`].
#[inline]
pub(crate) fn stack(x: [State<2>; 5]) -> State<10> {
    State::<10>::from_fn(|r, _| x[r / 2][r % 2])
}

/// Copy `k` of a stacked state.
#[inline]
pub(crate) fn copy(x: &State<10>, k: usize) -> State<2> {
    State::<2>::new(x[2 * k], x[2 * k + 1])
}
