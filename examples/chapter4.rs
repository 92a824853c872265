//! Chapter 4 case study (Section 4.4): the Gaussian solution (the thesis's frozen-path form
//! and statistical linearisation) and its fitted correction η(t) against a Monte Carlo
//! reference: Eq. 4.60 errors on the test window [0.35, 0.4] s, the cost table in the shape
//! of Table 4.2 for [0, 1.6] s, CSV series and SVG figures of the PDFs (Figs. 4.7, 4.8).
//!
//! `cargo run --release --example chapter4 [-- --paths N --train-paths N --cost-paths N
//! --dt DT --gauss-step H --out DIR --values identified|by-eye
//! --pinion-angle kinematic|with-displacement --check-dt --pi --pi-full --no-pi]`
//!
//! The omitted values are the identified ones (`cargo run --release --example calibrate`,
//! `docs/assumptions.md`); `--values by-eye` runs the earlier ones. Every number beside
//! the thesis's is also written to `comparison.csv`.
//!
//! `--check-dt` first runs 400 paths at `2 dt`, `dt` and `dt / 2` and prints the window
//! averages of the moments (the step-halving check of the Monte Carlo reference).
//!
//! Defaults: 2000 reference paths, 1000 training paths (independent seeds), SRA1 with
//! `dt = 2.5e-7 s` (`--dt`), Gaussian solutions with steps `1e-6 s` (`--gauss-step`),
//! 256 paths over [0, 1.6] s for the per-sample cost, output under
//! `target/geardyn-output/chapter4/`.
//!
//! Grid path integration (`PI_DEFAULT`; `--pi-full` for the finer `PI_FULL`, `--no-pi` to
//! skip it) starts at 0.1 s from the statistical-linearisation Gaussian; one operator per
//! phase step of the mesh period carries the drift with the mean load `f0`, and the
//! incommensurate harmonic `f1 cos φt` enters by variation of constants, linearised in
//! contact (`PiOptions::forcing_linearised`).
//! Its cost for [0, 1.6] s is the operator build plus the measured time per step times the
//! number of steps of [0, 1.6] s.

mod support;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::excitation::{Constant, Harmonic, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::mesh::MeshStiffness;
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    Density, Gaussian, GaussianForm, GaussianSolution, Jacobian, OneStepSpan, PathIntegration,
    PhaseGrid, PiOptions, PiRunReport, Timing,
};
use geardyn::presets;
use geardyn::studies::{Comparison, Tolerance};
use geardyn::system::{GeneralPair, LoadInput, State};
use plotters::prelude::*;
use support::ch4::THESIS_EQ_4_60;

/// Eq. 4.60: mean relative error in percent (NaN where a reference value is zero).
fn err(a: &[f64], b: &[f64]) -> f64 {
    geardyn::analysis::relative_average_error(a, b).unwrap_or(f64::NAN)
}

type BoxErr = Box<dyn std::error::Error>;

const USAGE: &str = "usage: chapter4 [--paths N] [--train-paths N] [--cost-paths N] [--dt DT] \
[--gauss-step H] [--out DIR] [--values identified|by-eye] [--pinion-angle kinematic|with-displacement] \
[--check-dt] [--pi] [--pi-full]

  --paths N            Monte Carlo reference paths (default 2000)
  --train-paths N      training paths for eta (default 1000)
  --cost-paths N       paths timed over [0, 1.6] s for Table 4.2 (default 256)
  --dt DT              SRA1 step in s (default 2.5e-7)
  --gauss-step H       Gaussian solver step in s (default 1e-6)
  --out DIR            output folder (default target/geardyn-output/chapter4)
  --values V           omitted values: identified (default) or by-eye
  --pinion-angle A     the angle L reads: kinematic (default) or with-displacement
  --check-dt           first compare the window moments at 2 dt, dt and dt/2
  --pi                 run grid path integration too (the by-eye values run it by default)
  --pi-full            the refined grid path integration (implies --pi)
  --no-pi              skip grid path integration";

const T_MARGINAL: f64 = 0.39;
const T_JOINT: f64 = 0.76;
const HORIZON: f64 = 1.6;
/// Half-width of the histogram and grid ranges, in standard deviations of the statistical
/// Gaussian solution about its mean (the union over the output times).
const RANGE_SIGMAS: f64 = 6.0;

/// `((x_lo, x_hi), (v_lo, v_hi))`: the union over `sol`'s points of mean ± [`RANGE_SIGMAS`] σ.
fn ranges(sol: &GaussianSolution) -> ((f64, f64), (f64, f64)) {
    let mut r = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    for p in sol.points() {
        let (m, sx, sv) = (p.mean(), RANGE_SIGMAS * p.std_x(), RANGE_SIGMAS * p.std_v());
        r.0 = (r.0 .0.min(m[0] - sx), r.0 .1.max(m[0] + sx));
        r.1 = (r.1 .0.min(m[1] - sv), r.1 .1.max(m[1] + sv));
    }
    r
}

/// Grid path integration settings: `nx × nv` nodes on the ranges of [`ranges`], `per` steps per
/// mesh period, RK4 sub-steps per step.
#[derive(Debug, Clone, Copy)]
struct PiConfig {
    nx: usize,
    nv: usize,
    per: usize,
    substeps: usize,
}

/// The default grid-PI run (within the example's two-minute budget on 2 cores).
const PI_DEFAULT: PiConfig = PiConfig {
    nx: 61,
    nv: 201,
    per: 25,
    substeps: 20,
};
/// `--pi-full`: the refined grid-PI run.
const PI_FULL: PiConfig = PiConfig {
    nx: 121,
    nv: 321,
    per: 50,
    substeps: 10,
};

/// When grid path integration starts, from the statistical-linearisation Gaussian (a delta
/// at rest cannot be represented on the grid). The variance forgets it at the rate
/// `c L ≈ 24 s⁻¹`: by 0.35 s to `e^{−6}`.
const PI_START: f64 = 0.1;

/// What the grid path-integration run gives back.
struct PiRun {
    /// μ1, μ2, σ1, σ2 at each output time of `grid` (NaN before `PI_START`).
    moments: Vec<[f64; 4]>,
    /// The density at 0.39 s and at 0.76 s.
    marginal: Density,
    joint: Density,
    report: PiRunReport,
    build: f64,
    run: f64,
    steps: u64,
    dt: f64,
    operators: usize,
    megabytes: f64,
    grid: PhaseGrid,
}

type Ch4 = geardyn::system::LoadNoise<
    GeneralPair<
        geardyn::system::FrictionCoefficients<geardyn::mesh::SquareWave>,
        geardyn::excitation::FourierSeries,
    >,
>;

