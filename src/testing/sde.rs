//! Stochastic reference problems: exact solutions on a Brownian path, exact moments,
//! exact stationary densities.

use nalgebra::SMatrix;

use crate::system::{Calculus, NoiseKind, State, StochasticSystem, System};

/// `x' = v, v' = −0.3 v − x − x³ + 0.5 cos t + 0.5 ξ`: a smooth, forced, nonlinear
/// oscillator with additive noise. It has no closed form: the strong and weak orders of
/// the schemes are measured on it against a fine-step reference on the same Brownian
/// paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SmoothOscillator;

impl System<2> for SmoothOscillator {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, t: f64) -> f64 {
        0.5 * t.cos()
    }
    fn drift(&self, _t: f64, f: &f64, x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -0.3 * x[1] - x[0] - x[0] * x[0] * x[0] + f;
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl StochasticSystem<2, 1> for SmoothOscillator {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &f64, _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
        out[(0, 0)] = 0.0;
        out[(1, 0)] = 0.5;
    }
}

/// `du = (β/√(1+t) − u/(2(1+t))) dt + αβ/√(1+t) dW`, SDEProblemLibrary's
/// `prob_sde_additive` (Rößler, SIAM J. Numer. Anal. 48, 2010): exact solution on a
/// Brownian path [`exact`](Self::exact), Gaussian with [`mean`](Self::mean) and
/// [`variance`](Self::variance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdditiveScalar {
    /// `α`.
    pub alpha: f64,
    /// `β`.
    pub beta: f64,
}

impl AdditiveScalar {
    /// `u(t) = u0/√(1+t) + β (t + α W(t))/√(1+t)` for the Brownian value `w = W(t)`.
    pub fn exact(&self, u0: f64, t: f64, w: f64) -> f64 {
        let s = (1.0 + t).sqrt();
        u0 / s + self.beta * (t + self.alpha * w) / s
    }
    /// `E u(t) = (u0 + β t)/√(1+t)`.
    pub fn mean(&self, u0: f64, t: f64) -> f64 {
        (u0 + self.beta * t) / (1.0 + t).sqrt()
    }
    /// `Var u(t) = α² β² t/(1+t)`.
    pub fn variance(&self, t: f64) -> f64 {
        let ab = self.alpha * self.beta;
        ab * ab * t / (1.0 + t)
    }
}

impl System<1> for AdditiveScalar {
    type Coeffs = (f64, f64);
    const OBSERVABLES: &'static [&'static str] = &["u"];
    fn coeffs(&self, t: f64) -> (f64, f64) {
        (1.0 / (1.0 + t).sqrt(), 1.0 / (1.0 + t))
    }
    fn drift(&self, _t: f64, c: &(f64, f64), x: &State<1>, out: &mut State<1>) {
        out[0] = self.beta * c.0 - 0.5 * x[0] * c.1;
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for AdditiveScalar {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, c: &(f64, f64), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.alpha * self.beta * c.0;
    }
}

/// The Gaussian diffusion `dΦ = λ dt + σ dW` (the load process
/// [`DiffusionLoad`](crate::excitation::DiffusionLoad), Table 2.3, alone as a system):
/// `Φ(t) − Φ(0) ~ N(λ t, σ² t)`,
/// exact on any grid ([`mean`](Self::mean), [`variance`](Self::variance)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianDiffusion {
    /// Drift `λ`.
    pub lambda: f64,
    /// Diffusion `σ`.
    pub sigma: f64,
}

impl GaussianDiffusion {
    /// `E Φ(t) = Φ(0) + λ t`.
    pub fn mean(&self, phi0: f64, t: f64) -> f64 {
        phi0 + self.lambda * t
    }
    /// `Var Φ(t) = σ² t` from a deterministic start.
    pub fn variance(&self, t: f64) -> f64 {
        self.sigma * self.sigma * t
    }
}

