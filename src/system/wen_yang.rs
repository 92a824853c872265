use crate::excitation::Signal;
use crate::mesh::{Backlash, Mesh, MeshStiffness, ViscousDamping};

use super::{earliest, Deterministic, State, System, GEAR_OBSERVABLES};

/// The Wen–Yang gear pair (Eq. 2.21 / Eq. 4.1), per unit equivalent mass:
///
/// `ẍ + c ẋ + k(t) g(x) = f(t) + ξ(t)`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`,
///
/// with `k` a mesh stiffness indexed by time, `g` the backlash dead zone and `f` a
/// deterministic load; the white noise `ξ` is a [`super::LoadNoise`] on it
/// ([`super::LoadInput::with_noise`]). State `(x, ẋ)`.
/// Observables: δ = x, δ̇ = ẋ and the mesh force per unit mass `k g(x) + c ẋ`.
///
/// # Example
///
/// ```
/// use geardyn::excitation::{FourierSeries, Harmonic};
/// use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
/// use geardyn::system::{State, System, WenYang};
///
/// let k = SquareWave::new(8.0e8, 4.5e8, 4.0e-4, 0.6)?;
/// let load = FourierSeries::cosine(3.0e4, &[Harmonic::new(2.0e3, 100.0, 0.0)?])?;
/// let pair = WenYang::new(k, ViscousDamping::new(2.0e3)?, Backlash::new(5.0e-5)?, load);
/// let mut dx = State::<2>::zeros();
/// pair.drift_into(0.0, &State::<2>::new(0.0, 0.0), &mut dx);
/// assert_eq!(dx[1], 3.2e4); // inside the gap only the load acts
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WenYang<K, F> {
    mesh: Mesh<K>,
    load: F,
}

/// Time-only coefficients of [`WenYang`]: stiffness and load at `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WenYangCoeffs {
    /// `k(t)`.
    pub stiffness: f64,
    /// `f(t)`.
    pub load: f64,
}

impl WenYangCoeffs {
    /// `k(t)` and `f(t)` of a time-indexed mesh and a load (shared by
    /// [`super::TransverseTorsional`]).
    #[inline]
    pub(super) fn at<K: MeshStiffness, F: Signal>(mesh: &Mesh<K>, load: &F, t: f64) -> Self {
        Self {
            stiffness: mesh.stiffness.stiffness(t),
            load: load.value(t),
        }
    }
    /// The first stiffness switch or load discontinuity after `t`.
    pub(super) fn next_discontinuity<K: MeshStiffness, F: Signal>(
        mesh: &Mesh<K>,
        load: &F,
        t: f64,
    ) -> Option<f64> {
        earliest(mesh.stiffness.next_switch(t), load.next_discontinuity(t))
    }
}

impl<K: MeshStiffness, F: Signal> WenYang<K, F> {
    /// A deterministic pair from validated parts.
    pub fn new(stiffness: K, damping: ViscousDamping, backlash: Backlash, load: F) -> Self {
        Self {
            mesh: Mesh::new(stiffness, damping, backlash),
            load,
        }
    }
    /// The mesh: stiffness `k`, damping `c` and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K> {
        &self.mesh
    }
    /// The deterministic load.
    pub fn load(&self) -> &F {
        &self.load
    }
}

impl<K: MeshStiffness, F: Signal> System<2> for WenYang<K, F> {
    type Coeffs = WenYangCoeffs;
    const OBSERVABLES: &'static [&'static str] = GEAR_OBSERVABLES;

    #[inline]
    fn coeffs(&self, t: f64) -> WenYangCoeffs {
        WenYangCoeffs::at(&self.mesh, &self.load, t)
    }

    #[inline]
    fn drift(&self, _t: f64, c: &WenYangCoeffs, x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = c.load - self.mesh.damping.force(x[1]) - c.stiffness * self.mesh.backlash.g(x[0]);
    }

    #[inline]
    fn drift_lanes(&self, _t: f64, c: &WenYangCoeffs, x: [&[f64]; 2], out: [&mut [f64]; 2]) {
        let [x0, x1] = x;
        let [o0, o1] = out;
        for (o, v) in o0.iter_mut().zip(x1) {
            *o = *v;
        }
        for ((o, d), v) in o1.iter_mut().zip(x0).zip(x1) {
            *o = c.load - self.mesh.damping.force(*v) - c.stiffness * self.mesh.backlash.g(*d);
        }
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        WenYangCoeffs::next_discontinuity(&self.mesh, &self.load, t)
    }

    fn observe(&self, t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
        out[2] = self
            .mesh
            .force(self.mesh.stiffness.stiffness(t), x[0], x[1]);
    }
}

impl<K: MeshStiffness, F: Signal> Deterministic for WenYang<K, F> {}

impl<K: MeshStiffness, F: Signal> super::LoadInput for WenYang<K, F> {
    fn load_gain(&self) -> f64 {
        1.0
    }
}

impl<K: MeshStiffness, F: Signal> super::MeshForces for WenYang<K, F> {
    #[inline]
    fn mesh_forces(&self, _t: f64, c: &WenYangCoeffs, x: &State<2>) -> (f64, f64) {
        (
            self.mesh.damping.force(x[1]),
            c.stiffness * self.mesh.backlash.g(x[0]),
        )
    }
}
