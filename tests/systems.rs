//! The ready compositions against hand-written equations, energy dissipation, and
//! constructor validation.

mod common;

use approx::assert_relative_eq;
use geardyn::excitation::{Constant, FourierSeries, Harmonic};
use geardyn::integrate::{
    DormandPrince, DormandPrinceOptions, Rk4, StepOutcome, Stepper as _, Threshold, Tolerances,
};
use geardyn::mesh::{Backlash, MeshStiffness, SquareWave, ViscousDamping};
use geardyn::presets;
use geardyn::system::{
    KinematicPinion, LeverArm, NoiseKind, State, StochasticSystem, System, WenYang,
};
use geardyn::ConfigError;
use geardyn::Error;
use geardyn_thesis::values;
use nalgebra::SMatrix;
use proptest::prelude::*;

fn options(rtol: f64) -> DormandPrinceOptions {
    DormandPrinceOptions {
        tolerances: Tolerances::new(rtol, 1e-14).unwrap(),
        initial_step: None,
        max_step: f64::INFINITY,
        max_steps: 10_000_000,
    }
}

/// An unforced, damped backlash oscillator with constant stiffness.
fn free_backlash(c: f64, k: f64, b: f64) -> WenYang<SquareWave, Constant> {
    WenYang::new(
        SquareWave::new(k, k, 1.0, 0.5).unwrap(),
        ViscousDamping::new(c).unwrap(),
        Backlash::new(b).unwrap(),
        Constant::new(0.0).unwrap(),
    )
}

proptest! {
    #![proptest_config(common::prop_config(48))]

    /// `E = v²/2 + k G(x)` never grows along the unforced damped backlash oscillator
    /// (dE/dt = −c v² ≤ 0), and what it loses is the energy dissipated, `c ∫ v² dt`
    /// (Simpson's rule on the dense output of every step). Dormand–Prince at rtol 1e-10
    /// with steps cut at the contact boundaries; the allowance is 1e-9 relative per step
    /// for the monotonicity, 1e-7 of the initial energy for the balance.
    #[test]
    fn unforced_damped_backlash_oscillator_never_gains_energy(
        c in 0.0f64..5.0,
        k in 1.0f64..400.0,
        b in prop_oneof![Just(0.0), 0.0f64..0.5],
        x0 in -2.0f64..2.0,
        v0 in -5.0f64..5.0,
    ) {
        let sys = free_backlash(c, k, b);
        let energy = |x: &State<2>| 0.5 * x[1] * x[1] + k * sys.mesh().backlash().potential(x[0]);
        let [upper, lower] = Threshold::backlash(0, b);
        let mut stepper = DormandPrince::new(&sys, 0.0, State::<2>::new(x0, v0), 5.0, options(1e-10))
            .unwrap()
            .with_event(upper)
            .with_event(lower);
        let mut previous = energy(stepper.state());
        let e0 = previous.max(1e-300);
        let mut dissipated = 0.0;
        loop {
            let outcome = stepper.step().unwrap();
            let e = energy(stepper.state());
            prop_assert!(e <= previous + 1e-9 * e0, "energy grew from {previous} to {e} at t = {}", stepper.t());
            previous = e;
            if outcome == StepOutcome::Finished {
                break;
            }
            let (a, z) = stepper.last_step();
            if z > a {
                let v = |t: f64| stepper.dense(t).unwrap()[1];
                let (va, vm, vz) = (v(a), v(0.5 * (a + z)), v(z));
                dissipated += c * (z - a) / 6.0 * (va * va + 4.0 * vm * vm + vz * vz);
            }
        }
        // what was lost is what the damping dissipated
        prop_assert!(
            (e0 - previous - dissipated).abs() <= 1e-7 * e0 + 1e-300,
            "lost {} but dissipated {dissipated}", e0 - previous
        );
        // with damping and some initial speed, energy is strictly lost
        if c > 0.5 && v0.abs() > 0.1 {
            prop_assert!(previous < e0 && dissipated > 0.0, "{previous} vs {e0}");
        }
    }

    /// Constructors of the system layer reject bad input with a named error.
    #[test]
    fn kinematic_pinion_rejects_bad_input(angle in proptest::num::f64::ANY, speed in proptest::num::f64::ANY) {
        let r = KinematicPinion::new(angle, speed);
        if !angle.is_finite() {
            prop_assert!(matches!(r, Err(Error::Config(ConfigError::NotFinite { name: "initial_angle", .. }))), "{:?}", r);
        } else if !speed.is_finite() {
            prop_assert!(matches!(r, Err(Error::Config(ConfigError::NotFinite { name: "speed", .. }))), "{:?}", r);
        } else if speed <= 0.0 {
            prop_assert!(matches!(r, Err(Error::Config(ConfigError::NotPositive { name: "speed", .. }))), "{:?}", r);
        } else {
            prop_assert!(r.is_ok());
        }
    }

    #[test]
    fn lever_arm_rejects_bad_mu(mu in proptest::num::f64::ANY) {
        let pair = values::chapter3_geometry().unwrap();
        let r = LeverArm::derived(&pair, mu);
        if !mu.is_finite() {
            prop_assert!(matches!(r, Err(Error::Config(ConfigError::NotFinite { name: "mu", .. }))), "{:?}", r);
        } else if mu < 0.0 {
            prop_assert!(matches!(r, Err(Error::Config(ConfigError::Negative { name: "mu", .. }))), "{:?}", r);
        } else {
            prop_assert!(r.is_ok());
        }
    }
}

