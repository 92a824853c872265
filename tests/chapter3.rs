//! Chapter 3: the example run at a tiny size as a process (it exits 0, prints its tables
//! and writes every file it names), and the step dependence of the two stochastic-speed
//! forms under the presets' noise (r1, r2 read as held per-sample variances).

mod common;

use std::fs;

use geardyn::ensemble::{path_rng, Ensemble, EnsembleConfig, SavePaths};
use geardyn::excitation::{LiteralStochasticSpeed, WhiteNoise};
use geardyn::integrate::sde::Sra1;
use geardyn::integrate::Rk4;
use geardyn::system::System;
use geardyn_thesis::values;

#[test]
fn chapter3_tiny_run_prints_its_tables_and_writes_its_files() {
    let out = common::temp_out("chapter3");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "chapter3",
        &[
            "--paths",
            "4",
            "--table-paths",
            "4",
            "--literal-paths",
            "2",
            "--dt",
            "2e-5",
            "--seed",
            "11",
        ],
        &out,
    );
    assert!(stdout.contains("seed 11"), "{stdout}");
    for heading in [
        "## Step check",
        "## Fig. 3.2",
        "## Deterministic speed and load",
        "## Fig. 3.5",
        "## Figs. 3.6–3.7",
        "## Table 3.4",
        "## κ1, κ2",
        "## Wall time",
    ] {
        assert!(stdout.contains(heading), "no {heading}:\n{stdout}");
    }
    // The thesis's numbers beside ours.
    for thesis in [
        "1.0655e-5",
        "4.5109e-5",
        "1.2578e-5",
        "1.954",
        "1.97",
        "1.09",
    ] {
        assert!(stdout.contains(thesis), "no {thesis}:\n{stdout}");
    }
    for row in [
        "| 0.50 % |",
        "| 0.80 % |",
        "| 1.25 |",
        "| literal Δt=1e-5 |",
    ] {
        assert!(stdout.contains(row), "no row {row}:\n{stdout}");
    }
    assert!(stderr.contains("4/4 paths"), "{stderr}");

    // Every file the run lists exists and is well formed.
    let listed: Vec<&str> = stdout
        .lines()
        .skip_while(|l| !l.starts_with("wrote to "))
        .skip(1)
        .map(str::trim)
        .collect();
    assert!(listed.len() >= 30, "{listed:?}");
    for name in &listed {
        let text = fs::read_to_string(out.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        if name.ends_with("comparison.csv") {
            let table = geardyn::studies::Comparison::from_csv(&text)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            check_comparison(&table);
        } else if name.ends_with(".csv") {
            assert!(text.lines().count() >= 4, "{name}:\n{text}");
            let width = text.lines().next().unwrap().split(',').count();
            assert!(
                text.lines().all(|l| l.split(',').count() == width),
                "{name}"
            );
        } else if name.ends_with(".svg") {
            assert!(text.contains("<svg") && text.contains("</svg>"), "{name}");
        } else {
            assert!(name.ends_with(".md"), "{name}");
            assert!(text.contains("|---|"), "{name}:\n{text}");
        }
    }
    for figure in [
        "fig3_2_validation",
        "fig3_3_gear_speed",
        "fig3_4_delta",
        "fig3_5_pdf_delta_dot",
        "fig3_6_pdf_delta",
        "fig3_7_std_delta",
        "fig3_8_std_vs_eta1",
        "fig3_9_std_vs_eta2",
        "fig3_10_phase_mean",
    ] {
        assert!(
            listed.contains(&format!("{figure}.svg").as_str()),
            "{figure}.svg not written"
        );
    }
    fs::remove_dir_all(&out).unwrap();
}

