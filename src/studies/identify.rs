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

use crate::error::{ConfigError, DataError, RunError};
use nalgebra::DMatrix;

use crate::error::{check, Error, Result};
use crate::optimise::{nelder_mead, NelderMeadOptions};

use super::{Comparison, Tolerance};

/// How a target's residual is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `ln(ours / printed)`: a positive quantity, whose relative error matters.
    Log,
    /// `ours − printed`: a signed quantity.
    Linear,
}

/// The model discrepancy a target is allowed (added in quadrature to its precision and to
/// our standard error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discrepancy {
    /// None: only precision and standard error.
    None,
    /// A fraction of the printed value.
    Relative(f64),
    /// An absolute amount, in the target's unit.
    Absolute(f64),
}

/// One published number.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    name: String,
    value: f64,
    precision: f64,
    scale: Scale,
    discrepancy: Discrepancy,
}

impl Target {
    /// A target with an explicit precision (absolute, `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] (`value`, `precision`), [`ConfigError::Negative`] (`precision`),
    /// [`ConfigError::NotPositive`] (`value`) on the log scale.
    pub fn new(name: impl Into<String>, value: f64, precision: f64, scale: Scale) -> Result<Self> {
        check::finite("value", value)?;
        if scale == Scale::Log {
            check::positive("value", value)?;
        }
        check::non_negative("precision", precision)?;
        Ok(Self {
            name: name.into(),
            value,
            precision,
            scale,
            discrepancy: Discrepancy::None,
        })
    }