#[test]
fn ref1_preset_matches_the_reference_table() {
    let sys = presets::ref1().unwrap();
    // inside the gap at t = 0: only the load, f0 + f1
    let mut dx = State::<2>::zeros();
    sys.drift_into(0.0, &State::<2>::new(1e-5, 0.5), &mut dx);
    assert_eq!(dx[0], 0.5);
    assert_relative_eq!(dx[1], 3.2e4 - 2.0e3 * 0.5, max_relative = 1e-15);
    // in contact during the single-tooth part of the mesh period
    let t = 0.7 * 4.0e-4;
    sys.drift_into(t, &State::<2>::new(1.5e-4, 0.0), &mut dx);
    let expected = 3.0e4 + 2.0e3 * (100.0 * t).cos() - 4.5e8 * (1.5e-4 - 5.0e-5);
    assert_relative_eq!(dx[1], expected, max_relative = 1e-12);
    assert_eq!(sys.noise_kind(), NoiseKind::Additive);
    let mut b = SMatrix::<f64, 2, 1>::zeros();
    sys.diffusion(0.0, &sys.coeffs(0.0), &State::<2>::zeros(), &mut b);
    assert_eq!(b[1], 1.0e3f64.sqrt());
    // switches: 0.6 Tm and Tm
    let switches: Vec<f64> = sys.discontinuities(0.0, 1.0e-3).collect();
    let expected = [2.4e-4, 4.0e-4, 6.4e-4, 8.0e-4];
    assert_eq!(switches.len(), expected.len(), "{switches:?}");
    for (s, e) in switches.iter().zip(expected) {
        assert_relative_eq!(*s, e, max_relative = 1e-12);
    }
}

