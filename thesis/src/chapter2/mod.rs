//! Chapter 2's protocols: the settings of the Section 2.4 white-noise study, the Section 2.3
//! free-vibration run (Fig. 2.4), and the Section 2.5 runs under the constant load S1
//! (Table 2.4, the S1 center distance) and under the diffusion load of Table 2.3
//! (Table 2.5, Figs. 2.19–2.20). The thesis's printed numbers and the rows that set ours
//! beside them are [`rows`].

use std::fmt::Write as _;

use geardyn::ensemble::{Ensemble, EnsembleConfig, NonFinitePolicy, SavePaths};
use geardyn::excitation::Constant;
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{
    Direction, DormandPrince, DormandPrinceOptions, EventFn, StepOutcome, Stepper as _, Tolerances,
};
use geardyn::mesh::{Backlash, ContactDamping};
use geardyn::system::{LoadInput, State, System, TwoDofFrictionPair};

use crate::values::{self, Chapter2Values};
use crate::Error;

pub mod rows;

use rows::{DELTA, DELTA_DOT};

// ---------------------------------------------------------------------------------------
// Section 2.4: the white-noise study's settings
// ---------------------------------------------------------------------------------------

/// The two friction coefficients of Section 2.4.2.
pub const MUS: [f64; 2] = rows::SECTION_2_4_MUS;
/// Output grid spacing (s).
pub const GRID_SPACING: f64 = 5.0e-3;
/// Horizon of the white-noise study (s).
pub const T_END: f64 = 0.7;
/// The two times of Figs. 2.9–2.12 (s).
pub const TIMES: [f64; 2] = rows::SECTION_2_4_TIMES;
/// Paths of the pilot run that fixes the histogram ranges.
pub const PILOT_PATHS: u64 = 64;
/// Histogram bins.
pub const BINS: usize = 50;
/// Half-width of the histogram ranges, in pilot standard deviations about the pilot mean.
pub const RANGE_SIGMAS: f64 = 5.0;
/// Paths per lockstep batch: small enough for a progress bar that moves.
pub const BATCH: usize = 64;

// ---------------------------------------------------------------------------------------
// Section 2.3: free vibration (Fig. 2.4)
// ---------------------------------------------------------------------------------------

/// Friction coefficient of the free-vibration run (the model of Ref. \[50\], Section 2.3).
pub const FREE_MU: f64 = 0.04;
/// Initial mesh deflection beyond the backlash gap (m).
pub const FREE_PRELOAD: f64 = 2.0e-5;

/// The free-vibration run of [`free_vibration`].
#[derive(Debug, Clone)]
pub struct FreeVibration {
    /// Output times (s).
    pub t: Vec<f64>,
    /// States `(θ1, θ̇1, θ2, θ̇2)` at the output times.
    pub x: Vec<State<4>>,
    /// δ (m) and δ̇ (m/s) at the output times.
    pub delta: Vec<(f64, f64)>,
    /// Adaptive steps taken.
    pub steps: usize,
    /// Contact-boundary crossings (δ = ±b) located as events.
    pub crossings: usize,
    /// Backlash half-gap (m).
    pub backlash: f64,
    /// Initial mesh deflection δ(0) (m).
    pub delta0: f64,
}

