//! Center distance (Eq. 2.23), its distribution, boxplot statistics (Fig. 2.17).

use crate::check;
use crate::ensemble::SavedPath;
use crate::error::Result;
use crate::integrate::{
    observe, Direction, DormandPrince, DormandPrinceOptions, EventFn, Observer, StepOutcome,
};
use crate::system::{State, System};

use super::safety::Proportion;
use super::{quantile_sorted, sorted, TimeWindow};

/// The center distance of Eq. 2.23,
/// `d = √((max δ − min δ) (max δ̇ − min δ̇))`, of two series of equal length.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
/// (`x`, `v`), [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`v`).
///
/// # Example
///
/// ```
/// use geardyn::analysis::center_distance;
/// let d = center_distance(&[0.0, 2.0, 1.0], &[-1.0, 1.0, 3.0])?;
/// assert_eq!(d, (2.0f64 * 4.0).sqrt());
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn center_distance(x: &[f64], v: &[f64]) -> Result<f64> {
    check::samples("x", x)?;
    check::samples("v", v)?;
    check::same_len("v", v.len(), x.len())?;
    let (xl, xh) = extent(x.iter().copied());
    let (vl, vh) = extent(v.iter().copied());
    Ok(((xh - xl) * (vh - vl)).sqrt())
}

fn extent(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
        (l.min(x), h.max(x))
    })
}

/// The center distance (Eq. 2.23) of state components `(x, v)` — δ and δ̇ — over a time
/// window, from samples, from saved ensemble paths, or from the dense output of an
/// integration.
///
/// # Example
///
/// The thesis's window `[0.35, 0.4]` s over saved paths:
///
/// ```
/// use geardyn::analysis::{CenterDistance, TimeWindow};
/// use geardyn::ensemble::SavedPath;
/// use geardyn::system::State;
///
/// let grid: Vec<f64> = (0..=100).map(|i| 0.004 * i as f64).collect();
/// let path = SavedPath {
///     index: 0,
///     states: grid.iter().map(|&t| State::<2>::new(t, 2.0 * t)).collect(),
/// };
/// let cd = CenterDistance::new(0, 1, TimeWindow::new(0.35, 0.4)?);
/// let d = cd.of_saved(&grid, &[path])?;
/// // samples at 0.352 … 0.4: ranges 0.048 and 0.096
/// assert!((d[0] - (0.048f64 * 0.096).sqrt()).abs() < 1e-12);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterDistance {
    x: usize,
    v: usize,
    window: TimeWindow,
}

impl CenterDistance {
    /// Components `x` (δ) and `v` (δ̇) over `window` (indices are checked against the
    /// state dimension when used).
    pub fn new(x: usize, v: usize, window: TimeWindow) -> Self {
        Self { x, v, window }
    }
    /// The window.
    pub fn window(&self) -> TimeWindow {
        self.window
    }
    fn check<const N: usize>(&self) -> Result<()> {
        check::index("x", self.x, N)?;
        check::index("v", self.v, N)
    }

    /// An [`Observer`] of any stepper ([`crate::integrate::observe`]; an SDE path as well
    /// as an ODE run) that takes the extents over the run's start and step ends inside the
    /// window: the center distance of those samples, as [`CenterDistance::of_samples`]
    /// gives on the recorded run. On a stepper with an interpolant of its steps
    /// ([`Observer::dense_step`]: Dormand–Prince) it also takes the state at the window's
    /// start.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for a component `>= N`.
    ///
    /// # Example
    ///
    /// ```
    /// use geardyn::analysis::{CenterDistance, TimeWindow};
    /// use geardyn::integrate::{observe, Rk4};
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
    /// let cd = CenterDistance::new(0, 1, TimeWindow::new(10.0, 20.0)?);
    /// let mut obs = cd.observer::<2>()?;
    /// let mut run = Rk4::new(0.001)?.stepper(&Harmonic, 0.0, State::<2>::new(1.0, 0.0), 20.0)?;
    /// observe(&mut run, &mut obs)?;
    /// assert!((obs.distance()? - 2.0).abs() < 1e-5); // ranges 2 and 2 on the unit circle
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn observer<const N: usize>(&self) -> Result<CenterDistanceObserver<N>> {
        self.check::<N>()?;
        Ok(CenterDistanceObserver {
            of: *self,
            x: (f64::INFINITY, f64::NEG_INFINITY),
            v: (f64::INFINITY, f64::NEG_INFINITY),
            samples: 0,
        })
    }

