//! Chapter 2 of the thesis, figure by figure and table by table: the friction model of
//! Eq. 2.15 with Table 2.1's pair.
//!
//! - §2.3, validation: free vibration of the two-degree-of-freedom form (Eqs. 2.1–2.2),
//!   the angular displacements of both gears (Fig. 2.4).
//! - §2.4, white-noise load (Eq. 2.19, Table 2.2), μ = 0.04 and μ = 0: δ and the contact
//!   force of one path under stochastic and deterministic load (Figs. 2.6–2.8) with the
//!   transient durations measured by `geardyn::analysis::Settling`; the Monte Carlo PDFs
//!   of δ and δ̇ at 0.1 s and 0.7 s (Figs. 2.9–2.12) with their mean and standard deviation
//!   beside the thesis's — the same study as the `quickstart` example
//!   (`examples/support/ch2.rs`).
//! - §2.5, diffusion load (Eq. 2.20, Table 2.3): the load processes S1 (constant), S2, S3
//!   (two realisations, Fig. 2.13), δ under them (Fig. 2.14), phase diagrams on
//!   [0.35, 0.4] s (Fig. 2.15), center distances (Eq. 2.23) against μ ∈ {0, …, 0.05}
//!   (Fig. 2.16) with their boxplots (Fig. 2.17) and the fraction above the deterministic
//!   one, the joint PDF of (δ, δ̇) at 0.3, 0.33, 0.36, 0.4 s (Fig. 2.18), the PDFs at 0.4 s
//!   (Figs. 2.19–2.20), Table 2.4 (deterministic responses at 0.4 s) and Table 2.5
//!   (safety-interval probabilities).
//!
//! The parameters the thesis omits are those of `docs/assumptions.md` (`src/presets.rs`).
//! Every figure is an SVG, every plotted series also a CSV; the tables are printed as
//! Markdown and written to `tables.md`. `docs/chapter2.md` discusses the numbers.
//!
//! ```text
//! cargo run --release --example chapter2 [-- --full] [--paths-noise N] [--paths-diffusion N]
//!                                        [--seed S] [--dt DT] [--out DIR]
//! ```

mod support;

use std::fmt::Write as _;
use std::io::Write as _;
use std::time::Instant;

use geardyn::analysis::{
    fraction_above, interval_probability, Boxplot, CenterDistance, FinalLevel, HistogramDensity,
    HistogramDensity2d, Settling, TimeWindow,
};
use geardyn::ensemble::{Ensemble, EnsembleConfig, NonFinitePolicy, SavePaths};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::Rk4;
use geardyn::presets;
use geardyn::studies::{Comparison, Tolerance};
use geardyn::system::{LoadInput, State, System};
use support::ch2::{self, NoiseArgs};
use support::{
    boxplot_figure, heatmap_figure, line_figure, markdown_table, mean_std, BoxSpec, Cli, Error,
    Output, Progress, Series, Style, MM,
};

const USAGE: &str = "usage: chapter2 [--full] [--paths-noise N] [--paths-diffusion N] \
[--seed S] [--dt DT] [--out DIR] [--values identified|by-eye]

  --full               larger ensembles (Section 2.4: 4000 paths per mu; Section 2.5: 1000)
  --paths-noise N      Section 2.4 paths per mu (default 500)
  --paths-diffusion N  Section 2.5 paths per mu (default 300)
  --seed S             master seed (default 20180702)
  --dt DT              SRA1 and RK4 step in s (default 0.05/w at the stiffest contact mode)
  --out DIR            output folder (default target/geardyn-output/chapter2)
  --values V           the omitted values: identified (default) or by-eye";

/// Fixed default seed (printed).
const DEFAULT_SEED: u64 = 20_180_702;
/// Default and `--full` ensemble sizes (paths per μ).
const NOISE_PATHS: (u64, u64) = (500, 4000);
const DIFFUSION_PATHS: (u64, u64) = (300, 1000);

/// Free vibration horizon (s) and samples (Fig. 2.4).
const FREE_T_END: f64 = 0.02;
const FREE_SAMPLES: usize = 2001;

/// Section 2.4 single-path runs: horizon and output spacing (s).
const PATH_T_END: f64 = 0.7;
const PATH_SPACING: f64 = 1.0e-4;
/// Final level of the settling analyser: the mean of the samples after this time (s).
const SETTLED_AFTER: f64 = 0.5;

/// Section 2.5: friction coefficients, horizon, the center-distance window.
const MUS_25: [f64; 6] = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05];
const MU_25: f64 = 0.04;
const WINDOW: (f64, f64) = (0.35, 0.4);
/// Output spacing before the window and inside it (s).
const COARSE: f64 = 5.0e-4;
const FINE: f64 = 2.0e-6;
/// Output spacing of the uniform grid of Figs. 2.13–2.14 (s).
const UNIFORM: f64 = 2.5e-5;
/// The times of Fig. 2.18 (s).
const JOINT_TIMES: [f64; 4] = [0.3, 0.33, 0.36, 0.4];
/// Realisations of the thesis's center-distance count (93 of 100).
const THESIS_REALISATIONS: usize = 100;
/// Safety intervals of Table 2.5: δ in mm, δ̇ in the thesis's (unstated) unit.
const SAFE_DELTA: (f64, f64) = (0.04, 0.055);
const SAFE_DELTA_DOT: (f64, f64) = (-16.0, 16.0);

