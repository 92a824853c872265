use crate::excitation::Signal;
use crate::mesh::{Backlash, ContactDamping, Friction, Mesh, MeshStiffness};

use super::{earliest, Deterministic, KinematicPinion, State, System, GEAR_OBSERVABLES};

/// Chapter 2's gear pair with sliding friction (Eq. 2.15):
///
/// `δ̈ + Q(θ1) α g(δ) δ̇ + Q(θ1) K(θ1) g(δ) = Φ(t) + ξ(t)`,
///
/// with `Q(θ1) = q3 + μ (q1 + θ1 q2)` the friction factor (Eq. 2.16, roll angle wrapped
/// to the mesh cycle by default), `α g(δ) δ̇` the contact damping, `K(θ1)` the mesh
/// stiffness indexed by the pinion angle and `Φ` the equivalent load (Eq. 2.19) with
/// optional white noise `ξ` of intensity `r` ([`super::LoadNoise`]). The pinion angle follows a
/// [`KinematicPinion`] (`θ1 = θ1(0) + ω1 t`); the two-degree-of-freedom form of
/// Eqs. 2.1–2.2 is [`super::TwoDofFrictionPair`].
///
/// State `(δ, δ̇)`. Observables: δ, δ̇, the contact force `F + G = K g(δ) + α g(δ) δ̇` (N).
///
/// # Example
///
/// ```
/// use geardyn::excitation::{FourierSeries, Harmonic};
/// use geardyn::mesh::{Backlash, ContactDamping, Friction, FrictionFactors, SquareWave};
/// use geardyn::system::{FrictionPair, KinematicPinion, State, System};
///
/// let phi_n = core::f64::consts::TAU / 20.0; // mesh angle of a 20-tooth pinion
/// let pair = FrictionPair::new(
///     SquareWave::from_contact_ratio(1.6e8, 0.9e8, phi_n, 1.6)?,
///     ContactDamping::new(1.32e5)?,
///     Friction::new(0.04, FrictionFactors::new(8.3, 17.7, 19.1)?, phi_n)?,
///     Backlash::new(5.0e-5)?,
///     KinematicPinion::new(0.0, 125.8)?,
///     FourierSeries::cosine(2.0e4, &[Harmonic::new(5.0e3, 100.0, 0.0)?])?,
/// );
/// let mut dx = State::<2>::zeros();
/// pair.drift_into(0.0, &State::<2>::new(0.0, 0.0), &mut dx);
/// assert_eq!(dx[1], 2.0e4 + 5.0e3); // Φ(0) = Φ0 + Φ1; no contact inside the gap
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionPair<K, F> {
    mesh: Mesh<K, ContactDamping>,
    friction: Friction,
    pinion: KinematicPinion,
    load: F,
}

/// Time-only coefficients of [`FrictionPair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionPairCoeffs {
    /// Friction factor `Q(θ1(t))` (1/kg).
    pub q: f64,
    /// Mesh stiffness `K(θ1(t))` (N/m).
    pub stiffness: f64,
    /// Load `Φ(t)` (m/s²).
    pub load: f64,
}

impl<K: MeshStiffness, F: Signal> FrictionPair<K, F> {
    /// A deterministic pair from validated parts. `stiffness` is indexed by the pinion
    /// angle (its period is the mesh angle `2π/Z1`).
    pub fn new(
        stiffness: K,
        damping: ContactDamping,
        friction: Friction,
        backlash: Backlash,
        pinion: KinematicPinion,
        load: F,
    ) -> Self {
        Self {
            mesh: Mesh::new(stiffness, damping, backlash),
            friction,
            pinion,
            load,
        }
    }
    /// Replace the friction (e.g. another μ), keeping every other part.
    pub fn with_friction(self, friction: Friction) -> Self {
        Self { friction, ..self }
    }
    /// The mesh: stiffness `K(θ1)`, contact damping `α` and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K, ContactDamping> {
        &self.mesh
    }
    /// The friction.
    pub fn friction(&self) -> Friction {
        self.friction
    }
    /// The pinion law.
    pub fn pinion(&self) -> KinematicPinion {
        self.pinion
    }
    /// The deterministic load.
    pub fn load(&self) -> &F {
        &self.load
    }
}

impl<K: MeshStiffness, F: Signal> System<2> for FrictionPair<K, F> {
    type Coeffs = FrictionPairCoeffs;
    const OBSERVABLES: &'static [&'static str] = GEAR_OBSERVABLES;

    #[inline]
    fn coeffs(&self, t: f64) -> FrictionPairCoeffs {
        let theta = self.pinion.angle(t);
        FrictionPairCoeffs {
            q: self.friction.q_factor(theta),
            stiffness: self.mesh.stiffness.stiffness(theta),
            load: self.load.value(t),
        }
    }

    #[inline]
    fn drift(&self, _t: f64, c: &FrictionPairCoeffs, x: &State<2>, out: &mut State<2>) {
        let g = self.mesh.backlash.g(x[0]);
        out[0] = x[1];
        out[1] = c.load - c.q * (self.mesh.damping.force(g, x[1]) + c.stiffness * g);
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        earliest(
            self.pinion
                .next_mesh_event(&self.mesh.stiffness, &self.friction, t),
            self.load.next_discontinuity(t),
        )
    }

    fn observe(&self, t: f64, x: &State<2>, out: &mut [f64]) {
        let k = self.mesh.stiffness.stiffness(self.pinion.angle(t));
        out[0] = x[0];
        out[1] = x[1];
        out[2] = self.mesh.force(k, x[0], x[1]);
    }
}

impl<K: MeshStiffness, F: Signal> Deterministic for FrictionPair<K, F> {}

impl<K: MeshStiffness, F: Signal> super::LoadInput for FrictionPair<K, F> {
    fn load_gain(&self) -> f64 {
        1.0
    }
}

impl<K: MeshStiffness, F: Signal> super::MeshForces for FrictionPair<K, F> {
    #[inline]
    fn mesh_forces(&self, _t: f64, c: &FrictionPairCoeffs, x: &State<2>) -> (f64, f64) {
        let g = self.mesh.backlash.g(x[0]);
        (
            c.q * self.mesh.damping.force(g, x[1]),
            c.q * c.stiffness * g,
        )
    }
}
