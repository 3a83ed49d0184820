//! A fault monitor: a layer that wraps any [`Brain`](super::Brain),
//! watches what passes between it and the robot — IR readings, encoder
//! counts, wheel commands — and stops the robot, with a
//! [`BrainError::Fault`](super::BrainError::Fault) (the run's outcome
//! `fault`), when the hardware has failed in a way that could make the
//! brain drive into something.
//!
//! [`FaultMonitored`] runs the brain it wraps on a robot of its own making,
//! like the [clearance guard](super::Guarded): reads pass through and are
//! recorded; the wheel command is checked against them before it reaches
//! the wheels, and with a fault found the wheels get 0 instead. The
//! monitor knows only what the robot has: its body description, its
//! readings and counts over time, and the commands given. It keeps its own
//! odometry from the counts it sees.
//!
//! The rules (each needs its evidence on [`CONFIRM_STEPS`] steps running):
//!
//! - **A sensor reads too little** (dropped out, or stuck at a weak
//!   reading): a surface the robot saw in the last [`MEMORY_STEPS`] steps
//!   — a segment between two hits of one sensor on successive steps, or of
//!   two neighbouring sensors on one step, each pair nearer than
//!   [`SURFACE_GAP_M`] — crosses the sensor's beam so near that, even
//!   [`SLACK_M`] beyond it, the reading would be [`EXPECT_WIDTHS`] noise
//!   widths above the floor, and the sensor reads [`MISS_WIDTHS`] widths
//!   or less above it. (The surface must cross the beam at more than
//!   [`GRAZING_RAD`], so a beam running along a wall does not count. A
//!   hit whose range one noise width moves by more than
//!   [`HIT_RANGE_SPREAD_M`], where a response is flat, ends no surface.)
//! - **A sensor read nothing where a surface is seen later**: the same
//!   test the other way round in time, for exact readings (noise measured
//!   below [`EXACT_NOISE_COUNTS`](super::reading_floor::EXACT_NOISE_COUNTS)). A surface first seen this step crosses
//!   rays of a sensor that read nothing in the last [`MEMORY_STEPS`]
//!   steps, where it would have read it clearly; once rays of one sensor
//!   from [`CONFIRM_STEPS`] different steps are crossed, it is blind. A
//!   dead sensor looking ahead sees nothing of a wall the robot drives
//!   beside, but its rays crossed the wall before the sensors looking
//!   abeam came to read it, which the first rule, comparing surfaces with
//!   where the beam looks now, cannot tell. (Under noise a hit near a
//!   box's corner may lie a centimetre beyond it, and a ray that passed
//!   the corner a second before then looks crossed; there the first two
//!   rules find a failed sensor anyway: see `docs/noise.md`.)
//! - **A sensor is stuck**: under measurable noise (the readings' noise,
//!   learned as by the navigator, at least [`NOISY_COUNTS`], and readings
//!   that *flicker*: of the times a sensor read its floor two steps
//!   apart, at least [`FLICKER_SHARE`] had a reading above the floor in
//!   between, which noise gives about half the time and a surface coming
//!   into range almost never), the exact
//!   same reading on [`STUCK_STEPS`] steps running, or at its floor on
//!   [`floor_run_needed`](stuck::floor_run_needed) steps (at least [`STUCK_AT_FLOOR_STEPS`]; a live
//!   sensor's readings are clamped at the floor, so they repeat there
//!   now and then), while the robot moved or turned (its odometry). A
//!   dead sensor reading its floor is one such. A reading at the ceiling
//!   (touching) never counts. Without noise a steady reading is no sign of a fault (a
//!   robot driving along a wall reads the same), and a stuck reading only
//!   errs towards obstacles that are not there unless it is too weak, which
//!   the first rule sees.
//! - **An encoder stopped**: its count unchanged on [`CONFIRM_STEPS`] steps
//!   running while its wheel was commanded at [`TURNING_RAD_S`] or more and
//!   the other encoder counted.
//!
//! The rates of false alarms (runs stopped with no fault scheduled) are
//! measured in `docs/noise.md`.
//!
//! Where its parts live: this file holds the monitor ([`FaultMonitor`]),
//! the rules' parameters and the two blindness rules; `beam.rs` what it
//! keeps of each sensor; `surfaces.rs` the surfaces the beams saw and the
//! rays that read nothing, and when one crosses the other; `stuck.rs` the
//! stuck rule; `encoders.rs` the encoder rule; `monitored.rs` the layer
//! that puts the monitor between a brain and its robot
//! ([`FaultMonitored`]).

