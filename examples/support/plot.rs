//! The examples' SVG figures (plotters), in one look: line plots and step histograms
//! ([`line_figure`]), shaded 2-D densities with a colour bar ([`heatmap_figure`],
//! [`heatmap_figure_with`]) and boxplots ([`boxplot_figure`]).
//!
//! Every axis goes through [`Axis`]: the unit in the label's final parentheses gets the SI
//! prefix that puts the largest value between 0.1 and 1000 (`δ (m)` over ±3×10⁻⁴ is drawn
//! as `δ (µm)` over ±300; `0.0003 mm` becomes `300 nm`), compound or unknown units keep
//! their text and get a power-of-ten factor instead (`(×10⁻³ …)`), and the ticks are plain
//! numbers with the same decimals along the axis. Legends show each series in its own
//! style and sit in a corner no curve passes through, or beside the plot when there is
//! none. Sizes are for a journal column: large text, thick lines.

use std::path::Path;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::Error;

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

/// Canvas of a line figure or boxplot (pixels, before a legend column).
const SIZE: (u32, u32) = (900, 600);
/// Canvas of a heat map, colour bar included.
const HEAT_SIZE: (u32, u32) = (820, 660);
const TITLE_FONT: f64 = 24.0;
const DESC_FONT: f64 = 23.0;
const TICK_FONT: f64 = 21.0;
const LEGEND_FONT: f64 = 20.0;
const MARGIN: u32 = 16;
/// Dash and gap of a [`Style::Dashed`] line, in pixels.
const DASH: (u32, u32) = (10, 6);
const SOLID_WIDTH: u32 = 3;
const DASHED_WIDTH: u32 = 2;
const DOT_RADIUS: i32 = 3;
/// Width of a [`Style::Thin`] line and half-size of a [`Style::Marks`] cross, in pixels.
const THIN_WIDTH: u32 = 1;
const MARK_SIZE: i32 = 7;
/// At most this many ticks on an axis (the spacing is a 1, 2 or 5 times a power of ten).
const MAX_TICKS: usize = 12;

/// Width of `text` at font size `size` in pixels, estimated for sans-serif (the SVG carries
/// no font, so the viewer's is used; the estimate errs wide).
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * 0.58 * size
}

