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
//!   (`examples/support/noise_study.rs`).
//! - §2.5, diffusion load (Eq. 2.20, Table 2.3): the load processes S1 (constant), S2, S3
//!   (two realisations, Fig. 2.13), δ under them (Fig. 2.14), phase diagrams on
//!   [0.35, 0.4] s (Fig. 2.15), center distances (Eq. 2.23) against μ ∈ {0, …, 0.05}
//!   (Fig. 2.16) with their boxplots (Fig. 2.17) and the fraction above the deterministic
//!   one, the joint PDF of (δ, δ̇) at 0.3, 0.33, 0.36, 0.4 s (Fig. 2.18), the PDFs at 0.4 s
//!   (Figs. 2.19–2.20), Table 2.4 (deterministic responses at 0.4 s) and Table 2.5
//!   (safety-interval probabilities).
//!
//! The parameters the thesis omits are those of `docs/assumptions.md` (`geardyn_thesis::values`).
//! Every figure is an SVG, every plotted series also a CSV; the tables are printed as
//! Markdown and written to `tables.md`. Every printed number of the chapter is a row of
//! `comparison.csv`, built by `geardyn_thesis::chapter2::rows` (the thesis's values, each
//! band with its reason — also the last table of `tables.md`; `tests/trivial_models.rs`
//! checks that a rigid pair, μ without effect and load without effect fail them).
//! `docs/chapter2.md` discusses the numbers.
//!
//! ```text
//! cargo run --release --example chapter2 [-- --full] [--paths N] [--paths-noise N]
//!                                        [--paths-diffusion N] [--seed S] [--dt DT]
//!                                        [--out DIR] [--values identified|by-eye|mm-newton]
//! ```
//!
//! `--help` lists the flags. `--out`, `--seed`, `--paths` and `--full` mean what they mean
//! in every example (`examples/support/cli.rs`): `--paths N` scales both ensemble sizes
//! by `N / 500` (`Common::scaled`: without `--full`, Section 2.4 runs `N` paths per μ and
//! Section 2.5 `0.6 N`); the chapter's own `--paths-noise` and `--paths-diffusion` set either size alone and
//! take precedence.
//!
//! The procedures are those of `geardyn::studies` — an ensemble per friction coefficient
//! ([`EnsembleSweep`](geardyn::studies::EnsembleSweep)), the center-distance summaries,
//! the safety-interval table, the stroboscopic settling analyser — run here with the
//! thesis's values; this file prints, tabulates and draws.

mod support;

use std::fmt::Write as _;
use std::io::Write as _;
use std::time::Instant;

use clap::Parser;
use geardyn::analysis::{
    quantile, Bandwidth2d, CenterDistance, FinalLevel, Kde2d, MomentEstimate, Settling, TimeWindow,
    UniformGrid,
};
use geardyn::ensemble::{Ensemble, EnsembleConfig, Histogram, NonFinitePolicy, SavePaths};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::Rk4;
use geardyn::studies::{
    enough_paths, CenterDistanceSummary, Comparison, EnsembleSweep, SafetyTable, Start,
    StroboscopicSettling,
};
use geardyn::system::{DiffusionLoaded, FrictionPair, LoadInput, State, System};
use geardyn_thesis::chapter2::rows::{self as ch2_rows, Share, Transients};
use geardyn_thesis::chapter2::{self as ch2};
use geardyn_thesis::values;
use support::cli::{Chapter2Choice, Common};
use support::noise_study::{self, Bars, NoiseArgs};
use support::{
    boxplot_figure, heatmap_overlay_figure, line_figure, markdown_table, panel_figure, BoxSpec,
    Error, Layout, Output, Panel, Series, Style, MM,
};

/// Chapter 2 of the thesis, figure by figure and table by table (Sections 2.3–2.5).
#[derive(Parser, Debug)]
#[command(name = "chapter2")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Section 2.4 paths per μ [default: 500, 4000 with --full, scaled by --paths/500]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    paths_noise: Option<u64>,
    /// Section 2.5 paths per μ [default: 300, 1000 with --full, scaled by --paths/500]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    paths_diffusion: Option<u64>,
    /// SRA1 and RK4 step in s, at most 2e-6 [default: 0.05/ω at the stiffest contact mode]
    #[arg(long, value_name = "DT", value_parser = support::cli::positive)]
    dt: Option<f64>,
    /// The values the thesis omits
    #[arg(long, value_enum, default_value_t)]
    values: Chapter2Choice,
}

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
const MUS_25: [f64; 6] = ch2_rows::SECTION_2_5_MUS;
const MU_25: f64 = 0.04;
const WINDOW: (f64, f64) = (0.35, 0.4);
/// Output spacing before the window and inside it (s).
const COARSE: f64 = 5.0e-4;
const FINE: f64 = 2.0e-6;
/// Output spacing of the uniform grid of Figs. 2.13–2.14 (s).
const UNIFORM: f64 = 2.5e-5;
/// Fig. 2.14 starts here (s): before, δ climbs from rest onto the flank.
const FIG_2_14_FROM: f64 = 0.005;
/// The times of Fig. 2.18 (s).
const JOINT_TIMES: [f64; 4] = [0.3, 0.33, 0.36, 0.4];
/// Realisations of the thesis's center-distance count (93 of 100).
const THESIS_REALISATIONS: usize = ch2_rows::ABOVE_S1_PATHS;
/// Safety intervals of Table 2.5: δ in mm, δ̇ in the thesis's (unstated) unit.
const SAFE_DELTA: (f64, f64) = (0.04, 0.055);
const SAFE_DELTA_DOT: (f64, f64) = (-16.0, 16.0);

/// Thesis values transcribed from the text (`geardyn_thesis::chapter2::rows`, the one place
/// of Chapter 2's printed numbers and their bands).
const THESIS_TABLE_2_4_DELTA: [f64; 6] = ch2_rows::TABLE_2_4_DELTA;
const THESIS_TABLE_2_4_DELTA_DOT: [f64; 6] = ch2_rows::TABLE_2_4_DELTA_DOT;
const THESIS_TABLE_2_5_DELTA: [f64; 6] = ch2_rows::TABLE_2_5_DELTA;
const THESIS_TABLE_2_5_DELTA_DOT: [f64; 6] = ch2_rows::TABLE_2_5_DELTA_DOT;
/// Center distances at μ = 0.04 over [0.35, 0.4] s (mm/s^½): S1, S2, S3.
const THESIS_CENTER: [f64; 3] = ch2_rows::CENTER;
/// Fig. 2.14's settling rule: the final level is δ's mean from this time to 0.4 s; a path
/// whose settling time is not before it is "not steady by 0.4 s".
const STEADY_LEVEL_FROM: f64 = 0.375;