mod beam;
mod encoders;
mod monitored;
mod stuck;
mod surfaces;

pub use monitored::FaultMonitored;

use super::reading_floor::ReadingFloor;
use super::BrainSetup;
use crate::hal::SensorResponse;
use crate::supervisor::Odometry;
use beam::Beam;
use encoders::EncoderWatch;
use nalgebra::Vector2;
use std::collections::VecDeque;
use stuck::Flicker;
use surfaces::{remember, QuietRay, Ray, Surface};

/// How many steps running a fault's evidence must hold.
pub const CONFIRM_STEPS: u32 = 3;
/// How many steps running a reading must repeat to be stuck.
pub const STUCK_STEPS: u32 = 6;
/// At least this many steps running a reading at its floor must repeat to
/// be stuck (a live sensor under noise facing open space reads its floor
/// about every other step; one whose offset is below the floor more
/// often, and needs a longer run: see [`floor_run_needed`](stuck::floor_run_needed)).
pub const STUCK_AT_FLOOR_STEPS: u32 = 40;

/// How fast a sensor's share of readings above its floor follows.
const ABOVE_SHARE_RATE: f64 = 0.01;

/// How long the monitor remembers the surfaces it saw (steps).
pub const MEMORY_STEPS: u64 = 30;
/// Two hits nearer than this are taken to lie on one surface (m).
pub const SURFACE_GAP_M: f64 = 0.04;
/// A surface shorter than this (m) has no direction, and crosses no beam.
const MIN_SURFACE_M: f64 = 1e-9;
/// A surface crossing a beam counts this much further away (m).
pub const SLACK_M: f64 = 0.02;
/// A surface crossing a beam must make the reading this many noise widths
/// above its floor (taken [`SLACK_M`] further) for a miss to count.
pub const EXPECT_WIDTHS: f64 = 6.0;
/// Into how many pieces a beam is cut where a miss looks for the
/// farthest crossing it would still have seen.
const CROSSINGS: usize = 40;
/// A reading this many noise widths above its floor is a hit that maps a surface.
pub const HIT_WIDTHS: f64 = 5.0;
/// A hit whose range one noise width moves by more than this (m) is no
/// end of a surface.
pub const HIT_RANGE_SPREAD_M: f64 = 0.004;
/// A reading at most this many noise widths above its floor reads nothing.
pub const MISS_WIDTHS: f64 = 2.0;
/// A surface meets a beam at more than this angle for a miss to count (rad).
pub const GRAZING_RAD: f64 = 0.35;
/// Readings flicker (are noisy) when at least this share of floor readings
/// two steps apart have one above the floor between them.
pub const FLICKER_SHARE: f64 = 0.1;
/// How fast the flicker share follows (per pair of floor readings).
const FLICKER_RATE: f64 = 0.002;
/// The noise (counts) above which an exact repeat is suspicious.
pub const NOISY_COUNTS: f64 = 10.0;
/// A wheel commanded at least this fast must count (rad/s).
pub const TURNING_RAD_S: f64 = 0.5;
/// The robot moved over a stuck reading's steps: this far (m) or this
/// much turn (rad).
const MOVED_M: f64 = 0.01;
const TURNED_RAD: f64 = 0.05;

