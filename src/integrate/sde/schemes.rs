//! The fixed-step SDE schemes, batch-first.

use crate::error::ConfigError;
use nalgebra::{SMatrix, SVector};

mod additive;
mod lanes;

pub use lanes::Lanes;
pub(crate) use lanes::{per_path as step_lanes_per_path, Batch, Layout, Paths, Regs};

use super::Increment;
use crate::error::{Error, Result};
use crate::integrate::Clock;
use crate::system::{Calculus, NoiseKind, State, StochasticSystem};

#[inline]
fn refuse(scheme: &'static str, kind: NoiseKind, reason: &'static str) -> Error {
    Error::Config(ConfigError::SchemeNotApplicable {
        scheme,
        noise: kind.name(),
        reason,
    })
}

/// Whether the diffusion matrix does not depend on the state.
#[inline]
fn state_independent(kind: NoiseKind) -> bool {
    matches!(kind, NoiseKind::None | NoiseKind::Additive)
}

/// The evaluation times of the ends of a step `[t, t + h]`: just inside it, both ends
/// taken as one-sided ([`Clock::stage_times`]), so that coefficients which jump exactly
/// at a step's end — the drivers make steps land on every known discontinuity — are read
/// on the step's own side, whatever the rounding of the switch time.
#[inline]
fn stage_ends(t: f64, h: f64) -> (f64, f64) {
    Clock::stage_times(t, t + h, h, true, true)
}

/// The diffusion matrix of an additive-noise system at `t` (the state is ignored by
/// contract; a zero state is passed so that a batch and its single paths agree bit for bit).
#[inline]
fn additive_diffusion<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    c: &S::Coeffs,
) -> SMatrix<f64, N, M>
where
    S: StochasticSystem<N, M>,
{
    let mut b = SMatrix::<f64, N, M>::zeros();
    system.diffusion(t, c, &State::<N>::zeros(), &mut b);
    b
}

/// A fixed-step scheme for `dX = a(t, X) dt + B(t, X) dW`, advancing a whole batch of
/// paths over one step.
///
/// Batch-first: [`SdeScheme::step_batch`] computes the time-only coefficients
/// ([`crate::system::System::coeffs`]) once per stage time — and, for additive noise, the
/// diffusion matrix once per stage time — for the whole slice, then loops over the paths.
/// [`SdeScheme::step`] is the slice-of-one case, so a batch of `K` states with `K`
/// increments gives results bit-identical to `K` single steps. No step allocates.
///
/// The step methods do not validate anything (they are the hot path); the drivers in
/// [`crate::integrate::sde`] call [`SdeScheme::check`] once before running.
pub trait SdeScheme: Copy + core::fmt::Debug {
    /// Short name (`em`, `sym_em`, `heun`, `milstein`, `sra1`, `sra3`), used in errors.
    const NAME: &'static str;
    /// Whether the scheme reads [`Increment::i10`] (then the drivers draw `2M` normals per
    /// step instead of `M`).
    const NEEDS_I10: bool;

    /// Refuse, with [`ConfigError::SchemeNotApplicable`](crate::ConfigError::SchemeNotApplicable), a system whose noise kind the scheme
    /// does not handle (and validate scheme parameters against `N`).
    fn check<S, const N: usize, const M: usize>(&self, system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>;

    /// Advance every state of `xs` from `t` to `t + h` in place, path `i` driven by
    /// `increments[i]` (increments over exactly this step `h`). The two slices must have
    /// the same length (only the common prefix is advanced otherwise; debug builds
    /// assert it).
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>;

    /// The ensemble's batch step, on its lanes ([`Lanes`]). The default gathers each path
    /// and calls [`SdeScheme::step_batch`]; the crate's schemes run their one update on the
    /// lanes directly (for additive noise), which gives the same bits.
    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        lanes::generic(self, system, t, h, lanes);
    }

    /// Advance one state from `t` to `t + h` in place (the slice-of-one batch).
    #[inline]
    fn step<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        x: &mut State<N>,
        increment: &Increment<M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        self.step_batch(
            system,
            t,
            h,
            core::slice::from_mut(x),
            core::slice::from_ref(increment),
        );
    }
}

