//! The results file: one CSV row per map, appended and flushed as maps
//! finish, read back tolerantly (a torn last line is dropped), and
//! rewritten sorted at the end.

use crate::oracle::{OracleVerdict, Solvability};
use crate::sim::{Outcome, RunResult};
use std::io::{self, BufRead, Write};
use std::path::Path;

/// The results file's header.
pub const RESULTS_HEADER: &str =
    "map,outcome,steps,sim_time_s,path_length_m,min_clearance_m,final_distance_to_goal_m";

/// The header of a batch run with noise: one more column, the distance
/// between the robot's final true position and its brain's estimate (m;
/// `NaN` for a brain without an estimate).
pub const RESULTS_HEADER_WITH_ODOMETRY: &str = "map,outcome,steps,sim_time_s,path_length_m,\
min_clearance_m,final_distance_to_goal_m,final_odometry_error_m";

/// The columns a batch run with `--oracle` adds at the end of each row.
pub const ORACLE_COLUMNS: &str = "solvable,shortest_path_m,path_ratio";

/// Which optional columns a results file has, after the seven every file has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Columns {
    /// `final_odometry_error_m` (a batch with noise).
    pub odometry: bool,
    /// [`ORACLE_COLUMNS`] (a batch with `--oracle`).
    pub oracle: bool,
}

impl Columns {
    /// Every combination, the plain file first.
    const ALL: [Columns; 4] = [
        Columns {
            odometry: false,
            oracle: false,
        },
        Columns {
            odometry: true,
            oracle: false,
        },
        Columns {
            odometry: false,
            oracle: true,
        },
        Columns {
            odometry: true,
            oracle: true,
        },
    ];

    /// The header line of a file with these columns (no newline).
    pub fn header(self) -> String {
        let base = if self.odometry {
            RESULTS_HEADER_WITH_ODOMETRY
        } else {
            RESULTS_HEADER
        };
        if self.oracle {
            format!("{base},{ORACLE_COLUMNS}")
        } else {
            base.to_string()
        }
    }

    /// The columns `row` has.
    pub fn of(row: &ResultRow) -> Self {
        Columns {
            odometry: row.final_odometry_error_m.is_some(),
            oracle: row.oracle.is_some(),
        }
    }

    /// What a file with these columns lacks or has that `other` does not,
    /// as words for an error message: "the odometry column
    /// (`final_odometry_error_m`)", "the oracle's columns (...)".
    pub fn difference(self, other: Columns) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.odometry != other.odometry {
            out.push("the odometry column (`final_odometry_error_m`, a batch with noise)");
        }
        if self.oracle != other.oracle {
            out.push("the oracle's columns (`solvable,shortest_path_m,path_ratio`, a batch with --oracle)");
        }
        out
    }
}

/// What the oracle says of a map, as a results row holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OracleCells {
    /// Whether the map's goal is surely reachable, surely not, or neither shown.
    pub solvable: Solvability,
    /// The shortest collision-free path (m); `None` unless `solvable` is Yes.
    pub shortest_path_m: Option<f64>,
    /// The path driven over the shortest; `None` unless the run reached
    /// the goal on a solvable map with a shortest path longer than 0.
    pub path_ratio: Option<f64>,
}

impl OracleCells {
    /// The cells of a run whose outcome is `outcome` and whose robots
    /// drove `path_length_m` in all, on a map with the oracle's `verdict`.
    pub fn new(verdict: &OracleVerdict, outcome: Outcome, path_length_m: f64) -> Self {
        let path_ratio = verdict
            .shortest_path_m
            .filter(|_| outcome == Outcome::Goal)
            .and_then(|shortest| crate::oracle::path_ratio(path_length_m, shortest));
        OracleCells {
            solvable: verdict.solvable,
            shortest_path_m: verdict.shortest_path_m,
            path_ratio,
        }
    }
}

