use crate::error::{check, Result};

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
pub struct Backlash {
    half_gap: f64,
}

impl Backlash {
    /// Half-gap `b >= 0` (m); `b = 0` is a pair without backlash (`g(δ) = δ`).
    ///
    /// # Errors
    ///
    /// [`crate::Error::NotFinite`] / [`crate::Error::Negative`] (`half_gap`).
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
}
