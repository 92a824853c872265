//! A design study of a spur gear pair under white-noise load, from its parameters to
//! figures and a summary table: how often the pair loses contact, how likely a safety
//! bound on the dynamic transmission error is passed within a time, how small the
//! probability of a far level is, and what spectrum a sensor on the mesh sees.
//!
//! The pair is the plain [`Pair`] ([`MY_PAIR`]) at the top of this file (REF-1's values, per unit
//! equivalent mass: `δ'' + c δ' + k(t) g(δ) = f0 + f1 cos Ωt + ξ(t)`): edit it for your
//! own, and the levels asked about in [`MY_BOUNDS`]. A new stage is a function and a
//! line in [`STAGES`]. One Monte Carlo ensemble (SRA1, started at rest) is run over a transient and a
//! stationary window; its paths are reduced as they finish (no path is saved). Stages, in
//! order (each prints its progress and adds rows to the summary table):
//!
//! 1. **gaussian** — the Gaussian solution (statistical linearisation) over the window:
//!    the mean and standard deviation of δ, and Rice's rate from its normal density.
//! 2. **ensemble** — the ensemble: the 2-D histogram of `(δ, δ̇)` pooled over the window,
//!    the up-crossings counted at each level between outputs, the first passage of the
//!    safety bound (`ensemble::Exceedance`), and the Welch PSDs of δ and of the mesh
//!    force (`analysis::WelchPsd`).
//! 3. **crossings** — the crossing rate `ν⁺(b)` against the level by Rice's formula
//!    (`analysis::CrossingRate`) from the histogram and from the Gaussian solution, beside
//!    the counted rates with their standard errors; figure `crossing_rate.svg` (log y),
//!    the contact-loss level `δ = b` and the safety bound marked.
//! 4. **path integration** — the same first passage by grid path integration with an
//!    absorbing boundary (`PathIntegration::first_passage`), from the Gaussian solution at
//!    the window's start (about 40 s; `--no-pi` leaves it out). It absorbs at its steps
//!    (a tenth of the mesh period), so it counts fewer first passages than Monte Carlo
//!    watching every output (`docs/analyses.md` measures the difference).
//! 5. **first passage** — `P(T ≤ t)` of the safety bound by Monte Carlo with its 95 %
//!    Wilson band, and the Poisson estimate `1 − exp(−ν⁺ t)` from both Rice rates
//!    (`analysis::poisson_survival`), beside path integration; figure `first_passage.svg`.
//! 6. **rare event** — the probability that the amplitude about the static deflection
//!    passes a far level within a short time, by adaptive multilevel splitting (`ensemble::Splitting`), with its relative standard error and
//!    its cost against crude Monte Carlo.
//! 7. **spectra** — the one-sided PSDs `G(f)` ((unit)²/Hz, `Σ G df` the variance) of δ and
//!    of the mesh force, with the mesh-frequency harmonics identified
//!    (`Spectrum::harmonics`) and marked; figures `psd_delta.svg`, `psd_force.svg`.
//! 8. **frequency response** — the pair swept over the mesh frequency (0.4 to 2.8 times
//!    its own, `studies::SpeedSweep`), up and down, each speed continued from the previous
//!    one's attractor: DTE RMS and peak-to-peak, dynamic factor, response period, contact
//!    loss, the jumps and the hysteresis between the sweeps; with noise, an ensemble per
//!    speed from the deterministic attractor and the Gaussian estimate; figure
//!    `frequency_response.svg`, table `frequency_response.csv`.
//!
//! The summary table is printed and written to `summary.csv` (quantity, value, standard
//! error, unit, method); every figure has its CSV beside it. Output goes to
//! `target/geardyn-output/design_study/` (`--out DIR`).
//!
//!     cargo run --release --example design_study [-- --paths N] [--seed S] [--out DIR] [--quick]
//!                                                 [--no-pi]
//!
//! Defaults: 200 paths (seed 15), the window [8, 400] ms after a start at rest, outputs
//! every 10 µs, SRA1 at 1 µs, Welch segments of 16 384 samples (6.1 Hz bins), splitting with
//! 100 paths × 40 replicas, a speed sweep of 40 speeds with 100 paths each over 0.1 s;
//! `--quick` runs 48 paths over [8, 40] ms (98 Hz bins, 50 × 4; 12 speeds × 16 paths).
//! The default run takes 39 s on 2 idle cores (58 s of CPU; 2026-12-17).

mod support;

use std::time::Instant;

use clap::Parser;
use geardyn::analysis::{
    poisson_survival, CrossingRate, Line, Proportion, Spectrum, Welch, WelchPsd,
};
use geardyn::ensemble::{Ensemble, EnsembleConfig, Exceedance, Histogram2d, Splitting};
use geardyn::excitation::{Constant, FourierSeries, Harmonic, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{DormandPrinceOptions, Tolerances};
use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    BivariateNormal, Density, FirstPassage, Gaussian, GaussianForm, GaussianSolution, Jacobian,
    PathIntegration, PhaseGrid, PiOptions, Timing,
};
use geardyn::studies::{NoisyOptions, SpeedSweep};
use geardyn::system::{LoadInput, LoadNoise, State, WenYang};
use support::cli::Common;
use support::design::{rows_csv, rows_text, run_stages, Row, Stage, WindowStats};
use support::sweep_figure::{frequency_response_csv, frequency_response_figure};
use support::{line_figure, line_figure_log_y, Error, Output, Series, Style};

