use super::{Deterministic, LoadInput, State, System};

/// What a system built by [`from_fn`] observes: the names (a constant, as
/// [`System::OBSERVABLES`] is) and the values at `(t, x)`.
///
/// ```
/// use geardyn::system::{from_fn, Observables, State, System};
///
/// /// The energy of a unit oscillator.
/// #[derive(Debug)]
/// struct Energy;
/// impl Observables<2> for Energy {
///     const NAMES: &'static [&'static str] = &["energy"];
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out[0] = 0.5 * (x[0] * x[0] + x[1] * x[1]);
///     }
/// }
///
/// let sys = from_fn(|_t, x: &State<2>, out: &mut State<2>| {
///     out[0] = x[1];
///     out[1] = -x[0];
/// })
/// .with_observables(Energy);
/// let mut e = [0.0];
/// sys.observe(0.0, &State::<2>::new(1.0, 1.0), &mut e);
/// assert_eq!(e, [1.0]);
/// fn names<S: System<2>>(_: &S) -> &'static [&'static str] {
///     S::OBSERVABLES
/// }
/// assert_eq!(names(&sys), ["energy"]);
/// ```
pub trait Observables<const N: usize>: core::fmt::Debug {
    /// Names of the observables, in order.
    const NAMES: &'static [&'static str];
    /// The observables at `(t, x)` written into `out` (length `NAMES.len()`).
    fn observe(&self, t: f64, x: &State<N>, out: &mut [f64]);
}

/// The state itself as the observables, named `x0, x1, …` ([`super::state_names`]): the
/// default of [`from_fn`] and of [`System::observe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StateObservables;

impl<const N: usize> Observables<N> for StateObservables {
    const NAMES: &'static [&'static str] = super::state_names(N);
    #[inline]
    fn observe(&self, _t: f64, x: &State<N>, out: &mut [f64]) {
        for (o, xi) in out.iter_mut().zip(x.iter()) {
            *o = *xi;
        }
    }
}

/// A [`System`] built from closures ([`from_fn`]): the drift `a(t, x)`, optionally the
/// known discontinuity times and the observables.
///
/// It has no time-only coefficients (`Coeffs = ()`), no noise of its own
/// ([`Deterministic`]) and a load that enters its last equation with gain 1
/// ([`LoadInput`], [`FromFn::with_load_gain`]), so
/// [`LoadInput::with_noise`] makes it an SDE with additive white noise there.
///
/// Its `Debug` text is its label: the ensemble fingerprints a system by its `Debug` text
/// ([`crate::ensemble::Fingerprint`]), so give systems that differ in a captured parameter
/// different labels ([`FromFn::with_label`]).
#[derive(Clone)]
pub struct FromFn<D, J = fn(f64) -> Option<f64>, O = StateObservables> {
    label: String,
    drift: D,
    discontinuities: J,
    observables: O,
    load_gain: f64,
}