/// A number as a plain decimal (never exponent form) with at most four significant digits.
pub fn tick(v: &f64) -> String {
    let a = v.abs();
    // Rounding leaves ticks such as -5.6e-17 where 0 is meant.
    if !a.is_finite() {
        return format!("{v}");
    }
    if a < 1e-14 {
        return "0".into();
    }
    let d = (3 - a.log10().floor() as i32).clamp(0, 15) as usize;
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

// ---------------------------------------------------------------------------------------
// Axes: SI prefixes, ticks
// ---------------------------------------------------------------------------------------

/// SI prefixes the axes choose from, by power of ten.
const PREFIXES: [(i32, &str); 7] = [
    (-9, "n"),
    (-6, "µ"),
    (-3, "m"),
    (0, ""),
    (3, "k"),
    (6, "M"),
    (9, "G"),
];

/// Prefixes read from a caller's unit (also the Greek mu and `u` for micro, `c`, `p`).
const READ_PREFIXES: [(&str, i32); 10] = [
    ("p", -12),
    ("n", -9),
    ("µ", -6),
    ("μ", -6),
    ("u", -6),
    ("m", -3),
    ("c", -2),
    ("k", 3),
    ("M", 6),
    ("G", 9),
];

/// Units that take a prefix.
const BASE_UNITS: [&str; 9] = ["m", "s", "N", "rad", "Hz", "Pa", "J", "W", "N·m"];

/// A prefixed unit inside a label's unit text: `before + prefix + base + after`; the value
/// scales as `(10^exp)^power` (`power` −1 when the unit is in a denominator).
struct PrefixedUnit {
    before: String,
    exp: i32,
    base: &'static str,
    after: String,
    power: i32,
}

/// `mm` → (−3, "m"), `s` → (0, "s"); `None` for anything that is not a prefixed base unit.
fn parse_prefixed(text: &str) -> Option<(i32, &'static str)> {
    if let Some(b) = BASE_UNITS.iter().find(|b| **b == text) {
        return Some((0, b));
    }
    READ_PREFIXES.iter().find_map(|(p, e)| {
        let rest = text.strip_prefix(p)?;
        BASE_UNITS.iter().find(|b| **b == rest).map(|b| (*e, *b))
    })
}

/// A unit text that is one token (no spaces, parentheses or `=`).
fn is_token(text: &str) -> bool {
    !text.is_empty()
        && !text
            .chars()
            .any(|c| c.is_whitespace() || matches!(c, '(' | ')' | '=' | ','))
}

/// Where the prefix of `unit` goes, for the forms `u`, `u/v`, `1/u`, `1/u/v`, `1/(u/v)`
/// and `s/u` (a density of a velocity), with `u` a prefixed base unit.
fn parse_unit(unit: &str) -> Option<PrefixedUnit> {
    let make = |before: &str, part: &str, after: &str, power| {
        parse_prefixed(part).map(|(exp, base)| PrefixedUnit {
            before: before.to_string(),
            exp,
            base,
            after: after.to_string(),
            power,
        })
    };
    if !is_token(unit) && !unit.starts_with("1/(") {
        return None;
    }
    if let Some(rest) = unit.strip_prefix("1/") {
        if let Some(inner) = rest.strip_prefix('(').and_then(|r| r.strip_suffix(')')) {
            let (num, den) = inner.split_once('/')?;
            return is_token(den)
                .then(|| make("1/(", num, &format!("/{den})"), -1))
                .flatten();
        }
        return match rest.split_once('/') {
            None => make("1/", rest, "", -1),
            Some((num, den)) if is_token(den) => make("1/", num, &format!("/{den}"), -1),
            Some(_) => None,
        };
    }
    match unit.split_once('/') {
        None => make("", unit, "", 1),
        Some(("s", den)) => make("s/", den, "", -1),
        Some((num, den)) if is_token(den) => make("", num, &format!("/{den}"), 1),
        Some(_) => None,
    }
}

/// The label's name and the unit in its final parentheses (`"δ (mm)"` → `("δ", "mm")`).
fn split_unit(label: &str) -> Option<(&str, &str)> {
    let body = label.strip_suffix(')')?;
    let mut depth = 0usize;
    for (i, c) in body.char_indices().rev() {
        match c {
            ')' => depth += 1,
            '(' if depth == 0 => return Some((body[..i].trim_end(), &body[i + 1..])),
            '(' => depth -= 1,
            _ => {}
        }
    }
    None
}

/// `10ⁿ` with superscript digits.
fn power_of_ten(n: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits: String = n
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("10{}{digits}", if n < 0 { "⁻" } else { "" })
}

/// The factor to multiply an axis's values by and the label to show with them, for values
/// up to `max_abs` in size: unchanged when `max_abs` is in [0.1, 1000), zero or not
/// finite; otherwise the unit without prefix if that puts it in [0.1, 1000), else the SI
/// prefix that puts it in [1, 1000); a label without a unit that takes a prefix (`μ`,
/// `η1 (%)`, compound units) is kept for `max_abs` in [10⁻³, 10⁵) (plain ticks) and gets a
/// factor `×10ⁿ` (n a multiple of 3) written into it beyond.
pub fn si_scale(label: &str, max_abs: f64) -> (f64, String) {
    if !(max_abs.is_finite() && max_abs > 0.0) || (0.1..1000.0).contains(&max_abs) {
        return (1.0, label.to_string());
    }
    let engineering = |v: f64| 3 * (v.log10() / 3.0).floor() as i32;
    if let Some((name, unit)) = split_unit(label) {
        if let Some(u) = parse_unit(unit) {
            // max_abs in base units (to the power the unit appears with)
            let base = max_abs * 10f64.powi(u.exp * u.power);
            // the unprefixed unit when it reads well, else the engineering prefix
            let e = if (0.1..1000.0).contains(&base) {
                0
            } else {
                engineering(base) * u.power
            };
            if let Some((_, p)) = PREFIXES.iter().find(|(k, _)| *k == e) {
                let factor = 10f64.powi((u.exp - e) * u.power);
                let unit = format!("{}{p}{}{}", u.before, u.base, u.after);
                return (factor, format!("{name} ({unit})"));
            }
        }
        if (1e-3..1e5).contains(&max_abs) {
            return (1.0, label.to_string());
        }
        let n = engineering(max_abs);
        return (
            10f64.powi(-n),
            format!("{name} (×{} {unit})", power_of_ten(n)),
        );
    }
    if (1e-3..1e5).contains(&max_abs) {
        return (1.0, label.to_string());
    }
    let n = engineering(max_abs);
    let sep = if label.is_empty() { "" } else { " " };
    (
        10f64.powi(-n),
        format!("{label}{sep}(×{})", power_of_ten(n)),
    )
}

/// One drawn axis: the range (already multiplied by `factor`), the label with the unit
/// [`si_scale`] chose, the ticks and their decimals.
pub struct Axis {
    /// Multiplies the data to give the drawn values.
    pub factor: f64,
    /// The label with the chosen unit.
    pub label: String,
    /// Drawn range.
    pub range: (f64, f64),
    /// Tick positions (drawn values), at multiples of `step`.
    pub ticks: Vec<f64>,
    /// Tick spacing.
    pub step: f64,
    /// Decimals of every tick label.
    pub decimals: usize,
    /// A logarithmic axis: the drawn values are `log₁₀` of the data, ticked at decades
    /// and labelled `10ⁿ` ([`Axis::log10`]).
    pub log: bool,
}

impl Axis {
    /// The axis for data over `lo..hi` with about `target` ticks.
    pub fn new(label: &str, lo: f64, hi: f64, target: usize) -> Self {
        let (factor, label) = si_scale(label, lo.abs().max(hi.abs()));
        let (lo, hi) = (lo * factor, hi * factor);
        let span = hi - lo;
        let (ticks, step) = if span.is_finite() && span > 0.0 {
            let raw = span / target.max(1) as f64;
            let mag = 10f64.powf(raw.log10().floor());
            let step = [1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .map(|m| m * mag)
                .find(|s| span / s <= target.max(1) as f64 + 1e-9)
                .unwrap_or(10.0 * mag);
            let (first, last) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
            let n = ((last - first) as usize + 1).min(MAX_TICKS);
            ((0..n).map(|k| (first + k as f64) * step).collect(), step)
        } else {
            (vec![lo], 1.0)
        };
        let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
        Self {
            factor,
            label,
            range: (lo, hi),
            ticks,
            step,
            decimals,
            log: false,
        }
    }

    /// A logarithmic axis for positive data over `lo..hi`: drawn in `log₁₀`, from the decade
    /// at or below `lo` to the one at or above `hi`, ticked at every decade (every second or
    /// fifth when there are many) and labelled `10ⁿ`; the label is kept as given (no
    /// prefix: the ticks carry the powers).
    pub fn log10(label: &str, lo: f64, hi: f64) -> Self {
        let (a, b) = if lo > 0.0 && hi >= lo && hi.is_finite() {
            (
                lo.log10().floor(),
                hi.log10().ceil().max(lo.log10().floor() + 1.0),
            )
        } else {
            (0.0, 1.0)
        };
        let step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .find(|s| (b - a) / s <= 8.0)
            .unwrap_or(10.0);
        let first = (a / step).ceil();
        let n = (((b / step).floor() - first) as usize + 1).min(MAX_TICKS);
        Self {
            factor: 1.0,
            label: label.to_string(),
            range: (a, b),
            ticks: (0..n).map(|k| (first + k as f64) * step).collect(),
            step,
            decimals: 0,
            log: true,
        }
    }

    /// The text of the tick at `v` (a drawn value).
    pub fn text(&self, v: f64) -> String {
        if self.log {
            return power_of_ten(v.round() as i32);
        }
        let v = if v.abs() < 1e-6 * self.step { 0.0 } else { v };
        format!("{v:.*}", self.decimals)
    }

    /// The widest tick text, in pixels at the tick font.
    fn widest(&self) -> f64 {
        self.ticks
            .iter()
            .map(|&v| text_width(&self.text(v), TICK_FONT))
            .fold(0.0, f64::max)
    }
}

// ---------------------------------------------------------------------------------------
// Series and legend
// ---------------------------------------------------------------------------------------

/// Line style of a [`Series`].
#[derive(Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// Dots at the points, no line.
    Points,
    /// A thin solid line (1 px), for long oscillating paths whose thick line is a band.
    Thin,
    /// Crosses at the points, no line (values to compare with beside dots of ours).
    Marks,
}

/// One plotted curve.
#[derive(Clone)]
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

    /// Dots at `x`, `y` (values to compare with, such as the thesis's).
    pub fn points(label: &str, x: &[f64], y: &[f64], colour: usize) -> Self {
        Self::line(label, x, y, colour).styled(Style::Points)
    }

    /// The same curve with another style.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// Histogram densities as a step outline over the bin `edges` (`densities.len() + 1`
    /// edges), over the occupied bins only (from the first to the last non-zero one), closed
    /// down to zero at both ends. Mismatched lengths give an empty series.
    pub fn steps(label: &str, edges: &[f64], densities: &[f64], colour: usize) -> Self {
        let mut points = Vec::new();
        if edges.len() == densities.len() + 1 {
            let occupied = |d: &f64| *d != 0.0;
            let first = densities.iter().position(occupied).unwrap_or(0);
            let last = densities
                .iter()
                .rposition(occupied)
                .unwrap_or(densities.len().saturating_sub(1));
            if !densities.is_empty() {
                points.push((edges[first], 0.0));
                for (i, d) in densities.iter().enumerate().take(last + 1).skip(first) {
                    points.push((edges[i], *d));
                    points.push((edges[i + 1], *d));
                }
                points.push((edges[last + 1], 0.0));
            }
        }
        Self {
            label: label.to_string(),
            points,
            style: Style::Solid,
            colour,
        }
    }

    fn rgb(&self) -> RGBColor {
        COLOURS[self.colour % COLOURS.len()]
    }

    /// The finite points, multiplied by the axes' factors.
    fn drawn(&self, fx: f64, fy: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(move |&(x, y)| (x * fx, y * fy))
    }
}

