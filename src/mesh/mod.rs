//! Mesh elements: time-varying mesh stiffness, backlash, damping, friction and gear
//! geometry (Eqs. 2.5–2.18, 3.5–3.10).

mod backlash;
mod damping;
mod friction;
mod geometry;
mod parts;
mod stiffness;

pub use backlash::Backlash;
pub use damping::{ContactDamping, ContactForm, ViscousDamping};
pub use friction::{Friction, FrictionFactors, RollAngle};
pub use geometry::{DiscPair, DiscPairInputs, LumpedPair, LumpedPairInputs};
pub use parts::Mesh;
pub use stiffness::{
    ConstantStiffness, FourierStiffness, Interpolation, SquareWave, TabulatedStiffness,
};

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

/// The first point of the lattice `offset + n · period` (`n` an integer) strictly after
/// `x`, in O(1) with floor arithmetic. Guarded against rounding: for finite `x` the result
/// is always `> x` (at worst the next float after `x`, when the lattice spacing is below
/// the float spacing at `x`). `None` for a non-finite `x`.
#[inline]
pub(crate) fn next_on_lattice(x: f64, period: f64, offset: f64) -> Option<f64> {
    if !x.is_finite() {
        return None;
    }
    let n = ((x - offset) / period).floor();
    if n.is_finite() {
        // the exact answer is offset + (n + 1) period; rounding in n may shift it by one
        for k in [-1.0, 0.0, 1.0, 2.0, 3.0] {
            let c = offset + (n + k) * period;
            if c > x {
                return Some(c);
            }
        }
    }
    Some(x.next_up())
}
