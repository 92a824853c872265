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
//! | – | [`presets`] | reusable reference models (REF-1); the thesis's values and chapter models are the workspace crate `geardyn-thesis` |
//! | – | `testing` | reference problems with exact answers, for tests, benches and examples (feature `testing`) |
//!
//! Data flows one way: parameters → validated parts → a system value → an integrator →
//! numbers. A part never knows the integrator that calls it.
//!
//! # A Monte Carlo ensemble
//!
//! Paths of REF-1 (a Wen–Yang pair under a white-noise load) in lockstep batches, each with
//! its own random stream: exact streaming statistics, read by observable and time,
//! bit-identical for any number of threads, batch size or split into shards.
//!
//! ```
//! use geardyn::ensemble::{Ensemble, EnsembleConfig};
//! use geardyn::integrate::sde::Sra1;
//! use geardyn::presets;
//!
//! let ref1 = presets::ref1()?;
//! let config = EnsembleConfig::new(200, 0.0, &[1e-3, 2e-3], 1e-5)?.seed(1);
//! let stats = Ensemble::new(&ref1, Sra1, config).run()?.into_stats();
//! let delta = stats.moments_at("delta", 2e-3)?;
//! println!(
//!     "δ(2 ms) = {:.3e} ± {:.1e} m, std {:.2e} m",
//!     delta.mean(),
//!     delta.standard_error(),
//!     delta.std()
//! );
//! # Ok::<(), geardyn::Error>(())
//! ```
//!
//! # A response PDF without sampling
//!
//! Grid path integration (Chapter 4) of a backlash oscillator
//! `ẍ + 0.5 ẋ + g(x) = 0.2 + ξ`, `g` the dead zone of half-gap 0.5, toward its stationary
//! density:
//!
//! ```
//! use geardyn::excitation::{Constant, WhiteNoise};
//! use geardyn::mesh::{Backlash, ConstantStiffness, ViscousDamping};
//! use geardyn::nalgebra::Matrix2;
//! use geardyn::pi::{BivariateNormal, Density, PathIntegration, PhaseGrid, PiOptions, Timing};
//! use geardyn::system::{LoadInput, State, WenYang};
//!
//! let pair = WenYang::new(
//!     ConstantStiffness::new(1.0)?,
//!     ViscousDamping::new(0.5)?,
//!     Backlash::new(0.5)?,
//!     Constant::new(0.2)?,
//! )
//! .with_noise(WhiteNoise::from_intensity(1.0)?);
//! let grid = PhaseGrid::new((-7.0, 7.5), 60, (-5.5, 5.5), 60)?;
//! let pi = PathIntegration::new(&pair, grid, 0.0, 0.1, Timing::Autonomous, PiOptions::new())?;
//! let start = BivariateNormal::new(State::<2>::zeros(), Matrix2::identity())?;
//! let mut state = pi.start(Density::from_normal(grid, &start)?)?;
//! pi.advance(&mut state, 50)?; // to t = 5
//! let p = state.density();
//! assert!((p.mass() - 1.0).abs() < 1e-9);
//! println!("E[x] = {:.3}, E[ẋ] = {:.3}", p.mean()[0], p.mean()[1]);
//! # Ok::<(), geardyn::Error>(())
//! ```
//!
//! The long-form pages — the model as implemented, the errata, the assumptions, the noise
//! conventions, the schemes, ensembles, analysis, path integration, the chapter studies and
//! the measured performance, the examples' figures (`docs/figures.md`), the analyses beyond
//! the thesis (`docs/analyses.md`: crossing rates, first passage, spectra, the frequency
//! response over speed, a model with bearings), ensembles over MPI and checkpoints
//! (`docs/distributed.md`) — are in the repository's `docs/` folder; `docs/contract.md` is
//! the contributor's first page.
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
pub(crate) mod check;
mod csv_field;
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
