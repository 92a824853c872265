//! The discontinuity clock shared by every stepper.

use crate::error::RunError;
use crate::error::{Error, Result};
use crate::system::System;

/// Most discontinuities skipped at once when several lie within the merge distance.
const MAX_MERGED: usize = 64;

/// The first known discontinuity strictly after `t`; `+∞` when there is none or the
/// system's answer is unusable (NaN, not after `t`).
#[inline]
fn next_after<S: System<N>, const N: usize>(system: &S, t: f64) -> f64 {
    match system.next_discontinuity(t) {
        Some(d) if d > t => d,
        _ => f64::INFINITY,
    }
}

/// Tracks the known discontinuities of a [`System`] (from
/// [`System::next_discontinuity`]) ahead of the current time of a run, forward or
/// backward in time, so that a stepper can make its steps land on them.
///
/// It knows the next discontinuity ahead ([`Clock::next`], `±∞` if there is none) and
/// whether the current time sits on one ([`Clock::at_start`]). Discontinuities closer to
/// the current time than the *merge distance* a stepper passes count as being at the
/// current time (they are skipped, at most 64 at once): the stepper lands on one target
/// for all of them. The merge distances of the crate's steppers are `1e-12 |h| + 16 ε |t|`
/// (RK4), `16 ε |t|` (Dormand–Prince) and `1e-12 h + 4 ε |t|` (SDE schemes).
///
/// A step that ends on a discontinuity evaluates its last stage [`Clock::inside`] before
/// it, and the step that starts there its first stage as far after it, so every stage of
/// a step sees one smooth piece of the vector field ([`Clock::stage_ends`]).
///
/// Running backward (`t_end < t0`), the clock collects the discontinuities of
/// `[t_end, t0]` when it is made (each costs one step, so their number is bounded by the
/// step budget).
///
/// # Example
///
/// ```
/// use geardyn::integrate::Clock;
/// use geardyn::system::{State, System};
///
/// /// Switches at every integer time.
/// #[derive(Debug)]
/// struct Ticks;
/// impl System<1> for Ticks {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
///         out[0] = 1.0;
///     }
///     fn next_discontinuity(&self, t: f64) -> Option<f64> {
///         Some(t.floor() + 1.0)
///     }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
///         out[0] = x[0];
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// let forward = Clock::new(&Ticks, 0.5, 3.0, 1e-12, usize::MAX)?;
/// assert_eq!(forward.next(), 1.0);
/// assert!(!forward.at_start());
///
/// let mut backward = Clock::new(&Ticks, 2.0, 0.5, 1e-12, usize::MAX)?;
/// assert!(backward.at_start()); // t0 = 2 is a switch
/// assert_eq!(backward.next(), 1.0);
/// backward.landed(&Ticks, 1.0, 1e-12);
/// assert_eq!(backward.next(), f64::NEG_INFINITY); // none in [0.5, 1)
/// # Ok(())
/// # }
/// ```
#[derive(Debug, PartialEq)]
pub struct Clock {
    forward: bool,
    /// Whether discontinuities are tracked at all.
    enabled: bool,
    /// Next discontinuity ahead (more than the merge distance), or `±∞`.
    next: f64,
    /// Whether the current time is (within the merge distance) a discontinuity.
    at_start: bool,
    /// Backward: the discontinuities still ahead (below the current time), increasing.
    behind: Vec<f64>,
}

impl Clone for Clock {
    fn clone(&self) -> Self {
        Self {
            forward: self.forward,
            enabled: self.enabled,
            next: self.next,
            at_start: self.at_start,
            behind: self.behind.clone(),
        }
    }

    /// Reuses the allocation of the collected discontinuities.
    fn clone_from(&mut self, source: &Self) {
        self.forward = source.forward;
        self.enabled = source.enabled;
        self.next = source.next;
        self.at_start = source.at_start;
        self.behind.clone_from(&source.behind);
    }
}

impl Clock {
    /// The clock of a run from `t0` toward `t_end` (either side of `t0`), with the merge
    /// distance `merge` at the start.
    ///
    /// # Errors
    ///
    /// Backward only: [`RunError::TooManySteps`](crate::RunError::TooManySteps) (with `max_steps = budget`) if `[t_end, t0]`
    /// holds more than `budget` discontinuities.
    pub fn new<S: System<N>, const N: usize>(
        system: &S,
        t0: f64,
        t_end: f64,
        merge: f64,
        budget: usize,
    ) -> Result<Self> {
        if !(t_end < t0) {
            return Ok(Self::forward(system, t0, merge));
        }
        let mut behind = Vec::new();
        let from = t_end - merge;
        let mut d = if from.is_finite() {
            next_after(system, from.next_down())
        } else {
            f64::INFINITY
        };
        while d <= t0 + merge {
            if behind.len() >= budget {
                return Err(Error::Run(RunError::TooManySteps {
                    time: d,
                    max_steps: budget,
                }));
            }
            behind.push(d);
            d = next_after(system, d);
        }
        let mut clock = Self {
            forward: false,
            enabled: true,
            next: f64::NEG_INFINITY,
            at_start: false,
            behind,
        };
        clock.skip_backward(t0, merge);
        Ok(clock)
    }

