//! The Monte Carlo engine: bit-identical results for any threads, batch size and shard
//! split; agreement with exact moments; non-finite paths; configuration errors.

mod common;

use geardyn::ensemble::{
    path_rng, Ensemble, EnsembleConfig, EnsembleStats, NonFinitePolicy, SavePaths,
};
use geardyn::integrate::sde::{EulerMaruyama, SdeSolver, Sra1};
use geardyn::nalgebra::SMatrix;
use geardyn::presets;
use geardyn::system::{NoiseKind, State, StochasticSystem, System};
use geardyn::Error;
use geardyn::{ConfigError, MergeError, RunError};
use proptest::prelude::*;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use geardyn::testing::CorrelatedBrownian as Brownian;
use geardyn::testing::{DriftedBrownian, OrnsteinUhlenbeck, SIEGMUND_BETA};

fn ref1_stats(config: EnsembleConfig) -> EnsembleStats {
    let sys = presets::ref1().unwrap();
    let stats = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .observable("energy", |_t, x: &State<2>| 0.5 * x[1] * x[1])
        .run()
        .unwrap()
        .into_stats();
    stats
}

fn ref1_config(paths: u64) -> EnsembleConfig {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 2.0e-3).collect();
    EnsembleConfig::new(paths, 0.0, &grid, 1.0e-5)
        .unwrap()
        .seed(42)
        .histogram(0, 0.0, 2.0e-4, 20)
        .unwrap()
        .histogram_2d((0, 0.0, 2.0e-4, 8), (1, -3.0, 3.0, 8))
        .unwrap()
}

fn assert_bit_identical(a: &EnsembleStats, b: &EnsembleStats) {
    assert_eq!(a, b);
    for k in 0..a.names().len() {
        for t in 0..a.grid().len() {
            let (x, y) = (a.moments(k, t), b.moments(k, t));
            assert_eq!(x.mean().to_bits(), y.mean().to_bits());
            assert_eq!(x.variance().to_bits(), y.variance().to_bits());
            for j in 0..a.names().len() {
                assert_eq!(
                    a.covariance(k, j, t).to_bits(),
                    b.covariance(k, j, t).to_bits()
                );
            }
        }
    }
}

#[test]
fn results_do_not_depend_on_threads_or_batch_size() {
    let reference = ref1_stats(ref1_config(150).threads(1).unwrap().batch_size(64).unwrap());
    for (threads, batch) in [(2, 64), (8, 64), (2, 1), (2, 7), (1, 256), (8, 13)] {
        let other = ref1_stats(
            ref1_config(150)
                .threads(threads)
                .unwrap()
                .batch_size(batch)
                .unwrap(),
        );
        assert_bit_identical(&reference, &other);
    }
}

#[test]
fn shards_merge_to_the_single_run() {
    let whole = ref1_stats(ref1_config(150));
    for split in [1, 64, 77, 149] {
        let mut a = ref1_stats(ref1_config(150).shard(0, split).unwrap());
        let b = ref1_stats(
            ref1_config(150)
                .shard(split, 150)
                .unwrap()
                .batch_size(5)
                .unwrap(),
        );
        a.merge(&b).unwrap();
        assert_bit_identical(&whole, &a);
        assert_eq!(a.ranges(), &[(0, 150)]);
        // a shard merged twice, or with itself, is refused and changes nothing
        let before = a.clone();
        assert!(matches!(
            a.merge(&b),
            Err(Error::Merge(MergeError::RangesOverlap { .. }))
        ));
        assert!(matches!(
            a.merge(&before),
            Err(Error::Merge(MergeError::RangesOverlap { .. }))
        ));
        assert_eq!(a, before);
    }
    let other_seed = ref1_stats(ref1_config(10).seed(43).shard(150, 160).unwrap());
    let mut w = whole.clone();
    assert_eq!(
        w.merge(&other_seed),
        Err(Error::Merge(MergeError::ShardMismatch { what: "seed" }))
    );
}

/// Shards that differ only in what the statistics do not list — start time, step, scheme,
/// system, initial state, tag — are refused by name; the same run with disjoint ranges
/// merges.
#[test]
fn shards_of_different_runs_are_refused_by_their_fingerprint() {
    let grid = [2.0e-3, 4.0e-3];
    let config = |t0: f64, step: f64| {
        EnsembleConfig::new(20, t0, &grid, step)
            .unwrap()
            .seed(4)
            .shard(10, 20)
            .unwrap()
    };
    let base = presets::ref1().unwrap();
    let run = |sys: &geardyn::system::LoadNoise<geardyn::system::WenYang<_, _>>,
               config: EnsembleConfig,
               x0: f64| {
        Ensemble::new(sys, Sra1, config)
            .initial_state(State::<2>::new(x0, 0.0))
            .run()
            .unwrap()
            .into_stats()
    };
    let first = run(
        &base,
        EnsembleConfig::new(20, 0.0, &grid, 1.0e-5)
            .unwrap()
            .seed(4)
            .shard(0, 10)
            .unwrap(),
        0.0,
    );
    // the same run, the other half: merges
    let mut merged = first.clone();
    merged.merge(&run(&base, config(0.0, 1.0e-5), 0.0)).unwrap();
    assert_eq!(merged.paths(), 20);
    let other_system = presets::ref1()
        .unwrap()
        .with_noise(geardyn::excitation::WhiteNoise::from_intensity(1.0).unwrap());
    let em = Ensemble::new(&base, EulerMaruyama, config(0.0, 1.0e-5))
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    let tagged = run(&base, config(0.0, 1.0e-5).tag("model v2"), 0.0);
    let cases = [
        (run(&base, config(1.0e-5, 1.0e-5), 0.0), "t0"),
        (run(&base, config(0.0, 5.0e-6), 0.0), "step"),
        (em, "scheme"),
        (run(&other_system, config(0.0, 1.0e-5), 0.0), "system"),
        (run(&base, config(0.0, 1.0e-5), 1.0e-6), "initial state"),
        (tagged, "tag"),
    ];
    for (other, what) in cases {
        let mut a = first.clone();
        assert_eq!(
            a.merge(&other),
            Err(Error::Merge(MergeError::ShardMismatch { what })),
            "{what}"
        );
        assert_eq!(a, first, "{what}: a refused merge changes nothing");
    }
}

