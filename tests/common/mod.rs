//! Shared by the integration tests: the property-test configuration and running an
//! example as a process. The small systems with exact answers are `geardyn::testing`.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// The seed every property test draws its cases from, unless `PROPTEST_RNG_SEED` is set.
pub const PROPTEST_SEED: u64 = 0x6765_6172_6479_6e01;

/// A property test's configuration: `cases` cases drawn from [`PROPTEST_SEED`], so every
/// run checks the same inputs and a failure reproduces. `PROPTEST_RNG_SEED=<u64>` and
/// `PROPTEST_CASES=<n>` in the environment explore other or more inputs; the allowance
/// of rejected inputs grows with the cases.
pub fn prop_config(cases: u32) -> proptest::test_runner::Config {
    // `default()` reads the PROPTEST_* variables
    let mut config = proptest::test_runner::Config::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        config.cases = cases;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(PROPTEST_SEED);
    }
    // filters that reject a share of the inputs must not abort a long run
    config.max_global_rejects = config.max_global_rejects.max(4 * config.cases);
    config
}

/// The built example `name`: target/<profile>/deps/<test> → target/<profile>/examples/<name>.
/// `cargo test` builds the examples before the tests.
pub fn example(name: &str) -> PathBuf {
    let mut p = std::env::current_exe().unwrap();
    p.pop();
    p.pop();
    p.push("examples");
    p.push(name);
    assert!(
        p.exists(),
        "{} is missing: run `cargo test` on all targets (it builds the examples first)",
        p.display()
    );
    p
}

/// A fresh, empty temporary folder for one test's output.
pub fn temp_out(label: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("geardyn-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    out
}

/// What a successful example run printed.
pub struct Run {
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// Wall-clock seconds.
    pub wall: f64,
}

/// Run the example `name` with `args` and `--out out`; panics with its output unless it
/// exits 0.
pub fn run_example(name: &str, args: &[&str], out: &std::path::Path) -> Run {
    let exe = example(name);
    let start = Instant::now();
    let run = Command::new(&exe)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let wall = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(
        run.status.success(),
        "{name} failed ({}):\n{stdout}\n{stderr}",
        run.status
    );
    eprintln!("{name} {}: {wall:.1} s", args.join(" "));
    Run {
        stdout,
        stderr,
        wall,
    }
}
