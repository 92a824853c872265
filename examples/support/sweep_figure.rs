//! The frequency-response figure of a speed sweep (`studies::SpeedSweep`): DTE RMS against
//! speed, the deterministic up and down sweeps, the stochastic mean ± standard deviation
//! over the paths and the Gaussian estimate, in decibels re 1 µm (`20 log10(RMS / 1 µm)`:
//! the responses span three decades near a resonance).

use std::path::Path;

use geardyn::studies::FrequencyResponse;

use super::plot::{line_figure, Series, Style};
use super::Error;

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
