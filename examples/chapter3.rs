//! Chapter 3 reproduced, figure by figure and table by table: the speed-driven pair of
//! Eq. 3.11 under deterministic (Eq. 3.24) and stochastic (Eq. 3.27) driving speed and the
//! stochastic load of Eq. 3.23.
//!
//! ```text
//! cargo run --release --example chapter3 [-- --full --paths N --table-paths N
//!     --literal-paths N --dt DT --seed S --out DIR --values identified|by-eye]
//! ```
//!
//! - §3.3.1 (Fig. 3.2): the deterministic model (no noise, λ1 = 1) in its two formulations,
//!   `(θg, θ̇g)` and `(θp, θg, y)`, against an adaptive Dormand–Prince reference.
//! - §3.3.2 (Figs. 3.3–3.5): λ1 ∈ {0.5, 0.75, 1, 1.25, 1.5}; two realisations of `θ̇g` and
//!   δ; PDFs of δ̇ at 0.2 s with their standard deviations (`studies::PdfEnsemble`).
//! - §3.3.3 (Figs. 3.6–3.7): the stochastic speed in the consistent form and in the literal
//!   Eqs. 3.21–3.22 at three steps Δt (a family ensemble: each path draws its own drive);
//!   PDFs of δ at 0.2 s and std δ over [0, 0.4] s.
//! - §3.3.4 (Table 3.4, Figs. 3.8–3.10): std δ(0.2 s) over η1 × η2, κ1 and κ2 with
//!   jackknife errors (`studies::SensitivityTable`), and the phase diagram of the mean
//!   response.
//!
//! Noise: `r1`, `r2` are read as per-sample variances held over 10⁻⁴ s
//! (`values::chapter3_speed_noise`, `docs/assumptions.md`). Scheme SRA1, step `--dt`
//! (default 10⁻⁵ s, at most 4×10⁻⁵ s; the run prints a step check, `studies::StepStudy`).
//!
//! Sizes: `--paths` (default 2000, `--full` 20 000) paths per configuration. The Table 3.4
//! cells (default 1000, `--full` 10 000) and the literal form's steps (default 500,
//! `--full` 10 000) have flags of their own, `--table-paths` and `--literal-paths`;
//! without them they scale with `--paths` (`Common::scaled`, base 2000). The thesis does
//! not state its sample sizes. `--help` lists the flags; `--out`, `--seed`, `--paths` and
//! `--full` mean the same in every example. Output under `target/geardyn-output/chapter3/`.

mod support;

use std::time::Instant;

use clap::Parser;
use geardyn::analysis::{increase_rates, MomentEstimate};
use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, Histogram, Moments};
use geardyn::excitation::FourierSeries;
use geardyn::excitation::{LiteralStochasticSpeed, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{DormandPrince, DormandPrinceOptions, Rk4, Tolerances};
use geardyn::mesh::SquareWave;
use geardyn::studies::{
    Comparison, PdfEnsemble, PdfRun, SensitivityResult, SensitivityTable, StepStudy, Tolerance,
};
use geardyn::system::{
    Family, LeverForm, LoadInput, SpeedDrivenPair, State, StochasticSpeedPair, System,
};
use geardyn_thesis::chapter3::readings::{self as ch3_readings, Case, Reading, ReadingTable};
use geardyn_thesis::chapter3::{self as ch3, ETAS, LAMBDAS, T_PDF};
use geardyn_thesis::values::{self, Chapter3Values};
use support::cli::{Common, Values};
use support::{line_figure, markdown_table, with_error, Error, Output, Progress, Series, Style};

/// Chapter 3: the speed-driven pair under deterministic and stochastic speed and load.
#[derive(Parser, Debug)]
#[command(name = "chapter3")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Paths per Table 3.4 cell, at least 2 [default: 1000, --full 10000, scaled by --paths]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    table_paths: Option<u64>,
    /// Paths per literal-form step, at least 2 [default: 500, --full 10000, scaled by --paths]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    literal_paths: Option<u64>,
    /// SRA1 step in s, at most 4e-5 (the output grid's finest spacing is 5e-5 s)
    #[arg(long, value_name = "DT", default_value_t = 1.0e-5, value_parser = step)]
    dt: f64,
    /// The values the thesis omits
    #[arg(long, value_enum, default_value_t)]
    values: Values,
    /// Run only the κ1 study: Table 3.4 under every reading of the stochastic speed
    /// (consistent, literal Eqs. 3.21–3.22, noise per accepted Dormand–Prince step)
    #[arg(long)]
    kappa_study: bool,
    /// With --kappa-study: also sweep the omitted values (tooth number, lever arm, damping
    /// ratio) under the consistent, literal and adaptive readings
    #[arg(long)]
    kappa_sweep: bool,
    /// With --kappa-study: only the literal Eqs. 3.21–3.22 with r1 read as the standard
    /// deviation, over the drive step Δt (5e-5, 3e-5, 2e-5, 1e-5 s)
    #[arg(long)]
    kappa_steps: bool,
    /// With --kappa-steps: the drive steps Δt in s, comma-separated [default: 5e-5,3e-5,2e-5,1e-5]
    #[arg(long, value_name = "DT,...", value_delimiter = ',', value_parser = support::cli::positive)]
    kappa_drive_steps: Vec<f64>,
    /// Paths per Table 3.4 cell in the κ1 study, at least 2
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = clap::value_parser!(u64).range(2..))]
    kappa_paths: u64,
}

/// A step in `(0, MAX_DT]`, for `value_parser`.
fn step(s: &str) -> Result<f64, String> {
    let v = support::cli::positive(s)?;
    if v <= MAX_DT {
        Ok(v)
    } else {
        Err(format!("{s} is above {MAX_DT:e}"))
    }
}

/// Table 3.4 (rows η2, columns η1, m) and the standard deviations of Fig. 3.5 as the
/// thesis prints them (`geardyn_thesis::chapter3`, shared with `calibrate`).
fn thesis_values() -> Result<([[f64; 3]; 3], [f64; 5]), Error> {
    let mut table = [[0.0; 3]; 3];
    for (row, printed) in table.iter_mut().zip(&ch3::TABLE_3_4) {
        for (v, p) in row.iter_mut().zip(printed) {
            *v = p.parse()?;
        }
    }
    let mut fig = [0.0; 5];
    for (v, p) in fig.iter_mut().zip(&ch3::FIG_3_5) {
        *v = p.parse()?;
    }
    Ok((table, fig))
}
/// κ1, κ2 as the text reports them.
const THESIS_KAPPA: (f64, f64) = (1.97, 1.09);
/// The steps Δt of the literal form.
const LITERAL_STEPS: [f64; 3] = [1.0e-4, 3.0e-5, 1.0e-5];

/// Horizon (s).
const HORIZON: f64 = 0.4;
/// Output grid in units of 10 µs: every 1 ms on [0, 0.4] s, every 50 µs on the window
/// [0.38, 0.4] s of the phase diagram.
const TICK: f64 = 1.0e-5;
const WINDOW: (u64, u64) = (38_000, 40_000);
const WINDOW_STRIDE: u64 = 5;
/// The largest step the output grid allows (its finest spacing is 50 µs).
const MAX_DT: f64 = 4.0e-5;
const BINS: usize = 50;

/// Observables of both pair types.
const DELTA: usize = 0;
const DELTA_DOT: usize = 1;
const GEAR_SPEED: usize = 3;

/// What every section reads and writes.
struct Ctx {
    out: Output,
    comparison: Comparison,
    values: Chapter3Values,
    paths: u64,
    table_paths: u64,
    literal_paths: u64,
    dt: f64,
    seed: u64,
    /// Every 1 ms on [0, 0.4] s, on [0, 0.2] s, and with the phase-diagram window.
    coarse: Vec<f64>,
    coarse_pdf: Vec<f64>,
    fine: Vec<f64>,
    /// Every 50 µs on [0, 0.4] s (Figs. 3.2–3.4).
    vgrid: Vec<f64>,
    /// Table 3.4 and the standard deviations of Fig. 3.5 as the thesis prints them.
    thesis_table: [[f64; 3]; 3],
    thesis_fig_3_5: [f64; 5],
}

/// One ensemble's standard deviations of δ over time, its PDF of δ at [`T_PDF`] and its
/// wall time, for Figs. 3.6–3.7.
struct Form {
    label: String,
    stats: EnsembleStats,
    pdf: Histogram,
    wall: f64,
}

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

