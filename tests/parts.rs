//! Integration and property tests of the model parts (excitation and mesh modules).
//!
//! Every numerical tolerance below is stated next to its assertion, with the reason for
//! its size (truncation or rounding bound).

mod common;

use core::f64::consts::{FRAC_PI_2, PI, TAU};
use geardyn::ConfigError;

use approx::assert_relative_eq;
use geardyn::excitation::{
    Constant, DrivingSpeed, FourierForm, FourierSeries, Harmonic, Signal, WhiteNoise,
};
use geardyn::mesh::{
    Backlash, ContactDamping, DiscPair, FourierStiffness, Friction, FrictionFactors, Interpolation,
    LumpedPair, MeshStiffness, RollAngle, SquareWave, TabulatedStiffness, ViscousDamping,
};
use geardyn::Error;
use geardyn_thesis::values;
use proptest::prelude::*;

const EPS: f64 = f64::EPSILON;

// ---------------------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------------------

/// (variant, parameter name) of an error.
fn kind(e: &Error) -> (&'static str, &'static str) {
    match e {
        Error::Config(ConfigError::NotFinite { name, .. }) => ("NotFinite", name),
        Error::Config(ConfigError::NotPositive { name, .. }) => ("NotPositive", name),
        Error::Config(ConfigError::Negative { name, .. }) => ("Negative", name),
        Error::Config(ConfigError::OutOfRange { name, .. }) => ("OutOfRange", name),
        Error::Config(ConfigError::TooFew { name, .. }) => ("TooFew", name),
        Error::Config(ConfigError::LengthMismatch { name, .. }) => ("LengthMismatch", name),
        Error::Config(ConfigError::NotIncreasing { name, .. }) => ("NotIncreasing", name),
        _ => ("other", ""),
    }
}

/// The expected outcome of a check on one value: `None` = accepted.
type Expect = Option<&'static str>;

fn exp_finite(x: f64) -> Expect {
    (!x.is_finite()).then_some("NotFinite")
}
fn exp_positive(x: f64) -> Expect {
    exp_finite(x).or((x <= 0.0).then_some("NotPositive"))
}
fn exp_non_negative(x: f64) -> Expect {
    exp_finite(x).or((x < 0.0).then_some("Negative"))
}
fn exp_range(x: f64, ok: bool) -> Expect {
    exp_finite(x).or((!ok).then_some("OutOfRange"))
}

/// Assert that `r` matches the expectation for parameter `name`.
fn check<T: core::fmt::Debug>(r: Result<T, Error>, expect: Expect, name: &str) {
    match (r, expect) {
        (Ok(_), None) => {}
        (Err(e), Some(variant)) => {
            assert_eq!(kind(&e), (variant, name), "wrong error {e:?}");
        }
        (r, expect) => panic!("parameter `{name}`: expected {expect:?}, got {r:?}"),
    }
}

/// NaN, ±∞, negative, zero, tiny, huge and arbitrary f64.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1.0),
        Just(0.5),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(1.0e-300),
        Just(1.0e300),
        proptest::num::f64::ANY,
        -10.0..10.0_f64,
    ]
}

fn eq_3_24_profile() -> FourierSeries {
    FourierSeries::cosine(
        800.0,
        &[
            Harmonic::new(80.0, 100.0, FRAC_PI_2).unwrap(),
            Harmonic::new(20.0, 80.0, FRAC_PI_2).unwrap(),
        ],
    )
    .unwrap()
}

fn harmonics_strategy(max: usize) -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    proptest::collection::vec((-10.0..10.0_f64, 0.1..100.0_f64, -PI..PI), 0..=max)
}

fn build_harmonics(raw: &[(f64, f64, f64)]) -> Vec<Harmonic> {
    raw.iter()
        .map(|&(a, w, p)| Harmonic::new(a, w, p).unwrap())
        .collect()
}

/// Bounds of `Σ|a| ω^k`.
fn moment(hs: &[Harmonic], k: i32) -> f64 {
    hs.iter()
        .map(|h| h.amplitude().abs() * h.omega().powi(k))
        .sum()
}

/// Midpoint-rule mean of `k` over `[s0, s0 + p)` with `n` points.
fn quad_mean(k: &dyn MeshStiffness, s0: f64, n: usize) -> f64 {
    let p = k.period();
    let h = p / n as f64;
    (0..n)
        .map(|i| k.stiffness(s0 + (i as f64 + 0.5) * h))
        .sum::<f64>()
        / n as f64
}

// ---------------------------------------------------------------------------------------
// backlash
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn backlash_g_is_odd_continuous_and_dead_in_the_gap(
        b in prop_oneof![Just(0.0), 0.0..1.0e-2_f64],
        x in -1.0..1.0_f64,
        e in -1.0e-3..1.0e-3_f64,
    ) {
        let bl = Backlash::new(b).unwrap();
        // odd: exact (clamp is symmetric, negation is exact)
        prop_assert_eq!(bl.g(-x), -bl.g(x));
        // 1-Lipschitz, up to the rounding of the subtraction (a few ulp of the operands)
        let tol = 4.0 * EPS * (x.abs() + e.abs() + b);
        prop_assert!((bl.g(x + e) - bl.g(x)).abs() <= e.abs() + tol);
        if x.abs() <= b {
            prop_assert_eq!(bl.g(x), 0.0);
            prop_assert_eq!(bl.slope(x), 0.0);
            prop_assert!(!bl.in_contact(x));
        } else {
            prop_assert_eq!(bl.g(x), x - b * x.signum());
            prop_assert_eq!(bl.slope(x), 1.0);
            prop_assert!(bl.in_contact(x));
        }
    }

    #[test]
    fn backlash_potential_derivative_is_g(
        b in prop_oneof![Just(0.0), 0.0..1.0e-1_f64],
        x in -1.0..1.0_f64,
    ) {
        let bl = Backlash::new(b).unwrap();
        prop_assert!(bl.potential(x) >= 0.0);
        let s = bl.slope(x);
        prop_assert!(s == 0.0 || s == 1.0);
        // central difference of a C¹ piecewise quadratic with G'' ∈ {0, 1}: exact away from
        // the kinks, error ≤ h/2 across one; rounding ≈ 4 eps max|G| / h ≤ 4e-10.
        let h = 1.0e-6;
        let fd = (bl.potential(x + h) - bl.potential(x - h)) / (2.0 * h);
        prop_assert!((fd - bl.g(x)).abs() <= 0.5 * h + 1.0e-9, "fd {} g {}", fd, bl.g(x));
    }
}

#[test]
fn backlash_without_gap_is_identity() {
    let bl = Backlash::new(0.0).unwrap();
    for x in [-3.0, -1e-9, 0.0, 2.5e-7, 4.0] {
        assert_eq!(bl.g(x), x);
        assert_eq!(bl.potential(x), 0.5 * x * x);
    }
    assert!(bl.g(f64::NAN).is_nan());
}

// ---------------------------------------------------------------------------------------
// square wave
// ---------------------------------------------------------------------------------------

