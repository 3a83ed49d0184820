//! What `sobot tune` maximises: a score of a brain's results on the
//! training maps.

use crate::batch::ResultRow;
use crate::sim::Outcome;

/// The rates and times a set of results comes to.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Maps.
    pub maps: usize,
    /// Share of maps that reached the goal.
    pub goal_rate: f64,
    /// Share that collided.
    pub collision_rate: f64,
    /// Share that timed out.
    pub timeout_rate: f64,
    /// Share whose brain gave up.
    pub unreachable_rate: f64,
    /// Share that faulted.
    pub fault_rate: f64,
    /// Mean simulated time to the goal over the maps reached (s), 0 when none.
    pub mean_time_to_goal_s: f64,
}

impl Stats {
    /// The figures of `rows`.
    pub fn of(rows: &[ResultRow]) -> Stats {
        let maps = rows.len();
        let rate = |o: Outcome| {
            if maps == 0 {
                0.0
            } else {
                rows.iter().filter(|r| r.outcome == o).count() as f64 / maps as f64
            }
        };
        let times: Vec<f64> = rows
            .iter()
            .filter(|r| r.outcome == Outcome::Goal)
            .map(|r| r.sim_time_s)
            .collect();
        Stats {
            maps,
            goal_rate: rate(Outcome::Goal),
            collision_rate: rate(Outcome::Collision),
            timeout_rate: rate(Outcome::Timeout),
            unreachable_rate: rate(Outcome::Unreachable),
            fault_rate: rate(Outcome::Fault),
            mean_time_to_goal_s: if times.is_empty() {
                0.0
            } else {
                times.iter().sum::<f64>() / times.len() as f64
            },
        }
    }
}

/// A score to maximise, from a brain's results on the training maps:
/// `goal rate − collision weight × collision rate − time weight × mean
/// time to goal / time limit`. The named ones are [`Objective::NAMED`];
/// [`Objective::parse`] also takes the two weights written out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// What each collision costs, in goals (a collision is a missed goal
    /// already; a weight above 0 makes it worse than a timeout).
    pub collision_weight: f64,
    /// What a mean time to goal as long as the time limit costs, in goals.
    pub time_weight: f64,
}

impl Default for Objective {
    fn default() -> Self {
        Objective::BALANCED
    }
}

impl Objective {
    /// `goal rate − 4 × collision rate − 0.1 × mean time to goal / time
    /// limit`: reach the goal, above all without touching anything, and
    /// a little sooner rather than later (the default).
    pub const BALANCED: Objective = Objective {
        collision_weight: 4.0,
        time_weight: 0.1,
    };
    /// The goal rate alone.
    pub const GOAL: Objective = Objective {
        collision_weight: 0.0,
        time_weight: 0.0,
    };
    /// `goal rate − 10 × collision rate`: no collision is worth a goal.
    pub const SAFE: Objective = Objective {
        collision_weight: 10.0,
        time_weight: 0.0,
    };

    /// The named objectives, the default first.
    pub const NAMED: [(&'static str, Objective); 3] = [
        ("balanced", Objective::BALANCED),
        ("goal", Objective::GOAL),
        ("safe", Objective::SAFE),
    ];

    /// The objective called `name`.
    pub fn named(name: &str) -> Option<Objective> {
        Objective::NAMED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, o)| o)
    }

    /// The objective `text` stands for: a name of [`Objective::NAMED`], or
    /// weights `collision=W,time=T` (either may be left out, counting 0;
    /// each a finite number, at least 0).
    ///
    /// # Errors
    /// What is wrong with `text`, for the user.
    pub fn parse(text: &str) -> Result<Objective, String> {
        if let Some(o) = Objective::named(text) {
            return Ok(o);
        }
        let names: Vec<&str> = Objective::NAMED.iter().map(|(n, _)| *n).collect();
        let expected = format!(
            "not an objective ({}, or weights collision=W,time=T)",
            names.join(", ")
        );
        if !text.contains('=') {
            return Err(expected);
        }
        let mut o = Objective::GOAL;
        for part in text.split(',') {
            let Some((key, value)) = part.split_once('=') else {
                return Err(format!("`{part}`: {expected}"));
            };
            let weight = match key.trim() {
                "collision" => &mut o.collision_weight,
                "time" => &mut o.time_weight,
                other => return Err(format!("`{other}`: no such weight (collision, time)")),
            };
            *weight = match value.trim().parse::<f64>() {
                Ok(w) if w.is_finite() && w >= 0.0 => w,
                _ => return Err(format!("`{part}`: the weight must be a number, at least 0")),
            };
        }
        Ok(o)
    }

    /// The score of `stats` for runs limited to `max_time_s` (higher is better).
    pub fn score(self, stats: &Stats, max_time_s: f64) -> f64 {
        let slowness = if max_time_s > 0.0 {
            stats.mean_time_to_goal_s / max_time_s
        } else {
            0.0
        };
        stats.goal_rate - self.collision_weight * stats.collision_rate - self.time_weight * slowness
    }
}

/// Its name when it has one, else its weights (`collision=2,time=0.1`).
impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match Objective::NAMED.iter().find(|(_, o)| o == self) {
            Some((name, _)) => f.write_str(name),
            None => write!(
                f,
                "collision={},time={}",
                self.collision_weight, self.time_weight
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(outcome: Outcome, t: f64) -> ResultRow {
        ResultRow {
            map: "m".into(),
            outcome,
            steps: 1,
            sim_time_s: t,
            path_length_m: 1.0,
            min_clearance_m: 0.1,
            final_distance_to_goal_m: 0.0,
            final_odometry_error_m: None,
            oracle: None,
        }
    }

    #[test]
    fn collisions_cost_more_than_goals_bring() {
        let rows = [
            row(Outcome::Goal, 12.0),
            row(Outcome::Goal, 24.0),
            row(Outcome::Collision, 3.0),
            row(Outcome::Timeout, 120.0),
        ];
        let s = Stats::of(&rows);
        assert_eq!(
            (s.goal_rate, s.collision_rate, s.timeout_rate),
            (0.5, 0.25, 0.25)
        );
        assert_eq!(s.mean_time_to_goal_s, 18.0);
        let balanced = Objective::BALANCED.score(&s, 120.0);
        assert!((balanced - (0.5 - 1.0 - 0.1 * 0.15)).abs() < 1e-12);
        assert_eq!(Objective::GOAL.score(&s, 120.0), 0.5);
        assert_eq!(Objective::SAFE.score(&s, 120.0), 0.5 - 2.5);
        assert_eq!(Objective::named("safe"), Some(Objective::SAFE));
        let weighted = Objective::parse("collision=1,time=0.5").unwrap();
        assert!((weighted.score(&s, 120.0) - (0.5 - 0.25 - 0.5 * 0.15)).abs() < 1e-12);
    }

    #[test]
    fn objectives_are_named_or_weighted() {
        assert_eq!(Objective::parse("balanced"), Ok(Objective::BALANCED));
        assert_eq!(Objective::default(), Objective::BALANCED);
        assert_eq!(
            Objective::parse("collision=4, time=0.1"),
            Ok(Objective::BALANCED)
        );
        let o = Objective::parse("collision=2").unwrap();
        assert_eq!((o.collision_weight, o.time_weight), (2.0, 0.0));
        assert_eq!(o.to_string(), "collision=2,time=0");
        assert_eq!(Objective::SAFE.to_string(), "safe");
        for bad in [
            "fast",
            "collision=-1",
            "collision=x",
            "speed=1",
            "collision=1,time",
            "time=inf",
        ] {
            assert!(Objective::parse(bad).is_err(), "{bad}");
        }
    }
}
