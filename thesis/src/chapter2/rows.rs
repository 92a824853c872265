//! Chapter 2's printed numbers and the rows that set ours beside them: the one place where
//! a thesis value, its acceptance band and the band's reason are written down.
//!
//! Every function here is pure: it takes our measured values (mm, mm/s, s, %) and returns
//! [`Comparison`] rows. Nothing here runs a model, so the same rows judge the examples'
//! runs (`examples/chapter2.rs`, `examples/quickstart.rs`) and the trivial models of
//! `tests/trivial_models.rs` (a rigid pair, μ without effect, load without effect).
//!
//! The bands ([`BANDS`]): every one two-sided, on the quantity that varies, and too narrow
//! for a trivial model to pass; a report-only row says why in its tolerance column.

use geardyn::analysis::{fraction_above, quantile};
use geardyn::studies::{Comparison, Tolerance};
use geardyn::Result;

// ---------------------------------------------------------------------------------------
// The thesis's numbers
// ---------------------------------------------------------------------------------------

/// Table 2.1: the backlash half-gap `b` (mm).
pub const BACKLASH_MM: f64 = 0.05;

/// Section 2.4's friction coefficients.
pub const SECTION_2_4_MUS: [f64; 2] = [0.0, 0.04];
/// Section 2.4's times (s).
pub const SECTION_2_4_TIMES: [f64; 2] = [0.1, 0.7];
/// Observable δ of [`SECTION_2_4`] (the Chapter 2 pair's first).
pub const DELTA: usize = 0;
/// Observable δ̇ of [`SECTION_2_4`].
pub const DELTA_DOT: usize = 1;
/// Section 2.4.2's text (Figs. 2.9–2.12): (observable, time index, [mean μ = 0, mean
/// μ = 0.04], [std μ = 0, std μ = 0.04]), in mm and mm/s (the unit of δ̇ is unstated).
pub const SECTION_2_4: [(usize, usize, [f64; 2], [f64; 2]); 4] = [
    (DELTA, 0, [-0.0296, -0.0293], [0.0322, 0.0414]),
    (DELTA, 1, [0.0450, 0.0412], [0.0265, 0.0194]),
    (DELTA_DOT, 0, [-0.196, -0.283], [0.322, 0.814]),
    (DELTA_DOT, 1, [0.231, 0.376], [0.185, 0.294]),
];

/// Section 2.5's friction coefficients (Tables 2.4–2.5, Figs. 2.16–2.20).
pub const SECTION_2_5_MUS: [f64; 6] = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05];
/// Table 2.4: δ (mm) at 0.4 s under the constant load S1, at [`SECTION_2_5_MUS`].
pub const TABLE_2_4_DELTA: [f64; 6] = [0.0515, 0.0431, 0.0511, 0.0515, 0.0508, 0.0453];
/// Table 2.4: δ̇ (mm/s assumed) at 0.4 s, as [`TABLE_2_4_DELTA`].
pub const TABLE_2_4_DELTA_DOT: [f64; 6] = [-2.167, -10.59, 7.079, 6.854, -9.459, -28.38];
/// Table 2.5: percentage of paths with δ ∈ [0.04, 0.055] mm at 0.4 s.
pub const TABLE_2_5_DELTA: [f64; 6] = [91.0, 89.0, 85.0, 76.0, 87.0, 85.0];
/// Table 2.5: percentage of paths with δ̇ ∈ [−16, 16] at 0.4 s.
pub const TABLE_2_5_DELTA_DOT: [f64; 6] = [80.0, 79.0, 90.0, 90.0, 89.0, 87.0];
/// Table 2.5's text: the μ of the lowest δ and the lowest δ̇ probability.
pub const TABLE_2_5_LOWEST: [f64; 2] = [0.03, 0.01];
/// Section 2.5.1.3: center distances over [0.35, 0.4] s at μ = 0.04 (mm/s^½): S1, S2, S3.
pub const CENTER: [f64; 3] = [0.34, 0.44, 0.59];
/// Section 2.5.1.3: paths of the first 100 whose center distance is above S1's (%).
pub const ABOVE_S1_PERCENT: f64 = 93.0;
/// The realisations of that count.
pub const ABOVE_S1_PATHS: usize = 100;
/// Transient durations read off the figures (s): Fig. 2.6 deterministic and stochastic
/// (μ = 0.04, the stochastic one also Fig. 2.8's), Fig. 2.8 stochastic at μ = 0, Fig. 2.14
/// S1 (μ = 0.04).
pub const FIG_2_6_DETERMINISTIC: f64 = 0.3;
/// Fig. 2.6 (and 2.8): the stochastic transient at μ = 0.04 (s).
pub const FIG_2_6_STOCHASTIC: f64 = 0.6;
/// Fig. 2.8: the stochastic transient at μ = 0 (s).
pub const FIG_2_8_STOCHASTIC_MU0: f64 = 0.2;
/// Fig. 2.14: the transient under S1 at μ = 0.04 (s).
pub const FIG_2_14_S1: f64 = 0.35;
/// Fig. 2.14: S2 and S3 (two of two paths) not steady by 0.4 s (%).
pub const FIG_2_14_NOT_STEADY: f64 = 100.0;
/// Fig. 2.17's text: the two narrowest and the two widest center-distance ranges (μ).
pub const FIG_2_17_NARROWEST: [f64; 2] = [0.0, 0.02];
/// Fig. 2.17's text: the two widest center-distance ranges (μ).
pub const FIG_2_17_WIDEST: [f64; 2] = [0.01, 0.03];
/// Figs. 2.19–2.20: how far (in standard errors of our mean) the stochastic mean δ̇ must be
/// from S1's to be "not in the center region around" it.
pub const NOT_NEAR_SE: f64 = 3.0;

