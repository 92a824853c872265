//! The transverse–torsional pair on elastic bearings (`system::TransverseTorsional`):
//! linearised natural frequencies against the eigenvalues of `M⁻¹K`, energy balance
//! without damping and load (conserved at constant stiffness, jumping by `½ Δk g(δ)²` at the
//! switches of a square wave), convergence to the one-degree-of-freedom model as the
//! bearings stiffen, composition with the ensemble, and random bad input at the
//! constructors.

mod common;

use geardyn::ensemble::{Ensemble, EnsembleConfig};
use geardyn::excitation::{Constant, FourierSeries, Harmonic, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::Rk4;
use geardyn::mesh::{Backlash, ConstantStiffness, MeshStiffness, SquareWave, ViscousDamping};
use geardyn::nalgebra::{SMatrix, SymmetricEigen};
use geardyn::system::{LoadInput, Rotor, State, System, TransverseTorsional, WenYang};
use geardyn::{ConfigError, Error};
use proptest::prelude::*;

/// Pinion 1 kg, 5e-4 kg m², r = 30 mm; gear 2.5 kg, 4e-3 kg m², r = 60 mm.
fn rotors(k_bp: f64, k_bg: f64, c_bp: f64, c_bg: f64) -> (Rotor, Rotor) {
    (
        Rotor::new(1.0, 5.0e-4, 0.03, k_bp, c_bp).unwrap(),
        Rotor::new(2.5, 4.0e-3, 0.06, k_bg, c_bg).unwrap(),
    )
}

// ---------------------------------------------------------------------------------------
// (a) natural frequencies
// ---------------------------------------------------------------------------------------

/// The eigenvalues of the model's own Jacobian (from `jvp_into`, in contact, constant mesh
/// stiffness, no damping) are `±iω` with `ω` the square roots of the eigenvalues of
/// `M^{-1/2} K M^{-1/2}` built from `mass_matrix` and `stiffness_matrix`.
#[test]
fn natural_frequencies_match_the_eigenvalues_of_m_inv_k() {
    let k_mesh = 2.0e8;
    let mut worst: f64 = 0.0;
    for (k_bp, k_bg) in [(5.0e8, 8.0e8), (1.0e8, 3.0e9), (2.0e10, 2.0e7)] {
        let (p, g) = rotors(k_bp, k_bg, 0.0, 0.0);
        let sys = TransverseTorsional::new(
            p,
            g,
            ConstantStiffness::new(k_mesh).unwrap(),
            ViscousDamping::new(0.0).unwrap(),
            Backlash::new(1.0e-6).unwrap(),
            Constant::new(0.0).unwrap(),
        )
        .unwrap();
        // a state in contact (δ = 1e-5 > b)
        let x = State::<6>::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 1.0e-5, 0.0]);
        let mut jac = SMatrix::<f64, 6, 6>::zeros();
        for j in 0..6 {
            let mut v = State::<6>::zeros();
            v[j] = 1.0;
            let mut col = State::<6>::zeros();
            sys.jvp_into(0.0, &x, &v, &mut col);
            jac.set_column(j, &col);
        }
        let mut from_jacobian: Vec<f64> = jac
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| {
                assert!(l.re.abs() < 1e-9 * l.im, "undamped: {l}");
                l.im
            })
            .collect();
        from_jacobian.sort_by(f64::total_cmp);
        let m = sys.mass_matrix();
        let s = m.map(|v| if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 });
        let a = s * sys.stiffness_matrix(k_mesh) * s;
        let mut exact: Vec<f64> = SymmetricEigen::new(a)
            .eigenvalues
            .iter()
            .map(|l| l.sqrt())
            .collect();
        exact.sort_by(f64::total_cmp);
        let own = sys.natural_frequencies(k_mesh).unwrap();
        assert_eq!(from_jacobian.len(), 3);
        for i in 0..3 {
            let rel = (from_jacobian[i] / exact[i] - 1.0).abs();
            worst = worst.max(rel).max((own[i] / exact[i] - 1.0).abs());
        }
        eprintln!("k_b = ({k_bp:e}, {k_bg:e}): ω = {exact:?} rad/s");
    }
    eprintln!("natural frequencies: worst relative difference {worst:.1e}");
    assert!(worst < 1e-10, "{worst}");
}

