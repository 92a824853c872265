//! Systems: the SDE/ODE abstraction and the ready compositions of the thesis models.
//!
//! A system is `dX = a(t, X) dt + B(t, X) dW` on a fixed-size state
//! `X ∈ ℝᴺ` with `M` independent Wiener channels. Deterministic systems have a
//! zero diffusion.
//!
//! # Time-only coefficients
//!
//! Every path of an ensemble batch shares the time grid, so whatever the drift needs that
//! depends on `t` alone — the forcing `f0 + f1 cos Ωt`, the mesh stiffness level, the
//! kinematic roll angle, the driving-speed harmonics — is computed once per stage by
//! [`System::coeffs`] and handed to [`System::drift`] together with each path's state.
//! A single-path integrator simply calls both in turn ([`System::drift_into`]).
//!
//! # Discontinuities
//!
//! Stiffness switches and other jumps whose times are known in advance are reported by
//! [`System::next_discontinuity`]; every integrator in [`crate::integrate`] makes its
//! steps land on them, which is what keeps the nominal order of a scheme on a
//! square-wave mesh stiffness.
//!
//! # Composition
//!
//! The ready models are deterministic ([`Deterministic`]); noise and extra states are
//! decorators that forward the model's [`System`] methods: [`LoadNoise`] (white noise on
//! the load, [`LoadInput::with_noise`]), [`DiffusionLoaded`] (a diffusion load as a state)
//! and [`ParametricNoise`] (noise on damping and stiffness). A composition's
//! discontinuities are the [`earliest`] of its parts'. A model of one's own is a few lines
//! with [`from_fn`], or an `impl System` that keeps the default observables (the state,
//! [`state_names`]).

use nalgebra::{SMatrix, SVector};

#[macro_use]
mod forward;

mod diffusion_loaded;
mod discontinuity;
mod family;
mod friction_pair;
mod from_fn;
mod general;
mod linearise;
mod load_noise;
mod parametric;
mod pinion;
mod speed_driven;
mod stochastic_speed;
mod transverse_torsional;
mod two_dof;
mod wen_yang;

pub use diffusion_loaded::DiffusionLoaded;
pub use discontinuity::earliest;
pub use family::{Family, SystemFamily};
pub use friction_pair::{FrictionPair, FrictionPairCoeffs};
pub use from_fn::{from_fn, FromFn, Observables, StateObservables};
pub use general::{
    Coefficients, FrictionCoefficients, FrictionTimeCoeffs, GeneralCoeffs, GeneralPair, PinionAngle,
};
pub use linearise::{Equivalent, GaussianRestoring, Linearisation, Linearise};
pub use load_noise::{Deterministic, LoadInput, LoadNoise};
pub use parametric::{MeshForces, ParametricNoise};
pub use pinion::KinematicPinion;
pub use speed_driven::{LeverArm, LeverForm, SpeedDrivenCoeffs, SpeedDrivenPair};
pub use stochastic_speed::{StochasticSpeedCoeffs, StochasticSpeedPair};
pub use transverse_torsional::{Rotor, TransverseTorsional, BEARING_OBSERVABLES};
pub use two_dof::{TwoDofCoeffs, TwoDofFrictionPair};
pub use wen_yang::{WenYang, WenYangCoeffs};

/// State vector of a system with `N` components.
pub type State<const N: usize> = SVector<f64, N>;

