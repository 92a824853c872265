//! The thesis `geardyn` implements, as an application of the library: everything that is
//! specific to reproducing it, held to `geardyn`'s public API.
//!
//! | module | what it holds |
//! |---|---|
//! | [`values`] | the values the thesis leaves out (identified and by eye), Tables 2.1 and 3.3, and each chapter's model built from the library's parts |
//! | [`chapter2`] | Section 2.3–2.5 protocols; [`chapter2::rows`]: the printed numbers, acceptance bands and targets |
//! | [`chapter3`] | Table 3.4 and Fig. 3.5 protocols and printed values; [`chapter3::readings`]: the readings of the stochastic driving speed |
//! | [`chapter4`] | the Eq. 4.60 protocol and the printed errors |
//!
//! The library does not depend on this crate, so a user's `cargo add geardyn` carries none
//! of it; the repository's chapter examples, `calibrate` and the integration tests use it
//! as a dev-dependency (`docs/contract.md`, "The thesis crate").
//!
//! ```
//! use geardyn_thesis::values::{self, Chapter2Values};
//!
//! let pair = values::chapter2_with(&Chapter2Values::IDENTIFIED, 0.04)?;
//! assert_eq!(pair.friction().coefficient(), 0.04);
//! # Ok::<(), geardyn::Error>(())
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs, missing_debug_implementations)]
#![doc(test(attr(deny(warnings))))]

pub mod chapter2;
pub mod chapter3;
pub mod chapter4;
pub mod values;

/// The error of the chapter protocols: the library's errors and the protocols' own
/// messages.
pub type Error = Box<dyn std::error::Error>;
