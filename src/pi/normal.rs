use crate::error::{ConfigError, RunError};
use nalgebra::{Matrix2, Vector2};

use crate::system::State;

use crate::check;
use crate::error::{Error, Result};

/// The relative tolerance on the symmetry of a covariance given to
/// [`BivariateNormal::new`]: the off-diagonal entries may differ by this fraction of
/// `σ1 σ2` (the largest admissible `|σ12|`).
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// A bivariate normal density of `(x, ẋ)` (Eqs. 4.9–4.11, with the `2ρ` of Eq. 4.10
/// restored):
///
/// `p(x, ẋ) = exp(−z / (2(1 − ρ²))) / (2π σ1 σ2 √(1 − ρ²))`,
/// `z = (x−μ1)²/σ1² − 2ρ (x−μ1)(ẋ−μ2)/(σ1σ2) + (ẋ−μ2)²/σ2²`, `ρ = σ12/(σ1σ2)`.
///
/// ```
/// use geardyn::pi::BivariateNormal;
/// use geardyn::nalgebra::Matrix2;
/// use geardyn::system::State;
/// let p = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.5, 0.5, 1.0))?;
/// assert!((p.rho() - 0.5).abs() < 1e-15);
/// // Integrates to 1 (coarse check on a grid).
/// let h = 0.05;
/// let mut mass = 0.0;
/// for i in -200..=200 { for j in -200..=200 { mass += p.density(i as f64 * h, j as f64 * h) * h * h; } }
/// assert!((mass - 1.0).abs() < 1e-6);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// With the `serde` feature a normal serialises as `{"mean": [μ1, μ2], "cov": [[σ1²,
/// σ12], [σ12, σ2²]]}` and is read back through [`BivariateNormal::new`] (with the
/// covariance exactly symmetric, as it is written).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BivariateNormal {
    mean: Vector2<f64>,
    cov: Matrix2<f64>,
    s1: f64,
    s2: f64,
    rho: f64,
}

/// The off-diagonal entries of a covariance `cov` equal within
/// [`SYMMETRY_TOLERANCE`]` · √(|σ1²| |σ2²|)` ([`ConfigError::NotSymmetric`], `name`).
pub(crate) fn check_symmetric(name: &'static str, cov: &Matrix2<f64>) -> Result<()> {
    let scale = cov[(0, 0)].abs().sqrt() * cov[(1, 1)].abs().sqrt();
    if !((cov[(0, 1)] - cov[(1, 0)]).abs() <= SYMMETRY_TOLERANCE * scale) {
        return Err(Error::Config(ConfigError::NotSymmetric {
            name,
            upper: cov[(0, 1)],
            lower: cov[(1, 0)],
        }));
    }
    Ok(())
}

impl BivariateNormal {
    /// From the mean `(μ1, μ2)` and the covariance `[[σ1², σ12], [σ12, σ2²]]`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite entry, [`ConfigError::NotSymmetric`](crate::ConfigError::NotSymmetric) (`cov`) if the
    /// off-diagonal entries differ by more than [`SYMMETRY_TOLERANCE`]` · √(σ1² σ2²)` (a
    /// covariance computed with rounding passes; `[[1, 0.9], [−0.9, 1]]` does not),
    /// [`RunError::SingularCovariance`](crate::RunError::SingularCovariance) unless `σ1 > 0`, `σ2 > 0` and `|ρ| < 1` (the
    /// off-diagonal entries, equal within the tolerance, are averaged).
    pub fn new(mean: State<2>, cov: Matrix2<f64>) -> Result<Self> {
        check::finite("mean[0]", mean[0])?;
        check::finite("mean[1]", mean[1])?;
        for (name, v) in [
            ("cov[0][0]", cov[(0, 0)]),
            ("cov[0][1]", cov[(0, 1)]),
            ("cov[1][0]", cov[(1, 0)]),
            ("cov[1][1]", cov[(1, 1)]),
        ] {
            check::finite(name, v)?;
        }
        check_symmetric("cov", &cov)?;
        Self::from_parts(mean, cov)
    }

    pub(crate) fn from_parts(mean: Vector2<f64>, cov: Matrix2<f64>) -> Result<Self> {
        let s12 = 0.5 * (cov[(0, 1)] + cov[(1, 0)]);
        let (a, d) = (cov[(0, 0)], cov[(1, 1)]);
        let singular = Error::Run(RunError::SingularCovariance {
            s11: a,
            s12,
            s22: d,
        });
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
    pub fn mean(&self) -> State<2> {
        self.mean
    }
    /// The covariance matrix `[[σ1², σ12], [σ12, σ2²]]`.
    pub fn covariance(&self) -> Matrix2<f64> {
        self.cov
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

/// The stored form of a [`BivariateNormal`]: its mean and covariance.
#[cfg(feature = "serde")]
mod stored {
    use super::{BivariateNormal, Matrix2, Vector2};
    use crate::error::{ConfigError, Error};

    #[derive(serde::Serialize, serde::Deserialize)]
    pub(super) struct RawNormal {
        #[serde(with = "crate::serde_io::vector2")]
        mean: Vector2<f64>,
        #[serde(with = "crate::serde_io::matrix2")]
        cov: Matrix2<f64>,
    }

    impl serde::Serialize for BivariateNormal {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            RawNormal {
                mean: self.mean,
                cov: self.cov,
            }
            .serialize(s)
        }
    }

    crate::serde_io::constructed_deserialize!(
        BivariateNormal,
        RawNormal,
        "bivariate normal",
        |r| {
            // written symmetric: the averaging of `new` must not change it
            if r.cov[(0, 1)].to_bits() != r.cov[(1, 0)].to_bits() {
                return Err(Error::Config(ConfigError::NotSymmetric {
                    name: "cov",
                    upper: r.cov[(0, 1)],
                    lower: r.cov[(1, 0)],
                }));
            }
            BivariateNormal::new(r.mean, r.cov)
        }
    );
}
