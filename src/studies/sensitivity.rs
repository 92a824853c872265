//! Two-parameter sensitivity tables (Table 3.4): an ensemble per cell with common random
//! numbers, the standard deviation of an observable at one time per cell, and the average
//! increase rates κ1, κ2 of Eqs. 3.30–3.31 with jackknife standard errors.

use crate::analysis::increase_rates;
use crate::ensemble::{Ensemble, EnsembleConfig, Moments};
use crate::error::{ConfigError, Error, Result};
use crate::integrate::grid::output_index;
use crate::integrate::sde::SdeScheme;
use crate::system::{State, StochasticSystem};

use super::jackknife::{jackknife, GroupedMoments, JackknifeEstimate};

/// A two-parameter sensitivity study (Section 3.3.4, Table 3.4): for every pair of a row
/// value `a` and a column value `b` a system is built by a closure and run as an ensemble
/// — every cell with the same seed (common random numbers), so that differences between
/// cells are not masked by independent noise — and the standard deviation of one
/// observable at one output time is kept per cell, in jackknife groups of paths
/// ([`GroupedMoments`]). κ1 (along a row, the columns increasing) and κ2 (along a column)
/// are [`increase_rates`] of the table of standard deviations (Eqs. 3.30–3.31), with
/// delete-a-group [`jackknife`] standard errors (the cells share their paths, so the
/// cells' errors are correlated and do not propagate independently).
///
/// # Example
///
/// ```
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::SensitivityTable;
/// use geardyn::system::{NoiseKind, State, StochasticSystem, System};
/// use nalgebra::SMatrix;
///
/// /// `dx = −x dt + σ dW`: linear, so std x(t) ∝ σ path by path.
/// #[derive(Debug)]
/// struct Ou { sigma: f64 }
/// impl System<1> for Ou {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) { out[0] = -x[0]; }
///     fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) { out[0] = x[0]; }
/// }
/// impl StochasticSystem<1, 1> for Ou {
///     fn noise_kind(&self) -> NoiseKind { NoiseKind::Additive }
///     fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
///         out[(0, 0)] = self.sigma;
///     }
/// }
///
/// let study = SensitivityTable::new(&[1.0, 2.0], &[1.0, 1.5], 40, &[0.5], 0.5, 0.01)?
///     .seed(7)
///     .groups(5)?;
/// let table = study.run(Sra1, |a, b| Ok((Ou { sigma: a * b }, State::<1>::zeros())))?;
/// // common random numbers and a linear response: each ratio is the ratio of the σs
/// assert!((table.kappa1.estimate - 1.5).abs() < 1e-9);
/// assert!((table.kappa2.estimate - 2.0).abs() < 1e-9);
/// assert!(table.kappa1.standard_error < 1e-9);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Clone)]
pub struct SensitivityTable<'a> {
    rows: Vec<f64>,
    columns: Vec<f64>,
    paths: u64,
    grid: Vec<f64>,
    time: f64,
    output: usize,
    step: f64,
    seed: u64,
    observable: usize,
    groups: usize,
    progress: Option<&'a (dyn Fn(usize, u64, u64) + Sync)>,
}

impl core::fmt::Debug for SensitivityTable<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SensitivityTable")
            .field("rows", &self.rows)
            .field("columns", &self.columns)
            .field("paths", &self.paths)
            .field("grid", &self.grid)
            .field("time", &self.time)
            .field("step", &self.step)
            .field("seed", &self.seed)
            .field("observable", &self.observable)
            .field("groups", &self.groups)
            .finish_non_exhaustive()
    }
}

