use crate::error::ConfigError;
use core::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::check;
use crate::error::{Error, Result};

use super::FrictionFactors;

/// Inputs of a pair of solid-disc gears (Table 2.1), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscPairInputs {
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Young's modulus E (Pa), both gears.
    pub youngs_modulus: f64,
    /// Poisson ratio ν ∈ [0, 0.5), both gears.
    pub poisson_ratio: f64,
    /// Pitch radius of the pinion r1 (m).
    pub pitch_radius_pinion: f64,
    /// Pitch radius of the gear r2 (m).
    pub pitch_radius_gear: f64,
    /// Pressure angle α0 (rad), in (0, π/2).
    pub pressure_angle: f64,
    /// Number of teeth of the pinion Z1 (≥ 1).
    pub teeth_pinion: u32,
    /// Number of teeth of the gear Z2 (≥ 1).
    pub teeth_gear: u32,
    /// Face width L (m).
    pub face_width: f64,
    /// Backlash half-gap b (m).
    pub backlash: f64,
}

fn teeth(name: &'static str, z: u32) -> Result<()> {
    if z < 1 {
        return Err(Error::Config(ConfigError::TooFew {
            name,
            value: z as usize,
            min: 1,
        }));
    }
    Ok(())
}

fn pressure_angle(alpha0: f64) -> Result<f64> {
    check::open_range("pressure_angle", alpha0, 0.0, FRAC_PI_2, "(0, π/2)")
}

/// A validated pair of solid-disc gears and its derived quantities (Eqs. 2.6, 2.8, 2.12–2.14).
///
/// As implemented: `R_b = r cos α0` (m), `J = ρ π r⁴ L / 2` (kg m²), `l = (R_b1 + R_b2)
/// sin α0` (Eq. 2.6), `θ_b1 = π/(2 Z1) + tan α0 − α0` (Eq. 2.8), `φn = 2π/Z1`, and
/// `q1 = α0 (R_b1²/J1 + R_b2²/J2) + θ_b1 (R_b1²/J1 − R_b1 R_b2/J2)` (Eq. 2.12 as printed),
/// `q2 = R_b1²/J1 − R_b1 R_b2/J2` (Eq. 2.13), `q3 = R_b1²/J1 + R_b2²/J2` (Eq. 2.14), in 1/kg.
///
/// # Example
///
/// ```
/// use geardyn::mesh::{DiscPair, DiscPairInputs};
///
/// // Table 2.1 of the thesis in SI units
/// let inputs = DiscPairInputs {
///     density: 7800.0,
///     youngs_modulus: 2.068e11,
///     poisson_ratio: 0.3,
///     pitch_radius_pinion: 0.020,
///     pitch_radius_gear: 0.080,
///     pressure_angle: 20.0_f64.to_radians(),
///     teeth_pinion: 20,
///     teeth_gear: 80,
///     face_width: 0.010,
///     backlash: 5.0e-5,
/// };
/// let pair = DiscPair::new(inputs)?;
/// let rb1 = 0.020 * 20.0_f64.to_radians().cos();
/// assert!((pair.base_radius_pinion() - rb1).abs() < 1e-15);
/// let j1 = 7800.0 * core::f64::consts::PI * 0.020_f64.powi(4) * 0.010 / 2.0;
/// assert!((pair.inertia_pinion() - j1).abs() < 1e-18);
/// assert!((pair.mesh_angle() - core::f64::consts::TAU / 20.0).abs() < 1e-15);
///
/// let mut bad = inputs;
/// bad.poisson_ratio = 0.5;
/// assert!(DiscPair::new(bad).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscPair {
    inputs: DiscPairInputs,
}

