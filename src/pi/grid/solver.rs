//! The path-integration solver: operators built once, a density stepped with them.

use super::operator::{build, stencil, Operator, ROWS_PER_BLOCK};
#[cfg(doc)]
use super::DensityInterpolation;
use super::{Density, PhaseGrid, PiOptions, Timing};
use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::excitation::Harmonic;
use crate::limits::MAX_OPERATOR_WEIGHTS;
#[cfg(doc)]
use crate::limits::{MAX_KERNEL_FEET, MAX_SAMPLES};
use crate::system::Linearise;

/// Grid path integration (Eq. 4.8 solved numerically, Naess's PI method), for any
/// [`Linearise`] — the backlash and any other nonlinearity kept.
///
/// # The step
///
/// Over a step `Δt` the state moves as `X' = m(X) + η`: `m` the deterministic flow of the
/// drift (RK4, sub-stepped, landing on the system's discontinuities) and `η ~ N(0, Q)`,
/// `Q` the exact short-time covariance of the model linearised at the target node
/// ([`crate::pi::transition`]; `≈ r [[Δt³/3, Δt²/2], [Δt²/2, Δt]]`). Then
///
/// `p'(X) = E_η[ p(m⁻¹(X − η)) |det Dm⁻¹(X − η)| ]`,
///
/// with `m⁻¹` evaluated by integrating the drift backward from `X − η` ("inverted"),
/// the Jacobian by central differences of `m⁻¹`, and `p` interpolated at the foot
/// ([`DensityInterpolation`]).
///
/// # The v-marginal trick
///
/// `Q11 = rΔt³/3` is far below any practical `Δx²`, so the 2-D Gaussian is never
/// resolved in `x`. `η` is written as `ζ (κ, 1) + ψ (1, 0)` with `ζ ~ N(0, Q22)`,
/// `κ = Q12/Q22` (≈ Δt/2) and the conditional `ψ ~ N(0, Q11 − Q12²/Q22)` (≈ rΔt³/12).
/// The expectation over `ζ` is the 5-point Gauss–Hermite rule when `σζ < Δẋ`, else a
/// trapezoid rule on nodes no wider than `min(Δẋ, σζ)`
/// (error `~ e^{−2π²}`); over `ψ` likewise when `σψ >= Δx`, by the 3-point Gauss–Hermite
/// rule when `σψ < Δx`, and by its mean only when `σψ < Δx/4` and `ψ` carries less than
/// 1 % of the step's noise energy (`λ_G2 σψ² < 0.01 Q22`; true in the short-time regime
/// `λ_G2 Δt² ≪ 1`, false for a stiff oscillator stepped over a good part of its period,
/// where `λ_G2 Q11 ≈ Q22` and dropping `ψ` would drop half the injected energy).
/// Only `σζ` must be resolved: below `min_sigma_ratio · Δẋ` construction fails with
/// [`ConfigError::GridTooCoarse`](crate::ConfigError::GridTooCoarse).
///
/// # Mass and positivity
///
/// After each step negative node values (cubic interpolation only) are set to zero, the
/// mass before renormalisation is reported ([`StepReport`]) and the density renormalised
/// to 1. A loss above `max_mass_loss` ([`PiOptions`]) — mass leaving the grid — is
/// [`RunError::MassLeftGrid`](crate::RunError::MassLeftGrid), and the state is left unchanged.
///
/// # Periodic coefficients
///
/// With [`Timing::Periodic`] one operator is built per phase step of the period and reused
/// every period; memory is `operators × nonzeros × 12` bytes ([`Self::nonzeros`]). With
/// the `rayon` feature the operators are built, and each step's product applied, in
/// parallel (over blocks of rows; the density is the same bit for bit on any number of
/// threads).
///
/// # Additive harmonic forcing
///
/// A load `f0 + a cos(ωt + φ)` whose period is incommensurate with the period of the
/// rest of the drift (a mesh period) would need a new operator every step. With
/// [`PiOptions::forcing`] the model is
///
/// `ẍ = a(t, x, ẋ) + h(t) + ξ`, `h(t) = a cos(ωt + φ)`,
///
/// with `a(t, x, ẋ)` the drift of the system passed in (the load replaced by its mean,
/// periodic), and a step `[t, t + Δt]` is the Strang splitting
///
/// `p ← K(t, t + Δt/2) p`, `p ← P_m p`, `p ← K(t + Δt/2, t + Δt) p`,
///
/// `P_m` the operator of phase `m` and `K(t1, t2)` the exact flow of the forcing alone
/// (`x` fixed, `dẋ/dt = h(t)`): the translation `p(x, ẋ) ← p(x, ẋ − H)` with `H = ∫_{t1}^{t2} h ds` (closed form),
/// made by interpolation along `ẋ` on each `x` column ([`Self::kick`]). The
/// interpolation ([`DensityInterpolation`]) is shift-invariant, so the kick conserves the
/// mass (except what crosses the edge) and, for the cubic kernel, which reproduces
/// quadratics, the mean moves by exactly `H` and the covariance is unchanged. The
/// splitting is second order in `Δt` for `ω_n Δt ≪ 1`, `ω_n` the natural frequency; for
/// larger `ω_n Δt` the quasi-static response to `h` is scaled by `(θ/2) cot(θ/2)`,
/// `θ = ω_n Δt` (the steady state of kick–rotate–kick): negative beyond `θ = π`.
///
/// With [`PiOptions::forcing_linearised`] the force enters by variation of constants
/// instead. Over a step the linearised forced response translates the state by
///
/// `d = ∫_t^{t+Δt} Φ(t + Δt, s) e₂ h(s) ds = a (cos α z_c − sin α z_s)`, `α = ωt + φ`,
///
/// `Φ` the transition of the oscillator linearised about a fixed state and `z_c`, `z_s`
/// its responses over the step to `e₂ cos ωu` and `e₂ sin ωu` from rest (computed once
/// per operator with `Φ e₂`, RK4 resolving `ω_n` and `ω`, landing on the switches). The
/// step is `p ← K(e₁) p`, `p ← P_m p`, `p ← K(e₂) p` with kicks along `ẋ` chosen so
/// that `Φ (0, e₁) + (0, e₂) = d`: `e₁ = d_x/Φ₁₂`, `e₂ = d_ẋ − Φ₂₂ e₁`, when these
/// kicks are small (undamped, `e₁ ≈ HΔt tan(θ/2)/θ` for a slow force `H`: small for small
/// `θ` and for `θ` a little beyond 3π/2); otherwise the step is `P_m`, then `K(d_ẋ)` and
/// a translation along `x` by `d_x`. For a linear oscillator either is the exact
/// affine step at any `Δt`; for a nonlinear one the error is that of the linearisation,
/// weighted by the force. Kicks along `ẋ` are preferred because the density is usually
/// better resolved in `ẋ` than in `x`, and each interpolated translation with clipping
/// spreads a coarsely resolved density a little.
///
/// ```
/// use geardyn::excitation::Harmonic;
/// use geardyn::nalgebra::Matrix2;
/// use geardyn::pi::{BivariateNormal, Density, PathIntegration, PhaseGrid, PiOptions, Timing};
/// use geardyn::system::{Linearisation, Linearise, State, System};
///
/// // ẍ + 0.5 ẋ + x = 0.3 cos(0.7 t) + ξ, r = 1, from N(0, I) at t = 0.
/// #[derive(Debug)]
/// struct Lin;
/// impl System<2> for Lin {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -0.5 * x[1] - x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
/// impl Linearise for Lin {
///     fn intensity(&self) -> f64 { 1.0 }
///     fn linearise(&self, _t: f64, _x: f64, _v: f64) -> Linearisation {
///         Linearisation { damping: 0.5, stiffness: 1.0 }
///     }
/// }
/// let grid = PhaseGrid::new((-5.0, 5.0), 60, (-5.0, 5.0), 60)?;
/// let opts = PiOptions::new().forcing(Harmonic::new(0.3, 0.7, 0.0)?);
/// let pi = PathIntegration::new(&Lin, grid, 0.0, 0.1, Timing::Autonomous, opts)?;
/// let start = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 1.0))?;
/// let mut st = pi.start(Density::from_normal(grid, &start)?)?;
/// pi.advance(&mut st, 10)?;
/// // The mean follows the forced response from rest: x(1) = 0.11259, ẋ(1) = 0.17864.
/// let m = st.density().mean();
/// assert!((m[0] - 0.11259).abs() < 5e-3 && (m[1] - 0.17864).abs() < 5e-3);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PathIntegration {
    grid: PhaseGrid,
    t0: f64,
    dt: f64,
    ops: Vec<Operator>,
    options: PiOptions,
}

