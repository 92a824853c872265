//! The frequency response of the REF-1 pair over speed (`studies::SpeedSweep`): the mesh
//! frequency swept up and down, each point continued from the previous point's attractor,
//! then an ensemble of noisy paths per speed (started on the up sweep's attractor) and the
//! Gaussian estimate (statistical linearisation) beside it.
//!
//! The pair is REF-1 (`presets::ref1_at_mesh_frequency`) with its mesh period set by the speed and the
//! constant load `f0` (REF-1's slow load fluctuation at 100 rad/s is left out: it is not
//! commensurate with the mesh period, so the response would have no stroboscopic period).
//! It prints a table per speed and the wall-clock time of each part, and writes
//! `frequency_response.csv` and `frequency_response.svg` to the output folder.
//!
//!     cargo run --release --example frequency_response [-- --points N] [--paths N]
//!         [--seed S] [--threads T] [--from HZ] [--to HZ] [--horizon S] [--dt S]
//!         [--noisy-samples N] [--out DIR]
//!
//! `--help` lists the flags; `--out`, `--seed` and `--paths` mean the same in every example
//! (`examples/support/cli.rs`).

mod support;

use std::time::Instant;

use clap::Parser;
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{DormandPrinceOptions, Tolerances};
use geardyn::pi::{Gaussian, GaussianForm};
use geardyn::presets::{
    ref1_at_mesh_frequency, REF1_BACKLASH, REF1_DOUBLE_FRACTION, REF1_DT, REF1_F0, REF1_INTENSITY,
    REF1_K_DOUBLE, REF1_K_SINGLE,
};
use geardyn::studies::{NoisyOptions, SpeedSweep};
use geardyn::system::State;
use support::cli::Common;
use support::sweep_figure::{frequency_response_csv, frequency_response_figure};
use support::{Error, Output};

/// The frequency response of REF-1 over the mesh frequency, deterministic up and down and
/// with noise.
#[derive(Parser, Debug)]
#[command(name = "frequency_response")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Speeds (mesh frequencies) in the sweep
    #[arg(long, value_name = "N", default_value_t = 60, value_parser = clap::value_parser!(u64).range(2..100_000))]
    points: u64,
    /// Lowest mesh frequency (Hz)
    #[arg(long, value_name = "HZ", default_value_t = 1000.0, value_parser = support::cli::positive)]
    from: f64,
    /// Highest mesh frequency (Hz)
    #[arg(long, value_name = "HZ", default_value_t = 7000.0, value_parser = support::cli::positive)]
    to: f64,
    /// Time per speed of each noisy path (s); the window is its second half
    #[arg(long, value_name = "S", default_value_t = 0.1, value_parser = support::cli::positive)]
    horizon: f64,
    /// Largest SRA1 step (s)
    #[arg(long, value_name = "S", default_value_t = REF1_DT, value_parser = support::cli::positive)]
    dt: f64,
    /// Samples per mesh period of each noisy path's window (outputs of the ensembles)
    #[arg(long, value_name = "N", default_value_t = 8, value_parser = clap::value_parser!(u64).range(2..1000))]
    noisy_samples: u64,
    /// Worker threads [default: all cores]
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
}

fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("frequency_response: {e}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    if cli.to <= cli.from {
        return Err(format!("--to {} must exceed --from {}", cli.to, cli.from).into());
    }
    let paths = cli.common.paths_or(200, 1000);
    let seed = cli.common.seed_or(1);
    let n = cli.points as usize;
    let speeds: Vec<f64> = (0..n)
        .map(|i| cli.from + (cli.to - cli.from) * i as f64 / (n - 1) as f64)
        .collect();
    let sweep = SpeedSweep::new(&speeds)?
        .backlash(REF1_BACKLASH)?
        .samples_per_period(16)?;
    let options = DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-15)?);
    let k_mean =
        REF1_DOUBLE_FRACTION * REF1_K_DOUBLE + (1.0 - REF1_DOUBLE_FRACTION) * REF1_K_SINGLE;
    let rest = State::<2>::new(REF1_BACKLASH + REF1_F0 / k_mean, 0.0);

    let clock = Instant::now();
    let mut result = sweep.run_both(|f| ref1_at_mesh_frequency(f, 0.0), rest, options)?;
    let t_det = clock.elapsed().as_secs_f64();
    eprintln!("deterministic sweeps up and down: {t_det:.2} s");

    let mut noise = NoisyOptions::new(paths, cli.dt, cli.horizon, 0.5 * cli.horizon)?
        .seed(seed)
        .samples_per_period(cli.noisy_samples as usize)?;
    if let Some(t) = cli.threads {
        noise = noise.threads(t)?;
    }
    let starts = result.attractors();
    let clock = Instant::now();
    result.noisy = sweep.ensemble(
        |f| ref1_at_mesh_frequency(f, REF1_INTENSITY),
        Sra1,
        &noise,
        &starts,
    )?;
    let t_mc = clock.elapsed().as_secs_f64();
    eprintln!(
        "ensembles: {n} speeds × {paths} paths over {} s: {t_mc:.2} s",
        cli.horizon
    );
    let gaussian = Gaussian::new(cli.dt)?.with_form(GaussianForm::Statistical);
    let clock = Instant::now();
    result.gaussian = sweep.gaussian(
        |f| ref1_at_mesh_frequency(f, REF1_INTENSITY),
        &gaussian,
        &noise,
        &starts,
    )?;
    let t_g = clock.elapsed().as_secs_f64();
    eprintln!("Gaussian estimates: {t_g:.2} s");

    println!("| f_mesh (Hz) | up: DTE RMS (µm) | period | contact | down: DTE RMS (µm) | period | contact | noisy: DTE RMS (µm) | contact lost | Gaussian (µm) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let up = result.up.by_speed();
    let down = result.down.by_speed();
    let um = 1e6;
    let per = |p: Option<usize>| p.map_or("—".to_string(), |p| p.to_string());
    for (i, (u, d)) in up.iter().zip(&down).enumerate() {
        let z = &result.noisy[i];
        println!(
            "| {:.0} | {:.2} | {} | {:?} | {:.2} | {} | {:?} | {:.2} ± {:.2} | {:.0} % | {:.2} |",
            u.speed,
            u.stats.dte_rms * um,
            per(u.response_period),
            u.stats.contact,
            d.stats.dte_rms * um,
            per(d.response_period),
            d.stats.contact,
            z.dte_rms.mean * um,
            z.dte_rms.std * um,
            100.0 * z.contact_lost,
            result.gaussian[i].rms * um,
        );
    }
    let hysteresis = result.hysteresis(0.2)?;
    println!("hysteresis (up and down differ by > 20 %): {hysteresis:?} Hz");
    for (name, branch) in [("up", &result.up), ("down", &result.down)] {
        for j in branch.jumps(1.5)? {
            println!(
                "jump, sweep {name}: {:.0} → {:.0} Hz, RMS {:.2} → {:.2} µm",
                j.from,
                j.to,
                j.rms_before * um,
                j.rms_after * um
            );
        }
    }
    println!("wall clock: deterministic {t_det:.2} s, ensembles {t_mc:.2} s, Gaussian {t_g:.2} s");

    let mut out = Output::new(cli.common.out_dir("frequency_response"))?;
    frequency_response_csv(&mut out, &result, "frequency_response.csv")?;
    let svg = out.path("frequency_response.svg");
    frequency_response_figure(&result, "mesh frequency (Hz)", &svg)?;
    out.list();
    Ok(())
}
