//! Response PDFs without sampling: Gaussian solution, grid path integration, correction.

mod common;

use geardyn::excitation::{Constant, FourierSeries, Harmonic, WhiteNoise};
use geardyn::mesh::{Backlash, FourierStiffness, MeshStiffness, SquareWave, ViscousDamping};
use geardyn::pi::{
    transition, BivariateNormal, Density, DensityInterpolation, Eta, EtaOptions, Gaussian,
    GaussianForm, Jacobian, PathIntegration, PhaseGrid, PiOptions, Timing,
};
use geardyn::special::{erfc, normal_cdf};
use geardyn::system::{Linearise, LoadInput, State, System, WenYang};
use nalgebra::{Matrix2, Matrix4};

type Linear<K> = geardyn::system::LoadNoise<WenYang<K, Constant>>;

fn linear_const(c: f64, k: f64, r: f64) -> Linear<FourierStiffness> {
    WenYang::new(
        FourierStiffness::new(k, 1.0, &[]).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(0.0).unwrap(),
        Constant::new(0.0).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(r).unwrap())
}

/// Van Loan: exp([[-A, BBᵀ], [0, Aᵀ]] h) → Φ = F22ᵀ, Q = Φ F12.
fn van_loan(c: f64, k: f64, r: f64, h: f64) -> (Matrix2<f64>, Matrix2<f64>) {
    let m = Matrix4::new(
        0.0, -1.0, 0.0, 0.0, //
        k, c, 0.0, r, //
        0.0, 0.0, 0.0, -k, //
        0.0, 0.0, 1.0, -c,
    ) * h;
    let e = m.exp();
    let f12 = e.fixed_view::<2, 2>(0, 2).into_owned();
    let f22 = e.fixed_view::<2, 2>(2, 2).into_owned();
    let phi = f22.transpose();
    (phi, phi * f12)
}

fn rel(a: &Matrix2<f64>, b: &Matrix2<f64>) -> f64 {
    let scale = (b[(0, 0)] * b[(1, 1)]).sqrt();
    let mut e: f64 = 0.0;
    e = e.max(((a[(0, 0)] - b[(0, 0)]) / b[(0, 0)]).abs());
    e = e.max(((a[(1, 1)] - b[(1, 1)]) / b[(1, 1)]).abs());
    e = e.max(((a[(0, 1)] - b[(0, 1)]) / scale).abs());
    e
}

#[test]
fn transition_matches_van_loan_in_every_regime() {
    // under-, critically, over-damped, no contact, undamped free, negative stiffness
    for &(c, k) in &[
        (0.3, 1.0),
        (2.0, 1.0),
        (3.0, 1.0),
        (0.4, 0.0),
        (0.0, 0.0),
        (0.5, -0.2),
    ] {
        for &h in &[0.05, 0.5, 2.0] {
            let tr = transition(c, k, 1.3, h);
            let (phi, q) = van_loan(c, k, 1.3, h);
            let e = rel(&tr.cov, &q);
            let ephi = (tr.phi - phi).amax() / phi.amax();
            assert!(
                e < 1e-11 && ephi < 1e-13,
                "c={c} k={k} h={h}: cov {e:e}, phi {ephi:e}"
            );
        }
    }
    // small-step limit r [[h³/3, h²/2], [h²/2, h]]
    let h = 1e-6;
    let tr = transition(0.3, 1.0, 2.0, h);
    assert!((tr.cov[(0, 0)] / (2.0 * h * h * h / 3.0) - 1.0).abs() < 1e-5);
    assert!((tr.cov[(0, 1)] / (h * h) - 1.0).abs() < 1e-5);
    assert!((tr.cov[(1, 1)] / (2.0 * h) - 1.0).abs() < 1e-5);
}

/// Exact covariance of a linear oscillator with piecewise-constant stiffness: one Van Loan
/// exponential per constant segment.
fn exact_cov<S: System<2>>(
    sys: &S,
    c: f64,
    k_of: impl Fn(f64) -> f64,
    r: f64,
    p0: Matrix2<f64>,
    t: f64,
) -> Matrix2<f64> {
    let mut p = p0;
    let mut s = 0.0;
    while s < t {
        let e = sys.next_discontinuity(s).map_or(t, |d| d.min(t));
        // Van Loan on each constant segment, split into pieces <= 0.5 (the exponential of
        // [[-A, BBᵀ], [0, Aᵀ]] h loses accuracy for large |A| h).
        let pieces = ((e - s) / 0.5).ceil().max(1.0);
        let (phi, q) = van_loan(c, k_of(0.5 * (s + e)), r, (e - s) / pieces);
        for _ in 0..pieces as usize {
            p = phi * p * phi.transpose() + q;
        }
        s = e;
    }
    p
}

#[test]
fn gaussian_equals_exact_covariance_for_linear_oscillators() {
    let times = [0.5, 1.3, 3.7, 10.0, 25.0];
    let p0 = Matrix2::new(0.2, 0.05, 0.05, 0.1);
    let p0a = Matrix2::new(0.2, 0.05, 0.05, 0.1);
    // constant stiffness, under- and over-damped
    for &(c, k) in &[(0.3, 1.0), (3.0, 1.0)] {
        let sys = linear_const(c, k, 1.0);
        let sol = Gaussian::new(0.07)
            .unwrap()
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), p0a, &times)
            .unwrap();
        for p in sol.points() {
            let got = p.covariance();
            let ex = exact_cov(&sys, c, |_| k, 1.0, p0, p.t());
            let e = rel(&got, &ex);
            assert!(e < 1e-8, "c={c} k={k} t={}: {e:e}", p.t());
        }
    }
    // square-wave stiffness
    let sys = square_oscillator((1.5, 0.8), 0.3, 1.0, Constant::new(0.5).unwrap());
    let sol = Gaussian::new(0.07)
        .unwrap()
        .solve(&sys, 0.0, State::<2>::zeros(), p0a, &times)
        .unwrap();
    let mut worst: f64 = 0.0;
    for p in sol.points() {
        let got = p.covariance();
        let ex = exact_cov(
            &sys,
            0.3,
            |t| sys.inner().mesh().stiffness().stiffness(t),
            1.0,
            p0,
            p.t(),
        );
        worst = worst.max(rel(&got, &ex));
    }
    eprintln!("gaussian vs exact (square wave): max rel error {worst:e}");
    assert!(worst < 1e-8);
}

use geardyn::testing::Duffing;

