//! Frequency response over speed: a sweep of the mesh frequency, up and down, each point
//! continued from the previous point's attractor, deterministic (one periodic or
//! non-periodic response per speed) and stochastic (an ensemble per speed, with the
//! Gaussian estimate beside it).

mod noisy;
mod points;

pub use noisy::NoisyOptions;
use noisy::PathWindows;
pub use points::{
    Branch, Contact, GaussianRms, Jump, NoisyPoint, ResponsePoint, Spread, WindowStats,
};

use nalgebra::Matrix2;

use crate::analysis::Stroboscopic;
use crate::check;
use crate::ensemble::{Ensemble, EnsembleConfig, Moments};
use crate::error::{ConfigError, Error, Result};
use crate::integrate::sde::SdeScheme;
use crate::integrate::DormandPrinceOptions;
use crate::pi::Gaussian;
use crate::system::{Linearise, State, StochasticSystem, System};

/// The largest number of speeds of one sweep.
pub const MAX_SPEEDS: usize = 1 << 16;

/// The direction of a deterministic sweep: the order in which the speeds are visited,
/// each point continued from the attractor of the one visited before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepDirection {
    /// Increasing speed.
    Up,
    /// Decreasing speed.
    Down,
}

/// A speed (mesh-frequency) sweep: the speeds, which observables are the dynamic
/// transmission error and the mesh force, the backlash half-gap, and how each point's
/// response is measured.
///
/// At each speed `s` the caller's closure builds the system and its forcing period `T(s)`
/// (the stroboscopic period: the mesh period, or a common period of all the forcing).
/// [`SpeedSweep::run`] integrates it by Dormand–Prince from the previous point's attractor
/// (the state at phase 0 after the previous window; the first point from `x0`) through
/// `settle` periods of transient, then samples `m = samples_per_period` points per period
/// over `window` periods by the dense output (an
/// [`analysis::Stroboscopic`](crate::analysis::Stroboscopic) section at `T / m`, at the
/// midpoints `(j + ½) T/m`, so that no sample falls on a stiffness switch at phase 0, where
/// the mesh force has two values). The window gives the [`WindowStats`]; every `m`-th
/// sample is the stroboscopic section (at phase `T/(2m)`), whose period is the smallest
/// `p ≤ max_period` with `|x_{k+p} − x_k|_i ≤ tol · range_i` for every section point `k`
/// and component `i` (`range_i` the peak-to-peak of component `i` over the window).
///
/// Defaults: 200 settle periods, 40 window periods, 32 samples per period, periods up to
/// 8, tolerance `1e-5`, backlash 0.
///
/// # Example
///
/// A linear oscillator `ẍ + c ẋ + ω₀² x = cos Ωt`, swept in `Ω`: the RMS is
/// `1/(√2 |ω₀² − Ω² + i c Ω|)`.
///
/// ```
/// use geardyn::integrate::{DormandPrinceOptions, Tolerances};
/// use geardyn::studies::{SpeedSweep, SweepDirection};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Forced { w: f64 }
/// impl System<2> for Forced {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v", "force"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = (self.w * t).cos() - 0.2 * x[1] - 4.0 * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
///         out[0] = x[0];
///         out[1] = x[1];
///         out[2] = 4.0 * x[0] + 0.2 * x[1] + 1.0;
///     }
/// }
///
/// let sweep = SpeedSweep::new(&[1.0, 1.5, 2.5])?
///     .observables("x", "force")
///     .settle(60)?;
/// let options = DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-12)?);
/// let up = sweep.run(SweepDirection::Up, |w| Ok((Forced { w }, std::f64::consts::TAU / w)), State::<2>::zeros(), options)?;
/// for p in &up.points {
///     let w = p.speed;
///     let exact = 1.0 / (2.0f64.sqrt() * ((4.0 - w * w).powi(2) + (0.2 * w).powi(2)).sqrt());
///     assert!((p.stats.dte_rms - exact).abs() < 1e-6 * exact);
///     assert_eq!(p.response_period, Some(1));
/// }
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSweep {
    speeds: Vec<f64>,
    dte: String,
    force: String,
    backlash: f64,
    settle: usize,
    window: usize,
    samples: usize,
    max_period: usize,
    tolerance: f64,
}