impl System<1> for GaussianDiffusion {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["phi"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
        out[0] = self.lambda;
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for GaussianDiffusion {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.sigma;
    }
}

/// `ẍ + c ẋ + k g(x) = f0 + √r ξ`, dead zone `g(x) = x − clamp(x, −b, b)` (the backlash
/// of Eq. 2.17 at constant stiffness). Its stationary density is exact,
/// `p(x, v) ∝ exp(−(2c/r)(v²/2 + k G(x) − f0 x))` with `G` the
/// [`potential`](Self::potential) (Caughey's energy-dependent solution, T. K. Caughey,
/// Adv. Appl. Mech. 11, 1971): [`stationary_weight`](Self::stationary_weight) is its
/// unnormalised x-marginal, and `v` is independent with `Var v = r/(2c)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadZoneOscillator {
    /// Damping `c > 0`.
    pub c: f64,
    /// Stiffness `k`.
    pub k: f64,
    /// Half-gap `b ≥ 0`.
    pub b: f64,
    /// Mean load `f0`.
    pub f0: f64,
    /// Noise amplitude `√r`.
    pub sqrt_r: f64,
}

impl DeadZoneOscillator {
    /// `G(x) = g(x)²/2`, the potential of the dead zone (`G' = g`).
    pub fn potential(&self, x: f64) -> f64 {
        let g = x - x.clamp(-self.b, self.b);
        0.5 * g * g
    }
    /// The unnormalised stationary density of `x`, `exp(−(2c/r)(k G(x) − f0 x))`.
    pub fn stationary_weight(&self, x: f64) -> f64 {
        let r = self.sqrt_r * self.sqrt_r;
        let beta = 2.0 * self.c / r;
        (-beta * (self.k * self.potential(x) - self.f0 * x)).exp()
    }
    /// The stationary `Var v = r/(2c)`.
    pub fn stationary_velocity_variance(&self) -> f64 {
        self.sqrt_r * self.sqrt_r / (2.0 * self.c)
    }
}

impl System<2> for DeadZoneOscillator {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        let g = x[0] - x[0].clamp(-self.b, self.b);
        out[0] = x[1];
        out[1] = -self.c * x[1] - self.k * g + self.f0;
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl StochasticSystem<2, 1> for DeadZoneOscillator {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
        out[(0, 0)] = 0.0;
        out[(1, 0)] = self.sqrt_r;
    }
}

/// Geometric Brownian motion `dX = a X dt + s X dW` in the stated calculus: exact
/// solution on a Brownian path [`exact_solution`](Self::exact_solution), exact moments
/// [`mean`](Self::mean) and [`second_moment`](Self::second_moment) (Kloeden & Platen,
/// *Numerical Solution of SDEs*, 1992, Sec. 4.4). `exact` chooses the exact Milstein
/// term `s² X` instead of the default finite difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gbm {
    /// Drift rate `a`.
    pub a: f64,
    /// Volatility `s`.
    pub s: f64,
    /// The reading of `X dW`.
    pub calculus: Calculus,
    /// The exact Milstein term instead of the default finite difference.
    pub exact: bool,
}

impl Gbm {
    /// `X(t)` for the Brownian value `w = W(t)`: `x0 exp((a − s²/2) t + s w)` (Itô),
    /// `x0 exp(a t + s w)` (Stratonovich).
    pub fn exact_solution(&self, x0: f64, t: f64, w: f64) -> f64 {
        match self.calculus {
            Calculus::Ito => x0 * ((self.a - 0.5 * self.s * self.s) * t + self.s * w).exp(),
            Calculus::Stratonovich => x0 * (self.a * t + self.s * w).exp(),
        }
    }
    /// The Itô drift rate: `a` (Itô) or `a + s²/2` (Stratonovich).
    pub fn ito_rate(&self) -> f64 {
        match self.calculus {
            Calculus::Ito => self.a,
            Calculus::Stratonovich => self.a + 0.5 * self.s * self.s,
        }
    }
    /// `E X(t) = x0 e^{a' t}`, `a'` the [`ito_rate`](Self::ito_rate).
    pub fn mean(&self, x0: f64, t: f64) -> f64 {
        x0 * (self.ito_rate() * t).exp()
    }
    /// `E X(t)² = x0² e^{(2a' + s²) t}`.
    pub fn second_moment(&self, x0: f64, t: f64) -> f64 {
        x0 * x0 * ((2.0 * self.ito_rate() + self.s * self.s) * t).exp()
    }
}