/// The output times of `Gaussian::solve`: the start time reports the initial moments, a
/// repeated time the same point again, and the steps are those of the distinct times; on
/// a square-wave stiffness (switches at 1.2, 2, 3.2) the mean agrees with a fine run to the
/// RK4 error (measured 5e-7 at step 0.07).
#[test]
fn gaussian_reports_the_start_and_repeated_times() {
    let sys = square_oscillator((1.5, 0.8), 0.3, 1.0, Constant::new(0.5).unwrap());
    let p0 = Matrix2::new(0.2, 0.05, 0.05, 0.1);
    let x0 = State::<2>::new(1.0, 0.0);
    for form in [GaussianForm::Thesis, GaussianForm::Statistical] {
        let g = Gaussian::new(0.07).unwrap().with_form(form);
        let repeated = g
            .solve(&sys, 0.0, x0, p0, &[0.0, 0.0, 1.3, 1.3, 3.7])
            .unwrap();
        let distinct = g.solve(&sys, 0.0, x0, p0, &[1.3, 3.7]).unwrap();
        let pts = repeated.points();
        assert_eq!(pts.len(), 5);
        assert_eq!((pts[0].mean(), pts[0].covariance()), (x0, p0));
        assert_eq!(pts[0], pts[1]);
        assert_eq!(pts[2], pts[3]);
        assert_eq!(&pts[3..], distinct.points());
        assert_eq!(repeated.steps(), distinct.steps());
        let fine = Gaussian::new(1e-3)
            .unwrap()
            .with_form(form)
            .solve(&sys, 0.0, x0, p0, &[3.7])
            .unwrap();
        let e = (pts[4].mean() - fine.points()[0].mean()).amax();
        eprintln!("{form:?}: mean at 3.7, step 0.07 against 1e-3: {e:.2e}");
        assert!(e < 1e-5, "{form:?}: {e:e}");
        assert!(g.solve(&sys, 0.0, x0, p0, &[]).unwrap().points().is_empty());
        assert!(g.solve(&sys, 0.0, x0, p0, &[1.0, 0.5]).is_err());
        assert!(g.solve(&sys, 0.0, x0, p0, &[-0.1]).is_err());
    }
}

/// L1 distance between the grid x-marginal and an exact (unnormalised) density of x,
/// normalised on a fine grid.
fn l1_x(d: &Density, exact: impl Fn(f64) -> f64) -> f64 {
    let g = d.grid();
    let (lo, hi) = (g.x(0), g.x(g.nx() - 1));
    let n = 20_000;
    let h = (hi - lo) / n as f64;
    let z: f64 = (0..=n).map(|i| exact(lo + i as f64 * h) * h).sum();
    let m = d.marginal_x();
    (0..g.nx())
        .map(|i| (m[i] - exact(g.x(i)) / z).abs() * g.dx())
        .sum()
}

/// Run to (near) stationarity and return the x-marginal L1 error and the run report.
#[allow(clippy::too_many_arguments)]
fn stationary<S: Linearise + Sync>(
    sys: &S,
    n: usize,
    xr: (f64, f64),
    vr: (f64, f64),
    dt: f64,
    t_end: f64,
    interp: DensityInterpolation,
    exact: impl Fn(f64) -> f64,
) -> (f64, geardyn::pi::PiRunReport) {
    let grid = PhaseGrid::new(xr, n, vr, n).unwrap();
    let pi = PathIntegration::new(
        sys,
        grid,
        0.0,
        dt,
        Timing::Autonomous,
        PiOptions::new().interpolation(interp),
    )
    .unwrap();
    let p0 = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 1.0)).unwrap();
    let mut st = pi.start(Density::from_normal(grid, &p0).unwrap()).unwrap();
    let rep = pi.advance(&mut st, (t_end / dt).round() as u64).unwrap();
    (l1_x(st.density(), exact), rep)
}

#[test]
fn grid_pi_backlash_stationary_density() {
    let (c, b, f0, r) = (0.5, 0.5, 0.2, 1.0);
    let sys = WenYang::new(
        FourierStiffness::new(1.0, 1.0, &[]).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(b).unwrap(),
        Constant::new(f0).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(r).unwrap());
    let bl = Backlash::new(b).unwrap();
    let exact = |x: f64| (-(2.0 * c / r) * (bl.potential(x) - f0 * x)).exp();
    let (e, rep) = stationary(
        &sys,
        100,
        (-7.0, 7.5),
        (-5.5, 5.5),
        0.1,
        40.0,
        DensityInterpolation::Cubic,
        exact,
    );
    eprintln!("backlash stationary: L1 {e:.3e}; report {rep:?}");
    assert!(e < 1e-2, "L1 {e}");
    assert!(rep.max_mass_error < 1e-10);
}

/// The step's product runs over blocks of rows in parallel: the density and the report
/// (its clipped mass summed block by block) are the same bit for bit on 1, 2 or 3
/// threads, on a periodic operator with clipping (cubic interpolation).
#[cfg(feature = "rayon")]
#[test]
fn grid_pi_is_the_same_on_any_number_of_threads() {
    let sys = WenYang::new(
        SquareWave::new(1.5, 0.8, 2.0, 0.6).unwrap(),
        ViscousDamping::new(0.5).unwrap(),
        Backlash::new(0.5).unwrap(),
        Constant::new(0.2).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(1.0).unwrap());
    let grid = PhaseGrid::new((-7.0, 7.5), 90, (-5.5, 5.5), 110).unwrap();
    let opts = PiOptions::new().interpolation(DensityInterpolation::Cubic);
    let pi =
        PathIntegration::new(&sys, grid, 0.0, 0.1, Timing::Periodic { period: 2.0 }, opts).unwrap();
    let p0 = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 1.0)).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut st = pi.start(Density::from_normal(grid, &p0).unwrap()).unwrap();
            let rep = pi.advance(&mut st, 60).unwrap();
            (st.density().values().to_vec(), rep)
        })
    };
    let (one, rep1) = run(1);
    assert!(
        rep1.max_clipped > 0.0,
        "the run must clip for the check to bite"
    );
    for threads in [2, 3] {
        let (p, rep) = run(threads);
        assert!(
            p.iter().zip(&one).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{threads} threads"
        );
        assert_eq!(rep, rep1, "{threads} threads");
    }
}

#[test]
fn grid_pi_duffing_stationary_density() {
    let sys = Duffing {
        c: 0.5,
        k: 1.0,
        eps: 0.5,
        r: 1.0,
    };
    let exact =
        |x: f64| (-(2.0 * sys.c / sys.r) * (sys.k * x * x / 2.0 + sys.eps * x.powi(4) / 4.0)).exp();
    let (e, rep) = stationary(
        &sys,
        100,
        (-4.5, 4.5),
        (-5.5, 5.5),
        0.1,
        40.0,
        DensityInterpolation::Cubic,
        exact,
    );
    eprintln!("duffing stationary: L1 {e:.3e}; report {rep:?}");
    assert!(e < 1e-2, "L1 {e}");
    assert!(rep.max_mass_error < 1e-10);
}

