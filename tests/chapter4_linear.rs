//! The Chapter 4 model on the by-eye values (`values::chapter4_by_eye`) made linear (no
//! backlash): where the Monte Carlo reference's slow convergence in the step comes from.
//!
//! With friction (`μ = 0.04`) the one-mesh-period Floquet multipliers of the linear model
//! nearly coalesce (`cos θ = tr Φ / (2 √det Φ) ≈ 0.993`, against 0.44 at `μ = 0`): the
//! model sits at the edge of a parametric-resonance tongue, where the stationary variance
//! is very sensitive to the phase advance per mesh period. SRA1's deterministic part is a
//! two-stage second-order Runge–Kutta rule whose oscillator runs fast by `(ωh)²/6`; that
//! phase error, not the handling of the coefficient jumps, is what the ensemble's σ
//! shows. The jumps are reported where `L` and `k` jump, SRA1's monodromy converges at
//! second order, the exact covariance of SRA1's discrete map equals the ensemble's, and
//! SRA3 (third-order deterministic part) matches the Lyapunov solution at the same step.
//!
//! Statistical tolerances are stated in standard errors (SE); seeds are fixed.

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::excitation::{FourierSeries, WhiteNoise};
use geardyn::integrate::sde::{Increment, SdeScheme, SdeSolver, Sra1, Sra3};
use geardyn::integrate::{Rk4, Stepper as _};
use geardyn::mesh::{Backlash, Friction, SquareWave};
use geardyn::pi::{Gaussian, GaussianForm};
use geardyn::system::{Coefficients, FrictionCoefficients, GeneralPair, LoadInput, State, System};
use geardyn_thesis::values;
use nalgebra::{Matrix2, SVector};
use rand::SeedableRng;

type Linear =
    geardyn::system::LoadNoise<GeneralPair<FrictionCoefficients<SquareWave>, FourierSeries>>;

const MESH_PERIOD: f64 = 2.5e-3;

/// `values::chapter4_by_eye()` (the values this study was made on: light damping, at the
/// edge of the tongue) with `b = 0`, friction coefficient `mu`, and the load noise.
fn linear_chapter4(mu: f64) -> Linear {
    let base = values::chapter4_by_eye().unwrap();
    let co = base.coefficients();
    let fr = co.friction();
    let coefficients = FrictionCoefficients::new(
        co.mesh().damping(),
        *co.mesh().stiffness(),
        Backlash::new(0.0).unwrap(),
        Friction::new(mu, fr.factors(), fr.mesh_angle()).unwrap(),
        co.pinion(),
    );
    GeneralPair::new(coefficients, base.load().clone())
        .with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY).unwrap())
}

/// The steps of the library's fixed-step clock on `[t0, t1]` (the one every driver and the
/// ensemble's batches follow): nominal `h`, shortened to land on every reported
/// discontinuity and on `t1`; read off a stepper, whose step times depend on time alone.
fn steps(sys: &Linear, t0: f64, t1: f64, h: f64) -> Vec<(f64, f64)> {
    let solver = SdeSolver::new(Sra1, h).unwrap();
    let rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut stepper = solver
        .stepper(sys, t0, State::<2>::zeros(), t1, rng)
        .unwrap();
    let mut out = Vec::new();
    while !stepper.is_finished() {
        let t = stepper.t();
        stepper.step().unwrap();
        out.push((t, stepper.t() - t));
    }
    out
}

/// The affine map of one step: `x' = M x + m + G (ΔW, I10)`.
fn step_map(
    step: impl Fn(f64, f64, &mut State<2>, &Increment<1>),
    t: f64,
    h: f64,
) -> (Matrix2<f64>, Matrix2<f64>) {
    let zero = Increment::<1>::default();
    let mut x0 = State::<2>::zeros();
    step(t, h, &mut x0, &zero);
    let mut m = Matrix2::zeros();
    let mut g = Matrix2::zeros();
    for j in 0..2 {
        let mut e = State::<2>::zeros();
        e[j] = 1.0;
        step(t, h, &mut e, &zero);
        m.set_column(j, &(e - x0));
        let mut inc = Increment::<1>::default();
        if j == 0 {
            inc.dw = SVector::<f64, 1>::new(1.0);
        } else {
            inc.i10 = SVector::<f64, 1>::new(1.0);
        }
        let mut y = State::<2>::zeros();
        step(t, h, &mut y, &inc);
        g.set_column(j, &(y - x0));
    }
    (m, g)
}