fn main() {
    let cli = Cli::parse();
    let values = cli.values.values();
    let dt = match cli.dt {
        Some(dt) if dt > FINE => {
            eprintln!("chapter2: --dt must be at most 2e-6 s, got {dt:e}");
            std::process::exit(2);
        }
        Some(dt) => Ok(dt),
        None => ch2::stochastic_step(&values, ch2::T_END),
    };
    let dt = match dt {
        Ok(dt) => dt,
        Err(e) => {
            eprintln!("chapter2: {e}");
            std::process::exit(1);
        }
    };
    let c = &cli.common;
    let base = NOISE_PATHS.0;
    let settings = Settings {
        paths_noise: cli
            .paths_noise
            .unwrap_or_else(|| c.scaled(base, NOISE_PATHS.0, NOISE_PATHS.1)),
        paths_diffusion: cli
            .paths_diffusion
            .unwrap_or_else(|| c.scaled(base, DIFFUSION_PATHS.0, DIFFUSION_PATHS.1)),
        seed: c.seed_or(DEFAULT_SEED),
        dt,
        out: c.out_dir("chapter2").to_string_lossy().into_owned(),
        values,
    };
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
    values: values::Chapter2Values,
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
    let white_noise = section_2_4(s, &mut out, &mut tables, &mut comparison)?;
    let mut rows_2_5 = Comparison::new();
    let (s1_settling, not_steady) = section_2_5(s, &mut out, &mut tables, &mut rows_2_5)?;
    comparison.extend(ch2_rows::transients(&Transients {
        deterministic_mu004: white_noise[0],
        stochastic_mu004: white_noise[1],
        stochastic_mu0: white_noise[2],
        s1: s1_settling,
        not_steady,
    })?);
    comparison.extend(rows_2_5);
    emit(
        &mut tables,
        "The bands of comparison.csv and why (geardyn_thesis::chapter2::rows, thesis/src/chapter2/rows.rs)",
        &ch2_rows::bands_markdown(),
        &[],
    );

    println!("== Every number beside the thesis's (comparison.csv) ==");
    println!("{comparison}");
    let banded = comparison
        .rows()
        .iter()
        .filter(|r| r.within().is_some())
        .count();
    println!(
        "{} of the {banded} rows with a band are within it",
        banded - comparison.outside().count()
    );
    println!();
    emit(
        &mut tables,
        "The targets of the Chapter 2 rows",
        &ch2_rows::targets_markdown(&comparison),
        &[],
    );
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

/// Section 2.4; returns the transient durations of Figs. 2.6 and 2.8 (deterministic
/// μ = 0.04, stochastic μ = 0.04, stochastic μ = 0; `None`: not settled).
fn section_2_4(
    s: &Settings,
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
) -> Result<[Option<f64>; 3], Error> {
    println!("== Section 2.4: white-noise load (Table 2.2) ==");
    // Figs. 2.9–2.12 and the moments: the quickstart's study.
    let study = noise_study::white_noise_study(&NoiseArgs {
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

    fig_2_5(s, out)?;
    let n = (PATH_T_END / PATH_SPACING).round() as usize;
    let grid: Vec<f64> = (0..=n).map(|i| i as f64 * PATH_SPACING).collect();
    let paths = single_paths(s, &grid)?;
    figs_2_6_to_2_8(out, &grid, &paths)?;
    transient_durations(s, tables, &grid, &paths, &study)
}

/// Fig. 2.5: a sample of the load Φ0 + Φ1 cos ωt + ξ, ξ held over h with per-sample
/// standard deviation s (Table 2.2), over the first 50 ms.
fn fig_2_5(s: &Settings, out: &mut Output) -> Result<(), Error> {
    use geardyn::excitation::{Hold, SampledNoise, Signal};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s.seed);
    let noise = values::chapter2_noise_with(&s.values)?;
    let hold = s.values.noise_hold_time;
    let xi = SampledNoise::generate(noise, hold, 0.05, Hold::ZeroOrder, &mut rng)?;
    let load = values::chapter2_with(&s.values, 0.0)?.load().clone();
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
        &format!("Fig. 2.5: a sample of the load (ξ held over h = {hold:.0e} s, s = 5×10³ m/s²)"),
        "t (s)",
        "Φ (km/s²)",
        &[
            Series::line("Φ0 + Φ1 cos ωt + ξ", &t, &phi, 0),
            Series::line("Φ0 + Φ1 cos ωt", &t, &det, 1),
        ],
        false,
    )?;
    Ok(())
}

/// One path under the stochastic load and the deterministic run, with their contact forces.
struct SinglePath {
    mu: f64,
    stochastic: Vec<State<2>>,
    deterministic: Vec<State<2>>,
    force_stochastic: Vec<f64>,
    force_deterministic: Vec<f64>,
}

/// Figs. 2.6–2.8: path 0 of the seed under each load for each μ of [`ch2::MUS`] (a
/// one-path sweep), and the deterministic load by RK4, on `grid`.
fn single_paths(s: &Settings, grid: &[f64]) -> Result<Vec<SinglePath>, Error> {
    let noise = values::chapter2_noise_with(&s.values)?;
    let config = EnsembleConfig::new(1, 0.0, grid, s.dt)?
        .seed(s.seed)
        .save(SavePaths::All);
    let points = EnsembleSweep::new(config)
        .start(Start::At(State::<2>::zeros()))
        .run(
            &ch2::MUS,
            |mu| Ok(values::chapter2_with(&s.values, mu)?.with_noise(noise)),
            Sra1,
            |mu, _, result| {
                let system = values::chapter2_with(&s.values, mu)?;
                let stochastic = enough_paths(result, 1)?.saved()[0].states.clone();
                let deterministic =
                    Rk4::new(s.dt)?.solve_to_grid(&system, State::<2>::zeros(), grid)?;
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
                Ok(SinglePath {
                    mu,
                    force_stochastic: force(&stochastic),
                    force_deterministic: force(&deterministic),
                    stochastic,
                    deterministic,
                })
            },
        )?;
    Ok(points.into_iter().map(|p| p.value).collect())
}

/// δ (mm) of every state.
fn delta_mm(xs: &[State<2>]) -> Vec<f64> {
    xs.iter().map(|x| x[0] * MM).collect()
}

/// The CSV of every series of Figs. 2.6–2.8, and the figures.
fn figs_2_6_to_2_8(out: &mut Output, grid: &[f64], paths: &[SinglePath]) -> Result<(), Error> {
    let mut columns: Vec<Vec<f64>> = vec![grid.to_vec()];
    let mut header = vec!["t_s".to_string()];
    for p in paths {
        let mu = p.mu;
        columns.push(delta_mm(&p.stochastic));
        header.push(format!("delta_mm_stochastic_mu{mu}"));
        columns.push(delta_mm(&p.deterministic));
        header.push(format!("delta_mm_deterministic_mu{mu}"));
        columns.push(p.force_stochastic.clone());
        header.push(format!("contact_force_N_stochastic_mu{mu}"));
        columns.push(p.force_deterministic.clone());
        header.push(format!("contact_force_N_deterministic_mu{mu}"));
    }
    let header_ref: Vec<&str> = header.iter().map(String::as_str).collect();
    let col_ref: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    out.csv("fig2_6_to_2_8_paths.csv", &header_ref, &col_ref)?;
    let (p4, p0) = (&paths[1], &paths[0]);
    let mu4 = p4.mu;
    // the thesis's "steady from" times (Section 2.4.2, by eye) as vertical dashed lines
    let deltas = paths
        .iter()
        .flat_map(|p| [delta_mm(&p.stochastic), delta_mm(&p.deterministic)]);
    let (lo, hi) = extent(deltas.flatten());
    let steady = |what: &str, t: f64, colour: usize| {
        Series::line(
            &format!("thesis: steady from {t} s ({what})"),
            &[t, t],
            &[lo, hi],
            colour,
        )
        .styled(Style::Dashed)
    };
    let p = out.path("fig2_6_delta_stochastic_vs_deterministic.svg");
    line_figure(
        &p,
        &format!("Fig. 2.6: δ under stochastic and deterministic load (μ = {mu4})"),
        "t (s)",
        "δ (mm)",
        &[
            // the deterministic run dashed on top of the stochastic band
            Series::line("stochastic", grid, &delta_mm(&p4.stochastic), 0).styled(Style::Thin),
            Series::line("deterministic", grid, &delta_mm(&p4.deterministic), 1)
                .styled(Style::Dashed),
            steady("stochastic", 0.6, 2),
            steady("deterministic", 0.3, 3),
        ],
        false,
    )?;
    let p = out.path("fig2_7_contact_force.svg");
    line_figure(
        &p,
        &format!("Fig. 2.7: contact force K g(δ) + α g(δ) δ̇ (μ = {mu4})"),
        "t (s)",
        "contact force (N)",
        &[
            Series::line("stochastic", grid, &p4.force_stochastic, 0).styled(Style::Thin),
            Series::line("deterministic", grid, &p4.force_deterministic, 1).styled(Style::Dashed),
        ],
        true,
    )?;
    // Fig. 2.8: one panel per μ (two bands on one axis hide each other)
    let panels = [(p0, 0.2, 0), (p4, 0.6, 1)].map(|(p, steady_from, k)| Panel {
        title: format!("μ = {}", p.mu),
        series: vec![
            Series::line("", grid, &delta_mm(&p.stochastic), k).styled(Style::Thin),
            steady("stochastic", steady_from, 3),
        ],
    });
    let p = out.path("fig2_8_delta_with_without_friction.svg");
    panel_figure(
        &p,
        "Fig. 2.8: δ under stochastic load with (μ = 0.04) and without (μ = 0) friction",
        ("t (s)", "δ (mm)"),
        &panels,
        Layout {
            columns: 1,
            panel: (900, 360),
            shared_y: true,
            from_zero: false,
        },
    )?;
    Ok(())
}

/// Transient durations by the analyser: ±5 % of the mean after [`SETTLED_AFTER`], on
/// stroboscopic samples one mesh period apart (the mesh ripple removed) for single paths,
/// on every output time of the ensemble statistics.
fn transient_durations(
    s: &Settings,
    tables: &mut String,
    grid: &[f64],
    paths: &[SinglePath],
    study: &noise_study::NoiseStudy,
) -> Result<[Option<f64>; 3], Error> {
    let mut measured = [None; 3];
    let settle =
        Settling::relative(0.05)?.with_final_level(FinalLevel::MeanAfter(SETTLED_AFTER))?;
    let mesh_period = values::chapter2_geometry()?.mesh_angle() / s.values.pinion_speed;
    let strobe = StroboscopicSettling::from_period(settle, mesh_period, PATH_SPACING)?;
    let every_output = StroboscopicSettling::new(settle, 1)?;
    let delta = |xs: &[State<2>]| -> Vec<f64> { xs.iter().map(|x| x[0]).collect() };
    let fmt = |d: Option<f64>| d.map_or("not settled by 0.7 s".to_string(), |d| format!("{d:.3}"));
    let mut rows = Vec::new();
    for p in paths {
        let (thesis_st, thesis_de) = if p.mu == 0.0 {
            ("0.2 (Fig. 2.8)", "—")
        } else {
            ("0.6 (Fig. 2.6)", "0.3 (Fig. 2.6)")
        };
        for (series, states, thesis, deterministic) in [
            (
                "δ, deterministic load, one path",
                &p.deterministic,
                thesis_de,
                true,
            ),
            (
                "δ, stochastic load, one path",
                &p.stochastic,
                thesis_st,
                false,
            ),
        ] {
            let d = strobe.duration(grid, &delta(states))?;
            // the rows of ch2_rows::transients (the thesis gives no deterministic μ = 0 time)
            match (p.mu == 0.0, deterministic) {
                (false, true) => measured[0] = d.duration(),
                (false, false) => measured[1] = d.duration(),
                (true, false) => measured[2] = d.duration(),
                (true, true) => {}
            }
            rows.push(vec![
                series.to_string(),
                p.mu.to_string(),
                thesis.into(),
                fmt(d.duration()),
            ]);
        }
    }
    for r in &study.runs {
        for (what, series) in [
            ("mean", r.stats.mean_series(0)),
            ("std", r.stats.std_series(0)),
        ] {
            let d = every_output.duration(&study.grid, &series)?;
            rows.push(vec![
                format!("ensemble {what} of δ ({} paths)", r.stats.paths()),
                r.mu.to_string(),
                "—".into(),
                fmt(d.duration()),
            ]);
        }
    }
    emit(
        tables,
        "Section 2.4: transient durations (s), Figs. 2.6 and 2.8",
        &markdown_table(&["series", "mu", "thesis (by eye)", "ours (analyser)"], &rows),
        &[
            &format!("Ours: first time after which δ stays within ±5 % of its mean over t ≥ {SETTLED_AFTER} s (geardyn::analysis::Settling), sampled once per mesh period ({:.1} ms) for single paths, every 5 ms for ensemble statistics.", mesh_period * 1e3),
        ],
    );
    Ok(measured)
}

// ---------------------------------------------------------------------------------------
// Section 2.5
// ---------------------------------------------------------------------------------------

/// What one μ's Section 2.5 ensemble leaves behind (its saved paths are dropped).
struct Diffusion {
    mu: f64,
    /// Center distances (mm/s^½) of every path over the window, beside S1's.
    center: CenterDistanceSummary,
    /// (δ mm, δ̇ mm/s) of every path at the Fig. 2.18 times.
    joint: Vec<Vec<(f64, f64)>>,
    /// Paths 0 and 1 (S2, S3) on the whole grid.
    s23: Vec<Vec<State<3>>>,
    /// The deterministic S1 run on the grid.
    s1: Vec<State<3>>,
    /// Fig. 2.14: the time from which each path is steady ([`steady_from`]; `None`: not
    /// steady by 0.4 s), and S1's.
    steady: Vec<Option<f64>>,
    s1_steady: Option<f64>,
    excluded: u64,
    wall: f64,
}

/// The Section 2.5 pair: Eq. 2.15 with the diffusion load of Table 2.3 as a third state.
type DiffusionPair =
    DiffusionLoaded<FrictionPair<geardyn::mesh::SquareWave, geardyn::excitation::Constant>>;

/// The output grid of Section 2.5: every [`COARSE`] to the window, every [`FINE`] on it.
struct DiffusionGrid {
    t: Vec<f64>,
}

impl DiffusionGrid {
    fn new() -> Self {
        let n_coarse = (WINDOW.0 / COARSE).round() as usize;
        let n_fine = ((WINDOW.1 - WINDOW.0) / FINE).round() as usize;
        let mut t: Vec<f64> = (0..n_coarse).map(|i| i as f64 * COARSE).collect();
        t.extend((0..=n_fine).map(|j| WINDOW.0 + j as f64 * FINE));
        Self { t }
    }
    /// The index of the output time `t`.
    fn index(&self, t: f64) -> Result<usize, Error> {
        self.t
            .iter()
            .position(|&g| (g - t).abs() < 1e-9)
            .ok_or_else(|| format!("t = {t} is not on the output grid").into())
    }
}

/// Section 2.5; returns Fig. 2.14's measured values at μ = 0.04: the time from which S1
/// is steady, and the share of the paths not steady by 0.4 s.
fn section_2_5(
    s: &Settings,
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
) -> Result<(Option<f64>, Share), Error> {
    println!("== Section 2.5: diffusion load (Table 2.3) ==");
    let grid = DiffusionGrid::new();
    let load = values::chapter2_diffusion_load_with(&s.values)?;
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
    let runs = diffusion_runs(s, &grid)?;
    for r in &runs {
        println!(
            "  mu = {:<5} {} paths in {:.1} s ({} non-finite, excluded)",
            r.mu,
            r.center.distances().len(),
            r.wall,
            r.excluded
        );
    }
    println!();
    let r4 = runs
        .iter()
        .find(|r| r.mu == MU_25)
        .ok_or("mu = 0.04 missing")?;
    figs_2_13_2_14(s, out)?;
    let fig_2_14 = fig_2_14_steady(tables, r4)?;
    fig_2_15(s, out, &grid, r4)?;
    center_distances(out, tables, comparison, &runs, r4)?;
    fig_2_18(out, &grid, r4)?;
    let at_end = figs_2_19_2_20(out, &runs, grid.t.len() - 1)?;
    table_2_4(tables, comparison, &runs, &at_end, grid.t.len() - 1)?;
    table_2_5(tables, comparison, &runs, &at_end)?;
    Ok(fig_2_14)
}

/// The output indices nearest to every mesh period `k T` up to the grid's end (repeats
/// dropped): samples one mesh period apart, which remove the mesh ripple.
fn strobe_indices(t: &[f64], period: f64) -> Vec<usize> {
    let end = t.last().copied().unwrap_or(0.0);
    let mut idx: Vec<usize> = Vec::new();
    let mut k = 0usize;
    while k as f64 * period <= end + 1e-12 && !t.is_empty() {
        let target = k as f64 * period;
        let i = t.partition_point(|&g| g < target).min(t.len() - 1);
        let i = if i > 0 && target - t[i - 1] < t[i] - target {
            i - 1
        } else {
            i
        };
        if idx.last() != Some(&i) {
            idx.push(i);
        }
        k += 1;
    }
    idx
}

/// Fig. 2.14's rule: δ (the first state component) sampled at `strobe` must stay within
/// ±5 % of its mean over [[`STEADY_LEVEL_FROM`], 0.4] s; the settling time if it is
/// before [`STEADY_LEVEL_FROM`], else `None` (not steady by 0.4 s).
fn steady_from(t: &[f64], states: &[State<3>], strobe: &[usize]) -> geardyn::Result<Option<f64>> {
    let rule =
        Settling::relative(0.05)?.with_final_level(FinalLevel::MeanAfter(STEADY_LEVEL_FROM))?;
    let ts: Vec<f64> = strobe.iter().map(|&i| t[i]).collect();
    let xs: Vec<f64> = strobe.iter().map(|&i| states[i][0]).collect();
    Ok(rule
        .duration(&ts, &xs)?
        .settling_time()
        .filter(|&t| t < STEADY_LEVEL_FROM))
}

/// Fig. 2.14's transient durations at μ = 0.04: S1's, S2's and S3's (paths 0 and 1) and
/// the share of all paths not steady by 0.4 s, as a table; returns S1's and the share.
fn fig_2_14_steady(tables: &mut String, r4: &Diffusion) -> Result<(Option<f64>, Share), Error> {
    let n = r4.steady.len() as u64;
    let unsettled = r4.steady.iter().filter(|d| d.is_none()).count() as u64;
    let p = geardyn::analysis::Proportion::from_counts(unsettled, n)?;
    let fmt = |d: Option<f64>| d.map_or("not steady by 0.4 s".to_string(), |d| format!("{d:.4}"));
    let mut rows = vec![vec![
        "S1 (constant load)".to_string(),
        "0.35".into(),
        fmt(r4.s1_steady),
    ]];
    for (k, name) in ["S2 (path 0)", "S3 (path 1)"].iter().enumerate() {
        if let Some(d) = r4.steady.get(k) {
            rows.push(vec![
                name.to_string(),
                "not steady by 0.4 s".into(),
                fmt(*d),
            ]);
        }
    }
    rows.push(vec![
        format!("paths not steady by 0.4 s, all {n}"),
        "2 of 2".into(),
        format!(
            "{:.1} % ± {:.1} % ({unsettled} of {n})",
            p.percent(),
            100.0 * p.standard_error()
        ),
    ]);
    emit(
        tables,
        "Section 2.5.1.1: transient durations under the three loads (Fig. 2.14), μ = 0.04 (s)",
        &markdown_table(&["load", "thesis (by eye)", "ours"], &rows),
        &[&format!("Ours: the time from which δ, sampled once per mesh period, stays within ±5 % of its mean over [{STEADY_LEVEL_FROM}, 0.4] s; not steady when that time is not before {STEADY_LEVEL_FROM} s. ± is the binomial standard error.")],
    );
    Ok((
        r4.s1_steady,
        Share {
            percent: p.percent(),
            se: 100.0 * p.standard_error(),
        },
    ))
}

/// The Section 2.5 sweep: an ensemble per μ of [`MUS_25`] under the diffusion load from
/// its random initial load, each reduced to its center distances (beside S1's, by RK4),
/// its states at the Fig. 2.18 times and paths 0 and 1.
fn diffusion_runs(s: &Settings, grid: &DiffusionGrid) -> Result<Vec<Diffusion>, Error> {
    let joint_idx: Vec<usize> = JOINT_TIMES
        .iter()
        .map(|&t| grid.index(t))
        .collect::<Result<_, _>>()?;
    let window = CenterDistance::new(0, 1, TimeWindow::new(WINDOW.0, WINDOW.1)?);
    let load = values::chapter2_diffusion_load_with(&s.values)?;
    let config = EnsembleConfig::new(s.paths_diffusion, 0.0, &grid.t, s.dt)?
        .seed(s.seed)
        .batch_size(64.min((s.paths_diffusion as usize).div_ceil(2)))?
        .save(SavePaths::All)
        .non_finite(NonFinitePolicy::Exclude);
    let mesh_period = values::chapter2_geometry()?.mesh_angle() / s.values.pinion_speed;
    let strobe = strobe_indices(&grid.t, mesh_period);
    let bars = Bars::new("S2.5 mu=", &MUS_25);
    let points = EnsembleSweep::new(config)
        .start(Start::Sampled(&|system: &DiffusionPair, rng| {
            system.initial_state(0.0, 0.0, rng)
        }))
        .progress(&|i, d, t| bars.update(i, d, t))
        .run(
            &MUS_25,
            |mu| values::chapter2_diffusion_with(&s.values, mu),
            Sra1,
            |mu, system, result| {
                bars.finish(mu);
                let result = enough_paths(result, 2)?;
                let saved = result.saved();
                let center: Vec<f64> = window
                    .of_saved(&grid.t, saved)?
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
                let x0 = State::<3>::new(0.0, 0.0, load.initial_mean());
                let s1 = Rk4::new(s.dt)?.solve_to_grid(system, x0, &grid.t)?;
                let s1_center = window.of_samples(&grid.t, &s1)? * MM;
                let steady = saved
                    .iter()
                    .map(|p| steady_from(&grid.t, &p.states, &strobe))
                    .collect::<geardyn::Result<_>>()?;
                let s1_steady = steady_from(&grid.t, &s1, &strobe)?;
                Ok(Diffusion {
                    mu,
                    center: CenterDistanceSummary::new(center, s1_center)?,
                    joint,
                    s23: saved[..2].iter().map(|p| p.states.clone()).collect(),
                    s1,
                    steady,
                    s1_steady,
                    excluded: result.stats().excluded(),
                    wall: 0.0,
                })
            },
        )
        .map_err(|e| noise_study::hint_dt(e, s.dt))?;
    Ok(points
        .into_iter()
        .map(|p| Diffusion {
            wall: p.seconds,
            ..p.value
        })
        .collect())
}

/// The state component `k` of every state, times `scale`.
fn col(xs: &[State<3>], k: usize, scale: f64) -> Vec<f64> {
    xs.iter().map(|x| x[k] * scale).collect()
}

/// The names of the three load processes.
const LOADS: [&str; 3] = ["S1", "S2", "S3"];

/// Fig. 2.13: the load processes; Fig. 2.14: δ under them (μ = 0.04), on a uniform grid:
/// paths 0 and 1 again (a two-path run of the same seed) and S1 by RK4.
fn figs_2_13_2_14(s: &Settings, out: &mut Output) -> Result<(), Error> {
    let load = values::chapter2_diffusion_load_with(&s.values)?;
    let n_uniform = (WINDOW.1 / UNIFORM).round() as usize;
    let uniform: Vec<f64> = (0..=n_uniform).map(|i| i as f64 * UNIFORM).collect();
    let system = values::chapter2_diffusion_with(&s.values, MU_25)?;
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
    let processes = [&s1_uniform, &saved[0].states, &saved[1].states];
    let loads = processes.map(|x| col(x, 2, 1.0));
    let deltas = processes.map(|x| col(x, 0, MM));
    let vels = processes.map(|x| col(x, 1, MM));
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
            .map(|(k, y)| Series::line(LOADS[k], &uniform, y, k))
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
    fig_2_14(out, &uniform, &deltas)
}

/// Fig. 2.14: δ under each load in its own panel (one column, the same axes), thin lines
/// (a path that oscillates at the mesh frequency over 0.4 s is a band at 3 px), from
/// [`FIG_2_14_FROM`] on (the climb from rest would set the scale), with the thesis's δ at
/// 0.4 s under S1 (Table 2.4, μ = 0.04) on the S1 panel.
fn fig_2_14(out: &mut Output, uniform: &[f64], deltas: &[Vec<f64>; 3]) -> Result<(), Error> {
    let thesis_s1 = THESIS_TABLE_2_4_DELTA[MUS_25.iter().position(|&m| m == MU_25).unwrap_or(4)];
    let i0 = uniform.partition_point(|&t| t < FIG_2_14_FROM);
    let panels: Vec<Panel> = deltas
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let mut series =
                vec![Series::line("", &uniform[i0..], &d[i0..], k).styled(Style::Thin)];
            if k == 0 {
                series.push(Series::points(
                    "thesis, δ(0.4 s) (Table 2.4)",
                    &[WINDOW.1],
                    &[thesis_s1],
                    7,
                ));
            }
            let what = if k == 0 {
                "constant load"
            } else {
                "a realisation"
            };
            Panel {
                title: format!("{}: {what}", LOADS[k]),
                series,
            }
        })
        .collect();
    let p = out.path("fig2_14_delta_three_loads.svg");
    panel_figure(
        &p,
        &format!(
            "Fig. 2.14: δ under the three load processes (μ = 0.04), from {} ms on",
            FIG_2_14_FROM * 1e3
        ),
        ("t (s)", "δ (mm)"),
        &panels,
        Layout {
            columns: 1,
            panel: (900, 330),
            shared_y: true,
            from_zero: false,
        },
    )
}

