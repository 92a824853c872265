use nalgebra::SMatrix;

use crate::excitation::{DrivingSpeed, Signal, WhiteNoise};
use crate::mesh::{LumpedPair, Mesh, MeshStiffness};

use super::{LeverArm, LoadInput, NoiseKind, SpeedDrivenPair, State, StochasticSystem, System};

/// Chapter 3's pair under a stochastic driving speed (Eq. 3.17), in the consistent
/// formulation: `θ̇p = λ1 s(t) + √r1 ξ1`, load `T(t) + √r2 ξ2` (the load noise `ξ2` a
/// [`super::LoadNoise`], [`LoadInput::with_noise`]; without it channel `W2` is zero).
///
/// Eq. 3.11 needs `θ̈p`, the derivative of white noise, which does not exist. Writing it
/// for `y = I_g θ̇g − I_p θ̇p` removes it: with `δ = R_p θp − R_g θg`,
///
/// - `dθp = s dt + √r1 dW1`,
/// - `dθg = (y + I_p s)/I_g dt + (I_p/I_g) √r1 dW1`,
/// - `dy = [T + (K(θp) g(δ) + c δ̇_s) L] dt + c L (R_p − R_g I_p/I_g) √r1 dW1 + √r2 dW2`,
///
/// where `s = λ1 s(t)` is the deterministic speed and
/// `δ̇_s = R_p s − R_g (y + I_p s)/I_g` the part of `δ̇` without the white noise
/// (`δ̇ = δ̇_s + (R_p − R_g I_p/I_g) √r1 ξ1`). All noise is additive, so the additive-noise
/// schemes apply. State `(θp, θg, y)`, channels `(W1, W2)`. The stiffness follows the
/// actual (noisy) pinion angle, so its switches are not known times.
///
/// Observables: δ, `δ̇_s`, the mesh force `K g(δ) + c δ̇_s` (N) and
/// `θ̇g,s = (y + I_p s)/I_g`.
#[derive(Debug, Clone, PartialEq)]
pub struct StochasticSpeedPair<K, F> {
    base: SpeedDrivenPair<K, F, DrivingSpeed>,
    speed_noise: WhiteNoise,
}

/// Time-only coefficients of [`StochasticSpeedPair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StochasticSpeedCoeffs {
    /// Deterministic pinion speed `λ1 s(t)`.
    pub speed: f64,
    /// `T(t)`.
    pub load: f64,
}

impl<K: MeshStiffness, F: Signal> StochasticSpeedPair<K, F> {
    /// From a speed-driven pair and the speed noise `ξ1`.
    pub fn new(base: SpeedDrivenPair<K, F, DrivingSpeed>, speed_noise: WhiteNoise) -> Self {
        Self { base, speed_noise }
    }
    /// The underlying speed-driven pair.
    pub fn base(&self) -> &SpeedDrivenPair<K, F, DrivingSpeed> {
        &self.base
    }
    /// The speed noise `ξ1`.
    pub fn speed_noise(&self) -> WhiteNoise {
        self.speed_noise
    }
    /// The state with no relative motion at `t = 0`.
    pub fn rest_state(&self) -> State<3> {
        let i = self.base.geometry().inputs();
        let m = self.base.speed().motion(0.0);
        let ratio = i.base_radius_pinion / i.base_radius_gear;
        let y = i.inertia_gear * ratio * m.speed - i.inertia_pinion * m.speed;
        State::<3>::new(m.angle, ratio * m.angle, y)
    }
    #[inline]
    fn parts(&self) -> (&LumpedPair, &Mesh<K>, LeverArm) {
        (self.base.geometry(), self.base.mesh(), self.base.lever())
    }
    /// `(δ, δ̇_s, θ̇g,s)` at state `x` and deterministic pinion speed `speed`.
    #[inline]
    pub fn relative(&self, speed: f64, x: &State<3>) -> (f64, f64, f64) {
        let i = self.base.geometry().inputs();
        let gear_speed = (x[2] + i.inertia_pinion * speed) / i.inertia_gear;
        (
            i.base_radius_pinion * x[0] - i.base_radius_gear * x[1],
            i.base_radius_pinion * speed - i.base_radius_gear * gear_speed,
            gear_speed,
        )
    }
}

impl<K: MeshStiffness, F: Signal> System<3> for StochasticSpeedPair<K, F> {
    type Coeffs = StochasticSpeedCoeffs;
    const OBSERVABLES: &'static [&'static str] =
        &["delta", "delta_dot", "contact_force", "theta_g_dot"];

    #[inline]
    fn coeffs(&self, t: f64) -> StochasticSpeedCoeffs {
        StochasticSpeedCoeffs {
            speed: self.base.speed().speed(t),
            load: self.base.load().value(t),
        }
    }

    #[inline]
    fn drift(&self, _t: f64, c: &StochasticSpeedCoeffs, x: &State<3>, out: &mut State<3>) {
        let (_, mesh, lever) = self.parts();
        let (delta, delta_dot, gear_speed) = self.relative(c.speed, x);
        let force = mesh.force(mesh.stiffness.stiffness(x[0]), delta, delta_dot);
        out[0] = c.speed;
        out[1] = gear_speed;
        out[2] = c.load + force * lever.value();
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.base.load().next_discontinuity(t)
    }

    fn observe(&self, t: f64, x: &State<3>, out: &mut [f64]) {
        let (_, mesh, _) = self.parts();
        let (delta, delta_dot, gear_speed) = self.relative(self.base.speed().speed(t), x);
        out[0] = delta;
        out[1] = delta_dot;
        out[2] = mesh.force(mesh.stiffness.stiffness(x[0]), delta, delta_dot);
        out[3] = gear_speed;
    }
}

impl<K: MeshStiffness, F: Signal> StochasticSystem<3, 2> for StochasticSpeedPair<K, F> {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::additive_if(self.speed_noise.intensity() > 0.0)
    }

    #[inline]
    fn diffusion(
        &self,
        _t: f64,
        _c: &StochasticSpeedCoeffs,
        _x: &State<3>,
        out: &mut SMatrix<f64, 3, 2>,
    ) {
        let (pair, mesh, lever) = self.parts();
        let i = pair.inputs();
        let s1 = self.speed_noise.diffusion();
        out[(0, 0)] = s1;
        out[(1, 0)] = i.inertia_pinion / i.inertia_gear * s1;
        out[(2, 0)] = mesh.damping.coefficient()
            * lever.value()
            * (i.base_radius_pinion - i.base_radius_gear * i.inertia_pinion / i.inertia_gear)
            * s1;
        out[(0, 1)] = 0.0;
        out[(1, 1)] = 0.0;
        out[(2, 1)] = 0.0;
    }
}

/// The load enters `ẏ` with unit gain, in channel `W2`.
impl<K: MeshStiffness, F: Signal> LoadInput<3> for StochasticSpeedPair<K, F> {
    fn load_gain(&self) -> f64 {
        1.0
    }
}
