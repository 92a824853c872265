//! Checkpoint and resume (feature `serde`): a long ensemble writes the merged statistics
//! of the path ranges it has completed, with its configuration's identity, to a file;
//! started again with the same configuration it runs only the missing ranges.
//!
//! The statistics are exact sums ([`super::ExactSum`]), so a run stopped any number of
//! times and resumed gives the same bits as one uninterrupted run.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::{Ensemble, EnsembleStats};
use crate::error::{DataError, Error, MergeError, Result, RunError};
use crate::integrate::sde::SdeScheme;
use crate::system::StochasticSystem;

/// What a run's numbers depend on, field by field, in a fixed order; a shard of the run
/// must agree in every one. The field names are those of
/// [`MergeError::ShardMismatch`] and [`MergeError::RankMismatch`].
pub(crate) const IDENTITY_FIELDS: [&str; 13] = [
    "seed",
    "paths",
    "non-finite policy",
    "output grid",
    "observables",
    "histograms",
    "quantile sketches",
    "t0",
    "step",
    "scheme",
    "system",
    "initial state",
    "tag",
];

/// The identity of `ensemble`'s run (the values of [`IDENTITY_FIELDS`], as text) and its
/// empty statistics, after every check made before a run.
pub(crate) fn identity<S, Sch, const N: usize, const M: usize>(
    ensemble: &Ensemble<'_, S, Sch, N, M>,
) -> Result<(Vec<String>, EnsembleStats)>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
{
    let empty = ensemble.statistics()?;
    let c = ensemble.config();
    let json = |v: &serde_json::Value| v.to_string();
    let value = serde_json::to_value(&empty).map_err(|e| parse_error("statistics", e))?;
    let field = |k: &str| json(&value[k]);
    let f = empty.fingerprint();
    let fields = vec![
        c.master_seed().to_string(),
        format!("{:?}", c.range()),
        format!("{:?}", c.policy()),
        field("grid"),
        field("names"),
        format!(
            "{} {}",
            field("histogram_specs"),
            field("histogram_2d_specs")
        ),
        field("quantile_specs"),
        format!("{:016x}", f.t0().to_bits()),
        format!("{:016x}", f.step().to_bits()),
        f.scheme().to_string(),
        f.system().to_string(),
        f.initial().to_string(),
        f.tag().to_string(),
    ];
    debug_assert_eq!(fields.len(), IDENTITY_FIELDS.len());
    Ok((fields, empty))
}

fn parse_error(what: &'static str, e: serde_json::Error) -> Error {
    Error::Data(DataError::Unreadable {
        what,
        source: crate::error::Cause::new(e),
    })
}

/// A checkpoint file, and how often a run writes it.
///
/// [`Checkpoint::run`] runs the ensemble's range in chunks of
/// [`Checkpoint::every_paths`] paths (in path order, skipping the ranges the file says are
/// done) and, after a chunk, writes the merged statistics of every range completed so far
/// with the run's identity (seed, path range, non-finite policy, output grid, observables,
/// histograms, quantile sketches and the [`Fingerprint`](super::Fingerprint)): after every
/// chunk, or, with [`Checkpoint::every_seconds`], after the first chunk that ends at least
/// that long after the last write; and always at the end. A write is atomic: the document
/// goes to a temporary file in the same folder, is flushed to disk (`fsync`) and renamed
/// over the checkpoint, so a run killed at any moment leaves the previous checkpoint or
/// the new one, never a part.
///
/// # Example
///
/// ```
/// use geardyn::ensemble::{Checkpoint, Ensemble, EnsembleConfig};
/// use geardyn::integrate::sde::Sra1;
/// use geardyn::presets;
///
/// let ref1 = presets::ref1()?;
/// let config = EnsembleConfig::new(48, 0.0, &[1e-3], 1e-5)?.seed(3);
/// let file = std::env::temp_dir().join(format!("geardyn-doc-{}.json", std::process::id()));
/// let checkpoint = Checkpoint::new(&file).every_paths(16)?;
/// let resumed = checkpoint.run(Ensemble::new(&ref1, Sra1, config.clone()))?;
/// let whole = Ensemble::new(&ref1, Sra1, config).run()?.into_stats();
/// assert_eq!(resumed, whole); // the same bits as one run
/// std::fs::remove_file(&file).ok();
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    path: PathBuf,
    every_paths: u64,
    every: Option<Duration>,
}

