//! The `mpi_ensemble` example run by `mpirun` on 2 and 3 ranks (more ranks than paths
//! included) equals one process bit for bit; a non-finite path gives every rank the same
//! error, that of one process; a configuration that differs between ranks is refused on
//! every rank. Skipped (with a message) where `mpirun` is not installed;
//! `GEARDYN_MPI_RANKS=2,3` chooses the rank counts.
#![cfg(feature = "mpi")]

mod common;

use std::process::{Command, Output};

use geardyn::ensemble::{mpi::rank_range, Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::{EulerMaruyama, Sra1};
use geardyn::presets;
use geardyn::system::State;
use geardyn::testing::BlowUp;
use rand::RngExt;

/// `mpirun`, if it runs here.
fn mpirun() -> Option<Command> {
    let ok = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("mpirun is not installed: the MPI tests are skipped");
        return None;
    }
    Some(Command::new("mpirun"))
}

/// The rank counts to test.
fn rank_counts() -> Vec<usize> {
    std::env::var("GEARDYN_MPI_RANKS")
        .ok()
        .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![2, 3])
}

/// The example on `np` ranks with `args`.
fn launch(mut mpirun: Command, np: usize, args: &[&str]) -> Output {
    mpirun
        .args([
            "-np",
            &np.to_string(),
            "--oversubscribe",
            "--allow-run-as-root",
        ])
        .arg(common::example("mpi_ensemble"))
        .args(args)
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .output()
        .unwrap()
}

/// The REF-1 ensemble of the example, in this process.
fn single(paths: u64, seed: u64) -> EnsembleStats {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-2).collect();
    let config = EnsembleConfig::new(paths, 0.0, &grid, presets::REF1_DT)
        .unwrap()
        .seed(seed)
        .histogram(0, 0.0, 2.5e-4, 50)
        .unwrap();
    let sys = presets::ref1().unwrap();
    let run = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run();
    run.unwrap().into_stats()
}

#[test]
fn ranks_equal_one_process_bit_for_bit() {
    for np in rank_counts() {
        // 40 paths, and 2 (fewer paths than ranks from 3 ranks on: empty ranges)
        for paths in [40u64, 2] {
            let out = common::temp_out(&format!("mpi-{np}-{paths}"));
            let Some(cmd) = mpirun() else { return };
            let mut args = vec!["--paths".to_string(), paths.to_string()];
            args.extend(["--seed".into(), "5".into(), "--out".into()]);
            args.push(out.display().to_string());
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = launch(cmd, np, &args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(o.status.success(), "np {np}: {stderr}");
            let text = std::fs::read_to_string(out.join("stats.json")).unwrap();
            let stats: EnsembleStats = serde_json::from_str(&text).unwrap();
            let one = single(paths, 5);
            assert_eq!(stats, one, "np {np}, {paths} paths");
            assert_eq!(text, serde_json::to_string(&one).unwrap());
            // every rank reported its own share
            for r in 0..np {
                let (a, b) = rank_range(0, paths, r, np);
                let line = format!("rank {r}/{np}: paths {a}..{b},");
                assert!(stderr.contains(&line), "np {np}: no `{line}` in {stderr}");
            }
            std::fs::remove_dir_all(&out).ok();
        }
    }
}

/// Every rank's `rank R: error: …` line, with the rank removed.
fn errors(o: &Output, np: usize) -> Vec<String> {
    let stdout = String::from_utf8_lossy(&o.stdout);
    let mut lines: Vec<(usize, String)> = stdout
        .lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("rank ")?;
            let (r, msg) = rest.split_once(": error: ")?;
            Some((r.parse().ok()?, msg.to_string()))
        })
        .collect();
    lines.sort();
    assert_eq!(
        lines.iter().map(|l| l.0).collect::<Vec<_>>(),
        (0..np).collect::<Vec<_>>(),
        "every rank reports: {stdout}"
    );
    assert!(!o.status.success());
    lines.into_iter().map(|l| l.1).collect()
}

#[test]
fn a_non_finite_path_gives_every_rank_the_error_of_one_process() {
    for np in rank_counts() {
        for seed in [1u64, 8] {
            let Some(cmd) = mpirun() else { return };
            let seed_text = seed.to_string();
            let o = launch(
                cmd,
                np,
                &["--blow-up", "--paths", "30", "--seed", &seed_text],
            );
            let got = errors(&o, np);
            // the same run in this process
            let sys = BlowUp { s: 1e-3 };
            let config = EnsembleConfig::new(30, 0.0, &[0.5, 1.0], 1.0e-3)
                .unwrap()
                .seed(seed);
            let e = Ensemble::new(&sys, EulerMaruyama, config)
                .initial_sampler(|rng| State::<1>::new(rng.random_range(0.2..1.7)))
                .run()
                .unwrap_err();
            assert!(matches!(
                e,
                geardyn::Error::Run(geardyn::RunError::NonFinitePath { .. })
            ));
            for msg in got {
                assert_eq!(msg, e.to_string(), "np {np}, seed {seed}");
            }
        }
    }
}

#[test]
fn a_configuration_that_differs_between_ranks_is_refused_everywhere() {
    for np in rank_counts() {
        let Some(cmd) = mpirun() else { return };
        let o = launch(cmd, np, &["--skew-seed", "--paths", "10"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        for msg in errors(&o, np) {
            assert_eq!(
                msg, "rank 1 runs another ensemble than rank 0: they differ in seed",
                "np {np}"
            );
        }
        // refused before any path ran: no rank reported a share
        assert!(!stderr.contains(": paths "), "{stderr}");
    }
}

/// The ranks' ranges tile the paths in rank order, differ in length by at most one, and
/// are empty only when there are more ranks than paths (no `mpirun` needed).
#[test]
fn rank_ranges_tile_the_paths() {
    for start in [0u64, 7, u64::MAX - 40] {
        for n in 0..=40u64 {
            for ranks in 1..=9usize {
                let ranges: Vec<_> = (0..ranks)
                    .map(|r| rank_range(start, start + n, r, ranks))
                    .collect();
                assert_eq!(ranges[0].0, start);
                assert_eq!(ranges[ranks - 1].1, start + n);
                assert!(ranges.windows(2).all(|w| w[0].1 == w[1].0));
                let lens: Vec<u64> = ranges.iter().map(|r| r.1 - r.0).collect();
                let (lo, hi) = (lens.iter().min().unwrap(), lens.iter().max().unwrap());
                assert!(hi - lo <= 1, "{lens:?}");
                assert_eq!(
                    lens.contains(&0),
                    n < ranks as u64,
                    "{n} paths, {ranks} ranks"
                );
            }
        }
    }
    // the largest ranges: no overflow
    assert_eq!(rank_range(0, u64::MAX, 1, 2), (u64::MAX / 2, u64::MAX));
}
