//! Adversarial input at the public constructors, builders, drivers and merges: random
//! sizes (up to `usize::MAX`), bounds, NaN, ±∞, subnormal and huge values, and corrupted
//! shard documents. Every call returns a named error or a valid result — finite where the
//! input was finite and valid — and none panics, aborts or hangs: sizes above the limits
//! of `geardyn::limits` are refused before anything is allocated, and every run here has a
//! small step budget, so an input that would need more steps is refused, not waited for.
//!
//! The cases are drawn from a fixed seed (`common::prop_config`), so every run checks the
//! same inputs.

mod common;

use geardyn::analysis::{
    Bandwidth, Bandwidth2d, Benettin, Density1d, Density2d, Kde1d, Kde2d, LyapunovMethod,
    Stroboscopic, UniformGrid,
};
use geardyn::ensemble::{
    Ensemble, EnsembleConfig, ExactSum, Histogram, Histogram2d, Moments, NonFinitePolicy, PdfRange,
    QuantileSketch, SavePaths,
};
use geardyn::excitation::{Constant, FourierSeries, Harmonic, Hold, SampledNoise, WhiteNoise};
use geardyn::integrate::sde::{
    solve_on_path, BrownianPath, EulerMaruyama, Increment, SdeSolver, Sra1,
};
use geardyn::integrate::{DormandPrince, DormandPrinceOptions, Rk4, Stepper as _, Tolerances};
use geardyn::limits;
use geardyn::mesh::{
    Backlash, ConstantStiffness, FourierStiffness, MeshStiffness, SquareWave, ViscousDamping,
};
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    BivariateNormal, Density, Gaussian, PathIntegration, PhaseGrid, PiOptions, Timing,
};
use geardyn::system::{LoadInput, State, WenYang};
use geardyn::testing::LinearOscillator;
use geardyn::{ConfigError, RunError};
use geardyn::{Error, Result};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------
// Strategies and checks
// ---------------------------------------------------------------------------------------

/// Ordinary values most of the time; otherwise NaN, ±∞, ±0, the smallest subnormal and
/// normal, huge values, or any bit pattern.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -10.0..10.0f64,
        2 => 0.0..1.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(5e-324),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e308),
        1 => Just(-1e308),
        1 => Just(1e154),
        1 => proptest::num::f64::ANY,
    ]
}

/// Small counts most of the time; otherwise counts just above a limit, or far beyond
/// anything that could be allocated. (Counts just at a limit would be valid and allocate
/// hundreds of megabytes, so they are not drawn.)
fn size() -> impl Strategy<Value = usize> {
    prop_oneof![
        8 => 0usize..12,
        2 => 12usize..300,
        1 => Just(limits::MAX_BINS + 1),
        1 => Just(1usize << 33),
        1 => Just(1usize << 40),
        1 => Just(usize::MAX / 64),
        1 => Just(usize::MAX),
    ]
}

fn values(max: usize) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(value(), 0..max)
}

/// Samples that are all ordinary most of the time, so that valid inputs are common.
fn samples(max: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        3 => proptest::collection::vec(-10.0..10.0f64, 0..max),
        1 => values(max),
    ]
}

/// A span (end minus start) and a step that usually fits it a few to a few thousand
/// times, or anything.
fn span_and_step() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        3 => (0.1..10.0f64, 1.0..5000.0f64).prop_map(|(span, n)| (span, span / n)),
        1 => (value(), value()),
    ]
}

/// An error is named: it displays as a readable sentence, and spells a span that a step
/// must fit in by what it is, not as "the horizon".
fn named<T>(r: &Result<T>) -> bool {
    match r {
        Ok(_) => true,
        Err(e) => {
            let msg = e.to_string();
            !msg.is_empty() && !msg.contains("horizon")
        }
    }
}

fn all_finite(xs: &[f64]) -> bool {
    xs.iter().all(|v| v.is_finite())
}

fn state_finite<const N: usize>(x: &State<N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// `ẍ + 0.3 ẋ + x = 0.5 ξ`: a cheap, well-posed system for runs with random settings.
const NOISY: LinearOscillator = LinearOscillator {
    c: 0.3,
    k: 1.0,
    sqrt_r: 0.5,
};

// ---------------------------------------------------------------------------------------
// Accumulators
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Histograms: a bad range (infinite width, zero or subnormal bins) or too many bins is
    /// a named error before anything is allocated; a valid one counts every sample (NaN
    /// apart) and has a finite density.
    #[test]
    fn histograms(
        lo in value(), hi in value(), bins in size(),
        lo2 in value(), hi2 in value(), bins2 in size(),
        xs in values(20),
    ) {
        let h = Histogram::new(lo, hi, bins);
        prop_assert!(named(&h));
        if let Ok(mut h) = h {
            prop_assert!(h.width() > 0.0 && h.width().is_finite());
            prop_assert!(bins <= limits::MAX_BINS);
            for &x in &xs {
                h.push(x);
            }
            prop_assert_eq!(h.total(), xs.len() as u64);
            prop_assert_eq!(h.nan(), xs.iter().filter(|x| x.is_nan()).count() as u64);
            prop_assert!(all_finite(&h.centers()));
            if !xs.is_empty() {
                prop_assert!(all_finite(&h.density()));
            }
            let mut twice = h.clone();
            prop_assert!(twice.merge(&h).is_ok());
            prop_assert_eq!(twice.total(), 2 * h.total());
        }
        let h2 = Histogram2d::new((lo, hi, bins), (lo2, hi2, bins2));
        prop_assert!(named(&h2));
        if let Ok(mut h2) = h2 {
            let (nx, ny) = h2.shape();
            prop_assert!(nx * ny <= limits::MAX_BINS);
            for w in xs.windows(2) {
                h2.push(w[0], w[1]);
            }
            prop_assert_eq!(h2.total(), xs.len().saturating_sub(1) as u64);
        }
        let pairs: Vec<(f64, f64)> = xs.windows(2).map(|w| (w[0], w[1])).collect();
        let d = Histogram2d::from_pairs(&pairs, (lo, hi, bins), (lo2, hi2, bins2));
        prop_assert!(named(&d));
        if let Ok(d) = d {
            prop_assert!(all_finite(&d.density()));
            prop_assert!(d.integral() >= 0.0 && d.integral() <= 1.0);
        }
        let d = Histogram::from_samples(&xs, lo, hi, bins);
        prop_assert!(named(&d));
        if let Ok(d) = d {
            prop_assert!(all_finite(&d.density()));
            prop_assert!((d.integral() - 1.0).abs() < 1e-9 || d.integral() < 1.0);
        }
    }

    /// Moments and exact sums never lose a sample: a non-finite one is counted apart and
    /// makes the statistics NaN or ±∞ as IEEE arithmetic would; finite samples give
    /// finite statistics, and the merge of two halves equals the whole.
    #[test]
    fn moments_and_exact_sums(xs in values(24), split in 0usize..24) {
        let mut m = Moments::default();
        let mut s = ExactSum::default();
        for &x in &xs {
            m.push(x);
            s.add(x);
        }
        let non_finite = xs.iter().filter(|x| !x.is_finite()).count() as u64;
        prop_assert_eq!(m.count(), xs.len() as u64);
        prop_assert_eq!(m.non_finite(), non_finite);
        prop_assert_eq!(s.is_finite(), non_finite == 0);
        let nan = xs.iter().any(|x| x.is_nan())
            || (xs.contains(&f64::INFINITY) && xs.contains(&f64::NEG_INFINITY));
        if nan {
            prop_assert!(m.mean().is_nan() && s.to_f64().is_nan());
        } else if xs.contains(&f64::INFINITY) {
            prop_assert_eq!(m.mean(), f64::INFINITY);
        } else if xs.contains(&f64::NEG_INFINITY) {
            prop_assert_eq!(m.mean(), f64::NEG_INFINITY);
        } else if !xs.is_empty() && xs.iter().all(|x| x.abs() < 1e300) {
            // finite samples: a finite mean between min and max
            prop_assert!(m.mean().is_finite());
            prop_assert!(m.min() <= m.mean() && m.mean() <= m.max());
            if xs.len() >= 2 && xs.iter().all(|x| x.abs() < 1e150) {
                prop_assert!(m.variance().is_finite() && m.variance() >= 0.0);
                prop_assert!(m.standard_error().is_finite());
            }
        }
        if non_finite > 0 {
            prop_assert!(m.variance().is_nan());
        }
        // halves merged equal the whole (exactly, including the non-finite flags)
        let k = split.min(xs.len());
        let (mut a, mut b) = (Moments::default(), Moments::default());
        let (mut sa, mut sb) = (ExactSum::default(), ExactSum::default());
        xs[..k].iter().for_each(|&x| { a.push(x); sa.add(x); });
        xs[k..].iter().for_each(|&x| { b.push(x); sb.add(x); });
        prop_assert!(a.merge(&b).is_ok());
        sa.merge(&sb);
        prop_assert_eq!(a.count(), m.count());
        prop_assert_eq!(a.mean().to_bits(), m.mean().to_bits());
        prop_assert_eq!(sa, s);
    }
}

