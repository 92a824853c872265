//! Chapter 3 reproduced, figure by figure and table by table: the speed-driven pair of
//! Eq. 3.11 under deterministic (Eq. 3.24) and stochastic (Eq. 3.27) driving speed and the
//! stochastic load of Eq. 3.23.
//!
//! `cargo run --release --example chapter3 [-- --full --paths N --table-paths N
//! --literal-paths N --dt DT --seed S --out DIR]`
//!
//! - §3.3.1 (Fig. 3.2): the deterministic model (no noise, λ1 = 1) in its two formulations,
//!   `(θg, θ̇g)` and `(θp, θg, y)`, against an adaptive Dormand–Prince reference.
//! - §3.3.2 (Figs. 3.3–3.5): λ1 ∈ {0.5, 0.75, 1, 1.25, 1.5}; two realisations of `θ̇g` and
//!   δ; PDFs of δ̇ at 0.2 s with their standard deviations.
//! - §3.3.3 (Figs. 3.6–3.7): the stochastic speed in the consistent form and in the literal
//!   Eqs. 3.21–3.22 at three steps Δt; PDFs of δ at 0.2 s and std δ over [0, 0.4] s.
//! - §3.3.4 (Table 3.4, Figs. 3.8–3.10): std δ(0.2 s) over η1 × η2, κ1 and κ2, and the
//!   phase diagram of the mean response.
//!
//! Noise: `r1`, `r2` are read as per-sample variances held over 10⁻⁴ s
//! (`presets::chapter3_speed_noise`, `docs/assumptions.md`). Scheme SRA1, step `--dt`
//! (default 10⁻⁵ s; the run prints a step-halving check). Defaults: 2000 paths per
//! configuration, 1000 per Table 3.4 cell, 500 per literal-form step; `--full` uses
//! 20 000, 10 000 and 10 000 (the thesis does not state its sample sizes). Output under `target/geardyn-output/chapter3/`.

mod support;

use std::path::PathBuf;
use std::time::Instant;

use geardyn::analysis::increase_rates;
use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, SavePaths};
use geardyn::excitation::{LiteralStochasticSpeed, WhiteNoise};
use geardyn::integrate::sde::{SdeSolver, Sra1};
use geardyn::integrate::{DormandPrince, DormandPrinceOptions, Rk4, Tolerances};
use geardyn::presets;
use geardyn::studies::{Comparison, Tolerance};
use geardyn::system::{LoadInput, State, StochasticSystem, System};
use support::{
    line_figure, markdown_table, mean_std, std_error, with_error, Cli, Error, Output, Progress,
    Series, Style,
};

const USAGE: &str = "usage: chapter3 [--full] [--paths N] [--table-paths N] [--literal-paths N] \
                     [--dt DT] [--seed S] [--out DIR]";

/// The λ1 of Section 3.3.2.
const LAMBDAS: [f64; 5] = [0.5, 0.75, 1.0, 1.25, 1.5];
/// Standard deviations of δ̇ at 0.2 s printed in Section 3.3.2 (thesis units not stated).
const THESIS_STD_DELTA_DOT: [f64; 5] = [1.4458e-5, 1.5137e-5, 1.2578e-5, 1.6283e-5, 1.5987e-5];
/// The η levels of Table 3.4 (fractions).
const ETAS: [f64; 3] = [0.005, 0.0065, 0.008];
/// Table 3.4: rows η2, columns η1 (m, presumably).
const THESIS_TABLE_3_4: [[f64; 3]; 3] = [
    [1.0655e-5, 2.0038e-5, 3.7009e-5],
    [1.0715e-5, 2.1316e-5, 4.3268e-5],
    [1.1444e-5, 2.4168e-5, 4.5109e-5],
];
/// κ1, κ2 as the text reports them.
const THESIS_KAPPA: (f64, f64) = (1.97, 1.09);
/// The steps Δt of the literal form.
const LITERAL_STEPS: [f64; 3] = [1.0e-4, 3.0e-5, 1.0e-5];

/// PDF time and horizon (s).
const T_PDF: f64 = 0.2;
const HORIZON: f64 = 0.4;
/// Output grid in units of 10 µs: every 1 ms on [0, 0.4] s, every 50 µs on the window
/// [0.38, 0.4] s of the phase diagram.
const TICK: f64 = 1.0e-5;
const WINDOW: (u64, u64) = (38_000, 40_000);
const WINDOW_STRIDE: u64 = 5;
/// The largest step the output grid allows (its finest spacing is 50 µs).
const MAX_DT: f64 = 4.0e-5;
const PILOT_PATHS: u64 = 64;
const BINS: usize = 50;
const RANGE_SIGMAS: f64 = 5.0;
const BATCH: usize = 64;

/// Observables of both pair types.
const DELTA: usize = 0;
const DELTA_DOT: usize = 1;
const GEAR_SPEED: usize = 3;

fn grid(horizon: f64, window: bool) -> Vec<f64> {
    let last = (horizon / TICK).round() as u64;
    let mut ticks: Vec<u64> = (0..=last).step_by(100).collect();
    if window {
        ticks.extend(
            (WINDOW.0..=WINDOW.1.min(last))
                .step_by(WINDOW_STRIDE as usize)
                .filter(|k| k % 100 != 0),
        );
        ticks.sort_unstable();
    }
    ticks.iter().map(|&k| k as f64 * TICK).collect()
}

fn index_of(grid: &[f64], t: f64) -> Result<usize, Error> {
    grid.iter()
        .position(|&g| (g - t).abs() < 0.5 * TICK)
        .ok_or_else(|| format!("{t} s not on the output grid").into())
}

/// Standard error of a standard deviation from `n` near-Gaussian samples.
fn se_std(std: f64, n: u64) -> f64 {
    std / (2.0 * (n as f64 - 1.0)).sqrt()
}

/// A histogram as (bin edges, densities).
type Pdf = (Vec<f64>, Vec<f64>);

/// What one ensemble gives back.
struct Run {
    label: String,
    stats: EnsembleStats,
    /// Histograms of δ and δ̇ at [`T_PDF`]: (edges, densities).
    pdf: [Pdf; 2],
    wall: f64,
}