/// Euler–Maruyama: `X' = X + a(t, X) h + B(t, X) ΔW`.
///
/// Strong order 0.5 for multiplicative noise, 1 for additive noise; weak order 1
/// (Kloeden–Platen 1992, §10.2 and §14.1). It converges to the **Itô** solution. For a
/// system stated in the Stratonovich calculus it integrates the equivalent Itô SDE,
/// whose drift is `a + ½ Σ_k L^k b^k` with `L^k b^k = (∂b^k/∂x) b^k`
/// ([`StochasticSystem::milstein_term`]) — the exact Itô–Stratonovich drift conversion
/// `½ Σ_k Σ_j b^{jk} ∂_j b^{ik}`, valid for any noise structure. The scheme then has the
/// same orders for both readings.
///
/// On oscillators its stationary statistics are biased by `O(h)` (the velocity variance
/// is inflated); prefer [`Sra1`] or [`SymplecticEuler`] there.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EulerMaruyama;

impl SdeScheme for EulerMaruyama {
    const NAME: &'static str = "em";
    const NEEDS_I10: bool = false;

    fn check<S, const N: usize, const M: usize>(&self, _system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        Ok(())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        let kind = system.noise_kind();
        if state_independent(kind) {
            return additive::euler_maruyama(system, t, h, &mut Batch { xs, increments });
        }
        debug_assert_eq!(xs.len(), increments.len());
        let t = stage_ends(t, h).0;
        let c = system.coeffs(t);
        let stratonovich = kind == NoiseKind::Multiplicative(Calculus::Stratonovich);
        let mut a = State::<N>::zeros();
        let mut b = SMatrix::<f64, N, M>::zeros();
        let mut lb = SMatrix::<f64, N, M>::zeros();
        for (x, inc) in xs.iter_mut().zip(increments) {
            system.drift(t, &c, x, &mut a);
            system.diffusion(t, &c, x, &mut b);
            if stratonovich {
                system.milstein_term(t, &c, x, &b, &mut lb);
                a += lb.column_sum() * 0.5;
            }
            *x += a * h + b * inc.dw;
        }
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            additive::euler_maruyama(system, t, h, lanes);
        } else {
            lanes::generic(self, system, t, h, lanes);
        }
    }
}

/// Symplectic (semi-implicit) Euler–Maruyama for a state split into "positions"
/// `q = X[0..split)` and "momenta" `p = X[split..N)`:
///
/// ```text
/// p' = p + a_p(t, q, p) h  + B_p(t, X) ΔW
/// q' = q + a_q(t, q, p') h + B_q(t, X) ΔW
/// ```
///
/// The momenta are updated by Euler–Maruyama first; the positions then use the drift
/// evaluated at the partially updated state `(q, p')` (at the same time `t`). For an
/// oscillator `x' = v, v' = f(t, x, v) + σ ξ` with `split = 1` this is the classic
/// symplectic Euler `v' = v + f h + σ ΔW`, `x' = x + v' h`.
///
/// Strong order 1 for additive noise (0.5 for multiplicative, Itô), weak order 1; for
/// mechanical systems its long-run statistics are much better than Euler–Maruyama's
/// (it does not pump energy into an undamped oscillator). Itô calculus; a
/// Stratonovich-multiplicative system is refused. See e.g. Milstein–Tretyakov,
/// *Stochastic Numerics for Mathematical Physics* (2004), ch. 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymplecticEuler {
    split: usize,
}

impl SymplecticEuler {
    /// Positions are the components `[0, split)`; [`SdeScheme::check`] requires
    /// `1 <= split < N`.
    pub const fn new(split: usize) -> Self {
        Self { split }
    }

    /// The split index.
    pub const fn split(&self) -> usize {
        self.split
    }
}

impl Default for SymplecticEuler {
    /// `split = 1`: a single-degree-of-freedom oscillator `(x, v)`.
    fn default() -> Self {
        Self::new(1)
    }
}

impl SdeScheme for SymplecticEuler {
    const NAME: &'static str = "sym_em";
    const NEEDS_I10: bool = false;

