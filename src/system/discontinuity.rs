//! Combinators for the known discontinuity times a system reports
//! ([`super::System::next_discontinuity`]).

/// The earliest of two optional discontinuity times: what a composition reports when each
/// of its parts may jump ([`super::System::next_discontinuity`] of a model is the earliest of
/// its stiffness switches, friction jumps and load jumps).
///
/// `None` stands for "no further discontinuity", so it never wins over a time. Nest the
/// calls for more than two parts.
///
/// ```
/// use geardyn::system::earliest;
///
/// assert_eq!(earliest(Some(2.0), Some(1.5)), Some(1.5));
/// assert_eq!(earliest(None, Some(1.5)), Some(1.5));
/// assert_eq!(earliest(Some(2.0), None), Some(2.0));
/// assert_eq!(earliest(None, None), None);
/// // three parts: a stiffness switch, a load jump and a smooth part
/// assert_eq!(earliest(earliest(Some(0.3), Some(0.2)), None), Some(0.2));
/// ```
#[inline]
pub fn earliest(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// `candidate` if it lies strictly after `t`, else the next representable time after `t`
/// (guards the rounding of an angle-to-time conversion, so that a reported
/// discontinuity always lies strictly after `t`).
#[inline]
pub(crate) fn next_after(t: f64, candidate: f64) -> f64 {
    if candidate > t {
        candidate
    } else {
        let up = f64::from_bits(t.abs().to_bits() + 1) - t.abs();
        t + up.max(f64::MIN_POSITIVE)
    }
}
