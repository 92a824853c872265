//! Small probabilities of a crossing by adaptive multilevel splitting (Cérou & Guyader,
//! *Adaptive multilevel splitting for rare event analysis*, Stoch. Anal. Appl. 25, 2007;
//! the generalised, unbiased form of Bréhier, Gazeau, Goudenège, Lelièvre & Rousset,
//! Ann. Appl. Probab. 26, 2016).
//!
//! The event is `max_{t_j ≤ T} ξ(t_j, X(t_j)) > b` over the steps `t_j` of a fixed-step
//! scheme: a path's **score** is its running maximum of `ξ`. `n` paths are run to `T`;
//! at each iteration the paths whose score is at or below the `k`-th smallest score `L`
//! are removed, and each is replaced by a copy of a surviving path (one of those above
//! `L`, drawn uniformly) up to the first step where that path is above `L`, continued to
//! `T` with fresh increments. When `L` reaches `b` the estimate is
//!
//! `p̂ = Π_j (1 − K_j / n) · #{score > b} / n`,
//!
//! `K_j` the paths removed at iteration `j`: unbiased for the probability of the event on
//! the scheme's steps, with a relative variance near `−ln p / n` against
//! `(1 − p)/(p n)` for crude Monte Carlo. The standard error is taken from independent
//! replicas.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::check;
use crate::error::{ConfigError, Error, Result, RunError};
use crate::integrate::sde::{FixedSteps, Increment, SdeScheme};
use crate::limits::MAX_SAMPLES;
use crate::system::{State, StochasticSystem};

use super::path_rng;

/// One path of a splitting run: its step times and states, and the running maximum of
/// the score at each step.
#[derive(Debug, Clone)]
struct Particle<const N: usize> {
    times: Vec<f64>,
    states: Vec<State<N>>,
    running_max: Vec<f64>,
}

impl<const N: usize> Particle<N> {
    fn score(&self) -> f64 {
        *self.running_max.last().unwrap_or(&f64::NEG_INFINITY)
    }
    /// The first step whose running maximum is above `level`.
    fn first_above(&self, level: f64) -> Option<usize> {
        let j = self.running_max.partition_point(|&m| !(m > level));
        (j < self.running_max.len()).then_some(j)
    }
}

/// The estimate of a small crossing probability by [`Splitting::run`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RareEvent {
    /// The mean of the replicas' estimates `p̂`.
    pub probability: f64,
    /// The standard error of the mean over the replicas (NaN for one replica).
    pub std_error: f64,
    /// Each replica's estimate.
    pub replicas: Vec<f64>,
    /// The iterations of each replica.
    pub iterations: Vec<u64>,
    /// The scheme steps taken in all (the cost).
    pub steps: u64,
    /// The steps of one path from `t0` to `T`.
    pub steps_per_path: u64,
}

impl RareEvent {
    /// `std_error / probability`.
    pub fn relative_error(&self) -> f64 {
        self.std_error / self.probability
    }
    /// The steps crude Monte Carlo would need for the same relative error, were the
    /// probability the estimate: `(1 − p) / (p ε²)` paths of `steps_per_path` steps.
    pub fn crude_steps(&self) -> f64 {
        let (p, e) = (self.probability, self.relative_error());
        (1.0 - p) / (p * e * e) * self.steps_per_path as f64
    }
}

/// Adaptive multilevel splitting for the probability that a score `ξ(t, x)` exceeds a
/// level on `[t0, T]` (see the module documentation). Reproducible: replica `r` draws
/// from the stream `r` of the seed; the result does not depend on the threads (it runs
/// on one).
///
/// ```
/// use geardyn::ensemble::Splitting;
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::system::State;
///
/// // REF-1's δ beyond 1.5 times the half-gap within 2 ms from rest
/// let ref1 = geardyn::presets::ref1()?;
/// let s = Splitting::new(50, 0.0, 0.002, 1e-5, 7.5e-5)?.replicas(2)?.seed(3);
/// let r = s.run(&ref1, Sra1, State::<2>::zeros(), |_t, x| x[0])?;
/// assert!(r.probability >= 0.0 && r.probability <= 1.0);
/// assert_eq!(r.replicas.len(), 2);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Splitting {
    particles: usize,
    removed: usize,
    replicas: usize,
    t0: f64,
    t_end: f64,
    step: f64,
    level: f64,
    seed: u64,
    max_iterations: u64,
}

