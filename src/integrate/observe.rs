//! Observers: analysers that read the steps of any stepper.

use crate::error::Result;
use crate::system::State;

use super::{StepOutcome, Stepper};

/// Reads the steps of a run ([`observe`]): the start, then every step from `(t0, x0)` to
/// `(t1, x1)` with its [`StepOutcome`]. The analysers of [`crate::analysis`] that follow
/// a run (Poincaré crossings of a hyperplane or a threshold, the center distance) are
/// observers, so they work alike on an RK4 or Dormand–Prince run and on an SDE path.
///
/// A pair `(A, B)` of observers is an observer (both see every step).
pub trait Observer<const N: usize> {
    /// The run starts at `(t, x)`.
    fn start(&mut self, t: f64, x: &State<N>) {
        let _ = (t, x);
    }

    /// One step, from `(t0, x0)` (after any change through [`Stepper::state_mut`]) to
    /// `(t1, x1)`.
    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>, outcome: StepOutcome);

    /// One step with the stepper's own interpolant of it, `dense(t)` for `t` in
    /// `[t0, t1]` ([`Stepper::interpolate`]: the dense output of Dormand–Prince; `None`
    /// for a stepper without one). [`observe`] calls this. Provided: [`Observer::step`],
    /// the interpolant unused; the section observers place their points on it and
    /// otherwise on the cubic Hermite of the step's ends.
    fn dense_step(
        &mut self,
        t0: f64,
        x0: &State<N>,
        t1: f64,
        x1: &State<N>,
        outcome: StepOutcome,
        dense: &dyn Fn(f64) -> Option<State<N>>,
    ) {
        let _ = dense;
        self.step(t0, x0, t1, x1, outcome);
    }
}

impl<A: Observer<N>, B: Observer<N>, const N: usize> Observer<N> for (A, B) {
    fn start(&mut self, t: f64, x: &State<N>) {
        self.0.start(t, x);
        self.1.start(t, x);
    }
    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>, outcome: StepOutcome) {
        self.0.step(t0, x0, t1, x1, outcome);
        self.1.step(t0, x0, t1, x1, outcome);
    }
    fn dense_step(
        &mut self,
        t0: f64,
        x0: &State<N>,
        t1: f64,
        x1: &State<N>,
        outcome: StepOutcome,
        dense: &dyn Fn(f64) -> Option<State<N>>,
    ) {
        self.0.dense_step(t0, x0, t1, x1, outcome, dense);
        self.1.dense_step(t0, x0, t1, x1, outcome, dense);
    }
}

impl<O: Observer<N> + ?Sized, const N: usize> Observer<N> for &mut O {
    fn start(&mut self, t: f64, x: &State<N>) {
        (**self).start(t, x);
    }
    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>, outcome: StepOutcome) {
        (**self).step(t0, x0, t1, x1, outcome);
    }
    fn dense_step(
        &mut self,
        t0: f64,
        x0: &State<N>,
        t1: f64,
        x1: &State<N>,
        outcome: StepOutcome,
        dense: &dyn Fn(f64) -> Option<State<N>>,
    ) {
        (**self).dense_step(t0, x0, t1, x1, outcome, dense);
    }
}

/// Run `stepper` to its stop time, passing the start and every step, with the stepper's
/// interpolant of it ([`Observer::dense_step`]), to `observer`.
///
/// # Errors
///
/// Those of [`Stepper::step`].
///
/// # Example
///
/// Counting the steps that land on a discontinuity:
///
/// ```
/// use geardyn::integrate::{observe, Observer, Rk4, StepOutcome};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Kicked;
/// impl System<1> for Kicked {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
///         out[0] = if t.fract() < 0.5 { 1.0 } else { -1.0 };
///     }
///     fn next_discontinuity(&self, t: f64) -> Option<f64> {
///         Some((2.0 * t).floor() / 2.0 + 0.5)
///     }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
///         out[0] = x[0];
///     }
/// }
///
/// struct Landings(usize);
/// impl Observer<1> for Landings {
///     fn step(&mut self, _: f64, _: &State<1>, _: f64, _: &State<1>, outcome: StepOutcome) {
///         if outcome == StepOutcome::Discontinuity {
///             self.0 += 1;
///         }
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// let mut run = Rk4::new(0.03)?.stepper(&Kicked, 0.0, State::<1>::zeros(), 2.9)?;
/// let mut landings = Landings(0);
/// observe(&mut run, &mut landings)?;
/// assert_eq!(landings.0, 5); // 0.5, 1, …, 2.5
/// # Ok(())
/// # }
/// ```
pub fn observe<St, O, const N: usize>(stepper: &mut St, observer: &mut O) -> Result<()>
where
    St: Stepper<N> + ?Sized,
    O: Observer<N> + ?Sized,
{
    observer.start(stepper.t(), stepper.state());
    loop {
        let (t0, x0) = (stepper.t(), *stepper.state());
        let outcome = stepper.step()?;
        if outcome == StepOutcome::Finished {
            return Ok(());
        }
        let dense = |t: f64| stepper.interpolate(t);
        observer.dense_step(t0, &x0, stepper.t(), stepper.state(), outcome, &dense);
    }
}
