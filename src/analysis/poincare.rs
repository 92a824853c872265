//! Phase portraits and Poincaré sections (stroboscopic and hyperplane crossings).

use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};
use crate::integrate::{
    illinois_root, observe, Clock, Direction, DormandPrince, DormandPrinceOptions, EventFn,
    Observer, StepOutcome, Trajectory,
};
use crate::system::{State, System};

use super::TimeWindow;

/// The `(x, v)` pairs of components `(ix, iv)` of a sampled path over `window` (the whole
/// path for `None`) — a phase portrait (δ vs δ̇ for the gear models).
///
/// Works on a saved ensemble path (`(stats.grid(), &path.states)`) and on a
/// [`Trajectory`] (`(&traj.t, &traj.x)`).
///
/// # Errors
///
/// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) if `times` and `states` differ in length,
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`times`) for bad
/// times, [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for a component index `>= N`, the errors of a window
/// selection ([`TimeWindow`]).
///
/// # Example
///
/// ```
/// use geardyn::analysis::{phase_portrait, TimeWindow};
/// use geardyn::system::State;
/// let t = [0.0, 1.0, 2.0, 3.0];
/// let x: Vec<State<2>> = t.iter().map(|&t| State::<2>::new(t, -t)).collect();
/// let pts = phase_portrait(&t, &x, (0, 1), Some(TimeWindow::new(1.0, 2.0)?))?;
/// assert_eq!(pts, vec![(1.0, -1.0), (2.0, -2.0)]);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn phase_portrait<const N: usize>(
    times: &[f64],
    states: &[State<N>],
    (ix, iv): (usize, usize),
    window: Option<TimeWindow>,
) -> Result<Vec<(f64, f64)>> {
    check::same_len("states", states.len(), times.len())?;
    check::times("times", times)?;
    check::index("ix", ix, N)?;
    check::index("iv", iv, N)?;
    let range = match window {
        Some(w) => w.select(times)?,
        None => 0..times.len(),
    };
    Ok(states[range].iter().map(|x| (x[ix], x[iv])).collect())
}

/// Points of a Poincaré section: the times and the states there.
///
/// With the `serde` feature a section serialises as `{"times": [...], "states": [[...],
/// ...]}` and is read back only if it holds as many states as times, the times finite
/// and strictly monotone, the states finite.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Section<const N: usize> {
    /// Section times, increasing (decreasing for a run backward in time).
    pub times: Vec<f64>,
    /// States at those times.
    #[cfg_attr(
        feature = "serde",
        serde(serialize_with = "crate::serde_io::serialize_states")
    )]
    pub states: Vec<State<N>>,
}

#[cfg(feature = "serde")]
impl<'de, const N: usize> serde::Deserialize<'de> for Section<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        struct Raw {
            times: Vec<f64>,
            states: Vec<Vec<f64>>,
        }
        let raw = Raw::deserialize(d)?;
        let read = || -> Result<Self> {
            let states = crate::serde_io::states("states", raw.states)?;
            crate::integrate::check_path(("times", &raw.times), ("states", &states))?;
            Ok(Self {
                times: raw.times,
                states,
            })
        };
        read().map_err(|e| crate::serde_io::refused("section", e))
    }
}

impl<const N: usize> Section<N> {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// Component `i` of every point (empty if `i >= N`).
    pub fn component(&self, i: usize) -> Vec<f64> {
        if i >= N {
            return Vec::new();
        }
        self.states.iter().map(|x| x[i]).collect()
    }
    /// The pairs `(x[i], x[j])` of every point (empty if an index is `>= N`).
    pub fn pairs(&self, i: usize, j: usize) -> Vec<(f64, f64)> {
        if i >= N || j >= N {
            return Vec::new();
        }
        self.states.iter().map(|x| (x[i], x[j])).collect()
    }
}