    /// A target as printed: `"0.0515"` is 0.0515 with precision 5×10⁻⁵ (half a unit of
    /// the last digit), `"1.0655e-5"` is 1.0655×10⁻⁵ ± 5×10⁻¹⁰, `"93"` is 93 ± 0.5.
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`] if `printed` is not a decimal number; the errors of
    /// [`Target::new`].
    pub fn printed(name: impl Into<String>, printed: &str, scale: Scale) -> Result<Self> {
        let text = printed.trim();
        let bad = || {
            Error::Data(DataError::Parse {
                what: "printed number",
                text: printed.to_string(),
            })
        };
        let value: f64 = text.parse().map_err(|_| bad())?;
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().map_err(|_| bad())?),
            None => (text, 0),
        };
        let decimals = mantissa.find('.').map_or(0, |i| mantissa.len() - i - 1) as i32;
        let precision = 0.5 * 10f64.powi(exponent - decimals);
        Self::new(name, value, precision, scale)
    }

    /// Allow a model discrepancy.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`discrepancy`).
    pub fn with_discrepancy(self, discrepancy: Discrepancy) -> Result<Self> {
        match discrepancy {
            Discrepancy::Relative(v) | Discrepancy::Absolute(v) => {
                check::non_negative("discrepancy", v)?;
            }
            Discrepancy::None => {}
        }
        Ok(Self {
            discrepancy,
            ..self
        })
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The printed value.
    pub fn value(&self) -> f64 {
        self.value
    }
    /// The printing precision.
    pub fn precision(&self) -> f64 {
        self.precision
    }
    /// The scale.
    pub fn scale(&self) -> Scale {
        self.scale
    }
    /// The allowed discrepancy.
    pub fn discrepancy(&self) -> Discrepancy {
        self.discrepancy
    }

    /// The allowed discrepancy as an absolute amount.
    fn discrepancy_abs(&self) -> f64 {
        match self.discrepancy {
            Discrepancy::None => 0.0,
            Discrepancy::Relative(f) => f * self.value.abs(),
            Discrepancy::Absolute(a) => a,
        }
    }

    /// `(residual, s)` of a prediction; `s` in the residual's own scale.
    fn residual(&self, ours: Estimate) -> (f64, f64) {
        let d = self.discrepancy_abs();
        match self.scale {
            Scale::Log => {
                if !(ours.value > 0.0 && ours.value.is_finite()) {
                    return (f64::INFINITY, f64::NAN);
                }
                let s = ((self.precision / self.value).powi(2)
                    + (ours.se / ours.value).powi(2)
                    + (d / self.value).powi(2))
                .sqrt();
                ((ours.value / self.value).ln() / s, s)
            }
            Scale::Linear => {
                let s = (self.precision.powi(2) + ours.se.powi(2) + d.powi(2)).sqrt();
                ((ours.value - self.value) / s, s)
            }
        }
    }
}

/// A prediction: value and standard error (0 for a deterministic number).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub se: f64,
}

impl Estimate {
    /// A deterministic prediction.
    pub fn exact(value: f64) -> Self {
        Self { value, se: 0.0 }
    }
    /// A prediction with a standard error.
    pub fn new(value: f64, se: f64) -> Self {
        Self { value, se }
    }
}

/// One unknown value, with its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    name: String,
    initial: f64,
    lower: f64,
    upper: f64,
    log: bool,
}

impl Unknown {
    fn new(name: String, initial: f64, lower: f64, upper: f64, log: bool) -> Result<Self> {
        check::finite("initial", initial)?;
        check::finite("lower", lower)?;
        check::finite("upper", upper)?;
        if log {
            check::positive("lower", lower)?;
        }
        if !(lower < upper) {
            return Err(Error::Config(ConfigError::EmptyInterval {
                start: lower,
                end: upper,
            }));
        }
        if !(initial >= lower && initial <= upper) {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "initial",
                value: initial,
                range: "[lower, upper]",
            }));
        }
        Ok(Self {
            name,
            initial,
            lower,
            upper,
            log,
        })
    }

    /// A positive unknown fitted in `ln u` (its uncertainty is a factor).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`]; [`ConfigError::NotPositive`] (`lower`); [`ConfigError::EmptyInterval`]
    /// unless `lower < upper`; [`ConfigError::OutOfRange`] (`initial`) outside the bounds.
    pub fn log(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Result<Self> {
        Self::new(name.into(), initial, lower, upper, true)
    }

    /// An unknown fitted in `u`.
    ///
    /// # Errors
    ///
    /// As [`Unknown::log`], without the positivity of `lower`.
    pub fn linear(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Result<Self> {
        Self::new(name.into(), initial, lower, upper, false)
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn to_internal(&self, u: f64) -> f64 {
        if self.log {
            u.ln()
        } else {
            u
        }
    }
    fn to_external(&self, z: f64) -> f64 {
        if self.log {
            z.exp()
        } else {
            z
        }
    }
    fn inside(&self, u: f64) -> bool {
        u >= self.lower && u <= self.upper
    }
    /// The default simplex step and difference step in internal coordinates.
    fn steps(&self) -> (f64, f64) {
        if self.log {
            (0.2, 1e-2)
        } else {
            let w = self.upper - self.lower;
            (0.1 * w, 1e-3 * w)
        }
    }
}

/// An identified unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedUnknown {
    name: String,
    value: f64,
    se: Option<f64>,
    log: bool,
}

impl FittedUnknown {
    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The identified value.
    pub fn value(&self) -> f64 {
        self.value
    }
    /// The standard error from the curvature, in internal coordinates (of `ln u` for a
    /// log unknown, so roughly relative), or `None` if the targets do not determine it.
    pub fn se(&self) -> Option<f64> {
        self.se
    }
    /// The one-standard-error interval in the unknown's own unit (`None` if not
    /// determined).
    pub fn interval(&self) -> Option<(f64, f64)> {
        self.se.map(|s| {
            if self.log {
                (self.value * (-s).exp(), self.value * s.exp())
            } else {
                (self.value - s, self.value + s)
            }
        })
    }
}

/// The residual of one target at the fitted values.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// The target's name.
    pub name: String,
    /// The printed value.
    pub thesis: f64,
    /// Our prediction.
    pub ours: Estimate,
    /// How the residual is measured.
    pub kind: Scale,
    /// `s`, the residual's unit (relative on the log scale).
    pub sigma: f64,
    /// The weighted residual `r`.
    pub residual: f64,
}

/// The result of [`Identification::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    unknowns: Vec<FittedUnknown>,
    residuals: Vec<Residual>,
    objective: f64,
    evaluations: usize,
    failures: usize,
    converged: bool,
}

