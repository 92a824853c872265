//! Identification of the values the thesis leaves out, from the numbers it prints.
//!
//! ```text
//! cargo run --release --example calibrate                  # every chapter
//! cargo run --release --example calibrate -- --chapter 2   # one chapter
//! cargo run --release --example calibrate -- --quick       # smaller sweeps and ensembles
//! ```
//!
//! Each stage states its unknowns and targets, fits the unknowns by weighted least squares
//! (`geardyn::studies::identify`: log residuals for positive quantities, linear for signed
//! ones, each weighted by the printing precision, our standard error and the model
//! discrepancy the target is allowed), prints the fitted values with their standard errors
//! from the local curvature, every residual, and writes them as CSV; where a target cannot
//! be met it runs the sweep that shows why. `docs/assumptions.md` records the outcome.

mod support;

use std::thread;

use clap::{Parser, ValueEnum};

use geardyn::ensemble::Moments;
use geardyn::mesh::RollAngle;
use geardyn::studies::identify::{
    Discrepancy, Estimate, FitOptions, Identification, Scale, Target, Unknown,
};
use geardyn::studies::{Comparison, Tolerance};

use geardyn::excitation::WhiteNoise;
use geardyn::pi::GaussianForm;
use geardyn::system::{LeverForm, LoadInput};
use geardyn_thesis::values::{self, Chapter2Values, Chapter3Values, Chapter4Values, UnitReading};
use geardyn_thesis::{chapter2 as ch2, chapter3 as ch3, chapter4 as ch4};
use support::cli::OutOnly;
use support::{Error, Output, MM};

/// Identifies the values the thesis leaves out from the numbers it prints, chapter by
/// chapter, and writes the fits, residuals and sweeps as CSV to the output folder.
#[derive(Parser, Debug)]
#[command(name = "calibrate")]
struct Cli {
    #[command(flatten)]
    out: OutOnly,
    /// Base seed of the per-path random streams
    #[arg(long, value_name = "N", default_value_t = 20_180_702)]
    seed: u64,
    /// The chapter to calibrate
    #[arg(long, value_enum, default_value_t = Chapter::All)]
    chapter: Chapter,
    /// Chapter 2's stages to run; without fit, the later stages start from the identified
    /// preset [default: all]
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    stages: Vec<Stage>,
    /// Smaller fits, sweeps and ensembles (each stage's sizes are its own, so there is no
    /// --paths)
    #[arg(long)]
    quick: bool,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Chapter {
    #[value(name = "2")]
    Two,
    #[value(name = "3")]
    Three,
    #[value(name = "4")]
    Four,
    #[value(name = "all")]
    All,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// The fit of the omitted values to the printed numbers
    Fit,
    /// The unit readings of the printed loads and stiffness, scanned over stiffness and
    /// damping against Table 2.4, the S1 center distance and the transient durations
    Readings,
    /// The regime sweep
    Regime,
    /// The diffusion-load study
    Diffusion,
    /// The white-noise study
    WhiteNoise,
}

/// The friction coefficients of Table 2.4.
const MUS: [f64; 6] = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05];
/// Table 2.4 as printed: δ (mm) and δ̇ (mm/s) at 0.4 s under S1.
const TABLE_2_4_DELTA: [&str; 6] = ["0.0515", "0.0431", "0.0511", "0.0515", "0.0508", "0.0453"];
const TABLE_2_4_DELTA_DOT: [&str; 6] = ["-2.167", "-10.59", "7.079", "6.854", "-9.459", "-28.38"];
/// The S1 center distance at μ = 0.04 (mm/s^½).
const CENTER_S1: &str = "0.34";
/// Model discrepancy allowed for the deterministic targets: δ and the center distance at
/// the acceptance bands of the study (10 %, 20 %); δ̇, a snapshot of the mesh ripple,
/// 10 mm/s, the size of the printed values.
const DELTA_DISCREPANCY: f64 = 0.1;
const CENTER_DISCREPANCY: f64 = 0.2;
const DELTA_DOT_DISCREPANCY: f64 = 10.0;

fn main() {
    let cli = Cli::parse();
    let stages = if cli.stages.is_empty() {
        Stage::value_variants().to_vec()
    } else {
        cli.stages.clone()
    };
    let name = |v: Stage| {
        v.to_possible_value()
            .map_or(String::new(), |p| p.get_name().to_string())
    };
    let out = cli.out.out_dir("calibrate");
    let settings = Settings {
        quick: cli.quick,
        seed: cli.seed,
        stages: stages.into_iter().map(name).collect(),
    };
    let chapter = cli.chapter;
    let run = || -> Result<(), Error> {
        let mut out = Output::new(out)?;
        if matches!(chapter, Chapter::Two | Chapter::All) {
            chapter2(&settings, &mut out)?;
        }
        if matches!(chapter, Chapter::Three | Chapter::All) {
            chapter3(&settings, &mut out)?;
        }
        if matches!(chapter, Chapter::Four | Chapter::All) {
            chapter4(&settings, &mut out)?;
        }
        out.list();
        Ok(())
    };
    if let Err(e) = run() {
        eprintln!("calibrate: {e}");
        std::process::exit(1);
    }
}

struct Settings {
    quick: bool,
    seed: u64,
    stages: Vec<String>,
}

impl Settings {
    fn runs(&self, stage: &str) -> bool {
        self.stages.iter().any(|s| s == stage)
    }
}

