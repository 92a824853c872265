//! Events of [`DormandPrince`]: the sign changes of the event functions found after each
//! accepted step and located on the dense output.

use crate::error::RunError;
use crate::error::{Error, Result};
use crate::system::{State, System};

use super::DormandPrince;
use crate::integrate::event::{illinois, refine_root, sign, Direction};
use crate::integrate::{all_finite, StepOutcome};

impl<S: System<N>, const N: usize> DormandPrince<'_, S, N> {
    /// Event bookkeeping after an accepted step ending at `self.t`; `Some` if an event was
    /// found (the step is then cut at it).
    pub(super) fn handle_events(&mut self, on_switch: bool) -> Result<Option<StepOutcome>> {
        let t_a = self.step_t0;
        let t_b = self.t;
        let mut best: Option<(f64, usize, i8)> = None;
        for i in 0..self.events.len() {
            let g_b = self.events[i].value(t_b, &self.x);
            let s_new = sign(g_b);
            let s_old = self.event_sign[i];
            if s_new == 0 || s_old == 0 || s_new == s_old {
                continue;
            }
            let counts = match self.events[i].direction() {
                Direction::Either => true,
                Direction::Rising => s_new > 0,
                Direction::Falling => s_new < 0,
            };
            if !counts {
                continue;
            }
            let g_a = self.events[i].value(t_a, &self.y0);
            let t_root = self.locate(i, t_a, g_a, t_b, g_b, s_new);
            if best.is_none_or(|(tb, _, _)| t_root < tb) {
                best = Some((t_root, i, s_new));
            }
        }
        let Some((t_dense, index, s_e)) = best else {
            self.update_signs(None);
            return Ok(None);
        };
        let t_e = self.restep_to_event(index, s_e, t_dense);
        if t_e < t_b {
            let x_e = self.x;
            self.t = t_e;
            self.step_valid_end = t_e;
            self.clock.left();
            let mut f = State::zeros();
            self.eval(t_e, &x_e, &mut f);
            if !all_finite(&f) {
                return Err(Error::Run(RunError::NonFiniteState { time: t_e }));
            }
            self.f = f;
        } else {
            self.finish_step(on_switch);
        }
        self.update_signs(Some((index, s_e)));
        if self.events[index].terminal() {
            self.finished = true;
        }
        Ok(Some(StepOutcome::Event { index }))
    }

    /// Cut the step just accepted, `[t_a, t_b]`, at the crossing of event `i` (new sign
    /// `s_new`), `t_guess` its root on the dense output: find the crossing on the
    /// fresh-step map `τ ↦ g(τ, Φ(τ))`, `Φ(τ)` one Dormand–Prince step from `(t_a, y_a)` of
    /// length `τ − t_a`, by [`refine_root`] on the bracket `[t_a, t_b]`, first probe at
    /// `t_guess`. Leaves the step as if it had been taken from `t_a` to the root's end
    /// past it (state, stages and dense output), and returns that time; `t_b` (nothing
    /// changed) if the root is at the step's end.
    ///
    /// The accepted step ran past the event, where the vector field may change (a contact
    /// opening or closing), and its dense output is a polynomial across that kink: at a
    /// backlash contact its state was off by up to 4e3 × rtol in energy. `Φ` sees only the
    /// side before the event (up to the bracket width), so the state has the full order.
    /// A probe far past the root may cross the kink beyond tolerance: it narrows the
    /// bracket, but its state is not kept. A probe that is not finite ends the search with
    /// the dense output at `t_guess` (the state and time of the plain method).
    pub(super) fn restep_to_event(&mut self, i: usize, s_new: i8, t_guess: f64) -> f64 {
        let (t_a, y_a, t_b) = (self.step_t0, self.y0, self.t);
        if t_guess >= t_b {
            return t_b;
        }
        let (f_a, accepted) = (self.f, self.k);
        let lo = (t_a, self.events[i].value(t_a, &y_a));
        let hi = (t_b, self.events[i].value(t_b, &self.x));
        // One fresh step to `m`: the event value there, and the state and stages if it
        // lies past the root and is within tolerance.
        type Kept<const N: usize> = Option<(State<N>, [State<N>; 7])>;
        let probe = |this: &mut Self, m: f64| -> Option<(f64, Kept<N>)> {
            this.k[0] = f_a;
            let (x_m, err) = this.trial(t_a, &y_a, m - t_a, false);
            let g_m = this.events[i].value(m, &x_m);
            if !all_finite(&x_m) || !g_m.is_finite() {
                return None;
            }
            let keep = (sign(g_m) == s_new && err <= 1.0).then_some((x_m, this.k));
            Some((g_m, keep))
        };
        // the kept probe past the root with the smallest end: (end, state, stages)
        let mut past: Option<(f64, State<N>, [State<N>; 7])> = None;
        let root = refine_root(lo, hi, s_new, Some(t_guess), |m| {
            let (g_m, keep) = probe(self, m)?;
            if let Some((x, k)) = keep {
                if past.as_ref().is_none_or(|p| m < p.0) {
                    past = Some((m, x, k));
                }
            }
            Some(g_m)
        });
        let kept = match root {
            // the root is at the step's end: the step as accepted
            Some(t) if t >= t_b => {
                self.k = accepted;
                return t_b;
            }
            Some(t) if past.as_ref().is_some_and(|p| p.0 == t) => past,
            // the probe at the root's end crossed the kink beyond tolerance (or was
            // never made): one more step to it, else a kept probe further on
            Some(t) => match probe(self, t) {
                Some((_, Some((x, k)))) => Some((t, x, k)),
                Some((_, None)) => past,
                None => None,
            },
            None => None,
        };
        match kept {
            Some((t_e, x_e, k)) => {
                self.k = k;
                self.step_h = t_e - t_a;
                self.y1 = x_e;
                self.x = x_e;
                t_e
            }
            None => {
                self.k = accepted;
                if t_guess < t_b {
                    self.x = self.dense_unchecked(t_guess);
                }
                t_guess
            }
        }
    }

    /// Record the event signs at the current `(t, x)`; zero keeps the old sign; the event
    /// just located gets its new sign.
    pub(super) fn update_signs(&mut self, located: Option<(usize, i8)>) {
        for i in 0..self.events.len() {
            let s = sign(self.events[i].value(self.t, &self.x));
            if s != 0 {
                self.event_sign[i] = s;
            }
        }
        if let Some((i, s)) = located {
            self.event_sign[i] = s;
        }
    }

    /// Locate the root of event `i` in `(a, b]`: `g(a)` does not have the sign `s_new`
    /// (or is zero), `g(b)` has it strictly. Returns the bracket end on the new side.
    pub(super) fn locate(&self, i: usize, a: f64, g_a: f64, b: f64, g_b: f64, s_new: i8) -> f64 {
        let event = &self.events[i];
        illinois((a, g_a), (b, g_b), s_new, |m| {
            event.value(m, &self.dense_unchecked(m))
        })
    }
}
