//! Guarding the gap between two beams next to a near reading, beside a
//! sensor that has long read nothing.
//!
//! Without noise a dead sensor reads what a live one facing open space
//! reads. A sensor that reads a surface within [`NEAR_M`] while the
//! neighbour looking more ahead has read nothing for [`SILENT_STEPS`]
//! may be beside a surface that reaches on into that neighbour's beam,
//! unseen because the neighbour failed: a wall converging with the path
//! that sensor 1 (75°) reads closing in while a dead sensor 2 (42°) reads
//! nothing (Khepera III random maps 44, 96, 687, 851 with
//! `maps/noise/dropout_sensor2.toml`). The navigator then chooses its
//! commands (its own clearance test, `ClearanceGuard`) as if the silent
//! neighbour read that surface too, at the same distance: driving on
//! into it is held back, turning away is not. The outer guard still
//! sees the readings as they are. Measured in `docs/noise.md`.
//! Only a surface that would run on into that beam is carried there: the
//! line through the sensor's last two hits must cross it (within
//! [`NEAR_REACH_M`]), and no beam that read something lately may have
//! read past that line between the hit and the beam ([`SEEN_STEPS`]). A
//! live neighbour beside a surface that ends or falls away, as the corner
//! of a box in a squeeze, rightly reads nothing (Khepera III map 586).
//!
//! That waits for the surface to come within [`NEAR_M`]: too late at full
//! speed for a surface *crossing* the robot's way. Sensor 1 reads a box's
//! face closing in by a centimetre a step while a dead sensor 2 reads
//! nothing (maps 51, 323, 611 with `dropout_sensor2.toml`), or sensor 2
//! glimpses the edge of something straight ahead, where a dead sensor 3
//! looks (maps 259, 611, 908 with `dropout_sensor3.toml`), and two steps
//! later the body touches it. So a surface one sensor traces (its hits on
//! two steps running, a few millimetres to [`SURFACE_GAP_M`] apart, joined
//! by a straight line) is also carried on into the beam of a neighbour
//! that has read nothing for [`TRACE_SILENT_STEPS`]: where the line
//! crosses that beam within [`TRACE_REACH_M`], the neighbour is taken to
//! read it there, which is what it would read if it worked and the
//! surface went on straight. A live neighbour reads such a surface
//! itself; a surface that ends before the beam only slows the robot for
//! the steps its edge is traced.
//!
//! A live neighbour ahead that reads *past* where a traced surface would
//! cross its beam says that the surface ends before the beam, not where.
//! Between the Khepera IV's beam along its axis and its 45° beams, which
//! leave the body 5 cm either side of it, lies a band ahead where the
//! corner of a box goes unseen while its face, crossing the way, is
//! traced by the 45° beam closing in a centimetre a step; the body then
//! touched the corner 1.5 to 3.5 cm off its axis (random maps 1489 with
//! `plan.margin_m=0.015`, 1418 with `follow.kp=4.5`, 1467 with
//! `guard.horizon_s=0.3`). So when the stretch from the traced hit to
//! that crossing enters the strip the body sweeps driving straight on,
//! the neighbour is taken to read the surface at the crossing, as if it
//! ran on that far ([`GapGuard::ending_in_the_way`]), until a beam that
//! read something passes through the stretch short of the crossing and
//! reads past it ([`SEEN_TO_SHARE`]). Without noise it changed no run's
//! outcome on seeds 0..1500 of either robot (it held the robot back for a
//! moment in 30 Khepera III runs and 7 Khepera IV ones); over eight
//! neighbouring settings of the Khepera IV's gains and margins, the
//! collisions on those seeds fell from 14 to 11 (what is left: a corner
//! met beside the body in a manoeuvre, between the 45° and 90° beams).
//!
//! Pressed at its minimum range, a side sensor is taken by the guard to
//! touch a wall along the body's flank, which the robot may drive on
//! beside; a surface converging ahead of it is what the neighbour ahead
//! reads. So a reading that closed in to its minimum range beside a
//! neighbour whose reading has not changed for [`PRESSED_STEADY_STEPS`]
//! (dead or stuck) is carried into that neighbour's beam too, unless the
//! neighbour's last hit was where the pressed sensor reads (it saw the
//! surface end there): see `GapGuard::pressed_beside_dead`.
//!
//! A robot with rangers (the Khepera IV's sonar, 0.25-2 m) hears what
//! lies ahead before its infrared sensors (0.2 m) could see it, but its
//! map keeps the echoes as soft evidence only (see [`super::sonar`]): with
//! the infrared sensor looking straight ahead dead, nothing hard stops the
//! robot driving into a wall the front ranger heard coming (Khepera IV
//! random maps 4, 26, 107 with sensor 3 dropped out 5 s in). A ranger
//! reads its minimum range for anything that near or nearer, somewhere in
//! its cone; for a ranger whose cone lies, out to that range, within the
//! band the body sweeps driving straight on (the Khepera IV's front one:
//! 6.5 cm either side of its axis at 0.25 m, the body 7 cm), that is
//! something the body will touch within that range if it drives straight
//! on. So while it reads its minimum range, what it hears lies at most
//! that far along its axis less the way the robot drove straight on
//! since (see [`GapGuard::heard`]); within the infrared range, the sensor
//! looking the ranger's way is taken to read it there if its reading has
//! not changed for [`PRESSED_STEADY_STEPS`]. Healthy, that sensor mostly
//! reads the surface itself by then. As the tracing rules, only from
//! `exact` readings: under the Khepera IV's `realistic` noise it cost 2
//! goals of 900 and made a fault (maps 371, 657, 704), with no collision
//! to prevent.

