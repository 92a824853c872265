//! The delete-a-group jackknife: standard errors of statistics that are smooth functions
//! of Monte Carlo estimates (ratios, rates, tables of standard deviations), and the
//! per-group accumulator an ensemble fills for it.

use crate::ensemble::{Moments, PathOutputs, Reduction};
use crate::error::{ConfigError, DataError, Error, MergeError, Result};

/// The largest number of jackknife groups (each group costs one evaluation of the
/// statistic).
pub const MAX_JACKKNIFE_GROUPS: usize = 1 << 16;

/// One statistic's delete-a-group jackknife: the full-sample value and its standard error.
///
/// With `g` groups and `θ_(j)` the statistic without group `j`,
/// `se = √((g − 1)/g · Σ_j (θ_(j) − θ̄)²)`, `θ̄ = (1/g) Σ_j θ_(j)` (Efron & Tibshirani,
/// *An Introduction to the Bootstrap*, 1993, Eq. 11.5). For the mean with one sample per
/// group it is `s/√n` exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct JackknifeEstimate {
    /// The statistic of the whole sample.
    pub estimate: f64,
    /// Its jackknife standard error.
    pub standard_error: f64,
    /// The number of groups `g`.
    pub groups: usize,
}

/// The delete-a-group jackknife of `K` statistics at once: `statistic(None)` is their
/// value on the whole sample, `statistic(Some(j))` their value without group `j`
/// (`j < groups`); see [`JackknifeEstimate`] for the standard error. Samples are usually
/// assigned to groups by index, `i mod groups` (as [`GroupedMoments`] does).
///
/// # Errors
///
/// [`ConfigError::TooFew`] (`groups`) below 2, [`ConfigError::TooLarge`] (`jackknife
/// groups`) above [`MAX_JACKKNIFE_GROUPS`], whatever `statistic` returns, and
/// [`ConfigError::NotFinite`] (`jackknife replicate`) if a value is NaN or infinite.
///
/// # Example
///
/// The delete-one jackknife of a mean is the textbook `s / √n`:
///
/// ```
/// use geardyn::studies::jackknife;
///
/// let x = [1.0, 4.0, 2.0, 8.0, 5.0];
/// let mean_without = |skip: Option<usize>| -> geardyn::Result<[f64; 1]> {
///     let kept: Vec<f64> = (0..x.len()).filter(|&i| Some(i) != skip).map(|i| x[i]).collect();
///     Ok([kept.iter().sum::<f64>() / kept.len() as f64])
/// };
/// let [mean] = jackknife(x.len(), mean_without)?;
/// let s = (x.iter().map(|v| (v - 4.0f64).powi(2)).sum::<f64>() / 4.0).sqrt();
/// assert_eq!(mean.estimate, 4.0);
/// assert!((mean.standard_error - s / 5f64.sqrt()).abs() < 1e-14);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn jackknife<const K: usize, F>(
    groups: usize,
    mut statistic: F,
) -> Result<[JackknifeEstimate; K]>
where
    F: FnMut(Option<usize>) -> Result<[f64; K]>,
{
    check_group_count(groups)?;
    let full = statistic(None)?;
    let mut replicates = Vec::with_capacity(groups);
    for j in 0..groups {
        let r = statistic(Some(j))?;
        if let Some(&v) = r.iter().find(|v| !v.is_finite()) {
            return Err(Error::Config(ConfigError::NotFinite {
                name: "jackknife replicate",
                value: v,
            }));
        }
        replicates.push(r);
    }
    let g = groups as f64;
    Ok(std::array::from_fn(|k| {
        let mean = replicates.iter().map(|r| r[k]).sum::<f64>() / g;
        let ss = replicates
            .iter()
            .map(|r| (r[k] - mean).powi(2))
            .sum::<f64>();
        JackknifeEstimate {
            estimate: full[k],
            standard_error: ((g - 1.0) / g * ss).sqrt(),
            groups,
        }
    }))
}

/// A [`Reduction`] for the jackknife: the [`Moments`] of one observable at one output
/// time, kept per group of paths (path `i` in group `i mod groups`), so that the moments
/// without any one group are exact merges of the others.
///
/// # Example
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::studies::GroupedMoments;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(40, 0.0, &[0.002], 1e-5)?.seed(1);
/// let ensemble = Ensemble::new(&ref1, Sra1, config);
/// let (_, groups) = ensemble.run_with(GroupedMoments::new(10, 0, 0)?)?;
/// assert_eq!(groups.merged(None)?, *ensemble.run()?.stats().moments(0, 0));
/// assert_eq!(groups.merged(Some(3))?.count(), 36);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct GroupedMoments {
    output: usize,
    observable: usize,
    groups: Vec<Moments>,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(JackknifeEstimate, "jackknife estimate");