impl Splitting {
    /// `particles` paths (`>= 2`) on `[t0, t_end]` with the scheme step `step`, for the
    /// event "score above `level`"; one path removed per iteration, 10 replicas, seed 0,
    /// at most `200 · particles` iterations per replica.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`particles`); [`ConfigError::NotFinite`] /
    /// [`ConfigError::EmptyInterval`] for the interval; [`ConfigError::NotPositive`]
    /// (`step`); [`ConfigError::StepLargerThanHorizon`]; [`ConfigError::TooLarge`]
    /// (`particles × steps`) if the paths would store more than [`MAX_SAMPLES`] states.
    pub fn new(particles: usize, t0: f64, t_end: f64, step: f64, level: f64) -> Result<Self> {
        check::at_least("particles", particles, 2)?;
        check::interval(t0, t_end)?;
        check::positive("step", step)?;
        check::finite("level", level)?;
        if step > t_end - t0 {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step,
                horizon: t_end - t0,
                what: "the interval t_end − t0",
            }));
        }
        let per_path = ((t_end - t0) / step).ceil() + 1.0;
        if !(per_path * particles as f64 <= MAX_SAMPLES as f64) {
            return Err(Error::Config(ConfigError::TooLarge {
                name: "particles × steps",
                value: (per_path * particles as f64) as u128,
                limit: MAX_SAMPLES as u128,
            }));
        }
        Ok(Self {
            particles,
            removed: 1,
            replicas: 10,
            t0,
            t_end,
            step,
            level,
            seed: 0,
            max_iterations: 200 * particles as u64,
        })
    }
    /// The paths removed per iteration `k` (`1 ≤ k < particles`; 1 has the smallest
    /// variance, larger `k` fewer iterations).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] / [`ConfigError::TooLarge`] (`removed`).
    pub fn removed(mut self, k: usize) -> Result<Self> {
        if k == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "removed",
                value: 0,
                min: 1,
            }));
        }
        check::size("removed", k, self.particles - 1)?;
        self.removed = k;
        Ok(self)
    }
    /// Independent replicas (`>= 1`; the standard error needs two).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`replicas`); [`ConfigError::TooLarge`] above 10⁶.
    pub fn replicas(mut self, replicas: usize) -> Result<Self> {
        if replicas == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "replicas",
                value: 0,
                min: 1,
            }));
        }
        check::size("replicas", replicas, 1_000_000)?;
        self.replicas = replicas;
        Ok(self)
    }
    /// The master seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The iteration budget of each replica (`>= 1`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`max_iterations`).
    pub fn max_iterations(mut self, n: u64) -> Result<Self> {
        if n == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "max_iterations",
                value: 0,
                min: 1,
            }));
        }
        self.max_iterations = n;
        Ok(self)
    }

    /// Run the replicas on `system` with `scheme` from `x0` at `t0`, the score
    /// `score(t, x)` evaluated at every step.
    ///
    /// # Errors
    ///
    /// [`ConfigError::SchemeNotApplicable`] for a scheme that does not fit the noise;
    /// [`ConfigError::NotFinite`] (`x0`); [`RunError::NonFiniteState`] if a state or a
    /// score becomes non-finite; [`RunError::TooManySteps`] if a replica needs more than
    /// its iteration budget.
    pub fn run<S, Sch, F, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        x0: State<N>,
        score: F,
    ) -> Result<RareEvent>
    where
        S: StochasticSystem<N, M>,
        Sch: SdeScheme,
        F: Fn(f64, &State<N>) -> f64,
    {
        scheme.check(system)?;
        for v in x0.iter() {
            check::finite("x0", *v)?;
        }
        let mut steps = 0u64;
        let mut replicas = Vec::with_capacity(self.replicas);
        let mut iterations = Vec::with_capacity(self.replicas);
        for r in 0..self.replicas as u64 {
            let mut rng = path_rng(self.seed, r);
            let (p, it) = self.replica(system, scheme, x0, &score, &mut rng, &mut steps)?;
            replicas.push(p);
            iterations.push(it);
        }
        let n = replicas.len() as f64;
        let probability = replicas.iter().sum::<f64>() / n;
        let std_error = if replicas.len() > 1 {
            let var = replicas
                .iter()
                .map(|p| (p - probability) * (p - probability))
                .sum::<f64>()
                / (n - 1.0);
            (var / n).sqrt()
        } else {
            f64::NAN
        };
        let steps_per_path = clock_steps(system, self.t0, self.step, self.t_end)?;
        Ok(RareEvent {
            probability,
            std_error,
            replicas,
            iterations,
            steps,
            steps_per_path,
        })
    }

    /// Continue `p` (truncated to its first `keep` steps) to `t_end` with fresh
    /// increments.
    #[allow(clippy::too_many_arguments)]
    fn continue_path<S, Sch, F, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        score: &F,
        p: &mut Particle<N>,
        rng: &mut ChaCha8Rng,
        steps: &mut u64,
    ) -> Result<()>
    where
        S: StochasticSystem<N, M>,
        Sch: SdeScheme,
        F: Fn(f64, &State<N>) -> f64,
    {
        let (Some(&t), Some(&x)) = (p.times.last(), p.states.last()) else {
            return Ok(());
        };
        let mut clock = FixedSteps::new(system, t, self.step, self.t_end);
        let mut x = x;
        let mut m = p.score();
        while let Some((ta, h, _)) = clock.next(system, self.t_end)? {
            let inc = Increment::<M>::sample(h, Sch::NEEDS_I10, rng);
            scheme.step(system, ta, h, &mut x, &inc);
            *steps += 1;
            let tb = ta + h;
            let s = score(tb, &x);
            if !(s.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(Error::Run(RunError::NonFiniteState { time: tb }));
            }
            m = m.max(s);
            p.times.push(tb);
            p.states.push(x);
            p.running_max.push(m);
        }
        Ok(())
    }

    fn replica<S, Sch, F, const N: usize, const M: usize>(
        &self,
        system: &S,
        scheme: Sch,
        x0: State<N>,
        score: &F,
        rng: &mut ChaCha8Rng,
        steps: &mut u64,
    ) -> Result<(f64, u64)>
    where
        S: StochasticSystem<N, M>,
        Sch: SdeScheme,
        F: Fn(f64, &State<N>) -> f64,
    {
        let s0 = score(self.t0, &x0);
        if !s0.is_finite() {
            return Err(Error::Run(RunError::NonFiniteState { time: self.t0 }));
        }
        let start = Particle {
            times: vec![self.t0],
            states: vec![x0],
            running_max: vec![s0],
        };
        let mut ps = Vec::with_capacity(self.particles);
        for _ in 0..self.particles {
            let mut p = start.clone();
            self.continue_path(system, scheme, score, &mut p, rng, steps)?;
            ps.push(p);
        }
        let n_paths = self.particles;
        let n = n_paths as f64;
        let mut weight = 1.0;
        let mut iteration = 0u64;
        let (mut scores, mut order) = (Vec::with_capacity(n_paths), Vec::with_capacity(n_paths));
        let (mut out, mut kept) = (Vec::with_capacity(n_paths), Vec::with_capacity(n_paths));
        loop {
            scores.clear();
            scores.extend(ps.iter().map(Particle::score));
            // the k-th smallest score
            order.clear();
            order.extend_from_slice(&scores);
            let l = *order
                .select_nth_unstable_by(self.removed - 1, f64::total_cmp)
                .1;
            if l >= self.level {
                break;
            }
            out.clear();
            kept.clear();
            for (i, &s) in scores.iter().enumerate() {
                if s <= l {
                    out.push(i);
                } else {
                    kept.push(i);
                }
            }
            if kept.is_empty() {
                // every path at or below the level: the estimate is zero
                return Ok((0.0, iteration));
            }
            if iteration >= self.max_iterations {
                return Err(Error::Run(RunError::TooManySteps {
                    time: self.t_end,
                    max_steps: usize::try_from(self.max_iterations).unwrap_or(usize::MAX),
                }));
            }
            iteration += 1;
            weight *= 1.0 - out.len() as f64 / n;
            for &i in &out {
                let parent = &ps[kept[rng.random_range(0..kept.len())]];
                let j = parent.first_above(l).unwrap_or(parent.times.len() - 1);
                let mut child = Particle {
                    times: parent.times[..=j].to_vec(),
                    states: parent.states[..=j].to_vec(),
                    running_max: parent.running_max[..=j].to_vec(),
                };
                self.continue_path(system, scheme, score, &mut child, rng, steps)?;
                ps[i] = child;
            }
        }
        let above = ps.iter().filter(|p| p.score() > self.level).count() as f64;
        Ok((weight * above / n, iteration))
    }
}

/// The number of steps of the step clock from `t0` to `t_end` (the known
/// discontinuities add theirs).
fn clock_steps<S: StochasticSystem<N, M>, const N: usize, const M: usize>(
    system: &S,
    t0: f64,
    h: f64,
    t_end: f64,
) -> Result<u64> {
    let mut clock = FixedSteps::new(system, t0, h, t_end);
    let mut n = 0u64;
    while clock.next(system, t_end)?.is_some() {
        n += 1;
    }
    Ok(n)
}
