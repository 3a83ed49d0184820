//! Paired comparison of two batches over the same maps: which maps changed
//! outcome (goal → timeout, timeout → goal, ...), each side's rates with a
//! paired test of the goal rate, the time to goal and path length on the
//! maps both reached, and the maps that changed, worst first.
//!
//! Two results files are comparable only when they hold the same maps:
//! the same set of map names always, and the same map set and shard where
//! both have a record beside them ([`crate::batch::Provenance`]). Anything
//! else may differ, which is the point (another brain, its parameters,
//! another time limit).
//!
//! ```
//! use sobot::batch::ResultRow;
//! use sobot::compare::compare;
//! use sobot::sim::Outcome;
//! let row = |map: &str, outcome| ResultRow {
//!     map: map.into(),
//!     outcome,
//!     steps: 200,
//!     sim_time_s: 10.0,
//!     path_length_m: 2.0,
//!     min_clearance_m: 0.1,
//!     final_distance_to_goal_m: 0.0,
//!     final_odometry_error_m: None,
//!     oracle: None,
//! };
//! let a = [row("m1", Outcome::Goal), row("m2", Outcome::Goal), row("m3", Outcome::Timeout)];
//! let b = [row("m1", Outcome::Goal), row("m2", Outcome::Collision), row("m3", Outcome::Goal)];
//! let c = compare(&a, &b)?;
//! assert_eq!((c.goal_test.goal_to_not, c.goal_test.not_to_goal), (1, 1));
//! assert_eq!(c.changed[0].map, "m2"); // goal → collision: the worst change first
//! # Ok::<(), sobot::compare::CompareError>(())
//! ```

mod report;
mod stats;

pub use report::{changed_csv, text_report, time_chart};
pub use stats::{mcnemar_exact_p, percentile};

use crate::batch::{provenance_path, read_results, MapSet, Provenance, ResultRow};
use crate::sim::Outcome;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why two results files cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A file could not be read, or is not a results file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A record beside a results file could not be read.
    #[error(transparent)]
    Record(#[from] crate::batch::BatchError),
    /// The files are not over the same maps (or a file names a map twice,
    /// or holds none).
    #[error("{0}")]
    DifferentMaps(String),
}

/// One side of a comparison: where its results come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    /// The results file, as given.
    pub file: String,
    /// The record beside it, if it has one.
    pub record: Option<Provenance>,
}

/// How many maps went from one outcome (in A) to another (in B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Transition {
    /// The outcome in A.
    pub from: Outcome,
    /// The outcome in B.
    pub to: Outcome,
    /// How many maps.
    pub maps: usize,
}

/// One outcome's share of the maps on each side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// The outcome.
    pub outcome: Outcome,
    /// Maps with it in A, and their share of all maps.
    pub a_maps: usize,
    /// Its share of the maps in A (0..1).
    pub a: f64,
    /// Maps with it in B.
    pub b_maps: usize,
    /// Its share of the maps in B (0..1).
    pub b: f64,
    /// `b - a`.
    pub difference: f64,
}

/// The exact McNemar test of the goal rate: goal vs not goal, paired by map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GoalTest {
    /// Maps that reached the goal in A and not in B.
    pub goal_to_not: u64,
    /// Maps that reached the goal in B and not in A.
    pub not_to_goal: u64,
    /// The two-sided exact p-value ([`mcnemar_exact_p`] of the two counts).
    pub p_value: f64,
}

/// The median and 90th percentile (nearest rank) of one measure on each
/// side, over the same maps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// A's median.
    pub a_median: f64,
    /// B's median.
    pub b_median: f64,
    /// A's 90th percentile.
    pub a_p90: f64,
    /// B's 90th percentile.
    pub b_p90: f64,
    /// The median, over the maps, of B's value less A's.
    pub median_change: f64,
}

/// The runs of the maps that reached the goal on both sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BothReached {
    /// How many maps.
    pub maps: usize,
    /// Simulated time to the goal (s); `None` without such maps.
    pub time_to_goal_s: Option<Spread>,
    /// Length of the path to the goal (m).
    pub path_length_m: Option<Spread>,
}

/// How one run ended, for the list of changed maps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunEnd {
    /// The outcome.
    pub outcome: Outcome,
    /// When it ended (s simulated).
    pub sim_time_s: f64,
    /// Its path length (m).
    pub path_length_m: f64,
}

