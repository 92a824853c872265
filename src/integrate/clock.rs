//! The discontinuity clock shared by every stepper.

use crate::error::RunError;
use crate::error::{Error, Result};
use crate::system::System;

/// Most discontinuities skipped at once when several lie within the merge distance.
const MAX_MERGED: usize = 64;

/// The part of the merge distance proportional to the nominal step.
const MERGE_PER_STEP: f64 = 1e-12;

/// The part of the merge distance in units of `ε |t|`.
const MERGE_ULPS: f64 = 4.0;

/// The merge distance of the crate: two times closer than
/// `1e-12 h + 4 ε max(|a|, |b|)` count as one (`h` the nominal step, 0 for an adaptive
/// stepper; `a`, `b` the times compared). It absorbs the rounding of step ends, so no
/// sliver step is left before a target or a discontinuity. With `h = 0` it is the crate's
/// one rounding tolerance of times: the bracket of the root finder, the step-size floor of
/// Dormand–Prince, the lookup of an output time.
#[inline]
pub(crate) fn merge_distance(h: f64, a: f64, b: f64) -> f64 {
    MERGE_PER_STEP * h + MERGE_ULPS * f64::EPSILON * a.abs().max(b.abs())
}

/// Where the next step ends ([`Clock::plan`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Landing {
    /// The end of the step.
    pub(crate) end: f64,
    /// Whether the end is a discontinuity: the last stage is nudged inside the step and
    /// the clock is told with [`Clock::landed`].
    pub(crate) switch: bool,
}

/// The first known discontinuity strictly after `t`; `+∞` when there is none or the
/// system's answer is unusable (NaN, not after `t`).
#[inline]
fn next_after<S: System<N>, const N: usize>(system: &S, t: f64) -> f64 {
    match system.next_discontinuity(t) {
        Some(d) if d > t => d,
        _ => f64::INFINITY,
    }
}

/// Tracks the known discontinuities of a [`System`] (from
/// [`System::next_discontinuity`]) ahead of the current time of a run, forward or
/// backward in time, so that a stepper can make its steps land on them.
///
/// It knows the next discontinuity ahead ([`Clock::next`], `±∞` if there is none) and
/// whether the current time sits on one ([`Clock::at_start`]). Discontinuities closer to
/// the current time than the *merge distance* a stepper passes count as being at the
/// current time (they are skipped, at most 64 at once): the stepper lands on one target
/// for all of them. Every stepper of the crate uses one merge distance,
/// `1e-12 h + 4 ε |t|` (`h` the nominal step, 0 for Dormand–Prince), and one planner for
/// the end of its next step: the earliest of its nominal end, the next discontinuity and
/// its target, snapped onto the target (or else the discontinuity) within the merge
/// distance.
///
/// A step that ends on a discontinuity evaluates its last stage [`Clock::inside`] before
/// it, and the step that starts there its first stage as far after it, so every stage of
/// a step sees one smooth piece of the vector field ([`Clock::stage_ends`]).
///
/// Running backward (`t_end < t0`), the clock collects the discontinuities of
/// `[t_end, t0]` when it is made (each costs one step, so their number is bounded by the
/// step budget).
///
/// # Example
///
/// ```
/// use geardyn::integrate::Clock;
/// use geardyn::system::{State, System};
///
/// /// Switches at every integer time.
/// #[derive(Debug)]
/// struct Ticks;
/// impl System<1> for Ticks {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
///         out[0] = 1.0;
///     }
///     fn next_discontinuity(&self, t: f64) -> Option<f64> {
///         Some(t.floor() + 1.0)
///     }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
///         out[0] = x[0];
///     }
/// }
///
/// # fn main() -> geardyn::Result<()> {
/// let forward = Clock::new(&Ticks, 0.5, 3.0, 1e-12, usize::MAX)?;
/// assert_eq!(forward.next(), 1.0);
/// assert!(!forward.at_start());
///
/// let mut backward = Clock::new(&Ticks, 2.0, 0.5, 1e-12, usize::MAX)?;
/// assert!(backward.at_start()); // t0 = 2 is a switch
/// assert_eq!(backward.next(), 1.0);
/// backward.landed(&Ticks, 1.0, 1e-12);
/// assert_eq!(backward.next(), f64::NEG_INFINITY); // none in [0.5, 1)
/// # Ok(())
/// # }
/// ```
#[derive(Debug, PartialEq)]
pub struct Clock {
    forward: bool,
    /// Whether discontinuities are tracked at all.
    enabled: bool,
    /// Next discontinuity ahead (more than the merge distance), or `±∞`.
    next: f64,
    /// Whether the current time is (within the merge distance) a discontinuity.
    at_start: bool,
    /// Backward: the discontinuities still ahead (below the current time), increasing.
    behind: Vec<f64>,
}

