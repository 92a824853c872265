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
use std::sync::Arc;
use thiserror::Error;

mod config;
mod data;
mod merge;
mod run;
#[cfg(test)]
mod tests;

pub use config::ConfigError;
pub use data::DataError;
pub use merge::MergeError;
pub use run::RunError;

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

/// The error of the operating system or of a parser behind one of the crate's errors
/// ([`RunError::Checkpoint`], [`DataError::Unreadable`]), kept whole: that error's
/// [`source`](std::error::Error::source) is the original (`std::io::Error`,
/// `serde_json::Error`, …), to which a `Cause` also dereferences. Shared, so that the crate's
/// errors stay `Clone`; two causes are equal when their messages are, and, for I/O errors,
/// their [`kind`](std::io::Error::kind)s.
///
/// ```
/// use geardyn::error::Cause;
/// use std::error::Error as _;
/// let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
/// let e: geardyn::Error = geardyn::RunError::Checkpoint {
///     path: "run.json".into(),
///     source: Cause::new(io),
/// }
/// .into();
/// assert_eq!(e.to_string(), "checkpoint `run.json`: no such file");
/// let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>()).unwrap();
/// assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
/// ```
#[derive(Clone)]
pub struct Cause(Arc<dyn std::error::Error + Send + Sync + 'static>);

impl Cause {
    /// `error`, kept as the source of a crate error.
    pub fn new(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self(Arc::new(error))
    }
    fn io_kind(&self) -> Option<std::io::ErrorKind> {
        self.0.downcast_ref::<std::io::Error>().map(|e| e.kind())
    }
}

/// The original error (so that the crate's error returns it, not this wrapper, as its
/// [`source`](std::error::Error::source)).
impl core::ops::Deref for Cause {
    type Target = dyn std::error::Error + Send + Sync + 'static;
    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl fmt::Debug for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&*self.0, f)
    }
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&*self.0, f)
    }
}

impl PartialEq for Cause {
    fn eq(&self, other: &Self) -> bool {
        self.io_kind() == other.io_kind() && self.0.to_string() == other.0.to_string()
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