impl RunEnd {
    fn of(row: &ResultRow) -> Self {
        RunEnd {
            outcome: row.outcome,
            sim_time_s: row.sim_time_s,
            path_length_m: row.path_length_m,
        }
    }
}

/// A map whose outcome differs between A and B.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChangedMap {
    /// The map's name.
    pub map: String,
    /// Its run in A.
    pub a: RunEnd,
    /// Its run in B.
    pub b: RunEnd,
}

/// Everything a comparison found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The first file (A), when compared from files.
    pub a: Option<Side>,
    /// The second file (B).
    pub b: Option<Side>,
    /// How B's batch differs from A's, as their records say (empty
    /// without both records, or when they are the same batch).
    pub differences: Vec<String>,
    /// Maps compared.
    pub maps: usize,
    /// Every (A outcome, B outcome) pair with at least one map, in the
    /// order of [`Outcome::ALL`].
    pub transitions: Vec<Transition>,
    /// Each outcome's rate on both sides, in the order of [`Outcome::ALL`].
    pub rates: Vec<Rate>,
    /// The paired test of the goal rate.
    pub goal_test: GoalTest,
    /// Time and path on the maps both reached.
    pub both_reached: BothReached,
    /// The maps that changed outcome, worst first: goal → failure (the
    /// worst failure first: collision, fault, unreachable, timeout), then
    /// one failure → another, then failure → goal; by name within each.
    pub changed: Vec<ChangedMap>,
    /// Every map's two runs (A's, B's), in name order: what the chart
    /// draws. Not in the JSON, which lists only the changed maps.
    #[serde(skip)]
    pub pairs: Vec<(RunEnd, RunEnd)>,
}

impl Comparison {
    /// How many maps went from `from` in A to `to` in B.
    pub fn transition(&self, from: Outcome, to: Outcome) -> usize {
        self.transitions
            .iter()
            .find(|t| t.from == from && t.to == to)
            .map_or(0, |t| t.maps)
    }
}

/// Compares the rows of two batches, map by map.
///
/// # Errors
/// [`CompareError::DifferentMaps`] when the two do not hold the same set
/// of map names, or one names a map twice, or they hold none.
pub fn compare(a: &[ResultRow], b: &[ResultRow]) -> Result<Comparison, CompareError> {
    let a = sorted_unique(a, "A")?;
    let b = sorted_unique(b, "B")?;
    same_names(&a, &b, ["A", "B"])?;
    let maps = a.len();

    let index = |o: Outcome| Outcome::ALL.iter().position(|&x| x == o).unwrap_or(0);
    let mut matrix = [[0usize; Outcome::ALL.len()]; Outcome::ALL.len()];
    let mut changed = Vec::new();
    let (mut times_a, mut times_b, mut time_changes) = (Vec::new(), Vec::new(), Vec::new());
    let (mut paths_a, mut paths_b, mut path_changes) = (Vec::new(), Vec::new(), Vec::new());
    let mut pairs = Vec::with_capacity(maps);
    for (ra, rb) in a.iter().zip(&b) {
        matrix[index(ra.outcome)][index(rb.outcome)] += 1;
        pairs.push((RunEnd::of(ra), RunEnd::of(rb)));
        if ra.outcome != rb.outcome {
            changed.push(ChangedMap {
                map: ra.map.clone(),
                a: RunEnd::of(ra),
                b: RunEnd::of(rb),
            });
        } else if ra.outcome == Outcome::Goal {
            times_a.push(ra.sim_time_s);
            times_b.push(rb.sim_time_s);
            time_changes.push(rb.sim_time_s - ra.sim_time_s);
            paths_a.push(ra.path_length_m);
            paths_b.push(rb.path_length_m);
            path_changes.push(rb.path_length_m - ra.path_length_m);
        }
    }
    changed.sort_by(|x, y| {
        change_rank(x)
            .cmp(&change_rank(y))
            .then_with(|| x.map.cmp(&y.map))
    });

    let mut transitions = Vec::new();
    for (i, &from) in Outcome::ALL.iter().enumerate() {
        for (j, &to) in Outcome::ALL.iter().enumerate() {
            if matrix[i][j] > 0 {
                transitions.push(Transition {
                    from,
                    to,
                    maps: matrix[i][j],
                });
            }
        }
    }
    let share = |n: usize| {
        if maps == 0 {
            0.0
        } else {
            n as f64 / maps as f64
        }
    };
    let rates = Outcome::ALL
        .iter()
        .enumerate()
        .map(|(i, &outcome)| {
            let a_maps: usize = matrix[i].iter().sum();
            let b_maps: usize = matrix.iter().map(|row| row[i]).sum();
            Rate {
                outcome,
                a_maps,
                a: share(a_maps),
                b_maps,
                b: share(b_maps),
                difference: share(b_maps) - share(a_maps),
            }
        })
        .collect();
    let goal = index(Outcome::Goal);
    let goal_to_not = (matrix[goal].iter().sum::<usize>() - matrix[goal][goal]) as u64;
    let not_to_goal =
        (matrix.iter().map(|row| row[goal]).sum::<usize>() - matrix[goal][goal]) as u64;
    let both = times_a.len();
    Ok(Comparison {
        a: None,
        b: None,
        differences: Vec::new(),
        maps,
        transitions,
        rates,
        goal_test: GoalTest {
            goal_to_not,
            not_to_goal,
            p_value: mcnemar_exact_p(goal_to_not, not_to_goal),
        },
        both_reached: BothReached {
            maps: both,
            time_to_goal_s: spread(&mut times_a, &mut times_b, &mut time_changes),
            path_length_m: spread(&mut paths_a, &mut paths_b, &mut path_changes),
        },
        changed,
        pairs,
    })
}

