//! A density on uniform bins over a range the library chooses from a quantile sketch.

use crate::check;
use crate::error::{ConfigError, DataError, Result};

use super::bins::Bins;
use super::sketch::QuantileSketch;

/// How [`QuantileSketch::binned_pdf`] chooses the range of its bins.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PdfRange {
    /// From the lowest to the highest sample: the far edges of the outermost non-empty
    /// buckets (no sample outside).
    Support,
    /// The central `coverage` of the samples, `0 < coverage < 1`: from the
    /// `(1 − coverage)/2` to the `(1 + coverage)/2` quantile of the sketch's distribution
    /// (each bucket's count spread evenly over the bucket), widened by
    /// [`PdfRange::MARGIN`] of that width on each side and clipped to the support. A few
    /// far outliers then do not leave most bins empty; the mass left outside is
    /// [`BinnedPdf::outside`].
    Central(f64),
    /// The range `[low, high)` given by the caller.
    Given(f64, f64),
}

impl PdfRange {
    /// The widening of a [`PdfRange::Central`] range on each side, as a fraction of its
    /// width.
    pub const MARGIN: f64 = 0.05;
}

/// A density on uniform bins over a range chosen from the data
/// ([`QuantileSketch::binned_pdf`]): the fraction of the finite samples in each bin,
/// divided by the bin width, and the fraction outside the bins.
///
/// Each bucket of the sketch, `[γ^(i−1), γ^i)` in magnitude, holds its samples' count and
/// not their places: the count is spread over the bins the bucket overlaps in proportion
/// to the overlap. A bin's mass is therefore exact except for the counts of the (at most
/// two) buckets that straddle its edges, each at most `2α/(1 − α)` of the magnitude wide
/// ([`BinnedPdf::straddling`] gives that bound for every bin). Zeros count in the bin
/// that holds 0. The result is a function of the sketch alone: equal for any order of the
/// samples and any split into shards.
///
/// ```
/// use geardyn::ensemble::{PdfRange, QuantileSketch};
/// let mut s = QuantileSketch::new(0.001)?;
/// for i in 0..10_000 {
///     s.push(1.0 + (i as f64 + 0.5) / 10_000.0); // uniform on [1, 2)
/// }
/// let pdf = s.binned_pdf(10, PdfRange::Support)?;
/// let (low, high) = pdf.bins().range();
/// assert!((low - 1.0).abs() < 2e-3 && (high - 2.0).abs() < 4e-3);
/// for d in pdf.density() {
///     assert!((d - 1.0).abs() < 0.02); // the density of U(1, 2)
/// }
/// assert_eq!(pdf.outside(), 0.0);
/// assert!(s.binned_pdf(0, PdfRange::Support).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct BinnedPdf {
    bins: Bins,
    density: Vec<f64>,
    outside: f64,
    straddling: Vec<f64>,
    range: PdfRange,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(BinnedPdf, "binned pdf");

impl BinnedPdf {
    /// A density read back (CSV or JSON): every invariant of one the library builds.
    pub(crate) fn from_parts(
        bins: Bins,
        density: Vec<f64>,
        outside: f64,
        straddling: Vec<f64>,
        range: PdfRange,
    ) -> Result<Self> {
        let pdf = Self {
            bins,
            density,
            outside,
            straddling,
            range,
        };
        pdf.validate()?;
        Ok(pdf)
    }

    /// The invariants: one density and one bound per bin, densities finite and `>= 0`,
    /// fractions in `[0, 1]`, a valid range rule whose given range is the bins'.
    pub(crate) fn validate(&self) -> Result<()> {
        let bad = |what: &'static str, value: f64| -> Result<()> {
            Err(DataError::Inadmissible { what, value }.into())
        };
        let n = self.bins.len();
        for (what, len) in [
            ("binned pdf densities", self.density.len()),
            ("binned pdf bounds", self.straddling.len()),
        ] {
            if len != n {
                return crate::check::same_len(what, len, n);
            }
        }
        Bins::new(self.bins.range().0, self.bins.range().1, n)?;
        if let Some(&d) = self.density.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
            return bad("binned pdf density", d);
        }
        let fraction = |x: f64| (0.0..=1.0).contains(&x);
        if let Some(&d) = self.straddling.iter().find(|&&d| !fraction(d)) {
            return bad("binned pdf bound", d);
        }
        if !fraction(self.outside) {
            return bad("binned pdf outside", self.outside);
        }
        match self.range {
            PdfRange::Central(c) if !(c > 0.0 && c < 1.0) => bad("binned pdf coverage", c),
            PdfRange::Given(a, b) if (a, b) != self.bins.range() => bad("binned pdf range", a),
            _ => Ok(()),
        }
    }

    /// The bins.
    pub fn bins(&self) -> Bins {
        self.bins
    }
    /// The bin centres.
    pub fn centers(&self) -> Vec<f64> {
        self.bins.centers()
    }
    /// The bin edges (one more than the densities).
    pub fn edges(&self) -> Vec<f64> {
        self.bins.edges()
    }
    /// The density in each bin: the fraction of the finite samples in it over its width.
    pub fn density(&self) -> &[f64] {
        &self.density
    }
    /// The fraction of the finite samples outside the bins (0 for [`PdfRange::Support`]).
    pub fn outside(&self) -> f64 {
        self.outside
    }
    /// For each bin, the fraction of the finite samples in the buckets that straddle its
    /// edges: a bound on the error of the bin's mass (`density × width`).
    pub fn straddling(&self) -> &[f64] {
        &self.straddling
    }
    /// The rule the range was chosen by.
    pub fn range_rule(&self) -> PdfRange {
        self.range
    }
    /// `Σ density × width = 1 − outside` up to rounding.
    pub fn integral(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.bins.width()
    }
}