/// A stroboscopic Poincaré section: the state at the times `t0 + φ + k T`,
/// `k = skip, skip + 1, …, skip + points − 1`, for a forcing or mesh period `T`.
///
/// [`Stroboscopic::section`] runs its [`Stroboscopic::observer`] on a [`DormandPrince`]
/// run, which evaluates the dense output (order 4, valid on each accepted step) at
/// exactly those times — not at the nearest step end. The first `skip` periods discard the transient.
/// [`Stroboscopic::from_samples`] does the same on an already computed trajectory by cubic
/// Hermite interpolation.
///
/// # Example
///
/// The periodic orbit of a forced linear oscillator is one point of the section:
///
/// ```
/// use geardyn::analysis::Stroboscopic;
/// use geardyn::integrate::{DormandPrinceOptions, Tolerances};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Forced { c: f64, k: f64, f: f64, w: f64 }
/// impl System<2> for Forced {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = self.f * (self.w * t).cos() - self.c * x[1] - self.k * x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
///
/// let sys = Forced { c: 0.5, k: 4.0, f: 1.0, w: 1.5 };
/// let period = 2.0 * std::f64::consts::PI / sys.w;
/// let options = DormandPrinceOptions::new(Tolerances::new(1e-11, 1e-13)?);
/// let s = Stroboscopic::new(period, 3)?.skip(60)
///     .section(&sys, 0.0, State::<2>::new(1.0, 0.0), options)?;
/// assert_eq!(s.len(), 3);
/// assert!((s.states[0] - s.states[2]).norm() < 1e-8);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroboscopic {
    period: f64,
    phase: f64,
    skip: usize,
    points: usize,
}

impl Stroboscopic {
    /// `points >= 1` section points at period `period > 0`, phase 0, no skipped period.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`period`), [`ConfigError::TooFew`](crate::ConfigError::TooFew)
    /// (`points`) for zero points, [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`points`) for more than
    /// [`MAX_SAMPLES`](crate::limits::MAX_SAMPLES).
    pub fn new(period: f64, points: usize) -> Result<Self> {
        check::positive("period", period)?;
        if points == 0 {
            return Err(Error::Config(ConfigError::TooFew {
                name: "points",
                value: 0,
                min: 1,
            }));
        }
        check::size("points", points, crate::limits::MAX_SAMPLES)?;
        Ok(Self {
            period,
            phase: 0.0,
            skip: 0,
            points,
        })
    }
    /// The phase `φ >= 0` (a time offset from the start).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`phase`).
    pub fn with_phase(self, phase: f64) -> Result<Self> {
        check::non_negative("phase", phase)?;
        Ok(Self { phase, ..self })
    }
    /// Discard the first `skip` section times (the transient).
    pub fn skip(self, skip: usize) -> Self {
        Self { skip, ..self }
    }
    /// The period `T`.
    pub fn period(&self) -> f64 {
        self.period
    }
    /// The phase `φ`.
    pub fn phase(&self) -> f64 {
        self.phase
    }
    /// Number of discarded section times.
    pub fn skipped(&self) -> usize {
        self.skip
    }
    /// Number of section points returned.
    pub fn points(&self) -> usize {
        self.points
    }
    /// Section time `k` from the start `t0` (one rounding: `t0 + φ + k T`).
    fn time(&self, t0: f64, k: usize) -> f64 {
        t0 + self.phase + k as f64 * self.period
    }