#[test]
fn grid_pi_linear_transient_matches_exact_covariance() {
    // Constant and square-wave (periodic operator reuse) stiffness.
    let (c, r) = (0.5, 1.0);
    let sq_sys = square_oscillator((1.5, 0.8), c, r, Constant::new(0.0).unwrap());
    let grid = PhaseGrid::new((-5.0, 5.0), 100, (-5.0, 5.0), 100).unwrap();
    let p0a = Matrix2::new(0.1, 0.0, 0.0, 0.1);
    let init = BivariateNormal::new(State::<2>::new(1.5, 0.0), p0a).unwrap();
    let dt = 0.1;
    let times = [1.0, 3.0, 6.0];
    let pi = PathIntegration::new(
        &sq_sys,
        grid,
        0.0,
        dt,
        Timing::Periodic { period: 2.0 },
        PiOptions::new(),
    )
    .unwrap();
    assert_eq!(pi.operators(), 20);
    let mut st = pi
        .start(Density::from_normal(grid, &init).unwrap())
        .unwrap();
    let g = Gaussian::new(0.01)
        .unwrap()
        .solve(&sq_sys, 0.0, State::<2>::new(1.5, 0.0), p0a, &times)
        .unwrap();
    let mut worst: f64 = 0.0;
    for p in g.points() {
        let steps = ((p.t() - st.t()) / dt).round() as u64;
        let rep = pi.advance(&mut st, steps).unwrap();
        assert!(rep.max_mass_error < 1e-10);
        let cov = st.density().covariance();
        let ex = p.covariance();
        let m = st.density().mean();
        let e = [
            ((cov[(0, 0)] - ex[(0, 0)]) / ex[(0, 0)]).abs(),
            ((cov[(1, 1)] - ex[(1, 1)]) / ex[(1, 1)]).abs(),
            ((cov[(0, 1)] - ex[(0, 1)]) / (ex[(0, 0)] * ex[(1, 1)]).sqrt()).abs(),
            (m[0] - p.mean()[0]).abs() / ex[(0, 0)].sqrt(),
            (m[1] - p.mean()[1]).abs() / ex[(1, 1)].sqrt(),
        ];
        let w = e.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "linear transient t={}: rel errors var_x/var_v/cov/mean_x/mean_v {e:?}",
            p.t()
        );
        worst = worst.max(w);
    }
    assert!(worst < 2e-2, "worst {worst}");
}

#[test]
fn grid_pi_converges_under_refinement() {
    let sys = Duffing {
        c: 0.5,
        k: 1.0,
        eps: 0.5,
        r: 1.0,
    };
    let exact =
        |x: f64| (-(2.0 * sys.c / sys.r) * (sys.k * x * x / 2.0 + sys.eps * x.powi(4) / 4.0)).exp();
    let mut errs = Vec::new();
    for &(n, dt) in &[(40usize, 0.4), (70, 0.2), (130, 0.1)] {
        let (e, _) = stationary(
            &sys,
            n,
            (-4.5, 4.5),
            (-5.5, 5.5),
            dt,
            40.0,
            DensityInterpolation::Linear,
            exact,
        );
        errs.push(e);
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("refinement (linear interpolation, grid ~x2 and dt /2 per level): L1 {errs:?}, observed orders {orders:?}");
    // With Δx ∝ Δt the interpolation error O(Δx²) per step and the short-time kernel's
    // O(Δt²) per step both give a global error O(Δt): order 1. Measured: 0.25 from the
    // coarsest level (pre-asymptotic), then 0.76 (and 0.81 for one more level, 250 nodes
    // at Δt = 0.05).
    assert!(errs[0] > errs[1] && errs[1] > errs[2]);
    assert!(orders[1] > orders[0], "{orders:?}");
    assert!((0.6..1.3).contains(&orders[1]), "{orders:?}");
}

#[test]
fn grid_pi_named_errors() {
    let sys = linear_const(0.5, 1.0, 1.0);
    let grid = PhaseGrid::new((-5.0, 5.0), 60, (-5.0, 5.0), 60).unwrap();
    // step too small for the grid: sigma_v = sqrt(r dt) = 0.01 << dv
    let e = PathIntegration::new(&sys, grid, 0.0, 1e-4, Timing::Autonomous, PiOptions::new())
        .unwrap_err();
    assert!(
        matches!(
            e,
            geardyn::Error::Config(geardyn::ConfigError::GridTooCoarse { axis: "v", .. })
        ),
        "{e}"
    );
    // period not a multiple of the step
    let e = PathIntegration::new(
        &sys,
        grid,
        0.0,
        0.3,
        Timing::Periodic { period: 1.0 },
        PiOptions::new(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        geardyn::Error::Config(geardyn::ConfigError::PeriodNotMultiple { .. })
    ));
    // no noise
    let quiet = linear_const(0.5, 1.0, 0.0);
    assert!(
        PathIntegration::new(&quiet, grid, 0.0, 0.1, Timing::Autonomous, PiOptions::new()).is_err()
    );
    // density leaving the grid: fast drift towards the edge
    let pi =
        PathIntegration::new(&sys, grid, 0.0, 0.1, Timing::Autonomous, PiOptions::new()).unwrap();
    let p0 = BivariateNormal::new(
        State::<2>::new(4.0, 4.0),
        Matrix2::new(0.05, 0.0, 0.0, 0.05),
    )
    .unwrap();
    let mut st = pi.start(Density::from_normal(grid, &p0).unwrap()).unwrap();
    let e = pi.advance(&mut st, 50).unwrap_err();
    assert!(
        matches!(
            e,
            geardyn::Error::Run(geardyn::RunError::MassLeftGrid { .. })
        ),
        "{e}"
    );
    assert!((st.density().mass() - 1.0).abs() < 1e-12);
    // singular covariance
    assert!(matches!(
        BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 1.0, 1.0, 1.0)),
        Err(geardyn::Error::Run(
            geardyn::RunError::SingularCovariance { .. }
        ))
    ));
}

#[test]
fn bivariate_normal_has_the_two_rho_term() {
    let p =
        BivariateNormal::new(State::<2>::new(0.3, -0.2), Matrix2::new(2.0, 0.9, 0.9, 1.0)).unwrap();
    let h = 0.02;
    let (mut m, mut mp) = (0.0, 0.0);
    for i in -600..=600 {
        for j in -600..=600 {
            let (x, v) = (0.3 + i as f64 * h, -0.2 + j as f64 * h);
            m += p.density(x, v) * h * h;
            mp += p.density_as_printed(x, v) * h * h;
        }
    }
    assert!((m - 1.0).abs() < 1e-8, "{m}");
    assert!(
        (mp - 1.0).abs() > 1e-2,
        "printed Eq. 4.10 is not normalised: {mp}"
    );
}

