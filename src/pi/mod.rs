//! Response PDFs without sampling (Chapter 4): the Gaussian (linearised) solution, grid
//! path integration, and the fitted correction `η(t)`.
//!
//! All three solve the one-degree-of-freedom model of Eq. 4.6 / Eq. 4.45,
//!
//! `ẍ = a(t, x, ẋ) + ξ(t)`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`,
//!
//! written as the Itô system of Eq. 4.7, `dX = A(X, t) dt + B dW` with `X = (x, ẋ)` and
//! `B = (0, √r)ᵀ`. A model enters through the [`Oscillator`] trait: its drift (from
//! [`System`]), its noise intensity `r`, and its linearisation
//! `(λ_G1, λ_G2)` at a point (Eqs. 4.15–4.18).
//!
//! | solver | what it gives | thesis |
//! |---|---|---|
//! | [`Gaussian`] | mean from the deterministic-load solve, covariance from the linearised system (Lyapunov equation propagated exactly step by step); or, [`GaussianForm::Statistical`], mean and covariance of a Gaussian closure (statistical linearisation) | Eqs. 4.13–4.38, corrected |
//! | [`PathIntegration`] | the full, non-Gaussian density on a 2-D grid (Eq. 4.8 solved numerically) | Eq. 4.8, Naess's PI |
//! | [`Correction`] | `η(t)` fitted to a short Monte Carlo window | Eqs. 4.39–4.42, 4.57–4.59 |
//!
//! The short-time transition of the linearised system, used by the first two, is
//! [`transition`]: the corrected closed form of Eqs. 4.19–4.38 (see `docs/chapter4.md`).

use nalgebra::Matrix2;

use crate::excitation::Signal;
use crate::mesh::MeshStiffness;
use crate::system::{Coefficients, GeneralPair, LoadInput, LoadNoise, State, System, WenYang};

mod correction;
mod gaussian;
mod grid;
mod normal;
mod optimise;

pub use crate::special::{erfc, normal_cdf};
pub use correction::{Correction, CorrectionFit, Eta, EtaFit, EtaOptions, Training};
pub use gaussian::{Gaussian, GaussianForm, GaussianPoint, GaussianSolution, OneStepSpan};
pub use grid::{
    Density, Grid, Interpolation, Jacobian, PathIntegration, PiOptions, PiRunReport, PiState,
    StepReport, Timing,
};
pub use normal::{dead_zone_moments, BivariateNormal, SYMMETRY_TOLERANCE};
pub use optimise::{nelder_mead, Minimum, NelderMeadOptions};

/// The coefficients of the linearised model `ẍ + λ_G1 ẋ + λ_G2 x = f(t) + ξ(t)` at one
/// point (Eq. 4.18).
#[derive(Debug, Clone, Copy, PartialEq)]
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
/// (Eqs. 4.6–4.7): the drift comes from [`System`], the rest from this trait.
///
/// # Linearisation
///
/// [`Oscillator::linearise`] returns `(λ_G1, λ_G2)` at `(t, x, ẋ)`. The thesis freezes the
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
/// use geardyn::pi::{Linearisation, Oscillator};
/// use geardyn::system::{State, System};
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
/// impl Oscillator for Duffing {
///     fn intensity(&self) -> f64 { self.r }
///     fn linearise(&self, _t: f64, x: f64, _v: f64) -> Linearisation {
///         Linearisation { damping: self.c, stiffness: self.k + 3.0 * self.eps * x * x }
///     }
/// }
/// let d = Duffing { c: 0.5, k: 1.0, eps: 0.1, r: 1.0 };
/// assert_eq!(d.linearise(0.0, 1.0, 0.0).stiffness, 1.3);
/// ```
pub trait Oscillator: System<2> {
    /// The noise intensity `r` of `ξ` (Eq. 4.5: `E[ξ(t) ξ(t+τ)] = r δ(τ)`).
    fn intensity(&self) -> f64;
    /// `(λ_G1, λ_G2)` at `(t, x, ẋ)` (Eqs. 4.15–4.18).
    fn linearise(&self, t: f64, x: f64, v: f64) -> Linearisation;
    /// Statistical linearisation at `t` for a Gaussian state with mean `mean` and
    /// `Var[x] = var_x`: the expected acceleration and the equivalent coefficients
    /// (used by [`GaussianForm::Statistical`]). `None` (the default) if the model does not
    /// provide the expectations in closed form.
    fn equivalent(&self, t: f64, mean: [f64; 2], var_x: f64) -> Option<Equivalent> {
        let _ = (t, mean, var_x);
        None
    }
}

