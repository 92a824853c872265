//! Integrators. Deterministic: fixed-step RK4 and adaptive Dormand–Prince 5(4) with dense
//! output and event location. Stochastic ([`sde`]): Euler–Maruyama, symplectic
//! Euler–Maruyama, stochastic Heun, Milstein, SRA1 and SRA3. All make their steps land on
//! every known discontinuity of the system
//! ([`crate::system::System::next_discontinuity`]).
//!
//! # Steps at a discontinuity
//!
//! A step that ends on a discontinuity `t_d` evaluates its last stage a few ulp before
//! `t_d`, and the step that starts there evaluates its first stage a few ulp after it, so
//! every stage of a step sees the same smooth piece of the drift whichever one-sided value
//! the system returns exactly at `t_d`. The time shift (about `8 ε max(|t|, h)`) is far
//! below any truncation error.
//!
//! Two targets (an output time, a discontinuity, the end) closer together than about
//! `1e-12 h + 16 ε |t|` are merged: the step lands on the output time or the end, and
//! the discontinuity is taken to happen there.

// NaN-safe negated comparisons (`!(h > 0.0)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod dopri;
pub(crate) mod event;
mod rk4;
pub mod sde;
mod trajectory;

pub use dopri::{DormandPrince, DormandPrinceOptions, StepOutcome, Tolerances};
pub use event::{Direction, Event, EventFn, Threshold};
pub use rk4::Rk4;
pub use trajectory::Trajectory;

use crate::system::{State, System};

/// Most discontinuities skipped at once when several lie within the merge distance.
const MAX_MERGED_SWITCHES: usize = 64;

/// The first known discontinuity strictly after `t`; `+∞` when there is none or the
/// system's answer is unusable (NaN, not after `t`).
#[inline]
pub(crate) fn next_disc<S: System<N>, const N: usize>(system: &S, t: f64) -> f64 {
    match system.next_discontinuity(t) {
        Some(d) if d > t => d,
        _ => f64::INFINITY,
    }
}

/// How far inside a step of length `h` ending (or starting) at `t` a one-sided stage is
/// evaluated.
#[inline]
pub(crate) fn inside(t: f64, h: f64) -> f64 {
    (8.0 * f64::EPSILON * t.abs().max(h.abs())).min(0.25 * h.abs())
}

/// Whether every component is finite.
#[inline]
pub(crate) fn all_finite<const N: usize>(x: &State<N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// The first non-finite component of `x`, if any.
#[inline]
pub(crate) fn first_non_finite<const N: usize>(x: &State<N>) -> Option<f64> {
    x.iter().copied().find(|v| !v.is_finite())
}

/// Tracks the next known discontinuity ahead of the current time and whether the current
/// time sits on one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Switches {
    /// Next discontinuity strictly ahead (more than the merge distance), or `+∞`.
    pub next: f64,
    /// Whether the current time is (within the merge distance) a discontinuity.
    pub at_start: bool,
}

impl Switches {
    /// The tracker at the start time `t0`.
    pub fn new<S: System<N>, const N: usize>(system: &S, t0: f64, merge: f64) -> Self {
        let below = t0.next_down();
        let before = if below.is_finite() {
            next_disc(system, below)
        } else {
            f64::INFINITY
        };
        let mut s = Self {
            next: next_disc(system, t0),
            at_start: (before - t0).abs() <= merge,
        };
        s.skip(system, t0, merge);
        s
    }

    /// Skip the discontinuities within `merge` of `t` (they count as being at `t`).
    #[inline]
    pub fn skip<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        let mut k = 0;
        while self.next - t <= merge && k < MAX_MERGED_SWITCHES {
            self.at_start = true;
            self.next = next_disc(system, self.next);
            k += 1;
        }
    }

    /// A step landed on a discontinuity at `t`.
    #[inline]
    pub fn landed<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        self.at_start = true;
        self.next = next_disc(system, t);
        self.skip(system, t, merge);
    }
}
