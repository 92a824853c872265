//! Derivative-free minimisation for the crate's own regressions (the fit of `η`, Eq. 4.59,
//! and the identification of omitted values): the Nelder–Mead simplex method. Written here
//! to keep the core free of an optimiser dependency; not public API.

use crate::check;
use crate::error::ConfigError;
use crate::error::{Error, Result};

/// Options of [`nelder_mead`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NelderMeadOptions {
    /// Most objective evaluations.
    pub(crate) max_evals: usize,
    /// Stop when the spread of `f` over the simplex is below `ftol · (|f_best| + ftol)` …
    pub(crate) ftol: f64,
    /// … and the simplex is smaller than `xtol` in every coordinate.
    pub(crate) xtol: f64,
}

impl Default for NelderMeadOptions {
    fn default() -> Self {
        Self {
            max_evals: 4000,
            ftol: 1e-12,
            xtol: 1e-10,
        }
    }
}

/// The result of [`nelder_mead`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Minimum {
    /// The best point found.
    pub(crate) x: Vec<f64>,
    /// The objective there.
    pub(crate) f: f64,
    /// Objective evaluations used.
    pub(crate) evals: usize,
    /// Whether the tolerances were met (otherwise the budget ran out).
    pub(crate) converged: bool,
}

/// Derivative-free minimisation by the Nelder–Mead simplex method (reflection 1,
/// expansion 2, contraction ½, shrink ½), restarted once from the best vertex to guard
/// against a collapsed simplex. Used for the regression of Eq. 4.59 (its objective, with
/// the absolute values of Eqs. 4.39 and 4.59, is not differentiable, which is why a
/// simplex method rather than the thesis's steepest descent). A non-finite objective is
/// treated as `+∞`.
///
/// # Errors
///
/// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`x0`) for an empty start, [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) (`step`),
/// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) for a non-finite start or step, [`ConfigError::NotPositive`](crate::ConfigError::NotPositive) (`step`)
/// for a zero step.
pub(crate) fn nelder_mead(
    f: impl FnMut(&[f64]) -> f64,
    x0: &[f64],
    step: &[f64],
    opts: NelderMeadOptions,
) -> Result<Minimum> {
    check_start(x0, step)?;
    let n = x0.len();
    let mut objective = Counted { f, evals: 0 };
    let mut best = x0.to_vec();
    let mut converged = false;
    let mut fbest = f64::INFINITY;
    for _restart in 0..2 {
        let mut simplex: Vec<Vec<f64>> = vec![best.clone()];
        for i in 0..n {
            let mut p = best.clone();
            p[i] += step[i];
            simplex.push(p);
        }
        let mut fs: Vec<f64> = simplex.iter().map(|p| objective.eval(p)).collect();
        converged = false;
        while objective.evals < opts.max_evals {
            if iterate(&mut objective, &mut simplex, &mut fs, opts) {
                converged = true;
                break;
            }
        }
        let (ib, &fb) = fs
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &f64::INFINITY));
        if fb <= fbest {
            fbest = fb;
            best = simplex[ib].clone();
        }
    }
    Ok(Minimum {
        x: best,
        f: fbest,
        evals: objective.evals,
        converged,
    })
}

/// The objective with its evaluation count; a non-finite value reads as `+∞`.
struct Counted<F> {
    f: F,
    evals: usize,
}

impl<F: FnMut(&[f64]) -> f64> Counted<F> {
    fn eval(&mut self, x: &[f64]) -> f64 {
        self.evals += 1;
        let v = (self.f)(x);
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    }
}

/// The start and the initial steps: non-empty, of one length, finite, no zero step.
fn check_start(x0: &[f64], step: &[f64]) -> Result<()> {
    let n = x0.len();
    if n == 0 {
        return Err(Error::Config(ConfigError::TooFew {
            name: "x0",
            value: 0,
            min: 1,
        }));
    }
    if step.len() != n {
        return Err(Error::Config(ConfigError::LengthMismatch {
            name: "step",
            got: step.len(),
            expected: n,
        }));
    }
    for (&x, &s) in x0.iter().zip(step) {
        check::finite("x0", x)?;
        check::finite("step", s)?;
        if s == 0.0 {
            return Err(Error::Config(ConfigError::NotPositive {
                name: "step",
                value: s,
            }));
        }
    }
    Ok(())
}

