//! Text the crate reads that does not have the expected form.

use thiserror::Error;

use super::num;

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