/// std of observable `k` at `t` and its standard error from the fourth moment.
fn std_at(stats: &EnsembleStats, k: usize, t: f64) -> Result<(f64, f64), Error> {
    let m = stats.moments(k, stats.time_index(t)?);
    Ok((m.std(), m.std_standard_error()))
}

/// (t, std δ, its SE) at every whole millisecond of the grid.
fn std_series(stats: &EnsembleStats) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let g = stats.grid();
    let idx: Vec<usize> = (0..g.len())
        .filter(|&i| ((g[i] / TICK).round() as u64).is_multiple_of(100))
        .collect();
    let m = |i: usize| stats.moments(DELTA, i);
    (
        idx.iter().map(|&i| g[i]).collect(),
        idx.iter().map(|&i| m(i).std()).collect(),
        idx.iter().map(|&i| m(i).std_standard_error()).collect(),
    )
}

/// A PDF's step outline over its occupied bins only (the first to the last non-empty
/// one), so that empty tails neither widen the x range nor draw a line along y = 0.
fn occupied(label: &str, pdf: &Histogram, colour: usize) -> Series {
    let d = pdf.density();
    let first = d.iter().position(|&v| v > 0.0).unwrap_or(0);
    let last = d.iter().rposition(|&v| v > 0.0).unwrap_or(d.len() - 1);
    let edges = pdf.edges();
    Series::steps(label, &edges[first..=last + 1], &d[first..=last], colour)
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

/// `ratio ± se` of two estimates with independent errors (first-order propagation).
fn ratio(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let r = a.0 / b.0;
    (r, r * ((a.1 / a.0).powi(2) + (b.1 / b.0).powi(2)).sqrt())
}

fn main() {
    let cli = Cli::parse();
    let full = cli.common.full;
    let paths = cli.common.paths_or(2000, 20_000);
    let fail = |e: Error| -> ! {
        eprintln!("chapter3: {e}");
        std::process::exit(1);
    };
    let (thesis_table, thesis_fig_3_5) = thesis_values().unwrap_or_else(|e| fail(e));
    let ctx = Ctx {
        out: Output::new(cli.common.out_dir("chapter3")).unwrap_or_else(|e| fail(e)),
        comparison: Comparison::new(),
        values: cli.values.chapter3(),
        paths,
        table_paths: cli
            .table_paths
            .unwrap_or_else(|| cli.common.scaled(2000, 1000, 10_000)),
        literal_paths: cli
            .literal_paths
            .unwrap_or_else(|| cli.common.scaled(2000, 500, 10_000)),
        dt: cli.dt,
        seed: cli.common.seed_or(3_2024),
        coarse: grid(HORIZON, false),
        coarse_pdf: grid(T_PDF, false),
        fine: grid(HORIZON, true),
        vgrid: (0..=8000).map(|i| i as f64 * 5.0e-5).collect(),
        thesis_table,
        thesis_fig_3_5,
    };
    let result = if cli.kappa_study {
        kappa_study(
            ctx,
            cli.kappa_paths,
            cli.kappa_sweep,
            cli.kappa_steps.then_some(cli.kappa_drive_steps),
        )
    } else {
        run(ctx, full)
    };
    if let Err(e) = result {
        fail(e);
    }
}

fn run(mut ctx: Ctx, full: bool) -> Result<(), Error> {
    let start = Instant::now();
    let (seed, dt, values) = (ctx.seed, ctx.dt, ctx.values);
    println!(
        "Chapter 3: seed {seed}, SRA1 step {dt:e} s, {} paths per configuration, \
         {} per Table 3.4 cell, {} per literal-form step{}",
        ctx.paths,
        ctx.table_paths,
        ctx.literal_paths,
        if full { " (--full)" } else { "" }
    );
    println!(
        "noise: r1 = {} (rad/s)², r2 = {} (N m)², per-sample variances held over {:e} s: \
         intensities {:e} rad²/s and {:e} (N m)² s",
        values::CH3_SPEED_VARIANCE,
        values::CH3_LOAD_VARIANCE,
        values.noise_hold_time,
        values::CH3_SPEED_VARIANCE * values.noise_hold_time,
        values::CH3_LOAD_VARIANCE * values.noise_hold_time
    );
    step_check(&mut ctx)?;
    validation(&mut ctx)?;
    realisations(&mut ctx)?;
    let lambda_runs = lambda_sweep(&mut ctx)?;
    let det_run = &lambda_runs[2];
    let forms = stochastic_speed(&mut ctx, det_run)?;
    let consistent = &forms[1];
    let t_cells = Instant::now();
    table_3_4(&mut ctx)?;
    let wall_cells = t_cells.elapsed().as_secs_f64();
    phase_mean(&mut ctx, &consistent.stats, &det_run.stats)?;

    let wall = start.elapsed().as_secs_f64();
    let mut timing = vec![
        vec![
            "Table 3.4 (9 cells)".to_string(),
            format!("{wall_cells:.1}"),
        ],
        vec!["total".to_string(), format!("{wall:.1}")],
    ];
    for (r, &l) in lambda_runs.iter().zip(&LAMBDAS) {
        timing.insert(0, vec![format!("λ1={l}"), format!("{:.1}", r.seconds)]);
    }
    for (j, f) in forms.iter().enumerate().skip(1) {
        let label = if j == 1 {
            "consistent"
        } else {
            f.label.as_str()
        };
        timing.insert(0, vec![label.to_string(), format!("{:.1}", f.wall)]);
    }
    print_table(
        &mut ctx.out,
        "timing.md",
        "Wall time",
        markdown_table(&["run", "wall (s)"], &timing),
    )?;
    println!(
        "## Every number beside the thesis's (comparison.csv)\n\n{}",
        ctx.comparison
    );
    let csv = ctx.comparison.to_csv();
    ctx.out.write("comparison.csv", &csv)?;
    println!("seed {seed}");
    ctx.out.list();
    Ok(())
}

/// Step check: δ(0.2 s) of the stochastic-speed pair at 2 dt, dt, dt/2.
fn step_check(ctx: &mut Ctx) -> Result<(), Error> {
    let check_paths = 400u64.min(ctx.paths.max(2));
    let stochastic = values::chapter3_stochastic_speed_with(&ctx.values)?;
    let steps = [2.0 * ctx.dt, ctx.dt, 0.5 * ctx.dt];
    let check = StepStudy::new(&steps, check_paths, &[0.1, T_PDF])?
        .at(T_PDF)?
        .seed(ctx.seed ^ 0x51)
        .observables(&[DELTA])?
        .run(&stochastic, Sra1, stochastic.inner().rest_state())?;
    let mut rows = Vec::new();
    for l in &check.levels {
        // the Gaussian standard error of the std, as the table always quoted
        let e = MomentEstimate::from_moments(&l.at[0])?;
        rows.push(vec![
            format!("{:e}", l.dt),
            e_with_error(e.mean(), e.mean_se()),
            e_with_error(e.std(), e.std_se()),
            format!("{:.1}", l.seconds),
        ]);
    }
    print_table(
        &mut ctx.out,
        "step_check.md",
        &format!("Step check: stochastic speed (consistent form), δ at 0.2 s, {check_paths} paths"),
        markdown_table(&["step (s)", "mean δ (m)", "std δ (m)", "wall (s)"], &rows),
    )
}

/// δ of a two- or three-state formulation along a solution on `grid`.
fn deltas<S: System<N>, const N: usize>(sys: &S, grid: &[f64], xs: &[State<N>]) -> Vec<f64> {
    let mut o = vec![0.0; S::OBSERVABLES.len()];
    grid.iter()
        .zip(xs)
        .map(|(&t, x)| {
            sys.observe(t, x, &mut o);
            o[DELTA]
        })
        .collect()
}

/// §3.3.1, Fig. 3.2: the deterministic model in two formulations, and the deterministic
/// response at each λ1 against the δ mode.
fn validation(ctx: &mut Ctx) -> Result<(), Error> {
    let (dt, vgrid) = (ctx.dt, &ctx.vgrid);
    let det = values::chapter3_with(&ctx.values, 1.0)?;
    let det_y = StochasticSpeedPair::new(det.clone(), WhiteNoise::none());
    let da = deltas(
        &det,
        vgrid,
        &Rk4::new(dt)?.solve_to_grid(&det, det.rest_state(), vgrid)?,
    );
    let db = deltas(
        &det_y,
        vgrid,
        &Rk4::new(dt)?.solve_to_grid(&det_y, det_y.rest_state(), vgrid)?,
    );
    let da2 = deltas(
        &det,
        vgrid,
        &Rk4::new(0.5 * dt)?.solve_to_grid(&det, det.rest_state(), vgrid)?,
    );
    let db2 = deltas(
        &det_y,
        vgrid,
        &Rk4::new(0.1 * dt)?.solve_to_grid(&det_y, det_y.rest_state(), vgrid)?,
    );
    let options = DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-16)?);
    let dp = DormandPrince::new(&det, 0.0, det.rest_state(), HORIZON, options)?;
    let dc = deltas(&det, vgrid, &dp.dense_to_grid(vgrid)?);
    let max_abs = da.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = |p: &[f64], q: &[f64]| {
        p.iter()
            .zip(q)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let row = |what: String, d: f64| vec![what, fmt_e(d), fmt_e(d / max_abs)];
    let rows = [
        row(
            format!("(θg, θ̇g) RK4 {dt:e} vs (θp, θg, y) RK4 {dt:e}"),
            diff(&da, &db),
        ),
        row(
            format!("(θg, θ̇g) RK4 {dt:e} vs Dormand–Prince rtol 1e-10"),
            diff(&da, &dc),
        ),
        row(
            format!("(θg, θ̇g) RK4 {dt:e} vs RK4 {:e} (step halving)", 0.5 * dt),
            diff(&da, &da2),
        ),
        row(
            format!("Dormand–Prince vs (θp, θg, y) RK4 {:.0e}", 0.1 * dt),
            diff(&dc, &db2),
        ),
    ];
    print_table(
        &mut ctx.out,
        "fig3_2_validation.md",
        "Fig. 3.2: deterministic speed and load (λ1 = 1), δ over [0, 0.4] s",
        markdown_table(
            &["comparison", "max abs Δδ (m)", "relative to max abs δ"],
            &rows,
        ),
    )?;
    deterministic_response(ctx, &det)?;
    let vgrid = &ctx.vgrid;
    let ms: Vec<f64> = vgrid.iter().map(|t| t * 1e3).collect();
    ctx.out.csv(
        "fig3_2_validation.csv",
        &["t_s", "delta_theta_g_m", "delta_y_form_m", "delta_dopri_m"],
        &[vgrid, &da, &db, &dc],
    )?;
    line_figure(
        &ctx.out.path("fig3_2_validation.svg"),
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
    // the three lie on top of each other at this scale: their differences
    let minus = |p: &[f64]| -> Vec<f64> { p.iter().zip(&da).map(|(x, y)| x - y).collect() };
    let (dyf, ddp) = (minus(&db), minus(&dc));
    ctx.out.csv(
        "fig3_2_differences.csv",
        &["t_s", "y_form_minus_theta_g_m", "dopri_minus_theta_g_m"],
        &[vgrid, &dyf, &ddp],
    )?;
    line_figure(
        &ctx.out.path("fig3_2_differences.svg"),
        "Fig. 3.2: differences from the (θg, θ̇g) form, RK4",
        "t (ms)",
        "Δδ (m)",
        &[
            Series::line("(θp, θg, y), RK4 − (θg, θ̇g), RK4", &ms, &dyf, 1),
            Series::line("Dormand–Prince − (θg, θ̇g), RK4", &ms, &ddp, 2),
        ],
        false,
    )?;
    Ok(())
}

/// The deterministic response for each λ1: mesh frequency against the δ mode.
fn deterministic_response(
    ctx: &mut Ctx,
    det: &SpeedDrivenPair<SquareWave, FourierSeries>,
) -> Result<(), Error> {
    let values = &ctx.values;
    let geometry = values::chapter3_geometry_with(values)?;
    let inp = geometry.inputs();
    let mode = |k: f64| (k * inp.base_radius_gear * det.lever().value() / inp.inertia_gear).sqrt();
    let (w_single, w_double) = (
        mode(values::STIFFNESS_SINGLE),
        mode(values::STIFFNESS_DOUBLE),
    );
    let teeth = 2.0 * std::f64::consts::PI / geometry.mesh_angle();
    let mut rows = Vec::new();
    for &l in &LAMBDAS {
        let sys = values::chapter3_with(values, l)?;
        let xs = Rk4::new(ctx.dt)?.solve_to_grid(&sys, sys.rest_state(), &ctx.vgrid)?;
        let d = deltas(&sys, &ctx.vgrid, &xs);
        let late: Vec<f64> = ctx
            .vgrid
            .iter()
            .zip(&d)
            .filter(|(&t, _)| t >= 0.1)
            .map(|(_, &v)| v)
            .collect();
        let amp = late.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let gap = late
            .iter()
            .filter(|v| v.abs() <= sys.mesh().backlash().half_gap())
            .count();
        let mesh = teeth * values::CH3_MEAN_SPEED * l;
        rows.push(vec![
            format!("{l}"),
            format!("{:.0} ± {:.0}", mesh, 0.125 * mesh),
            format!("{:.2}", mesh / (w_single + w_double)),
            fmt_e(amp),
            format!("{:.1} %", 100.0 * gap as f64 / late.len() as f64),
        ]);
    }
    print_table(
        &mut ctx.out,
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
    )
}

/// Figs. 3.3–3.4: two realisations at λ1 = 1, every 50 µs.
fn realisations(ctx: &mut Ctx) -> Result<(), Error> {
    let values = &ctx.values;
    let noisy1 =
        values::chapter3_with(values, 1.0)?.with_noise(values::chapter3_load_noise_with(values)?);
    let solver = geardyn::integrate::sde::SdeSolver::new(Sra1, ctx.dt)?;
    let (mut speeds, mut deltas) = (Vec::new(), Vec::new());
    for i in 0..2u64 {
        let mut rng = geardyn::ensemble::path_rng(ctx.seed, i);
        let xs =
            solver.solve_to_grid(&noisy1, noisy1.inner().rest_state(), &ctx.vgrid, &mut rng)?;
        let mut o = [0.0; 4];
        let (mut v, mut d) = (Vec::new(), Vec::new());
        for (&t, x) in ctx.vgrid.iter().zip(&xs) {
            noisy1.observe(t, x, &mut o);
            v.push(o[GEAR_SPEED]);
            d.push(o[DELTA]);
        }
        speeds.push(v);
        deltas.push(d);
    }
    let vgrid = &ctx.vgrid;
    let ms: Vec<f64> = vgrid.iter().map(|t| t * 1e3).collect();
    for (name, header, title, y, data) in [
        (
            "fig3_3_gear_speed",
            ["t_s", "theta_g_dot_path0_rad_s", "theta_g_dot_path1_rad_s"],
            "Fig. 3.3: θ̇g, two realisations (λ1 = 1)",
            "θ̇g (rad/s)",
            &speeds,
        ),
        (
            "fig3_4_delta",
            ["t_s", "delta_path0_m", "delta_path1_m"],
            "Fig. 3.4: δ, two realisations (λ1 = 1)",
            "δ (m)",
            &deltas,
        ),
    ] {
        ctx.out.csv(
            &format!("{name}.csv"),
            &header,
            &[vgrid, &data[0], &data[1]],
        )?;
        line_figure(
            &ctx.out.path(&format!("{name}.svg")),
            title,
            "t (ms)",
            y,
            &[
                Series::line("realisation 1", &ms, &data[0], 0),
                Series::line("realisation 2", &ms, &data[1], 1).styled(Style::Dashed),
            ],
            false,
        )?;
    }
    Ok(())
}

/// A progress callback for a sweep: one bar per value, labelled by `label(index)`.
struct SweepProgress<F: Fn(usize) -> String> {
    label: F,
    total: u64,
    current: std::sync::Mutex<Option<(usize, Progress)>>,
}

impl<F: Fn(usize) -> String + Sync> SweepProgress<F> {
    fn update(&self, j: usize, done: u64, total: u64) {
        let mut cur = self.current.lock().unwrap_or_else(|e| e.into_inner());
        if cur.as_ref().is_none_or(|(k, _)| *k != j) {
            if let Some((_, p)) = cur.take() {
                p.finish();
            }
            *cur = Some((j, Progress::new(&(self.label)(j), self.total)));
        }
        if let Some((_, p)) = cur.as_ref() {
            p.update(done, total);
        }
    }
    fn finish(&self) {
        if let Some((_, p)) = self
            .current
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            p.finish();
        }
    }
}

