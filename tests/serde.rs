//! Every serialisable configuration and result reads back equal (the numbers bit for bit),
//! and a document the library could not have written is refused with the invariant it
//! breaks.
#![cfg(feature = "serde")]

use core::fmt::Debug;

use geardyn::analysis::{
    Bandwidth, Bandwidth2d, Benettin, Density1d, Density2d, Kde1d, Kde2d, MomentEstimate,
    MomentSeries, Section, UniformGrid,
};
use geardyn::ensemble::{
    Bins, Bins2d, Ensemble, EnsembleConfig, Histogram, Histogram2d, NonFinitePolicy, SavePaths,
};
use geardyn::excitation::{Constant, FourierSeries, Harmonic, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{Rk4, Stepper, TimeGrid, Trajectory};
use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    BivariateNormal, Density, Gaussian, GaussianSolution, PathIntegration, PhaseGrid, PiOptions,
    Timing,
};
use geardyn::presets;
use geardyn::system::{Linearisation, Linearise, State, System};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{json, Value};

/// Write, read back, write again: the value is equal and so is the text.
fn round_trip<T: Serialize + DeserializeOwned + PartialEq + Debug>(v: &T) -> T {
    let text = serde_json::to_string(v).unwrap();
    let back: T = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, v);
    assert_eq!(serde_json::to_string(&back).unwrap(), text);
    back
}

/// The document of `v` with `edit` applied, read back: the error message, which must
/// contain `expected`.
fn refused<T: Serialize + DeserializeOwned + Debug>(
    v: &T,
    edit: impl FnOnce(&mut Value),
    expected: &str,
) {
    let mut doc = serde_json::to_value(v).unwrap();
    edit(&mut doc);
    let err = serde_json::from_str::<T>(&doc.to_string())
        .expect_err(&format!("accepted: {doc}"))
        .to_string();
    assert!(err.contains(expected), "`{err}` does not say `{expected}`");
}

/// `v` with the value at `pointer` replaced.
fn set(pointer: &str, value: Value) -> impl FnOnce(&mut Value) + '_ {
    move |doc| {
        *doc.pointer_mut(pointer)
            .unwrap_or_else(|| panic!("{pointer}")) = value
    }
}

/// A damped linear oscillator `ẍ + 0.5 ẋ + x = ξ`, intensity 1.
#[derive(Debug)]
struct Oscillator;

impl System<2> for Oscillator {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x", "v"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<2>, out: &mut State<2>) {
        out[0] = x[1];
        out[1] = -0.5 * x[1] - x[0];
    }
    fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
        out.copy_from_slice(x.as_slice());
    }
}

impl Linearise for Oscillator {
    fn intensity(&self) -> f64 {
        1.0
    }
    fn linearise(&self, _t: f64, _x: f64, _v: f64) -> Linearisation {
        Linearisation {
            damping: 0.5,
            stiffness: 1.0,
        }
    }
}

#[test]
fn time_grids() {
    let g = TimeGrid::uniform(0.0, 1.0, 7).unwrap();
    round_trip(&g);
    refused(
        &g,
        |d| *d = json!([]),
        "invalid time grid: count `grid` must be at least 1",
    );
    refused(
        &g,
        set("/3", json!(0.0)),
        "`grid` must be strictly increasing; element 3 = 0 is not",
    );
}

fn trajectory_forward() -> Trajectory<2> {
    Rk4::new(0.1)
        .unwrap()
        .solve(&Oscillator, 0.0, State::<2>::new(1.0, 0.0), 1.0)
        .unwrap()
}

