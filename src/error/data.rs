//! Text the crate reads that does not have the expected form.

use thiserror::Error;

use super::{num, Cause};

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
    /// A document (JSON, a checkpoint) that its parser refuses; the parser's error is
    /// the [`source`](std::error::Error::source).
    #[error("cannot read {what}: {source}")]
    Unreadable {
        /// What was being read.
        what: &'static str,
        /// The parser's error.
        source: Cause,
    },
}