// ---------------------------------------------------------------------------------------
// Ensembles
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Quantile sketches: an accuracy outside [1e-6, 1) (NaN, ±∞, 0, negative, ≥ 1) is a
    /// named error, at `QuantileSketch::new` and `EnsembleConfig::quantiles` alike; a
    /// level outside [0, 1] too. Any samples give a count of them all, quantiles within
    /// the finite samples' range (up to `α`), increasing in the level, and a density
    /// whose bins are ordered and integrate to the fraction of non-zero finite samples.
    #[test]
    fn quantile_sketches(
        alpha in prop_oneof![3 => 1e-3..0.5f64, 1 => value()],
        observable in size(),
        xs in values(40),
        split in 0usize..40,
        levels in proptest::collection::vec(value(), 0..6),
    ) {
        let config = EnsembleConfig::new(4, 0.0, &[0.5], 0.05).unwrap();
        let s = QuantileSketch::new(alpha);
        let c = config.quantiles(observable, alpha);
        prop_assert!(named(&s) && named(&c));
        prop_assert_eq!(s.is_ok(), c.is_ok());
        let valid = alpha.is_finite() && (1e-6..1.0).contains(&alpha);
        prop_assert_eq!(s.is_ok(), valid);
        let Ok(mut s) = s else { return Ok(()) };
        let mut other = s.clone();
        let split = split.min(xs.len());
        xs[..split].iter().for_each(|&x| s.push(x));
        xs[split..].iter().for_each(|&x| other.push(x));
        s.merge(&other).unwrap();
        prop_assert_eq!(s.count(), xs.len() as u64);
        let finite: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
        prop_assert_eq!(s.finite(), finite.len() as u64);
        let r = s.quantiles(&levels);
        prop_assert!(named(&r));
        let in_unit = levels.iter().all(|q| (0.0..=1.0).contains(q));
        prop_assert_eq!(r.is_ok(), in_unit);
        let all = s.quantiles(&[0.0, 0.25, 0.5, 0.75, 1.0]).unwrap();
        if finite.is_empty() {
            prop_assert!(all.iter().all(|q| q.is_nan()));
        } else {
            prop_assert!(all.windows(2).all(|w| w[0] <= w[1]));
            let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // relative accuracy, down to the spacing of the subnormals
            let slack = |x: f64| alpha * x.abs() * (1.0 + 1e-9) + f64::MIN_POSITIVE;
            prop_assert!(all[0] >= lo - slack(lo) && all[4] <= hi + slack(hi));
        }
        let pdf = s.pdf();
        prop_assert!(pdf.edges().windows(2).all(|w| w[0] <= w[1]));
        prop_assert!(pdf.density().iter().all(|d| *d >= 0.0));
        let merged = s.merge(&QuantileSketch::new(if alpha == 0.5 { 0.25 } else { 0.5 }).unwrap());
        prop_assert!(merged.is_err() && named(&merged));
        // a density on uniform bins: any request is a density or a named error, never a
        // panic; a density is non-negative and holds 1 − outside of the finite samples
        for range in [
            PdfRange::Support,
            PdfRange::Central(levels.first().copied().unwrap_or(0.9)),
            PdfRange::Given(all[0], levels.get(1).copied().unwrap_or(1.0)),
        ] {
            let b = s.binned_pdf(observable, range);
            prop_assert!(named(&b));
            if let Ok(b) = b {
                prop_assert!(b.density().iter().all(|d| d.is_finite() && *d >= 0.0));
                prop_assert!((0.0..=1.0).contains(&b.outside()));
                let total = b.integral() + b.outside();
                prop_assert!((total - 1.0).abs() < 1e-9, "{total}");
            }
        }
    }
}

fn save_paths() -> impl Strategy<Value = SavePaths> {
    prop_oneof![
        Just(SavePaths::None),
        Just(SavePaths::All),
        size().prop_map(SavePaths::First),
        proptest::collection::vec(0u64..40, 0..4).prop_map(SavePaths::Indices),
    ]
}