/// A plot area in pixels and the drawn ranges it shows, to place a legend.
struct PlotBox {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl PlotBox {
    fn pixel(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            self.left + (x - self.x.0) / (self.x.1 - self.x.0) * (self.right - self.left),
            self.bottom - (y - self.y.0) / (self.y.1 - self.y.0) * (self.bottom - self.top),
        )
    }
}

/// Whether the segment `a`–`b` meets the rectangle `[x0, y0, x1, y1]` (Liang–Barsky).
fn segment_meets(a: (f64, f64), b: (f64, f64), r: [f64; 4]) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r[0]),
        (dx, r[2] - a.0),
        (-dy, a.1 - r[1]),
        (dy, r[3] - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t1 {
                    return false;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return false;
                }
                t1 = t1.min(t);
            }
        }
    }
    true
}

/// The legend's entries (series with a label) and its size in pixels.
struct Legend<'a> {
    entries: Vec<&'a Series>,
    width: f64,
    height: f64,
}

const SWATCH: f64 = 40.0;
const LEGEND_ROW: f64 = LEGEND_FONT * 1.45;

impl<'a> Legend<'a> {
    fn new(series: &'a [Series]) -> Self {
        let entries: Vec<&Series> = series.iter().filter(|s| !s.label.is_empty()).collect();
        let text = entries
            .iter()
            .map(|s| text_width(&s.label, LEGEND_FONT))
            .fold(0.0, f64::max);
        Self {
            width: 12.0 + SWATCH + 10.0 + text + 12.0,
            height: entries.len() as f64 * LEGEND_ROW + 12.0,
            entries,
        }
    }

    /// The first corner of the plot area (upper right, upper left, lower right, lower left)
    /// that no drawn series passes through, as the legend's top-left pixel.
    fn free_corner(&self, plot: &PlotBox, series: &[Series], f: (f64, f64)) -> Option<(f64, f64)> {
        let inset = 10.0;
        let (l, r) = (plot.left + inset, plot.right - inset - self.width);
        let (t, b) = (plot.top + inset, plot.bottom - inset - self.height);
        if r < l || b < t {
            return None;
        }
        [(r, t), (l, t), (r, b), (l, b)]
            .into_iter()
            .find(|&(x, y)| {
                let pad = 4.0;
                let rect = [
                    x - pad,
                    y - pad,
                    x + self.width + pad,
                    y + self.height + pad,
                ];
                !series.iter().any(|s| {
                    let pts: Vec<(f64, f64)> = s.drawn(f.0, f.1).map(|p| plot.pixel(p)).collect();
                    match s.style {
                        Style::Points | Style::Marks => {
                            pts.iter().any(|&p| segment_meets(p, p, rect))
                        }
                        _ if pts.len() == 1 => segment_meets(pts[0], pts[0], rect),
                        _ => pts.windows(2).any(|w| segment_meets(w[0], w[1], rect)),
                    }
                })
            })
    }

