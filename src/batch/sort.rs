//! Sorting result rows by map name in bounded memory, however many there
//! are: rows are sorted in runs of at most [`RUN_ROWS`], each run beyond
//! the first is spilled to a scratch file beside the results, and the
//! runs are merged back as the sorted rows are read. A batch that fits in
//! one run never touches the disk for it.
//!
//! The sort is stable: rows with the same name come out in the order they
//! went in, each tagged with the number of the input it came from, so
//! that the caller decides what a name seen twice means.

use super::results::{Columns, ResultRow, ResultsWriter};
use super::summary::Tally;
use super::{io_error, BatchError};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::io::{self, BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};

/// Rows sorted in memory at once: about 25 MB of them.
pub(crate) const RUN_ROWS: usize = 200_000;

/// A row and the number of the input it came from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tagged {
    /// The input's number, as the caller gave it.
    pub(crate) source: u32,
    /// The row.
    pub(crate) row: ResultRow,
}

/// Collects rows, then gives them back sorted by map name.
pub(crate) struct RowSorter {
    scratch_dir: PathBuf,
    run_rows: usize,
    buffer: Vec<Tagged>,
    runs: ScratchFiles,
}

impl RowSorter {
    /// A sorter whose scratch files go into `scratch_dir` (that of the
    /// results, so that they are on a disk with room for them).
    pub(crate) fn new(scratch_dir: &Path) -> Self {
        RowSorter::with_run_rows(scratch_dir, RUN_ROWS)
    }

    /// A sorter that spills every `run_rows` rows (tests use small runs).
    pub(crate) fn with_run_rows(scratch_dir: &Path, run_rows: usize) -> Self {
        let scratch_dir = if scratch_dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            scratch_dir.to_path_buf()
        };
        RowSorter {
            scratch_dir,
            run_rows: run_rows.max(1),
            buffer: Vec::new(),
            runs: ScratchFiles(Vec::new()),
        }
    }

    /// Adds a row from input number `source`.
    pub(crate) fn push(&mut self, source: u32, row: ResultRow) -> io::Result<()> {
        self.buffer.push(Tagged { source, row });
        if self.buffer.len() >= self.run_rows {
            self.spill()?;
        }
        Ok(())
    }

    /// Sorts the buffer and writes it to a new scratch file.
    fn spill(&mut self) -> io::Result<()> {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        self.buffer.sort_by(|a, b| a.row.map.cmp(&b.row.map));
        let path = self.scratch_dir.join(format!(
            ".sobot-sort-{}-{}.tmp",
            std::process::id(),
            NEXT.fetch_add(1, AtomicOrdering::Relaxed)
        ));
        // Listed before it is written, so that it is removed whatever happens.
        self.runs.0.push(path.clone());
        let mut out = io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&path)?);
        for t in self.buffer.drain(..) {
            write!(out, "{},{}", t.source, t.row.to_line())?;
        }
        out.flush()
    }

    /// The rows, sorted by map name; rows of the same name in the order
    /// they were pushed.
    pub(crate) fn finish(mut self) -> io::Result<SortedRows> {
        if self.runs.0.is_empty() {
            self.buffer.sort_by(|a, b| a.row.map.cmp(&b.row.map));
            return Ok(SortedRows::Memory(
                std::mem::take(&mut self.buffer).into_iter(),
            ));
        }
        if !self.buffer.is_empty() {
            self.spill()?;
        }
        let files = std::mem::replace(&mut self.runs, ScratchFiles(Vec::new()));
        let mut readers = Vec::with_capacity(files.0.len());
        for path in &files.0 {
            readers.push(io::BufReader::with_capacity(
                1 << 16,
                std::fs::File::open(path)?,
            ));
        }
        let mut merge = RunMerge {
            readers,
            heap: BinaryHeap::new(),
            _files: files,
            line: String::new(),
        };
        for run in 0..merge.readers.len() {
            merge.refill(run)?;
        }
        Ok(SortedRows::Runs(merge))
    }
}

/// Scratch files, removed when dropped.
struct ScratchFiles(Vec<PathBuf>);

