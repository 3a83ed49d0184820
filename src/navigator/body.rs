//! The body against the map: whether a command, followed for the guard's
//! horizon, would bring any part of the body nearer than the stop
//! distance to an obstacle point the map remembers.
//!
//! The clearance guard sees only this step's nine beams; a wall beside
//! the robot that no beam crosses just now is invisible to it, and
//! turning on the spot swings the body's corners into it. The map
//! remembers where the beams hit before. For a point `q` of the body the
//! map gives a lower bound of its distance to the nearest mapped point:
//! each cell's clearance is the distance from its centre to the nearest
//! point, so `clearance(c) - |q - centre(c)|` bounds it from below for
//! every cell `c`: no mapped point lies inside the disc of radius
//! `clearance(c)` round `centre(c)`. Of the four cells whose centres
//! surround `q`, the best disc and each other that holds `q` give the
//! distance from `q` to what lies outside both, a bound as good as the
//! best disc's or better. (The best disc alone bounded a point sliding
//! along a wall beside it well only near a cell centre: between two the
//! bound fell by most of a cell's half diagonal and rose again, more
//! than the check lets it fall, and a robot was held in a pocket a few
//! centimetres long: Khepera III random maps 25, 852. Bounds from more
//! cells, the 3 × 3 or 4 × 4 round `q`, came nearer the points still,
//! but then the body touched surfaces lying nearer than the points on
//! them, a corner between two mapped points or a wall a noisy beam read
//! a little long: Khepera IV random map 684, and with realistic noise
//! Khepera III maps 57 and 265.) The
//! bound may be up to half a cell diagonal low (9 mm for 2.5 cm cells),
//! about what a surface between two mapped points a cell apart can lie
//! nearer than the points themselves, so it stands for the distance to
//! the surfaces the points were seen on. The body is sampled at its
//! corners and along its edges, every 5 mm or less; a point may lie
//! nearer an edge than to the samples at its ends, by at most half their
//! spacing, so that half spacing is taken off every sample's bound. (It
//! was not, with samples 2 cm apart, and a mapped obstacle corner could
//! slip in between two samples to the body's edge: Khepera IV random
//! maps 394 and 396.)
//!
//! As with the guard, a command is scaled down as a whole until it keeps
//! the stop distance (or, where the body is already nearer, gets no
//! nearer).
//!
//! Only whether a command keeps the margin matters to the navigator
//! (`BodyCheck::keeps`): the least of the margins is at least zero
//! exactly when none is below zero, so the check stops at the first one
//! that is (most scaled-down and fanned commands that fail, fail early).

use super::grid::{floor_i64, Grid};
use super::mapping::MAX_REACH_M;
use crate::brain::guard::arc;
use crate::controllers::Command;
use crate::geometry::Pose;
use crate::hal::RobotDescription;
use nalgebra::Vector2;
use std::cell::Cell;

/// The horizon (s): two control steps at 20 Hz, so that the motion of
/// the next step is always inside it (the check runs again each step).
const HORIZON_S: f64 = 0.1;
/// Motion samples along the horizon.
const SAMPLES: usize = 4;
/// The farthest a point of the body can move over the horizon at the
/// Khepera III's top speed and turn rate, with room to spare (m).
const MAX_SWEEP_M: f64 = 0.06;
/// The most space between two sampled points of the body's outline (m).
const SPACING_M: f64 = 0.005;
/// How much, in cells, the bound of a point already nearer than the stop
/// distance may fall over the horizon.
const JITTER_CELLS: f64 = 0.25;

