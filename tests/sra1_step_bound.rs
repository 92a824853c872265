//! SRA1's stability bound on the Chapter 4 case study (identified values): the step at
//! which the drift stages stop amplifying the pair's free response in contact, against
//! Monte Carlo runs on either side of it. A `--check-dt --dt 2e-6` run asked for 4e-6 s,
//! 1.75 times the bound, and its paths went non-finite.

use geardyn::ensemble::{Ensemble, EnsembleConfig};
use geardyn::excitation::WhiteNoise;
use geardyn::integrate::sde::Sra1;
use geardyn::studies::sra1_step_bound;
use geardyn::system::{LoadInput, State};

#[test]
fn case_study_paths_stay_finite_below_the_bound_and_blow_up_above_it() {
    let pair = geardyn_thesis::values::chapter4().unwrap();
    let b = pair.coefficients().mesh().backlash().half_gap();
    let sys =
        pair.with_noise(WhiteNoise::from_intensity(geardyn_thesis::values::CH4_INTENSITY).unwrap());
    // one mesh period (2.5 ms) in contact on either flank
    let states = (0..1000).flat_map(|i| {
        let t = 0.39 + 2.5e-3 * i as f64 / 1000.0;
        [(t, 3.0 * b, 1e-3), (t, -3.0 * b, -1e-3)]
    });
    let bound = sra1_step_bound(&sys, states).unwrap();
    // ω ≈ 1.49e5 rad/s at the stiffest phase, ζ ≈ 4.6e-3: ω h* ≈ (8ζ)^(1/3) ≈ 0.33
    assert!(bound > 2.1e-6 && bound < 2.4e-6, "bound {bound:e}");
    let run = |h: f64| {
        let grid: Vec<f64> = (0..=10).map(|i| 0.3 + i as f64 * 0.01).collect();
        let cfg = EnsembleConfig::new(20, 0.0, &grid, h).unwrap().seed(11);
        Ensemble::new(&sys, Sra1, cfg)
            .initial_state(State::<2>::zeros())
            .run()
    };
    // below the bound the paths stay finite; at 2dt of --dt 2e-6 (1.75 bounds) they do not
    assert!(run(0.9 * bound).is_ok());
    let err = run(4e-6).unwrap_err().to_string();
    assert!(err.contains("non-finite"), "{err}");
}
