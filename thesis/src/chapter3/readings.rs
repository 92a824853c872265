//! Readings of the thesis's stochastic driving speed for Table 3.4 and κ1, κ2 (Eqs. 3.28–3.31):
//! the same nine cells (η1, η2 ∈ {0.5, 0.65, 0.8} %) with common random numbers (path `i`
//! draws from stream `i` of the seed in every cell), std δ at 0.2 s per cell, κ1 and κ2 with
//! a delete-a-group jackknife (path `i` in group `i mod 10`).
//!
//! - [`Reading::Literal`]: Eqs. 3.21–3.22 as printed on a fixed drive step Δt
//!   (`LiteralStochasticSpeed`: one `ξ1(t_i) ~ N(0, r1)` per step, `θp` gains `√r1 Δt` per
//!   step, `θ̈p` the two-point slope), the load noise held over the preset's hold time, SRA1
//!   at `min(Δt, dt)` landing on every drive step.
//! - [`Reading::Adaptive`]: the noises drawn once per *accepted* step of an adaptive
//!   Dormand–Prince 5(4) (the thesis solved with Matlab's adaptive Runge–Kutta), as
//!   [`adaptive_delta`] describes: Eq. 3.22's slope divides by the solver's own step, so the
//!   step size the response asks for feeds back into the forcing.
//!
//! It uses only the public stepper API (`DormandPrince::new`, `Stepper::step`, `Stepper::state_mut`) and the
//! public parts of `SpeedDrivenPair`.

use std::cell::Cell;
use std::time::Instant;

use geardyn::analysis::increase_rates;
use geardyn::ensemble::{path_rng, Ensemble, EnsembleConfig, Moments, SavePaths};
use geardyn::excitation::{
    DrivingSpeed, FourierSeries, LiteralStochasticSpeed, PinionDrive, PinionMotion, Signal,
    WhiteNoise,
};
use geardyn::integrate::sde::{SdeSolver, Sra1};
use geardyn::integrate::{DormandPrince, DormandPrinceOptions, Stepper, Tolerances};

use geardyn::studies::jackknife;
use geardyn::system::{LoadInput, SpeedDrivenPair, System};
use rand_distr::{Distribution, StandardNormal};

use super::{ETAS, T_PDF};
use crate::values::{self, Chapter3Values, CH3_MEAN_LOAD, CH3_MEAN_SPEED};
use crate::Error;

/// Jackknife groups (path `i` in group `i mod GROUPS`).
pub const GROUPS: usize = 10;

/// How the stochastic speed of Eq. 3.27 is discretised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading {
    /// The library's consistent form (`dθp = s dt + √(r1 h) dW1`), SRA1 at step `dt` (s).
    Consistent {
        /// SRA1 step (s).
        dt: f64,
    },
    /// Eqs. 3.21–3.22 on a fixed drive step Δt (s).
    Literal {
        /// Drive step Δt (s).
        step: f64,
    },
    /// Noise per accepted Dormand–Prince step, tolerances `rtol`, `atol`; `land` lands the
    /// steps on the stiffness switches (the library's default; Matlab's `ode45` does not).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Land the steps on the stiffness switches.
        land: bool,
    },
}

/// A reading and how `r1` enters it: `r1_as_std` takes `r1 = (η1 E θ̇p)²` as the standard
/// deviation of `ξ1` (a square root left out) instead of its variance (Eq. 3.28).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// The discretisation.
    pub reading: Reading,
    /// `r1` read as the standard deviation of `ξ1`.
    pub r1_as_std: bool,
}

impl Case {
    /// A label for tables.
    pub fn label(&self) -> String {
        let base = match self.reading {
            Reading::Consistent { dt } => format!("consistent, SRA1 {dt:e} s"),
            Reading::Literal { step } => format!("literal Eqs. 3.21–3.22, Δt = {step:e} s"),
            Reading::Adaptive { rtol, atol, land } => format!(
                "per accepted Dormand–Prince step, rtol {rtol:e}, atol {atol:e}{}",
                if land {
                    ", landing on the switches"
                } else {
                    ""
                }
            ),
        };
        if self.r1_as_std {
            format!("{base}; r1 as the std")
        } else {
            base
        }
    }
    /// The standard deviation of one sample of `ξ1` at level `eta1` (rad/s).
    pub fn speed_std(&self, eta1: f64) -> f64 {
        let root = eta1 * CH3_MEAN_SPEED;
        if self.r1_as_std {
            root * root
        } else {
            root
        }
    }
}

