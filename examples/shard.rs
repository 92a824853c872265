//! Run one shard of an ensemble and write its statistics to a file, or merge shard files.
//! Any batch scheduler can run the shards as separate processes (or machines): the merged
//! statistics are bit-identical to one run over all paths.
//!
//! ```text
//! cargo run --release --features serde --example shard -- --paths 1000 --range 0 400 --out s
//! cargo run --release --features serde --example shard -- --paths 1000 --range 400 1000 --out s
//! cargo run --release --features serde --example shard -- --merge s/shard-0-400.json s/shard-400-1000.json
//! ```
//!
//! A shard of paths `A..B` is written to `shard-A-B.json` in the `--out` folder (default
//! `target/geardyn-output/shard`); `--help` lists the flags.
//!
//! The problem is REF-1 (SRA1, step 1e-6) with statistics at 10, 20, …, 50 ms.

mod support;

use std::path::PathBuf;

use clap::Parser;
use geardyn::ensemble::{Ensemble, EnsembleConfig, EnsembleStats};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;
use support::cli::Common;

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

/// One shard of the REF-1 ensemble written to a file, or shard files merged.
#[derive(Parser, Debug)]
#[command(name = "shard")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// The paths of this shard, `A B` (paths A..B of --paths) [default: all]
    #[arg(long, num_args = 2, value_names = ["A", "B"], conflicts_with = "merge")]
    range: Option<Vec<u64>>,
    /// Merge these shard files and print the merged statistics
    #[arg(long, num_args = 1.., value_name = "FILE")]
    merge: Option<Vec<PathBuf>>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    if let Some(files) = &cli.merge {
        let mut merged: Option<EnsembleStats> = None;
        for file in files {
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
    // --full: the 10⁴ paths of REF-1's reference statistics
    let paths = cli.common.paths_or(1000, 10_000);
    let seed = cli.common.seed_or(1);
    let (a, b) = match cli.range.as_deref() {
        Some(&[a, b]) => (a, b),
        _ => (0, paths),
    };
    let dir = cli.common.out_dir("shard");
    std::fs::create_dir_all(&dir)?;
    let out = dir.join(format!("shard-{a}-{b}.json"));
    let stats = run_shard(paths, seed, a, b)?;
    std::fs::write(&out, serde_json::to_string(&stats)?)?;
    eprintln!("shard {a}..{b} of {paths}: wrote {}", out.display());
    Ok(())
}
