//! Why every run ends, and when the navigator gives up.
//!
//! The navigator stops with [`Status::Unreachable`](crate::brain::Status)
//! for one of four reasons ([`GiveUp`]), the first two when a replan finds
//! no route it can drive (one keeping the *squeeze radius*, the body's
//! half width plus a margin, round the places it got stuck):
//!
//! 1. **No route** ([`GiveUp::NoRoute`]): not even a disc of the *tight*
//!    radius (the circumscribed radius less half a cell diagonal and the
//!    decoding tolerance) has a route on what the sensors saw, places
//!    marked blocked not counted. A* on a finite graph finds a route
//!    whenever there is one, so the seen obstacles enclose the robot or
//!    the goal. This verdict is *sound*: every obstacle point lies on a
//!    real surface (a reading is rounded up, so a decoded distance is
//!    never longer than the true one; the tolerance covers its 2 mm), so
//!    the map's clearances are never below the true ones less that
//!    tolerance; and if a disc of the circumscribed radius can move from
//!    the robot to the goal, the cells its centre crosses form a chain of
//!    neighbours whose centres lie within half a cell diagonal of its
//!    path, all of them clearer than the tight radius — a route the
//!    planner would have found. (This assumes the odometry is right; with
//!    the simulator's exact encoders it is to a few mm. Forgetting only
//!    removes points, so it leaves what the map holds on real surfaces.)
//! 2. **Impassable** ([`GiveUp::Impassable`]): a disc of the tight radius
//!    has a route, but only through passages narrower than the squeeze
//!    radius (or between points seen too sparsely to tell), or through
//!    places where the robot got stuck. The body, by its own account,
//!    cannot get through; a smaller robot might. Where a route for the
//!    squeeze radius is left through places it got stuck only, it first
//!    forgets those places and tries again, up to `termination.retries`
//!    times (1 by default): a robot held back by noisy readings, or by a
//!    manoeuvre that ran out, may get through the second time.
//! 3. **Budget spent** ([`GiveUp::BudgetSpent`]): the robot has driven more
//!    than `base + per_m2 × (area it has seen)`, capped at `cap`. Seeing new
//!    ground extends the budget (a metre driven into new ground sees about
//!    0.4 m² around it), driving round known ground does not.
//! 4. **Stalled** ([`GiveUp::Stalled`]): for `stall_s` seconds nothing has
//!    progressed: the robot got no nearer the goal than ever before (by
//!    1 cm), mapped no new obstacle cell, marked nothing blocked and saw no
//!    new cell. (Marking a place blocked again, its cells all blocked
//!    already, is no progress.)
//!
//! **Every run ends.** Total driving is at most `cap` (3), and the map
//! window moves only after the robot has driven an eighth of its side,
//! so it moves finitely often. While it stays put, its cells are finitely
//! many, and each can be newly seen at most once, be newly marked blocked
//! at most `retries + 1` times (the marks are cleared only by a retry,
//! and there are at most `retries` of those in a run), and newly hold an obstacle point at most `forget.limit + 1`
//! times (an obstacle forgotten, see [`super::mapping`], may be mapped
//! again, but a cell is forgotten at most `forget.limit` times); the best distance to the goal can
//! improve by 1 cm only finitely often. So there are finitely many
//! progress events, and between two of them at most `stall_s` seconds
//! pass (4): the run ends, at the goal or with one of the four verdicts.
//!
//! **Why not the Bug algorithms' argument** (each departure from an
//! obstacle needs progress; back at the hit point without progress means
//! unreachable): it is for robots that remember one hit point. This one
//! remembers the obstacles themselves, so it can prove what the Bug
//! argument only infers: that the seen obstacles close the way (1). It
//! does not need the hit-point rule to leave an obstacle either: it
//! leaves one as soon as the planned route no longer runs along it,
//! which on a round obstacle is as soon as the line to the goal is clear.
//! Verdicts 2 to 4 are the backstops: they can give up on a goal that a
//! robot of the circumscribed disc could reach (a passage just too narrow
//! for the grid to tell, a place it got stuck in); verdict 1 cannot.

/// Why the navigator gave up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GiveUp {
    /// No route on the map: known obstacles enclose the robot or the goal.
    NoRoute,
    /// Routes are left only for a disc smaller than the body can drive
    /// through, or through places where the robot got stuck.
    Impassable,
    /// The robot drove its whole budget.
    BudgetSpent,
    /// Nothing progressed for the stall time.
    Stalled,
}

impl GiveUp {
    /// A short description, for legends and messages.
    pub fn describe(self) -> &'static str {
        match self {
            GiveUp::NoRoute => "no route: mapped obstacles enclose the robot or the goal",
            GiveUp::Impassable => {
                "the only routes left are too narrow for the body, or go where it got stuck"
            }
            GiveUp::BudgetSpent => "driving budget spent",
            GiveUp::Stalled => "stalled: no progress for the stall time",
        }
    }
}