proptest! {
    #![proptest_config(common::prop_config(96))]

    /// Random configurations through every builder, run on a cheap system with a small
    /// step budget: a named error, or statistics that count every path of the range once
    /// and are finite.
    #[test]
    fn ensemble_configurations_and_runs(
        paths in prop_oneof![3 => 1u64..12, 1 => Just(0u64), 1 => Just(u64::MAX)],
        t0 in value(),
        gaps in proptest::collection::vec(prop_oneof![4 => 0.05..0.5f64, 1 => value()], 1..4),
        step in prop_oneof![4 => 0.01..0.1f64, 1 => value()],
        hist in (0usize..4, value(), value(), size()),
        hist2 in ((0usize..4, value(), value(), size()), (0usize..4, value(), value(), size())),
        batch in size(),
        threads in prop_oneof![Just(1usize), Just(2usize), Just(0usize)],
        shard in (0u64..20, 0u64..20),
        budget in prop_oneof![Just(0usize), 1usize..4000],
        save in save_paths(),
        exclude in any::<bool>(),
        scheme in any::<bool>(),
    ) {
        let mut grid = Vec::new();
        let mut t = if t0.is_finite() { t0 } else { 0.0 };
        for &g in &gaps {
            t += g;
            grid.push(t);
        }
        let config = EnsembleConfig::new(paths, t0, &grid, step);
        prop_assert!(named(&config));
        let Ok(config) = config else { return Ok(()) };
        let steps = |r: Result<EnsembleConfig>, c: &EnsembleConfig| -> EnsembleConfig {
            r.unwrap_or_else(|_| c.clone())
        };
        let c = config.clone().histogram(hist.0, hist.1, hist.2, hist.3);
        prop_assert!(named(&c));
        let c = steps(c, &config);
        let d = c.clone().histogram_2d(hist2.0, hist2.1);
        prop_assert!(named(&d));
        let c = steps(d, &c);
        let d = c.clone().batch_size(batch);
        prop_assert!(named(&d));
        let c = steps(d, &c);
        let d = c.clone().threads(threads);
        prop_assert!(named(&d));
        let c = steps(d, &c);
        let d = c.clone().shard(shard.0, shard.1);
        prop_assert!(named(&d));
        let c = steps(d, &c);
        let d = c.clone().max_steps(budget);
        prop_assert!(named(&d));
        // never the default budget here: every run stays short
        let c = steps(d, &c.clone().max_steps(1000).unwrap());
        if c.paths() > 64 {
            return Ok(());
        }
        let policy = if exclude { NonFinitePolicy::Exclude } else { NonFinitePolicy::Stop };
        let c = c.save(save).non_finite(policy).tag("adversarial");
        let (a, b) = c.range();
        let r = if scheme {
            Ensemble::new(&NOISY, Sra1, c).initial_state(State::<2>::new(1.0, 0.0)).run()
        } else {
            Ensemble::new(&NOISY, EulerMaruyama, c).run()
        };
        prop_assert!(named(&r));
        if let Ok(r) = r {
            let s = r.stats();
            prop_assert_eq!(s.paths() + s.excluded(), b - a);
            prop_assert_eq!(s.ranges(), &[(a, b)][..]);
            for k in 0..s.names().len() {
                for t in 0..s.grid().len() {
                    let m = s.moments(k, t);
                    prop_assert_eq!(m.count(), s.paths());
                    prop_assert!(m.mean().is_finite());
                }
            }
            for saved in r.saved() {
                prop_assert_eq!(saved.states.len(), s.grid().len());
                prop_assert!(saved.states.iter().all(state_finite));
            }
        }
    }
}

/// The run whose statistics or saved states would not fit is refused before it starts,
/// naming the size and the limit.
#[test]
fn ensembles_beyond_the_limits_are_refused_before_running() {
    let grid: Vec<f64> = (1..=3000).map(|i| i as f64 * 1e-3).collect();
    let config = EnsembleConfig::new(1000, 0.0, &grid, 5e-4).unwrap();
    let huge = config
        .clone()
        .histogram(0, -1.0, 1.0, 1 << 20)
        .unwrap()
        .max_steps(10)
        .unwrap();
    let r = Ensemble::new(&NOISY, Sra1, huge).run();
    assert!(
        matches!(
            r,
            Err(Error::Config(ConfigError::TooLarge {
                name: "output times × histogram bins",
                ..
            }))
        ),
        "{r:?}"
    );
    let all = EnsembleConfig::new(10_000, 0.0, &grid, 5e-4)
        .unwrap()
        .save(SavePaths::All)
        .max_steps(10)
        .unwrap();
    assert!(matches!(
        Ensemble::new(&NOISY, Sra1, all).run(),
        Err(Error::Config(ConfigError::TooLarge {
            name: "saved paths × output times",
            ..
        }))
    ));
    let many: Vec<f64> = (1..=400_000).map(|i| i as f64 * 1e-3).collect();
    let wide = EnsembleConfig::new(1, 0.0, &many, 5e-4).unwrap();
    assert!(matches!(
        Ensemble::new(&NOISY, Sra1, wide).run(),
        Err(Error::Config(ConfigError::TooLarge { .. }))
    ));
    // the examples of the issue: refused, not aborted
    let one = EnsembleConfig::new(4, 0.0, &[1.0], 0.1).unwrap();
    assert!(matches!(
        one.clone().histogram(0, 0.0, 1.0, usize::MAX),
        Err(Error::Config(ConfigError::TooLarge { name: "bins", .. }))
    ));
    assert!(matches!(
        one.clone()
            .histogram_2d((0, 0.0, 1.0, 1 << 33), (1, 0.0, 1.0, 1 << 33)),
        Err(Error::Config(ConfigError::TooLarge { .. }))
    ));
    assert!(matches!(
        Histogram::new(0.0, 1.0, 1 << 40),
        Err(Error::Config(ConfigError::TooLarge { .. }))
    ));
    assert!(matches!(
        Histogram2d::from_pairs(&[(0.5, 0.5)], (0.0, 1.0, 1 << 33), (0.0, 1.0, 1 << 33)),
        Err(Error::Config(ConfigError::TooLarge { .. }))
    ));
    // a horizon that needs more steps than the budget
    let long = EnsembleConfig::new(4, 0.0, &[1e300], 1e-6).unwrap();
    assert!(matches!(
        Ensemble::new(&NOISY, Sra1, long).run(),
        Err(Error::Run(RunError::TooManySteps { .. }))
    ));
}

// ---------------------------------------------------------------------------------------
// Shard documents
// ---------------------------------------------------------------------------------------

/// Replace one number of a JSON document (the `index`-th, depth first) with `by`.
#[cfg(feature = "serde")]
fn replace_number(v: &mut serde_json::Value, index: &mut usize, by: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(_) => {
            if *index == 0 {
                *v = by.clone();
                return true;
            }
            *index -= 1;
            false
        }
        serde_json::Value::Array(a) => a.iter_mut().any(|e| replace_number(e, index, by)),
        serde_json::Value::Object(o) => o.values_mut().any(|e| replace_number(e, index, by)),
        _ => false,
    }
}

