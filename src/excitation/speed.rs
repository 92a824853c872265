use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};

use super::FourierSeries;

/// Angle, speed and acceleration of the pinion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinionMotion {
    /// Angle θp (rad).
    pub angle: f64,
    /// Speed θ̇p (rad/s).
    pub speed: f64,
    /// Acceleration θ̈p (rad/s²).
    pub acceleration: f64,
}

/// A prescribed engine driving speed `θ̇p(t) = λ1 s(t)` with `s` a Fourier series
/// (Eqs. 3.12, 3.24), and the exactly consistent angle and acceleration
/// `θp(t) = θp(0) + λ1 ∫₀ᵗ s`, `θ̈p = λ1 ṡ` (Eqs. 3.13–3.14 with the scaling of
/// Eq. 3.25 applied once).
///
/// Units: rad, rad/s, rad/s². Eq. 3.25 as printed multiplies the previous angle by `λ1`
/// again at every step (`θp(t_i) = λ1 [θp(t_{i−1}) + ∫ s]`), a recursion error whose
/// result depends on the step; it is kept, for reproduction only, as
/// [`DrivingSpeed::literal_angle_step`].
///
/// # Example
///
/// ```
/// use core::f64::consts::FRAC_PI_2;
/// use geardyn::excitation::{DrivingSpeed, FourierSeries, Harmonic};
///
/// // Eq. 3.24 with λ1 = 1.5
/// let profile = FourierSeries::cosine(
///     800.0,
///     &[Harmonic::new(80.0, 100.0, FRAC_PI_2)?, Harmonic::new(20.0, 80.0, FRAC_PI_2)?],
/// )?;
/// let drive = DrivingSpeed::new(profile, 0.0, 1.5)?;
/// assert!((drive.speed(0.0) - 1200.0).abs() < 1e-9);
/// assert_eq!(drive.min_speed(), 1.5 * (800.0 - 100.0));
/// // invert the angle: the time at which the pinion has turned one radian
/// let t1 = drive.time_at_angle(0.0, 1.0).unwrap();
/// assert!((drive.angle(t1) - 1.0).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DrivingSpeed {
    speed: FourierSeries,
    initial_angle: f64,
    scale: f64,
}

