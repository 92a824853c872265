//! Shared plumbing of the study examples (`quickstart`, `chapter2`, `chapter3`): command-line
//! flags ([`cli`], clap), a progress bar, an output folder that records what it wrote, CSV series,
//! Markdown tables, Monte Carlo error formatting, and the SVG figures of [`plot`].
//!
//! Each example uses a subset, hence the module-wide `dead_code` allowance.
#![allow(dead_code)]

pub mod cli;
pub mod design;
pub mod noise_study;
pub mod plot;
pub mod sweep_figure;

pub use plot::*;

use std::fmt::Write as _;
use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

/// The error type of the examples.
pub type Error = Box<dyn std::error::Error>;

/// Metres to millimetres (the thesis prints mm and mm/s).
pub const MM: f64 = 1.0e3;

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