    fn check<S, const N: usize, const M: usize>(&self, system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        let kind = system.noise_kind();
        if kind == NoiseKind::Multiplicative(Calculus::Stratonovich) {
            return Err(refuse(
                Self::NAME,
                kind,
                "it converges to the Itô solution; use `heun` or `milstein`",
            ));
        }
        if self.split == 0 || self.split >= N {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "split",
                value: self.split as f64,
                range: "[1, N) (N = state dimension)",
            }));
        }
        Ok(())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            let batch = &mut Batch { xs, increments };
            return additive::symplectic_euler(self.split, system, t, h, batch);
        }
        debug_assert_eq!(xs.len(), increments.len());
        let t = stage_ends(t, h).0;
        let split = self.split.min(N);
        let c = system.coeffs(t);
        let mut a = State::<N>::zeros();
        let mut b = SMatrix::<f64, N, M>::zeros();
        for (x, inc) in xs.iter_mut().zip(increments) {
            system.drift(t, &c, x, &mut a);
            system.diffusion(t, &c, x, &mut b);
            let noise: SVector<f64, N> = b * inc.dw;
            for i in split..N {
                x[i] += a[i] * h + noise[i];
            }
            system.drift(t, &c, x, &mut a);
            for i in 0..split {
                x[i] += a[i] * h + noise[i];
            }
        }
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            additive::symplectic_euler(self.split, system, t, h, lanes);
        } else {
            lanes::generic(self, system, t, h, lanes);
        }
    }
}

/// Stochastic Heun (predictor–corrector, trapezoidal), for the **Stratonovich** reading:
///
/// ```text
/// X̃  = X + a(t, X) h + B(t, X) ΔW
/// X' = X + ½ [a(t, X) + a(t+h, X̃)] h + ½ [B(t, X) + B(t+h, X̃)] ΔW
/// ```
///
/// For additive noise (where Itô = Stratonovich) it is the plain Heun predictor–corrector
/// with `½ [B(t) + B(t+h)] ΔW`. Strong order 1 for additive and for commutative
/// Stratonovich noise, weak order 1 in general (2 for additive noise with constant `B`)
/// (Kloeden–Platen 1992, §11.1 and §15.1; Rümelin 1982). An Itô-multiplicative system is
/// refused: Heun converges to the Stratonovich solution.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StochasticHeun;

impl SdeScheme for StochasticHeun {
    const NAME: &'static str = "heun";
    const NEEDS_I10: bool = false;

    fn check<S, const N: usize, const M: usize>(&self, system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        let kind = system.noise_kind();
        if kind == NoiseKind::Multiplicative(Calculus::Ito) {
            return Err(refuse(
                Self::NAME,
                kind,
                "it converges to the Stratonovich solution; use `em` or `milstein`",
            ));
        }
        Ok(())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            return additive::heun(system, t, h, &mut Batch { xs, increments });
        }
        debug_assert_eq!(xs.len(), increments.len());
        let (t, t1) = stage_ends(t, h);
        let c0 = system.coeffs(t);
        let c1 = system.coeffs(t1);
        let mut a0 = State::<N>::zeros();
        let mut a1 = State::<N>::zeros();
        let mut b0 = SMatrix::<f64, N, M>::zeros();
        let mut b1 = SMatrix::<f64, N, M>::zeros();
        for (x, inc) in xs.iter_mut().zip(increments) {
            system.drift(t, &c0, x, &mut a0);
            system.diffusion(t, &c0, x, &mut b0);
            let pred = *x + a0 * h + b0 * inc.dw;
            system.drift(t1, &c1, &pred, &mut a1);
            system.diffusion(t1, &c1, &pred, &mut b1);
            *x += (a0 + a1) * (0.5 * h) + (b0 + b1) * (0.5 * inc.dw);
        }
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            additive::heun(system, t, h, lanes);
        } else {
            lanes::generic(self, system, t, h, lanes);
        }
    }
}

/// Milstein for diagonal / commutative noise, in the calculus the system states:
///
/// ```text
/// Itô:           X' = X + a h + B ΔW + ½ Σ_k L^k b^k (ΔW_k² − h)
/// Stratonovich:  X' = X + a h + B ΔW + ½ Σ_k L^k b^k ΔW_k²
/// ```
///
/// with `L^k b^k = (∂b^k/∂x) b^k` from [`StochasticSystem::milstein_term`] (a central
/// finite difference unless the system overrides it). Strong order 1, weak order 1
/// (Kloeden–Platen 1992, §10.3). Only the terms `L^k b^k` are kept: the scheme has order
/// 1 for scalar noise (`M = 1`) and diagonal noise (`b^k = σ_k(x_k) e_k`); for other
/// commutative noise the mixed terms `L^j b^k`, `j ≠ k`, are omitted and the strong
/// order drops to 0.5. For additive noise it is Euler–Maruyama.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Milstein;

impl SdeScheme for Milstein {
    const NAME: &'static str = "milstein";
    const NEEDS_I10: bool = false;

