//! A mergeable quantile sketch of relative accuracy `α` (DDSketch).

use crate::check;
use crate::error::{MergeError, Result};
use crate::limits::MAX_SKETCH_BUCKETS;
#[cfg(feature = "serde")]
use crate::serde_io::validated_serde;

use super::moments::add_counts;

/// The smallest relative accuracy a sketch accepts.
pub(crate) const MIN_ALPHA: f64 = 1e-6;

/// `ln x` for a finite `x > 0`, with basic arithmetic only: IEEE addition, multiplication
/// and division are correctly rounded, so the result (and every bucket index) is the same
/// bits on every platform and build, which a library `ln` does not promise. Accurate to a
/// few units in the last place.
fn ln(x: f64) -> f64 {
    const TWO_54: f64 = 18_014_398_509_481_984.0;
    let (mut bits, mut e) = (x.to_bits(), 0i32);
    if bits >> 52 == 0 {
        // subnormal: scale into the normal range (exact)
        bits = (x * TWO_54).to_bits();
        e = -54;
    }
    e += ((bits >> 52) & 0x7ff) as i32 - 1023;
    // x = m · 2^e with m in [√½, √2)
    let mut m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m > core::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    // ln m = 2 atanh(s) = 2 (s + s³/3 + s⁵/5 + …), |s| <= 0.1716, s² <= 0.0295: the
    // terms beyond s²³/23 are below 2⁻⁶⁰ of the first
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut p = 0.0;
    for k in (0..12).rev() {
        p = p * s2 + 1.0 / (2 * k + 1) as f64;
    }
    2.0 * s * p + e as f64 * core::f64::consts::LN_2
}

/// Counts of consecutive buckets `offset, offset + 1, …` of one sign, at most
/// [`MAX_SKETCH_BUCKETS`] of them. Canonical: empty, or the first and the last count
/// non-zero, so that equal multisets of samples give equal stores.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Store {
    offset: i32,
    counts: Vec<u64>,
}

impl Store {
    /// The highest bucket index (the store is not empty).
    fn top(&self) -> i32 {
        self.offset + self.counts.len() as i32 - 1
    }

    /// Add `n > 0` samples to bucket `i`: a bucket below `top − (cap − 1)` counts in that
    /// one, and a new top collapses the buckets that fall below the window into its
    /// lowest bucket. The result is the counts of `max(i, T − cap + 1)` over every sample,
    /// `T` the highest index ever added: it does not depend on the order.
    fn add(&mut self, i: i32, n: u64) {
        const CAP: i32 = MAX_SKETCH_BUCKETS as i32;
        if self.counts.is_empty() {
            self.offset = i;
            self.counts.push(n);
            return;
        }
        let top = self.top();
        if i > top {
            let floor = i - (CAP - 1);
            if floor > self.offset {
                let k = ((floor - self.offset) as usize).min(self.counts.len());
                let below: u64 = self.counts.drain(..k).sum();
                if self.counts.is_empty() {
                    self.counts.push(0);
                }
                self.counts[0] += below;
                self.offset = floor;
            }
            self.counts.resize((i - self.offset + 1) as usize, 0);
            *self.counts.last_mut().expect("not empty") += n;
        } else {
            let i = i.max(top - (CAP - 1));
            if i < self.offset {
                let more = (self.offset - i) as usize;
                self.counts.splice(0..0, core::iter::repeat_n(0, more));
                self.offset = i;
            }
            self.counts[(i - self.offset) as usize] += n;
        }
    }

    /// Add the buckets of another store (exactly as if its samples were added one by one).
    fn merge(&mut self, other: &Store) {
        let mut i = other.counts.len();
        // the top first, so that the window moves at most once
        if let Some(&c) = other.counts.last() {
            self.add(other.top(), c);
            i -= 1;
        }
        for (k, &c) in other.counts[..i].iter().enumerate() {
            if c > 0 {
                self.add(other.offset + k as i32, c);
            }
        }
    }

    fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The non-empty buckets `(index, count)` in increasing index.
    fn buckets(&self) -> impl DoubleEndedIterator<Item = (i32, u64)> + '_ {
        let o = self.offset;
        self.counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(move |(k, &c)| (o + k as i32, c))
    }
}

/// A density estimate from a [`QuantileSketch`] without choosing a range: its buckets as
/// bins, from the most negative to the most positive finite sample.
///
/// Bin `k` is `[edges[k], edges[k + 1])` with density `count / (finite samples · width)`;
/// the bin between the negative and the positive buckets (when both hold samples) has
/// density 0. Samples equal to zero are a point mass, not in the densities: their
/// fraction is [`SketchPdf::zeros`]. The densities integrate to the fraction of finite
/// samples that are not zero.
///
/// With the `serde` feature it is read back only if it has one edge more than densities
/// (none without densities), edges increasing, densities `>= 0` and `zeros` in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct SketchPdf {
    pub(crate) edges: Vec<f64>,
    /// Infinite for a bucket so deep in the subnormal range that its edges round equal.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_floats"))]
    pub(crate) density: Vec<f64>,
    pub(crate) zeros: f64,
}

#[cfg(feature = "serde")]
validated_serde!(SketchPdf, "sketch pdf");

impl SketchPdf {
    /// The invariants of a density the library makes (checked on reading, alone or in a
    /// [`Summary`](super::Summary)).
    pub(crate) fn validate(&self) -> Result<()> {
        use crate::error::DataError;
        let edges = if self.density.is_empty() {
            0
        } else {
            self.density.len() + 1
        };
        if self.edges.len() != edges {
            return check::same_len("pdf edges", self.edges.len(), edges);
        }
        super::summary::increasing("pdf edges", &self.edges, false)?;
        let bad =
            |what: &'static str, value: f64| Err(DataError::Inadmissible { what, value }.into());
        if let Some(&d) = self.density.iter().find(|&&d| !(d >= 0.0)) {
            return bad("pdf density", d);
        }
        if !(0.0..=1.0).contains(&self.zeros) {
            return bad("pdf zeros", self.zeros);
        }
        Ok(())
    }
    /// The bin edges (one more than the densities; empty without non-zero samples).
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }
    /// The density per bin.
    pub fn density(&self) -> &[f64] {
        &self.density
    }
    /// The bin centres (midpoints of the edges).
    pub fn centers(&self) -> Vec<f64> {
        self.edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
    }
    /// The fraction of finite samples equal to zero (a point mass; 0 without samples).
    pub fn zeros(&self) -> f64 {
        self.zeros
    }
}

