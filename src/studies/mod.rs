//! Studies: procedures run on a whole model, above the analysers.
//!
//! A *sweep* is one meaning throughout: a list of parameter values, the same procedure run
//! at each — an ensemble per value ([`EnsembleSweep`], [`PdfEnsemble::sweep`]) or the
//! frequency response continued from speed to speed ([`SpeedSweep`]).
//!
//! - [`identify`]: values a publication leaves out, identified from the numbers it
//!   prints — weighted least squares on log or linear residuals, with the local curvature
//!   and profiles that say how well each unknown is determined.
//! - [`Bifurcation`]: a bifurcation diagram — a system built from each parameter value by
//!   a closure, sampled by a stroboscopic section.
//! - [`SensitivityTable`]: a two-parameter table of standard deviations (Table 3.4), an
//!   ensemble per cell with common random numbers, and the increase rates κ1, κ2 with
//!   [`jackknife`] standard errors.
//! - [`PdfEnsemble`]: an ensemble per parameter value (or one) with the PDFs of chosen
//!   observables at one time, the histogram ranges chosen by a pilot run (Fig. 3.5): an
//!   [`EnsembleSweep`] whose points each run a pilot first.
//! - [`StepStudy`]: the same ensemble at several steps, the moments at a time and
//!   averaged over the output grid ([`StepLevel`]), with the [`observed_order`] where
//!   three steps halve (Chapter 3's step check, Section 4.4's `2 dt, dt, dt/2`).
//! - [`Comparison`]: published numbers beside ours, each with its standard error, ratio and
//!   acceptance band, as a table a reader checks and a CSV file a program reads.
//! - [`CorrectionProtocol`]: the train/test protocol of the fitted correction `η`
//!   (Section 4.4, Eq. 4.60) on [`Windows`] of an output grid, reported as a
//!   [`CorrectionReport`].
//! - [`CostStudy`]: the cost accounting of Table 4.2 ([`Costs`]).
//! - [`sra1_step_bound`]: the largest step at which SRA1 is stable on the model
//!   ([`sra1_stable_step`] of one linearisation).
//! - [`EnsembleSweep`]: a Monte Carlo ensemble per parameter value (Section 2.4's two
//!   friction coefficients, Fig. 2.16's six), the system built by a closure, each ensemble
//!   reduced by the caller into a [`SweepPoint`]; [`pilot_ranges`] for histogram ranges
//!   from pilot ensembles, [`enough_paths`] against ensembles that lost their paths.
//! - [`SpeedSweep`]: the frequency response over speed — deterministic sweeps up and
//!   down continued from each attractor ([`Branch`], [`Jump`], hysteresis), an ensemble per
//!   speed ([`NoisyPoint`]) and the Gaussian estimate ([`GaussianRms`]).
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
mod center_distance;
pub(crate) mod comparison;
mod correction;
mod cost;
mod ensemble_sweep;
mod frequency_response;
pub mod identify;
mod jackknife;
mod pdf_sweep;
mod safety;
mod sensitivity;
mod step_bound;
mod step_study;
#[cfg(test)]
mod study_tests;
mod transient;

pub use bifurcation::{Bifurcation, BifurcationSlice};
pub use center_distance::CenterDistanceSummary;
pub use comparison::{Comparison, ComparisonRow, Tolerance};
pub use correction::{
    fit_correction, CorrectionFits, CorrectionProtocol, CorrectionReport, EtaSummary,
    GaussianSolutions, ResponseMoments, Windows,
};
pub use cost::{CostStudy, Costs};
pub use ensemble_sweep::{enough_paths, pilot_ranges, EnsembleSweep, Start, SweepPoint};
pub use frequency_response::{
    Branch, Contact, FrequencyResponse, GaussianRms, Jump, NoisyOptions, NoisyPoint, ResponsePoint,
    SpeedSweep, Spread, SweepDirection, WindowStats, MAX_SPEEDS,
};
pub use jackknife::{jackknife, GroupedMoments, JackknifeEstimate, MAX_JACKKNIFE_GROUPS};
pub use pdf_sweep::{PdfEnsemble, PdfRun, PILOT_SEED_MASK};
pub use safety::SafetyTable;
pub use sensitivity::{SensitivityResult, SensitivityTable};
pub use step_bound::{sra1_stable_step, sra1_step_bound};
pub use step_study::{
    observed_order, StepLevel, StepOrder, StepStudy, StepStudyResult, MAX_STEP_LEVELS,
};
pub use transient::StroboscopicSettling;
