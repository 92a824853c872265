//! Integration tests of `geardyn::analysis`: densities against exact ones, Poincaré
//! sections against closed forms, center distance, boxplots, transient duration, κ1/κ2 of
//! Table 3.4, Lyapunov exponents against exact Floquet exponents, error metrics, bad
//! input.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use geardyn::{ConfigError, RunError};
use std::f64::consts::PI;

use geardyn::analysis::{
    center_distance, fraction_above, increase_rates, interval_probability, ks_critical_value,
    ks_statistic, ks_two_sample, l1_distance, phase_portrait, quantile, relative_average_error,
    relative_noise_intensity, Bandwidth, Bandwidth2d, Benettin, Boxplot, CenterDistance, Density1d,
    FinalLevel, Hyperplane, Kde1d, Kde2d, LyapunovMethod, MomentEstimate, MomentSeries, Settling,
    Stroboscopic, TimeWindow, UniformGrid,
};
use geardyn::ensemble::{Ensemble, EnsembleConfig, Histogram, Histogram2d, SavedPath};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{Direction, DormandPrinceOptions, Rk4, Stepper as _, Tolerances};
use geardyn::mesh::SquareWave;
use geardyn::studies::Bifurcation;
use geardyn::system::{State, System};
use geardyn::Error;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

// ---------------------------------------------------------------------------------------
// Helpers and test systems
// ---------------------------------------------------------------------------------------

fn normals(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * PI).sqrt()
}

/// Standard normal CDF from `erfc` (Numerical Recipes' `erfcc`, relative error < 1.2e-7).
fn normal_cdf(x: f64) -> f64 {
    let z = -x / 2f64.sqrt();
    let t = 1.0 / (1.0 + 0.5 * z.abs());
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    let erfc = if z >= 0.0 { r } else { 2.0 - r };
    0.5 * erfc
}

fn options(rtol: f64, atol: f64) -> DormandPrinceOptions {
    DormandPrinceOptions::new(Tolerances::new(rtol, atol).unwrap())
}

use geardyn::testing::{
    ForcedOscillator as Forced, HarmonicOscillator as Harmonic, LinearOscillator, Mathieu,
};

/// Largest Floquet exponent of [`Mathieu`] from the exact monodromy matrix.
fn floquet(c: f64, k_hi: f64, k_lo: f64, period: f64, frac: f64) -> f64 {
    Mathieu::floquet_exponent_of(c, k_hi, k_lo, period, frac)
}

// ---------------------------------------------------------------------------------------
// Moments
// ---------------------------------------------------------------------------------------

