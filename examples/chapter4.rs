//! Chapter 4 case study (Section 4.4): the Gaussian solution (the thesis's frozen-path form
//! and statistical linearisation) and its fitted correction η(t) against a Monte Carlo
//! reference: Eq. 4.60 errors on the test window [0.35, 0.4] s, the cost table in the shape
//! of Table 4.2 for [0, 1.6] s, CSV series and SVG figures of the PDFs (Figs. 4.7, 4.8).
//!
//! The procedures are the library's (`geardyn::studies::{CorrectionProtocol, CostStudy,
//! StepStudy, sra1_step_bound}`); this program sets the thesis's values, prints and draws.
//!
//! `cargo run --release --example chapter4 [-- --paths N --train-paths N --cost-paths N
//! --dt DT --gauss-step H --out DIR --seed S --values identified|by-eye
//! --pinion-angle kinematic|with-displacement --check-dt --pi --pi-full --no-pi --full
//! --nm N --zeta-sweep [ZETA,...]]`
//!
//! `--help` lists the flags; `--out`, `--seed`, `--paths` and `--full` mean the same in
//! every example (`examples/support/cli.rs`): `--paths` alone scales the training and cost
//! runs with the reference; `--full` runs the refined grid path integration (`--pi-full`).
//!
//! The omitted values are the identified ones (`cargo run --release --example calibrate`,
//! `docs/assumptions.md`); `--values by-eye` runs the earlier ones. Every number beside
//! the thesis's is also written to `comparison.csv`.
//!
//! `--check-dt` first runs 400 paths at `2 dt`, `dt` and `dt / 2` and prints the window
//! averages of the moments (the step-halving check of the Monte Carlo reference). It
//! refuses, before running, a `2 dt` above SRA1's stability bound on the pair in contact
//! (`geardyn::studies::sra1_step_bound`, 2.28e-6 s at the identified values): the error
//! names the step and the bound.
//!
//! Defaults: 2000 reference paths (seed 4; `--seed S` moves every seed by `S − 4`), 1000
//! training paths (seed 5), SRA1 with `dt = 2.5e-7 s` (`--dt`), Gaussian solutions with
//! steps `1e-6 s` (`--gauss-step`), 100 paths over [0, 1.6] s for the per-sample cost
//! (seed 6: the Monte Carlo method of Table 4.2 at its `N_m = 100`, run in one batch like
//! each training shard), output under `target/geardyn-output/chapter4/`.
//!
//! The Eq. 4.60 rows of `comparison.csv` follow the thesis's protocol: the training and
//! reference runs are made of shards of `N_m = 100` paths (`--nm`; merged, they are the
//! runs above), and replicate `k` fits η on training shard `k` and compares it with
//! reference shard `k` (ten replicates by default). Eq. 4.60 divides μ1 by `|μ1_MC|`, σ1
//! and σ2 by `σ1_MC`, `σ2_MC`, and μ2 by `σ2_MC`, the denominator it prints (over
//! `|μ2_MC|` too, reported). `--zeta-sweep` runs only that protocol (four replicates) at
//! several damping ratios.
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

use clap::{Parser, ValueEnum};
use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::excitation::{Constant, Harmonic, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::mesh::MeshStiffness;
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    Density, Gaussian, GaussianForm, GaussianSolution, Jacobian, PathIntegration, PhaseGrid,
    PiOptions, PiRunReport, Timing,
};
use geardyn::studies::{
    Comparison, CorrectionProtocol, CorrectionReport, CostStudy, Costs, GaussianSolutions,
    ResponseMoments, Tolerance, Windows,
};
use geardyn::system::{GeneralPair, LoadInput, State};
use geardyn_thesis::chapter4::{self as ch4, THESIS_EQ_4_60, T_M};
use geardyn_thesis::values;
use support::band;
use support::cli::{Common, Values};
use support::{heatmap_figure, line_figure, Series, Style};

type BoxErr = Box<dyn std::error::Error>;

/// The angle `L` reads (§4.4.1).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Angle {
    /// The kinematic pinion angle ω1 t
    #[default]
    Kinematic,
    /// θ1 = ω1 t + x / R_b1
    WithDisplacement,
}

impl Angle {
    fn name(self) -> &'static str {
        match self {
            Angle::Kinematic => "kinematic",
            Angle::WithDisplacement => "with-displacement",
        }
    }
    fn form(self) -> values::PinionAngleForm {
        match self {
            Angle::Kinematic => values::PinionAngleForm::Kinematic,
            Angle::WithDisplacement => values::PinionAngleForm::WithDisplacement,
        }
    }
    fn other(self) -> Self {
        match self {
            Angle::Kinematic => Angle::WithDisplacement,
            Angle::WithDisplacement => Angle::Kinematic,
        }
    }
}

/// Chapter 4 (Section 4.4): the Gaussian solution and its fitted correction η against a
/// Monte Carlo reference, Eq. 4.60 and Table 4.2.
#[derive(Parser, Debug)]
#[command(name = "chapter4")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Training paths for η [default: 1000, scaled with --paths]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    train_paths: Option<u64>,
    /// Paths timed over [0, 1.6] s for Table 4.2 [default: 100, N_m, scaled with --paths]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    cost_paths: Option<u64>,
    /// SRA1 step in s
    #[arg(long, value_name = "DT", default_value_t = 2.5e-7, value_parser = support::cli::positive)]
    dt: f64,
    /// Gaussian solver step in s
    #[arg(long, value_name = "H", default_value_t = 1e-6, value_parser = support::cli::positive)]
    gauss_step: f64,
    /// The values the thesis omits
    #[arg(long, value_enum, default_value_t)]
    values: Values,
    /// The angle L reads (identified values only)
    #[arg(long, value_enum, default_value_t)]
    pinion_angle: Angle,
    /// First compare the window moments at 2 dt, dt and dt/2
    #[arg(long)]
    check_dt: bool,
    /// Run grid path integration too (the by-eye values run it by default)
    #[arg(long)]
    pi: bool,
    /// The refined grid path integration (implies --pi)
    #[arg(long)]
    pi_full: bool,
    /// Skip grid path integration
    #[arg(long)]
    no_pi: bool,
    /// Monte Carlo samples of the thesis's protocol, N_m of Table 4.2: the training and
    /// reference runs are made of shards of N_m paths, each pair one replicate of the
    /// thesis's Eq. 4.60 study [default: 100, at most --paths and --train-paths]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    nm: Option<u64>,
    /// Only run the thesis's protocol (N_m-path training and reference, 4 replicates) at
    /// each damping ratio ZETA (default 1e-3, 3e-3, 5e-3, 7e-3, 1e-2, 1.4e-2, 2e-2, 5e-2)
    /// and print every reading of Eq. 4.60 (identified values)
    #[arg(long, value_name = "ZETA", value_delimiter = ',', num_args = 0.., value_parser = support::cli::positive)]
    zeta_sweep: Option<Vec<f64>>,
}

/// `N_m` of Table 4.2: the thesis's Monte Carlo samples.
const NM: u64 = 100;
/// Replicates of the thesis's protocol at each damping ratio of `--zeta-sweep`.
const SWEEP_REPLICATES: u64 = 4;
/// The damping ratios of `--zeta-sweep` (those of `docs/assumptions.md`'s profile).
const SWEEP_ZETAS: [f64; 8] = [1e-3, 3e-3, 5e-3, 7e-3, 1e-2, 1.4e-2, 2e-2, 5e-2];