/// A system from its drift `a(t, x)`, written into `out`: a user model in a few lines.
///
/// The default observables are the state (`x0, x1, …`) and there are no known
/// discontinuities; [`FromFn::with_discontinuities`], [`FromFn::with_observables`] and
/// [`FromFn::with_label`] change them, and [`LoadInput::with_noise`] adds white noise on
/// the last equation.
///
/// ```
/// use geardyn::excitation::WhiteNoise;
/// use geardyn::nalgebra::SMatrix;
/// use geardyn::system::{from_fn, LoadInput, NoiseKind, State, StochasticSystem, System};
///
/// // ẍ + 0.1 ẋ + 4 x = f(t), with a unit load switched on at t = 1
/// let (c, k) = (0.1, 4.0);
/// let sys = from_fn(move |t, x: &State<2>, out: &mut State<2>| {
///     let f = if t < 1.0 { 0.0 } else { 1.0 };
///     out[0] = x[1];
///     out[1] = f - c * x[1] - k * x[0];
/// })
/// .with_discontinuities(|t| (t < 1.0).then_some(1.0))
/// .with_label(format!("oscillator c = {c}, k = {k}"));
///
/// let mut dx = State::<2>::zeros();
/// sys.drift_into(2.0, &State::<2>::new(1.0, 0.0), &mut dx);
/// assert_eq!(dx, State::<2>::new(0.0, -3.0));
/// assert_eq!(sys.next_discontinuity(0.5), Some(1.0));
/// assert_eq!(sys.next_discontinuity(1.0), None);
/// fn names<S: System<2>>(_: &S) -> &'static [&'static str] {
///     S::OBSERVABLES
/// }
/// assert_eq!(names(&sys), ["x0", "x1"]);
/// assert_eq!(format!("{sys:?}"), "oscillator c = 0.1, k = 4");
///
/// // the stochastic variant: white noise of intensity 0.25 on the load
/// let noisy = sys.with_noise(WhiteNoise::from_intensity(0.25)?);
/// assert_eq!(noisy.noise_kind(), NoiseKind::Additive);
/// let mut b = SMatrix::<f64, 2, 1>::zeros();
/// noisy.diffusion(0.0, &(), &State::<2>::zeros(), &mut b);
/// assert_eq!((b[0], b[1]), (0.0, 0.5));
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn from_fn<const N: usize, D>(drift: D) -> FromFn<D>
where
    D: Fn(f64, &State<N>, &mut State<N>),
{
    FromFn {
        label: String::from("from_fn"),
        drift,
        discontinuities: |_| None,
        observables: StateObservables,
        load_gain: 1.0,
    }
}

impl<D, J, O> FromFn<D, J, O> {
    /// The known discontinuity times: `next(t)` is the first one strictly after `t`, or
    /// `None` (see [`System::next_discontinuity`]; [`super::earliest`] combines parts).
    pub fn with_discontinuities<J2: Fn(f64) -> Option<f64>>(self, next: J2) -> FromFn<D, J2, O> {
        FromFn {
            label: self.label,
            drift: self.drift,
            discontinuities: next,
            observables: self.observables,
            load_gain: self.load_gain,
        }
    }
    /// The observables (default [`StateObservables`]).
    pub fn with_observables<O2>(self, observables: O2) -> FromFn<D, J, O2> {
        FromFn {
            label: self.label,
            drift: self.drift,
            discontinuities: self.discontinuities,
            observables,
            load_gain: self.load_gain,
        }
    }
    /// The label that is the system's `Debug` text (default `"from_fn"`).
    pub fn with_label(self, label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..self
        }
    }
    /// The gain with which a unit of load enters the last equation (default 1;
    /// [`LoadInput::load_gain`]).
    pub fn with_load_gain(self, load_gain: f64) -> Self {
        Self { load_gain, ..self }
    }
    /// The label.
    pub fn label(&self) -> &str {
        &self.label
    }
}

impl<D, J, O> core::fmt::Debug for FromFn<D, J, O> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.label)
    }
}

impl<const N: usize, D, J, O> System<N> for FromFn<D, J, O>
where
    D: Fn(f64, &State<N>, &mut State<N>),
    J: Fn(f64) -> Option<f64>,
    O: Observables<N>,
{
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = O::NAMES;

    #[inline]
    fn coeffs(&self, _t: f64) {}

    #[inline]
    fn drift(&self, t: f64, _c: &(), x: &State<N>, out: &mut State<N>) {
        (self.drift)(t, x, out);
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        (self.discontinuities)(t)
    }

    fn observe(&self, t: f64, x: &State<N>, out: &mut [f64]) {
        self.observables.observe(t, x, out);
    }
}

impl<D, J, O> Deterministic for FromFn<D, J, O> {}

impl<const N: usize, D, J, O> LoadInput<N> for FromFn<D, J, O>
where
    D: Fn(f64, &State<N>, &mut State<N>),
    J: Fn(f64) -> Option<f64>,
    O: Observables<N>,
{
    fn load_gain(&self) -> f64 {
        self.load_gain
    }
}
