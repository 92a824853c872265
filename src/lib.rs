#![doc = include_str!("../README.md")]
//!
//! # Layers
//!
//! Each layer depends only on the ones above it:
//!
//! | layer | module | what it holds |
//! |---|---|---|
//! | 0 | [`error`] | the error tree (configuration, run, merge, data) with the offending values; [`Result`] |
//! | 1 | [`excitation`] | deterministic signals (constant, Fourier series), white noise, engine driving speed |
//! | 1 | [`mesh`] | mesh stiffness, backlash, damping, friction, gear geometry |
//! | 2 | [`system`] | the SDE/ODE abstraction and the thesis models built from layer-1 parts |
//! | 3 | [`integrate`] | fixed-step RK4, adaptive Dormand–Prince 5(4) with dense output and events |
//! | 4 | [`ensemble`] | Monte Carlo ensembles: lockstep batches, per-path RNG streams, exact streaming statistics |
//! | 4 | [`pi`] | response PDF without sampling: Gaussian (linearised) solution, grid path integration, fitted correction η(t) |
//! | 5 | [`analysis`] | moments with standard errors, histograms and KDEs, Poincaré sections, center distance, transient duration, safety intervals, sensitivity, Lyapunov exponent, error metrics |
//! | 0 | [`limits`] | the limits on sizes that come from a caller, and the default step budget |
//! | 0 | [`special`] | the complementary error function and the normal CDF |
//! | 6 | [`studies`] | identification of omitted values from published numbers; comparison tables beside the thesis |
//! | – | [`presets`] | the thesis's parameter tables, with every value it leaves out chosen once |
//! | – | `testing` | reference problems with exact answers, for tests, benches and examples (feature `testing`) |
//!
//! Data flows one way: parameters → validated parts → a system value → an integrator →
//! numbers. A part never knows the integrator that calls it.
//!
//! Equation numbers (Eq. 2.15, …) refer to the thesis the crate implements; `docs/model.md`
//! lists the equations as implemented and `docs/errata.md` the corrections to the printed
//! ones.
#![forbid(unsafe_code)]
#![deny(missing_docs, missing_debug_implementations)]
#![doc(test(attr(deny(warnings))))]
// Validation is written with negated comparisons on purpose: `!(x > 0.0)` is true for NaN,
// which is what makes every check NaN-safe.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod ensemble;
pub mod error;
pub mod excitation;
pub mod integrate;
pub mod limits;
pub mod mesh;
mod optimise;
pub mod pi;
pub mod presets;
#[cfg(feature = "serde")]
mod serde_io;
pub mod special;
pub mod studies;
pub mod system;
#[cfg(feature = "testing")]
pub mod testing;

pub use error::{ConfigError, DataError, Error, MergeError, Result, RunError};

/// The linear-algebra crate the state and diffusion types come from (`State<N>` is a
/// `nalgebra::SVector<f64, N>`), re-exported so that a system written against
/// `geardyn::nalgebra` always matches the version the library uses.
pub use nalgebra;
