use crate::error::Result;

/// Constant viscous mesh damping `c δ̇` (Eqs. 2.21, 3.6, 4.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousDamping {
    c: f64,
}

impl ViscousDamping {
    /// Coefficient `c >= 0`.
    pub fn new(c: f64) -> Result<Self> {
        todo!()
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDamping {
    alpha: f64,
}

impl ContactDamping {
    /// Coefficient `α >= 0`.
    pub fn new(alpha: f64) -> Result<Self> {
        todo!()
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