impl Run {
    /// std of observable `k` (δ or δ̇) at `t` and its standard error by the delta method,
    /// `√((m4 − m2²)/n) / (2 √m2)`, with the fourth central moment from the exact sums of
    /// `x`, `x²` (the user observable after the system's) and their cross product: the
    /// PDFs here are bimodal, so the Gaussian `s/√(2(n − 1))` would understate it.
    fn std_at(&self, k: usize, t: f64) -> Result<(f64, f64), Error> {
        let i = index_of(self.stats.grid(), t)?;
        Ok(self.std_with_error(k, i))
    }
    fn std_with_error(&self, k: usize, i: usize) -> (f64, f64) {
        let sq = self.stats.names().len() - 2 + k; // "delta_sq", "delta_dot_sq"
        let (x, y) = (self.stats.moments(k, i), self.stats.moments(sq, i));
        let n = x.count() as f64;
        let mu = x.mean();
        let ex2 = y.mean();
        let ex3 = self.stats.covariance(k, sq, i) * (n - 1.0) / n + mu * ex2;
        let ex4 = y.variance() * (n - 1.0) / n + ex2 * ex2;
        let m2 = ex2 - mu * mu;
        let m4 = ex4 - 4.0 * mu * ex3 + 6.0 * mu * mu * ex2 - 3.0 * mu.powi(4);
        let se = if m2 > 0.0 {
            ((m4 - m2 * m2).max(0.0) / n).sqrt() / (2.0 * m2.sqrt())
        } else {
            0.0
        };
        (x.std(), se)
    }
}

struct Settings {
    paths: u64,
    dt: f64,
    seed: u64,
    values: presets::Chapter3Values,
}

/// Histogram ranges about the pilot mean of δ and δ̇ at [`T_PDF`].
fn ranges(pilot: &EnsembleStats) -> Result<[(f64, f64); 2], Error> {
    let i = index_of(pilot.grid(), T_PDF)?;
    let r = |k: usize| {
        let m = pilot.moments(k, i);
        let w = RANGE_SIGMAS * m.std().max(1e-12);
        (m.mean() - w, m.mean() + w)
    };
    Ok([r(DELTA), r(DELTA_DOT)])
}

fn pdfs(stats: &EnsembleStats, t: f64) -> Result<[Pdf; 2], Error> {
    let i = index_of(stats.grid(), t)?;
    let one = |h: usize| {
        let hist = stats.histogram(h, i);
        let (lo, hi) = hist.range();
        let w = hist.width();
        let edges: Vec<f64> = (0..=hist.counts().len())
            .map(|j| lo + j as f64 * w)
            .collect();
        debug_assert!((edges[edges.len() - 1] - hi).abs() < 1e-9 * hi.abs().max(w));
        (edges, hist.density())
    };
    Ok([one(0), one(1)])
}

/// An ensemble of one system: pilot for the histogram ranges, then the run.
fn run_system<S, const N: usize, const M: usize>(
    label: &str,
    sys: &S,
    x0: State<N>,
    grid: &[f64],
    s: &Settings,
) -> Result<Run, Error>
where
    S: StochasticSystem<N, M> + Sync,
{
    let pilot_grid = [0.5 * T_PDF, T_PDF];
    let pilot = Ensemble::new(
        sys,
        Sra1,
        EnsembleConfig::new(PILOT_PATHS, 0.0, &pilot_grid, s.dt)?.seed(s.seed ^ 0x9e37),
    )
    .initial_state(x0)
    .run()?;
    let [rd, rv] = ranges(pilot.stats())?;
    let config = EnsembleConfig::new(s.paths, 0.0, grid, s.dt)?
        .seed(s.seed)
        .batch_size(BATCH)?
        .histogram(DELTA, rd.0, rd.1, BINS)?
        .histogram(DELTA_DOT, rv.0, rv.1, BINS)?;
    let progress = Progress::new(label, s.paths);
    let update = |d: u64, t: u64| progress.update(d, t);
    let square = |k: usize| {
        move |t: f64, x: &State<N>| {
            let mut o = [0.0; 16];
            sys.observe(t, x, &mut o[..S::OBSERVABLES.len()]);
            o[k] * o[k]
        }
    };
    let result = Ensemble::new(sys, Sra1, config)
        .initial_state(x0)
        .observable("delta_sq", square(DELTA))
        .observable("delta_dot_sq", square(DELTA_DOT))
        .progress(&update)
        .run()?;
    let wall = progress.finish();
    let pdf = pdfs(result.stats(), T_PDF)?;
    Ok(Run {
        label: label.to_string(),
        stats: result.into_stats(),
        pdf,
        wall,
    })
}

/// Per-path values of one observable on a grid, from independent single-path solves.
struct PathValues {
    label: String,
    grid: Vec<f64>,
    /// `values[path][time]`: δ.
    values: Vec<Vec<f64>>,
    wall: f64,
}

impl PathValues {
    fn column(&self, i: usize) -> Vec<f64> {
        self.values.iter().map(|v| v[i]).collect()
    }
    fn std_at(&self, t: f64) -> Result<(f64, f64), Error> {
        let c = self.column(index_of(&self.grid, t)?);
        Ok((mean_std(&c).1, std_error(&c)))
    }
    /// (t, std δ, its SE) at every grid time.
    fn std_series(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (sd, se) = (0..self.grid.len())
            .map(|i| {
                let c = self.column(i);
                (mean_std(&c).1, std_error(&c))
            })
            .unzip();
        (self.grid.clone(), sd, se)
    }
}

/// The literal Eqs. 3.21–3.22 at drive step `step`: every path draws its own drive
/// (`ξ1(t_i) ~ N(0, r1)` per step, from the path's stream), then is solved by SRA1 with
/// steps `min(dt, step)` landing on every drive step; paths are split over two threads.
fn run_literal(step: f64, grid: &[f64], s: &Settings) -> Result<PathValues, Error> {
    let values = &s.values;
    let speed = presets::chapter3_speed(1.0)?;
    // Eqs. 3.21–3.22 use r1 as the variance of each step's sample.
    let per_step = WhiteNoise::from_intensity(presets::CH3_SPEED_VARIANCE)?;
    let load = presets::chapter3_load_noise_with(values)?;
    let base = presets::chapter3_with(values, 1.0)?.with_noise(load);
    let x0 = base.inner().rest_state();
    let solver = SdeSolver::new(Sra1, s.dt.min(step))?;
    let label = format!("literal Δt={step:e}");
    let progress = Progress::new(&label, s.paths);
    let done = std::sync::atomic::AtomicU64::new(0);
    let one = |i: u64| -> Result<Vec<f64>, Error> {
        let mut rng = geardyn::ensemble::path_rng(s.seed, i);
        let drive =
            LiteralStochasticSpeed::generate(speed.clone(), per_step, step, HORIZON, &mut rng)?;
        let sys = base.clone().map(|b| b.with_drive(drive));
        let xs = solver.solve_to_grid(&sys, x0, grid, &mut rng)?;
        let mut o = [0.0; 4];
        let d = grid
            .iter()
            .zip(&xs)
            .map(|(&t, x)| {
                sys.observe(t, x, &mut o);
                o[DELTA]
            })
            .collect();
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress.update(n, s.paths);
        Ok(d)
    };
    let threads = 2u64;
    let chunks: Vec<Result<Vec<Vec<f64>>, String>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let one = &one;
                scope.spawn(move || {
                    (0..s.paths)
                        .filter(|i| i % threads == k)
                        .map(|i| one(i).map_err(|e| e.to_string()))
                        .collect::<Result<Vec<_>, String>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("worker panicked".into())))
            .collect()
    });
    let chunks = chunks.into_iter().collect::<Result<Vec<_>, String>>()?;
    // Back in path order: thread k holds paths k, k + threads, …
    let mut values = Vec::with_capacity(s.paths as usize);
    for i in 0..s.paths as usize {
        values.push(chunks[i % threads as usize][i / threads as usize].clone());
    }
    Ok(PathValues {
        label,
        grid: grid.to_vec(),
        values,
        wall: progress.finish(),
    })
}