fn square_strategy() -> impl Strategy<Value = SquareWave> {
    (
        1.0e6..1.0e9_f64,
        1.0e6..1.0e9_f64,
        1.0e-4..1.0_f64,
        0.01..0.99_f64,
        -10.0..10.0_f64,
    )
        .prop_map(|(kd, ks, p, f, ph)| {
            SquareWave::new(kd, ks, p, f)
                .unwrap()
                .with_phase(ph)
                .unwrap()
        })
}

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn square_wave_is_periodic_with_the_right_levels(
        sq in square_strategy(),
        n in -1000i32..1000,
        u in 0.001..0.999_f64,
    ) {
        let f = sq.double_fraction();
        prop_assume!((u - f).abs() > 1.0e-3);
        let p = sq.period();
        // a point a relative 1e-3 of a period away from every switch
        let s = sq.phase() + (f64::from(n) + u) * p;
        let expected = if u < f { sq.double_tooth() } else { sq.single_tooth() };
        prop_assert_eq!(sq.stiffness(s), expected);
        prop_assert_eq!(sq.stiffness(s + p), expected);
        prop_assert_eq!(sq.stiffness(s - 3.0 * p), expected);
    }

    #[test]
    fn square_wave_mean_is_the_duty_weighted_mean(sq in square_strategy(), s0 in -5.0..5.0_f64) {
        let f = sq.double_fraction();
        let exact = f * sq.double_tooth() + (1.0 - f) * sq.single_tooth();
        prop_assert!((sq.mean() - exact).abs() <= 4.0 * EPS * exact);
        // midpoint rule over one period with N points: each of the two jumps |Δk| costs at
        // most |Δk| / N of the mean.
        let n = 20_000;
        let dk = (sq.double_tooth() - sq.single_tooth()).abs();
        let q = quad_mean(&sq, s0, n);
        prop_assert!((q - sq.mean()).abs() <= 2.0 * dk / n as f64 + 1e-9 * exact);
    }

    #[test]
    fn square_wave_switches_advance_and_bound_constant_pieces(
        sq in square_strategy(),
        s in -100.0..100.0_f64,
    ) {
        let w1 = sq.next_switch(s).unwrap();
        let w2 = sq.next_switch(w1).unwrap();
        prop_assert!(w1 > s && w2 > w1);
        // consecutive switches are f P or (1 − f) P apart (to rounding of |s| ≤ 110)
        let gap = w2 - w1;
        let p = sq.period();
        let f = sq.double_fraction();
        let tol = 64.0 * EPS * 110.0;
        prop_assert!((gap - f * p).abs() <= tol || (gap - (1.0 - f) * p).abs() <= tol);
        // k is constant strictly inside (w1, w2)
        let mid = sq.stiffness(0.5 * (w1 + w2));
        for i in 1..20 {
            let x = w1 + gap * (0.001 + 0.998 * f64::from(i) / 20.0);
            prop_assert_eq!(sq.stiffness(x), mid);
        }
        // and constant on (s, w1)
        prop_assert_eq!(sq.stiffness(s + 0.999 * (w1 - s)), sq.stiffness(s + 0.001 * (w1 - s)));
        // 10 periods hold 20 switches (s is a.s. not a switch itself)
        let count = sq.switches(s, s + 10.0 * p).count();
        prop_assert_eq!(count, 20);
        let all: Vec<f64> = sq.switches(s, s + 10.0 * p).collect();
        prop_assert!(all.windows(2).all(|w| w[1] > w[0]));
        prop_assert!(all.iter().all(|&w| w > s && w < s + 10.0 * p));
    }

    #[test]
    fn square_wave_next_switch_is_strictly_after_any_finite_s(
        sq in square_strategy(),
        s in proptest::num::f64::NORMAL | proptest::num::f64::ZERO | proptest::num::f64::SUBNORMAL,
    ) {
        let w = sq.next_switch(s).unwrap();
        prop_assert!(w > s);
    }
}

#[test]
fn square_wave_edge_cases() {
    let sq = SquareWave::from_contact_ratio(1.6e8, 0.9e8, 1.0e-3, 1.6).unwrap();
    assert_relative_eq!(sq.double_fraction(), 0.6, max_relative = 1e-15);
    assert_eq!(sq.next_switch(f64::NAN), None);
    assert_eq!(sq.next_switch(f64::INFINITY), None);
    for s in [1.0e20, -1.0e20, 1.0e300, f64::MAX, -f64::MAX] {
        let w = sq.next_switch(s).unwrap();
        assert!(w > s, "next_switch({s}) = {w}");
    }
    assert!(sq.stiffness(f64::NAN).is_nan());
    assert_eq!(sq.switches(1.0, 0.5).count(), 0);
    assert_eq!(sq.switches(0.0, f64::NAN).count(), 0);
    // at the switch points themselves: the right-continuous level
    assert_eq!(sq.stiffness(0.0), 1.6e8);
    assert_eq!(sq.stiffness(2.0e-3), 1.6e8);
    // phase: a double-tooth interval starts at the phase
    let sh = sq.with_phase(0.25e-3).unwrap();
    assert_eq!(sh.stiffness(0.2e-3), 0.9e8);
    assert_eq!(sh.stiffness(0.3e-3), 1.6e8);
    assert_relative_eq!(
        sh.next_switch(0.3e-3).unwrap(),
        0.85e-3,
        max_relative = 1e-12
    );
}

// ---------------------------------------------------------------------------------------
// tabulated stiffness
// ---------------------------------------------------------------------------------------

