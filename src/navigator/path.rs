//! The route as the robot drives it: the planner's chain of cells pulled
//! taut into a few straight segments, the waypoint being driven to, and
//! the test of whether a newly mapped obstacle point blocks what remains.
//!
//! Pulling taut removes the grid's zig-zag (an 8-connected path is up to
//! 8% longer than the straight line) without bringing the route nearer
//! the obstacles: a shortcut from one cell of the chain to a later one is
//! taken only if every cell it crosses is as clear as the chain between
//! them, up to the preferred clearance.
//!
//! Nor does a shortcut cross a cell of a place the robot got stuck in
//! again ([`BLOCKED_AGAIN`], see [`super::brain`]) that the chain it
//! replaces keeps out of. The planner routes round a place marked
//! blocked, but the straight line from the robot to a corner beyond it
//! may run back through it: the robot got the same route, was held in
//! the same place, marked it blocked again, and so on until the stall
//! watch gave up (Khepera IV random maps 25 and 396 marked the same 14
//! cells some 68 times over 30 s). A place marked blocked once may still
//! be cut through: a robot held back once (by a noisy reading, or at an
//! angle it will not come at again) often gets through on the next try,
//! and keeping out of every such place closed the way on maps the robot
//! had reached (Khepera IV random map 507; with realistic noise a net 7
//! of its 1000 random maps fewer reached the goal).

use super::grid::{walk_segment, Grid, BLOCKED_AGAIN};
use nalgebra::Vector2;

/// The route being followed.
#[derive(Debug, Clone, Default)]
pub(crate) struct Plan {
    /// Corners of the route, from where the robot was when it was planned
    /// to the goal (odometry frame, m).
    pub waypoints: Vec<Vector2<f64>>,
    /// For each segment `k` (from waypoint `k` to `k + 1`): the smallest
    /// clearance of the cells it crosses (mm, 255 = none within reach).
    pub clearance_mm: Vec<u8>,
    /// For each segment: the greatest sonar evidence of the cells it
    /// crossed when it was planned.
    pub echo: Vec<u8>,
    /// The waypoint being driven to.
    pub next: usize,
    /// Whether the route leaves the map window (the goal lies beyond it).
    pub leaves_window: bool,
    /// Scratch: the chain's points and clearances.
    points: Vec<Vector2<f64>>,
    clearances: Vec<u8>,
    echoes: Vec<u8>,
}

impl Plan {
    /// Forgets the route.
    pub fn clear(&mut self) {
        self.waypoints.clear();
        self.clearance_mm.clear();
        self.echo.clear();
        self.next = 0;
        self.leaves_window = false;
    }

    /// Whether there is a route to follow.
    pub fn is_empty(&self) -> bool {
        self.waypoints.len() < 2
    }

    /// The waypoint being driven to.
    pub fn target(&self) -> Option<Vector2<f64>> {
        self.waypoints.get(self.next).copied()
    }

    /// Whether the waypoint being driven to is the route's last.
    pub fn at_last_leg(&self) -> bool {
        self.next + 1 >= self.waypoints.len()
    }