/// The distance from `q`, inside disc `(a, ra)`, to the nearest point
/// outside both discs `(a, ra)` and `(b, rb)`: on the union's boundary,
/// the nearest point of a circle to `q` if the other disc does not hold
/// it, else where the circles cross.
fn union_depth(q: Vector2<f64>, a: Vector2<f64>, ra: f64, b: Vector2<f64>, rb: f64) -> f64 {
    let radial = |c: Vector2<f64>, r: f64| {
        let d = q - c;
        let n = d.norm();
        if n > 1e-12 {
            c + d * (r / n)
        } else {
            c + Vector2::new(r, 0.0)
        }
    };
    let mut least = f64::INFINITY;
    let pa = radial(a, ra);
    if (pa - b).norm() >= rb {
        least = least.min((pa - q).norm());
    }
    let pb = radial(b, rb);
    if (pb - a).norm() >= ra {
        least = least.min((pb - q).norm());
    }
    let ab = b - a;
    let d = ab.norm();
    if d > 1e-12 && d < ra + rb && d > (ra - rb).abs() {
        let u = ab / d;
        let x = (d * d + ra * ra - rb * rb) / (2.0 * d);
        let y = (ra * ra - x * x).max(0.0).sqrt();
        let across = Vector2::new(-u.y, u.x);
        for s in [-1.0, 1.0] {
            least = least.min((a + u * x + across * (s * y) - q).norm());
        }
    }
    if least.is_finite() {
        least
    } else {
        ra - (q - a).norm()
    }
}

/// The body's outline and the check's settings.
#[derive(Debug, Clone)]
pub(crate) struct BodyCheck {
    /// Points of the outline (robot frame, m).
    outline: Vec<Vector2<f64>>,
    /// Half the largest space between two neighbouring outline points
    /// (m): a mapped point can be this much nearer the outline's edge
    /// than to the nearest of its sampled points.
    gap_m: f64,
    reach_m: f64,
    horizon_s: f64,
    stop_m: f64,
    /// The prepared pose, whether anything mapped is near it, and each
    /// outline point's place there (odometry frame).
    pose: Pose,
    near: bool,
    placed: Vec<Vector2<f64>>,
    /// Each outline point's bound at the prepared pose from the disc of
    /// its own cell alone, less the gap: never above its full bound
    /// (`now`), and cheap. Most points lie so far from anything mapped
    /// that this already tells the check to pass them by.
    rough: Vec<f64>,
    /// Each outline point's full bound there, less the gap, worked out
    /// the first time a check needs it (`None` until then): the union of
    /// four discs costs several square roots a point, and most steps
    /// need it for a few points of the outline only.
    now: Vec<Cell<Option<f64>>>,
}

impl BodyCheck {
    /// The check for `robot`'s body, keeping `stop_m`.
    pub fn new(robot: &RobotDescription, stop_m: f64) -> Self {
        let mut outline = Vec::new();
        let mut gap_m: f64 = 0.0;
        let n = robot.body.len();
        for i in 0..n {
            let (a, b) = (
                Vector2::from(robot.body[i]),
                Vector2::from(robot.body[(i + 1) % n]),
            );
            let pieces = ((b - a).norm() / SPACING_M).ceil().max(1.0) as usize;
            gap_m = gap_m.max(0.5 * (b - a).norm() / pieces as f64);
            for k in 0..pieces {
                outline.push(a + (b - a) * (k as f64 / pieces as f64));
            }
        }
        BodyCheck {
            placed: vec![Vector2::zeros(); outline.len()],
            rough: vec![0.0; outline.len()],
            now: vec![Cell::new(None); outline.len()],
            outline,
            gap_m,
            reach_m: robot.body_radius_m(),
            horizon_s: HORIZON_S,
            stop_m,
            pose: Pose::default(),
            near: false,
        }
    }

    /// A lower bound of the distance from `q` (odometry frame, m) to the
    /// nearest mapped obstacle point; at most the map's reach.
    pub fn bound(grid: &Grid, q: Vector2<f64>) -> f64 {
        let h = grid.cell_m;
        let (i0, j0) = (floor_i64(q.x / h - 0.5), floor_i64(q.y / h - 0.5));
        // Each of the four cells' disc (centre, clearance) holds no
        // mapped point inside it; the distance from `q` to what lies
        // outside the union of the best disc and each other one that
        // holds `q` bounds the distance to the points too.
        let mut discs = [(Vector2::zeros(), 0.0); 4];
        let (mut n, mut best, mut best_k) = (0, f64::NEG_INFINITY, 0);
        for j in j0..=j0 + 1 {
            for i in i0..=i0 + 1 {
                let (centre, clear) = Self::disc(grid, [i, j]);
                let b = clear - (q - centre).norm();
                if b > best {
                    best = b;
                    best_k = n;
                }
                discs[n] = (centre, clear);
                n += 1;
            }
        }
        if best <= 0.0 {
            return best;
        }
        let (a, ra) = discs[best_k];
        let mut out = best;
        for (k, &(b, rb)) in discs.iter().enumerate() {
            if k != best_k && (q - b).norm() < rb {
                out = out.max(union_depth(q, a, ra, b, rb));
            }
        }
        out
    }

