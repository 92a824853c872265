use crate::error::{check, Result};

/// Gaussian white noise `ξ(t)` of intensity `r`: `E[ξ(t) ξ(t+τ)] = r δ(τ)`
/// (Eqs. 1.14, 3.16, 4.5). In an Itô SDE it is `√r dW`.
///
/// The thesis calls `r` the "variance"; it is the intensity of the delta correlation, with
/// no spectral-density factor (such as `G0 = 2π r`, Eq. 4.23) applied. Units:
/// (signal unit)² · s.
///
/// # Example
///
/// ```
/// use geardyn::excitation::WhiteNoise;
///
/// let xi = WhiteNoise::from_intensity(2500.0)?; // r2 of Eq. 3.23
/// assert_eq!(xi.diffusion(), 50.0);
/// assert!(WhiteNoise::from_intensity(-1.0).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteNoise {
    intensity: f64,
}

impl WhiteNoise {
    /// White noise of intensity `r >= 0` (finite).
    ///
    /// # Errors
    ///
    /// [`crate::Error::NotFinite`] (`intensity`) for NaN or ±∞,
    /// [`crate::Error::Negative`] (`intensity`) for `r < 0`.
    pub fn from_intensity(intensity: f64) -> Result<Self> {
        Ok(Self {
            intensity: check::non_negative("intensity", intensity)?,
        })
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
    #[inline]
    pub fn diffusion(&self) -> f64 {
        self.intensity.sqrt()
    }
}
