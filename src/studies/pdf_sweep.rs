//! Parameter sweeps with an ensemble per value and the PDFs of chosen observables at one
//! time (Fig. 3.5), the histogram ranges chosen by a pilot run.

use std::time::Instant;

use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, Histogram};
use crate::error::{ConfigError, DataError, Error, Result};
use crate::integrate::sde::SdeScheme;
use crate::limits::MAX_BINS;
use crate::system::{State, StochasticSystem};

use super::ensemble_sweep::{pilot_ranges, EnsembleSweep};
use crate::integrate::grid::output_index;

/// The seed of the pilot run is the main seed with these bits flipped, so that the pilot's
/// paths are not the first paths of the main run.
pub const PILOT_SEED_MASK: u64 = 0x9e37;

/// An ensemble with histograms of some observables at every output time, their ranges
/// chosen before the run by a pilot ensemble ([`pilot_ranges`](super::pilot_ranges): every
/// pilot sample and `mean ± k·std` of each observable at the PDF time over the pilot's
/// paths; default 64 paths, `k = 5`, 50 bins; the pilot runs on
/// the output times `{t/2, t}` with seed `seed ^` [`PILOT_SEED_MASK`]). Samples outside
/// the range count in the total only, so a density integrates to the fraction inside.
///
/// [`PdfEnsemble::run`] runs one system; [`PdfEnsemble::sweep`] builds a system from each
/// parameter value with a closure and runs each (Fig. 3.5: the PDFs of δ̇ at 0.2 s for
/// five speeds λ1).
///
/// # Example
///
/// ```
/// use geardyn::excitation::WhiteNoise;
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::PdfEnsemble;
/// use geardyn::system::State;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let grid = [0.001, 0.002];
/// let pdfs = PdfEnsemble::new(200, &grid, 1e-5, 0.002, &[0, 1])?.seed(3).bins(20)?;
/// let intensity = ref1.noise().intensity();
/// let runs = pdfs.sweep(&[1.0, 2.0], Sra1, |a| {
///     let noise = WhiteNoise::from_intensity(a * intensity)?;
///     Ok((ref1.clone().with_noise(noise), State::<2>::zeros()))
/// }, None)?;
/// let (lo, hi) = runs[0].ranges[0];
/// assert!(lo < runs[0].stats.moments(0, 1).mean() && runs[0].stats.moments(0, 1).mean() < hi);
/// let inside: f64 = runs[1].pdfs[0].density().iter().map(|d| d * runs[1].pdfs[0].width()).sum();
/// assert!(inside > 0.9 && inside <= 1.0 + 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PdfEnsemble {
    paths: u64,
    grid: Vec<f64>,
    grids: Vec<(f64, Vec<f64>)>,
    step: f64,
    time: f64,
    observables: Vec<usize>,
    seed: u64,
    bins: usize,
    pilot_paths: u64,
    sigmas: f64,
    batch: usize,
}

/// One run of a [`PdfEnsemble`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct PdfRun {
    /// The parameter value (NaN for [`PdfEnsemble::run`]).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    pub value: f64,
    /// The histogram range of each observable, in the order asked for.
    pub ranges: Vec<(f64, f64)>,
    /// The statistics of the main run (histogram `h` is the `h`-th observable asked for).
    pub stats: EnsembleStats,
    /// The PDF of each observable at the PDF time, in the order asked for.
    pub pdfs: Vec<Histogram>,
    /// Wall-clock seconds of the pilot and the main run.
    pub seconds: f64,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(PdfRun, "pdf run");

impl PdfRun {
    /// The invariants of a run the library writes (checked on reading; the statistics and
    /// densities are checked as they are read): a PDF per range, each on its range
    /// `low < high` (finite), and a wall clock `≥ 0`.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> Result<()> {
        crate::check::data::lengths("pdf run densities", self.ranges.len(), &[self.pdfs.len()])?;
        crate::check::data::seconds(self.seconds)?;
        if self.value.is_infinite() {
            return Err(DataError::Inadmissible {
                what: "pdf run value",
                value: self.value,
            }
            .into());
        }
        for (&(low, high), pdf) in self.ranges.iter().zip(&self.pdfs) {
            if !(low.is_finite() && high.is_finite() && low < high) || pdf.range() != (low, high) {
                return Err(DataError::InvalidExtremes {
                    name: "pdf run range",
                    min: low,
                    max: high,
                }
                .into());
            }
        }
        Ok(())
    }
}