/// `f(i)` for `i` in `0..n` on two threads, in order (errors as text: the example's error
/// type is not `Send`).
fn parallel<T: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<T, String> + Sync,
) -> Result<Vec<T>, Error> {
    let results: Vec<Result<T, String>> = thread::scope(|scope| {
        let f = &f;
        let odd = scope.spawn(move || (0..n).filter(|i| i % 2 == 1).map(f).collect::<Vec<_>>());
        let even: Vec<_> = (0..n).filter(|i| i % 2 == 0).map(f).collect();
        let odd = odd.join().unwrap_or_default();
        let mut all = Vec::with_capacity(n);
        let (mut e, mut o) = (even.into_iter(), odd.into_iter());
        for i in 0..n {
            let next = if i % 2 == 0 { e.next() } else { o.next() };
            all.push(next.unwrap_or_else(|| Err("worker thread failed".to_string())));
        }
        all
    });
    results
        .into_iter()
        .map(|r| r.map_err(Error::from))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Chapter 2
// ---------------------------------------------------------------------------------------

/// Chapter 2's deterministic unknowns: mean stiffness K̄ (levels in Table 3.3's and REF-1's
/// ratio 16 : 9), pinion speed ω1 and the contact damping ratio ζ.
fn ch2_values(base: &Chapter2Values, u: &[f64]) -> Chapter2Values {
    let f = base.contact_ratio - 1.0;
    let k_double = u[0] / (f + (1.0 - f) * 9.0 / 16.0);
    Chapter2Values {
        k_double,
        k_single: k_double * 9.0 / 16.0,
        pinion_speed: u[1],
        ..*base
    }
    .with_damping_ratio(u[2])
}

fn ch2_targets() -> Result<Vec<Target>, Error> {
    let mut t = Vec::new();
    for (mu, v) in MUS.iter().zip(TABLE_2_4_DELTA) {
        t.push(
            Target::printed(format!("Table 2.4 delta (mm), mu = {mu}"), v, Scale::Log)?
                .with_discrepancy(Discrepancy::Relative(DELTA_DISCREPANCY))?,
        );
    }
    for (mu, v) in MUS.iter().zip(TABLE_2_4_DELTA_DOT) {
        t.push(
            Target::printed(
                format!("Table 2.4 delta_dot (mm/s), mu = {mu}"),
                v,
                Scale::Linear,
            )?
            .with_discrepancy(Discrepancy::Absolute(DELTA_DOT_DISCREPANCY))?,
        );
    }
    t.push(
        Target::printed(
            "S1 center distance (mm/s^1/2), mu = 0.04",
            CENTER_S1,
            Scale::Log,
        )?
        .with_discrepancy(Discrepancy::Relative(CENTER_DISCREPANCY))?,
    );
    // Eq. 4.58's T_m, the double-tooth part of the mesh period of the same pair (Fig. 4.5),
    // at its printed precision
    t.push(Target::printed(
        "double-tooth time T_m (s), Eq. 4.58",
        "0.0015",
        Scale::Log,
    )?);
    Ok(t)
}

/// Predictions of [`ch2_targets`] (δ in mm, δ̇ in mm/s, d in mm/s^½), the six μ on two
/// threads.
/// A study's model failed: its own error, when it is the library's, as the source.
fn model_failed(study: &'static str, e: Error) -> geardyn::Error {
    match e.downcast::<geardyn::Error>() {
        Ok(source) => geardyn::RunError::ModelFailed { study, source }.into(),
        Err(other) => geardyn::DataError::Parse {
            what: "a model's prediction",
            text: other.to_string(),
        }
        .into(),
    }
}

/// The exact moments of samples (mean, standard deviation, and their standard errors,
/// that of the standard deviation from the fourth moment).
fn moments(x: &[f64]) -> Moments {
    let mut m = Moments::default();
    x.iter().for_each(|&v| m.push(v));
    m
}

fn ch2_predict(values: &Chapter2Values) -> Result<Vec<Estimate>, Error> {
    let h = ch2::deterministic_step(values)?;
    let runs = parallel(MUS.len(), |i| {
        ch2::constant_load(values, MUS[i], h).map_err(|e| e.to_string())
    })?;
    let mut p: Vec<Estimate> = runs.iter().map(|r| Estimate::exact(r.delta * MM)).collect();
    p.extend(runs.iter().map(|r| Estimate::exact(r.delta_dot * MM)));
    p.push(Estimate::exact(runs[4].center * MM));
    let mesh_period = values::chapter2_geometry()?.mesh_angle() / values.pinion_speed;
    p.push(Estimate::exact((values.contact_ratio - 1.0) * mesh_period));
    Ok(p)
}

fn chapter2(s: &Settings, out: &mut Output) -> Result<(), Error> {
    let identified = if s.runs("fit") {
        ch2_fit(s, out)?
    } else {
        Chapter2Values::IDENTIFIED
    };
    if s.runs("readings") {
        ch2_readings(s, out)?;
    }
    if s.runs("regime") {
        ch2_regime_sweep(s, out, &identified)?;
    }
    if s.runs("diffusion") {
        ch2_diffusion(s, out, &identified)?;
    }
    if s.runs("white-noise") {
        ch2_white_noise(s, out, &identified)?;
    }
    Ok(())
}

/// Chapter 2's deterministic stage; returns the best of the two roll-angle forms.
fn ch2_fit(s: &Settings, out: &mut Output) -> Result<Chapter2Values, Error> {
    println!("== Chapter 2: deterministic targets (Table 2.4, S1 center distance) ==");
    println!("  unknowns  mean stiffness K (N/m, levels 16:9), pinion speed w1 (rad/s), contact damping ratio zeta");
    println!("  targets   Table 2.4 delta and delta_dot at 0.4 s for six mu, the S1 center distance at mu = 0.04,");
    println!(
        "            the double-tooth time T_m = 0.0015 s of Eq. 4.58 (the same pair in Chapter 4)"
    );
    let targets = ch2_targets()?;
    let unknowns = vec![
        Unknown::log("mean stiffness (N/m)", 1.0e9, 1.0e8, 5.0e9)?,
        Unknown::log("pinion speed (rad/s)", 125.66, 30.0, 3000.0)?,
        Unknown::log("contact damping ratio", 0.05, 1.0e-3, 0.5)?,
    ];
    let options = FitOptions {
        max_evals: if s.quick { 40 } else { 100 },
        starts: vec![vec![2.0e9, 125.66, 0.03], vec![7.0e8, 125.66, 0.08]],
        ..FitOptions::default()
    };
    let study = Identification::new(unknowns, targets)?.with_options(options)?;
    let mut best: Option<(f64, RollAngle, Vec<f64>)> = None;
    for (roll, name) in [
        (RollAngle::Wrapped, "wrapped"),
        (RollAngle::Literal, "literal"),
    ] {
        let base = Chapter2Values {
            roll_angle: roll,
            ..Chapter2Values::IDENTIFIED
        };
        let model = |u: &[f64]| {
            ch2_predict(&ch2_values(&base, u))
                .map_err(|e| model_failed("Chapter 2 deterministic", e))
        };
        let fit = study.fit(model)?;
        println!(
            "\n  roll angle {name}: sum r^2 = {:.3} over {} targets ({} evaluations{})",
            fit.objective(),
            fit.residuals().len(),
            fit.evaluations(),
            if fit.converged() {
                ""
            } else {
                ", budget reached"
            }
        );
        print_unknowns(&fit);
        let table = fit.comparison(1.0)?;
        print!("{}", indent(&table.to_string()));
        out.write(
            &format!("ch2_deterministic_{name}_unknowns.csv"),
            &fit.unknowns_csv(),
        )?;
        out.write(
            &format!("ch2_deterministic_{name}_residuals.csv"),
            &table.to_csv(),
        )?;
        if best.as_ref().is_none_or(|b| fit.objective() < b.0) {
            best = Some((fit.objective(), roll, fit.values()));
        }
    }
    let (_, roll, u) = best.ok_or("no fit")?;
    let identified = ch2_values(
        &Chapter2Values {
            roll_angle: roll,
            ..Chapter2Values::IDENTIFIED
        },
        &u,
    );
    println!("\n  best: {identified:?}");
    Ok(identified)
}

/// Section 2.5's stochastic numbers at the identified values — no unknown of their own
/// (the load is fully given by Table 2.3): Table 2.5, the share of paths above S1, S2 and
/// S3; then the same at μ = 0.04 over the damping ratio, the unknown they depend on most.
fn ch2_diffusion(s: &Settings, out: &mut Output, at: &Chapter2Values) -> Result<(), Error> {
    let paths: u64 = if s.quick { 100 } else { 300 };
    let step = ch2::stochastic_step(at, ch2::CENTER_WINDOW.1)?;
    println!("\n== Chapter 2, Section 2.5 at the identified values ({paths} paths per mu, SRA1 {step:.2e} s) ==");
    let (table, run) = ch2_section_2_5(at, paths, s.seed, step)?;
    let mut sorted = run.center.clone();
    sorted.sort_by(f64::total_cmp);
    let share_below = |d: f64| {
        100.0 * sorted.iter().filter(|&&c| c * MM < d).count() as f64 / sorted.len() as f64
    };
    println!("  our center distances (mm/s^1/2): median {:.3}, 10-90 % {:.3} .. {:.3}; 0.44 and 0.59 are our {:.0} % and {:.0} % quantiles",
        sorted[sorted.len() / 2] * MM, sorted[sorted.len() / 10] * MM, sorted[9 * sorted.len() / 10] * MM, share_below(0.44), share_below(0.59));
    print!("{}", indent(&table.to_string()));
    out.write("ch2_section_2_5_comparison.csv", &table.to_csv())?;

    // the same numbers over the damping ratio, μ = 0.04
    let zetas: Vec<f64> = if s.quick {
        vec![0.003, 0.03, 0.3]
    } else {
        vec![0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2]
    };
    let sweep_paths = paths.min(200);
    println!("\n  mu = 0.04 over the damping ratio ({sweep_paths} paths each):");
    println!(
        "  {:>8} {:>12} {:>14} {:>12} {:>10}",
        "zeta", "delta in %", "delta_dot in %", "above S1 %", "S1 d"
    );
    let mut csv = String::from(
        "damping_ratio,delta_inside_pct,delta_dot_inside_pct,above_s1_pct,s1_center\n",
    );
    for z in zetas {
        let v = at.with_damping_ratio(z);
        let run = ch2::diffusion_run(
            &v,
            0.04,
            sweep_paths,
            s.seed,
            ch2::stochastic_step(&v, ch2::CENTER_WINDOW.1)?,
            2.0e-6,
        )?;
        let [pd, pv, pa] = run.proportions(run.center.len())?.map(|p| p.percent());
        println!(
            "  {z:>8} {pd:>12.1} {pv:>14.1} {pa:>12.1} {:>10.3}",
            run.s1.center * MM
        );
        csv.push_str(&format!("{z},{pd},{pv},{pa},{}\n", run.s1.center * MM));
    }
    out.write("ch2_section_2_5_damping_sweep.csv", &csv)?;
    Ok(())
}

/// Section 2.4's moments (Figs. 2.9–2.12) as printed: (t index, [mean μ=0, μ=0.04],
/// [std μ=0, μ=0.04]) for δ (mm) and δ̇ (mm/s).
const SECTION_2_4_DELTA: [(usize, [&str; 2], [&str; 2]); 2] = [
    (0, ["-0.0296", "-0.0293"], ["0.0322", "0.0414"]),
    (1, ["0.0450", "0.0412"], ["0.0265", "0.0194"]),
];
const SECTION_2_4_DELTA_DOT: [(usize, [&str; 2], [&str; 2]); 2] = [
    (0, ["-0.196", "-0.283"], ["0.322", "0.814"]),
    (1, ["0.231", "0.376"], ["0.185", "0.294"]),
];

/// Section 2.4: the noise hold time `h` (`r = s² h`) is the one unknown left; profile it
/// against the printed moments of δ, and show δ̇ in both unit readings at the optimum.
fn ch2_white_noise(s: &Settings, out: &mut Output, at: &Chapter2Values) -> Result<(), Error> {
    let paths: u64 = if s.quick { 40 } else { 100 };
    let mus = [0.0, 0.04];
    let mut targets = Vec::new();
    for (t, means, stds) in SECTION_2_4_DELTA {
        for m in 0..2 {
            targets.push(
                Target::printed(
                    format!("mean delta (mm), t = {} s, mu = {}", ch2::TIMES[t], mus[m]),
                    means[m],
                    Scale::Linear,
                )?
                .with_discrepancy(Discrepancy::Absolute(0.005))?,
            );
            targets.push(
                Target::printed(
                    format!("std delta (mm), t = {} s, mu = {}", ch2::TIMES[t], mus[m]),
                    stds[m],
                    Scale::Log,
                )?
                .with_discrepancy(Discrepancy::Relative(0.1))?,
            );
        }
    }
    let study = Identification::new(
        vec![Unknown::log("noise hold time (s)", 1.0e-4, 1.0e-9, 1.0e-2)?],
        targets,
    )?;
    let step = ch2::stochastic_step(at, ch2::TIMES[1])?;
    println!("\n== Chapter 2, Section 2.4: the noise hold time h (r = s^2 h), {paths} paths per mu, SRA1 {step:.2e} s ==");
    // both μ at every h; predictions in the order of the targets
    let samples = |h: f64| -> Result<Vec<[Vec<geardyn::system::State<2>>; 2]>, Error> {
        let v = Chapter2Values {
            noise_hold_time: h,
            ..*at
        };
        mus.iter()
            .map(|&mu| ch2::noise_samples(&v, mu, paths, s.seed, step))
            .collect()
    };
    let stats = |x: &[f64]| -> (Estimate, Estimate) {
        let m = moments(x);
        (
            Estimate::new(m.mean(), m.standard_error()),
            Estimate::new(m.std(), m.std_standard_error()),
        )
    };
    let predict = |h: f64| -> Result<Vec<Estimate>, Error> {
        let runs = samples(h)?;
        let mut p = Vec::new();
        for t in 0..2 {
            for run in &runs {
                let d: Vec<f64> = run[t].iter().map(|x| x[0] * MM).collect();
                let (m, sd) = stats(&d);
                p.push(m);
                p.push(sd);
            }
        }
        Ok(p)
    };
    let model = |u: &[f64]| predict(u[0]).map_err(|e| model_failed("Section 2.4", e));
    let holds: Vec<f64> = if s.quick {
        vec![1e-7, 1e-5, 1e-3]
    } else {
        vec![1e-7, 1e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3]
    };
    let profile = study.profile(model, &[1.0e-4], 0, &holds, false)?;
    let mut csv = String::from("noise_hold_time,intensity,objective\n");
    println!("  {:>10} {:>12} {:>12}", "h (s)", "r (m^2/s^3)", "sum r^2");
    for p in &profile {
        let r = values::CH2_NOISE_STD.powi(2) * p.value;
        println!("  {:>10.1e} {:>12.3e} {:>12.2}", p.value, r, p.objective);
        csv.push_str(&format!("{},{},{}\n", p.value, r, p.objective));
    }
    out.write("ch2_section_2_4_hold_profile.csv", &csv)?;
    let best = profile
        .iter()
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .ok_or("empty profile")?;
    let fit = study.evaluate(model, &[best.value])?;
    println!("  best h = {:.1e} s on the grid:", best.value);
    let mut table = fit.comparison(1.0)?;
    // δ̇ beside the thesis in both readings of its unit
    let runs = samples(best.value)?;
    for (t, means, stds) in SECTION_2_4_DELTA_DOT {
        for (m, run) in runs.iter().enumerate() {
            let v: Vec<f64> = run[t].iter().map(|x| x[1]).collect();
            let v = moments(&v);
            let (sd_mm, se_mm) = (v.std() * MM, v.std_standard_error() * MM);
            let _ = means;
            table.push(
                format!(
                    "std delta_dot (mm/s), t = {} s, mu = {}",
                    ch2::TIMES[t],
                    mus[m]
                ),
                stds[m].parse()?,
                sd_mm,
                se_mm,
                Tolerance::Relative(0.1),
            )?;
            table.push(
                format!(
                    "std delta_dot (m/s), t = {} s, mu = {}",
                    ch2::TIMES[t],
                    mus[m]
                ),
                stds[m].parse()?,
                sd_mm / MM,
                se_mm / MM,
                Tolerance::Relative(0.1),
            )?;
        }
    }
    print!("{}", indent(&table.to_string()));
    out.write("ch2_section_2_4_comparison.csv", &table.to_csv())?;
    Ok(())
}

/// Table 2.4 puts δ(0.4 s) inside the gap at μ = 0.01 and 0.05. Over a grid of pinion
/// speeds and damping ratios at the identified stiffness: how many of the six μ end in the
/// gap, the S1 center distance, and whether the answer survives halving the step.
fn ch2_regime_sweep(s: &Settings, out: &mut Output, at: &Chapter2Values) -> Result<(), Error> {
    let zetas: Vec<f64> = if s.quick {
        vec![1e-3, 1e-2, 1e-1]
    } else {
        vec![5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1]
    };
    let speeds: Vec<f64> = if s.quick {
        vec![100.0, 400.0, 1600.0]
    } else {
        (0..9).map(|i| 50.0 * 2f64.powf(i as f64 * 0.625)).collect()
    };
    println!("\n== Chapter 2: which (w1, zeta) put delta(0.4 s) in the gap for some mu ==");
    let points: Vec<(f64, f64)> = zetas
        .iter()
        .flat_map(|&z| speeds.iter().map(move |&w| (w, z)))
        .collect();
    let rows = parallel(points.len(), |i| {
        let (w, z) = points[i];
        let v = Chapter2Values {
            pinion_speed: w,
            ..*at
        }
        .with_damping_ratio(z);
        let run = || -> Result<(usize, f64, f64), Error> {
            let h = ch2::deterministic_step(&v)?;
            let (mut gap, mut change, mut center) = (0, 0.0f64, 0.0);
            for mu in MUS {
                let a = ch2::constant_load(&v, mu, h)?;
                let b = ch2::constant_load(&v, mu, h / 2.0)?;
                gap += usize::from(a.delta < values::chapter2_geometry()?.inputs().backlash);
                change = change.max((a.delta - b.delta).abs());
                if mu == 0.04 {
                    center = a.center;
                }
            }
            Ok((gap, change, center))
        };
        run().map_err(|e| e.to_string())
    })?;
    let mut csv =
        String::from("pinion_speed,damping_ratio,mu_in_gap,max_step_change_mm,center_s1\n");
    println!("  rows: zeta; columns: w1 (rad/s); cell: mu in the gap / 6, * if delta(0.4) moves > 1 um on halving the step");
    print!("  {:>8}", "zeta");
    for w in &speeds {
        print!(" {w:>7.0}");
    }
    println!();
    for (zi, z) in zetas.iter().enumerate() {
        print!("  {z:>8.0e}");
        for wi in 0..speeds.len() {
            let (gap, change, center) = rows[zi * speeds.len() + wi];
            let (w, _) = points[zi * speeds.len() + wi];
            csv.push_str(&format!("{w},{z},{gap},{},{}\n", change * MM, center * MM));
            let mark = if change > 1.0e-6 { "*" } else { " " };
            print!(" {:>6}{}", format!("{gap}/6"), mark);
        }
        println!();
    }
    out.write("ch2_regime_sweep.csv", &csv)?;
    Ok(())
}

/// The durations Figs. 2.6 and 2.14 print for the deterministic runs at μ = 0.04 (s): the
/// load of Eq. 2.19 settled by about 0.3 s, the constant load S1 by about 0.35 s.
const SETTLING_EQ_2_19: f64 = 0.3;
const SETTLING_S1: f64 = 0.35;

/// When δ of a deterministic run from rest at μ settles (s): into ±5 % of its mean over
/// [0.5, 0.7] s, sampled once per mesh period (as the chapter2 example measures it);
/// `None` when it has not settled by 0.7 s. Under S1 with `constant`, else Eq. 2.19.
fn ch2_settling(v: &Chapter2Values, mu: f64, constant: bool) -> Result<Option<f64>, Error> {
    use geardyn::analysis::{FinalLevel, Settling};
    use geardyn::studies::StroboscopicSettling;
    use geardyn::system::State;
    let h = ch2::deterministic_step(v)?;
    let spacing = 1.0e-4;
    let grid: Vec<f64> = (0..=7000).map(|i| i as f64 * spacing).collect();
    let rule = Settling::relative(0.05)?.with_final_level(FinalLevel::MeanAfter(0.5))?;
    let period = values::chapter2_geometry()?.mesh_angle() / v.pinion_speed;
    let strobe = StroboscopicSettling::from_period(rule, period, spacing)?;
    let rk4 = geardyn::integrate::Rk4::new(h)?;
    let states = if constant {
        let sys = values::chapter2_constant_load_with(v, mu)?;
        rk4.solve_to_grid(&sys, State::<2>::zeros(), &grid)?
    } else {
        let sys = values::chapter2_with(v, mu)?;
        rk4.solve_to_grid(&sys, State::<2>::zeros(), &grid)?
    };
    let delta: Vec<f64> = states.iter().map(|x| x[0]).collect();
    Ok(strobe.duration(&grid, &delta)?.duration())
}

/// The unit readings of Chapter 2 ([`UnitReading`]) against the deterministic numbers:
/// for each reading and roll-angle form, a grid over the mean stiffness (as the model
/// integrates it) and the contact damping ratio at the identified ω1 (which `T_m` pins),
/// scored by `Σ r²` over Table 2.4 (δ − b within 25 %, δ̇ within 10 mm/s), the S1 center
/// distance (20 %) and the settling times of Figs. 2.6 and 2.14 (a factor of 2 is one
/// unit; a run that has not settled by 0.7 s counts as settling at 1.4 s).
/// `UnitReading::MillimetreNewton` has the dynamics of `Millimetre` at a 1000 times
/// smaller stiffness and is reported beside it.
fn ch2_readings(s: &Settings, out: &mut Output) -> Result<(), Error> {
    println!(
        "
== Chapter 2: unit readings x roll angle x mean stiffness x damping ratio =="
    );
    let zetas: Vec<f64> = if s.quick {
        vec![0.01, 0.05, 0.1]
    } else {
        vec![
            0.003, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2,
        ]
    };
    // SI around the identified 9.28e8 N/m; mm around Wen–Yang's mean 6.6e8 N/m read in
    // N/mm (6.6e5 in the model)
    let si: Vec<f64> = vec![3.0e8, 5.0e8, 6.6e8, 9.28e8, 1.3e9, 2.0e9];
    let mm: Vec<f64> = vec![
        2.0e5, 3.0e5, 4.0e5, 5.0e5, 6.6e5, 8.5e5, 1.0e6, 1.2e6, 1.5e6, 2.0e6,
    ];
    let mut points = Vec::new();
    for (units, ks) in [(UnitReading::Si, &si), (UnitReading::Millimetre, &mm)] {
        for roll in [RollAngle::Literal, RollAngle::Wrapped] {
            for &k in ks.iter().step_by(if s.quick { 3 } else { 1 }) {
                for &z in &zetas {
                    let base = Chapter2Values {
                        units,
                        roll_angle: roll,
                        ..Chapter2Values::IDENTIFIED
                    };
                    points.push(ch2_values(&base, &[k, base.pinion_speed, z]));
                }
            }
        }
    }
    let thesis_db: Vec<f64> = TABLE_2_4_DELTA
        .iter()
        .map(|t| t.parse::<f64>().map(|d| d - 0.05))
        .collect::<Result<_, _>>()?;
    let thesis_dd: Vec<f64> = TABLE_2_4_DELTA_DOT
        .iter()
        .map(|t| t.parse::<f64>())
        .collect::<Result<_, _>>()?;
    let rows = parallel(points.len(), |i| {
        let v = &points[i];
        let run = || -> Result<(f64, usize, Vec<f64>), Error> {
            let h = ch2::deterministic_step(v)?;
            let (mut objective, mut within) = (0.0, 0);
            let mut cols = Vec::new();
            let mut center = 0.0;
            for (j, mu) in MUS.iter().enumerate() {
                let a = ch2::constant_load(v, *mu, h)?;
                let db = a.delta * MM - 0.05;
                let r = (db - thesis_db[j]) / (0.25 * thesis_db[j].abs());
                within += usize::from(r.abs() <= 1.0);
                let rv = (a.delta_dot * MM - thesis_dd[j]) / DELTA_DOT_DISCREPANCY;
                objective += r * r + rv * rv;
                cols.push(db);
                cols.push(a.delta_dot * MM);
                if *mu == 0.04 {
                    center = a.center * MM;
                }
            }
            let rc = (center / 0.34).ln() / CENTER_DISCREPANCY;
            let t26 = ch2_settling(v, 0.04, false)?.unwrap_or(1.4);
            let t214 = ch2_settling(v, 0.04, true)?.unwrap_or(1.4);
            let f = |t: f64, thesis: f64| (t / thesis).ln() / 2f64.ln();
            objective += rc * rc + f(t26, SETTLING_EQ_2_19).powi(2) + f(t214, SETTLING_S1).powi(2);
            cols.extend([center, t26, t214]);
            Ok((objective, within, cols))
        };
        run().map_err(|e| e.to_string())
    })?;
    let mut csv = String::from("reading,roll_angle,mean_stiffness_model,damping_ratio,objective,delta_minus_b_within_25pct");
    for mu in MUS {
        csv.push_str(&format!(",delta_minus_b_mm_mu{mu},delta_dot_mm_s_mu{mu}"));
    }
    csv.push_str(",center_s1,settling_eq_2_19_s,settling_s1_s\n");
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| rows[a].0.total_cmp(&rows[b].0));
    for (v, (objective, within, cols)) in points.iter().zip(&rows) {
        let k_model = v.contact_ratio - 1.0 + (2.0 - v.contact_ratio) * 9.0 / 16.0;
        csv.push_str(&format!(
            "{:?},{:?},{},{},{objective},{within}",
            v.units,
            v.roll_angle,
            k_model * v.model_stiffness().0,
            v.damping_ratio()?
        ));
        for c in cols {
            csv.push_str(&format!(",{c}"));
        }
        csv.push('\n');
    }
    out.write("ch2_reading_scan.csv", &csv)?;
    // the best few of each reading and roll angle, then scored on the stochastic numbers too
    let per_key = if s.quick { 1 } else { 3 };
    let paths: u64 = if s.quick { 50 } else { 200 };
    let key = |v: &Chapter2Values| format!("{:?}/{:?}", v.units, v.roll_angle);
    let mut keys: Vec<String> = Vec::new();
    for v in &points {
        if !keys.contains(&key(v)) {
            keys.push(key(v));
        }
    }
    let mut summary = String::from("reading,roll_angle,mean_stiffness_model,damping_ratio,deterministic_objective,stochastic_objective,stochastic_within,stochastic_rows\n");
    println!("  the best {per_key} of each reading and roll angle by the 15 deterministic targets, then {paths} paths per mu:");
    for k in &keys {
        for &i in order
            .iter()
            .filter(|&&i| key(&points[i]) == *k)
            .take(per_key)
        {
            let v = &points[i];
            let (objective, within, cols) = &rows[i];
            let table = ch2_stochastic_rows(v, paths, s.seed)?;
            let stochastic: f64 = table
                .rows()
                .iter()
                .filter_map(|r| r.residual())
                .map(|r| r * r)
                .sum();
            let inside = table
                .rows()
                .iter()
                .filter(|r| r.within() == Some(true))
                .count();
            let k_model = (v.contact_ratio - 1.0 + (2.0 - v.contact_ratio) * 9.0 / 16.0)
                * v.model_stiffness().0;
            println!(
                "\n    {k:<22} K = {k_model:.2e} N/m (model), zeta = {:.3}: deterministic sum r^2 = {objective:.1} (delta - b within 25 % for {within}/6, d_S1 = {:.3}, settling {:.3} s under Eq. 2.19, {:.3} s under S1); stochastic sum r^2 = {stochastic:.1}, {inside} of {} rows within",
                v.damping_ratio()?,
                cols[12],
                cols[13],
                cols[14],
                table.rows().len()
            );
            print!("{}", indent(&table.to_string()));
            summary.push_str(&format!(
                "{:?},{:?},{k_model},{},{objective},{stochastic},{inside},{}\n",
                v.units,
                v.roll_angle,
                v.damping_ratio()?,
                table.rows().len()
            ));
        }
    }
    out.write("ch2_reading_best.csv", &summary)?;
    ch2_pinion_speed_phase(s, out, &thesis_db)?;
    Ok(())
}

