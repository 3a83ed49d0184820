//! The prior that walls continue: unknown cells on the extension of a
//! seen stretch of wall cost the planner more than other unknown cells.
//!
//! **Why.** The planner takes unknown cells as free, so when the robot
//! meets a wall it plans round the end of what it has seen of it, which
//! is only as far as its 0.2 m infrared beams reached: both ends look
//! near, and the route goes round whichever is nearer the line to the
//! goal, often the side where the wall goes on for metres. Walls in the
//! robot's world are straight (boxes and bars), so a straight stretch of
//! obstacle points is likely to go on: the cells along its line beyond
//! what was seen, out to `extend_m`, get a prior falling from 255 at the
//! last seen point to 0 there. An end already seen (a corner, or free
//! cells seen on the line) gets none. The planner adds a cost growing
//! with the prior to unknown cells only (see [`super::planner`]); once a
//! sensor sees a cell, what it saw counts instead. A soft cost, so it
//! never keeps a route out, and the verdict that the goal is out of
//! reach never counts it.

use super::grid::{walk_segment, Grid, OCCUPIED, SEEN, VISITED};
use nalgebra::Vector2;

/// Obstacle cells this near a new point (m) tell the wall's direction.
const FIT_RADIUS_M: f64 = 0.1;
/// At least this many of them.
const FIT_CELLS: usize = 4;
/// The stretch is straight when its spread across is at most this
/// fraction of its spread along (variances).
const STRAIGHT_RATIO: f64 = 0.08;

/// Marks where walls seen so far probably continue.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallPrior {
    /// How far beyond the last seen point a wall is taken to go on (m);
    /// 0: not at all.
    pub extend_m: f64,
}

impl WallPrior {
    /// Extends the walls through the obstacle points just mapped
    /// (`points`, odometry frame) into the unknown cells beyond.
    pub fn extend(&self, grid: &mut Grid, points: &[Vector2<f64>]) {
        if self.extend_m <= 0.0 {
            return;
        }
        let mut last_cell = None;
        for p in points {
            let cell = grid.cell_of([p.x, p.y]);
            if last_cell == Some(cell) {
                continue;
            }
            last_cell = Some(cell);
            if let Some(dir) = wall_direction(grid, *p) {
                for sign in [1.0, -1.0] {
                    self.extend_from(grid, *p, dir * sign);
                }
            }
        }
    }

    /// Walks from `p` along `dir` over the wall's seen cells, then marks
    /// the unknown ones beyond, out to `extend_m` past the last obstacle
    /// cell; stops at two seen free cells in a row (the wall ends there).
    fn extend_from(&self, grid: &mut Grid, p: Vector2<f64>, dir: Vector2<f64>) {
        let reach = FIT_RADIUS_M + self.extend_m;
        let to = p + dir * reach;
        let h = grid.cell_m;
        let mut wall_end = p;
        let mut free_run = 0;
        walk_segment(h, [p.x, p.y], [to.x, to.y], |c| {
            let Some(i) = grid.interior_index_of(c) else {
                return false;
            };
            let centre = Vector2::from(grid.centre_of(c));
            let flags = grid.flags[i];
            if flags & OCCUPIED != 0 {
                wall_end = centre;
                free_run = 0;
                return true;
            }
            if flags & (SEEN | VISITED) != 0 {
                free_run += 1;
                return free_run < 2;
            }
            free_run = 0;
            let beyond = (centre - wall_end).norm();
            if beyond >= self.extend_m {
                return false;
            }
            let level = (255.0 * (1.0 - beyond / self.extend_m)) as u8;
            grid.prior[i] = grid.prior[i].max(level);
            true
        });
    }
}