/// The share of paths unsettled by 0.4 s that makes two of two unsettled paths (the
/// thesis's S2, S3) at least 10 % likely: `p² ≥ 0.1` (%).
pub fn not_steady_floor() -> f64 {
    100.0 * 0.1f64.sqrt()
}

// ---------------------------------------------------------------------------------------
// The bands and their reasons
// ---------------------------------------------------------------------------------------

/// One kind of row: which rows, the band, and why.
#[derive(Debug, Clone, Copy)]
pub struct Band {
    /// The rows it applies to.
    pub rows: &'static str,
    /// The tolerance, as written in the comparison.
    pub tolerance: &'static str,
    /// Why this band (two-sided, on what varies, failing the trivial models).
    pub reason: &'static str,
}

/// Every band of the Chapter 2 rows, with its reason.
pub const BANDS: &[Band] = &[
    Band {
        rows: "§2.4 std δ (0.1, 0.7 s; μ = 0, 0.04)",
        tolerance: "20%",
        reason: "the thesis states no sample size; 100 paths (its §2.5 count) give a std a standard error of 7 %, so 20 % is 3 of them; a pair whose load has no effect (std 0) fails",
    },
    Band {
        rows: "§2.4 std δ̇",
        tolerance: "×2",
        reason: "the thesis's δ̇ unit is unstated (neither mm/s nor m/s fits its δ), so only the order is testable",
    },
    Band {
        rows: "§2.4 means of δ and δ̇",
        tolerance: "±0.1 × the thesis's std",
        reason: "a mean is judged on the scale of the spread: a tenth of the thesis's std is one standard error of a 100-path mean; a rigid pair at δ ≡ b is 0.19 std off at 0.7 s (μ = 0) and fails, a wider band (0.2 std) would pass it",
    },
    Band {
        rows: "Table 2.4 δ − b (six μ)",
        tolerance: "25%",
        reason: "δ ≈ b + 1 µm: compared on the mesh deflection δ − b, the part that moves; printed to ±0.05 µm (3–6 %); 25 % fails a rigid pair (δ − b = 0) and a friction-blind one (every μ at μ = 0's 1.5 µm) at 4 of 5 μ",
    },
    Band {
        rows: "Table 2.4 δ̇",
        tolerance: "report",
        reason: "a snapshot of the contact ringing at one instant: it swings by ±50 mm/s when ω1 moves by 0.1 rad/s, so no band on it tests the model",
    },
    Band {
        rows: "Table 2.5 share outside each interval, 100 − p (twelve cells)",
        tolerance: "×2",
        reason: "compared on the share outside (9–24 %), the part that varies: a pair that never leaves the interval (0 % outside) fails; a factor of 2 about a share of 15 % (7.5–30 %) spans 2 to 4 binomial standard errors of 100 paths",
    },
    Band {
        rows: "Table 2.5 μ of the lowest probability (δ: 0.03, δ̇: 0.01)",
        tolerance: "±0 on 1/0",
        reason: "a statement of the text, 1 when ours has its strictly lowest probability at that μ (a tie fails)",
    },
    Band {
        rows: "center distance S1 (μ = 0.04)",
        tolerance: "20%",
        reason: "in-sample: S1 is one of the identification's targets, so the row checks the fit, not a prediction; 20 % as the identification accepts it (docs/assumptions.md); a rigid pair (d = 0) fails",
    },
    Band {
        rows: "center distance S2, S3",
        tolerance: "in [our 10 %, 90 % quantiles]",
        reason: "each is one random path of the thesis: its value is tested as lying within our 10–90 % range over paths (ours: the median); comparing it with one path of ours would be seed luck; a pair whose load has no effect (every path at S1) fails",
    },
    Band {
        rows: "paths above S1, first 100 (93 %)",
        tolerance: "±10",
        reason: "percentage points: the binomial standard error is 2.6 points for the thesis and up to 5 for our 100 paths, so 10 points is about 2 combined standard errors; a rigid pair or a load without effect (no path above S1) fails",
    },
    Band {
        rows: "transient durations, Figs. 2.6, 2.8, 2.14 S1",
        tolerance: "×2",
        reason: "read by eye off a figure, and the settling rule (±5 % of δ's late mean) is ours; a response not settled within the run is written −1 and fails; a rigid pair (settled at 0 s) fails",
    },
    Band {
        rows: "Fig. 2.14: share of paths not steady by 0.4 s (S2, S3)",
        tolerance: "±68.4 on 100",
        reason: "two of two unsettled paths are at least 10 % likely only if at least √0.1 = 31.6 % of paths are unsettled; a load without effect (every path settles as S1 does) fails",
    },
    Band {
        rows: "Fig. 2.17 ranking (four statements)",
        tolerance: "±0 on 1/0",
        reason: "one row per statement of the text (μ = 0, 0.02 among the two narrowest ranges max − min, μ = 0.01, 0.03 among the two widest), so each shows whether it holds; a tie counts against, so μ without effect fails all four",
    },
    Band {
        rows: "Figs. 2.19–2.20: stochastic mean δ̇ at 0.4 s not near S1's (six μ)",
        tolerance: "±0 on 1/0",
        reason: "'did not fall in the center region' read as 'distinguishable from S1 by the sample': 1 when the mean is more than 3 of its standard errors from S1; a load without effect (mean = S1) fails",
    },
];

