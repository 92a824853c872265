//! The thesis's parameter tables and chapter models: every value the thesis leaves out,
//! chosen once and documented with its reasoning in `docs/assumptions.md`, and the model
//! of each chapter built from the library's parts. Every example and test that reproduces
//! the thesis uses these functions, so a changed assumption changes everywhere at once.
//!
//! ```
//! use geardyn::integrate::Rk4;
//! use geardyn::system::State;
//! use geardyn_thesis::values;
//!
//! let pair = values::chapter2(0.04)?;
//! let grid: Vec<f64> = (0..=10).map(|i| i as f64 * 1e-3).collect();
//! let states = Rk4::new(1e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &grid)?;
//! assert!(states[10][0] > 0.0); // the load closes the gap
//! # Ok::<(), geardyn::Error>(())
//! ```

use core::f64::consts::PI;

use geardyn::excitation::{
    Constant, DiffusionLoad, DrivingSpeed, FourierSeries, Harmonic, Signal, WhiteNoise,
};
use geardyn::mesh::{
    Backlash, ContactDamping, DiscPair, DiscPairInputs, Friction, FrictionFactors, LumpedPair,
    LumpedPairInputs, RollAngle, SquareWave, ViscousDamping,
};
use geardyn::system::{
    DiffusionLoaded, FrictionCoefficients, FrictionPair, GeneralPair, KinematicPinion, LeverArm,
    LeverForm, LoadInput, LoadNoise, PinionAngle, SpeedDrivenPair, State, StochasticSpeedPair,
    TwoDofFrictionPair,
};
use geardyn::{ConfigError, Result};

// ---------------------------------------------------------------------------------------
// Tables 2.1 and 3.3
// ---------------------------------------------------------------------------------------

/// Table 2.1 in SI units (Poisson ratio 0.3: the printed 0.03 is a misprint).
///
/// ρ = 7.8e-6 kg/mm³ = 7800 kg/m³, E = 2.068e5 N/mm² = 2.068e11 Pa, ν = 0.3,
/// r1 = 0.020 m, r2 = 0.080 m, α0 = 20°, Z1 = 20, Z2 = 80, L = 0.010 m, b = 5e-5 m.
pub fn table_2_1() -> DiscPairInputs {
    DiscPairInputs {
        density: 7800.0,
        youngs_modulus: 2.068e11,
        poisson_ratio: 0.3,
        pitch_radius_pinion: 0.020,
        pitch_radius_gear: 0.080,
        pressure_angle: 20.0_f64.to_radians(),
        teeth_pinion: 20,
        teeth_gear: 80,
        face_width: 0.010,
        backlash: 5.0e-5,
    }
}

/// Table 3.3 in SI units, with the tooth number that Table 3.3 omits taken from
/// `docs/assumptions.md`.
///
/// `I_p = 2.6e-4 kg m²`, `I_g = 0.0045 kg m²`, `R_p = 0.034 m`, `R_g = 0.052 m`,
/// `α0 = 20°`, `b = 5e-5 m` (0.05 mm), and the assumed `Z_p = 24`: the pitch radius
/// `R_p / cos α0 = 36.2 mm` with the standard module 3 mm gives `Z = 24.1 → 24`.
pub fn table_3_3() -> LumpedPairInputs {
    LumpedPairInputs {
        inertia_pinion: 2.6e-4,
        inertia_gear: 0.0045,
        base_radius_pinion: 0.034,
        base_radius_gear: 0.052,
        pressure_angle: 20.0_f64.to_radians(),
        teeth_pinion: 24,
        backlash: 5.0e-5,
    }
}

/// `value` is finite and `>= 0`, else the library's error naming `name`.
fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if !value.is_finite() {
        Err(ConfigError::NotFinite { name, value }.into())
    } else if value >= 0.0 {
        Ok(value)
    } else {
        Err(ConfigError::Negative { name, value }.into())
    }
}

// ---------------------------------------------------------------------------------------
// Shared values
// ---------------------------------------------------------------------------------------

/// Table 3.3's double-tooth mesh stiffness `k1` (N/m).
pub const STIFFNESS_DOUBLE: f64 = 1.6e8;
/// Table 3.3's single-tooth mesh stiffness `k2` (N/m).
pub const STIFFNESS_SINGLE: f64 = 0.9e8;
/// Contact ratio assumed for every pair (double-tooth fraction `ε − 1 = 0.6`).
pub const CONTACT_RATIO: f64 = 1.6;
/// Nominal pinion speed of Chapters 2 and 4 (rad/s), identified from Table 2.4 and the S1
/// center distance ([`Chapter2Values::IDENTIFIED`]).
pub const PINION_SPEED: f64 = Chapter2Values::IDENTIFIED.pinion_speed;
/// Hold time of Chapter 2's sampled load noise (s), giving `r = s² h`
/// ([`Chapter2Values::IDENTIFIED`]).
pub const NOISE_HOLD_TIME: f64 = Chapter2Values::IDENTIFIED.noise_hold_time;

// ---------------------------------------------------------------------------------------
// Chapter 2
// ---------------------------------------------------------------------------------------