/// The start, from rest, of the Gaussian solution [`settling_time`] takes as settled.
const SETTLED_START: f64 = -0.4;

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
        Constant::new(values::CH4_F0)?,
    )
    .with_noise(sys.noise());
    let tm = sys.inner().coefficients().mesh().stiffness().period()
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
    let b = sys.inner().coefficients().mesh().backlash().half_gap();
    let opts = PiOptions::new()
        .substeps(cfg.substeps)?
        .jacobian(Jacobian::Liouville)
        .forcing_linearised(
            Harmonic::new(values::CH4_F1, values::CH4_OMEGA, 0.0)?,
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

/// The run's sizes, steps, seeds and switches, from the command line.
struct Setup {
    paths: u64,
    train_paths: u64,
    cost_paths: u64,
    dt: f64,
    gstep: f64,
    out: PathBuf,
    values: Values,
    angle: Angle,
    /// The reference seed; training `+1`, cost `+2`, θ1 runs `+5`, `--check-dt` `+7`.
    seed: u64,
    /// `N_m`: the paths of one training and of one reference of the thesis's protocol.
    nm: u64,
    pi: Option<PiConfig>,
    pi_full: bool,
}

impl Setup {
    fn new(cli: &Cli) -> Self {
        let c = &cli.common;
        let pi_full = cli.pi_full || c.full;
        // At the identified values the pair is 3.6 times stiffer than the by-eye one and the
        // grid operators of PI_DEFAULT take longer than the rest of the study by far, so grid
        // path integration is opt-in there.
        let no_pi = cli.no_pi || !(cli.pi || pi_full || cli.values == Values::ByEye);
        let paths = c.paths.unwrap_or(2000);
        let train_paths = cli
            .train_paths
            .unwrap_or_else(|| c.scaled(2000, 1000, 1000));
        Self {
            paths,
            train_paths,
            cost_paths: cli.cost_paths.unwrap_or_else(|| c.scaled(2000, NM, NM)),
            dt: cli.dt,
            gstep: cli.gauss_step,
            out: c.out_dir("chapter4"),
            values: cli.values,
            angle: cli.pinion_angle,
            seed: c.seed_or(4),
            nm: cli.nm.unwrap_or(NM).min(paths).min(train_paths),
            pi: (!no_pi).then_some(if pi_full { PI_FULL } else { PI_DEFAULT }),
            pi_full,
        }
    }

    fn values_name(&self) -> &'static str {
        match self.values {
            Values::Identified => "identified",
            Values::ByEye => "by-eye",
        }
    }

    /// The case study's pair with the load noise; L reading `angle` (identified values).
    fn model(&self, angle: Angle) -> Result<Ch4, BoxErr> {
        let base = match self.values {
            Values::ByEye => values::chapter4_by_eye()?,
            Values::Identified => values::chapter4_with(&values::Chapter4Values {
                pinion_angle: angle.form(),
                ..self.values.chapter4()
            })?,
        };
        Ok(base.with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY)?))
    }
}

fn stage(t0: Instant, what: &str) {
    eprintln!("[{:6.1} s] {what}", t0.elapsed().as_secs_f64());
}

fn main() -> Result<(), BoxErr> {
    let cli = Cli::parse();
    let s = Setup::new(&cli);
    std::fs::create_dir_all(&s.out)?;
    let sys = s.model(s.angle)?;
    let t0 = Instant::now();
    let co = sys.inner().coefficients();
    println!(
        "Chapter 4 case study: {} values, L reads the {} pinion angle; c = {:.4e} kg/s, k = {:.3e} / {:.3e} N/m, w1 = {} rad/s",
        s.values_name(),
        s.angle.name(),
        co.mesh().damping().coefficient(),
        co.mesh().stiffness().double_tooth(),
        co.mesh().stiffness().single_tooth(),
        co.pinion().speed()
    );
    if cli.check_dt {
        check_dt(&sys, &s)?;
    }
    if let Some(zetas) = &cli.zeta_sweep {
        return zeta_sweep(&s, zetas);
    }
    // Output grid: every 1e-4 s on [0.25, 0.4] s, then the figure times.
    let windows = ch4::windows(&[T_JOINT])?;
    let grid = windows.grid().to_vec();
    let i_marg = grid
        .iter()
        .position(|&t| (t - T_MARGINAL).abs() < 1e-9)
        .ok_or("0.39 s not on the grid")?;
    let i_joint = grid.len() - 1;
    let period = ch4::eta_period(sys.inner());
    let protocol = CorrectionProtocol::new(windows, s.dt, s.gstep, ch4::eta_options(period)?)?
        .training(s.train_paths, s.seed + 1)?;

    // Gaussian solutions: the thesis's frozen-path form (propagated, and its one-step
    // covariance as printed) and statistical linearisation.
    stage(t0, "Gaussian solutions");
    let sol = protocol.gaussian(&sys)?;
    let sl = &sol.statistical;
    let ranges = ranges(sl);
    // The frozen form's blow-up, reported at a few early times.
    let probe = protocol.solve(&sys, GaussianForm::Thesis, &[0.01, 0.02, 0.05, 0.1]);

    // Monte Carlo: training run (independent seed) and reference run, each in shards of
    // N_m paths (merged, the same numbers as one run): shard k of each is replicate k of
    // the thesis's protocol.
    stage(
        t0,
        &format!(
            "Monte Carlo training run: {} paths on [0, 0.3] s (shards of {})",
            s.train_paths, s.nm
        ),
    );
    let train_cfg =
        protocol.ensemble_config(s.train_paths, &protocol.windows().train_times(), s.seed + 1)?;
    let (mc_train, train_shards, t_train) =
        sharded(&sys, train_cfg, s.nm, "training", |st| st.clone())?;
    stage(
        t0,
        &format!(
            "Monte Carlo reference run: {} paths on [0, {T_JOINT}] s (shards of {})",
            s.paths, s.nm
        ),
    );
    let (mc, ref_shards, t_mc) = reference(&sys, &protocol, &s, ranges)?;
    let theta = theta_rows(&s, &protocol, t0)?;

    // Grid path integration (after the Monte Carlo runs, so that its timing has the cores).
    let pi = match s.pi {
        None => None,
        Some(cfg) => {
            stage(t0, "grid path integration");
            Some(grid_pi(&sys, cfg, &grid, i_marg, i_joint, ranges)?)
        }
    };

    // Fit η (Eqs. 4.57–4.59) to the training run, on top of the statistical solution (as
    // the thesis, Fig. 4.3: the means need no correction; η on σ1, σ2) and on the thesis's
    // own base, the one-step covariance as printed; Eq. 4.60 on the test window.
    let fits = protocol.fit_all(&sol, &mc_train)?;
    let report = protocol.evaluate(&sol, &fits, &mc)?;
    stage(
        t0,
        &format!(
            "the thesis's protocol: η fitted on each {}-path training shard",
            s.nm
        ),
    );
    let thesis = thesis_protocol(
        &protocol,
        &sol,
        &fits,
        &report,
        &train_shards,
        &ref_shards,
        s.nm,
    )?;
    let settle = settling_time(&protocol, &sys)?;
    let test = protocol.windows().test();
    let pi_moms = pi.as_ref().map(|p| ResponseMoments {
        t: protocol.windows().test_times(),
        mean_x: test.iter().map(|&i| p.moments[i][0]).collect(),
        mean_v: test.iter().map(|&i| p.moments[i][1]).collect(),
        std_x: test.iter().map(|&i| p.moments[i][2]).collect(),
        std_v: test.iter().map(|&i| p.moments[i][3]).collect(),
    });
    let table = error_table(
        &s,
        &protocol,
        &sol,
        &report,
        pi.as_ref(),
        pi_moms.as_ref(),
        theta,
        ranges,
        &probe,
    )?;
    print!("{table}");
    let nm_table = protocol_table(&thesis, &report)?;
    print!("{nm_table}");

    // Table 4.2: cost on [0, 1.6] s.
    let costs = CostStudy::new(HORIZON, s.cost_paths, s.dt, s.gstep)?
        .seed(s.seed + 2)
        .measure(&sys, (t_train, s.train_paths), fits.seconds)?;
    let cost = cost_table(&s, &costs, &report, pi.as_ref(), (t_mc, t_train), &sol)?;
    print!("{cost}");
    let comparison = comparison(&Rows {
        sys: &sys,
        setup: &s,
        thesis: &thesis,
        report: &report,
        costs: &costs,
        settle,
    })?;
    println!("{comparison}");
    std::fs::write(s.out.join("comparison.csv"), comparison.to_csv())?;
    std::fs::write(s.out.join("tables.txt"), format!("{table}{nm_table}{cost}"))?;

    let corr = fits.statistical.correction();
    moments_csv(&s.out, &grid, &mc, &sol, &corr, pi.as_ref())?;
    let pdfs = Pdfs {
        mc: &mc,
        sl,
        corr: &corr,
        pi: pi.as_ref(),
        i_marg,
        i_joint,
    };
    marginal_outputs(&s.out, &pdfs)?;
    joint_outputs(&s.out, &pdfs)?;
    // Figs. 4.2–4.6: a sample response, the means and standard deviations over time.
    stage(t0, "figures 4.2-4.6");
    moment_figures(&FigureInputs {
        out: &s.out,
        sys: &sys,
        dt: s.dt,
        seed: s.seed,
        windows: protocol.windows(),
        mc: &mc,
        training: &mc_train,
        sl,
        corrected: &|i| corr.moments(&sl.points()[i]),
        pi: pi.as_ref().map(|p| &p.moments[..]),
        period,
    })?;
    println!("wrote tables, CSV and SVG to {}", s.out.display());
    Ok(())
}

