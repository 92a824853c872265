//! The Chapter 2 white-noise study (Section 2.4 of the thesis): the friction model of
//! Eq. 2.15 with Table 2.1's pair under the load `Φ0 + Φ1 cos ωt + ξ(t)` (Eq. 2.19,
//! Table 2.2, `ξ` Gaussian white noise of intensity `r = s² h`), for the friction
//! coefficients μ = 0 and μ = 0.04, each a Monte Carlo ensemble started at rest.
//!
//! It reproduces the numbers of Section 2.4.2 and the figures they come from:
//!
//! - a Markdown table of the mean and standard deviation of the relative displacement δ
//!   and velocity δ̇ at t = 0.1 s (transient) and 0.7 s (steady state), for both μ,
//!   beside the thesis's values, with the Monte Carlo standard error of each of ours;
//! - the PDFs (histograms normalised to densities) of δ and δ̇ at 0.1 s and 0.7 s, both μ
//!   on the same axes: Figs. 2.9–2.12;
//! - the mean ± standard deviation of δ over time (the ensemble view of Fig. 2.8).
//!
//! The thesis leaves some parameters out; ours are chosen in `docs/assumptions.md`
//! (`src/presets.rs`), so our numbers are not expected to match its numbers.
//!
//! The scheme is SRA1 with a fixed step that lands on every stiffness and friction switch.
//! Its deterministic part, `1 + z + z²/2` on a linear mode, amplifies an undamped
//! oscillation by about `(ω h)⁴ / 8` per step, i.e. at the growth rate `ω⁴ h³ / 8`. Here
//! the only damping is the weak contact damping (decay rate about 10 s⁻¹) and the stiffest
//! mesh has ω ≈ 5.6×10⁴ rad/s, so the step must be small: at h = 2 µs the artificial growth
//! cancels the damping and the spread of the response comes out 20–30 % too large, at 4 µs
//! and above paths blow up. The default h = 0.5 µs keeps the artificial rate near 1.5 % of
//! the damping; halving it changes no statistic beyond its Monte Carlo error. The
//! program prints this rate for the step it runs with.
//!
//! The histogram ranges are fixed before the main runs from a short pilot ensemble (the
//! first paths of the same seed).
//! CSV files and SVG figures go to the output folder (default
//! `target/geardyn-output/quickstart/`); every plotted series is also in a CSV. A
//! progress bar runs on standard error (plain progress lines when it is not a terminal).
//!
//!     cargo run --release --example quickstart [-- --paths N] [--seed S] [--dt DT] [--out DIR]

mod support;

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, NonFinitePolicy, SavePaths};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;
use support::{std_error, Error, Progress, Series, Style, MM};

/// The two friction coefficients of Section 2.4.2.
const MUS: [f64; 2] = [0.0, 0.04];
/// Output grid spacing (s) and horizon (s).
const GRID_SPACING: f64 = 5.0e-3;
const T_END: f64 = 0.7;
/// The two times of Figs. 2.9–2.12 (s).
const TIMES: [f64; 2] = [0.1, 0.7];
/// Paths of the pilot run that fixes the histogram ranges.
const PILOT_PATHS: u64 = 64;
/// Histogram bins.
const BINS: usize = 50;
/// Half-width of the histogram ranges, in pilot standard deviations about the pilot mean.
const RANGE_SIGMAS: f64 = 5.0;
/// Paths per lockstep batch: small enough for a progress bar that moves.
const BATCH: usize = 64;
/// Default step (s); see the module docs for why it is this small.
const DEFAULT_DT: f64 = 5.0e-7;

/// Observables of the Chapter 2 pair.
const DELTA: usize = 0;
const DELTA_DOT: usize = 1;

/// Section 2.4.2's values: (observable, time index, [mean μ=0, mean μ=0.04],
/// [std μ=0, std μ=0.04]), in mm and mm/s.
const THESIS: [(usize, usize, [f64; 2], [f64; 2]); 4] = [
    (DELTA, 0, [-0.0296, -0.0293], [0.0322, 0.0414]),
    (DELTA, 1, [0.0450, 0.0412], [0.0265, 0.0194]),
    (DELTA_DOT, 0, [-0.196, -0.283], [0.322, 0.814]),
    (DELTA_DOT, 1, [0.231, 0.376], [0.185, 0.294]),
];

struct Args {
    paths: u64,
    seed: u64,
    dt: f64,
    out: PathBuf,
}

const USAGE: &str = "usage: quickstart [--paths N] [--seed S] [--dt DT] [--out DIR]";

