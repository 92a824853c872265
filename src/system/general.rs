use crate::excitation::Signal;
use crate::mesh::{Backlash, Friction, Mesh, MeshStiffness, ViscousDamping};

use super::{earliest, Deterministic, KinematicPinion, State, System};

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
}

/// Chapter 4's general gear model (Eq. 4.6):
///
/// `ẍ + G1(x, ẋ, t) ẋ + G2(x, ẋ, t) x = f(t) + ξ(t)`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`.
///
/// State `(x, ẋ)`; the white noise `ξ` is a [`super::LoadNoise`] on the load
/// ([`super::LoadInput::with_noise`]). Observables: x, ẋ and the
/// mesh term `G1 ẋ + G2 x`.
///
/// # Example
///
/// A user's own coefficients: a Duffing oscillator `G1 = 0.2`, `G2 x = x + x³`, driven by
/// `f(t) = 0.3` and white noise of intensity 0.05.
///
/// ```
/// use geardyn::excitation::{Constant, WhiteNoise};
/// use geardyn::system::{Coefficients, GeneralPair, LoadInput, State, System};
///
/// #[derive(Debug)]
/// struct Duffing;
/// impl Coefficients for Duffing {
///     type TimeCoeffs = ();
///     fn at(&self, _t: f64) {}
///     fn damping(&self, _c: &(), _x: f64, _v: f64) -> f64 { 0.2 }
///     fn restoring(&self, _c: &(), x: f64, _v: f64) -> f64 { x + x * x * x }
/// }
///
/// let pair = GeneralPair::new(Duffing, Constant::new(0.3)?);
/// let mut a = State::<2>::zeros();
/// pair.drift_into(0.0, &State::<2>::new(1.0, 0.5), &mut a);
/// assert_eq!(a, State::<2>::new(0.5, 0.3 - 0.2 * 0.5 - 2.0));
/// let mut obs = [0.0; 3];
/// pair.observe(0.0, &State::<2>::new(1.0, 0.5), &mut obs);
/// assert_eq!(obs, [1.0, 0.5, 0.2 * 0.5 + 2.0]); // x, ẋ, the mesh term
/// let noisy = pair.with_noise(WhiteNoise::from_intensity(0.05)?);
/// assert_eq!(noisy.noise().intensity(), 0.05);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralPair<C, F> {
    coefficients: C,
    load: F,
}

impl<C: Coefficients, F: Signal> GeneralPair<C, F> {
    /// A deterministic-load model.
    pub fn new(coefficients: C, load: F) -> Self {
        Self { coefficients, load }
    }
    /// The coefficients.
    pub fn coefficients(&self) -> &C {
        &self.coefficients
    }
    /// The deterministic load.
    pub fn load(&self) -> &F {
        &self.load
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

impl<C: Coefficients, F: Signal> Deterministic for GeneralPair<C, F> {}

/// The friction coefficients of Chapter 4's case study (Eqs. 4.45–4.46):
/// `G1 ẋ = c L ẋ`, `G2 x = k L g(x)`, `L(θ1) = χ1 + μ (χ2 θ1 + χ3)`.
///
/// `L` has the form of Chapter 2's friction factor `Q`, so it is a [`Friction`] with
/// factors `(q1, q2, q3) = (χ3, χ2, χ1)` (roll angle wrapped to the mesh cycle by default).
/// `θ1` follows a [`KinematicPinion`], and the stiffness `k` is indexed by it.
///
/// §4.4.1 calls `θ1`, and so `L`, stochastic: with the gear turning kinematically,
/// `x = R_b1 θ1 − R_b2 θ2` gives `θ1 = ω1 t + x / R_b1`
/// ([`FrictionCoefficients::with_pinion_angle`], [`PinionAngle::WithDisplacement`]).
/// Then `L` depends on the state; the stiffness stays indexed by the kinematic angle, so its
/// switches remain known times, and the jumps of a wrapped `L` move with `x` by
/// `x / (R_b1 ω1)` (steps land on their kinematic times only).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionCoefficients<K> {
    mesh: Mesh<K>,
    friction: Friction,
    pinion: KinematicPinion,
    angle: PinionAngle,
}

/// The pinion angle `θ1` that `L(θ1)` of [`FrictionCoefficients`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PinionAngle {
    /// The kinematic angle `θ1 = θ1(0) + ω1 t` (default): `L` is a function of time.
    #[default]
    Kinematic,
    /// `θ1 = θ1(0) + ω1 t + x / R_b1`, the gear turning kinematically: `L` follows the
    /// displacement and is stochastic with it (§4.4.1).
    WithDisplacement {
        /// The pinion's base radius `R_b1` (m).
        base_radius: f64,
    },
}

/// Time-only part of [`FrictionCoefficients`]: `L(t)`, `k(t)` and the kinematic angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionTimeCoeffs {
    /// `L(θ1(t))` at the kinematic angle.
    pub lever: f64,
    /// `k(θ1(t))`.
    pub stiffness: f64,
    /// The kinematic angle `θ1(t)` (rad).
    pub angle: f64,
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
            mesh: Mesh::new(stiffness, damping, backlash),
            friction,
            pinion,
            angle: PinionAngle::Kinematic,
        }
    }
    /// Choose the angle `L` reads (default [`PinionAngle::Kinematic`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`base_radius`).
    pub fn with_pinion_angle(self, angle: PinionAngle) -> crate::Result<Self> {
        if let PinionAngle::WithDisplacement { base_radius } = angle {
            crate::check::positive("base_radius", base_radius)?;
        }
        Ok(Self { angle, ..self })
    }
    /// The angle `L` reads.
    pub fn pinion_angle(&self) -> PinionAngle {
        self.angle
    }
    /// `L` at time `t` and displacement `x`.
    #[inline]
    pub(super) fn lever_at(&self, c: &FrictionTimeCoeffs, x: f64) -> f64 {
        match self.angle {
            PinionAngle::Kinematic => c.lever,
            PinionAngle::WithDisplacement { base_radius } => {
                self.friction.q_factor(c.angle + x / base_radius)
            }
        }
    }
    /// `L` at time `t` along the kinematic pinion angle.
    pub fn lever(&self, t: f64) -> f64 {
        self.friction.q_factor(self.pinion.angle(t))
    }
    /// The mesh: stiffness `k(θ1)`, damping `c` and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K> {
        &self.mesh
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
            stiffness: self.mesh.stiffness.stiffness(theta),
            angle: theta,
        }
    }

    #[inline]
    fn damping(&self, c: &FrictionTimeCoeffs, x: f64, _v: f64) -> f64 {
        self.mesh.damping.coefficient() * self.lever_at(c, x)
    }

    #[inline]
    fn restoring(&self, c: &FrictionTimeCoeffs, x: f64, _v: f64) -> f64 {
        c.stiffness * self.lever_at(c, x) * self.mesh.backlash.g(x)
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.pinion
            .next_mesh_event(&self.mesh.stiffness, &self.friction, t)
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