/// Grid path integration of the case study from `PI_START` to the last output time: the
/// operators carry the mesh-periodic drift with the load's mean `f0`; the harmonic
/// `f1 cos φt` enters by variation of constants, linearised in contact
/// (`PiOptions::forcing_linearised`).
fn grid_pi(
    sys: &Ch4,
    cfg: PiConfig,
    grid: &[f64],
    i_marg: usize,
    i_joint: usize,
    (x_range, v_range): ((f64, f64), (f64, f64)),
) -> Result<PiRun, BoxErr> {
    let mean_load = GeneralPair::new(
        sys.inner().coefficients().clone(),
        Constant::new(presets::CH4_F0)?,
    )
    .with_noise(sys.noise());
    let tm = sys.inner().coefficients().stiffness().period()
        / sys.inner().coefficients().pinion().speed();
    let dt = tm / cfg.per as f64;
    let g = PhaseGrid::new(x_range, cfg.nx, v_range, cfg.nv)?;
    let start = Gaussian::new(1e-6)?
        .with_form(GaussianForm::Statistical)
        .solve(sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &[PI_START])?;
    let start = start.points()[0].normal()?;
    // ω_n Δt ≈ 5.6 in contact: Strang splitting would scale the response to f1 cos φt by
    // (θ/2) cot(θ/2) ≈ −7.7. By variation of constants about a state in contact (three
    // half-gaps: the mesh stiffness acts), the response is the contact dynamics' own.
    let b = sys.inner().coefficients().backlash().half_gap();
    let opts = PiOptions::new()
        .substeps(cfg.substeps)?
        .jacobian(Jacobian::Liouville)
        .forcing_linearised(
            Harmonic::new(presets::CH4_F1, presets::CH4_OMEGA, 0.0)?,
            State::<2>::new(3.0 * b, 0.0),
        )?;
    let t = Instant::now();
    let pi = PathIntegration::new(
        &mean_load,
        g,
        PI_START,
        dt,
        Timing::Periodic { period: tm },
        opts,
    )?;
    let build = t.elapsed().as_secs_f64();
    let mut st = pi.start(Density::from_normal(g, &start)?)?;
    let mut moments = vec![[f64::NAN; 4]; grid.len()];
    let (mut marginal, mut joint) = (None, None);
    let mut report = PiRunReport::default();
    let t = Instant::now();
    for (i, &ti) in grid.iter().enumerate() {
        let n = ((ti - PI_START) / dt).round() as u64;
        if n < st.steps() {
            continue;
        }
        let todo = n - st.steps();
        let r = pi.advance(&mut st, todo)?;
        report.steps += r.steps;
        report.max_lost = report.max_lost.max(r.max_lost);
        report.total_lost += r.total_lost;
        report.max_clipped = report.max_clipped.max(r.max_clipped);
        report.max_boundary = report.max_boundary.max(r.max_boundary);
        report.max_mass_error = report.max_mass_error.max(r.max_mass_error);
        let (m, c) = (st.density().mean(), st.density().covariance());
        moments[i] = [m[0], m[1], c[(0, 0)].sqrt(), c[(1, 1)].sqrt()];
        if i == i_marg {
            marginal = Some(st.density().clone());
        }
        if i == i_joint {
            joint = Some(st.density().clone());
        }
    }
    let run = t.elapsed().as_secs_f64();
    Ok(PiRun {
        moments,
        marginal: marginal.ok_or("0.39 s not reached")?,
        joint: joint.ok_or("0.76 s not reached")?,
        report,
        build,
        run,
        steps: st.steps(),
        dt,
        operators: pi.operators(),
        megabytes: pi.nonzeros() as f64 * 12e-6,
        grid: g,
    })
}

/// Linear interpolation of node values `f` on `lo + i h` at `x` (zero outside).
fn interp1(lo: f64, h: f64, f: &[f64], x: f64) -> f64 {
    let u = (x - lo) / h;
    if !(u >= 0.0 && u <= (f.len() - 1) as f64) {
        return 0.0;
    }
    let i = (u.floor() as usize).min(f.len() - 2);
    let t = u - i as f64;
    (1.0 - t) * f[i] + t * f[i + 1]
}

/// Bilinear interpolation of a grid density at `(x, v)` (zero outside).
fn interp2(d: &Density, x: f64, v: f64) -> f64 {
    let g = d.grid();
    let (u, w) = ((x - g.x(0)) / g.dx(), (v - g.v(0)) / g.dv());
    if !(u >= 0.0 && u <= (g.nx() - 1) as f64 && w >= 0.0 && w <= (g.nv() - 1) as f64) {
        return 0.0;
    }
    let (i, k) = (
        (u.floor() as usize).min(g.nx() - 2),
        (w.floor() as usize).min(g.nv() - 2),
    );
    let (a, b) = (u - i as f64, w - k as f64);
    let p = d.values();
    (1.0 - a) * (1.0 - b) * p[g.index(i, k)]
        + a * (1.0 - b) * p[g.index(i + 1, k)]
        + (1.0 - a) * b * p[g.index(i, k + 1)]
        + a * b * p[g.index(i + 1, k + 1)]
}