/// Table 2.4's snapshot against the pinion speed: `T_m = 0.0015 s` at its printed precision
/// (±0.5×10⁻⁴ s) admits ω1 from 121.5 to 129.9 rad/s, over which 0.4 s moves through five
/// mesh periods — so the phase of the snapshot is free. For the adopted values and the mm
/// candidate, how many of the six δ − b are within 25 % at each ω1 (every 0.05 rad/s).
fn ch2_pinion_speed_phase(s: &Settings, out: &mut Output, thesis_db: &[f64]) -> Result<(), Error> {
    let step: f64 = if s.quick { 0.5 } else { 0.05 };
    let n = ((129.8 - 121.6) / step).round() as usize;
    let speeds: Vec<f64> = (0..=n).map(|i| 121.6 + step * i as f64).collect();
    let mut csv = String::from("values,pinion_speed,delta_minus_b_within_25pct");
    for mu in MUS {
        csv.push_str(&format!(",delta_minus_b_um_mu{mu},delta_dot_mm_s_mu{mu}"));
    }
    csv.push('\n');
    println!(
        "\n  Table 2.4 against the pinion speed the printed T_m admits ({} speeds):",
        speeds.len()
    );
    for (name, base) in [
        ("identified", Chapter2Values::IDENTIFIED),
        ("mm-newton", Chapter2Values::MILLIMETRE_NEWTON),
    ] {
        let rows = parallel(speeds.len(), |i| {
            let v = Chapter2Values {
                pinion_speed: speeds[i],
                ..base
            };
            let run = || -> Result<(usize, Vec<f64>), Error> {
                let h = ch2::deterministic_step(&v)?;
                let mut within = 0;
                let mut cols = Vec::new();
                for (j, mu) in MUS.iter().enumerate() {
                    let a = ch2::constant_load(&v, *mu, h)?;
                    let db = a.delta * MM - 0.05;
                    within += usize::from(
                        ((db - thesis_db[j]) / (0.25 * thesis_db[j].abs())).abs() <= 1.0,
                    );
                    cols.push(db * 1.0e3);
                    cols.push(a.delta_dot * MM);
                }
                Ok((within, cols))
            };
            run().map_err(|e| e.to_string())
        })?;
        let mut counts = [0usize; 7];
        for (w, (within, cols)) in speeds.iter().zip(&rows) {
            counts[*within] += 1;
            csv.push_str(&format!("{name},{w},{within}"));
            for c in cols {
                csv.push_str(&format!(",{c}"));
            }
            csv.push('\n');
        }
        let most = counts.iter().rposition(|&c| c > 0).unwrap_or(0);
        println!("    {name:<11} at most {most} of 6 within; speeds with 0..6 within: {counts:?}");
    }
    out.write("ch2_reading_pinion_speed.csv", &csv)?;
    Ok(())
}

