//! Errors: one enum tree for the whole crate.
//!
//! Every variant that reports bad input carries the parameter's name and the
//! offending value, so a message such as
//! `parameter `backlash` must be finite and >= 0, got NaN` can be acted on
//! without a debugger.

use thiserror::Error;

/// The crate's result type.
pub type Result<T> = core::result::Result<T, Error>;

/// Every error the crate returns.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter was NaN or infinite.
    #[error("parameter `{name}` must be finite, got {value:?}")]
    NotFinite {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be strictly positive was zero or negative.
    #[error("parameter `{name}` must be > 0, got {value:?}")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be non-negative was negative.
    #[error("parameter `{name}` must be >= 0, got {value:?}")]
    Negative {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter lies outside its admissible interval.
    #[error("parameter `{name}` = {value:?} lies outside its admissible range {range}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The admissible range, as text (e.g. `[0, 0.5)`).
        range: &'static str,
    },
    /// A count (number of teeth, of harmonics, of points) is invalid.
    #[error("count `{name}` must be at least {min}, got {value}")]
    TooFew {
        /// Parameter name.
        name: &'static str,
        /// Offending count.
        value: usize,
        /// Smallest admissible count.
        min: usize,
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
    #[error("`{name}` must be strictly increasing; element {index} = {value:?} is not")]
    NotIncreasing {
        /// Parameter name.
        name: &'static str,
        /// Index of the first offending element.
        index: usize,
        /// The offending element.
        value: f64,
    },
    /// A time interval is empty or reversed.
    #[error("empty or reversed time interval [{start:?}, {end:?}]")]
    EmptyInterval {
        /// Start of the interval.
        start: f64,
        /// End of the interval.
        end: f64,
    },
    /// A time step is larger than the span it must fit in.
    #[error("time step {step:?} is larger than {what}, {horizon:?}")]
    StepLargerThanHorizon {
        /// The step.
        step: f64,
        /// The span the step must fit in (an interval's length, the smallest spacing of
        /// the output times, a renormalisation interval, …).
        horizon: f64,
        /// What the span is, as text (e.g. `the smallest output spacing`).
        what: &'static str,
    },
    /// Parts that cannot be combined as asked.
    #[error("invalid composition: {reason}")]
    InvalidComposition {
        /// What is wrong.
        reason: &'static str,
    },
    /// A path of an ensemble became NaN or infinite (its state, or an observable at an
    /// output time; an observable of magnitude `2^512` or more counts as infinite, since
    /// its square would overflow the statistics).
    #[error("path {index} became non-finite at t = {time:?}")]
    NonFinitePath {
        /// Path index.
        index: u64,
        /// The step end at which it was first non-finite.
        time: f64,
    },
    /// The state became NaN or infinite during integration.
    #[error("state became non-finite at t = {time:?}")]
    NonFiniteState {
        /// Time at which the state was first non-finite.
        time: f64,
    },
    /// An adaptive integrator's step fell below the smallest admissible step.
    #[error("step size {step:?} too small at t = {time:?}")]
    StepSizeTooSmall {
        /// Time at which it happened.
        time: f64,
        /// The step that was too small.
        step: f64,
    },
    /// An adaptive integrator exceeded its step budget.
    #[error("more than {max_steps} steps needed before t = {time:?}")]
    TooManySteps {
        /// Time reached.
        time: f64,
        /// The budget.
        max_steps: usize,
    },
    /// A numerical scheme was asked to integrate a system whose noise it does not handle
    /// (it would converge to the wrong solution, or not at the stated order). Nothing was
    /// run.
    #[error("scheme `{scheme}` does not apply to {noise} noise: {reason}")]
    SchemeNotApplicable {
        /// The scheme's name (e.g. `sra1`).
        scheme: &'static str,
        /// The system's noise kind, as text (e.g. `multiplicative (Itô)`).
        noise: &'static str,
        /// Why, and what to use instead.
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
        "discontinuity at t = {time:?} is not on the step grid (step {step:?} from {start:?})"
    )]
    DiscontinuityOffGrid {
        /// The discontinuity time.
        time: f64,
        /// The grid step.
        step: f64,
        /// The grid's start time.
        start: f64,
    },
    /// A requested time lies outside the data or the integration horizon.
    #[error("time {time:?} lies outside [{start:?}, {end:?}]")]
    TimeOutOfRange {
        /// The requested time.
        time: f64,
        /// Start of the admissible range.
        start: f64,
        /// End of the admissible range.
        end: f64,
    },
    /// A covariance matrix is singular or not positive definite, so the Gaussian density
    /// it would define does not exist (Eqs. 4.9–4.11: `σ1 > 0`, `σ2 > 0`, `|ρ| < 1`).
    #[error(
        "covariance [[{s11:?}, {s12:?}], [{s12:?}, {s22:?}]] is singular or not positive definite"
    )]
    SingularCovariance {
        /// Variance of the first component.
        s11: f64,
        /// Covariance of the two components.
        s12: f64,
        /// Variance of the second component.
        s22: f64,
    },
    /// A path-integration grid cannot resolve the short-time transition density: its
    /// standard deviation along `axis` is smaller than the admissible fraction of the
    /// grid spacing.
    #[error("grid too coarse for the step: short-time std along `{axis}` is {sigma:?}, below {min_ratio:?} x the spacing {spacing:?}")]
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
    /// Probability mass left the path-integration grid (or was lost to interpolation)
    /// beyond the admissible amount in one step.
    #[error("probability mass {lost:?} left the grid in the step ending at t = {time:?} (threshold {threshold:?})")]
    MassLeftGrid {
        /// Mass lost in the step (`1 −` the mass before renormalisation).
        lost: f64,
        /// The admissible loss per step.
        threshold: f64,
        /// The step end time.
        time: f64,
    },
    /// A period is not an integer multiple of the time step.
    #[error("period {period:?} is not an integer multiple of the step {step:?}")]
    PeriodNotMultiple {
        /// The period.
        period: f64,
        /// The step.
        step: f64,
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
    /// A model does not provide what a method needs (e.g. the Gaussian expectations of
    /// statistical linearisation). Nothing was run.
    #[error("{method} is not available for this model: {reason}")]
    NotSupported {
        /// The method asked for.
        method: &'static str,
        /// What is missing, and what to do instead.
        reason: &'static str,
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
    /// Two shards of an ensemble cannot be merged: they are not of the same run (their
    /// fingerprints differ in `what`), so the merged numbers would mean nothing.
    #[error("the shards are not of the same run: they differ in {what}")]
    ShardMismatch {
        /// What differs (`seed`, `grid`, `step`, `scheme`, `system`, …).
        what: &'static str,
    },
    /// A shard's statistics are inconsistent (a corrupted or hand-edited shard file, or
    /// two shards whose merge would be): nothing was merged.
    #[error("invalid shard: {reason}")]
    InvalidShard {
        /// What is wrong.
        reason: &'static str,
    },
    /// A matrix that must be symmetric is not (beyond the stated tolerance).
    #[error("`{name}` is not symmetric: {upper:?} above the diagonal, {lower:?} below")]
    NotSymmetric {
        /// The matrix.
        name: &'static str,
        /// The entry above the diagonal.
        upper: f64,
        /// The entry below it.
        lower: f64,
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
    /// Text the crate reads (a CSV table, a label) does not have the expected form.
    #[error("cannot read {what} from `{text}`")]
    Parse {
        /// What was being read.
        what: &'static str,
        /// The offending text.
        text: String,
    },
    /// An ensemble run was cancelled by its observer ([`crate::ensemble::Control::Cancel`]);
    /// nothing is returned of it.
    #[error("the ensemble run was cancelled after {paths_done} paths")]
    Cancelled {
        /// Paths finished when the run stopped.
        paths_done: u64,
    },
    /// A model evaluated by a study failed at the point where the study must start.
    #[error("the model cannot be evaluated at the starting point of `{study}`: {reason}")]
    ModelFailed {
        /// The study.
        study: &'static str,
        /// The model's own error, as text.
        reason: String,
    },
}

/// Validation helpers shared by every constructor (NaN-safe: each check is
/// written so that NaN fails it).
pub(crate) mod check {
    use super::{Error, Result};

    /// `value` is finite.
    #[inline]
    pub fn finite(name: &'static str, value: f64) -> Result<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(Error::NotFinite { name, value })
        }
    }

    /// `value` is finite and `> 0`.
    #[inline]
    pub fn positive(name: &'static str, value: f64) -> Result<f64> {
        finite(name, value)?;
        if value > 0.0 {
            Ok(value)
        } else {
            Err(Error::NotPositive { name, value })
        }
    }

    /// `value` is finite and `>= 0`.
    #[inline]
    pub fn non_negative(name: &'static str, value: f64) -> Result<f64> {
        finite(name, value)?;
        if value >= 0.0 {
            Ok(value)
        } else {
            Err(Error::Negative { name, value })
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
            Err(Error::OutOfRange { name, value, range })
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
            Err(Error::OutOfRange { name, value, range })
        }
    }

    /// `value <= limit` for a size that comes from the caller.
    #[inline]
    pub fn size(name: &'static str, value: usize, limit: usize) -> Result<usize> {
        if value <= limit {
            Ok(value)
        } else {
            Err(Error::TooLarge {
                name,
                value: value as u128,
                limit: limit as u128,
            })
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
            Err(Error::TooLarge {
                name,
                value: p,
                limit: limit as u128,
            })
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
            Err(Error::TooLarge {
                name,
                value: if count < 1e38 {
                    count as u128 + 1
                } else {
                    u128::MAX
                },
                limit: limit as u128,
            })
        }
    }

    /// The number of fixed steps of length `step` needed to cover `span`, if it is within
    /// the step `budget`; else [`Error::TooManySteps`] at `end` (refused before anything
    /// runs).
    #[inline]
    pub fn step_budget(span: f64, step: f64, budget: usize, end: f64) -> Result<()> {
        let needed = (span / step).ceil();
        if needed <= budget as f64 {
            Ok(())
        } else {
            Err(Error::TooManySteps {
                time: end,
                max_steps: budget,
            })
        }
    }

    /// A step budget must allow at least one step.
    #[inline]
    pub fn budget(name: &'static str, budget: usize) -> Result<usize> {
        if budget == 0 {
            Err(Error::TooFew {
                name,
                value: 0,
                min: 1,
            })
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
            Err(Error::OutOfRange {
                name: "spacing",
                value: h,
                range: ">= max(f64::MIN_POSITIVE, f64::EPSILON * max(|low|, |high|))",
            })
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
            Err(Error::EmptyInterval { start, end })
        }
    }
}
