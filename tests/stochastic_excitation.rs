//! Stochastic excitations against exact results: sampled noise and its white-noise limit,
//! the literal and the consistent stochastic driving speed of Chapter 3, the Gaussian
//! diffusion load, parametric noise in the Itô and the Stratonovich readings, random
//! parameters, the white-noise conventions, and the constructors' errors.
//!
//! Every Monte Carlo check has a fixed seed and a tolerance in standard errors (SE) of its
//! estimate, and is shown to be able to fail: each statistical check also computes the
//! z-score against a deliberately wrong expectation (10 % off) and asserts that it would
//! have been rejected. Run with `--nocapture` to see the numbers; the comments quote them.

mod common;

use core::f64::consts::{PI, TAU};
use geardyn::ConfigError;

use geardyn::ensemble::{path_rng, Ensemble, EnsembleConfig};
use geardyn::excitation::{
    Constant, DiffusionLoad, Hold, LiteralStochasticSpeed, PinionDrive, RandomParameter,
    SampledNoise, Signal, Sum, WhiteNoise,
};
use geardyn::integrate::sde::{solve_on_path, BrownianPath, Milstein, Sra1, StochasticHeun};
use geardyn::integrate::Rk4;
use geardyn::mesh::{Backlash, ContactDamping, SquareWave, ViscousDamping};
use geardyn::system::{
    Calculus, DiffusionLoaded, Family, FrictionPair, KinematicPinion, LoadInput, NoiseKind,
    ParametricNoise, State, StochasticSpeedPair, StochasticSystem, SystemFamily, WenYang,
};
use geardyn::Error;
use geardyn_thesis::values;
use nalgebra::{Matrix2, Matrix3, Matrix4, Vector2, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// Tolerance of every Monte Carlo check, in standard errors.
const TOL: f64 = 4.0;

/// Streaming mean and unbiased variance.
#[derive(Debug, Default, Clone, Copy)]
struct Acc {
    n: u64,
    sum: f64,
    sum_sq: f64,
}

impl Acc {
    fn push(&mut self, x: f64) {
        self.n += 1;
        self.sum += x;
        self.sum_sq += x * x;
    }
    fn of(xs: impl IntoIterator<Item = f64>) -> Self {
        let mut a = Self::default();
        for x in xs {
            a.push(x);
        }
        a
    }
    fn mean(&self) -> f64 {
        self.sum / self.n as f64
    }
    fn var(&self) -> f64 {
        let n = self.n as f64;
        (self.sum_sq - self.sum * self.sum / n) / (n - 1.0)
    }
    /// Standard error of the mean.
    fn se(&self) -> f64 {
        (self.var() / self.n as f64).sqrt()
    }
}

/// Sample variance of `xs` and its standard error `√((m4 − s⁴)/n)` (no normality assumed).
fn variance_with_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let dev2 = Acc::of(xs.iter().map(|x| (x - m) * (x - m)));
    (dev2.mean() * n / (n - 1.0), dev2.se())
}

/// `Var a − Var b` for paired samples (the same paths) and its standard error.
fn paired_variance_difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len() as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let d = Acc::of(
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - ma) * (x - ma) - (y - mb) * (y - mb)),
    );
    (d.mean() * n / (n - 1.0), d.se())
}

/// The z-score of `estimate ± se` against `expected`: asserts `|z| <= TOL`, and that the
/// deliberately wrong expectation `wrong` would have failed (`|z_wrong| > TOL`).
fn check(label: &str, estimate: f64, se: f64, expected: f64, wrong: f64) -> f64 {
    let z = (estimate - expected) / se;
    let z_wrong = (estimate - wrong) / se;
    eprintln!(
        "{label}: {estimate:.6e} ± {se:.2e} (SE), expected {expected:.6e}: z = {z:+.2}; \
         against {wrong:.4e}: z = {z_wrong:+.1}"
    );
    assert!(
        z.abs() <= TOL,
        "{label}: {estimate} ± {se} is {z:.2} SE from {expected}"
    );
    assert!(
        z_wrong.abs() > TOL,
        "{label}: a wrong expectation {wrong} would pass (z = {z_wrong:.2}); the test is too weak"
    );
    z
}

/// `f(0), …, f(n−1)` on all cores (each index has its own RNG stream, so the numbers do
/// not depend on the thread count).
fn par_map<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .clamp(1, n.max(1));
    let chunk = n.div_ceil(threads);
    std::thread::scope(|s| {
        let f = &f;
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                s.spawn(move || {
                    (t * chunk..((t + 1) * chunk).min(n))
                        .map(f)
                        .collect::<Vec<T>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker panicked"))
            .collect()
    })
}

/// The linear oscillator `ẍ + c ẋ + k x = f(t)`: a Wen–Yang pair without backlash and
/// with a constant stiffness.
fn oscillator<F: Signal>(k: f64, c: f64, load: F) -> WenYang<SquareWave, F> {
    WenYang::new(
        SquareWave::new(k, k, 1.0, 0.5).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(0.0).unwrap(),
        load,
    )
}

/// `x(t)` of `ẍ + c ẋ + k x = 0`, `x(0) = 1`, `ẋ(0) = 0` (under-damped).
fn damped_cosine(k: f64, c: f64, t: f64) -> f64 {
    let a = 0.5 * c;
    let w = (k - a * a).sqrt();
    (-a * t).exp() * ((w * t).cos() + a / w * (w * t).sin())
}

// ---------------------------------------------------------------------------------------
// 1. Sampled noise → white noise
// ---------------------------------------------------------------------------------------

/// The exact `Var x(K h)` of `ẍ + c ẋ + k x = u(t)` from rest, `u` a held signal of
/// independent samples of variance `s2` every `h` (zero-order hold or linear
/// interpolation): the discrete Lyapunov recursion with the exact transition over one
/// interval (Van Loan's block exponential).
fn held_variance(k: f64, c: f64, s2: f64, h: f64, intervals: usize, hold: Hold) -> f64 {
    match hold {
        Hold::ZeroOrder => {
            // exp([[A, B], [0, 0]] h) = [[Φ, Γ], [0, 1]], Γ = ∫₀ʰ e^{As} B ds
            let e = (Matrix3::new(0.0, 1.0, 0.0, -k, -c, 1.0, 0.0, 0.0, 0.0) * h).exp();
            let phi = Matrix2::new(e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]);
            let gamma = Vector2::new(e[(0, 2)], e[(1, 2)]);
            let q = gamma * gamma.transpose() * s2;
            let mut p = Matrix2::zeros();
            for _ in 0..intervals {
                p = phi * p * phi.transpose() + q;
            }
            p[(0, 0)]
        }
        Hold::Linear => {
            // Top right of exp([[A, B, 0], [0, 0, 1/h], [0, 0, 0]] h): Γ1 = ∫₀ʰ e^{A(h−τ)} B τ/h dτ,
            // so z_{j+1} = Φ z_j + (Γ0 − Γ1) u_j + Γ1 u_{j+1}; state (x, v, u_j).
            let m = Matrix4::new(
                0.0,
                1.0,
                0.0,
                0.0,
                -k,
                -c,
                1.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0 / h,
                0.0,
                0.0,
                0.0,
                0.0,
            );
            let e = (m * h).exp();
            let f = Matrix3::new(
                e[(0, 0)],
                e[(0, 1)],
                e[(0, 2)] - e[(0, 3)],
                e[(1, 0)],
                e[(1, 1)],
                e[(1, 2)] - e[(1, 3)],
                0.0,
                0.0,
                0.0,
            );
            let g = Vector3::new(e[(0, 3)], e[(1, 3)], 1.0);
            let q = g * g.transpose() * s2;
            let mut p = Matrix3::zeros();
            p[(2, 2)] = s2;
            for _ in 0..intervals {
                p = f * p * f.transpose() + q;
            }
            p[(0, 0)]
        }
    }
}