/// One Nelder–Mead iteration: order the simplex, and either report convergence (`true`)
/// or replace its worst vertex (reflection, expansion, contraction) or shrink it.
fn iterate<F: FnMut(&[f64]) -> f64>(
    objective: &mut Counted<F>,
    simplex: &mut Vec<Vec<f64>>,
    fs: &mut Vec<f64>,
    opts: NelderMeadOptions,
) -> bool {
    let n = simplex.len() - 1;
    let mut idx: Vec<usize> = (0..=n).collect();
    idx.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
    *simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
    *fs = idx.iter().map(|&i| fs[i]).collect();
    let spread = (fs[n] - fs[0]).abs();
    let size = (0..n)
        .map(|j| {
            simplex
                .iter()
                .map(|p| (p[j] - simplex[0][j]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    if spread <= opts.ftol * (fs[0].abs() + opts.ftol) && size <= opts.xtol {
        return true;
    }
    let mut centroid = vec![0.0; n];
    for p in &simplex[..n] {
        for (c, v) in centroid.iter_mut().zip(p) {
            *c += v / n as f64;
        }
    }
    let along = |t: f64| -> Vec<f64> {
        centroid
            .iter()
            .zip(&simplex[n])
            .map(|(c, w)| c + t * (w - c))
            .collect()
    };
    let xr = along(-1.0);
    let fr = objective.eval(&xr);
    if fr < fs[0] {
        let xe = along(-2.0);
        let fe = objective.eval(&xe);
        if fe < fr {
            simplex[n] = xe;
            fs[n] = fe;
        } else {
            simplex[n] = xr;
            fs[n] = fr;
        }
    } else if fr < fs[n - 1] {
        simplex[n] = xr;
        fs[n] = fr;
    } else {
        let xc = if fr < fs[n] { along(-0.5) } else { along(0.5) };
        let fc = objective.eval(&xc);
        if fc < fs[n].min(fr) {
            simplex[n] = xc;
            fs[n] = fc;
        } else {
            for i in 1..=n {
                let p: Vec<f64> = simplex[0]
                    .iter()
                    .zip(&simplex[i])
                    .map(|(a, b)| a + 0.5 * (b - a))
                    .collect();
                fs[i] = objective.eval(&p);
                simplex[i] = p;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rosenbrock_minimum() {
        let rosen = |p: &[f64]| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2);
        let m = nelder_mead(
            rosen,
            &[-1.2, 1.0],
            &[0.5, 0.5],
            NelderMeadOptions::default(),
        )
        .unwrap();
        assert!((m.x[0] - 1.0).abs() < 1e-5 && (m.x[1] - 1.0).abs() < 1e-5);
    }

    #[test]
    fn finds_known_minima() {
        let q = |p: &[f64]| {
            (p[0] - 1.0).powi(2)
                + 2.0 * (p[1] + 2.0).powi(2)
                + 0.5 * (p[2] - 0.3).powi(2)
                + (p[3] - 4.0).abs()
        };
        let m = nelder_mead(q, &[0.0; 4], &[1.0; 4], NelderMeadOptions::default()).unwrap();
        for (x, e) in m.x.iter().zip([1.0, -2.0, 0.3, 4.0]) {
            assert!((x - e).abs() < 1e-5, "{:?}", m.x);
        }
        assert!(nelder_mead(q, &[], &[], Default::default()).is_err());
    }

    #[test]
    fn bad_starts_are_named_errors() {
        let f = |p: &[f64]| p.iter().map(|v| v * v).sum();
        let opts = NelderMeadOptions::default();
        assert!(matches!(
            nelder_mead(f, &[], &[], opts),
            Err(Error::Config(ConfigError::TooFew { name: "x0", .. }))
        ));
        assert!(matches!(
            nelder_mead(f, &[1.0], &[1.0, 1.0], opts),
            Err(Error::Config(ConfigError::LengthMismatch {
                name: "step",
                ..
            }))
        ));
        assert!(matches!(
            nelder_mead(f, &[f64::NAN], &[1.0], opts),
            Err(Error::Config(ConfigError::NotFinite { name: "x0", .. }))
        ));
        assert!(matches!(
            nelder_mead(f, &[1.0], &[0.0], opts),
            Err(Error::Config(ConfigError::NotPositive { name: "step", .. }))
        ));
    }

    #[test]
    fn budget_bounds_the_evaluations() {
        let f = |p: &[f64]| p.iter().map(|v| (v - 1.0) * (v - 1.0)).sum();
        let opts = NelderMeadOptions {
            max_evals: 7,
            ..NelderMeadOptions::default()
        };
        let m = nelder_mead(f, &[0.0, 0.0, 0.0], &[1.0; 3], opts).unwrap();
        assert!(!m.converged && m.f.is_finite());
        assert!(m.evals <= 7 + 2 * 3 + 4, "{}", m.evals);
        // a non-finite objective reads as +∞, never as a minimum
        let m = nelder_mead(|_| f64::NAN, &[0.0], &[1.0], opts).unwrap();
        assert_eq!(m.f, f64::INFINITY);
    }

    proptest::proptest! {
        /// Any start and steps (NaN, infinities, zeros, mismatched lengths): a named error,
        /// or a finite minimum within the evaluation budget.
        #[test]
        fn any_start_is_a_named_error_or_a_finite_minimum(
            xs in proptest::collection::vec(proptest::prop_oneof![
                4 => -10.0..10.0f64, 1 => proptest::strategy::Just(f64::NAN),
                1 => proptest::strategy::Just(f64::INFINITY), 1 => proptest::strategy::Just(0.0),
            ], 0..12),
            ys in proptest::collection::vec(proptest::prop_oneof![
                4 => -10.0..10.0f64, 1 => proptest::strategy::Just(f64::NAN),
                1 => proptest::strategy::Just(0.0),
            ], 0..12),
            evals in 0usize..300,
        ) {
            let opts = NelderMeadOptions { max_evals: evals, ..NelderMeadOptions::default() };
            let f = |p: &[f64]| p.iter().map(|v| (v - 1.0) * (v - 1.0)).sum();
            match nelder_mead(f, &xs, &ys, opts) {
                Ok(m) => proptest::prop_assert!(
                    m.f.is_finite() && m.evals <= evals.max(xs.len() + 1) + 2 * xs.len() + 4
                ),
                Err(e) => proptest::prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
