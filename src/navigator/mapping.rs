//! From sensor readings to the map: each beam marks the cells it crossed
//! as seen, and a beam that hit something puts an obstacle point in the
//! map, whose distance to every cell centre around it lowers those cells'
//! clearance.
//!
//! **Why an evidence grid of obstacle points, never cleared.** The IR
//! beams are single rays of 0.2 m; what a hit says is that a surface lies
//! at one point (to within the decoding's 2 mm: a reading is rounded up,
//! so the decoded distance is never longer than the true one). Keeping
//! the *distance from each cell centre to the nearest point seen*, rather
//! than only which cells hold a point, keeps that precision for the
//! planner: a gap is judged by where its edges were actually seen, not by
//! the cells they fell in, so a 2.5 cm grid still tells a 0.16 m gap from
//! a 0.14 m one. An obstacle point is never removed (a beam that later
//! crosses its cell marks it seen, nothing more): with the simulator's
//! sensors every point lies on a real surface, and a map that only gains
//! obstacles is what the planner's learned costs and the termination
//! argument rest on (see [`super::termination`]). With drifting odometry
//! points would pile up where the robot believes walls are; that
//! navigator would need points to fade, which this one does not do.

use super::grid::{walk_segment, Grid, OCCUPIED, SEEN, VISITED};
use crate::controllers::Perception;
use crate::geometry::Pose;
use crate::hal::SensorPlacement;
use nalgebra::Vector2;

/// The largest clearance the map resolves (m): clearances are stored in
/// whole millimetres below 255.
pub(crate) const MAX_REACH_M: f64 = 0.254;

/// A hit in a cell that already holds a point still refines the
/// clearances this near it (m): those the body is checked against.
const REFINE_M: f64 = 0.12;

/// Two hits of one beam on successive steps this near each other (m) are
/// taken to lie on one surface, and the segment between them is mapped
/// too: a beam sliding along a wall traces it, rather than dotting it
/// with points a step apart that a corner could poke out between.
const TRAIL_M: f64 = 0.04;

/// Points along a traced segment lie at most this far apart (m).
const TRAIL_STEP_M: f64 = 0.006;

/// Turns sensor readings into map updates.
#[derive(Debug, Clone)]
pub(crate) struct Mapper {
    beams: Vec<Beam>,
    /// Each beam's hit on the last step, if it hit (odometry frame).
    last_hits: Vec<Option<[f64; 2]>>,
    /// An obstacle point lowers the clearance of cells up to this far (m).
    reach_m: f64,
    /// Where the beams were last traced.
    traced_at: Pose,
    never_traced: bool,
}

/// One sensor's beam on the robot.
#[derive(Debug, Clone, Copy)]
struct Beam {
    at: [f64; 2],
    /// `(cos, sin)` of its heading on the robot.
    rotation: [f64; 2],
    range_m: f64,
}

impl Mapper {
    /// A mapper for these sensors, whose obstacle points count for
    /// clearances up to `reach_m` (at most [`MAX_REACH_M`]). (The sonar
    /// has its own: [`super::sonar`].)
    pub fn new(sensors: &[SensorPlacement], reach_m: f64) -> Self {
        Mapper {
            last_hits: vec![None; sensors.len()],
            beams: sensors
                .iter()
                .map(|s| Beam {
                    at: [s.x_m, s.y_m],
                    rotation: [s.heading_rad.cos(), s.heading_rad.sin()],
                    range_m: s.response.max_range_m(),
                })
                .collect(),
            reach_m: reach_m.clamp(0.0, MAX_REACH_M),
            traced_at: Pose::default(),
            never_traced: true,
        }
    }

