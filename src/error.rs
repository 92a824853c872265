//! Errors: one tree for the whole crate.
//!
//! [`Error`](enum@Error) has one variant per category, each holding that category's own enum:
//!
//! | category | enum | meaning |
//! |---|---|---|
//! | [`Error::Config`] | [`ConfigError`] | invalid input, found before anything runs |
//! | [`Error::Run`] | [`RunError`] | a run that started and failed (non-finite state, step budget, singular covariance, cancellation, …) |
//! | [`Error::Merge`] | [`MergeError`] | shards or accumulators that cannot be combined, or a stored shard that breaks its invariants |
//! | [`Error::Data`] | [`DataError`] | text the crate reads that does not have the expected form |
//!
//! Every variant carries the values involved (the parameter's name and the offending
//! value, the sizes or ranges that disagree), so a caller can match on the kind and a
//! message such as `parameter `backlash` must be finite, got NaN` can be acted on
//! without a debugger. Each category converts into [`Error`](enum@Error) with `?` or `.into()`.
//! Floats in messages are shown by [`Num`] (`1e-5`, not `0.00001`).
//!
//! ```
//! use geardyn::{ConfigError, Error};
//! let e: Error = ConfigError::NotPositive { name: "step", value: -1e-5 }.into();
//! assert!(e.is_config());
//! assert!(matches!(e, Error::Config(ConfigError::NotPositive { name: "step", .. })));
//! assert_eq!(e.to_string(), "parameter `step` must be > 0, got -1e-5");
//! ```

use core::fmt;
use thiserror::Error;

/// The crate's result type.
pub type Result<T> = core::result::Result<T, Error>;

/// An `f64` shown readably: scientific notation (`1e-5`, `2.5e6`) for a non-zero
/// magnitude below `1e-3` or at least `1e6`, plain decimal (`0.25`, `-3`, `1000`) otherwise;
/// `NaN`, `inf` and `-inf` as such. Every error message shows its floats this way.
///
/// ```
/// use geardyn::error::Num;
/// assert_eq!(Num(1e-5).to_string(), "1e-5");
/// assert_eq!(Num(0.25).to_string(), "0.25");
/// assert_eq!(Num(2.5e6).to_string(), "2.5e6");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if x.is_finite() && x != 0.0 && !(1e-3..1e6).contains(&a) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

/// [`Num`] of a field (for the messages below).
#[inline]
fn num(x: &f64) -> Num {
    Num(*x)
}

/// A range of path indices `[start, end)`, shown as such.
struct Span<'a>(&'a (u64, u64));

impl fmt::Display for Span<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {})", self.0 .0, self.0 .1)
    }
}

/// Histogram bins `(low, high, bins)`, shown as `n bins on [low, high)`.
struct Bins<'a>(&'a (f64, f64, usize));

impl fmt::Display for Bins<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, hi, n) = *self.0;
        write!(f, "{n} bins on [{}, {})", Num(lo), Num(hi))
    }
}

/// A grid axis `(first node, spacing, nodes)`.
struct Axis<'a>(&'a (f64, f64, usize));

impl fmt::Display for Axis<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, h, n) = *self.0;
        write!(f, "{n} nodes from {} spaced {}", Num(lo), Num(h))
    }
}

/// Every error the crate returns, by category.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// Invalid input, found before anything runs.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A run that started and failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Shards or accumulators that cannot be combined, or a stored shard that breaks its
    /// invariants: nothing was merged.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// Text the crate reads that does not have the expected form.
    #[error(transparent)]
    Data(#[from] DataError),
}

impl Error {
    /// Invalid input ([`Error::Config`]): fix the arguments; nothing ran.
    pub fn is_config(&self) -> bool {
        matches!(self, Error::Config(_))
    }
    /// A failed run ([`Error::Run`]).
    pub fn is_run(&self) -> bool {
        matches!(self, Error::Run(_))
    }
    /// A failed merge or an invalid stored shard ([`Error::Merge`]).
    pub fn is_merge(&self) -> bool {
        matches!(self, Error::Merge(_))
    }
    /// Unreadable text ([`Error::Data`]).
    pub fn is_data(&self) -> bool {
        matches!(self, Error::Data(_))
    }
}

