//! The Chapter 2 rows (`geardyn_thesis::chapter2::rows`) against trivial models: a band that
//! a model without the physics passes does not test the physics. Each model's measured
//! values are synthesised (no run), fed to the same functions that judge the examples'
//! runs, and the rows it must fail are named:
//!
//! - the thesis's own numbers pass every row (the bands are not so narrow that the thesis
//!   would fail them);
//! - (a) a rigid pair at δ ≡ b (δ̇ ≡ 0, never outside an interval, center distance 0,
//!   settled at once) fails every row that has a band;
//! - (b) μ without effect (every μ at the thesis's μ = 0 numbers) fails the rows where
//!   the thesis reports an effect of μ beyond its band;
//! - (c) load without effect (stochastic = deterministic: std 0, every path at S1) fails
//!   every row on a spread, a share or a stochastic-against-deterministic statement.

use geardyn::studies::{Comparison, Tolerance};
use geardyn_thesis::chapter2::rows::{self as ch2_rows, Moment, Share, Transients};

/// Everything the rows take.
#[derive(Clone)]
struct Measured {
    section_2_4: [[Moment; 2]; 4],
    table_2_4: Vec<(f64, f64, f64)>,
    table_2_5: Vec<(f64, Share, Share)>,
    s1_center: f64,
    distances: Vec<f64>,
    transients: Transients,
    ranges: Vec<(f64, f64)>,
    delta_dot_means: Vec<(f64, f64, f64, f64)>,
}

/// The comparison of chapter2's `comparison.csv`, in its order.
fn rows(m: &Measured) -> Comparison {
    let mut c = ch2_rows::section_2_4(&m.section_2_4).unwrap();
    c.extend(ch2_rows::transients(&m.transients).unwrap());
    c.extend(ch2_rows::center_distances(m.s1_center, &m.distances).unwrap());
    c.extend(ch2_rows::fig_2_17_ranking(&m.ranges).unwrap());
    c.extend(ch2_rows::table_2_4(&m.table_2_4).unwrap());
    c.extend(ch2_rows::figs_2_19_2_20(&m.delta_dot_means).unwrap());
    c.extend(ch2_rows::table_2_5(&m.table_2_5).unwrap());
    c
}

const MUS: [f64; 6] = ch2_rows::SECTION_2_5_MUS;

fn share(percent: f64) -> Share {
    Share { percent, se: 0.0 }
}

/// The thesis's own numbers, and for what it shows only as a figure or a statement,
/// values that agree with it.
fn thesis() -> Measured {
    let section_2_4 = ch2_rows::SECTION_2_4.map(|(_, _, tm, ts)| {
        [0, 1].map(|j| Moment {
            mean: tm[j],
            mean_se: 0.0,
            std: ts[j],
            std_se: 0.0,
        })
    });
    // 7 of the first 100 at or below S1 (0.30), 93 spread over 0.35–0.70: the 10–90 %
    // range holds 0.44 and 0.59
    let mut distances = vec![0.30; 7];
    distances.extend((0..93).map(|i| 0.35 + 0.35 * i as f64 / 92.0));
    Measured {
        section_2_4,
        table_2_4: (0..6)
            .map(|j| {
                (
                    MUS[j],
                    ch2_rows::TABLE_2_4_DELTA[j],
                    ch2_rows::TABLE_2_4_DELTA_DOT[j],
                )
            })
            .collect(),
        table_2_5: (0..6)
            .map(|j| {
                (
                    MUS[j],
                    share(ch2_rows::TABLE_2_5_DELTA[j]),
                    share(ch2_rows::TABLE_2_5_DELTA_DOT[j]),
                )
            })
            .collect(),
        s1_center: ch2_rows::CENTER[0],
        distances,
        transients: Transients {
            deterministic_mu004: Some(ch2_rows::FIG_2_6_DETERMINISTIC),
            stochastic_mu004: Some(ch2_rows::FIG_2_6_STOCHASTIC),
            stochastic_mu0: Some(ch2_rows::FIG_2_8_STOCHASTIC_MU0),
            s1: Some(ch2_rows::FIG_2_14_S1),
            not_steady: share(100.0),
        },
        // narrowest at 0 and 0.02, widest at 0.01 and 0.03
        ranges: MUS
            .iter()
            .copied()
            .zip([1.0, 4.0, 1.5, 3.5, 2.0, 2.5])
            .collect(),
        // the stochastic mean δ̇ 10 se away from S1's
        delta_dot_means: MUS
            .iter()
            .zip(ch2_rows::TABLE_2_4_DELTA_DOT)
            .map(|(&mu, s1)| (mu, s1 + 10.0, 1.0, s1))
            .collect(),
    }
}