/// The numbers in a JSON document.
#[cfg(feature = "serde")]
fn count_numbers(v: &serde_json::Value) -> usize {
    match v {
        serde_json::Value::Number(_) => 1,
        serde_json::Value::Array(a) => a.iter().map(count_numbers).sum(),
        serde_json::Value::Object(o) => o.values().map(count_numbers).sum(),
        _ => 0,
    }
}

/// Remove one element of one array of a JSON document (the `index`-th array, depth first).
#[cfg(feature = "serde")]
fn shorten_array(v: &mut serde_json::Value, index: &mut usize) -> bool {
    match v {
        serde_json::Value::Array(a) => {
            if *index == 0 {
                a.pop();
                return true;
            }
            *index -= 1;
            a.iter_mut().any(|e| shorten_array(e, index))
        }
        serde_json::Value::Object(o) => o.values_mut().any(|e| shorten_array(e, index)),
        _ => false,
    }
}

#[cfg(feature = "serde")]
fn shard(a: u64, b: u64) -> geardyn::ensemble::EnsembleStats {
    let config = EnsembleConfig::new(20, 0.0, &[0.5, 1.0], 0.05)
        .unwrap()
        .seed(3)
        .histogram(0, -2.0, 2.0, 4)
        .unwrap()
        .histogram_2d((0, -2.0, 2.0, 3), (1, -2.0, 2.0, 3))
        .unwrap()
        .quantiles(1, 0.05)
        .unwrap()
        .shard(a, b)
        .unwrap();
    Ensemble::new(&NOISY, Sra1, config)
        .initial_state(State::<2>::new(1.0, 0.0))
        .run()
        .unwrap()
        .into_stats()
}

