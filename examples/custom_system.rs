//! A gear-pair model composed from parts, the way a downstream crate would write its own:
//! a Wen–Yang-type pair whose mesh stiffness is a user table and whose load has a
//! constant and two harmonics, plus a cubic hardening of the tooth contact that no ready
//! composition has. Integrated with RK4 landing on the table's switch points.
//!
//!     cargo run --release --example custom_system

use clap::Parser;
use geardyn::excitation::{FourierSeries, Harmonic, Signal};
use geardyn::integrate::Rk4;
use geardyn::mesh::{Backlash, Interpolation, MeshStiffness, TabulatedStiffness, ViscousDamping};
use geardyn::system::{earliest, State, System};

/// `ẍ + c ẋ + k(t) [g(x) + β g(x)³] = f(t)`, per unit mass.
#[derive(Debug)]
struct HardeningPair {
    stiffness: TabulatedStiffness,
    damping: ViscousDamping,
    backlash: Backlash,
    hardening: f64,
    load: FourierSeries,
}

/// What the drift needs from time alone, computed once per instant.
#[derive(Debug, Clone, Copy)]
struct Coeffs {
    k: f64,
    f: f64,
}

impl System<2> for HardeningPair {
    type Coeffs = Coeffs;
    const OBSERVABLES: &'static [&'static str] = &["x", "v", "mesh_force"];

    fn coeffs(&self, t: f64) -> Coeffs {
        Coeffs {
            k: self.stiffness.stiffness(t),
            f: self.load.value(t),
        }
    }

    fn drift(&self, _t: f64, c: &Coeffs, x: &State<2>, out: &mut State<2>) {
        let g = self.backlash.g(x[0]);
        out[0] = x[1];
        out[1] = c.f - self.damping.force(x[1]) - c.k * (g + self.hardening * g * g * g);
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        earliest(
            self.stiffness.next_switch(t),
            self.load.next_discontinuity(t),
        )
    }

    fn observe(&self, t: f64, x: &State<2>, out: &mut [f64]) {
        let g = self.backlash.g(x[0]);
        out[0] = x[0];
        out[1] = x[1];
        out[2] = self.stiffness.stiffness(t) * (g + self.hardening * g * g * g);
    }
}

/// A gear-pair model composed from parts; prints its response (no flags, writes nothing).
#[derive(clap::Parser, Debug)]
#[command(name = "custom_system")]
struct Cli {}

fn main() -> geardyn::Result<()> {
    // No flags: `--help` says so, anything else is refused.
    Cli::parse();
    let period = 4.0e-4;
    let stiffness = TabulatedStiffness::new(
        period,
        &[0.0, 1.0e-4, 2.4e-4, 3.0e-4],
        &[8.0e8, 7.6e8, 4.5e8, 4.8e8],
        Interpolation::Step,
    )?;
    let load = FourierSeries::cosine(
        3.0e4,
        &[
            Harmonic::new(2.0e3, 100.0, 0.0)?,
            Harmonic::new(5.0e2, 2.0 * std::f64::consts::PI / period, 0.3)?,
        ],
    )?;
    let pair = HardeningPair {
        stiffness,
        damping: ViscousDamping::new(2.0e3)?,
        backlash: Backlash::new(5.0e-5)?,
        hardening: 1.0e8,
        load,
    };

    let grid: Vec<f64> = (0..=50).map(|i| i as f64 * 1.0e-3).collect();
    let states = Rk4::new(1.0e-6)?.solve_to_grid(&pair, State::<2>::zeros(), &grid)?;
    let mut obs = [0.0; 3];
    println!(
        "{:>8} {:>14} {:>14} {:>14}",
        "t (ms)", "x (um)", "v (mm/s)", "F/m (m/s^2)"
    );
    for (t, x) in grid.iter().zip(&states).step_by(5) {
        pair.observe(*t, x, &mut obs);
        println!(
            "{:8.1} {:14.4} {:14.4} {:14.1}",
            t * 1e3,
            obs[0] * 1e6,
            obs[1] * 1e3,
            obs[2]
        );
    }
    Ok(())
}
