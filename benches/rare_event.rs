//! Adaptive multilevel splitting (`ensemble::Splitting`) on a probability near 1e-6:
//! Brownian motion with drift −1 above 4 within 1 s at 1 ms steps (exact, with the
//! monitoring correction, 6.71e-7; `docs/analyses.md`). One replica of 200 paths per
//! iteration of the benchmark; the throughput is in scheme steps, and the run prints the
//! cost against crude Monte Carlo for the same relative error.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geardyn::ensemble::Splitting;
use geardyn::integrate::sde::Sra1;
use geardyn::system::State;
use geardyn::testing::DriftedBrownian;

fn splitting(c: &mut Criterion) {
    let s = |replicas| {
        Splitting::new(200, 0.0, 1.0, 1e-3, 4.0)
            .unwrap()
            .replicas(replicas)
            .unwrap()
            .seed(11)
    };
    let run = |replicas| {
        s(replicas)
            .run(
                &DriftedBrownian {
                    mu: -1.0,
                    sigma: 1.0,
                },
                Sra1,
                State::<1>::zeros(),
                |_t, x| x[0],
            )
            .unwrap()
    };
    // the estimate and its cost, from 20 replicas, once
    let r = run(20);
    println!(
        "splitting: p = {:.3e} ± {:.2e} ({:.1} %), {} steps, {:.2e} of the crude Monte Carlo cost",
        r.probability,
        r.std_error,
        100.0 * r.relative_error(),
        r.steps,
        r.steps as f64 / r.crude_steps()
    );
    let per_replica = r.steps / 20;
    let mut group = c.benchmark_group("splitting");
    group.sample_size(10);
    group.throughput(Throughput::Elements(per_replica));
    group.bench_function("p7e-7_200_paths", |b| b.iter(|| run(1).probability));
    group.finish();
}

criterion_group!(benches, splitting);
criterion_main!(benches);
