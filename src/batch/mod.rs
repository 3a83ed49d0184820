//! Batch evaluation: many maps, in parallel, with results that survive a
//! kill, resume where they stopped, know what produced them, and split
//! into shards for a cluster.
//!
//! The library does the work and owns the results file's format; the
//! caller (the CLI) chooses the maps, shows progress and prints. Memory
//! does not grow with the number of maps of a seed range: maps are
//! generated when run, rows go to the file as they finish, and the final
//! sort spills to disk past a few hundred thousand rows.

mod fingerprint;
mod jobs;
mod merge;
mod provenance;
pub(crate) mod results;
mod robustness;
mod run;
mod shard;
mod sort;
mod summary;

pub use jobs::{jobs_in_dir, seed_map_name, Job, MapSet, MapSource};
pub use merge::{merge, MergeReport};
pub use provenance::{provenance_path, MapSetRecord, Provenance, RobotRecord, ShardRecord};
#[cfg(test)]
pub(crate) use results::test_row;
pub use results::{
    for_each_result, read_results, Columns, OracleCells, Recovered, ResultRow, ResultsHeader,
    ORACLE_COLUMNS, RESULTS_HEADER, RESULTS_HEADER_WITH_ODOMETRY,
};
pub use robustness::{
    cell_path, run_robustness, NamedBrain, RobustnessOptions, RobustnessRow, DEFAULT_SCALES,
    ROBUSTNESS_HEADER, ROBUSTNESS_ORACLE_COLUMNS,
};
pub use run::run_batch;
pub use shard::{Shard, ShardError};
pub use summary::{BatchSummary, OracleSummary, Tally, Timing};

use crate::brain::BrainConfig;
use crate::files::write_atomically;
use crate::hal::RobotDescription;
use crate::map::{Map, MapError};
use crate::sim::{NoiseOptions, Outcome, RunOptions, RunResult, SimError};
use std::path::{Path, PathBuf};

/// Why a batch could not run.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// A map could not be loaded.
    #[error(transparent)]
    Map(#[from] MapError),
    /// A map could not be simulated.
    #[error("{map}: {source}")]
    Sim {
        /// The map's name.
        map: String,
        /// What went wrong.
        source: SimError,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The request makes no sense (an empty directory, a bad shard...).
    #[error("{0}")]
    Usage(String),
    /// Files that do not belong together: a results file resumed by
    /// another batch than the one that wrote it, or shards that are not
    /// one complete set.
    #[error("{0}")]
    Mismatch(String),
}

pub(crate) fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BatchError + '_ {
    move |source| BatchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Draws one recorded run of a batch as a PNG file's bytes. The batch
/// draws nothing itself: the caller hands it a renderer, such as
/// [`crate::plot::render_batch_run_png`].
pub type RunRenderer = fn(
    &Map,
    &[RobotDescription],
    &RunResult,
) -> Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>>;

/// Which outcomes get a PNG, where, and who draws it.
#[derive(Debug, Clone)]
pub struct PlotRequest {
    /// Directory for `<map>.png`.
    pub dir: PathBuf,
    /// The outcomes to plot.
    pub outcomes: Vec<Outcome>,
    /// Draws each of them.
    pub render: RunRenderer,
}

/// Two requests are equal when they ask for the same pictures in the
/// same place (renderers, being functions, are not compared).
impl PartialEq for PlotRequest {
    fn eq(&self, other: &Self) -> bool {
        self.dir == other.dir && self.outcomes == other.outcomes
    }
}

/// How to run a batch.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchOptions {
    /// Step and time limit of every run.
    pub run: RunOptions,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// Keep the rows already in the results file and skip their maps.
    pub resume: bool,
    /// PNGs of selected outcomes.
    pub plots: Option<PlotRequest>,
    /// Run only this share of the maps.
    pub shard: Option<Shard>,
    /// Noise beyond each map's own `[noise]` table (none by default).
    pub noise: NoiseOptions,
    /// Give every row the odometry's final error (`final_odometry_error_m`).
    pub odometry: bool,
    /// The brain that drives every robot (default: the classic).
    pub brain: BrainConfig,
    /// Give every row the oracle's verdict on its map (`solvable`,
    /// `shortest_path_m`, `path_ratio`), and the summary the figures built
    /// on them (the goal rate on solvable maps, SPL, `unreachable` on
    /// solvable and unsolvable maps).
    pub oracle: bool,
}

impl BatchOptions {
    /// The optional columns of this batch's rows.
    pub fn columns(&self) -> Columns {
        Columns {
            odometry: self.odometry,
            oracle: self.oracle,
        }
    }
}

/// What a batch produced (its rows are in the results file).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchReport {
    /// The record of what produced the results, as written next to them.
    pub provenance: Provenance,
    /// Their statistics, as written next to them.
    pub summary: BatchSummary,
    /// Maps skipped because the results file already had them.
    pub resumed: usize,
    /// Lines of the old results file that were dropped on resume (torn,
    /// unreadable, or of maps not in this batch).
    pub dropped: usize,
}

/// The summary file next to a results file: `results.csv` → `results.summary.json`.
pub fn summary_path(results: &Path) -> PathBuf {
    results.with_extension("summary.json")
}

pub(crate) fn write_summary(path: &Path, summary: &BatchSummary) -> Result<(), BatchError> {
    let mut json =
        serde_json::to_vec_pretty(summary).map_err(|e| BatchError::Usage(e.to_string()))?;
    json.push(b'\n');
    write_atomically(path, &json).map_err(io_error(path))
}
