//! The largest stable SRA1 step on a linearised oscillator: explicit Runge–Kutta stages
//! amplify an oscillation whose `ω h` is too large, and a Monte Carlo run above the bound
//! goes non-finite (the step check of Section 4.4 at `2 dt`).

use crate::check;
use crate::error::{ConfigError, Result};
use crate::integrate::illinois_root;
use crate::system::{Linearisation, Linearise};

/// The largest step `h*` at which SRA1's drift stages do not amplify the free response of
/// `ẍ + λ_G1 ẋ + λ_G2 x = 0` (Eqs. 4.15–4.16 linearised): `|R(hλ)| ≤ 1` on `[0, h*]` for both
/// eigenvalues `λ` of `[[0, 1], [−λ_G2, −λ_G1]]`, with SRA1's stability function
/// `R(z) = 1 + z + z²/2` (`k1 = h a(X)`, `k2 = h a(X + ¾ k1)`, `X' = X + k1/3 + 2k2/3`,
/// [`Sra1`](crate::integrate::sde::Sra1)).
///
/// With `λ = a + ib`, `|R(hλ)|² − 1 = h q(h)`,
/// `q(h) = |λ|⁴ h³/4 + a |λ|² h² + 2a² h + 2a`, and `h*` is the first positive root of `q`
/// ([`illinois_root`]). For a light damping ratio `ζ` it is `ω h* ≈ (8ζ)^{1/3}`; for a real
/// `λ < 0`, `h* = 2/|λ|`. An eigenvalue with `Re λ > 0` or `λ = 0` sets no bound (the flow
/// does not decay either); `Re λ = 0`, `λ ≠ 0` (no damping) gives `0`: every step grows.
///
/// ```
/// use geardyn::studies::sra1_stable_step;
/// use geardyn::system::Linearisation;
/// // ω = 1e5 rad/s, ζ = 5e-3: ω h* ≈ (8ζ)^(1/3) = 0.342 (to O(ζ^(2/3)))
/// let h = sra1_stable_step(Linearisation { damping: 1e3, stiffness: 1e10 })?;
/// assert!((1e5 * h / 0.04f64.cbrt() - 1.0).abs() < 0.03);
/// // a real eigenvalue: h* = 2/|λ|
/// let h = sra1_stable_step(Linearisation { damping: 4.0, stiffness: 0.0 })?;
/// assert!((h - 0.5).abs() < 1e-14);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::NotFinite`] for a non-finite coefficient.
pub fn sra1_stable_step(lin: Linearisation) -> Result<f64> {
    check::finite("damping", lin.damping)?;
    check::finite("stiffness", lin.stiffness)?;
    let (c, k) = (lin.damping, lin.stiffness);
    let disc = c * c - 4.0 * k;
    let eigen: Vec<(f64, f64)> = if disc >= 0.0 {
        let s = disc.sqrt();
        vec![((-c - s) / 2.0, 0.0), ((-c + s) / 2.0, 0.0)]
    } else {
        vec![(-c / 2.0, (-disc).sqrt() / 2.0)]
    };
    let mut bound = f64::INFINITY;
    for (a, b) in eigen {
        let m2 = a * a + b * b;
        if a > 0.0 || m2 == 0.0 {
            continue;
        }
        if a == 0.0 {
            return Ok(0.0);
        }
        let q = |h: f64| m2 * m2 * h * h * h / 4.0 + a * m2 * h * h + 2.0 * a * a * h + 2.0 * a;
        // q(0) = 2a < 0 and q grows as h³: double an upper end until q > 0.
        let mut hi = 1.0 / m2.sqrt();
        let mut probes = 0;
        while q(hi) <= 0.0 {
            hi *= 2.0;
            probes += 1;
            if probes > 64 || !hi.is_finite() {
                return Err(ConfigError::NotFinite {
                    name: "stability bound",
                    value: hi,
                }
                .into());
            }
        }
        let root = illinois_root((0.0, q(0.0)), (hi, q(hi)), q).ok_or(ConfigError::NotFinite {
            name: "stability bound",
            value: hi,
        })?;
        bound = bound.min(root);
    }
    Ok(bound)
}