/// The values Chapter 2 leaves out (`docs/assumptions.md`).
///
/// [`Chapter2Values::IDENTIFIED`] are fitted to the thesis's own numbers by
/// `cargo run --release --example calibrate` and are the defaults of every Chapter 2
/// preset; [`Chapter2Values::BY_EYE`] are the earlier values read off its figures, kept
/// so that both can be run ([`chapter2_by_eye`]).
///
/// ```
/// use geardyn_thesis::values::{self, Chapter2Values};
///
/// let v = Chapter2Values::IDENTIFIED;
/// // α of Eq. 2.15 from the damping ratio of the contact mode: Q α g(δs) = 2 ζ ω
/// let (q3, kbar) = (values::chapter2_geometry()?.friction_factors().q3, v.mean_stiffness());
/// let omega = (q3 * kbar).sqrt();
/// let g_static = values::CH2_PHI0 / (q3 * kbar);
/// assert!((q3 * v.contact_damping()? * g_static / (2.0 * omega) - v.damping_ratio()?).abs() < 1e-12);
/// let by_eye = values::chapter2_with(&Chapter2Values::BY_EYE, 0.04)?;
/// assert_eq!(by_eye.mesh().damping().coefficient(), 1.32e5);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chapter2Values {
    /// Double-tooth mesh stiffness (N/m).
    pub k_double: f64,
    /// Single-tooth mesh stiffness (N/m).
    pub k_single: f64,
    /// Contact ratio ε (double-tooth fraction `ε − 1`).
    pub contact_ratio: f64,
    /// Nominal pinion speed ω1 (rad/s); sets the mesh period `2π / (Z1 ω1)`.
    pub pinion_speed: f64,
    /// Contact damping, given as the damping ratio ζ of the contact mode at μ = 0 and the
    /// static deflection under Φ0 (`α = 2 ζ ω K̄ / Φ0`, `ω = √(q3 K̄)`), or as `α` itself.
    pub damping: ContactDampingValue,
    /// How the roll angle enters the friction factor (Eq. 2.16).
    pub roll_angle: RollAngle,
    /// Frequency ω of Eq. 2.19 (rad/s).
    pub load_frequency: f64,
    /// Hold time of the sampled noise of Table 2.2 (s): `r = s² h`.
    pub noise_hold_time: f64,
    /// How the thesis's printed loads and the stiffness are read ([`UnitReading`]).
    pub units: UnitReading,
}

/// How Chapter 2's printed numbers are read. Table 2.1 gives lengths in mm, ρ in kg/mm³ and
/// E in N/mm²; the loads of Tables 2.2–2.3 (`Φ0 = 2×10⁴`, …) carry no unit. The model is
/// always solved in SI; a reading says what the printed loads and the stiffness values
/// mean in it (`docs/assumptions.md` compares the readings against every printed number).
///
/// `Q = q3 + μ(q1 + θ1 q2)` is `R²/J`, the same number in mm and in m, so the readings
/// differ only in the loads and in the force unit of the stiffness:
///
/// | reading | loads `Φ` | stiffness | contact mode at `K̄` |
/// |---|---|---|---|
/// | [`UnitReading::Si`] | m/s² | N/m | `√(q3 K̄)` |
/// | [`UnitReading::Millimetre`] | mm/s² (÷1000 in SI) | kg/s² (= N/m) | `√(q3 K̄)` |
/// | [`UnitReading::MillimetreNewton`] | mm/s² (÷1000) | N/m, entered as N/mm (÷1000) | `√(q3 K̄ / 1000)` |
///
/// [`UnitReading::MillimetreNewton`] is a script that keeps mm, kg and s with forces in
/// newtons: its accelerations `q3 K g` come out in N/kg = m/s² but are integrated as
/// mm/s², so every stiffness-over-inertia ratio is 1000 times smaller than the physical
/// one. Its dynamics are those of [`UnitReading::Millimetre`] at a stiffness 1000 times
/// smaller; it differs in what the stiffness value means physically.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnitReading {
    /// SI throughout: `Φ` in m/s², stiffness in N/m.
    #[default]
    Si,
    /// A script consistent in mm, kg and s: `Φ` in mm/s², stiffness in kg/s².
    Millimetre,
    /// A script in mm, kg and s with forces in N: `Φ` in mm/s², stiffness in N/mm.
    MillimetreNewton,
}

impl UnitReading {
    /// The SI value of a printed load: `Φ_SI = scale · Φ_printed`.
    pub fn load_scale(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::Millimetre | Self::MillimetreNewton => 1.0e-3,
        }
    }

    /// The stiffness the model integrates over the physical one (1, or 10⁻³ for a force
    /// unit lost in a mm script).
    pub fn stiffness_scale(self) -> f64 {
        match self {
            Self::Si | Self::Millimetre => 1.0,
            Self::MillimetreNewton => 1.0e-3,
        }
    }
}

/// How [`Chapter2Values::damping`] is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactDampingValue {
    /// The damping ratio ζ of the contact mode (dimensionless).
    Ratio(f64),
    /// The coefficient α of Eq. 2.15 (N s/m²).
    Coefficient(f64),
}

impl Chapter2Values {
    /// The values identified from Table 2.4, the S1 center distance and Eq. 4.58's `T_m`
    /// (stiffness, speed, damping, roll angle) and from the §2.4 standard deviations
    /// (noise hold time) by `examples/calibrate.rs` (`docs/assumptions.md`).
    pub const IDENTIFIED: Self = Self {
        k_double: 1.124_8e9,
        k_single: 1.124_8e9 * 9.0 / 16.0,
        contact_ratio: CONTACT_RATIO,
        pinion_speed: 125.8,
        damping: ContactDampingValue::Ratio(0.052_9),
        roll_angle: RollAngle::Literal,
        load_frequency: 100.0,
        noise_hold_time: 1.0e-3,
        units: UnitReading::Si,
    };