    /// The planner's `cells` (from the robot's), pulled taut into the
    /// route from `start` to `goal` (odometry frame, m). `leaves_window`:
    /// the cells end at the window's edge and the goal lies beyond.
    /// Shortcuts keep at least `prefer_mm` of clearance, or as much as the
    /// cells they replace had.
    pub fn pull_taut(
        &mut self,
        grid: &Grid,
        cells: &[u32],
        start: Vector2<f64>,
        goal: Vector2<f64>,
        leaves_window: bool,
        prefer_mm: u8,
    ) {
        self.clear();
        self.leaves_window = leaves_window;
        let (points, clearances, echoes) =
            (&mut self.points, &mut self.clearances, &mut self.echoes);
        points.clear();
        clearances.clear();
        echoes.clear();
        for (k, &i) in cells.iter().enumerate() {
            let i = i as usize;
            let c = grid.centre_of(grid.cell_at(i));
            points.push(if k == 0 { start } else { Vector2::from(c) });
            clearances.push(grid.clearance_mm(i));
            echoes.push(grid.echo[i]);
        }
        if points.is_empty() {
            return;
        }
        let goal_cell = grid.cell_of([goal.x, goal.y]);
        let last = cells.len() - 1;
        if leaves_window || points.len() == 1 {
            points.push(goal);
            clearances.push(255);
            echoes.push(0);
        } else if grid.cell_at(cells[last] as usize) == goal_cell {
            // The route ends in the goal's own cell: end on the goal itself.
            points[last] = goal;
        }
        let n = points.len();
        // Whether the shortcut from point `i` to point `j` may be taken;
        // if so, what the cells it crosses hold.
        let visible = |i: usize, j: usize| -> Option<Crossed> {
            let need = clearances[i..=j]
                .iter()
                .copied()
                .min()
                .unwrap_or(255)
                .min(prefer_mm);
            // Nor through louder sonar echoes than the cells it replaces.
            let heard = echoes[i..=j].iter().copied().max().unwrap_or(0);
            // Nor through a cell blocked again that the chain keeps out of
            // (the chain's own may be: the robot's cell, when it stands in one).
            let chain = &cells[i.min(last)..=j.min(last)];
            if crosses_blocked_outside(grid, points[i], points[j], chain) {
                return None;
            }
            let crossed = segment_cells(grid, points[i], points[j]);
            (crossed.clearance_mm >= need && crossed.echo <= heard.max(QUIET_ECHO))
                .then_some(crossed)
        };
        let mut i = 0;
        self.waypoints.push(points[0]);
        while i + 1 < n {
            // The farthest point visible from `i`: doubling, then halving.
            // (The next point always is; what its segment crosses is
            // worked out only if it is the one taken.)
            let mut good = (i + 1, None);
            let mut probe = i + 2;
            let mut bad = n;
            while probe < n {
                if let Some(crossed) = visible(i, probe) {
                    good = (probe, Some(crossed));
                    probe = i + 2 * (probe - i);
                } else {
                    bad = probe;
                    break;
                }
            }
            if bad == n && good.0 < n - 1 {
                if let Some(crossed) = visible(i, n - 1) {
                    good = (n - 1, Some(crossed));
                }
            }
            while bad - good.0 > 1 {
                let mid = (good.0 + bad) / 2;
                if let Some(crossed) = visible(i, mid) {
                    good = (mid, Some(crossed));
                } else {
                    bad = mid;
                }
            }
            let (good, crossed) = good;
            let crossed = crossed.unwrap_or_else(|| segment_cells(grid, points[i], points[good]));
            self.waypoints.push(points[good]);
            self.clearance_mm.push(crossed.clearance_mm);
            self.echo.push(crossed.echo);
            i = good;
        }
        self.next = 1;
    }

    /// Moves on to later waypoints once the robot at `at` is within
    /// `radius_m` of the current one or has passed it.
    pub fn advance(&mut self, at: Vector2<f64>, radius_m: f64) {
        while self.next + 1 < self.waypoints.len() {
            let (a, b) = (self.waypoints[self.next - 1], self.waypoints[self.next]);
            let passed = projection(a, b, at) >= 1.0;
            if (b - at).norm() < radius_m || passed {
                self.next += 1;
            } else {
                break;
            }
        }
    }

    /// How far the robot at `at` is from the segment it is driving along (m).
    pub fn distance_from_route(&self, at: Vector2<f64>) -> f64 {
        if self.is_empty() || self.next == 0 {
            return 0.0;
        }
        let (a, b) = (self.waypoints[self.next - 1], self.waypoints[self.next]);
        distance_to_segment(a, b, at)
    }

    /// The turn at the current waypoint (rad, 0 = straight on); π at the
    /// route's end, where the robot stops.
    pub fn turn_at_target(&self) -> f64 {
        if self.at_last_leg() || self.next == 0 {
            return core::f64::consts::PI;
        }
        let (a, b, c) = (
            self.waypoints[self.next - 1],
            self.waypoints[self.next],
            self.waypoints[self.next + 1],
        );
        let (u, v) = (b - a, c - b);
        let cos = u.dot(&v) / (u.norm() * v.norm());
        if cos.is_finite() {
            cos.clamp(-1.0, 1.0).acos()
        } else {
            0.0
        }
    }

    /// Whether the sonar evidence on what remains of the route, for a
    /// robot at `at`, has risen by more than `rise` above what it was when
    /// the route was planned, on some segment.
    pub fn echo_rose(&self, grid: &Grid, at: Vector2<f64>, rise: u8) -> bool {
        if self.is_empty() {
            return false;
        }
        let k0 = self.next.max(1) - 1;
        let risen = |k: usize, a: Vector2<f64>| {
            segment_echo(grid, a, self.waypoints[k + 1]) > self.echo[k].saturating_add(rise)
        };
        risen(k0, at) || (k0 + 1..self.waypoints.len() - 1).any(|k| risen(k, self.waypoints[k]))
    }

