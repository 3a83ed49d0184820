//! From sensor readings to the map: each beam marks the cells it crossed
//! as seen, and a beam that hit something puts an obstacle point in the
//! map, whose distance to every cell centre around it lowers those cells'
//! clearance.
//!
//! **Why an evidence grid of obstacle points.** The IR beams are single
//! rays of 0.2 m; what a hit says is that a surface lies at one point (to
//! within the decoding's 2 mm: a reading is rounded up, so the decoded
//! distance is never longer than the true one). Keeping the *distance
//! from each cell centre to the nearest point seen*, rather than only
//! which cells hold a point, keeps that precision for the planner: a gap
//! is judged by where its edges were actually seen, not by the cells they
//! fell in, so a 2.5 cm grid still tells a 0.16 m gap from a 0.14 m one.
//!
//! **Forgetting** (off unless `forget.misses` is above 0). With exact odometry every point lies on a real surface
//! and a map that only gains obstacles would do. Under noise it does not:
//! odometry drifts, so points seen long ago no longer lie where the robot
//! now believes the walls are, and the nearest of many noisy readings of
//! one wall errs on the near side; such points narrow real gaps until the
//! planner finds none. So a point is forgotten once later beams
//! contradict it: each cell keeps its latest point, and a traced beam
//! that passes within 12 mm of it and reaches 1.5 cm or more beyond it
//! with no hit (a beam that read nothing counts out to `forget.empty_m`,
//! beyond which a faint real reading may drown in noise) counts a *miss*;
//! a hit in the cell starts the count again, and `forget.misses` misses
//! forget it. The clearances round it are then worked out again from the
//! latest points of the cells near it (the finer points a cell refined its
//! clearances with before its latest are lost there), and the planner's
//! learned costs are wiped (a map with fewer obstacles may have cheaper
//! routes). Two limits keep this safe:
//!
//! - a point within 5 cm of a sensor is never forgotten by that sensor's
//!   beam: in a tight spot, a beam running along a wall passes its points
//!   without a hit, and those points are what keeps the body off the wall
//!   once the sensors no longer see it;
//! - a cell's obstacle is forgotten at most `forget.limit` times, after
//!   which it stays: so a cell newly holds an obstacle point finitely often
//!   and every run still ends (see [`super::termination`]).
//!
//! Without noise a beam seldom passes that near a point and on beyond it
//! with no hit (only along a wall, at a grazing angle): with
//! `forget.misses = 3` the navigator's results on seeds 0..1000 without
//! noise are those it has without forgetting. Under noise it reaches the
//! goal a little more often, but at noise scale 2 it also gets into
//! tighter spots and collides more often, so it is off by default (the
//! numbers are in `docs/noise.md`).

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
    /// How forgetting works; none while `misses` is 0.
    forgetting: Forgetting,
}

/// When an obstacle point is forgotten (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Forgetting {
    /// Beams that must cross a cell's latest point, with no hit in the
    /// cell in between, before it is forgotten (0: never).
    pub misses: u8,
    /// How many times one cell's obstacle may be forgotten.
    pub limit: u8,
    /// A beam that read nothing counts as crossing what lies this near
    /// its sensor (m): beyond it a faint real reading may drown in noise.
    pub empty_m: f64,
}

/// A beam crosses a point when it passes this near it (m) ...
const CROSS_LATERAL_M: f64 = 0.012;

/// ... and reaches on beyond it by this much at least (m) with no hit.
const CROSS_BEYOND_M: f64 = 0.015;

