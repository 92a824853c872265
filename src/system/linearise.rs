//! The linearisation capability of a one-degree-of-freedom model (Eqs. 4.15–4.18), read
//! by the Gaussian solution and path integration of [`crate::pi`].

use crate::excitation::Signal;
use crate::mesh::MeshStiffness;

use super::{Coefficients, FrictionCoefficients, FrictionTimeCoeffs, GeneralPair, State};
use super::{LoadInput, LoadNoise, System, WenYang};

/// The coefficients of the linearised model `ẍ + λ_G1 ẋ + λ_G2 x = f(t) + ξ(t)` at one
/// point (Eq. 4.18).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Linearisation {
    /// `λ_G1`: the velocity coefficient (Eq. 4.15, the thesis's `G1(μ1, μ2)`).
    pub damping: f64,
    /// `λ_G2`: the displacement coefficient (Eq. 4.16). Zero inside a backlash gap (no
    /// tooth contact, Eqs. 4.32–4.38).
    pub stiffness: f64,
}

/// The statistically (equivalently) linearised model at one time: the Gaussian
/// expectations of the drift over `x ~ N(m1, σ1²)` (Section 1 of `docs/chapter4.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equivalent {
    /// `E[a(t, X)]`, the expected acceleration (the mean's equation `ṁ2 = E[a]`).
    pub accel: f64,
    /// The equivalent coefficients: `λ_G1` and `λ_G2 = E[∂(G2 x)/∂x]` (for a dead zone
    /// `k L P(|x| > b)`).
    pub lin: Linearisation,
}

/// A one-degree-of-freedom oscillator with additive white noise on the velocity equation
/// (Eqs. 4.6–4.7) that can be linearised: the drift comes from [`System`], the noise
/// intensity and the linearisation from this trait.
///
/// # Linearisation
///
/// [`Linearise::linearise`] returns `(λ_G1, λ_G2)` at `(t, x, ẋ)`. The thesis freezes the
/// state-dependent coefficients along the deterministic path (Eqs. 4.15–4.18):
/// `λ_G1 = G1(μ1, μ2, t)`, and for the restoring term the library uses its slope
/// `λ_G2 = ∂(G2 x)/∂x` — for a dead zone `k L g(x)` that is `k L` in contact and `0` in the
/// gap, which are the thesis's two branches (Eqs. 4.51 and 4.56). The dependence of
/// `G1` on the state (`∂G1/∂x · ẋ`, `∂G1/∂ẋ · ẋ`) is not linearised, as in the thesis.
///
/// # Example
///
/// A Duffing oscillator `ẍ + c ẋ + k x + ε x³ = ξ`:
///
/// ```
/// use geardyn::system::{Linearisation, Linearise, State, System};
///
/// #[derive(Debug)]
/// struct Duffing { c: f64, k: f64, eps: f64, r: f64 }
/// impl System<2> for Duffing {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -self.c * x[1] - self.k * x[0] - self.eps * x[0].powi(3);
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
/// impl Linearise for Duffing {
///     fn intensity(&self) -> f64 { self.r }
///     fn linearise(&self, _t: f64, x: f64, _v: f64) -> Linearisation {
///         Linearisation { damping: self.c, stiffness: self.k + 3.0 * self.eps * x * x }
///     }
/// }
/// let d = Duffing { c: 0.5, k: 1.0, eps: 0.1, r: 1.0 };
/// assert_eq!(d.linearise(0.0, 1.0, 0.0).stiffness, 1.3);
/// ```
pub trait Linearise: System<2> {
    /// The noise intensity `r` of `ξ` (Eq. 4.5: `E[ξ(t) ξ(t+τ)] = r δ(τ)`).
    fn intensity(&self) -> f64;
    /// `(λ_G1, λ_G2)` at `(t, x, ẋ)` (Eqs. 4.15–4.18).
    fn linearise(&self, t: f64, x: f64, v: f64) -> Linearisation;
    /// Statistical linearisation at `t` for a Gaussian state with mean `mean` `(m1, m2)`
    /// and `Var[x] = var_x`: the expected acceleration and the equivalent coefficients
    /// (used by [`crate::pi::GaussianForm::Statistical`]). `None` (the default) if the
    /// model does not provide the expectations in closed form.
    fn equivalent(&self, t: f64, mean: &State<2>, var_x: f64) -> Option<Equivalent> {
        let _ = (t, mean, var_x);
        None
    }
}

