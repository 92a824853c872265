//! Grid path integration (Eq. 4.8, Naess's PI method): the phase-plane grid and its
//! density ([`density`]), the sparse transition operators ([`operator`]) and the solver
//! that steps a density with them ([`solver`]); the options are here.

use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};
use crate::excitation::Harmonic;
use crate::limits::{DEFAULT_MAX_STEPS, MAX_SUBSTEPS};
#[cfg(doc)]
use crate::system::Linearise;
use crate::system::State;

mod density;
mod operator;
mod solver;

pub use density::{Density, PhaseGrid};
pub use solver::{FirstPassage, PathIntegration, PiRunReport, PiState, StepReport};

/// How the density is interpolated between nodes at the foot of a backward
/// characteristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum DensityInterpolation {
    /// Bilinear: 4 non-negative weights; non-negativity is automatic; second order,
    /// numerically diffusive.
    Linear,
    /// Bicubic convolution (Keys, `a = −1/2`): 16 weights, third order. Negative node
    /// values it may produce are set to zero and reported.
    #[default]
    Cubic,
}

/// How the Jacobian `|det Dm⁻¹|` of the backward flow is evaluated at each foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Jacobian {
    /// Central differences of `m⁻¹` (four extra backward integrations per foot). Valid for
    /// any drift.
    #[default]
    Differences,
    /// Liouville's formula, `|det Dm⁻¹| = exp(∫_{t}^{t+Δt} λ_G1 ds)` along the backward
    /// path (Simpson's rule on every RK4 sub-step; `λ_G1` from
    /// [`Linearise::linearise`]). Exact when `∂a/∂ẋ = −λ_G1`, i.e. when the velocity
    /// coefficient does not depend on the state and the restoring term not on `ẋ` (as for
    /// [`crate::system::FrictionCoefficients`], `WenYang`, a Duffing oscillator with
    /// constant damping); 2.3 times cheaper to build on the Chapter 4 model.
    Liouville,
}

/// How the drift depends on time, which decides how many transition operators are built.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Timing {
    /// The drift does not depend on time: one operator, reused every step.
    Autonomous,
    /// The drift is periodic in time with this period (TVMS, `f1 cos φt` with commensurate
    /// periods): one operator per phase step `t0 + mΔt`, `m < T/Δt`, reused every period.
    Periodic {
        /// The period `T` (a multiple of the step).
        period: f64,
    },
}

/// Options of [`PathIntegration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiOptions {
    interpolation: DensityInterpolation,
    substeps: usize,
    max_steps: usize,
    min_sigma_ratio: f64,
    max_mass_loss: f64,
    width: f64,
    jacobian: Jacobian,
    forcing: Option<Harmonic>,
    about: Option<State<2>>,
}

impl Default for PiOptions {
    fn default() -> Self {
        Self {
            interpolation: DensityInterpolation::Cubic,
            substeps: 2,
            max_steps: DEFAULT_MAX_STEPS,
            min_sigma_ratio: 0.5,
            max_mass_loss: 1e-2,
            width: 6.0,
            jacobian: Jacobian::Differences,
            forcing: None,
            about: None,
        }
    }
}

impl PiOptions {
    /// Default options: cubic interpolation, 2 RK4 sub-steps per step, short-time σ of ẋ
    /// at least 0.5 × `Δẋ`, at most 1 % of the mass lost per step, kernel cut at 6σ,
    /// central-difference Jacobian, no additive forcing, a budget of
    /// [`DEFAULT_MAX_STEPS`] steps per [`PathIntegration::advance`].
    pub fn new() -> Self {
        Self::default()
    }
    /// The interpolation.
    pub fn interpolation(self, interpolation: DensityInterpolation) -> Self {
        Self {
            interpolation,
            ..self
        }
    }
    /// RK4 sub-steps per PI step for the backward characteristics (`1 ..=`
    /// [`MAX_SUBSTEPS`]).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`substeps`) for 0, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) above [`MAX_SUBSTEPS`].
    pub fn substeps(self, substeps: usize) -> Result<Self> {
        if substeps == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "substeps",
                value: 0,
                min: 1,
            }));
        }
        check::size("substeps", substeps, MAX_SUBSTEPS)?;
        Ok(Self { substeps, ..self })
    }
    /// The step budget of one [`PathIntegration::advance`] (`>= 1`; default
    /// [`DEFAULT_MAX_STEPS`]): more steps are refused before the first.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }
    /// The smallest admissible ratio of the short-time standard deviation of `ẋ` to `Δẋ`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`min_sigma_ratio`).
    pub fn min_sigma_ratio(self, ratio: f64) -> Result<Self> {
        Ok(Self {
            min_sigma_ratio: check::positive("min_sigma_ratio", ratio)?,
            ..self
        })
    }
    /// The largest admissible mass loss in one step (before renormalisation).
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`max_mass_loss`) outside `(0, 1]`.
    pub fn max_mass_loss(self, loss: f64) -> Result<Self> {
        check::in_range(
            "max_mass_loss",
            loss,
            f64::MIN_POSITIVE,
            1.0,
            true,
            "(0, 1]",
        )?;
        Ok(Self {
            max_mass_loss: loss,
            ..self
        })
    }
    /// How the Jacobian of the backward flow is evaluated (default
    /// [`Jacobian::Differences`]).
    pub fn jacobian(self, jacobian: Jacobian) -> Self {
        Self { jacobian, ..self }
    }
    /// An additive harmonic force `h(t) = a cos(ωt + φ)` on the velocity equation, applied
    /// by Strang splitting around each transition step, so that the operators need only
    /// the period of the rest of the drift (see [`PathIntegration`], *Additive harmonic
    /// forcing*).
    pub fn forcing(self, forcing: Harmonic) -> Self {
        Self {
            forcing: Some(forcing),
            about: None,
            ..self
        }
    }
    /// The same force applied instead by variation of constants, exact for a linear
    /// oscillator at any step: each step translates the density by the forced response
    /// over the step of the oscillator linearised about the state `about = (x, ẋ)`, made
    /// of kicks along `ẋ` around the transition step (see [`PathIntegration`], *Additive
    /// harmonic forcing*). Use it when `ω_n Δt` is not small, where the Strang splitting
    /// of [`Self::forcing`] scales the response by `(θ/2) cot(θ/2)`, `θ = ω_n Δt`. For a
    /// backlash model, linearise about a state in contact.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`about`) for a NaN or infinite component.
    pub fn forcing_linearised(self, forcing: Harmonic, about: State<2>) -> Result<Self> {
        for &a in about.iter() {
            check::finite("about", a)?;
        }
        Ok(Self {
            forcing: Some(forcing),
            about: Some(about),
            ..self
        })
    }
    /// The additive harmonic force, if any.
    pub fn forcing_term(&self) -> Option<Harmonic> {
        self.forcing
    }
    /// The state the forcing is linearised about ([`Self::forcing_linearised`]); `None`
    /// for the Strang splitting or no forcing.
    pub fn forcing_linearisation(&self) -> Option<State<2>> {
        self.about
    }
    /// Where the Gaussian kernel is cut, in standard deviations (`>= 3`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`width`) below 3 or above 12.
    pub fn width(self, width: f64) -> Result<Self> {
        check::in_range("width", width, 3.0, 12.0, true, "[3, 12]")?;
        Ok(Self { width, ..self })
    }
}