#[test]
fn moment_estimates_and_standard_errors() {
    let xs = normals(10_000, 1);
    let m = MomentEstimate::from_samples(&xs).unwrap();
    assert_eq!(m.count(), 10_000);
    // N(0, 1): the estimates lie within 4 standard errors of the truth
    assert!(m.mean().abs() < 4.0 * m.mean_se());
    assert!((m.std() - 1.0).abs() < 4.0 * m.std_se());
    assert!((m.variance() - 1.0).abs() < 4.0 * m.variance_se());
    // normal samples: m4/s⁴ ≈ 3 with a standard error √(24/n) ≈ 0.049, so the
    // fourth-moment errors lie within 4 % of the normal-theory ones
    assert!((m.fourth_central_moment() / m.variance().powi(2) - 3.0).abs() < 4.0 * 0.049);
    let normal_std_se = m.std() / (2.0 * 9999.0f64).sqrt();
    assert!((m.std_se() / normal_std_se - 1.0).abs() < 0.04);
    let normal_var_se = m.variance() * (2.0 / 9999.0f64).sqrt();
    assert!((m.variance_se() / normal_var_se - 1.0).abs() < 0.04);
    // uniform samples (kurtosis −1.2): SE(s²) = √(0.8/n)·s² against √(2/n)·s², i.e. √0.4
    let u: Vec<f64> = (0..10_000).map(|i| (i as f64 + 0.5) / 10_000.0).collect();
    let mu = MomentEstimate::from_samples(&u).unwrap();
    let ratio = mu.variance_se() / (mu.variance() * (2.0 / 9999.0f64).sqrt());
    assert!((ratio - 0.4f64.sqrt()).abs() < 1e-3, "{ratio}");

    // from the ensemble accumulators: same numbers as from the samples of the paths
    let ref1 = geardyn::presets::ref1().unwrap();
    let grid = [0.002, 0.004];
    let config = EnsembleConfig::new(40, 0.0, &grid, 1e-5)
        .unwrap()
        .seed(11)
        .save(geardyn::ensemble::SavePaths::All);
    let result = Ensemble::new(&ref1, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap();
    let series = MomentSeries::from_stats(result.stats(), 0).unwrap();
    let at_end: Vec<f64> = result.saved().iter().map(|p| p.states[1][0]).collect();
    let direct = MomentEstimate::from_samples(&at_end).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(series.mean()[1], direct.mean()) < 1e-12);
    assert!(rel(series.std()[1], direct.std()) < 1e-9);
    assert!(rel(series.std_se()[1], direct.std_se()) < 1e-9);
    assert!(matches!(
        MomentSeries::from_stats(result.stats(), 9),
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}

// ---------------------------------------------------------------------------------------
// Densities
// ---------------------------------------------------------------------------------------

#[test]
fn kde_and_histograms_integrate_to_one() {
    let xs = normals(2_000, 2);
    // grid reaching 8 bandwidths past the data: trapezoid integral = 1 to ~1e-12
    let grid = UniformGrid::new(-10.0, 10.0, 801).unwrap();
    for rule in [
        Bandwidth::Silverman,
        Bandwidth::Scott,
        Bandwidth::Fixed(0.3),
    ] {
        let kde = Kde1d::new(&xs, rule).unwrap();
        let p = kde.on_grid(&grid);
        let err = (p.integral() - 1.0).abs();
        println!(
            "KDE {rule:?}: h = {:.4}, |∫p − 1| = {err:.2e}",
            kde.bandwidth()
        );
        assert!(err < 1e-10, "{rule:?}: {err}");
    }
    // Silverman's and Scott's rules by hand
    let m = MomentEstimate::from_samples(&xs).unwrap();
    let iqr = quantile(&xs, 0.75).unwrap() - quantile(&xs, 0.25).unwrap();
    let n = xs.len() as f64;
    let silverman = 0.9 * m.std().min(iqr / 1.34) * n.powf(-0.2);
    assert!((Kde1d::new(&xs, Bandwidth::Silverman).unwrap().bandwidth() - silverman).abs() < 1e-12);
    let scott = m.std() * n.powf(-0.2);
    assert!((Kde1d::new(&xs, Bandwidth::Scott).unwrap().bandwidth() - scott).abs() < 1e-12);

    // 2-D KDE
    let ys = normals(2_000, 3);
    let pairs: Vec<(f64, f64)> = xs
        .iter()
        .zip(&ys)
        .map(|(&a, &b)| (a, 0.5 * a + b))
        .collect();
    let kde2 = Kde2d::new(&pairs, Bandwidth2d::Scott).unwrap();
    let (hx, hy) = kde2.bandwidths();
    assert!((hx - m.std() * n.powf(-1.0 / 6.0)).abs() < 1e-12);
    let gy = UniformGrid::new(-12.0, 12.0, 241).unwrap();
    let gx = UniformGrid::new(-10.0, 10.0, 201).unwrap();
    let p2 = kde2.on_grid(&gx, &gy).unwrap();
    let err2 = (p2.integral() - 1.0).abs();
    println!("KDE 2-D: h = ({hx:.4}, {hy:.4}), |∫∫p − 1| = {err2:.2e}");
    assert!(err2 < 1e-10);

    // histograms: exactly 1 (sum of density · width) when the range covers the data
    let h = Histogram::from_samples(&xs, -6.0, 6.0, 48).unwrap();
    assert!((h.integral() - 1.0).abs() < 1e-12);
    let mut eh = Histogram::new(-2.0, 2.0, 40).unwrap();
    for &x in &xs {
        eh.push(x);
    }
    let hd = eh.clone();
    let inside = eh.counts().iter().sum::<u64>() as f64 / xs.len() as f64;
    assert!((hd.integral() - inside).abs() < 1e-12);
    assert!((hd.renormalised().unwrap().integral() - 1.0).abs() < 1e-12);
    assert_eq!(hd.density(), eh.density());
    let h2 = Histogram2d::from_pairs(&pairs, (-6.0, 6.0, 30), (-8.0, 8.0, 40)).unwrap();
    assert!((h2.integral() - 1.0).abs() < 1e-12);
    let (wx, wy) = h2.widths();
    let s: f64 = h2.density().iter().sum::<f64>() * wx * wy;
    assert!((s - 1.0).abs() < 1e-12);
}

#[test]
fn kde_converges_to_the_normal_density() {
    let grid = UniformGrid::new(-8.0, 8.0, 401).unwrap();
    let exact = Density1d::new(grid, grid.points().into_iter().map(normal_pdf).collect()).unwrap();
    let mut errors = Vec::new();
    for (n, seed) in [(100, 10), (1_000, 11), (10_000, 12)] {
        let xs = normals(n, seed);
        let p = Kde1d::new(&xs, Bandwidth::Silverman)
            .unwrap()
            .on_grid(&grid);
        let e = p.l1_distance(&exact).unwrap();
        println!("KDE L1 error, n = {n}: {e:.4}");
        errors.push(e);
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 0.05);

    // efficiency: 1e5 samples on a 200-point grid
    let xs = normals(100_000, 13);
    let g200 = UniformGrid::new(-5.0, 5.0, 200).unwrap();
    let t = std::time::Instant::now();
    let kde = Kde1d::new(&xs, Bandwidth::Silverman).unwrap();
    let p = kde.on_grid(&g200);
    let el = t.elapsed();
    println!("KDE of 1e5 samples on 200 points: {el:?}");
    let exact200: Vec<f64> = g200.points().into_iter().map(normal_pdf).collect();
    let e = l1_distance(&g200.points(), p.values(), &exact200).unwrap();
    assert!(e < 0.02, "{e}");
    // point evaluation agrees with the grid
    assert!((kde.density(g200.point(57)) - p.values()[57]).abs() < 1e-14);
}

#[test]
fn two_dimensional_marginals_agree_with_one_dimensional_estimates() {
    let xs = normals(5_000, 4);
    let zs = normals(5_000, 5);
    let pairs: Vec<(f64, f64)> = xs
        .iter()
        .zip(&zs)
        .map(|(&a, &b)| (a, 0.8 * a + 0.6 * b))
        .collect();
    let ys: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    let kde2 = Kde2d::new(&pairs, Bandwidth2d::Robust).unwrap();
    let (hx, hy) = kde2.bandwidths();
    let gx = UniformGrid::new(-7.0, 7.0, 281).unwrap();
    let gy = UniformGrid::new(-7.5, 7.5, 301).unwrap();
    let p2 = kde2.on_grid(&gx, &gy).unwrap();
    let px = Kde1d::new(&xs, Bandwidth::Fixed(hx)).unwrap().on_grid(&gx);
    let py = Kde1d::new(&ys, Bandwidth::Fixed(hy)).unwrap().on_grid(&gy);
    let ex = p2.marginal_x().l1_distance(&px).unwrap();
    let ey = p2.marginal_y().l1_distance(&py).unwrap();
    println!("2-D marginals vs 1-D KDE: L1 = {ex:.2e}, {ey:.2e}");
    // the product kernel's marginal is exactly the 1-D KDE: only the trapezoid error remains
    assert!(ex < 1e-10 && ey < 1e-10);
    // point evaluation
    let (i, j) = (140, 150);
    let direct = kde2.density(gx.point(i), gy.point(j));
    assert!((direct - p2.value(i, j).unwrap()).abs() < 1e-13);

    // histogram marginals are exactly the 1-D histograms
    let h2 = Histogram2d::from_pairs(&pairs, (-5.0, 5.0, 20), (-5.0, 5.0, 25)).unwrap();
    let hx1 = Histogram::from_samples(&xs, -5.0, 5.0, 20).unwrap();
    let inside_y: Vec<f64> = pairs
        .iter()
        .filter(|p| (-5.0..=5.0).contains(&p.1))
        .map(|p| p.0)
        .collect();
    let mx = h2.marginal_x();
    let expected = Histogram::from_samples(&inside_y, -5.0, 5.0, 20).unwrap();
    assert_eq!(mx.counts(), expected.counts());
    assert_eq!(mx.centers(), hx1.centers());

    // from an ensemble Histogram2d
    let mut eh = Histogram2d::new((-5.0, 5.0, 20), (-5.0, 5.0, 25)).unwrap();
    for p in &pairs {
        eh.push(p.0, p.1);
    }
    let from_ens = eh.clone();
    let d_ens = from_ens.density();
    for (a, b) in d_ens.iter().zip(eh.density()) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0));
    }
}

// ---------------------------------------------------------------------------------------
// Phase portraits and Poincaré sections
// ---------------------------------------------------------------------------------------

#[test]
fn stroboscopic_section_of_a_forced_oscillator_is_its_fixed_point() {
    let sys = Forced {
        c: 0.5,
        k: 4.0,
        f: 1.0,
        w: 1.5,
    };
    let period = 2.0 * PI / sys.w;
    // transient e^{−c t/2}: 40 periods (168 s) leave e^{−42}
    let strobe = Stroboscopic::new(period, 5).unwrap().skip(40);
    let s = strobe
        .section(&sys, 0.0, State::<2>::new(1.0, -1.0), options(1e-12, 1e-14))
        .unwrap();
    assert_eq!(s.len(), 5);
    let fixed = sys.steady(0.0);
    let mut worst: f64 = 0.0;
    for (k, (t, x)) in s.times.iter().zip(&s.states).enumerate() {
        assert_eq!(*t, (40 + k) as f64 * period);
        worst = worst.max((x - fixed).amax());
    }
    println!("stroboscopic section vs exact fixed point: {worst:.2e}");
    assert!(worst < 1e-8, "{worst}");

    // with a phase: the fixed point moves along the orbit
    let phase = 0.3 * period;
    let s = strobe
        .with_phase(phase)
        .unwrap()
        .section(&sys, 0.0, State::<2>::new(1.0, -1.0), options(1e-12, 1e-14))
        .unwrap();
    let worst = s
        .states
        .iter()
        .map(|x| (x - sys.steady(phase)).amax())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "{worst}");

    // from samples (RK4, Hermite interpolation between samples)
    let traj = Rk4::new(1e-3)
        .unwrap()
        .solve(&sys, 0.0, State::<2>::new(1.0, -1.0), 46.0 * period + 0.5)
        .unwrap();
    let s = strobe
        .with_phase(phase)
        .unwrap()
        .from_samples(&sys, &traj)
        .unwrap();
    assert_eq!(s.len(), 5);
    let worst = s
        .states
        .iter()
        .map(|x| (x - sys.steady(phase)).amax())
        .fold(0.0, f64::max);
    println!("stroboscopic section from RK4 samples (Hermite): {worst:.2e}");
    assert!(worst < 1e-8, "{worst}");

    // phase portrait helper over one period
    let pts = phase_portrait(
        &traj.t,
        &traj.x,
        (0, 1),
        Some(TimeWindow::new(45.0 * period, 46.0 * period).unwrap()),
    )
    .unwrap();
    assert!(pts.len() > 4000);
    let r = sys.steady(0.0);
    let amp = (r[0] * r[0] + (r[1] / sys.w).powi(2)).sqrt();
    for &(x, v) in &pts {
        // the orbit is the ellipse (x/A)² + (v/(AΩ))² = 1
        assert!(((x / amp).powi(2) + (v / (amp * sys.w)).powi(2) - 1.0).abs() < 1e-8);
    }
}

