//! The Chapter 4 studies on a linear oscillator, where every answer is known: the grid
//! density's interpolation against a normal density in closed form, the train/test
//! protocol of the fitted correction (the Gaussian solution is exact, so every method's
//! Eq. 4.60 error is Monte Carlo noise), the cost accounting and the step refinement
//! against the stationary variances `σ1² = r / (2ck)`, `σ2² = r / (2c)`.
//!
//! Statistical tolerances are stated in standard errors (SE); seeds are fixed.

use geardyn::excitation::{Constant, WhiteNoise};
use geardyn::mesh::{Backlash, FourierStiffness, ViscousDamping};
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{BivariateNormal, Density, EtaOptions, PhaseGrid};
use geardyn::studies::{CorrectionProtocol, CostStudy, Costs, ResponseMoments, StepStudy, Windows};
use geardyn::system::{LoadInput, State, WenYang};

type Linear = geardyn::system::LoadNoise<WenYang<FourierStiffness, Constant>>;

const C: f64 = 20.0;
const K: f64 = 400.0;
const R: f64 = 8.0;
const F: f64 = 4.0;

/// `ẍ + c ẋ + k x = F + ξ`, `E[ξ ξ] = r δ`: mean `F/k`, `σ1² = r/(2ck)`, `σ2² = r/(2c)`.
fn oscillator() -> Linear {
    WenYang::new(
        FourierStiffness::new(K, 1.0, &[]).unwrap(),
        ViscousDamping::new(C).unwrap(),
        Backlash::new(0.0).unwrap(),
        Constant::new(F).unwrap(),
    )
    .with_noise(WhiteNoise::from_intensity(R).unwrap())
}

fn stationary_std() -> (f64, f64) {
    ((R / (2.0 * C * K)).sqrt(), (R / (2.0 * C)).sqrt())
}

#[test]
fn density_interpolation_matches_a_normal_density() {
    let normal =
        BivariateNormal::new(State::<2>::new(0.3, -0.1), Matrix2::new(1.0, 0.4, 0.4, 2.0)).unwrap();
    let grid = PhaseGrid::new((-7.0, 7.0), 281, (-9.0, 9.0), 361).unwrap();
    let p = Density::from_normal(grid, &normal).unwrap();
    // Off the nodes: bilinear interpolation error <= h²/8 (|p_xx| + |p_vv|) + the
    // normalisation (mass 1 within 1e-9 on this grid): below 1e-3 of the peak 0.12.
    let mut worst: f64 = 0.0;
    for (x, v) in [(0.013, 0.027), (-1.234, 2.345), (2.5, -3.01), (0.3, -0.1)] {
        worst = worst.max((p.at(x, v) - normal.density(x, v)).abs());
    }
    assert!(worst < 1e-4, "bilinear interpolation off by {worst}");
    // At a node, the node value; outside the grid, zero.
    let (i, k) = (140, 180);
    assert_eq!(p.at(grid.x(i), grid.v(k)), p.values()[grid.index(i, k)]);
    assert_eq!(p.at(7.01, 0.0), 0.0);
    assert_eq!(p.at(0.0, -9.01), 0.0);
    // The marginals: N(0.3, 1) and N(-0.1, 2), linear interpolation between nodes
    // `h = 0.05` apart: off by at most h²/8 max|φ''| = h² / (8 √(2π) σ³) (plus 1e-6).
    let bound =
        |s2: f64| 0.05 * 0.05 / (8.0 * (2.0 * core::f64::consts::PI).sqrt() * s2.powf(1.5)) + 1e-6;
    let phi = |z: f64, m: f64, s2: f64| {
        (-(z - m) * (z - m) / (2.0 * s2)).exp() / (2.0 * core::f64::consts::PI * s2).sqrt()
    };
    let xs = [-2.02, -0.51, 0.333, 1.777, 3.9];
    for (x, m) in xs.iter().zip(p.marginal_x_at(&xs)) {
        assert!(
            (m - phi(*x, 0.3, 1.0)).abs() < bound(1.0),
            "marginal x at {x}: {m}"
        );
    }
    let vs = [-3.3, -0.07, 1.01, 4.44];
    for (v, m) in vs.iter().zip(p.marginal_v_at(&vs)) {
        assert!(
            (m - phi(*v, -0.1, 2.0)).abs() < bound(2.0),
            "marginal v at {v}: {m}"
        );
    }
    assert_eq!(p.marginal_x_at(&[-7.5, 7.5]), vec![0.0, 0.0]);
}

