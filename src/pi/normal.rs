use nalgebra::{Matrix2, Vector2};

use crate::error::{check, Error, Result};

/// A bivariate normal density of `(x, ẋ)` (Eqs. 4.9–4.11, with the `2ρ` of Eq. 4.10
/// restored):
///
/// `p(x, ẋ) = exp(−z / (2(1 − ρ²))) / (2π σ1 σ2 √(1 − ρ²))`,
/// `z = (x−μ1)²/σ1² − 2ρ (x−μ1)(ẋ−μ2)/(σ1σ2) + (ẋ−μ2)²/σ2²`, `ρ = σ12/(σ1σ2)`.
///
/// ```
/// use geardyn::pi::BivariateNormal;
/// let p = BivariateNormal::new([0.0, 0.0], [[1.0, 0.5], [0.5, 1.0]])?;
/// assert!((p.rho() - 0.5).abs() < 1e-15);
/// // Integrates to 1 (coarse check on a grid).
/// let h = 0.05;
/// let mut mass = 0.0;
/// for i in -200..=200 { for j in -200..=200 { mass += p.density(i as f64 * h, j as f64 * h) * h * h; } }
/// assert!((mass - 1.0).abs() < 1e-6);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BivariateNormal {
    mean: Vector2<f64>,
    cov: Matrix2<f64>,
    s1: f64,
    s2: f64,
    rho: f64,
}

impl BivariateNormal {
    /// From the mean `(μ1, μ2)` and the covariance `[[σ1², σ12], [σ12, σ2²]]`.
    ///
    /// # Errors
    ///
    /// [`Error::NotFinite`] for a non-finite entry, [`Error::SingularCovariance`] unless
    /// `σ1 > 0`, `σ2 > 0` and `|ρ| < 1` (the off-diagonal entries are averaged).
    pub fn new(mean: [f64; 2], cov: [[f64; 2]; 2]) -> Result<Self> {
        check::finite("mean[0]", mean[0])?;
        check::finite("mean[1]", mean[1])?;
        for (name, v) in [
            ("cov[0][0]", cov[0][0]),
            ("cov[0][1]", cov[0][1]),
            ("cov[1][0]", cov[1][0]),
            ("cov[1][1]", cov[1][1]),
        ] {
            check::finite(name, v)?;
        }
        Self::from_parts(
            Vector2::new(mean[0], mean[1]),
            Matrix2::new(cov[0][0], cov[0][1], cov[1][0], cov[1][1]),
        )
    }

    pub(crate) fn from_parts(mean: Vector2<f64>, cov: Matrix2<f64>) -> Result<Self> {
        let s12 = 0.5 * (cov[(0, 1)] + cov[(1, 0)]);
        let (a, d) = (cov[(0, 0)], cov[(1, 1)]);
        let singular = Error::SingularCovariance {
            s11: a,
            s12,
            s22: d,
        };
        if !(a > 0.0 && d > 0.0 && mean.iter().all(|v| v.is_finite()) && s12.is_finite()) {
            return Err(singular);
        }
        let (s1, s2) = (a.sqrt(), d.sqrt());
        let rho = s12 / (s1 * s2);
        if !(rho.abs() < 1.0 - 1e-12) {
            return Err(singular);
        }
        Ok(Self {
            mean,
            cov: Matrix2::new(a, s12, s12, d),
            s1,
            s2,
            rho,
        })
    }

    /// `(μ1, μ2)`.
    pub fn mean(&self) -> [f64; 2] {
        [self.mean[0], self.mean[1]]
    }
    /// The covariance matrix.
    pub fn covariance(&self) -> [[f64; 2]; 2] {
        [
            [self.cov[(0, 0)], self.cov[(0, 1)]],
            [self.cov[(1, 0)], self.cov[(1, 1)]],
        ]
    }
    /// `σ1`, the standard deviation of `x`.
    pub fn std_x(&self) -> f64 {
        self.s1
    }
    /// `σ2`, the standard deviation of `ẋ`.
    pub fn std_v(&self) -> f64 {
        self.s2
    }
    /// `ρ = σ12 / (σ1 σ2)` (Eq. 4.11).
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The joint density at `(x, ẋ)` (Eqs. 4.9–4.10 with the `2ρ` cross term).
    #[inline]
    pub fn density(&self, x: f64, v: f64) -> f64 {
        let a = (x - self.mean[0]) / self.s1;
        let b = (v - self.mean[1]) / self.s2;
        let one = 1.0 - self.rho * self.rho;
        let z = a * a - 2.0 * self.rho * a * b + b * b;
        (-z / (2.0 * one)).exp() / (2.0 * core::f64::consts::PI * self.s1 * self.s2 * one.sqrt())
    }