/// Free vibration of the Table 2.1 pair in the two-degree-of-freedom form (Eqs. 2.1–2.2)
/// with no external torque, μ = [`FREE_MU`], started with the teeth pressed together
/// [`FREE_PRELOAD`] beyond the backlash gap while the pinion turns at its nominal speed;
/// Dormand–Prince (rtol 1e-9, atol 1e-14) with the contact boundaries δ = ±b located as
/// events, sampled at `samples` equally spaced times on `[0, t_end]`.
pub fn free_vibration(
    values: &Chapter2Values,
    t_end: f64,
    samples: usize,
) -> Result<FreeVibration, Error> {
    let geometry = values::chapter2_geometry()?;
    let b = geometry.inputs().backlash;
    let pair = TwoDofFrictionPair::new(
        geometry,
        values::chapter2_stiffness_with(values)?,
        ContactDamping::new(values.contact_damping()?)?,
        values::chapter2_friction_with(values, FREE_MU)?,
        Backlash::new(b)?,
        Constant::new(0.0)?,
        Constant::new(0.0)?,
    );
    let (rb1, rb2) = (geometry.base_radius_pinion(), geometry.base_radius_gear());
    let delta0 = b + FREE_PRELOAD;
    let omega1 = values.pinion_speed;
    let x0 = State::<4>::new(0.0, omega1, -delta0 / rb2, omega1 * rb1 / rb2);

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
    let grid: Vec<f64> = (0..samples)
        .map(|i| t_end * i as f64 / (samples - 1).max(1) as f64)
        .collect();
    let mut stepper = DormandPrince::new(&pair, 0.0, x0, t_end, options)?
        .with_event(contact(b))
        .with_event(contact(-b));
    let (mut t, mut x) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let (mut next, mut steps, mut crossings) = (0, 0usize, 0usize);
    loop {
        let t_before = stepper.t();
        let outcome = stepper.step()?;
        steps += 1;
        while next < grid.len() && grid[next] <= stepper.t() && grid[next] >= t_before {
            t.push(grid[next]);
            x.push(stepper.dense(grid[next])?);
            next += 1;
        }
        match outcome {
            StepOutcome::Event { .. } => crossings += 1,
            StepOutcome::Finished => break,
            _ => {}
        }
    }
    let mut obs = [0.0; 3];
    let delta = t
        .iter()
        .zip(&x)
        .map(|(ti, xi)| {
            pair.observe(*ti, xi, &mut obs);
            (obs[0], obs[1])
        })
        .collect();
    Ok(FreeVibration {
        t,
        x,
        delta,
        steps,
        crossings,
        backlash: b,
        delta0,
    })
}

/// [`free_vibration`] as CSV text: `t_s,theta1_rad,theta2_rad,delta_m,delta_dot_m_per_s`.
pub fn free_vibration_csv(run: &FreeVibration) -> String {
    let mut csv = String::from("t_s,theta1_rad,theta2_rad,delta_m,delta_dot_m_per_s\n");
    for ((t, x), (d, v)) in run.t.iter().zip(&run.x).zip(&run.delta) {
        let _ = writeln!(csv, "{t:.9e},{:.12e},{:.12e},{d:.9e},{v:.9e}", x[0], x[2]);
    }
    csv
}

// ---------------------------------------------------------------------------------------
// Section 2.5 under the constant load S1: Table 2.4 and the S1 center distance
// ---------------------------------------------------------------------------------------

/// The center-distance window of Eq. 2.23 (s).
pub const CENTER_WINDOW: (f64, f64) = (0.35, 0.4);
/// Sample spacing on the center-distance window (s): extrema of samples this far apart
/// under-read those of a mode of period `T` by at most `1 − cos(π·spacing/T)` (0.5 % for
/// the stiffest identified mode, `T` ≈ 30 µs).
pub const CENTER_SPACING: f64 = 1.0e-6;

/// The RK4 step for the deterministic Chapter 2 runs: `0.1/ω` at the stiffest contact
/// mode (`ω = √(Q_max k_double)`), at most 5×10⁻⁷ s. The response at 0.4 s is the
/// periodic one, set by the last few mesh periods, so no phase error accumulates: δ and δ̇
/// at 0.4 s agree with `0.05/ω` to four digits at the identified values.
pub fn deterministic_step(values: &Chapter2Values) -> Result<f64, Error> {
    Ok((0.1 / stiffest_mode_of(values, CENTER_WINDOW.1)?).min(5.0e-7))
}

