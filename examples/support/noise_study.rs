//! The Section 2.4 white-noise study of the `quickstart` and `chapter2` examples
//! ([`white_noise_study`]: μ = 0 and 0.04, Monte Carlo ensembles of the Table 2.1 pair
//! under Eq. 2.19's load), as the examples run and report it: progress bars, the table of
//! the mean and standard deviation of δ and δ̇ at 0.1 s and 0.7 s beside the thesis's,
//! their PDFs (Figs. 2.9–2.12) and the mean ± std of δ over time, written to the output
//! folder. The study's settings and the thesis's numbers are
//! `geardyn_thesis::chapter2::{self, rows}`.
//!
//! See `examples/quickstart.rs` for the numerical choices (scheme, step, pilot ranges).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use geardyn::ensemble::{EnsembleConfig, EnsembleStats, NonFinitePolicy};
use geardyn::integrate::sde::Sra1;
use geardyn::studies::{enough_paths, pilot_ranges, EnsembleSweep, Start};
use geardyn::system::{LoadInput, State};
use geardyn_thesis::chapter2::rows::{DELTA, SECTION_2_4 as THESIS};
use geardyn_thesis::chapter2::{
    stiffest_mode_of, BATCH, BINS, GRID_SPACING, MUS, PILOT_PATHS, RANGE_SIGMAS, TIMES, T_END,
};
use geardyn_thesis::values::{self, Chapter2Values};

use super::{Error, Progress, Series, Style, MM};

/// One progress bar per parameter value of a sweep, each started by the sweep's first
/// report for its value (as its ensemble starts).
pub struct Bars {
    label: String,
    params: Vec<f64>,
    bars: Vec<OnceLock<Progress>>,
}

impl Bars {
    /// Bars labelled `label` and the value.
    pub fn new(label: &str, params: &[f64]) -> Self {
        Self {
            label: label.to_string(),
            params: params.to_vec(),
            bars: params.iter().map(|_| OnceLock::new()).collect(),
        }
    }
    /// The sweep's progress callback.
    pub fn update(&self, i: usize, done: u64, total: u64) {
        if let (Some(bar), Some(p)) = (self.bars.get(i), self.params.get(i)) {
            bar.get_or_init(|| Progress::new(&format!("{}{p}", self.label), total))
                .update(done, total);
        }
    }
    /// Clear the bar of the value `p`.
    pub fn finish(&self, p: f64) {
        if let Some(bar) = self
            .params
            .iter()
            .position(|&q| q == p)
            .and_then(|i| self.bars[i].get())
        {
            bar.finish();
        }
    }
}

/// An error of a Chapter 2 ensemble, with the advice to take a smaller step when too few
/// paths stayed finite.
pub fn hint_dt(e: geardyn::Error, dt: f64) -> Error {
    match e {
        geardyn::Error::Config(geardyn::ConfigError::TooFew {
            name: "finite paths",
            value,
            ..
        }) => format!(
            "only {value} paths stayed finite: dt = {dt:.2e} s is too large, use a smaller --dt"
        )
        .into(),
        e => e.into(),
    }
}

/// One μ's main run.
pub struct Run {
    /// Friction coefficient.
    pub mu: f64,
    /// Streaming statistics on the output grid (every [`GRID_SPACING`] to [`T_END`]).
    pub stats: EnsembleStats,
    /// Wall-clock seconds of the run.
    pub wall: f64,
}

/// The settings of [`white_noise_study`].
pub struct NoiseArgs {
    /// The example's name, for the heading it prints.
    pub program: &'static str,
    /// Paths per μ (at least 2).
    pub paths: u64,
    /// Master seed.
    pub seed: u64,
    /// SRA1 step (s).
    pub dt: f64,
    /// Output folder.
    pub out: PathBuf,
    /// The omitted values of the model.
    pub values: Chapter2Values,
}

/// What [`white_noise_study`] computed and wrote.
pub struct NoiseStudy {
    /// Every §2.4 number beside the thesis's (`comparison.csv`).
    pub comparison: geardyn::studies::Comparison,
    /// The output grid (s).
    pub grid: Vec<f64>,
    /// One run per μ of [`MUS`].
    pub runs: Vec<Run>,
    /// The Markdown table of moments beside the thesis's.
    pub table: String,
    /// The files written, in order.
    pub written: Vec<PathBuf>,
}