/// The one-mesh-period monodromy of a scheme's deterministic map, from 0.1 s.
fn monodromy(sys: &Linear, h: f64, rk4: bool) -> Matrix2<f64> {
    let mut phi = Matrix2::identity();
    for (t, hh) in steps(sys, 0.1, 0.1 + MESH_PERIOD, h) {
        let (m, _) = step_map(
            |t, h, x, inc| {
                if rk4 {
                    Rk4::new(h).unwrap().step(sys, t, h, x)
                } else {
                    Sra1.step(sys, t, h, x, inc)
                }
            },
            t,
            hh,
        );
        phi = m * phi;
    }
    phi
}

/// `cos θ` of the Floquet multipliers `√det e^{±iθ}`.
fn floquet_cos(phi: &Matrix2<f64>) -> f64 {
    phi.trace() / (2.0 * phi.determinant().sqrt())
}

/// The exact covariance of a scheme's discrete map from rest, averaged (σ1, σ2) over `times`.
fn discrete_sigma<Sch: SdeScheme>(sys: &Linear, scheme: Sch, h: f64, times: &[f64]) -> (f64, f64) {
    let mut p = Matrix2::<f64>::zeros();
    let mut t = 0.0;
    let (mut s1, mut s2) = (0.0, 0.0);
    for &target in times {
        for (ts, hh) in steps(sys, t, target, h) {
            let (m, g) = step_map(|t, h, x, inc| scheme.step(sys, t, h, x, inc), ts, hh);
            // (ΔW, I10) covariance over a step of length hh.
            let q = Matrix2::new(hh, 0.5 * hh * hh, 0.5 * hh * hh, hh * hh * hh / 3.0);
            p = m * p * m.transpose() + g * q * g.transpose();
        }
        t = target;
        s1 += p[(0, 0)].sqrt();
        s2 += p[(1, 1)].sqrt();
    }
    let n = times.len() as f64;
    (s1 / n, s2 / n)
}

fn window() -> Vec<f64> {
    (0..=20).map(|i| 0.05 + i as f64 * 2.5e-3).collect()
}

/// Window averages of σ1 and of its standard error `σ/√(2(n−1))` (the SE of the average
/// of correlated times is at most the average SE).
fn ensemble_sigma(s: &EnsembleStats, n: u64, len: usize) -> (f64, f64) {
    let sig = (1..len).map(|i| s.moments(0, i).std()).sum::<f64>() / (len - 1) as f64;
    (sig, sig / (2.0 * (n as f64 - 1.0)).sqrt())
}

#[test]
fn reported_discontinuities_are_where_lever_and_stiffness_jump() {
    let sys = linear_chapter4(values::CH4_MU);
    let t0 = 0.1;
    let mut reported = Vec::new();
    let mut t = t0;
    while let Some(d) = sys.next_discontinuity(t) {
        if d > t0 + MESH_PERIOD + 1e-9 {
            break;
        }
        reported.push(d);
        t = d;
    }
    // Sample L and k finely; an L jump is a change far above its slope over one sample.
    let c = sys.inner().coefficients();
    let n = 200_000;
    let dt = MESH_PERIOD / n as f64;
    let mut seen = Vec::new();
    let mut prev = c.at(t0 + 0.5 * dt);
    for i in 1..n {
        let cur = c.at(t0 + (i as f64 + 0.5) * dt);
        if cur.stiffness != prev.stiffness || (cur.lever - prev.lever).abs() > 1e-4 {
            seen.push(t0 + i as f64 * dt);
        }
        prev = cur;
    }
    let last = c.at(t0 + MESH_PERIOD + 0.5 * dt);
    if last.stiffness != prev.stiffness || (last.lever - prev.lever).abs() > 1e-4 {
        seen.push(t0 + MESH_PERIOD);
    }
    assert_eq!(reported.len(), seen.len(), "{reported:?} vs {seen:?}");
    for (r, s) in reported.iter().zip(&seen) {
        assert!((r - s).abs() <= dt, "reported {r} vs sampled {s}");
    }
    // Just inside each side of every reported jump, L or k differs.
    for &d in &reported {
        let (a, b) = (c.at(d - 1e-12), c.at(d + 1e-12));
        assert!(a.stiffness != b.stiffness || (a.lever - b.lever).abs() > 1e-4);
    }
}

