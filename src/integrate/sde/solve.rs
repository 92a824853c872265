//! Fixed-step drivers: one path from an injected RNG, or on a stored Brownian path.

// Negated comparisons are deliberate: `!(a < b)` is true when either side is NaN, which is
// what makes every check here NaN-safe (DESIGN principle 1).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::{ConfigError, RunError};
use rand::Rng;

use super::{BrownianPath, Increment, SdeScheme};
use crate::check;
use crate::error::{Error, Result};
use crate::integrate::{check_fixed_steps, check_recorded_samples, merge_distance};
use crate::integrate::{Clock, StepOutcome, Stepper as StepperContract, TimeGrid, Trajectory};
use crate::limits::DEFAULT_MAX_STEPS;
use crate::system::{State, StochasticSystem};

#[inline]
fn check_state<const N: usize>(name: &'static str, x: &State<N>) -> Result<()> {
    for v in x.iter() {
        check::finite(name, *v)?;
    }
    Ok(())
}

/// A fixed-step SDE integrator: a scheme and a nominal step `h`.
///
/// Steps are shortened to land exactly on every known discontinuity of the system
/// ([`crate::system::System::next_discontinuity`]) and on every requested output time.
/// A remaining gap below `1e-12 h + 4 ε |t|` is closed by snapping, so there
/// is never a sliver step. The Brownian increment of each step is drawn from the injected
/// RNG for the **actual** length of the step ([`Increment::sample`], `M` or `2M` normals
/// per step in the documented order), so a run is a pure function of the RNG's state.
///
/// # Step budget
///
/// A run stops with [`RunError::TooManySteps`](crate::RunError::TooManySteps) after [`SdeSolver::max_steps`] steps (default
/// [`DEFAULT_MAX_STEPS`]); one whose span alone needs more nominal steps is refused
/// before the first step (so `solve(.., 0.0, x0, 1e300, ..)` with `h = 1e-6` returns at
/// once). [`SdeSolver::solve`] records every step and also refuses more than
/// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) samples.
///
/// # Example
///
/// A noisy linear oscillator `ẍ + 0.2 ẋ + x = 0.5 ξ` integrated with SRA1:
///
/// ```
/// use geardyn::integrate::sde::{SdeSolver, Sra1};
/// use geardyn::system::{NoiseKind, State, StochasticSystem, System};
/// use nalgebra::SMatrix;
/// use rand::SeedableRng;
///
/// #[derive(Debug)]
/// struct Noisy;
/// impl System<2> for Noisy {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -0.2 * x[1] - x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out.copy_from_slice(x.as_slice());
///     }
/// }
/// impl StochasticSystem<2, 1> for Noisy {
///     fn noise_kind(&self) -> NoiseKind {
///         NoiseKind::Additive
///     }
///     fn diffusion(&self, _t: f64, _c: &(), _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
///         out[(0, 0)] = 0.0;
///         out[(1, 0)] = 0.5;
///     }
/// }
///
/// let solver = SdeSolver::new(Sra1, 0.01).unwrap();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
/// let grid = [0.0, 0.5, 1.0, 1.5, 2.0];
/// let xs = solver
///     .solve_to_grid(&Noisy, State::<2>::new(1.0, 0.0), &grid, &mut rng)
///     .unwrap();
/// assert_eq!(xs.len(), grid.len());
/// assert_eq!(xs[0], State::<2>::new(1.0, 0.0));
/// assert!(xs.iter().all(|x| x.iter().all(|v| v.is_finite())));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdeSolver<Sch> {
    scheme: Sch,
    step: f64,
    max_steps: usize,
}

impl<Sch: SdeScheme> SdeSolver<Sch> {
    /// A solver with the given scheme and nominal step `step > 0`.
    ///
    /// # Errors
    /// `step` NaN or infinite (`NotFinite`) or `<= 0` (`NotPositive`).
    pub fn new(scheme: Sch, step: f64) -> Result<Self> {
        check::positive("step", step)?;
        Ok(Self {
            scheme,
            step,
            max_steps: DEFAULT_MAX_STEPS,
        })
    }