/// The gear pair, per unit equivalent mass (SI units): edit these for your own pair.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// Double-tooth mesh stiffness `k1` per unit mass (1/s²).
    pub k_double: f64,
    /// Single-tooth mesh stiffness `k2` per unit mass (1/s²).
    pub k_single: f64,
    /// Mesh period `T_m` (s).
    pub mesh_period: f64,
    /// The fraction of the mesh period in double-tooth contact (contact ratio − 1).
    pub double_fraction: f64,
    /// Viscous damping per unit mass `c` (1/s).
    pub damping: f64,
    /// Backlash half-gap `b` (m): contact is lost when `δ < b`.
    pub backlash: f64,
    /// Mean load per unit mass `f0` (m/s²).
    pub f0: f64,
    /// Load fluctuation amplitude `f1` (m/s²).
    pub f1: f64,
    /// Load fluctuation frequency `Ω` (rad/s); also the shaft frequency whose sidebands
    /// are looked for.
    pub omega: f64,
    /// White-noise intensity `r` of the load (m²/s³): `E ξ(t) ξ(t + τ) = r δ(τ)`.
    pub intensity: f64,
}

/// REF-1 (`geardyn::presets::ref1`).
pub const MY_PAIR: Pair = Pair {
    k_double: 8.0e8,
    k_single: 4.5e8,
    mesh_period: 4.0e-4,
    double_fraction: 0.6,
    damping: 2.0e3,
    backlash: 5.0e-5,
    f0: 3.0e4,
    f1: 2.0e3,
    omega: 100.0,
    intensity: 1.0e3,
};

/// The levels the study asks about (m).
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    /// A safety bound on δ: its first passage is estimated by Monte Carlo.
    pub safety: f64,
    /// A far level of the amplitude `√((δ − δ_s)² + (δ̇/ω̄)²)` about the static deflection
    /// `δ_s = b + f0/k̄` (`k̄` the mean mesh stiffness, `ω̄ = √k̄`): its small probability
    /// within [`Bounds::far_within`] is estimated by splitting.
    pub far: f64,
    /// The horizon of the far level's probability (s).
    pub far_within: f64,
}

/// REF-1's (mean δ ≈ 96 µm, σ_δ ≈ 35 µm): a safety bound passed a few times a second, a
/// far level whose probability within 5 ms is small.
pub const MY_BOUNDS: Bounds = Bounds {
    safety: 2.45e-4,
    far: 2.1e-4,
    far_within: 5e-3,
};

/// Path-integration grid nodes `(δ, δ̇)` and operators per mesh period.
const PI_NODES: (usize, usize) = (121, 101);
const PI_PHASES: usize = 10;

type Model = LoadNoise<WenYang<SquareWave, FourierSeries>>;

impl Pair {
    /// The model, built from the library's parts as `presets::ref1` does.
    fn model(&self) -> Result<Model, Error> {
        let k = SquareWave::new(
            self.k_double,
            self.k_single,
            self.mesh_period,
            self.double_fraction,
        )?;
        let load = FourierSeries::cosine(self.f0, &[Harmonic::new(self.f1, self.omega, 0.0)?])?;
        Ok(WenYang::new(
            k,
            ViscousDamping::new(self.damping)?,
            Backlash::new(self.backlash)?,
            load,
        )
        .with_noise(WhiteNoise::from_intensity(self.intensity)?))
    }

    /// The pair at mesh frequency `f` (Hz) with noise intensity `r`, and its mesh period
    /// (the stroboscopic period of the sweep). The load is the mean `f0`: the fluctuation
    /// `f1 cos Ωt` does not repeat with the mesh period, so with it the response has no
    /// stroboscopic period to follow from speed to speed.
    fn at_mesh_frequency(&self, f: f64, r: f64) -> geardyn::Result<(Model, f64)> {
        let period = 1.0 / f;
        let k = SquareWave::new(self.k_double, self.k_single, period, self.double_fraction)?;
        let sys = WenYang::new(
            k,
            ViscousDamping::new(self.damping)?,
            Backlash::new(self.backlash)?,
            FourierSeries::cosine(self.f0, &[])?,
        )
        .with_noise(WhiteNoise::from_intensity(r)?);
        Ok((sys, period))
    }
}

/// The design study: crossings, first passage, a rare event and spectra of a gear pair.
#[derive(Parser, Debug)]
#[command(name = "design_study")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// A small, fast run (48 paths, a 32 ms window): for a first look
    #[arg(long)]
    quick: bool,
    /// Leave out the grid path integration of the first passage
    #[arg(long)]
    no_pi: bool,
}