/// Highest natural frequency of the mesh in contact (rad/s), `√(Q K)` at the largest
/// friction factor over a mesh cycle for μ ≤ 0.05 and the double-tooth stiffness (up to
/// `t_end` for the literal roll angle, whose factor grows with time).
pub fn stiffest_mode_of(values: &Chapter2Values, t_end: f64) -> Result<f64, Error> {
    let geometry = values::chapter2_geometry()?;
    let friction = values::chapter2_friction_with(values, 0.05)?;
    let theta_max = match values.roll_angle {
        geardyn::mesh::RollAngle::Wrapped => geometry.mesh_angle(),
        geardyn::mesh::RollAngle::Literal => values.pinion_speed * t_end,
    };
    let q_max = friction
        .q_factor(theta_max * (1.0 - 1e-12))
        .max(friction.q_factor(0.0));
    Ok((q_max * values.model_stiffness().0).sqrt())
}

/// The response under the constant load S1 = Φ0 from rest: what Table 2.4 prints (δ and
/// δ̇ at 0.4 s) and the S1 center distance of Eq. 2.23 on [`CENTER_WINDOW`].
#[derive(Debug, Clone, Copy)]
pub struct ConstantLoad {
    /// δ(0.4 s) (m).
    pub delta: f64,
    /// δ̇(0.4 s) (m/s).
    pub delta_dot: f64,
    /// Center distance on the window (m/s^½).
    pub center: f64,
    /// Smallest δ on the window (m).
    pub delta_min: f64,
}

/// [`ConstantLoad`] at friction coefficient μ: RK4 with `step`, landing on every
/// stiffness and friction switch, sampled every [`CENTER_SPACING`] on the window.
pub fn constant_load(values: &Chapter2Values, mu: f64, step: f64) -> Result<ConstantLoad, Error> {
    let sys = values::chapter2_constant_load_with(values, mu)?;
    let n = ((CENTER_WINDOW.1 - CENTER_WINDOW.0) / CENTER_SPACING).round() as usize;
    let mut grid = vec![0.0];
    grid.extend((0..=n).map(|i| CENTER_WINDOW.0 + i as f64 * CENTER_SPACING));
    let states =
        geardyn::integrate::Rk4::new(step)?.solve_to_grid(&sys, State::<2>::zeros(), &grid)?;
    let window = geardyn::analysis::CenterDistance::new(
        DELTA,
        DELTA_DOT,
        geardyn::analysis::TimeWindow::new(CENTER_WINDOW.0, CENTER_WINDOW.1)?,
    );
    let center = window.of_samples(&grid, &states)?;
    let last = states.last().ok_or("empty run")?;
    let delta_min = states[1..]
        .iter()
        .map(|x| x[DELTA])
        .fold(f64::INFINITY, f64::min);
    Ok(ConstantLoad {
        delta: last[DELTA],
        delta_dot: last[DELTA_DOT],
        center,
        delta_min,
    })
}

// ---------------------------------------------------------------------------------------
// Section 2.5 under the diffusion load
// ---------------------------------------------------------------------------------------

/// One μ's diffusion-load ensemble, reduced to what Section 2.5 reports.
#[derive(Debug, Clone)]
pub struct DiffusionRun {
    /// Center distance of every path on [`CENTER_WINDOW`] (m/s^½).
    pub center: Vec<f64>,
    /// (δ, δ̇) of every path at the window's end, 0.4 s (m, m/s).
    pub end: Vec<(f64, f64)>,
    /// The constant-load reference S1.
    pub s1: ConstantLoad,
    /// Paths excluded as non-finite.
    pub excluded: u64,
}

/// Table 2.5's bounds on δ (m).
pub const SAFE_DELTA: (f64, f64) = (0.04e-3, 0.055e-3);
/// Table 2.5's bounds on δ̇ (m/s; the thesis's mm/s).
pub const SAFE_DELTA_DOT: (f64, f64) = (-16.0e-3, 16.0e-3);