use crate::controllers::Perception;
use crate::geometry::Pose;
use crate::hal::{RobotDescription, SensorResponse};
use nalgebra::Vector2;
use std::collections::VecDeque;

/// A reading at most this far (m) is taken to reach into the gaps beside it.
pub(crate) const NEAR_M: f64 = 0.03;

/// ...beside a sensor that has read nothing for this many steps (3 s at
/// 20 Hz; a live sensor next to one that reads a surface this near has
/// mostly read something in that time).
pub(crate) const SILENT_STEPS: u32 = 60;

/// A near reading is taken into the silent neighbour's beam only if the
/// surface its sensor traces (through its last two hits) crosses that
/// beam within this far (m, about the Khepera III's IR range): a surface
/// that runs away from the beam does not reach into it.
pub(crate) const NEAR_REACH_M: f64 = 0.2;

/// A surface carried into a silent beam is not carried there if, in the
/// last this many steps, a beam that read something passed through the
/// stretch between its hit and the silent beam and read beyond it: the
/// surface ends before (Khepera III random map 586, where sensor 1 reads
/// the corner of a box 2 cm away in a squeeze and sensor 2, alive, reads
/// nothing because there is nothing: the robot had driven on past the
/// corner with sensor 1 reading the box's face falling away, and was
/// held back from driving on there again).
pub(crate) const SEEN_STEPS: u32 = 60;
/// ...ignoring the first this share of the stretch, next to the hit
/// (where beams reading the surface itself cross it)...
pub(crate) const SEEN_FROM_SHARE: f64 = 0.2;
/// ...and beams that read within this far (m) beyond the stretch.
pub(crate) const SEEN_MARGIN_M: f64 = 0.005;
/// A surface taken to end in the way ahead (see the module's notes) is
/// seen to end short of it by a beam that crossed its stretch no further
/// than this share of the way to the beam ahead, which itself reads past
/// the stretch's end.
pub(crate) const SEEN_TO_SHARE: f64 = 0.9;

/// A traced surface is carried into the beam of a neighbour that has read
/// nothing for this many steps (1 s at 20 Hz: a dead sensor 2 had read
/// nothing for 1.5 s when the box on map 323 came into sensor 1's beam).
pub(crate) const TRACE_SILENT_STEPS: u32 = 20;

/// Two hits of one sensor on successive steps lie on one surface when
/// they are at least this far apart (m; nearer, the line through them
/// points nowhere in particular)...
pub(crate) const SURFACE_MIN_M: f64 = 0.003;
/// ...and at most this far apart (m; as the fault monitor's surfaces).
pub(crate) const SURFACE_GAP_M: f64 = 0.04;

/// A traced surface is carried on only while it comes nearer its sensor,
/// from one hit to the next, by at least this share of the way the hit
/// moved along it: a surface closing in on the robot, not a wall it
/// drives or turns beside (at any speed, so that slowing down for the
/// surface does not make it vanish).
pub(crate) const CLOSING_SHARE: f64 = 0.5;

/// Only the beams looking this near straight ahead (the cosine of their
/// heading at least this) are given a traced surface: those the robot
/// drives into.
pub(crate) const AHEAD_COS: f64 = 0.5;

/// ...and only from a sensor looking ahead of abeam (the cosine of its
/// heading above this): one looking abeam sees the walls the robot drives
/// beside, and carried on ahead, a wall seen a few millimetres askew
/// crosses the beams ahead where nothing is (Khepera IV, whose sensors
/// 1 and 5 look abeam: 63 fewer goals of 900 without this).
pub(crate) const TRACER_COS: f64 = 0.1;

/// A traced surface counts where it crosses a silent beam this near the
/// sensor (m): far enough ahead to slow down from full speed.
pub(crate) const TRACE_REACH_M: f64 = 0.06;

/// A reading at its sensor's minimum range is carried into the beam of
/// the neighbour looking more ahead when that neighbour's reading has not
/// changed for this many steps the robot moved on (dead: reading nothing,
/// or stuck at one reading; 1 s at 20 Hz)...
pub(crate) const PRESSED_STEADY_STEPS: u32 = 20;
/// ...and the saturated reading came down to the minimum range from at
/// least this much further away (m) without backing off, its hits on
/// successive steps at most [`SURFACE_GAP_M`] apart: a surface that
/// closed in on the sensor's side while the neighbour saw none of it...
pub(crate) const PRESSED_CLOSED_M: f64 = 0.04;
/// ...(a reading that grows by no more than this, m, from one step to the
/// next has not backed off).
pub(crate) const PRESSED_SLACK_M: f64 = 0.003;

/// What a ranger at its minimum range hears is carried on as the robot
/// drives only while it has turned at most this far (rad) since: turned
/// further, the echo may be another object in the cone, at most the
/// minimum range away again.
pub(crate) const ECHO_TURN_RAD: f64 = 0.1;

/// ...and taken to lie this much (m) nearer than that: a surface askew to
/// the robot's way meets the body's shoulder before it comes to the
/// ranger at the front (by 2 cm for a surface at 45° on the Khepera IV,
/// `R (1 - cos 45°)`; random map 4 with the front sensor dropped out, where
/// the robot crept up to a wall it took to be 1 cm off and touched it).
pub(crate) const ECHO_SHOULDER_M: f64 = 0.02;

/// The robot moved on a step when its odometry pose changed by this
/// much (m, or rad).
const MOVED_EPS: f64 = 1e-4;