/// The sizes of the run.
struct Setup {
    paths: u64,
    seed: u64,
    /// SRA1 step (s).
    dt: f64,
    /// Output spacing (s), also the Welch sample interval.
    out_dt: f64,
    /// Start of the stationary window (s, after the start at rest).
    t_start: f64,
    /// End of the window (s).
    t_end: f64,
    /// Welch segment (samples).
    segment: usize,
    /// Splitting: particles and replicas.
    particles: usize,
    replicas: usize,
    /// Speed sweep: speeds, paths per speed, time per speed of each noisy path (s).
    speeds: usize,
    sweep_paths: u64,
    sweep_horizon: f64,
}

/// What the stages share.
struct Ctx {
    pair: Pair,
    bounds: Bounds,
    model: Model,
    setup: Setup,
    out: Output,
    /// The output grid.
    grid: Vec<f64>,
    /// The levels of the crossing-rate figure (m).
    levels: Vec<f64>,
    /// The Gaussian solution's standard deviation of δ over the window (m).
    sd: f64,
    /// The Gaussian solution's normal densities over the window.
    normals: Vec<BivariateNormal>,
    /// The ensemble's reductions.
    window: Option<WindowStats>,
    exceed: Option<Exceedance>,
    psd_delta: Option<Spectrum>,
    psd_force: Option<Spectrum>,
    /// The first passage by path integration (`None`: not run).
    pi: Option<FirstPassage>,
    /// Whether to run path integration.
    run_pi: bool,
}

impl Ctx {
    fn duration(&self) -> f64 {
        self.setup.t_end - self.setup.t_start
    }
    /// The time average of the Gaussian rate of up-crossings of `b` over the window.
    fn gaussian_rate(&self, b: f64) -> Result<f64, Error> {
        let mut s = 0.0;
        for n in &self.normals {
            s += n.upcrossing_rate(b)?;
        }
        Ok(s / self.normals.len() as f64)
    }
    /// The window statistics (taken out; put back with `ctx.window = Some(w)`).
    fn take_window(&mut self) -> Result<WindowStats, Error> {
        self.window
            .take()
            .ok_or_else(|| "the ensemble stage has not run".into())
    }
}

/// The stages in order: a new one is a function and a line here.
const STAGES: &[Stage<Ctx>] = &[
    Stage {
        name: "gaussian",
        run: gaussian,
    },
    Stage {
        name: "ensemble",
        run: ensemble,
    },
    Stage {
        name: "crossings",
        run: crossings,
    },
    Stage {
        name: "path integration",
        run: path_integration,
    },
    Stage {
        name: "first passage",
        run: first_passage,
    },
    Stage {
        name: "rare event",
        run: rare_event,
    },
    Stage {
        name: "spectra",
        run: spectra,
    },
    Stage {
        name: "frequency response",
        run: frequency_response,
    },
];

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(&cli) {
        eprintln!("design_study: {e}");
        std::process::exit(1);
    }
}

fn run(cli: &Cli) -> Result<(), Error> {
    let t_all = Instant::now();
    let c = &cli.common;
    let quick = cli.quick;
    let setup = Setup {
        paths: c.paths_or(if quick { 48 } else { 200 }, 1000),
        seed: c.seed_or(15),
        dt: 1e-6,
        out_dt: 1e-5,
        t_start: 8e-3,
        t_end: if quick { 40e-3 } else { 0.4 },
        // 6.1 Hz bins resolve the shaft sidebands (Ω/2π = 15.9 Hz for REF-1); 1024 (98 Hz)
        // under --quick
        segment: if quick { 1024 } else { 16384 },
        particles: if quick { 50 } else { 100 },
        replicas: if quick { 4 } else { 40 },
        speeds: if quick { 12 } else { 40 },
        sweep_paths: if quick { 16 } else { 100 },
        sweep_horizon: if quick { 0.02 } else { 0.1 },
    };
    let pair = MY_PAIR;
    let outputs = ((setup.t_end - setup.t_start) / setup.out_dt).round() as usize + 1;
    let grid: Vec<f64> = (0..outputs)
        .map(|i| setup.t_start + i as f64 * setup.out_dt)
        .collect();
    let mut ctx = Ctx {
        model: pair.model()?,
        pair,
        bounds: MY_BOUNDS,
        out: Output::new(c.out_dir("design_study"))?,
        setup,
        grid,
        levels: Vec::new(),
        sd: f64::NAN,
        normals: Vec::new(),
        window: None,
        exceed: None,
        psd_delta: None,
        psd_force: None,
        pi: None,
        run_pi: !cli.no_pi,
    };
    println!(
        "design study: {} paths, window [{:.0}, {:.0}] ms, seed {}",
        ctx.setup.paths,
        1e3 * ctx.setup.t_start,
        1e3 * ctx.setup.t_end,
        ctx.setup.seed
    );
    let rows = run_stages(&mut ctx, STAGES)?;
    println!("\n{}", rows_text(&rows));
    ctx.out.write("summary.csv", &rows_csv(&rows))?;
    ctx.out.list();
    println!("total {:.1} s", t_all.elapsed().as_secs_f64());
    Ok(())
}

/// The Gaussian solution (statistical linearisation) of the pair from rest at `times`.
fn gaussian_at(ctx: &Ctx, times: &[f64]) -> Result<GaussianSolution, Error> {
    Ok(Gaussian::new(ctx.setup.dt)?
        .with_form(GaussianForm::Statistical)
        .solve(
            &ctx.model,
            0.0,
            State::<2>::zeros(),
            Matrix2::zeros(),
            times,
        )?)
}