/// Invalid input, found before anything runs: a parameter, a size, a time grid, or parts
/// that cannot be combined.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A parameter was NaN or infinite.
    #[error("parameter `{name}` must be finite, got {}", num(.value))]
    NotFinite {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be strictly positive was zero or negative.
    #[error("parameter `{name}` must be > 0, got {}", num(.value))]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be non-negative was negative.
    #[error("parameter `{name}` must be >= 0, got {}", num(.value))]
    Negative {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter lies outside its admissible interval.
    #[error("parameter `{name}` = {} lies outside its admissible range {range}", num(.value))]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The admissible range, as text (e.g. `[0, 0.5)`).
        range: &'static str,
    },
    /// A count (number of teeth, of harmonics, of points) is too small.
    #[error("count `{name}` must be at least {min}, got {value}")]
    TooFew {
        /// Parameter name.
        name: &'static str,
        /// Offending count.
        value: usize,
        /// Smallest admissible count.
        min: usize,
    },
    /// A size that comes from the caller — bins, grid nodes, saved samples, steps of a
    /// stored path, operator weights, or a product of them — exceeds the library's limit
    /// for it (`crate::limits`). Checked before anything is allocated.
    #[error("`{name}` = {value} exceeds the limit {limit}")]
    TooLarge {
        /// What is counted.
        name: &'static str,
        /// The size asked for (`u128::MAX` when even that overflows).
        value: u128,
        /// The largest admissible size.
        limit: u128,
    },
    /// Two lengths that must agree do not.
    #[error("`{name}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// Parameter name.
        name: &'static str,
        /// Length supplied.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// A sequence that must be strictly increasing is not (at `index`).
    #[error("`{name}` must be strictly increasing; element {index} = {} is not", num(.value))]
    NotIncreasing {
        /// Parameter name.
        name: &'static str,
        /// Index of the first offending element.
        index: usize,
        /// The offending element.
        value: f64,
    },
    /// A time interval is empty or reversed.
    #[error("empty or reversed time interval [{}, {}]", num(.start), num(.end))]
    EmptyInterval {
        /// Start of the interval.
        start: f64,
        /// End of the interval.
        end: f64,
    },
    /// A time step is larger than the span it must fit in.
    #[error("time step {} is larger than {what}, {}", num(.step), num(.horizon))]
    StepLargerThanHorizon {
        /// The step.
        step: f64,
        /// The span the step must fit in (an interval's length, the smallest spacing of
        /// the output times, a renormalisation interval, …).
        horizon: f64,
        /// What the span is, as text (e.g. `the smallest output spacing`).
        what: &'static str,
    },
    /// A requested time lies outside the data or the integration horizon.
    #[error("time {} lies outside [{}, {}]", num(.time), num(.start), num(.end))]
    TimeOutOfRange {
        /// The requested time.
        time: f64,
        /// Start of the admissible range.
        start: f64,
        /// End of the admissible range.
        end: f64,
    },
    /// An index (of a state component, an observable, a histogram) is out of range.
    #[error("index `{name}` = {index} is out of range (length {len})")]
    IndexOutOfRange {
        /// What is indexed.
        name: &'static str,
        /// The offending index.
        index: usize,
        /// The number of valid indices.
        len: usize,
    },
    /// A time that is not one of the output times (up to rounding); `nearest` is the
    /// output time closest to it.
    #[error("time {} is not an output time (the nearest is {})", num(.time), num(.nearest))]
    NotAnOutputTime {
        /// The requested time.
        time: f64,
        /// The nearest output time.
        nearest: f64,
    },
    /// A name (of an observable) that is not among the names known.
    #[error("no {what} is called `{name}`")]
    UnknownName {
        /// What is named (`observable`).
        what: &'static str,
        /// The name asked for.
        name: String,
    },
    /// A statistic that was not requested for an observable (a quantile sketch of an
    /// observable without [`crate::ensemble::EnsembleConfig::quantiles`]).
    #[error("no {what} was requested for `{name}`")]
    NotRequested {
        /// What was not requested (`quantile sketch`).
        what: &'static str,
        /// The observable's name.
        name: String,
    },
    /// A matrix that must be symmetric is not (beyond the stated tolerance).
    #[error("`{name}` is not symmetric: {} above the diagonal, {} below", num(.upper), num(.lower))]
    NotSymmetric {
        /// The matrix.
        name: &'static str,
        /// The entry above the diagonal.
        upper: f64,
        /// The entry below it.
        lower: f64,
    },
    /// A numerical scheme was asked to integrate a system whose noise it does not handle
    /// (it would converge to the wrong solution, or not at the stated order).
    #[error("scheme `{scheme}` does not apply to {noise} noise: {reason}")]
    SchemeNotApplicable {
        /// The scheme's name (e.g. `sra1`).
        scheme: &'static str,
        /// The system's noise kind, as text (e.g. `multiplicative (Itô)`).
        noise: &'static str,
        /// Why, and what to use instead.
        reason: &'static str,
    },
    /// A model does not provide what a method needs (e.g. the Gaussian expectations of
    /// statistical linearisation).
    #[error("{method} is not available for this model: {reason}")]
    NotSupported {
        /// The method asked for.
        method: &'static str,
        /// What is missing, and what to do instead.
        reason: &'static str,
    },
    /// A coarsening factor does not divide the number of fine steps of a Brownian path.
    #[error("coarsening factor {factor} does not divide the {steps} fine steps of the path")]
    IndivisibleSteps {
        /// The coarsening factor.
        factor: usize,
        /// The number of fine steps.
        steps: usize,
    },
    /// A known discontinuity of the system falls between the nodes of a fixed step grid
    /// that cannot be refined (integration on a given Brownian path).
    #[error(
        "discontinuity at t = {} is not on the step grid (step {} from {})",
        num(.time), num(.step), num(.start)
    )]
    DiscontinuityOffGrid {
        /// The discontinuity time.
        time: f64,
        /// The grid step.
        step: f64,
        /// The grid's start time.
        start: f64,
    },
    /// A period is not an integer multiple of the time step.
    #[error("period {} is not an integer multiple of the step {}", num(.period), num(.step))]
    PeriodNotMultiple {
        /// The period.
        period: f64,
        /// The step.
        step: f64,
    },
    /// A path-integration grid cannot resolve the short-time transition density: its
    /// standard deviation along `axis` is smaller than the admissible fraction of the
    /// grid spacing.
    #[error(
        "grid too coarse for the step: short-time std along `{axis}` is {}, below {} x the spacing {}",
        num(.sigma), num(.min_ratio), num(.spacing)
    )]
    GridTooCoarse {
        /// The grid axis (`x` or `v`).
        axis: &'static str,
        /// The short-time standard deviation.
        sigma: f64,
        /// The grid spacing along that axis.
        spacing: f64,
        /// The smallest admissible ratio `sigma / spacing`.
        min_ratio: f64,
    },
    /// A density (or a path-integration state) lives on another grid than the one it is
    /// used with; `axis` is the first axis that differs, each side given as
    /// `(first node, spacing, nodes)`.
    #[error("the grids differ along `{axis}`: {} expected, got {}", Axis(.expected), Axis(.got))]
    GridMismatch {
        /// The axis that differs (`x`, `v`, or `grid` for a 1-D grid).
        axis: &'static str,
        /// The grid expected.
        expected: (f64, f64, usize),
        /// The grid given.
        got: (f64, f64, usize),
    },
    /// A decorator that supplies the noise (e.g. `DiffusionLoaded`) was given an inner
    /// model that carries noise of its own.
    #[error(
        "the inner model of `{decorator}` must carry no noise of its own, it has {noise} noise"
    )]
    InnerModelNoisy {
        /// The decorator.
        decorator: &'static str,
        /// The inner model's noise kind, as text.
        noise: &'static str,
    },
}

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
    #[error("checkpoint `{path}`: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A model evaluated by a study failed at the point where the study must start.
    #[error("the model cannot be evaluated at the starting point of `{study}`: {source}")]
    ModelFailed {
        /// The study.
        study: &'static str,
        /// The model's own error.
        source: Box<Error>,
    },
}

