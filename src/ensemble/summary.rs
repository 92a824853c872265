//! The summary of one observable at one output time, as a user takes it away: moments,
//! their standard errors, quantiles and a density, written as JSON (`serde`) or CSV.

use crate::check;
use crate::csv_field::{quote, split_csv};
use crate::error::{ConfigError, DataError, Error, Result};
#[cfg(feature = "serde")]
use crate::serde_io::validated_serde;

use super::binned::{BinnedPdf, PdfRange};
use super::bins::Bins;
use super::moments::Moments;
use super::sketch::{check_alpha, QuantileSketch, SketchPdf};

/// The summary of one observable at one output time: count, mean and its standard error,
/// standard deviation and its standard error (from the fourth moment,
/// [`Moments::std_standard_error`]), min, max, quantiles of relative accuracy `α`, the
/// density of the quantile sketch's buckets ([`SketchPdf`]) and the density on
/// [`Summary::PDF_BINS`] uniform bins over the central [`Summary::PDF_COVERAGE`] of the
/// samples ([`BinnedPdf`], [`PdfRange::Central`]: the range chosen by the library).
///
/// With the `serde` feature it serialises (`serde_json::to_string(&summary)`), and a
/// document read back is validated as [`Summary::from_csv`] validates a table.
/// [`Summary::to_csv`] writes it as rows `name,time,statistic,value`.
///
/// # Example
///
/// The mean, standard deviation, quantiles and density of δ at the last output time of a
/// REF-1 ensemble, without saving paths or choosing a range, written as JSON and CSV and
/// read back:
///
/// ```
/// use geardyn::ensemble::{Ensemble, EnsembleConfig, Summary};
/// use geardyn::integrate::sde::Sra1;
///
/// let ref1 = geardyn::presets::ref1()?;
/// let config = EnsembleConfig::new(64, 0.0, &[1.0e-3, 2.0e-3], 1e-5)?.quantiles(0, 0.01)?;
/// let stats = Ensemble::new(&ref1, Sra1, config).run()?.into_stats();
/// let delta = stats.summary_at("delta", 2.0e-3)?;
/// assert_eq!(delta.count(), 64);
/// assert!(delta.std_standard_error() < delta.std());
/// let (q05, q95) = (delta.quantile(0.05), delta.quantile(0.95)); // α = 1 %
/// assert!(q05.is_some() && q05 <= q95);
/// assert_eq!(delta.pdf().edges().len(), delta.pdf().density().len() + 1);
/// let pdf = delta.binned_pdf().expect("δ spreads over an interval"); // 50 uniform bins
/// assert_eq!(pdf.density().len(), Summary::PDF_BINS);
/// assert!(pdf.outside() <= 1.0 - Summary::PDF_COVERAGE);
///
/// #[cfg(feature = "serde")]
/// let _json = {
///     let json = serde_json::to_string(&delta).expect("JSON"); // std::fs::write("delta.json", &json)
///     assert_eq!(serde_json::from_str::<Summary>(&json).expect("read back"), delta);
/// };
/// let csv = delta.to_csv(); // std::fs::write("delta.csv", &csv)
/// assert_eq!(Summary::from_csv(&csv)?, vec![delta]);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(remote = "Self")
)]
pub struct Summary {
    name: String,
    time: f64,
    count: u64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    mean: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    mean_se: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    std: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    std_se: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    min: f64,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_float"))]
    max: f64,
    alpha: f64,
    levels: Vec<f64>,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_io::extended_floats"))]
    quantiles: Vec<f64>,
    pdf: SketchPdf,
    binned: Option<BinnedPdf>,
}

#[cfg(feature = "serde")]
validated_serde!(Summary, "summary");

/// The header of a summary table.
const HEADER: &str = "name,time,statistic,value";

/// The scalar statistics, in the order written.
const SCALARS: [&str; 8] = [
    "count", "mean", "mean_se", "std", "std_se", "min", "max", "alpha",
];

impl Summary {
    /// The quantile levels of [`EnsembleStats::summary_at`](super::EnsembleStats::summary_at).
    pub const LEVELS: [f64; 7] = [0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99];
    /// The number of uniform bins of [`Summary::binned_pdf`].
    pub const PDF_BINS: usize = 50;
    /// The fraction of the samples the range of [`Summary::binned_pdf`] is chosen to
    /// cover ([`PdfRange::Central`]).
    pub const PDF_COVERAGE: f64 = 0.999;

