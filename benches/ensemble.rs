//! REF-1 (`REFERENCE_PROBLEMS.md`) through the ensemble engine, Euler–Maruyama and SRA1.
//!
//! A reduced size (1024 paths, 5 ms) keeps a criterion run short; the `reference` example
//! measures the full problem (2000 paths, 50 ms) and writes one JSON line.
//!
//! `ref1_first_passage`: the first passage of δ over a level, watched at every step
//! (2000 output times), by the run of the default statistics (`statistics`) and by an
//! [`Exceedance`] alone (`exceedance`); `docs/performance.md` has the figures.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geardyn::ensemble::{Ensemble, EnsembleConfig, Exceedance};
use geardyn::integrate::sde::{EulerMaruyama, SdeScheme, Sra1};
use geardyn::presets;
use geardyn::system::State;

const PATHS: u64 = 1024;
const T_END: f64 = 5.0e-3;

fn run<Sch: SdeScheme + Send + Sync>(scheme: Sch) -> f64 {
    let sys = presets::ref1().unwrap();
    let config = EnsembleConfig::new(PATHS, 0.0, &[T_END], presets::REF1_DT)
        .unwrap()
        .seed(1);
    let result = Ensemble::new(&sys, scheme, config)
        .initial_state(State::<2>::zeros())
        .run()
        .unwrap();
    result.stats().moments(0, 0).mean()
}

fn ref1(c: &mut Criterion) {
    let steps = (T_END / presets::REF1_DT).round() as u64;
    let mut group = c.benchmark_group("ref1");
    group.sample_size(10);
    group.throughput(Throughput::Elements(PATHS * steps));
    group.bench_function("em", |b| b.iter(|| run(EulerMaruyama)));
    group.bench_function("sra1", |b| b.iter(|| run(Sra1)));
    group.finish();
}

const PASSAGE_PATHS: u64 = 256;
const PASSAGE_STEPS: usize = 2000;
const PASSAGE_LEVEL: f64 = 1.5e-4;

/// REF-1 from `δ = 120 µm` at rest, δ at every SRA1 step of 2 ms.
fn passage() -> EnsembleConfig {
    let dt = presets::REF1_DT;
    let grid: Vec<f64> = (1..=PASSAGE_STEPS).map(|i| i as f64 * dt).collect();
    EnsembleConfig::new(PASSAGE_PATHS, 0.0, &grid, dt)
        .unwrap()
        .seed(2)
}

fn ref1_first_passage(c: &mut Criterion) {
    let sys = presets::ref1().unwrap();
    let x0 = State::<2>::new(1.2e-4, 0.0);
    let mut group = c.benchmark_group("ref1_first_passage");
    group.sample_size(10);
    group.throughput(Throughput::Elements(PASSAGE_PATHS * PASSAGE_STEPS as u64));
    group.bench_function("statistics", |b| {
        b.iter(|| {
            let config = passage();
            let r = Ensemble::new(&sys, Sra1, config).initial_state(x0).run();
            r.unwrap().stats().paths()
        })
    });
    group.bench_function("exceedance", |b| {
        b.iter(|| {
            let config = passage();
            let ex = Exceedance::new(0, PASSAGE_LEVEL, PASSAGE_STEPS).unwrap();
            let (_, ex) = Ensemble::new(&sys, Sra1, config)
                .initial_state(x0)
                .run_with(ex)
                .unwrap();
            ex.never()
        })
    });
    group.finish();
}

criterion_group!(benches, ref1, ref1_first_passage);
criterion_main!(benches);