#[test]
fn friction_pair_drift_is_equation_2_15() {
    let mu = 0.04;
    let sys = values::chapter2(mu).unwrap();
    let pair = values::chapter2_geometry().unwrap();
    let q = pair.friction_factors();
    let phi_n = pair.mesh_angle();
    let b = pair.inputs().backlash;
    for &(t, delta, delta_dot) in &[
        (1.0e-3, 6.0e-5, 0.01),
        (2.2e-3, -7.0e-5, -0.2),
        (0.31, 1.0e-4, 0.3),
    ] {
        let theta = values::PINION_SPEED * t;
        let v = values::Chapter2Values::IDENTIFIED;
        let roll = match v.roll_angle {
            geardyn::mesh::RollAngle::Wrapped => theta.rem_euclid(phi_n),
            geardyn::mesh::RollAngle::Literal => theta,
        };
        let big_q = q.q3 + mu * (q.q1 + roll * q.q2);
        let k = if theta.rem_euclid(phi_n) < 0.6 * phi_n {
            v.k_double
        } else {
            v.k_single
        };
        let g = if delta > b {
            delta - b
        } else if delta < -b {
            delta + b
        } else {
            0.0
        };
        let load = 2.0e4 + 5.0e3 * (100.0 * t).cos();
        let expected = load
            - big_q
                * values::Chapter2Values::IDENTIFIED
                    .contact_damping()
                    .unwrap()
                * g.abs()
                * delta_dot
            - big_q * k * g;
        let mut dx = State::<2>::zeros();
        sys.drift_into(t, &State::<2>::new(delta, delta_dot), &mut dx);
        assert_relative_eq!(dx[1], expected, max_relative = 1e-12);
        let mut obs = [0.0; 3];
        sys.observe(t, &State::<2>::new(delta, delta_dot), &mut obs);
        assert_relative_eq!(
            obs[2],
            k * g
                + values::Chapter2Values::IDENTIFIED
                    .contact_damping()
                    .unwrap()
                    * g.abs()
                    * delta_dot,
            max_relative = 1e-12
        );
    }
    // the friction factor jumps at each mesh-cycle end, where the stiffness also switches
    let period = phi_n / values::PINION_SPEED;
    let jumps: Vec<f64> = sys.discontinuities(0.0, 2.0 * period - 1e-9).collect();
    let expected = [0.6 * period, period, 1.6 * period];
    assert_eq!(jumps.len(), 3, "{jumps:?}");
    for (j, e) in jumps.iter().zip(expected) {
        assert_relative_eq!(*j, e, max_relative = 1e-12);
    }
}

/// The relative coordinate of the two-degree-of-freedom form obeys Eq. 2.3: with μ = 0 it
/// is exactly the reduced model of Eq. 2.15; with μ > 0 the two differ only by the
/// small-angle form of `q1` (Eq. 2.12 uses `α0` where the derivation gives `sin α0`).
#[test]
fn two_dof_form_reduces_to_equation_2_15() {
    let pair = values::chapter2_geometry().unwrap();
    let (rb1, rb2) = (pair.base_radius_pinion(), pair.base_radius_gear());
    let (j1, j2) = (pair.inertia_pinion(), pair.inertia_gear());
    for &mu in &[0.0, 0.04] {
        let reduced = values::chapter2(mu).unwrap();
        let full = values::chapter2_two_dof(mu).unwrap();
        for &(t, delta, delta_dot) in &[(1.0e-3, 6.0e-5, 0.01), (2.2e-3, -7.0e-5, -0.2)] {
            // a 2-DOF state with the kinematic pinion angle and the given relative motion
            let theta1 = values::PINION_SPEED * t;
            let theta2 = (rb1 * theta1 - delta) / rb2;
            let omega2 = (rb1 * values::PINION_SPEED - delta_dot) / rb2;
            let x4 = State::<4>::new(theta1, values::PINION_SPEED, theta2, omega2);
            let mut d4 = State::<4>::zeros();
            full.drift_into(t, &x4, &mut d4);
            let delta_ddot_full = rb1 * d4[1] - rb2 * d4[3];
            let mut d2 = State::<2>::zeros();
            reduced.drift_into(t, &State::<2>::new(delta, delta_dot), &mut d2);
            let mut obs = [0.0; 3];
            full.observe(t, &x4, &mut obs);
            assert_relative_eq!(obs[0], delta, max_relative = 1e-9);
            let normal = obs[2];
            let q1_derived = (pair.inputs().pressure_angle + pair.half_tooth_angle())
                * pair.friction_factors().q2
                + pair.line_of_action() * rb2 / j2;
            let q1_printed = pair.friction_factors().q1;
            let expected = d2[1] - mu * normal * (q1_derived - q1_printed);
            assert_relative_eq!(
                delta_ddot_full,
                expected,
                max_relative = 1e-9,
                epsilon = 1e-6
            );
            let _ = j1;
        }
    }
}

