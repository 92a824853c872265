//! A uniform grid and the densities tabulated on it.

use crate::check;
use crate::error::{ConfigError, Error, Result};
use crate::limits::MAX_GRID_NODES;

/// A uniform grid of `n >= 2` points from `low` to `high` inclusive.
///
/// ```
/// use geardyn::analysis::UniformGrid;
/// let g = UniformGrid::new(-1.0, 1.0, 5)?;
/// assert_eq!(g.points(), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
/// assert_eq!(g.spacing(), 0.5);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct UniformGrid {
    low: f64,
    high: f64,
    n: usize,
}

impl UniformGrid {
    /// `2 <= n <=` [`MAX_GRID_NODES`] points, `low < high` finite with a finite width, and a
    /// spacing that is a normal number of at least `ε · max(|low|, |high|)` (the points are
    /// distinct).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) for a bad range (`high − low` for an
    /// infinite width), [`ConfigError::TooFew`](crate::ConfigError::TooFew) / [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`points`) for `n < 2` or
    /// above the limit, [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`spacing`) for a zero or subnormal spacing.
    pub fn new(low: f64, high: f64, n: usize) -> Result<Self> {
        check::at_least("points", n, 2)?;
        check::size("points", n, MAX_GRID_NODES)?;
        check::spacing(low, high, n - 1)?;
        Ok(Self { low, high, n })
    }
    /// First point.
    pub fn low(&self) -> f64 {
        self.low
    }
    /// Last point.
    pub fn high(&self) -> f64 {
        self.high
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Always `false` (a grid has at least two points).
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Spacing `(high − low) / (n − 1)`.
    pub fn spacing(&self) -> f64 {
        (self.high - self.low) / (self.n - 1) as f64
    }
    /// Point `i`: `low + i · spacing` (the last one is `high` exactly).
    pub fn point(&self, i: usize) -> f64 {
        if i + 1 == self.n {
            self.high
        } else {
            self.low + i as f64 * self.spacing()
        }
    }
    /// All points.
    pub fn points(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.point(i)).collect()
    }
    /// Trapezoid weights (`spacing/2` at the ends, `spacing` inside).
    fn weight(&self, i: usize) -> f64 {
        let h = self.spacing();
        if i == 0 || i + 1 == self.n {
            0.5 * h
        } else {
            h
        }
    }
    /// Index range of the points within `[x − r, x + r]`.
    pub(super) fn window(&self, x: f64, r: f64) -> core::ops::Range<usize> {
        let h = self.spacing();
        let lo = ((x - r - self.low) / h).ceil().max(0.0);
        let hi = ((x + r - self.low) / h).floor() + 1.0;
        let hi = hi.min(self.n as f64);
        if !(hi > lo) {
            return 0..0;
        }
        (lo as usize)..(hi as usize)
    }
}

/// A density sampled on a [`UniformGrid`]; integrals are by the trapezoid rule (the exact
/// integral of the piecewise-linear interpolant).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Density1d {
    pub(super) grid: UniformGrid,
    pub(super) values: Vec<f64>,
}

impl Density1d {
    /// A density from its values on `grid` (finite and `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`) if `values.len() != grid.len()`,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`values`) for a non-finite or negative
    /// value.
    pub fn new(grid: UniformGrid, values: Vec<f64>) -> Result<Self> {
        check::same_len("values", values.len(), grid.len())?;
        check_density_values(&values)?;
        Ok(Self { grid, values })
    }
    /// The grid.
    pub fn grid(&self) -> &UniformGrid {
        &self.grid
    }
    /// The grid points.
    pub fn points(&self) -> Vec<f64> {
        self.grid.points()
    }
    /// The values at the grid points.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// `∫ p` over the grid (trapezoid rule).
    pub fn integral(&self) -> f64 {
        self.values
            .iter()
            .enumerate()
            .map(|(i, &v)| v * self.grid.weight(i))
            .sum()
    }
    /// The linear interpolant at `x` (0 outside the grid).
    pub fn at(&self, x: f64) -> f64 {
        let h = self.grid.spacing();
        let u = (x - self.grid.low) / h;
        if !(u >= 0.0 && x <= self.grid.high) {
            return 0.0;
        }
        let i = (u.floor() as usize).min(self.grid.n - 2);
        let f = u - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }
    /// `P(a ≤ X ≤ b) = ∫_a^b p`: the exact integral of the linear interpolant over
    /// `[a, b] ∩ [low, high]` (the density is taken as zero outside the grid).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite bound, [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) if `b <= a`.
    pub fn probability(&self, a: f64, b: f64) -> Result<f64> {
        check::interval(a, b)?;
        let lo = a.max(self.grid.low);
        let hi = b.min(self.grid.high);
        if !(hi > lo) {
            return Ok(0.0);
        }
        let h = self.grid.spacing();
        let mut total = 0.0;
        for i in 0..self.grid.n - 1 {
            let x0 = self.grid.point(i);
            let x1 = self.grid.point(i + 1);
            let s = lo.max(x0);
            let e = hi.min(x1);
            if e > s {
                // linear interpolant between (x0, v0) and (x1, v1), integrated on [s, e]
                let (v0, v1) = (self.values[i], self.values[i + 1]);
                let f = |x: f64| v0 + (v1 - v0) * (x - x0) / h;
                total += 0.5 * (f(s) + f(e)) * (e - s);
            }
        }
        Ok(total)
    }
    /// `∫ |p − q|` (trapezoid rule) against a density on the same grid.
    ///
    /// # Errors
    ///
    /// [`ConfigError::GridMismatch`](crate::ConfigError::GridMismatch) if the grids differ.
    pub fn l1_distance(&self, other: &Density1d) -> Result<f64> {
        if self.grid != other.grid {
            let axis = |g: &UniformGrid| (g.low, g.spacing(), g.n);
            return Err(Error::Config(ConfigError::GridMismatch {
                axis: "grid",
                expected: axis(&self.grid),
                got: axis(&other.grid),
            }));
        }
        Ok(self
            .values
            .iter()
            .zip(&other.values)
            .enumerate()
            .map(|(i, (p, q))| (p - q).abs() * self.grid.weight(i))
            .sum())
    }
}