impl System<1> for Gbm {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
        out[0] = self.a * x[0];
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for Gbm {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Multiplicative(self.calculus)
    }
    fn diffusion(&self, _t: f64, _c: &(), x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.s * x[0];
    }
    fn milstein_term(
        &self,
        t: f64,
        c: &(),
        x: &State<1>,
        b: &SMatrix<f64, 1, 1>,
        out: &mut SMatrix<f64, 1, 1>,
    ) {
        if self.exact {
            out[(0, 0)] = self.s * self.s * x[0];
        } else {
            // the provided finite difference
            #[derive(Debug)]
            struct Fd(Gbm);
            impl System<1> for Fd {
                type Coeffs = ();
                const OBSERVABLES: &'static [&'static str] = &["x"];
                fn coeffs(&self, _t: f64) {}
                fn drift(&self, t: f64, c: &(), x: &State<1>, out: &mut State<1>) {
                    self.0.drift(t, c, x, out)
                }
                fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
                    out[0] = x[0];
                }
            }
            impl StochasticSystem<1, 1> for Fd {
                fn noise_kind(&self) -> NoiseKind {
                    self.0.noise_kind()
                }
                fn diffusion(&self, t: f64, c: &(), x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
                    self.0.diffusion(t, c, x, out)
                }
            }
            Fd(*self).milstein_term(t, c, x, b, out);
        }
    }
}

/// Two GBM-like channels with diagonal noise (`N = M = 2`),
/// `dx = (0.2 + 0.1 sin t) x dt + 0.4 x dW1` and
/// `dy = (−0.3 y + 0.1 x) dt + (0.7 + 0.1 sin t) sin y dW2`, with the default
/// finite-difference Milstein term. No closed form: it checks that batches and
/// single paths agree on a multi-channel multiplicative system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagonalGbm {
    /// The reading of the noise.
    pub calculus: Calculus,
}

impl System<2> for DiagonalGbm {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "y"];
    fn coeffs(&self, t: f64) -> f64 {
        0.2 + 0.1 * t.sin()
    }
    fn drift(&self, _t: f64, c: &f64, x: &State<2>, out: &mut State<2>) {
        out[0] = c * x[0];
        out[1] = -0.3 * x[1] + 0.1 * x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl StochasticSystem<2, 2> for DiagonalGbm {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Multiplicative(self.calculus)
    }
    fn diffusion(&self, _t: f64, c: &f64, x: &State<2>, out: &mut SMatrix<f64, 2, 2>) {
        out[(0, 0)] = 0.4 * x[0];
        out[(0, 1)] = 0.0;
        out[(1, 0)] = 0.0;
        out[(1, 1)] = (0.5 + c) * x[1].sin();
    }
}

/// `x' = v, v' = −0.3 v − k(t) x + 0.5 cos t + 0.5 ξ` with a square-wave stiffness:
/// `k = k_hi` on `[j P, j P + P/2)`, `k_lo` on the rest; switches every `P/2` at
/// [`switch`](Self::switch)`(j)`. The schemes must land on the switches; with
/// `k_hi = k_lo` it is a linear oscillator without discontinuities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareWaveOscillator {
    /// Period `P` of the stiffness.
    pub period: f64,
    /// Stiffness on the first half-period.
    pub k_hi: f64,
    /// Stiffness on the second half-period.
    pub k_lo: f64,
}

