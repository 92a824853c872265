use crate::error::Result;

use super::FourierSeries;

/// Angle, speed and acceleration of the pinion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinionMotion {
    /// Angle θp (rad).
    pub angle: f64,
    /// Speed θ̇p (rad/s).
    pub speed: f64,
    /// Acceleration θ̈p (rad/s²).
    pub acceleration: f64,
}

/// A prescribed engine driving speed `θ̇p(t) = λ1 s(t)` with `s` a Fourier series
/// (Eqs. 3.12, 3.24), and the exactly consistent angle and acceleration
/// `θp(t) = θp(0) + λ1 ∫₀ᵗ s`, `θ̈p = λ1 ṡ` (Eqs. 3.13–3.14 with the scaling of
/// Eq. 3.25 applied once).
#[derive(Debug, Clone, PartialEq)]
pub struct DrivingSpeed {
    speed: FourierSeries,
    initial_angle: f64,
    scale: f64,
}

impl DrivingSpeed {
    /// `speed` the unscaled speed profile, `initial_angle` θp(0) (finite), `scale` λ1 (finite).
    pub fn new(speed: FourierSeries, initial_angle: f64, scale: f64) -> Result<Self> {
        todo!()
    }
    /// The unscaled speed profile `s(t)`.
    pub fn profile(&self) -> &FourierSeries {
        &self.speed
    }
    /// θp(0).
    pub fn initial_angle(&self) -> f64 {
        self.initial_angle
    }
    /// The amplitude scale λ1.
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// θp(t).
    pub fn angle(&self, t: f64) -> f64 {
        todo!()
    }
    /// θ̇p(t).
    pub fn speed(&self, t: f64) -> f64 {
        todo!()
    }
    /// θ̈p(t).
    pub fn acceleration(&self, t: f64) -> f64 {
        todo!()
    }
    /// All three at `t`.
    pub fn motion(&self, t: f64) -> PinionMotion {
        todo!()
    }
    /// A lower bound of `θ̇p` over all time: `λ1 (a0 − Σ|a_j|)` for `λ1 > 0`.
    pub fn min_speed(&self) -> f64 {
        todo!()
    }
    /// The first time `t* > t` with `θp(t*) = angle`, for a speed that stays positive
    /// (`min_speed() > 0`); `None` otherwise or if `angle <= θp(t)`.
    pub fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64> {
        todo!()
    }
    /// One step of Eq. 3.25 as printed, for reproduction: `λ1 [θ_prev + ∫_{t_prev}^{t} s]`.
    /// It multiplies the previous angle by λ1 again at every step, so it depends on the
    /// step; [`DrivingSpeed::angle`] is the consistent form.
    pub fn literal_angle_step(&self, prev_angle: f64, t_prev: f64, t: f64) -> f64 {
        todo!()
    }
}