    /// The summary of the samples of `moments` and `sketch` (the same samples) of the
    /// observable `name` at `time`, with the quantiles `levels`.
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`](crate::ConfigError::OutOfRange) (`q`) for a level
    /// outside `[0, 1]`, [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing)
    /// (`levels`) for levels not strictly increasing,
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`time`).
    pub fn new(
        name: &str,
        time: f64,
        moments: &Moments,
        sketch: &QuantileSketch,
        levels: &[f64],
    ) -> Result<Self> {
        check::finite("time", time)?;
        let quantiles = sketch.quantiles(levels)?;
        if let Some(i) = (1..levels.len()).find(|&i| !(levels[i] > levels[i - 1])) {
            return Err(ConfigError::NotIncreasing {
                name: "levels",
                index: i,
                value: levels[i],
            }
            .into());
        }
        Ok(Self {
            name: name.to_string(),
            time,
            count: moments.count(),
            mean: moments.mean(),
            mean_se: moments.standard_error(),
            std: moments.std(),
            std_se: moments.std_standard_error(),
            min: moments.min(),
            max: moments.max(),
            alpha: sketch.alpha(),
            levels: levels.to_vec(),
            quantiles,
            pdf: sketch.pdf(),
            // the only failures of valid constants: no finite sample, or none spread
            binned: sketch
                .binned_pdf(Self::PDF_BINS, PdfRange::Central(Self::PDF_COVERAGE))
                .ok(),
        })
    }
    /// The observable's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The output time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Number of samples.
    pub fn count(&self) -> u64 {
        self.count
    }
    /// Sample mean.
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// Standard error of the mean, `s / √n`.
    pub fn mean_standard_error(&self) -> f64 {
        self.mean_se
    }
    /// Sample standard deviation.
    pub fn std(&self) -> f64 {
        self.std
    }
    /// Standard error of the standard deviation ([`Moments::std_standard_error`]).
    pub fn std_standard_error(&self) -> f64 {
        self.std_se
    }
    /// Smallest sample.
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Largest sample.
    pub fn max(&self) -> f64 {
        self.max
    }
    /// The relative accuracy `α` of the quantiles.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// The quantile levels.
    pub fn levels(&self) -> &[f64] {
        &self.levels
    }
    /// The quantiles at [`Summary::levels`].
    pub fn quantiles(&self) -> &[f64] {
        &self.quantiles
    }
    /// The quantile at the level `q` (`None` if it is not one of the levels).
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let i = self.levels.iter().position(|&l| l == q)?;
        Some(self.quantiles[i])
    }
    /// The density of the quantile sketch's buckets (variable widths, no range chosen).
    pub fn pdf(&self) -> &SketchPdf {
        &self.pdf
    }
    /// The density on [`Summary::PDF_BINS`] uniform bins over the central
    /// [`Summary::PDF_COVERAGE`] of the samples ([`BinnedPdf`]); `None` when the samples
    /// span no interval (none finite, or all in one value).
    pub fn binned_pdf(&self) -> Option<&BinnedPdf> {
        self.binned.as_ref()
    }

    /// Every invariant of a summary the library writes (checked on reading).
    fn validate(&self) -> Result<()> {
        let bad =
            |what: &'static str, value: f64| Err(DataError::Inadmissible { what, value }.into());
        if !self.time.is_finite() {
            return bad("time", self.time);
        }
        if check_alpha(self.alpha).is_err() {
            return bad("alpha", self.alpha);
        }
        for (what, v) in [
            ("mean_se", self.mean_se),
            ("std", self.std),
            ("std_se", self.std_se),
        ] {
            if v < 0.0 {
                return bad(what, v);
            }
        }
        if self.quantiles.len() != self.levels.len() {
            return check::same_len("quantiles", self.quantiles.len(), self.levels.len());
        }
        if let Some(&q) = self.levels.iter().find(|&&q| !(0.0..=1.0).contains(&q)) {
            return bad("quantile level", q);
        }
        increasing("quantile levels", &self.levels, true)?;
        let none = self.quantiles.iter().all(|q| q.is_nan());
        if !none {
            increasing("quantiles", &self.quantiles, false)?;
        }
        self.pdf.validate()?;
        self.binned.as_ref().map_or(Ok(()), BinnedPdf::validate)
    }

    /// The summary as a CSV table `name,time,statistic,value`, header included: the
    /// statistics `count`, `mean`, `mean_se`, `std`, `std_se`, `min`, `max`, `alpha`, one
    /// row `q<level>` per quantile (e.g. `q0.05`), `pdf_zeros`, then the rows `pdf_edge`
    /// and `pdf_density` in order; with a binned density, the rows `binned_low`,
    /// `binned_high`, `binned_outside`, the rule (`binned_support` 1,
    /// `binned_central` with the coverage, or `binned_given` 1), then `binned_density` and
    /// `binned_bound` ([`BinnedPdf::straddling`]) per bin in order. Numbers are written so that they read back bit for bit
    /// (`NaN`, `inf`, `-inf` as such).
    pub fn to_csv(&self) -> String {
        Self::csv(core::slice::from_ref(self))
    }

    /// Several summaries as one CSV table (as [`Summary::to_csv`], one header).
    pub fn csv(summaries: &[Summary]) -> String {
        let mut out = format!("{HEADER}\n");
        for s in summaries {
            let head = format!("{},{}", quote(&s.name), s.time);
            let mut row = |statistic: &str, value: String| {
                out.push_str(&format!("{head},{statistic},{value}\n"));
            };
            row("count", s.count.to_string());
            let scalars = [s.mean, s.mean_se, s.std, s.std_se, s.min, s.max, s.alpha];
            for (name, v) in SCALARS[1..].iter().zip(scalars) {
                row(name, format!("{v:e}"));
            }
            for (l, q) in s.levels.iter().zip(&s.quantiles) {
                row(&format!("q{l}"), format!("{q:e}"));
            }
            row("pdf_zeros", format!("{:e}", s.pdf.zeros));
            for e in &s.pdf.edges {
                row("pdf_edge", format!("{e:e}"));
            }
            for d in &s.pdf.density {
                row("pdf_density", format!("{d:e}"));
            }
            if let Some(b) = &s.binned {
                let (low, high) = b.bins().range();
                row("binned_low", format!("{low:e}"));
                row("binned_high", format!("{high:e}"));
                row("binned_outside", format!("{:e}", b.outside()));
                match b.range_rule() {
                    PdfRange::Support => row("binned_support", "1".into()),
                    PdfRange::Central(c) => row("binned_central", format!("{c:e}")),
                    PdfRange::Given(..) => row("binned_given", "1".into()),
                }
                for d in b.density() {
                    row("binned_density", format!("{d:e}"));
                }
                for d in b.straddling() {
                    row("binned_bound", format!("{d:e}"));
                }
            }
        }
        out
    }

    /// Read a table written by [`Summary::to_csv`] or [`Summary::csv`]: each summary
    /// starts at its `count` row, and is validated as the library writes them.
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`](crate::DataError::Parse) for a missing header, a row without
    /// four fields, an unknown statistic, a number that does not parse, or a row of
    /// another observable or time than its summary's;
    /// [`DataError::Duplicate`](crate::DataError::Duplicate) for a statistic given twice,
    /// [`DataError::Missing`](crate::DataError::Missing) for one not given;
    /// [`DataError::Inadmissible`](crate::DataError::Inadmissible),
    /// [`ConfigError::NotIncreasing`](crate::ConfigError::NotIncreasing),
    /// [`ConfigError::Decreasing`](crate::ConfigError::Decreasing) and
    /// [`ConfigError::LengthMismatch`](crate::ConfigError::LengthMismatch) for values the
    /// library cannot have written (a negative standard deviation, decreasing quantiles,
    /// densities without their edges, …).
    pub fn from_csv(text: &str) -> Result<Vec<Summary>> {
        let records = records(text)?;
        let mut rows = records.into_iter();
        match rows.next() {
            Some((_, h)) if h.len() == 4 && h.join(",") == HEADER => {}
            other => return Err(parse("summary header", other.map(|r| r.1.join(",")))),
        }
        let mut out: Vec<Reader> = Vec::new();
        for (line, fields) in rows {
            let [name, time, statistic, value]: [String; 4] = fields
                .try_into()
                .map_err(|f: Vec<String>| parse("summary row (4 fields)", Some(f.join(","))))?;
            if statistic == "count" {
                let t = time
                    .parse::<f64>()
                    .map_err(|_| parse("summary time", Some(time.clone())))?;
                out.push(Reader::new(name.clone(), time.clone(), t));
            }
            let r = match out.last_mut() {
                Some(r) if r.name == name && r.time_text == time => r,
                _ => return Err(parse("summary row of the summary above", Some(name))),
            };
            r.read(line, &statistic, &value)?;
        }
        out.into_iter()
            .enumerate()
            .map(|(record, r)| r.finish(record))
            .collect()
    }
}