    /// Whether obstacle point `p`, just mapped, blocks what remains of the
    /// route for a robot at `at`: it lies nearer than `radius_m` to it (or,
    /// on a segment planned nearer than that, nearer than the segment's
    /// own clearance less 2 mm).
    pub fn blocked_by(&self, at: Vector2<f64>, p: Vector2<f64>, radius_m: f64) -> bool {
        if self.is_empty() {
            return false;
        }
        let limit = |k: usize| radius_m.min(self.clearance_mm[k] as f64 / 1000.0 - 0.002);
        let k0 = self.next.max(1) - 1;
        if distance_to_segment(at, self.waypoints[self.next.max(1)], p) < limit(k0) {
            return true;
        }
        (self.next.max(1)..self.waypoints.len() - 1)
            .any(|k| distance_to_segment(self.waypoints[k], self.waypoints[k + 1], p) < limit(k))
    }
}

/// Sonar evidence this low does not keep a shortcut out.
const QUIET_ECHO: u8 = 16;

/// What the cells a segment crosses hold: the least clearance and the
/// greatest sonar evidence.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Crossed {
    /// The smallest clearance (mm) of the cells crossed; cells beyond the
    /// window count as clear (unknown is free).
    pub clearance_mm: u8,
    /// The greatest sonar evidence of the cells crossed; cells beyond the
    /// window count as quiet.
    pub echo: u8,
}

/// What the cells the segment from `a` to `b` crosses hold (one walk
/// for both).
pub(crate) fn segment_cells(grid: &Grid, a: Vector2<f64>, b: Vector2<f64>) -> Crossed {
    let mut crossed = Crossed {
        clearance_mm: 255,
        echo: 0,
    };
    walk_segment(grid.cell_m, [a.x, a.y], [b.x, b.y], |c| {
        if let Some(i) = grid.interior_index_of(c) {
            crossed.clearance_mm = crossed.clearance_mm.min(grid.clearance_mm(i));
            crossed.echo = crossed.echo.max(grid.echo[i]);
        }
        true
    });
    crossed
}

/// Whether the segment from `a` to `b` crosses a cell marked blocked
/// again ([`BLOCKED_AGAIN`]) that is not one of `chain` (grid indices).
fn crosses_blocked_outside(grid: &Grid, a: Vector2<f64>, b: Vector2<f64>, chain: &[u32]) -> bool {
    let mut crosses = false;
    walk_segment(grid.cell_m, [a.x, a.y], [b.x, b.y], |c| {
        crosses = grid
            .interior_index_of(c)
            .is_some_and(|i| grid.flags[i] & BLOCKED_AGAIN != 0 && !chain.contains(&(i as u32)));
        !crosses
    });
    crosses
}

/// The greatest sonar evidence of the cells the segment from `a` to `b`
/// crosses; cells beyond the window count as quiet.
pub(crate) fn segment_echo(grid: &Grid, a: Vector2<f64>, b: Vector2<f64>) -> u8 {
    segment_cells(grid, a, b).echo
}