/// `--check-dt`: 400 paths at `2 dt`, `dt` and `dt / 2`, window averages on [0.35, 0.4] s.
fn check_dt(sys: &Ch4, s: &Setup) -> Result<(), BoxErr> {
    let g: Vec<f64> = (0..=50).map(|i| 0.35 + i as f64 * 1e-3).collect();
    let steps = [2.0 * s.dt, s.dt, 0.5 * s.dt];
    sra1_stable(sys, &steps)?;
    let study = geardyn::studies::StepStudy::new(&steps, 400, &g)?.seed(s.seed + 7);
    for l in study
        .observables(&[0, 1])?
        .run(sys, Sra1, Default::default())?
        .levels
    {
        println!(
            "dt {:e} (400 paths, {:.1} s): window averages mu1 {:.3e} (se {:.1e}), mu2 {:.3e} (se {:.1e}), sigma1 {:.4e}, sigma2 {:.4} (se of sigma ~3.5 %)",
            l.dt, l.seconds, l.mean[0], l.mean_se[0], l.mean[1], l.mean_se[1], l.std[0], l.std[1],
        );
    }
    Ok(())
}

/// Refuse a step above SRA1's stability bound on the pair in contact (`x = ±3b`) over a
/// mesh period (`geardyn::studies::sra1_step_bound`): such a step makes paths non-finite.
fn sra1_stable(sys: &Ch4, steps: &[f64]) -> Result<(), BoxErr> {
    let pair = sys.inner();
    let (b, t_m) = (
        pair.coefficients().mesh().backlash().half_gap(),
        ch4::eta_period(pair).0,
    );
    let states = (0..1000).flat_map(|i| {
        let t = T_MARGINAL + t_m * i as f64 / 1000.0;
        [(t, 3.0 * b, 1e-3), (t, -3.0 * b, -1e-3)]
    });
    let bound = geardyn::studies::sra1_step_bound(sys, states)?;
    match steps.iter().find(|&&h| h > bound) {
        Some(h) => Err(format!(
            "--check-dt runs dt = {h:e} s, above SRA1's stability bound {bound:.3e} s on this pair in contact (the largest step with |R(h lambda)| <= 1 over a mesh period); choose --dt <= {:.3e} s",
            bound / 2.0
        )
        .into()),
        None => Ok(()),
    }
}

/// The Monte Carlo reference on the protocol's grid, with the histograms of the PDF
/// figures on `ranges`, run in shards of `N_m` paths: the merged statistics, the test-window
/// moments of each full shard, the wall clock (s).
fn reference(
    sys: &Ch4,
    protocol: &CorrectionProtocol,
    s: &Setup,
    (x, v): ((f64, f64), (f64, f64)),
) -> Result<(EnsembleStats, Vec<ResponseMoments>, f64), BoxErr> {
    let cfg = protocol
        .ensemble_config(s.paths, protocol.windows().grid(), s.seed)?
        .histogram(0, x.0, x.1, 80)?
        .histogram(1, v.0, v.1, 80)?
        .histogram_2d((0, x.0, x.1, 40), (1, v.0, v.1, 40))?;
    let test = protocol.windows().test();
    sharded(sys, cfg, s.nm, "reference", |st| {
        ResponseMoments::of_ensemble(st, test)
    })
}

/// The ensemble of `cfg` run in shards of `nm` paths of its master seed (the last one the
/// remainder): the merged statistics (those of one run of every path), `keep` of each
/// shard of `nm` paths, and the wall clock (s).
fn sharded<T>(
    sys: &Ch4,
    cfg: EnsembleConfig,
    nm: u64,
    label: &str,
    keep: impl Fn(&EnsembleStats) -> T,
) -> Result<(EnsembleStats, Vec<T>, f64), BoxErr> {
    let t = Instant::now();
    let paths = cfg.paths();
    let progress = support::Progress::new(label, paths);
    let (mut merged, mut kept): (Option<EnsembleStats>, Vec<T>) = (None, Vec::new());
    let mut start = 0;
    while start < paths {
        let end = (start + nm).min(paths);
        let cb = |d, _| progress.update(start + d, paths);
        let st = Ensemble::new(sys, Sra1, cfg.clone().shard(start, end)?)
            .initial_state(State::<2>::zeros())
            .progress(&cb)
            .run()?
            .into_stats();
        if end - start == nm {
            kept.push(keep(&st));
        }
        match merged.as_mut() {
            None => merged = Some(st),
            Some(m) => m.merge(&st)?,
        }
        start = end;
    }
    progress.finish();
    Ok((merged.ok_or("no paths")?, kept, t.elapsed().as_secs_f64()))
}

/// The θ1 comparison: paths, and `(this run's angle, the other)` window averages of μ1,
/// μ2, σ1, σ2.
type ThetaRows = (u64, [(f64, f64); 4]);

/// θ1 stochastic (§4.4.1): the window averages on the test window of L reading
/// θ1 = ω1 t + x / R_b1 and of the kinematic angle, the same paths (seed, noise); the
/// identified values only.
fn theta_rows(
    s: &Setup,
    protocol: &CorrectionProtocol,
    t0: Instant,
) -> Result<Option<ThetaRows>, BoxErr> {
    let paths = s.paths.min(500);
    stage(
        t0,
        &format!("θ1 stochastic against kinematic: {paths} paths each, same seed"),
    );
    if s.values != Values::Identified {
        return Ok(None);
    }
    let test = protocol.windows().test_times();
    let all: Vec<usize> = (0..test.len()).collect();
    let avg = |angle: Angle| -> Result<[f64; 4], BoxErr> {
        let cfg = protocol.ensemble_config(paths, &test, s.seed + 5)?;
        let r = Ensemble::new(&s.model(angle)?, Sra1, cfg)
            .initial_state(State::<2>::zeros())
            .run()?;
        Ok(ResponseMoments::of_ensemble(r.stats(), &all).window_average())
    };
    let (a, b) = (avg(s.angle)?, avg(s.angle.other())?);
    Ok(Some((paths, core::array::from_fn(|k| (a[k], b[k])))))
}

fn line(t: &mut String, name: &str, r: [f64; 4]) -> std::fmt::Result {
    writeln!(
        t,
        "{:<36} {:>10.2} {:>10.2} {:>10.2} {:>10.2}",
        name, r[0], r[1], r[2], r[3]
    )
}

/// The Eq. 4.60 table on the test window, the θ1 comparison, the grid-PI diagnostics, the
/// frozen form's blow-up and the fitted η's.
#[allow(clippy::too_many_arguments)]
fn error_table(
    s: &Setup,
    protocol: &CorrectionProtocol,
    sol: &GaussianSolutions,
    report: &CorrectionReport,
    pi: Option<&PiRun>,
    pi_moms: Option<&ResponseMoments>,
    theta: Option<ThetaRows>,
    (x_range, v_range): ((f64, f64), (f64, f64)),
    probe: &geardyn::Result<GaussianSolution>,
) -> Result<String, BoxErr> {
    let mut table = String::new();
    let n_test = protocol.windows().test().len();
    writeln!(
        table,
        "Chapter 4 case study: Eq. 4.60 average errors on [0.35, 0.4] s ({n_test} time points)"
    )?;
    writeln!(
        table,
        "Monte Carlo reference: {} paths, SRA1, dt = {:e} s (seed {}); Gaussian steps {:e} s; η trained on [0.25, 0.3] s with {} independent paths (seed {})",
        s.paths, s.dt, s.seed, s.gstep, s.train_paths, s.seed + 1
    )?;
    writeln!(
        table,
        "{:<36} {:>10} {:>10} {:>10} {:>10}",
        "Eq. 4.60 error (%)", "mu1", "mu2", "sigma1", "sigma2"
    )?;
    line(&mut table, "thesis (its corrected method)", THESIS_EQ_4_60)?;
    let frozen = "Gaussian, thesis form (frozen)";
    match (&sol.frozen, report.frozen) {
        (Err(e), _) => writeln!(table, "{frozen:<36} diverged: {e}")?,
        (Ok(_), Some(r)) => line(&mut table, frozen, r)?,
        (Ok(_), None) => writeln!(table, "{frozen:<36} no errors")?,
    }
    line(
        &mut table,
        "Gaussian, statistical linearisation",
        report.statistical,
    )?;
    line(&mut table, "statistical + η (corrected)", report.corrected)?;
    match (report.one_step, report.one_step_corrected) {
        (Some(m), Some(c)) => {
            line(&mut table, "one-step, as printed (Eqs. 4.29-4.31)", m)?;
            line(&mut table, "one-step + η (the thesis's method)", c)?;
        }
        _ => writeln!(
            table,
            "{:<36} failed: {}",
            "one-step, as printed",
            sol.one_step
                .as_ref()
                .err()
                .map_or("η fit failed".to_string(), |e| e.to_string())
        )?,
    }
    match pi_moms {
        Some(m) => line(&mut table, "grid path integration", report.errors_of(m)?)?,
        None => writeln!(
            table,
            "{:<36} not run (--pi to run it)",
            "grid path integration"
        )?,
    }
    line(
        &mut table,
        "MC standard error (avg, % of ref)",
        report.standard_error,
    )?;
    if let Some((paths, rows)) = theta {
        writeln!(
            table,
            "theta1 stochastic: window averages on [0.35, 0.4] s, {paths} paths, this run's angle ({}) / the other ({}): mu1 {:.4e} / {:.4e} m, mu2 {:.3e} / {:.3e} m/s, sigma1 {:.4e} / {:.4e} m, sigma2 {:.4e} / {:.4e} m/s",
            s.angle.name(), s.angle.other().name(),
            rows[0].0, rows[0].1, rows[1].0, rows[1].1, rows[2].0, rows[2].1, rows[3].0, rows[3].1
        )?;
    }
    // The means are below their Monte Carlo noise: the mean error in units of σ_MC.
    let z = report.mean_over_sigma(&ResponseMoments::of_gaussian(
        &sol.statistical,
        protocol.windows().test(),
    ));
    writeln!(
        table,
        "mean error / sigma_MC (%): statistical mu1 {:.2}, mu2 {:.2}; MC standard error / sigma_MC {:.2}",
        z[0],
        z[1],
        100.0 / (s.paths as f64).sqrt()
    )?;
    if let (Some(p), Some(m)) = (pi, pi_moms) {
        pi_lines(
            &mut table,
            s,
            p,
            report.mean_over_sigma(m),
            (x_range, v_range),
        )?;
    }
    match probe {
        Ok(p) => {
            let s: Vec<String> = p
                .points()
                .iter()
                .map(|q| format!("{:.2} s: {:.2e}", q.t(), q.std_x()))
                .collect();
            writeln!(table, "frozen-form sigma1 (m): {}", s.join(", "))?;
        }
        Err(e) => writeln!(table, "frozen form on [0, 0.1] s: {e}")?,
    }
    for f in &report.eta {
        writeln!(
            table,
            "eta[{}]: (gamma1, gamma2, varpi) = {:?}, kappa {}, training error {:.4} (uncorrected {:.4})",
            f.moment, f.parameters, f.kappa, f.training_error, f.uncorrected_error
        )?;
    }
    Ok(table)
}

