use super::normal::BivariateNormal;
use super::{flow, flow_traced, transition};
use crate::error::{check, Error, Result};
use crate::excitation::Harmonic;
use crate::limits::{
    DEFAULT_MAX_STEPS, MAX_GRID_NODES, MAX_KERNEL_FEET, MAX_OPERATOR_WEIGHTS, MAX_SAMPLES,
    MAX_SUBSTEPS,
};
use crate::system::{Linearise, State, System};

/// A regular node grid on the phase plane `[x_lo, x_hi] × [v_lo, v_hi]` with `nx × nv`
/// nodes (end points included). The density is taken to be zero outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    x_lo: f64,
    dx: f64,
    nx: usize,
    v_lo: f64,
    dv: f64,
    nv: usize,
}

impl Grid {
    /// `nx` nodes on `[x.0, x.1]` and `nv` nodes on `[v.0, v.1]`: at least 4 per axis, at
    /// most [`MAX_GRID_NODES`] in all, each range finite with a finite width and a
    /// spacing that is a normal number of at least `ε ·` its largest bound (the nodes are
    /// distinct).
    ///
    /// # Errors
    ///
    /// [`Error::EmptyInterval`] / [`Error::NotFinite`] for a bad range (`high − low` for
    /// an infinite width), [`Error::TooFew`] for fewer than 4 nodes on an axis,
    /// [`Error::TooLarge`] (`nx * nv`) for more than [`MAX_GRID_NODES`] nodes,
    /// [`Error::OutOfRange`] (`spacing`) for a zero or subnormal spacing.
    pub fn new(x: (f64, f64), nx: usize, v: (f64, f64), nv: usize) -> Result<Self> {
        for (name, n) in [("nx", nx), ("nv", nv)] {
            if n < 4 {
                return Err(Error::TooFew {
                    name,
                    value: n,
                    min: 4,
                });
            }
        }
        check::product("nx * nv", &[nx, nv], MAX_GRID_NODES)?;
        check::spacing(x.0, x.1, nx - 1)?;
        check::spacing(v.0, v.1, nv - 1)?;
        Ok(Self {
            x_lo: x.0,
            dx: (x.1 - x.0) / (nx - 1) as f64,
            nx,
            v_lo: v.0,
            dv: (v.1 - v.0) / (nv - 1) as f64,
            nv,
        })
    }
    /// Number of nodes along `x`.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of nodes along `ẋ`.
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Node spacing along `x`.
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Node spacing along `ẋ`.
    pub fn dv(&self) -> f64 {
        self.dv
    }
    /// The `i`-th `x` node.
    #[inline]
    pub fn x(&self, i: usize) -> f64 {
        self.x_lo + i as f64 * self.dx
    }
    /// The `k`-th `ẋ` node.
    #[inline]
    pub fn v(&self, k: usize) -> f64 {
        self.v_lo + k as f64 * self.dv
    }
    /// Flat index of node `(i, k)` (`x`-major: `i · nv + k`).
    #[inline]
    pub fn index(&self, i: usize, k: usize) -> usize {
        i * self.nv + k
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.nv
    }
    /// Always false (a grid has at least 16 nodes).
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The area `Δx Δẋ` a node stands for.
    pub fn cell(&self) -> f64 {
        self.dx * self.dv
    }
}

/// A probability density sampled at the nodes of a [`Grid`], normalised so that
/// `Σ p Δx Δẋ = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Density {
    grid: Grid,
    values: Vec<f64>,
}