/// [`BANDS`] as a Markdown table.
pub fn bands_markdown() -> String {
    let mut s = String::from("| rows | tolerance | why |\n|---|---|---|\n");
    for b in BANDS {
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            b.rows, b.tolerance, b.reason
        ));
    }
    s
}

// ---------------------------------------------------------------------------------------
// Measured values
// ---------------------------------------------------------------------------------------

/// A mean and standard deviation with their standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moment {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean.
    pub mean_se: f64,
    /// Standard deviation.
    pub std: f64,
    /// Standard error of the standard deviation.
    pub std_se: f64,
}

/// A percentage and its standard error (points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    /// Percentage.
    pub percent: f64,
    /// Its standard error (points).
    pub se: f64,
}

/// The measured transient durations (s; `None`: not settled within the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transients {
    /// Fig. 2.6: δ under the deterministic load, μ = 0.04 (0.7 s run).
    pub deterministic_mu004: Option<f64>,
    /// Figs. 2.6, 2.8: δ of one path under the white-noise load, μ = 0.04.
    pub stochastic_mu004: Option<f64>,
    /// Fig. 2.8: δ of one path under the white-noise load, μ = 0.
    pub stochastic_mu0: Option<f64>,
    /// Fig. 2.14: δ under S1, μ = 0.04 (0.4 s run).
    pub s1: Option<f64>,
    /// Fig. 2.14: share of the diffusion-load paths not steady by 0.4 s, μ = 0.04.
    pub not_steady: Share,
}

/// The horizon of the white-noise runs behind [`Transients`] (s).
pub const WHITE_NOISE_HORIZON: f64 = 0.7;
/// The horizon of the diffusion-load runs behind [`Transients`] (s).
pub const DIFFUSION_HORIZON: f64 = 0.4;

// ---------------------------------------------------------------------------------------
// Rows
// ---------------------------------------------------------------------------------------

/// The index of `mu` in `mus` (to a rounding error).
fn index_of(mus: &[f64], mu: f64) -> Result<usize> {
    mus.iter()
        .position(|&m| (m - mu).abs() < 1e-12)
        .ok_or(geardyn::Error::Config(geardyn::ConfigError::OutOfRange {
            name: "friction coefficient",
            value: mu,
            range: "the thesis's values",
        }))
}

