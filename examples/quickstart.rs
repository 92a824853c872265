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
//! The thesis leaves some parameters out; ours are chosen in `docs/assumptions.md`
//! (`src/presets.rs`), so our numbers are not expected to match its numbers.
//!
//! The scheme is SRA1 with a fixed step that lands on every stiffness and friction switch.
//! Its deterministic part, `1 + z + z²/2` on a linear mode, amplifies an undamped
//! oscillation by about `(ω h)⁴ / 8` per step, i.e. at the growth rate `ω⁴ h³ / 8`. Here
//! the only damping is the weak contact damping (decay rate about 10 s⁻¹) and the stiffest
//! mesh has ω ≈ 5.6×10⁴ rad/s, so the step must be small: at h = 2 µs the artificial growth
//! cancels the damping and the spread of the response comes out 20–30 % too large, at 4 µs
//! and above paths blow up. The default h = 0.5 µs keeps the artificial rate near 1.5 % of
//! the damping; halving it changes no statistic beyond its Monte Carlo error. The
//! program prints this rate for the step it runs with.
//!
//! The histogram ranges are fixed before the main runs from a short pilot ensemble (the
//! first paths of the same seed).
//! CSV files and SVG figures go to the output folder (default
//! `target/geardyn-output/quickstart/`); every plotted series is also in a CSV. A
//! progress bar runs on standard error (plain progress lines when it is not a terminal).
//!
//!     cargo run --release --example quickstart [-- --paths N] [--seed S] [--dt DT] [--out DIR]

mod support;

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use support::ch2::{self, NoiseArgs, DEFAULT_DT};
use support::Error;

struct Args {
    paths: u64,
    seed: u64,
    dt: f64,
    out: PathBuf,
}

const USAGE: &str = "usage: quickstart [--paths N] [--seed S] [--dt DT] [--out DIR]";

fn parse() -> Result<Args, String> {
    let mut a = Args {
        paths: 1000,
        seed: 20_240_204,
        dt: DEFAULT_DT,
        out: PathBuf::from("target/geardyn-output/quickstart"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--paths" => a.paths = value()?.parse().map_err(|e| format!("--paths: {e}"))?,
            "--seed" => a.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--dt" => a.dt = value()?.parse().map_err(|e| format!("--dt: {e}"))?,
            "--out" => a.out = PathBuf::from(value()?),
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => return Err(format!("unknown flag {other}\n{USAGE}")),
        }
    }
    if a.paths < 2 {
        return Err("--paths must be at least 2".into());
    }
    Ok(a)
}

fn main() {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("quickstart: {e}");
            std::process::exit(2);
        }
    };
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
        dt: args.dt,
        out: args.out.clone(),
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