#[test]
fn sra1_monodromy_converges_at_second_order_across_the_jumps() {
    // A jump missed or read on the wrong side would leave an O(h) error in the
    // one-period map; the trace error of SRA1's map falls 4-fold per halving.
    for mu in [values::CH4_MU, 0.0] {
        let sys = linear_chapter4(mu);
        let exact = monodromy(&sys, 2.5e-7, true);
        let err: Vec<f64> = [1e-6, 5e-7, 2.5e-7]
            .iter()
            .map(|&h| (monodromy(&sys, h, false).trace() - exact.trace()).abs())
            .collect();
        println!("mu {mu}: SRA1 trace errors {err:?}");
        for w in err.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.0..5.5).contains(&ratio), "mu {mu}: ratio {ratio}");
        }
    }
    // With friction the exact multipliers nearly coalesce (edge of a resonance tongue).
    let with = floquet_cos(&monodromy(&linear_chapter4(values::CH4_MU), 2.5e-7, true));
    let without = floquet_cos(&monodromy(&linear_chapter4(0.0), 2.5e-7, true));
    println!("Floquet cos(theta): mu 0.04 {with:.5}, mu 0 {without:.5}");
    assert!(with > 0.99 && with < 1.0);
    assert!(without < 0.5);
}

#[test]
fn ensemble_sigma_of_linear_chapter4_against_lyapunov() {
    let sys = linear_chapter4(values::CH4_MU);
    let times = window();
    let mut grid = vec![0.0];
    grid.extend(&times);
    let exact = Gaussian::new(2.5e-7)
        .unwrap()
        .with_form(GaussianForm::Statistical)
        .solve(&sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &times)
        .unwrap();
    let exact_s1 = exact.points().iter().map(|p| p.std_x()).sum::<f64>() / times.len() as f64;
    let h = 5e-7;
    let paths = 400;
    let cfg = || EnsembleConfig::new(paths, 0.0, &grid, h).unwrap().seed(11);
    let sra3 = Ensemble::new(&sys, Sra3, cfg())
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap();
    let sra1 = Ensemble::new(&sys, Sra1, cfg())
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap();
    let (s3, se3) = ensemble_sigma(sra3.stats(), paths, grid.len());
    let (s1, se1) = ensemble_sigma(sra1.stats(), paths, grid.len());
    let (map1, _) = discrete_sigma(&sys, Sra1, h, &times);
    let (map3, _) = discrete_sigma(&sys, Sra3, h, &times);
    println!(
        "exact sigma1 {exact_s1:.4e}; SRA3 ensemble {s3:.4e} (map {map3:.4e}); SRA1 ensemble {s1:.4e} (map {map1:.4e}); SE {se1:.1e}"
    );
    // SRA3 matches the Lyapunov solution; so does its discrete map, to 0.5 %.
    assert!((s3 - exact_s1).abs() < 3.0 * se3);
    assert!((map3 / exact_s1 - 1.0).abs() < 5e-3);
    // SRA1's ensemble is its discrete map's covariance (sampling, ΔW and I10 consistent)…
    assert!((s1 - map1).abs() < 3.0 * se1);
    // …and that map is far below the exact σ at this step: the bias is the scheme's.
    assert!(exact_s1 - map1 > 4.0 * se1);
    assert!(exact_s1 - s1 > 4.0 * se1);
}

