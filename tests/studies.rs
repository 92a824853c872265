//! Integration tests of the Chapter 2 procedures of `geardyn::studies`: the parameter
//! sweep against the exact variance of a Gaussian diffusion and its common random
//! numbers, pilot ranges, center-distance summaries, safety tables and stroboscopic
//! settling against closed forms, and their refusals of bad input.
#![cfg(feature = "testing")]

use geardyn::analysis::{
    fraction_above, interval_probability, Boxplot, FinalLevel, MomentEstimate, Settling,
};
use geardyn::ensemble::{EnsembleConfig, NonFinitePolicy};
use geardyn::integrate::sde::EulerMaruyama;
use geardyn::studies::{
    enough_paths, pilot_ranges, CenterDistanceSummary, EnsembleSweep, SafetyTable, Start,
    StroboscopicSettling,
};
use geardyn::system::State;
use geardyn::testing::{BlowUp, GaussianDiffusion};
use geardyn::{ConfigError, Error};

const PATHS: u64 = 4000;
const T: f64 = 0.5;

fn diffusion(sigma: f64) -> geardyn::Result<GaussianDiffusion> {
    Ok(GaussianDiffusion { lambda: 2.0, sigma })
}

#[test]
fn sweep_variances_match_sigma_squared_t_and_share_their_random_numbers() {
    // Euler–Maruyama is exact for dx = λ dt + σ dW: x(t) ~ N(λ t, σ² t).
    let config = EnsembleConfig::new(PATHS, 0.0, &[0.25, T], 0.01)
        .unwrap()
        .seed(11);
    let sigmas = [0.5, 1.0, 3.0];
    let points = EnsembleSweep::new(config)
        .start(Start::At(State::<1>::zeros()))
        .run(&sigmas, diffusion, EulerMaruyama, |sigma, system, r| {
            assert_eq!(system.sigma, sigma);
            Ok(r.stats().moments(0, 1).clone())
        })
        .unwrap();
    assert_eq!(points.len(), 3);
    for (p, &sigma) in points.iter().zip(&sigmas) {
        assert_eq!(p.parameter, sigma);
        assert!(p.seconds >= 0.0);
        let exact = GaussianDiffusion { lambda: 2.0, sigma };
        let var = exact.variance(T);
        // sample variance of normals: standard error σ² √(2/(n − 1)); 4 standard errors
        let se_var = var * (2.0 / (PATHS as f64 - 1.0)).sqrt();
        assert!(
            (p.value.variance() - var).abs() < 4.0 * se_var,
            "σ = {sigma}"
        );
        let se_mean = (var / PATHS as f64).sqrt();
        assert!((p.value.mean() - exact.mean(0.0, T)).abs() < 4.0 * se_mean);
    }
    // Path i draws the same increments at every σ: x − λt scales exactly with σ, so the
    // variances are in the ratio σ² up to rounding.
    let ratio = points[2].value.variance() / points[0].value.variance();
    assert!((ratio - 36.0).abs() < 1e-9, "{ratio}");
}

#[test]
fn sweep_starts_each_path_from_the_sampler_of_its_own_system() {
    let config = EnsembleConfig::new(200, 0.0, &[T], 0.05).unwrap().seed(3);
    let sampler =
        |s: &GaussianDiffusion, _rng: &mut rand_chacha::ChaCha8Rng| State::<1>::new(10.0 * s.sigma);
    let progress = std::sync::Mutex::new(Vec::new());
    let report = |i: usize, done: u64, total: u64| progress.lock().unwrap().push((i, done, total));
    let points = EnsembleSweep::new(config)
        .start(Start::Sampled(&sampler))
        .progress(&report)
        .run(&[1.0, 2.0], diffusion, EulerMaruyama, |_, _, r| {
            MomentEstimate::from_moments(r.stats().moments(0, 0))
        })
        .unwrap();
    for p in &points {
        let exact = 10.0 * p.parameter + 2.0 * T;
        assert!((p.value.mean() - exact).abs() < 4.0 * p.value.mean_se());
    }
    let seen = progress.into_inner().unwrap();
    for i in 0..2 {
        assert!(seen.contains(&(i, 200, 200)), "{seen:?}");
        // each value's first report comes as its ensemble starts
        let first = seen.iter().position(|r| r.0 == i).unwrap();
        assert_eq!(seen[first], (i, 0, 200));
    }
}

