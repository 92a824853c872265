//! The weighted least-squares fit of the unknowns to the targets, its curvature and
//! profiles.

use crate::error::{ConfigError, DataError, RunError};
use nalgebra::DMatrix;

use crate::check;
use crate::error::{Error, Result};
use crate::optimise::{nelder_mead, NelderMeadOptions};

use crate::studies::{Comparison, Tolerance};

use super::target::{Estimate, Scale, Target, Unknown};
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
/// [module docs](super)).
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
        check::at_least("unknowns", unknowns.len(), 1)?;
        check::at_least("targets", targets.len(), 1)?;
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