/// Table 3.4 under one reading: std δ(0.2 s) per cell (rows η2, columns η1) with its
/// fourth-moment error, κ1 and κ2 with jackknife errors, the mean accepted step (adaptive
/// readings; the drive step otherwise) and the wall time.
#[derive(Debug, Clone)]
pub struct ReadingTable {
    /// The reading.
    pub case: Case,
    /// Paths per cell.
    pub paths: u64,
    /// std δ(0.2 s) per cell (m), rows η2, columns η1.
    pub std: [[f64; 3]; 3],
    /// Fourth-moment standard errors of [`ReadingTable::std`] (m).
    pub std_se: [[f64; 3]; 3],
    /// κ1 and its jackknife standard error.
    pub kappa1: (f64, f64),
    /// κ2 and its jackknife standard error.
    pub kappa2: (f64, f64),
    /// Mean accepted step (adaptive readings) or the drive step (s).
    pub mean_step: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// The pinion drive of the adaptive reading: Eq. 3.24's speed plus `ξ1` held over the
/// current step, the angle of Eq. 3.21 summed over the steps (`Σ √r1 Δt_i = √r1 t`) and the
/// acceleration of Eq. 3.22 with the slope held over the step. The held values are set
/// between steps (interior mutability: the stepper borrows the system).
#[derive(Debug, Clone)]
pub struct StepHeldDrive {
    base: DrivingSpeed,
    sigma: f64,
    xi: Cell<f64>,
    slope: Cell<f64>,
    land: bool,
}

impl PinionDrive for StepHeldDrive {
    fn motion(&self, t: f64) -> PinionMotion {
        let m = self.base.motion(t);
        PinionMotion {
            angle: m.angle + self.sigma * t,
            speed: m.speed + self.xi.get(),
            acceleration: m.acceleration + self.slope.get(),
        }
    }
    fn angle(&self, t: f64) -> f64 {
        self.base.angle(t) + self.sigma * t
    }
    fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64> {
        if !self.land {
            // as Matlab's ode45: the step control alone meets the stiffness switches
            return None;
        }
        // θp = base + σ t increases (base speed ≥ 720 rad/s): bisection to adjacent floats
        let target = angle;
        let speed = self.base.min_speed() + self.sigma;
        if target <= self.angle(t) || speed <= 0.0 || !speed.is_finite() {
            return None;
        }
        let (mut lo, mut hi) = (t, t + (target - self.angle(t)) / speed);
        while self.angle(hi) < target {
            hi += hi - lo;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if !(mid > lo && mid < hi) {
                break;
            }
            if self.angle(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(hi)
    }
}

/// The load of the adaptive reading: Eq. 3.23's deterministic part plus `ξ2` held over the
/// current step.
#[derive(Debug, Clone)]
pub struct StepHeldLoad {
    base: FourierSeries,
    xi: Cell<f64>,
}

impl Signal for StepHeldLoad {
    fn value(&self, t: f64) -> f64 {
        self.base.value(t) + self.xi.get()
    }
}

/// δ at [`T_PDF`] of path `path` under the adaptive reading, and its accepted steps.
///
/// Per accepted step `[t_i, t_{i+1}]` of Dormand–Prince (the step the controller chose for
/// the response): `ξ1(t_i) ~ N(0, r1)` and `ξ2(t_i) ~ N(0, r2)` are drawn once and held over
/// the step (rejected trials keep them); `θ̇p` gains `ξ1(t_i)`, `θp` gains `√r1 Δt` per
/// step (Eq. 3.21), and `θ̈p` gains the slope `(ξ1(t_i) − ξ1(t_{i−1})) / (t_i − t_{i−1})`
/// of the last two sample points (Eq. 3.22, `ξ1(t_{−1}) = 0`, the first step's slope over
/// the proposed first step). The slope's size is `√(2 r1) / Δt`: the smaller the steps the
/// response needs, the larger the forcing — the step-size feedback. `r1 = (η1 E θ̇p)²`,
/// `r2 = (η2 E T)²` (Eqs. 3.28–3.29); `s1` is the standard deviation of `ξ1` (`√r1`). Steps up to 0.04 s (`ode45`'s default, a tenth of
/// the 0.4 s span); the stepper restarts its derivative after each change of the held
/// values (`Stepper::state_mut`).
pub fn adaptive_delta(
    values: &Chapter3Values,
    (s1, eta2): (f64, f64),
    (rtol, atol, land): (f64, f64, bool),
    seed: u64,
    path: u64,
) -> Result<(f64, usize), Error> {
    let det = values::chapter3_with(values, 1.0)?;
    let s2 = eta2 * CH3_MEAN_LOAD;
    let drive = StepHeldDrive {
        base: values::chapter3_speed(1.0)?,
        sigma: s1,
        xi: Cell::new(0.0),
        slope: Cell::new(0.0),
        land,
    };
    let load = StepHeldLoad {
        base: values::chapter3_load()?,
        xi: Cell::new(0.0),
    };
    let sys = SpeedDrivenPair::new(
        *det.geometry(),
        *det.mesh().stiffness(),
        det.mesh().damping(),
        det.mesh().backlash(),
        det.lever(),
        load,
        drive,
    );
    let x0 = sys.rest_state();
    let mut options = DormandPrinceOptions::new(Tolerances::new(rtol, atol)?);
    options.max_step = 0.1 * 0.4;
    let mut dp = DormandPrince::new(&sys, 0.0, x0, T_PDF, options)?;
    let mut rng = path_rng(seed, path);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let (mut xi_prev, mut dt_prev) = (0.0, dp.step_size());
    while !Stepper::is_finished(&dp) {
        let xi = s1 * normal();
        sys.speed().xi.set(xi);
        sys.speed().slope.set((xi - xi_prev) / dt_prev);
        sys.load().xi.set(s2 * normal());
        // the held values changed: the next step evaluates the derivative afresh
        let _ = Stepper::state_mut(&mut dp);
        Stepper::step(&mut dp)?;
        let (t0, t1) = dp.last_step();
        xi_prev = xi;
        dt_prev = t1 - t0;
    }
    let mut o = [0.0; 4];
    sys.observe(dp.t(), dp.state(), &mut o);
    Ok((o[0], dp.accepted_steps()))
}

/// δ at [`T_PDF`] of path `path` under the literal Eqs. 3.21–3.22 with drive step `step`
/// (`s1` the standard deviation of each step's sample, `√r1`), the load noise `r2 = (η2 E T)²` held over the
/// hold time of `values`, SRA1 at `min(step, dt)` landing on every drive step. The drive
/// draws first, then the solver, from the path's stream.
pub fn literal_delta(
    values: &Chapter3Values,
    (s1, eta2): (f64, f64),
    (step, dt): (f64, f64),
    seed: u64,
    path: u64,
) -> Result<f64, Error> {
    let mut rng = path_rng(seed, path);
    let per_step = WhiteNoise::from_intensity(s1 * s1)?;
    let drive = LiteralStochasticSpeed::generate(
        values::chapter3_speed(1.0)?,
        per_step,
        step,
        T_PDF,
        &mut rng,
    )?;
    let load =
        WhiteNoise::from_held_variance((eta2 * CH3_MEAN_LOAD).powi(2), values.noise_hold_time)?;
    let sys = values::chapter3_with(values, 1.0)?
        .with_noise(load)
        .map(|b| b.with_drive(drive));
    let x0 = sys.inner().rest_state();
    let xs =
        SdeSolver::new(Sra1, step.min(dt))?.solve_to_grid(&sys, x0, &[0.0, T_PDF], &mut rng)?;
    let mut o = [0.0; 4];
    sys.observe(T_PDF, &xs[1], &mut o);
    Ok(o[0])
}

/// `f(path)` for `paths` paths on the machine's threads, in path order.
fn parallel<T: Send>(
    paths: u64,
    f: &(dyn Fn(u64) -> Result<T, Error> + Sync),
) -> Result<Vec<T>, Error> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    let chunks: Vec<Result<Vec<T>, String>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                s.spawn(move || {
                    (0..paths)
                        .filter(|i| i % threads == k)
                        .map(|i| f(i).map_err(|e| e.to_string()))
                        .collect::<Result<Vec<T>, String>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("a worker panicked".into())))
            .collect()
    });
    let mut parts: Vec<std::vec::IntoIter<T>> = Vec::new();
    for c in chunks {
        parts.push(c?.into_iter());
    }
    let mut out = Vec::with_capacity(paths as usize);
    for i in 0..paths {
        let k = (i % threads) as usize;
        out.push(parts[k].next().ok_or("a worker returned too few paths")?);
    }
    Ok(out)
}

