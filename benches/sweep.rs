//! The stochastic frequency response (`studies::SpeedSweep::ensemble`) of the REF-1 pair:
//! 200 SRA1 paths per speed over 0.1 s at steps of at most 1e-6 s, the second half the
//! window, 8 samples per mesh period. One iteration runs 6 of the 60 speeds of the
//! `frequency_response` example (every tenth of 1000–7000 Hz), a tenth of its sweep; the
//! throughput is in path-steps. The full 60-point sweep is timed by the example
//! (`docs/performance.md`).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geardyn::integrate::sde::Sra1;
use geardyn::presets::{
    ref1_at_mesh_frequency, REF1_BACKLASH, REF1_DOUBLE_FRACTION, REF1_F0, REF1_INTENSITY,
    REF1_K_DOUBLE, REF1_K_SINGLE,
};
use geardyn::studies::{NoisyOptions, SpeedSweep};
use geardyn::system::State;

fn sweep(c: &mut Criterion) {
    let all: Vec<f64> = (0..60).map(|i| 1000.0 + 6000.0 * i as f64 / 59.0).collect();
    let speeds: Vec<f64> = all.iter().step_by(10).copied().collect();
    let sweep = SpeedSweep::new(&speeds)
        .unwrap()
        .backlash(REF1_BACKLASH)
        .unwrap();
    let noise = NoisyOptions::new(200, 1e-6, 0.1, 0.05)
        .unwrap()
        .seed(1)
        .samples_per_period(8)
        .unwrap();
    let k = REF1_DOUBLE_FRACTION * REF1_K_DOUBLE + (1.0 - REF1_DOUBLE_FRACTION) * REF1_K_SINGLE;
    let start = [State::<2>::new(REF1_BACKLASH + REF1_F0 / k, 0.0)];
    let mut group = c.benchmark_group("speed_sweep");
    group.sample_size(10);
    // about 1e5 steps per path (0.1 s at ≤ 1e-6 s, landing on the samples)
    group.throughput(Throughput::Elements(speeds.len() as u64 * 200 * 100_000));
    group.bench_function("ref1_6_speeds_200_paths_0.1s", |b| {
        b.iter(|| {
            sweep
                .ensemble(
                    |f| ref1_at_mesh_frequency(f, REF1_INTENSITY),
                    Sra1,
                    &noise,
                    &start,
                )
                .unwrap()
                .len()
        })
    });
    group.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