/// Shards or accumulators that cannot be combined, or a stored shard (read back with
/// `serde`) that breaks an invariant of the states the library writes. Nothing was merged
/// or read.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MergeError {
    /// Two shards or reductions are not of the same run (they differ in `what`), so the
    /// merged numbers would mean nothing.
    #[error("the shards are not of the same run: they differ in {what}")]
    ShardMismatch {
        /// What differs (`seed`, `output grid`, `step`, `scheme`, `system`, …).
        what: &'static str,
    },
    /// A process of a distributed ensemble runs another configuration than rank 0
    /// (`ensemble::mpi`): refused on every rank before any path runs.
    #[error("rank {rank} runs another ensemble than rank 0: they differ in {what}")]
    RankMismatch {
        /// The lowest rank that differs from rank 0.
        rank: usize,
        /// What differs (`seed`, `output grid`, `paths`, `scheme`, …).
        what: &'static str,
    },
    /// Two histograms with different bins, each given as `(low, high, bins)`; `axis` is
    /// `x` or `y` for a 2-D histogram, empty for a 1-D one.
    #[error("histograms with different bins cannot be merged{}{axis}: {} and {}", if .axis.is_empty() { "" } else { " along " }, Bins(.expected), Bins(.got))]
    BinsMismatch {
        /// The axis that differs (empty for a 1-D histogram).
        axis: &'static str,
        /// The bins of the histogram merged into.
        expected: (f64, f64, usize),
        /// The bins of the other.
        got: (f64, f64, usize),
    },
    /// Two shards' statistics, or parts of one stored shard, differ in size.
    #[error("the number of {what} is {got}, expected {expected}")]
    SizeMismatch {
        /// What is counted (`moments`, `cross sums`, `histograms`, `2-D histogram cells`, …).
        what: &'static str,
        /// The size expected.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// A merged count would exceed its limit (`2^63` for the statistics' counts).
    #[error("the merged count {a} + {b} exceeds {limit}")]
    CountOverflow {
        /// The count merged into.
        a: u64,
        /// The count added.
        b: u64,
        /// The largest admissible count.
        limit: u64,
    },
    /// A stored count exceeds its limit (`2^63`).
    #[error("the {what} {count} exceeds {limit}")]
    CountTooLarge {
        /// What is counted (`sample count`, `histogram total`, …).
        what: &'static str,
        /// The count (its exact value: a sum of stored counts may exceed `u64`).
        count: u128,
        /// The largest admissible count.
        limit: u64,
    },
    /// A shard without a path range (it summarises no paths of the run).
    #[error("a shard without a path range")]
    NoPathRange,
    /// The path ranges of two shards overlap (a shard merged twice, or with itself).
    #[error("the shards' path ranges {} and {} overlap", Span(.first), Span(.second))]
    RangesOverlap {
        /// A range of the shard merged into.
        first: (u64, u64),
        /// The overlapping range of the other.
        second: (u64, u64),
    },
    /// A stored path range is empty (`start >= end`).
    #[error("the path range {} is empty", Span(.range))]
    EmptyRange {
        /// The range.
        range: (u64, u64),
    },
    /// Two consecutive stored path ranges are not sorted, disjoint and coalesced.
    #[error("the path ranges {} and {} are unsorted, overlapping or not coalesced", Span(.first), Span(.second))]
    RangesNotCoalesced {
        /// The first range.
        first: (u64, u64),
        /// The range after it.
        second: (u64, u64),
    },
    /// The stored path ranges do not cover exactly the paths summarised and excluded.
    #[error(
        "the path ranges cover {covered} paths, but {paths} are summarised and {excluded} excluded"
    )]
    RangeCoverage {
        /// Paths covered by the ranges.
        covered: u128,
        /// Paths summarised.
        paths: u64,
        /// Paths excluded.
        excluded: u64,
    },
    /// A stored shard has no output times or no observables.
    #[error("a shard with {times} output times and {observables} observables")]
    NoOutputs {
        /// Output times.
        times: usize,
        /// Observables.
        observables: usize,
    },
    /// A stored output grid is not finite and strictly increasing at `index`.
    #[error("the output grid is not finite and strictly increasing: element {index} = {}", num(.value))]
    GridNotIncreasing {
        /// Index of the first offending time.
        index: usize,
        /// The offending time.
        value: f64,
    },
    /// A stored start time or step is invalid (`t0` finite and at most the first output
    /// time, `step > 0` finite).
    #[error("start time {} and step {} are invalid for a first output time {}", num(.t0), num(.step), num(.first_time))]
    InvalidStart {
        /// The start time.
        t0: f64,
        /// The step.
        step: f64,
        /// The first output time.
        first_time: f64,
    },
    /// A stored histogram request is invalid (an observable out of range, or bins that
    /// [`crate::ensemble::Histogram::new`] refuses).
    #[error("histogram request {index} ({}, observable {observable} of {observables}) is invalid", Bins(.bins))]
    InvalidHistogramRequest {
        /// Index of the request (1-D requests first, then the x and y axes of each 2-D one).
        index: usize,
        /// The observable it bins.
        observable: usize,
        /// The number of observables.
        observables: usize,
        /// Its bins `(low, high, bins)`.
        bins: (f64, f64, usize),
    },
    /// A stored histogram does not have the bins of its request.
    #[error("{dimensions}-D histogram {index} does not have the bins of its request")]
    HistogramNotAsRequested {
        /// Index of the histogram.
        index: usize,
        /// 1 or 2.
        dimensions: usize,
    },
    /// A stored moment does not count every summarised path once.
    #[error("moment {index} counts {count} samples ({non_finite} non-finite) for {paths} paths")]
    MomentCount {
        /// Index of the moment.
        index: usize,
        /// Its sample count.
        count: u64,
        /// Its non-finite samples.
        non_finite: u64,
        /// Paths summarised.
        paths: u64,
    },
    /// A stored histogram does not count every summarised path once.
    #[error("a {dimensions}-D histogram counts {total} samples for {paths} paths")]
    HistogramCount {
        /// 1 or 2.
        dimensions: usize,
        /// Its total.
        total: u64,
        /// Paths summarised.
        paths: u64,
    },
    /// Stored moments with more non-finite samples than samples.
    #[error("moments with {non_finite} non-finite samples of {count}")]
    NonFiniteCount {
        /// Samples.
        count: u64,
        /// Non-finite samples.
        non_finite: u64,
    },
    /// Stored moments without samples hold values.
    #[error("moments without samples hold values")]
    EmptyMomentsHoldValues,
    /// Stored moments of finite samples have a non-finite sum.
    #[error("moments of {count} finite samples have a non-finite sum")]
    SumNotFinite {
        /// Samples.
        count: u64,
    },
    /// Stored moments with `min > max`, or a NaN `min` or `max`.
    #[error("moments with min {} and max {}", num(.min), num(.max))]
    InvalidExtremes {
        /// The minimum.
        min: f64,
        /// The maximum.
        max: f64,
    },
    /// A stored 2-D histogram whose axes hold counts (only its cells may).
    #[error("a 2-D histogram's axes hold counts ({x} along x, {y} along y)")]
    AxesHoldCounts {
        /// Counts held by the x axis.
        x: u64,
        /// Counts held by the y axis.
        y: u64,
    },
    /// A stored exact sum has the wrong number of digits.
    #[error("an exact sum has {got} digits, expected {expected}")]
    DigitCount {
        /// Digits expected.
        expected: usize,
        /// Digits found.
        got: usize,
    },
    /// A stored exact sum has a digit out of range.
    #[error("digit {index} of an exact sum is {digit}, beyond ±{limit}")]
    DigitOutOfRange {
        /// Index of the digit.
        index: usize,
        /// The digit.
        digit: i64,
        /// The largest admissible magnitude.
        limit: i64,
    },
    /// A stored exact sum has flags the library does not write.
    #[error("an exact sum has unknown flags {flags:#010b}")]
    UnknownFlags {
        /// The flags.
        flags: u8,
    },
    /// Stored moments whose sum of squares (`power` 2) or fourth powers (4) of finite
    /// samples is NaN or `−∞`, which the library cannot write.
    #[error("moments of finite samples with a sum of {power}-th powers {}", num(.value))]
    InvalidPowerSum {
        /// The power (2, 3 or 4).
        power: u32,
        /// The stored sum (rounded).
        value: f64,
    },
    /// Two quantile sketches of different relative accuracies.
    #[error("quantile sketches of relative accuracy {} and {} cannot be merged", num(.expected), num(.got))]
    SketchAccuracyMismatch {
        /// The accuracy of the sketch merged into.
        expected: f64,
        /// The accuracy of the other.
        got: f64,
    },
    /// A stored quantile sketch whose relative accuracy
    /// [`crate::ensemble::QuantileSketch::new`] refuses.
    #[error("a quantile sketch of relative accuracy {}", num(.alpha))]
    InvalidSketchAccuracy {
        /// The stored accuracy.
        alpha: f64,
    },
    /// A stored quantile sketch's store (`positive` or `negative`) is not one the library
    /// writes: more buckets than the cap, or empty buckets at either end.
    #[error("the {store} store of a quantile sketch holds {buckets} buckets (at most {limit}, the first and last non-empty)")]
    SketchBuckets {
        /// `positive` or `negative`.
        store: &'static str,
        /// Its buckets.
        buckets: usize,
        /// The cap ([`crate::limits::MAX_SKETCH_BUCKETS`]).
        limit: usize,
    },
    /// A stored quantile sketch's bucket indices leave the range its accuracy allows.
    #[error("the {store} store of a quantile sketch spans buckets {first} to {last}, beyond [{low}, {high}]")]
    SketchIndexOutOfRange {
        /// `positive` or `negative`.
        store: &'static str,
        /// Its first bucket index.
        first: i64,
        /// Its last bucket index.
        last: i64,
        /// The lowest index the accuracy allows (that of the smallest subnormal).
        low: i64,
        /// The highest (that of `f64::MAX`).
        high: i64,
    },
    /// A stored quantile request is invalid (an observable out of range, or an accuracy
    /// [`crate::ensemble::QuantileSketch::new`] refuses).
    #[error("quantile request {index} (accuracy {}, observable {observable} of {observables}) is invalid", num(.alpha))]
    InvalidQuantileRequest {
        /// Index of the request.
        index: usize,
        /// The observable it sketches.
        observable: usize,
        /// The number of observables.
        observables: usize,
        /// Its relative accuracy.
        alpha: f64,
    },
    /// A stored quantile sketch does not have the accuracy of its request.
    #[error("quantile sketch {index} has accuracy {}, its request {}", num(.got), num(.expected))]
    SketchNotAsRequested {
        /// Index of the sketch.
        index: usize,
        /// The accuracy requested.
        expected: f64,
        /// The sketch's.
        got: f64,
    },
    /// A stored quantile sketch does not count every summarised path once.
    #[error("quantile sketch {index} counts {count} samples ({non_finite} non-finite) for {paths} paths")]
    SketchCount {
        /// Index of the sketch.
        index: usize,
        /// Its sample count.
        count: u64,
        /// Its non-finite samples.
        non_finite: u64,
        /// Paths summarised.
        paths: u64,
    },
    /// A stored exact sum's digits lie beyond the range an exact sum can hold.
    #[error("an exact sum lies beyond its range")]
    SumOutOfRange,
}