/// Section 2.5 at `v` with the chapter2 example's rows (`geardyn_thesis::chapter2::rows`): Table 2.5
/// on the share outside each interval, S1, S2 and S3 against our 10–90 % range, the 93 %
/// above S1; and the μ = 0.04 run they come from.
fn ch2_section_2_5(
    v: &Chapter2Values,
    paths: u64,
    seed: u64,
    step: f64,
) -> Result<(Comparison, ch2::DiffusionRun), Error> {
    use geardyn_thesis::chapter2::rows::{self as ch2_rows, Share};
    let share = |p: geardyn::analysis::Proportion| Share {
        percent: p.percent(),
        se: 100.0 * p.standard_error(),
    };
    let mut measured = Vec::new();
    let mut at_04 = None;
    for mu in MUS {
        let run = ch2::diffusion_run(v, mu, paths, seed, step, 2.0e-6)?;
        let [pd, pv, _] = run.proportions(100)?;
        measured.push((mu, share(pd), share(pv)));
        if mu == 0.04 {
            at_04 = Some(run);
        }
    }
    let run = at_04.ok_or("mu = 0.04 missing")?;
    let mut table = ch2_rows::table_2_5(&measured)?;
    let centers: Vec<f64> = run.center.iter().map(|c| c * MM).collect();
    table.extend(ch2_rows::center_distances(run.s1.center * MM, &centers)?);
    Ok((table, run))
}

