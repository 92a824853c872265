use crate::error::{ConfigError, DataError};
use core::fmt;

use crate::csv_field::{quote, split_csv};
use crate::error::{check, Error, Result};

/// The acceptance band of one published number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// `|ours − thesis| <= f |thesis|` (`f = 0.1` is "within 10 %").
    Relative(f64),
    /// `|ours − thesis| <= a`, in the unit of the row (percentage points for a percentage).
    Absolute(f64),
    /// `|ours − thesis| <= k se`, `se` our standard error.
    StandardErrors(f64),
    /// `ours <= thesis + k se`: at most the published value, up to `k` standard errors.
    AtMost(f64),
    /// Reported beside the thesis, with no acceptance band.
    Report,
}

impl Tolerance {
    fn validate(self) -> Result<Self> {
        match self {
            Self::Relative(v) | Self::Absolute(v) | Self::StandardErrors(v) | Self::AtMost(v) => {
                check::non_negative("tolerance", v)?;
            }
            Self::Report => {}
        }
        Ok(self)
    }

    /// Whether `ours` (standard error `se`) is within the band around `thesis`; `None` for
    /// [`Tolerance::Report`].
    pub fn within(&self, thesis: f64, ours: f64, se: f64) -> Option<bool> {
        let off = (ours - thesis).abs();
        match *self {
            Self::Relative(f) => Some(off <= f * thesis.abs()),
            Self::Absolute(a) => Some(off <= a),
            Self::StandardErrors(k) => Some(off <= k * se),
            Self::AtMost(k) => Some(ours <= thesis + k * se),
            Self::Report => None,
        }
    }

    /// The label written to tables and CSV files, read back by [`Tolerance::parse`]:
    /// `10%`, `±0.15`, `3 se`, `<=+2 se`, `-`.
    pub fn label(&self) -> String {
        match *self {
            Self::Relative(f) => format!("{}%", f * 100.0),
            Self::Absolute(a) => format!("±{a}"),
            Self::StandardErrors(k) => format!("{k} se"),
            Self::AtMost(k) => format!("<=+{k} se"),
            Self::Report => "-".to_string(),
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
        match *self {
            Self::Relative(f) => format!("{}%", g(f * 100.0)),
            Self::Absolute(a) => format!("±{}", number(a)),
            Self::StandardErrors(k) => format!("{} se", g(k)),
            Self::AtMost(k) => format!("<=+{} se", g(k)),
            Self::Report => "-".to_string(),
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
        let tol = if t == "-" {
            Self::Report
        } else if let Some(rest) = t.strip_prefix("<=+").and_then(|s| s.strip_suffix(" se")) {
            Self::AtMost(number(rest)?)
        } else if let Some(rest) = t.strip_suffix(" se") {
            Self::StandardErrors(number(rest)?)
        } else if let Some(rest) = t.strip_suffix('%') {
            Self::Relative(number(rest)? / 100.0)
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
    pub fn thesis(&self) -> f64 {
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
    pub fn tolerance(&self) -> Tolerance {
        self.tolerance
    }
    /// Whether ours is within the band (`None` if there is none).
    pub fn within(&self) -> Option<bool> {
        self.tolerance.within(self.thesis, self.ours, self.se)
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
        if item.trim().is_empty() {
            return Err(Error::Config(ConfigError::TooFew {
                name: "item",
                value: 0,
                min: 1,
            }));
        }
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
                r.item,
                number(r.thesis),
                with_se(r.ours, r.se),
                ratio_text(r.ratio()),
                r.tolerance.short_label(),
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
        t.push("zero thesis", 0.0, 2.0, 0.0, Tolerance::Report)
            .unwrap();
        t.push("at most", 7.19, 8.0, 0.5, Tolerance::AtMost(2.0))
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
            [Some(true), None, Some(true), Some(true), Some(false)]
        );
        assert_eq!(t.outside().count(), 1);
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
        assert!(t.push("", 1.0, 1.0, 0.0, Tolerance::Report).is_err());
        assert!(t.push("x", f64::NAN, 1.0, 0.0, Tolerance::Report).is_err());
        assert!(t.push("x", 1.0, 1.0, -1.0, Tolerance::Report).is_err());
        assert!(t
            .push("x", 1.0, 1.0, 0.0, Tolerance::Relative(-0.1))
            .is_err());
        assert!(t.rows().is_empty());
    }
}