/// The stored form of a checkpoint.
#[derive(serde::Serialize, serde::Deserialize)]
struct Document {
    format: String,
    identity: Vec<(String, String)>,
    stats: EnsembleStats,
}

/// The `format` of a checkpoint document.
const FORMAT: &str = "geardyn checkpoint 1";

impl Checkpoint {
    /// A checkpoint at `path`, written after every chunk of 1024 paths.
    pub fn new(path: impl AsRef<Path>) -> Self {
        Self {
            path: path.as_ref().to_path_buf(),
            every_paths: 1024,
            every: None,
        }
    }
    /// Paths per chunk (`>= 1`): the most work a stopped run loses.
    ///
    /// # Errors
    ///
    /// [`ConfigError::TooFew`](crate::ConfigError::TooFew) (`every_paths`) for 0.
    pub fn every_paths(self, paths: u64) -> Result<Self> {
        if paths == 0 {
            return Err(crate::ConfigError::TooFew {
                name: "every_paths",
                value: 0,
                min: 1,
            }
            .into());
        }
        Ok(Self {
            every_paths: paths,
            ..self
        })
    }
    /// Write only after a chunk that ends at least `seconds` (finite, `>= 0`) after the
    /// last write (and at the end).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`](crate::ConfigError::NotFinite) or
    /// [`ConfigError::Negative`](crate::ConfigError::Negative) (`seconds`).
    pub fn every_seconds(self, seconds: f64) -> Result<Self> {
        crate::check::finite("seconds", seconds)?;
        crate::check::non_negative("seconds", seconds)?;
        Ok(Self {
            every: Some(Duration::from_secs_f64(seconds)),
            ..self
        })
    }
    /// The checkpoint file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn io_error(&self, e: std::io::Error) -> Error {
        Error::Run(RunError::Checkpoint {
            path: self.path.display().to_string(),
            source: crate::error::Cause::new(e),
        })
    }

    /// The statistics stored in the checkpoint file, checked against `ensemble`'s run;
    /// `None` if there is no file.
    ///
    /// # Errors
    ///
    /// [`DataError::Unreadable`] (`checkpoint`, the parser's error as its source) for a
    /// document that is not a checkpoint the library wrote (truncated, corrupted: the
    /// reason says where), with the invalid statistics' reason where it is theirs;
    /// [`DataError::Parse`] for another format or identity; [`MergeError::ShardMismatch`] naming the
    /// first field in which the checkpoint's run differs from `ensemble`'s;
    /// [`RunError::Checkpoint`] (the `std::io::Error` as its source) if the file cannot be
    /// read; the ensemble's own errors of
    /// [`Ensemble::run`] found before anything runs.
    pub fn read<S, Sch, const N: usize, const M: usize>(
        &self,
        ensemble: &Ensemble<'_, S, Sch, N, M>,
    ) -> Result<Option<EnsembleStats>>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        let (fields, empty) = identity(ensemble)?;
        self.load(&fields, &empty, ensemble.config().range())
    }

    fn load(
        &self,
        fields: &[String],
        empty: &EnsembleStats,
        (start, end): (u64, u64),
    ) -> Result<Option<EnsembleStats>> {
        let text = match std::fs::read(&self.path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(self.io_error(e)),
        };
        let doc: Document =
            serde_json::from_slice(&text).map_err(|e| parse_error("checkpoint", e))?;
        if doc.format != FORMAT {
            return Err(Error::Data(DataError::Parse {
                what: "checkpoint format",
                text: doc.format,
            }));
        }
        let stored_names = doc.identity.iter().map(|(k, _)| k.as_str());
        if !stored_names.eq(IDENTITY_FIELDS.iter().copied()) {
            return Err(Error::Data(DataError::Parse {
                what: "checkpoint identity",
                text: format!("{:?}", doc.identity),
            }));
        }
        let differs = (0..fields.len()).find(|&i| doc.identity[i].1 != fields[i]);
        if let Some(i) = differs {
            return Err(MergeError::ShardMismatch {
                what: IDENTITY_FIELDS[i],
            }
            .into());
        }
        if let Some(what) = empty.mismatch(&doc.stats) {
            return Err(MergeError::ShardMismatch { what }.into());
        }
        if doc
            .stats
            .ranges()
            .iter()
            .any(|&(a, b)| a < start || b > end)
        {
            return Err(MergeError::ShardMismatch { what: "paths" }.into());
        }
        Ok(Some(doc.stats))
    }

    /// Write `stats` atomically: a temporary file in the same folder, flushed to disk,
    /// renamed over the checkpoint.
    fn write(&self, fields: &[String], stats: &EnsembleStats) -> Result<()> {
        let identity = IDENTITY_FIELDS
            .iter()
            .zip(fields)
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        let doc = Document {
            format: FORMAT.to_string(),
            identity,
            stats: stats.clone(),
        };
        let text = serde_json::to_vec(&doc).map_err(|e| parse_error("checkpoint", e))?;
        let name = self
            .path
            .file_name()
            .map_or_else(|| "checkpoint".into(), |n| n.to_string_lossy().into_owned());
        let tmp = self
            .path
            .with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let result = (|| -> std::io::Result<()> {
            let mut file = std::fs::File::create(&tmp)?;
            file.write_all(&text)?;
            file.sync_all()?;
            std::fs::rename(&tmp, &self.path)?;
            // the rename itself reaches the disk with the folder's entry
            if let Some(dir) = self.path.parent().filter(|d| !d.as_os_str().is_empty()) {
                if let Ok(d) = std::fs::File::open(dir) {
                    let _ = d.sync_all();
                }
            }
            Ok(())
        })();
        result.map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            self.io_error(e)
        })
    }

    /// Run `ensemble`, resuming from the checkpoint file if there is one, and return the
    /// statistics of its whole range: bit-identical to [`Ensemble::run`]'s, however often
    /// the run was stopped and resumed. Saved paths are not kept.
    ///
    /// # Errors
    ///
    /// Those of [`Checkpoint::read`] (nothing runs), those of [`Ensemble::run`] for a
    /// chunk (the checkpoint keeps the chunks before it), [`RunError::Checkpoint`] if the
    /// file cannot be written.
    pub fn run<S, Sch, const N: usize, const M: usize>(
        &self,
        mut ensemble: Ensemble<'_, S, Sch, N, M>,
    ) -> Result<EnsembleStats>
    where
        S: StochasticSystem<N, M> + Sync,
        Sch: SdeScheme + Send + Sync,
    {
        let (fields, empty) = identity(&ensemble)?;
        let (start, end) = ensemble.config().range();
        let mut acc = self.load(&fields, &empty, (start, end))?;
        // the missing ranges: the complement of the stored (sorted, disjoint) ranges
        let mut missing = Vec::new();
        let mut next = start;
        for &(a, b) in acc.as_ref().map_or(&[][..], |s| s.ranges()) {
            if a > next {
                missing.push((next, a));
            }
            next = next.max(b);
        }
        if next < end {
            missing.push((next, end));
        }
        let mut last_write = Instant::now();
        let mut unwritten = false;
        for (a, b) in missing {
            let mut lo = a;
            while lo < b {
                let hi = lo.saturating_add(self.every_paths).min(b);
                ensemble.set_range(lo, hi)?;
                let chunk = ensemble.run()?.into_stats();
                match acc.as_mut() {
                    None => acc = Some(chunk),
                    Some(s) => s.merge(&chunk)?,
                }
                unwritten = true;
                if self.every.is_none_or(|t| last_write.elapsed() >= t) {
                    self.write(&fields, acc.as_ref().expect("a chunk was merged"))?;
                    last_write = Instant::now();
                    unwritten = false;
                }
                lo = hi;
            }
        }
        let stats = acc.expect("the range is not empty");
        if unwritten {
            self.write(&fields, &stats)?;
        }
        Ok(stats)
    }
}