fn table_strategy() -> impl Strategy<Value = TabulatedStiffness> {
    (
        proptest::collection::vec((0.05..1.0_f64, 0.5e8..2.0e8_f64), 2..8),
        0.01..2.0_f64,
        prop_oneof![Just(Interpolation::Step), Just(Interpolation::Linear)],
        0.05..1.0_f64,
    )
        .prop_map(|(raw, period, interp, tail)| {
            let total: f64 = raw.iter().map(|r| r.0).sum::<f64>() + tail;
            let mut nodes = Vec::with_capacity(raw.len());
            let mut x = 0.0;
            for r in &raw {
                nodes.push(x / total * period);
                x += r.0;
            }
            let values: Vec<f64> = raw.iter().map(|r| r.1).collect();
            TabulatedStiffness::new(period, &nodes, &values, interp).unwrap()
        })
}

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn table_is_periodic_and_its_mean_is_exact(
        k in table_strategy(),
        n in -50i32..50,
        i in 0usize..8,
        u in 0.01..0.99_f64,
    ) {
        let nodes = k.nodes();
        let p = k.period();
        let i = i % nodes.len();
        let x1 = if i + 1 < nodes.len() { nodes[i + 1] } else { p };
        let s = f64::from(n) * p + nodes[i] + u * (x1 - nodes[i]);
        let v = k.stiffness(s);
        let vmax = k.values().iter().cloned().fold(0.0, f64::max);
        // rem_euclid of s and s + P differ by the rounding of |s| ≤ 100 P: the linear
        // interpolant moves by at most its slope times that.
        let tol = 1.0e-9 * vmax;
        prop_assert!((k.stiffness(s + p) - v).abs() <= tol);
        prop_assert!((k.stiffness(s - 2.0 * p) - v).abs() <= tol);
        if k.interpolation() == Interpolation::Step {
            prop_assert_eq!(v, k.values()[i]);
        }
        // midpoint rule with N points, h = P/N: Step — each jump costs ≤ |Δv|/N of the mean
        // (≤ vmax/N per node); Linear — exact on linear pieces, a cell with a kink costs
        // ≤ |Δslope| h²/8 of the integral, i.e. |Δslope| h²/(8P) of the mean.
        let nq = 20_000;
        let q = quad_mean(&k, 0.123 * p, nq);
        let h = p / nq as f64;
        let vals = k.values();
        let nn = nodes.len();
        let slope = |j: usize| {
            let (x1, v1) = if j + 1 < nn { (nodes[j + 1], vals[j + 1]) } else { (p, vals[0]) };
            (v1 - vals[j]) / (x1 - nodes[j])
        };
        let kinks: f64 = (0..nn).map(|j| (slope(j) - slope((j + nn - 1) % nn)).abs()).sum();
        let tol = match k.interpolation() {
            Interpolation::Step => nn as f64 * vmax / nq as f64 + 1e-9 * vmax,
            Interpolation::Linear => kinks * h * h / (8.0 * p) * 1.01 + 1e-10 * vmax,
        };
        prop_assert!((q - k.mean()).abs() <= tol, "quad {} mean {}", q, k.mean());
    }

    #[test]
    fn table_switches_are_nodes(k in table_strategy(), s in -20.0..20.0_f64) {
        let w1 = k.next_switch(s).unwrap();
        let w2 = k.next_switch(w1).unwrap();
        prop_assert!(w1 > s && w2 > w1);
        // each switch is a node modulo the period
        let p = k.period();
        let x = w1.rem_euclid(p);
        let d = k.nodes().iter().map(|&n| (n - x).abs().min((n + p - x).abs())).fold(f64::INFINITY, f64::min);
        prop_assert!(d <= 1e-12 * (1.0 + s.abs()));
        // between consecutive switches: constant (Step) or linear (Linear)
        let a = k.stiffness(w1 + 0.01 * (w2 - w1));
        let b = k.stiffness(w1 + 0.99 * (w2 - w1));
        let m = k.stiffness(w1 + 0.5 * (w2 - w1));
        match k.interpolation() {
            Interpolation::Step => { prop_assert_eq!(a, m); prop_assert_eq!(b, m); }
            Interpolation::Linear => prop_assert!((0.5 * (a + b) - m).abs() <= 1e-9 * m),
        }
    }
}

#[test]
fn table_edge_cases() {
    let k = TabulatedStiffness::new(2.0, &[0.0, 0.5, 1.5], &[1.0, 3.0, 2.0], Interpolation::Step)
        .unwrap();
    // mean = (1·0.5 + 3·1 + 2·0.5)/2
    assert_relative_eq!(k.mean(), 2.25, max_relative = 1e-15);
    let l = TabulatedStiffness::new(
        2.0,
        &[0.0, 0.5, 1.5],
        &[1.0, 3.0, 2.0],
        Interpolation::Linear,
    )
    .unwrap();
    // trapezoid: (2·0.5 + 2.5·1 + 1.5·0.5)/2
    assert_relative_eq!(l.mean(), 2.125, max_relative = 1e-15);
    assert_relative_eq!(l.stiffness(1.75), 1.5, max_relative = 1e-15);
    assert_relative_eq!(l.stiffness(-0.25), 1.5, max_relative = 1e-15);
    assert_eq!(k.next_switch(1.5), Some(2.0));
    assert_eq!(k.next_switch(-0.1), Some(0.0));
    assert!(k.stiffness(f64::NAN).is_nan());
    assert_eq!(k.next_switch(f64::NAN), None);
    for s in [1.0e20, 1.0e300, f64::MAX] {
        assert!(k.next_switch(s).unwrap() > s);
    }
}

// ---------------------------------------------------------------------------------------
// Fourier stiffness
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn fourier_stiffness_from_square_wave_is_periodic_with_the_square_wave_mean(
        kd in 1.0e8..2.0e8_f64,
        ks in 1.0e8..2.0e8_f64,
        p in 1.0e-4..1.0_f64,
        f in 0.05..0.95_f64,
        ph in -1.0..1.0_f64,
        n in 1usize..25,
        s in -10.0..10.0_f64,
    ) {
        let sq = SquareWave::new(kd, ks, p, f).unwrap().with_phase(ph).unwrap();
        // |Δk| ≤ min level: the truncated series stays positive, so this must succeed
        let k = FourierStiffness::from_square_wave(&sq, n).unwrap();
        prop_assert_eq!(k.mean(), sq.mean());
        prop_assert_eq!(k.harmonics().len(), n);
        // periodic to the rounding of the argument (|s| ≤ 10 + P): relative 1e-9
        prop_assert!((k.stiffness(s + p) - k.stiffness(s)).abs() <= 1e-9 * k.mean());
        // midpoint rule with N = 4096 > n points is exact for a trigonometric polynomial
        // of degree n (up to rounding)
        let q = quad_mean(&k, s, 4096);
        prop_assert!((q - k.mean()).abs() <= 1e-12 * k.mean());
        prop_assert_eq!(k.next_switch(s), None);
    }
}

#[test]
fn fourier_stiffness_coefficients_satisfy_parseval() {
    // ‖sq − S_n‖² / P = Var(sq) − Σ a_m²/2, Var(sq) = f(1−f)Δk²: this pins the
    // amplitudes *and* the phases (a wrong phase makes the residual ≫ the tail).
    let sq = SquareWave::new(1.6e8, 0.9e8, 2.0e-3, 0.6)
        .unwrap()
        .with_phase(0.37e-3)
        .unwrap();
    let n = 20;
    let k = FourierStiffness::from_square_wave(&sq, n).unwrap();
    let dk: f64 = 0.7e8;
    let var = 0.6 * 0.4 * dk * dk;
    let tail = var
        - k.harmonics()
            .iter()
            .map(|h| 0.5 * h.amplitude() * h.amplitude())
            .sum::<f64>();
    let nq = 400_000;
    let h = sq.period() / nq as f64;
    let resid = (0..nq)
        .map(|i| {
            let s = (i as f64 + 0.5) * h;
            let d = sq.stiffness(s) - k.stiffness(s);
            d * d
        })
        .sum::<f64>()
        / nq as f64;
    // quadrature of a discontinuous integrand: each of the 2 jumps costs ≤ (max|d|)²/N,
    // max|d| ≤ 1.1 Δk (Gibbs): ≤ 2.5 Δk²/N ≈ 3e10, vs a tail of ≈ 1e13.
    assert!(tail > 0.0);
    assert!(
        (resid - tail).abs() <= 2.5 * dk * dk / nq as f64,
        "residual {resid} tail {tail}"
    );
    // the first harmonic by hand: a_1 = 2Δk sin(πf)/π
    assert_relative_eq!(
        k.harmonics()[0].amplitude(),
        2.0 * dk * (PI * 0.6).sin() / PI,
        max_relative = 1e-14
    );
}