fn parse() -> Result<Args, String> {
    let mut a = Args {
        paths: 1000,
        seed: 20_240_204,
        dt: DEFAULT_DT,
        out: PathBuf::from("target/geardyn-output/quickstart"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--paths" => a.paths = value()?.parse().map_err(|e| format!("--paths: {e}"))?,
            "--seed" => a.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--dt" => a.dt = value()?.parse().map_err(|e| format!("--dt: {e}"))?,
            "--out" => a.out = PathBuf::from(value()?),
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => return Err(format!("unknown flag {other}\n{USAGE}")),
        }
    }
    if a.paths < 2 {
        return Err("--paths must be at least 2".into());
    }
    Ok(a)
}

fn main() {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("quickstart: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&args) {
        eprintln!("quickstart: {e}");
        std::process::exit(1);
    }
}

/// Histogram ranges, one per (observable, time) of [`THESIS`].
struct Ranges([(f64, f64); 4]);

/// One μ's main run.
struct Run {
    mu: f64,
    stats: EnsembleStats,
    /// States at the two times of [`TIMES`], one per path.
    at: [Vec<State<2>>; 2],
    wall: f64,
}

fn run(args: &Args) -> Result<(), Error> {
    let t_all = Instant::now();
    let n_grid = (T_END / GRID_SPACING).round() as usize;
    let grid: Vec<f64> = (0..=n_grid).map(|i| i as f64 * GRID_SPACING).collect();
    let t_index = TIMES.map(|t| {
        grid.iter()
            .position(|&g| (g - t).abs() < 1e-9)
            .expect("the grid holds the figure times")
    });
    let noise = presets::chapter2_noise()?;
    fs::create_dir_all(&args.out)?;

    println!("geardyn quickstart: Chapter 2, Section 2.4 (Gaussian white-noise load)");
    println!("  model        Eq. 2.15, Table 2.1 pair, load Phi0 + Phi1 cos(w t) + xi(t) (Eq. 2.19, Table 2.2)");
    println!(
        "  load         Phi0 = {:.1e} m/s^2, Phi1 = {:.1e} m/s^2, w = {} rad/s",
        presets::CH2_PHI0,
        presets::CH2_PHI1,
        presets::CH2_OMEGA
    );
    println!(
        "  noise        white, intensity r = s^2 h = {:.3e} m^2/s^3 (s = {:.1e} m/s^2, h = {:.0e} s)",
        noise.intensity(),
        presets::CH2_NOISE_STD,
        presets::NOISE_HOLD_TIME
    );
    println!("  friction     mu = 0 and mu = 0.04; start at rest, delta = delta_dot = 0");
    println!(
        "  scheme       SRA1 (Roessler), step dt = {:.2e} s, landing on every stiffness and friction switch",
        args.dt
    );
    let omega = stiffest_mode()?;
    println!(
        "  step check   SRA1 growth rate w^4 h^3 / 8 = {:.2} 1/s at the stiffest mesh (w = {:.2e} rad/s),",
        omega.powi(4) * args.dt.powi(3) / 8.0,
        omega
    );
    println!(
        "               against a contact-damping decay rate of about {:.0} 1/s: keep it well below",
        presets::CH2_CONTACT_DAMPING * presets::CH2_PHI0 / (2.0 * mean_stiffness())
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

    // Pilot: fixes the histogram ranges before the main runs.
    let pilot_paths = PILOT_PATHS.min(args.paths);
    let mut pilot = Vec::new();
    for mu in MUS {
        let system = presets::chapter2(mu)?.with_noise(noise);
        let config = EnsembleConfig::new(pilot_paths, 0.0, &TIMES, args.dt)?
            .seed(args.seed)
            .batch_size((pilot_paths as usize).div_ceil(2))?
            .non_finite(NonFinitePolicy::Exclude);
        let progress = Progress::new(&format!("pilot mu={mu}"), pilot_paths);
        let cb = |d, t| progress.update(d, t);
        let result = Ensemble::new(&system, Sra1, config)
            .initial_state(State::<2>::zeros())
            .progress(&cb)
            .run()?;
        progress.finish();
        let stats = result.into_stats();
        if stats.paths() < 2 {
            return Err(too_coarse(mu, stats.excluded(), pilot_paths, args.dt).into());
        }
        pilot.push(stats);
    }
    let ranges = Ranges(THESIS.map(|(k, ti, _, _)| {
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &pilot {
            let m = s.moments(k, ti);
            low = low.min(m.min()).min(m.mean() - RANGE_SIGMAS * m.std());
            high = high.max(m.max()).max(m.mean() + RANGE_SIGMAS * m.std());
        }
        (low, high)
    }));

    // Main runs.
    let mut runs = Vec::new();
    for mu in MUS {
        let system = presets::chapter2(mu)?.with_noise(noise);
        let mut config = EnsembleConfig::new(args.paths, 0.0, &grid, args.dt)?
            .seed(args.seed)
            .batch_size(BATCH.min((args.paths as usize).div_ceil(2)))?
            .save(SavePaths::All)
            .non_finite(NonFinitePolicy::Exclude);
        for (h, &(k, _, _, _)) in THESIS.iter().enumerate() {
            let (low, high) = ranges.0[h];
            config = config.histogram(k, low, high, BINS)?;
        }
        let progress = Progress::new(&format!("mu={mu}"), args.paths);
        let cb = |d, t| progress.update(d, t);
        let result = Ensemble::new(&system, Sra1, config)
            .initial_state(State::<2>::zeros())
            .progress(&cb)
            .run()?;
        let wall = progress.finish();
        if result.stats().paths() < 2 {
            return Err(too_coarse(mu, result.stats().excluded(), args.paths, args.dt).into());
        }
        let at = t_index.map(|ti| result.saved().iter().map(|p| p.states[ti]).collect());
        runs.push(Run {
            mu,
            stats: result.into_stats(),
            at,
            wall,
        });
    }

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

    // The table.
    let table = table(&runs, &t_index);
    println!("{table}");
    println!("Thesis: Section 2.4.2 text (mm and mm/s assumed); the parameters it omits are ours, see docs/assumptions.md.");
    println!("s.e.: Monte Carlo standard error (of the std: delta method with the sample fourth moment).");
    println!();

    // Histograms: outside-range counts, CSV and SVG.
    let figures = [
        ("pdf_delta_0.1s", "Fig. 2.9", "δ", "mm", "1/mm"),
        ("pdf_delta_0.7s", "Fig. 2.10", "δ", "mm", "1/mm"),
        ("pdf_delta_dot_0.1s", "Fig. 2.11", "δ̇", "mm/s", "s/mm"),
        ("pdf_delta_dot_0.7s", "Fig. 2.12", "δ̇", "mm/s", "s/mm"),
    ];
    let mut written = Vec::new();
    for (h, &(_, ti, _, _)) in THESIS.iter().enumerate() {
        let (name, fig, symbol, unit, density_unit) = figures[h];
        for r in &runs {
            let hist = r.stats.histogram(h, t_index[ti]);
            if hist.underflow() + hist.overflow() > 0 {
                println!(
                    "note: {name}, mu = {}: {} below and {} above the histogram range",
                    r.mu,
                    hist.underflow(),
                    hist.overflow()
                );
            }
        }
        let hists: Vec<_> = runs
            .iter()
            .map(|r| r.stats.histogram(h, t_index[ti]))
            .collect();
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
        )?;
        written.push(csv_path);
        written.push(svg_path);
    }

    // Mean ± std of δ over time.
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
    mean_std_figure(&svg_path, &grid, &series)?;
    written.push(csv_path);
    written.push(svg_path);

    let md_path = args.out.join("table.md");
    fs::write(&md_path, &table)?;
    written.push(md_path);

    println!("wrote to {}:", args.out.display());
    for p in &written {
        println!("  {}", p.file_name().unwrap_or_default().to_string_lossy());
    }
    println!();
    println!("total {:.1} s", t_all.elapsed().as_secs_f64());
    std::io::stdout().flush()?;
    Ok(())
}