    /// Folds one loop's perception, sensed at `pose` (odometry frame),
    /// into `grid`. Obstacle points that fell in a cell with no point yet
    /// are appended to `new_points` (odometry frame). Beams are traced
    /// through the cells they cross only once the robot has moved half a
    /// cell or turned a tenth of a radian since they last were (they
    /// would mark the same cells seen); hits are taken every time.
    pub fn integrate(
        &mut self,
        grid: &mut Grid,
        pose: &Pose,
        perception: &Perception,
        new_points: &mut Vec<Vector2<f64>>,
    ) {
        let moved = (pose.x - self.traced_at.x).hypot(pose.y - self.traced_at.y);
        let turned = crate::geometry::normalize_angle(pose.theta - self.traced_at.theta).abs();
        let trace = self.never_traced || moved >= 0.5 * grid.cell_m || turned >= 0.1;
        if trace {
            self.traced_at = *pose;
            self.never_traced = false;
        }
        let (s, c) = pose.theta.sin_cos();
        let beams = self
            .beams
            .iter()
            .zip(&perception.distances_m)
            .zip(&perception.detections);
        for (k, ((beam, &d), &detected)) in beams.enumerate() {
            let last = self.last_hits[k].take();
            let from = [
                c * beam.at[0] - s * beam.at[1] + pose.x,
                s * beam.at[0] + c * beam.at[1] + pose.y,
            ];
            let [bc, bs] = beam.rotation;
            let dir = [c * bc - s * bs, s * bc + c * bs];
            if !d.is_finite() {
                continue;
            }
            if trace {
                let length = if detected { d.max(0.0) } else { beam.range_m };
                trace_seen(grid, from, dir, length, detected);
            }
            if detected {
                let p = [from[0] + dir[0] * d, from[1] + dir[1] * d];
                self.last_hits[k] = Some(p);
                self.add_point(grid, p, new_points);
                // The surface between this hit and the beam's last one.
                if let Some(q) = last {
                    let length = (p[0] - q[0]).hypot(p[1] - q[1]);
                    if length <= TRAIL_M {
                        let pieces = (length / TRAIL_STEP_M).ceil() as usize;
                        for m in 1..pieces {
                            let t = m as f64 / pieces as f64;
                            let r = [q[0] + (p[0] - q[0]) * t, q[1] + (p[1] - q[1]) * t];
                            self.add_point(grid, r, new_points);
                        }
                    }
                }
            }
        }
    }

    /// Puts obstacle point `p` in the map: a new cell's first point
    /// lowers clearances within the whole reach (and is appended to
    /// `new_points`); a point in a cell that has one lowers those near it,
    /// where it is nearer than what the map holds.
    fn add_point(&self, grid: &mut Grid, p: [f64; 2], new_points: &mut Vec<Vector2<f64>>) {
        let cell = grid.cell_of(p);
        let Some(i) = grid.interior_index_of(cell) else {
            return;
        };
        if grid.mark(i, cell, OCCUPIED) {
            self.spread(grid, p, self.reach_m);
            new_points.push(Vector2::from(p));
        } else if self.refines(grid, p) && self.spread(grid, p, REFINE_M.min(self.reach_m)) {
            new_points.push(Vector2::from(p));
        }
    }

    /// Whether `p` is nearer, by a millimetre or more, to the centre of
    /// its cell or of one of the eight around it than the nearest point
    /// the map holds for that cell.
    fn refines(&self, grid: &Grid, p: [f64; 2]) -> bool {
        let c = grid.cell_of(p);
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let cell = [c[0] + dx, c[1] + dy];
                grid.interior_index_of(cell).is_some_and(|i| {
                    let centre = grid.centre_of(cell);
                    let d_mm = (centre[0] - p[0]).hypot(centre[1] - p[1]) * 1000.0;
                    d_mm + 1.0 < grid.clearance_mm(i) as f64
                })
            })
        })
    }

    /// Marks the cell under the robot's centre as visited.
    pub fn visit(&self, grid: &mut Grid, pose: &Pose) {
        let cell = grid.cell_of([pose.x, pose.y]);
        if let Some(i) = grid.interior_index_of(cell) {
            grid.mark(i, cell, VISITED);
        }
    }

    /// Lowers the clearance of every cell whose centre lies within `r` of
    /// obstacle point `p`; returns whether any fell.
    fn spread(&self, grid: &mut Grid, p: [f64; 2], r: f64) -> bool {
        let h = grid.cell_m;
        let mut lowered = false;
        let k = (r / h).ceil() as i64 + 1;
        let c = grid.cell_of(p);
        let s = grid.side as i64;
        // Window-local bounds of the square around `p`, inside the frame.
        let lx = (
            (c[0] - k - grid.origin[0]).max(1),
            (c[0] + k - grid.origin[0]).min(s - 2),
        );
        let ly = (
            (c[1] - k - grid.origin[1]).max(1),
            (c[1] + k - grid.origin[1]).min(s - 2),
        );
        let r2 = r * r;
        for y in ly.0..=ly.1 {
            let dy = (grid.origin[1] + y) as f64 * h + 0.5 * h - p[1];
            let dy2 = dy * dy;
            if dy2 >= r2 {
                continue;
            }
            let row = (y * s) as usize;
            for x in lx.0..=lx.1 {
                let dx = (grid.origin[0] + x) as f64 * h + 0.5 * h - p[0];
                let d2 = dx * dx + dy2;
                if d2 < r2 {
                    // Rounded down: a point is never believed farther than it is.
                    let d_mm = (d2.sqrt() * 1000.0) as u8;
                    lowered |= grid.bring_near(row + x as usize, d_mm);
                }
            }
        }
        lowered
    }
}

