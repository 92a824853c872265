//! The quickstart example, run at a tiny size as a process: it exits 0 and writes every
//! CSV and SVG file it names.

mod common;

use std::fs;

#[test]
fn quickstart_tiny_run_writes_its_files() {
    let out = common::temp_out("quickstart");
    let common::Run { stdout, stderr, .. } = common::run_example(
        "quickstart",
        &["--paths", "2", "--dt", "2e-6", "--seed", "7"],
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