#[test]
fn eta_fit_recovers_a_known_correction() {
    let (period, split) = (0.01, 0.0015);
    let truth = Eta::new(
        1.15,
        0.85,
        2.0 * std::f64::consts::PI / period * 0.5,
        period,
        split,
        0.0,
    )
    .unwrap();
    let t: Vec<f64> = (0..400).map(|j| 0.25 + j as f64 * 0.05 / 400.0).collect();
    let chi: Vec<f64> = t.iter().map(|&s| 1.0 + 0.2 * (700.0 * s).sin()).collect();
    let zeta: Vec<f64> = t
        .iter()
        .zip(&chi)
        .map(|(&s, c)| truth.value(s) * c + 1e-3)
        .collect();
    let opts = EtaOptions::new(period, split, 0.0).unwrap();
    let fit = Eta::fit(&t, &chi, &zeta, &opts).unwrap();
    eprintln!(
        "eta fit: {:?}, kappa {}, training error {:.2e} (uncorrected {:.2e})",
        fit.eta.parameters(),
        fit.kappa,
        fit.training_error,
        fit.uncorrected_error
    );
    assert!(fit.training_error < 1e-2);
    assert!(fit.training_error < 0.1 * fit.uncorrected_error);
}

#[test]
#[allow(clippy::excessive_precision)]
fn erfc_matches_reference_values() {
    // mpmath, 20 digits
    let refs = [
        (0.1, 0.887_537_083_981_715_1),
        (0.3, 0.671_373_240_540_872_6),
        (0.5, 0.479_500_122_186_953_46),
        (1.0, 0.157_299_207_050_285_13),
        (2.0, 0.004_677_734_981_047_266),
        (3.0, 2.209_049_699_858_544_1e-5),
        (4.0, 1.541_725_790_028_001_9e-8),
        (5.0, 1.537_459_794_428_034_9e-12),
        (10.0, 2.088_487_583_762_544_8e-45),
        (-0.2, 1.222_702_589_210_478_5),
        (-1.0, 1.842_700_792_949_714_9),
        (-3.0, 1.999_977_909_503_001_4),
    ];
    for (x, e) in refs {
        let got = erfc(x);
        assert!(
            ((got - e) / e).abs() < 1e-14,
            "erfc({x}) = {got:e}, want {e:e}"
        );
    }
    assert_eq!(erfc(0.0), 1.0);
    assert_eq!(erfc(40.0), 0.0);
    assert!(erfc(f64::NAN).is_nan());
    assert!((normal_cdf(1.0) - 0.841_344_746_068_542_9).abs() < 1e-15);
}

#[test]
fn dead_zone_moments_match_quadrature() {
    let (b, m, s) = (0.5, 0.3, 0.8);
    let n = 200_000;
    let (lo, hi) = (m - 12.0 * s, m + 12.0 * s);
    let h = (hi - lo) / n as f64;
    let mut eg = 0.0;
    for i in 0..n {
        let x = lo + (i as f64 + 0.5) * h;
        let w =
            (-0.5 * ((x - m) / s).powi(2)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt()) * h;
        eg += w * (x - x.clamp(-b, b));
    }
    let zone = Backlash::new(b).unwrap();
    let (g, d) = zone.gaussian_moments(m, s);
    assert!((g - eg).abs() < 1e-9, "{g} {eg}");
    // E[g'] = d E[g] / dm
    let e = 1e-5;
    let fd = (zone.gaussian_moments(m + e, s).0 - zone.gaussian_moments(m - e, s).0) / (2.0 * e);
    assert!((d - fd).abs() < 1e-9, "{d} {fd}");
    // deterministic limit and no backlash
    assert_eq!(zone.gaussian_moments(0.7, 0.0), (0.7 - b, 1.0));
    assert_eq!(zone.gaussian_moments(0.2, 0.0), (0.0, 0.0));
}

#[test]
fn statistical_linearisation_is_exact_for_linear_oscillators() {
    let times = [0.5, 1.3, 3.7, 10.0];
    let p0 = Matrix2::new(0.2, 0.05, 0.05, 0.1);
    let p0a = Matrix2::new(0.2, 0.05, 0.05, 0.1);
    for &(c, k) in &[(0.3, 1.0), (3.0, 1.0)] {
        let sys = linear_const(c, k, 1.0);
        let sol = Gaussian::new(1e-3)
            .unwrap()
            .with_form(GaussianForm::Statistical)
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), p0a, &times)
            .unwrap();
        let thesis = Gaussian::new(1e-3)
            .unwrap()
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), p0a, &times)
            .unwrap();
        for (p, q) in sol.points().iter().zip(thesis.points()) {
            let got = p.covariance();
            let ex = exact_cov(&sys, c, |_| k, 1.0, p0, p.t());
            let e = rel(&got, &ex);
            assert!(e < 1e-8, "c {c} t {} rel {e:e}", p.t());
            let (m, mq) = (p.mean(), q.mean());
            assert!((m[0] - mq[0]).abs() < 1e-10 && (m[1] - mq[1]).abs() < 1e-10);
        }
    }
}

#[test]
fn statistical_linearisation_on_the_backlash_oscillator() {
    // ẍ + c ẋ + k g(x) = f0 + ξ: exact stationary density p ∝ exp(−(2c/r)(v²/2 + kG(x) − f0 x)).
    let (c, b, f0, r) = (0.5, 0.5, 0.2, 1.0);
    let sys = WenYang::new(
        FourierStiffness::new(1.0, 1.0, &[]).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(b).unwrap(),
        Constant::new(f0).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(r).unwrap());
    let bl = Backlash::new(b).unwrap();
    let p = |x: f64| (-(2.0 * c / r) * (bl.potential(x) - f0 * x)).exp();
    let (lo, hi, n) = (-40.0, 40.0, 400_000);
    let h = (hi - lo) / n as f64;
    let (mut z, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let x = lo + (i as f64 + 0.5) * h;
        let w = p(x);
        z += w;
        m1 += w * x;
        m2 += w * x * x;
    }
    let (mean, var) = (m1 / z, m2 / z - (m1 / z).powi(2));
    let var_v = r / (2.0 * c);
    let t = [120.0];
    let start = Matrix2::new(1e-4, 0.0, 0.0, 1e-4);
    let sl = Gaussian::new(0.01)
        .unwrap()
        .with_form(GaussianForm::Statistical)
        .solve(&sys, 0.0, State::<2>::zeros(), start, &t)
        .unwrap()
        .points()[0];
    let th = Gaussian::new(0.01)
        .unwrap()
        .solve(&sys, 0.0, State::<2>::zeros(), start, &t)
        .unwrap()
        .points()[0];
    let e_mean = |g: f64| ((g - mean) / mean).abs();
    let e_var = |g: f64| ((g - var) / var).abs();
    eprintln!(
        "backlash oscillator: exact mean {mean:.5} var {var:.5}; statistical {:.5} {:.5} (var_v {:.5}); thesis form {:.5} {:.5}",
        sl.mean()[0],
        sl.var_x(),
        sl.var_v(),
        th.mean()[0],
        th.var_x()
    );
    // A Gaussian closure: mean within 2 %, variances within 2 % (measured 1.0 %, 1.2 %).
    assert!(e_mean(sl.mean()[0]) < 0.02);
    assert!(e_var(sl.var_x()) < 0.02);
    assert!(((sl.var_v() - var_v) / var_v).abs() < 0.02);
    // The frozen-path form is far off (mean b + f0/k = 0.7, variance r/(2ck) = 1).
    assert!(e_mean(th.mean()[0]) > 10.0 * e_mean(sl.mean()[0]));
    assert!(e_var(th.var_x()) > 10.0 * e_var(sl.var_x()));
}

