use crate::error::{check, Result};

/// Constant viscous mesh damping `c δ̇` (Eqs. 2.21, 3.6, 4.1).
///
/// # Example
///
/// ```
/// use geardyn::mesh::ViscousDamping;
///
/// let c = ViscousDamping::new(2.0)?;
/// assert_eq!(c.force(0.5), 1.0);
/// assert!(ViscousDamping::new(-1.0).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousDamping {
    c: f64,
}

impl ViscousDamping {
    /// Coefficient `c >= 0` (N s/m, or the unit of the equation it enters).
    ///
    /// # Errors
    ///
    /// [`crate::Error::NotFinite`] / [`crate::Error::Negative`] (`c`).
    pub fn new(c: f64) -> Result<Self> {
        Ok(Self {
            c: check::non_negative("c", c)?,
        })
    }
    /// The coefficient.
    pub fn coefficient(&self) -> f64 {
        self.c
    }
    /// Force `c v`.
    #[inline]
    pub fn force(&self, velocity: f64) -> f64 {
        self.c * velocity
    }
}

/// Contact damping `α g(δ) δ̇` (Eq. 2.15): acts only while the teeth are in contact.
/// Eq. 2.10 prints `α δ δ̇`; the model equation Eq. 2.15 uses `g(δ)`, which is what is
/// implemented.
///
/// # Example
///
/// ```
/// use geardyn::mesh::{Backlash, ContactDamping};
///
/// let (b, d) = (Backlash::new(1.0e-3)?, ContactDamping::new(10.0)?);
/// assert_eq!(d.force(b.g(0.5e-3), 3.0), 0.0); // inside the gap: no damping
/// assert!((d.force(b.g(2.0e-3), 3.0) - 10.0 * 1.0e-3 * 3.0).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDamping {
    alpha: f64,
}

impl ContactDamping {
    /// Coefficient `α >= 0`.
    ///
    /// # Errors
    ///
    /// [`crate::Error::NotFinite`] / [`crate::Error::Negative`] (`alpha`).
    pub fn new(alpha: f64) -> Result<Self> {
        Ok(Self {
            alpha: check::non_negative("alpha", alpha)?,
        })
    }
    /// The coefficient.
    pub fn coefficient(&self) -> f64 {
        self.alpha
    }
    /// Force `α g v` given the dead-zone value `g = g(δ)`.
    #[inline]
    pub fn force(&self, g: f64, velocity: f64) -> f64 {
        self.alpha * g * velocity
    }
}
