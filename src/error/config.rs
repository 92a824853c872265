//! Invalid input, found before anything runs.
//!
//! The shape of a sequence (its length, its order) is checked here whether the caller
//! gives it or the crate reads it back: one variant for each rule.

use thiserror::Error;

use super::{num, Axis};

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
    /// Two lengths that must agree do not (given, or read back).
    #[error("`{name}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// Parameter name.
        name: &'static str,
        /// Length supplied.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// A sequence that must be strictly increasing (times, a grid, quantile levels, path
    /// indices — given, or read back) is not, or holds a NaN, at `index`.
    #[error("`{name}` must be strictly increasing; element {index} = {} is not", num(.value))]
    NotIncreasing {
        /// Parameter name.
        name: &'static str,
        /// Index of the first offending element.
        index: usize,
        /// The offending element.
        value: f64,
    },
    /// A sequence that must not decrease (sorted samples, quantiles, times of which one
    /// may repeat) does, or holds a NaN, at `index`.
    #[error("`{name}` must be non-decreasing; element {index} = {} is out of order", num(.value))]
    Decreasing {
        /// What the sequence is.
        name: &'static str,
        /// Index of the first offending element.
        index: usize,
        /// The offending element.
        value: f64,
    },
    /// Times that are not strictly monotone: increasing, or decreasing for a run backward
    /// in time (the order of the first two); `index` is the first time out of order.
    #[error("`{name}` must be strictly monotone; element {index} = {} is out of order", num(.value))]
    NotMonotone {
        /// What the times are.
        name: &'static str,
        /// Index of the first offending time.
        index: usize,
        /// The offending time.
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