    /// The step budget of one run (`>= 1`; default [`DEFAULT_MAX_STEPS`]).
    ///
    /// # Errors
    /// `max_steps` 0 (`TooFew`).
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }

    /// The step budget.
    pub fn step_budget(&self) -> usize {
        self.max_steps
    }

    /// The scheme.
    pub fn scheme(&self) -> Sch {
        self.scheme
    }

    /// The nominal step.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// A stepper from `(t0, x0)` to `t_end` that draws its increments from `rng` (owned;
    /// pass `&mut rng` to keep the generator), which the caller drives
    /// ([`StepperContract::step`], [`StepperContract::advance_to`]; the contract is
    /// [`crate::integrate::Stepper`]).
    ///
    /// # Errors
    /// The scheme does not apply to the system's noise (`SchemeNotApplicable`); an empty,
    /// reversed or non-finite interval; a step larger than `t_end − t0`
    /// (`StepLargerThanHorizon`); a span that needs more nominal steps than the budget
    /// (`TooManySteps`); a non-finite `x0` (`NotFinite`, name `x0`).
    pub fn stepper<'a, S, R, const N: usize, const M: usize>(
        &self,
        system: &'a S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
        rng: R,
    ) -> Result<Stepper<'a, Sch, S, R, N, M>>
    where
        S: StochasticSystem<N, M>,
        R: Rng,
    {
        self.scheme.check(system)?;
        check::interval(t0, t_end)?;
        let span = t_end - t0;
        check_fixed_steps(
            self.step,
            span,
            self.max_steps,
            t_end,
            "the interval t_end − t0",
        )?;
        check_state("x0", &x0)?;
        Ok(Stepper {
            scheme: self.scheme,
            system,
            clock: FixedSteps::new(system, t0, self.step, t_end),
            x: x0,
            t_end,
            steps: 0,
            max_steps: self.max_steps,
            rng,
        })
    }

    /// Integrate one path from `(t0, x0)` to `t1`, recording every step (times and
    /// states, starting with `(t0, x0)`): [`StepperContract::solve`] of
    /// [`SdeSolver::stepper`].
    ///
    /// # Errors
    /// As [`SdeSolver::stepper`]; more than [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) samples to record (`TooLarge`);
    /// `NonFiniteState` if the state becomes NaN or infinite; `TooManySteps` if the budget
    /// is spent.
    pub fn solve<S, R, const N: usize, const M: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        t1: f64,
        rng: &mut R,
    ) -> Result<Trajectory<N>>
    where
        S: StochasticSystem<N, M>,
        R: Rng + ?Sized,
    {
        let stepper = self.stepper(system, t0, x0, t1, &mut *rng)?;
        check_recorded_samples(self.step, t1 - t0)?;
        stepper.solve()
    }

    /// Integrate one path from `(grid[0], x0)` and return the states at the times of
    /// `grid` ([`TimeGrid`] contract; the first entry is `x0`; a grid of one time returns
    /// `[x0]`). Every grid time is landed on exactly, as is every known discontinuity
    /// ([`StepperContract::solve_to_grid`] of [`SdeSolver::stepper`]).
    ///
    /// # Errors
    /// Those of [`TimeGrid::check`] (`TooFew`, `NotFinite`, `NotIncreasing`, name `grid`),
    /// a step larger
    /// than the grid's span (`StepLargerThanHorizon`), a non-finite `x0`, a scheme that
    /// does not apply (`SchemeNotApplicable`), a state that becomes non-finite
    /// (`NonFiniteState`), the step budget exceeded (`TooManySteps`, before the first step
    /// when the span alone needs more nominal steps).
    pub fn solve_to_grid<S, G, R, const N: usize, const M: usize>(
        &self,
        system: &S,
        x0: State<N>,
        grid: &G,
        rng: &mut R,
    ) -> Result<Vec<State<N>>>
    where
        S: StochasticSystem<N, M>,
        G: AsRef<[f64]> + ?Sized,
        R: Rng + ?Sized,
    {
        let grid = grid.as_ref();
        TimeGrid::check(grid)?;
        if grid.len() == 1 {
            self.scheme.check(system)?;
            check_state("x0", &x0)?;
            return Ok(vec![x0]);
        }
        self.stepper(system, grid[0], x0, grid[grid.len() - 1], &mut *rng)?
            .solve_to_grid(grid)
    }
}

