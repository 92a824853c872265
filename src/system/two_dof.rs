use crate::excitation::Signal;
use crate::mesh::{Backlash, ContactDamping, DiscPair, Friction, Mesh, MeshStiffness};

use super::{earliest, Deterministic, LoadInput, State, System, GEAR_OBSERVABLES};

/// Chapter 2's friction model in its two-degree-of-freedom form (Eqs. 2.1–2.2):
///
/// `J1 θ̈1 = T1 − (F + G) R_b1 − F_f X1`,
/// `J2 θ̈2 = T2 + (F + G) R_b2 + F_f (l − X1)`,
///
/// with `F = K(θ1) g(δ)`, `G = α g(δ) δ̇`, `F_f = s μ (F + G)`,
/// `X1 = (α0 + θw + θ_b1) R_b1` (Eq. 2.7, `θw` the roll angle within the mesh cycle) and
/// `δ = R_b1 θ1 − R_b2 θ2`. Unlike [`super::FrictionPair`] the pinion angle is a state,
/// so it responds to the load; the stiffness switches then depend on the state and are
/// not known times (locate them as events if needed).
///
/// State `(θ1, θ̇1, θ2, θ̇2)`. White noise of intensity `r` (N² m² s) on the gear torque
/// `T2` is a [`super::LoadNoise`] ([`LoadInput::with_noise`]; the load enters `θ̈2` with
/// gain `1/J2`). Observables: δ, δ̇, contact force `F + G` (N).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoDofFrictionPair<K, T1, T2> {
    geometry: DiscPair,
    mesh: Mesh<K, ContactDamping>,
    friction: Friction,
    torque_pinion: T1,
    torque_gear: T2,
}

/// Time-only coefficients of [`TwoDofFrictionPair`]: the two torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoDofCoeffs {
    /// `T1(t)` (N m).
    pub torque_pinion: f64,
    /// `T2(t)` (N m).
    pub torque_gear: f64,
}

impl<K: MeshStiffness, T1: Signal, T2: Signal> TwoDofFrictionPair<K, T1, T2> {
    /// A pair from validated parts; `stiffness` is indexed by the pinion angle.
    pub fn new(
        geometry: DiscPair,
        stiffness: K,
        damping: ContactDamping,
        friction: Friction,
        backlash: Backlash,
        torque_pinion: T1,
        torque_gear: T2,
    ) -> Self {
        Self {
            geometry,
            mesh: Mesh::new(stiffness, damping, backlash),
            friction,
            torque_pinion,
            torque_gear,
        }
    }
    /// The geometry.
    pub fn geometry(&self) -> &DiscPair {
        &self.geometry
    }
    /// The mesh: stiffness `K(θ1)`, contact damping `α` and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K, ContactDamping> {
        &self.mesh
    }
    /// `(δ, δ̇)` from the state.
    #[inline]
    pub fn relative(&self, x: &State<4>) -> (f64, f64) {
        let rb1 = self.geometry.base_radius_pinion();
        let rb2 = self.geometry.base_radius_gear();
        (rb1 * x[0] - rb2 * x[2], rb1 * x[1] - rb2 * x[3])
    }
    /// The mesh force `F + G` and the friction force `F_f` at state `x`.
    #[inline]
    fn forces(&self, x: &State<4>) -> (f64, f64, f64) {
        let (delta, delta_dot) = self.relative(x);
        let normal = self
            .mesh
            .force(self.mesh.stiffness.stiffness(x[0]), delta, delta_dot);
        let (roll, sign) = self.friction.sliding(x[0]);
        let inputs = self.geometry.inputs();
        let arm = (inputs.pressure_angle + roll + self.geometry.half_tooth_angle())
            * self.geometry.base_radius_pinion();
        (normal, sign * self.friction.coefficient() * normal, arm)
    }
}

impl<K: MeshStiffness, T1: Signal, T2: Signal> System<4> for TwoDofFrictionPair<K, T1, T2> {
    type Coeffs = TwoDofCoeffs;
    const OBSERVABLES: &'static [&'static str] = GEAR_OBSERVABLES;

    #[inline]
    fn coeffs(&self, t: f64) -> TwoDofCoeffs {
        TwoDofCoeffs {
            torque_pinion: self.torque_pinion.value(t),
            torque_gear: self.torque_gear.value(t),
        }
    }

    #[inline]
    fn drift(&self, _t: f64, c: &TwoDofCoeffs, x: &State<4>, out: &mut State<4>) {
        let (normal, ff, x1) = self.forces(x);
        let g = &self.geometry;
        out[0] = x[1];
        out[1] = (c.torque_pinion - normal * g.base_radius_pinion() - ff * x1) / g.inertia_pinion();
        out[2] = x[3];
        out[3] = (c.torque_gear + normal * g.base_radius_gear() + ff * (g.line_of_action() - x1))
            / g.inertia_gear();
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        earliest(
            self.torque_pinion.next_discontinuity(t),
            self.torque_gear.next_discontinuity(t),
        )
    }

    fn observe(&self, _t: f64, x: &State<4>, out: &mut [f64]) {
        let (delta, delta_dot) = self.relative(x);
        out[0] = delta;
        out[1] = delta_dot;
        out[2] = self.forces(x).0;
    }
}

impl<K: MeshStiffness, T1: Signal, T2: Signal> Deterministic for TwoDofFrictionPair<K, T1, T2> {}

impl<K: MeshStiffness, T1: Signal, T2: Signal> LoadInput<4> for TwoDofFrictionPair<K, T1, T2> {
    fn load_gain(&self) -> f64 {
        1.0 / self.geometry.inertia_gear()
    }
    /// `load / J2`, as the drift divides.
    #[inline]
    fn load_entry(&self, load: f64) -> f64 {
        load / self.geometry.inertia_gear()
    }
}