/// Grid path integration on the linear (no-backlash) case study, which has an exact
/// answer (the Lyapunov solution, Gaussian step 2.5e-7 s): window averages over the 500
/// times `0.35 + k·1e-4 s` of σ1, σ2 and μ1, on the default grid of `examples/chapter4.rs`
/// (61 × 201, `Δt = T_m/25`, `ω_n Δt ≈ 5.6`) and its `--pi-full` grid (121 × 321,
/// `T_m/50`), the harmonic load applied by variation of constants and by Strang
/// splitting. Slow (about two minutes in release); run with
/// `cargo test --release --test chapter4_linear -- --ignored --nocapture`.
///
/// Measured: exact σ1 = 2.8747e-4 m, σ2 = 13.710 m/s, μ1 = 9.417e-6 m. Default grid:
/// σ +6.5 % / +6.4 % either way; μ1 9.440e-6 (+0.2 %) by variation of constants,
/// 8.354e-6 (−11 %) by Strang. Full grid: σ +2.2 % / +2.2 %; μ1 9.414e-6 (−0.03 %)
/// against 9.301e-6 (−1.2 %).
#[test]
#[ignore]
fn grid_pi_on_the_linear_case_study_against_its_exact_solution() {
    use geardyn::excitation::{Constant, Harmonic};
    use geardyn::mesh::MeshStiffness;
    use geardyn::pi::{Density, Jacobian, PathIntegration, PhaseGrid, PiOptions, Timing};
    let full = linear_chapter4(values::CH4_MU);
    let mean_load = GeneralPair::new(
        full.inner().coefficients().clone(),
        Constant::new(values::CH4_F0).unwrap(),
    )
    .with_noise(full.noise());
    let tm = full.inner().coefficients().mesh().stiffness().period()
        / full.inner().coefficients().pinion().speed();
    let times: Vec<f64> = (0..500).map(|k| 0.35 + k as f64 * 1e-4).collect();
    let mut at = vec![0.1];
    at.extend(&times);
    let exact = Gaussian::new(2.5e-7)
        .unwrap()
        .with_form(GaussianForm::Statistical)
        .solve(&full, 0.0, State::<2>::zeros(), Matrix2::zeros(), &at)
        .unwrap();
    let n = times.len() as f64;
    let window = |f: &dyn Fn(&geardyn::pi::GaussianPoint) -> f64| {
        exact.points()[1..].iter().map(f).sum::<f64>() / n
    };
    let ex = [
        window(&|p| p.std_x()),
        window(&|p| p.std_v()),
        window(&|p| p.mean()[0]),
    ];
    eprintln!(
        "exact: σ1 {:.4e} m, σ2 {:.4} m/s, μ1 {:.4e} m",
        ex[0], ex[1], ex[2]
    );
    let start = exact.points()[0].normal().unwrap();
    let h = Harmonic::new(values::CH4_F1, values::CH4_OMEGA, 0.0).unwrap();
    // (grid, nx, nv, steps per mesh period, RK4 sub-steps, σ tolerance, μ1 tolerance)
    for (name, nx, nv, per, sub, sigma_tol, mu_tol) in [
        ("default", 61, 201, 25, 20, 0.08, 0.01),
        ("full", 121, 321, 50, 10, 0.03, 0.005),
    ] {
        let mut mu_err = [0.0; 2];
        for (k, linearised) in [false, true].into_iter().enumerate() {
            let opts = PiOptions::new()
                .substeps(sub)
                .unwrap()
                .jacobian(Jacobian::Liouville);
            let opts = if linearised {
                opts.forcing_linearised(h, State::<2>::zeros()).unwrap()
            } else {
                opts.forcing(h)
            };
            let dt = tm / per as f64;
            let g = PhaseGrid::new((-1.5e-3, 1.5e-3), nx, (-60.0, 60.0), nv).unwrap();
            let pi = PathIntegration::new(
                &mean_load,
                g,
                0.1,
                dt,
                Timing::Periodic { period: tm },
                opts,
            )
            .unwrap();
            let mut st = pi.start(Density::from_normal(g, &start).unwrap()).unwrap();
            let mut got = [0.0; 3];
            for &t in &times {
                let todo = ((t - 0.1) / dt).round() as u64 - st.steps();
                pi.advance(&mut st, todo).unwrap();
                let c = st.density().covariance();
                got[0] += c[(0, 0)].sqrt() / n;
                got[1] += c[(1, 1)].sqrt() / n;
                got[2] += st.density().mean()[0] / n;
            }
            let rel: Vec<f64> = got.iter().zip(&ex).map(|(g, e)| g / e - 1.0).collect();
            eprintln!(
                "{name}, {}: σ1 {:.4e} ({:+.2} %), σ2 {:.4} ({:+.2} %), μ1 {:.4e} ({:+.2} %)",
                if linearised {
                    "variation of constants"
                } else {
                    "Strang"
                },
                got[0],
                100.0 * rel[0],
                got[1],
                100.0 * rel[1],
                got[2],
                100.0 * rel[2]
            );
            assert!(
                rel[0].abs() < sigma_tol && rel[1].abs() < sigma_tol,
                "{name}: {rel:?}"
            );
            mu_err[k] = rel[2].abs();
        }
        assert!(mu_err[1] < mu_tol, "{name}: μ1 off by {}", mu_err[1]);
        assert!(
            mu_err[0] > 2.0 * mu_err[1],
            "{name}: Strang's μ1 error {} is not larger",
            mu_err[0]
        );
    }
}
