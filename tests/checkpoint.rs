//! Checkpoint and resume: a child process killed at random points and started again ends
//! with the bits of one uninterrupted run; a run stopped in-process resumes to the same
//! bits; truncated, corrupted or foreign checkpoints are refused with named errors.
#![cfg(feature = "serde")]

mod common;

use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use geardyn::ensemble::{Checkpoint, Control, Ensemble, EnsembleConfig, EnsembleStats, Every};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;
use geardyn::{DataError, Error, MergeError};

/// The configuration of `examples/checkpoint.rs`.
fn example_config(paths: u64, seed: u64) -> EnsembleConfig {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-3).collect();
    EnsembleConfig::new(paths, 0.0, &grid, presets::REF1_DT)
        .unwrap()
        .seed(seed)
        .batch_size(32)
        .unwrap()
        .histogram(0, 0.0, 2.5e-4, 50)
        .unwrap()
}

fn whole(config: EnsembleConfig) -> EnsembleStats {
    let sys = presets::ref1().unwrap();
    let run = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run();
    run.unwrap().into_stats()
}

/// A small LCG (Knuth's MMIX constants): the kill times, the same on every run.
struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn a_child_killed_at_random_points_resumes_to_the_bits_of_one_run() {
    let exe = common::example("checkpoint");
    let (paths, seed) = (240u64, 4u64);
    let args = |out: &std::path::Path| {
        let mut c = Command::new(&exe);
        c.args(["--paths", &paths.to_string(), "--seed", &seed.to_string()])
            .args(["--every", "8", "--out"])
            .arg(out)
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        c
    };
    // an uninterrupted child: its duration sets the kill times
    let plain = common::temp_out("checkpoint-plain");
    let t = Instant::now();
    assert!(args(&plain).status().unwrap().success());
    let duration = t.elapsed();
    let reference = std::fs::read_to_string(plain.join("stats.json")).unwrap();

    let out = common::temp_out("checkpoint-killed");
    let file = out.join("checkpoint.json");
    let mut rng = Lcg(0x6765_6172);
    let mut progress = Vec::new();
    // five kills, and up to five more, later, while none has come after a chunk (a
    // machine slower than during the uninterrupted run)
    for kill in 0..10 {
        if kill >= 5 && progress.last() > Some(&0) {
            break;
        }
        let late = if kill >= 5 { 0.5 } else { 0.0 };
        let mut child = args(&out).spawn().unwrap();
        let wait = duration.mul_f64(0.1 + late + 0.4 * rng.uniform());
        std::thread::sleep(wait);
        child.kill().ok();
        child.wait().unwrap();
        // whatever the moment, the checkpoint is the previous one or the new one, whole
        let sys = presets::ref1().unwrap();
        let ensemble = Ensemble::new(&sys, Sra1, example_config(paths, seed))
            .initial_state(State::<2>::zeros());
        let done = Checkpoint::new(&file).read(&ensemble).unwrap();
        progress.push(done.map_or(0, |s| s.paths()));
    }
    eprintln!("paths in the checkpoint after each kill: {progress:?}");
    // the run went forward
    assert!(progress.windows(2).all(|w| w[0] <= w[1]), "{progress:?}");
    assert!(
        *progress.last().unwrap() > 0,
        "no kill came after a chunk: {progress:?}"
    );
    assert!(args(&out).status().unwrap().success());
    let resumed = std::fs::read_to_string(out.join("stats.json")).unwrap();
    assert_eq!(resumed, reference, "killed at {progress:?} paths");
    let stats: EnsembleStats = serde_json::from_str(&resumed).unwrap();
    assert_eq!(stats, whole(example_config(paths, seed)));
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_dir_all(&plain).ok();
}

/// A small run: 24 paths of REF-1 to 2 ms, one batch per chunk of 8.
fn small(seed: u64) -> EnsembleConfig {
    EnsembleConfig::new(24, 0.0, &[1.0e-3, 2.0e-3], 1.0e-5)
        .unwrap()
        .seed(seed)
        .batch_size(8)
        .unwrap()
        .histogram(0, 0.0, 2.5e-4, 10)
        .unwrap()
        .quantiles(0, 0.01)
        .unwrap()
}

