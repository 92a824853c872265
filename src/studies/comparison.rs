use crate::error::{ConfigError, DataError};
use core::fmt;

use crate::check;
use crate::csv_field::{quote, split_csv};
use crate::error::{Error, Result};

/// The acceptance band of one published number. Every band is two-sided; a row without
/// one says why ([`Tolerance::Report`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// `|ours − thesis| <= f |thesis|` (`f = 0.1` is "within 10 %").
    Relative(f64),
    /// `|ours − thesis| <= a`, in the unit of the row (percentage points for a percentage).
    Absolute(f64),
    /// `|ours − thesis| <= k se`, `se` our standard error.
    StandardErrors(f64),
    /// `thesis / f <= ours <= thesis f` (`f >= 1`; both of one sign): "within a factor of
    /// `f`", for a number that is only known to its order (a share outside an interval, a
    /// duration read off a figure).
    Factor(f64),
    /// The thesis's value lies in our `[low, high]` — for a number the thesis took from one
    /// random path, compared with the range (say 10–90 %) of ours over many paths; `ours`
    /// is then our median.
    Contains {
        /// Lower end of our range.
        low: f64,
        /// Upper end of our range.
        high: f64,
    },
    /// Reported beside the thesis with no band, and why (non-empty).
    Report(String),
}

impl Tolerance {
    /// A report-only row with its reason.
    pub fn report(reason: impl Into<String>) -> Self {
        Self::Report(reason.into())
    }

    fn validate(self) -> Result<Self> {
        match &self {
            Self::Relative(v) | Self::Absolute(v) | Self::StandardErrors(v) => {
                check::non_negative("tolerance", *v)?;
            }
            Self::Factor(f) => {
                check::finite("tolerance factor", *f)?;
                if !(*f >= 1.0) {
                    return Err(Error::Config(ConfigError::OutOfRange {
                        name: "tolerance factor",
                        value: *f,
                        range: "[1, ∞)",
                    }));
                }
            }
            Self::Contains { low, high } => {
                check::finite("range low", *low)?;
                check::finite("range high", *high)?;
                if !(low <= high) {
                    return Err(Error::Config(ConfigError::OutOfRange {
                        name: "range high",
                        value: *high,
                        range: "[low, ∞)",
                    }));
                }
            }
            Self::Report(reason) => {
                if reason.trim().is_empty() || reason.contains(['\n', '\r']) {
                    return Err(Error::Config(ConfigError::TooFew {
                        name: "report reason",
                        value: 0,
                        min: 1,
                    }));
                }
                // the reason as it reads back from a table: without surrounding blanks
                return Ok(Self::Report(reason.trim().to_string()));
            }
        }
        Ok(self)
    }

    /// Whether `ours` (standard error `se`) is within the band around `published`; `None` for
    /// [`Tolerance::Report`].
    pub fn within(&self, published: f64, ours: f64, se: f64) -> Option<bool> {
        let off = (ours - published).abs();
        match *self {
            Self::Relative(f) => Some(off <= f * published.abs()),
            Self::Absolute(a) => Some(off <= a),
            Self::StandardErrors(k) => Some(off <= k * se),
            Self::Factor(f) => {
                let r = ours / published;
                Some(r.is_finite() && r > 0.0 && r <= f && r >= 1.0 / f)
            }
            Self::Contains { low, high } => Some(low <= published && published <= high),
            Self::Report(_) => None,
        }
    }

    /// The label written to tables and CSV files, read back by [`Tolerance::parse`] bit
    /// for bit: `10%`, `±0.15`, `3 se`, `×2`, `in [0.2, 0.41]`, `report: why` (a relative
    /// band that no percentage gives back exactly is written `0.1234 relative`).
    pub fn label(&self) -> String {
        match self {
            Self::Relative(f) => {
                let percent = f * 100.0;
                if percent / 100.0 == *f {
                    format!("{percent}%")
                } else {
                    format!("{f} relative")
                }
            }
            Self::Absolute(a) => format!("±{a}"),
            Self::StandardErrors(k) => format!("{k} se"),
            Self::Factor(f) => format!("×{f}"),
            Self::Contains { low, high } => format!("in [{low}, {high}]"),
            Self::Report(reason) => format!("report: {reason}"),
        }
    }

