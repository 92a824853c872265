use nalgebra::SMatrix;

use crate::check;
use crate::error::Result;

use super::{Calculus, NoiseKind, State, StochasticSystem, System};

/// A two-state model that can report its damping and elastic terms separately, as they
/// enter its acceleration (`ẍ = … − damping − elastic`).
///
/// Implemented by every ready two-state composition; it is what lets
/// [`ParametricNoise`] perturb the damping or the stiffness by white noise.
pub trait MeshForces: System<2> {
    /// `(damping, elastic)` terms of the acceleration at `(t, x)`.
    fn mesh_forces(&self, t: f64, c: &Self::Coeffs, x: &State<2>) -> (f64, f64);
}

/// Parametric white noise on the damping and/or the stiffness of a two-state model
/// (Lu et al.'s constant-plus-white-noise perturbation; Section 4.2.2, scenarios 1–2):
///
/// `c → c (1 + ε_c ξ_c(t))`, `k → k (1 + ε_k ξ_k(t))`, `ξ_c, ξ_k` independent
/// unit-intensity white noises.
///
/// The noise multiplies the state, so the SDE is ambiguous until the calculus is stated:
/// the caller names it ([`Calculus::Ito`] or [`Calculus::Stratonovich`]); nothing is
/// implied. Channels: 0 the inner model's load noise, 1 the damping noise
/// (`−ε_c · damping`), 2 the stiffness noise (`−ε_k · elastic`).
///
/// ```
/// use geardyn::presets;
/// use geardyn::system::{Calculus, NoiseKind, ParametricNoise, StochasticSystem};
/// let noisy = ParametricNoise::new(presets::ref1()?, 0.0, 0.05, Calculus::Stratonovich)?;
/// assert_eq!(noisy.noise_kind(), NoiseKind::Multiplicative(Calculus::Stratonovich));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ParametricNoise<S> {
    inner: S,
    damping: f64,
    stiffness: f64,
    calculus: Calculus,
}

impl<S: StochasticSystem<2, 1> + MeshForces> ParametricNoise<S> {
    /// Relative noise levels `ε_c >= 0` (damping) and `ε_k >= 0` (stiffness), in the
    /// stated calculus.
    pub fn new(inner: S, damping: f64, stiffness: f64, calculus: Calculus) -> Result<Self> {
        check::non_negative("damping", damping)?;
        check::non_negative("stiffness", stiffness)?;
        Ok(Self {
            inner,
            damping,
            stiffness,
            calculus,
        })
    }
    /// The inner model.
    pub fn inner(&self) -> &S {
        &self.inner
    }
    /// `ε_c`.
    pub fn damping_level(&self) -> f64 {
        self.damping
    }
    /// `ε_k`.
    pub fn stiffness_level(&self) -> f64 {
        self.stiffness
    }
    /// The stated calculus.
    pub fn calculus(&self) -> Calculus {
        self.calculus
    }
}

impl<S: StochasticSystem<2, 1> + MeshForces> System<2> for ParametricNoise<S> {
    type Coeffs = S::Coeffs;
    const OBSERVABLES: &'static [&'static str] = S::OBSERVABLES;

    forward_system!(inner, 2);
}

impl<S: StochasticSystem<2, 1> + MeshForces> StochasticSystem<2, 3> for ParametricNoise<S> {
    fn noise_kind(&self) -> NoiseKind {
        if self.damping > 0.0 || self.stiffness > 0.0 {
            NoiseKind::Multiplicative(self.calculus)
        } else {
            self.inner.noise_kind()
        }
    }

    #[inline]
    fn diffusion(&self, t: f64, c: &S::Coeffs, x: &State<2>, out: &mut SMatrix<f64, 2, 3>) {
        let mut load = SMatrix::<f64, 2, 1>::zeros();
        self.inner.diffusion(t, c, x, &mut load);
        let (damping, elastic) = self.inner.mesh_forces(t, c, x);
        out[(0, 0)] = load[0];
        out[(1, 0)] = load[1];
        out[(0, 1)] = 0.0;
        out[(1, 1)] = -self.damping * damping;
        out[(0, 2)] = 0.0;
        out[(1, 2)] = -self.stiffness * elastic;
    }
}
