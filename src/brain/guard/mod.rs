//! A clearance guard: a layer that wraps any [`Brain`](super::Brain) and
//! slows or stops the wheels before a sensor reading says the body would
//! touch.
//!
//! [`Guarded`] implements [`Brain`](super::Brain) by running the brain it wraps on a
//! robot of its own making, which passes every call through to the real
//! robot except the wheel command: that it scales down, if need be, so
//! that along the commanded motion (a circular arc, followed for the
//! guard's horizon) the robot's body stays at least the stop distance
//! from every point the sensors read this step — or, when the body is
//! already nearer than that, gets no nearer. A command is scaled as a
//! whole (both wheels by the same factor), so its direction of motion is
//! kept, and the guard only takes speed away, never adds any.
//!
//! A reading at a sensor's minimum range (2 cm for the Khepera III) says
//! only "this close or closer": the body may be touching something there.
//! So the body may not move at all towards its point, nor move any corner
//! further out beyond the body's side at the sensor (a wall along the
//! body that the sensor may be touching): with a wall along its side the
//! robot may back away or drive on, not swing its corners into it.
//!
//! Over a horizon longer than a control step this is also how the robot
//! slows down: heading straight at a wall it may cover, in the horizon,
//! only the clearance left above the stop distance, so its speed falls in
//! proportion to the clearance ahead and it comes to rest at the stop
//! distance.
//!
//! A round body (the Khepera IV's) is kept, for a point within a
//! sensor's minimum range, by its circle rather than its polygon's
//! corners: turning on the spot moves no part of the circle, which holds
//! the polygon, so a round robot touching a wall may still turn away from
//! it. (Held by the corners of its 32-sided outline, each of which turning
//! swings a fraction of a millimetre out past its neighbour's edge, it
//! could only drive straight beside a wall it touched, and under noise,
//! where its flat response near the top reads touching for anything
//! within a few centimetres, it was held in place: see
//! `navigator::sensing`.)
//!
//! Two neighbouring beams that both hit, nearer each other than the
//! body is wide, are taken to have hit one surface: the guard keeps the
//! body off the segment between their points too (a wall lying across
//! two beams is not a gap the body could slip a corner into; and where it
//! is a gap, it is one the body could not pass). Otherwise the guard
//! knows only this step's readings: an obstacle corner poking in between
//! two beams is invisible to it (a brain with a map, such as the
//! navigator, keeps clear of what it saw before).
//!
//! This file holds the test ([`ClearanceGuard`]); `guarded.rs` the layer
//! that puts it between a brain and the wheels ([`Guarded`]).
//!
//! ```
//! use sobot::brain::{BrainConfig, BrainSetup, ClearanceGuard, GuardSettings, Guarded};
//! use sobot::geometry::Pose;
//! use sobot::hal::RobotDescription;
//!
//! let robot = RobotDescription::khepera_iii();
//! let setup = BrainSetup { robot: &robot, start: Pose::default(), goal: [1.0, 0.0] };
//! let classic = BrainConfig::classic().build(&setup);
//! let guard = ClearanceGuard::new(&robot, GuardSettings { stop_m: 0.005, horizon_s: 0.25 });
//! let guarded = Guarded::new(classic, guard);
//! assert_eq!(guarded.inner().state(), "GO_TO_GOAL");
//! ```

mod guarded;

pub use guarded::Guarded;

use crate::controllers::{Command, Perception};
use crate::geometry::Pose;
use crate::hal::{RobotDescription, SensorResponse};
use crate::supervisor::perceive::{self, Decoders};
use nalgebra::Vector2;

/// How the guard limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardSettings {
    /// The body is never commanded nearer than this to a point a sensor
    /// reads (m).
    pub stop_m: f64,
    /// How much of the commanded motion must keep that clearance (s).
    pub horizon_s: f64,
}

/// What the guard did to the last command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intervention {
    /// The command the brain asked for.
    pub asked: Command,
    /// The fraction of it the guard let through (0 = stopped).
    pub scale: f64,
    /// The sensed point nearest the body (robot frame, m).
    pub nearest: Vector2<f64>,
}