    /// The clock of a run forward from `t0` (never fails).
    pub fn forward<S: System<N>, const N: usize>(system: &S, t0: f64, merge: f64) -> Self {
        let below = t0.next_down();
        let before = if below.is_finite() {
            next_after(system, below)
        } else {
            f64::INFINITY
        };
        let mut clock = Self {
            forward: true,
            enabled: true,
            next: next_after(system, t0),
            at_start: (before - t0).abs() <= merge,
            behind: Vec::new(),
        };
        clock.skip_forward(system, t0, merge);
        clock
    }

    /// A clock that knows no discontinuity (to step blindly across them).
    pub fn disabled(forward: bool) -> Self {
        Self {
            forward,
            enabled: false,
            next: if forward {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            at_start: false,
            behind: Vec::new(),
        }
    }

    /// The next discontinuity ahead, `+∞` (forward) or `−∞` (backward) if none is known.
    #[inline]
    pub fn next(&self) -> f64 {
        self.next
    }

    /// Whether the current time is a discontinuity (a step from it nudges its first stage).
    #[inline]
    pub fn at_start(&self) -> bool {
        self.at_start
    }

    /// Whether the clock runs forward in time.
    #[inline]
    pub fn is_forward(&self) -> bool {
        self.forward
    }

    /// Whether the clock tracks discontinuities ([`Clock::disabled`] does not).
    #[inline]
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// How far ahead of the current time `t` the next discontinuity lies, in the
    /// direction of the run (`+∞` if there is none).
    #[inline]
    pub fn ahead(&self, t: f64) -> f64 {
        if self.forward {
            self.next - t
        } else {
            t - self.next
        }
    }

    /// A step landed on a discontinuity at `t`: the next one is looked up (those within
    /// `merge` of `t` count as being at `t`).
    #[inline]
    pub fn landed<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        if !self.enabled {
            return;
        }
        self.at_start = true;
        if self.forward {
            self.next = next_after(system, t);
            self.skip_forward(system, t, merge);
        } else {
            self.skip_backward(t, merge);
        }
    }

    /// A step ended off any discontinuity.
    #[inline]
    pub fn left(&mut self) {
        self.at_start = false;
    }

    /// How far inside a step of length `h` ending (or starting) at `t` a one-sided stage
    /// is evaluated: `min(8 ε max(|t|, |h|), |h| / 4)`.
    #[inline]
    pub fn inside(t: f64, h: f64) -> f64 {
        (8.0 * f64::EPSILON * t.abs().max(h.abs())).min(0.25 * h.abs())
    }

    /// The times of the first and last stage of a step from `t` to `t_next` (either
    /// direction): nudged [`Clock::inside`] the step at a discontinuity (`at_start` for the
    /// start, `on_switch` for the end), the step's ends otherwise.
    #[inline]
    pub fn stage_ends(t: f64, t_next: f64, at_start: bool, on_switch: bool) -> (f64, f64) {
        let h = t_next - t;
        let first = if !at_start {
            t
        } else if h >= 0.0 {
            t + Self::inside(t, h)
        } else {
            t - Self::inside(t, h)
        };
        let last = if !on_switch {
            t_next
        } else if h >= 0.0 {
            t_next - Self::inside(t_next, h)
        } else {
            t_next + Self::inside(t_next, h)
        };
        (first, last)
    }

    fn skip_forward<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        let mut k = 0;
        while self.next - t <= merge && k < MAX_MERGED {
            self.at_start = true;
            self.next = next_after(system, self.next);
            k += 1;
        }
    }

    fn skip_backward(&mut self, t: f64, merge: f64) {
        let mut k = 0;
        while let Some(&d) = self.behind.last() {
            if d - t > merge {
                // past the current time (collected up to `t0 + merge`)
                self.behind.pop();
                continue;
            }
            if !(t - d <= merge) || k >= MAX_MERGED {
                break;
            }
            self.at_start = true;
            self.behind.pop();
            k += 1;
        }
        self.next = self.behind.last().copied().unwrap_or(f64::NEG_INFINITY);
    }
}
