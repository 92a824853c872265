//! Level crossings of a response: Rice's formula for the mean rate at which `x` crosses a
//! level from a joint density of `(x, ẋ)`, and the Poisson estimate of the probability
//! of no crossing in a time.
//!
//! Rice's formula (S. O. Rice, *Mathematical analysis of random noise*, Bell Syst. Tech.
//! J. 24, 1945, Eq. 3.3-5; Y. K. Lin, *Probabilistic Theory of Structural Dynamics*, 1967,
//! Eq. 9.2):
//!
//! `ν⁺(b) = ∫₀^∞ v p(b, v) dv`, `ν⁻(b) = ∫₋∞⁰ |v| p(b, v) dv`,
//!
//! the expected number of up- (down-) crossings of `x = b` per unit time, for a process
//! with a differentiable `x` and the joint density `p(x, ẋ)` at the time of interest. For
//! a stationary Gaussian process with `E ẋ = 0` and `x`, `ẋ` independent it is
//! `ν⁺(b) = σ_v / (2π σ_x) · exp(−(b − μ_x)² / (2σ_x²))`.

use crate::analysis::{Density2d, Kde2d, KDE_CUTOFF};
use crate::check;
use crate::ensemble::Histogram2d;
use crate::error::{ConfigError, Error, Result};
use crate::pi::{BivariateNormal, Density};
use crate::special::normal_cdf;

/// The mean rates at which `x` crosses a level, by Rice's formula, from a joint density of
/// `(x, ẋ)` (the second coordinate is the velocity of the first).
///
/// Implemented for the closed-form [`BivariateNormal`] (the Gaussian solution of
/// Chapter 4, [`crate::pi::GaussianPoint::normal`]), the path-integration grid
/// [`Density`], the kernel estimate [`Kde2d`] of an ensemble's pairs (closed form per
/// kernel) and a joint density on a grid [`Density2d`].
///
/// ```
/// use geardyn::analysis::CrossingRate;
/// use geardyn::nalgebra::Matrix2;
/// use geardyn::pi::BivariateNormal;
/// use geardyn::system::State;
/// // the stationary linear oscillator ẍ + c ẋ + k x = √D ξ: σ_x² = D/(2ck), σ_v² = D/(2c)
/// let (c, k, d): (f64, f64, f64) = (0.4, 25.0, 2.0);
/// let (sx, sv) = ((d / (2.0 * c * k)).sqrt(), (d / (2.0 * c)).sqrt());
/// let p = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(sx * sx, 0.0, 0.0, sv * sv))?;
/// let b = 2.0 * sx;
/// let exact = sv / (2.0 * std::f64::consts::PI * sx) * (-2.0f64).exp();
/// assert!((p.upcrossing_rate(b)? - exact).abs() < 1e-14 * exact);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub trait CrossingRate {
    /// `ν⁺(b) = ∫₀^∞ v p(b, v) dv` (1/s when `x` is in its unit and `ẋ` in its unit per
    /// second).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] (`level`) for a non-finite level; for a density on a grid,
    /// [`ConfigError::OutOfRange`] (`level`) for a level outside the grid's `x` range (the
    /// density is not known there, and a rate of zero would be silently wrong).
    fn upcrossing_rate(&self, level: f64) -> Result<f64>;
    /// `ν⁻(b) = ∫₋∞⁰ |v| p(b, v) dv`.
    ///
    /// # Errors
    ///
    /// As [`CrossingRate::upcrossing_rate`].
    fn downcrossing_rate(&self, level: f64) -> Result<f64>;
}

/// `∫₀^∞ v φ(v; μ, σ) dv = μ Φ(μ/σ) + σ φ(μ/σ)`, the partial first moment of a normal
/// density (`μ → −μ` gives the negative side).
fn positive_part_mean(mu: f64, sigma: f64) -> f64 {
    let z = mu / sigma;
    let phi = (-0.5 * z * z).exp() / (2.0 * core::f64::consts::PI).sqrt();
    mu * normal_cdf(z) + sigma * phi
}

