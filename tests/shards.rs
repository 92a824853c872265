//! Two shards run as two processes of the `shard` example, their files merged, equal the
//! single run bit for bit.
#![cfg(feature = "serde")]

mod common;

use std::path::PathBuf;
use std::process::Command;

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;

#[test]
fn two_processes_merge_to_the_single_run() {
    let exe = common::example("shard");
    let dir = std::env::temp_dir().join(format!("geardyn-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (n, split) = (40u64, 17u64);
    let mut files = Vec::new();
    for (a, b) in [(0, split), (split, n)] {
        let file = dir.join(format!("{a}-{b}.json"));
        let status = Command::new(&exe)
            .args(["--paths", &n.to_string(), "--seed", "5", "--range"])
            .args([a.to_string(), b.to_string()])
            .arg("--out")
            .arg(&file)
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
