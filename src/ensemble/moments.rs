//! The exact moments of one observable at one output time, and the checked counts that
//! every accumulator of the ensemble keeps.

use crate::error::{MergeError, Result};

use super::exact::{dd_add, dd_div, dd_mul, two_prod, ExactSum};

#[cfg(feature = "serde")]
use crate::serde_io::{extended_float, validated_serde};

/// Exact moments of one observable at one output time: count, `Σx`, `Σx²`, `Σx³`, `Σx⁴`,
/// min, max. Each power of a sample enters its sum exactly (as the unevaluated sum of two,
/// four and six `f64` products), so every statistic is a function of the multiset of
/// samples: bit-identical for any order and any grouping of merges.
///
/// # Non-finite samples
///
/// A NaN or infinite sample is counted (in [`Moments::count`] and apart, in
/// [`Moments::non_finite`]) and makes the statistics follow IEEE arithmetic, never a
/// silently wrong finite number: the mean of samples holding a NaN (or both infinities)
/// is NaN, holding `+∞` only is `+∞`; the variance, standard deviation and standard error
/// are NaN. So is the variance when a finite sample's square overflows (`|x| ≥ 2^512 ≈
/// 1.3e154`), where the exact sum of squares cannot be held; the mean is still exact.
/// Likewise the skewness, kurtosis and the standard error of the standard deviation are
/// NaN when a cube or fourth power overflows (`|x| ≥ 2^256 ≈ 1.2e77`).
/// `min` and `max` are taken over the samples that are not NaN. (The ensemble never
/// pushes such samples: it excludes or reports their paths.)
///
/// ```
/// use geardyn::ensemble::Moments;
/// let mut m = Moments::default();
/// for x in [1.0, 3.0] {
///     m.push(x);
/// }
/// assert_eq!((m.count(), m.mean(), m.variance()), (2, 2.0, 2.0));
/// m.push(f64::NAN);
/// assert_eq!((m.count(), m.non_finite()), (3, 1));
/// assert!(m.mean().is_nan() && m.variance().is_nan());
///
/// let mut u = Moments::default();
/// for x in [1.0, 2.0, 3.0, 10.0] {
///     u.push(x);
/// }
/// assert!(u.skewness() > 0.0); // a long right tail
/// assert!(u.std_standard_error() > 0.0 && u.std_standard_error() < u.std());
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Moments {
    count: u64,
    sum: ExactSum,
    sum_sq: ExactSum,
    sum_cube: ExactSum,
    sum_quad: ExactSum,
    #[cfg_attr(feature = "serde", serde(with = "extended_float"))]
    min: f64,
    #[cfg_attr(feature = "serde", serde(with = "extended_float"))]
    max: f64,
    non_finite: u64,
}

impl Default for Moments {
    fn default() -> Self {
        Self {
            count: 0,
            sum: ExactSum::default(),
            sum_sq: ExactSum::default(),
            sum_cube: ExactSum::default(),
            sum_quad: ExactSum::default(),
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            non_finite: 0,
        }
    }
}

/// The largest count a deserialised accumulator may hold (`2^63`): adding samples one by
/// one can then never overflow, and a merge that would is refused.
pub(crate) const MAX_COUNT: u64 = 1 << 63;

/// `a + b` for counts, or [`MergeError::CountOverflow`] if it overflows [`MAX_COUNT`].
#[inline]
pub(crate) fn add_counts(a: u64, b: u64) -> Result<u64> {
    match a.checked_add(b) {
        Some(s) if s <= MAX_COUNT => Ok(s),
        _ => Err(MergeError::CountOverflow {
            a,
            b,
            limit: MAX_COUNT,
        }
        .into()),
    }
}

