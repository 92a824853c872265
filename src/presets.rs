//! Presets: the thesis's parameter tables and reference problems, ready to use.
//!
//! Every value the thesis leaves out is chosen once, here, and documented with its
//! reasoning in `docs/assumptions.md`; every example and test that reproduces the thesis
//! uses these functions, so a changed assumption changes everywhere at once.
//!
//! ```
//! use geardyn::integrate::Rk4;
//! use geardyn::presets;
//! use geardyn::system::State;
//!
//! let pair = presets::chapter2(0.04)?;
//! let grid: Vec<f64> = (0..=10).map(|i| i as f64 * 1e-3).collect();
//! let states = Rk4::new(1e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &grid)?;
//! assert!(states[10][0] > 0.0); // the load closes the gap
//! # Ok::<(), geardyn::Error>(())
//! ```

use core::f64::consts::PI;

use crate::error::{check, Result};
use crate::excitation::{
    Constant, DiffusionLoad, DrivingSpeed, FourierSeries, Harmonic, WhiteNoise,
};
use crate::mesh::{
    Backlash, ContactDamping, DiscPair, DiscPairInputs, Friction, FrictionFactors, LumpedPair,
    LumpedPairInputs, SquareWave, ViscousDamping,
};
use crate::system::{
    DiffusionLoaded, FrictionCoefficients, FrictionPair, GeneralPair, KinematicPinion, LeverArm,
    SpeedDrivenPair, State, StochasticSpeedPair, TwoDofFrictionPair, WenYang,
};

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
pub fn ref1() -> Result<WenYang<SquareWave, FourierSeries>> {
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

// ---------------------------------------------------------------------------------------
// Shared assumptions
// ---------------------------------------------------------------------------------------

/// Double-tooth mesh stiffness (N/m), Table 3.3's `k1`, borrowed by Chapters 2 and 4.
pub const STIFFNESS_DOUBLE: f64 = 1.6e8;
/// Single-tooth mesh stiffness (N/m), Table 3.3's `k2`, borrowed by Chapters 2 and 4.
pub const STIFFNESS_SINGLE: f64 = 0.9e8;
/// Contact ratio assumed for every pair (double-tooth fraction `ε − 1 = 0.6`).
pub const CONTACT_RATIO: f64 = 1.6;
/// Nominal pinion speed of Chapters 2 and 4 (rad/s): 1200 rpm, which makes the mesh
/// period 2.5 ms with a 1.5 ms double-tooth part (the `T_m = 0.0015 s` of Fig. 4.5).
pub const PINION_SPEED: f64 = 40.0 * PI;
/// Hold time of the thesis's sampled load noise (s), giving `r = s² h`.
pub const NOISE_HOLD_TIME: f64 = 1.0e-4;

// ---------------------------------------------------------------------------------------
// Chapter 2
// ---------------------------------------------------------------------------------------

/// Chapter 2 contact damping coefficient `α` (N s/m²): the deterministic response settles
/// into a ±5 % band in about 0.3 s (Fig. 2.6), decay rate `α Φ0 / (2 K̄)` = 10 s⁻¹.
pub const CH2_CONTACT_DAMPING: f64 = 1.32e5;
/// Table 2.2: constant load `Φ0` (m/s²).
pub const CH2_PHI0: f64 = 2.0e4;
/// Table 2.2: periodic load amplitude `Φ1` (m/s²).
pub const CH2_PHI1: f64 = 5.0e3;
/// Frequency `ω` of Eq. 2.19 (rad/s), not given in Chapter 2: 100 rad/s as in Chapters 3–4.
pub const CH2_OMEGA: f64 = 100.0;
/// Table 2.2: per-sample standard deviation of the load noise (m/s²).
pub const CH2_NOISE_STD: f64 = 5.0e3;

/// Table 2.1's pair of solid-disc gears (SI units; Poisson ratio 0.3).
pub fn chapter2_geometry() -> Result<DiscPair> {
    DiscPair::new(DiscPairInputs::table_2_1())
}

/// Chapter 2's square-wave mesh stiffness, indexed by the pinion angle (period `2π/Z1`).
pub fn chapter2_stiffness() -> Result<SquareWave> {
    let pair = chapter2_geometry()?;
    SquareWave::from_contact_ratio(
        STIFFNESS_DOUBLE,
        STIFFNESS_SINGLE,
        pair.mesh_angle(),
        CONTACT_RATIO,
    )
}

/// The kinematic pinion of Chapters 2 and 4: `θ1 = ω1 t`, `ω1` = [`PINION_SPEED`].
pub fn pinion() -> Result<KinematicPinion> {
    KinematicPinion::new(0.0, PINION_SPEED)
}

/// Chapter 2's friction with coefficient μ (roll angle wrapped to the mesh cycle).
pub fn chapter2_friction(mu: f64) -> Result<Friction> {
    let pair = chapter2_geometry()?;
    Friction::new(mu, pair.friction_factors(), pair.mesh_angle())
}

/// The deterministic part of Eq. 2.19, `Φ0 + Φ1 cos ωt` (Table 2.2).
pub fn chapter2_load() -> Result<FourierSeries> {
    FourierSeries::cosine(CH2_PHI0, &[Harmonic::new(CH2_PHI1, CH2_OMEGA, 0.0)?])
}

/// The load noise of Table 2.2 as white noise: `r = s² h` with `s = 5×10³` and the hold
/// time [`NOISE_HOLD_TIME`].
pub fn chapter2_noise() -> Result<WhiteNoise> {
    WhiteNoise::from_held_std(CH2_NOISE_STD, NOISE_HOLD_TIME)
}

/// Chapter 2's friction model (Eq. 2.15) with Table 2.1, friction coefficient μ and the
/// deterministic load of Eq. 2.19; add [`chapter2_noise`] with `with_noise` for §2.4.
/// Start it at rest, `δ = δ̇ = 0`.
pub fn chapter2(mu: f64) -> Result<FrictionPair<SquareWave, FourierSeries>> {
    Ok(FrictionPair::new(
        chapter2_stiffness()?,
        ContactDamping::new(CH2_CONTACT_DAMPING)?,
        chapter2_friction(mu)?,
        Backlash::new(DiscPairInputs::table_2_1().backlash)?,
        pinion()?,
        chapter2_load()?,
    ))
}

/// Table 2.3's Gaussian diffusion load: `λ = 0`, `σ = 5×10³`, `Φ(0) ~ N(2×10⁴, (5×10³)²)`.
pub fn chapter2_diffusion_load() -> Result<DiffusionLoad> {
    DiffusionLoad::new(0.0, 5.0e3, 2.0e4, 5.0e3)
}

/// Chapter 2's friction model driven by Table 2.3's diffusion load (Section 2.5): state
/// `(δ, δ̇, Φ)`; start it with `initial_state(0.0, 0.0, rng)`, which draws `Φ(0)`.
pub fn chapter2_diffusion(mu: f64) -> Result<DiffusionLoaded<FrictionPair<SquareWave, Constant>>> {
    let pair = FrictionPair::new(
        chapter2_stiffness()?,
        ContactDamping::new(CH2_CONTACT_DAMPING)?,
        chapter2_friction(mu)?,
        Backlash::new(DiscPairInputs::table_2_1().backlash)?,
        pinion()?,
        Constant::new(0.0)?,
    );
    DiffusionLoaded::new(pair, chapter2_diffusion_load()?)
}

/// Chapter 2's model in the two-degree-of-freedom form of Eqs. 2.1–2.2, with balanced
/// torques that reproduce the equivalent load of Eq. 2.19 through Eq. 2.11:
/// `T1 = Φ(t) R_b1 / q3`, `T2 = −(R_b2/R_b1) T1`. Start it with
/// [`chapter2_two_dof_rest_state`].
pub fn chapter2_two_dof(
    mu: f64,
) -> Result<TwoDofFrictionPair<SquareWave, FourierSeries, FourierSeries>> {
    let pair = chapter2_geometry()?;
    let rb1 = pair.base_radius_pinion();
    let rb2 = pair.base_radius_gear();
    let q3 = pair.friction_factors().q3;
    let t1 = rb1 / q3;
    let t2 = -rb2 / q3;
    let torque = |scale: f64| {
        FourierSeries::cosine(
            scale * CH2_PHI0,
            &[Harmonic::new(scale * CH2_PHI1, CH2_OMEGA, 0.0)?],
        )
    };
    Ok(TwoDofFrictionPair::new(
        pair,
        chapter2_stiffness()?,
        ContactDamping::new(CH2_CONTACT_DAMPING)?,
        chapter2_friction(mu)?,
        Backlash::new(pair.inputs().backlash)?,
        torque(t1)?,
        torque(t2)?,
    ))
}

/// Rest state of [`chapter2_two_dof`]: both gears at angle 0, turning at the nominal
/// speeds `ω1` and `ω1 R_b1 / R_b2` (no relative motion).
pub fn chapter2_two_dof_rest_state() -> Result<State<4>> {
    let pair = chapter2_geometry()?;
    let ratio = pair.base_radius_pinion() / pair.base_radius_gear();
    Ok(State::<4>::new(
        0.0,
        PINION_SPEED,
        0.0,
        PINION_SPEED * ratio,
    ))
}

// ---------------------------------------------------------------------------------------
// Chapter 3
// ---------------------------------------------------------------------------------------

/// Chapter 3 viscous mesh damping `c` (N s/m), not given by the thesis: damping ratio
/// ≈ 0.05 of the δ mode (`c = 2ζ ω / (R_g L / I_g)` with the mean stiffness).
pub const CH3_DAMPING: f64 = 1.15e3;
/// Chapter 3 friction coefficient (Table 3.3).
pub const CH3_MU: f64 = 0.04;
/// Eq. 3.23's `r2 = 2500`, read as the per-sample variance of the load noise ((N m)²),
/// held over [`NOISE_HOLD_TIME`]: `η2 = √r2 / E(T)` (Eq. 3.29) treats `√r2` as a standard
/// deviation of the load (`docs/assumptions.md`).
pub const CH3_LOAD_VARIANCE: f64 = 2500.0;
/// Eq. 3.27's `r1 = 25`, read as the per-sample variance of the speed noise ((rad/s)²),
/// held over [`NOISE_HOLD_TIME`]: the thesis's "ratio of the uncertainty" `5/800 = 0.625 %`
/// (Eq. 3.28) treats `√r1 = 5 rad/s` as a standard deviation of the speed.
pub const CH3_SPEED_VARIANCE: f64 = 25.0;
/// White-noise intensity of the Chapter 3 load noise, `r2 h` = 0.25 (N m)² s.
pub const CH3_LOAD_INTENSITY: f64 = CH3_LOAD_VARIANCE * NOISE_HOLD_TIME;
/// White-noise intensity of the Chapter 3 speed noise, `r1 h` = 2.5×10⁻³ rad²/s.
pub const CH3_SPEED_INTENSITY: f64 = CH3_SPEED_VARIANCE * NOISE_HOLD_TIME;
/// Mean driving speed `E(θ̇p)` of Eqs. 3.24 and 3.27 at λ1 = 1 (rad/s).
pub const CH3_MEAN_SPEED: f64 = 800.0;
/// Mean load `E(T)` of Eq. 3.23 (N m).
pub const CH3_MEAN_LOAD: f64 = 500.0;

/// Table 3.3's pair (tooth number assumed, see `docs/assumptions.md`).
pub fn chapter3_geometry() -> Result<LumpedPair> {
    LumpedPair::new(LumpedPairInputs::table_3_3())
}

/// Chapter 3's square-wave stiffness (Table 3.3 levels), indexed by the pinion angle.
pub fn chapter3_stiffness() -> Result<SquareWave> {
    SquareWave::from_contact_ratio(
        STIFFNESS_DOUBLE,
        STIFFNESS_SINGLE,
        chapter3_geometry()?.mesh_angle(),
        CONTACT_RATIO,
    )
}

/// The driving speed of Eq. 3.24: `λ1 [800 + 80 cos(100t + π/2) + 20 cos(80t + π/2)]`,
/// `θp(0) = 0`.
pub fn chapter3_speed(lambda1: f64) -> Result<DrivingSpeed> {
    let profile = FourierSeries::cosine(
        CH3_MEAN_SPEED,
        &[
            Harmonic::new(80.0, 100.0, PI / 2.0)?,
            Harmonic::new(20.0, 80.0, PI / 2.0)?,
        ],
    )?;
    DrivingSpeed::new(profile, 0.0, lambda1)
}

/// The deterministic part of the load of Eq. 3.23: `500 + 50 cos(100 t)` (N m).
pub fn chapter3_load() -> Result<FourierSeries> {
    FourierSeries::cosine(CH3_MEAN_LOAD, &[Harmonic::new(50.0, 100.0, 0.0)?])
}

/// Chapter 3's speed-driven model (Eq. 3.11) with Table 3.3, the derived lever arm, the
/// load of Eq. 3.23 (deterministic part) and the speed of Eq. 3.24 scaled by λ1. Add
/// [`chapter3_load_noise`] with `with_noise` for §3.3.2. Start it at `rest_state()`.
pub fn chapter3(lambda1: f64) -> Result<SpeedDrivenPair<SquareWave, FourierSeries>> {
    let pair = chapter3_geometry()?;
    Ok(SpeedDrivenPair::new(
        pair,
        chapter3_stiffness()?,
        ViscousDamping::new(CH3_DAMPING)?,
        Backlash::new(pair.inputs().backlash)?,
        LeverArm::derived(&pair, CH3_MU)?,
        chapter3_load()?,
        chapter3_speed(lambda1)?,
    ))
}

/// The load noise `ξ2` of Eq. 3.23: per-sample variance `r2 = 2500` held over
/// [`NOISE_HOLD_TIME`], intensity [`CH3_LOAD_INTENSITY`].
pub fn chapter3_load_noise() -> Result<WhiteNoise> {
    WhiteNoise::from_held_variance(CH3_LOAD_VARIANCE, NOISE_HOLD_TIME)
}

/// The speed noise `ξ1` of Eq. 3.27: per-sample variance `r1 = 25` held over
/// [`NOISE_HOLD_TIME`], intensity [`CH3_SPEED_INTENSITY`].
pub fn chapter3_speed_noise() -> Result<WhiteNoise> {
    WhiteNoise::from_held_variance(CH3_SPEED_VARIANCE, NOISE_HOLD_TIME)
}

/// Chapter 3's pair under the stochastic speed of Eq. 3.27 ([`chapter3_speed_noise`]) and
/// the stochastic load of Eq. 3.23 ([`chapter3_load_noise`]), in the consistent form;
/// start it at `rest_state()`.
pub fn chapter3_stochastic_speed() -> Result<StochasticSpeedPair<SquareWave, FourierSeries>> {
    let base = chapter3(1.0)?.with_noise(chapter3_load_noise()?);
    Ok(StochasticSpeedPair::new(base, chapter3_speed_noise()?))
}

/// The pair of Section 3.3.4 (Table 3.4) at sensitivity levels `η1`, `η2` (fractions,
/// not percent; Eqs. 3.28–3.29): per-sample variances `r1 = (η1 E θ̇p)²` and
/// `r2 = (η2 E T)²` with `E θ̇p` = [`CH3_MEAN_SPEED`], `E T` = [`CH3_MEAN_LOAD`], held over
/// [`NOISE_HOLD_TIME`]; otherwise as [`chapter3_stochastic_speed`].
///
/// ```
/// let pair = geardyn::presets::chapter3_sensitivity(0.00625, 0.1)?;
/// // η1 = 0.625 %, η2 = 10 % are Eq. 3.27's r1 = 25 and Eq. 3.23's r2 = 2500
/// let reference = geardyn::presets::chapter3_stochastic_speed()?;
/// assert!((pair.speed_noise().intensity() / reference.speed_noise().intensity() - 1.0).abs() < 1e-12);
/// assert!((pair.base().noise().intensity() / reference.base().noise().intensity() - 1.0).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`crate::Error::NotFinite`] / [`crate::Error::Negative`] (`eta1`, `eta2`), and
/// [`crate::Error::NotFinite`] (`variance`) if `(η E)²` overflows.
pub fn chapter3_sensitivity(
    eta1: f64,
    eta2: f64,
) -> Result<StochasticSpeedPair<SquareWave, FourierSeries>> {
    check::non_negative("eta1", eta1)?;
    check::non_negative("eta2", eta2)?;
    let r1 = (eta1 * CH3_MEAN_SPEED).powi(2);
    let r2 = (eta2 * CH3_MEAN_LOAD).powi(2);
    let base = chapter3(1.0)?.with_noise(WhiteNoise::from_held_variance(r2, NOISE_HOLD_TIME)?);
    Ok(StochasticSpeedPair::new(
        base,
        WhiteNoise::from_held_variance(r1, NOISE_HOLD_TIME)?,
    ))
}

// ---------------------------------------------------------------------------------------
// Chapter 4
// ---------------------------------------------------------------------------------------

/// Chapter 4 viscous damping `c` (kg/s) of Eq. 4.45, not given by the thesis: with
/// `L ≈ χ1 = q3` the response settles by 0.25 s, where the thesis's training window
/// starts (decay rate `c L / 2 ≈ 12 s⁻¹`).
pub const CH4_DAMPING: f64 = 1.25;
/// Chapter 4 friction coefficient.
pub const CH4_MU: f64 = 0.04;
/// Chapter 4 load `f0` (m/s²).
pub const CH4_F0: f64 = 2.0e4;
/// Chapter 4 load amplitude `f1` (m/s²).
pub const CH4_F1: f64 = 2.0e3;
/// Chapter 4 load frequency `φ` (rad/s).
pub const CH4_OMEGA: f64 = 100.0;
/// Chapter 4 white-noise intensity `r` (m²/s³).
pub const CH4_INTENSITY: f64 = 2.0e3;

/// Chapter 4's case study (Eqs. 4.45–4.46) with deterministic load `f0 + f1 cos φt`:
/// `χ1, χ2, χ3 = q3, q2, q1` of Table 2.1's pair, `k` Chapter 2's stiffness, μ = 0.04.
/// Add `WhiteNoise::from_intensity(CH4_INTENSITY)` with `with_noise` for the stochastic
/// case.
pub fn chapter4() -> Result<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>> {
    let pair = chapter2_geometry()?;
    let q = pair.friction_factors();
    let chi = FrictionFactors::new(q.q1, q.q2, q.q3)?;
    let coefficients = FrictionCoefficients::new(
        ViscousDamping::new(CH4_DAMPING)?,
        chapter2_stiffness()?,
        Backlash::new(pair.inputs().backlash)?,
        Friction::new(CH4_MU, chi, pair.mesh_angle())?,
        pinion()?,
    );
    let load = FourierSeries::cosine(CH4_F0, &[Harmonic::new(CH4_F1, CH4_OMEGA, 0.0)?])?;
    Ok(GeneralPair::new(coefficients, load))
}
