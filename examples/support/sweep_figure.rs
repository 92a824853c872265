//! The frequency-response figure of a speed sweep (`studies::SpeedSweep`): DTE RMS against
//! speed, the deterministic up and down sweeps, the stochastic mean ± standard deviation
//! over the paths and the Gaussian estimate, in decibels re 1 µm (`20 log10(RMS / 1 µm)`:
//! the responses span three decades near a resonance).

use std::path::Path;

use geardyn::studies::FrequencyResponse;

use super::plot::{line_figure, Series, Style};
use super::{Error, Output};

/// Draw `result` to the SVG `path` (`speed_label` names the speed axis with its unit, e.g.
/// `mesh frequency (Hz)`). Lines that `result` does not hold (no ensemble, no Gaussian
/// estimate) are left out.
pub fn frequency_response_figure<const N: usize>(
    result: &FrequencyResponse<N>,
    speed_label: &str,
    path: &Path,
) -> Result<(), Error> {
    let db = |v: f64| 20.0 * (v / 1e-6).log10();
    // the points where the value has a decibel level (a lower band edge ≤ 0 has none)
    let level = |x: &[f64], y: &[f64]| -> (Vec<f64>, Vec<f64>) {
        x.iter()
            .zip(y)
            .filter(|(_, v)| **v > 0.0 && v.is_finite())
            .map(|(s, v)| (*s, db(*v)))
            .unzip()
    };
    let det = |points: Vec<&geardyn::studies::ResponsePoint<N>>| -> (Vec<f64>, Vec<f64>) {
        points.iter().map(|p| (p.speed, p.stats.dte_rms)).unzip()
    };
    let (su, ru) = det(result.up.by_speed());
    let (su, ru) = level(&su, &ru);
    let (sd, rd) = det(result.down.by_speed());
    let (sd, rd) = level(&sd, &rd);
    let mut series = vec![
        Series::line("deterministic, sweep up", &su, &ru, 0),
        Series::line("deterministic, sweep down", &sd, &rd, 1).styled(Style::Dashed),
    ];
    if !result.noisy.is_empty() {
        let s: Vec<f64> = result.noisy.iter().map(|p| p.speed).collect();
        let m: Vec<f64> = result.noisy.iter().map(|p| p.dte_rms.mean).collect();
        let hi: Vec<f64> = result
            .noisy
            .iter()
            .map(|p| p.dte_rms.mean + p.dte_rms.std)
            .collect();
        let lo: Vec<f64> = result
            .noisy
            .iter()
            .map(|p| p.dte_rms.mean - p.dte_rms.std)
            .collect();
        let (sm, m) = level(&s, &m);
        let (sh, hi) = level(&s, &hi);
        let (sl, lo) = level(&s, &lo);
        series.push(Series::points("with noise: mean over paths", &sm, &m, 2));
        series.push(Series::line("with noise: mean ± std", &sh, &hi, 2).styled(Style::Thin));
        series.push(Series::line("", &sl, &lo, 2).styled(Style::Thin));
        if result.gaussian.len() == s.len() {
            let g: Vec<f64> = result.gaussian.iter().map(|g| g.rms).collect();
            let (sg, g) = level(&s, &g);
            series.push(Series::points("Gaussian estimate", &sg, &g, 3).styled(Style::Marks));
        }
    }
    line_figure(
        path,
        "Frequency response: RMS dynamic transmission error",
        speed_label,
        "DTE RMS about the mean (dB re 1 µm)",
        &series,
        false,
    )
}

/// Write `result` as the CSV `name` in `out`, one row per speed: the deterministic up and
/// down sweeps (DTE RMS, peak-to-peak, dynamic factor), the ensemble's DTE RMS (mean, std,
/// standard error), dynamic factor and fraction of paths that lose contact, and the
/// Gaussian estimate (NaN where `result` holds none).
pub fn frequency_response_csv<const N: usize>(
    out: &mut Output,
    result: &FrequencyResponse<N>,
    name: &str,
) -> Result<(), Error> {
    let up = result.up.by_speed();
    let down = result.down.by_speed();
    let n = up.len().min(down.len());
    let nan = f64::NAN;
    let noisy = |i: usize, f: &dyn Fn(&geardyn::studies::NoisyPoint) -> f64| {
        result.noisy.get(i).map_or(nan, f)
    };
    let col = |f: &dyn Fn(usize) -> f64| (0..n).map(f).collect::<Vec<f64>>();
    let columns = [
        col(&|i| up[i].speed),
        col(&|i| up[i].stats.dte_rms),
        col(&|i| up[i].stats.dte_peak_to_peak),
        col(&|i| up[i].stats.dynamic_factor),
        col(&|i| down[i].stats.dte_rms),
        col(&|i| down[i].stats.dte_peak_to_peak),
        col(&|i| down[i].stats.dynamic_factor),
        col(&|i| noisy(i, &|z| z.dte_rms.mean)),
        col(&|i| noisy(i, &|z| z.dte_rms.std)),
        col(&|i| noisy(i, &|z| z.dte_rms.se)),
        col(&|i| noisy(i, &|z| z.dynamic_factor.mean)),
        col(&|i| noisy(i, &|z| z.contact_lost)),
        col(&|i| result.gaussian.get(i).map_or(nan, |g| g.rms)),
    ];
    let refs: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
    out.csv(
        name,
        &[
            "f_mesh_hz",
            "up_rms_m",
            "up_pp_m",
            "up_dynamic_factor",
            "down_rms_m",
            "down_pp_m",
            "down_dynamic_factor",
            "noisy_rms_mean_m",
            "noisy_rms_std_m",
            "noisy_rms_se_m",
            "noisy_dynamic_factor_mean",
            "noisy_contact_lost_fraction",
            "gaussian_rms_m",
        ],
        &refs,
    )?;
    Ok(())
}