/// Pins the per-path streams and the statistics of a small run: a change of generator,
/// stream layout or normal-drawing order shows here.
#[test]
fn golden_values() {
    let mut rng = path_rng(1, 0);
    let a = rng.next_u64();
    let mut rng = path_rng(1, 5);
    let z: f64 = StandardNormal.sample(&mut rng);
    let stats = ref1_stats(ref1_config(16));
    let m = stats.moments(0, 4);
    println!(
        "{a:#x} {:#x} {:#x} {:#x}",
        z.to_bits(),
        m.mean().to_bits(),
        m.std().to_bits()
    );
    assert_eq!(a, GOLDEN_U64);
    assert_eq!(z.to_bits(), GOLDEN_NORMAL);
    assert_eq!(m.mean().to_bits(), GOLDEN_MEAN);
    assert_eq!(m.std().to_bits(), GOLDEN_STD);
}

const GOLDEN_U64: u64 = 0x67094cea8ca40db1;
const GOLDEN_NORMAL: u64 = 0xbfd0169bd6098532;
const GOLDEN_MEAN: u64 = 0x3f2073fa18d81b06;
const GOLDEN_STD: u64 = 0x3ef9fe90ed7f8245;

#[test]
fn an_ensemble_path_is_the_single_path_run_with_its_stream() {
    single_path_agreement(Sra1);
    single_path_agreement(EulerMaruyama);
    single_path_agreement(geardyn::integrate::sde::StochasticHeun);
}

fn single_path_agreement<Sch: geardyn::integrate::sde::SdeScheme + Send + Sync>(scheme: Sch) {
    let sys = presets::ref1().unwrap();
    let grid = [1.0e-3, 2.5e-3, 4.0e-3];
    let config = EnsembleConfig::new(20, 0.0, &grid, 1.0e-5)
        .unwrap()
        .seed(9)
        .save(SavePaths::Indices(vec![3, 17]));
    let result = Ensemble::new(&sys, scheme, config).run().unwrap();
    assert_eq!(result.saved().len(), 2);
    for saved in result.saved() {
        let mut rng = path_rng(9, saved.index);
        let full_grid = [0.0, grid[0], grid[1], grid[2]];
        let single = SdeSolver::new(scheme, 1.0e-5)
            .unwrap()
            .solve_to_grid(&sys, State::<2>::zeros(), &full_grid, &mut rng)
            .unwrap();
        assert_eq!(saved.states.len(), grid.len(), "path {}", saved.index);
        assert_eq!(single.len(), full_grid.len());
        assert_eq!(saved.states[..], single[1..], "path {}", saved.index);
    }
    let indices: Vec<u64> = result.saved().iter().map(|p| p.index).collect();
    assert_eq!(indices, vec![3, 17]);
    let first = Ensemble::new(
        &sys,
        Sra1,
        EnsembleConfig::new(20, 0.0, &grid, 1.0e-5)
            .unwrap()
            .save(SavePaths::First(4)),
    )
    .run()
    .unwrap();
    let idx: Vec<u64> = first.saved().iter().map(|p| p.index).collect();
    assert_eq!(idx, vec![0, 1, 2, 3]);
}

/// Mean, variance and covariance of a Brownian system with a random start against the
/// exact values, each within 4 standard errors (20 000 paths, fixed seed).
#[test]
fn moments_and_covariance_match_the_exact_values() {
    let (lambda, sigma, m0, s0) = (0.7, 0.9, 1.5, 0.4);
    let sys = Brownian { lambda, sigma };
    let grid = [0.25, 0.5, 1.0];
    let n = 20_000u64;
    let config = EnsembleConfig::new(n, 0.0, &grid, 0.05)
        .unwrap()
        .seed(3)
        .histogram(1, -6.0, 6.0, 48)
        .unwrap();
    let stats = Ensemble::new(&sys, EulerMaruyama, config)
        .initial_sampler(move |rng| {
            let z: f64 = StandardNormal.sample(rng);
            State::<2>::new(m0 + s0 * z, 0.0)
        })
        .run()
        .unwrap()
        .into_stats();
    for (i, &t) in grid.iter().enumerate() {
        let v1 = s0 * s0 + sigma * sigma * t;
        let v2 = 2.0 * sigma * sigma * t;
        let cov = sigma * sigma * t;
        let m = stats.moments(0, i);
        let se_mean = (v1 / n as f64).sqrt();
        assert!(
            (m.mean() - (m0 + lambda * t)).abs() < 4.0 * se_mean,
            "mean at {t}"
        );
        // SE of a normal sample variance: v sqrt(2/(n-1))
        assert!(
            (m.variance() - v1).abs() < 4.0 * v1 * (2.0 / n as f64).sqrt(),
            "var at {t}"
        );
        let c = stats.covariance(0, 1, i);
        let se_cov = ((v1 * v2 + cov * cov) / n as f64).sqrt();
        assert!((c - cov).abs() < 4.0 * se_cov, "cov {c} vs {cov} at {t}");
        // the histogram of x2 against the normal density: every bin within 4.5 SE
        let h = stats.histogram(0, i);
        assert_eq!(h.total(), n);
        let w = h.width();
        for (center, &count) in h.centers().iter().zip(h.counts()) {
            let p = (-(center * center) / (2.0 * v2)).exp()
                / (2.0 * std::f64::consts::PI * v2).sqrt()
                * w;
            let expected = p * n as f64;
            assert!(
                ((count as f64) - expected).abs() < 4.5 * expected.sqrt().max(1.0),
                "bin {center}: {count} vs {expected}"
            );
        }
    }
}

#[test]
fn non_finite_paths_stop_the_run_or_are_excluded() {
    let sys = geardyn::testing::BlowUp { s: 1e-3 };
    // paths 5 and 11 start at 2 and blow up near t = 0.5; the rest start at 0.1
    let sampler = |rng: &mut rand_chacha::ChaCha8Rng| {
        let _ = rng.next_u32();
        State::<1>::new(0.1)
    };
    let grid = [0.25, 1.0];
    let config = |policy| {
        EnsembleConfig::new(16, 0.0, &grid, 1.0e-3)
            .unwrap()
            .non_finite(policy)
            .batch_size(4)
            .unwrap()
    };
    let run = |policy| {
        Ensemble::new(&sys, EulerMaruyama, config(policy))
            .initial_sampler(move |rng| {
                let index = rng.get_stream();
                if index == 5 || index == 11 {
                    State::<1>::new(2.0)
                } else {
                    sampler(rng)
                }
            })
            .run()
    };
    match run(NonFinitePolicy::Stop) {
        Err(Error::Run(RunError::NonFinitePath { index, time })) => {
            assert_eq!(index, 5);
            assert!(time > 0.45 && time < 0.55, "{time}");
        }
        other => panic!("expected NonFinitePath, got {other:?}"),
    }
    let stats = run(NonFinitePolicy::Exclude).unwrap().into_stats();
    assert_eq!(stats.excluded(), 2);
    assert_eq!(stats.paths(), 14);
    assert!(stats.moments(0, 1).max() < 0.2);
}

