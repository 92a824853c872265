//! Brownian increments `(ΔW, I_(1,0))` over one step, their exact aggregation, and a
//! stored fine Brownian path that yields exact coarse increments.

use crate::error::ConfigError;
use nalgebra::SVector;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::check;
use crate::error::{Error, Result};

/// `1/√3`.
const INV_SQRT_3: f64 = 0.577_350_269_189_625_8;

/// The Brownian quantities of one step `[t_n, t_n + h]`, one entry per noise channel:
///
/// * `dw = ΔW = W(t_n + h) − W(t_n)`,
/// * `i10 = I_(1,0) = ∫_{t_n}^{t_n+h} (W_s − W_{t_n}) ds`.
///
/// Their exact joint law (Kloeden–Platen, *Numerical Solution of Stochastic Differential
/// Equations*, 1992, §10.4): with `ξ1, ξ2` independent standard normals,
/// `ΔW = √h ξ1` and `I_(1,0) = ½ h^{3/2} (ξ1 + ξ2/√3)`, so that `Var ΔW = h`,
/// `Var I_(1,0) = h³/3` and `Cov(ΔW, I_(1,0)) = h²/2`.
///
/// # Normals consumed per step (the reproducibility contract)
///
/// [`Increment::sample`] draws, for channel `k = 0, 1, …, M−1` in turn, `ξ1[k]` and then —
/// only when `with_i10` is `true` — `ξ2[k]`, each with `rand_distr::StandardNormal`.
/// A step therefore consumes `M` normals for a scheme that does not read `I_(1,0)`
/// (Euler–Maruyama, symplectic Euler–Maruyama, Heun, Milstein) and `2M` normals,
/// interleaved per channel, for one that does (SRA1, SRA3). Without `ξ2` the field `i10`
/// holds the conditional mean `E[I_(1,0) | ΔW] = ½ h ΔW`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Increment<const M: usize> {
    /// `ΔW`, one entry per channel.
    pub dw: SVector<f64, M>,
    /// `I_(1,0) = ∫ (W_s − W_{t_n}) ds` over the step, one entry per channel.
    pub i10: SVector<f64, M>,
}

impl<const M: usize> Default for Increment<M> {
    /// The zero increment (a step without noise).
    #[inline]
    fn default() -> Self {
        Self {
            dw: SVector::zeros(),
            i10: SVector::zeros(),
        }
    }
}

impl<const M: usize> Increment<M> {
    /// Draw the increment over a step `h > 0` from `rng`, with the exact joint law of
    /// `(ΔW, I_(1,0))` when `with_i10` is `true`, and `ΔW` only (with `i10 = ½ h ΔW`)
    /// otherwise. The normals are drawn in the order stated in the type's documentation.
    /// `h` is not checked (the drivers validate it).
    #[inline]
    pub fn sample<R: Rng + ?Sized>(h: f64, with_i10: bool, rng: &mut R) -> Self {
        let mut z = [0.0f64; 64];
        let n = Self::normals_per_step(with_i10);
        if n <= z.len() {
            for v in z.iter_mut().take(n) {
                *v = StandardNormal.sample(rng);
            }
            Self::from_standard_unchecked(h, with_i10, &z[..n])
        } else {
            let z: Vec<f64> = (0..n).map(|_| StandardNormal.sample(rng)).collect();
            Self::from_standard_unchecked(h, with_i10, &z)
        }
    }

    /// Standard normals one step consumes: `M`, or `2M` with `I_(1,0)`.
    #[inline]
    pub const fn normals_per_step(with_i10: bool) -> usize {
        if with_i10 {
            2 * M
        } else {
            M
        }
    }

    /// The increment over a step `h` from the standard normals `z` that
    /// [`Increment::sample`] would draw, in its order (`ξ1[0], (ξ2[0]), ξ1[1], …`;
    /// `z.len() == normals_per_step(with_i10)`): `Increment::sample(h, w, rng)` equals
    /// `from_standard(h, w, z)` bit for bit when `z` holds the same draws. The ensemble
    /// draws its normals in blocks this way.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`normals`) unless `z` holds exactly
    /// [`Increment::normals_per_step`] values (too few would leave channels without noise).
    pub fn from_standard(h: f64, with_i10: bool, z: &[f64]) -> Result<Self> {
        check_same_normals(z.len(), Self::normals_per_step(with_i10))?;
        Ok(Self::from_standard_unchecked(h, with_i10, z))
    }

    /// [`Increment::from_standard`] for a slice of the right length (the hot path).
    #[inline(always)]
    pub(crate) fn from_standard_unchecked(h: f64, with_i10: bool, z: &[f64]) -> Self {
        let sh = h.sqrt();
        let half = 0.5 * h * sh;
        let mut inc = Self::default();
        if with_i10 {
            for (k, pair) in z.chunks_exact(2).take(M).enumerate() {
                inc.dw[k] = sh * pair[0];
                inc.i10[k] = half * (pair[0] + pair[1] * INV_SQRT_3);
            }
        } else {
            for (k, &xi1) in z.iter().take(M).enumerate() {
                inc.dw[k] = sh * xi1;
                inc.i10[k] = 0.5 * h * inc.dw[k];
            }
        }
        inc
    }

    /// The exact increment over `[t_n, t_n + h_self + h_next]`, where `self` covers the
    /// first part and `next` (of length `h_next`) the second:
    /// `ΔW = ΔW_1 + ΔW_2`, `I_(1,0) = I_1 + I_2 + h_next ΔW_1`.
    ///
    /// The operation is associative, so a coarse increment is a left fold over the fine
    /// ones: `I_(1,0) = Σ_j [I_j + h_j (W_{t_{j−1}} − W_{t_0})]`.
    #[inline]
    #[must_use]
    pub fn then(&self, next: &Self, h_next: f64) -> Self {
        Self {
            dw: self.dw + next.dw,
            i10: self.i10 + next.i10 + self.dw * h_next,
        }
    }

