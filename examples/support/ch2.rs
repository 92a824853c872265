//! Chapter 2 studies shared by the `quickstart` and `chapter2` examples:
//!
//! - [`white_noise_study`]: the Section 2.4 white-noise study (μ = 0 and 0.04, Monte Carlo
//!   ensembles of the Table 2.1 pair under Eq. 2.19's load): the mean and standard
//!   deviation of δ and δ̇ at 0.1 s and 0.7 s beside the thesis's, their PDFs
//!   (Figs. 2.9–2.12) and the mean ± std of δ over time;
//! - [`free_vibration`]: the Section 2.3 validation run (Fig. 2.4), free vibration of the
//!   two-degree-of-freedom form (Eqs. 2.1–2.2).
//!
//! See `examples/quickstart.rs` for the numerical choices (scheme, step, pilot ranges).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, NonFinitePolicy, SavePaths};
use geardyn::excitation::Constant;
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::Stepper as _;
use geardyn::integrate::{
    Direction, DormandPrince, DormandPrinceOptions, EventFn, StepOutcome, Tolerances,
};
use geardyn::mesh::{Backlash, ContactDamping};
use geardyn::presets;
use geardyn::system::{LoadInput, State, System, TwoDofFrictionPair};

use geardyn::studies::{enough_paths, pilot_ranges, EnsembleSweep, Start};

use super::{Error, Progress, Series, Style, MM};

/// The two friction coefficients of Section 2.4.2.
pub const MUS: [f64; 2] = super::ch2_rows::SECTION_2_4_MUS;
/// Output grid spacing (s) and horizon (s).
pub const GRID_SPACING: f64 = 5.0e-3;
pub const T_END: f64 = 0.7;
/// The two times of Figs. 2.9–2.12 (s).
pub const TIMES: [f64; 2] = super::ch2_rows::SECTION_2_4_TIMES;
/// Paths of the pilot run that fixes the histogram ranges.
pub const PILOT_PATHS: u64 = 64;
/// Histogram bins.
pub const BINS: usize = 50;
/// Half-width of the histogram ranges, in pilot standard deviations about the pilot mean.
pub const RANGE_SIGMAS: f64 = 5.0;
/// Paths per lockstep batch: small enough for a progress bar that moves.
pub const BATCH: usize = 64;

/// Observables of the Chapter 2 pair.
pub const DELTA: usize = super::ch2_rows::DELTA;
pub const DELTA_DOT: usize = super::ch2_rows::DELTA_DOT;