/// A joint density on a product of two [`UniformGrid`]s, row-major:
/// `values()[i * ny + j]` at `(x_i, y_j)`. Integrals by the 2-D trapezoid rule.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Density2d {
    pub(super) x: UniformGrid,
    pub(super) y: UniformGrid,
    pub(super) values: Vec<f64>,
}

impl Density2d {
    /// A joint density from its values, row-major (`values[i * ny + j]`, finite and
    /// `>= 0`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`values`) if `values.len() != nx · ny`,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) / [`ConfigError::Negative`](crate::ConfigError::Negative) (`values`) for a non-finite or negative
    /// value.
    pub fn new(x: UniformGrid, y: UniformGrid, values: Vec<f64>) -> Result<Self> {
        check::same_len("values", values.len(), x.len().saturating_mul(y.len()))?;
        check_density_values(&values)?;
        Ok(Self { x, y, values })
    }
    /// The x grid.
    pub fn x_grid(&self) -> &UniformGrid {
        &self.x
    }
    /// The y grid.
    pub fn y_grid(&self) -> &UniformGrid {
        &self.y
    }
    /// The values, row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The value at `(x_i, y_j)`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::IndexOutOfRange`](crate::ConfigError::IndexOutOfRange) for an index outside the grid.
    pub fn value(&self, i: usize, j: usize) -> Result<f64> {
        check::index("i", i, self.x.len())?;
        check::index("j", j, self.y.len())?;
        Ok(self.values[i * self.y.len() + j])
    }
    /// `∬ p` (2-D trapezoid rule).
    pub fn integral(&self) -> f64 {
        let ny = self.y.len();
        let mut s = 0.0;
        for i in 0..self.x.len() {
            let wi = self.x.weight(i);
            for j in 0..ny {
                s += self.values[i * ny + j] * wi * self.y.weight(j);
            }
        }
        s
    }
    /// The marginal density of x, `p_X(x_i) = ∫ p(x_i, y) dy` (trapezoid rule along y).
    pub fn marginal_x(&self) -> Density1d {
        let ny = self.y.len();
        let values = (0..self.x.len())
            .map(|i| {
                (0..ny)
                    .map(|j| self.values[i * ny + j] * self.y.weight(j))
                    .sum()
            })
            .collect();
        Density1d {
            grid: self.x,
            values,
        }
    }
    /// The marginal density of y, `p_Y(y_j) = ∫ p(x, y_j) dx` (trapezoid rule along x).
    pub fn marginal_y(&self) -> Density1d {
        let ny = self.y.len();
        let mut values = vec![0.0; ny];
        for i in 0..self.x.len() {
            let wi = self.x.weight(i);
            for (j, v) in values.iter_mut().enumerate() {
                *v += self.values[i * ny + j] * wi;
            }
        }
        Density1d {
            grid: self.y,
            values,
        }
    }
}

/// Density values: at least one, each finite and `>= 0`.
fn check_density_values(values: &[f64]) -> Result<()> {
    check::samples("values", values)?;
    for &v in values {
        check::non_negative("values", v)?;
    }
    Ok(())
}