/// The Gaussian solution (statistical linearisation) from rest, at 200 times over the
/// window; the levels of the crossing figure from its mean and standard deviation.
fn gaussian(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let (t0, t1) = (ctx.setup.t_start, ctx.setup.t_end);
    let times: Vec<f64> = (0..200)
        .map(|i| t0 + (i as f64 + 0.5) * (t1 - t0) / 200.0)
        .collect();
    let sol = gaussian_at(ctx, &times)?;
    ctx.normals = sol
        .points()
        .iter()
        .map(|p| p.normal())
        .collect::<Result<_, _>>()?;
    let n = ctx.normals.len() as f64;
    let mean = sol.points().iter().map(|p| p.mean()[0]).sum::<f64>() / n;
    // the window's variance: the mean of the variances plus the variance of the means
    let var = sol
        .points()
        .iter()
        .map(|p| p.var_x() + (p.mean()[0] - mean).powi(2))
        .sum::<f64>()
        / n;
    let sd = var.sqrt();
    ctx.levels = (0..=48)
        .map(|i| mean - 4.0 * sd + i as f64 * 0.25 * sd)
        .collect();
    ctx.sd = sd;
    println!("  Gaussian: mean δ {mean:.4e} m, σ_δ {sd:.4e} m");
    Ok(vec![
        Row::new(
            "mean δ over the window",
            mean,
            f64::NAN,
            "m",
            "Gaussian solution",
        ),
        Row::new(
            "σ_δ over the window",
            sd,
            f64::NAN,
            "m",
            "Gaussian solution",
        ),
    ])
}

/// The ensemble and its reductions.
fn ensemble(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let s = &ctx.setup;
    let (lo, hi) = (ctx.levels[0], ctx.levels[ctx.levels.len() - 1]);
    let sd = ctx.sd;
    let sv = ctx.normals.iter().map(|n| n.std_v()).fold(0.0, f64::max);
    // (δ, δ̇) over the levels ± 2 σ_δ and ± 7 σ_δ̇ (the Gaussian solution's): 128 × 64 cells
    let joint = Histogram2d::new(
        (lo - 2.0 * sd, hi + 2.0 * sd, 128),
        (-7.0 * sv, 7.0 * sv, 64),
    )?;
    let mut levels = ctx.levels.clone();
    levels.extend([ctx.pair.backlash, ctx.bounds.safety]);
    let welch = Welch::new(s.segment, s.out_dt)?;
    let reduction = (
        (
            WindowStats::new(joint, &levels),
            Exceedance::new(0, ctx.bounds.safety, ctx.grid.len())?,
        ),
        (
            WelchPsd::new(0, &ctx.grid, welch.clone())?,
            WelchPsd::new(2, &ctx.grid, welch)?,
        ),
    );
    let config = EnsembleConfig::new(s.paths, 0.0, &ctx.grid, s.dt)?.seed(s.seed);
    let progress = support::Progress::new("ensemble", s.paths);
    let update = |d, t| progress.update(d, t);
    let (_, ((window, exceed), (psd_d, psd_f))) = Ensemble::new(&ctx.model, Sra1, config)
        .progress(&update)
        .run_with(reduction)?;
    let secs = progress.finish();
    println!(
        "  ensemble: {} paths in {secs:.1} s ({:.2e} path-steps/s)",
        window.paths,
        window.paths as f64 * s.t_end / s.dt / secs
    );
    let (m, m_se, sd) = window.delta_moments();
    ctx.psd_delta = Some(psd_d.spectrum()?);
    ctx.psd_force = Some(psd_f.spectrum()?);
    ctx.window = Some(window);
    ctx.exceed = Some(exceed);
    Ok(vec![
        Row::new("mean δ over the window", m, m_se, "m", "Monte Carlo"),
        Row::new(
            "σ_δ over the window",
            sd,
            f64::NAN,
            "m",
            "Monte Carlo (pooled)",
        ),
    ])
}