#[cfg(feature = "serde")]
proptest! {
    #![proptest_config(common::prop_config(256))]

    /// A shard document with one number replaced (by a huge, negative, fractional or
    /// out-of-range value) or one array shortened: it is refused with a reason, or it is
    /// read back as a consistent shard — whose accessors work and whose merge with the
    /// other half of the run is a named error or a valid result.
    #[test]
    fn corrupted_shard_documents(
        which in any::<usize>(),
        by in prop_oneof![
            Just(serde_json::json!(u64::MAX)),
            Just(serde_json::json!(i64::MAX)),
            Just(serde_json::json!(i64::MIN)),
            Just(serde_json::json!(-1)),
            Just(serde_json::json!(0)),
            Just(serde_json::json!(1)),
            Just(serde_json::json!(0.5)),
            Just(serde_json::json!(1e308)),
            Just(serde_json::json!(5e-324)),
            Just(serde_json::json!(1u64 << 62)),
        ],
        shorten in any::<bool>(),
    ) {
        let first = shard(0, 8);
        let mut v = serde_json::to_value(&first).unwrap();
        let mut i = which % count_numbers(&v);
        let changed = if shorten {
            shorten_array(&mut v, &mut i)
        } else {
            replace_number(&mut v, &mut i, &by)
        };
        let read: std::result::Result<geardyn::ensemble::EnsembleStats, _> =
            serde_json::from_str(&v.to_string());
        match read {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(mut s) => {
                if !changed {
                    prop_assert_eq!(&s, &first);
                }
                let nt = s.grid().len();
                for k in 0..s.names().len() {
                    for t in 0..nt {
                        let _ = (s.moments(k, t).mean(), s.moments(k, t).std());
                        let _ = (s.moments(k, t).kurtosis(), s.moments(k, t).std_standard_error());
                        let _ = s.covariance(0, k, t);
                    }
                }
                for t in 0..nt {
                    let q = s.sketch(0, t);
                    let _ = (q.quantiles(&[0.0, 0.5, 1.0]).unwrap(), q.pdf());
                    let _ = s.summary_at(&s.names()[1].clone(), s.grid()[t]).map(|x| x.to_csv());
                }
                let second = shard(8, 20);
                let merged = s.merge(&second);
                prop_assert!(named(&merged));
                if merged.is_ok() {
                    prop_assert_eq!(s.paths() + s.excluded(), 20);
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Analysis
// ---------------------------------------------------------------------------------------

fn bandwidth() -> impl Strategy<Value = Bandwidth> {
    prop_oneof![
        Just(Bandwidth::Silverman),
        Just(Bandwidth::Scott),
        value().prop_map(Bandwidth::Fixed),
    ]
}

fn bandwidth_2d() -> impl Strategy<Value = Bandwidth2d> {
    prop_oneof![
        Just(Bandwidth2d::Scott),
        Just(Bandwidth2d::Robust),
        (value(), value()).prop_map(|(a, b)| Bandwidth2d::Fixed(a, b)),
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Grids, densities and kernel estimates: finite samples and a valid bandwidth give
    /// finite, non-negative densities everywhere (a subnormal bandwidth and a zero spread
    /// are named errors, not NaN).
    #[test]
    fn grids_densities_and_kernel_estimates(
        lo in value(), hi in value(), n in size(),
        xs in samples(16), ys in samples(16),
        rule in bandwidth(), rule2 in bandwidth_2d(),
        at in value(),
        repeat in prop_oneof![Just(None), value().prop_map(Some)],
    ) {
        let g = UniformGrid::new(lo, hi, n);
        prop_assert!(named(&g));
        if let Ok(g) = g {
            prop_assert!(g.spacing() > 0.0 && g.spacing().is_finite());
            prop_assert!(g.point(0) < g.point(1));
            prop_assert!(g.len() <= limits::MAX_GRID_NODES);
        }
        let small = UniformGrid::new(-3.0, 3.0, 41).unwrap();
        // densities from given values: non-negative and finite only
        let vals: Vec<f64> = (0..small.len()).map(|i| xs.get(i % xs.len().max(1)).copied().unwrap_or(0.0)).collect();
        let d = Density1d::new(small, vals.clone());
        prop_assert!(named(&d));
        prop_assert_eq!(d.is_ok(), vals.iter().all(|v| v.is_finite() && *v >= 0.0));
        let y = UniformGrid::new(0.0, 1.0, 2).unwrap();
        let vals2: Vec<f64> = vals.iter().chain(&vals).copied().collect();
        prop_assert_eq!(
            Density2d::new(small, y, vals2.clone()).is_ok(),
            vals2.iter().all(|v| v.is_finite() && *v >= 0.0)
        );
        // all samples equal: no spread, whatever rounding the mean would leave
        let samples = match repeat {
            Some(v) => vec![v; 1 + xs.len()],
            None => xs.clone(),
        };
        let k = Kde1d::new(&samples, rule);
        prop_assert!(named(&k));
        if let Ok(k) = k {
            let h = k.bandwidth();
            prop_assert!(h >= f64::MIN_POSITIVE && h.is_finite());
            if samples.len() > 1 && samples.iter().all(|&s| s == samples[0]) {
                prop_assert!(matches!(rule, Bandwidth::Fixed(_)));
            }
            let p = k.density(if at.is_finite() { at } else { 0.0 });
            prop_assert!(p.is_finite() && p >= 0.0, "{}", p);
            prop_assert!(k.density(samples[0]).is_finite());
            let on = k.on_grid(&small);
            prop_assert!(all_finite(on.values()) && on.values().iter().all(|v| *v >= 0.0));
        }
        let pairs: Vec<(f64, f64)> = samples.iter().copied().zip(ys.iter().copied()).collect();
        let k2 = Kde2d::new(&pairs, rule2);
        prop_assert!(named(&k2));
        if let Ok(k2) = k2 {
            let (hx, hy) = k2.bandwidths();
            prop_assert!(hx >= f64::MIN_POSITIVE && hy >= f64::MIN_POSITIVE);
            let p = k2.density(pairs[0].0, pairs[0].1);
            prop_assert!(p.is_finite() && p >= 0.0, "{}", p);
            let on = k2.on_grid(&small, &y).unwrap();
            prop_assert!(all_finite(on.values()));
            // a product of two grids beyond the node limit is refused, not allocated
            let big = UniformGrid::new(0.0, 1.0, 1 << 13).unwrap();
            let refused = matches!(k2.on_grid(&big, &big), Err(Error::Config(ConfigError::TooLarge { .. })));
            prop_assert!(refused);
        }
    }

    /// Lyapunov exponents and stroboscopic sections with random settings and a small
    /// budget: a named error, or a finite exponent and the requested section points.
    #[test]
    fn lyapunov_and_sections(
        (step, interval, duration) in prop_oneof![
            3 => (0.001..0.1f64, 1.0..50.0f64, 1.0..20.0f64)
                .prop_map(|(h, k, m)| (h, h * k, h * k * m)),
            1 => (value(), value(), value()),
        ],
        transient in value(), separation in value(),
        points in size(), period in prop_oneof![0.1..2.0f64, value()],
        budget in 1usize..20_000,
        tangent in any::<bool>(),
    ) {
        let sys = LinearOscillator::free(0.2, 4.0);
        let b = Benettin::new(step, interval, duration)
            .and_then(|b| b.transient(transient.abs()))
            .and_then(|b| b.separation(separation.abs()))
            .and_then(|b| b.max_steps(budget));
        prop_assert!(named(&b));
        if let Ok(b) = b {
            let method = if tangent { LyapunovMethod::Tangent } else { LyapunovMethod::TwoTrajectory };
            let est = b.method(method).estimate(&sys, 0.0, State::<2>::new(1.0, 0.0));
            prop_assert!(named(&est));
            if let Ok(est) = est {
                prop_assert!(est.exponent().is_finite());
            }
        }
        let s = Stroboscopic::new(period, points);
        prop_assert!(named(&s));
        if let Ok(s) = s {
            prop_assert!(points <= limits::MAX_SAMPLES);
            let options = DormandPrinceOptions {
                max_steps: budget,
                ..Default::default()
            };
            let sec = s.section(&sys, 0.0, State::<2>::new(1.0, 0.0), options);
            prop_assert!(named(&sec));
            if let Ok(sec) = sec {
                prop_assert_eq!(sec.len(), points);
                prop_assert!(sec.states.iter().all(state_finite));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Integrators
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// RK4, the SDE drivers and Dormand–Prince with random steps, spans and budgets: a
    /// named error (a span needing more steps than the budget is refused before the first
    /// step), or finite states ending at the requested time.
    #[test]
    fn integrators(
        t0 in value(), (span, step) in span_and_step(),
        budget in prop_oneof![Just(0usize), 1usize..8000],
        x in prop_oneof![3 => -2.0..2.0f64, 1 => value()],
        rtol in prop_oneof![1e-9..1e-3f64, value()],
        atol in prop_oneof![Just(1e-12), value()],
        h0 in prop_oneof![Just(None), value().prop_map(Some)],
    ) {
        let sys = LinearOscillator::free(0.2, 4.0);
        let t1 = t0 + span;
        let x0 = State::<2>::new(x, 0.0);
        let finite_start = x.is_finite() && x.abs() < 1e100;
        let rk4 = Rk4::new(step).and_then(|r| r.max_steps(budget));
        prop_assert!(named(&rk4));
        if let Ok(rk4) = rk4 {
            let path = rk4.solve(&sys, t0, x0, t1);
            prop_assert!(named(&path));
            if let Ok(path) = path {
                prop_assert_eq!(*path.t.last().unwrap(), t1);
                prop_assert!(path.len() <= budget + 1);
                if finite_start {
                    prop_assert!(path.x.iter().all(state_finite));
                }
            }
            let grid = rk4.solve_to_grid(&sys, x0, &[t0, t1]);
            prop_assert!(named(&grid));
        }
        let sde = SdeSolver::new(Sra1, step).and_then(|s| s.max_steps(budget));
        prop_assert!(named(&sde));
        if let Ok(sde) = sde {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let path = sde.solve(&NOISY, t0, x0, t1, &mut rng);
            prop_assert!(named(&path));
            if let Ok(path) = path {
                prop_assert_eq!(*path.t.last().unwrap(), t1);
                prop_assert!(path.x.iter().all(state_finite));
            }
            prop_assert!(named(&sde.solve_to_grid(&NOISY, x0, &[t0, t1], &mut rng)));
        }
        let options = Tolerances::new(rtol, atol).map(|tol| {
            let mut o = DormandPrinceOptions::new(tol);
            o.initial_step = h0;
            o.max_steps = budget;
            o
        });
        prop_assert!(named(&options));
        if let Ok(o) = options {
            let dp = DormandPrince::new(&sys, t0, x0, t1, o).and_then(|dp| dp.solve());
            prop_assert!(named(&dp));
            if let Ok(path) = dp {
                prop_assert_eq!(*path.t.last().unwrap(), t1);
                prop_assert!(path.x.iter().all(state_finite));
            }
        }
    }

    /// Stored Brownian paths and increments: too many steps are refused before anything is
    /// drawn, normals of the wrong number are an error, not a silent zero increment.
    #[test]
    fn brownian_paths_and_increments(
        t0 in value(), h in value(), steps in size(), factor in size(),
        normals in values(6), i10 in any::<bool>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let p = BrownianPath::<1>::sample(t0, h, steps, &mut rng);
        prop_assert!(named(&p));
        if let Ok(p) = p {
            prop_assert!(steps <= limits::MAX_SAMPLES);
            let coarse = p.coarse(factor);
            prop_assert!(named(&coarse));
            let run = solve_on_path(&Sra1, &NOISY, State::<2>::new(1.0, 0.0), &p, factor);
            prop_assert!(named(&run));
        }
        let inc = Increment::<2>::from_standard(0.01, i10, &normals);
        prop_assert!(named(&inc));
        prop_assert_eq!(inc.is_ok(), normals.len() == Increment::<2>::normals_per_step(i10));
    }
}

/// The hang of the issue: a horizon of 1e300 at a step of 1e-6 returns at once, as an
/// error naming the budget.
#[test]
fn a_horizon_beyond_the_budget_returns_at_once() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x0 = State::<2>::new(1.0, 0.0);
    let sra1 = SdeSolver::new(Sra1, 1e-6).unwrap();
    assert!(matches!(
        sra1.solve(&NOISY, 0.0, x0, 1e300, &mut rng),
        Err(Error::Run(RunError::TooManySteps {
            max_steps: limits::DEFAULT_MAX_STEPS,
            ..
        }))
    ));
    let rk4 = Rk4::new(1e-6).unwrap();
    assert!(matches!(
        rk4.solve_to_grid(&NOISY, x0, &[0.0, 1e300]),
        Err(Error::Run(RunError::TooManySteps { .. }))
    ));
    assert!(matches!(
        BrownianPath::<1>::sample(0.0, 1e-300, usize::MAX / 64, &mut rng),
        Err(Error::Config(ConfigError::TooLarge { name: "steps", .. }))
    ));
    let b = Benettin::new(1e-6, 1.0, 1e12).unwrap();
    assert!(b.estimate(&NOISY, 0.0, x0).is_err());
}

// ---------------------------------------------------------------------------------------
// Path integration
// ---------------------------------------------------------------------------------------

/// `WenYang` with constant stiffness, no backlash, constant load and white noise.
fn pi_system(
    c: f64,
    k: f64,
    r: f64,
) -> Result<geardyn::system::LoadNoise<WenYang<ConstantStiffness, Constant>>> {
    Ok(WenYang::new(
        ConstantStiffness::new(k)?,
        ViscousDamping::new(c)?,
        Backlash::new(0.0)?,
        Constant::new(0.0)?,
    )
    .with_noise(WhiteNoise::from_intensity(r)?))
}

proptest! {
    #![proptest_config(common::prop_config(128))]

    /// Path-integration grids, normals, options and small runs: a named error, or finite
    /// densities of unit mass. An asymmetric covariance is refused, not symmetrised.
    #[test]
    fn path_integration(
        x in (value(), value()), nx in size(),
        v in (value(), value()), nv in size(),
        mean in (value(), value()),
        cov in (value(), value(), value(), value()),
        substeps in size(),
        width in value(), ratio in value(), loss in value(),
        budget in prop_oneof![Just(0usize), 1usize..50],
        steps in prop_oneof![0u64..5, Just(u64::MAX)],
        dt in prop_oneof![3 => 0.05..0.5f64, 1 => value()],
        gauss_step in value(),
    ) {
        let g = PhaseGrid::new(x, nx, v, nv);
        prop_assert!(named(&g));
        if let Ok(g) = g {
            prop_assert!(g.dx() > 0.0 && g.dv() > 0.0 && g.dx().is_finite() && g.dv().is_finite());
            prop_assert!(g.len() <= limits::MAX_GRID_NODES);
        }
        let normal = BivariateNormal::new(
            State::<2>::new(mean.0, mean.1),
            Matrix2::new(cov.0, cov.1, cov.2, cov.3),
        );
        prop_assert!(named(&normal));
        if let Ok(n) = &normal {
            let scale = cov.0.abs().sqrt() * cov.3.abs().sqrt();
            prop_assert!((cov.1 - cov.2).abs() <= 1e-12 * scale);
            prop_assert!(n.density(mean.0, mean.1).is_finite());
        }
        let options = PiOptions::new()
            .substeps(substeps)
            .and_then(|o| o.width(width))
            .and_then(|o| o.min_sigma_ratio(ratio))
            .and_then(|o| o.max_mass_loss(loss))
            .and_then(|o| o.max_steps(budget));
        prop_assert!(named(&options));
        // a small run with whatever options were valid (and few sub-steps, to stay short)
        let options = match options {
            Ok(o) if substeps <= 8 => o,
            _ => PiOptions::new().max_steps(4).unwrap(),
        };
        let sys = pi_system(0.5, 1.0, 1.0).unwrap();
        let grid = PhaseGrid::new((-5.0, 5.0), 24, (-5.0, 5.0), 24).unwrap();
        let pi = PathIntegration::new(&sys, grid, 0.0, dt, Timing::Autonomous, options);
        prop_assert!(named(&pi));
        if let Ok(pi) = pi {
            let start = normal
                .ok()
                .and_then(|n| Density::from_normal(grid, &n).ok())
                .unwrap_or_else(|| {
                    let n = BivariateNormal::new(State::<2>::zeros(), Matrix2::identity()).unwrap();
                    Density::from_normal(grid, &n).unwrap()
                });
            let mut st = pi.start(start).unwrap();
            let rep = pi.advance(&mut st, steps);
            prop_assert!(named(&rep));
            prop_assert!(all_finite(st.density().values()));
            prop_assert!((st.density().mass() - 1.0).abs() < 1e-9);
        }
        let gauss = Gaussian::new(gauss_step).and_then(|g| g.max_steps(2000));
        prop_assert!(named(&gauss));
        if let Ok(gauss) = gauss {
            let sol = gauss.solve(&sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &[1.0, 2.0]);
            prop_assert!(named(&sol));
            if let Ok(sol) = sol {
                prop_assert!(sol.points().iter().all(|p| p.var_x().is_finite() && p.var_v().is_finite()));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Parts and excitations
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Mesh parts and excitation signals: a named error, or finite values at finite times;
    /// a realisation that would need more samples than the limit is refused before any is
    /// drawn.
    #[test]
    fn parts_and_excitations(
        a in value(), b in value(), c in value(), d in value(),
        t in -100.0..100.0f64,
        harmonics in proptest::collection::vec((value(), 1u32..5), 0..3),
        interval in value(), duration in value(),
        linear in any::<bool>(),
    ) {
        let k = ConstantStiffness::new(a);
        prop_assert!(named(&k));
        if let Ok(k) = k {
            prop_assert_eq!(k.stiffness(t), a);
            prop_assert!(k.next_switch(t).is_none());
        }
        let sq = SquareWave::new(a, b, c, d);
        prop_assert!(named(&sq));
        if let Ok(sq) = sq {
            prop_assert!(sq.stiffness(t).is_finite());
            if let Some(s) = sq.next_switch(t) {
                prop_assert!(s > t);
            }
        }
        let hs: Result<Vec<Harmonic>> = if c.is_finite() && c > 0.0 {
            harmonics.iter().map(|&(amp, m)| Harmonic::new(amp, m as f64 * std::f64::consts::TAU / c, b)).collect()
        } else {
            Ok(Vec::new())
        };
        prop_assert!(named(&hs));
        if let Ok(hs) = hs {
            let f = FourierStiffness::new(a, c, &hs);
            prop_assert!(named(&f));
            if let Ok(f) = f {
                prop_assert!(f.stiffness(t).is_finite());
            }
            let load = FourierSeries::cosine(a, &hs);
            prop_assert!(named(&load));
        }
        for r in [Backlash::new(a).map(|_| ()), ViscousDamping::new(a).map(|_| ()), Constant::new(a).map(|_| ())] {
            prop_assert!(named(&r));
        }
        let noise = WhiteNoise::from_intensity(b.abs());
        prop_assert!(named(&noise));
        if let Ok(noise) = noise {
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let hold = if linear { Hold::Linear } else { Hold::ZeroOrder };
            let s = SampledNoise::generate(noise, interval, duration, hold, &mut rng);
            prop_assert!(named(&s));
            if let Ok(s) = s {
                prop_assert!(s.samples().len() <= limits::MAX_SAMPLES);
                prop_assert!(all_finite(s.samples()));
            }
        }
    }
}

/// The inputs that were silently accepted: zero or subnormal spacings, infinite widths, a
/// subnormal bandwidth, an inexact "all samples equal" check, negative density values, an
/// asymmetric covariance, too few normals.
#[test]
fn silent_nonsense_is_a_named_error() {
    let spacing = |r: Result<()>| {
        matches!(
            r,
            Err(Error::Config(ConfigError::OutOfRange {
                name: "spacing",
                ..
            }))
        )
    };
    assert!(spacing(Histogram::new(0.0, 5e-324, 2).map(|_| ())));
    assert!(spacing(UniformGrid::new(0.0, 5e-324, 3).map(|_| ())));
    assert!(spacing(
        PhaseGrid::new((0.0, 5e-324), 4, (0.0, 5e-324), 4).map(|_| ())
    ));
    assert!(spacing(
        Histogram::new(1.0, 1.0 + 4.0 * f64::EPSILON, 16).map(|_| ())
    ));
    assert!(matches!(
        Histogram::new(-1e308, 1e308, 3),
        Err(Error::Config(ConfigError::NotFinite {
            name: "high - low",
            ..
        }))
    ));
    assert!(matches!(
        Kde1d::new(&[0.0], Bandwidth::Fixed(5e-324)),
        Err(Error::Config(ConfigError::OutOfRange {
            name: "bandwidth",
            ..
        }))
    ));
    let k = Kde1d::new(&[0.0, 0.5], Bandwidth::Fixed(f64::MIN_POSITIVE)).unwrap();
    assert!(k.density(0.0).is_finite() && k.density(0.0) > 0.0);
    for rule in [Bandwidth::Scott, Bandwidth::Silverman] {
        assert!(matches!(
            Kde1d::new(&[0.1; 3], rule),
            Err(Error::Config(ConfigError::NotPositive {
                name: "bandwidth",
                ..
            }))
        ));
    }
    for rule in [Bandwidth2d::Scott, Bandwidth2d::Robust] {
        assert!(matches!(
            Kde2d::new(&[(0.1, 1.0), (0.1, 2.0), (0.1, 3.0)], rule),
            Err(Error::Config(ConfigError::NotPositive {
                name: "bandwidth_x",
                ..
            }))
        ));
    }
    let grid = UniformGrid::new(0.0, 1.0, 3).unwrap();
    assert!(matches!(
        Density1d::new(grid, vec![0.5, -0.1, 0.5]),
        Err(Error::Config(ConfigError::Negative { name: "values", .. }))
    ));
    assert_eq!(
        BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.9, -0.9, 1.0)),
        Err(Error::Config(ConfigError::NotSymmetric {
            name: "cov",
            upper: 0.9,
            lower: -0.9
        }))
    );
    // rounding-level asymmetry passes and is averaged
    assert!(BivariateNormal::new(
        State::<2>::zeros(),
        Matrix2::new(1.0, 0.5, 0.5 + 1e-16, 1.0)
    )
    .is_ok());
    assert_eq!(
        Increment::<1>::from_standard(1e-3, true, &[0.5]),
        Err(Error::Config(ConfigError::LengthMismatch {
            name: "normals",
            got: 1,
            expected: 2
        }))
    );
    let e = EnsembleConfig::new(1, 0.0, &[1e-6], 1e-5)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "time step 1e-5 is larger than the smallest spacing of t0 and the output times, 1e-6"
    );
}

// ---------------------------------------------------------------------------------------
// The other constructors and sample analysers
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(common::prop_config(128))]

    /// Random parameters, white-noise conventions, diffusion loads, tabulated stiffness,
    /// friction and damping parts, η corrections and their fits, the optimiser, and the
    /// sample analysers: a named error, or finite values from finite, valid input.
    #[test]
    fn remaining_constructors_and_sample_analysers(
        a in value(), b in value(), c in value(), d in value(),
        xs in samples(12), ys in samples(12),
        folds in size(),
        evals in 0usize..300,
        t in -10.0..10.0f64,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        use geardyn::excitation::{DiffusionLoad, RandomParameter};
        for law in [
            RandomParameter::fixed(a),
            RandomParameter::uniform(a, b),
            RandomParameter::truncated_normal(a, b, c, d),
            RandomParameter::log_normal(a, b),
        ] {
            prop_assert!(named(&law));
            if let Ok(law) = law {
                prop_assert!(law.mean().is_finite());
                for _ in 0..4 {
                    prop_assert!(law.sample(&mut rng).is_finite());
                }
            }
        }
        for noise in [
            WhiteNoise::from_intensity(a),
            WhiteNoise::from_held_std(a, b),
            WhiteNoise::from_held_variance(a, b),
            WhiteNoise::from_two_sided_psd(a),
            WhiteNoise::from_g0(a),
            WhiteNoise::from_one_sided_psd_hz(a),
            WhiteNoise::from_diffusion(a),
        ] {
            prop_assert!(named(&noise));
            if let Ok(n) = noise {
                prop_assert!(n.intensity().is_finite() && n.intensity() >= 0.0);
                prop_assert!(n.diffusion().is_finite());
            }
        }
        prop_assert!(named(&DiffusionLoad::new(a, b, c, d)));
        // a tabulated stiffness from the samples as values on equal nodes
        let nodes: Vec<f64> = (0..xs.len()).map(|i| i as f64 * 0.1).collect();
        let k = geardyn::mesh::TabulatedStiffness::new(
            a.abs().max(0.1 * xs.len() as f64 + 0.05),
            &nodes,
            &xs,
            geardyn::mesh::Interpolation::Linear,
        );
        prop_assert!(named(&k));
        if let Ok(k) = k {
            prop_assert!(k.stiffness(t).is_finite() && k.stiffness(t) > 0.0);
        }
        prop_assert!(named(&SquareWave::from_contact_ratio(a, b, c, d)));
        let factors = geardyn::mesh::FrictionFactors::new(a, b, c);
        prop_assert!(named(&factors));
        if let Ok(f) = factors {
            prop_assert!(named(&geardyn::mesh::Friction::new(d, f, a)));
        }
        prop_assert!(named(&geardyn::mesh::ContactDamping::new(a)));
        // η and its fit, with a short optimiser budget
        use geardyn::pi::{Eta, EtaOptions};
        let eta = Eta::new(a, b, c, d.abs(), 0.5 * d.abs(), 0.0);
        prop_assert!(named(&eta));
        if let Ok(eta) = eta {
            prop_assert!(eta.value(t).is_finite());
        }
        let options = EtaOptions::new(1.0, 0.5, 0.0).unwrap();
        let folded = options.clone().folds(folds);
        prop_assert!(named(&folded));
        let options = folded.unwrap_or_else(|_| options.folds(2).unwrap()).max_evals(evals);
        let times: Vec<f64> = (0..xs.len()).map(|i| i as f64 * 0.05).collect();
        let zeta: Vec<f64> = xs.iter().map(|x| 2.0 * x + 20.0).collect();
        let fit = Eta::fit(&times, &xs, &zeta, &options);
        prop_assert!(named(&fit));
        if let Ok(fit) = fit {
            prop_assert!(fit.eta.value(0.3).is_finite());
            prop_assert!(fit.training_error.is_finite());
        }
        // sample analysers: finite answers from finite samples
        use geardyn::analysis::{
            center_distance, fraction_above, interval_probability, ks_two_sample, quantile,
            relative_average_error, Boxplot, MomentEstimate,
        };
        let finite = !xs.is_empty() && xs.iter().all(|x| x.is_finite());
        let q = quantile(&xs, c);
        prop_assert!(named(&q));
        if let Ok(q) = q {
            prop_assert!(q.is_finite());
        }
        for p in [fraction_above(&xs, a), interval_probability(&xs, a, b)] {
            prop_assert!(named(&p));
            if let Ok(p) = p {
                prop_assert!((0.0..=1.0).contains(&p.fraction()));
            }
        }
        let bp = Boxplot::from_samples(&xs);
        prop_assert!(named(&bp));
        prop_assert_eq!(bp.is_ok(), finite);
        let ks = ks_two_sample(&xs, &ys);
        prop_assert!(named(&ks));
        if let Ok(ks) = ks {
            prop_assert!((0.0..=1.0).contains(&ks));
        }
        prop_assert!(named(&relative_average_error(&xs, &ys)));
        prop_assert!(named(&center_distance(&xs, &ys)));
        let me = MomentEstimate::from_samples(&xs);
        prop_assert!(named(&me));
        if let Ok(me) = me {
            if xs.iter().all(|x| x.abs() < 1e150) {
                prop_assert!(me.mean().is_finite() && me.variance().is_finite());
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Comparison tables and the Chapter 2 unit readings
// ---------------------------------------------------------------------------------------

fn tolerance() -> impl Strategy<Value = geardyn::studies::Tolerance> {
    use geardyn::studies::Tolerance;
    prop_oneof![
        value().prop_map(Tolerance::Relative),
        value().prop_map(Tolerance::Absolute),
        value().prop_map(Tolerance::StandardErrors),
        value().prop_map(Tolerance::Factor),
        (value(), value()).prop_map(|(low, high)| Tolerance::Contains { low, high }),
        "[ -~\n,\"]{0,12}".prop_map(Tolerance::Report),
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// A row with a bad band (negative, NaN, a factor below 1, a range upside down, a
    /// report without a reason) is a named error; a good one is written to CSV and read
    /// back bit for bit, its `within` agrees with its residual, and labels that do not
    /// parse are named errors.
    #[test]
    fn comparison_rows(
        tol in tolerance(),
        thesis in value(),
        ours in value(),
        se in value(),
        label in "[ -~]{0,16}",
    ) {
        use geardyn::studies::{Comparison, Tolerance};
        let mut table = Comparison::new();
        let pushed = table.push("item, with \"quotes\"", thesis, ours, se, tol.clone()).map(|_| ());
        prop_assert!(named(&pushed));
        if pushed.is_ok() {
            let back = Comparison::from_csv(&table.to_csv());
            prop_assert!(back.is_ok(), "{:?}", back);
            prop_assert_eq!(back.unwrap(), table.clone());
            let row = &table.rows()[0];
            if let (Some(within), Some(r)) = (row.within(), row.residual()) {
                if (r.abs() - 1.0).abs() > 1e-9 && !matches!(tol, Tolerance::Factor(_)) {
                    prop_assert_eq!(within, r.abs() <= 1.0, "{:?} r = {}", tol, r);
                }
            }
            prop_assert_eq!(row.within().is_none(), matches!(tol, Tolerance::Report(_)));
        }
        let parsed = Tolerance::parse(&label);
        prop_assert!(named(&parsed));
    }

    /// Every unit reading scales a printed load and the stiffness by a fixed positive
    /// factor, and the presets built in it are valid or a named error, never a panic.
    #[test]
    fn chapter2_unit_readings(printed in value(), zeta in value(), which in 0usize..3) {
        use geardyn_thesis::values::{self, Chapter2Values, UnitReading};
        let units = [UnitReading::Si, UnitReading::Millimetre, UnitReading::MillimetreNewton][which];
        let v = Chapter2Values { units, ..Chapter2Values::IDENTIFIED };
        prop_assert!(units.load_scale() > 0.0 && units.stiffness_scale() > 0.0);
        let scaled = v.load(printed);
        prop_assert!(scaled.to_bits() == (units.load_scale() * printed).to_bits());
        let v = v.with_damping_ratio(zeta);
        prop_assert!(named(&values::chapter2_with(&v, 0.04).map(|_| ())));
        prop_assert!(named(&values::chapter2_diffusion_with(&v, 0.04).map(|_| ())));
        prop_assert!(named(&values::chapter2_noise_with(&v).map(|_| ())));
    }
}
