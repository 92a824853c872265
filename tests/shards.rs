//! Two shards run as two processes of the `shard` example, their files merged, equal the
//! single run bit for bit; every state written reads back; corrupted documents are
//! refused with the reason.
#![cfg(feature = "serde")]

mod common;

use std::path::PathBuf;
use std::process::Command;

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats, NonFinitePolicy};
use geardyn::integrate::sde::{EulerMaruyama, Sra1};
use geardyn::presets;
use geardyn::system::State;
use geardyn::{Error, MergeError};

#[test]
fn two_processes_merge_to_the_single_run() {
    let exe = common::example("shard");
    let dir = std::env::temp_dir().join(format!("geardyn-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (n, split) = (40u64, 17u64);
    let mut files = Vec::new();
    for (a, b) in [(0, split), (split, n)] {
        let file = dir.join(format!("shard-{a}-{b}.json"));
        let status = Command::new(&exe)
            .args(["--paths", &n.to_string(), "--seed", "5", "--range"])
            .args([a.to_string(), b.to_string()])
            .arg("--out")
            .arg(&dir)
            .status()
            .unwrap();
        assert!(status.success());
        files.push(file);
    }
    let read = |f: &PathBuf| -> EnsembleStats {
        serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap()
    };
    let mut merged = read(&files[0]);
    merged.merge(&read(&files[1])).unwrap();

    // the same configuration in this process
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-2).collect();
    let config = EnsembleConfig::new(n, 0.0, &grid, presets::REF1_DT)
        .unwrap()
        .seed(5)
        .histogram(0, 0.0, 2.5e-4, 50)
        .unwrap();
    let sys = presets::ref1().unwrap();
    let single = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    assert_eq!(merged, single);
    for t in 0..grid.len() {
        assert_eq!(
            merged.moments(0, t).std().to_bits(),
            single.moments(0, t).std().to_bits()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A small shard of REF-1 paths `a..b` (seed 5, two output times, a histogram of δ and a
/// joint histogram of δ and δ̇).
fn small_shard(a: u64, b: u64) -> EnsembleStats {
    let sys = presets::ref1().unwrap();
    let config = EnsembleConfig::new(40, 0.0, &[2.0e-3, 4.0e-3], 1.0e-5)
        .unwrap()
        .seed(5)
        .histogram(0, 0.0, 2.5e-4, 10)
        .unwrap()
        .histogram_2d((0, 0.0, 2.5e-4, 4), (1, -1.0, 1.0, 4))
        .unwrap()
        .shard(a, b)
        .unwrap();
    let stats = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    stats
}

/// Write, read back, write again: the statistics are equal and so is the text.
fn round_trip(stats: &EnsembleStats) -> EnsembleStats {
    let text = serde_json::to_string(stats).unwrap();
    let back: EnsembleStats = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, stats);
    assert_eq!(serde_json::to_string(&back).unwrap(), text);
    back
}

#[test]
fn every_state_written_reads_back_bit_for_bit() {
    let stats = small_shard(0, 17);
    let back = round_trip(&stats);
    for k in 0..stats.names().len() {
        for t in 0..stats.grid().len() {
            let (a, b) = (stats.moments(k, t), back.moments(k, t));
            assert_eq!(a.mean().to_bits(), b.mean().to_bits());
            assert_eq!(a.std().to_bits(), b.std().to_bits());
            assert_eq!(a.min().to_bits(), b.min().to_bits());
            assert_eq!(a.max().to_bits(), b.max().to_bits());
        }
    }
    // merged from files, equal to the run over the union
    let mut merged = back;
    merged.merge(&round_trip(&small_shard(17, 40))).unwrap();
    assert_eq!(merged, small_shard(0, 40));
    assert_eq!(round_trip(&merged), merged);
}

/// A shard whose paths were all excluded (every path blows up): its empty moments hold
/// `min = +∞`, `max = −∞`, which JSON has no number for; they are written as strings and
/// read back.
#[test]
fn a_shard_of_excluded_paths_round_trips() {
    let sys = geardyn::testing::BlowUp { s: 1e-3 };
    let config = EnsembleConfig::new(8, 0.0, &[0.5, 1.0], 1.0e-3)
        .unwrap()
        .non_finite(NonFinitePolicy::Exclude);
    let stats = Ensemble::new(&sys, EulerMaruyama, config)
        .initial_state(State::<1>::new(2.0))
        .run()
        .unwrap()
        .into_stats();
    assert_eq!((stats.paths(), stats.excluded()), (0, 8));
    let text = serde_json::to_string(&stats).unwrap();
    assert!(
        text.contains("\"inf\"") && text.contains("\"-inf\""),
        "{text}"
    );
    let back = round_trip(&stats);
    assert_eq!(back.moments(0, 1).min(), f64::INFINITY);
    assert_eq!(back.moments(0, 1).max(), f64::NEG_INFINITY);
    assert!(back.moments(0, 1).mean().is_nan());
}

/// Apply `edit` to the JSON of `stats` and read it back.
fn corrupted(
    stats: &EnsembleStats,
    edit: impl FnOnce(&mut serde_json::Value),
) -> Result<EnsembleStats, serde_json::Error> {
    let mut v = serde_json::to_value(stats).unwrap();
    edit(&mut v);
    serde_json::from_str(&v.to_string())
}

fn set(v: &mut serde_json::Value, pointer: &str, value: serde_json::Value) {
    *v.pointer_mut(pointer)
        .unwrap_or_else(|| panic!("{pointer}")) = value;
}

/// Documents that the library could not have written are refused when read, with the
/// reason: digits out of range, counts beyond 2^63 or out of step, arrays of the wrong
/// length, missing, inverted or overlapping path ranges, histograms that do not match
/// their requests.
#[test]
fn corrupted_shard_documents_are_refused_with_the_reason() {
    use serde_json::json;
    let stats = small_shard(0, 17);
    type Edit = Box<dyn FnOnce(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "digit",
            Box::new(|v| set(v, "/moments/0/sum/digits/3", json!(i64::MAX))),
        ),
        (
            "digits",
            Box::new(|v| {
                v.pointer_mut("/cross/0/digits")
                    .unwrap()
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
        ),
        (
            "top digit",
            Box::new(|v| set(v, "/moments/1/sum/digits/69", json!(1i64 << 40))),
        ),
        (
            "flags",
            Box::new(|v| set(v, "/moments/1/sum/specials", json!(9))),
        ),
        (
            "count",
            Box::new(|v| set(v, "/moments/0/count", json!(u64::MAX))),
        ),
        (
            "count out of step",
            Box::new(|v| set(v, "/moments/2/count", json!(16))),
        ),
        (
            "non-finite count",
            Box::new(|v| set(v, "/moments/0/non_finite", json!(1))),
        ),
        (
            "moments short",
            Box::new(|v| {
                v["moments"].as_array_mut().unwrap().pop();
            }),
        ),
        (
            "cross long",
            Box::new(|v| {
                let c = v["cross"][0].clone();
                v["cross"].as_array_mut().unwrap().push(c);
            }),
        ),
        ("no range", Box::new(|v| set(v, "/ranges", json!([])))),
        (
            "inverted range",
            Box::new(|v| set(v, "/ranges", json!([[17, 0]]))),
        ),
        (
            "overlapping ranges",
            Box::new(|v| set(v, "/ranges", json!([[0, 10], [5, 17]]))),
        ),
        (
            "range length",
            Box::new(|v| set(v, "/ranges", json!([[0, 34]]))),
        ),
        ("excluded", Box::new(|v| set(v, "/excluded", json!(3)))),
        (
            "histogram count",
            Box::new(|v| set(v, "/histograms/0/underflow", json!(1))),
        ),
        (
            "histogram total",
            Box::new(|v| set(v, "/histograms/1/overflow", json!(u64::MAX))),
        ),
        (
            "histogram bins",
            Box::new(|v| {
                v.pointer_mut("/histograms/0/counts")
                    .unwrap()
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
        ),
        (
            "histogram range",
            Box::new(|v| set(v, "/histograms/0/high", json!(1.0))),
        ),
        (
            "zero width",
            Box::new(|v| {
                set(v, "/histograms/0/low", json!(0.0));
                set(v, "/histograms/0/high", json!(5e-324));
            }),
        ),
        (
            "2-D cells",
            Box::new(|v| {
                v.pointer_mut("/histograms_2d/0/counts")
                    .unwrap()
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
        ),
        (
            "2-D axis counts",
            Box::new(|v| set(v, "/histograms_2d/0/x/counts/0", json!(2))),
        ),
        (
            "observable",
            Box::new(|v| set(v, "/histogram_specs/0/observable", json!(9))),
        ),
        (
            "grid",
            Box::new(|v| set(v, "/grid", json!([4.0e-3, 2.0e-3]))),
        ),
        ("names", Box::new(|v| set(v, "/names", json!([])))),
        (
            "step",
            Box::new(|v| set(v, "/fingerprint/step", json!(-1.0))),
        ),
        ("t0", Box::new(|v| set(v, "/fingerprint/t0", json!(1.0)))),
        (
            "min above max",
            Box::new(|v| {
                set(v, "/moments/3/min", json!(1.0));
                set(v, "/moments/3/max", json!(0.0));
            }),
        ),
        (
            "min NaN",
            Box::new(|v| set(v, "/moments/3/min", json!("NaN"))),
        ),
        (
            "no fingerprint",
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("fingerprint");
            }),
        ),
    ];
    for (what, edit) in cases {
        match corrupted(&stats, edit) {
            Ok(s) => panic!("{what}: read back as {:?}", s.ranges()),
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    msg.contains("invalid shard")
                        || msg.contains("missing field")
                        || msg.contains("must be")
                        || msg.contains("exceeds the limit")
                        || msg.contains("spacing"),
                    "{what}: {msg}"
                );
            }
        }
    }
}

/// Two valid shards whose merged counts would pass 2^63 are refused, and the merge
/// changes nothing; in a release build these counts would otherwise wrap silently.
#[test]
fn merged_counts_are_checked() {
    use serde_json::json;
    let base = small_shard(0, 17);
    let big = |start: u64, excluded: u64| {
        corrupted(&base, |v| {
            set(v, "/ranges", json!([[start, start + 17 + excluded]]));
            set(v, "/excluded", json!(excluded));
        })
        .unwrap()
    };
    let mut a = big(0, 1 << 62);
    let b = big((1 << 62) + 17, 1 << 62);
    let before = a.clone();
    assert!(
        matches!(
            a.merge(&b),
            Err(Error::Merge(MergeError::CountOverflow { .. }))
        ),
        "{:?}",
        a.merge(&b)
    );
    assert_eq!(a, before);
}

/// The accumulators alone round-trip too, non-finite samples and empty ones included.
#[test]
fn accumulators_round_trip() {
    use geardyn::ensemble::{ExactSum, Histogram, Moments};
    let mut m = Moments::default();
    let mut e = ExactSum::default();
    for x in [1.5, -2.0, f64::INFINITY, 1e-300] {
        m.push(x);
        e.add(x);
    }
    let mut h = Histogram::new(-1.0, 1.0, 4).unwrap();
    for x in [0.5, -3.0, f64::NAN, 2.0] {
        h.push(x);
    }
    let back: Moments = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
    assert_eq!((back.non_finite(), back.mean()), (1, f64::INFINITY));
    let empty: Moments =
        serde_json::from_str(&serde_json::to_string(&Moments::default()).unwrap()).unwrap();
    assert_eq!(empty, Moments::default());
    let back: ExactSum = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
    assert_eq!(back, e);
    assert!(!back.is_finite());
    let back: Histogram = serde_json::from_str(&serde_json::to_string(&h).unwrap()).unwrap();
    assert_eq!(back, h);
    assert_eq!(back.nan(), 1);
}

/// Quantile sketches and summaries round trip; a corrupted sketch is refused with the
/// reason.
#[test]
fn sketches_and_summaries_round_trip_and_are_validated() {
    use geardyn::ensemble::{QuantileSketch, Summary};
    use serde_json::json;
    let sys = presets::ref1().unwrap();
    let config = EnsembleConfig::new(40, 0.0, &[2.0e-3, 4.0e-3], 1.0e-5)
        .unwrap()
        .seed(5)
        .quantiles(0, 0.01)
        .unwrap()
        .shard(0, 17)
        .unwrap();
    let stats = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap()
        .into_stats();
    round_trip(&stats);
    let summary = stats.summary_at("delta", 4.0e-3).unwrap();
    let text = serde_json::to_string(&summary).unwrap();
    let back: Summary = serde_json::from_str(&text).unwrap();
    assert_eq!(back, summary);
    let sketch = stats.sketch(0, 1).clone();
    let back: QuantileSketch =
        serde_json::from_str(&serde_json::to_string(&sketch).unwrap()).unwrap();
    assert_eq!(back, sketch);
    let refused = |pointer: &str, value: serde_json::Value, reason: &str| {
        let e = corrupted(&stats, |v| set(v, pointer, value))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("invalid shard") && e.contains(reason),
            "{pointer}: {e}"
        );
    };
    refused("/sketches/0/alpha", json!(2.0), "relative accuracy 2");
    refused("/quantile_specs/0/alpha", json!(0.02), "has accuracy 0.01");
    refused(
        "/quantile_specs/0/observable",
        json!(7),
        "quantile request 0",
    );
    refused("/sketches/1/zero", json!(5), "counts 22 samples");
    let store =
        |offset: i32, counts: serde_json::Value| json!({ "offset": offset, "counts": counts });
    refused(
        "/sketches/1/positive",
        store(i32::MAX - 3, json!([17])),
        "beyond",
    );
    refused(
        "/sketches/1/positive",
        store(0, json!([0, 17])),
        "first and last non-empty",
    );
    refused(
        "/sketches/1/negative",
        store(5, json!([])),
        "first and last non-empty",
    );
    refused("/sketches/0/non_finite", json!(u64::MAX), "sketch total");
    refused("/moments/0/sum_quad/specials", json!(4), "4-th powers -inf");
    let e = corrupted(&stats, |v| {
        v.pointer_mut("/sketches")
            .unwrap()
            .as_array_mut()
            .unwrap()
            .pop();
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("quantile sketches"), "{e}");
}