    /// The earlier values, read off the thesis's figures by eye: Table 3.3's stiffness,
    /// 1200 rpm, `α = 1.32×10⁵` from a 0.3 s settling, a 10⁻⁴ s hold.
    pub const BY_EYE: Self = Self {
        k_double: STIFFNESS_DOUBLE,
        k_single: STIFFNESS_SINGLE,
        contact_ratio: CONTACT_RATIO,
        pinion_speed: 40.0 * PI,
        damping: ContactDampingValue::Coefficient(1.32e5),
        roll_angle: RollAngle::Wrapped,
        load_frequency: 100.0,
        noise_hold_time: 1.0e-4,
        units: UnitReading::Si,
    };

    /// The candidate of the [`UnitReading::MillimetreNewton`] reading (`docs/assumptions.md`,
    /// "The unit readings"): Wen–Yang's levels 8.0 / 4.5×10⁸ N/m, which the thesis says
    /// Chapter 2 keeps, read by a mm script whose force unit is lost (a contact mode at
    /// about 3.6×10³ rad/s), the literal roll angle and the damping ratio 0.06 that puts
    /// the settling of Figs. 2.6 and 2.14 at 0.27 and 0.26 s (thesis 0.3, 0.35 s); ω1,
    /// the load frequency and the hold time as [`Chapter2Values::IDENTIFIED`].
    pub const MILLIMETRE_NEWTON: Self = Self {
        k_double: 8.0e8,
        k_single: 4.5e8,
        contact_ratio: CONTACT_RATIO,
        pinion_speed: 125.8,
        damping: ContactDampingValue::Ratio(0.06),
        roll_angle: RollAngle::Literal,
        load_frequency: 100.0,
        noise_hold_time: 1.0e-3,
        units: UnitReading::MillimetreNewton,
    };

    /// The mean stiffness over a mesh cycle, `K̄ = f k_double + (1 − f) k_single`,
    /// `f = ε − 1` (N/m).
    pub fn mean_stiffness(&self) -> f64 {
        let f = self.contact_ratio - 1.0;
        f * self.k_double + (1.0 - f) * self.k_single
    }

    /// The stiffness levels the model integrates (N/m): `(k_double, k_single)` times
    /// [`UnitReading::stiffness_scale`].
    pub fn model_stiffness(&self) -> (f64, f64) {
        let s = self.units.stiffness_scale();
        (s * self.k_double, s * self.k_single)
    }

    /// A printed load of Chapter 2 in the model's SI unit (m/s²).
    pub fn load(&self, printed: f64) -> f64 {
        self.units.load_scale() * printed
    }

    /// The contact mode's natural frequency at μ = 0, `√(q3 K̄)` (rad/s), `K̄` as the
    /// model integrates it.
    ///
    /// # Errors
    ///
    /// Those of [`chapter2_geometry`].
    pub fn contact_frequency(&self) -> Result<f64> {
        Ok((chapter2_geometry()?.friction_factors().q3 * self.model_mean_stiffness()).sqrt())
    }

    fn model_mean_stiffness(&self) -> f64 {
        self.units.stiffness_scale() * self.mean_stiffness()
    }

    /// The contact damping coefficient α of Eq. 2.15 (N s/m²).
    ///
    /// # Errors
    ///
    /// Those of [`chapter2_geometry`].
    pub fn contact_damping(&self) -> Result<f64> {
        Ok(match self.damping {
            ContactDampingValue::Coefficient(alpha) => alpha,
            ContactDampingValue::Ratio(zeta) => {
                2.0 * zeta * self.contact_frequency()? * self.model_mean_stiffness()
                    / self.load(CH2_PHI0)
            }
        })
    }

    /// The damping ratio ζ of the contact mode (at μ = 0 and the static deflection).
    ///
    /// # Errors
    ///
    /// Those of [`chapter2_geometry`].
    pub fn damping_ratio(&self) -> Result<f64> {
        Ok(match self.damping {
            ContactDampingValue::Ratio(zeta) => zeta,
            ContactDampingValue::Coefficient(alpha) => {
                alpha * self.load(CH2_PHI0)
                    / (2.0 * self.contact_frequency()? * self.model_mean_stiffness())
            }
        })
    }

    /// The same values with another damping ratio.
    pub fn with_damping_ratio(self, zeta: f64) -> Self {
        Self {
            damping: ContactDampingValue::Ratio(zeta),
            ..self
        }
    }
}

/// Damping ratio ζ of the contact mode in [`Chapter2Values::IDENTIFIED`].
pub const CH2_CONTACT_DAMPING_RATIO: f64 = match Chapter2Values::IDENTIFIED.damping {
    ContactDampingValue::Ratio(z) => z,
    ContactDampingValue::Coefficient(_) => f64::NAN,
};
/// Table 2.2: constant load `Φ0` (m/s²).
pub const CH2_PHI0: f64 = 2.0e4;
/// Table 2.2: periodic load amplitude `Φ1` (m/s²).
pub const CH2_PHI1: f64 = 5.0e3;
/// Frequency `ω` of Eq. 2.19 (rad/s), not given in Chapter 2: 100 rad/s as in Chapters 3–4.
pub const CH2_OMEGA: f64 = Chapter2Values::IDENTIFIED.load_frequency;
/// Table 2.2: per-sample standard deviation of the load noise (m/s²).
pub const CH2_NOISE_STD: f64 = 5.0e3;

/// Table 2.1's pair of solid-disc gears (SI units; Poisson ratio 0.3).
pub fn chapter2_geometry() -> Result<DiscPair> {
    DiscPair::new(table_2_1())
}

/// Chapter 2's square-wave mesh stiffness, indexed by the pinion angle (period `2π/Z1`).
pub fn chapter2_stiffness_with(values: &Chapter2Values) -> Result<SquareWave> {
    let (k_double, k_single) = values.model_stiffness();
    SquareWave::from_contact_ratio(
        k_double,
        k_single,
        chapter2_geometry()?.mesh_angle(),
        values.contact_ratio,
    )
}