/// The result of a [`SensitivityTable`]: per cell `[row][column]` the moments of the
/// observable at the study's time in jackknife groups, the standard deviation and its
/// standard error (from the fourth moment, [`Moments::std_standard_error`]), and κ1, κ2.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct SensitivityResult {
    /// The row parameter values (κ2 runs along them).
    pub rows: Vec<f64>,
    /// The column parameter values (κ1 runs along them).
    pub columns: Vec<f64>,
    /// The output time of the statistic (s).
    pub time: f64,
    /// The moments of every cell, `[row][column]`, by jackknife group.
    pub cells: Vec<Vec<GroupedMoments>>,
    /// Standard deviation of every cell, `[row][column]`.
    pub std: Vec<Vec<f64>>,
    /// Its standard error (fourth-moment delta method), `[row][column]`.
    pub std_se: Vec<Vec<f64>>,
    /// κ1 (Eq. 3.30) of the table of standard deviations, with its jackknife error.
    pub kappa1: JackknifeEstimate,
    /// κ2 (Eq. 3.31), with its jackknife error.
    pub kappa2: JackknifeEstimate,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(SensitivityResult, "sensitivity result");

/// The standard deviation of every cell, `[row][column]`, from all groups but `skip`.
fn std_table(cells: &[Vec<GroupedMoments>], skip: Option<usize>) -> Result<Vec<Vec<f64>>> {
    cells
        .iter()
        .map(|row| {
            row.iter()
                .map(|c| c.merged(skip).map(|m| m.std()))
                .collect()
        })
        .collect()
}

impl SensitivityResult {
    /// The standard deviation of every cell, `[row][column]`, from all jackknife groups but
    /// `skip` (`None`: all of them) — the table a jackknife of any statistic of the cells
    /// recomputes, as κ1 and κ2 are.
    ///
    /// # Errors
    ///
    /// Those of [`GroupedMoments::merged`] (a group index out of range).
    pub fn std_table(&self, skip: Option<usize>) -> Result<Vec<Vec<f64>>> {
        std_table(&self.cells, skip)
    }

    /// The invariants of a result the library writes (checked on reading): finite
    /// parameter values and time, every table `rows × columns`, cells with the same
    /// number of groups as κ1 and κ2, standard deviations and errors not negative.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> Result<()> {
        use crate::check::data::{lengths, non_negative};
        use crate::error::DataError;
        for v in self.rows.iter().chain(&self.columns).chain([&self.time]) {
            if !v.is_finite() {
                return Err(DataError::Inadmissible {
                    what: "sensitivity parameter",
                    value: *v,
                }
                .into());
            }
        }
        let (n, m) = (self.rows.len(), self.columns.len());
        lengths(
            "sensitivity rows",
            n,
            &[self.cells.len(), self.std.len(), self.std_se.len()],
        )?;
        for i in 0..n {
            lengths(
                "sensitivity columns",
                m,
                &[self.cells[i].len(), self.std[i].len(), self.std_se[i].len()],
            )?;
            non_negative("standard deviation", &self.std[i])?;
            non_negative("standard error", &self.std_se[i])?;
            for c in &self.cells[i] {
                lengths("jackknife groups", self.kappa1.groups, &[c.groups()])?;
            }
        }
        self.kappa1.validate()?;
        self.kappa2.validate()?;
        lengths(
            "jackknife groups",
            self.kappa1.groups,
            &[self.kappa2.groups],
        )
    }
}