/// The Fig. 3.5 ensembles: the PDFs of δ and δ̇ at [`T_PDF`], on `grid`.
fn pdf_ensemble(ctx: &Ctx, grid: &[f64]) -> Result<PdfEnsemble, Error> {
    Ok(
        PdfEnsemble::new(ctx.paths, grid, ctx.dt, T_PDF, &[DELTA, DELTA_DOT])?
            .seed(ctx.seed)
            .bins(BINS)?,
    )
}

/// Fig. 3.5: PDFs of δ̇ at 0.2 s for the five λ1 under the deterministic speed (λ1 = 1 on
/// the fine grid: it is also the deterministic reference of §3.3.3).
fn lambda_sweep(ctx: &mut Ctx) -> Result<Vec<PdfRun>, Error> {
    let values = ctx.values;
    let sweep = pdf_ensemble(ctx, &ctx.coarse_pdf)?.grid_for(1.0, &ctx.fine)?;
    let progress = SweepProgress {
        label: |j: usize| format!("λ1={}", LAMBDAS[j]),
        total: ctx.paths,
        current: std::sync::Mutex::new(None),
    };
    let report = |j: usize, d: u64, t: u64| progress.update(j, d, t);
    let runs = sweep.sweep(
        &LAMBDAS,
        Sra1,
        |l| {
            let sys = values::chapter3_with(&values, l)?
                .with_noise(values::chapter3_load_noise_with(&values)?);
            let x0 = sys.inner().rest_state();
            Ok((sys, x0))
        },
        Some(&report),
    )?;
    progress.finish();
    let mut rows = Vec::new();
    let mut pdf_series = Vec::new();
    for (j, (r, &l)) in runs.iter().zip(&LAMBDAS).enumerate() {
        let (sv, sve) = std_at(&r.stats, DELTA_DOT, T_PDF)?;
        let (sd, sde) = std_at(&r.stats, DELTA, T_PDF)?;
        rows.push(vec![
            format!("{l}"),
            e_with_error(sv, sve),
            e_with_error(sd, sde),
            fmt_e(ctx.thesis_fig_3_5[j]),
        ]);
        ctx.comparison.push(
            format!("Fig. 3.5 std at 0.2 s (m, read as delta), lambda1 = {l}"),
            ctx.thesis_fig_3_5[j],
            sd,
            sde,
            Tolerance::Relative(0.3),
        )?;
        let pdf = &r.pdfs[1];
        ctx.out.csv(
            &format!("fig3_5_pdf_delta_dot_lambda{l}.csv"),
            &["delta_dot_m_s", "density_s_m"],
            &[&pdf.centers(), &pdf.density()],
        )?;
        pdf_series.push(occupied(&format!("λ1 = {l}"), pdf, j));
    }
    fig_3_5_ratios(ctx, &runs)?;
    print_table(
        &mut ctx.out,
        "fig3_5_std.md",
        &format!(
            "Fig. 3.5: std at 0.2 s, deterministic speed, {} paths each",
            ctx.paths
        ),
        markdown_table(&["λ1", "std δ̇ (m/s)", "std δ (m)", "thesis std δ̇"], &rows),
    )?;
    fig_3_5_std(ctx, &runs)?;
    line_figure(
        &ctx.out.path("fig3_5_pdf_delta_dot.svg"),
        "Fig. 3.5: PDFs of δ̇ at 0.2 s",
        "δ̇ (m/s)",
        "PDF (s/m)",
        &pdf_series,
        true,
    )?;
    Ok(runs)
}

