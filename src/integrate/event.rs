//! Events located by the adaptive integrator on its dense output.
use crate::system::State;

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either.
    Either,
}

/// A scalar event function `e(t, x)` whose roots the integrator locates.
pub trait Event<const N: usize>: core::fmt::Debug {
    /// The event function.
    fn value(&self, t: f64, x: &State<N>) -> f64;
    /// Which crossings count (default: either).
    fn direction(&self) -> Direction {
        Direction::Either
    }
    /// Whether integration stops at this event (default: no).
    fn terminal(&self) -> bool {
        false
    }
}

/// `x[index] − level` crossing `0`: e.g. a backlash boundary `δ = ±b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    /// State component.
    pub index: usize,
    /// Level.
    pub level: f64,
    /// Which crossings count.
    pub direction: Direction,
}

impl Threshold {
    /// The two backlash boundaries `x[index] = ±b`.
    pub fn backlash(index: usize, half_gap: f64) -> [Threshold; 2] {
        [
            Threshold {
                index,
                level: half_gap,
                direction: Direction::Either,
            },
            Threshold {
                index,
                level: -half_gap,
                direction: Direction::Either,
            },
        ]
    }
}

impl<const N: usize> Event<N> for Threshold {
    fn value(&self, _t: f64, x: &State<N>) -> f64 {
        x[self.index] - self.level
    }
    fn direction(&self) -> Direction {
        self.direction
    }
}

/// A user event given by a closure.
pub struct EventFn<F> {
    /// The closure `e(t, x)`.
    pub f: F,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether integration stops here.
    pub terminal: bool,
}

impl<F> core::fmt::Debug for EventFn<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("EventFn")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish()
    }
}

impl<F: Fn(f64, &State<N>) -> f64, const N: usize> Event<N> for EventFn<F> {
    fn value(&self, t: f64, x: &State<N>) -> f64 {
        (self.f)(t, x)
    }
    fn direction(&self) -> Direction {
        self.direction
    }
    fn terminal(&self) -> bool {
        self.terminal
    }
}