    /// From the samples `(times[i], states[i])` inside the window.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for a component `>= N`,
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`states`), bad times or a
    /// window outside them (see [`TimeWindow`]), non-finite states.
    pub fn of_samples<const N: usize>(&self, times: &[f64], states: &[State<N>]) -> Result<f64> {
        self.check::<N>()?;
        check::same_len("states", states.len(), times.len())?;
        let r = self.window.select(times)?;
        let s = &states[r];
        check::states("states", s)?;
        let (xl, xh) = extent(s.iter().map(|x| x[self.x]));
        let (vl, vh) = extent(s.iter().map(|x| x[self.v]));
        Ok(((xh - xl) * (vh - vl)).sqrt())
    }

    /// One center distance per saved path (states on the ensemble's output `grid`) — the
    /// distribution of Fig. 2.17.
    ///
    /// # Errors
    ///
    /// As [`CenterDistance::of_samples`] for each path.
    pub fn of_saved<const N: usize>(
        &self,
        grid: &[f64],
        saved: &[SavedPath<N>],
    ) -> Result<Vec<f64>> {
        saved
            .iter()
            .map(|p| self.of_samples(grid, &p.states))
            .collect()
    }

    /// From an integration of `system` from `(t0, x0)` with [`DormandPrince`] to the end
    /// of the window, seen by [`CenterDistance::observer`]: the extrema over the window
    /// are taken over the window ends (dense output), every step end inside (steps land
    /// on known discontinuities, where a kink extremum sits) and the roots of `ẋ_x` and
    /// `ẋ_v` (the drift components: interior extrema), located as events on the dense
    /// output.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for a component `>= N`,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`t0`),
    /// [`ConfigError::TimeOutOfRange`](crate::ConfigError::TimeOutOfRange) if the window starts
    /// before `t0`, and the errors of [`DormandPrince`].
    pub fn of_system<S: System<N>, const N: usize>(
        &self,
        system: &S,
        t0: f64,
        x0: State<N>,
        options: DormandPrinceOptions,
    ) -> Result<f64> {
        self.check::<N>()?;
        check::finite("t0", t0)?;
        let (ws, we) = (self.window.start(), self.window.end());
        if ws < t0 {
            return Err(crate::Error::Config(crate::ConfigError::TimeOutOfRange {
                time: ws,
                start: t0,
                end: f64::INFINITY,
            }));
        }
        let derivative = move |k: usize| {
            move |t: f64, x: &State<N>| {
                let mut f = State::<N>::zeros();
                system.drift_into(t, x, &mut f);
                f[k]
            }
        };
        let mut dp = DormandPrince::new(system, t0, x0, we, options)?
            .with_event(EventFn {
                f: derivative(self.x),
                direction: Direction::Either,
                terminal: false,
            })
            .with_event(EventFn {
                f: derivative(self.v),
                direction: Direction::Either,
                terminal: false,
            });
        let mut extents = self.observer::<N>()?;
        observe(&mut dp, &mut extents)?;
        extents.distance()
    }
}

/// The center distance (Eq. 2.23) of the samples of a run inside a window, an
/// [`Observer`] (made by [`CenterDistance::observer`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterDistanceObserver<const N: usize> {
    of: CenterDistance,
    x: (f64, f64),
    v: (f64, f64),
    samples: usize,
}

