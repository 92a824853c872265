//! Excitations: the signals that drive a gear pair.
//!
//! Deterministic parts (constant, Fourier series — Eqs. 1.11, 2.19, 3.12, 3.18), white
//! noise given by its intensity, and the engine driving speed of Chapter 3 with its
//! exact angle and acceleration (Eqs. 3.12–3.14, 3.24–3.26).

mod diffusion;
mod drive;
mod fourier;
mod random;
mod sampled;
mod speed;
mod white_noise;

pub use diffusion::DiffusionLoad;
pub use drive::{LiteralStochasticSpeed, PinionDrive};
pub use fourier::{Constant, FourierForm, FourierSeries, Harmonic};
pub use random::{ParameterLaw, RandomParameter};
pub use sampled::{Hold, SampledNoise, Sum};
pub use speed::{DrivingSpeed, PinionMotion};
pub use white_noise::WhiteNoise;

/// A deterministic scalar signal of time, such as an external load `Φ(t)`.
pub trait Signal: core::fmt::Debug {
    /// Value at `t`.
    fn value(&self, t: f64) -> f64;

    /// The first time strictly after `t` at which the signal jumps, if any.
    #[inline]
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let _ = t;
        None
    }
}