/// Sections 2.4 and 2.5 at `v` with the chapter2 example's rows (`geardyn_thesis::chapter2::rows`).
fn ch2_stochastic_rows(v: &Chapter2Values, paths: u64, seed: u64) -> Result<Comparison, Error> {
    use geardyn_thesis::chapter2::rows::{self as ch2_rows, Moment, SECTION_2_4, SECTION_2_4_MUS};
    let step = ch2::stochastic_step(v, ch2::CENTER_WINDOW.1)?;
    let (mut table, _) = ch2_section_2_5(v, paths, seed, step)?;
    let step = ch2::stochastic_step(v, ch2::TIMES[1])?;
    let runs = SECTION_2_4_MUS
        .iter()
        .map(|&mu| ch2::noise_samples(v, mu, paths, seed, step))
        .collect::<Result<Vec<_>, _>>()?;
    let zero = Moment {
        mean: 0.0,
        mean_se: 0.0,
        std: 0.0,
        std_se: 0.0,
    };
    let mut ours = [[zero; 2]; 4];
    for (h, &(k, ti, _, _)) in SECTION_2_4.iter().enumerate() {
        for (j, run) in runs.iter().enumerate() {
            let x: Vec<f64> = run[ti].iter().map(|x| x[k] * MM).collect();
            let m = moments(&x);
            ours[h][j] = Moment {
                mean: m.mean(),
                mean_se: m.standard_error(),
                std: m.std(),
                std_se: m.std_standard_error(),
            };
        }
    }
    table.extend(ch2_rows::section_2_4(&ours)?);
    Ok(table)
}