/// One map's result.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultRow {
    /// The map's name (for files: its path below the maps directory, without `.toml`).
    pub map: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Length of the true path (m).
    pub path_length_m: f64,
    /// Smallest true distance between the robot and any obstacle during the run (m).
    pub min_clearance_m: f64,
    /// True distance from the final position to the goal (m).
    pub final_distance_to_goal_m: f64,
    /// In a batch with noise, the odometry's final error (m; `NaN` when
    /// the brain keeps no estimate); `None` (and no column) without noise.
    pub final_odometry_error_m: Option<f64>,
    /// In a batch with `--oracle`, what the oracle says of the map;
    /// `None` (and no columns) without.
    pub oracle: Option<OracleCells>,
}

/// A plain row for tests: `outcome` after `sim_time_s` at 20 steps a
/// second, 1 m driven, 0.1 m of clearance, ending on the goal, no noise
/// or oracle columns; a test changes the fields it is about with
/// `ResultRow { field: value, ..test_row(..) }`.
#[cfg(test)]
pub(crate) fn test_row(map: &str, outcome: Outcome, sim_time_s: f64) -> ResultRow {
    ResultRow {
        map: map.into(),
        outcome,
        steps: (sim_time_s * 20.0) as u64,
        sim_time_s,
        path_length_m: 1.0,
        min_clearance_m: 0.1,
        final_distance_to_goal_m: 0.0,
        final_odometry_error_m: None,
        oracle: None,
    }
}

impl ResultRow {
    /// The row for a finished run of the map called `map`.
    pub fn new(map: &str, r: &RunResult) -> Self {
        ResultRow {
            map: map.to_string(),
            outcome: r.outcome,
            steps: r.steps,
            sim_time_s: r.sim_time_s,
            path_length_m: r.path_length_m,
            min_clearance_m: r.min_clearance_m,
            final_distance_to_goal_m: r.final_distance_to_goal_m,
            final_odometry_error_m: None,
            oracle: None,
        }
    }

    /// The row with the odometry column, for a batch with noise.
    pub fn with_odometry(mut self, r: &RunResult) -> Self {
        self.final_odometry_error_m = Some(r.final_estimate_error_m.unwrap_or(f64::NAN));
        self
    }

    /// The row with the oracle's columns for a map with `verdict`.
    pub fn with_oracle(mut self, verdict: &OracleVerdict) -> Self {
        self.oracle = Some(OracleCells::new(verdict, self.outcome, self.path_length_m));
        self
    }

    /// The row as one CSV line, newline included. Floats are written in
    /// their shortest round-trip form, so reading the line back gives the
    /// same row. The optional columns are there when the row has them;
    /// an oracle cell without a value is empty.
    pub fn to_line(&self) -> String {
        let odometry = self
            .final_odometry_error_m
            .map(|e| format!(",{e}"))
            .unwrap_or_default();
        let oracle = self
            .oracle
            .map(|o| {
                let cell = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
                format!(
                    ",{},{},{}",
                    o.solvable,
                    cell(o.shortest_path_m),
                    cell(o.path_ratio)
                )
            })
            .unwrap_or_default();
        format!(
            "{},{},{},{},{},{},{}{odometry}{oracle}\n",
            quote(&self.map),
            self.outcome,
            self.steps,
            self.sim_time_s,
            self.path_length_m,
            self.min_clearance_m,
            self.final_distance_to_goal_m
        )
    }

    /// Parses a line written by [`ResultRow::to_line`] (without its
    /// newline). Which optional columns it has follows from how many
    /// fields it has: 7, 8 (odometry), 10 (oracle) or 11 (both).
    pub fn parse(line: &str) -> Option<ResultRow> {
        let (map, rest) = unquote(line)?;
        let f: Vec<&str> = rest.split(',').collect();
        let (odometry, oracle) = match f.len() {
            6 => (None, None),
            7 => (Some(f[6]), None),
            9 => (None, Some(&f[6..9])),
            10 => (Some(f[6]), Some(&f[7..10])),
            _ => return None,
        };
        let outcome: Outcome = f[0].parse().ok()?;
        let cell = |s: &str| -> Option<Option<f64>> {
            if s.is_empty() {
                Some(None)
            } else {
                s.parse().ok().map(Some)
            }
        };
        let oracle = match oracle {
            Some(o) => Some(OracleCells {
                solvable: o[0].parse().ok()?,
                shortest_path_m: cell(o[1])?,
                path_ratio: cell(o[2])?,
            }),
            None => None,
        };
        Some(ResultRow {
            map,
            outcome,
            steps: f[1].parse().ok()?,
            sim_time_s: f[2].parse().ok()?,
            path_length_m: f[3].parse().ok()?,
            min_clearance_m: f[4].parse().ok()?,
            final_distance_to_goal_m: f[5].parse().ok()?,
            final_odometry_error_m: match odometry {
                Some(e) => Some(e.parse().ok()?),
                None => None,
            },
            oracle,
        })
    }
}