#[test]
fn fourier_stiffness_validation() {
    let h = |a: f64, w: f64| Harmonic::new(a, w, 0.0).unwrap();
    // ω not a multiple of 2π/P
    let e = FourierStiffness::new(1.0, 1.0, &[h(0.1, 1.5 * TAU)]).unwrap_err();
    assert_eq!(kind(&e), ("OutOfRange", "omega"));
    // below the fundamental
    let e = FourierStiffness::new(1.0, 1.0, &[h(0.1, 0.5 * TAU)]).unwrap_err();
    assert_eq!(kind(&e), ("OutOfRange", "omega"));
    // within 1e-9: accepted and snapped
    let k = FourierStiffness::new(1.0, 1.0, &[h(0.1, 3.0 * TAU * (1.0 + 1e-12))]).unwrap();
    assert_eq!(k.harmonics()[0].omega(), 3.0 * TAU);
    // Σ|a| ≥ mean but certified positive: 1 + 0.6 cos + 0.6 cos 2 has min ≈ 0.325 > 0
    let ok = FourierStiffness::new(1.0, 1.0, &[h(0.6, TAU), h(0.6, 2.0 * TAU)]).unwrap();
    assert!(quad_mean(&ok, 0.0, 64) > 0.0);
    // really negative somewhere: 1 + 1.2 cos
    let e = FourierStiffness::new(1.0, 1.0, &[h(1.2, TAU)]).unwrap_err();
    assert_eq!(kind(&e), ("OutOfRange", "harmonics"));
    // deep square wave: the Gibbs undershoot (≈ 9 % of Δk) goes below k_single = 5 % k_double
    let deep = SquareWave::new(1.0e8, 0.05e8, 1.0e-3, 0.5).unwrap();
    let e = FourierStiffness::from_square_wave(&deep, 60).unwrap_err();
    assert_eq!(kind(&e), ("OutOfRange", "harmonics"));
    // Table 3.3 levels with many harmonics: positive, certified
    let t33 = SquareWave::new(1.6e8, 0.9e8, 1.0e-3, 0.6).unwrap();
    let k = FourierStiffness::from_square_wave(&t33, 200).unwrap();
    let min = (0..20_000)
        .map(|i| k.stiffness(i as f64 * 1.0e-3 / 20_000.0))
        .fold(f64::INFINITY, f64::min);
    assert!(min > 0.8e8 && min < 0.9e8, "min {min}");
    // n limits
    assert_eq!(
        kind(&FourierStiffness::from_square_wave(&t33, 0).unwrap_err()),
        ("TooFew", "n")
    );
    assert_eq!(
        kind(&FourierStiffness::from_square_wave(&t33, 513).unwrap_err()),
        ("OutOfRange", "n")
    );
}

// ---------------------------------------------------------------------------------------
// Fourier series and driving speed: exact derivatives and antiderivative
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn fourier_series_derivatives_match_finite_differences(
        mean in -100.0..100.0_f64,
        raw in harmonics_strategy(4),
        sine in any::<bool>(),
        t in -1.0..1.0_f64,
    ) {
        let hs = build_harmonics(&raw);
        let s = if sine { FourierSeries::sine(mean, &hs) } else { FourierSeries::cosine(mean, &hs) }.unwrap();
        prop_assert_eq!(s.form(), if sine { FourierForm::Sine } else { FourierForm::Cosine });
        prop_assert_eq!(s.integral(0.0), 0.0);
        let wmax = hs.iter().map(|h| h.omega()).fold(1.0, f64::max);
        let h = 1.0e-3 / wmax;
        // central difference: truncation ≤ h²/6 · max|F'''|, rounding ≤ 4 eps max|F| / h
        let cd = |f: &dyn Fn(f64) -> f64| (f(t + h) - f(t - h)) / (2.0 * h);
        let m0 = mean.abs() + moment(&hs, 0);
        let tol = |m3: f64, mf: f64| h * h / 6.0 * m3 * 1.01 + 4.0 * EPS * mf / h + 1e-300;
        // d/dt ∫ = s
        let mi = mean.abs() * 1.01 + 2.0 * moment(&hs, -1);
        prop_assert!((cd(&|x| s.integral(x)) - s.eval(t)).abs() <= tol(moment(&hs, 2), mi));
        // d/dt s = ṡ
        prop_assert!((cd(&|x| s.eval(x)) - s.derivative(t)).abs() <= tol(moment(&hs, 3), m0));
        // d/dt ṡ = s̈
        prop_assert!((cd(&|x| s.derivative(x)) - s.second_derivative(t)).abs() <= tol(moment(&hs, 4), moment(&hs, 1)));
        // ∫_a^b = F(b) − F(a), to rounding of F: of its values, and of each harmonic's phase
        // argument ω t + φ, which moves the term (a/ω) sin(ω t + φ) by |a| eps (|t| + |φ|/ω)
        let (a, b) = (t, 0.3 * t + 0.2);
        let arg: f64 = hs
            .iter()
            .map(|h| h.amplitude().abs() * (a.abs() + b.abs() + (h.phase().abs() + 1.0) / h.omega()))
            .sum();
        prop_assert!((s.integral_between(a, b) - (s.integral(b) - s.integral(a))).abs() <= 8.0 * EPS * (mi + arg) + 1e-300);
        prop_assert!((s.value(t) - s.eval(t)).abs() == 0.0);
    }

    #[test]
    fn driving_speed_motion_is_consistent(
        mean in -1000.0..1000.0_f64,
        raw in harmonics_strategy(3),
        theta0 in -10.0..10.0_f64,
        scale in -2.0..2.0_f64,
        t in -1.0..1.0_f64,
    ) {
        let hs = build_harmonics(&raw);
        let d = DrivingSpeed::new(FourierSeries::cosine(mean, &hs).unwrap(), theta0, scale).unwrap();
        prop_assert_eq!(d.angle(0.0), theta0);
        let wmax = hs.iter().map(|h| h.omega()).fold(1.0, f64::max);
        let h = 1.0e-3 / wmax;
        let l = scale.abs();
        let tol = |m3: f64, mf: f64| l * (h * h / 6.0 * m3 * 1.01 + 4.0 * EPS * mf / h) + 4.0 * EPS * theta0.abs() / h + 1e-300;
        let mi = mean.abs() * 1.01 + 2.0 * moment(&hs, -1);
        let fd_angle = (d.angle(t + h) - d.angle(t - h)) / (2.0 * h);
        prop_assert!((fd_angle - d.speed(t)).abs() <= tol(moment(&hs, 2), mi));
        let fd_speed = (d.speed(t + h) - d.speed(t - h)) / (2.0 * h);
        prop_assert!((fd_speed - d.acceleration(t)).abs() <= tol(moment(&hs, 3), mean.abs() + moment(&hs, 0)));
        let m = d.motion(t);
        prop_assert_eq!(m.angle, d.angle(t));
        prop_assert_eq!(m.speed, d.speed(t));
        prop_assert_eq!(m.acceleration, d.acceleration(t));
        // min_speed is a lower bound of the speed
        prop_assert!(d.min_speed() <= d.speed(t) + 1e-9 * (1.0 + d.speed(t).abs()));
        // with λ1 = 1, one literal step from the exact angle is exact
        let one = DrivingSpeed::new(FourierSeries::cosine(mean, &hs).unwrap(), theta0, 1.0).unwrap();
        let step = one.literal_angle_step(one.angle(t), t, t + 0.01);
        prop_assert!((step - one.angle(t + 0.01)).abs() <= 16.0 * EPS * (theta0.abs() + mi * 2.0 + 1.0));
    }

    #[test]
    fn time_at_angle_inverts_angle(
        mean in 10.0..1000.0_f64,
        raw in proptest::collection::vec((0.0..1.0_f64, 0.1..200.0_f64, -PI..PI), 0..4),
        scale in 0.1..2.0_f64,
        t in 0.0..10.0_f64,
        dtheta in prop_oneof![1.0e-9..1.0e-3_f64, 1.0e-3..100.0_f64],
    ) {
        // amplitudes scaled so that Σ|a| < 0.9 mean: the speed stays positive
        let total: f64 = raw.iter().map(|r| r.0).sum::<f64>().max(1.0);
        let hs: Vec<Harmonic> = raw.iter().map(|&(a, w, p)| Harmonic::new(0.9 * mean * a / total, w, p).unwrap()).collect();
        let d = DrivingSpeed::new(FourierSeries::sine(mean, &hs).unwrap(), 0.3, scale).unwrap();
        prop_assert!(d.min_speed() > 0.0);
        let target = d.angle(t) + dtheta;
        let ts = d.time_at_angle(t, target).unwrap();
        prop_assert!(ts > t);
        // t* is found to a few ulp: the angle error is ≤ θ̇max · 4 ulp(t*) plus the rounding
        // of θp itself (≈ 8 eps |θp| with |θp| ≤ 0.3 + θ̇max t*)
        let vmax = scale * (mean + moment(&hs, 0));
        let tol = vmax * 4.0 * EPS * ts.abs() + 8.0 * EPS * (0.3 + vmax * ts.abs() + 2.0 * scale * moment(&hs, -1)) ;
        prop_assert!((d.angle(ts) - target).abs() <= tol, "err {} tol {}", d.angle(ts) - target, tol);
        // angles already reached give None
        prop_assert_eq!(d.time_at_angle(t, d.angle(t) - dtheta), None);
        prop_assert_eq!(d.time_at_angle(t, d.angle(t)), None);
    }
}