#[test]
fn windows_refuse_bad_grids() {
    let grid: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
    assert!(Windows::new(grid.clone(), (0.0, 0.3), (0.5, 1.0)).is_ok());
    // Overlapping, reversed, nearly empty, non-increasing.
    assert!(Windows::new(grid.clone(), (0.0, 0.5), (0.4, 1.0)).is_err());
    assert!(Windows::new(grid.clone(), (0.3, 0.0), (0.5, 1.0)).is_err());
    assert!(Windows::new(grid.clone(), (0.0, 0.3), (0.95, 1.0)).is_err());
    assert!(Windows::new(vec![0.0, 0.2, 0.1, 0.3], (0.0, 0.1), (0.2, 0.3)).is_err());
    assert!(Windows::new(vec![0.0, f64::NAN], (0.0, 0.1), (0.2, 0.3)).is_err());
}

fn protocol() -> CorrectionProtocol {
    let grid: Vec<f64> = (0..=50).map(|i| 1.0 + i as f64 * 0.01).collect();
    let w = Windows::new(grid, (1.0, 1.2), (1.3, 1.5)).unwrap();
    CorrectionProtocol::new(w, 1e-3, 1e-3, EtaOptions::new(0.1, 0.05, 1.0).unwrap())
        .unwrap()
        .training(1000, 15)
        .unwrap()
}

#[test]
fn protocol_on_a_linear_oscillator_errs_by_monte_carlo_noise_only() {
    let sys = oscillator();
    let p = protocol();
    let sol = p.gaussian(&sys).unwrap();
    let (train, _) = p.train(&sys).unwrap();
    let cfg = p.ensemble_config(2000, p.windows().grid(), 14).unwrap();
    let reference = geardyn::ensemble::Ensemble::new(&sys, geardyn::integrate::sde::Sra1, cfg)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    let fits = p.fit_all(&sol, &train).unwrap();
    let r = p.evaluate(&sol, &fits, &reference).unwrap();
    assert_eq!(r.reference_paths, 2000);
    assert_eq!(r.reference.t.len(), p.windows().test().len());
    // The Gaussian solution is exact: Eq. 4.60 averages |MC relative error| (expected
    // 0.8 SE for a normal error); each method within 3 SE of the reference.
    let se = r.standard_error;
    // se(σ) from the fourth moment: the response is Gaussian (excess kurtosis 0), so it is
    // the normal-theory 1/√(2(N − 1)) up to the sampling error of the kurtosis (se of g2
    // √(24/N) = 0.11, 2.7 % of se(σ) at one time): within 10 % (over 3 SE).
    let normal = 100.0 / (2.0 * 1999.0f64).sqrt();
    for k in [2, 3] {
        assert!(
            (se[k] / normal - 1.0).abs() < 0.1,
            "se[{k}] {} vs {normal}",
            se[k]
        );
    }
    for (name, e) in [
        ("statistical", r.statistical),
        ("corrected", r.corrected),
        ("frozen", r.frozen.unwrap()),
        ("one-step", r.one_step.unwrap()),
    ] {
        for k in [0, 2, 3] {
            assert!(
                e[k] < 3.0 * se[k],
                "{name}[{k}] = {} %, SE {} %",
                e[k],
                se[k]
            );
        }
    }
    // The frozen form of a linear model is the statistical one.
    let (a, b) = (r.frozen.unwrap(), r.statistical);
    for k in 0..4 {
        assert!(
            (a[k] - b[k]).abs() < 1e-3,
            "frozen {a:?} vs statistical {b:?}"
        );
    }
    // η is fitted to σ1, σ2 only, and stays near 1 (the training risk no worse).
    assert_eq!(r.eta.len(), 2);
    for f in &r.eta {
        assert!(f.training_error <= f.uncorrected_error + 1e-12, "{f:?}");
    }
    // The exact stationary values against the reference, within 4 SE.
    let (sx, sv) = stationary_std();
    let avg = r.reference.window_average();
    let n = 2000.0f64;
    assert!(
        (avg[0] - F / K).abs() < 4.0 * sx / n.sqrt(),
        "mean x {}",
        avg[0]
    );
    assert!(
        (avg[2] - sx).abs() < 4.0 * sx / (2.0 * n).sqrt(),
        "std x {}",
        avg[2]
    );
    assert!(
        (avg[3] - sv).abs() < 4.0 * sv / (2.0 * n).sqrt(),
        "std v {}",
        avg[3]
    );
    // Another method's errors and the means in units of σ.
    let exact = ResponseMoments {
        t: r.reference.t.clone(),
        mean_x: vec![F / K; 21],
        mean_v: vec![1e-300; 21],
        std_x: vec![sx; 21],
        std_v: vec![sv; 21],
    };
    let e = r.errors_of(&exact).unwrap();
    assert!(e[2] < 3.0 * se[2] && e[3] < 3.0 * se[3], "{e:?}");
    let z = r.mean_over_sigma(&exact);
    assert!(z[0] < 3.0 * 100.0 / n.sqrt(), "{z:?}");
}

