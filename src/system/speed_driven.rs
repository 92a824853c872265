use crate::check;
use crate::error::Result;
use crate::excitation::{DrivingSpeed, PinionDrive, PinionMotion, Signal};
use crate::mesh::{Backlash, LumpedPair, Mesh, MeshStiffness, ViscousDamping};

use super::discontinuity::next_after;
use super::{earliest, Deterministic, State, System};

/// Which form of Chapter 3's lever arm `L` a [`SpeedDrivenPair`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeverForm {
    /// `L = R_p + R_g + μ l`, derived from Eqs. 3.1–3.2 (default).
    Derived,
    /// `L = R_g − R_p + μ (R_g + R_p) sin α0`, as Eq. 3.7 prints it.
    Literal,
}

/// The equivalent lever arm `L` of Eq. 3.4 for a friction coefficient μ.
///
/// ```
/// use geardyn::mesh::{LumpedPair, LumpedPairInputs};
/// use geardyn::system::LeverArm;
/// let pair = LumpedPair::new(LumpedPairInputs {
///     inertia_pinion: 2.6e-4,
///     inertia_gear: 0.0045,
///     base_radius_pinion: 0.034,
///     base_radius_gear: 0.052,
///     pressure_angle: 20.0_f64.to_radians(),
///     teeth_pinion: 24,
///     backlash: 5.0e-5,
/// })?;
/// let l = LeverArm::derived(&pair, 0.04)?;
/// assert!((l.value() - (0.086 + 0.04 * 0.086 * 20f64.to_radians().sin())).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeverArm {
    value: f64,
    mu: f64,
    form: LeverForm,
}

impl LeverArm {
    /// The derived form, `μ >= 0`.
    pub fn derived(pair: &LumpedPair, mu: f64) -> Result<Self> {
        Self::new(pair, mu, LeverForm::Derived)
    }
    /// The literal Eq. 3.7 form, `μ >= 0`.
    pub fn literal(pair: &LumpedPair, mu: f64) -> Result<Self> {
        Self::new(pair, mu, LeverForm::Literal)
    }
    /// Either form, `μ >= 0`.
    pub fn new(pair: &LumpedPair, mu: f64, form: LeverForm) -> Result<Self> {
        check::non_negative("mu", mu)?;
        let value = match form {
            LeverForm::Derived => pair.lever_arm(mu),
            LeverForm::Literal => pair.lever_arm_literal(mu),
        };
        Ok(Self { value, mu, form })
    }
    /// `L` (m).
    pub fn value(&self) -> f64 {
        self.value
    }
    /// μ.
    pub fn mu(&self) -> f64 {
        self.mu
    }
    /// The form.
    pub fn form(&self) -> LeverForm {
        self.form
    }
}

/// Chapter 3's speed-driven gear pair (Eq. 3.11): the pinion follows a prescribed
/// motion `θp(t)` ([`DrivingSpeed`]) and the gear responds,
///
/// `I_g θ̈g = I_p θ̈p + T(t) + ξ2(t) + [K(θp) g(δ) + c δ̇] L`, `δ = R_p θp − R_g θg`,
///
/// with `T` the equivalent load (Eq. 3.18 / 3.23), optional white noise `ξ2` of
/// intensity `r2` on it ([`super::LoadNoise`]), and the lever arm `L` of [`LeverArm`]. State `(θg, θ̇g)`.
/// Observables: δ, δ̇, the mesh force `K g(δ) + c δ̇` (N) and `θ̇g`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedDrivenPair<K, F, D = DrivingSpeed> {
    geometry: LumpedPair,
    mesh: Mesh<K>,
    lever: LeverArm,
    load: F,
    speed: D,
}

/// Time-only coefficients of [`SpeedDrivenPair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedDrivenCoeffs {
    /// Pinion motion at `t`.
    pub pinion: PinionMotion,
    /// `K(θp(t))`.
    pub stiffness: f64,
    /// `T(t)`.
    pub load: f64,
}