impl QuantileSketch {
    /// The density of the sketched samples on `bins` uniform bins over a range chosen by
    /// `range` ([`BinnedPdf`]: how the buckets' counts are spread, and the bound on the
    /// error of each bin).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] without finite samples; [`ConfigError::OutOfRange`]
    /// (`coverage`) outside `(0, 1)`; those of [`Bins::new`] for `bins` and for the range
    /// (a sample that holds one value only has an empty range).
    pub fn binned_pdf(&self, bins: usize, range: PdfRange) -> Result<BinnedPdf> {
        let spans = self.spans();
        let n = self.finite();
        if n == 0 {
            return Err(ConfigError::TooFew {
                name: "finite samples",
                value: 0,
                min: 1,
            }
            .into());
        }
        let (low, high) = match range {
            PdfRange::Support => (spans[0].0, spans[spans.len() - 1].1),
            PdfRange::Central(c) => {
                check::in_range("coverage", c, 0.0, 1.0, false, "(0, 1)")?;
                if c == 0.0 {
                    return Err(ConfigError::OutOfRange {
                        name: "coverage",
                        value: c,
                        range: "(0, 1)",
                    }
                    .into());
                }
                let a = inverse_cdf(&spans, n, 0.5 * (1.0 - c));
                let b = inverse_cdf(&spans, n, 0.5 * (1.0 + c));
                let pad = PdfRange::MARGIN * (b - a);
                (
                    (a - pad).max(spans[0].0),
                    (b + pad).min(spans[spans.len() - 1].1),
                )
            }
            PdfRange::Given(a, b) => (a, b),
        };
        let b = Bins::new(low, high, bins)?;
        let mut mass = vec![0.0f64; bins];
        let mut straddle = vec![0u64; bins];
        let mut outside = 0.0f64;
        for &(lo, hi, c) in &spans {
            outside += spread(&b, lo, hi, c, &mut mass, &mut straddle);
        }
        let total = n as f64;
        let width = b.width();
        Ok(BinnedPdf {
            bins: b,
            density: mass.iter().map(|m| m / total / width).collect(),
            outside: outside / total,
            straddling: straddle.iter().map(|&c| c as f64 / total).collect(),
            range,
        })
    }
}

/// The value below which a fraction `p` of the `n` samples lie, each bucket's count
/// spread evenly over the bucket (a zero-width bucket is a point mass).
fn inverse_cdf(spans: &[(f64, f64, u64)], n: u64, p: f64) -> f64 {
    let target = p * n as f64;
    let mut seen = 0.0;
    for &(lo, hi, c) in spans {
        let next = seen + c as f64;
        if next >= target {
            let f = ((target - seen) / c as f64).clamp(0.0, 1.0);
            return lo + f * (hi - lo);
        }
        seen = next;
    }
    spans[spans.len() - 1].1
}