    /// Draw the legend with its top-left corner at `(x, y)`, each swatch in its series'
    /// style.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): (f64, f64),
    ) -> Result<(), Error>
    where
        DB::ErrorType: 'static,
    {
        let (x, y) = (x.round() as i32, y.round() as i32);
        root.draw(&Rectangle::new(
            [(x, y), (x + self.width as i32, y + self.height as i32)],
            WHITE.mix(0.9).filled(),
        ))?;
        root.draw(&Rectangle::new(
            [(x, y), (x + self.width as i32, y + self.height as i32)],
            RGBColor(120, 120, 120).stroke_width(1),
        ))?;
        let font = ("sans-serif", LEGEND_FONT)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (k, s) in self.entries.iter().enumerate() {
            let cy = y + (6.0 + (k as f64 + 0.5) * LEGEND_ROW) as i32;
            let sx = x + 12;
            let sw = SWATCH as i32;
            let colour = s.rgb();
            match s.style {
                Style::Solid | Style::Thin => {
                    let width = if s.style == Style::Thin {
                        THIN_WIDTH + 1
                    } else {
                        SOLID_WIDTH
                    };
                    root.draw(&PathElement::new(
                        vec![(sx, cy), (sx + sw, cy)],
                        colour.stroke_width(width),
                    ))?;
                }
                Style::Marks => {
                    root.draw(&Cross::new(
                        (sx + sw / 2, cy),
                        MARK_SIZE,
                        colour.stroke_width(DASHED_WIDTH),
                    ))?;
                }
                Style::Dashed => {
                    let mut a = sx;
                    while a < sx + sw {
                        let b = (a + DASH.0 as i32).min(sx + sw);
                        root.draw(&PathElement::new(
                            vec![(a, cy), (b, cy)],
                            colour.stroke_width(DASHED_WIDTH),
                        ))?;
                        a = b + DASH.1 as i32;
                    }
                }
                Style::Points => {
                    root.draw(&Circle::new(
                        (sx + sw / 2, cy),
                        DOT_RADIUS + 1,
                        colour.filled(),
                    ))?;
                }
            }
            root.draw_text(&s.label, &font, (sx + sw + 10, cy))?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Frames
// ---------------------------------------------------------------------------------------

/// The height the caption takes at the top of a figure.
fn caption_height(caption: &str) -> u32 {
    if caption.is_empty() {
        MARGIN
    } else {
        MARGIN + (TITLE_FONT * 1.4) as u32 + 8
    }
}

/// The caption at the top of `root`, shrunk to fit its width; the height it takes
/// ([`caption_height`]).
fn draw_caption<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
) -> Result<u32, Error>
where
    DB::ErrorType: 'static,
{
    if !caption.is_empty() {
        let width = root.dim_in_pixel().0 as f64 - 2.0 * MARGIN as f64;
        let size = TITLE_FONT.min(width / (caption.chars().count() as f64 * 0.58));
        let style = ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(
            caption,
            &style,
            (root.dim_in_pixel().0 as i32 / 2, MARGIN as i32),
        )?;
    }
    Ok(caption_height(caption))
}

/// Space left of the plot for the y ticks and the y label.
fn y_area(axis: &Axis) -> u32 {
    (axis.widest() + 14.0 + DESC_FONT * 1.5) as u32
}

/// Space below the plot for the x ticks and the x label.
const X_AREA: u32 = (TICK_FONT * 1.5 + DESC_FONT * 1.6) as u32 + 10;

/// Space right of the plot for half the last x tick's text.
fn right_margin(axis: &Axis) -> u32 {
    let last = axis
        .ticks
        .last()
        .map_or(0.0, |&v| text_width(&axis.text(v), TICK_FONT));
    (last / 2.0 + 8.0).max(MARGIN as f64 + 6.0) as u32
}

/// A linear axis of drawn values with its ticks where [`Axis`] puts them (the grid lines
/// at the ticks only).
#[derive(Clone)]
struct Ticked {
    range: (f64, f64),
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(range: (f64, f64), ticks: Vec<f64>) -> Self {
        Self { range, ticks }
    }
}

impl From<&Axis> for Ticked {
    fn from(a: &Axis) -> Self {
        Self::new(a.range, a.ticks.clone())
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = self.range;
        if b == a {
            return (limit.0 + limit.1) / 2;
        }
        let t = ((v - a) / (b - a)).clamp(-10.0, 11.0);
        limit.0 + (f64::from(limit.1 - limit.0) * t).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.0..self.range.1
    }
}

/// The coordinates of every figure.
type Plane = Cartesian2d<Ticked, Ticked>;

/// Ticks, grid and labels of a figure's axes, in the one style.
fn mesh_style<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Plane>,
    (xlabel, xtext): (&str, &dyn Fn(&f64) -> String),
    (ylabel, ytext): (&str, &dyn Fn(&f64) -> String),
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(xtext)
        .y_label_formatter(ytext)
        .label_style(("sans-serif", TICK_FONT).into_font().color(&BLACK))
        .axis_desc_style(("sans-serif", DESC_FONT).into_font().color(&BLACK))
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .set_all_tick_mark_size(6)
        .draw()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Line figures
// ---------------------------------------------------------------------------------------

/// The finite x and y ranges of the series' points.
fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for (x, y) in s.drawn(1.0, 1.0) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    ((x0, x1), (y0, y1))
}

/// `a..b` widened by `pad` of its width on each side, or around `a` when empty.
fn widen(a: f64, b: f64, pad: f64) -> (f64, f64) {
    if !(a.is_finite() && b.is_finite()) {
        (0.0, 1.0)
    } else if b - a <= f64::EPSILON * a.abs().max(1e-300) {
        let w = a.abs().max(1e-12) * 0.1;
        (a - w, b + w)
    } else {
        (a - pad * (b - a), b + pad * (b - a))
    }
}

/// The x and y ranges the axes of `series` span: the points drawn, the y range including 0
/// when `from_zero` (and starting there when the data do).
fn line_ranges(series: &[Series], from_zero: bool) -> ((f64, f64), (f64, f64)) {
    let ((x0, x1), (data_y0, y1)) = bounds(series);
    let x = widen(x0, x1, 0.0);
    let y = if from_zero {
        let (y0, y1) = widen(data_y0.min(0.0), y1, 0.05);
        // densities and spreads: the axis starts at 0 when the data do
        (if data_y0 >= 0.0 { 0.0 } else { y0 }, y1)
    } else {
        widen(data_y0, y1, 0.05)
    };
    (x, y)
}

/// The plot area of a line chart of `size` pixels with these axes and caption.
fn plot_box((w, h): (u32, u32), caption: &str, xa: &Axis, ya: &Axis) -> PlotBox {
    PlotBox {
        left: (MARGIN + y_area(ya)) as f64,
        right: (w - right_margin(xa)) as f64,
        top: caption_height(caption) as f64,
        bottom: (h - MARGIN - X_AREA) as f64,
        x: xa.range,
        y: ya.range,
    }
}

/// Draw `series` on the axes `xa`, `ya` in `area`, under `caption`, leaving `column`
/// pixels free on the right (for a legend beside the plot).
fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    (xa, ya): (&Axis, &Axis),
    series: &[Series],
    column: u32,
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    let top = draw_caption(area, caption)?;
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(MARGIN)
        .margin_left(MARGIN)
        .margin_right(right_margin(xa) + column)
        .x_label_area_size(X_AREA)
        .y_label_area_size(y_area(ya))
        .build_cartesian_2d(Ticked::from(xa), Ticked::from(ya))?;
    mesh_style(
        &mut chart,
        (&xa.label, &|v| xa.text(*v)),
        (&ya.label, &|v| ya.text(*v)),
    )?;
    draw_series(&mut chart, series, (xa.factor, ya.factor))
}

/// Draw each series in its style on `chart`, the values times the factors `f`.
fn draw_series<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Plane>,
    series: &[Series],
    f: (f64, f64),
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    for s in series {
        let colour = s.rgb();
        let pts: Vec<(f64, f64)> = s.drawn(f.0, f.1).collect();
        match s.style {
            Style::Solid => {
                chart.draw_series(LineSeries::new(pts, colour.stroke_width(SOLID_WIDTH)))?;
            }
            Style::Thin => {
                chart.draw_series(LineSeries::new(pts, colour.stroke_width(THIN_WIDTH)))?;
            }
            Style::Dashed => {
                chart.draw_series(DashedLineSeries::new(
                    pts,
                    DASH.0,
                    DASH.1,
                    colour.stroke_width(DASHED_WIDTH),
                ))?;
            }
            Style::Points => {
                chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, DOT_RADIUS, colour.filled())),
                )?;
            }
            Style::Marks => {
                chart.draw_series(
                    pts.into_iter()
                        .map(|p| Cross::new(p, MARK_SIZE, colour.stroke_width(DASHED_WIDTH))),
                )?;
            }
        }
    }
    Ok(())
}

