//! The sparse transition operator of one path-integration step and its construction.

use super::super::flow::{copy, stack, Five, Flow};
use super::super::transition;
use super::{DensityInterpolation, Jacobian, PhaseGrid, PiOptions};
use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};
use crate::limits::{MAX_KERNEL_FEET, MAX_SAMPLES};
use crate::system::{Linearisation, Linearise, State, System};

/// A sparse transition operator: for each target node, the weights of the source nodes.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Operator {
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    pub(super) weights: Vec<f64>,
    /// The linearised step, with [`PiOptions::forcing_linearised`].
    pub(super) response: Option<Response>,
}

/// Over one step of the oscillator linearised about a fixed state: the forced responses
/// from rest to `e₂ cos ωu` and `e₂ sin ωu` (`u` from the step start), and the image
/// `Φ e₂` of a unit velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Response {
    pub(super) cos: [f64; 2],
    pub(super) sin: [f64; 2],
    pub(super) phi_e2: [f64; 2],
}

impl Response {
    /// Whether the translation `d` of a step is made of two kicks along `ẋ`, one before
    /// the step and one after: when the kick before it, `e₁ = d_x / Φ₁₂`, is no larger
    /// than `|d_ẋ| + |d_x|/Δt` for the response to a slow force (`z_c`). Undamped,
    /// `e₁ / (HΔt) = tan(θ/2)/θ`, `H` the force: the kicks are small for small `θ` and
    /// for `θ` a little beyond 3π/2 (the Chapter 4 model at `θ ≈ 5`), and grow without
    /// bound near odd multiples of π. Otherwise `d` is a kick along `ẋ` and a translation
    /// along `x` after the step.
    pub(super) fn kicks(&self, dt: f64) -> bool {
        let [dx, dv] = self.cos;
        let lever = self.phi_e2[0];
        lever != 0.0 && (dx / lever).abs() <= dv.abs() + dx.abs() / dt
    }
}

/// Rows per block of [`Operator::apply`]: the unit of parallel work, fixed so that the
/// reported clipped mass is summed in the same order for any number of threads.
pub(super) const ROWS_PER_BLOCK: usize = 512;

