//! Deterministic integrators: fixed-step RK4 and adaptive Dormand–Prince 5(4) with dense
//! output and event location. Both make their steps land on every known discontinuity
//! of the system ([`crate::system::System::next_discontinuity`]).

mod dopri;
mod event;
mod rk4;
pub mod sde;
mod trajectory;

pub use dopri::{DormandPrince, DormandPrinceOptions, StepOutcome, Tolerances};
pub use event::{Direction, Event, EventFn, Threshold};
pub use rk4::Rk4;
pub use trajectory::Trajectory;