    /// Integrate from `(t0, x0)` and return the section (exactly [`Stroboscopic::points`]
    /// points).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite `t0` or last section time, those of
    /// [`DormandPrince::new`] and [`Stepper::step`](crate::integrate::Stepper::step).
    pub fn section<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        options: DormandPrinceOptions,
    ) -> Result<Section<N>> {
        check::finite("t0", t0)?;
        let last = self.skip.saturating_add(self.points - 1);
        let t_end = check::finite("last section time", self.time(t0, last))?;
        let mut strobe = self.observer(system);
        if !(t_end > t0) {
            // every section time at the start itself
            strobe.start(t0, &x0);
        } else {
            observe(
                &mut DormandPrince::new(system, t0, x0, t_end, options)?,
                &mut strobe,
            )?;
        }
        Ok(strobe.into_section())
    }

    /// The section of a sampled trajectory: section times `traj.t[0] + φ + k T` within the
    /// trajectory (after the skipped ones, at most [`Stroboscopic::points`]), each
    /// interpolated by the cubic Hermite polynomial of the two neighbouring samples and the
    /// drift there (order 4 in the sample spacing; at a sample that is a known
    /// discontinuity the drift is taken on the side of the interval).
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing) (`times`) for
    /// bad times, [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`states`), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`states`).
    pub fn from_samples<S: System<N>, const N: usize>(
        &self,
        system: &S,
        traj: &Trajectory<N>,
    ) -> Result<Section<N>> {
        let mut strobe = self.observer(system);
        replay(traj, &mut strobe)?;
        Ok(strobe.into_section())
    }

    /// An [`Observer`] that collects the section on the steps of any stepper
    /// ([`crate::integrate::observe`]): an RK4 or Dormand–Prince run, or an SDE path. The
    /// section times are counted from the run's start; each is evaluated on the step that
    /// contains it by the stepper's interpolant ([`Observer::dense_step`]: the dense
    /// output of Dormand–Prince) or else by the cubic Hermite polynomial of the step's
    /// ends and the drift there, as [`Stroboscopic::from_samples`] does on recorded steps
    /// (for an SDE path the drift-only interpolant is exact at the step ends and places
    /// the point within the step to the order of the path's roughness).
    ///
    /// # Example
    ///
    /// ```
    /// use geardyn::analysis::Stroboscopic;
    /// use geardyn::integrate::{observe, Rk4};
    /// use geardyn::system::{from_fn, State};
    ///
    /// // x'' = −x: the section at period π/2 cycles through the four quarter-turn states
    /// let sys = from_fn(|_t, x: &State<2>, out: &mut State<2>| {
    ///     out[0] = x[1];
    ///     out[1] = -x[0];
    /// });
    /// let quarter = 0.5 * std::f64::consts::PI;
    /// let mut strobe = Stroboscopic::new(quarter, 4)?.observer(&sys);
    /// let mut run = Rk4::new(1e-3)?.stepper(&sys, 0.0, State::<2>::new(1.0, 0.0), 7.0)?;
    /// observe(&mut run, &mut strobe)?;
    /// let s = strobe.into_section();
    /// assert_eq!(s.len(), 4);
    /// assert!((s.states[1] - State::<2>::new(0.0, -1.0)).norm() < 1e-9);
    /// assert!((s.states[2] - State::<2>::new(-1.0, 0.0)).norm() < 1e-9);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn observer<'a, S: System<N>, const N: usize>(
        &self,
        system: &'a S,
    ) -> StroboscopicObserver<'a, S, N> {
        StroboscopicObserver {
            strobe: *self,
            system,
            t0: 0.0,
            k: self.skip,
            section: Section::default(),
        }
    }
}

/// The points of a [`Stroboscopic`] section on the steps of a run, an [`Observer`] (made
/// by [`Stroboscopic::observer`]).
#[derive(Debug, Clone)]
pub struct StroboscopicObserver<'a, S, const N: usize> {
    strobe: Stroboscopic,
    system: &'a S,
    /// The run's start time.
    t0: f64,
    /// The next section index.
    k: usize,
    section: Section<N>,
}

impl<S, const N: usize> StroboscopicObserver<'_, S, N> {
    /// The section points so far.
    pub fn section(&self) -> &Section<N> {
        &self.section
    }
    /// The section points.
    pub fn into_section(self) -> Section<N> {
        self.section
    }
    /// The last section index (`skip + points − 1`).
    fn last(&self) -> usize {
        self.strobe.skip.saturating_add(self.strobe.points - 1)
    }
    /// The next section time, while one is left.
    fn next_time(&self) -> Option<f64> {
        (self.k <= self.last()).then(|| self.strobe.time(self.t0, self.k))
    }
}

impl<S: System<N>, const N: usize> Observer<N> for StroboscopicObserver<'_, S, N> {
    fn start(&mut self, t: f64, x: &State<N>) {
        self.t0 = t;
        self.k = self.strobe.skip;
        self.section = Section::default();
        while let Some(tk) = self.next_time().filter(|&tk| tk <= t) {
            self.section.times.push(tk);
            self.section.states.push(*x);
            self.k += 1;
        }
    }

    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>, outcome: StepOutcome) {
        self.dense_step(t0, x0, t1, x1, outcome, &|_| None);
    }

    fn dense_step(
        &mut self,
        t0: f64,
        x0: &State<N>,
        t1: f64,
        x1: &State<N>,
        _outcome: StepOutcome,
        dense: &dyn Fn(f64) -> Option<State<N>>,
    ) {
        let mut seg = None;
        while let Some(tk) = self.next_time().filter(|&tk| tk <= t1) {
            let seg =
                seg.get_or_insert_with(|| Segment::new(self.system, (t0, x0), (t1, x1), dense));
            self.section.times.push(tk);
            self.section.states.push(seg.eval(tk));
            self.k += 1;
        }
    }
}