impl Clone for Clock {
    fn clone(&self) -> Self {
        Self {
            forward: self.forward,
            enabled: self.enabled,
            next: self.next,
            at_start: self.at_start,
            behind: self.behind.clone(),
        }
    }

    /// Reuses the allocation of the collected discontinuities.
    fn clone_from(&mut self, source: &Self) {
        self.forward = source.forward;
        self.enabled = source.enabled;
        self.next = source.next;
        self.at_start = source.at_start;
        self.behind.clone_from(&source.behind);
    }
}

impl Clock {
    /// The clock of a run from `t0` toward `t_end` (either side of `t0`), with the merge
    /// distance `merge` at the start.
    ///
    /// # Errors
    ///
    /// Backward only: [`RunError::TooManySteps`](crate::RunError::TooManySteps) (with `max_steps = budget`) if `[t_end, t0]`
    /// holds more than `budget` discontinuities.
    pub fn new<S: System<N>, const N: usize>(
        system: &S,
        t0: f64,
        t_end: f64,
        merge: f64,
        budget: usize,
    ) -> Result<Self> {
        if !(t_end < t0) {
            return Ok(Self::forward(system, t0, merge));
        }
        let mut behind = Vec::new();
        let from = t_end - merge;
        let mut d = if from.is_finite() {
            next_after(system, from.next_down())
        } else {
            f64::INFINITY
        };
        while d <= t0 + merge {
            if behind.len() >= budget {
                return Err(Error::Run(RunError::TooManySteps {
                    time: d,
                    max_steps: budget,
                }));
            }
            behind.push(d);
            d = next_after(system, d);
        }
        let mut clock = Self {
            forward: false,
            enabled: true,
            next: f64::NEG_INFINITY,
            at_start: false,
            behind,
        };
        clock.skip_backward(t0, merge);
        Ok(clock)
    }

    /// The clock of a run forward from `t0` (never fails).
    pub(crate) fn forward<S: System<N>, const N: usize>(system: &S, t0: f64, merge: f64) -> Self {
        let below = t0.next_down();
        let before = if below.is_finite() {
            next_after(system, below)
        } else {
            f64::INFINITY
        };
        let mut clock = Self {
            forward: true,
            enabled: true,
            next: next_after(system, t0),
            at_start: (before - t0).abs() <= merge,
            behind: Vec::new(),
        };
        clock.skip_forward(system, t0, merge);
        clock
    }

    /// A clock that knows no discontinuity (to step blindly across them).
    pub(crate) fn disabled(forward: bool) -> Self {
        Self {
            forward,
            enabled: false,
            next: if forward {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            at_start: false,
            behind: Vec::new(),
        }
    }

    /// The next discontinuity ahead, `+∞` (forward) or `−∞` (backward) if none is known.
    #[inline]
    pub fn next(&self) -> f64 {
        self.next
    }

    /// Whether the current time is a discontinuity (a step from it nudges its first stage).
    #[inline]
    pub fn at_start(&self) -> bool {
        self.at_start
    }

    /// Whether the clock tracks discontinuities ([`Clock::disabled`] does not).
    #[inline]
    pub(crate) fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// A step landed on a discontinuity at `t`: the next one is looked up (those within
    /// `merge` of `t` count as being at `t`).
    #[inline]
    pub fn landed<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        if !self.enabled {
            return;
        }
        self.at_start = true;
        if self.forward {
            self.next = next_after(system, t);
            self.skip_forward(system, t, merge);
        } else {
            self.skip_backward(t, merge);
        }
    }

    /// A step ended off any discontinuity.
    #[inline]
    pub fn left(&mut self) {
        self.at_start = false;
    }

