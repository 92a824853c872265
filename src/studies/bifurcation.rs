//! Bifurcation diagrams: systems built from a parameter by a closure, each sampled by a
//! stroboscopic section ([`crate::analysis::Stroboscopic`]).

use crate::analysis::{Section, Stroboscopic};
use crate::check;
use crate::error::Result;
use crate::integrate::DormandPrinceOptions;
use crate::system::{State, System};

/// A bifurcation diagram over one parameter from stroboscopic sections: for each
/// parameter value `p` a system is built, integrated past the section's skipped periods
/// (the transient) and sampled at the section times.
///
/// By default every parameter starts from the same `(t0, x0)`; with
/// [`Bifurcation::continuation`] each starts from the last section state of the previous
/// one (following a branch; consistent when the phase is 0 and the system is periodic
/// with the section's period, so that the state is re-used at the same phase).
///
/// # Example
///
/// ```
/// use geardyn::analysis::Stroboscopic;
/// use geardyn::studies::Bifurcation;
/// use geardyn::integrate::DormandPrinceOptions;
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Forced { f: f64 }
/// impl System<2> for Forced {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = self.f * t.cos() - 0.5 * x[1] - 4.0 * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
///
/// let strobe = Stroboscopic::new(2.0 * std::f64::consts::PI, 4)?.skip(30);
/// let diagram = Bifurcation::new(strobe).run(
///     &[1.0, 2.0],
///     |f| Ok(Forced { f }),
///     0.0,
///     State::<2>::zeros(),
///     DormandPrinceOptions::default(),
/// )?;
/// // linear: one point per parameter, proportional to the forcing
/// let x1 = diagram[0].section.states[3][0];
/// let x2 = diagram[1].section.states[3][0];
/// assert!((x2 - 2.0 * x1).abs() < 1e-5);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bifurcation {
    section: Stroboscopic,
    continuation: bool,
}

/// The section points at one parameter value of a [`Bifurcation`] diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationSlice<const N: usize> {
    /// The parameter value.
    pub parameter: f64,
    /// The stroboscopic section there.
    pub section: Section<N>,
}

impl Bifurcation {
    /// A diagram sampled by `section` at each parameter.
    pub fn new(section: Stroboscopic) -> Self {
        Self {
            section,
            continuation: false,
        }
    }
    /// Start each parameter from the last section state of the previous one.
    pub fn continuation(self, on: bool) -> Self {
        Self {
            continuation: on,
            ..self
        }
    }
    /// Build and integrate a system for every parameter in `params` (in order).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`parameter`) for a non-finite parameter, any error of
    /// `build`, and those of [`Stroboscopic::section`].
    pub fn run<S, F, const N: usize>(
        &self,
        params: &[f64],
        build: F,
        t0: f64,
        x0: State<N>,
        options: DormandPrinceOptions,
    ) -> Result<Vec<BifurcationSlice<N>>>
    where
        S: System<N>,
        F: Fn(f64) -> Result<S>,
    {
        let mut out = Vec::with_capacity(params.len());
        let mut start = x0;
        for &p in params {
            check::finite("parameter", p)?;
            let system = build(p)?;
            let section = self.section.section(&system, t0, start, options)?;
            if self.continuation {
                if let Some(last) = section.states.last() {
                    start = *last;
                }
            }
            out.push(BifurcationSlice {
                parameter: p,
                section,
            });
        }
        Ok(out)
    }
}