/// The Section 2.4 study: prints its settings, runs the pilot and the two main ensembles
/// (`geardyn::studies::EnsembleSweep`, histogram ranges by `studies::pilot_ranges`),
/// prints the table of moments beside the thesis's and writes the PDFs (Figs. 2.9–2.12),
/// the mean ± std of δ and `table.md` to `args.out`.
pub fn white_noise_study(args: &NoiseArgs) -> Result<NoiseStudy, Error> {
    let n_grid = (T_END / GRID_SPACING).round() as usize;
    let grid: Vec<f64> = (0..=n_grid).map(|i| i as f64 * GRID_SPACING).collect();
    fs::create_dir_all(&args.out)?;
    print_settings(args)?;
    let runs = noise_runs(args, &grid)?;
    let stats = &runs[0].stats;
    let t_index = [stats.time_index(TIMES[0])?, stats.time_index(TIMES[1])?];

    // The table, and the same numbers as a comparison.
    let table = table(&runs, &t_index);
    let comparison = comparison(&runs, &t_index)?;
    println!("{table}");
    println!("Thesis: Section 2.4.2 text (mm and mm/s assumed); the parameters it omits are ours, see docs/assumptions.md.");
    println!("s.e.: Monte Carlo standard error (of the std: delta method with the sample fourth moment).");
    println!();

    let mut written = pdf_files(args, &runs, &t_index)?;
    written.extend(mean_std_files(args, &grid, &runs)?);
    let md_path = args.out.join("table.md");
    fs::write(&md_path, &table)?;
    written.push(md_path);

    fs::write(args.out.join("comparison.csv"), comparison.to_csv())?;
    written.push(args.out.join("comparison.csv"));
    println!("{comparison}");
    Ok(NoiseStudy {
        comparison,
        grid,
        runs,
        table,
        written,
    })
}

/// The settings of the study, printed before it runs.
fn print_settings(args: &NoiseArgs) -> Result<(), Error> {
    let noise = values::chapter2_noise_with(&args.values)?;
    println!(
        "geardyn {}: Chapter 2, Section 2.4 (Gaussian white-noise load)",
        args.program
    );
    println!("  model        Eq. 2.15, Table 2.1 pair, load Phi0 + Phi1 cos(w t) + xi(t) (Eq. 2.19, Table 2.2)");
    println!(
        "  load         Phi0 = {:.1e} m/s^2, Phi1 = {:.1e} m/s^2, w = {} rad/s",
        args.values.load(values::CH2_PHI0),
        args.values.load(values::CH2_PHI1),
        args.values.load_frequency
    );
    println!(
        "  noise        white, intensity r = s^2 h = {:.3e} m^2/s^3 (s = {:.1e} m/s^2, h = {:.0e} s)",
        noise.intensity(),
        args.values.load(values::CH2_NOISE_STD),
        args.values.noise_hold_time
    );
    println!("  friction     mu = 0 and mu = 0.04; start at rest, delta = delta_dot = 0");
    println!(
        "  scheme       SRA1 (Roessler), step dt = {:.2e} s, landing on every stiffness and friction switch",
        args.dt
    );
    let omega = stiffest_mode_of(&args.values, T_END)?;
    println!(
        "  step check   SRA1 growth rate w^4 h^3 / 8 = {:.2} 1/s at the stiffest mesh (w = {:.2e} rad/s),",
        omega.powi(4) * args.dt.powi(3) / 8.0,
        omega
    );
    println!(
        "               against a contact-damping decay rate of about {:.0} 1/s: keep it well below",
        args.values.damping_ratio()? * args.values.contact_frequency()?
    );
    println!(
        "  ensemble     {} paths per mu (+ {}-path pilot for the histogram ranges), seed {}",
        args.paths,
        PILOT_PATHS.min(args.paths),
        args.seed
    );
    println!(
        "  output grid  every {:.0} ms from 0 to {T_END} s",
        GRID_SPACING * 1e3
    );
    println!();
    Ok(())
}