/// Histogram density of `x` on `[lo, hi)` with [`BINS`] bins: (edges, densities).
fn histogram(x: &[f64], lo: f64, hi: f64) -> Pdf {
    let w = (hi - lo) / BINS as f64;
    let mut counts = vec![0u64; BINS];
    for &v in x {
        let b = ((v - lo) / w).floor();
        if b >= 0.0 && (b as usize) < BINS {
            counts[b as usize] += 1;
        }
    }
    let edges = (0..=BINS).map(|j| lo + j as f64 * w).collect();
    let n = x.len() as f64;
    (edges, counts.iter().map(|&c| c as f64 / (n * w)).collect())
}

fn fmt_e(v: f64) -> String {
    format!("{v:.4e}")
}

/// `value ± error` in exponent form with the exponent of `value`.
fn e_with_error(value: f64, error: f64) -> String {
    if !(value != 0.0 && value.is_finite()) {
        return format!("{value:e} ± {error:e}");
    }
    let p = value.abs().log10().floor() as i32;
    let scale = 10f64.powi(p);
    format!("({}) e{p}", with_error(value / scale, error / scale))
}

fn print_table(out: &mut Output, name: &str, title: &str, table: String) -> Result<(), Error> {
    println!("\n## {title}\n\n{table}");
    out.write(name, &format!("# {title}\n\n{table}"))?;
    Ok(())
}