#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(GroupedMoments, "grouped moments");

/// A number of jackknife groups asked for: [`ConfigError::TooFew`] (`groups`) below 2,
/// [`ConfigError::TooLarge`] (`jackknife groups`) above [`MAX_JACKKNIFE_GROUPS`].
fn check_group_count(groups: usize) -> Result<()> {
    crate::check::at_least("groups", groups, 2)?;
    crate::check::size("jackknife groups", groups, MAX_JACKKNIFE_GROUPS)?;
    Ok(())
}

#[cfg_attr(not(feature = "serde"), allow(dead_code))]
/// `Error::Data` unless `groups` is a number of jackknife groups, `[2, MAX_JACKKNIFE_GROUPS]`.
fn check_groups(groups: usize) -> Result<()> {
    if (2..=MAX_JACKKNIFE_GROUPS).contains(&groups) {
        Ok(())
    } else {
        Err(DataError::Inadmissible {
            what: "jackknife groups",
            value: groups as f64,
        }
        .into())
    }
}

impl JackknifeEstimate {
    /// The invariants of an estimate the library writes (checked on reading): a finite
    /// estimate, a finite standard error `≥ 0`, `[2, MAX_JACKKNIFE_GROUPS]` groups.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn validate(&self) -> Result<()> {
        check_groups(self.groups)?;
        for (what, value) in [
            ("jackknife estimate", self.estimate),
            ("jackknife standard error", self.standard_error),
        ] {
            if !value.is_finite() {
                return Err(DataError::Inadmissible { what, value }.into());
            }
        }
        crate::check::data::non_negative("jackknife standard error", &[self.standard_error])
    }
}

impl GroupedMoments {
    /// The invariants of grouped moments the library writes (checked on reading; each
    /// group's [`Moments`] is checked as it is read).
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn validate(&self) -> Result<()> {
        check_groups(self.groups.len())
    }
}

