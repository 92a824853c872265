//! The reference problems of `REFERENCE_PROBLEMS.md`, printed as one JSON line.
//!
//!     cargo run --release --example reference -- [--problem ref1] [--paths N] [--t-end T]
//!         [--dt DT] [--scheme em|sym_em|heun|milstein|sra1|sra3] [--threads K] [--seed S]
//!         [--outputs K] [--batch B] [--out DIR] [--full]
//!
//! The line is also written to `reference.json` in the `--out` folder (default
//! `target/geardyn-output/reference`); `--full` runs REF-1's 10⁴ paths; `--help` lists
//! the flags.
//!
//! `--problem ref1-family` is REF-1 with a random damping coefficient, drawn per path
//! uniformly within ±50 % of REF-1's (`Ensemble::family`; every member has REF-1's mesh
//! period, so the paths share their step times).
//!
//! `--outputs K` (default 1) keeps statistics at `K` evenly spaced times ending at `t_end`
//! (the statistics printed are those at `t_end`); `peak_rss_mb` is the process's peak
//! resident memory, which does not grow with the number of paths.
//!
//! `wall_s` covers the ensemble run only. `normals_per_s` is measured in the same process
//! just after the run: the same generator (ChaCha8, `rand_distr::StandardNormal`) on the
//! same number of threads, filling buffers of standard normals and nothing else;
//! `rng_bound_ratio = path_steps_per_s × normals_per_step / normals_per_s`.

mod support;

use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, ValueEnum};

use geardyn::ensemble::{path_rng, Ensemble, EnsembleConfig};
use geardyn::excitation::{FourierSeries, Harmonic, RandomParameter, WhiteNoise};
use geardyn::integrate::sde::{
    EulerMaruyama, Milstein, SdeScheme, Sra1, Sra3, StochasticHeun, SymplecticEuler,
};
use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
use geardyn::presets;
use geardyn::system::{Family, LoadInput, LoadNoise, State, SystemFamily, WenYang};
use rand_distr::{Distribution, StandardNormal};
use support::cli::Common;

struct Args {
    problem: String,
    paths: u64,
    t_end: f64,
    dt: f64,
    scheme: String,
    kind: Scheme,
    threads: usize,
    seed: u64,
    outputs: usize,
    batch: Option<usize>,
    out: PathBuf,
}