/// Deterministic part of a system: the drift `a(t, X)` and what an integrator must know
/// about it.
///
/// # Example
///
/// A damped linear oscillator `ẍ + c ẋ + k x = 0`, written by hand:
///
/// ```
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Oscillator { c: f64, k: f64 }
///
/// impl System<2> for Oscillator {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -self.c * x[1] - self.k * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out[0] = x[0];
///         out[1] = x[1];
///     }
/// }
///
/// let sys = Oscillator { c: 0.1, k: 4.0 };
/// let mut dx = State::<2>::zeros();
/// sys.drift_into(0.0, &State::<2>::new(1.0, 0.0), &mut dx);
/// assert_eq!(dx, State::<2>::new(0.0, -4.0));
/// ```
///
/// A system is `Debug` (as every part of the crate is): the ensemble hashes its `Debug`
/// text into the fingerprint of its statistics, so that shards of systems that differ in
/// any parameter do not merge ([`crate::ensemble::Fingerprint`]).
pub trait System<const N: usize>: core::fmt::Debug {
    /// Quantities that depend on time alone, shared by every path of a batch at one instant.
    type Coeffs: Copy + core::fmt::Debug;

    /// Names of the observables [`System::observe`] writes, in order. The default names
    /// the state components `x0, x1, …` ([`state_names`]).
    const OBSERVABLES: &'static [&'static str] = state_names(N);

    /// The time-only coefficients at `t`.
    fn coeffs(&self, t: f64) -> Self::Coeffs;

    /// The drift `a(t, x)` written into `out`, given the coefficients `c = self.coeffs(t)`.
    fn drift(&self, t: f64, c: &Self::Coeffs, x: &State<N>, out: &mut State<N>);

    /// The drift of a batch of states stored as lanes (structure of arrays): `x[i][p]` is
    /// component `i` of path `p`, and `out[i][p]` receives component `i` of `a(t, x_p)`,
    /// given `c = self.coeffs(t)`. Every lane has the same length (the batch size).
    ///
    /// The ensemble's batch kernels call this once per stage. The default gathers each path
    /// into a [`State`] and calls [`System::drift`], so it equals `drift` bit for bit; a
    /// system overrides it with a loop over the lanes that the compiler can vectorise
    /// (branch-free, no calls that are not inlined), which must give the same bits.
    ///
    /// ```
    /// use geardyn::presets;
    /// use geardyn::system::{State, System};
    ///
    /// let ref1 = presets::ref1()?;
    /// let c = ref1.coeffs(0.0);
    /// let (x0, x1) = ([1e-4, -2e-4, 0.0], [0.3, 0.0, -0.1]);
    /// let (mut a0, mut a1) = ([0.0; 3], [0.0; 3]);
    /// ref1.drift_lanes(0.0, &c, [&x0, &x1], [&mut a0, &mut a1]);
    /// let mut a = State::<2>::zeros();
    /// ref1.drift(0.0, &c, &State::<2>::new(x0[1], x1[1]), &mut a);
    /// assert_eq!((a0[1], a1[1]), (a[0], a[1]));
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    #[inline]
    fn drift_lanes(&self, t: f64, c: &Self::Coeffs, x: [&[f64]; N], out: [&mut [f64]; N]) {
        let n = out.iter().map(|lane| lane.len()).min().unwrap_or(0);
        let mut state = State::<N>::zeros();
        let mut a = State::<N>::zeros();
        let mut out = out;
        for p in 0..n {
            for (s, lane) in state.iter_mut().zip(&x) {
                *s = lane[p];
            }
            self.drift(t, c, &state, &mut a);
            for (lane, v) in out.iter_mut().zip(a.iter()) {
                lane[p] = *v;
            }
        }
    }

    /// The drift at `(t, x)`: [`System::coeffs`] followed by [`System::drift`].
    #[inline]
    fn drift_into(&self, t: f64, x: &State<N>, out: &mut State<N>) {
        let c = self.coeffs(t);
        self.drift(t, &c, x, out);
    }

    /// The first time strictly after `t` at which the drift or the diffusion jumps
    /// (a stiffness switch, a forcing jump), or `None` if there is none.
    #[inline]
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let _ = t;
        None
    }

    /// All known discontinuity times in the open interval `(t0, t1)`, in increasing order.
    fn discontinuities(&self, t0: f64, t1: f64) -> Discontinuities<'_, Self, N>
    where
        Self: Sized,
    {
        Discontinuities {
            system: self,
            t: t0,
            end: t1,
        }
    }

    /// The observables at `(t, x)` written into `out` (length `OBSERVABLES.len()`). The
    /// default copies the state, matching the default [`System::OBSERVABLES`].
    #[inline]
    fn observe(&self, t: f64, x: &State<N>, out: &mut [f64]) {
        let _ = t;
        for (o, xi) in out.iter_mut().zip(x.iter()) {
            *o = *xi;
        }
    }

    /// The Jacobian–vector product `J(t, x) v = (∂a/∂x)(t, x) v` written into `out`: the
    /// tangent dynamics `v̇ = J v` of the variational equation (Lyapunov exponents).
    ///
    /// The default is a central difference along `v`,
    /// `[a(t, x + ε v) − a(t, x − ε v)] / (2ε)`, `ε = ∛ε_mach (1 + ‖x‖∞) / ‖v‖∞` (as the
    /// default of [`StochasticSystem::milstein_term`]; two drift evaluations, one
    /// coefficient evaluation); zero for `v = 0`. A system that knows its Jacobian should
    /// override it.
    #[inline]
    fn jvp_into(&self, t: f64, x: &State<N>, v: &State<N>, out: &mut State<N>) {
        // ∛(f64::EPSILON)
        const CBRT_EPS: f64 = 6.055_454_452_393_34e-6;
        let nv = v.amax();
        if nv > 0.0 {
            let eps = CBRT_EPS * (1.0 + x.amax()) / nv;
            let c = self.coeffs(t);
            let mut fm = State::<N>::zeros();
            self.drift(t, &c, &(x + v * eps), out);
            self.drift(t, &c, &(x - v * eps), &mut fm);
            *out = (*out - fm) / (2.0 * eps);
        } else {
            out.fill(0.0);
        }
    }
}