/// [`chapter2_stiffness_with`] the identified values.
pub fn chapter2_stiffness() -> Result<SquareWave> {
    chapter2_stiffness_with(&Chapter2Values::IDENTIFIED)
}

/// The kinematic pinion of Chapters 2 and 4: `θ1 = ω1 t`, `ω1` = [`PINION_SPEED`].
pub fn pinion() -> Result<KinematicPinion> {
    KinematicPinion::new(0.0, PINION_SPEED)
}

/// Chapter 2's friction with coefficient μ (roll angle as in `values`).
pub fn chapter2_friction_with(values: &Chapter2Values, mu: f64) -> Result<Friction> {
    let pair = chapter2_geometry()?;
    Ok(
        Friction::new(mu, pair.friction_factors(), pair.mesh_angle())?
            .with_roll_angle(values.roll_angle),
    )
}

/// Chapter 2's friction with coefficient μ (roll angle wrapped to the mesh cycle).
pub fn chapter2_friction(mu: f64) -> Result<Friction> {
    chapter2_friction_with(&Chapter2Values::IDENTIFIED, mu)
}

/// The deterministic part of Eq. 2.19, `Φ0 + Φ1 cos ωt` (Table 2.2).
pub fn chapter2_load() -> Result<FourierSeries> {
    FourierSeries::cosine(CH2_PHI0, &[Harmonic::new(CH2_PHI1, CH2_OMEGA, 0.0)?])
}

/// The load noise of Table 2.2 as white noise: `r = s² h` with `s = 5×10³` and the hold
/// time of `values`.
pub fn chapter2_noise_with(values: &Chapter2Values) -> Result<WhiteNoise> {
    WhiteNoise::from_held_std(values.load(CH2_NOISE_STD), values.noise_hold_time)
}

/// [`chapter2_noise_with`] the identified values.
pub fn chapter2_noise() -> Result<WhiteNoise> {
    chapter2_noise_with(&Chapter2Values::IDENTIFIED)
}

fn chapter2_pair<F: Signal>(
    values: &Chapter2Values,
    mu: f64,
    load: F,
) -> Result<FrictionPair<SquareWave, F>> {
    Ok(FrictionPair::new(
        chapter2_stiffness_with(values)?,
        ContactDamping::new(values.contact_damping()?)?,
        chapter2_friction_with(values, mu)?,
        Backlash::new(table_2_1().backlash)?,
        KinematicPinion::new(0.0, values.pinion_speed)?,
        load,
    ))
}

/// Chapter 2's friction model (Eq. 2.15) with Table 2.1, friction coefficient μ, the
/// deterministic load of Eq. 2.19 and the omitted values `values`; add
/// [`chapter2_noise_with`] with `with_noise` for §2.4. Start it at rest, `δ = δ̇ = 0`.
pub fn chapter2_with(
    values: &Chapter2Values,
    mu: f64,
) -> Result<FrictionPair<SquareWave, FourierSeries>> {
    let load = FourierSeries::cosine(
        values.load(CH2_PHI0),
        &[Harmonic::new(
            values.load(CH2_PHI1),
            values.load_frequency,
            0.0,
        )?],
    )?;
    chapter2_pair(values, mu, load)
}

/// [`chapter2_with`] the identified values.
pub fn chapter2(mu: f64) -> Result<FrictionPair<SquareWave, FourierSeries>> {
    chapter2_with(&Chapter2Values::IDENTIFIED, mu)
}

/// [`chapter2_with`] the values read by eye ([`Chapter2Values::BY_EYE`]).
pub fn chapter2_by_eye(mu: f64) -> Result<FrictionPair<SquareWave, FourierSeries>> {
    chapter2_with(&Chapter2Values::BY_EYE, mu)
}

/// Chapter 2's pair under the constant load S1 of Section 2.5, `Φ = Φ0` (Table 2.3's
/// mean), for Table 2.4 and the S1 center distance. Start it at rest.
pub fn chapter2_constant_load_with(
    values: &Chapter2Values,
    mu: f64,
) -> Result<FrictionPair<SquareWave, Constant>> {
    chapter2_pair(values, mu, Constant::new(values.load(CH2_PHI0))?)
}

/// Table 2.3's Gaussian diffusion load: `λ = 0`, `σ = 5×10³`, `Φ(0) ~ N(2×10⁴, (5×10³)²)`
/// (SI).
pub fn chapter2_diffusion_load() -> Result<DiffusionLoad> {
    chapter2_diffusion_load_with(&Chapter2Values::IDENTIFIED)
}

/// Table 2.3's Gaussian diffusion load in the unit reading of `values`.
pub fn chapter2_diffusion_load_with(values: &Chapter2Values) -> Result<DiffusionLoad> {
    DiffusionLoad::new(
        0.0,
        values.load(5.0e3),
        values.load(2.0e4),
        values.load(5.0e3),
    )
}

/// Chapter 2's friction model driven by Table 2.3's diffusion load (Section 2.5), with
/// the omitted values `values`: state `(δ, δ̇, Φ)`; start it with
/// `initial_state(0.0, 0.0, rng)`, which draws `Φ(0)`.
pub fn chapter2_diffusion_with(
    values: &Chapter2Values,
    mu: f64,
) -> Result<DiffusionLoaded<FrictionPair<SquareWave, Constant>>> {
    DiffusionLoaded::new(
        chapter2_pair(values, mu, Constant::new(0.0)?)?,
        chapter2_diffusion_load_with(values)?,
    )
}

