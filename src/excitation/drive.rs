// NaN-safe negated comparisons (`!(x < max)`) are deliberate: NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::ConfigError;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::check;
use crate::error::{Error, Result};

use super::{DrivingSpeed, PinionMotion, WhiteNoise};

/// A prescribed pinion motion: what Chapter 3's speed-driven pair needs from its input.
pub trait PinionDrive: core::fmt::Debug {
    /// Angle, speed and acceleration at `t`.
    fn motion(&self, t: f64) -> PinionMotion;
    /// The angle at `t`.
    #[inline]
    fn angle(&self, t: f64) -> f64 {
        self.motion(t).angle
    }
    /// The first time strictly after `t` at which the angle reaches `angle`, if the motion
    /// is known to get there.
    fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64>;
    /// The first time strictly after `t` at which the motion jumps.
    #[inline]
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let _ = t;
        None
    }
}

impl PinionDrive for DrivingSpeed {
    #[inline]
    fn motion(&self, t: f64) -> PinionMotion {
        DrivingSpeed::motion(self, t)
    }
    #[inline]
    fn angle(&self, t: f64) -> f64 {
        DrivingSpeed::angle(self, t)
    }
    fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64> {
        DrivingSpeed::time_at_angle(self, t, angle)
    }
}

/// The stochastic driving speed of Eq. 3.17 in the literal discretisation of
/// Eqs. 3.21–3.22, for reproducing the thesis: on a step grid `t_i = i Δt`,
///
/// - `θ̇p = λ1 s(t) + ξ1(t_i)` with `ξ1(t_i) ~ N(0, r1)` independent per step,
/// - `θp = λ1 ∫₀ᵗ s + √r1 t` (Eq. 3.21 adds `√r1 Δt` per step, which is not a Wiener
///   increment),
/// - `θ̈p = λ1 ṡ(t) + (ξ1(t_i) − ξ1(t_{i−1}))/Δt` (Eq. 3.22, with `ξ1(t_{−1}) = 0`).
///
/// The finite difference has variance `2 r1 / Δt²`, which grows without bound as the step
/// shrinks: the form depends on its step and has no continuous-time limit. The consistent
/// formulation is [`crate::system::StochasticSpeedPair`].
///
/// `r1` is `noise.intensity()`, used as the variance of each step's sample, as
/// Eqs. 3.21–3.22 use it: for Eq. 3.27 pass `WhiteNoise::from_intensity(25.0)` (`r1 = 25`).
#[derive(Debug, Clone, PartialEq)]
pub struct LiteralStochasticSpeed {
    base: DrivingSpeed,
    noise: WhiteNoise,
    step: f64,
    xi: Vec<f64>,
}

impl LiteralStochasticSpeed {
    /// A realisation on `[0, duration]` with step `Δt`, drawing one standard normal per
    /// step from `rng`, in time order.
    pub fn generate<R: Rng + ?Sized>(
        base: DrivingSpeed,
        noise: WhiteNoise,
        step: f64,
        duration: f64,
        rng: &mut R,
    ) -> Result<Self> {
        check::positive("step", step)?;
        check::positive("duration", duration)?;
        if step > duration {
            return Err(Error::Config(ConfigError::StepLargerThanHorizon {
                step,
                horizon: duration,
                what: "the duration",
            }));
        }
        let count = (duration / step).ceil();
        let n = check::sample_count("samples (duration / step + 1)", count)?;
        let s = noise.diffusion();
        let xi = (0..n)
            .map(|_| {
                let z: f64 = StandardNormal.sample(rng);
                s * z
            })
            .collect();
        Ok(Self {
            base,
            noise,
            step,
            xi,
        })
    }
    /// The step `Δt`.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// The per-step samples `ξ1(t_i)`.
    pub fn samples(&self) -> &[f64] {
        &self.xi
    }
    #[inline]
    fn index(&self, t: f64) -> usize {
        let u = (t / self.step).floor();
        if u >= 0.0 {
            (u as usize).min(self.xi.len() - 1)
        } else {
            0
        }
    }
}

impl PinionDrive for LiteralStochasticSpeed {
    fn motion(&self, t: f64) -> PinionMotion {
        let m = self.base.motion(t);
        let i = self.index(t);
        let previous = if i == 0 { 0.0 } else { self.xi[i - 1] };
        PinionMotion {
            angle: m.angle + self.noise.diffusion() * t,
            speed: m.speed + self.xi[i],
            acceleration: m.acceleration + (self.xi[i] - previous) / self.step,
        }
    }
    fn angle(&self, t: f64) -> f64 {
        self.base.angle(t) + self.noise.diffusion() * t
    }
    fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64> {
        // θp(t) = base + √r1 t is increasing when the base speed is positive.
        let min_speed = self.base.min_speed() + self.noise.diffusion();
        if !(min_speed > 0.0) || !(angle > self.angle(t)) {
            return None;
        }
        let (mut lo, mut hi) = (t, t + (angle - self.angle(t)) / min_speed);
        if !hi.is_finite() {
            return None;
        }
        // Safeguarded Newton on the bracket [lo, hi] (θp(lo) < angle <= θp(hi) while the
        // base speed bound holds), then the bracket is closed to adjacent floats.
        let slope = |tau: f64| self.base.speed(tau) + self.noise.diffusion();
        let mut x = lo + (angle - self.angle(lo)) / slope(lo);
        for _ in 0..100 {
            if !(x > lo && x < hi) {
                x = 0.5 * lo + 0.5 * hi;
                if !(x > lo && x < hi) {
                    break; // adjacent floats
                }
            }
            let f = self.angle(x) - angle;
            if f < 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let d = slope(x);
            let newton = x - f / d;
            // Converged to within a few ulp: probe the float beside the root.
            let tol = 4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE);
            x = if (newton - x).abs() <= tol {
                if f < 0.0 {
                    x.next_up()
                } else {
                    x.next_down()
                }
            } else {
                newton
            };
        }
        Some(hi.max(t.next_up()))
    }
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        let k = (t / self.step).floor() + 1.0;
        let last = (self.xi.len() - 1) as f64;
        if !(k <= last) {
            return None;
        }
        let mut next = k.max(0.0) * self.step;
        if next <= t {
            next = (k.max(0.0) + 1.0) * self.step;
        }
        Some(next)
    }
}
