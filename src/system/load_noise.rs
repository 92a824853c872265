use nalgebra::SMatrix;

use crate::excitation::WhiteNoise;

use super::{NoiseKind, State, StochasticSystem, System};

/// A system without noise of its own: as a [`StochasticSystem`] it has one channel with a
/// zero diffusion and [`NoiseKind::None`], so every SDE scheme and every decorator
/// ([`LoadNoise`], [`super::DiffusionLoaded`], [`super::ParametricNoise`]) takes it.
///
/// A marker: implementing it is one line.
///
/// ```
/// use geardyn::system::{Deterministic, NoiseKind, State, StochasticSystem, System};
///
/// #[derive(Debug)]
/// struct Decay;
/// impl System<1> for Decay {
///     type Coeffs = ();
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
///         out[0] = -x[0];
///     }
/// }
/// impl Deterministic for Decay {}
///
/// assert_eq!(Decay.noise_kind(), NoiseKind::None);
/// ```
pub trait Deterministic {}

impl<S: System<N> + Deterministic, const N: usize> StochasticSystem<N, 1> for S {
    #[inline]
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::None
    }

    #[inline]
    fn diffusion(&self, _t: f64, _c: &S::Coeffs, _x: &State<N>, out: &mut SMatrix<f64, N, 1>) {
        out.fill(0.0);
    }
}

/// A model whose external load enters one equation additively: the last one, the
/// velocity equation of a one-degree-of-freedom model (`θ̇g` of Chapter 3, `θ̇2` of the
/// two-degree-of-freedom pair, `y` of the stochastic-speed pair).
///
/// Implemented by every ready composition; it is what lets white noise be added to the
/// load ([`LoadNoise`]) and a load process be carried as an extra state component
/// ([`super::DiffusionLoaded`], two-state models). A stochastic model that implements it
/// reserves its last noise channel for the load noise (a zero column until a
/// [`LoadNoise`] fills it).
pub trait LoadInput<const N: usize = 2>: System<N> {
    /// The gain with which a unit of external load enters the acceleration
    /// (1 for the models normalised per unit mass, `1/I_g` for [`super::SpeedDrivenPair`]).
    fn load_gain(&self) -> f64;

    /// The acceleration a load `load` produces, `load_gain() · load` by default (a model
    /// whose gain is a reciprocal divides by the inertia, as its drift does).
    #[inline]
    fn load_entry(&self, load: f64) -> f64 {
        self.load_gain() * load
    }

    /// Add white noise `ξ` of the given intensity to the load: `f(t) → f(t) + ξ(t)`
    /// ([`LoadNoise`]).
    fn with_noise(self, noise: WhiteNoise) -> LoadNoise<Self>
    where
        Self: Sized,
    {
        LoadNoise::new(self, noise)
    }
}

/// White noise `ξ` of a stated intensity `r` added to a model's load,
/// `E[ξ(t) ξ(t+τ)] = r δ(τ)`: the decorator that makes a deterministic model stochastic
/// (the `ξ(t)` of Eqs. 2.15, 2.21, 3.11, 3.17 and 4.1).
///
/// The noise enters through the model's load gain ([`LoadInput::load_entry`]) on its last
/// equation, in the model's last noise channel: the diffusion is the inner model's with
/// `load_entry(√r)` in that entry (combined as `√(b² + load_entry(√r)²)` with an entry the
/// inner model already has there, two independent noises in one channel).
/// [`LoadNoise::with_noise`] replaces the noise of a `LoadNoise`. Everything
/// else — coefficients, drift, discontinuities, observables — is the inner model's: every
/// [`System`] method is forwarded, and the inner model's own accessors are reachable
/// through [`LoadNoise::inner`] (`noisy.inner().mesh().backlash()`). There is deliberately no
/// `Deref`: a `&LoadNoise<M>` never passes for a noise-free `&M`.
///
/// ```
/// use geardyn::excitation::{Constant, WhiteNoise};
/// use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
/// use geardyn::system::{LoadInput, NoiseKind, State, StochasticSystem, System, WenYang};
/// use geardyn::nalgebra::SMatrix;
///
/// let pair = WenYang::new(
///     SquareWave::new(8.0e8, 4.5e8, 4.0e-4, 0.6)?,
///     ViscousDamping::new(2.0e3)?,
///     Backlash::new(5.0e-5)?,
///     Constant::new(3.0e4)?,
/// );
/// let noisy = pair.with_noise(WhiteNoise::from_intensity(2500.0)?);
/// assert_eq!(noisy.noise_kind(), NoiseKind::Additive);
/// let (t, x) = (0.0, State::<2>::zeros());
/// let mut b = SMatrix::<f64, 2, 1>::zeros();
/// noisy.diffusion(t, &noisy.coeffs(t), &x, &mut b);
/// assert_eq!((b[0], b[1]), (0.0, 50.0)); // √r on the velocity equation
/// assert_eq!(noisy.inner().mesh().backlash().half_gap(), 5.0e-5); // the inner model's parts
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LoadNoise<S> {
    inner: S,
    noise: WhiteNoise,
}