/// A hyperplane `n · x = c` of the state space, crossed in the chosen direction
/// ([`Direction::Rising`]: `n · x − c` from negative to positive).
///
/// [`Hyperplane::section`] locates the crossings with the event machinery of
/// [`DormandPrince`] (an [`EventFn`] on the dense output, located to a bracket of
/// `4 ε |t|`, the step taken again to it) and collects them with
/// [`Hyperplane::crossings`]. [`Hyperplane::from_samples`] finds
/// them in a sampled trajectory by cubic Hermite interpolation.
///
/// # Example
///
/// Crossings of `x = 0` by `x = cos t` (at `π/2 + kπ`):
///
/// ```
/// use geardyn::analysis::Hyperplane;
/// use geardyn::integrate::{Direction, DormandPrinceOptions, Tolerances};
/// use geardyn::system::{State, System};
///
/// #[derive(Debug)]
/// struct Harmonic;
/// impl System<2> for Harmonic {
///     type Coeffs = ();
///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
///     fn coeffs(&self, _t: f64) {}
///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
///         out[0] = x[1];
///         out[1] = -x[0];
///     }
///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
/// }
///
/// let plane = Hyperplane::new(State::<2>::new(1.0, 0.0), 0.0, Direction::Either)?;
/// let options = DormandPrinceOptions::new(Tolerances::new(1e-12, 1e-14)?);
/// let s = plane.section(&Harmonic, 0.0, State::<2>::new(1.0, 0.0), 10.0, options)?;
/// assert_eq!(s.len(), 3);
/// assert!((s.times[1] - 1.5 * std::f64::consts::PI).abs() < 1e-9);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hyperplane<const N: usize> {
    normal: State<N>,
    offset: f64,
    direction: Direction,
}

impl<const N: usize> Hyperplane<N> {
    /// The hyperplane `normal · x = offset`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`normal`, `offset`), [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`normal`) for
    /// a zero normal.
    pub fn new(normal: State<N>, offset: f64, direction: Direction) -> Result<Self> {
        check::states("normal", &[normal])?;
        check::positive("normal", normal.amax())?;
        check::finite("offset", offset)?;
        Ok(Self {
            normal,
            offset,
            direction,
        })
    }
    /// A coordinate plane `x[index] = level`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) (`index`), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`offset`).
    pub fn coordinate(index: usize, level: f64, direction: Direction) -> Result<Self> {
        check::index("index", index, N)?;
        let mut n = State::<N>::zeros();
        n[index] = 1.0;
        Self::new(n, level, direction)
    }
    /// `n · x − c`.
    pub fn value(&self, x: &State<N>) -> f64 {
        self.normal.dot(x) - self.offset
    }
    /// The crossing direction.
    pub fn direction(&self) -> Direction {
        self.direction
    }

