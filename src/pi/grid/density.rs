//! The phase-plane grid and a density sampled on it.

use super::super::normal::BivariateNormal;
use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};
use crate::limits::MAX_GRID_NODES;
use crate::system::State;
use nalgebra::Matrix2;

/// A regular node grid on the phase plane `[x_lo, x_hi] × [v_lo, v_hi]` with `nx × nv`
/// nodes (end points included). The density is taken to be zero outside it.
///
/// ```
/// use geardyn::pi::PhaseGrid;
/// let g = PhaseGrid::new((-1.0, 1.0), 5, (0.0, 3.0), 4)?;
/// assert_eq!((g.nx(), g.nv(), g.len()), (5, 4, 20));
/// assert_eq!((g.dx(), g.dv(), g.cell()), (0.5, 1.0, 0.5));
/// assert_eq!((g.x(4), g.v(1)), (1.0, 1.0));
/// assert_eq!(g.index(1, 2), 6); // node (x1, v2): x-major, i · nv + k
/// assert!(PhaseGrid::new((-1.0, 1.0), 3, (0.0, 1.0), 4).is_err()); // fewer than 4 nodes
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// With the `serde` feature a grid serialises as its first nodes, spacings and node
/// counts (`x_lo`, `dx`, `nx`, `v_lo`, `dv`, `nv`) and is read back only if its axes are
/// ones [`PhaseGrid::new`] accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct PhaseGrid {
    pub(super) x_lo: f64,
    pub(super) dx: f64,
    pub(super) nx: usize,
    pub(super) v_lo: f64,
    pub(super) dv: f64,
    pub(super) nv: usize,
}

/// The axes `(first node, last node, nodes)` of a grid [`PhaseGrid::new`] accepts.
fn check_axes(x: (f64, f64, usize), v: (f64, f64, usize)) -> Result<()> {
    for (name, n) in [("nx", x.2), ("nv", v.2)] {
        check::at_least(name, n, 4)?;
    }
    check::product("nx * nv", &[x.2, v.2], MAX_GRID_NODES)?;
    check::spacing(x.0, x.1, x.2 - 1)?;
    check::spacing(v.0, v.1, v.2 - 1)?;
    Ok(())
}

impl PhaseGrid {
    /// The error for a density or state of grid `other` used with this grid: the first
    /// axis that differs, as `(first node, spacing, nodes)`.
    pub(crate) fn mismatch(&self, other: &PhaseGrid) -> Error {
        let x = |g: &PhaseGrid| (g.x_lo, g.dx, g.nx);
        let v = |g: &PhaseGrid| (g.v_lo, g.dv, g.nv);
        let (axis, expected, got) = if x(self) != x(other) {
            ("x", x(self), x(other))
        } else {
            ("v", v(self), v(other))
        };
        Error::Config(ConfigError::GridMismatch {
            axis,
            expected,
            got,
        })
    }
    /// `nx` nodes on `[x.0, x.1]` and `nv` nodes on `[v.0, v.1]`: at least 4 per axis, at
    /// most [`MAX_GRID_NODES`] in all, each range finite with a finite width and a
    /// spacing that is a normal number of at least `ε ·` its largest bound (the nodes are
    /// distinct).
    ///
    /// # Errors
    ///
    /// [`ConfigError::EmptyInterval`](crate::ConfigError::EmptyInterval) / [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a bad range (`high − low` for
    /// an infinite width), [`ConfigError::TooFew`](crate::ConfigError::TooFew) for fewer than 4 nodes on an axis,
    /// [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) (`nx * nv`) for more than [`MAX_GRID_NODES`] nodes,
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`spacing`) for a zero or subnormal spacing.
    pub fn new(x: (f64, f64), nx: usize, v: (f64, f64), nv: usize) -> Result<Self> {
        check_axes((x.0, x.1, nx), (v.0, v.1, nv))?;
        Ok(Self {
            x_lo: x.0,
            dx: (x.1 - x.0) / (nx - 1) as f64,
            nx,
            v_lo: v.0,
            dv: (v.1 - v.0) / (nv - 1) as f64,
            nv,
        })
    }
    /// Number of nodes along `x`.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of nodes along `ẋ`.
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Node spacing along `x`.
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Node spacing along `ẋ`.
    pub fn dv(&self) -> f64 {
        self.dv
    }
    /// The `i`-th `x` node.
    #[inline]
    pub fn x(&self, i: usize) -> f64 {
        self.x_lo + i as f64 * self.dx
    }
    /// The `k`-th `ẋ` node.
    #[inline]
    pub fn v(&self, k: usize) -> f64 {
        self.v_lo + k as f64 * self.dv
    }
    /// Flat index of node `(i, k)` (`x`-major: `i · nv + k`).
    #[inline]
    pub fn index(&self, i: usize, k: usize) -> usize {
        i * self.nv + k
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.nv
    }
    /// Always false (a grid has at least 16 nodes).
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The area `Δx Δẋ` a node stands for.
    pub fn cell(&self) -> f64 {
        self.dx * self.dv
    }
}