/// A mergeable quantile sketch of relative accuracy `α` (DDSketch: Masson, Rim and Lee,
/// "DDSketch: a fast and fully-mergeable quantile sketch with relative-error guarantees",
/// PVLDB 12(12), 2019).
///
/// A finite sample `x ≠ 0` counts in bucket `i = ⌈log_γ |x|⌉`, `γ = (1 + α)/(1 − α)`, of
/// the store of its sign; zeros and non-finite samples are counted apart. The quantile
/// `q` is the sample of rank `⌊q (n − 1)⌋` (from 0, in increasing order, over the `n`
/// finite samples) up to a relative error `α`: the bucket holding it is returned as
/// `±2γ^i/(γ + 1)`, within `α` of every value in `(γ^(i−1), γ^i]`.
///
/// The sketch holds integer counts only, and a sample's bucket is a function of its bits
/// alone (computed with basic arithmetic, the same on every platform): the sketch is a
/// function of the multiset of samples, so pushing in any order and merging shards in any
/// grouping give equal sketches and bit-identical quantiles.
///
/// # Memory cap
///
/// Each store holds at most [`MAX_SKETCH_BUCKETS`] (`cap`) consecutive buckets: when the
/// highest index of a store is `T`, the samples of that sign below `γ^(T − cap)` in
/// magnitude are counted in bucket `T − cap + 1`, the lowest one kept (DDSketch's collapse
/// of the lowest buckets). The rule depends on `T` alone — the largest magnitude of the
/// sign — so it keeps the sketch a function of the multiset. Its effect: quantiles of
/// magnitudes above `max |x| · γ^(1 − cap)` keep the relative accuracy `α`; smaller ones
/// are returned as that bucket's value, larger in magnitude but at most
/// `max |x| · γ^(2 − cap)` — with `α = 0.01` about `10^(−35)` of the largest magnitude,
/// with `α = 0.001` about `1/3600` of it.
/// The collapse is rarely reached: a sketch of samples spanning a range of magnitudes
/// `r` holds about `ln r / (2α)` buckets per sign.
///
/// ```
/// use geardyn::ensemble::QuantileSketch;
/// let mut a = QuantileSketch::new(0.01)?;
/// let mut b = QuantileSketch::new(0.01)?;
/// for i in 1..=1000 {
///     let x = i as f64;
///     if i % 3 == 0 { a.push(x) } else { b.push(x) }
/// }
/// a.merge(&b)?;
/// assert_eq!(a.count(), 1000);
/// let median = a.quantile(0.5)?; // the exact one is 500
/// assert!((median - 500.0).abs() <= 0.01 * 500.0);
/// let pdf = a.pdf(); // no range chosen
/// assert_eq!(pdf.edges().len(), pdf.density().len() + 1);
/// assert!(QuantileSketch::new(1.5).is_err());
/// assert!(a.merge(&QuantileSketch::new(0.02)?).is_err());
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct QuantileSketch {
    alpha: f64,
    positive: Store,
    negative: Store,
    zero: u64,
    non_finite: u64,
}

#[cfg(feature = "serde")]
validated_serde!(QuantileSketch, "shard");

/// `α` within `[1e-6, 1)`.
pub(crate) fn check_alpha(alpha: f64) -> Result<f64> {
    check::in_range("alpha", alpha, MIN_ALPHA, 1.0, false, "[1e-6, 1)")
}