impl Moments {
    /// Add one sample (see the type's documentation for non-finite samples).
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        if !x.is_finite() {
            self.non_finite += 1;
        }
        self.sum.add(x);
        // x² exactly, as a double-double: keeps the variance exact even when |mean| ≫ std
        let (p, e) = two_prod(x, x);
        self.sum_sq.add(p);
        self.sum_sq.add(e);
        // x³ = (p + e) x and x⁴ = (p + e)² = p² + 2pe + e², each product exact as a pair
        // (e = 0 when p overflows: its products would be ∞ · 0)
        let terms = |s: &mut ExactSum, a: f64, b: f64| {
            let (h, l) = two_prod(a, b);
            s.add(h);
            s.add(l);
        };
        terms(&mut self.sum_cube, p, x);
        terms(&mut self.sum_quad, p, p);
        if e != 0.0 {
            terms(&mut self.sum_cube, e, x);
            // once p² overflows the sum is +∞ whatever else is added (and 2pe could be −∞)
            if (p * p).is_finite() {
                terms(&mut self.sum_quad, 2.0 * p, e);
                terms(&mut self.sum_quad, e, e);
            }
        }
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }
    /// Merge another accumulator (exact: the result does not depend on the grouping).
    ///
    /// # Errors
    ///
    /// [`MergeError::CountOverflow`] if the merged count would exceed `2^63` (nothing merged).
    pub fn merge(&mut self, other: &Moments) -> Result<()> {
        let count = add_counts(self.count, other.count)?;
        let non_finite = add_counts(self.non_finite, other.non_finite)?;
        self.count = count;
        self.non_finite = non_finite;
        self.sum.merge(&other.sum);
        self.sum_sq.merge(&other.sum_sq);
        self.sum_cube.merge(&other.sum_cube);
        self.sum_quad.merge(&other.sum_quad);
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
        Ok(())
    }
    /// Number of samples (non-finite ones included).
    pub fn count(&self) -> u64 {
        self.count
    }
    /// Number of NaN or infinite samples.
    pub fn non_finite(&self) -> u64 {
        self.non_finite
    }
    /// Sample mean (NaN without samples; NaN or ±∞ with non-finite samples).
    pub fn mean(&self) -> f64 {
        if !self.sum.is_finite() {
            return self.sum.to_f64();
        }
        let (h, l) = self.sum.to_double_double();
        dd_div(h, l, self.count as f64).0
    }
    /// Unbiased sample variance `(Σx² − (Σx)²/n) / (n − 1)`, evaluated in double-double
    /// from the exact sums (NaN with fewer than two samples, a non-finite sample, or a
    /// sample whose square overflows).
    pub fn variance(&self) -> f64 {
        if self.count < 2 || !self.sum.is_finite() || !self.sum_sq.is_finite() {
            return f64::NAN;
        }
        let n = self.count as f64;
        let (s1h, s1l) = self.sum.to_double_double();
        let (s2h, s2l) = self.sum_sq.to_double_double();
        let (sqh, sql) = dd_mul(s1h, s1l, s1h, s1l);
        let (qh, ql) = dd_div(sqh, sql, n);
        let (dh, dl) = dd_add(s2h, s2l, -qh, -ql);
        let v = dd_div(dh, dl, n - 1.0).0;
        // `max` would turn a NaN (an overflow of `(Σx)²`) into 0
        if v.is_nan() {
            v
        } else {
            v.max(0.0)
        }
    }
    /// Sample standard deviation.
    pub fn std(&self) -> f64 {
        self.variance().sqrt()
    }
    /// Standard error of the mean, `s / √n`.
    pub fn standard_error(&self) -> f64 {
        (self.variance() / self.count as f64).sqrt()
    }
    /// Smallest sample that is not NaN (+∞ without one).
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Largest sample that is not NaN (−∞ without one).
    pub fn max(&self) -> f64 {
        self.max
    }
    pub(crate) fn sum(&self) -> &ExactSum {
        &self.sum
    }
    /// The biased central moments `m_k = (1/n) Σ(x − x̄)^k`, `k = 2, 3, 4`, evaluated in
    /// double-double from the exact power sums (NaN with fewer than two samples, or a
    /// non-finite sum).
    fn central_moments(&self) -> [f64; 3] {
        let sums = [&self.sum, &self.sum_sq, &self.sum_cube, &self.sum_quad];
        if self.count < 2 || sums.iter().any(|s| !s.is_finite()) {
            return [f64::NAN; 3];
        }
        let n = self.count as f64;
        let [a1, a2, a3, a4] = sums.map(|s| {
            let (h, l) = s.to_double_double();
            dd_div(h, l, n)
        });
        let mul = |a: (f64, f64), b: (f64, f64)| dd_mul(a.0, a.1, b.0, b.1);
        let add = |a: (f64, f64), b: (f64, f64)| dd_add(a.0, a.1, b.0, b.1);
        let scale = |c: f64, a: (f64, f64)| dd_mul(c, 0.0, a.0, a.1);
        let mu = a1;
        let mu2 = mul(mu, mu);
        let mu3 = mul(mu2, mu);
        // m2 = a2 − μ², m3 = a3 − 3μ a2 + 2μ³, m4 = a4 − 4μ a3 + 6μ² a2 − 3μ⁴
        let m2 = add(a2, scale(-1.0, mu2));
        let m3 = add(add(a3, scale(-3.0, mul(mu, a2))), scale(2.0, mu3));
        let m4 = add(
            add(a4, scale(-4.0, mul(mu, a3))),
            add(scale(6.0, mul(mu2, a2)), scale(-3.0, mul(mu3, mu))),
        );
        [m2.0.max(0.0), m3.0, m4.0.max(0.0)]
    }
    /// Sample skewness `g1 = m3 / m2^(3/2)`, with the biased central moments
    /// `m_k = (1/n) Σ(x − x̄)^k` (the moment estimator, not the adjusted `G1`; NaN with
    /// fewer than two samples, zero spread or a non-finite power sum).
    pub fn skewness(&self) -> f64 {
        let [m2, m3, _] = self.central_moments();
        m3 / (m2 * m2.sqrt())
    }
    /// Sample **excess** kurtosis `g2 = m4 / m2² − 3` (0 for normal samples, −1.2 for
    /// uniform, 6 for exponential), with the biased central moments of
    /// [`Moments::skewness`] (the moment estimator, not the adjusted `G2`).
    pub fn kurtosis(&self) -> f64 {
        let [m2, _, m4] = self.central_moments();
        m4 / (m2 * m2) - 3.0
    }
    /// Standard error of the standard deviation from the fourth central moment, without
    /// assuming normal samples. The variance of the sample variance `s²` is
    /// `Var(s²) = (μ4 − σ⁴ (n − 3)/(n − 1)) / n` (e.g. Cramér, *Mathematical Methods of
    /// Statistics*, 1946, §27.4; for normal samples it is `2σ⁴/(n − 1)`), estimated with
    /// `μ4 ≈ m4` and `σ² ≈ s²`; the delta method for `s = √s²` gives
    /// `se(s) ≈ √Var(s²) / (2s)`. NaN with fewer than two samples, zero spread or a
    /// non-finite power sum.
    pub fn std_standard_error(&self) -> f64 {
        std_se(
            self.count as f64,
            self.variance(),
            self.fourth_central_moment(),
        )
    }
    /// The biased fourth central moment `m4 = (1/n) Σ(x − x̄)⁴` (NaN with fewer than two
    /// samples or a non-finite power sum).
    pub fn fourth_central_moment(&self) -> f64 {
        self.central_moments()[2]
    }
}