    /// Cell `[i, j]`'s disc: its centre (odometry frame, m) and its
    /// clearance (m, at most the map's reach; the reach beyond the window).
    fn disc(grid: &Grid, [i, j]: [i64; 2]) -> (Vector2<f64>, f64) {
        let h = grid.cell_m;
        let clear = grid
            .interior_index_of([i, j])
            .map_or(MAX_REACH_M, |c| grid.clearance_mm(c) as f64 / 1000.0)
            .min(MAX_REACH_M);
        let centre = Vector2::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
        (centre, clear)
    }

    /// A cheap lower bound of [`BodyCheck::bound`] at `q`: the depth of
    /// `q` in its own cell's disc. That cell is one of the four whose
    /// centres surround `q`, and `bound` is at least the best of their
    /// depths, worked out the same way.
    fn rough_bound(grid: &Grid, q: Vector2<f64>) -> f64 {
        let h = grid.cell_m;
        let (centre, clear) = Self::disc(grid, [floor_i64(q.x / h), floor_i64(q.y / h)]);
        clear - (q - centre).norm()
    }

    /// Takes the robot's pose for this step: where each outline point is
    /// there, and a cheap lower bound of its bound (the full bound is
    /// worked out when a check needs it, [`BodyCheck::now`]).
    pub fn prepare(&mut self, grid: &Grid, pose: &Pose) {
        self.pose = *pose;
        self.near = Self::bound(grid, pose.position()) <= self.reach_m + MAX_SWEEP_M;
        if !self.near {
            return;
        }
        let (s, c) = pose.theta.sin_cos();
        for (k, q) in self.outline.iter().enumerate() {
            let p = pose.position() + Vector2::new(c * q.x - s * q.y, s * q.x + c * q.y);
            self.placed[k] = p;
            self.rough[k] = Self::rough_bound(grid, p) - self.gap_m;
            self.now[k].set(None);
        }
    }

    /// Outline point `k`'s bound at the prepared pose, less the gap.
    fn now(&self, grid: &Grid, k: usize) -> f64 {
        if let Some(now) = self.now[k].get() {
            return now;
        }
        let now = Self::bound(grid, self.placed[k]) - self.gap_m;
        self.now[k].set(Some(now));
        now
    }

    /// By how much `command` from the prepared pose keeps, over the
    /// horizon, every outline point's bound above what it must keep (m;
    /// negative when it does not); infinite when nothing mapped is near
    /// enough to matter.
    #[cfg(test)]
    pub fn margin(&self, grid: &Grid, command: Command) -> f64 {
        let mut least = f64::INFINITY;
        self.each_margin(grid, command, |m| {
            least = least.min(m);
            true
        });
        least
    }

    /// Whether `command` keeps the margin (`margin(..) >= 0`), found
    /// without working out the margins after the first one that falls
    /// short.
    pub fn keeps(&self, grid: &Grid, command: Command) -> bool {
        // `least >= 0` over all margins (a NaN one ignored, as `min`
        // ignores it) is: no margin below 0.
        self.each_margin(grid, command, |m| m >= 0.0 || m.is_nan())
    }

