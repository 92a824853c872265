//! Each scheme's update for additive noise (`B` depends on `t` only), written once over a
//! [`Paths`] view: a slice of states path by path ([`super::Batch`]) and the ensemble's
//! lanes ([`super::Lanes`], every path at once, in loops over the paths that the compiler
//! vectorises) run the same operations in the same order, so they agree bit for bit.
//!
//! The time-only coefficients and the diffusion matrices are computed once per stage time
//! for the whole batch. `ΔW_k = sh z_k` and the sums `(B v)_i` are formed as nalgebra's
//! matrix–vector product forms them ([`dot`], [`dot_scaled`]).

use super::lanes::{dot, dot_scaled, row};
use super::{additive_diffusion, stage_ends, Layout, Paths, Regs};
use crate::system::StochasticSystem;

/// Euler–Maruyama (and Milstein) for additive noise: `X' = X + (a h + B ΔW)`.
#[inline(always)]
pub(crate) fn euler_maruyama<S, P, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    h: f64,
    paths: &mut P,
) where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    euler_in_pieces([(0, N)], system, t, h, paths);
}

/// Symplectic Euler–Maruyama for additive noise: the momenta `[split, N)` first, then the
/// positions with the drift at the partly updated state.
#[inline(always)]
pub(crate) fn symplectic_euler<S, P, const N: usize, const M: usize>(
    split: usize,
    system: &S,
    t: f64,
    h: f64,
    paths: &mut P,
) where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    let split = split.min(N);
    euler_in_pieces([(split, N), (0, split)], system, t, h, paths);
}

/// The Euler update `x_i += a_i h + (B ΔW)_i` of the components `first..end` of each
/// piece in turn, the drift evaluated afresh before each piece (one piece: Euler–Maruyama;
/// the momenta, then the positions: symplectic Euler).
#[inline(always)]
fn euler_in_pieces<S, P, const K: usize, const N: usize, const M: usize>(
    pieces: [(usize, usize); K],
    system: &S,
    t: f64,
    h: f64,
    paths: &mut P,
) where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    let t = stage_ends(t, h).0;
    let c = system.coeffs(t);
    let b = additive_diffusion(system, t, &c);
    paths.each(h, false, |r: Regs<'_, P::Layout, N, M>| {
        let (n, stride, xs, a, z, sh) = (r.n, r.stride, r.x, r.k1, r.z, r.sh);
        for &(first, end) in &pieces {
            P::Layout::drift(system, t, &c, xs, a, n, stride);
            for i in first..end {
                let (x, a, bi) = (
                    &mut xs[i * stride..][..n],
                    &a[i * stride..][..n],
                    row(&b, i),
                );
                for p in 0..n {
                    x[p] += a[p] * h + dot_scaled(&bi, sh, &z, p);
                }
            }
        }
    });
}

/// Stochastic Heun for additive noise: `X̃ = X + a0 h + B0 ΔW`,
/// `X' = X + ½ (a0 + a1) h + ½ (B0 + B1) ΔW`.
#[inline(always)]
pub(crate) fn heun<S, P, const N: usize, const M: usize>(system: &S, t: f64, h: f64, paths: &mut P)
where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    let (t, t1) = stage_ends(t, h);
    let c0 = system.coeffs(t);
    let c1 = system.coeffs(t1);
    let b0 = additive_diffusion(system, t, &c0);
    let b1 = additive_diffusion(system, t1, &c1);
    let bm = (b0 + b1) * 0.5;
    paths.each(h, false, |r: Regs<'_, P::Layout, N, M>| {
        let (n, stride, xs, z, sh) = (r.n, r.stride, r.x, r.z, r.sh);
        let (a0, a1, pred) = (r.k1, r.k2, r.stage);
        P::Layout::drift(system, t, &c0, xs, a0, n, stride);
        for i in 0..N {
            let (x, a) = (&xs[i * stride..][..n], &a0[i * stride..][..n]);
            let (y, bi) = (&mut pred[i * stride..][..n], row(&b0, i));
            for p in 0..n {
                y[p] = x[p] + a[p] * h + dot_scaled(&bi, sh, &z, p);
            }
        }
        P::Layout::drift(system, t1, &c1, pred, a1, n, stride);
        for i in 0..N {
            let x = &mut xs[i * stride..][..n];
            let (a, e, bi) = (&a0[i * stride..][..n], &a1[i * stride..][..n], row(&bm, i));
            for p in 0..n {
                x[p] += (a[p] + e[p]) * (0.5 * h) + dot_scaled(&bi, sh, &z, p);
            }
        }
    });
}