/// A probability density sampled at the nodes of a [`PhaseGrid`], normalised so that
/// `Σ p Δx Δẋ = 1`.
///
/// ```
/// use geardyn::pi::{BivariateNormal, Density, PhaseGrid};
/// use geardyn::nalgebra::Matrix2;
/// use geardyn::system::State;
/// let grid = PhaseGrid::new((-6.0, 6.0), 121, (-6.0, 6.0), 121)?;
/// let cov = Matrix2::new(1.0, 0.3, 0.3, 0.5);
/// let normal = BivariateNormal::new(State::<2>::new(0.5, -0.2), cov)?;
/// let p = Density::from_normal(grid, &normal)?;
/// assert!((p.mass() - 1.0).abs() < 1e-12);
/// assert!((p.mean() - State::<2>::new(0.5, -0.2)).amax() < 1e-6);
/// assert!((p.covariance() - cov).amax() < 1e-3); // the sampled normal, on a 0.1 grid
/// assert_eq!(p.marginal_x().len(), 121);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// With the `serde` feature a density serialises as `{"grid", "values"}` and is read
/// back only if it has one value per node, each finite and `>= 0`, and unit mass (within
/// `1e-9`: a normalised density carries rounding only).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Density {
    pub(super) grid: PhaseGrid,
    pub(super) values: Vec<f64>,
}

/// A density value: finite and `>= 0` ([`ConfigError::NotFinite`] (`density`) else).
fn check_value(p: f64) -> Result<()> {
    if !(p >= 0.0 && p.is_finite()) {
        return Err(Error::Config(ConfigError::NotFinite {
            name: "density",
            value: p,
        }));
    }
    Ok(())
}

