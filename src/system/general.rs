use nalgebra::SMatrix;

use crate::excitation::{Signal, WhiteNoise};
use crate::mesh::{Backlash, Friction, MeshStiffness, ViscousDamping};

use super::pinion::{earliest, next_after};
use super::{KinematicPinion, NoiseKind, State, StochasticSystem, System};

/// The state-dependent coefficients of Chapter 4's general model (Eq. 4.6).
///
/// `G1` multiplies the velocity; the restoring term `G2(x, ẋ, t) x` is returned whole, so
/// that a dead zone `k g(x)` can stand for it. Time-only parts are computed once per
/// instant by [`Coefficients::at`] and shared by every path of a batch.
pub trait Coefficients: core::fmt::Debug {
    /// The time-only part of the coefficients.
    type TimeCoeffs: Copy + core::fmt::Debug;
    /// The time-only part at `t`.
    fn at(&self, t: f64) -> Self::TimeCoeffs;
    /// `G1(x, ẋ, t)`.
    fn damping(&self, c: &Self::TimeCoeffs, x: f64, v: f64) -> f64;
    /// The restoring term `G2(x, ẋ, t) x`.
    fn restoring(&self, c: &Self::TimeCoeffs, x: f64, v: f64) -> f64;
    /// The first time strictly after `t` at which a coefficient jumps.
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let _ = t;
        None
    }
    /// For statistical linearisation: `(E[G2 x], E[∂(G2 x)/∂x])` over `x ~ N(mean_x, std_x²)`
    /// at velocity `v`, or `None` (the default) if not available in closed form.
    fn gaussian_restoring(
        &self,
        c: &Self::TimeCoeffs,
        mean_x: f64,
        std_x: f64,
        v: f64,
    ) -> Option<(f64, f64)> {
        let _ = (c, mean_x, std_x, v);
        None
    }
}

/// Chapter 4's general gear model (Eq. 4.6):
///
/// `ẍ + G1(x, ẋ, t) ẋ + G2(x, ẋ, t) x = f(t) + ξ(t)`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`.
///
/// State `(x, ẋ)`; one noise channel on the velocity equation. Observables: x, ẋ and the
/// mesh term `G1 ẋ + G2 x`.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralPair<C, F> {
    coefficients: C,
    load: F,
    noise: WhiteNoise,
}

impl<C: Coefficients, F: Signal> GeneralPair<C, F> {
    /// A deterministic-load model.
    pub fn new(coefficients: C, load: F) -> Self {
        Self {
            coefficients,
            load,
            noise: WhiteNoise::none(),
        }
    }
    /// Add white noise to the load.
    pub fn with_noise(self, noise: WhiteNoise) -> Self {
        Self { noise, ..self }
    }
    /// The coefficients.
    pub fn coefficients(&self) -> &C {
        &self.coefficients
    }
    /// The deterministic load.
    pub fn load(&self) -> &F {
        &self.load
    }
    /// The load noise.
    pub fn noise(&self) -> WhiteNoise {
        self.noise
    }
}

/// Time-only coefficients of [`GeneralPair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralCoeffs<T> {
    /// The coefficients' time-only part.
    pub coefficients: T,
    /// `f(t)`.
    pub load: f64,
}

impl<C: Coefficients, F: Signal> System<2> for GeneralPair<C, F> {
    type Coeffs = GeneralCoeffs<C::TimeCoeffs>;
    const OBSERVABLES: &'static [&'static str] = &["x", "x_dot", "mesh_term"];

    #[inline]
    fn coeffs(&self, t: f64) -> Self::Coeffs {
        GeneralCoeffs {
            coefficients: self.coefficients.at(t),
            load: self.load.value(t),
        }
    }

    #[inline]
    fn drift(&self, _t: f64, c: &Self::Coeffs, x: &State<2>, out: &mut State<2>) {
        let k = &self.coefficients;
        let cc = &c.coefficients;
        out[0] = x[1];
        out[1] = c.load - k.damping(cc, x[0], x[1]) * x[1] - k.restoring(cc, x[0], x[1]);
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        earliest(
            self.coefficients.next_discontinuity(t),
            self.load.next_discontinuity(t),
        )
    }

    fn observe(&self, t: f64, x: &State<2>, out: &mut [f64]) {
        let k = &self.coefficients;
        let cc = k.at(t);
        out[0] = x[0];
        out[1] = x[1];
        out[2] = k.damping(&cc, x[0], x[1]) * x[1] + k.restoring(&cc, x[0], x[1]);
    }
}

