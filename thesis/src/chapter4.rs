//! Chapter 4's Eq. 4.60 protocol, shared by the `chapter4` and `calibrate` examples: the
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

use crate::Error;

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
    Ok(series(m).relative_errors(&series(reference))?)
}

/// The mesh period and the split `T_m` of Eq. 4.58 for a pair (`T_m` = 0.0015 s when it
/// fits in the period, else 0.6 of the period).
pub fn eta_period<K: MeshStiffness>(
    sys: &GeneralPair<FrictionCoefficients<K>, geardyn::excitation::FourierSeries>,
) -> (f64, f64) {
    let c = sys.coefficients();
    let period = c.mesh().stiffness().period() / c.pinion().speed();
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

/// The Eq. 4.60 readings of [`eq460_readings`], in order.
pub const READINGS: [&str; 5] = [
    "mu1 / abs(mu1_MC)",
    "mu2 / sigma2_MC",
    "mu2 / abs(mu2_MC)",
    "sigma1 / sigma1_MC",
    "sigma2 / sigma2_MC",
];

/// The thesis's value of each of [`READINGS`] (its one μ2 error under both readings).
pub const THESIS_READINGS: [f64; 5] = [
    THESIS_EQ_4_60[0],
    THESIS_EQ_4_60[1],
    THESIS_EQ_4_60[1],
    THESIS_EQ_4_60[2],
    THESIS_EQ_4_60[3],
];

/// Eq. 4.60 of a method's moments `m` against a reference `r` (%), each moment over its
/// denominator ([`READINGS`]): μ1 over `|μ1_MC|`; μ2 over `σ2_MC`, the denominator Eq. 4.60
/// prints (`|σ̃2 − σ2^MC| / σ2^MC`, "also used" for μ2), and over `|μ2_MC|`, the other
/// reading (μ2 oscillates about zero, so this one is set by its zero crossings); σ1, σ2 over
/// `σ1_MC`, `σ2_MC`.
pub fn eq460_readings(m: &ResponseMoments, r: &ResponseMoments) -> Result<[f64; 5], Error> {
    let e = m.relative_errors(r)?;
    if r.std_v.len() != m.mean_v.len() || r.std_v.iter().any(|s| s.is_nan() || *s <= 0.0) {
        return Err("a reference sigma2 that is not positive, or series of other lengths".into());
    }
    let over_sigma = m
        .mean_v
        .iter()
        .zip(&r.mean_v)
        .zip(&r.std_v)
        .map(|((a, b), s)| (a - b).abs() / s)
        .sum::<f64>()
        * 100.0
        / r.std_v.len().max(1) as f64;
    Ok([e[0], over_sigma, e[1], e[2], e[3]])
}

/// The mean over replicates and its standard error (their spread over `√K`; 0 for one).
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n.max(1.0);
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// [`mean_se`] of each reading over the replicates.
pub fn summary(replicates: &[[f64; 5]]) -> [(f64, f64); 5] {
    core::array::from_fn(|k| mean_se(&replicates.iter().map(|r| r[k]).collect::<Vec<_>>()))
}

/// One series of a [`ResponseMoments`].
type Column<'a> = &'a dyn Fn(&ResponseMoments) -> &Vec<f64>;

/// The moments of the union of equal shards of `n` paths each, from their own moments:
/// the mean of the means, and the pooled variance `Σ((n − 1) s² + n (m − m̄)²) / (K n − 1)`.
pub fn pooled(shards: &[ResponseMoments], n: u64) -> ResponseMoments {
    let (k, n) = (shards.len() as f64, n as f64);
    let len = shards.first().map_or(0, |s| s.t.len());
    let mean = |col: Column, i: usize| shards.iter().map(|s| col(s)[i]).sum::<f64>() / k;
    let std = |m: Column, s: Column, i: usize| {
        let mbar = mean(m, i);
        let ss: f64 = shards
            .iter()
            .map(|r| (n - 1.0) * s(r)[i].powi(2) + n * (m(r)[i] - mbar).powi(2))
            .sum();
        (ss / (k * n - 1.0)).sqrt()
    };
    let (mx, mv, sx, sv): (Column, Column, Column, Column) =
        (&|r| &r.mean_x, &|r| &r.mean_v, &|r| &r.std_x, &|r| &r.std_v);
    ResponseMoments {
        t: shards.first().map_or(Vec::new(), |s| s.t.clone()),
        mean_x: (0..len).map(|i| mean(mx, i)).collect(),
        mean_v: (0..len).map(|i| mean(mv, i)).collect(),
        std_x: (0..len).map(|i| std(mx, sx, i)).collect(),
        std_v: (0..len).map(|i| std(mv, sv, i)).collect(),
    }
}

/// The thesis's protocol replicated (§4.4, Table 4.2: `N_m` training and `N_m` reference
/// samples): replicate `k` compares `corrected[k % corrected.len()]` (a method's moments on
/// the test window) with `references[k]` (one `N_m`-path reference on the same times), in
/// every reading of [`eq460_readings`]. One training and several references (the
/// `calibrate` example's Chapter 4 stage) or a training per reference (the `chapter4`
/// example) alike.
pub fn replicate_errors(
    corrected: &[ResponseMoments],
    references: &[ResponseMoments],
) -> Result<Vec<[f64; 5]>, Error> {
    if corrected.is_empty() {
        return Err("no corrected solution".into());
    }
    references
        .iter()
        .enumerate()
        .map(|(k, r)| eq460_readings(&corrected[k % corrected.len()], r))
        .collect()
}
