//! Integration tests of `geardyn::integrate`: orders of convergence against exact
//! solutions, landing on discontinuities, event location, bad input.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use geardyn::integrate::{
    Direction, DormandPrince, DormandPrinceOptions, EventFn, Rk4, StepOutcome, Stepper, Threshold,
    Tolerances,
};
use geardyn::system::{State, System};
use geardyn::Error;
use geardyn::{ConfigError, RunError};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------
// Test systems and exact solutions
// ---------------------------------------------------------------------------------------

use geardyn::testing::{
    Cubic, ForcedDeadZone as Backlash, GoesNan, LinearOscillator as Oscillator,
    PiecewiseOscillator as SquareWave,
};

/// Exact flow of the underdamped `ẍ + c ẋ + k x = 0` over a time `tau`.
fn flow(c: f64, k: f64, x: State<2>, tau: f64) -> State<2> {
    Oscillator::free(c, k).flow(x, tau)
}

const OSC: Oscillator = Oscillator::free(0.3, 4.0);
const SQUARE: SquareWave = SquareWave {
    c: 0.3,
    k_hi: 9.0,
    k_lo: 4.0,
    period: 0.37,
    frac: 0.6,
};

fn x0() -> State<2> {
    State::<2>::new(1.0, 0.5)
}

fn max_abs(v: State<2>) -> f64 {
    v.iter().fold(0.0_f64, |m, a| m.max(a.abs()))
}