impl GroupedMoments {
    /// Moments of observable `observable` at output time index `output`, in `groups`
    /// groups.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`] (`groups`) below 2, [`ConfigError::TooLarge`] (`jackknife
    /// groups`) above [`MAX_JACKKNIFE_GROUPS`].
    pub fn new(groups: usize, output: usize, observable: usize) -> Result<Self> {
        check_group_count(groups)?;
        Ok(Self {
            output,
            observable,
            groups: vec![Moments::default(); groups],
        })
    }
    /// The number of groups.
    pub fn groups(&self) -> usize {
        self.groups.len()
    }
    /// The moments of group `j`, or `None` beyond the last.
    pub fn group(&self, j: usize) -> Option<&Moments> {
        self.groups.get(j)
    }
    /// The moments of every group but `skip`: of every path with `None`, without group
    /// `j` with `Some(j)` (the argument of a [`jackknife`] statistic).
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`] (`jackknife group`) for `Some(j)`, `j >= groups`,
    /// [`MergeError::CountOverflow`] if the counts overflow.
    pub fn merged(&self, skip: Option<usize>) -> Result<Moments> {
        if let Some(j) = skip {
            crate::check::index("jackknife group", j, self.groups.len())?;
        }
        let mut m = Moments::default();
        for (_, g) in self
            .groups
            .iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != skip)
        {
            m.merge(g)?;
        }
        Ok(m)
    }
}

impl Reduction for GroupedMoments {
    fn check(&self, outputs: usize, observables: usize) -> Result<()> {
        // a deserialised value may hold any number of groups
        crate::check::at_least("groups", self.groups.len(), 2)?;
        crate::check::index("output time", self.output, outputs)?;
        crate::check::index("observable", self.observable, observables)
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        if self.groups.is_empty() {
            return;
        }
        let g = (path.index() % self.groups.len() as u64) as usize;
        if let Some(row) = path.at(self.output) {
            if let Some(&v) = row.get(self.observable) {
                self.groups[g].push(v);
            }
        }
    }
    fn merge(&mut self, other: &Self) -> Result<()> {
        if self.output != other.output
            || self.observable != other.observable
            || self.groups.len() != other.groups.len()
        {
            return Err(Error::Merge(MergeError::ShardMismatch {
                what: "jackknife groups",
            }));
        }
        let mut merged = self.groups.clone();
        for (a, b) in merged.iter_mut().zip(&other.groups) {
            a.merge(b)?;
        }
        self.groups = merged;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(n: usize) -> Vec<f64> {
        // a fixed, skewed sample
        (0..n)
            .map(|i| {
                let u = ((i as f64 + 0.5) * 0.618_033_988_749_895).fract();
                -u.ln()
            })
            .collect()
    }

    fn mean_std(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let s2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, s2.sqrt())
    }

    #[test]
    fn delete_one_jackknife_of_the_mean_is_s_over_root_n() {
        let x = samples(97);
        let n = x.len();
        let [j] = jackknife(n, |skip| {
            let kept: Vec<f64> = (0..n).filter(|&i| Some(i) != skip).map(|i| x[i]).collect();
            Ok([mean_std(&kept).0])
        })
        .unwrap();
        let (m, s) = mean_std(&x);
        assert!((j.estimate - m).abs() < 1e-15 * m);
        let exact = s / (n as f64).sqrt();
        assert!(
            (j.standard_error - exact).abs() < 1e-12 * exact,
            "{j:?} {exact}"
        );
    }

    #[test]
    fn delete_a_group_jackknife_of_the_mean_is_the_error_of_the_group_means() {
        // equal groups of m: θ_(j) − θ̄ = −(ȳ_j − x̄)/(g − 1), so se² = Σ(ȳ_j − x̄)²/(g(g − 1))
        let (g, m) = (8usize, 25usize);
        let x = samples(g * m);
        let mut grouped = GroupedMoments::new(g, 0, 0).unwrap();
        for (i, &v) in x.iter().enumerate() {
            grouped.groups[i % g].push(v);
        }
        let [j] = jackknife(g, |skip| Ok([grouped.merged(skip)?.mean()])).unwrap();
        let means: Vec<f64> = (0..g).map(|k| grouped.group(k).unwrap().mean()).collect();
        let (mm, sm) = mean_std(&means);
        let exact = sm / (g as f64).sqrt();
        assert!((mm - mean_std(&x).0).abs() < 1e-14);
        assert!(
            (j.standard_error - exact).abs() < 1e-12 * exact,
            "{j:?} {exact}"
        );
        assert_eq!(j.groups, g);
    }

    #[test]
    fn jackknife_of_a_linear_function_scales() {
        // se(a x̄ + b) = |a| se(x̄), for every statistic at once
        let x = samples(40);
        let n = x.len();
        let [a, b] = jackknife(n, |skip| {
            let kept: Vec<f64> = (0..n).filter(|&i| Some(i) != skip).map(|i| x[i]).collect();
            let m = mean_std(&kept).0;
            Ok([m, 1.0 - 3.0 * m])
        })
        .unwrap();
        assert!((b.standard_error - 3.0 * a.standard_error).abs() < 1e-12);
    }

    #[test]
    fn bad_groups_and_replicates_are_refused() {
        let one = jackknife(1, |_| Ok([0.0]));
        assert!(matches!(
            one,
            Err(Error::Config(ConfigError::TooFew { name: "groups", .. }))
        ));
        let big = jackknife(MAX_JACKKNIFE_GROUPS + 1, |_| Ok([0.0]));
        assert!(matches!(
            big,
            Err(Error::Config(ConfigError::TooLarge { .. }))
        ));
        let nan = jackknife(3, |skip| Ok([if skip == Some(1) { f64::NAN } else { 1.0 }]));
        assert!(matches!(
            nan,
            Err(Error::Config(ConfigError::NotFinite { .. }))
        ));
        let g = GroupedMoments::new(4, 0, 0).unwrap();
        assert!(g.merged(Some(4)).is_err());
        assert!(g.check(1, 1).is_ok());
        assert!(g.check(0, 1).is_err());
        assert!(g.check(1, 0).is_err());
        let mut other = GroupedMoments::new(5, 0, 0).unwrap();
        assert!(other.merge(&g).is_err());
        let empty = GroupedMoments {
            output: 0,
            observable: 0,
            groups: Vec::new(),
        };
        assert!(empty.check(1, 1).is_err());
    }
}