/// Quotes a name if it holds a comma, quote or line break (RFC 4180).
pub(crate) fn quote(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
    }
}

/// The first field of `line` (quoted or not) and the rest after its comma.
fn unquote(line: &str) -> Option<(String, &str)> {
    if let Some(body) = line.strip_prefix('"') {
        let mut name = String::new();
        let mut chars = body.char_indices();
        while let Some((i, c)) = chars.next() {
            if c == '"' {
                if body[i + 1..].starts_with('"') {
                    name.push('"');
                    chars.next();
                } else {
                    return Some((name, body[i + 1..].strip_prefix(',')?));
                }
            } else {
                name.push(c);
            }
        }
        None
    } else {
        let (name, rest) = line.split_once(',')?;
        Some((name.to_string(), rest))
    }
}

/// What was recovered from an existing results file.
#[derive(Debug, Default)]
pub struct Recovered {
    /// The complete rows, in file order.
    pub rows: Vec<ResultRow>,
    /// Lines that were dropped: a torn last line, or lines that do not
    /// parse (or do not have the header's columns).
    pub dropped: usize,
    /// Whether the header has the odometry column (a batch with noise).
    pub odometry: bool,
    /// Whether the header has the oracle's columns (a batch with `--oracle`).
    pub oracle: bool,
}

/// What reading a results file found besides its rows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ResultsHeader {
    /// Whether the header has the odometry column (a batch with noise).
    pub odometry: bool,
    /// Whether the header has the oracle's columns (a batch with `--oracle`).
    pub oracle: bool,
    /// Lines that were dropped: torn, unreadable, or without the header's columns.
    pub dropped: usize,
}

impl ResultsHeader {
    /// The optional columns the header has.
    pub fn columns(&self) -> Columns {
        Columns {
            odometry: self.odometry,
            oracle: self.oracle,
        }
    }
}

/// Reads the rows of a results file. A missing file is empty. Only lines
/// ending in a newline count: a batch killed mid-write leaves a torn last
/// line, which is dropped (and so is anything else that does not parse).
///
/// # Errors
/// Reading the file, or a first line that is not the results header.
pub fn read_results(path: &Path) -> io::Result<Recovered> {
    let mut rows = Vec::new();
    let header = for_each_result(path, |row| {
        rows.push(row);
        Ok::<(), io::Error>(())
    })?;
    Ok(Recovered {
        rows,
        dropped: header.dropped,
        odometry: header.odometry,
        oracle: header.oracle,
    })
}

/// Reads a results file as [`read_results`] does, one row at a time, and
/// hands each row to `each` in file order; returns what the header said
/// and how many lines were dropped. Memory does not grow with the file.
/// The first error `each` returns stops the reading and is returned.
///
/// # Errors
/// As [`read_results`], or what `each` returns.
pub fn for_each_result<E: From<io::Error>>(
    path: &Path,
    mut each: impl FnMut(ResultRow) -> Result<(), E>,
) -> Result<ResultsHeader, E> {
    let mut out = ResultsHeader::default();
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(e.into()),
    };
    let mut reader = io::BufReader::with_capacity(1 << 16, file);
    let mut line = Vec::new();
    // Only lines that end in a newline are complete.
    let mut next_line = |line: &mut Vec<u8>| -> io::Result<Option<bool>> {
        line.clear();
        let n = reader.read_until(b'\n', line)?;
        Ok((n > 0).then(|| line.ends_with(b"\n")))
    };
    let (complete, header) = match next_line(&mut line)? {
        None => return Ok(out),
        Some(complete) => (complete, String::from_utf8_lossy(&line).into_owned()),
    };
    let columns = Columns::ALL
        .into_iter()
        .find(|c| c.header() == header.trim_end());
    let columns = match columns {
        Some(c) => c,
        // A header torn while the file was being started: no rows yet.
        None if !complete && Columns::ALL.iter().any(|c| c.header().starts_with(&header)) => {
            return Ok(out)
        }
        None => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("not a sobot results file (expected the header `{RESULTS_HEADER}`)"),
            )
            .into())
        }
    };
    (out.odometry, out.oracle) = (columns.odometry, columns.oracle);
    while let Some(complete) = next_line(&mut line)? {
        let text = String::from_utf8_lossy(&line);
        let row = text
            .strip_suffix('\n')
            .filter(|_| complete)
            .and_then(|l| ResultRow::parse(l.trim_end_matches('\r')));
        match row {
            Some(row) if Columns::of(&row) == columns => each(row)?,
            _ => out.dropped += 1,
        }
    }
    Ok(out)
}