/// Text the crate reads (a CSV table, a label, a document read back with `serde`) that
/// does not have the expected form, or a stored result that breaks an invariant of the
/// results the library writes.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DataError {
    /// The text cannot be read as `what`.
    #[error("cannot read {what} from `{text}`")]
    Parse {
        /// What was being read.
        what: &'static str,
        /// The offending text.
        text: String,
    },
    /// Stored times that are not strictly monotone: increasing, or decreasing for a run
    /// backward in time (the order of the first two); `index` is the first time out of
    /// order.
    #[error("`{name}` must be strictly monotone; element {index} = {} is out of order", num(.value))]
    NotMonotone {
        /// What the times are.
        name: &'static str,
        /// Index of the first offending time.
        index: usize,
        /// The offending time.
        value: f64,
    },
    /// Stored times that decrease (equal times are admissible).
    #[error("`{name}` must be non-decreasing; element {index} = {} is below the one before", num(.value))]
    Decreasing {
        /// What the times are.
        name: &'static str,
        /// Index of the first offending time.
        index: usize,
        /// The offending time.
        value: f64,
    },
    /// Stored samples that are not sorted (they are kept in increasing order).
    #[error("`{name}` must be sorted; element {index} = {} is below the one before", num(.value))]
    NotSorted {
        /// What the samples are.
        name: &'static str,
        /// Index of the first offending sample.
        index: usize,
        /// The offending sample.
        value: f64,
    },
    /// Stored path indices that are not strictly increasing (they are kept sorted, each
    /// once).
    #[error("path indices must be strictly increasing; element {index} = {value} is not")]
    IndicesNotIncreasing {
        /// Index of the first offending element.
        index: usize,
        /// The offending path index.
        value: u64,
    },
    /// Stored bin counts whose sum exceeds the total they are normalised by.
    #[error("the bin counts sum to {counts}, more than the total {total}")]
    CountsExceedTotal {
        /// The sum of the counts (exact).
        counts: u128,
        /// The total.
        total: u64,
    },
    /// A stored estimate that is not the last of its running estimates.
    #[error("the estimate {} is not the last running estimate {}", num(.estimate), num(.last))]
    NotLastEstimate {
        /// The stored estimate.
        estimate: f64,
        /// The last running estimate.
        last: f64,
    },
    /// Stored extremes with `min > max` (or one of them not finite).
    #[error("`{name}` has min {} and max {}", num(.min), num(.max))]
    InvalidExtremes {
        /// What the extremes are of.
        name: &'static str,
        /// The minimum.
        min: f64,
        /// The maximum.
        max: f64,
    },
    /// A stored value that may not be NaN is.
    #[error("`{name}` is NaN")]
    NaN {
        /// The value.
        name: &'static str,
    },
    /// A record read (a summary) lacks `what`.
    #[error("record {record} has no `{what}`")]
    Missing {
        /// What is missing.
        what: &'static str,
        /// Index of the record (from 0).
        record: usize,
    },
    /// A line repeats `what`, which a record holds once.
    #[error("line {line} repeats `{what}`")]
    Duplicate {
        /// What is repeated.
        what: &'static str,
        /// The line (from 1).
        line: usize,
    },
    /// A value read lies outside what `what` admits (a negative standard deviation, a
    /// relative accuracy outside `[1e-6, 1)`, a probability outside `[0, 1]`, …).
    #[error("`{what}` cannot be {}", num(.value))]
    Inadmissible {
        /// What the value is.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A sequence read that must be increasing is not (at `index`).
    #[error("`{what}` must be increasing; element {index} = {} is not", num(.value))]
    NotIncreasing {
        /// What the sequence is.
        what: &'static str,
        /// Index of the first offending element.
        index: usize,
        /// The offending element.
        value: f64,
    },
    /// Two lengths read that must agree do not.
    #[error("`{what}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// What is counted.
        what: &'static str,
        /// The length expected.
        expected: usize,
        /// The length found.
        got: usize,
    },
}