    fn check<S, const N: usize, const M: usize>(&self, _system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        Ok(())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        let kind = system.noise_kind();
        if state_independent(kind) {
            EulerMaruyama.step_batch(system, t, h, xs, increments);
            return;
        }
        debug_assert_eq!(xs.len(), increments.len());
        let t = stage_ends(t, h).0;
        let shift = if kind == NoiseKind::Multiplicative(Calculus::Ito) {
            h
        } else {
            0.0
        };
        let c = system.coeffs(t);
        let mut a = State::<N>::zeros();
        let mut b = SMatrix::<f64, N, M>::zeros();
        let mut lb = SMatrix::<f64, N, M>::zeros();
        for (x, inc) in xs.iter_mut().zip(increments) {
            system.drift(t, &c, x, &mut a);
            system.diffusion(t, &c, x, &mut b);
            system.milstein_term(t, &c, x, &b, &mut lb);
            let w2: SVector<f64, M> = inc.dw.map(|w| 0.5 * (w * w - shift));
            *x += a * h + b * inc.dw + lb * w2;
        }
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        if state_independent(system.noise_kind()) {
            additive::euler_maruyama(system, t, h, lanes);
        } else {
            lanes::generic(self, system, t, h, lanes);
        }
    }
}

/// Refuse multiplicative noise for an additive-noise scheme.
fn additive_only(scheme: &'static str, kind: NoiseKind) -> Result<()> {
    if state_independent(kind) {
        Ok(())
    } else {
        Err(refuse(
            scheme,
            kind,
            "it is an additive-noise scheme (B may depend on t only); use `milstein`, `heun` or `em`",
        ))
    }
}

/// Rößler's SRA1, the two-stage stochastic Runge–Kutta method for additive noise
/// `dX = a(t, X) dt + B(t) dW` (Rößler 2010, doi:10.1137/09076636X; tableau and step as in
/// StochasticDiffEq.jl's `SRA1`). With `χ = I_(1,0)/h`:
///
/// ```text
/// k1 = h a(t, X)
/// k2 = h a(t + ¾h, X + ¾ k1 + (3/2) B(t+h) χ)
/// X' = X + k1/3 + (2/3) k2 + [B(t) − B(t+h)] χ + B(t+h) ΔW
/// ```
///
/// Strong order 1.5 and weak order 2 for additive noise; on oscillators with the noise on
/// the velocity and a drift linear in the velocity the observed strong order is 2.
/// Multiplicative noise is refused. Needs `I_(1,0)`: `2M` normals per step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sra1;

impl SdeScheme for Sra1 {
    const NAME: &'static str = "sra1";
    const NEEDS_I10: bool = true;

    fn check<S, const N: usize, const M: usize>(&self, system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        additive_only(Self::NAME, system.noise_kind())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        additive::sra1(system, t, h, &mut Batch { xs, increments });
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        additive::sra1(system, t, h, lanes);
    }
}

/// Rößler's SRA3, the three-stage stochastic Runge–Kutta method for additive noise
/// (Rößler 2010, doi:10.1137/09076636X; tableau as in StochasticDiffEq.jl's
/// `constructSRA3`). With `χ = I_(1,0)/h`:
///
/// ```text
/// k1 = a(t, X)
/// k2 = a(t + h,  X + h k1)
/// k3 = a(t + h/2, X + h (k1 + k2)/4 + [B(t+h) + ½ B(t)] χ)
/// X' = X + h (k1/6 + k2/6 + (2/3) k3) + [B(t) − B(t+h)] χ + B(t+h) ΔW
/// ```
///
/// Strong order 1.5 and weak order 3 for additive noise (its deterministic part is
/// Kutta's third-order rule). Multiplicative noise is refused. Needs `I_(1,0)`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sra3;

impl SdeScheme for Sra3 {
    const NAME: &'static str = "sra3";
    const NEEDS_I10: bool = true;

    fn check<S, const N: usize, const M: usize>(&self, system: &S) -> Result<()>
    where
        S: StochasticSystem<N, M>,
    {
        additive_only(Self::NAME, system.noise_kind())
    }

    #[inline]
    fn step_batch<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        xs: &mut [State<N>],
        increments: &[Increment<M>],
    ) where
        S: StochasticSystem<N, M>,
    {
        additive::sra3(system, t, h, &mut Batch { xs, increments });
    }

    #[inline]
    fn step_lanes<S, const N: usize, const M: usize>(
        &self,
        system: &S,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        additive::sra3(system, t, h, lanes);
    }
}
