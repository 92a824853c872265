use crate::error::Result;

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

impl DiscPairInputs {
    /// Table 2.1 in SI units (Poisson ratio 0.3: the printed 0.03 is a misprint).
    pub fn table_2_1() -> Self {
        todo!()
    }
}

/// A validated pair of solid-disc gears and its derived quantities (Eqs. 2.6, 2.8, 2.12–2.14).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscPair {
    inputs: DiscPairInputs,
}

impl DiscPair {
    /// Validate the inputs.
    pub fn new(inputs: DiscPairInputs) -> Result<Self> {
        todo!()
    }
    /// The inputs.
    pub fn inputs(&self) -> &DiscPairInputs {
        &self.inputs
    }
    /// Base radius of the pinion `R_b1 = r1 cos α0`.
    pub fn base_radius_pinion(&self) -> f64 {
        todo!()
    }
    /// Base radius of the gear `R_b2 = r2 cos α0`.
    pub fn base_radius_gear(&self) -> f64 {
        todo!()
    }
    /// Pinion inertia `J1 = ρ π r1⁴ L / 2`.
    pub fn inertia_pinion(&self) -> f64 {
        todo!()
    }
    /// Gear inertia `J2 = ρ π r2⁴ L / 2`.
    pub fn inertia_gear(&self) -> f64 {
        todo!()
    }
    /// Length of the line of action `l = (R_b1 + R_b2) sin α0` (Eq. 2.6).
    pub fn line_of_action(&self) -> f64 {
        todo!()
    }
    /// Half tooth angle `θ_b1 = π/(2 Z1) + tan α0 − α0` (Eq. 2.8).
    pub fn half_tooth_angle(&self) -> f64 {
        todo!()
    }
    /// Mesh angle `φn = 2π / Z1` (pinion rotation per mesh cycle).
    pub fn mesh_angle(&self) -> f64 {
        todo!()
    }
    /// `q1, q2, q3` (Eqs. 2.12–2.14).
    pub fn friction_factors(&self) -> FrictionFactors {
        todo!()
    }
    /// The pinion roll angle within a mesh cycle at which the contact point passes the pitch
    /// point, from `X1 = (α0 + θ1 + θ_b1) R_b1 = R_b1 tan α0` (Eq. 2.7), wrapped into `[0, φn)`.
    pub fn pitch_roll_angle(&self) -> f64 {
        todo!()
    }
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

impl LumpedPairInputs {
    /// Table 3.3 in SI units, with the tooth number that Table 3.3 omits taken from
    /// `docs/assumptions.md`.
    pub fn table_3_3() -> Self {
        todo!()
    }
}

/// A validated pair given by inertias and base radii, with Chapter 3's lever arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedPair {
    inputs: LumpedPairInputs,
}

impl LumpedPair {
    /// Validate the inputs.
    pub fn new(inputs: LumpedPairInputs) -> Result<Self> {
        todo!()
    }
    /// The inputs.
    pub fn inputs(&self) -> &LumpedPairInputs {
        &self.inputs
    }
    /// Length of the line of action `l = (R_p + R_g) sin α0`.
    pub fn line_of_action(&self) -> f64 {
        todo!()
    }
    /// Mesh angle `2π / Z_p`.
    pub fn mesh_angle(&self) -> f64 {
        todo!()
    }
    /// Lever arm derived from Eqs. 3.1–3.2: `L = R_p + R_g + μ l`.
    pub fn lever_arm(&self, mu: f64) -> f64 {
        todo!()
    }
    /// Lever arm as Eq. 3.7 prints it: `L = R_g − R_p + μ (R_g + R_p) sin α0`.
    pub fn lever_arm_literal(&self, mu: f64) -> f64 {
        todo!()
    }
}