impl DrivingSpeed {
    /// `speed` the unscaled speed profile, `initial_angle` θp(0) (finite), `scale` λ1 (finite).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`initial_angle`, `scale`) for NaN or infinite values, and
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`scale`) if `λ1` times the profile's amplitude sums overflows.
    pub fn new(speed: FourierSeries, initial_angle: f64, scale: f64) -> Result<Self> {
        check::finite("initial_angle", initial_angle)?;
        check::finite("scale", scale)?;
        let a = speed.mean().abs() + speed.amplitude_sum();
        let (mut d1, mut int) = (0.0_f64, 0.0_f64);
        for h in speed.harmonics() {
            d1 += h.amplitude().abs() * h.omega();
            int += h.amplitude().abs() / h.omega();
        }
        for v in [a, d1, 2.0 * int] {
            let scaled = scale.abs() * v;
            if !scaled.is_finite() {
                return Err(Error::Config(ConfigError::NotFinite {
                    name: "scale",
                    value: scaled,
                }));
            }
        }
        Ok(Self {
            speed,
            initial_angle,
            scale,
        })
    }
    /// The unscaled speed profile `s(t)`.
    pub fn profile(&self) -> &FourierSeries {
        &self.speed
    }
    /// θp(0).
    pub fn initial_angle(&self) -> f64 {
        self.initial_angle
    }
    /// The amplitude scale λ1.
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// θp(t) = θp(0) + λ1 ∫₀ᵗ s (rad; Eq. 3.13 with the scale of Eq. 3.25 applied once).
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        self.initial_angle + self.scale * self.speed.integral(t)
    }
    /// θ̇p(t) = λ1 s(t) (rad/s; Eqs. 3.12, 3.24).
    #[inline]
    pub fn speed(&self, t: f64) -> f64 {
        self.scale * self.speed.eval(t)
    }
    /// θ̈p(t) = λ1 ṡ(t) (rad/s²; Eqs. 3.14, 3.26).
    #[inline]
    pub fn acceleration(&self, t: f64) -> f64 {
        self.scale * self.speed.derivative(t)
    }
    /// All three at `t`.
    #[inline]
    pub fn motion(&self, t: f64) -> PinionMotion {
        PinionMotion {
            angle: self.angle(t),
            speed: self.speed(t),
            acceleration: self.acceleration(t),
        }
    }
    /// A lower bound of `θ̇p` over all time (rad/s): `λ1 (a0 − Σ|a_j|)` for `λ1 >= 0`,
    /// `λ1 (a0 + Σ|a_j|)` for `λ1 < 0` (the scale flips the profile, so its maximum
    /// bounds the speed from below). The bound is attained when the harmonics can all be
    /// at their extremes together; it is the bound [`DrivingSpeed::time_at_angle`] uses.
    #[inline]
    pub fn min_speed(&self) -> f64 {
        let a0 = self.speed.mean();
        let dev = self.speed.amplitude_sum();
        if self.scale >= 0.0 {
            self.scale * (a0 - dev)
        } else {
            self.scale * (a0 + dev)
        }
    }
    /// The first time `t* > t` with `θp(t*) = angle`, for a speed that stays positive
    /// (`min_speed() > 0`); `None` otherwise or if `angle <= θp(t)`.
    ///
    /// Solved by Newton's method safeguarded by bisection on the bracket
    /// `[t, t + (angle − θp(t)) / min_speed]`, to a relative accuracy of a few ulp in
    /// `t*`; the result is strictly greater than `t`. Also `None` for a non-finite `t` or
    /// `angle`, or if the bracket end is not representable.
    pub fn time_at_angle(&self, t: f64, angle: f64) -> Option<f64> {
        if !t.is_finite() || !angle.is_finite() {
            return None;
        }
        let m = self.min_speed();
        let forward = m > 0.0;
        if !forward {
            return None;
        }
        let f = |tau: f64| self.angle(tau) - angle;
        let f_t = f(t);
        let ahead = f_t < 0.0;
        if !ahead {
            return None;
        }
        let mut lo = t;
        let mut f_lo = f_t;
        let mut hi = t + (-f_t) / m;
        if !hi.is_finite() {
            return None;
        }
        let mut f_hi = f(hi);
        // Rounding may leave θp(hi) a hair below `angle`: widen a little, a bounded
        // number of times.
        let mut widen = 0;
        while f_hi < 0.0 && widen < 8 {
            lo = hi;
            f_lo = f_hi;
            let w = (hi - t).abs() * 1e-12 + 4.0 * f64::EPSILON * hi.abs() + f64::MIN_POSITIVE;
            hi += w;
            f_hi = f(hi);
            widen += 1;
        }
        let bracketed = f_hi >= 0.0;
        if !bracketed {
            return Some(hi.max(t.next_up()));
        }
        // Safeguarded Newton from the bracket end with the smaller residual; `x` is
        // always one of the bracket ends.
        let (mut x, mut fx) = if -f_lo < f_hi { (lo, f_lo) } else { (hi, f_hi) };
        for _ in 0..200 {
            if fx == 0.0 {
                return Some(x.max(t.next_up()));
            }
            let d = self.speed(x);
            let newton = x - fx / d;
            let mid = 0.5 * lo + 0.5 * hi;
            let next = if d > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                mid
            };
            let interior = next > lo && next < hi;
            if !interior {
                break; // no float left inside the bracket
            }
            let f_next = f(next);
            if f_next < 0.0 {
                lo = next;
                f_lo = f_next;
            } else {
                hi = next;
                f_hi = f_next;
            }
            let tol = 2.0 * f64::EPSILON * next.abs().max(f64::MIN_POSITIVE);
            let converged = (next - x).abs() <= tol || hi - lo <= tol;
            x = next;
            fx = f_next;
            if converged {
                break;
            }
        }
        let best = if fx == 0.0 {
            x
        } else if -f_lo < f_hi {
            lo
        } else {
            hi
        };
        Some(best.max(t.next_up()))
    }
    /// One step of Eq. 3.25 as printed, for reproduction: `λ1 [θ_prev + ∫_{t_prev}^{t} s]`.
    /// It multiplies the previous angle by λ1 again at every step, so it depends on the
    /// step; [`DrivingSpeed::angle`] is the consistent form.
    ///
    /// `θp(0)` is not added: start the recursion from `prev_angle = θp(0)` (Eq. 3.25 starts
    /// from `θp(0) = 0`).
    #[inline]
    pub fn literal_angle_step(&self, prev_angle: f64, t_prev: f64, t: f64) -> f64 {
        self.scale * (prev_angle + self.speed.integral_between(t_prev, t))
    }
}