/// Names of the state components, `x0, x1, …`, up to `x31`.
///
/// The default [`System::OBSERVABLES`] of an `N`-state system; a system with more than
/// 32 components names its observables itself (using the default there
/// fails to compile).
///
/// ```
/// use geardyn::system::state_names;
/// assert_eq!(state_names(3), ["x0", "x1", "x2"]);
/// ```
pub const fn state_names(n: usize) -> &'static [&'static str] {
    STATE_NAMES.split_at(n).0
}

/// The names [`state_names`] draws from.
const STATE_NAMES: &[&str] = &[
    "x0", "x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8", "x9", "x10", "x11", "x12", "x13", "x14",
    "x15", "x16", "x17", "x18", "x19", "x20", "x21", "x22", "x23", "x24", "x25", "x26", "x27",
    "x28", "x29", "x30", "x31",
];

/// Iterator over the known discontinuity times of a system in an interval
/// (see [`System::discontinuities`]).
#[derive(Debug, Clone)]
pub struct Discontinuities<'a, S, const N: usize> {
    system: &'a S,
    t: f64,
    end: f64,
}

impl<S: System<N>, const N: usize> Iterator for Discontinuities<'_, S, N> {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        let next = self.system.next_discontinuity(self.t)?;
        if next < self.end && next > self.t {
            self.t = next;
            Some(next)
        } else {
            self.t = self.end;
            None
        }
    }
}

/// How a system's noise enters, which decides the schemes that apply to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum NoiseKind {
    /// No noise at all: an ODE.
    None,
    /// Additive noise: `B` depends on `t` only. Itô and Stratonovich readings coincide.
    Additive,
    /// Multiplicative noise: `B` depends on the state, read in the stated calculus.
    Multiplicative(Calculus),
}