#[test]
fn eq_3_24_driving_speed_exact_and_literal() {
    let lambda = 1.5;
    let d = DrivingSpeed::new(eq_3_24_profile(), 0.0, lambda).unwrap();
    // θp(t) = λ1 [800 t + 0.8 (cos 100t − 1) + 0.25 (cos 80t − 1)] exactly, and Eq. 3.26
    for &t in &[0.0_f64, 1.0e-4, 0.013, 0.1, 0.37, 2.0] {
        let exact = lambda
            * (800.0 * t + 0.8 * ((100.0 * t).cos() - 1.0) + 0.25 * ((80.0 * t).cos() - 1.0));
        assert_relative_eq!(d.angle(t), exact, max_relative = 1e-13, epsilon = 1e-15);
        let speed = lambda
            * (800.0 + 80.0 * (100.0 * t + FRAC_PI_2).cos() + 20.0 * (80.0 * t + FRAC_PI_2).cos());
        assert_relative_eq!(d.speed(t), speed, max_relative = 1e-14);
        let acc = lambda
            * (-8000.0 * (100.0 * t + FRAC_PI_2).sin() - 1600.0 * (80.0 * t + FRAC_PI_2).sin());
        assert_relative_eq!(d.acceleration(t), acc, max_relative = 1e-12, epsilon = 1e-9);
    }
    assert_eq!(d.min_speed(), 1.5 * 700.0);

    // Eq. 3.25 as printed, iterated to t = 0.01 with two step sizes
    let literal = |dt: f64, steps: usize| {
        let mut theta = 0.0;
        for i in 1..=steps {
            theta = d.literal_angle_step(theta, (i - 1) as f64 * dt, i as f64 * dt);
        }
        theta
    };
    let exact = d.angle(0.01);
    let coarse = literal(1.0e-3, 10);
    let fine = literal(5.0e-4, 20);
    // λ1 is re-applied at every step: the result grows like λ1^N and depends on the step
    assert!(coarse > 10.0 * exact, "coarse {coarse} exact {exact}");
    assert!(fine > 10.0 * coarse, "fine {fine} coarse {coarse}");
    // with λ1 = 1 the recursion is the exact angle (the error is the repeated scaling only)
    let one = DrivingSpeed::new(eq_3_24_profile(), 0.0, 1.0).unwrap();
    let mut theta = 0.0;
    for i in 1..=20 {
        theta = one.literal_angle_step(theta, (i - 1) as f64 * 5.0e-4, i as f64 * 5.0e-4);
    }
    assert_relative_eq!(theta, one.angle(0.01), max_relative = 1e-13);

    // time_at_angle inverts angle
    for &target in &[1.0e-6, 0.5, 12.0, 1.0e3] {
        let ts = d.time_at_angle(0.0, target).unwrap();
        assert_relative_eq!(d.angle(ts), target, max_relative = 1e-13);
        assert!(ts > 0.0);
    }
    // not for a speed that can vanish, nor for non-finite input
    let slow = DrivingSpeed::new(eq_3_24_profile(), 0.0, -1.0).unwrap();
    assert!(slow.min_speed() < 0.0);
    assert_eq!(slow.min_speed(), -900.0);
    assert_eq!(slow.time_at_angle(0.0, -1.0), None);
    assert_eq!(d.time_at_angle(f64::NAN, 1.0), None);
    assert_eq!(d.time_at_angle(0.0, f64::INFINITY), None);
    // a huge angle is still found (t* ≈ 1e308 / 1200)
    assert!(d.time_at_angle(0.0, 1.0e308).is_some_and(|t| t > 8.0e304));
}

// ---------------------------------------------------------------------------------------
// geometry and friction (Table 2.1, Table 3.3)
// ---------------------------------------------------------------------------------------