impl Density {
    /// Sample `f(x, ẋ) >= 0` at the nodes and normalise.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`density`) for a NaN/∞ or negative sample,
    /// [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`mass`) if every sample is zero.
    pub fn from_fn(grid: PhaseGrid, f: impl Fn(f64, f64) -> f64) -> Result<Self> {
        let mut values = vec![0.0; grid.len()];
        for i in 0..grid.nx {
            for k in 0..grid.nv {
                let p = f(grid.x(i), grid.v(k));
                check_value(p)?;
                values[grid.index(i, k)] = p;
            }
        }
        let mut d = Self { grid, values };
        let m = d.mass();
        check::positive("mass", m)?;
        d.values.iter_mut().for_each(|p| *p /= m);
        Ok(d)
    }
    /// A bivariate normal sampled on the grid and normalised (Eq. 4.12 with the
    /// correlation kept).
    ///
    /// # Errors
    ///
    /// As [`Density::from_fn`] (a normal entirely off the grid has zero mass).
    pub fn from_normal(grid: PhaseGrid, normal: &BivariateNormal) -> Result<Self> {
        Self::from_fn(grid, |x, v| normal.density(x, v))
    }
    /// The grid.
    pub fn grid(&self) -> &PhaseGrid {
        &self.grid
    }
    /// The node values, `x`-major ([`PhaseGrid::index`]).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// `Σ p Δx Δẋ`.
    pub fn mass(&self) -> f64 {
        self.values.iter().sum::<f64>() * self.grid.cell()
    }
    /// The marginal density of `x` at the `x` nodes, `Σ_k p Δẋ`.
    pub fn marginal_x(&self) -> Vec<f64> {
        (0..self.grid.nx)
            .map(|i| {
                let row = &self.values[i * self.grid.nv..(i + 1) * self.grid.nv];
                row.iter().sum::<f64>() * self.grid.dv
            })
            .collect()
    }
    /// The marginal density of `ẋ` at the `ẋ` nodes, `Σ_i p Δx`.
    pub fn marginal_v(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.grid.nv];
        for i in 0..self.grid.nx {
            for (k, mk) in m.iter_mut().enumerate() {
                *mk += self.values[self.grid.index(i, k)] * self.grid.dx;
            }
        }
        m
    }
    /// The density at `(x, ẋ)` by bilinear interpolation between the four surrounding
    /// nodes; zero outside the grid (the density is taken to be zero there).
    ///
    /// At a node it is the node value; on a density that is linear in each coordinate it
    /// is exact.
    ///
    /// ```
    /// use geardyn::pi::{Density, PhaseGrid};
    /// let grid = PhaseGrid::new((0.0, 1.0), 11, (0.0, 2.0), 11)?;
    /// let p = Density::from_fn(grid, |x, v| 1.0 + x + 0.5 * v)?;
    /// let unit = p.values()[0]; // (1 + 0 + 0) over the mass
    /// assert!((p.at(0.33, 1.27) - unit * (1.0 + 0.33 + 0.5 * 1.27)).abs() < 1e-12);
    /// assert_eq!(p.at(1.01, 1.0), 0.0);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn at(&self, x: f64, v: f64) -> f64 {
        let g = &self.grid;
        let (u, w) = ((x - g.x(0)) / g.dx(), (v - g.v(0)) / g.dv());
        if !(u >= 0.0 && u <= (g.nx - 1) as f64 && w >= 0.0 && w <= (g.nv - 1) as f64) {
            return 0.0;
        }
        let (i, k) = (
            (u.floor() as usize).min(g.nx - 2),
            (w.floor() as usize).min(g.nv - 2),
        );
        let (a, b) = (u - i as f64, w - k as f64);
        let p = &self.values;
        (1.0 - a) * (1.0 - b) * p[g.index(i, k)]
            + a * (1.0 - b) * p[g.index(i + 1, k)]
            + (1.0 - a) * b * p[g.index(i, k + 1)]
            + a * b * p[g.index(i + 1, k + 1)]
    }
    /// The marginal density of `x` ([`Density::marginal_x`]) at the points `xs`, by
    /// linear interpolation between the nodes; zero outside the grid.
    ///
    /// ```
    /// use geardyn::pi::{Density, PhaseGrid};
    /// let grid = PhaseGrid::new((0.0, 1.0), 11, (0.0, 1.0), 5)?;
    /// let p = Density::from_fn(grid, |x, _| 1.0 + x)?;
    /// let m = p.marginal_x_at(&[0.0, 0.25, 2.0]);
    /// let nodes = p.marginal_x();
    /// assert!((m[0] - nodes[0]).abs() < 1e-15);
    /// assert!((m[1] - 0.5 * (nodes[2] + nodes[3])).abs() < 1e-12);
    /// assert_eq!(m[2], 0.0);
    /// # Ok::<(), geardyn::Error>(())
    /// ```
    pub fn marginal_x_at(&self, xs: &[f64]) -> Vec<f64> {
        interpolate_at(self.grid.x(0), self.grid.dx(), &self.marginal_x(), xs)
    }
    /// The marginal density of `ẋ` ([`Density::marginal_v`]) at the points `vs`, by
    /// linear interpolation between the nodes; zero outside the grid.
    pub fn marginal_v_at(&self, vs: &[f64]) -> Vec<f64> {
        interpolate_at(self.grid.v(0), self.grid.dv(), &self.marginal_v(), vs)
    }
    /// `(E x, E ẋ)`.
    pub fn mean(&self) -> State<2> {
        let (mut mx, mut mv) = (0.0, 0.0);
        for i in 0..self.grid.nx {
            for k in 0..self.grid.nv {
                let p = self.values[self.grid.index(i, k)];
                mx += p * self.grid.x(i);
                mv += p * self.grid.v(k);
            }
        }
        let c = self.grid.cell();
        State::<2>::new(mx * c, mv * c)
    }
    /// The covariance matrix `[[σ1², σ12], [σ12, σ2²]]`.
    pub fn covariance(&self) -> Matrix2<f64> {
        let m = self.mean();
        let (mx, mv) = (m[0], m[1]);
        let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
        for i in 0..self.grid.nx {
            for k in 0..self.grid.nv {
                let p = self.values[self.grid.index(i, k)];
                let (x, v) = (self.grid.x(i) - mx, self.grid.v(k) - mv);
                a += p * x * x;
                b += p * x * v;
                d += p * v * v;
            }
        }
        let c = self.grid.cell();
        Matrix2::new(a * c, b * c, b * c, d * c)
    }
    /// Mass on the outermost ring of nodes (a warning sign that the grid is too small).
    pub fn boundary_mass(&self) -> f64 {
        let g = &self.grid;
        let mut s = 0.0;
        for i in 0..g.nx {
            for k in 0..g.nv {
                if i == 0 || k == 0 || i + 1 == g.nx || k + 1 == g.nv {
                    s += self.values[g.index(i, k)];
                }
            }
        }
        s * g.cell()
    }
}