    /// Integrate from `(t0, x0)` to `t_end` and return every crossing in `(t0, t_end]`.
    ///
    /// A crossing counts when `n · x − c` reaches the strict opposite sign (a zero keeps
    /// the previous sign), as for every event of [`DormandPrince`]; two crossings within
    /// one step are not seen (limit `options.max_step`).
    ///
    /// # Errors
    ///
    /// Those of [`DormandPrince::new`] and [`Stepper::step`](crate::integrate::Stepper::step).
    pub fn section<S: System<N>>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        t_end: f64,
        options: DormandPrinceOptions,
    ) -> Result<Section<N>> {
        let plane = *self;
        let event = EventFn {
            f: move |_t: f64, x: &State<N>| plane.value(x),
            direction: self.direction,
            terminal: false,
        };
        let mut dp = DormandPrince::new(system, t0, x0, t_end, options)?.with_event(event);
        let mut crossings = Crossings {
            located: Some(0),
            ..self.crossings(system)
        };
        observe(&mut dp, &mut crossings)?;
        Ok(crossings.into_section())
    }

    /// The crossings of a sampled trajectory, located on the cubic Hermite interpolant of
    /// each pair of neighbouring samples (states and drifts) by a bracketing
    /// Illinois/bisection solver to `4 ε |t|`. Same counting rule as
    /// [`Hyperplane::section`]; a crossing and its return within one sample interval are
    /// not seen.
    ///
    /// # Errors
    ///
    /// As [`Stroboscopic::from_samples`].
    pub fn from_samples<S: System<N>>(
        &self,
        system: &S,
        traj: &Trajectory<N>,
    ) -> Result<Section<N>> {
        let mut crossings = self.crossings(system);
        replay(traj, &mut crossings)?;
        Ok(crossings.into_section())
    }

    /// An [`Observer`] that collects the crossings of the steps of any stepper
    /// ([`crate::integrate::observe`]): an RK4 or Dormand–Prince run, or an SDE path. Each
    /// crossing is located on the stepper's interpolant of the step
    /// ([`Observer::dense_step`]: the dense output of Dormand–Prince) or else on the cubic
    /// Hermite interpolant of the step's ends and the drift there, as
    /// [`Hyperplane::from_samples`] does on the recorded steps (for an SDE path the
    /// drift-only interpolant places the crossing within the step, to the order of the
    /// path's roughness). A step that starts from a state changed through
    /// [`crate::integrate::Stepper::state_mut`] takes its side from the new state.
    /// A coordinate plane ([`Hyperplane::coordinate`]) gives the threshold crossings
    /// `x[i] = level`.
    ///
    /// # Example
    ///
    /// ```
    /// use geardyn::analysis::Hyperplane;
    /// use geardyn::integrate::{observe, Direction, Rk4};
    /// use geardyn::system::{State, System};
    ///
    /// #[derive(Debug)]
    /// struct Harmonic;
    /// impl System<2> for Harmonic {
    ///     type Coeffs = ();
    ///     const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    ///     fn coeffs(&self, _t: f64) {}
    ///     fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
    ///         out[0] = x[1];
    ///         out[1] = -x[0];
    ///     }
    ///     fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) { out.copy_from_slice(x.as_slice()); }
    /// }
    ///
    /// let plane = Hyperplane::coordinate(0, 0.0, Direction::Either)?;
    /// let mut crossings = plane.crossings(&Harmonic);
    /// let mut run = Rk4::new(0.01)?.stepper(&Harmonic, 0.0, State::<2>::new(1.0, 0.0), 10.0)?;
    /// observe(&mut run, &mut crossings)?;
    /// let s = crossings.into_section();
    /// assert_eq!(s.len(), 3);
    /// assert!((s.times[1] - 1.5 * std::f64::consts::PI).abs() < 1e-8);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn crossings<'a, S: System<N>>(&self, system: &'a S) -> Crossings<'a, S, N> {
        Crossings {
            plane: *self,
            system,
            prev: 0,
            located: None,
            section: Section::default(),
        }
    }
}

/// The crossings of a [`Hyperplane`] by the steps of a run, an [`Observer`] (made by
/// [`Hyperplane::crossings`]).
#[derive(Debug, Clone)]
pub struct Crossings<'a, S, const N: usize> {
    plane: Hyperplane<N>,
    system: &'a S,
    /// The last non-zero side.
    prev: i8,
    /// The index of the event of the run that locates the plane itself
    /// ([`Hyperplane::section`]): its crossings are the ends of the steps cut there.
    located: Option<usize>,
    section: Section<N>,
}

impl<S, const N: usize> Crossings<'_, S, N> {
    /// The crossings so far.
    pub fn section(&self) -> &Section<N> {
        &self.section
    }
    /// The crossings.
    pub fn into_section(self) -> Section<N> {
        self.section
    }
}