#[test]
fn hyperplane_crossings_match_the_exact_crossing_times() {
    // x = cos t, v = −sin t: x = 0 at π/2 + kπ; rising (x: − → +) at 3π/2 + 2kπ
    let x0 = State::<2>::new(1.0, 0.0);
    let t_end = 20.0;
    let either = Hyperplane::coordinate(0, 0.0, Direction::Either).unwrap();
    let s = either
        .section(&Harmonic, 0.0, x0, t_end, options(1e-12, 1e-14))
        .unwrap();
    let exact: Vec<f64> = (0..6).map(|k| PI / 2.0 + k as f64 * PI).collect(); // up to 17.3
    assert_eq!(s.len(), exact.len());
    let err = s
        .times
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("DP event crossings vs exact: {err:.2e}");
    assert!(err < 1e-8);

    let rising = Hyperplane::coordinate(0, 0.0, Direction::Rising).unwrap();
    let s = rising
        .section(&Harmonic, 0.0, x0, t_end, options(1e-12, 1e-14))
        .unwrap();
    assert_eq!(s.len(), 3);
    for (k, &t) in s.times.iter().enumerate() {
        assert!((t - (1.5 * PI + 2.0 * PI * k as f64)).abs() < 1e-8);
        assert!(s.states[k][1] > 0.0);
    }

    // an oblique plane: x + v = √2 cos(t + π/4) = 0 at π/4 + kπ
    let oblique = Hyperplane::new(State::<2>::new(1.0, 1.0), 0.0, Direction::Either).unwrap();
    let s = oblique
        .section(&Harmonic, 0.0, x0, t_end, options(1e-12, 1e-14))
        .unwrap();
    for (k, &t) in s.times.iter().enumerate() {
        assert!((t - (PI / 4.0 + PI * k as f64)).abs() < 1e-8);
    }

    // from samples: Hermite interpolation of RK4 samples
    let traj = Rk4::new(0.01)
        .unwrap()
        .solve(&Harmonic, 0.0, x0, t_end)
        .unwrap();
    let s = either.from_samples(&Harmonic, &traj).unwrap();
    assert_eq!(s.len(), exact.len());
    let err = s
        .times
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("Hermite crossings from RK4 samples (h = 0.01) vs exact: {err:.2e}");
    assert!(err < 1e-8);
    let s = rising.from_samples(&Harmonic, &traj).unwrap();
    assert_eq!(s.len(), 3);
    // the section state lies on the plane
    for x in &s.states {
        assert!(x[0].abs() < 1e-8);
    }
}

// ---------------------------------------------------------------------------------------
// Center distance and boxplots
// ---------------------------------------------------------------------------------------

#[test]
fn center_distance_of_signals_with_known_extrema() {
    // x = sin 2πt, v = 3 cos 2πt on t = i/400: extrema sampled exactly
    let t: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
    let states: Vec<State<2>> = t
        .iter()
        .map(|&t| State::<2>::new((2.0 * PI * t).sin(), 3.0 * (2.0 * PI * t).cos()))
        .collect();
    let cd = CenterDistance::new(0, 1, TimeWindow::new(0.0, 1.0).unwrap());
    let d = cd.of_samples(&t, &states).unwrap();
    assert!((d - 12f64.sqrt()).abs() < 1e-14);
    let x: Vec<f64> = states.iter().map(|s| s[0]).collect();
    let v: Vec<f64> = states.iter().map(|s| s[1]).collect();
    assert!((center_distance(&x, &v).unwrap() - 12f64.sqrt()).abs() < 1e-14);
    // a window holding the quarter [0, 0.25]: x ∈ [0, 1], v ∈ [0, 3]
    let quarter = CenterDistance::new(0, 1, TimeWindow::new(0.0, 0.25).unwrap());
    assert!((quarter.of_samples(&t, &states).unwrap() - 3f64.sqrt()).abs() < 1e-14);

    // from the dense output: x = cos t, v = −sin t over [0.3, 2]; v has an interior
    // minimum −1 at π/2 (found as an event of the drift)
    let cd = CenterDistance::new(0, 1, TimeWindow::new(0.3, 2.0).unwrap());
    let d = cd
        .of_system(
            &Harmonic,
            0.0,
            State::<2>::new(1.0, 0.0),
            options(1e-12, 1e-14),
        )
        .unwrap();
    let exact = ((0.3f64.cos() - 2f64.cos()) * (1.0 - 0.3f64.sin())).sqrt();
    println!(
        "center distance from dense output: error {:.2e}",
        (d - exact).abs()
    );
    assert!((d - exact).abs() < 1e-9);

    // the distribution over saved paths and the fraction above a reference
    let saved: Vec<SavedPath<2>> = (1..=10)
        .map(|a| SavedPath {
            index: a as u64,
            states: states.iter().map(|s| s * a as f64).collect(),
        })
        .collect();
    let window = CenterDistance::new(0, 1, TimeWindow::new(0.0, 1.0).unwrap());
    let ds = window.of_saved(&t, &saved).unwrap();
    for (a, d) in ds.iter().enumerate() {
        assert!((d - (a + 1) as f64 * 12f64.sqrt()).abs() < 1e-12);
    }
    let above = fraction_above(&ds, 7.5 * 12f64.sqrt()).unwrap();
    assert_eq!((above.successes(), above.trials()), (3, 10));
    assert!((above.standard_error() - (0.3f64 * 0.7 / 10.0).sqrt()).abs() < 1e-15);
}

#[test]
fn boxplot_statistics_match_hand_computed_values() {
    // odd n: sorted 1 2 3 4 10; type 7: q1 = x(2) = 2, median 3, q3 = x(4) = 4
    let b = Boxplot::from_samples(&[4.0, 10.0, 1.0, 3.0, 2.0]).unwrap();
    assert_eq!(
        (b.min(), b.q1(), b.median(), b.q3(), b.max()),
        (1.0, 2.0, 3.0, 4.0, 10.0)
    );
    assert_eq!(b.iqr(), 2.0);
    // fences −1 and 7
    assert_eq!((b.lower_whisker(), b.upper_whisker()), (1.0, 4.0));
    assert_eq!(b.outliers(), &[10.0]);
    assert_eq!(b.count(), 5);

    // even n: sorted 1 3 5 7: h = 0.75, 1.5, 2.25
    let b = Boxplot::from_samples(&[7.0, 1.0, 5.0, 3.0]).unwrap();
    assert_eq!((b.q1(), b.median(), b.q3()), (2.5, 4.0, 5.5));
    assert!(b.outliers().is_empty());
    assert_eq!((b.lower_whisker(), b.upper_whisker()), (1.0, 7.0));

    // outliers on both sides: 1..=10 with −20 and 40 (n = 12)
    let mut xs: Vec<f64> = (1..=10).map(f64::from).collect();
    xs.push(-20.0);
    xs.push(40.0);
    let b = Boxplot::from_samples(&xs).unwrap();
    // sorted −20 1 … 10 40; q1: h = 2.75 → 2 + 0.75 = 2.75; q3: h = 8.25 → 8.25
    assert_eq!((b.q1(), b.median(), b.q3()), (2.75, 5.5, 8.25));
    assert_eq!(b.outliers(), &[-20.0, 40.0]);
    assert_eq!((b.lower_whisker(), b.upper_whisker()), (1.0, 10.0));

    // quantiles at the ends and a single sample
    assert_eq!(quantile(&xs, 0.0).unwrap(), -20.0);
    assert_eq!(quantile(&xs, 1.0).unwrap(), 40.0);
    assert_eq!(quantile(&[3.0], 0.3).unwrap(), 3.0);
}