impl Operator {
    /// `out = P src` (`out[row] = Σ w src[col]`), negative values set to zero; returns
    /// their clipped sum. Each row is computed alone, so `out` does not depend on the
    /// number of threads; the clipped sums of fixed blocks of rows go to `blocks` (one per
    /// block) and are added in order.
    pub(super) fn apply(&self, src: &[f64], out: &mut [f64], blocks: &mut [f64]) -> f64 {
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

/// DensityInterpolation stencil along one axis: (first node, weights, count).
#[inline]
pub(super) fn stencil(f: f64, interp: DensityInterpolation) -> (isize, [f64; 4], usize) {
    let i0 = f.floor();
    let t = f - i0;
    match interp {
        DensityInterpolation::Linear => (i0 as isize, [1.0 - t, t, 0.0, 0.0], 2),
        DensityInterpolation::Cubic => (i0 as isize - 1, cubic_weights(t), 4),
    }
}

/// The transition operator of the step `[ta, ta + dt]` on `grid` (Eq. 4.8; see
/// [`super::PathIntegration`], *The step*): for each target node, the Gaussian kernel of
/// the step's noise ([`kernel`]), the foot and Jacobian of the backward flow at each of its
/// nodes ([`Backward::foot`]), and the interpolation weights there ([`scatter`]), merged
/// per source node ([`compress_row`]).
pub(super) fn build<S: Linearise>(
    sys: &S,
    grid: &PhaseGrid,
    ta: f64,
    dt: f64,
    r: f64,
    opt: &PiOptions,
    max_weights: usize,
) -> Result<Operator> {
    let tb = ta + dt;
    // Bounds what the flows' clock collects.
    let switches = sys.discontinuities(ta, tb).take(MAX_SAMPLES + 1).count();
    check::size("discontinuities in a step", switches, MAX_SAMPLES)?;
    let h_sub = dt / opt.substeps as f64;
    let five = Five(sys);
    let back = Backward {
        sys,
        flow: Flow::new(sys, tb, ta, h_sub)?,
        five: Flow::new(&five, tb, ta, h_sub)?,
    };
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
            let kappa = kernel(lin, r, dt, grid, opt, &mut zeta, &mut psi)?;
            row.clear();
            for &(zl, wl) in &zeta {
                for &(ps, ws) in &psi {
                    let z = State::<2>::new(x - kappa * zl - ps, v - zl);
                    let (y, jac) = back.foot(z, opt.jacobian, ex, ev)?;
                    let w = wl * ws * jac;
                    if !(w.is_finite() && y.iter().all(|c| c.is_finite())) {
                        return Err(Error::Run(RunError::NonFiniteState { time: ta }));
                    }
                    scatter(grid, opt.interpolation, &y, w, &mut row);
                }
            }
            compress_row(&mut row, &mut cols, &mut weights);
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

/// The quadrature of the step's noise at one target node, linearised there as `lin`:
/// `η = ζ (κ, 1) + ψ (1, 0)` with `ζ ~ N(0, Q22)` and the conditional
/// `ψ ~ N(0, Q11 − Q12²/Q22)`, `Q` the exact short-time covariance. Fills the `ζ` and `ψ`
/// nodes (offset, weight) and returns `κ = Q12/Q22`.
///
/// # Errors
///
/// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) for a singular or non-finite `Q`,
/// [`ConfigError::GridTooCoarse`](crate::ConfigError::GridTooCoarse) if `σζ < min_sigma_ratio · Δẋ`, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) for more
/// than [`MAX_KERNEL_FEET`] feet.
fn kernel(
    lin: Linearisation,
    r: f64,
    dt: f64,
    grid: &PhaseGrid,
    opt: &PiOptions,
    zeta: &mut Vec<(f64, f64)>,
    psi: &mut Vec<(f64, f64)>,
) -> Result<f64> {
    let q = transition(lin.damping, lin.stiffness, r, dt).cov;
    let q22 = q[(1, 1)];
    if !(q22 > 0.0) || !q.iter().all(|e| e.is_finite()) {
        return Err(Error::Run(RunError::SingularCovariance {
            s11: q[(0, 0)],
            s12: q[(0, 1)],
            s22: q22,
        }));
    }
    let sz = q22.sqrt();
    if sz < opt.min_sigma_ratio * grid.dv {
        return Err(Error::Config(ConfigError::GridTooCoarse {
            axis: "v",
            sigma: sz,
            spacing: grid.dv,
            min_ratio: opt.min_sigma_ratio,
        }));
    }
    let kappa = q[(0, 1)] / q22;
    let sp = (q[(0, 0)] - q[(0, 1)] * q[(0, 1)] / q22).max(0.0).sqrt();
    if sz < grid.dv {
        // Narrower than a cell: the 5-point Gauss–Hermite rule (moments to the
        // ninth exact), not a trapezoid at spacing σζ (13 feet at 6σ).
        zeta.clear();
        zeta.extend(GAUSS_HERMITE_5.iter().map(|&(z, w)| (z * sz, w)));
    } else {
        nodes(sz, grid.dv, opt.width, zeta);
    }
    // ψ may be replaced by its mean only if it is narrower than Δx/4 and carries
    // a negligible share of the step's noise energy: `λ_G2 σψ² ≪ Q22` holds for
    // `λ_G2 Δt² ≪ 1` (the short-time regime), not for a stiff oscillator stepped
    // over a good part of its period, where `λ_G2 Q11 ≈ Q22`.
    let energy = lin.stiffness.max(0.0) * sp * sp;
    if sp >= grid.dx {
        nodes(sp, grid.dx, opt.width, psi);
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
    Ok(kappa)
}

/// The backward flow `m⁻¹` of one step `[ta, tb]`: the drift integrated from `tb` back to
/// `ta` by RK4 in equal sub-steps per smooth piece, landing on the step's discontinuities
/// ([`Flow`]).
struct Backward<'a, S> {
    sys: &'a S,
    flow: Flow<'a, S>,
    /// The same flow of five states at once ([`Five`]).
    five: Flow<'a, Five<'a, S>, 10>,
}

impl<S: Linearise> Backward<'_, S> {
    /// The foot `m⁻¹(z)` and `|det Dm⁻¹(z)|`, the Jacobian by central differences with
    /// steps `(ex, ev)` or by Liouville's formula ([`Jacobian`]).
    fn foot(&self, z: State<2>, jacobian: Jacobian, ex: f64, ev: f64) -> Result<(State<2>, f64)> {
        match jacobian {
            Jacobian::Differences => {
                let (dx, dv) = (State::<2>::new(ex, 0.0), State::<2>::new(0.0, ev));
                let feet = self.five.map(stack([z + dx, z - dx, z + dv, z - dv, z]))?;
                let [dxp, dxm, dvp, dvm, y] = core::array::from_fn(|k| copy(&feet, k));
                let j00 = (dxp[0] - dxm[0]) / (2.0 * ex);
                let j10 = (dxp[1] - dxm[1]) / (2.0 * ex);
                let j01 = (dvp[0] - dvm[0]) / (2.0 * ev);
                let j11 = (dvp[1] - dvm[1]) / (2.0 * ev);
                Ok((y, (j00 * j11 - j01 * j10).abs()))
            }
            Jacobian::Liouville => {
                // d ln det / dt = tr ∂a/∂X = −λ_G1 forward; backward from tb
                // to ta the integral is −∫_{ta}^{tb} λ_G1, and det Dm⁻¹ is
                // its exponential with the sign flipped.
                let sys = self.sys;
                let (y, i) = self
                    .flow
                    .traced(z, |t, s| sys.linearise(t, s[0], s[1]).damping)?;
                Ok((y, (-i).exp()))
            }
        }
    }
}

/// Add to `row` the interpolation weights, times `w`, of the density at the foot `y`
/// (nothing if the foot's stencil lies off the grid).
fn scatter(
    grid: &PhaseGrid,
    interpolation: DensityInterpolation,
    y: &State<2>,
    w: f64,
    row: &mut Vec<(u32, f64)>,
) {
    let fx = (y[0] - grid.x_lo) / grid.dx;
    let fv = (y[1] - grid.v_lo) / grid.dv;
    if !(fx > -3.0 && fx < grid.nx as f64 + 2.0 && fv > -3.0 && fv < grid.nv as f64 + 2.0) {
        return;
    }
    let (ix, wx, nxs) = stencil(fx, interpolation);
    let (iv, wv, nvs) = stencil(fv, interpolation);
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

/// Append one row's `(column, weight)` pairs to the operator, sorted by column, the
/// weights of a repeated column summed in their order.
fn compress_row(row: &mut [(u32, f64)], cols: &mut Vec<u32>, weights: &mut Vec<f64>) {
    row.sort_unstable_by_key(|e| e.0);
    let mut last = u32::MAX;
    for &(c, w) in row.iter() {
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
}

/// The oscillator linearised about a fixed state, `z̈ + λ_G1(t) ż + λ_G2(t) z = f(t)`,
/// forced by `f = cos ω(t − ta)`, `sin ω(t − ta)` or nothing.
#[derive(Debug)]
struct LinearisedForced<'a, S> {
    sys: &'a S,
    about: State<2>,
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
    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        self.sys.next_discontinuity(t)
    }
    fn observe(&self, _t: f64, z: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(z.as_slice());
    }
}

/// The linearised step over `[ta, ta + dt]` about `about` ([`Response`]): the responses
/// from rest to `e₂ cos ω(t − ta)` and `e₂ sin ω(t − ta)`, `∫₀^Δt Φ(Δt, u) e₂ cos ωu du`
/// and the same with the sine, and `Φ(Δt, 0) e₂`, `Φ` the linearised transition. RK4 with
/// steps resolving both the linearised natural frequency and `ω` (`ω h ≤ 0.02`, error
/// ≈ 1e-9 relative), in equal steps per smooth piece ([`Flow`]); more nominal steps than
/// `budget` are refused.
fn forced_response<S: Linearise>(
    sys: &S,
    about: State<2>,
    omega: f64,
    ta: f64,
    dt: f64,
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
        let z = Flow::new(&f, ta, ta + dt, max_h)?.map(z0)?;
        Ok::<_, Error>([z[0], z[1]])
    };
    Ok(Response {
        cos: one(Drive::Cos, State::<2>::zeros())?,
        sin: one(Drive::Sin, State::<2>::zeros())?,
        phi_e2: one(Drive::Free, State::<2>::new(0.0, 1.0))?,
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