impl<S> LoadNoise<S> {
    /// `inner` with white noise `noise` on its load.
    pub fn new(inner: S, noise: WhiteNoise) -> Self {
        Self { inner, noise }
    }
    /// The model without the noise.
    pub fn inner(&self) -> &S {
        &self.inner
    }
    /// The model without the noise, by value.
    pub fn into_inner(self) -> S {
        self.inner
    }
    /// The load noise.
    pub fn noise(&self) -> WhiteNoise {
        self.noise
    }
    /// The same model with the load noise replaced by `noise` (`ref1.with_noise(r)` is
    /// REF-1 at intensity `r`). Wrap in a second [`LoadNoise::new`] to add an independent
    /// noise instead.
    pub fn with_noise(self, noise: WhiteNoise) -> Self {
        Self { noise, ..self }
    }
    /// The same noise on another model (e.g. the inner model with one part replaced).
    pub fn map<T>(self, f: impl FnOnce(S) -> T) -> LoadNoise<T> {
        LoadNoise {
            inner: f(self.inner),
            noise: self.noise,
        }
    }
}

impl<S: System<N>, const N: usize> System<N> for LoadNoise<S> {
    type Coeffs = S::Coeffs;
    const OBSERVABLES: &'static [&'static str] = S::OBSERVABLES;
    forward_system!(inner, N);
}

impl<S: LoadInput<N>, const N: usize> LoadInput<N> for LoadNoise<S> {
    forward_to_inner! { inner:
        fn load_gain(&self) -> f64;
        fn load_entry(&self, load: f64) -> f64;
    }
}

impl<S: StochasticSystem<N, M> + LoadInput<N>, const N: usize, const M: usize>
    StochasticSystem<N, M> for LoadNoise<S>
{
    fn noise_kind(&self) -> NoiseKind {
        match self.inner.noise_kind() {
            NoiseKind::None => NoiseKind::additive_if(self.noise.intensity() > 0.0 && M > 0),
            kind => kind,
        }
    }

    #[inline]
    fn diffusion(&self, t: f64, c: &S::Coeffs, x: &State<N>, out: &mut SMatrix<f64, N, M>) {
        self.inner.diffusion(t, c, x, out);
        if let (Some(row), Some(channel)) = (N.checked_sub(1), M.checked_sub(1)) {
            let entry = self.inner.load_entry(self.noise.diffusion());
            let prior = out[(row, channel)];
            out[(row, channel)] = if prior == 0.0 {
                entry
            } else {
                prior.hypot(entry)
            };
        }
    }
}

impl<S: super::MeshForces> super::MeshForces for LoadNoise<S> {
    forward_to_inner! { inner:
        fn mesh_forces(&self, t: f64, c: &Self::Coeffs, x: &State<2>) -> (f64, f64);
    }
}