// ---------------------------------------------------------------------------------------
// Transient duration, safety intervals, sensitivity
// ---------------------------------------------------------------------------------------

#[test]
fn transient_duration_of_an_exponential_approach() {
    for a in [0.5, 2.0, 7.0] {
        let dt = 1e-3;
        let t: Vec<f64> = (0..=40_000).map(|i| dt * i as f64).collect();
        let x: Vec<f64> = t.iter().map(|&t| 1.0 + (-a * t).exp()).collect();
        let d = Settling::default().duration(&t, &x).unwrap();
        let got = d.duration().unwrap();
        let exact = 20f64.ln() / a;
        println!("a = {a}: duration {got:.4}, ln(20)/a = {exact:.4}");
        assert!((got - exact).abs() <= dt, "{got} vs {exact}");
        // final level as the mean of the last 10 s: the same within one spacing
        let d = Settling::default()
            .with_final_level(FinalLevel::MeanAfter(30.0))
            .unwrap()
            .duration(&t, &x)
            .unwrap();
        assert!((d.duration().unwrap() - exact).abs() <= dt);
        // a 2 % band: ln(50)/a
        let d = Settling::relative(0.02).unwrap().duration(&t, &x).unwrap();
        assert!((d.duration().unwrap() - 50f64.ln() / a).abs() <= dt);
    }
    // absolute band around a zero level
    let t: Vec<f64> = (0..=1000).map(|i| 0.01 * i as f64).collect();
    let x: Vec<f64> = t.iter().map(|&t| (-t).exp() * (5.0 * t).cos()).collect();
    assert!(matches!(
        Settling::default()
            .with_final_level(FinalLevel::Given(0.0))
            .unwrap()
            .duration(&t, &x),
        Err(Error::Run(RunError::ZeroReference { .. }))
    ));
    let d = Settling::absolute(0.01)
        .unwrap()
        .with_final_level(FinalLevel::Given(0.0))
        .unwrap()
        .duration(&t, &x)
        .unwrap();
    let ts = d.settling_time().unwrap();
    assert!(x[d.index().unwrap() - 1].abs() > 0.01 && (-ts).exp() < 0.0101 + 0.05);
}

#[test]
fn safety_interval_probabilities() {
    let xs = normals(20_000, 21);
    let p = interval_probability(&xs, -1.0, 1.0).unwrap();
    let exact = normal_cdf(1.0) - normal_cdf(-1.0);
    assert!((p.fraction() - exact).abs() < 4.0 * p.standard_error());
    // from the KDE and the histogram (quadrature)
    let grid = UniformGrid::new(-8.0, 8.0, 801).unwrap();
    let kde = Kde1d::new(&xs, Bandwidth::Silverman)
        .unwrap()
        .on_grid(&grid);
    let pk = kde.probability(-1.0, 1.0).unwrap();
    assert!((pk - exact).abs() < 0.01, "{pk}");
    let exact_grid =
        Density1d::new(grid, grid.points().into_iter().map(normal_pdf).collect()).unwrap();
    // trapezoid error of the grid (spacing 0.02): about 1.6e-5
    assert!((exact_grid.probability(-1.0, 1.0).unwrap() - exact).abs() < 1e-4);
    assert!((exact_grid.probability(-100.0, 100.0).unwrap() - 1.0).abs() < 1e-12);
    let h = Histogram::from_samples(&xs, -5.0, 5.0, 50).unwrap();
    let ph = h.probability(-1.0, 1.0).unwrap();
    assert!((ph - p.fraction()).abs() < 1e-12); // ±1 are bin edges: the count itself
}