#[test]
fn sweep_refuses_non_finite_parameters_and_passes_on_build_errors() {
    let config = EnsembleConfig::new(4, 0.0, &[T], 0.05).unwrap();
    let sweep = EnsembleSweep::<GaussianDiffusion, 1>::new(config);
    let err = sweep
        .run(&[1.0, f64::NAN], diffusion, EulerMaruyama, |_, _, _| Ok(()))
        .unwrap_err();
    assert!(matches!(
        err,
        Error::Config(ConfigError::NotFinite {
            name: "parameter",
            ..
        })
    ));
    let err = sweep
        .run(
            &[1.0],
            |_| {
                Err(ConfigError::Negative {
                    name: "sigma",
                    value: -1.0,
                }
                .into())
            },
            EulerMaruyama,
            |_, _, _| Ok(()),
        )
        .unwrap_err();
    assert!(matches!(err, Error::Config(ConfigError::Negative { .. })));
}

#[test]
fn enough_paths_names_an_ensemble_whose_paths_all_blew_up() {
    // dx = x² dt from x0 = 10 blows up at t = 0.1, long before t = 1.
    let config = EnsembleConfig::new(8, 0.0, &[1.0], 1e-3)
        .unwrap()
        .non_finite(NonFinitePolicy::Exclude);
    let err = EnsembleSweep::new(config)
        .start(Start::At(State::<1>::new(10.0)))
        .run(
            &[0.1],
            |s| Ok(BlowUp { s }),
            EulerMaruyama,
            |_, _, r| {
                assert_eq!(r.stats().excluded(), 8);
                enough_paths(r, 2).map(|_| ())
            },
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Config(ConfigError::TooFew {
                name: "finite paths",
                value: 0,
                min: 2
            })
        ),
        "{err:?}"
    );
}

#[test]
fn pilot_ranges_cover_every_sample_and_sigmas_standard_deviations() {
    let config = EnsembleConfig::new(64, 0.0, &[0.25, T], 0.05)
        .unwrap()
        .seed(2);
    let pilots: Vec<_> = EnsembleSweep::new(config)
        .run(&[1.0, 2.0], diffusion, EulerMaruyama, |_, _, r| {
            Ok(r.into_stats())
        })
        .unwrap()
        .into_iter()
        .map(|p| p.value)
        .collect();
    let ranges = pilot_ranges(&pilots, &[(0, 0), (0, 1)], 5.0).unwrap();
    for (j, &(low, high)) in ranges.iter().enumerate() {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &pilots {
            let m = s.moments(0, j);
            lo = lo.min(m.min()).min(m.mean() - 5.0 * m.std());
            hi = hi.max(m.max()).max(m.mean() + 5.0 * m.std());
            assert!(low <= m.min() && high >= m.max());
        }
        assert_eq!((low, high), (lo, hi));
    }
    // σ = 2 dominates: its mean ± 5 std, λ t ± 5 · 2 √t up to sampling error
    let (low, high) = ranges[1];
    let half = 5.0 * 2.0 * T.sqrt();
    assert!((high - low - 2.0 * half).abs() < 0.2 * half, "{low} {high}");

    for (bad, targets, sigmas) in [
        (&pilots[..0], &[(0usize, 0usize)][..], 5.0),
        (&pilots[..], &[(1, 0)][..], 5.0),
        (&pilots[..], &[(0, 2)][..], 5.0),
        (&pilots[..], &[(0, 0)][..], 0.0),
    ] {
        assert!(
            pilot_ranges(bad, targets, sigmas).unwrap_err().is_config(),
            "{targets:?} {sigmas}"
        );
    }
}