/// Compares two results files: reads them and their records, refuses
/// files over different maps, and compares their rows.
///
/// # Errors
/// [`CompareError::Io`] for a file that cannot be read or is not a
/// results file; [`CompareError::DifferentMaps`] when the records name
/// different map sets or shards, or the files different maps.
pub fn compare_files(a: &Path, b: &Path) -> Result<Comparison, CompareError> {
    let read = |path: &Path| {
        read_results(path)
            .map(|r| r.rows)
            .map_err(|source| CompareError::Io {
                path: path.to_path_buf(),
                source,
            })
    };
    for path in [a, b] {
        if !path.is_file() {
            return Err(CompareError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such results file"),
            });
        }
    }
    let (rows_a, rows_b) = (read(a)?, read(b)?);
    let (record_a, record_b) = (
        Provenance::read(&provenance_path(a))?,
        Provenance::read(&provenance_path(b))?,
    );
    let (name_a, name_b) = (a.display().to_string(), b.display().to_string());
    let mut differences = Vec::new();
    if let (Some(ra), Some(rb)) = (&record_a, &record_b) {
        if !ra.map_set.same_maps(&rb.map_set) || ra.shard != rb.shard {
            return Err(CompareError::DifferentMaps(format!(
                "{name_a} and {name_b} are results over different maps: {} of {} in {name_a}, \
                 {} of {} in {name_b} (as their records say)",
                ra.share(),
                ra.map_set,
                rb.share(),
                rb.map_set
            )));
        }
        let labels = [format!("in {name_b}"), format!("in {name_a}")];
        differences = rb.batch_differences(ra, [&labels[0], &labels[1]]);
    }
    let rows_a = sorted_unique(&rows_a, &name_a)?;
    let rows_b = sorted_unique(&rows_b, &name_b)?;
    same_names(&rows_a, &rows_b, [&name_a, &name_b])?;
    let mut comparison = compare(&rows_a, &rows_b)?;
    comparison.a = Some(Side {
        file: name_a,
        record: record_a,
    });
    comparison.b = Some(Side {
        file: name_b,
        record: record_b,
    });
    comparison.differences = differences;
    Ok(comparison)
}

/// The rows sorted by name, refusing a name seen twice or no rows at all.
fn sorted_unique(rows: &[ResultRow], what: &str) -> Result<Vec<ResultRow>, CompareError> {
    let mut rows = rows.to_vec();
    rows.sort_by(|x, y| x.map.cmp(&y.map));
    if rows.is_empty() {
        return Err(CompareError::DifferentMaps(format!(
            "{what} holds no results to compare"
        )));
    }
    if let Some(pair) = rows.windows(2).find(|w| w[0].map == w[1].map) {
        return Err(CompareError::DifferentMaps(format!(
            "{what} has two results for map `{}`",
            pair[0].map
        )));
    }
    Ok(rows)
}

