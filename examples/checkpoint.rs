//! A long ensemble that survives being stopped: the REF-1 ensemble run in chunks, the
//! merged statistics of the chunks done written to a checkpoint file after each
//! (atomically); started again, it runs only the missing paths, and the final statistics
//! are bit-identical to one uninterrupted run (`docs/distributed.md`).
//!
//! ```text
//! cargo run --release --features serde --example checkpoint -- --paths 4000 --every 200
//! # stop it (Ctrl-C, a scheduler's time limit), then the same command again resumes
//! ```
//!
//! The checkpoint is `checkpoint.json` in the `--out` folder (default
//! `target/geardyn-output/checkpoint`, or `--checkpoint FILE`); the final statistics go to
//! `stats.json` beside it. The problem is REF-1 (SRA1, step 1e-6) with statistics at
//! 1, 2, …, 5 ms.

mod support;

use std::path::PathBuf;

use clap::Parser;
use geardyn::ensemble::{Checkpoint, Ensemble, EnsembleConfig};
use geardyn::integrate::sde::Sra1;
use geardyn::presets;
use geardyn::system::State;
use support::cli::Common;

/// The configuration of the run.
pub fn config(paths: u64, seed: u64) -> geardyn::Result<EnsembleConfig> {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-3).collect();
    EnsembleConfig::new(paths, 0.0, &grid, presets::REF1_DT)
        .map(|c| c.seed(seed).batch_size(32))??
        .histogram(0, 0.0, 2.5e-4, 50)
}

/// The REF-1 ensemble, checkpointed.
#[derive(Parser, Debug)]
#[command(name = "checkpoint")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Paths per chunk: a checkpoint is written after each
    #[arg(long, default_value_t = 200, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// The checkpoint file [default: checkpoint.json in the --out folder]
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    let paths = cli.common.paths_or(4000, 40_000);
    let seed = cli.common.seed_or(1);
    let dir = cli.common.out_dir("checkpoint");
    std::fs::create_dir_all(&dir)?;
    let file = cli
        .checkpoint
        .unwrap_or_else(|| dir.join("checkpoint.json"));
    let checkpoint = Checkpoint::new(&file).every_paths(cli.every)?;
    let sys = presets::ref1()?;
    let ensemble =
        Ensemble::new(&sys, Sra1, config(paths, seed)?).initial_state(State::<2>::zeros());
    if let Some(done) = checkpoint.read(&ensemble)? {
        eprintln!("resuming {}: {} paths done", file.display(), done.paths());
    }
    let stats = checkpoint.run(ensemble)?;
    std::fs::write(dir.join("stats.json"), serde_json::to_string(&stats)?)?;
    let x = stats.moments(0, stats.grid().len() - 1);
    println!(
        "{{\"paths\":{},\"mean_x\":{:e},\"std_x\":{:e}}}",
        stats.paths(),
        x.mean(),
        x.std()
    );
    Ok(())
}