/// The pilot sweep (histogram ranges) and the main sweep over [`MUS`], with their
/// progress bars and the count of excluded paths.
fn noise_runs(args: &NoiseArgs, grid: &[f64]) -> Result<Vec<Run>, Error> {
    let noise = values::chapter2_noise_with(&args.values)?;
    let build = |mu| Ok(values::chapter2_with(&args.values, mu)?.with_noise(noise));
    // Pilot: fixes the histogram ranges before the main runs.
    let pilot_paths = PILOT_PATHS.min(args.paths);
    let config = EnsembleConfig::new(pilot_paths, 0.0, &TIMES, args.dt)?
        .seed(args.seed)
        .batch_size((pilot_paths as usize).div_ceil(2))?
        .non_finite(NonFinitePolicy::Exclude);
    let bars = Bars::new("pilot mu=", &MUS);
    let pilot = EnsembleSweep::new(config)
        .start(Start::At(State::<2>::zeros()))
        .progress(&|i, d, t| bars.update(i, d, t))
        .run(&MUS, build, Sra1, |mu, _, r| {
            bars.finish(mu);
            Ok(enough_paths(r, 2)?.into_stats())
        })
        .map_err(|e| hint_dt(e, args.dt))?;
    let pilot: Vec<EnsembleStats> = pilot.into_iter().map(|p| p.value).collect();
    let targets = THESIS.map(|(k, ti, _, _)| (k, ti));
    let ranges = pilot_ranges(&pilot, &targets, RANGE_SIGMAS)?;

    // Main runs.
    let mut config = EnsembleConfig::new(args.paths, 0.0, grid, args.dt)?
        .seed(args.seed)
        .batch_size(BATCH.min((args.paths as usize).div_ceil(2)))?
        .non_finite(NonFinitePolicy::Exclude);
    for (&(k, _), &(low, high)) in targets.iter().zip(&ranges) {
        config = config.histogram(k, low, high, BINS)?;
    }
    let bars = Bars::new("mu=", &MUS);
    let runs: Vec<Run> = EnsembleSweep::new(config)
        .start(Start::At(State::<2>::zeros()))
        .progress(&|i, d, t| bars.update(i, d, t))
        .run(&MUS, build, Sra1, |mu, _, r| {
            bars.finish(mu);
            Ok(enough_paths(r, 2)?.into_stats())
        })
        .map_err(|e| hint_dt(e, args.dt))?
        .into_iter()
        .map(|p| Run {
            mu: p.parameter,
            stats: p.value,
            wall: p.seconds,
        })
        .collect();

    for r in &runs {
        println!(
            "mu = {:<5} {} paths in {:.1} s ({} non-finite, excluded)",
            r.mu,
            r.stats.paths(),
            r.wall,
            r.stats.excluded()
        );
    }
    for r in runs.iter().filter(|r| r.stats.excluded() > 0) {
        println!(
            "WARNING: mu = {}: {} of {} paths became non-finite and are left out of every \
             statistic below, which is then biased: dt = {:.2e} s is too large, use a smaller --dt",
            r.mu,
            r.stats.excluded(),
            args.paths,
            args.dt
        );
    }
    println!();
    Ok(runs)
}