impl Fit {
    /// The unknowns at the optimum.
    pub fn unknowns(&self) -> &[FittedUnknown] {
        &self.unknowns
    }
    /// The values at the optimum.
    pub fn values(&self) -> Vec<f64> {
        self.unknowns.iter().map(|u| u.value).collect()
    }
    /// Every target's residual at the optimum.
    pub fn residuals(&self) -> &[Residual] {
        &self.residuals
    }
    /// `Σ r²` at the optimum.
    pub fn objective(&self) -> f64 {
        self.objective
    }
    /// Model evaluations, curvature included.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// Evaluations at which the model returned an error (counted as `+∞`).
    pub fn failures(&self) -> usize {
        self.failures
    }
    /// Whether every start met the simplex tolerances within the budget.
    pub fn converged(&self) -> bool {
        self.converged
    }

    /// The residuals as a comparison table, each row's band `|r| <= k`: relative
    /// `k s` on the log scale (to first order), absolute `k s` on the linear scale.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] (`ours`) for a prediction that is not finite, [`ConfigError::Negative`]
    /// for a negative `k`.
    pub fn comparison(&self, k: f64) -> Result<Comparison> {
        check::non_negative("k", k)?;
        let mut table = Comparison::new();
        for r in &self.residuals {
            let tolerance = match r.kind {
                Scale::Log => Tolerance::Relative(k * r.sigma),
                Scale::Linear => Tolerance::Absolute(k * r.sigma),
            };
            table.push(r.name.clone(), r.thesis, r.ours.value, r.ours.se, tolerance)?;
        }
        Ok(table)
    }

    /// The unknowns as CSV: `unknown,value,se,low,high` (`se` in internal coordinates;
    /// empty fields where not determined). Read back with [`Fit::unknowns_from_csv`].
    pub fn unknowns_csv(&self) -> String {
        let mut s = String::from("unknown,value,se,low,high,scale\n");
        for u in &self.unknowns {
            let (se, lo, hi) = match (u.se, u.interval()) {
                (Some(se), Some((lo, hi))) => (se.to_string(), lo.to_string(), hi.to_string()),
                _ => (String::new(), String::new(), String::new()),
            };
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                u.name,
                u.value,
                se,
                lo,
                hi,
                if u.log { "log" } else { "linear" }
            ));
        }
        s
    }

    /// Read the unknowns written by [`Fit::unknowns_csv`].
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`] for a missing header, a wrong field count, a number that does not
    /// parse or an interval that disagrees with the value and `se`.
    pub fn unknowns_from_csv(text: &str) -> Result<Vec<FittedUnknown>> {
        let mut lines = text.lines();
        if lines.next().map(str::trim) != Some("unknown,value,se,low,high,scale") {
            return Err(Error::Data(DataError::Parse {
                what: "unknowns header",
                text: text.lines().next().unwrap_or("").to_string(),
            }));
        }
        let mut out = Vec::new();
        for line in lines.filter(|l| !l.trim().is_empty()) {
            let bad = |what: &'static str| {
                Error::Data(DataError::Parse {
                    what,
                    text: line.to_string(),
                })
            };
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != 6 || f[0].is_empty() {
                return Err(bad("unknowns row (6 fields)"));
            }
            let num = |s: &str| s.parse::<f64>().map_err(|_| bad("unknowns number"));
            let log = match f[5] {
                "log" => true,
                "linear" => false,
                _ => return Err(bad("unknowns scale")),
            };
            let value = check::finite("value", num(f[1])?)?;
            let se = if f[2].is_empty() {
                None
            } else {
                Some(check::non_negative("se", num(f[2])?)?)
            };
            let u = FittedUnknown {
                name: f[0].to_string(),
                value,
                se,
                log,
            };
            let interval_ok = match (u.interval(), f[3].is_empty() && f[4].is_empty()) {
                (None, true) => true,
                (Some((lo, hi)), false) => num(f[3])? == lo && num(f[4])? == hi,
                _ => false,
            };
            if !interval_ok {
                return Err(bad("unknowns interval"));
            }
            out.push(u);
        }
        Ok(out)
    }
}

/// One point of a profile.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePoint {
    /// The value of the profiled unknown.
    pub value: f64,
    /// `Σ r²` there, the other unknowns re-fitted (or held, see [`Identification::profile`]).
    pub objective: f64,
    /// Every unknown's value there (the profiled one included).
    pub values: Vec<f64>,
}

/// Options of [`Identification::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Most model evaluations per start.
    pub max_evals: usize,
    /// Relative tolerance on `Σ r²` over the simplex.
    pub ftol: f64,
    /// Tolerance on the simplex size, in internal coordinates.
    pub xtol: f64,
    /// More starting points (in the unknowns' own units), beside the unknowns' initial
    /// values.
    pub starts: Vec<Vec<f64>>,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            max_evals: 400,
            ftol: 1e-8,
            xtol: 1e-5,
            starts: Vec::new(),
        }
    }
}