/// Rößler's SRA1 ([`super::Sra1`]).
#[inline(always)]
pub(crate) fn sra1<S, P, const N: usize, const M: usize>(system: &S, t: f64, h: f64, paths: &mut P)
where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    let (t, t1) = stage_ends(t, h);
    let t2 = t + 0.75 * h;
    let c0 = system.coeffs(t);
    let c2 = system.coeffs(t2);
    let c1 = system.coeffs(t1);
    let b0 = additive_diffusion(system, t, &c0);
    let b1 = additive_diffusion(system, t1, &c1);
    let db = b0 - b1;
    let b_stage = b1 * 1.5;
    paths.each(h, true, |r: Regs<'_, P::Layout, N, M>| {
        let (n, stride, xs, z, sh, chi) = (r.n, r.stride, r.x, r.z, r.sh, r.chi);
        let (k1, k2, stage) = (r.k1, r.k2, r.stage);
        P::Layout::drift(system, t, &c0, xs, k1, n, stride);
        for i in 0..N {
            let (x, k) = (&xs[i * stride..][..n], &mut k1[i * stride..][..n]);
            let (y, bi) = (&mut stage[i * stride..][..n], row(&b_stage, i));
            for p in 0..n {
                k[p] *= h;
                y[p] = x[p] + k[p] * 0.75 + dot(&bi, &chi, p);
            }
        }
        P::Layout::drift(system, t2, &c2, stage, k2, n, stride);
        for i in 0..N {
            let x = &mut xs[i * stride..][..n];
            let (k, e) = (&k1[i * stride..][..n], &k2[i * stride..][..n]);
            let (di, bi) = (row(&db, i), row(&b1, i));
            for p in 0..n {
                x[p] += k[p] * (1.0 / 3.0)
                    + e[p] * h * (2.0 / 3.0)
                    + dot(&di, &chi, p)
                    + dot_scaled(&bi, sh, &z, p);
            }
        }
    });
}

/// Rößler's SRA3 ([`super::Sra3`]).
#[inline(always)]
pub(crate) fn sra3<S, P, const N: usize, const M: usize>(system: &S, t: f64, h: f64, paths: &mut P)
where
    S: StochasticSystem<N, M>,
    P: Paths<N, M>,
{
    let (t, t1) = stage_ends(t, h);
    let th = t + 0.5 * h;
    let c0 = system.coeffs(t);
    let c1 = system.coeffs(t1);
    let ch = system.coeffs(th);
    let b0 = additive_diffusion(system, t, &c0);
    let b1 = additive_diffusion(system, t1, &c1);
    let db = b0 - b1;
    let b_stage = b1 + b0 * 0.5;
    paths.each(h, true, |r: Regs<'_, P::Layout, N, M>| {
        let (n, stride, xs, z, sh, chi) = (r.n, r.stride, r.x, r.z, r.sh, r.chi);
        let (k1, k2, k3, stage) = (r.k1, r.k2, r.k3, r.stage);
        P::Layout::drift(system, t, &c0, xs, k1, n, stride);
        for i in 0..N {
            let (x, k, y) = (
                &xs[i * stride..][..n],
                &k1[i * stride..][..n],
                &mut stage[i * stride..][..n],
            );
            for p in 0..n {
                y[p] = x[p] + k[p] * h;
            }
        }
        P::Layout::drift(system, t1, &c1, stage, k2, n, stride);
        for i in 0..N {
            let x = &xs[i * stride..][..n];
            let (a, e) = (&k1[i * stride..][..n], &k2[i * stride..][..n]);
            let (y, bi) = (&mut stage[i * stride..][..n], row(&b_stage, i));
            for p in 0..n {
                y[p] = x[p] + (a[p] + e[p]) * (0.25 * h) + dot(&bi, &chi, p);
            }
        }
        P::Layout::drift(system, th, &ch, stage, k3, n, stride);
        for i in 0..N {
            let x = &mut xs[i * stride..][..n];
            let (a, e, f) = (
                &k1[i * stride..][..n],
                &k2[i * stride..][..n],
                &k3[i * stride..][..n],
            );
            let (di, bi) = (row(&db, i), row(&b1, i));
            for p in 0..n {
                x[p] += (a[p] * (1.0 / 6.0) + e[p] * (1.0 / 6.0) + f[p] * (2.0 / 3.0)) * h
                    + dot(&di, &chi, p)
                    + dot_scaled(&bi, sh, &z, p);
            }
        }
    });
}
