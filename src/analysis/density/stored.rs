//! The stored forms of the densities and estimators, each read back through its
//! constructor: a grid through [`UniformGrid::new`], a density through
//! [`Density1d::new`] / [`Density2d::new`], a KDE through the checks of its
//! samples and bandwidth (with the samples as they were kept: sorted).

use super::*;
use crate::error::{ConfigError, Error, Result};
use crate::serde_io::constructed_deserialize;

#[derive(serde::Deserialize)]
pub(super) struct RawGrid {
    low: f64,
    high: f64,
    n: usize,
}
constructed_deserialize!(UniformGrid, RawGrid, "uniform grid", |r| UniformGrid::new(
    r.low, r.high, r.n
));

#[derive(serde::Deserialize)]
pub(super) struct RawDensity1d {
    grid: UniformGrid,
    values: Vec<f64>,
}
constructed_deserialize!(Density1d, RawDensity1d, "density", |r| Density1d::new(
    r.grid, r.values
));

#[derive(serde::Deserialize)]
pub(super) struct RawDensity2d {
    x: UniformGrid,
    y: UniformGrid,
    values: Vec<f64>,
}
constructed_deserialize!(Density2d, RawDensity2d, "density", |r| Density2d::new(
    r.x, r.y, r.values
));

/// `xs` sorted (as [`sorted`] keeps samples), else [`ConfigError::Decreasing`].
fn check_sorted(name: &'static str, xs: impl Iterator<Item = f64>) -> Result<()> {
    let mut prev = f64::NEG_INFINITY;
    for (index, x) in xs.enumerate() {
        if prev.total_cmp(&x).is_gt() {
            return Err(Error::Config(ConfigError::Decreasing {
                name,
                index,
                value: x,
            }));
        }
        prev = x;
    }
    Ok(())
}

#[derive(serde::Deserialize)]
pub(super) struct RawKde1d {
    samples: Vec<f64>,
    h: f64,
}
constructed_deserialize!(Kde1d, RawKde1d, "kernel density estimate", |r| {
    let kde = Kde1d::new(&r.samples, Bandwidth::Fixed(r.h))?;
    check_sorted("samples", r.samples.iter().copied())?;
    Ok(Kde1d {
        samples: r.samples,
        ..kde
    })
});

#[derive(serde::Deserialize)]
pub(super) struct RawKde2d {
    pairs: Vec<(f64, f64)>,
    hx: f64,
    hy: f64,
}
constructed_deserialize!(Kde2d, RawKde2d, "kernel density estimate", |r| {
    let kde = Kde2d::new(&r.pairs, Bandwidth2d::Fixed(r.hx, r.hy))?;
    check_sorted("samples", r.pairs.iter().map(|p| p.0))?;
    Ok(Kde2d {
        pairs: r.pairs,
        ..kde
    })
});
