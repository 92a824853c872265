//! REF-1 (`REFERENCE_PROBLEMS.md`) through the ensemble engine, Euler–Maruyama and SRA1.
//!
//! A reduced size (256 paths, 5 ms) keeps a criterion run short; the `reference` example
//! measures the full problem (2000 paths, 50 ms) and writes one JSON line.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geardyn::ensemble::{Ensemble, EnsembleConfig};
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

criterion_group!(benches, ref1);
criterion_main!(benches);