impl<const N: usize> CenterDistanceObserver<N> {
    fn take(&mut self, t: f64, x: &State<N>) {
        if t >= self.of.window.start() && t <= self.of.window.end() {
            let (a, b) = (x[self.of.x], x[self.of.v]);
            self.x = (self.x.0.min(a), self.x.1.max(a));
            self.v = (self.v.0.min(b), self.v.1.max(b));
            self.samples += 1;
        }
    }

    /// The samples taken so far (inside the window).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The center distance of the samples taken.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`samples`) if none fell inside the window,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`states`) for a non-finite extent.
    pub fn distance(&self) -> Result<f64> {
        if self.samples == 0 {
            return Err(crate::Error::Config(crate::ConfigError::TooFew {
                name: "samples",
                value: 0,
                min: 1,
            }));
        }
        let d = ((self.x.1 - self.x.0) * (self.v.1 - self.v.0)).sqrt();
        check::finite("states", d)
    }
}

impl<const N: usize> Observer<N> for CenterDistanceObserver<N> {
    fn start(&mut self, t: f64, x: &State<N>) {
        self.take(t, x);
    }
    fn step(&mut self, _t0: f64, _x0: &State<N>, t1: f64, x1: &State<N>, _o: StepOutcome) {
        self.take(t1, x1);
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
        let start = self.of.window.start();
        if t0 < start && start <= t1 {
            if let Some(x) = dense(start) {
                self.take(start, &x);
            }
        }
        self.step(t0, x0, t1, x1, outcome);
    }
}

/// The fraction of `values` strictly above `reference`, with its binomial standard error
/// (Section 2.5.1.3: 93 of 100 center distances above the deterministic one).
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
/// (`values`), [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`reference`).
///
/// ```
/// use geardyn::analysis::fraction_above;
/// let p = fraction_above(&[0.3, 0.5, 0.6, 0.2], 0.34)?;
/// assert_eq!((p.successes(), p.trials()), (2, 4));
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn fraction_above(values: &[f64], reference: f64) -> Result<Proportion> {
    check::samples("values", values)?;
    check::finite("reference", reference)?;
    let k = values.iter().filter(|&&v| v > reference).count();
    Ok(Proportion::new(k as u64, values.len() as u64))
}

/// The `p`-quantile of `samples`, type 7 of Hyndman & Fan (R's default, NumPy's
/// `linear`): with the sorted samples `x_(1) ≤ … ≤ x_(n)` and `h = (n − 1) p`,
/// `Q(p) = x_(⌊h⌋+1) + (h − ⌊h⌋) (x_(⌊h⌋+2) − x_(⌊h⌋+1))`.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
/// (`samples`), [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`p`) outside `[0, 1]`.
///
/// ```
/// use geardyn::analysis::quantile;
/// assert_eq!(quantile(&[4.0, 1.0, 3.0, 2.0], 0.25)?, 1.75);
/// # Ok::<(), geardyn::Error>(())
/// ```
pub fn quantile(samples: &[f64], p: f64) -> Result<f64> {
    check::samples("samples", samples)?;
    check::in_range("p", p, 0.0, 1.0, true, "[0, 1]")?;
    Ok(quantile_sorted(&sorted(samples), p))
}

/// Boxplot statistics (Fig. 2.17): quartiles by [`quantile`] (type 7), whiskers at the
/// most extreme data within `1.5 IQR` of the box (Tukey), and the outliers beyond them.
///
/// # Example
///
/// ```
/// use geardyn::analysis::Boxplot;
/// let b = Boxplot::from_samples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 30.0])?;
/// assert_eq!((b.q1(), b.median(), b.q3()), (3.0, 5.0, 7.0));
/// assert_eq!(b.iqr(), 4.0);
/// assert_eq!((b.lower_whisker(), b.upper_whisker()), (1.0, 8.0)); // fences −3, 13
/// assert_eq!(b.outliers(), &[30.0]);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// With the `serde` feature it serialises field by field; a document read back is
/// validated: finite statistics in the order `min ≤ lower whisker ≤ q1 ≤ median ≤ q3 ≤
/// upper whisker ≤ max`, fewer outliers than samples, sorted, each beyond a whisker.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Boxplot {
    count: usize,
    min: f64,
    q1: f64,
    median: f64,
    q3: f64,
    max: f64,
    lower_whisker: f64,
    upper_whisker: f64,
    outliers: Vec<f64>,
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(Boxplot, "boxplot");

