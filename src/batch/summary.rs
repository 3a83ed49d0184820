//! A batch's statistics.

use super::results::ResultRow;
use crate::oracle::{Solvability, SplEpisode};
use crate::sim::{BrainRecord, Outcome};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Counts, rates and times of a batch: what `results.summary.json` holds.
/// Everything but `timing` depends only on the rows, so it is identical
/// for the same maps whatever the thread count, sharding or resumption.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchSummary {
    /// Maps in the results.
    pub maps: usize,
    /// Maps in the whole set the results are drawn from (every shard of
    /// it), when known: more than `maps` for one shard, or for a merge
    /// that was allowed to be partial.
    #[serde(default)]
    pub maps_in_set: Option<u64>,
    /// Runs that reached the goal.
    pub goal: usize,
    /// Runs that ended in a collision.
    pub collision: usize,
    /// Runs that timed out.
    pub timeout: usize,
    /// Runs whose brain concluded the goal was out of reach.
    pub unreachable: usize,
    /// Runs the brain stopped on a fault.
    pub fault: usize,
    /// `goal / maps` (0 when there are no maps); likewise the other rates.
    pub goal_rate: f64,
    /// `collision / maps`.
    pub collision_rate: f64,
    /// `timeout / maps`.
    pub timeout_rate: f64,
    /// `unreachable / maps`.
    pub unreachable_rate: f64,
    /// `fault / maps`.
    pub fault_rate: f64,
    /// Median simulated time to the goal over the goal runs (s); `null` without any.
    pub time_to_goal_median_s: Option<f64>,
    /// 90th percentile (nearest rank) of the time to the goal (s).
    pub time_to_goal_p90_s: Option<f64>,
    /// Simulated steps over all maps.
    pub total_steps: u64,
    /// Wall-clock figures of the run that produced the file, when known.
    pub timing: Option<Timing>,
    /// The brain that drove the robots, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brain: Option<BrainRecord>,
    /// Median of the odometry's final error over the maps (m), in a batch
    /// with noise whose brain keeps an estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_odometry_error_median_m: Option<f64>,
    /// The figures built on the oracle's verdicts, in a batch with `--oracle`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oracle: Option<OracleSummary>,
}

/// A batch's figures against the oracle's ground truth: how many maps
/// are solvable, how often the brain got there on those, how directly,
/// and whether its `unreachable` verdicts were right.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OracleSummary {
    /// Maps the oracle finds surely solvable.
    pub solvable: usize,
    /// Maps it finds surely unsolvable.
    pub unsolvable: usize,
    /// Maps it could decide neither way.
    pub unknown: usize,
    /// Solvable maps whose goal was reached.
    pub goal_on_solvable: usize,
    /// `goal_on_solvable / solvable` (0 without solvable maps).
    pub goal_rate_on_solvable: f64,
    /// Solvable maps that ended in a collision.
    pub collision_on_solvable: usize,
    /// Solvable maps the brain called unreachable (wrongly).
    pub unreachable_on_solvable: usize,
    /// Unsolvable maps the brain called unreachable (rightly).
    pub unreachable_on_unsolvable: usize,
    /// `unreachable_on_unsolvable / unsolvable` (0 without unsolvable maps).
    pub unreachable_rate_on_unsolvable: f64,
    /// Success weighted by path length over the solvable maps: the mean
    /// of goal × shortest / max(path, shortest); `null` without solvable maps.
    pub spl: Option<f64>,
    /// Median path driven over the shortest, on solvable maps reached.
    pub path_ratio_median: Option<f64>,
    /// 90th percentile (nearest rank) of that ratio.
    pub path_ratio_p90: Option<f64>,
}