/// Figs. 2.9–2.12: the ensembles' histograms as CSV and SVG, with their outside-range
/// counts.
fn pdf_files(args: &NoiseArgs, runs: &[Run], t_index: &[usize; 2]) -> Result<Vec<PathBuf>, Error> {
    let figures = [
        ("pdf_delta_0.1s", "Fig. 2.9", "δ", "mm", "1/mm"),
        ("pdf_delta_0.7s", "Fig. 2.10", "δ", "mm", "1/mm"),
        ("pdf_delta_dot_0.1s", "Fig. 2.11", "δ̇", "mm/s", "s/mm"),
        ("pdf_delta_dot_0.7s", "Fig. 2.12", "δ̇", "mm/s", "s/mm"),
    ];
    let mut written = Vec::new();
    for (h, &(k, ti, tm, ts)) in THESIS.iter().enumerate() {
        let (name, fig, symbol, unit, density_unit) = figures[h];
        let ours = [0, 1].map(|j| {
            let m = runs[j].stats.moments(k, t_index[ti]);
            (m.mean() * MM, m.std() * MM)
        });
        let thesis = [0, 1].map(|j| (tm[j], ts[j]));
        let hists: Vec<_> = runs
            .iter()
            .map(|r| r.stats.histogram(h, t_index[ti]))
            .collect();
        for (r, hist) in runs.iter().zip(&hists) {
            if hist.underflow() + hist.overflow() > 0 {
                println!(
                    "note: {name}, mu = {}: {} below and {} above the histogram range",
                    r.mu,
                    hist.underflow(),
                    hist.overflow()
                );
            }
        }
        let (low, _) = hists[0].range();
        let width = hists[0].width();
        let centers: Vec<f64> = hists[0].centers().iter().map(|c| c * MM).collect();
        let dens: Vec<Vec<f64>> = hists
            .iter()
            .map(|hs| hs.density().iter().map(|d| d / MM).collect())
            .collect();
        let mut csv = String::new();
        writeln!(
            csv,
            "bin_low,bin_high,bin_center,density_mu0,density_mu0.04,count_mu0,count_mu0.04"
        )?;
        for (i, c) in centers.iter().enumerate() {
            let lo = (low + i as f64 * width) * MM;
            let hi = (low + (i + 1) as f64 * width) * MM;
            writeln!(
                csv,
                "{lo:.6e},{hi:.6e},{c:.6e},{:.6e},{:.6e},{},{}",
                dens[0][i],
                dens[1][i],
                hists[0].counts()[i],
                hists[1].counts()[i]
            )?;
        }
        let csv_path = args.out.join(format!("{name}.csv"));
        fs::write(&csv_path, csv)?;
        let svg_path = args.out.join(format!("{name}.svg"));
        let edges: Vec<f64> = (0..=BINS).map(|i| (low + i as f64 * width) * MM).collect();
        let t = TIMES[ti];
        pdf_figure(
            &svg_path,
            &format!("{fig}: PDF of {symbol} at t = {t} s"),
            &format!("{symbol} ({unit})"),
            &format!("PDF ({density_unit})"),
            &edges,
            &dens,
            [ours, thesis],
        )?;
        written.push(csv_path);
        written.push(svg_path);
    }
    Ok(written)
}

/// The mean ± std of δ over time, both μ, as CSV and SVG.
fn mean_std_files(args: &NoiseArgs, grid: &[f64], runs: &[Run]) -> Result<Vec<PathBuf>, Error> {
    let mut csv = String::new();
    writeln!(
        csv,
        "t_s,mean_mu0,std_mu0,mean_minus_std_mu0,mean_plus_std_mu0,mean_mu0.04,std_mu0.04,mean_minus_std_mu0.04,mean_plus_std_mu0.04"
    )?;
    let series: Vec<(Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            let m = r.stats.mean_series(DELTA).iter().map(|v| v * MM).collect();
            let s = r.stats.std_series(DELTA).iter().map(|v| v * MM).collect();
            (m, s)
        })
        .collect();
    for (i, t) in grid.iter().enumerate() {
        write!(csv, "{t:.4}")?;
        for (m, s) in &series {
            write!(
                csv,
                ",{:.6e},{:.6e},{:.6e},{:.6e}",
                m[i],
                s[i],
                m[i] - s[i],
                m[i] + s[i]
            )?;
        }
        writeln!(csv)?;
    }
    let csv_path = args.out.join("delta_mean_std.csv");
    fs::write(&csv_path, csv)?;
    let svg_path = args.out.join("delta_mean_std.svg");
    mean_std_figure(&svg_path, grid, &series)?;
    Ok(vec![csv_path, svg_path])
}

fn table(runs: &[Run], t_index: &[usize; 2]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| quantity | t (s) | mu | mean, thesis | mean, ours | s.e. | std, thesis | std, ours | s.e. |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for &(k, ti, tm, ts) in &THESIS {
        let (name, unit) = if k == DELTA {
            ("delta", "mm")
        } else {
            ("delta_dot", "mm/s")
        };
        for (j, r) in runs.iter().enumerate() {
            let m = r.stats.moments(k, t_index[ti]);
            let (mean, std, se_mean) = (m.mean() * MM, m.std() * MM, m.standard_error() * MM);
            let se_std = m.std_standard_error() * MM;
            let _ = writeln!(
                s,
                "| {name} ({unit}) | {} | {} | {} | {} | {} | {} |",
                TIMES[ti],
                r.mu,
                tm[j],
                with_error(mean, se_mean),
                ts[j],
                with_error(std, se_std)
            );
        }
    }
    s
}