impl Density {
    /// Sample `f(x, ẋ) >= 0` at the nodes and normalise.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] (`density`) for a NaN/∞ or negative sample,
    /// [`Error::NotPositive`] (`mass`) if every sample is zero.
    pub fn from_fn(grid: Grid, f: impl Fn(f64, f64) -> f64) -> Result<Self> {
        let mut values = vec![0.0; grid.len()];
        for i in 0..grid.nx {
            for k in 0..grid.nv {
                let p = f(grid.x(i), grid.v(k));
                if !(p >= 0.0 && p.is_finite()) {
                    return Err(Error::NotFinite {
                        name: "density",
                        value: p,
                    });
                }
                values[grid.index(i, k)] = p;
            }
        }
        let mut d = Self { grid, values };
        let m = d.mass();
        check::positive("mass", m)?;
        d.values.iter_mut().for_each(|p| *p /= m);
        Ok(d)
    }
    /// A bivariate normal sampled on the grid and normalised (Eq. 4.12 with the
    /// correlation kept).
    ///
    /// # Errors
    ///
    /// As [`Density::from_fn`] (a normal entirely off the grid has zero mass).
    pub fn from_normal(grid: Grid, normal: &BivariateNormal) -> Result<Self> {
        Self::from_fn(grid, |x, v| normal.density(x, v))
    }
    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The node values, `x`-major ([`Grid::index`]).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// `Σ p Δx Δẋ`.
    pub fn mass(&self) -> f64 {
        self.values.iter().sum::<f64>() * self.grid.cell()
    }
    /// The marginal density of `x` at the `x` nodes, `Σ_k p Δẋ`.
    pub fn marginal_x(&self) -> Vec<f64> {
        (0..self.grid.nx)
            .map(|i| {
                let row = &self.values[i * self.grid.nv..(i + 1) * self.grid.nv];
                row.iter().sum::<f64>() * self.grid.dv
            })
            .collect()
    }
    /// The marginal density of `ẋ` at the `ẋ` nodes, `Σ_i p Δx`.
    pub fn marginal_v(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.grid.nv];
        for i in 0..self.grid.nx {
            for (k, mk) in m.iter_mut().enumerate() {
                *mk += self.values[self.grid.index(i, k)] * self.grid.dx;
            }
        }
        m
    }
    /// `(E x, E ẋ)`.
    pub fn mean(&self) -> [f64; 2] {
        let (mut mx, mut mv) = (0.0, 0.0);
        for i in 0..self.grid.nx {
            for k in 0..self.grid.nv {
                let p = self.values[self.grid.index(i, k)];
                mx += p * self.grid.x(i);
                mv += p * self.grid.v(k);
            }
        }
        let c = self.grid.cell();
        [mx * c, mv * c]
    }
    /// The covariance matrix `[[σ1², σ12], [σ12, σ2²]]`.
    pub fn covariance(&self) -> [[f64; 2]; 2] {
        let [mx, mv] = self.mean();
        let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
        for i in 0..self.grid.nx {
            for k in 0..self.grid.nv {
                let p = self.values[self.grid.index(i, k)];
                let (x, v) = (self.grid.x(i) - mx, self.grid.v(k) - mv);
                a += p * x * x;
                b += p * x * v;
                d += p * v * v;
            }
        }
        let c = self.grid.cell();
        [[a * c, b * c], [b * c, d * c]]
    }
    /// Mass on the outermost ring of nodes (a warning sign that the grid is too small).
    pub fn boundary_mass(&self) -> f64 {
        let g = &self.grid;
        let mut s = 0.0;
        for i in 0..g.nx {
            for k in 0..g.nv {
                if i == 0 || k == 0 || i + 1 == g.nx || k + 1 == g.nv {
                    s += self.values[g.index(i, k)];
                }
            }
        }
        s * g.cell()
    }
}

/// How the density is interpolated between nodes at the foot of a backward
/// characteristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Interpolation {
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
    interpolation: Interpolation,
    substeps: usize,
    max_steps: usize,
    min_sigma_ratio: f64,
    max_mass_loss: f64,
    width: f64,
    jacobian: Jacobian,
    forcing: Option<Harmonic>,
    about: Option<[f64; 2]>,
}

