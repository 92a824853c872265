use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};

use super::next_on_lattice;

/// The geometric factors `q1, q2, q3` of Eqs. 2.12–2.14 (1/kg).
///
/// The fields are public for reading; [`Friction::new`] re-validates whatever it is
/// given, so a hand-built value cannot bypass the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionFactors {
    /// `q1` (Eq. 2.12).
    pub q1: f64,
    /// `q2` (Eq. 2.13).
    pub q2: f64,
    /// `q3` (Eq. 2.14).
    pub q3: f64,
}

impl FrictionFactors {
    /// Factors, all finite, `q3 > 0`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`q1`, `q2`, `q3`); [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`q3`).
    pub fn new(q1: f64, q2: f64, q3: f64) -> Result<Self> {
        check::finite("q1", q1)?;
        check::finite("q2", q2)?;
        check::positive("q3", q3)?;
        Ok(Self { q1, q2, q3 })
    }
}

/// How the roll angle enters the friction factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RollAngle {
    /// Wrapped to the current mesh cycle `[0, φn)` (default): the contact point returns to
    /// the start of the line of action every mesh period.
    #[default]
    Wrapped,
    /// Unbounded, as Eq. 2.16 is printed; `Q` grows without limit.
    Literal,
}

/// Sliding friction `F_f = μ (F + G)` through the factor
/// `Q(θ1) = q3 + s(θ1) μ (q1 + θ1 q2)` (Eqs. 2.5, 2.16), with `θ1` the pinion roll
/// angle within the mesh cycle and `s = ±1` the sliding direction (always +1 unless the
/// pitch-point reversal is enabled).
///
/// As implemented: `θw = θ1 rem_euclid φn` ([`RollAngle::Wrapped`], default) or `θw = θ1`
/// ([`RollAngle::Literal`], Eq. 2.16 as printed); `Q(θ1) = q3 + s μ (q1 + θw q2)` (1/kg),
/// with `s = −1` for `(θ1 rem_euclid φn) < θ*` and `+1` otherwise when the pitch-point
/// reversal at roll angle `θ*` is on, `s = +1` when it is off (the thesis's single
/// friction direction). `Q` jumps at every cycle end `n φn` (wrapped) and, with the
/// reversal, at `n φn + θ*`; [`Friction::next_jump`] returns these points.
///
/// Construction checks that `Q > 0` over a whole mesh cycle for the wrapped roll angle,
/// so the effective stiffness `Q K` never changes sign; with the literal roll angle `Q`
/// is unbounded (and changes sign for large `θ1` if `q2 < 0`), which is the point of
/// offering it only for reproduction.
///
/// # Example
///
/// ```
/// use geardyn::mesh::{DiscPair, DiscPairInputs, Friction};
///
/// let pair = DiscPair::new(DiscPairInputs {
///     density: 7800.0,
///     youngs_modulus: 2.068e11,
///     poisson_ratio: 0.3,
///     pitch_radius_pinion: 0.020,
///     pitch_radius_gear: 0.080,
///     pressure_angle: 20.0_f64.to_radians(),
///     teeth_pinion: 20,
///     teeth_gear: 80,
///     face_width: 0.010,
///     backlash: 5.0e-5,
/// })?;
/// let q = pair.friction_factors();
/// let fr = Friction::new(0.04, q, pair.mesh_angle())?;
/// let phi_n = pair.mesh_angle();
/// // wrapped: the same Q one mesh cycle later
/// assert!((fr.q_factor(0.1) - fr.q_factor(0.1 + 7.0 * phi_n)).abs() < 1e-9);
/// assert!((fr.q_factor(0.0) - (q.q3 + 0.04 * q.q1)).abs() < 1e-12);
/// // with the pitch-point reversal, Q is q3 − μ(…) before the pitch point
/// let rev = fr.with_pitch_reversal(pair.pitch_roll_angle())?;
/// assert!((rev.q_factor(0.0) - (q.q3 - 0.04 * q.q1)).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    mu: f64,
    factors: FrictionFactors,
    mesh_angle: f64,
    roll: RollAngle,
    pitch_angle: Option<f64>,
}

impl Friction {
    /// Coefficient `μ >= 0`, factors, mesh angle `φn > 0` (rad, `2π/Z1`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`mu`); the errors of
    /// [`FrictionFactors::new`]; [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive)
    /// (`mesh_angle`); [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`mu`) if `Q` is not finite and positive
    /// over a mesh cycle.
    pub fn new(mu: f64, factors: FrictionFactors, mesh_angle: f64) -> Result<Self> {
        check::non_negative("mu", mu)?;
        let factors = FrictionFactors::new(factors.q1, factors.q2, factors.q3)?;
        check::positive("mesh_angle", mesh_angle)?;
        let fr = Self {
            mu,
            factors,
            mesh_angle,
            roll: RollAngle::Wrapped,
            pitch_angle: None,
        };
        fr.check_positive()?;
        Ok(fr)
    }