/// [`chapter2_diffusion_with`] the identified values.
pub fn chapter2_diffusion(mu: f64) -> Result<DiffusionLoaded<FrictionPair<SquareWave, Constant>>> {
    chapter2_diffusion_with(&Chapter2Values::IDENTIFIED, mu)
}

/// Chapter 2's model in the two-degree-of-freedom form of Eqs. 2.1–2.2, with balanced
/// torques that reproduce the equivalent load of Eq. 2.19 through Eq. 2.11:
/// `T1 = Φ(t) R_b1 / q3`, `T2 = −(R_b2/R_b1) T1`. Start it with
/// [`chapter2_two_dof_rest_state_with`].
pub fn chapter2_two_dof_with(
    values: &Chapter2Values,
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
            scale * values.load(CH2_PHI0),
            &[Harmonic::new(
                scale * values.load(CH2_PHI1),
                values.load_frequency,
                0.0,
            )?],
        )
    };
    Ok(TwoDofFrictionPair::new(
        pair,
        chapter2_stiffness_with(values)?,
        ContactDamping::new(values.contact_damping()?)?,
        chapter2_friction_with(values, mu)?,
        Backlash::new(pair.inputs().backlash)?,
        torque(t1)?,
        torque(t2)?,
    ))
}

/// [`chapter2_two_dof_with`] the identified values.
pub fn chapter2_two_dof(
    mu: f64,
) -> Result<TwoDofFrictionPair<SquareWave, FourierSeries, FourierSeries>> {
    chapter2_two_dof_with(&Chapter2Values::IDENTIFIED, mu)
}

/// Rest state of [`chapter2_two_dof_with`]: both gears at angle 0, turning at the nominal
/// speeds `ω1` and `ω1 R_b1 / R_b2` (no relative motion).
pub fn chapter2_two_dof_rest_state_with(values: &Chapter2Values) -> Result<State<4>> {
    let pair = chapter2_geometry()?;
    let ratio = pair.base_radius_pinion() / pair.base_radius_gear();
    Ok(State::<4>::new(
        0.0,
        values.pinion_speed,
        0.0,
        values.pinion_speed * ratio,
    ))
}

/// [`chapter2_two_dof_rest_state_with`] the identified values.
pub fn chapter2_two_dof_rest_state() -> Result<State<4>> {
    chapter2_two_dof_rest_state_with(&Chapter2Values::IDENTIFIED)
}

// ---------------------------------------------------------------------------------------
// Chapter 3
// ---------------------------------------------------------------------------------------

/// The values Chapter 3 leaves out (`docs/assumptions.md`).
///
/// [`Chapter3Values::IDENTIFIED`] are fitted to Table 3.4 and Fig. 3.5 by
/// `cargo run --release --example calibrate -- --chapter 3` and are the defaults of every
/// Chapter 3 preset; [`Chapter3Values::BY_EYE`] are the earlier choices.
///
/// ```
/// use geardyn_thesis::values::{self, Chapter3Values};
///
/// let v = Chapter3Values::BY_EYE;
/// assert_eq!(v.pinion_teeth, 24);
/// // c from the damping ratio of the δ mode, whose stiffness is K̄ R_g L / I_g
/// let c = v.damping_coefficient()?;
/// assert!((c - 1145.0).abs() < 1.0);
/// let pair = values::chapter3_with(&v, 1.0)?;
/// assert_eq!(pair.lever().value(), values::chapter3_geometry_with(&v)?.lever_arm(0.04));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chapter3Values {
    /// Pinion tooth number `Z_p` (sets the mesh angle `2π/Z_p`).
    pub pinion_teeth: u32,
    /// Damping ratio ζ of the δ mode at the mean stiffness, `c = 2ζ√(K̄ R_g L / I_g) / (R_g L / I_g)`.
    pub damping_ratio: f64,
    /// Form of the lever arm (Eq. 3.7 as printed, or derived from Eqs. 3.1–3.2).
    pub lever_arm: LeverForm,
    /// Hold time of the sampled speed and load noises (s): `r_i` are per-sample variances,
    /// intensities `r_i h`.
    pub noise_hold_time: f64,
}

impl Chapter3Values {
    /// The values identified from Table 3.4 and Fig. 3.5: `Z_p = 18` (module 4 mm), the
    /// lever arm as Eq. 3.7 prints it, ζ = 0.188, a hold of 8.1×10⁻⁵ s.
    pub const IDENTIFIED: Self = Self {
        pinion_teeth: 18,
        damping_ratio: 0.188,
        lever_arm: LeverForm::Literal,
        noise_hold_time: 8.1e-5,
    };
    /// The earlier choices: `Z_p = 24` from the base radius and module 3, ζ = 0.05 of the
    /// δ mode (`c = 1.15×10³ N s/m`, rounded), the derived lever arm, Chapter 2's 10⁻⁴ s hold.
    pub const BY_EYE: Self = Self {
        pinion_teeth: 24,
        damping_ratio: 0.05,
        lever_arm: LeverForm::Derived,
        noise_hold_time: 1.0e-4,
    };

    /// The viscous mesh damping `c` (N s/m) of [`Chapter3Values::damping_ratio`].
    ///
    /// # Errors
    ///
    /// Those of [`chapter3_geometry_with`].
    pub fn damping_coefficient(&self) -> Result<f64> {
        let pair = chapter3_geometry_with(self)?;
        let arm = LeverArm::new(&pair, CH3_MU, self.lever_arm)?.value();
        let f = CONTACT_RATIO - 1.0;
        let kbar = f * STIFFNESS_DOUBLE + (1.0 - f) * STIFFNESS_SINGLE;
        let per_stiffness = pair.inputs().base_radius_gear * arm / pair.inputs().inertia_gear;
        Ok(2.0 * self.damping_ratio * (kbar * per_stiffness).sqrt() / per_stiffness)
    }
}

