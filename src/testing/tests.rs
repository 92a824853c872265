//! The exact answers of the reference problems checked against their equations: each
//! closed form satisfies its ODE, SDE or Fokker–Planck equation to rounding (central
//! differences), and independent closed forms agree.

use nalgebra::SMatrix;

use super::*;
use crate::integrate::Rk4;
use crate::mesh::SquareWave;
use crate::system::{Calculus, State, StochasticSystem, System};

/// Central difference of `f` at `t` with step `h`.
fn diff<F: Fn(f64) -> State<N>, const N: usize>(f: F, t: f64, h: f64) -> State<N> {
    (f(t + h) - f(t - h)) / (2.0 * h)
}

fn scalar_diff(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
    (f(t + h) - f(t - h)) / (2.0 * h)
}

fn drift<S: System<N>, const N: usize>(sys: &S, t: f64, x: State<N>) -> State<N> {
    let mut out = State::<N>::zeros();
    sys.drift_into(t, &x, &mut out);
    out
}

/// Simpson's rule on `[lo, hi]` with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> f64 {
    let h = (hi - lo) / n as f64;
    let mut s = f(lo) + f(hi);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(lo + i as f64 * h);
    }
    s * h / 3.0
}

fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * core::f64::consts::PI).sqrt()
}

#[test]
fn linear_oscillator_flow_solves_the_ode_in_every_damping_regime() {
    let x0 = State::<2>::new(1.0, 0.5);
    // underdamped, overdamped, critically damped, unstable
    for (c, k) in [(0.3, 4.0), (3.0, 2.0), (2.0, 1.0), (-0.4, 9.0)] {
        let osc = LinearOscillator::free(c, k);
        for tau in [-0.7, 0.0, 0.3, 1.9] {
            let d = diff(|s| osc.flow(x0, s), tau, 1e-5);
            let f = drift(&osc, tau, osc.flow(x0, tau));
            assert!((d - f).amax() < 1e-8, "c = {c}, k = {k}, τ = {tau}");
            // a flow: φ(τ) ∘ φ(0.4) = φ(τ + 0.4), and φ(−τ) inverts φ(τ)
            let two = osc.flow(osc.flow(x0, 0.4), tau);
            assert!((two - osc.flow(x0, tau + 0.4)).amax() < 1e-13);
            assert!((osc.flow(osc.flow(x0, tau), -tau) - x0).amax() < 1e-13);
        }
        assert_eq!(osc.flow(x0, 0.0), x0);
    }
}

#[test]
fn linear_oscillator_covariance_solves_the_lyapunov_equation() {
    let osc = LinearOscillator {
        c: 0.5,
        k: 2.0,
        sqrt_r: 0.7,
    };
    let a = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -osc.k, -osc.c);
    let q = SMatrix::<f64, 2, 2>::new(0.0, 0.0, 0.0, osc.sqrt_r * osc.sqrt_r);
    assert!(osc.covariance(0.0).amax() < 1e-15);
    for t in [0.2, 1.0, 3.0] {
        let h = 1e-5;
        let dp = (osc.covariance(t + h) - osc.covariance(t - h)) / (2.0 * h);
        let p = osc.covariance(t);
        assert!(
            (dp - (a * p + p * a.transpose() + q)).amax() < 1e-8,
            "t = {t}"
        );
    }
    // the stationary covariance is the fixed point, and the limit
    let ps = osc.stationary_covariance().unwrap();
    assert!((a * ps + ps * a.transpose() + q).amax() < 1e-15);
    assert!((osc.covariance(80.0) - ps).amax() < 1e-12);
    assert!(LinearOscillator::free(-0.1, 1.0)
        .stationary_covariance()
        .is_none());
}

#[test]
fn linear_oscillator_lyapunov_exponent_is_the_growth_rate_of_the_flow() {
    assert_eq!(LinearOscillator::free(0.3, 4.0).lyapunov_exponent(), -0.15);
    assert_eq!(LinearOscillator::free(-0.4, 9.0).lyapunov_exponent(), 0.2);
    // overdamped: eigenvalues −1 and −2
    let osc = LinearOscillator::free(3.0, 2.0);
    assert!((osc.lyapunov_exponent() + 1.0).abs() < 1e-15);
    let t = 30.0;
    let grown = osc.flow(State::<2>::new(1.0, 0.0), t).norm().ln() / t;
    assert!((grown - osc.lyapunov_exponent()).abs() < 0.05);
}