/// `ẍ + c ẋ + k x = ξ_h(t)` with `ξ_h` a [`SampledNoise`] of intensity `r = s² h`, driven
/// through RK4 (which lands on every sample time), for many independent realisations.
/// `Var x` at a late sample time `T ≈ 40` (`e^{−cT} ≈ 1e−7`, stationary) is compared
/// with the exact variance of the held input (`held_variance`) and with the white-noise
/// value `r/(2ck)`.
///
/// Measured (16 000 realisations each, seed 11; SE ≈ 1.1 % of the variance):
///
/// | hold | h | exact held | MC | z vs held | z vs white `r/(2ck)` = 1.25 |
/// |---|---|---|---|---|---|
/// | zero-order | π (half the period) | 1.0209 | 1.0068 | −1.24 | −21.4 |
/// | zero-order | 0.5 | 1.2243 | 1.2091 | −1.13 | −3.1 |
/// | zero-order | 0.05 | 1.2497 | 1.2362 | −0.97 | −0.99 |
/// | linear | π | 0.2550 | 0.2524 | −0.92 | −354 |
/// | linear | 0.5 | 1.2021 | 1.1838 | −1.38 | −5.0 |
/// | linear | 0.05 | 1.2495 | 1.2356 | −1.00 | −1.04 |
///
/// Linear interpolation behaves like the zero-order hold as `h → 0`; at a coarse `h` it
/// is far more biased (it low-passes the samples: 0.255 against 1.25 at `h = π`). A 10 %
/// error in any expected value gives |z| ≈ 10.
#[test]
fn sampled_noise_converges_to_white_noise() {
    let (k, c, r) = (1.0, 0.4, 1.0);
    let white = r / (2.0 * c * k);
    let paths = 16_000;
    for hold in [Hold::ZeroOrder, Hold::Linear] {
        let mut previous_bias = f64::INFINITY;
        for h in [PI, 0.5, 0.05] {
            let intervals = (40.0 / h).round() as usize;
            let t_end = intervals as f64 * h;
            let exact = held_variance(k, c, r / h, h, intervals, hold);
            let noise = WhiteNoise::from_intensity(r).unwrap();
            let rk4 = Rk4::new(h.min(0.1)).unwrap();
            let x: Vec<f64> = par_map(paths, |i| {
                let mut rng = path_rng(11, i as u64);
                let xi = SampledNoise::generate(noise, h, t_end, hold, &mut rng).unwrap();
                assert!((xi.equivalent_intensity() - r).abs() < 1e-12);
                let sys = oscillator(k, c, Sum(Constant::new(0.0).unwrap(), xi));
                rk4.solve_to_grid(&sys, State::<2>::zeros(), &[0.0, t_end])
                    .unwrap()[1][0]
            });
            // E x = 0 exactly, so E x² is the variance.
            let x2 = Acc::of(x.iter().map(|x| x * x));
            let label = format!("{hold:?} hold, h = {h:.4}: Var x vs the exact held value");
            check(&label, x2.mean(), x2.se(), exact, 1.1 * exact);
            let z_white = (x2.mean() - white) / x2.se();
            eprintln!("    white-noise value {white}: z = {z_white:+.2}");
            // The exact bias of the held input shrinks with h.
            let bias = (exact - white).abs();
            assert!(bias < previous_bias, "{hold:?}: bias {bias} at h = {h}");
            previous_bias = bias;
            if h < 0.1 {
                // h = period/126: indistinguishable from white noise.
                check(
                    &format!("{hold:?} hold, h = {h}: Var x vs white noise"),
                    x2.mean(),
                    x2.se(),
                    white,
                    1.1 * white,
                );
            } else if h == PI {
                // h = half the period: clearly biased.
                assert!(z_white < -10.0, "{hold:?}: z = {z_white} at h = π");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// 2. The literal stochastic speed of Eqs. 3.21–3.22
// ---------------------------------------------------------------------------------------

/// Eq. 3.22's finite difference of per-step samples `ξ1(t_i) ~ N(0, r1)` has variance
/// `2 r1 / Δt²`: it grows without bound as the step shrinks. Consecutive differences are
/// correlated (`ρ = −½`), so the mean of `n` squared differences has variance
/// `(2σ⁴ + 2·2(σ²/2)²)/n = 3σ⁴/n` (Gaussian), `σ² = 2 r1/Δt²`.
///
/// Measured (20 000 differences per step, SE 1.2 %): z = −0.79, +1.14, +0.02 at
/// Δt = 1e−3, 1e−4, 1e−5 s (variances 4.95e7, 5.07e9, 5.00e11 rad²/s⁴); a 10 % error
/// gives z = −9.0, −7.0, −8.1.
///
/// A speed-driven pair (Eq. 3.11) driven by the literal speed, solved accurately (RK4 of
/// step 1e−5 s, landing on every step of the drive), has a δ whose spread depends on the
/// drive's step: std δ(0.015 s) = 8.29e−6 m at Δt = 1e−4 s and 2.58e−6 m at Δt = 1e−5 s
/// (300 realisations; ratio 3.2 ≈ √10: the literal noise acts like an intensity `r1 Δt`),
/// 16 SE apart. The consistent form (`consistent_speed_form_converges`) gives ≈ 4e−3 m
/// whatever its step.
#[test]
fn literal_speed_acceleration_variance_grows_as_step_shrinks() {
    // Eqs. 3.21–3.22 use r1 = 25 as the variance of each step's sample.
    let r1 = values::CH3_SPEED_VARIANCE;
    let noise = WhiteNoise::from_intensity(r1).unwrap();
    let base = values::chapter3_speed(1.0).unwrap();
    let mut previous = 0.0;
    for (j, dt) in [1e-3, 1e-4, 1e-5].into_iter().enumerate() {
        let steps = 20_000;
        let t_end = steps as f64 * dt;
        let mut rng = path_rng(3, j as u64);
        let drive =
            LiteralStochasticSpeed::generate(base.clone(), noise, dt, t_end, &mut rng).unwrap();
        assert_eq!(drive.step(), dt);
        let xi = drive.samples();
        let mut d2 = Acc::default();
        // Steps 1.. (step 0 differences against ξ1(t_{−1}) = 0).
        for (i, pair) in xi.windows(2).take(steps - 1).enumerate() {
            // Mid-step, away from any rounding of the step index.
            let t = (i as f64 + 1.5) * dt;
            let m = drive.motion(t);
            assert!((m.speed - base.speed(t) - pair[1]).abs() <= 1e-12 * m.speed.abs());
            assert!((m.angle - base.angle(t) - r1.sqrt() * t).abs() <= 1e-12 * m.angle.abs());
            assert_eq!(drive.angle(t), m.angle);
            let d = m.acceleration - base.acceleration(t);
            let scale = m.acceleration.abs() + base.acceleration(t).abs();
            assert!((d - (pair[1] - pair[0]) / dt).abs() <= 1e-12 * scale);
            d2.push(d * d);
        }
        let sigma2 = 2.0 * r1 / (dt * dt);
        let se = sigma2 * (3.0 / d2.n as f64).sqrt();
        check(
            &format!("Var of the Eq. 3.22 noise at Δt = {dt:e}"),
            d2.mean(),
            se,
            sigma2,
            1.1 * sigma2,
        );
        assert!(
            d2.mean() > 50.0 * previous,
            "the variance must grow as Δt shrinks"
        );
        previous = d2.mean();
    }

    // The pair's response depends on Δt.
    let t_end = 0.015;
    let paths = 300;
    let spread = |dt: f64| -> (f64, f64, f64) {
        let deltas = par_map(paths, |i| {
            let mut rng = path_rng(21, i as u64);
            let drive =
                LiteralStochasticSpeed::generate(base.clone(), noise, dt, t_end, &mut rng).unwrap();
            let sys = values::chapter3(1.0).unwrap().with_drive(drive);
            let x = Rk4::new(dt.min(1e-5))
                .unwrap()
                .solve_to_grid(&sys, sys.rest_state(), &[0.0, t_end])
                .unwrap()[1];
            sys.relative(&sys.speed().motion(t_end), &x).0
        });
        let (var, se_var) = variance_with_se(&deltas);
        let std = var.sqrt();
        (
            std,
            se_var / (2.0 * std),
            Acc::of(deltas.iter().copied()).mean(),
        )
    };
    let (coarse, se_coarse, mean_coarse) = spread(1e-4);
    let (fine, se_fine, mean_fine) = spread(1e-5);
    let z = (coarse - fine) / se_coarse.hypot(se_fine);
    eprintln!(
        "literal speed: std δ = {coarse:.4e} ± {se_coarse:.1e} (Δt = 1e-4), {fine:.4e} ± \
         {se_fine:.1e} (Δt = 1e-5): {z:.1} SE apart, ratio {:.2}; mean δ {mean_coarse:.4e}, \
         {mean_fine:.4e}",
        coarse / fine
    );
    assert!(
        z > 10.0,
        "the literal form's spread must depend on Δt (z = {z})"
    );
    assert!(
        (2.5..4.0).contains(&(coarse / fine)),
        "ratio {}",
        coarse / fine
    );
}

/// `LiteralStochasticSpeed::time_at_angle` inverts the angle to adjacent floats: the
/// returned time reaches the target angle and the float before it does not (up to one
/// rounding of the angle), for 2000 targets over a few mesh periods from several starts.
#[test]
fn literal_speed_time_at_angle_is_the_first_float() {
    let noise = WhiteNoise::from_intensity(values::CH3_SPEED_VARIANCE).unwrap();
    let mut rng = path_rng(8, 0);
    let drive = LiteralStochasticSpeed::generate(
        values::chapter3_speed(1.0).unwrap(),
        noise,
        1e-5,
        0.05,
        &mut rng,
    )
    .unwrap();
    for k in 0..2000 {
        let t = k as f64 * 2.3e-5;
        let target = drive.angle(t) + 1e-4 + (k % 37) as f64 * 7.1e-3;
        let ts = drive.time_at_angle(t, target).unwrap();
        let slack = 2.0 * f64::EPSILON * target.abs();
        assert!(ts > t);
        assert!(drive.angle(ts) >= target - slack, "k = {k}");
        assert!(drive.angle(ts.next_down()) <= target + slack, "k = {k}");
        // Newton agrees with a plain bisection to a few ulp.
        let (mut lo, mut hi) = (t, t + 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if drive.angle(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(
            (ts - hi).abs() <= 8.0 * f64::EPSILON * hi,
            "k = {k}: {ts} vs {hi}"
        );
    }
    assert_eq!(drive.time_at_angle(0.01, drive.angle(0.01)), None);
}

// ---------------------------------------------------------------------------------------
// 3. The consistent stochastic speed
// ---------------------------------------------------------------------------------------

/// Eq. 3.27's `r1 = 25` and Eq. 3.23's `r2 = 2500` read as white-noise intensities (not
/// the presets' held reading, `r h`): a large speed noise, the harder convergence test.
const R1_AS_INTENSITY: f64 = values::CH3_SPEED_VARIANCE;
/// See [`R1_AS_INTENSITY`].
const R2_AS_INTENSITY: f64 = values::CH3_LOAD_VARIANCE;

fn chapter3_stochastic_speed(
) -> geardyn::system::LoadNoise<StochasticSpeedPair<SquareWave, geardyn::excitation::FourierSeries>>
{
    StochasticSpeedPair::new(
        values::chapter3(1.0).unwrap(),
        WhiteNoise::from_intensity(R1_AS_INTENSITY).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(R2_AS_INTENSITY).unwrap())
}

/// `StochasticSpeedPair` (state `(θp, θg, y)`, all noise additive) under SRA1.
///
/// Exact parts: `dθp = s(t) dt + √r1 dW1`, so `θp − θp,det` is `N(0, r1 t)`: checked at
/// three times for each step (measured |z| ≤ 1.4 throughout; a 10 % error in `r1 t` gives
/// |z| ≥ 7.8, a mean shifted by 10 % of the std |z| ≥ 13).
///
/// Convergence: the ensemble at h = 4e−5, 2e−5, 1e−5, 5e−6 s (16 000 paths, the same
/// seed — the engine draws the increments step by step, so different steps do not share
/// Brownian paths) gives std δ(0.015 s) = 4.843e−3, 4.066e−3, 3.973e−3, 3.951e−3 m
/// (SE 2.2–2.7e−5): the differences shrink and the two finest are 0.70 SE apart. On
/// common Brownian paths (1000 paths, one fine `BrownianPath` coarsened exactly) the
/// paired differences of Var δ are 6.4e−6 ± 8.0e−7, 8.3e−7 ± 2.2e−7, −2.7e−8 ± 6.8e−8 m²
/// and the pathwise RMS differences 2.33e−3, 5.66e−4, 2.23e−4 m.
#[test]
fn consistent_speed_form_converges() {
    let sys = chapter3_stochastic_speed();
    let speed = values::chapter3_speed(1.0).unwrap();
    let r1 = R1_AS_INTENSITY;
    let t_end = 0.015;
    let grid = [0.005, 0.01, t_end];
    let paths = 16_000;
    let mut stds = Vec::new();
    for h in [4e-5, 2e-5, 1e-5, 5e-6] {
        let config = EnsembleConfig::new(paths, 0.0, &grid, h).unwrap().seed(5);
        let speed = &speed;
        let result = Ensemble::new(&sys, Sra1, config)
            .initial_state(sys.inner().rest_state())
            .observable("theta_p_dev", move |t, x| x[0] - speed.angle(t))
            .observable("theta_p_dev2", move |t, x| (x[0] - speed.angle(t)).powi(2))
            .run()
            .unwrap();
        let stats = result.stats();
        let (dev, dev2) = (
            stats.observable("theta_p_dev").unwrap(),
            stats.observable("theta_p_dev2").unwrap(),
        );
        for (g, &t) in grid.iter().enumerate() {
            let m = stats.moments(dev, g);
            let scale = (r1 * t).sqrt();
            check(
                &format!("h = {h:e}, t = {t}: E θp − θp,det"),
                m.mean(),
                m.standard_error(),
                0.0,
                0.1 * scale,
            );
            let v = stats.moments(dev2, g);
            check(
                &format!("h = {h:e}, t = {t}: Var θp"),
                v.mean(),
                v.standard_error(),
                r1 * t,
                1.1 * r1 * t,
            );
        }
        let delta = stats.moments(0, grid.len() - 1);
        let std = delta.std();
        let se = std / (2.0 * (paths as f64 - 1.0)).sqrt();
        eprintln!("h = {h:e}: std δ({t_end}) = {std:.5e} ± {se:.1e}");
        stds.push((std, se));
    }
    let d1 = stds[0].0 - stds[1].0;
    let d3 = stds[2].0 - stds[3].0;
    let z_fine = d3 / stds[2].1.hypot(stds[3].1);
    eprintln!("std δ differences {d1:.3e} (4e-5 vs 2e-5), {d3:.3e} (1e-5 vs 5e-6): the two finest {z_fine:.2} SE apart");

    // Common Brownian paths: the differences between steps are discretisation errors.
    let fine = 5e-6;
    let steps = (t_end / fine).round() as usize;
    let common = 1000;
    let runs = par_map(common, |i| {
        let mut rng = path_rng(6, i as u64);
        let path = BrownianPath::<2>::sample(0.0, fine, steps, &mut rng).unwrap();
        [8usize, 4, 2, 1].map(|factor| {
            let tr = solve_on_path(&Sra1, &sys, sys.inner().rest_state(), &path, factor).unwrap();
            sys.inner()
                .relative(speed.speed(t_end), tr.x.last().unwrap())
                .0
        })
    });
    let column = |j: usize| runs.iter().map(|r| r[j]).collect::<Vec<f64>>();
    let delta: Vec<Vec<f64>> = (0..4).map(column).collect();
    let steps_label = ["4e-5", "2e-5", "1e-5", "5e-6"];
    let mut previous = (f64::INFINITY, f64::INFINITY);
    for j in 0..3 {
        let (dv, se) = paired_variance_difference(&delta[j], &delta[j + 1]);
        let rms = Acc::of(
            delta[j]
                .iter()
                .zip(&delta[j + 1])
                .map(|(p, q)| (p - q).powi(2)),
        )
        .mean()
        .sqrt();
        eprintln!(
            "common paths: Var δ({}) − Var δ({}) = {dv:.3e} ± {se:.1e}; RMS pathwise \
             difference {rms:.3e}",
            steps_label[j],
            steps_label[j + 1]
        );
        assert!(
            dv.abs() < previous.0,
            "paired variance differences must shrink"
        );
        assert!(rms < 0.7 * previous.1, "pathwise differences must shrink");
        previous = (dv.abs(), rms);
    }
    assert!(d3.abs() < d1.abs(), "differences must shrink");
    assert!(
        z_fine.abs() < 3.0,
        "the two finest steps disagree: {z_fine} SE"
    );
}

// ---------------------------------------------------------------------------------------
// 4. The Gaussian diffusion load
// ---------------------------------------------------------------------------------------

/// Mean of `x` for `ẍ + c ẋ + k x = m0 + λ t` from rest.
fn ramp_response(k: f64, c: f64, m0: f64, lambda: f64, t: f64) -> f64 {
    let a = 0.5 * c;
    let w = (k - a * a).sqrt();
    let xp0 = m0 / k - lambda * c / (k * k);
    let (ca, cb) = (-xp0, (-a * xp0 - lambda / k) / w);
    (m0 + lambda * t) / k - lambda * c / (k * k)
        + (-a * t).exp() * (ca * (w * t).cos() + cb * (w * t).sin())
}

/// `DiffusionLoaded`: `dΦ = λ dt + σ dW`, `Φ(0) ~ N(m0, s0²)` carried as state 2 of a
/// linear oscillator `ẍ + c ẋ + k x = Φ`. Exactly `E Φ = m0 + λ t`, `Var Φ = s0² + σ² t`,
/// and `E x` solves the oscillator forced by `m0 + λ t`.
///
/// Measured (16 000 paths, t = 0.1, 0.4, 1 s): Table 2.3 z ∈ [−0.07, +1.11], the drifting
/// case z ∈ [−1.28, +0.40] (means, variances of Φ and means of x); a 10 % error gives
/// |z| ≥ 8.1 (variances), ≥ 9.8 (means).
#[test]
fn diffusion_load_moments_are_exact() {
    let (k, c) = (1.0e4, 40.0);
    let grid = [0.1, 0.4, 1.0];
    // Table 2.3, then a drifting load with a small initial spread.
    for (seed, (lambda, sigma, m0, s0)) in [
        (1, (0.0, 5.0e3, 2.0e4, 5.0e3)),
        (2, (5.0e4, 2.0e4, -1.0e4, 1.0e3)),
    ] {
        let load = DiffusionLoad::new(lambda, sigma, m0, s0).unwrap();
        let sys =
            DiffusionLoaded::new(oscillator(k, c, Constant::new(0.0).unwrap()), load).unwrap();
        assert_eq!(sys.noise_kind(), NoiseKind::Additive);
        let config = EnsembleConfig::new(16_000, 0.0, &grid, 1.0e-3)
            .unwrap()
            .seed(seed);
        let sys_ref = &sys;
        let result = Ensemble::new(&sys, Sra1, config)
            .initial_sampler(move |rng: &mut ChaCha8Rng| sys_ref.initial_state(0.0, 0.0, rng))
            .observable("phi", |_t, x| x[2])
            .observable("phi_dev2", move |t, x| (x[2] - load.mean(t)).powi(2))
            .run()
            .unwrap();
        let stats = result.stats();
        let (phi, dev2) = (
            stats.observable("phi").unwrap(),
            stats.observable("phi_dev2").unwrap(),
        );
        for (g, &t) in grid.iter().enumerate() {
            let m = stats.moments(phi, g);
            assert_eq!(load.mean(t), m0 + lambda * t);
            assert_eq!(load.variance(t), s0 * s0 + sigma * sigma * t);
            check(
                &format!("λ = {lambda:e}, t = {t}: E Φ"),
                m.mean(),
                m.standard_error(),
                load.mean(t),
                1.1 * load.mean(t),
            );
            let v = stats.moments(dev2, g);
            check(
                &format!("λ = {lambda:e}, t = {t}: Var Φ"),
                v.mean(),
                v.standard_error(),
                load.variance(t),
                1.1 * load.variance(t),
            );
            let x = stats.moments(0, g);
            let ex = ramp_response(k, c, m0, lambda, t);
            check(
                &format!("λ = {lambda:e}, t = {t}: E x"),
                x.mean(),
                x.standard_error(),
                ex,
                1.1 * ex,
            );
        }
    }

    // The inner model must carry no noise of its own.
    let load = DiffusionLoad::new(0.0, 5.0e3, 2.0e4, 5.0e3).unwrap();
    let friction_pair = |mu: f64| {
        FrictionPair::new(
            values::chapter2_stiffness().unwrap(),
            ContactDamping::new(
                values::Chapter2Values::IDENTIFIED
                    .contact_damping()
                    .unwrap(),
            )
            .unwrap(),
            values::chapter2_friction(mu).unwrap(),
            Backlash::new(values::table_2_1().backlash).unwrap(),
            values::pinion().unwrap(),
            Constant::new(0.0).unwrap(),
        )
    };
    assert!(DiffusionLoaded::new(friction_pair(0.04), load).is_ok());
    let noisy = friction_pair(0.04).with_noise(values::chapter2_noise().unwrap());
    assert!(matches!(
        DiffusionLoaded::new(noisy, load),
        Err(Error::Config(ConfigError::InnerModelNoisy { .. }))
    ));
    let noisy = oscillator(k, c, Constant::new(0.0).unwrap())
        .with_noise(WhiteNoise::from_intensity(1.0).unwrap());
    assert!(matches!(
        DiffusionLoaded::new(noisy, load),
        Err(Error::Config(ConfigError::InnerModelNoisy { .. }))
    ));
    // Without diffusion the composition is an ODE.
    let still = DiffusionLoaded::new(
        friction_pair(0.04),
        DiffusionLoad::new(1.0, 0.0, 2.0e4, 0.0).unwrap(),
    )
    .unwrap();
    assert_eq!(still.noise_kind(), NoiseKind::None);
}

// ---------------------------------------------------------------------------------------
// 5. Parametric noise: Itô and Stratonovich
// ---------------------------------------------------------------------------------------

/// Damping noise `c → c (1 + ε ξ)` on `ẍ + c ẋ + x = 0`, `x(0) = 1`: the noise column is
/// `−ε c v`. Read in Itô, `E x` follows the damping `c`; read in Stratonovich, the Itô
/// drift gains `½ ε² c² v`, so `E x` follows the damping `c (1 − ε² c / 2)`. With
/// `c = 0.4`, `ε² = 1.75` that is 0.26 against 0.4 (both mean-square stable,
/// `ε² c = 0.7 < 1`).
///
/// The drift is linear and every noise term has zero mean, so the mean of a Milstein path
/// follows the explicit Euler recursion of the mean ODE: its weak bias, `≈ h ω² t / 2`
/// relative, is 0.6 % at t = 6 with h = 0.002 (≈ 0.3 SE; at h = 0.01 it was 4–7 SE of
/// 20 000 paths).
///
/// Measured (4000 paths, seed 17) at t = 1, 2.5, 4, 6: Itô (Milstein) z = −0.63, −0.88,
/// −0.89, −0.21; Stratonovich z = −0.60, −0.88, −0.91, −0.22 (Milstein) and −0.83, −0.61,
/// −0.70, −0.64 (Heun). Expecting a mean 0.1 off gives |z| ≥ 15; the two readings are
/// 20 SE apart at t = 6.
#[test]
fn parametric_damping_noise_ito_vs_stratonovich() {
    let (k, c) = (1.0, 0.4);
    let eps: f64 = 1.75f64.sqrt();
    let c_strat = c * (1.0 - 0.5 * eps * eps * c);
    let grid = [1.0, 2.5, 4.0, 6.0];
    let x0 = State::<2>::new(1.0, 0.0);
    let inner = oscillator(k, c, Constant::new(0.0).unwrap());
    let ito = ParametricNoise::new(inner.clone(), eps, 0.0, Calculus::Ito).unwrap();
    let strat = ParametricNoise::new(inner, eps, 0.0, Calculus::Stratonovich).unwrap();
    assert_eq!(ito.noise_kind(), NoiseKind::Multiplicative(Calculus::Ito));
    assert_eq!(
        strat.noise_kind(),
        NoiseKind::Multiplicative(Calculus::Stratonovich)
    );
    let config = || {
        EnsembleConfig::new(4000, 0.0, &grid, 0.002)
            .unwrap()
            .seed(17)
    };
    let means = |stats: &geardyn::ensemble::EnsembleStats| -> Vec<(f64, f64)> {
        (0..grid.len())
            .map(|g| {
                let m = stats.moments(0, g);
                (m.mean(), m.standard_error())
            })
            .collect()
    };
    let run_ito = Ensemble::new(&ito, Milstein, config())
        .initial_state(x0)
        .run()
        .unwrap();
    let run_strat = Ensemble::new(&strat, Milstein, config())
        .initial_state(x0)
        .run()
        .unwrap();
    let run_heun = Ensemble::new(&strat, StochasticHeun, config())
        .initial_state(x0)
        .run()
        .unwrap();
    let (mi, ms, mh) = (
        means(run_ito.stats()),
        means(run_strat.stats()),
        means(run_heun.stats()),
    );
    for (g, &t) in grid.iter().enumerate() {
        let (e_ito, e_strat) = (damped_cosine(k, c, t), damped_cosine(k, c_strat, t));
        // The wrong expectation: the mean 10 % (of the initial amplitude) off.
        check(
            &format!("Itô, Milstein, t = {t}: E x"),
            mi[g].0,
            mi[g].1,
            e_ito,
            e_ito + 0.1,
        );
        check(
            &format!("Stratonovich, Milstein, t = {t}: E x"),
            ms[g].0,
            ms[g].1,
            e_strat,
            e_strat + 0.1,
        );
        check(
            &format!("Stratonovich, Heun, t = {t}: E x"),
            mh[g].0,
            mh[g].1,
            e_strat,
            e_strat + 0.1,
        );
    }
    // The readings are distinguishable: the means are many SE apart.
    let z = (0..grid.len())
        .map(|g| (ms[g].0 - mi[g].0) / ms[g].1.hypot(mi[g].1))
        .fold(0.0f64, |a, z| a.max(z.abs()));
    eprintln!("Stratonovich − Itô: up to {z:.1} SE apart");
    assert!(z > 10.0);

    // SRA1 is an additive-noise scheme; Heun converges to the Stratonovich solution.
    assert!(matches!(
        Ensemble::new(&ito, Sra1, config()).initial_state(x0).run(),
        Err(Error::Config(ConfigError::SchemeNotApplicable {
            scheme: "sra1",
            ..
        }))
    ));
    assert!(matches!(
        Ensemble::new(&strat, Sra1, config())
            .initial_state(x0)
            .run(),
        Err(Error::Config(ConfigError::SchemeNotApplicable {
            scheme: "sra1",
            ..
        }))
    ));
    assert!(matches!(
        Ensemble::new(&ito, StochasticHeun, config())
            .initial_state(x0)
            .run(),
        Err(Error::Config(ConfigError::SchemeNotApplicable {
            scheme: "heun",
            ..
        }))
    ));
    // Without noise levels the composition keeps the inner model's (none) noise.
    let quiet = ParametricNoise::new(
        oscillator(k, c, Constant::new(0.0).unwrap()),
        0.0,
        0.0,
        Calculus::Ito,
    )
    .unwrap();
    assert_eq!(quiet.noise_kind(), NoiseKind::None);
}

// ---------------------------------------------------------------------------------------
// 6. Random parameters
// ---------------------------------------------------------------------------------------

/// Standard normal CDF (Numerical Recipes `erfcc`, relative error < 1.2e−7), for the
/// checks of the truncation mass.
fn normal_cdf(x: f64) -> f64 {
    let z = (x / core::f64::consts::SQRT_2).abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398
                                + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// The standard normal upper tail `1 − Φ(x)`, accurate in relative terms for large `x`.
fn normal_sf(x: f64) -> f64 {
    normal_cdf(-x)
}

/// An RNG that counts the 32- and 64-bit words drawn from it.
struct Counting {
    inner: ChaCha8Rng,
    words: u64,
}

impl rand::TryRng for Counting {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        self.words += 1;
        Ok(rand::Rng::next_u32(&mut self.inner))
    }
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        self.words += 1;
        Ok(rand::Rng::next_u64(&mut self.inner))
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        self.words += dst.len().div_ceil(8) as u64;
        rand::Rng::fill_bytes(&mut self.inner, dst);
        Ok(())
    }
}

/// The truncated normal in every regime of its sampler — an interval holding 0 that is
/// wide (normal proposal) or narrow (uniform), a far tail holding 3.4e−6 of the mass and
/// a finite tail interval (translated exponential), a short tail interval (uniform), a
/// lower tail (reflection) — against the exact conditional CDF by Kolmogorov–Smirnov,
/// 20 000 draws each (reject at `D √n > 1.95`, p = 0.001). Each draw costs few random
/// words however small the mass: plain rejection would need 3e5 in the far tail.
///
/// Measured: `D √n` 0.80–1.03; 1.1–2.2 words per draw. The same draws against a wrong
/// law (the std 10 % larger; doubled on the narrow interval holding 0) give `D √n` of
/// 2.6–9.7. On [1, 1.05] std no wrong std is resolved: there the law is nearly uniform.
#[test]
fn truncated_normal_draws_follow_the_exact_law_in_every_regime() {
    let (mean, std) = (0.05, 0.02);
    let far = 50.0; // standardised stand-in for an unbounded side (bounds must be finite)
    let n = 20_000;
    // (standardised a, b, the std of a wrong law the test must tell apart)
    let regimes = [
        (-1.5, 2.0, Some(1.1)),
        (-0.4, 0.9, Some(2.0)),
        (4.5, far, Some(1.1)),
        (2.0, 3.0, Some(1.1)),
        (1.0, 1.05, None),
        (-far, -2.0, Some(1.1)),
    ];
    for (a, b, wrong) in regimes {
        let (low, high) = (mean + a * std, mean + b * std);
        let law = RandomParameter::truncated_normal(mean, std, low, high).unwrap();
        let mut rng = Counting {
            inner: ChaCha8Rng::seed_from_u64(71),
            words: 0,
        };
        let mut z: Vec<f64> = (0..n)
            .map(|_| {
                let x = law.sample(&mut rng);
                assert!((low..=high).contains(&x), "{x} outside [{low}, {high}]");
                (x - mean) / std
            })
            .collect();
        z.sort_by(f64::total_cmp);
        // the exact CDF of N(0, s²) conditioned on [a, b], from the tail it lies in
        let cdf = |x: f64, s: f64| {
            let (a, b, x) = (a / s, b / s, x / s);
            if a >= 0.0 {
                (normal_sf(a) - normal_sf(x)) / (normal_sf(a) - normal_sf(b))
            } else {
                (normal_cdf(x) - normal_cdf(a)) / (normal_cdf(b) - normal_cdf(a))
            }
        };
        let ks = |s: f64| {
            z.iter()
                .enumerate()
                .map(|(i, &x)| {
                    let f = cdf(x, s);
                    (f - i as f64 / n as f64).max((i + 1) as f64 / n as f64 - f)
                })
                .fold(0.0, f64::max)
                * (n as f64).sqrt()
        };
        let d = ks(1.0);
        let words = rng.words as f64 / n as f64;
        eprintln!(
            "truncated normal on [{a}, {b}] std: D√n = {d:.2}; {words:.2} random words per draw"
        );
        assert!(d <= 1.95, "[{a}, {b}]: D√n = {d}");
        if let Some(s) = wrong {
            let d_wrong = ks(s);
            eprintln!("  against std × {s}: D√n = {d_wrong:.2}");
            assert!(
                d_wrong > 1.95,
                "[{a}, {b}]: a wrong law passes, D√n = {d_wrong}"
            );
        }
        assert!(words <= 8.0, "[{a}, {b}]: {words} random words per draw");
    }
}

/// A stiffness `k ~ U[k1, k2)` drawn per path (`Family`, one RNG stream per path) in
/// `ẍ + c ẋ + k x = f0`: the static response `f0/k` has `E = f0 ln(k2/k1)/(k2 − k1)`.
/// Also the truncated-normal mean formula (against quadrature and sampling) and the
/// log-normal mean and coefficient of variation.
///
/// Measured: E x_static z = −0.17 (4000 paths); truncated-normal mean formula within
/// 1.1e−10 of quadrature, sample mean z = −0.12; log-normal mean z = −0.52, variance
/// z = +0.33 (100 000 draws); 10 % errors give |z| ≥ 15.
#[test]
fn random_parameters_have_their_laws() {
    let (k1, k2, c, f0) = (1.0, 4.0, 2.0, 1.0);
    let law = RandomParameter::uniform(k1, k2).unwrap();
    assert_eq!(law.mean(), 2.5);
    let family = Family::new(move |rng: &mut dyn rand::Rng| {
        let k = law.sample(rng);
        Ok(oscillator(k, c, Constant::new(f0)?))
    });
    let rk4 = Rk4::new(0.05).unwrap();
    let x: Vec<f64> = par_map(4000, |i| {
        let mut rng = path_rng(31, i as u64);
        let sys = family.sample(&mut rng).unwrap();
        let k = sys.mesh().stiffness().double_tooth();
        assert!((k1..k2).contains(&k));
        let x = rk4
            .solve_to_grid(&sys, State::<2>::zeros(), &[0.0, 30.0])
            .unwrap()[1][0];
        assert!((x - f0 / k).abs() < 1e-9, "not settled: {x} vs {}", f0 / k);
        x
    });
    let a = Acc::of(x);
    let expected = f0 * (k2 / k1).ln() / (k2 - k1);
    check("E x_static", a.mean(), a.se(), expected, 1.1 * expected);

    // A subnormal std: the truncation at the mean keeps half the mass (no 0/0), and the
    // law collapses onto its mean.
    let tiny = RandomParameter::truncated_normal(1.0, 5e-324, 0.0, 1.0).unwrap();
    assert_eq!(tiny.mean(), 1.0);
    assert_eq!(tiny.sample(&mut path_rng(1, 0)), 1.0);

    // Truncated normal: the closed-form mean against Simpson quadrature and samples.
    let (mean, std, low, high) = (0.05, 0.02, 0.035, 0.12);
    let tn = RandomParameter::truncated_normal(mean, std, low, high).unwrap();
    let n = 20_000;
    let simpson = |f: &dyn Fn(f64) -> f64| {
        let hq = (high - low) / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(low + i as f64 * hq)
            })
            .sum::<f64>()
            * hq
            / 3.0
    };
    let density = |x: f64| (-0.5 * ((x - mean) / std).powi(2)).exp();
    let quad_mean = simpson(&|x| x * density(x)) / simpson(&density);
    eprintln!(
        "truncated normal mean {} vs quadrature {quad_mean}",
        tn.mean()
    );
    assert!((tn.mean() - quad_mean).abs() < 1e-6 * std);
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let draws: Vec<f64> = (0..100_000).map(|_| tn.sample(&mut rng)).collect();
    assert!(draws.iter().all(|x| (low..=high).contains(x)));
    let a = Acc::of(draws);
    check(
        "truncated normal sample mean",
        a.mean(),
        a.se(),
        tn.mean(),
        1.1 * tn.mean(),
    );

    // Log-normal: mean and coefficient of variation.
    let (mean, cv) = (3.0, 0.3);
    let ln = RandomParameter::log_normal(mean, cv).unwrap();
    assert_eq!(ln.mean(), mean);
    let draws: Vec<f64> = (0..100_000).map(|_| ln.sample(&mut rng)).collect();
    assert!(draws.iter().all(|&x| x > 0.0));
    let a = Acc::of(draws.iter().copied());
    check("log-normal sample mean", a.mean(), a.se(), mean, 1.1 * mean);
    let v = Acc::of(draws.iter().map(|x| (x - mean).powi(2)));
    let var = (cv * mean).powi(2);
    // A 10 % error in the cv is a 21 % error in the variance; test the stricter 10 %.
    check(
        "log-normal variance (cv · mean)²",
        v.mean(),
        v.se(),
        var,
        1.1 * var,
    );
}

// ---------------------------------------------------------------------------------------
// 7–8. Conventions and constructors
// ---------------------------------------------------------------------------------------

fn expect_finite(name: &'static str, v: f64) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::Config(ConfigError::NotFinite { name, value: v }))
    }
}
fn expect_positive(name: &'static str, v: f64) -> Result<(), Error> {
    expect_finite(name, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Error::Config(ConfigError::NotPositive { name, value: v }))
    }
}
fn expect_non_negative(name: &'static str, v: f64) -> Result<(), Error> {
    expect_finite(name, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Error::Config(ConfigError::Negative { name, value: v }))
    }
}
fn expect_bounds(low: f64, high: f64) -> Result<(), Error> {
    expect_finite("low", low)?;
    expect_finite("high", high)?;
    if high > low {
        Ok(())
    } else {
        Err(Error::Config(ConfigError::EmptyInterval {
            start: low,
            end: high,
        }))
    }
}