/// Chapter 3 viscous mesh damping `c` (N s/m) of [`Chapter3Values::BY_EYE`] as it was
/// rounded there (ζ ≈ 0.05).
pub const CH3_DAMPING_BY_EYE: f64 = 1.15e3;
/// Chapter 3 friction coefficient (Table 3.3).
pub const CH3_MU: f64 = 0.04;
/// Eq. 3.23's `r2 = 2500`, read as the per-sample variance of the load noise ((N m)²),
/// held over the Chapter 3 hold time: `η2 = √r2 / E(T)` (Eq. 3.29) treats `√r2` as a
/// standard deviation of the load (`docs/assumptions.md`).
pub const CH3_LOAD_VARIANCE: f64 = 2500.0;
/// Eq. 3.27's `r1 = 25`, read as the per-sample variance of the speed noise ((rad/s)²):
/// the thesis's "ratio of the uncertainty" `5/800 = 0.625 %` (Eq. 3.28) treats
/// `√r1 = 5 rad/s` as a standard deviation of the speed.
pub const CH3_SPEED_VARIANCE: f64 = 25.0;
/// White-noise intensity of the Chapter 3 load noise, `r2 h` ((N m)² s), identified hold.
pub const CH3_LOAD_INTENSITY: f64 = CH3_LOAD_VARIANCE * Chapter3Values::IDENTIFIED.noise_hold_time;
/// White-noise intensity of the Chapter 3 speed noise, `r1 h` (rad²/s), identified hold.
pub const CH3_SPEED_INTENSITY: f64 =
    CH3_SPEED_VARIANCE * Chapter3Values::IDENTIFIED.noise_hold_time;
/// Mean driving speed `E(θ̇p)` of Eqs. 3.24 and 3.27 at λ1 = 1 (rad/s).
pub const CH3_MEAN_SPEED: f64 = 800.0;
/// Mean load `E(T)` of Eq. 3.23 (N m).
pub const CH3_MEAN_LOAD: f64 = 500.0;

/// Table 3.3's pair with the tooth number of `values`.
pub fn chapter3_geometry_with(values: &Chapter3Values) -> Result<LumpedPair> {
    LumpedPair::new(LumpedPairInputs {
        teeth_pinion: values.pinion_teeth,
        ..table_3_3()
    })
}

/// Table 3.3's pair (tooth number of [`Chapter3Values::IDENTIFIED`]).
pub fn chapter3_geometry() -> Result<LumpedPair> {
    chapter3_geometry_with(&Chapter3Values::IDENTIFIED)
}

/// Chapter 3's square-wave stiffness (Table 3.3 levels), indexed by the pinion angle.
pub fn chapter3_stiffness_with(values: &Chapter3Values) -> Result<SquareWave> {
    SquareWave::from_contact_ratio(
        STIFFNESS_DOUBLE,
        STIFFNESS_SINGLE,
        chapter3_geometry_with(values)?.mesh_angle(),
        CONTACT_RATIO,
    )
}