/// The Gaussian expectations of the restoring term of a [`Coefficients`], the capability
/// that statistical linearisation of a [`GeneralPair`] reads
/// ([`Linearise::equivalent`]). A model whose coefficients have no closed form implements
/// it with the default (`impl GaussianRestoring for MyCoefficients {}`); its
/// [`GeneralPair`] is then linearised along the path only.
pub trait GaussianRestoring: Coefficients {
    /// `(E[G2 x], E[∂(G2 x)/∂x])` over `x ~ N(mean_x, std_x²)` at velocity `v`, or `None`
    /// (the default) if not available in closed form.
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

impl<K: MeshStiffness> GaussianRestoring for FrictionCoefficients<K> {
    /// `(k L E[g(x)], k L E[g'(x)])` by [`crate::mesh::Backlash::gaussian_moments`]; with
    /// [`super::PinionAngle::WithDisplacement`], `L` is taken at the mean displacement.
    fn gaussian_restoring(
        &self,
        c: &FrictionTimeCoeffs,
        mean_x: f64,
        std_x: f64,
        _v: f64,
    ) -> Option<(f64, f64)> {
        let kl = c.stiffness * self.lever_at(c, mean_x);
        let (g, d) = self.mesh().backlash.gaussian_moments(mean_x, std_x);
        Some((kl * g, kl * d))
    }
}

/// `∛ε`, the relative step of a central difference.
const CBRT_EPS: f64 = 6.055_454_452_393_34e-6;

impl<C: GaussianRestoring, F: Signal> Linearise for GeneralPair<C, F> {
    /// `0`: the noise is a [`LoadNoise`] on the pair.
    #[inline]
    fn intensity(&self) -> f64 {
        0.0
    }
    /// `λ_G1 = G1(x, ẋ, t)` from [`Coefficients::damping`]; `λ_G2` the central difference
    /// of [`Coefficients::restoring`] in `x` with step `∛ε · |x|` (or `∛ε · 1e-30` at
    /// `x = 0`). Across a backlash kink the difference returns the secant slope.
    fn linearise(&self, t: f64, x: f64, v: f64) -> Linearisation {
        let k = self.coefficients();
        let c = k.at(t);
        let h = CBRT_EPS * x.abs().max(1e-30);
        let stiffness = (k.restoring(&c, x + h, v) - k.restoring(&c, x - h, v)) / (2.0 * h);
        Linearisation {
            damping: k.damping(&c, x, v),
            stiffness,
        }
    }
    /// From [`GaussianRestoring::gaussian_restoring`] (`None` if the coefficients do not
    /// provide it); `λ_G1 = G1` at the mean, exact when `G1` does not depend on the state
    /// (as for [`FrictionCoefficients`]).
    fn equivalent(&self, t: f64, mean: &State<2>, var_x: f64) -> Option<Equivalent> {
        let k = self.coefficients();
        let c = k.at(t);
        let (er, ek) = k.gaussian_restoring(&c, mean[0], var_x.max(0.0).sqrt(), mean[1])?;
        let g1 = k.damping(&c, mean[0], mean[1]);
        Some(Equivalent {
            accel: self.load().value(t) - g1 * mean[1] - er,
            lin: Linearisation {
                damping: g1,
                stiffness: ek,
            },
        })
    }
}

impl<K: MeshStiffness, F: Signal> Linearise for WenYang<K, F> {
    /// `0`: the noise is a [`LoadNoise`] on the pair.
    #[inline]
    fn intensity(&self) -> f64 {
        0.0
    }
    /// `λ_G1 = c`, `λ_G2 = k(t) g'(x)` (Eqs. 4.51, 4.56: `k` in contact, `0` in the gap;
    /// without backlash `g' = 1` everywhere).
    fn linearise(&self, t: f64, x: f64, _v: f64) -> Linearisation {
        let b = self.mesh().backlash;
        let slope = if b.half_gap() == 0.0 { 1.0 } else { b.slope(x) };
        Linearisation {
            damping: self.mesh().damping.coefficient(),
            stiffness: self.mesh().stiffness.stiffness(t) * slope,
        }
    }
    /// `E[a] = f(t) − c m2 − k(t) E[g(x)]`, `λ_G2 = k(t) E[g'(x)]` by
    /// [`crate::mesh::Backlash::gaussian_moments`].
    fn equivalent(&self, t: f64, mean: &State<2>, var_x: f64) -> Option<Equivalent> {
        let mesh = self.mesh();
        let k = mesh.stiffness.stiffness(t);
        let c = mesh.damping.coefficient();
        let (g, d) = mesh
            .backlash
            .gaussian_moments(mean[0], var_x.max(0.0).sqrt());
        Some(Equivalent {
            accel: self.load().value(t) - c * mean[1] - k * g,
            lin: Linearisation {
                damping: c,
                stiffness: k * d,
            },
        })
    }
}

/// The inner model with the load noise: `r = r_inner + g² r_ξ` (`g` the load gain), the
/// linearisation the inner model's.
impl<S: Linearise + LoadInput> Linearise for LoadNoise<S> {
    #[inline]
    fn intensity(&self) -> f64 {
        let g = self.inner().load_gain();
        self.inner().intensity() + g * g * self.noise().intensity()
    }
    fn linearise(&self, t: f64, x: f64, v: f64) -> Linearisation {
        self.inner().linearise(t, x, v)
    }
    fn equivalent(&self, t: f64, mean: &State<2>, var_x: f64) -> Option<Equivalent> {
        self.inner().equivalent(t, mean, var_x)
    }
}