/// The grid-PI lines of the error table: its mean errors in σ_MC, grid and mass.
fn pi_lines(
    table: &mut String,
    s: &Setup,
    p: &PiRun,
    z: [f64; 2],
    (x_range, v_range): ((f64, f64), (f64, f64)),
) -> Result<(), BoxErr> {
    let g = &p.grid;
    let cfg = s.pi.ok_or("grid PI without its settings")?;
    writeln!(
        table,
        "mean error / sigma_MC (%): grid PI mu1 {:.2}, mu2 {:.2}",
        z[0], z[1]
    )?;
    writeln!(
        table,
        "grid PI{}: {} x {} nodes on [{:e}, {:e}] m x [{}, {}] m/s (dx {:.2e} m, dv {:.3} m/s), dt = T_m/{} = {:e} s, {} RK4 sub-steps, Liouville Jacobian, cubic interpolation; {} operators ({:.0} MB); f1 cos(phi t) by variation of constants (linearised in contact); from the statistical-linearisation Gaussian at {} s",
        if s.pi_full { " (--pi-full)" } else { "" },
        g.nx(), g.nv(), x_range.0, x_range.1, v_range.0, v_range.1, g.dx(), g.dv(),
        cfg.per, p.dt, cfg.substeps, p.operators, p.megabytes, PI_START
    )?;
    writeln!(
        table,
        "grid PI mass: max loss/step {:.1e}, net renormalisation {:+.2e} over {} steps, max clipped/step {:.1e}, max boundary mass {:.1e}, |mass - 1| <= {:.1e}",
        p.report.max_lost, p.report.total_lost, p.report.steps, p.report.max_clipped,
        p.report.max_boundary, p.report.max_mass_error
    )?;
    Ok(())
}

/// Table 4.2 in our numbers beside the thesis's.
fn cost_table(
    s: &Setup,
    c: &Costs,
    report: &CorrectionReport,
    pi: Option<&PiRun>,
    (t_mc, t_train): (f64, f64),
    sol: &GaussianSolutions,
) -> Result<String, BoxErr> {
    let mut cost = String::new();
    let (threads, dt, cost_paths) = (c.threads, s.dt, s.cost_paths);
    let (h, h1, h2) = (c.sample, c.gaussian, c.training_sample);
    writeln!(cost, "\nTable 4.2 shape: cost of [0, 1.6] s (wall clock; Monte Carlo on {threads} threads, Gaussian solve and fit on one; SRA1 dt = {dt:e} s)")?;
    writeln!(cost, "  H  (one MC sample on [0, 1.6] s, measured over {cost_paths} paths) = {h:.4} s   [thesis 671.368 s]")?;
    writeln!(cost, "  H1 (Gaussian solve on [0, 1.6] s, statistical form)         = {h1:.3} s   [thesis 11.3 s] (frozen form: {:.3} s)", c.gaussian_frozen)?;
    writeln!(cost, "  H2 (one training sample on [0, 0.3] s, from the training run) = {h2:.4} s   [thesis 125.284 s]")?;
    writeln!(
        cost,
        "  fit of η (σ1, σ2; κ by 5-fold CV)                     = {:.2} s",
        c.fit
    )?;
    writeln!(
        cost,
        "{:<28} {:>22} {:>14} {:>14}",
        "", "formula", "ours (s)", "thesis (s)"
    )?;
    // The thesis's N_m = 100 (Table 4.2), then ours: the proposed method's training cost
    // scales with N_m like the Monte Carlo method's, so the saving is set by H2 / H.
    let mut sizes = vec![(100.0, Some(67136.8), Some(12539.7))];
    if s.train_paths != 100 {
        sizes.push((s.train_paths as f64, None, None));
    }
    let fmt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:>14.1}"));
    for (n, thesis_mc, thesis_proposed) in sizes {
        let rows = [
            ("MC method", "H x N_m", c.monte_carlo(n), fmt(thesis_mc)),
            (
                "proposed",
                "H1 + H2 x N_m + fit",
                c.proposed(n),
                fmt(thesis_proposed),
            ),
            (
                "saving (%)",
                "1 - proposed / MC",
                c.saving(n),
                fmt((n == 100.0).then_some(81.3)),
            ),
        ];
        for (what, formula, ours, thesis) in rows {
            writeln!(
                cost,
                "{:<28} {:>22} {:>14.1} {}",
                format!("{what}, N_m = {n}"),
                formula,
                ours,
                thesis
            )?;
        }
    }
    writeln!(
        cost,
        "{:<28} {:>22} {:>14.1}",
        format!("MC reference, {} paths", s.paths),
        "H x paths",
        h * s.paths as f64
    )?;
    // Monte Carlo alone at the corrected method's σ accuracy: the relative standard error
    // of a sample standard deviation is ≈ 1/√(2N).
    let e_sig = report.corrected[3].max(report.corrected[2]) / 100.0;
    let n_eq = Costs::paths_for_std(e_sig);
    writeln!(
        cost,
        "{:<28} {:>22} {:>14.1}",
        format!("MC alone, sigma to {:.0} %", 100.0 * e_sig),
        format!("H x {n_eq}"),
        h * n_eq
    )?;
    if let Some(p) = pi {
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
        writeln!(cost, "(grid PI on {threads} threads: build {:.1} s, {:.2} ms per step; [0, 1.6] s = {n16} steps, scaled from the {} steps run on [{PI_START}, {T_JOINT}] s in {:.1} s)", p.build, 1e3 * per_step, p.steps, p.run)?;
    } else {
        writeln!(
            cost,
            "{:<28} {:>22} {:>14}",
            "grid path integration", "-", "not run"
        )?;
    }
    writeln!(cost, "(measured here: reference run [0, 0.76] s {t_mc:.1} s, training run [0, 0.3] s {t_train:.1} s, Gaussian solves to 0.76 s: frozen {:.2} s, statistical {:.2} s)", sol.frozen_seconds, sol.statistical_seconds)?;
    Ok(cost)
}

