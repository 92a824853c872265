//! Reference problems for path integration and the Gaussian solution.

use crate::system::{Linearisation, Linearise};
use crate::system::{State, System};

/// The Duffing oscillator `ẍ + c ẋ + k x + ε x³ = ξ`, `E[ξ(t) ξ(t+τ)] = r δ(τ)`: its
/// stationary density is exact, `p(x, v) ∝ exp(−(2c/r)(v²/2 + k x²/2 + ε x⁴/4))`
/// (Caughey, Adv. Appl. Mech. 11, 1971); [`stationary_weight`](Self::stationary_weight)
/// is its unnormalised x-marginal. It linearises to `(c, k + 3 ε x²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duffing {
    /// Damping `c > 0`.
    pub c: f64,
    /// Linear stiffness `k`.
    pub k: f64,
    /// Cubic stiffness `ε`.
    pub eps: f64,
    /// Noise intensity `r`.
    pub r: f64,
}

impl Duffing {
    /// The unnormalised stationary density of `x`, `exp(−(2c/r)(k x²/2 + ε x⁴/4))`.
    pub fn stationary_weight(&self, x: f64) -> f64 {
        (-(2.0 * self.c / self.r) * (self.k * x * x / 2.0 + self.eps * x.powi(4) / 4.0)).exp()
    }
    /// The stationary `Var v = r/(2c)` (`v` is independent of `x`).
    pub fn stationary_velocity_variance(&self) -> f64 {
        self.r / (2.0 * self.c)
    }
}

impl System<2> for Duffing {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    #[inline]
    fn coeffs(&self, _t: f64) {}
    #[inline]
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -self.c * x[1] - self.k * x[0] - self.eps * x[0].powi(3);
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out[0] = x[0];
        out[1] = x[1];
    }
}

impl Linearise for Duffing {
    fn intensity(&self) -> f64 {
        self.r
    }
    #[inline]
    fn linearise(&self, _t: f64, x: f64, _v: f64) -> Linearisation {
        Linearisation {
            damping: self.c,
            stiffness: self.k + 3.0 * self.eps * x * x,
        }
    }
}
