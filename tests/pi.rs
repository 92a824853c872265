//! Response PDFs without sampling: Gaussian solution, grid path integration, correction.

use geardyn::excitation::{Constant, WhiteNoise};
use geardyn::mesh::{Backlash, FourierStiffness, MeshStiffness, SquareWave, ViscousDamping};
use geardyn::pi::{
    nelder_mead, transition, BivariateNormal, Density, Eta, EtaOptions, Gaussian, Grid,
    Interpolation, Linearisation, Oscillator, PathIntegration, PiOptions, Timing,
};
use geardyn::system::{State, System, WenYang};
use nalgebra::{Matrix2, Matrix4};

type Linear<K> = WenYang<K, Constant>;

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
    let p0a = [[0.2, 0.05], [0.05, 0.1]];
    // constant stiffness, under- and over-damped
    for &(c, k) in &[(0.3, 1.0), (3.0, 1.0)] {
        let sys = linear_const(c, k, 1.0);
        let sol = Gaussian::new(0.07)
            .unwrap()
            .solve(&sys, 0.0, [1.0, 0.0], p0a, &times)
            .unwrap();
        for p in sol.points() {
            let cv = p.covariance();
            let got = Matrix2::new(cv[0][0], cv[0][1], cv[1][0], cv[1][1]);
            let ex = exact_cov(&sys, c, |_| k, 1.0, p0, p.t());
            let e = rel(&got, &ex);
            assert!(e < 1e-8, "c={c} k={k} t={}: {e:e}", p.t());
        }
    }
    // square-wave stiffness
    let sq = SquareWave::new(1.5, 0.8, 2.0, 0.6).unwrap();
    let sys = WenYang::new(
        sq,
        ViscousDamping::new(0.3).unwrap(),
        Backlash::new(0.0).unwrap(),
        Constant::new(0.5).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(1.0).unwrap());
    let sol = Gaussian::new(0.07)
        .unwrap()
        .solve(&sys, 0.0, [0.0, 0.0], p0a, &times)
        .unwrap();
    let mut worst: f64 = 0.0;
    for p in sol.points() {
        let cv = p.covariance();
        let got = Matrix2::new(cv[0][0], cv[0][1], cv[1][0], cv[1][1]);
        let ex = exact_cov(&sys, 0.3, |t| sys.stiffness().stiffness(t), 1.0, p0, p.t());
        worst = worst.max(rel(&got, &ex));
    }
    eprintln!("gaussian vs exact (square wave): max rel error {worst:e}");
    assert!(worst < 1e-8);
}

#[derive(Debug)]
struct Duffing {
    c: f64,
    k: f64,
    eps: f64,
    r: f64,
}
impl System<2> for Duffing {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -self.c * x[1] - self.k * x[0] - self.eps * x[0].powi(3);
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}
impl Oscillator for Duffing {
    fn intensity(&self) -> f64 {
        self.r
    }
    fn linearise(&self, _t: f64, x: f64, _v: f64) -> Linearisation {
        Linearisation {
            damping: self.c,
            stiffness: self.k + 3.0 * self.eps * x * x,
        }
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
fn stationary<S: Oscillator>(
    sys: &S,
    n: usize,
    xr: (f64, f64),
    vr: (f64, f64),
    dt: f64,
    t_end: f64,
    interp: Interpolation,
    exact: impl Fn(f64) -> f64,
) -> (f64, geardyn::pi::PiRunReport) {
    let grid = Grid::new(xr, n, vr, n).unwrap();
    let pi = PathIntegration::new(
        sys,
        grid,
        0.0,
        dt,
        Timing::Autonomous,
        PiOptions::new().interpolation(interp),
    )
    .unwrap();
    let p0 = BivariateNormal::new([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]]).unwrap();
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
        Interpolation::Cubic,
        exact,
    );
    eprintln!("backlash stationary: L1 {e:.3e}; report {rep:?}");
    assert!(e < 1e-2, "L1 {e}");
    assert!(rep.max_mass_error < 1e-10);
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
        Interpolation::Cubic,
        exact,
    );
    eprintln!("duffing stationary: L1 {e:.3e}; report {rep:?}");
    assert!(e < 1e-2, "L1 {e}");
    assert!(rep.max_mass_error < 1e-10);
}