/// Compare errors by their debug text (NaN payloads compare unequal otherwise).
fn same_error<T>(got: &Result<T, Error>, expected: &Result<(), Error>) -> bool {
    format!("{:?}", got.as_ref().err()) == format!("{:?}", expected.as_ref().err())
}

/// Exact conversions of `docs/conventions.md`.
#[test]
fn white_noise_conventions_convert_exactly() {
    let held = WhiteNoise::from_held_std(5.0e3, 1.0e-4).unwrap();
    assert_eq!(held.intensity(), 5.0e3 * 5.0e3 * 1.0e-4);
    // Chapter 3 reads r1, r2 as per-sample variances held over its own hold time.
    let h3 = values::Chapter3Values::IDENTIFIED.noise_hold_time;
    assert_eq!(
        WhiteNoise::from_held_variance(values::CH3_LOAD_VARIANCE, h3)
            .unwrap()
            .intensity(),
        values::CH3_LOAD_INTENSITY
    );
    assert_eq!(
        values::chapter3_load_noise().unwrap().intensity(),
        2500.0 * h3
    );
    assert!((values::chapter3_speed_noise().unwrap().intensity() - 25.0 * h3).abs() < 1e-18);
    assert_eq!(
        WhiteNoise::from_held_variance(5.0e3 * 5.0e3, 1.0e-4).unwrap(),
        held
    );
    let h2 = values::Chapter2Values::IDENTIFIED.noise_hold_time;
    assert_eq!(
        values::chapter2_noise().unwrap(),
        WhiteNoise::from_held_std(5.0e3, h2).unwrap()
    );
    for s0 in [0.0, 1.0, 397.887_357_729_738_3, 1.0e-300, 1.0e300] {
        let psd = WhiteNoise::from_two_sided_psd(s0).unwrap();
        assert_eq!(psd.intensity(), TAU * s0);
        assert!((psd.two_sided_psd() - s0).abs() <= 4.0 * f64::EPSILON * s0);
        // G0 = 2π S0 is the delta height itself; a one-sided PSD per Hz is 4π S0.
        assert_eq!(WhiteNoise::from_g0(TAU * s0).unwrap(), psd);
        let hz = WhiteNoise::from_one_sided_psd_hz(2.0 * TAU * s0).unwrap();
        assert!((hz.intensity() - psd.intensity()).abs() <= 4.0 * f64::EPSILON * psd.intensity());
    }
    assert_eq!(
        WhiteNoise::from_one_sided_psd_hz(3.0).unwrap().intensity(),
        1.5
    );
    assert_eq!(WhiteNoise::from_g0(2.0e3).unwrap().intensity(), 2.0e3);
    let d = WhiteNoise::from_diffusion(50.0).unwrap();
    assert_eq!(d.intensity(), 2500.0);
    assert_eq!(d.diffusion(), 50.0);
    assert_eq!(WhiteNoise::from_intensity(2500.0).unwrap(), d);
    assert_eq!(WhiteNoise::none().intensity(), 0.0);
    // Named errors, including overflowing products.
    assert_eq!(
        format!("{:?}", WhiteNoise::from_held_std(1e200, 1e200)),
        format!(
            "{:?}",
            Err::<(), _>(Error::Config(ConfigError::NotFinite {
                name: "std² · hold",
                value: f64::INFINITY
            }))
        )
    );
    assert!(matches!(
        WhiteNoise::from_two_sided_psd(f64::MAX),
        Err(Error::Config(ConfigError::NotFinite {
            name: "2π · s0",
            ..
        }))
    ));
    assert!(matches!(
        WhiteNoise::from_diffusion(1e200),
        Err(Error::Config(ConfigError::NotFinite {
            name: "sigma²", ..
        }))
    ));
}