impl SquareWaveOscillator {
    /// The `j`-th switch time `j P/2`.
    pub fn switch(&self, j: f64) -> f64 {
        j * (0.5 * self.period)
    }
}

impl System<2> for SquareWaveOscillator {
    type Coeffs = (f64, f64);
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, t: f64) -> (f64, f64) {
        // level on the half-period that starts at or before t (a switch time itself belongs
        // to the level that follows it)
        let j = (t / (0.5 * self.period)).floor();
        let j = if self.switch(j + 1.0) <= t {
            j + 1.0
        } else {
            j
        };
        let k = if (j as i64).rem_euclid(2) == 0 {
            self.k_hi
        } else {
            self.k_lo
        };
        (k, 0.5 * t.cos())
    }
    fn drift(&self, _t: f64, c: &(f64, f64), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -0.3 * x[1] - c.0 * x[0] + c.1;
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let mut j = (t / (0.5 * self.period)).floor() + 1.0;
        while self.switch(j) <= t {
            j += 1.0;
        }
        Some(self.switch(j))
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl StochasticSystem<2, 1> for SquareWaveOscillator {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(f64, f64), _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
        out[(0, 0)] = 0.0;
        out[(1, 0)] = 0.5;
    }
}

/// `dX1 = λ dt + σ dW1`, `dX2 = σ (dW1 + dW2)`: correlated Brownian motions, Gaussian
/// with [`mean`](Self::mean) `(X1(0) + λ t, X2(0))` and
/// [`covariance`](Self::covariance) `[[σ² t, σ² t], [σ² t, 2σ² t]]` added to the
/// initial one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrelatedBrownian {
    /// Drift `λ` of `X1`.
    pub lambda: f64,
    /// Diffusion `σ`.
    pub sigma: f64,
}

impl CorrelatedBrownian {
    /// `E X(t)` from the start `x0`.
    pub fn mean(&self, x0: State<2>, t: f64) -> State<2> {
        State::<2>::new(x0[0] + self.lambda * t, x0[1])
    }
    /// `Cov X(t)` from a deterministic start: `σ² t [[1, 1], [1, 2]]`.
    pub fn covariance(&self, t: f64) -> SMatrix<f64, 2, 2> {
        let v = self.sigma * self.sigma * t;
        SMatrix::<f64, 2, 2>::new(v, v, v, 2.0 * v)
    }
}

impl System<2> for CorrelatedBrownian {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x1", "x2"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), _x: &State<2>, out: &mut State<2>) {
        out[0] = self.lambda;
        out[1] = 0.0;
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

impl StochasticSystem<2, 2> for CorrelatedBrownian {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<2>, out: &mut SMatrix<f64, 2, 2>) {
        *out = SMatrix::<f64, 2, 2>::new(self.sigma, 0.0, self.sigma, self.sigma);
    }
}

/// `β = −ζ(1/2)/√(2π) ≈ 0.5826`: a diffusion watched only every `h` crosses `b` as a
/// continuously watched one crosses `b + β σ √h` (Siegmund's correction; Broadie,
/// Glasserman & Kou, Math. Finance 7, 1997), for a noise `σ` on the crossing coordinate.
pub const SIEGMUND_BETA: f64 = 0.5826;

/// The Ornstein–Uhlenbeck process `dX = −θ X dt + σ dW`: Gaussian, with the
/// [`stationary_variance`](Self::stationary_variance) `σ²/(2θ)` and the exact
/// [`mean_first_passage`](Self::mean_first_passage) time to a level above the start.
///
/// ```
/// use geardyn::testing::OrnsteinUhlenbeck;
///
/// let ou = OrnsteinUhlenbeck { theta: 1.0, sigma: std::f64::consts::SQRT_2 };
/// assert!((ou.stationary_variance() - 1.0).abs() < 1e-15);
/// // from 0 to 1: 2.0934066496783 s (the integral to 30 digits, independently)
/// assert!((ou.mean_first_passage(0.0, 1.0) - 2.093_406_649_678_32).abs() < 1e-10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrnsteinUhlenbeck {
    /// The mean-reversion rate `θ` (> 0).
    pub theta: f64,
    /// The diffusion `σ`.
    pub sigma: f64,
}

