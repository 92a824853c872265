use crate::error::Result;
use crate::system::{State, System};

use super::Trajectory;

/// Classical fixed-step fourth-order Runge–Kutta. Steps are shortened to land exactly on
/// every known discontinuity of the system and on every requested output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    step: f64,
    land_on_discontinuities: bool,
}

impl Rk4 {
    /// Nominal step `h > 0`.
    pub fn new(step: f64) -> Result<Self> {
        todo!()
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
    /// One RK4 step of size `h` from `(t, x)`, in place. No checks.
    #[inline]
    pub fn step<S: System<N>, const N: usize>(&self, system: &S, t: f64, h: f64, x: &mut State<N>) {
        todo!()
    }
    /// Integrate from `(t0, x0)` to `t1`, recording every step.
    pub fn solve<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        t1: f64,
    ) -> Result<Trajectory<N>> {
        todo!()
    }
    /// The states at the times of `grid` (increasing; `grid[0]` is the start time, where the
    /// state is `x0`).
    pub fn solve_to_grid<S: System<N>, const N: usize>(
        &self,
        system: &S,
        x0: State<N>,
        grid: &[f64],
    ) -> Result<Vec<State<N>>> {
        todo!()
    }
}
