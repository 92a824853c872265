//! The frequency response over speed (`studies::SpeedSweep`): in contact the gear pair is
//! the linear oscillator `ẍ + c ẋ + k(t)(x − b) = f0` with a square-wave `k`, whose
//! periodic orbit is exact (`testing::PiecewiseOscillator::periodic_orbit`); with contact
//! loss near the primary resonance the up and down sweeps part (jump and hysteresis); the
//! ensembles per speed are bit-identical for any thread count and match the Gaussian
//! solution where the model is linear; bad input is a named error.

mod common;

use geardyn::excitation::{FourierSeries, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::{DormandPrinceOptions, Tolerances};
use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
use geardyn::pi::Gaussian;
use geardyn::presets::{
    REF1_BACKLASH, REF1_DAMPING, REF1_DOUBLE_FRACTION, REF1_F0, REF1_K_DOUBLE, REF1_K_SINGLE,
};
use geardyn::studies::{Contact, NoisyOptions, SpeedSweep, SweepDirection};
use geardyn::system::{LoadInput, LoadNoise, State, WenYang};
use geardyn::testing::PiecewiseOscillator;
use geardyn::{ConfigError, Error, Result};
use proptest::prelude::*;

type Pair = LoadNoise<WenYang<SquareWave, FourierSeries>>;

/// The REF-1 pair at mesh frequency `f` (Hz) with damping `c`, constant load `f0` and
/// noise intensity `r`: its mesh period is the forcing period.
fn pair(f: f64, c: f64, f0: f64, r: f64) -> Result<(Pair, f64)> {
    let period = 1.0 / f;
    let k = SquareWave::new(REF1_K_DOUBLE, REF1_K_SINGLE, period, REF1_DOUBLE_FRACTION)?;
    let sys = WenYang::new(
        k,
        ViscousDamping::new(c)?,
        Backlash::new(REF1_BACKLASH)?,
        FourierSeries::cosine(f0, &[])?,
    )
    .with_noise(WhiteNoise::from_intensity(r)?);
    Ok((sys, period))
}

fn tight() -> DormandPrinceOptions {
    DormandPrinceOptions::new(Tolerances::new(1e-10, 1e-15).unwrap())
}

/// The static deflection `b + f0/k̄` (a start near the orbit).
fn rest(f0: f64) -> State<2> {
    let k = REF1_DOUBLE_FRACTION * REF1_K_DOUBLE + (1.0 - REF1_DOUBLE_FRACTION) * REF1_K_SINGLE;
    State::<2>::new(REF1_BACKLASH + f0 / k, 0.0)
}

/// In contact the sweep's RMS and peak-to-peak DTE, static force and dynamic factor are
/// those of the exact periodic orbit sampled at the same phases, to integration accuracy.
#[test]
fn in_contact_the_sweep_matches_the_exact_periodic_orbit() {
    let (c, f0) = (REF1_DAMPING, REF1_F0);
    let speeds = [600.0, 900.0, 1500.0, 2500.0, 6000.0, 9000.0];
    let m = 32;
    let sweep = SpeedSweep::new(&speeds)
        .unwrap()
        .backlash(REF1_BACKLASH)
        .unwrap()
        .samples_per_period(m)
        .unwrap();
    let up = sweep
        .run(
            SweepDirection::Up,
            |f| pair(f, c, f0, 0.0),
            rest(f0),
            tight(),
        )
        .unwrap();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for p in &up.points {
        let osc = PiecewiseOscillator {
            c,
            k_hi: REF1_K_DOUBLE,
            k_lo: REF1_K_SINGLE,
            period: p.period,
            frac: REF1_DOUBLE_FRACTION,
        };
        let x0 = osc.periodic_orbit(REF1_BACKLASH, f0).unwrap();
        let (mut xs, mut fs) = (Vec::new(), Vec::new());
        for j in 0..m {
            let t = (j as f64 + 0.5) * p.period / m as f64;
            let x = osc.forced_exact(REF1_BACKLASH, f0, x0, t);
            xs.push(x[0]);
            fs.push(osc.piece(t).0 * (x[0] - REF1_BACKLASH) + c * x[1]);
        }
        let n = m as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let rms = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        let pp = xs.iter().cloned().fold(f64::MIN, f64::max)
            - xs.iter().cloned().fold(f64::MAX, f64::min);
        let fmean = fs.iter().sum::<f64>() / n;
        let factor = fs.iter().cloned().fold(f64::MIN, f64::max) / fmean;
        let s = &p.stats;
        assert_eq!(s.contact, Contact::Kept, "{} Hz", p.speed);
        assert_eq!(p.response_period, Some(1), "{} Hz", p.speed);
        let e_rms = (s.dte_rms - rms).abs() / rms;
        let e_pp = (s.dte_peak_to_peak - pp).abs() / pp;
        let e_f = (s.dynamic_factor - factor).abs() / factor;
        println!(
            "{:6.0} Hz: rms {:.6e} (exact {:.6e}, rel {:.1e}), pp {:.6e} (rel {:.1e}), factor {:.6} (rel {:.1e}), mean force {:.6e}",
            p.speed, s.dte_rms, rms, e_rms, s.dte_peak_to_peak, e_pp, s.dynamic_factor, e_f, s.force_mean
        );
        worst = (worst.0.max(e_rms), worst.1.max(e_pp), worst.2.max(e_f));
        // the static mesh force: the window mean, within the midpoint rule of the mean load
        assert!((s.force_mean - fmean).abs() < 1e-8 * f0);
        assert!((fmean - f0).abs() < 2e-2 * f0);
    }
    println!(
        "worst relative errors: rms {:.1e}, p-p {:.1e}, dynamic factor {:.1e}",
        worst.0, worst.1, worst.2
    );
    assert!(
        worst.0 < 1e-8 && worst.1 < 1e-8 && worst.2 < 1e-8,
        "{worst:?}"
    );
}

/// Near the primary resonance with contact loss the up and down sweeps part: a jump in
/// each direction, and speeds where the two settle on different responses.
#[test]
fn contact_loss_near_resonance_gives_jumps_and_hysteresis() {
    let (c, f0) = (REF1_DAMPING, REF1_F0);
    let speeds: Vec<f64> = (0..=30).map(|i| 2500.0 + 100.0 * i as f64).collect();
    let sweep = SpeedSweep::new(&speeds)
        .unwrap()
        .backlash(REF1_BACKLASH)
        .unwrap()
        .samples_per_period(16)
        .unwrap();
    let both = sweep
        .run_both(|f| pair(f, c, f0, 0.0), rest(f0), tight())
        .unwrap();
    for (u, d) in both.up.by_speed().iter().zip(both.down.by_speed()) {
        println!(
            "{:6.0} Hz: up rms {:.3e} {:?} {:?}, down rms {:.3e} {:?} {:?}",
            u.speed,
            u.stats.dte_rms,
            u.stats.contact,
            u.response_period,
            d.stats.dte_rms,
            d.stats.contact,
            d.response_period
        );
    }
    let hyst = both.hysteresis(0.2).unwrap();
    let up_jumps = both.up.jumps(1.5).unwrap();
    let down_jumps = both.down.jumps(1.5).unwrap();
    println!("hysteresis at {hyst:?}");
    println!("up jumps {up_jumps:?}");
    println!("down jumps {down_jumps:?}");
    assert!(!hyst.is_empty());
    assert!(!up_jumps.is_empty() && !down_jumps.is_empty());
    assert!(both.up.points.iter().any(|p| p.stats.contact.lost()));
}

/// The ensembles per speed: the same bits for one and two threads; in contact (small
/// noise) the root mean square of the paths' DTE RMS matches the Gaussian solution (exact
/// for the linear model in contact) within 4 standard errors; each speed has its own seed.
#[test]
fn ensembles_per_speed_are_reproducible_and_match_the_gaussian_in_contact() {
    let (c, f0, r) = (REF1_DAMPING, REF1_F0, 30.0);
    let speeds = [1500.0, 6000.0];
    let sweep = SpeedSweep::new(&speeds)
        .unwrap()
        .backlash(REF1_BACKLASH)
        .unwrap()
        .samples_per_period(16)
        .unwrap();
    let det = sweep
        .run(
            SweepDirection::Up,
            |f| pair(f, c, f0, 0.0),
            rest(f0),
            tight(),
        )
        .unwrap();
    let starts: Vec<State<2>> = det.points.iter().map(|p| p.attractor).collect();
    let noise = NoisyOptions::new(200, 2e-6, 0.03, 0.01).unwrap().seed(11);
    let one = sweep
        .ensemble(
            |f| pair(f, c, f0, r),
            Sra1,
            &noise.threads(1).unwrap(),
            &starts,
        )
        .unwrap();
    let two = sweep
        .ensemble(
            |f| pair(f, c, f0, r),
            Sra1,
            &noise.threads(2).unwrap(),
            &starts,
        )
        .unwrap();
    assert_eq!(one, two);
    assert_ne!(one[0].seed, one[1].seed);
    let gauss = sweep
        .gaussian(
            |f| pair(f, c, f0, r),
            &Gaussian::new(2e-6).unwrap(),
            &noise,
            &starts,
        )
        .unwrap();
    for ((p, g), d) in one.iter().zip(&gauss).zip(&det.points) {
        assert_eq!(p.paths, 200);
        assert_eq!(p.contact_lost, 0.0);
        // E[rms²] from the mean and spread of the paths' RMS, and its standard error
        let n = p.paths as f64;
        let ms = p.dte_rms.mean.powi(2) + p.dte_rms.std.powi(2) * (n - 1.0) / n;
        let se = 2.0 * p.dte_rms.mean * p.dte_rms.se;
        let z = (ms - g.rms.powi(2)) / se;
        println!(
            "{:5.0} Hz: ensemble rms {:.5e} ± {:.1e} (√E[rms²] {:.5e}), Gaussian {:.5e}, deterministic {:.5e}, z = {z:.2}",
            p.speed, p.dte_rms.mean, p.dte_rms.se, ms.sqrt(), g.rms, d.stats.dte_rms
        );
        assert!(z.abs() < 4.0, "z = {z}");
        // the noise adds to the deterministic response
        assert!(g.rms > d.stats.dte_rms);
        assert!((g.mean - d.stats.dte_mean).abs() < 1e-3 * d.stats.dte_mean);
    }
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -10.0..10.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(5e-324),
    ]
}

