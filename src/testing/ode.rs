//! Deterministic reference problems (and [`LinearOscillator`], which also takes additive
//! noise): closed-form flows, steady states, Floquet and Lyapunov exponents.

use nalgebra::SMatrix;

use crate::mesh::{MeshStiffness, SquareWave};
use crate::system::{NoiseKind, State, StochasticSystem, System};

/// `ẍ + c ẋ + k x = √r ξ` (`sqrt_r = 0`: the free damped oscillator). Observables `x`,
/// `v`.
///
/// Exact answers: the noise-free flow [`flow`](Self::flow) (any damping), the covariance
/// from rest [`covariance`](Self::covariance) (Van Loan), the stationary covariance
/// `diag(r/(2ck), r/(2c))` and the Lyapunov exponent (largest real part of the
/// eigenvalues, `−c/2` when underdamped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOscillator {
    /// Damping `c`.
    pub c: f64,
    /// Stiffness `k`.
    pub k: f64,
    /// Noise amplitude `√r` (`r` the intensity of `ξ`).
    pub sqrt_r: f64,
}

impl LinearOscillator {
    /// The free oscillator `ẍ + c ẋ + k x = 0`.
    pub const fn free(c: f64, k: f64) -> Self {
        Self { c, k, sqrt_r: 0.0 }
    }

    /// The exact noise-free flow of `x` over a time `tau` (either sign): with `s = c/2`,
    /// `x(τ) = e^{−sτ} (a cos ωτ + b sin ωτ)`, `ω = √(k − s²)`, `a = x0`,
    /// `b = (v0 + s a)/ω` when underdamped; `cosh`/`sinh` when overdamped, `(1, τ)` when
    /// critically damped.
    pub fn flow(&self, x: State<2>, tau: f64) -> State<2> {
        let s = 0.5 * self.c;
        let d = self.k - s * s;
        if d > 0.0 {
            let w = d.sqrt();
            let a = x[0];
            let b = (x[1] + s * a) / w;
            let e = (-s * tau).exp();
            let (sn, cs) = (w * tau).sin_cos();
            return State::<2>::new(
                e * (a * cs + b * sn),
                e * ((-s * a + w * b) * cs + (-s * b - w * a) * sn),
            );
        }
        let m = expm(self.k, self.c, tau);
        State::<2>::new(
            m[0][0] * x[0] + m[0][1] * x[1],
            m[1][0] * x[0] + m[1][1] * x[1],
        )
    }

    /// The exact covariance of `(x, v)` at `t` from a deterministic start,
    /// `P(t) = ∫₀ᵗ e^{As} BBᵀ e^{Aᵀs} ds`, `A = [[0, 1], [−k, −c]]`, `B = (0, √r)ᵀ`, by
    /// Van Loan's matrix exponential (C. F. Van Loan, IEEE Trans. Automat. Control 23,
    /// 1978). The mean is [`flow`](Self::flow) of the start.
    pub fn covariance(&self, t: f64) -> SMatrix<f64, 2, 2> {
        let a = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.k, -self.c);
        let q = SMatrix::<f64, 2, 2>::new(0.0, 0.0, 0.0, self.sqrt_r * self.sqrt_r);
        let mut big = SMatrix::<f64, 4, 4>::zeros();
        big.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-a * t));
        big.fixed_view_mut::<2, 2>(0, 2).copy_from(&(q * t));
        big.fixed_view_mut::<2, 2>(2, 2)
            .copy_from(&(a.transpose() * t));
        let e = big.exp();
        let f12 = e.fixed_view::<2, 2>(0, 2).into_owned();
        let f22 = e.fixed_view::<2, 2>(2, 2).into_owned();
        f22.transpose() * f12
    }

    /// The stationary covariance `diag(r/(2ck), r/(2c))` (`x` and `v` uncorrelated), or
    /// `None` unless `c > 0` and `k > 0` (no stationary state).
    pub fn stationary_covariance(&self) -> Option<SMatrix<f64, 2, 2>> {
        if !(self.c > 0.0 && self.k > 0.0) {
            return None;
        }
        let r = self.sqrt_r * self.sqrt_r;
        Some(SMatrix::<f64, 2, 2>::new(
            r / (2.0 * self.c * self.k),
            0.0,
            0.0,
            r / (2.0 * self.c),
        ))
    }

    /// The largest Lyapunov exponent of the noise-free oscillator: the largest real part
    /// of the eigenvalues `−c/2 ± √(c²/4 − k)` (`−c/2` when underdamped).
    pub fn lyapunov_exponent(&self) -> f64 {
        let s = 0.5 * self.c;
        let d = s * s - self.k;
        if d > 0.0 {
            -s + d.sqrt()
        } else {
            -s
        }
    }
}