impl OracleSummary {
    /// A one-line account for people.
    pub fn line(&self) -> String {
        let pct = |r: f64| format!("{:.1}%", 100.0 * r);
        let mut s = format!(
            "oracle: {} solvable, {} unsolvable, {} unknown; goal on {} of solvable ({}/{})",
            self.solvable,
            self.unsolvable,
            self.unknown,
            pct(self.goal_rate_on_solvable),
            self.goal_on_solvable,
            self.solvable
        );
        if let Some(spl) = self.spl {
            s += &format!(", SPL {spl:.3}");
        }
        if let (Some(m), Some(p)) = (self.path_ratio_median, self.path_ratio_p90) {
            s += &format!(", path ratio median {m:.3}, p90 {p:.3}");
        }
        s += &format!(
            "; unreachable on {} solvable and {}/{} unsolvable",
            self.unreachable_on_solvable, self.unreachable_on_unsolvable, self.unsolvable
        );
        s
    }
}

/// How long a batch took on the wall clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time of the maps simulated in this invocation (s).
    pub wall_time_s: f64,
    /// Steps simulated in this invocation.
    pub steps: u64,
    /// `steps / wall_time_s`.
    pub steps_per_second: f64,
    /// Worker threads.
    pub threads: usize,
}

impl BatchSummary {
    /// The statistics of `rows`, with optional timing.
    pub fn of(rows: &[ResultRow], timing: Option<Timing>) -> Self {
        let mut tally = Tally::default();
        for r in rows {
            tally.add(r);
        }
        tally.summary(timing, None)
    }

    /// A one-line account for people.
    pub fn line(&self) -> String {
        let pct = |r: f64| format!("{:.1}%", 100.0 * r);
        let maps = match self.maps_in_set {
            Some(set) if set != self.maps as u64 => format!("{} of {set} maps", self.maps),
            _ => format!("{} maps", self.maps),
        };
        let mut s = format!(
            "{maps}: {} goal, {} collision, {} timeout",
            pct(self.goal_rate),
            pct(self.collision_rate),
            pct(self.timeout_rate)
        );
        if self.unreachable > 0 {
            s += &format!(", {} unreachable", pct(self.unreachable_rate));
        }
        if self.fault > 0 {
            s += &format!(", {} fault", pct(self.fault_rate));
        }
        if let (Some(m), Some(p)) = (self.time_to_goal_median_s, self.time_to_goal_p90_s) {
            s += &format!("; time to goal median {m:.2} s, p90 {p:.2} s");
        }
        if let Some(e) = self.final_odometry_error_median_m {
            s += &format!("; odometry error median {e:.3} m");
        }
        s += &format!("; {} steps", self.total_steps);
        if let Some(t) = &self.timing {
            s += &format!(
                " ({} simulated in {:.3} s on {} thread{}, {:.0} steps/s)",
                t.steps,
                t.wall_time_s,
                t.threads,
                if t.threads == 1 { "" } else { "s" },
                t.steps_per_second
            );
        }
        s
    }
}

/// A batch's statistics gathered one row at a time, in memory that does
/// not grow with the rows: the times to goal are kept as a count per
/// distinct time (a run's time is a whole number of steps, so there are
/// at most as many as steps in a run).
#[derive(Debug, Clone, Default)]
pub struct Tally {
    maps: usize,
    goal: usize,
    collision: usize,
    timeout: usize,
    unreachable: usize,
    fault: usize,
    total_steps: u64,
    times_to_goal: BTreeMap<TotalF64, usize>,
    /// The finite odometry errors of a batch with noise (a number a map:
    /// continuous values have no short histogram).
    odometry_errors: Vec<f64>,
    /// The oracle's side, once a row with its columns was counted.
    oracle: Option<OracleTally>,
}

/// The oracle's figures gathered one row at a time.
#[derive(Debug, Clone, Default)]
struct OracleTally {
    solvable: usize,
    unsolvable: usize,
    unknown: usize,
    goal_on_solvable: usize,
    collision_on_solvable: usize,
    unreachable_on_solvable: usize,
    unreachable_on_unsolvable: usize,
    spl_sum: f64,
    spl_count: usize,
    /// The path ratios of the solvable maps reached (a number a map).
    path_ratios: Vec<f64>,
}