/// [`chapter3_stiffness_with`] the identified values.
pub fn chapter3_stiffness() -> Result<SquareWave> {
    chapter3_stiffness_with(&Chapter3Values::IDENTIFIED)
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

/// Chapter 3's speed-driven model (Eq. 3.11) with Table 3.3, the omitted values `values`,
/// the load of Eq. 3.23 (deterministic part) and the speed of Eq. 3.24 scaled by λ1. Add
/// [`chapter3_load_noise_with`] with `with_noise` for §3.3.2. Start it at `rest_state()`.
pub fn chapter3_with(
    values: &Chapter3Values,
    lambda1: f64,
) -> Result<SpeedDrivenPair<SquareWave, FourierSeries>> {
    let pair = chapter3_geometry_with(values)?;
    Ok(SpeedDrivenPair::new(
        pair,
        chapter3_stiffness_with(values)?,
        ViscousDamping::new(values.damping_coefficient()?)?,
        Backlash::new(pair.inputs().backlash)?,
        LeverArm::new(&pair, CH3_MU, values.lever_arm)?,
        chapter3_load()?,
        chapter3_speed(lambda1)?,
    ))
}

/// [`chapter3_with`] the identified values.
///
/// ```
/// use geardyn::integrate::Rk4;
/// use geardyn_thesis::values;
/// use geardyn::system::State;
///
/// let pair = values::chapter3(0.3)?;
/// let states = Rk4::new(1e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &[0.0, 5e-3])?;
/// assert!(states[1].iter().all(|v| v.is_finite()));
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn chapter3(lambda1: f64) -> Result<SpeedDrivenPair<SquareWave, FourierSeries>> {
    chapter3_with(&Chapter3Values::IDENTIFIED, lambda1)
}

/// [`chapter3_with`] the earlier values ([`Chapter3Values::BY_EYE`], with the damping
/// `c` = [`CH3_DAMPING_BY_EYE`] as it was rounded).
pub fn chapter3_by_eye(lambda1: f64) -> Result<SpeedDrivenPair<SquareWave, FourierSeries>> {
    let v = Chapter3Values::BY_EYE;
    let pair = chapter3_geometry_with(&v)?;
    Ok(SpeedDrivenPair::new(
        pair,
        chapter3_stiffness_with(&v)?,
        ViscousDamping::new(CH3_DAMPING_BY_EYE)?,
        Backlash::new(pair.inputs().backlash)?,
        LeverArm::new(&pair, CH3_MU, v.lever_arm)?,
        chapter3_load()?,
        chapter3_speed(lambda1)?,
    ))
}

/// The load noise `ξ2` of Eq. 3.23: per-sample variance `r2 = 2500` held over the hold
/// time of `values`.
pub fn chapter3_load_noise_with(values: &Chapter3Values) -> Result<WhiteNoise> {
    WhiteNoise::from_held_variance(CH3_LOAD_VARIANCE, values.noise_hold_time)
}

/// [`chapter3_load_noise_with`] the identified values.
pub fn chapter3_load_noise() -> Result<WhiteNoise> {
    chapter3_load_noise_with(&Chapter3Values::IDENTIFIED)
}

/// The speed noise `ξ1` of Eq. 3.27: per-sample variance `r1 = 25` held over the hold
/// time of `values`.
pub fn chapter3_speed_noise_with(values: &Chapter3Values) -> Result<WhiteNoise> {
    WhiteNoise::from_held_variance(CH3_SPEED_VARIANCE, values.noise_hold_time)
}

/// [`chapter3_speed_noise_with`] the identified values.
pub fn chapter3_speed_noise() -> Result<WhiteNoise> {
    chapter3_speed_noise_with(&Chapter3Values::IDENTIFIED)
}

/// Chapter 3's pair under the stochastic speed of Eq. 3.27 and the stochastic load of
/// Eq. 3.23, in the consistent form; start it at `rest_state()`.
pub fn chapter3_stochastic_speed_with(
    values: &Chapter3Values,
) -> Result<LoadNoise<StochasticSpeedPair<SquareWave, FourierSeries>>> {
    Ok(StochasticSpeedPair::new(
        chapter3_with(values, 1.0)?,
        chapter3_speed_noise_with(values)?,
    )
    .with_noise(chapter3_load_noise_with(values)?))
}

/// [`chapter3_stochastic_speed_with`] the identified values.
pub fn chapter3_stochastic_speed(
) -> Result<LoadNoise<StochasticSpeedPair<SquareWave, FourierSeries>>> {
    chapter3_stochastic_speed_with(&Chapter3Values::IDENTIFIED)
}

/// The pair of Section 3.3.4 (Table 3.4) at sensitivity levels `η1`, `η2` (fractions,
/// not percent; Eqs. 3.28–3.29): per-sample variances `r1 = (η1 E θ̇p)²` and
/// `r2 = (η2 E T)²` with `E θ̇p` = [`CH3_MEAN_SPEED`], `E T` = [`CH3_MEAN_LOAD`], held over
/// the hold time of `values`; otherwise as [`chapter3_stochastic_speed_with`].
///
/// ```
/// use geardyn_thesis::values::{self, Chapter3Values};
/// let v = Chapter3Values::IDENTIFIED;
/// let pair = values::chapter3_sensitivity_with(&v, 0.00625, 0.1)?;
/// // η1 = 0.625 %, η2 = 10 % are Eq. 3.27's r1 = 25 and Eq. 3.23's r2 = 2500
/// let reference = values::chapter3_stochastic_speed_with(&v)?;
/// assert!((pair.inner().speed_noise().intensity() / reference.inner().speed_noise().intensity() - 1.0).abs() < 1e-12);
/// assert!((pair.noise().intensity() / reference.noise().intensity() - 1.0).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`eta1`, `eta2`), and
/// [`ConfigError::NotFinite`] (`variance`) if `(η E)²` overflows.
pub fn chapter3_sensitivity_with(
    values: &Chapter3Values,
    eta1: f64,
    eta2: f64,
) -> Result<LoadNoise<StochasticSpeedPair<SquareWave, FourierSeries>>> {
    non_negative("eta1", eta1)?;
    non_negative("eta2", eta2)?;
    let r1 = (eta1 * CH3_MEAN_SPEED).powi(2);
    let r2 = (eta2 * CH3_MEAN_LOAD).powi(2);
    let h = values.noise_hold_time;
    Ok(StochasticSpeedPair::new(
        chapter3_with(values, 1.0)?,
        WhiteNoise::from_held_variance(r1, h)?,
    )
    .with_noise(WhiteNoise::from_held_variance(r2, h)?))
}

/// [`chapter3_sensitivity_with`] the identified values.
///
/// # Errors
///
/// As [`chapter3_sensitivity_with`].
pub fn chapter3_sensitivity(
    eta1: f64,
    eta2: f64,
) -> Result<LoadNoise<StochasticSpeedPair<SquareWave, FourierSeries>>> {
    chapter3_sensitivity_with(&Chapter3Values::IDENTIFIED, eta1, eta2)
}

// ---------------------------------------------------------------------------------------
// Chapter 4
// ---------------------------------------------------------------------------------------

/// The values Chapter 4 leaves out (`docs/assumptions.md`); the rest of the pair —
/// stiffness, pinion speed, friction factors — is Chapter 2's ([`Chapter2Values`]).
///
/// ```
/// use geardyn_thesis::values::{self, Chapter4Values};
///
/// let v = Chapter4Values::IDENTIFIED;
/// let pair = values::chapter4_with(&v)?;
/// // c L = 2 ζ √(k̄ L) at L = χ1, the mean stiffness of Chapter 2
/// let c = v.damping_coefficient()?;
/// assert_eq!(pair.coefficients().mesh().damping().coefficient(), c);
/// assert_eq!(values::chapter4_by_eye()?.coefficients().mesh().damping().coefficient(), 1.25);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chapter4Values {
    /// The viscous damping of Eq. 4.45, as the damping ratio of the contact mode at the
    /// mean stiffness and `L = χ1`, or as `c` itself (kg/s).
    pub damping: ViscousDampingValue,
    /// The angle `L(θ1)` reads: kinematic, or with the displacement (`θ1` stochastic).
    pub pinion_angle: PinionAngleForm,
    /// How the roll angle enters `L` (Eq. 4.46): wrapped, as the periodicity of σ2 with the
    /// mesh period (Fig. 4.5, Eqs. 4.57–4.58) requires.
    pub roll_angle: RollAngle,
}