    /// How far inside a step of length `h` ending (or starting) at `t` a one-sided stage
    /// is evaluated: `min(8 ε max(|t|, |h|), |h| / 4)`.
    #[inline]
    pub fn inside(t: f64, h: f64) -> f64 {
        (8.0 * f64::EPSILON * t.abs().max(h.abs())).min(0.25 * h.abs())
    }

    /// The times of the first and last stage of a step from `t` to `t_next` (either
    /// direction): nudged [`Clock::inside`] the step at a discontinuity (`at_start` for the
    /// start, `on_switch` for the end), the step's ends otherwise.
    #[inline]
    pub fn stage_ends(t: f64, t_next: f64, at_start: bool, on_switch: bool) -> (f64, f64) {
        Self::stage_times(t, t_next, t_next - t, at_start, on_switch)
    }

    /// The nudge rule: the first and last stage times of a step from `t` to `end` of
    /// signed length `h`, each moved [`Clock::inside`] the step when that end is one-sided
    /// (`at_start`, `on_switch`). The fixed-step SDE schemes treat both ends of every step
    /// as one-sided (`end = t + h`, both flags set); Dormand–Prince nudges the derivative it
    /// carries into a step from a discontinuity by the room to its next target (`h`), the
    /// step's length being chosen after it.
    #[inline]
    pub(crate) fn stage_times(
        t: f64,
        end: f64,
        h: f64,
        at_start: bool,
        on_switch: bool,
    ) -> (f64, f64) {
        let first = if !at_start {
            t
        } else if h >= 0.0 {
            t + Self::inside(t, h)
        } else {
            t - Self::inside(t, h)
        };
        let last = if !on_switch {
            end
        } else if h >= 0.0 {
            end - Self::inside(end, h)
        } else {
            end + Self::inside(end, h)
        };
        (first, last)
    }

    /// The landing planner: the end of the next step, in the direction of the run, of a
    /// stepper whose nominal step would end at `nominal` and which must land on `target`
    /// (an output time or the stop time). The end is the earliest of `nominal`, the next
    /// discontinuity [`Clock::next`] and `target`; an end within `merge` before `target` is
    /// moved onto it, or else one within `merge` before the discontinuity onto that. The end
    /// is a switch when the discontinuity lies no more than `merge` past it (then it is
    /// taken to happen at the end).
    #[inline]
    pub(crate) fn plan(&self, nominal: f64, target: f64, merge: f64) -> Landing {
        let d = self.next;
        let dir = if self.forward { 1.0 } else { -1.0 };
        let mut end = if self.forward {
            nominal.min(d).min(target)
        } else {
            nominal.max(d).max(target)
        };
        if dir * (target - end) <= merge {
            end = target;
        } else if dir * (d - end) <= merge {
            end = d;
        }
        let switch = self.enabled
            && if self.forward {
                d <= end + merge
            } else {
                d >= end - merge
            };
        Landing { end, switch }
    }

    fn skip_forward<S: System<N>, const N: usize>(&mut self, system: &S, t: f64, merge: f64) {
        let mut k = 0;
        while self.next - t <= merge && k < MAX_MERGED {
            self.at_start = true;
            self.next = next_after(system, self.next);
            k += 1;
        }
    }