#[test]
fn speed_driven_pair_drift_is_equation_3_11() {
    let sys = values::chapter3(1.0).unwrap();
    let x0 = sys.rest_state();
    let mut obs = [0.0; 4];
    sys.observe(0.0, &x0, &mut obs);
    assert_eq!(obs[0], 0.0);
    assert!(obs[1].abs() < 1e-12);
    let i = *sys.geometry().inputs();
    let l = sys.lever().value();
    for &(t, dth, dom) in &[(0.013, 1.4e-3, 0.2), (0.05, -3.0e-3, -0.1)] {
        let m = sys.speed().motion(t);
        let x = State::<2>::new(
            i.base_radius_pinion * m.angle / i.base_radius_gear + dth,
            m.speed * i.base_radius_pinion / i.base_radius_gear + dom,
        );
        let delta = i.base_radius_pinion * m.angle - i.base_radius_gear * x[0];
        let delta_dot = i.base_radius_pinion * m.speed - i.base_radius_gear * x[1];
        let k = sys.coeffs(t).stiffness;
        let b = i.backlash;
        let g = if delta > b {
            delta - b
        } else if delta < -b {
            delta + b
        } else {
            0.0
        };
        let load = 500.0 + 50.0 * (100.0 * t).cos();
        let expected = (i.inertia_pinion * m.acceleration
            + load
            + (k * g
                + values::Chapter3Values::IDENTIFIED
                    .damping_coefficient()
                    .unwrap()
                    * delta_dot)
                * l)
            / i.inertia_gear;
        let mut dx = State::<2>::zeros();
        sys.drift_into(t, &x, &mut dx);
        assert_relative_eq!(dx[1], expected, max_relative = 1e-12);
    }
    // the stiffness switches at the reported times: constant between them, jumps across
    let stiffness = values::chapter3_stiffness().unwrap();
    let switches: Vec<f64> = sys.discontinuities(0.0, 0.01).collect();
    // two switches per mesh period 2π / (Z_p θ̇p), θ̇p ≈ 800 rad/s: ≈ 2 Z_p 800 × 0.01 / 2π
    let z_p = f64::from(sys.geometry().inputs().teeth_pinion);
    let expected = 2.0 * z_p * 800.0 * 0.01 / core::f64::consts::TAU;
    assert!(
        (switches.len() as f64 - expected).abs() < 0.2 * expected,
        "{} switches, about {expected} expected",
        switches.len()
    );
    for s in switches {
        let before = stiffness.stiffness(sys.speed().angle(s * (1.0 - 1e-9)));
        let after = stiffness.stiffness(sys.speed().angle(s * (1.0 + 1e-9)));
        assert_ne!(before, after, "no switch at {s}");
    }
}

#[test]
fn general_pair_with_friction_coefficients_is_equation_4_45() {
    let sys = values::chapter4().unwrap();
    let pair = values::chapter2_geometry().unwrap();
    let q = pair.friction_factors();
    let t = 3.3e-3;
    let v2 = values::Chapter2Values::IDENTIFIED;
    let theta = values::PINION_SPEED * t;
    let roll = match values::Chapter4Values::IDENTIFIED.roll_angle {
        geardyn::mesh::RollAngle::Wrapped => theta.rem_euclid(pair.mesh_angle()),
        geardyn::mesh::RollAngle::Literal => theta,
    };
    let l = q.q3 + values::CH4_MU * (q.q2 * roll + q.q1);
    let k = if theta.rem_euclid(pair.mesh_angle()) < 0.6 * pair.mesh_angle() {
        v2.k_double
    } else {
        v2.k_single
    };
    let c = values::Chapter4Values::IDENTIFIED
        .damping_coefficient()
        .unwrap();
    let (x, v) = (9.0e-5, -0.3);
    let expected = 2.0e4 + 2.0e3 * (100.0 * t).cos() - c * l * v - k * l * (x - 5.0e-5);
    let mut dx = State::<2>::zeros();
    sys.drift_into(t, &State::<2>::new(x, v), &mut dx);
    assert_relative_eq!(dx[1], expected, max_relative = 1e-12);
    // θ1 stochastic (§4.4.1): L reads θ1 = ω1 t + x / R_b1
    let with_x = values::chapter4_with(&values::Chapter4Values {
        pinion_angle: values::PinionAngleForm::WithDisplacement,
        ..values::Chapter4Values::IDENTIFIED
    })
    .unwrap();
    let theta_x = theta + x / pair.base_radius_pinion();
    let roll_x = match values::Chapter4Values::IDENTIFIED.roll_angle {
        geardyn::mesh::RollAngle::Wrapped => theta_x.rem_euclid(pair.mesh_angle()),
        geardyn::mesh::RollAngle::Literal => theta_x,
    };
    let lx = q.q3 + values::CH4_MU * (q.q2 * roll_x + q.q1);
    assert!((lx - l).abs() > 1e-6 * l, "the displacement moves L");
    let expected = 2.0e4 + 2.0e3 * (100.0 * t).cos() - c * lx * v - k * lx * (x - 5.0e-5);
    with_x.drift_into(t, &State::<2>::new(x, v), &mut dx);
    assert_relative_eq!(dx[1], expected, max_relative = 1e-12);
}