/// The sensors' neighbours and responses.
#[derive(Debug, Clone)]
pub(crate) struct GapGuard {
    pairs: Vec<(usize, usize)>,
    responses: Vec<SensorResponse>,
    /// Each sensor's position and the unit vector it looks along (robot frame).
    mounts: Vec<(Vector2<f64>, Vector2<f64>)>,
    out: Vec<u32>,
    /// Steps since each sensor last read anything.
    silent: Vec<u32>,
    /// Each sensor's last two hits at least [`SURFACE_MIN_M`] apart, the
    /// latest second, while it reads something (odometry frame).
    hits: Vec<[Option<Vector2<f64>>; 2]>,
    /// Whether this step's readings gave a silent sensor a reading.
    guessed: bool,
    /// Steps taken (readings given).
    step: u32,
    /// The beams that read something in the last [`SEEN_STEPS`]: the
    /// step, the sensor, where it looked from and what it hit (odometry frame).
    beams: VecDeque<(u32, usize, Vector2<f64>, Vector2<f64>)>,
    /// Each sensor's minimum range (m).
    min_ranges_m: Vec<f64>,
    /// Each sensor's last reading and how many steps the robot moved on
    /// while it stayed the same.
    steady: Vec<(u32, u32)>,
    /// Where each sensor's reading last changed to a hit (odometry frame):
    /// for a sensor that went silent or stuck, its last true hit.
    changed_hits: Vec<Option<Vector2<f64>>>,
    /// For each sensor reading something, the distance (m) its reading has
    /// come down from without backing off or jumping to another surface,
    /// its last distance and its last hit (odometry frame).
    approach: Vec<Option<(f64, f64, Vector2<f64>)>>,
    /// The odometry pose on the step before.
    last_pose: Option<Pose>,
    /// The rangers whose cones lie, out to their minimum range, in the
    /// band the body sweeps driving straight on, each with its minimum
    /// range (m) and the infrared sensor looking its way.
    front_rangers: Vec<(usize, f64, usize)>,
    /// For each of those, while it reads its minimum range: how far (m)
    /// along its axis at most what it hears lies, and the odometry heading
    /// (rad) that was worked out for.
    heard_within: Vec<Option<(f64, f64)>>,
    /// The odometry pose at the last [`heard`](Self::heard).
    heard_pose: Option<Pose>,
    /// Half the width of the strip the body sweeps driving straight on (m).
    strip_m: f64,
}

impl GapGuard {
    /// For `robot`'s sensors.
    pub fn new(robot: &RobotDescription) -> Self {
        GapGuard {
            // Each pair with the one looking more ahead second.
            pairs: crate::brain::guard::neighbouring_sensors(robot)
                .into_iter()
                .map(|(a, b)| {
                    let ahead = |i: usize| robot.sensors[i].heading_rad.cos();
                    if ahead(a) > ahead(b) {
                        (b, a)
                    } else {
                        (a, b)
                    }
                })
                .collect(),
            responses: robot.sensors.iter().map(|s| s.response.clone()).collect(),
            mounts: robot
                .sensors
                .iter()
                .map(|s| {
                    let (sin, cos) = s.heading_rad.sin_cos();
                    (Vector2::new(s.x_m, s.y_m), Vector2::new(cos, sin))
                })
                .collect(),
            out: Vec::new(),
            silent: vec![0; robot.sensors.len()],
            hits: vec![[None, None]; robot.sensors.len()],
            guessed: false,
            step: 0,
            beams: VecDeque::new(),
            min_ranges_m: robot
                .sensors
                .iter()
                .map(|s| crate::brain::guard::min_range_m(&s.response))
                .collect(),
            steady: vec![(u32::MAX, 0); robot.sensors.len()],
            changed_hits: vec![None; robot.sensors.len()],
            approach: vec![None; robot.sensors.len()],
            last_pose: None,
            front_rangers: front_rangers(robot),
            heard_within: vec![None; robot.rangers.len()],
            heard_pose: None,
            strip_m: robot.half_width_m(),
        }
    }

    /// Takes in this step's sonar `ranges_m` (one per ranger), the robot at
    /// `pose` by its odometry: for each front ranger reading its minimum
    /// range, how far along its axis at most what it hears lies. That is
    /// the minimum range when it comes to read it (or has turned by
    /// [`ECHO_TURN_RAD`] since), less the way the robot drove straight on
    /// since (backing off gives it back, up to the minimum range).
    pub fn heard(&mut self, ranges_m: &[f64], pose: &Pose) {
        let forward = self.heard_pose.map_or(0.0, |last| {
            let (s, c) = last.theta.sin_cos();
            (pose.x - last.x) * c + (pose.y - last.y) * s
        });
        self.heard_pose = Some(*pose);
        for &(r, min_m, _) in &self.front_rangers {
            let at_min = ranges_m.get(r).is_some_and(|&d| d <= min_m + 1e-9);
            self.heard_within[r] = match self.heard_within[r] {
                _ if !at_min => None,
                Some((within, theta))
                    if crate::geometry::normalize_angle(pose.theta - theta).abs()
                        <= ECHO_TURN_RAD =>
                {
                    Some(((within - forward).clamp(0.0, min_m), theta))
                }
                _ => Some((min_m, pose.theta)),
            };
        }
    }

    /// Sensor `i`'s hit before this one, in the robot frame (`pose` the
    /// robot's odometry pose), if it has one.
    fn hit_before(&self, i: usize, pose: &Pose) -> Option<Vector2<f64>> {
        Some(pose.inverse().transform_point(self.hits[i][0]?))
    }