/// `moments.csv`: the four moments of each method on the output grid (without 0.76 s).
fn moments_csv(
    out: &Path,
    grid: &[f64],
    mc: &EnsembleStats,
    sol: &GaussianSolutions,
    corr: &geardyn::pi::Correction,
    pi: Option<&PiRun>,
) -> Result<(), BoxErr> {
    let mut csv = String::from(
        "t,mc_mu1,mc_mu2,mc_sigma1,mc_sigma2,sl_mu1,sl_mu2,sl_sigma1,sl_sigma2,corr_mu1,corr_mu2,corr_sigma1,corr_sigma2,thesis_mu1,thesis_mu2,thesis_sigma1,thesis_sigma2,pi_mu1,pi_mu2,pi_sigma1,pi_sigma2\n",
    );
    let all: Vec<usize> = (0..grid.len()).collect();
    let m = ResponseMoments::of_ensemble(mc, &all);
    for (i, t) in grid[..grid.len() - 1].iter().enumerate() {
        let p = &sol.statistical.points()[i];
        let c = corr.moments(p);
        let th = sol.frozen.as_ref().ok().map(|s| s.points()[i]);
        let thv = th.map_or([f64::NAN; 4], |q| {
            [q.mean()[0], q.mean()[1], q.std_x(), q.std_v()]
        });
        let pim = pi.map_or([f64::NAN; 4], |p| p.moments[i]);
        let row = [
            m.mean_x[i],
            m.mean_v[i],
            m.std_x[i],
            m.std_v[i],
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
            pim[3],
        ];
        write!(csv, "{t}")?;
        for v in row {
            write!(csv, ",{v:e}")?;
        }
        csv.push('\n');
    }
    std::fs::write(out.join("moments.csv"), csv)?;
    Ok(())
}

/// What the PDF outputs (Figs. 4.7, 4.8) draw from.
struct Pdfs<'a> {
    mc: &'a EnsembleStats,
    sl: &'a GaussianSolution,
    corr: &'a geardyn::pi::Correction,
    pi: Option<&'a PiRun>,
    i_marg: usize,
    i_joint: usize,
}

/// Fig. 4.7: the marginal PDFs of x and ẋ at 0.39 s (Monte Carlo histogram, statistical
/// Gaussian, corrected, grid PI interpolated to the histogram centres), CSV and SVG.
fn marginal_outputs(out: &Path, f: &Pdfs<'_>) -> Result<(), BoxErr> {
    let (hx, hv) = (f.mc.histogram(0, f.i_marg), f.mc.histogram(1, f.i_marg));
    let nsl = f.sl.points()[f.i_marg].normal()?;
    let ncorr = f.corr.apply(&f.sl.points()[f.i_marg])?;
    let (cx, dx, cv, dv) = (hx.centers(), hx.density(), hv.centers(), hv.density());
    let nan = |n: usize| vec![f64::NAN; n];
    let (pi_x, pi_v) = match f.pi {
        Some(p) => (p.marginal.marginal_x_at(&cx), p.marginal.marginal_v_at(&cv)),
        None => (nan(cx.len()), nan(cv.len())),
    };
    let (slx, corrx): (Vec<f64>, Vec<f64>) = cx
        .iter()
        .map(|&x| (nsl.marginal_x(x), ncorr.marginal_x(x)))
        .unzip();
    let (slv, corrv): (Vec<f64>, Vec<f64>) = cv
        .iter()
        .map(|&v| (nsl.marginal_v(v), ncorr.marginal_v(v)))
        .unzip();
    let mut mcsv = String::from(
        "x,mc_pdf_x,sl_pdf_x,corr_pdf_x,pi_pdf_x,v,mc_pdf_v,sl_pdf_v,corr_pdf_v,pi_pdf_v\n",
    );
    for i in 0..cx.len() {
        let row = [
            cx[i], dx[i], slx[i], corrx[i], pi_x[i], cv[i], dv[i], slv[i], corrv[i], pi_v[i],
        ];
        let cells: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        writeln!(mcsv, "{}", cells.join(","))?;
    }
    std::fs::write(out.join("marginals_0.39s.csv"), mcsv)?;
    // x and its density in one prefix (x (mm) beside PDF (1/mm)).
    let (lx, unit) = support::length_unit(cx.iter().fold(0.0, |a, x| x.abs().max(a)));
    let (xlabel, ylabel) = (format!("x ({unit})"), format!("PDF (1/{unit})"));
    for (file, caption, xlabel, ylabel, scale, c, d, sl, corr, pi) in [
        (
            "marginal_x_0.39s.svg",
            "Fig. 4.7: PDF of x at 0.39 s",
            xlabel.as_str(),
            ylabel.as_str(),
            lx,
            &cx,
            &dx,
            &slx,
            &corrx,
            &pi_x,
        ),
        (
            "marginal_v_0.39s.svg",
            "Fig. 4.7: PDF of ẋ at 0.39 s",
            "ẋ (m/s)",
            "PDF (s/m)",
            1.0,
            &cv,
            &dv,
            &slv,
            &corrv,
            &pi_v,
        ),
    ] {
        let xs: Vec<f64> = c.iter().map(|x| x * scale).collect();
        let ys = |v: &[f64]| -> Vec<f64> { v.iter().map(|p| p / scale).collect() };
        let mut series = vec![
            Series::line("Monte Carlo (histogram)", &xs, &ys(d), 0),
            Series::line("statistical linearisation", &xs, &ys(sl), 1).styled(Style::Dashed),
            Series::line("statistical + η", &xs, &ys(corr), 2),
        ];
        if f.pi.is_some() {
            series
                .push(Series::line("grid path integration", &xs, &ys(pi), 3).styled(Style::Dashed));
        }
        line_figure(&out.join(file), caption, xlabel, ylabel, &series, true)?;
    }
    Ok(())
}

/// Fig. 4.8: the joint PDF at 0.76 s (Monte Carlo, corrected, grid PI), CSV and SVG.
fn joint_outputs(out: &Path, f: &Pdfs<'_>) -> Result<(), BoxErr> {
    let h2d = f.mc.histogram_2d(0, f.i_joint);
    let (jx, jv) = h2d.centers();
    let mc_joint = h2d.density();
    let jcorr = f.corr.apply(&f.sl.points()[f.i_joint])?;
    let cells = |p: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
        jx.iter()
            .flat_map(|&x| jv.iter().map(move |&v| (x, v)))
            .map(|(x, v)| p(x, v))
            .collect()
    };
    let corr_joint = cells(&|x, v| jcorr.density(x, v));
    let pi_joint = cells(&|x, v| f.pi.map_or(f64::NAN, |p| p.joint.at(x, v)));
    let mut jcsv = String::from("x,v,mc_pdf,corr_pdf,pi_pdf\n");
    let nv = jv.len();
    for (i, x) in jx.iter().enumerate() {
        for (j, v) in jv.iter().enumerate() {
            let k = i * nv + j;
            writeln!(
                jcsv,
                "{x:e},{v:e},{:e},{:e},{:e}",
                mc_joint[k], corr_joint[k], pi_joint[k]
            )?;
        }
    }
    std::fs::write(out.join("joint_0.76s.csv"), jcsv)?;
    let (lx, unit) = support::length_unit(jx.iter().fold(0.0, |a, x| x.abs().max(a)));
    let xs: Vec<f64> = jx.iter().map(|x| x * lx).collect();
    let per_unit = |p: &[f64]| -> Vec<f64> { p.iter().map(|d| d / lx).collect() };
    let mut maps = vec![
        (
            "joint_mc_0.76s.svg",
            "Fig. 4.8: Monte Carlo joint PDF at 0.76 s",
            &mc_joint,
        ),
        (
            "joint_corrected_0.76s.svg",
            "Fig. 4.8: statistical + η joint PDF at 0.76 s",
            &corr_joint,
        ),
    ];
    if f.pi.is_some() {
        maps.push((
            "joint_pi_0.76s.svg",
            "Fig. 4.8: grid path integration joint PDF at 0.76 s",
            &pi_joint,
        ));
    }
    for (file, caption, p) in maps {
        heatmap_figure(
            &out.join(file),
            caption,
            &format!("x ({unit})"),
            "ẋ (m/s)",
            &xs,
            &jv,
            &per_unit(p),
        )?;
    }
    Ok(())
}

/// What [`moment_figures`] draws from.
struct FigureInputs<'a> {
    out: &'a Path,
    sys: &'a Ch4,
    dt: f64,
    seed: u64,
    windows: &'a Windows,
    mc: &'a EnsembleStats,
    training: &'a EnsembleStats,
    sl: &'a GaussianSolution,
    corrected: &'a dyn Fn(usize) -> [f64; 5],
    pi: Option<&'a [[f64; 4]]>,
    period: (f64, f64),
}

const UM: f64 = 1e6;

fn scaled(v: &[f64], scale: f64) -> Vec<f64> {
    v.iter().map(|x| x * scale).collect()
}