/// Where `p` projects on the line from `a` to `b`: 0 at `a`, 1 at `b`.
fn projection(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> f64 {
    let u = b - a;
    let l2 = u.norm_squared();
    if l2 > 0.0 {
        (p - a).dot(&u) / l2
    } else {
        1.0
    }
}

/// The distance from `p` to the segment from `a` to `b`.
pub(crate) fn distance_to_segment(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> f64 {
    let t = projection(a, b, p).clamp(0.0, 1.0);
    (a + (b - a) * t - p).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigator::grid::BLOCKED;
    use crate::navigator::planner::{CostTable, Planner, Query};

    fn grid_with(points: &[[f64; 2]]) -> Grid {
        Grid::with_points(0.025, 128, [0.5, 0.0], points)
    }

    fn planned(grid: &mut Grid, start: [f64; 2], goal: [f64; 2]) -> Plan {
        let mut planner = Planner::default();
        let costs = CostTable::new(90, 90, 150, 1.0, 4.0);
        let q = Query {
            start,
            goal,
            goal_radius_m: 0.05,
            learn: false,
            avoid_blocked: true,
        };
        let route = planner.search(grid, &costs, &q).unwrap();
        let mut plan = Plan::default();
        plan.pull_taut(
            grid,
            planner.path(),
            Vector2::from(start),
            Vector2::from(goal),
            route.leaves_window,
            120,
        );
        plan
    }

    #[test]
    fn open_ground_pulls_taut_into_one_segment_to_the_goal() {
        let mut grid = grid_with(&[]);
        let plan = planned(&mut grid, [0.0, 0.0], [1.2, 0.37]);
        assert_eq!(
            plan.waypoints,
            vec![Vector2::new(0.0, 0.0), Vector2::new(1.2, 0.37)]
        );
        assert_eq!(plan.clearance_mm, vec![255]);
        assert!(plan.at_last_leg());
    }

    #[test]
    fn a_wall_gives_few_corners_clear_of_it() {
        let wall: Vec<[f64; 2]> = (0..=60).map(|k| [0.5, -0.3 + k as f64 * 0.01]).collect();
        let mut grid = grid_with(&wall);
        let plan = planned(&mut grid, [0.0, 0.0], [1.0, 0.0]);
        assert!(plan.waypoints.len() <= 5, "{:?}", plan.waypoints);
        for (k, w) in plan.waypoints.windows(2).enumerate() {
            // Every segment keeps the planning radius from every wall point.
            let nearest = wall
                .iter()
                .map(|p| distance_to_segment(w[0], w[1], Vector2::from(*p)))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest > 0.09 - 0.018, "segment {k}: {nearest}");
            assert!(plan.clearance_mm[k] >= 90);
        }
        // A point on the far side of the wall blocks nothing; one on the route does.
        let at = plan.waypoints[0];
        assert!(!plan.blocked_by(at, Vector2::new(0.52, 0.0), 0.09));
        let middle = (plan.waypoints[1] + plan.waypoints[2]) / 2.0;
        assert!(plan.blocked_by(at, middle + Vector2::new(0.0, 0.05), 0.09));
    }

    #[test]
    fn shortcuts_keep_out_of_the_places_marked_blocked() {
        // A place on open ground marked blocked, as a robot stuck there
        // marks it: the planner's chain goes round it, and the route
        // pulled taut from it may cut through it; once the robot got
        // stuck there again, not (cutting back through it sent a robot
        // into the same place again and again: Khepera IV random map 25).
        let mut grid = grid_with(&[]);
        let (centre, r) = ([0.5, 0.0], 0.05);
        let mut marked = 0;
        for i in 0..grid.flags.len() {
            let c = grid.cell_at(i);
            let m = grid.centre_of(c);
            if (m[0] - centre[0]).hypot(m[1] - centre[1]) <= r {
                marked += grid.mark(i, c, BLOCKED) as usize;
            }
        }
        assert!(marked > 0);
        let plan = planned(&mut grid, [0.0, 0.0], [1.0, 0.0]);
        assert_eq!(
            plan.waypoints.len(),
            2,
            "not cut through: {:?}",
            plan.waypoints
        );
        // Blocked again: the route keeps round it too (it may pass a
        // blocked cell's corner, as the chain's diagonal steps do).
        for i in 0..grid.flags.len() {
            if grid.flags[i] & BLOCKED != 0 {
                grid.mark(i, grid.cell_at(i), BLOCKED_AGAIN);
            }
        }
        let plan = planned(&mut grid, [0.0, 0.0], [1.0, 0.0]);
        for w in plan.waypoints.windows(2) {
            let d = distance_to_segment(w[0], w[1], Vector2::from(centre));
            assert!(
                d > r - grid.cell_m,
                "{w:?} passes {d} m from the place's centre"
            );
        }
    }

    #[test]
    fn waypoints_are_passed_and_the_route_end_is_kept() {
        let mut plan = Plan {
            waypoints: vec![
                Vector2::new(0.0, 0.0),
                Vector2::new(1.0, 0.0),
                Vector2::new(1.0, 1.0),
            ],
            clearance_mm: vec![255, 255],
            next: 1,
            ..Plan::default()
        };
        plan.advance(Vector2::new(0.5, 0.0), 0.02);
        assert_eq!(plan.next, 1);
        assert!((plan.turn_at_target() - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        plan.advance(Vector2::new(0.99, 0.001), 0.02);
        assert_eq!(plan.next, 2);
        plan.advance(Vector2::new(1.0, 2.0), 0.02);
        assert_eq!(plan.next, 2, "the goal is never passed");
        assert!((plan.distance_from_route(Vector2::new(1.1, 0.5)) - 0.1).abs() < 1e-12);
    }
}