fn main() -> Result<(), BoxErr> {
    let cli = support::Cli::parse(
        USAGE,
        &[
            "--paths",
            "--train-paths",
            "--cost-paths",
            "--dt",
            "--gauss-step",
            "--out",
            "--values",
            "--pinion-angle",
        ],
        &["--check-dt", "--pi", "--pi-full", "--no-pi"],
    );
    let paths: u64 = cli.get("--paths", 2000);
    let train_paths: u64 = cli.get("--train-paths", 1000);
    let cost_paths: u64 = cli.get("--cost-paths", 256);
    let dt: f64 = cli.get("--dt", 2.5e-7);
    let gstep: f64 = cli.get("--gauss-step", 1e-6);
    let out: PathBuf = cli.get("--out", PathBuf::from("target/geardyn-output/chapter4"));
    let values_name: String = cli.get("--values", "identified".to_string());
    let angle: String = cli.get("--pinion-angle", "kinematic".to_string());
    cli.require(
        values_name == "identified" || values_name == "by-eye",
        "--values takes identified or by-eye",
    );
    cli.require(
        angle == "kinematic" || angle == "with-displacement",
        "--pinion-angle takes kinematic or with-displacement",
    );
    cli.require(
        paths >= 2 && train_paths >= 2 && cost_paths >= 1,
        "need at least 2 reference and 2 training paths",
    );
    cli.require(
        dt > 0.0 && gstep > 0.0,
        "--dt and --gauss-step must be positive",
    );
    let pi_full = cli.has("--pi-full");
    // At the identified values the pair is 3.6 times stiffer than the by-eye one and the
    // grid operators of PI_DEFAULT take longer than the rest of the study by far, so grid
    // path integration is opt-in there.
    let no_pi = cli.has("--no-pi")
        || !(cli.has("--pi")
            || pi_full
            || cli.get("--values", "identified".to_string()) == "by-eye");
    let pi_cfg = if pi_full { PI_FULL } else { PI_DEFAULT };
    std::fs::create_dir_all(&out)?;
    let form = if angle == "with-displacement" {
        presets::PinionAngleForm::WithDisplacement
    } else {
        presets::PinionAngleForm::Kinematic
    };
    let base = if values_name == "by-eye" {
        presets::chapter4_by_eye()?
    } else {
        presets::chapter4_with(&presets::Chapter4Values {
            pinion_angle: form,
            ..presets::Chapter4Values::IDENTIFIED
        })?
    };
    let sys = base.with_noise(WhiteNoise::from_intensity(presets::CH4_INTENSITY)?);
    let t_start = Instant::now();
    let stage = |what: &str| {
        eprintln!("[{:6.1} s] {what}", t_start.elapsed().as_secs_f64());
    };
    println!(
        "Chapter 4 case study: {} values, L reads the {} pinion angle; c = {:.4e} kg/s, k = {:.3e} / {:.3e} N/m, w1 = {} rad/s",
        values_name,
        angle,
        sys.inner().coefficients().damping().coefficient(),
        sys.inner().coefficients().stiffness().double_tooth(),
        sys.inner().coefficients().stiffness().single_tooth(),
        sys.inner().coefficients().pinion().speed()
    );
    if cli.has("--check-dt") {
        let g: Vec<f64> = (0..=50).map(|i| 0.35 + i as f64 * 1e-3).collect();
        for h in [2.0 * dt, dt, 0.5 * dt] {
            let t = Instant::now();
            let r = Ensemble::new(&sys, Sra1, EnsembleConfig::new(400, 0.0, &g, h)?.seed(11))
                .initial_state(State::<2>::zeros())
                .run()?;
            let s = r.stats();
            let avg = |f: &dyn Fn(usize) -> f64| (0..g.len()).map(f).sum::<f64>() / g.len() as f64;
            println!(
                "dt {h:e} (400 paths, {:.1} s): window averages mu1 {:.3e} (se {:.1e}), mu2 {:.3e} (se {:.1e}), sigma1 {:.4e}, sigma2 {:.4} (se of sigma ~3.5 %)",
                t.elapsed().as_secs_f64(),
                avg(&|i| s.moments(0, i).mean()),
                avg(&|i| s.moments(0, i).standard_error()),
                avg(&|i| s.moments(1, i).mean()),
                avg(&|i| s.moments(1, i).standard_error()),
                avg(&|i| s.moments(0, i).std()),
                avg(&|i| s.moments(1, i).std()),
            );
        }
    }

    // Output grid: every 1e-4 s on [0.25, 0.4] s, then the figure times.
    let windows = support::ch4::windows(&[T_JOINT]);
    let (grid, train, test) = (&windows.grid[..], &windows.train[..], &windows.test[..]);
    let i_marg = grid
        .iter()
        .position(|&t| (t - T_MARGINAL).abs() < 1e-9)
        .ok_or("0.39 s not on the grid")?;
    let i_joint = grid.len() - 1;

    // Gaussian solutions: the thesis's frozen-path form (propagated, and its one-step
    // covariance as printed) and statistical linearisation.
    stage("Gaussian solutions");
    let zero = Matrix2::zeros();
    let t = Instant::now();
    let thesis = Gaussian::new(gstep)?.solve(&sys, 0.0, State::<2>::zeros(), zero, grid);
    let t_thesis = t.elapsed().as_secs_f64();
    let one_step = Gaussian::new(gstep)?
        .with_form(GaussianForm::OneStep(OneStepSpan::SinceStart))
        .solve(&sys, 0.0, State::<2>::zeros(), zero, grid);
    let sl_solver = Gaussian::new(gstep)?.with_form(GaussianForm::Statistical);
    let t = Instant::now();
    let sl = sl_solver.solve(&sys, 0.0, State::<2>::zeros(), zero, grid)?;
    let t_sl = t.elapsed().as_secs_f64();
    let (x_range, v_range) = ranges(&sl);
    // The frozen form's blow-up, reported at a few early times.
    let probe = [0.01, 0.02, 0.05, 0.1];
    let thesis_probe = Gaussian::new(gstep)?.solve(&sys, 0.0, State::<2>::zeros(), zero, &probe);

    // Monte Carlo: training run (independent seed) and reference run.
    stage(&format!(
        "Monte Carlo training run: {train_paths} paths on [0, 0.3] s"
    ));
    let t = Instant::now();
    let train_grid: Vec<f64> = train.iter().map(|&i| grid[i]).collect();
    let mc_train = Ensemble::new(
        &sys,
        Sra1,
        EnsembleConfig::new(train_paths, 0.0, &train_grid, dt)?.seed(5),
    )
    .initial_state(State::<2>::zeros())
    .run()?;
    let t_train = t.elapsed().as_secs_f64();

    stage(&format!(
        "Monte Carlo reference run: {paths} paths on [0, {T_JOINT}] s"
    ));
    let t = Instant::now();
    let cfg = EnsembleConfig::new(paths, 0.0, grid, dt)?
        .seed(4)
        .histogram(0, x_range.0, x_range.1, 80)?
        .histogram(1, v_range.0, v_range.1, 80)?
        .histogram_2d((0, x_range.0, x_range.1, 40), (1, v_range.0, v_range.1, 40))?;
    let progress = support::Progress::new("reference", paths);
    let cb = |d, t| progress.update(d, t);
    let mc = Ensemble::new(&sys, Sra1, cfg)
        .initial_state(State::<2>::zeros())
        .progress(&cb)
        .run()?;
    progress.finish();
    let t_mc = t.elapsed().as_secs_f64();
    let s = mc.stats();

    // θ1 stochastic (§4.4.1): L reading θ1 = ω1 t + x / R_b1 against the kinematic angle,
    // the same paths (seed, noise) on the test window.
    let theta_paths = paths.min(500);
    stage(&format!(
        "θ1 stochastic against kinematic: {theta_paths} paths each, same seed"
    ));
    let test_grid: Vec<f64> = test.iter().map(|&i| grid[i]).collect();
    let theta_rows = if values_name == "identified" {
        let other = presets::chapter4_with(&presets::Chapter4Values {
            pinion_angle: match form {
                presets::PinionAngleForm::Kinematic => presets::PinionAngleForm::WithDisplacement,
                presets::PinionAngleForm::WithDisplacement => presets::PinionAngleForm::Kinematic,
            },
            ..presets::Chapter4Values::IDENTIFIED
        })?
        .with_noise(WhiteNoise::from_intensity(presets::CH4_INTENSITY)?);
        let all: Vec<usize> = (0..test_grid.len()).collect();
        let a = support::ch4::mc_moments(
            &support::ch4::monte_carlo(&sys, theta_paths, &test_grid, dt, 9)?,
            &all,
        );
        let b = support::ch4::mc_moments(
            &support::ch4::monte_carlo(&other, theta_paths, &test_grid, dt, 9)?,
            &all,
        );
        let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        Some(core::array::from_fn::<(f64, f64), 4, _>(|k| {
            (avg(&a[k]), avg(&b[k]))
        }))
    } else {
        None
    };

    // Grid path integration (after the Monte Carlo runs, so that its timing has the cores).
    let pi = if no_pi {
        None
    } else {
        stage("grid path integration");
        Some(grid_pi(
            &sys,
            pi_cfg,
            grid,
            i_marg,
            i_joint,
            (x_range, v_range),
        )?)
    };

    // Fit η (Eqs. 4.57–4.59) to the training run, on top of the statistical solution.
    let st = mc_train.stats();
    let (period, split) = support::ch4::eta_period(sys.inner());
    let t = Instant::now();
    // As the thesis (Fig. 4.3): the means need no correction; η on σ1, σ2.
    let fit = support::ch4::fit_correction(&sl, &windows, st, (period, split), false)?;
    let t_fit = t.elapsed().as_secs_f64();
    let corr = fit.correction();
    // The thesis's own base: η on the one-step covariance as printed.
    let one_step_corr = one_step.as_ref().ok().and_then(|base| {
        support::ch4::fit_correction(base, &windows, st, (period, split), false)
            .ok()
            .map(|f| f.correction())
    });

    // Eq. 4.60 on the test window.
    let all: Vec<usize> = (0..grid.len()).collect();
    let [mx, mv, sx, sv] = support::ch4::mc_moments(s, &all);
    let pick = |v: &[f64]| test.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let refs = [pick(&mx), pick(&mv), pick(&sx), pick(&sv)];
    let gauss_moms = |sol: &GaussianSolution| support::ch4::gaussian_moments(sol, test);
    let corr_moms = support::ch4::corrected_moments(&corr, &sl, test);
    let row = |m: &[Vec<f64>; 4]| -> [f64; 4] { core::array::from_fn(|k| err(&m[k], &refs[k])) };
    let mut table = String::new();
    let n_test = test.len();
    // Monte Carlo standard errors relative to the reference, averaged over the window.
    let se: [f64; 4] = {
        let avg =
            |f: &dyn Fn(usize) -> f64| test.iter().map(|&i| f(i)).sum::<f64>() / n_test as f64;
        let n = paths as f64;
        [
            avg(&|i| (s.moments(0, i).standard_error() / mx[i]).abs() * 100.0),
            avg(&|i| (s.moments(1, i).standard_error() / mv[i]).abs() * 100.0),
            avg(&|i| 100.0 / (2.0 * (n - 1.0)).sqrt() + 0.0 * sx[i]),
            avg(&|i| 100.0 / (2.0 * (n - 1.0)).sqrt() + 0.0 * sv[i]),
        ]
    };
    writeln!(
        table,
        "Chapter 4 case study: Eq. 4.60 average errors on [0.35, 0.4] s ({n_test} time points)"
    )?;
    writeln!(
        table,
        "Monte Carlo reference: {paths} paths, SRA1, dt = {dt:e} s (seed 4); Gaussian steps {gstep:e} s; η trained on [0.25, 0.3] s with {train_paths} independent paths (seed 5)"
    )?;
    writeln!(
        table,
        "{:<36} {:>10} {:>10} {:>10} {:>10}",
        "Eq. 4.60 error (%)", "mu1", "mu2", "sigma1", "sigma2"
    )?;
    let line = |t: &mut String, name: &str, r: [f64; 4]| -> std::fmt::Result {
        writeln!(
            t,
            "{:<36} {:>10.2} {:>10.2} {:>10.2} {:>10.2}",
            name, r[0], r[1], r[2], r[3]
        )
    };
    line(
        &mut table,
        "thesis (its corrected method)",
        [9.2, 2.25, 7.19, 5.28],
    )?;
    match &thesis {
        Ok(sol) => line(
            &mut table,
            "Gaussian, thesis form (frozen)",
            row(&gauss_moms(sol)),
        )?,
        Err(e) => writeln!(
            table,
            "{:<36} diverged: {e}",
            "Gaussian, thesis form (frozen)"
        )?,
    }
    line(
        &mut table,
        "Gaussian, statistical linearisation",
        row(&gauss_moms(&sl)),
    )?;
    line(&mut table, "statistical + η (corrected)", row(&corr_moms))?;
    let one_step_moms = one_step.as_ref().ok().map(gauss_moms);
    let one_step_corr_moms: Option<[Vec<f64>; 4]> =
        match (one_step.as_ref().ok(), one_step_corr.as_ref()) {
            (Some(base), Some(c)) => Some(core::array::from_fn(|k| {
                test.iter()
                    .map(|&i| c.moments(&base.points()[i])[k])
                    .collect()
            })),
            _ => None,
        };
    match (&one_step_moms, &one_step_corr_moms) {
        (Some(m), Some(c)) => {
            line(&mut table, "one-step, as printed (Eqs. 4.29-4.31)", row(m))?;
            line(&mut table, "one-step + η (the thesis's method)", row(c))?;
        }
        _ => writeln!(
            table,
            "{:<36} failed: {}",
            "one-step, as printed",
            one_step
                .as_ref()
                .err()
                .map_or("η fit failed".to_string(), |e| e.to_string())
        )?,
    }
    let pi_moms: Option<[Vec<f64>; 4]> = pi
        .as_ref()
        .map(|p| core::array::from_fn(|k| test.iter().map(|&i| p.moments[i][k]).collect()));
    match &pi_moms {
        Some(m) => line(&mut table, "grid path integration", row(m))?,
        None => writeln!(
            table,
            "{:<36} not run (--pi to run it)",
            "grid path integration"
        )?,
    }
    line(&mut table, "MC standard error (avg, % of ref)", se)?;
    if let Some(rows) = &theta_rows {
        let other = if angle == "kinematic" {
            "with-displacement"
        } else {
            "kinematic"
        };
        writeln!(
            table,
            "theta1 stochastic: window averages on [0.35, 0.4] s, {theta_paths} paths, this run's angle ({angle}) / the other ({other}): mu1 {:.4e} / {:.4e} m, mu2 {:.3e} / {:.3e} m/s, sigma1 {:.4e} / {:.4e} m, sigma2 {:.4e} / {:.4e} m/s",
            rows[0].0, rows[0].1, rows[1].0, rows[1].1, rows[2].0, rows[2].1, rows[3].0, rows[3].1
        )?;
    }
    // The means are below their Monte Carlo noise: the mean error in units of σ_MC.
    let z = |m: &[Vec<f64>; 4], k: usize| -> f64 {
        m[k].iter()
            .zip(&refs[k])
            .zip(&refs[k + 2])
            .map(|((a, b), s)| ((a - b) / s).abs())
            .sum::<f64>()
            / n_test as f64
            * 100.0
    };
    writeln!(
        table,
        "mean error / sigma_MC (%): statistical mu1 {:.2}, mu2 {:.2}; MC standard error / sigma_MC {:.2}",
        z(&gauss_moms(&sl), 0),
        z(&gauss_moms(&sl), 1),
        100.0 / (paths as f64).sqrt()
    )?;
    if let (Some(p), Some(m)) = (&pi, &pi_moms) {
        let g = &p.grid;
        writeln!(
            table,
            "mean error / sigma_MC (%): grid PI mu1 {:.2}, mu2 {:.2}",
            z(m, 0),
            z(m, 1)
        )?;
        writeln!(
            table,
            "grid PI{}: {} x {} nodes on [{:e}, {:e}] m x [{}, {}] m/s (dx {:.2e} m, dv {:.3} m/s), dt = T_m/{} = {:e} s, {} RK4 sub-steps, Liouville Jacobian, cubic interpolation; {} operators ({:.0} MB); f1 cos(phi t) by variation of constants (linearised in contact); from the statistical-linearisation Gaussian at {} s",
            if pi_full { " (--pi-full)" } else { "" },
            g.nx(),
            g.nv(),
            x_range.0,
            x_range.1,
            v_range.0,
            v_range.1,
            g.dx(),
            g.dv(),
            pi_cfg.per,
            p.dt,
            pi_cfg.substeps,
            p.operators,
            p.megabytes,
            PI_START
        )?;
        writeln!(
            table,
            "grid PI mass: max loss/step {:.1e}, net renormalisation {:+.2e} over {} steps, max clipped/step {:.1e}, max boundary mass {:.1e}, |mass - 1| <= {:.1e}",
            p.report.max_lost,
            p.report.total_lost,
            p.report.steps,
            p.report.max_clipped,
            p.report.max_boundary,
            p.report.max_mass_error
        )?;
    }
    if let Ok(p) = &thesis_probe {
        let s: Vec<String> = p
            .points()
            .iter()
            .map(|q| format!("{:.2} s: {:.2e}", q.t(), q.std_x()))
            .collect();
        writeln!(table, "frozen-form sigma1 (m): {}", s.join(", "))?;
    } else if let Err(e) = &thesis_probe {
        writeln!(table, "frozen form on [0, 0.1] s: {e}")?;
    }
    for (name, f) in [
        ("mu1", &fit.mean_x),
        ("mu2", &fit.mean_v),
        ("sigma1", &fit.std_x),
        ("sigma2", &fit.std_v),
    ] {
        if let Some(f) = f {
            writeln!(
                table,
                "eta[{name}]: (gamma1, gamma2, varpi) = {:?}, kappa {}, training error {:.4} (uncorrected {:.4})",
                f.eta.parameters(),
                f.kappa,
                f.training_error,
                f.uncorrected_error
            )?;
        }
    }
    print!("{table}");

    // Table 4.2: cost on [0, 1.6] s.
    let t = Instant::now();
    let cost_grid = [HORIZON];
    let _ = Ensemble::new(
        &sys,
        Sra1,
        EnsembleConfig::new(cost_paths, 0.0, &cost_grid, dt)?
            .seed(6)
            .batch_size(64)?,
    )
    .initial_state(State::<2>::zeros())
    .run()?;
    let t_cost = t.elapsed().as_secs_f64();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let h = t_cost / cost_paths as f64; // wall-clock per sample with all cores busy
    let t = Instant::now();
    let _ = sl_solver.solve(&sys, 0.0, State::<2>::zeros(), zero, &cost_grid)?;
    let h1 = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let _ = Gaussian::new(gstep)?.solve(&sys, 0.0, State::<2>::zeros(), zero, &cost_grid);
    let h1_thesis = t.elapsed().as_secs_f64();
    let h2 = t_train / train_paths as f64;
    let mut cost = String::new();
    writeln!(
        cost,
        "\nTable 4.2 shape: cost of [0, 1.6] s (wall clock; Monte Carlo on {threads} threads, Gaussian solve and fit on one; SRA1 dt = {dt:e} s)"
    )?;
    writeln!(
        cost,
        "  H  (one MC sample on [0, 1.6] s, measured over {cost_paths} paths) = {h:.4} s   [thesis 671.368 s]"
    )?;
    writeln!(
        cost,
        "  H1 (Gaussian solve on [0, 1.6] s, statistical form)         = {h1:.3} s   [thesis 11.3 s] (frozen form: {h1_thesis:.3} s)"
    )?;
    writeln!(
        cost,
        "  H2 (one training sample on [0, 0.3] s, from the training run) = {h2:.4} s   [thesis 125.284 s]"
    )?;
    writeln!(
        cost,
        "  fit of η (σ1, σ2; κ by 5-fold CV)                     = {t_fit:.2} s"
    )?;
    writeln!(
        cost,
        "{:<28} {:>22} {:>14} {:>14}",
        "", "formula", "ours (s)", "thesis (s)"
    )?;
    // The thesis's N_m = 100 (Table 4.2), then ours: the proposed method's training cost
    // scales with N_m like the Monte Carlo method's, so the saving is set by H2 / H.
    let proposed = |n: f64| h1 + h2 * n + t_fit;
    let mut sizes = vec![(100.0, Some(67136.8), Some(12539.7))];
    if train_paths != 100 {
        sizes.push((train_paths as f64, None, None));
    }
    for (n, thesis_mc, thesis_proposed) in sizes {
        let fmt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:>14.1}"));
        writeln!(
            cost,
            "{:<28} {:>22} {:>14.1} {}",
            format!("MC method, N_m = {n}"),
            "H x N_m",
            h * n,
            fmt(thesis_mc)
        )?;
        writeln!(
            cost,
            "{:<28} {:>22} {:>14.1} {}",
            format!("proposed, N_m = {n}"),
            "H1 + H2 x N_m + fit",
            proposed(n),
            fmt(thesis_proposed)
        )?;
        writeln!(
            cost,
            "{:<28} {:>22} {:>14.1} {}",
            format!("saving (%), N_m = {n}"),
            "1 - proposed / MC",
            100.0 * (1.0 - proposed(n) / (h * n)),
            if n == 100.0 {
                format!("{:>14.1}", 81.3)
            } else {
                String::new()
            }
        )?;
    }
    writeln!(
        cost,
        "{:<28} {:>22} {:>14.1}",
        format!("MC reference, {paths} paths"),
        "H x paths",
        h * paths as f64
    )?;
    // Monte Carlo alone at the corrected method's σ accuracy: the relative standard error
    // of a sample standard deviation is ≈ 1/√(2N).
    let e_sig = row(&corr_moms)[3].max(row(&corr_moms)[2]) / 100.0;
    let n_eq = (1.0 / (2.0 * e_sig * e_sig)).ceil();
    writeln!(
        cost,
        "{:<28} {:>22} {:>14.1}",
        format!("MC alone, sigma to {:.0} %", 100.0 * e_sig),
        format!("H x {n_eq}"),
        h * n_eq
    )?;
    if let Some(p) = &pi {
        // Measured on [PI_START, 0.76] s and scaled linearly with the number of steps.
        let n16 = (HORIZON / p.dt).round();
        let per_step = p.run / p.steps as f64;
        writeln!(
            cost,
            "{:<28} {:>22} {:>14.1}",
            "grid path integration",
            "build + steps",
            p.build + per_step * n16
        )?;
        writeln!(
            cost,
            "(grid PI on {threads} threads: build {:.1} s, {:.2} ms per step; [0, 1.6] s = {n16} steps, scaled from the {} steps run on [{PI_START}, {T_JOINT}] s in {:.1} s)",
            p.build,
            1e3 * per_step,
            p.steps,
            p.run
        )?;
    } else {
        writeln!(
            cost,
            "{:<28} {:>22} {:>14}",
            "grid path integration", "-", "not run"
        )?;
    }
    writeln!(
        cost,
        "(measured here: reference run [0, 0.76] s {t_mc:.1} s, training run [0, 0.3] s {t_train:.1} s, Gaussian solves to 0.76 s: frozen {t_thesis:.2} s, statistical {t_sl:.2} s)"
    )?;
    print!("{cost}");

    // Every number beside the thesis's.
    let mut comparison = Comparison::new();
    let names = ["mu1", "mu2", "sigma1", "sigma2"];
    let band = [
        Tolerance::Report,
        Tolerance::Report,
        Tolerance::AtMost(2.0),
        Tolerance::AtMost(2.0),
    ];
    for (method, moms) in [
        ("statistical + eta", Some(&corr_moms)),
        (
            "one-step + eta (the thesis's method)",
            one_step_corr_moms.as_ref(),
        ),
    ] {
        if let Some(m) = moms {
            let e = row(m);
            for k in 0..4 {
                comparison.push(
                    format!("Eq. 4.60 error of {} (%), {method}", names[k]),
                    THESIS_EQ_4_60[k],
                    e[k],
                    se[k],
                    band[k],
                )?;
            }
        }
    }
    comparison.push(
        "H, one MC sample on [0, 1.6] s (s)",
        671.368,
        h,
        0.0,
        Tolerance::Report,
    )?;
    comparison.push(
        "H1, Gaussian solve on [0, 1.6] s (s)",
        11.3,
        h1,
        0.0,
        Tolerance::Report,
    )?;
    comparison.push(
        "H2, one training sample (s)",
        125.284,
        h2,
        0.0,
        Tolerance::Report,
    )?;
    comparison.push(
        "Table 4.2 saving at N_m = 100 (%)",
        81.3,
        100.0 * (1.0 - proposed(100.0) / (h * 100.0)),
        0.0,
        Tolerance::Report,
    )?;
    println!("{comparison}");
    std::fs::write(out.join("comparison.csv"), comparison.to_csv())?;
    std::fs::write(out.join("tables.txt"), format!("{table}{cost}"))?;

    // CSV of the compared series.
    let mut csv = String::from(
        "t,mc_mu1,mc_mu2,mc_sigma1,mc_sigma2,sl_mu1,sl_mu2,sl_sigma1,sl_sigma2,corr_mu1,corr_mu2,corr_sigma1,corr_sigma2,thesis_mu1,thesis_mu2,thesis_sigma1,thesis_sigma2,pi_mu1,pi_mu2,pi_sigma1,pi_sigma2\n",
    );
    for i in 0..grid.len() - 1 {
        let p = &sl.points()[i];
        let c = corr.moments(p);
        let th = thesis.as_ref().ok().map(|s| s.points()[i]);
        let thv = th.map_or([f64::NAN; 4], |q| {
            [q.mean()[0], q.mean()[1], q.std_x(), q.std_v()]
        });
        let pim = pi.as_ref().map_or([f64::NAN; 4], |p| p.moments[i]);
        writeln!(
            csv,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            grid[i],
            mx[i],
            mv[i],
            sx[i],
            sv[i],
            p.mean()[0],
            p.mean()[1],
            p.std_x(),
            p.std_v(),
            c[0],
            c[1],
            c[2],
            c[3],
            thv[0],
            thv[1],
            thv[2],
            thv[3],
            pim[0],
            pim[1],
            pim[2],
            pim[3]
        )?;
    }
    std::fs::write(out.join("moments.csv"), csv)?;

    // PDFs: marginals at 0.39 s (Fig. 4.7), joint at 0.76 s (Fig. 4.8).
    let hx = s.histogram(0, i_marg);
    let hv = s.histogram(1, i_marg);
    let nsl = sl.points()[i_marg].normal()?;
    let ncorr = corr.apply(&sl.points()[i_marg])?;
    // The grid-PI marginals at the nodes, interpolated to the histogram centres.
    let (pi_mx, pi_mv) = match &pi {
        Some(p) => (p.marginal.marginal_x(), p.marginal.marginal_v()),
        None => (Vec::new(), Vec::new()),
    };
    let pi_x = |x: f64| -> f64 {
        pi.as_ref()
            .map_or(f64::NAN, |p| interp1(p.grid.x(0), p.grid.dx(), &pi_mx, x))
    };
    let pi_v = |v: f64| -> f64 {
        pi.as_ref()
            .map_or(f64::NAN, |p| interp1(p.grid.v(0), p.grid.dv(), &pi_mv, v))
    };
    let mut mcsv = String::from(
        "x,mc_pdf_x,sl_pdf_x,corr_pdf_x,pi_pdf_x,v,mc_pdf_v,sl_pdf_v,corr_pdf_v,pi_pdf_v\n",
    );
    let (cx, dx, cv, dv) = (hx.centers(), hx.density(), hv.centers(), hv.density());
    for i in 0..cx.len() {
        writeln!(
            mcsv,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            cx[i],
            dx[i],
            nsl.marginal_x(cx[i]),
            ncorr.marginal_x(cx[i]),
            pi_x(cx[i]),
            cv[i],
            dv[i],
            nsl.marginal_v(cv[i]),
            ncorr.marginal_v(cv[i]),
            pi_v(cv[i])
        )?;
    }
    std::fs::write(out.join("marginals_0.39s.csv"), mcsv)?;
    marginal_svg(
        &out.join("marginal_x_0.39s.svg"),
        "x at 0.39 s",
        &cx,
        &dx,
        &|x| nsl.marginal_x(x),
        &|x| ncorr.marginal_x(x),
        pi.as_ref().map(|_| &pi_x as &dyn Fn(f64) -> f64),
    )?;
    marginal_svg(
        &out.join("marginal_v_0.39s.svg"),
        "x_dot at 0.39 s",
        &cv,
        &dv,
        &|v| nsl.marginal_v(v),
        &|v| ncorr.marginal_v(v),
        pi.as_ref().map(|_| &pi_v as &dyn Fn(f64) -> f64),
    )?;
    let h2d = s.histogram_2d(0, i_joint);
    let (jx, jv) = h2d.centers();
    let (nx, nv) = h2d.shape();
    let mc_joint = h2d.density();
    let jcorr = corr.apply(&sl.points()[i_joint])?;
    let pi_joint =
        |x: f64, v: f64| -> f64 { pi.as_ref().map_or(f64::NAN, |p| interp2(&p.joint, x, v)) };
    let mut jcsv = String::from("x,v,mc_pdf,corr_pdf,pi_pdf\n");
    for i in 0..nx {
        for j in 0..nv {
            writeln!(
                jcsv,
                "{:e},{:e},{:e},{:e},{:e}",
                jx[i],
                jv[j],
                mc_joint[i * nv + j],
                jcorr.density(jx[i], jv[j]),
                pi_joint(jx[i], jv[j])
            )?;
        }
    }
    std::fs::write(out.join("joint_0.76s.csv"), jcsv)?;
    joint_svg(
        &out.join("joint_mc_0.76s.svg"),
        "Monte Carlo joint PDF at 0.76 s",
        &jx,
        &jv,
        &|i, j| mc_joint[i * nv + j],
    )?;
    joint_svg(
        &out.join("joint_corrected_0.76s.svg"),
        "statistical + eta joint PDF at 0.76 s",
        &jx,
        &jv,
        &|i, j| jcorr.density(jx[i], jv[j]),
    )?;
    if pi.is_some() {
        joint_svg(
            &out.join("joint_pi_0.76s.svg"),
            "grid path integration joint PDF at 0.76 s",
            &jx,
            &jv,
            &|i, j| pi_joint(jx[i], jv[j]),
        )?;
    }
    // Figs. 4.2–4.6: a sample response, the means and standard deviations over time.
    stage("figures 4.2-4.6");
    moment_figures(&FigureInputs {
        out: &out,
        sys: &sys,
        dt,
        grid,
        train,
        test,
        mc: s,
        training: st,
        sl: &sl,
        corrected: &|i| corr.moments(&sl.points()[i]),
        pi: pi.as_ref().map(|p| &p.moments[..]),
        period: (period, split),
    })?;
    println!("wrote tables, CSV and SVG to {}", out.display());
    Ok(())
}