/// The step times of a fixed-step driver: nominal steps, shortened to land on every known
/// discontinuity and on each target, as the [`Clock`]'s planner decides (merge distance
/// `1e-12 h + 4 ε |t|`). The sequence depends on time alone, so the single-path [`Stepper`] and the
/// ensemble's lockstep batches step through the same times.
#[derive(Debug, Clone)]
pub(crate) struct FixedSteps {
    pub(crate) h: f64,
    pub(crate) t: f64,
    clock: Clock,
}

impl FixedSteps {
    /// The steps from `t0` with nominal step `h`, for a run that ends at `t_end`.
    pub(crate) fn new<S: StochasticSystem<N, M>, const N: usize, const M: usize>(
        system: &S,
        t0: f64,
        h: f64,
        t_end: f64,
    ) -> Self {
        Self {
            h,
            t: t0,
            clock: Clock::forward(system, t0, merge_distance(h, t0, t_end)),
        }
    }

    /// The next step toward `target`: `(start, length, outcome)`, advancing to the step's
    /// end; `None` once `target` is reached.
    ///
    /// # Errors
    /// `StepSizeTooSmall` if the step is below the resolution of `t`.
    #[inline]
    pub(crate) fn next<S: StochasticSystem<N, M>, const N: usize, const M: usize>(
        &mut self,
        system: &S,
        target: f64,
    ) -> Result<Option<(f64, f64, StepOutcome)>> {
        let t = self.t;
        if !(t < target) {
            return Ok(None);
        }
        // Not `Clock::plan`: where a discontinuity lies within the merge distance of the
        // target without being on it, this lands on the target without a switch or on the
        // discontinuity, as the fixed-step SDE runs always have (the ensemble's numbers
        // depend on it).
        let tol = merge_distance(self.h, t, target);
        let mut end = t + self.h;
        let d = self.clock.next();
        let mut switch = d <= end + tol;
        if switch {
            end = d;
        }
        if target <= end + tol {
            if switch && end > target + tol {
                switch = false;
            }
            end = target;
        }
        let h = end - t;
        if !(h > 0.0) {
            return Err(Error::Run(RunError::StepSizeTooSmall {
                time: t,
                step: self.h,
            }));
        }
        self.t = end;
        if !switch {
            return Ok(Some((t, h, StepOutcome::Step)));
        }
        self.clock
            .landed(system, end, merge_distance(self.h, end, end));
        Ok(Some((t, h, StepOutcome::Discontinuity)))
    }
}

/// A single path being integrated by a fixed-step scheme, driven by the caller
/// (made by [`SdeSolver::stepper`]; the contract is [`crate::integrate::Stepper`]). It
/// owns (or borrows) the RNG its increments come from.
#[derive(Debug)]
pub struct Stepper<'a, Sch, S, R, const N: usize, const M: usize> {
    scheme: Sch,
    system: &'a S,
    clock: FixedSteps,
    x: State<N>,
    t_end: f64,
    steps: u64,
    max_steps: usize,
    rng: R,
}

impl<Sch, S, R, const N: usize, const M: usize> Stepper<'_, Sch, S, R, N, M>
where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
    R: Rng,
{
    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The RNG.
    pub fn rng(&mut self) -> &mut R {
        &mut self.rng
    }

    #[inline]
    fn step_toward(&mut self, target: f64) -> Result<StepOutcome> {
        if !(self.clock.t < target) {
            return Ok(StepOutcome::Finished);
        }
        if self.steps >= self.max_steps as u64 {
            return Err(Error::Run(RunError::TooManySteps {
                time: self.clock.t,
                max_steps: self.max_steps,
            }));
        }
        let Some((t, h, outcome)) = self.clock.next(self.system, target)? else {
            return Ok(StepOutcome::Finished);
        };
        let inc = Increment::<M>::sample(h, Sch::NEEDS_I10, &mut self.rng);
        self.scheme.step(self.system, t, h, &mut self.x, &inc);
        self.steps += 1;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(Error::Run(RunError::NonFiniteState { time: self.clock.t }));
        }
        Ok(outcome)
    }
}