impl DiscPair {
    /// Validate the inputs.
    ///
    /// # Errors
    ///
    /// Each error names the field: [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for
    /// `density`, `youngs_modulus`, `pitch_radius_pinion`, `pitch_radius_gear`,
    /// `face_width`; [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) for `poisson_ratio` outside `[0, 0.5)` and
    /// `pressure_angle` outside `(0, π/2)`; [`ConfigError::TooFew`](crate::ConfigError::TooFew) for `teeth_pinion`,
    /// `teeth_gear` = 0; [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) for `backlash`.
    /// Derived quantities that under- or overflow are reported under their accessor's
    /// name (`inertia_pinion`, `inertia_gear` not positive and finite; `q1`, `q2`, `q3`
    /// not finite; `line_of_action` not finite).
    pub fn new(inputs: DiscPairInputs) -> Result<Self> {
        check::positive("density", inputs.density)?;
        check::positive("youngs_modulus", inputs.youngs_modulus)?;
        check::in_range(
            "poisson_ratio",
            inputs.poisson_ratio,
            0.0,
            0.5,
            false,
            "[0, 0.5)",
        )?;
        check::positive("pitch_radius_pinion", inputs.pitch_radius_pinion)?;
        check::positive("pitch_radius_gear", inputs.pitch_radius_gear)?;
        pressure_angle(inputs.pressure_angle)?;
        teeth("teeth_pinion", inputs.teeth_pinion)?;
        teeth("teeth_gear", inputs.teeth_gear)?;
        check::positive("face_width", inputs.face_width)?;
        check::non_negative("backlash", inputs.backlash)?;
        let pair = Self { inputs };
        check::positive("inertia_pinion", pair.inertia_pinion())?;
        check::positive("inertia_gear", pair.inertia_gear())?;
        check::finite("line_of_action", pair.line_of_action())?;
        let q = pair.friction_factors();
        FrictionFactors::new(q.q1, q.q2, q.q3)?;
        Ok(pair)
    }
    /// The inputs.
    pub fn inputs(&self) -> &DiscPairInputs {
        &self.inputs
    }
    /// Base radius of the pinion `R_b1 = r1 cos α0` (m).
    #[inline]
    pub fn base_radius_pinion(&self) -> f64 {
        self.inputs.pitch_radius_pinion * self.inputs.pressure_angle.cos()
    }
    /// Base radius of the gear `R_b2 = r2 cos α0` (m).
    #[inline]
    pub fn base_radius_gear(&self) -> f64 {
        self.inputs.pitch_radius_gear * self.inputs.pressure_angle.cos()
    }
    /// Pinion inertia `J1 = ρ π r1⁴ L / 2` (kg m²).
    #[inline]
    pub fn inertia_pinion(&self) -> f64 {
        disc_inertia(
            self.inputs.density,
            self.inputs.pitch_radius_pinion,
            self.inputs.face_width,
        )
    }
    /// Gear inertia `J2 = ρ π r2⁴ L / 2` (kg m²).
    #[inline]
    pub fn inertia_gear(&self) -> f64 {
        disc_inertia(
            self.inputs.density,
            self.inputs.pitch_radius_gear,
            self.inputs.face_width,
        )
    }
    /// Length of the line of action `l = (R_b1 + R_b2) sin α0` (Eq. 2.6; m).
    #[inline]
    pub fn line_of_action(&self) -> f64 {
        (self.base_radius_pinion() + self.base_radius_gear()) * self.inputs.pressure_angle.sin()
    }
    /// Half tooth angle `θ_b1 = π/(2 Z1) + tan α0 − α0` (Eq. 2.8; rad).
    #[inline]
    pub fn half_tooth_angle(&self) -> f64 {
        let a = self.inputs.pressure_angle;
        PI / (2.0 * f64::from(self.inputs.teeth_pinion)) + a.tan() - a
    }
    /// Mesh angle `φn = 2π / Z1` (pinion rotation per mesh cycle; rad).
    #[inline]
    pub fn mesh_angle(&self) -> f64 {
        TAU / f64::from(self.inputs.teeth_pinion)
    }
    /// `q1, q2, q3` (Eqs. 2.12–2.14; 1/kg).
    pub fn friction_factors(&self) -> FrictionFactors {
        let (rb1, rb2) = (self.base_radius_pinion(), self.base_radius_gear());
        let (j1, j2) = (self.inertia_pinion(), self.inertia_gear());
        let q2 = rb1 * rb1 / j1 - rb1 * rb2 / j2;
        let q3 = rb1 * rb1 / j1 + rb2 * rb2 / j2;
        let q1 = self.inputs.pressure_angle * q3 + self.half_tooth_angle() * q2;
        FrictionFactors { q1, q2, q3 }
    }
    /// The pinion roll angle within a mesh cycle at which the contact point passes the pitch
    /// point, from `X1 = (α0 + θ1 + θ_b1) R_b1 = R_b1 tan α0` (Eq. 2.7), wrapped into `[0, φn)`.
    ///
    /// `θ* = (tan α0 − α0 − θ_b1) rem_euclid φn`; with Eq. 2.8 this is
    /// `(−π/(2 Z1)) rem_euclid (2π/Z1) = 3π/(2 Z1)`, three quarters of the mesh cycle.
    pub fn pitch_roll_angle(&self) -> f64 {
        let a = self.inputs.pressure_angle;
        let phi = self.mesh_angle();
        let r = (a.tan() - a - self.half_tooth_angle()).rem_euclid(phi);
        if r < phi {
            r
        } else {
            0.0
        }
    }
}

#[inline]
fn disc_inertia(density: f64, radius: f64, width: f64) -> f64 {
    let r2 = radius * radius;
    0.5 * density * PI * r2 * r2 * width
}