/// `xs` increasing (strictly if `strict`), no NaN.
pub(super) fn increasing(what: &'static str, xs: &[f64], strict: bool) -> Result<()> {
    let ok = |a: f64, b: f64| if strict { b > a } else { b >= a };
    if let Some(i) = (0..xs.len()).find(|&i| xs[i].is_nan() || (i > 0 && !ok(xs[i - 1], xs[i]))) {
        let (name, index, value) = (what, i, xs[i]);
        return Err(match strict {
            true => ConfigError::NotIncreasing { name, index, value },
            false => ConfigError::Decreasing { name, index, value },
        }
        .into());
    }
    Ok(())
}

fn parse(what: &'static str, text: Option<String>) -> Error {
    DataError::Parse {
        what,
        text: text.unwrap_or_default(),
    }
    .into()
}

/// The CSV records of `text` with their first line (from 1): a quoted field may span
/// lines; blank lines are skipped.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>> {
    let mut out = Vec::new();
    let mut pending = String::new();
    let mut start = 0;
    for (i, piece) in text.split('\n').enumerate() {
        if pending.is_empty() {
            start = i + 1;
        } else {
            pending.push('\n');
        }
        pending.push_str(piece);
        let record = pending.strip_suffix('\r').unwrap_or(&pending);
        if record.trim().is_empty() {
            pending.clear();
            continue;
        }
        if let Some(fields) = split_csv(record) {
            out.push((start, fields));
            pending.clear();
        }
    }
    if !pending.is_empty() {
        return Err(parse("summary row (an unterminated quote)", Some(pending)));
    }
    Ok(out)
}