impl OrnsteinUhlenbeck {
    /// `Var X(∞) = σ²/(2θ)`.
    pub fn stationary_variance(&self) -> f64 {
        self.sigma * self.sigma / (2.0 * self.theta)
    }
    /// The mean first-passage time from `x0` up to `b > x0` (Gardiner, *Stochastic
    /// Methods*, Eq. 5.5.22 for the OU potential):
    /// `T = (2/σ²) ∫_{x0}^{b} e^{θy²/σ²} ∫_{−∞}^{y} e^{−θz²/σ²} dz dy`, the inner integral
    /// `(σ/√θ)(√π/2) erfc(−y√θ/σ)` in closed form, the outer by composite Simpson on 2000
    /// intervals (relative error below 1e-12 for `b − x0` up to a few `σ/√θ`).
    pub fn mean_first_passage(&self, x0: f64, b: f64) -> f64 {
        let (th, s) = (self.theta, self.sigma);
        let f = |y: f64| {
            (th * y * y / (s * s)).exp()
                * (s / th.sqrt())
                * (core::f64::consts::PI.sqrt() / 2.0)
                * crate::special::erfc(-y * th.sqrt() / s)
        };
        let n = 2000;
        let h = (b - x0) / n as f64;
        let inner: f64 = (1..n)
            .map(|k| if k % 2 == 1 { 4.0 } else { 2.0 } * f(x0 + k as f64 * h))
            .sum();
        2.0 / (s * s) * (f(x0) + inner + f(b)) * h / 3.0
    }
}

impl System<1> for OrnsteinUhlenbeck {
    type Coeffs = ();
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
        out[0] = -self.theta * x[0];
    }
}

impl StochasticSystem<1, 1> for OrnsteinUhlenbeck {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[0] = self.sigma;
    }
}

/// Brownian motion with drift, `dX = μ dt + σ dW` (SRA1 is exact on it), with the exact
/// [`exceedance_probability`](Self::exceedance_probability) of a level within a time by
/// the reflection principle.
///
/// ```
/// use geardyn::testing::{DriftedBrownian, SIEGMUND_BETA};
///
/// let bm = DriftedBrownian { mu: -1.0, sigma: 1.0 };
/// // above 4 within 1 s, watched every 1 ms: near one in a million
/// let p = bm.exceedance_probability(4.0 + SIEGMUND_BETA * 1e-3f64.sqrt(), 1.0);
/// assert!((p - 6.7126e-7).abs() < 1e-10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftedBrownian {
    /// The drift `μ`.
    pub mu: f64,
    /// The diffusion `σ` (> 0).
    pub sigma: f64,
}

impl DriftedBrownian {
    /// `P(max_{s ≤ t} X(s) > b)` from `X(0) = 0`, `b > 0`, for a continuously watched
    /// path (reflection principle; Borodin & Salminen, *Handbook of Brownian Motion*,
    /// 1.1.4): `Φ((μt − b)/(σ√t)) + e^{2μb/σ²} Φ((−b − μt)/(σ√t))`. Watched at steps `h`,
    /// use the level `b + β σ √h` ([`SIEGMUND_BETA`]).
    pub fn exceedance_probability(&self, b: f64, t: f64) -> f64 {
        use crate::special::normal_cdf;
        let (m, s) = (self.mu, self.sigma);
        normal_cdf((m * t - b) / (s * t.sqrt()))
            + (2.0 * m * b / (s * s)).exp() * normal_cdf((-b - m * t) / (s * t.sqrt()))
    }
}

impl System<1> for DriftedBrownian {
    type Coeffs = ();
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
        out[0] = self.mu;
    }
}

impl StochasticSystem<1, 1> for DriftedBrownian {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[0] = self.sigma;
    }
}