/// Refuses two sorted lists of rows that do not name the same maps,
/// saying how many (and a few) are only on either side.
fn same_names(a: &[ResultRow], b: &[ResultRow], names: [&str; 2]) -> Result<(), CompareError> {
    let (mut only_a, mut only_b) = (Vec::new(), Vec::new());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x.map == y.map => {
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x.map < y.map => {
                only_a.push(x.map.as_str());
                i += 1;
            }
            (Some(x), None) => {
                only_a.push(x.map.as_str());
                i += 1;
            }
            (_, Some(y)) => {
                only_b.push(y.map.as_str());
                j += 1;
            }
            (None, None) => break,
        }
    }
    if only_a.is_empty() && only_b.is_empty() {
        return Ok(());
    }
    let some = |list: &[&str]| {
        let shown: Vec<&str> = list.iter().take(3).copied().collect();
        let more = if list.len() > 3 { ", ..." } else { "" };
        format!("{} ({}{more})", list.len(), shown.join(", "))
    };
    let mut parts = Vec::new();
    if !only_a.is_empty() {
        parts.push(format!("{} maps only in {}", some(&only_a), names[0]));
    }
    if !only_b.is_empty() {
        parts.push(format!("{} maps only in {}", some(&only_b), names[1]));
    }
    Err(CompareError::DifferentMaps(format!(
        "{} and {} are results over different maps: {}",
        names[0],
        names[1],
        parts.join("; ")
    )))
}

/// Where a change sorts in the list of changed maps (lower first).
fn change_rank(change: &ChangedMap) -> (u8, u8) {
    // How bad a failure is, worst first.
    let severity = |o: Outcome| match o {
        Outcome::Collision => 0,
        Outcome::Fault => 1,
        Outcome::Unreachable => 2,
        Outcome::Timeout => 3,
        Outcome::Goal => 4,
    };
    match (change.a.outcome, change.b.outcome) {
        (Outcome::Goal, to) => (0, severity(to)),
        (_, Outcome::Goal) => (2, severity(change.a.outcome)),
        (_, to) => (1, severity(to)),
    }
}

fn spread(a: &mut [f64], b: &mut [f64], changes: &mut [f64]) -> Option<Spread> {
    Some(Spread {
        a_median: percentile(a, 0.5)?,
        b_median: percentile(b, 0.5)?,
        a_p90: percentile(a, 0.9)?,
        b_p90: percentile(b, 0.9)?,
        median_change: percentile(changes, 0.5)?,
    })
}