fn main() -> Result<(), Error> {
    let start = Instant::now();
    let cli = Cli::parse(
        USAGE,
        &[
            "--paths",
            "--table-paths",
            "--literal-paths",
            "--dt",
            "--seed",
            "--out",
            "--values",
        ],
        &["--full"],
    );
    let full = cli.has("--full");
    let v: String = cli.get("--values", "identified".to_string());
    cli.require(
        v == "identified" || v == "by-eye",
        "--values takes identified or by-eye",
    );
    let values = if v == "by-eye" {
        presets::Chapter3Values::BY_EYE
    } else {
        presets::Chapter3Values::IDENTIFIED
    };
    let values = &values;
    let mut comparison = Comparison::new();
    let paths: u64 = cli.get("--paths", if full { 20_000 } else { 2000 });
    let table_paths: u64 = cli.get("--table-paths", if full { 10_000 } else { 1000 });
    let literal_paths: u64 = cli.get("--literal-paths", if full { 10_000 } else { 500 });
    let dt: f64 = cli.get("--dt", 1.0e-5);
    let seed: u64 = cli.get("--seed", 3_2024);
    let out_dir: PathBuf = cli.get("--out", PathBuf::from("target/geardyn-output/chapter3"));
    cli.require(
        paths >= 2 && table_paths >= 2 && literal_paths >= 2,
        "need at least 2 paths",
    );
    cli.require(dt > 0.0 && dt <= MAX_DT, "--dt must be in (0, 4e-5]");
    let mut out = Output::new(&out_dir)?;
    println!(
        "Chapter 3: seed {seed}, SRA1 step {dt:e} s, {paths} paths per configuration, \
         {table_paths} per Table 3.4 cell, {literal_paths} per literal-form step{}",
        if full { " (--full)" } else { "" }
    );
    println!(
        "noise: r1 = {} (rad/s)², r2 = {} (N m)², per-sample variances held over {:e} s: \
         intensities {:e} rad²/s and {:e} (N m)² s",
        presets::CH3_SPEED_VARIANCE,
        presets::CH3_LOAD_VARIANCE,
        values.noise_hold_time,
        presets::CH3_SPEED_VARIANCE * values.noise_hold_time,
        presets::CH3_LOAD_VARIANCE * values.noise_hold_time
    );
    let coarse = grid(HORIZON, false);
    let coarse_pdf = grid(T_PDF, false);
    let fine = grid(HORIZON, true);

    // -----------------------------------------------------------------------------------
    // Step check: std δ(0.2 s) of the stochastic-speed pair at 2 dt, dt, dt/2.
    // -----------------------------------------------------------------------------------
    let check_paths = 400u64.min(paths.max(2));
    let stochastic = presets::chapter3_stochastic_speed_with(values)?;
    let mut check_rows = Vec::new();
    for h in [2.0 * dt, dt, 0.5 * dt] {
        let t = Instant::now();
        let r = Ensemble::new(
            &stochastic,
            Sra1,
            EnsembleConfig::new(check_paths, 0.0, &[0.1, T_PDF], h)?.seed(seed ^ 0x51),
        )
        .initial_state(stochastic.inner().rest_state())
        .run()?;
        let m = r.stats().moments(DELTA, 1);
        check_rows.push(vec![
            format!("{h:e}"),
            e_with_error(m.mean(), m.standard_error()),
            e_with_error(m.std(), se_std(m.std(), m.count())),
            format!("{:.1}", t.elapsed().as_secs_f64()),
        ]);
    }
    print_table(
        &mut out,
        "step_check.md",
        &format!("Step check: stochastic speed (consistent form), δ at 0.2 s, {check_paths} paths"),
        markdown_table(
            &["step (s)", "mean δ (m)", "std δ (m)", "wall (s)"],
            &check_rows,
        ),
    )?;

    // -----------------------------------------------------------------------------------
    // §3.3.1, Fig. 3.2: the deterministic model in two formulations.
    // -----------------------------------------------------------------------------------
    let det = presets::chapter3_with(values, 1.0)?;
    let det_y = geardyn::system::StochasticSpeedPair::new(det.clone(), WhiteNoise::none());
    let vgrid: Vec<f64> = (0..=8000).map(|i| i as f64 * 5.0e-5).collect();
    let a = Rk4::new(dt)?.solve_to_grid(&det, det.rest_state(), &vgrid)?;
    let b = Rk4::new(dt)?.solve_to_grid(&det_y, det_y.rest_state(), &vgrid)?;
    let a2 = Rk4::new(0.5 * dt)?.solve_to_grid(&det, det.rest_state(), &vgrid)?;
    let b2 = Rk4::new(0.1 * dt)?.solve_to_grid(&det_y, det_y.rest_state(), &vgrid)?;
    let c = DormandPrince::new(
        &det,
        0.0,
        det.rest_state(),
        HORIZON,
        DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-16)?),
    )?
    .solve_to_grid(&vgrid)?;
    let delta_of = |sys: &dyn Fn(f64, &[f64]) -> f64, xs: &[Vec<f64>]| -> Vec<f64> {
        vgrid.iter().zip(xs).map(|(&t, x)| sys(t, x)).collect()
    };
    let obs2 = |t: f64, x: &[f64]| {
        let mut o = [0.0; 4];
        det.observe(t, &State::<2>::new(x[0], x[1]), &mut o);
        o[DELTA]
    };
    let obs3 = |t: f64, x: &[f64]| {
        let mut o = [0.0; 4];
        det_y.observe(t, &State::<3>::new(x[0], x[1], x[2]), &mut o);
        o[DELTA]
    };
    let to_vec2 = |v: &[State<2>]| v.iter().map(|x| vec![x[0], x[1]]).collect::<Vec<_>>();
    let to_vec3 = |v: &[State<3>]| v.iter().map(|x| vec![x[0], x[1], x[2]]).collect::<Vec<_>>();
    let da = delta_of(&obs2, &to_vec2(&a));
    let db = delta_of(&obs3, &to_vec3(&b));
    let dc = delta_of(&obs2, &to_vec2(&c));
    let da2 = delta_of(&obs2, &to_vec2(&a2));
    let db2 = delta_of(&obs3, &to_vec3(&b2));
    let max_abs = da.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = |p: &[f64], q: &[f64]| {
        p.iter()
            .zip(q)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let (d_ab, d_ac) = (diff(&da, &db), diff(&da, &dc));
    let (d_aa2, d_cb2) = (diff(&da, &da2), diff(&dc, &db2));
    print_table(
        &mut out,
        "fig3_2_validation.md",
        "Fig. 3.2: deterministic speed and load (λ1 = 1), δ over [0, 0.4] s",
        markdown_table(
            &["comparison", "max abs Δδ (m)", "relative to max abs δ"],
            &[
                vec![
                    format!("(θg, θ̇g) RK4 {dt:e} vs (θp, θg, y) RK4 {dt:e}"),
                    fmt_e(d_ab),
                    fmt_e(d_ab / max_abs),
                ],
                vec![
                    format!("(θg, θ̇g) RK4 {dt:e} vs Dormand–Prince rtol 1e-10"),
                    fmt_e(d_ac),
                    fmt_e(d_ac / max_abs),
                ],
                vec![
                    format!("(θg, θ̇g) RK4 {dt:e} vs RK4 {:e} (step halving)", 0.5 * dt),
                    fmt_e(d_aa2),
                    fmt_e(d_aa2 / max_abs),
                ],
                vec![
                    format!("Dormand–Prince vs (θp, θg, y) RK4 {:.0e}", 0.1 * dt),
                    fmt_e(d_cb2),
                    fmt_e(d_cb2 / max_abs),
                ],
            ],
        ),
    )?;
    // The deterministic response for each λ1: mesh frequency against the δ mode.
    let geometry = presets::chapter3_geometry_with(values)?;
    let inp = geometry.inputs();
    let mode = |k: f64| (k * inp.base_radius_gear * det.lever().value() / inp.inertia_gear).sqrt();
    let (w_single, w_double) = (
        mode(presets::STIFFNESS_SINGLE),
        mode(presets::STIFFNESS_DOUBLE),
    );
    let teeth = 2.0 * std::f64::consts::PI / geometry.mesh_angle();
    let mut rows = Vec::new();
    for &l in &LAMBDAS {
        let sys = presets::chapter3_with(values, l)?;
        let xs = Rk4::new(dt)?.solve_to_grid(&sys, sys.rest_state(), &vgrid)?;
        let mut o = [0.0; 4];
        let (mut amp, mut gap, mut n) = (0.0f64, 0usize, 0usize);
        for (&t, x) in vgrid.iter().zip(&xs) {
            if t >= 0.1 {
                sys.observe(t, x, &mut o);
                amp = amp.max(o[DELTA].abs());
                gap += usize::from(o[DELTA].abs() <= sys.backlash().half_gap());
                n += 1;
            }
        }
        let mesh = teeth * presets::CH3_MEAN_SPEED * l;
        rows.push(vec![
            format!("{l}"),
            format!("{:.0} ± {:.0}", mesh, 0.125 * mesh),
            format!("{:.2}", mesh / (w_single + w_double)),
            fmt_e(amp),
            format!("{:.1} %", 100.0 * gap as f64 / n as f64),
        ]);
    }
    print_table(
        &mut out,
        "deterministic_response.md",
        &format!(
            "Deterministic speed and load, [0.1, 0.4] s: mesh frequency against the δ mode \
             (ω = {w_single:.0}–{w_double:.0} rad/s on the two stiffness levels)"
        ),
        markdown_table(
            &[
                "λ1",
                "mesh frequency (rad/s)",
                "÷ (ω_single + ω_double)",
                "max abs δ (m)",
                "time in the gap",
            ],
            &rows,
        ),
    )?;
    let ms: Vec<f64> = vgrid.iter().map(|t| t * 1e3).collect();
    out.csv(
        "fig3_2_validation.csv",
        &["t_s", "delta_theta_g_m", "delta_y_form_m", "delta_dopri_m"],
        &[&vgrid, &da, &db, &dc],
    )?;
    line_figure(
        &out.path("fig3_2_validation.svg"),
        "Fig. 3.2: δ, deterministic speed and load (λ1 = 1)",
        "t (ms)",
        "δ (m)",
        &[
            Series::line("(θg, θ̇g), RK4", &ms, &da, 0),
            Series::line("(θp, θg, y), RK4", &ms, &db, 1).styled(Style::Dashed),
            Series::line("Dormand–Prince", &ms, &dc, 2).styled(Style::Dashed),
        ],
        false,
    )?;

    // -----------------------------------------------------------------------------------
    // §3.3.2: deterministic speed, stochastic load.
    // -----------------------------------------------------------------------------------
    let settings = Settings {
        paths,
        dt,
        seed,
        values: *values,
    };
    // Figs. 3.3–3.4: two realisations at λ1 = 1, every 50 µs.
    let noisy1 =
        presets::chapter3_with(values, 1.0)?.with_noise(presets::chapter3_load_noise_with(values)?);
    let solver = SdeSolver::new(Sra1, dt)?;
    let mut speeds = Vec::new();
    let mut deltas = Vec::new();
    for i in 0..2u64 {
        let mut rng = geardyn::ensemble::path_rng(seed, i);
        let xs = solver.solve_to_grid(&noisy1, noisy1.inner().rest_state(), &vgrid, &mut rng)?;
        let mut o = [0.0; 4];
        let (mut v, mut d) = (Vec::new(), Vec::new());
        for (&t, x) in vgrid.iter().zip(&xs) {
            noisy1.observe(t, x, &mut o);
            v.push(o[GEAR_SPEED]);
            d.push(o[DELTA]);
        }
        speeds.push(v);
        deltas.push(d);
    }
    out.csv(
        "fig3_3_gear_speed.csv",
        &["t_s", "theta_g_dot_path0_rad_s", "theta_g_dot_path1_rad_s"],
        &[&vgrid, &speeds[0], &speeds[1]],
    )?;
    line_figure(
        &out.path("fig3_3_gear_speed.svg"),
        "Fig. 3.3: θ̇g, two realisations (λ1 = 1)",
        "t (ms)",
        "θ̇g (rad/s)",
        &[
            Series::line("realisation 1", &ms, &speeds[0], 0),
            Series::line("realisation 2", &ms, &speeds[1], 1).styled(Style::Dashed),
        ],
        false,
    )?;
    out.csv(
        "fig3_4_delta.csv",
        &["t_s", "delta_path0_m", "delta_path1_m"],
        &[&vgrid, &deltas[0], &deltas[1]],
    )?;
    line_figure(
        &out.path("fig3_4_delta.svg"),
        "Fig. 3.4: δ, two realisations (λ1 = 1)",
        "t (ms)",
        "δ (m)",
        &[
            Series::line("realisation 1", &ms, &deltas[0], 0),
            Series::line("realisation 2", &ms, &deltas[1], 1).styled(Style::Dashed),
        ],
        false,
    )?;

    // Fig. 3.5: PDFs of δ̇ at 0.2 s for the five λ1.
    let mut lambda_runs = Vec::new();
    for &l in &LAMBDAS {
        let sys = presets::chapter3_with(values, l)?
            .with_noise(presets::chapter3_load_noise_with(values)?);
        let g = if l == 1.0 { &fine } else { &coarse_pdf };
        lambda_runs.push(run_system(
            &format!("λ1={l}"),
            &sys,
            sys.inner().rest_state(),
            g,
            &settings,
        )?);
    }
    let mut rows = Vec::new();
    let mut pdf_series = Vec::new();
    for (j, (r, &l)) in lambda_runs.iter().zip(&LAMBDAS).enumerate() {
        let (sv, sve) = r.std_at(DELTA_DOT, T_PDF)?;
        let (sd, sde) = r.std_at(DELTA, T_PDF)?;
        rows.push(vec![
            format!("{l}"),
            e_with_error(sv, sve),
            e_with_error(sd, sde),
            fmt_e(THESIS_STD_DELTA_DOT[j]),
        ]);
        comparison.push(
            format!("Fig. 3.5 std at 0.2 s (m, read as delta), lambda1 = {l}"),
            THESIS_STD_DELTA_DOT[j],
            sd,
            sde,
            Tolerance::Relative(0.3),
        )?;
        let (edges, dens) = &r.pdf[1];
        let centres: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        out.csv(
            &format!("fig3_5_pdf_delta_dot_lambda{l}.csv"),
            &["delta_dot_m_s", "density_s_m"],
            &[&centres, dens],
        )?;
        pdf_series.push(Series::steps(&format!("λ1 = {l}"), edges, dens, j));
    }
    print_table(
        &mut out,
        "fig3_5_std.md",
        &format!("Fig. 3.5: std at 0.2 s, deterministic speed, {paths} paths each"),
        markdown_table(&["λ1", "std δ̇ (m/s)", "std δ (m)", "thesis std δ̇"], &rows),
    )?;
    line_figure(
        &out.path("fig3_5_pdf_delta_dot.svg"),
        "Fig. 3.5: PDFs of δ̇ at 0.2 s",
        "δ̇ (m/s)",
        "PDF (s/m)",
        &pdf_series,
        true,
    )?;

    // -----------------------------------------------------------------------------------
    // §3.3.3: stochastic speed, consistent and literal forms.
    // -----------------------------------------------------------------------------------
    let consistent = run_system(
        "consistent",
        &stochastic,
        stochastic.inner().rest_state(),
        &fine,
        &settings,
    )?;
    let lit_settings = Settings {
        paths: literal_paths,
        dt,
        seed,
        values: *values,
    };
    let mut literal = Vec::new();
    for &step in &LITERAL_STEPS {
        literal.push(run_literal(step, &coarse, &lit_settings)?);
    }
    // The literal form's step dependence with the speed noise alone (no load noise), at
    // 15 ms, beside the consistent form at two steps.
    let t_iso = 0.015;
    let mut iso_rows = Vec::new();
    let speed_only = geardyn::system::StochasticSpeedPair::new(
        presets::chapter3_with(values, 1.0)?,
        presets::chapter3_speed_noise_with(values)?,
    );
    for h in [dt, 0.5 * dt] {
        let r = Ensemble::new(
            &speed_only,
            Sra1,
            EnsembleConfig::new(literal_paths, 0.0, &[t_iso], h)?
                .seed(seed)
                .save(SavePaths::All),
        )
        .initial_state(speed_only.rest_state())
        .run()?;
        let mut o = [0.0; 4];
        let d: Vec<f64> = r
            .saved()
            .iter()
            .map(|p| {
                speed_only.observe(t_iso, &p.states[0], &mut o);
                o[DELTA]
            })
            .collect();
        iso_rows.push(vec![
            format!("consistent, SRA1 step {h:e}"),
            e_with_error(mean_std(&d).1, std_error(&d)),
        ]);
    }
    let per_step = WhiteNoise::from_intensity(presets::CH3_SPEED_VARIANCE)?;
    for &step in &LITERAL_STEPS {
        let rk4 = Rk4::new(step.min(dt))?;
        let base = presets::chapter3_with(values, 1.0)?;
        let mut d = Vec::new();
        for i in 0..literal_paths {
            let mut rng = geardyn::ensemble::path_rng(seed, i);
            let drive = LiteralStochasticSpeed::generate(
                presets::chapter3_speed(1.0)?,
                per_step,
                step,
                t_iso,
                &mut rng,
            )?;
            let sys = base.clone().with_drive(drive);
            let x = rk4.solve_to_grid(&sys, sys.rest_state(), &[0.0, t_iso])?[1];
            let mut o = [0.0; 4];
            sys.observe(t_iso, &x, &mut o);
            d.push(o[DELTA]);
        }
        iso_rows.push(vec![
            format!("literal, Δt = {step:e} (RK4 {:e})", step.min(dt)),
            e_with_error(mean_std(&d).1, std_error(&d)),
        ]);
    }
    print_table(
        &mut out,
        "literal_step_dependence.md",
        &format!(
            "Speed noise alone (no load noise): std δ at 15 ms, {literal_paths} paths per row"
        ),
        markdown_table(&["form", "std δ (m)"], &iso_rows),
    )?;

    let det_run = &lambda_runs[2];
    let (sd_det, sd_det_e) = det_run.std_at(DELTA, T_PDF)?;
    {
        let (sd_st, sd_st_e) = consistent.std_at(DELTA, T_PDF)?;
        let ratio = sd_st / sd_det;
        let ratio_se = ratio * ((sd_st_e / sd_st).powi(2) + (sd_det_e / sd_det).powi(2)).sqrt();
        comparison.push(
            "std delta at 0.2 s, stochastic / deterministic speed (Fig. 3.7: about 2)",
            2.0,
            ratio,
            ratio_se,
            Tolerance::Report,
        )?;
    }
    let mut rows = Vec::new();
    let mut fig6 = Vec::new();
    let mut fig7 = Vec::new();
    // (name, paths, std δ(0.2 s) ± SE, PDF, std δ series (t, std), wall)
    // (t, std δ, its SE)
    type Series3 = (Vec<f64>, Vec<f64>, Vec<f64>);
    type Row = (String, u64, (f64, f64), Pdf, Series3, f64);
    let coarse_series = |r: &Run| -> Series3 {
        let g = r.stats.grid();
        let idx: Vec<usize> = (0..g.len())
            .filter(|&i| ((g[i] / TICK).round() as u64).is_multiple_of(100))
            .collect();
        let (sd, se): (Vec<f64>, Vec<f64>) =
            idx.iter().map(|&i| r.std_with_error(DELTA, i)).unzip();
        (idx.iter().map(|&i| g[i]).collect(), sd, se)
    };
    let mut all: Vec<Row> = Vec::new();
    for (r, name) in [
        (det_run, "deterministic speed"),
        (&consistent, "stochastic, consistent"),
    ] {
        all.push((
            name.to_string(),
            r.stats.paths(),
            r.std_at(DELTA, T_PDF)?,
            r.pdf[0].clone(),
            coarse_series(r),
            r.wall,
        ));
    }
    // The literal form's PDFs share the consistent form's histogram range.
    let (lo, hi) = {
        let e = &consistent.pdf[0].0;
        (e[0], e[e.len() - 1])
    };
    for r in &literal {
        let i = index_of(&r.grid, T_PDF)?;
        all.push((
            r.label.clone(),
            r.values.len() as u64,
            r.std_at(T_PDF)?,
            histogram(&r.column(i), lo, hi),
            r.std_series(),
            r.wall,
        ));
    }
    for (j, (name, n, (s, se), (edges, dens), (t, sdv, _), wall)) in all.iter().enumerate() {
        let ratio = s / sd_det;
        let ratio_se = ratio * ((se / s).powi(2) + (sd_det_e / sd_det).powi(2)).sqrt();
        rows.push(vec![
            name.to_string(),
            format!("{n}"),
            e_with_error(*s, *se),
            with_error(ratio, ratio_se),
            format!("{wall:.1}"),
        ]);
        let centres: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let stem = name
            .replace("Δt=", "dt_")
            .replace(", ", "_")
            .replace(' ', "_");
        out.csv(
            &format!("fig3_6_pdf_delta_{stem}.csv"),
            &["delta_m", "density_1_m"],
            &[&centres, dens],
        )?;
        fig6.push(Series::steps(name, edges, dens, j));
        out.csv(
            &format!("fig3_7_std_delta_{stem}.csv"),
            &["t_s", "std_delta_m"],
            &[t, sdv],
        )?;
        let tms: Vec<f64> = t.iter().map(|t| t * 1e3).collect();
        fig7.push(Series::line(name, &tms, sdv, j));
    }
    // std δ at a few times: where the literal form's dependence on Δt shows.
    const TIMES: [f64; 6] = [0.01, 0.05, 0.1, 0.2, 0.3, 0.4];
    let mut time_rows = Vec::new();
    for (name, _, _, _, (t, sdv, se), _) in &all {
        let mut r = vec![name.clone()];
        for &tt in &TIMES {
            let i = index_of(t, tt)?;
            r.push(e_with_error(sdv[i], se[i]));
        }
        time_rows.push(r);
    }
    print_table(
        &mut out,
        "fig3_7_std_over_time.md",
        "Fig. 3.7: std δ (m) at six times",
        markdown_table(
            &[
                "driving speed",
                "0.01 s",
                "0.05 s",
                "0.1 s",
                "0.2 s",
                "0.3 s",
                "0.4 s",
            ],
            &time_rows,
        ),
    )?;
    print_table(
        &mut out,
        "fig3_6_std.md",
        "Figs. 3.6–3.7: std δ at 0.2 s (λ1 = 1; thesis: stochastic ≈ 2× deterministic)",
        markdown_table(
            &[
                "driving speed",
                "paths",
                "std δ (m)",
                "÷ deterministic",
                "wall (s)",
            ],
            &rows,
        ),
    )?;
    line_figure(
        &out.path("fig3_6_pdf_delta.svg"),
        "Fig. 3.6: PDFs of δ at 0.2 s",
        "δ (m)",
        "PDF (1/m)",
        &fig6,
        true,
    )?;
    line_figure(
        &out.path("fig3_7_std_delta.svg"),
        "Fig. 3.7: std δ over time",
        "t (ms)",
        "std δ (m)",
        &fig7,
        true,
    )?;

    // -----------------------------------------------------------------------------------
    // §3.3.4: Table 3.4, κ1, κ2, Figs. 3.8–3.10.
    // -----------------------------------------------------------------------------------
    // Each cell keeps δ(0.2 s) of every path; all cells share the seed (common random
    // numbers), so κ's error is estimated by a delete-a-group jackknife over 10 groups.
    let mut cells: Vec<Vec<Vec<f64>>> = Vec::new(); // [η2][η1] → δ per path
    let t_cells = Instant::now();
    for &e2 in &ETAS {
        let mut row = Vec::new();
        for &e1 in &ETAS {
            let sys = presets::chapter3_sensitivity_with(values, e1, e2)?;
            let label = format!("η1={:.2}% η2={:.2}%", 100.0 * e1, 100.0 * e2);
            let progress = Progress::new(&label, table_paths);
            let update = |d: u64, t: u64| progress.update(d, t);
            let r = Ensemble::new(
                &sys,
                Sra1,
                EnsembleConfig::new(table_paths, 0.0, &[0.5 * T_PDF, T_PDF], dt)?
                    .seed(seed)
                    .batch_size(BATCH)?
                    .save(SavePaths::All),
            )
            .initial_state(sys.inner().rest_state())
            .progress(&update)
            .run()?;
            progress.finish();
            let mut o = [0.0; 4];
            let d: Vec<f64> = r
                .saved()
                .iter()
                .map(|p| {
                    sys.observe(T_PDF, &p.states[1], &mut o);
                    o[DELTA]
                })
                .collect();
            row.push(d);
        }
        cells.push(row);
    }
    let wall_cells = t_cells.elapsed().as_secs_f64();
    let table_of = |keep: &dyn Fn(usize) -> bool| -> Vec<[f64; 3]> {
        cells
            .iter()
            .map(|row| {
                let mut r = [0.0; 3];
                for (j, d) in row.iter().enumerate() {
                    let x: Vec<f64> = d
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| keep(*i))
                        .map(|(_, v)| *v)
                        .collect();
                    r[j] = mean_std(&x).1;
                }
                r
            })
            .collect()
    };
    let ours = table_of(&|_| true);
    let k_ours = increase_rates(&ours)?;
    let groups = 10usize.min(table_paths as usize);
    let jack: Vec<(f64, f64)> = (0..groups)
        .map(|g| {
            let t = table_of(&|i| i % groups != g);
            let k = increase_rates(&t).expect("finite table");
            (k.kappa1, k.kappa2)
        })
        .collect();
    let jk_se = |f: &dyn Fn(&(f64, f64)) -> f64| {
        let m = jack.iter().map(f).sum::<f64>() / groups as f64;
        ((groups as f64 - 1.0) / groups as f64
            * jack.iter().map(|p| (f(p) - m).powi(2)).sum::<f64>())
        .sqrt()
    };
    let (k1_se, k2_se) = (jk_se(&|p| p.0), jk_se(&|p| p.1));
    let k_thesis = increase_rates(&THESIS_TABLE_3_4)?;
    comparison.push(
        "kappa1 (Eq. 3.30; the thesis's Table 3.4 gives 1.954)",
        k_thesis.kappa1,
        k_ours.kappa1,
        k1_se,
        Tolerance::Absolute(0.15),
    )?;
    comparison.push(
        "kappa2 (Eq. 3.31; the thesis's Table 3.4 gives 1.080)",
        k_thesis.kappa2,
        k_ours.kappa2,
        k2_se,
        Tolerance::Absolute(0.15),
    )?;
    let mut rows = Vec::new();
    for (i, &e2) in ETAS.iter().enumerate() {
        let mut r = vec![format!("{:.2} %", 100.0 * e2)];
        for j in 0..3 {
            let se = std_error(&cells[i][j]);
            comparison.push(
                format!(
                    "Table 3.4 std delta at 0.2 s (m), eta2 = {e2}, eta1 = {}",
                    ETAS[j]
                ),
                THESIS_TABLE_3_4[i][j],
                ours[i][j],
                se,
                Tolerance::Relative(0.3),
            )?;
            r.push(format!(
                "{} / {}",
                e_with_error(ours[i][j], se),
                fmt_e(THESIS_TABLE_3_4[i][j])
            ));
        }
        rows.push(r);
    }
    print_table(
        &mut out,
        "table3_4.md",
        &format!(
            "Table 3.4: std δ(0.2 s) in m, ours / thesis, {table_paths} paths per cell \
             (rows η2, columns η1)"
        ),
        markdown_table(&["η2 \\ η1", "0.5 %", "0.65 %", "0.8 %"], &rows),
    )?;
    print_table(
        &mut out,
        "kappa.md",
        "κ1, κ2 (Eqs. 3.30–3.31)",
        markdown_table(
            &["", "κ1 (η1, speed)", "κ2 (η2, load)"],
            &[
                vec![
                    format!("ours ({table_paths} paths per cell, jackknife SE)"),
                    with_error(k_ours.kappa1, k1_se),
                    with_error(k_ours.kappa2, k2_se),
                ],
                vec![
                    "Eqs. 3.30–3.31 on the thesis's Table 3.4".into(),
                    format!("{:.3}", k_thesis.kappa1),
                    format!("{:.3}", k_thesis.kappa2),
                ],
                vec![
                    "thesis text".into(),
                    format!("{}", THESIS_KAPPA.0),
                    format!("{}", THESIS_KAPPA.1),
                ],
                vec![
                    "linear response (std ∝ η along the dominant noise)".into(),
                    "≤ 1.3".into(),
                    "≤ 1.3".into(),
                ],
            ],
        ),
    )?;
    let eta_pct: Vec<f64> = ETAS.iter().map(|e| 100.0 * e).collect();
    let mut fig8 = Vec::new();
    let mut fig9 = Vec::new();
    let mut cols: Vec<Vec<f64>> = vec![eta_pct.clone()];
    let mut header = vec!["eta_percent".to_string()];
    for i in 0..3 {
        let along_eta1: Vec<f64> = (0..3).map(|j| ours[i][j]).collect();
        let along_eta2: Vec<f64> = (0..3).map(|j| ours[j][i]).collect();
        let thesis1: Vec<f64> = (0..3).map(|j| THESIS_TABLE_3_4[i][j]).collect();
        let thesis2: Vec<f64> = (0..3).map(|j| THESIS_TABLE_3_4[j][i]).collect();
        fig8.push(Series::line(
            &format!("η2 = {:.2} %", eta_pct[i]),
            &eta_pct,
            &along_eta1,
            i,
        ));
        fig8.push(
            Series::line(
                &format!("thesis, η2 = {:.2} %", eta_pct[i]),
                &eta_pct,
                &thesis1,
                i,
            )
            .styled(Style::Dashed),
        );
        fig9.push(Series::line(
            &format!("η1 = {:.2} %", eta_pct[i]),
            &eta_pct,
            &along_eta2,
            i,
        ));
        fig9.push(
            Series::line(
                &format!("thesis, η1 = {:.2} %", eta_pct[i]),
                &eta_pct,
                &thesis2,
                i,
            )
            .styled(Style::Dashed),
        );
        header.push(format!("std_delta_eta2_{}_m", eta_pct[i]));
        cols.push(along_eta1);
        header.push(format!("thesis_std_delta_eta2_{}_m", eta_pct[i]));
        cols.push(thesis1);
    }
    let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
    let hdr: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    out.csv("fig3_8_std_vs_eta1.csv", &hdr, &refs)?;
    let mut cols9: Vec<Vec<f64>> = vec![eta_pct.clone()];
    let mut header9 = vec!["eta_percent".to_string()];
    for i in 0..3 {
        cols9.push((0..3).map(|j| ours[j][i]).collect());
        header9.push(format!("std_delta_eta1_{}_m", eta_pct[i]));
        cols9.push((0..3).map(|j| THESIS_TABLE_3_4[j][i]).collect());
        header9.push(format!("thesis_std_delta_eta1_{}_m", eta_pct[i]));
    }
    let refs9: Vec<&[f64]> = cols9.iter().map(|c| c.as_slice()).collect();
    let hdr9: Vec<&str> = header9.iter().map(|s| s.as_str()).collect();
    out.csv("fig3_9_std_vs_eta2.csv", &hdr9, &refs9)?;
    line_figure(
        &out.path("fig3_8_std_vs_eta1.svg"),
        "Fig. 3.8: std δ(0.2 s) against η1",
        "η1 (%)",
        "std δ (m)",
        &fig8,
        true,
    )?;
    line_figure(
        &out.path("fig3_9_std_vs_eta2.svg"),
        "Fig. 3.9: std δ(0.2 s) against η2",
        "η2 (%)",
        "std δ (m)",
        &fig9,
        true,
    )?;

    // Fig. 3.10: phase diagram of the mean response on [0.38, 0.4] s.
    let g = consistent.stats.grid();
    let w: Vec<usize> = (0..g.len())
        .filter(|&i| g[i] >= WINDOW.0 as f64 * TICK - 0.5 * TICK)
        .collect();
    let t_w: Vec<f64> = w.iter().map(|&i| g[i]).collect();
    let mean = |r: &Run, k: usize| -> Vec<f64> {
        w.iter().map(|&i| r.stats.moments(k, i).mean()).collect()
    };
    let (md, mv) = (mean(&consistent, DELTA), mean(&consistent, DELTA_DOT));
    let (dd, dv) = (mean(det_run, DELTA), mean(det_run, DELTA_DOT));
    let se_of = |r: &Run, k: usize| -> Vec<f64> {
        w.iter()
            .map(|&i| r.stats.moments(k, i).standard_error())
            .collect()
    };
    let (sd_se, sv_se) = (se_of(&consistent, DELTA), se_of(&consistent, DELTA_DOT));
    let (dd_se, dv_se) = (se_of(det_run, DELTA), se_of(det_run, DELTA_DOT));
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(*x));
    print_table(
        &mut out,
        "fig3_10_phase_mean.md",
        "Fig. 3.10: the mean response on [0.38, 0.4] s, largest standard error of the means",
        markdown_table(
            &[
                "driving speed",
                "paths",
                "max SE of E δ (m)",
                "max SE of E δ̇ (m/s)",
            ],
            &[
                vec![
                    "stochastic, consistent".into(),
                    format!("{}", consistent.stats.paths()),
                    fmt_e(max(&sd_se)),
                    fmt_e(max(&sv_se)),
                ],
                vec![
                    "deterministic speed".into(),
                    format!("{}", det_run.stats.paths()),
                    fmt_e(max(&dd_se)),
                    fmt_e(max(&dv_se)),
                ],
            ],
        ),
    )?;
    out.csv(
        "fig3_10_phase_mean.csv",
        &[
            "t_s",
            "mean_delta_stochastic_m",
            "mean_delta_dot_stochastic_m_s",
            "mean_delta_deterministic_m",
            "mean_delta_dot_deterministic_m_s",
            "se_mean_delta_stochastic_m",
            "se_mean_delta_dot_stochastic_m_s",
            "se_mean_delta_deterministic_m",
            "se_mean_delta_dot_deterministic_m_s",
        ],
        &[&t_w, &md, &mv, &dd, &dv, &sd_se, &sv_se, &dd_se, &dv_se],
    )?;
    line_figure(
        &out.path("fig3_10_phase_mean.svg"),
        "Fig. 3.10: mean δ̇ against mean δ, 0.38–0.4 s",
        "E δ (m)",
        "E δ̇ (m/s)",
        &[
            Series::line("stochastic speed (consistent)", &md, &mv, 0),
            Series::line("deterministic speed", &dd, &dv, 1).styled(Style::Dashed),
        ],
        false,
    )?;

    let wall = start.elapsed().as_secs_f64();
    let mut timing = vec![
        vec![
            "Table 3.4 (9 cells)".to_string(),
            format!("{wall_cells:.1}"),
        ],
        vec!["total".to_string(), format!("{wall:.1}")],
    ];
    for r in lambda_runs.iter().chain([&consistent]) {
        timing.insert(0, vec![r.label.clone(), format!("{:.1}", r.wall)]);
    }
    for r in &literal {
        timing.insert(0, vec![r.label.clone(), format!("{:.1}", r.wall)]);
    }
    print_table(
        &mut out,
        "timing.md",
        "Wall time",
        markdown_table(&["run", "wall (s)"], &timing),
    )?;
    println!("## Every number beside the thesis's (comparison.csv)\n\n{comparison}");
    out.write("comparison.csv", &comparison.to_csv())?;
    println!("seed {seed}");
    out.list();
    Ok(())
}
