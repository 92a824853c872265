//! Free vibration of the Table 2.1 gear pair (the spirit of Fig. 2.4 of the thesis).
//!
//! The two-degree-of-freedom friction model (Eqs. 2.1–2.2) with no external torque,
//! started with the teeth pressed together 20 µm beyond the backlash gap while the pinion
//! turns at its nominal speed. Prints a summary and writes `free_vibration.csv`
//! (t, θ1, θ2, δ, δ̇) to the output folder. The run itself is shared with the `chapter2`
//! example (`geardyn_thesis::chapter2::free_vibration`).
//!
//! ```text
//! cargo run --release --example free_vibration [-- --out DIR]
//! ```

mod support;

use std::fs;
use std::path::PathBuf;

use clap::Parser;
use geardyn_thesis::chapter2::{self as ch2, FREE_MU};
use support::cli::OutOnly;

const T_END: f64 = 0.02;
const SAMPLES: usize = 2001;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = output_dir();
    fs::create_dir_all(&out_dir)?;

    let run = ch2::free_vibration(
        &geardyn_thesis::values::Chapter2Values::IDENTIFIED,
        T_END,
        SAMPLES,
    )?;
    let path = out_dir.join("free_vibration.csv");
    fs::write(&path, ch2::free_vibration_csv(&run))?;

    let (dmin, dmax) = run
        .delta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &(d, _)| {
            (l.min(d), h.max(d))
        });
    let last = run.x.last().copied().unwrap_or_default();
    let last_delta = run.delta.last().map_or(run.delta0, |d| d.0);

    println!("geardyn: free vibration of the Table 2.1 pair (Eqs. 2.1-2.2)");
    println!("  friction coefficient      mu = {FREE_MU}");
    println!(
        "  backlash half-gap          b = {:.1} um",
        run.backlash * 1e6
    );
    println!(
        "  initial mesh deflection    delta(0) = {:.1} um",
        run.delta0 * 1e6
    );
    println!(
        "  pinion speed               {:.1} rad/s",
        geardyn_thesis::values::PINION_SPEED
    );
    println!(
        "  horizon                    {:.3} s, {} adaptive steps",
        T_END, run.steps
    );
    println!(
        "  contact-boundary crossings {} (delta = +/-b, located as events)",
        run.crossings
    );
    println!(
        "  delta range                [{:.2}, {:.2}] um",
        dmin * 1e6,
        dmax * 1e6
    );
    println!(
        "  at t = {:.3} s              theta1 = {:.4} rad, theta2 = {:.4} rad, delta = {:.2} um",
        T_END,
        last[0],
        last[2],
        last_delta * 1e6
    );
    println!("  wrote {}", path.display());
    Ok(())
}

/// Free vibration of the Table 2.1 gear pair (no random numbers: only `--out`).
#[derive(Parser, Debug)]
#[command(name = "free_vibration")]
struct Cli {
    #[command(flatten)]
    out: OutOnly,
}

fn output_dir() -> PathBuf {
    Cli::parse().out.out_dir("free_vibration")
}