impl<'a> SensitivityTable<'a> {
    /// A study over `rows × columns` parameter values (each at least two, as
    /// [`increase_rates`] needs), `paths` paths per cell run on the output times `grid`
    /// with the fixed step `step`, the statistic at the output time `time`. Defaults:
    /// seed 0, observable 0, 10 jackknife groups (fewer with fewer paths).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`rows`, `columns`) below two values,
    /// [`ConfigError::NotFinite`] (`parameter`), those of [`EnsembleConfig::new`], and
    /// [`ConfigError::NotAnOutputTime`] if `time` is not on `grid`.
    pub fn new(
        rows: &[f64],
        columns: &[f64],
        paths: u64,
        grid: &[f64],
        time: f64,
        step: f64,
    ) -> Result<Self> {
        for (name, v) in [("rows", rows), ("columns", columns)] {
            crate::check::at_least(name, v.len(), 2)?;
            for &p in v {
                crate::check::finite("parameter", p)?;
            }
        }
        EnsembleConfig::new(paths, 0.0, grid, step)?;
        let output = output_index(grid, time)?;
        Ok(Self {
            rows: rows.to_vec(),
            columns: columns.to_vec(),
            paths,
            grid: grid.to_vec(),
            time,
            output,
            step,
            seed: 0,
            observable: 0,
            groups: 10usize.min(usize::try_from(paths).unwrap_or(usize::MAX)),
            progress: None,
        })
    }
    /// The seed of every cell (common random numbers).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The observable whose standard deviation is tabled (an index of the system's
    /// observables; checked when the study runs).
    pub fn observable(mut self, observable: usize) -> Self {
        self.observable = observable;
        self
    }
    /// Report progress as `progress(cell index, paths done, paths)`, the cells numbered
    /// row by row (`row · columns + column`): once with no path done as each cell's
    /// ensemble starts, then from the worker threads as its batches finish (possibly out
    /// of order) — as [`EnsembleSweep::progress`](super::EnsembleSweep::progress).
    pub fn progress(self, progress: &'a (dyn Fn(usize, u64, u64) + Sync)) -> Self {
        Self {
            progress: Some(progress),
            ..self
        }
    }
    /// The number of jackknife groups (path `i` in group `i mod groups`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`groups`) below 2, [`ConfigError::OutOfRange`] (`groups`)
    /// above the number of paths, [`ConfigError::TooLarge`] above
    /// [`MAX_JACKKNIFE_GROUPS`](super::MAX_JACKKNIFE_GROUPS).
    pub fn groups(mut self, groups: usize) -> Result<Self> {
        GroupedMoments::new(groups, 0, 0)?;
        if groups as u64 > self.paths {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "groups",
                value: groups as f64,
                range: "[2, paths]",
            }));
        }
        self.groups = groups;
        Ok(self)
    }

    /// Run the study: `build(a, b)` gives the system and its initial state for the row
    /// value `a` and the column value `b`; cells run row by row.
    ///
    /// # Errors
    ///
    /// Whatever `build` returns, those of [`Ensemble::run_with`] (e.g.
    /// [`ConfigError::IndexOutOfRange`] for an observable the system does not have), and
    /// those of [`increase_rates`] and [`jackknife`] (a cell with zero spread).
    pub fn run<S, Sch, F, const N: usize, const M: usize>(
        &self,
        scheme: Sch,
        mut build: F,
    ) -> Result<SensitivityResult>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
        F: FnMut(f64, f64) -> Result<(S, State<N>)>,
    {
        let mut cells = Vec::with_capacity(self.rows.len());
        for (r, &a) in self.rows.iter().enumerate() {
            let mut row = Vec::with_capacity(self.columns.len());
            for (c, &b) in self.columns.iter().enumerate() {
                let (system, x0) = build(a, b)?;
                let config =
                    EnsembleConfig::new(self.paths, 0.0, &self.grid, self.step)?.seed(self.seed);
                let reduction = GroupedMoments::new(self.groups, self.output, self.observable)?;
                let cell = r * self.columns.len() + c;
                let report = |done, total| {
                    if let Some(progress) = self.progress {
                        progress(cell, done, total);
                    }
                };
                report(0, self.paths);
                let (_, grouped) = Ensemble::new(&system, scheme, config)
                    .initial_state(x0)
                    .progress(&report)
                    .run_with(reduction)?;
                row.push(grouped);
            }
            cells.push(row);
        }
        let all: Vec<Vec<Moments>> = cells
            .iter()
            .map(|row| row.iter().map(|g| g.merged(None)).collect())
            .collect::<Result<_>>()?;
        let [kappa1, kappa2] = jackknife(self.groups, |skip| {
            let k = increase_rates(&std_table(&cells, skip)?)?;
            Ok([k.kappa1, k.kappa2])
        })?;
        Ok(SensitivityResult {
            rows: self.rows.clone(),
            columns: self.columns.clone(),
            time: self.time,
            std: all
                .iter()
                .map(|r| r.iter().map(Moments::std).collect())
                .collect(),
            std_se: all
                .iter()
                .map(|r| r.iter().map(Moments::std_standard_error).collect())
                .collect(),
            cells,
            kappa1,
            kappa2,
        })
    }
}
