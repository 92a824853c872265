//! The quickstart example, run at a tiny size as a process: it exits 0 and writes every
//! CSV and SVG file it names.

mod common;

use std::fs;

#[test]
fn quickstart_tiny_run_writes_its_files() {
    let out = common::temp_out("quickstart");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "quickstart",
        &["--paths", "2", "--dt", "5e-7", "--seed", "7"],
        &out,
    );

    // The table, with a row per (quantity, time, μ).
    assert!(stdout.contains("| quantity | t (s) | mu |"), "{stdout}");
    for row in [
        "| delta (mm) | 0.1 | 0 |",
        "| delta (mm) | 0.7 | 0.04 |",
        "| delta_dot (mm/s) | 0.1 | 0.04 |",
        "| delta_dot (mm/s) | 0.7 | 0 |",
    ] {
        assert!(stdout.contains(row), "no row {row}:\n{stdout}");
    }
    assert!(stdout.contains("seed 7"), "{stdout}");
    assert!(stdout.contains(&out.display().to_string()), "{stdout}");
    // Standard error is not a terminal here: plain progress lines instead of a bar.
    assert!(stderr.contains("2/2 paths"), "{stderr}");

    for stem in [
        "pdf_delta_0.1s",
        "pdf_delta_0.7s",
        "pdf_delta_dot_0.1s",
        "pdf_delta_dot_0.7s",
        "delta_mean_std",
    ] {
        let csv = fs::read_to_string(out.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.lines().count() > 2, "{stem}.csv:\n{csv}");
        let svg = fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{stem}.svg");
    }
    // The time series: a header and one row per output time, 0 to 0.7 s every 5 ms.
    let series = fs::read_to_string(out.join("delta_mean_std.csv")).unwrap();
    assert_eq!(series.lines().count(), 1 + 141);
    assert!(fs::metadata(out.join("table.md")).unwrap().len() > 0);
    fs::remove_dir_all(&out).unwrap();
}

/// The quickstart reads back its own comparison table.
#[test]
fn quickstart_writes_a_comparison_it_can_read_back() {
    let out = common::temp_out("quickstart-comparison");
    common::run_example("quickstart", &["--paths", "3", "--seed", "3"], &out);
    let text = fs::read_to_string(out.join("comparison.csv")).unwrap();
    let table = geardyn::studies::Comparison::from_csv(&text).unwrap();
    assert_eq!(table.rows().len(), 16, "{text}");
    assert!(table
        .rows()
        .iter()
        .all(|r| r.ours().is_finite() && r.within().is_some()));
    fs::remove_dir_all(&out).unwrap();
}