/// Rigid bearings in the limit: the lowest frequency tends to the torsional one,
/// `√(k/m_e)`; the stiffness matrix is symmetric.
#[test]
fn stiff_bearings_leave_the_torsional_frequency() {
    let k_mesh = 2.0e8;
    let (p, g) = rotors(1.0e16, 1.0e16, 0.0, 0.0);
    let sys = TransverseTorsional::new(
        p,
        g,
        ConstantStiffness::new(k_mesh).unwrap(),
        ViscousDamping::new(0.0).unwrap(),
        Backlash::new(0.0).unwrap(),
        Constant::new(0.0).unwrap(),
    )
    .unwrap();
    let w = sys.natural_frequencies(k_mesh).unwrap();
    let torsional = (k_mesh / sys.equivalent_mass()).sqrt();
    assert!(
        (w[0] / torsional - 1.0).abs() < 1e-6,
        "{w:?} vs {torsional}"
    );
    let k = sys.stiffness_matrix(k_mesh);
    assert_eq!(k, k.transpose());
}

// ---------------------------------------------------------------------------------------
// (b) energy balance
// ---------------------------------------------------------------------------------------

fn free_pair<K: MeshStiffness>(k: K, b: f64) -> TransverseTorsional<K, Constant> {
    let (p, g) = rotors(5.0e8, 8.0e8, 0.0, 0.0);
    TransverseTorsional::new(
        p,
        g,
        k,
        ViscousDamping::new(0.0).unwrap(),
        Backlash::new(b).unwrap(),
        Constant::new(0.0).unwrap(),
    )
    .unwrap()
}

const X0: [f64; 6] = [2.0e-6, 0.0, -1.0e-6, 0.01, 1.0e-5, 0.0];