/// The clearance test: the body, the sensors, and this step's readings.
#[derive(Debug, Clone)]
pub struct ClearanceGuard {
    settings: GuardSettings,
    /// The body's corners (robot frame).
    corners: Vec<Vector2<f64>>,
    /// The body's edges, from each corner to the next.
    edges: Vec<Edge>,
    reach_m: f64,
    /// The body's radius when it is round (see the module's doc).
    round_m: Option<f64>,
    decoders: Decoders,
    /// Each sensor's minimum range (m).
    min_ranges_m: Vec<f64>,
    /// Each sensor's position, and the normal of the wall a saturated
    /// reading may be touching: the outward normal of the body's edge
    /// nearest it (robot frame).
    beams: Vec<(Vector2<f64>, [Vector2<f64>; 1])>,
    perception: Perception,
    readings: Vec<u32>,
    /// Neighbouring sensors (by heading, less than a right angle apart),
    /// whose two hits are joined by a segment when near enough.
    neighbours: Vec<(usize, usize)>,
    /// Two hits nearer each other than this are joined (m): the body's width.
    join_m: f64,
    /// This step's sensed points, then the points along joined segments.
    sensed: Vec<Sensed>,
    /// For each saturated reading, each corner's depth into its wall now.
    depths_now: Vec<f64>,
    wheel_radius_m: f64,
    wheel_base_m: f64,
}

/// One edge of the body, for the distance to it.
#[derive(Debug, Clone, Copy)]
struct Edge {
    /// Its first corner (robot frame).
    from: Vector2<f64>,
    /// Its outward unit normal.
    normal: Vector2<f64>,
    /// From its first corner to its second.
    along: Vector2<f64>,
    /// `along`'s squared length.
    length2: f64,
}

/// Motion samples along the horizon.
const SAMPLES: usize = 5;

/// Points along a joined segment lie at most this far apart (m).
const JOIN_STEP_M: f64 = 0.008;

/// The most points put along one joined segment.
const JOIN_POINTS: usize = 16;

/// How much nearer the body may come, over the horizon, to a point
/// within a sensor's minimum range (m): only rounding (sliding along a
/// wall keeps the distance to a flat side exactly).
const SATURATED_SLACK_M: f64 = 1e-9;

/// One sensed point.
#[derive(Debug, Clone, Copy)]
struct Sensed {
    /// Where the reading puts it (robot frame, m).
    at: Vector2<f64>,
    /// Whether the reading is at the sensor's minimum range (the point
    /// may be anywhere nearer).
    saturated: bool,
    /// Its clearance from the body now (m, signed).
    now: f64,
    /// For a saturated reading, what it may be touching; no corner of the
    /// body may go deeper into it than it is now (or into it at all, if it
    /// is not in it).
    wall: Option<Wall>,
}

/// What a saturated reading may be touching: a wall through the sensor
/// along the body's side there, the half-plane `{x : (x - mount)·normal >
/// 0}` (robot frame). (A wall closing in ahead is what the sensors
/// looking ahead read; this one says which way the corners may not swing.)
#[derive(Debug, Clone, Copy)]
struct Wall {
    mount: Vector2<f64>,
    normals: [Vector2<f64>; 1],
    /// Where its corners' depths now start in the guard's scratch list
    /// (the corners for the first half-plane, then for the second).
    depths_at: usize,
}