fn indent(text: &str) -> String {
    text.lines().map(|l| format!("    {l}\n")).collect()
}

// ---------------------------------------------------------------------------------------
// Chapter 3
// ---------------------------------------------------------------------------------------

/// Model discrepancy allowed for Table 3.4 and Fig. 3.5: the acceptance band, 30 %.
const TABLE_3_4_DISCREPANCY: f64 = 0.3;
/// Tooth numbers consistent with Table 3.3's base radii and a standard module:
/// `m Z_p = 2 R_p / cos α0 = 72.4 mm` gives 18 (m = 4), 24 (3), 29 (2.5), 36 (2).
const CH3_TEETH: [u32; 4] = [18, 24, 29, 36];

fn ch3_targets() -> Result<Vec<Target>, Error> {
    let mut t = Vec::new();
    for (i, row) in ch3::TABLE_3_4.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t.push(
                Target::printed(
                    format!(
                        "Table 3.4 std delta (m), eta2 = {}, eta1 = {}",
                        ch3::ETAS[i],
                        ch3::ETAS[j]
                    ),
                    v,
                    Scale::Log,
                )?
                .with_discrepancy(Discrepancy::Relative(TABLE_3_4_DISCREPANCY))?,
            );
        }
    }
    for (l, v) in ch3::LAMBDAS.iter().zip(ch3::FIG_3_5) {
        t.push(
            Target::printed(
                format!("Fig. 3.5 std (m, read as delta), lambda1 = {l}"),
                v,
                Scale::Log,
            )?
            .with_discrepancy(Discrepancy::Relative(TABLE_3_4_DISCREPANCY))?,
        );
    }
    Ok(t)
}