/// A weighted least-squares identification of unknowns from published targets (see the
/// [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    unknowns: Vec<Unknown>,
    targets: Vec<Target>,
    options: FitOptions,
}

impl Identification {
    /// An identification of `unknowns` from `targets`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`unknowns`, `targets`) if either is empty.
    pub fn new(unknowns: Vec<Unknown>, targets: Vec<Target>) -> Result<Self> {
        if unknowns.is_empty() {
            return Err(Error::Config(ConfigError::TooFew {
                name: "unknowns",
                value: 0,
                min: 1,
            }));
        }
        if targets.is_empty() {
            return Err(Error::Config(ConfigError::TooFew {
                name: "targets",
                value: 0,
                min: 1,
            }));
        }
        Ok(Self {
            unknowns,
            targets,
            options: FitOptions::default(),
        })
    }

    /// Set the options.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`max_evals`) below 1; [`ConfigError::NotFinite`] /
    /// [`ConfigError::NotPositive`] (`ftol`, `xtol`); [`ConfigError::LengthMismatch`] (`starts`) for a
    /// start of the wrong length; [`ConfigError::OutOfRange`] (`start`) outside the bounds.
    pub fn with_options(self, options: FitOptions) -> Result<Self> {
        if options.max_evals == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "max_evals",
                value: 0,
                min: 1,
            }));
        }
        check::positive("ftol", options.ftol)?;
        check::positive("xtol", options.xtol)?;
        for s in &options.starts {
            if s.len() != self.unknowns.len() {
                return Err(Error::Config(ConfigError::LengthMismatch {
                    name: "starts",
                    got: s.len(),
                    expected: self.unknowns.len(),
                }));
            }
            for (u, &v) in self.unknowns.iter().zip(s) {
                if !u.inside(v) {
                    return Err(Error::Config(ConfigError::OutOfRange {
                        name: "start",
                        value: v,
                        range: "the unknown's [lower, upper]",
                    }));
                }
            }
        }
        Ok(Self { options, ..self })
    }

    /// The unknowns.
    pub fn unknowns(&self) -> &[Unknown] {
        &self.unknowns
    }
    /// The targets.
    pub fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// The weighted residuals of a set of predictions, one per target.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`] (`predictions`).
    pub fn residuals(&self, predictions: &[Estimate]) -> Result<Vec<f64>> {
        if predictions.len() != self.targets.len() {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "predictions",
                got: predictions.len(),
                expected: self.targets.len(),
            }));
        }
        Ok(self
            .targets
            .iter()
            .zip(predictions)
            .map(|(t, &p)| t.residual(p).0)
            .collect())
    }

    /// Fit the unknowns: the best of Nelder–Mead runs from the initial values and every
    /// extra start, then the curvature at the optimum.
    ///
    /// # Errors
    ///
    /// [`RunError::ModelFailed`] if the model fails or returns the wrong number of
    /// predictions at the initial values; the errors of [`Identification::residuals`].
    pub fn fit<M>(&self, mut model: M) -> Result<Fit>
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        let initial: Vec<f64> = self.unknowns.iter().map(|u| u.initial).collect();
        let mut starts = vec![initial.clone()];
        starts.extend(self.options.starts.iter().cloned());
        let mut counter = Counter::default();
        // the model must work where the study starts
        let first = model(&initial).map_err(|e| {
            Error::Run(RunError::ModelFailed {
                study: "identification",
                source: Box::new(e),
            })
        })?;
        self.residuals(&first).map_err(|e| {
            Error::Run(RunError::ModelFailed {
                study: "identification",
                source: Box::new(e),
            })
        })?;
        counter.evaluations += 1;
        let free: Vec<usize> = (0..self.unknowns.len()).collect();
        let mut best: Option<(Vec<f64>, f64, bool)> = None;
        for start in &starts {
            let (x, f, converged) = self.minimise(&mut model, start, &free, &mut counter)?;
            if best.as_ref().is_none_or(|b| f < b.1) {
                best = Some((x, f, converged && best.as_ref().is_none_or(|b| b.2)));
            } else if let Some(b) = best.as_mut() {
                b.2 &= converged;
            }
        }
        let (x, _, converged) = best.ok_or(Error::Config(ConfigError::TooFew {
            name: "starts",
            value: 0,
            min: 1,
        }))?;
        self.finish(&mut model, &x, converged, counter)
    }

    /// The residuals and curvature at given values, without optimising.
    ///
    /// # Errors
    ///
    /// [`RunError::ModelFailed`] if the model fails there; [`ConfigError::LengthMismatch`]
    /// (`values`).
    pub fn evaluate<M>(&self, mut model: M, values: &[f64]) -> Result<Fit>
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        if values.len() != self.unknowns.len() {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "values",
                got: values.len(),
                expected: self.unknowns.len(),
            }));
        }
        self.finish(&mut model, values, true, Counter::default())
    }

    /// Scan unknown `index` over `values`; at each point the other unknowns are re-fitted
    /// from `from` (if `refit`) or held at `from`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`] (`index`); [`ConfigError::LengthMismatch`] (`from`);
    /// [`ConfigError::OutOfRange`] (`value`) for a value outside the unknown's bounds.
    pub fn profile<M>(
        &self,
        mut model: M,
        from: &[f64],
        index: usize,
        values: &[f64],
        refit: bool,
    ) -> Result<Vec<ProfilePoint>>
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        let n = self.unknowns.len();
        if index >= n {
            return Err(Error::Config(ConfigError::IndexOutOfRange {
                name: "index",
                index,
                len: n,
            }));
        }
        if from.len() != n {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "from",
                got: from.len(),
                expected: n,
            }));
        }
        let free: Vec<usize> = (0..n).filter(|&j| j != index).collect();
        let mut counter = Counter::default();
        let mut points = Vec::with_capacity(values.len());
        let mut start = from.to_vec();
        for &v in values {
            if !self.unknowns[index].inside(v) {
                return Err(Error::Config(ConfigError::OutOfRange {
                    name: "value",
                    value: v,
                    range: "the profiled unknown's [lower, upper]",
                }));
            }
            start[index] = v;
            let (x, f) = if refit && !free.is_empty() {
                let (x, f, _) = self.minimise(&mut model, &start, &free, &mut counter)?;
                (x, f)
            } else {
                let f = self.objective_at(&mut model, &start, &mut counter);
                (start.clone(), f)
            };
            start.clone_from(&x);
            points.push(ProfilePoint {
                value: v,
                objective: f,
                values: x,
            });
        }
        Ok(points)
    }

    /// `Σ r²` at `values` (`+∞` outside the bounds or where the model fails).
    fn objective_at<M>(&self, model: &mut M, values: &[f64], counter: &mut Counter) -> f64
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        if !self.unknowns.iter().zip(values).all(|(u, &v)| u.inside(v)) {
            return f64::INFINITY;
        }
        counter.evaluations += 1;
        match model(values).and_then(|p| self.residuals(&p)) {
            Ok(r) => {
                let f: f64 = r.iter().map(|x| x * x).sum();
                if f.is_nan() {
                    f64::INFINITY
                } else {
                    f
                }
            }
            Err(_) => {
                counter.failures += 1;
                f64::INFINITY
            }
        }
    }

    /// Nelder–Mead over the `free` unknowns, the others held at `start`.
    fn minimise<M>(
        &self,
        model: &mut M,
        start: &[f64],
        free: &[usize],
        counter: &mut Counter,
    ) -> Result<(Vec<f64>, f64, bool)>
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        let z0: Vec<f64> = free
            .iter()
            .map(|&j| self.unknowns[j].to_internal(start[j]))
            .collect();
        let step: Vec<f64> = free.iter().map(|&j| self.unknowns[j].steps().0).collect();
        let point = |z: &[f64]| -> Vec<f64> {
            let mut x = start.to_vec();
            for (k, &j) in free.iter().enumerate() {
                x[j] = self.unknowns[j].to_external(z[k]);
            }
            x
        };
        let m = nelder_mead(
            |z| self.objective_at(model, &point(z), counter),
            &z0,
            &step,
            NelderMeadOptions {
                max_evals: self.options.max_evals,
                ftol: self.options.ftol,
                xtol: self.options.xtol,
            },
        )?;
        Ok((point(&m.x), m.f, m.converged))
    }

    /// Residuals and curvature at `x`.
    fn finish<M>(
        &self,
        model: &mut M,
        x: &[f64],
        converged: bool,
        mut counter: Counter,
    ) -> Result<Fit>
    where
        M: FnMut(&[f64]) -> Result<Vec<Estimate>>,
    {
        let at = |model: &mut M, x: &[f64], counter: &mut Counter| -> Result<Vec<Estimate>> {
            counter.evaluations += 1;
            let p = model(x).map_err(|e| {
                Error::Run(RunError::ModelFailed {
                    study: "identification",
                    source: Box::new(e),
                })
            })?;
            self.residuals(&p)?;
            Ok(p)
        };
        let predictions = at(model, x, &mut counter)?;
        let residuals: Vec<Residual> = self
            .targets
            .iter()
            .zip(&predictions)
            .map(|(t, &p)| {
                let (r, s) = t.residual(p);
                Residual {
                    name: t.name.clone(),
                    thesis: t.value,
                    ours: p,
                    kind: t.scale,
                    sigma: s,
                    residual: r,
                }
            })
            .collect();
        let r0: Vec<f64> = residuals.iter().map(|r| r.residual).collect();
        let objective: f64 = r0.iter().map(|r| r * r).sum();
        // Jacobian by differences in internal coordinates (one-sided at a bound)
        let n = self.unknowns.len();
        let m = self.targets.len();
        let mut jac = DMatrix::<f64>::zeros(m, n);
        let mut usable = objective.is_finite();
        for (j, u) in self.unknowns.iter().enumerate() {
            if !usable {
                break;
            }
            let h = u.steps().1;
            let z = u.to_internal(x[j]);
            let shifted = |dz: f64| {
                let mut y = x.to_vec();
                y[j] = u.to_external(z + dz);
                y
            };
            let (plus, minus) = (shifted(h), shifted(-h));
            let eval = |model: &mut M, y: &[f64], counter: &mut Counter| -> Option<Vec<f64>> {
                if !u.inside(y[j]) {
                    return None;
                }
                at(model, y, counter)
                    .ok()
                    .and_then(|p| self.residuals(&p).ok())
                    .filter(|r| r.iter().all(|v| v.is_finite()))
            };
            let rp = eval(model, &plus, &mut counter);
            let rm = eval(model, &minus, &mut counter);
            let column: Option<Vec<f64>> = match (rp, rm) {
                (Some(p), Some(q)) => {
                    Some(p.iter().zip(&q).map(|(a, b)| (a - b) / (2.0 * h)).collect())
                }
                (Some(p), None) => Some(p.iter().zip(&r0).map(|(a, b)| (a - b) / h).collect()),
                (None, Some(q)) => Some(r0.iter().zip(&q).map(|(a, b)| (a - b) / h).collect()),
                (None, None) => None,
            };
            match column {
                Some(c) => {
                    for (i, v) in c.into_iter().enumerate() {
                        jac[(i, j)] = v;
                    }
                }
                None => usable = false,
            }
        }
        let se = if usable {
            standard_errors(&jac)
        } else {
            vec![None; n]
        };
        Ok(Fit {
            unknowns: self
                .unknowns
                .iter()
                .zip(x)
                .zip(se)
                .map(|((u, &v), se)| FittedUnknown {
                    name: u.name.clone(),
                    value: v,
                    se,
                    log: u.log,
                })
                .collect(),
            residuals,
            objective,
            evaluations: counter.evaluations,
            failures: counter.failures,
            converged,
        })
    }
}