fn marginal_svg(
    path: &Path,
    title: &str,
    c: &[f64],
    mc: &[f64],
    sl: &dyn Fn(f64) -> f64,
    corr: &dyn Fn(f64) -> f64,
    pi: Option<&dyn Fn(f64) -> f64>,
) -> Result<(), BoxErr> {
    let root = SVGBackend::new(path, (640, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let ymax = c
        .iter()
        .zip(mc)
        .map(|(&x, &m)| m.max(sl(x)).max(corr(x)).max(pi.map_or(0.0, |f| f(x))))
        .fold(0.0, f64::max)
        * 1.1;
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(c[0]..c[c.len() - 1], 0.0..ymax)?;
    ch.configure_mesh().draw()?;
    ch.draw_series(LineSeries::new(
        c.iter().copied().zip(mc.iter().copied()),
        &BLACK,
    ))?
    .label("Monte Carlo (histogram)")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
    ch.draw_series(LineSeries::new(c.iter().map(|&x| (x, sl(x))), &BLUE))?
        .label("statistical linearisation")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE));
    ch.draw_series(LineSeries::new(c.iter().map(|&x| (x, corr(x))), &RED))?
        .label("statistical + eta")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED));
    if let Some(pi) = pi {
        let green = RGBColor(0, 150, 0);
        ch.draw_series(LineSeries::new(c.iter().map(|&x| (x, pi(x))), &green))?
            .label("grid path integration")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], green));
    }
    ch.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn joint_svg(
    path: &Path,
    title: &str,
    x: &[f64],
    v: &[f64],
    p: &dyn Fn(usize, usize) -> f64,
) -> Result<(), BoxErr> {
    let root = SVGBackend::new(path, (560, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let (dx, dv) = (x[1] - x[0], v[1] - v[0]);
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(
            (x[0] - 0.5 * dx)..(x[x.len() - 1] + 0.5 * dx),
            (v[0] - 0.5 * dv)..(v[v.len() - 1] + 0.5 * dv),
        )?;
    ch.configure_mesh()
        .x_desc("x (m)")
        .y_desc("x_dot (m/s)")
        .draw()?;
    let mut pmax: f64 = 0.0;
    for i in 0..x.len() {
        for j in 0..v.len() {
            pmax = pmax.max(p(i, j));
        }
    }
    let pmax = pmax.max(f64::MIN_POSITIVE);
    ch.draw_series(
        (0..x.len())
            .flat_map(|i| (0..v.len()).map(move |j| (i, j)))
            .map(|(i, j)| {
                let a = (p(i, j) / pmax).clamp(0.0, 1.0);
                let shade = (255.0 * (1.0 - a)) as u8;
                Rectangle::new(
                    [
                        (x[i] - 0.5 * dx, v[j] - 0.5 * dv),
                        (x[i] + 0.5 * dx, v[j] + 0.5 * dv),
                    ],
                    RGBColor(255, shade, shade).filled(),
                )
            }),
    )?;
    root.present()?;
    Ok(())
}

/// What [`moment_figures`] draws from.
struct FigureInputs<'a> {
    out: &'a Path,
    sys: &'a Ch4,
    dt: f64,
    grid: &'a [f64],
    train: &'a [usize],
    test: &'a [usize],
    mc: &'a EnsembleStats,
    training: &'a EnsembleStats,
    sl: &'a GaussianSolution,
    corrected: &'a dyn Fn(usize) -> [f64; 5],
    pi: Option<&'a [[f64; 4]]>,
    period: (f64, f64),
}

/// Fig. 4.2 (one sample of x over [0, 0.4] s), Fig. 4.3 (μ1, μ2 on the test window: Monte
/// Carlo, Gaussian, grid PI), Fig. 4.4 (σ2 on the training window: Monte Carlo and the
/// Gaussian base η is fitted to), Fig. 4.5 (σ2 over four mesh periods, the period T and
/// T_m marked) and Fig. 4.6 (σ2 on the test window: Monte Carlo and the corrected
/// solution); every series also as CSV.
fn moment_figures(f: &FigureInputs<'_>) -> Result<(), BoxErr> {
    use support::{line_figure, Series, Style};
    const UM: f64 = 1e6;
    // Fig. 4.2: path 0 of the reference seed, every 0.1 ms.
    let sample_grid: Vec<f64> = (0..=4000).map(|i| i as f64 * 1e-4).collect();
    let one = Ensemble::new(
        f.sys,
        Sra1,
        EnsembleConfig::new(1, 0.0, &sample_grid, f.dt)?
            .seed(4)
            .save(geardyn::ensemble::SavePaths::All),
    )
    .initial_state(State::<2>::zeros())
    .run()?;
    let x: Vec<f64> = one.saved()[0].states.iter().map(|s| s[0] * UM).collect();
    line_figure(
        &f.out.join("fig4_2_sample_response.svg"),
        "Fig. 4.2: a sample of the response x (path 0)",
        "t (s)",
        "x (µm)",
        &[Series::line("x", &sample_grid, &x, 0)],
        false,
    )?;
    support::csv_text(&["t_s", "x_um"], &[&sample_grid, &x])
        .map(|c| std::fs::write(f.out.join("fig4_2_sample_response.csv"), c))??;
    let at = |idx: &[usize]| -> Vec<f64> { idx.iter().map(|&i| f.grid[i]).collect() };
    let (tt, tr) = (at(f.test), at(f.train));
    let mc_test = support::ch4::mc_moments(f.mc, f.test);
    let all_train: Vec<usize> = (0..f.training.grid().len()).collect();
    let mc_train = support::ch4::mc_moments(f.training, &all_train);
    let sl_test = support::ch4::gaussian_moments(f.sl, f.test);
    let sl_train = support::ch4::gaussian_moments(f.sl, f.train);
    let corr_test: Vec<[f64; 5]> = f.test.iter().map(|&i| (f.corrected)(i)).collect();
    let pi_test =
        |k: usize| -> Option<Vec<f64>> { f.pi.map(|p| f.test.iter().map(|&i| p[i][k]).collect()) };
    // Fig. 4.3
    for (k, name, unit, scale, file) in [
        (0, "μ1 = E x", "µm", UM, "fig4_3a_mean_x"),
        (1, "μ2 = E ẋ", "mm/s", 1e3, "fig4_3b_mean_v"),
    ] {
        let scaled = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * scale).collect() };
        let mut series = vec![
            Series::line("Monte Carlo", &tt, &scaled(&mc_test[k]), 0),
            Series::line("Gaussian (statistical)", &tt, &scaled(&sl_test[k]), 1)
                .styled(Style::Dashed),
        ];
        if let Some(p) = pi_test(k) {
            series.push(
                Series::line("grid path integration", &tt, &scaled(&p), 2).styled(Style::Dashed),
            );
        }
        line_figure(
            &f.out.join(format!("{file}.svg")),
            &format!("Fig. 4.3: {name} on the test window"),
            "t (s)",
            &format!("{name} ({unit})"),
            &series,
            false,
        )?;
    }
    let mm = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * 1e3).collect() };
    // Fig. 4.4
    line_figure(
        &f.out.join("fig4_4_training_sigma_v.svg"),
        "Fig. 4.4: σ2 on the training window [0.25, 0.3] s",
        "t (s)",
        "σ2 (mm/s)",
        &[
            Series::line("Monte Carlo (training run)", &tr, &mm(&mc_train[3]), 0),
            Series::line("Gaussian base (statistical)", &tr, &mm(&sl_train[3]), 1)
                .styled(Style::Dashed),
        ],
        false,
    )?;
    // Fig. 4.5: four mesh periods from 0.25 s, T and T_m marked.
    let (period, split) = f.period;
    let end = 0.25 + 4.0 * period;
    let idx: Vec<usize> = (0..tr.len()).filter(|&i| tr[i] <= end).collect();
    let t5: Vec<f64> = idx.iter().map(|&i| tr[i]).collect();
    let s5: Vec<f64> = idx.iter().map(|&i| mc_train[3][i] * 1e3).collect();
    let (lo, hi) = s5.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let mut series = vec![Series::line("σ2, Monte Carlo", &t5, &s5, 0)];
    for n in 0..=4 {
        let tn = 0.25 + n as f64 * period;
        series.push(
            Series::line(
                if n == 0 { "period T" } else { "" },
                &[tn, tn],
                &[lo, hi],
                3,
            )
            .styled(Style::Dashed),
        );
        if n < 4 {
            let tm = tn + split;
            series.push(
                Series::line(if n == 0 { "T_m" } else { "" }, &[tm, tm], &[lo, hi], 4)
                    .styled(Style::Dashed),
            );
        }
    }
    line_figure(
        &f.out.join("fig4_5_periodicity_sigma_v.svg"),
        &format!(
            "Fig. 4.5: periodicity of σ2 (T = {:.2} ms, T_m = {:.2} ms)",
            period * 1e3,
            split * 1e3
        ),
        "t (s)",
        "σ2 (mm/s)",
        &series,
        false,
    )?;
    // Fig. 4.6
    let corr_v: Vec<f64> = corr_test.iter().map(|c| c[3] * 1e3).collect();
    line_figure(
        &f.out.join("fig4_6_testing_sigma_v.svg"),
        "Fig. 4.6: σ2 on the test window [0.35, 0.4] s",
        "t (s)",
        "σ2 (mm/s)",
        &[
            Series::line("Monte Carlo (reference)", &tt, &mm(&mc_test[3]), 0),
            Series::line("statistical + η (corrected)", &tt, &corr_v, 1).styled(Style::Dashed),
        ],
        false,
    )?;
    let corr_x: Vec<f64> = corr_test.iter().map(|c| c[2] * UM).collect();
    let um = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * UM).collect() };
    let csv = support::csv_text(
        &[
            "t_s",
            "mc_mu1_um",
            "mc_mu2_mm_s",
            "mc_sigma1_um",
            "mc_sigma2_mm_s",
            "gauss_mu1_um",
            "gauss_mu2_mm_s",
            "corr_sigma1_um",
            "corr_sigma2_mm_s",
        ],
        &[
            &tt,
            &um(&mc_test[0]),
            &mm(&mc_test[1]),
            &um(&mc_test[2]),
            &mm(&mc_test[3]),
            &um(&sl_test[0]),
            &mm(&sl_test[1]),
            &corr_x,
            &corr_v,
        ],
    )?;
    std::fs::write(f.out.join("fig4_3_fig4_6_test_window.csv"), csv)?;
    let csv = support::csv_text(
        &["t_s", "mc_sigma2_mm_s", "gauss_sigma2_mm_s"],
        &[&tr, &mm(&mc_train[3]), &mm(&sl_train[3])],
    )?;
    std::fs::write(f.out.join("fig4_4_fig4_5_training_window.csv"), csv)?;
    Ok(())
}