fn size() -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => 0usize..12,
        1 => Just(1usize << 24),
        1 => Just(1usize << 40),
        1 => Just(usize::MAX),
    ]
}

proptest! {
    #![proptest_config(common::prop_config(256))]

    /// Random speed lists, budgets and ensemble options: a named configuration error, or
    /// a sweep whose speeds are finite and strictly increasing.
    #[test]
    fn bad_input_is_a_named_configuration_error(
        speeds in proptest::collection::vec(value(), 0..6),
        settle in size(), window in size(), samples in size(), max_period in size(),
        tol in value(), b in value(),
        paths in prop_oneof![Just(0u64), 1u64..10],
        step in value(), horizon in value(), start in value(),
    ) {
        match SpeedSweep::new(&speeds) {
            Ok(s) => {
                prop_assert!(!speeds.is_empty());
                prop_assert!(speeds.iter().all(|v| v.is_finite()));
                prop_assert!(speeds.windows(2).all(|w| w[1] > w[0]));
                for r in [
                    s.clone().settle(settle).map(|_| ()),
                    s.clone().window(window).map(|_| ()),
                    s.clone().samples_per_period(samples).map(|_| ()),
                    s.clone().max_period(max_period).map(|_| ()),
                    s.clone().period_tolerance(tol).map(|_| ()),
                    s.clone().backlash(b).map(|_| ()),
                ] {
                    if let Err(e) = r {
                        prop_assert!(e.is_config(), "{e}");
                    }
                }
                if s.clone().window(window).is_ok() {
                    prop_assert!(window >= 16);
                }
            }
            Err(e) => {
                let bad = speeds.is_empty()
                    || speeds.iter().any(|v| !v.is_finite())
                    || speeds.windows(2).any(|w| w[1] <= w[0]);
                prop_assert!(bad && e.is_config(), "{e}");
            }
        }
        match NoisyOptions::new(paths, step, horizon, start) {
            Ok(_) => prop_assert!(paths > 0 && step > 0.0 && horizon > start && start >= 0.0),
            Err(e) => prop_assert!(e.is_config(), "{e}"),
        }
    }
}