/// Fig. 2.15: phase diagrams on the window, from the main run's samples (2 µs apart): each
/// path as a thin line (its loops stay apart; a 3 px line over 25 000 samples is a blob),
/// with the deterministic attractor on top — S1 over the last mesh period of the window.
fn fig_2_15(
    s: &Settings,
    out: &mut Output,
    grid: &DiffusionGrid,
    r4: &Diffusion,
) -> Result<(), Error> {
    let w0 = grid.index(WINDOW.0)?;
    let window_t = &grid.t[w0..];
    let window_states = [&r4.s1, &r4.s23[0], &r4.s23[1]];
    let mesh_period = values::chapter2_geometry()?.mesh_angle() / s.values.pinion_speed;
    let a0 = grid.t.partition_point(|&t| t < WINDOW.1 - mesh_period);
    let attractor = Series::line(
        &format!("S1, last {:.1} ms", mesh_period * 1e3),
        &col(&r4.s1[a0..], 0, MM),
        &col(&r4.s1[a0..], 1, MM),
        7,
    );
    for (k, states) in window_states.iter().enumerate() {
        let d = col(&states[w0..], 0, MM);
        let v = col(&states[w0..], 1, MM);
        out.csv(
            &format!("fig2_15_phase_{}.csv", LOADS[k]),
            &["t_s", "delta_mm", "delta_dot_mm_per_s"],
            &[window_t, &d, &v],
        )?;
        let p = out.path(&format!("fig2_15_phase_{}.svg", LOADS[k]));
        line_figure(
            &p,
            &format!(
                "Fig. 2.15: phase diagram on [0.35, 0.4] s, {} (μ = 0.04)",
                LOADS[k]
            ),
            "δ (mm)",
            "δ̇ (mm/s)",
            &[
                Series::line(&format!("{}, [0.35, 0.4] s", LOADS[k]), &d, &v, k)
                    .styled(Style::Thin),
                attractor.clone(),
            ],
            false,
        )?;
    }
    Ok(())
}