    /// Eq. 4.10 as printed (cross term without the factor 2). Kept to show the erratum:
    /// this function is not a normalised density unless `ρ = 0`. Use [`Self::density`].
    pub fn density_as_printed(&self, x: f64, v: f64) -> f64 {
        let a = (x - self.mean[0]) / self.s1;
        let b = (v - self.mean[1]) / self.s2;
        let one = 1.0 - self.rho * self.rho;
        let z = a * a - self.rho * a * b + b * b;
        (-z / (2.0 * one)).exp() / (2.0 * core::f64::consts::PI * self.s1 * self.s2 * one.sqrt())
    }

    /// The marginal density of `x`, `N(μ1, σ1²)`.
    #[inline]
    pub fn marginal_x(&self, x: f64) -> f64 {
        normal_pdf(x, self.mean[0], self.s1)
    }
    /// The marginal density of `ẋ`, `N(μ2, σ2²)`.
    #[inline]
    pub fn marginal_v(&self, v: f64) -> f64 {
        normal_pdf(v, self.mean[1], self.s2)
    }
}

#[inline]
pub(crate) fn normal_pdf(x: f64, mu: f64, s: f64) -> f64 {
    let z = (x - mu) / s;
    (-0.5 * z * z).exp() / (s * (2.0 * core::f64::consts::PI).sqrt())
}

/// The complementary error function `erfc(x) = 2/√π ∫ₓ^∞ e^{−t²} dt`, by W. J. Cody's
/// rational Chebyshev approximations (Math. Comp. 23 (1969) 631–637, the `CALERF`
/// coefficients for IEEE double): `|x| <= 0.46875` via `erf`, `0.46875 < |x| <= 4` and
/// `|x| > 4` by `e^{−x²}` times a rational function of `x` resp. `1/x²`, with `e^{−x²}`
/// split as `e^{−z²} e^{−(x−z)(x+z)}` (`z = x` rounded down to 1/16) to keep the relative
/// accuracy in the tail. Relative error about `1e-16` wherever the result is a normal
/// number (it underflows to 0 beyond `x ≈ 26.6`); `erfc(−x) = 2 − erfc(x)`.
///
/// ```
/// let e = geardyn::pi::erfc(1.0);
/// assert!((e / 0.157_299_207_050_285_13 - 1.0).abs() < 1e-15);
/// ```
// The coefficients are Cody's published values, kept digit for digit.
#[allow(clippy::excessive_precision)]
pub fn erfc(x: f64) -> f64 {
    const A: [f64; 5] = [
        3.161_123_743_870_565_6,
        1.138_641_541_510_501_6e2,
        3.774_852_376_853_020_2e2,
        3.209_377_589_138_469_5e3,
        1.857_777_061_846_031_5e-1,
    ];
    const B: [f64; 4] = [
        2.360_129_095_234_412e1,
        2.440_246_379_344_441_7e2,
        1.282_616_526_077_372_3e3,
        2.844_236_833_439_170_6e3,
    ];
    const C: [f64; 9] = [
        5.641_884_969_886_701e-1,
        8.883_149_794_388_376,
        6.611_919_063_714_163e1,
        2.986_351_381_974_001_3e2,
        8.819_522_212_417_691e2,
        1.712_047_612_634_070_6e3,
        2.051_078_377_826_071_5e3,
        1.230_339_354_797_997_2e3,
        2.153_115_354_744_038_5e-8,
    ];
    const D: [f64; 8] = [
        1.574_492_611_070_983_5e1,
        1.176_939_508_913_125e2,
        5.371_811_018_620_099e2,
        1.621_389_574_566_690_2e3,
        3.290_799_235_733_459_6e3,
        4.362_619_090_143_247e3,
        3.439_367_674_143_721_6e3,
        1.230_339_354_803_749_4e3,
    ];
    const P: [f64; 6] = [
        3.053_266_349_612_323_4e-1,
        3.603_448_999_498_044e-1,
        1.257_817_261_112_292_5e-1,
        1.608_378_514_874_227_7e-2,
        6.587_491_615_298_378e-4,
        1.631_538_713_730_209_8e-2,
    ];
    const Q: [f64; 5] = [
        2.568_520_192_289_822,
        1.872_952_849_923_460_4,
        5.279_051_029_514_284e-1,
        6.051_834_131_244_132e-2,
        2.335_204_976_268_691_8e-3,
    ];
    const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;
    if x.is_nan() {
        return f64::NAN;
    }
    let y = x.abs();
    if y <= 0.468_75 {
        let z = y * y;
        let (mut num, mut den) = (A[4] * z, z);
        for i in 0..3 {
            num = (num + A[i]) * z;
            den = (den + B[i]) * z;
        }
        return 1.0 - x * (num + A[3]) / (den + B[3]);
    }
    let r = if y <= 4.0 {
        let (mut num, mut den) = (C[8] * y, y);
        for i in 0..7 {
            num = (num + C[i]) * y;
            den = (den + D[i]) * y;
        }
        (num + C[7]) / (den + D[7])
    } else if y < 26.7 {
        let z = 1.0 / (y * y);
        let (mut num, mut den) = (P[5] * z, z);
        for i in 0..4 {
            num = (num + P[i]) * z;
            den = (den + Q[i]) * z;
        }
        (FRAC_1_SQRT_PI - z * (num + P[4]) / (den + Q[4])) / y
    } else {
        0.0
    };
    let z = (y * 16.0).trunc() / 16.0;
    let del = (y - z) * (y + z);
    let e = (-z * z).exp() * (-del).exp() * r;
    if x < 0.0 {
        2.0 - e
    } else {
        e
    }
}

