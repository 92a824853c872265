//! The chapter2 example, run at a tiny size as a process: it exits 0, prints its tables
//! and writes every file it names.

mod common;

use std::fs;

#[test]
fn chapter2_tiny_run_prints_its_tables_and_writes_its_files() {
    let out = common::temp_out("chapter2");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "chapter2",
        &[
            "--paths-noise",
            "2",
            "--paths-diffusion",
            "2",
            "--dt",
            "5e-7",
            "--seed",
            "7",
        ],
        &out,
    );
    assert!(stdout.contains("seed 7"), "{stdout}");
    // Standard error is not a terminal here: plain progress lines instead of a bar.
    assert!(stderr.contains("2/2 paths"), "{stderr}");

    // Every table, with the thesis's numbers beside ours.
    for heading in [
        "### Section 2.3: free vibration",
        "| quantity | t (s) | mu | mean, thesis |",
        "### Section 2.4: transient durations",
        "### Section 2.5.1.3: center distance",
        "### Section 2.5.2.1: center distance distribution",
        "### Table 2.4",
        "### Table 2.5",
        "### Section 2.5.1.1: transient durations under the three loads (Fig. 2.14)",
        "### The bands of comparison.csv and why",
        "### The targets of the Chapter 2 rows",
    ] {
        assert!(stdout.contains(heading), "no {heading}:\n{stdout}");
    }
    for thesis in [
        "| delta (mm) | 0.1 | 0 | -0.0296 |",
        "| S1 | 0.34 |",
        "| 0.05 | 0.0453 |",
        "| 0.03 | 76 |",
        "93 %",
    ] {
        assert!(stdout.contains(thesis), "no {thesis}:\n{stdout}");
    }

    // Every file it names exists and is well formed.
    let listing = stdout
        .split_once(&format!("wrote to {}:", out.display()))
        .unwrap_or_else(|| panic!("no file list:\n{stdout}"))
        .1;
    let files: Vec<&str> = listing
        .lines()
        .skip(1) // the rest of the "wrote to" line
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .collect();
    assert!(files.len() >= 40, "{files:?}");
    for name in &files {
        let text = fs::read_to_string(out.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        if name.ends_with(".svg") {
            assert!(text.contains("<svg") && text.contains("</svg>"), "{name}");
        } else if name.ends_with("comparison.csv") {
            let table = geardyn::studies::Comparison::from_csv(&text)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(table.rows().len(), 61, "{name}");
        } else if name.ends_with(".csv") {
            assert!(text.lines().count() > 2, "{name}:\n{text}");
            let columns = text.lines().next().unwrap().split(',').count();
            assert!(
                text.lines().all(|l| l.split(',').count() == columns),
                "{name}: ragged rows"
            );
        } else {
            assert!(name.ends_with(".md"), "{name}");
            assert!(text.contains("| mu |"), "{name}");
        }
    }
    for figure in [
        "fig2_4_free_vibration.svg",
        "fig2_6_delta_stochastic_vs_deterministic.svg",
        "fig2_7_contact_force.svg",
        "fig2_8_delta_with_without_friction.svg",
        "pdf_delta_0.1s.svg",
        "pdf_delta_dot_0.7s.svg",
        "fig2_13_load_processes.svg",
        "fig2_14_delta_three_loads.svg",
        "fig2_15_phase_S3.svg",
        "fig2_16_center_distance_vs_mu.svg",
        "fig2_17_center_distance_boxplots.svg",
        "fig2_18_joint_pdf_0.33s.svg",
        "fig2_19_pdf_delta_0.4s.svg",
        "fig2_20_pdf_delta_dot_0.4s.svg",
        "fig2_5_load_sample.svg",
        "tables.md",
        "comparison.csv",
    ] {
        assert!(files.contains(&figure), "{figure} not listed: {files:?}");
    }
    // Our numbers, not only the thesis's: every row of the comparison has a finite value.
    let table = geardyn::studies::Comparison::from_csv(
        &fs::read_to_string(out.join("comparison.csv")).unwrap(),
    )
    .unwrap();
    assert!(table.rows().iter().all(|r| r.ours().is_finite()));
    // The rows of geardyn_thesis::chapter2::rows, each group with its count.
    for (prefix, n) in [
        ("mean delta (mm)", 4),
        ("std delta (mm)", 4),
        ("mean delta_dot (mm/s)", 4),
        ("std delta_dot (mm/s)", 4),
        ("transient duration (s; -1 = not settled by 0.7 s)", 3),
        (
            "transient duration (s; -1 = not settled by 0.4 s), Fig. 2.14, S1",
            1,
        ),
        ("paths not steady by 0.4 s (%), Fig. 2.14 S2 and S3", 1),
        ("center distance S1", 1),
        (
            "center distance S2 (mm/s^1/2), mu = 0.04: in our 10-90 % range",
            1,
        ),
        (
            "center distance S3 (mm/s^1/2), mu = 0.04: in our 10-90 % range",
            1,
        ),
        ("paths above S1, first 2 (%)", 1),
        ("Fig. 2.17: mu = ", 4),
        ("Table 2.4 delta - b at 0.4 s under S1 (um)", 6),
        ("Table 2.4 delta_dot at 0.4 s under S1 (mm/s)", 6),
        ("Figs. 2.19-2.20: stochastic mean delta_dot", 6),
        ("Table 2.5 delta outside", 6),
        ("Table 2.5 delta_dot outside", 6),
        ("Table 2.5: lowest", 2),
    ] {
        let found = table
            .rows()
            .iter()
            .filter(|r| r.item().starts_with(prefix))
            .count();
        assert_eq!(found, n, "{prefix}");
    }
    // Table 2.4 on δ − b (µm): the thesis's 0.0453 mm is −4.7 µm.
    assert!(table.rows().iter().any(|r| r
        .item()
        .starts_with("Table 2.4 delta - b at 0.4 s under S1 (um), mu = 0.05")
        && (r.published() + 4.7).abs() < 1e-9));
    // Only Table 2.4's δ̇ snapshots are report-only, each with its reason.
    for r in table.rows().iter().filter(|r| r.within().is_none()) {
        assert!(r.item().starts_with("Table 2.4 delta_dot"), "{}", r.item());
        assert!(r.tolerance().reason().is_some_and(|w| w.len() > 20));
    }
    // Fig. 2.16: one row per μ.
    let fig16 = fs::read_to_string(out.join("fig2_16_center_distance_vs_mu.csv")).unwrap();
    assert_eq!(fig16.lines().count(), 1 + 6);
    fs::remove_dir_all(&out).unwrap();
}