/// Curves on one pair of axes, as SVG; the axes span the points drawn (the y-range
/// includes 0 when `from_zero`), with SI prefixes per axis ([`Axis`]) and a legend in a free
/// corner or beside the plot.
pub fn line_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    from_zero: bool,
) -> Result<(), Error> {
    let ((x0, x1), (y0, y1)) = line_ranges(series, from_zero);
    let xa = Axis::new(xlabel, x0, x1, 8);
    let ya = Axis::new(ylabel, y0, y1, 6);
    draw_line_figure(path, caption, (&xa, &ya), series)
}

/// [`line_figure`] with a logarithmic y axis ([`Axis::log10`]): points with `y <= 0` are
/// left out, the axis spans the decades of the rest.
pub fn line_figure_log_y(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<(), Error> {
    let logged: Vec<Series> = series
        .iter()
        .map(|s| Series {
            points: s
                .points
                .iter()
                .map(|&(x, y)| (x, if y > 0.0 { y.log10() } else { f64::NAN }))
                .collect(),
            ..s.clone()
        })
        .collect();
    let ((x0, x1), (y0, y1)) = line_ranges(&logged, false);
    let xa = Axis::new(xlabel, x0, x1, 8);
    let ya = Axis::log10(ylabel, 10f64.powf(y0), 10f64.powf(y1));
    draw_line_figure(path, caption, (&xa, &ya), &logged)
}

/// A line figure on the axes `xa`, `ya`, its legend in a free corner or beside the plot.
fn draw_line_figure(
    path: &Path,
    caption: &str,
    (xa, ya): (&Axis, &Axis),
    series: &[Series],
) -> Result<(), Error> {
    let legend = Legend::new(series);
    let plot = plot_box(SIZE, caption, xa, ya);
    let f = (xa.factor, ya.factor);
    let corner = if legend.entries.is_empty() {
        None
    } else {
        legend.free_corner(&plot, series, f)
    };
    let column = if legend.entries.is_empty() || corner.is_some() {
        0
    } else {
        legend.width as u32 + 12
    };
    let (w, h) = SIZE;
    let root = SVGBackend::new(path, (w + column, h)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_lines(&root, caption, (xa, ya), series, column)?;
    let right = right_margin(xa) as f64;
    match corner {
        Some(at) => legend.draw(&root, at)?,
        None if column > 0 => legend.draw(&root, (plot.right + right, plot.top))?,
        None => {}
    }
    root.present()?;
    Ok(())
}

/// One panel of a [`panel_figure`]: its title and its curves.
pub struct Panel {
    /// Title above the panel (states what differs between panels).
    pub title: String,
    /// The curves.
    pub series: Vec<Series>,
}

/// The layout of a [`panel_figure`].
#[derive(Clone, Copy)]
pub struct Layout {
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Size of one panel in pixels.
    pub panel: (u32, u32),
    /// One y range for every panel (else each panel spans its own points).
    pub shared_y: bool,
    /// The y ranges include 0, as in [`line_figure`].
    pub from_zero: bool,
}

/// Small multiples: `panels` in rows of `layout.columns`, each drawn as a [`line_figure`]
/// under its own title, all on the same x range (and the same y range when
/// `layout.shared_y`), one caption over the grid. Each panel's legend (its labelled
/// series) sits in a free corner of the panel when every panel has one; else one legend of
/// the distinct labels of all panels sits in a column to the right of the grid.
pub fn panel_figure(
    path: &Path,
    caption: &str,
    (xlabel, ylabel): (&str, &str),
    panels: &[Panel],
    layout: Layout,
) -> Result<(), Error> {
    if panels.is_empty() || layout.columns == 0 || layout.panel.0 < 200 || layout.panel.1 < 200 {
        return Err("panel figure: need a panel, a column and panels of 200 × 200 px".into());
    }
    let all: Vec<Series> = panels
        .iter()
        .flat_map(|p| p.series.iter())
        .cloned()
        .collect();
    let (xr, shared) = line_ranges(&all, layout.from_zero);
    let xa = Axis::new(xlabel, xr.0, xr.1, 6);
    let axes: Vec<Axis> = panels
        .iter()
        .map(|p| {
            let yr = if layout.shared_y {
                shared
            } else {
                line_ranges(&p.series, layout.from_zero).1
            };
            Axis::new(ylabel, yr.0, yr.1, 5)
        })
        .collect();
    // the distinct labels, in order of first appearance
    let mut seen = Vec::new();
    let entries: Vec<Series> = all
        .into_iter()
        .filter(|s| {
            let new = !s.label.is_empty() && !seen.contains(&s.label);
            if new {
                seen.push(s.label.clone());
            }
            new
        })
        .collect();
    let legend = Legend::new(&entries);
    let own: Vec<Legend> = panels.iter().map(|p| Legend::new(&p.series)).collect();
    let corners: Vec<Option<(f64, f64)>> = panels
        .iter()
        .zip(&axes)
        .zip(&own)
        .map(|((p, ya), l)| {
            let plot = plot_box(layout.panel, &p.title, &xa, ya);
            l.free_corner(&plot, &p.series, (xa.factor, ya.factor))
        })
        .collect();
    let beside = own
        .iter()
        .zip(&corners)
        .any(|(l, c)| !l.entries.is_empty() && c.is_none());
    let column = if beside { legend.width as u32 + 24 } else { 0 };
    let cols = layout.columns.min(panels.len());
    let rows = panels.len().div_ceil(cols);
    let top = caption_height(caption);
    let (pw, ph) = layout.panel;
    let root = SVGBackend::new(path, (pw * cols as u32 + column, top + ph * rows as u32))
        .into_drawing_area();
    root.fill(&WHITE)?;
    draw_caption(&root, caption)?;
    for (k, (p, ya)) in panels.iter().zip(&axes).enumerate() {
        let (r, c) = ((k / cols) as u32, (k % cols) as u32);
        let area = root.clone().shrink((c * pw, top + r * ph), (pw, ph));
        draw_lines(&area, &p.title, (&xa, ya), &p.series, 0)?;
        if let (false, Some(at)) = (beside || own[k].entries.is_empty(), corners[k]) {
            own[k].draw(&area, at)?;
        }
    }
    if beside {
        legend.draw(&root, ((pw * cols as u32 + 12) as f64, top as f64 + 10.0))?;
    }
    root.present()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Heat maps
// ---------------------------------------------------------------------------------------

/// The shade of a heat-map cell at `a` = value / maximum in [0, 1]: white to dark blue.
fn shade(a: f64) -> RGBColor {
    let a = a.clamp(0.0, 1.0);
    let c = |w: f64, d: f64| (w + (d - w) * a).round() as u8;
    RGBColor(c(255.0, 8.0), c(255.0, 48.0), c(255.0, 107.0))
}

/// The colour-bar label of a joint density of `xlabel` and `ylabel`: `PDF (1/(u·v))` from
/// their units, or `PDF` when either has none.
fn density_label(xlabel: &str, ylabel: &str) -> String {
    match (split_unit(xlabel), split_unit(ylabel)) {
        (Some((_, u)), Some((_, v))) => format!("PDF (1/({u}·{v}))"),
        _ => "PDF".to_string(),
    }
}

/// [`heatmap_figure_with`] with the colour bar labelled `PDF` in the inverse units of the
/// two axes.
pub fn heatmap_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    x: &[f64],
    y: &[f64],
    values: &[f64],
) -> Result<(), Error> {
    let zlabel = density_label(xlabel, ylabel);
    heatmap_figure_with(path, caption, xlabel, ylabel, &zlabel, x, y, values)
}

/// A density on a regular 2-D grid of cell centres `x`, `y` (`values[i * y.len() + j]` at
/// `(x[i], y[j])`) as a shaded map, white at zero, with a colour bar labelled `zlabel`
/// beside it. The grids need at least two increasing, finite centres each.
#[allow(clippy::too_many_arguments)]
pub fn heatmap_figure_with(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    zlabel: &str,
    x: &[f64],
    y: &[f64],
    values: &[f64],
) -> Result<(), Error> {
    heatmap_overlay_figure(path, caption, (xlabel, ylabel, zlabel), (x, y, values), &[])
}

/// [`heatmap_figure_with`] with the curves `overlay` drawn over the shading (values to
/// compare with, a deterministic orbit), each in its style, and their legend in a corner
/// free of curves and of cells above 5 % of the maximum, or beside the colour bar. The
/// axes span the grid: points of `overlay` outside it are not drawn.
pub fn heatmap_overlay_figure(
    path: &Path,
    caption: &str,
    (xlabel, ylabel, zlabel): (&str, &str, &str),
    (x, y, values): (&[f64], &[f64], &[f64]),
    overlay: &[Series],
) -> Result<(), Error> {
    let increasing =
        |g: &[f64]| g.iter().all(|v| v.is_finite()) && g.windows(2).all(|w| w[1] > w[0]);
    if x.len() < 2 || y.len() < 2 || x.len().checked_mul(y.len()) != Some(values.len()) {
        return Err("heatmap: need at least 2×2 cells and one value per cell".into());
    }
    if !increasing(x) || !increasing(y) {
        return Err("heatmap: cell centres must be finite and increasing".into());
    }
    let (dx, dy) = (x[1] - x[0], y[1] - y[0]);
    let pmax = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let xa = Axis::new(xlabel, x[0] - 0.5 * dx, x[x.len() - 1] + 0.5 * dx, 6);
    let ya = Axis::new(ylabel, y[0] - 0.5 * dy, y[y.len() - 1] + 0.5 * dy, 6);
    let za = Axis::new(zlabel, 0.0, pmax, 5);
    let (w, h) = HEAT_SIZE;
    let bar_labels = (za.widest() + 14.0 + DESC_FONT * 1.5) as u32;
    let bar_w = 24;
    let bar_total = 20 + bar_w + bar_labels + MARGIN;
    let ny = y.len();
    let inside = |(px, py): &(f64, f64)| {
        (xa.range.0..=xa.range.1).contains(&(px * xa.factor))
            && (ya.range.0..=ya.range.1).contains(&(py * ya.factor))
    };
    let overlay: Vec<Series> = overlay
        .iter()
        .map(|s| Series {
            points: s.points.iter().copied().filter(inside).collect(),
            ..s.clone()
        })
        .collect();
    let legend = Legend::new(&overlay);
    let corner = if legend.entries.is_empty() {
        None
    } else {
        // the dense cells count as drawn points
        let cells: Vec<(f64, f64)> = (0..x.len())
            .flat_map(|i| (0..ny).map(move |j| (i, j)))
            .filter(|&(i, j)| values[i * ny + j] > 0.05 * pmax)
            .map(|(i, j)| (x[i], y[j]))
            .collect();
        let mut drawn = overlay.clone();
        drawn.push(Series {
            label: String::new(),
            points: cells,
            style: Style::Points,
            colour: 0,
        });
        let plot = plot_box((w - bar_total, h), caption, &xa, &ya);
        legend.free_corner(&plot, &drawn, (xa.factor, ya.factor))
    };
    let column = if legend.entries.is_empty() || corner.is_some() {
        0
    } else {
        legend.width as u32 + 12
    };
    let root = SVGBackend::new(path, (w + column, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = draw_caption(&root, caption)?;
    let (main, rest) = root.split_horizontally(w - bar_total);
    let (bar, side) = rest.split_horizontally(bar_total);
    let mut chart = ChartBuilder::on(&main)
        .margin_top(top)
        .margin_bottom(MARGIN)
        .margin_left(MARGIN)
        .margin_right(right_margin(&xa))
        .x_label_area_size(X_AREA)
        .y_label_area_size(y_area(&ya))
        .build_cartesian_2d(Ticked::from(&xa), Ticked::from(&ya))?;
    mesh_style(
        &mut chart,
        (&xa.label, &|v| xa.text(*v)),
        (&ya.label, &|v| ya.text(*v)),
    )?;
    let (fx, fy) = (xa.factor, ya.factor);
    chart.draw_series(
        (0..x.len())
            .flat_map(|i| (0..ny).map(move |j| (i, j)))
            .filter_map(|(i, j)| {
                let a = values[i * ny + j] / pmax;
                (a > 0.0).then(|| {
                    // each cell reaches 5 % into the next one (drawn after it), so that
                    // pixel rounding leaves no white seams between cells
                    Rectangle::new(
                        [
                            ((x[i] - 0.5 * dx) * fx, (y[j] - 0.5 * dy) * fy),
                            ((x[i] + 0.55 * dx) * fx, (y[j] + 0.55 * dy) * fy),
                        ],
                        shade(a).filled(),
                    )
                })
            }),
    )?;
    // the colour bar, level with the plot area
    let mut cbar = ChartBuilder::on(&bar)
        .margin_top(top)
        .margin_bottom(MARGIN + X_AREA)
        .margin_left(20)
        .margin_right(MARGIN)
        .right_y_label_area_size(bar_labels)
        .build_cartesian_2d(Ticked::new((0.0, 1.0), Vec::new()), Ticked::from(&za))?;
    mesh_style(
        &mut cbar,
        ("", &|_| String::new()),
        (&za.label, &|v| za.text(*v)),
    )?;
    const LEVELS: usize = 128;
    let zmax = za.range.1;
    cbar.draw_series((0..LEVELS).map(|k| {
        let (a, b) = (k as f64 / LEVELS as f64, (k + 1) as f64 / LEVELS as f64);
        Rectangle::new(
            [(0.0, a * zmax), (1.0, b * zmax)],
            shade(0.5 * (a + b)).filled(),
        )
    }))?;
    cbar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, 0.0), (1.0, zmax)],
        BLACK.stroke_width(1),
    )))?;
    draw_series(&mut chart, &overlay, (fx, fy))?;
    match corner {
        Some(at) => legend.draw(&main, at)?,
        None if column > 0 => legend.draw(&side, (0.0, top as f64))?,
        None => {}
    }
    root.present()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Boxplots
