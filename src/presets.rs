//! Presets: reusable reference models, ready to use.
//!
//! REF-1 (`REFERENCE_PROBLEMS.md`) is the crate's reference problem: a Wen–Yang pair under a
//! white-noise load, per unit equivalent mass, used by the docs, tests, benches and the
//! speed sweep. The thesis's calibrated values and chapter models are an application of the
//! library and live in the workspace crate `geardyn-thesis` (`docs/contract.md`).
//!
//! ```
//! use geardyn::integrate::Rk4;
//! use geardyn::presets;
//! use geardyn::system::State;
//!
//! let pair = presets::ref1()?;
//! let grid: Vec<f64> = (0..=10).map(|i| i as f64 * 1e-3).collect();
//! let states = Rk4::new(1e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &grid)?;
//! assert!(states[10][0] > 0.0); // the load closes the gap
//! # Ok::<(), geardyn::Error>(())
//! ```

use crate::error::Result;
use crate::excitation::{FourierSeries, Harmonic, WhiteNoise};
use crate::mesh::{Backlash, SquareWave, ViscousDamping};
use crate::system::{LoadInput, LoadNoise, WenYang};

// ---------------------------------------------------------------------------------------
// REF-1
// ---------------------------------------------------------------------------------------

/// REF-1 double-tooth stiffness per unit mass (s⁻²).
pub const REF1_K_DOUBLE: f64 = 8.0e8;
/// REF-1 single-tooth stiffness per unit mass (s⁻²).
pub const REF1_K_SINGLE: f64 = 4.5e8;
/// REF-1 mesh period (s).
pub const REF1_MESH_PERIOD: f64 = 4.0e-4;
/// REF-1 double-tooth fraction of the mesh period.
pub const REF1_DOUBLE_FRACTION: f64 = 0.6;
/// REF-1 viscous damping per unit mass (s⁻¹).
pub const REF1_DAMPING: f64 = 2.0e3;
/// REF-1 backlash half-gap (m).
pub const REF1_BACKLASH: f64 = 5.0e-5;
/// REF-1 load `f0 + f1 cos(W t)`: `f0` (m/s²).
pub const REF1_F0: f64 = 3.0e4;
/// REF-1 load amplitude `f1` (m/s²).
pub const REF1_F1: f64 = 2.0e3;
/// REF-1 load frequency `W` (rad/s).
pub const REF1_OMEGA: f64 = 100.0;
/// REF-1 white-noise intensity `r` (m²/s³).
pub const REF1_INTENSITY: f64 = 1.0e3;
/// REF-1 horizon (s).
pub const REF1_T_END: f64 = 0.05;
/// REF-1 Euler–Maruyama step (s).
pub const REF1_DT: f64 = 1.0e-6;

/// REF-1 (`REFERENCE_PROBLEMS.md`): the Wen–Yang pair under white-noise load, per unit
/// equivalent mass, `x'' + c x' + k(t) g(x) = f0 + f1 cos(W t) + ξ(t)`, started at rest.
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::presets;
///
/// let ref1 = presets::ref1()?;
/// assert_eq!(ref1.noise().intensity(), presets::REF1_INTENSITY);
/// let config = EnsembleConfig::new(32, 0.0, &[2e-3], 1e-5)?.seed(1);
/// let stats = Ensemble::new(&ref1, Sra1, config).run()?.into_stats();
/// let delta = stats.moments_at("delta", 2e-3)?;
/// assert!(delta.mean() > 0.0); // the mean load closes the backlash gap
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn ref1() -> Result<LoadNoise<WenYang<SquareWave, FourierSeries>>> {
    let k = SquareWave::new(
        REF1_K_DOUBLE,
        REF1_K_SINGLE,
        REF1_MESH_PERIOD,
        REF1_DOUBLE_FRACTION,
    )?;
    let load = FourierSeries::cosine(REF1_F0, &[Harmonic::new(REF1_F1, REF1_OMEGA, 0.0)?])?;
    Ok(WenYang::new(
        k,
        ViscousDamping::new(REF1_DAMPING)?,
        Backlash::new(REF1_BACKLASH)?,
        load,
    )
    .with_noise(WhiteNoise::from_intensity(REF1_INTENSITY)?))
}

/// REF-1 at mesh frequency `f_mesh` (Hz) with load-noise intensity `intensity`
/// (m²/s³), and its mesh period `1/f_mesh` — a point of a speed sweep
/// ([`crate::studies::SpeedSweep`]). The load is the mean `f0` alone: REF-1's fluctuation
/// `f1 cos(W t)` does not repeat with the mesh period, so with it the response would have
/// no stroboscopic period to follow from one speed to the next.
///
/// ```
/// let (pair, period) = geardyn::presets::ref1_at_mesh_frequency(2500.0, 0.0)?;
/// assert_eq!(period, 4.0e-4);
/// assert_eq!(pair.noise().intensity(), 0.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) unless `f_mesh` is
/// finite and positive; the white noise's error for a bad `intensity`.
pub fn ref1_at_mesh_frequency(
    f_mesh: f64,
    intensity: f64,
) -> Result<(LoadNoise<WenYang<SquareWave, FourierSeries>>, f64)> {
    crate::check::positive("f_mesh", f_mesh)?;
    let period = 1.0 / f_mesh;
    let k = SquareWave::new(REF1_K_DOUBLE, REF1_K_SINGLE, period, REF1_DOUBLE_FRACTION)?;
    let pair = WenYang::new(
        k,
        ViscousDamping::new(REF1_DAMPING)?,
        Backlash::new(REF1_BACKLASH)?,
        FourierSeries::cosine(REF1_F0, &[])?,
    )
    .with_noise(WhiteNoise::from_intensity(intensity)?);
    Ok((pair, period))
}