/// Points nearer a sensor than this (m) are never forgotten by its beam:
/// they are what keeps the body off a wall in a tight spot, where a beam
/// runs along the wall close enough to pass them without a hit.
const KEEP_NEAR_M: f64 = 0.05;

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
            forgetting: Forgetting {
                misses: 0,
                limit: 0,
                empty_m: 0.0,
            },
        }
    }

    /// This mapper, forgetting obstacle points as `forgetting` says.
    pub fn with_forgetting(mut self, forgetting: Forgetting) -> Self {
        self.forgetting = forgetting;
        self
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
                if self.forgetting.misses > 0 {
                    let clear = if detected {
                        d - CROSS_BEYOND_M
                    } else {
                        self.forgetting.empty_m.min(beam.range_m)
                    };
                    self.contradict(grid, from, dir, clear);
                }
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
            grid.set_point(i, cell, p);
            self.spread(grid, p, self.reach_m);
            new_points.push(Vector2::from(p));
        } else {
            grid.set_point(i, cell, p);
            if self.refines(grid, p) && self.spread(grid, p, REFINE_M.min(self.reach_m)) {
                new_points.push(Vector2::from(p));
            }
        }
    }

    /// Counts a miss on every occupied cell whose latest point the beam
    /// from `from` along the unit vector `dir` crosses within `clear`
    /// metres (it passes within [`CROSS_LATERAL_M`] of it), and forgets
    /// the cells that missed often enough and have been forgotten fewer
    /// times than the limit.
    fn contradict(&self, grid: &mut Grid, from: [f64; 2], dir: [f64; 2], clear: f64) {
        // (A grid that keeps no points has none to forget.)
        if clear <= 0.0 || !grid.keeps_points() {
            return;
        }
        let f = self.forgetting;
        let to = [from[0] + dir[0] * clear, from[1] + dir[1] * clear];
        walk_segment(grid.cell_m, from, to, |cell| {
            let Some(i) = grid.interior_index_of(cell) else {
                return true;
            };
            if grid.flags[i] & OCCUPIED == 0 || grid.forgets[i] >= f.limit {
                return true;
            }
            let p = grid.point_of(i);
            let rel = [p[0] - from[0], p[1] - from[1]];
            let along = rel[0] * dir[0] + rel[1] * dir[1];
            let lateral = (rel[0] * dir[1] - rel[1] * dir[0]).abs();
            if along >= KEEP_NEAR_M && along < clear && lateral <= CROSS_LATERAL_M {
                grid.misses[i] = grid.misses[i].saturating_add(1);
                if grid.misses[i] >= f.misses {
                    self.forget(grid, i, p);
                }
            }
            true
        });
    }

    /// Forgets cell `i`'s obstacle, whose latest point is `p`, and works
    /// out again the clearances it lowered: those within reach of `p`
    /// start clear, and every obstacle cell that can reach them spreads
    /// its latest point again. (Points a cell refined its clearances with
    /// before its latest are not kept: near a forgotten point the map
    /// holds one point per cell.)
    fn forget(&self, grid: &mut Grid, i: usize, p: [f64; 2]) {
        grid.forget(i);
        let r = self.reach_m;
        for_cells_within(grid, p, r, |grid, j, _| grid.nearness[j] = 0);
        for_cells_within(grid, p, 2.0 * r + grid.cell_m, |grid, j, _| {
            if grid.flags[j] & OCCUPIED != 0 {
                let q = grid.point_of(j);
                self.spread(grid, q, r);
            }
        });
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
                    let (dx, dy) = (centre[0] - p[0], centre[1] - p[1]);
                    let held_m = (grid.clearance_mm(i) as f64 - 1.0) / 1000.0;
                    // Clearly no nearer (the slack is far above rounding):
                    // no need for the exact distance.
                    if held_m <= 0.0 || dx * dx + dy * dy > held_m * held_m * (1.0 + 1e-6) {
                        return false;
                    }
                    let d_mm = dx.hypot(dy) * 1000.0;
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
        let mut lowered = false;
        for_cells_within(grid, p, r, |grid, i, d2| {
            // Rounded down: a point is never believed farther than it is.
            let d_mm = (d2.sqrt() * 1000.0) as u8;
            lowered |= grid.bring_near(i, d_mm);
        });
        lowered
    }
}