/// Fig. 4.2 (one sample of x over [0, 0.4] s), Fig. 4.3 (μ1, μ2 on the test window: Monte
/// Carlo, Gaussian, grid PI), Fig. 4.4 (σ2 on the training window: Monte Carlo and the
/// Gaussian base η is fitted to), Fig. 4.5 (σ2 over four mesh periods, the period T and
/// T_m marked) and Fig. 4.6 (σ2 on the test window: Monte Carlo and the corrected
/// solution); every series also as CSV.
fn moment_figures(f: &FigureInputs<'_>) -> Result<(), BoxErr> {
    // Fig. 4.2: path 0 of the reference seed, every 0.1 ms.
    let sample_grid: Vec<f64> = (0..=4000).map(|i| i as f64 * 1e-4).collect();
    let one = Ensemble::new(
        f.sys,
        Sra1,
        EnsembleConfig::new(1, 0.0, &sample_grid, f.dt)?
            .seed(f.seed)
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
        &sample_with_windows(&sample_grid, &x),
        false,
    )?;
    support::csv_text(&["t_s", "x_um"], &[&sample_grid, &x])
        .map(|c| std::fs::write(f.out.join("fig4_2_sample_response.csv"), c))??;
    let (test, train) = (f.windows.test(), f.windows.train());
    let (tt, tr) = (f.windows.test_times(), f.windows.train_times());
    let mc_test = ResponseMoments::of_ensemble(f.mc, test);
    let avg = mc_test.window_average();
    let all_train: Vec<usize> = (0..f.training.grid().len()).collect();
    let mc_train = ResponseMoments::of_ensemble(f.training, &all_train);
    let sl_test = ResponseMoments::of_gaussian(f.sl, test);
    let sl_train = ResponseMoments::of_gaussian(f.sl, train);
    let corr_test: Vec<[f64; 5]> = test.iter().map(|&i| (f.corrected)(i)).collect();
    let pi_test =
        |k: usize| -> Option<Vec<f64>> { f.pi.map(|p| test.iter().map(|&i| p[i][k]).collect()) };
    // Fig. 4.3
    for (k, name, unit, scale, file) in [
        (0, "μ1 = E x", "µm", UM, "fig4_3a_mean_x"),
        (1, "μ2 = E ẋ", "mm/s", 1e3, "fig4_3b_mean_v"),
    ] {
        let mc_k = scaled(mc_test.columns()[k], scale);
        let mut series = vec![
            Series::line("Monte Carlo", &tt, &mc_k, 0),
            Series::line(
                "Gaussian (statistical)",
                &tt,
                &scaled(sl_test.columns()[k], scale),
                1,
            )
            .styled(Style::Dashed),
        ];
        if let Some(p) = pi_test(k) {
            series.push(
                Series::line("grid path integration", &tt, &scaled(&p, scale), 2)
                    .styled(Style::Dashed),
            );
        }
        // μ2 oscillates about zero: its relative error has no level to draw.
        if k == 0 {
            let e = THESIS_EQ_4_60[0];
            series.extend(band(&thesis_band(e), &tt, avg[0] * scale, e, 5));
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
    let mm = |v: &[f64]| scaled(v, 1e3);
    // Fig. 4.4
    line_figure(
        &f.out.join("fig4_4_training_sigma_v.svg"),
        "Fig. 4.4: σ2 on the training window [0.25, 0.3] s",
        "t (s)",
        "σ2 (mm/s)",
        &[
            Series::line("Monte Carlo (training run)", &tr, &mm(&mc_train.std_v), 0),
            Series::line("Gaussian base (statistical)", &tr, &mm(&sl_train.std_v), 1)
                .styled(Style::Dashed),
        ],
        false,
    )?;
    periodicity_figure(f.out, &tr, &mc_train.std_v, f.period)?;
    // Fig. 4.6
    let corr_v: Vec<f64> = corr_test.iter().map(|c| c[3] * 1e3).collect();
    let e = THESIS_EQ_4_60[3];
    let mut s6 = vec![
        Series::line("Monte Carlo (reference)", &tt, &mm(&mc_test.std_v), 0),
        Series::line("statistical + η (corrected)", &tt, &corr_v, 1).styled(Style::Dashed),
    ];
    s6.extend(band(&thesis_band(e), &tt, avg[3] * 1e3, e, 5));
    line_figure(
        &f.out.join("fig4_6_testing_sigma_v.svg"),
        "Fig. 4.6: σ2 on the test window [0.35, 0.4] s",
        "t (s)",
        "σ2 (mm/s)",
        &s6,
        false,
    )?;
    let corr_x: Vec<f64> = corr_test.iter().map(|c| c[2] * UM).collect();
    let um = |v: &[f64]| scaled(v, UM);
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
            &um(&mc_test.mean_x),
            &mm(&mc_test.mean_v),
            &um(&mc_test.std_x),
            &mm(&mc_test.std_v),
            &um(&sl_test.mean_x),
            &mm(&sl_test.mean_v),
            &corr_x,
            &corr_v,
        ],
    )?;
    std::fs::write(f.out.join("fig4_3_fig4_6_test_window.csv"), csv)?;
    let csv = support::csv_text(
        &["t_s", "mc_sigma2_mm_s", "gauss_sigma2_mm_s"],
        &[&tr, &mm(&mc_train.std_v), &mm(&sl_train.std_v)],
    )?;
    std::fs::write(f.out.join("fig4_4_fig4_5_training_window.csv"), csv)?;
    Ok(())
}

/// The label of the thesis's Eq. 4.60 average error `e` (%) about the Monte Carlo mean.
fn thesis_band(e: f64) -> String {
    format!("MC window mean ± {e} % (thesis's Eq. 4.60 error)")
}

/// Fig. 4.2's series: the sample, and the thesis's training and test windows
/// ([0.25, 0.3] s, [0.35, 0.4] s; §4.4.1) as dashed verticals over the sample's range.
fn sample_with_windows(t: &[f64], x: &[f64]) -> Vec<Series> {
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let mut series = vec![Series::line("x", t, x, 0)];
    for (k, (label, ends)) in [
        ("thesis's training window", [0.25, 0.3]),
        ("thesis's test window", [0.35, 0.4]),
    ]
    .into_iter()
    .enumerate()
    {
        for (j, te) in ends.into_iter().enumerate() {
            let l = if j == 0 { label } else { "" };
            series.push(Series::line(l, &[te, te], &[lo, hi], 3 + k).styled(Style::Dashed));
        }
    }
    series
}

