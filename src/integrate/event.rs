//! Events located by the adaptive integrator on its dense output.
use crate::system::State;

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either.
    Either,
}

/// A scalar event function `e(t, x)` whose roots the integrator locates.
pub trait Event<const N: usize>: core::fmt::Debug {
    /// The event function.
    fn value(&self, t: f64, x: &State<N>) -> f64;
    /// Which crossings count (default: either).
    fn direction(&self) -> Direction {
        Direction::Either
    }
    /// Whether integration stops at this event (default: no).
    fn terminal(&self) -> bool {
        false
    }
}

/// `x[index] − level` crossing `0`: e.g. a backlash boundary `δ = ±b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    /// State component.
    pub index: usize,
    /// Level.
    pub level: f64,
    /// Which crossings count.
    pub direction: Direction,
}

impl Threshold {
    /// The two backlash boundaries `x[index] = ±b`.
    pub fn backlash(index: usize, half_gap: f64) -> [Threshold; 2] {
        [
            Threshold {
                index,
                level: half_gap,
                direction: Direction::Either,
            },
            Threshold {
                index,
                level: -half_gap,
                direction: Direction::Either,
            },
        ]
    }
}

impl<const N: usize> Event<N> for Threshold {
    fn value(&self, _t: f64, x: &State<N>) -> f64 {
        x[self.index] - self.level
    }
    fn direction(&self) -> Direction {
        self.direction
    }
}

/// A user event given by a closure.
pub struct EventFn<F> {
    /// The closure `e(t, x)`.
    pub f: F,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether integration stops here.
    pub terminal: bool,
}

impl<F> core::fmt::Debug for EventFn<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("EventFn")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish()
    }
}

impl<F: Fn(f64, &State<N>) -> f64, const N: usize> Event<N> for EventFn<F> {
    fn value(&self, t: f64, x: &State<N>) -> f64 {
        (self.f)(t, x)
    }
    fn direction(&self) -> Direction {
        self.direction
    }
    fn terminal(&self) -> bool {
        self.terminal
    }
}

/// The sign of an event value: 1, −1, or 0 for zero (and NaN).
#[inline]
pub(crate) fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Locate a sign change of a continuous `g` in a bracket `(a, b]`: the Illinois
/// (modified regula falsi) method, with a bisection whenever two probes have not halved
/// the bracket, to a bracket of `4 ε max(|a|, |b|)`.
///
/// `a = (a, g(a))` and `b = (b, g(b))` with `a < b`, `g(b)` strictly positive or negative
/// and `g(a)` zero or of the other sign. Returns the end of the final bracket on `b`'s side
/// (where `g` already has the sign of `g(b)`, a crossing time "just past" the root), or
/// `None` for an invalid bracket (not finite, `a >= b`, `g(b) = 0`, or no sign change).
/// At most 400 probes.
///
/// This is the root finder of the crate: [`crate::integrate::DormandPrince`] locates its
/// events with it, and the section and crossing observers of [`crate::analysis`] their
/// crossings.
///
/// # Example
///
/// ```
/// use geardyn::integrate::illinois_root;
///
/// let g = |t: f64| t * t - 2.0;
/// let root = illinois_root((1.0, g(1.0)), (2.0, g(2.0)), g).unwrap();
/// assert!((root - 2.0_f64.sqrt()).abs() < 4e-15);
/// assert!(g(root) > 0.0);
/// assert!(illinois_root((1.0, g(1.0)), (1.2, g(1.2)), g).is_none());
/// ```
pub fn illinois_root(a: (f64, f64), b: (f64, f64), g: impl FnMut(f64) -> f64) -> Option<f64> {
    let s_new = sign(b.1);
    let valid = a.0.is_finite() && b.0.is_finite() && a.0 < b.0 && !a.1.is_nan();
    if !valid || s_new == 0 || sign(a.1) == s_new {
        return None;
    }
    Some(illinois(a, b, s_new, g))
}

/// [`illinois_root`] without the checks: `g(a) = fa` does not have the sign `s_new` (or
/// is zero), `g(b) = fb` has it strictly. Returns the bracket end on the new side.
pub(crate) fn illinois(
    a: (f64, f64),
    b: (f64, f64),
    s_new: i8,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    let found = refine_root(a, b, s_new, None, |m| Some(g(m)));
    found.unwrap_or(b.0)
}

/// [`illinois`] for an expensive `g` that may fail: the first probe at `first` (a
/// good guess) if given, and `None` as soon as `g` returns `None`. It also stops early
/// when a probe on the root's new side is, by the secant through the bracket, within the
/// bracket tolerance of the root (a `g` known to rounding there cannot narrow it
/// further), and it probes just past the old side's end when the secant puts the root
/// within the tolerance of it.
pub(crate) fn refine_root(
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    s_new: i8,
    first: Option<f64>,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let mut side = 0i8;
    // whether `b` is a probe (not the end the search started from)
    let mut probed = false;
    // the bracket widths one and two probes ago
    let mut widths = [f64::INFINITY; 2];
    for iter in 0..400 {
        let tol = super::merge_distance(0.0, a, b);
        if b - a <= tol.max(f64::MIN_POSITIVE) {
            break;
        }
        let d = fb * (b - a) / (fb - fa);
        if probed && d.abs() <= tol {
            break;
        }
        let mut m = match first {
            Some(t) if iter == 0 => t,
            // the secant puts the root within the tolerance of `a` (a probe on or next to
            // the root, `g` at rounding level there): the next probe just past it
            _ if iter > 0 && (b - d) - a <= tol => a + tol,
            // two probes that did not halve the bracket: bisect
            _ if b - a > 0.5 * widths[1] => a + 0.5 * (b - a),
            _ => b - d,
        };
        widths = [b - a, widths[0]];
        if !(m > a && m < b) {
            m = a + 0.5 * (b - a);
        }
        if !(m > a && m < b) {
            break;
        }
        let gm = g(m)?;
        if sign(gm) == s_new {
            b = m;
            fb = gm;
            probed = true;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = m;
            fa = gm;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Some(b)
}
