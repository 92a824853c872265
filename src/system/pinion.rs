use crate::check;
use crate::error::Result;
use crate::mesh::MeshStiffness;

/// A pinion turning at a constant nominal speed: `θ1(t) = θ1(0) + ω1 t`.
///
/// This is the default law for the roll angle of Chapter 2's friction model and of
/// Chapter 4's case study: it fixes the mesh period `φn / ω1` and makes every stiffness
/// switch and friction jump a known time.
///
/// ```
/// use geardyn::system::KinematicPinion;
/// let p = KinematicPinion::new(0.0, 40.0 * std::f64::consts::PI)?;
/// assert!((p.angle(0.5) - 20.0 * std::f64::consts::PI).abs() < 1e-12);
/// assert!((p.time_at(p.angle(0.25)) - 0.25).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicPinion {
    initial_angle: f64,
    speed: f64,
}

impl KinematicPinion {
    /// Initial angle `θ1(0)` (rad, finite) and speed `ω1 > 0` (rad/s).
    pub fn new(initial_angle: f64, speed: f64) -> Result<Self> {
        check::finite("initial_angle", initial_angle)?;
        check::positive("speed", speed)?;
        Ok(Self {
            initial_angle,
            speed,
        })
    }
    /// `θ1(0)`.
    pub fn initial_angle(&self) -> f64 {
        self.initial_angle
    }
    /// `ω1`.
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// `θ1(t)`.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        self.initial_angle + self.speed * t
    }
    /// The time at which the pinion reaches `angle`.
    #[inline]
    pub fn time_at(&self, angle: f64) -> f64 {
        (angle - self.initial_angle) / self.speed
    }
    /// The first time strictly after `t` at which an angle-indexed stiffness switches,
    /// or `None`.
    pub(crate) fn next_switch_time<K: MeshStiffness>(&self, stiffness: &K, t: f64) -> Option<f64> {
        let s = stiffness.next_switch(self.angle(t))?;
        Some(super::discontinuity::next_after(t, self.time_at(s)))
    }
    /// The first time strictly after `t` at which an angle-indexed stiffness switches or
    /// the friction factor jumps (the pitch point), or `None`.
    pub(crate) fn next_mesh_event<K: MeshStiffness>(
        &self,
        stiffness: &K,
        friction: &crate::mesh::Friction,
        t: f64,
    ) -> Option<f64> {
        let jump = friction
            .next_jump(self.angle(t))
            .map(|a| super::discontinuity::next_after(t, self.time_at(a)));
        super::earliest(self.next_switch_time(stiffness, t), jump)
    }
}