impl DiffusionRun {
    /// Table 2.5's probabilities at 0.4 s (δ, δ̇ in their safety intervals) and the share
    /// of the first `first` paths whose center distance is above S1's.
    pub fn proportions(&self, first: usize) -> Result<[geardyn::analysis::Proportion; 3], Error> {
        use geardyn::analysis::{fraction_above, interval_probability};
        let d: Vec<f64> = self.end.iter().map(|e| e.0).collect();
        let v: Vec<f64> = self.end.iter().map(|e| e.1).collect();
        Ok([
            interval_probability(&d, SAFE_DELTA.0, SAFE_DELTA.1)?,
            interval_probability(&v, SAFE_DELTA_DOT.0, SAFE_DELTA_DOT.1)?,
            fraction_above(&self.center[..first.min(self.center.len())], self.s1.center)?,
        ])
    }
}

/// The SRA1 step of the stochastic Chapter 2 runs to `t_end`: `0.05/ω` at the stiffest
/// contact mode, at most 5×10⁻⁷ s (SRA1 is second order in the drift; `ω h` bounds its
/// phase error).
pub fn stochastic_step(values: &Chapter2Values, t_end: f64) -> Result<f64, Error> {
    Ok((0.05 / stiffest_mode_of(values, t_end)?).min(5.0e-7))
}

/// Section 2.5's ensemble at friction coefficient μ: `paths` paths of the diffusion load of
/// Table 2.3 from rest (seed `seed`, SRA1 at `step`), sampled every `spacing` on
/// [`CENTER_WINDOW`]; S1 by [`constant_load`].
pub fn diffusion_run(
    values: &Chapter2Values,
    mu: f64,
    paths: u64,
    seed: u64,
    step: f64,
    spacing: f64,
) -> Result<DiffusionRun, Error> {
    let system = values::chapter2_diffusion_with(values, mu)?;
    let n = ((CENTER_WINDOW.1 - CENTER_WINDOW.0) / spacing).round() as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|i| CENTER_WINDOW.0 + i as f64 * spacing)
        .collect();
    let config = EnsembleConfig::new(paths, 0.0, &grid, step)?
        .seed(seed)
        .batch_size(BATCH.min((paths as usize).div_ceil(2)))?
        .save(SavePaths::All)
        .non_finite(NonFinitePolicy::Exclude);
    let result = Ensemble::new(&system, Sra1, config)
        .initial_sampler(|rng| system.initial_state(0.0, 0.0, rng))
        .run()?;
    let window = geardyn::analysis::CenterDistance::new(
        DELTA,
        DELTA_DOT,
        geardyn::analysis::TimeWindow::new(CENTER_WINDOW.0, CENTER_WINDOW.1)?,
    );
    let center = window.of_saved(&grid, result.saved())?;
    let end = result
        .saved()
        .iter()
        .filter_map(|p| p.states.last().map(|x| (x[DELTA], x[DELTA_DOT])))
        .collect();
    Ok(DiffusionRun {
        center,
        end,
        s1: constant_load(values, mu, deterministic_step(values)?)?,
        excluded: result.stats().excluded(),
    })
}

/// Section 2.4's ensemble at friction coefficient μ under the white-noise load of `values`
/// (Eq. 2.19, `r = s² h`): the states of every path at the two times of [`TIMES`].
pub fn noise_samples(
    values: &Chapter2Values,
    mu: f64,
    paths: u64,
    seed: u64,
    step: f64,
) -> Result<[Vec<State<2>>; 2], Error> {
    let system =
        values::chapter2_with(values, mu)?.with_noise(values::chapter2_noise_with(values)?);
    let config = EnsembleConfig::new(paths, 0.0, &TIMES, step)?
        .seed(seed)
        .batch_size(BATCH.min((paths as usize).div_ceil(2)))?
        .save(SavePaths::All)
        .non_finite(NonFinitePolicy::Exclude);
    let result = Ensemble::new(&system, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()?;
    let at = |i: usize| result.saved().iter().map(|p| p.states[i]).collect();
    Ok([at(0), at(1)])
}