#[test]
fn increase_rates_of_table_3_4() {
    let table = [
        [1.0655e-5, 2.0038e-5, 3.7009e-5],
        [1.0715e-5, 2.1316e-5, 4.3268e-5],
        [1.1444e-5, 2.4168e-5, 4.5109e-5],
    ];
    let k = increase_rates(&table).unwrap();
    println!(
        "Table 3.4: kappa1 = {:.5}, kappa2 = {:.5}",
        k.kappa1, k.kappa2
    );
    // Eqs. 3.30–3.31 written out
    let t = |i: usize, j: usize| table[i - 1][j - 1];
    let k1: f64 = (1..=3)
        .map(|i| t(i, 2) / t(i, 1) + t(i, 3) / t(i, 2))
        .sum::<f64>()
        / 6.0;
    let k2: f64 = (1..=3)
        .map(|i| t(2, i) / t(1, i) + t(3, i) / t(2, i))
        .sum::<f64>()
        / 6.0;
    assert!((k.kappa1 - k1).abs() < 1e-15 && (k.kappa2 - k2).abs() < 1e-15);
    assert_eq!(format!("{:.3}", k.kappa1), "1.954");
    assert_eq!(format!("{:.3}", k.kappa2), "1.080");
    // a geometric m × n table a^j b^i has κ1 = a, κ2 = b exactly
    let g: Vec<Vec<f64>> = (0..2)
        .map(|i| (0..4).map(|j| 3f64.powi(j) * 2f64.powi(i)).collect())
        .collect();
    let k = increase_rates(&g).unwrap();
    assert_eq!((k.kappa1, k.kappa2), (3.0, 2.0));
    // η1, η2 (Eqs. 3.28–3.29)
    assert!((relative_noise_intensity(4.0, 400.0).unwrap() - 0.005).abs() < 1e-15);
    assert!(matches!(
        relative_noise_intensity(1.0, 0.0),
        Err(Error::Run(RunError::ZeroReference { .. }))
    ));
    // bad tables
    assert!(matches!(
        increase_rates(&[[1.0, 2.0]]),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        increase_rates(&[vec![1.0, 2.0], vec![1.0]]),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
    assert!(matches!(
        increase_rates(&[[1.0, 0.0], [1.0, 2.0]]),
        Err(Error::Run(RunError::ZeroReference { index: 1, .. }))
    ));
}

// ---------------------------------------------------------------------------------------
// Lyapunov exponents and bifurcation diagrams
// ---------------------------------------------------------------------------------------

#[test]
fn lyapunov_exponent_of_a_damped_oscillator() {
    let sys = LinearOscillator::free(0.3, 4.0);
    let est = Benettin::new(0.01, 1.0, 3000.0)
        .unwrap()
        .transient(10.0)
        .unwrap()
        .estimate(&sys, 0.0, State::<2>::new(1.0, 0.0))
        .unwrap();
    println!(
        "damped oscillator: λ1 = {:.6} (exact −c/2 = −0.15)",
        est.exponent()
    );
    assert!((est.exponent() + 0.15).abs() < 1e-3);
    assert_eq!(est.history().len(), 3000);
    assert!((est.history()[2999].0 - 3010.0).abs() < 1e-9);
}

/// An unstable linear oscillator `ẍ − 0.4 ẋ + 9 x = 0` (exact `λ1 = +0.2`) followed
/// until the reference has grown to about `1e217`: the separation passes `1e154`, where
/// its unscaled Euclidean norm would overflow, at about t = 1860. Both methods keep the
/// exact exponent; run long enough for the reference itself to overflow, the error names
/// that.
#[test]
fn lyapunov_exponent_of_an_unstable_oscillator_beyond_1e154() {
    let sys = LinearOscillator::free(-0.4, 9.0);
    let x0 = State::<2>::new(1.0, 0.0);
    for method in [LyapunovMethod::TwoTrajectory, LyapunovMethod::Tangent] {
        let est = Benettin::new(0.01, 1.0, 2500.0)
            .unwrap()
            .method(method)
            .estimate(&sys, 0.0, x0)
            .unwrap();
        println!(
            "unstable oscillator ({method:?}): λ1 = {:.6} (exact +0.2)",
            est.exponent()
        );
        assert!((est.exponent() - 0.2).abs() < 2e-3, "{}", est.exponent());
        // the running estimate stays right past the point where |y − x| passes 1e154
        let at_2000 = est.history()[1999].1;
        assert!((at_2000 - 0.2).abs() < 2e-3, "{at_2000}");
    }
    let overflow = Benettin::new(0.01, 1.0, 4000.0)
        .unwrap()
        .estimate(&sys, 0.0, x0);
    assert!(
        matches!(overflow, Err(Error::Run(RunError::NonFiniteState { time })) if time > 3000.0 && time < 4000.0),
        "{overflow:?}"
    );
}

#[test]
fn lyapunov_exponent_of_a_square_wave_mathieu_oscillator_matches_floquet() {
    let c = 0.05;
    let (k_hi, k_lo, frac) = (1.5, 0.5, 0.5);
    // period π: principal parametric resonance of the mean ω = 1 (inside the tongue);
    // period 2: outside (complex Floquet multipliers, exponent −c/2)
    for (period, unstable) in [(PI, true), (2.0, false)] {
        let exact = floquet(c, k_hi, k_lo, period, frac);
        let k = SquareWave::new(k_hi, k_lo, period, frac).unwrap();
        let sys = Mathieu { c, k };
        assert_eq!(exact > 0.0, unstable);
        if !unstable {
            assert!((exact + 0.5 * c).abs() < 1e-12);
        }
        for method in [LyapunovMethod::TwoTrajectory, LyapunovMethod::Tangent] {
            let est = Benettin::new(period / 200.0, period, 600.0 * period)
                .unwrap()
                .transient(20.0 * period)
                .unwrap()
                .method(method)
                .estimate(&sys, 0.0, State::<2>::new(1.0, 0.0))
                .unwrap();
            println!(
                "Mathieu T = {period:.4} ({method:?}): Benettin {:.6}, Floquet {exact:.6}",
                est.exponent()
            );
            assert!(
                (est.exponent() - exact).abs() < 1e-3,
                "{} vs {exact}",
                est.exponent()
            );
        }
    }
}

#[test]
fn bifurcation_diagram_of_a_linear_oscillator() {
    // one section point per forcing amplitude, equal to the exact fixed point
    let period = 2.0 * PI / 1.5;
    let strobe = Stroboscopic::new(period, 3).unwrap().skip(40);
    let diagram = Bifurcation::new(strobe)
        .continuation(true)
        .run(
            &[0.5, 1.0, 2.0],
            |f| {
                Ok(Forced {
                    c: 0.5,
                    k: 4.0,
                    f,
                    w: 1.5,
                })
            },
            0.0,
            State::<2>::zeros(),
            options(1e-12, 1e-14),
        )
        .unwrap();
    assert_eq!(diagram.len(), 3);
    for slice in &diagram {
        let sys = Forced {
            c: 0.5,
            k: 4.0,
            f: slice.parameter,
            w: 1.5,
        };
        for x in &slice.section.states {
            assert!((x - sys.steady(0.0)).amax() < 1e-8);
        }
    }
    // a failing build is reported
    let bad = Bifurcation::new(strobe).run(
        &[1.0],
        |_| -> geardyn::Result<Forced> {
            Err(ConfigError::NotSupported {
                method: "test",
                reason: "test",
            }
            .into())
        },
        0.0,
        State::<2>::zeros(),
        options(1e-8, 1e-10),
    );
    assert!(matches!(
        bad,
        Err(Error::Config(ConfigError::NotSupported { .. }))
    ));
}

// ---------------------------------------------------------------------------------------
// Error metrics
// ---------------------------------------------------------------------------------------

#[test]
fn relative_average_error_of_eq_4_60() {
    // |1.1−1|/1 = 10 %, |1.8−2|/2 = 10 %, |2.7−3|/3 = 10 %, |−4.4−(−4)|/4 = 10 %
    let e = relative_average_error(&[1.1, 1.8, 2.7, -4.4], &[1.0, 2.0, 3.0, -4.0]).unwrap();
    assert!((e - 10.0).abs() < 1e-12);
    let e = relative_average_error(&[2.0, 1.0], &[1.0, 1.0]).unwrap();
    assert!((e - 50.0).abs() < 1e-12);
    assert_eq!(
        relative_average_error(&[1.0, 1.0], &[1.0, 0.0]),
        Err(Error::Run(RunError::ZeroReference {
            name: "b",
            index: 1
        }))
    );
    assert!(matches!(
        relative_average_error(&[1.0], &[1.0, 2.0]),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
}

#[test]
fn l1_and_kolmogorov_smirnov_distances() {
    // L1 between N(0,1) and N(1,1): 2 (2Φ(1/2) − 1)
    let x: Vec<f64> = (0..=16_000).map(|i| -8.0 + 1e-3 * i as f64).collect();
    let p: Vec<f64> = x.iter().map(|&x| normal_pdf(x)).collect();
    let q: Vec<f64> = x.iter().map(|&x| normal_pdf(x - 1.0)).collect();
    let exact = 2.0 * (2.0 * 0.691_462_461_274_013_1 - 1.0);
    let d = l1_distance(&x, &p, &q).unwrap();
    assert!((d - exact).abs() < 1e-6, "{d} vs {exact}");
    assert_eq!(l1_distance(&x, &p, &p).unwrap(), 0.0);

    let a = normals(3_000, 31);
    assert_eq!(ks_two_sample(&a, &a).unwrap(), 0.0);
    let mut shuffled = a.clone();
    shuffled.reverse();
    assert_eq!(ks_two_sample(&a, &shuffled).unwrap(), 0.0);
    assert_eq!(
        ks_two_sample(&[1.0, 2.0, 3.0, 4.0], &[3.0, 4.0, 5.0, 6.0]).unwrap(),
        0.5
    );
    assert_eq!(
        ks_two_sample(&[1.0, 1.0, 2.0], &[1.0, 2.0, 2.0]).unwrap(),
        1.0 / 3.0
    );
    for (n, seed) in [(100, 32), (2_000, 33), (20_000, 34)] {
        let xs = normals(n, seed);
        let d = ks_statistic(&xs, normal_cdf).unwrap();
        let crit = ks_critical_value(0.01, n).unwrap();
        println!("KS N(0,1), n = {n}: D = {d:.4}, 99 % critical {crit:.4}");
        assert!(d < crit);
        assert!((crit - 1.6276 / (n as f64).sqrt()).abs() < 1e-4);
    }
    // a shifted sample is rejected
    let shifted: Vec<f64> = normals(2_000, 35).iter().map(|x| x + 0.3).collect();
    assert!(ks_statistic(&shifted, normal_cdf).unwrap() > ks_critical_value(0.01, 2_000).unwrap());
    assert!(matches!(
        ks_statistic(&[0.5], |_| 2.0),
        Err(Error::Config(ConfigError::OutOfRange { name: "cdf", .. }))
    ));
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

#[test]
fn bad_input_is_a_named_error() {
    let empty: [f64; 0] = [];
    assert!(matches!(
        Kde1d::new(&empty, Bandwidth::Silverman),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        Kde1d::new(&[1.0, 2.0], Bandwidth::Fixed(0.0)),
        Err(Error::Config(ConfigError::NotPositive {
            name: "bandwidth",
            ..
        }))
    ));
    assert!(matches!(
        Kde1d::new(&[1.0, 2.0], Bandwidth::Fixed(-1.0)),
        Err(Error::Config(ConfigError::NotPositive {
            name: "bandwidth",
            ..
        }))
    ));
    assert!(matches!(
        Kde1d::new(&[1.0, 2.0], Bandwidth::Fixed(f64::NAN)),
        Err(Error::Config(ConfigError::NotFinite {
            name: "bandwidth",
            ..
        }))
    ));
    assert!(matches!(
        Kde1d::new(&[3.0, 3.0, 3.0], Bandwidth::Silverman),
        Err(Error::Config(ConfigError::NotPositive {
            name: "bandwidth",
            ..
        }))
    ));
    assert!(matches!(
        Kde1d::new(&[1.0, f64::NAN], Bandwidth::Scott),
        Err(Error::Config(ConfigError::NotFinite {
            name: "samples",
            ..
        }))
    ));
    assert!(matches!(
        Kde2d::new(&[(0.0, 0.0)], Bandwidth2d::Scott),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        Kde2d::new(&[(0.0, 1.0), (1.0, 0.0)], Bandwidth2d::Fixed(1.0, 0.0)),
        Err(Error::Config(ConfigError::NotPositive {
            name: "bandwidth_y",
            ..
        }))
    ));
    assert!(matches!(
        UniformGrid::new(0.0, 1.0, 1),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        UniformGrid::new(1.0, 0.0, 5),
        Err(Error::Config(ConfigError::EmptyInterval { .. }))
    ));
    assert!(matches!(
        Histogram::from_samples(&[1.0], 0.0, 2.0, 0),
        Err(Error::Config(ConfigError::TooFew { name: "bins", .. }))
    ));
    assert!(matches!(
        quantile(&[1.0], 1.5),
        Err(Error::Config(ConfigError::OutOfRange { name: "p", .. }))
    ));
    assert!(matches!(
        Boxplot::from_samples(&empty),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        center_distance(&[1.0, 2.0], &[1.0]),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
    // windows outside the data, or holding no sample
    let t = [0.0, 1.0, 2.0];
    let xs = [State::<2>::zeros(); 3];
    let outside = CenterDistance::new(0, 1, TimeWindow::new(1.5, 3.0).unwrap());
    assert!(matches!(
        outside.of_samples(&t, &xs),
        Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
    ));
    let between = CenterDistance::new(0, 1, TimeWindow::new(1.2, 1.8).unwrap());
    assert!(matches!(
        between.of_samples(&t, &xs),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    let bad_index = CenterDistance::new(0, 2, TimeWindow::new(0.0, 1.0).unwrap());
    assert!(matches!(
        bad_index.of_samples(&t, &xs),
        Err(Error::Config(ConfigError::IndexOutOfRange {
            name: "v",
            index: 2,
            len: 2
        }))
    ));
    assert!(matches!(
        phase_portrait(&[0.0, 0.0, 1.0], &xs, (0, 1), None),
        Err(Error::Config(ConfigError::NotIncreasing { .. }))
    ));
    assert!(matches!(
        phase_portrait(&t, &xs[..2], (0, 1), None),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
    assert!(matches!(
        TimeWindow::new(f64::NAN, 1.0),
        Err(Error::Config(ConfigError::NotFinite { .. }))
    ));
    assert!(matches!(
        Settling::relative(0.0),
        Err(Error::Config(ConfigError::NotPositive {
            name: "fraction",
            ..
        }))
    ));
    assert!(matches!(
        Settling::default().duration(&[0.0, 1.0], &[1.0, f64::INFINITY]),
        Err(Error::Config(ConfigError::NotFinite { name: "values", .. }))
    ));
    assert!(matches!(
        Settling::default()
            .with_final_level(FinalLevel::MeanAfter(5.0))
            .unwrap()
            .duration(&[0.0, 1.0], &[1.0, 1.0]),
        Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
    ));
    assert!(matches!(
        interval_probability(&[1.0], 2.0, 1.0),
        Err(Error::Config(ConfigError::EmptyInterval { .. }))
    ));
    assert!(matches!(
        Stroboscopic::new(0.0, 3),
        Err(Error::Config(ConfigError::NotPositive { .. }))
    ));
    assert!(matches!(
        Stroboscopic::new(1.0, 0),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        Stroboscopic::new(1.0, 1).unwrap().with_phase(-1.0),
        Err(Error::Config(ConfigError::Negative { .. }))
    ));
    assert!(matches!(
        Hyperplane::new(State::<2>::zeros(), 0.0, Direction::Either),
        Err(Error::Config(ConfigError::NotPositive {
            name: "normal",
            ..
        }))
    ));
    assert!(matches!(
        Hyperplane::<2>::coordinate(2, 0.0, Direction::Either),
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
    assert!(matches!(
        Benettin::new(2.0, 1.0, 10.0),
        Err(Error::Config(ConfigError::StepLargerThanHorizon { .. }))
    ));
    assert!(matches!(
        Benettin::new(0.1, 1.0, 10.0).unwrap().separation(0.0),
        Err(Error::Config(ConfigError::NotPositive { .. }))
    ));
    assert!(matches!(
        ks_two_sample(&empty, &[1.0]),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        ks_critical_value(1.0, 10),
        Err(Error::Config(ConfigError::OutOfRange { .. }))
    ));
    assert!(matches!(
        l1_distance(&[0.0, 1.0], &[1.0, 1.0], &[1.0]),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
    let g = UniformGrid::new(0.0, 1.0, 3).unwrap();
    let g2 = UniformGrid::new(0.0, 1.0, 4).unwrap();
    let a = Density1d::new(g, vec![1.0; 3]).unwrap();
    let b = Density1d::new(g2, vec![1.0; 4]).unwrap();
    assert!(matches!(
        a.l1_distance(&b),
        Err(Error::Config(ConfigError::GridMismatch { .. }))
    ));
    assert!(matches!(
        Density1d::new(g, vec![1.0; 2]),
        Err(Error::Config(ConfigError::LengthMismatch { .. }))
    ));
    // a trajectory with NaN states
    let traj = geardyn::integrate::Trajectory {
        t: vec![0.0, 1.0],
        x: vec![State::<2>::zeros(), State::<2>::new(f64::NAN, 0.0)],
    };
    assert!(matches!(
        Hyperplane::<2>::coordinate(0, 0.5, Direction::Either)
            .unwrap()
            .from_samples(&Harmonic, &traj),
        Err(Error::Config(ConfigError::NotFinite { name: "states", .. }))
    ));
}

fn special_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        -1e3..1e3f64,
        prop::num::f64::ANY,
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    #[test]
    fn sample_analysers_never_panic(
        xs in prop::collection::vec(special_f64(), 0..12),
        ys in prop::collection::vec(special_f64(), 0..12),
        h in special_f64(),
        a in special_f64(),
        b in special_f64(),
        bins in 0usize..50,
    ) {
        for rule in [Bandwidth::Silverman, Bandwidth::Scott, Bandwidth::Fixed(h)] {
            if let Ok(k) = Kde1d::new(&xs, rule) {
                let _ = k.density(a);
                if let Ok(g) = UniformGrid::new(a, b, 17) {
                    let p = k.on_grid(&g);
                    let _ = p.integral();
                    let _ = p.probability(a, b);
                    let _ = p.at(h);
                }
            }
        }
        let pairs: Vec<(f64, f64)> = xs.iter().copied().zip(ys.iter().copied()).collect();
        for rule in [Bandwidth2d::Scott, Bandwidth2d::Robust, Bandwidth2d::Fixed(h, a)] {
            if let Ok(k) = Kde2d::new(&pairs, rule) {
                let _ = k.density(a, b);
                if let (Ok(gx), Ok(gy)) = (UniformGrid::new(a, b, 9), UniformGrid::new(-1.0, 1.0, 7)) {
                    let p = k.on_grid(&gx, &gy).unwrap();
                    let _ = p.marginal_x();
                    let _ = p.marginal_y();
                    let _ = p.integral();
                }
            }
        }
        if let Ok(hd) = Histogram::from_samples(&xs, a, b, bins) {
            let _ = hd.probability(h, b);
            let _ = hd.renormalised();
        }
        let _ = Histogram2d::from_pairs(&pairs, (a, b, bins), (-1.0, 1.0, 3)).map(|d| d.marginal_y());
        let _ = quantile(&xs, h);
        let _ = Boxplot::from_samples(&xs);
        let _ = center_distance(&xs, &ys);
        let _ = fraction_above(&xs, h);
        let _ = interval_probability(&xs, a, b);
        let _ = relative_average_error(&xs, &ys);
        let _ = l1_distance(&xs, &ys, &ys);
        let _ = ks_two_sample(&xs, &ys);
        let _ = ks_statistic(&xs, |x| x);
        let _ = ks_critical_value(h, xs.len());
        let _ = MomentEstimate::from_samples(&xs);
        let _ = relative_noise_intensity(a, b);
        let _ = increase_rates(&[xs.clone(), ys.clone()]);
        if let Ok(s) = Settling::relative(h).and_then(|s| s.with_final_level(FinalLevel::MeanAfter(a))) {
            let t: Vec<f64> = (0..xs.len()).map(|i| i as f64).collect();
            let _ = s.duration(&t, &xs);
            let _ = s.duration(&ys, &xs);
        }
        let _ = Settling::absolute(a).map(|s| s.duration(&xs, &ys));
        if let Ok(w) = TimeWindow::new(a, b) {
            let states: Vec<State<2>> = ys.iter().map(|&y| State::<2>::new(y, h)).collect();
            let _ = CenterDistance::new(0, 1, w).of_samples(&xs, &states);
            let _ = phase_portrait(&xs, &states, (1, 0), Some(w));
        }
    }

    #[test]
    fn dynamical_analysers_never_panic(
        p in special_f64(),
        q in special_f64(),
        r in special_f64(),
        n in 0usize..4,
    ) {
        let _ = Stroboscopic::new(p, n).and_then(|s| s.with_phase(q));
        let _ = Hyperplane::new(State::<2>::new(p, q), r, Direction::Rising);
        let _ = Benettin::new(p, q, r).and_then(|b| b.transient(p)).and_then(|b| b.separation(q));
        // small, valid-by-construction runs with random parameters
        if let Ok(s) = Stroboscopic::new(p.abs().clamp(0.1, 2.0), n.max(1)) {
            let _ = s.section(&Harmonic, 0.0, State::<2>::new(q, r), options(1e-6, 1e-9));
        }
        if let Ok(plane) = Hyperplane::new(State::<2>::new(p, q), r, Direction::Either) {
            let traj = geardyn::integrate::Trajectory {
                t: vec![0.0, 0.5, 1.0],
                x: vec![State::<2>::new(1.0, 0.0), State::<2>::new(0.0, 1.0), State::<2>::new(-1.0, 0.0)],
            };
            let _ = plane.from_samples(&Harmonic, &traj);
        }
        if let Ok(b) = Benettin::new(p.abs().clamp(0.01, 0.1), 0.5, 2.0) {
            let _ = b.estimate(&Harmonic, 0.0, State::<2>::new(q, r));
        }
        let cd = CenterDistance::new(0, 1, TimeWindow::new(0.0, 1.0).unwrap());
        let _ = cd.of_system(&Harmonic, p, State::<2>::new(q, r), options(1e-6, 1e-9));
    }
}

// ---------------------------------------------------------------------------------------
// Analysers as observers of any stepper; the variational equation
// ---------------------------------------------------------------------------------------

#[derive(Debug)]
struct Duffing;
impl System<2> for Duffing {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -0.1 * x[1] - x[0] - x[0] * x[0] * x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

/// The default `jvp_into` (central difference) against the exact Jacobian
/// `[[0, 1], [−1 − 3x², −0.1]]`: relative error of order `1e-10`.
#[test]
fn jvp_into_default_matches_the_exact_jacobian() {
    let x = State::<2>::new(0.7, -0.3);
    let v = State::<2>::new(0.4, 1.1);
    let mut out = State::<2>::zeros();
    Duffing.jvp_into(0.0, &x, &v, &mut out);
    let exact = State::<2>::new(v[1], (-1.0 - 3.0 * x[0] * x[0]) * v[0] - 0.1 * v[1]);
    assert!(
        (out - exact).amax() < 1e-9 * exact.amax(),
        "{out} vs {exact}"
    );
    Duffing.jvp_into(0.0, &x, &State::<2>::zeros(), &mut out);
    assert_eq!(out, State::<2>::zeros());
}

/// The crossings and center-distance observers on an RK4 stepper give what the
/// sample-based analysers give on the recorded run, bit for bit.
#[test]
fn observers_match_the_analysers_of_the_recorded_run() {
    use geardyn::analysis::{CenterDistance, Hyperplane, TimeWindow};
    use geardyn::integrate::observe;
    let x0 = State::<2>::new(1.0, 0.0);
    let rk4 = Rk4::new(0.005).unwrap();
    let path = rk4.solve(&Duffing, 0.0, x0, 30.0).unwrap();
    let plane = Hyperplane::coordinate(1, 0.0, Direction::Falling).unwrap();
    let cd = CenterDistance::new(0, 1, TimeWindow::new(20.0, 30.0).unwrap());
    let mut both = (plane.crossings(&Duffing), cd.observer::<2>().unwrap());
    observe(
        &mut rk4.stepper(&Duffing, 0.0, x0, 30.0).unwrap(),
        &mut both,
    )
    .unwrap();
    let (crossings, center) = both;
    assert_eq!(
        crossings.into_section(),
        plane.from_samples(&Duffing, &path).unwrap()
    );
    assert_eq!(
        center.distance().unwrap(),
        cd.of_samples(&path.t, &path.x).unwrap()
    );
    let outside = CenterDistance::new(0, 1, TimeWindow::new(40.0, 50.0).unwrap());
    assert!(matches!(
        outside.observer::<2>().unwrap().distance(),
        Err(Error::Config(ConfigError::TooFew { .. }))
    ));
    assert!(matches!(
        CenterDistance::new(0, 2, TimeWindow::new(0.0, 1.0).unwrap()).observer::<2>(),
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}

/// Rice's formula against the crossings counted on simulated paths of the stationary
/// linear oscillator `ẍ + c ẋ + k x = √r ξ` (σ_x² = r/(2ck), σ_v² = r/(2c)): the mean
/// count of up-crossings of `b = σ_x` over `[20, 200]` s per path, across 64 independent
/// paths, within 4 standard errors of `ν⁺(b) · 180 s` from the closed form; the grid
/// density of the stationary normal gives the same rate to its quadrature error.
#[test]
fn rice_rate_matches_counted_upcrossings() {
    use geardyn::analysis::CrossingRate;
    use geardyn::integrate::sde::SdeSolver;
    use geardyn::nalgebra::Matrix2;
    use geardyn::pi::{BivariateNormal, Density, PhaseGrid};
    use geardyn::testing::LinearOscillator;

    let sys = LinearOscillator {
        c: 0.5,
        k: 4.0 * PI * PI,
        sqrt_r: 1.0,
    };
    let (sx2, sv2) = (1.0 / (2.0 * sys.c * sys.k), 1.0 / (2.0 * sys.c));
    let normal =
        BivariateNormal::new(State::<2>::zeros(), Matrix2::new(sx2, 0.0, 0.0, sv2)).unwrap();
    let b = sx2.sqrt();
    let (burn, end, dt) = (20.0, 200.0, 1e-3);
    let solver = SdeSolver::new(Sra1, dt).unwrap();
    let counts: Vec<f64> = (0..64u64)
        .map(|p| {
            let rng = ChaCha8Rng::seed_from_u64(9100 + p);
            let mut st = solver
                .stepper(&sys, 0.0, State::<2>::zeros(), end, rng)
                .unwrap();
            let (mut below, mut n) = (true, 0u32);
            while !st.is_finished() {
                st.step().unwrap();
                let x = st.state()[0];
                if st.t() > burn && below && x >= b {
                    n += 1;
                }
                below = x < b;
            }
            f64::from(n)
        })
        .collect();
    let counted = MomentEstimate::from_samples(&counts).unwrap();
    let exact = normal.upcrossing_rate(b).unwrap();
    let expected = exact * (end - burn);
    let z = (counted.mean() - expected) / counted.mean_se();
    assert!(
        z.abs() < 4.0,
        "counted {counted:?}, Rice {expected} (z = {z})"
    );

    let grid = PhaseGrid::new((-8.0 * b, 8.0 * b), 161, (-8.0, 8.0), 160).unwrap();
    let on_grid = Density::from_normal(grid, &normal)
        .unwrap()
        .upcrossing_rate(b)
        .unwrap();
    assert!(
        (on_grid - exact).abs() < 1e-3 * exact,
        "{on_grid} vs {exact}"
    );
}

/// Rice's formula on a kernel estimate: with a fixed bandwidth `H = diag(h_x², h_v²)` the
/// expected estimate of a normal density `N(0, Σ)` is exactly `N(0, Σ + H)`, so the rate
/// from 20 000 independent normal pairs lies within 4 standard errors (from 20 batches)
/// of that normal's closed-form rate.
#[test]
fn rice_rate_of_a_kernel_estimate_is_unbiased_for_the_smoothed_normal() {
    use geardyn::analysis::CrossingRate;
    use geardyn::nalgebra::Matrix2;
    use geardyn::pi::BivariateNormal;

    let (sx, sv, hx, hv, b) = (0.16, 1.0, 0.04, 0.25, 0.2);
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let pairs: Vec<(f64, f64)> = (0..20_000)
        .map(|_| {
            let (a, c): (f64, f64) = (
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            );
            (sx * a, sv * c)
        })
        .collect();
    let rule = Bandwidth2d::Fixed(hx, hv);
    let batches: Vec<f64> = pairs
        .chunks(1000)
        .map(|c| Kde2d::new(c, rule).unwrap().upcrossing_rate(b).unwrap())
        .collect();
    let all = Kde2d::new(&pairs, rule)
        .unwrap()
        .upcrossing_rate(b)
        .unwrap();
    let m = MomentEstimate::from_samples(&batches).unwrap();
    assert!(
        (m.mean() - all).abs() < 1e-12 * all,
        "linear in the samples"
    );
    let smoothed = BivariateNormal::new(
        State::<2>::zeros(),
        Matrix2::new(sx * sx + hx * hx, 0.0, 0.0, sv * sv + hv * hv),
    )
    .unwrap()
    .upcrossing_rate(b)
    .unwrap();
    let z = (all - smoothed) / m.mean_se();
    assert!(z.abs() < 4.0, "{all} vs {smoothed} (z = {z})");
}

/// The Welch spectrum of an ensemble against the exact spectrum of the stationary linear
/// oscillator `ẍ + c ẋ + k x = √D ξ`, one-sided in Hz `G(f) = 2D / ((k − ω²)² + (cω)²)`
/// (`S_x(ω) = (D/2π) / ((k − ω²)² + (cω)²)` two-sided). Two checks:
/// - the exact expectation of the estimator (window, leakage and aliasing included), from
///   the exact autocovariance `R(τ)` of the sampled process, agrees with `G(f_k)` to the
///   smoothing of the Hann window (1 % up to 10 Hz with 0.024 Hz bins);
/// - the ensemble's estimate is within 4.5 standard errors (between paths) of that
///   expectation at every bin up to 10 Hz.
#[test]
fn welch_spectrum_of_the_linear_oscillator_is_exact() {
    use geardyn::analysis::WelchPsd;
    use geardyn::analysis::{Detrend, Welch};
    use geardyn::testing::LinearOscillator;

    let sys = LinearOscillator {
        c: 2.0,
        k: 4.0 * PI * PI,
        sqrt_r: 1.0,
    };
    let d = sys.sqrt_r * sys.sqrt_r;
    let (dt, n, l) = (0.01, 32768, 4096);
    let grid: Vec<f64> = (0..n).map(|i| 20.0 + i as f64 * dt).collect();
    let welch = Welch::new(l, dt).unwrap().detrend(Detrend::None);
    let config = EnsembleConfig::new(32, 0.0, &grid, 2e-3).unwrap().seed(12);
    let (_, psd) = Ensemble::new(&sys, Sra1, config)
        .run_with(WelchPsd::new(0, &grid, welch.clone()).unwrap())
        .unwrap();
    let s = psd.spectrum().unwrap();
    assert_eq!((s.series(), s.segments()), (32, 15));

    // the exact autocovariance of x and the exact expectation of the estimate
    let wn = sys.k.sqrt();
    let zeta = sys.c / (2.0 * wn);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let var = d / (2.0 * sys.c * sys.k);
    let r = |tau: f64| {
        let t = tau.abs();
        var * (-zeta * wn * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
    };
    let w: Vec<f64> = (0..l)
        .map(|m| 0.5 * (1.0 - (2.0 * PI * m as f64 / l as f64).cos()))
        .collect();
    let u: f64 = w.iter().map(|x| x * x).sum();
    let lag: Vec<f64> = (0..l)
        .map(|t| (0..l - t).map(|m| w[m] * w[m + t]).sum::<f64>() * r(t as f64 * dt))
        .collect();
    let expected = |k: usize| {
        let sum: f64 = lag[0]
            + 2.0
                * (1..l)
                    .map(|t| lag[t] * (2.0 * PI * (k * t) as f64 / l as f64).cos())
                    .sum::<f64>();
        2.0 * dt / u * sum
    };
    let g_exact = |f: f64| {
        let om = 2.0 * PI * f;
        2.0 * d / ((sys.k - om * om).powi(2) + (sys.c * om).powi(2))
    };
    let se = s.std_error().unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for (k, (g, se)) in s.density().iter().zip(se).enumerate().take(411).skip(1) {
        let f = k as f64 * s.resolution();
        let e = expected(k);
        worst.0 = worst.0.max((e / g_exact(f) - 1.0).abs());
        let z = (g - e) / se;
        worst.1 = worst.1.max(z.abs());
        assert!(
            z.abs() < 4.5,
            "bin {k} ({f} Hz): {} vs {e} (z = {z})",
            s.density()[k]
        );
    }
    assert!(worst.0 < 0.01, "leakage {}", worst.0);
    assert!(
        worst.1 > 0.5,
        "the spread between paths is the standard error"
    );
}