/// Thesis values transcribed from the text.
const THESIS_TABLE_2_4_DELTA: [f64; 6] = [0.0515, 0.0431, 0.0511, 0.0515, 0.0508, 0.0453];
const THESIS_TABLE_2_4_DELTA_DOT: [f64; 6] = [-2.167, -10.59, 7.079, 6.854, -9.459, -28.38];
const THESIS_TABLE_2_5_DELTA: [f64; 6] = [91.0, 89.0, 85.0, 76.0, 87.0, 85.0];
const THESIS_TABLE_2_5_DELTA_DOT: [f64; 6] = [80.0, 79.0, 90.0, 90.0, 89.0, 87.0];
/// Center distances at μ = 0.04 over [0.35, 0.4] s (mm/s^½): S1, S2, S3.
const THESIS_CENTER: [f64; 3] = [0.34, 0.44, 0.59];

fn main() {
    let cli = Cli::parse(
        USAGE,
        &[
            "--paths-noise",
            "--paths-diffusion",
            "--seed",
            "--dt",
            "--out",
            "--values",
        ],
        &["--full"],
    );
    let values = ch2::values_flag(&cli);
    let auto_dt = match ch2::stochastic_step(&values, ch2::T_END) {
        Ok(dt) => dt,
        Err(e) => {
            eprintln!("chapter2: {e}");
            std::process::exit(1);
        }
    };
    let full = cli.has("--full");
    let pick = |(d, f): (u64, u64)| if full { f } else { d };
    let settings = Settings {
        paths_noise: cli.get("--paths-noise", pick(NOISE_PATHS)),
        paths_diffusion: cli.get("--paths-diffusion", pick(DIFFUSION_PATHS)),
        seed: cli.get("--seed", DEFAULT_SEED),
        dt: cli.get("--dt", auto_dt),
        out: cli.get("--out", "target/geardyn-output/chapter2".to_string()),
        values,
    };
    cli.require(
        settings.paths_noise >= 2 && settings.paths_diffusion >= 2,
        "--paths-noise and --paths-diffusion must be at least 2",
    );
    cli.require(
        settings.dt > 0.0 && settings.dt <= FINE,
        "--dt must be positive and at most 2e-6 s",
    );
    if let Err(e) = run(&settings) {
        eprintln!("chapter2: {e}");
        std::process::exit(1);
    }
}

struct Settings {
    paths_noise: u64,
    paths_diffusion: u64,
    seed: u64,
    dt: f64,
    out: String,
    values: presets::Chapter2Values,
}

fn run(s: &Settings) -> Result<(), Error> {
    let t_all = Instant::now();
    let mut out = Output::new(&s.out)?;
    let mut tables = String::new();
    println!("geardyn chapter2: the thesis's Chapter 2, figure by figure and table by table");
    println!("  seed {} (fixed default {DEFAULT_SEED})", s.seed);
    println!(
        "  Section 2.4: {} paths per mu; Section 2.5: {} paths per mu; step {:.2e} s",
        s.paths_noise, s.paths_diffusion, s.dt
    );
    println!();

    let mut comparison = Comparison::new();
    section_2_3(s, &mut out, &mut tables)?;
    section_2_4(s, &mut out, &mut tables, &mut comparison)?;
    section_2_5(s, &mut out, &mut tables, &mut comparison)?;

    println!("== Every number beside the thesis's (comparison.csv) ==");
    println!("{comparison}");
    out.write("comparison.csv", &comparison.to_csv())?;
    out.write("tables.md", &tables)?;
    out.list();
    println!();
    println!("total {:.1} s", t_all.elapsed().as_secs_f64());
    std::io::stdout().flush()?;
    Ok(())
}

/// Print a titled Markdown table and append it to `tables`.
fn emit(tables: &mut String, title: &str, table: &str, notes: &[&str]) {
    let mut block = format!("### {title}\n\n{table}");
    if !notes.is_empty() {
        block.push('\n');
        for n in notes {
            let _ = writeln!(block, "{n}");
        }
    }
    println!("{block}");
    tables.push_str(&block);
    tables.push('\n');
}

// ---------------------------------------------------------------------------------------
// Section 2.3
// ---------------------------------------------------------------------------------------

