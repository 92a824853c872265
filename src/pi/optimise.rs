use crate::error::{check, Error, Result};

/// Options of [`nelder_mead`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMeadOptions {
    /// Most objective evaluations.
    pub max_evals: usize,
    /// Stop when the spread of `f` over the simplex is below `ftol · (|f_best| + ftol)` …
    pub ftol: f64,
    /// … and the simplex is smaller than `xtol` in every coordinate.
    pub xtol: f64,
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
pub struct Minimum {
    /// The best point found.
    pub x: Vec<f64>,
    /// The objective there.
    pub f: f64,
    /// Objective evaluations used.
    pub evals: usize,
    /// Whether the tolerances were met (otherwise the budget ran out).
    pub converged: bool,
}

/// Derivative-free minimisation by the Nelder–Mead simplex method (reflection 1,
/// expansion 2, contraction ½, shrink ½), restarted once from the best vertex to guard
/// against a collapsed simplex. Used for the regression of Eq. 4.59 (its objective, with
/// the absolute values of Eqs. 4.39 and 4.59, is not differentiable, which is why a
/// simplex method rather than the thesis's steepest descent). A non-finite objective is
/// treated as `+∞`. Written here to keep the core free of an optimiser dependency.
///
/// ```
/// use geardyn::pi::{nelder_mead, NelderMeadOptions};
/// let rosen = |p: &[f64]| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2);
/// let m = nelder_mead(rosen, &[-1.2, 1.0], &[0.5, 0.5], NelderMeadOptions::default())?;
/// assert!((m.x[0] - 1.0).abs() < 1e-5 && (m.x[1] - 1.0).abs() < 1e-5);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`Error::TooFew`] (`x0`) for an empty start, [`Error::LengthMismatch`] (`step`),
/// [`Error::NotFinite`] for a non-finite start or step, [`Error::NotPositive`] (`step`)
/// for a zero step.
pub fn nelder_mead(
    mut f: impl FnMut(&[f64]) -> f64,
    x0: &[f64],
    step: &[f64],
    opts: NelderMeadOptions,
) -> Result<Minimum> {
    let n = x0.len();
    if n == 0 {
        return Err(Error::TooFew {
            name: "x0",
            value: 0,
            min: 1,
        });
    }
    if step.len() != n {
        return Err(Error::LengthMismatch {
            name: "step",
            got: step.len(),
            expected: n,
        });
    }
    for (&x, &s) in x0.iter().zip(step) {
        check::finite("x0", x)?;
        check::finite("step", s)?;
        if s == 0.0 {
            return Err(Error::NotPositive {
                name: "step",
                value: s,
            });
        }
    }
    let mut evals = 0;
    let mut eval = |x: &[f64], evals: &mut usize| {
        *evals += 1;
        let v = f(x);
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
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
        let mut fs: Vec<f64> = simplex.iter().map(|p| eval(p, &mut evals)).collect();
        converged = false;
        while evals < opts.max_evals {
            // order
            let mut idx: Vec<usize> = (0..=n).collect();
            idx.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
            simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
            fs = idx.iter().map(|&i| fs[i]).collect();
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
                converged = true;
                break;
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
            let fr = eval(&xr, &mut evals);
            if fr < fs[0] {
                let xe = along(-2.0);
                let fe = eval(&xe, &mut evals);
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
                let (xc, fc) = if fr < fs[n] {
                    let xc = along(-0.5);
                    let fc = eval(&xc, &mut evals);
                    (xc, fc)
                } else {
                    let xc = along(0.5);
                    let fc = eval(&xc, &mut evals);
                    (xc, fc)
                };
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
                        fs[i] = eval(&p, &mut evals);
                        simplex[i] = p;
                    }
                }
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
        evals,
        converged,
    })
}
