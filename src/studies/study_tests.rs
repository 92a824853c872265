//! The ensemble studies against the Ornstein–Uhlenbeck process `dx = −x dt + σ dW`,
//! `x(0) = 0`: `x(t) ~ N(0, σ² (1 − e^{−2t}) / 2)` exactly, and `x` is linear in `σ` path by
//! path (common random numbers).

use nalgebra::SMatrix;

use super::{observed_order, PdfEnsemble, SensitivityTable, StepStudy};
use crate::error::{ConfigError, Error};
use crate::integrate::sde::Sra1;
use crate::system::{NoiseKind, State, StochasticSystem, System};

#[derive(Debug, Clone, Copy)]
struct Ou {
    sigma: f64,
}

impl System<1> for Ou {
    type Coeffs = ();
    const OBSERVABLES: &'static [&'static str] = &["x"];
    fn coeffs(&self, _t: f64) {}
    fn drift(&self, _t: f64, _c: &(), x: &State<1>, out: &mut State<1>) {
        out[0] = -x[0];
    }
    fn observe(&self, _t: f64, x: &State<1>, out: &mut [f64]) {
        out[0] = x[0];
    }
}

impl StochasticSystem<1, 1> for Ou {
    fn noise_kind(&self) -> NoiseKind {
        NoiseKind::Additive
    }
    fn diffusion(&self, _t: f64, _c: &(), _x: &State<1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.sigma;
    }
}

fn exact_std(sigma: f64, t: f64) -> f64 {
    sigma * ((1.0 - (-2.0 * t).exp()) / 2.0).sqrt()
}

#[test]
fn sensitivity_table_of_a_linear_response() {
    let (t, paths) = (0.5, 2000);
    let rows = [1.0, 2.0, 3.0];
    let cols = [0.5, 0.8];
    let table = SensitivityTable::new(&rows, &cols, paths, &[0.25, t], t, 0.01)
        .unwrap()
        .seed(11)
        .run(Sra1, |a, b| Ok((Ou { sigma: a * b }, State::<1>::zeros())))
        .unwrap();
    // each cell's std within 4 of its standard errors of the exact value (SRA1's weak
    // error at h = 0.01 is far below one standard error)
    for (i, &a) in rows.iter().enumerate() {
        for (j, &b) in cols.iter().enumerate() {
            let z = (table.std[i][j] - exact_std(a * b, t)) / table.std_se[i][j];
            assert!(z.abs() < 4.0, "cell ({i}, {j}): {z} standard errors");
        }
    }
    // common random numbers: the ratios are those of σ up to rounding, and so is every
    // jackknife replicate (zero standard error)
    let k1 = 0.8 / 0.5;
    let k2 = (2.0 / 1.0 + 3.0 / 2.0) / 2.0;
    assert!((table.kappa1.estimate - k1).abs() < 1e-12);
    assert!((table.kappa2.estimate - k2).abs() < 1e-12);
    assert!(table.kappa1.standard_error < 1e-12 && table.kappa2.standard_error < 1e-12);
    assert_eq!(table.kappa1.groups, 10);
    assert_eq!(table.cells[0][0].merged(None).unwrap().count(), paths);
}