#[test]
fn table_2_1_derived_values() {
    let pair = DiscPair::new(values::table_2_1()).unwrap();
    let a = 20.0_f64.to_radians();
    let rb1 = 0.02 * a.cos();
    let rb2 = 0.08 * a.cos();
    let j1 = 7800.0 * PI * 0.02_f64.powi(4) * 0.01 / 2.0;
    let j2 = 7800.0 * PI * 0.08_f64.powi(4) * 0.01 / 2.0;
    assert_relative_eq!(pair.base_radius_pinion(), rb1, max_relative = 1e-15);
    assert_relative_eq!(pair.base_radius_gear(), rb2, max_relative = 1e-15);
    assert_relative_eq!(pair.inertia_pinion(), j1, max_relative = 1e-15);
    assert_relative_eq!(pair.inertia_gear(), j2, max_relative = 1e-15);
    // pinned numbers (computed by hand, to 12 digits)
    assert_relative_eq!(
        pair.base_radius_pinion(),
        0.018_793_852_415_7,
        max_relative = 1e-11
    );
    assert_relative_eq!(
        pair.inertia_pinion(),
        1.960_353_815_84e-5,
        max_relative = 1e-11
    );
    assert_relative_eq!(
        pair.inertia_gear(),
        5.018_505_768_55e-3,
        max_relative = 1e-11
    );
    assert_relative_eq!(
        pair.line_of_action(),
        (rb1 + rb2) * a.sin(),
        max_relative = 1e-15
    );
    assert_relative_eq!(
        pair.line_of_action(),
        0.032_139_380_484_3,
        max_relative = 1e-11
    );
    let tb = PI / 40.0 + a.tan() - a;
    assert_relative_eq!(pair.half_tooth_angle(), tb, max_relative = 1e-15);
    assert_relative_eq!(
        pair.half_tooth_angle(),
        0.093_444_200_207_1,
        max_relative = 1e-11
    );
    assert_relative_eq!(pair.mesh_angle(), TAU / 20.0, max_relative = 1e-15);
    let q = pair.friction_factors();
    let q2 = rb1 * rb1 / j1 - rb1 * rb2 / j2;
    let q3 = rb1 * rb1 / j1 + rb2 * rb2 / j2;
    let q1 = a * q3 + tb * q2;
    assert_relative_eq!(q.q1, q1, max_relative = 1e-14);
    assert_relative_eq!(q.q2, q2, max_relative = 1e-14);
    assert_relative_eq!(q.q3, q3, max_relative = 1e-14);
    assert_relative_eq!(q.q1, 8.339_749_501_735, max_relative = 1e-11);
    assert_relative_eq!(q.q2, 17.736_084_013_49, max_relative = 1e-11);
    assert_relative_eq!(q.q3, 19.143_709_728_85, max_relative = 1e-11);
    // pitch point: (tan α0 − α0 − θ_b1) mod φn = −π/40 mod π/10 = 3π/40
    assert_relative_eq!(
        pair.pitch_roll_angle(),
        3.0 * PI / 40.0,
        max_relative = 1e-13
    );
    let inputs = values::table_2_1();
    assert_eq!(inputs.poisson_ratio, 0.3);
    assert_eq!(inputs.youngs_modulus, 2.068e11);
    assert_eq!((inputs.teeth_pinion, inputs.teeth_gear), (20, 80));
    assert_eq!(inputs.backlash, 5.0e-5);
}

#[test]
fn friction_wrapped_stays_periodic_literal_grows() {
    let pair = DiscPair::new(values::table_2_1()).unwrap();
    let q = pair.friction_factors();
    let phi = pair.mesh_angle();
    let mu = 0.04;
    let wrapped = Friction::new(mu, q, phi).unwrap();
    let literal = wrapped.with_roll_angle(RollAngle::Literal);
    assert_eq!(wrapped.roll_angle(), RollAngle::Wrapped);
    let theta0 = 0.1;
    let qmax = q.q3 + mu * (q.q1 + phi * q.q2);
    for rev in [0.0, 1.0, 5.0, 50.0] {
        let th = theta0 + rev * TAU;
        // wrapped: the same as in the first cycle (rounding of θ mod φn: |θ| ≤ 320)
        assert_relative_eq!(
            wrapped.q_factor(th),
            wrapped.q_factor(theta0),
            max_relative = 1e-12
        );
        assert!(wrapped.q_factor(th) <= qmax);
        // literal: grows by μ q2 · 2π per revolution
        assert_relative_eq!(
            literal.q_factor(th) - literal.q_factor(theta0),
            mu * q.q2 * rev * TAU,
            max_relative = 1e-12,
            epsilon = 1e-12
        );
    }
    // after 50 revolutions the literal factor is far above anything the wrapped one reaches
    assert!(literal.q_factor(theta0 + 50.0 * TAU) > 2.0 * qmax);
    // bounded on a dense sweep of 100 revolutions
    let sweep_max = (0..100_000)
        .map(|i| wrapped.q_factor(i as f64 * 100.0 * TAU / 100_000.0))
        .fold(0.0, f64::max);
    assert!(sweep_max <= qmax && sweep_max > q.q3);
    // jumps at cycle ends only (wrapped), none (literal, no reversal)
    assert_relative_eq!(wrapped.next_jump(0.1).unwrap(), phi, max_relative = 1e-15);
    assert_relative_eq!(
        wrapped.next_jump(phi).unwrap(),
        2.0 * phi,
        max_relative = 1e-15
    );
    assert_eq!(literal.next_jump(0.1), None);
    assert!(wrapped.next_jump(1.0e300).unwrap() > 1.0e300);
    assert_eq!(wrapped.next_jump(f64::NAN), None);
}

#[test]
fn friction_pitch_point_reversal_changes_q() {
    let pair = DiscPair::new(values::table_2_1()).unwrap();
    let q = pair.friction_factors();
    let phi = pair.mesh_angle();
    let mu = 0.04;
    let p = pair.pitch_roll_angle();
    let plain = Friction::new(mu, q, phi).unwrap();
    let rev = plain.with_pitch_reversal(p).unwrap();
    assert_eq!(rev.pitch_angle(), Some(p));
    // below the pitch point: q3 − μ(q1 + θ q2); above: q3 + μ(q1 + θ q2)
    let below = 0.5 * p;
    let above = 0.5 * (p + phi);
    assert_relative_eq!(
        rev.q_factor(below),
        q.q3 - mu * (q.q1 + below * q.q2),
        max_relative = 1e-14
    );
    assert_relative_eq!(
        rev.q_factor(above),
        plain.q_factor(above),
        max_relative = 1e-15
    );
    let diff = plain.q_factor(below) - rev.q_factor(below);
    assert_relative_eq!(diff, 2.0 * mu * (q.q1 + below * q.q2), max_relative = 1e-12);
    // numerically: ≈ 0.8 of q3 ≈ 19.1, i.e. a 4 % change of the factor
    assert!(diff > 0.7 && diff < 0.9, "diff {diff}");
    // jumps: pitch point then cycle end, in every cycle
    assert_relative_eq!(rev.next_jump(0.0).unwrap(), p, max_relative = 1e-15);
    assert_relative_eq!(rev.next_jump(p).unwrap(), phi, max_relative = 1e-15);
    assert_relative_eq!(
        rev.next_jump(phi + 0.01).unwrap(),
        phi + p,
        max_relative = 1e-15
    );
    // literal roll angle with reversal still jumps (the sign flips)
    let lit = rev.with_roll_angle(RollAngle::Literal);
    assert_relative_eq!(lit.next_jump(0.0).unwrap(), p, max_relative = 1e-15);
    // a μ so large that q3 − μ(…) < 0 is rejected once the reversal is on
    let big = Friction::new(5.0, q, phi).unwrap();
    assert_eq!(
        kind(&big.with_pitch_reversal(p).unwrap_err()),
        ("OutOfRange", "mu")
    );
}

#[test]
fn chapter_3_lever_arm_derived_vs_literal() {
    let inputs = values::table_3_3();
    assert_eq!(inputs.teeth_pinion, 24);
    let pair = LumpedPair::new(inputs).unwrap();
    let a = 20.0_f64.to_radians();
    let l = (0.034 + 0.052) * a.sin();
    assert_relative_eq!(pair.line_of_action(), l, max_relative = 1e-15);
    assert_relative_eq!(pair.mesh_angle(), TAU / 24.0, max_relative = 1e-15);
    let mu = 0.04;
    assert_relative_eq!(pair.lever_arm(mu), 0.086 + mu * l, max_relative = 1e-15);
    assert_relative_eq!(
        pair.lever_arm_literal(mu),
        0.018 + mu * l,
        max_relative = 1e-14
    );
    // pinned: 0.087 176 549 and 0.019 176 549 m; the literal arm is 4.5× shorter
    assert_relative_eq!(pair.lever_arm(mu), 0.087_176_549_293, max_relative = 1e-9);
    assert_relative_eq!(
        pair.lever_arm_literal(mu),
        0.019_176_549_293,
        max_relative = 1e-9
    );
    assert!(pair.lever_arm(mu) / pair.lever_arm_literal(mu) > 4.5);
    // unchecked μ: no panic
    assert!(pair.lever_arm(f64::NAN).is_nan());
}

