//! Shared by the tests that run an example as a process.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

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