    /// `Q > 0` at the ends of each piece of a wrapped cycle (`Q` is affine on each piece).
    fn check_positive(&self) -> Result<()> {
        let FrictionFactors { q1, q2, q3 } = self.factors;
        let q = |s: f64, th: f64| q3 + s * self.mu * (q1 + th * q2);
        let p = self.pitch_angle.unwrap_or(0.0);
        // s = +1 on [θ*, φn]; s = −1 on [0, θ*] when θ* > 0
        let ends = [
            q(1.0, p),
            q(1.0, self.mesh_angle),
            if p > 0.0 { q(-1.0, 0.0) } else { q3 },
            if p > 0.0 { q(-1.0, p) } else { q3 },
        ];
        for value in ends {
            let positive = value > 0.0 && value.is_finite();
            if !positive {
                return Err(Error::Config(ConfigError::OutOfRange {
                    name: "mu",
                    value: self.mu,
                    range: "Q(θ1) = q3 ± μ(q1 + θ1 q2) finite and > 0 over a mesh cycle",
                }));
            }
        }
        Ok(())
    }

    /// Choose how the roll angle enters (default [`RollAngle::Wrapped`]).
    pub fn with_roll_angle(self, roll: RollAngle) -> Self {
        Self { roll, ..self }
    }
    /// Reverse the sliding direction at the pitch point, reached at roll angle
    /// `pitch_angle ∈ [0, φn)` within each mesh cycle: `s = −1` before it, `+1` after.
    ///
    /// Use [`super::DiscPair::pitch_roll_angle`] for a disc pair.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`pitch_angle`) outside `[0, φn)`;
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`mu`) if `Q` is no longer positive over a mesh cycle.
    pub fn with_pitch_reversal(self, pitch_angle: f64) -> Result<Self> {
        check::in_range(
            "pitch_angle",
            pitch_angle,
            0.0,
            self.mesh_angle,
            false,
            "[0, mesh_angle)",
        )?;
        let fr = Self {
            pitch_angle: Some(pitch_angle),
            ..self
        };
        fr.check_positive()?;
        Ok(fr)
    }
    /// μ.
    pub fn coefficient(&self) -> f64 {
        self.mu
    }
    /// The factors.
    pub fn factors(&self) -> FrictionFactors {
        self.factors
    }
    /// φn.
    pub fn mesh_angle(&self) -> f64 {
        self.mesh_angle
    }
    /// How the roll angle enters.
    pub fn roll_angle(&self) -> RollAngle {
        self.roll
    }
    /// The pitch-point roll angle, if reversal is on.
    pub fn pitch_angle(&self) -> Option<f64> {
        self.pitch_angle
    }
    /// `Q(θ1) = q3 + s μ (q1 + θw q2)` at pinion angle `θ1` (rad; Eq. 2.16), `θw` the
    /// wrapped or literal roll angle, `s` the sliding direction.
    #[inline]
    pub fn q_factor(&self, theta1: f64) -> f64 {
        let wrapped = theta1.rem_euclid(self.mesh_angle);
        let th = match self.roll {
            RollAngle::Wrapped => wrapped,
            RollAngle::Literal => theta1,
        };
        let sign = match self.pitch_angle {
            Some(p) if wrapped < p => -1.0,
            _ => 1.0,
        };
        let FrictionFactors { q1, q2, q3 } = self.factors;
        q3 + sign * self.mu * (q1 + th * q2)
    }
    /// The first pinion angle strictly after `theta1` at which `Q` jumps (a cycle end with
    /// the wrapped roll angle, or the pitch point); `None` if it never does.
    ///
    /// Wrapped: the next of `n φn` (and `n φn + θ*` with the reversal). Literal: `None`
    /// without the reversal (or with `θ* = 0`, where `s` never changes); with it, the next
    /// of `n φn + θ*` and `n φn` (where `s` returns to −1). O(1); the result is strictly
    /// greater than `theta1`; `None` for a non-finite `theta1`.
    #[inline]
    pub fn next_jump(&self, theta1: f64) -> Option<f64> {
        let pitch = match self.pitch_angle {
            Some(p) if p > 0.0 => next_on_lattice(theta1, self.mesh_angle, p),
            _ => None,
        };
        let cycle_end = match (self.roll, pitch) {
            (RollAngle::Literal, None) => return None,
            _ => next_on_lattice(theta1, self.mesh_angle, 0.0)?,
        };
        Some(match pitch {
            Some(p) => p.min(cycle_end),
            None => cycle_end,
        })
    }
}

impl Friction {
    /// The roll angle `θw` that enters the friction arm and factor at pinion angle `θ1`
    /// (wrapped to `[0, φn)` or literal) and the sliding direction `s = ±1`.
    #[inline]
    pub fn sliding(&self, theta1: f64) -> (f64, f64) {
        let roll = match self.roll {
            RollAngle::Wrapped => theta1.rem_euclid(self.mesh_angle),
            RollAngle::Literal => theta1,
        };
        let sign = match self.pitch_angle {
            Some(p) if theta1.rem_euclid(self.mesh_angle) < p => -1.0,
            _ => 1.0,
        };
        (roll, sign)
    }
}
