//! Shards or accumulators that cannot be combined, or a stored shard that breaks its
//! invariants.

use thiserror::Error;

use super::{num, Bins, Span};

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
