//! Fixed-step schemes for stochastic differential equations
//! `dX = a(t, X) dt + B(t, X) dW` ([`crate::system::StochasticSystem`]).
//!
//! | scheme | noise it applies to | strong order | weak order | normals / step |
//! |---|---|---|---|---|
//! | [`EulerMaruyama`] (`em`) | any (Stratonovich via the Itô drift correction) | 1 additive, 0.5 multiplicative | 1 | `M` |
//! | [`SymplecticEuler`] (`sym_em`) | none, additive, Itô multiplicative | 1 additive, 0.5 multiplicative | 1 | `M` |
//! | [`StochasticHeun`] (`heun`) | none, additive, Stratonovich multiplicative | 1 | 1 (2 for constant additive `B`) | `M` |
//! | [`Milstein`] (`milstein`) | any (scalar / diagonal noise for order 1) | 1 | 1 | `M` |
//! | [`Sra1`] (`sra1`) | none, additive | 1.5 (2 observed on oscillators) | 2 | `2M` |
//! | [`Sra3`] (`sra3`) | none, additive | 1.5 (2 observed on oscillators) | 3 | `2M` |
//!
//! A scheme that does not apply to a system is refused with
//! [`ConfigError::SchemeNotApplicable`](crate::ConfigError::SchemeNotApplicable) before anything runs. References:
//! P. E. Kloeden, E. Platen, *Numerical Solution of Stochastic Differential Equations*,
//! Springer 1992; A. Rößler, "Runge–Kutta Methods for the Strong Approximation of
//! Solutions of Stochastic Differential Equations", SIAM J. Numer. Anal. 48(3):922–952,
//! 2010, doi:10.1137/09076636X. `docs/schemes.md` has the measured orders and the
//! stationary-density comparison.
//!
//! # Pieces
//!
//! * [`Increment`]: `(ΔW, I_(1,0))` of one step, drawn from an injected RNG with the exact
//!   joint law, and exactly concatenated ([`Increment::then`]).
//! * [`BrownianPath`]: fine increments on a uniform grid, coarsened exactly to any
//!   integer factor — the same realisation for every step size of a convergence study.
//! * [`SdeScheme`]: the batch-first step (`coeffs` once per stage time for a whole slice
//!   of paths, or for the ensemble's [`Lanes`]; each scheme's update written once for
//!   both).
//! * [`SdeSolver`] / [`Stepper`]: one path to an output grid from an RNG (which the
//!   stepper owns or borrows; the contract is [`crate::integrate::Stepper`]), with steps
//!   that land on every known discontinuity and output time; [`solve_on_path`]: one path on a
//!   stored Brownian path.
//!
//! # Reproducibility
//!
//! Every random number comes from the RNG the caller passes. Per step the drivers call
//! [`Increment::sample`] once, for the actual (possibly shortened) step length, which
//! draws `ξ1[0], (ξ2[0]), ξ1[1], (ξ2[1]), …` — `ξ2` only for schemes with
//! [`SdeScheme::NEEDS_I10`]. The same seed gives bit-identical results.

mod increment;
mod schemes;
mod solve;

pub use increment::{BrownianPath, Increment};
pub(crate) use schemes::step_lanes_per_path;
pub use schemes::{
    EulerMaruyama, Lanes, Milstein, SdeScheme, Sra1, Sra3, StochasticHeun, SymplecticEuler,
};
pub(crate) use solve::FixedSteps;

/// The scheme to use when there is no reason to choose another: SRA1. Every gear model of
/// the crate has additive noise, where SRA1 has strong order 2 on these oscillators and
/// keeps its stationary biases below 0.2 % for `ω h ≤ 0.05–0.1` (`ω` the natural
/// frequency in contact, damping ratios 0.1–0.5) and a few tenths of a percent at
/// `ω h = 0.2`, while explicit Euler–Maruyama inflates the stationary velocity variance by
/// `O(h)` (`docs/schemes.md`, where the validity is stated in `ω h` and `c h`).
pub type DefaultScheme = Sra1;
pub use solve::{solve_on_path, SdeSolver, Stepper};