impl ClearanceGuard {
    /// A guard for `robot`'s body and sensors.
    pub fn new(robot: &RobotDescription, settings: GuardSettings) -> Self {
        let n = robot.sensors.len();
        let mut corners: Vec<Vector2<f64>> = robot.body.iter().map(|&p| Vector2::from(p)).collect();
        // Counter-clockwise, so that outward normals point right of each edge.
        let area2: f64 = (0..corners.len())
            .map(|i| {
                let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
                a.x * b.y - a.y * b.x
            })
            .sum();
        if area2 < 0.0 {
            corners.reverse();
        }
        let normals: Vec<Vector2<f64>> = (0..corners.len())
            .map(|i| {
                let e = corners[(i + 1) % corners.len()] - corners[i];
                Vector2::new(e.y, -e.x) / e.norm()
            })
            .collect();
        let round_m = robot.round_body_radius_m();
        let beams = robot
            .sensors
            .iter()
            .map(|s| {
                let at = Vector2::new(s.x_m, s.y_m);
                // A round body's side at a sensor on its rim faces away from its centre.
                let normal = match round_m {
                    Some(_) if at.norm() > 0.0 => at.normalize(),
                    _ => nearest_edge_normal(&corners, &normals, at),
                };
                (at, [normal])
            })
            .collect();
        let edges = (0..corners.len())
            .map(|i| {
                let along = corners[(i + 1) % corners.len()] - corners[i];
                Edge {
                    from: corners[i],
                    normal: normals[i],
                    along,
                    length2: along.norm_squared(),
                }
            })
            .collect();
        let neighbours = neighbouring_sensors(robot);
        let width = robot.half_width_m() * 2.0;
        ClearanceGuard {
            settings,
            neighbours,
            join_m: width,
            corners,
            edges,
            reach_m: robot.body_radius_m(),
            round_m,
            decoders: perceive::decoders(&robot.sensors),
            min_ranges_m: robot
                .sensors
                .iter()
                .map(|s| min_range_m(&s.response))
                .collect(),
            beams,
            perception: Perception {
                distances_m: vec![0.0; n],
                detections: vec![false; n],
                obstacle_points: vec![Vector2::zeros(); n],
            },
            readings: vec![0; n],
            sensed: Vec::with_capacity(n + n * JOIN_POINTS),
            depths_now: Vec::with_capacity(n * robot.body.len()),
            wheel_radius_m: robot.wheel_radius_m,
            wheel_base_m: robot.wheel_base_m,
        }
    }

    /// Its settings.
    pub fn settings(&self) -> GuardSettings {
        self.settings
    }

    /// Takes in this step's raw readings. A reading a sensor cannot
    /// produce is ignored here (the brain reports it).
    pub fn observe(&mut self, readings: &[u32]) {
        self.sensed.clear();
        self.depths_now.clear();
        if perceive::perceive(&self.decoders, readings, &mut self.perception).is_err() {
            return;
        }
        for i in 0..self.perception.detections.len() {
            if !self.perception.detections[i] {
                continue;
            }
            let at = self.perception.obstacle_points[i];
            let saturated = self.perception.distances_m[i] <= self.min_ranges_m[i] + 1e-9;
            let now = self.clearance(at, saturated);
            let wall = saturated.then(|| {
                let (mount, normals) = self.beams[i];
                let depths_at = self.depths_now.len();
                for n in &normals {
                    for q in &self.corners {
                        self.depths_now.push(((q - mount).dot(n)).max(0.0));
                    }
                }
                Wall {
                    mount,
                    normals,
                    depths_at,
                }
            });
            self.sensed.push(Sensed {
                at,
                saturated,
                now,
                wall,
            });
        }
        for k in 0..self.neighbours.len() {
            let (i, j) = self.neighbours[k];
            let d = &self.perception.detections;
            if !(d[i] && d[j]) {
                continue;
            }
            let (a, b) = (
                self.perception.obstacle_points[i],
                self.perception.obstacle_points[j],
            );
            let length = (b - a).norm();
            if length > self.join_m {
                continue;
            }
            let pieces = ((length / JOIN_STEP_M).ceil() as usize).clamp(1, JOIN_POINTS + 1);
            for m in 1..pieces {
                let at = a + (b - a) * (m as f64 / pieces as f64);
                let now = self.distance_to_body(at);
                self.sensed.push(Sensed {
                    at,
                    saturated: false,
                    now,
                    wall: None,
                });
            }
        }
    }

    /// By how much the body's corners, moved to `pose` (robot frame of
    /// now), stay out of `wall` beyond their depths now (m; negative when
    /// one goes deeper).
    fn wall_margin(&self, wall: &Wall, pose: &Pose) -> f64 {
        if self.round_m.is_some() {
            // The circle's reach along each normal moves with its centre.
            return wall
                .normals
                .iter()
                .map(|n| 1e-9 - Vector2::new(pose.x, pose.y).dot(n))
                .fold(f64::INFINITY, f64::min);
        }
        let (s, c) = pose.theta.sin_cos();
        let n = self.corners.len();
        let mut least = f64::INFINITY;
        for (k, normal) in wall.normals.iter().enumerate() {
            let depths = &self.depths_now[wall.depths_at + k * n..wall.depths_at + (k + 1) * n];
            for (q, &now) in self.corners.iter().zip(depths) {
                let moved = Vector2::new(c * q.x - s * q.y + pose.x, s * q.x + c * q.y + pose.y);
                least = least.min(now + 1e-9 - (moved - wall.mount).dot(normal));
            }
        }
        least
    }

