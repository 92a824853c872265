//! The REF-1 ensemble of `examples/shard.rs` over MPI: every rank runs its contiguous range
//! of paths, the exact statistics are reduced to rank 0 and sent back to every rank, and the
//! result is bit-identical to one process (`docs/distributed.md`).
//!
//! ```text
//! cargo build --release --features mpi,testing --example mpi_ensemble
//! mpirun -np 4 target/release/examples/mpi_ensemble --paths 1000
//! srun -n 64 target/release/examples/mpi_ensemble --full --out results
//! ```
//!
//! Rank 0 writes the statistics to `stats.json` in the `--out` folder (default
//! `target/geardyn-output/mpi_ensemble`) and prints a summary; every rank prints its share
//! and timings to standard error. On an error every rank prints the same
//! `rank R: error: …` line and exits with status 1. `--blow-up` runs a test problem whose
//! paths blow up (`dx = x² dt + s dW`, random starts); `--skew-seed` gives rank `r` the
//! seed `seed + r` (a configuration that differs between ranks, refused before any path
//! runs).

mod support;

use ::mpi::traits::Communicator;
use std::io::Write;

use clap::Parser;
use geardyn::ensemble::{mpi, Ensemble, EnsembleConfig};
use geardyn::integrate::sde::{EulerMaruyama, Sra1};
use geardyn::presets;
use geardyn::system::State;
use geardyn::testing::BlowUp;
use rand::RngExt;
use support::cli::Common;

/// The REF-1 configuration of `examples/shard.rs`.
pub fn config(paths: u64, seed: u64) -> geardyn::Result<EnsembleConfig> {
    let grid: Vec<f64> = (1..=5).map(|i| i as f64 * 1.0e-2).collect();
    EnsembleConfig::new(paths, 0.0, &grid, presets::REF1_DT)
        .map(|c| c.seed(seed))?
        .histogram(0, 0.0, 2.5e-4, 50)
}

/// The blow-up problem: `dx = x² dt + 10⁻³ dW` from `x0 ~ U(0.2, 1.7)`, observed at 0.5
/// and 1; the paths that start above 1 blow up before `t = 1`.
pub fn blow_up_config(paths: u64, seed: u64) -> geardyn::Result<EnsembleConfig> {
    Ok(EnsembleConfig::new(paths, 0.0, &[0.5, 1.0], 1.0e-3)?.seed(seed))
}

/// The REF-1 ensemble over MPI.
#[derive(Parser, Debug)]
#[command(name = "mpi_ensemble")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// Run the blow-up test problem instead of REF-1
    #[arg(long)]
    blow_up: bool,
    /// Give rank r the seed seed + r (to see the configurations refused)
    #[arg(long)]
    skew_seed: bool,
}

fn main() {
    let cli = Cli::parse();
    let Some(universe) = ::mpi::initialize() else {
        eprintln!("MPI could not be initialised");
        std::process::exit(1);
    };
    let world = universe.world();
    let (rank, size) = (world.rank(), world.size());
    // --full: the 10⁴ paths of REF-1's reference statistics
    let paths = cli.common.paths_or(1000, 10_000);
    let seed = cli.common.seed_or(1) + if cli.skew_seed { rank as u64 } else { 0 };
    let result = if cli.blow_up {
        let sys = BlowUp { s: 1e-3 };
        blow_up_config(paths, seed).and_then(|c| {
            let e = Ensemble::new(&sys, EulerMaruyama, c)
                .initial_sampler(|rng| State::<1>::new(rng.random_range(0.2..1.7)));
            mpi::run(e, &world)
        })
    } else {
        let sys = presets::ref1();
        sys.and_then(|sys| {
            let c = config(paths, seed)?;
            mpi::run(
                Ensemble::new(&sys, Sra1, c).initial_state(State::<2>::zeros()),
                &world,
            )
        })
    };
    let run = match result {
        Ok(run) => run,
        Err(e) => {
            let _ = std::io::stdout().write_all(format!("rank {rank}: error: {e}\n").as_bytes());
            drop(universe);
            std::process::exit(1);
        }
    };
    let (a, b) = run.range();
    // one write, so that the ranks' lines do not interleave
    let line = format!(
        "rank {rank}/{size}: paths {a}..{b}, run {:.3} s, reduction {:.6} s, {} bytes\n",
        run.run_seconds(),
        run.reduce_seconds(),
        run.bytes()
    );
    let _ = std::io::stderr().write_all(line.as_bytes());
    if rank == 0 {
        let dir = cli.common.out_dir("mpi_ensemble");
        let written = std::fs::create_dir_all(&dir).and_then(|()| {
            let text = serde_json::to_string(run.stats()).map_err(std::io::Error::other)?;
            std::fs::write(dir.join("stats.json"), text)
        });
        if let Err(e) = written {
            eprintln!("cannot write {}: {e}", dir.display());
            std::process::exit(1);
        }
        let m = run.stats();
        let last = m.grid().len() - 1;
        let x = m.moments(0, last);
        println!(
            "{{\"ranks\":{size},\"paths\":{},\"ranges\":{:?},\"mean_x\":{:e},\"std_x\":{:e}}}",
            m.paths(),
            m.ranges(),
            x.mean(),
            x.std()
        );
    }
}