/// The chapter4 example at a tiny size: it exits 0, prints the Eq. 4.60 table with the
/// thesis's row and ours and the table under the thesis's protocol, writes every figure
/// and a comparison it can read back with a row for every number of the chapter (a band
/// that passes neither an error of 0 nor one of ten times the thesis's, or a reason), runs
/// the damping sweep, and refuses an unknown flag.
#[test]
fn chapter4_tiny_run_writes_its_tables_and_figures() {
    let out = common::temp_out("chapter4");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "chapter4",
        &[
            "--paths",
            "12",
            "--train-paths",
            "8",
            "--cost-paths",
            "2",
            "--nm",
            "4",
            "--no-pi",
        ],
        &out,
    );
    for line in [
        "thesis (its corrected method)",
        "statistical + η (corrected)",
        "one-step + η (the thesis's method)",
        "under the thesis's protocol: η trained on N_m = 4 paths, reference N_m = 4 paths; mean ± se over 2 replicates",
        "MC of 4 other paths (sampling floor)",
        "MC method, N_m = 100",
        "saving (%), N_m = 100",
    ] {
        assert!(stdout.contains(line), "no {line}:\n{stdout}");
    }
    assert!(stderr.contains("Monte Carlo reference run"), "{stderr}");
    for file in [
        "fig4_2_sample_response.svg",
        "fig4_3a_mean_x.svg",
        "fig4_3b_mean_v.svg",
        "fig4_4_training_sigma_v.svg",
        "fig4_5_periodicity_sigma_v.svg",
        "fig4_6_testing_sigma_v.svg",
        "marginal_x_0.39s.svg",
        "joint_mc_0.76s.svg",
        "moments.csv",
    ] {
        let text = fs::read_to_string(out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(text.len() > 100, "{file}");
    }
    let table = geardyn::studies::Comparison::from_csv(
        &fs::read_to_string(out.join("comparison.csv")).unwrap(),
    )
    .unwrap();
    let row = |part: &str| {
        table
            .rows()
            .iter()
            .find(|r| r.item().contains(part))
            .unwrap_or_else(|| panic!("no row {part}:\n{}", table.to_markdown()))
    };
    use geardyn::studies::Tolerance;
    // The rows that count: Eq. 4.60 under the thesis's protocol, two-sided, μ2 over σ2_MC.
    for (moment, thesis) in [
        ("mu1 / abs(mu1_MC)", 9.2),
        ("mu2 / sigma2_MC", 2.25),
        ("sigma1 / sigma1_MC", 7.19),
        ("sigma2 / sigma2_MC", 5.28),
    ] {
        for method in ["statistical + eta", "one-step + eta (the thesis's method)"] {
            let r = row(&format!(
                "Eq. 4.60 error of {moment} (%), {method}, N_m = 4 training and reference, mean of 2 replicates"
            ));
            assert_eq!(r.published(), thesis);
            assert_eq!(r.tolerance(), &Tolerance::Factor(2.0), "{}", r.item());
        }
        let whole = row(&format!(
            "Eq. 4.60 error of {moment} (%), statistical + eta, whole reference"
        ));
        assert!(whole.tolerance().reason().is_some());
    }
    // μ2 over |μ2_MC| is reported, with its reason.
    let other = row("Eq. 4.60 error of mu2 / abs(mu2_MC) (%), statistical + eta, N_m = 4");
    assert!(other
        .tolerance()
        .reason()
        .unwrap()
        .contains("zero crossings"));
    // The numbers that had no row: T_m (the model's), Table 4.2's saving and H2 / H, N_m.
    let t_m = row("T_m of Eq. 4.58");
    assert_eq!(t_m.published(), 0.0015);
    assert_eq!(t_m.within(), Some(true), "{}", t_m.ours());
    assert!(row("Table 4.2 saving at N_m = 100, 1 - (H1 + H2 x N_m)")
        .within()
        .is_some());
    assert!(row("saving at N_m = 100 with the fit")
        .tolerance()
        .reason()
        .is_some());
    assert!(row("H2 / H").within().is_some());
    // This tiny run is not the thesis's protocol, and says so.
    assert_eq!(row("N_m, Monte Carlo samples").within(), Some(false));
    for item in [
        "friction coefficient",
        "load f0",
        "load f1",
        "load frequency",
        "white-noise intensity",
    ] {
        assert_eq!(row(item).within(), Some(true), "{item}");
    }
    for item in [
        "H, one MC sample",
        "H1,",
        "H2, one",
        "MC method at N_m = 100",
        "proposed method at N_m = 100",
        "stable",
    ] {
        assert!(row(item).tolerance().reason().is_some(), "{item}");
    }
    // No band passes a result without the effect: an error (or value) of 0, or ten times
    // the thesis's.
    for r in table.rows() {
        if r.tolerance().reason().is_none() {
            for ours in [0.0, 10.0 * r.published()] {
                assert_eq!(
                    r.tolerance().within(r.published(), ours, r.se()),
                    Some(false),
                    "{} passes {ours}",
                    r.item()
                );
            }
        }
    }
    // The damping sweep under the thesis's protocol, at one damping ratio.
    let sweep = common::run_example(
        "chapter4",
        &["--zeta-sweep", "5e-3", "--paths", "2", "--train-paths", "2"],
        &out,
    );
    assert!(
        sweep.stdout.contains("at each damping ratio"),
        "{}",
        sweep.stdout
    );
    let csv = fs::read_to_string(out.join("zeta_sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(
        csv.starts_with("zeta,method,replicates,nm,mu1 / abs(mu1_MC)"),
        "{csv}"
    );
    let bad = std::process::Command::new(common::example("chapter4"))
        .arg("--no-such-flag")
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    fs::remove_dir_all(&out).unwrap();
}

/// The design study at a tiny size: every stage runs, the summary table names each
/// method, and every figure has its CSV beside it.
#[test]
fn design_study_tiny_run_writes_its_summary_and_figures() {
    let out = common::temp_out("design-study");
    let common::Run { stdout, .. } = common::run_example(
        "design_study",
        &["--quick", "--no-pi", "--paths", "4", "--seed", "3"],
        &out,
    );
    assert!(stdout.contains("4 paths"), "{stdout}");
    let summary = fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(
        summary.starts_with("quantity,value,std_error,unit,method"),
        "{summary}"
    );
    for method in [
        "Rice, ensemble histogram",
        "Rice, Gaussian solution",
        "counted, Monte Carlo",
        "Monte Carlo (binomial SE)",
        "multilevel splitting",
        "Welch, one-sided",
        "speed sweep",
        "ensemble per speed",
    ] {
        assert!(summary.contains(method), "no {method}:\n{summary}");
    }
    for stem in [
        "crossing_rate",
        "first_passage",
        "psd_delta",
        "psd_force",
        "frequency_response",
    ] {
        let csv = fs::read_to_string(out.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.lines().count() > 2, "{stem}.csv:\n{csv}");
        let svg = fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{stem}.svg");
    }
    fs::remove_dir_all(&out).unwrap();
}