#[derive(Debug, Default)]
struct Counter {
    evaluations: usize,
    failures: usize,
}

/// `sqrt(diag((JᵀJ)⁻¹))`, `None` for unknowns in a direction without curvature.
fn standard_errors(jac: &DMatrix<f64>) -> Vec<Option<f64>> {
    let n = jac.ncols();
    let fisher = jac.transpose() * jac;
    let svd = fisher.svd(true, true);
    let (Some(v_t), values) = (svd.v_t, svd.singular_values) else {
        return vec![None; n];
    };
    let largest = values.iter().copied().fold(0.0, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return vec![None; n];
    }
    let mut var = vec![0.0; n];
    let mut undetermined = vec![false; n];
    for k in 0..values.len() {
        let s = values[k];
        for j in 0..n {
            let vjk = v_t[(k, j)];
            if s > 1e-9 * largest {
                var[j] += vjk * vjk / s;
            } else if vjk.abs() > 1e-6 {
                undetermined[j] = true;
            }
        }
    }
    (0..n)
        .map(|j| (!undetermined[j] && var[j].is_finite()).then(|| var[j].sqrt()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_precision_is_half_the_last_digit() {
        let cases = [
            ("0.0515", 0.0515, 5e-5),
            ("1.0655e-5", 1.0655e-5, 5e-10),
            ("93", 93.0, 0.5),
            ("-28.38", -28.38, 5e-3),
            ("2E3", 2000.0, 500.0),
        ];
        for (text, v, p) in cases {
            let t = Target::printed("x", text, Scale::Linear).unwrap();
            assert_eq!(t.value(), v);
            assert!((t.precision() / p - 1.0).abs() < 1e-12, "{text}");
        }
        assert!(Target::printed("x", "abc", Scale::Linear).is_err());
        assert!(Target::printed("x", "-1", Scale::Log).is_err());
        assert!(Target::printed("x", "1e", Scale::Linear).is_err());
    }

    /// Weighted linear least squares has an exact answer: the fit must find it, and the
    /// curvature must give its exact covariance.
    #[test]
    fn linear_model_recovers_the_exact_estimate_and_covariance() {
        // y_i = a + b t_i, published with precisions s_i
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [1.1, 2.9, 5.2, 6.8, 9.1];
        let s = [0.1, 0.2, 0.1, 0.3, 0.2];
        let targets: Vec<Target> = (0..5)
            .map(|i| Target::new(format!("y{i}"), y[i], s[i], Scale::Linear).unwrap())
            .collect();
        let unknowns = vec![
            Unknown::linear("a", 0.0, -10.0, 10.0).unwrap(),
            Unknown::linear("b", 1.0, -10.0, 10.0).unwrap(),
        ];
        let study = Identification::new(unknowns, targets).unwrap();
        let fit = study
            .fit(|p: &[f64]| {
                Ok(t.iter()
                    .map(|&ti| Estimate::exact(p[0] + p[1] * ti))
                    .collect())
            })
            .unwrap();
        // normal equations
        let (mut s00, mut s01, mut s11, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..5 {
            let w = 1.0 / (s[i] * s[i]);
            s00 += w;
            s01 += w * t[i];
            s11 += w * t[i] * t[i];
            r0 += w * y[i];
            r1 += w * y[i] * t[i];
        }
        let det = s00 * s11 - s01 * s01;
        let a = (s11 * r0 - s01 * r1) / det;
        let b = (s00 * r1 - s01 * r0) / det;
        let v = fit.values();
        assert!(
            (v[0] - a).abs() < 1e-4 && (v[1] - b).abs() < 1e-4,
            "{v:?} vs {a}, {b}"
        );
        let se_a = (s11 / det).sqrt();
        let se_b = (s00 / det).sqrt();
        let se = [
            fit.unknowns()[0].se().unwrap(),
            fit.unknowns()[1].se().unwrap(),
        ];
        assert!((se[0] / se_a - 1.0).abs() < 1e-6, "{} vs {se_a}", se[0]);
        assert!((se[1] / se_b - 1.0).abs() < 1e-6, "{} vs {se_b}", se[1]);
        let back = Fit::unknowns_from_csv(&fit.unknowns_csv()).unwrap();
        assert_eq!(back, fit.unknowns());
    }

    /// Two unknowns that enter only as a product: neither is determined.
    #[test]
    fn a_flat_direction_is_reported_as_not_determined() {
        let targets = vec![
            Target::new("y1", 6.0, 0.01, Scale::Log).unwrap(),
            Target::new("y2", 12.0, 0.01, Scale::Log).unwrap(),
        ];
        let unknowns = vec![
            Unknown::log("a", 1.0, 0.01, 100.0).unwrap(),
            Unknown::log("b", 1.0, 0.01, 100.0).unwrap(),
            Unknown::linear("c", 0.5, 0.0, 5.0).unwrap(),
        ];
        let study = Identification::new(unknowns, targets).unwrap();
        let model = |p: &[f64]| {
            Ok(vec![
                Estimate::exact(p[0] * p[1] * (1.0 + p[2])),
                Estimate::exact(p[0] * p[1] * (1.0 + 3.0 * p[2])),
            ])
        };
        let fit = study.fit(model).unwrap();
        assert!(fit.objective() < 1e-6, "{}", fit.objective());
        let v = fit.values();
        assert!(
            (v[0] * v[1] - 3.0).abs() < 1e-3 && (v[2] - 1.0).abs() < 1e-3,
            "{v:?}"
        );
        assert_eq!(fit.unknowns()[0].se(), None);
        assert_eq!(fit.unknowns()[1].se(), None);
        assert!(fit.unknowns()[2].se().is_some());
        // the profile of `a` is flat: the product absorbs it
        let prof = study.profile(model, &v, 0, &[0.5, 2.0, 8.0], true).unwrap();
        assert!(prof.iter().all(|p| p.objective < 1e-4), "{prof:?}");
        let held = study.profile(model, &v, 0, &[0.5, 2.0], false).unwrap();
        assert!(held.iter().all(|p| p.objective > 1.0));
    }

    #[test]
    fn failures_and_bad_input_are_named() {
        let targets = vec![Target::new("y", 1.0, 0.1, Scale::Log).unwrap()];
        let unknowns = vec![Unknown::log("a", 1.0, 0.1, 10.0).unwrap()];
        let study = Identification::new(unknowns.clone(), targets.clone()).unwrap();
        let failing = |_: &[f64]| -> Result<Vec<Estimate>> {
            Err(Error::Config(ConfigError::NotSupported {
                method: "m",
                reason: "r",
            }))
        };
        assert!(matches!(
            study.fit(failing),
            Err(Error::Run(RunError::ModelFailed { .. }))
        ));
        let short = |_: &[f64]| Ok(Vec::new());
        assert!(matches!(
            study.fit(short),
            Err(Error::Run(RunError::ModelFailed { .. }))
        ));
        // a model that fails away from the start is +∞ there, and counted
        let fit = study
            .fit(|p: &[f64]| {
                if p[0] > 1.5 {
                    Err(Error::Config(ConfigError::NotSupported {
                        method: "m",
                        reason: "r",
                    }))
                } else {
                    Ok(vec![Estimate::exact(p[0] * 2.0)])
                }
            })
            .unwrap();
        assert!((fit.values()[0] - 0.5).abs() < 1e-3);
        assert!(Identification::new(vec![], targets.clone()).is_err());
        assert!(Identification::new(unknowns.clone(), vec![]).is_err());
        assert!(Unknown::log("a", 1.0, 0.0, 1.0).is_err());
        assert!(Unknown::linear("a", 3.0, 0.0, 1.0).is_err());
        assert!(Unknown::linear("a", 0.5, 1.0, 1.0).is_err());
        let opts = FitOptions {
            starts: vec![vec![20.0]],
            ..FitOptions::default()
        };
        assert!(study.clone().with_options(opts).is_err());
        assert!(study
            .profile(|_: &[f64]| Ok(vec![]), &[1.0], 3, &[1.0], true)
            .is_err());
        assert!(Fit::unknowns_from_csv("unknown,value\n").is_err());
        assert!(
            Fit::unknowns_from_csv("unknown,value,se,low,high,scale\na,1,0.1,0,2,log\n").is_err()
        );
    }
}
