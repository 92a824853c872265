//! The tolerances and options of [`DormandPrince`](super::DormandPrince).

use crate::check::{non_negative, positive};
use crate::error::Result;

/// Relative and absolute tolerances of an adaptive integrator.
///
/// A step is accepted when the RMS over the components of
/// `err_i / (atol + rtol · max(|x_i|, |x_new,i|))` is at most 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub(super) rtol: f64,
    pub(super) atol: f64,
}

impl Tolerances {
    /// `rtol > 0`, `atol >= 0`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a NaN or infinite tolerance, [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) for
    /// `rtol <= 0`, [`ConfigError::Negative`](crate::ConfigError::Negative) for `atol < 0`.
    pub fn new(rtol: f64, atol: f64) -> Result<Self> {
        positive("rtol", rtol)?;
        non_negative("atol", atol)?;
        Ok(Self { rtol, atol })
    }
    /// The relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }
    /// The absolute tolerance.
    pub fn atol(&self) -> f64 {
        self.atol
    }
}

/// Options of [`DormandPrince`](crate::integrate::DormandPrince).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DormandPrinceOptions {
    /// Tolerances.
    pub tolerances: Tolerances,
    /// First step (`None`: chosen automatically).
    pub initial_step: Option<f64>,
    /// Largest step.
    pub max_step: f64,
    /// Step budget.
    pub max_steps: usize,
}

impl DormandPrinceOptions {
    /// The given tolerances, an automatic first step, no step limit (`max_step = ∞`) and
    /// a budget of 10⁷ steps.
    pub fn new(tolerances: Tolerances) -> Self {
        Self {
            tolerances,
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 10_000_000,
        }
    }
}

impl Default for DormandPrinceOptions {
    /// `rtol = 1e-6`, `atol = 1e-9`, otherwise as [`DormandPrinceOptions::new`].
    fn default() -> Self {
        Self::new(Tolerances {
            rtol: 1e-6,
            atol: 1e-9,
        })
    }
}