/// Center distances: Fig. 2.16, the fraction above S1 (Section 2.5.1.3), Fig. 2.17.
fn center_distances(
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
    runs: &[Diffusion],
    r4: &Diffusion,
) -> Result<(), Error> {
    let cd_rows: Vec<[f64; 3]> = runs
        .iter()
        .map(|r| {
            let d = r.center.distances();
            [r.center.reference(), d[0], d[1]]
        })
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
        fig16.push(Series::line(LOADS[k], &mus, &cd_cols[k], k));
        fig16.push(Series::line("", &mus, &cd_cols[k], k).styled(Style::Points));
    }
    // the thesis's S1, S2, S3 at μ = 0.04 (Section 2.5.1.3)
    fig16.push(Series::line("thesis", &[MU_25; 3], &THESIS_CENTER, 3).styled(Style::Points));
    let p = out.path("fig2_16_center_distance_vs_mu.svg");
    line_figure(
        &p,
        "Fig. 2.16: center distance over [0.35, 0.4] s against μ",
        "μ",
        "d (mm/s^½)",
        &fig16,
        true,
    )?;
    let r4_row = cd_rows[runs.iter().position(|r| r.mu == MU_25).unwrap_or(4)];
    let mut rows = Vec::new();
    for k in 0..3 {
        rows.push(vec![
            LOADS[k].into(),
            format!("{:.2}", THESIS_CENTER[k]),
            format!("{:.3}", r4_row[k]),
        ]);
    }
    let d = r4.center.distances();
    rows.push(vec![
        format!("our 10 %, 50 %, 90 % quantiles over {} paths", d.len()),
        "—".into(),
        format!(
            "{:.3}, {:.3}, {:.3}",
            quantile(d, 0.1)?,
            quantile(d, 0.5)?,
            quantile(d, 0.9)?
        ),
    ]);
    comparison.extend(ch2_rows::center_distances(r4.center.reference(), d)?);
    let above_first = r4.center.above_first(THESIS_REALISATIONS)?;
    let above_all = r4.center.above();
    for (p, which, d) in [(above_first, "first", 0), (above_all, "all", 1)] {
        rows.push(vec![
            format!("fraction of paths above S1, {which} {}", p.trials()),
            "93 %".into(),
            format!(
                "{:.d$} % ± {:.d$} % ({} of {})",
                p.percent(),
                100.0 * p.standard_error(),
                p.successes(),
                p.trials()
            ),
        ]);
    }
    emit(
        tables,
        "Section 2.5.1.3: center distance (Eq. 2.23) over [0.35, 0.4] s, μ = 0.04 (mm/s^½)",
        &markdown_table(&["load", "thesis", "ours"], &rows),
        &["Ours: δ in mm, δ̇ in mm/s, extrema over samples 2 µs apart; S1 by RK4 under the constant load Φ = 2×10⁴ m/s²; ± is the binomial standard error."],
    );
    fig_2_17(out, tables, comparison, runs)
}