    /// How far along sensor `j`'s beam (negative: behind the sensor) the
    /// line through a sensor's hit `before` and this one (`hit`, both robot
    /// frame) crosses it, if it does.
    fn crossing(&self, before: Vector2<f64>, hit: Vector2<f64>, j: usize) -> Option<f64> {
        let along = hit - before;
        let (mount, look) = self.mounts[j];
        let across = look.perp(&along);
        if across.abs() < 1e-9 {
            return None;
        }
        Some((hit - mount).perp(&along) / across)
    }

    /// Whether a recent beam of a sensor other than `j` that read
    /// something passed through the stretch from `a` to `b` (odometry
    /// frame) and read beyond it.
    fn seen_through(&self, a: Vector2<f64>, b: Vector2<f64>, j: usize) -> bool {
        self.seen_past(a, b, Some(j), 1.0)
    }

    /// Whether a recent beam (of a sensor other than `except`) that read
    /// something passed through the stretch from `a` to `b` (odometry
    /// frame), from [`SEEN_FROM_SHARE`] of the way to `to_share` of it,
    /// and read beyond it.
    fn seen_past(
        &self,
        a: Vector2<f64>,
        b: Vector2<f64>,
        except: Option<usize>,
        to_share: f64,
    ) -> bool {
        let ab = b - a;
        self.beams.iter().any(|&(_, k, from, to)| {
            if Some(k) == except {
                return false;
            }
            let along = to - from;
            let len = along.norm();
            let across = along.perp(&ab);
            if across.abs() < 1e-12 || len < 1e-9 {
                return false;
            }
            // from + s·along = a + r·ab, solved for s and r.
            let s = (a - from).perp(&ab) / across;
            let r = (a - from).perp(&along) / across;
            (SEEN_FROM_SHARE..=to_share).contains(&r) && s >= 0.0 && s * len < len - SEEN_MARGIN_M
        })
    }

    /// How far along sensor `j`'s beam (looking ahead) to take it to read
    /// the surface sensor `i` (a tracer) traces closing in, when `j` reads
    /// past where that surface would cross its beam: the surface ends
    /// somewhere on the stretch from `i`'s hit to that crossing, and the
    /// stretch enters the strip the body sweeps driving straight on, and
    /// no recent beam has read past it there (short of the crossing,
    /// which `j` itself reads past).
    fn ending_in_the_way(
        &self,
        i: usize,
        j: usize,
        perception: &Perception,
        pose: &Pose,
    ) -> Option<f64> {
        let reads = |k: usize| perception.detections.get(k) == Some(&true);
        if !(reads(i) && reads(j)) {
            return None;
        }
        let hit = perception.obstacle_points[i];
        let t = self.traced_into(i, hit, pose, j)?;
        if perception.distances_m[j] <= t + SEEN_MARGIN_M {
            return None; // it reads the surface itself
        }
        let (mount, look) = self.mounts[j];
        let cross = mount + look * t;
        let enters = hit.y.abs() > self.strip_m && cross.y.abs() < self.strip_m;
        let (a, b) = (pose.transform_point(hit), pose.transform_point(cross));
        let seen = self.seen_past(a, b, None, SEEN_TO_SHARE);
        (enters && !seen).then_some(t)
    }

    /// How far along sensor `j`'s beam the surface through sensor `i`'s
    /// hit before and this one (`hit`, robot frame; `pose` the robot's
    /// odometry pose) crosses it, if it does within [`TRACE_REACH_M`]
    /// while closing in on sensor `i`.
    fn traced_into(&self, i: usize, hit: Vector2<f64>, pose: &Pose, j: usize) -> Option<f64> {
        let before = self.hit_before(i, pose)?;
        let along = hit - before;
        let mount_i = self.mounts[i].0;
        let closing = (before - mount_i).norm() - (hit - mount_i).norm();
        if along.norm() > SURFACE_GAP_M || closing < CLOSING_SHARE * along.norm() {
            return None;
        }
        self.crossing(before, hit, j)
            .filter(|t| (0.0..=TRACE_REACH_M).contains(t))
    }

    /// Whether the surface sensor `i` reads at `hit` (robot frame), taken
    /// to cross sensor `j`'s beam `t` along it, has been seen not to reach
    /// there (see [`SEEN_STEPS`]).
    fn seen_short(&self, hit: Vector2<f64>, pose: &Pose, j: usize, t: f64) -> bool {
        let (mount, look) = self.mounts[j];
        self.seen_through(
            pose.transform_point(hit),
            pose.transform_point(mount + look * t),
            j,
        )
    }