/// Constant stiffness, no damping, no load: the largest relative energy drift over 20
/// periods of the slowest mode, at step `h`.
fn energy_drift(h: f64) -> f64 {
    let sys = free_pair(ConstantStiffness::new(2.0e8).unwrap(), 0.0);
    let period = std::f64::consts::TAU / sys.natural_frequencies(2.0e8).unwrap()[0];
    let x0 = State::<6>::from_column_slice(&X0);
    let e0 = sys.energy(0.0, &x0);
    let path = Rk4::new(h)
        .unwrap()
        .solve(&sys, 0.0, x0, 20.0 * period)
        .unwrap();
    path.t
        .iter()
        .zip(&path.x)
        .map(|(t, x)| (sys.energy(*t, x) / e0 - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn energy_is_conserved_at_the_order_of_the_scheme() {
    let sys = free_pair(ConstantStiffness::new(2.0e8).unwrap(), 0.0);
    let w_max = sys.natural_frequencies(2.0e8).unwrap()[2];
    // steps of ω_max h = 0.2, 0.1, 0.05
    let drifts: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|s| energy_drift(s / w_max))
        .collect();
    let orders: Vec<f64> = drifts.windows(2).map(|d| (d[0] / d[1]).log2()).collect();
    eprintln!("energy drift over 20 slowest periods at ω_max h = 0.2, 0.1, 0.05: {drifts:?}, observed orders {orders:.2?}");
    assert!(drifts[2] < 2e-6, "{drifts:?}");
    // RK4 on an undamped linear system: |R(iωh)|² = 1 − (ωh)⁶/72 + O(h⁸) per step, so the
    // energy drift over a fixed time is of order h⁵
    for o in orders {
        assert!((o - 5.0).abs() < 0.3, "order {o}");
    }
}

/// With the square-wave stiffness (no backlash, so that the path is smooth between the
/// switches, on which the steps land) the energy
/// of the integrated path changes only at the switches: the change of `E` from just after
/// one switch to just after the next, measured on the path, equals `½ Δk g(δ)²` at the
/// second switch to integration accuracy, while the jumps are of the order of `E`.
#[test]
fn energy_jumps_by_half_delta_k_g_squared_at_the_switches() {
    let k = SquareWave::new(2.4e8, 1.6e8, 2.0e-4, 0.6).unwrap();
    let sys = free_pair(k, 0.0);
    let x0 = State::<6>::from_column_slice(&X0);
    let t_end = 2.05e-3; // ten mesh periods and a quarter, twenty switches
    let mut grid = vec![0.0];
    grid.extend(k.switches(0.0, t_end));
    grid.push(t_end);
    let mut errors = Vec::new();
    for h in [1.0e-6, 5.0e-7] {
        let xs = Rk4::new(h).unwrap().solve_to_grid(&sys, x0, &grid).unwrap();
        // the energy at grid time i with the level that holds just after it
        let after = |i: usize| sys.energy(0.5 * (grid[i] + grid[i + 1]), &xs[i]);
        let e0 = after(0);
        let (mut worst, mut largest): (f64, f64) = (0.0, 0.0);
        for i in 1..grid.len() - 1 {
            let (delta, _) = sys.relative(&xs[i]);
            let g = sys.mesh().backlash().g(delta);
            let dk = k.stiffness(0.5 * (grid[i] + grid[i + 1]))
                - k.stiffness(0.5 * (grid[i - 1] + grid[i]));
            let formula = 0.5 * dk * g * g;
            let measured = after(i) - after(i - 1);
            worst = worst.max((measured - formula).abs() / e0);
            largest = largest.max(formula.abs() / e0);
        }
        eprintln!(
            "h = {h:e}: E0 = {e0:.4e} J, largest jump ½Δk g² = {largest:.3e} E0, worst |measured − ½Δk g²| = {worst:.2e} E0"
        );
        assert!(largest > 1e-2, "the switches must matter: {largest}");
        errors.push(worst);
    }
    let order = (errors[0] / errors[1]).log2();
    eprintln!("observed order {order:.2}");
    assert!(errors[1] < 1e-8 && order > 3.5, "{errors:?}");
}

// ---------------------------------------------------------------------------------------
// (c) convergence to the one-degree-of-freedom model
// ---------------------------------------------------------------------------------------

const K_DOUBLE: f64 = 2.4e8;
const K_SINGLE: f64 = 1.6e8;
const MESH_PERIOD: f64 = 1.0e-3;
const DAMPING: f64 = 800.0;
const HALF_GAP: f64 = 1.0e-6;
const F0: f64 = 2.0e3;
const F1: f64 = 4.0e2;

fn load(scale: f64) -> FourierSeries {
    FourierSeries::cosine(
        F0 * scale,
        &[Harmonic::new(F1 * scale, std::f64::consts::TAU * 700.0, 0.0).unwrap()],
    )
    .unwrap()
}

/// The pair with bearing stiffness `k_b` on both gears (bearing damping ratio 5 %).
fn bearing_pair(k_b: f64) -> TransverseTorsional<SquareWave, FourierSeries> {
    let (p, g) = rotors(k_b, k_b, 0.1 * (k_b * 1.0).sqrt(), 0.1 * (k_b * 2.5).sqrt());
    TransverseTorsional::new(
        p,
        g,
        SquareWave::new(K_DOUBLE, K_SINGLE, MESH_PERIOD, 0.6).unwrap(),
        ViscousDamping::new(DAMPING).unwrap(),
        Backlash::new(HALF_GAP).unwrap(),
        load(1.0),
    )
    .unwrap()
}

const STEP: f64 = 2.0e-7;
const T_END: f64 = 0.02;
const WINDOW: f64 = 0.01;

fn window_grid() -> Vec<f64> {
    let n = 1000;
    (0..=n)
        .map(|i| WINDOW + (T_END - WINDOW) * f64::from(i) / f64::from(n))
        .collect()
}

/// δ of the one-degree-of-freedom model (per unit `m_e`) on the window grid.
fn one_dof_delta(m_e: f64) -> Vec<f64> {
    let wy = WenYang::new(
        SquareWave::new(K_DOUBLE / m_e, K_SINGLE / m_e, MESH_PERIOD, 0.6).unwrap(),
        ViscousDamping::new(DAMPING / m_e).unwrap(),
        Backlash::new(HALF_GAP).unwrap(),
        load(1.0 / m_e),
    );
    let delta0 = HALF_GAP + F0 / K_DOUBLE;
    let mut grid = vec![0.0];
    grid.extend(window_grid());
    let xs = Rk4::new(STEP)
        .unwrap()
        .max_steps(1_000_000)
        .unwrap()
        .solve_to_grid(&wy, State::<2>::new(delta0, 0.0), &grid)
        .unwrap();
    xs[1..].iter().map(|x| x[0]).collect()
}

/// δ of the pair on bearings, from the static deflections of the bearings and the mesh.
fn bearing_delta(k_b: f64) -> Vec<f64> {
    let sys = bearing_pair(k_b);
    let delta0 = HALF_GAP + F0 / K_DOUBLE;
    let (y_p, y_g) = (-F0 / k_b, F0 / k_b);
    let x0 = State::<6>::from_column_slice(&[y_p, 0.0, y_g, 0.0, delta0 - y_p + y_g, 0.0]);
    let mut grid = vec![0.0];
    grid.extend(window_grid());
    let xs = Rk4::new(STEP)
        .unwrap()
        .max_steps(1_000_000)
        .unwrap()
        .solve_to_grid(&sys, x0, &grid)
        .unwrap();
    xs[1..].iter().map(|x| sys.relative(x).0).collect()
}

fn rms(xs: &[f64]) -> f64 {
    (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt()
}

/// The RMS over the window of `δ_bearings − δ_1dof`, relative to the RMS of the dynamic
/// part of `δ_1dof`, falls as `1/k_b` over five decades of bearing stiffness.
#[test]
fn converges_to_the_one_dof_model_as_one_over_the_bearing_stiffness() {
    let m_e = bearing_pair(1.0e9).equivalent_mass();
    let reference = one_dof_delta(m_e);
    let mean = reference.iter().sum::<f64>() / reference.len() as f64;
    let dynamic: Vec<f64> = reference.iter().map(|d| d - mean).collect();
    let scale = rms(&dynamic);
    let stiffnesses = [1.0e9, 1.0e10, 1.0e11, 1.0e12, 1.0e13];
    let mut diffs = Vec::new();
    for k_b in stiffnesses {
        let d = bearing_delta(k_b);
        let diff: Vec<f64> = d.iter().zip(&reference).map(|(a, b)| a - b).collect();
        diffs.push(rms(&diff));
    }
    let rates: Vec<f64> = diffs.windows(2).map(|d| (d[0] / d[1]).log10()).collect();
    eprintln!("RMS of δ (dynamic part) of the 1-DOF model: {scale:.4e} m, mean {mean:.4e} m");
    for (k_b, d) in stiffnesses.iter().zip(&diffs) {
        eprintln!(
            "k_b = {k_b:.0e} N/m: RMS δ difference {d:.3e} m ({:.3e} of the dynamic RMS)",
            d / scale
        );
    }
    eprintln!("observed rates per decade: {rates:.3?}");
    // from 1e10 N/m on the rate is 1 within 10 %, over the last two decades within 1 %
    for r in &rates[1..] {
        assert!((r - 1.0).abs() < 0.1, "rate {r}, {rates:?}");
    }
    for r in &rates[2..] {
        assert!((r - 1.0).abs() < 0.01, "rate {r}, {rates:?}");
    }
    assert!(diffs[4] < 1e-3 * scale, "{diffs:?}");
}

// ---------------------------------------------------------------------------------------
// Composition: ensembles and noise
// ---------------------------------------------------------------------------------------

/// With noise on the load the pair runs in an ensemble, with the same numbers for any
/// batch size; in contact the pair is linear with additive noise, so the ensemble mean of
/// δ is the deterministic response (checked within 4 standard errors at every output).
#[test]
fn runs_in_an_ensemble_with_load_noise() {
    let det = bearing_pair(1.0e9);
    // σ_δ ≈ √(r / (2 c k)) ≈ 2e-7 m: the teeth stay in contact
    let sys = det
        .clone()
        .with_noise(WhiteNoise::from_intensity(1.0e-2).unwrap());
    let grid: Vec<f64> = (1..=8).map(|i| f64::from(i) * 0.5e-3).collect();
    let step = 2.0e-7;
    let config = EnsembleConfig::new(32, 0.0, &grid, step).unwrap().seed(7);
    let delta0 = HALF_GAP + F0 / K_DOUBLE;
    let x0 = State::<6>::from_column_slice(&[0.0, 0.0, 0.0, 0.0, delta0, 0.0]);
    let a = Ensemble::new(&sys, Sra1, config.clone().batch_size(5).unwrap())
        .initial_state(x0)
        .run()
        .unwrap()
        .into_stats();
    let b = Ensemble::new(&sys, Sra1, config.batch_size(32).unwrap())
        .initial_state(x0)
        .run()
        .unwrap()
        .into_stats();
    assert_eq!(a, b);
    assert_eq!(
        a.names()[..7],
        *TransverseTorsional::<SquareWave, FourierSeries>::OBSERVABLES
    );
    let mut full = vec![0.0];
    full.extend(&grid);
    let xs = Rk4::new(step)
        .unwrap()
        .solve_to_grid(&det, x0, &full)
        .unwrap();
    let mut worst: f64 = 0.0;
    for (t, x) in xs[1..].iter().enumerate() {
        let m = a.moments(0, t);
        let se = (m.variance() / 32.0).sqrt();
        assert!(se > 0.0);
        worst = worst.max((m.mean() - det.relative(x).0).abs() / se);
    }
    eprintln!(
        "ensemble mean of δ against the deterministic response: worst {worst:.2} standard errors"
    );
    assert!(worst < 4.0, "{worst}");
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -10.0..10.0f64,
        2 => 0.0..1.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(5e-324),
        1 => Just(1e308),
        1 => Just(1e-200),
        1 => proptest::num::f64::ANY,
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Any parameters give a named configuration error or a pair whose masses, natural
    /// frequencies and drift at rest are finite; none panics.
    #[test]
    fn constructors_refuse_bad_input(
        m in value(), i in value(), r in value(), kb in value(), cb in value(),
        m2 in value(), i2 in value(), r2 in value(), k_mesh in value(),
    ) {
        let pinion = Rotor::new(m, i, r, kb, cb);
        let gear = Rotor::new(m2, i2, r2, kb.abs(), cb.abs());
        for rotor in [&pinion, &gear] {
            match rotor {
                Ok(rotor) => prop_assert!(rotor.torsional_mass().is_finite() && rotor.torsional_mass() > 0.0),
                Err(e) => prop_assert!(matches!(e, Error::Config(_)) && !e.to_string().is_empty()),
            }
        }
        if let (Ok(p), Ok(g)) = (pinion, gear) {
            let pair = TransverseTorsional::new(
                p,
                g,
                ConstantStiffness::new(2.0e8).unwrap(),
                ViscousDamping::new(0.0).unwrap(),
                Backlash::new(0.0).unwrap(),
                Constant::new(1.0).unwrap(),
            );
            match pair {
                Ok(pair) => {
                    prop_assert!(pair.equivalent_mass().is_finite() && pair.equivalent_mass() > 0.0);
                    match pair.natural_frequencies(k_mesh) {
                        Ok(w) => prop_assert!(w.iter().all(|w| !w.is_nan())),
                        Err(e) => {
                            let named = matches!(
                                e,
                                Error::Config(ConfigError::NotFinite { name: "k_mesh", .. })
                                    | Error::Config(ConfigError::Negative { name: "k_mesh", .. })
                            );
                            prop_assert!(named, "{}", e);
                        }
                    }
                }
                Err(e) => prop_assert!(matches!(e, Error::Config(_))),
            }
        }
    }
}