    fn skip_backward(&mut self, t: f64, merge: f64) {
        let mut k = 0;
        while let Some(&d) = self.behind.last() {
            if d - t > merge {
                // past the current time (collected up to `t0 + merge`)
                self.behind.pop();
                continue;
            }
            if !(t - d <= merge) || k >= MAX_MERGED {
                break;
            }
            self.at_start = true;
            self.behind.pop();
            k += 1;
        }
        self.next = self.behind.last().copied().unwrap_or(f64::NEG_INFINITY);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::State;

    /// One discontinuity, at `self.0`.
    #[derive(Debug)]
    struct SwitchAt(f64);

    impl System<1> for SwitchAt {
        type Coeffs = ();
        const OBSERVABLES: &'static [&'static str] = &["x"];
        fn coeffs(&self, _t: f64) {}
        fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
            out[0] = 0.0;
        }
        fn next_discontinuity(&self, t: f64) -> Option<f64> {
            (t < self.0).then_some(self.0)
        }
        fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
            out[0] = x[0];
        }
    }

    /// The nominal step of the cases.
    const H: f64 = 0.1;

    fn merge() -> f64 {
        merge_distance(H, 1.0, 5.0)
    }

    /// The landing of a forward step from 0.9 with nominal end `nominal` toward `target`,
    /// the discontinuity at `d`.
    fn plan(d: f64, nominal: f64, target: f64) -> Landing {
        Clock::forward(&SwitchAt(d), 0.9, merge()).plan(nominal, target, merge())
    }

    fn landing(end: f64, switch: bool) -> Landing {
        Landing { end, switch }
    }

    #[test]
    fn merge_distance_is_one_rule() {
        assert_eq!(merge(), 1e-12 * H + 4.0 * f64::EPSILON * 5.0);
        assert_eq!(merge_distance(0.0, -3.0, 2.0), 12.0 * f64::EPSILON);
    }

    #[test]
    fn planner_lands_on_a_discontinuity_within_the_merge_distance() {
        let (n, m) = (1.0, merge());
        // just inside the merge distance past the nominal end: stretched onto it
        assert_eq!(plan(n + 0.5 * m, n, 5.0), landing(n + 0.5 * m, true));
        // just outside: the nominal step, no switch
        assert_eq!(plan(n + 2.0 * m, n, 5.0), landing(n, false));
        // exactly on the nominal end
        assert_eq!(plan(n, n, 5.0), landing(n, true));
        // just before it: shortened onto it
        assert_eq!(plan(n - 0.5 * m, n, 5.0), landing(n - 0.5 * m, true));
    }

    #[test]
    fn planner_lands_on_a_target_closer_than_one_step() {
        let (n, m, target) = (1.0, merge(), 0.93);
        assert_eq!(plan(3.0, n, target), landing(target, false));
        // a discontinuity within the merge distance of the target happens at the target
        assert_eq!(plan(target + 0.5 * m, n, target), landing(target, true));
        assert_eq!(plan(target - 0.5 * m, n, target), landing(target, true));
        assert_eq!(plan(target, n, target), landing(target, true));
        // a nominal end within the merge distance before the target is stretched onto it
        assert_eq!(plan(3.0, target - 0.5 * m, target), landing(target, false));
        assert_eq!(
            plan(3.0, target - 2.0 * m, target),
            landing(target - 2.0 * m, false)
        );
    }

    #[test]
    fn planner_runs_backward_and_blind() {
        let m = merge();
        let back = Clock::new(&SwitchAt(0.5), 2.0, 0.0, m, 100).unwrap();
        assert_eq!(back.plan(0.5 + 0.5 * m, 0.0, m), landing(0.5, true));
        assert_eq!(back.plan(0.6, 0.0, m), landing(0.6, false));
        assert_eq!(back.plan(0.3, 0.4, m), landing(0.5, true));
        let blind = Clock::disabled(true);
        assert_eq!(
            blind.plan(1.0, 1.0 + 0.5 * m, m),
            landing(1.0 + 0.5 * m, false)
        );
    }

    #[test]
    fn stage_ends_are_nudged_on_a_switch_only() {
        let inside = 8.0 * f64::EPSILON;
        assert_eq!(Clock::inside(1.0, H), inside);
        // a step from 0.9 landing on a switch at 1: the last stage just before it
        let switch = plan(1.0, 1.0, 5.0);
        assert!(switch.switch);
        let (first, last) = Clock::stage_ends(0.9, switch.end, false, switch.switch);
        assert_eq!((first, last), (0.9, 1.0 - inside));
        // the step from the switch: the first stage just after it
        let (first, last) = Clock::stage_ends(1.0, 1.1, true, false);
        assert_eq!((first, last), (1.0 + inside, 1.1));
        assert_eq!(Clock::stage_ends(0.9, 1.0, false, false), (0.9, 1.0));
        // backward, both ends on switches
        let (first, last) = Clock::stage_ends(1.0, 0.9, true, true);
        assert_eq!((first, last), (1.0 - inside, 0.9 + Clock::inside(0.9, -H)));
        // the SDE schemes' steps: both ends one-sided, the end at `t + h`
        let (t, h) = (0.9, H);
        assert_eq!(
            Clock::stage_times(t, t + h, h, true, true),
            (t + Clock::inside(t, h), (t + h) - Clock::inside(t + h, h))
        );
        // a step shorter than 32 ulps is nudged by a quarter of its length
        assert_eq!(Clock::inside(1.0, 4.0 * f64::EPSILON), f64::EPSILON);
    }
}
