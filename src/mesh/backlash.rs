use crate::check;
use crate::error::Result;
use crate::special::normal_cdf;

/// Backlash dead zone `g(δ)` with half-gap `b` (Eqs. 2.17, 3.9, 4.50) and its potential
/// `G(δ) = ∫₀^δ g`.
///
/// `g(δ) = δ − b` for `δ > b`, `0` for `|δ| <= b`, `δ + b` for `δ < −b` (m), evaluated
/// branch-free as `δ − clamp(δ, −b, b)`. `G(δ) = g(δ)²/2` (m²), which is `(δ ∓ b)²/2`
/// outside the gap and 0 inside; `G' = g`, `G >= 0`.
///
/// # Example
///
/// ```
/// use geardyn::mesh::Backlash;
///
/// let b = Backlash::new(5.0e-5)?; // Table 2.1: b = 0.05 mm
/// assert_eq!(b.g(3.0e-5), 0.0);
/// assert!((b.g(1.0e-4) - 5.0e-5).abs() < 1e-20);
/// assert!((b.g(-1.0e-4) + 5.0e-5).abs() < 1e-20);
/// assert!((b.potential(1.0e-4) - 0.5 * 2.5e-9).abs() < 1e-24);
/// assert!(b.in_contact(-1.0e-4) && !b.in_contact(5.0e-5));
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Backlash {
    half_gap: f64,
}

impl Backlash {
    /// Half-gap `b >= 0` (m); `b = 0` is a pair without backlash (`g(δ) = δ`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`half_gap`).
    pub fn new(half_gap: f64) -> Result<Self> {
        Ok(Self {
            half_gap: check::non_negative("half_gap", half_gap)?,
        })
    }
    /// The half-gap `b`.
    pub fn half_gap(&self) -> f64 {
        self.half_gap
    }
    /// `g(δ)`: `δ − b` above the gap, `0` inside, `δ + b` below (branch-free; Eq. 2.17).
    #[inline]
    pub fn g(&self, delta: f64) -> f64 {
        delta - delta.clamp(-self.half_gap, self.half_gap)
    }
    /// The potential `G(δ)`: `(δ ∓ b)²/2` outside the gap, 0 inside.
    #[inline]
    pub fn potential(&self, delta: f64) -> f64 {
        let g = self.g(delta);
        0.5 * g * g
    }
    /// `g'(δ)`: 1 outside the gap, 0 inside (0 at `|δ| = b`).
    #[inline]
    pub fn slope(&self, delta: f64) -> f64 {
        f64::from(u8::from(self.in_contact(delta)))
    }
    /// Whether teeth are in contact (`|δ| > b`).
    #[inline]
    pub fn in_contact(&self, delta: f64) -> bool {
        delta.abs() > self.half_gap
    }
    /// The Gaussian expectations of the dead zone for `δ ~ N(m, s²)`:
    /// `(E[g(δ)], E[g'(δ)])`, the restoring term and the equivalent stiffness factor of
    /// statistical linearisation (Section 1 of `docs/chapter4.md`).
    ///
    /// With `a = (m − b)/s`, `c = (m + b)/s`, φ, Φ the standard normal pdf and cdf:
    /// `E[g] = (m − b) Φ(a) + s φ(a) + (m + b) Φ(−c) − s φ(c)`,
    /// `E[g'] = P(|δ| > b) = Φ(a) + Φ(−c)`. For `s = 0` (a deterministic state) they are
    /// `g(m)` and `g'(m)`; for `b = 0`, `(m, 1)` exactly.
    ///
    /// ```
    /// use geardyn::mesh::Backlash;
    /// let (g, d) = Backlash::new(0.0)?.gaussian_moments(3.0, 2.0);
    /// assert_eq!((g, d), (3.0, 1.0));
    /// // far outside the gap the dead zone is a shift: E[g] = m − b, E[g'] = 1
    /// let (g, d) = Backlash::new(1.0)?.gaussian_moments(30.0, 1.0);
    /// assert!((g - 29.0).abs() < 1e-12 && (d - 1.0).abs() < 1e-15);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn gaussian_moments(&self, m: f64, s: f64) -> (f64, f64) {
        let b = self.half_gap;
        if b == 0.0 {
            return (m, 1.0);
        }
        if !(s > 0.0) {
            let g = m - m.clamp(-b, b);
            return (g, f64::from(u8::from(m.abs() > b)));
        }
        let a = (m - b) / s;
        let c = (m + b) / s;
        let (pa, pc) = (normal_cdf(a), normal_cdf(-c));
        let dens = |z: f64| (-0.5 * z * z).exp() * 0.398_942_280_401_432_7;
        let g = (m - b) * pa + s * dens(a) + (m + b) * pc - s * dens(c);
        (g, pa + pc)
    }
}

/// The stored form of a [`Backlash`], read back through its constructor.
#[cfg(feature = "serde")]
mod stored {
    use super::*;

    #[derive(serde::Deserialize)]
    pub(super) struct Raw {
        half_gap: f64,
    }

    crate::serde_io::constructed_deserialize!(Backlash, Raw, "backlash", |r| Backlash::new(
        r.half_gap
    ));
}