#[test]
fn center_distance_summary_is_the_boxplot_moments_and_fraction_of_its_samples() {
    let d: Vec<f64> = (0..101)
        .map(|i| 0.3 + 0.002 * ((i * 37) % 101) as f64)
        .collect();
    let reference = 0.35;
    let s = CenterDistanceSummary::new(d.clone(), reference).unwrap();
    let b = Boxplot::from_samples(&d).unwrap();
    assert_eq!(s.five(), [b.min(), b.q1(), b.median(), b.q3(), b.max()]);
    // the samples are 0.3 + 0.002 k, k = 0..=100, each once: exact quartiles
    assert!((s.five()[2] - 0.4).abs() < 1e-12);
    assert!((s.five()[1] - 0.35).abs() < 1e-12 && (s.five()[3] - 0.45).abs() < 1e-12);
    assert_eq!(s.moments(), &MomentEstimate::from_samples(&d).unwrap());
    assert_eq!(s.above(), fraction_above(&d, reference).unwrap());
    assert_eq!(
        s.above_first(10).unwrap(),
        fraction_above(&d[..10], reference).unwrap()
    );
    assert_eq!(s.above_first(1000).unwrap(), s.above());
    assert_eq!(s.reference(), reference);
    assert_eq!(s.distances(), &d[..]);
    assert!(s.above_first(0).unwrap_err().is_config());
    assert!(CenterDistanceSummary::new(vec![0.1], 0.0)
        .unwrap_err()
        .is_config());
    assert!(CenterDistanceSummary::new(vec![0.1, f64::NAN], 0.0)
        .unwrap_err()
        .is_config());
    assert!(CenterDistanceSummary::new(vec![0.1, 0.2], f64::INFINITY)
        .unwrap_err()
        .is_config());
}

#[test]
fn safety_table_counts_each_interval_on_its_own_samples() {
    let table = SafetyTable::new(&[(0.04, 0.055), (-16.0, 16.0)]).unwrap();
    assert_eq!(table.intervals(), &[(0.04, 0.055), (-16.0, 16.0)]);
    let delta: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-4).collect(); // 0 … 0.0999
    let v: Vec<f64> = (0..1000).map(|i| i as f64 - 500.0).collect();
    let row = table.row(&[&delta, &v]).unwrap();
    // δ = 0.04 … 0.055: k = 400 … 550 (both ends included); v = −16 … 16: 33 values
    assert_eq!(row[0], interval_probability(&delta, 0.04, 0.055).unwrap());
    assert_eq!((row[0].trials(), row[1].successes()), (1000, 33));
    assert!((149..=151).contains(&row[0].successes()));

    assert!(SafetyTable::new(&[]).unwrap_err().is_config());
    assert!(SafetyTable::new(&[(1.0, 1.0)]).unwrap_err().is_config());
    assert!(SafetyTable::new(&[(f64::NAN, 1.0)])
        .unwrap_err()
        .is_config());
    assert!(table.row(&[&delta]).unwrap_err().is_config());
    assert!(table.row(&[&delta, &[]]).unwrap_err().is_config());
}

#[test]
fn stroboscopic_settling_ignores_a_steady_ripple_and_refuses_bad_strides() {
    // 1 + e^{−t} + 0.5 sin(2π t / T): the strobed samples are 1 + e^{−kT}, which stay
    // within ±5 % of 1 from the first k T ≥ ln 20.
    let (h, period) = (1e-3, 0.1);
    let t: Vec<f64> = (0..=20_000).map(|i| h * i as f64).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 1.0 + (-t).exp() + 0.5 * (2.0 * std::f64::consts::PI * t / period).sin())
        .collect();
    let rule = Settling::relative(0.05)
        .unwrap()
        .with_final_level(FinalLevel::Given(1.0))
        .unwrap();
    let strobe = StroboscopicSettling::from_period(rule, period, h).unwrap();
    let d = strobe.duration(&t, &x).unwrap().duration().unwrap();
    let exact = (20f64.ln() / period).ceil() * period;
    assert!((d - exact).abs() < 1e-9, "{d} against {exact}");
    // every = 1 is the analyser itself
    let all = StroboscopicSettling::new(rule, 1).unwrap();
    assert_eq!(
        all.duration(&t, &x).unwrap(),
        rule.duration(&t, &x).unwrap()
    );

    assert!(StroboscopicSettling::new(rule, 0).unwrap_err().is_config());
    assert!(StroboscopicSettling::from_period(rule, 1e-5, h)
        .unwrap_err()
        .is_config());
    assert!(StroboscopicSettling::from_period(rule, -1.0, h)
        .unwrap_err()
        .is_config());
    assert!(StroboscopicSettling::from_period(rule, 1e30, 1e-10)
        .unwrap_err()
        .is_config());
    assert!(strobe.duration(&t, &x[1..]).unwrap_err().is_config());
}

#[cfg(feature = "serde")]
#[test]
fn study_results_serialise() {
    let s = CenterDistanceSummary::new(vec![0.3, 0.5, 0.4], 0.35).unwrap();
    let json = serde_json::to_string(&s).unwrap();
    assert!(json.contains("\"five\":[0.3,"), "{json}");
    let p = geardyn::studies::SweepPoint {
        parameter: 0.04,
        value: 1.5,
        seconds: 2.0,
    };
    let back: geardyn::studies::SweepPoint<f64> =
        serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back, p);
}