/// The reference problems of REFERENCE_PROBLEMS.md, printed as one JSON line.
#[derive(Parser, Debug)]
#[command(name = "reference")]
struct Cli {
    #[command(flatten)]
    common: Common,
    /// The problem
    #[arg(long, value_enum, default_value_t = Problem::Ref1)]
    problem: Problem,
    /// End time in s [default: REF-1's]
    #[arg(long, value_name = "T", value_parser = support::cli::positive)]
    t_end: Option<f64>,
    /// Step in s [default: REF-1's]
    #[arg(long, value_name = "DT", value_parser = support::cli::positive)]
    dt: Option<f64>,
    /// The scheme
    #[arg(long, value_enum, default_value_t = Scheme::Em)]
    scheme: Scheme,
    /// Worker threads [default: the available parallelism]
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    threads: Option<u64>,
    /// Statistics at K evenly spaced times ending at the end time
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    outputs: u64,
    /// Paths per batch [default: the ensemble's]
    #[arg(long, value_name = "B", value_parser = clap::value_parser!(u64).range(1..))]
    batch: Option<u64>,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Problem {
    /// REF-1
    #[value(name = "ref1")]
    Ref1,
    /// REF-1 with a random damping coefficient per path
    #[value(name = "ref1-family")]
    Ref1Family,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Scheme {
    /// Euler–Maruyama
    #[value(name = "em")]
    Em,
    /// Symplectic Euler
    #[value(name = "sym_em")]
    SymEm,
    /// Stochastic Heun
    #[value(name = "heun")]
    Heun,
    /// Milstein
    #[value(name = "milstein")]
    Milstein,
    /// SRA1
    #[value(name = "sra1")]
    Sra1,
    /// SRA3
    #[value(name = "sra3")]
    Sra3,
}

fn parse() -> Args {
    let cli = Cli::parse();
    fn name(v: &impl ValueEnum) -> String {
        v.to_possible_value()
            .map_or(String::new(), |p| p.get_name().to_string())
    }
    Args {
        problem: name(&cli.problem),
        // --full: REF-1's 10⁴ paths
        paths: cli.common.paths_or(2000, 10_000),
        t_end: cli.t_end.unwrap_or(presets::REF1_T_END),
        dt: cli.dt.unwrap_or(presets::REF1_DT),
        scheme: name(&cli.scheme),
        kind: cli.scheme,
        threads: cli.threads.map_or_else(
            || std::thread::available_parallelism().map_or(1, |n| n.get()),
            |k| k as usize,
        ),
        seed: cli.common.seed_or(1),
        outputs: cli.outputs as usize,
        batch: cli.batch.map(|b| b as usize),
        out: cli.common.out_dir("reference"),
    }
}

struct Run {
    wall: f64,
    steps: u64,
    normals_per_step: u64,
    mean_x: f64,
    std_x: f64,
    mean_v: f64,
    std_v: f64,
}

fn run<Sch: SdeScheme + Send + Sync>(a: &Args, scheme: Sch) -> geardyn::Result<Run> {
    let sys = presets::ref1()?;
    let k = a.outputs.max(1);
    let grid: Vec<f64> = (1..=k).map(|i| a.t_end * i as f64 / k as f64).collect();
    let mut config = EnsembleConfig::new(a.paths, 0.0, &grid, a.dt)?
        .seed(a.seed)
        .threads(a.threads)?;
    if let Some(b) = a.batch {
        config = config.batch_size(b)?;
    }
    let family = ref1_family()?;
    let ensemble = if a.problem == "ref1-family" {
        Ensemble::family(&family, scheme, config)
    } else {
        Ensemble::new(&sys, scheme, config)
    }
    .initial_state(State::<2>::zeros());
    let start = Instant::now();
    let result = ensemble.run()?;
    let wall = start.elapsed().as_secs_f64();
    let s = result.stats();
    let last = grid.len() - 1;
    Ok(Run {
        wall,
        steps: (a.t_end / a.dt).round() as u64,
        normals_per_step: if Sch::NEEDS_I10 { 2 } else { 1 },
        mean_x: s.moments(0, last).mean(),
        std_x: s.moments(0, last).std(),
        mean_v: s.moments(1, last).mean(),
        std_v: s.moments(1, last).std(),
    })
}

/// REF-1 with its damping coefficient drawn per path from `U(0.5 c, 1.5 c)`.
fn ref1_family() -> geardyn::Result<impl SystemFamily<System = Ref1> + Sync> {
    let damping =
        RandomParameter::uniform(0.5 * presets::REF1_DAMPING, 1.5 * presets::REF1_DAMPING)?;
    Ok(Family::new(move |rng: &mut dyn rand::Rng| {
        let k = SquareWave::new(
            presets::REF1_K_DOUBLE,
            presets::REF1_K_SINGLE,
            presets::REF1_MESH_PERIOD,
            presets::REF1_DOUBLE_FRACTION,
        )?;
        let load = FourierSeries::cosine(
            presets::REF1_F0,
            &[Harmonic::new(presets::REF1_F1, presets::REF1_OMEGA, 0.0)?],
        )?;
        Ok(WenYang::new(
            k,
            ViscousDamping::new(damping.sample(rng))?,
            Backlash::new(presets::REF1_BACKLASH)?,
            load,
        )
        .with_noise(WhiteNoise::from_intensity(presets::REF1_INTENSITY)?))
    }))
}

/// REF-1's system type.
type Ref1 = LoadNoise<WenYang<SquareWave, FourierSeries>>;

/// Peak resident memory of this process in MB (Linux; NaN elsewhere).
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Standard normals per second from ChaCha8 on `threads` threads, filling buffers.
fn normals_per_second(threads: usize, per_thread: usize) -> f64 {
    let start = Instant::now();
    std::thread::scope(|scope| {
        for k in 0..threads {
            scope.spawn(move || {
                let mut rng = path_rng(12345, k as u64);
                let mut buf = vec![0.0f64; 4096];
                let mut acc = 0.0;
                for _ in 0..per_thread / buf.len() {
                    for x in buf.iter_mut() {
                        *x = StandardNormal.sample(&mut rng);
                    }
                    acc += buf[17];
                }
                std::hint::black_box(acc);
            });
        }
    });
    (threads * (per_thread / 4096) * 4096) as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let a = parse();
    let r = match a.kind {
        Scheme::Em => run(&a, EulerMaruyama),
        Scheme::SymEm => run(&a, SymplecticEuler::new(1)),
        Scheme::Heun => run(&a, StochasticHeun),
        Scheme::Milstein => run(&a, Milstein),
        Scheme::Sra1 => run(&a, Sra1),
        Scheme::Sra3 => run(&a, Sra3),
    };
    let r = match r {
        Ok(r) => r,
        Err(e) => {
            eprintln!("reference: {e}");
            std::process::exit(1);
        }
    };
    let path_steps = a.paths as f64 * r.steps as f64;
    let path_steps_per_s = path_steps / r.wall;
    let normals = normals_per_second(a.threads, 1 << 25);
    let ratio = path_steps_per_s * r.normals_per_step as f64 / normals;
    let line = format!(
        "{{\"problem\":\"{}\",\"scheme\":\"{}\",\"paths\":{},\"steps\":{},\"threads\":{},\
\"wall_s\":{:.4},\"path_steps_per_s\":{:.4e},\"normals_per_step\":{},\"normals_per_s\":{:.4e},\
\"rng_bound_ratio\":{:.3},\"outputs\":{},\"peak_rss_mb\":{:.1},\"mean_x\":{:.6e},\"std_x\":{:.6e},\"mean_v\":{:.6e},\"std_v\":{:.6e}}}",
        a.problem,
        a.scheme,
        a.paths,
        r.steps,
        a.threads,
        r.wall,
        path_steps_per_s,
        r.normals_per_step,
        normals,
        ratio,
        a.outputs.max(1),
        peak_rss_mb(),
        r.mean_x,
        r.std_x,
        r.mean_v,
        r.std_v
    );
    println!("{line}");
    let file = a.out.join("reference.json");
    if let Err(e) = std::fs::create_dir_all(&a.out).and_then(|()| std::fs::write(&file, &line)) {
        eprintln!("reference: {}: {e}", file.display());
        std::process::exit(1);
    }
}