impl Drop for ScratchFiles {
    fn drop(&mut self) {
        for path in &self.0 {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// Sorted rows, from memory or merged from the runs on disk.
pub(crate) enum SortedRows {
    /// Everything fitted in one run.
    Memory(std::vec::IntoIter<Tagged>),
    /// Sorted runs on disk, merged.
    Runs(RunMerge),
}

impl Iterator for SortedRows {
    type Item = io::Result<Tagged>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            SortedRows::Memory(rows) => rows.next().map(Ok),
            SortedRows::Runs(merge) => merge.next(),
        }
    }
}

/// The k-way merge of sorted runs: the heap holds the next row of each
/// run; ties go to the earlier run, which keeps the sort stable.
pub(crate) struct RunMerge {
    readers: Vec<io::BufReader<std::fs::File>>,
    heap: BinaryHeap<Head>,
    line: String,
    _files: ScratchFiles,
}

/// The next row of run `run`, ordered for a min-heap on (name, run).
struct Head {
    tagged: Tagged,
    run: usize,
}

impl Ord for Head {
    fn cmp(&self, other: &Self) -> Ordering {
        (other.tagged.row.map.as_str(), other.run).cmp(&(self.tagged.row.map.as_str(), self.run))
    }
}

impl PartialOrd for Head {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Head {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Head {}

impl RunMerge {
    /// Reads the next row of `run` onto the heap, if it has one.
    fn refill(&mut self, run: usize) -> io::Result<()> {
        self.line.clear();
        if self.readers[run].read_line(&mut self.line)? == 0 {
            return Ok(());
        }
        let bad = || {
            io::Error::new(
                io::ErrorKind::InvalidData,
                "a scratch file of the sort is damaged",
            )
        };
        let (source, rest) = self.line.split_once(',').ok_or_else(bad)?;
        let source = source.parse().map_err(|_| bad())?;
        let row = ResultRow::parse(rest.trim_end_matches('\n')).ok_or_else(bad)?;
        self.heap.push(Head {
            tagged: Tagged { source, row },
            run,
        });
        Ok(())
    }

    fn next(&mut self) -> Option<io::Result<Tagged>> {
        let head = self.heap.pop()?;
        Some(self.refill(head.run).map(|()| head.tagged))
    }
}

/// Writes `sorted` as the results file `path` (with the optional
/// `columns`), one row per map name: of
/// two rows of the same name, `keep_new(kept, new)` says whether the new
/// one replaces the one kept so far, or refuses them both. Returns the
/// tally of the rows written and the file, which replaces `path` when
/// committed.
///
/// # Errors
/// What `keep_new` returns; I/O errors.
pub(crate) fn write_one_row_per_name(
    path: &Path,
    sorted: SortedRows,
    columns: Columns,
    mut keep_new: impl FnMut(&Tagged, &Tagged) -> Result<bool, BatchError>,
) -> Result<(Tally, ResultsWriter), BatchError> {
    let mut out = ResultsWriter::create(path, columns).map_err(io_error(path))?;
    let mut tally = Tally::default();
    let mut write = |t: &Tagged| -> Result<(), BatchError> {
        tally.add(&t.row);
        out.write(&t.row).map_err(io_error(path))
    };
    let mut pending: Option<Tagged> = None;
    for tagged in sorted {
        let tagged = tagged.map_err(io_error(path))?;
        match pending.take() {
            Some(kept) if kept.row.map == tagged.row.map => {
                pending = Some(if keep_new(&kept, &tagged)? {
                    tagged
                } else {
                    kept
                });
            }
            Some(kept) => {
                write(&kept)?;
                pending = Some(tagged);
            }
            None => pending = Some(tagged),
        }
    }
    if let Some(last) = pending {
        write(&last)?;
    }
    Ok((tally, out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::test_row;
    use crate::sim::Outcome;

    fn row(map: &str, steps: u64) -> ResultRow {
        ResultRow {
            steps,
            path_length_m: 0.1 + 0.2,
            min_clearance_m: f64::INFINITY,
            final_distance_to_goal_m: 1.0 / 3.0,
            ..test_row(map, Outcome::Goal, steps as f64 * 0.05)
        }
    }

    /// The rows of `names` (steps = position) through a sorter with runs of `run_rows`.
    fn sorted(dir: &Path, names: &[&str], run_rows: usize) -> Vec<(String, u64, u32)> {
        let mut sorter = RowSorter::with_run_rows(dir, run_rows);
        for (i, n) in names.iter().enumerate() {
            sorter.push(i as u32 % 3, row(n, i as u64)).unwrap();
        }
        sorter
            .finish()
            .unwrap()
            .map(|t| {
                let t = t.unwrap();
                (t.row.map, t.row.steps, t.source)
            })
            .collect()
    }

    #[test]
    fn spilled_runs_merge_into_the_same_stable_order_as_one_run() {
        let dir = tempfile::tempdir().unwrap();
        let names: Vec<String> = (0..97u64)
            .map(|i| format!("m{:03}", (i * 37) % 41))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let in_memory = sorted(dir.path(), &names, usize::MAX);
        // The in-memory sort is a stable sort by name.
        let mut expected: Vec<(String, u64, u32)> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.to_string(), i as u64, i as u32 % 3))
            .collect();
        expected.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(in_memory, expected);
        for run_rows in [1, 2, 7, 50, 96, 97] {
            assert_eq!(
                sorted(dir.path(), &names, run_rows),
                expected,
                "runs of {run_rows}"
            );
        }
        // Every scratch file is gone.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn scratch_files_go_even_when_the_rows_are_not_read() {
        let dir = tempfile::tempdir().unwrap();
        let mut sorter = RowSorter::with_run_rows(dir.path(), 2);
        for i in 0..5 {
            sorter.push(0, row(&format!("m{i}"), i)).unwrap();
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        let mut rows = sorter.finish().unwrap();
        assert_eq!(rows.next().unwrap().unwrap().row.map, "m0");
        drop(rows);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