// ---------------------------------------------------------------------------------------
// every constructor on arbitrary input
// ---------------------------------------------------------------------------------------

fn good_factors() -> FrictionFactors {
    DiscPair::new(values::table_2_1())
        .unwrap()
        .friction_factors()
}

proptest! {
    #![proptest_config(common::prop_config(512))]

    #[test]
    fn scalar_constructors_validate(x in any_f64()) {
        check(Constant::new(x), exp_finite(x), "value");
        check(Harmonic::new(x, 1.0, 0.0), exp_finite(x), "amplitude");
        check(Harmonic::new(1.0, x, 0.0), exp_positive(x), "omega");
        check(Harmonic::new(1.0, 1.0, x), exp_finite(x), "phase");
        check(WhiteNoise::from_intensity(x), exp_non_negative(x), "intensity");
        check(Backlash::new(x), exp_non_negative(x), "half_gap");
        check(ViscousDamping::new(x), exp_non_negative(x), "c");
        check(ContactDamping::new(x), exp_non_negative(x), "alpha");
        check(FrictionFactors::new(x, 1.0, 1.0), exp_finite(x), "q1");
        check(FrictionFactors::new(1.0, x, 1.0), exp_finite(x), "q2");
        check(FrictionFactors::new(1.0, 1.0, x), exp_positive(x), "q3");
        if let Ok(n) = WhiteNoise::from_intensity(x) {
            prop_assert_eq!(n.diffusion(), x.sqrt());
        }
    }

    #[test]
    fn fourier_series_and_speed_constructors_validate(x in any_f64(), sine in any::<bool>()) {
        let hs = [Harmonic::new(2.0, 3.0, 0.1).unwrap()];
        let build = |m: f64, hs: &[Harmonic]| if sine { FourierSeries::sine(m, hs) } else { FourierSeries::cosine(m, hs) };
        check(build(x, &hs), exp_finite(x), "mean");
        // amplitude sums that overflow are rejected
        let a = Harmonic::new(f64::MAX, 1.0, 0.0).unwrap();
        check(build(0.0, &[a, a]), Some("NotFinite"), "harmonics");
        let tiny_w = Harmonic::new(1.0e10, 1.0e-300, 0.0).unwrap();
        check(build(0.0, &[tiny_w]), Some("NotFinite"), "harmonics");
        let p = build(800.0, &hs).unwrap();
        check(DrivingSpeed::new(p.clone(), x, 1.0), exp_finite(x), "initial_angle");
        let scaled_overflows = x.is_finite() && !(x.abs() * 802.0).is_finite();
        let exp = exp_finite(x).or(scaled_overflows.then_some("NotFinite"));
        check(DrivingSpeed::new(p, 0.0, x), exp, "scale");
    }

    #[test]
    fn square_wave_constructors_validate(x in any_f64()) {
        check(SquareWave::new(x, 1.0, 1.0, 0.5), exp_positive(x), "double_tooth");
        check(SquareWave::new(1.0, x, 1.0, 0.5), exp_positive(x), "single_tooth");
        check(SquareWave::new(1.0, 1.0, x, 0.5), exp_positive(x), "period");
        check(SquareWave::new(1.0, 1.0, 1.0, x), exp_range(x, x > 0.0 && x < 1.0), "double_fraction");
        check(SquareWave::from_contact_ratio(1.0, 1.0, 1.0, x), exp_range(x, x > 1.0 && x < 2.0), "contact_ratio");
        let sq = SquareWave::new(2.0, 1.0, 1.0e-3, 0.6).unwrap();
        let r = sq.with_phase(x);
        check(r, exp_finite(x), "phase");
        if let Ok(s) = sq.with_phase(x) {
            prop_assert!(s.phase() >= 0.0 && s.phase() < 1.0e-3);
            prop_assert!(s.next_switch(0.0).unwrap() > 0.0);
        }
    }

    #[test]
    fn fourier_stiffness_constructors_validate(x in any_f64(), n in 0usize..600) {
        let h = Harmonic::new(0.1, TAU, 0.0).unwrap();
        // mean: must be > 0, and k = mean + 0.1 cos(2πs) > 0 needs mean > 0.1
        let r = FourierStiffness::new(x, 1.0, &[h]);
        match exp_positive(x) {
            Some(v) => check(r, Some(v), "mean"),
            None => check(r, (x <= 0.1).then_some("OutOfRange"), "harmonics"),
        }
        // period: ω = 2π must be a multiple of 2π/P, i.e. P a positive integer (tol 1e-9)
        let r = FourierStiffness::new(1.0, x, &[h]);
        match exp_positive(x).or((x > 0.0 && !(TAU / x).is_finite()).then_some("NotFinite")) {
            Some(v) => check(r, Some(v), "period"),
            None => {
                let m = x.round();
                let integer = m >= 1.0 && (x - m).abs() <= 1e-9 * m;
                if integer { prop_assert!(r.is_ok(), "{:?}", r) } else { check(r, Some("OutOfRange"), "omega") }
            }
        }
        // ω arbitrary positive
        if let Ok(hw) = Harmonic::new(0.1, x, 0.0) {
            let r = FourierStiffness::new(1.0, 1.0, &[hw]);
            let ratio = x / TAU;
            let m = ratio.round();
            let integer = m >= 1.0 && (ratio - m).abs() <= 1e-9 * m;
            if integer { prop_assert!(r.is_ok()) } else { check(r, Some("OutOfRange"), "omega") }
        }
        let sq = SquareWave::new(1.6e8, 0.9e8, 1.0e-3, 0.6).unwrap();
        // (the certificate of a long series costs O(n²): only the limits and short series)
        match n {
            0 => check(FourierStiffness::from_square_wave(&sq, n), Some("TooFew"), "n"),
            513.. => check(FourierStiffness::from_square_wave(&sq, n), Some("OutOfRange"), "n"),
            1..=40 => prop_assert!(FourierStiffness::from_square_wave(&sq, n).is_ok()),
            _ => {}
        }
    }

    #[test]
    fn tabulated_constructor_validates(
        x in any_f64(),
        pos in 0usize..3,
        which in 0usize..3,
        interp in prop_oneof![Just(Interpolation::Step), Just(Interpolation::Linear)],
    ) {
        let mut nodes = vec![0.0, 0.25, 0.5];
        let mut values = vec![1.0, 2.0, 3.0];
        match which {
            0 => {
                // the period
                let r = TabulatedStiffness::new(x, &nodes, &values, interp);
                let exp = exp_positive(x);
                match exp {
                    Some(v) => check(r, Some(v), "period"),
                    None => check(r, (x <= 0.5).then_some("OutOfRange"), "nodes"),
                }
            }
            1 => {
                nodes[pos] = x;
                let r = TabulatedStiffness::new(1.0, &nodes, &values, interp);
                let prev = if pos == 0 { f64::NEG_INFINITY } else { nodes[pos - 1] };
                let next = if pos == 2 { 1.0 } else { nodes[pos + 1] };
                let exp = exp_finite(x).map(|v| (v, "nodes")).or(match pos {
                    0 => (x != 0.0).then_some(("OutOfRange", "nodes")),
                    _ => (x <= prev).then_some(("NotIncreasing", "nodes"))
                        .or((x >= next && pos == 1).then_some(("NotIncreasing", "nodes")))
                        .or((x >= next && pos == 2).then_some(("OutOfRange", "nodes"))),
                });
                match (r, exp) {
                    (Ok(_), None) => {}
                    (Err(e), Some(k)) => prop_assert_eq!(kind(&e), k),
                    (r, e) => prop_assert!(false, "{:?} vs {:?}", r, e),
                }
            }
            _ => {
                values[pos] = x;
                check(TabulatedStiffness::new(1.0, &nodes, &values, interp), exp_positive(x), "values");
            }
        }
        check(TabulatedStiffness::new(1.0, &[0.0], &[1.0], interp), Some("TooFew"), "nodes");
        check(TabulatedStiffness::new(1.0, &[0.0, 0.5], &[1.0], interp), Some("LengthMismatch"), "values");
    }

    #[test]
    fn friction_constructors_validate(x in any_f64()) {
        let q = good_factors();
        let phi = TAU / 20.0;
        let q_end = q.q3 + x * (q.q1 + phi * q.q2);
        let exp = exp_non_negative(x).or((!q_end.is_finite()).then_some("OutOfRange"));
        check(Friction::new(x, q, phi), exp, "mu");
        let r = Friction::new(0.04, q, x);
        match exp_positive(x) {
            Some(v) => check(r, Some(v), "mesh_angle"),
            None => {
                let finite_q = (q.q3 + 0.04 * (q.q1 + x * q.q2)).is_finite();
                check(r, (!finite_q).then_some("OutOfRange"), "mu")
            }
        }
        // hand-built factors are re-validated; then Q = q3 + μ(q1 + θ q2) must stay > 0
        let r = Friction::new(0.04, FrictionFactors { q1: x, ..q }, phi);
        match exp_finite(x) {
            Some(v) => check(r, Some(v), "q1"),
            None => {
                let ok = [q.q3 + 0.04 * x, q.q3 + 0.04 * (x + phi * q.q2)]
                    .iter()
                    .all(|v| v.is_finite() && *v > 0.0);
                check(r, (!ok).then_some("OutOfRange"), "mu")
            }
        }
        check(Friction::new(0.04, FrictionFactors { q3: x, ..q }, phi), exp_positive(x), "q3");
        let f = Friction::new(0.04, q, phi).unwrap();
        check(f.with_pitch_reversal(x), exp_range(x, (0.0..phi).contains(&x)), "pitch_angle");
        // hot path never panics
        let r = f.with_pitch_reversal(0.5 * phi).unwrap();
        let _ = (r.q_factor(x), r.next_jump(x), f.q_factor(x), f.next_jump(x));
        if x.is_finite() {
            prop_assert!(f.next_jump(x).unwrap() > x);
            prop_assert!(r.next_jump(x).unwrap() > x);
        }
    }

    #[test]
    fn disc_pair_validates(x in any_f64(), field in 0usize..10, z in 0u32..4) {
        let mut i = values::table_2_1();
        let (name, exp): (&str, Expect) = match field {
            0 => { i.density = x; ("density", exp_positive(x)) }
            1 => { i.youngs_modulus = x; ("youngs_modulus", exp_positive(x)) }
            2 => { i.poisson_ratio = x; ("poisson_ratio", exp_range(x, (0.0..0.5).contains(&x))) }
            3 => { i.pitch_radius_pinion = x; ("pitch_radius_pinion", exp_positive(x)) }
            4 => { i.pitch_radius_gear = x; ("pitch_radius_gear", exp_positive(x)) }
            5 => { i.pressure_angle = x; ("pressure_angle", exp_range(x, x > 0.0 && x < FRAC_PI_2)) }
            6 => { i.face_width = x; ("face_width", exp_positive(x)) }
            7 => { i.backlash = x; ("backlash", exp_non_negative(x)) }
            8 => { i.teeth_pinion = z; ("teeth_pinion", (z == 0).then_some("TooFew")) }
            _ => { i.teeth_gear = z; ("teeth_gear", (z == 0).then_some("TooFew")) }
        };
        match (DiscPair::new(i), exp) {
            (Err(e), Some(v)) => prop_assert_eq!(kind(&e), (v, name)),
            (Ok(p), None) => {
                prop_assert!(p.inertia_pinion() > 0.0 && p.inertia_pinion().is_finite());
                prop_assert!(p.inertia_gear() > 0.0 && p.inertia_gear().is_finite());
                let q = p.friction_factors();
                prop_assert!(q.q1.is_finite() && q.q2.is_finite() && q.q3 > 0.0);
                prop_assert!(p.pitch_roll_angle() >= 0.0 && p.pitch_roll_angle() < p.mesh_angle());
            }
            // valid fields whose derived quantities under/overflow (e.g. r = 1e-300)
            (Err(e), None) => prop_assert!(
                ["inertia_pinion", "inertia_gear", "line_of_action", "q1", "q2", "q3"].contains(&kind(&e).1),
                "{:?}", e
            ),
            (Ok(_), Some(v)) => prop_assert!(false, "accepted bad `{}` ({})", name, v),
        }
    }

    #[test]
    fn lumped_pair_validates(x in any_f64(), field in 0usize..7, z in 0u32..4) {
        let mut i = values::table_3_3();
        let (name, exp): (&str, Expect) = match field {
            0 => { i.inertia_pinion = x; ("inertia_pinion", exp_positive(x)) }
            1 => { i.inertia_gear = x; ("inertia_gear", exp_positive(x)) }
            2 => { i.base_radius_pinion = x; ("base_radius_pinion", exp_positive(x)) }
            3 => { i.base_radius_gear = x; ("base_radius_gear", exp_positive(x)) }
            4 => { i.pressure_angle = x; ("pressure_angle", exp_range(x, x > 0.0 && x < FRAC_PI_2)) }
            5 => { i.backlash = x; ("backlash", exp_non_negative(x)) }
            _ => { i.teeth_pinion = z; ("teeth_pinion", (z == 0).then_some("TooFew")) }
        };
        match (LumpedPair::new(i), exp) {
            (Err(e), Some(v)) => prop_assert_eq!(kind(&e), (v, name)),
            (Ok(p), None) => prop_assert!(p.lever_arm(0.04).is_finite() && p.lever_arm(0.04) > 0.0),
            (Err(e), None) => prop_assert!(["line_of_action", "lever_arm"].contains(&kind(&e).1)),
            (Ok(_), Some(v)) => prop_assert!(false, "accepted bad `{}` ({})", name, v),
        }
    }
}
