//! SDE schemes: strong orders on the same Brownian paths, weak accuracy against exact
//! moments, the exact stationary density of a backlash oscillator, multiplicative noise,
//! refusals, discontinuity landing, reproducibility and bad input.
//!
//! Statistical tolerances are stated in standard errors (SE) and every seed is fixed.
//! Run with `--nocapture` to see the measured numbers (they are recorded in
//! `docs/schemes.md`).

mod common;

use geardyn::integrate::sde::{
    solve_on_path, BrownianPath, EulerMaruyama, Increment, Milstein, SdeScheme, SdeSolver, Sra1,
    Sra3, StochasticHeun, SymplecticEuler,
};
use geardyn::integrate::{StepOutcome, Stepper as _};
use geardyn::system::{Calculus, State, StochasticSystem, System};
use geardyn::Error;
use geardyn::{ConfigError, RunError};
use nalgebra::SMatrix;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

// ---------------------------------------------------------------------------------------
// Test systems
// ---------------------------------------------------------------------------------------

use geardyn::testing::{
    AdditiveScalar, DeadZoneOscillator, DiagonalGbm, GaussianDiffusion, Gbm, LinearOscillator,
    SmoothOscillator, SquareWaveOscillator,
};

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Least-squares slope of `log y` against `log x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// A slice in scientific notation.
fn sci(v: &[f64]) -> String {
    let cells: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", cells.join(", "))
}

/// Mean and sample variance.
fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, var)
}

/// RMS end-point errors of `scheme` (state component `comp`) against `reference`
/// (end states per path), on the coarse grids `factors` of the given paths.
fn rms_errors<Sch, S, const N: usize, const M: usize>(
    scheme: Sch,
    system: &S,
    x0: State<N>,
    paths: &[BrownianPath<M>],
    factors: &[usize],
    reference: &[f64],
    comp: usize,
) -> Vec<f64>
where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
{
    factors
        .iter()
        .map(|&f| {
            let se: f64 = paths
                .iter()
                .zip(reference)
                .map(|(p, r)| {
                    let tr = solve_on_path(&scheme, system, x0, p, f).unwrap();
                    let e = tr.x.last().unwrap()[comp] - r;
                    e * e
                })
                .sum();
            (se / paths.len() as f64).sqrt()
        })
        .collect()
}

fn brownian_paths<const M: usize>(
    seed: u64,
    count: usize,
    t_end: f64,
    fine: usize,
) -> Vec<BrownianPath<M>> {
    (0..count)
        .map(|i| {
            BrownianPath::sample(0.0, t_end / fine as f64, fine, &mut rng(seed, i as u64)).unwrap()
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Strong convergence on the same Brownian paths
// ---------------------------------------------------------------------------------------

/// Smooth oscillator up to T = 2, 1000 paths with fine step T/4096; reference SRA1 on the
/// fine grid (16× finer than the finest tested step); coarse steps T/256 … T/16.
#[test]
fn strong_orders_on_smooth_oscillator() {
    let sys = SmoothOscillator;
    let x0 = State::<2>::new(0.5, 0.0);
    let t_end = 2.0;
    let fine = 4096;
    let paths = brownian_paths::<1>(11, 1000, t_end, fine);
    let factors = [16, 32, 64, 128, 256];
    let hs: Vec<f64> = factors
        .iter()
        .map(|&f| f as f64 * t_end / fine as f64)
        .collect();
    let reference: Vec<f64> = paths
        .iter()
        .map(|p| solve_on_path(&Sra1, &sys, x0, p, 1).unwrap().x[fine][0])
        .collect();
    // the reference is itself converged: SRA3 on the fine grid agrees far below the errors
    let ref3: Vec<f64> = paths
        .iter()
        .map(|p| solve_on_path(&Sra3, &sys, x0, p, 1).unwrap().x[fine][0])
        .collect();
    let ref_gap = (reference
        .iter()
        .zip(&ref3)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / reference.len() as f64)
        .sqrt();

    let em = rms_errors(EulerMaruyama, &sys, x0, &paths, &factors, &reference, 0);
    let sym = rms_errors(
        SymplecticEuler::new(1),
        &sys,
        x0,
        &paths,
        &factors,
        &reference,
        0,
    );
    let heun = rms_errors(StochasticHeun, &sys, x0, &paths, &factors, &reference, 0);
    let sra1 = rms_errors(Sra1, &sys, x0, &paths, &factors, &reference, 0);
    let sra3 = rms_errors(Sra3, &sys, x0, &paths, &factors, &reference, 0);
    let orders = [
        ("em", slope(&hs, &em), &em),
        ("sym_em", slope(&hs, &sym), &sym),
        ("heun", slope(&hs, &heun), &heun),
        ("sra1", slope(&hs, &sra1), &sra1),
        ("sra3", slope(&hs, &sra3), &sra3),
    ];
    println!("reference gap (SRA1 vs SRA3 on the fine grid): {ref_gap:.2e}");
    println!("h: {hs:?}");
    for (name, order, errs) in &orders {
        println!("{name:7} order {order:.3}  rms errors {}", sci(errs));
    }
    assert!(ref_gap < 1e-2 * sra1[0], "reference not converged");
    assert!((orders[0].1 - 1.0).abs() < 0.15, "EM order {}", orders[0].1);
    assert!(
        (orders[3].1 - 2.0).abs() < 0.15,
        "SRA1 order {}",
        orders[3].1
    );
    assert!(
        (orders[4].1 - 2.0).abs() < 0.15,
        "SRA3 order {}",
        orders[4].1
    );
    // reported, and loosely bounded: both first-order for additive noise
    assert!(orders[1].1 > 0.8 && orders[2].1 > 0.8);
}

/// SDEProblemLibrary's `prob_sde_additive` (α = 0.1, β = 0.05, u0 = 1, T = 1): SRA1 and
/// SRA3 against the exact solution on the same path; this exercises the
/// `χ·(b(t) − b(t+h))` term. StochasticDiffEq's own test expects order 2.
#[test]
fn sra_orders_on_prob_sde_additive() {
    let sys = AdditiveScalar {
        alpha: 0.1,
        beta: 0.05,
    };
    let u0 = 1.0;
    let x0 = State::<1>::new(u0);
    let t_end = 1.0;
    let fine = 1024;
    let paths = brownian_paths::<1>(12, 500, t_end, fine);
    let factors = [8, 16, 32, 64, 128];
    let hs: Vec<f64> = factors
        .iter()
        .map(|&f| f as f64 * t_end / fine as f64)
        .collect();
    let exact: Vec<f64> = paths
        .iter()
        .map(|p| sys.exact(u0, t_end, p.w_end()[0]))
        .collect();
    let sra1 = rms_errors(Sra1, &sys, x0, &paths, &factors, &exact, 0);
    let sra3 = rms_errors(Sra3, &sys, x0, &paths, &factors, &exact, 0);
    let em = rms_errors(EulerMaruyama, &sys, x0, &paths, &factors, &exact, 0);
    let (o1, o3, oem) = (slope(&hs, &sra1), slope(&hs, &sra3), slope(&hs, &em));
    println!("prob_sde_additive: h {hs:?}");
    println!("sra1 order {o1:.3} errors {}", sci(&sra1));
    println!("sra3 order {o3:.3} errors {}", sci(&sra3));
    println!("em   order {oem:.3} errors {}", sci(&em));
    assert!((o1 - 2.0).abs() < 0.15, "SRA1 order {o1}");
    assert!((oem - 1.0).abs() < 0.15, "EM order {oem}");
    // SRA3's drift part is third order and the noise here is small (αβ = 0.005): on
    // h = 1/128 … 1/8 the third-order deterministic error still dominates at the coarse
    // end and the slope is about 2.5; on finer steps it settles to the stochastic order 2.
    assert!(
        o3 > 1.85 && sra3.iter().zip(&sra1).all(|(a, b)| a < b),
        "SRA3 {o3}"
    );
    let fine_factors = [1, 2, 4, 8, 16];
    let fine_hs: Vec<f64> = fine_factors
        .iter()
        .map(|&f| f as f64 * t_end / fine as f64)
        .collect();
    let sra3_fine = rms_errors(Sra3, &sys, x0, &paths, &fine_factors, &exact, 0);
    let o3_fine = slope(&fine_hs, &sra3_fine);
    println!(
        "sra3 order on h = 1/1024 … 1/64: {o3_fine:.3} errors {}",
        sci(&sra3_fine)
    );
    assert!(
        (o3_fine - 2.0).abs() < 0.15,
        "SRA3 order on fine steps {o3_fine}"
    );
}

/// A square-wave stiffness switching every 0.25 (on every coarse grid used): SRA1 keeps its
/// order because the steps land on the switches; `solve_on_path` refuses a switch that
/// is off its grid.
#[test]
fn sra1_keeps_order_with_switches_on_the_grid() {
    let sys = SquareWaveOscillator {
        period: 0.5,
        k_hi: 2.0,
        k_lo: 0.5,
    };
    let x0 = State::<2>::new(0.5, 0.0);
    let t_end = 2.0;
    let fine = 4096;
    let paths = brownian_paths::<1>(13, 300, t_end, fine);
    let factors = [16, 32, 64, 128];
    let hs: Vec<f64> = factors
        .iter()
        .map(|&f| f as f64 * t_end / fine as f64)
        .collect();
    let reference: Vec<f64> = paths
        .iter()
        .map(|p| solve_on_path(&Sra1, &sys, x0, p, 1).unwrap().x[fine][0])
        .collect();
    let errs = rms_errors(Sra1, &sys, x0, &paths, &factors, &reference, 0);
    let order = slope(&hs, &errs);
    println!(
        "square wave on grid: SRA1 order {order:.3}, errors {}",
        sci(&errs)
    );
    assert!((order - 2.0).abs() < 0.15, "order {order}");

    let off = SquareWaveOscillator {
        period: 0.37,
        k_hi: 2.0,
        k_lo: 0.5,
    };
    let err = solve_on_path(&Sra1, &off, x0, &paths[0], 16).unwrap_err();
    assert!(
        matches!(err, Error::Config(ConfigError::DiscontinuityOffGrid { .. })),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------
// Weak accuracy
// ---------------------------------------------------------------------------------------

/// Exact covariance `P(t) = ∫₀ᵗ e^{As} BBᵀ e^{Aᵀs} ds` by Van Loan's matrix exponential.
fn exact_covariance(sys: &LinearOscillator, t: f64) -> SMatrix<f64, 2, 2> {
    sys.covariance(t)
}

/// Largest |z-score| of (Var x, Cov(x,v), Var v, E x, E v) over the grid times, from
/// `paths` independent paths started at rest.
fn covariance_max_z<Sch: SdeScheme>(
    scheme: Sch,
    sys: &LinearOscillator,
    truth: &LinearOscillator,
    h: f64,
    paths: usize,
    seed: u64,
) -> f64 {
    let grid = [0.0, 1.0, 2.0, 4.0, 8.0];
    let solver = SdeSolver::new(scheme, h).unwrap();
    let runs: Vec<Vec<State<2>>> = (0..paths)
        .map(|i| {
            solver
                .solve_to_grid(sys, State::<2>::zeros(), &grid, &mut rng(seed, i as u64))
                .unwrap()
        })
        .collect();
    let n = paths as f64;
    let mut worst: f64 = 0.0;
    for (j, &t) in grid.iter().enumerate().skip(1) {
        let p = exact_covariance(truth, t);
        let (mut sxx, mut sxv, mut svv, mut mx, mut mv) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for r in &runs {
            let x = r[j];
            sxx += x[0] * x[0];
            sxv += x[0] * x[1];
            svv += x[1] * x[1];
            mx += x[0];
            mv += x[1];
        }
        // exact mean is zero: second moments about zero are the covariances
        let (sxx, sxv, svv, mx, mv) = (sxx / n, sxv / n, svv / n, mx / n, mv / n);
        let z = [
            (sxx - p[(0, 0)]) / (p[(0, 0)] * (2.0 / n).sqrt()),
            (sxv - p[(0, 1)]) / ((p[(0, 0)] * p[(1, 1)] + p[(0, 1)].powi(2)) / n).sqrt(),
            (svv - p[(1, 1)]) / (p[(1, 1)] * (2.0 / n).sqrt()),
            mx / (p[(0, 0)] / n).sqrt(),
            mv / (p[(1, 1)] / n).sqrt(),
        ];
        for v in z {
            worst = worst.max(v.abs());
        }
    }
    worst
}

/// Transient covariance of `ẍ + 0.4 ẋ + x = √0.5 ξ` from rest at t = 1, 2, 4, 8 against
/// Van Loan's exact covariance: 20 000 paths, every statistic within 4 SE. A 10 % error
/// in the noise amplitude (21 % in the covariances, about 15 SE) must be detected.
#[test]
fn transient_covariance_of_linear_oscillator() {
    let truth = LinearOscillator {
        c: 0.4,
        k: 1.0,
        sqrt_r: 0.5f64.sqrt(),
    };
    let paths = 20_000;
    let cases: [(&str, f64, f64); 5] = [
        (
            "sra1",
            0.1,
            covariance_max_z(Sra1, &truth, &truth, 0.1, paths, 21),
        ),
        (
            "sra3",
            0.1,
            covariance_max_z(Sra3, &truth, &truth, 0.1, paths, 22),
        ),
        (
            "heun",
            0.1,
            covariance_max_z(StochasticHeun, &truth, &truth, 0.1, paths, 23),
        ),
        (
            "sym_em",
            0.01,
            covariance_max_z(SymplecticEuler::new(1), &truth, &truth, 0.01, paths, 24),
        ),
        (
            "em",
            0.002,
            covariance_max_z(EulerMaruyama, &truth, &truth, 0.002, paths, 25),
        ),
    ];
    for (name, h, z) in &cases {
        println!("{name:7} h = {h:<6} max |z| = {z:.2}");
        assert!(*z < 4.0, "{name} at h = {h}: max |z| = {z}");
    }
    let wrong = LinearOscillator {
        sqrt_r: truth.sqrt_r * 1.1,
        ..truth
    };
    let z = covariance_max_z(Sra1, &wrong, &truth, 0.1, paths, 21);
    println!("sra1 with a 10 % noise-amplitude error: max |z| = {z:.2}");
    assert!(
        z > 8.0,
        "a wrong noise scaling went unnoticed (max |z| = {z})"
    );
}

/// `dΦ = λ dt + σ dW`, `Φ(0) ~ N(m0, s0²)`: `E Φ = m0 + λ t`, `Var Φ = s0² + σ² t`, for
/// every scheme (all are exact in law here), 20 000 paths, within 4 SE; a 10 % error in
/// σ is detected.
#[test]
fn gaussian_diffusion_moments() {
    let (m0, s0) = (2.0, 0.5);
    let truth = GaussianDiffusion {
        lambda: 0.3,
        sigma: 0.8,
    };
    let grid = [0.0, 0.5, 1.0, 2.0, 4.0];
    let paths = 20_000;
    fn max_z<Sch: SdeScheme>(
        scheme: Sch,
        sys: &GaussianDiffusion,
        truth: &GaussianDiffusion,
        grid: &[f64],
        m0: f64,
        s0: f64,
        paths: usize,
    ) -> f64 {
        let solver = SdeSolver::new(scheme, 0.05).unwrap();
        let mut finals = vec![Vec::with_capacity(paths); grid.len()];
        for i in 0..paths {
            let mut r = rng(31, i as u64);
            let xi: f64 = StandardNormal.sample(&mut r);
            let x0 = State::<1>::new(m0 + s0 * xi);
            let xs = solver.solve_to_grid(sys, x0, grid, &mut r).unwrap();
            for (j, x) in xs.iter().enumerate() {
                finals[j].push(x[0]);
            }
        }
        let n = paths as f64;
        let mut worst: f64 = 0.0;
        for (j, &t) in grid.iter().enumerate() {
            let (m, v) = mean_var(&finals[j]);
            let (em, ev) = (m0 + truth.lambda * t, s0 * s0 + truth.sigma.powi(2) * t);
            worst = worst
                .max(((m - em) / (ev / n).sqrt()).abs())
                .max(((v - ev) / (ev * (2.0 / (n - 1.0)).sqrt())).abs());
        }
        worst
    }
    let results = [
        (
            "em",
            max_z(EulerMaruyama, &truth, &truth, &grid, m0, s0, paths),
        ),
        (
            "milstein",
            max_z(Milstein, &truth, &truth, &grid, m0, s0, paths),
        ),
        (
            "heun",
            max_z(StochasticHeun, &truth, &truth, &grid, m0, s0, paths),
        ),
        ("sra1", max_z(Sra1, &truth, &truth, &grid, m0, s0, paths)),
        ("sra3", max_z(Sra3, &truth, &truth, &grid, m0, s0, paths)),
    ];
    for (name, z) in &results {
        println!("gaussian diffusion {name:8} max |z| = {z:.2}");
        assert!(*z < 4.0, "{name}: max |z| = {z}");
    }
    let wrong = GaussianDiffusion {
        sigma: truth.sigma * 1.1,
        ..truth
    };
    let z = max_z(Sra1, &wrong, &truth, &grid, m0, s0, paths);
    println!("gaussian diffusion with σ off by 10 %: max |z| = {z:.2}");
    assert!(z > 8.0);
}

// ---------------------------------------------------------------------------------------
// Exact stationary density of the dead-zone oscillator
// ---------------------------------------------------------------------------------------

/// Exact stationary `(E x, Var x, P(|x| ≤ b), Var v)` from
/// `p(x, v) ∝ exp(−(2c/r)(v²/2 + k G(x) − f0 x))`, by Simpson quadrature of the
/// x-marginal on `[−L, −b] ∪ [−b, b] ∪ [b, L]` (nodes on the kinks).
fn dead_zone_exact(sys: &DeadZoneOscillator) -> [f64; 4] {
    let r = sys.sqrt_r * sys.sqrt_r;
    let beta = 2.0 * sys.c / r;
    let w = |x: f64| sys.stationary_weight(x);
    let simpson = |lo: f64, hi: f64, f: &dyn Fn(f64) -> f64| {
        let n = 4000;
        let dx = (hi - lo) / n as f64;
        let mut s = f(lo) + f(hi);
        for i in 1..n {
            let x = lo + i as f64 * dx;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
        }
        s * dx / 3.0
    };
    let l = sys.b + 40.0 / (beta * sys.k).sqrt();
    let int = |f: &dyn Fn(f64) -> f64| {
        simpson(-l, -sys.b, f) + simpson(-sys.b, sys.b, f) + simpson(sys.b, l, f)
    };
    let z = int(&|x| w(x));
    let m1 = int(&|x| x * w(x)) / z;
    let m2 = int(&|x| x * x * w(x)) / z;
    let gap = simpson(-sys.b, sys.b, &|x| w(x)) / z;
    [m1, m2 - m1 * m1, gap, sys.stationary_velocity_variance()]
}

/// Long-run statistics of one scheme at step `h`: `paths` independent paths, each
/// `burn_in` then time averages over `span`; returns (estimates, SE) for
/// (E x, Var x, P(|x| ≤ b), Var v, E v), the SE from the spread of the per-path averages.
fn dead_zone_long_run<Sch: SdeScheme + Sync>(
    scheme: Sch,
    sys: &DeadZoneOscillator,
    h: f64,
    paths: usize,
    burn_in: f64,
    span: f64,
    seed: u64,
) -> ([f64; 5], [f64; 5]) {
    let solver = SdeSolver::new(scheme, h).unwrap();
    // raw per-path moments: E x, E x², P(gap), E v², E v
    let one = |i: usize| -> [f64; 5] {
        let mut r = rng(seed, i as u64);
        let mut st = solver
            .stepper(sys, 0.0, State::<2>::zeros(), burn_in + span, &mut r)
            .unwrap();
        st.advance_to(burn_in).unwrap();
        let mut acc = [0.0; 5];
        let mut count = 0.0;
        while st.step().unwrap() != StepOutcome::Finished {
            let x = st.state();
            acc[0] += x[0];
            acc[1] += x[0] * x[0];
            acc[2] += if x[0].abs() <= sys.b { 1.0 } else { 0.0 };
            acc[3] += x[1] * x[1];
            acc[4] += x[1];
            count += 1.0;
        }
        acc.map(|a| a / count)
    };
    // two threads, each path on its own stream: the numbers do not depend on the split
    let half = paths / 2;
    let per_path: Vec<[f64; 5]> = std::thread::scope(|scope| {
        let upper = scope.spawn(|| (half..paths).map(one).collect::<Vec<_>>());
        let mut lower: Vec<[f64; 5]> = (0..half).map(one).collect();
        lower.extend(upper.join().unwrap());
        lower
    });
    let col = |k: usize| -> Vec<f64> { per_path.iter().map(|p| p[k]).collect() };
    let n = paths as f64;
    let (ex, vex) = mean_var(&col(0));
    let (ex2, vex2) = mean_var(&col(1));
    let (pg, vpg) = mean_var(&col(2));
    let (ev2, vev2) = mean_var(&col(3));
    let (ev, vev) = mean_var(&col(4));
    // Var x = E x² − (E x)²; its SE by the delta method on per-path (x², x) means
    let varx_samples: Vec<f64> = per_path.iter().map(|p| p[1] - 2.0 * ex * p[0]).collect();
    let (_, vvarx) = mean_var(&varx_samples);
    let _ = vex2;
    (
        [ex, ex2 - ex * ex, pg, ev2 - ev * ev, ev],
        [
            (vex / n).sqrt(),
            (vvarx / n).sqrt(),
            (vpg / n).sqrt(),
            (vev2 / n).sqrt(),
            (vev / n).sqrt(),
        ],
    )
}

fn dead_zone_system() -> DeadZoneOscillator {
    // nondimensional: k = 1, c = 0.5, r = 1 (Var v = 1), b = 0.5, f0 = 0.1
    DeadZoneOscillator {
        c: 0.5,
        k: 1.0,
        b: 0.5,
        f0: 0.1,
        sqrt_r: 1.0,
    }
}

/// z-scores of (E x, Var x, P(|x| ≤ b), Var v, E v) against the exact density.
fn dead_zone_z(est: &[f64; 5], se: &[f64; 5], exact: &[f64; 4]) -> [f64; 5] {
    let truth = [exact[0], exact[1], exact[2], exact[3], 0.0];
    core::array::from_fn(|k| (est[k] - truth[k]) / se[k])
}

/// At h = 0.05: SRA1, Heun and symplectic EM reproduce the exact stationary statistics
/// within 4 SE (200 independent paths × 500 time units after a burn-in of 30; SE from the
/// spread of the per-path averages); explicit EM's stationary Var v is inflated by O(h),
/// by more than 5 SE (≈ 9 % here). At h = 0.2 SRA1 still passes while symplectic EM's
/// smaller O(h) bias (Var v × ≈ 1/(1 − c h/2)) shows.
#[test]
fn dead_zone_stationary_density() {
    let sys = dead_zone_system();
    let exact = dead_zone_exact(&sys);
    println!(
        "exact: E x = {:.5}, Var x = {:.5}, P(|x|<=b) = {:.5}, Var v = {:.5}",
        exact[0], exact[1], exact[2], exact[3]
    );
    let (paths, burn_in, span) = (200, 30.0, 500.0);
    let h = 0.05;
    let names = ["E x", "Var x", "P(|x|<=b)", "Var v", "E v"];
    let report = |name: &str, est: &[f64; 5], se: &[f64; 5]| {
        let z = dead_zone_z(est, se, &exact);
        let cells: Vec<String> = (0..5)
            .map(|k| format!("{} {:.4}±{:.4} (z {:+.1})", names[k], est[k], se[k], z[k]))
            .collect();
        println!("{name:7} h={h}: {}", cells.join(", "));
        z
    };
    let (e, s) = dead_zone_long_run(Sra1, &sys, h, paths, burn_in, span, 41);
    let z = report("sra1", &e, &s);
    assert!(z.iter().all(|v| v.abs() < 4.0), "sra1: {z:?}");
    let (e, s) = dead_zone_long_run(SymplecticEuler::new(1), &sys, h, paths, burn_in, span, 42);
    let z = report("sym_em", &e, &s);
    assert!(z.iter().all(|v| v.abs() < 4.0), "sym_em: {z:?}");
    let (e, s) = dead_zone_long_run(StochasticHeun, &sys, h, paths, burn_in, span, 44);
    let z = report("heun", &e, &s);
    assert!(z.iter().all(|v| v.abs() < 4.0), "heun: {z:?}");
    let (e, s) = dead_zone_long_run(EulerMaruyama, &sys, h, paths, burn_in, span, 43);
    let z = report("em", &e, &s);
    assert!(z[3] > 5.0, "EM's Var v bias not seen: z = {}", z[3]);

    let coarse = 0.2;
    let (e, s) = dead_zone_long_run(Sra1, &sys, coarse, paths, burn_in, span, 41);
    let z = dead_zone_z(&e, &s, &exact);
    println!("sra1 at h = {coarse}: z = {z:+.1?}");
    assert!(z.iter().all(|v| v.abs() < 4.0), "sra1 at h = 0.2: {z:?}");
    let (e, s) = dead_zone_long_run(
        SymplecticEuler::new(1),
        &sys,
        coarse,
        paths,
        burn_in,
        span,
        42,
    );
    let z = dead_zone_z(&e, &s, &exact);
    println!("sym_em at h = {coarse}: z = {z:+.1?}");
    assert!(
        z[3] > 5.0,
        "sym_em's Var v bias at h = 0.2 not seen: z = {}",
        z[3]
    );
}

/// The full table for `docs/schemes.md` (slow; run with `--ignored --nocapture`).
#[test]
#[ignore]
fn dead_zone_stationary_table() {
    let sys = dead_zone_system();
    let exact = dead_zone_exact(&sys);
    println!(
        "exact: E x = {:.4}, Var x = {:.4}, P(|x|<=b) = {:.4}, Var v = {:.4}, E v = 0",
        exact[0], exact[1], exact[2], exact[3]
    );
    println!("| scheme | h | E x (z) | Var x (z) | P(|x|≤b) (z) | Var v (z) | E v (z) | pass (all |z| < 4) |");
    println!("|---|---|---|---|---|---|---|---|");
    let (paths, burn_in, span) = (200, 30.0, 500.0);
    fn row(name: &str, h: f64, e: &[f64; 5], s: &[f64; 5], exact: &[f64; 4]) {
        let z = dead_zone_z(e, s, exact);
        let cells: Vec<String> = (0..5)
            .map(|k| format!("{:.4} ({:+.1})", e[k], z[k]))
            .collect();
        let pass = z.iter().all(|v| v.abs() < 4.0);
        println!(
            "| {name} | {h} | {} | {} |",
            cells.join(" | "),
            if pass { "yes" } else { "no" }
        );
    }
    for &h in &[0.2, 0.1, 0.05, 0.02] {
        let (e, s) = dead_zone_long_run(EulerMaruyama, &sys, h, paths, burn_in, span, 43);
        row("em", h, &e, &s, &exact);
        let (e, s) = dead_zone_long_run(SymplecticEuler::new(1), &sys, h, paths, burn_in, span, 42);
        row("sym_em", h, &e, &s, &exact);
        let (e, s) = dead_zone_long_run(StochasticHeun, &sys, h, paths, burn_in, span, 44);
        row("heun", h, &e, &s, &exact);
        let (e, s) = dead_zone_long_run(Sra1, &sys, h, paths, burn_in, span, 41);
        row("sra1", h, &e, &s, &exact);
        let (e, s) = dead_zone_long_run(Sra3, &sys, h, paths, burn_in, span, 45);
        row("sra3", h, &e, &s, &exact);
    }
}

/// The light-damping case (`c = 0.1`, `k = 1`, `b = 1`, `f0 = 0.5`, `r = 0.2`: the same
/// `2c/r = 1` as [`dead_zone_system`], a five times longer relaxation time `2/c`), where a
/// scheme's small frequency and amplitude errors per step are no longer hidden by the
/// sampling error.
fn light_damping_system() -> DeadZoneOscillator {
    DeadZoneOscillator {
        c: 0.1,
        k: 1.0,
        b: 1.0,
        f0: 0.5,
        sqrt_r: 0.2f64.sqrt(),
    }
}

/// SRA1's stated validity region at light damping (`c = 0.1`, `docs/schemes.md`): at
/// `ω h = 0.05` (`c h = 0.005`) every stationary statistic is within 4 SE of the exact
/// density with a sample (400 paths × 20 000 time units) that resolves 0.1 % biases;
/// at `ω h = 0.2` (`c h = 0.02`) the same sample shows the biases the page states —
/// `P(|x| ≤ b)` too high and `E x` too low, each by more than 4 SE (measured +0.49 %,
/// z +9.0 and −0.44 %, z −7.3) — so the boundary is not drawn too wide.
#[test]
fn sra1_stationary_density_at_light_damping() {
    let sys = light_damping_system();
    let exact = dead_zone_exact(&sys);
    let (paths, burn_in, span) = (400, 100.0, 20_000.0);
    let (e, s) = dead_zone_long_run(Sra1, &sys, 0.05, paths, burn_in, span, 41);
    let z = dead_zone_z(&e, &s, &exact);
    println!("sra1, c = 0.1, h = 0.05: z = {z:+.1?}, E v = {:+.1e}", e[4]);
    assert!(z[..4].iter().all(|v| v.abs() < 4.0), "{z:?}");
    assert!(e[4].abs() < 1e-3 * exact[3].sqrt(), "E v = {}", e[4]);
    let (e, s) = dead_zone_long_run(Sra1, &sys, 0.2, paths, burn_in, span, 41);
    let z = dead_zone_z(&e, &s, &exact);
    println!("sra1, c = 0.1, h = 0.2: z = {z:+.1?}");
    assert!(
        z[2] > 4.0 && z[0] < -4.0,
        "the bias at h = 0.2 is not seen: {z:?}"
    );
}

/// The light-damping table for `docs/schemes.md`, and the same `x`-law at five times the
/// damping (`c = 0.5`, `r = 1`) to separate what depends on `c h` from what depends on
/// `ω h` (slow; run with `--ignored --nocapture`).
#[test]
#[ignore]
fn dead_zone_light_damping_table() {
    let (paths, burn_in, span) = (400, 100.0, 20_000.0);
    fn row(name: &str, h: f64, e: &[f64; 5], s: &[f64; 5], exact: &[f64; 4]) {
        let z = dead_zone_z(e, s, exact);
        let cells: Vec<String> = (0..4)
            .map(|k| {
                format!(
                    "{:.4} ({:+.2} %, z {:+.1})",
                    e[k],
                    100.0 * (e[k] / exact[k] - 1.0),
                    z[k]
                )
            })
            .collect();
        let pass = z[..4].iter().all(|v| v.abs() < 4.0) && e[4].abs() < 1e-3 * exact[3].sqrt();
        println!(
            "| {name} | {h} | {} | {:+.1e} | {} |",
            cells.join(" | "),
            e[4],
            if pass { "yes" } else { "no" }
        );
    }
    for (c, r) in [(0.1, 0.2), (0.5, 1.0)] {
        let sys = DeadZoneOscillator {
            c,
            sqrt_r: f64::sqrt(r),
            ..light_damping_system()
        };
        let exact = dead_zone_exact(&sys);
        println!(
            "c = {c}, r = {r}: exact E x = {:.5}, Var x = {:.5}, P(|x|<=b) = {:.5}, Var v = {:.5}",
            exact[0], exact[1], exact[2], exact[3]
        );
        for &h in &[0.2, 0.1, 0.05] {
            for seed in [41, 141, 241] {
                let (e, s) = dead_zone_long_run(Sra1, &sys, h, paths, burn_in, span, seed);
                row(&format!("sra1 (seed {seed})"), h, &e, &s, &exact);
            }
            let (e, s) = dead_zone_long_run(Sra3, &sys, h, paths, burn_in, span, 45);
            row("sra3", h, &e, &s, &exact);
            let (e, s) = dead_zone_long_run(StochasticHeun, &sys, h, paths, burn_in, span, 44);
            row("heun", h, &e, &s, &exact);
            let (e, s) =
                dead_zone_long_run(SymplecticEuler::new(1), &sys, h, paths, burn_in, span, 42);
            row("sym_em", h, &e, &s, &exact);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Multiplicative noise
// ---------------------------------------------------------------------------------------

/// Itô GBM (a = 1, s = 1, T = 1): Milstein strong order ≈ 1 and EM ≈ 0.5 against the
/// exact solution on the same paths; the finite-difference Milstein term agrees with the
/// exact one.
#[test]
fn gbm_strong_orders() {
    let x0 = State::<1>::new(1.0);
    let t_end = 1.0;
    let fine = 1024;
    let paths = brownian_paths::<1>(51, 2000, t_end, fine);
    let factors = [4, 8, 16, 32, 64];
    let hs: Vec<f64> = factors
        .iter()
        .map(|&f| f as f64 * t_end / fine as f64)
        .collect();
    for calculus in [Calculus::Ito, Calculus::Stratonovich] {
        let sys = Gbm {
            a: 1.0,
            s: 1.0,
            calculus,
            exact: false,
        };
        let exact: Vec<f64> = paths
            .iter()
            .map(|p| sys.exact_solution(1.0, t_end, p.w_end()[0]))
            .collect();
        let mil = rms_errors(Milstein, &sys, x0, &paths, &factors, &exact, 0);
        let em = rms_errors(EulerMaruyama, &sys, x0, &paths, &factors, &exact, 0);
        let (om, oe) = (slope(&hs, &mil), slope(&hs, &em));
        println!(
            "GBM {calculus:?}: milstein order {om:.3} {}; em order {oe:.3} {}",
            sci(&mil),
            sci(&em)
        );
        assert!((om - 1.0).abs() < 0.15, "Milstein order {om}");
        assert!((oe - 0.5).abs() < 0.15, "EM order {oe}");
        if calculus == Calculus::Stratonovich {
            let heun = rms_errors(StochasticHeun, &sys, x0, &paths, &factors, &exact, 0);
            let oh = slope(&hs, &heun);
            println!("GBM Stratonovich: heun order {oh:.3} {}", sci(&heun));
            assert!((oh - 1.0).abs() < 0.15, "Heun order {oh}");
        }
        // exact Milstein term gives the same numbers to ~1e-9 relative
        let exact_sys = Gbm { exact: true, ..sys };
        let a = solve_on_path(&Milstein, &sys, x0, &paths[0], 4).unwrap();
        let b = solve_on_path(&Milstein, &exact_sys, x0, &paths[0], 4).unwrap();
        let rel = (a.x.last().unwrap()[0] / b.x.last().unwrap()[0] - 1.0).abs();
        assert!(rel < 1e-8, "finite-difference Milstein term off by {rel}");
    }
}

/// Itô and Stratonovich readings of the same GBM (a = 0.1, s = 0.5): `E X(1) = e^{a}` and
/// `e^{a + s²/2}`, 20 000 paths at h = 0.005, within 4 SE (the two differ by ~30 SE).
#[test]
fn gbm_ito_and_stratonovich_means() {
    let t = 1.0;
    let paths = 20_000;
    fn mean_z<Sch: SdeScheme>(scheme: Sch, sys: &Gbm, expected: f64, paths: usize) -> (f64, f64) {
        let solver = SdeSolver::new(scheme, 0.005).unwrap();
        let ends: Vec<f64> = (0..paths)
            .map(|i| {
                solver
                    .solve_to_grid(
                        sys,
                        State::<1>::new(1.0),
                        &[0.0, 0.5, 1.0],
                        &mut rng(61, i as u64),
                    )
                    .unwrap()[2][0]
            })
            .collect();
        let (m, v) = mean_var(&ends);
        (m, (m - expected) / (v / paths as f64).sqrt())
    }
    let ito = Gbm {
        a: 0.1,
        s: 0.5,
        calculus: Calculus::Ito,
        exact: false,
    };
    let strat = Gbm {
        calculus: Calculus::Stratonovich,
        ..ito
    };
    let e_ito = (ito.a * t).exp();
    let e_strat = ((ito.a + 0.5 * ito.s * ito.s) * t).exp();
    let cases = [
        ("em / Itô", mean_z(EulerMaruyama, &ito, e_ito, paths)),
        ("milstein / Itô", mean_z(Milstein, &ito, e_ito, paths)),
        (
            "milstein / Stratonovich",
            mean_z(Milstein, &strat, e_strat, paths),
        ),
        (
            "heun / Stratonovich",
            mean_z(StochasticHeun, &strat, e_strat, paths),
        ),
        (
            "em (Itô-corrected) / Stratonovich",
            mean_z(EulerMaruyama, &strat, e_strat, paths),
        ),
    ];
    for (name, (m, z)) in &cases {
        println!("{name:34} E X(1) = {m:.5}, z = {z:+.2}");
        assert!(z.abs() < 4.0, "{name}: z = {z}");
    }
    // the readings are told apart: Milstein on the Itô reading is far from e^{a + s²/2}
    let (_, z) = mean_z(Milstein, &ito, e_strat, paths);
    assert!(
        z.abs() > 10.0,
        "Itô vs Stratonovich not distinguished: z = {z}"
    );
}

// ---------------------------------------------------------------------------------------
// Refusals
// ---------------------------------------------------------------------------------------

fn assert_refused<Sch: SdeScheme, S: StochasticSystem<1, 1>>(scheme: Sch, sys: &S, noise: &str) {
    let solver = SdeSolver::new(scheme, 0.01).unwrap();
    let mut r = rng(1, 0);
    let before = r.clone();
    let err = solver
        .solve_to_grid(sys, State::<1>::new(1.0), &[0.0, 1.0], &mut r)
        .unwrap_err();
    match &err {
        Error::Config(ConfigError::SchemeNotApplicable {
            scheme: name,
            noise: kind,
            ..
        }) => {
            assert_eq!(*name, Sch::NAME);
            assert_eq!(*kind, noise);
        }
        other => panic!("expected SchemeNotApplicable, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains(Sch::NAME) && msg.contains(noise), "{msg}");
    assert!(r == before, "the RNG was used: something ran");
    // on a stored path too
    let path = BrownianPath::<1>::sample(0.0, 0.1, 10, &mut rng(2, 0)).unwrap();
    assert!(matches!(
        solve_on_path(&scheme, sys, State::<1>::new(1.0), &path, 1),
        Err(Error::Config(ConfigError::SchemeNotApplicable { .. }))
    ));
}

#[test]
fn schemes_refuse_noise_they_do_not_handle() {
    let ito = Gbm {
        a: 0.1,
        s: 0.5,
        calculus: Calculus::Ito,
        exact: true,
    };
    let strat = Gbm {
        calculus: Calculus::Stratonovich,
        ..ito
    };
    assert_refused(Sra1, &ito, "multiplicative (Itô)");
    assert_refused(Sra1, &strat, "multiplicative (Stratonovich)");
    assert_refused(Sra3, &ito, "multiplicative (Itô)");
    assert_refused(Sra3, &strat, "multiplicative (Stratonovich)");
    assert_refused(StochasticHeun, &ito, "multiplicative (Itô)");
    // symplectic EM needs a 2-component state; check it directly
    let e = SymplecticEuler::new(1)
        .check::<_, 2, 2>(&DiagonalGbm {
            calculus: Calculus::Stratonovich,
        })
        .unwrap_err();
    assert!(matches!(
        e,
        Error::Config(ConfigError::SchemeNotApplicable {
            scheme: "sym_em",
            noise: "multiplicative (Stratonovich)",
            ..
        })
    ));
    // a split outside [1, N)
    for split in [0, 2, 5] {
        let e = SymplecticEuler::new(split)
            .check::<_, 2, 1>(&SmoothOscillator)
            .unwrap_err();
        assert!(
            matches!(
                e,
                Error::Config(ConfigError::OutOfRange { name: "split", .. })
            ),
            "{e}"
        );
    }
    // what applies is accepted
    assert!(EulerMaruyama.check::<_, 1, 1>(&ito).is_ok());
    assert!(EulerMaruyama.check::<_, 1, 1>(&strat).is_ok());
    assert!(Milstein.check::<_, 1, 1>(&ito).is_ok());
    assert!(Milstein.check::<_, 1, 1>(&strat).is_ok());
    assert!(StochasticHeun.check::<_, 1, 1>(&strat).is_ok());
    assert!(SymplecticEuler::new(1)
        .check::<_, 2, 2>(&DiagonalGbm {
            calculus: Calculus::Ito
        })
        .is_ok());
    assert!(Sra1.check::<_, 2, 1>(&SmoothOscillator).is_ok());
}

// ---------------------------------------------------------------------------------------
// Discontinuity landing
// ---------------------------------------------------------------------------------------

/// Switches every 0.185 (period 0.37), nominal step 0.05: every switch in (0, 3) is a step
/// time, bit for bit; no step straddles a switch; no step is longer than h or a sliver;
/// output times are hit exactly.
#[test]
fn steps_land_on_every_discontinuity() {
    let sys = SquareWaveOscillator {
        period: 0.37,
        k_hi: 2.0,
        k_lo: 0.5,
    };
    let h = 0.05;
    let solver = SdeSolver::new(Sra1, h).unwrap();
    let tr = solver
        .solve(&sys, 0.0, State::<2>::new(0.5, 0.0), 3.0, &mut rng(71, 0))
        .unwrap();
    let switches: Vec<f64> = sys.discontinuities(0.0, 3.0).collect();
    assert_eq!(switches.len(), 16);
    for d in &switches {
        assert!(tr.t.iter().any(|t| t == d), "switch {d} is not a step time");
    }
    for w in tr.t.windows(2) {
        let step = w[1] - w[0];
        assert!(
            step > 1e-9 && step <= h * (1.0 + 1e-12),
            "step {step} at {}",
            w[0]
        );
        assert!(
            !switches.iter().any(|d| *d > w[0] && *d < w[1]),
            "step [{}, {}] straddles a switch",
            w[0],
            w[1]
        );
    }
    assert_eq!(*tr.t.last().unwrap(), 3.0);
    // steps that end on a switch are reported as such by the stepper
    let mut r = rng(71, 0);
    let mut st = solver
        .stepper(&sys, 0.0, State::<2>::new(0.5, 0.0), 3.0, &mut r)
        .unwrap();
    let mut landed = Vec::new();
    loop {
        match st.step().unwrap() {
            StepOutcome::Discontinuity => landed.push(st.t()),
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    assert_eq!(landed, switches);
    // an output grid that shares a switch time and has points just off nominal nodes
    let grid = [0.0, 0.185, 0.2 + 1e-14, 1.0, 2.999_999_999_999_9, 3.0];
    let xs = solver
        .solve_to_grid(&sys, State::<2>::new(0.5, 0.0), &grid, &mut rng(72, 0))
        .unwrap();
    assert_eq!(xs.len(), grid.len());
}

// ---------------------------------------------------------------------------------------
// Reproducibility
// ---------------------------------------------------------------------------------------

#[test]
fn same_seed_gives_bit_identical_results() {
    let solver = SdeSolver::new(Sra1, 0.01).unwrap();
    let grid = [0.0, 0.3, 1.0, 2.5];
    let a = solver
        .solve_to_grid(
            &SmoothOscillator,
            State::<2>::new(0.5, 0.0),
            &grid,
            &mut rng(5, 3),
        )
        .unwrap();
    let b = solver
        .solve_to_grid(
            &SmoothOscillator,
            State::<2>::new(0.5, 0.0),
            &grid,
            &mut rng(5, 3),
        )
        .unwrap();
    assert_eq!(a, b);
    let c = solver
        .solve_to_grid(
            &SmoothOscillator,
            State::<2>::new(0.5, 0.0),
            &grid,
            &mut rng(5, 4),
        )
        .unwrap();
    assert_ne!(a, c);
}

/// The normals are consumed in the documented order: ξ1[0], ξ2[0], ξ1[1], ξ2[1], … with
/// I_(1,0), ξ1[0], ξ1[1], … without.
#[test]
fn increments_consume_normals_in_documented_order() {
    let h = 0.3;
    let mut r = rng(9, 0);
    let mut probe = r.clone();
    let inc = Increment::<3>::sample(h, true, &mut r);
    let z: Vec<f64> = (0..6).map(|_| StandardNormal.sample(&mut probe)).collect();
    let (sh, inv_sqrt_3) = (h.sqrt(), 0.577_350_269_189_625_8);
    for k in 0..3 {
        let (xi1, xi2) = (z[2 * k], z[2 * k + 1]);
        assert_eq!(inc.dw[k], sh * xi1);
        assert_eq!(inc.i10[k], 0.5 * h * sh * (xi1 + xi2 * inv_sqrt_3));
    }
    assert!(r == probe);

    let inc = Increment::<3>::sample(h, false, &mut r);
    for k in 0..3 {
        let xi: f64 = StandardNormal.sample(&mut probe);
        assert_eq!(inc.dw[k], h.sqrt() * xi);
        assert_eq!(inc.i10[k], 0.5 * h * inc.dw[k]);
    }
    assert!(r == probe);
}

/// The driver draws one increment per step, for the actual step length, and nothing else:
/// replaying its step times by hand reproduces it bit for bit.
#[test]
fn driver_draws_one_increment_per_actual_step() {
    let sys = SquareWaveOscillator {
        period: 0.37,
        k_hi: 2.0,
        k_lo: 0.5,
    };
    let x0 = State::<2>::new(0.5, 0.0);
    let tr = SdeSolver::new(Sra3, 0.07)
        .unwrap()
        .solve(&sys, 0.0, x0, 2.0, &mut rng(8, 1))
        .unwrap();
    let mut r = rng(8, 1);
    let mut x = x0;
    for (j, w) in tr.t.windows(2).enumerate() {
        let h = w[1] - w[0];
        let inc = Increment::<1>::sample(h, Sra3::NEEDS_I10, &mut r);
        Sra3.step(&sys, w[0], h, &mut x, &inc);
        assert_eq!(x, tr.x[j + 1]);
    }
}

/// A batch of K states with K increments equals K single steps, bit for bit, for every
/// scheme, on additive and on (multi-channel) multiplicative systems.
#[test]
fn batch_step_equals_single_steps() {
    fn check<Sch: SdeScheme, S: StochasticSystem<2, M>, const M: usize>(scheme: Sch, sys: &S) {
        let k = 7;
        let mut r = rng(3, 0);
        let h = 0.05;
        let t = 0.3;
        let mut xs: Vec<State<2>> = (0..k)
            .map(|_| {
                State::<2>::from_fn(|_, _| {
                    0.5 + Distribution::<f64>::sample(&StandardNormal, &mut r) * 0.3
                })
            })
            .collect();
        let incs: Vec<Increment<M>> = (0..k).map(|_| Increment::sample(h, true, &mut r)).collect();
        let mut singles = xs.clone();
        scheme.step_batch(sys, t, h, &mut xs, &incs);
        for (x, inc) in singles.iter_mut().zip(&incs) {
            scheme.step(sys, t, h, x, inc);
        }
        assert_eq!(xs, singles, "{}", Sch::NAME);
    }
    let sys = SmoothOscillator;
    check(EulerMaruyama, &sys);
    check(SymplecticEuler::new(1), &sys);
    check(StochasticHeun, &sys);
    check(Milstein, &sys);
    check(Sra1, &sys);
    check(Sra3, &sys);
    let ito = DiagonalGbm {
        calculus: Calculus::Ito,
    };
    let strat = DiagonalGbm {
        calculus: Calculus::Stratonovich,
    };
    check(EulerMaruyama, &ito);
    check(EulerMaruyama, &strat);
    check(SymplecticEuler::new(1), &ito);
    check(StochasticHeun, &strat);
    check(Milstein, &ito);
    check(Milstein, &strat);
}

/// Exact aggregation: coarse increments equal the formula
/// `I10 = Σ_j [I10_j + h (W_{j−1} − W_{t0})]`, `then` is associative, and the coarse
/// increments have the exact joint law (Var ΔW = H, Var I10 = H³/3, Cov = H²/2, within
/// 4 SE).
#[test]
fn coarse_increments_are_exact() {
    let h = 0.01;
    let path = BrownianPath::<1>::sample(0.0, h, 64 * 2000, &mut rng(4, 0)).unwrap();
    let factor = 64;
    let coarse = path.coarse(factor).unwrap();
    for (j, c) in coarse.iter().enumerate().take(5) {
        let fine = &path.fine()[j * factor..(j + 1) * factor];
        let mut w = 0.0;
        let mut i10 = 0.0;
        for inc in fine {
            i10 += inc.i10[0] + h * w;
            w += inc.dw[0];
        }
        assert!((c.dw[0] - w).abs() < 1e-12 && (c.i10[0] - i10).abs() < 1e-12);
        // associativity of `then`
        let (a, b, d) = (fine[0], fine[1], fine[2]);
        let left = a.then(&b, h).then(&d, h);
        let right = a.then(&b.then(&d, h), 2.0 * h);
        assert!((left.i10[0] - right.i10[0]).abs() < 1e-15);
    }
    let big_h = factor as f64 * h;
    let n = coarse.len() as f64;
    let dw: Vec<f64> = coarse.iter().map(|c| c.dw[0]).collect();
    let i10: Vec<f64> = coarse.iter().map(|c| c.i10[0]).collect();
    let var_w = dw.iter().map(|v| v * v).sum::<f64>() / n;
    let var_i = i10.iter().map(|v| v * v).sum::<f64>() / n;
    let cov = dw.iter().zip(&i10).map(|(a, b)| a * b).sum::<f64>() / n;
    let (tw, ti, tc) = (big_h, big_h.powi(3) / 3.0, big_h * big_h / 2.0);
    assert!(((var_w - tw) / (tw * (2.0 / n).sqrt())).abs() < 4.0);
    assert!(((var_i - ti) / (ti * (2.0 / n).sqrt())).abs() < 4.0);
    assert!(((cov - tc) / ((tw * ti + tc * tc) / n).sqrt()).abs() < 4.0);
    assert_eq!(
        path.coarse(0).unwrap_err(),
        Error::Config(ConfigError::TooFew {
            name: "factor",
            value: 0,
            min: 1
        })
    );
    assert!(matches!(
        path.coarse(7),
        Err(Error::Config(ConfigError::IndivisibleSteps {
            factor: 7,
            ..
        }))
    ));
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

#[test]
fn named_errors_for_bad_input() {
    let sys = SmoothOscillator;
    let x0 = State::<2>::new(0.5, 0.0);
    let mut r = rng(0, 0);
    assert!(matches!(
        SdeSolver::new(Sra1, 0.0),
        Err(Error::Config(ConfigError::NotPositive { name: "step", .. }))
    ));
    assert!(matches!(
        SdeSolver::new(Sra1, -1.0),
        Err(Error::Config(ConfigError::NotPositive { name: "step", .. }))
    ));
    assert!(matches!(
        SdeSolver::new(Sra1, f64::NAN),
        Err(Error::Config(ConfigError::NotFinite { name: "step", .. }))
    ));
    let s = SdeSolver::new(Sra1, 0.5).unwrap();
    assert_eq!(
        s.solve_to_grid(&sys, x0, &[0.0, 0.25], &mut r).unwrap_err(),
        Error::Config(ConfigError::StepLargerThanHorizon {
            step: 0.5,
            horizon: 0.25,
            what: "the interval t_end − t0",
        })
    );
    assert!(matches!(
        s.solve_to_grid(&sys, x0, &[], &mut r),
        Err(Error::Config(ConfigError::TooFew { name: "grid", .. }))
    ));
    assert!(matches!(
        s.solve_to_grid(&sys, x0, &[0.0, 2.0, 1.0], &mut r),
        Err(Error::Config(ConfigError::NotIncreasing {
            name: "grid",
            index: 2,
            ..
        }))
    ));
    assert!(matches!(
        s.solve_to_grid(&sys, x0, &[0.0, f64::NAN, 1.0], &mut r),
        Err(Error::Config(ConfigError::NotFinite { name: "grid", .. }))
    ));
    assert!(matches!(
        s.solve_to_grid(
            &sys,
            State::<2>::new(f64::INFINITY, 0.0),
            &[0.0, 1.0],
            &mut r
        ),
        Err(Error::Config(ConfigError::NotFinite { name: "x0", .. }))
    ));
    assert!(matches!(
        s.solve(&sys, 1.0, x0, 1.0, &mut r),
        Err(Error::Config(ConfigError::EmptyInterval { .. }))
    ));
    let e = SdeSolver::new(EulerMaruyama, 0.01)
        .unwrap()
        .solve(
            &geardyn::testing::BlowUp { s: 0.1 },
            0.0,
            State::<1>::new(1.0),
            5.0,
            &mut r,
        )
        .unwrap_err();
    match e {
        Error::Run(RunError::NonFiniteState { time }) => {
            assert!(time > 0.9 && time < 5.0, "{time}")
        }
        other => panic!("{other:?}"),
    }
    // a step below the resolution of t: refused by the step budget before anything runs,
    // and with an unlimited budget stopped at the first step that cannot advance
    let tiny = SdeSolver::new(EulerMaruyama, 1e-12).unwrap();
    let before = r.clone();
    assert_eq!(
        tiny.solve_to_grid(&sys, x0, &[1e6, 1e6 + 1.0], &mut r),
        Err(Error::Run(RunError::TooManySteps {
            time: 1e6 + 1.0,
            max_steps: geardyn::limits::DEFAULT_MAX_STEPS
        }))
    );
    assert!(r == before, "the RNG was used: something ran");
    let unlimited = tiny.max_steps(usize::MAX).unwrap();
    assert!(matches!(
        unlimited.solve_to_grid(&sys, x0, &[1e6, 1e6 + 1.0], &mut r),
        Err(Error::Run(RunError::StepSizeTooSmall { .. }))
    ));
    assert!(matches!(
        SdeSolver::new(Sra1, 0.1).unwrap().max_steps(0),
        Err(Error::Config(ConfigError::TooFew {
            name: "max_steps",
            ..
        }))
    ));
    // a horizon of 1e300 at h = 1e-6 returns at once, whichever driver
    let sra1 = SdeSolver::new(Sra1, 1e-6).unwrap();
    let noisy = SmoothOscillator;
    let start = State::<2>::new(0.5, 0.0);
    for got in [
        sra1.solve(&noisy, 0.0, start, 1e300, &mut r).map(|_| ()),
        sra1.solve_to_grid(&noisy, start, &[0.0, 1e300], &mut r)
            .map(|_| ()),
        sra1.stepper(&noisy, 0.0, start, 1e300, &mut r).map(|_| ()),
    ] {
        assert!(
            matches!(got, Err(Error::Run(RunError::TooManySteps { .. }))),
            "{got:?}"
        );
    }
    // the budget counts the steps taken: the 20 nominal steps of [0, 1] fit 21, the steps
    // shortened at the switches (every 0.185) do not
    let switching = SquareWaveOscillator {
        period: 0.37,
        k_hi: 2.0,
        k_lo: 1.0,
    };
    let budget = SdeSolver::new(Sra1, 0.05).unwrap().max_steps(21).unwrap();
    let mut stepper = budget.stepper(&switching, 0.0, start, 1.0, &mut r).unwrap();
    let got = stepper.advance_to(1.0);
    assert!(
        matches!(got, Err(Error::Run(RunError::TooManySteps { max_steps: 21, time })) if time > 0.9 && time < 1.0),
        "{got:?}"
    );
    assert_eq!(stepper.steps(), 21);
    assert!(SdeSolver::new(Sra1, 0.05)
        .unwrap()
        .max_steps(26)
        .unwrap()
        .solve_to_grid(&switching, start, &[0.0, 1.0], &mut r)
        .is_ok());
}

fn special_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(f64::MAX),
        Just(-1.0),
        Just(1.0),
        -10.0f64..10.0,
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Any f64 for the step, the grid and the initial state: a result or a named error,
    /// never a panic (runs that would take more than 10⁵ steps are skipped).
    #[test]
    fn bad_input_never_panics(
        h in special_f64(),
        g0 in special_f64(),
        g1 in special_f64(),
        g2 in special_f64(),
        x in special_f64(),
        v in special_f64(),
        len in 0usize..4,
    ) {
        let grid = [g0, g1, g2];
        let grid = &grid[..len.min(3)];
        let span = if grid.len() >= 2 { grid[grid.len() - 1] - grid[0] } else { 0.0 };
        prop_assume!(span / h <= 1e5 || (span / h).is_nan());
        if grid.len() >= 2 {
            let q = (grid[1] - grid[0]) / h;
            prop_assume!(q <= 1e5 || q.is_nan());
        }
        let x0 = State::<2>::new(x, v);
        let mut r = rng(0, 0);
        match SdeSolver::new(Sra1, h) {
            Err(e) => {
                let named = matches!(e, Error::Config(ConfigError::NotFinite { .. }) | Error::Config(ConfigError::NotPositive { .. }));
                prop_assert!(named, "unexpected error {:?}", e);
            }
            Ok(s) => {
                match s.solve_to_grid(&SmoothOscillator, x0, grid, &mut r) {
                    Ok(xs) => prop_assert_eq!(xs.len(), grid.len()),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
                if grid.len() >= 2 {
                    let _ = s.solve(&SmoothOscillator, grid[0], x0, grid[1], &mut r);
                }
            }
        }
        // Brownian paths from arbitrary parameters
        let _ = BrownianPath::<1>::sample(g0, h, len * 3, &mut r);
    }
}

// ---------------------------------------------------------------------------------------
// The stepping contract on SDE paths
// ---------------------------------------------------------------------------------------

/// A run through the `Stepper` trait (the stepper owns its RNG) is bit for bit the run of
/// `SdeSolver::solve`, for every scheme; a reset state is a fresh start.
#[test]
fn sde_stepper_follows_the_contract_bit_for_bit() {
    use geardyn::integrate::Stepper as _;
    fn check<Sch: SdeScheme>(scheme: Sch) {
        let sys = LinearOscillator {
            c: 0.3,
            k: 4.0,
            sqrt_r: 0.5,
        };
        let solver = SdeSolver::new(scheme, 0.01).unwrap();
        let x0 = State::<2>::new(0.5, 0.0);
        let solved = solver.solve(&sys, 0.0, x0, 2.0, &mut rng(5, 1)).unwrap();
        let stepper = solver.stepper(&sys, 0.0, x0, 2.0, rng(5, 1)).unwrap();
        assert_eq!(stepper.solve().unwrap(), solved, "{scheme:?}");
        let grid = [0.0, 0.5, 1.25, 2.0];
        let on_grid = solver
            .solve_to_grid(&sys, x0, &grid, &mut rng(5, 2))
            .unwrap();
        let stepper = solver.stepper(&sys, 0.0, x0, 2.0, rng(5, 2)).unwrap();
        assert_eq!(stepper.solve_to_grid(&grid).unwrap(), on_grid);
        // moving the stop time and resetting the state in between
        let mut st = solver.stepper(&sys, 0.0, x0, 1.0, rng(5, 3)).unwrap();
        st.advance_to(1.0).unwrap();
        st.set_stop_time(2.0).unwrap();
        *st.state_mut() = x0;
        st.advance_to(2.0).unwrap();
        assert!(st.state().iter().all(|v| v.is_finite()));
        assert!(matches!(
            st.set_stop_time(1.5),
            Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
        ));
    }
    check(EulerMaruyama);
    check(SymplecticEuler::default());
    check(StochasticHeun);
    check(Milstein);
    check(Sra1);
    check(Sra3);
    // one output time asks for the initial state only, as for RK4
    let solver = SdeSolver::new(Sra1, 0.01).unwrap();
    let x0 = State::<2>::new(0.5, 0.0);
    assert_eq!(
        solver
            .solve_to_grid(&SmoothOscillator, x0, &[0.0], &mut rng(0, 0))
            .unwrap(),
        vec![x0]
    );
}

/// Poincaré sections of an SDE path: the crossings observer on the stepper equals the
/// section of the recorded path.
#[test]
fn sde_paths_get_sections() {
    use geardyn::analysis::Hyperplane;
    use geardyn::integrate::{observe, Direction};
    let sys = LinearOscillator {
        c: 0.3,
        k: 4.0,
        sqrt_r: 0.5,
    };
    let solver = SdeSolver::new(Sra1, 0.01).unwrap();
    let x0 = State::<2>::new(0.5, 0.0);
    let plane = Hyperplane::coordinate(0, 0.0, Direction::Rising).unwrap();
    let path = solver.solve(&sys, 0.0, x0, 20.0, &mut rng(9, 0)).unwrap();
    let recorded = plane.from_samples(&sys, &path).unwrap();
    let mut crossings = plane.crossings(&sys);
    let mut st = solver.stepper(&sys, 0.0, x0, 20.0, rng(9, 0)).unwrap();
    observe(&mut st, &mut crossings).unwrap();
    let observed = crossings.into_section();
    assert_eq!(observed, recorded);
    // about one rising crossing per period 2π/√(k − c²/4) ≈ 3.15
    assert!(
        observed.len() >= 3 && observed.len() <= 12,
        "{}",
        observed.len()
    );
    assert!(observed
        .states
        .iter()
        .all(|x| x[0].abs() < 1e-3 && x[1] > 0.0));
}