impl Boxplot {
    /// The invariants of a boxplot [`Boxplot::from_samples`] builds (checked on reading).
    #[cfg(feature = "serde")]
    fn validate(&self) -> Result<()> {
        use crate::error::DataError;
        let order = [
            self.min,
            self.lower_whisker,
            self.q1,
            self.median,
            self.q3,
            self.upper_whisker,
            self.max,
        ];
        if let Some(i) = (0..order.len())
            .find(|&i| !order[i].is_finite() || (i > 0 && !(order[i] >= order[i - 1])))
        {
            return Err(crate::ConfigError::Decreasing {
                name: "boxplot statistics",
                index: i,
                value: order[i],
            }
            .into());
        }
        let n = self.outliers.len();
        if self.count == 0 || n >= self.count {
            return Err(DataError::CountsExceedTotal {
                counts: n as u128,
                total: self.count as u64,
            }
            .into());
        }
        let beyond = |x: f64| x < self.lower_whisker || x > self.upper_whisker;
        if let Some(i) = (0..n).find(|&i| {
            let x = self.outliers[i];
            !(x >= self.min && x <= self.max && beyond(x))
                || (i > 0 && !(x >= self.outliers[i - 1]))
        }) {
            return Err(DataError::Inadmissible {
                what: "boxplot outlier",
                value: self.outliers[i],
            }
            .into());
        }
        Ok(())
    }
    /// Statistics of `samples`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite)
    /// (`samples`).
    pub fn from_samples(samples: &[f64]) -> Result<Self> {
        check::samples("samples", samples)?;
        let s = sorted(samples);
        let q1 = quantile_sorted(&s, 0.25);
        let median = quantile_sorted(&s, 0.5);
        let q3 = quantile_sorted(&s, 0.75);
        let iqr = q3 - q1;
        let lo_fence = q1 - 1.5 * iqr;
        let hi_fence = q3 + 1.5 * iqr;
        let inside = s
            .iter()
            .copied()
            .filter(|&x| x >= lo_fence && x <= hi_fence);
        let (lower_whisker, upper_whisker) = extent(inside);
        let outliers = s
            .iter()
            .copied()
            .filter(|&x| x < lo_fence || x > hi_fence)
            .collect();
        Ok(Self {
            count: s.len(),
            min: s[0],
            q1,
            median,
            q3,
            max: s[s.len() - 1],
            lower_whisker,
            upper_whisker,
            outliers,
        })
    }
    /// Number of samples.
    pub fn count(&self) -> usize {
        self.count
    }
    /// Smallest sample.
    pub fn min(&self) -> f64 {
        self.min
    }
    /// First quartile.
    pub fn q1(&self) -> f64 {
        self.q1
    }
    /// Median.
    pub fn median(&self) -> f64 {
        self.median
    }
    /// Third quartile.
    pub fn q3(&self) -> f64 {
        self.q3
    }
    /// Largest sample.
    pub fn max(&self) -> f64 {
        self.max
    }
    /// Interquartile range `q3 − q1`.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
    /// Smallest sample `>= q1 − 1.5 IQR`.
    pub fn lower_whisker(&self) -> f64 {
        self.lower_whisker
    }
    /// Largest sample `<= q3 + 1.5 IQR`.
    pub fn upper_whisker(&self) -> f64 {
        self.upper_whisker
    }
    /// Samples outside the whiskers, increasing.
    pub fn outliers(&self) -> &[f64] {
        &self.outliers
    }
}
