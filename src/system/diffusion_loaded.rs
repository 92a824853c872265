use nalgebra::SMatrix;
use rand::Rng;

use crate::error::{ConfigError, Error, Result};
use crate::excitation::DiffusionLoad;

use super::{LoadInput, NoiseKind, State, StochasticSystem, System};

/// A two-state gear model driven by the Gaussian diffusion load `dΦ = λ dt + σ dW`
/// (Eq. 2.20, Table 2.3), carried as a third state component: state `(x, ẋ, Φ)`.
///
/// The drift is the inner model's plus `gain · Φ` on its velocity equation, and `Φ̇ = λ`;
/// the one noise channel is `σ` on Φ. The inner model's own deterministic load still acts
/// (build it with a zero load for the thesis's Section 2.5), and it must carry no noise of
/// its own.
///
/// ```
/// use geardyn::excitation::{Constant, DiffusionLoad};
/// use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
/// use geardyn::system::{DiffusionLoaded, State, System, WenYang};
///
/// let inner = WenYang::new(
///     SquareWave::new(8.0e8, 4.5e8, 4.0e-4, 0.6)?,
///     ViscousDamping::new(2.0e3)?,
///     Backlash::new(5.0e-5)?,
///     Constant::new(0.0)?,
/// );
/// let sys = DiffusionLoaded::new(inner, DiffusionLoad::new(0.0, 5.0e3, 2.0e4, 5.0e3)?)?;
/// let mut dx = State::<3>::zeros();
/// sys.drift_into(0.0, &State::<3>::new(0.0, 0.0, 2.0e4), &mut dx);
/// assert_eq!(dx[1], 2.0e4); // the load state drives the pair
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DiffusionLoaded<S> {
    inner: S,
    load: DiffusionLoad,
}

impl<S: StochasticSystem<2, 1> + LoadInput> DiffusionLoaded<S> {
    /// Drive `inner` by `load`; `inner` must have no noise of its own.
    pub fn new(inner: S, load: DiffusionLoad) -> Result<Self> {
        if inner.noise_kind() != NoiseKind::None {
            return Err(Error::Config(ConfigError::InnerModelNoisy {
                decorator: "DiffusionLoaded",
                noise: inner.noise_kind().name(),
            }));
        }
        Ok(Self { inner, load })
    }
    /// The inner model.
    pub fn inner(&self) -> &S {
        &self.inner
    }
    /// The load process.
    pub fn load(&self) -> DiffusionLoad {
        self.load
    }
    /// The state `(x0, v0, Φ(0))` with `Φ(0)` drawn from its initial distribution
    /// (one standard normal from `rng`).
    pub fn initial_state<R: Rng + ?Sized>(&self, x0: f64, v0: f64, rng: &mut R) -> State<3> {
        State::<3>::new(x0, v0, self.load.sample_initial(rng))
    }
}

impl<S: StochasticSystem<2, 1> + LoadInput> System<3> for DiffusionLoaded<S> {
    type Coeffs = S::Coeffs;
    const OBSERVABLES: &'static [&'static str] = S::OBSERVABLES;

    #[inline]
    fn coeffs(&self, t: f64) -> S::Coeffs {
        self.inner.coeffs(t)
    }

    #[inline]
    fn drift(&self, t: f64, c: &S::Coeffs, x: &State<3>, out: &mut State<3>) {
        let inner_x = State::<2>::new(x[0], x[1]);
        let mut inner_out = State::<2>::zeros();
        self.inner.drift(t, c, &inner_x, &mut inner_out);
        out[0] = inner_out[0];
        out[1] = inner_out[1] + self.inner.load_gain() * x[2];
        out[2] = self.load.drift();
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.inner.next_discontinuity(t)
    }

    fn observe(&self, t: f64, x: &State<3>, out: &mut [f64]) {
        self.inner.observe(t, &State::<2>::new(x[0], x[1]), out);
    }
}

impl<S: StochasticSystem<2, 1> + LoadInput> StochasticSystem<3, 1> for DiffusionLoaded<S> {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::additive_if(self.load.diffusion() > 0.0)
    }

    #[inline]
    fn diffusion(&self, _t: f64, _c: &S::Coeffs, _x: &State<3>, out: &mut SMatrix<f64, 3, 1>) {
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = self.load.diffusion();
    }
}