impl System<2> for LinearOscillator {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    #[inline]
    fn coeffs(&self, _t: f64) {}
    #[inline]
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -self.c * x[1] - self.k * x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl StochasticSystem<2, 1> for LinearOscillator {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    #[inline]
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<2>, out: &mut SMatrix<f64, 2, 1>) {
        out[(0, 0)] = 0.0;
        out[(1, 0)] = self.sqrt_r;
    }
}

impl crate::system::Linearise for LinearOscillator {
    fn intensity(&self) -> f64 {
        self.sqrt_r * self.sqrt_r
    }
    fn linearise(&self, _t: f64, _x: f64, _v: f64) -> crate::system::Linearisation {
        crate::system::Linearisation {
            damping: self.c,
            stiffness: self.k,
        }
    }
}

/// `ẍ + c ẋ + k(t) x = 0`, `k = k_hi` for the first `frac` of each `period` (from
/// `t = 0`), `k_lo` after: a linear oscillator whose stiffness jumps, solved exactly by
/// chaining [`LinearOscillator::flow`] between the switches ([`exact`](Self::exact)).
/// The integrators must land on the switches to keep their order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiecewiseOscillator {
    /// Damping `c`.
    pub c: f64,
    /// Stiffness on the first part of each period.
    pub k_hi: f64,
    /// Stiffness on the rest.
    pub k_lo: f64,
    /// Period.
    pub period: f64,
    /// Fraction of the period at `k_hi`, in `(0, 1)`.
    pub frac: f64,
}

impl PiecewiseOscillator {
    /// Stiffness at `t` (right-continuous) and the next switch strictly after `t`.
    #[inline]
    pub fn piece(&self, t: f64) -> (f64, f64) {
        let p = self.period;
        let mut n = (t / p).floor();
        if t < n * p {
            n -= 1.0;
        }
        if t >= (n + 1.0) * p {
            n += 1.0;
        }
        let mid = n * p + self.frac * p;
        if t < mid {
            (self.k_hi, mid)
        } else {
            (self.k_lo, (n + 1.0) * p)
        }
    }

    /// Exact solution at `t1 ≥ 0` from `(0, x0)`, chaining the closed form between
    /// switches.
    pub fn exact(&self, x0: State<2>, t1: f64) -> State<2> {
        let (mut t, mut x) = (0.0, x0);
        while t < t1 {
            let (k, s) = self.piece(t);
            let end = s.min(t1);
            x = LinearOscillator::free(self.c, k).flow(x, end - t);
            t = end;
        }
        x
    }

    /// Exact solution at `t1 ≥ 0` from `(0, x0)` of the same oscillator with a constant
    /// load and an offset, `ẍ + c ẋ + k(t) (x − b) = f0` (a gear pair in contact, `b` the
    /// backlash half-gap): on each piece the flow about the piece's equilibrium
    /// `b + f0/k`, chained between the switches.
    pub fn forced_exact(&self, b: f64, f0: f64, x0: State<2>, t1: f64) -> State<2> {
        let (mut t, mut x) = (0.0, x0);
        while t < t1 {
            let (k, s) = self.piece(t);
            let end = s.min(t1);
            let eq = State::<2>::new(b + f0 / k, 0.0);
            x = eq + LinearOscillator::free(self.c, k).flow(x - eq, end - t);
            t = end;
        }
        x
    }

    /// The state at `t = 0` (a multiple of the period) of the periodic orbit of
    /// [`forced_exact`](Self::forced_exact): `x(0) = (I − Φ)⁻¹ p`, with `Φ` the monodromy
    /// matrix (the unforced flow over one period, a product of the closed-form flows of
    /// the pieces) and `p` the forced response over one period from rest. `None` if
    /// `I − Φ` is singular (a Floquet multiplier at 1).
    ///
    /// ```
    /// use geardyn::testing::PiecewiseOscillator;
    ///
    /// let osc = PiecewiseOscillator { c: 0.3, k_hi: 9.0, k_lo: 4.0, period: 0.37, frac: 0.6 };
    /// let x = osc.periodic_orbit(0.5, 2.0).unwrap();
    /// assert!((osc.forced_exact(0.5, 2.0, x, osc.period) - x).amax() < 1e-13);
    /// ```
    pub fn periodic_orbit(&self, b: f64, f0: f64) -> Option<State<2>> {
        let col0 = self.exact(State::<2>::new(1.0, 0.0), self.period);
        let col1 = self.exact(State::<2>::new(0.0, 1.0), self.period);
        let phi = SMatrix::<f64, 2, 2>::from_columns(&[col0, col1]);
        let p = self.forced_exact(b, f0, State::<2>::zeros(), self.period);
        (SMatrix::<f64, 2, 2>::identity() - phi).lu().solve(&p)
    }
}