    /// This step's `readings` (as `perception` decoded them, the robot at
    /// `pose` by its odometry), with each sensor that reads nothing beside
    /// one that reads a surface within [`NEAR_M`] given that surface's
    /// distance, and beside one that traces a surface into its beam, the
    /// distance it crosses there.
    /// Surfaces are traced only from `exact` readings (noise estimated at
    /// nothing): under noise a hit errs by a centimetre, and the line
    /// through two hits points anywhere (under `realistic` noise at twice
    /// its scale, tracing them cost the Khepera III 11 goals of 894 and a
    /// collision, and the Khepera IV under `realistic` 18 goals of 900).
    pub fn readings(
        &mut self,
        readings: &[u32],
        perception: &Perception,
        pose: &Pose,
        exact: bool,
    ) -> &[u32] {
        self.step += 1;
        self.out.clear();
        self.out.extend_from_slice(readings);
        self.guessed = false;
        for (k, silent) in self.silent.iter_mut().enumerate() {
            *silent = if perception.detections.get(k) == Some(&true) {
                0
            } else {
                silent.saturating_add(1)
            };
        }
        let moved = self.last_pose.is_some_and(|last| {
            (pose.position() - last.position()).norm() > MOVED_EPS
                || crate::geometry::normalize_angle(pose.theta - last.theta).abs() > MOVED_EPS
        });
        self.last_pose = Some(*pose);
        for (k, steady) in self.steady.iter_mut().enumerate() {
            let now = readings.get(k).copied().unwrap_or(0);
            *steady = if steady.0 != now {
                if perception.detections.get(k) == Some(&true) {
                    self.changed_hits[k] =
                        Some(pose.transform_point(perception.obstacle_points[k]));
                }
                (now, 0)
            } else {
                (now, steady.1.saturating_add(moved as u32))
            };
        }
        for (k, approach) in self.approach.iter_mut().enumerate() {
            if perception.detections.get(k) != Some(&true) {
                *approach = None;
                continue;
            }
            let d = perception.distances_m[k];
            let hit = pose.transform_point(perception.obstacle_points[k]);
            // Still coming in on one surface: no further than before (but
            // for the slack), and a hit on the same surface as the last.
            *approach = match *approach {
                Some((from, last_m, last_hit))
                    if d <= last_m + PRESSED_SLACK_M
                        && (hit - last_hit).norm() <= SURFACE_GAP_M =>
                {
                    Some((from, d, hit))
                }
                _ => Some((d, d, hit)),
            };
        }
        while self
            .beams
            .front()
            .is_some_and(|b| b.0 + SEEN_STEPS < self.step)
        {
            self.beams.pop_front();
        }
        for (k, hits) in self.hits.iter_mut().enumerate() {
            if perception.detections.get(k) != Some(&true) {
                *hits = [None, None];
                continue;
            }
            let hit = pose.transform_point(perception.obstacle_points[k]);
            self.beams
                .push_back((self.step, k, pose.transform_point(self.mounts[k].0), hit));
            // A hit that has not moved (the robot stopped) keeps the one
            // before, so that the surface stays traced while it stands.
            match hits[1] {
                Some(last) if (hit - last).norm() < SURFACE_MIN_M => {}
                last => *hits = [last, Some(hit)],
            }
        }
        let near = |i: usize| {
            (perception.detections.get(i) == Some(&true) && perception.distances_m[i] <= NEAR_M)
                .then(|| perception.distances_m[i])
        };
        for &(i, j) in &self.pairs {
            if perception.detections.get(j) == Some(&false) && self.silent[j] >= SILENT_STEPS {
                // With no line traced yet, as it reads.
                let hit = perception.obstacle_points[i];
                let reaches = match self.hit_before(i, pose) {
                    None => true,
                    Some(before) => self
                        .crossing(before, hit, j)
                        .filter(|t| (0.0..=NEAR_REACH_M).contains(t))
                        .is_some_and(|t| !self.seen_short(hit, pose, j, t)),
                };
                if let (Some(d), true) = (near(i), reaches) {
                    self.out[j] = self.responses[j].reading(Some(d));
                }
            }
        }
        // Either way round: a surface may cross the way ahead from either side.
        for &(a, b) in self.pairs.iter().filter(|_| exact) {
            for (i, j) in [(a, b), (b, a)] {
                if self.mounts[j].1.x < AHEAD_COS || self.mounts[i].1.x < TRACER_COS {
                    continue;
                }
                let hit = perception.obstacle_points[i];
                let silent_j = perception.detections.get(j) == Some(&false)
                    && self.silent[j] >= TRACE_SILENT_STEPS;
                // Into a silent beam, where the surface crosses it; or, for
                // a beam that reads past where it would cross, there too
                // while it may end inside the strip the body sweeps (see
                // the module's notes).
                let taken = if silent_j && perception.detections.get(i) == Some(&true) {
                    self.traced_into(i, hit, pose, j)
                } else {
                    self.ending_in_the_way(i, j, perception, pose)
                };
                if let Some(t) = taken {
                    self.guessed |= carry(&mut self.out[j], &self.responses[j], t);
                }
            }
        }
        for &(r, _, j) in self.front_rangers.iter().filter(|_| exact) {
            let Some((within, _)) = self.heard_within[r] else {
                continue;
            };
            // Between surfaces both neighbours read (the walls of a passage
            // the robot squeezes along, entering the cone at its edges), what
            // the ranger hears may be those walls, which the body passes
            // (Khepera IV random map 684 without noise: a collision later on
            // where the robot had been held back in a squeeze). Beside one
            // surface only, it is mostly a wall the robot drives into at an
            // angle, its near end in a neighbour's beam (9 of the 12 maps
            // left colliding with sensor 3 dropped out when any neighbour
            // reading stopped the rule; 5 of those 12 when both had to).
            let neighbour_reads = self
                .pairs
                .iter()
                .filter(|&&(a, b)| {
                    (a == j && perception.detections.get(b) == Some(&true))
                        || (b == j && perception.detections.get(a) == Some(&true))
                })
                .count()
                >= 2;
            if neighbour_reads {
                continue;
            }
            if self.steady[j].1 >= PRESSED_STEADY_STEPS {
                let d = (within - ECHO_SHOULDER_M).max(0.0);
                self.guessed |= carry(&mut self.out[j], &self.responses[j], d);
            }
        }
        for &(i, j) in self.pairs.iter().filter(|_| exact) {
            if self.pressed_beside_dead(i, j, perception, pose) {
                let d = perception.distances_m[i];
                self.guessed |= carry(&mut self.out[j], &self.responses[j], d);
            }
        }
        &self.out
    }