/// Rice's rate against the level: from the histogram, the Gaussian solution, and counted.
fn crossings(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let w = ctx.take_window()?;
    let hist = w.joint.clone();
    let duration = ctx.duration() - ctx.setup.out_dt;
    let n = ctx.levels.len();
    let (mut rice_h, mut rice_g, mut counted, mut se) = (vec![], vec![], vec![], vec![]);
    for (j, &b) in w.levels.iter().enumerate() {
        rice_h.push(hist.upcrossing_rate(b)?);
        rice_g.push(ctx.gaussian_rate(b)?);
        let (r, e) = w.rate(j, duration);
        counted.push(r);
        se.push(e);
    }
    let levels = &w.levels[..n];
    ctx.out.csv(
        "crossing_rate.csv",
        &[
            "level_m",
            "rice_histogram_per_s",
            "rice_gaussian_per_s",
            "counted_per_s",
            "counted_se_per_s",
        ],
        &[levels, &rice_h[..n], &rice_g[..n], &counted[..n], &se[..n]],
    )?;
    // drawn down to 1e-3 /s (a rate of once in a quarter of an hour); the CSV has them all
    let shown = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .map(|&r| if r >= 1e-3 { r } else { f64::NAN })
            .collect()
    };
    let (rice_h_s, rice_g_s) = (shown(&rice_h[..n]), shown(&rice_g[..n]));
    let top = rice_g[..n]
        .iter()
        .chain(&counted[..n])
        .fold(0.0f64, |a, &b| a.max(b));
    let mark = |x: f64| [x, x];
    let span = [1e-3, top];
    let (lo_bars, hi_bars): (Vec<f64>, Vec<f64>) = counted[..n]
        .iter()
        .zip(&se[..n])
        .map(|(r, e)| (r - 2.0 * e, r + 2.0 * e))
        .unzip();
    let series = [
        Series::line("Rice, ensemble histogram", levels, &rice_h_s, 0),
        Series::line("Rice, Gaussian solution", levels, &rice_g_s, 1).styled(Style::Dashed),
        Series::points("counted ± 2 SE", levels, &lo_bars, 7).styled(Style::Marks),
        Series::points("", levels, &hi_bars, 7).styled(Style::Marks),
        Series::points("counted (Monte Carlo)", levels, &counted[..n], 2),
        Series::line("contact loss δ = b", &mark(ctx.pair.backlash), &span, 3)
            .styled(Style::Dashed),
        Series::line("safety bound", &mark(ctx.bounds.safety), &span, 4).styled(Style::Dashed),
    ];
    let path = ctx.out.path("crossing_rate.svg");
    line_figure_log_y(
        &path,
        "Up-crossing rate against level",
        "level δ (m)",
        "ν⁺ (1/s)",
        &series,
    )?;
    let mut rows = Vec::new();
    for (j, name) in [(n, "contact loss δ = b"), (n + 1, "safety bound")] {
        let what = format!("up-crossing rate of {name}");
        rows.push(Row::new(
            &what,
            rice_h[j],
            f64::NAN,
            "1/s",
            "Rice, ensemble histogram",
        ));
        rows.push(Row::new(
            &what,
            rice_g[j],
            f64::NAN,
            "1/s",
            "Rice, Gaussian solution",
        ));
        rows.push(Row::new(
            &what,
            counted[j],
            se[j],
            "1/s",
            "counted, Monte Carlo",
        ));
        println!(
            "  ν⁺({name}): Rice histogram {:.4e}, Gaussian {:.4e}, counted {:.4e} ± {:.1e} 1/s",
            rice_h[j], rice_g[j], counted[j], se[j]
        );
    }
    ctx.window = Some(w);
    Ok(rows)
}

/// The first passage of the safety bound by grid path integration with an absorbing
/// boundary, from the Gaussian solution at the window's start: one operator per phase step
/// of the mesh period carries the drift with the mean load `f0`; `f1 cos Ωt` enters by
/// variation of constants, linearised about the mean (`PiOptions::forcing_linearised`).
fn path_integration(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    if !ctx.run_pi {
        println!("  left out (--no-pi)");
        return Ok(Vec::new());
    }
    let p = ctx.pair;
    let t0 = ctx.setup.t_start;
    let mean_load = WenYang::new(
        SquareWave::new(p.k_double, p.k_single, p.mesh_period, p.double_fraction)?,
        ViscousDamping::new(p.damping)?,
        Backlash::new(p.backlash)?,
        Constant::new(p.f0)?,
    )
    .with_noise(WhiteNoise::from_intensity(p.intensity)?);
    let start = gaussian_at(ctx, &[t0])?;
    let start = start.points()[0].normal()?;
    let (m, sd) = (start.mean()[0], ctx.sd);
    let sv = ctx.normals.iter().map(|n| n.std_v()).fold(0.0, f64::max);
    let b = ctx.bounds.safety;
    let grid = PhaseGrid::new(
        (m - 7.0 * sd, b + 0.5 * sd),
        PI_NODES.0,
        (-7.0 * sv, 7.0 * sv),
        PI_NODES.1,
    )?;
    let dt = p.mesh_period / PI_PHASES as f64;
    let opts = PiOptions::new()
        .jacobian(Jacobian::Liouville)
        .forcing_linearised(Harmonic::new(p.f1, p.omega, 0.0)?, State::<2>::new(m, 0.0))?;
    let t = Instant::now();
    let pi = PathIntegration::new(
        &mean_load,
        grid,
        t0,
        dt,
        Timing::Periodic {
            period: p.mesh_period,
        },
        opts,
    )?;
    let build = t.elapsed().as_secs_f64();
    let mut st = pi.start(Density::from_normal(grid, &start)?)?;
    let steps = ((ctx.setup.t_end - t0) / dt).round() as u64;
    let t = Instant::now();
    let fp = pi.first_passage(&mut st, b, steps)?;
    println!(
        "  {} × {} nodes, Δt = {:.1e} s, {} operators: built in {build:.1} s, {steps} steps in {:.1} s",
        PI_NODES.0,
        PI_NODES.1,
        dt,
        pi.operators(),
        t.elapsed().as_secs_f64()
    );
    ctx.pi = Some(fp);
    Ok(Vec::new())
}

