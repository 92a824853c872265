//! A run that started and failed.

use thiserror::Error;

use super::{num, Cause};

/// A run that started and failed: the state or a path became non-finite, a step budget
/// or the smallest step was reached, a quantity needed on the way was degenerate, or the
/// run was stopped.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RunError {
    /// A path of an ensemble became NaN or infinite (its state, or an observable at an
    /// output time; an observable of magnitude `2^512` or more counts as infinite, since
    /// its square would overflow the statistics).
    #[error("path {index} became non-finite at t = {}", num(.time))]
    NonFinitePath {
        /// Path index.
        index: u64,
        /// The step end at which it was first non-finite.
        time: f64,
    },
    /// The state became NaN or infinite during integration.
    #[error("state became non-finite at t = {}", num(.time))]
    NonFiniteState {
        /// Time at which the state was first non-finite.
        time: f64,
    },
    /// An adaptive integrator's step fell below the smallest admissible step.
    #[error("step size {} too small at t = {}", num(.step), num(.time))]
    StepSizeTooSmall {
        /// Time at which it happened.
        time: f64,
        /// The step that was too small.
        step: f64,
    },
    /// A step budget was exceeded (or would be: a fixed-step run that needs more steps
    /// than its budget is refused before it starts).
    #[error("more than {max_steps} steps needed before t = {}", num(.time))]
    TooManySteps {
        /// Time reached (or the end time of a refused run).
        time: f64,
        /// The budget.
        max_steps: usize,
    },
    /// A covariance matrix is singular or not positive definite, so the Gaussian density
    /// it would define does not exist (Eqs. 4.9–4.11: `σ1 > 0`, `σ2 > 0`, `|ρ| < 1`).
    #[error(
        "covariance [[{}, {}], [{}, {}]] is singular or not positive definite",
        num(.s11), num(.s12), num(.s12), num(.s22)
    )]
    SingularCovariance {
        /// Variance of the first component.
        s11: f64,
        /// Covariance of the two components.
        s12: f64,
        /// Variance of the second component.
        s22: f64,
    },
    /// Probability mass left the path-integration grid (or was lost to interpolation)
    /// beyond the admissible amount in one step.
    #[error(
        "probability mass {} left the grid in the step ending at t = {} (threshold {})",
        num(.lost), num(.time), num(.threshold)
    )]
    MassLeftGrid {
        /// Mass lost in the step (`1 −` the mass before renormalisation).
        lost: f64,
        /// The admissible loss per step.
        threshold: f64,
        /// The step end time.
        time: f64,
    },
    /// A reference value that a quantity is divided by is zero (a relative error against a
    /// zero reference, a ratio of table entries, a relative band around a zero level).
    #[error("`{name}` is zero at index {index}; it is used as a divisor")]
    ZeroReference {
        /// What the reference is.
        name: &'static str,
        /// Index of the (first) zero value.
        index: usize,
    },
    /// The perturbed and the reference trajectory of a two-trajectory Lyapunov estimate
    /// merged (their separation became 0): increase the separation.
    #[error("the perturbed and reference trajectories merged at t = {}: increase the separation", num(.time))]
    TrajectoriesMerged {
        /// End of the renormalisation interval at which it happened.
        time: f64,
    },
    /// The tangent vector of a Lyapunov estimate vanished or overflowed (its norm is 0 or
    /// not finite): shorten the renormalisation interval.
    #[error(
        "the tangent vector's norm is {} at t = {}: shorten the renormalisation interval",
        num(.norm), num(.time)
    )]
    TangentDegenerate {
        /// End of the renormalisation interval at which it happened.
        time: f64,
        /// The tangent vector's (scaled) norm.
        norm: f64,
    },
    /// The worker threads of a parallel run could not be started.
    #[error("could not start {threads} worker threads")]
    ThreadsUnavailable {
        /// The number of threads asked for.
        threads: usize,
    },
    /// An ensemble run was cancelled by its observer ([`crate::ensemble::Control::Cancel`]);
    /// nothing is returned of it.
    #[error("the ensemble run was cancelled after {paths_done} paths")]
    Cancelled {
        /// Paths finished when the run stopped.
        paths_done: u64,
    },
    /// Another process of a distributed ensemble (`ensemble::mpi`, feature `mpi`)
    /// failed: every other rank returns this, with the failing rank's message, so that no
    /// rank is left waiting.
    #[error("rank {rank} of the distributed run failed: {message}")]
    OnRank {
        /// The rank whose error this is (the one with the lowest failing path).
        rank: usize,
        /// Its error's message.
        message: String,
    },
    /// A checkpoint file could not be read, written or renamed (`ensemble::checkpoint`).
    #[error("checkpoint `{path}`: {source}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// The operating system's error (the [`source`](std::error::Error::source)).
        source: Cause,
    },
    /// A model evaluated by a study failed at the point where the study must start.
    #[error("the model cannot be evaluated at the starting point of `{study}`: {source}")]
    ModelFailed {
        /// The study.
        study: &'static str,
        /// The model's own error.
        source: Box<super::Error>,
    },
}