impl System<2> for PiecewiseOscillator {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    #[inline]
    fn coeffs(&self, t: f64) -> f64 {
        self.piece(t).0
    }
    #[inline]
    fn drift(&self, _t: f64, k: &f64, x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -self.c * x[1] - k * x[0];
    }
    #[inline]
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        Some(self.piece(t).1)
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

/// `ẍ + c ẋ + k g(x) = f0 + f1 cos Ωt`, dead zone `g(x) = x − clamp(x, −b, b)`: a forced
/// oscillator with a backlash gap (the Wen–Yang restoring force with constant stiffness).
/// The drift has kinks at `|x| = b` and no closed form; at `b = 0` it is the linear
/// forced oscillator. Used for event location and the order across kinks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedDeadZone {
    /// Damping `c`.
    pub c: f64,
    /// Stiffness `k`.
    pub k: f64,
    /// Half-gap `b ≥ 0`.
    pub b: f64,
    /// Mean load `f0`.
    pub f0: f64,
    /// Load amplitude `f1`.
    pub f1: f64,
    /// Load frequency `Ω`.
    pub omega: f64,
}

impl System<2> for ForcedDeadZone {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, t: f64) -> f64 {
        self.f0 + self.f1 * (self.omega * t).cos()
    }
    fn drift(&self, _t: f64, f: &f64, x: &State<2>, out: &mut State<2>) {
        let g = x[0] - x[0].clamp(-self.b, self.b);
        out[0] = x[1];
        out[1] = f - self.c * x[1] - self.k * g;
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

/// `ẋ0 = 1`, `ẋ1 = t³`: a quadrature that RK4 integrates exactly (up to rounding), see
/// [`exact`](Self::exact).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cubic;

impl Cubic {
    /// The exact solution at `t` from `(t0, x0)`: `x0 + (t − t0, (t⁴ − t0⁴)/4)`.
    pub fn exact(&self, t0: f64, x0: State<2>, t: f64) -> State<2> {
        State::<2>::new(x0[0] + (t - t0), x0[1] + 0.25 * (t.powi(4) - t0.powi(4)))
    }
}

impl System<2> for Cubic {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["t", "t4/4"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, t: f64, _c: &(), _x: &State<2>, out: &mut State<2>) {
        out[0] = 1.0;
        out[1] = t * t * t;
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

/// `ẍ = −x` whose drift turns NaN for `t > t_bad`: the integrators must stop with an
/// error naming the time, never return a non-finite state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoesNan {
    /// The time after which the drift is NaN.
    pub t_bad: f64,
}

impl System<2> for GoesNan {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = if t > self.t_bad { f64::NAN } else { -x[0] };
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

/// `ẍ + c ẋ + k x = F cos Ωt`: the steady state [`steady`](Self::steady) is the periodic
/// orbit every solution approaches (`c > 0`), the fixed point of its stroboscopic map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedOscillator {
    /// Damping `c`.
    pub c: f64,
    /// Stiffness `k`.
    pub k: f64,
    /// Force amplitude `F`.
    pub f: f64,
    /// Forcing frequency `Ω`.
    pub w: f64,
}

impl ForcedOscillator {
    /// The steady-state (periodic) solution at `t`: `x = A cos(Ωt − φ)`,
    /// `A = F/|k − Ω² + i cΩ|`, `φ = arg(k − Ω² + i cΩ)`.
    pub fn steady(&self, t: f64) -> State<2> {
        let re = self.k - self.w * self.w;
        let im = self.c * self.w;
        let a = self.f / (re * re + im * im).sqrt();
        let phi = im.atan2(re);
        State::<2>::new(
            a * (self.w * t - phi).cos(),
            -a * self.w * (self.w * t - phi).sin(),
        )
    }
}

impl System<2> for ForcedOscillator {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, t: f64) -> f64 {
        self.f * (self.w * t).cos()
    }
    fn drift(&self, _t: f64, load: &f64, x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = load - self.c * x[1] - self.k * x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

/// `ẍ + c ẋ + k(t) x = 0` with a square-wave `k` (the Meissner form of the Mathieu
/// equation, and the thesis's mesh stiffness, Eq. 2.18): its Floquet exponent
/// [`floquet_exponent`](Self::floquet_exponent) from the exact monodromy matrix is the
/// largest Lyapunov exponent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mathieu {
    /// Damping `c`.
    pub c: f64,
    /// The square-wave stiffness.
    pub k: SquareWave,
}

impl Mathieu {
    /// The largest Floquet exponent `ln|μ|/T` of this oscillator, `μ` the largest
    /// multiplier of its monodromy matrix (see
    /// [`floquet_exponent_of`](Self::floquet_exponent_of)).
    pub fn floquet_exponent(&self) -> f64 {
        Self::floquet_exponent_of(
            self.c,
            self.k.double_tooth(),
            self.k.single_tooth(),
            self.k.period(),
            self.k.double_fraction(),
        )
    }

    /// The largest Floquet exponent of `ẍ + c ẋ + k(t) x = 0`, `k = k_hi` for the first
    /// `frac` of each `period` and `k_lo` after: `ln|μ|/period` with `μ` the largest
    /// eigenvalue of the monodromy `M = e^{A_lo (1−f)T} e^{A_hi f T}` (each factor in
    /// closed form). Complex multipliers give `ln √det M / T = −c/2`.
    pub fn floquet_exponent_of(c: f64, k_hi: f64, k_lo: f64, period: f64, frac: f64) -> f64 {
        let m = matmul(
            expm(k_lo, c, (1.0 - frac) * period),
            expm(k_hi, c, frac * period),
        );
        let tr = m[0][0] + m[1][1];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let disc = 0.25 * tr * tr - det;
        let modulus = if disc >= 0.0 {
            (0.5 * tr).abs() + disc.sqrt()
        } else {
            det.sqrt()
        };
        modulus.ln() / period
    }
}

impl System<2> for Mathieu {
    type Coeffs = f64;
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, t: f64) -> f64 {
        self.k.stiffness(t)
    }
    fn drift(&self, _t: f64, k: &f64, x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -self.c * x[1] - k * x[0];
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.k.next_switch(t)
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

/// `exp(A τ)` for `A = [[0, 1], [−k, −c]]`, in closed form (any damping).
fn expm(k: f64, c: f64, tau: f64) -> [[f64; 2]; 2] {
    let s = 0.5 * c;
    let d = k - s * s;
    // exp(Aτ) = e^{−sτ} [C I + S (A + s I)], C = cos/cosh, S = sin/ω or sinh/ω
    let (cc, ss) = if d > 0.0 {
        let w = d.sqrt();
        ((w * tau).cos(), (w * tau).sin() / w)
    } else if d < 0.0 {
        let w = (-d).sqrt();
        ((w * tau).cosh(), (w * tau).sinh() / w)
    } else {
        (1.0, tau)
    };
    let e = (-s * tau).exp();
    // A + sI = [[s, 1], [−k, −c + s]]
    [
        [e * (cc + ss * s), e * ss],
        [e * (-ss * k), e * (cc + ss * (s - c))],
    ]
}

fn matmul(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut r = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    r
}

/// `ẍ = −x`: the unit harmonic oscillator, [`exact`](Self::exact)
/// `x = x0 cos t + v0 sin t`; from `(1, 0)` its `x = 0` crossings are at `π/2 + nπ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HarmonicOscillator;

impl HarmonicOscillator {
    /// The exact state at `t` from `x0` at time 0.
    pub fn exact(&self, x0: State<2>, t: f64) -> State<2> {
        let (sn, cs) = t.sin_cos();
        State::<2>::new(x0[0] * cs + x0[1] * sn, -x0[0] * sn + x0[1] * cs)
    }
}

impl System<2> for HarmonicOscillator {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

/// `dx = x² dt + s dW`: without noise `x = x0/(1 − x0 t)` blows up at `t = 1/x0`
/// ([`deterministic`](Self::deterministic), [`blow_up_time`](Self::blow_up_time)); the
/// solvers must report the non-finite state, not return it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlowUp {
    /// Noise amplitude `s`.
    pub s: f64,
}

impl BlowUp {
    /// The noise-free solution `x0/(1 − x0 t)` (for `t < 1/x0` when `x0 > 0`).
    pub fn deterministic(&self, x0: f64, t: f64) -> f64 {
        x0 / (1.0 - x0 * t)
    }
    /// The noise-free blow-up time `1/x0`, or `None` unless `x0 > 0`.
    pub fn blow_up_time(&self, x0: f64) -> Option<f64> {
        (x0 > 0.0).then(|| 1.0 / x0)
    }
}

impl System<1> for BlowUp {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
        out[0] = x[0] * x[0];
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for BlowUp {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.s;
    }
}