    /// Whether sensor `i` reads at its minimum range a surface that closed
    /// in on it (by [`PRESSED_CLOSED_M`]) while its neighbour `j`, looking
    /// more ahead, kept one reading ([`PRESSED_STEADY_STEPS`]).
    ///
    /// Pressed at its minimum range, a side sensor (75° on the Khepera
    /// III) is taken by the clearance guard to touch a wall along the
    /// body's side, which the robot may drive on beside. A surface that
    /// converges with the body ahead of that sensor, between its beam and
    /// the next, is what the neighbour ahead reads: when that neighbour is
    /// dead (reads nothing, or is stuck at one reading), the robot drives
    /// its flank into it (Khepera III random map 611 and held-out 1485
    /// with `maps/noise/dropout_sensor2.toml`, 1485 with
    /// `stuck_sensor2.toml`). So the neighbour is then taken to read what
    /// the pressed sensor reads: driving on towards it is held back,
    /// backing off or turning away is not. A live neighbour beside a
    /// surface closing in reads it coming, its reading changing; one that
    /// keeps one reading for a second while the robot moves and a surface
    /// closes in beside it rarely is (the near rule above waits 3 s for a
    /// silent one, which is too late here).
    ///
    /// A live neighbour beside the corner of a box the robot squeezes past
    /// also reads nothing (Khepera III random maps 282 and 586 without
    /// noise): but it read the box up to that corner, and its last hit is
    /// where the pressed sensor now reads (1 to 2 cm away there; 11 cm
    /// on maps 611 and 1485, where the neighbour died reading something
    /// else). So a neighbour whose last hit lies within [`SURFACE_GAP_M`]
    /// of the pressed reading saw the surface end.
    fn pressed_beside_dead(
        &self,
        i: usize,
        j: usize,
        perception: &Perception,
        pose: &Pose,
    ) -> bool {
        let saturated = perception.detections.get(i) == Some(&true)
            && perception.distances_m[i] <= self.min_ranges_m[i] + 1e-9;
        let closed_in =
            self.approach[i].is_some_and(|(from, now, _)| from - now >= PRESSED_CLOSED_M);
        let pressed_at = pose.transform_point(perception.obstacle_points[i]);
        let saw_it_end =
            self.changed_hits[j].is_some_and(|h| (h - pressed_at).norm() <= SURFACE_GAP_M);
        saturated && closed_in && !saw_it_end && self.steady[j].1 >= PRESSED_STEADY_STEPS
    }

    /// Whether the last [`readings`](Self::readings) gave a silent sensor
    /// a reading: the commands must then keep clear of it themselves, as
    /// the outer guard does not see it.
    pub fn guessed(&self) -> bool {
        self.guessed
    }
}

/// Gives a sensor with `response`, reading `out`, the reading of a
/// surface `distance_m` along its beam if that is nearer than what it
/// reads: whether it did.
fn carry(out: &mut u32, response: &SensorResponse, distance_m: f64) -> bool {
    let reading = response.reading(Some(distance_m));
    let nearer = response.distance(reading) < response.distance(*out);
    if nearer {
        *out = reading;
    }
    nearer
}