/// The evolving state of a [`PathIntegration`]: the density, its time and a scratch
/// buffer (so that a step allocates nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct PiState {
    density: Density,
    scratch: Vec<f64>,
    spare: Vec<f64>,
    blocks: Vec<f64>,
    n: u64,
    t: f64,
}

impl PiState {
    /// The current density.
    pub fn density(&self) -> &Density {
        &self.density
    }
    /// The current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.n
    }
}

/// What one path-integration step did to the mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The step end time.
    pub t: f64,
    /// `1 −` the mass before renormalisation (mass that left the grid, plus quadrature
    /// error; negative for a gain).
    pub lost: f64,
    /// Mass of the negative node values set to zero.
    pub clipped: f64,
    /// Mass on the outermost ring of nodes after the step.
    pub boundary: f64,
    /// `|mass − 1|` after renormalisation (rounding only).
    pub mass_error: f64,
}

/// The worst of several [`StepReport`]s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PiRunReport {
    /// Steps taken.
    pub steps: u64,
    /// Largest `|lost|` of a step.
    pub max_lost: f64,
    /// Sum of `lost` over the steps (the total correction the renormalisation made).
    pub total_lost: f64,
    /// Largest clipped mass of a step.
    pub max_clipped: f64,
    /// Largest boundary mass after a step.
    pub max_boundary: f64,
    /// Largest `|mass − 1|` after renormalisation.
    pub max_mass_error: f64,
}