#[test]
fn protocol_refuses_mismatched_ensembles() {
    let sys = oscillator();
    let p = protocol();
    let sol = p.gaussian(&sys).unwrap();
    let cfg = p.ensemble_config(8, &[1.0, 1.1], 1).unwrap();
    let other = geardyn::ensemble::Ensemble::new(&sys, geardyn::integrate::sde::Sra1, cfg)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    assert!(p.fit(&sol.statistical, &other).unwrap_err().is_config());
    assert!(p.clone().training(1, 0).is_err());
    let (train, _) = p.train(&sys).unwrap();
    let fits = p.fit_all(&sol, &train).unwrap();
    assert!(p.evaluate(&sol, &fits, &other).unwrap_err().is_config());
}

#[test]
fn cost_accounting() {
    let c = Costs {
        sample: 2.0,
        gaussian: 10.0,
        training_sample: 0.5,
        fit: 5.0,
        ..Costs::default()
    };
    assert_eq!(c.monte_carlo(100.0), 200.0);
    assert_eq!(c.proposed(100.0), 65.0);
    assert!((c.saving(100.0) - 67.5).abs() < 1e-12);
    // σ to 1 %: 5000 paths; to 3 %: ⌈555.6⌉.
    assert_eq!(Costs::paths_for_std(0.01), 5000.0);
    assert_eq!(Costs::paths_for_std(0.03), 556.0);
    let sys = oscillator();
    let m = CostStudy::new(0.2, 16, 1e-3, 1e-3)
        .unwrap()
        .measure(&sys, (3.0, 30), 0.25)
        .unwrap();
    assert_eq!(
        (m.paths, m.horizon, m.training_sample, m.fit),
        (16, 0.2, 0.1, 0.25)
    );
    assert!(m.sample > 0.0 && m.gaussian > 0.0 && m.gaussian_frozen > 0.0);
    assert!(CostStudy::new(0.2, 0, 1e-3, 1e-3).is_err());
    assert!(CostStudy::new(-1.0, 4, 1e-3, 1e-3).is_err());
    assert!(CostStudy::new(1.0, 4, f64::NAN, 1e-3).is_err());
}

#[test]
fn step_refinement_converges_to_the_stationary_moments() {
    let sys = oscillator();
    let window: Vec<f64> = (0..=20).map(|i| 1.0 + i as f64 * 0.01).collect();
    let levels = StepStudy::new(&[2e-3, 1e-3, 5e-4], 1000, &window)
        .and_then(|s| s.seed(3).observables(&[0, 1]))
        .and_then(|s| s.run(&sys, geardyn::integrate::sde::Sra1, State::<2>::zeros()))
        .unwrap()
        .levels;
    assert_eq!(levels.len(), 3);
    let (sx, sv) = stationary_std();
    let n = 1000.0f64;
    for l in &levels {
        // The window average of correlated estimates has an SE no larger than one's.
        assert!((l.mean[0] - F / K).abs() < 4.0 * l.mean_se[0], "{l:?}");
        assert!(l.mean[1].abs() < 4.0 * l.mean_se[1], "{l:?}");
        assert!((l.std[0] - sx).abs() < 4.0 * sx / (2.0 * n).sqrt(), "{l:?}");
        assert!((l.std[1] - sv).abs() < 4.0 * sv / (2.0 * n).sqrt(), "{l:?}");
    }
    assert!(StepStudy::new(&[0.0], 10, &window).is_err());
    assert!(StepStudy::new(&[1e-3], 10, &[1.0, 0.5]).is_err());
}

#[cfg(feature = "serde")]
#[test]
fn reports_round_trip_through_json() {
    let c = Costs {
        horizon: 1.6,
        threads: 2,
        paths: 256,
        sample: 0.12,
        gaussian: 0.3,
        gaussian_frozen: 0.2,
        training_sample: 0.02,
        fit: 0.5,
    };
    let back: Costs = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    let m = ResponseMoments {
        t: vec![0.1, 0.2],
        mean_x: vec![1.0, 2.0],
        mean_v: vec![0.5, -0.5],
        std_x: vec![0.1, 0.2],
        std_v: vec![1.0, 1.5],
    };
    let back: ResponseMoments = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
}