/// Predictions of [`ch3_targets`]: std δ at 0.2 s in the nine cells of Table 3.4
/// (consistent stochastic speed) and for the five λ1 of Fig. 3.5 (deterministic speed,
/// load noise r2 = 2500), common random numbers in every cell.
fn ch3_predict(v: &Chapter3Values, paths: u64, seed: u64) -> Result<Vec<Estimate>, Error> {
    let cells: Vec<(usize, usize)> = (0..3).flat_map(|i| (0..3).map(move |j| (i, j))).collect();
    let n = cells.len() + ch3::LAMBDAS.len();
    parallel(n, |k| {
        let run = || -> Result<Estimate, Error> {
            let (count, m) = if k < cells.len() {
                let (i, j) = cells[k];
                let sys = values::chapter3_sensitivity_with(v, ch3::ETAS[j], ch3::ETAS[i])?;
                ch3::moments_at(&sys, sys.inner().rest_state(), ch3::T_PDF, paths, seed)?
            } else {
                let l = ch3::LAMBDAS[k - cells.len()];
                let sys =
                    values::chapter3_with(v, l)?.with_noise(values::chapter3_load_noise_with(v)?);
                ch3::moments_at(&sys, sys.inner().rest_state(), ch3::T_PDF, paths, seed)?
            };
            if count < 2 {
                return Err("fewer than two finite paths".into());
            }
            Ok(Estimate::new(m[0].std, m[0].std_se))
        };
        run().map_err(|e| e.to_string())
    })
}

fn chapter3(s: &Settings, out: &mut Output) -> Result<(), Error> {
    let paths: u64 = if s.quick { 100 } else { 300 };
    println!("\n== Chapter 3: Table 3.4 and Fig. 3.5 ({paths} paths per cell, SRA1 {:.0e} s, std at {} s) ==", ch3::DT, ch3::T_PDF);
    println!("  unknowns  damping ratio zeta of the delta mode, noise hold time h; discrete: tooth number, lever-arm form");
    let study_from = |z0: f64| -> Result<Identification, Error> {
        Ok(Identification::new(
            vec![
                Unknown::log("damping ratio", z0, 0.002, 0.8)?,
                Unknown::log("noise hold time (s)", 1.0e-4, 1.0e-8, 1.0e-2)?,
            ],
            ch3_targets()?,
        )?)
    };
    let study = study_from(0.05)?;
    let values = |teeth: u32, arm: LeverForm, u: &[f64]| Chapter3Values {
        pinion_teeth: teeth,
        lever_arm: arm,
        damping_ratio: u[0],
        noise_hold_time: u[1],
    };
    let model_for = |teeth: u32, arm: LeverForm| {
        move |u: &[f64]| {
            ch3_predict(&values(teeth, arm, u), paths, s.seed)
                .map_err(|e| model_failed("Chapter 3", e))
        }
    };
    // coarse scan of the discrete choices over the damping ratio, at h = 1e-4 s
    let zetas: Vec<f64> = if s.quick {
        vec![0.05]
    } else {
        vec![0.02, 0.05, 0.15]
    };
    let mut csv = String::from(
        "pinion_teeth,lever_arm,damping_ratio,noise_hold_time,objective,kappa1,kappa2\n",
    );
    let mut scan = Vec::new();
    println!(
        "  {:>6} {:>8} {:>8} {:>10} {:>8} {:>8}",
        "Z_p", "arm", "zeta", "sum r^2", "kappa1", "kappa2"
    );
    for teeth in CH3_TEETH {
        for arm in [LeverForm::Derived, LeverForm::Literal] {
            for &z in &zetas {
                let p = ch3_predict(&values(teeth, arm, &[z, 1.0e-4]), paths, s.seed)?;
                let f: f64 = study.residuals(&p)?.iter().map(|r| r * r).sum();
                let k = ch3_kappa(&p)?;
                println!(
                    "  {teeth:>6} {:>8} {:>8} {:>10.1} {:>8.3} {:>8.3}",
                    format!("{arm:?}"),
                    z,
                    f,
                    k.0,
                    k.1
                );
                csv.push_str(&format!(
                    "{teeth},{arm:?},{z},{},{f},{},{}\n",
                    1.0e-4, k.0, k.1
                ));
                scan.push((f, teeth, arm, z));
            }
        }
    }
    out.write("ch3_discrete_scan.csv", &csv)?;
    scan.sort_by(|a, b| a.0.total_cmp(&b.0));
    // fit (ζ, h) for the best two discrete choices
    let mut best: Option<(f64, u32, LeverForm, Vec<f64>)> = None;
    let mut tried = Vec::new();
    for &(_, teeth, arm, z) in &scan {
        if tried.contains(&(teeth, arm)) {
            continue;
        }
        tried.push((teeth, arm));
        if tried.len() > 2 {
            break;
        }
        let fit = study_from(z)?
            .with_options(FitOptions {
                max_evals: if s.quick { 20 } else { 60 },
                ..FitOptions::default()
            })?
            .fit(model_for(teeth, arm))?;
        println!(
            "\n  Z_p = {teeth}, {arm:?} lever arm: sum r^2 = {:.2} ({} evaluations)",
            fit.objective(),
            fit.evaluations()
        );
        print_unknowns(&fit);
        let mut table = fit.comparison(1.0)?;
        let ours: Vec<Estimate> = fit.residuals().iter().map(|r| r.ours).collect();
        let k = ch3_kappa(&ours)?;
        table.push(
            "kappa1 (Eq. 3.30, from the thesis's Table 3.4: 1.954)",
            1.954,
            k.0,
            0.0,
            Tolerance::Absolute(0.15),
        )?;
        table.push(
            "kappa2 (Eq. 3.31, from the thesis's Table 3.4: 1.080)",
            1.080,
            k.1,
            0.0,
            Tolerance::Absolute(0.15),
        )?;
        print!("{}", indent(&table.to_string()));
        out.write(
            &format!("ch3_fit_z{teeth}_{arm:?}_unknowns.csv").to_lowercase(),
            &fit.unknowns_csv(),
        )?;
        out.write(
            &format!("ch3_fit_z{teeth}_{arm:?}_residuals.csv").to_lowercase(),
            &table.to_csv(),
        )?;
        if best.as_ref().is_none_or(|b| fit.objective() < b.0) {
            best = Some((fit.objective(), teeth, arm, fit.values()));
        }
    }
    if let Some((_, teeth, arm, u)) = best {
        println!("\n  best: {:?}", values(teeth, arm, &u));
    }
    Ok(())
}

