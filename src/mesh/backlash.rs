use crate::error::Result;

/// Backlash dead zone `g(δ)` with half-gap `b` (Eqs. 2.17, 3.9, 4.50) and its potential
/// `G(δ) = ∫₀^δ g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backlash {
    half_gap: f64,
}

impl Backlash {
    /// Half-gap `b >= 0` (m); `b = 0` is a pair without backlash (`g(δ) = δ`).
    pub fn new(half_gap: f64) -> Result<Self> {
        todo!()
    }
    /// The half-gap `b`.
    pub fn half_gap(&self) -> f64 {
        self.half_gap
    }
    /// `g(δ)`: `δ − b` above the gap, `0` inside, `δ + b` below (branch-free).
    #[inline]
    pub fn g(&self, delta: f64) -> f64 {
        todo!()
    }
    /// The potential `G(δ)`: `(δ ∓ b)²/2` outside the gap, 0 inside.
    #[inline]
    pub fn potential(&self, delta: f64) -> f64 {
        todo!()
    }
    /// `g'(δ)`: 1 outside the gap, 0 inside.
    #[inline]
    pub fn slope(&self, delta: f64) -> f64 {
        todo!()
    }
    /// Whether teeth are in contact (`|δ| > b`).
    #[inline]
    pub fn in_contact(&self, delta: f64) -> bool {
        todo!()
    }
}