impl<K: MeshStiffness, F: Signal, D: PinionDrive> SpeedDrivenPair<K, F, D> {
    /// A pair from validated parts; `stiffness` is indexed by the pinion angle.
    pub fn new(
        geometry: LumpedPair,
        stiffness: K,
        damping: ViscousDamping,
        backlash: Backlash,
        lever: LeverArm,
        load: F,
        speed: D,
    ) -> Self {
        Self {
            geometry,
            mesh: Mesh::new(stiffness, damping, backlash),
            lever,
            load,
            speed,
        }
    }
    /// Replace the pinion drive (e.g. by a [`crate::excitation::LiteralStochasticSpeed`]).
    pub fn with_drive<E: PinionDrive>(self, speed: E) -> SpeedDrivenPair<K, F, E> {
        SpeedDrivenPair {
            geometry: self.geometry,
            mesh: self.mesh,
            lever: self.lever,
            load: self.load,
            speed,
        }
    }
    /// The mesh: stiffness `K(θp)`, damping `c` and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K> {
        &self.mesh
    }
    /// The deterministic load.
    pub fn load(&self) -> &F {
        &self.load
    }
    /// The geometry.
    pub fn geometry(&self) -> &LumpedPair {
        &self.geometry
    }
    /// The pinion drive.
    pub fn speed(&self) -> &D {
        &self.speed
    }
    /// The lever arm.
    pub fn lever(&self) -> LeverArm {
        self.lever
    }
    /// The state with no relative motion at `t = 0`: `θg = R_p θp(0)/R_g`,
    /// `θ̇g = R_p θ̇p(0)/R_g` (so `δ(0) = δ̇(0) = 0`).
    pub fn rest_state(&self) -> State<2> {
        let i = self.geometry.inputs();
        let ratio = i.base_radius_pinion / i.base_radius_gear;
        let m = self.speed.motion(0.0);
        State::<2>::new(ratio * m.angle, ratio * m.speed)
    }
    /// `(δ, δ̇)` at `(t, x)`.
    pub fn relative(&self, pinion: &PinionMotion, x: &State<2>) -> (f64, f64) {
        let i = self.geometry.inputs();
        (
            i.base_radius_pinion * pinion.angle - i.base_radius_gear * x[0],
            i.base_radius_pinion * pinion.speed - i.base_radius_gear * x[1],
        )
    }
}

impl<K: MeshStiffness, F: Signal, D: PinionDrive> System<2> for SpeedDrivenPair<K, F, D> {
    type Coeffs = SpeedDrivenCoeffs;
    const OBSERVABLES: &'static [&'static str] =
        &["delta", "delta_dot", "contact_force", "theta_g_dot"];

    #[inline]
    fn coeffs(&self, t: f64) -> SpeedDrivenCoeffs {
        let pinion = self.speed.motion(t);
        SpeedDrivenCoeffs {
            pinion,
            stiffness: self.mesh.stiffness.stiffness(pinion.angle),
            load: self.load.value(t),
        }
    }

    #[inline]
    fn drift(&self, _t: f64, c: &SpeedDrivenCoeffs, x: &State<2>, out: &mut State<2>) {
        let i = self.geometry.inputs();
        let (delta, delta_dot) = self.relative(&c.pinion, x);
        let mesh = self.mesh.force(c.stiffness, delta, delta_dot);
        out[0] = x[1];
        out[1] = (i.inertia_pinion * c.pinion.acceleration + c.load + mesh * self.lever.value())
            / i.inertia_gear;
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let switch = self
            .mesh
            .stiffness
            .next_switch(self.speed.angle(t))
            .and_then(|s| self.speed.time_at_angle(t, s))
            .map(|ts| next_after(t, ts));
        earliest(
            earliest(switch, self.load.next_discontinuity(t)),
            self.speed.next_discontinuity(t),
        )
    }

    fn observe(&self, t: f64, x: &State<2>, out: &mut [f64]) {
        let c = self.coeffs(t);
        let (delta, delta_dot) = self.relative(&c.pinion, x);
        out[0] = delta;
        out[1] = delta_dot;
        out[2] = self.mesh.force(c.stiffness, delta, delta_dot);
        out[3] = x[1];
    }
}

impl<K: MeshStiffness, F: Signal, D: PinionDrive> Deterministic for SpeedDrivenPair<K, F, D> {}

impl<K: MeshStiffness, F: Signal, D: PinionDrive> super::LoadInput for SpeedDrivenPair<K, F, D> {
    fn load_gain(&self) -> f64 {
        1.0 / self.geometry.inputs().inertia_gear
    }
    /// `load / I_g`, as the drift divides.
    #[inline]
    fn load_entry(&self, load: f64) -> f64 {
        load / self.geometry.inputs().inertia_gear
    }
}

impl<K: MeshStiffness, F: Signal, D: PinionDrive> super::MeshForces for SpeedDrivenPair<K, F, D> {
    #[inline]
    fn mesh_forces(&self, _t: f64, c: &SpeedDrivenCoeffs, x: &State<2>) -> (f64, f64) {
        // θ̈g gains +(K g + c δ̇) L / I_g: the terms "subtracted" are their negatives.
        let (delta, delta_dot) = self.relative(&c.pinion, x);
        let scale = self.lever.value() / self.geometry.inputs().inertia_gear;
        (
            -scale * self.mesh.damping.force(delta_dot),
            -scale * c.stiffness * self.mesh.backlash.g(delta),
        )
    }
}
