//! From sonar ranges to the map's *echo* layer: evidence, per cell, that
//! something lies there, which the planner counts as a soft cost and
//! never as an obstacle.
//!
//! **Why soft evidence, not obstacle points.** A ranger reports the
//! nearest object anywhere in its cone (30° on the Khepera IV), so an
//! echo at range `r` says two things: the cone is empty out to `r`, and
//! something lies somewhere on the arc at `r`, not necessarily on the
//! axis. An obstacle point on the axis would often fall in the middle of
//! a gap (an echo from its edge), and the map never removes a point:
//! measured, every trusted range made more solvable maps `unreachable`
//! (docs/robots.md). So each echo raises the evidence of the cells on its
//! arc and lowers that of the cells in its cone before the arc (a beam
//! with no echo lowers all of its cone out to the trusted range): cells
//! that many echoes from different poses put on an arc, and no cone
//! crossed, are where the objects are (Moravec and Elfes' sonar grid,
//! in integers). The planner adds a cost growing with the evidence, so a
//! route goes round what the sonar has seen, well before the infrared
//! sensors (0.2 m) could see it, yet a gap stays open: the verdict that
//! the goal is out of reach counts obstacle points only (see
//! [`super::termination`]), and so it stays sound.
//!
//! The evidence can fall as well as rise, so the costs the planner
//! learns are not lower bounds any more where it is used; the brain then
//! plans without learning (see `NavigatorBrain::replan`).

use super::grid::{floor_i64, Grid, SEEN};
use crate::geometry::{normalize_angle, Pose};
use crate::hal::RangerPlacement;

/// How much an echo raises the evidence of a cell on its arc.
pub(crate) const ARC_RISE: u8 = 48;
/// How much a cone lowers the evidence of a cell it crossed.
pub(crate) const CONE_FALL: u8 = 16;

/// The cones are laid down again once the robot has moved this many
/// cells...
const TRACE_MOVED_CELLS: f64 = 4.0;
/// ...or turned this far (rad) since they last were.
const TRACE_TURNED_RAD: f64 = 0.25;

/// Turns sonar ranges into echo evidence.
#[derive(Debug, Clone)]
pub(crate) struct SonarMapper {
    rangers: Vec<Ranger>,
    /// Where the cones were last laid down.
    traced_at: Pose,
    never_traced: bool,
}

/// One ranger on the robot.
#[derive(Debug, Clone, Copy)]
struct Ranger {
    at: [f64; 2],
    heading_rad: f64,
    /// The cosine of half its beam width.
    cos_half_width: f64,
    half_width_rad: f64,
    min_m: f64,
    max_m: f64,
}

impl SonarMapper {
    /// A mapper for these rangers.
    pub fn new(rangers: &[RangerPlacement]) -> Self {
        SonarMapper {
            rangers: rangers
                .iter()
                .map(|r| Ranger {
                    at: [r.x_m, r.y_m],
                    heading_rad: r.heading_rad,
                    cos_half_width: (r.beam_width_rad / 2.0).cos(),
                    half_width_rad: r.beam_width_rad / 2.0,
                    min_m: r.min_range_m,
                    max_m: r.max_range_m,
                })
                .collect(),
            traced_at: Pose::default(),
            never_traced: true,
        }
    }

    /// Folds one loop's ranges (one per ranger, as
    /// [`RangeSensors`](crate::hal::RangeSensors) reads them), sensed at
    /// `pose` (odometry frame), into `grid`'s echo layer, and marks the
    /// cones' cells seen. An echo within `trust_m` raises the evidence on
    /// its arc and lowers it in the cone before; an echo beyond (or none)
    /// lowers it in the cone out to `trust_m`; an echo at the minimum
    /// range (something that near or nearer) changes nothing: the
    /// infrared sensors cover that. The cones are laid down only once the
    /// robot has moved [`TRACE_MOVED_CELLS`] or turned [`TRACE_TURNED_RAD`]
    /// since they last were (else a robot standing still would count one
    /// echo many times, and laying five cones costs a few microseconds).
    /// Returns whether they were.
    pub fn integrate(
        &mut self,
        grid: &mut Grid,
        pose: &Pose,
        ranges_m: &[f64],
        trust_m: f64,
    ) -> bool {
        let moved = (pose.x - self.traced_at.x).hypot(pose.y - self.traced_at.y);
        let turned = normalize_angle(pose.theta - self.traced_at.theta).abs();
        if !(self.never_traced
            || moved >= TRACE_MOVED_CELLS * grid.cell_m
            || turned >= TRACE_TURNED_RAD)
        {
            return false;
        }
        self.traced_at = *pose;
        self.never_traced = false;
        let (s, c) = pose.theta.sin_cos();
        for (ranger, &d) in self.rangers.iter().zip(ranges_m) {
            if d.is_nan() || d <= ranger.min_m {
                continue;
            }
            let from = [
                c * ranger.at[0] - s * ranger.at[1] + pose.x,
                s * ranger.at[0] + c * ranger.at[1] + pose.y,
            ];
            let trusted = trust_m.min(ranger.max_m);
            let echo = (d <= trusted).then_some(d);
            lay_cone(
                grid,
                from,
                pose.theta + ranger.heading_rad,
                ranger,
                trusted,
                echo,
            );
        }
        true
    }
}