    /// A short label for reading (three significant digits), not for reading back.
    pub fn short_label(&self) -> String {
        let g = |v: f64| {
            let s = format!("{v:.3}");
            let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
            if s == "0" && v != 0.0 {
                format!("{v:.2e}")
            } else {
                s
            }
        };
        match self {
            Self::Relative(f) => format!("{}%", g(f * 100.0)),
            Self::Absolute(a) => format!("±{}", number(*a)),
            Self::StandardErrors(k) => format!("{} se", g(*k)),
            Self::Factor(f) => format!("×{}", g(*f)),
            Self::Contains { low, high } => format!("in [{}, {}]", number(*low), number(*high)),
            Self::Report(_) => "report".to_string(),
        }
    }

    /// The reason of a report-only row.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Self::Report(r) => Some(r),
            _ => None,
        }
    }

    /// The tolerance of a [`Tolerance::label`].
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`](crate::DataError::Parse) for any other text.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || {
            Error::Data(DataError::Parse {
                what: "tolerance",
                text: text.to_string(),
            })
        };
        let number = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
        let t = text.trim();
        let tol = if let Some(reason) = t.strip_prefix("report: ") {
            Self::Report(reason.to_string())
        } else if let Some(rest) = t.strip_prefix("in [").and_then(|s| s.strip_suffix(']')) {
            let (low, high) = rest.split_once(", ").ok_or_else(bad)?;
            Self::Contains {
                low: number(low)?,
                high: number(high)?,
            }
        } else if let Some(rest) = t.strip_prefix('×') {
            Self::Factor(number(rest)?)
        } else if let Some(rest) = t.strip_suffix(" se") {
            Self::StandardErrors(number(rest)?)
        } else if let Some(rest) = t.strip_suffix('%') {
            Self::Relative(number(rest)? / 100.0)
        } else if let Some(rest) = t.strip_suffix(" relative") {
            Self::Relative(number(rest)?)
        } else if let Some(rest) = t.strip_prefix('±') {
            Self::Absolute(number(rest)?)
        } else {
            return Err(bad());
        };
        tol.validate().map_err(|_| bad())
    }
}

/// One published number beside ours.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    item: String,
    thesis: f64,
    ours: f64,
    se: f64,
    tolerance: Tolerance,
}

impl ComparisonRow {
    /// What the number is, with its unit.
    pub fn item(&self) -> &str {
        &self.item
    }
    /// The published value.
    pub fn published(&self) -> f64 {
        self.thesis
    }
    /// Our value.
    pub fn ours(&self) -> f64 {
        self.ours
    }
    /// Our standard error (0 for a deterministic number).
    pub fn se(&self) -> f64 {
        self.se
    }
    /// `ours / thesis` (NaN if the thesis's value is 0).
    pub fn ratio(&self) -> f64 {
        if self.thesis == 0.0 {
            f64::NAN
        } else {
            self.ours / self.thesis
        }
    }
    /// The acceptance band.
    pub fn tolerance(&self) -> &Tolerance {
        &self.tolerance
    }
    /// Whether ours is within the band (`None` if there is none).
    pub fn within(&self) -> Option<bool> {
        self.tolerance.within(self.thesis, self.ours, self.se)
    }

    /// How far ours lies from the thesis's value in units of the band: `|r| <= 1` is
    /// within it, `r > 0` means ours is above. `(ours − thesis) / (f |thesis|)`,
    /// `/ a`, `/ (k se)`; `ln(ours / thesis) / ln f` for a factor (ours of the other sign
    /// or 0 is read as 1 % of the thesis's value); for a range, the thesis's value from
    /// the range's middle in half-widths, with the sign of ours. `None` for a report, or
    /// a band of zero width. A sum of squares of these is an objective that scores a model
    /// against a whole table.
    pub fn residual(&self) -> Option<f64> {
        let (t, o) = (self.thesis, self.ours);
        let r = match self.tolerance {
            Tolerance::Relative(f) => (o - t) / (f * t.abs()),
            Tolerance::Absolute(a) => (o - t) / a,
            Tolerance::StandardErrors(k) => (o - t) / (k * self.se),
            Tolerance::Factor(f) => {
                let ratio = o / t;
                let ratio = if ratio > 0.0 { ratio } else { 0.01 };
                ratio.ln() / f.ln()
            }
            Tolerance::Contains { low, high } => (0.5 * (low + high) - t) / (0.5 * (high - low)),
            Tolerance::Report(_) => return None,
        };
        r.is_finite().then_some(r)
    }
}

/// Published numbers beside ours: `item, thesis, ours, se, ratio, tolerance, within`.
///
/// [`Comparison::to_csv`] writes one row per number and [`Comparison::from_csv`] reads it
/// back (numbers in Rust's shortest round-trip form, so values survive bit for bit);
/// [`fmt::Display`] prints the same table for a terminal, marking rows outside their band
/// with `<<`. See the [module example](super).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Comparison {
    rows: Vec<ComparisonRow>,
}

const HEADER: &str = "item,thesis,ours,se,ratio,tolerance,within";

impl Comparison {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a row.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) (`thesis`, `ours`, `se`), [`ConfigError::Negative`](crate::ConfigError::Negative) (`se`, or the
    /// tolerance's parameter), [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`item`) for an empty item.
    pub fn push(
        &mut self,
        item: impl Into<String>,
        thesis: f64,
        ours: f64,
        se: f64,
        tolerance: Tolerance,
    ) -> Result<&mut Self> {
        let item = item.into();
        check::at_least("item", item.trim().len(), 1)?;
        check::finite("thesis", thesis)?;
        check::finite("ours", ours)?;
        check::non_negative("se", se)?;
        self.rows.push(ComparisonRow {
            item,
            thesis,
            ours,
            se,
            tolerance: tolerance.validate()?,
        });
        Ok(self)
    }

    /// Append every row of another table.
    pub fn extend(&mut self, other: Comparison) {
        self.rows.extend(other.rows);
    }

    /// The rows, in the order they were added.
    pub fn rows(&self) -> &[ComparisonRow] {
        &self.rows
    }

    /// Rows with a band that ours misses.
    pub fn outside(&self) -> impl Iterator<Item = &ComparisonRow> {
        self.rows.iter().filter(|r| r.within() == Some(false))
    }

    /// The table as CSV (header line, then one line per row; `ratio` and `within` empty
    /// where undefined).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(HEADER);
        s.push('\n');
        for r in &self.rows {
            let ratio = r.ratio();
            let within = match r.within() {
                Some(true) => "true",
                Some(false) => "false",
                None => "",
            };
            s.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                quote(&r.item),
                r.thesis,
                r.ours,
                r.se,
                if ratio.is_finite() {
                    ratio.to_string()
                } else {
                    String::new()
                },
                quote(&r.tolerance.label()),
                within
            ));
        }
        s
    }

    /// Read a table written by [`Comparison::to_csv`]. `ratio` and `within` are
    /// recomputed and must agree with what the file says.
    ///
    /// # Errors
    ///
    /// [`DataError::Parse`](crate::DataError::Parse) for a missing header, a line with the wrong number of fields, a
    /// number or tolerance that does not parse, or a `ratio`/`within` that disagrees with
    /// the row's values; the errors of [`Comparison::push`].
    pub fn from_csv(text: &str) -> Result<Self> {
        let mut lines = text.lines();
        if lines.next().map(str::trim) != Some(HEADER) {
            return Err(Error::Data(DataError::Parse {
                what: "comparison header",
                text: text.lines().next().unwrap_or("").to_string(),
            }));
        }
        let mut table = Self::new();
        for line in lines.filter(|l| !l.trim().is_empty()) {
            let bad = |what: &'static str| {
                Error::Data(DataError::Parse {
                    what,
                    text: line.to_string(),
                })
            };
            let fields = split_csv(line).ok_or_else(|| bad("comparison row"))?;
            if fields.len() != 7 {
                return Err(bad("comparison row (7 fields)"));
            }
            let num = |s: &str| s.parse::<f64>().map_err(|_| bad("comparison number"));
            let tolerance = Tolerance::parse(&fields[5])?;
            table.push(
                fields[0].clone(),
                num(&fields[1])?,
                num(&fields[2])?,
                num(&fields[3])?,
                tolerance,
            )?;
            let row = table.rows.last().ok_or_else(|| bad("comparison row"))?;
            let ratio_ok = if fields[4].is_empty() {
                !row.ratio().is_finite()
            } else {
                num(&fields[4])? == row.ratio()
            };
            let within_ok = match fields[6].as_str() {
                "" => row.within().is_none(),
                "true" => row.within() == Some(true),
                "false" => row.within() == Some(false),
                _ => false,
            };
            if !(ratio_ok && within_ok) {
                return Err(bad("comparison row (ratio or within disagrees)"));
            }
        }
        Ok(table)
    }

    /// The table in Markdown: item, thesis, ours ± se, ratio, tolerance, within.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("| item | thesis | ours | ratio | tolerance | within |\n");
        s.push_str("|---|---|---|---|---|---|\n");
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                cell(&r.item),
                number(r.thesis),
                with_se(r.ours, r.se),
                ratio_text(r.ratio()),
                cell(&r.tolerance.short_label()),
                match r.within() {
                    Some(true) => "yes",
                    Some(false) => "**no**",
                    None => "–",
                }
            ));
        }
        s
    }
}

/// A Markdown table cell: `|` escaped, line breaks as spaces.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\r', '\n'], " ")
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = self
            .rows
            .iter()
            .map(|r| r.item.chars().count())
            .max()
            .unwrap_or(4)
            .max(4);
        writeln!(
            f,
            "{:<width$}  {:>11}  {:>22}  {:>7}  {:>9}  within",
            "item", "thesis", "ours ± se", "ratio", "tolerance"
        )?;
        for r in &self.rows {
            let mark = match r.within() {
                Some(true) => "yes",
                Some(false) => "no  <<",
                None => "-",
            };
            writeln!(
                f,
                "{:<width$}  {:>11}  {:>22}  {:>7}  {:>9}  {}",
                r.item,
                number(r.thesis),
                with_se(r.ours, r.se),
                ratio_text(r.ratio()),
                r.tolerance.short_label(),
                mark
            )?;
        }
        Ok(())
    }
}

/// Four significant digits, in scientific notation outside `[1e-3, 1e5)`.
fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.3e}")
    }
}

fn with_se(v: f64, se: f64) -> String {
    if se > 0.0 {
        format!("{} ± {}", number(v), number(se))
    } else {
        number(v)
    }
}

fn ratio_text(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.3}")
    } else {
        "-".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_cells_escape_the_column_separator() {
        let mut t = Comparison::new();
        t.push("P(|δ| > b)", 0.5, 0.5, 0.0, Tolerance::report("a | b"))
            .unwrap();
        let md = t.to_markdown();
        let row = md.lines().nth(2).unwrap();
        assert!(row.starts_with("| P(\\|δ\\| > b) |"), "{row}");
        // every unescaped `|` is a column separator: seven of them for six columns
        let separators = row.len() - row.replace('|', "").len() - row.matches("\\|").count();
        assert_eq!(separators, 7, "{row}");
        assert_eq!(md.lines().count(), 3);
    }

    #[test]
    fn csv_round_trip_keeps_every_bit() {
        let mut t = Comparison::new();
        t.push(
            "a, \"quoted\" item",
            0.1 + 0.2,
            0.31 + 1e-17,
            1e-300,
            Tolerance::Relative(0.1),
        )
        .unwrap();
        t.push(
            "zero thesis",
            0.0,
            2.0,
            0.0,
            Tolerance::report("a sign, not a size"),
        )
        .unwrap();
        t.push("factor", 7.19, 8.0, 0.5, Tolerance::Factor(2.0))
            .unwrap();
        t.push(
            "one path",
            0.44,
            0.31,
            0.0,
            Tolerance::Contains {
                low: 0.2,
                high: 0.41,
            },
        )
        .unwrap();
        t.push("pp", 91.0, 85.0, 2.0, Tolerance::Absolute(10.0))
            .unwrap();
        t.push("se", 93.0, 80.0, 2.0, Tolerance::StandardErrors(3.0))
            .unwrap();
        let back = Comparison::from_csv(&t.to_csv()).unwrap();
        assert_eq!(back, t);
        let within: Vec<_> = t.rows().iter().map(|r| r.within()).collect();
        assert_eq!(
            within,
            [
                Some(true),
                None,
                Some(true),
                Some(false),
                Some(true),
                Some(false)
            ]
        );
        assert_eq!(t.outside().count(), 2);
    }

    #[test]
    fn residuals_are_one_at_the_band_edge() {
        let mut t = Comparison::new();
        t.push("rel", 10.0, 11.0, 0.0, Tolerance::Relative(0.1))
            .unwrap();
        t.push("abs", 93.0, 83.0, 0.0, Tolerance::Absolute(10.0))
            .unwrap();
        t.push("se", 1.0, 1.6, 0.2, Tolerance::StandardErrors(3.0))
            .unwrap();
        t.push("factor", 10.0, 5.0, 0.0, Tolerance::Factor(2.0))
            .unwrap();
        t.push(
            "range",
            0.41,
            0.3,
            0.0,
            Tolerance::Contains {
                low: 0.21,
                high: 0.41,
            },
        )
        .unwrap();
        t.push("report", 1.0, 2.0, 0.0, Tolerance::report("why"))
            .unwrap();
        let r: Vec<Option<f64>> = t.rows().iter().map(ComparisonRow::residual).collect();
        for (got, want) in r.iter().zip([1.0, -1.0, 1.0, -1.0, -1.0]) {
            assert!((got.unwrap() - want).abs() < 1e-12, "{r:?}");
        }
        assert_eq!(r[5], None);
        // within exactly when |r| <= 1 (up to rounding at the edge)
        for row in t.rows().iter().take(5) {
            let inside = row.residual().unwrap().abs() <= 1.0 + 1e-12;
            assert_eq!(row.within(), Some(inside), "{}", row.item());
        }
    }

    #[test]
    fn factor_is_two_sided_and_needs_one_sign() {
        let f = Tolerance::Factor(2.0);
        assert_eq!(f.within(10.0, 5.0, 0.0), Some(true));
        assert_eq!(f.within(10.0, 20.0, 0.0), Some(true));
        assert_eq!(f.within(10.0, 4.9, 0.0), Some(false));
        assert_eq!(f.within(10.0, 20.1, 0.0), Some(false));
        assert_eq!(f.within(10.0, 0.0, 0.0), Some(false));
        assert_eq!(f.within(10.0, -10.0, 0.0), Some(false));
        assert_eq!(f.within(0.0, 0.0, 0.0), Some(false));
    }

    #[test]
    fn corrupted_csv_is_a_named_error() {
        let mut t = Comparison::new();
        t.push("x", 1.0, 1.05, 0.0, Tolerance::Relative(0.1))
            .unwrap();
        let good = t.to_csv();
        for bad in [
            good.replace("item,", "name,"),
            good.replace("true", "false"),
            good.replace("1.05", "abc"),
            good.replace("10%", "ten percent"),
            good.replace("\nx,", "\n\"x,"),
            format!("{good}y,1,2\n"),
        ] {
            assert!(
                matches!(
                    Comparison::from_csv(&bad),
                    Err(Error::Data(DataError::Parse { .. }))
                ),
                "{bad}"
            );
        }
    }

    #[test]
    fn bad_rows_are_refused() {
        let mut t = Comparison::new();
        let why = || Tolerance::report("why");
        assert!(t.push("", 1.0, 1.0, 0.0, why()).is_err());
        assert!(t.push("x", f64::NAN, 1.0, 0.0, why()).is_err());
        assert!(t.push("x", 1.0, 1.0, -1.0, why()).is_err());
        assert!(t.push("x", 1.0, 1.0, 0.0, Tolerance::report(" ")).is_err());
        assert!(t.push("x", 1.0, 1.0, 0.0, Tolerance::Factor(0.5)).is_err());
        assert!(t
            .push(
                "x",
                1.0,
                1.0,
                0.0,
                Tolerance::Contains {
                    low: 2.0,
                    high: 1.0
                }
            )
            .is_err());
        assert!(t
            .push("x", 1.0, 1.0, 0.0, Tolerance::Relative(-0.1))
            .is_err());
        assert!(t.rows().is_empty());
    }
}