/// Fig. 2.17: the boxplots of the center distances against μ, and their table.
fn fig_2_17(
    out: &mut Output,
    tables: &mut String,
    comparison: &mut Comparison,
    runs: &[Diffusion],
) -> Result<(), Error> {
    let mut boxes = Vec::new();
    let mut rows = Vec::new();
    let mut box_cols: Vec<Vec<f64>> = vec![Vec::new(); 8];
    for r in runs {
        let five = r.center.five();
        let m = r.center.moments();
        boxes.push(BoxSpec {
            label: format!("{}", r.mu),
            five,
        });
        let [min, q1, median, q3, max] = five;
        for (c, v) in box_cols
            .iter_mut()
            .zip([r.mu, min, q1, median, q3, max, m.mean(), m.std()])
        {
            c.push(v);
        }
        let mut row = vec![r.mu.to_string()];
        row.extend(five.iter().map(|v| format!("{v:.3}")));
        row.push(support::with_error(m.mean(), m.mean_se()));
        row.push(format!("{:.3}", r.center.reference()));
        rows.push(row);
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
    let ranges: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            let five = r.center.five();
            (r.mu, five[4] - five[0])
        })
        .collect();
    comparison.extend(ch2_rows::fig_2_17_ranking(&ranges)?);
    Ok(())
}