/// Section 2.4.2's values (`ch2_rows::SECTION_2_4`): (observable, time index, [mean μ=0,
/// mean μ=0.04], [std μ=0, std μ=0.04]), in mm and mm/s.
pub const THESIS: [(usize, usize, [f64; 2], [f64; 2]); 4] = super::ch2_rows::SECTION_2_4;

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
    pub values: presets::Chapter2Values,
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
    let noise = presets::chapter2_noise_with(&args.values)?;
    println!(
        "geardyn {}: Chapter 2, Section 2.4 (Gaussian white-noise load)",
        args.program
    );
    println!("  model        Eq. 2.15, Table 2.1 pair, load Phi0 + Phi1 cos(w t) + xi(t) (Eq. 2.19, Table 2.2)");
    println!(
        "  load         Phi0 = {:.1e} m/s^2, Phi1 = {:.1e} m/s^2, w = {} rad/s",
        args.values.load(presets::CH2_PHI0),
        args.values.load(presets::CH2_PHI1),
        args.values.load_frequency
    );
    println!(
        "  noise        white, intensity r = s^2 h = {:.3e} m^2/s^3 (s = {:.1e} m/s^2, h = {:.0e} s)",
        noise.intensity(),
        args.values.load(presets::CH2_NOISE_STD),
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
    let noise = presets::chapter2_noise_with(&args.values)?;
    let build = |mu| Ok(presets::chapter2_with(&args.values, mu)?.with_noise(noise));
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
    use super::ch2_rows::{section_2_4, Moment};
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

// ---------------------------------------------------------------------------------------
// Section 2.3: free vibration (Fig. 2.4)
// ---------------------------------------------------------------------------------------

/// Friction coefficient of the free-vibration run (the model of Ref. [50], Section 2.3).
pub const FREE_MU: f64 = 0.04;
/// Initial mesh deflection beyond the backlash gap (m).
pub const FREE_PRELOAD: f64 = 2.0e-5;

/// The free-vibration run of [`free_vibration`].
pub struct FreeVibration {
    /// Output times (s).
    pub t: Vec<f64>,
    /// States `(θ1, θ̇1, θ2, θ̇2)` at the output times.
    pub x: Vec<State<4>>,
    /// δ (m) and δ̇ (m/s) at the output times.
    pub delta: Vec<(f64, f64)>,
    /// Adaptive steps taken.
    pub steps: usize,
    /// Contact-boundary crossings (δ = ±b) located as events.
    pub crossings: usize,
    /// Backlash half-gap (m).
    pub backlash: f64,
    /// Initial mesh deflection δ(0) (m).
    pub delta0: f64,
}

/// Free vibration of the Table 2.1 pair in the two-degree-of-freedom form (Eqs. 2.1–2.2)
/// with no external torque, μ = [`FREE_MU`], started with the teeth pressed together
/// [`FREE_PRELOAD`] beyond the backlash gap while the pinion turns at its nominal speed;
/// Dormand–Prince (rtol 1e-9, atol 1e-14) with the contact boundaries δ = ±b located as
/// events, sampled at `samples` equally spaced times on `[0, t_end]`.
pub fn free_vibration(
    values: &presets::Chapter2Values,
    t_end: f64,
    samples: usize,
) -> Result<FreeVibration, Error> {
    let geometry = presets::chapter2_geometry()?;
    let b = geometry.inputs().backlash;
    let pair = TwoDofFrictionPair::new(
        geometry,
        presets::chapter2_stiffness_with(values)?,
        ContactDamping::new(values.contact_damping()?)?,
        presets::chapter2_friction_with(values, FREE_MU)?,
        Backlash::new(b)?,
        Constant::new(0.0)?,
        Constant::new(0.0)?,
    );
    let (rb1, rb2) = (geometry.base_radius_pinion(), geometry.base_radius_gear());
    let delta0 = b + FREE_PRELOAD;
    let omega1 = values.pinion_speed;
    let x0 = State::<4>::new(0.0, omega1, -delta0 / rb2, omega1 * rb1 / rb2);

    let options = DormandPrinceOptions {
        tolerances: Tolerances::new(1e-9, 1e-14)?,
        initial_step: None,
        max_step: 2.0e-5,
        max_steps: 10_000_000,
    };
    let contact = |level: f64| EventFn {
        f: move |_t: f64, x: &State<4>| rb1 * x[0] - rb2 * x[2] - level,
        direction: Direction::Either,
        terminal: false,
    };
    let grid: Vec<f64> = (0..samples)
        .map(|i| t_end * i as f64 / (samples - 1).max(1) as f64)
        .collect();
    let mut stepper = DormandPrince::new(&pair, 0.0, x0, t_end, options)?
        .with_event(contact(b))
        .with_event(contact(-b));
    let (mut t, mut x) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let (mut next, mut steps, mut crossings) = (0, 0usize, 0usize);
    loop {
        let t_before = stepper.t();
        let outcome = stepper.step()?;
        steps += 1;
        while next < grid.len() && grid[next] <= stepper.t() && grid[next] >= t_before {
            t.push(grid[next]);
            x.push(stepper.dense(grid[next])?);
            next += 1;
        }
        match outcome {
            StepOutcome::Event { .. } => crossings += 1,
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    let mut obs = [0.0; 3];
    let delta = t
        .iter()
        .zip(&x)
        .map(|(ti, xi)| {
            pair.observe(*ti, xi, &mut obs);
            (obs[0], obs[1])
        })
        .collect();
    Ok(FreeVibration {
        t,
        x,
        delta,
        steps,
        crossings,
        backlash: b,
        delta0,
    })
}

/// [`free_vibration`] as CSV text: `t_s,theta1_rad,theta2_rad,delta_m,delta_dot_m_per_s`.
pub fn free_vibration_csv(run: &FreeVibration) -> String {
    let mut csv = String::from("t_s,theta1_rad,theta2_rad,delta_m,delta_dot_m_per_s\n");
    for ((t, x), (d, v)) in run.t.iter().zip(&run.x).zip(&run.delta) {
        let _ = writeln!(csv, "{t:.9e},{:.12e},{:.12e},{d:.9e},{v:.9e}", x[0], x[2]);
    }
    csv
}

// ---------------------------------------------------------------------------------------
// Section 2.5 under the constant load S1: Table 2.4 and the S1 center distance
// ---------------------------------------------------------------------------------------

/// The center-distance window of Eq. 2.23 (s).
pub const CENTER_WINDOW: (f64, f64) = (0.35, 0.4);
/// Sample spacing on the center-distance window (s): extrema of samples this far apart
/// under-read those of a mode of period `T` by at most `1 − cos(π·spacing/T)` (0.5 % for
/// the stiffest identified mode, `T` ≈ 30 µs).
pub const CENTER_SPACING: f64 = 1.0e-6;

/// The RK4 step for the deterministic Chapter 2 runs: `0.1/ω` at the stiffest contact
/// mode (`ω = √(Q_max k_double)`), at most 5×10⁻⁷ s. The response at 0.4 s is the
/// periodic one, set by the last few mesh periods, so no phase error accumulates: δ and δ̇
/// at 0.4 s agree with `0.05/ω` to four digits at the identified values.
pub fn deterministic_step(values: &presets::Chapter2Values) -> Result<f64, Error> {
    Ok((0.1 / stiffest_mode_of(values, CENTER_WINDOW.1)?).min(5.0e-7))
}

/// Highest natural frequency of the mesh in contact (rad/s), `√(Q K)` at the largest
/// friction factor over a mesh cycle for μ ≤ 0.05 and the double-tooth stiffness (up to
/// `t_end` for the literal roll angle, whose factor grows with time).
pub fn stiffest_mode_of(values: &presets::Chapter2Values, t_end: f64) -> Result<f64, Error> {
    let geometry = presets::chapter2_geometry()?;
    let friction = presets::chapter2_friction_with(values, 0.05)?;
    let theta_max = match values.roll_angle {
        geardyn::mesh::RollAngle::Wrapped => geometry.mesh_angle(),
        geardyn::mesh::RollAngle::Literal => values.pinion_speed * t_end,
    };
    let q_max = friction
        .q_factor(theta_max * (1.0 - 1e-12))
        .max(friction.q_factor(0.0));
    Ok((q_max * values.model_stiffness().0).sqrt())
}

/// The response under the constant load S1 = Φ0 from rest: what Table 2.4 prints (δ and
/// δ̇ at 0.4 s) and the S1 center distance of Eq. 2.23 on [`CENTER_WINDOW`].
#[derive(Debug, Clone, Copy)]
pub struct ConstantLoad {
    /// δ(0.4 s) (m).
    pub delta: f64,
    /// δ̇(0.4 s) (m/s).
    pub delta_dot: f64,
    /// Center distance on the window (m/s^½).
    pub center: f64,
    /// Smallest δ on the window (m).
    pub delta_min: f64,
}

/// [`ConstantLoad`] at friction coefficient μ: RK4 with `step`, landing on every
/// stiffness and friction switch, sampled every [`CENTER_SPACING`] on the window.
pub fn constant_load(
    values: &presets::Chapter2Values,
    mu: f64,
    step: f64,
) -> Result<ConstantLoad, Error> {
    let sys = presets::chapter2_constant_load_with(values, mu)?;
    let n = ((CENTER_WINDOW.1 - CENTER_WINDOW.0) / CENTER_SPACING).round() as usize;
    let mut grid = vec![0.0];
    grid.extend((0..=n).map(|i| CENTER_WINDOW.0 + i as f64 * CENTER_SPACING));
    let states =
        geardyn::integrate::Rk4::new(step)?.solve_to_grid(&sys, State::<2>::zeros(), &grid)?;
    let window = geardyn::analysis::CenterDistance::new(
        DELTA,
        DELTA_DOT,
        geardyn::analysis::TimeWindow::new(CENTER_WINDOW.0, CENTER_WINDOW.1)?,
    );
    let center = window.of_samples(&grid, &states)?;
    let last = states.last().ok_or("empty run")?;
    let delta_min = states[1..]
        .iter()
        .map(|x| x[DELTA])
        .fold(f64::INFINITY, f64::min);
    Ok(ConstantLoad {
        delta: last[DELTA],
        delta_dot: last[DELTA_DOT],
        center,
        delta_min,
    })
}

// ---------------------------------------------------------------------------------------
// Section 2.5 under the diffusion load
// ---------------------------------------------------------------------------------------

/// One μ's diffusion-load ensemble, reduced to what Section 2.5 reports.
pub struct DiffusionRun {
    /// Center distance of every path on [`CENTER_WINDOW`] (m/s^½).
    pub center: Vec<f64>,
    /// (δ, δ̇) of every path at the window's end, 0.4 s (m, m/s).
    pub end: Vec<(f64, f64)>,
    /// The constant-load reference S1.
    pub s1: ConstantLoad,
    /// Paths excluded as non-finite.
    pub excluded: u64,
}

/// Table 2.5's bounds: δ (m) and δ̇ (m/s; the thesis's mm/s).
pub const SAFE_DELTA: (f64, f64) = (0.04e-3, 0.055e-3);
pub const SAFE_DELTA_DOT: (f64, f64) = (-16.0e-3, 16.0e-3);

impl DiffusionRun {
    /// Table 2.5's probabilities at 0.4 s (δ, δ̇ in their safety intervals) and the share
    /// of the first `first` paths whose center distance is above S1's.
    pub fn proportions(&self, first: usize) -> Result<[geardyn::analysis::Proportion; 3], Error> {
        use geardyn::analysis::{fraction_above, interval_probability};
        let d: Vec<f64> = self.end.iter().map(|e| e.0).collect();
        let v: Vec<f64> = self.end.iter().map(|e| e.1).collect();
        Ok([
            interval_probability(&d, SAFE_DELTA.0, SAFE_DELTA.1)?,
            interval_probability(&v, SAFE_DELTA_DOT.0, SAFE_DELTA_DOT.1)?,
            fraction_above(&self.center[..first.min(self.center.len())], self.s1.center)?,
        ])
    }
}

/// The SRA1 step of the stochastic Chapter 2 runs to `t_end`: `0.05/ω` at the stiffest
/// contact mode, at most 5×10⁻⁷ s (SRA1 is second order in the drift; `ω h` bounds its
/// phase error).
pub fn stochastic_step(values: &presets::Chapter2Values, t_end: f64) -> Result<f64, Error> {
    Ok((0.05 / stiffest_mode_of(values, t_end)?).min(5.0e-7))
}

/// Section 2.5's ensemble at friction coefficient μ: `paths` paths of the diffusion load of
/// Table 2.3 from rest (seed `seed`, SRA1 at `step`), sampled every `spacing` on
/// [`CENTER_WINDOW`]; S1 by [`constant_load`].
pub fn diffusion_run(
    values: &presets::Chapter2Values,
    mu: f64,
    paths: u64,
    seed: u64,
    step: f64,
    spacing: f64,
) -> Result<DiffusionRun, Error> {
    let system = presets::chapter2_diffusion_with(values, mu)?;
    let n = ((CENTER_WINDOW.1 - CENTER_WINDOW.0) / spacing).round() as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|i| CENTER_WINDOW.0 + i as f64 * spacing)
        .collect();
    let config = EnsembleConfig::new(paths, 0.0, &grid, step)?
        .seed(seed)
        .batch_size(BATCH.min((paths as usize).div_ceil(2)))?
        .save(SavePaths::All)
        .non_finite(NonFinitePolicy::Exclude);
    let result = Ensemble::new(&system, Sra1, config)
        .initial_sampler(|rng| system.initial_state(0.0, 0.0, rng))
        .run()?;
    let window = geardyn::analysis::CenterDistance::new(
        DELTA,
        DELTA_DOT,
        geardyn::analysis::TimeWindow::new(CENTER_WINDOW.0, CENTER_WINDOW.1)?,
    );
    let center = window.of_saved(&grid, result.saved())?;
    let end = result
        .saved()
        .iter()
        .filter_map(|p| p.states.last().map(|x| (x[DELTA], x[DELTA_DOT])))
        .collect();
    Ok(DiffusionRun {
        center,
        end,
        s1: constant_load(values, mu, deterministic_step(values)?)?,
        excluded: result.stats().excluded(),
    })
}

/// Section 2.4's ensemble at friction coefficient μ under the white-noise load of `values`
/// (Eq. 2.19, `r = s² h`): the states of every path at the two times of [`TIMES`].
pub fn noise_samples(
    values: &presets::Chapter2Values,
    mu: f64,
    paths: u64,
    seed: u64,
    step: f64,
) -> Result<[Vec<State<2>>; 2], Error> {
    let system =
        presets::chapter2_with(values, mu)?.with_noise(presets::chapter2_noise_with(values)?);
    let config = EnsembleConfig::new(paths, 0.0, &TIMES, step)?
        .seed(seed)
        .batch_size(BATCH.min((paths as usize).div_ceil(2)))?
        .save(SavePaths::All)
        .non_finite(NonFinitePolicy::Exclude);
    let result = Ensemble::new(&system, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()?;
    let at = |i: usize| result.saved().iter().map(|p| p.states[i]).collect();
    Ok([at(0), at(1)])
}