/// The rows of `comparison.csv`: every number Chapter 3 prints, levels and ratios, each
/// with a two-sided band or the reason it has none.
fn check_comparison(table: &geardyn::studies::Comparison) {
    use geardyn::studies::Tolerance;
    let rows = table.rows();
    // Fig. 3.5: 5 levels + 4 ratios; Figs. 3.6–3.7: 0.2 s + mean, min, max over the
    // window; Eq. 3.28's 0.625 %; κ1, κ2 against the table and the text; Table 3.4: 9
    // levels + 6 η1 ratios + 3 η2 ratios; Eqs. 3.25–3.26's four coefficients.
    assert_eq!(rows.len(), 5 + 4 + 1 + 3 + 1 + 4 + 9 + 6 + 3 + 4, "{table}");
    assert!(rows.iter().all(|r| r.ours().is_finite()));
    let count = |needle: &str| rows.iter().filter(|r| r.item().contains(needle)).count();
    for (needle, n) in [
        ("Fig. 3.5 std at 0.2 s (m, read as delta)", 5),
        ("over lambda1 = 1", 4),
        ("Fig. 3.6 std delta at 0.2 s", 1),
        ("over (0, 0.4] s", 3),
        ("Eq. 3.28", 1),
        ("kappa1", 2),
        ("kappa2", 2),
        ("Table 3.4 std delta at 0.2 s", 9),
        ("Table 3.4 ratio eta1", 6),
        ("Table 3.4 ratio eta2", 3),
        ("Eq. 3.25", 2),
        ("Eq. 3.26", 2),
    ] {
        assert_eq!(count(needle), n, "{needle}:\n{table}");
    }
    for r in rows {
        match r.tolerance() {
            Tolerance::Report(why) => assert!(!why.trim().is_empty(), "{}", r.item()),
            _ => assert!(r.within().is_some(), "{}", r.item()),
        }
        // κ bands narrower than the distance to "no effect"
        if r.item().starts_with("kappa") {
            let Tolerance::Absolute(a) = r.tolerance() else {
                panic!("{}: {:?}", r.item(), r.tolerance())
            };
            assert!(*a < (r.published() - 1.0).abs(), "{}", r.item());
        }
    }
    // a response flat in λ1 fails every Fig. 3.5 ratio
    for r in rows
        .iter()
        .filter(|r| r.item().contains("over lambda1 = 1"))
    {
        assert_eq!(r.tolerance().within(r.published(), 1.0, 0.0), Some(false));
    }
}