/// (a) A rigid pair at δ ≡ b: δ̇ ≡ 0, every path inside both intervals, center distance
/// 0, settled at once.
fn rigid() -> Measured {
    let b = ch2_rows::BACKLASH_MM;
    let still = |k: usize| Moment {
        mean: if k == ch2_rows::DELTA { b } else { 0.0 },
        mean_se: 0.0,
        std: 0.0,
        std_se: 0.0,
    };
    Measured {
        section_2_4: ch2_rows::SECTION_2_4.map(|(k, ..)| [still(k), still(k)]),
        table_2_4: MUS.iter().map(|&mu| (mu, b, 0.0)).collect(),
        table_2_5: MUS
            .iter()
            .map(|&mu| (mu, share(100.0), share(100.0)))
            .collect(),
        s1_center: 0.0,
        distances: vec![0.0; 300],
        transients: Transients {
            deterministic_mu004: Some(0.0),
            stochastic_mu004: Some(0.0),
            stochastic_mu0: Some(0.0),
            s1: Some(0.0),
            not_steady: share(0.0),
        },
        ranges: MUS.iter().map(|&mu| (mu, 0.0)).collect(),
        delta_dot_means: MUS.iter().map(|&mu| (mu, 0.0, 0.0, 0.0)).collect(),
    }
}

/// (b) μ without effect: every μ gives the thesis's μ = 0 numbers (the rest as the
/// thesis: what it prints at one μ only stays).
fn mu_blind() -> Measured {
    let mut m = thesis();
    for pair in &mut m.section_2_4 {
        pair[1] = pair[0];
    }
    let (d0, v0) = (m.table_2_4[0].1, m.table_2_4[0].2);
    let (p0, q0) = (m.table_2_5[0].1, m.table_2_5[0].2);
    let r0 = m.ranges[0].1;
    for (j, &mu) in MUS.iter().enumerate() {
        m.table_2_4[j] = (mu, d0, v0);
        m.table_2_5[j] = (mu, p0, q0);
        m.ranges[j].1 = r0;
        m.delta_dot_means[j] = (mu, v0 + 10.0, 1.0, v0);
    }
    m.transients.stochastic_mu004 = m.transients.stochastic_mu0;
    m
}

/// (c) Load without effect: the stochastic response is the deterministic one — no spread,
/// every path at S1's state (Table 2.4), the same center distance and settling as S1.
fn load_blind() -> Measured {
    let mut m = thesis();
    for moment in m.section_2_4.iter_mut().flatten() {
        moment.std = 0.0;
    }
    let inside = |x: f64, (a, b): (f64, f64)| if (a..=b).contains(&x) { 100.0 } else { 0.0 };
    for (j, &mu) in MUS.iter().enumerate() {
        let (_, d, v) = m.table_2_4[j];
        m.table_2_5[j] = (
            mu,
            share(inside(d, (0.04, 0.055))),
            share(inside(v, (-16.0, 16.0))),
        );
        m.ranges[j].1 = 0.0;
        m.delta_dot_means[j] = (mu, v, 0.0, v);
    }
    m.distances = vec![m.s1_center; 300];
    m.transients.stochastic_mu004 = m.transients.deterministic_mu004;
    m.transients.not_steady = share(0.0);
    m
}

