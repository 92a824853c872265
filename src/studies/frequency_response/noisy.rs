//! The noisy sweep: the per-path windows reduced over an ensemble, and its options.

use crate::check;
use crate::ensemble::{path_rng, Moments, PathOutputs, Reduction};
use crate::error::{ConfigError, Error, MergeError, Result};

/// The largest number of speeds of one sweep.
use super::*;

/// The stochastic sweep's streaming reduction: each path's [`WindowStats`] into exact
/// [`Moments`] and integer counts (bit-identical for any threads and batch size).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PathWindows {
    dte: usize,
    force: usize,
    backlash: f64,
    pub(super) rms: Moments,
    pub(super) pp: Moments,
    pub(super) mean: Moments,
    pub(super) force_rms: Moments,
    pub(super) force_max: Moments,
    pub(super) factor: Moments,
    pub(super) lost: u64,
    pub(super) far: u64,
}

impl PathWindows {
    pub(super) fn new(dte: usize, force: usize, backlash: f64) -> Self {
        Self {
            dte,
            force,
            backlash,
            rms: Moments::default(),
            pp: Moments::default(),
            mean: Moments::default(),
            force_rms: Moments::default(),
            force_max: Moments::default(),
            factor: Moments::default(),
            lost: 0,
            far: 0,
        }
    }
}

impl Reduction for PathWindows {
    fn check(&self, _outputs: usize, observables: usize) -> Result<()> {
        for index in [self.dte, self.force] {
            if index >= observables {
                return Err(Error::Config(ConfigError::IndexOutOfRange {
                    name: "observable",
                    index,
                    len: observables,
                }));
            }
        }
        Ok(())
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        let w = WindowStats::of(
            || path.series(self.dte),
            || path.series(self.force),
            self.backlash,
        );
        self.rms.push(w.dte_rms);
        self.pp.push(w.dte_peak_to_peak);
        self.mean.push(w.dte_mean);
        self.force_rms.push(w.force_rms);
        self.force_max.push(w.force_max);
        self.factor.push(w.dynamic_factor);
        self.lost += u64::from(w.contact.lost());
        self.far += u64::from(w.contact == Contact::FarFlank);
    }
    fn merge(&mut self, other: &Self) -> Result<()> {
        if (self.dte, self.force) != (other.dte, other.force)
            || self.backlash.to_bits() != other.backlash.to_bits()
        {
            return Err(Error::Merge(MergeError::ShardMismatch {
                what: "speed sweep reduction",
            }));
        }
        self.rms.merge(&other.rms)?;
        self.pp.merge(&other.pp)?;
        self.mean.merge(&other.mean)?;
        self.force_rms.merge(&other.force_rms)?;
        self.force_max.merge(&other.force_max)?;
        self.factor.merge(&other.factor)?;
        self.lost += other.lost;
        self.far += other.far;
        Ok(())
    }
}

/// The ensemble of each speed of [`SpeedSweep::ensemble`]: paths, the largest SDE step, the
/// horizon and where the window starts, the seed and the threads.
///
/// Each speed runs `paths` paths from `t = 0` to `horizon`; the window is the whole forcing
/// periods from `⌈settle / T⌉ T` to the horizon, sampled `samples_per_period` times per
/// period (the sweep's) at the midpoints of the sample intervals, as
/// [`SpeedSweep::run`] samples. The step at a speed is the largest `h ≤ max_step` that
/// divides half the sample spacing `T / samples_per_period`, so that steps land on the
/// samples.
/// Speed `k` runs with the seed `path_rng(seed, k).next_u64()` (its own stream,
/// [`crate::ensemble::path_rng`]): the same seed gives the same bits for any thread count
/// and batch size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoisyOptions {
    pub(super) paths: u64,
    pub(super) max_step: f64,
    pub(super) horizon: f64,
    pub(super) settle: f64,
    seed: u64,
    pub(super) threads: Option<usize>,
    pub(super) samples: Option<usize>,
}

impl NoisyOptions {
    /// `paths ≥ 1` paths per speed over `[0, horizon]`, the window after `settle`
    /// (`0 ≤ settle < horizon`), steps at most `max_step > 0`; seed 0, all cores.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`paths`), [`ConfigError::NotFinite`] /
    /// [`ConfigError::NotPositive`] (`max_step`, `horizon`), [`ConfigError::Negative`]
    /// (`settle`), [`ConfigError::EmptyInterval`] for `settle ≥ horizon`.
    pub fn new(paths: u64, max_step: f64, horizon: f64, settle: f64) -> Result<Self> {
        if paths == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "paths",
                value: 0,
                min: 1,
            }));
        }
        check::positive("max_step", max_step)?;
        check::positive("horizon", horizon)?;
        check::non_negative("settle", settle)?;
        check::interval(settle, horizon)?;
        Ok(Self {
            paths,
            max_step,
            horizon,
            settle,
            seed: 0,
            threads: None,
            samples: None,
        })
    }
    /// Samples per forcing period of the noisy window (`≥ 2`; default: the sweep's
    /// [`SpeedSweep::samples_per_period`]). Each sample is an output time of the
    /// ensemble, kept in its statistics, so fewer samples cost less.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`samples_per_period`) below 2.
    pub fn samples_per_period(self, samples: usize) -> Result<Self> {
        check::at_least("samples_per_period", samples, 2)?;
        Ok(Self {
            samples: Some(samples),
            ..self
        })
    }
    /// The sweep's seed.
    pub fn seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }
    /// Worker threads (`≥ 1`; the numbers do not depend on it).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`threads`) for 0.
    pub fn threads(self, threads: usize) -> Result<Self> {
        check::budget("threads", threads)?;
        Ok(Self {
            threads: Some(threads),
            ..self
        })
    }
    /// The seed of speed `index`: `path_rng(seed, index).next_u64()`.
    pub(super) fn point_seed(&self, index: usize) -> u64 {
        use rand::Rng;
        path_rng(self.seed, index as u64).next_u64()
    }
}