#[test]
fn piecewise_oscillator_exact_solution_matches_rk4_landing_on_the_switches() {
    let sys = PiecewiseOscillator {
        c: 0.3,
        k_hi: 9.0,
        k_lo: 4.0,
        period: 0.37,
        frac: 0.6,
    };
    let x0 = State::<2>::new(1.0, 0.5);
    let path = Rk4::new(1e-4).unwrap().solve(&sys, 0.0, x0, 2.0).unwrap();
    let last = *path.x.last().unwrap();
    assert!((last - sys.exact(x0, 2.0)).amax() < 1e-11);
    // inside a piece the exact solution solves the ODE
    for t in [0.1, 0.3, 0.5, 1.5] {
        let d = diff(|s| sys.exact(x0, s), t, 1e-6);
        assert!(
            (d - drift(&sys, t, sys.exact(x0, t))).amax() < 1e-6,
            "t = {t}"
        );
    }
    assert_eq!(sys.piece(0.0), (9.0, 0.6 * 0.37));
    assert_eq!(sys.piece(0.6 * 0.37), (4.0, 0.37));
}

#[test]
fn forced_piecewise_periodic_orbit_repeats_and_attracts_the_flow_from_rest() {
    let sys = PiecewiseOscillator {
        c: 0.3,
        k_hi: 9.0,
        k_lo: 4.0,
        period: 0.37,
        frac: 0.6,
    };
    let (b, f0) = (0.5, 2.0);
    let x = sys.periodic_orbit(b, f0).unwrap();
    // one period of the exact flow returns to it
    let back = sys.forced_exact(b, f0, x, sys.period);
    assert!((back - x).amax() < 1e-13, "{back} vs {x}");
    // the flow from rest decays onto it (e^{−c t/2} ≈ 1e-19 at t = 800 periods)
    let settled = sys.forced_exact(b, f0, State::<2>::zeros(), 800.0 * sys.period);
    assert!((settled - x).amax() < 1e-10);
    // the forced exact flow solves the ODE within a piece
    let f = |t: f64, y: State<2>| {
        let k = sys.piece(t).0;
        State::<2>::new(y[1], f0 - sys.c * y[1] - k * (y[0] - b))
    };
    for t in [0.1, 0.3] {
        let d = diff(|s| sys.forced_exact(b, f0, x, s), t, 1e-6);
        assert!((d - f(t, sys.forced_exact(b, f0, x, t))).amax() < 1e-6);
    }
}

#[test]
fn mathieu_floquet_exponent_matches_the_monodromy_of_the_chained_flows() {
    let (c, k_hi, k_lo, frac) = (0.05, 1.5, 0.5, 0.5);
    for period in [core::f64::consts::PI, 2.0] {
        let sys = Mathieu {
            c,
            k: SquareWave::new(k_hi, k_lo, period, frac).unwrap(),
        };
        let exact = Mathieu::floquet_exponent_of(c, k_hi, k_lo, period, frac);
        assert_eq!(sys.floquet_exponent().to_bits(), exact.to_bits());
        // the monodromy from the chained closed-form flows of the same oscillator
        let chained = PiecewiseOscillator {
            c,
            k_hi,
            k_lo,
            period,
            frac,
        };
        let m0 = chained.exact(State::<2>::new(1.0, 0.0), period);
        let m1 = chained.exact(State::<2>::new(0.0, 1.0), period);
        let m = SMatrix::<f64, 2, 2>::new(m0[0], m1[0], m0[1], m1[1]);
        let largest = m
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        assert!(
            (largest.ln() / period - exact).abs() < 1e-12,
            "T = {period}"
        );
    }
    // complex multipliers: the exponent is −c/2
    let outside = Mathieu::floquet_exponent_of(c, k_hi, k_lo, 2.0, frac);
    assert!((outside + 0.5 * c).abs() < 1e-12);
}

#[test]
fn forced_oscillator_steady_state_solves_the_ode() {
    let sys = ForcedOscillator {
        c: 0.2,
        k: 1.0,
        f: 0.5,
        w: 1.3,
    };
    for t in [0.0, 0.7, 2.5] {
        let d = diff(|s| sys.steady(s), t, 1e-5);
        assert!((d - drift(&sys, t, sys.steady(t))).amax() < 1e-9, "t = {t}");
    }
}