/// Run `config` checkpointed to `file`, cancelled in the chunk `cancel_at` (1-based) if
/// given.
fn checkpointed(
    checkpoint: &Checkpoint,
    config: EnsembleConfig,
    cancel_at: Option<u64>,
) -> geardyn::Result<EnsembleStats> {
    let sys = presets::ref1().unwrap();
    let calls = AtomicU64::new(0);
    let ensemble = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .observer(Every(1), |_| {
            let k = calls.fetch_add(1, Ordering::Relaxed) + 1;
            if Some(k) == cancel_at {
                Control::Cancel
            } else {
                Control::Continue
            }
        });
    checkpoint.run(ensemble)
}

fn read(checkpoint: &Checkpoint, config: EnsembleConfig) -> geardyn::Result<Option<EnsembleStats>> {
    let sys = presets::ref1().unwrap();
    let ensemble = Ensemble::new(&sys, Sra1, config).initial_state(State::<2>::zeros());
    checkpoint.read(&ensemble)
}

#[test]
fn a_stopped_run_resumes_to_the_same_bits_and_runs_only_the_missing_paths() {
    let dir = common::temp_out("checkpoint-resume");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("c.json");
    let checkpoint = Checkpoint::new(&file).every_paths(8).unwrap();
    let one = whole(small(3));
    // stopped in the third chunk: the first two are in the checkpoint
    assert!(checkpointed(&checkpoint, small(3), Some(3)).is_err());
    let done = read(&checkpoint, small(3)).unwrap().unwrap();
    assert_eq!(done.ranges(), &[(0, 16)]);
    // resumed: one chunk runs (one observer call), the bits are those of one run
    let calls = AtomicU64::new(0);
    let sys = presets::ref1().unwrap();
    let ensemble = Ensemble::new(&sys, Sra1, small(3))
        .initial_state(State::<2>::zeros())
        .observer(Every(1), |_| {
            calls.fetch_add(1, Ordering::Relaxed);
            Control::Continue
        });
    let resumed = checkpoint.run(ensemble).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 1);
    assert_eq!(resumed, one);
    let (a, b) = (resumed.moments(0, 1), one.moments(0, 1));
    assert_eq!(a.std().to_bits(), b.std().to_bits());
    // a complete checkpoint: nothing runs, the same statistics
    assert_eq!(checkpointed(&checkpoint, small(3), Some(1)).unwrap(), one);

    // every 10⁹ seconds: written only at the end, so a stopped run leaves no file
    let late = Checkpoint::new(dir.join("late.json"))
        .every_paths(8)
        .unwrap()
        .every_seconds(1e9)
        .unwrap();
    assert!(checkpointed(&late, small(3), Some(2)).is_err());
    assert!(!late.path().exists());
    assert_eq!(checkpointed(&late, small(3), None).unwrap(), one);
    assert!(late.path().exists());
    assert!(Checkpoint::new(&file).every_paths(0).is_err());
    assert!(Checkpoint::new(&file).every_seconds(f64::NAN).is_err());
    assert!(Checkpoint::new(&file).every_seconds(-1.0).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn truncated_corrupted_and_foreign_checkpoints_are_refused_by_name() {
    let dir = common::temp_out("checkpoint-corrupt");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("c.json");
    let checkpoint = Checkpoint::new(&file).every_paths(8).unwrap();
    assert!(checkpointed(&checkpoint, small(3), Some(2)).is_err());
    let text = std::fs::read(&file).unwrap();
    assert!(read(&checkpoint, small(3)).unwrap().is_some());

    let write = |bytes: &[u8]| std::fs::write(&file, bytes).unwrap();
    let parse_error = |e: &Error| {
        matches!(
            e,
            Error::Data(DataError::Parse { .. } | DataError::Unreadable { .. })
        )
    };
    // truncated anywhere: a parse error, and nothing runs
    for cut in [0, 1, text.len() / 3, text.len() / 2, text.len() - 1] {
        write(&text[..cut]);
        let e = read(&checkpoint, small(3)).unwrap_err();
        assert!(parse_error(&e), "cut at {cut}: {e}");
        // the parser's error is the source, whole
        let json =
            std::error::Error::source(&e).and_then(|s| s.downcast_ref::<serde_json::Error>());
        assert!(
            json.is_some_and(|j| j.is_eof() || j.is_syntax()),
            "cut at {cut}: {e}"
        );
        let e = checkpointed(&checkpoint, small(3), None).unwrap_err();
        assert!(parse_error(&e), "cut at {cut}: {e}");
    }
    // bytes overwritten at 40 places: refused by name or, where the change is in
    // whitespace-free text that still reads, read as what it says — never a panic
    let mut rng = Lcg(11);
    for _ in 0..40 {
        let mut bytes = text.clone();
        let at = (rng.uniform() * bytes.len() as f64) as usize;
        bytes[at] = b"x9{\"]0-"[(rng.uniform() * 7.0) as usize];
        write(&bytes);
        match read(&checkpoint, small(3)) {
            Ok(_) => {}
            Err(e) => assert!(
                parse_error(&e) || matches!(e, Error::Merge(_)),
                "byte {at}: {e}"
            ),
        }
    }
    // a sum of the statistics edited: the statistics' own validation
    let mut doc: serde_json::Value = serde_json::from_slice(&text).unwrap();
    doc["stats"]["excluded"] = serde_json::json!(5);
    write(doc.to_string().as_bytes());
    let e = read(&checkpoint, small(3)).unwrap_err();
    assert!(
        parse_error(&e) && e.to_string().contains("invalid shard"),
        "{e}"
    );
    // another format
    let mut doc: serde_json::Value = serde_json::from_slice(&text).unwrap();
    doc["format"] = serde_json::json!("geardyn checkpoint 0");
    write(doc.to_string().as_bytes());
    let e = read(&checkpoint, small(3)).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Data(DataError::Parse {
                what: "checkpoint format",
                ..
            })
        ),
        "{e}"
    );
    // another run: refused with what differs, before anything runs
    write(&text);
    let mismatch = |config: EnsembleConfig| match read(&checkpoint, config) {
        Err(Error::Merge(MergeError::ShardMismatch { what })) => what,
        other => panic!("{other:?}"),
    };
    assert_eq!(mismatch(small(4)), "seed");
    assert_eq!(mismatch(small(3).tag("v2")), "tag");
    assert_eq!(mismatch(small(3).shard(0, 16).unwrap()), "paths");
    assert_eq!(
        mismatch(small(3).non_finite(geardyn::ensemble::NonFinitePolicy::Exclude)),
        "non-finite policy"
    );
    let sys = presets::ref1().unwrap();
    let e = checkpoint
        .read(&Ensemble::new(&sys, Sra1, small(3)).initial_state(State::<2>::new(1e-5, 0.0)))
        .unwrap_err();
    assert_eq!(
        e,
        Error::Merge(MergeError::ShardMismatch {
            what: "initial state"
        })
    );
    // the identity edited to match another run while its statistics are of this one
    let mut doc: serde_json::Value = serde_json::from_slice(&text).unwrap();
    doc["identity"][0][1] = serde_json::json!("4");
    write(doc.to_string().as_bytes());
    assert_eq!(mismatch(small(4)), "seed");
    // the intact file still resumes to the bits of one run
    write(&text);
    assert_eq!(
        checkpointed(&checkpoint, small(3), None).unwrap(),
        whole(small(3))
    );
    // a folder that does not exist: a named error when writing
    let nowhere = Checkpoint::new(dir.join("missing").join("c.json"));
    let e = checkpointed(&nowhere, small(3), None).unwrap_err();
    assert!(
        matches!(e, Error::Run(geardyn::RunError::Checkpoint { .. })),
        "{e}"
    );
    // the operating system's error is the source, whole
    let io = std::error::Error::source(&e)
        .and_then(|s| s.downcast_ref::<std::io::Error>())
        .expect("an io::Error source");
    assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    assert_eq!(e.clone(), e);
    std::fs::remove_dir_all(&dir).ok();
}
