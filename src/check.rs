//! Validation helpers shared by every constructor (NaN-safe: each check is
//! written so that NaN fails it).

use crate::error::{ConfigError, Error, Result, RunError};
use crate::system::State;

/// `value` is finite.
#[inline]
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ConfigError::NotFinite { name, value }.into())
    }
}

/// `value` is finite and `> 0`.
#[inline]
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ConfigError::NotPositive { name, value }.into())
    }
}

/// `value` is finite and `>= 0`.
#[inline]
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ConfigError::Negative { name, value }.into())
    }
}

/// `lo <= value < hi` (finite); `range` is the text shown in the error.
#[inline]
pub(crate) fn in_range(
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
pub(crate) fn open_range(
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

/// `value >= min` for a count that must reach `min` ([`ConfigError::TooFew`]).
#[inline]
pub(crate) fn at_least(name: &'static str, value: usize, min: usize) -> Result<usize> {
    if value >= min {
        Ok(value)
    } else {
        Err(ConfigError::TooFew { name, value, min }.into())
    }
}

/// `value <= limit` for a size that comes from the caller.
#[inline]
pub(crate) fn size(name: &'static str, value: usize, limit: usize) -> Result<usize> {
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
pub(crate) fn product(name: &'static str, factors: &[usize], limit: usize) -> Result<usize> {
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
pub(crate) fn sample_count(name: &'static str, count: f64) -> Result<usize> {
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
pub(crate) fn step_budget(span: f64, step: f64, budget: usize, end: f64) -> Result<()> {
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
pub(crate) fn budget(name: &'static str, budget: usize) -> Result<usize> {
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
pub(crate) fn spacing(low: f64, high: f64, intervals: usize) -> Result<f64> {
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
pub(crate) fn samples(name: &'static str, xs: &[f64]) -> Result<()> {
    at_least(name, xs.len(), 1)?;
    for &x in xs {
        finite(name, x)?;
    }
    Ok(())
}

/// At least `min` samples, each finite.
pub(crate) fn samples_min(name: &'static str, xs: &[f64], min: usize) -> Result<()> {
    at_least(name, xs.len(), min)?;
    samples(name, xs)
}

/// Times: at least one, finite and strictly increasing.
pub(crate) fn times(name: &'static str, ts: &[f64]) -> Result<()> {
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
pub(crate) fn monotone_times(name: &'static str, ts: &[f64]) -> Result<()> {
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
            return Err(Error::Config(ConfigError::NotMonotone {
                name,
                index: i,
                value: ts[i],
            }));
        }
    }
    Ok(())
}

/// `got == expected` for two lengths that must agree.
pub(crate) fn same_len(name: &'static str, got: usize, expected: usize) -> Result<()> {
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

/// `index < len` ([`ConfigError::IndexOutOfRange`]).
pub(crate) fn index(name: &'static str, index: usize, len: usize) -> Result<()> {
    if index < len {
        Ok(())
    } else {
        Err(ConfigError::IndexOutOfRange { name, index, len }.into())
    }
}

/// Every component of every state is finite ([`ConfigError::NotFinite`], `name`).
pub(crate) fn states<const N: usize>(name: &'static str, xs: &[State<N>]) -> Result<()> {
    for x in xs {
        for &v in x.iter() {
            finite(name, v)?;
        }
    }
    Ok(())
}

/// `start < end`, both finite.
#[inline]
pub(crate) fn interval(start: f64, end: f64) -> Result<()> {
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
pub(crate) mod data {
    use crate::error::{DataError, Result};

    /// Every length of `got` is `expected` ([`super::same_len`]).
    pub(crate) fn lengths(what: &'static str, expected: usize, got: &[usize]) -> Result<()> {
        got.iter()
            .try_for_each(|&got| super::same_len(what, got, expected))
    }

    /// No value is negative (NaN, the statistic of too few samples, passes).
    pub(crate) fn non_negative(what: &'static str, values: &[f64]) -> Result<()> {
        match values.iter().find(|v| **v < 0.0) {
            Some(&value) => Err(DataError::Inadmissible { what, value }.into()),
            None => Ok(()),
        }
    }

    /// A wall clock is finite and `≥ 0`.
    pub(crate) fn seconds(seconds: f64) -> Result<()> {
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