// ---------------------------------------------------------------------------------------

/// One box of a [`boxplot_figure`]: label, and (min, q1, median, q3, max).
pub struct BoxSpec {
    /// Category label on the x axis.
    pub label: String,
    /// Minimum, lower quartile, median, upper quartile, maximum.
    pub five: [f64; 5],
}

/// Boxplots side by side: box from q1 to q3, a circle at the median, dashed whiskers to the
/// minimum and maximum (the style of the thesis's Fig. 2.17); the y axis as in
/// [`line_figure`].
pub fn boxplot_figure(
    path: &Path,
    caption: &str,
    xlabel: &str,
    ylabel: &str,
    boxes: &[BoxSpec],
) -> Result<(), Error> {
    if boxes.is_empty() || boxes.iter().any(|b| b.five.iter().any(|v| !v.is_finite())) {
        return Err("boxplot: need at least one box of finite values".into());
    }
    let lo = boxes
        .iter()
        .map(|b| b.five[0])
        .fold(f64::INFINITY, f64::min);
    let hi = boxes
        .iter()
        .map(|b| b.five[4])
        .fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = widen(lo, hi, 0.05);
    let ya = Axis::new(ylabel, lo, hi, 6);
    let n = boxes.len();
    let labels: Vec<String> = boxes.iter().map(|b| b.label.clone()).collect();
    let category = |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-9 && k >= 0.0 && (k as usize) < labels.len() {
            labels[k as usize].clone()
        } else {
            String::new()
        }
    };
    let last = labels.last().map_or(0.0, |l| text_width(l, TICK_FONT));
    let (w, h) = SIZE;
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = draw_caption(&root, caption)?;
    let mut chart = ChartBuilder::on(&root)
        .margin_top(top)
        .margin_bottom(MARGIN)
        .margin_left(MARGIN)
        .margin_right((last / 2.0) as u32 + MARGIN)
        .x_label_area_size(X_AREA)
        .y_label_area_size(y_area(&ya))
        .build_cartesian_2d(
            Ticked::new((-0.6, n as f64 - 0.4), (0..n).map(|k| k as f64).collect()),
            Ticked::from(&ya),
        )?;
    mesh_style(
        &mut chart,
        (xlabel, &category),
        (&ya.label, &|v| ya.text(*v)),
    )?;
    let colour = COLOURS[0];
    let f = ya.factor;
    for (k, b) in boxes.iter().enumerate() {
        let c = k as f64;
        let [min, q1, med, q3, max] = b.five.map(|v| v * f);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![
                (c - 0.25, q1),
                (c + 0.25, q1),
                (c + 0.25, q3),
                (c - 0.25, q3),
                (c - 0.25, q1),
            ],
            colour.stroke_width(SOLID_WIDTH),
        )))?;
        for (a, z) in [(min, q1), (q3, max)] {
            chart.draw_series(DashedLineSeries::new(
                vec![(c, a), (c, z)],
                DASH.0,
                DASH.1,
                BLACK.stroke_width(DASHED_WIDTH),
            ))?;
        }
        for e in [min, max] {
            chart.draw_series(LineSeries::new(
                vec![(c - 0.12, e), (c + 0.12, e)],
                BLACK.stroke_width(DASHED_WIDTH),
            ))?;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (c, med),
            6,
            colour.stroke_width(SOLID_WIDTH),
        )))?;
        chart.draw_series(std::iter::once(Circle::new((c, med), 2, colour.filled())))?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    #[test]
    fn prefixes_follow_the_range() {
        let cases = [
            ("δ (m)", 3e-4, 1e6, "δ (µm)"),
            ("δ (mm)", 3e-4, 1e6, "δ (nm)"),
            ("δ (mm)", 0.06, 1e3, "δ (µm)"),
            ("PDF (1/m)", 3e4, 1e-3, "PDF (1/mm)"),
            ("PDF (1/mm/s)", 5e3, 1e-3, "PDF (1/µm/s)"),
            ("PDF (1/(mm/s))", 5e3, 1e-3, "PDF (1/(µm/s))"),
            ("PDF (s/m)", 2e3, 1e-3, "PDF (s/mm)"),
            ("PDF (s/mm)", 6e-4, 1e3, "PDF (s/m)"),
            ("δ̇ (mm/s)", 3.7e3, 1e-3, "δ̇ (m/s)"),
            ("Φ (km/s²)", 2e-3, 1e3, "Φ (m/s²)"),
            ("F (N)", 3e4, 1e-3, "F (kN)"),
            ("std δ (m)", 1.5e-5, 1e6, "std δ (µm)"),
        ];
        for (label, max, factor, want) in cases {
            let (f, l) = si_scale(label, max);
            assert!(close(f, factor), "{label} {max}: factor {f}");
            assert_eq!(l, want, "{label} {max}");
            let scaled = max * f;
            assert!((0.1..1000.0).contains(&scaled), "{label}: {scaled}");
        }
    }

    #[test]
    fn readable_ranges_and_unknown_units() {
        for (label, max) in [("t (s)", 0.7), ("PDF (s/m)", 6.0), ("θ̇g (rad/s)", 120.0)] {
            assert_eq!(si_scale(label, max), (1.0, label.to_string()));
        }
        for (label, max) in [("μ", 0.05), ("F (N/m · m)", 3e4), ("η1 (%)", 0.8)] {
            assert_eq!(si_scale(label, max), (1.0, label.to_string()));
        }
        let (f, l) = si_scale("F (N/m · m = N per unit Q)", 3e5);
        assert!(close(f, 1e-3));
        assert_eq!(l, "F (×10³ N/m · m = N per unit Q)");
        let (f, l) = si_scale("x", 3e-5);
        assert!(close(f, 1e6));
        assert_eq!(l, "x (×10⁻⁶)");
        // beyond the prefixes: a factor
        let (f, l) = si_scale("x (m)", 3e-13);
        assert!(close(f, 1e15));
        assert_eq!(l, "x (×10⁻¹⁵ m)");
        assert_eq!(si_scale("x (m)", 0.0), (1.0, "x (m)".into()));
        assert_eq!(si_scale("x (m)", f64::NAN), (1.0, "x (m)".into()));
    }

    #[test]
    fn ticks_one_format() {
        let a = Axis::new("t (s)", 0.0, 0.7, 8);
        let texts: Vec<String> = a.ticks.iter().map(|&v| a.text(v)).collect();
        assert_eq!(
            texts,
            ["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"]
        );
        let a = Axis::new("δ (m)", -3e-4, 3e-4, 6);
        assert_eq!(a.label, "δ (µm)");
        let texts: Vec<String> = a.ticks.iter().map(|&v| a.text(v)).collect();
        assert_eq!(texts, ["-300", "-200", "-100", "0", "100", "200", "300"]);
        let a = Axis::new("", 0.0, 0.0015, 6);
        assert!(a.ticks.iter().all(|&v| !a.text(v).contains('e')));
        assert!(Axis::new("x", 1.0, 1.0, 6).ticks.len() == 1);
        assert!(Axis::new("x", 0.0, 1e300, 6).ticks.len() <= MAX_TICKS);
        assert_eq!(tick(&0.002), "0.002");
        assert_eq!(tick(&12345.0), "12345");
        assert_eq!(tick(&-5.6e-17), "0");
    }

    #[test]
    fn steps_cover_the_occupied_bins() {
        let s = Series::steps(
            "",
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            &[0.0, 0.0, 1.0, 2.0, 0.0],
            0,
        );
        assert_eq!(
            s.points,
            [
                (2.0, 0.0),
                (2.0, 1.0),
                (3.0, 1.0),
                (3.0, 2.0),
                (4.0, 2.0),
                (4.0, 0.0)
            ]
        );
        assert!(Series::steps("", &[0.0, 1.0], &[1.0, 2.0], 0)
            .points
            .is_empty());
        assert_eq!(Series::steps("", &[0.0, 1.0], &[0.0], 0).points.len(), 4);
    }

    #[test]
    fn segments_meet_rectangles() {
        let r = [0.0, 0.0, 1.0, 1.0];
        assert!(segment_meets((-1.0, 0.5), (2.0, 0.5), r));
        assert!(segment_meets((0.5, 0.5), (0.5, 0.5), r));
        assert!(!segment_meets((-1.0, 2.0), (2.0, 2.0), r));
        assert!(!segment_meets((-1.0, 0.0), (0.0, -1.5), r));
        assert!(!segment_meets((2.0, 2.0), (2.0, 2.0), r));
    }

    #[test]
    fn bad_grids_are_refused() {
        let p = std::env::temp_dir().join("geardyn_plot_test.svg");
        assert!(heatmap_figure(&p, "", "x", "y", &[0.0], &[0.0, 1.0], &[0.0, 0.0]).is_err());
        assert!(heatmap_figure(&p, "", "x", "y", &[1.0, 0.0], &[0.0, 1.0], &[0.0; 4]).is_err());
        assert!(heatmap_figure(&p, "", "x", "y", &[0.0, 1.0], &[0.0, 1.0], &[0.0; 3]).is_err());
        assert!(boxplot_figure(&p, "", "x", "y", &[]).is_err());
    }

    #[test]
    fn panels_and_overlays() {
        let p = std::env::temp_dir().join("geardyn_plot_panels_test.svg");
        let panel = |k: usize| Panel {
            title: format!("panel {k}"),
            series: vec![Series::line("a", &[0.0, 1.0], &[0.0, k as f64], k)],
        };
        let layout = Layout {
            columns: 2,
            panel: (400, 300),
            shared_y: true,
            from_zero: false,
        };
        assert!(panel_figure(&p, "", ("x", "y"), &[], layout).is_err());
        let zero = Layout {
            columns: 0,
            ..layout
        };
        assert!(panel_figure(&p, "", ("x", "y"), &[panel(1)], zero).is_err());
        let panels: Vec<Panel> = (1..=3).map(panel).collect();
        panel_figure(&p, "three panels", ("x (s)", "y (m)"), &panels, layout).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        // two columns of 400 px, two rows of 300 px under the caption
        assert!(svg.contains("width=\"800\""), "{}", &svg[..200]);
        for k in 1..=3 {
            assert!(svg.contains(&format!("panel {k}")));
        }
        let marks = [Series::points("thesis", &[0.5], &[0.5], 1).styled(Style::Marks)];
        let grid = [0.0, 1.0];
        heatmap_overlay_figure(
            &p,
            "",
            ("x (m)", "y (m)", "PDF (1/m²)"),
            (&grid, &grid, &[1.0, 0.0, 0.0, 0.0]),
            &marks,
        )
        .unwrap();
        assert!(std::fs::read_to_string(&p).unwrap().contains("thesis"));
    }
}