/// A summary being read from its rows.
struct Reader {
    name: String,
    time_text: String,
    time: f64,
    scalars: [Option<f64>; 8],
    count: u64,
    levels: Vec<f64>,
    quantiles: Vec<f64>,
    zeros: Option<f64>,
    edges: Vec<f64>,
    density: Vec<f64>,
    binned: Binned,
}

/// The binned-density rows of a summary being read.
#[derive(Default)]
struct Binned {
    low: Option<f64>,
    high: Option<f64>,
    outside: Option<f64>,
    rule: Option<(&'static str, f64)>,
    density: Vec<f64>,
    bound: Vec<f64>,
}

impl Binned {
    /// The density, `None` without any of its rows.
    fn finish(self, record: usize) -> Result<Option<BinnedPdf>> {
        let any = self.low.is_some()
            || self.high.is_some()
            || self.outside.is_some()
            || self.rule.is_some()
            || !self.density.is_empty()
            || !self.bound.is_empty();
        if !any {
            return Ok(None);
        }
        let missing = |what: &'static str| Error::Data(DataError::Missing { what, record });
        let low = self.low.ok_or_else(|| missing("binned_low"))?;
        let high = self.high.ok_or_else(|| missing("binned_high"))?;
        let outside = self.outside.ok_or_else(|| missing("binned_outside"))?;
        let range = match self.rule.ok_or_else(|| missing("binned rule"))? {
            ("binned_central", c) => PdfRange::Central(c),
            ("binned_given", _) => PdfRange::Given(low, high),
            _ => PdfRange::Support,
        };
        let bins = Bins::new(low, high, self.density.len())?;
        BinnedPdf::from_parts(bins, self.density, outside, self.bound, range).map(Some)
    }
}

impl Reader {
    fn new(name: String, time_text: String, time: f64) -> Self {
        Self {
            name,
            time_text,
            time,
            scalars: [None; 8],
            count: 0,
            levels: Vec::new(),
            quantiles: Vec::new(),
            zeros: None,
            edges: Vec::new(),
            density: Vec::new(),
            binned: Binned::default(),
        }
    }