/// The results file's bytes: header, then `rows` sorted by map name. The
/// header has an optional column when any row has it (and then every row
/// has it: `NaN` for a missing odometry error, an `unknown` verdict for a
/// missing oracle's).
#[cfg(test)]
fn sorted_results_bytes(rows: &mut [ResultRow]) -> Vec<u8> {
    let columns = Columns {
        odometry: rows.iter().any(|r| r.final_odometry_error_m.is_some()),
        oracle: rows.iter().any(|r| r.oracle.is_some()),
    };
    results_bytes(rows, columns)
}

/// As [`sorted_results_bytes`], with the optional columns asked for.
#[cfg(test)]
fn results_bytes(rows: &mut [ResultRow], columns: Columns) -> Vec<u8> {
    rows.sort_by(|a, b| a.map.cmp(&b.map));
    let mut out = Vec::with_capacity(64 * (rows.len() + 1));
    // Writing into a Vec cannot fail.
    let _ = writeln!(out, "{}", columns.header());
    for r in rows.iter() {
        out.extend_from_slice(in_columns(r, columns).to_line().as_bytes());
    }
    out
}

/// The row with exactly the optional `columns`: a missing odometry error
/// is `NaN`, a missing oracle's verdict `unknown`.
fn in_columns(row: &ResultRow, columns: Columns) -> std::borrow::Cow<'_, ResultRow> {
    if Columns::of(row) == columns {
        return std::borrow::Cow::Borrowed(row);
    }
    let odometry = row.final_odometry_error_m.unwrap_or(f64::NAN);
    let oracle = row.oracle.unwrap_or(OracleCells {
        solvable: Solvability::Unknown,
        shortest_path_m: None,
        path_ratio: None,
    });
    std::borrow::Cow::Owned(ResultRow {
        final_odometry_error_m: columns.odometry.then_some(odometry),
        oracle: columns.oracle.then_some(oracle),
        ..row.clone()
    })
}

/// A results file written row by row into a temporary file beside it,
/// which [`ResultsWriter::commit`] renames into place: a reader sees the
/// old file or the whole new one, never a part.
pub(crate) struct ResultsWriter {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    file: Option<io::BufWriter<std::fs::File>>,
    columns: Columns,
}

impl ResultsWriter {
    /// Starts the file with its header, with the optional `columns`.
    pub(crate) fn create(path: &Path, columns: Columns) -> io::Result<Self> {
        let tmp = crate::files::temporary_beside(path, "rows");
        let mut file = io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&tmp)?);
        let mut writer = ResultsWriter {
            path: path.to_path_buf(),
            tmp,
            file: None,
            columns,
        };
        writeln!(file, "{}", columns.header())?;
        writer.file = Some(file);
        Ok(writer)
    }

    /// Appends a row, in the file's columns.
    pub(crate) fn write(&mut self, row: &ResultRow) -> io::Result<()> {
        match &mut self.file {
            Some(f) => f.write_all(in_columns(row, self.columns).to_line().as_bytes()),
            None => Err(io::Error::other("the results file is already committed")),
        }
    }

    /// Syncs the file and renames it into place.
    pub(crate) fn commit(mut self) -> io::Result<()> {
        if let Some(f) = self.file.take() {
            let file = f.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            std::fs::rename(&self.tmp, &self.path)?;
        }
        Ok(())
    }
}