impl BivariateNormal {
    /// `(p_X(b), μ_c, σ_c)`: the marginal density at `b` and the conditional normal of `ẋ`
    /// given `x = b` (`μ_c = μ_v + ρ σ_v (b − μ_x)/σ_x`, `σ_c = σ_v √(1 − ρ²)`).
    fn conditional_velocity(&self, level: f64) -> (f64, f64, f64) {
        let (m, rho) = (self.mean(), self.rho());
        let mu = m[1] + rho * self.std_v() * (level - m[0]) / self.std_x();
        let sigma = self.std_v() * (1.0 - rho * rho).sqrt();
        (self.marginal_x(level), mu, sigma)
    }
}

impl CrossingRate for BivariateNormal {
    /// Closed form: `ν⁺(b) = p_X(b) [μ_c Φ(μ_c/σ_c) + σ_c φ(μ_c/σ_c)]`, with the
    /// conditional normal `N(μ_c, σ_c²)` of `ẋ` given `x = b`.
    fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        check::finite("level", level)?;
        let (px, mu, sigma) = self.conditional_velocity(level);
        Ok(px * positive_part_mean(mu, sigma))
    }
    fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        check::finite("level", level)?;
        let (px, mu, sigma) = self.conditional_velocity(level);
        Ok(px * positive_part_mean(-mu, sigma))
    }
}

/// The level's position between the grid columns `[x0, x0 + (n−1) h]`: the column `i`
/// and the fraction `a` towards column `i + 1`.
fn column(level: f64, x0: f64, h: f64, n: usize) -> Result<(usize, f64)> {
    check::finite("level", level)?;
    let u = (level - x0) / h;
    if !(u >= 0.0 && u <= (n - 1) as f64) {
        return Err(Error::Config(ConfigError::OutOfRange {
            name: "level",
            value: level,
            range: "the density grid's x range",
        }));
    }
    let i = (u.floor() as usize).min(n - 2);
    Ok((i, u - i as f64))
}

/// The trapezoid rule of `∫ v⁺ p(b, v) dv` (`up`) or `∫ v⁻ p(b, v) dv` over velocity
/// nodes `(v_k, p(b, v_k), w_k)`: second order in the spacing, the kink of `v⁺` at zero
/// included.
fn rice_sum(nodes: impl Iterator<Item = (f64, f64, f64)>, up: bool) -> f64 {
    nodes
        .map(|(v, p, w)| {
            let s = if up { v.max(0.0) } else { (-v).max(0.0) };
            s * p * w
        })
        .sum()
}

impl Density {
    fn rice(&self, level: f64, up: bool) -> Result<f64> {
        let g = self.grid();
        let (i, a) = column(level, g.x(0), g.dx(), g.nx())?;
        let p = self.values();
        let nv = g.nv();
        Ok(rice_sum(
            (0..nv).map(|k| {
                let w = if k == 0 || k + 1 == nv { 0.5 } else { 1.0 } * g.dv();
                let pk = (1.0 - a) * p[g.index(i, k)] + a * p[g.index(i + 1, k)];
                (g.v(k), pk, w)
            }),
            up,
        ))
    }
}

impl CrossingRate for Density {
    /// The trapezoid rule over the velocity nodes, the density interpolated linearly
    /// between the two grid columns around `b` (as [`Density::at`]); second order in the
    /// grid spacings.
    fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, true)
    }
    fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, false)
    }
}

impl Density2d {
    fn rice(&self, level: f64, up: bool) -> Result<f64> {
        let (gx, gy) = (self.x_grid(), self.y_grid());
        let (i, a) = column(level, gx.low(), gx.spacing(), gx.len())?;
        let (p, ny) = (self.values(), gy.len());
        Ok(rice_sum(
            (0..ny).map(|j| {
                let w = if j == 0 || j + 1 == ny { 0.5 } else { 1.0 } * gy.spacing();
                let pj = (1.0 - a) * p[i * ny + j] + a * p[(i + 1) * ny + j];
                (gy.point(j), pj, w)
            }),
            up,
        ))
    }
}

impl CrossingRate for Density2d {
    /// As for [`Density`], with `y` the velocity of `x`.
    fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, true)
    }
    fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, false)
    }
}