impl SpeedSweep {
    /// A sweep over `speeds` (at least one, finite, strictly increasing, at most
    /// [`MAX_SPEEDS`]); the DTE is the observable `delta`, the mesh force `contact_force`
    /// (the gear models' names, [`crate::system::GEAR_OBSERVABLES`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] / [`ConfigError::NotFinite`] / [`ConfigError::NotIncreasing`]
    /// (`speeds`), [`ConfigError::TooLarge`] (`speeds`).
    pub fn new(speeds: &[f64]) -> Result<Self> {
        check::size("speeds", speeds.len(), MAX_SPEEDS)?;
        check::times("speeds", speeds)?;
        Ok(Self {
            speeds: speeds.to_vec(),
            dte: "delta".into(),
            force: "contact_force".into(),
            backlash: 0.0,
            settle: 200,
            window: 40,
            samples: 32,
            max_period: 8,
            tolerance: 1e-5,
        })
    }
    /// The observables (by name) that are the DTE and the mesh force.
    pub fn observables(self, dte: &str, force: &str) -> Self {
        Self {
            dte: dte.into(),
            force: force.into(),
            ..self
        }
    }
    /// The backlash half-gap `b ≥ 0` the contact is judged against.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`backlash`).
    pub fn backlash(self, b: f64) -> Result<Self> {
        check::non_negative("backlash", b)?;
        Ok(Self {
            backlash: b,
            ..self
        })
    }
    /// Forcing periods of transient before each window (deterministic sweeps).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooLarge`] if the samples of the transient and the window overflow.
    pub fn settle(self, periods: usize) -> Result<Self> {
        self.check_samples(periods, self.window, self.samples)?;
        Ok(Self {
            settle: periods,
            ..self
        })
    }
    /// Forcing periods in each window (`≥ 2 · max_period`; deterministic sweeps).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`window`) below `2 · max_period`, [`ConfigError::TooLarge`]
    /// if the samples exceed [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES).
    pub fn window(self, periods: usize) -> Result<Self> {
        self.check_window(periods, self.max_period)?;
        self.check_samples(self.settle, periods, self.samples)?;
        Ok(Self {
            window: periods,
            ..self
        })
    }
    /// Samples per forcing period (`≥ 2`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`samples_per_period`), [`ConfigError::TooLarge`].
    pub fn samples_per_period(self, samples: usize) -> Result<Self> {
        check::at_least("samples_per_period", samples, 2)?;
        self.check_samples(self.settle, self.window, samples)?;
        Ok(Self { samples, ..self })
    }
    /// The largest response period sought, in forcing periods (`≥ 1`, the window at least
    /// twice as long).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`max_period`, `window`).
    pub fn max_period(self, periods: usize) -> Result<Self> {
        if periods == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "max_period",
                value: 0,
                min: 1,
            }));
        }
        self.check_window(self.window, periods)?;
        Ok(Self {
            max_period: periods,
            ..self
        })
    }
    /// The relative tolerance of the period detection (`> 0`, below 1).
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`] (`period_tolerance`).
    pub fn period_tolerance(self, tol: f64) -> Result<Self> {
        check::open_range("period_tolerance", tol, 0.0, 1.0, "(0, 1)")?;
        Ok(Self {
            tolerance: tol,
            ..self
        })
    }
    /// The speeds, increasing.
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }
    /// The backlash half-gap.
    pub fn half_gap(&self) -> f64 {
        self.backlash
    }

    fn check_window(&self, window: usize, max_period: usize) -> Result<()> {
        let min = max_period.saturating_mul(2);
        check::at_least("window", window, min)?;
        Ok(())
    }
    fn check_samples(&self, settle: usize, window: usize, samples: usize) -> Result<()> {
        check::product(
            "window samples",
            &[window, samples],
            crate::limits::MAX_SAMPLES,
        )?;
        check::product(
            "settle samples",
            &[settle.saturating_add(window), samples],
            usize::MAX / 2,
        )?;
        Ok(())
    }

    /// The observable indices of the DTE and the mesh force among `names`.
    fn indices(&self, names: &[&str]) -> Result<(usize, usize)> {
        let find = |name: &str| {
            names.iter().position(|n| *n == name).ok_or_else(|| {
                Error::Config(ConfigError::UnknownName {
                    what: "observable",
                    name: name.to_string(),
                })
            })
        };
        Ok((find(&self.dte)?, find(&self.force)?))
    }

    /// The speeds in the order of `direction`, with their indices.
    fn order(&self, direction: SweepDirection) -> Vec<(usize, f64)> {
        let mut v: Vec<_> = self.speeds.iter().copied().enumerate().collect();
        if direction == SweepDirection::Down {
            v.reverse();
        }
        v
    }

    /// One deterministic sweep in `direction`: `build(speed)` gives the system and its
    /// forcing period; the first point starts from `x0` at `t = 0`, each next one from
    /// the previous point's [`ResponsePoint::attractor`] at `t = 0` (phase 0 of its
    /// forcing).
    ///
    /// # Errors
    ///
    /// [`ConfigError::UnknownName`] (`observable`) for a DTE or force name the system does
    /// not have, [`ConfigError::NotFinite`] / [`ConfigError::NotPositive`] (`period`) for a
    /// bad period, any error of `build` and of [`Stroboscopic::section`] (the step budget
    /// of `options` bounds each point).
    pub fn run<S, F, const N: usize>(
        &self,
        direction: SweepDirection,
        build: F,
        x0: State<N>,
        options: DormandPrinceOptions,
    ) -> Result<Branch<N>>
    where
        S: System<N>,
        F: Fn(f64) -> Result<(S, f64)>,
    {
        let (dte, force) = self.indices(S::OBSERVABLES)?;
        let m = self.samples;
        let n_obs = S::OBSERVABLES.len();
        let mut start = x0;
        let mut points = Vec::with_capacity(self.speeds.len());
        let mut obs = vec![0.0; n_obs];
        for (_, speed) in self.order(direction) {
            let (system, period) = build(speed)?;
            check::positive("period", period)?;
            // samples at the midpoints (j + ½) T/m: none on a switch at phase 0, where an
            // observable of a jumping coefficient (the mesh force) has two values
            let spacing = period / m as f64;
            let strobe = Stroboscopic::new(spacing, self.window * m)?
                .with_phase(0.5 * spacing)?
                .skip(self.settle * m);
            let section = strobe.section(&system, 0.0, start, options)?;
            let (mut xs, mut fs) = (Vec::with_capacity(section.len()), Vec::new());
            fs.reserve(section.len());
            for (t, x) in section.times.iter().zip(&section.states) {
                system.observe(*t, x, &mut obs);
                xs.push(obs[dte]);
                fs.push(obs[force]);
            }
            let stats =
                WindowStats::of(|| xs.iter().copied(), || fs.iter().copied(), self.backlash);
            let strobes: Vec<State<N>> = section.states.iter().step_by(m).copied().collect();
            let response_period = self.detect_period(&strobes, &section.states);
            // the last half sample to the end of the window (phase 0)
            let (t_last, x_last) = match (section.times.last(), section.states.last()) {
                (Some(t), Some(x)) => (*t, *x),
                _ => (0.0, start),
            };
            let end = Stroboscopic::new(0.5 * spacing, 1)?.skip(1);
            let attractor = end
                .section(&system, t_last, x_last, options)?
                .states
                .last()
                .copied()
                .unwrap_or(x_last);
            start = attractor;
            points.push(ResponsePoint {
                speed,
                period,
                stats,
                response_period,
                attractor,
            });
        }
        Ok(Branch { direction, points })
    }

    /// The up and the down sweep ([`SpeedSweep::run`]), the down sweep started from the
    /// attractor at the end of the up sweep.
    ///
    /// # Errors
    ///
    /// Those of [`SpeedSweep::run`].
    pub fn run_both<S, F, const N: usize>(
        &self,
        build: F,
        x0: State<N>,
        options: DormandPrinceOptions,
    ) -> Result<FrequencyResponse<N>>
    where
        S: System<N>,
        F: Fn(f64) -> Result<(S, f64)>,
    {
        let up = self.run(SweepDirection::Up, &build, x0, options)?;
        let top = up.points.last().map_or(x0, |p| p.attractor);
        let down = self.run(SweepDirection::Down, &build, top, options)?;
        Ok(FrequencyResponse {
            up,
            down,
            noisy: Vec::new(),
            gaussian: Vec::new(),
        })
    }

    /// The smallest `p ≤ max_period` for which the section repeats after `p` periods.
    fn detect_period<const N: usize>(
        &self,
        section: &[State<N>],
        window: &[State<N>],
    ) -> Option<usize> {
        let mut range = [0.0f64; N];
        for (i, r) in range.iter_mut().enumerate() {
            let (lo, hi) = window
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x[i]), hi.max(x[i]))
                });
            *r = self.tolerance * (hi - lo).max(f64::MIN_POSITIVE);
        }
        (1..=self.max_period).find(|&p| {
            section
                .windows(p + 1)
                .all(|w| (0..N).all(|i| (w[p][i] - w[0][i]).abs() <= range[i]))
        })
    }

    /// The window sample times of an ensemble at period `period`: whole periods from
    /// `⌈settle/T⌉ T` to the horizon, `samples_per_period` per period, and the step.
    /// `starts` of [`SpeedSweep::ensemble`] and [`SpeedSweep::gaussian`] holds one state
    /// (for every speed) or one per speed.
    fn check_starts(&self, starts: usize) -> Result<()> {
        if starts != 1 && starts != self.speeds.len() {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "starts",
                got: starts,
                expected: self.speeds.len(),
            }));
        }
        Ok(())
    }

    fn noisy_grid(&self, period: f64, noise: &NoisyOptions) -> Result<(Vec<f64>, f64)> {
        check::positive("period", period)?;
        let first = (noise.settle / period).ceil();
        let periods = ((noise.horizon / period) * (1.0 + 1e-12)).floor() - first;
        if !(periods >= 1.0) {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step: period,
                horizon: noise.horizon - noise.settle,
                what: "the window (horizon − settle) of the noisy sweep",
            }));
        }
        let m = noise.samples.unwrap_or(self.samples);
        let count = check::sample_count("noisy window samples", periods * m as f64)?;
        check::size(
            "noisy window samples",
            count,
            crate::limits::MAX_STATISTICS / 2,
        )?;
        let spacing = period / m as f64;
        let t0 = first * period;
        let grid = (0..count)
            .map(|j| t0 + (j as f64 + 0.5) * spacing)
            .collect();
        // an even number of steps per spacing: the steps land on the midpoint samples
        let sub = 2.0 * (0.5 * spacing / noise.max_step).ceil().max(1.0);
        Ok((grid, spacing / sub))
    }

    /// An ensemble per speed ([`NoisyOptions`]), each path's [`WindowStats`] reduced as it
    /// finishes (no saved paths). Every path of speed `k` starts at `starts[k]` (or
    /// `starts[0]` for every speed when one state is given), e.g. the attractors of a
    /// deterministic sweep ([`FrequencyResponse::attractors`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`] (`starts`) unless it holds one state or one per
    /// speed, [`ConfigError::UnknownName`] (`observable`), [`ConfigError::StepLargerThanHorizon`]
    /// if the window holds no whole period, [`ConfigError::TooLarge`] (`noisy window
    /// samples`), any error of `build` and of [`Ensemble::run_with`].
    pub fn ensemble<S, Sch, F, const N: usize, const M: usize>(
        &self,
        build: F,
        scheme: Sch,
        noise: &NoisyOptions,
        starts: &[State<N>],
    ) -> Result<Vec<NoisyPoint>>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
        F: Fn(f64) -> Result<(S, f64)>,
    {
        self.check_starts(starts.len())?;
        let (dte, force) = self.indices(S::OBSERVABLES)?;
        let mut out = Vec::with_capacity(self.speeds.len());
        for (k, &speed) in self.speeds.iter().enumerate() {
            let (system, period) = build(speed)?;
            let (grid, step) = self.noisy_grid(period, noise)?;
            let seed = noise.point_seed(k);
            let mut config = EnsembleConfig::new(noise.paths, 0.0, &grid, step)?.seed(seed);
            if let Some(t) = noise.threads {
                config = config.threads(t)?;
            }
            let x0 = starts[k.min(starts.len() - 1)];
            let (_, r) = Ensemble::new(&system, scheme, config)
                .initial_state(x0)
                .run_with(PathWindows::new(dte, force, self.backlash))?;
            let n = r.rms.count().max(1) as f64;
            out.push(NoisyPoint {
                speed,
                period,
                seed,
                paths: r.rms.count(),
                dte_rms: Spread::of(&r.rms),
                dte_peak_to_peak: Spread::of(&r.pp),
                dte_mean: Spread::of(&r.mean),
                force_rms: Spread::of(&r.force_rms),
                force_max: Spread::of(&r.force_max),
                dynamic_factor: Spread::of(&r.factor),
                contact_lost: r.lost as f64 / n,
                far_flank: r.far as f64 / n,
            });
        }
        Ok(out)
    }

    /// The Gaussian estimate ([`GaussianRms`]) at each speed: `gaussian` solved from the
    /// deterministic start `starts[k]` (zero covariance) at `t = 0` on the window's sample
    /// times of `noise` (as [`SpeedSweep::ensemble`] samples them), `δ` the first state
    /// component.
    ///
    /// # Errors
    ///
    /// As [`SpeedSweep::ensemble`] for `starts` and the window, any error of `build` and
    /// of [`Gaussian::solve`].
    pub fn gaussian<S, F>(
        &self,
        build: F,
        gaussian: &Gaussian,
        noise: &NoisyOptions,
        starts: &[State<2>],
    ) -> Result<Vec<GaussianRms>>
    where
        S: Linearise,
        F: Fn(f64) -> Result<(S, f64)>,
    {
        self.check_starts(starts.len())?;
        let mut out = Vec::with_capacity(self.speeds.len());
        for (k, &speed) in self.speeds.iter().enumerate() {
            let (system, period) = build(speed)?;
            let (grid, _) = self.noisy_grid(period, noise)?;
            let x0 = starts[k.min(starts.len() - 1)];
            let sol = gaussian.solve(&system, 0.0, x0, Matrix2::zeros(), &grid)?;
            let (mut mu, mut var, mut sd) =
                (Moments::default(), Moments::default(), Moments::default());
            for p in sol.points() {
                mu.push(p.mean()[0]);
                var.push(p.var_x());
                sd.push(p.std_x());
            }
            let n = mu.count() as f64;
            let spread = if mu.count() < 2 {
                0.0
            } else {
                mu.variance() * (n - 1.0) / n
            };
            out.push(GaussianRms {
                mean: mu.mean(),
                std: sd.mean(),
                rms: (var.mean() + spread).sqrt(),
            });
        }
        Ok(out)
    }
}

