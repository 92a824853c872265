//! Exact, order-independent summation of `f64` values.
//!
//! The ensemble's statistics must be bit-identical for any number of threads, any batch
//! size and any split into shards. Floating-point addition is not associative, so every
//! sum the statistics need is kept *exactly*, in a fixed-point superaccumulator that
//! covers the whole `f64` range: adding the same values in any order, or merging partial
//! sums in any grouping, gives the same digits, and every statistic is a deterministic
//! function of those digits.

/// Weight of digit 0 is `2^E0`; `E0 ≤ −1074` (the smallest subnormal) and a multiple of 32.
const E0: i32 = -1088;
/// Number of 32-bit digits: enough for `2^1024` plus headroom for carries.
const DIGITS: usize = 70;
/// Additions allowed before carries must be propagated (each adds < 2^32 to a digit;
/// an `i64` digit holds 2^62 safely).
const CARRY_EVERY: u32 = 1 << 29;

/// Flags of the non-finite terms of an [`ExactSum`].
const NAN: u8 = 1;
const POS_INF: u8 = 2;
const NEG_INF: u8 = 4;

/// The largest magnitude the top digit may hold after carries are propagated: the sum
/// then lies within `±2^1152`, far beyond `f64::MAX`; beyond it the sum saturates to ±∞.
const TOP_LIMIT: i64 = 1 << 32;

/// The largest magnitude a stored digit may have (before carries are propagated), so
/// that propagating them cannot overflow an `i64`.
#[cfg(feature = "serde")]
const DIGIT_LIMIT: i64 = 1 << 62;

/// An exact sum of `f64` values, with IEEE semantics for non-finite terms.
///
/// Finite terms are summed exactly, in any order. A NaN term makes the sum NaN; an
/// infinite one makes it ±∞ (`+∞ + −∞` is NaN), as IEEE addition would: a non-finite
/// term is never dropped. A finite total beyond `±2^1152` (it would take more than
/// `2^128` terms of `f64::MAX`) saturates to ±∞.
///
/// ```
/// use geardyn::ensemble::ExactSum;
/// let mut a = ExactSum::default();
/// for x in [1e300, 1.0, -1e300, 1e-300] {
///     a.add(x);
/// }
/// assert_eq!(a.to_f64(), 1.0 + 1e-300); // nothing was lost
/// a.add(f64::INFINITY);
/// assert_eq!(a.to_f64(), f64::INFINITY); // nor is a non-finite term
/// assert!(!a.is_finite());
/// ```
#[derive(Clone)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "serde_repr::RawExactSum", into = "serde_repr::RawExactSum")
)]
pub struct ExactSum {
    digits: [i64; DIGITS],
    pending: u32,
    /// The non-finite terms added ([`NAN`], [`POS_INF`], [`NEG_INF`]).
    specials: u8,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self {
            digits: [0; DIGITS],
            pending: 0,
            specials: 0,
        }
    }
}

/// Two sums are equal when their values are (whatever order they were built in): the
/// same exact finite value, or the same non-finite value.
impl PartialEq for ExactSum {
    fn eq(&self, other: &Self) -> bool {
        match (self.special_value(), other.special_value()) {
            (None, None) => self.canonical() == other.canonical(),
            (Some(a), Some(b)) => a.to_bits() == b.to_bits(),
            _ => false,
        }
    }
}

impl Eq for ExactSum {}

impl core::fmt::Debug for ExactSum {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ExactSum")
            .field("value", &self.to_f64())
            .finish()
    }
}

impl ExactSum {
    /// Add a value: exactly if it is finite; a NaN or infinite value makes the sum
    /// non-finite ([`ExactSum::is_finite`]).
    #[inline]
    pub fn add(&mut self, x: f64) {
        if x == 0.0 {
            return;
        }
        if !x.is_finite() {
            self.specials |= if x.is_nan() {
                NAN
            } else if x > 0.0 {
                POS_INF
            } else {
                NEG_INF
            };
            return;
        }
        let bits = x.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i32;
        let fraction = bits & ((1u64 << 52) - 1);
        let (mantissa, e) = if exponent == 0 {
            (fraction, -1074)
        } else {
            (fraction | (1u64 << 52), exponent - 1075)
        };
        let shift = (e - E0) as u32;
        let word = (shift / 32) as usize;
        let offset = shift % 32;
        let v = (mantissa as u128) << offset;
        let sign: i64 = if bits >> 63 == 1 { -1 } else { 1 };
        self.digits[word] += sign * (v as u64 & 0xffff_ffff) as i64;
        self.digits[word + 1] += sign * ((v >> 32) as u64 & 0xffff_ffff) as i64;
        self.digits[word + 2] += sign * ((v >> 64) as u64) as i64;
        self.pending += 1;
        if self.pending >= CARRY_EVERY {
            self.normalize();
        }
    }