/// The κ1 study (`--kappa-study`) at a tiny size: one line per reading in its CSV.
#[test]
fn chapter3_kappa_study_tiny_run_writes_its_tables() {
    let out = common::temp_out("chapter3_kappa");
    let common::Run { stdout, .. } = common::run_example(
        "chapter3",
        &["--kappa-study", "--kappa-paths", "4", "--seed", "5"],
        &out,
    );
    assert!(stdout.contains("## κ1 study"), "{stdout}");
    assert!(stdout.contains("Dormand–Prince"), "{stdout}");
    let csv = fs::read_to_string(out.join("kappa_readings.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 12, "{csv}");
    for l in &lines[1..] {
        let fields: Vec<&str> = l.rsplitn(17, ',').collect();
        assert_eq!(fields.len(), 17, "{l}");
        for f in &fields[..16] {
            if *f != "true" && *f != "false" {
                assert!(f.parse::<f64>().unwrap().is_finite(), "{l}");
            }
        }
    }
    // the literal form with r1 as the std over the drive step, and its Fig. 3.6 check
    let common::Run { stdout, .. } = common::run_example(
        "chapter3",
        &[
            "--kappa-study",
            "--kappa-steps",
            "--kappa-drive-steps",
            "1e-4,5e-5",
            "--kappa-paths",
            "4",
            "--seed",
            "5",
        ],
        &out,
    );
    assert!(stdout.contains("kappa_literal_steps_fig3_6.md"), "{stdout}");
    let csv = fs::read_to_string(out.join("kappa_literal_steps.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2, "{csv}");
    assert!(csv.contains("r1 as the std"), "{csv}");
    fs::remove_dir_all(&out).unwrap();
}

/// Sample standard deviation and its standard error by the delta method with the sample
/// kurtosis, `√((m4 − m2²)/n) / (2 √m2)` (the δ samples here are far from Gaussian).
fn std_and_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    (
        (m2 * n / (n - 1.0)).sqrt(),
        ((m4 - m2 * m2).max(0.0) / n).sqrt() / (2.0 * m2.sqrt()),
    )
}

/// The two stochastic-speed forms under the presets' speed noise.
///
/// Consistent form (`chapter3_stochastic_speed`: `r1 h`, `r2 h`, both noises): SRA1 at
/// h = 2e−5, 1e−5, 5e−6 s, 4000 paths, the same seed; std δ at 0.01 s must agree between
/// the two finest steps within 3 SE (measured: 9.551e−5, 9.438e−5, 9.583e−5 m, each
/// ± 1.1e−6; the finest two 0.9 SE apart).
///
/// Literal form (Eqs. 3.21–3.22, `r1 = 25` the variance of each step's sample), with the
/// speed noise alone (the load noise of Eq. 3.23 masks it at this sample size): at drive
/// steps Δt = 1e−4 and 1e−5 s (1000 paths each, RK4 of step `min(Δt, 1e−5)` landing on
/// every drive step) its δ spread at 0.015 s differs by more than 5 SE: its effect scales
/// like an intensity `r1 Δt`. Measured: 8.80e−6 ± 3.7e−7 against 2.42e−6 ± 5.5e−8 m,
/// 17 SE apart (ratio 3.6, about √10).
#[test]
fn stochastic_speed_forms_under_the_presets() {
    let t_end = 0.01;
    let sys = values::chapter3_stochastic_speed().unwrap();
    let mut stds = Vec::new();
    for h in [2e-5, 1e-5, 5e-6] {
        let config = EnsembleConfig::new(4000, 0.0, &[t_end], h)
            .unwrap()
            .seed(17)
            .save(SavePaths::All);
        let r = Ensemble::new(&sys, Sra1, config)
            .initial_state(sys.inner().rest_state())
            .run()
            .unwrap();
        let mut o = [0.0; 4];
        let d: Vec<f64> = r
            .saved()
            .iter()
            .map(|p| {
                sys.observe(t_end, &p.states[0], &mut o);
                o[0]
            })
            .collect();
        assert_eq!(d.len(), 4000);
        let (std, se) = std_and_se(&d);
        eprintln!("consistent h = {h:e}: std δ = {std:.4e} ± {se:.1e}");
        stds.push((std, se));
    }
    let z = (stds[1].0 - stds[2].0) / stds[1].1.hypot(stds[2].1);
    assert!(
        z.abs() < 3.0,
        "consistent form: finest steps {z:.2} SE apart"
    );

    let per_step = WhiteNoise::from_intensity(values::CH3_SPEED_VARIANCE).unwrap();
    let base = values::chapter3(1.0).unwrap();
    let t_end = 0.015;
    let spread = |step: f64| {
        let rk4 = Rk4::new(step.min(1e-5)).unwrap();
        let d: Vec<f64> = (0..1000)
            .map(|i| {
                let mut rng = path_rng(23, i);
                let drive = LiteralStochasticSpeed::generate(
                    values::chapter3_speed(1.0).unwrap(),
                    per_step,
                    step,
                    t_end,
                    &mut rng,
                )
                .unwrap();
                let s = base.clone().with_drive(drive);
                let x = rk4
                    .solve_to_grid(&s, s.rest_state(), &[0.0, t_end])
                    .unwrap()[1];
                let mut o = [0.0; 4];
                s.observe(t_end, &x, &mut o);
                o[0]
            })
            .collect();
        std_and_se(&d)
    };
    let (coarse, fine) = (spread(1e-4), spread(1e-5));
    let z = (coarse.0 - fine.0) / coarse.1.hypot(fine.1);
    eprintln!(
        "literal: std δ = {:.4e} ± {:.1e} (Δt = 1e-4), {:.4e} ± {:.1e} (Δt = 1e-5): {z:.1} SE",
        coarse.0, coarse.1, fine.0, fine.1
    );
    assert!(
        z > 5.0,
        "the literal form's spread must depend on Δt (z = {z:.2})"
    );
}
