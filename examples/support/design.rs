//! Pieces of `examples/design_study.rs`: the rows of its summary table, its stages, two
//! reductions of one ensemble run (two reductions at once; the window statistics of
//! `(δ, δ̇)` and the up-crossings counted at levels) and the Wilson interval of a
//! first-passage probability.

use std::fmt::Write as _;

use geardyn::ensemble::{ExactSum, Histogram2d, PathOutputs, Reduction};

use super::Error;

/// One row of the summary table: quantity, value, standard error (NaN for none), unit,
/// method.
#[derive(Debug, Clone)]
pub struct Row {
    /// What is estimated.
    pub quantity: String,
    /// The estimate.
    pub value: f64,
    /// Its standard error (NaN: exact, or none).
    pub se: f64,
    /// The unit.
    pub unit: &'static str,
    /// How it was obtained.
    pub method: &'static str,
}

impl Row {
    /// A row.
    pub fn new(
        quantity: &str,
        value: f64,
        se: f64,
        unit: &'static str,
        method: &'static str,
    ) -> Self {
        Self {
            quantity: quantity.to_string(),
            value,
            se,
            unit,
            method,
        }
    }
}

/// The summary table as CSV (`quantity,value,std_error,unit,method`; quoted text).
pub fn rows_csv(rows: &[Row]) -> String {
    let mut s = String::from("quantity,value,std_error,unit,method\n");
    for r in rows {
        let _ = writeln!(
            s,
            "\"{}\",{:.6e},{:.3e},\"{}\",\"{}\"",
            r.quantity, r.value, r.se, r.unit, r.method
        );
    }
    s
}