    /// Calls `take` with each outline point's margin at each motion
    /// sample until it returns `false`; returns whether it never did.
    fn each_margin(
        &self,
        grid: &Grid,
        command: Command,
        mut take: impl FnMut(f64) -> bool,
    ) -> bool {
        if !self.near {
            return true;
        }
        let h = self.horizon_s;
        // How far any outline point can move over the horizon: points
        // farther than that (plus the stop distance) from anything mapped
        // cannot come too near (the bound changes no faster than they move).
        let sweep = command.v_m_s.abs() * h + command.omega_rad_s.abs() * h * self.reach_m;
        let within = sweep + self.stop_m;
        // The farthest motion sample first: a command that falls short
        // mostly does so at the end of its motion, and `keeps` stops at
        // the first margin below zero (whether there is one, and the
        // least, do not depend on the order).
        for k in (1..=SAMPLES).rev() {
            let moved = self
                .pose
                .compose(&arc(command, h * k as f64 / SAMPLES as f64));
            let (s, c) = moved.theta.sin_cos();
            for (k, q) in self.outline.iter().enumerate() {
                // Passed by when its bound is above `within`; the rough
                // one, never above it, is enough to tell that for most.
                if self.rough[k] > within {
                    continue;
                }
                let now = self.now(grid, k);
                if now > within {
                    continue;
                }
                let p = moved.position() + Vector2::new(c * q.x - s * q.y, s * q.x + c * q.y);
                // Nearer than the stop distance already, the bound's own
                // unevenness (it falls and rises as a point crosses cells)
                // is let pass: the guard watches what is sensed.
                //
                // Not so for the part of the body behind the axle when the
                // command backs and turns: that part leads the motion, and
                // an arc backwards swings it sideways, towards the side the
                // robot turns its tail to, where the guard cannot be
                // trusted to watch. Few beams look back, and an obstacle
                // corner between two beams reads as a point abeam that the
                // motion seems to pass, while the corner itself lies just
                // behind it (Khepera IV random map 396, pressed against a
                // corner, backed and turned into it). There the map's
                // bound may not fall at all. (Backing straight stays as
                // it was: it moves the flanks along what lies abeam, and
                // holding it too made noisy Khepera IV runs stick where
                // they had backed out: random maps 1, 102 and 508 with
                // realistic noise.)
                let leads_backing = command.v_m_s < 0.0 && command.omega_rad_s != 0.0 && q.x <= 0.0;
                let need = if now >= self.stop_m {
                    self.stop_m
                } else if leads_backing {
                    now
                } else {
                    now - JITTER_CELLS * grid.cell_m
                };
                if !take(Self::bound(grid, p) - self.gap_m - need) {
                    return false;
                }
            }
        }
        true
    }