/// Fig. 3.5's shape: each level's std over the λ1 = 1 level's, ours against the
/// thesis's. A response flat in λ1 gives 1 for each; the band ±0.1 is below the smallest
/// distance of a thesis ratio from 1 (0.149, λ1 = 0.5), so a flat response fails all four.
/// Errors by first-order propagation as if the two levels were independent (they share the
/// seed, so the true error is smaller).
fn fig_3_5_ratios(ctx: &mut Ctx, runs: &[PdfRun]) -> Result<(), Error> {
    let reference = std_at(&runs[2].stats, DELTA, T_PDF)?;
    for (j, (r, &l)) in runs.iter().zip(&LAMBDAS).enumerate() {
        if j == 2 {
            continue;
        }
        let (q, q_se) = ratio(std_at(&r.stats, DELTA, T_PDF)?, reference);
        ctx.comparison.push(
            format!("Fig. 3.5 std at 0.2 s, lambda1 = {l} over lambda1 = 1"),
            ctx.thesis_fig_3_5[j] / ctx.thesis_fig_3_5[2],
            q,
            q_se,
            Tolerance::Absolute(0.1),
        )?;
    }
    Ok(())
}

/// The standard deviations of Fig. 3.5 against λ1: ours (std δ ± one standard error) and
/// the thesis's printed values (read as δ, `docs/chapter3.md`).
fn fig_3_5_std(ctx: &mut Ctx, runs: &[PdfRun]) -> Result<(), Error> {
    let s: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| std_at(&r.stats, DELTA, T_PDF))
        .collect::<Result<_, _>>()?;
    let (sd, se): (Vec<f64>, Vec<f64>) = s.into_iter().unzip();
    let lo: Vec<f64> = sd.iter().zip(&se).map(|(a, b)| a - b).collect();
    let hi: Vec<f64> = sd.iter().zip(&se).map(|(a, b)| a + b).collect();
    ctx.out.csv(
        "fig3_5_std.csv",
        &["lambda1", "std_delta_m", "se_std_delta_m", "thesis_m"],
        &[&LAMBDAS, &sd, &se, &ctx.thesis_fig_3_5],
    )?;
    line_figure(
        &ctx.out.path("fig3_5_std.svg"),
        "Fig. 3.5: std δ at 0.2 s against λ1 (deterministic speed)",
        "λ1",
        "std δ (m)",
        &[
            Series::line("ours", &LAMBDAS, &sd, 0),
            Series::line("ours ± 1 se", &LAMBDAS, &lo, 0).styled(Style::Dashed),
            Series::line("", &LAMBDAS, &hi, 0).styled(Style::Dashed),
            Series::line("thesis", &LAMBDAS, &ctx.thesis_fig_3_5, 1).styled(Style::Points),
        ],
        false,
    )
}

/// The literal Eqs. 3.21–3.22 at drive step `step`, a family ensemble: every path draws
/// its own drive (`ξ1(t_i) ~ N(0, r1)` per step, from the path's stream), then is solved
/// by SRA1 with steps `min(dt, step)` landing on every drive step; histograms of δ on
/// `range`.
fn run_literal(ctx: &Ctx, step: f64, range: (f64, f64)) -> Result<Form, Error> {
    let values = &ctx.values;
    let speed = values::chapter3_speed(1.0)?;
    // Eqs. 3.21–3.22 use r1 as the variance of each step's sample.
    let per_step = WhiteNoise::from_intensity(values::CH3_SPEED_VARIANCE)?;
    let load = values::chapter3_load_noise_with(values)?;
    let base = values::chapter3_with(values, 1.0)?.with_noise(load);
    let x0 = base.inner().rest_state();
    let family = Family::new(|rng: &mut dyn rand::Rng| {
        let drive = LiteralStochasticSpeed::generate(speed.clone(), per_step, step, HORIZON, rng)?;
        Ok(base.clone().map(|b| b.with_drive(drive)))
    });
    let label = format!("literal Δt={step:e}");
    let config = EnsembleConfig::new(ctx.literal_paths, 0.0, &ctx.coarse, ctx.dt.min(step))?
        .seed(ctx.seed)
        .histogram(DELTA, range.0, range.1, BINS)?;
    let progress = Progress::new(&label, ctx.literal_paths);
    let update = |d: u64, t: u64| progress.update(d, t);
    let stats = Ensemble::family(&family, Sra1, config)
        .initial_state(x0)
        .progress(&update)
        .run()?
        .into_stats();
    let pdf = stats.histogram(0, stats.time_index(T_PDF)?).clone();
    Ok(Form {
        label,
        stats,
        pdf,
        wall: progress.finish(),
    })
}