/// Calls `f(grid, index, squared distance)` for every interior cell
/// whose centre lies within `r` of `p` (inside the frame, in row order).
fn for_cells_within(
    grid: &mut Grid,
    p: [f64; 2],
    r: f64,
    mut f: impl FnMut(&mut Grid, usize, f64),
) {
    let h = grid.cell_m;
    let k = (r / h).ceil() as i64 + 1;
    let c = grid.cell_of(p);
    let s = grid.side as i64;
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
            continue; // no cell of this row is near enough
        }
        let row = y * s;
        for x in lx.0..=lx.1 {
            let dx = (grid.origin[0] + x) as f64 * h + 0.5 * h - p[0];
            let d2 = dx * dx + dy2;
            if d2 < r2 {
                f(grid, (row + x) as usize, d2);
            }
        }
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
    fn beams_mark_what_they_cross_as_seen_and_without_forgetting_never_clear_an_obstacle() {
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

    /// A mapper for the Khepera III forgetting a point after `misses`
    /// crossings, a cell at most `limit` times.
    fn forgetting_mapper(misses: u8, limit: u8) -> Mapper {
        let robot = RobotDescription::khepera_iii();
        Mapper::new(&robot.sensors, 0.2).with_forgetting(Forgetting {
            misses,
            limit,
            empty_m: 0.2,
        })
    }

    /// Sensor 4 (straight ahead) seeing something `d` away, the others
    /// nothing, at `pose`.
    fn ahead(mapper: &mut Mapper, grid: &mut Grid, pose: &Pose, d: f64) -> Vec<Vector2<f64>> {
        let mut distances = vec![0.2; 9];
        distances[4] = d;
        let mut points = Vec::new();
        mapper.integrate(grid, pose, &perception(&distances, 0.2), &mut points);
        points
    }

    /// Poses a cell apart along x, so that each step traces its beams.
    fn pose_at(k: usize) -> Pose {
        Pose::new(-0.1 + 0.025 * k as f64, 0.0, 0.0)
    }

    #[test]
    fn a_point_crossed_often_enough_with_no_hit_is_forgotten_and_its_clearances_go() {
        let mut mapper = forgetting_mapper(3, 2);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]).keeping_points();
        // Sensor 4 sits 0.074 m ahead of the centre: a point at x = 0.1.
        let points = ahead(&mut mapper, &mut grid, &pose_at(1), 0.101);
        assert_eq!(points.len(), 1);
        let p = points[0];
        let i = grid.interior_index_of(grid.cell_of([p.x, p.y])).unwrap();
        let beside = grid
            .interior_index_of(grid.cell_of([p.x, p.y + 0.1]))
            .unwrap();
        assert!(grid.clearance_mm(beside) < 110);
        // Two beams cross it with nothing there: not forgotten yet.
        ahead(&mut mapper, &mut grid, &pose_at(0), 0.2);
        ahead(&mut mapper, &mut grid, &pose_at(1), 0.2);
        assert!(grid.flags[i] & OCCUPIED != 0);
        assert_eq!(grid.misses[i], 2);
        // A hit in the cell starts the count again.
        ahead(&mut mapper, &mut grid, &pose_at(0), 0.126);
        assert_eq!(grid.misses[i], 0);
        for k in 1..=3 {
            ahead(&mut mapper, &mut grid, &pose_at(k % 2), 0.2);
        }
        assert_eq!(grid.flags[i] & OCCUPIED, 0, "forgotten");
        assert_eq!(grid.forgets[i], 1);
        assert_eq!(grid.forgotten_cells, 1);
        assert_eq!(
            grid.clearance_mm(beside),
            255,
            "its clearances went with it"
        );
        assert_eq!(grid.clearance_mm(i), 255);
        assert!(grid.learned.iter().all(|&l| l == 0));
    }

    #[test]
    fn points_near_the_sensor_are_never_forgotten() {
        let mut mapper = forgetting_mapper(1, 5);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]).keeping_points();
        let points = ahead(&mut mapper, &mut grid, &pose_at(4), 0.04);
        let p = points[0];
        let i = grid.interior_index_of(grid.cell_of([p.x, p.y])).unwrap();
        // A beam from a cell further back passes it 0.065 m from the sensor.
        ahead(&mut mapper, &mut grid, &pose_at(3), 0.2);
        assert_eq!(grid.flags[i] & OCCUPIED, 0);
        // Seen again, then passed 0.04 m from the sensor: kept.
        ahead(&mut mapper, &mut grid, &pose_at(4), 0.04);
        for _ in 0..4 {
            ahead(&mut mapper, &mut grid, &pose_at(5), 0.2);
            ahead(&mut mapper, &mut grid, &pose_at(4), 0.2);
        }
        assert!(grid.flags[i] & OCCUPIED != 0);
    }

    #[test]
    fn a_cell_is_forgotten_at_most_the_limit_so_its_obstacle_events_are_finite() {
        // The termination argument: a cell newly holds an obstacle point
        // at most `limit + 1` times while the window stays put.
        let mut mapper = forgetting_mapper(1, 2);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]).keeping_points();
        let p = ahead(&mut mapper, &mut grid, &pose_at(1), 0.101)[0];
        let i = grid.interior_index_of(grid.cell_of([p.x, p.y])).unwrap();
        for _ in 0..10 {
            ahead(&mut mapper, &mut grid, &pose_at(0), 0.2);
            ahead(&mut mapper, &mut grid, &pose_at(1), 0.101);
        }
        assert!(grid.flags[i] & OCCUPIED != 0, "kept after the limit");
        assert_eq!(grid.forgets[i], 2);
        assert_eq!(grid.occupied_cells, 3);
        assert_eq!(grid.forgotten_cells, 2);
    }

    #[test]
    fn without_forgetting_nothing_is_forgotten() {
        let robot = RobotDescription::khepera_iii();
        let mut mapper = Mapper::new(&robot.sensors, 0.2);
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        ahead(&mut mapper, &mut grid, &pose_at(1), 0.101);
        for k in 0..10 {
            ahead(&mut mapper, &mut grid, &pose_at(k % 2), 0.2);
        }
        assert_eq!(grid.forgotten_cells, 0);
        assert_eq!(grid.occupied_cells, 1);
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