impl QuantileSketch {
    /// An empty sketch of relative accuracy `alpha`, `1e-6 <= alpha < 1` (below `1e-6`,
    /// `γ − 1` is too close to the rounding of `γ`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for NaN or ±∞,
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`alpha`) outside
    /// `[1e-6, 1)`.
    pub fn new(alpha: f64) -> Result<Self> {
        check_alpha(alpha)?;
        Ok(Self {
            alpha,
            positive: Store::default(),
            negative: Store::default(),
            zero: 0,
            non_finite: 0,
        })
    }
    /// The relative accuracy `α`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// `γ = (1 + α)/(1 − α)`.
    fn gamma(&self) -> f64 {
        (1.0 + self.alpha) / (1.0 - self.alpha)
    }
    /// The bucket of a finite magnitude `a > 0`.
    #[inline]
    fn index(a: f64, ln_gamma: f64) -> i32 {
        (ln(a) / ln_gamma).ceil() as i32
    }
    /// `γ^i`, at most `f64::MAX`.
    fn edge(i: i32, ln_gamma: f64) -> f64 {
        (i as f64 * ln_gamma).exp().min(f64::MAX)
    }
    /// Count one sample (a NaN or infinite one apart, [`QuantileSketch::non_finite`]).
    #[inline]
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            self.non_finite += 1;
        } else if x == 0.0 {
            self.zero += 1;
        } else {
            let i = Self::index(x.abs(), ln(self.gamma()));
            let store = if x > 0.0 {
                &mut self.positive
            } else {
                &mut self.negative
            };
            store.add(i, 1);
        }
    }
    /// Merge a sketch of the same accuracy (exact: the result is the sketch of all the
    /// samples, in any grouping).
    ///
    /// # Errors
    ///
    /// [`MergeError::SketchAccuracyMismatch`] for another `α`,
    /// [`MergeError::CountOverflow`] if the merged count would exceed `2^63` (nothing
    /// merged).
    pub fn merge(&mut self, other: &QuantileSketch) -> Result<()> {
        if self.alpha.to_bits() != other.alpha.to_bits() {
            return Err(MergeError::SketchAccuracyMismatch {
                expected: self.alpha,
                got: other.alpha,
            }
            .into());
        }
        add_counts(self.count(), other.count())?;
        self.positive.merge(&other.positive);
        self.negative.merge(&other.negative);
        self.zero += other.zero;
        self.non_finite += other.non_finite;
        Ok(())
    }
    /// Number of samples (non-finite ones included).
    pub fn count(&self) -> u64 {
        self.finite() + self.non_finite
    }
    /// Number of finite samples (those the quantiles are of).
    pub fn finite(&self) -> u64 {
        self.positive.total() + self.negative.total() + self.zero
    }
    /// Number of NaN or infinite samples.
    pub fn non_finite(&self) -> u64 {
        self.non_finite
    }
    /// Number of samples equal to zero.
    pub fn zeros(&self) -> u64 {
        self.zero
    }
    /// Buckets held, both stores (the memory: 8 bytes each).
    pub fn buckets(&self) -> usize {
        self.positive.counts.len() + self.negative.counts.len()
    }
    /// The quantile `q` of the finite samples, within a relative error `α` of the sample of
    /// rank `⌊q (n − 1)⌋` (NaN without finite samples).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) /
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`q`) outside `[0, 1]`.
    pub fn quantile(&self, q: f64) -> Result<f64> {
        check::in_range("q", q, 0.0, 1.0, true, "[0, 1]")?;
        let n = self.finite();
        if n == 0 {
            return Ok(f64::NAN);
        }
        let rank = ((q * (n - 1) as f64).floor() as u64).min(n - 1);
        let lg = ln(self.gamma());
        let value = |i: i32| Self::edge(i, lg) * (2.0 / (self.gamma() + 1.0));
        let mut seen = 0u64;
        for (i, c) in self.negative.buckets().rev() {
            seen += c;
            if seen > rank {
                return Ok(-value(i));
            }
        }
        seen += self.zero;
        if seen > rank {
            return Ok(0.0);
        }
        for (i, c) in self.positive.buckets() {
            seen += c;
            if seen > rank {
                return Ok(value(i));
            }
        }
        unreachable!("the rank is below the count")
    }
    /// The quantiles `qs`, each as [`QuantileSketch::quantile`] (all checked first).
    ///
    /// # Errors
    ///
    /// Those of [`QuantileSketch::quantile`] for the first `q` outside `[0, 1]`.
    pub fn quantiles(&self, qs: &[f64]) -> Result<Vec<f64>> {
        for &q in qs {
            check::in_range("q", q, 0.0, 1.0, true, "[0, 1]")?;
        }
        qs.iter().map(|&q| self.quantile(q)).collect()
    }
    /// The sketch's buckets in increasing order of value, each `(low, high, count)`:
    /// the negative store's `[−γ^i, −γ^(i−1))`, the zeros as `(0, 0, zeros)`, then the
    /// positive store's `[γ^(i−1), γ^i)`; empty buckets left out.
    pub(crate) fn spans(&self) -> Vec<(f64, f64, u64)> {
        let lg = ln(self.gamma());
        let mut out =
            Vec::with_capacity(self.negative.counts.len() + self.positive.counts.len() + 1);
        for (i, c) in self.negative.buckets().rev() {
            out.push((-Self::edge(i, lg), -Self::edge(i - 1, lg), c));
        }
        if self.zero > 0 {
            out.push((0.0, 0.0, self.zero));
        }
        for (i, c) in self.positive.buckets() {
            out.push((Self::edge(i - 1, lg), Self::edge(i, lg), c));
        }
        out
    }
    /// The density estimate of the buckets ([`SketchPdf`]): bucket `i` of the positive
    /// store is the bin `[γ^(i−1), γ^i)`, of the negative store `[−γ^i, −γ^(i−1))`; a
    /// density is `count / (finite samples · width)`.
    pub fn pdf(&self) -> SketchPdf {
        let n = self.finite();
        let lg = ln(self.gamma());
        let mut edges = Vec::new();
        let mut counts = Vec::new();
        let neg = &self.negative;
        if !neg.counts.is_empty() {
            edges.push(-Self::edge(neg.top(), lg));
            for (k, &c) in neg.counts.iter().enumerate().rev() {
                edges.push(-Self::edge(neg.offset + k as i32 - 1, lg));
                counts.push(c);
            }
        }
        let pos = &self.positive;
        if !pos.counts.is_empty() {
            let low = Self::edge(pos.offset - 1, lg);
            if !edges.is_empty() {
                counts.push(0); // the gap between the stores
            }
            edges.push(low);
            for (k, &c) in pos.counts.iter().enumerate() {
                edges.push(Self::edge(pos.offset + k as i32, lg));
                counts.push(c);
            }
        }
        let density = counts
            .iter()
            .zip(edges.windows(2))
            .map(|(&c, w)| {
                if c == 0 {
                    0.0
                } else {
                    c as f64 / (n as f64 * (w[1] - w[0]))
                }
            })
            .collect();
        let zeros = if n == 0 {
            0.0
        } else {
            self.zero as f64 / n as f64
        };
        SketchPdf {
            edges,
            density,
            zeros,
        }
    }
}

