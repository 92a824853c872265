//! Chapter 4 case study (Section 4.4): the Gaussian (linearised) solution and its fitted
//! correction η(t) against a Monte Carlo reference, Eq. 4.60 errors on the test window.
//!
//! `cargo run --release --example chapter4 [-- --paths N]` (default 200 paths, SRA1 with
//! step 1e-6 s). Grid path integration is not run on this model (see docs/chapter4.md).

use std::time::Instant;

use geardyn::ensemble::{Ensemble, EnsembleConfig};
use geardyn::excitation::WhiteNoise;
use geardyn::integrate::sde::Sra1;
use geardyn::mesh::MeshStiffness;
use geardyn::pi::{Correction, EtaOptions, Gaussian, Training};
use geardyn::presets;
use geardyn::system::State;

/// Eq. 4.60: mean relative error in percent.
fn err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / y).abs())
        .sum::<f64>()
        / a.len() as f64
        * 100.0
}

fn main() -> geardyn::Result<()> {
    let paths: u64 = std::env::args()
        .skip_while(|a| a != "--paths")
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let sys = presets::chapter4()?.with_noise(WhiteNoise::from_intensity(presets::CH4_INTENSITY)?);
    let dt = 1e-6;
    let grid: Vec<f64> = (0..=3000).map(|i| 0.25 + i as f64 * 5e-5).collect();
    let (train, test): (Vec<usize>, Vec<usize>) = (
        (0..grid.len())
            .filter(|&i| grid[i] <= 0.3 + 1e-12)
            .collect(),
        (0..grid.len())
            .filter(|&i| grid[i] >= 0.35 - 1e-12)
            .collect(),
    );

    let t = Instant::now();
    let gauss = Gaussian::new(dt)?.solve(&sys, 0.0, [0.0, 0.0], [[0.0; 2]; 2], &grid)?;
    let t_gauss = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let cfg = EnsembleConfig::new(paths, 0.0, &grid, dt)?.seed(4);
    let mc = Ensemble::new(&sys, Sra1, cfg)
        .initial_state(State::<2>::zeros())
        .run()?;
    let t_mc = t.elapsed().as_secs_f64();
    let s = mc.stats();
    let series = |k: usize, std: bool| -> Vec<f64> {
        (0..grid.len())
            .map(|i| {
                if std {
                    s.moments(k, i).std()
                } else {
                    s.moments(k, i).mean()
                }
            })
            .collect()
    };
    let (mx, mv, sx, sv) = (
        series(0, false),
        series(1, false),
        series(0, true),
        series(1, true),
    );

    // η family over the mesh period (Eqs. 4.57–4.58), T_m as in the thesis when it fits.
    let period = sys.coefficients().stiffness().period() / presets::PINION_SPEED;
    let split = if 0.0015 < period {
        0.0015
    } else {
        0.6 * period
    };
    let pick = |v: &[f64], idx: &[usize]| idx.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let pts_train: Vec<_> = train.iter().map(|&i| gauss.points()[i]).collect();
    let (sx_tr, sv_tr) = (pick(&sx, &train), pick(&sv, &train));
    let t = Instant::now();
    let fit = Correction::fit(
        &pts_train,
        &Training {
            mean_x: None,
            mean_v: None,
            std_x: Some(&sx_tr),
            std_v: Some(&sv_tr),
            cov_xv: None,
        },
        &EtaOptions::new(period, split, 0.0)?,
    )?;
    let t_fit = t.elapsed().as_secs_f64();
    let corr = fit.correction();

    let g = |f: fn(&geardyn::pi::GaussianPoint) -> f64| -> Vec<f64> {
        test.iter().map(|&i| f(&gauss.points()[i])).collect()
    };
    let c = |k: usize| -> Vec<f64> {
        test.iter()
            .map(|&i| corr.moments(&gauss.points()[i])[k])
            .collect()
    };
    let (mx_t, mv_t, sx_t, sv_t) = (
        pick(&mx, &test),
        pick(&mv, &test),
        pick(&sx, &test),
        pick(&sv, &test),
    );
    println!("Chapter 4 case study, test window [0.35, 0.4] s, Monte Carlo reference: {paths} paths (SRA1, dt = {dt:e} s)");
    println!(
        "{:<22} {:>8} {:>8} {:>8} {:>8}",
        "Eq. 4.60 error (%)", "mu1", "mu2", "sigma1", "sigma2"
    );
    println!(
        "{:<22} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
        "thesis (corrected)", 9.2, 2.25, 7.19, 5.28
    );
    println!(
        "{:<22} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
        "Gaussian",
        err(&g(|p| p.mean()[0]), &mx_t),
        err(&g(|p| p.mean()[1]), &mv_t),
        err(&g(|p| p.std_x()), &sx_t),
        err(&g(|p| p.std_v()), &sv_t)
    );
    println!(
        "{:<22} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
        "Gaussian + eta",
        err(&c(0), &mx_t),
        err(&c(1), &mv_t),
        err(&c(2), &sx_t),
        err(&c(3), &sv_t)
    );
    println!("grid PI                not run on this stiff model (see docs/chapter4.md)");
    if let (Some(a), Some(b)) = (&fit.std_x, &fit.std_v) {
        println!(
            "eta1 {:?} kappa {} | eta2 {:?} kappa {}",
            a.eta.parameters(),
            a.kappa,
            b.eta.parameters(),
            b.kappa
        );
    }
    println!(
        "cost: Gaussian {t_gauss:.2} s ({} steps), Monte Carlo {t_mc:.1} s, fit {t_fit:.2} s",
        gauss.steps()
    );
    Ok(())
}