// ---------------------------------------------------------------------------------------
// Additive harmonic forcing by Strang splitting (PiOptions::forcing, PathIntegration::kick)
// ---------------------------------------------------------------------------------------

fn kick_setup(interp: DensityInterpolation) -> (PathIntegration, PhaseGrid) {
    let sys = linear_const(0.5, 1.0, 1.0);
    let grid = PhaseGrid::new((-5.0, 5.0), 41, (-6.0, 6.0), 121).unwrap();
    let pi = PathIntegration::new(
        &sys,
        grid,
        0.0,
        0.1,
        Timing::Autonomous,
        PiOptions::new().interpolation(interp),
    )
    .unwrap();
    (pi, grid)
}

#[test]
fn kick_is_an_exact_translation() {
    for interp in [DensityInterpolation::Cubic, DensityInterpolation::Linear] {
        let (pi, grid) = kick_setup(interp);
        let n0 = BivariateNormal::new(State::<2>::new(0.3, -0.4), Matrix2::new(0.8, 0.2, 0.2, 0.4))
            .unwrap();
        let d0 = Density::from_normal(grid, &n0).unwrap();
        // Whole cells: the values move by exactly three nodes.
        let mut st = pi.start(d0.clone()).unwrap();
        let rep = pi.kick(&mut st, 3.0 * grid.dv()).unwrap();
        let (a, b) = (d0.values(), st.density().values());
        let lost_edge: f64 = (0..grid.nx())
            .flat_map(|i| (grid.nv() - 3..grid.nv()).map(move |k| (i, k)))
            .map(|(i, k)| a[grid.index(i, k)])
            .sum::<f64>()
            * grid.cell();
        let scale = 1.0 - lost_edge;
        for i in 0..grid.nx() {
            for k in 3..grid.nv() {
                let (x, y) = (b[grid.index(i, k)] * scale, a[grid.index(i, k - 3)]);
                assert!((x - y).abs() <= 1e-13 * a.iter().copied().fold(0.0, f64::max));
            }
        }
        assert!((rep.lost - lost_edge).abs() < 1e-13, "{rep:?} {lost_edge}");
        // A fractional shift: the mass is conserved, the mean moves by exactly dv, and the
        // covariance is unchanged (cubic: the kernel reproduces quadratics) or grows by
        // exactly s(1 − s) Δẋ² (linear).
        let mut st = pi.start(d0.clone()).unwrap();
        let (m0, c0) = (d0.mean(), d0.covariance());
        let dv = 0.37 * grid.dv();
        let rep = pi.kick(&mut st, dv).unwrap();
        let (m1, c1) = (st.density().mean(), st.density().covariance());
        eprintln!("{interp:?} kick: {rep:?}, mean {m0:?} -> {m1:?}, cov {c0:?} -> {c1:?}");
        assert!(rep.lost.abs() < 1e-10, "{rep:?}");
        assert!(rep.clipped < 1e-12, "{rep:?}");
        assert!((m1[1] - m0[1] - dv).abs() < 1e-10, "{m0:?} {m1:?}");
        assert!((m1[0] - m0[0]).abs() < 1e-12);
        let extra = match interp {
            DensityInterpolation::Linear => 0.37 * 0.63 * grid.dv() * grid.dv(),
            _ => 0.0,
        };
        assert!(
            (c1[(1, 1)] - c0[(1, 1)] - extra).abs() < 1e-9,
            "{c0:?} {c1:?}"
        );
        assert!((c1[(0, 1)] - c0[(0, 1)]).abs() < 1e-9);
        assert!((c1[(0, 0)] - c0[(0, 0)]).abs() < 1e-12);
    }
}

#[test]
fn kick_rejects_bad_input() {
    let (pi, grid) = kick_setup(DensityInterpolation::Cubic);
    let n0 = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 1.0)).unwrap();
    let mut st = pi.start(Density::from_normal(grid, &n0).unwrap()).unwrap();
    let before = st.density().clone();
    for dv in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            pi.kick(&mut st, dv),
            Err(geardyn::Error::Config(geardyn::ConfigError::NotFinite {
                name: "dv",
                ..
            }))
        ));
    }
    // Pushing the density off the grid: named error, state unchanged.
    assert!(matches!(
        pi.kick(&mut st, 8.0),
        Err(geardyn::Error::Run(geardyn::RunError::MassLeftGrid { .. }))
    ));
    assert_eq!(st.density(), &before);
    // A state of another grid.
    let other = PhaseGrid::new((-5.0, 5.0), 40, (-6.0, 6.0), 121).unwrap();
    let (pi2, _) = kick_setup(DensityInterpolation::Linear);
    let _ = pi2;
    let d = Density::from_normal(other, &n0).unwrap();
    assert!(pi.start(d).is_err());
}

fn kick_setup_cached() -> &'static (PathIntegration, PhaseGrid) {
    static CACHE: std::sync::OnceLock<(PathIntegration, PhaseGrid)> = std::sync::OnceLock::new();
    CACHE.get_or_init(|| kick_setup(DensityInterpolation::Cubic))
}