/// `P(T ≤ t)` of the safety bound: Monte Carlo with its Wilson band, Poisson from Rice.
fn first_passage(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let ex = ctx.exceed.take().ok_or("the ensemble stage has not run")?;
    let w = ctx.take_window()?;
    let n = ex.paths();
    let b = ctx.bounds.safety;
    let hist = w.joint.clone();
    ctx.window = Some(w);
    let (nu_h, nu_g) = (hist.upcrossing_rate(b)?, ctx.gaussian_rate(b)?);
    let t: Vec<f64> = ctx.grid.iter().map(|g| g - ctx.setup.t_start).collect();
    let (mut p, mut lo, mut hi, mut pois_h, mut pois_g) = (vec![], vec![], vec![], vec![], vec![]);
    let mut crossed = 0u64;
    for (g, &k) in ex.first_passage().iter().enumerate() {
        crossed += k;
        p.push(crossed as f64 / n as f64);
        let (a, c) = Proportion::from_counts(crossed, n)?.wilson(1.96)?;
        lo.push(a);
        hi.push(c);
        pois_h.push(1.0 - poisson_survival(nu_h, t[g])?);
        pois_g.push(1.0 - poisson_survival(nu_g, t[g])?);
    }
    ctx.out.csv(
        "first_passage.csv",
        &[
            "t_s",
            "mc_probability",
            "wilson95_low",
            "wilson95_high",
            "poisson_rice_histogram",
            "poisson_rice_gaussian",
        ],
        &[&t, &p, &lo, &hi, &pois_h, &pois_g],
    )?;
    let mut series = vec![
        Series::line("Monte Carlo", &t, &p, 0),
        Series::line("95 % Wilson band", &t, &lo, 7).styled(Style::Thin),
        Series::line("", &t, &hi, 7).styled(Style::Thin),
        Series::line("Poisson, Rice (histogram)", &t, &pois_h, 1).styled(Style::Dashed),
        Series::line("Poisson, Rice (Gaussian)", &t, &pois_g, 2).styled(Style::Dashed),
    ];
    let mut pi_row = Vec::new();
    if let Some(fp) = &ctx.pi {
        let tp: Vec<f64> = fp.times.iter().map(|x| x - ctx.setup.t_start).collect();
        let crossed = fp.crossed();
        ctx.out.csv(
            "first_passage_pi.csv",
            &["t_s", "pi_probability"],
            &[&tp, &crossed],
        )?;
        series.push(Series::line("path integration", &tp, &crossed, 3));
        pi_row.push(Row::new(
            &format!(
                "P(first passage of the safety bound within {:.0} ms)",
                1e3 * tp[tp.len() - 1]
            ),
            crossed[crossed.len() - 1],
            f64::NAN,
            "1",
            "path integration, absorbing boundary",
        ));
    }
    let path = ctx.out.path("first_passage.svg");
    line_figure(
        &path,
        "First passage of the safety bound",
        "t (s)",
        "P(T ≤ t)",
        &series,
        true,
    )?;
    ctx.exceed = Some(ex);
    let last = p.len() - 1;
    let se = (p[last] * (1.0 - p[last]) / n as f64).sqrt();
    let what = format!(
        "P(first passage of the safety bound within {:.0} ms)",
        1e3 * t[last]
    );
    println!(
        "  {what}: Monte Carlo {:.4} ± {se:.4}, Poisson (histogram) {:.4}, (Gaussian) {:.4}",
        p[last], pois_h[last], pois_g[last]
    );
    if let Some(r) = pi_row.first() {
        println!("  path integration: {:.4}", r.value);
    }
    Ok([
        Row::new(&what, p[last], se, "1", "Monte Carlo (binomial SE)"),
        Row::new(
            &what,
            pois_h[last],
            f64::NAN,
            "1",
            "Poisson, Rice (histogram)",
        ),
        Row::new(
            &what,
            pois_g[last],
            f64::NAN,
            "1",
            "Poisson, Rice (Gaussian)",
        ),
    ]
    .into_iter()
    .chain(pi_row)
    .collect())
}

