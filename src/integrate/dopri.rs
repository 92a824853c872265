use crate::error::Result;
use crate::system::{State, System};

use super::{Event, Trajectory};

/// Relative and absolute tolerances of an adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    rtol: f64,
    atol: f64,
}

impl Tolerances {
    /// `rtol > 0`, `atol >= 0`.
    pub fn new(rtol: f64, atol: f64) -> Result<Self> {
        todo!()
    }
}

/// Options of [`DormandPrince`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DormandPrinceOptions {
    /// Tolerances.
    pub tolerances: Tolerances,
    /// First step (`None`: chosen automatically).
    pub initial_step: Option<f64>,
    /// Largest step.
    pub max_step: f64,
    /// Step budget.
    pub max_steps: usize,
}

/// What one call of [`DormandPrince::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum StepOutcome {
    /// An ordinary accepted step.
    Step,
    /// The step ended on a known discontinuity of the system.
    Discontinuity,
    /// The step was cut at a located event (index into the events, in the order added).
    Event {
        /// Which event.
        index: usize,
    },
    /// The end time was reached; further calls do nothing.
    Finished,
}

/// Adaptive Dormand–Prince 5(4) with FSAL, dense output of order 4, steps that land on
/// known discontinuities, and event location on the dense output.
pub struct DormandPrince<'a, S, const N: usize> {
    system: &'a S,
    t: f64,
    x: State<N>,
    t_end: f64,
    options: DormandPrinceOptions,
    events: Vec<Box<dyn Event<N> + 'a>>,
}

impl<S, const N: usize> core::fmt::Debug for DormandPrince<'_, S, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DormandPrince")
            .field("t", &self.t)
            .field("x", &self.x)
            .field("t_end", &self.t_end)
            .finish()
    }
}

impl<'a, S: System<N>, const N: usize> DormandPrince<'a, S, N> {
    /// A stepper from `(t0, x0)` to `t_end`.
    pub fn new(
        system: &'a S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
        options: DormandPrinceOptions,
    ) -> Result<Self> {
        todo!()
    }
    /// Add an event to locate.
    pub fn with_event(mut self, event: impl Event<N> + 'a) -> Self {
        self.events.push(Box::new(event));
        self
    }
    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Current state.
    pub fn state(&self) -> &State<N> {
        &self.x
    }
    /// Take one step.
    pub fn step(&mut self) -> Result<StepOutcome> {
        todo!()
    }
    /// Dense output at `t` within the last step.
    pub fn dense(&self, t: f64) -> Result<State<N>> {
        todo!()
    }
    /// Run to the end, recording every step end (and event point).
    pub fn solve(self) -> Result<Trajectory<N>> {
        todo!()
    }
    /// Run to the end and return the states at `grid` (increasing, within `[t0, t_end]`),
    /// from the dense output.
    pub fn solve_to_grid(self, grid: &[f64]) -> Result<Vec<State<N>>> {
        todo!()
    }
}
