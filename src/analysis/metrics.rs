//! Error metrics: Eq. 4.60, L1 distance of densities, Kolmogorov–Smirnov distances.

use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};

use super::sorted;

/// The relative average error of Eq. 4.60 between a series `a` and a reference `b`, in
/// percent: `ε̄ = (1/M) Σ_j |a_j − b_j| / |b_j| × 100 %` (the thesis: `σ̃2` against the
/// Monte Carlo `σ2^MC`, also used for μ1, μ2, σ1).
///
/// Eq. 4.60 prints the sum up to `N` with the prefactor `1/M`; both are the number of time
/// points `M` here.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`a`, `b`), [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`b`),
/// [`RunError::ZeroReference`](crate::RunError::ZeroReference) (`b`, with the index) for a zero reference value.
///
/// # Example
///
/// ```
/// use geardyn::analysis::relative_average_error;
/// // errors of 10 %, 0 % and 5 %: mean 5 %
/// let e = relative_average_error(&[1.1, 2.0, 3.15], &[1.0, 2.0, 3.0])?;
/// assert!((e - 5.0).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn relative_average_error(a: &[f64], b: &[f64]) -> Result<f64> {
    check::samples("a", a)?;
    check::samples("b", b)?;
    check::same_len("b", b.len(), a.len())?;
    let mut s = 0.0;
    for (j, (&x, &r)) in a.iter().zip(b).enumerate() {
        if r == 0.0 {
            return Err(Error::Run(RunError::ZeroReference {
                name: "b",
                index: j,
            }));
        }
        s += (x - r).abs() / r.abs();
    }
    Ok(100.0 * s / a.len() as f64)
}

/// The L1 distance `∫ |p − q| dx` of two densities sampled at the same points `x`
/// (strictly increasing, not necessarily uniform), by the trapezoid rule. It lies in
/// `[0, 2]` for two densities (twice the total-variation distance).
///
/// For [`Density1d`](super::Density1d)s on a common grid,
/// [`Density1d::l1_distance`](super::Density1d::l1_distance) does the same.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`x`: at least two points), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
/// [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`x`), [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`p`, `q`),
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`p`, `q`).
///
/// ```
/// use geardyn::analysis::l1_distance;
/// let x = [0.0, 1.0, 2.0];
/// // |p − q| = (0, 1, 1): trapezoids 0.5 + 1
/// assert_eq!(l1_distance(&x, &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0])?, 1.5);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn l1_distance(x: &[f64], p: &[f64], q: &[f64]) -> Result<f64> {
    check::samples_min("x", x, 2)?;
    check::times("x", x)?;
    check::same_len("p", p.len(), x.len())?;
    check::same_len("q", q.len(), x.len())?;
    check::samples("p", p)?;
    check::samples("q", q)?;
    let d: Vec<f64> = p.iter().zip(q).map(|(a, b)| (a - b).abs()).collect();
    Ok(x.windows(2)
        .zip(d.windows(2))
        .map(|(xs, ds)| 0.5 * (ds[0] + ds[1]) * (xs[1] - xs[0]))
        .sum())
}

/// The two-sample Kolmogorov–Smirnov distance `sup_x |F_a(x) − F_b(x)|` of the empirical
/// distribution functions (ties handled exactly: both functions are stepped past a tied
/// value before comparing).
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`a`, `b`).
///
/// ```
/// use geardyn::analysis::ks_two_sample;
/// assert_eq!(ks_two_sample(&[1.0, 2.0, 3.0], &[3.0, 1.0, 2.0])?, 0.0);
/// assert_eq!(ks_two_sample(&[0.0, 1.0], &[2.0, 3.0])?, 1.0);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> Result<f64> {
    check::samples("a", a)?;
    check::samples("b", b)?;
    let (sa, sb) = (sorted(a), sorted(b));
    let (na, nb) = (sa.len() as f64, sb.len() as f64);
    let (mut i, mut j) = (0, 0);
    let mut d: f64 = 0.0;
    while i < sa.len() && j < sb.len() {
        let x = sa[i].min(sb[j]);
        while i < sa.len() && sa[i] <= x {
            i += 1;
        }
        while j < sb.len() && sb[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    Ok(d)
}

/// The one-sample Kolmogorov–Smirnov distance `D_n = sup_x |F_n(x) − F(x)|` of `samples`
/// against a continuous CDF `F`:
/// `D_n = max_i max(i/n − F(x_(i)), F(x_(i)) − (i − 1)/n)` over the sorted samples.
///
/// Compare with [`ks_critical_value`]: under the null hypothesis
/// `P(D_n > c(α)/√n) ≈ α`.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`samples`), [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`cdf`)
/// if the CDF returns a value outside `[0, 1]` (or NaN) at a sample.
///
/// ```
/// use geardyn::analysis::ks_statistic;
/// // uniform CDF on [0, 1]
/// let d = ks_statistic(&[0.1, 0.5, 0.9], |x| x.clamp(0.0, 1.0))?;
/// assert!((d - (1.0 / 3.0 - 0.1)).abs() < 1e-15); // at x = 0.1 (and 0.9)
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn ks_statistic(samples: &[f64], cdf: impl Fn(f64) -> f64) -> Result<f64> {
    check::samples("samples", samples)?;
    let s = sorted(samples);
    let n = s.len() as f64;
    let mut d: f64 = 0.0;
    for (i, &x) in s.iter().enumerate() {
        let f = check::in_range("cdf", cdf(x), 0.0, 1.0, true, "[0, 1]")?;
        d = d.max((i + 1) as f64 / n - f).max(f - i as f64 / n);
    }
    Ok(d)
}

/// The asymptotic critical value of the one-sample Kolmogorov–Smirnov distance at level
/// `alpha`: `c(α) / √n` with `c(α) = √(−ln(α/2) / 2)` (`c(0.01) = 1.628`,
/// `c(0.05) = 1.358`).
///
/// # Errors
///
/// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`alpha`) outside `(0, 1)`, [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`n`) for `n = 0`.
///
/// ```
/// use geardyn::analysis::ks_critical_value;
/// assert!((ks_critical_value(0.01, 1)? - 1.6276).abs() < 1e-4);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn ks_critical_value(alpha: f64, n: usize) -> Result<f64> {
    check::open_range("alpha", alpha, 0.0, 1.0, "(0, 1)")?;
    if n == 0 {
        return Err(Error::Config(ConfigError::TooFew {
            name: "n",
            value: 0,
            min: 1,
        }));
    }
    Ok((-(0.5 * alpha).ln() / 2.0).sqrt() / (n as f64).sqrt())
}