/// The length unit for a displacement axis whose largest value is `max_m` (m) and its
/// density: the first of m, mm, µm, nm in which the axis reads at least 0.1, so that the
/// axis (below 100 in that unit for the chapter's ranges) and the density in its inverse
/// (a few tenths to a few tens) keep the same prefix. `(factor from m, unit)`.
pub fn length_unit(max_m: f64) -> (f64, &'static str) {
    [(1.0, "m"), (1e3, "mm"), (1e6, "µm"), (1e9, "nm")]
        .into_iter()
        .find(|(f, _)| max_m * f >= 0.1)
        .unwrap_or((1e9, "nm"))
}

/// The thesis's Eq. 4.60 average error `e` (%) drawn about the window mean `level` of the
/// Monte Carlo curve over the times `t`: two dashed horizontals at `level (1 ± e/100)`, one
/// legend entry `label`.
pub fn band(label: &str, t: &[f64], level: f64, e: f64, colour: usize) -> Vec<Series> {
    let ends = match (t.first(), t.last()) {
        (Some(&a), Some(&b)) => [a, b],
        _ => return Vec::new(),
    };
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(j, s)| {
            let y = level * (1.0 + s * e / 100.0);
            let l = if j == 0 { label } else { "" };
            Series::line(l, &ends, &[y, y], colour).styled(Style::Dashed)
        })
        .collect()
}
