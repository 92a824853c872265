//! Integrators. Deterministic: fixed-step RK4 (forward and backward in time) and adaptive
//! Dormand–Prince 5(4) with dense output and event location. Stochastic ([`sde`]):
//! Euler–Maruyama, symplectic Euler–Maruyama, stochastic Heun, Milstein, SRA1 and SRA3.
//!
//! Every run is a [`Stepper`] (one contract: `t`, `state`, `state_mut`, `step` →
//! [`StepOutcome`], `advance_to`, `set_stop_time`, `solve`, `solve_to_grid`), and every
//! stepper makes its steps land on every known discontinuity of the system
//! ([`crate::system::System::next_discontinuity`]) through one [`Clock`]. Output times
//! follow one contract ([`TimeGrid`]); one root finder ([`illinois_root`]) locates
//! crossings. `docs/contract.md` describes the contract.
//!
//! # Steps at a discontinuity
//!
//! A step that ends on a discontinuity `t_d` evaluates its last stage a few ulp before
//! `t_d`, and the step that starts there evaluates its first stage a few ulp after it, so
//! every stage of a step sees the same smooth piece of the drift whichever one-sided value
//! the system returns exactly at `t_d`. The time shift (about `8 ε max(|t|, h)`) is far
//! below any truncation error.
//!
//! Two targets (an output time, a discontinuity, the end) closer together than
//! `1e-12 h + 4 ε |t|` (`h` the nominal step, 0 for Dormand–Prince) are merged: the step
//! lands on the output time or the end, and the discontinuity is taken to happen there.
//! One planner ([`Clock`]) chooses the end of every step of every stepper.

// NaN-safe negated comparisons (`!(h > 0.0)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod clock;
mod dopri;
pub(crate) mod event;
pub(crate) mod grid;
mod observe;
mod rk4;
pub mod sde;
mod stepper;
mod trajectory;

pub use clock::Clock;
pub(crate) use clock::{merge_distance, Landing};
pub use dopri::{DormandPrince, DormandPrinceOptions, Tolerances};
pub use event::{illinois_root, Direction, Event, EventFn, Threshold};
pub use grid::TimeGrid;
pub use observe::{observe, Observer};
pub use rk4::{Rk4, Rk4Stages, Rk4Stepper};
pub use stepper::{StepOutcome, Stepper};
#[cfg(feature = "serde")]
pub(crate) use trajectory::check_path;
pub use trajectory::Trajectory;

use crate::system::State;

/// Whether every component is finite.
#[inline]
pub(crate) fn all_finite<const N: usize>(x: &State<N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// The checks of a fixed-step run (RK4, the SDE schemes) over `span` ending at `end`: a
/// step no longer than the span ([`ConfigError::StepLargerThanHorizon`](crate::ConfigError::StepLargerThanHorizon), `what` naming
/// the span) and a span the step budget covers
/// ([`RunError::TooManySteps`](crate::RunError::TooManySteps)).
pub(crate) fn check_fixed_steps(
    step: f64,
    span: f64,
    max_steps: usize,
    end: f64,
    what: &'static str,
) -> crate::Result<()> {
    if !(step <= span) {
        return Err(crate::Error::Config(
            crate::ConfigError::StepLargerThanHorizon {
                step,
                horizon: span,
                what,
            },
        ));
    }
    crate::check::step_budget(span, step, max_steps, end)
}

/// A fixed-step run over `span` that records every step end keeps at most
/// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) samples (`⌈span / step⌉ + 1`;
/// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge), `samples`).
pub(crate) fn check_recorded_samples(step: f64, span: f64) -> crate::Result<()> {
    let estimate = (span / step).ceil() + 1.0;
    let limit = crate::limits::MAX_SAMPLES;
    if !(estimate <= limit as f64) {
        return Err(crate::Error::Config(crate::ConfigError::TooLarge {
            name: "samples",
            value: estimate as u128,
            limit: limit as u128,
        }));
    }
    Ok(())
}

/// The first non-finite component of `x`, if any.
#[inline]
pub(crate) fn first_non_finite<const N: usize>(x: &State<N>) -> Option<f64> {
    x.iter().copied().find(|v| !v.is_finite())
}
