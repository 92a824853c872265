//! Reference problems: small systems with exact answers, shared by the crate's tests,
//! benches and examples (behind the `testing` feature, off by default).
//!
//! Each type is a system with public parameters and, as methods, the exact answers it is
//! checked against: closed-form solutions, moments, stationary densities, Floquet and
//! Lyapunov exponents. They are meant for testing integrators, schemes, ensembles and
//! analysers, not for modelling gears; they do not validate their parameters.
//!
//! | family | types |
//! |---|---|
//! | deterministic ([`ode`]) | [`LinearOscillator`], [`PiecewiseOscillator`], [`ForcedDeadZone`], [`Cubic`], [`GoesNan`], [`ForcedOscillator`], [`Mathieu`], [`HarmonicOscillator`], [`BlowUp`] |
//! | stochastic ([`sde`]) | [`SmoothOscillator`], [`AdditiveScalar`], [`GaussianDiffusion`], [`DeadZoneOscillator`], [`Gbm`], [`DiagonalGbm`], [`SquareWaveOscillator`], [`CorrelatedBrownian`], [`OrnsteinUhlenbeck`], [`DriftedBrownian`] |
//! | path integration ([`pi`]) | [`Duffing`] |
//! | gear pair | [`ref1`] (REF-1, the Wen–Yang pair the performance figures are measured on) |
//!
//! ```
//! use geardyn::integrate::Rk4;
//! use geardyn::system::State;
//! use geardyn::testing::LinearOscillator;
//!
//! let osc = LinearOscillator::free(0.3, 4.0);
//! let x0 = State::<2>::new(1.0, 0.0);
//! let path = Rk4::new(1e-3)?.solve(&osc, 0.0, x0, 2.0)?;
//! let exact = osc.flow(x0, 2.0);
//! assert!((path.x.last().unwrap() - exact).amax() < 1e-10);
//! # Ok::<(), geardyn::Error>(())
//! ```

pub mod ode;
pub mod pi;
pub mod sde;

pub use ode::{
    BlowUp, Cubic, ForcedDeadZone, ForcedOscillator, GoesNan, HarmonicOscillator, LinearOscillator,
    Mathieu, PiecewiseOscillator,
};
pub use pi::Duffing;
pub use sde::{
    AdditiveScalar, CorrelatedBrownian, DeadZoneOscillator, DiagonalGbm, DriftedBrownian,
    GaussianDiffusion, Gbm, OrnsteinUhlenbeck, SmoothOscillator, SquareWaveOscillator,
    SIEGMUND_BETA,
};

/// REF-1, the reference gear pair (the Wen–Yang pair under white-noise load, per unit
/// equivalent mass): [`presets::ref1`](crate::presets::ref1), with its horizon
/// [`REF1_T_END`](crate::presets::REF1_T_END) and step
/// [`REF1_DT`](crate::presets::REF1_DT). It has no closed form; the ensemble's
/// thread/batch/shard invariance and the performance figures are measured on it.
pub use crate::presets::ref1;

#[cfg(test)]
mod tests;