/// Every result type of the studies, each from a small run (or, for [`Costs`], as a
/// program fills it), as JSON values.
#[cfg(feature = "serde")]
mod json {
    use geardyn::integrate::sde::Sra1;
    use geardyn::studies::{
        Costs, EnsembleSweep, PdfEnsemble, PdfRun, SensitivityResult, StepStudy, StepStudyResult,
        SweepPoint,
    };
    use geardyn::system::State;
    use proptest::prelude::*;
    use serde_json::{json, Value};

    use super::diffusion;

    fn sweep() -> Vec<SweepPoint<f64>> {
        let config = geardyn::ensemble::EnsembleConfig::new(20, 0.0, &[0.5], 0.05)
            .unwrap()
            .seed(1);
        EnsembleSweep::new(config)
            .run(&[0.5, 1.0], diffusion, Sra1, |_, _, r| {
                Ok(r.stats().moments(0, 0).std())
            })
            .unwrap()
    }
    fn pdf_run() -> PdfRun {
        PdfEnsemble::new(40, &[0.25, 0.5], 0.05, 0.5, &[0])
            .unwrap()
            .seed(2)
            .bins(8)
            .unwrap()
            .run(&diffusion(1.0).unwrap(), Sra1, State::<1>::zeros(), None)
            .unwrap()
    }
    fn sensitivity() -> SensitivityResult {
        geardyn::studies::SensitivityTable::new(&[1.0, 2.0], &[0.5, 1.0], 20, &[0.5], 0.5, 0.05)
            .unwrap()
            .seed(3)
            .groups(4)
            .unwrap()
            .run(Sra1, |a, b| Ok((diffusion(a * b)?, State::<1>::zeros())))
            .unwrap()
    }
    fn step_study() -> StepStudyResult {
        StepStudy::new(&[0.1, 0.05, 0.025], 20, &[0.25, 0.5])
            .unwrap()
            .at(0.5)
            .unwrap()
            .seed(4)
            .run(&diffusion(1.0).unwrap(), Sra1, State::<1>::zeros())
            .unwrap()
    }
    fn costs() -> Costs {
        Costs {
            horizon: 0.4,
            threads: 2,
            paths: 100,
            sample: 0.5,
            gaussian: 11.3,
            gaussian_frozen: 20.0,
            training_sample: 0.1,
            fit: 0.01,
        }
    }