/// What failed, as the monitor concluded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// A sensor reads nothing, or too little, where a surface crosses its beam.
    SensorBlind {
        /// The sensor's index.
        sensor: usize,
    },
    /// A sensor repeats one reading exactly, under noise, while the robot moves.
    SensorStuck {
        /// The sensor's index.
        sensor: usize,
    },
    /// An encoder stopped counting while its wheel was driven.
    EncoderStopped {
        /// 0 left, 1 right.
        wheel: usize,
    },
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Failure::SensorBlind { sensor } => write!(
                f,
                "fault monitor: sensor {sensor} reads nothing where a surface crosses its beam"
            ),
            Failure::SensorStuck { sensor } => write!(
                f,
                "fault monitor: sensor {sensor} repeats one reading while the robot moves"
            ),
            Failure::EncoderStopped { wheel } => write!(
                f,
                "fault monitor: the {} encoder stopped counting while its wheel was driven",
                ["left", "right"][*wheel]
            ),
        }
    }
}

/// The monitor's state: what it has seen and what it concluded.
#[derive(Debug, Clone)]
pub struct FaultMonitor {
    beams: Vec<Beam>,
    /// Pairs of neighbouring sensors (by heading, less than a right angle apart).
    neighbours: Vec<(usize, usize)>,
    floor: ReadingFloor,
    odometry: Odometry,
    surfaces: VecDeque<Surface>,
    step: u64,
    /// The wheels' counts and commands.
    encoders: EncoderWatch,
    failure: Option<Failure>,
    /// How often the readings flicker, as noise makes them.
    flicker: Flicker,
    /// Scratch: this step's hits (robot frame).
    hits: Vec<Option<Vector2<f64>>>,
    /// Scratch: the remembered surfaces near enough the robot this step
    /// for a beam to cross them (see [`FaultMonitor::reach_m`]).
    near: Vec<Surface>,
    /// The farthest from the robot's centre a surface a beam crosses can
    /// begin (m): the farthest sensor's offset plus its range plus a
    /// surface's greatest length.
    reach_m: f64,
    /// The rays of the last [`MEMORY_STEPS`] steps whose sensors read
    /// nothing, and for each sensor how many of its rays a surface seen
    /// later crosses.
    quiet: VecDeque<QuietRay>,
    crossed_rays: Vec<u32>,
    /// This step's readings, not yet checked.
    pending: Vec<u32>,
    has_pending: bool,
}

impl FaultMonitor {
    /// A monitor for `setup`'s robot, expecting IR noise of `expected_sd`
    /// of a sensor's reading span until it has measured the noise.
    pub fn new(setup: &BrainSetup<'_>, expected_sd: f64) -> Self {
        let robot = setup.robot;
        let beams = robot
            .sensors
            .iter()
            .map(|s| Beam {
                at: Vector2::new(s.x_m, s.y_m),
                dir: Vector2::new(s.heading_rad.cos(), s.heading_rad.sin()),
                heading_rad: s.heading_rad,
                response: s.response.clone(),
                range_m: s.response.max_range_m(),
                expected_beyond: core::array::from_fn(|k| {
                    let t = s.response.max_range_m() * k as f64 / CROSSINGS as f64;
                    s.response.reading(Some(t + SLACK_M))
                }),
                last_hit: None,
                previous: [0; 2],
                misses: 0,
                repeated: (u32::MAX, 0, setup.start, 0.0),
                above_floor_share: 0.0,
                quiet_readings: 0,
                clear_reach: None,
            })
            .collect();
        let neighbours = super::guard::neighbouring_sensors(robot);
        FaultMonitor {
            beams,
            neighbours,
            floor: ReadingFloor::new(&robot.sensors, expected_sd),
            odometry: Odometry::new(
                setup.start,
                robot.wheel_radius_m,
                robot.wheel_base_m,
                robot.ticks_per_revolution,
            ),
            surfaces: VecDeque::new(),
            step: 0,
            encoders: EncoderWatch::default(),
            failure: None,
            flicker: Flicker::default(),
            hits: Vec::new(),
            near: Vec::new(),
            reach_m: robot
                .sensors
                .iter()
                .map(|s| s.x_m.hypot(s.y_m) + s.response.max_range_m())
                .fold(0.0, f64::max)
                + SURFACE_GAP_M,
            quiet: VecDeque::new(),
            crossed_rays: vec![0; robot.sensors.len()],
            pending: Vec::new(),
            has_pending: false,
        }
    }

