//! Sensitivity indices η1, η2 and the average increase rates κ1, κ2 (Eqs. 3.28–3.31).

use crate::check;
use crate::error::{ConfigError, RunError};
use crate::error::{Error, Result};

/// The relative noise level of Eqs. 3.28–3.29, `η = √r / |E|`: `η1 = √r1 / E(θ̇p)`
/// for the driving speed, `η2 = √r2 / E(T)` for the load, `E` the mean of the excited
/// quantity and `r` the thesis's "variance" of the noise. For Chapter 3 geardyn reads `r`
/// as the per-sample variance of a held noise (`WhiteNoise::from_held_variance`; its
/// intensity is `r h`), which makes `η` a ratio of standard deviation to mean.
///
/// The absolute value of the mean makes `η` non-negative whatever the sign convention of
/// the speed or the load.
///
/// # Errors
///
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`intensity`), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
/// (`mean`), [`RunError::ZeroReference`](crate::RunError::ZeroReference) (`mean`) for a zero mean.
///
/// ```
/// use geardyn::analysis::relative_noise_intensity;
/// // η1 = 0.5 % of a mean speed of 100 rad/s needs r1 = 0.25 (rad/s)²
/// assert!((relative_noise_intensity(0.25, 100.0)? - 0.005).abs() < 1e-15);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn relative_noise_intensity(intensity: f64, mean: f64) -> Result<f64> {
    check::non_negative("intensity", intensity)?;
    check::finite("mean", mean)?;
    if mean == 0.0 {
        return Err(Error::Run(RunError::ZeroReference {
            name: "mean",
            index: 0,
        }));
    }
    Ok(intensity.sqrt() / mean.abs())
}

/// The average increase rates of a response over a table of sensitivity runs
/// (Eqs. 3.30–3.31): κ1 along the columns (η1 increasing), κ2 along the rows (η2
/// increasing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncreaseRates {
    /// κ1: mean ratio of neighbouring columns, `⟨i, j+1⟩ / ⟨i, j⟩`.
    pub kappa1: f64,
    /// κ2: mean ratio of neighbouring rows, `⟨i+1, j⟩ / ⟨i, j⟩`.
    pub kappa2: f64,
}

/// κ1 and κ2 of Eqs. 3.30–3.31 from a table `⟨i, j⟩` laid out as Table 3.4: row `i` is the
/// `i`-th η2 level, column `j` the `j`-th η1 level, both increasing.
///
/// For an `m × n` table (the thesis: 3 × 3, where the prefactors are `1/6`):
///
/// `κ1 = (1 / (m (n − 1))) Σ_i Σ_{j<n} ⟨i, j+1⟩ / ⟨i, j⟩`,
/// `κ2 = (1 / ((m − 1) n)) Σ_j Σ_{i<m} ⟨i+1, j⟩ / ⟨i, j⟩`.
///
/// Fed Table 3.4 this gives κ1 = 1.954 and κ2 = 1.080; the thesis text reports 1.97 and
/// 1.09 (`docs/analysis.md`).
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`rows`, `columns`) for fewer than two of either,
/// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`row`) for a ragged table, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`table`),
/// [`RunError::ZeroReference`](crate::RunError::ZeroReference) (`table`, flat row-major index) for a zero entry that would
/// divide.
///
/// # Example
///
/// ```
/// use geardyn::analysis::increase_rates;
/// let table_3_4 = [
///     [1.0655e-5, 2.0038e-5, 3.7009e-5],
///     [1.0715e-5, 2.1316e-5, 4.3268e-5],
///     [1.1444e-5, 2.4168e-5, 4.5109e-5],
/// ];
/// let k = increase_rates(&table_3_4)?;
/// assert_eq!(format!("{:.3} {:.3}", k.kappa1, k.kappa2), "1.954 1.080");
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn increase_rates<R: AsRef<[f64]>>(table: &[R]) -> Result<IncreaseRates> {
    let m = table.len();
    check::at_least("rows", m, 2)?;
    let n = table[0].as_ref().len();
    check::at_least("columns", n, 2)?;
    for row in table {
        let row = row.as_ref();
        if row.len() != n {
            return Err(Error::Config(ConfigError::LengthMismatch {
                name: "row",
                got: row.len(),
                expected: n,
            }));
        }
        for &v in row {
            check::finite("table", v)?;
        }
    }
    let at = |i: usize, j: usize| table[i].as_ref()[j];
    let ratio = |num: f64, i: usize, j: usize| -> Result<f64> {
        let den = at(i, j);
        if den == 0.0 {
            return Err(Error::Run(RunError::ZeroReference {
                name: "table",
                index: i * n + j,
            }));
        }
        Ok(num / den)
    };
    let mut k1 = 0.0;
    for i in 0..m {
        for j in 0..n - 1 {
            k1 += ratio(at(i, j + 1), i, j)?;
        }
    }
    let mut k2 = 0.0;
    for j in 0..n {
        for i in 0..m - 1 {
            k2 += ratio(at(i + 1, j), i, j)?;
        }
    }
    Ok(IncreaseRates {
        kappa1: k1 / (m * (n - 1)) as f64,
        kappa2: k2 / ((m - 1) * n) as f64,
    })
}