#[test]
fn harmonic_and_cubic_exact_solutions_solve_their_odes() {
    let x0 = State::<2>::new(1.0, 0.0);
    for t in [0.0, 1.0, 4.0] {
        let h = HarmonicOscillator.exact(x0, t);
        let via_flow = LinearOscillator::free(0.0, 1.0).flow(x0, t);
        assert!((h - via_flow).amax() < 1e-14);
        let d = diff(|s| HarmonicOscillator.exact(x0, s), t, 1e-5);
        assert!((d - drift(&HarmonicOscillator, t, h)).amax() < 1e-9);

        let y0 = State::<2>::new(0.5, -1.0);
        let d = diff(|s| Cubic.exact(0.3, y0, s), t, 1e-4);
        assert!((d - drift(&Cubic, t, Cubic.exact(0.3, y0, t))).amax() < 1e-7);
        assert_eq!(Cubic.exact(0.3, y0, 0.3), y0);
    }
    let crossing = core::f64::consts::FRAC_PI_2;
    assert!(HarmonicOscillator.exact(x0, crossing)[0].abs() < 1e-15);
}

#[test]
fn blow_up_deterministic_solution_solves_the_ode() {
    let sys = BlowUp { s: 0.0 };
    for t in [0.0, 0.3, 0.45] {
        let d = scalar_diff(|s| sys.deterministic(2.0, s), t, 1e-6);
        let x = sys.deterministic(2.0, t);
        assert!((d - x * x).abs() < 1e-6 * x * x, "t = {t}");
    }
    assert_eq!(sys.blow_up_time(2.0), Some(0.5));
    assert_eq!(sys.blow_up_time(-1.0), None);
}

#[test]
fn additive_scalar_exact_solution_solves_the_sde_and_gives_its_moments() {
    let sys = AdditiveScalar {
        alpha: 0.1,
        beta: 0.05,
    };
    let (u0, w) = (1.0, 0.3);
    let mut b = SMatrix::<f64, 1, 1>::zeros();
    for t in [0.0, 0.5, 2.0] {
        let u = sys.exact(u0, t, w);
        // additive noise: ∂u/∂t is the drift and ∂u/∂w the diffusion (no Itô term)
        let dt = scalar_diff(|s| sys.exact(u0, s, w), t.max(1e-5), 1e-6);
        let f = drift(
            &sys,
            t.max(1e-5),
            State::<1>::new(sys.exact(u0, t.max(1e-5), w)),
        );
        assert!((dt - f[0]).abs() < 1e-8, "t = {t}");
        let dw = scalar_diff(|v| sys.exact(u0, t, v), w, 1e-4);
        sys.diffusion(t, &sys.coeffs(t), &State::<1>::new(u), &mut b);
        assert!((dw - b[(0, 0)]).abs() < 1e-12);
        // Gaussian in w: the mean at w = 0, the variance (∂u/∂w)² t
        assert!((sys.mean(u0, t) - sys.exact(u0, t, 0.0)).abs() < 1e-15);
        assert!((sys.variance(t) - b[(0, 0)] * b[(0, 0)] * t).abs() < 1e-15);
    }
}

#[test]
fn gaussian_diffusion_and_correlated_brownian_moments() {
    let g = GaussianDiffusion {
        lambda: 2.0,
        sigma: 0.5,
    };
    assert_eq!(g.mean(1.0, 3.0), 7.0);
    assert_eq!(g.variance(4.0), 1.0);
    let sys = CorrelatedBrownian {
        lambda: 0.3,
        sigma: 0.7,
    };
    let mut b = SMatrix::<f64, 2, 2>::zeros();
    sys.diffusion(0.0, &(), &State::<2>::zeros(), &mut b);
    let t = 1.7;
    assert!((sys.covariance(t) - b * b.transpose() * t).amax() < 1e-15);
    let x0 = State::<2>::new(1.0, -1.0);
    assert!((sys.mean(x0, t) - (x0 + drift(&sys, 0.0, x0) * t)).amax() < 1e-15);
}