/// Sample standard deviation of `x` leaving out group `skip` (path `i` in group
/// `i mod GROUPS`).
fn std_without(x: &[f64], skip: Option<usize>) -> f64 {
    let mut m = Moments::default();
    for (i, &v) in x.iter().enumerate() {
        if Some(i % GROUPS) != skip {
            m.push(v);
        }
    }
    m.std()
}

/// The table, κ and their errors from the per-cell samples `[row η2][column η1][path]`.
pub fn summarise(
    case: Case,
    samples: &[Vec<Vec<f64>>],
    mean_step: f64,
    seconds: f64,
) -> Result<ReadingTable, Error> {
    let (mut std, mut std_se) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for i in 0..3 {
        for j in 0..3 {
            let mut m = Moments::default();
            for &v in &samples[i][j] {
                m.push(v);
            }
            std[i][j] = m.std();
            std_se[i][j] = m.std_standard_error();
        }
    }
    let paths = samples[0][0].len() as u64;
    let groups = GROUPS.min(paths as usize);
    let [k1, k2] = jackknife(groups, |skip| {
        let t: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| std_without(&samples[i][j], skip)).collect())
            .collect();
        let k = increase_rates(&t)?;
        Ok([k.kappa1, k.kappa2])
    })?;
    Ok(ReadingTable {
        case,
        paths,
        std,
        std_se,
        kappa1: (k1.estimate, k1.standard_error),
        kappa2: (k2.estimate, k2.standard_error),
        mean_step,
        seconds,
    })
}