/// `∛ε`, the relative step of a central difference.
const CBRT_EPS: f64 = 6.055_454_452_393_34e-6;

impl<C: Coefficients, F: Signal> Oscillator for GeneralPair<C, F> {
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
    /// From [`Coefficients::gaussian_restoring`] (`None` if the coefficients do not provide
    /// it); `λ_G1 = G1` at the mean, exact when `G1` does not depend on the state (as for
    /// [`crate::system::FrictionCoefficients`]).
    fn equivalent(&self, t: f64, mean: [f64; 2], var_x: f64) -> Option<Equivalent> {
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

/// The inner model with the load noise: `r = r_inner + g² r_ξ` (`g` the load gain), the
/// linearisation the inner model's.
impl<S: Oscillator + LoadInput> Oscillator for LoadNoise<S> {
    #[inline]
    fn intensity(&self) -> f64 {
        let g = self.inner().load_gain();
        self.inner().intensity() + g * g * self.noise().intensity()
    }
    fn linearise(&self, t: f64, x: f64, v: f64) -> Linearisation {
        self.inner().linearise(t, x, v)
    }
    fn equivalent(&self, t: f64, mean: [f64; 2], var_x: f64) -> Option<Equivalent> {
        self.inner().equivalent(t, mean, var_x)
    }
}

impl<K: MeshStiffness, F: Signal> Oscillator for WenYang<K, F> {
    /// `0`: the noise is a [`LoadNoise`] on the pair.
    #[inline]
    fn intensity(&self) -> f64 {
        0.0
    }
    /// `λ_G1 = c`, `λ_G2 = k(t) g'(x)` (Eqs. 4.51, 4.56: `k` in contact, `0` in the gap;
    /// without backlash `g' = 1` everywhere).
    fn linearise(&self, t: f64, x: f64, _v: f64) -> Linearisation {
        let b = self.backlash();
        let slope = if b.half_gap() == 0.0 { 1.0 } else { b.slope(x) };
        Linearisation {
            damping: self.damping().coefficient(),
            stiffness: self.stiffness().stiffness(t) * slope,
        }
    }
    /// `E[a] = f(t) − c m2 − k(t) E[g(x)]`, `λ_G2 = k(t) E[g'(x)]` by
    /// [`dead_zone_moments`].
    fn equivalent(&self, t: f64, mean: [f64; 2], var_x: f64) -> Option<Equivalent> {
        let k = self.stiffness().stiffness(t);
        let c = self.damping().coefficient();
        let (g, d) = dead_zone_moments(self.backlash().half_gap(), mean[0], var_x.max(0.0).sqrt());
        Some(Equivalent {
            accel: self.load().value(t) - c * mean[1] - k * g,
            lin: Linearisation {
                damping: c,
                stiffness: k * d,
            },
        })
    }
}

/// The exact short-time transition of the linearised model over a step of constant
/// coefficients: `X(t+Δt) = Φ X(t) + (forced part) + η`, `η ~ N(0, Q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The state-transition matrix `Φ = e^{AΔt}`, `A = [[0, 1], [−λ_G2, −λ_G1]]`:
    /// `Φ = [[h' + λ_G1 h, h], [−λ_G2 h, h']]` with `h` the impulse response.
    pub phi: Matrix2<f64>,
    /// The conditional covariance `Q = r ∫₀^Δt [h, h']ᵀ [h, h'] ds` (MODEL_NOTES §5, the
    /// corrected Eqs. 4.29–4.31 and 4.36–4.38).
    pub cov: Matrix2<f64>,
}

/// The unit-impulse response of `h'' + c h' + k h = 0`, `h(0) = 0`, `h'(0) = 1`
/// (Eq. 4.19 corrected), and its derivative: `(h(s), h'(s))`.
///
/// With `α = −c/2` and `d = k − c²/4`: under-damped (`d > 0`, `β = √d`, Eq. 4.22 corrected:
/// `β = √(4k − c²)/2`) `h = e^{αs} sin(βs)/β`; critically damped `h = s e^{αs}`;
/// over-damped (`γ = √(−d)`) `h = e^{αs} sinh(γs)/γ`. Without contact (`k = 0`) the
/// over-damped branch is `h = (1 − e^{−cs})/c`, the corrected Eq. 4.35.
///
/// ```
/// let (h, dh) = geardyn::pi::impulse_response(0.4, 0.0, 2.0);
/// assert!((h - (1.0 - (-0.8f64).exp()) / 0.4).abs() < 1e-14);
/// assert!((dh - (-0.8f64).exp()).abs() < 1e-14);
/// ```
#[inline]
pub fn impulse_response(c: f64, k: f64, s: f64) -> (f64, f64) {
    let alpha = -0.5 * c;
    let d = k - 0.25 * c * c;
    if d > 0.0 {
        let b = d.sqrt();
        let e = (alpha * s).exp();
        let (sn, cs) = (b * s).sin_cos();
        let sf = sn / b;
        (e * sf, e * (alpha * sf + cs))
    } else if d < 0.0 {
        let g = (-d).sqrt();
        if g * s < 1.0 {
            let e = (alpha * s).exp();
            let sf = (g * s).sinh() / g;
            let cf = (g * s).cosh();
            (e * sf, e * (alpha * sf + cf))
        } else {
            // Overflow-safe form: e^{αs} sinh(γs) = (e^{(α+γ)s} − e^{(α−γ)s}) / 2.
            let ep = ((alpha + g) * s).exp();
            let em = ((alpha - g) * s).exp();
            let inv = 0.5 / g;
            ((ep - em) * inv, ((alpha + g) * ep - (alpha - g) * em) * inv)
        }
    } else {
        let e = (alpha * s).exp();
        (s * e, e * (1.0 + alpha * s))
    }
}

/// 16-point Gauss–Legendre nodes and weights on `[0, 1]`.
fn gauss_legendre() -> &'static ([f64; 16], [f64; 16]) {
    static GL: std::sync::OnceLock<([f64; 16], [f64; 16])> = std::sync::OnceLock::new();
    GL.get_or_init(|| {
        const N: usize = 16;
        let mut x = [0.0; N];
        let mut w = [0.0; N];
        for i in 0..N {
            // Newton on P_N from the Chebyshev guess.
            let mut z = (core::f64::consts::PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, z);
                for n in 2..=N {
                    let nf = n as f64;
                    let p2 = ((2.0 * nf - 1.0) * z * p1 - (nf - 1.0) * p0) / nf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = N as f64 * (z * p1 - p0) / (z * z - 1.0);
                let dz = p1 / dp;
                z -= dz;
                if dz.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = 0.5 * (1.0 - z);
            w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
        }
        (x, w)
    })
}

/// The exact transition of `ẍ + c ẋ + k x = f(t) + ξ`, `E[ξ ξ] = r δ`, over `dt` with
/// constant `c`, `k` (any sign: under-, critically and over-damped, no contact `k = 0`).
///
/// `Φ` is closed form in the impulse response ([`impulse_response`]); of
/// `Q = r ∫₀^Δt [h, h']ᵀ[h, h'] ds`, `Q12 = r h(Δt)²/2` is closed form and `Q11`, `Q22`
/// are integrated by composite 16-point Gauss–Legendre quadrature with panels short
/// enough (`(|α| + √|d|) · panel <= 1`) that the result is exact to rounding, and
/// relatively accurate however small `Δt` is (no cancellation, unlike the closed forms
/// or `P∞ − Φ P∞ Φᵀ`). For small `Δt`, `Q ≈ r [[Δt³/3, Δt²/2], [Δt²/2, Δt]]`.
///
/// ```
/// let tr = geardyn::pi::transition(0.5, 1.0, 1.0, 1e-3);
/// assert!((tr.cov[(1, 1)] / 1e-3 - 1.0).abs() < 1e-3);
/// assert!((tr.cov[(0, 0)] / (1e-9 / 3.0) - 1.0).abs() < 1e-3);
/// ```
pub fn transition(c: f64, k: f64, r: f64, dt: f64) -> Transition {
    let (h, dh) = impulse_response(c, k, dt);
    let phi = Matrix2::new(dh + c * h, h, -k * h, dh);
    let rate = 0.5 * c.abs() + (k - 0.25 * c * c).abs().sqrt();
    let panels = ((rate * dt).ceil() as usize).clamp(1, 1 << 16);
    let (xs, ws) = gauss_legendre();
    let len = dt / panels as f64;
    let (mut q11, mut q22) = (0.0, 0.0);
    for p in 0..panels {
        let a = p as f64 * len;
        for (x, w) in xs.iter().zip(ws) {
            let (hh, hd) = impulse_response(c, k, a + x * len);
            q11 += w * hh * hh;
            q22 += w * hd * hd;
        }
    }
    q11 *= r * len;
    q22 *= r * len;
    let q12 = 0.5 * r * h * h;
    Transition {
        phi,
        cov: Matrix2::new(q11, q12, q12, q22),
    }
}

/// Integrate the deterministic drift from `(t_from, x)` to `t_to` (either direction) by
/// RK4 with steps no longer than `max_h`, cutting at the discontinuities listed in
/// `switches` (increasing, inside the interval); stages are evaluated a few ulp inside each
/// smooth piece.
pub(crate) fn flow<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    x: State<2>,
    max_h: f64,
    switches: &[f64],
) -> State<2> {
    flow_with(sys, t_from, t_to, x, max_h, switches, |_, _, _, _, _| {})
}

