//! Studies: procedures run on a whole model, above the analysers.
//!
//! - [`identify`]: values a publication leaves out, identified from the numbers it
//!   prints — weighted least squares on log or linear residuals, with the local curvature
//!   and profiles that say how well each unknown is determined.
//! - [`Bifurcation`]: a bifurcation diagram — a system built from each parameter value by
//!   a closure, sampled by a stroboscopic section.
//! - [`Comparison`]: published numbers beside ours, each with its standard error, ratio and
//!   acceptance band, as a table a reader checks and a CSV file a program reads.
//! - [`CorrectionProtocol`]: the train/test protocol of the fitted correction `η`
//!   (Section 4.4, Eq. 4.60) on [`Windows`] of an output grid, reported as a
//!   [`CorrectionReport`].
//! - [`CostStudy`]: the cost accounting of Table 4.2 ([`Costs`]).
//! - [`step_refinement`]: a Monte Carlo reference at several steps ([`StepLevel`]).
//!
//! ```
//! use geardyn::studies::{Comparison, Tolerance};
//!
//! let mut table = Comparison::new();
//! table.push("std δ at 0.1 s (mm)", 0.0322, 0.0300, 0.0007, Tolerance::Relative(0.1))?;
//! table.push("paths above S1 (%)", 93.0, 85.0, 2.0, Tolerance::StandardErrors(3.0))?;
//! assert_eq!(table.rows()[0].within(), Some(true));
//! assert_eq!(table.rows()[1].within(), Some(false)); // 8 points off, 4 standard errors
//! assert!(table.to_csv().starts_with("item,thesis,ours,se,ratio,tolerance,within\n"));
//! # Ok::<(), geardyn::Error>(())
//! ```

mod bifurcation;
pub(crate) mod comparison;
mod correction;
mod cost;
pub mod identify;
mod refinement;

pub use bifurcation::{Bifurcation, BifurcationSlice};
pub use comparison::{Comparison, ComparisonRow, Tolerance};
pub use correction::{
    fit_correction, CorrectionFits, CorrectionProtocol, CorrectionReport, EtaSummary,
    GaussianSolutions, ResponseMoments, Windows,
};
pub use cost::{CostStudy, Costs};
pub use refinement::{step_refinement, StepLevel};
