use super::*;

#[test]
fn num_is_scientific_for_small_and_large_magnitudes() {
    assert_eq!(Num(1e-5).to_string(), "1e-5");
    assert_eq!(Num(0.00001).to_string(), "1e-5");
    assert_eq!(Num(-2.5e-4).to_string(), "-2.5e-4");
    assert_eq!(Num(1e6).to_string(), "1e6");
    assert_eq!(Num(1.25e300).to_string(), "1.25e300");
    assert_eq!(
        Num(f64::MIN_POSITIVE).to_string(),
        "2.2250738585072014e-308"
    );
}

#[test]
fn num_is_plain_in_between_and_for_specials() {
    assert_eq!(Num(1e-3).to_string(), "0.001");
    assert_eq!(Num(0.25).to_string(), "0.25");
    assert_eq!(Num(-3.0).to_string(), "-3");
    assert_eq!(Num(999_999.5).to_string(), "999999.5");
    assert_eq!(Num(0.0).to_string(), "0");
    assert_eq!(Num(-0.0).to_string(), "-0");
    assert_eq!(Num(f64::NAN).to_string(), "NaN");
    assert_eq!(Num(f64::INFINITY).to_string(), "inf");
    assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
}

#[test]
fn messages_show_floats_readably_and_categories_convert() {
    let e: Error = ConfigError::NotPositive {
        name: "step",
        value: 0.00001,
    }
    .into();
    assert_eq!(e.to_string(), "parameter `step` must be > 0, got 1e-5");
    assert!(e.is_config() && !e.is_run() && !e.is_merge() && !e.is_data());
    let e: Error = RunError::StepSizeTooSmall {
        time: 2.5,
        step: 1e-14,
    }
    .into();
    assert_eq!(e.to_string(), "step size 1e-14 too small at t = 2.5");
    assert!(e.is_run());
    let e: Error = MergeError::RangesOverlap {
        first: (0, 10),
        second: (5, 20),
    }
    .into();
    assert_eq!(
        e.to_string(),
        "the shards' path ranges [0, 10) and [5, 20) overlap"
    );
    assert!(e.is_merge());
    let e: Error = MergeError::BinsMismatch {
        axis: "",
        expected: (0.0, 1.0, 10),
        got: (0.0, 2e-4, 10),
    }
    .into();
    assert_eq!(
        e.to_string(),
        "histograms with different bins cannot be merged: 10 bins on [0, 1) and 10 bins on [0, 2e-4)"
    );
    let e: Error = DataError::Parse {
        what: "a number",
        text: "x".into(),
    }
    .into();
    assert!(e.is_data());
    let inner: Error = ConfigError::NotFinite {
        name: "k",
        value: f64::NAN,
    }
    .into();
    let e: Error = RunError::ModelFailed {
        study: "identification",
        source: Box::new(inner),
    }
    .into();
    assert_eq!(
        e.to_string(),
        "the model cannot be evaluated at the starting point of `identification`: parameter `k` must be finite, got NaN"
    );
}

#[test]
fn io_and_parser_errors_are_kept_whole_as_the_source() {
    use std::error::Error as _;
    use std::io::{Error as Io, ErrorKind};
    let checkpoint = |kind, message: &str| -> Error {
        RunError::Checkpoint {
            path: "c.json".into(),
            source: Cause::new(Io::new(kind, message.to_string())),
        }
        .into()
    };
    let e = checkpoint(ErrorKind::PermissionDenied, "denied");
    assert_eq!(e.to_string(), "checkpoint `c.json`: denied");
    let io = e.source().and_then(|s| s.downcast_ref::<Io>()).unwrap();
    assert_eq!(io.kind(), ErrorKind::PermissionDenied);
    // clones share the error; equality is by kind and message
    assert_eq!(e.clone(), e);
    assert_eq!(e, checkpoint(ErrorKind::PermissionDenied, "denied"));
    assert_ne!(e, checkpoint(ErrorKind::NotFound, "denied"));
    assert_ne!(e, checkpoint(ErrorKind::PermissionDenied, "refused"));
    let json = serde_json::from_str::<f64>("[").unwrap_err();
    let e: Error = DataError::Unreadable {
        what: "checkpoint",
        source: Cause::new(json),
    }
    .into();
    assert!(e.is_data());
    assert!(e.source().unwrap().is::<serde_json::Error>());
    assert!(e.to_string().starts_with("cannot read checkpoint: "));
}