/// The standard normal CDF `Φ(z) = erfc(−z/√2)/2` (relatively accurate in both tails,
/// through [`erfc`]).
///
/// ```
/// assert!((geardyn::pi::normal_cdf(0.0) - 0.5).abs() < 1e-16);
/// ```
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z * core::f64::consts::FRAC_1_SQRT_2)
}

/// The Gaussian expectations of the dead zone `g(x) = x − clamp(x, −b, b)` (Eq. 2.17) for
/// `x ~ N(m, s²)`: `(E[g(x)], E[g'(x)])`, the restoring term and the equivalent stiffness
/// factor of statistical linearisation.
///
/// With `a = (m − b)/s`, `c = (m + b)/s`, φ, Φ the standard normal pdf and cdf:
/// `E[g] = (m − b) Φ(a) + s φ(a) + (m + b) Φ(−c) − s φ(c)`,
/// `E[g'] = P(|x| > b) = Φ(a) + Φ(−c)`. For `s = 0` (a deterministic state) they are
/// `g(m)` and `g'(m)`; for `b = 0`, `(m, 1)` exactly.
///
/// ```
/// let (g, d) = geardyn::pi::dead_zone_moments(0.0, 3.0, 2.0);
/// assert_eq!((g, d), (3.0, 1.0));
/// // far outside the gap the dead zone is a shift: E[g] = m − b, E[g'] = 1
/// let (g, d) = geardyn::pi::dead_zone_moments(1.0, 30.0, 1.0);
/// assert!((g - 29.0).abs() < 1e-12 && (d - 1.0).abs() < 1e-15);
/// ```
pub fn dead_zone_moments(half_gap: f64, m: f64, s: f64) -> (f64, f64) {
    let b = half_gap;
    if b == 0.0 {
        return (m, 1.0);
    }
    if !(s > 0.0) {
        let g = m - m.clamp(-b, b);
        return (g, f64::from(u8::from(m.abs() > b)));
    }
    let a = (m - b) / s;
    let c = (m + b) / s;
    let (pa, pc) = (normal_cdf(a), normal_cdf(-c));
    let dens = |z: f64| (-0.5 * z * z).exp() * 0.398_942_280_401_432_7;
    let g = (m - b) * pa + s * dens(a) + (m + b) * pc - s * dens(c);
    (g, pa + pc)
}