    /// Add another exact sum.
    pub fn merge(&mut self, other: &ExactSum) {
        self.normalize();
        let mut o = other.clone();
        o.normalize();
        // both top digits lie within ±TOP_LIMIT, every other digit in [0, 2^32): no
        // overflow
        for (a, b) in self.digits.iter_mut().zip(o.digits.iter()) {
            *a += *b;
        }
        self.specials |= o.specials;
        self.pending = 1;
        self.normalize();
    }

    /// Whether no NaN or infinite term was added (and the total did not saturate).
    pub fn is_finite(&self) -> bool {
        self.specials == 0
    }

    /// The value of a non-finite sum (`None` for a finite one).
    fn special_value(&self) -> Option<f64> {
        let s = self.specials;
        if s == 0 {
            None
        } else if s & NAN != 0 || s & (POS_INF | NEG_INF) == POS_INF | NEG_INF {
            Some(f64::NAN)
        } else if s & POS_INF != 0 {
            Some(f64::INFINITY)
        } else {
            Some(f64::NEG_INFINITY)
        }
    }

    /// Propagate carries so that every digit but the top one lies in `[0, 2^32)`; a total
    /// whose top digit leaves `±TOP_LIMIT` saturates to ±∞.
    fn normalize(&mut self) {
        let mut carry = 0i64;
        for d in self.digits.iter_mut().take(DIGITS - 1) {
            let v = *d + carry;
            carry = v >> 32;
            *d = v & 0xffff_ffff;
        }
        let top = self.digits[DIGITS - 1] + carry;
        self.digits[DIGITS - 1] = top;
        if !(-TOP_LIMIT..TOP_LIMIT).contains(&top) {
            self.specials |= if top > 0 { POS_INF } else { NEG_INF };
            self.digits = [0; DIGITS];
        }
        self.pending = 0;
    }

    /// The canonical digits (carries propagated).
    fn canonical(&self) -> [i64; DIGITS] {
        let mut c = self.clone();
        c.normalize();
        c.digits
    }

    /// The sum as a double-double `(hi, lo)` with `hi + lo` within about 2⁻¹⁰⁶ relative of
    /// the exact value; a deterministic function of the exact sum. A non-finite sum is
    /// `(NaN or ±∞, 0)`.
    pub fn to_double_double(&self) -> (f64, f64) {
        let mut c = self.clone();
        c.normalize();
        if let Some(v) = c.special_value() {
            return (v, 0.0);
        }
        // A negative total has a negative top digit: work with its magnitude.
        let negative = c.digits[DIGITS - 1] < 0;
        if negative {
            c.digits.iter_mut().for_each(|x| *x = -*x);
            c.normalize();
        }
        let d = c.digits;
        // Sum from the top down in double-double: each digit is exact in f64.
        let (mut hi, mut lo) = (0.0f64, 0.0f64);
        for (j, &x) in d.iter().enumerate().rev() {
            if x == 0 {
                continue;
            }
            let term = ldexp(x as f64, 32 * j as i32 + E0);
            let (s, e) = two_sum(hi, term);
            let (s2, e2) = fast_two_sum(s, e + lo);
            hi = s2;
            lo = e2;
        }
        if negative {
            (-hi, -lo)
        } else {
            (hi, lo)
        }
    }

    /// The sum rounded to `f64` (deterministic).
    pub fn to_f64(&self) -> f64 {
        let (hi, lo) = self.to_double_double();
        hi + lo
    }
}

/// `x · 2^e`, exact whenever the result is representable (`x` an integer below 2^53).
fn ldexp(x: f64, e: i32) -> f64 {
    let pow2 = |e: i32| f64::from_bits(((e + 1023) as u64) << 52);
    if e > 1023 {
        x * pow2(1023)
            * if e - 1023 > 1023 {
                f64::INFINITY
            } else {
                pow2(e - 1023)
            }
    } else if e >= -1022 {
        x * pow2(e)
    } else {
        // two steps keep the intermediate normal; the final product is a multiple of
        // 2^-1074 and so exact
        x * pow2(e + 128) * pow2(-128)
    }
}

#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

#[inline]
pub(crate) fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[cfg(feature = "serde")]
mod serde_repr {
    use super::{ExactSum, DIGITS, DIGIT_LIMIT, NAN, NEG_INF, POS_INF};
    use crate::error::{Error, MergeError};

    /// The stored form of an [`ExactSum`]: its canonical digits (carries propagated) and
    /// the flags of its non-finite terms.
    #[derive(Debug, serde::Serialize, serde::Deserialize)]
    pub struct RawExactSum {
        digits: Vec<i64>,
        #[serde(default)]
        pending: u32,
        #[serde(default)]
        specials: u8,
    }

    impl From<ExactSum> for RawExactSum {
        fn from(s: ExactSum) -> Self {
            Self {
                digits: s.canonical().to_vec(),
                pending: 0,
                specials: s.specials,
            }
        }
    }

    /// A stored sum refused: shown as `invalid shard: ` and the [`MergeError`], as every
    /// refused shard document is.
    #[derive(Debug)]
    pub struct Refused(Error);