/// `robot`'s rangers whose cones lie, out to their minimum range, within
/// the band its body sweeps driving straight on (and ahead of it), each
/// with its minimum range and the infrared sensor looking nearest its
/// axis, within its cone: what such a ranger hears at its minimum range,
/// the body touches driving straight on.
fn front_rangers(robot: &RobotDescription) -> Vec<(usize, f64, usize)> {
    let half_band = robot.half_width_m();
    robot
        .rangers
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            [-1.0, 1.0].iter().all(|side| {
                let edge = r.heading_rad + side * r.beam_width_rad / 2.0;
                edge.cos() > 0.0 && (r.y_m + r.min_range_m * edge.sin()).abs() <= half_band
            })
        })
        .filter_map(|(k, r)| {
            let off = |i: &usize| {
                crate::geometry::normalize_angle(robot.sensors[*i].heading_rad - r.heading_rad)
                    .abs()
            };
            (0..robot.sensors.len())
                .filter(|i| off(i) <= r.beam_width_rad / 2.0)
                .min_by(|a, b| off(a).total_cmp(&off(b)))
                .map(|i| (k, r.min_range_m, i))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Khepera III: sensor 1 looks at 75°, sensor 2 at 42°.
    fn seeing(distances_m: &[Option<f64>]) -> (Vec<u32>, Perception) {
        robot_seeing(&RobotDescription::khepera_iii(), distances_m)
    }

    /// Khepera IV readings with `distances_m` (8 sensors).
    fn k4_seeing(distances_m: &[Option<f64>]) -> (Vec<u32>, Perception) {
        robot_seeing(&RobotDescription::khepera_iv(), distances_m)
    }

    /// `robot`'s readings and perception with `distances_m`, one per
    /// sensor (`None`: nothing in range).
    fn robot_seeing(
        robot: &RobotDescription,
        distances_m: &[Option<f64>],
    ) -> (Vec<u32>, Perception) {
        let readings = distances_m
            .iter()
            .zip(&robot.sensors)
            .map(|(d, s)| s.response.reading(*d))
            .collect();
        let perception = Perception {
            distances_m: distances_m.iter().map(|d| d.unwrap_or(0.2)).collect(),
            detections: distances_m.iter().map(Option::is_some).collect(),
            obstacle_points: vec![Vector2::zeros(); distances_m.len()],
        };
        (readings, perception)
    }

    #[test]
    fn a_sensor_silent_for_long_beside_a_near_reading_is_given_it() {
        let robot = RobotDescription::khepera_iii();
        let mut gaps = GapGuard::new(&robot);
        let mut view = [None; 9];
        view[1] = Some(0.1);
        let (far, far_seen) = seeing(&view);
        for _ in 0..SILENT_STEPS {
            assert_eq!(
                gaps.readings(&far, &far_seen, &Pose::default(), true),
                &far[..],
                "nothing near"
            );
        }
        view[1] = Some(0.02);
        let (near, near_seen) = seeing(&view);
        let guarded = gaps
            .readings(&near, &near_seen, &Pose::default(), true)
            .to_vec();
        let at_two_cm = robot.sensors[2].response.reading(Some(0.02));
        assert_eq!(guarded[2], at_two_cm, "sensor 2, ahead of sensor 1");
        assert_eq!(
            guarded[0], near[0],
            "sensor 0 looks less ahead than sensor 1"
        );
        assert_eq!(guarded[1], near[1]);
    }

    #[test]
    fn a_sensor_that_read_something_lately_is_left_as_it_reads() {
        let robot = RobotDescription::khepera_iii();
        let mut gaps = GapGuard::new(&robot);
        let mut view = [None; 9];
        view[2] = Some(0.15);
        let (seen, seen_p) = seeing(&view);
        gaps.readings(&seen, &seen_p, &Pose::default(), true);
        let mut view = [None; 9];
        view[1] = Some(0.02);
        let (near, near_seen) = seeing(&view);
        for _ in 0..SILENT_STEPS - 1 {
            assert_eq!(
                gaps.readings(&near, &near_seen, &Pose::default(), true),
                &near[..]
            );
        }
    }

    /// Khepera III readings with `distances_m`, their points where the
    /// sensors put them.
    fn seen_at(distances_m: &[Option<f64>]) -> (Vec<u32>, Perception) {
        robot_seen_at(&RobotDescription::khepera_iii(), distances_m)
    }

    /// As [`seen_at`], for the Khepera IV.
    fn k4_seen_at(distances_m: &[Option<f64>]) -> (Vec<u32>, Perception) {
        robot_seen_at(&RobotDescription::khepera_iv(), distances_m)
    }

    /// `robot`'s readings with `distances_m`, their points where its
    /// sensors put them.
    fn robot_seen_at(
        robot: &RobotDescription,
        distances_m: &[Option<f64>],
    ) -> (Vec<u32>, Perception) {
        let (readings, mut perception) = robot_seeing(robot, distances_m);
        for (k, s) in robot.sensors.iter().enumerate() {
            let d = perception.distances_m[k];
            perception.obstacle_points[k] = Vector2::new(
                s.x_m + d * s.heading_rad.cos(),
                s.y_m + d * s.heading_rad.sin(),
            );
        }
        (readings, perception)
    }

    #[test]
    fn a_surface_closing_in_beside_a_silent_sensor_is_carried_into_its_beam() {
        let robot = RobotDescription::khepera_iii();
        let mut gaps = GapGuard::new(&robot);
        let quiet = seen_at(&[None; 9]);
        for _ in 0..TRACE_SILENT_STEPS {
            gaps.readings(&quiet.0, &quiet.1, &Pose::default(), true);
        }
        // Sensor 2 (42°) reads a surface 0.17 m away, then, 16 mm on,
        // 0.14 m away: a face crossing the way ahead, closing in fast.
        let mut view = [None; 9];
        view[2] = Some(0.17);
        let (first, first_seen) = seen_at(&view);
        assert_eq!(
            gaps.readings(&first, &first_seen, &Pose::default(), true),
            &first[..],
            "one hit traces nothing"
        );
        view[2] = Some(0.14);
        let (second, second_seen) = seen_at(&view);
        let on = Pose::new(0.016, 0.0, 0.0);
        let guarded = gaps.readings(&second, &second_seen, &on, true).to_vec();
        assert!(gaps.guessed());
        let traced = robot.sensors[3].response.distance(guarded[3]);
        assert!(
            traced < 0.1,
            "sensor 3 (13°) is taken to read the surface {traced} m on"
        );
        assert_eq!(guarded[2], second[2]);
        // Sensor 2 reading 0.14 m on both steps as the robot drives 16 mm
        // on: a wall beside the way, not closing in; nothing is carried on.
        let mut gaps = GapGuard::new(&robot);
        for _ in 0..TRACE_SILENT_STEPS {
            gaps.readings(&quiet.0, &quiet.1, &Pose::default(), true);
        }
        gaps.readings(&second, &second_seen, &Pose::default(), true);
        let wide = gaps.readings(&second, &second_seen, &on, true).to_vec();
        assert!(!gaps.guessed(), "{wide:?}");
    }
    /// Khepera IV: the 45° sensor (2) traces a face across the way, 13 cm
    /// ahead of the axle and closing in, while the 0° sensor (3) reads
    /// past it: the face may end anywhere between, inside the strip the
    /// body sweeps, so sensor 3 is taken to read it where it would cross.
    /// Not when sensor 3 reads the face itself.
    #[test]
    fn a_surface_ending_unseen_in_the_way_ahead_is_carried_into_the_beam_ahead() {
        let robot = RobotDescription::khepera_iv();
        let face_x = 0.13;
        let given = |ahead_m: f64| {
            let mut gaps = GapGuard::new(&robot);
            let mut last = (Vec::new(), Vec::new());
            for x in [0.0, 0.016] {
                let mut view = [None; 8];
                view[2] = Some((face_x - x - 0.0495) * core::f64::consts::SQRT_2);
                view[3] = Some(ahead_m);
                let (r, p) = k4_seen_at(&view);
                let out = gaps
                    .readings(&r, &p, &Pose::new(x, 0.0, 0.0), true)
                    .to_vec();
                last = (r, out);
            }
            (last, gaps.guessed())
        };
        let ((read, out), guessed) = given(0.15);
        assert!(guessed);
        let taken = robot.sensors[3].response.distance(out[3]);
        let crossing = face_x - 0.016 - 0.07;
        assert!(
            (taken - crossing).abs() < 0.005,
            "{taken} m, not {crossing}"
        );
        assert_eq!(out[2], read[2]);
        let ((read, out), guessed) = given(crossing - 0.01);
        assert!(!guessed);
        assert_eq!(out, read, "sensor 3 reads the face itself");
    }

    /// Sensor 1 reads a surface 2 cm away as the robot backs up along it
    /// (a wall beside the way, running on into sensor 2's beam): a silent
    /// sensor 2 is given it, unless sensor 1 had read past where that
    /// wall would run, 4 cm further on (the corner of a box in a squeeze,
    /// Khepera III map 586).
    #[test]
    fn a_near_surface_seen_to_end_short_of_the_silent_beam_is_not_carried() {
        let robot = RobotDescription::khepera_iii();
        let given = |sighted: bool| {
            let mut gaps = GapGuard::new(&robot);
            let mut first = [None; 9];
            if sighted {
                first[1] = Some(0.15);
            }
            let (r, p) = seen_at(&first);
            gaps.readings(&r, &p, &Pose::new(0.04, 0.0, 0.0), true);
            let mut view = [None; 9];
            view[1] = Some(0.02);
            let (near, near_seen) = seen_at(&view);
            let mut last = Vec::new();
            for k in 1..SILENT_STEPS {
                let pose = Pose::new(0.04 - 0.0005 * k as f64, 0.0, 0.0);
                last = gaps.readings(&near, &near_seen, &pose, true).to_vec();
            }
            last[2] != near[2]
        };
        assert!(given(false), "a wall running on into sensor 2's beam");
        assert!(!given(true), "sensor 1 read past where it would run");
    }

    /// Sensor 1 comes in on a surface from 8 cm to its minimum range as
    /// the robot drives on, while sensor 2 reads nothing: sensor 2 is
    /// taken to read it too when its last hit was elsewhere (it died
    /// reading something else), not when its last hit was where sensor 1
    /// now presses (it saw the surface end there: the corner of a box).
    #[test]
    fn a_reading_pressed_beside_a_dead_neighbour_is_carried_into_its_beam() {
        let robot = RobotDescription::khepera_iii();
        let given = |last_hit_m: f64| {
            let mut gaps = GapGuard::new(&robot);
            let (x0, x1, steps) = (0.062, 0.125, 25);
            let mut first = [None; 9];
            first[2] = Some(last_hit_m);
            let (r, p) = seen_at(&first);
            gaps.readings(&r, &p, &Pose::new(x0, 0.0, 0.0), true);
            let mut last = (Vec::new(), false);
            for k in 1..=steps {
                let mut view = [None; 9];
                view[1] = Some((0.08 - 0.003 * (k - 1) as f64).max(0.02));
                let (r, p) = seen_at(&view);
                let pose = Pose::new(x0 + (x1 - x0) * k as f64 / steps as f64, 0.0, 0.0);
                last.0 = gaps.readings(&r, &p, &pose, true).to_vec();
                last.1 = gaps.guessed();
            }
            last
        };
        let (died_elsewhere, guessed) = given(0.15);
        let at = robot.sensors[2].response.distance(died_elsewhere[2]);
        assert!(
            guessed && at <= 0.02 + 1e-9,
            "sensor 2 taken to read {at} m"
        );
        let (saw_it_end, guessed) = given(0.049);
        assert!(!guessed);
        assert_eq!(saw_it_end[2], robot.sensors[2].response.reading(None));
    }

    #[test]
    fn an_echo_at_the_front_rangers_minimum_range_is_carried_into_a_dead_front_beam() {
        let robot = RobotDescription::khepera_iv();
        // Only the front ranger's cone lies in the body's band out to 0.25 m.
        assert_eq!(front_rangers(&robot), vec![(2, 0.25, 3)]);
        let run = |side: Option<f64>, turn: f64| {
            let mut gaps = GapGuard::new(&robot);
            let mut view = [None; 8];
            view[2] = side;
            view[4] = side;
            let (readings, perception) = k4_seeing(&view);
            let mut ranges = [f64::INFINITY, f64::INFINITY, 0.25, 1.0, f64::INFINITY];
            let mut out = Vec::new();
            // Driving straight on 1 cm a step for 25 steps, the front
            // ranger at its minimum range from the start, sensor 3 silent.
            for k in 0..25 {
                let pose = Pose::new(0.01 * k as f64, 0.0, turn * k as f64);
                if k == 0 {
                    ranges[2] = 0.4;
                } else {
                    ranges[2] = 0.25;
                }
                gaps.heard(&ranges, &pose);
                out = gaps.readings(&readings, &perception, &pose, true).to_vec();
            }
            (readings[3], out[3], gaps.guessed())
        };
        // 24 cm on, what it heard lies at most 1 cm ahead (less the shoulder).
        let (silent, guarded, guessed) = run(None, 0.0);
        assert!(guessed);
        assert_eq!(guarded, robot.sensors[3].response.reading(Some(0.0)));
        assert_ne!(guarded, silent);
        // Not between surfaces sensors 2 and 4 read, nor turning as it goes.
        let (silent, guarded, guessed) = run(Some(0.1), 0.0);
        assert!(!guessed);
        assert_eq!(guarded, silent);
        // Turned by 0.1 rad every 5 steps: carried at most 6 cm from 0.25 m.
        let (_, guarded, _) = run(None, 0.02);
        let d = robot.sensors[3].response.distance(guarded);
        assert!(d >= 0.25 - 0.06 - ECHO_SHOULDER_M - 1e-3, "{d}");
    }
}