impl<C: Coefficients, F: Signal> StochasticSystem<2, 1> for GeneralPair<C, F> {
    fn noise_kind(&self) -> NoiseKind {
        if self.noise.intensity() > 0.0 {
            NoiseKind::Additive
        } else {
            NoiseKind::None
        }
    }

    #[inline]
    fn diffusion(&self, _t: f64, _c: &Self::Coeffs, _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
        out[0] = 0.0;
        out[1] = self.noise.diffusion();
    }
}

/// The friction coefficients of Chapter 4's case study (Eqs. 4.45–4.46):
/// `G1 ẋ = c L ẋ`, `G2 x = k L g(x)`, `L(θ1) = χ1 + μ (χ2 θ1 + χ3)`.
///
/// `L` has the form of Chapter 2's friction factor `Q`, so it is a [`Friction`] with
/// factors `(q1, q2, q3) = (χ3, χ2, χ1)` (roll angle wrapped to the mesh cycle by default).
/// `θ1` follows a [`KinematicPinion`], and the stiffness `k` is indexed by it.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionCoefficients<K> {
    damping: ViscousDamping,
    stiffness: K,
    backlash: Backlash,
    friction: Friction,
    pinion: KinematicPinion,
}

/// Time-only part of [`FrictionCoefficients`]: `L(t)` and `k(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionTimeCoeffs {
    /// `L(θ1(t))`.
    pub lever: f64,
    /// `k(θ1(t))`.
    pub stiffness: f64,
}

impl<K: MeshStiffness> FrictionCoefficients<K> {
    /// From validated parts.
    pub fn new(
        damping: ViscousDamping,
        stiffness: K,
        backlash: Backlash,
        friction: Friction,
        pinion: KinematicPinion,
    ) -> Self {
        Self {
            damping,
            stiffness,
            backlash,
            friction,
            pinion,
        }
    }
    /// `L` at time `t` along the kinematic pinion angle.
    pub fn lever(&self, t: f64) -> f64 {
        self.friction.q_factor(self.pinion.angle(t))
    }
    /// The damping `c`.
    pub fn damping(&self) -> ViscousDamping {
        self.damping
    }
    /// The stiffness `k`.
    pub fn stiffness(&self) -> &K {
        &self.stiffness
    }
    /// The backlash.
    pub fn backlash(&self) -> Backlash {
        self.backlash
    }
    /// The friction factor `L`.
    pub fn friction(&self) -> Friction {
        self.friction
    }
    /// The pinion law.
    pub fn pinion(&self) -> KinematicPinion {
        self.pinion
    }
}

impl<K: MeshStiffness> Coefficients for FrictionCoefficients<K> {
    type TimeCoeffs = FrictionTimeCoeffs;

    #[inline]
    fn at(&self, t: f64) -> FrictionTimeCoeffs {
        let theta = self.pinion.angle(t);
        FrictionTimeCoeffs {
            lever: self.friction.q_factor(theta),
            stiffness: self.stiffness.stiffness(theta),
        }
    }

    #[inline]
    fn damping(&self, c: &FrictionTimeCoeffs, _x: f64, _v: f64) -> f64 {
        self.damping.coefficient() * c.lever
    }

    #[inline]
    fn restoring(&self, c: &FrictionTimeCoeffs, x: f64, _v: f64) -> f64 {
        c.stiffness * c.lever * self.backlash.g(x)
    }

    /// `(k L E[g(x)], k L E[g'(x)])` by [`crate::pi::dead_zone_moments`].
    fn gaussian_restoring(
        &self,
        c: &FrictionTimeCoeffs,
        mean_x: f64,
        std_x: f64,
        _v: f64,
    ) -> Option<(f64, f64)> {
        let kl = c.stiffness * c.lever;
        let (g, d) = crate::pi::dead_zone_moments(self.backlash.half_gap(), mean_x, std_x);
        Some((kl * g, kl * d))
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let theta = self.pinion.angle(t);
        let friction = self
            .friction
            .next_jump(theta)
            .map(|a| next_after(t, self.pinion.time_at(a)));
        earliest(self.pinion.next_switch_time(&self.stiffness, t), friction)
    }
}

impl<C: Coefficients, F: Signal> super::LoadInput for GeneralPair<C, F> {
    fn load_gain(&self) -> f64 {
        1.0
    }
}

impl<C: Coefficients, F: Signal> super::MeshForces for GeneralPair<C, F> {
    #[inline]
    fn mesh_forces(&self, _t: f64, c: &Self::Coeffs, x: &State<2>) -> (f64, f64) {
        let k = &self.coefficients;
        let cc = &c.coefficients;
        (
            k.damping(cc, x[0], x[1]) * x[1],
            k.restoring(cc, x[0], x[1]),
        )
    }
}