/// Marks as seen the cells a beam from `from` along the unit vector `dir`
/// crosses over `length` metres; the last cell too unless the beam ended
/// on an obstacle there (`hit`).
fn trace_seen(grid: &mut Grid, from: [f64; 2], dir: [f64; 2], length: f64, hit: bool) {
    let to = [from[0] + dir[0] * length, from[1] + dir[1] * length];
    let end = grid.cell_of(to);
    walk_segment(grid.cell_m, from, to, |cell| {
        if !(hit && cell == end) {
            if let Some(i) = grid.interior_index_of(cell) {
                grid.mark(i, cell, SEEN);
            }
        }
        true
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    fn perception(distances: &[f64], range: f64) -> Perception {
        Perception {
            distances_m: distances.to_vec(),
            detections: distances.iter().map(|&d| d < range - 0.001).collect(),
            obstacle_points: vec![Vector2::zeros(); distances.len()],
        }
    }

    #[test]
    fn a_hit_puts_a_point_and_clearances_around_it() {
        let robot = RobotDescription::khepera_iii();
        let mut mapper = Mapper::new(&robot.sensors, 0.2);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        let mut d = vec![0.2; 9];
        // Sensor 3 (13° left, at (0.070, 0.017)) sees something 0.1 m away.
        d[3] = 0.1;
        let mut points = Vec::new();
        mapper.integrate(
            &mut grid,
            &Pose::default(),
            &perception(&d, 0.2),
            &mut points,
        );
        assert_eq!(points.len(), 1);
        let p = points[0];
        let a = 13f64.to_radians();
        let expected = Vector2::new(0.070 + 0.1 * a.cos(), 0.017 + 0.1 * a.sin());
        assert!((p - expected).norm() < 1e-12);
        let i = grid.interior_index_of(grid.cell_of([p.x, p.y])).unwrap();
        assert!(grid.flags[i] & OCCUPIED != 0);
        // A cell 0.1 m to the side of the point: its clearance is the
        // distance from its centre to the point, rounded down to the mm.
        let c = grid.cell_of([p.x, p.y + 0.1]);
        let j = grid.interior_index_of(c).unwrap();
        let centre = grid.centre_of(c);
        let d = ((centre[0] - p.x).hypot(centre[1] - p.y) * 1000.0).floor();
        assert_eq!(grid.clearance_mm(j) as f64, d);
        // Beyond reach nothing changes.
        let far = grid
            .interior_index_of(grid.cell_of([p.x + 0.3, p.y]))
            .unwrap();
        assert_eq!(grid.clearance_mm(far), 255);
        // Seeing the same point again adds nothing new.
        mapper.integrate(
            &mut grid,
            &Pose::default(),
            &perception(&d_again(), 0.2),
            &mut points,
        );
        assert_eq!(points.len(), 1);
    }

    fn d_again() -> Vec<f64> {
        let mut d = vec![0.2; 9];
        d[3] = 0.1;
        d
    }

    #[test]
    fn beams_mark_what_they_cross_as_seen_and_never_clear_an_obstacle() {
        let robot = RobotDescription::khepera_iii();
        let mut mapper = Mapper::new(&robot.sensors, 0.2);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        let mut points = Vec::new();
        mapper.integrate(
            &mut grid,
            &Pose::default(),
            &perception(&[0.2; 9], 0.2),
            &mut points,
        );
        assert!(points.is_empty());
        // Nine beams of 0.2 m over 2.5 cm cells: at least 8 cells each.
        assert!(grid.seen_cells >= 9 * 8, "{}", grid.seen_cells);
        let ahead = grid.interior_index_of(grid.cell_of([0.2, 0.03])).unwrap();
        assert!(grid.flags[ahead] & SEEN != 0);
        // An obstacle point where a later beam passes stays an obstacle.
        grid.flags[ahead] |= OCCUPIED;
        mapper.integrate(
            &mut grid,
            &Pose::default(),
            &perception(&[0.2; 9], 0.2),
            &mut points,
        );
        assert!(grid.flags[ahead] & OCCUPIED != 0);
    }

    #[test]
    fn the_traversal_visits_every_cell_of_a_diagonal_beam() {
        let mut grid = Grid::new(0.1, 32, [0.0, 0.0]);
        let dir = [0.6, 0.8];
        trace_seen(&mut grid, [0.05, 0.05], dir, 1.0, false);
        // From cell (0, 0) to cell (6, 8): 6 + 8 steps, 15 cells.
        assert_eq!(grid.seen_cells, 15);
        let end = grid.interior_index_of([6, 8]).unwrap();
        assert!(grid.flags[end] & SEEN != 0);
    }
}
