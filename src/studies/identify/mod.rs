//! Identification of the values a publication leaves out, from the numbers it prints.
//!
//! Each published number is a [`Target`]; a model maps the unknowns to predictions
//! ([`Estimate`]: value and standard error). The residual of a target is
//!
//! - log scale (a positive quantity): `r = ln(ours / printed) / s`,
//!   `s² = (p / printed)² + (se / ours)² + f²`;
//! - linear scale (a signed quantity): `r = (ours − printed) / s`, `s² = p² + se² + a²`;
//!
//! `p` the printing precision (half a unit of the last printed digit, [`Target::printed`]),
//! `se` the standard error of our prediction, and `f` (relative) or `a` (absolute) the model
//! discrepancy a target is allowed ([`Discrepancy`]) — without it, a number printed to four
//! digits would outweigh every other by orders of magnitude. [`Identification::fit`]
//! minimises `Σ r²` by Nelder–Mead from each start, in internal coordinates (`ln u` for a
//! [`Unknown::log`] unknown, `u` otherwise; outside the bounds the objective is `+∞`). At the
//! optimum, the Jacobian `J` of the residuals (central differences) gives the curvature
//! `JᵀJ` and the covariance `(JᵀJ)⁻¹` of the unknowns; a direction of `JᵀJ` with no
//! curvature (singular value below `1e-9` of the largest) makes every unknown it involves
//! *not determined* ([`FittedUnknown::se`] is `None`). [`Identification::profile`] scans
//! one unknown with the others re-fitted, for the shape of the objective away from the
//! optimum (a local curvature says nothing about a second minimum).
//!
//! ```
//! use geardyn::studies::identify::{Estimate, Identification, Scale, Target, Unknown};
//!
//! // Published: y(1) = 2.72 and y(2) = 7.39 of y(t) = exp(a t); identify a.
//! let targets = vec![
//!     Target::printed("y(1)", "2.72", Scale::Log)?,
//!     Target::printed("y(2)", "7.39", Scale::Log)?,
//! ];
//! let study = Identification::new(vec![Unknown::linear("a", 0.5, 0.0, 3.0)?], targets)?;
//! let fit = study.fit(|u: &[f64]| {
//!     Ok(vec![Estimate::exact(u[0].exp()), Estimate::exact((2.0 * u[0]).exp())])
//! })?;
//! assert!((fit.unknowns()[0].value() - 1.0).abs() < 1e-3);
//! let se = fit.unknowns()[0].se().unwrap(); // determined: the data fix `a` to ±se
//! assert!(se > 0.0 && se < 1e-3);
//! # Ok::<(), geardyn::Error>(())
//! ```

mod fit;
mod target;
#[cfg(test)]
mod tests;

pub use fit::{Fit, FitOptions, FittedUnknown, Identification, ProfilePoint, Residual};
pub use target::{Discrepancy, Estimate, Scale, Target, Unknown};
