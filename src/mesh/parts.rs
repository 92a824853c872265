use super::{Backlash, ContactDamping, ViscousDamping};

/// The mesh of a gear pair: the stiffness `k` (indexed by time or the pinion angle), the
/// damping and the backlash dead zone `g` (Eqs. 2.5–2.13, 3.5–3.10), held by every pair
/// model of [`crate::system`] and read through its `mesh()`.
///
/// ```
/// use geardyn::excitation::Constant;
/// use geardyn::mesh::{Backlash, ConstantStiffness, MeshStiffness, ViscousDamping};
/// use geardyn::system::WenYang;
///
/// let pair = WenYang::new(
///     ConstantStiffness::new(4.0e8)?,
///     ViscousDamping::new(2.0e3)?,
///     Backlash::new(5.0e-5)?,
///     Constant::new(3.0e4)?,
/// );
/// let mesh = pair.mesh();
/// assert_eq!(mesh.stiffness().mean(), 4.0e8);
/// assert_eq!(mesh.damping().coefficient(), 2.0e3);
/// assert_eq!(mesh.backlash().half_gap(), 5.0e-5);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh<K, D = ViscousDamping> {
    pub(crate) stiffness: K,
    pub(crate) damping: D,
    pub(crate) backlash: Backlash,
}

impl<K, D: Copy> Mesh<K, D> {
    /// A mesh from validated parts.
    pub fn new(stiffness: K, damping: D, backlash: Backlash) -> Self {
        Self {
            stiffness,
            damping,
            backlash,
        }
    }
    /// The mesh stiffness.
    pub fn stiffness(&self) -> &K {
        &self.stiffness
    }
    /// The damping.
    pub fn damping(&self) -> D {
        self.damping
    }
    /// The backlash.
    pub fn backlash(&self) -> Backlash {
        self.backlash
    }
}

impl<K> Mesh<K, ViscousDamping> {
    /// The mesh force `k g(δ) + c δ̇` at stiffness `k`.
    #[inline]
    pub(crate) fn force(&self, k: f64, delta: f64, delta_dot: f64) -> f64 {
        k * self.backlash.g(delta) + self.damping.force(delta_dot)
    }
}

impl<K> Mesh<K, ContactDamping> {
    /// The contact force `F + G = k g(δ) + α g(δ) δ̇` at stiffness `k` (Eqs. 2.5–2.6).
    #[inline]
    pub(crate) fn force(&self, k: f64, delta: f64, delta_dot: f64) -> f64 {
        let g = self.backlash.g(delta);
        k * g + self.damping.force(g, delta_dot)
    }
}