impl<S: System<N>, const N: usize> Observer<N> for Crossings<'_, S, N> {
    fn start(&mut self, _t: f64, x: &State<N>) {
        self.prev = sign(self.plane.value(x));
    }

    fn step(&mut self, t0: f64, x0: &State<N>, t1: f64, x1: &State<N>, outcome: StepOutcome) {
        self.dense_step(t0, x0, t1, x1, outcome, &|_| None);
    }

    fn dense_step(
        &mut self,
        t0: f64,
        x0: &State<N>,
        t1: f64,
        x1: &State<N>,
        outcome: StepOutcome,
        dense: &dyn Fn(f64) -> Option<State<N>>,
    ) {
        if let Some(index) = self.located {
            if outcome == (StepOutcome::Event { index }) {
                self.section.times.push(t1);
                self.section.states.push(*x1);
            }
            return;
        }
        let s0 = sign(self.plane.value(x0));
        if s0 != 0 {
            self.prev = s0;
        }
        let s = sign(self.plane.value(x1));
        if s == 0 {
            return;
        }
        if self.prev != 0 && s != self.prev && counts(self.plane.direction, s) {
            let seg = Segment::new(self.system, (t0, x0), (t1, x1), dense);
            let t = seg.root(|x| self.plane.value(x));
            self.section.times.push(t);
            self.section.states.push(seg.eval(t));
        }
        self.prev = s;
    }
}

/// The sign of a section function: 1, −1, or 0 for zero (and NaN).
fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

fn counts(direction: Direction, new_sign: i8) -> bool {
    match direction {
        Direction::Either => true,
        Direction::Rising => new_sign > 0,
        Direction::Falling => new_sign < 0,
    }
}

/// Checks of a trajectory used for interpolation: times non-empty, finite and strictly
/// increasing ([`ConfigError::TooFew`](crate::ConfigError::TooFew), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite), [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing),
/// name `times`), as many states as times ([`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch)), finite states
/// ([`ConfigError::NotFinite`](crate::ConfigError::NotFinite), name `states`).
pub(crate) fn hermite_checks<const N: usize>(traj: &Trajectory<N>) -> Result<()> {
    check::same_len("states", traj.x.len(), traj.t.len())?;
    check::times("times", &traj.t)?;
    check::states("states", &traj.x)
}

/// One step between its ends `t0`, `t1`: the stepper's interpolant if it has one there
/// ([`Observer::dense_step`]), else the cubic Hermite interpolant of its ends.
enum Segment<'d, const N: usize> {
    Dense {
        t0: f64,
        t1: f64,
        x0: State<N>,
        x1: State<N>,
        dense: &'d dyn Fn(f64) -> Option<State<N>>,
    },
    Hermite(Hermite<N>),
}

impl<'d, const N: usize> Segment<'d, N> {
    fn new<S: System<N>>(
        system: &S,
        (t0, x0): (f64, &State<N>),
        (t1, x1): (f64, &State<N>),
        dense: &'d dyn Fn(f64) -> Option<State<N>>,
    ) -> Self {
        if dense(t0).is_some() && dense(t1).is_some() {
            Self::Dense {
                t0,
                t1,
                x0: *x0,
                x1: *x1,
                dense,
            }
        } else {
            Self::Hermite(Hermite::between(system, (t0, x0), (t1, x1)))
        }
    }
    /// The state at `t` in the step.
    fn eval(&self, t: f64) -> State<N> {
        match self {
            // covers the whole step (checked at its ends)
            Self::Dense { x1, dense, .. } => dense(t).unwrap_or(*x1),
            Self::Hermite(h) => h.eval(t),
        }
    }
    /// Root of `g` along the step, `g` at its end having the new sign; the bracket end on
    /// the new side.
    fn root(&self, g: impl Fn(&State<N>) -> f64) -> f64 {
        match self {
            Self::Dense { t0, t1, x0, x1, .. } => {
                illinois_root((*t0, g(x0)), (*t1, g(x1)), |m| g(&self.eval(m))).unwrap_or(*t1)
            }
            Self::Hermite(h) => h.root(g),
        }
    }
}

/// Pass the samples of `traj` to `observer` as the steps of a run (after
/// [`hermite_checks`]), as [`observe`] passes a stepper's.
fn replay<O: Observer<N>, const N: usize>(traj: &Trajectory<N>, observer: &mut O) -> Result<()> {
    hermite_checks(traj)?;
    observer.start(traj.t[0], &traj.x[0]);
    for j in 1..traj.len() {
        let (t0, t1) = (traj.t[j - 1], traj.t[j]);
        observer.step(t0, &traj.x[j - 1], t1, &traj.x[j], StepOutcome::Step);
    }
    Ok(())
}