/// Without backlash, with constant stiffness and a constant load, the Wen–Yang pair
/// settles at `x = f0 / k`; RK4 reaches it to rounding.
#[test]
fn linear_pair_settles_at_the_static_deflection() {
    let sys = WenYang::new(
        SquareWave::new(4.0e4, 4.0e4, 1.0, 0.5).unwrap(),
        ViscousDamping::new(50.0).unwrap(),
        Backlash::new(0.0).unwrap(),
        FourierSeries::cosine(10.0, &[Harmonic::new(0.0, 1.0, 0.0).unwrap()]).unwrap(),
    );
    let grid = [0.0, 2.0];
    let x = Rk4::new(1e-4)
        .unwrap()
        .solve_to_grid(&sys, State::<2>::zeros(), &grid)
        .unwrap();
    assert_relative_eq!(x[1][0], 10.0 / 4.0e4, max_relative = 1e-12);
}

#[test]
fn stochastic_presets_are_wired_as_documented() {
    use geardyn::system::StochasticSystem;
    let sys = values::chapter2_diffusion(0.04).unwrap();
    let mut rng = geardyn::ensemble::path_rng(1, 0);
    let x0 = sys.initial_state(0.0, 0.0, &mut rng);
    assert!((x0[2] - 2.0e4).abs() < 6.0 * 5.0e3);
    let mut dx = State::<3>::zeros();
    sys.drift_into(0.0, &x0, &mut dx);
    assert_eq!(dx[1], x0[2]); // in the gap the load state alone drives δ̈
    assert_eq!(dx[2], 0.0); // λ = 0
    let mut b = SMatrix::<f64, 3, 1>::zeros();
    sys.diffusion(0.0, &sys.coeffs(0.0), &x0, &mut b);
    assert_eq!(b[2], 5.0e3);

    let speed = values::chapter3_stochastic_speed().unwrap();
    let x = speed.inner().rest_state();
    let mut obs = [0.0; 4];
    speed.observe(0.0, &x, &mut obs);
    assert!(obs[0].abs() < 1e-15 && obs[1].abs() < 1e-12, "{obs:?}");
    let mut b = SMatrix::<f64, 3, 2>::zeros();
    speed.diffusion(0.0, &speed.coeffs(0.0), &x, &mut b);
    assert_eq!(b[(0, 0)], values::CH3_SPEED_INTENSITY.sqrt()); // √(r1 h)
    assert_eq!(b[(2, 1)], values::CH3_LOAD_INTENSITY.sqrt()); // √(r2 h)
    let h = values::Chapter3Values::IDENTIFIED.noise_hold_time;
    assert!((b[(0, 0)] - (25.0 * h).sqrt()).abs() < 1e-15);
    assert!((b[(2, 1)] - (2500.0 * h).sqrt()).abs() < 1e-15);
    assert_eq!(speed.noise_kind(), NoiseKind::Additive);
}