/// `[a, b]`, widened to a small interval about `a` when it is empty.
fn widen(a: f64, b: f64) -> (f64, f64) {
    if b > a {
        (a, b)
    } else {
        (a - 1e-6, b + 1e-6)
    }
}

/// The smallest and largest of `xs`.
fn extent(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
        (l.min(x), h.max(x))
    })
}

/// Fig. 2.18: joint PDF of (δ, δ̇) at four times, μ = 0.04: a Gaussian kernel density
/// estimate (`Kde2d`, Scott's bandwidths) of the paths' states on a 60 × 60 grid over the
/// range common to the four times, as CSV (a smooth density where a 2-D histogram of a few
/// hundred samples is speckle); each figure on its own range ([`fig_2_18_panel`]).
fn fig_2_18(out: &mut Output, grid: &DiffusionGrid, r4: &Diffusion) -> Result<(), Error> {
    let (xl, xh) = extent(r4.joint.iter().flatten().map(|p| p.0));
    let (yl, yh) = extent(r4.joint.iter().flatten().map(|p| p.1));
    let ((xl, xh), (yl, yh)) = (widen(xl, xh), widen(yl, yh));
    let (gx, gy) = (UniformGrid::new(xl, xh, 60)?, UniformGrid::new(yl, yh, 60)?);
    let (cx, cy) = (gx.points(), gy.points());
    for (k, t) in JOINT_TIMES.iter().enumerate() {
        let kde = Kde2d::new(&r4.joint[k], Bandwidth2d::Scott)?;
        let dens = kde.on_grid(&gx, &gy)?.values().to_vec();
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
        let s1 = r4.s1[grid.index(*t)?];
        fig_2_18_panel(out, k, &r4.joint[k], (s1[0] * MM, s1[1] * MM))?;
    }
    Ok(())
}