#[cfg(feature = "serde")]
impl QuantileSketch {
    /// The indices of the smallest subnormal and of `f64::MAX`: every bucket lies within.
    fn index_range(&self) -> (i32, i32) {
        let lg = ln(self.gamma());
        (Self::index(5e-324, lg), Self::index(f64::MAX, lg))
    }
    /// The invariants of a sketch the library writes (checked on reading).
    pub(crate) fn validate(&self) -> Result<()> {
        if check_alpha(self.alpha).is_err() {
            return Err(MergeError::InvalidSketchAccuracy { alpha: self.alpha }.into());
        }
        let (low, high) = self.index_range();
        for (store, s) in [("positive", &self.positive), ("negative", &self.negative)] {
            let n = s.counts.len();
            let canonical = s.counts.first() != Some(&0)
                && s.counts.last() != Some(&0)
                && (n > 0 || s.offset == 0);
            if n > MAX_SKETCH_BUCKETS || !canonical {
                return Err(MergeError::SketchBuckets {
                    store,
                    buckets: n,
                    limit: MAX_SKETCH_BUCKETS,
                }
                .into());
            }
            let (first, last) = (i64::from(s.offset), i64::from(s.offset) + n as i64 - 1);
            if n > 0 && (first < i64::from(low) || last > i64::from(high)) {
                return Err(MergeError::SketchIndexOutOfRange {
                    store,
                    first,
                    last,
                    low: low.into(),
                    high: high.into(),
                }
                .into());
            }
        }
        let counts = self.positive.counts.iter().chain(&self.negative.counts);
        super::moments::check_total("sketch total", counts.chain([&self.zero, &self.non_finite]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::Distribution;

    #[test]
    fn the_logarithm_is_accurate() {
        for &x in &[
            1.0,
            2.0,
            0.5,
            1e-300,
            5e-324,
            f64::MAX,
            3.7,
            1.0 + 1e-12,
            123456.789,
        ] {
            let (a, b) = (ln(x), x.ln());
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0),
                "{x}: {a} {b}"
            );
        }
    }

    #[test]
    fn buckets_hold_their_values_within_alpha() {
        let s = QuantileSketch::new(0.01).unwrap();
        let lg = ln(s.gamma());
        let rep = 2.0 / (s.gamma() + 1.0);
        for k in 0..2000 {
            let x = 10f64.powf(-300.0 + 0.3 * k as f64);
            let i = QuantileSketch::index(x, lg);
            let v = QuantileSketch::edge(i, lg) * rep;
            assert!((v - x).abs() <= 0.01 * x * (1.0 + 1e-9), "{x} {v}");
        }
    }

    fn draw(seed: u64, n: usize, f: impl Fn(&mut rand_chacha::ChaCha8Rng) -> f64) -> Vec<f64> {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| f(&mut rng)).collect()
    }