impl OracleTally {
    fn add(&mut self, row: &ResultRow, cells: &super::results::OracleCells) {
        match cells.solvable {
            Solvability::Yes => {
                self.solvable += 1;
                match row.outcome {
                    Outcome::Goal => self.goal_on_solvable += 1,
                    Outcome::Collision => self.collision_on_solvable += 1,
                    Outcome::Unreachable => self.unreachable_on_solvable += 1,
                    Outcome::Timeout | Outcome::Fault => {}
                }
                let episode = SplEpisode {
                    reached_goal: row.outcome == Outcome::Goal,
                    path_m: row.path_length_m,
                    shortest_path_m: cells.shortest_path_m,
                };
                if let Some(score) = episode.score() {
                    self.spl_sum += score;
                    self.spl_count += 1;
                }
                self.path_ratios.extend(cells.path_ratio);
            }
            Solvability::No => {
                self.unsolvable += 1;
                if row.outcome == Outcome::Unreachable {
                    self.unreachable_on_unsolvable += 1;
                }
            }
            Solvability::Unknown => self.unknown += 1,
        }
    }

    fn summary(&self) -> OracleSummary {
        let share = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        let mut ratios = self.path_ratios.clone();
        ratios.sort_by(f64::total_cmp);
        let ratio = |q| nearest_rank(ratios.len(), q).map(|r| ratios[r - 1]);
        OracleSummary {
            solvable: self.solvable,
            unsolvable: self.unsolvable,
            unknown: self.unknown,
            goal_on_solvable: self.goal_on_solvable,
            goal_rate_on_solvable: share(self.goal_on_solvable, self.solvable),
            collision_on_solvable: self.collision_on_solvable,
            unreachable_on_solvable: self.unreachable_on_solvable,
            unreachable_on_unsolvable: self.unreachable_on_unsolvable,
            unreachable_rate_on_unsolvable: share(self.unreachable_on_unsolvable, self.unsolvable),
            spl: (self.spl_count > 0).then(|| self.spl_sum / self.spl_count as f64),
            path_ratio_median: ratio(0.5),
            path_ratio_p90: ratio(0.9),
        }
    }
}

/// An f64 ordered by [`f64::total_cmp`].
#[derive(Debug, Clone, Copy)]
struct TotalF64(f64);

impl PartialEq for TotalF64 {
    fn eq(&self, other: &Self) -> bool {
        self.0.total_cmp(&other.0).is_eq()
    }
}
impl Eq for TotalF64 {}
impl PartialOrd for TotalF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for TotalF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl Tally {
    /// Counts one more row.
    pub fn add(&mut self, row: &ResultRow) {
        self.maps += 1;
        self.total_steps += row.steps;
        match row.outcome {
            Outcome::Goal => {
                self.goal += 1;
                *self
                    .times_to_goal
                    .entry(TotalF64(row.sim_time_s))
                    .or_default() += 1;
            }
            Outcome::Collision => self.collision += 1,
            Outcome::Timeout => self.timeout += 1,
            Outcome::Unreachable => self.unreachable += 1,
            Outcome::Fault => self.fault += 1,
        }
        if let Some(e) = row.final_odometry_error_m.filter(|e| e.is_finite()) {
            self.odometry_errors.push(e);
        }
        if let Some(cells) = &row.oracle {
            self.oracle
                .get_or_insert_with(Default::default)
                .add(row, cells);
        }
    }

    /// How many rows were counted.
    pub fn maps(&self) -> usize {
        self.maps
    }