/// The far level's probability by adaptive multilevel splitting, from the window's mean
/// state.
fn rare_event(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let s = &ctx.setup;
    let start = ctx.normals[0].mean();
    let t0 = s.t_start;
    // the amplitude about the static deflection in the energy norm of the mean mesh
    // stiffness: it grows along every route to a large excursion (through contact loss and
    // impact as well as in contact), which δ itself does not
    let p = ctx.pair;
    let k_mean = p.double_fraction * p.k_double + (1.0 - p.double_fraction) * p.k_single;
    let (static_delta, omega) = (p.backlash + p.f0 / k_mean, k_mean.sqrt());
    let amplitude =
        move |x: &State<2>| ((x[0] - static_delta).powi(2) + (x[1] / omega).powi(2)).sqrt();
    let r = Splitting::new(
        s.particles,
        t0,
        t0 + ctx.bounds.far_within,
        s.dt,
        ctx.bounds.far,
    )?
    .replicas(s.replicas)?
    .seed(s.seed + 1)
    .run(
        &ctx.model,
        Sra1,
        State::<2>::new(start[0], start[1]),
        |_t, x| amplitude(x),
    )?;
    let what = format!(
        "P(amplitude > {:.2e} m within {:.0} ms)",
        ctx.bounds.far,
        1e3 * ctx.bounds.far_within
    );
    let cost = r.steps as f64 / r.crude_steps();
    println!(
        "  {what}: {:.3e} ± {:.2e} ({:.1} % relative), {} steps, {cost:.2e} of crude Monte Carlo",
        r.probability,
        r.std_error,
        100.0 * r.relative_error(),
        r.steps
    );
    Ok(vec![
        Row::new(
            &what,
            r.probability,
            r.std_error,
            "1",
            "multilevel splitting",
        ),
        Row::new(
            "  its relative standard error",
            r.relative_error(),
            f64::NAN,
            "1",
            "multilevel splitting",
        ),
        Row::new(
            "  its cost / crude Monte Carlo's",
            cost,
            f64::NAN,
            "1",
            "scheme steps",
        ),
    ])
}

/// The PSDs of δ and of the mesh force, with the mesh harmonics marked.
fn spectra(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let f_mesh = 1.0 / ctx.pair.mesh_period;
    let f_shaft = ctx.pair.omega / (2.0 * std::f64::consts::PI);
    let mut rows = Vec::new();
    for (which, name, unit, sq) in [
        (0, "δ", "m", "m²/Hz"),
        (1, "mesh force per unit mass", "m/s²", "(m/s²)²/Hz"),
    ] {
        let s = if which == 0 {
            ctx.psd_delta.clone()
        } else {
            ctx.psd_force.clone()
        };
        let s = s.ok_or("the ensemble stage has not run")?;
        let df = s.resolution();
        // sidebands n f_mesh ± f_shaft only where the bins resolve them
        let side = (df < 0.5 * f_shaft).then_some(f_shaft);
        let orders = 6;
        let lines: Vec<Line> = s.harmonics(f_mesh, orders, side, 1.5 * df)?;
        let f = s.frequencies();
        let keep = f
            .iter()
            .take_while(|&&x| x <= (f64::from(orders) + 0.5) * f_mesh)
            .count();
        let se = s
            .std_error()
            .map(|e| e.to_vec())
            .unwrap_or_else(|| vec![f64::NAN; f.len()]);
        let file = if which == 0 { "psd_delta" } else { "psd_force" };
        ctx.out.csv(
            &format!("{file}.csv"),
            &["f_hz", "one_sided_psd", "std_error"],
            &[&f, s.density(), &se],
        )?;
        let (lf, ld): (Vec<f64>, Vec<f64>) = lines.iter().map(|l| (l.frequency, l.density)).unzip();
        let ylabel = format!("G (one-sided) ({sq})");
        let series = [
            Series::line(
                &format!("G of {name}, Welch"),
                &f[1..keep],
                &s.density()[1..keep],
                0,
            ),
            Series::points(
                if side.is_some() {
                    "n f_m and n f_m ± Ω/2π"
                } else {
                    "mesh harmonics n f_m"
                },
                &lf,
                &ld,
                1,
            )
            .styled(Style::Marks),
        ];
        let path = ctx.out.path(&format!("{file}.svg"));
        line_figure_log_y(
            &path,
            &format!("PSD of {name}, mesh harmonics marked"),
            "f (Hz)",
            &ylabel,
            &series,
        )?;
        ctx.out.csv(
            &format!("{file}_lines.csv"),
            &[
                "order",
                "sideband",
                "nominal_hz",
                "frequency_hz",
                "one_sided_psd",
            ],
            &[
                &lines.iter().map(|l| f64::from(l.order)).collect::<Vec<_>>(),
                &lines
                    .iter()
                    .map(|l| f64::from(l.sideband))
                    .collect::<Vec<_>>(),
                &lines.iter().map(|l| l.nominal).collect::<Vec<_>>(),
                &lf,
                &ld,
            ],
        )?;
        println!(
            "  PSD of {name}: {} paths × {} segments, df = {df:.1} Hz; sidebands ± {f_shaft:.1} Hz {}",
            s.series(),
            s.segments(),
            if side.is_some() { "searched" } else { "not resolved (df > f_shaft / 2)" }
        );
        for l in lines.iter().filter(|l| l.sideband == 0) {
            let k = (l.frequency / df).round() as usize;
            println!(
                "    {} f_m = {:.0} Hz: found at {:.0} Hz, G = {:.3e} {sq}",
                l.order, l.nominal, l.frequency, l.density
            );
            if l.order <= 3 {
                rows.push(Row::new(
                    &format!("PSD of {name} at {} f_m ({:.0} Hz)", l.order, l.frequency),
                    l.density,
                    se.get(k).copied().unwrap_or(f64::NAN),
                    sq,
                    "Welch, one-sided",
                ));
            }
        }
        rows.push(Row::new(
            &format!("RMS of {name} (√Σ G df)"),
            s.variance().sqrt(),
            f64::NAN,
            unit,
            "Welch, one-sided",
        ));
    }
    Ok(rows)
}