/// The backstops: the driving budget and the stall watch.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Watchdog {
    /// Budget before anything is seen (m).
    pub base_m: f64,
    /// Budget per square metre seen (m/m²).
    pub per_m2: f64,
    /// The most the budget can grow to (m).
    pub cap_m: f64,
    /// Seconds without progress before giving up.
    pub stall_s: f64,
    best_distance_m: f64,
    last_progress_s: f64,
    seen_cells: u64,
    occupied_cells: u64,
}

/// What the watchdog looks at each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Progress {
    /// Time since the start (s).
    pub now_s: f64,
    /// Estimated distance to the goal (m).
    pub distance_to_goal_m: f64,
    /// Estimated distance driven (m).
    pub driven_m: f64,
    /// Cells first seen so far (a count that only grows).
    pub seen_cells: u64,
    /// Cells that got their first obstacle point, or were marked blocked,
    /// so far (only grows).
    pub occupied_cells: u64,
    /// A cell's area (m²).
    pub cell_area_m2: f64,
}

/// Progress towards the goal that counts (m).
const PROGRESS_M: f64 = 0.01;

impl Watchdog {
    /// A watchdog with these settings, nothing seen yet.
    pub fn new(base_m: f64, per_m2: f64, cap_m: f64, stall_s: f64) -> Self {
        Watchdog {
            base_m,
            per_m2,
            cap_m,
            stall_s,
            best_distance_m: f64::INFINITY,
            last_progress_s: 0.0,
            seen_cells: 0,
            occupied_cells: 0,
        }
    }

    /// The driving budget for what has been seen (m).
    pub fn budget_m(&self, p: &Progress) -> f64 {
        (self.base_m + self.per_m2 * p.seen_cells as f64 * p.cell_area_m2).min(self.cap_m)
    }

    /// Whether to give up now, and why.
    pub fn check(&mut self, p: &Progress) -> Option<GiveUp> {
        let progressed = p.distance_to_goal_m < self.best_distance_m - PROGRESS_M
            || p.seen_cells > self.seen_cells
            || p.occupied_cells > self.occupied_cells;
        if progressed {
            self.last_progress_s = p.now_s;
        }
        self.best_distance_m = self.best_distance_m.min(p.distance_to_goal_m);
        self.seen_cells = p.seen_cells;
        self.occupied_cells = p.occupied_cells;
        if p.driven_m > self.budget_m(p) {
            Some(GiveUp::BudgetSpent)
        } else if p.now_s - self.last_progress_s > self.stall_s {
            Some(GiveUp::Stalled)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn progress(now_s: f64, distance: f64, driven: f64, seen: u64) -> Progress {
        Progress {
            now_s,
            distance_to_goal_m: distance,
            driven_m: driven,
            seen_cells: seen,
            occupied_cells: 0,
            cell_area_m2: 0.01,
        }
    }

    #[test]
    fn seeing_new_ground_extends_the_budget_up_to_its_cap() {
        let w = Watchdog::new(10.0, 2.0, 50.0, 30.0);
        assert_eq!(w.budget_m(&progress(0.0, 1.0, 0.0, 0)), 10.0);
        assert_eq!(w.budget_m(&progress(0.0, 1.0, 0.0, 500)), 20.0);
        assert_eq!(w.budget_m(&progress(0.0, 1.0, 0.0, 1_000_000)), 50.0);
    }

    #[test]
    fn driving_round_known_ground_spends_the_budget() {
        let mut w = Watchdog::new(10.0, 2.0, 50.0, 1e9);
        let mut verdict = None;
        for k in 0..10_000 {
            // Circling: the same 100 cells seen, the same distance to the goal.
            verdict = w.check(&progress(k as f64 * 0.05, 2.0, k as f64 * 0.015, 100));
            if verdict.is_some() {
                assert!(k as f64 * 0.015 > 12.0);
                break;
            }
        }
        assert_eq!(verdict, Some(GiveUp::BudgetSpent));
    }

    #[test]
    fn standing_still_stalls_and_any_progress_resets_the_watch() {
        let mut w = Watchdog::new(10.0, 2.0, 50.0, 5.0);
        assert_eq!(w.check(&progress(0.0, 2.0, 0.0, 10)), None);
        assert_eq!(w.check(&progress(4.9, 2.0, 0.0, 10)), None);
        // A new cell seen at 4.9 s: the watch starts again.
        assert_eq!(w.check(&progress(4.95, 2.0, 0.0, 11)), None);
        assert_eq!(
            w.check(&progress(9.9, 1.995, 0.0, 11)),
            None,
            "5 mm is no progress"
        );
        assert_eq!(
            w.check(&progress(9.96, 1.995, 0.0, 11)),
            Some(GiveUp::Stalled)
        );
    }
}