    fn sketch_of(alpha: f64, xs: &[f64]) -> QuantileSketch {
        let mut s = QuantileSketch::new(alpha).unwrap();
        xs.iter().for_each(|&x| s.push(x));
        s
    }

    /// Every quantile level `k/200` of 20 000 samples of both signs (seed 21), zeros and
    /// magnitudes over `10^±decades` is within `α` (relative) of the exact sample quantile
    /// of rank `⌊q (n − 1)⌋` while the magnitudes fit the cap (α = 0.05 and 0.01 over
    /// 10^±12, α = 0.001 over 10^±1.5); beyond it (α = 0.001 over 10^±12) a quantile
    /// below the collapse is returned larger in magnitude, at most `max |x| γ^(2 − cap)`.
    #[test]
    fn quantiles_are_within_alpha_of_the_exact_sample_quantiles() {
        use rand::RngExt;
        for (alpha, decades) in [(0.05, 12.0), (0.01, 12.0), (0.001, 1.5), (0.001, 12.0)] {
            let xs = draw(21, 20_000, |r| {
                let u: f64 = r.random();
                let sign = if r.random::<f64>() < 0.3 { -1.0 } else { 1.0 };
                if u < 0.01 {
                    0.0
                } else {
                    sign * 10f64.powf(decades * (2.0 * r.random::<f64>() - 1.0))
                }
            });
            let mut sorted = xs.clone();
            sorted.sort_by(f64::total_cmp);
            let s = sketch_of(alpha, &xs);
            let gamma = s.gamma();
            let cap = MAX_SKETCH_BUCKETS as i32;
            for k in 0..=200 {
                let q = k as f64 / 200.0;
                let exact = sorted[(q * (xs.len() - 1) as f64).floor() as usize];
                let got = s.quantile(q).unwrap();
                let largest = if exact < 0.0 {
                    -sorted[0]
                } else {
                    sorted[xs.len() - 1]
                };
                let within = (got - exact).abs() <= alpha * exact.abs() * (1.0 + 1e-9);
                // the collapse starts between max |x| γ^(−cap) and max |x| γ^(1 − cap)
                let maybe_collapsed = exact.abs() < largest * gamma.powi(1 - cap);
                let raised = got.abs() >= exact.abs() && got.abs() <= largest * gamma.powi(2 - cap);
                let ok = within || (maybe_collapsed && raised);
                assert!(ok, "α {alpha} q {q}: {got} {exact}");
            }
            assert!(s.positive.counts.len() <= MAX_SKETCH_BUCKETS);
        }
    }

    /// Exponential samples (rate 1, n = 200 000, seed 22): the quantile `q` is `−ln(1 − q)`
    /// within `α x_q` plus 4 standard errors of a sample quantile (`√(q/((1 − q) n))`), and
    /// every bucket's density on [0.5, 2] is `e^(−x)` averaged over it within 5 standard
    /// errors of its count; the densities integrate to 1.
    #[test]
    fn quantiles_and_density_of_exponential_samples() {
        let n = 200_000;
        let alpha = 0.01;
        let s = sketch_of(alpha, &draw(22, n, |r| rand_distr::Exp1.sample(r)));
        let nf = n as f64;
        for q in [0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99] {
            let x = -(1.0f64 - q).ln();
            let sd = (q / ((1.0 - q) * nf)).sqrt();
            let got = s.quantile(q).unwrap();
            assert!((got - x).abs() <= alpha * x + 4.0 * sd, "q {q}: {got} {x}");
        }
        let pdf = s.pdf();
        let widths: Vec<f64> = pdf.edges().windows(2).map(|w| w[1] - w[0]).collect();
        let mass: f64 = pdf.density().iter().zip(&widths).map(|(d, w)| d * w).sum();
        assert!((mass - 1.0).abs() < 1e-12, "{mass}");
        for (k, w) in pdf.edges().windows(2).enumerate() {
            if w[0] >= 0.5 && w[1] <= 2.0 {
                let expected = ((-w[0]).exp() - (-w[1]).exp()) / (w[1] - w[0]);
                let sd = (expected * (w[1] - w[0]) * nf).sqrt() / (nf * (w[1] - w[0]));
                let d = pdf.density()[k];
                assert!(
                    (d - expected).abs() < 5.0 * sd,
                    "[{}, {}): {d} {expected}",
                    w[0],
                    w[1]
                );
            }
        }
    }