/// The direction (unit) of the straight stretch of obstacle cells around
/// `p`, if they make one.
fn wall_direction(grid: &Grid, p: Vector2<f64>) -> Option<Vector2<f64>> {
    let h = grid.cell_m;
    let k = (FIT_RADIUS_M / h).ceil() as i64;
    let c = grid.cell_of([p.x, p.y]);
    let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0usize, 0.0, 0.0, 0.0, 0.0, 0.0);
    let r2 = FIT_RADIUS_M * FIT_RADIUS_M;
    for dy in -k..=k {
        for dx in -k..=k {
            let cell = [c[0] + dx, c[1] + dy];
            let Some(i) = grid.interior_index_of(cell) else {
                continue;
            };
            if grid.flags[i] & OCCUPIED == 0 {
                continue;
            }
            let (x, y) = ((dx as f64) * h, (dy as f64) * h);
            if x * x + y * y > r2 {
                continue;
            }
            n += 1;
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
        }
    }
    if n < FIT_CELLS {
        return None;
    }
    let m = n as f64;
    let (mx, my) = (sx / m, sy / m);
    let (a, b, d) = (sxx / m - mx * mx, sxy / m - mx * my, syy / m - my * my);
    // The eigenvalues of [[a, b], [b, d]].
    let mean = (a + d) / 2.0;
    let spread = ((a - d) * (a - d) / 4.0 + b * b).sqrt();
    let (along, across) = (mean + spread, mean - spread);
    if along <= 0.0 || across > STRAIGHT_RATIO * along {
        return None;
    }
    let angle = 0.5 * (2.0 * b).atan2(a - d);
    Some(Vector2::new(angle.cos(), angle.sin()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of 0.025 m cells with obstacle cells along y = 0 from x =
    /// `from` to `to`, and the cells in front of them (y < 0) seen.
    fn wall_grid(from: f64, to: f64) -> (Grid, Vec<Vector2<f64>>) {
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        let mut points = Vec::new();
        let mut x = from;
        while x <= to {
            let p = [x, 0.001];
            let c = grid.cell_of(p);
            let i = grid.interior_index_of(c).unwrap();
            grid.mark(i, c, OCCUPIED);
            for dy in 1..4 {
                let f = [c[0], c[1] - dy];
                let j = grid.interior_index_of(f).unwrap();
                grid.mark(j, f, SEEN);
            }
            points.push(Vector2::new(p[0], p[1]));
            x += 0.01;
        }
        (grid, points)
    }

    fn prior_at(grid: &Grid, p: [f64; 2]) -> u8 {
        grid.prior[grid.interior_index_of(grid.cell_of(p)).unwrap()]
    }

    #[test]
    fn a_straight_wall_is_extended_both_ways_and_fades() {
        let (mut grid, points) = wall_grid(-0.2, 0.2);
        WallPrior { extend_m: 0.5 }.extend(&mut grid, &points);
        let near = prior_at(&grid, [0.26, 0.001]);
        let far = prior_at(&grid, [0.6, 0.001]);
        assert!(near > 200 && far > 0 && far < near, "{near} {far}");
        assert!(prior_at(&grid, [-0.3, 0.001]) > 150);
        assert_eq!(prior_at(&grid, [0.8, 0.001]), 0, "beyond the extension");
        assert_eq!(prior_at(&grid, [0.0, 0.2]), 0, "off the line");
    }

    #[test]
    fn an_end_seen_free_is_not_extended_nor_a_corner() {
        let (mut grid, points) = wall_grid(-0.2, 0.2);
        // Free cells seen on the line past the right end.
        for x in 9..12 {
            let c = [x, 0];
            let i = grid.interior_index_of(c).unwrap();
            grid.mark(i, c, SEEN);
        }
        WallPrior { extend_m: 0.5 }.extend(&mut grid, &points);
        assert_eq!(prior_at(&grid, [0.4, 0.001]), 0);
        assert!(prior_at(&grid, [-0.3, 0.001]) > 150);
        // A corner: cells going both ways from one point fit no line.
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        for k in 0..5 {
            for c in [[k, 0], [0, k]] {
                let i = grid.interior_index_of(c).unwrap();
                grid.mark(i, c, OCCUPIED);
            }
        }
        assert!(wall_direction(&grid, Vector2::new(0.01, 0.01)).is_none());
    }
}
