use crate::error::Result;

/// The geometric factors `q1, q2, q3` of Eqs. 2.12–2.14 (1/kg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionFactors {
    /// `q1` (Eq. 2.12).
    pub q1: f64,
    /// `q2` (Eq. 2.13).
    pub q2: f64,
    /// `q3` (Eq. 2.14).
    pub q3: f64,
}

impl FrictionFactors {
    /// Factors, all finite, `q3 > 0`.
    pub fn new(q1: f64, q2: f64, q3: f64) -> Result<Self> {
        todo!()
    }
}

/// How the roll angle enters the friction factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RollAngle {
    /// Wrapped to the current mesh cycle `[0, φn)` (default): the contact point returns to
    /// the start of the line of action every mesh period.
    Wrapped,
    /// Unbounded, as Eq. 2.16 is printed; `Q` grows without limit.
    Literal,
}

/// Sliding friction `F_f = μ (F + G)` through the factor
/// `Q(θ1) = q3 + s(θ1) μ (q1 + θ1 q2)` (Eqs. 2.5, 2.16), with `θ1` the pinion roll
/// angle within the mesh cycle and `s = ±1` the sliding direction (always +1 unless the
/// pitch-point reversal is enabled).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    mu: f64,
    factors: FrictionFactors,
    mesh_angle: f64,
    roll: RollAngle,
    pitch_angle: Option<f64>,
}

impl Friction {
    /// Coefficient `μ >= 0`, factors, mesh angle `φn > 0` (rad, `2π/Z1`).
    pub fn new(mu: f64, factors: FrictionFactors, mesh_angle: f64) -> Result<Self> {
        todo!()
    }
    /// Choose how the roll angle enters (default [`RollAngle::Wrapped`]).
    pub fn with_roll_angle(self, roll: RollAngle) -> Self {
        Self { roll, ..self }
    }
    /// Reverse the sliding direction at the pitch point, reached at roll angle
    /// `pitch_angle ∈ [0, φn)` within each mesh cycle: `s = −1` before it, `+1` after.
    pub fn with_pitch_reversal(self, pitch_angle: f64) -> Result<Self> {
        todo!()
    }
    /// μ.
    pub fn coefficient(&self) -> f64 {
        self.mu
    }
    /// The factors.
    pub fn factors(&self) -> FrictionFactors {
        self.factors
    }
    /// φn.
    pub fn mesh_angle(&self) -> f64 {
        self.mesh_angle
    }
    /// The pitch-point roll angle, if reversal is on.
    pub fn pitch_angle(&self) -> Option<f64> {
        self.pitch_angle
    }
    /// `Q(θ1)` at pinion angle `θ1` (Eq. 2.16).
    #[inline]
    pub fn q_factor(&self, theta1: f64) -> f64 {
        todo!()
    }
    /// The first pinion angle strictly after `theta1` at which `Q` jumps (a cycle end with
    /// the wrapped roll angle, or the pitch point); `None` if it never does.
    pub fn next_jump(&self, theta1: f64) -> Option<f64> {
        todo!()
    }
}

impl Friction {
    /// The roll angle `θw` that enters the friction arm and factor at pinion angle `θ1`
    /// (wrapped to `[0, φn)` or literal) and the sliding direction `s = ±1`.
    #[inline]
    pub fn sliding(&self, theta1: f64) -> (f64, f64) {
        let roll = match self.roll {
            RollAngle::Wrapped => theta1.rem_euclid(self.mesh_angle),
            RollAngle::Literal => theta1,
        };
        let sign = match self.pitch_angle {
            Some(p) if theta1.rem_euclid(self.mesh_angle) < p => -1.0,
            _ => 1.0,
        };
        (roll, sign)
    }
}