/// The §2.4 moments beside the thesis's, as `ch2_rows::section_2_4` judges them.
fn comparison(runs: &[Run], t_index: &[usize; 2]) -> Result<geardyn::studies::Comparison, Error> {
    use geardyn_thesis::chapter2::rows::{section_2_4, Moment};
    let ours = THESIS.map(|(k, ti, _, _)| {
        [0, 1].map(|j| {
            let m = runs[j].stats.moments(k, t_index[ti]);
            Moment {
                mean: m.mean() * MM,
                mean_se: m.standard_error() * MM,
                std: m.std() * MM,
                std_se: m.std_standard_error() * MM,
            }
        })
    });
    Ok(section_2_4(&ours)?)
}

/// `"value | error"`, both to the decimals that show two significant digits of the error.
fn with_error(value: f64, error: f64) -> String {
    let d = super::decimals(error);
    format!("{value:.d$} | {error:.d$}")
}

/// Both μ's densities as step outlines on the same axes, empty end bins trimmed, and above
/// them each μ's mean ± std, ours (solid, a dot at the mean) and the thesis's (dashed, a
/// cross): `moments[0][j]`, `moments[1][j]` = (mean, std) of ours and of the thesis at
/// μ = `MUS[j]`.
fn pdf_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    edges: &[f64],
    densities: &[Vec<f64>],
    moments: [[(f64, f64); 2]; 2],
) -> Result<(), Error> {
    let nonzero = |i: &usize| densities.iter().any(|d| d[*i] > 0.0);
    let bins = edges.len() - 1;
    let first = (0..bins).find(nonzero).unwrap_or(0);
    let last = (0..bins).rev().find(nonzero).unwrap_or(bins - 1);
    let series: Vec<Series> = densities
        .iter()
        .enumerate()
        .map(|(j, d)| {
            Series::steps(
                &format!("μ = {}", MUS[j]),
                &edges[first..=last + 1],
                &d[first..=last],
                j,
            )
        })
        .collect();
    let mut series = series;
    let top = densities
        .iter()
        .flat_map(|d| d.iter().copied())
        .fold(0.0, f64::max);
    for (j, mu) in MUS.iter().enumerate() {
        for (w, (who, style, mark)) in [
            ("ours", Style::Solid, Style::Points),
            ("thesis", Style::Dashed, Style::Marks),
        ]
        .into_iter()
        .enumerate()
        {
            let (m, s) = moments[w][j];
            let y = top * (1.06 + 0.08 * (2 * j + w) as f64);
            let label = format!("μ = {mu}: mean ± std, {who}");
            series.push(Series::line(&label, &[m - s, m + s], &[y, y], j).styled(style));
            series.push(Series::line("", &[m], &[y], j).styled(mark));
        }
    }
    super::line_figure(path, caption, xlabel, ylabel, &series, true)
}

/// Mean (solid) and mean ± std (dashed) of δ over time, both μ.
fn mean_std_figure(
    path: &Path,
    grid: &[f64],
    series: &[(Vec<f64>, Vec<f64>)],
) -> Result<(), Error> {
    let mut curves = Vec::new();
    for (j, (m, s)) in series.iter().enumerate() {
        curves.push(Series::line(&format!("μ = {}: mean", MUS[j]), grid, m, j));
        for sign in [-1.0, 1.0] {
            let band: Vec<f64> = m.iter().zip(s).map(|(v, d)| v + sign * d).collect();
            let label = if sign > 0.0 {
                format!("μ = {}: mean ± std", MUS[j])
            } else {
                String::new()
            };
            curves.push(Series::line(&label, grid, &band, j).styled(Style::Dashed));
        }
    }
    // the thesis's mean (cross) ± std (bar) at 0.1 s and 0.7 s (Section 2.4.2)
    for (j, mu) in MUS.iter().enumerate() {
        let mut label = format!("μ = {mu}: thesis mean ± std");
        for &(_, ti, tm, ts) in THESIS.iter().filter(|r| r.0 == DELTA) {
            let t = TIMES[ti] + 0.006 * (2.0 * j as f64 - 1.0);
            let bar = [tm[j] - ts[j], tm[j] + ts[j]];
            curves.push(Series::line(&label, &[t, t], &bar, j + 2));
            curves.push(Series::line("", &[t], &[tm[j]], j + 2).styled(Style::Marks));
            label.clear();
        }
    }
    super::line_figure(
        path,
        "δ over time: mean ± standard deviation",
        "t (s)",
        "δ (mm)",
        &curves,
        false,
    )
}