/// The items of the rows with a band that `m` misses.
fn failed(m: &Measured) -> Vec<String> {
    rows(m).outside().map(|r| r.item().to_string()).collect()
}

/// Asserts that every item starting with one of `prefixes` is among `failed`, and that
/// each prefix names at least one row.
fn assert_fails(model: &str, m: &Measured, prefixes: &[&str]) {
    let table = rows(m);
    let failed = failed(m);
    for p in prefixes {
        let named: Vec<_> = table
            .rows()
            .iter()
            .filter(|r| r.item().starts_with(p))
            .collect();
        assert!(!named.is_empty(), "{model}: no row starts with {p:?}");
        for r in named {
            assert!(
                failed.iter().any(|f| f == r.item()),
                "{model} passes {:?}: thesis {}, ours {}, {}",
                r.item(),
                r.published(),
                r.ours(),
                r.tolerance().label()
            );
        }
    }
}

fn count_within(table: &Comparison, prefix: &str) -> (usize, usize) {
    let rows: Vec<_> = table
        .rows()
        .iter()
        .filter(|r| r.item().starts_with(prefix))
        .collect();
    (
        rows.iter().filter(|r| r.within() == Some(true)).count(),
        rows.len(),
    )
}

#[test]
fn every_row_is_two_sided_and_a_report_says_why() {
    let table = rows(&thesis());
    assert_eq!(table.rows().len(), 61);
    for r in table.rows() {
        match r.tolerance() {
            Tolerance::Relative(f) | Tolerance::Absolute(f) | Tolerance::StandardErrors(f) => {
                assert!(f.is_finite() && *f >= 0.0, "{}", r.item())
            }
            Tolerance::Factor(f) => assert!(f.is_finite() && *f >= 1.0, "{}", r.item()),
            Tolerance::Contains { low, high } => assert!(low <= high, "{}", r.item()),
            Tolerance::Report(reason) => {
                assert!(reason.trim().len() > 20, "{}: {reason:?}", r.item());
                // the only report rows: Table 2.4's δ̇ snapshots
                assert!(
                    r.item().starts_with("Table 2.4 delta_dot"),
                    "{} is report-only",
                    r.item()
                );
            }
        }
        // the label reads back to the same band
        assert_eq!(
            &Tolerance::parse(&r.tolerance().label()).unwrap(),
            r.tolerance()
        );
    }
    assert_eq!(
        table.rows().iter().filter(|r| r.within().is_none()).count(),
        6
    );
    // every band has its reason
    assert!(ch2_rows::BANDS.iter().all(|b| b.reason.len() > 40));
    let back = Comparison::from_csv(&table.to_csv()).unwrap();
    assert_eq!(back, table);
}

#[test]
fn the_thesis_own_numbers_pass_every_row() {
    let table = rows(&thesis());
    let outside: Vec<_> = table.outside().map(|r| r.item()).collect();
    assert!(outside.is_empty(), "{outside:?}");
}

#[test]
fn the_thesis_meets_every_target_and_no_trivial_model_meets_them_all() {
    let met = |m: &Measured| -> Vec<bool> {
        let t = ch2_rows::targets(&rows(m));
        assert_eq!(t.len(), ch2_rows::TARGETS.len());
        t.into_iter().map(|(.., met)| met).collect()
    };
    assert!(met(&thesis()).iter().all(|&m| m));
    assert!(met(&rigid()).iter().all(|&m| !m));
    // μ without effect misses Table 2.4's target (and meets Table 2.5's: see above)
    assert!(!met(&mu_blind())[0]);
    // load without effect misses every target on a spread or a share
    let load = met(&load_blind());
    for (k, name) in [
        (2, "93 %"),
        (3, "Table 2.5"),
        (4, "S2, S3"),
        (5, "std δ"),
        (6, "std δ̇"),
    ] {
        assert!(!load[k], "load without effect meets the {name} target");
    }
    let md = ch2_rows::targets_markdown(&rows(&rigid()));
    assert_eq!(md.lines().count(), 2 + ch2_rows::TARGETS.len());
}

