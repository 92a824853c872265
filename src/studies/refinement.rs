//! Step refinement of a Monte Carlo reference: the same ensemble (paths, seed) at several
//! SRA1 steps, each summarised by the window averages of the moments, so that a reader
//! sees whether the reference has converged in the step (Section 4.4's `2 dt, dt, dt/2`
//! check).

use crate::ensemble::{Ensemble, EnsembleConfig};
use crate::error::{check, Result};
use crate::integrate::sde::Sra1;
use crate::system::{State, StochasticSystem};
use std::time::Instant;

/// The window averages of one refinement level, for the two state coordinates `(x, ẋ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepLevel {
    /// The SRA1 step (s).
    pub dt: f64,
    /// Wall clock of the run (s).
    pub seconds: f64,
    /// The window average of the means.
    pub mean: [f64; 2],
    /// The window average of the means' standard errors.
    pub mean_se: [f64; 2],
    /// The window average of the standard deviations.
    pub std: [f64; 2],
}

/// Run `paths` paths of `seed` from rest on `window` (output times) at each step of
/// `steps`, and average the moments over the window.
///
/// # Errors
///
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
/// [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) for a bad window,
/// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for a bad step; as
/// [`Ensemble::run`].
pub fn step_refinement<S>(
    sys: &S,
    window: &[f64],
    paths: u64,
    seed: u64,
    steps: &[f64],
) -> Result<Vec<StepLevel>>
where
    S: StochasticSystem<2, 1> + Sync,
{
    check::times("window", window)?;
    for &h in steps {
        check::positive("dt", h)?;
    }
    let n = window.len() as f64;
    steps
        .iter()
        .map(|&h| {
            let t = Instant::now();
            let r = Ensemble::new(
                sys,
                Sra1,
                EnsembleConfig::new(paths, 0.0, window, h)?.seed(seed),
            )
            .initial_state(State::<2>::zeros())
            .run()?;
            let s = r.stats();
            let avg = |f: &dyn Fn(usize) -> f64| (0..window.len()).map(f).sum::<f64>() / n;
            let per = |k: usize| {
                (
                    avg(&|i| s.moments(k, i).mean()),
                    avg(&|i| s.moments(k, i).standard_error()),
                    avg(&|i| s.moments(k, i).std()),
                )
            };
            let (a, b) = (per(0), per(1));
            Ok(StepLevel {
                dt: h,
                seconds: t.elapsed().as_secs_f64(),
                mean: [a.0, b.0],
                mean_se: [a.1, b.1],
                std: [a.2, b.2],
            })
        })
        .collect()
}
