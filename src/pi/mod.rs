//! Response PDFs without sampling (Chapter 4): the Gaussian (linearised) solution, grid
//! path integration, and the fitted correction `η(t)`.
//!
//! All three solve the one-degree-of-freedom model of Eq. 4.6 / Eq. 4.45,
//!
//! `ẍ = a(t, x, ẋ) + ξ(t)`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`,
//!
//! written as the Itô system of Eq. 4.7, `dX = A(X, t) dt + B dW` with `X = (x, ẋ)` and
//! `B = (0, √r)ᵀ`. A model enters through the capability trait
//! [`Linearise`](crate::system::Linearise): its drift (from [`System`]), its noise
//! intensity `r`, and its linearisation `(λ_G1, λ_G2)` at a point (Eqs. 4.15–4.18).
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

#[cfg(doc)]
use crate::system::System;

mod correction;
mod flow;
mod gaussian;
mod grid;
mod normal;

pub use correction::{Correction, CorrectionFit, Eta, EtaFit, EtaOptions, Training};
pub use gaussian::{Gaussian, GaussianForm, GaussianPoint, GaussianSolution, OneStepSpan};
pub use grid::{
    Density, DensityInterpolation, FirstPassage, Jacobian, PathIntegration, PhaseGrid, PiOptions,
    PiRunReport, PiState, StepReport, Timing,
};
pub use normal::{BivariateNormal, SYMMETRY_TOLERANCE};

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