/// §2.4 (Figs. 2.9–2.12): means and standard deviations of δ and δ̇ at 0.1 and 0.7 s,
/// μ = 0 and 0.04, `ours[h][j]` beside [`SECTION_2_4`]`[h]` at μ = [`SECTION_2_4_MUS`]`[j]`
/// (mm, mm/s): 16 rows.
pub fn section_2_4(ours: &[[Moment; 2]; 4]) -> Result<Comparison> {
    let mut c = Comparison::new();
    for (h, &(k, ti, tm, ts)) in SECTION_2_4.iter().enumerate() {
        let (name, unit) = if k == DELTA {
            ("delta", "mm")
        } else {
            ("delta_dot", "mm/s")
        };
        for j in 0..2 {
            let m = ours[h][j];
            let item = |what: &str| {
                format!(
                    "{what} {name} ({unit}), t = {} s, mu = {}",
                    SECTION_2_4_TIMES[ti], SECTION_2_4_MUS[j]
                )
            };
            c.push(
                item("mean"),
                tm[j],
                m.mean,
                m.mean_se,
                Tolerance::Absolute(0.1 * ts[j]),
            )?;
            let band = if k == DELTA {
                Tolerance::Relative(0.2)
            } else {
                Tolerance::Factor(2.0)
            };
            c.push(item("std"), ts[j], m.std, m.std_se, band)?;
        }
    }
    Ok(c)
}

/// Table 2.4: `(μ, δ mm, δ̇ mm/s)` at 0.4 s under S1, δ compared as δ − b (µm), δ̇
/// reported: two rows per μ.
pub fn table_2_4(measured: &[(f64, f64, f64)]) -> Result<Comparison> {
    let mut c = Comparison::new();
    for &(mu, delta, delta_dot) in measured {
        let j = index_of(&SECTION_2_5_MUS, mu)?;
        c.push(
            format!("Table 2.4 delta - b at 0.4 s under S1 (um), mu = {mu}"),
            (TABLE_2_4_DELTA[j] - BACKLASH_MM) * 1e3,
            (delta - BACKLASH_MM) * 1e3,
            0.0,
            Tolerance::Relative(0.25),
        )?;
        c.push(
            format!("Table 2.4 delta_dot at 0.4 s under S1 (mm/s), mu = {mu}"),
            TABLE_2_4_DELTA_DOT[j],
            delta_dot,
            0.0,
            Tolerance::report(
                "a snapshot of the contact ringing; it swings by ±50 mm/s when ω1 moves by 0.1 rad/s",
            ),
        )?;
    }
    Ok(c)
}

/// Table 2.5: `(μ, δ inside, δ̇ inside)` in percent of paths at 0.4 s, compared on the share
/// outside (100 − p): two rows per μ, and with all six μ the two statements of the text on
/// the μ of the lowest probability.
pub fn table_2_5(measured: &[(f64, Share, Share)]) -> Result<Comparison> {
    let mut c = Comparison::new();
    for &(mu, d, v) in measured {
        let j = index_of(&SECTION_2_5_MUS, mu)?;
        c.push(
            format!("Table 2.5 delta outside [0.04, 0.055] mm (%), mu = {mu}"),
            100.0 - TABLE_2_5_DELTA[j],
            100.0 - d.percent,
            d.se,
            Tolerance::Factor(2.0),
        )?;
        c.push(
            format!("Table 2.5 delta_dot outside [-16, 16] mm/s (%), mu = {mu}"),
            100.0 - TABLE_2_5_DELTA_DOT[j],
            100.0 - v.percent,
            v.se,
            Tolerance::Factor(2.0),
        )?;
    }
    if measured.len() == SECTION_2_5_MUS.len() {
        for (which, name, lowest) in [
            (0, "delta", TABLE_2_5_LOWEST[0]),
            (1, "delta_dot", TABLE_2_5_LOWEST[1]),
        ] {
            let p = |r: &(f64, Share, Share)| if which == 0 { r.1 } else { r.2 }.percent;
            let at = measured
                .iter()
                .find(|r| (r.0 - lowest).abs() < 1e-12)
                .map(p);
            let holds = at.is_some_and(|low| {
                measured
                    .iter()
                    .filter(|r| (r.0 - lowest).abs() >= 1e-12)
                    .all(|r| p(r) > low)
            });
            c.push(
                format!("Table 2.5: lowest {name} probability at mu = {lowest} (1 = ours too)"),
                1.0,
                if holds { 1.0 } else { 0.0 },
                0.0,
                Tolerance::Absolute(0.0),
            )?;
        }
    }
    Ok(c)
}

