use crate::error::Result;

/// Gaussian white noise `ξ(t)` of intensity `r`: `E[ξ(t) ξ(t+τ)] = r δ(τ)`
/// (Eqs. 1.14, 3.16, 4.5). In an Itô SDE it is `√r dW`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteNoise {
    intensity: f64,
}

impl WhiteNoise {
    /// White noise of intensity `r >= 0` (finite).
    pub fn from_intensity(intensity: f64) -> Result<Self> {
        todo!()
    }
    /// No noise (`r = 0`).
    pub fn none() -> Self {
        Self { intensity: 0.0 }
    }
    /// The intensity `r`.
    pub fn intensity(&self) -> f64 {
        self.intensity
    }
    /// The diffusion coefficient `√r` on `dW`.
    pub fn diffusion(&self) -> f64 {
        self.intensity.sqrt()
    }
}