/// One panel of Fig. 2.18 on its own range — the central range of that time's samples
/// ([`central_range`] of each coordinate) with the marks, two bandwidths beyond — so that
/// a concentrated density fills its panel whatever a few paths off the flank do, with the
/// deterministic state `s1` (mm, mm/s) at that time and, at 0.4 s, the thesis's
/// (Table 2.4). The density drawn is a `Kde2d` with the robust bandwidths (Scott's, from
/// the standard deviation, would be set by those few paths); its grid also as CSV
/// (`…_own_range.csv`).
fn fig_2_18_panel(
    out: &mut Output,
    k: usize,
    samples: &[(f64, f64)],
    s1: (f64, f64),
) -> Result<(), Error> {
    let t = JOINT_TIMES[k];
    let mut marks = vec![Series::points("S1, ours", &[s1.0], &[s1.1], 1)];
    if k == JOINT_TIMES.len() - 1 {
        let j = MUS_25.iter().position(|&m| m == MU_25).unwrap_or(4);
        marks.push(
            Series::line(
                "S1, thesis (Table 2.4)",
                &[THESIS_TABLE_2_4_DELTA[j]],
                &[THESIS_TABLE_2_4_DELTA_DOT[j]],
                3,
            )
            .styled(Style::Marks),
        );
    }
    let marked = || marks.iter().flat_map(|m| m.points.iter().copied());
    let kde = Kde2d::new(samples, Bandwidth2d::Robust)?;
    let (hx, hy) = kde.bandwidths();
    // the central range and the marks, and two bandwidths beyond
    let range = |c: fn(&(f64, f64)) -> f64, h: f64| -> Result<(f64, f64), Error> {
        let (a, b) = central_range(&samples.iter().map(c).collect::<Vec<_>>())?;
        let (ml, mh) = extent(marked().map(|p| c(&p)));
        Ok((a.min(ml) - 2.0 * h, b.max(mh) + 2.0 * h))
    };
    let ((xl, xh), (yl, yh)) = (range(|p| p.0, hx)?, range(|p| p.1, hy)?);
    let off = samples
        .iter()
        .filter(|p| p.0 < xl || p.0 > xh || p.1 < yl || p.1 > yh)
        .count();
    let (gx, gy) = (UniformGrid::new(xl, xh, 60)?, UniformGrid::new(yl, yh, 60)?);
    let dens = kde.on_grid(&gx, &gy)?.values().to_vec();
    let (cx, cy) = (gx.points(), gy.points());
    let xs: Vec<f64> = cx.iter().flat_map(|&x| cy.iter().map(move |_| x)).collect();
    let ys: Vec<f64> = cx.iter().flat_map(|_| cy.iter().copied()).collect();
    out.csv(
        &format!("fig2_18_joint_pdf_{t}s_own_range.csv"),
        &["delta_mm", "delta_dot_mm_per_s", "density"],
        &[&xs, &ys, &dens],
    )?;
    let p = out.path(&format!("fig2_18_joint_pdf_{t}s.svg"));
    heatmap_overlay_figure(
        &p,
        &format!(
            "Fig. 2.18 ({}): joint PDF, t = {t} s, μ = 0.04 ({off} of {} off range)",
            ['a', 'b', 'c', 'd'][k],
            samples.len()
        ),
        ("δ (mm)", "δ̇ (mm/s)", "PDF (1/(mm·mm/s))"),
        (&cx, &cy, &dens),
        &marks,
    )
}

/// Figs. 2.19–2.20: PDFs of δ and δ̇ at 0.4 s for each μ; returns the samples,
/// `[δ, δ̇][μ][path]`.
fn figs_2_19_2_20(
    out: &mut Output,
    runs: &[Diffusion],
    end: usize,
) -> Result<[Vec<Vec<f64>>; 2], Error> {
    let last_k = JOINT_TIMES.len() - 1; // 0.4 s
    let bins = 40;
    let samples = [0usize, 1].map(|which| -> Vec<Vec<f64>> {
        runs.iter()
            .map(|r| {
                r.joint[last_k]
                    .iter()
                    .map(|p| if which == 0 { p.0 } else { p.1 })
                    .collect()
            })
            .collect()
    });
    for (which, fig, sym, unit, name) in [
        (0usize, "2_19", "δ", "mm", "delta"),
        (1, "2_20", "δ̇", "mm/s", "delta_dot"),
    ] {
        let (lo, hi) = extent(samples[which].iter().flatten().copied());
        let (lo, hi) = widen(lo, hi);
        let hists = histograms(&samples[which], (lo, hi), bins)?;
        histogram_csv(out, &format!("fig{fig}_pdf_{name}_0.4s.csv"), runs, &hists)?;
        // the figure: on the central range, so that a few paths off the flank do not
        // squeeze the rest into one bin
        let pooled: Vec<f64> = samples[which].iter().flatten().copied().collect();
        let range = central_range(&pooled)?;
        let shown = histograms(&samples[which], range, bins)?;
        histogram_csv(
            out,
            &format!("fig{fig}_pdf_{name}_0.4s_central.csv"),
            runs,
            &shown,
        )?;
        let p = out.path(&format!("fig{fig}_pdf_{name}_0.4s.svg"));
        panel_figure(
            &p,
            &format!(
                "Fig. {}: PDF of {sym} at t = 0.4 s, one panel per μ ({} paths each, same axes)",
                fig.replace('_', "."),
                samples[which][0].len()
            ),
            (&format!("{sym} ({unit})"), &format!("PDF (1/{unit})")),
            &pdf_panels(runs, (&shown, &samples[which], range), which, end)?,
            Layout {
                columns: 3,
                panel: (640, 420),
                shared_y: true,
                from_zero: true,
            },
        )?;
    }
    Ok(samples)
}

/// The share of the samples left out at each end of [`central_range`].
const TAIL: f64 = 0.005;

/// The range a figure shows: the [`TAIL`] and `1 − TAIL` quantiles of `samples`, widened
/// by a tenth of their distance on each side.
fn central_range(samples: &[f64]) -> Result<(f64, f64), Error> {
    let (a, b) = widen(quantile(samples, TAIL)?, quantile(samples, 1.0 - TAIL)?);
    Ok((a - 0.1 * (b - a), b + 0.1 * (b - a)))
}

