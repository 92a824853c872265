use super::*;
use crate::error::{ConfigError, Error, Result, RunError};

#[test]
fn printed_precision_is_half_the_last_digit() {
    let cases = [
        ("0.0515", 0.0515, 5e-5),
        ("1.0655e-5", 1.0655e-5, 5e-10),
        ("93", 93.0, 0.5),
        ("-28.38", -28.38, 5e-3),
        ("2E3", 2000.0, 500.0),
    ];
    for (text, v, p) in cases {
        let t = Target::printed("x", text, Scale::Linear).unwrap();
        assert_eq!(t.value(), v);
        assert!((t.precision() / p - 1.0).abs() < 1e-12, "{text}");
    }
    assert!(Target::printed("x", "abc", Scale::Linear).is_err());
    assert!(Target::printed("x", "-1", Scale::Log).is_err());
    assert!(Target::printed("x", "1e", Scale::Linear).is_err());
}

/// Weighted linear least squares has an exact answer: the fit must find it, and the
/// curvature must give its exact covariance.
#[test]
fn linear_model_recovers_the_exact_estimate_and_covariance() {
    // y_i = a + b t_i, published with precisions s_i
    let t = [0.0, 1.0, 2.0, 3.0, 4.0];
    let y = [1.1, 2.9, 5.2, 6.8, 9.1];
    let s = [0.1, 0.2, 0.1, 0.3, 0.2];
    let targets: Vec<Target> = (0..5)
        .map(|i| Target::new(format!("y{i}"), y[i], s[i], Scale::Linear).unwrap())
        .collect();
    let unknowns = vec![
        Unknown::linear("a", 0.0, -10.0, 10.0).unwrap(),
        Unknown::linear("b", 1.0, -10.0, 10.0).unwrap(),
    ];
    let study = Identification::new(unknowns, targets).unwrap();
    let fit = study
        .fit(|p: &[f64]| {
            Ok(t.iter()
                .map(|&ti| Estimate::exact(p[0] + p[1] * ti))
                .collect())
        })
        .unwrap();
    // normal equations
    let (mut s00, mut s01, mut s11, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..5 {
        let w = 1.0 / (s[i] * s[i]);
        s00 += w;
        s01 += w * t[i];
        s11 += w * t[i] * t[i];
        r0 += w * y[i];
        r1 += w * y[i] * t[i];
    }
    let det = s00 * s11 - s01 * s01;
    let a = (s11 * r0 - s01 * r1) / det;
    let b = (s00 * r1 - s01 * r0) / det;
    let v = fit.values();
    assert!(
        (v[0] - a).abs() < 1e-4 && (v[1] - b).abs() < 1e-4,
        "{v:?} vs {a}, {b}"
    );
    let se_a = (s11 / det).sqrt();
    let se_b = (s00 / det).sqrt();
    let se = [
        fit.unknowns()[0].se().unwrap(),
        fit.unknowns()[1].se().unwrap(),
    ];
    assert!((se[0] / se_a - 1.0).abs() < 1e-6, "{} vs {se_a}", se[0]);
    assert!((se[1] / se_b - 1.0).abs() < 1e-6, "{} vs {se_b}", se[1]);
    let back = Fit::unknowns_from_csv(&fit.unknowns_csv()).unwrap();
    assert_eq!(back, fit.unknowns());
}

/// Two unknowns that enter only as a product: neither is determined.
#[test]
fn a_flat_direction_is_reported_as_not_determined() {
    let targets = vec![
        Target::new("y1", 6.0, 0.01, Scale::Log).unwrap(),
        Target::new("y2", 12.0, 0.01, Scale::Log).unwrap(),
    ];
    let unknowns = vec![
        Unknown::log("a", 1.0, 0.01, 100.0).unwrap(),
        Unknown::log("b", 1.0, 0.01, 100.0).unwrap(),
        Unknown::linear("c", 0.5, 0.0, 5.0).unwrap(),
    ];
    let study = Identification::new(unknowns, targets).unwrap();
    let model = |p: &[f64]| {
        Ok(vec![
            Estimate::exact(p[0] * p[1] * (1.0 + p[2])),
            Estimate::exact(p[0] * p[1] * (1.0 + 3.0 * p[2])),
        ])
    };
    let fit = study.fit(model).unwrap();
    assert!(fit.objective() < 1e-6, "{}", fit.objective());
    let v = fit.values();
    assert!(
        (v[0] * v[1] - 3.0).abs() < 1e-3 && (v[2] - 1.0).abs() < 1e-3,
        "{v:?}"
    );
    assert_eq!(fit.unknowns()[0].se(), None);
    assert_eq!(fit.unknowns()[1].se(), None);
    assert!(fit.unknowns()[2].se().is_some());
    // the profile of `a` is flat: the product absorbs it
    let prof = study.profile(model, &v, 0, &[0.5, 2.0, 8.0], true).unwrap();
    assert!(prof.iter().all(|p| p.objective < 1e-4), "{prof:?}");
    let held = study.profile(model, &v, 0, &[0.5, 2.0], false).unwrap();
    assert!(held.iter().all(|p| p.objective > 1.0));
}

#[test]
fn failures_and_bad_input_are_named() {
    let targets = vec![Target::new("y", 1.0, 0.1, Scale::Log).unwrap()];
    let unknowns = vec![Unknown::log("a", 1.0, 0.1, 10.0).unwrap()];
    let study = Identification::new(unknowns.clone(), targets.clone()).unwrap();
    let failing = |_: &[f64]| -> Result<Vec<Estimate>> {
        Err(Error::Config(ConfigError::NotSupported {
            method: "m",
            reason: "r",
        }))
    };
    assert!(matches!(
        study.fit(failing),
        Err(Error::Run(RunError::ModelFailed { .. }))
    ));
    let short = |_: &[f64]| Ok(Vec::new());
    assert!(matches!(
        study.fit(short),
        Err(Error::Run(RunError::ModelFailed { .. }))
    ));
    // a model that fails away from the start is +∞ there, and counted
    let fit = study
        .fit(|p: &[f64]| {
            if p[0] > 1.5 {
                Err(Error::Config(ConfigError::NotSupported {
                    method: "m",
                    reason: "r",
                }))
            } else {
                Ok(vec![Estimate::exact(p[0] * 2.0)])
            }
        })
        .unwrap();
    assert!((fit.values()[0] - 0.5).abs() < 1e-3);
    assert!(Identification::new(vec![], targets.clone()).is_err());
    assert!(Identification::new(unknowns.clone(), vec![]).is_err());
    assert!(Unknown::log("a", 1.0, 0.0, 1.0).is_err());
    assert!(Unknown::linear("a", 3.0, 0.0, 1.0).is_err());
    assert!(Unknown::linear("a", 0.5, 1.0, 1.0).is_err());
    let opts = FitOptions {
        starts: vec![vec![20.0]],
        ..FitOptions::default()
    };
    assert!(study.clone().with_options(opts).is_err());
    assert!(study
        .profile(|_: &[f64]| Ok(vec![]), &[1.0], 3, &[1.0], true)
        .is_err());
    assert!(Fit::unknowns_from_csv("unknown,value\n").is_err());
    assert!(Fit::unknowns_from_csv("unknown,value,se,low,high,scale\na,1,0.1,0,2,log\n").is_err());
}