/// Section 2.5.1.3 at μ = 0.04: S1's center distance `s1` and every path's `distances`
/// (mm/s^½, in path order): S1 with its band, S2 and S3 as "the thesis's path lies within
/// our 10–90 % range over paths", and the share of the first 100 above S1.
pub fn center_distances(s1: f64, distances: &[f64]) -> Result<Comparison> {
    let mut c = Comparison::new();
    c.push(
        "center distance S1 (mm/s^1/2), mu = 0.04",
        CENTER[0],
        s1,
        0.0,
        Tolerance::Relative(0.2),
    )?;
    let (low, median, high) = (
        quantile(distances, 0.1)?,
        quantile(distances, 0.5)?,
        quantile(distances, 0.9)?,
    );
    for (k, name) in [(1, "S2"), (2, "S3")] {
        c.push(
            format!(
                "center distance {name} (mm/s^1/2), mu = 0.04: in our 10-90 % range of {} paths (ours: median)",
                distances.len()
            ),
            CENTER[k],
            median,
            0.0,
            Tolerance::Contains { low, high },
        )?;
    }
    let first = &distances[..ABOVE_S1_PATHS.min(distances.len())];
    let above = fraction_above(first, s1)?;
    c.push(
        format!("paths above S1, first {} (%), mu = 0.04", above.trials()),
        ABOVE_S1_PERCENT,
        above.percent(),
        100.0 * above.standard_error(),
        Tolerance::Absolute(10.0),
    )?;
    Ok(c)
}

/// A duration, or −1 for one that did not settle within the run (so that it fails a
/// factor band instead of vanishing).
fn duration_or_flag(d: Option<f64>) -> f64 {
    d.unwrap_or(-1.0)
}

/// The transient durations of Figs. 2.6, 2.8 and 2.14, and Fig. 2.14's "S2 and S3 not
/// steady by 0.4 s" as the share of our paths not steady by then: five rows.
pub fn transients(t: &Transients) -> Result<Comparison> {
    let mut c = Comparison::new();
    let noise = |what: &str| {
        format!("transient duration (s; -1 = not settled by {WHITE_NOISE_HORIZON} s), {what}")
    };
    for (item, thesis, ours) in [
        (
            noise("Fig. 2.6, deterministic load, mu = 0.04"),
            FIG_2_6_DETERMINISTIC,
            t.deterministic_mu004,
        ),
        (
            noise("Figs. 2.6 and 2.8, stochastic load, mu = 0.04"),
            FIG_2_6_STOCHASTIC,
            t.stochastic_mu004,
        ),
        (
            noise("Fig. 2.8, stochastic load, mu = 0"),
            FIG_2_8_STOCHASTIC_MU0,
            t.stochastic_mu0,
        ),
        (
            format!(
                "transient duration (s; -1 = not settled by {DIFFUSION_HORIZON} s), Fig. 2.14, S1, mu = 0.04"
            ),
            FIG_2_14_S1,
            t.s1,
        ),
    ] {
        c.push(
            item,
            thesis,
            duration_or_flag(ours),
            0.0,
            Tolerance::Factor(2.0),
        )?;
    }
    c.push(
        format!("paths not steady by {DIFFUSION_HORIZON} s (%), Fig. 2.14 S2 and S3, mu = 0.04"),
        FIG_2_14_NOT_STEADY,
        t.not_steady.percent,
        t.not_steady.se,
        Tolerance::Absolute(FIG_2_14_NOT_STEADY - not_steady_floor()),
    )?;
    Ok(c)
}

/// Fig. 2.17's four ranking statements from `(μ, range)`, the range being max − min of
/// the center distances at μ: one 1/0 row each. "μ among the two narrowest" holds when at
/// most one other μ has a range at or below its own (a tie counts against), "among the
/// two widest" likewise from above.
pub fn fig_2_17_ranking(ranges: &[(f64, f64)]) -> Result<Comparison> {
    let mut c = Comparison::new();
    for (mus, narrow) in [(FIG_2_17_NARROWEST, true), (FIG_2_17_WIDEST, false)] {
        for mu in mus {
            let own = ranges
                .iter()
                .find(|r| (r.0 - mu).abs() < 1e-12)
                .map(|r| r.1);
            let holds = own.is_some_and(|own| {
                let rivals = ranges
                    .iter()
                    .filter(|r| (r.0 - mu).abs() >= 1e-12)
                    .filter(|r| if narrow { r.1 <= own } else { r.1 >= own })
                    .count();
                rivals <= 1
            });
            c.push(
                format!(
                    "Fig. 2.17: mu = {mu} among the two {} center-distance ranges (1 = ours too)",
                    if narrow { "narrowest" } else { "widest" }
                ),
                1.0,
                if holds { 1.0 } else { 0.0 },
                0.0,
                Tolerance::Absolute(0.0),
            )?;
        }
    }
    Ok(c)
}

