//! Path integration: one grid-PI step (100 × 100 Duffing oscillator, operator prebuilt; on
//! all threads and on one),
//! the same step split around an additive harmonic force, one kick, and the operator build
//! (central-difference and Liouville Jacobians); one grid-PI step of the Chapter 4 case
//! study (on all threads and on one); the Gaussian solution (thesis and statistical forms)
//! on the Chapter 4 case study over [0, 0.05] s.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn::excitation::{Harmonic, WhiteNoise};
use geardyn::nalgebra::Matrix2;
use geardyn::pi::{
    BivariateNormal, Density, Gaussian, GaussianForm, Jacobian, PathIntegration, PhaseGrid,
    PiOptions, PiState, Timing,
};
use geardyn::system::{LoadInput, State};
use geardyn_thesis::values;

use geardyn::testing::Duffing;

/// `one step` on all threads and, with rayon, `one step, one thread`: their ratio is the
/// parallel speed-up of the step's product.
fn one_step_on_all_threads_and_one(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pi: &PathIntegration,
    st: &mut PiState,
) {
    g.bench_function("one step", |b| {
        b.iter(|| black_box(pi.step(st).expect("step")))
    });
    #[cfg(feature = "rayon")]
    {
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool");
        g.bench_function("one step, one thread", |b| {
            b.iter(|| one.install(|| black_box(pi.step(st).expect("step"))))
        });
    }
}

fn grid_pi(c: &mut Criterion) {
    let sys = Duffing {
        c: 0.5,
        k: 1.0,
        eps: 0.5,
        r: 1.0,
    };
    let grid = PhaseGrid::new((-5.0, 5.0), 100, (-5.0, 5.0), 100).expect("grid");
    let build = || {
        PathIntegration::new(&sys, grid, 0.0, 0.1, Timing::Autonomous, PiOptions::new())
            .expect("operator")
    };
    let mut g = c.benchmark_group("grid_pi_duffing_100x100");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("build operator", |b| b.iter(|| black_box(build())));
    let pi = build();
    let p0 = BivariateNormal::new(State::<2>::zeros(), Matrix2::new(1.0, 0.0, 0.0, 1.0))
        .expect("normal");
    let mut st = pi
        .start(Density::from_normal(grid, &p0).expect("density"))
        .expect("start");
    one_step_on_all_threads_and_one(&mut g, &pi, &mut st);
    // The same step with an additive harmonic force: two half kicks around it.
    let split = PathIntegration::new(
        &sys,
        grid,
        0.0,
        0.1,
        Timing::Autonomous,
        PiOptions::new().forcing(Harmonic::new(0.3, 0.7, 0.0).expect("harmonic")),
    )
    .expect("operator");
    let mut st = split
        .start(Density::from_normal(grid, &p0).expect("density"))
        .expect("start");
    g.bench_function("one split step (forcing)", |b| {
        b.iter(|| black_box(split.step(&mut st).expect("step")))
    });
    // There and back, so that the density stays on the grid however many iterations run.
    g.bench_function("two kicks (+dv, -dv)", |b| {
        b.iter(|| {
            black_box(split.kick(&mut st, 0.013).expect("kick"));
            black_box(split.kick(&mut st, -0.013).expect("kick"))
        })
    });
    g.bench_function("build operator, Liouville Jacobian", |b| {
        b.iter(|| {
            black_box(
                PathIntegration::new(
                    &sys,
                    grid,
                    0.0,
                    0.1,
                    Timing::Autonomous,
                    PiOptions::new().jacobian(Jacobian::Liouville),
                )
                .expect("operator"),
            )
        })
    });
    g.finish();
}

/// One grid-PI step of the Chapter 4 case study as `examples/chapter4.rs` runs it (61 × 201
/// nodes, 25 phase operators of the mesh period, 103 MB, Liouville Jacobian, the
/// harmonic by variation of constants), on all threads and on one: a step streams an
/// operator larger than the caches.
fn grid_pi_chapter4(c: &mut Criterion) {
    use geardyn::excitation::Constant;
    use geardyn::mesh::MeshStiffness;
    use geardyn::system::GeneralPair;
    let sys = values::chapter4().expect("preset");
    let noise = WhiteNoise::from_intensity(values::CH4_INTENSITY).expect("noise");
    let mean_load = GeneralPair::new(
        sys.coefficients().clone(),
        Constant::new(values::CH4_F0).expect("load"),
    )
    .with_noise(noise);
    let tm = sys.coefficients().mesh().stiffness().period() / values::PINION_SPEED;
    let b = sys.coefficients().mesh().backlash().half_gap();
    let grid = PhaseGrid::new((-1.5e-3, 1.5e-3), 61, (-60.0, 60.0), 201).expect("grid");
    let opts = PiOptions::new()
        .substeps(20)
        .expect("substeps")
        .jacobian(Jacobian::Liouville)
        .forcing_linearised(
            Harmonic::new(values::CH4_F1, values::CH4_OMEGA, 0.0).expect("harmonic"),
            State::<2>::new(3.0 * b, 0.0),
        )
        .expect("forcing");
    let pi = PathIntegration::new(
        &mean_load,
        grid,
        0.1,
        tm / 25.0,
        Timing::Periodic { period: tm },
        opts,
    )
    .expect("operators");
    let p0 = BivariateNormal::new(
        State::<2>::zeros(),
        Matrix2::new((2.6e-4f64).powi(2), 0.0, 0.0, 144.0),
    )
    .expect("normal");
    let mut st = pi
        .start(Density::from_normal(grid, &p0).expect("density"))
        .expect("start");
    let mut g = c.benchmark_group("grid_pi_chapter4_61x201");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    one_step_on_all_threads_and_one(&mut g, &pi, &mut st);
    g.finish();
}

fn gaussian(c: &mut Criterion) {
    let sys = values::chapter4()
        .expect("preset")
        .with_noise(WhiteNoise::from_intensity(values::CH4_INTENSITY).expect("noise"));
    let times = [0.05];
    let mut g = c.benchmark_group("gaussian_chapter4_0.05s_step1e-6");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for (name, form) in [
        ("thesis form", GaussianForm::Thesis),
        ("statistical", GaussianForm::Statistical),
    ] {
        let solver = Gaussian::new(1e-6).expect("step").with_form(form);
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(solver.solve(&sys, 0.0, State::<2>::zeros(), Matrix2::zeros(), &times))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, grid_pi, grid_pi_chapter4, gaussian);
criterion_main!(benches);