/// The identified Chapter 2 values reproduce the deterministic numbers the thesis prints
/// wherever its pair is in contact: Table 2.4's δ at 0.4 s within 10 % for μ = 0, 0.02,
/// 0.03, 0.04, the S1 center distance within 20 % and Eq. 4.58's `T_m` to its printed
/// precision. Table 2.4's δ at μ = 0.01 and 0.05 lies inside the backlash gap, which the
/// in-contact response never reaches (`docs/assumptions.md` shows the sweep): the test
/// checks that our response stays on the flank throughout [0.35, 0.4] s.
#[test]
fn identified_chapter2_values_reproduce_table_2_4_and_the_s1_center_distance() {
    use geardyn::analysis::{CenterDistance, TimeWindow};
    use geardyn::integrate::Rk4;
    use geardyn::system::State;
    use geardyn_thesis::values::{self, Chapter2Values};

    let v = Chapter2Values::IDENTIFIED;
    let table_2_4 = [0.0515, 0.0431, 0.0511, 0.0515, 0.0508, 0.0453]; // mm
    let b = values::chapter2_geometry().unwrap().inputs().backlash;
    let mut grid = vec![0.0];
    grid.extend((0..=50_000).map(|i| 0.35 + i as f64 * 1.0e-6));
    let window = CenterDistance::new(0, 1, TimeWindow::new(0.35, 0.4).unwrap());
    for (j, mu) in [0.0, 0.01, 0.02, 0.03, 0.04, 0.05].into_iter().enumerate() {
        let sys = values::chapter2_constant_load_with(&v, mu).unwrap();
        let x = Rk4::new(2.5e-7)
            .unwrap()
            .solve_to_grid(&sys, State::<2>::zeros(), &grid)
            .unwrap();
        assert_eq!(x.len(), grid.len());
        let delta = x.last().unwrap()[0] * 1e3;
        let ratio = delta / table_2_4[j];
        if mu == 0.01 || mu == 0.05 {
            assert!(x[1..].iter().all(|s| s[0] > b), "mu = {mu}: left the flank");
            assert!(ratio > 1.1, "mu = {mu}: {delta} mm");
        } else {
            assert!(
                (ratio - 1.0).abs() <= 0.1,
                "mu = {mu}: {delta} mm against {}",
                table_2_4[j]
            );
        }
        if mu == 0.04 {
            let d = window.of_samples(&grid, &x).unwrap() * 1e3;
            assert!((d / 0.34 - 1.0).abs() <= 0.2, "S1 center distance {d}");
        }
    }
    let mesh_period = values::chapter2_geometry().unwrap().mesh_angle() / v.pinion_speed;
    let t_m = (v.contact_ratio - 1.0) * mesh_period;
    assert!((t_m - 0.0015).abs() <= 0.5e-4, "T_m = {t_m}");
}
