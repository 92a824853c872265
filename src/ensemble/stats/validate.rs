//! The checks of statistics read back: every invariant of a state the library writes.

use crate::error::{MergeError, Result};
use crate::serde_io::validated_serde;

use super::super::bins::{Bins, Bins2d};
use super::super::moments::check_total;
use super::super::sketch::QuantileSketch;
use super::{
    check_sizes, pairs, EnsembleStats, Histogram, Histogram2d, HistogramSpec, QuantileSpec,
};
use crate::ensemble::Moments;
impl Histogram {
    /// The invariants of a histogram the library writes (checked on reading).
    fn validate(&self) -> Result<()> {
        Bins::new(self.low, self.high, self.counts.len())?;
        let outside = [&self.underflow, &self.overflow, &self.nan];
        check_total("histogram total", self.counts.iter().chain(outside))
    }
}

validated_serde!(Histogram, "shard");

impl Histogram2d {
    /// The invariants of a 2-D histogram the library writes (checked on reading; the
    /// axes were checked as histograms).
    fn validate(&self) -> Result<()> {
        let (nx, ny) = self.shape();
        let x = (self.x.low, self.x.high, nx);
        let n = Bins2d::new(x, (self.y.low, self.y.high, ny))?.len();
        if self.counts.len() != n {
            return Err(MergeError::SizeMismatch {
                what: "2-D histogram cells",
                expected: n,
                got: self.counts.len(),
            }
            .into());
        }
        if self.x.total() != 0 || self.y.total() != 0 {
            return Err(MergeError::AxesHoldCounts {
                x: self.x.total(),
                y: self.y.total(),
            }
            .into());
        }
        check_total(
            "2-D histogram total",
            self.counts.iter().chain([&self.outside]),
        )
    }
}

validated_serde!(Histogram2d, "shard");

validated_serde!(EnsembleStats, "shard");

impl EnsembleStats {
    /// Every invariant of a state the library writes (checked on one read back).
    fn validate(&self) -> Result<()> {
        let bad = |e: MergeError| Err(e.into());
        let nt = self.grid.len();
        let no = self.names.len();
        if nt == 0 || no == 0 {
            return bad(MergeError::NoOutputs {
                times: nt,
                observables: no,
            });
        }
        let bad_time = (0..nt)
            .find(|&i| !self.grid[i].is_finite() || (i > 0 && !(self.grid[i] > self.grid[i - 1])));
        if let Some(index) = bad_time {
            return Err(crate::ConfigError::NotIncreasing {
                name: "output grid",
                index,
                value: self.grid[index],
            }
            .into());
        }
        let f = &self.fingerprint;
        if !(f.t0.is_finite() && f.step > 0.0 && f.step.is_finite() && f.t0 <= self.grid[0]) {
            return bad(MergeError::InvalidStart {
                t0: f.t0,
                step: f.step,
                first_time: self.grid[0],
            });
        }
        check_sizes(
            nt,
            no,
            &self.histogram_specs,
            &self.histogram_2d_specs,
            &self.quantile_specs,
        )?;
        if self.moments.len() != nt * no {
            return bad(MergeError::SizeMismatch {
                what: "moments",
                expected: nt * no,
                got: self.moments.len(),
            });
        }
        if self.cross.len() != nt * pairs(no) {
            return bad(MergeError::SizeMismatch {
                what: "cross sums",
                expected: nt * pairs(no),
                got: self.cross.len(),
            });
        }
        let spec_ok =
            |s: &HistogramSpec| s.observable < no && Bins::new(s.low, s.high, s.bins).is_ok();
        let specs_2d = self.histogram_2d_specs.iter().flat_map(|s| [&s.x, &s.y]);
        let all_specs = self.histogram_specs.iter().chain(specs_2d);
        if let Some((index, s)) = all_specs.enumerate().find(|(_, s)| !spec_ok(s)) {
            return bad(MergeError::InvalidHistogramRequest {
                index,
                observable: s.observable,
                observables: no,
                bins: (s.low, s.high, s.bins),
            });
        }
        if self.histograms.len() != nt * self.histogram_specs.len() {
            return bad(MergeError::SizeMismatch {
                what: "histograms",
                expected: nt * self.histogram_specs.len(),
                got: self.histograms.len(),
            });
        }
        if self.histograms_2d.len() != nt * self.histogram_2d_specs.len() {
            return bad(MergeError::SizeMismatch {
                what: "2-D histograms",
                expected: nt * self.histogram_2d_specs.len(),
                got: self.histograms_2d.len(),
            });
        }
        let matches = |h: &Histogram, s: &HistogramSpec| {
            h.low.to_bits() == s.low.to_bits()
                && h.high.to_bits() == s.high.to_bits()
                && h.counts.len() == s.bins
        };
        for (i, h) in self.histograms.iter().enumerate() {
            if !matches(h, &self.histogram_specs[i / nt]) {
                return bad(MergeError::HistogramNotAsRequested {
                    index: i,
                    dimensions: 1,
                });
            }
        }
        for (i, h) in self.histograms_2d.iter().enumerate() {
            let s = &self.histogram_2d_specs[i / nt];
            if !(matches(&h.x, &s.x) && matches(&h.y, &s.y)) {
                return bad(MergeError::HistogramNotAsRequested {
                    index: i,
                    dimensions: 2,
                });
            }
        }
        self.validate_sketches()?;
        self.validate_counts()
    }