/// `SE(s²) = √((μ4 − σ⁴ (n − 3)/(n − 1)) / n)` with `μ4 ≈ m4`, `σ² ≈ s²` (Cramér 1946,
/// §27.4): the standard error of the sample variance without assuming normal samples.
pub(crate) fn variance_se(n: f64, s2: f64, m4: f64) -> f64 {
    ((m4 - s2 * s2 * (n - 3.0) / (n - 1.0)) / n).max(0.0).sqrt()
}

/// `SE(s) ≈ SE(s²) / (2s)` (the delta method on [`variance_se`]).
pub(crate) fn std_se(n: f64, s2: f64, m4: f64) -> f64 {
    variance_se(n, s2, m4) / (2.0 * s2.sqrt())
}

#[cfg(feature = "serde")]
impl Moments {
    /// The invariants of moments the library writes (checked on reading).
    fn validate(&self) -> Result<()> {
        let bad = |e: MergeError| Err(e.into());
        if self.count > MAX_COUNT {
            return bad(MergeError::CountTooLarge {
                what: "sample count",
                count: self.count.into(),
                limit: MAX_COUNT,
            });
        }
        if self.non_finite > self.count {
            return bad(MergeError::NonFiniteCount {
                count: self.count,
                non_finite: self.non_finite,
            });
        }
        if self.count == 0 && *self != Moments::default() {
            return bad(MergeError::EmptyMomentsHoldValues);
        }
        if self.non_finite == 0 && !self.sum.is_finite() {
            return bad(MergeError::SumNotFinite { count: self.count });
        }
        if self.non_finite == 0 {
            // of finite samples, the sums of squares and of fourth powers are finite or +∞
            // (an overflow), never NaN or −∞ (the sum of cubes may be NaN: +∞ and −∞)
            for (power, s) in [(2, &self.sum_sq), (4, &self.sum_quad)] {
                let value = s.to_f64();
                if value.is_nan() || value == f64::NEG_INFINITY {
                    return bad(MergeError::InvalidPowerSum { power, value });
                }
            }
        }
        if (self.count > self.non_finite && self.min > self.max)
            || self.min.is_nan()
            || self.max.is_nan()
        {
            return Err(crate::DataError::InvalidExtremes {
                name: "moments",
                min: self.min,
                max: self.max,
            }
            .into());
        }
        Ok(())
    }
}

#[cfg(feature = "serde")]
validated_serde!(Moments, "shard");

/// The counts of an accumulator read back, `what` (e.g. `histogram total`): their sum
/// stays within [`MAX_COUNT`], else [`MergeError::CountTooLarge`] with the exact sum.
#[cfg(feature = "serde")]
pub(crate) fn check_total<'a>(
    what: &'static str,
    counts: impl Iterator<Item = &'a u64> + Clone,
) -> Result<()> {
    let total = counts
        .clone()
        .try_fold(0u64, |a, &c| a.checked_add(c).filter(|&s| s <= MAX_COUNT));
    if total.is_none() {
        return Err(MergeError::CountTooLarge {
            what,
            count: counts.map(|&c| u128::from(c)).sum(),
            limit: MAX_COUNT,
        }
        .into());
    }
    Ok(())
}