#[test]
fn trajectories_forward_and_backward() {
    let fwd = trajectory_forward();
    assert!(fwd.len() > 3);
    round_trip(&fwd);
    let back = Rk4::new(0.1)
        .unwrap()
        .stepper(&Oscillator, 1.0, State::<2>::new(0.5, -1.0), 0.0)
        .unwrap()
        .solve()
        .unwrap();
    assert!(back.t[1] < back.t[0]);
    round_trip(&back);
    round_trip(&Trajectory::<2>::default());

    refused(
        &fwd,
        set("/t/2", json!(0.1)),
        "invalid trajectory: `t` must be strictly monotone; element 2 = 0.1 is out of order",
    );
    refused(
        &back,
        set("/t/3", json!(2.0)),
        "`t` must be strictly monotone; element 3 = 2 is out of order",
    );
    let n = fwd.len();
    refused(
        &fwd,
        |d| {
            d["t"].as_array_mut().unwrap().pop();
        },
        &format!("`x` has length {n}, expected {}", n - 1),
    );
    refused(
        &fwd,
        set("/x/1", json!([1.0, 2.0, 3.0])),
        "`x` has length 3, expected 2",
    );
}

#[test]
fn sections() {
    let s = Section::<2> {
        times: vec![1.0, 2.0, 3.0],
        states: vec![State::<2>::new(0.1, 0.2); 3],
    };
    round_trip(&s);
    round_trip(&Section::<2>::default());
    refused(
        &s,
        set("/times/2", json!(2.0)),
        "invalid section: `times` must be strictly monotone; element 2 = 2",
    );
    refused(
        &s,
        |d| {
            d["states"].as_array_mut().unwrap().pop();
        },
        "`states` has length 2, expected 3",
    );
}

#[test]
fn lyapunov_estimates() {
    let est = Benettin::new(0.01, 0.5, 5.0)
        .unwrap()
        .estimate(&Oscillator, 0.0, State::<2>::new(1.0, 0.0))
        .unwrap();
    assert!(est.exponent() < 0.0);
    round_trip(&est);
    refused(
        &est,
        set("/exponent", json!(1.0)),
        "invalid Lyapunov estimate: the estimate 1 is not the last running estimate",
    );
    refused(
        &est,
        set("/history/1/0", json!(0.0)),
        "`history times` must be strictly increasing; element 1",
    );
    refused(
        &est,
        set("/history", json!([])),
        "count `history times` must be at least 1",
    );
}

#[test]
fn grids_and_densities() {
    let g = UniformGrid::new(-6.0, 6.0, 121).unwrap();
    round_trip(&g);
    refused(
        &g,
        set("/n", json!(1)),
        "invalid uniform grid: count `points` must be at least 2",
    );
    refused(
        &g,
        set("/high", json!(-7.0)),
        "empty or reversed time interval [-6, -7]",
    );

    let kde = Kde1d::new(&[-1.0, -0.2, 0.0, 0.3, 1.1], Bandwidth::Silverman).unwrap();
    round_trip(&kde);
    refused(
        &kde,
        set("/samples/0", json!(0.5)),
        "invalid kernel density estimate: `samples` must be non-decreasing; element 1 = -0.2",
    );
    refused(
        &kde,
        set("/h", json!(-1.0)),
        "parameter `bandwidth` must be > 0, got -1",
    );

    let p = kde.on_grid(&g);
    round_trip(&p);
    refused(
        &p,
        set("/values/3", json!(-1.0)),
        "invalid density: parameter `values` must be >= 0, got -1",
    );
    refused(
        &p,
        |d| {
            d["values"].as_array_mut().unwrap().pop();
        },
        "`values` has length 120, expected 121",
    );

    let pairs = [(0.0, 1.0), (-1.0, 0.5), (0.5, -0.5), (1.0, 0.0)];
    let kde2 = Kde2d::new(&pairs, Bandwidth2d::Fixed(0.4, 0.3)).unwrap();
    round_trip(&kde2);
    refused(
        &kde2,
        set("/hy", json!(0.0)),
        "parameter `bandwidth_y` must be > 0, got 0",
    );
    refused(
        &kde2,
        set("/pairs/0/0", json!(5.0)),
        "`samples` must be non-decreasing; element 1",
    );

    let gy = UniformGrid::new(-3.0, 3.0, 31).unwrap();
    let p2 = kde2.on_grid(&g, &gy).unwrap();
    round_trip(&p2);
    refused(
        &p2,
        set("/values/0", json!(-0.5)),
        "parameter `values` must be >= 0",
    );
    refused(
        &p2,
        set("/y/n", json!(30)),
        "`values` has length 3751, expected 3630",
    );
    let small = Density2d::new(
        UniformGrid::new(0.0, 1.0, 2).unwrap(),
        UniformGrid::new(0.0, 1.0, 2).unwrap(),
        vec![1.0; 4],
    )
    .unwrap();
    round_trip(&small);
    round_trip(&Density1d::new(UniformGrid::new(0.0, 1.0, 2).unwrap(), vec![1.0, 1.0]).unwrap());
}