fn section_2_3(s: &Settings, out: &mut Output, tables: &mut String) -> Result<(), Error> {
    println!("== Section 2.3: free vibration of the Table 2.1 pair (Fig. 2.4) ==");
    let run = ch2::free_vibration(&s.values, FREE_T_END, FREE_SAMPLES)?;
    out.write("fig2_4_free_vibration.csv", &ch2::free_vibration_csv(&run))?;
    let theta1: Vec<f64> = run.x.iter().map(|x| x[0]).collect();
    let theta2: Vec<f64> = run.x.iter().map(|x| x[2]).collect();
    let path = out.path("fig2_4_free_vibration.svg");
    line_figure(
        &path,
        "Fig. 2.4: angular displacements in free vibration (μ = 0.04)",
        "t (s)",
        "θ (rad)",
        &[
            Series::line("θ1 (pinion)", &run.t, &theta1, 0),
            Series::line("θ2 (gear)", &run.t, &theta2, 1),
        ],
        true,
    )?;
    let delta: Vec<f64> = run.delta.iter().map(|d| d.0 * MM).collect();
    let path = out.path("fig2_4_free_vibration_delta.svg");
    line_figure(
        &path,
        "Fig. 2.4 (relative): δ = R_b1 θ1 − R_b2 θ2 in free vibration",
        "t (s)",
        "δ (mm)",
        &[Series::line("δ", &run.t, &delta, 0)],
        false,
    )?;
    let (dmin, dmax) = delta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
            (l.min(d), h.max(d))
        });
    let last = run.x.last().copied().unwrap_or_default();
    let rows = vec![
        vec![
            "adaptive steps (Dormand–Prince)".into(),
            run.steps.to_string(),
        ],
        vec![
            "contact-boundary crossings (events)".into(),
            run.crossings.to_string(),
        ],
        vec!["δ(0) (mm)".into(), format!("{:.4}", run.delta0 * MM)],
        vec!["δ range (mm)".into(), format!("[{dmin:.4}, {dmax:.4}]")],
        vec![
            format!("θ1, θ2 at {FREE_T_END} s (rad)"),
            format!("{:.4}, {:.4}", last[0], last[2]),
        ],
    ];
    emit(
        tables,
        "Section 2.3: free vibration (Fig. 2.4)",
        &markdown_table(&["quantity", "ours"], &rows),
        &["Thesis: Fig. 2.4 only (no numbers); the curves of Ref. [50] are not available to compare against."],
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Section 2.4
// ---------------------------------------------------------------------------------------

fn section_2_4(
    s: &Settings,
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
) -> Result<(), Error> {
    println!("== Section 2.4: white-noise load (Table 2.2) ==");
    // Figs. 2.9–2.12 and the moments: the quickstart's study.
    let study = ch2::white_noise_study(&NoiseArgs {
        program: "chapter2",
        paths: s.paths_noise,
        seed: s.seed,
        dt: s.dt,
        out: out.dir().to_path_buf(),
        values: s.values,
    })?;
    for p in study
        .written
        .iter()
        .filter(|p| !p.ends_with("comparison.csv"))
    {
        out.record(p.clone());
    }
    comparison.extend(study.comparison.clone());
    tables.push_str("### Section 2.4: moments of δ and δ̇ (Figs. 2.9–2.12)\n\n");
    tables.push_str(&study.table);
    tables.push('\n');

    // Fig. 2.5: a sample of the load Φ0 + Φ1 cos ωt + ξ, ξ held over h with per-sample
    // standard deviation s (Table 2.2), over the first 50 ms.
    {
        use geardyn::excitation::{Hold, SampledNoise, Signal};
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s.seed);
        let noise = presets::chapter2_noise_with(&s.values)?;
        let hold = s.values.noise_hold_time;
        let xi = SampledNoise::generate(noise, hold, 0.05, Hold::ZeroOrder, &mut rng)?;
        let load = presets::chapter2_with(&s.values, 0.0)?.load().clone();
        let n = ((0.05 / hold).round() as usize).clamp(1, 20_000);
        let t: Vec<f64> = (0..=n).map(|i| 0.05 * i as f64 / n as f64).collect();
        let phi: Vec<f64> = t
            .iter()
            .map(|&ti| (load.value(ti) + xi.value(ti)) * 1e-3)
            .collect();
        let det: Vec<f64> = t.iter().map(|&ti| load.value(ti) * 1e-3).collect();
        out.csv(
            "fig2_5_load_sample.csv",
            &["t_s", "phi_km_s2", "deterministic_km_s2"],
            &[&t, &phi, &det],
        )?;
        let p = out.path("fig2_5_load_sample.svg");
        line_figure(
            &p,
            &format!(
                "Fig. 2.5: a sample of the load (ξ held over h = {hold:.0e} s, s = 5×10³ m/s²)"
            ),
            "t (s)",
            "Φ (km/s²)",
            &[
                Series::line("Φ0 + Φ1 cos ωt + ξ", &t, &phi, 0),
                Series::line("Φ0 + Φ1 cos ωt", &t, &det, 1),
            ],
            false,
        )?;
    }

    // Figs. 2.6–2.8: one path (path 0 of the seed) under each load, on a fine grid.
    let n = (PATH_T_END / PATH_SPACING).round() as usize;
    let grid: Vec<f64> = (0..=n).map(|i| i as f64 * PATH_SPACING).collect();
    let noise = presets::chapter2_noise_with(&s.values)?;
    let mut paths = Vec::new(); // (mu, stochastic states, deterministic states)
    for mu in ch2::MUS {
        let system = presets::chapter2_with(&s.values, mu)?;
        let stochastic_system = system.clone().with_noise(noise);
        let config = EnsembleConfig::new(1, 0.0, &grid, s.dt)?
            .seed(s.seed)
            .save(SavePaths::All);
        let result = Ensemble::new(&stochastic_system, Sra1, config)
            .initial_state(State::<2>::zeros())
            .run()?;
        let stochastic = result.saved()[0].states.clone();
        let deterministic = Rk4::new(s.dt)?.solve_to_grid(&system, State::<2>::zeros(), &grid)?;
        let force = |states: &[State<2>]| -> Vec<f64> {
            let mut obs = [0.0; 3];
            grid.iter()
                .zip(states)
                .map(|(t, x)| {
                    system.observe(*t, x, &mut obs);
                    obs[2]
                })
                .collect()
        };
        let (fs, fd) = (force(&stochastic), force(&deterministic));
        paths.push((mu, stochastic, deterministic, fs, fd));
    }
    let delta_mm = |xs: &[State<2>]| -> Vec<f64> { xs.iter().map(|x| x[0] * MM).collect() };
    // CSV of every series of Figs. 2.6–2.8.
    let mut columns: Vec<Vec<f64>> = vec![grid.clone()];
    let mut header = vec!["t_s".to_string()];
    for (mu, st, de, fs, fd) in &paths {
        columns.push(delta_mm(st));
        header.push(format!("delta_mm_stochastic_mu{mu}"));
        columns.push(delta_mm(de));
        header.push(format!("delta_mm_deterministic_mu{mu}"));
        columns.push(fs.clone());
        header.push(format!("contact_force_N_stochastic_mu{mu}"));
        columns.push(fd.clone());
        header.push(format!("contact_force_N_deterministic_mu{mu}"));
    }
    let header_ref: Vec<&str> = header.iter().map(String::as_str).collect();
    let col_ref: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    out.csv("fig2_6_to_2_8_paths.csv", &header_ref, &col_ref)?;
    let (mu4, st4, de4, fs4, fd4) = &paths[1];
    let (mu0, st0, _, _, _) = &paths[0];
    let p = out.path("fig2_6_delta_stochastic_vs_deterministic.svg");
    line_figure(
        &p,
        &format!("Fig. 2.6: δ under stochastic and deterministic load (μ = {mu4})"),
        "t (s)",
        "δ (mm)",
        &[
            Series::line("stochastic", &grid, &delta_mm(st4), 0),
            Series::line("deterministic", &grid, &delta_mm(de4), 1),
        ],
        false,
    )?;
    let p = out.path("fig2_7_contact_force.svg");
    line_figure(
        &p,
        &format!("Fig. 2.7: contact force K g(δ) + α g(δ) δ̇ (μ = {mu4})"),
        "t (s)",
        "contact force (N/m · m = N per unit Q)",
        &[
            Series::line("stochastic", &grid, fs4, 0),
            Series::line("deterministic", &grid, fd4, 1),
        ],
        true,
    )?;
    let p = out.path("fig2_8_delta_with_without_friction.svg");
    line_figure(
        &p,
        "Fig. 2.8: δ under stochastic load with (μ = 0.04) and without (μ = 0) friction",
        "t (s)",
        "δ (mm)",
        &[
            Series::line(&format!("μ = {mu0}"), &grid, &delta_mm(st0), 0),
            Series::line(&format!("μ = {mu4}"), &grid, &delta_mm(st4), 1),
        ],
        false,
    )?;

    // Transient durations by the analyser: ±5 % of the mean after SETTLED_AFTER, on
    // stroboscopic samples one mesh period apart (the mesh ripple removed).
    let settle =
        Settling::relative(0.05)?.with_final_level(FinalLevel::MeanAfter(SETTLED_AFTER))?;
    let mesh_period = presets::chapter2_geometry()?.mesh_angle() / s.values.pinion_speed;
    let every = (mesh_period / PATH_SPACING).round() as usize;
    let strobe_t: Vec<f64> = grid.iter().step_by(every).copied().collect();
    let strobe = |xs: &[State<2>]| -> Vec<f64> { xs.iter().step_by(every).map(|x| x[0]).collect() };
    let fmt = |d: Option<f64>| d.map_or("not settled by 0.7 s".to_string(), |d| format!("{d:.3}"));
    let mut rows = Vec::new();
    for (mu, st, de, _, _) in &paths {
        let (thesis_st, thesis_de) = if *mu == 0.0 {
            ("0.2 (Fig. 2.8)", "—")
        } else {
            ("0.6 (Fig. 2.6)", "0.3 (Fig. 2.6)")
        };
        let d = settle.duration(&strobe_t, &strobe(de))?;
        rows.push(vec![
            format!("δ, deterministic load, one path"),
            mu.to_string(),
            thesis_de.into(),
            fmt(d.duration()),
        ]);
        let d = settle.duration(&strobe_t, &strobe(st))?;
        rows.push(vec![
            "δ, stochastic load, one path".into(),
            mu.to_string(),
            thesis_st.into(),
            fmt(d.duration()),
        ]);
    }
    for r in &study.runs {
        let m = settle.duration(&study.grid, &r.stats.mean_series(0))?;
        rows.push(vec![
            format!("ensemble mean of δ ({} paths)", r.stats.paths()),
            r.mu.to_string(),
            "—".into(),
            fmt(m.duration()),
        ]);
        let sd = settle.duration(&study.grid, &r.stats.std_series(0))?;
        rows.push(vec![
            format!("ensemble std of δ ({} paths)", r.stats.paths()),
            r.mu.to_string(),
            "—".into(),
            fmt(sd.duration()),
        ]);
    }
    emit(
        tables,
        "Section 2.4: transient durations (s), Figs. 2.6 and 2.8",
        &markdown_table(&["series", "mu", "thesis (by eye)", "ours (analyser)"], &rows),
        &[
            &format!("Ours: first time after which δ stays within ±5 % of its mean over t ≥ {SETTLED_AFTER} s (geardyn::analysis::Settling), sampled once per mesh period ({:.1} ms) for single paths, every 5 ms for ensemble statistics.", mesh_period * 1e3),
        ],
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Section 2.5
// ---------------------------------------------------------------------------------------

/// What one μ's Section 2.5 ensemble leaves behind (its saved paths are dropped).
struct Diffusion {
    mu: f64,
    /// Center distances (mm/s^½) of every path over the window.
    center: Vec<f64>,
    /// (δ mm, δ̇ mm/s) of every path at the Fig. 2.18 times.
    joint: Vec<Vec<(f64, f64)>>,
    /// Paths 0 and 1 (S2, S3) on the whole grid.
    s23: Vec<Vec<State<3>>>,
    /// The deterministic S1 run on the grid.
    s1: Vec<State<3>>,
    /// Center distance of S1.
    s1_center: f64,
    excluded: u64,
    wall: f64,
}

fn section_2_5(
    s: &Settings,
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
) -> Result<(), Error> {
    println!("== Section 2.5: diffusion load (Table 2.3) ==");
    let n_coarse = (WINDOW.0 / COARSE).round() as usize;
    let n_fine = ((WINDOW.1 - WINDOW.0) / FINE).round() as usize;
    let mut grid: Vec<f64> = (0..n_coarse).map(|i| i as f64 * COARSE).collect();
    grid.extend((0..=n_fine).map(|j| WINDOW.0 + j as f64 * FINE));
    let index = |t: f64| -> Result<usize, Error> {
        grid.iter()
            .position(|&g| (g - t).abs() < 1e-9)
            .ok_or_else(|| format!("t = {t} is not on the output grid").into())
    };
    let joint_idx: Vec<usize> = JOINT_TIMES
        .iter()
        .map(|&t| index(t))
        .collect::<Result<_, _>>()?;
    let end = grid.len() - 1;
    let window = CenterDistance::new(0, 1, TimeWindow::new(WINDOW.0, WINDOW.1)?);
    let load = presets::chapter2_diffusion_load()?;
    println!(
        "  load         dPhi = {} dt + {:.1e} dW, Phi(0) ~ N({:.1e}, ({:.1e})^2); S1: Phi = {:.1e} constant",
        load.drift(),
        load.diffusion(),
        load.initial_mean(),
        load.initial_std(),
        load.initial_mean()
    );
    println!(
        "  ensembles    {} paths per mu in {:?}, SRA1 step {:.2e} s, seed {}; S2, S3 = paths 0 and 1",
        s.paths_diffusion, MUS_25, s.dt, s.seed
    );
    println!(
        "  output grid  every {} ms to {} s, every {} us on the window [{}, {}] s",
        COARSE * 1e3,
        WINDOW.0,
        FINE * 1e6,
        WINDOW.0,
        WINDOW.1
    );

    let mut runs = Vec::new();
    for mu in MUS_25 {
        let system = presets::chapter2_diffusion_with(&s.values, mu)?;
        let config = EnsembleConfig::new(s.paths_diffusion, 0.0, &grid, s.dt)?
            .seed(s.seed)
            .batch_size(64.min((s.paths_diffusion as usize).div_ceil(2)))?
            .save(SavePaths::All)
            .non_finite(NonFinitePolicy::Exclude);
        let progress = Progress::new(&format!("S2.5 mu={mu}"), s.paths_diffusion);
        let cb = |d, t| progress.update(d, t);
        let result = Ensemble::new(&system, Sra1, config)
            .initial_sampler(|rng| system.initial_state(0.0, 0.0, rng))
            .progress(&cb)
            .run()?;
        let wall = progress.finish();
        let saved = result.saved();
        if saved.len() < 2 {
            return Err(
                format!("mu = {mu}: fewer than two finite paths; use a smaller --dt").into(),
            );
        }
        let center: Vec<f64> = window
            .of_saved(&grid, saved)?
            .into_iter()
            .map(|d| d * MM)
            .collect();
        let joint = joint_idx
            .iter()
            .map(|&i| {
                saved
                    .iter()
                    .map(|p| (p.states[i][0] * MM, p.states[i][1] * MM))
                    .collect()
            })
            .collect();
        let s23 = saved[..2].iter().map(|p| p.states.clone()).collect();
        let x0 = State::<3>::new(0.0, 0.0, load.initial_mean());
        let s1 = Rk4::new(s.dt)?.solve_to_grid(&system, x0, &grid)?;
        let s1_center = window.of_samples(&grid, &s1)? * MM;
        runs.push(Diffusion {
            mu,
            center,
            joint,
            s23,
            s1,
            s1_center,
            excluded: result.stats().excluded(),
            wall,
        });
    }
    for r in &runs {
        println!(
            "  mu = {:<5} {} paths in {:.1} s ({} non-finite, excluded)",
            r.mu,
            r.center.len(),
            r.wall,
            r.excluded
        );
    }
    println!();

    // Fig. 2.13: the load processes; Fig. 2.14: δ under them (μ = 0.04), on a uniform
    // grid: paths 0 and 1 again (a two-path run of the same seed) and S1 by RK4.
    let r4 = runs
        .iter()
        .find(|r| r.mu == MU_25)
        .ok_or("mu = 0.04 missing")?;
    let n_uniform = (WINDOW.1 / UNIFORM).round() as usize;
    let uniform: Vec<f64> = (0..=n_uniform).map(|i| i as f64 * UNIFORM).collect();
    let system = presets::chapter2_diffusion_with(&s.values, MU_25)?;
    let config = EnsembleConfig::new(2, 0.0, &uniform, s.dt)?
        .seed(s.seed)
        .save(SavePaths::All);
    let two = Ensemble::new(&system, Sra1, config)
        .initial_sampler(|rng| system.initial_state(0.0, 0.0, rng))
        .run()?;
    let x0 = State::<3>::new(0.0, 0.0, load.initial_mean());
    let s1_uniform = Rk4::new(s.dt)?.solve_to_grid(&system, x0, &uniform)?;
    let saved = two.saved();
    if saved.len() < 2 {
        return Err("the two-path run of Fig. 2.14 lost a path; use a smaller --dt".into());
    }
    let col = |xs: &[State<3>], k: usize, scale: f64| -> Vec<f64> {
        xs.iter().map(|x| x[k] * scale).collect()
    };
    let processes = [&s1_uniform, &saved[0].states, &saved[1].states];
    let loads = processes.map(|x| col(x, 2, 1.0));
    let deltas = processes.map(|x| col(x, 0, MM));
    let vels = processes.map(|x| col(x, 1, MM));
    let names = ["S1", "S2", "S3"];
    out.csv(
        "fig2_13_2_14_loads_and_delta.csv",
        &[
            "t_s",
            "phi_S1_m_per_s2",
            "phi_S2_m_per_s2",
            "phi_S3_m_per_s2",
            "delta_S1_mm",
            "delta_S2_mm",
            "delta_S3_mm",
            "delta_dot_S1_mm_per_s",
            "delta_dot_S2_mm_per_s",
            "delta_dot_S3_mm_per_s",
        ],
        &[
            &uniform, &loads[0], &loads[1], &loads[2], &deltas[0], &deltas[1], &deltas[2],
            &vels[0], &vels[1], &vels[2],
        ],
    )?;
    let series = |ys: &[Vec<f64>]| -> Vec<Series> {
        ys.iter()
            .enumerate()
            .map(|(k, y)| Series::line(names[k], &uniform, y, k))
            .collect()
    };
    let p = out.path("fig2_13_load_processes.svg");
    line_figure(
        &p,
        "Fig. 2.13: external load processes",
        "t (s)",
        "Φ (m/s²)",
        &series(&loads),
        false,
    )?;
    let p = out.path("fig2_14_delta_three_loads.svg");
    line_figure(
        &p,
        "Fig. 2.14: δ under the three load processes (μ = 0.04)",
        "t (s)",
        "δ (mm)",
        &series(&deltas),
        false,
    )?;
    // Fig. 2.15: phase diagrams on the window, from the main run's samples (5 µs apart).
    let w0 = index(WINDOW.0)?;
    let window_t = &grid[w0..];
    let window_states = [&r4.s1, &r4.s23[0], &r4.s23[1]];
    for (k, states) in window_states.iter().enumerate() {
        let d = col(&states[w0..], 0, MM);
        let v = col(&states[w0..], 1, MM);
        out.csv(
            &format!("fig2_15_phase_{}.csv", names[k]),
            &["t_s", "delta_mm", "delta_dot_mm_per_s"],
            &[window_t, &d, &v],
        )?;
        let p = out.path(&format!("fig2_15_phase_{}.svg", names[k]));
        line_figure(
            &p,
            &format!(
                "Fig. 2.15: phase diagram on [0.35, 0.4] s, {} (μ = 0.04)",
                names[k]
            ),
            "δ (mm)",
            "δ̇ (mm/s)",
            &[Series::line(names[k], &d, &v, k)],
            false,
        )?;
    }

    // Center distances: Fig. 2.16, the fraction above S1, Fig. 2.17.
    let cd_rows: Vec<[f64; 3]> = runs
        .iter()
        .map(|r| [r.s1_center, r.center[0], r.center[1]])
        .collect();
    let mus: Vec<f64> = runs.iter().map(|r| r.mu).collect();
    let cd_cols: Vec<Vec<f64>> = (0..3)
        .map(|k| cd_rows.iter().map(|c| c[k]).collect())
        .collect();
    out.csv(
        "fig2_16_center_distance_vs_mu.csv",
        &[
            "mu",
            "d_S1_mm_per_sqrt_s",
            "d_S2_mm_per_sqrt_s",
            "d_S3_mm_per_sqrt_s",
        ],
        &[&mus, &cd_cols[0], &cd_cols[1], &cd_cols[2]],
    )?;
    let mut fig16 = Vec::new();
    for k in 0..3 {
        fig16.push(Series::line(names[k], &mus, &cd_cols[k], k));
        fig16.push(Series::line("", &mus, &cd_cols[k], k).styled(Style::Points));
    }
    let p = out.path("fig2_16_center_distance_vs_mu.svg");
    line_figure(
        &p,
        "Fig. 2.16: center distance over [0.35, 0.4] s against μ",
        "μ",
        "d (mm/s^½)",
        &fig16,
        true,
    )?;
    let mut rows = Vec::new();
    for k in 0..3 {
        rows.push(vec![
            names[k].into(),
            format!("{:.2}", THESIS_CENTER[k]),
            format!("{:.3}", cd_rows[4][k]),
        ]);
    }
    let first = &r4.center[..THESIS_REALISATIONS.min(r4.center.len())];
    let above_first = fraction_above(first, r4.s1_center)?;
    let above_all = fraction_above(&r4.center, r4.s1_center)?;
    for k in 0..3 {
        comparison.push(
            format!("center distance {} (mm/s^1/2), mu = 0.04", names[k]),
            THESIS_CENTER[k],
            cd_rows[4][k],
            0.0,
            Tolerance::Relative(0.2),
        )?;
    }
    comparison.push(
        format!("paths above S1, first {} (%), mu = 0.04", first.len()),
        93.0,
        above_first.percent(),
        100.0 * above_first.standard_error(),
        Tolerance::StandardErrors(3.0),
    )?;
    rows.push(vec![
        format!("fraction of paths above S1, first {}", first.len()),
        "93 %".into(),
        format!(
            "{:.0} % ± {:.0} % ({} of {})",
            above_first.percent(),
            100.0 * above_first.standard_error(),
            above_first.successes(),
            above_first.trials()
        ),
    ]);
    rows.push(vec![
        format!("fraction of paths above S1, all {}", r4.center.len()),
        "93 %".into(),
        format!(
            "{:.1} % ± {:.1} % ({} of {})",
            above_all.percent(),
            100.0 * above_all.standard_error(),
            above_all.successes(),
            above_all.trials()
        ),
    ]);
    emit(
        tables,
        "Section 2.5.1.3: center distance (Eq. 2.23) over [0.35, 0.4] s, μ = 0.04 (mm/s^½)",
        &markdown_table(&["load", "thesis", "ours"], &rows),
        &["Ours: δ in mm, δ̇ in mm/s, extrema over samples 2 µs apart; S1 by RK4 under the constant load Φ = 2×10⁴ m/s²; ± is the binomial standard error."],
    );

    let mut boxes = Vec::new();
    let mut rows = Vec::new();
    let mut box_cols: Vec<Vec<f64>> = vec![Vec::new(); 8];
    for r in &runs {
        let b = Boxplot::from_samples(&r.center)?;
        let (mean, sd) = mean_std(&r.center);
        boxes.push(BoxSpec {
            label: format!("{}", r.mu),
            five: [b.min(), b.q1(), b.median(), b.q3(), b.max()],
        });
        for (c, v) in
            box_cols
                .iter_mut()
                .zip([r.mu, b.min(), b.q1(), b.median(), b.q3(), b.max(), mean, sd])
        {
            c.push(v);
        }
        rows.push(vec![
            r.mu.to_string(),
            format!("{:.3}", b.min()),
            format!("{:.3}", b.q1()),
            format!("{:.3}", b.median()),
            format!("{:.3}", b.q3()),
            format!("{:.3}", b.max()),
            support::with_error(mean, sd / (r.center.len() as f64).sqrt()),
            format!("{:.3}", r.s1_center),
        ]);
    }
    out.csv(
        "fig2_17_center_distance_boxplots.csv",
        &["mu", "min", "q1", "median", "q3", "max", "mean", "std"],
        &box_cols.iter().map(Vec::as_slice).collect::<Vec<_>>(),
    )?;
    let p = out.path("fig2_17_center_distance_boxplots.svg");
    boxplot_figure(
        &p,
        "Fig. 2.17: center distance over [0.35, 0.4] s against μ (stochastic load)",
        "μ",
        "d (mm/s^½)",
        &boxes,
    )?;
    emit(
        tables,
        "Section 2.5.2.1: center distance distribution against μ (Fig. 2.17, mm/s^½)",
        &markdown_table(
            &["mu", "min", "q1", "median", "q3", "max", "mean ± s.e.", "S1"],
            &rows,
        ),
        &["Thesis: Fig. 2.17 only; widest ranges at μ = 0.01 and 0.03, narrowest at 0 and 0.02 (text)."],
    );

    // Fig. 2.18: joint PDF of (δ, δ̇) at four times, μ = 0.04, on common ranges.
    let all: Vec<(f64, f64)> = r4.joint.iter().flatten().copied().collect();
    let (mut xl, mut xh, mut yl, mut yh) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &all {
        xl = xl.min(x);
        xh = xh.max(x);
        yl = yl.min(y);
        yh = yh.max(y);
    }
    let widen = |a: f64, b: f64| if b > a { (a, b) } else { (a - 1e-6, b + 1e-6) };
    let ((xl, xh), (yl, yh)) = (widen(xl, xh), widen(yl, yh));
    let bins2 = 30;
    for (k, t) in JOINT_TIMES.iter().enumerate() {
        let h = HistogramDensity2d::from_pairs(&r4.joint[k], (xl, xh, bins2), (yl, yh, bins2))?;
        let (cx, cy) = h.centers();
        let dens = h.density();
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for x in &cx {
            for y in &cy {
                xs.push(*x);
                ys.push(*y);
            }
        }
        out.csv(
            &format!("fig2_18_joint_pdf_{t}s.csv"),
            &["delta_mm", "delta_dot_mm_per_s", "density"],
            &[&xs, &ys, &dens],
        )?;
        let p = out.path(&format!("fig2_18_joint_pdf_{t}s.svg"));
        heatmap_figure(
            &p,
            &format!("Fig. 2.18: joint PDF of (δ, δ̇) at t = {t} s (μ = 0.04)"),
            "δ (mm)",
            "δ̇ (mm/s)",
            &cx,
            &cy,
            &dens,
        )?;
    }

    // Figs. 2.19–2.20: PDFs at 0.4 s for each μ; Tables 2.4 and 2.5.
    let last_k = JOINT_TIMES.len() - 1; // 0.4 s
    let bins = 40;
    let mut pdf_rows = Vec::new();
    for (which, fig, sym, unit) in [(0usize, "2_19", "δ", "mm"), (1, "2_20", "δ̇", "mm/s")] {
        let samples: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| {
                r.joint[last_k]
                    .iter()
                    .map(|p| if which == 0 { p.0 } else { p.1 })
                    .collect()
            })
            .collect();
        let lo = samples
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let hi = samples
            .iter()
            .flatten()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = widen(lo, hi);
        let hists: Vec<HistogramDensity> = samples
            .iter()
            .map(|x| HistogramDensity::from_samples(x, lo, hi, bins))
            .collect::<Result<_, _>>()?;
        let edges = hists[0].edges();
        let mut header = vec!["bin_low".to_string(), "bin_high".to_string()];
        let mut cols: Vec<Vec<f64>> = vec![edges[..bins].to_vec(), edges[1..].to_vec()];
        let mut curves = Vec::new();
        for (j, (r, h)) in runs.iter().zip(&hists).enumerate() {
            header.push(format!("density_mu{}", r.mu));
            cols.push(h.density().to_vec());
            curves.push(Series::steps(
                &format!("μ = {}", r.mu),
                &edges,
                h.density(),
                j,
            ));
        }
        let hr: Vec<&str> = header.iter().map(String::as_str).collect();
        let cr: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
        out.csv(
            &format!(
                "fig{fig}_pdf_{}_0.4s.csv",
                if which == 0 { "delta" } else { "delta_dot" }
            ),
            &hr,
            &cr,
        )?;
        let p = out.path(&format!(
            "fig{fig}_pdf_{}_0.4s.svg",
            if which == 0 { "delta" } else { "delta_dot" }
        ));
        line_figure(
            &p,
            &format!(
                "Fig. {}: PDF of {sym} at t = 0.4 s for each μ",
                fig.replace('_', ".")
            ),
            &format!("{sym} ({unit})"),
            &format!("PDF (1/{unit})"),
            &curves,
            true,
        )?;
        pdf_rows.push(samples);
    }
    let mut rows = Vec::new();
    for (j, r) in runs.iter().enumerate() {
        let (md, sd) = mean_std(&pdf_rows[0][j]);
        let (mv, sv) = mean_std(&pdf_rows[1][j]);
        let n = (pdf_rows[0][j].len() as f64).sqrt();
        let s1 = r.s1[end];
        comparison.push(
            format!("Table 2.4 delta at 0.4 s under S1 (mm), mu = {}", r.mu),
            THESIS_TABLE_2_4_DELTA[j],
            s1[0] * MM,
            0.0,
            Tolerance::Relative(0.1),
        )?;
        comparison.push(
            format!(
                "Table 2.4 delta_dot at 0.4 s under S1 (mm/s), mu = {}",
                r.mu
            ),
            THESIS_TABLE_2_4_DELTA_DOT[j],
            s1[1] * MM,
            0.0,
            Tolerance::Report,
        )?;
        rows.push(vec![
            r.mu.to_string(),
            format!("{}", THESIS_TABLE_2_4_DELTA[j]),
            format!("{:.4}", s1[0] * MM),
            support::with_error(md, sd / n),
            format!("{sd:.4}"),
            format!("{}", THESIS_TABLE_2_4_DELTA_DOT[j]),
            format!("{:.1}", s1[1] * MM),
            support::with_error(mv, sv / n),
            format!("{sv:.1}"),
        ]);
    }
    emit(
        tables,
        "Table 2.4: responses at t = 0.4 s under the deterministic load S1, beside the stochastic mean and std (Figs. 2.19–2.20)",
        &markdown_table(
            &[
                "mu",
                "δ thesis (mm)",
                "δ S1 ours",
                "δ mean ± s.e., stochastic",
                "δ std",
                "δ̇ thesis",
                "δ̇ S1 ours (mm/s)",
                "δ̇ mean ± s.e., stochastic",
                "δ̇ std",
            ],
            &rows,
        ),
        &["Thesis δ̇ unit unstated (mm/s assumed). S1: RK4 at the SRA1 step under Φ = 2×10⁴ m/s² from rest."],
    );
    let mut rows = Vec::new();
    for (j, r) in runs.iter().enumerate() {
        let pd = interval_probability(&pdf_rows[0][j], SAFE_DELTA.0, SAFE_DELTA.1)?;
        let pv = interval_probability(&pdf_rows[1][j], SAFE_DELTA_DOT.0, SAFE_DELTA_DOT.1)?;
        let pv_m = interval_probability(
            &pdf_rows[1][j],
            SAFE_DELTA_DOT.0 * MM,
            SAFE_DELTA_DOT.1 * MM,
        )?;
        comparison.push(
            format!("Table 2.5 delta in [0.04, 0.055] mm (%), mu = {}", r.mu),
            THESIS_TABLE_2_5_DELTA[j],
            pd.percent(),
            100.0 * pd.standard_error(),
            Tolerance::Absolute(10.0),
        )?;
        comparison.push(
            format!("Table 2.5 delta_dot in [-16, 16] mm/s (%), mu = {}", r.mu),
            THESIS_TABLE_2_5_DELTA_DOT[j],
            pv.percent(),
            100.0 * pv.standard_error(),
            Tolerance::Absolute(10.0),
        )?;
        let pc = |p: &geardyn::analysis::Proportion| {
            format!("{:.1} ± {:.1}", p.percent(), 100.0 * p.standard_error())
        };
        rows.push(vec![
            r.mu.to_string(),
            format!("{}", THESIS_TABLE_2_5_DELTA[j]),
            pc(&pd),
            format!("{}", THESIS_TABLE_2_5_DELTA_DOT[j]),
            pc(&pv),
            pc(&pv_m),
        ]);
    }
    emit(
        tables,
        "Table 2.5: probabilities of the safety intervals at t = 0.4 s (%)",
        &markdown_table(
            &[
                "mu",
                "δ ∈ [0.04, 0.055] mm, thesis",
                "ours",
                "δ̇ ∈ [−16, 16], thesis",
                "ours, mm/s",
                "ours, m/s",
            ],
            &rows,
        ),
        &["± is the binomial standard error. The thesis does not state δ̇'s unit: both readings are shown."],
    );
    Ok(())
}
