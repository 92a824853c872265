//! The examples' command lines (clap): the flags every Monte Carlo example shares, with one
//! meaning everywhere, and the `--values` choice of the chapter examples.
//!
//! - `--out DIR`: the folder the example writes to (default
//!   `target/geardyn-output/<example>`).
//! - `--seed N`: the base seed of the per-path streams (path `i` draws from stream `i`).
//! - `--paths N`: Monte Carlo paths per ensemble (at least 2); an example with several
//!   ensembles of different sizes scales them all by the same factor.
//! - `--full`: the thesis's sizes (more paths, finer grids); slower.
//!
//! `--help` prints every flag with its default; an unknown flag or a bad value exits with
//! status 2 and says which.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use geardyn_thesis::values;

/// The flags shared by the Monte Carlo examples.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Output folder [default: target/geardyn-output/<example>]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Base seed of the per-path random streams [default: the example's own]
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Monte Carlo paths per ensemble, at least 2 [default: the example's own]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    pub paths: Option<u64>,
    /// The thesis's full sizes: more paths and finer grids (slower)
    #[arg(long)]
    pub full: bool,
}

impl Common {
    /// The output folder: `--out`, or `target/geardyn-output/<example>`.
    pub fn out_dir(&self, example: &str) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("target/geardyn-output").join(example))
    }

    /// The seed: `--seed`, or `default`.
    pub fn seed_or(&self, default: u64) -> u64 {
        self.seed.unwrap_or(default)
    }

    /// The number of paths: `--paths`, else `full` under `--full`, else `quick`.
    pub fn paths_or(&self, quick: u64, full: u64) -> u64 {
        self.paths.unwrap_or(if self.full { full } else { quick })
    }

    /// A path count of its own (`quick`, or `full` under `--full`), scaled by
    /// `--paths / base` when `--paths` is given; at least 2.
    pub fn scaled(&self, base: u64, quick: u64, full: u64) -> u64 {
        let own = if self.full { full } else { quick };
        match self.paths {
            None => own,
            Some(p) => ((own as f64 * p as f64 / base as f64).round() as u64).max(2),
        }
    }
}

/// A finite, positive number (a step or a time), for `value_parser`.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not a finite positive number"))
    }
}

/// Only `--out`, for the examples that draw no random numbers.
#[derive(Args, Debug, Clone)]
pub struct OutOnly {
    /// Output folder [default: target/geardyn-output/<example>]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

impl OutOnly {
    /// The output folder: `--out`, or `target/geardyn-output/<example>`.
    pub fn out_dir(&self, example: &str) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("target/geardyn-output").join(example))
    }
}

/// Which values stand in for the ones the thesis omits (`--values`).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Values {
    /// Identified from the numbers the thesis prints (`geardyn::studies::identify`)
    #[default]
    Identified,
    /// Read off the thesis's figures by eye
    ByEye,
}

/// Which values stand in for the ones Chapter 2 omits (`--values` of chapter2 and the
/// quickstart): [`Values`] and the candidate of the mm reading with forces in newtons.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Chapter2Choice {
    /// Identified from the numbers the thesis prints, the loads read in SI
    #[default]
    Identified,
    /// Read off the thesis's figures by eye
    ByEye,
    /// The loads read in mm/s² and Wen–Yang's stiffness in N/mm (docs/assumptions.md)
    MmNewton,
}

impl Chapter2Choice {
    /// The Chapter 2 values.
    pub fn values(self) -> values::Chapter2Values {
        match self {
            Self::Identified => values::Chapter2Values::IDENTIFIED,
            Self::ByEye => values::Chapter2Values::BY_EYE,
            Self::MmNewton => values::Chapter2Values::MILLIMETRE_NEWTON,
        }
    }
}

impl Values {
    /// The Chapter 2 values.
    pub fn chapter2(self) -> values::Chapter2Values {
        match self {
            Values::Identified => values::Chapter2Values::IDENTIFIED,
            Values::ByEye => values::Chapter2Values::BY_EYE,
        }
    }

    /// The Chapter 3 values.
    pub fn chapter3(self) -> values::Chapter3Values {
        match self {
            Values::Identified => values::Chapter3Values::IDENTIFIED,
            Values::ByEye => values::Chapter3Values::BY_EYE,
        }
    }

    /// The Chapter 4 values.
    pub fn chapter4(self) -> values::Chapter4Values {
        match self {
            Values::Identified => values::Chapter4Values::IDENTIFIED,
            Values::ByEye => values::Chapter4Values::BY_EYE,
        }
    }
}