    /// `command`, scaled down as little as needed to keep the margin, and
    /// the fraction let through.
    pub fn limit(&self, grid: &Grid, command: Command) -> (Command, f64) {
        if self.keeps(grid, command) {
            return (command, 1.0);
        }
        let lo = command.largest_kept_fraction(|c| self.keeps(grid, c));
        (command.scaled(lo), lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::KHEPERA_IV_BODY_RADIUS_M;

    /// Points every centimetre along y = `y`, from x = -0.3 to 0.3.
    fn wall(y: f64) -> Vec<Vector2<f64>> {
        (0..=60)
            .map(|k| Vector2::new(-0.3 + k as f64 * 0.01, y))
            .collect()
    }

    /// A map holding `points`, as the mapper would build it.
    fn map_of(points: &[Vector2<f64>]) -> Grid {
        let mut grid = Grid::new(0.025, 128, [0.0, 0.0]);
        for i in 0..grid.nearness.len() {
            let c = grid.centre_of(grid.cell_at(i));
            for p in points {
                let d = (c[0] - p.x).hypot(c[1] - p.y);
                if d < 0.254 {
                    grid.bring_near(i, (d * 1000.0) as u8);
                }
            }
        }
        grid
    }

    fn check() -> BodyCheck {
        BodyCheck::new(&RobotDescription::khepera_iii(), 0.004)
    }

    /// The true least distance between the body at `pose` and `points`.
    fn true_clearance(c: &BodyCheck, pose: &Pose, points: &[Vector2<f64>]) -> f64 {
        let (s, co) = pose.theta.sin_cos();
        let n = c.outline.len();
        let corner = |k: usize| {
            let q = c.outline[k % n];
            pose.position() + Vector2::new(co * q.x - s * q.y, s * q.x + co * q.y)
        };
        let mut least = f64::INFINITY;
        for k in 0..n {
            let (a, b) = (corner(k), corner(k + 1));
            for p in points {
                let u = b - a;
                let t = ((p - a).dot(&u) / u.norm_squared()).clamp(0.0, 1.0);
                least = least.min((a + u * t - p).norm());
            }
        }
        least
    }

    #[test]
    fn the_bound_never_exceeds_the_true_distance() {
        let points = wall(-0.085);
        let grid = map_of(&points);
        for k in 0..200 {
            let q = Vector2::new(-0.2 + k as f64 * 0.002, -0.2 + (k % 37) as f64 * 0.005);
            let truth = points
                .iter()
                .map(|p| (q - p).norm())
                .fold(f64::INFINITY, f64::min);
            let b = BodyCheck::bound(&grid, q);
            assert!(b <= truth + 1e-3, "{q:?}: {b} > {truth}");
            if truth < 0.1 {
                assert!(b > truth - 0.02, "{q:?}: {b} vs {truth}");
            }
        }
    }

    #[test]
    fn the_rough_bound_is_never_above_the_bound() {
        // What lets the check pass a point by on its rough bound alone.
        let grid = map_of(&wall(-0.085));
        let mut below = 0;
        for k in 0..2000 {
            let q = Vector2::new(-0.25 + k as f64 * 0.00025, -0.2 + (k % 97) as f64 * 0.003);
            let (rough, full) = (BodyCheck::rough_bound(&grid, q), BodyCheck::bound(&grid, q));
            assert!(rough <= full, "{q:?}: {rough} > {full}");
            below += (rough < full) as usize;
        }
        assert!(below > 0, "the union of discs does better somewhere");
    }

    #[test]
    fn no_allowed_motion_brings_the_body_within_the_stop_distance_of_the_map() {
        let points = wall(-0.078);
        let grid = map_of(&points);
        let mut c = check();
        let mut blocked = 0;
        for theta in [0.0, -0.6, -1.0, -1.3, 0.5, 1.2] {
            for (v, w) in [
                (0.3, 0.0),
                (0.0, -2.2),
                (0.0, 2.2),
                (0.15, -1.0),
                (-0.1, 0.5),
            ] {
                let pose = Pose::new(0.0, 0.0, theta);
                let asked = Command {
                    v_m_s: v,
                    omega_rad_s: w,
                };
                c.prepare(&grid, &pose);
                let (allowed, scale) = c.limit(&grid, asked);
                blocked += (scale < 1.0) as usize;
                let now = true_clearance(&c, &pose, &points);
                for k in 1..=20 {
                    let moved = pose.compose(&arc(allowed, HORIZON_S * k as f64 / 20.0));
                    let after = true_clearance(&c, &moved, &points);
                    assert!(
                        after >= 0.004f64.min(now) - 2e-3,
                        "θ {theta}, ({v}, {w}) -> {allowed:?}: {after} from {now}"
                    );
                }
            }
        }
        assert!(
            blocked > 0,
            "some of these motions sweep the body into the wall"
        );
        // Along the wall, clear of it: let through whole.
        let along = Command {
            v_m_s: 0.3,
            omega_rad_s: 0.0,
        };
        let far_wall = map_of(&wall(-0.1));
        c.prepare(&far_wall, &Pose::default());
        assert_eq!(c.limit(&far_wall, along), (along, 1.0));
        // Far from anything, nothing is checked.
        c.prepare(&grid, &Pose::new(0.0, 1.0, 0.0));
        assert_eq!(c.margin(&grid, along), f64::INFINITY);
    }

    #[test]
    fn the_union_depth_is_the_distance_to_what_lies_outside_both_discs() {
        let cases = [
            // Overlapping, as a wall's neighbouring cells' discs are.
            ((0.0, 0.0, 0.03), (0.025, 0.0, 0.031), (0.012, -0.004)),
            ((0.0, 0.0, 0.03), (0.025, 0.0, 0.031), (0.004, 0.01)),
            // One holds the other.
            ((0.0, 0.0, 0.05), (0.01, 0.0, 0.02), (0.011, 0.002)),
            ((0.0, 0.0, 0.02), (0.005, 0.0, 0.05), (0.001, 0.001)),
            // Barely overlapping.
            ((0.0, 0.0, 0.013), (0.025, 0.0, 0.013), (0.011, 0.0)),
        ];
        for ((ax, ay, ra), (bx, by, rb), (qx, qy)) in cases {
            let (a, b, q) = (
                Vector2::new(ax, ay),
                Vector2::new(bx, by),
                Vector2::new(qx, qy),
            );
            let depth = union_depth(q, a, ra, b, rb);
            assert!(depth >= ra - (q - a).norm() - 1e-12);
            // The nearest point outside both discs, found by search.
            let mut nearest = f64::INFINITY;
            for k in 0..400 {
                let dir = (k as f64 / 400.0) * std::f64::consts::TAU;
                let u = Vector2::new(dir.cos(), dir.sin());
                let mut t = 0.0;
                while t < 0.2 {
                    let p = q + u * t;
                    if (p - a).norm() >= ra && (p - b).norm() >= rb {
                        nearest = nearest.min(t);
                        break;
                    }
                    t += 1e-5;
                }
            }
            assert!(depth <= nearest + 1e-9, "{depth} > {nearest}");
            assert!(depth >= nearest - 2e-4, "{depth} < {nearest}");
        }
    }

    #[test]
    fn backing_may_not_bring_the_rear_nearer_a_mapped_point_it_already_touches() {
        // A Khepera IV whose body is within the stop distance of a mapped
        // point behind its left flank (a corner between two beams): by the
        // map's bound, backing and turning brings its rear nearer; the
        // jitter let pass elsewhere would let it (random map 396 collided
        // so). Driving on, away from the point, is let through.
        let robot = RobotDescription::khepera_iv();
        let r = KHEPERA_IV_BODY_RADIUS_M;
        let bearing = 135f64.to_radians();
        let corner = Vector2::new(bearing.cos(), bearing.sin()) * (r + 0.0005);
        let grid = map_of(&[corner]);
        let mut c = BodyCheck::new(&robot, 0.002);
        c.prepare(&grid, &Pose::default());
        let back = Command {
            v_m_s: -0.06,
            omega_rad_s: -0.7,
        };
        let on = Command {
            v_m_s: 0.06,
            omega_rad_s: 0.0,
        };
        assert!(
            !c.keeps(&grid, back),
            "backing into the corner is let through"
        );
        assert!(c.keeps(&grid, on), "driving away from it is held back");
    }

    #[test]
    fn keeps_is_whether_the_margin_is_not_negative() {
        // `keeps` stops at the first margin below zero; it must answer
        // what `margin(..) >= 0` answers, for commands either way.
        let points = wall(-0.08);
        let grid = map_of(&points);
        let mut c = check();
        let (mut kept, mut refused) = (0, 0);
        for theta in [0.0, -0.8, 0.7, 1.5] {
            c.prepare(&grid, &Pose::new(0.0, 0.0, theta));
            for v in [-0.3, -0.1, 0.0, 0.1, 0.3] {
                for w in [-2.2, -0.7, 0.0, 0.7, 2.2] {
                    let cmd = Command {
                        v_m_s: v,
                        omega_rad_s: w,
                    };
                    let keeps = c.keeps(&grid, cmd);
                    let margin = c.margin(&grid, cmd);
                    assert_eq!(keeps, margin >= 0.0, "θ {theta}, ({v}, {w}): {margin}");
                    kept += keeps as usize;
                    refused += !keeps as usize;
                }
            }
        }
        assert!(kept > 0 && refused > 0, "{kept} kept, {refused} refused");
    }

    #[test]
    fn every_point_of_the_outline_is_within_the_gap_of_a_sample() {
        // What taking `gap_m` off each sample's bound rests on: a mapped
        // point can come no nearer the outline's edge than to some sample
        // less the gap.
        for robot in [
            RobotDescription::khepera_iii(),
            RobotDescription::khepera_iv(),
        ] {
            let c = BodyCheck::new(&robot, 0.004);
            assert!(c.gap_m > 0.0 && c.gap_m <= 0.5 * SPACING_M + 1e-12);
            let n = robot.body.len();
            for i in 0..n {
                let (a, b) = (
                    Vector2::from(robot.body[i]),
                    Vector2::from(robot.body[(i + 1) % n]),
                );
                for k in 0..=100 {
                    let q = a + (b - a) * (k as f64 / 100.0);
                    let nearest = c
                        .outline
                        .iter()
                        .map(|s| (s - q).norm())
                        .fold(f64::INFINITY, f64::min);
                    assert!(nearest <= c.gap_m + 1e-12, "{}: {nearest}", robot.name);
                }
            }
        }
    }
}