    /// What it concluded failed, once it has.
    pub fn failure(&self) -> Option<Failure> {
        self.failure
    }

    /// Notes one step's readings, to be checked by [`FaultMonitor::check`]
    /// once the step's counts are in too.
    pub fn observe_readings(&mut self, readings: &[u32]) {
        self.pending.clear();
        self.pending.extend_from_slice(readings);
        self.has_pending = true;
    }

    /// Checks the readings noted this step, if any, against what was seen
    /// before (robot pose from the monitor's odometry).
    pub fn check(&mut self) {
        if !core::mem::take(&mut self.has_pending) {
            return;
        }
        let readings = core::mem::take(&mut self.pending);
        self.check_readings(&readings);
        self.pending = readings;
    }

    fn check_readings(&mut self, readings: &[u32]) {
        self.step += 1;
        self.floor.observe(readings);
        let pose = self.odometry.pose;
        let sd = self.floor.noise_sd();
        let exact = self.floor.exact();
        // This step's hits, robot frame.
        let mut hits = core::mem::take(&mut self.hits);
        hits.clear();
        for (i, (&r, beam)) in readings.iter().zip(&self.beams).enumerate() {
            let d = beam.response.distance(r);
            let hit = (self.floor.widths_above_floor(i, r) >= HIT_WIDTHS
                && beam.response.detects(d)
                && range_spread_m(&beam.response, r, sd) <= HIT_RANGE_SPREAD_M)
                .then(|| beam.at + beam.dir * d);
            hits.push(hit);
        }
        // Misses against what was seen before this step: only surfaces
        // within reach of the robot can cross a beam (each beam passes the
        // farther ones by too, but there are many, and many beams).
        let reach2 = (self.reach_m + 1e-6).powi(2);
        let centre = pose.position();
        self.near.clear();
        self.near.extend(
            self.surfaces
                .iter()
                .filter(|s| (s.a - centre).norm_squared() <= reach2),
        );
        for (i, (&r, beam)) in readings.iter().zip(self.beams.iter_mut()).enumerate() {
            let reads_nothing = self.floor.widths_above_floor(i, r) <= MISS_WIDTHS;
            let quiet = if reads_nothing {
                beam.clear_reach(&self.floor, i)
                    .map(|far| Ray::of(beam, &pose, far))
            } else {
                None
            };
            let missed = quiet.is_some_and(|ray| self.near.iter().any(|s| ray.crossed_by(s)));
            if let Some(ray) = quiet.filter(|_| exact) {
                self.quiet.push_back(QuietRay {
                    ray,
                    bounds: ray.bounds(),
                    sensor: i,
                    step: self.step,
                    crossed: false,
                });
            }
            beam.misses = if missed { beam.misses + 1 } else { 0 };
            if beam.misses >= CONFIRM_STEPS && self.failure.is_none() {
                self.failure = Some(Failure::SensorBlind { sensor: i });
            }
            // Exact repeats under noise while the robot moves.
            let reading = stuck::Reading {
                value: r,
                floor: self.floor.floor(i),
                reads_nothing,
                sd,
            };
            let stuck = stuck::note(beam, &mut self.flicker, reading, self.step, &pose);
            if stuck && self.failure.is_none() {
                self.failure = Some(Failure::SensorStuck { sensor: i });
            }
        }
        // Remember this step's surfaces.
        let world = |p: Vector2<f64>| pose.transform_point(p);
        for (beam, hit) in self.beams.iter_mut().zip(&hits) {
            let now = hit.map(world);
            if let (Some(a), Some(b)) = (beam.last_hit, now) {
                if (a - b).norm() < SURFACE_GAP_M {
                    remember(&mut self.surfaces, a, b, self.step);
                }
            }
            beam.last_hit = now;
        }
        for &(i, j) in &self.neighbours {
            if let (Some(a), Some(b)) = (hits[i], hits[j]) {
                if (a - b).norm() < SURFACE_GAP_M {
                    remember(&mut self.surfaces, world(a), world(b), self.step);
                }
            }
        }
        while self
            .surfaces
            .front()
            .is_some_and(|s| s.step + MEMORY_STEPS < self.step)
        {
            self.surfaces.pop_front();
        }
        if exact {
            self.check_quiet_rays();
        } else {
            self.quiet.clear();
            self.crossed_rays.fill(0);
        }
        self.hits = hits;
    }