    fn read(&mut self, line: usize, statistic: &str, value: &str) -> Result<()> {
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| parse("summary value", Some(s.into())))
        };
        let once = |slot: &mut Option<f64>, what: &'static str, v: f64| {
            if slot.replace(v).is_some() {
                return Err(Error::Data(DataError::Duplicate { what, line }));
            }
            Ok(())
        };
        if let Some(k) = SCALARS.iter().position(|&s| s == statistic) {
            if k == 0 {
                self.count = value
                    .parse::<u64>()
                    .map_err(|_| parse("summary count", Some(value.into())))?;
            }
            let v = if k == 0 { 0.0 } else { num(value)? };
            return once(&mut self.scalars[k], SCALARS[k], v);
        }
        match statistic {
            "pdf_zeros" => once(&mut self.zeros, "pdf_zeros", num(value)?)?,
            "pdf_edge" => self.edges.push(num(value)?),
            "pdf_density" => self.density.push(num(value)?),
            "binned_low" => once(&mut self.binned.low, "binned_low", num(value)?)?,
            "binned_high" => once(&mut self.binned.high, "binned_high", num(value)?)?,
            "binned_outside" => once(&mut self.binned.outside, "binned_outside", num(value)?)?,
            rule @ ("binned_support" | "binned_central" | "binned_given") => {
                let rule: &'static str = match rule {
                    "binned_support" => "binned_support",
                    "binned_central" => "binned_central",
                    _ => "binned_given",
                };
                if self.binned.rule.replace((rule, num(value)?)).is_some() {
                    return Err(DataError::Duplicate {
                        what: "binned rule",
                        line,
                    }
                    .into());
                }
            }
            "binned_density" => self.binned.density.push(num(value)?),
            "binned_bound" => self.binned.bound.push(num(value)?),
            _ => {
                let level = statistic
                    .strip_prefix('q')
                    .and_then(|l| l.parse::<f64>().ok())
                    .ok_or_else(|| parse("summary statistic", Some(statistic.into())))?;
                if self.levels.contains(&level) {
                    return Err(DataError::Duplicate {
                        what: "quantile",
                        line,
                    }
                    .into());
                }
                self.levels.push(level);
                self.quantiles.push(num(value)?);
            }
        }
        Ok(())
    }

    fn finish(self, record: usize) -> Result<Summary> {
        let missing = |what: &'static str| Error::Data(DataError::Missing { what, record });
        let mut v = [0.0; 8];
        for (k, slot) in self.scalars.iter().enumerate() {
            v[k] = slot.ok_or_else(|| missing(SCALARS[k]))?;
        }
        let zeros = self.zeros.ok_or_else(|| missing("pdf_zeros"))?;
        let binned = self.binned.finish(record)?;
        let s = Summary {
            name: self.name,
            time: self.time,
            count: self.count,
            mean: v[1],
            mean_se: v[2],
            std: v[3],
            std_se: v[4],
            min: v[5],
            max: v[6],
            alpha: v[7],
            levels: self.levels,
            quantiles: self.quantiles,
            pdf: SketchPdf {
                edges: self.edges,
                density: self.density,
                zeros,
            },
            binned,
        };
        s.validate()?;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(name: &str, xs: &[f64]) -> Summary {
        let mut m = Moments::default();
        let mut s = QuantileSketch::new(0.02).unwrap();
        for &x in xs {
            m.push(x);
            s.push(x);
        }
        Summary::new(name, 0.15, &m, &s, &Summary::LEVELS).unwrap()
    }

    fn some() -> Vec<Summary> {
        let xs: Vec<f64> = (0..500).map(|i| (i as f64 * 0.713).sin() * 1e-4).collect();
        vec![
            summary("delta", &xs),
            summary("a \"quoted\", odd\r\nname", &[0.0, 2.5, 1e-300, -7.0]),
            summary("empty", &[]),
        ]
    }

    #[test]
    fn csv_reads_back_what_it_writes() {
        let all = some();
        assert!(all[2].mean().is_nan() && all[2].quantiles()[0].is_nan());
        let text = Summary::csv(&all);
        assert!(text.starts_with("name,time,statistic,value\ndelta,0.15,count,500\n"));
        let back = Summary::from_csv(&text).unwrap();
        // NaN statistics compare unequal: compare the text written again, and the bits
        let again = Summary::csv(&back);
        assert_eq!(again, text);
        assert_eq!(back[0], all[0]);
        assert_eq!(back[1], all[1]);
        assert_eq!(back[2].name(), "empty");
        assert_eq!(
            Summary::from_csv(&all[0].to_csv()).unwrap(),
            vec![all[0].clone()]
        );
        // CRLF line ends read the same (names without line breaks)
        let plain = Summary::csv(&[all[0].clone(), all[2].clone()]);
        let crlf = plain.replace('\n', "\r\n");
        assert_eq!(Summary::csv(&Summary::from_csv(&crlf).unwrap()), plain);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn json_reads_back_what_it_writes_and_is_validated() {
        for s in some() {
            let text = serde_json::to_string(&s).unwrap();
            let back: Summary = serde_json::from_str(&text).unwrap();
            assert_eq!(serde_json::to_string(&back).unwrap(), text);
        }
        let mut v = serde_json::to_value(&some()[0]).unwrap();
        v["std"] = serde_json::json!(-1.0);
        let e = serde_json::from_value::<Summary>(v)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("invalid summary: `std` cannot be -1"), "{e}");
    }

    #[test]
    fn bad_tables_are_refused_with_the_reason() {
        let text = some()[0].to_csv();
        let edit = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            Summary::from_csv(&text.replacen(from, to, 1)).unwrap_err()
        };
        let is = |e: Error, f: fn(&DataError) -> bool| match e {
            Error::Data(d) => assert!(f(&d), "{d}"),
            other => panic!("{other}"),
        };
        is(edit("name,time", "nom,time"), |d| {
            matches!(
                d,
                DataError::Parse {
                    what: "summary header",
                    ..
                }
            )
        });
        is(edit(",std,", ",sd,"), |d| {
            matches!(
                d,
                DataError::Parse {
                    what: "summary statistic",
                    ..
                }
            )
        });
        is(edit(",mean,", ",std,"), |d| {
            matches!(
                d,
                DataError::Duplicate {
                    what: "std",
                    line: 5
                }
            )
        });
        is(edit("delta,0.15,alpha", "delta,0.15,q0.01"), |d| {
            matches!(
                d,
                DataError::Duplicate {
                    what: "quantile",
                    ..
                }
            )
        });
        // the binned density: every row needed, densities >= 0, the bins' count
        let b = some()[0].binned_pdf().unwrap().clone();
        let high = format!("delta,0.15,binned_high,{:e}\n", b.bins().range().1);
        is(edit(&high, ""), |d| {
            matches!(
                d,
                DataError::Missing {
                    what: "binned_high",
                    ..
                }
            )
        });
        let d0 = format!("delta,0.15,binned_density,{:e}\n", b.density()[0]);
        is(edit(&d0, "delta,0.15,binned_density,-1e0\n"), |d| {
            matches!(
                d,
                DataError::Inadmissible {
                    what: "binned pdf density",
                    ..
                }
            )
        });
        let b0 = format!("delta,0.15,binned_bound,{:e}\n", b.straddling()[0]);
        let e = edit(&b0, "");
        assert!(
            matches!(
                e,
                Error::Config(ConfigError::LengthMismatch {
                    name: "binned pdf bounds",
                    ..
                })
            ),
            "{e}"
        );
        let zeros = format!("delta,0.15,pdf_zeros,{:e}\n", some()[0].pdf().zeros());
        is(edit(&zeros, ""), |d| {
            matches!(
                d,
                DataError::Missing {
                    what: "pdf_zeros",
                    record: 0
                }
            )
        });
        is(edit("count,500", "count,-1"), |d| {
            matches!(
                d,
                DataError::Parse {
                    what: "summary count",
                    ..
                }
            )
        });
        is(edit("delta,0.15,max", "delta,0.16,max"), |d| {
            matches!(
                d,
                DataError::Parse {
                    what: "summary row of the summary above",
                    ..
                }
            )
        });
        is(edit("delta,0.15,mean", "delta,0.15,mean,1"), |d| {
            matches!(
                d,
                DataError::Parse {
                    what: "summary row (4 fields)",
                    ..
                }
            )
        });
        is(edit("alpha,2e-2", "alpha,2e0"), |d| {
            matches!(d, DataError::Inadmissible { what: "alpha", .. })
        });
        let std = format!("std,{:e}", some()[0].std());
        is(edit(&std, "std,-1e0"), |d| {
            matches!(d, DataError::Inadmissible { what: "std", .. })
        });
        let q99 = format!("q0.99,{:e}", some()[0].quantile(0.99).unwrap());
        let e = edit(&q99, "q0.99,-1e9");
        assert!(
            matches!(
                e,
                Error::Config(ConfigError::Decreasing {
                    name: "quantiles",
                    ..
                })
            ),
            "{e}"
        );
        let e = edit("pdf_density,", "pdf_edge,");
        assert!(
            matches!(e, Error::Config(ConfigError::LengthMismatch { .. })),
            "{e}"
        );
        let unterminated = Summary::from_csv(&format!("{text}\"delta,0.15,count,1\n"));
        is(unterminated.unwrap_err(), |d| {
            matches!(d, DataError::Parse { .. })
        });
    }
}
