//! Run one shard of an ensemble and write its statistics to a file, or merge shard files.
//! Any batch scheduler can run the shards as separate processes (or machines): the merged
//! statistics are bit-identical to one run over all paths.
//!
//! ```text
//! cargo run --release --features serde --example shard -- --paths 1000 --range 0 400 --out a.json
//! cargo run --release --features serde --example shard -- --paths 1000 --range 400 1000 --out b.json
//! cargo run --release --features serde --example shard -- --merge a.json b.json
//! ```
//!
//! The problem is REF-1 (SRA1, step 1e-6) with statistics at 10, 20, …, 50 ms.

use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;

/// The configuration every shard of this run shares.
pub fn config(paths: u64, seed: u64) -> geardyn::Result<EnsembleConfig> {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-2).collect();
    EnsembleConfig::new(paths, 0.0, &grid, presets::REF1_DT)
        .map(|c| c.seed(seed))?
        .histogram(0, 0.0, 2.5e-4, 50)
}

fn run_shard(paths: u64, seed: u64, a: u64, b: u64) -> geardyn::Result<EnsembleStats> {
    let sys = presets::ref1()?;
    let config = config(paths, seed)?.shard(a, b)?;
    let stats = Ensemble::new(&sys, Sra1, config)
        .initial_state(State::<2>::zeros())
        .run()?
        .into_stats();
    Ok(stats)
}

const USAGE: &str =
    "usage: shard --out FILE [--paths N] [--seed S] [--range A B] | shard --merge FILE...";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return Ok(());
    }
    if !args.iter().any(|a| a == "--merge") {
        let mut i = 0;
        while i < args.len() {
            let takes = match args[i].as_str() {
                "--out" | "--paths" | "--seed" => 1,
                "--range" => 2,
                other => {
                    eprintln!("unknown flag {other}\n{USAGE}");
                    std::process::exit(2);
                }
            };
            i += 1 + takes;
        }
    }
    let value = |flag: &str| -> Option<&str> {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map(String::as_str)
    };
    if let Some(i) = args.iter().position(|a| a == "--merge") {
        let mut merged: Option<EnsembleStats> = None;
        for file in &args[i + 1..] {
            let stats: EnsembleStats = serde_json::from_str(&std::fs::read_to_string(file)?)?;
            match merged.as_mut() {
                None => merged = Some(stats),
                Some(m) => m.merge(&stats)?,
            }
        }
        let m = merged.ok_or("--merge needs at least one file")?;
        let last = m.grid().len() - 1;
        let x = m.moments(0, last);
        println!(
            "{{\"paths\":{},\"ranges\":{:?},\"mean_x\":{:e},\"std_x\":{:e}}}",
            m.paths(),
            m.ranges(),
            x.mean(),
            x.std()
        );
        return Ok(());
    }
    let paths: u64 = value("--paths").unwrap_or("1000").parse()?;
    let seed: u64 = value("--seed").unwrap_or("1").parse()?;
    let (a, b) = match args.iter().position(|a| a == "--range") {
        Some(i) => (
            args.get(i + 1).ok_or("--range a b")?.parse()?,
            args.get(i + 2).ok_or("--range a b")?.parse()?,
        ),
        None => (0, paths),
    };
    let out = value("--out").ok_or("--out FILE is required")?;
    let stats = run_shard(paths, seed, a, b)?;
    std::fs::write(out, serde_json::to_string(&stats)?)?;
    eprintln!("shard {a}..{b} of {paths}: wrote {out}");
    Ok(())
}