/// The literal form's step dependence with the speed noise alone (no load noise), at
/// 15 ms, beside the consistent form at two steps.
fn literal_step_dependence(ctx: &mut Ctx) -> Result<(), Error> {
    let (values, dt, paths) = (ctx.values, ctx.dt, ctx.literal_paths);
    let t_iso = 0.015;
    let mut rows = Vec::new();
    let speed_only = StochasticSpeedPair::new(
        values::chapter3_with(&values, 1.0)?,
        values::chapter3_speed_noise_with(&values)?,
    );
    for h in [dt, 0.5 * dt] {
        let config = EnsembleConfig::new(paths, 0.0, &[t_iso], h)?.seed(ctx.seed);
        let r = Ensemble::new(&speed_only, Sra1, config)
            .initial_state(speed_only.rest_state())
            .run()?;
        let m = r.stats().moments(DELTA, 0);
        rows.push(vec![
            format!("consistent, SRA1 step {h:e}"),
            e_with_error(m.std(), m.std_standard_error()),
        ]);
    }
    let per_step = WhiteNoise::from_intensity(values::CH3_SPEED_VARIANCE)?;
    let base = values::chapter3_with(&values, 1.0)?;
    for &step in &LITERAL_STEPS {
        // deterministic per path once the drive is drawn: RK4
        let rk4 = Rk4::new(step.min(dt))?;
        let mut m = Moments::default();
        for i in 0..paths {
            let mut rng = geardyn::ensemble::path_rng(ctx.seed, i);
            let speed = values::chapter3_speed(1.0)?;
            let drive = LiteralStochasticSpeed::generate(speed, per_step, step, t_iso, &mut rng)?;
            let sys = base.clone().with_drive(drive);
            let x = rk4.solve_to_grid(&sys, sys.rest_state(), &[0.0, t_iso])?[1];
            m.push(deltas(&sys, &[t_iso], &[x])[0]);
        }
        rows.push(vec![
            format!("literal, Δt = {step:e} (RK4 {:e})", step.min(dt)),
            e_with_error(m.std(), m.std_standard_error()),
        ]);
    }
    print_table(
        &mut ctx.out,
        "literal_step_dependence.md",
        &format!("Speed noise alone (no load noise): std δ at 15 ms, {paths} paths per row"),
        markdown_table(&["form", "std δ (m)"], &rows),
    )
}

/// §3.3.3, Figs. 3.6–3.7: the deterministic speed (`det`), the consistent stochastic
/// speed and the literal form at three steps; returns the five forms in that order.
fn stochastic_speed(ctx: &mut Ctx, det: &PdfRun) -> Result<Vec<Form>, Error> {
    let stochastic = values::chapter3_stochastic_speed_with(&ctx.values)?;
    let progress = Progress::new("consistent", ctx.paths);
    let update = |d: u64, t: u64| progress.update(d, t);
    let consistent = pdf_ensemble(ctx, &ctx.fine)?.run(
        &stochastic,
        Sra1,
        stochastic.inner().rest_state(),
        Some(&update),
    )?;
    progress.finish();
    // The literal form's PDFs share the consistent form's histogram range.
    let range = consistent.ranges[0];
    let mut forms = vec![
        Form {
            label: "deterministic speed".into(),
            stats: det.stats.clone(),
            pdf: det.pdfs[0].clone(),
            wall: det.seconds,
        },
        Form {
            label: "stochastic, consistent".into(),
            stats: consistent.stats,
            pdf: consistent.pdfs[0].clone(),
            wall: consistent.seconds,
        },
    ];
    for &step in &LITERAL_STEPS {
        forms.push(run_literal(ctx, step, range)?);
    }
    literal_step_dependence(ctx)?;
    let sd_det = std_at(&det.stats, DELTA, T_PDF)?;
    let (r, r_se) = ratio(std_at(&forms[1].stats, DELTA, T_PDF)?, sd_det);
    ctx.comparison.push(
        "Fig. 3.6 std delta at 0.2 s, stochastic / deterministic speed (about 2)",
        2.0,
        r,
        r_se,
        Tolerance::Factor(1.5),
    )?;
    fig_3_7_window(ctx, &forms[1].stats, &det.stats)?;
    eq_3_25_coefficients(ctx)?;
    ctx.comparison.push(
        "Eq. 3.28 ratio of the uncertainty of Eq. 3.27, sqrt(r1) / E(speed) (5/800)",
        0.00625,
        values::CH3_SPEED_VARIANCE.sqrt() / values::CH3_MEAN_SPEED,
        0.0,
        Tolerance::report("an input (r1 = 25 read as a per-sample variance), not a result"),
    )?;
    forms_tables(ctx, &forms, sd_det)?;
    Ok(forms)
}

/// Fig. 3.7's "always greater (about twice greater)" over (0, 0.4] s: the ratio of the
/// stochastic- to the deterministic-speed std δ at every whole millisecond, its mean, its
/// minimum and its maximum, each against 2 within a factor 1.5 ([1.33, 3]: "about twice";
/// a speed noise with no effect gives 1 and fails). The error of the mean is the mean of
/// the per-time errors (the times are correlated, so this bounds it); min and max have
/// the error at the time they occur.
fn fig_3_7_window(
    ctx: &mut Ctx,
    stochastic: &EnsembleStats,
    det: &EnsembleStats,
) -> Result<(), Error> {
    let (t, s, s_se) = std_series(stochastic);
    let (td, d, d_se) = std_series(det);
    if t != td {
        return Err("Fig. 3.7: the two forms are on different grids".into());
    }
    let q: Vec<(f64, f64)> = (0..t.len())
        .filter(|&i| t[i] > 0.0)
        .map(|i| ratio((s[i], s_se[i]), (d[i], d_se[i])))
        .collect();
    if q.is_empty() {
        return Err("Fig. 3.7: no time after 0".into());
    }
    let n = q.len() as f64;
    let mean = q.iter().map(|v| v.0).sum::<f64>() / n;
    let mean_se = q.iter().map(|v| v.1).sum::<f64>() / n;
    let min = q.iter().fold(q[0], |m, v| if v.0 < m.0 { *v } else { m });
    let max = q.iter().fold(q[0], |m, v| if v.0 > m.0 { *v } else { m });
    for (what, (v, se)) in [
        ("mean", (mean, mean_se)),
        ("minimum", min),
        ("maximum", max),
    ] {
        ctx.comparison.push(
            format!(
                "Fig. 3.7 std delta, stochastic / deterministic speed, {what} over (0, 0.4] s \
                 (about 2 throughout)"
            ),
            2.0,
            v,
            se,
            Tolerance::Factor(1.5),
        )?;
    }
    Ok(())
}

/// The coefficients Eqs. 3.25–3.26 print for the angle and the acceleration of Eq. 3.24's
/// speed (λ1 = 1), against the library's exact integral and derivative
/// (`values::chapter3_speed`): `θp − 800 t = a1 (cos 100t − 1) + a2 (cos 80t − 1)` and
/// `θ̈p = −b1 cos 100t − b2 cos 80t`, solved from two times. Within 0.1 %: they are
/// closed forms, not estimates (Eq. 3.25's 0.2 is 20/80 = 0.25 misprinted).
fn eq_3_25_coefficients(ctx: &mut Ctx) -> Result<(), Error> {
    let speed = values::chapter3_speed(1.0)?;
    let (ta, tb) = (std::f64::consts::PI / 100.0, std::f64::consts::PI / 80.0);
    // 2×2 solve of [p q; r s] (x, y) = (u, v)
    let solve = |p: f64, q: f64, r: f64, s: f64, u: f64, v: f64| {
        let det = p * s - q * r;
        ((u * s - q * v) / det, (p * v - r * u) / det)
    };
    let c = |w: f64, t: f64| (w * t).cos();
    let f = |t: f64| speed.angle(t) - values::CH3_MEAN_SPEED * t;
    let (a1, a2) = solve(
        c(100.0, ta) - 1.0,
        c(80.0, ta) - 1.0,
        c(100.0, tb) - 1.0,
        c(80.0, tb) - 1.0,
        f(ta),
        f(tb),
    );
    let (b1, b2) = solve(
        -c(100.0, ta),
        -c(80.0, ta),
        -c(100.0, tb),
        -c(80.0, tb),
        speed.acceleration(ta),
        speed.acceleration(tb),
    );
    for (item, thesis, ours) in [
        ("Eq. 3.25 angle coefficient of cos(100t) (rad)", 0.8, a1),
        ("Eq. 3.25 angle coefficient of cos(80t) (rad)", 0.2, a2),
        (
            "Eq. 3.26 acceleration amplitude at 100 rad/s (rad/s2)",
            8000.0,
            b1,
        ),
        (
            "Eq. 3.26 acceleration amplitude at 80 rad/s (rad/s2)",
            1600.0,
            b2,
        ),
    ] {
        ctx.comparison
            .push(item, thesis, ours, 0.0, Tolerance::Relative(1e-3))?;
    }
    Ok(())
}