#[test]
fn gbm_exact_solution_satisfies_the_ito_formula_and_integrates_to_its_moments() {
    for calculus in [Calculus::Ito, Calculus::Stratonovich] {
        let sys = Gbm {
            a: 0.1,
            s: 0.5,
            calculus,
            exact: false,
        };
        let (x0, t, w) = (1.0, 1.0, 0.4);
        let x = sys.exact_solution(x0, t, w);
        // Itô: ∂X/∂t + ½ ∂²X/∂w² is the Itô drift a' X, ∂X/∂w = s X
        let dt = scalar_diff(|s| sys.exact_solution(x0, s, w), t, 1e-5);
        let h = 1e-4;
        let dww = (sys.exact_solution(x0, t, w + h) - 2.0 * x + sys.exact_solution(x0, t, w - h))
            / (h * h);
        assert!(
            (dt + 0.5 * dww - sys.ito_rate() * x).abs() < 1e-6,
            "{calculus:?}"
        );
        let dw = scalar_diff(|v| sys.exact_solution(x0, t, v), w, 1e-5);
        assert!((dw - sys.s * x).abs() < 1e-9);
        // the moments are the Gaussian integrals of the exact solution, W(t) = √t z
        let m1 = simpson(
            |z| sys.exact_solution(x0, t, t.sqrt() * z) * normal_pdf(z),
            -12.0,
            12.0,
            4000,
        );
        let m2 = simpson(
            |z| sys.exact_solution(x0, t, t.sqrt() * z).powi(2) * normal_pdf(z),
            -12.0,
            12.0,
            4000,
        );
        assert!((m1 / sys.mean(x0, t) - 1.0).abs() < 1e-10, "{calculus:?}");
        assert!((m2 / sys.second_moment(x0, t) - 1.0).abs() < 1e-10);
    }
}

#[test]
fn gbm_exact_milstein_term_equals_the_finite_difference() {
    let fd = Gbm {
        a: 0.1,
        s: 0.5,
        calculus: Calculus::Ito,
        exact: false,
    };
    let exact = Gbm { exact: true, ..fd };
    let x = State::<1>::new(1.3);
    let mut b = SMatrix::<f64, 1, 1>::zeros();
    fd.diffusion(0.0, &(), &x, &mut b);
    let (mut m_fd, mut m_ex) = (SMatrix::<f64, 1, 1>::zeros(), SMatrix::<f64, 1, 1>::zeros());
    fd.milstein_term(0.0, &(), &x, &b, &mut m_fd);
    exact.milstein_term(0.0, &(), &x, &b, &mut m_ex);
    assert!((m_fd[(0, 0)] - m_ex[(0, 0)]).abs() < 1e-8 * m_ex[(0, 0)]);
}

#[test]
fn stationary_densities_solve_the_stationary_fokker_planck_equation() {
    // for ẍ + c ẋ + F(x) = √r ξ the weight w(x) has (ln w)' = −(2c/r) F(x), and the
    // drift's restoring force is F
    let dz = DeadZoneOscillator {
        c: 0.4,
        k: 2.0,
        b: 0.3,
        f0: 0.2,
        sqrt_r: 0.8,
    };
    let r = dz.sqrt_r * dz.sqrt_r;
    for x in [-1.2, -0.1, 0.2, 0.9] {
        let dlnw = scalar_diff(|y| dz.stationary_weight(y).ln(), x, 1e-6);
        let force = -drift(&dz, 0.0, State::<2>::new(x, 0.0))[1];
        assert!((dlnw + 2.0 * dz.c / r * force).abs() < 1e-7, "x = {x}");
    }
    assert!((dz.stationary_velocity_variance() - r / (2.0 * dz.c)).abs() < 1e-15);

    let duffing = Duffing {
        c: 0.5,
        k: 1.0,
        eps: 0.5,
        r: 1.0,
    };
    for x in [-2.0, 0.3, 1.5] {
        let dlnw = scalar_diff(|y| duffing.stationary_weight(y).ln(), x, 1e-6);
        let force = |y: f64| -drift(&duffing, 0.0, State::<2>::new(y, 0.0))[1];
        assert!((dlnw + 2.0 * duffing.c / duffing.r * force(x)).abs() < 1e-7);
        // the linearised stiffness is the slope of the restoring force
        let slope = scalar_diff(force, x, 1e-6);
        let lin = crate::system::Linearise::linearise(&duffing, 0.0, x, 0.0);
        assert!((lin.stiffness - slope).abs() < 1e-7);
        assert_eq!(lin.damping, duffing.c);
    }
    assert_eq!(duffing.stationary_velocity_variance(), 1.0);
}