#[test]
fn progress_reports_every_path() {
    let sys = presets::ref1().unwrap();
    let seen = std::sync::Mutex::new(Vec::new());
    let progress = |done: u64, total: u64| seen.lock().unwrap().push((done, total));
    Ensemble::new(
        &sys,
        EulerMaruyama,
        EnsembleConfig::new(50, 0.0, &[1e-3], 1e-5)
            .unwrap()
            .batch_size(8)
            .unwrap(),
    )
    .progress(&progress)
    .run()
    .unwrap();
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.len(), 7);
    assert_eq!(seen.iter().map(|s| s.0).max(), Some(50));
    assert!(seen.iter().all(|s| s.1 == 50));
}

#[test]
fn a_scheme_that_does_not_apply_is_refused_before_running() {
    use geardyn::system::{Calculus, ParametricNoise};
    let noisy = ParametricNoise::new(presets::ref1().unwrap(), 0.1, 0.0, Calculus::Ito).unwrap();
    let r = Ensemble::new(
        &noisy,
        Sra1,
        EnsembleConfig::new(4, 0.0, &[1e-3], 1e-5).unwrap(),
    )
    .run();
    assert!(
        matches!(
            r,
            Err(Error::Config(ConfigError::SchemeNotApplicable { .. }))
        ),
        "{r:?}"
    );
    let sys = presets::ref1().unwrap();
    let bad_histogram = EnsembleConfig::new(4, 0.0, &[1e-3], 1e-5)
        .unwrap()
        .histogram(7, 0.0, 1.0, 4)
        .unwrap();
    let r = Ensemble::new(&sys, Sra1, bad_histogram).run();
    assert_eq!(
        r.unwrap_err(),
        Error::Config(ConfigError::IndexOutOfRange {
            name: "histogram observable",
            index: 7,
            len: 3
        })
    );
}

