//! Observed strong and weak orders of every SDE scheme on one problem, on the same
//! Brownian paths.
//!
//! Problem (`smooth_oscillator`): `x' = v, v' = −0.3 v − x − x³ + 0.5 cos t + 0.5 ξ`,
//! `x(0) = 0.5, v(0) = 0`, up to `T = 2`. Each path is a stored fine Brownian path
//! (`T/4096`, exact `ΔW` and `I_(1,0)`); the reference is SRA1 on that fine grid; the
//! schemes run on the coarse grids `T/256 … T/16` with the exactly aggregated increments.
//!
//! * strong order: least-squares slope of log RMS `|x_h(T) − x_ref(T)|` vs log h;
//! * weak order: slope of log `|E x_h(T)² − E x_ref(T)²|` vs log h, estimated on the same
//!   paths (coupled, so the Monte Carlo error of the *difference* is small), over the step
//!   sizes whose weak error exceeds 3 standard errors (how many is printed; `null` when
//!   fewer than 2 are resolved — the scheme's weak error is then below the noise).
//!
//! Prints a Markdown table and, last, one JSON line.
//!
//! ```text
//! cargo run --release --example convergence -- --paths 2000 --seed 1
//! ```
//!
//! The JSON line is also written to `convergence.json` in the `--out` folder (default
//! `target/geardyn-output/convergence`); `--full` runs 10⁴ paths; `--help` lists the flags.

mod support;

use clap::Parser;
use geardyn::integrate::sde::{
    solve_on_path, BrownianPath, EulerMaruyama, Milstein, SdeScheme, Sra1, Sra3, StochasticHeun,
    SymplecticEuler,
};
use geardyn::system::State;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use geardyn::testing::SmoothOscillator;
use support::cli::Common;

const T_END: f64 = 2.0;
const FINE: usize = 4096;
const FACTORS: [usize; 5] = [16, 32, 64, 128, 256];

fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

struct Row {
    name: &'static str,
    strong_order: f64,
    strong_errors: Vec<f64>,
    /// Slope over the step sizes whose weak error exceeds 3 SE (`None` if fewer than 2).
    weak_order: Option<f64>,
    weak_points: usize,
    weak_errors: Vec<f64>,
    weak_se: Vec<f64>,
}

fn study<Sch: SdeScheme>(scheme: Sch, paths: &[BrownianPath<1>], reference: &[f64]) -> Row {
    let sys = SmoothOscillator;
    let x0 = State::<2>::new(0.5, 0.0);
    let n = paths.len() as f64;
    let hs: Vec<f64> = FACTORS
        .iter()
        .map(|&f| f as f64 * T_END / FINE as f64)
        .collect();
    let mut strong = Vec::new();
    let mut weak = Vec::new();
    let mut weak_se = Vec::new();
    for &f in &FACTORS {
        let mut sq = 0.0;
        let mut d_sum = 0.0;
        let mut d_sq = 0.0;
        for (p, r) in paths.iter().zip(reference) {
            let x = solve_on_path(&scheme, &sys, x0, p, f)
                .expect("the smooth oscillator stays finite")
                .x[FINE / f][0];
            sq += (x - r) * (x - r);
            let d = x * x - r * r;
            d_sum += d;
            d_sq += d * d;
        }
        strong.push((sq / n).sqrt());
        let mean = d_sum / n;
        let var = (d_sq / n - mean * mean) * n / (n - 1.0);
        weak.push(mean.abs());
        weak_se.push((var / n).sqrt());
    }
    let resolved: Vec<usize> = (0..hs.len())
        .filter(|&k| weak[k] > 3.0 * weak_se[k])
        .collect();
    let weak_order = if resolved.len() >= 2 {
        let x: Vec<f64> = resolved.iter().map(|&k| hs[k]).collect();
        let y: Vec<f64> = resolved.iter().map(|&k| weak[k]).collect();
        Some(slope(&x, &y))
    } else {
        None
    };
    Row {
        name: Sch::NAME,
        strong_order: slope(&hs, &strong),
        strong_errors: strong,
        weak_order,
        weak_points: resolved.len(),
        weak_errors: weak,
        weak_se,
    }
}

/// Observed strong and weak orders of every SDE scheme on one problem.
#[derive(Parser, Debug)]
#[command(name = "convergence")]
struct Cli {
    #[command(flatten)]
    common: Common,
}

fn main() {
    let cli = Cli::parse();
    // --full: 10⁴ coupled paths
    let paths_n = cli.common.paths_or(2000, 10_000) as usize;
    let seed = cli.common.seed_or(1);
    let out = cli.common.out_dir("convergence");

    let paths: Vec<BrownianPath<1>> = (0..paths_n)
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(i as u64);
            BrownianPath::sample(0.0, T_END / FINE as f64, FINE, &mut rng).expect("valid grid")
        })
        .collect();
    let sys = SmoothOscillator;
    let x0 = State::<2>::new(0.5, 0.0);
    let reference: Vec<f64> = paths
        .iter()
        .map(|p| solve_on_path(&Sra1, &sys, x0, p, 1).expect("finite").x[FINE][0])
        .collect();

    let rows = [
        study(EulerMaruyama, &paths, &reference),
        study(SymplecticEuler::new(1), &paths, &reference),
        study(StochasticHeun, &paths, &reference),
        study(Milstein, &paths, &reference),
        study(Sra1, &paths, &reference),
        study(Sra3, &paths, &reference),
    ];

    let hs: Vec<String> = FACTORS
        .iter()
        .map(|&f| format!("{:.5}", f as f64 * T_END / FINE as f64))
        .collect();
    println!(
        "smooth oscillator, T = {T_END}, {paths_n} paths, seed {seed}; h = {}; reference SRA1 at h = T/{FINE}\n",
        hs.join(", ")
    );
    println!("| scheme | strong order | RMS error at h = T/256 | weak order (E x²) [points > 3 SE] | weak error at h = T/16 (± SE) | weak error at h = T/256 (± SE) |");
    println!("|---|---|---|---|---|---|");
    let fmt_order = |o: Option<f64>| o.map_or("–".to_string(), |v| format!("{v:.2}"));
    for r in &rows {
        let last = FACTORS.len() - 1;
        println!(
            "| {} | {:.2} | {:.2e} | {} [{}] | {:.2e} ± {:.1e} | {:.2e} ± {:.1e} |",
            r.name,
            r.strong_order,
            r.strong_errors[0],
            fmt_order(r.weak_order),
            r.weak_points,
            r.weak_errors[last],
            r.weak_se[last],
            r.weak_errors[0],
            r.weak_se[0],
        );
    }
    let schemes: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{{\"name\":\"{}\",\"strong_order\":{:.3},\"weak_order\":{},\"weak_points\":{},\"weak_error_coarse\":{:.3e},\"weak_se_coarse\":{:.3e}}}",
                r.name,
                r.strong_order,
                r.weak_order.map_or("null".to_string(), |v| format!("{v:.3}")),
                r.weak_points,
                r.weak_errors[FACTORS.len() - 1],
                r.weak_se[FACTORS.len() - 1]
            )
        })
        .collect();
    let line = format!(
        "{{\"problem\":\"smooth_oscillator\",\"paths\":{paths_n},\"seed\":{seed},\"schemes\":[{}]}}",
        schemes.join(",")
    );
    println!();
    println!("{line}");
    let file = out.join("convergence.json");
    if let Err(e) = std::fs::create_dir_all(&out).and_then(|()| std::fs::write(&file, &line)) {
        eprintln!("convergence: {}: {e}", file.display());
        std::process::exit(1);
    }
}
