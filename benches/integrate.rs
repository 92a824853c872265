//! RK4 and Dormand–Prince on a 2-state oscillator with square-wave stiffness.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn::integrate::{DormandPrince, DormandPrinceOptions, Rk4, Stepper, Tolerances};
use geardyn::system::State;

use geardyn::testing::PiecewiseOscillator as SquareWave;

const SYS: SquareWave = SquareWave {
    c: 0.3,
    k_hi: 9.0,
    k_lo: 4.0,
    period: 0.37,
    frac: 0.6,
};

fn benches(c: &mut Criterion) {
    let x0 = State::<2>::new(1.0, 0.5);
    let mut g = c.benchmark_group("square_wave_oscillator");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));

    // 10⁴ nominal steps of h = 1e-3 over [0, 10] (plus the 54 steps that land on switches).
    let rk4 = Rk4::new(1e-3).unwrap();
    g.bench_function("rk4_solve_1e4_steps", |b| {
        b.iter(|| rk4.solve(&SYS, 0.0, black_box(x0), 10.0).unwrap())
    });
    g.bench_function("rk4_raw_step_1e4", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            let mut t = 0.0;
            for _ in 0..10_000 {
                rk4.step(&SYS, t, 1e-3, &mut x);
                t += 1e-3;
            }
            x
        })
    });
    let grid: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    g.bench_function("rk4_grid_1000_points", |b| {
        b.iter(|| rk4.solve_to_grid(&SYS, black_box(x0), &grid).unwrap())
    });

    for rtol in [1e-6, 1e-10] {
        let opt = DormandPrinceOptions::new(Tolerances::new(rtol, rtol * 1e-3).unwrap());
        g.bench_function(format!("dopri_solve_rtol_{rtol:e}"), |b| {
            b.iter(|| {
                DormandPrince::new(&SYS, 0.0, black_box(x0), 10.0, opt)
                    .unwrap()
                    .solve()
                    .unwrap()
            })
        });
        g.bench_function(format!("dopri_grid_1000_points_rtol_{rtol:e}"), |b| {
            b.iter(|| {
                DormandPrince::new(&SYS, 0.0, black_box(x0), 10.0, opt)
                    .unwrap()
                    .dense_to_grid(&grid)
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(integrate, benches);
criterion_main!(integrate);
