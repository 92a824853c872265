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
//! The thesis leaves some parameters out; they are identified from its own numbers
//! (`cargo run --release --example calibrate`, `docs/assumptions.md`) and are the presets'
//! defaults; `--values by-eye` runs the earlier values read off its figures instead.
//! Every number is also written to `comparison.csv` beside the thesis's, with its
//! standard error, ratio and acceptance band — the rows and bands of
//! `geardyn_thesis::chapter2::rows` (std δ within 20 %, std δ̇ within a factor of 2, the
//! means within a tenth of the thesis's std), which `tests/trivial_models.rs` checks a
//! trivial model fails.
//!
//! The scheme is SRA1 with a fixed step that lands on every stiffness and friction switch,
//! by default `0.05/ω` at the stiffest contact mode reached by 0.7 s (the literal roll
//! angle of the identified values stiffens the pair over time); the program prints SRA1's
//! artificial growth rate `ω⁴ h³ / 8` beside the contact damping for the step it runs with.
//!
//! The histogram ranges are fixed before the main runs from a short pilot ensemble (the
//! first paths of the same seed).
//! CSV files and SVG figures go to the output folder (default
//! `target/geardyn-output/quickstart/`); every plotted series is also in a CSV. A
//! progress bar runs on standard error (plain progress lines when it is not a terminal).
//!
//!     cargo run --release --example quickstart [-- --paths N] [--seed S] [--dt DT] [--out DIR]
//!                                              [--full] [--values identified|by-eye|mm-newton]
//!
//! `--help` lists the flags; `--out`, `--seed`, `--paths` and `--full` mean the same in
//! every example (`examples/support/cli.rs`).

mod support;

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use geardyn_thesis::chapter2 as ch2;
use geardyn_thesis::values::Chapter2Values;
use support::cli::{Chapter2Choice, Common};
use support::noise_study::{self, NoiseArgs};
use support::Error;

/// The Chapter 2 white-noise study (Section 2.4): both friction coefficients, each a Monte
/// Carlo ensemble, beside the thesis's numbers.
#[derive(Parser, Debug)]
#[command(name = "quickstart")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// SRA1 step in s [default: 0.05/ω at the stiffest contact mode reached by 0.7 s]
    #[arg(long, value_name = "DT", value_parser = support::cli::positive)]
    dt: Option<f64>,
    /// The values the thesis omits
    #[arg(long, value_enum, default_value_t)]
    values: Chapter2Choice,
}

struct Args {
    paths: u64,
    seed: u64,
    dt: Option<f64>,
    out: PathBuf,
    values: Chapter2Values,
}

fn main() {
    let cli = Cli::parse();
    let args = Args {
        // paths per μ; --full: the 4000 of chapter2 --full
        paths: cli.common.paths_or(400, 4000),
        seed: cli.common.seed_or(20_240_204),
        dt: cli.dt,
        out: cli.common.out_dir("quickstart"),
        values: cli.values.values(),
    };
    if let Err(e) = run(&args) {
        eprintln!("quickstart: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), Error> {
    let t_all = Instant::now();
    let study = noise_study::white_noise_study(&NoiseArgs {
        program: "quickstart",
        paths: args.paths,
        seed: args.seed,
        dt: match args.dt {
            Some(d) => d,
            None => ch2::stochastic_step(&args.values, ch2::T_END)?,
        },
        out: args.out.clone(),
        values: args.values,
    })?;
    println!("wrote to {}:", args.out.display());
    for p in &study.written {
        println!("  {}", p.file_name().unwrap_or_default().to_string_lossy());
    }
    println!();
    println!("total {:.1} s", t_all.elapsed().as_secs_f64());
    std::io::stdout().flush()?;
    Ok(())
}