/// A period ≤ 0 from the closure, an unknown observable, a window without a whole period
/// and a wrong number of starts are named errors.
#[test]
fn bad_periods_names_and_windows_are_refused() {
    let sweep = SpeedSweep::new(&[1000.0, 2000.0]).unwrap();
    for bad in [0.0, -1e-3, f64::NAN] {
        let e = sweep
            .run(
                SweepDirection::Up,
                |f| pair(f, REF1_DAMPING, REF1_F0, 0.0).map(|(s, _)| (s, bad)),
                rest(REF1_F0),
                tight(),
            )
            .unwrap_err();
        assert!(
            matches!(
                e,
                Error::Config(
                    ConfigError::NotPositive { name: "period", .. }
                        | ConfigError::NotFinite { name: "period", .. }
                )
            ),
            "{e}"
        );
    }
    let e = sweep
        .clone()
        .observables("dte", "contact_force")
        .run(
            SweepDirection::Down,
            |f| pair(f, REF1_DAMPING, REF1_F0, 0.0),
            rest(REF1_F0),
            tight(),
        )
        .unwrap_err();
    assert!(
        matches!(e, Error::Config(ConfigError::UnknownName { .. })),
        "{e}"
    );
    // a window (horizon − settle) shorter than one mesh period at 1 kHz
    let short = NoisyOptions::new(4, 1e-6, 1.5e-3, 1e-3).unwrap();
    let e = sweep
        .ensemble(
            |f| pair(f, REF1_DAMPING, REF1_F0, 1.0),
            Sra1,
            &short,
            &[rest(REF1_F0)],
        )
        .unwrap_err();
    assert!(
        matches!(e, Error::Config(ConfigError::StepLargerThanHorizon { .. })),
        "{e}"
    );
    let e = sweep
        .ensemble(
            |f| pair(f, REF1_DAMPING, REF1_F0, 1.0),
            Sra1,
            &NoisyOptions::new(4, 1e-6, 0.01, 0.005).unwrap(),
            &[rest(REF1_F0); 3],
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Config(ConfigError::LengthMismatch { name: "starts", .. })
        ),
        "{e}"
    );
    assert!(SpeedSweep::new(&[1.0]).unwrap().window(3).is_err()); // below 2 × max_period 8
    assert!(SpeedSweep::new(&[1.0]).unwrap().max_period(0).is_err());
}

/// The `frequency_response` example at a tiny size: it exits 0, prints its table and
/// timings, writes its CSV and figure, and refuses an unknown flag.
#[test]
fn frequency_response_example_tiny_run_writes_its_files() {
    let out = common::temp_out("frequency_response");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "frequency_response",
        &[
            "--points",
            "3",
            "--paths",
            "2",
            "--horizon",
            "0.01",
            "--from",
            "1000",
            "--to",
            "3000",
        ],
        &out,
    );
    assert!(stdout.contains("| f_mesh (Hz) |"), "{stdout}");
    assert!(stdout.contains("wall clock:"), "{stdout}");
    assert!(stderr.contains("ensembles: 3 speeds × 2 paths"), "{stderr}");
    let csv = std::fs::read_to_string(out.join("frequency_response.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    let svg = std::fs::read_to_string(out.join("frequency_response.svg")).unwrap();
    assert!(svg.contains("dB re 1 µm"));
    let bad = std::process::Command::new(common::example("frequency_response"))
        .arg("--no-such-flag")
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(&out).unwrap();
}
