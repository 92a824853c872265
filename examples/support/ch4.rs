//! Chapter 4's Eq. 4.60 protocol shared by the `chapter4` and `calibrate` examples: the
//! output grid with its training window [0.25, 0.3] s and test window [0.35, 0.4] s, the
//! Monte Carlo moments, the Gaussian solutions, the fitted correction η and the average
//! errors of Eq. 4.60 (`geardyn::analysis::relative_average_error`).

use geardyn::analysis::relative_average_error;
use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::Sra1;
use geardyn::mesh::MeshStiffness;
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    Correction, EtaOptions, Gaussian, GaussianForm, GaussianPoint, GaussianSolution, Training,
};
use geardyn::system::{FrictionCoefficients, GeneralPair, Linearise, State};

use super::Error;

/// The thesis's Eq. 4.60 errors of its corrected method (%): μ1, μ2, σ1, σ2.
pub const THESIS_EQ_4_60: [f64; 4] = [9.2, 2.25, 7.19, 5.28];
/// Output spacing on [0.25, 0.4] s (s).
pub const SPACING: f64 = 1.0e-4;
/// `T_m` of Eq. 4.58 (s).
pub const T_M: f64 = 0.0015;

/// The output grid: every [`SPACING`] on [0.25, 0.4] s, then `extra` times (after 0.4 s);
/// the indices of the training and the test window.
pub struct Windows {
    /// Output times (s).
    pub grid: Vec<f64>,
    /// Indices of [0.25, 0.3] s.
    pub train: Vec<usize>,
    /// Indices of [0.35, 0.4] s.
    pub test: Vec<usize>,
}

/// [`Windows`] with `extra` output times appended.
pub fn windows(extra: &[f64]) -> Windows {
    let mut grid: Vec<f64> = (0..=1500).map(|i| 0.25 + i as f64 * SPACING).collect();
    grid.extend_from_slice(extra);
    let train = (0..grid.len()).filter(|&i| grid[i] <= 0.3 + 1e-9).collect();
    let test = (0..grid.len())
        .filter(|&i| grid[i] >= 0.35 - 1e-9 && grid[i] <= 0.4 + 1e-9)
        .collect();
    Windows { grid, train, test }
}

/// `[μ1, μ2, σ1, σ2]` of an ensemble at the indices `idx`.
pub fn mc_moments(s: &EnsembleStats, idx: &[usize]) -> [Vec<f64>; 4] {
    let col = |k: usize, std: bool| -> Vec<f64> {
        idx.iter()
            .map(|&i| {
                let m = s.moments(k, i);
                if std {
                    m.std()
                } else {
                    m.mean()
                }
            })
            .collect()
    };
    [col(0, false), col(1, false), col(0, true), col(1, true)]
}

/// `[μ1, μ2, σ1, σ2]` of a Gaussian solution at the indices `idx`.
pub fn gaussian_moments(sol: &GaussianSolution, idx: &[usize]) -> [Vec<f64>; 4] {
    let p = |f: &dyn Fn(&GaussianPoint) -> f64| -> Vec<f64> {
        idx.iter().map(|&i| f(&sol.points()[i])).collect()
    };
    [
        p(&|q| q.mean()[0]),
        p(&|q| q.mean()[1]),
        p(&|q| q.std_x()),
        p(&|q| q.std_v()),
    ]
}

/// Eq. 4.60 of each of the four moments against the reference (%, as
/// `relative_average_error` returns it).
pub fn eq460(m: &[Vec<f64>; 4], reference: &[Vec<f64>; 4]) -> Result<[f64; 4], Error> {
    let mut e = [0.0; 4];
    for k in 0..4 {
        e[k] = relative_average_error(&m[k], &reference[k])?;
    }
    Ok(e)
}

/// The mesh period and the split `T_m` of Eq. 4.58 for a pair (`T_m` = 0.0015 s when it
/// fits in the period, else 0.6 of the period).
pub fn eta_period<K: MeshStiffness>(
    sys: &GeneralPair<FrictionCoefficients<K>, geardyn::excitation::FourierSeries>,
) -> (f64, f64) {
    let c = sys.coefficients();
    let period = c.stiffness().period() / c.pinion().speed();
    (period, if T_M < period { T_M } else { 0.6 * period })
}

/// A Monte Carlo run of `paths` paths from rest on `grid` (seed, SRA1 `dt`).
pub fn monte_carlo<S>(
    sys: &S,
    paths: u64,
    grid: &[f64],
    dt: f64,
    seed: u64,
) -> Result<EnsembleStats, Error>
where
    S: geardyn::system::StochasticSystem<2, 1> + Sync,
{
    Ok(Ensemble::new(
        sys,
        Sra1,
        EnsembleConfig::new(paths, 0.0, grid, dt)?.seed(seed),
    )
    .initial_state(State::<2>::zeros())
    .run()?
    .into_stats())
}

/// The Gaussian solution of `form` from rest at the grid times.
pub fn gaussian<S: Linearise>(
    sys: &S,
    form: GaussianForm,
    step: f64,
    grid: &[f64],
) -> Result<GaussianSolution, Error> {
    Ok(Gaussian::new(step)?.with_form(form).solve(
        sys,
        0.0,
        State::<2>::zeros(),
        Matrix2::zeros(),
        grid,
    )?)
}

/// η fitted to the standard deviations of a training ensemble (its grid = the training
/// window) on top of `base` (Eqs. 4.57–4.59); the means too when `means`.
pub fn fit_correction(
    base: &GaussianSolution,
    w: &Windows,
    training: &EnsembleStats,
    period: (f64, f64),
    means: bool,
) -> Result<geardyn::pi::CorrectionFit, Error> {
    let all: Vec<usize> = (0..training.grid().len()).collect();
    let [mx, mv, sx, sv] = mc_moments(training, &all);
    let pts: Vec<GaussianPoint> = w.train.iter().map(|&i| base.points()[i]).collect();
    Ok(Correction::fit(
        &pts,
        &Training {
            mean_x: means.then_some(&mx[..]),
            mean_v: means.then_some(&mv[..]),
            std_x: Some(&sx),
            std_v: Some(&sv),
            cov_xv: None,
        },
        &EtaOptions::new(period.0, period.1, 0.25)?,
    )?)
}

/// `[μ1, μ2, σ1, σ2]` of the corrected solution at the indices `idx`.
pub fn corrected_moments(c: &Correction, base: &GaussianSolution, idx: &[usize]) -> [Vec<f64>; 4] {
    core::array::from_fn(|k| {
        idx.iter()
            .map(|&i| c.moments(&base.points()[i])[k])
            .collect()
    })
}
