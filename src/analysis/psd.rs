//! The Welch spectrum of an observable averaged over an ensemble's paths, streaming: each
//! finished path's average periodogram is added to exact sums and the path is dropped.

use super::{Spectrum, Welch};
use crate::check;
use crate::ensemble::{ExactSum, PathOutputs, Reduction};
use crate::error::{ConfigError, Error, MergeError, Result};

/// Relative tolerance on the spacing of the output grid against the Welch sample
/// interval (the grid's times are sums of steps, so they carry rounding).
const SPACING_TOLERANCE: f64 = 1e-9;

/// The power spectral density of one observable over an ensemble's output grid, averaged
/// over the paths ([`crate::analysis::Welch`] per path, then the mean over paths), with
/// the standard error of each bin from the spread between paths. A [`Reduction`]: the
/// sums are exact ([`ExactSum`]), so the spectrum is bit-identical for any threads,
/// batches and shards. No path is saved.
///
/// The output grid must be uniform with the Welch interval `dt` and hold at least one
/// segment; start it after the transient for a stationary spectrum.
///
/// ```
/// use geardyn::analysis::{Welch, WelchPsd};
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
///
/// let ref1 = geardyn::presets::ref1()?;
/// // δ every 20 µs over [0.01, 0.03] s: 1001 samples
/// let grid: Vec<f64> = (0..=1000).map(|i| 0.01 + i as f64 * 2e-5).collect();
/// let welch = Welch::new(256, 2e-5)?;
/// let config = EnsembleConfig::new(8, 0.0, &grid, 1e-5)?.seed(1);
/// let (_, psd) = Ensemble::new(&ref1, Sra1, config).run_with(WelchPsd::new(0, &grid, welch)?)?;
/// let s = psd.spectrum()?;
/// assert_eq!((s.series(), s.segments()), (8, 6));
/// assert!(s.std_error().is_some() && s.variance() > 0.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct WelchPsd {
    observable: usize,
    outputs: usize,
    welch: Welch,
    sum: Vec<ExactSum>,
    sum_sq: Vec<ExactSum>,
    paths: u64,
}

impl WelchPsd {
    /// The spectrum of observable `observable` on the run's output `grid` with `welch`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`grid`) for fewer output times than one segment;
    /// [`ConfigError::NotIncreasing`] / [`ConfigError::NotFinite`] (`grid`);
    /// [`ConfigError::OutOfRange`] (`grid spacing`) if a spacing differs from `welch.dt()`
    /// by more than `1e-9` of it.
    pub fn new(observable: usize, grid: &[f64], welch: Welch) -> Result<Self> {
        crate::check::times("grid", grid)?;
        crate::check::at_least("grid", grid.len(), welch.segment())?;
        let dt = welch.dt();
        for w in grid.windows(2) {
            let h = w[1] - w[0];
            if !((h - dt).abs() <= SPACING_TOLERANCE * dt) {
                return Err(Error::Config(ConfigError::OutOfRange {
                    name: "grid spacing",
                    value: h,
                    range: "the Welch sample interval dt, within 1e-9 of it",
                }));
            }
        }
        let bins = welch.bins();
        Ok(Self {
            observable,
            outputs: grid.len(),
            welch,
            sum: vec![ExactSum::default(); bins],
            sum_sq: vec![ExactSum::default(); bins],
            paths: 0,
        })
    }
    /// The paths seen.
    pub fn paths(&self) -> u64 {
        self.paths
    }
    /// The mean over paths of their Welch densities, with the standard error of each bin
    /// `√((Σ G² − n Ḡ²) / (n (n − 1)))` (`None` for one path).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`paths`) before any path.
    pub fn spectrum(&self) -> Result<Spectrum> {
        if self.paths == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "paths",
                value: 0,
                min: 1,
            }));
        }
        let n = self.paths as f64;
        let density: Vec<f64> = self.sum.iter().map(|s| s.to_f64() / n).collect();
        let std_error = (self.paths > 1).then(|| {
            self.sum_sq
                .iter()
                .zip(&density)
                .map(|(q, m)| ((q.to_f64() - n * m * m).max(0.0) / (n * (n - 1.0))).sqrt())
                .collect()
        });
        Ok(Spectrum::from_parts(
            &self.welch,
            density,
            std_error,
            self.welch.segments_in(self.outputs) as u64,
            self.paths,
        ))
    }
}

impl Reduction for WelchPsd {
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        check::index("spectrum observable", self.observable, observables)?;
        check::same_len("spectrum outputs", self.outputs, outputs)
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        let x: Vec<f64> = path.series(self.observable).collect();
        if x.len() != self.outputs {
            return;
        }
        let mut g = vec![0.0; self.welch.bins()];
        self.welch.average_into(&x, &mut g);
        for ((s, q), v) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(&g) {
            s.add(*v);
            q.add(v * v);
        }
        self.paths += 1;
    }
    fn merge(&mut self, other: &Self) -> Result<()> {
        if (self.observable, self.outputs) != (other.observable, other.outputs)
            || self.welch != other.welch
        {
            return Err(Error::Merge(MergeError::ShardMismatch { what: "spectrum" }));
        }
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            a.merge(b);
        }
        for (a, b) in self.sum_sq.iter_mut().zip(&other.sum_sq) {
            a.merge(b);
        }
        self.paths += other.paths;
        Ok(())
    }
}