/// Spread the count `c` of the bucket `[lo, hi)` (a point when `lo == hi`) over the bins
/// it overlaps, and return the part of it outside the bins; a bucket that overlaps a bin
/// without lying inside it straddles that bin.
fn spread(b: &Bins, lo: f64, hi: f64, c: u64, mass: &mut [f64], straddle: &mut [u64]) -> f64 {
    let (low, high) = b.range();
    let n = mass.len();
    if lo == hi {
        return match b.index(lo) {
            Some(k) => {
                mass[k] += c as f64;
                0.0
            }
            None => c as f64,
        };
    }
    if hi <= low || lo >= high {
        return c as f64;
    }
    let w = b.width();
    let first = (((lo.max(low) - low) / w).floor() as usize).min(n - 1);
    let last = (((hi.min(high) - low) / w).ceil() as usize).clamp(first + 1, n);
    // the fraction of the bucket first: `c / (hi − lo)` overflows for a subnormal width
    let span = hi - lo;
    let part = |len: f64| c as f64 * (len / span).min(1.0);
    for (k, (m, s)) in mass[first..last]
        .iter_mut()
        .zip(&mut straddle[first..last])
        .enumerate()
    {
        let e0 = low + (first + k) as f64 * w;
        let e1 = if first + k + 1 == n { high } else { e0 + w };
        let overlap = hi.min(e1) - lo.max(e0);
        if overlap > 0.0 {
            *m += part(overlap);
            if lo < e0 || hi > e1 {
                *s += c;
            }
        }
    }
    part((low - lo).max(0.0)) + part((hi - high).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::{PdfRange, QuantileSketch};
    use crate::ensemble::Bins;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    fn normals(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
    }

    fn sketch(x: &[f64], alpha: f64) -> QuantileSketch {
        let mut s = QuantileSketch::new(alpha).unwrap();
        x.iter().for_each(|&v| s.push(v));
        s
    }

    /// Every bin's mass equals the exact fraction of the samples in it, up to the
    /// counts of the buckets straddling its edges (the stated bound).
    #[test]
    fn bin_masses_are_exact_but_for_the_straddling_buckets() {
        let x = normals(5000, 3);
        for alpha in [0.001, 0.01, 0.05] {
            let pdf = sketch(&x, alpha)
                .binned_pdf(24, PdfRange::Given(-3.0, 3.0))
                .unwrap();
            let b = Bins::new(-3.0, 3.0, 24).unwrap();
            let mut exact = [0u64; 24];
            for &v in &x {
                if let Some(k) = b.index(v) {
                    exact[k] += 1;
                }
            }
            let n = x.len() as f64;
            for (k, (&count, (&d, &bound))) in exact
                .iter()
                .zip(pdf.density().iter().zip(pdf.straddling()))
                .enumerate()
            {
                let (got, want) = (d * b.width(), count as f64 / n);
                assert!(
                    (got - want).abs() <= bound + 1e-12,
                    "alpha {alpha} bin {k}: {got} vs {want} (bound {bound})"
                );
            }
            let inside: u64 = exact.iter().sum();
            let out = 1.0 - inside as f64 / n;
            let ends = pdf.straddling()[0] + pdf.straddling()[23];
            assert!((pdf.outside() - out).abs() <= ends + 1e-12);
        }
    }

    #[test]
    fn the_support_holds_every_sample_and_zeros_count_at_zero() {
        let mut x = normals(3000, 5);
        x.extend([0.0; 30]);
        let s = sketch(&x, 0.01);
        let pdf = s.binned_pdf(31, PdfRange::Support).unwrap();
        assert_eq!(pdf.outside(), 0.0);
        assert!((pdf.integral() - 1.0).abs() < 1e-12);
        let (lo, hi) = pdf.bins().range();
        let (min, max) = x
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(lo <= min && hi >= max);
        assert!(lo >= min * 1.0201 && hi <= max * 1.0201); // within one bucket, α = 0.01
                                                           // the bin of 0 holds the zeros' mass at least
        let k = pdf.bins().index(0.0).unwrap();
        assert!(pdf.density()[k] * pdf.bins().width() >= 30.0 / x.len() as f64);
        assert_eq!(pdf.range_rule(), PdfRange::Support);
    }

    #[test]
    fn a_central_range_leaves_at_most_its_complement_outside() {
        let mut x = normals(4000, 9);
        x.extend([50.0, -80.0]); // far outliers: the support would leave the bins empty
        let s = sketch(&x, 0.005);
        for c in [0.9, 0.99, 0.999] {
            let pdf = s.binned_pdf(40, PdfRange::Central(c)).unwrap();
            assert!(pdf.outside() <= 1.0 - c + 1e-12, "{c}: {}", pdf.outside());
            let (lo, hi) = pdf.bins().range();
            assert!(lo > -5.0 && hi < 5.0, "{c}: [{lo}, {hi})");
            assert!((pdf.integral() + pdf.outside() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn the_density_is_a_function_of_the_multiset() {
        let x = normals(2000, 11);
        let whole = sketch(&x, 0.01);
        let mut a = sketch(&x[1200..], 0.01);
        let rev: Vec<f64> = x[..1200].iter().rev().copied().collect();
        a.merge(&sketch(&rev, 0.01)).unwrap();
        for r in [
            PdfRange::Support,
            PdfRange::Central(0.95),
            PdfRange::Given(-1.0, 2.0),
        ] {
            assert_eq!(
                whole.binned_pdf(17, r).unwrap(),
                a.binned_pdf(17, r).unwrap()
            );
        }
    }

    #[test]
    fn bad_requests_are_refused() {
        let empty = QuantileSketch::new(0.01).unwrap();
        assert!(empty.binned_pdf(10, PdfRange::Support).is_err());
        let mut nan = QuantileSketch::new(0.01).unwrap();
        nan.push(f64::NAN);
        assert!(nan.binned_pdf(10, PdfRange::Support).is_err());
        let s = sketch(&normals(100, 1), 0.01);
        assert!(s.binned_pdf(0, PdfRange::Support).is_err());
        assert!(s.binned_pdf(usize::MAX, PdfRange::Support).is_err());
        for c in [0.0, 1.0, -0.5, f64::NAN, f64::INFINITY] {
            assert!(s.binned_pdf(10, PdfRange::Central(c)).is_err(), "{c}");
        }
        assert!(s.binned_pdf(10, PdfRange::Given(1.0, -1.0)).is_err());
        assert!(s.binned_pdf(10, PdfRange::Given(f64::NAN, 1.0)).is_err());
        let mut point = QuantileSketch::new(0.01).unwrap();
        point.push(0.0);
        assert!(point.binned_pdf(10, PdfRange::Support).is_err()); // one value: no range
    }
}