#[test]
fn histogram_densities_and_bins() {
    let h = Histogram::from_samples(&[0.1, 0.2, 0.6, 0.7, 0.8, 3.0], 0.0, 1.0, 4).unwrap();
    let back = round_trip(&h);
    assert_eq!(back.density(), h.density());
    refused(
        &h,
        set("/high", json!(-1.0)),
        "invalid shard: empty or reversed time interval [0, -1]",
    );
    refused(
        &h,
        set("/counts", json!([])),
        "invalid shard: count `bins` must be at least 1",
    );

    let pairs = [(0.1, 0.1), (0.6, 0.9), (0.7, 0.2), (2.0, 0.0)];
    let h2 = Histogram2d::from_pairs(&pairs, (0.0, 1.0, 2), (0.0, 1.0, 3)).unwrap();
    round_trip(&h2);
    refused(
        &h2,
        set("/counts", json!([1, 1])),
        "the number of 2-D histogram cells is 2, expected 6",
    );

    let b = Bins::new(-1.0, 1.0, 8).unwrap();
    round_trip(&b);
    refused(
        &b,
        set("/low", json!(2.0)),
        "empty or reversed time interval [2, 1]",
    );
    let c = Bins2d::new((0.0, 1.0, 2), (0.0, 2.0, 4)).unwrap();
    round_trip(&c);
    refused(
        &c,
        |d| {
            d["x"]["n"] = json!(1 << 13);
            d["y"]["n"] = json!(1 << 12);
        },
        "`x bins × y bins` = 33554432 exceeds the limit 16777216",
    );
}