    /// The surfaces first seen this step against the rays of the last
    /// [`MEMORY_STEPS`] steps that read nothing: a sensor with
    /// [`CONFIRM_STEPS`] of its rays crossed by what the other sensors saw
    /// later is blind.
    fn check_quiet_rays(&mut self) {
        let step = self.step;
        while self
            .quiet
            .front()
            .is_some_and(|q| q.step + MEMORY_STEPS < step)
        {
            if let Some(q) = self.quiet.pop_front().filter(|q| q.crossed) {
                self.crossed_rays[q.sensor] -= 1;
            }
        }
        let fresh = self
            .surfaces
            .iter()
            .rev()
            .take_while(|s| s.step == step)
            .count();
        if fresh == 0 {
            return;
        }
        let new = self.surfaces.range(self.surfaces.len() - fresh..);
        // A ray a new surface crosses meets the box round them all (a
        // micrometre wider, for rounding); most rays pass it by.
        let mut lo = Vector2::repeat(f64::INFINITY);
        let mut hi = Vector2::repeat(f64::NEG_INFINITY);
        for s in new.clone() {
            lo = lo.inf(&s.a.inf(&s.b));
            hi = hi.sup(&s.a.sup(&s.b));
        }
        let (lo, hi) = (lo.add_scalar(-1e-6), hi.add_scalar(1e-6));
        for q in self.quiet.iter_mut() {
            let (from, to) = q.bounds;
            let meets_box = from.x <= hi.x && from.y <= hi.y && lo.x <= to.x && lo.y <= to.y;
            if q.step < step && !q.crossed && meets_box && new.clone().any(|s| q.ray.crossed_by(s))
            {
                q.crossed = true;
                self.crossed_rays[q.sensor] += 1;
                if self.crossed_rays[q.sensor] >= CONFIRM_STEPS && self.failure.is_none() {
                    self.failure = Some(Failure::SensorBlind { sensor: q.sensor });
                }
            }
        }
    }

    /// Folds in the encoder counts.
    pub fn observe_ticks(&mut self, ticks: [i64; 2]) {
        self.odometry.update(ticks);
        if let Some(wheel) = self.encoders.counted(ticks) {
            if self.failure.is_none() {
                self.failure = Some(Failure::EncoderStopped { wheel });
            }
        }
    }

    /// Notes the wheel command sent (rad/s).
    pub fn observe_command(&mut self, left: f64, right: f64) {
        self.encoders.commanded(left, right);
    }
}