/// The summary table as aligned text.
pub fn rows_text(rows: &[Row]) -> String {
    let w = rows
        .iter()
        .map(|r| r.quantity.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut s = format!(
        "{:<w$}  {:>12}  {:>10}  {:<10}  method\n",
        "quantity", "value", "std error", "unit"
    );
    for r in rows {
        let se = if r.se.is_finite() {
            format!("{:.3e}", r.se)
        } else {
            "-".to_string()
        };
        let _ = writeln!(
            s,
            "{:<w$}  {:>12.5e}  {:>10}  {:<10}  {}",
            r.quantity, r.value, se, r.unit, r.method
        );
    }
    s
}

/// A named stage of the study: it reads and fills the context `C` and returns its rows
/// of the summary table.
pub struct Stage<C> {
    /// The name printed as progress.
    pub name: &'static str,
    /// The stage.
    pub run: fn(&mut C) -> Result<Vec<Row>, Error>,
}

/// Run the stages in order, printing each one's name and time; all their rows.
pub fn run_stages<C>(ctx: &mut C, stages: &[Stage<C>]) -> Result<Vec<Row>, Error> {
    let mut rows = Vec::new();
    for (i, s) in stages.iter().enumerate() {
        eprintln!("[{}/{}] {} ...", i + 1, stages.len(), s.name);
        let t = std::time::Instant::now();
        rows.extend((s.run)(ctx)?);
        eprintln!(
            "[{}/{}] {}: {:.1} s",
            i + 1,
            stages.len(),
            s.name,
            t.elapsed().as_secs_f64()
        );
    }
    Ok(rows)
}

/// What one run keeps of `(δ, δ̇)` (observables 0 and 1) over its whole output grid (a
/// stationary window): the 2-D histogram of the pairs of every output time of every path
/// (the time average of the joint density, whose Rice rate is the mean crossing rate over
/// the window), the up-crossings of each level counted between consecutive outputs per
/// path (sums of the counts and of their squares: the standard error between paths), and
/// the exact sums of each path's window mean and mean square of `δ`.
#[derive(Debug, Clone)]
pub struct WindowStats {
    /// `(δ, δ̇)` pooled over the window.
    pub joint: Histogram2d,
    /// The levels whose up-crossings are counted.
    pub levels: Vec<f64>,
    /// `Σ_paths n_i` per level.
    pub count: Vec<u64>,
    /// `Σ_paths n_i²` per level.
    pub count_sq: Vec<u64>,
    /// `Σ_paths` of each path's window mean of `δ`.
    pub mean: ExactSum,
    /// `Σ_paths` of the square of each path's window mean of `δ`.
    pub mean_sq: ExactSum,
    /// `Σ_paths` of each path's window mean of `δ²`.
    pub square: ExactSum,
    /// Paths seen.
    pub paths: u64,
}

impl WindowStats {
    /// For the histogram `joint` and the counted `levels`.
    pub fn new(joint: Histogram2d, levels: &[f64]) -> Self {
        Self {
            joint,
            levels: levels.to_vec(),
            count: vec![0; levels.len()],
            count_sq: vec![0; levels.len()],
            mean: ExactSum::default(),
            mean_sq: ExactSum::default(),
            square: ExactSum::default(),
            paths: 0,
        }
    }

    /// The mean up-crossing rate of level `j` over a window of `duration` seconds, with its
    /// standard error between paths (1/s).
    pub fn rate(&self, j: usize, duration: f64) -> (f64, f64) {
        let n = self.paths as f64;
        let m = self.count[j] as f64 / n;
        let var = (self.count_sq[j] as f64 / n - m * m) * n / (n - 1.0);
        (m / duration, (var.max(0.0) / n).sqrt() / duration)
    }

    /// The window mean of `δ` with its standard error between paths, and the window's
    /// standard deviation of `δ` (pooled over paths and times).
    pub fn delta_moments(&self) -> (f64, f64, f64) {
        let n = self.paths as f64;
        let m = self.mean.to_f64() / n;
        let var_between = (self.mean_sq.to_f64() / n - m * m) * n / (n - 1.0);
        let sd = (self.square.to_f64() / n - m * m).max(0.0).sqrt();
        (m, (var_between.max(0.0) / n).sqrt(), sd)
    }
}

impl Reduction for WindowStats {
    fn check(&self, _outputs: usize, observables: usize) -> geardyn::Result<()> {
        if observables < 2 {
            return Err(geardyn::Error::Config(
                geardyn::ConfigError::IndexOutOfRange {
                    name: "window statistics observable",
                    index: 1,
                    len: observables,
                },
            ));
        }
        Ok(())
    }
    fn push_path(&mut self, path: &PathOutputs<'_>) {
        let (mut sum, mut sum_sq, mut k) = (0.0, 0.0, 0usize);
        let mut previous: Option<f64> = None;
        let mut counts = vec![0u64; self.levels.len()];
        for g in 0..path.times().len() {
            let Some(row) = path.at(g) else { break };
            let (d, v) = (row[0], row[1]);
            self.joint.push(d, v);
            sum += d;
            sum_sq += d * d;
            k += 1;
            if let Some(p) = previous {
                for (c, &b) in counts.iter_mut().zip(&self.levels) {
                    *c += u64::from(p <= b && d > b);
                }
            }
            previous = Some(d);
        }
        for (j, c) in counts.into_iter().enumerate() {
            self.count[j] += c;
            self.count_sq[j] += c * c;
        }
        let m = sum / k.max(1) as f64;
        self.mean.add(m);
        self.mean_sq.add(m * m);
        self.square.add(sum_sq / k.max(1) as f64);
        self.paths += 1;
    }
    fn merge(&mut self, other: &Self) -> geardyn::Result<()> {
        if self.levels != other.levels {
            return Err(geardyn::Error::Merge(geardyn::MergeError::ShardMismatch {
                what: "window statistics",
            }));
        }
        let mut joint = self.joint.clone();
        joint.merge(&other.joint)?;
        self.joint = joint;
        for j in 0..self.levels.len() {
            self.count[j] += other.count[j];
            self.count_sq[j] += other.count_sq[j];
        }
        self.mean.merge(&other.mean);
        self.mean_sq.merge(&other.mean_sq);
        self.square.merge(&other.square);
        self.paths += other.paths;
        Ok(())
    }
}