impl Default for PiOptions {
    fn default() -> Self {
        Self {
            interpolation: Interpolation::Cubic,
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
    pub fn interpolation(self, interpolation: Interpolation) -> Self {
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
    /// [`Error::TooFew`] (`substeps`) for 0, [`Error::TooLarge`] above [`MAX_SUBSTEPS`].
    pub fn substeps(self, substeps: usize) -> Result<Self> {
        if substeps == 0 {
            return Err(Error::TooFew {
                name: "substeps",
                value: 0,
                min: 1,
            });
        }
        check::size("substeps", substeps, MAX_SUBSTEPS)?;
        Ok(Self { substeps, ..self })
    }
    /// The step budget of one [`PathIntegration::advance`] (`>= 1`; default
    /// [`DEFAULT_MAX_STEPS`]): more steps are refused before the first.
    ///
    /// # Errors
    ///
    /// [`Error::TooFew`] (`max_steps`) for 0.
    pub fn max_steps(self, max_steps: usize) -> Result<Self> {
        check::budget("max_steps", max_steps)?;
        Ok(Self { max_steps, ..self })
    }
    /// The smallest admissible ratio of the short-time standard deviation of `ẋ` to `Δẋ`.
    ///
    /// # Errors
    ///
    /// [`Error::NotPositive`] (`min_sigma_ratio`).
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
    /// [`Error::OutOfRange`] (`max_mass_loss`) outside `(0, 1]`.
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
    /// over the step of the oscillator linearised about the state `about = [x, ẋ]`, made
    /// of kicks along `ẋ` around the transition step (see [`PathIntegration`], *Additive
    /// harmonic forcing*). Use it when `ω_n Δt` is not small, where the Strang splitting
    /// of [`Self::forcing`] scales the response by `(θ/2) cot(θ/2)`, `θ = ω_n Δt`. For a
    /// backlash model, linearise about a state in contact.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] (`about`) for a NaN or infinite component.
    pub fn forcing_linearised(self, forcing: Harmonic, about: [f64; 2]) -> Result<Self> {
        for a in about {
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
    pub fn forcing_linearisation(&self) -> Option<[f64; 2]> {
        self.about
    }
    /// Where the Gaussian kernel is cut, in standard deviations (`>= 3`).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] (`width`) below 3 or above 12.
    pub fn width(self, width: f64) -> Result<Self> {
        check::in_range("width", width, 3.0, 12.0, true, "[3, 12]")?;
        Ok(Self { width, ..self })
    }
}

/// A sparse transition operator: for each target node, the weights of the source nodes.
#[derive(Debug, Clone, PartialEq)]
struct Operator {
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    weights: Vec<f64>,
    /// The linearised step, with [`PiOptions::forcing_linearised`].
    response: Option<Response>,
}

/// Over one step of the oscillator linearised about a fixed state: the forced responses
/// from rest to `e₂ cos ωu` and `e₂ sin ωu` (`u` from the step start), and the image
/// `Φ e₂` of a unit velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Response {
    cos: [f64; 2],
    sin: [f64; 2],
    phi_e2: [f64; 2],
}

impl Response {
    /// Whether the translation `d` of a step is made of two kicks along `ẋ`, one before
    /// the step and one after: when the kick before it, `e₁ = d_x / Φ₁₂`, is no larger
    /// than `|d_ẋ| + |d_x|/Δt` for the response to a slow force (`z_c`). Undamped,
    /// `e₁ / (HΔt) = tan(θ/2)/θ`, `H` the force: the kicks are small for small `θ` and
    /// for `θ` a little beyond 3π/2 (the Chapter 4 model at `θ ≈ 5`), and grow without
    /// bound near odd multiples of π. Otherwise `d` is a kick along `ẋ` and a translation
    /// along `x` after the step.
    fn kicks(&self, dt: f64) -> bool {
        let [dx, dv] = self.cos;
        let lever = self.phi_e2[0];
        lever != 0.0 && (dx / lever).abs() <= dv.abs() + dx.abs() / dt
    }
}

/// Rows per block of [`Operator::apply`]: the unit of parallel work, fixed so that the
/// reported clipped mass is summed in the same order for any number of threads.
const ROWS_PER_BLOCK: usize = 512;

impl Operator {
    /// `out = P src` (`out[row] = Σ w src[col]`), negative values set to zero; returns
    /// their clipped sum. Each row is computed alone, so `out` does not depend on the
    /// number of threads; the clipped sums of fixed blocks of rows go to `blocks` (one per
    /// block) and are added in order.
    fn apply(&self, src: &[f64], out: &mut [f64], blocks: &mut [f64]) -> f64 {
        let block = |((k, rows), clipped): ((usize, &mut [f64]), &mut f64)| {
            *clipped = 0.0;
            for (i, o) in rows.iter_mut().enumerate() {
                let row = k * ROWS_PER_BLOCK + i;
                let (a, b) = (self.row_ptr[row], self.row_ptr[row + 1]);
                let mut s = 0.0;
                for (c, w) in self.cols[a..b].iter().zip(&self.weights[a..b]) {
                    s += w * src[*c as usize];
                }
                if s < 0.0 {
                    *clipped -= s;
                    s = 0.0;
                }
                *o = s;
            }
        };
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            out.par_chunks_mut(ROWS_PER_BLOCK)
                .enumerate()
                .zip(blocks.par_iter_mut())
                .for_each(block);
        }
        #[cfg(not(feature = "rayon"))]
        out.chunks_mut(ROWS_PER_BLOCK)
            .enumerate()
            .zip(blocks.iter_mut())
            .for_each(block);
        blocks.iter().sum()
    }
}

/// Grid path integration (Eq. 4.8 solved numerically, Naess's PI method), for any
/// [`Linearise`] — the backlash and any other nonlinearity kept.
///
/// # The step
///
/// Over a step `Δt` the state moves as `X' = m(X) + η`: `m` the deterministic flow of the
/// drift (RK4, sub-stepped, landing on the system's discontinuities) and `η ~ N(0, Q)`,
/// `Q` the exact short-time covariance of the model linearised at the target node
/// ([`super::transition`]; `≈ r [[Δt³/3, Δt²/2], [Δt²/2, Δt]]`). Then
///
/// `p'(X) = E_η[ p(m⁻¹(X − η)) |det Dm⁻¹(X − η)| ]`,
///
/// with `m⁻¹` evaluated by integrating the drift backward from `X − η` ("inverted"),
/// the Jacobian by central differences of `m⁻¹`, and `p` interpolated at the foot
/// ([`Interpolation`]).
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
/// [`Error::GridTooCoarse`].
///
/// # Mass and positivity
///
/// After each step negative node values (cubic interpolation only) are set to zero, the
/// mass before renormalisation is reported ([`StepReport`]) and the density renormalised
/// to 1. A loss above `max_mass_loss` ([`PiOptions`]) — mass leaving the grid — is
/// [`Error::MassLeftGrid`], and the state is left unchanged.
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
/// interpolation ([`Interpolation`]) is shift-invariant, so the kick conserves the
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
/// use geardyn::pi::{BivariateNormal, Density, Grid, PathIntegration, PiOptions, Timing};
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
/// let grid = Grid::new((-5.0, 5.0), 60, (-5.0, 5.0), 60)?;
/// let opts = PiOptions::new().forcing(Harmonic::new(0.3, 0.7, 0.0)?);
/// let pi = PathIntegration::new(&Lin, grid, 0.0, 0.1, Timing::Autonomous, opts)?;
/// let start = BivariateNormal::new([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]])?;
/// let mut st = pi.start(Density::from_normal(grid, &start)?)?;
/// pi.advance(&mut st, 10)?;
/// // The mean follows the forced response from rest: x(1) = 0.11259, ẋ(1) = 0.17864.
/// let m = st.density().mean();
/// assert!((m[0] - 0.11259).abs() < 5e-3 && (m[1] - 0.17864).abs() < 5e-3);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PathIntegration {
    grid: Grid,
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
    /// [`Error::NotFinite`] / [`Error::NotPositive`] (`t0`, `dt`, `intensity`),
    /// [`Error::PeriodNotMultiple`] if a period is not a multiple of `dt`,
    /// [`Error::SingularCovariance`] if the short-time covariance is singular (no noise),
    /// [`Error::GridTooCoarse`] if the short-time σ of `ẋ` is below
    /// `min_sigma_ratio · Δẋ`, [`Error::TooLarge`] if a row would need more than
    /// [`MAX_KERNEL_FEET`] quadrature feet, an operator more than its share
    /// (`1/operators`) of [`MAX_OPERATOR_WEIGHTS`] weights (or the operators' row indices,
    /// `operators × (nodes + 1)`, more than that limit), or a step more than
    /// [`MAX_SAMPLES`] discontinuities, [`Error::TooManySteps`] if the linearised forced
    /// response of [`PiOptions::forcing_linearised`] needs more RK4 steps than the budget.
    /// With several operators the error reported is that of the first failing one.
    pub fn new<S: Linearise + Sync>(
        sys: &S,
        grid: Grid,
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
                    return Err(Error::PeriodNotMultiple { period, step: dt });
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
    pub fn grid(&self) -> &Grid {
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
    /// [`Error::InvalidComposition`] if the density lives on another grid.
    pub fn start(&self, density: Density) -> Result<PiState> {
        if density.grid != self.grid {
            return Err(Error::InvalidComposition {
                reason: "the density's grid is not the path integration's grid",
            });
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
    /// [`Error::InvalidComposition`] for a state of another grid, [`Error::MassLeftGrid`]
    /// (state unchanged) for a loss above the threshold or a non-finite density.
    pub fn step(&self, st: &mut PiState) -> Result<StepReport> {
        if st.density.grid != self.grid
            || st.scratch.len() != self.grid.len()
            || st.spare.len() != self.grid.len()
            || st.blocks.len() != self.grid.len().div_ceil(ROWS_PER_BLOCK)
        {
            return Err(Error::InvalidComposition {
                reason: "the state's grid is not the path integration's grid",
            });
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
            return Err(Error::MassLeftGrid {
                lost,
                threshold: self.options.max_mass_loss,
                time: t,
            });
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
    /// [`Error::NotFinite`] (`dv`) for a NaN or infinite shift,
    /// [`Error::InvalidComposition`] for a state of another grid,
    /// [`Error::MassLeftGrid`] (state unchanged) for a loss above the threshold.
    pub fn kick(&self, st: &mut PiState, dv: f64) -> Result<StepReport> {
        check::finite("dv", dv)?;
        if st.density.grid != self.grid || st.spare.len() != self.grid.len() {
            return Err(Error::InvalidComposition {
                reason: "the state's grid is not the path integration's grid",
            });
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
    /// [`Error::TooManySteps`] for more steps than the budget ([`PiOptions::max_steps`];
    /// nothing is run); as [`Self::step`] (the state holds the last good density).
    pub fn advance(&self, st: &mut PiState, steps: u64) -> Result<PiRunReport> {
        if steps > self.options.max_steps as u64 {
            return Err(Error::TooManySteps {
                time: st.t + steps as f64 * self.dt,
                max_steps: self.options.max_steps,
            });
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

/// `∫_{t1}^{t2} a cos(ωs + φ) ds = (2a/ω) cos(ω(t1 + t2)/2 + φ) sin(ω(t2 − t1)/2)`.
#[inline]
fn harmonic_integral(h: &Harmonic, t1: f64, t2: f64) -> f64 {
    let w = h.omega();
    2.0 * h.amplitude() / w * (0.5 * w * (t1 + t2) + h.phase()).cos() * (0.5 * w * (t2 - t1)).sin()
}

/// Keys cubic convolution kernel weights (`a = −1/2`) for fractional offset `t ∈ [0, 1)`:
/// nodes `i0 − 1, i0, i0 + 1, i0 + 2`.
#[inline]
fn cubic_weights(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        -0.5 * t3 + t2 - 0.5 * t,
        1.5 * t3 - 2.5 * t2 + 1.0,
        -1.5 * t3 + 2.0 * t2 + 0.5 * t,
        0.5 * t3 - 0.5 * t2,
    ]
}

/// Interpolation stencil along one axis: (first node, weights, count).
#[inline]
fn stencil(f: f64, interp: Interpolation) -> (isize, [f64; 4], usize) {
    let i0 = f.floor();
    let t = f - i0;
    match interp {
        Interpolation::Linear => (i0 as isize, [1.0 - t, t, 0.0, 0.0], 2),
        Interpolation::Cubic => (i0 as isize - 1, cubic_weights(t), 4),
    }
}

fn build<S: Linearise>(
    sys: &S,
    grid: &Grid,
    ta: f64,
    dt: f64,
    r: f64,
    opt: &PiOptions,
    max_weights: usize,
) -> Result<Operator> {
    let tb = ta + dt;
    let switches: Vec<f64> = sys.discontinuities(ta, tb).take(MAX_SAMPLES + 1).collect();
    check::size("discontinuities in a step", switches.len(), MAX_SAMPLES)?;
    let h_sub = dt / opt.substeps as f64;
    let back = |z: State<2>| flow(sys, tb, ta, z, h_sub, &switches);
    let (ex, ev) = (1e-3 * grid.dx, 1e-3 * grid.dv);
    let mut row_ptr = Vec::with_capacity(grid.len() + 1);
    let mut cols = Vec::new();
    let mut weights = Vec::new();
    let mut row: Vec<(u32, f64)> = Vec::new();
    let mut zeta: Vec<(f64, f64)> = Vec::new();
    let mut psi: Vec<(f64, f64)> = Vec::new();
    row_ptr.push(0);
    for i in 0..grid.nx {
        for k in 0..grid.nv {
            let (x, v) = (grid.x(i), grid.v(k));
            let lin = sys.linearise(ta + 0.5 * dt, x, v);
            let q = transition(lin.damping, lin.stiffness, r, dt).cov;
            let q22 = q[(1, 1)];
            if !(q22 > 0.0) || !q.iter().all(|e| e.is_finite()) {
                return Err(Error::SingularCovariance {
                    s11: q[(0, 0)],
                    s12: q[(0, 1)],
                    s22: q22,
                });
            }
            let sz = q22.sqrt();
            if sz < opt.min_sigma_ratio * grid.dv {
                return Err(Error::GridTooCoarse {
                    axis: "v",
                    sigma: sz,
                    spacing: grid.dv,
                    min_ratio: opt.min_sigma_ratio,
                });
            }
            let kappa = q[(0, 1)] / q22;
            let sp = (q[(0, 0)] - q[(0, 1)] * q[(0, 1)] / q22).max(0.0).sqrt();
            if sz < grid.dv {
                // Narrower than a cell: the 5-point Gauss–Hermite rule (moments to the
                // ninth exact), not a trapezoid at spacing σζ (13 feet at 6σ).
                zeta.clear();
                zeta.extend(GAUSS_HERMITE_5.iter().map(|&(z, w)| (z * sz, w)));
            } else {
                nodes(sz, grid.dv, opt.width, &mut zeta);
            }
            // ψ may be replaced by its mean only if it is narrower than Δx/4 and carries
            // a negligible share of the step's noise energy: `λ_G2 σψ² ≪ Q22` holds for
            // `λ_G2 Δt² ≪ 1` (the short-time regime), not for a stiff oscillator stepped
            // over a good part of its period, where `λ_G2 Q11 ≈ Q22`.
            let energy = lin.stiffness.max(0.0) * sp * sp;
            if sp >= grid.dx {
                nodes(sp, grid.dx, opt.width, &mut psi);
            } else if sp >= 0.25 * grid.dx || energy >= PSI_ENERGY * q22 {
                // Narrower than a cell: the 3-point Gauss–Hermite rule (moments to the
                // fifth exact) instead of a trapezoid at spacing σψ.
                let a = 3f64.sqrt() * sp;
                psi.clear();
                psi.extend([(-a, 1.0 / 6.0), (0.0, 2.0 / 3.0), (a, 1.0 / 6.0)]);
            } else {
                psi.clear();
                psi.push((0.0, 1.0));
            }
            check::product(
                "kernel feet (ζ nodes × ψ nodes)",
                &[zeta.len(), psi.len()],
                MAX_KERNEL_FEET,
            )?;
            row.clear();
            for &(zl, wl) in &zeta {
                for &(ps, ws) in &psi {
                    let z = State::<2>::new(x - kappa * zl - ps, v - zl);
                    let (y, jac) = match opt.jacobian {
                        Jacobian::Differences => {
                            let dxp = back(z + State::<2>::new(ex, 0.0));
                            let dxm = back(z - State::<2>::new(ex, 0.0));
                            let dvp = back(z + State::<2>::new(0.0, ev));
                            let dvm = back(z - State::<2>::new(0.0, ev));
                            let j00 = (dxp[0] - dxm[0]) / (2.0 * ex);
                            let j10 = (dxp[1] - dxm[1]) / (2.0 * ex);
                            let j01 = (dvp[0] - dvm[0]) / (2.0 * ev);
                            let j11 = (dvp[1] - dvm[1]) / (2.0 * ev);
                            (back(z), (j00 * j11 - j01 * j10).abs())
                        }
                        Jacobian::Liouville => {
                            // d ln det / dt = tr ∂a/∂X = −λ_G1 forward; backward from tb
                            // to ta the integral is −∫_{ta}^{tb} λ_G1, and det Dm⁻¹ is
                            // its exponential with the sign flipped.
                            let (y, i) = flow_traced(sys, tb, ta, z, h_sub, &switches, |t, s| {
                                sys.linearise(t, s[0], s[1]).damping
                            });
                            (y, (-i).exp())
                        }
                    };
                    let w = wl * ws * jac;
                    if !(w.is_finite() && y.iter().all(|c| c.is_finite())) {
                        return Err(Error::NonFiniteState { time: ta });
                    }
                    let fx = (y[0] - grid.x_lo) / grid.dx;
                    let fv = (y[1] - grid.v_lo) / grid.dv;
                    if !(fx > -3.0
                        && fx < grid.nx as f64 + 2.0
                        && fv > -3.0
                        && fv < grid.nv as f64 + 2.0)
                    {
                        continue;
                    }
                    let (ix, wx, nxs) = stencil(fx, opt.interpolation);
                    let (iv, wv, nvs) = stencil(fv, opt.interpolation);
                    for (a, wa) in wx.iter().enumerate().take(nxs) {
                        let ii = ix + a as isize;
                        if ii < 0 || ii >= grid.nx as isize {
                            continue;
                        }
                        for (b, wb) in wv.iter().enumerate().take(nvs) {
                            let kk = iv + b as isize;
                            if kk < 0 || kk >= grid.nv as isize {
                                continue;
                            }
                            let c = grid.index(ii as usize, kk as usize) as u32;
                            row.push((c, w * wa * wb));
                        }
                    }
                }
            }
            row.sort_unstable_by_key(|e| e.0);
            let mut last = u32::MAX;
            for &(c, w) in &row {
                if c == last {
                    if let Some(lw) = weights.last_mut() {
                        *lw += w;
                    }
                } else {
                    cols.push(c);
                    weights.push(w);
                    last = c;
                }
            }
            check::size("operator weights", cols.len(), max_weights)?;
            row_ptr.push(cols.len());
        }
    }
    let response = match (opt.forcing, opt.about) {
        (Some(h), Some(about)) => Some(forced_response(
            sys,
            about,
            h.omega(),
            ta,
            dt,
            &switches,
            opt.max_steps,
        )?),
        _ => None,
    };
    Ok(Operator {
        row_ptr,
        cols,
        weights,
        response,
    })
}

/// The oscillator linearised about a fixed state, `z̈ + λ_G1(t) ż + λ_G2(t) z = f(t)`,
/// forced by `f = cos ω(t − ta)`, `sin ω(t − ta)` or nothing.
#[derive(Debug)]
struct LinearisedForced<'a, S> {
    sys: &'a S,
    about: [f64; 2],
    omega: f64,
    ta: f64,
    drive: Drive,
}

#[derive(Debug, Clone, Copy)]
enum Drive {
    Cos,
    Sin,
    Free,
}

impl<S: Linearise> System<2> for LinearisedForced<'_, S> {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, t: f64, _c: &(), z: &State<2>, out: &mut State<2>) {
        let lin = self.sys.linearise(t, self.about[0], self.about[1]);
        let u = self.omega * (t - self.ta);
        let f = match self.drive {
            Drive::Cos => u.cos(),
            Drive::Sin => u.sin(),
            Drive::Free => 0.0,
        };
        out[0] = z[1];
        out[1] = f - lin.damping * z[1] - lin.stiffness * z[0];
    }
    fn observe(&self, _t: f64, z: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(z.as_slice());
    }
}

/// The linearised step over `[ta, ta + dt]` about `about` ([`Response`]): the responses
/// from rest to `e₂ cos ω(t − ta)` and `e₂ sin ω(t − ta)`, `∫₀^Δt Φ(Δt, u) e₂ cos ωu du`
/// and the same with the sine, and `Φ(Δt, 0) e₂`, `Φ` the linearised transition. RK4 with
/// steps resolving both the linearised natural frequency and `ω` (`ω h ≤ 0.02`, error
/// ≈ 1e-9 relative), cut at the switches; more steps than `budget` are refused.
fn forced_response<S: Linearise>(
    sys: &S,
    about: [f64; 2],
    omega: f64,
    ta: f64,
    dt: f64,
    switches: &[f64],
    budget: usize,
) -> Result<Response> {
    let lin = sys.linearise(ta + 0.5 * dt, about[0], about[1]);
    let rate = lin.stiffness.abs().sqrt() + lin.damping.abs() + omega.abs();
    let max_h = (0.02 / rate.max(f64::MIN_POSITIVE)).min(dt);
    check::step_budget(dt, max_h, budget, ta + dt)?;
    let one = |drive: Drive, z0: State<2>| {
        let f = LinearisedForced {
            sys,
            about,
            omega,
            ta,
            drive,
        };
        let z = flow(&f, ta, ta + dt, z0, max_h, switches);
        [z[0], z[1]]
    };
    Ok(Response {
        cos: one(Drive::Cos, State::<2>::zeros()),
        sin: one(Drive::Sin, State::<2>::zeros()),
        phi_e2: one(Drive::Free, State::<2>::new(0.0, 1.0)),
    })
}

/// The 5-point Gauss–Hermite rule for `N(0, 1)`: (node, weight).
const GAUSS_HERMITE_5: [(f64, f64); 5] = [
    (-2.856_970_013_872_806, 0.011_257_411_327_720_69),
    (-1.355_626_179_974_266, 0.222_075_922_005_612_6),
    (0.0, 0.533_333_333_333_333_3),
    (1.355_626_179_974_266, 0.222_075_922_005_612_6),
    (2.856_970_013_872_806, 0.011_257_411_327_720_69),
];

/// Share of the step's noise energy `Q22` below which the conditional x-spread `ψ`
/// (narrower than `Δx/4`) is replaced by its mean.
const PSI_ENERGY: f64 = 1e-2;

/// Trapezoid nodes and normalised weights of `N(0, σ²)` on `[−wσ, wσ]` with spacing
/// `min(spacing, σ)`.
fn nodes(sigma: f64, spacing: f64, width: f64, out: &mut Vec<(f64, f64)>) {
    out.clear();
    let h = spacing.min(sigma);
    let n = ((width * sigma / h).ceil() as usize).min(4096);
    let mut total = 0.0;
    for l in 0..=2 * n {
        let z = (l as f64 - n as f64) * h;
        let w = (-0.5 * (z / sigma).powi(2)).exp();
        total += w;
        out.push((z, w));
    }
    out.iter_mut().for_each(|e| e.1 /= total);
}