/// Table 3.4 under `case`, `paths` paths per cell, seed `seed` in every cell; `dt` is
/// the SRA1 step of the literal reading.
pub fn run_reading(
    values: &Chapter3Values,
    case: Case,
    paths: u64,
    dt: f64,
    seed: u64,
) -> Result<ReadingTable, Error> {
    let start = Instant::now();
    let mut samples = vec![vec![Vec::new(); 3]; 3];
    let (mut steps, mut runs) = (0usize, 0usize);
    for (i, &e2) in ETAS.iter().enumerate() {
        for (j, &e1) in ETAS.iter().enumerate() {
            let s1 = case.speed_std(e1);
            match case.reading {
                Reading::Consistent { dt } => {
                    // the preset's η1 gives √r1 = η1 E θ̇p: the level whose √r1 is s1
                    let sys = values::chapter3_sensitivity_with(values, s1 / CH3_MEAN_SPEED, e2)?;
                    let x0 = sys.inner().rest_state();
                    let config = EnsembleConfig::new(paths, 0.0, &[0.5 * T_PDF, T_PDF], dt)?
                        .seed(seed)
                        .save(SavePaths::All);
                    let r = Ensemble::new(&sys, Sra1, config).initial_state(x0).run()?;
                    let mut o = [0.0; 4];
                    samples[i][j] = r
                        .saved()
                        .iter()
                        .map(|p| {
                            sys.observe(T_PDF, &p.states[1], &mut o);
                            o[0]
                        })
                        .collect();
                }
                Reading::Literal { step } => {
                    samples[i][j] = parallel(paths, &|p| {
                        literal_delta(values, (s1, e2), (step, dt), seed, p)
                    })?;
                }
                Reading::Adaptive { rtol, atol, land } => {
                    let r = parallel(paths, &|p| {
                        adaptive_delta(values, (s1, e2), (rtol, atol, land), seed, p)
                    })?;
                    steps += r.iter().map(|x| x.1).sum::<usize>();
                    runs += r.len();
                    samples[i][j] = r.into_iter().map(|x| x.0).collect();
                }
            }
        }
    }
    let mean_step = match case.reading {
        Reading::Consistent { dt } => dt,
        Reading::Literal { step } => step,
        Reading::Adaptive { .. } => T_PDF * runs as f64 / steps.max(1) as f64,
    };
    summarise(case, &samples, mean_step, start.elapsed().as_secs_f64())
}