/// The smallest [`sra1_stable_step`] of `sys`'s linearisation over the states
/// `(t, x, ẋ)` of `states` (e.g. the times of a mesh period at a displacement in contact):
/// the step above which SRA1 amplifies the model's free response somewhere.
///
/// ```
/// use geardyn::excitation::{Constant, Harmonic, WhiteNoise};
/// use geardyn::mesh::{Backlash, FourierStiffness, ViscousDamping};
/// use geardyn::studies::{sra1_stable_step, sra1_step_bound};
/// use geardyn::system::{LoadInput, Linearisation, WenYang};
/// use std::f64::consts::TAU;
///
/// // ẍ + 20 ẋ + (400 + 80 cos t) x = 4 + ξ: the stiffest time, t = 0, has λ_G2 = 480
/// let sys = WenYang::new(
///     FourierStiffness::new(400.0, TAU, &[Harmonic::new(80.0, 1.0, 0.0)?])?,
///     ViscousDamping::new(20.0)?,
///     Backlash::new(0.0)?,
///     Constant::new(4.0)?,
/// )
/// .with_noise(WhiteNoise::from_intensity(8.0)?);
/// let times = (0..64).map(|i| (i as f64 / 64.0 * TAU, 0.0, 0.0));
/// let h = sra1_step_bound(&sys, times)?;
/// let stiffest = sra1_stable_step(Linearisation { damping: 20.0, stiffness: 480.0 })?;
/// assert!((h - stiffest).abs() < 1e-12 * stiffest);
/// // at the mean stiffness 400 the cubic's root is exactly 0.1
/// let mean = sra1_stable_step(Linearisation { damping: 20.0, stiffness: 400.0 })?;
/// assert!((mean - 0.1).abs() < 1e-14 && h < mean);
/// # Ok::<(), geardyn::Error>(())
/// ```
///
/// # Errors
///
/// [`ConfigError::TooFew`] for no states; [`ConfigError::TooLarge`] for more than
/// 10⁷ states (the loop's budget); [`ConfigError::NotFinite`] for a non-finite state or
/// linearisation.
pub fn sra1_step_bound<S: Linearise>(
    sys: &S,
    states: impl IntoIterator<Item = (f64, f64, f64)>,
) -> Result<f64> {
    const MAX_STATES: usize = 10_000_000;
    let mut bound = f64::INFINITY;
    let mut n = 0usize;
    for (t, x, v) in states {
        n += 1;
        if n > MAX_STATES {
            return Err(ConfigError::TooLarge {
                name: "states",
                value: n as u128,
                limit: MAX_STATES as u128,
            }
            .into());
        }
        check::finite("t", t)?;
        check::finite("x", x)?;
        check::finite("v", v)?;
        bound = bound.min(sra1_stable_step(sys.linearise(t, x, v))?);
    }
    if n == 0 {
        return Err(ConfigError::TooFew {
            name: "states",
            value: 0,
            min: 1,
        }
        .into());
    }
    Ok(bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `|R(hλ)|` evaluated directly in complex arithmetic.
    fn amplification(h: f64, a: f64, b: f64) -> f64 {
        let (zr, zi) = (h * a, h * b);
        let (z2r, z2i) = (zr * zr - zi * zi, 2.0 * zr * zi);
        let (re, im) = (1.0 + zr + z2r / 2.0, zi + z2i / 2.0);
        (re * re + im * im).sqrt()
    }

    #[test]
    fn bound_is_where_the_amplification_reaches_one() {
        for (c, k) in [
            (1e3, 1e10),
            (24.0, 3.1e9),
            (0.1, 1.0),
            (1.9, 1.0),
            (3.0, 1.0),
        ] {
            let h = sra1_stable_step(Linearisation {
                damping: c,
                stiffness: k,
            })
            .unwrap();
            let disc = c * c - 4.0 * k;
            let eig: Vec<(f64, f64)> = if disc < 0.0 {
                vec![(-c / 2.0, (-disc).sqrt() / 2.0)]
            } else {
                vec![
                    ((-c - disc.sqrt()) / 2.0, 0.0),
                    ((-c + disc.sqrt()) / 2.0, 0.0),
                ]
            };
            let worst = |h: f64| {
                eig.iter()
                    .map(|&(a, b)| amplification(h, a, b))
                    .fold(0.0, f64::max)
            };
            // stable below the bound (on a grid of [0, h*]), unstable just above it
            for j in 1..=100 {
                assert!(worst(h * j as f64 / 100.0) <= 1.0 + 1e-12, "c {c} k {k}");
            }
            assert!(worst(h * (1.0 + 1e-6)) > 1.0, "c {c} k {k}");
            assert!((worst(h) - 1.0).abs() < 1e-9, "c {c} k {k}");
        }
    }

    #[test]
    fn closed_forms_and_limits() {
        // real eigenvalues: h* = 2 / |λ| of the faster one (c = 3, k = 2: λ = −1, −2)
        let h = sra1_stable_step(Linearisation {
            damping: 3.0,
            stiffness: 2.0,
        })
        .unwrap();
        assert!((h - 1.0).abs() < 1e-14, "{h}");
        // light damping: ω h* → (8ζ)^(1/3) as ζ → 0 (relative error ≈ 2ζ^(2/3)/3)
        let zeta: f64 = 1e-6;
        let h = sra1_stable_step(Linearisation {
            damping: 2.0 * zeta,
            stiffness: 1.0,
        })
        .unwrap();
        assert!((h / (8.0 * zeta).cbrt() - 1.0).abs() < 1e-2, "{h}");
        // no damping: no stable step; free flight with damping c: 2/c; growth: no bound
        let undamped = Linearisation {
            damping: 0.0,
            stiffness: 1.0,
        };
        assert_eq!(sra1_stable_step(undamped).unwrap(), 0.0);
        let gap = Linearisation {
            damping: 4.0,
            stiffness: 0.0,
        };
        assert!((sra1_stable_step(gap).unwrap() - 0.5).abs() < 1e-14);
        let growing = Linearisation {
            damping: -1.0,
            stiffness: 1.0,
        };
        assert_eq!(sra1_stable_step(growing).unwrap(), f64::INFINITY);
        let bad = Linearisation {
            damping: f64::NAN,
            stiffness: 1.0,
        };
        assert!(sra1_stable_step(bad).is_err());
    }
}