impl PathIntegration {
    /// Build the transition operator(s) for `sys` on `grid`, step `dt`, starting at `t0`
    /// (in parallel over the phase steps with the `rayon` feature, hence `S: Sync`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`t0`, `dt`, `intensity`),
    /// [`ConfigError::PeriodNotMultiple`](crate::ConfigError::PeriodNotMultiple) if a period is not a multiple of `dt`,
    /// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) if the short-time covariance is singular (no noise),
    /// [`ConfigError::GridTooCoarse`](crate::ConfigError::GridTooCoarse) if the short-time σ of `ẋ` is below
    /// `min_sigma_ratio · Δẋ`, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) if a row would need more than
    /// [`MAX_KERNEL_FEET`] quadrature feet, an operator more than its share
    /// (`1/operators`) of [`MAX_OPERATOR_WEIGHTS`] weights (or the operators' row indices,
    /// `operators × (nodes + 1)`, more than that limit), or a step more than
    /// [`MAX_SAMPLES`] discontinuities, [`RunError::TooManySteps`](crate::RunError::TooManySteps) if the linearised forced
    /// response of [`PiOptions::forcing_linearised`] needs more RK4 steps than the budget.
    /// With several operators the error reported is that of the first failing one.
    pub fn new<S: Linearise + Sync>(
        sys: &S,
        grid: PhaseGrid,
        t0: f64,
        dt: f64,
        timing: Timing,
        options: PiOptions,
    ) -> Result<Self> {
        check::finite("t0", t0)?;
        check::positive("dt", dt)?;
        let r = check::positive("intensity", sys.intensity())?;
        let phases = match timing {
            Timing::Autonomous => 1,
            Timing::Periodic { period } => {
                check::positive("period", period)?;
                let m = (period / dt).round();
                if !(m >= 1.0 && (m * dt - period).abs() <= 1e-9 * period) || m > 1e6 {
                    return Err(Error::Config(ConfigError::PeriodNotMultiple {
                        period,
                        step: dt,
                    }));
                }
                m as usize
            }
        };
        // each operator has a row index per node and may hold its share of the weights
        check::product(
            "operators × (nodes + 1)",
            &[phases, grid.len() + 1],
            MAX_OPERATOR_WEIGHTS,
        )?;
        let weights = MAX_OPERATOR_WEIGHTS / phases;
        let one = |m: usize| build(sys, &grid, t0 + m as f64 * dt, dt, r, &options, weights);
        #[cfg(feature = "rayon")]
        let ops = {
            use rayon::prelude::*;
            // collected in order, so that the error reported is the first operator's
            let built: Vec<Result<Operator>> = (0..phases).into_par_iter().map(one).collect();
            built.into_iter().collect::<Result<Vec<_>>>()?
        };
        #[cfg(not(feature = "rayon"))]
        let ops = (0..phases).map(one).collect::<Result<Vec<_>>>()?;
        Ok(Self {
            grid,
            t0,
            dt,
            ops,
            options,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &PhaseGrid {
        &self.grid
    }
    /// The step.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Number of transition operators (phase steps).
    pub fn operators(&self) -> usize {
        self.ops.len()
    }
    /// Total stored weights over all operators.
    pub fn nonzeros(&self) -> usize {
        self.ops.iter().map(|o| o.weights.len()).sum()
    }

    /// A state at `t0` holding `density`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::GridMismatch`](crate::ConfigError::GridMismatch) if the density lives on another grid.
    pub fn start(&self, density: Density) -> Result<PiState> {
        if density.grid != self.grid {
            return Err(self.grid.mismatch(&density.grid));
        }
        let n = density.values.len();
        Ok(PiState {
            density,
            scratch: vec![0.0; n],
            spare: vec![0.0; n],
            blocks: vec![0.0; n.div_ceil(ROWS_PER_BLOCK)],
            n: 0,
            t: self.t0,
        })
    }

    /// One step of Eq. 4.8. Allocates nothing.
    ///
    /// # Errors
    ///
    /// [`ConfigError::GridMismatch`](crate::ConfigError::GridMismatch) for a state of another grid, [`RunError::MassLeftGrid`](crate::RunError::MassLeftGrid)
    /// (state unchanged) for a loss above the threshold or a non-finite density.
    pub fn step(&self, st: &mut PiState) -> Result<StepReport> {
        if st.density.grid != self.grid
            || st.scratch.len() != self.grid.len()
            || st.spare.len() != self.grid.len()
            || st.blocks.len() != self.grid.len().div_ceil(ROWS_PER_BLOCK)
        {
            return Err(self.grid.mismatch(&st.density.grid));
        }
        let op = &self.ops[(st.n % self.ops.len() as u64) as usize];
        let ta = self.t0 + st.n as f64 * self.dt;
        let t = self.t0 + (st.n + 1) as f64 * self.dt;
        let mut clipped = 0.0;
        // The density buffer is only read: on an error the state is unchanged.
        // The forcing as kicks along ẋ before and after the transition step, and, for a
        // badly conditioned linearised step, a translation along x after it.
        let (mut before, mut after, mut along_x) = (0.0, 0.0, 0.0);
        if let Some(h) = self.options.forcing {
            match op.response {
                None => {
                    before = harmonic_integral(&h, ta, ta + 0.5 * self.dt);
                    after = harmonic_integral(&h, ta + 0.5 * self.dt, t);
                }
                Some(r) => {
                    // h(ta + u) = a (cos α cos ωu − sin α sin ωu), α = ω ta + φ
                    let alpha = h.omega() * ta + h.phase();
                    let (ca, sa) = (h.amplitude() * alpha.cos(), h.amplitude() * alpha.sin());
                    let d = [ca * r.cos[0] - sa * r.sin[0], ca * r.cos[1] - sa * r.sin[1]];
                    if r.kicks(self.dt) {
                        // Φ (0, before) + (0, after) = d
                        before = d[0] / r.phi_e2[0];
                        after = d[1] - r.phi_e2[1] * before;
                    } else {
                        after = d[1];
                        along_x = d[0];
                    }
                }
            }
        }
        let src: &[f64] = if before != 0.0 {
            clipped += self.translate(&st.density.values, &mut st.spare, before);
            &st.spare
        } else {
            &st.density.values
        };
        clipped += op.apply(src, &mut st.scratch, &mut st.blocks);
        if after != 0.0 {
            clipped += self.translate(&st.scratch, &mut st.spare, after);
            core::mem::swap(&mut st.scratch, &mut st.spare);
        }
        if along_x != 0.0 {
            clipped += self.translate_x(&st.scratch, &mut st.spare, along_x);
            core::mem::swap(&mut st.scratch, &mut st.spare);
        }
        let report = self.commit(&mut st.density, &mut st.scratch, t, clipped)?;
        st.n += 1;
        st.t = t;
        Ok(report)
    }

    /// Make `new` (the values after a step or kick, `clipped` their clipped sum) the
    /// density at `t`: check the mass lost against the threshold (an error leaves the
    /// density unchanged), renormalise, swap it in, report.
    fn commit(
        &self,
        density: &mut Density,
        new: &mut Vec<f64>,
        t: f64,
        clipped: f64,
    ) -> Result<StepReport> {
        let cell = self.grid.cell();
        let mass = new.iter().sum::<f64>() * cell;
        let lost = 1.0 - mass;
        if !(lost <= self.options.max_mass_loss) || !mass.is_finite() {
            return Err(Error::Run(RunError::MassLeftGrid {
                lost,
                threshold: self.options.max_mass_loss,
                time: t,
            }));
        }
        let inv = 1.0 / mass;
        new.iter_mut().for_each(|v| *v *= inv);
        core::mem::swap(&mut density.values, new);
        let after = density.values.iter().sum::<f64>() * cell;
        Ok(StepReport {
            t,
            lost,
            clipped: clipped * cell,
            boundary: density.boundary_mass(),
            mass_error: (after - 1.0).abs(),
        })
    }

    /// Translate the density along `ẋ` by `dv`, `p(x, ẋ) ← p(x, ẋ − dv)` (the exact flow
    /// of a force alone, `x` fixed and `dẋ/dt = h(t)`, with `dv = ∫ h`), by the
    /// shift-invariant interpolation of [`PiOptions::interpolation`] along each `x`
    /// column, then renormalise. This is the
    /// half step of [`PiOptions::forcing`]; the time and the step count are unchanged.
    ///
    /// The stencil weights sum to one, so no mass is made or lost except across the `ẋ`
    /// edges (reported as `lost`) and by clipping negative values (cubic only,
    /// `clipped`). The cubic kernel reproduces quadratics: the mean moves by exactly `dv`
    /// and the covariance is unchanged, whatever the fractional shift.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`dv`) for a NaN or infinite shift,
    /// [`ConfigError::GridMismatch`](crate::ConfigError::GridMismatch) for a state of another grid,
    /// [`RunError::MassLeftGrid`](crate::RunError::MassLeftGrid) (state unchanged) for a loss above the threshold.
    pub fn kick(&self, st: &mut PiState, dv: f64) -> Result<StepReport> {
        check::finite("dv", dv)?;
        if st.density.grid != self.grid || st.spare.len() != self.grid.len() {
            return Err(self.grid.mismatch(&st.density.grid));
        }
        let clipped = self.translate(&st.density.values, &mut st.spare, dv);
        self.commit(&mut st.density, &mut st.spare, st.t, clipped)
    }

    /// `out(x, ẋ) = p(x, ẋ − dv)` by interpolation along `ẋ`; negative values set to zero.
    /// Returns the sum of the clipped values (not yet times the cell).
    fn translate(&self, p: &[f64], out: &mut [f64], dv: f64) -> f64 {
        let nv = self.grid.nv;
        // Target k reads the source at fractional index k − dv/Δẋ: the same offset and
        // weights for every k.
        let Some((off, w, n)) = self.shift_stencil(dv, self.grid.dv, nv) else {
            out.fill(0.0);
            return 0.0;
        };
        let mut clipped = 0.0;
        for (col, dst) in p.chunks_exact(nv).zip(out.chunks_exact_mut(nv)) {
            for (k, o) in dst.iter_mut().enumerate() {
                let j0 = k as isize + off;
                let mut s = 0.0;
                if j0 >= 0 && j0 + n as isize <= nv as isize {
                    let j0 = j0 as usize;
                    for (b, wb) in w.iter().enumerate().take(n) {
                        s += wb * col[j0 + b];
                    }
                } else {
                    for (b, wb) in w.iter().enumerate().take(n) {
                        let j = j0 + b as isize;
                        if j >= 0 && j < nv as isize {
                            s += wb * col[j as usize];
                        }
                    }
                }
                if s < 0.0 {
                    clipped -= s;
                    s = 0.0;
                }
                *o = s;
            }
        }
        clipped
    }

    /// The interpolation stencil that reads a line of `len` nodes spaced `spacing` at the
    /// offset `−d`; `None` if the shift carries everything off the grid.
    fn shift_stencil(&self, d: f64, spacing: f64, len: usize) -> Option<(isize, [f64; 4], usize)> {
        let shift = d / spacing;
        (shift.abs() <= len as f64 + 4.0).then(|| stencil(-shift, self.options.interpolation))
    }

    /// `out(x, ẋ) = p(x − dx, ẋ)` by interpolation along `x`; negative values set to zero.
    fn translate_x(&self, p: &[f64], out: &mut [f64], dx: f64) -> f64 {
        let (nx, nv) = (self.grid.nx, self.grid.nv);
        let Some((off, w, n)) = self.shift_stencil(dx, self.grid.dx, nx) else {
            out.fill(0.0);
            return 0.0;
        };
        let mut clipped = 0.0;
        for (i, dst) in out.chunks_exact_mut(nv).enumerate() {
            dst.iter_mut().for_each(|o| *o = 0.0);
            for (b, wb) in w.iter().enumerate().take(n) {
                let j = i as isize + off + b as isize;
                if j >= 0 && j < nx as isize {
                    let src = &p[j as usize * nv..(j as usize + 1) * nv];
                    for (o, q) in dst.iter_mut().zip(src) {
                        *o += wb * q;
                    }
                }
            }
            for o in dst.iter_mut() {
                if *o < 0.0 {
                    clipped -= *o;
                    *o = 0.0;
                }
            }
        }
        clipped
    }

    /// `steps` steps; the worst of their reports.
    ///
    /// # Errors
    ///
    /// [`RunError::TooManySteps`](crate::RunError::TooManySteps) for more steps than the budget ([`PiOptions::max_steps`];
    /// nothing is run); as [`Self::step`] (the state holds the last good density).
    pub fn advance(&self, st: &mut PiState, steps: u64) -> Result<PiRunReport> {
        if steps > self.options.max_steps as u64 {
            return Err(Error::Run(RunError::TooManySteps {
                time: st.t + steps as f64 * self.dt,
                max_steps: self.options.max_steps,
            }));
        }
        let mut rep = PiRunReport::default();
        for _ in 0..steps {
            let s = self.step(st)?;
            rep.steps += 1;
            rep.max_lost = rep.max_lost.max(s.lost.abs());
            rep.total_lost += s.lost;
            rep.max_clipped = rep.max_clipped.max(s.clipped);
            rep.max_boundary = rep.max_boundary.max(s.boundary);
            rep.max_mass_error = rep.max_mass_error.max(s.mass_error);
        }
        Ok(rep)
    }
}

/// First passage by path integration ([`PathIntegration::first_passage`]): the survival
/// probability `S(t_n)`, the probability that `x` has stayed at or below the level at
/// every step up to `t_n`, and the mass absorbed at each step.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FirstPassage {
    /// The level (the absorbing boundary `x = b`).
    pub level: f64,
    /// The times `t_0, t_0 + Δt, …` (the start included).
    pub times: Vec<f64>,
    /// `S(t_n)`; `S(t_0)` is the mass at or below the level at the start.
    pub survival: Vec<f64>,
}

impl FirstPassage {
    /// `P(T ≤ t_n) = 1 − S(t_n)`, the probability that the level was crossed by `t_n`.
    pub fn crossed(&self) -> Vec<f64> {
        self.survival.iter().map(|s| 1.0 - s).collect()
    }
}

impl PathIntegration {
    /// Remove the mass above `level` and renormalise the rest: the fraction removed (0
    /// when none is above). Each node carries the mass of its cell
    /// `[x_i − Δx/2, x_i + Δx/2]`; a cell wholly above `b` is removed, and the cell that
    /// straddles `b` loses the fraction of its width above `b`.
    fn absorb_above(&self, st: &mut PiState, level: f64) -> f64 {
        let g = &self.grid;
        let total: f64 = st.density.values.iter().sum();
        let mut removed = 0.0;
        for i in 0..g.nx() {
            let above = ((g.x(i) + 0.5 * g.dx() - level) / g.dx()).clamp(0.0, 1.0);
            if above == 0.0 {
                continue;
            }
            for k in 0..g.nv() {
                let v = &mut st.density.values[g.index(i, k)];
                removed += above * *v;
                *v *= 1.0 - above;
            }
        }
        let kept = total - removed;
        if removed > 0.0 && kept > 0.0 {
            let inv = 1.0 / (kept * g.cell());
            st.density.values.iter_mut().for_each(|v| *v *= inv);
        }
        if total > 0.0 {
            removed / total
        } else {
            0.0
        }
    }

    /// First passage of `x` above `level` by path integration with an absorbing boundary
    /// (Naess & Johnsen 1993): after each of `steps` steps the mass above the level is
    /// removed, the rest renormalised, and the survival multiplied by the fraction kept,
    /// `S(t_{n+1}) = S(t_n) (1 − q_{n+1})`. The boundary is monitored at the steps, like a
    /// Monte Carlo first passage on an output grid of spacing `Δt` ([`crate::ensemble::Exceedance`]);
    /// in `x` each node stands for its cell, and the cell across `b` loses the part of its
    /// width above `b`. Renormalising
    /// the kept mass is exact: the density carried on is the one of the paths that have
    /// not crossed, conditioned on that.
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`level`) for a level outside the grid's `x` range;
    /// [`RunError::TooManySteps`](crate::RunError::TooManySteps) for more steps than the budget (nothing is run); as
    /// [`Self::step`] (the state holds the last good density). A state whose mass is all
    /// above the level gives `S = 0` from then on, and the state is not stepped further.
    pub fn first_passage(&self, st: &mut PiState, level: f64, steps: u64) -> Result<FirstPassage> {
        check::in_range(
            "level",
            level,
            self.grid.x(0),
            self.grid.x(self.grid.nx() - 1),
            true,
            "the path-integration grid's x range",
        )?;
        if steps > self.options.max_steps as u64 {
            return Err(Error::Run(RunError::TooManySteps {
                time: st.t + steps as f64 * self.dt,
                max_steps: self.options.max_steps,
            }));
        }
        let cap = usize::try_from(steps)
            .unwrap_or(usize::MAX)
            .saturating_add(1);
        let mut times = Vec::with_capacity(cap);
        let mut survival = Vec::with_capacity(cap);
        let mut s = 1.0 - self.absorb_above(st, level);
        times.push(st.t);
        survival.push(s);
        let n0 = st.n;
        for j in 1..=steps {
            if s > 0.0 {
                self.step(st)?;
                s *= 1.0 - self.absorb_above(st, level);
                times.push(st.t);
            } else {
                // nothing left to carry: the state stays where the mass ran out
                times.push(self.t0 + (n0 + j) as f64 * self.dt);
            }
            survival.push(s);
        }
        Ok(FirstPassage {
            level,
            times,
            survival,
        })
    }
}

/// `∫_{t1}^{t2} a cos(ωs + φ) ds = (2a/ω) cos(ω(t1 + t2)/2 + φ) sin(ω(t2 − t1)/2)`.
#[inline]
fn harmonic_integral(h: &Harmonic, t1: f64, t2: f64) -> f64 {
    let w = h.omega();
    2.0 * h.amplitude() / w * (0.5 * w * (t1 + t2) + h.phase()).cos() * (0.5 * w * (t2 - t1)).sin()
}