/// Least-squares slope of `log e` against `log h`.
fn fitted_order(hs: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|e| format!("{e:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn options(rtol: f64, atol: f64) -> DormandPrinceOptions {
    DormandPrinceOptions::new(Tolerances::new(rtol, atol).unwrap())
}

fn uniform_grid(t0: f64, t1: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            if i == n {
                t1
            } else {
                t0 + (t1 - t0) * i as f64 / n as f64
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// 1. RK4 order on the damped oscillator
// ---------------------------------------------------------------------------------------

#[test]
fn rk4_order_four_on_damped_oscillator() {
    let t1 = 10.0;
    let exact = flow(OSC.c, OSC.k, x0(), t1);
    let hs = [0.04, 0.02, 0.01, 0.005];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| {
            let path = Rk4::new(h).unwrap().solve(&OSC, 0.0, x0(), t1).unwrap();
            assert_eq!(*path.t.last().unwrap(), t1);
            assert_eq!(path.len(), (t1 / h).round() as usize + 1, "no sliver steps");
            max_abs(path.x[path.len() - 1] - exact)
        })
        .collect();
    let p = fitted_order(&hs, &errs);
    println!("RK4 oscillator: errors {}, order {p:.3}", sci(&errs));
    assert!((p - 4.0).abs() < 0.2, "order {p}");
}

// ---------------------------------------------------------------------------------------
// 2. Dormand–Prince meets its tolerance
// ---------------------------------------------------------------------------------------

/// Max over the grid of `|x − x_exact|_∞`, divided by `rtol · max |x_exact|_∞`.
fn scaled_error(xs: &[State<2>], exact: &[State<2>], rtol: f64) -> f64 {
    let amp = exact.iter().fold(0.0_f64, |m, e| m.max(max_abs(*e)));
    let err = xs
        .iter()
        .zip(exact)
        .fold(0.0_f64, |m, (x, e)| m.max(max_abs(x - e)));
    err / (rtol * amp)
}

#[test]
fn dopri_meets_tolerance_on_damped_oscillator() {
    let rtol = 1e-8;
    let grid = uniform_grid(0.0, 10.0, 1000);
    let dp = DormandPrince::new(&OSC, 0.0, x0(), 10.0, options(rtol, 1e-14)).unwrap();
    let xs = dp.dense_to_grid(&grid).unwrap();
    assert_eq!(xs.len(), grid.len());
    let exact: Vec<State<2>> = grid.iter().map(|&t| flow(OSC.c, OSC.k, x0(), t)).collect();
    let e = scaled_error(&xs, &exact, rtol);
    println!("DOPRI oscillator: max error / (rtol · amplitude) = {e:.3}");
    // Bound: the global error stays below 5 rtol times the amplitude of the solution.
    assert!(e < 5.0, "scaled error {e}");
    // And the tolerance is not met trivially by a huge number of steps.
    let dp = DormandPrince::new(&OSC, 0.0, x0(), 10.0, options(rtol, 1e-14)).unwrap();
    let path = dp.solve().unwrap();
    assert!(path.len() < 400, "{} steps", path.len());
}

// ---------------------------------------------------------------------------------------
// 3. Square-wave stiffness: landing on switches
// ---------------------------------------------------------------------------------------

fn square_errors(rk4_of: impl Fn(f64) -> Rk4, hs: &[f64], t1: f64) -> Vec<f64> {
    let exact = SQUARE.exact(x0(), t1);
    hs.iter()
        .map(|&h| {
            let path = rk4_of(h).solve(&SQUARE, 0.0, x0(), t1).unwrap();
            assert_eq!(*path.t.last().unwrap(), t1);
            max_abs(path.x[path.len() - 1] - exact)
        })
        .collect()
}

#[test]
fn rk4_square_wave_order_with_and_without_landing() {
    let t1 = 5.0;
    let hs = [0.03, 0.015, 0.0075, 0.00375];
    let landing = square_errors(|h| Rk4::new(h).unwrap(), &hs, t1);
    let p_land = fitted_order(&hs, &landing);
    // Blind stepping: each switch inside a step costs an O(h) error whose size depends on
    // where the switch falls in the step, so the errors scatter; fit over two decades.
    let hs_blind: Vec<f64> = (0..8).map(|j| 0.03 * 0.5_f64.powi(j)).collect();
    let blind = square_errors(
        |h| Rk4::new(h).unwrap().ignoring_discontinuities(),
        &hs_blind,
        t1,
    );
    let p_blind = fitted_order(&hs_blind, &blind);
    println!(
        "RK4 square wave, landing: {}, order {p_land:.3}",
        sci(&landing)
    );
    println!(
        "RK4 square wave, blind:   {}, order {p_blind:.3}",
        sci(&blind)
    );
    assert!((p_land - 4.0).abs() < 0.2, "landing order {p_land}");
    assert!(p_blind < 1.5, "blind order {p_blind}");
    for (l, b) in landing.iter().zip(&blind) {
        assert!(100.0 * l < *b, "landing {l} vs blind {b}");
    }
}

#[test]
fn rk4_steps_land_on_every_switch() {
    let t1 = 2.0;
    let path = Rk4::new(0.05)
        .unwrap()
        .solve(&SQUARE, 0.0, x0(), t1)
        .unwrap();
    let switches: Vec<f64> = SQUARE.discontinuities(0.0, t1).collect();
    assert_eq!(switches.len(), 10);
    for s in switches {
        assert!(path.t.contains(&s), "switch {s} not landed on");
    }
    // Steps never exceed h and never are slivers.
    for w in path.t.windows(2) {
        let dt = w[1] - w[0];
        assert!(dt <= 0.05 * (1.0 + 1e-12) && dt > 1e-10, "step {dt}");
    }
}

#[test]
fn dopri_meets_tolerance_on_square_wave() {
    let rtol = 1e-8;
    let t1 = 5.0;
    let grid = uniform_grid(0.0, t1, 500);
    let exact: Vec<State<2>> = grid.iter().map(|&t| SQUARE.exact(x0(), t)).collect();
    let dp = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-14)).unwrap();
    let xs = dp.dense_to_grid(&grid).unwrap();
    let e = scaled_error(&xs, &exact, rtol);
    println!("DOPRI square wave: max error / (rtol · amplitude) = {e:.3}");
    assert!(e < 5.0, "scaled error {e}");

    // Every switch is a step end, reported as a discontinuity.
    let mut dp = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-14)).unwrap();
    let mut landed = Vec::new();
    loop {
        match dp.step().unwrap() {
            StepOutcome::Discontinuity => landed.push(dp.t()),
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    let switches: Vec<f64> = SQUARE.discontinuities(0.0, t1).collect();
    assert_eq!(landed, switches);
    assert_eq!(dp.t(), t1);
}

// ---------------------------------------------------------------------------------------
// 4. Events on a backlash oscillator
// ---------------------------------------------------------------------------------------

const BACKLASH: Backlash = Backlash {
    c: 0.1,
    k: 1.0,
    b: 0.5,
    f0: 0.05,
    f1: 0.6,
    omega: 0.8,
};

/// Root of `dense(t)[0] − level` on `[lo, hi]` by plain bisection to 1e-15 relative.
fn bisect(dp: &DormandPrince<'_, Backlash, 2>, level: f64, mut lo: f64, mut hi: f64) -> f64 {
    let f = |t: f64| dp.dense(t).unwrap()[0] - level;
    let s_lo = f(lo).signum();
    assert!(f(lo) != 0.0);
    assert_eq!(f(hi).signum(), -s_lo, "located point is past the root");
    for _ in 0..200 {
        if hi - lo <= 1e-15 * hi.abs() {
            break;
        }
        let m = 0.5 * (lo + hi);
        if f(m).signum() == s_lo {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// Sign changes of `x[0] − level` along a fine RK4 path, linearly interpolated.
fn rk4_crossings(x0: State<2>, t1: f64, level: f64) -> Vec<f64> {
    let path = Rk4::new(1e-4)
        .unwrap()
        .solve(&BACKLASH, 0.0, x0, t1)
        .unwrap();
    let mut out = Vec::new();
    for i in 1..path.len() {
        let (a, b) = (path.x[i - 1][0] - level, path.x[i][0] - level);
        if (a < 0.0) != (b < 0.0) {
            let (ta, tb) = (path.t[i - 1], path.t[i]);
            out.push(ta + (tb - ta) * a / (a - b));
        }
    }
    out
}

fn check_backlash_events(x0: State<2>) {
    let t1 = 60.0;
    let b = BACKLASH.b;
    let [upper, lower] = Threshold::backlash(0, b);
    let mut dp = DormandPrince::new(&BACKLASH, 0.0, x0, t1, options(1e-10, 1e-12))
        .unwrap()
        .with_event(upper)
        .with_event(lower);
    let mut found: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut worst: f64 = 0.0;
    loop {
        match dp.step().unwrap() {
            StepOutcome::Event { index } => {
                let level = if index == 0 { b } else { -b };
                let te = dp.t();
                assert!((dp.state()[0] - level).abs() < 1e-12);
                let (ta, tv) = dp.last_step();
                assert_eq!(tv, te);
                let tb = bisect(&dp, level, ta, te);
                worst = worst.max((te - tb).abs() / te);
                found[index].push(te);
            }
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    println!(
        "backlash from {x0:?}: {} + {} crossings, worst |t_event − t_bisect|/t = {worst:.2e}",
        found[0].len(),
        found[1].len()
    );
    assert!(worst <= 1e-13, "event times off by {worst}");
    for (index, level) in [(0, b), (1, -b)] {
        let reference = rk4_crossings(x0, t1, level);
        assert!(reference.len() >= 10, "too few crossings to test");
        assert_eq!(found[index].len(), reference.len(), "level {level}");
        for (te, tr) in found[index].iter().zip(&reference) {
            assert!((te - tr).abs() < 1e-6, "event {te} vs RK4 {tr}");
        }
    }
}

#[test]
fn backlash_events_started_inside_gap() {
    check_backlash_events(State::<2>::new(0.0, 0.3));
}

#[test]
fn backlash_events_started_outside_gap() {
    check_backlash_events(State::<2>::new(1.5, 0.0));
}

/// The undamped, unforced backlash oscillator conserves `E = v²/2 + k G(x)`; its contacts
/// open and close at the event times. At rtol 1e-10 over 52 contact events, the energy
/// change of an event step stays below 1e-12 relative, and the total drift (the contact
/// phases' truncation) below 1e-8. The state at an event comes from a fresh step up to
/// it; taken from the dense output of the step that ran past the contact, as before,
/// an event step changed `E` by up to 7.9e-8 and the drift was 6.4e-8. Measured: 2.2e-16
/// per event step, 5.1e-9 in total.
#[test]
fn undamped_backlash_conserves_energy_across_contact_events() {
    let osc = Backlash {
        c: 0.0,
        k: 38.0,
        b: 0.46,
        f0: 0.0,
        f1: 0.0,
        omega: 1.0,
    };
    let energy = |x: &State<2>| {
        let g = x[0] - x[0].clamp(-osc.b, osc.b);
        0.5 * x[1] * x[1] + 0.5 * osc.k * g * g
    };
    let x0 = State::<2>::new(0.0054, 0.354);
    let e0 = energy(&x0);
    let [upper, lower] = Threshold::backlash(0, osc.b);
    let mut dp = DormandPrince::new(&osc, 0.0, x0, 80.0, options(1e-10, 1e-14))
        .unwrap()
        .with_event(upper)
        .with_event(lower);
    let (mut events, mut worst, mut worst_event) = (0, 0.0f64, 0.0f64);
    let mut previous = e0;
    loop {
        let outcome = dp.step().unwrap();
        let e = energy(dp.state());
        worst = worst.max((e - e0).abs() / e0);
        match outcome {
            StepOutcome::Event { .. } => {
                events += 1;
                worst_event = worst_event.max((e - previous).abs() / e0);
            }
            StepOutcome::Finished => break,
            _ => {}
        }
        previous = e;
    }
    println!(
        "undamped backlash: {events} contact events, max |ΔE|/E0 of an event step \
         {worst_event:.2e}, max |E − E0|/E0 = {worst:.2e}"
    );
    assert!(events >= 40, "{events} events");
    assert!(
        worst_event <= 1e-12,
        "energy change of an event step {worst_event}"
    );
    assert!(worst <= 1e-8, "energy drift {worst}");
}

/// With every contact an event, the forced, damped backlash oscillator converges in
/// proportion to the tolerance, at the tolerance's size: the error of the state at t = 60
/// (31 contact events) against an rtol 1e-13 run is at most 10 × rtol and falls at least
/// 4 times per decade of rtol from 1e-7 to 1e-10. Measured: 1.34e-7, 1.52e-8, 1.47e-9,
/// 1.48e-10 (1.3–1.5 × rtol). With the state at an event taken from the dense output of the
/// step that ran past the contact: 7.9e-6, 1.0e-6, 1.3e-7, 1.2e-8 (80–130 × rtol).
#[test]
fn backlash_with_contact_events_converges_with_the_tolerance() {
    let b = BACKLASH.b;
    let run = |rtol: f64| {
        let [upper, lower] = Threshold::backlash(0, b);
        let mut dp = DormandPrince::new(
            &BACKLASH,
            0.0,
            State::<2>::new(0.0, 0.3),
            60.0,
            options(rtol, 1e-15),
        )
        .unwrap()
        .with_event(upper)
        .with_event(lower);
        let mut events = 0;
        loop {
            match dp.step().unwrap() {
                StepOutcome::Event { .. } => events += 1,
                StepOutcome::Finished => break,
                _ => {}
            }
        }
        (*dp.state(), events)
    };
    let (reference, events) = run(1e-13);
    let errors: Vec<f64> = [1e-7, 1e-8, 1e-9, 1e-10]
        .iter()
        .map(|&rtol| (run(rtol).0 - reference).abs().max())
        .collect();
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
    println!("backlash, {events} events: error at t = 60 for rtol 1e-7..1e-10: {shown:?}");
    assert!(events >= 20, "{events} events");
    for (e, rtol) in errors.iter().zip([1e-7, 1e-8, 1e-9, 1e-10]) {
        assert!(*e <= 10.0 * rtol, "error {e} at rtol {rtol}");
    }
    for w in errors.windows(2) {
        assert!(w[0] >= 4.0 * w[1], "{errors:?}");
    }
}

/// RK4 lands its steps on the known discontinuities (times) but not on the contact points
/// `|x| = b`, where the vector field has a kink: a step across one has a local error of
/// order `h²`, so on an impacting orbit RK4's error does not fall as `h⁴`. The state at
/// t = 60 of the forced backlash oscillator from (0, 0.3) (31 contacts) against an
/// rtol 1e-13 Dormand–Prince run with contact events, for h = 0.02 … 0.00125: the error
/// falls irregularly (3.1e-5, 6.2e-6, 2.4e-6, 4.4e-7, 7.2e-8: orders 2.35, 1.34, 2.46,
/// 2.62 per halving, 2.13 fitted), while RK4 on the same oscillator without backlash (no
/// kink) keeps order 4 (3.94 fitted) and Dormand–Prince with contact events converges in
/// proportion to its tolerance (`backlash_with_contact_events_converges_with_the_tolerance`).
#[test]
fn rk4_order_drops_across_contact_kinks() {
    let b = BACKLASH.b;
    let x0 = State::<2>::new(0.0, 0.3);
    let t1 = 60.0;
    let reference = |sys: &Backlash| {
        let [upper, lower] = Threshold::backlash(0, b);
        let mut dp = DormandPrince::new(sys, 0.0, x0, t1, options(1e-13, 1e-15))
            .unwrap()
            .with_event(upper)
            .with_event(lower);
        while dp.step().unwrap() != StepOutcome::Finished {}
        *dp.state()
    };
    let hs = [0.02, 0.01, 0.005, 0.0025, 0.00125];
    let errors = |sys: &Backlash| -> Vec<f64> {
        let exact = reference(sys);
        hs.iter()
            .map(|&h| {
                let xs = Rk4::new(h)
                    .unwrap()
                    .solve_to_grid(sys, x0, &[0.0, t1])
                    .unwrap();
                max_abs(xs[1] - exact)
            })
            .collect()
    };
    let kinked = errors(&BACKLASH);
    let smooth = errors(&Backlash { b: 0.0, ..BACKLASH });
    let orders = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| (w[0] / w[1]).log2()).collect() };
    println!(
        "RK4 at t = 60, h = {hs:?}: with contacts {} (orders {:.2?}, fitted {:.2}); \
         without backlash {} (orders {:.2?}, fitted {:.2})",
        sci(&kinked),
        orders(&kinked),
        fitted_order(&hs, &kinked),
        sci(&smooth),
        orders(&smooth),
        fitted_order(&hs, &smooth)
    );
    // no kink: order 4
    assert!((fitted_order(&hs, &smooth) - 4.0).abs() < 0.3);
    // across kinks: convergent, but irregularly and far from order 4 (measured: fitted
    // 2.13, per halving 2.35, 1.34, 2.46, 2.62)
    assert!(kinked[hs.len() - 1] < kinked[0] / 100.0, "{kinked:?}");
    assert!(fitted_order(&hs, &kinked) < 3.0, "{kinked:?}");
    assert!(orders(&kinked).iter().any(|&o| o < 2.0), "{kinked:?}");
}

// ---------------------------------------------------------------------------------------
// 5. Terminal events and direction filters
// ---------------------------------------------------------------------------------------

/// Zeros of the exact oscillator solution from `x0()`: `ω t − φ = π/2 + nπ`.
fn oscillator_zeros(t1: f64) -> Vec<(f64, bool)> {
    let s = 0.5 * OSC.c;
    let w = (OSC.k - s * s).sqrt();
    let (a, b) = (x0()[0], (x0()[1] + s * x0()[0]) / w);
    let phi = b.atan2(a);
    let mut out = Vec::new();
    let mut n = -2.0;
    loop {
        let theta = core::f64::consts::FRAC_PI_2 + n * core::f64::consts::PI;
        let t = (theta + phi) / w;
        if t > t1 {
            break;
        }
        if t > 0.0 {
            // cos(θ) rises through zero at θ = 3π/2 + 2mπ, i.e. odd n.
            let rising = (n as i64).rem_euclid(2) == 1;
            out.push((t, rising));
        }
        n += 1.0;
    }
    out
}

#[test]
fn terminal_event_stops_integration() {
    let t1 = 20.0;
    let first_fall = oscillator_zeros(t1).into_iter().find(|z| !z.1).unwrap().0;
    let stop = EventFn {
        f: |_t: f64, x: &State<2>| x[0],
        direction: Direction::Falling,
        terminal: true,
    };
    let mut dp = DormandPrince::new(&OSC, 0.0, x0(), t1, options(1e-10, 1e-12))
        .unwrap()
        .with_event(stop);
    let outcome = loop {
        match dp.step().unwrap() {
            StepOutcome::Step => {}
            other => break other,
        }
    };
    assert_eq!(outcome, StepOutcome::Event { index: 0 });
    assert!(
        (dp.t() - first_fall).abs() < 1e-9,
        "{} vs {first_fall}",
        dp.t()
    );
    assert!(dp.is_finished());
    let t_stop = dp.t();
    assert_eq!(dp.step().unwrap(), StepOutcome::Finished);
    assert_eq!(dp.step().unwrap(), StepOutcome::Finished);
    assert_eq!(dp.t(), t_stop);

    let stop = EventFn {
        f: |_t: f64, x: &State<2>| x[0],
        direction: Direction::Falling,
        terminal: true,
    };
    let path = DormandPrince::new(&OSC, 0.0, x0(), t1, options(1e-10, 1e-12))
        .unwrap()
        .with_event(stop)
        .solve()
        .unwrap();
    assert_eq!(*path.t.last().unwrap(), t_stop);
}

fn zero_events(direction: Direction) -> Vec<f64> {
    let t1 = 20.0;
    let ev = Threshold {
        index: 0,
        level: 0.0,
        direction,
    };
    let mut dp = DormandPrince::new(&OSC, 0.0, x0(), t1, options(1e-10, 1e-12))
        .unwrap()
        .with_event(ev);
    let mut out = Vec::new();
    loop {
        match dp.step().unwrap() {
            StepOutcome::Event { index: 0 } => {
                let v = dp.state()[1];
                match direction {
                    Direction::Rising => assert!(v > 0.0),
                    Direction::Falling => assert!(v < 0.0),
                    Direction::Either => {}
                }
                out.push(dp.t());
            }
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    out
}

#[test]
fn direction_filters() {
    let zeros = oscillator_zeros(20.0);
    for direction in [Direction::Rising, Direction::Falling, Direction::Either] {
        let expected: Vec<f64> = zeros
            .iter()
            .filter(|z| match direction {
                Direction::Rising => z.1,
                Direction::Falling => !z.1,
                Direction::Either => true,
            })
            .map(|z| z.0)
            .collect();
        let found = zero_events(direction);
        assert!(expected.len() >= 5);
        assert_eq!(found.len(), expected.len(), "{direction:?}");
        for (f, e) in found.iter().zip(&expected) {
            assert!((f - e).abs() < 1e-8, "{direction:?}: {f} vs {e}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// 6. Bad input
// ---------------------------------------------------------------------------------------

fn special() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        proptest::num::f64::ANY,
    ]
}

fn expected_positive(name: &'static str, v: f64) -> Option<Error> {
    if !v.is_finite() {
        Some(Error::Config(ConfigError::NotFinite { name, value: v }))
    } else if v <= 0.0 {
        Some(Error::Config(ConfigError::NotPositive { name, value: v }))
    } else {
        None
    }
}

/// Errors compare by `Debug` text so that NaN payloads compare equal.
fn same(a: &Error, b: &Error) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

proptest! {
    #![proptest_config(common::prop_config(256))]
    #[test]
    fn rk4_new_rejects_bad_steps(h in special()) {
        match (Rk4::new(h), expected_positive("step", h)) {
            (Ok(r), None) => prop_assert_eq!(r.step_size(), h),
            (Err(e), Some(x)) => prop_assert!(same(&e, &x), "{:?} vs {:?}", e, x),
            (got, want) => prop_assert!(false, "{:?} vs {:?}", got, want),
        }
    }

    #[test]
    fn tolerances_new_rejects_bad_values(rtol in special(), atol in special()) {
        let want = expected_positive("rtol", rtol).or(if !atol.is_finite() {
            Some(Error::Config(ConfigError::NotFinite { name: "atol", value: atol }))
        } else if atol < 0.0 {
            Some(Error::Config(ConfigError::Negative { name: "atol", value: atol }))
        } else {
            None
        });
        match (Tolerances::new(rtol, atol), want) {
            (Ok(t), None) => prop_assert!(t.rtol() == rtol && t.atol() == atol),
            (Err(e), Some(x)) => prop_assert!(same(&e, &x), "{:?} vs {:?}", e, x),
            (got, want) => prop_assert!(false, "{:?} vs {:?}", got, want),
        }
    }

    #[test]
    fn dopri_new_rejects_bad_interval_and_state(
        t0 in special(), t1 in special(), x in special(),
    ) {
        let got = DormandPrince::new(&OSC, t0, State::<2>::new(1.0, x), t1, options(1e-6, 1e-9));
        let want = if !t0.is_finite() {
            Some(Error::Config(ConfigError::NotFinite { name: "start", value: t0 }))
        } else if !t1.is_finite() {
            Some(Error::Config(ConfigError::NotFinite { name: "end", value: t1 }))
        } else if !(t1 > t0) {
            Some(Error::Config(ConfigError::EmptyInterval { start: t0, end: t1 }))
        } else if !x.is_finite() {
            Some(Error::Config(ConfigError::NotFinite { name: "x0", value: x }))
        } else {
            None
        };
        match (got, want) {
            (Ok(_), None) => {}
            // A finite but huge state may overflow the drift: reported, not a panic.
            (Err(Error::Run(RunError::NonFiniteState { time })), None) => prop_assert_eq!(time, t0),
            (Err(e), Some(w)) => prop_assert!(same(&e, &w), "{:?} vs {:?}", e, w),
            (got, want) => prop_assert!(false, "{:?} vs {:?}", got, want),
        }
    }

    #[test]
    fn rk4_solve_rejects_bad_input(t1 in special(), x in special(), h in 1e-2..2.0f64) {
        let rk4 = Rk4::new(h).unwrap();
        // Long (valid) horizons are not run.
        let t1_run = if t1.is_finite() && t1 > 20.0 { h } else { t1 };
        let got = rk4.solve(&OSC, 0.0, State::<2>::new(x, 0.0), t1_run);
        let t1 = t1_run;
        if !t1.is_finite() {
            let ok = matches!(got, Err(Error::Config(ConfigError::NotFinite { name: "end", .. })));
            prop_assert!(ok);
        } else if !(t1 > 0.0) {
            let ok = matches!(got, Err(Error::Config(ConfigError::EmptyInterval { .. })));
            prop_assert!(ok);
        } else if !x.is_finite() {
            let ok = matches!(got, Err(Error::Config(ConfigError::NotFinite { name: "x0", .. })));
            prop_assert!(ok);
        } else if h > t1 {
            let ok = matches!(got, Err(Error::Config(ConfigError::StepLargerThanHorizon { step, horizon, .. })) if step == h && horizon == t1);
            prop_assert!(ok);
        } else {
            // Valid input succeeds or reports an overflow of a huge state.
            let ok = matches!(got, Ok(_) | Err(Error::Run(RunError::NonFiniteState { .. })));
            prop_assert!(ok);
        }
    }

    #[test]
    fn solve_to_grid_rejects_bad_grids(
        mut grid in proptest::collection::vec(special(), 0..6),
    ) {
        // Keep finite grids inside the horizon [0, 1] so that only the grid rules matter.
        for g in grid.iter_mut() {
            if g.is_finite() {
                *g = g.abs().fract();
            }
        }
        // The first offending element (in order) decides the error.
        let mut want = if grid.is_empty() { Some("TooFew") } else { None };
        for (i, g) in grid.iter().enumerate() {
            if !g.is_finite() {
                want = Some("NotFinite");
                break;
            }
            if i > 0 && !(*g > grid[i - 1]) {
                want = Some("NotIncreasing");
                break;
            }
        }
        let dp = DormandPrince::new(&OSC, 0.0, x0(), 1.0, options(1e-6, 1e-9)).unwrap();
        let got_dp = dp.dense_to_grid(&grid);
        let got_rk = Rk4::new(1e-3).unwrap().solve_to_grid(&OSC, x0(), &grid);
        let first_bad = |g: &[f64]| g.iter().position(|v| !v.is_finite());
        for got in [got_dp.map(|v| v.len()), got_rk.map(|v| v.len())] {
            match (got, want) {
                (Ok(n), None) => prop_assert_eq!(n, grid.len()),
                (Err(Error::Config(ConfigError::TooFew { name: "grid", value: 0, min: 1 })), Some("TooFew")) => {}
                (Err(Error::Config(ConfigError::NotFinite { name: "grid", value })), Some("NotFinite")) => {
                    let i = first_bad(&grid).unwrap();
                    let ok = same(
                        &Error::Config(ConfigError::NotFinite { name: "grid", value }),
                        &Error::Config(ConfigError::NotFinite { name: "grid", value: grid[i] }),
                    );
                    prop_assert!(ok);
                }
                (Err(Error::Config(ConfigError::NotIncreasing { name: "grid", index, value })), Some("NotIncreasing")) => {
                    prop_assert!(!(grid[index] > grid[index - 1]) && value == grid[index]);
                }
                // RK4 with a grid span shorter than its step.
                (Err(Error::Config(ConfigError::StepLargerThanHorizon { .. })), None) => {
                    prop_assert!(grid[grid.len() - 1] - grid[0] < 1e-3);
                }
                // Dormand–Prince only accepts grids from its current time on.
                (Err(Error::Config(ConfigError::TimeOutOfRange { .. })), None) => {}
                (got, want) => prop_assert!(false, "{:?} vs {:?}", got, want),
            }
        }
    }
}

#[test]
fn dopri_grid_outside_horizon() {
    for bad in [-0.1_f64, 1.5] {
        let dp = DormandPrince::new(&OSC, 0.0, x0(), 1.0, options(1e-6, 1e-9)).unwrap();
        let got = dp.dense_to_grid(&[bad.min(0.5), bad.max(0.5)]);
        assert!(
            matches!(got, Err(Error::Config(ConfigError::TimeOutOfRange { time, start: 0.0, end: 1.0 })) if time == bad),
            "{got:?}"
        );
    }
}

#[test]
fn dense_outside_last_step_is_an_error() {
    let mut dp = DormandPrince::new(&OSC, 0.0, x0(), 10.0, options(1e-6, 1e-9)).unwrap();
    assert_eq!(dp.dense(0.0).unwrap(), x0());
    assert!(matches!(
        dp.dense(0.1),
        Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
    ));
    dp.step().unwrap();
    dp.step().unwrap();
    let (a, b) = dp.last_step();
    assert!(a > 0.0 && b == dp.t());
    assert_eq!(dp.dense(b).unwrap(), *dp.state());
    assert!(dp.dense(0.5 * (a + b)).is_ok());
    for t in [0.0, a * 0.999, b * 1.001, f64::NAN] {
        assert!(
            matches!(
                dp.dense(t),
                Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
            ),
            "{t}"
        );
    }
}

#[test]
fn bad_options_are_rejected() {
    let tol = Tolerances::new(1e-6, 1e-9).unwrap();
    let cases = [
        (
            DormandPrinceOptions {
                initial_step: Some(-1.0),
                ..DormandPrinceOptions::new(tol)
            },
            "initial_step",
        ),
        (
            DormandPrinceOptions {
                max_step: 0.0,
                ..DormandPrinceOptions::new(tol)
            },
            "max_step",
        ),
        (
            DormandPrinceOptions {
                max_step: f64::NAN,
                ..DormandPrinceOptions::new(tol)
            },
            "max_step",
        ),
        (
            DormandPrinceOptions {
                max_steps: 0,
                ..DormandPrinceOptions::new(tol)
            },
            "max_steps",
        ),
    ];
    for (opt, name) in cases {
        let err = DormandPrince::new(&OSC, 0.0, x0(), 1.0, opt).unwrap_err();
        assert!(format!("{err:?}").contains(name), "{err:?}");
    }
    // A step budget that is too small is reported with the time reached.
    let opt = DormandPrinceOptions {
        max_steps: 5,
        ..DormandPrinceOptions::new(tol)
    };
    let err = DormandPrince::new(&OSC, 0.0, x0(), 100.0, opt)
        .unwrap()
        .solve()
        .unwrap_err();
    assert!(
        matches!(err, Error::Run(RunError::TooManySteps { max_steps: 5, time }) if time > 0.0 && time < 100.0)
    );
}

#[test]
fn non_finite_drift_is_reported_with_its_time() {
    let sys = GoesNan { t_bad: 1.0 };
    let h = 0.01;
    let err = Rk4::new(h)
        .unwrap()
        .solve(&sys, 0.0, x0(), 2.0)
        .unwrap_err();
    match err {
        Error::Run(RunError::NonFiniteState { time }) => {
            assert!(time > 1.0 && time <= 1.0 + h + 1e-12, "{time}")
        }
        e => panic!("{e:?}"),
    }
    let err = DormandPrince::new(&sys, 0.0, x0(), 2.0, options(1e-8, 1e-10))
        .unwrap()
        .solve()
        .unwrap_err();
    match err {
        Error::Run(RunError::NonFiniteState { time }) => {
            assert!(time > 1.0 && time < 1.0 + 1e-6, "{time}")
        }
        e => panic!("{e:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// 7. Grids
// ---------------------------------------------------------------------------------------

#[test]
fn dopri_grid_matches_solve() {
    let rtol = 1e-9;
    let t1 = 5.0;
    let path = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-13))
        .unwrap()
        .solve()
        .unwrap();
    // At the step ends the grid values are the step states themselves.
    let xs = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-13))
        .unwrap()
        .dense_to_grid(&path.t)
        .unwrap();
    assert_eq!(xs, path.x);
    // Between step ends: the dense output agrees with the exact solution to the tolerance,
    // and with the interpolant of the `solve()` steps around it.
    let grid = uniform_grid(0.0, t1, 777);
    let xs = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-13))
        .unwrap()
        .dense_to_grid(&grid)
        .unwrap();
    let exact: Vec<State<2>> = grid.iter().map(|&t| SQUARE.exact(x0(), t)).collect();
    let e = scaled_error(&xs, &exact, rtol);
    println!("DOPRI dense output on square wave: error / (rtol · amplitude) = {e:.3}");
    assert!(e < 5.0, "{e}");
    // Grid not starting at t0 is fine: only the requested times are returned.
    let xs2 = DormandPrince::new(&SQUARE, 0.0, x0(), t1, options(rtol, 1e-13))
        .unwrap()
        .dense_to_grid(&grid[100..])
        .unwrap();
    assert_eq!(xs2.as_slice(), &xs[100..]);
}

#[test]
fn rk4_grid_lands_exactly_on_grid_times() {
    // RK4 is exact for ẋ1 = t³, so any miss of a grid time shows directly.
    let grid: Vec<f64> = (0..40)
        .map(|i| 0.3 + 0.0731 * i as f64 + 1e-3 * ((i * i) % 7) as f64)
        .collect();
    let t0 = grid[0];
    let x0 = State::<2>::new(t0, t0.powi(4) / 4.0);
    let xs = Rk4::new(0.02)
        .unwrap()
        .solve_to_grid(&Cubic, x0, &grid)
        .unwrap();
    assert_eq!(xs.len(), grid.len());
    for (x, &t) in xs.iter().zip(&grid) {
        assert!((x[0] - t).abs() < 1e-14, "{} vs {t}", x[0]);
        assert!(
            (x[1] - t.powi(4) / 4.0).abs() < 1e-13,
            "{} vs {}",
            x[1],
            t.powi(4) / 4.0
        );
    }
    // A one-point grid returns the initial state.
    assert_eq!(
        Rk4::new(0.02)
            .unwrap()
            .solve_to_grid(&Cubic, x0, &[t0])
            .unwrap(),
        vec![x0]
    );
}

#[test]
fn rk4_grid_agrees_with_solve() {
    // Grid = multiples of h: identical steps, identical values.
    let h = 0.01;
    let path = Rk4::new(h).unwrap().solve(&SQUARE, 0.0, x0(), 1.0).unwrap();
    let xs = Rk4::new(h)
        .unwrap()
        .solve_to_grid(&SQUARE, x0(), &path.t)
        .unwrap();
    assert!(path.len() > 100, "{} samples", path.len());
    assert_eq!((xs.len(), path.x.len()), (path.t.len(), path.t.len()));
    for (a, b) in xs.iter().zip(&path.x) {
        assert!(max_abs(a - b) < 1e-15, "{a:?} vs {b:?}");
    }
    // A coarse grid: values agree with the exact solution to RK4 accuracy.
    let grid = uniform_grid(0.0, 5.0, 23);
    let xs = Rk4::new(h)
        .unwrap()
        .solve_to_grid(&SQUARE, x0(), &grid)
        .unwrap();
    assert_eq!(xs.len(), grid.len());
    for (x, &t) in xs.iter().zip(&grid) {
        assert!(max_abs(x - SQUARE.exact(x0(), t)) < 1e-7, "t = {t}");
    }
}

// ---------------------------------------------------------------------------------------
// The stepping contract: one trait, backward flows, the clock, output grids
// ---------------------------------------------------------------------------------------

mod contract {
    use super::*;
    use geardyn::integrate::{illinois_root, observe, Clock, Observer, TimeGrid};

    fn square_wave() -> SquareWave {
        SquareWave {
            c: 0.1,
            k_hi: 4.0,
            k_lo: 1.0,
            period: 0.37,
            frac: 0.5,
        }
    }

    #[test]
    fn rk4_solve_is_the_stepper_bit_for_bit() {
        let sys = square_wave();
        let x0 = State::<2>::new(1.0, 0.0);
        let rk4 = Rk4::new(0.01).unwrap();
        let solved = rk4.solve(&sys, 0.0, x0, 3.0).unwrap();
        let stepped = rk4.stepper(&sys, 0.0, x0, 3.0).unwrap().solve().unwrap();
        assert_eq!(solved, stepped);
        let grid = [0.0, 0.123, 0.5, 1.7, 3.0];
        let on_grid = rk4.solve_to_grid(&sys, x0, &grid).unwrap();
        let via_trait = Stepper::solve_to_grid(rk4.stepper(&sys, 0.0, x0, 3.0).unwrap(), &grid);
        assert_eq!(on_grid, via_trait.unwrap());
    }

    /// Backward RK4 lands on every switch of `[0, 3]` and has order 4 against the exact
    /// flow chained between the switches.
    #[test]
    fn rk4_runs_backward_with_order_four_across_switches() {
        let sys = square_wave();
        let x0 = State::<2>::new(1.0, 0.0);
        let x3 = sys.exact(x0, 3.0);
        let switches: Vec<f64> = sys.discontinuities(0.0, 3.0).collect();
        let mut errors = Vec::new();
        for h in [0.02, 0.01] {
            let mut run = Rk4::new(h).unwrap().stepper(&sys, 3.0, x3, 0.0).unwrap();
            let mut landed = Vec::new();
            loop {
                match run.step().unwrap() {
                    StepOutcome::Discontinuity => landed.push(run.t()),
                    StepOutcome::Finished => break,
                    _ => {}
                }
            }
            assert_eq!(run.t(), 0.0);
            // t = 0 is a switch too: the last step lands on it as a discontinuity
            assert_eq!(landed.pop(), Some(0.0));
            landed.reverse();
            assert_eq!(landed.len(), switches.len());
            for (a, b) in landed.iter().zip(&switches) {
                assert!((a - b).abs() <= 1e-13, "{a} vs {b}");
            }
            errors.push((run.state() - x0).amax());
        }
        let order = (errors[0] / errors[1]).log2();
        assert!(errors[1] < 1e-8, "{errors:?}");
        assert!((order - 4.0).abs() < 0.3, "order {order} ({errors:?})");
    }

    #[test]
    fn the_clock_runs_backward_over_the_switches() {
        let sys = square_wave();
        let mut clock = Clock::new(&sys, 1.0, 0.0, 1e-12, 100).unwrap();
        let mut seen = Vec::new();
        while clock.next().is_finite() {
            let d = clock.next();
            seen.push(d);
            clock.landed(&sys, d, 1e-12);
            assert!(clock.at_start());
        }
        let forward: Vec<f64> = sys.discontinuities(0.0, 1.0).collect();
        seen.reverse();
        // the end of the run, t = 0, is a switch and is seen too
        assert_eq!(seen[0], 0.0);
        assert_eq!(seen[1..], forward[..]);
        // a start on a switch is reported as such, both ways
        let on = forward[0];
        assert!(Clock::new(&sys, on, 0.0, 1e-12, 100).unwrap().at_start());
        assert!(Clock::new(&sys, on, 2.0, 1e-12, 100).unwrap().at_start());
        assert!(matches!(
            Clock::new(&sys, 3.0, 0.0, 1e-12, 2),
            Err(Error::Run(RunError::TooManySteps { max_steps: 2, .. }))
        ));
    }

    /// A state reset at `t = 1` (velocity reversed) is a fresh start for Dormand–Prince:
    /// the run continues on the exact flow from the new state.
    #[test]
    fn dormand_prince_restarts_after_state_mut() {
        let sys = Oscillator::free(0.2, 4.0);
        let x0 = State::<2>::new(1.0, 0.0);
        let options = DormandPrinceOptions::new(Tolerances::new(1e-11, 1e-13).unwrap());
        let mut dp = DormandPrince::new(&sys, 0.0, x0, 2.0, options).unwrap();
        dp.advance_to(1.0).unwrap();
        assert_eq!(dp.t(), 1.0);
        let x1 = flow(0.2, 4.0, x0, 1.0);
        assert!((dp.state() - x1).amax() < 1e-9);
        let reset = State::<2>::new(dp.state()[0], -dp.state()[1]);
        *dp.state_mut() = reset;
        assert!(dp.dense(0.5).is_err());
        assert_eq!(dp.dense(1.0).unwrap(), reset);
        while dp.step().unwrap() != StepOutcome::Finished {}
        let want = flow(0.2, 4.0, reset, 1.0);
        assert!(
            (dp.state() - want).amax() < 1e-9,
            "{}",
            (dp.state() - want).amax()
        );
    }

    #[test]
    fn the_stop_time_moves() {
        let sys = Oscillator::free(0.0, 1.0);
        let x0 = State::<2>::new(1.0, 0.0);
        let rk4 = Rk4::new(0.01).unwrap();
        let mut run = rk4.stepper(&sys, 0.0, x0, 1.0).unwrap();
        while run.step().unwrap() != StepOutcome::Finished {}
        run.set_stop_time(2.0).unwrap();
        assert!(!run.is_finished());
        while run.step().unwrap() != StepOutcome::Finished {}
        assert_eq!(run.t(), 2.0);
        assert!((run.state()[0] - 2.0_f64.cos()).abs() < 1e-9);
        assert!(matches!(
            run.set_stop_time(1.0),
            Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
        ));
        assert!(matches!(
            run.advance_to(f64::NAN),
            Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
        ));
        let sde = Rk4::new(0.5).unwrap().stepper(&sys, 0.0, x0, 0.25);
        assert!(matches!(
            sde,
            Err(Error::Config(ConfigError::StepLargerThanHorizon { .. }))
        ));
        assert!(matches!(
            rk4.stepper(&sys, 1.0, x0, 1.0),
            Err(Error::Config(ConfigError::EmptyInterval { .. }))
        ));
    }

    /// An RK4 run of the tangent vector follows the exact linearised flow (a linear system
    /// is its own variational equation).
    #[test]
    fn rk4_follows_the_tangent_flow() {
        let sys = Oscillator::free(0.2, 4.0);
        let x0 = State::<2>::new(1.0, 0.0);
        let v0 = State::<2>::new(0.0, 1.0);
        let mut run = Rk4::new(0.001)
            .unwrap()
            .stepper(&sys, 0.0, x0, 2.0)
            .unwrap()
            .with_tangent(v0)
            .unwrap();
        run.advance_to(2.0).unwrap();
        let want = flow(0.2, 4.0, v0, 2.0);
        assert!((run.tangent().unwrap() - want).amax() < 1e-9);
        assert!((run.state() - flow(0.2, 4.0, x0, 2.0)).amax() < 1e-11);
    }

    #[test]
    fn time_grid_is_the_one_contract() {
        let g = TimeGrid::uniform(0.0, 1.0, 10).unwrap();
        assert_eq!(g.len(), 11);
        assert_eq!(g.end(), 1.0);
        assert_eq!(g.index_of(0.5), Some(5));
        assert_eq!(g.index_of(f64::NAN), None);
        assert_eq!(g.iter().count(), 11);
        assert!(TimeGrid::new(&[0.0]).is_ok());
        assert!(matches!(
            TimeGrid::new(&[]),
            Err(Error::Config(ConfigError::TooFew { name: "grid", .. }))
        ));
        assert!(matches!(
            TimeGrid::new(&[0.0, 0.0]),
            Err(Error::Config(ConfigError::NotIncreasing { index: 1, .. }))
        ));
        assert!(matches!(
            TimeGrid::new(&[0.0, f64::INFINITY]),
            Err(Error::Config(ConfigError::NotFinite { name: "grid", .. }))
        ));
        assert!(TimeGrid::uniform(0.0, 1.0, 0).is_err());
        // every solver takes it
        let sys = Oscillator::free(0.0, 1.0);
        let xs = Rk4::new(0.01)
            .unwrap()
            .solve_to_grid(&sys, State::<2>::new(1.0, 0.0), &g)
            .unwrap();
        assert!((xs[10][0] - 1.0_f64.cos()).abs() < 1e-9);
    }

    #[test]
    fn illinois_root_is_public_and_checked() {
        let g = |t: f64| t.cos();
        let r = illinois_root((1.0, g(1.0)), (2.0, g(2.0)), g).unwrap();
        assert!((r - std::f64::consts::FRAC_PI_2).abs() <= 4e-15);
        assert!(g(r) < 0.0);
        assert!(illinois_root((2.0, g(2.0)), (1.0, g(1.0)), g).is_none());
        assert!(illinois_root((1.0, f64::NAN), (2.0, g(2.0)), g).is_none());
    }

    #[test]
    fn observers_see_every_step() {
        struct Count(usize, usize);
        impl Observer<2> for Count {
            fn start(&mut self, _t: f64, _x: &State<2>) {
                self.0 += 1;
            }
            fn step(&mut self, _: f64, _: &State<2>, _: f64, _: &State<2>, _: StepOutcome) {
                self.1 += 1;
            }
        }
        let sys = square_wave();
        let x0 = State::<2>::new(1.0, 0.0);
        let rk4 = Rk4::new(0.01).unwrap();
        let n = rk4.solve(&sys, 0.0, x0, 3.0).unwrap().len();
        let mut pair = (Count(0, 0), Count(0, 0));
        observe(&mut rk4.stepper(&sys, 0.0, x0, 3.0).unwrap(), &mut pair).unwrap();
        assert_eq!((pair.0 .0, pair.0 .1), (1, n - 1));
        assert_eq!((pair.1 .0, pair.1 .1), (1, n - 1));
    }
}