/// κ1, κ2 (Eqs. 3.30–3.31) of the first nine predictions, Table 3.4's cells by rows.
fn ch3_kappa(p: &[Estimate]) -> Result<(f64, f64), Error> {
    let table: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| p[3 * i + j].value).collect())
        .collect();
    let k = geardyn::analysis::increase_rates(&table)?;
    Ok((k.kappa1, k.kappa2))
}

// ---------------------------------------------------------------------------------------
// Chapter 4
// ---------------------------------------------------------------------------------------

/// Monte Carlo samples of the thesis's Eq. 4.60 study (`N_m` = 100, Table 4.2).
const CH4_SAMPLES: u64 = 100;

/// Chapter 4: the viscous damping ratio ζ is the one unknown (the pair is Chapter 2's).
/// Its targets are the Eq. 4.60 errors of the corrected method against a Monte Carlo
/// reference of the thesis's size (100 samples), averaged over independent references.
fn chapter4(s: &Settings, out: &mut Output) -> Result<(), Error> {
    let seeds: u64 = if s.quick { 2 } else { 4 };
    let dt = 2.5e-7;
    println!("\n== Chapter 4: the viscous damping ratio from Eq. 4.60 ({CH4_SAMPLES}-sample references x {seeds} seeds, SRA1 {dt:e} s) ==");
    let mut targets = Vec::new();
    // μ2, the mean velocity, oscillates about zero: its relative error (Eq. 4.60) is set by
    // its zero crossings and the Monte Carlo noise (hundreds of % at any damping), so it is
    // reported, not fitted.
    for (name, v) in ["mu1", "sigma1", "sigma2"]
        .iter()
        .zip(["9.2", "7.19", "5.28"])
    {
        targets.push(
            Target::printed(format!("Eq. 4.60 error of {name} (%)"), v, Scale::Log)?
                .with_discrepancy(Discrepancy::Relative(0.3))?,
        );
    }
    let study = Identification::new(
        vec![Unknown::log("damping ratio", 0.05, 1.0e-6, 0.5)?],
        targets,
    )?;
    let w = ch4::windows(&[])?;
    let test_grid = w.test_times();
    let train_grid = w.train_times();
    let all_test: Vec<usize> = (0..test_grid.len()).collect();
    let model = |u: &[f64]| -> geardyn::Result<Vec<Estimate>> {
        let run = || -> Result<(Vec<Estimate>, [f64; 3], f64), Error> {
            let v = Chapter4Values::IDENTIFIED.with_damping_ratio(u[0]);
            let sys = values::chapter4_with(&v)?
                .with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY)?);
            let base = ch4::gaussian(&sys, GaussianForm::Statistical, 1.0e-6, w.grid())?;
            let training = ch4::monte_carlo(&sys, CH4_SAMPLES, &train_grid, dt, s.seed ^ 0x5eed)?;
            let fit =
                ch4::fit_correction(&base, &w, &training, ch4::eta_period(sys.inner()), false)?;
            let corrected = ch4::corrected_moments(&fit.correction(), &base, w.test());
            let mut errors = vec![Vec::new(); 4];
            let mut level = [0.0; 3];
            for k in 0..seeds {
                let reference = ch4::monte_carlo(&sys, CH4_SAMPLES, &test_grid, dt, s.seed + k)?;
                let m = ch4::mc_moments(&reference, &all_test);
                for (e, v) in errors.iter_mut().zip(ch4::eq460(&corrected, &m)?) {
                    e.push(v);
                }
                let n = m[0].len() as f64;
                level[0] += m[0].iter().sum::<f64>() / n / seeds as f64;
                level[1] += m[2].iter().sum::<f64>() / n / seeds as f64;
                level[2] += m[0]
                    .iter()
                    .zip(&m[2])
                    .map(|(a, b)| a / (b / (CH4_SAMPLES as f64).sqrt()))
                    .sum::<f64>()
                    / n
                    / seeds as f64;
            }
            let est = errors
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != 1)
                .map(|(_, e)| {
                    let m = moments(e);
                    Estimate::new(m.mean(), m.standard_error())
                })
                .collect();
            let mu2 = moments(&errors[1]).mean();
            Ok((est, level, mu2))
        };
        let (est, level, mu2) = run().map_err(|e| model_failed("Chapter 4", e))?;
        println!("    zeta {:.1e}: errors (%) mu1 {:.2}, mu2 {:.0} (reported only), sigma1 {:.2}, sigma2 {:.2}; MC mean x {:.2e} m, std x {:.2e} m, mean/se {:.1}",
            u[0], est[0].value, mu2, est[1].value, est[2].value, level[0], level[1], level[2]);
        Ok(est)
    };
    let zetas: Vec<f64> = if s.quick {
        vec![1e-3, 1e-2, 1e-1]
    } else {
        vec![1e-3, 3e-3, 5e-3, 7e-3, 1e-2, 1.4e-2, 2e-2, 5e-2]
    };
    let profile = study.profile(&model, &[0.05], 0, &zetas, false)?;
    let mut csv = String::from("damping_ratio,objective\n");
    for p in &profile {
        csv.push_str(&format!("{},{}\n", p.value, p.objective));
    }
    let best = profile
        .iter()
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .ok_or("empty profile")?;
    println!(
        "  best zeta on the grid: {:.1e} (sum r^2 = {:.2})",
        best.value, best.objective
    );
    let fit = study.evaluate(&model, &[best.value])?;
    let table = fit.comparison(1.0)?;
    print!("{}", indent(&table.to_string()));
    out.write("ch4_damping_profile.csv", &csv)?;
    out.write("ch4_comparison.csv", &table.to_csv())?;
    Ok(())
}

/// The fitted unknowns with their one-standard-error intervals.
fn print_unknowns(fit: &geardyn::studies::identify::Fit) {
    for u in fit.unknowns() {
        match u.interval() {
            Some((lo, hi)) => println!(
                "    {:<24} {:.4e}  (1 se: {:.3e} .. {:.3e})",
                u.name(),
                u.value(),
                lo,
                hi
            ),
            None => println!("    {:<24} {:.4e}  (not determined)", u.name(), u.value()),
        }
    }
}
