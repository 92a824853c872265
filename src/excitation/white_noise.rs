use crate::check;
use crate::error::Result;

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
/// let xi = WhiteNoise::from_intensity(2500.0)?; // r = 2500, diffusion √r = 50
/// assert_eq!(xi.diffusion(), 50.0);
/// assert!(WhiteNoise::from_intensity(-1.0).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct WhiteNoise {
    intensity: f64,
}

impl WhiteNoise {
    /// White noise of intensity `r >= 0` (finite).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`intensity`) for NaN or ±∞,
    /// [`ConfigError::Negative`](crate::ConfigError::Negative) (`intensity`) for `r < 0`.
    pub fn from_intensity(intensity: f64) -> Result<Self> {
        Ok(Self {
            intensity: check::non_negative("intensity", intensity)?,
        })
    }
    /// White noise equivalent to a signal held over `hold > 0` seconds with per-sample
    /// standard deviation `std >= 0` (Table 2.2): `r = s² h`.
    ///
    /// ```
    /// use geardyn::excitation::WhiteNoise;
    /// let xi = WhiteNoise::from_held_std(5.0e3, 1.0e-4)?;
    /// assert!((xi.intensity() - 2.5e3).abs() < 1e-9);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn from_held_std(std: f64, hold: f64) -> Result<Self> {
        check::non_negative("std", std)?;
        check::positive("hold", hold)?;
        Self::finite_intensity("std² · hold", std * std * hold)
    }
    /// White noise equivalent to a signal held over `hold > 0` seconds whose per-sample
    /// *variance* is `variance >= 0`: `r = variance · h`. This is how geardyn reads the
    /// `r1`, `r2` of Chapter 3 (Eq. 3.16 calls them variances, and Eqs. 3.28–3.29 take
    /// `√r` as a standard deviation of the speed or the load; `docs/conventions.md`).
    ///
    /// ```
    /// use geardyn::excitation::WhiteNoise;
    /// // r1 = 25 (rad/s)² of Eq. 3.27 held over 1e-4 s: intensity 2.5e-3 rad²/s
    /// let xi = WhiteNoise::from_held_variance(25.0, 1.0e-4)?;
    /// assert!((xi.intensity() - 2.5e-3).abs() < 1e-15);
    /// assert!(WhiteNoise::from_held_variance(25.0, 0.0).is_err());
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`variance`),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`hold`),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`variance · hold`) if the product overflows.
    pub fn from_held_variance(variance: f64, hold: f64) -> Result<Self> {
        check::non_negative("variance", variance)?;
        check::positive("hold", hold)?;
        Self::finite_intensity("variance · hold", variance * hold)
    }
    /// White noise of two-sided power spectral density `S0 >= 0` per rad/s
    /// (`R(τ) = ∫ S(ω) e^{iωτ} dω` over all ω): `r = 2π S0`.
    pub fn from_two_sided_psd(s0: f64) -> Result<Self> {
        check::non_negative("s0", s0)?;
        Self::finite_intensity("2π · s0", 2.0 * core::f64::consts::PI * s0)
    }
    /// White noise given by `G0 = 2π S0` (the height of the delta in the autocovariance,
    /// Eq. 4.23–4.24): `r = G0`.
    pub fn from_g0(g0: f64) -> Result<Self> {
        check::non_negative("g0", g0)?;
        Ok(Self { intensity: g0 })
    }
    /// White noise of one-sided power spectral density `G >= 0` per Hz (f ≥ 0): `r = G/2`.
    pub fn from_one_sided_psd_hz(g: f64) -> Result<Self> {
        check::non_negative("g", g)?;
        Ok(Self { intensity: 0.5 * g })
    }
    /// White noise that is `σ dW` in an SDE, `σ >= 0`: `r = σ²`.
    pub fn from_diffusion(sigma: f64) -> Result<Self> {
        check::non_negative("sigma", sigma)?;
        Self::finite_intensity("sigma²", sigma * sigma)
    }
    fn finite_intensity(name: &'static str, r: f64) -> Result<Self> {
        Ok(Self {
            intensity: check::finite(name, r)?,
        })
    }
    /// The two-sided power spectral density `S0 = r / 2π` per rad/s.
    pub fn two_sided_psd(&self) -> f64 {
        self.intensity / (2.0 * core::f64::consts::PI)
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

/// The stored form of a [`WhiteNoise`], read back through its constructor.
#[cfg(feature = "serde")]
mod stored {
    use super::*;

    #[derive(serde::Deserialize)]
    pub(super) struct Raw {
        intensity: f64,
    }

    crate::serde_io::constructed_deserialize!(WhiteNoise, Raw, "white noise", |r| {
        WhiteNoise::from_intensity(r.intensity)
    });
}