/// How [`Chapter4Values::damping`] is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViscousDampingValue {
    /// The damping ratio ζ (dimensionless).
    Ratio(f64),
    /// The coefficient `c` (kg/s).
    Coefficient(f64),
}

/// The pinion angle of Chapter 4's `L(θ1)` ([`geardyn::system::PinionAngle`] without the
/// radius, which comes from Table 2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PinionAngleForm {
    /// `θ1 = ω1 t`.
    Kinematic,
    /// `θ1 = ω1 t + x / R_b1`.
    WithDisplacement,
}

impl Chapter4Values {
    /// The values identified from the Eq. 4.60 errors of μ1, σ1, σ2
    /// (`cargo run --release --example calibrate -- --chapter 4`): ζ = 5×10⁻³.
    pub const IDENTIFIED: Self = Self {
        damping: ViscousDampingValue::Ratio(5.0e-3),
        pinion_angle: PinionAngleForm::Kinematic,
        roll_angle: RollAngle::Wrapped,
    };
    /// The earlier choice, `c = 1.25 kg/s` from a settling by 0.25 s, on the by-eye pair.
    pub const BY_EYE: Self = Self {
        damping: ViscousDampingValue::Coefficient(1.25),
        pinion_angle: PinionAngleForm::Kinematic,
        roll_angle: RollAngle::Wrapped,
    };

    /// The damping `c` (kg/s) on the identified Chapter 2 pair.
    ///
    /// # Errors
    ///
    /// Those of [`chapter2_geometry`].
    pub fn damping_coefficient(&self) -> Result<f64> {
        self.damping_coefficient_on(&Chapter2Values::IDENTIFIED)
    }

    fn damping_coefficient_on(&self, pair: &Chapter2Values) -> Result<f64> {
        Ok(match self.damping {
            ViscousDampingValue::Coefficient(c) => c,
            ViscousDampingValue::Ratio(zeta) => {
                let l = chapter2_geometry()?.friction_factors().q3;
                2.0 * zeta * (pair.mean_stiffness() * l).sqrt() / l
            }
        })
    }

    /// The same values with another damping ratio.
    pub fn with_damping_ratio(self, zeta: f64) -> Self {
        Self {
            damping: ViscousDampingValue::Ratio(zeta),
            ..self
        }
    }
}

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

fn chapter4_on(
    pair_values: &Chapter2Values,
    values: &Chapter4Values,
) -> Result<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>> {
    let pair = chapter2_geometry()?;
    let q = pair.friction_factors();
    let chi = FrictionFactors::new(q.q1, q.q2, q.q3)?;
    let mut coefficients = FrictionCoefficients::new(
        ViscousDamping::new(values.damping_coefficient_on(pair_values)?)?,
        chapter2_stiffness_with(pair_values)?,
        Backlash::new(pair.inputs().backlash)?,
        Friction::new(CH4_MU, chi, pair.mesh_angle())?.with_roll_angle(values.roll_angle),
        KinematicPinion::new(0.0, pair_values.pinion_speed)?,
    );
    if values.pinion_angle == PinionAngleForm::WithDisplacement {
        coefficients = coefficients.with_pinion_angle(PinionAngle::WithDisplacement {
            base_radius: pair.base_radius_pinion(),
        })?;
    }
    let load = FourierSeries::cosine(CH4_F0, &[Harmonic::new(CH4_F1, CH4_OMEGA, 0.0)?])?;
    Ok(GeneralPair::new(coefficients, load))
}

/// Chapter 4's case study (Eqs. 4.45–4.46) with deterministic load `f0 + f1 cos φt` and
/// the omitted values `values`, on the identified Chapter 2 pair: `χ1, χ2, χ3 = q3, q2, q1`
/// of Table 2.1's pair, `k` Chapter 2's stiffness, μ = 0.04. Add
/// `WhiteNoise::from_intensity(CH4_INTENSITY)` with `with_noise` for the stochastic case.
pub fn chapter4_with(
    values: &Chapter4Values,
) -> Result<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>> {
    chapter4_on(&Chapter2Values::IDENTIFIED, values)
}

/// [`chapter4_with`] the identified values.
///
/// ```
/// use geardyn::excitation::WhiteNoise;
/// use geardyn::integrate::Rk4;
/// use geardyn_thesis::values;
/// use geardyn::system::{LoadInput, State};
///
/// let pair = values::chapter4()?;
/// let grid = [0.0, 2e-3, 4e-3];
/// let states = Rk4::new(1e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &grid)?;
/// assert!(states.iter().all(|x| x.iter().all(|v| v.is_finite())));
/// // the stochastic case: white noise of the thesis's intensity on the load
/// let noisy = pair.with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY)?);
/// assert_eq!(noisy.noise().intensity(), values::CH4_INTENSITY);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn chapter4() -> Result<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>> {
    chapter4_with(&Chapter4Values::IDENTIFIED)
}

/// The earlier case study: [`Chapter4Values::BY_EYE`] on the by-eye Chapter 2 pair
/// ([`Chapter2Values::BY_EYE`]).
pub fn chapter4_by_eye() -> Result<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>> {
    chapter4_on(&Chapter2Values::BY_EYE, &Chapter4Values::BY_EYE)
}
