//! The RK4 step itself: one step of a state, or of a state with its tangent.

use crate::system::{State, System};

/// A state RK4 advances: a vector of the state space, or a state with its tangent.
pub(super) trait Rk4Vector: Copy {
    /// The zero vector.
    fn zero() -> Self;
    /// `self + k a`.
    fn axpy(&self, k: &Self, a: f64) -> Self;
    /// `self += (k1 + 2 (k2 + k3) + k4) h6`.
    fn combine(&mut self, k: [&Self; 4], h6: f64);
}

impl<const N: usize> Rk4Vector for State<N> {
    #[inline(always)]
    fn zero() -> Self {
        State::zeros()
    }
    #[inline(always)]
    fn axpy(&self, k: &Self, a: f64) -> Self {
        *self + *k * a
    }
    #[inline(always)]
    fn combine(&mut self, [k1, k2, k3, k4]: [&Self; 4], h6: f64) {
        *self += (k1 + (k2 + k3) * 2.0 + k4) * h6;
    }
}

/// A state and a tangent vector, `(x, v)` of the variational equation `v̇ = J(t, x) v`.
impl<const N: usize> Rk4Vector for (State<N>, State<N>) {
    #[inline(always)]
    fn zero() -> Self {
        (State::zeros(), State::zeros())
    }
    #[inline(always)]
    fn axpy(&self, k: &Self, a: f64) -> Self {
        (self.0.axpy(&k.0, a), self.1.axpy(&k.1, a))
    }
    #[inline(always)]
    fn combine(&mut self, [k1, k2, k3, k4]: [&Self; 4], h6: f64) {
        self.0.combine([&k1.0, &k2.0, &k3.0, &k4.0], h6);
        self.1.combine([&k1.1, &k2.1, &k3.1, &k4.1], h6);
    }
}

/// An RK4 step of length `h` from `t` of `y' = f(t, y)`, with the first stage evaluated at
/// `t_first` and the last at `t_last` (both equal to the step ends except at a
/// discontinuity). `f(t, c, y, out)` gets the coefficients `c = coeffs(t)`, computed once
/// per distinct stage time. Returns the state of the third stage, `y + (h/2) k₂`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn rk4_step<C, Y: Rk4Vector>(
    coeffs: impl Fn(f64) -> C,
    f: impl Fn(f64, &C, &Y, &mut Y),
    t: f64,
    t_first: f64,
    h: f64,
    t_last: f64,
    x: &mut Y,
) -> Y {
    let (mut k1, mut k2, mut k3, mut k4) = (Y::zero(), Y::zero(), Y::zero(), Y::zero());
    let c = coeffs(t_first);
    f(t_first, &c, x, &mut k1);
    let t_mid = t + 0.5 * h;
    let c = coeffs(t_mid);
    let y = x.axpy(&k1, 0.5 * h);
    f(t_mid, &c, &y, &mut k2);
    let mid = x.axpy(&k2, 0.5 * h);
    f(t_mid, &c, &mid, &mut k3);
    let c = coeffs(t_last);
    let y = x.axpy(&k3, h);
    f(t_last, &c, &y, &mut k4);
    x.combine([&k1, &k2, &k3, &k4], h / 6.0);
    mid
}

/// An RK4 step of a system (see [`rk4_step`]).
#[inline(always)]
pub(super) fn raw_step<S: System<N>, const N: usize>(
    system: &S,
    t: f64,
    t_first: f64,
    h: f64,
    t_last: f64,
    x: &mut State<N>,
) -> State<N> {
    rk4_step(
        |t| system.coeffs(t),
        |t, c, y, out| system.drift(t, c, y, out),
        t,
        t_first,
        h,
        t_last,
        x,
    )
}

/// An RK4 step of a system and its variational equation `v̇ = J(t, x) v`
/// ([`System::jvp_into`]).
#[inline(always)]
pub(super) fn raw_step_tangent<S: System<N>, const N: usize>(
    system: &S,
    t: f64,
    t_first: f64,
    h: f64,
    t_last: f64,
    xv: &mut (State<N>, State<N>),
) -> (State<N>, State<N>) {
    rk4_step(
        |t| system.coeffs(t),
        |t, c, y: &(State<N>, State<N>), out: &mut (State<N>, State<N>)| {
            system.drift(t, c, &y.0, &mut out.0);
            system.jvp_into(t, &y.0, &y.1, &mut out.1);
        },
        t,
        t_first,
        h,
        t_last,
        xv,
    )
}