impl Kde2d {
    fn rice(&self, level: f64, up: bool) -> Result<f64> {
        check::finite("level", level)?;
        let (hx, hy) = self.bandwidths();
        let r = KDE_CUTOFF * hx;
        let pairs = self.pairs();
        let lo = pairs.partition_point(|p| p.0 < level - r);
        let hi = pairs.partition_point(|p| p.0 <= level + r);
        let sum: f64 = pairs[lo..hi]
            .iter()
            .map(|&(x, v)| {
                let u = (level - x) / hx;
                let mu = if up { v } else { -v };
                (-0.5 * u * u).exp() * positive_part_mean(mu, hy)
            })
            .sum();
        Ok(sum / (pairs.len() as f64 * (2.0 * core::f64::consts::PI).sqrt() * hx))
    }
}

impl CrossingRate for Kde2d {
    /// Closed form per kernel: each kernel `N(x_i, h_x²) × N(v_i, h_y²)` contributes
    /// `φ_{h_x}(b − x_i) [v_i Φ(v_i/h_y) + h_y φ(v_i/h_y)]`, with the kernels beyond
    /// [`KDE_CUTOFF`] bandwidths in `x` dropped as in [`Kde2d::density`]; `y` is the
    /// velocity of `x`.
    fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, true)
    }
    fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, false)
    }
}

impl Histogram2d {
    fn rice(&self, level: f64, up: bool) -> Result<f64> {
        check::finite("level", level)?;
        let (bx, by) = (self.bins().x(), self.bins().y());
        let Some(i) = bx.index_closed(level) else {
            return Err(Error::Config(ConfigError::OutOfRange {
                name: "level",
                value: level,
                range: "the histogram's x range",
            }));
        };
        let (_, ny) = self.shape();
        let density = self.density();
        let edges = by.edges();
        // ∫ over cell j of v⁺ dv (or v⁻), exactly
        let part = |a: f64, b: f64| {
            let (a, b) = if up {
                (a.max(0.0), b.max(0.0))
            } else {
                ((-b).max(0.0), (-a).max(0.0))
            };
            0.5 * (b * b - a * a)
        };
        Ok((0..ny)
            .map(|j| density[i * ny + j] * part(edges[j], edges[j + 1]))
            .sum())
    }
}

impl CrossingRate for Histogram2d {
    /// Exact for the histogram (piecewise constant): the cell row that holds `b`, each
    /// cell's density times `∫ v⁺ dv` over its `y` interval; `y` is the velocity of `x`.
    /// An ensemble's [`Histogram2d`] of `(δ, δ̇)` gives the rate directly.
    fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, true)
    }
    fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        self.rice(level, false)
    }
}

/// The Poisson estimate of the probability of no crossing in `[0, T]` at a constant rate
/// `ν`: `P = exp(−ν T)`. It treats the crossings as independent events, which holds for
/// high levels of a stationary process (Lin 1967, Section 9.4); near the mean, where the
/// crossings come regularly once per period, it is conservative.
///
/// ```
/// let p = geardyn::analysis::poisson_survival(0.02, 50.0)?;
/// assert!((p - (-1.0f64).exp()).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`rate`, `duration`).
pub fn poisson_survival(rate: f64, duration: f64) -> Result<f64> {
    check::non_negative("rate", rate)?;
    check::non_negative("duration", duration)?;
    Ok((-rate * duration).exp())
}