#[test]
fn bad_configuration_is_a_named_error() {
    assert!(matches!(
        EnsembleConfig::new(0, 0.0, &[1.0], 0.1),
        Err(Error::Config(ConfigError::TooFew { name: "paths", .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[], 0.1),
        Err(Error::Config(ConfigError::TooFew { name: "grid", .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.5, &[0.2, 1.0], 0.1),
        Err(Error::Config(ConfigError::TimeOutOfRange { .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[1.0, 0.5], 0.1),
        Err(Error::Config(ConfigError::NotIncreasing {
            name: "grid",
            index: 1,
            ..
        }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[1.0], 0.0),
        Err(Error::Config(ConfigError::NotPositive { name: "step", .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[1.0], f64::NAN),
        Err(Error::Config(ConfigError::NotFinite { name: "step", .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[0.1, 0.15], 0.1),
        Err(Error::Config(ConfigError::StepLargerThanHorizon { .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, f64::INFINITY, &[1.0], 0.1),
        Err(Error::Config(ConfigError::NotFinite { name: "t0", .. }))
    ));
    assert!(matches!(
        EnsembleConfig::new(1, 0.0, &[f64::NAN], 0.1),
        Err(Error::Config(ConfigError::NotFinite { name: "grid", .. }))
    ));
    let ok = EnsembleConfig::new(10, 0.0, &[1.0], 0.1).unwrap();
    assert!(matches!(
        ok.clone().batch_size(0),
        Err(Error::Config(ConfigError::TooFew {
            name: "batch_size",
            ..
        }))
    ));
    assert!(matches!(
        ok.clone().threads(0),
        Err(Error::Config(ConfigError::TooFew {
            name: "threads",
            ..
        }))
    ));
    assert!(matches!(
        ok.clone().shard(5, 5),
        Err(Error::Config(ConfigError::EmptyInterval { .. }))
    ));
    assert!(ok.clone().histogram(0, 1.0, 0.0, 3).is_err());
    assert!(ok.histogram(0, 0.0, 1.0, 0).is_err());
}

/// A family whose builder fails for some paths: the run reports the error of the lowest
/// failing path, the same for 1 and 2 threads.
#[test]
fn a_family_error_does_not_depend_on_the_threads() {
    use geardyn::excitation::Constant;
    use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
    use geardyn::system::{Family, WenYang};
    let family = Family::new(|rng: &mut dyn rand::Rng| {
        let u: f64 = rand::RngExt::random(rng);
        // about one path in twenty fails, with its own value in the error
        let k = if u < 0.05 { -u } else { 100.0 };
        Ok(WenYang::new(
            SquareWave::new(k, k, 1.0, 0.5)?,
            ViscousDamping::new(8.0)?,
            Backlash::new(0.0)?,
            Constant::new(1.0)?,
        ))
    });
    let run = |threads| {
        let config = EnsembleConfig::new(400, 0.0, &[0.5], 0.01)
            .unwrap()
            .seed(3)
            .threads(threads)
            .unwrap();
        Ensemble::family(&family, Sra1, config).run().unwrap_err()
    };
    let one = run(1);
    assert!(format!("{one:?}").contains("double"), "{one:?}");
    for _ in 0..5 {
        assert_eq!(format!("{:?}", run(2)), format!("{one:?}"));
    }
}

/// A value that is usually ordinary and sometimes NaN, ±∞, zero, negative or huge.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.0..1.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => -1.0..0.0f64,
        1 => Just(1e300),
    ]
}

/// What `EnsembleConfig::new` must return, from its documented rules (the negated
/// comparisons are NaN-safe, as in the library).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn expected_config_error(paths: u64, t0: f64, g: &[f64], step: f64) -> Option<Error> {
    if paths == 0 {
        return Some(Error::Config(ConfigError::TooFew {
            name: "paths",
            value: 0,
            min: 1,
        }));
    }
    if !t0.is_finite() {
        return Some(Error::Config(ConfigError::NotFinite {
            name: "t0",
            value: t0,
        }));
    }
    if g.is_empty() {
        return Some(Error::Config(ConfigError::TooFew {
            name: "grid",
            value: 0,
            min: 1,
        }));
    }
    if let Some(&v) = g.iter().find(|v| !v.is_finite()) {
        return Some(Error::Config(ConfigError::NotFinite {
            name: "grid",
            value: v,
        }));
    }
    if let Some(i) = (1..g.len()).find(|&i| !(g[i] > g[i - 1])) {
        return Some(Error::Config(ConfigError::NotIncreasing {
            name: "grid",
            index: i,
            value: g[i],
        }));
    }
    if g[0] < t0 {
        return Some(Error::Config(ConfigError::TimeOutOfRange {
            time: g[0],
            start: t0,
            end: g[g.len() - 1],
        }));
    }
    if !step.is_finite() {
        return Some(Error::Config(ConfigError::NotFinite {
            name: "step",
            value: step,
        }));
    }
    if !(step > 0.0) {
        return Some(Error::Config(ConfigError::NotPositive {
            name: "step",
            value: step,
        }));
    }
    let mut spacing = f64::INFINITY;
    if g[0] > t0 {
        spacing = g[0] - t0;
    }
    for w in g.windows(2) {
        spacing = spacing.min(w[1] - w[0]);
    }
    (step > spacing).then_some(Error::Config(ConfigError::StepLargerThanHorizon {
        step,
        horizon: spacing,
        what: "the smallest spacing of t0 and the output times",
    }))
}

proptest! {
    #![proptest_config(common::prop_config(256))]
    /// Mostly valid configurations (increasing grid from `t0`, a step below the spacing)
    /// with one field sometimes corrupted: the result is exactly the documented error, or
    /// a configuration that holds what was given.
    #[test]
    fn config_is_valid_or_the_documented_error(
        paths in prop_oneof![4 => 1u64..1000, 1 => Just(0u64)],
        t0 in value(),
        gaps in proptest::collection::vec(value(), 0..5),
        step_fraction in value(),
        corrupt in 0usize..8,
    ) {
        // t0, then increasing output times at the given gaps (some corrupted)
        let mut g = Vec::new();
        let mut t = t0;
        for &d in &gaps {
            t += d;
            g.push(t);
        }
        if corrupt == 7 && g.len() > 1 {
            g.swap(0, 1);
        }
        let spacing = gaps.iter().copied().fold(f64::INFINITY, f64::min);
        let step = step_fraction * if spacing.is_finite() { spacing } else { 1.0 };
        let got = EnsembleConfig::new(paths, t0, &g, step);
        match (got, expected_config_error(paths, t0, &g, step)) {
            (Err(e), Some(expected)) => prop_assert_eq!(
                format!("{e:?}"), format!("{expected:?}")
            ),
            (Ok(c), None) => {
                prop_assert_eq!(c.paths(), paths);
                prop_assert_eq!(c.range(), (0, paths));
                prop_assert_eq!(c.grid(), &g[..]);
                prop_assert_eq!(c.step().to_bits(), step.to_bits());
                prop_assert_eq!(c.t0().to_bits(), t0.to_bits());
            }
            (got, expected) => prop_assert!(false, "{got:?} vs {expected:?}"),
        }
    }
}

/// Random stiffness drawn once per path (`k ~ U(k1, k2)`), constant load `f0`, no noise:
/// the late-time mean deflection is `f0 E[1/k] = f0 ln(k2/k1)/(k2 − k1)`, within 4 SE;
/// the run is bit-identical for 1 and 2 threads.
#[test]
fn a_family_draws_its_parameters_per_path() {
    use geardyn::excitation::{Constant, RandomParameter};
    use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
    use geardyn::system::{Family, WenYang};
    let (k1, k2, f0) = (50.0, 150.0, 2.0);
    let law = RandomParameter::uniform(k1, k2).unwrap();
    let family = Family::new(move |rng: &mut dyn rand::Rng| {
        let k = law.sample(rng);
        Ok(WenYang::new(
            SquareWave::new(k, k, 1.0, 0.5)?,
            ViscousDamping::new(8.0)?,
            Backlash::new(0.0)?,
            Constant::new(f0)?,
        ))
    });
    let run = |threads| {
        let config = EnsembleConfig::new(4000, 0.0, &[5.0], 0.01)
            .unwrap()
            .seed(11)
            .threads(threads)
            .unwrap();
        Ensemble::family(&family, Sra1, config)
            .run()
            .unwrap()
            .into_stats()
    };
    let stats = run(2);
    assert_eq!(stats, run(1));
    let m = stats.moments(0, 0);
    let exact = f0 * (k2 / k1).ln() / (k2 - k1);
    assert!(
        (m.mean() - exact).abs() < 4.0 * m.standard_error(),
        "{} vs {exact} ± {}",
        m.mean(),
        m.standard_error()
    );
    assert!(m.std() > 0.0);
}

/// `dX = dt` without noise from `X(0) ~ U(0, 1)`: `X(t) = X(0) + t` exactly (up to the
/// rounding of the steps, far below the margins used here).
#[derive(Debug)]
struct Drifting;

impl System<1> for Drifting {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut State<1>) {
        out[0] = 1.0;
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for Drifting {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::None
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[0] = 0.0;
    }
}

/// The exceedance counts and first-passage times of a level equal the exact ones, path by
/// path, for `X(t) = X(0) + t`; and they do not depend on threads, batches or shards.
#[test]
fn exceedance_counts_and_first_passage_are_exact() {
    use geardyn::ensemble::{Exceedance, Reduction};
    let grid = [0.25, 0.5, 0.75, 1.0];
    let level = 1.1;
    let x0 = |rng: &mut rand_chacha::ChaCha8Rng| State::<1>::new(rng.random::<f64>());
    let paths = 500u64;
    let run = |config: EnsembleConfig| {
        Ensemble::new(&Drifting, EulerMaruyama, config)
            .initial_sampler(x0)
            .run_with(Exceedance::new(0, level, grid.len()).unwrap())
            .unwrap()
            .1
    };
    let config = EnsembleConfig::new(paths, 0.0, &grid, 1e-3)
        .unwrap()
        .seed(5);
    let whole = run(config.clone());
    // exact: path i starts at its sampler's draw
    let mut above = [0u64; 4];
    let mut first = [0u64; 4];
    let mut never = 0;
    for i in 0..paths {
        let start = x0(&mut path_rng(5, i))[0];
        let mut hit = None;
        for (g, t) in grid.iter().enumerate() {
            assert!((start + t - level).abs() > 1e-9, "an ambiguous draw");
            if start + t > level {
                above[g] += 1;
                hit.get_or_insert(g);
            }
        }
        match hit {
            Some(g) => first[g] += 1,
            None => never += 1,
        }
    }
    assert_eq!(whole.above(), &above);
    assert_eq!(whole.first_passage(), &first);
    assert_eq!(whole.never(), never);
    assert_eq!(whole.paths(), paths);
    assert!(never > 0 && first[1] > 0 && first[3] > 0);
    for (threads, batch) in [(1, 7), (2, 13), (2, 256)] {
        let c = config
            .clone()
            .threads(threads)
            .unwrap()
            .batch_size(batch)
            .unwrap();
        assert_eq!(run(c), whole);
    }
    let mut a = run(config.clone().shard(0, 123).unwrap());
    let b = run(config.clone().shard(123, paths).unwrap());
    a.merge(&b).unwrap();
    assert_eq!(a, whole);
    let other = Exceedance::new(0, 1.2, grid.len()).unwrap();
    assert!(matches!(
        a.clone().merge(&other),
        Err(Error::Merge(MergeError::ShardMismatch { .. }))
    ));
    // a reduction of an observable that does not exist is refused before running
    let bad = Ensemble::new(&Drifting, EulerMaruyama, config)
        .run_with(Exceedance::new(1, level, grid.len()).unwrap());
    assert!(matches!(
        bad,
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}

/// The exceedance fraction of Brownian motion, `P(X(t) > a) = 1 − Φ(a/√t)`, within four
/// standard errors, on `Brownian` (`X2 = σ (W1 + W2)`).
#[test]
fn exceedance_fraction_of_brownian_motion() {
    use geardyn::ensemble::Exceedance;
    let sys = Brownian {
        lambda: 0.0,
        sigma: 1.0,
    };
    let grid = [0.5, 1.0];
    let config = EnsembleConfig::new(4000, 0.0, &grid, 0.01).unwrap().seed(9);
    let (_, ex) = Ensemble::new(&sys, EulerMaruyama, config)
        .run_with(Exceedance::new(1, 1.0, grid.len()).unwrap())
        .unwrap();
    for (g, t) in grid.iter().enumerate() {
        // X2(t) ~ N(0, 2t)
        let p = 0.5 * geardyn::special::erfc(1.0 / (2.0 * (2.0 * t)).sqrt());
        let se = (p * (1.0 - p) / 4000.0).sqrt();
        let got = ex.fraction_above(g);
        assert!((got - p).abs() < 4.0 * se, "t {t}: {got} vs {p} ± {se}");
    }
}

/// The observer is called after every `n`-th batch, never changes the numbers, and a
/// cancellation stops the run with a named error.
#[test]
fn the_observer_sees_progress_and_can_cancel() {
    use geardyn::ensemble::{Control, Every};
    use std::sync::atomic::{AtomicU64, Ordering};
    let config = ref1_config(96).batch_size(8).unwrap().threads(1).unwrap();
    let sys = presets::ref1().unwrap();
    let calls = AtomicU64::new(0);
    let watched = Ensemble::new(&sys, Sra1, config.clone())
        .initial_state(State::<2>::zeros())
        .observable("energy", |_t, x: &State<2>| 0.5 * x[1] * x[1])
        .observer(Every(3), |p| {
            calls.fetch_add(1, Ordering::Relaxed);
            assert_eq!(p.total, 96);
            assert_eq!(p.done % 24, 0);
            Control::Continue
        })
        .run()
        .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 4);
    assert_bit_identical(watched.stats(), &ref1_stats(config.clone()));
    let cancelled = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .observer(Every(1), |p| {
            if p.done >= 40 {
                Control::Cancel
            } else {
                Control::Continue
            }
        })
        .run();
    assert_eq!(
        cancelled,
        Err(Error::Run(RunError::Cancelled { paths_done: 40 }))
    );
}

/// A REF-1-like family: random stiffness and damping, and a mesh period of 1 (40 % of
/// the paths), 1.25 (40 %) or its own value (20 %), so that a batch holds groups of
/// members with equal switching times, interleaved, and members alone.
fn mixed_family() -> impl geardyn::system::SystemFamily<
    System = geardyn::system::LoadNoise<
        geardyn::system::WenYang<geardyn::mesh::SquareWave, geardyn::excitation::Constant>,
    >,
> + Sync {
    use geardyn::excitation::{Constant, RandomParameter, WhiteNoise};
    use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
    use geardyn::system::{Family, LoadInput, WenYang};
    let k = RandomParameter::uniform(80.0, 120.0).unwrap();
    let c = RandomParameter::uniform(0.5, 1.5).unwrap();
    Family::new(move |rng: &mut dyn rand::Rng| {
        let u: f64 = rand::RngExt::random(rng);
        let period = if u < 0.4 {
            1.0
        } else if u < 0.8 {
            1.25
        } else {
            1.0 + u
        };
        let k = k.sample(rng);
        Ok(WenYang::new(
            SquareWave::new(1.2 * k, k, period, 0.6)?,
            ViscousDamping::new(c.sample(rng))?,
            Backlash::new(0.05)?,
            Constant::new(1.0)?,
        )
        .with_noise(WhiteNoise::from_intensity(2.0)?))
    })
}

/// The bits of every moment, covariance and histogram count, and of every saved state.
fn digest(result: &geardyn::ensemble::EnsembleResult<2>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |v: u64| h = (h ^ v).wrapping_mul(0x0000_0100_0000_01b3);
    let s = result.stats();
    for k in 0..s.names().len() {
        for t in 0..s.grid().len() {
            eat(s.moments(k, t).mean().to_bits());
            eat(s.moments(k, t).variance().to_bits());
            for j in 0..s.names().len() {
                eat(s.covariance(k, j, t).to_bits());
            }
        }
    }
    for t in 0..s.grid().len() {
        for &count in s.histogram(0, t).counts() {
            eat(count);
        }
    }
    for path in result.saved() {
        eat(path.index);
        for x in &path.states {
            eat(x[0].to_bits());
            eat(x[1].to_bits());
        }
    }
    h
}

/// A family runs in lockstep batches with the numbers of one path per batch: the same
/// statistics and saved paths for batch sizes 1, 7 and 256 on 1 and 2 threads (pinned to
/// the values of one path per batch), though its members switch at different times.
#[test]
fn a_family_gives_the_same_numbers_for_any_batch_and_threads() {
    let family = mixed_family();
    let run = |batch: usize, threads: usize| {
        let grid: Vec<f64> = (1..=4).map(|i| i as f64 * 0.5).collect();
        let config = EnsembleConfig::new(300, 0.0, &grid, 0.01)
            .unwrap()
            .seed(5)
            .batch_size(batch)
            .unwrap()
            .threads(threads)
            .unwrap()
            .histogram(0, -1.0, 1.0, 16)
            .unwrap()
            .save(SavePaths::Indices(vec![0, 1, 2, 6, 150, 299]));
        Ensemble::family(&family, Sra1, config)
            .initial_sampler(|rng| State::<2>::new(0.0, StandardNormal.sample(rng)))
            .observable("energy", |_t, x: &State<2>| 0.5 * x[1] * x[1])
            .run()
            .unwrap()
    };
    let one = run(1, 1);
    println!("family digest {:#x}", digest(&one));
    assert_eq!(one.saved().len(), 6);
    for (batch, threads) in [(7, 1), (256, 1), (1, 2), (7, 2), (256, 2)] {
        let other = run(batch, threads);
        assert_bit_identical(one.stats(), other.stats());
        assert_eq!(
            digest(&one),
            digest(&other),
            "batch {batch}, threads {threads}"
        );
    }
    assert_eq!(digest(&one), GOLDEN_FAMILY);
}

const GOLDEN_FAMILY: u64 = 0xe901408f6bde60c8;

/// A family whose members are all one fixed system gives the numbers of that system's
/// shared ensemble, bit for bit (the statistics differ only in their fingerprint), for
/// every batch size and a scheme with and without its own lane kernel.
#[test]
fn a_family_of_one_system_matches_the_shared_ensemble() {
    use geardyn::integrate::sde::{SdeScheme, StochasticHeun};
    use geardyn::system::Family;
    fn check<Sch: SdeScheme + Send + Sync>(scheme: Sch) {
        let sys = presets::ref1().unwrap();
        let family = Family::new(|_rng: &mut dyn rand::Rng| presets::ref1());
        for batch in [1, 7, 256] {
            let config = ref1_config(40)
                .batch_size(batch)
                .unwrap()
                .save(SavePaths::First(9));
            let family_run = Ensemble::family(&family, scheme, config.clone())
                .run()
                .unwrap();
            let shared_run = Ensemble::new(&sys, scheme, config).run().unwrap();
            let (a, b) = (family_run.stats(), shared_run.stats());
            assert_ne!(a.fingerprint(), b.fingerprint());
            for k in 0..a.names().len() {
                for t in 0..a.grid().len() {
                    let (x, y) = (a.moments(k, t), b.moments(k, t));
                    assert_eq!(x.mean().to_bits(), y.mean().to_bits());
                    assert_eq!(x.variance().to_bits(), y.variance().to_bits());
                    assert_eq!(a.histogram(0, t), b.histogram(0, t));
                }
            }
            assert_eq!(family_run.saved().len(), 9, "{scheme:?}, batch {batch}");
            for (p, q) in family_run.saved().iter().zip(shared_run.saved()) {
                assert_eq!(p.index, q.index);
                for (x, y) in p.states.iter().zip(&q.states) {
                    assert_eq!(x[0].to_bits(), y[0].to_bits());
                    assert_eq!(x[1].to_bits(), y[1].to_bits());
                }
            }
        }
    }
    check(Sra1);
    check(EulerMaruyama);
    check(StochasticHeun);
}

/// Quantile sketches and summaries: bit-identical for any threads, batch size and split
/// into shards; read by name and time; the sketch's quantiles of δ within `α` of the
/// exact quantiles of the saved paths; requests checked and compared when merging.
#[test]
fn quantile_sketches_are_exact_across_threads_batches_and_shards() {
    use geardyn::ensemble::Summary;
    let config = |paths: u64| {
        ref1_config(paths)
            .quantiles(0, 0.01)
            .unwrap()
            .quantiles(3, 0.001)
            .unwrap()
    };
    let bits = |s: &EnsembleStats| -> Vec<u64> {
        let mut out = Vec::new();
        for q in 0..2 {
            for t in 0..s.grid().len() {
                let qs = s.sketch(q, t).quantiles(&Summary::LEVELS).unwrap();
                out.extend(qs.iter().map(|x| x.to_bits()));
            }
        }
        out
    };
    let reference = ref1_stats(config(150).threads(1).unwrap().batch_size(64).unwrap());
    for (threads, batch) in [(2, 7), (8, 13)] {
        let other = ref1_stats(
            config(150)
                .threads(threads)
                .unwrap()
                .batch_size(batch)
                .unwrap(),
        );
        assert_bit_identical(&reference, &other);
        assert_eq!(bits(&reference), bits(&other));
    }
    let mut a = ref1_stats(config(150).shard(0, 77).unwrap());
    a.merge(&ref1_stats(
        config(150).shard(77, 150).unwrap().batch_size(5).unwrap(),
    ))
    .unwrap();
    assert_bit_identical(&reference, &a);
    assert_eq!(bits(&reference), bits(&a));

    // by name and time: the summary is the moments and the sketch
    let s = reference.summary_at("delta", 1.0e-2).unwrap();
    let m = reference.moments_at("delta", 1.0e-2).unwrap();
    assert_eq!((s.count(), s.mean(), s.std()), (150, m.mean(), m.std()));
    assert_eq!(s.std_standard_error(), m.std_standard_error());
    assert_eq!(s.alpha(), 0.01);
    let sketch = reference.sketch_at("delta", 1.0e-2).unwrap();
    assert_eq!(sketch, reference.sketch(0, 4));
    assert_eq!(
        s.quantiles(),
        &sketch.quantiles(&Summary::LEVELS).unwrap()[..]
    );
    assert_eq!(
        reference.sketch_at("energy", 2.0e-3).unwrap().alpha(),
        0.001
    );
    assert!(matches!(
        reference.sketch_at("delta_dot", 2.0e-3),
        Err(Error::Config(ConfigError::NotRequested { .. }))
    ));
    assert!(matches!(
        reference.summary_at("nothing", 2.0e-3),
        Err(Error::Config(ConfigError::UnknownName { .. }))
    ));
    assert!(matches!(
        reference.summary_at("delta", 3.0e-3),
        Err(Error::Config(ConfigError::NotAnOutputTime { .. }))
    ));

    // against the exact quantiles of the same paths
    let sys = presets::ref1().unwrap();
    let run = Ensemble::new(&sys, Sra1, config(150).save(SavePaths::All))
        .initial_state(State::<2>::zeros())
        .observable("energy", |_t, x: &State<2>| 0.5 * x[1] * x[1])
        .run()
        .unwrap();
    assert_eq!(run.stats(), &reference);
    for t in 0..5 {
        let mut delta: Vec<f64> = run.saved().iter().map(|p| p.states[t][0]).collect();
        delta.sort_by(f64::total_cmp);
        for q in [0.0, 0.01, 0.1, 0.5, 0.9, 0.99, 1.0] {
            let exact = delta[(q * 149.0f64).floor() as usize];
            let got = reference.sketch(0, t).quantile(q).unwrap();
            assert!((got - exact).abs() <= 0.01 * exact.abs() * (1.0 + 1e-9));
        }
    }

    // shards with other quantile requests are of another run
    let other = ref1_stats(
        ref1_config(150)
            .quantiles(0, 0.02)
            .unwrap()
            .quantiles(3, 0.001)
            .unwrap()
            .shard(150, 160)
            .unwrap(),
    );
    let mut w = reference.clone();
    assert_eq!(
        w.merge(&other),
        Err(Error::Merge(MergeError::ShardMismatch {
            what: "quantile sketches"
        }))
    );
    // an observable that does not exist is refused before the run
    let bad = ref1_config(4).quantiles(9, 0.01).unwrap();
    let r = Ensemble::new(&sys, Sra1, bad).run();
    assert!(matches!(
        r,
        Err(Error::Config(ConfigError::IndexOutOfRange {
            name: "quantile observable",
            index: 9,
            ..
        }))
    ));
    assert!(ref1_config(4).quantiles(0, 0.0).is_err());
    assert!(ref1_config(4).quantiles(0, f64::NAN).is_err());
}

/// Monte Carlo first passage (`Exceedance`, no saved paths) against the exact mean
/// first-passage time of an OU process. The first passage is resolved to the output
/// grid `Δ`, which misses the excursions between outputs: the monitored level acts as
/// `b + β σ √Δ`, `β = −ζ(1/2)/√(2π) ≈ 0.5826` (Siegmund's correction, Broadie, Glasserman
/// & Kou, Math. Finance 7, 1997). The ensemble's mean is within 4 standard errors of the
/// exact mean at the corrected level, and more than 4 away from the uncorrected one.
#[test]
fn first_passage_of_ornstein_uhlenbeck_matches_the_exact_mean() {
    use geardyn::ensemble::Exceedance;
    let p = OrnsteinUhlenbeck {
        theta: 1.0,
        sigma: std::f64::consts::SQRT_2,
    };
    let (b, dt, horizon, paths) = (1.0, 4e-3, 25.0f64, 4000u64);
    let outputs = (horizon / dt).round() as usize;
    let grid: Vec<f64> = (1..=outputs).map(|i| i as f64 * dt).collect();
    let config = EnsembleConfig::new(paths, 0.0, &grid, dt).unwrap().seed(31);
    let (_, ex) = Ensemble::new(&p, Sra1, config)
        .initial_state(State::<1>::zeros())
        .run_with(Exceedance::new(0, b, grid.len()).unwrap())
        .unwrap();
    assert_eq!(ex.never(), 0, "every path crosses within 12 mean times");
    let n = paths as f64;
    let (s1, s2) = ex
        .first_passage()
        .iter()
        .zip(&grid)
        .fold((0.0, 0.0), |(a, c), (&k, &t)| {
            (a + k as f64 * t, c + k as f64 * t * t)
        });
    let mean = s1 / n;
    let se = ((s2 / n - mean * mean) * n / (n - 1.0) / n).sqrt();
    let beta = SIEGMUND_BETA;
    let corrected = p.mean_first_passage(0.0, b + beta * p.sigma * dt.sqrt());
    let plain = p.mean_first_passage(0.0, b);
    // the quadrature against the integral to 30 digits (mpmath.quad, independently)
    assert!((plain - 2.093_406_649_678_32).abs() < 1e-10, "{plain}");
    let z = (mean - corrected) / se;
    assert!(
        z.abs() < 4.0,
        "mean {mean} ± {se}, exact (corrected) {corrected}: z = {z}"
    );
    assert!(
        ((mean - plain) / se).abs() > 4.0,
        "the monitoring bias is resolved"
    );
}

/// An output grid built as `i · step` is accepted with that step, although rounding makes
/// some spacings a few ulps below it; a step truly larger than a spacing is refused.
#[test]
fn a_grid_of_multiples_of_the_step_is_accepted() {
    let step = 4e-3;
    let grid: Vec<f64> = (1..=6250).map(|i| i as f64 * step).collect();
    assert!(
        grid.windows(2).any(|w| w[1] - w[0] < step),
        "rounding present"
    );
    assert!(EnsembleConfig::new(8, 0.0, &grid, step).is_ok());
    assert!(matches!(
        EnsembleConfig::new(8, 0.0, &grid, step * (1.0 + 1e-9)),
        Err(Error::Config(ConfigError::StepLargerThanHorizon { .. }))
    ));
}

/// Adaptive multilevel splitting against crude Monte Carlo on the same steps, where the
/// probability is large enough for both: the OU process `dX = −X dt + √2 dW` above
/// `b = 2` within 1 s (p ≈ 0.03), 4 ms steps. The two agree within 4 combined standard
/// errors.
#[test]
fn splitting_matches_crude_monte_carlo() {
    use geardyn::ensemble::{Exceedance, Splitting};
    let p = OrnsteinUhlenbeck {
        theta: 1.0,
        sigma: std::f64::consts::SQRT_2,
    };
    let (b, dt, t_end) = (2.0, 4e-3, 1.0);
    let grid: Vec<f64> = (1..=250).map(|i| i as f64 * dt).collect();
    let paths = 20_000u64;
    let config = EnsembleConfig::new(paths, 0.0, &grid, dt).unwrap().seed(4);
    let (_, ex) = Ensemble::new(&p, Sra1, config)
        .initial_state(State::<1>::zeros())
        .run_with(Exceedance::new(0, b, grid.len()).unwrap())
        .unwrap();
    let crude = (paths - ex.never()) as f64 / paths as f64;
    let crude_se = (crude * (1.0 - crude) / paths as f64).sqrt();
    let s = Splitting::new(100, 0.0, t_end, dt, b)
        .unwrap()
        .replicas(10)
        .unwrap()
        .seed(5);
    let r = s.run(&p, Sra1, State::<1>::zeros(), |_t, x| x[0]).unwrap();
    assert_eq!(r.steps_per_path, 250);
    let z = (r.probability - crude) / (r.std_error.powi(2) + crude_se.powi(2)).sqrt();
    assert!(
        z.abs() < 4.0,
        "splitting {r:?} vs crude {crude} ± {crude_se}: z = {z}"
    );
    // the same seed gives the same bits
    let again = s.run(&p, Sra1, State::<1>::zeros(), |_t, x| x[0]).unwrap();
    assert_eq!(again, r);
}

/// Adaptive multilevel splitting against crude Monte Carlo on a gear pair, where the
/// probability is above 1e-3: REF-1 started at its static deflection `δ_s = b + f0/k̄`,
/// the score the amplitude `√((δ − δ_s)² + (δ̇/ω̄)²)` about it (`k̄` the mean mesh
/// stiffness, `ω̄ = √k̄`), a level (140 µm) passed within 2 ms by about 1.5 % of the paths. Crude
/// Monte Carlo watches the score at every SRA1 step as splitting does (outputs at the
/// steps); the two agree within 4 combined standard errors.
#[test]
fn splitting_matches_crude_monte_carlo_on_a_gear_pair() {
    use geardyn::ensemble::{PathOutputs, Reduction, Splitting};
    use geardyn::presets::{
        REF1_BACKLASH, REF1_DOUBLE_FRACTION, REF1_F0, REF1_K_DOUBLE, REF1_K_SINGLE,
    };
    let ref1 = presets::ref1().unwrap();
    let k = REF1_DOUBLE_FRACTION * REF1_K_DOUBLE + (1.0 - REF1_DOUBLE_FRACTION) * REF1_K_SINGLE;
    let (static_delta, omega) = (REF1_BACKLASH + REF1_F0 / k, k.sqrt());
    let amplitude = move |d: f64, v: f64| ((d - static_delta).powi(2) + (v / omega).powi(2)).sqrt();
    let (level, dt, steps) = (LEVEL, 1e-6, 2000usize);
    const LEVEL: f64 = 1.4e-4;

    /// Paths whose amplitude passes the level at some output.
    #[derive(Debug, Clone)]
    struct Passed<F>(u64, f64, F);
    impl<F: Fn(f64, f64) -> f64 + Clone + Send + Sync> Reduction for Passed<F> {
        fn push_path(&mut self, path: &PathOutputs<'_>) {
            let hit = (0..path.times().len())
                .filter_map(|g| path.at(g))
                .any(|row| (self.2)(row[0], row[1]) >= self.1);
            self.0 += u64::from(hit);
        }
        fn merge(&mut self, other: &Self) -> geardyn::Result<()> {
            self.0 += other.0;
            Ok(())
        }
    }

    let x0 = State::<2>::new(static_delta, 0.0);
    let grid: Vec<f64> = (1..=steps).map(|i| i as f64 * dt).collect();
    let paths = 6000u64;
    let config = EnsembleConfig::new(paths, 0.0, &grid, dt).unwrap().seed(8);
    let (_, passed) = Ensemble::new(&ref1, Sra1, config)
        .initial_state(x0)
        .run_with(Passed(0, level, amplitude))
        .unwrap();
    let crude = passed.0 as f64 / paths as f64;
    let crude_se = (crude * (1.0 - crude) / paths as f64).sqrt();
    let r = Splitting::new(100, 0.0, steps as f64 * dt, dt, level)
        .unwrap()
        .replicas(10)
        .unwrap()
        .seed(9)
        .run(&ref1, Sra1, x0, |_t, x| amplitude(x[0], x[1]))
        .unwrap();
    let z = (r.probability - crude) / (r.std_error.powi(2) + crude_se.powi(2)).sqrt();
    eprintln!(
        "splitting {:.4e} ± {:.2e}, crude {crude:.4e} ± {crude_se:.2e}, z = {z:.2}",
        r.probability, r.std_error
    );
    assert!(crude > 1e-3 && crude < 0.2, "crude {crude}");
    assert!(
        z.abs() < 4.0,
        "splitting {r:?} vs crude {crude} ± {crude_se}: z = {z}"
    );
}

/// A probability near 1e-6: Brownian motion with drift `μ = −1`, `σ = 1` above `b = 4`
/// within 1 s. Exactly (reflection principle) `P = Φ((μT − b)/(σ√T)) + e^{2μb/σ²}
/// Φ((−b − μT)/(σ√T))` for a continuously watched path; watched at the steps `h` it is
/// that at `b + β σ √h` (Siegmund's correction, β ≈ 0.5826): 6.71e-7 at `h = 1 ms`. The
/// splitting estimate is within 4 standard errors of it, with a relative standard error
/// under 20 %, at less than 1/100 of the steps crude Monte Carlo needs for that error.
#[test]
fn splitting_estimates_a_probability_near_one_in_a_million() {
    use geardyn::ensemble::Splitting;
    let sys = DriftedBrownian {
        mu: -1.0,
        sigma: 1.0,
    };
    let (b, h, t) = (4.0, 1e-3f64, 1.0f64);
    let watched = sys.exceedance_probability(b + SIEGMUND_BETA * sys.sigma * h.sqrt(), t);
    assert!((watched - 6.7126e-7).abs() < 1e-10, "{watched}");
    let r = Splitting::new(200, 0.0, t, h, b)
        .unwrap()
        .replicas(20)
        .unwrap()
        .seed(11)
        .run(&sys, Sra1, State::<1>::zeros(), |_t, x| x[0])
        .unwrap();
    let z = (r.probability - watched) / r.std_error;
    assert!(z.abs() < 4.0, "{r:?} vs {watched}: z = {z}");
    assert!(
        r.relative_error() < 0.2,
        "relative error {}",
        r.relative_error()
    );
    let ratio = r.steps as f64 / r.crude_steps();
    assert!(ratio < 0.01, "cost ratio {ratio}");
}

/// A reduction run alone computes no default statistics and sees the same paths: REF-1's
/// first passage of δ over a level at every step, counted by [`Exceedance`] alone, equals
/// the counts over the saved paths of the run of the default statistics, path for path,
/// and both see every path.
#[test]
fn a_reduction_alone_counts_the_paths_of_the_default_statistics() {
    use geardyn::ensemble::Exceedance;
    let ref1 = presets::ref1().unwrap();
    let (dt, steps, level) = (presets::REF1_DT, 1000usize, 1.5e-4);
    let grid: Vec<f64> = (1..=steps).map(|i| i as f64 * dt).collect();
    let config = EnsembleConfig::new(48, 0.0, &grid, dt)
        .unwrap()
        .seed(11)
        .batch_size(16)
        .unwrap();
    let x0 = State::<2>::new(1.2e-4, 0.0);
    let full = Ensemble::new(&ref1, Sra1, config.clone().save(SavePaths::All))
        .initial_state(x0)
        .run()
        .unwrap();
    let (saved, alone) = Ensemble::new(&ref1, Sra1, config)
        .initial_state(x0)
        .run_with(Exceedance::new(0, level, grid.len()).unwrap())
        .unwrap();
    assert!(saved.is_empty());
    let (mut above, mut first, mut never) = (vec![0u64; steps], vec![0u64; steps], 0u64);
    for path in full.saved() {
        let hits: Vec<bool> = path.states.iter().map(|x| x[0] > level).collect();
        for (g, &h) in hits.iter().enumerate() {
            above[g] += u64::from(h);
        }
        match hits.iter().position(|&h| h) {
            Some(g) => first[g] += 1,
            None => never += 1,
        }
    }
    assert_eq!(alone.above(), &above[..]);
    assert_eq!(alone.first_passage(), &first[..]);
    assert_eq!(
        (alone.never(), alone.paths()),
        (never, full.stats().paths())
    );
    assert!(
        0 < never && never < 48,
        "some paths cross, some do not: {never}"
    );
}