/// Inputs of a gear pair given by inertias and base radii (Table 3.3), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedPairInputs {
    /// Pinion inertia I_p (kg m²).
    pub inertia_pinion: f64,
    /// Gear inertia I_g (kg m²).
    pub inertia_gear: f64,
    /// Pinion base radius R_p (m).
    pub base_radius_pinion: f64,
    /// Gear base radius R_g (m).
    pub base_radius_gear: f64,
    /// Pressure angle α0 (rad), in (0, π/2).
    pub pressure_angle: f64,
    /// Number of teeth of the pinion (sets the mesh angle `2π/Z_p`).
    pub teeth_pinion: u32,
    /// Backlash half-gap b (m).
    pub backlash: f64,
}

/// A validated pair given by inertias and base radii, with Chapter 3's lever arm.
///
/// Eq. 3.7 prints `L = R_g − R_p + μ (R_g + R_p) sin α0`; subtracting Eq. 3.2 from
/// Eq. 3.1 as the text says gives `L = R_p + R_g + μ l` with `l = (R_p + R_g) sin α0`.
/// [`LumpedPair::lever_arm`] is the derived form (the default), and
/// [`LumpedPair::lever_arm_literal`] the printed one.
///
/// # Example
///
/// ```
/// use geardyn::mesh::{LumpedPair, LumpedPairInputs};
///
/// // Table 3.3 of the thesis in SI units, 24 pinion teeth
/// let pair = LumpedPair::new(LumpedPairInputs {
///     inertia_pinion: 2.6e-4,
///     inertia_gear: 0.0045,
///     base_radius_pinion: 0.034,
///     base_radius_gear: 0.052,
///     pressure_angle: 20.0_f64.to_radians(),
///     teeth_pinion: 24,
///     backlash: 5.0e-5,
/// })?;
/// let l = 0.086 * 20.0_f64.to_radians().sin();
/// assert!((pair.lever_arm(0.04) - (0.086 + 0.04 * l)).abs() < 1e-15);
/// assert!((pair.lever_arm_literal(0.04) - (0.018 + 0.04 * l)).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedPair {
    inputs: LumpedPairInputs,
}

impl LumpedPair {
    /// Validate the inputs.
    ///
    /// # Errors
    ///
    /// Each error names the field: [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for
    /// `inertia_pinion`, `inertia_gear`, `base_radius_pinion`, `base_radius_gear`;
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) for `pressure_angle` outside `(0, π/2)`; [`ConfigError::TooFew`](crate::ConfigError::TooFew)
    /// for `teeth_pinion` = 0; [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) for `backlash`;
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`line_of_action`, `lever_arm`) if `l` or `R_p + R_g + l`
    /// (the lever arm at `μ = 1`) overflows.
    pub fn new(inputs: LumpedPairInputs) -> Result<Self> {
        check::positive("inertia_pinion", inputs.inertia_pinion)?;
        check::positive("inertia_gear", inputs.inertia_gear)?;
        check::positive("base_radius_pinion", inputs.base_radius_pinion)?;
        check::positive("base_radius_gear", inputs.base_radius_gear)?;
        pressure_angle(inputs.pressure_angle)?;
        teeth("teeth_pinion", inputs.teeth_pinion)?;
        check::non_negative("backlash", inputs.backlash)?;
        let pair = Self { inputs };
        check::finite("line_of_action", pair.line_of_action())?;
        check::finite("lever_arm", pair.lever_arm(1.0))?;
        Ok(pair)
    }
    /// The inputs.
    pub fn inputs(&self) -> &LumpedPairInputs {
        &self.inputs
    }
    /// Length of the line of action `l = (R_p + R_g) sin α0` (m).
    #[inline]
    pub fn line_of_action(&self) -> f64 {
        (self.inputs.base_radius_pinion + self.inputs.base_radius_gear)
            * self.inputs.pressure_angle.sin()
    }
    /// Mesh angle `2π / Z_p` (rad).
    #[inline]
    pub fn mesh_angle(&self) -> f64 {
        TAU / f64::from(self.inputs.teeth_pinion)
    }
    /// Lever arm derived from Eqs. 3.1–3.2: `L = R_p + R_g + μ l` (m).
    ///
    /// An unchecked accessor for the hot path: pass a validated `μ >= 0` (it is not
    /// checked here; a NaN `μ` gives a NaN arm, never a panic).
    #[inline]
    pub fn lever_arm(&self, mu: f64) -> f64 {
        self.inputs.base_radius_pinion + self.inputs.base_radius_gear + mu * self.line_of_action()
    }
    /// Lever arm as Eq. 3.7 prints it: `L = R_g − R_p + μ (R_g + R_p) sin α0` (m).
    ///
    /// Unchecked `μ`, as [`LumpedPair::lever_arm`].
    #[inline]
    pub fn lever_arm_literal(&self, mu: f64) -> f64 {
        self.inputs.base_radius_gear - self.inputs.base_radius_pinion + mu * self.line_of_action()
    }
}