/// The Poisson estimate with a rate that changes in time (a transient):
/// `P(t_j) = exp(−∫_{t_0}^{t_j} ν(t) dt)` at each of the `times` (trapezoid rule on the
/// given rates; `P(t_0) = 1`).
///
/// ```
/// use geardyn::analysis::poisson_survival_series;
/// let p = poisson_survival_series(&[0.0, 1.0, 2.0], &[0.0, 0.2, 0.4])?;
/// assert_eq!(p[0], 1.0);
/// assert!((p[2] - (-0.4f64).exp()).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::NotIncreasing`] / [`ConfigError::NotFinite`] (`times`),
/// [`ConfigError::LengthMismatch`] (`rates`), [`ConfigError::NotFinite`] /
/// [`ConfigError::Negative`] (`rates`).
pub fn poisson_survival_series(times: &[f64], rates: &[f64]) -> Result<Vec<f64>> {
    check::times("times", times)?;
    check::same_len("rates", rates.len(), times.len())?;
    for &r in rates {
        check::non_negative("rates", r)?;
    }
    let mut integral = 0.0;
    let mut out = Vec::with_capacity(times.len());
    out.push(1.0);
    for j in 1..times.len() {
        integral += 0.5 * (rates[j] + rates[j - 1]) * (times[j] - times[j - 1]);
        out.push((-integral).exp());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{Bandwidth2d, UniformGrid};
    use crate::pi::PhaseGrid;
    use crate::system::State;
    use nalgebra::Matrix2;
    use std::f64::consts::PI;

    fn normal(m: [f64; 2], sx: f64, sv: f64, rho: f64) -> BivariateNormal {
        let c = rho * sx * sv;
        BivariateNormal::new(
            State::<2>::new(m[0], m[1]),
            Matrix2::new(sx * sx, c, c, sv * sv),
        )
        .unwrap()
    }

    /// `∫ v⁺ p(b, v) dv` by composite Simpson of the closed-form density over the one
    /// side of `v = 0` (smooth there).
    fn quadrature(p: &BivariateNormal, b: f64, up: bool) -> f64 {
        let reach = p.mean()[1].abs() + 12.0 * p.std_v();
        let n = 20_000;
        let h = reach / n as f64;
        let f = |k: usize| {
            let v = k as f64 * h;
            v * p.density(b, if up { v } else { -v })
        };
        let inner: f64 = (1..n)
            .map(|k| if k % 2 == 1 { 4.0 } else { 2.0 } * f(k))
            .sum();
        (f(0) + inner + f(n)) * h / 3.0
    }

    #[test]
    fn stationary_gaussian_rate_is_rices_closed_form() {
        let (sx, sv) = (0.3, 2.0);
        let p = normal([0.1, 0.0], sx, sv, 0.0);
        for b in [-0.5, 0.1, 0.4, 1.0] {
            let exact = sv / (2.0 * PI * sx) * (-(b - 0.1) * (b - 0.1) / (2.0 * sx * sx)).exp();
            let up = p.upcrossing_rate(b).unwrap();
            assert!((up - exact).abs() <= 1e-14 * exact, "{up} {exact}");
            // E ẋ = 0 and independence: as many down- as up-crossings
            assert!((p.downcrossing_rate(b).unwrap() - exact).abs() <= 1e-14 * exact);
        }
    }

    #[test]
    fn correlated_gaussian_rate_matches_quadrature() {
        let p = normal([0.2, 0.7], 0.5, 1.5, -0.6);
        for b in [-1.0, 0.2, 1.1] {
            for up in [true, false] {
                let r = if up {
                    p.upcrossing_rate(b).unwrap()
                } else {
                    p.downcrossing_rate(b).unwrap()
                };
                let q = quadrature(&p, b, up);
                assert!((r - q).abs() <= 1e-12 * q, "b {b} up {up}: {r} vs {q}");
            }
        }
        // net flux: ν⁺ − ν⁻ = ∫ v p(b, v) dv = p_X(b) μ_c
        let b = 0.5;
        let mu_c = 0.7 + (-0.6) * 1.5 * (b - 0.2) / 0.5;
        let net = p.upcrossing_rate(b).unwrap() - p.downcrossing_rate(b).unwrap();
        assert!((net - p.marginal_x(b) * mu_c).abs() < 1e-14);
    }

    #[test]
    fn grid_rate_converges_at_second_order() {
        let p = normal([0.0, 0.0], 1.0, 1.0, 0.3);
        let b = 1.3;
        let exact = p.upcrossing_rate(b).unwrap();
        let err = |n: usize| {
            // an even node count keeps v = 0 off the nodes: the kink is inside a cell
            let g = PhaseGrid::new((-6.0, 6.0), n, (-6.0, 6.0), n).unwrap();
            let d = Density::from_normal(g, &p).unwrap();
            (d.upcrossing_rate(b).unwrap() - exact).abs()
        };
        let (e1, e2, e3) = (err(60), err(120), err(240));
        assert!(e3 < 1e-3 * exact, "{e3}");
        let order = (e1 / e2).log2().min((e2 / e3).log2());
        assert!(order > 1.8, "observed order {order} ({e1}, {e2}, {e3})");
    }

    #[test]
    fn density2d_rate_equals_the_pi_grid_rate() {
        let p = normal([0.0, 0.0], 1.0, 2.0, 0.0);
        let g = PhaseGrid::new((-5.0, 5.0), 81, (-10.0, 10.0), 90).unwrap();
        let d = Density::from_normal(g, &p).unwrap();
        let (gx, gy) = (
            UniformGrid::new(-5.0, 5.0, 81).unwrap(),
            UniformGrid::new(-10.0, 10.0, 90).unwrap(),
        );
        let mut values = vec![0.0; 81 * 90];
        for i in 0..81 {
            for j in 0..90 {
                values[i * 90 + j] = d.values()[d.grid().index(i, j)];
            }
        }
        let d2 = Density2d::new(gx, gy, values).unwrap();
        for b in [-2.0, 0.33, 1.7] {
            let (a, c) = (
                d.upcrossing_rate(b).unwrap(),
                d2.upcrossing_rate(b).unwrap(),
            );
            assert!((a - c).abs() <= 1e-14 * a);
        }
    }

    #[test]
    fn single_kernel_rate_is_the_normal_rate() {
        // one pair: the estimate is the normal N((x0, v0), diag(hx², hy²))
        let (x0, v0, hx, hy) = (0.4, -0.3, 0.2, 0.7);
        let k = Kde2d::new(&[(x0, v0)], Bandwidth2d::Fixed(hx, hy)).unwrap();
        let p = normal([x0, v0], hx, hy, 0.0);
        for b in [0.0, 0.4, 0.9] {
            let (a, e) = (k.upcrossing_rate(b).unwrap(), p.upcrossing_rate(b).unwrap());
            assert!((a - e).abs() <= 1e-13 * e, "{a} {e}");
            let (a, e) = (
                k.downcrossing_rate(b).unwrap(),
                p.downcrossing_rate(b).unwrap(),
            );
            assert!((a - e).abs() <= 1e-13 * e, "{a} {e}");
        }
    }

    #[test]
    fn histogram_rate_is_exact_for_the_histogram() {
        // pairs on a lattice: in the x cell [0.5, 1) the velocities fall in
        // [−1, 0), [0, 1), [1, 2) with 1, 2, 1 pairs: of 8 pairs in all
        let pairs = [
            (0.7, -0.5),
            (0.7, 0.5),
            (0.8, 0.5),
            (0.7, 1.5),
            (0.2, 0.5),
            (0.2, 0.5),
            (0.2, -0.5),
            (0.2, 1.5),
        ];
        let h = Histogram2d::from_pairs(&pairs, (0.0, 1.0, 2), (-1.0, 2.0, 3)).unwrap();
        // density per cell = count / (8 · 0.5 · 1); ∫ v⁺ over [0, 1) is 1/2, over [1, 2) 3/2
        let d = |k: f64| k / 4.0;
        let up = d(2.0) * 0.5 + d(1.0) * 1.5;
        assert!((h.upcrossing_rate(0.75).unwrap() - up).abs() < 1e-15);
        assert!((h.downcrossing_rate(0.75).unwrap() - d(1.0) * 0.5).abs() < 1e-15);
        assert!(h.upcrossing_rate(1.5).unwrap_err().is_config());
    }

    #[test]
    fn bad_levels_are_refused() {
        let p = normal([0.0, 0.0], 1.0, 1.0, 0.0);
        assert!(p.upcrossing_rate(f64::NAN).unwrap_err().is_config());
        let g = PhaseGrid::new((-1.0, 1.0), 11, (-1.0, 1.0), 11).unwrap();
        let d = Density::from_normal(g, &p).unwrap();
        assert!(matches!(
            d.upcrossing_rate(1.5),
            Err(Error::Config(ConfigError::OutOfRange { name: "level", .. }))
        ));
        assert!(d.downcrossing_rate(f64::INFINITY).unwrap_err().is_config());
        assert!(d.upcrossing_rate(1.0).is_ok());
        assert!(poisson_survival(-1.0, 1.0).is_err());
        assert!(poisson_survival(1.0, f64::NAN).is_err());
        assert!(poisson_survival_series(&[0.0, 0.0], &[1.0, 1.0]).is_err());
        assert!(poisson_survival_series(&[0.0, 1.0], &[1.0]).is_err());
        assert!(poisson_survival_series(&[0.0, 1.0], &[1.0, -1.0]).is_err());
    }
}