    /// Whether a reading this step is at its sensor's minimum range (the
    /// body may be touching something there).
    pub fn saturated(&self) -> bool {
        self.sensed.iter().any(|s| s.saturated)
    }

    /// This step's sensed points (robot frame, m).
    pub fn points(&self) -> impl Iterator<Item = Vector2<f64>> + '_ {
        self.sensed.iter().map(|s| s.at)
    }

    /// The signed distance from `q` (body frame) to the body, as the
    /// guard keeps it from a point sensed there: for a point within a
    /// sensor's minimum range on a round body, to its circle (see the
    /// module's doc), else to its polygon.
    fn clearance(&self, q: Vector2<f64>, saturated: bool) -> f64 {
        match self.round_m {
            Some(r) if saturated => q.norm() - r,
            _ => self.distance_to_body(q),
        }
    }

    /// The signed distance from `q` (body frame) to the body polygon:
    /// negative inside, by how deep.
    fn distance_to_body(&self, q: Vector2<f64>) -> f64 {
        let mut outside = f64::INFINITY;
        let mut depth = f64::NEG_INFINITY;
        for e in &self.edges {
            let across = e.normal.dot(&(q - e.from));
            depth = depth.max(across);
            if across > 0.0 {
                let t = ((q - e.from).dot(&e.along) / e.length2).clamp(0.0, 1.0);
                outside = outside.min((e.from + e.along * t - q).norm());
            }
        }
        if depth > 0.0 {
            outside
        } else {
            depth
        }
    }

    /// The least clearance `s` may be left with: the stop distance (or,
    /// nearer already, what it has); a point within a sensor's minimum
    /// range may be anywhere nearer, so the body may not approach it.
    fn need(&self, s: &Sensed) -> f64 {
        if s.saturated {
            s.now - SATURATED_SLACK_M
        } else {
            self.settings.stop_m.min(s.now) - 1e-9
        }
    }

    /// By how much `command`, followed over the horizon, keeps every
    /// sensed point's clearance above what it must keep (m; negative
    /// when it does not).
    pub fn margin(&self, command: Command) -> f64 {
        let mut least = f64::INFINITY;
        self.each_margin(command, |m| {
            least = least.min(m);
            true
        });
        least
    }

    /// Whether `command` keeps the clearance: `margin(command) >= 0`,
    /// found without working out the margins after the first one that
    /// falls short (the usual answer for the scaled and fanned commands
    /// that do not pass).
    pub fn keeps(&self, command: Command) -> bool {
        // `least >= 0` over all margins (a NaN one ignored, as `min`
        // ignores it) is: no margin below 0.
        self.each_margin(command, |m| m >= 0.0 || m.is_nan())
    }

    /// Calls `take` with each point's (and each wall's) margin at each
    /// motion sample until it returns `false`; returns whether it never did.
    fn each_margin(&self, command: Command, mut take: impl FnMut(f64) -> bool) -> bool {
        // A point farther from the body than any part of it moves over the
        // horizon (plus the stop distance) cannot come too near.
        let h = self.settings.horizon_s;
        let sweep = command.v_m_s.abs() * h + command.omega_rad_s.abs() * h * self.reach_m;
        let within = sweep + self.settings.stop_m;
        // The farthest motion sample first: a command that falls short
        // mostly does so at the end of its motion, and `keeps` stops at
        // the first margin below zero (whether there is one, and the
        // least, do not depend on the order).
        for k in (1..=SAMPLES).rev() {
            let t = h * k as f64 / SAMPLES as f64;
            let pose = arc(command, t);
            let (s, c) = pose.theta.sin_cos();
            for p in &self.sensed {
                if p.now > within && p.wall.is_none() {
                    continue;
                }
                // The point in the moved body's frame.
                let d = p.at - Vector2::new(pose.x, pose.y);
                let q = Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
                if !take(self.clearance(q, p.saturated) - self.need(p)) {
                    return false;
                }
                // Within the minimum range: no deeper into the wall it may touch.
                if let Some(w) = &p.wall {
                    if !take(self.wall_margin(w, &pose)) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// `command`, scaled down as little as needed so that over the horizon
    /// the body keeps the stop distance from every sensed point (or, if
    /// it is already nearer, gets no nearer; and never approaches a point
    /// within a sensor's minimum range); with what the guard did, when it
    /// had to scale.
    pub fn limit(&self, command: Command) -> (Command, Option<Intervention>) {
        let h = self.settings.horizon_s;
        // How far any part of the body can move over the horizon.
        let sweep = command.v_m_s.abs() * h + command.omega_rad_s.abs() * h * self.reach_m;
        let near = sweep + self.settings.stop_m;
        let relevant = self.sensed.iter().any(|p| p.now < near || p.saturated);
        let finite = command.v_m_s.is_finite() && command.omega_rad_s.is_finite();
        if !(relevant && finite) || self.keeps(command) {
            return (command, None);
        }
        // Standing still (0) always keeps the clearance.
        let lo = command.largest_kept_fraction(|c| self.keeps(c));
        let nearest = self
            .sensed
            .iter()
            .min_by(|a, b| a.now.total_cmp(&b.now))
            .map_or_else(Vector2::zeros, |s| s.at);
        (
            command.scaled(lo),
            Some(Intervention {
                asked: command,
                scale: lo,
                nearest,
            }),
        )
    }

    fn to_command(&self, [l, r]: [f64; 2]) -> Command {
        let rw = self.wheel_radius_m;
        Command {
            v_m_s: rw * (l + r) / 2.0,
            omega_rad_s: rw * (r - l) / self.wheel_base_m,
        }
    }
}

/// The pairs of sensors next to each other round the robot (by heading),
/// less than a right angle apart.
pub(crate) fn neighbouring_sensors(robot: &RobotDescription) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..robot.sensors.len()).collect();
    let heading = |i: usize| crate::geometry::normalize_angle(robot.sensors[i].heading_rad);
    order.sort_by(|&a, &b| heading(a).total_cmp(&heading(b)));
    let n = order.len();
    if n < 2 {
        return Vec::new();
    }
    (0..n)
        .map(|k| (order[k], order[(k + 1) % n]))
        .filter(|&(a, b)| {
            let gap = crate::geometry::normalize_angle(heading(b) - heading(a)).abs();
            a != b && gap < core::f64::consts::FRAC_PI_2
        })
        .collect()
}

/// The outward normal of the edge of the polygon `corners` nearest `p`.
fn nearest_edge_normal(
    corners: &[Vector2<f64>],
    normals: &[Vector2<f64>],
    p: Vector2<f64>,
) -> Vector2<f64> {
    let n = corners.len();
    (0..n)
        .map(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            let u = b - a;
            let t = ((p - a).dot(&u) / u.norm_squared()).clamp(0.0, 1.0);
            ((a + u * t - p).norm(), normals[i])
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map_or(Vector2::zeros(), |(_, normal)| normal)
}

/// The distance below which a sensor's reading saturates (m).
pub(crate) fn min_range_m(response: &SensorResponse) -> f64 {
    match response {
        SensorResponse::Infrared(r) => r.min_range_m,
        SensorResponse::Linear(r) => r.min_range_m,
        SensorResponse::Lookup(r) => r.min_range_m(),
    }
}

/// The pose reached after `t` seconds of `command` from the origin.
pub(crate) fn arc(command: Command, t: f64) -> Pose {
    let (v, w) = (command.v_m_s, command.omega_rad_s);
    let theta = w * t;
    if w.abs() < 1e-9 {
        return Pose::new(v * t, 0.0, theta);
    }
    let r = v / w;
    Pose::new(r * theta.sin(), r * (1.0 - theta.cos()), theta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::Brain;
    use crate::hal::{ErrorType, RobotDescription};

    fn guard() -> ClearanceGuard {
        ClearanceGuard::new(
            &RobotDescription::khepera_iii(),
            GuardSettings {
                stop_m: 0.005,
                horizon_s: 0.25,
            },
        )
    }

    /// Readings with sensor `i` at `d` m and the others seeing nothing.
    fn readings(hits: &[(usize, f64)]) -> Vec<u32> {
        let robot = RobotDescription::khepera_iii();
        (0..9)
            .map(|k| {
                let d = hits.iter().find(|(i, _)| *i == k).map(|(_, d)| *d);
                robot.sensors[k].response.reading(d)
            })
            .collect()
    }

    fn forward(v: f64) -> Command {
        Command {
            v_m_s: v,
            omega_rad_s: 0.0,
        }
    }

    #[test]
    fn nothing_sensed_nothing_changed() {
        let mut g = guard();
        g.observe(&readings(&[]));
        assert_eq!(g.limit(forward(0.3)), (forward(0.3), None));
    }

    #[test]
    fn a_wall_ahead_slows_in_proportion_and_stops_at_the_stop_distance() {
        let mut g = guard();
        let mut speeds = Vec::new();
        // Sensors 3 and 4 (±13°) see a wall at these distances (the last
        // within the sensors' 0.02 m minimum range).
        for d in [0.15, 0.1, 0.05, 0.03, 0.01] {
            g.observe(&readings(&[(3, d), (4, d)]));
            let (c, _) = g.limit(forward(0.3148));
            // The commanded motion over the horizon keeps the stop distance
            // (or, within the minimum range, gets no nearer).
            assert!(g.margin(c) >= 0.0, "at {d}: {}", g.margin(c));
            speeds.push(c.v_m_s);
        }
        assert!(speeds.windows(2).all(|w| w[1] <= w[0]), "{speeds:?}");
        assert_eq!(speeds[0], 0.3148, "far enough: full speed");
        assert!(speeds[3] < 0.12, "{speeds:?}");
        assert!(speeds[4] < 1e-6, "{speeds:?}");
    }

    #[test]
    fn never_commands_into_a_point_nearer_than_the_stop_distance() {
        let mut g = guard();
        // Something within the minimum range of the sensor at -75° (which
        // may be anywhere nearer), and, as a sensor with a shorter minimum
        // range would read it, a point 3 mm off the nose.
        g.observe(&readings(&[(6, 0.0)]));
        assert!(g.sensed.iter().any(|s| s.saturated));
        let at = Vector2::new(0.077, 0.0);
        g.sensed.push(Sensed {
            at,
            saturated: false,
            now: g.distance_to_body(at),
            wall: None,
        });
        assert!((g.sensed[1].now - 0.003).abs() < 1e-12);
        for (v, w) in [
            (0.3, 0.0),
            (0.3, 2.0),
            (0.0, 2.0),
            (0.1, -1.0),
            (-0.2, 0.0),
            (0.0, -2.0),
        ] {
            let asked = Command {
                v_m_s: v,
                omega_rad_s: w,
            };
            let (c, _) = g.limit(asked);
            assert!(g.margin(c) >= 0.0, "({v}, {w}) -> {c:?}: {}", g.margin(c));
        }
        // Backing away is let through whole.
        let back = forward(-0.2);
        assert_eq!(g.limit(back).0, back);
    }

    #[test]
    fn keeps_is_whether_the_margin_is_not_negative() {
        // `keeps` stops at the first margin below zero; it must answer
        // what `margin(..) >= 0` answers, for commands either way.
        let mut g = guard();
        g.observe(&readings(&[(3, 0.03), (4, 0.02), (6, 0.0)]));
        let (mut kept, mut refused) = (0, 0);
        for v in [-0.3, -0.1, 0.0, 0.05, 0.1, 0.3] {
            for w in [-2.0, -0.5, 0.0, 0.5, 2.0] {
                let c = Command {
                    v_m_s: v,
                    omega_rad_s: w,
                };
                let keeps = g.keeps(c);
                assert_eq!(keeps, g.margin(c) >= 0.0, "({v}, {w}): {}", g.margin(c));
                kept += keeps as usize;
                refused += !keeps as usize;
            }
        }
        assert!(kept > 0 && refused > 0, "{kept} kept, {refused} refused");
    }

    #[test]
    fn touching_a_wall_along_its_side_it_may_back_away_but_not_turn() {
        let mut g = guard();
        g.observe(&readings(&[(5, 0.01), (6, 0.01), (7, 0.03)]));
        let back = forward(-0.1);
        assert_eq!(g.limit(back).0, back);
        // Turning swings a corner out beyond the side.
        for w in [2.0, -2.0] {
            let spin = Command {
                v_m_s: 0.0,
                omega_rad_s: w,
            };
            assert_eq!(g.limit(spin).0, Command::default(), "turning {w}");
        }
        assert_eq!(g.limit(forward(0.2)).0.v_m_s, 0.0);
    }

    #[test]
    fn a_round_body_touching_a_wall_may_turn_on_the_spot_and_back_away_but_not_approach() {
        let robot = RobotDescription::khepera_iv();
        let mut g = ClearanceGuard::new(
            &robot,
            GuardSettings {
                stop_m: 0.004,
                horizon_s: 0.25,
            },
        );
        // The right-hand sensor (number 5, at -90 degrees) touching.
        let mut r: Vec<u32> = robot
            .sensors
            .iter()
            .map(|s| s.response.reading(None))
            .collect();
        r[5] = robot.sensors[5].response.reading(Some(0.0));
        g.observe(&r);
        assert!(g.saturated());
        for omega in [-1.4, 1.4] {
            let spin = Command {
                v_m_s: 0.0,
                omega_rad_s: omega,
            };
            assert_eq!(g.limit(spin).0, spin, "turning on the spot, {omega} rad/s");
        }
        assert_eq!(g.limit(forward(0.1)).0, forward(0.1), "driving on along it");
        let towards = Command {
            v_m_s: 0.1,
            omega_rad_s: -1.0,
        };
        assert_eq!(g.limit(towards).0.v_m_s, 0.0, "curving into it");
    }

    #[test]
    fn turning_on_the_spot_beside_a_wall_is_allowed() {
        let mut g = guard();
        // A wall 0.04 m off the left side sensors.
        g.observe(&readings(&[(1, 0.04), (0, 0.06)]));
        let spin = Command {
            v_m_s: 0.0,
            omega_rad_s: -2.0,
        };
        assert_eq!(g.limit(spin).0, spin);
    }

    #[test]
    fn the_guarded_classic_stops_short_of_a_wall_it_would_hit() {
        use crate::brain::{AnyRobot, BrainConfig, BrainSetup};
        use crate::hal::{ProximitySensors, WheelDrive, WheelEncoders};
        // A robot facing a wall 0.1 m ahead of its nose that never moves:
        // whatever the brain asks, the wheels must not drive into it.
        struct Facing {
            readings: Vec<u32>,
            rates: [f64; 2],
        }
        impl ErrorType for Facing {
            type Error = core::convert::Infallible;
        }
        impl ProximitySensors for Facing {
            fn read_proximity_sensors(&mut self, r: &mut [u32]) -> Result<(), Self::Error> {
                r.copy_from_slice(&self.readings);
                Ok(())
            }
        }
        impl WheelEncoders for Facing {
            fn read_wheel_encoders(&mut self) -> Result<[i64; 2], Self::Error> {
                Ok([0, 0])
            }
        }
        impl WheelDrive for Facing {
            fn set_wheel_drive_rates(&mut self, l: f64, r: f64) -> Result<(), Self::Error> {
                self.rates = [l, r];
                Ok(())
            }
        }
        let robot = RobotDescription::khepera_iii();
        let setup = BrainSetup {
            robot: &robot,
            start: Pose::default(),
            goal: [1.0, 0.0],
        };
        let mut brain = Guarded::new(BrainConfig::classic().build(&setup), guard());
        let mut facing = AnyRobot(Facing {
            readings: readings(&[(3, 0.03), (4, 0.03)]),
            rates: [0.0; 2],
        });
        let report = brain.step(&mut facing, 0.05).unwrap();
        let sent = facing.0.rates;
        let c = brain.guard().to_command(sent);
        let reported = report.command.unwrap();
        assert!((reported.v_m_s - c.v_m_s).abs() < 1e-12);
        assert!((reported.omega_rad_s - c.omega_rad_s).abs() < 1e-12);
        assert!(brain.guard().margin(c) >= 0.0, "{c:?}");
        assert!(c.v_m_s < 0.2, "it slowed: {c:?}");
    }
}