impl PdfEnsemble {
    /// `paths` paths on the output times `grid` with the fixed step `step`, histograms of
    /// the `observables` (indices of the system's observables) with the PDFs at the output
    /// time `time`. Defaults: seed 0, 50 bins, a 64-path pilot, ranges `mean ± 5 std`.
    ///
    /// # Errors
    ///
    /// Those of [`EnsembleConfig::new`], [`ConfigError::TooFew`] (`observables`) for none,
    /// [`ConfigError::NotAnOutputTime`] if `time` is not on `grid`.
    pub fn new(
        paths: u64,
        grid: &[f64],
        step: f64,
        time: f64,
        observables: &[usize],
    ) -> Result<Self> {
        EnsembleConfig::new(paths, 0.0, grid, step)?;
        output_index(grid, time)?;
        check::at_least("observables", observables.len(), 1)?;
        Ok(Self {
            paths,
            grid: grid.to_vec(),
            grids: Vec::new(),
            step,
            time,
            observables: observables.to_vec(),
            seed: 0,
            bins: 50,
            pilot_paths: 64,
            sigmas: 5.0,
            batch: 64,
        })
    }
    /// The base seed of the main runs (the same for every value of a sweep).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The number of bins of each histogram.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`bins`) for zero, [`ConfigError::TooLarge`] above
    /// [`MAX_BINS`].
    pub fn bins(mut self, bins: usize) -> Result<Self> {
        if bins == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "bins",
                value: 0,
                min: 1,
            }));
        }
        self.bins = check::size("bins", bins, MAX_BINS)?;
        Ok(self)
    }
    /// The pilot: `paths` paths, ranges `mean ± sigmas · std`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`pilot paths`) below 2,
    /// [`ConfigError::NotPositive`] / [`ConfigError::NotFinite`] (`sigmas`).
    pub fn pilot(mut self, paths: u64, sigmas: f64) -> Result<Self> {
        if paths < 2 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "pilot paths",
                value: usize::try_from(paths).unwrap_or(0),
                min: 2,
            }));
        }
        self.sigmas = check::positive("sigmas", sigmas)?;
        self.pilot_paths = paths;
        Ok(self)
    }
    /// The paths per batch of the main run (it never changes the numbers).
    ///
    /// # Errors
    ///
    /// Those of [`EnsembleConfig::batch_size`].
    pub fn batch_size(mut self, batch: usize) -> Result<Self> {
        EnsembleConfig::new(self.paths, 0.0, &self.grid, self.step)?.batch_size(batch)?;
        self.batch = batch;
        Ok(self)
    }
    /// Run the sweep's value `value` on its own output times `grid` (which must hold the
    /// PDF time), e.g. a denser grid for the one value whose statistics over time are
    /// wanted.
    ///
    /// # Errors
    ///
    /// Those of [`PdfEnsemble::new`] for `grid`, [`ConfigError::NotFinite`] (`value`).
    pub fn grid_for(mut self, value: f64, grid: &[f64]) -> Result<Self> {
        check::finite("value", value)?;
        EnsembleConfig::new(self.paths, 0.0, grid, self.step)?;
        output_index(grid, self.time)?;
        self.grids.retain(|(v, _)| *v != value);
        self.grids.push((value, grid.to_vec()));
        Ok(self)
    }

    /// Run one system from `x0`: the pilot, then the main run with the histograms;
    /// `progress(done, total)` is called as paths finish.
    ///
    /// # Errors
    ///
    /// Those of [`Ensemble::run`] ([`ConfigError::IndexOutOfRange`] for an observable the
    /// system does not have).
    pub fn run<S, Sch, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        x0: State<N>,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
    ) -> Result<PdfRun>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        let start = Instant::now();
        let (config, ranges) = self.configure(&self.grid, system, scheme, x0)?;
        let mut ensemble = Ensemble::new(system, scheme, config).initial_state(x0);
        if let Some(p) = progress {
            ensemble = ensemble.progress(p);
        }
        let mut run = self.reduce(f64::NAN, ranges, ensemble.run()?.into_stats())?;
        run.seconds = start.elapsed().as_secs_f64();
        Ok(run)
    }

    /// The configuration of the main run of one value on `grid` from `x0`: the pilot
    /// ensemble, then the histogram ranges it gives.
    fn configure<S, Sch, const N: usize, const M: usize>(
        &self,
        grid: &[f64],
        system: &S,
        scheme: Sch,
        x0: State<N>,
    ) -> Result<(EnsembleConfig, Vec<(f64, f64)>)>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        if let Some(&k) = self
            .observables
            .iter()
            .find(|&&k| k >= S::OBSERVABLES.len())
        {
            return Err(Error::Config(ConfigError::IndexOutOfRange {
                name: "observable",
                index: k,
                len: S::OBSERVABLES.len(),
            }));
        }
        let pilot_grid = [0.5 * self.time, self.time];
        let pilot_config = EnsembleConfig::new(self.pilot_paths, 0.0, &pilot_grid, self.step)?
            .seed(self.seed ^ PILOT_SEED_MASK);
        let pilot = Ensemble::new(system, scheme, pilot_config)
            .initial_state(x0)
            .run()?;
        let mut config = EnsembleConfig::new(self.paths, 0.0, grid, self.step)?
            .seed(self.seed)
            .batch_size(self.batch)?;
        let targets: Vec<(usize, usize)> = self.observables.iter().map(|&k| (k, 1)).collect();
        let ranges = pilot_ranges(core::slice::from_ref(pilot.stats()), &targets, self.sigmas)?;
        for (&k, &(low, high)) in self.observables.iter().zip(&ranges) {
            config = config.histogram(k, low, high, self.bins)?;
        }
        Ok((config, ranges))
    }

    /// The run of one value from its main ensemble's statistics.
    fn reduce(&self, value: f64, ranges: Vec<(f64, f64)>, stats: EnsembleStats) -> Result<PdfRun> {
        let i = output_index(stats.grid(), self.time)?;
        let pdfs = (0..self.observables.len())
            .map(|h| stats.histogram(h, i).clone())
            .collect();
        Ok(PdfRun {
            value,
            ranges,
            stats,
            pdfs,
            seconds: 0.0,
        })
    }

    /// The output times of value `value`: its own ([`PdfEnsemble::grid_for`]) or the
    /// common grid.
    fn grid_of(&self, value: f64) -> &[f64] {
        self.grids
            .iter()
            .find(|(w, _)| *w == value)
            .map_or(self.grid.as_slice(), |(_, g)| g.as_slice())
    }

    /// Run a sweep: `build(value)` gives the system and its initial state for each value;
    /// every value runs with the same seed (common random numbers), on the grid of
    /// [`PdfEnsemble::grid_for`] if it has one — an [`EnsembleSweep`] whose points each
    /// run a pilot first. `progress(index, done, total)` is called as in
    /// [`EnsembleSweep::progress`] (the pilot runs unreported).
    ///
    /// # Errors
    ///
    /// Whatever `build` returns, and those of [`PdfEnsemble::run`].
    pub fn sweep<S, Sch, F, const N: usize, const M: usize>(
        &self,
        values: &[f64],
        scheme: Sch,
        mut build: F,
        progress: Option<&(dyn Fn(usize, u64, u64) + Sync)>,
    ) -> Result<Vec<PdfRun>>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
        F: FnMut(f64) -> Result<(S, State<N>)>,
    {
        let base = EnsembleConfig::new(self.paths, 0.0, &self.grid, self.step)?.seed(self.seed);
        let mut sweep = EnsembleSweep::new(base);
        if let Some(p) = progress {
            sweep = sweep.progress(p);
        }
        let ranges = core::cell::RefCell::new(Vec::new());
        let points = sweep.run_points(
            values,
            |v| build(v).map(|(system, x0)| (system, Some(x0))),
            scheme,
            |_, v, system: &S, x0| {
                let x0 = x0.unwrap_or_else(State::zeros);
                let (config, r) = self.configure(self.grid_of(v), system, scheme, x0)?;
                *ranges.borrow_mut() = r;
                Ok(config)
            },
            |v, _, result| self.reduce(v, ranges.take(), result.into_stats()),
        )?;
        Ok(points
            .into_iter()
            .map(|p| PdfRun {
                seconds: p.seconds,
                ..p.value
            })
            .collect())
    }
}
