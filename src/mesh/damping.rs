use crate::check;
use crate::error::Result;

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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ViscousDamping {
    c: f64,
}

impl ViscousDamping {
    /// Coefficient `c >= 0` (N s/m, or the unit of the equation it enters).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`c`).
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

/// How contact damping depends on the mesh deflection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContactForm {
    /// `α |g(δ)| δ̇` (default): proportional to the penetration on either flank, so it
    /// always dissipates.
    #[default]
    Dissipative,
    /// `α g(δ) δ̇`, Eq. 2.15 taken literally: on the back flank (`δ < −b`, `g < 0`) the term
    /// changes sign and feeds energy in.
    Literal,
}

/// Contact damping `α |g(δ)| δ̇` (Eq. 2.15, corrected): acts only while the teeth are in
/// contact, proportional to the penetration.
///
/// Eq. 2.10 prints `α δ δ̇`; the model equation Eq. 2.15 uses `α g(δ) δ̇`, which vanishes in
/// the gap as a contact force must but changes sign on the back flank, where `g(δ) < 0`:
/// there it would be negative damping. The default [`ContactForm::Dissipative`] uses
/// `|g(δ)|`; [`ContactForm::Literal`] keeps the printed form (`docs/errata.md`).
///
/// # Example
///
/// ```
/// use geardyn::mesh::{Backlash, ContactDamping, ContactForm};
///
/// let (b, d) = (Backlash::new(1.0e-3)?, ContactDamping::new(10.0)?);
/// assert_eq!(d.force(b.g(0.5e-3), 3.0), 0.0); // inside the gap: no damping
/// assert!((d.force(b.g(2.0e-3), 3.0) - 10.0 * 1.0e-3 * 3.0).abs() < 1e-15);
/// // back flank: still opposes the motion
/// assert!(d.force(b.g(-2.0e-3), 3.0) > 0.0);
/// assert!(d.with_form(ContactForm::Literal).force(b.g(-2.0e-3), 3.0) < 0.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDamping {
    alpha: f64,
    form: ContactForm,
}

impl ContactDamping {
    /// Coefficient `α >= 0`, dissipative form.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`alpha`).
    pub fn new(alpha: f64) -> Result<Self> {
        Ok(Self {
            alpha: check::non_negative("alpha", alpha)?,
            form: ContactForm::Dissipative,
        })
    }
    /// Choose the form (default [`ContactForm::Dissipative`]).
    pub fn with_form(self, form: ContactForm) -> Self {
        Self { form, ..self }
    }
    /// The coefficient.
    pub fn coefficient(&self) -> f64 {
        self.alpha
    }
    /// The form.
    pub fn form(&self) -> ContactForm {
        self.form
    }
    /// Force `α |g| v` (or `α g v` in the literal form) given the dead-zone value `g = g(δ)`.
    #[inline]
    pub fn force(&self, g: f64, velocity: f64) -> f64 {
        let g = match self.form {
            ContactForm::Dissipative => g.abs(),
            ContactForm::Literal => g,
        };
        self.alpha * g * velocity
    }
}

/// The stored form of a [`ViscousDamping`], read back through its constructor.
#[cfg(feature = "serde")]
mod stored {
    use super::*;

    #[derive(serde::Deserialize)]
    pub(super) struct Raw {
        c: f64,
    }

    crate::serde_io::constructed_deserialize!(ViscousDamping, Raw, "damping", |r| {
        ViscousDamping::new(r.c)
    });
}