impl Drop for ResultsWriter {
    /// A writer dropped before its commit leaves no temporary file behind.
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(map: &str) -> ResultRow {
        ResultRow {
            map: map.into(),
            outcome: Outcome::Goal,
            steps: 12,
            sim_time_s: 0.6,
            path_length_m: 0.1 + 0.2,
            min_clearance_m: f64::INFINITY,
            final_distance_to_goal_m: 1.0 / 3.0,
            final_odometry_error_m: None,
            oracle: None,
        }
    }

    #[test]
    fn rows_round_trip_through_their_line() {
        for name in ["plain", "with,comma", "with \"quotes\", too", "sub/dir/x"] {
            let r = row(name);
            let line = r.to_line();
            assert_eq!(ResultRow::parse(line.trim_end()), Some(r), "{line}");
        }
    }

    #[test]
    fn a_torn_last_line_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        let full = format!(
            "{RESULTS_HEADER}\n{}{}",
            row("a").to_line(),
            row("b").to_line()
        );
        for cut in 0..full.len() {
            std::fs::write(&path, &full[..cut]).unwrap();
            let rec = read_results(&path).unwrap();
            let complete = full[..cut].matches('\n').count().saturating_sub(1);
            assert_eq!(rec.rows.len(), complete, "cut at {cut}");
            assert_eq!(rec.rows, [row("a"), row("b")][..complete].to_vec());
        }
    }

    #[test]
    fn the_odometry_column_round_trips_and_is_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        let noisy = |map: &str, e: f64| ResultRow {
            final_odometry_error_m: Some(e),
            ..row(map)
        };
        let mut rows = vec![noisy("b", f64::NAN), noisy("a", 0.125)];
        let bytes = sorted_results_bytes(&mut rows);
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert!(text.starts_with(&format!("{RESULTS_HEADER_WITH_ODOMETRY}\n")));
        assert!(text.ends_with(",0.3333333333333333,NaN\n"), "{text}");
        std::fs::write(&path, &bytes).unwrap();
        let rec = read_results(&path).unwrap();
        assert!(rec.odometry);
        assert_eq!(rec.rows[0], noisy("a", 0.125));
        assert!(rec.rows[1].final_odometry_error_m.unwrap().is_nan());
        // A plain row in a file with the column (or the reverse) is dropped.
        std::fs::write(&path, [&bytes[..], row("c").to_line().as_bytes()].concat()).unwrap();
        assert_eq!(read_results(&path).unwrap().dropped, 1);
        // Without noise, the bytes are what they always were.
        let mut plain = vec![row("a")];
        assert_eq!(
            sorted_results_bytes(&mut plain),
            format!("{RESULTS_HEADER}\n{}", row("a").to_line()).into_bytes()
        );
    }

    #[test]
    fn every_combination_of_columns_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        let verdicts = [
            OracleCells {
                solvable: Solvability::Yes,
                shortest_path_m: Some(0.95),
                path_ratio: Some(1.0 / 0.95),
            },
            OracleCells {
                solvable: Solvability::No,
                shortest_path_m: None,
                path_ratio: None,
            },
        ];
        for columns in Columns::ALL {
            let rows: Vec<ResultRow> = verdicts
                .iter()
                .enumerate()
                .map(|(i, &cells)| ResultRow {
                    final_odometry_error_m: columns.odometry.then_some(0.5),
                    oracle: columns.oracle.then_some(cells),
                    ..row(&format!("m{i}"))
                })
                .collect();
            let bytes = sorted_results_bytes(&mut rows.clone());
            let text = String::from_utf8(bytes.clone()).unwrap();
            assert!(text.starts_with(&format!("{}\n", columns.header())));
            if columns.oracle {
                assert!(text.contains(",no,,\n"), "{text}");
            }
            std::fs::write(&path, &bytes).unwrap();
            let rec = read_results(&path).unwrap();
            assert_eq!(
                (rec.odometry, rec.oracle),
                (columns.odometry, columns.oracle)
            );
            assert_eq!((rec.rows, rec.dropped), (rows, 0));
        }
    }

    #[test]
    fn a_foreign_file_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        std::fs::write(&path, "name,age\nbob,3\n").unwrap();
        assert!(read_results(&path).is_err());
    }
}