/// Special values first, then ordinary ones, then anything.
fn special() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(1.0),
        Just(-1.0),
    ]
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![3 => special(), 2 => -1.0e3..1.0e3f64, 1 => any::<f64>()]
}

fn hold() -> impl Strategy<Value = Hold> {
    prop_oneof![Just(Hold::ZeroOrder), Just(Hold::Linear)]
}

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn white_noise_constructors_reject_bad_input(a in any_value(), b in any_value()) {
        let got = WhiteNoise::from_intensity(a);
        prop_assert!(same_error(&got, &expect_non_negative("intensity", a)));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), a);
        }

        let expected = expect_non_negative("std", a)
            .and(expect_positive("hold", b))
            .and(expect_finite("std² · hold", a * a * b));
        let got = WhiteNoise::from_held_std(a, b);
        prop_assert!(same_error(&got, &expected));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), a * a * b);
        }

        let expected = expect_non_negative("variance", a)
            .and(expect_positive("hold", b))
            .and(expect_finite("variance · hold", a * b));
        let got = WhiteNoise::from_held_variance(a, b);
        prop_assert!(same_error(&got, &expected));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), a * b);
            // the same noise as a held standard deviation √variance, up to rounding
            if let Ok(s) = WhiteNoise::from_held_std(a.sqrt(), b) {
                prop_assert!((s.intensity() - w.intensity()).abs() <= 4.0 * f64::EPSILON * w.intensity());
            }
        }

        // Table 3.4's pair at (η1, η2) = (a, b)
        let expected = expect_non_negative("eta1", a)
            .and(expect_non_negative("eta2", b))
            .and(expect_finite("variance", (a * values::CH3_MEAN_SPEED).powi(2)))
            .and(expect_finite("variance", (b * values::CH3_MEAN_LOAD).powi(2)));
        let got = values::chapter3_sensitivity(a, b);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got.as_ref().err(), expected);
        if let Ok(pair) = got {
            let h = values::Chapter3Values::IDENTIFIED.noise_hold_time;
            prop_assert_eq!(pair.inner().speed_noise().intensity(), (a * values::CH3_MEAN_SPEED).powi(2) * h);
            prop_assert_eq!(pair.noise().intensity(), (b * values::CH3_MEAN_LOAD).powi(2) * h);
        }

        let expected = expect_non_negative("s0", a).and(expect_finite("2π · s0", TAU * a));
        let got = WhiteNoise::from_two_sided_psd(a);
        prop_assert!(same_error(&got, &expected));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), TAU * a);
        }

        let got = WhiteNoise::from_g0(a);
        prop_assert!(same_error(&got, &expect_non_negative("g0", a)));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), a);
        }

        let got = WhiteNoise::from_one_sided_psd_hz(a);
        prop_assert!(same_error(&got, &expect_non_negative("g", a)));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), 0.5 * a);
        }

        let expected = expect_non_negative("sigma", a).and(expect_finite("sigma²", a * a));
        let got = WhiteNoise::from_diffusion(a);
        prop_assert!(same_error(&got, &expected));
        if let Ok(w) = got {
            prop_assert_eq!(w.intensity(), a * a);
            if a * a >= f64::MIN_POSITIVE {
                prop_assert!((w.diffusion() - a).abs() <= f64::EPSILON * a);
            }
        }
    }

    #[test]
    fn sampled_noise_constructors_never_panic(
        start in any_value(),
        interval in prop_oneof![special(), 1.0e-3..1.0f64, -1.0..0.0f64],
        duration in prop_oneof![special(), 0.0..10.0f64],
        intensity in prop_oneof![special(), 0.0..1.0e3f64],
        values in prop::collection::vec(any_value(), 0..6),
        hold in hold(),
        t in any_value(),
        seed in 0u64..1000,
    ) {
        let min = match hold { Hold::ZeroOrder => 1, Hold::Linear => 2 };
        let mut expected = expect_finite("start", start).and(expect_positive("interval", interval));
        if expected.is_ok() && values.len() < min {
            expected = Err(Error::Config(ConfigError::TooFew { name: "values", value: values.len(), min }));
        }
        if expected.is_ok() {
            if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
                expected = Err(Error::Config(ConfigError::NotFinite { name: "values", value: v }));
            }
        }
        let got = SampledNoise::new(start, interval, values.clone(), hold);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got, expected);
        if let Ok(s) = got {
            prop_assert_eq!(s.samples(), &values[..]);
            let _ = (s.value(t), s.next_discontinuity(t), s.equivalent_intensity());
            if let Some(d) = s.next_discontinuity(t) {
                prop_assert!(d > t);
            }
        }

        if let Ok(noise) = WhiteNoise::from_intensity(intensity) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let count = (duration / interval).ceil().max(1.0);
            let mut expected = expect_positive("interval", interval)
                .and(expect_positive("duration", duration));
            if expected.is_ok() && count >= geardyn::limits::MAX_SAMPLES as f64 {
                expected = Err(Error::Config(ConfigError::TooLarge {
                    name: "samples (duration / interval + 1)",
                    value: if count < 1e38 { count as u128 + 1 } else { u128::MAX },
                    limit: geardyn::limits::MAX_SAMPLES as u128,
                }));
            }
            let expected = expected.and(expect_finite("intensity / interval", intensity / interval));
            let got = SampledNoise::generate(noise, interval, duration, hold, &mut rng);
            prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got.as_ref().err(), expected);
            if let Ok(s) = got {
                prop_assert_eq!(s.samples().len(), count as usize + 1);
                prop_assert!(s.samples().iter().all(|v| v.is_finite()));
                prop_assert!((s.interval() * (s.samples().len() - 1) as f64) >= duration);
                prop_assert_eq!(s.per_sample_std(), (intensity / interval).sqrt());
                let r = s.equivalent_intensity();
                prop_assert!((r - intensity).abs() <= 1e-12 * intensity + 1e-300);
                let _ = (s.value(t), s.next_discontinuity(t));
            }
        }
    }

    #[test]
    fn drive_and_load_constructors_never_panic(
        step in prop_oneof![special(), 1.0e-3..1.0f64],
        duration in prop_oneof![special(), 0.0..10.0f64],
        a in any_value(),
        b in any_value(),
        c in any_value(),
        d in any_value(),
        t in any_value(),
        seed in 0u64..1000,
    ) {
        // LiteralStochasticSpeed::generate
        let noise = WhiteNoise::from_intensity(values::CH3_SPEED_VARIANCE).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut expected = expect_positive("step", step).and(expect_positive("duration", duration));
        if expected.is_ok() && step > duration {
            expected = Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step,
                horizon: duration,
                what: "the duration",
            }));
        }
        let count = (duration / step).ceil();
        if expected.is_ok() && count >= geardyn::limits::MAX_SAMPLES as f64 {
            expected = Err(Error::Config(ConfigError::TooLarge {
                name: "samples (duration / step + 1)",
                value: if count < 1e38 { count as u128 + 1 } else { u128::MAX },
                limit: geardyn::limits::MAX_SAMPLES as u128,
            }));
        }
        let got = LiteralStochasticSpeed::generate(
            values::chapter3_speed(1.0).unwrap(), noise, step, duration, &mut rng);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got.as_ref().err(), expected);
        if let Ok(drive) = got {
            prop_assert_eq!(drive.samples().len(), count as usize + 1);
            let _ = (drive.motion(t), drive.next_discontinuity(t), drive.time_at_angle(t, t));
            if duration <= 1.0e3 && step >= 1.0e-200 {
                let m = drive.motion(0.5 * duration);
                prop_assert!(
                    m.angle.is_finite() && m.speed.is_finite() && m.acceleration.is_finite()
                );
            }
            if let Some(next) = drive.next_discontinuity(t) {
                prop_assert!(next > t);
            }
        }

        // DiffusionLoad::new
        let expected = expect_finite("drift", a)
            .and(expect_non_negative("diffusion", b))
            .and(expect_finite("initial_mean", c))
            .and(expect_non_negative("initial_std", d));
        let got = DiffusionLoad::new(a, b, c, d);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got, expected);
        if let Ok(load) = got {
            prop_assert_eq!(
                (load.drift(), load.diffusion(), load.initial_mean(), load.initial_std()),
                (a, b, c, d)
            );
            prop_assert_eq!(load.mean(1.0), c + a);
            prop_assert_eq!(load.variance(1.0), d * d + b * b);
        }

        // KinematicPinion::new
        let expected = expect_finite("initial_angle", a).and(expect_positive("speed", b));
        let got = KinematicPinion::new(a, b);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got, expected);

        // ParametricNoise::new
        let inner = oscillator(1.0, 0.1, Constant::new(0.0).unwrap());
        for calculus in [Calculus::Ito, Calculus::Stratonovich] {
            let expected = expect_non_negative("damping", c).and(expect_non_negative("stiffness", d));
            let got = ParametricNoise::new(inner.clone(), c, d, calculus);
            prop_assert!(same_error(&got, &expected));
            if let Ok(p) = got {
                prop_assert_eq!((p.damping_level(), p.stiffness_level(), p.calculus()), (c, d, calculus));
            }
        }
    }

    #[test]
    fn random_parameter_constructors_never_panic(
        a in any_value(),
        b in any_value(),
        c in any_value(),
        d in any_value(),
        seed in 0u64..1000,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);

        let got = RandomParameter::fixed(a);
        prop_assert!(same_error(&got, &expect_finite("value", a)));
        if let Ok(p) = got {
            prop_assert_eq!((p.sample(&mut rng), p.mean()), (a, a));
        }

        let got = RandomParameter::uniform(a, b);
        prop_assert!(same_error(&got, &expect_bounds(a, b)), "{:?}", got);
        if let Ok(p) = got {
            let m = p.mean();
            prop_assert!(m.is_finite() && a <= m && m <= b, "mean {}", m);
            for _ in 0..8 {
                let x = p.sample(&mut rng);
                prop_assert!(a <= x && x < b, "{} not in [{}, {})", x, a, b);
            }
        }

        let expected = expect_finite("mean", a)
            .and(expect_positive("std", b))
            .and(expect_bounds(c, d));
        let got = RandomParameter::truncated_normal(a, b, c, d);
        if expected.is_err() {
            prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got, expected);
        } else {
            // The remaining check is the truncation mass (at least 1e-6).
            let mass = normal_cdf((d - a) / b) - normal_cdf((c - a) / b);
            match &got {
                Ok(_) => prop_assert!(mass > 0.9e-6, "mass {}", mass),
                Err(Error::Config(ConfigError::OutOfRange { name: "truncation mass", .. })) => {
                    prop_assert!(mass < 1.1e-6, "mass {}", mass)
                }
                Err(e) => prop_assert!(false, "unexpected error {:?}", e),
            }
            if let Ok(p) = got {
                let m = p.mean();
                prop_assert!(m.is_finite() && c <= m && m <= d, "mean {} outside [{}, {}]", m, c, d);
                if mass > 1e-3 {
                    for _ in 0..4 {
                        let x = p.sample(&mut rng);
                        prop_assert!(c <= x && x <= d);
                    }
                }
            }
        }

        let expected = expect_positive("mean", a).and(expect_positive("cv", b));
        let got = RandomParameter::log_normal(a, b);
        prop_assert!(same_error(&got, &expected), "{:?} vs {:?}", got, expected);
        if let Ok(p) = got {
            prop_assert_eq!(p.mean(), a);
            if a <= 1.0e300 {
                for _ in 0..8 {
                    let x = p.sample(&mut rng);
                    prop_assert!(x.is_finite() && x >= 0.0, "sample {}", x);
                }
            }
        }
    }
}