    impl core::fmt::Display for Refused {
        fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            write!(f, "invalid shard: {}", self.0)
        }
    }

    impl TryFrom<RawExactSum> for ExactSum {
        type Error = Refused;
        fn try_from(raw: RawExactSum) -> Result<Self, Refused> {
            check(raw).map_err(Refused)
        }
    }

    /// The sum a stored one stands for, if it is one the library writes.
    fn check(raw: RawExactSum) -> Result<ExactSum, Error> {
        let got = raw.digits.len();
        let digits: [i64; DIGITS] = raw.digits.try_into().map_err(|_| MergeError::DigitCount {
            expected: DIGITS,
            got,
        })?;
        if let Some((index, &digit)) = digits
            .iter()
            .enumerate()
            .find(|(_, d)| !(-DIGIT_LIMIT..=DIGIT_LIMIT).contains(*d))
        {
            return Err(MergeError::DigitOutOfRange {
                index,
                digit,
                limit: DIGIT_LIMIT,
            }
            .into());
        }
        if raw.specials & !(NAN | POS_INF | NEG_INF) != 0 {
            return Err(MergeError::UnknownFlags {
                flags: raw.specials,
            }
            .into());
        }
        let mut s = ExactSum {
            digits,
            pending: 1,
            specials: 0,
        };
        s.normalize();
        if s.specials != 0 {
            return Err(MergeError::SumOutOfRange.into());
        }
        s.specials = raw.specials;
        Ok(s)
    }
}

// Double-double arithmetic (Dekker, Knuth): enough for the variance and the higher
// moments from the exact sums.

/// `a · b = p + e` exactly (Dekker's product with Veltkamp splitting: no FMA needed, exact
/// for `|a|, |b| < 2^996` and products that neither overflow nor underflow).
#[inline]
pub(crate) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    #[inline]
    fn split(x: f64) -> (f64, f64) {
        let c = 134_217_729.0 * x; // 2^27 + 1
        let hi = c - (c - x);
        (hi, x - hi)
    }
    let p = a * b;
    if !p.is_finite() || p == 0.0 {
        return (p, 0.0);
    }
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, e)
}

/// `(ah + al) + (bh + bl)` as a double-double.
pub(crate) fn dd_add(ah: f64, al: f64, bh: f64, bl: f64) -> (f64, f64) {
    let (s, e) = two_sum(ah, bh);
    let e = e + al + bl;
    fast_two_sum(s, e)
}

/// `(ah + al) · (bh + bl)` as a double-double.
pub(crate) fn dd_mul(ah: f64, al: f64, bh: f64, bl: f64) -> (f64, f64) {
    let (p, e) = two_prod(ah, bh);
    let e = e + ah * bl + al * bh;
    fast_two_sum(p, e)
}

/// `(ah + al) / b` as a double-double.
pub(crate) fn dd_div(ah: f64, al: f64, b: f64) -> (f64, f64) {
    let q1 = ah / b;
    let (p, e) = two_prod(q1, b);
    let r = ((ah - p) - e + al) / b;
    fast_two_sum(q1, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_and_grouping_do_not_change_the_digits() {
        let xs: Vec<f64> = (0..2000)
            .map(|i| ((i as f64) * 0.7311).sin() * 10f64.powi((i % 40) - 20))
            .collect();
        let mut forward = ExactSum::default();
        xs.iter().for_each(|&x| forward.add(x));
        let mut backward = ExactSum::default();
        xs.iter().rev().for_each(|&x| backward.add(x));
        let mut a = ExactSum::default();
        let mut b = ExactSum::default();
        xs[..777].iter().for_each(|&x| a.add(x));
        xs[777..].iter().for_each(|&x| b.add(x));
        a.merge(&b);
        assert_eq!(forward.canonical(), backward.canonical());
        assert_eq!(forward.canonical(), a.canonical());
        assert_eq!(forward.to_f64().to_bits(), a.to_f64().to_bits());
    }

    #[test]
    fn sums_are_exact() {
        let mut s = ExactSum::default();
        s.add(1.0);
        s.add(1e-30);
        s.add(-1.0);
        assert_eq!(s.to_f64(), 1e-30);
        let mut t = ExactSum::default();
        for _ in 0..10 {
            t.add(0.1);
        }
        // the exact sum of ten copies of fl(0.1), correctly represented
        let (hi, lo) = t.to_double_double();
        assert_eq!(hi, 1.0);
        assert!((lo - 5.551115123125783e-17).abs() < 1e-32, "{lo}");
        let mut n = ExactSum::default();
        n.add(-3.5);
        n.add(1.25);
        assert_eq!(n.to_f64(), -2.25);
        let mut sub = ExactSum::default();
        sub.add(f64::MIN_POSITIVE / 8.0);
        sub.add(f64::MAX);
        sub.add(-f64::MAX);
        assert_eq!(sub.to_f64(), f64::MIN_POSITIVE / 8.0);
    }
}