/// A frequency response: the up and down deterministic sweeps, and (when run) the
/// stochastic points and the Gaussian estimates, in increasing speed.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse<const N: usize> {
    /// The sweep up in speed.
    pub up: Branch<N>,
    /// The sweep down, started from the end of the up sweep.
    pub down: Branch<N>,
    /// The stochastic points ([`SpeedSweep::ensemble`]), increasing speed (may be empty).
    pub noisy: Vec<NoisyPoint>,
    /// The Gaussian estimates ([`SpeedSweep::gaussian`]), increasing speed (may be empty).
    pub gaussian: Vec<GaussianRms>,
}

impl<const N: usize> FrequencyResponse<N> {
    /// The attractors of the up sweep, in increasing speed (starts for
    /// [`SpeedSweep::ensemble`]).
    pub fn attractors(&self) -> Vec<State<N>> {
        self.up.points.iter().map(|p| p.attractor).collect()
    }
    /// The speeds at which the up and the down sweep settle on different responses: DTE
    /// RMS differing by more than `rel` of the larger (hysteresis).
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`] (`rel`) unless `0 < rel < 1`.
    pub fn hysteresis(&self, rel: f64) -> Result<Vec<f64>> {
        check::open_range("rel", rel, 0.0, 1.0, "(0, 1)")?;
        Ok(self
            .up
            .by_speed()
            .into_iter()
            .zip(self.down.by_speed())
            .filter(|(u, d)| {
                let (a, b) = (u.stats.dte_rms, d.stats.dte_rms);
                (a - b).abs() > rel * a.max(b)
            })
            .map(|(u, _)| u.speed)
            .collect())
    }
}
