//! Chapter 4's Eq. 4.60 protocol shared by the `chapter4` and `calibrate` examples: the
//! thesis's output grid with its training window [0.25, 0.3] s and test window
//! [0.35, 0.4] s, and the thesis's split of the mesh period; the procedures are
//! `geardyn::studies::{CorrectionProtocol, ResponseMoments, fit_correction}`.

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::Sra1;
use geardyn::mesh::MeshStiffness;
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    Correction, CorrectionFit, EtaOptions, Gaussian, GaussianForm, GaussianSolution,
};
use geardyn::studies::{ResponseMoments, Windows};
use geardyn::system::{FrictionCoefficients, GeneralPair, Linearise, State};

use super::{Error, Series, Style};

/// The thesis's Eq. 4.60 errors of its corrected method (%): μ1, μ2, σ1, σ2.
pub const THESIS_EQ_4_60: [f64; 4] = [9.2, 2.25, 7.19, 5.28];
/// Output spacing on [0.25, 0.4] s (s).
pub const SPACING: f64 = 1.0e-4;
/// `T_m` of Eq. 4.58 (s).
pub const T_M: f64 = 0.0015;

/// The output grid: every [`SPACING`] on [0.25, 0.4] s, then `extra` times (after 0.4 s);
/// training window [0.25, 0.3] s, test window [0.35, 0.4] s.
pub fn windows(extra: &[f64]) -> Result<Windows, Error> {
    let mut grid: Vec<f64> = (0..=1500).map(|i| 0.25 + i as f64 * SPACING).collect();
    grid.extend_from_slice(extra);
    Ok(Windows::new(grid, (0.25, 0.3), (0.35, 0.4))?)
}

/// The `η` options of the thesis's fit: the mesh period and split of [`eta_period`],
/// origin at the start of the training window.
pub fn eta_options(period: (f64, f64)) -> Result<EtaOptions, Error> {
    Ok(EtaOptions::new(period.0, period.1, 0.25)?)
}

/// `[μ1, μ2, σ1, σ2]` of an ensemble at the indices `idx`.
pub fn mc_moments(s: &EnsembleStats, idx: &[usize]) -> [Vec<f64>; 4] {
    ResponseMoments::of_ensemble(s, idx).into_columns()
}

/// Eq. 4.60 of each of the four moments against the reference (%).
pub fn eq460(m: &[Vec<f64>; 4], reference: &[Vec<f64>; 4]) -> Result<[f64; 4], Error> {
    let series = |c: &[Vec<f64>; 4]| ResponseMoments {
        t: Vec::new(),
        mean_x: c[0].clone(),
        mean_v: c[1].clone(),
        std_x: c[2].clone(),
        std_v: c[3].clone(),
    };
    Ok(series(m).eq460(&series(reference))?)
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
) -> Result<CorrectionFit, Error> {
    Ok(geardyn::studies::fit_correction(
        w,
        base,
        training,
        &eta_options(period)?,
        means,
    )?)
}

/// `[μ1, μ2, σ1, σ2]` of the corrected solution at the indices `idx`.
pub fn corrected_moments(c: &Correction, base: &GaussianSolution, idx: &[usize]) -> [Vec<f64>; 4] {
    ResponseMoments::of_corrected(c, base, idx).into_columns()
}

/// The length unit for a displacement axis whose largest value is `max_m` (m) and its
/// density: the first of m, mm, µm, nm in which the axis reads at least 0.1, so that the
/// axis (below 100 in that unit for the chapter's ranges) and the density in its inverse
/// (a few tenths to a few tens) keep the same prefix. `(factor from m, unit)`.
pub fn length_unit(max_m: f64) -> (f64, &'static str) {
    [(1.0, "m"), (1e3, "mm"), (1e6, "µm"), (1e9, "nm")]
        .into_iter()
        .find(|(f, _)| max_m * f >= 0.1)
        .unwrap_or((1e9, "nm"))
}

/// The thesis's Eq. 4.60 average error `e` (%) drawn about the window mean `level` of the
/// Monte Carlo curve over the times `t`: two dashed horizontals at `level (1 ± e/100)`, one
/// legend entry `label`.
pub fn band(label: &str, t: &[f64], level: f64, e: f64, colour: usize) -> Vec<Series> {
    let ends = match (t.first(), t.last()) {
        (Some(&a), Some(&b)) => [a, b],
        _ => return Vec::new(),
    };
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(j, s)| {
            let y = level * (1.0 + s * e / 100.0);
            let l = if j == 0 { label } else { "" };
            Series::line(l, &ends, &[y, y], colour).styled(Style::Dashed)
        })
        .collect()
}