    /// The exact increment over consecutive sub-steps given as `(h_j, increment_j)` in
    /// time order (the zero increment for an empty sequence).
    pub fn aggregate<'a, I>(parts: I) -> Self
    where
        I: IntoIterator<Item = (f64, &'a Self)>,
    {
        parts
            .into_iter()
            .fold(Self::default(), |acc, (h, inc)| acc.then(inc, h))
    }
}

fn check_same_normals(got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::Config(ConfigError::LengthMismatch {
            name: "normals",
            got,
            expected,
        }))
    }
}

/// A Brownian path stored as exact increments `(ΔW, I_(1,0))` on a uniform fine grid
/// `t0 + j h`, `j = 0..len`, from which exact increments on any coarser grid whose step is
/// an integer multiple of `h` are aggregated ([`BrownianPath::coarse`]).
///
/// This is what a strong-convergence study needs: every step size sees the same
/// realisation of `W` (and of the `I_(1,0)`), so differences between runs are
/// discretisation errors only.
///
/// # Example
///
/// ```
/// use geardyn::integrate::sde::BrownianPath;
/// use rand::SeedableRng;
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let path = BrownianPath::<1>::sample(0.0, 1.0 / 64.0, 64, &mut rng).unwrap();
/// let coarse = path.coarse(16).unwrap(); // 4 steps of 1/4
/// assert_eq!(coarse.len(), 4);
/// let total: f64 = coarse.iter().map(|inc| inc.dw[0]).sum();
/// assert!((total - path.w_end()[0]).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BrownianPath<const M: usize> {
    t0: f64,
    h: f64,
    increments: Vec<Increment<M>>,
}

impl<const M: usize> BrownianPath<M> {
    /// Draw `steps` fine increments of length `h` starting at `t0`, each with
    /// [`Increment::sample`] (`with_i10 = true`: `2M` normals per fine step, in order).
    ///
    /// # Errors
    /// `t0` not finite, `h` not finite and `> 0`, `steps == 0` (`TooFew`), more than
    /// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES) steps (`TooLarge`, checked before
    /// anything is drawn), or a non-finite end time.
    pub fn sample<R: Rng + ?Sized>(t0: f64, h: f64, steps: usize, rng: &mut R) -> Result<Self> {
        Self::validate(t0, h, steps)?;
        let increments = (0..steps)
            .map(|_| Increment::sample(h, true, rng))
            .collect();
        Ok(Self { t0, h, increments })
    }

    /// A path from given fine increments (each over a step `h`).
    ///
    /// # Errors
    /// As [`BrownianPath::sample`]; also a non-finite increment (`NotFinite`, name
    /// `increments`).
    pub fn from_increments(t0: f64, h: f64, increments: Vec<Increment<M>>) -> Result<Self> {
        Self::validate(t0, h, increments.len())?;
        for inc in &increments {
            for v in inc.dw.iter().chain(inc.i10.iter()) {
                check::finite("increments", *v)?;
            }
        }
        Ok(Self { t0, h, increments })
    }

    fn validate(t0: f64, h: f64, steps: usize) -> Result<()> {
        check::finite("t0", t0)?;
        check::positive("step", h)?;
        if steps == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "steps",
                value: steps,
                min: 1,
            }));
        }
        check::size("steps", steps, crate::limits::MAX_SAMPLES)?;
        check::finite("t_end", t0 + steps as f64 * h)?;
        Ok(())
    }

    /// Start time.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// Fine step `h`.
    pub fn step(&self) -> f64 {
        self.h
    }

    /// Number of fine steps.
    pub fn len(&self) -> usize {
        self.increments.len()
    }

    /// Whether the path has no steps (never true for a constructed path).
    pub fn is_empty(&self) -> bool {
        self.increments.is_empty()
    }

    /// End time `t0 + len · h`.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.len() as f64 * self.h
    }

    /// The fine increments, in time order.
    pub fn fine(&self) -> &[Increment<M>] {
        &self.increments
    }

    /// `W(t0 + j h) − W(t0)` for `j = 0..=len` (`None` beyond the end).
    pub fn w(&self, j: usize) -> Option<SVector<f64, M>> {
        let parts = self.increments.get(..j)?;
        Some(parts.iter().fold(SVector::zeros(), |acc, inc| acc + inc.dw))
    }

    /// `W(t_end) − W(t0)`.
    pub fn w_end(&self) -> SVector<f64, M> {
        self.increments
            .iter()
            .fold(SVector::zeros(), |acc, inc| acc + inc.dw)
    }

    /// The exact increments on the coarse grid of step `factor · h`
    /// (`len / factor` of them), each aggregated from `factor` consecutive fine ones.
    ///
    /// # Errors
    /// `factor == 0` (`TooFew`) or `factor` not dividing [`BrownianPath::len`]
    /// (`IndivisibleSteps`).
    pub fn coarse(&self, factor: usize) -> Result<Vec<Increment<M>>> {
        if factor == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "factor",
                value: 0,
                min: 1,
            }));
        }
        if !self.len().is_multiple_of(factor) {
            return Err(Error::Config(ConfigError::IndivisibleSteps {
                factor,
                steps: self.len(),
            }));
        }
        let h = self.h;
        Ok(self
            .increments
            .chunks_exact(factor)
            .map(|chunk| Increment::aggregate(chunk.iter().map(|inc| (h, inc))))
            .collect())
    }
}