/// Figs. 3.6–3.7 of the five forms: the tables, CSV files and figures.
fn forms_tables(ctx: &mut Ctx, forms: &[Form], sd_det: (f64, f64)) -> Result<(), Error> {
    const TIMES: [f64; 6] = [0.01, 0.05, 0.1, 0.2, 0.3, 0.4];
    let (mut rows, mut time_rows, mut fig6, mut fig7) = (vec![], vec![], vec![], vec![]);
    for (j, f) in forms.iter().enumerate() {
        let s = std_at(&f.stats, DELTA, T_PDF)?;
        let (r, r_se) = ratio(s, sd_det);
        rows.push(vec![
            f.label.clone(),
            format!("{}", f.stats.paths()),
            e_with_error(s.0, s.1),
            with_error(r, r_se),
            format!("{:.1}", f.wall),
        ]);
        let stem = f
            .label
            .replace("Δt=", "dt_")
            .replace(", ", "_")
            .replace(' ', "_");
        ctx.out.csv(
            &format!("fig3_6_pdf_delta_{stem}.csv"),
            &["delta_m", "density_1_m"],
            &[&f.pdf.centers(), &f.pdf.density()],
        )?;
        fig6.push(occupied(&f.label, &f.pdf, j));
        let (t, sdv, _) = std_series(&f.stats);
        ctx.out.csv(
            &format!("fig3_7_std_delta_{stem}.csv"),
            &["t_s", "std_delta_m"],
            &[&t, &sdv],
        )?;
        let tms: Vec<f64> = t.iter().map(|t| t * 1e3).collect();
        fig7.push(Series::line(&f.label, &tms, &sdv, j));
        let mut r = vec![f.label.clone()];
        for &tt in &TIMES {
            let (s, se) = std_at(&f.stats, DELTA, tt)?;
            r.push(e_with_error(s, se));
        }
        time_rows.push(r);
    }
    print_table(
        &mut ctx.out,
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
        &mut ctx.out,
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
    for (name, title, x, y, series) in [
        (
            "fig3_6_pdf_delta.svg",
            "Fig. 3.6: PDFs of δ at 0.2 s",
            "δ (m)",
            "PDF (1/m)",
            &fig6,
        ),
        (
            "fig3_7_std_delta.svg",
            "Fig. 3.7: std δ over time",
            "t (ms)",
            "std δ (m)",
            &fig7,
        ),
    ] {
        line_figure(&ctx.out.path(name), title, x, y, series, true)?;
    }
    Ok(())
}

/// §3.3.4: Table 3.4, κ1, κ2 and Figs. 3.8–3.9. Every cell has the same seed (common
/// random numbers), so κ's error is a delete-a-group jackknife over 10 groups.
fn table_3_4(ctx: &mut Ctx) -> Result<(), Error> {
    let (values, table_paths) = (ctx.values, ctx.table_paths);
    let study = SensitivityTable::new(
        &ETAS,
        &ETAS,
        table_paths,
        &[0.5 * T_PDF, T_PDF],
        T_PDF,
        ctx.dt,
    )?
    .seed(ctx.seed)
    .observable(DELTA);
    // rows η2, columns η1
    let table = study.run(Sra1, |e2, e1| {
        let sys = values::chapter3_sensitivity_with(&values, e1, e2)?;
        let x0 = sys.inner().rest_state();
        Ok((sys, x0))
    })?;
    let (k1, k2) = (table.kappa1, table.kappa2);
    let k_thesis = increase_rates(&ctx.thesis_table)?;
    // κ bands narrower than their distance to 1 (no effect of the noise level): ±0.3 for
    // κ1 (the linear bound 1.265 fails it), ±0.04 for κ2.
    for (item, thesis, k, band) in [
        (
            "kappa1 (Eq. 3.30 on the thesis's Table 3.4)",
            k_thesis.kappa1,
            k1,
            0.3,
        ),
        ("kappa1 (the thesis's text)", THESIS_KAPPA.0, k1, 0.3),
        (
            "kappa2 (Eq. 3.31 on the thesis's Table 3.4)",
            k_thesis.kappa2,
            k2,
            0.04,
        ),
        ("kappa2 (the thesis's text)", THESIS_KAPPA.1, k2, 0.04),
    ] {
        ctx.comparison.push(
            item,
            thesis,
            k.estimate,
            k.standard_error,
            Tolerance::Absolute(band),
        )?;
    }
    let mut rows = Vec::new();
    for (i, &e2) in ETAS.iter().enumerate() {
        let mut r = vec![format!("{:.2} %", 100.0 * e2)];
        for (j, &e1) in ETAS.iter().enumerate() {
            let (s, se) = (table.std[i][j], table.std_se[i][j]);
            ctx.comparison.push(
                format!("Table 3.4 std delta at 0.2 s (m), eta2 = {e2}, eta1 = {e1}"),
                ctx.thesis_table[i][j],
                s,
                se,
                Tolerance::Relative(0.3),
            )?;
            r.push(format!(
                "{} / {}",
                e_with_error(s, se),
                fmt_e(ctx.thesis_table[i][j])
            ));
        }
        rows.push(r);
    }
    table_3_4_ratios(ctx, &table)?;
    print_table(
        &mut ctx.out,
        "table3_4.md",
        &format!(
            "Table 3.4: std δ(0.2 s) in m, ours / thesis, {table_paths} paths per cell \
             (rows η2, columns η1)"
        ),
        markdown_table(&["η2 \\ η1", "0.5 %", "0.65 %", "0.8 %"], &rows),
    )?;
    print_table(
        &mut ctx.out,
        "kappa.md",
        "κ1, κ2 (Eqs. 3.30–3.31)",
        markdown_table(
            &["", "κ1 (η1, speed)", "κ2 (η2, load)"],
            &[
                vec![
                    format!("ours ({table_paths} paths per cell, jackknife SE)"),
                    with_error(k1.estimate, k1.standard_error),
                    with_error(k2.estimate, k2.standard_error),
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
    eta_figures(ctx, &table.std)
}

/// Table 3.4's shape: the six ratios of neighbouring η1 levels (the terms of κ1, ±0.3 as
/// κ1: the thesis's 1.85–2.11 lie at least 0.85 from 1, so a response with no η1 effect
/// fails them) and, per η1 column, the ratio of the highest η2 level to the lowest (±0.04
/// as κ2: the thesis's 1.074–1.219 lie at least 0.074 from 1). The neighbouring η2 ratios
/// are not rows: one of them (1.006) is closer to 1 than any Monte Carlo band can resolve.
/// Errors: delete-a-group jackknife over the cells' groups (common random numbers).
fn table_3_4_ratios(ctx: &mut Ctx, table: &SensitivityResult) -> Result<(), Error> {
    let groups = table.kappa1.groups;
    let std = |skip: Option<usize>| table.std_table(skip);
    let ratios = |s: &[Vec<f64>]| -> [f64; 9] {
        [
            s[0][1] / s[0][0],
            s[0][2] / s[0][1],
            s[1][1] / s[1][0],
            s[1][2] / s[1][1],
            s[2][1] / s[2][0],
            s[2][2] / s[2][1],
            s[2][0] / s[0][0],
            s[2][1] / s[0][1],
            s[2][2] / s[0][2],
        ]
    };
    let ours = geardyn::studies::jackknife(groups, |skip| Ok(ratios(&std(skip)?)))?;
    let thesis_rows: Vec<Vec<f64>> = ctx.thesis_table.iter().map(|r| r.to_vec()).collect();
    let thesis = ratios(&thesis_rows);
    let pct = |e: f64| format!("{:.2}", 100.0 * e);
    for (k, (o, t)) in ours.iter().zip(thesis).enumerate() {
        let (item, band) = if k < 6 {
            let (i, j) = (k / 2, k % 2);
            (
                format!(
                    "Table 3.4 ratio eta1 = {} % over {} %, eta2 = {} %",
                    pct(ETAS[j + 1]),
                    pct(ETAS[j]),
                    pct(ETAS[i])
                ),
                0.3,
            )
        } else {
            let j = k - 6;
            (
                format!(
                    "Table 3.4 ratio eta2 = {} % over {} %, eta1 = {} %",
                    pct(ETAS[2]),
                    pct(ETAS[0]),
                    pct(ETAS[j])
                ),
                0.04,
            )
        };
        ctx.comparison.push(
            item,
            t,
            o.estimate,
            o.standard_error,
            Tolerance::Absolute(band),
        )?;
    }
    Ok(())
}

/// Figs. 3.8–3.9: the rows and the columns of Table 3.4, ours as lines, the thesis's as
/// points.
fn eta_figures(ctx: &mut Ctx, ours: &[Vec<f64>]) -> Result<(), Error> {
    let eta_pct: Vec<f64> = ETAS.iter().map(|e| 100.0 * e).collect();
    let thesis_table = ctx.thesis_table;
    // along η1 (fixed row i = η2) for Fig. 3.8, along η2 (fixed column) for Fig. 3.9
    let along = |row: bool, i: usize, thesis: bool| -> Vec<f64> {
        (0..3)
            .map(|j| {
                let (r, c) = if row { (i, j) } else { (j, i) };
                if thesis {
                    thesis_table[r][c]
                } else {
                    ours[r][c]
                }
            })
            .collect()
    };
    let mut figures = Vec::new();
    for (row, fixed, x, csv, svg, title) in [
        (
            true,
            "eta2",
            "η1 (%)",
            "fig3_8_std_vs_eta1.csv",
            "fig3_8_std_vs_eta1.svg",
            "Fig. 3.8: std δ(0.2 s) against η1",
        ),
        (
            false,
            "eta1",
            "η2 (%)",
            "fig3_9_std_vs_eta2.csv",
            "fig3_9_std_vs_eta2.svg",
            "Fig. 3.9: std δ(0.2 s) against η2",
        ),
    ] {
        let greek = if row { "η2" } else { "η1" };
        let mut cols: Vec<Vec<f64>> = vec![eta_pct.clone()];
        let mut header = vec!["eta_percent".to_string()];
        let mut series = Vec::new();
        for (i, p) in eta_pct.iter().enumerate() {
            let (o, t) = (along(row, i, false), along(row, i, true));
            series.push(Series::line(
                &format!("{greek} = {p:.2} %"),
                &eta_pct,
                &o,
                i,
            ));
            series.push(
                Series::line(&format!("thesis, {greek} = {p:.2} %"), &eta_pct, &t, i)
                    .styled(Style::Points),
            );
            header.push(format!("std_delta_{fixed}_{p}_m"));
            cols.push(o);
            header.push(format!("thesis_std_delta_{fixed}_{p}_m"));
            cols.push(t);
        }
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let hdr: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        ctx.out.csv(csv, &hdr, &refs)?;
        figures.push((svg, title, x, series));
    }
    for (svg, title, x, series) in figures {
        line_figure(&ctx.out.path(svg), title, x, "std δ (m)", &series, true)?;
    }
    Ok(())
}

/// Fig. 3.10: phase diagram of the mean response on [0.38, 0.4] s, consistent stochastic
/// speed (`stochastic`) against the deterministic speed (`det`), both on the fine grid.
fn phase_mean(ctx: &mut Ctx, stochastic: &EnsembleStats, det: &EnsembleStats) -> Result<(), Error> {
    let g = stochastic.grid();
    let w: Vec<usize> = (0..g.len())
        .filter(|&i| g[i] >= WINDOW.0 as f64 * TICK - 0.5 * TICK)
        .collect();
    let t_w: Vec<f64> = w.iter().map(|&i| g[i]).collect();
    let mean = |s: &EnsembleStats, k: usize| -> Vec<f64> {
        w.iter().map(|&i| s.moments(k, i).mean()).collect()
    };
    let se = |s: &EnsembleStats, k: usize| -> Vec<f64> {
        w.iter()
            .map(|&i| s.moments(k, i).standard_error())
            .collect()
    };
    let (md, mv) = (mean(stochastic, DELTA), mean(stochastic, DELTA_DOT));
    let (dd, dv) = (mean(det, DELTA), mean(det, DELTA_DOT));
    let (sd_se, sv_se) = (se(stochastic, DELTA), se(stochastic, DELTA_DOT));
    let (dd_se, dv_se) = (se(det, DELTA), se(det, DELTA_DOT));
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(*x));
    let row = |name: &str, s: &EnsembleStats, a: &[f64], b: &[f64]| {
        vec![
            name.to_string(),
            format!("{}", s.paths()),
            fmt_e(max(a)),
            fmt_e(max(b)),
        ]
    };
    print_table(
        &mut ctx.out,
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
                row("stochastic, consistent", stochastic, &sd_se, &sv_se),
                row("deterministic speed", det, &dd_se, &dv_se),
            ],
        ),
    )?;
    ctx.out.csv(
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
        &ctx.out.path("fig3_10_phase_mean.svg"),
        "Fig. 3.10: mean δ̇ against mean δ, 0.38–0.4 s",
        "E δ (m)",
        "E δ̇ (m/s)",
        &[
            Series::line("stochastic speed (consistent)", &md, &mv, 0),
            Series::line("deterministic speed", &dd, &dv, 1).styled(Style::Dashed),
        ],
        false,
    )?;
    Ok(())
}

/// The readings of the κ1 study, in the order of its table.
fn kappa_cases(dt: f64) -> Vec<Case> {
    let adaptive = |rtol: f64, atol: f64, land: bool| Reading::Adaptive { rtol, atol, land };
    let mut cases: Vec<Case> = [
        Reading::Consistent { dt },
        Reading::Literal { step: 1.0e-4 },
        Reading::Literal { step: 1.0e-5 },
        adaptive(1.0e-3, 1.0e-6, false),
        adaptive(1.0e-4, 1.0e-7, false),
        adaptive(1.0e-6, 1.0e-9, false),
        adaptive(1.0e-3, 1.0e-6, true),
        adaptive(1.0e-6, 1.0e-9, true),
    ]
    .into_iter()
    .map(|reading| Case {
        reading,
        r1_as_std: false,
    })
    .collect();
    for reading in [
        Reading::Consistent { dt },
        Reading::Literal { step: 1.0e-4 },
        adaptive(1.0e-3, 1.0e-6, false),
        adaptive(1.0e-6, 1.0e-9, true),
    ] {
        cases.push(Case {
            reading,
            r1_as_std: true,
        });
    }
    cases
}

/// The readings of the sweep over the omitted values.
fn sweep_cases(dt: f64) -> Vec<Case> {
    let mut cases = Vec::new();
    for r1_as_std in [false, true] {
        for reading in [
            Reading::Consistent { dt },
            Reading::Literal { step: 1.0e-4 },
            Reading::Adaptive {
                rtol: 1.0e-3,
                atol: 1.0e-6,
                land: false,
            },
        ] {
            cases.push(Case { reading, r1_as_std });
        }
    }
    cases
}

/// `--kappa-study`: Table 3.4, κ1 and κ2 under the consistent model and every reading of
/// [`kappa_cases`], `paths` per cell, the run's seed in every cell; with `sweep`, also
/// every reading of [`sweep_cases`] over the omitted values at a third of the paths.
fn kappa_study(
    mut ctx: Ctx,
    paths: u64,
    sweep: bool,
    drive_steps: Option<Vec<f64>>,
) -> Result<(), Error> {
    let (values, seed, dt) = (ctx.values, ctx.seed, ctx.dt);
    println!("κ1 study: seed {seed}, {paths} paths per cell, std δ at {T_PDF} s");
    let k_thesis = increase_rates(&ctx.thesis_table)?;
    let steps = drive_steps.is_some();
    let (cases, stem) = if let Some(list) = drive_steps {
        let list = if list.is_empty() {
            vec![5.0e-5, 3.0e-5, 2.0e-5, 1.0e-5]
        } else {
            list
        };
        let cases = list
            .into_iter()
            .map(|step| Case {
                reading: Reading::Literal { step },
                r1_as_std: true,
            })
            .collect();
        (cases, "kappa_literal_steps")
    } else {
        (kappa_cases(dt), "kappa_readings")
    };
    let mut tables = Vec::new();
    for case in cases {
        let t = ch3_readings::run_reading(&values, case, paths, dt, seed)?;
        eprintln!(
            "{}: κ1 = {}, κ2 = {}, {:.1} s",
            case.label(),
            with_error(t.kappa1.0, t.kappa1.1),
            with_error(t.kappa2.0, t.kappa2.1),
            t.seconds
        );
        tables.push(t);
    }
    kappa_tables(&mut ctx, stem, &tables, k_thesis.kappa1, &|_| None)?;
    if steps {
        let last = tables.iter().map(|t| t.mean_step).collect::<Vec<_>>();
        literal_std_fig_3_6(&mut ctx, paths, &last)?;
    }
    if sweep && !steps {
        let sweep_paths = (paths / 3).max(2);
        let mut sweep_tables = Vec::new();
        let mut labels = Vec::new();
        for teeth in [18u32, 24, 29, 36] {
            for lever_arm in [LeverForm::Literal, LeverForm::Derived] {
                for zeta in [0.05, 0.188, 0.5] {
                    let v = Chapter3Values {
                        pinion_teeth: teeth,
                        damping_ratio: zeta,
                        lever_arm,
                        ..values
                    };
                    for case in sweep_cases(dt) {
                        let t = ch3_readings::run_reading(&v, case, sweep_paths, dt, seed)?;
                        let what = format!(
                            "Z_p = {teeth}, {} lever, ζ = {zeta}",
                            if lever_arm == LeverForm::Literal {
                                "literal"
                            } else {
                                "derived"
                            }
                        );
                        eprintln!(
                            "{what}, {}: κ1 = {}, {:.1} s",
                            case.label(),
                            with_error(t.kappa1.0, t.kappa1.1),
                            t.seconds
                        );
                        labels.push(what);
                        sweep_tables.push(t);
                    }
                }
            }
        }
        kappa_tables(
            &mut ctx,
            "kappa_sweep",
            &sweep_tables,
            k_thesis.kappa1,
            &|i| Some(labels[i].clone()),
        )?;
    }
    println!("seed {seed}");
    ctx.out.list();
    Ok(())
}

/// The κ table and the cells' table of a κ1 study, as Markdown and CSV under `stem`;
/// `values(i)` names the omitted values of table `i` (a sweep).
fn kappa_tables(
    ctx: &mut Ctx,
    stem: &str,
    tables: &[ReadingTable],
    kappa1_thesis: f64,
    values: &dyn Fn(usize) -> Option<String>,
) -> Result<(), Error> {
    let with_values = values(0).is_some();
    let mut rows = Vec::new();
    let mut cells = Vec::new();
    let mut csv = String::from(
        "values,reading,paths,mean_step_s,kappa1,kappa1_se,kappa2,kappa2_se,within_0.3_of_kappa1,\
         std_e2_0.005_e1_0.005,std_e2_0.005_e1_0.0065,std_e2_0.005_e1_0.008,\
         std_e2_0.0065_e1_0.005,std_e2_0.0065_e1_0.0065,std_e2_0.0065_e1_0.008,\
         std_e2_0.008_e1_0.005,std_e2_0.008_e1_0.0065,std_e2_0.008_e1_0.008\n",
    );
    for (k, t) in tables.iter().enumerate() {
        let label = t.case.label();
        let named = values(k).unwrap_or_else(|| "identified".to_string());
        let within = (t.kappa1.0 - kappa1_thesis).abs() <= 0.3;
        let mut row = Vec::new();
        if with_values {
            row.push(named.clone());
        }
        row.extend([
            label.clone(),
            format!("{:.2e}", t.mean_step),
            with_error(t.kappa1.0, t.kappa1.1),
            with_error(t.kappa2.0, t.kappa2.1),
            if within { "yes" } else { "no" }.to_string(),
            format!("{:.1}", t.seconds),
        ]);
        rows.push(row);
        let mut r = vec![if with_values {
            format!("{named}, {label}")
        } else {
            label.clone()
        }];
        for row in &t.std {
            for v in row {
                r.push(format!("{:.3}", v * 1e5));
            }
        }
        cells.push(r);
        csv.push_str(&format!(
            "\"{named}\",\"{label}\",{},{},{},{},{},{},{}",
            t.paths, t.mean_step, t.kappa1.0, t.kappa1.1, t.kappa2.0, t.kappa2.1, within
        ));
        for row in &t.std {
            for v in row {
                csv.push_str(&format!(",{v}"));
            }
        }
        csv.push('\n');
    }
    let mut thesis_row = vec!["thesis (Table 3.4)".to_string()];
    for row in &ctx.thesis_table {
        for v in row {
            thesis_row.push(format!("{:.3}", v * 1e5));
        }
    }
    cells.push(thesis_row);
    let paths = tables.first().map_or(0, |t| t.paths);
    let mut header = Vec::new();
    if with_values {
        header.push("omitted values");
    }
    header.extend([
        "reading",
        "mean step (s)",
        "κ1",
        "κ2",
        "κ1 within 0.3",
        "wall (s)",
    ]);
    print_table(
        &mut ctx.out,
        &format!("{stem}.md"),
        &format!(
            "κ1 study ({stem}): κ1, κ2 (jackknife SE), {paths} paths per cell, seed {} \
             (thesis: κ1 = {kappa1_thesis:.3})",
            ctx.seed
        ),
        markdown_table(&header, &rows),
    )?;
    print_table(
        &mut ctx.out,
        &format!("{stem}_cells.md"),
        &format!(
            "κ1 study ({stem}): std δ(0.2 s) per cell in 1e-5 m, η2/η1 in % (rows of Table 3.4 \
             left to right)"
        ),
        markdown_table(
            &[
                "reading",
                "0.5/0.5",
                "0.5/0.65",
                "0.5/0.8",
                "0.65/0.5",
                "0.65/0.65",
                "0.65/0.8",
                "0.8/0.5",
                "0.8/0.65",
                "0.8/0.8",
            ],
            &cells,
        ),
    )?;
    ctx.out.write(&format!("{stem}.csv"), &csv)?;
    Ok(())
}

/// Under the literal reading with `r1` as the standard deviation: std δ(0.2 s) at Eq. 3.27's
/// `r1 = 25` (a 25 rad/s sample std) and Eq. 3.23's `r2 = 2500` for each drive step,
/// beside the deterministic speed with the same load noise (Fig. 3.6's "about twice").
fn literal_std_fig_3_6(ctx: &mut Ctx, paths: u64, drive_steps: &[f64]) -> Result<(), Error> {
    let values = ctx.values;
    let det =
        values::chapter3_with(&values, 1.0)?.with_noise(values::chapter3_load_noise_with(&values)?);
    let config = EnsembleConfig::new(paths, 0.0, &[0.5 * T_PDF, T_PDF], ctx.dt)?.seed(ctx.seed);
    let r = Ensemble::new(&det, Sra1, config)
        .initial_state(det.inner().rest_state())
        .run()?;
    let m = r.stats().moments(DELTA, 1);
    let reference = (m.std(), m.std_standard_error());
    let eta2 = values::CH3_LOAD_VARIANCE.sqrt() / values::CH3_MEAN_LOAD;
    let mut rows = vec![vec![
        "deterministic speed".to_string(),
        e_with_error(reference.0, reference.1),
        "1".to_string(),
    ]];
    for &step in drive_steps {
        let d: Vec<f64> = (0..paths)
            .map(|p| {
                ch3_readings::literal_delta(
                    &values,
                    (values::CH3_SPEED_VARIANCE, eta2),
                    (step, ctx.dt),
                    ctx.seed,
                    p,
                )
            })
            .collect::<Result<_, _>>()?;
        let mut m = Moments::default();
        for v in d {
            m.push(v);
        }
        let s = (m.std(), m.std_standard_error());
        let (q, q_se) = ratio(s, reference);
        rows.push(vec![
            format!("literal Δt = {step:e} s, r1 = 25 as the std"),
            e_with_error(s.0, s.1),
            with_error(q, q_se),
        ]);
    }
    print_table(
        &mut ctx.out,
        "kappa_literal_steps_fig3_6.md",
        &format!("Fig. 3.6 under the literal reading with r1 as the std: std δ(0.2 s), r2 = 2500, {paths} paths"),
        markdown_table(&["driving speed", "std δ (m)", "÷ deterministic"], &rows),
    )
}