/// Lowers the evidence of the cells in the cone from `from` along
/// `axis_rad` out to the echo (or out to `reach_m` with none), marking
/// them seen, and raises it on the echo's arc.
fn lay_cone(
    grid: &mut Grid,
    from: [f64; 2],
    axis_rad: f64,
    ranger: &Ranger,
    reach_m: f64,
    echo: Option<f64>,
) {
    let h = grid.cell_m;
    // The arc is a band a cell thick either side of the echo's range.
    let band = h;
    let outer = echo.map_or(reach_m, |r| r + band);
    let (ax, ay) = (axis_rad.cos(), axis_rad.sin());
    // The cone's bounding box, from its apex and points along its arc.
    let mut lo = from;
    let mut hi = from;
    for k in -2..=2 {
        let a = axis_rad + ranger.half_width_rad * k as f64 / 2.0;
        let p = [from[0] + outer * a.cos(), from[1] + outer * a.sin()];
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let s = grid.side as i64;
    let window = |v: f64, k: usize| floor_i64(v / h) - grid.origin[k];
    let (x0, x1) = (window(lo[0] - h, 0).max(1), window(hi[0] + h, 0).min(s - 2));
    let (y0, y1) = (window(lo[1] - h, 1).max(1), window(hi[1] + h, 1).min(s - 2));
    let outer2 = outer * outer;
    for y in y0..=y1 {
        let dy = (grid.origin[1] + y) as f64 * h + 0.5 * h - from[1];
        let row = y * s;
        for x in x0..=x1 {
            let dx = (grid.origin[0] + x) as f64 * h + 0.5 * h - from[0];
            let d2 = dx * dx + dy * dy;
            if d2 > outer2 {
                continue;
            }
            let along = dx * ax + dy * ay;
            if along <= 0.0 || along * along < d2 * ranger.cos_half_width * ranger.cos_half_width {
                continue;
            }
            let i = (row + x) as usize;
            let d = d2.sqrt();
            match echo {
                Some(r) if d >= r - band => {
                    grid.echo[i] = grid.echo[i].saturating_add(ARC_RISE);
                }
                _ => {
                    grid.echo[i] = grid.echo[i].saturating_sub(CONE_FALL);
                    let cell = [grid.origin[0] + x, grid.origin[1] + y];
                    grid.mark(i, cell, SEEN);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    #[test]
    fn an_echo_raises_its_arc_and_clears_its_cone() {
        let robot = RobotDescription::khepera_iv();
        let mut mapper = SonarMapper::new(&robot.rangers);
        let mut grid = Grid::new(0.025, 256, [0.0, 0.0]);
        // The front ranger (at (0.07, 0), heading 0) hears an echo at 1 m;
        // the others nothing.
        let ranges = [
            f64::INFINITY,
            f64::INFINITY,
            1.0,
            f64::INFINITY,
            f64::INFINITY,
        ];
        assert!(mapper.integrate(&mut grid, &Pose::default(), &ranges, 1.5));
        fn level_at(grid: &Grid, p: [f64; 2]) -> u8 {
            grid.echo[grid.interior_index_of(grid.cell_of(p)).unwrap()]
        }
        // On the axis at the echo, and off the axis on its arc.
        assert_eq!(level_at(&grid, [1.07, 0.0]), ARC_RISE);
        let a = 12f64.to_radians();
        assert_eq!(level_at(&grid, [0.07 + a.cos(), a.sin()]), ARC_RISE);
        // Not beyond the arc nor outside the cone.
        assert_eq!(level_at(&grid, [1.3, 0.0]), 0);
        assert_eq!(level_at(&grid, [0.07 + 1.0 * 0.8, 0.6]), 0);
        // The cone before the arc is seen.
        let before = grid.interior_index_of(grid.cell_of([0.6, 0.05])).unwrap();
        assert!(grid.flags[before] & SEEN != 0);
        // Standing still, the same echo is not counted again...
        assert!(!mapper.integrate(&mut grid, &Pose::default(), &ranges, 1.5));
        assert_eq!(level_at(&grid, [1.07, 0.0]), ARC_RISE);
        // ...and seen from nearer with nothing there, the arc's cell falls.
        let nearer = Pose::new(0.15, 0.0, 0.0);
        let none = [f64::INFINITY; 5];
        assert!(mapper.integrate(&mut grid, &nearer, &none, 1.5));
        assert_eq!(level_at(&grid, [1.07, 0.0]), ARC_RISE - CONE_FALL);
    }

    #[test]
    fn an_echo_at_the_minimum_range_or_beyond_trust_maps_no_arc() {
        let robot = RobotDescription::khepera_iv();
        let mut mapper = SonarMapper::new(&robot.rangers);
        let mut grid = Grid::new(0.025, 256, [0.0, 0.0]);
        let ranges = [0.25, 0.25, 1.8, 0.25, 0.25];
        mapper.integrate(&mut grid, &Pose::default(), &ranges, 1.0);
        assert!(grid.echo.iter().all(|&e| e == 0));
        // The front cone is seen out to the trusted range.
        let far = grid.interior_index_of(grid.cell_of([0.9, 0.0])).unwrap();
        assert!(grid.flags[far] & SEEN != 0);
    }
}