/// As [`flow`], and `∫_{t_from}^{t_to} g(s, x(s)) ds` (signed) along the path, by Simpson's
/// rule on every RK4 step (the mid state is the one of the third stage); `g` is evaluated
/// at times inside the piece, like the stages.
pub(crate) fn flow_traced<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    x: State<2>,
    max_h: f64,
    switches: &[f64],
    g: impl Fn(f64, &State<2>) -> f64,
) -> (State<2>, f64) {
    let mut total = 0.0;
    let y = flow_with(sys, t_from, t_to, x, max_h, switches, |t, h, a, m, b| {
        total += h / 6.0 * (g(t[0], a) + 4.0 * g(t[1], m) + g(t[2], b));
    });
    (y, total)
}

fn flow_with<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    mut x: State<2>,
    max_h: f64,
    switches: &[f64],
    mut trace: impl FnMut([f64; 3], f64, &State<2>, &State<2>, &State<2>),
) -> State<2> {
    let forward = t_to >= t_from;
    let n = switches.len();
    let mut a = t_from;
    for j in 0..=n {
        let b = if j == n {
            t_to
        } else if forward {
            switches[j]
        } else {
            switches[n - 1 - j]
        };
        x = rk4_piece(sys, a, b, x, max_h, &mut trace);
        a = b;
    }
    x
}

