//! The limits on sizes that come from a caller, and the default step budget.
//!
//! Every count a caller passes — bins, grid nodes, output times, saved samples, steps of
//! a stored Brownian path, transition-operator weights, and the products of such counts —
//! is checked against the limit below **before** anything is allocated; a size above it
//! is [`ConfigError::TooLarge`](crate::ConfigError::TooLarge) with the value and the limit, never a
//! "capacity overflow" panic or an allocation failure. The limits are far above what the
//! thesis's problems need (its largest histogram has 80 bins, its largest path-integration
//! grid 121 × 321 nodes) and small enough that the buffers fit the memory of a
//! workstation.
//!
//! Every solver stops after a budget of steps ([`DEFAULT_MAX_STEPS`] unless set
//! otherwise) with [`RunError::TooManySteps`](crate::RunError::TooManySteps); a fixed-step run
//! whose horizon alone needs more nominal steps than the budget is refused before the
//! first step.
//!
//! | limit | counts | where |
//! |---|---|---|
//! | [`MAX_BINS`] | cells of one histogram (`nx · ny` for a 2-D one) | `Histogram`, `Histogram2d`, `EnsembleConfig::histogram*` |
//! | [`MAX_GRID_NODES`] | points of a grid (`nx · nv` for a phase-plane grid) | `UniformGrid`, `pi::PhaseGrid` |
//! | [`MAX_SAMPLES`] | samples one call records or returns | trajectories of `Rk4::solve`, `SdeSolver::solve`, `DormandPrince::solve`, `solve_on_path`; steps of a `BrownianPath`; Poincaré and Lyapunov points; the states an ensemble saves |
//! | [`MAX_STATISTICS`] | exact sums of one ensemble accumulator: output times × (4 × observables + pairs of observables) | `Ensemble::run` |
//! | [`MAX_HISTOGRAM_COUNTS`] | histogram counts of one ensemble accumulator: output times × bins, over every requested histogram, and `2 ×` [`MAX_SKETCH_BUCKETS`] per quantile sketch | `Ensemble::run` |
//! | [`MAX_SKETCH_BUCKETS`] | buckets of each store of a quantile sketch (the lowest collapse beyond it) | `QuantileSketch`, `EnsembleConfig::quantiles` |
//! | [`MAX_OPERATOR_WEIGHTS`] | stored weights of the transition operators of a grid path integration, over all operators | `PathIntegration::new` |
//! | [`MAX_KERNEL_FEET`] | quadrature feet of one row of a transition operator | `PathIntegration::new` |
//! | [`MAX_SUBSTEPS`] | RK4 sub-steps of a path-integration step | `PiOptions::substeps` |

/// Cells of one histogram, 1-D or 2-D (`2^24`, 128 MiB of counts).
pub const MAX_BINS: usize = 1 << 24;

/// Points of one grid: a `UniformGrid`, or the `nx · nv` nodes of a `pi::PhaseGrid`
/// (`2^24`, 128 MiB per density).
pub const MAX_GRID_NODES: usize = 1 << 24;

/// Samples that one call records or returns: trajectory samples, Brownian-path steps,
/// section points, Lyapunov history, the states an ensemble saves (`2^24`).
pub const MAX_SAMPLES: usize = 1 << 24;

/// Exact sums (568 bytes each) in one ensemble accumulator: output times ×
/// (4 × observables + observable pairs) (`2^20`, about 600 MB).
pub const MAX_STATISTICS: usize = 1 << 20;

/// Histogram counts in one ensemble accumulator: output times × bins, summed over the
/// requested histograms (`2^26`, 512 MiB).
pub const MAX_HISTOGRAM_COUNTS: usize = 1 << 26;

/// Buckets of each of the two stores (positive and negative values) of a quantile sketch
/// (`ensemble::QuantileSketch`, `2^12`, 32 KiB each): beyond it the lowest buckets
/// collapse into one. An ensemble accumulator's sketches count in
/// [`MAX_HISTOGRAM_COUNTS`] at `2 × MAX_SKETCH_BUCKETS` each.
pub const MAX_SKETCH_BUCKETS: usize = 1 << 12;

/// Stored weights (12 bytes each) of all the transition operators of one grid path
/// integration (`2^28`, 3 GiB); each of `m` phase operators may hold `1/m` of it.
pub const MAX_OPERATOR_WEIGHTS: usize = 1 << 28;

/// Quadrature feet (backward characteristics) of one row of a transition operator:
/// the `ζ` nodes times the `ψ` nodes (`2^16`).
pub const MAX_KERNEL_FEET: usize = 1 << 16;

/// RK4 sub-steps per path-integration step (`PiOptions::substeps`, `2^12`).
pub const MAX_SUBSTEPS: usize = 1 << 12;

/// The default step budget of the fixed-step solvers (`Rk4`, `SdeSolver`, the ensemble
/// per path, `Benettin`, the Gaussian solution) and of grid path integration
/// (`PathIntegration::advance`): `10^8` steps. `DormandPrince` has its own budget of
/// attempted steps (`DormandPrinceOptions::max_steps`, default `10^7`).
pub const DEFAULT_MAX_STEPS: usize = 100_000_000;
