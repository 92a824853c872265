use super::*;

/// `ẋ = (−1)^⌊t⌋`: a drift that switches at every integer time.
#[derive(Debug)]
struct Alternating;

impl System<1> for Alternating {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
        out[0] = if t.floor().rem_euclid(2.0) == 0.0 {
            1.0
        } else {
            -1.0
        };
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        Some(t.floor() + 1.0)
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

/// `∫ (−1)^⌊s⌋ ds` from 0 to `t`.
fn primitive(t: f64) -> f64 {
    let n = t.floor();
    let whole = if n.rem_euclid(2.0) == 0.0 { 0.0 } else { 1.0 };
    let sign = if n.rem_euclid(2.0) == 0.0 { 1.0 } else { -1.0 };
    whole + sign * (t - n)
}

#[test]
fn equal_steps_cross_each_piece_in_equal_steps_backward() {
    // Pieces [2.7, 2], [2, 1], [1, 0.2] at h = 0.3: 3, 4 and 3 equal steps.
    let rk4 = Rk4::new(0.3).unwrap().equal_steps();
    let x0 = State::<1>::new(primitive(2.7));
    let mut run = rk4.stepper(&Alternating, 2.7, x0, 0.2).unwrap();
    let mut ends = vec![run.t()];
    let mut landings = 0;
    while let outcome @ (StepOutcome::Step | StepOutcome::Discontinuity) = run.step().unwrap() {
        ends.push(run.t());
        let stages = run.stages().unwrap();
        assert!(stages.h < 0.0 && stages.t[0] <= ends[ends.len() - 2]);
        if outcome == StepOutcome::Discontinuity {
            landings += 1;
        }
    }
    assert_eq!((ends.len() - 1, landings), (10, 2));
    assert_eq!(run.steps(), 10);
    for (piece, (a, b, n)) in
        [(0, 3), (3, 7), (7, 10)]
            .iter()
            .zip([(2.7, 2.0, 3.0), (2.0, 1.0, 4.0), (1.0, 0.2, 3.0)])
    {
        assert_eq!(ends[piece.0], a);
        assert_eq!(ends[piece.1], b);
        for i in piece.0..piece.1 {
            let len = ends[i + 1] - ends[i];
            assert!((len - (b - a) / n).abs() < 1e-15, "{i}: {len}");
        }
    }
    // The drift is constant on every piece: RK4 is exact there.
    assert!((run.state()[0] - primitive(0.2)).abs() < 1e-14);
}

#[test]
fn equal_steps_follow_advance_to_and_a_moved_stop_time() {
    let rk4 = Rk4::new(0.25).unwrap().equal_steps();
    let mut run = rk4
        .stepper(&Alternating, 0.1, State::<1>::zeros(), 0.9)
        .unwrap();
    run.advance_to(0.5).unwrap(); // [0.1, 0.5]: 2 steps of 0.2
    assert_eq!((run.t(), run.steps()), (0.5, 2));
    run.step().unwrap(); // [0.5, 0.9]: 2 steps of 0.2
    assert!((run.t() - 0.7).abs() < 1e-15);
    run.set_stop_time(1.6).unwrap(); // [0.7, 1]: 2 steps, [1, 1.6]: 3 steps
    while run.step().unwrap() != StepOutcome::Finished {}
    assert_eq!((run.t(), run.steps()), (1.6, 8));
    assert!((run.state()[0] - (primitive(1.6) - primitive(0.1))).abs() < 1e-14);
}

#[test]
fn nominal_steps_end_on_the_anchor_grid() {
    let rk4 = Rk4::new(0.3).unwrap();
    let path = rk4
        .stepper(&Alternating, 0.0, State::<1>::zeros(), 1.0)
        .unwrap()
        .solve()
        .unwrap();
    assert_eq!(path.t, vec![0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
}
