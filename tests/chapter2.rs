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
            "2e-6",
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
        "tables.md",
    ] {
        assert!(files.contains(&figure), "{figure} not listed: {files:?}");
    }
    // Fig. 2.16: one row per μ.
    let fig16 = fs::read_to_string(out.join("fig2_16_center_distance_vs_mu.csv")).unwrap();
    assert_eq!(fig16.lines().count(), 1 + 6);
    fs::remove_dir_all(&out).unwrap();
}