proptest::proptest! {
    #![proptest_config(common::prop_config(128))]
    #[test]
    fn kick_never_panics_and_conserves_mass(dv in proptest::num::f64::ANY) {
        let (pi, grid) = kick_setup_cached();
        let (pi, grid) = (pi, *grid);
        let n0 = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 0.5)).unwrap();
        let mut st = pi.start(Density::from_normal(grid, &n0).unwrap()).unwrap();
        match pi.kick(&mut st, dv) {
            Ok(rep) => {
                proptest::prop_assert!((st.density().mass() - 1.0).abs() < 1e-12);
                if dv.abs() < 1.0 {
                    proptest::prop_assert!(rep.lost.abs() < 1e-10, "{:?}", rep);
                }
            }
            Err(e) => proptest::prop_assert!(
                !dv.is_finite() || dv.abs() > 1.0,
                "{e}"
            ),
        }
    }

    #[test]
    fn forcing_options_never_panic(
        a in proptest::num::f64::ANY,
        w in proptest::num::f64::ANY,
        p in proptest::num::f64::ANY,
        x in proptest::num::f64::ANY,
        v in proptest::num::f64::ANY,
    ) {
        if let Ok(h) = Harmonic::new(a, w, p) {
            let o = PiOptions::new().forcing(h);
            proptest::prop_assert_eq!(o.forcing_term(), Some(h));
            proptest::prop_assert_eq!(o.forcing_linearisation(), None);
            match PiOptions::new().forcing_linearised(h, State::<2>::new(x, v)) {
                Ok(o) => {
                    proptest::prop_assert!(x.is_finite() && v.is_finite());
                    proptest::prop_assert_eq!(o.forcing_term(), Some(h));
                    let about = State::<2>::new(x, v);
                    proptest::prop_assert_eq!(o.forcing_linearisation(), Some(about));
                }
                Err(geardyn::Error::Config(geardyn::ConfigError::NotFinite { name, value })) => {
                    proptest::prop_assert_eq!(name, "about");
                    proptest::prop_assert!(!value.is_finite());
                    proptest::prop_assert!(!x.is_finite() || !v.is_finite());
                }
                Err(e) => proptest::prop_assert!(false, "unexpected error {e:?}"),
            }
        }
    }
}

/// Square-wave stiffness `(k_double, k_single)` of period 2 (double-tooth share 0.6),
/// damping `c`, noise intensity `r`, no backlash, load `load`.
fn square_oscillator<F: geardyn::excitation::Signal>(
    k: (f64, f64),
    c: f64,
    r: f64,
    load: F,
) -> geardyn::system::LoadNoise<WenYang<SquareWave, F>> {
    WenYang::new(
        SquareWave::new(k.0, k.1, 2.0, 0.6).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(0.0).unwrap(),
        load,
    )
    .with_noise(WhiteNoise::from_intensity(r).unwrap())
}

/// Square-wave stiffness 1.5/0.8, `c = 0.5`, `r = 1`, no backlash, load `load`.
fn square_linear<F: geardyn::excitation::Signal>(
    load: F,
) -> geardyn::system::LoadNoise<WenYang<SquareWave, F>> {
    square_oscillator((1.5, 0.8), 0.5, 1.0, load)
}

#[test]
fn split_forcing_matches_exact_moments_of_a_linear_oscillator() {
    // Incommensurate load 0.6 cos(1.3 t + 0.2) against the stiffness period 2: the
    // operators carry the stiffness only, the harmonic enters by the split kicks. The
    // exact mean is the deterministic forced response (RK4, steps 1e-3, landing on the
    // switches); the covariance does not depend on the load (Van Loan per segment).
    let h = Harmonic::new(0.6, 1.3, 0.2).unwrap();
    let full = square_linear(FourierSeries::cosine(0.0, &[h]).unwrap());
    let free = square_linear(Constant::new(0.0).unwrap());
    let grid = PhaseGrid::new((-4.0, 5.0), 100, (-5.0, 5.0), 100).unwrap();
    let p0a = Matrix2::new(0.1, 0.0, 0.0, 0.1);
    let init = BivariateNormal::new(State::<2>::new(1.5, 0.0), p0a).unwrap();
    let dt = 0.1;
    let times = [1.0, 3.0, 6.0];
    let pi = PathIntegration::new(
        &free,
        grid,
        0.0,
        dt,
        Timing::Periodic { period: 2.0 },
        PiOptions::new().forcing(h),
    )
    .unwrap();
    let mut st = pi
        .start(Density::from_normal(grid, &init).unwrap())
        .unwrap();
    let g = Gaussian::new(1e-3)
        .unwrap()
        .solve(&full, 0.0, State::<2>::new(1.5, 0.0), p0a, &times)
        .unwrap();
    let k_of = |t: f64| free.inner().mesh().stiffness().stiffness(t);
    let mut worst: f64 = 0.0;
    for p in g.points() {
        let steps = ((p.t() - st.t()) / dt).round() as u64;
        let rep = pi.advance(&mut st, steps).unwrap();
        assert!(rep.max_mass_error < 1e-10);
        let ex = exact_cov(
            &free,
            0.5,
            k_of,
            1.0,
            Matrix2::new(0.1, 0.0, 0.0, 0.1),
            p.t(),
        );
        let cov = st.density().covariance();
        let m = st.density().mean();
        let e = [
            ((cov[(0, 0)] - ex[(0, 0)]) / ex[(0, 0)]).abs(),
            ((cov[(1, 1)] - ex[(1, 1)]) / ex[(1, 1)]).abs(),
            ((cov[(0, 1)] - ex[(0, 1)]) / (ex[(0, 0)] * ex[(1, 1)]).sqrt()).abs(),
            (m[0] - p.mean()[0]).abs() / ex[(0, 0)].sqrt(),
            (m[1] - p.mean()[1]).abs() / ex[(1, 1)].sqrt(),
        ];
        eprintln!(
            "split forcing t={}: rel errors var_x/var_v/cov/mean_x/mean_v {e:?}; forced mean {:?}",
            p.t(),
            p.mean()
        );
        worst = worst.max(e.iter().copied().fold(0.0, f64::max));
    }
    assert!(worst < 2e-2, "worst {worst}");
}