    /// The summary of the rows counted, with optional timing and the size
    /// of the set they are drawn from.
    pub fn summary(&self, timing: Option<Timing>, maps_in_set: Option<u64>) -> BatchSummary {
        let maps = self.maps;
        let rate = |n: usize| {
            if maps == 0 {
                0.0
            } else {
                n as f64 / maps as f64
            }
        };
        BatchSummary {
            maps,
            maps_in_set,
            goal: self.goal,
            collision: self.collision,
            timeout: self.timeout,
            unreachable: self.unreachable,
            fault: self.fault,
            goal_rate: rate(self.goal),
            collision_rate: rate(self.collision),
            timeout_rate: rate(self.timeout),
            unreachable_rate: rate(self.unreachable),
            fault_rate: rate(self.fault),
            time_to_goal_median_s: self.time_to_goal_percentile(0.5),
            time_to_goal_p90_s: self.time_to_goal_percentile(0.9),
            total_steps: self.total_steps,
            timing,
            brain: None,
            final_odometry_error_median_m: {
                let mut errors = self.odometry_errors.clone();
                errors.sort_by(f64::total_cmp);
                nearest_rank(errors.len(), 0.5).map(|r| errors[r - 1])
            },
            oracle: self.oracle.as_ref().map(OracleTally::summary),
        }
    }

    /// Nearest-rank percentile of the times to goal.
    fn time_to_goal_percentile(&self, q: f64) -> Option<f64> {
        let rank = nearest_rank(self.goal, q)?;
        let mut seen = 0;
        self.times_to_goal.iter().find_map(|(t, n)| {
            seen += n;
            (seen >= rank).then_some(t.0)
        })
    }
}

/// The 1-based nearest rank of quantile `q` among `n` values.
fn nearest_rank(n: usize, q: f64) -> Option<usize> {
    (n > 0).then(|| ((q * n as f64).ceil().max(1.0) as usize).min(n))
}

/// Nearest-rank percentile of sorted values.
#[cfg(test)]
fn percentile(sorted: &[f64], q: f64) -> Option<f64> {
    nearest_rank(sorted.len(), q).map(|r| sorted[r - 1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::test_row;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), Some(5.0));
        assert_eq!(percentile(&v, 0.9), Some(9.0));
        assert_eq!(percentile(&[3.0], 0.9), Some(3.0));
        assert_eq!(percentile(&[], 0.5), None);
    }

    #[test]
    fn the_tally_has_the_percentiles_of_the_sorted_times() {
        let times = [3.0, 1.5, 3.0, 0.05, 7.25, 3.0, 1.5, 9.0, 0.05, 2.0, 3.0];
        let rows: Vec<ResultRow> = times
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let outcome = if i == 4 {
                    Outcome::Timeout
                } else {
                    Outcome::Goal
                };
                test_row(&format!("m{i}"), outcome, t)
            })
            .collect();
        let mut goal_times: Vec<f64> = rows
            .iter()
            .filter(|r| r.outcome == Outcome::Goal)
            .map(|r| r.sim_time_s)
            .collect();
        goal_times.sort_by(f64::total_cmp);
        let s = BatchSummary::of(&rows, None);
        assert_eq!((s.maps, s.goal, s.timeout), (11, 10, 1));
        for q in [0.5, 0.9] {
            let from_tally = if q == 0.5 {
                s.time_to_goal_median_s
            } else {
                s.time_to_goal_p90_s
            };
            assert_eq!(from_tally, percentile(&goal_times, q), "q = {q}");
        }
        assert_eq!(s.time_to_goal_median_s, Some(2.0));
        assert_eq!(s.time_to_goal_p90_s, Some(3.0));
    }

    #[test]
    fn the_line_counts_threads_and_the_share_of_the_set() {
        let mut s = BatchSummary::of(&[], None);
        s.timing = Some(Timing {
            wall_time_s: 1.0,
            steps: 10,
            steps_per_second: 10.0,
            threads: 1,
        });
        assert!(s.line().contains("on 1 thread,"), "{}", s.line());
        s.timing.as_mut().unwrap().threads = 2;
        assert!(s.line().contains("on 2 threads,"), "{}", s.line());
        assert!(s.line().starts_with("0 maps: "), "{}", s.line());
        s.maps_in_set = Some(0);
        assert!(s.line().starts_with("0 maps: "), "{}", s.line());
        s.maps_in_set = Some(40);
        assert!(s.line().starts_with("0 of 40 maps: "), "{}", s.line());
    }
}