    #[test]
    fn the_pdf_spans_both_signs_and_sets_zeros_apart() {
        let s = sketch_of(0.1, &[-2.0, -1.0, 0.0, 0.0, 1.0, 3.0, f64::NAN]);
        assert_eq!(
            (s.count(), s.finite(), s.non_finite(), s.zeros()),
            (7, 6, 1, 2)
        );
        let pdf = s.pdf();
        assert_eq!(pdf.zeros(), 2.0 / 6.0);
        assert_eq!(pdf.edges().len(), pdf.density().len() + 1);
        assert!(pdf.edges().windows(2).all(|w| w[0] < w[1]));
        let mass: f64 = (0..pdf.density().len())
            .map(|k| pdf.density()[k] * (pdf.edges()[k + 1] - pdf.edges()[k]))
            .sum();
        assert!((mass - 4.0 / 6.0).abs() < 1e-12);
        // the gap between the stores holds nothing
        let gap = pdf.edges().iter().position(|&e| e > 0.0).unwrap() - 1;
        assert_eq!(pdf.density()[gap], 0.0);
        assert!(pdf.edges()[gap] < 0.0);
        assert_eq!(s.quantile(0.0).unwrap(), s.quantiles(&[0.0]).unwrap()[0]);
        assert!(s.quantile(0.0).unwrap() < -1.8 && s.quantile(1.0).unwrap() > 2.7);
        assert_eq!(s.quantile(0.5).unwrap(), 0.0);
        let empty = QuantileSketch::new(0.1).unwrap();
        assert!(empty.quantile(0.5).unwrap().is_nan());
        assert_eq!(empty.pdf(), SketchPdf::default());
        assert!(s.quantile(1.5).is_err() && s.quantiles(&[0.5, f64::NAN]).is_err());
    }

    #[test]
    fn the_collapse_does_not_depend_on_the_order() {
        // magnitudes over 10^±150: far more buckets than the cap at α = 0.001
        let xs: Vec<f64> = (0..5000)
            .map(|i| {
                let u = ((i as f64) * 0.618_033_988_75).fract();
                let sign = if i % 7 == 0 { -1.0 } else { 1.0 };
                sign * 10f64.powf(300.0 * u - 150.0)
            })
            .collect();
        let mut forward = QuantileSketch::new(0.001).unwrap();
        xs.iter().for_each(|&x| forward.push(x));
        let mut backward = QuantileSketch::new(0.001).unwrap();
        xs.iter().rev().for_each(|&x| backward.push(x));
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        let mut ascending = QuantileSketch::new(0.001).unwrap();
        sorted.iter().for_each(|&x| ascending.push(x));
        let mut a = QuantileSketch::new(0.001).unwrap();
        let mut b = QuantileSketch::new(0.001).unwrap();
        xs[..1234].iter().for_each(|&x| a.push(x));
        xs[1234..].iter().for_each(|&x| b.push(x));
        b.merge(&a).unwrap();
        assert!(forward.positive.counts.len() <= MAX_SKETCH_BUCKETS);
        assert_eq!(forward.positive.counts.len(), MAX_SKETCH_BUCKETS);
        for s in [&backward, &ascending, &b] {
            assert_eq!(s, &forward);
        }
        assert_eq!(forward.count(), 5000);
    }
}