/// Validation helpers shared by every constructor (NaN-safe: each check is
/// written so that NaN fails it).
pub(crate) mod check {
    use super::{ConfigError, DataError, Error, Result, RunError};

    /// `value` is finite.
    #[inline]
    pub fn finite(name: &'static str, value: f64) -> Result<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ConfigError::NotFinite { name, value }.into())
        }
    }

    /// `value` is finite and `> 0`.
    #[inline]
    pub fn positive(name: &'static str, value: f64) -> Result<f64> {
        finite(name, value)?;
        if value > 0.0 {
            Ok(value)
        } else {
            Err(ConfigError::NotPositive { name, value }.into())
        }
    }

    /// `value` is finite and `>= 0`.
    #[inline]
    pub fn non_negative(name: &'static str, value: f64) -> Result<f64> {
        finite(name, value)?;
        if value >= 0.0 {
            Ok(value)
        } else {
            Err(ConfigError::Negative { name, value }.into())
        }
    }

    /// `lo <= value < hi` (finite); `range` is the text shown in the error.
    #[inline]
    pub fn in_range(
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        hi_inclusive: bool,
        range: &'static str,
    ) -> Result<f64> {
        finite(name, value)?;
        let upper_ok = if hi_inclusive {
            value <= hi
        } else {
            value < hi
        };
        if value >= lo && upper_ok {
            Ok(value)
        } else {
            Err(ConfigError::OutOfRange { name, value, range }.into())
        }
    }

    /// `lo < value < hi` (finite, open interval).
    #[inline]
    pub fn open_range(
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<f64> {
        finite(name, value)?;
        if value > lo && value < hi {
            Ok(value)
        } else {
            Err(ConfigError::OutOfRange { name, value, range }.into())
        }
    }

    /// `value <= limit` for a size that comes from the caller.
    #[inline]
    pub fn size(name: &'static str, value: usize, limit: usize) -> Result<usize> {
        if value <= limit {
            Ok(value)
        } else {
            Err(ConfigError::TooLarge {
                name,
                value: value as u128,
                limit: limit as u128,
            }
            .into())
        }
    }

    /// The product of sizes `factors`, if it is at most `limit` (checked before anything
    /// is allocated; a product that overflows is reported as `u128::MAX`).
    #[inline]
    pub fn product(name: &'static str, factors: &[usize], limit: usize) -> Result<usize> {
        let p = factors
            .iter()
            .try_fold(1u128, |acc, &f| acc.checked_mul(f as u128))
            .unwrap_or(u128::MAX);
        if p <= limit as u128 {
            Ok(p as usize)
        } else {
            Err(ConfigError::TooLarge {
                name,
                value: p,
                limit: limit as u128,
            }
            .into())
        }
    }

    /// The samples of a realisation drawn every `interval` over `duration`, with both end
    /// points: `ceil(duration / interval) + 1`, if that is within
    /// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) (checked before anything is drawn);
    /// `count` is the number of intervals.
    #[inline]
    pub fn sample_count(name: &'static str, count: f64) -> Result<usize> {
        let limit = crate::limits::MAX_SAMPLES;
        if count < limit as f64 {
            Ok(count as usize + 1)
        } else {
            Err(Error::Config(ConfigError::TooLarge {
                name,
                value: if count < 1e38 {
                    count as u128 + 1
                } else {
                    u128::MAX
                },
                limit: limit as u128,
            }))
        }
    }

    /// The number of fixed steps of length `step` needed to cover `span`, if it is within
    /// the step `budget`; else [`RunError::TooManySteps`] at `end` (refused before anything
    /// runs).
    #[inline]
    pub fn step_budget(span: f64, step: f64, budget: usize, end: f64) -> Result<()> {
        let needed = (span / step).ceil();
        if needed <= budget as f64 {
            Ok(())
        } else {
            Err(RunError::TooManySteps {
                time: end,
                max_steps: budget,
            }
            .into())
        }
    }

    /// A step budget must allow at least one step.
    #[inline]
    pub fn budget(name: &'static str, budget: usize) -> Result<usize> {
        if budget == 0 {
            Err(ConfigError::TooFew {
                name,
                value: 0,
                min: 1,
            }
            .into())
        } else {
            Ok(budget)
        }
    }

    /// The spacing `(high − low) / intervals` of a uniform partition of `[low, high]`
    /// (bins of a histogram, nodes of a grid): `low < high` finite, a finite width
    /// `high − low`, and a spacing that is a normal number of at least
    /// `ε · max(|low|, |high|)`, so that the partition's points are distinct floats.
    #[inline]
    pub fn spacing(low: f64, high: f64, intervals: usize) -> Result<f64> {
        interval(low, high)?;
        let width = finite("high - low", high - low)?;
        let h = width / intervals.max(1) as f64;
        if h >= f64::MIN_POSITIVE && h >= f64::EPSILON * low.abs().max(high.abs()) {
            Ok(h)
        } else {
            Err(ConfigError::OutOfRange {
                name: "spacing",
                value: h,
                range: ">= max(f64::MIN_POSITIVE, f64::EPSILON * max(|low|, |high|))",
            }
            .into())
        }
    }

    /// Samples: at least one, each finite.
    pub fn samples(name: &'static str, xs: &[f64]) -> Result<()> {
        if xs.is_empty() {
            return Err(Error::Config(ConfigError::TooFew {
                name,
                value: 0,
                min: 1,
            }));
        }
        for &x in xs {
            finite(name, x)?;
        }
        Ok(())
    }

    /// At least `min` samples, each finite.
    pub fn samples_min(name: &'static str, xs: &[f64], min: usize) -> Result<()> {
        if xs.len() < min {
            return Err(Error::Config(ConfigError::TooFew {
                name,
                value: xs.len(),
                min,
            }));
        }
        samples(name, xs)
    }

    /// Times: at least one, finite and strictly increasing.
    pub fn times(name: &'static str, ts: &[f64]) -> Result<()> {
        samples(name, ts)?;
        for i in 1..ts.len() {
            if !(ts[i] > ts[i - 1]) {
                return Err(Error::Config(ConfigError::NotIncreasing {
                    name,
                    index: i,
                    value: ts[i],
                }));
            }
        }
        Ok(())
    }

    /// Times (possibly none), finite and strictly monotone: increasing, or decreasing if
    /// the second is below the first (a run backward in time).
    pub fn monotone_times(name: &'static str, ts: &[f64]) -> Result<()> {
        for &t in ts {
            finite(name, t)?;
        }
        let down = ts.len() > 1 && ts[1] < ts[0];
        for i in 1..ts.len() {
            let ordered = if down {
                ts[i] < ts[i - 1]
            } else {
                ts[i] > ts[i - 1]
            };
            if !ordered {
                return Err(Error::Data(DataError::NotMonotone {
                    name,
                    index: i,
                    value: ts[i],
                }));
            }
        }
        Ok(())
    }

    /// `got == expected` for two lengths that must agree.
    pub fn same_len(name: &'static str, got: usize, expected: usize) -> Result<()> {
        if got == expected {
            Ok(())
        } else {
            Err(Error::Config(ConfigError::LengthMismatch {
                name,
                got,
                expected,
            }))
        }
    }

    /// `start < end`, both finite.
    #[inline]
    pub fn interval(start: f64, end: f64) -> Result<()> {
        finite("start", start)?;
        finite("end", end)?;
        if end > start {
            Ok(())
        } else {
            Err(ConfigError::EmptyInterval { start, end }.into())
        }
    }

    /// Checks of values read back from a file or built by hand into a result type
    /// (`Error::Data`): what a computation cannot produce.
    pub mod data {
        use super::super::{DataError, Result};

        /// Every length of `got` is `expected`.
        pub fn lengths(what: &'static str, expected: usize, got: &[usize]) -> Result<()> {
            match got.iter().find(|&&g| g != expected) {
                Some(&got) => Err(DataError::LengthMismatch {
                    what,
                    expected,
                    got,
                }
                .into()),
                None => Ok(()),
            }
        }

        /// No value is negative (NaN, the statistic of too few samples, passes).
        pub fn non_negative(what: &'static str, values: &[f64]) -> Result<()> {
            match values.iter().find(|v| **v < 0.0) {
                Some(&value) => Err(DataError::Inadmissible { what, value }.into()),
                None => Ok(()),
            }
        }

        /// A wall clock is finite and `≥ 0`.
        pub fn seconds(seconds: f64) -> Result<()> {
            match seconds.is_finite() && seconds >= 0.0 {
                true => Ok(()),
                false => Err(DataError::Inadmissible {
                    what: "seconds",
                    value: seconds,
                }
                .into()),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn num_is_scientific_for_small_and_large_magnitudes() {
        assert_eq!(Num(1e-5).to_string(), "1e-5");
        assert_eq!(Num(0.00001).to_string(), "1e-5");
        assert_eq!(Num(-2.5e-4).to_string(), "-2.5e-4");
        assert_eq!(Num(1e6).to_string(), "1e6");
        assert_eq!(Num(1.25e300).to_string(), "1.25e300");
        assert_eq!(
            Num(f64::MIN_POSITIVE).to_string(),
            "2.2250738585072014e-308"
        );
    }

    #[test]
    fn num_is_plain_in_between_and_for_specials() {
        assert_eq!(Num(1e-3).to_string(), "0.001");
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(-3.0).to_string(), "-3");
        assert_eq!(Num(999_999.5).to_string(), "999999.5");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(Num(-0.0).to_string(), "-0");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(Num(f64::INFINITY).to_string(), "inf");
        assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
    }

    #[test]
    fn messages_show_floats_readably_and_categories_convert() {
        let e: Error = ConfigError::NotPositive {
            name: "step",
            value: 0.00001,
        }
        .into();
        assert_eq!(e.to_string(), "parameter `step` must be > 0, got 1e-5");
        assert!(e.is_config() && !e.is_run() && !e.is_merge() && !e.is_data());
        let e: Error = RunError::StepSizeTooSmall {
            time: 2.5,
            step: 1e-14,
        }
        .into();
        assert_eq!(e.to_string(), "step size 1e-14 too small at t = 2.5");
        assert!(e.is_run());
        let e: Error = MergeError::RangesOverlap {
            first: (0, 10),
            second: (5, 20),
        }
        .into();
        assert_eq!(
            e.to_string(),
            "the shards' path ranges [0, 10) and [5, 20) overlap"
        );
        assert!(e.is_merge());
        let e: Error = MergeError::BinsMismatch {
            axis: "",
            expected: (0.0, 1.0, 10),
            got: (0.0, 2e-4, 10),
        }
        .into();
        assert_eq!(
            e.to_string(),
            "histograms with different bins cannot be merged: 10 bins on [0, 1) and 10 bins on [0, 2e-4)"
        );
        let e: Error = DataError::Parse {
            what: "a number",
            text: "x".into(),
        }
        .into();
        assert!(e.is_data());
        let inner: Error = ConfigError::NotFinite {
            name: "k",
            value: f64::NAN,
        }
        .into();
        let e: Error = RunError::ModelFailed {
            study: "identification",
            source: Box::new(inner),
        }
        .into();
        assert_eq!(
            e.to_string(),
            "the model cannot be evaluated at the starting point of `identification`: parameter `k` must be finite, got NaN"
        );
    }
}
