//! The deterministic flow of a drift by RK4, forward or backward in time, landing on
//! the discontinuities: the characteristics of path integration and the mean of the
//! Gaussian solution.

use crate::system::{State, System};

/// Integrate the deterministic drift from `(t_from, x)` to `t_to` (either direction) by
/// RK4 with steps no longer than `max_h`, cutting at the discontinuities listed in
/// `switches` (increasing, inside the interval); stages are evaluated a few ulp inside each
/// smooth piece.
pub(crate) fn flow<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    x: State<2>,
    max_h: f64,
    switches: &[f64],
) -> State<2> {
    flow_with(sys, t_from, t_to, x, max_h, switches, |_, _, _, _, _| {})
}

/// As [`flow`], and `∫_{t_from}^{t_to} g(s, x(s)) ds` (signed) along the path, by Simpson's
/// rule on every RK4 step (the mid state is the one of the third stage); `g` is evaluated
/// at times inside the piece, like the stages.
pub(crate) fn flow_traced<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    x: State<2>,
    max_h: f64,
    switches: &[f64],
    g: impl Fn(f64, &State<2>) -> f64,
) -> (State<2>, f64) {
    let mut total = 0.0;
    let y = flow_with(sys, t_from, t_to, x, max_h, switches, |t, h, a, m, b| {
        total += h / 6.0 * (g(t[0], a) + 4.0 * g(t[1], m) + g(t[2], b));
    });
    (y, total)
}

fn flow_with<S: System<2>>(
    sys: &S,
    t_from: f64,
    t_to: f64,
    mut x: State<2>,
    max_h: f64,
    switches: &[f64],
    mut trace: impl FnMut([f64; 3], f64, &State<2>, &State<2>, &State<2>),
) -> State<2> {
    let forward = t_to >= t_from;
    let n = switches.len();
    let mut a = t_from;
    for j in 0..=n {
        let b = if j == n {
            t_to
        } else if forward {
            switches[j]
        } else {
            switches[n - 1 - j]
        };
        x = rk4_piece(sys, a, b, x, max_h, &mut trace);
        a = b;
    }
    x
}

fn rk4_piece<S: System<2>>(
    sys: &S,
    a: f64,
    b: f64,
    mut x: State<2>,
    max_h: f64,
    trace: &mut impl FnMut([f64; 3], f64, &State<2>, &State<2>, &State<2>),
) -> State<2> {
    let span = b - a;
    if span == 0.0 {
        return x;
    }
    let steps = (span.abs() / max_h).ceil().max(1.0);
    let h = span / steps;
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let nudge =
        (8.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(span.abs())).min(0.25 * span.abs());
    let clampt = |t: f64| t.clamp(lo + nudge, hi - nudge);
    let mut k1 = State::<2>::zeros();
    let mut k2 = State::<2>::zeros();
    let mut k3 = State::<2>::zeros();
    let mut k4 = State::<2>::zeros();
    for i in 0..steps as usize {
        let t = a + i as f64 * h;
        let (t0, tm, t1) = (clampt(t), clampt(t + 0.5 * h), clampt(t + h));
        sys.drift_into(t0, &x, &mut k1);
        sys.drift_into(tm, &(x + k1 * (0.5 * h)), &mut k2);
        let mid = x + k2 * (0.5 * h);
        sys.drift_into(tm, &mid, &mut k3);
        sys.drift_into(t1, &(x + k3 * h), &mut k4);
        let next = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        trace([t0, tm, t1], h, &x, &mid, &next);
        x = next;
    }
    x
}
