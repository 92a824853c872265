//! Free vibration of the Table 2.1 gear pair (the spirit of Fig. 2.4 of the thesis).
//!
//! The two-degree-of-freedom friction model (Eqs. 2.1–2.2) with no external torque,
//! started with the teeth pressed together 20 µm beyond the backlash gap while the pinion
//! turns at its nominal speed. Prints a summary and writes `free_vibration.csv`
//! (t, θ1, θ2, δ, δ̇) to the output folder.
//!
//! ```text
//! cargo run --release --example free_vibration [-- --out DIR]
//! ```

use std::fs;
use std::io::Write;
use std::path::PathBuf;

use geardyn::excitation::Constant;
use geardyn::integrate::{
    Direction, DormandPrince, DormandPrinceOptions, EventFn, StepOutcome, Tolerances,
};
use geardyn::mesh::{Backlash, ContactDamping};
use geardyn::presets;
use geardyn::system::{State, System, TwoDofFrictionPair};

const T_END: f64 = 0.02;
const SAMPLES: usize = 2001;
const MU: f64 = 0.04;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = output_dir();
    fs::create_dir_all(&out_dir)?;

    let geometry = presets::chapter2_geometry()?;
    let b = geometry.inputs().backlash;
    let pair = TwoDofFrictionPair::new(
        geometry,
        presets::chapter2_stiffness()?,
        ContactDamping::new(presets::CH2_CONTACT_DAMPING)?,
        presets::chapter2_friction(MU)?,
        Backlash::new(b)?,
        Constant::new(0.0)?,
        Constant::new(0.0)?,
    );
    let (rb1, rb2) = (geometry.base_radius_pinion(), geometry.base_radius_gear());
    let delta0 = b + 2.0e-5;
    let omega1 = presets::PINION_SPEED;
    let x0 = State::<4>::new(0.0, omega1, -delta0 / rb2, omega1 * rb1 / rb2);

    // Adaptive integration with the contact boundaries δ = ±b located as events.
    let options = DormandPrinceOptions {
        tolerances: Tolerances::new(1e-9, 1e-14)?,
        initial_step: None,
        max_step: 2.0e-5,
        max_steps: 10_000_000,
    };
    let contact = |level: f64| EventFn {
        f: move |_t: f64, x: &State<4>| rb1 * x[0] - rb2 * x[2] - level,
        direction: Direction::Either,
        terminal: false,
    };
    let grid: Vec<f64> = (0..SAMPLES)
        .map(|i| T_END * i as f64 / (SAMPLES - 1) as f64)
        .collect();
    let mut stepper = DormandPrince::new(&pair, 0.0, x0, T_END, options)?
        .with_event(contact(b))
        .with_event(contact(-b));
    let mut samples = Vec::with_capacity(SAMPLES);
    let (mut next, mut steps, mut crossings) = (0, 0usize, 0usize);
    loop {
        let t_before = stepper.t();
        let outcome = stepper.step()?;
        steps += 1;
        while next < grid.len() && grid[next] <= stepper.t() && grid[next] >= t_before {
            samples.push((grid[next], stepper.dense(grid[next])?));
            next += 1;
        }
        match outcome {
            StepOutcome::Event { .. } => crossings += 1,
            StepOutcome::Finished => break,
            _ => {}
        }
    }

    let path = out_dir.join("free_vibration.csv");
    let mut csv = fs::File::create(&path)?;
    writeln!(csv, "t_s,theta1_rad,theta2_rad,delta_m,delta_dot_m_per_s")?;
    let (mut dmin, mut dmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut obs = [0.0; 3];
    for (t, x) in &samples {
        pair.observe(*t, x, &mut obs);
        dmin = dmin.min(obs[0]);
        dmax = dmax.max(obs[0]);
        writeln!(
            csv,
            "{t:.9e},{:.12e},{:.12e},{:.9e},{:.9e}",
            x[0], x[2], obs[0], obs[1]
        )?;
    }
    let last = samples.last().map(|s| s.1).unwrap_or(x0);
    pair.observe(T_END, &last, &mut obs);

    println!("geardyn: free vibration of the Table 2.1 pair (Eqs. 2.1-2.2)");
    println!("  friction coefficient      mu = {MU}");
    println!("  backlash half-gap          b = {:.1} um", b * 1e6);
    println!(
        "  initial mesh deflection    delta(0) = {:.1} um",
        delta0 * 1e6
    );
    println!("  pinion speed               {:.1} rad/s", omega1);
    println!(
        "  horizon                    {:.3} s, {steps} adaptive steps",
        T_END
    );
    println!("  contact-boundary crossings {crossings} (delta = +/-b, located as events)");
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
        obs[0] * 1e6
    );
    println!("  wrote {}", path.display());
    Ok(())
}

fn output_dir() -> PathBuf {
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--out" {
            if let Some(dir) = args.next() {
                return PathBuf::from(dir);
            }
        }
    }
    PathBuf::from("target/geardyn-output/free_vibration")
}