    /// The quantile requests (valid, of existing observables) and their sketches (one per
    /// request and output time, of the requested accuracy).
    fn validate_sketches(&self) -> Result<()> {
        let (nt, no) = (self.grid.len(), self.names.len());
        let spec_ok = |s: &QuantileSpec| {
            s.observable < no && super::super::sketch::check_alpha(s.alpha).is_ok()
        };
        let specs = self.quantile_specs.iter().enumerate();
        if let Some((index, s)) = specs.clone().find(|(_, s)| !spec_ok(s)) {
            return Err(MergeError::InvalidQuantileRequest {
                index,
                observable: s.observable,
                observables: no,
                alpha: s.alpha,
            }
            .into());
        }
        if self.sketches.len() != nt * self.quantile_specs.len() {
            return Err(MergeError::SizeMismatch {
                what: "quantile sketches",
                expected: nt * self.quantile_specs.len(),
                got: self.sketches.len(),
            }
            .into());
        }
        for (index, q) in self.sketches.iter().enumerate() {
            let expected = self.quantile_specs[index / nt].alpha;
            if q.alpha().to_bits() != expected.to_bits() {
                return Err(MergeError::SketchNotAsRequested {
                    index,
                    expected,
                    got: q.alpha(),
                }
                .into());
            }
        }
        Ok(())
    }

    /// The path ranges (non-empty, sorted, disjoint and coalesced, covering the paths
    /// summarised and excluded) and the counts of every moment and histogram.
    fn validate_counts(&self) -> Result<()> {
        let bad = |e: MergeError| Err(e.into());
        // path ranges: non-empty, sorted, disjoint and coalesced, as the library keeps them
        if self.ranges.is_empty() {
            return bad(MergeError::NoPathRange);
        }
        if let Some(&range) = self.ranges.iter().find(|&&(a, b)| a >= b) {
            return bad(MergeError::EmptyRange { range });
        }
        if let Some(w) = self.ranges.windows(2).find(|w| w[1].0 <= w[0].1) {
            return bad(MergeError::RangesNotCoalesced {
                first: w[0],
                second: w[1],
            });
        }
        let covered = self
            .ranges
            .iter()
            .try_fold(0u64, |acc, &(a, b)| acc.checked_add(b - a));
        let paths = self.paths();
        if covered != paths.checked_add(self.excluded) {
            return bad(MergeError::RangeCoverage {
                covered: self.ranges.iter().map(|&(a, b)| u128::from(b - a)).sum(),
                paths,
                excluded: self.excluded,
            });
        }
        let miscounted = |m: &Moments| m.count() != paths || m.non_finite() != 0;
        if let Some((index, m)) = self.moments.iter().enumerate().find(|(_, m)| miscounted(m)) {
            return bad(MergeError::MomentCount {
                index,
                count: m.count(),
                non_finite: m.non_finite(),
                paths,
            });
        }
        let totals = self.histograms.iter().map(|h| (1, h.total()));
        let totals_2d = self.histograms_2d.iter().map(|h| (2, h.total()));
        if let Some((dimensions, total)) = totals.chain(totals_2d).find(|&(_, t)| t != paths) {
            return bad(MergeError::HistogramCount {
                dimensions,
                total,
                paths,
            });
        }
        let miscounted = |q: &QuantileSketch| q.count() != paths || q.non_finite() != 0;
        if let Some((index, q)) = self
            .sketches
            .iter()
            .enumerate()
            .find(|(_, q)| miscounted(q))
        {
            return bad(MergeError::SketchCount {
                index,
                count: q.count(),
                non_finite: q.non_finite(),
                paths,
            });
        }
        Ok(())
    }
}