/// Stiff, lightly damped square-wave oscillators stepped at `Δt = 0.5` with the
/// incommensurate load `4 cos(1.3 t + 0.2)`: stiffness 40/25 (`θ = ω_n Δt ≈ 3.2 / 2.5`,
/// where the linearised forcing translates along `ẋ` and `x` after the step) and 100/90
/// (`θ ≈ 5 / 4.7`, kicks along `ẋ` before and after it). The variation-of-constants
/// forcing gives the exact forced mean; the Strang splitting scales the response by
/// `(θ/2) cot(θ/2)` (≈ 0 and ≈ −3) and misses it by more than σ.
///
/// Measured: worst mean error 3.1e-4 σ and 8.8e-5 σ (linearised) against 1.6 σ and
/// 5.2 σ (Strang).
#[test]
fn linearised_forcing_is_exact_for_a_linear_oscillator_at_any_step() {
    let h = Harmonic::new(4.0, 1.3, 0.2).unwrap();
    for (k, x_range, x0) in [((40.0, 25.0), 1.3, 0.2), ((100.0, 90.0), 0.8, 0.1)] {
        let make = |load: FourierSeries| square_oscillator(k, 0.05, 0.1, load);
        let full = make(FourierSeries::cosine(0.0, &[h]).unwrap());
        let free = make(FourierSeries::cosine(0.0, &[]).unwrap());
        let grid = PhaseGrid::new((-x_range, x_range), 60, (-5.0, 5.0), 60).unwrap();
        let p0 = Matrix2::new(0.005, 0.0, 0.0, 0.3);
        let init = BivariateNormal::new(State::<2>::new(x0, 0.0), p0).unwrap();
        let dt = 0.5;
        let times = [2.0, 5.0, 9.0];
        let exact = Gaussian::new(1e-3)
            .unwrap()
            .solve(&full, 0.0, State::<2>::new(x0, 0.0), p0, &times)
            .unwrap();
        let run = |opts: PiOptions| {
            let opts = opts.substeps(40).unwrap();
            let pi =
                PathIntegration::new(&free, grid, 0.0, dt, Timing::Periodic { period: 2.0 }, opts)
                    .unwrap();
            let mut st = pi
                .start(Density::from_normal(grid, &init).unwrap())
                .unwrap();
            let mut worst: f64 = 0.0;
            for p in exact.points() {
                let steps = ((p.t() - st.t()) / dt).round() as u64;
                let rep = pi.advance(&mut st, steps).unwrap();
                assert!(rep.max_mass_error < 1e-10);
                let (m, cov) = (st.density().mean(), st.density().covariance());
                let e = ((m[0] - p.mean()[0]) / cov[(0, 0)].sqrt())
                    .abs()
                    .max(((m[1] - p.mean()[1]) / cov[(1, 1)].sqrt()).abs());
                eprintln!(
                    "k {k:?}, t = {}: mean {m:?}, exact {:?}, error {e:.2e} σ",
                    p.t(),
                    p.mean()
                );
                worst = worst.max(e);
            }
            worst
        };
        let linearised = run(PiOptions::new()
            .forcing_linearised(h, State::<2>::zeros())
            .unwrap());
        let strang = run(PiOptions::new().forcing(h));
        eprintln!(
            "k {k:?}: worst mean error: linearised {linearised:.2e} σ, Strang {strang:.2e} σ"
        );
        assert!(linearised < 1e-2, "k {k:?}: linearised {linearised}");
        assert!(
            strang > 0.1,
            "k {k:?}: Strang {strang}: the regime does not separate the two"
        );
    }
}

#[test]
fn split_forcing_error_is_second_order() {
    // A harmonic of the stiffness period (ω = π) can also be put in the drift: the
    // difference between the split and the unsplit path integration on the same grid and
    // step isolates the splitting error, which should fall ~4x per halving of Δt.
    let h = Harmonic::new(0.8, core::f64::consts::PI, 0.3).unwrap();
    let full = square_linear(FourierSeries::cosine(0.0, &[h]).unwrap());
    let free = square_linear(Constant::new(0.0).unwrap());
    let grid = PhaseGrid::new((-4.0, 5.0), 70, (-5.0, 5.0), 70).unwrap();
    let init =
        BivariateNormal::new(State::<2>::new(1.5, 0.0), Matrix2::new(0.1, 0.0, 0.0, 0.1)).unwrap();
    let t_end = 4.0;
    let mut diffs = Vec::new();
    for dt in [0.2f64, 0.1] {
        let run = |sys: &dyn Fn() -> PathIntegration| {
            let pi = sys();
            let mut st = pi
                .start(Density::from_normal(grid, &init).unwrap())
                .unwrap();
            pi.advance(&mut st, (t_end / dt).round() as u64).unwrap();
            st.density().clone()
        };
        let split = run(&|| {
            PathIntegration::new(
                &free,
                grid,
                0.0,
                dt,
                Timing::Periodic { period: 2.0 },
                PiOptions::new().forcing(h),
            )
            .unwrap()
        });
        let whole = run(&|| {
            PathIntegration::new(
                &full,
                grid,
                0.0,
                dt,
                Timing::Periodic { period: 2.0 },
                PiOptions::new(),
            )
            .unwrap()
        });
        let (a, b) = (split.mean(), whole.mean());
        let l1: f64 = split
            .values()
            .iter()
            .zip(whole.values())
            .map(|(p, q)| (p - q).abs())
            .sum::<f64>()
            * grid.cell();
        let (ca, cb) = (split.covariance(), whole.covariance());
        let dc = (ca[(0, 0)] - cb[(0, 0)])
            .abs()
            .max((ca[(1, 1)] - cb[(1, 1)]).abs())
            .max((ca[(0, 1)] - cb[(0, 1)]).abs());
        eprintln!("dt {dt}: split mean {a:?}, unsplit mean {b:?}, cov diff {dc:.3e}, L1 {l1:.3e}");
        diffs.push(((a[0] - b[0]).hypot(a[1] - b[1]), dc, l1));
    }
    // The mean and covariance differences are the splitting error alone (the cubic kick
    // moves the mean exactly and keeps the covariance); the L1 difference also holds the
    // interpolation error of the kicks, which grows with their number.
    let order_mean = (diffs[0].0 / diffs[1].0).log2();
    let order_cov = (diffs[0].1 / diffs[1].1).log2();
    eprintln!("splitting error (mean, cov, L1): {diffs:?}; observed orders mean {order_mean:.2}, cov {order_cov:.2}");
    assert!(order_mean > 1.7, "{order_mean}");
    assert!(diffs[1].1 < 1e-3, "{diffs:?}");
}

#[test]
fn liouville_jacobian_equals_central_differences() {
    // Constant damping: `det Dm⁻¹ = e^{cΔt}` exactly; the central differences agree to
    // their truncation error.
    let sys = Duffing {
        c: 0.5,
        k: 1.0,
        eps: 0.5,
        r: 1.0,
    };
    let grid = PhaseGrid::new((-4.0, 4.0), 50, (-4.0, 4.0), 50).unwrap();
    let p0 =
        BivariateNormal::new(State::<2>::new(0.5, 0.0), Matrix2::new(0.5, 0.1, 0.1, 0.8)).unwrap();
    let run = |j: Jacobian| {
        let pi = PathIntegration::new(
            &sys,
            grid,
            0.0,
            0.1,
            Timing::Autonomous,
            PiOptions::new().jacobian(j),
        )
        .unwrap();
        let mut st = pi.start(Density::from_normal(grid, &p0).unwrap()).unwrap();
        pi.advance(&mut st, 20).unwrap();
        st.density().clone()
    };
    let (a, b) = (run(Jacobian::Differences), run(Jacobian::Liouville));
    let l1: f64 = a
        .values()
        .iter()
        .zip(b.values())
        .map(|(p, q)| (p - q).abs())
        .sum::<f64>()
        * grid.cell();
    eprintln!("Liouville vs central differences after 20 steps: L1 {l1:.3e}");
    assert!(l1 < 1e-6, "{l1}");
}