/// Fig. 4.5: σ2 of the training run over four mesh periods from 0.25 s, the period T and
/// the split T_m marked.
fn periodicity_figure(
    out: &Path,
    tr: &[f64],
    sigma_v: &[f64],
    (period, split): (f64, f64),
) -> Result<(), BoxErr> {
    let end = 0.25 + 4.0 * period;
    let idx: Vec<usize> = (0..tr.len()).filter(|&i| tr[i] <= end).collect();
    let t5: Vec<f64> = idx.iter().map(|&i| tr[i]).collect();
    let s5: Vec<f64> = idx.iter().map(|&i| sigma_v[i] * 1e3).collect();
    let (lo, hi) = s5.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let mut series = vec![Series::line("σ2, Monte Carlo", &t5, &s5, 0)];
    for n in 0..=4 {
        let tn = 0.25 + n as f64 * period;
        let label = if n == 0 { "period T" } else { "" };
        series.push(Series::line(label, &[tn, tn], &[lo, hi], 3).styled(Style::Dashed));
        if n < 4 {
            let tm = tn + split;
            let label = match (n, split == T_M) {
                (0, true) => "T_m = 1.5 ms (thesis)",
                (0, false) => "T_m (0.6 T)",
                _ => "",
            };
            series.push(Series::line(label, &[tm, tm], &[lo, hi], 4).styled(Style::Dashed));
        }
    }
    line_figure(
        &out.join("fig4_5_periodicity_sigma_v.svg"),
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
    Ok(())
}

/// The thesis's Eq. 4.60 study replicated (§4.4.3.1 with Table 4.2's `N_m`): replicate `k`
/// fits η on training shard `k` (`N_m` paths) and compares with reference shard `k`
/// (`N_m` paths); every error in each reading of `ch4::READINGS`.
struct ThesisProtocol {
    nm: u64,
    /// Statistical + η, one row per replicate.
    statistical: Vec<[f64; 5]>,
    /// One-step + η (the thesis's method), one row per replicate (empty where its base or
    /// a fit failed).
    one_step: Vec<[f64; 5]>,
    /// The Monte Carlo moments of the reference shards no replicate uses (pooled) as the
    /// method: the error sampling alone makes against one `N_m`-path reference.
    floor: Option<(u64, Vec<[f64; 5]>)>,
    /// Statistical + η and one-step + η against the whole reference, every reading.
    full: [f64; 5],
    full_one_step: Option<[f64; 5]>,
}

/// [`ThesisProtocol`] from the training shards and the test-window moments of the
/// reference shards.
fn thesis_protocol(
    protocol: &CorrectionProtocol,
    sol: &GaussianSolutions,
    fits: &geardyn::studies::CorrectionFits,
    report: &CorrectionReport,
    train: &[EnsembleStats],
    refs: &[ResponseMoments],
    nm: u64,
) -> Result<ThesisProtocol, BoxErr> {
    use ch4::{eq460_readings, pooled, replicate_errors};
    let test = protocol.windows().test();
    let k = train.len().min(refs.len());
    if k == 0 {
        return Err("no training or reference shard of N_m paths".into());
    }
    let (mut statistical, mut one_step, mut one_ok) = (Vec::new(), Vec::new(), true);
    for i in 0..k {
        let f = protocol.fit(&sol.statistical, &train[i])?;
        let m = ResponseMoments::of_corrected(&f.correction(), &sol.statistical, test);
        statistical.push(eq460_readings(&m, &refs[i])?);
        match (&sol.one_step, one_ok) {
            (Ok(base), true) => match protocol.fit(base, &train[i]) {
                Ok(f) => {
                    let m = ResponseMoments::of_corrected(&f.correction(), base, test);
                    one_step.push(eq460_readings(&m, &refs[i])?);
                }
                Err(_) => one_ok = false,
            },
            _ => one_ok = false,
        }
    }
    if !one_ok {
        one_step.clear();
    }
    let floor = (refs.len() > k)
        .then(|| -> Result<_, BoxErr> {
            let others = pooled(&refs[k..], nm);
            Ok((
                (refs.len() - k) as u64 * nm,
                replicate_errors(&[others], &refs[..k])?,
            ))
        })
        .transpose()?;
    let full = eq460_readings(
        &ResponseMoments::of_corrected(&fits.statistical.correction(), &sol.statistical, test),
        &report.reference,
    )?;
    let full_one_step = match (&sol.one_step, &fits.one_step) {
        (Ok(base), Some(f)) => Some(eq460_readings(
            &ResponseMoments::of_corrected(&f.correction(), base, test),
            &report.reference,
        )?),
        _ => None,
    };
    Ok(ThesisProtocol {
        nm,
        statistical,
        one_step,
        floor,
        full,
        full_one_step,
    })
}

/// One line of mean ± se cells.
fn se_line(t: &mut String, name: &str, cells: [(f64, f64); 5]) -> std::fmt::Result {
    write!(t, "{name:<40}")?;
    for (m, se) in cells {
        write!(t, " {:>8.2} ± {:<5.2}", m, se)?;
    }
    writeln!(t)
}

/// The Eq. 4.60 table under the thesis's protocol, every reading, and the same readings
/// against the whole reference.
fn protocol_table(p: &ThesisProtocol, report: &CorrectionReport) -> Result<String, BoxErr> {
    use ch4::{summary, READINGS, THESIS_READINGS};
    let mut t = String::new();
    let k = p.statistical.len();
    writeln!(
        t,
        "\nEq. 4.60 error (%) under the thesis's protocol: η trained on N_m = {nm} paths, reference N_m = {nm} paths; mean ± se over {k} replicates (training shard k, reference shard k, independent)",
        nm = p.nm
    )?;
    write!(t, "{:<40}", "denominator")?;
    for r in READINGS {
        write!(t, " {r:>16}")?;
    }
    writeln!(t)?;
    se_line(&mut t, "thesis", THESIS_READINGS.map(|v| (v, 0.0)))?;
    se_line(&mut t, "statistical + η", summary(&p.statistical))?;
    if p.one_step.is_empty() {
        writeln!(t, "{:<40} failed", "one-step + η (the thesis's method)")?;
    } else {
        se_line(
            &mut t,
            "one-step + η (the thesis's method)",
            summary(&p.one_step),
        )?;
    }
    if let Some((n, f)) = &p.floor {
        se_line(
            &mut t,
            &format!("MC of {n} other paths (sampling floor)"),
            summary(f),
        )?;
    }
    writeln!(
        t,
        "(an exact mean errs by 100 sqrt(2/pi)/sqrt(N_m) = {:.2} % of sigma against an N_m-path reference: Eq. 4.60's mu2 over sigma2_MC cannot reach the thesis's 2.25 % at N_m = {})",
        100.0 * (2.0 / std::f64::consts::PI).sqrt() / (p.nm as f64).sqrt(),
        p.nm
    )?;
    write!(
        t,
        "against the whole reference ({} paths):",
        report.reference_paths
    )?;
    for (r, v) in READINGS.iter().zip(p.full) {
        write!(t, " {r} {v:.2},")?;
    }
    if let Some(o) = p.full_one_step {
        write!(t, " one-step + η:")?;
        for (r, v) in READINGS.iter().zip(o) {
            write!(t, " {r} {v:.2},")?;
        }
    }
    writeln!(t)?;
    Ok(t)
}

/// A reading of the thesis's "stable after 2.5 s" (Fig. 4.2): the last time on [0, 0.4] s
/// (every 1e-4 s) at which the statistical Gaussian from rest at 0 differs from the one
/// from rest at [`SETTLED_START`] (long forgotten) by more than 2 % of σ1 in μ1 or σ1 (s).
fn settling_time(protocol: &CorrectionProtocol, sys: &Ch4) -> Result<f64, BoxErr> {
    let grid: Vec<f64> = (1..=4000).map(|i| i as f64 * 1e-4).collect();
    let solve = |t0: f64| {
        Gaussian::new(protocol.gauss_step())?
            .with_form(GaussianForm::Statistical)
            .solve(sys, t0, State::<2>::zeros(), Matrix2::zeros(), &grid)
    };
    let (a, b) = (solve(0.0)?, solve(SETTLED_START)?);
    let mut settle = 0.0;
    for (t, (p, q)) in grid.iter().zip(a.points().iter().zip(b.points())) {
        let off = (p.mean()[0] - q.mean()[0])
            .abs()
            .max((p.std_x() - q.std_x()).abs());
        if off > 0.02 * q.std_x() {
            settle = *t;
        }
    }
    Ok(settle)
}

/// `--zeta-sweep`: the thesis's protocol ([`SWEEP_REPLICATES`] replicates of `N_m`-path
/// training and reference; statistical + η and one-step + η) at each damping ratio, every
/// reading of Eq. 4.60; `zeta_sweep.csv`.
fn zeta_sweep(s: &Setup, zetas: &[f64]) -> Result<(), BoxErr> {
    use ch4::{replicate_errors, summary, READINGS, THESIS_READINGS};
    if s.values != Values::Identified {
        return Err("--zeta-sweep runs on the identified values".into());
    }
    let zetas = if zetas.is_empty() {
        SWEEP_ZETAS.to_vec()
    } else {
        zetas.to_vec()
    };
    let windows = ch4::windows(&[])?;
    let (test, test_times) = (windows.test(), windows.test_times());
    let all: Vec<usize> = (0..test_times.len()).collect();
    let n = s.nm * SWEEP_REPLICATES;
    println!(
        "Eq. 4.60 error (%) under the thesis's protocol at each damping ratio: statistical + η (S) and one-step + η (O), N_m = {} training and reference paths, mean ± se over {SWEEP_REPLICATES} replicates (training seed {}, reference seed {}, shard k of each)",
        s.nm,
        s.seed + 1,
        s.seed
    );
    let mut t = format!("{:<40}", "zeta");
    for r in READINGS {
        write!(t, " {r:>16}")?;
    }
    writeln!(t, " {:>14}", "MC mean x / se")?;
    se_line(&mut t, "thesis", THESIS_READINGS.map(|v| (v, 0.0)))?;
    print!("{t}");
    let mut csv = String::from("zeta,method,replicates,nm");
    for r in READINGS {
        write!(csv, ",{r},{r} se")?;
    }
    csv.push_str(",mc_mean_x_over_se\n");
    for z in zetas {
        let values = values::Chapter4Values {
            pinion_angle: s.angle.form(),
            ..Values::Identified.chapter4()
        }
        .with_damping_ratio(z);
        let sys = values::chapter4_with(&values)?
            .with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY)?);
        let period = ch4::eta_period(sys.inner());
        let protocol =
            CorrectionProtocol::new(windows.clone(), s.dt, s.gstep, ch4::eta_options(period)?)?;
        let one_step = GaussianForm::OneStep(geardyn::pi::OneStepSpan::SinceStart);
        let bases = [
            (
                "S",
                protocol.solve(&sys, GaussianForm::Statistical, windows.grid()),
            ),
            ("O", protocol.solve(&sys, one_step, windows.grid())),
        ];
        let train_cfg = protocol.ensemble_config(n, &windows.train_times(), s.seed + 1)?;
        let (_, train, _) = sharded(&sys, train_cfg, s.nm, "training", |st| st.clone())?;
        let ref_cfg = protocol.ensemble_config(n, &test_times, s.seed)?;
        let (_, refs, _) = sharded(&sys, ref_cfg, s.nm, "reference", |st| {
            ResponseMoments::of_ensemble(st, &all)
        })?;
        let level = refs
            .iter()
            .map(|r| {
                r.mean_x
                    .iter()
                    .zip(&r.std_x)
                    .map(|(m, sd)| m / (sd / (s.nm as f64).sqrt()))
                    .sum::<f64>()
                    / r.t.len() as f64
            })
            .sum::<f64>()
            / refs.len() as f64;
        for (method, base) in &bases {
            let corrected = base.as_ref().map_err(|e| e.to_string()).and_then(|base| {
                train
                    .iter()
                    .map(|tr| {
                        let f = protocol.fit(base, tr).map_err(|e| e.to_string())?;
                        Ok(ResponseMoments::of_corrected(&f.correction(), base, test))
                    })
                    .collect::<Result<Vec<_>, String>>()
            });
            let corrected = match corrected {
                Ok(c) => c,
                Err(e) => {
                    println!("{:<40} failed: {e}", format!("{z:e} {method}"));
                    continue;
                }
            };
            let sm = summary(&replicate_errors(&corrected, &refs)?);
            let mut line = String::new();
            se_line(&mut line, &format!("{z:e} {method}"), sm)?;
            println!("{} {level:>14.1}", line.trim_end());
            write!(csv, "{z},{method},{},{}", refs.len(), s.nm)?;
            for (m, se) in sm {
                write!(csv, ",{m},{se}")?;
            }
            writeln!(csv, ",{level}")?;
        }
    }
    std::fs::write(s.out.join("zeta_sweep.csv"), csv)?;
    println!("wrote {}", s.out.join("zeta_sweep.csv").display());
    Ok(())
}