/// A histogram density of each sample set on `range` with `bins` bins.
fn histograms(
    samples: &[Vec<f64>],
    (lo, hi): (f64, f64),
    bins: usize,
) -> Result<Vec<Histogram>, Error> {
    Ok(samples
        .iter()
        .map(|x| Histogram::from_samples(x, lo, hi, bins))
        .collect::<Result<_, _>>()?)
}

/// The bin edges and each μ's density as CSV.
fn histogram_csv(
    out: &mut Output,
    name: &str,
    runs: &[Diffusion],
    hists: &[Histogram],
) -> Result<(), Error> {
    let edges = hists.first().ok_or("no histogram")?.edges();
    let bins = edges.len() - 1;
    let mut header = vec!["bin_low".to_string(), "bin_high".to_string()];
    let mut cols: Vec<Vec<f64>> = vec![edges[..bins].to_vec(), edges[1..].to_vec()];
    for (r, h) in runs.iter().zip(hists) {
        header.push(format!("density_mu{}", r.mu));
        cols.push(h.density().to_vec());
    }
    let hr: Vec<&str> = header.iter().map(String::as_str).collect();
    let cr: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
    out.csv(name, &hr, &cr)
}

/// The panels of Fig. 2.19 (`which` 0, δ) or 2.20 (1, δ̇): per μ our histogram on
/// `range` (the paths outside it counted in the title), our S1 response at 0.4 s (grid
/// index `end`) and the thesis's (Table 2.4) as vertical lines — the thesis's only when it
/// lies within a tenth of the range (else the title gives it), so that it does not shrink
/// ours to a spike.
fn pdf_panels(
    runs: &[Diffusion],
    (hists, samples, range): (&[Histogram], &[Vec<f64>], (f64, f64)),
    which: usize,
    end: usize,
) -> Result<Vec<Panel>, Error> {
    let top = hists.iter().flat_map(|h| h.density()).fold(0.0, f64::max);
    let thesis = [THESIS_TABLE_2_4_DELTA, THESIS_TABLE_2_4_DELTA_DOT][which];
    let vertical = |label: &str, x: f64, colour: usize, style: Style| {
        Series::line(label, &[x, x], &[0.0, top], colour).styled(style)
    };
    let s1: Vec<f64> = runs
        .iter()
        .map(|r| Ok(r.s1.get(end).ok_or("S1 has no state at 0.4 s")?[which] * MM))
        .collect::<Result<_, Error>>()?;
    let ours: Vec<Series> = hists
        .iter()
        .map(|h| Series::steps("ours, stochastic", &h.edges(), &h.density(), 0))
        .collect();
    let (lo, hi) = extent(
        ours.iter()
            .flat_map(|o| o.points.iter().map(|p| p.0))
            .chain(s1.iter().copied()),
    );
    let near = |x: f64| x >= lo - 0.1 * (hi - lo) && x <= hi + 0.1 * (hi - lo);
    let unit = ["mm", "mm/s"][which];
    let mut panels = Vec::new();
    for (j, (r, o)) in runs.iter().zip(ours).enumerate() {
        let mut series = vec![o, vertical("S1, ours", s1[j], 7, Style::Solid)];
        let mut title = format!("μ = {}", r.mu);
        let off = samples[j]
            .iter()
            .filter(|&&x| x < range.0 || x > range.1)
            .count();
        if off > 0 {
            let _ = write!(title, " · {off} off range");
        }
        if near(thesis[j]) {
            series.push(vertical(
                "S1, thesis (Table 2.4)",
                thesis[j],
                3,
                Style::Dashed,
            ));
        } else {
            let _ = write!(title, " · thesis {} {unit} off scale", thesis[j]);
        }
        panels.push(Panel { title, series });
    }
    Ok(panels)
}

/// Table 2.4: δ and δ̇ at 0.4 s under S1 (`end` the grid index of 0.4 s), beside the
/// stochastic mean and std.
fn table_2_4(
    tables: &mut String,
    comparison: &mut Comparison,
    runs: &[Diffusion],
    at_end: &[Vec<Vec<f64>>; 2],
    end: usize,
) -> Result<(), Error> {
    let mut rows = Vec::new();
    let mut measured = Vec::new();
    let mut not_near = Vec::new();
    for (j, r) in runs.iter().enumerate() {
        let d = MomentEstimate::from_samples(&at_end[0][j])?;
        let v = MomentEstimate::from_samples(&at_end[1][j])?;
        let s1 = r.s1[end];
        measured.push((r.mu, s1[0] * MM, s1[1] * MM));
        not_near.push((r.mu, v.mean(), v.mean_se(), s1[1] * MM));
        rows.push(vec![
            r.mu.to_string(),
            format!("{}", THESIS_TABLE_2_4_DELTA[j]),
            format!("{:.4}", s1[0] * MM),
            support::with_error(d.mean(), d.mean_se()),
            format!("{:.4}", d.std()),
            format!("{}", THESIS_TABLE_2_4_DELTA_DOT[j]),
            format!("{:.1}", s1[1] * MM),
            support::with_error(v.mean(), v.mean_se()),
            format!("{:.1}", v.std()),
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
    comparison.extend(ch2_rows::table_2_4(&measured)?);
    comparison.extend(ch2_rows::figs_2_19_2_20(&not_near)?);
    Ok(())
}

/// Table 2.5: the probabilities of the safety intervals at 0.4 s, δ̇'s in both readings
/// of its unit.
fn table_2_5(
    tables: &mut String,
    comparison: &mut Comparison,
    runs: &[Diffusion],
    at_end: &[Vec<Vec<f64>>; 2],
) -> Result<(), Error> {
    let safety = SafetyTable::new(&[
        SAFE_DELTA,
        SAFE_DELTA_DOT,
        (SAFE_DELTA_DOT.0 * MM, SAFE_DELTA_DOT.1 * MM),
    ])?;
    let pc = |p: &geardyn::analysis::Proportion| {
        format!("{:.1} ± {:.1}", p.percent(), 100.0 * p.standard_error())
    };
    let mut rows = Vec::new();
    let mut measured = Vec::new();
    let share = |p: &geardyn::analysis::Proportion| Share {
        percent: p.percent(),
        se: 100.0 * p.standard_error(),
    };
    for (j, r) in runs.iter().enumerate() {
        let (d, v) = (&at_end[0][j], &at_end[1][j]);
        let [pd, pv, pv_m] = safety.row(&[d, v, v])?[..] else {
            return Err("a safety row has three columns".into());
        };
        measured.push((r.mu, share(&pd), share(&pv)));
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
    comparison.extend(ch2_rows::table_2_5(&measured)?);
    Ok(())
}