/// Contact damping must dissipate on both flanks. Unforced friction pair (μ = 0, constant
/// stiffness, zero load) started on the back flank: `E = δ̇²/2 + q3 K G(δ)` never grows with
/// the default dissipative form (`dE/dt = −q3 α |g| δ̇² ≤ 0`), while Eq. 2.15's literal
/// `α g(δ) δ̇` feeds energy in (`dE/dt = −q3 α g δ̇² > 0` for `g < 0`).
#[test]
fn contact_damping_dissipates_on_both_flanks() {
    use geardyn::excitation::Constant;
    use geardyn::mesh::{ContactDamping, ContactForm};
    use geardyn::system::FrictionPair;
    let pair = values::chapter2_geometry().unwrap();
    let q3 = pair.friction_factors().q3;
    let k = 1.6e8;
    let b = pair.inputs().backlash;
    let build = |form| {
        FrictionPair::new(
            SquareWave::new(k, k, pair.mesh_angle(), 0.5).unwrap(),
            ContactDamping::new(
                values::Chapter2Values::IDENTIFIED
                    .contact_damping()
                    .unwrap(),
            )
            .unwrap()
            .with_form(form),
            geardyn::mesh::Friction::new(0.0, pair.friction_factors(), pair.mesh_angle()).unwrap(),
            Backlash::new(b).unwrap(),
            values::pinion().unwrap(),
            Constant::new(0.0).unwrap(),
        )
    };
    let energy =
        |x: &State<2>| 0.5 * x[1] * x[1] + q3 * k * Backlash::new(b).unwrap().potential(x[0]);
    let x0 = State::<2>::new(-b - 2.0e-5, 0.0);
    let run = |form| {
        let sys = build(form);
        let [upper, lower] = Threshold::backlash(0, b);
        let mut stepper = DormandPrince::new(&sys, 0.0, x0, 0.01, options(1e-11))
            .unwrap()
            .with_event(upper)
            .with_event(lower);
        let mut energies = vec![energy(&x0)];
        let mut first_release = None;
        loop {
            let outcome = stepper.step().unwrap();
            energies.push(energy(stepper.state()));
            if first_release.is_none() && matches!(outcome, StepOutcome::Event { .. }) {
                first_release = Some(energy(stepper.state()));
            }
            if outcome == StepOutcome::Finished {
                break;
            }
        }
        (energies, first_release.unwrap())
    };
    let (dissipative, released_dissipative) = run(ContactForm::Dissipative);
    let (_, released_literal) = run(ContactForm::Literal);
    let e0 = energy(&x0);
    for w in dissipative.windows(2) {
        assert!(w[1] <= w[0] + 1e-8 * e0, "{} > {}", w[1], w[0]);
    }
    assert!(*dissipative.last().unwrap() < e0);
    // leaving the back flank for the first time
    assert!(released_dissipative < e0);
    assert!(
        released_literal > e0,
        "the literal form gains energy on the back flank"
    );
}