#[test]
fn square_wave_oscillator_switches_every_half_period() {
    let sys = SquareWaveOscillator {
        period: 0.5,
        k_hi: 4.0,
        k_lo: 1.0,
    };
    let switches: Vec<f64> = sys.discontinuities(0.0, 1.1).collect();
    assert_eq!(switches, vec![0.25, 0.5, 0.75, 1.0]);
    assert_eq!(sys.coeffs(0.0).0, 4.0);
    assert_eq!(sys.coeffs(0.25).0, 1.0);
    assert_eq!(sys.coeffs(0.5).0, 4.0);
}

#[test]
fn ornstein_uhlenbeck_variance_and_mean_first_passage_solve_their_equations() {
    let ou = OrnsteinUhlenbeck {
        theta: 1.3,
        sigma: 0.8,
    };
    // the stationary Lyapunov equation −2θ V + σ² = 0, from the drift and diffusion
    let mut b = SMatrix::<f64, 1, 1>::zeros();
    ou.diffusion(0.0, &(), &State::<1>::zeros(), &mut b);
    let a = drift(&ou, 0.0, State::<1>::new(1.0))[0];
    let v = ou.stationary_variance();
    assert!((2.0 * a * v + b[(0, 0)] * b[(0, 0)]).abs() < 1e-15);
    // T(x0) to the level b solves (σ²/2) T'' − θ x0 T' = −1 with T(b) = 0
    let level = 0.9;
    let t = |x0: f64| ou.mean_first_passage(x0, level);
    assert_eq!(t(level), 0.0);
    for x0 in [-0.5, 0.0, 0.4] {
        let h = 1e-3;
        let d1 = (t(x0 + h) - t(x0 - h)) / (2.0 * h);
        let d2 = (t(x0 + h) - 2.0 * t(x0) + t(x0 - h)) / (h * h);
        let residual = 0.5 * ou.sigma * ou.sigma * d2 - ou.theta * x0 * d1 + 1.0;
        assert!(residual.abs() < 1e-5, "x0 {x0}: residual {residual}");
    }
    // the published value for θ = 1, σ = √2, from 0 to 1 (the integral to 30 digits)
    let unit = OrnsteinUhlenbeck {
        theta: 1.0,
        sigma: std::f64::consts::SQRT_2,
    };
    assert!((unit.mean_first_passage(0.0, 1.0) - 2.093_406_649_678_32).abs() < 1e-10);
}

#[test]
fn drifted_brownian_exceedance_is_the_integral_of_the_inverse_gaussian_density() {
    let bm = DriftedBrownian {
        mu: -0.7,
        sigma: 1.4,
    };
    let (m, s, b) = (bm.mu, bm.sigma, 1.5);
    // the first-passage density b/(σ√(2π t³)) exp(−(b − μt)²/(2σ²t)) is its derivative
    let density = |t: f64| {
        b / (s * (2.0 * std::f64::consts::PI * t * t * t).sqrt())
            * (-(b - m * t).powi(2) / (2.0 * s * s * t)).exp()
    };
    for t in [0.3, 1.0, 4.0] {
        let h = 1e-4;
        let d =
            (bm.exceedance_probability(b, t + h) - bm.exceedance_probability(b, t - h)) / (2.0 * h);
        assert!((d - density(t)).abs() < 1e-7 * density(t).max(1.0), "t {t}");
    }
    // without drift, twice the tail of N(0, σ² t) (the reflection principle)
    let free = DriftedBrownian { mu: 0.0, sigma: s };
    let p = free.exceedance_probability(b, 2.0);
    let tail = 2.0 * crate::special::normal_cdf(-b / (s * 2.0f64.sqrt()));
    assert!((p - tail).abs() < 1e-15);
    // the watched probability of the splitting test, near one in a million
    let unit = DriftedBrownian {
        mu: -1.0,
        sigma: 1.0,
    };
    let watched = unit.exceedance_probability(4.0 + SIEGMUND_BETA * 1e-3f64.sqrt(), 1.0);
    assert!((watched - 6.7126e-7).abs() < 1e-10, "{watched}");
}