    /// Each type's JSON and a reader that says whether it is accepted.
    type Reader = fn(Value) -> Result<(), String>;
    fn reader<T: serde::de::DeserializeOwned>(v: Value) -> Result<(), String> {
        serde_json::from_value::<T>(v)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
    fn documents() -> Vec<(&'static str, Value, Reader)> {
        let s = sensitivity();
        vec![
            ("sweep point", json!(sweep()[0]), reader::<SweepPoint<f64>>),
            ("pdf run", json!(pdf_run()), reader::<PdfRun>),
            ("sensitivity result", json!(s), reader::<SensitivityResult>),
            (
                "jackknife estimate",
                json!(s.kappa1),
                reader::<geardyn::studies::JackknifeEstimate>,
            ),
            (
                "grouped moments",
                json!(s.cells[0][0]),
                reader::<geardyn::studies::GroupedMoments>,
            ),
            ("step study", json!(step_study()), reader::<StepStudyResult>),
            ("costs", json!(costs()), reader::<Costs>),
        ]
    }

    #[test]
    fn every_study_result_reads_back_equal() {
        fn same<T>(x: &T)
        where
            T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + core::fmt::Debug,
        {
            let text = serde_json::to_string(x).unwrap();
            let back: T = serde_json::from_str(&text).unwrap();
            assert_eq!(&back, x);
            assert_eq!(serde_json::to_string(&back).unwrap(), text);
        }
        let s = sensitivity();
        same(&sweep());
        let mut swept = PdfEnsemble::new(40, &[0.25, 0.5], 0.05, 0.5, &[0])
            .unwrap()
            .bins(8)
            .unwrap()
            .sweep(
                &[1.0],
                Sra1,
                |a| Ok((diffusion(a)?, State::<1>::zeros())),
                None,
            )
            .unwrap();
        same(&swept.pop().unwrap());
        same(&s);
        same(&s.kappa1);
        same(&s.cells[1][0]);
        same(&step_study());
        same(&costs());
        // a PdfEnsemble::run has no parameter value: NaN reads back
        let run = pdf_run();
        assert!(run.value.is_nan());
        let text = serde_json::to_string(&run).unwrap();
        let back = serde_json::from_str::<PdfRun>(&text).unwrap();
        assert!(back.value.is_nan() && back.stats == run.stats && back.pdfs == run.pdfs);
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
    }

    /// The edits that break an invariant of one document, as JSON pointers and values
    /// (`None`: remove the last element of the array there).
    fn breaks(what: &str, bad: f64) -> Vec<(&'static str, Option<Value>)> {
        let neg = json!(-bad.abs() - 1e-300);
        match what {
            "sweep point" => vec![
                ("/seconds", Some(neg.clone())),
                ("/parameter", Some(json!("NaN"))),
            ],
            "pdf run" => vec![
                ("/seconds", Some(neg.clone())),
                ("/pdfs", None),
                ("/ranges/0/1", Some(json!(-1e300))),
                ("/ranges/0/0", Some(json!(bad.abs() + 1e300))),
            ],
            "sensitivity result" => vec![
                ("/std/0/1", Some(neg.clone())),
                ("/std_se/1/0", Some(neg.clone())),
                ("/std/1", None),
                ("/cells/0", None),
                ("/rows", None),
                ("/kappa1/standard_error", Some(neg.clone())),
                ("/kappa2/groups", Some(json!(1))),
                ("/cells/0/0/groups", None),
            ],
            "jackknife estimate" => vec![
                ("/standard_error", Some(neg.clone())),
                ("/groups", Some(json!(bad.abs() + 0.5))),
                ("/groups", Some(json!(1))),
            ],
            "grouped moments" => vec![
                ("/groups/0/count", Some(json!("NaN"))),
                ("/groups/0/count", Some(json!(-1))),
                ("/groups", Some(json!([]))),
            ],
            "step study" => vec![
                ("/levels/0/dt", Some(neg.clone())),
                ("/levels/0/dt", Some(json!(0.0))),
                ("/levels/1/std/0", Some(neg.clone())),
                ("/levels/2/mean_se/0", Some(neg.clone())),
                ("/levels/0/mean", None),
                ("/levels/0/at", None),
                ("/levels/1/seconds", Some(neg.clone())),
                ("/levels/0/at/0/count", Some(json!("NaN"))),
                ("/observables", None),
            ],
            "costs" => vec![
                ("/sample", Some(neg.clone())),
                ("/fit", Some(neg.clone())),
                ("/threads", Some(json!(-1))),
                ("/horizon", Some(json!("NaN"))),
            ],
            other => panic!("{other}"),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn bad_documents_are_refused(doc in 0usize..7, edit in 0usize..16, bad in 0.0f64..1e6) {
            let docs = documents();
            let (what, value, read) = &docs[doc];
            let edits = breaks(what, bad);
            let (pointer, to) = &edits[edit % edits.len()];
            let mut v = value.clone();
            let target = v.pointer_mut(pointer).unwrap_or_else(|| panic!("{what}: {pointer}"));
            match to {
                Some(x) => *target = x.clone(),
                None => { target.as_array_mut().expect("an array").pop(); }
            }
            let e = read(v).expect_err(&format!("{what}: {pointer} = {to:?} accepted"));
            prop_assert!(!e.is_empty());
        }
    }

    #[test]
    fn refusals_name_the_broken_invariant() {
        let mut v = json!(step_study());
        v["levels"][1]["std"][0] = json!(-1.0);
        let e = serde_json::from_value::<StepStudyResult>(v)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid step level: `standard deviation` cannot be -1"),
            "{e}"
        );
        let mut v = json!(sensitivity());
        v["std_se"][0].as_array_mut().unwrap().pop();
        let e = serde_json::from_value::<SensitivityResult>(v)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(
                "invalid sensitivity result: `sensitivity columns` has length 1, expected 2"
            ),
            "{e}"
        );
        let mut v = json!(pdf_run());
        v["seconds"] = json!(-2.0);
        let e = serde_json::from_value::<PdfRun>(v).unwrap_err().to_string();
        assert!(
            e.starts_with("invalid pdf run: `seconds` cannot be -2"),
            "{e}"
        );
    }
}