/// The thesis's tentative solution as printed ([`GaussianForm::OneStep`]): for a linear
/// oscillator with constant coefficients started from a zero covariance, the one-step
/// covariance since the start is the exact propagated covariance (Van Loan); with a fixed
/// span it is the exact covariance of one step of that span, at every output time.
#[test]
fn one_step_form_is_the_frozen_step_covariance() {
    use geardyn::pi::OneStepSpan;
    let times = [0.5, 1.3, 3.7, 10.0];
    let zero = Matrix2::zeros();
    for &(c, k) in &[(0.3, 1.0), (3.0, 1.0)] {
        let sys = linear_const(c, k, 0.7);
        let since = Gaussian::new(0.05)
            .unwrap()
            .with_form(GaussianForm::OneStep(OneStepSpan::SinceStart))
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), zero, &times)
            .unwrap();
        let fixed = Gaussian::new(0.05)
            .unwrap()
            .with_form(GaussianForm::OneStep(OneStepSpan::Fixed(0.2)))
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), zero, &times)
            .unwrap();
        let propagated = Gaussian::new(0.05)
            .unwrap()
            .solve(&sys, 0.0, State::<2>::new(1.0, 0.0), zero, &times)
            .unwrap();
        let (_, q) = van_loan(c, k, 0.7, 0.2);
        for ((s, f), p) in since
            .points()
            .iter()
            .zip(fixed.points())
            .zip(propagated.points())
        {
            let exact = exact_cov(&sys, c, |_| k, 0.7, Matrix2::zeros(), s.t());
            let e = rel(&s.covariance(), &exact);
            assert!(e < 1e-9, "since start, c = {c}, t = {}: {e:e}", s.t());
            assert!(
                rel(&p.covariance(), &exact) < 1e-8,
                "propagated, t = {}",
                p.t()
            );
            assert!(rel(&f.covariance(), &q) < 1e-9, "fixed span, t = {}", f.t());
            assert_eq!(s.mean(), p.mean(), "the mean is the deterministic response");
        }
        assert_eq!(since.points().len(), times.len());
    }
    let bad = Gaussian::new(0.05)
        .unwrap()
        .with_form(GaussianForm::OneStep(OneStepSpan::Fixed(-1.0)))
        .solve(
            &linear_const(0.3, 1.0, 1.0),
            0.0,
            State::<2>::zeros(),
            zero,
            &times,
        );
    assert!(bad.is_err());
}

/// First passage by path integration with an absorbing boundary against Monte Carlo
/// (`Exceedance`) monitored on the same steps: `ẍ + 0.5 ẋ + x = ξ` (r = 1, stationary
/// σ_x = 1) from `N(0, diag(0.25, 0.25))`, the level `x = 2` over [0, 20] s with Δt =
/// 0.05 s. At every 2 s the probability of a crossing from 4000 SRA1 paths is within 4
/// standard errors of the path-integration one on a 181 × 120 grid (at 20 s: 0.3225 ±
/// 0.0074 against 0.340); a 91-node x grid is further off (0.350); the survival never
/// increases.
#[test]
fn first_passage_by_path_integration_matches_monte_carlo() {
    use geardyn::ensemble::{Ensemble, EnsembleConfig, Exceedance};
    use geardyn::integrate::sde::Sra1;
    use geardyn::testing::LinearOscillator;
    use rand_distr::{Distribution, StandardNormal};

    let sys = LinearOscillator {
        c: 0.5,
        k: 1.0,
        sqrt_r: 1.0,
    };
    let (level, dt, steps) = (2.0, 0.05, 400u64);
    let start =
        BivariateNormal::new(State::<2>::zeros(), Matrix2::new(0.25, 0.0, 0.0, 0.25)).unwrap();
    let on = |nx: usize| {
        let grid = PhaseGrid::new((-6.0, 3.0), nx, (-6.0, 6.0), 120).unwrap();
        let pi = PathIntegration::new(&sys, grid, 0.0, dt, Timing::Autonomous, PiOptions::new())
            .unwrap();
        let mut st = pi
            .start(Density::from_normal(grid, &start).unwrap())
            .unwrap();
        let fp = pi.first_passage(&mut st, level, steps).unwrap();
        // a level outside the grid is refused
        assert!(pi.first_passage(&mut st, 3.5, 1).is_err());
        fp
    };
    let (coarse, fp) = (on(91), on(181));
    assert_eq!(fp.times.len(), steps as usize + 1);
    assert!(fp.survival.windows(2).all(|w| w[1] <= w[0]));
    // P(x > 2) = P(z > 4) ≈ 3.17e-5 at the start, the straddling cell split at b
    assert!(
        (1.0 - fp.survival[0] - 3.17e-5).abs() < 3e-6,
        "{}",
        fp.survival[0]
    );

    let times: Vec<f64> = (1..=steps).map(|i| i as f64 * dt).collect();
    let paths = 4000u64;
    let config = EnsembleConfig::new(paths, 0.0, &times, 0.005)
        .unwrap()
        .seed(8);
    let (_, ex) = Ensemble::new(&sys, Sra1, config)
        .initial_sampler(|rng| {
            let (a, b): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
            State::<2>::new(0.5 * a, 0.5 * b)
        })
        .run_with(Exceedance::new(0, level, times.len()).unwrap())
        .unwrap();
    let mut crossed = 0u64;
    let crossed_pi = fp.crossed();
    for (g, &k) in ex.first_passage().iter().enumerate() {
        crossed += k;
        if (g + 1) % 40 == 0 {
            let p = crossed as f64 / paths as f64;
            let se = (p * (1.0 - p) / paths as f64).sqrt();
            let q = crossed_pi[g + 1];
            assert!(
                (p - q).abs() < 4.0 * se,
                "t {}: MC {p} ± {se}, PI {q}",
                times[g]
            );
        }
    }
    let p_end = crossed as f64 / paths as f64;
    assert!(
        p_end > 0.1 && p_end < 0.9,
        "a probability the test resolves: {p_end}"
    );
    // the interpolation in x diffuses mass across the boundary: halving Δx brings the
    // path-integration probability towards Monte Carlo
    let (c, f) = (
        coarse.crossed()[steps as usize],
        fp.crossed()[steps as usize],
    );
    assert!(
        (f - p_end).abs() < 0.7 * (c - p_end).abs(),
        "coarse {c}, fine {f}, MC {p_end}"
    );
}
