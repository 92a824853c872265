//! Moments and histograms against direct computations.

use super::*;

#[test]
fn moments_match_two_pass_values() {
    let xs: Vec<f64> = (0..1000).map(|i| 1.0e6 + (i as f64 * 0.37).sin()).collect();
    let mut m = Moments::default();
    xs.iter().for_each(|&x| m.push(x));
    let mean = xs.iter().sum::<f64>() / 1000.0;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 999.0;
    assert!((m.mean() - mean).abs() < 1e-9);
    assert!(
        (m.variance() - var).abs() < 1e-12 * var.max(1.0),
        "{} {}",
        m.variance(),
        var
    );
}

fn draw(seed: u64, n: usize, f: impl Fn(&mut rand_chacha::ChaCha8Rng) -> f64) -> Vec<f64> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| f(&mut rng)).collect()
}

fn moments_of(xs: &[f64]) -> Moments {
    let mut m = Moments::default();
    xs.iter().for_each(|&x| m.push(x));
    m
}

#[test]
fn skewness_and_kurtosis_match_two_pass_values() {
    let xs: Vec<f64> = (0..1000)
        .map(|i| 3.0 + (i as f64 * 0.37).sin().powi(3))
        .collect();
    let m = moments_of(&xs);
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let c = |k: i32| xs.iter().map(|x| (x - mean).powi(k)).sum::<f64>() / n;
    let (g1, g2) = (c(3) / c(2).powf(1.5), c(4) / (c(2) * c(2)) - 3.0);
    assert!((m.skewness() - g1).abs() < 1e-10, "{} {g1}", m.skewness());
    assert!((m.kurtosis() - g2).abs() < 1e-10, "{} {g2}", m.kurtosis());
    // the existing statistics are untouched by the new sums: a two-point sample
    let two = moments_of(&[1.0, 3.0]);
    assert_eq!(
        (two.mean(), two.variance(), two.skewness()),
        (2.0, 2.0, 0.0)
    );
    assert_eq!(two.kurtosis(), -2.0);
    // too few samples, or a fourth power that overflows: NaN, never a wrong number
    assert!(moments_of(&[1.0]).skewness().is_nan());
    assert!(moments_of(&[1e80, -1e80]).kurtosis().is_nan());
    assert!(moments_of(&[1e80, -1e80]).variance().is_finite());
}

#[test]
fn the_power_sums_do_not_depend_on_the_order() {
    let xs = draw(3, 3000, |r| {
        let z: f64 = rand_distr::StandardNormal.sample(r);
        1e3 + z * 10f64.powi((z.abs() * 7.0) as i32 % 9 - 4)
    });
    let forward = moments_of(&xs);
    let reversed: Vec<f64> = xs.iter().rev().copied().collect();
    let mut merged = moments_of(&xs[..1111]);
    merged.merge(&moments_of(&xs[1111..])).unwrap();
    for m in [moments_of(&reversed), merged] {
        assert_eq!(m, forward);
        for (a, b) in [
            (m.skewness(), forward.skewness()),
            (m.kurtosis(), forward.kurtosis()),
            (m.std_standard_error(), forward.std_standard_error()),
        ] {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
}

use rand_distr::Distribution;

/// Uniform samples on [0, 1) (seed 11, n = 200 000): skewness 0 and excess kurtosis
/// −1.2 within about 4 standard errors of the estimators (0.0032 and 0.0054 from the
/// uniform law's sixth and eighth moments), and the standard error of the std equal to
/// the closed form `√((μ4 − σ⁴ (n−3)/(n−1))/n) / (2σ)`, `μ4 = 1/80`, `σ² = 1/12`,
/// within 4 standard errors of the estimate (its relative error ½ sd(m4)/(μ4 − σ⁴)).
#[test]
fn higher_moments_of_uniform_samples() {
    let n = 200_000;
    let m = moments_of(&draw(11, n, |r| rand_distr::StandardUniform.sample(r)));
    assert!(m.skewness().abs() < 4.0 * 0.0032, "{}", m.skewness());
    assert!(
        (m.kurtosis() + 1.2).abs() < 4.0 * 0.0054,
        "{}",
        m.kurtosis()
    );
    let nf = n as f64;
    let (mu4, s2, mu8) = (1.0 / 80.0, 1.0 / 12.0, 1.0 / 2304.0);
    let exact = ((mu4 - s2 * s2 * (nf - 3.0) / (nf - 1.0)) / nf).sqrt() / (2.0 * s2.sqrt());
    let rel = 0.5 * ((mu8 - mu4 * mu4) / nf).sqrt() / (mu4 - s2 * s2);
    let got = m.std_standard_error();
    assert!((got / exact - 1.0).abs() < 4.0 * rel, "{got} {exact} {rel}");
}

/// Exponential samples (rate 1, seed 12, n = 200 000): `μ4 = 9σ⁴`, so the standard
/// error of the std is `√((9 − (n−3)/(n−1))/n) / 2 ≈ √(2/n)`, twice the normal-theory
/// `σ/√(2(n−1))`; checked within 4 standard errors of the estimate (relative
/// ½ √((μ8 − μ4²)/n) / (μ4 − σ⁴), `μ8 = 14833`).
#[test]
fn the_standard_error_of_the_std_of_exponential_samples() {
    let n = 200_000;
    let m = moments_of(&draw(12, n, |r| rand_distr::Exp1.sample(r)));
    let nf = n as f64;
    let exact = ((9.0 - (nf - 3.0) / (nf - 1.0)) / nf).sqrt() / 2.0;
    let rel = 0.5 * ((14833.0 - 81.0) / nf).sqrt() / 8.0;
    let got = m.std_standard_error();
    assert!((got / exact - 1.0).abs() < 4.0 * rel, "{got} {exact} {rel}");
    let normal_theory = m.std() / (2.0 * (nf - 1.0)).sqrt();
    assert!(got > 1.8 * normal_theory);
}

/// The spread of the std over 400 replicates of 500 exponential samples (seed 13) is
/// the mean standard error within 4 standard errors of the replicates' spread (≈ 1/√800
/// relative for a near-normal spread, doubled for the heavier tail of `s`).
#[test]
fn the_standard_error_of_the_std_is_the_spread_of_replicates() {
    let (reps, n) = (400, 500);
    let xs = draw(13, reps * n, |r| rand_distr::Exp1.sample(r));
    let per: Vec<Moments> = xs.chunks(n).map(moments_of).collect();
    let stds = moments_of(&per.iter().map(Moments::std).collect::<Vec<_>>());
    let mean_se = per.iter().map(Moments::std_standard_error).sum::<f64>() / reps as f64;
    let rel = 2.0 / (2.0 * reps as f64).sqrt();
    assert!(
        (mean_se / stds.std() - 1.0).abs() < 4.0 * rel,
        "{mean_se} {}",
        stds.std()
    );
}

#[test]
fn histogram_counts_and_density() {
    let mut h = Histogram::new(0.0, 1.0, 4).unwrap();
    for x in [0.1, 0.3, 0.3, 0.9, -1.0, 1.0, 2.0] {
        h.push(x);
    }
    assert_eq!(h.counts(), &[1, 2, 0, 1]);
    assert_eq!((h.underflow(), h.overflow(), h.total()), (1, 2, 7));
    assert!(Histogram::new(1.0, 1.0, 3).is_err());
    assert!(Histogram::new(0.0, 1.0, 0).is_err());
}