#[test]
fn moment_estimates_and_series() {
    let m = MomentEstimate::from_samples(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    round_trip(&m);
    refused(
        &m,
        set("/count", json!(1)),
        "invalid moment estimate: count `count` must be at least 2",
    );
    refused(&m, set("/min", json!(6.0)), "`samples` has min 6 and max 5");
    refused(
        &m,
        set("/variance", json!(-1.0)),
        "parameter `variance` must be >= 0, got -1",
    );
    refused(&m, set("/mean", json!("NaN")), "`mean` is NaN");
    let big = MomentEstimate::from_samples(&[1e308, 1e308]).unwrap();
    assert!(big.mean().is_infinite());
    let text = serde_json::to_string(&big).unwrap();
    let back: MomentEstimate = serde_json::from_str(&text).unwrap();
    assert_eq!(back.mean(), big.mean());

    let sys = presets::ref1().unwrap();
    let config = EnsembleConfig::new(8, 0.0, &[1.0e-3, 2.0e-3], 1.0e-5)
        .unwrap()
        .seed(3);
    let run = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap();
    let series = MomentSeries::from_stats(run.stats(), 0).unwrap();
    round_trip(&series);
    refused(
        &series,
        set("/times/1", json!(1.0e-3)),
        "invalid moment series: `times` must be strictly increasing; element 1",
    );
    refused(
        &series,
        |d| {
            d["estimates"].as_array_mut().unwrap().pop();
        },
        "`estimates` has length 1, expected 2",
    );
    refused(
        &series,
        set("/estimates/0/count", json!(0)),
        "count `count` must be at least 2",
    );
}

#[test]
fn phase_grids_and_densities() {
    let grid = PhaseGrid::new((-5.0, 5.0), 40, (-5.0, 5.0), 40).unwrap();
    round_trip(&grid);
    refused(
        &grid,
        set("/nx", json!(3)),
        "invalid phase grid: count `nx` must be at least 4",
    );
    refused(
        &grid,
        set("/dv", json!(-0.25)),
        "empty or reversed time interval [-5, -14.75]",
    );

    let normal =
        BivariateNormal::new(State::<2>::new(0.2, 0.0), Matrix2::new(1.0, 0.3, 0.3, 0.8)).unwrap();
    round_trip(&normal);
    refused(
        &normal,
        set("/cov/1/0", json!(0.30000000000000004)),
        "invalid bivariate normal: `cov` is not symmetric",
    );
    refused(
        &normal,
        set("/cov", json!([[1.0, 1.0], [1.0, 1.0]])),
        "covariance [[1, 1], [1, 1]] is singular or not positive definite",
    );

    let p = Density::from_normal(grid, &normal).unwrap();
    round_trip(&p);
    refused(
        &p,
        set("/values/5", json!(-1.0)),
        "invalid density: parameter `density` must be finite, got -1",
    );
    refused(&p, set("/values/820", json!(10.0)), "parameter `mass` =");
    refused(
        &p,
        set("/grid/nv", json!(41)),
        "`values` has length 1600, expected 1640",
    );

    // a density the path integration evolved
    let pi = PathIntegration::new(
        &Oscillator,
        grid,
        0.0,
        0.1,
        Timing::Autonomous,
        PiOptions::new(),
    )
    .unwrap();
    let mut st = pi.start(p.clone()).unwrap();
    pi.advance(&mut st, 5).unwrap();
    round_trip(st.density());
}

#[test]
fn gaussian_solutions() {
    let cov0 = Matrix2::new(0.1, 0.0, 0.0, 0.1);
    let sol = Gaussian::new(0.01)
        .unwrap()
        .solve(
            &Oscillator,
            0.0,
            State::<2>::new(1.0, 0.0),
            cov0,
            &[0.0, 0.5, 0.5, 1.0],
        )
        .unwrap();
    assert_eq!(sol.points().len(), 4);
    round_trip(&sol);
    round_trip(&sol.points()[2]);
    refused(
        &sol,
        set("/points/3/t", json!(0.25)),
        "invalid Gaussian solution: `times` must be non-decreasing; element 3 = 0.25",
    );
    refused(
        &sol,
        set("/points/1/cov/0/1", json!(0.5)),
        "`cov` is not symmetric",
    );
    refused(
        &sol.points()[1],
        set("/cov/0/1", json!(0.5)),
        "invalid Gaussian point: `cov` is not symmetric",
    );
    let _: GaussianSolution = serde_json::from_str(&serde_json::to_string(&sol).unwrap()).unwrap();
}

#[test]
fn ensemble_configurations() {
    let config = EnsembleConfig::new(100, 0.0, &[1.0e-3, 2.0e-3], 1.0e-5)
        .unwrap()
        .seed(9)
        .shard(10, 40)
        .unwrap()
        .batch_size(16)
        .unwrap()
        .threads(2)
        .unwrap()
        .non_finite(NonFinitePolicy::Exclude)
        .save(SavePaths::Indices(vec![12, 3, 12, 30]))
        .histogram(0, 0.0, 2.5e-4, 10)
        .unwrap()
        .histogram_2d((0, 0.0, 2.5e-4, 4), (1, -1.0, 1.0, 4))
        .unwrap()
        .max_steps(1 << 20)
        .unwrap()
        .tag("laws v1");
    round_trip(&config);
    round_trip(&EnsembleConfig::new(1, 0.0, &[1.0], 0.5).unwrap());
    refused(
        &config,
        set("/step", json!(0.0)),
        "invalid ensemble configuration: parameter `step` must be > 0, got 0",
    );
    refused(
        &config,
        set("/start", json!(40)),
        "empty or reversed time interval [40, 40]",
    );
    refused(
        &config,
        set("/save", json!({"Indices": [3, 12, 12]})),
        "`saved path indices` must be strictly increasing; element 2 = 12 is not",
    );
    refused(
        &config,
        set("/histograms/0/bins", json!(0)),
        "count `bins` must be at least 1",
    );
    refused(
        &config,
        set("/batch", json!(0)),
        "count `batch_size` must be at least 1",
    );
    refused(
        &config,
        set("/grid/1", json!(1.0e-3)),
        "`grid` must be strictly increasing",
    );
}

#[test]
fn parts() {
    let b = Backlash::new(1e-4).unwrap();
    round_trip(&b);
    refused(
        &b,
        set("/half_gap", json!(-1.0)),
        "invalid backlash: parameter `half_gap` must be >= 0",
    );
    let c = ViscousDamping::new(20.0).unwrap();
    round_trip(&c);
    refused(
        &c,
        set("/c", json!(-1.0)),
        "invalid damping: parameter `c` must be >= 0",
    );
    let w = WhiteNoise::from_intensity(2.5).unwrap();
    round_trip(&w);
    refused(
        &w,
        set("/intensity", json!(-2.5)),
        "parameter `intensity` must be >= 0",
    );
    round_trip(&Constant::new(-3.5).unwrap());

    let k = SquareWave::new(2.0e8, 1.0e8, 1e-3, 0.6)
        .unwrap()
        .with_phase(2.5e-3)
        .unwrap();
    round_trip(&k);
    refused(
        &k,
        set("/phase", json!(1e-3)),
        "invalid square wave: parameter `phase` = 0.001 lies outside",
    );
    refused(
        &k,
        set("/double_fraction", json!(1.0)),
        "parameter `double_fraction` = 1 lies outside",
    );

    let h = Harmonic::new(80.0, 100.0, 0.5).unwrap();
    round_trip(&h);
    refused(
        &h,
        set("/omega", json!(0.0)),
        "invalid harmonic: parameter `omega` must be > 0",
    );
    let s = FourierSeries::sine(800.0, &[h, Harmonic::new(20.0, 80.0, 0.0).unwrap()]).unwrap();
    round_trip(&s);
    refused(
        &s,
        set("/harmonics/1/omega", json!(-1.0)),
        "invalid harmonic: parameter `omega` must be > 0",
    );
    refused(
        &s,
        |d| {
            d["harmonics"][0]["amplitude"] = json!(1e308);
            d["harmonics"][1]["amplitude"] = json!(1e308);
        },
        "invalid Fourier series: parameter `harmonics` must be finite",
    );
    round_trip(presets::ref1().unwrap().inner().mesh().stiffness());
}

#[test]
fn boxplots() {
    let b =
        geardyn::analysis::Boxplot::from_samples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 30.0])
            .unwrap();
    round_trip(&b);
    refused(&b, set("/q1", json!(9.0)), "invalid boxplot: ");
    refused(&b, set("/median", json!(f64::MAX)), "boxplot statistics");
    refused(&b, set("/outliers", json!([5.0])), "boxplot outlier");
    refused(&b, set("/count", json!(1)), "more than the total");
}

#[test]
fn ensemble_results_and_saved_paths() {
    let config = EnsembleConfig::new(12, 0.0, &[1e-3, 2e-3], 1e-5)
        .unwrap()
        .seed(4)
        .save(SavePaths::Indices(vec![2, 5, 9]));
    let result = Ensemble::new(&presets::ref1().unwrap(), Sra1, config)
        .run()
        .unwrap();
    let back = round_trip(&result);
    assert_eq!(back.saved()[1].index, 5);
    round_trip(&result.saved()[0]);
    refused(
        &result.saved()[0],
        set("/states/1", json!([1.0])),
        "invalid saved path: ",
    );
    refused(
        &result,
        set("/saved/1/index", json!(2)),
        "strictly increasing",
    );
    refused(&result, set("/saved/2/index", json!(12)), "saved path");
    refused(
        &result,
        set("/saved/0/states", json!([[0.0, 0.0]])),
        "saved path states",
    );
    refused(&result, set("/stats/seed", json!("x")), "");
}