/// What the comparison rows are made of.
struct Rows<'a> {
    sys: &'a Ch4,
    setup: &'a Setup,
    thesis: &'a ThesisProtocol,
    report: &'a CorrectionReport,
    costs: &'a Costs,
    /// [`settling_time`].
    settle: f64,
}

/// Every number of Chapter 4 beside ours (`comparison.csv`): the Eq. 4.60 errors under the
/// thesis's protocol (the rows that count) and against the whole reference (reported),
/// `T_m` of Eq. 4.58, the inputs of §4.4, the settling the thesis reads off Fig. 4.2, and
/// Table 4.2.
fn comparison(r: &Rows<'_>) -> Result<Comparison, BoxErr> {
    use ch4::{summary, READINGS, THESIS_READINGS};
    let mut comparison = Comparison::new();
    let nm = r.thesis.nm;
    let mu2_reading = Tolerance::report(
        "the other reading of Eq. 4.60 for mu2: mu2 oscillates about zero, so over abs(mu2_MC) the error is set by its zero crossings; Eq. 4.60 prints sigma2_MC as the denominator (the mu2 / sigma2_MC row is the one compared)",
    );
    for (method, reps) in [
        ("statistical + eta", &r.thesis.statistical),
        ("one-step + eta (the thesis's method)", &r.thesis.one_step),
    ] {
        if reps.is_empty() {
            continue;
        }
        let sm = summary(reps);
        for k in 0..5 {
            comparison.push(
                format!(
                    "Eq. 4.60 error of {} (%), {method}, N_m = {nm} training and reference, mean of {} replicates",
                    READINGS[k],
                    reps.len()
                ),
                THESIS_READINGS[k],
                sm[k].0,
                sm[k].1,
                if k == 2 {
                    mu2_reading.clone()
                } else {
                    Tolerance::Factor(2.0)
                },
            )?;
        }
    }
    let whole = Tolerance::report(format!(
        "against the whole {}-path reference and the {}-path training, not the thesis's protocol (N_m = {NM}): the error without most of the sampling noise",
        r.report.reference_paths, r.setup.train_paths
    ));
    let se = r.report.standard_error;
    let mu2_se = 100.0 / (r.report.reference_paths as f64).sqrt();
    for (k, se) in [(0, se[0]), (1, mu2_se), (3, se[2]), (4, se[3])] {
        comparison.push(
            format!(
                "Eq. 4.60 error of {} (%), statistical + eta, whole reference",
                READINGS[k]
            ),
            THESIS_READINGS[k],
            r.thesis.full[k],
            se,
            whole.clone(),
        )?;
    }
    let co = r.sys.inner().coefficients();
    let t_m = co.mesh().stiffness().double_fraction() * co.mesh().stiffness().period()
        / co.pinion().speed();
    comparison.push(
        "T_m of Eq. 4.58, the double-tooth part of the mesh period (s)",
        T_M,
        t_m,
        0.0,
        Tolerance::Absolute(0.5e-4),
    )?;
    let load = r.sys.inner().load();
    let harmonic = load.harmonics().first().ok_or("no load harmonic")?;
    let input = Tolerance::Relative(0.0);
    for (item, thesis, ours) in [
        (
            "friction coefficient mu (input, Section 4.4)",
            0.04,
            co.friction().coefficient(),
        ),
        ("load f0 (input, Section 4.4)", 2.0e4, load.mean()),
        ("load f1 (input, Section 4.4)", 2.0e3, harmonic.amplitude()),
        (
            "load frequency phi (rad/s, input, Section 4.4)",
            100.0,
            harmonic.omega(),
        ),
        (
            "white-noise intensity r (input, Section 4.4)",
            2.0e3,
            r.sys.noise().intensity(),
        ),
        (
            "N_m, Monte Carlo samples of the training and of the reference (Table 4.2)",
            100.0,
            nm as f64,
        ),
    ] {
        comparison.push(item, thesis, ours, 0.0, input.clone())?;
    }
    comparison.push(
        "time from which the response is stable (s), Fig. 4.2",
        0.25,
        r.settle,
        0.0,
        Tolerance::report(
            "the thesis judges it by eye on one sample path and prints 2.5 s, past the 0.4 s it shows (read as 0.25 s, its training window's start); ours: the last time the statistical Gaussian from rest differs from a long-settled one by over 2 % of sigma1 in mu1 or sigma1",
        ),
    )?;
    let c = r.costs;
    let seconds = Tolerance::report("run time in seconds of another machine and solver");
    for (item, thesis, ours) in [
        ("H, one MC sample on [0, 1.6] s (s)", 671.368, c.sample),
        ("H1, Gaussian solve on [0, 1.6] s (s)", 11.3, c.gaussian),
        ("H2, one training sample (s)", 125.284, c.training_sample),
        (
            "Table 4.2 MC method at N_m = 100, H x N_m (s)",
            67136.8,
            c.monte_carlo(100.0),
        ),
        (
            "Table 4.2 proposed method at N_m = 100, H1 + H2 x N_m (+ fit) (s)",
            12539.7,
            c.proposed(100.0),
        ),
    ] {
        comparison.push(item, thesis, ours, 0.0, seconds.clone())?;
    }
    // A ratio of two costs of one run: the training span over the whole span when the cost
    // per step is the same (0.3 / 1.6 = 0.1875).
    comparison.push(
        "H2 / H, a training sample over a full sample (Section 4.4.3.2)",
        125.284 / 671.368,
        c.training_sample / c.sample,
        0.0,
        Tolerance::Relative(0.1),
    )?;
    // Table 4.2's formula, 1 - (H1 + H2 N_m) / (H N_m) = 1 - H2/H - H1/(N_m H): the spans'
    // ratio less the Gaussian solve's share (a few points here, 0.02 in the thesis).
    let n = NM as f64;
    comparison.push(
        "Table 4.2 saving at N_m = 100, 1 - (H1 + H2 x N_m) / (H x N_m) (%)",
        81.3,
        100.0 * (1.0 - (c.gaussian + c.training_sample * n) / (c.sample * n)),
        0.0,
        Tolerance::Absolute(10.0),
    )?;
    comparison.push(
        "saving at N_m = 100 with the fit of eta, 1 - (H1 + H2 x N_m + fit) / (H x N_m) (%)",
        81.3,
        c.saving(n),
        0.0,
        Tolerance::report(
            "Table 4.2 does not count the fit of eta; ours (seconds on one core, kappa by cross-validation) is a machine's and code's fixed cost against 100 cheap samples",
        ),
    )?;
    Ok(comparison)
}