/// Mean mesh stiffness (N/m) over a mesh cycle.
fn mean_stiffness() -> f64 {
    let f = presets::CONTACT_RATIO - 1.0;
    f * presets::STIFFNESS_DOUBLE + (1.0 - f) * presets::STIFFNESS_SINGLE
}

/// Highest natural frequency of the mesh in contact (rad/s): `√(Q K)` at the largest
/// friction factor (either μ) and the double-tooth stiffness.
fn stiffest_mode() -> Result<f64, Error> {
    let geometry = presets::chapter2_geometry()?;
    let mut q_max = 0.0f64;
    for mu in MUS {
        let friction = presets::chapter2_friction(mu)?;
        for i in 0..1000 {
            let theta = geometry.mesh_angle() * i as f64 / 1000.0;
            q_max = q_max.max(friction.q_factor(theta));
        }
    }
    Ok((q_max * presets::STIFFNESS_DOUBLE).sqrt())
}

fn too_coarse(mu: f64, excluded: u64, paths: u64, dt: f64) -> String {
    format!(
        "mu = {mu}: {excluded} of {paths} paths became non-finite, too few left: \
         dt = {dt:.2e} s is too large, use a smaller --dt"
    )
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
            let x: Vec<f64> = r.at[ti].iter().map(|x| x[k] * MM).collect();
            let se_std = std_error(&x);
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

/// `"value | error"`, both to the decimals that show two significant digits of the error.
fn with_error(value: f64, error: f64) -> String {
    let d = support::decimals(error);
    format!("{value:.d$} | {error:.d$}")
}

/// Both μ's densities as step outlines on the same axes, empty end bins trimmed.
fn pdf_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    edges: &[f64],
    densities: &[Vec<f64>],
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
    support::line_figure(path, caption, xlabel, ylabel, &series, true)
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
    support::line_figure(
        path,
        "δ over time: mean ± standard deviation",
        "t (s)",
        "δ (mm)",
        &curves,
        false,
    )
}