impl<Sch, S, R, const N: usize, const M: usize> StepperContract<N> for Stepper<'_, Sch, S, R, N, M>
where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
    R: Rng,
{
    fn t(&self) -> f64 {
        self.clock.t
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
        if !(t.is_finite() && t >= self.clock.t) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: t,
                start: self.clock.t,
                end: self.t_end,
            }));
        }
        self.t_end = t;
        Ok(())
    }

    fn is_finished(&self) -> bool {
        !(self.clock.t < self.t_end)
    }

    /// One step toward the end time: nominal, or shortened to land on the next known
    /// discontinuity or on the end time. Draws the step's increment from the RNG.
    ///
    /// # Errors
    /// `NonFiniteState` if the state becomes non-finite; `StepSizeTooSmall` if the step
    /// is below the resolution of `t` (no progress possible); `TooManySteps` once the
    /// solver's step budget is spent.
    fn step(&mut self) -> Result<StepOutcome> {
        self.step_toward(self.t_end)
    }

    /// Step until the time is exactly `target` (landing on it and on every discontinuity
    /// before it).
    ///
    /// # Errors
    /// `target` before the current time or after the end time, or not finite
    /// (`TimeOutOfRange`); as [`StepperContract::step`].
    fn advance_to(&mut self, target: f64) -> Result<()> {
        if !(target >= self.clock.t && target <= self.t_end) {
            return Err(Error::Config(ConfigError::TimeOutOfRange {
                time: target,
                start: self.clock.t,
                end: self.t_end,
            }));
        }
        while self.step_toward(target)? != StepOutcome::Finished {}
        Ok(())
    }
}

/// Integrate one path on a stored Brownian path, with the exact increments of the
/// coarse grid of step `H = factor · path.step()` ([`BrownianPath::coarse`]): the
/// building block of a strong-convergence study, where every step size sees the same
/// realisation of `W`. Returns the states at every coarse node `t0 + i H`.
///
/// The grid cannot be refined, so every known discontinuity of the system in the path's
/// span must lie on it (within `1e-9 H`); systems without discontinuities always qualify.
///
/// # Errors
/// `factor` 0 or not dividing the path's length (`TooFew`, `IndivisibleSteps`); a
/// discontinuity off the coarse grid (`DiscontinuityOffGrid`); a scheme that does not
/// apply (`SchemeNotApplicable`); a non-finite `x0`; `NonFiniteState`.
pub fn solve_on_path<Sch, S, const N: usize, const M: usize>(
    scheme: &Sch,
    system: &S,
    x0: State<N>,
    path: &BrownianPath<M>,
    factor: usize,
) -> Result<Trajectory<N>>
where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
{
    scheme.check(system)?;
    check_state("x0", &x0)?;
    let increments = path.coarse(factor)?;
    let big_h = factor as f64 * path.step();
    let t0 = path.t0();
    for d in system.discontinuities(t0, path.t_end()) {
        let r = (d - t0) / big_h;
        if !((r - r.round()).abs() <= 1e-9) {
            return Err(Error::Config(ConfigError::DiscontinuityOffGrid {
                time: d,
                step: big_h,
                start: t0,
            }));
        }
    }
    let mut out = Trajectory {
        t: Vec::with_capacity(increments.len() + 1),
        x: Vec::with_capacity(increments.len() + 1),
    };
    let mut x = x0;
    out.t.push(t0);
    out.x.push(x);
    for (i, inc) in increments.iter().enumerate() {
        let t = t0 + i as f64 * big_h;
        scheme.step(system, t, big_h, &mut x, inc);
        let t_next = t0 + (i + 1) as f64 * big_h;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Error::Run(RunError::NonFiniteState { time: t_next }));
        }
        out.t.push(t_next);
        out.x.push(x);
    }
    Ok(out)
}