/// Linear interpolation at `x` of the node values `f` at `lo + i h` (`f.len() >= 2`;
/// zero outside `[lo, lo + (len − 1) h]`).
fn interpolate(lo: f64, h: f64, f: &[f64], x: f64) -> f64 {
    let u = (x - lo) / h;
    if !(u >= 0.0 && u <= (f.len() - 1) as f64) {
        return 0.0;
    }
    let i = (u.floor() as usize).min(f.len() - 2);
    let t = u - i as f64;
    (1.0 - t) * f[i] + t * f[i + 1]
}

/// [`interpolate`] at each of `xs`.
fn interpolate_at(lo: f64, h: f64, f: &[f64], xs: &[f64]) -> Vec<f64> {
    xs.iter().map(|&x| interpolate(lo, h, f, x)).collect()
}

/// How far from 1 the mass `Σ p Δx Δẋ` of a density read back may be: normalised
/// densities carry rounding only.
#[cfg(feature = "serde")]
const MASS_TOLERANCE: f64 = 1e-9;

#[cfg(feature = "serde")]
impl PhaseGrid {
    /// The invariants of a grid [`PhaseGrid::new`] returns (checked on reading).
    fn validate(&self) -> Result<()> {
        let last = |lo: f64, h: f64, n: usize| lo + n.saturating_sub(1) as f64 * h;
        check_axes(
            (self.x_lo, last(self.x_lo, self.dx, self.nx), self.nx),
            (self.v_lo, last(self.v_lo, self.dv, self.nv), self.nv),
        )
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(PhaseGrid, "phase grid");

#[cfg(feature = "serde")]
impl Density {
    /// The invariants of a density the library makes (checked on reading; the grid is
    /// checked as it is read).
    fn validate(&self) -> Result<()> {
        check::same_len("values", self.values.len(), self.grid.len())?;
        for &p in &self.values {
            check_value(p)?;
        }
        let mass = self.mass();
        check::in_range(
            "mass",
            mass,
            1.0 - MASS_TOLERANCE,
            1.0 + MASS_TOLERANCE,
            true,
            "1 ± MASS_TOLERANCE",
        )?;
        Ok(())
    }
}

#[cfg(feature = "serde")]
crate::serde_io::validated_serde!(Density, "density");