/// How far a reading's noise moves the range it gives (m): half the span
/// of the ranges read one noise width `sd` (counts) either side of it.
/// Where a response is flat (the Khepera IV's IR reads 990 to 1023 over
/// its first 3 cm) a few counts of noise move a hit by centimetres, mostly
/// along the beam, and two such hits make a "surface" across it.
fn range_spread_m(response: &SensorResponse, reading: u32, sd: f64) -> f64 {
    let shifted = |by: f64| response.distance((reading as f64 + by).max(0.0).round() as u32);
    (shifted(sd) - shifted(-sd)).abs() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::{
        AnyRobot, Brain, BrainError, BrainRobot, BrainSetup, StateInfo, Status, StepReport,
    };
    use crate::geometry::Pose;
    use crate::hal::{ErrorType, ProximitySensors, RobotDescription, WheelDrive, WheelEncoders};

    /// Whether a surface crosses the beam within `far`, tested on every
    /// surface without passing any by first (what `Ray::crossed_by`
    /// answered before it did).
    fn crosses_plainly(surfaces: &[Surface], beam: &Beam, pose: &Pose, far: f64) -> bool {
        let origin = pose.transform_point(beam.at);
        let heading = pose.theta + beam.heading_rad;
        let dir = Vector2::new(heading.cos(), heading.sin());
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        surfaces.iter().any(|s| {
            let u = s.b - s.a;
            let denom = cross(dir, u);
            let w = s.a - origin;
            let t = cross(w, u) / denom;
            let along = cross(w, dir) / denom;
            let len = u.norm();
            (0.0..=1.0).contains(&along)
                && t > 0.0
                && t <= far
                && len >= 1e-9
                && cross(dir, u / len).abs() >= GRAZING_RAD.sin()
        })
    }

    #[test]
    fn passing_far_surfaces_by_changes_no_answer() {
        let robot = RobotDescription::khepera_iii();
        let setup = BrainSetup {
            robot: &robot,
            start: Pose::default(),
            goal: [1.0, 0.0],
        };
        let monitor = FaultMonitor::new(&setup, 1.0 / 60.0);
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut unit = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut crossed, mut missed) = (0, 0);
        for _ in 0..400 {
            // Surfaces shorter than SURFACE_GAP_M round the robot, one at a time.
            let a = Vector2::new(unit() * 0.6 - 0.3, unit() * 0.6 - 0.3);
            let angle = unit() * std::f64::consts::TAU;
            let b = a + Vector2::new(angle.cos(), angle.sin()) * (unit() * SURFACE_GAP_M * 0.999);
            let surfaces = [Surface { a, b, step: 0 }];
            let pose = Pose::new(unit() * 0.02, unit() * 0.02, unit() * 6.0 - 3.0);
            for beam in &monitor.beams {
                for far in [0.02, 0.08, beam.range_m] {
                    let ray = Ray::of(beam, &pose, far);
                    let answer = surfaces.iter().any(|s| ray.crossed_by(s));
                    assert_eq!(answer, crosses_plainly(&surfaces, beam, &pose, far));
                    crossed += answer as usize;
                    missed += !answer as usize;
                }
            }
        }
        assert!(
            crossed > 10 && missed > 10,
            "{crossed} crossed, {missed} missed"
        );
    }

    /// A brain that drives straight ahead, reading everything each step.
    struct Ahead;
    impl Brain for Ahead {
        fn step(
            &mut self,
            robot: &mut BrainRobot<'_>,
            _dt_s: f64,
        ) -> Result<StepReport, BrainError> {
            let mut r = [0; 9];
            robot
                .read_proximity_sensors(&mut r)
                .map_err(BrainError::Hardware)?;
            robot.read_wheel_encoders().map_err(BrainError::Hardware)?;
            robot
                .set_wheel_drive_rates(5.0, 5.0)
                .map_err(BrainError::Hardware)?;
            Ok(StepReport {
                status: Status::Driving,
                command: None,
            })
        }
        fn state(&self) -> &'static str {
            "AHEAD"
        }
        fn states(&self) -> &'static [StateInfo] {
            &[]
        }
    }

    /// A fake robot driving towards a wall across its path, `wall_m` from
    /// its centre at the start along the wall's normal (`normal_rad` from
    /// the robot's heading): readings from the wall's distance along each
    /// beam; each step the wheels turn by `ticks_per_step` (or the
    /// left encoder stops, if told). `dead` sensors read 18; `noise` adds a
    /// deterministic wobble of about that many counts.
    struct Fake {
        robot: RobotDescription,
        x_m: f64,
        wall_m: f64,
        normal_rad: f64,
        ticks: [i64; 2],
        dead: Vec<usize>,
        left_encoder_stopped: bool,
        noise: f64,
        k: u64,
        rates: [f64; 2],
    }

    impl Fake {
        fn new(wall_m: f64) -> Self {
            Fake {
                robot: RobotDescription::khepera_iii(),
                x_m: 0.0,
                wall_m,
                normal_rad: 0.0,
                ticks: [0, 0],
                dead: Vec::new(),
                left_encoder_stopped: false,
                noise: 0.0,
                k: 0,
                rates: [0.0; 2],
            }
        }
    }

    impl ErrorType for Fake {
        type Error = core::convert::Infallible;
    }
    impl ProximitySensors for Fake {
        fn read_proximity_sensors(&mut self, r: &mut [u32]) -> Result<(), Self::Error> {
            let n = [self.normal_rad.cos(), self.normal_rad.sin()];
            for (i, (s, r)) in self.robot.sensors.iter().zip(r.iter_mut()).enumerate() {
                let cos = s.heading_rad.cos() * n[0] + s.heading_rad.sin() * n[1];
                let ahead = self.wall_m - (self.x_m + s.x_m) * n[0] - s.y_m * n[1];
                let d = (cos > 0.2).then(|| ahead / cos);
                let d = d.filter(|&d| d > 0.0 && d < s.response.max_range_m());
                self.k = self
                    .k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let wobble = ((self.k >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 3.4 * self.noise;
                let clean = s.response.reading(d) as f64;
                *r = if self.dead.contains(&i) {
                    18
                } else {
                    (clean + wobble).round().clamp(18.0, 3960.0) as u32
                };
            }
            Ok(())
        }
    }
    impl WheelEncoders for Fake {
        fn read_wheel_encoders(&mut self) -> Result<[i64; 2], Self::Error> {
            Ok(self.ticks)
        }
    }
    impl WheelDrive for Fake {
        fn set_wheel_drive_rates(&mut self, l: f64, r: f64) -> Result<(), Self::Error> {
            self.rates = [l, r];
            // 1 cm a step when driven: the robot and its counts move on.
            if l != 0.0 || r != 0.0 {
                self.x_m += 0.01;
                let per_cm = (0.01 / (2.0 * core::f64::consts::PI * self.robot.wheel_radius_m)
                    * self.robot.ticks_per_revolution as f64) as i64;
                if !self.left_encoder_stopped {
                    self.ticks[0] += per_cm;
                }
                self.ticks[1] += per_cm;
            }
            Ok(())
        }
    }

    /// Runs the monitored brain until it stops or `steps` pass; the step it
    /// stopped on and why.
    fn run(
        fake: Fake,
        steps: u32,
        kill_sensor_at: Option<(u32, usize)>,
    ) -> (Option<u32>, Option<Failure>, Fake) {
        let robot = RobotDescription::khepera_iii();
        let setup = BrainSetup {
            robot: &robot,
            start: Pose::default(),
            goal: [1.0, 0.0],
        };
        let mut brain = FaultMonitored::new(Ahead, FaultMonitor::new(&setup, 1.0 / 60.0));
        let mut hw = AnyRobot(fake);
        for step in 0..steps {
            if let Some((at, sensor)) = kill_sensor_at {
                if step == at {
                    hw.0.dead.push(sensor);
                }
            }
            let res = brain.step(&mut hw, 0.05);
            if let Err(e) = res {
                assert!(matches!(e, BrainError::Fault(_)));
                assert_eq!(hw.0.rates, [0.0, 0.0], "it stopped the wheels");
                return (Some(step), brain.monitor().failure(), hw.0);
            }
        }
        (None, brain.monitor().failure(), hw.0)
    }

    #[test]
    fn a_healthy_robot_driving_at_a_wall_is_not_flagged() {
        for noise in [0.0, 66.0] {
            let mut fake = Fake::new(0.35);
            fake.noise = noise;
            let (stopped, failure, _) = run(fake, 24, None);
            assert_eq!((stopped, failure), (None, None), "noise {noise}");
        }
    }

    #[test]
    fn a_sensor_that_dies_beside_a_wall_its_neighbour_traced_is_flagged_at_once() {
        for noise in [0.0, 66.0] {
            // A wall along the robot's left, 0.1 m from its centre line:
            // sensor 2 (42°) traces it ahead of where sensor 1 (75°) looks,
            // so sensor 1's beam crosses what sensor 2 saw a few steps before.
            let mut fake = Fake::new(0.1);
            fake.normal_rad = core::f64::consts::FRAC_PI_2;
            fake.noise = noise;
            let (stopped, failure, _) = run(fake, 40, Some((10, 1)));
            assert_eq!(
                failure,
                Some(Failure::SensorBlind { sensor: 1 }),
                "noise {noise}"
            );
            let step = stopped.unwrap();
            assert!(
                (10..=10 + CONFIRM_STEPS + 1).contains(&step),
                "noise {noise}: {step}"
            );
        }
    }

    #[test]
    fn a_sensor_dead_beside_a_wall_is_flagged_once_a_neighbour_sees_where_it_looked() {
        // A wall along the robot's left, 0.1 m from its centre line, and
        // sensor 2 (42°) dead from the start: its rays crossed the wall
        // ahead, where sensor 1 (75°) reads it a few steps later. No
        // surface seen crosses the dead beam where it looks now.
        let mut fake = Fake::new(0.1);
        fake.normal_rad = core::f64::consts::FRAC_PI_2;
        let (stopped, failure, _) = run(fake, 40, Some((0, 2)));
        assert_eq!(failure, Some(Failure::SensorBlind { sensor: 2 }));
        let step = stopped.unwrap();
        assert!(step <= 15, "{step}");
        // Alive, it is not flagged.
        let mut fake = Fake::new(0.1);
        fake.normal_rad = core::f64::consts::FRAC_PI_2;
        assert_eq!(run(fake, 40, None).1, None);
    }

    #[test]
    fn a_stuck_sensor_under_noise_is_flagged_a_dead_one_in_open_space_too() {
        // Open space: the wall out of range. Sensor 5 dies (reads 18).
        let mut fake = Fake::new(5.0);
        fake.noise = 66.0;
        let (stopped, failure, _) = run(fake, 200, Some((20, 5)));
        assert_eq!(failure, Some(Failure::SensorStuck { sensor: 5 }));
        // Its run of floor readings may have begun a few steps before it died.
        let step = stopped.unwrap();
        assert!(
            (20 + STUCK_AT_FLOOR_STEPS - 8..=20 + STUCK_AT_FLOOR_STEPS + 2).contains(&step),
            "{step}"
        );
        // Without noise, a sensor reading 18 in open space is no fault.
        let (stopped, failure, _) = run(Fake::new(5.0), 200, Some((20, 5)));
        assert_eq!((stopped, failure), (None, None));
    }

    #[test]
    fn an_encoder_that_stops_while_its_wheel_turns_is_flagged() {
        let mut fake = Fake::new(5.0);
        fake.left_encoder_stopped = true;
        let (stopped, failure, _) = run(fake, 20, None);
        assert_eq!(failure, Some(Failure::EncoderStopped { wheel: 0 }));
        assert!(stopped.unwrap() <= CONFIRM_STEPS + 1);
    }

    #[test]
    fn floor_runs_needed_grow_as_a_sensor_reads_its_floor_more_often() {
        assert_eq!(stuck::floor_run_needed(0.5), STUCK_AT_FLOOR_STEPS);
        assert!(stuck::floor_run_needed(0.1) > 200);
        assert_eq!(stuck::floor_run_needed(0.01), u32::MAX);
    }

    #[test]
    fn a_noisy_reading_where_the_response_is_flat_gives_a_spread_range() {
        let k4 = RobotDescription::khepera_iv();
        let ir = &k4.sensors[0].response;
        let at = |d: f64| ir.reading(Some(d));
        // Without noise a reading gives one range.
        assert_eq!(range_spread_m(ir, at(0.013), 0.0), 0.0);
        // 10 counts of noise: 1 cm either way in the first 3 cm (990 to
        // 1023), under a millimetre where the response falls steeply.
        assert!(range_spread_m(ir, at(0.013), 10.0) > 0.008);
        assert!(range_spread_m(ir, at(0.035), 10.0) < 0.001);
        assert!(range_spread_m(ir, at(0.035), 10.0) <= HIT_RANGE_SPREAD_M);
        assert!(range_spread_m(ir, at(0.013), 10.0) > HIT_RANGE_SPREAD_M);
    }
}
