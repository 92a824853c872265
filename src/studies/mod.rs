//! Studies: procedures run on a whole model, above the analysers.
//!
//! - [`identify`]: values a publication leaves out, identified from the numbers it
//!   prints — weighted least squares on log or linear residuals, with the local curvature
//!   and profiles that say how well each unknown is determined.
//! - [`Bifurcation`]: a bifurcation diagram — a system built from each parameter value by
//!   a closure, sampled by a stroboscopic section.
//! - [`Comparison`]: published numbers beside ours, each with its standard error, ratio and
//!   acceptance band, as a table a reader checks and a CSV file a program reads.
//! - [`EnsembleSweep`]: a Monte Carlo ensemble per parameter value (Section 2.4's two
//!   friction coefficients, Fig. 2.16's six), the system built by a closure, each ensemble
//!   reduced by the caller into a [`SweepPoint`]; [`pilot_ranges`] for histogram ranges
//!   from pilot ensembles, [`enough_paths`] against ensembles that lost their paths.
//! - [`CenterDistanceSummary`] (Figs. 2.16–2.17), [`SafetyTable`] (Table 2.5),
//!   [`StroboscopicSettling`] (the transient durations of Figs. 2.6 and 2.8).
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
pub mod identify;

pub use bifurcation::{Bifurcation, BifurcationSlice};
pub use comparison::{Comparison, ComparisonRow, Tolerance};
mod center_distance;
mod safety;
mod sweep;
mod transient;

pub use center_distance::CenterDistanceSummary;
pub use safety::SafetyTable;
pub use sweep::{enough_paths, pilot_ranges, EnsembleSweep, Start, SweepPoint};
pub use transient::StroboscopicSettling;
