//! Shared plumbing of the study examples (`quickstart`, `chapter2`, `chapter3`): command-line
//! flags, a progress bar, an output folder that records what it wrote, CSV series,
//! Markdown tables, Monte Carlo error formatting and SVG figures (plotters).
//!
//! Each example uses a subset, hence the module-wide `dead_code` allowance.
#![allow(dead_code)]

pub mod ch2;
pub mod ch3;
pub mod ch4;
pub mod cli;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use plotters::prelude::*;

/// The error type of the examples.
pub type Error = Box<dyn std::error::Error>;

/// Metres to millimetres (the thesis prints mm and mm/s).
pub const MM: f64 = 1.0e3;

// ---------------------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------------------

/// Parsed `--flag value` and `--switch` arguments, checked against a list of known names.
pub struct Cli {
    usage: String,
    values: BTreeMap<String, String>,
    switches: Vec<String>,
}

impl Cli {
    /// Parse the process arguments. `valued` lists the flags that take a value, `switches`
    /// the ones that do not (all with their leading `--`). `-h`/`--help` prints `usage`
    /// and exits; an unknown flag or a missing value exits with status 2.
    pub fn parse(usage: &str, valued: &[&str], switches: &[&str]) -> Self {
        match Self::try_parse(std::env::args().skip(1), usage, valued, switches) {
            Ok(cli) => cli,
            Err(e) => {
                eprintln!("{e}\n{usage}");
                std::process::exit(2);
            }
        }
    }

    fn try_parse(
        mut args: impl Iterator<Item = String>,
        usage: &str,
        valued: &[&str],
        switches: &[&str],
    ) -> Result<Self, String> {
        let mut cli = Cli {
            usage: usage.to_string(),
            values: BTreeMap::new(),
            switches: Vec::new(),
        };
        while let Some(flag) = args.next() {
            if flag == "-h" || flag == "--help" {
                println!("{usage}");
                std::process::exit(0);
            } else if valued.contains(&flag.as_str()) {
                let value = args.next().ok_or(format!("{flag} needs a value"))?;
                cli.values.insert(flag, value);
            } else if switches.contains(&flag.as_str()) {
                cli.switches.push(flag);
            } else {
                return Err(format!("unknown argument {flag}"));
            }
        }
        Ok(cli)
    }

    /// The value of `flag`, parsed, or `default` when absent; a value that does not parse
    /// exits with status 2.
    pub fn get<T: FromStr>(&self, flag: &str, default: T) -> T
    where
        T::Err: std::fmt::Display,
    {
        match self.values.get(flag) {
            None => default,
            Some(s) => s.parse().unwrap_or_else(|e| {
                eprintln!("{flag} {s}: {e}\n{}", self.usage);
                std::process::exit(2);
            }),
        }
    }

    /// The value of `flag`, parsed, if given; a value that does not parse exits with
    /// status 2.
    pub fn opt<T: FromStr>(&self, flag: &str) -> Option<T>
    where
        T::Err: std::fmt::Display,
    {
        self.values.get(flag).map(|s| {
            s.parse().unwrap_or_else(|e| {
                eprintln!("{flag} {s}: {e}\n{}", self.usage);
                std::process::exit(2);
            })
        })
    }

    /// Whether the switch `flag` was given.
    pub fn has(&self, flag: &str) -> bool {
        self.switches.iter().any(|s| s == flag)
    }

