//! Mesh elements: time-varying mesh stiffness, backlash, damping, friction and gear
//! geometry (Eqs. 2.5–2.18, 3.5–3.10).

mod backlash;
mod damping;
mod friction;
mod geometry;
mod stiffness;

pub use backlash::Backlash;
pub use damping::{ContactDamping, ViscousDamping};
pub use friction::{Friction, FrictionFactors, RollAngle};
pub use geometry::{DiscPair, DiscPairInputs, LumpedPair, LumpedPairInputs};
pub use stiffness::{FourierStiffness, Interpolation, SquareWave, TabulatedStiffness};

/// A periodic mesh stiffness `k(s)` of a mesh coordinate `s`: time at constant speed,
/// or the pinion roll angle.
pub trait MeshStiffness: core::fmt::Debug {
    /// Stiffness at `s`.
    fn stiffness(&self, s: f64) -> f64;
    /// The period in `s`.
    fn period(&self) -> f64;
    /// The mean over one period.
    fn mean(&self) -> f64;
    /// The first point strictly after `s` where `k` (or its slope, for a piecewise-linear
    /// table) jumps; `None` for a smooth stiffness.
    fn next_switch(&self, s: f64) -> Option<f64>;
}