/// Figs. 2.19–2.20: "the mean of δ̇ did not fall in the center region around" S1's, from
/// `(μ, stochastic mean δ̇, its standard error, S1's δ̇)` at 0.4 s (mm/s): one 1/0 row per
/// μ, 1 when the two differ by more than [`NOT_NEAR_SE`] standard errors of the mean.
pub fn figs_2_19_2_20(measured: &[(f64, f64, f64, f64)]) -> Result<Comparison> {
    let mut c = Comparison::new();
    for &(mu, mean, se, s1) in measured {
        index_of(&SECTION_2_5_MUS, mu)?;
        let off = (mean - s1).abs();
        let holds = off > NOT_NEAR_SE * se;
        c.push(
            format!(
                "Figs. 2.19-2.20: stochastic mean delta_dot at 0.4 s more than {NOT_NEAR_SE} se from S1's (1 = yes), mu = {mu}"
            ),
            1.0,
            if holds { 1.0 } else { 0.0 },
            0.0,
            Tolerance::Absolute(0.0),
        )?;
    }
    Ok(c)
}

// ---------------------------------------------------------------------------------------
// The targets
// ---------------------------------------------------------------------------------------

/// One reproduction target: at least `needed` of the rows whose items start
/// with one of `prefixes` within their bands.
#[derive(Debug, Clone, Copy)]
pub struct Target {
    /// What is asked.
    pub name: &'static str,
    /// The rows it counts.
    pub prefixes: &'static [&'static str],
    /// How many of them must be within.
    pub needed: usize,
}

/// The targets of the Chapter 2 rows at the adopted values.
pub const TARGETS: &[Target] = &[
    Target {
        name: "Table 2.4 δ − b within 25 % for at least 4 of the 6 μ",
        prefixes: &["Table 2.4 delta - b"],
        needed: 4,
    },
    Target {
        name: "transient durations of Figs. 2.6 and 2.8 within a factor of 2",
        prefixes: &["transient duration (s; -1 = not settled by 0.7 s)"],
        needed: 3,
    },
    Target {
        name: "93 % of the paths above S1 within 10 points",
        prefixes: &["paths above S1"],
        needed: 1,
    },
    Target {
        name: "Table 2.5's share outside within a factor of 2 for at least 8 of 12 cells",
        prefixes: &["Table 2.5 delta outside", "Table 2.5 delta_dot outside"],
        needed: 8,
    },
    Target {
        name: "S2 and S3 inside our 10–90 % range",
        prefixes: &["center distance S2", "center distance S3"],
        needed: 2,
    },
    Target {
        name: "§2.4 std δ within 20 %",
        prefixes: &["std delta (mm)"],
        needed: 4,
    },
    Target {
        name: "§2.4 std δ̇ within a factor of 2",
        prefixes: &["std delta_dot"],
        needed: 4,
    },
];

/// Each target that `table` has rows for: (target, rows within, rows counted, met).
pub fn targets(table: &Comparison) -> Vec<(&'static Target, usize, usize, bool)> {
    TARGETS
        .iter()
        .filter_map(|t| {
            let rows: Vec<_> = table
                .rows()
                .iter()
                .filter(|r| t.prefixes.iter().any(|p| r.item().starts_with(p)))
                .collect();
            let within = rows.iter().filter(|r| r.within() == Some(true)).count();
            (!rows.is_empty()).then_some((t, within, rows.len(), within >= t.needed))
        })
        .collect()
}

/// [`targets`] as a Markdown table.
pub fn targets_markdown(table: &Comparison) -> String {
    let mut s = String::from("| target | rows within | met |\n|---|---|---|\n");
    for (t, within, of, met) in targets(table) {
        s.push_str(&format!(
            "| {} | {within} of {of} (needed {}) | {} |\n",
            t.name,
            t.needed,
            if met { "yes" } else { "**no**" }
        ));
    }
    s
}