    /// Exit with status 2 and the usage when `ok` is false.
    pub fn require(&self, ok: bool, message: &str) {
        if !ok {
            eprintln!("{message}\n{}", self.usage);
            std::process::exit(2);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Progress
// ---------------------------------------------------------------------------------------

/// Progress of one ensemble on standard error: an indicatif bar on a terminal, otherwise a
/// plain line at every quarter.
pub struct Progress {
    label: String,
    bar: Option<ProgressBar>,
    done: AtomicU64,
    quarter: AtomicU64,
    start: Instant,
}

impl Progress {
    /// A bar for `total` paths.
    pub fn new(label: &str, total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let style = ProgressStyle::with_template(
                "{prefix:>14} [{wide_bar}] {pos}/{len} paths {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> ");
            ProgressBar::new(total)
                .with_style(style)
                .with_prefix(label.to_string())
        });
        Self {
            label: label.to_string(),
            bar,
            done: AtomicU64::new(0),
            quarter: AtomicU64::new(0),
            start: Instant::now(),
        }
    }

    /// The ensemble's callback (called from worker threads, possibly out of order).
    pub fn update(&self, done: u64, total: u64) {
        let done = self.done.fetch_max(done, Ordering::Relaxed).max(done);
        match &self.bar {
            Some(bar) => bar.set_position(done),
            None => {
                let q = 4 * done / total.max(1);
                if self.quarter.fetch_max(q, Ordering::Relaxed) < q {
                    eprintln!(
                        "{}: {done}/{total} paths, {:.1} s",
                        self.label,
                        self.start.elapsed().as_secs_f64()
                    );
                }
            }
        }
    }

    /// Clear the bar; the wall-clock seconds since [`Progress::new`].
    pub fn finish(&self) -> f64 {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        self.start.elapsed().as_secs_f64()
    }
}

// ---------------------------------------------------------------------------------------
// Output folder, CSV, Markdown
// ---------------------------------------------------------------------------------------

/// The output folder of a study; remembers the files written, to list them at the end.
pub struct Output {
    dir: PathBuf,
    written: Vec<PathBuf>,
}

impl Output {
    /// Create (if needed) the folder `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Result<Self, Error> {
        let dir = dir.into();
        fs::create_dir_all(&dir)?;
        Ok(Self {
            dir,
            written: Vec::new(),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The path of `name` in the folder, recorded as written (for files that a plotting
    /// call creates).
    pub fn path(&mut self, name: &str) -> PathBuf {
        let p = self.dir.join(name);
        self.written.push(p.clone());
        p
    }

    /// Record a file that something else wrote (listed by [`Output::list`]).
    pub fn record(&mut self, path: PathBuf) {
        self.written.push(path);
    }

    /// Write `contents` to `name` in the folder.
    pub fn write(&mut self, name: &str, contents: &str) -> Result<PathBuf, Error> {
        let p = self.path(name);
        fs::write(&p, contents)?;
        Ok(p)
    }

    /// Write columns of equal length as CSV with a header line.
    pub fn csv(&mut self, name: &str, header: &[&str], columns: &[&[f64]]) -> Result<(), Error> {
        let text = csv_text(header, columns)?;
        self.write(name, &text)?;
        Ok(())
    }

    /// Print the folder and the files written.
    pub fn list(&self) {
        println!("wrote to {}:", self.dir.display());
        for p in &self.written {
            println!("  {}", p.file_name().unwrap_or_default().to_string_lossy());
        }
    }
}

/// Columns of equal length as CSV text (`%.9e`).
pub fn csv_text(header: &[&str], columns: &[&[f64]]) -> Result<String, Error> {
    if header.len() != columns.len() {
        return Err(format!("{} names for {} columns", header.len(), columns.len()).into());
    }
    let n = columns.first().map_or(0, |c| c.len());
    if columns.iter().any(|c| c.len() != n) {
        return Err("columns of different lengths".into());
    }
    let mut s = header.join(",");
    s.push('\n');
    for i in 0..n {
        for (j, c) in columns.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            write!(s, "{:.9e}", c[i])?;
        }
        s.push('\n');
    }
    Ok(s)
}

/// A Markdown table.
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
    for r in rows {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    s
}

// ---------------------------------------------------------------------------------------
// Monte Carlo errors
// ---------------------------------------------------------------------------------------

/// Standard error of the sample standard deviation of `x` by the delta method,
/// `√((m4 − m2²)/n) / (2 √m2)` with the central sample moments `m2`, `m4`.
pub fn std_error(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    if x.is_empty() {
        return f64::NAN;
    }
    let mean = x.iter().sum::<f64>() / n;
    let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    if m2 > 0.0 {
        ((m4 - m2 * m2).max(0.0) / n).sqrt() / (2.0 * m2.sqrt())
    } else {
        0.0
    }
}

/// Mean and sample standard deviation of `x`.
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// `"value ± error"`, both to the decimals that show two significant digits of the error.
pub fn with_error(value: f64, error: f64) -> String {
    let d = decimals(error);
    format!("{value:.d$} ± {error:.d$}")
}

/// Decimals that show two significant digits of `error`.
pub fn decimals(error: f64) -> usize {
    if error > 0.0 && error.is_finite() {
        (1 - error.log10().floor() as i32).clamp(0, 10) as usize
    } else {
        4
    }
}

// ---------------------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------------------

/// A categorical palette (matplotlib's tab10).
pub const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// An axis label: plain with at most three decimals, or in exponent form when large or
/// small.
pub fn tick(v: &f64) -> String {
    let a = v.abs();
    // Rounding leaves ticks such as -5.6e-17 where 0 is meant.
    if a < 1e-14 {
        "0".into()
    } else if !(1e-2..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Line style of a [`Series`].
#[derive(Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// Dots at the points, no line.
    Points,
}

/// One plotted curve.
pub struct Series {
    /// Legend entry (empty: no entry).
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Line style.
    pub style: Style,
    /// Index into [`COLOURS`].
    pub colour: usize,
}

impl Series {
    /// A solid line through `x`, `y`.
    pub fn line(label: &str, x: &[f64], y: &[f64], colour: usize) -> Self {
        Self {
            label: label.to_string(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            style: Style::Solid,
            colour,
        }
    }

    /// The same curve with another style.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// Histogram densities as a step outline over the bin `edges` (`densities.len() + 1`
    /// edges), closed down to zero at both ends.
    pub fn steps(label: &str, edges: &[f64], densities: &[f64], colour: usize) -> Self {
        let mut points = vec![(edges[0], 0.0)];
        for (i, d) in densities.iter().enumerate() {
            points.push((edges[i], *d));
            points.push((edges[i + 1], *d));
        }
        points.push((edges[densities.len()], 0.0));
        Self {
            label: label.to_string(),
            points,
            style: Style::Solid,
            colour,
        }
    }
}

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    let widen = |a: f64, b: f64, pad: f64| {
        if !a.is_finite() {
            (0.0, 1.0)
        } else if b - a <= f64::EPSILON * a.abs().max(1e-300) {
            let w = a.abs().max(1e-12) * 0.1;
            (a - w, b + w)
        } else {
            (a - pad * (b - a), b + pad * (b - a))
        }
    };
    (widen(x0, x1, 0.0), widen(y0, y1, 0.05))
}

/// Curves on one pair of axes, as SVG. The y-range includes 0 when `from_zero`.
pub fn line_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    from_zero: bool,
) -> Result<(), Error> {
    let ((x0, x1), (mut y0, y1)) = bounds(series);
    if from_zero {
        y0 = y0.min(0.0);
    }
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    let mut labelled = false;
    for s in series {
        let colour = COLOURS[s.colour % COLOURS.len()];
        let pts = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let anno = match s.style {
            Style::Solid => chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?,
            Style::Dashed => {
                chart.draw_series(DashedLineSeries::new(pts, 5, 4, colour.stroke_width(1)))?
            }
            Style::Points => chart.draw_series(pts.map(|p| Circle::new(p, 2, colour.filled())))?,
        };
        if !s.label.is_empty() {
            labelled = true;
            anno.label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// A density on a regular 2-D grid of cell centres `x`, `y` (`values[i * y.len() + j]` at
/// `(x[i], y[j])`) as a shaded map, white at zero.
pub fn heatmap_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    x: &[f64],
    y: &[f64],
    values: &[f64],
) -> Result<(), Error> {
    if x.len() < 2 || y.len() < 2 || values.len() != x.len() * y.len() {
        return Err("heatmap: need at least 2×2 cells and one value per cell".into());
    }
    let (dx, dy) = (x[1] - x[0], y[1] - y[0]);
    let root = SVGBackend::new(path, (640, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (x[0] - 0.5 * dx)..(x[x.len() - 1] + 0.5 * dx),
            (y[0] - 0.5 * dy)..(y[y.len() - 1] + 0.5 * dy),
        )?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    let pmax = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let ny = y.len();
    chart.draw_series(
        (0..x.len())
            .flat_map(|i| (0..ny).map(move |j| (i, j)))
            .filter_map(|(i, j)| {
                let a = (values[i * ny + j] / pmax).clamp(0.0, 1.0);
                (a > 0.0).then(|| {
                    // white → dark blue
                    let c = |w: f64, d: f64| (w + (d - w) * a) as u8;
                    Rectangle::new(
                        [
                            (x[i] - 0.5 * dx, y[j] - 0.5 * dy),
                            (x[i] + 0.5 * dx, y[j] + 0.5 * dy),
                        ],
                        RGBColor(c(255.0, 8.0), c(255.0, 48.0), c(255.0, 107.0)).filled(),
                    )
                })
            }),
    )?;
    root.present()?;
    Ok(())
}

/// One box of a [`boxplot_figure`]: label, and (min, q1, median, q3, max).
pub struct BoxSpec {
    /// Category label on the x axis.
    pub label: String,
    /// Minimum, lower quartile, median, upper quartile, maximum.
    pub five: [f64; 5],
}

/// Boxplots side by side: box from q1 to q3, a circle at the median, dashed whiskers to the
/// minimum and maximum (the style of the thesis's Fig. 2.17).
pub fn boxplot_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    boxes: &[BoxSpec],
) -> Result<(), Error> {
    let lo = boxes
        .iter()
        .map(|b| b.five[0])
        .fold(f64::INFINITY, f64::min);
    let hi = boxes
        .iter()
        .map(|b| b.five[4])
        .fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.05 * (hi - lo).max(f64::MIN_POSITIVE);
    let n = boxes.len();
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let labels: Vec<String> = boxes.iter().map(|b| b.label.clone()).collect();
    let fmt = move |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-9 && k >= 0.0 && (k as usize) < labels.len() {
            labels[k as usize].clone()
        } else {
            String::new()
        }
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(-0.6..(n as f64 - 0.4), (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_labels(n.max(2))
        .x_label_formatter(&fmt)
        .y_label_formatter(&tick)
        .draw()?;
    let colour = COLOURS[0];
    for (k, b) in boxes.iter().enumerate() {
        let c = k as f64;
        let [min, q1, med, q3, max] = b.five;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(c - 0.25, q1), (c + 0.25, q3)],
            colour.stroke_width(2),
        )))?;
        for (a, z) in [(min, q1), (q3, max)] {
            chart.draw_series(DashedLineSeries::new(
                vec![(c, a), (c, z)],
                4,
                3,
                BLACK.stroke_width(1),
            ))?;
        }
        for e in [min, max] {
            chart.draw_series(LineSeries::new(
                vec![(c - 0.12, e), (c + 0.12, e)],
                BLACK.stroke_width(1),
            ))?;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (c, med),
            5,
            colour.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Circle::new((c, med), 1, colour.filled())))?;
    }
    root.present()?;
    Ok(())
}