/// `LoadNoise` puts the former noise columns where the models had them, bit for bit:
/// `√r` on the velocity of the per-unit-mass models, `√r / I_g` for Chapter 3,
/// `√r / J2` on `θ̇2` of the two-degree-of-freedom pair, `√r2` in channel `W2` of the
/// stochastic-speed pair; every `System` method is the inner model's.
#[test]
fn load_noise_is_the_former_noise_column_and_forwards_the_model() {
    use geardyn::excitation::WhiteNoise;
    use geardyn::system::{LoadInput, StochasticSpeedPair};
    let noise = WhiteNoise::from_intensity(2.5e3).unwrap();
    let d = noise.diffusion();

    let ref1 = presets::ref1().unwrap();
    assert_eq!(ref1.noise_kind(), NoiseKind::Additive);
    let mut b = SMatrix::<f64, 2, 1>::zeros();
    let x = State::<2>::new(3.0e-5, -0.2);
    ref1.diffusion(0.0, &ref1.coeffs(0.0), &x, &mut b);
    assert_eq!((b[0], b[1]), (0.0, presets::REF1_INTENSITY.sqrt()));
    let inner = ref1.inner();
    for t in [0.0, 1.3e-4, 7.7e-3] {
        let (mut a, mut e) = (State::<2>::zeros(), State::<2>::zeros());
        ref1.drift_into(t, &x, &mut a);
        inner.drift_into(t, &x, &mut e);
        assert_eq!(a, e);
        assert_eq!(ref1.next_discontinuity(t), inner.next_discontinuity(t));
        let (mut o, mut p) = ([0.0; 3], [0.0; 3]);
        ref1.observe(t, &x, &mut o);
        inner.observe(t, &x, &mut p);
        assert_eq!(o, p);
    }
    assert_eq!(inner.noise_kind(), NoiseKind::None);

    let ch3 = values::chapter3(1.0).unwrap().with_noise(noise);
    let ig = ch3.inner().geometry().inputs().inertia_gear;
    ch3.diffusion(0.0, &ch3.coeffs(0.0), &x, &mut b);
    assert_eq!((b[0], b[1]), (0.0, d / ig));

    let two = values::chapter2_two_dof(0.04).unwrap().with_noise(noise);
    let mut b4 = SMatrix::<f64, 4, 1>::zeros();
    two.diffusion(0.0, &two.coeffs(0.0), &State::<4>::zeros(), &mut b4);
    assert_eq!(
        b4.as_slice(),
        &[0.0, 0.0, 0.0, d / two.inner().geometry().inertia_gear()]
    );

    let speed = WhiteNoise::from_intensity(4.0).unwrap();
    let bare = StochasticSpeedPair::new(values::chapter3(1.0).unwrap(), speed);
    let noisy = bare.clone().with_noise(noise);
    let x3 = bare.rest_state();
    let (mut b0, mut b1) = (SMatrix::<f64, 3, 2>::zeros(), SMatrix::<f64, 3, 2>::zeros());
    bare.diffusion(0.0, &bare.coeffs(0.0), &x3, &mut b0);
    noisy.diffusion(0.0, &noisy.coeffs(0.0), &x3, &mut b1);
    assert_eq!(b0.column(0), b1.column(0));
    assert_eq!(b0.column(1).as_slice(), &[0.0, 0.0, 0.0]);
    assert_eq!(b1.column(1).as_slice(), &[0.0, 0.0, d]);

    // two load noises in one channel: independent, so their intensities add
    let twice =
        geardyn::system::LoadNoise::new(values::chapter2(0.04).unwrap().with_noise(noise), noise);
    twice.diffusion(0.0, &twice.coeffs(0.0), &x, &mut b);
    assert_relative_eq!(b[1] * b[1], 2.0 * noise.intensity(), max_relative = 1e-15);
    // `with_noise` on a noisy model replaces its noise
    let quiet = presets::ref1().unwrap().with_noise(WhiteNoise::none());
    assert_eq!(quiet.noise_kind(), NoiseKind::None);
    assert_eq!(quiet.noise(), WhiteNoise::none());
}

/// A user model from closures: the drift, its discontinuities combined with `earliest`,
/// the state as the default observables, and white noise on the last equation.
#[test]
fn from_fn_builds_a_system_in_a_few_lines() {
    use geardyn::excitation::WhiteNoise;
    use geardyn::system::{earliest, from_fn, LoadInput};
    let k = SquareWave::new(2.0, 1.0, 0.5, 0.6).unwrap();
    let sys = from_fn(move |t, x: &State<2>, out: &mut State<2>| {
        out[0] = x[1];
        out[1] = -k.stiffness(t) * x[0];
    })
    .with_discontinuities(move |t| earliest(k.next_switch(t), (t < 0.7).then_some(0.7)))
    .with_label("switched oscillator");
    let mut dx = State::<2>::zeros();
    sys.drift_into(0.1, &State::<2>::new(1.0, 0.5), &mut dx);
    assert_eq!(dx, State::<2>::new(0.5, -2.0));
    sys.drift_into(0.4, &State::<2>::new(1.0, 0.5), &mut dx);
    assert_eq!(dx, State::<2>::new(0.5, -1.0));
    let times: Vec<f64> = sys.discontinuities(0.0, 1.2).collect();
    assert_eq!(times.len(), 5);
    assert!(times.contains(&0.7));
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    let mut o = [0.0; 2];
    sys.observe(0.0, &State::<2>::new(1.0, 0.5), &mut o);
    assert_eq!(o, [1.0, 0.5]);
    assert_eq!(format!("{sys:?}"), "switched oscillator");
    assert_eq!(sys.noise_kind(), NoiseKind::None);
    let noisy = sys.with_noise(WhiteNoise::from_intensity(9.0).unwrap());
    let mut b = SMatrix::<f64, 2, 1>::zeros();
    noisy.diffusion(0.0, &(), &State::<2>::zeros(), &mut b);
    assert_eq!((b[0], b[1]), (0.0, 3.0));
}
