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
//! standard error, ratio and acceptance band.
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
//!                                              [--values identified|by-eye]

mod support;

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use geardyn::presets::Chapter2Values;
use support::ch2::{self, NoiseArgs};
use support::{Cli, Error};

struct Args {
    paths: u64,
    seed: u64,
    dt: Option<f64>,
    out: PathBuf,
    values: Chapter2Values,
}

const USAGE: &str =
    "usage: quickstart [--paths N] [--seed S] [--dt DT] [--out DIR] [--values identified|by-eye]

  --paths N      paths per mu (default 400)
  --seed S       master seed (default 20240204)
  --dt DT        SRA1 step in s (default 0.05/w at the stiffest contact mode)
  --out DIR      output folder (default target/geardyn-output/quickstart)
  --values V     the omitted values: identified (default) or by-eye";

fn main() {
    let cli = Cli::parse(
        USAGE,
        &["--paths", "--seed", "--dt", "--out", "--values"],
        &[],
    );
    let args = Args {
        paths: cli.get("--paths", 400),
        seed: cli.get("--seed", 20_240_204),
        dt: cli.opt("--dt"),
        out: PathBuf::from(cli.get("--out", "target/geardyn-output/quickstart".to_string())),
        values: support::ch2::values_flag(&cli),
    };
    cli.require(args.paths >= 2, "--paths must be at least 2");
    cli.require(args.dt.is_none_or(|d| d > 0.0), "--dt must be positive");
    if let Err(e) = run(&args) {
        eprintln!("quickstart: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), Error> {
    let t_all = Instant::now();
    let study = ch2::white_noise_study(&NoiseArgs {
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