/// The map set of names like `random_0042`, when the names are seed maps
/// and no record says otherwise: for [`report`]'s hint on how to run one.
fn seed_of(name: &str) -> Option<u64> {
    MapSet::Seeds(0..u64::MAX).index_of(name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::test_row;

    fn row(map: &str, outcome: Outcome, time: f64, path: f64) -> ResultRow {
        ResultRow {
            path_length_m: path,
            ..test_row(map, outcome, time)
        }
    }

    /// Ten maps: m0..m4 reach the goal in both, m5 and m6 lose it (to a
    /// timeout and a collision), m7 gains it, m8 goes collision → timeout,
    /// m9 times out in both.
    fn pair() -> (Vec<ResultRow>, Vec<ResultRow>) {
        use Outcome::*;
        let a = vec![
            row("m0", Goal, 10.0, 2.0),
            row("m1", Goal, 12.0, 2.5),
            row("m2", Goal, 14.0, 3.0),
            row("m3", Goal, 20.0, 4.0),
            row("m4", Goal, 40.0, 9.0),
            row("m5", Goal, 30.0, 5.0),
            row("m6", Goal, 15.0, 3.0),
            row("m7", Timeout, 120.0, 7.0),
            row("m8", Collision, 5.0, 1.0),
            row("m9", Timeout, 120.0, 8.0),
        ];
        let b = vec![
            row("m9", Timeout, 120.0, 8.5),
            row("m0", Goal, 11.0, 2.0),
            row("m1", Goal, 12.0, 2.4),
            row("m2", Goal, 16.0, 3.5),
            row("m3", Goal, 19.0, 4.0),
            row("m4", Goal, 50.0, 10.0),
            row("m5", Timeout, 120.0, 6.0),
            row("m6", Collision, 8.0, 1.0),
            row("m7", Goal, 60.0, 9.0),
            row("m8", Timeout, 120.0, 2.0),
        ];
        (a, b)
    }

    #[test]
    fn transitions_rates_and_the_paired_test() {
        let (a, b) = pair();
        let c = compare(&a, &b).unwrap();
        assert_eq!(c.maps, 10);
        use Outcome::*;
        assert_eq!(c.transition(Goal, Goal), 5);
        assert_eq!(c.transition(Goal, Timeout), 1);
        assert_eq!(c.transition(Goal, Collision), 1);
        assert_eq!(c.transition(Timeout, Goal), 1);
        assert_eq!(c.transition(Collision, Timeout), 1);
        assert_eq!(c.transition(Timeout, Timeout), 1);
        assert_eq!(c.transitions.iter().map(|t| t.maps).sum::<usize>(), 10);
        let goal = c.rates.iter().find(|r| r.outcome == Goal).unwrap();
        assert_eq!((goal.a_maps, goal.b_maps), (7, 6));
        assert!((goal.difference - -0.1).abs() < 1e-12);
        let timeout = c.rates.iter().find(|r| r.outcome == Timeout).unwrap();
        assert_eq!((timeout.a_maps, timeout.b_maps), (2, 3));
        assert_eq!(c.rates.len(), Outcome::ALL.len());
        // Two maps lost the goal, one gained it: p = 2 (1 + 3) / 8 = 1.
        assert_eq!((c.goal_test.goal_to_not, c.goal_test.not_to_goal), (2, 1));
        assert_eq!(c.goal_test.p_value, 1.0);
    }

    #[test]
    fn times_and_paths_on_the_maps_both_reached() {
        let (a, b) = pair();
        let both = compare(&a, &b).unwrap().both_reached;
        assert_eq!(both.maps, 5);
        let t = both.time_to_goal_s.unwrap();
        // A: 10 12 14 20 40; B: 11 12 16 19 50; B - A: 1 0 2 -1 10.
        assert_eq!((t.a_median, t.b_median), (14.0, 16.0));
        assert_eq!((t.a_p90, t.b_p90), (40.0, 50.0));
        assert_eq!(t.median_change, 1.0);
        let p = both.path_length_m.unwrap();
        assert_eq!((p.a_median, p.b_median), (3.0, 3.5));
    }

    #[test]
    fn changed_maps_come_worst_first() {
        let (a, b) = pair();
        let c = compare(&a, &b).unwrap();
        let order: Vec<(&str, Outcome, Outcome)> = c
            .changed
            .iter()
            .map(|m| (m.map.as_str(), m.a.outcome, m.b.outcome))
            .collect();
        use Outcome::*;
        assert_eq!(
            order,
            [
                ("m6", Goal, Collision),
                ("m5", Goal, Timeout),
                ("m8", Collision, Timeout),
                ("m7", Timeout, Goal),
            ]
        );
    }

    #[test]
    fn different_maps_are_refused() {
        let (a, mut b) = pair();
        b.retain(|r| r.map != "m3");
        b.push(row("x1", Outcome::Goal, 1.0, 1.0));
        let err = compare(&a, &b).unwrap_err().to_string();
        assert!(err.contains("different maps"), "{err}");
        assert!(err.contains("1 (m3) maps only in A"), "{err}");
        assert!(err.contains("1 (x1) maps only in B"), "{err}");
        let mut twice = a.clone();
        twice.push(row("m3", Outcome::Goal, 1.0, 1.0));
        let err = compare(&twice, &a).unwrap_err().to_string();
        assert!(err.contains("two results for map `m3`"), "{err}");
        assert!(compare(&[], &[]).is_err());
    }

    #[test]
    fn the_report_names_the_worst_change_and_how_to_run_it() {
        let (mut a, mut b) = pair();
        for rows in [&mut a, &mut b] {
            for r in rows.iter_mut() {
                r.map = format!("random_{:04}", r.map[1..].parse::<u32>().unwrap());
            }
        }
        let c = compare(&a, &b).unwrap();
        let text = text_report(&c);
        assert!(
            text.contains("10 maps; outcome in A (rows) and in B (columns):"),
            "{text}"
        );
        assert!(
            text.contains("4 maps changed outcome, worst first:"),
            "{text}"
        );
        assert!(text.contains("random_0006  goal → collision"), "{text}");
        assert!(
            text.contains(
                "sobot random --seed 6 --out random_0006.toml && sobot run --map random_0006.toml"
            ),
            "{text}"
        );
        let csv = String::from_utf8(changed_csv(&c)).unwrap();
        assert_eq!(csv.lines().count(), 5);
        assert!(csv
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("random_0006,goal,collision,15,8,"));
        let png = time_chart(&c, crate::chart::ImageFormat::Png).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        let svg =
            String::from_utf8(time_chart(&c, crate::chart::ImageFormat::Svg).unwrap()).unwrap();
        assert!(
            svg.contains("goal in A only (2)"),
            "the legend counts the lost goals"
        );
    }
}
