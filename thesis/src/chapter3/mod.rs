//! Chapter 3's protocols, shared by the `chapter3` and `calibrate` examples: the times,
//! step and sensitivity levels of Table 3.4 and Fig. 3.5 with the values they print, and
//! the standard deviation of δ (and δ̇) at one time over an ensemble, with its
//! fourth-moment error. The readings of the stochastic driving speed are [`readings`].

use geardyn::ensemble::{Ensemble, EnsembleConfig, NonFinitePolicy};
use geardyn::integrate::sde::Sra1;
use geardyn::system::{State, StochasticSystem};

use crate::Error;

pub mod readings;

/// The time of Table 3.4 and Figs. 3.5–3.6 (s): the thesis's PDF time.
pub const T_PDF: f64 = 0.2;
/// The SRA1 step of every Chapter 3 ensemble (s).
pub const DT: f64 = 1.0e-5;
/// Table 3.4's sensitivity levels η1 (columns) and η2 (rows), fractions.
pub const ETAS: [f64; 3] = [0.005, 0.0065, 0.008];
/// Table 3.4 as printed (m), rows η2, columns η1.
pub const TABLE_3_4: [[&str; 3]; 3] = [
    ["1.0655e-5", "2.0038e-5", "3.7009e-5"],
    ["1.0715e-5", "2.1316e-5", "4.3268e-5"],
    ["1.1444e-5", "2.4168e-5", "4.5109e-5"],
];
/// The λ1 of Fig. 3.5 and the standard deviations its text prints (labelled δ̇, of the
/// size of a δ in metres).
pub const LAMBDAS: [f64; 5] = [0.5, 0.75, 1.0, 1.25, 1.5];
/// The standard deviations Fig. 3.5's text prints at [`LAMBDAS`] (m).
pub const FIG_3_5: [&str; 5] = [
    "1.4458e-5",
    "1.5137e-5",
    "1.2578e-5",
    "1.6283e-5",
    "1.5987e-5",
];

/// One observable at one time: mean, standard deviation and the standard deviation's
/// delta-method error.
#[derive(Debug, Clone, Copy)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Delta-method standard error of the standard deviation.
    pub std_se: f64,
}

/// [`Spread`] of each observable of `system` at `t`, over `paths` paths from `x0` (seed
/// `seed`, SRA1 `DT`), with the number of finite paths (the fourth-moment error of the
/// standard deviation, `Moments::std_standard_error`).
pub fn moments_at<S, const N: usize, const M: usize>(
    system: &S,
    x0: State<N>,
    t: f64,
    paths: u64,
    seed: u64,
) -> Result<(usize, Vec<Spread>), Error>
where
    S: StochasticSystem<N, M> + Sync,
{
    let config = EnsembleConfig::new(paths, 0.0, &[0.5 * t, t], DT)?
        .seed(seed)
        .batch_size(64.min((paths as usize).div_ceil(2)))?
        .non_finite(NonFinitePolicy::Exclude);
    let result = Ensemble::new(system, Sra1, config)
        .initial_state(x0)
        .run()?;
    let stats = result.stats();
    let n = usize::try_from(stats.paths())?;
    Ok((
        n,
        (0..S::OBSERVABLES.len())
            .map(|k| {
                let m = stats.moments(k, 1);
                Spread {
                    mean: m.mean(),
                    std: m.std(),
                    std_se: m.std_standard_error(),
                }
            })
            .collect(),
    ))
}
