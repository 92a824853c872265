//! Validated output times.

use crate::check::finite;
use crate::error::ConfigError;
use crate::error::{Error, Result};

/// Output times: at least one, all finite, strictly increasing.
///
/// The one contract of every list of output times in [`crate::integrate`]:
/// [`crate::integrate::Rk4::solve_to_grid`], [`crate::integrate::DormandPrince::dense_to_grid`],
/// [`crate::integrate::sde::SdeSolver::solve_to_grid`] and
/// [`crate::integrate::Stepper::solve_to_grid`] take any `AsRef<[f64]>` (a slice, an array,
/// a `Vec` or a `TimeGrid`) and check it with [`TimeGrid::check`]. The first time is the
/// start of the run. A grid of one time asks for the initial state only.
///
/// # Example
///
/// ```
/// use geardyn::integrate::TimeGrid;
///
/// # fn main() -> geardyn::Result<()> {
/// let grid = TimeGrid::uniform(0.0, 1.0, 4)?;
/// assert_eq!(grid.as_slice(), &[0.0, 0.25, 0.5, 0.75, 1.0]);
/// assert_eq!(grid.index_of(0.5), Some(2));
/// assert_eq!(grid.index_of(0.3), None);
/// assert!(TimeGrid::new(&[0.0, 2.0, 1.0]).is_err());
/// # Ok(())
/// # }
/// ```
///
/// With the `serde` feature a grid serialises as the array of its times and is read back
/// only if [`TimeGrid::check`] holds.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(transparent))]
pub struct TimeGrid {
    times: Vec<f64>,
}

impl TimeGrid {
    /// The grid of the given times.
    ///
    /// # Errors
    ///
    /// Those of [`TimeGrid::check`].
    pub fn new(times: &[f64]) -> Result<Self> {
        Self::check(times)?;
        Ok(Self {
            times: times.to_vec(),
        })
    }

    /// The grid of a `Vec` of times, without copying.
    ///
    /// # Errors
    ///
    /// Those of [`TimeGrid::check`].
    pub fn from_vec(times: Vec<f64>) -> Result<Self> {
        Self::check(&times)?;
        Ok(Self { times })
    }

    /// `intervals + 1` equally spaced times `t0 + i (t1 − t0) / intervals`, the last one
    /// `t1` exactly.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`intervals`) for 0, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval)
    /// for a bad interval, [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) if the spacing is below the
    /// resolution of the times.
    pub fn uniform(t0: f64, t1: f64, intervals: usize) -> Result<Self> {
        if intervals == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "intervals",
                value: 0,
                min: 1,
            }));
        }
        crate::check::interval(t0, t1)?;
        let h = (t1 - t0) / intervals as f64;
        let mut times: Vec<f64> = (0..intervals).map(|i| t0 + i as f64 * h).collect();
        times.push(t1);
        Self::from_vec(times)
    }

    /// Check the contract on a list of times.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`grid`) for no time, [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`grid`) for a NaN or
    /// infinite time, [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`grid`, the index of the first offending
    /// time) if the times are not strictly increasing.
    pub fn check(times: &[f64]) -> Result<()> {
        crate::check::at_least("grid", times.len(), 1)?;
        for (i, &g) in times.iter().enumerate() {
            finite("grid", g)?;
            if i > 0 && !(g > times[i - 1]) {
                return Err(Error::Config(ConfigError::NotIncreasing {
                    name: "grid",
                    index: i,
                    value: g,
                }));
            }
        }
        Ok(())
    }

    /// Number of times (at least 1).
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Always `false` (a grid holds at least one time).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The first time.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// The last time.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The times.
    pub fn as_slice(&self) -> &[f64] {
        &self.times
    }

    /// The index of the time exactly equal to `t`, if any (binary search).
    pub fn index_of(&self, t: f64) -> Option<usize> {
        self.times
            .binary_search_by(|g| g.partial_cmp(&t).unwrap_or(core::cmp::Ordering::Less))
            .ok()
    }

    /// An iterator over the times.
    pub fn iter(&self) -> core::iter::Copied<core::slice::Iter<'_, f64>> {
        self.times.iter().copied()
    }

    /// The times, as a `Vec`.
    pub fn into_vec(self) -> Vec<f64> {
        self.times
    }
}

impl AsRef<[f64]> for TimeGrid {
    fn as_ref(&self) -> &[f64] {
        &self.times
    }
}

impl core::ops::Index<usize> for TimeGrid {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.times[i]
    }
}

impl<'a> IntoIterator for &'a TimeGrid {
    type Item = f64;
    type IntoIter = core::iter::Copied<core::slice::Iter<'a, f64>>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl TryFrom<Vec<f64>> for TimeGrid {
    type Error = Error;
    fn try_from(times: Vec<f64>) -> Result<Self> {
        Self::from_vec(times)
    }
}

impl TryFrom<&[f64]> for TimeGrid {
    type Error = Error;
    fn try_from(times: &[f64]) -> Result<Self> {
        Self::new(times)
    }
}

#[cfg(feature = "serde")]
crate::serde_io::constructed_deserialize!(TimeGrid, Vec<f64>, "time grid", TimeGrid::from_vec);

/// The index of the output time `t` on the increasing `grid`: the grid time equal to `t`
/// up to rounding (`|t − grid[i]| <= 4 ε max(|t|, |grid[i]|)`, so `0.1 * 3.0` finds the
/// output time `0.3`). The one lookup of an output time by value in the crate.
///
/// # Errors
///
/// [`ConfigError::NotAnOutputTime`] (with the nearest output time) for any other `t`, NaN
/// included; [`ConfigError::TooFew`] (`grid`) for an empty grid.
pub(crate) fn output_index(grid: &[f64], t: f64) -> Result<usize> {
    crate::check::at_least("grid", grid.len(), 1)?;
    let above = grid.partition_point(|&x| x < t);
    let nearest = match (above.checked_sub(1), grid.get(above)) {
        (Some(b), Some(&a)) if a - t < t - grid[b] => above,
        (Some(b), _) => b,
        (None, _) => 0,
    };
    let x = grid[nearest];
    if (t - x).abs() <= super::merge_distance(0.0, t, x) {
        Ok(nearest)
    } else {
        Err(Error::Config(ConfigError::NotAnOutputTime {
            time: t,
            nearest: x,
        }))
    }
}

#[cfg(test)]
mod lookup_tests {
    use super::output_index;
    use crate::error::{ConfigError, Error};

    #[test]
    fn finds_a_time_up_to_rounding_and_names_the_nearest_otherwise() {
        let grid = [0.0, 0.1, 0.2, 0.30000000000000004, 0.4];
        assert_eq!(output_index(&grid, 0.1 * 3.0).unwrap(), 3);
        assert_eq!(output_index(&grid, 0.3).unwrap(), 3);
        assert_eq!(output_index(&grid, 0.0).unwrap(), 0);
        assert_eq!(output_index(&grid, 0.4).unwrap(), 4);
        for (t, nearest) in [
            (0.26, 0.30000000000000004),
            (0.24, 0.2),
            (-1.0, 0.0),
            (9.0, 0.4),
        ] {
            match output_index(&grid, t) {
                Err(Error::Config(ConfigError::NotAnOutputTime { time, nearest: n })) => {
                    assert_eq!((time, n), (t, nearest))
                }
                other => panic!("{other:?}"),
            }
        }
        assert!(output_index(&grid, f64::NAN).is_err());
        assert!(matches!(
            output_index(&[], 0.0),
            Err(Error::Config(ConfigError::TooFew { name: "grid", .. }))
        ));
    }
}
