use crate::check;
use crate::error::Result;
use crate::system::State;

/// Times and states of a solution.
///
/// With the `serde` feature a trajectory serialises as `{"t": [...], "x": [[...], ...]}`
/// and is read back only if [`Trajectory::check`] holds.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Trajectory<const N: usize> {
    /// Times, strictly increasing (strictly decreasing for a run backward in time).
    pub t: Vec<f64>,
    /// States at those times.
    #[cfg_attr(
        feature = "serde",
        serde(serialize_with = "crate::serde_io::serialize_states")
    )]
    pub x: Vec<State<N>>,
}

impl<const N: usize> Trajectory<N> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Component `i` of every state.
    pub fn component(&self, i: usize) -> Vec<f64> {
        self.x.iter().map(|x| x[i]).collect()
    }
    /// Check the invariants of a trajectory the integrators return: as many states as
    /// times, the times finite and strictly monotone (increasing, or decreasing for a run
    /// backward in time), every state finite. A trajectory read back with `serde` is
    /// checked so.
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`x`),
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`t` or `x`),
    /// [`ConfigError::NotMonotone`](crate::ConfigError::NotMonotone) (`t`).
    pub fn check(&self) -> Result<()> {
        check_path(("t", &self.t), ("x", &self.x))
    }
}

/// As many states as times, the times finite and strictly monotone, the states finite.
pub(crate) fn check_path<const N: usize>(
    (times_name, times): (&'static str, &[f64]),
    (states_name, states): (&'static str, &[State<N>]),
) -> Result<()> {
    check::same_len(states_name, states.len(), times.len())?;
    check::monotone_times(times_name, times)?;
    check::states(states_name, states)
}

#[cfg(feature = "serde")]
impl<'de, const N: usize> serde::Deserialize<'de> for Trajectory<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        struct Raw {
            t: Vec<f64>,
            x: Vec<Vec<f64>>,
        }
        let raw = Raw::deserialize(d)?;
        let read = || -> Result<Self> {
            let traj = Self {
                t: raw.t,
                x: crate::serde_io::states("x", raw.x)?,
            };
            traj.check()?;
            Ok(traj)
        };
        read().map_err(|e| crate::serde_io::refused("trajectory", e))
    }
}
