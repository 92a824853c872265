use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::check;
use crate::error::Result;

/// The Gaussian diffusion load `dΦ = λ dt + σ dW` with a normal initial value
/// `Φ(0) ~ N(m0, s0²)` (Eqs. 1.15, 2.20, 3.20; Table 2.3).
///
/// Exactly, `E Φ(t) = m0 + λ t` and `Var Φ(t) = s0² + σ² t`. A system carries Φ as an
/// extra state component ([`crate::system::DiffusionLoaded`]); it is not a signal of time.
///
/// ```
/// use geardyn::excitation::DiffusionLoad;
/// let table_2_3 = DiffusionLoad::new(0.0, 5.0e3, 2.0e4, 5.0e3)?;
/// assert_eq!(table_2_3.mean(0.4), 2.0e4);
/// assert_eq!(table_2_3.variance(0.4), 5.0e3f64.powi(2) * 1.4);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffusionLoad {
    drift: f64,
    diffusion: f64,
    initial_mean: f64,
    initial_std: f64,
}

impl DiffusionLoad {
    /// Drift `λ` (finite), diffusion `σ >= 0`, initial mean `m0` (finite), initial standard
    /// deviation `s0 >= 0`.
    pub fn new(drift: f64, diffusion: f64, initial_mean: f64, initial_std: f64) -> Result<Self> {
        check::finite("drift", drift)?;
        check::non_negative("diffusion", diffusion)?;
        check::finite("initial_mean", initial_mean)?;
        check::non_negative("initial_std", initial_std)?;
        Ok(Self {
            drift,
            diffusion,
            initial_mean,
            initial_std,
        })
    }
    /// `λ`.
    pub fn drift(&self) -> f64 {
        self.drift
    }
    /// `σ`.
    pub fn diffusion(&self) -> f64 {
        self.diffusion
    }
    /// `m0`.
    pub fn initial_mean(&self) -> f64 {
        self.initial_mean
    }
    /// `s0`.
    pub fn initial_std(&self) -> f64 {
        self.initial_std
    }
    /// Exact mean `m0 + λ t`.
    pub fn mean(&self, t: f64) -> f64 {
        self.initial_mean + self.drift * t
    }
    /// Exact variance `s0² + σ² t`.
    pub fn variance(&self, t: f64) -> f64 {
        self.initial_std * self.initial_std + self.diffusion * self.diffusion * t
    }
    /// Draw `Φ(0)` (one standard normal from `rng`).
    pub fn sample_initial<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let z: f64 = StandardNormal.sample(rng);
        self.initial_mean + self.initial_std * z
    }
}