#[test]
fn a_rigid_pair_fails_every_row_with_a_band() {
    let table = rows(&rigid());
    let passed: Vec<_> = table
        .rows()
        .iter()
        .filter(|r| r.within() == Some(true))
        .map(|r| r.item())
        .collect();
    assert!(passed.is_empty(), "the rigid pair passes {passed:?}");
    assert_fails(
        "rigid pair",
        &rigid(),
        &[
            "mean delta (mm)",
            "std delta (mm)",
            "mean delta_dot",
            "std delta_dot",
            "Table 2.4 delta - b",
            "Table 2.5 delta outside",
            "Table 2.5 delta_dot outside",
            "center distance S1",
            "center distance S2",
            "center distance S3",
            "paths above S1",
            "transient duration",
            "paths not steady",
            "Fig. 2.17",
            "Figs. 2.19-2.20",
        ],
    );
}

#[test]
fn mu_without_effect_fails_the_rows_where_the_thesis_sees_friction() {
    let m = mu_blind();
    assert_fails(
        "mu without effect",
        &m,
        &[
            "std delta (mm), t = 0.1 s, mu = 0.04",
            "std delta (mm), t = 0.7 s, mu = 0.04",
            "std delta_dot (mm/s), t = 0.1 s, mu = 0.04",
            "Table 2.4 delta - b at 0.4 s under S1 (um), mu = 0.01",
            "Table 2.4 delta - b at 0.4 s under S1 (um), mu = 0.02",
            "Table 2.4 delta - b at 0.4 s under S1 (um), mu = 0.04",
            "Table 2.4 delta - b at 0.4 s under S1 (um), mu = 0.05",
            "Table 2.5 delta outside [0.04, 0.055] mm (%), mu = 0.03",
            "Table 2.5: lowest",
            "transient duration (s; -1 = not settled by 0.7 s), Figs. 2.6 and 2.8, stochastic load, mu = 0.04",
            "Fig. 2.17",
        ],
    );
    let table = rows(&m);
    // the done-when target "Table 2.4 δ − b within 25 % for at least 4 of the 6 μ" fails
    let (within, of) = count_within(&table, "Table 2.4 delta - b");
    assert_eq!((within, of), (2, 6));
    // Table 2.5's shares vary with μ by less than a factor of 2: the cells alone cannot
    // see friction (11 of 12 pass), the statements on the lowest μ do
    let (within, of) = count_within(&table, "Table 2.5 delta");
    assert_eq!((within, of), (11, 12));
}

#[test]
fn load_without_effect_fails_every_row_on_a_spread_or_a_share() {
    assert_fails(
        "load without effect",
        &load_blind(),
        &[
            "std delta (mm)",
            "std delta_dot",
            "Table 2.5 delta outside",
            "Table 2.5 delta_dot outside",
            "Table 2.5: lowest",
            "center distance S2",
            "center distance S3",
            "paths above S1",
            "paths not steady",
            "Fig. 2.17",
            "Figs. 2.19-2.20",
        ],
    );
}

#[test]
fn a_duration_that_never_settles_fails_instead_of_vanishing() {
    let mut m = thesis();
    m.transients.stochastic_mu004 = None;
    let table = rows(&m);
    let row = table
        .rows()
        .iter()
        .find(|r| r.item().contains("Figs. 2.6 and 2.8, stochastic load"))
        .unwrap();
    assert_eq!(row.ours(), -1.0);
    assert_eq!(row.within(), Some(false));
    assert_eq!(table.rows().len(), 61);
}

#[test]
fn rows_refuse_a_friction_coefficient_the_thesis_has_no_value_for() {
    assert!(ch2_rows::table_2_4(&[(0.07, 0.05, 0.0)]).is_err());
    assert!(ch2_rows::table_2_5(&[(0.07, share(90.0), share(90.0))]).is_err());
}