fn rk4_piece<S: System<2>>(
    sys: &S,
    a: f64,
    b: f64,
    mut x: State<2>,
    max_h: f64,
    trace: &mut impl FnMut([f64; 3], f64, &State<2>, &State<2>, &State<2>),
) -> State<2> {
    let span = b - a;
    if span == 0.0 {
        return x;
    }
    let steps = (span.abs() / max_h).ceil().max(1.0);
    let h = span / steps;
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let nudge =
        (8.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(span.abs())).min(0.25 * span.abs());
    let clampt = |t: f64| t.clamp(lo + nudge, hi - nudge);
    let mut k1 = State::<2>::zeros();
    let mut k2 = State::<2>::zeros();
    let mut k3 = State::<2>::zeros();
    let mut k4 = State::<2>::zeros();
    for i in 0..steps as usize {
        let t = a + i as f64 * h;
        let (t0, tm, t1) = (clampt(t), clampt(t + 0.5 * h), clampt(t + h));
        sys.drift_into(t0, &x, &mut k1);
        sys.drift_into(tm, &(x + k1 * (0.5 * h)), &mut k2);
        let mid = x + k2 * (0.5 * h);
        sys.drift_into(tm, &mid, &mut k3);
        sys.drift_into(t1, &(x + k3 * h), &mut k4);
        let next = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        trace([t0, tm, t1], h, &x, &mid, &next);
        x = next;
    }
    x
}