/// The frequency response over speed (`studies::SpeedSweep`): mesh frequencies from 0.4 to
/// 2.8 times the pair's, swept up and down (each speed continued from the previous one's
/// attractor), an ensemble per speed started on the deterministic attractor, and the
/// Gaussian estimate; figure `frequency_response.svg`, table `frequency_response.csv`.
fn frequency_response(ctx: &mut Ctx) -> Result<Vec<Row>, Error> {
    let s = &ctx.setup;
    let pair = ctx.pair;
    let f_mesh = 1.0 / pair.mesh_period;
    let n = s.speeds;
    let speeds: Vec<f64> = (0..n)
        .map(|i| f_mesh * (0.4 + 2.4 * i as f64 / (n - 1) as f64))
        .collect();
    let sweep = SpeedSweep::new(&speeds)?
        .backlash(pair.backlash)?
        .samples_per_period(16)?;
    let k_mean =
        pair.double_fraction * pair.k_double + (1.0 - pair.double_fraction) * pair.k_single;
    let rest = State::<2>::new(pair.backlash + pair.f0 / k_mean, 0.0);
    let options = DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-15)?);
    let mut result = sweep.run_both(|f| pair.at_mesh_frequency(f, 0.0), rest, options)?;
    println!("  deterministic sweeps up and down at {n} speeds");
    let noise = NoisyOptions::new(s.sweep_paths, s.dt, s.sweep_horizon, 0.5 * s.sweep_horizon)?
        .seed(s.seed)
        .samples_per_period(8)?;
    let starts = result.attractors();
    result.noisy = sweep.ensemble(
        |f| pair.at_mesh_frequency(f, pair.intensity),
        Sra1,
        &noise,
        &starts,
    )?;
    println!(
        "  {} paths per speed over {} s",
        s.sweep_paths, s.sweep_horizon
    );
    let gaussian = Gaussian::new(s.dt)?.with_form(GaussianForm::Statistical);
    result.gaussian = sweep.gaussian(
        |f| pair.at_mesh_frequency(f, pair.intensity),
        &gaussian,
        &noise,
        &starts,
    )?;
    frequency_response_csv(&mut ctx.out, &result, "frequency_response.csv")?;
    let svg = ctx.out.path("frequency_response.svg");
    frequency_response_figure(&result, "mesh frequency (Hz)", &svg)?;

    let mut rows = Vec::new();
    for (name, branch) in [("up", &result.up), ("down", &result.down)] {
        let peak = branch
            .points
            .iter()
            .max_by(|a, b| a.stats.dte_rms.total_cmp(&b.stats.dte_rms))
            .ok_or("no speeds")?;
        rows.push(Row::new(
            &format!("largest DTE RMS, sweep {name}"),
            peak.stats.dte_rms,
            f64::NAN,
            "m",
            "speed sweep",
        ));
        rows.push(Row::new(
            &format!("  at mesh frequency, sweep {name}"),
            peak.speed,
            f64::NAN,
            "Hz",
            "speed sweep",
        ));
        let lost = branch
            .points
            .iter()
            .filter(|p| p.stats.contact.lost())
            .count();
        rows.push(Row::new(
            &format!("speeds with contact loss, sweep {name}"),
            lost as f64,
            f64::NAN,
            "",
            "speed sweep",
        ));
        for j in branch.jumps(1.5)? {
            rows.push(Row::new(
                &format!(
                    "jump, sweep {name}: RMS ratio from {:.0} to {:.0} Hz",
                    j.from, j.to
                ),
                j.rms_after / j.rms_before,
                f64::NAN,
                "",
                "speed sweep",
            ));
        }
    }
    let hysteresis = result.hysteresis(0.2)?;
    if let (Some(lo), Some(hi)) = (hysteresis.first(), hysteresis.last()) {
        rows.push(Row::new(
            "hysteresis from",
            *lo,
            f64::NAN,
            "Hz",
            "up against down sweep",
        ));
        rows.push(Row::new(
            "hysteresis to",
            *hi,
            f64::NAN,
            "Hz",
            "up against down sweep",
        ));
    }
    // the speed nearest the pair's own
    let i = (0..n)
        .min_by(|&a, &b| {
            (speeds[a] - f_mesh)
                .abs()
                .total_cmp(&(speeds[b] - f_mesh).abs())
        })
        .ok_or("no speeds")?;
    if let Some(z) = result.noisy.get(i) {
        rows.push(Row::new(
            &format!("DTE RMS with noise at {:.0} Hz", z.speed),
            z.dte_rms.mean,
            z.dte_rms.se,
            "m",
            "ensemble per speed",
        ));
        rows.push(Row::new(
            &format!("dynamic factor with noise at {:.0} Hz", z.speed),
            z.dynamic_factor.mean,
            z.dynamic_factor.se,
            "",
            "ensemble per speed",
        ));
    }
    if let Some(g) = result.gaussian.get(i) {
        rows.push(Row::new(
            &format!("DTE RMS, Gaussian estimate at {:.0} Hz", speeds[i]),
            g.rms,
            f64::NAN,
            "m",
            "statistical linearisation",
        ));
    }
    Ok(rows)
}