/// Cubic Hermite interpolant on one sample interval.
pub(crate) struct Hermite<const N: usize> {
    t0: f64,
    h: f64,
    y0: State<N>,
    y1: State<N>,
    f0: State<N>,
    f1: State<N>,
}

impl<const N: usize> Hermite<N> {
    /// On `[t0, t1]` between the states `x0` and `x1`.
    pub(crate) fn between<S: System<N>>(
        system: &S,
        (t0, x0): (f64, &State<N>),
        (t1, x1): (f64, &State<N>),
    ) -> Self {
        let mut f0 = State::<N>::zeros();
        let mut f1 = State::<N>::zeros();
        let (first, last) = Clock::stage_ends(t0, t1, true, true);
        system.drift_into(first, x0, &mut f0);
        system.drift_into(last, x1, &mut f1);
        Self {
            t0,
            h: t1 - t0,
            y0: *x0,
            y1: *x1,
            f0,
            f1,
        }
    }
    /// The interpolant at `t`.
    pub(crate) fn eval(&self, t: f64) -> State<N> {
        let s = (t - self.t0) / self.h;
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        self.y0 * h00 + self.f0 * (h10 * self.h) + self.y1 * h01 + self.f1 * (h11 * self.h)
    }
    /// Root of `g(H(t))` in `[t0, t0 + h]`, `g` at the right end having the sign `s_new`;
    /// returns the bracket end on the new side.
    fn root(&self, g: impl Fn(&State<N>) -> f64) -> f64 {
        let (a, b) = (self.t0, self.t0 + self.h);
        illinois_root((a, g(&self.y0)), (b, g(&self.y1)), |m| g(&self.eval(m))).unwrap_or(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Rk4, Tolerances};
    use crate::system::from_fn;

    /// The observers on a Dormand–Prince run place their points on its dense output:
    /// the crossings of `x = 0` by `x = cos t` and the quarter-turn section of `x'' = −x`.
    #[test]
    fn observers_use_the_dense_output_of_a_run() {
        let sys = from_fn(|_t, x: &State<2>, out: &mut State<2>| {
            out[0] = x[1];
            out[1] = -x[0];
        });
        let x0 = State::<2>::new(1.0, 0.0);
        let options = DormandPrinceOptions::new(Tolerances::new(1e-12, 1e-14).unwrap());
        let plane = Hyperplane::coordinate(0, 0.0, Direction::Either).unwrap();
        let mut crossings = plane.crossings(&sys);
        let mut dp = DormandPrince::new(&sys, 0.0, x0, 10.0, options).unwrap();
        observe(&mut dp, &mut crossings).unwrap();
        let s = crossings.into_section();
        assert_eq!(s.len(), 3);
        for (k, t) in s.times.iter().enumerate() {
            let exact = (0.5 + k as f64) * std::f64::consts::PI;
            assert!((t - exact).abs() < 1e-9, "{t} {exact}");
        }
        // the section of the events: the same crossings, located and stepped to
        let located = plane.section(&sys, 0.0, x0, 10.0, options).unwrap();
        assert_eq!(located.len(), 3);
        for (a, b) in located.times.iter().zip(&s.times) {
            assert!((a - b).abs() < 1e-9);
        }
        let quarter = 0.5 * std::f64::consts::PI;
        let strobe = Stroboscopic::new(quarter, 4).unwrap();
        let mut observer = strobe.observer(&sys);
        let t_end = 3.0 * quarter;
        observe(
            &mut DormandPrince::new(&sys, 0.0, x0, t_end, options).unwrap(),
            &mut observer,
        )
        .unwrap();
        let dense = observer.into_section();
        assert_eq!(dense, strobe.section(&sys, 0.0, x0, options).unwrap());
        assert!((dense.states[1] - State::<2>::new(0.0, -1.0)).norm() < 1e-10);
        // on an RK4 run (no interpolant of its own) the Hermite of the step ends
        let mut hermite = strobe.observer(&sys);
        let rk4 = Rk4::new(1e-3).unwrap();
        observe(
            &mut rk4.stepper(&sys, 0.0, x0, t_end).unwrap(),
            &mut hermite,
        )
        .unwrap();
        let path = rk4.solve(&sys, 0.0, x0, t_end).unwrap();
        assert_eq!(
            hermite.into_section(),
            strobe.from_samples(&sys, &path).unwrap()
        );
    }
}