impl NoiseKind {
    /// The kind as text, as it appears in error messages
    /// ([`ConfigError::SchemeNotApplicable`](crate::ConfigError::SchemeNotApplicable)).
    ///
    /// ```
    /// use geardyn::system::{Calculus, NoiseKind};
    /// assert_eq!(NoiseKind::Additive.name(), "additive");
    /// assert_eq!(NoiseKind::Multiplicative(Calculus::Ito).name(), "multiplicative (Itô)");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "no",
            Self::Additive => "additive",
            Self::Multiplicative(Calculus::Ito) => "multiplicative (Itô)",
            Self::Multiplicative(Calculus::Stratonovich) => "multiplicative (Stratonovich)",
        }
    }
    /// [`NoiseKind::Additive`] if `noisy`, else [`NoiseKind::None`]: the kind of a system
    /// whose noise is additive with a given intensity.
    pub(crate) fn additive_if(noisy: bool) -> Self {
        if noisy {
            Self::Additive
        } else {
            Self::None
        }
    }
}

/// The stochastic calculus in which a multiplicative-noise SDE is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Calculus {
    /// Itô.
    Ito,
    /// Stratonovich.
    Stratonovich,
}

/// A system with noise: `dX = a(t, X) dt + B(t, X) dW`, `B ∈ ℝ^{N×M}`.
///
/// The drift comes from [`System`]; this trait adds the diffusion matrix, whose columns
/// are the `M` noise channels.
pub trait StochasticSystem<const N: usize, const M: usize>: System<N> {
    /// How the noise enters.
    fn noise_kind(&self) -> NoiseKind;

    /// The diffusion matrix `B(t, x)` written into `out`, given `c = self.coeffs(t)`.
    /// For additive noise `x` is ignored.
    fn diffusion(&self, t: f64, c: &Self::Coeffs, x: &State<N>, out: &mut SMatrix<f64, N, M>);

    /// The Milstein terms `L^k b^k = (∂b^k/∂x) b^k` of every noise channel `k` (the
    /// derivative of the diffusion column `b^k` along itself) written into column `k` of
    /// `out`, given `c = self.coeffs(t)` and `b = B(t, x)`.
    ///
    /// Used by the Milstein scheme and by the Itô correction `½ Σ_k L^k b^k` of a
    /// Stratonovich drift. The default is a central finite difference along `b^k`,
    /// `[b^k(x + ε b^k) − b^k(x − ε b^k)] / (2ε)`, with `ε` chosen so that the
    /// perturbation of `x` is `∛(f64::EPSILON) · (1 + ‖x‖_∞)` in the max norm (truncation
    /// and rounding errors balanced: relative error of order `1e-10` for a smooth `B`). It
    /// costs two diffusion evaluations per channel; a system that knows the derivative
    /// should override it. For additive noise the terms are zero and the schemes skip
    /// this call.
    #[inline]
    fn milstein_term(
        &self,
        t: f64,
        c: &Self::Coeffs,
        x: &State<N>,
        b: &SMatrix<f64, N, M>,
        out: &mut SMatrix<f64, N, M>,
    ) {
        // ∛(f64::EPSILON)
        const CBRT_EPS: f64 = 6.055_454_452_393_34e-6;
        let scale = 1.0 + x.amax();
        let mut plus = SMatrix::<f64, N, M>::zeros();
        let mut minus = SMatrix::<f64, N, M>::zeros();
        for k in 0..M {
            let col = b.column(k);
            let norm = col.amax();
            if norm == 0.0 {
                out.column_mut(k).fill(0.0);
                continue;
            }
            if !norm.is_finite() {
                out.column_mut(k).fill(f64::NAN);
                continue;
            }
            let eps = CBRT_EPS * scale / norm;
            let xp = x + col * eps;
            let xm = x - col * eps;
            self.diffusion(t, c, &xp, &mut plus);
            self.diffusion(t, c, &xm, &mut minus);
            let inv = 0.5 / eps;
            for i in 0..N {
                out[(i, k)] = (plus[(i, k)] - minus[(i, k)]) * inv;
            }
        }
    }
}

/// Index of the observables every gear-pair composition reports, in this order:
/// relative displacement δ, relative velocity δ̇, contact (elastic + damping) force
/// per unit of the model's mass normalisation.
pub const GEAR_OBSERVABLES: &[&str] = &["delta", "delta_dot", "contact_force"];