#[test]
fn sensitivity_table_refuses_bad_input() {
    // one first parameter value, and a non-finite one
    for first in [&[1.0][..], &[1.0, f64::NAN][..]] {
        assert!(SensitivityTable::new(first, &[1.0, 2.0], 10, &[0.5], 0.5, 0.01).is_err());
    }
    assert!(matches!(
        SensitivityTable::new(&[1.0, 2.0], &[1.0, 2.0], 10, &[0.5], 0.4, 0.01),
        Err(Error::Config(ConfigError::NotAnOutputTime { .. }))
    ));
    let study = SensitivityTable::new(&[1.0, 2.0], &[1.0, 2.0], 10, &[0.5], 0.5, 0.01).unwrap();
    assert!(study.clone().groups(11).is_err());
    assert!(study.clone().groups(1).is_err());
    // an observable the system does not have is refused before anything runs
    let r = study
        .observable(1)
        .run(Sra1, |a, _| Ok((Ou { sigma: a }, State::<1>::zeros())));
    assert!(matches!(
        r,
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}

#[test]
fn step_study_of_the_ou_process() {
    let (t, sigma) = (1.0, 0.7);
    let r = StepStudy::new(&[0.02, 0.01, 0.005], 4000, &[0.5, t])
        .unwrap()
        .at(t)
        .unwrap()
        .seed(3)
        .run(&Ou { sigma }, Sra1, State::<1>::zeros())
        .unwrap();
    let steps: Vec<f64> = r.levels.iter().map(|l| l.dt).collect();
    assert_eq!(steps, [0.02, 0.01, 0.005]);
    for l in &r.levels {
        let m = &l.at[0];
        assert_eq!(m.count(), 4000);
        assert!((m.mean() / m.standard_error()).abs() < 4.0);
        let z = (m.std() - exact_std(sigma, t)) / m.std_standard_error();
        assert!(z.abs() < 4.0, "{z}");
        // the grid averages are the averages of the two output times' moments
        let s = (exact_std(sigma, 0.5) + exact_std(sigma, t)) / 2.0;
        let z = (l.std[0] - s) / m.std_standard_error();
        assert!(z.abs() < 4.0, "{z}");
        assert!(l.mean[0].abs() < 4.0 * l.mean_se[0]);
        assert!(l.seconds >= 0.0);
    }
    assert!(r.mean_difference_in_se(0, 2, 0).abs() < 4.0);
    assert!(r.std_difference_in_se(0, 1, 0).abs() < 4.0);
    assert!(r.mean_difference_in_se(0, 3, 0).is_nan());
    assert!(r.mean_difference_in_se(0, 1, 1).is_nan());
    let orders = r.orders(0);
    assert_eq!(orders.len(), 1);
    assert_eq!(orders[0].levels, [0, 1, 2]);
    let at = |l: usize| r.levels[l].at[0].mean();
    assert_eq!(orders[0].mean, observed_order(at(0), at(1), at(2)));
    // steps that do not halve have no order; without a time, no moments at it
    let r = StepStudy::new(&[0.02, 0.01, 0.004], 20, &[0.5, t])
        .unwrap()
        .run(&Ou { sigma }, Sra1, State::<1>::zeros())
        .unwrap();
    assert!(r.orders(0).is_empty() && r.levels.iter().all(|l| l.at.is_empty()));
    assert!(r.mean_difference_in_se(0, 1, 0).is_nan());
    // bad input: named errors before anything runs
    assert!(StepStudy::new(&[], 10, &[0.5]).is_err());
    assert!(StepStudy::new(&[0.0], 10, &[0.5]).is_err());
    assert!(StepStudy::new(&[f64::NAN], 10, &[0.5]).is_err());
    assert!(StepStudy::new(&[0.01; 65], 10, &[0.5]).is_err());
    assert!(StepStudy::new(&[0.01], 10, &[0.5, 0.4]).is_err());
    let study = StepStudy::new(&[0.01], 10, &[0.5]).unwrap();
    assert!(matches!(
        study.clone().at(0.4),
        Err(Error::Config(ConfigError::NotAnOutputTime { .. }))
    ));
    assert!(study.clone().observables(&[]).is_err());
    let e = study
        .observables(&[1])
        .unwrap()
        .run(&Ou { sigma }, Sra1, State::<1>::zeros());
    assert!(matches!(
        e,
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}

#[test]
fn observed_order_of_exact_power_laws() {
    for p in [1.0, 1.5, 2.0, 4.0] {
        let q = |h: f64| -2.0 + 0.3 * h.powf(p);
        assert!((observed_order(q(0.4), q(0.2), q(0.1)) - p).abs() < 1e-10);
    }
    assert!(observed_order(1.0, 1.0, 2.0).is_nan());
    assert!(observed_order(1.0, f64::NAN, 2.0).is_nan());
}

#[test]
fn pdf_ensemble_of_a_gaussian() {
    // x(1) ~ N(0, s²); the density at the bins next to 0 within 4 binomial standard errors
    let (t, sigma, paths) = (1.0, 1.0, 4000u64);
    let runs = PdfEnsemble::new(paths, &[0.5, t], 0.01, t, &[0])
        .unwrap()
        .seed(5)
        .bins(40)
        .unwrap()
        .sweep(
            &[sigma],
            Sra1,
            |s| Ok((Ou { sigma: s }, State::<1>::zeros())),
            None,
        )
        .unwrap();
    let r = &runs[0];
    assert_eq!(r.value, sigma);
    let pdf = &r.pdfs[0];
    let s = exact_std(sigma, t);
    let (lo, hi) = r.ranges[0];
    assert!(lo < -3.0 * s && hi > 3.0 * s, "{lo} {hi}");
    let w = pdf.width();
    for (c, d) in pdf.centers().iter().zip(pdf.density()) {
        if c.abs() < 0.5 * s {
            // the exact probability of the bin, by the midpoint rule (error ~ w³)
            let p = w * (-0.5 * (c / s).powi(2)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt());
            let se = (p * (1.0 - p) / paths as f64).sqrt() / w;
            let z = (d - p / w) / se;
            assert!(z.abs() < 4.0, "bin at {c}: {z}");
        }
    }
    // one output time too few, an unknown observable: named errors
    assert!(PdfEnsemble::new(10, &[0.5], 0.01, 1.0, &[0]).is_err());
    assert!(PdfEnsemble::new(10, &[0.5], 0.01, 0.5, &[]).is_err());
    let e = PdfEnsemble::new(10, &[0.5], 0.01, 0.5, &[1]).unwrap().run(
        &Ou { sigma },
        Sra1,
        State::<1>::zeros(),
        None,
    );
    assert!(matches!(
        e,
        Err(Error::Config(ConfigError::IndexOutOfRange { .. }))
    ));
}
