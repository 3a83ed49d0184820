//! The supervisor: the classic robot brain. Each control loop, in the
//! order the article explains it, it reads the sensors and encoders
//! through the [HAL](crate::hal), updates its odometry, perceives (turns
//! the readings into obstacle points and every controller's heading), runs
//! the state machine to pick the active controller, runs that controller,
//! and sends its command to the wheels.
//!
//! It is generic over the HAL traits and knows nothing of the simulator:
//! the same code drives a simulated Khepera III and a real one.

mod config;
mod error;
mod odometry;
pub(crate) mod perceive;
mod state;

pub use config::SupervisorConfig;
pub use error::SupervisorError;
pub use odometry::Odometry;
pub use state::{next_state, Conditions, State};

use crate::controllers::{
    AvoidObstacles, Command, FollowWall, GoToGoal, HeadingTracker, Perception, Side, WallEstimate,
};
use crate::geometry::{cross, Pose};
use crate::hal::{Robot, RobotDescription};
use nalgebra::Vector2;

/// What one control loop did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopReport {
    /// The state after this loop.
    pub state: State,
    /// The command after the speed limits (zero at the goal).
    pub command: Command,
    /// The wheel drive rates sent `[left, right]` (rad/s), or `None` when
    /// the goal was reached and nothing was sent.
    pub wheel_rates_rad_s: Option<[f64; 2]>,
}

/// Every controller's heading this loop (robot frame), as the state machine compares them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Headings {
    /// Towards the goal.
    pub go_to_goal: Vector2<f64>,
    /// Away from obstacles.
    pub avoid_obstacles: Vector2<f64>,
    /// Sliding left along a wall on the right.
    pub follow_left: WallEstimate,
    /// Sliding right along a wall on the left.
    pub follow_right: WallEstimate,
}

/// The classic supervisor of the reference simulator: go-to-goal,
/// avoid-obstacles and follow-wall (both sides) under a state machine.
#[derive(Debug, Clone)]
pub struct Supervisor {
    config: SupervisorConfig,
    sensors: perceive::Decoders,
    v_max: f64,
    omega_max: f64,
    wheel_radius_m: f64,
    wheel_base_m: f64,
    goal: Vector2<f64>,
    odometry: Odometry,
    state: State,
    best_distance_m: f64,
    since_progress: SinceProgress,
    time_s: f64,
    readings: Vec<u32>,
    perception: Perception,
    headings: Headings,
    go_to_goal: GoToGoal,
    avoid_obstacles: AvoidObstacles,
    follow_wall: FollowWall,
}

impl Supervisor {
    /// A supervisor for `robot` that believes it starts at `start` and
    /// heads for `goal` (world frame, m), with the reference's settings.
    pub fn new(robot: &RobotDescription, start: Pose, goal: [f64; 2]) -> Self {
        Self::with_config(robot, start, goal, SupervisorConfig::for_robot(robot))
    }

    /// As [`Supervisor::new`], with other thresholds or sensor roles.
    pub fn with_config(
        robot: &RobotDescription,
        start: Pose,
        goal: [f64; 2],
        config: SupervisorConfig,
    ) -> Self {
        let n = robot.sensors.len();
        let idle_wall = WallEstimate {
            heading: Vector2::zeros(),
            points: [Vector2::zeros(); 2],
            along: Vector2::zeros(),
            to_wall: Vector2::zeros(),
            perpendicular: Vector2::zeros(),
        };
        Supervisor {
            sensors: perceive::decoders(&robot.sensors),
            v_max: robot.max_speed_m_s * config.speed_fraction,
            omega_max: robot.max_turn_rate_rad_s * config.turn_rate_fraction,
            wheel_radius_m: robot.wheel_radius_m,
            wheel_base_m: robot.wheel_base_m,
            goal: Vector2::from(goal),
            odometry: Odometry::new(
                start,
                robot.wheel_radius_m,
                robot.wheel_base_m,
                robot.ticks_per_revolution,
            ),
            state: State::GoToGoal,
            best_distance_m: f64::INFINITY,
            since_progress: SinceProgress::default(),
            time_s: 0.0,
            readings: vec![0; n],
            perception: Perception {
                distances_m: vec![0.0; n],
                detections: vec![false; n],
                obstacle_points: vec![Vector2::zeros(); n],
            },
            headings: Headings {
                go_to_goal: Vector2::zeros(),
                avoid_obstacles: Vector2::zeros(),
                follow_left: idle_wall,
                follow_right: idle_wall,
            },
            go_to_goal: GoToGoal {
                tracker: HeadingTracker::with_gains(config.go_to_goal),
            },
            avoid_obstacles: AvoidObstacles::with_settings(
                &robot.sensors,
                HeadingTracker::with_gains(config.avoid_obstacles),
                config.avoid_sensor_slope,
            ),
            follow_wall: FollowWall {
                tracker: HeadingTracker::with_gains(config.follow_wall),
                follow_distance_m: config.follow_distance_m,
                lost_wall_behind_m: config.lost_wall_behind_m,
            },
            config,
        }
    }

    /// Runs one control loop of `dt_s` seconds on `robot`.
    ///
    /// At the goal nothing is sent to the wheels (and nothing is sent on
    /// later loops). On a hardware error or a non-finite command the
    /// supervisor commands the wheels to stop and returns the error; it
    /// does not drive on garbage.
    ///
    /// # Errors
    /// [`SupervisorError`], as above.
    pub fn control_loop<R: Robot>(
        &mut self,
        robot: &mut R,
        dt_s: f64,
    ) -> Result<LoopReport, SupervisorError<R::Error>> {
        if self.state == State::AtGoal {
            return Ok(self.idle_report());
        }
        self.time_s += dt_s;
        // 1. Read the sensors and encoders, 2. update the odometry, 3. perceive.
        if let Err(e) = self.sense(robot) {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(e);
        }
        // 4. The state machine picks the active controller.
        self.update_state();
        if self.state == State::AtGoal {
            return Ok(self.idle_report());
        }
        // 5. The active controller turns its heading into a command.
        let (now, v_max, h) = (self.time_s, self.v_max, self.headings);
        let raw = match self.state {
            State::GoToGoal => self.go_to_goal.execute(h.go_to_goal, now, v_max),
            State::AvoidObstacles => self.avoid_obstacles.execute(h.avoid_obstacles, now, v_max),
            State::SlideLeft => self.follow_wall.execute(h.follow_left.heading, now, v_max),
            State::SlideRight => self.follow_wall.execute(h.follow_right.heading, now, v_max),
            State::AtGoal => Command::default(),
        };
        if !(raw.v_m_s.is_finite() && raw.omega_rad_s.is_finite()) {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(SupervisorError::NonFiniteCommand(raw));
        }
        // 6. Within the limits, to the wheels.
        let v_limit = self.speed_limit_m_s();
        let command = Command {
            v_m_s: raw.v_m_s.clamp(-v_limit, v_limit),
            omega_rad_s: raw.omega_rad_s.clamp(-self.omega_max, self.omega_max),
        };
        let rates = self.unicycle_to_differential(command);
        if let Err(e) = robot.set_wheel_drive_rates(rates[0], rates[1]) {
            // The command may or may not have reached the motors: ask for a stop.
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(SupervisorError::Hardware(e));
        }
        Ok(LoopReport {
            state: self.state,
            command,
            wheel_rates_rad_s: Some(rates),
        })
    }

    fn idle_report(&self) -> LoopReport {
        LoopReport {
            state: self.state,
            command: Command::default(),
            wheel_rates_rad_s: None,
        }
    }

    /// Reads the sensors and encoders, updates the odometry, and perceives:
    /// the sensor distances, detections and obstacle points, then every
    /// controller's heading (the state machine compares them).
    ///
    /// The odometry takes in the encoders' ticks even on a loop that
    /// fails on an impossible reading: the robot moved all the same.
    fn sense<R: Robot>(&mut self, robot: &mut R) -> Result<(), SupervisorError<R::Error>> {
        robot
            .read_proximity_sensors(&mut self.readings)
            .map_err(SupervisorError::Hardware)?;
        let ticks = robot
            .read_wheel_encoders()
            .map_err(SupervisorError::Hardware)?;
        let before = self.odometry.pose.position();
        self.odometry.update(ticks);
        if matches!(self.state, State::SlideLeft | State::SlideRight) {
            self.since_progress.slid_m += (self.odometry.pose.position() - before).norm();
        }
        perceive::perceive(&self.sensors, &self.readings, &mut self.perception).map_err(|e| {
            SupervisorError::ImplausibleReading {
                sensor: e.sensor,
                reading: e.reading,
            }
        })?;
        let rotation = self.odometry.rotation();
        self.headings = Headings {
            go_to_goal: GoToGoal::heading_rotated(&self.odometry.pose, self.goal, rotation),
            avoid_obstacles: self.avoid_obstacles.heading(&self.perception),
            follow_left: self.follow_wall.estimate(
                Side::Left,
                &self.config.slide_left_sensors,
                &self.perception,
            ),
            follow_right: self.follow_wall.estimate(
                Side::Right,
                &self.config.slide_right_sensors,
                &self.perception,
            ),
        };
        Ok(())
    }

    /// The conditions the state machine sees this loop.
    pub fn conditions(&self) -> Conditions {
        let h = &self.headings;
        let mut c = self.cheap_conditions();
        c.slide_left = slides_towards_goal(h.go_to_goal, h.avoid_obstacles, h.follow_left.heading);
        c.slide_right =
            slides_towards_goal(h.go_to_goal, h.avoid_obstacles, h.follow_right.heading);
        c.left_nearer_goal = left_nearer_goal(h);
        c
    }

    /// Everything but the conditions that compare headings (the two
    /// slides and which of them heads nearer the goal).
    fn cheap_conditions(&self) -> Conditions {
        let c = &self.config;
        let distance = self.distance_to_goal_m();
        // The nearest forward distance decides both: "some distance is
        // below the limit" is "the least is".
        let nearest = self.nearest_forward_m();
        Conditions {
            at_goal: distance < c.goal_radius_m,
            danger: nearest < c.danger_distance_m,
            at_obstacle: nearest < c.obstacle_distance_m,
            progress_made: distance < self.best_distance_m - c.progress_epsilon_m,
            slide_left: false,
            slide_right: false,
            slid_too_far: reached(self.since_progress.slid_m, c.leave_slide_after_m),
            backed_off_too_often: reached(
                f64::from(self.since_progress.back_offs),
                c.wedge_back_offs,
            ),
            left_nearer_goal: false,
        }
    }

    /// The least distance a forward sensor sees this loop (m; infinite
    /// without forward sensors). A NaN distance compares false, so it is
    /// skipped, as it is by "some distance is below".
    fn nearest_forward_m(&self) -> f64 {
        let distances = &self.perception.distances_m;
        let mut nearest = f64::INFINITY;
        for &i in &self.config.forward_sensors {
            if let Some(&d) = distances.get(i) {
                nearest = if d < nearest { d } else { nearest };
            }
        }
        nearest
    }

    /// The forward speed limit this loop: the top speed, or with the
    /// speed cap on (not in the reference), that scaled down in
    /// proportion to the nearest forward distance within the cap's reach.
    fn speed_limit_m_s(&self) -> f64 {
        let reach = self.config.slow_within_m;
        if reach > 0.0 {
            let nearest = self.nearest_forward_m();
            if nearest < reach {
                return self.v_max * (nearest / reach).max(0.0);
            }
        }
        self.v_max
    }

    fn update_state(&mut self) {
        let mut c = self.cheap_conditions();
        // The transition table reads the slide conditions only here.
        let slides_matter = !c.at_goal
            && !c.danger
            && match self.state {
                State::GoToGoal => c.at_obstacle,
                State::AvoidObstacles => true,
                State::SlideLeft | State::SlideRight => c.progress_made || c.slid_too_far,
                State::AtGoal => false,
            };
        if slides_matter {
            // A slide is left only for want of its own side's slide.
            let (left, right) = match self.state {
                State::SlideLeft => (true, false),
                State::SlideRight => (false, true),
                _ => (true, true),
            };
            let h = &self.headings;
            c.slide_left =
                left && slides_towards_goal(h.go_to_goal, h.avoid_obstacles, h.follow_left.heading);
            c.slide_right = right
                && slides_towards_goal(h.go_to_goal, h.avoid_obstacles, h.follow_right.heading);
        }
        // The wedge escape's side is read only here.
        if c.backed_off_too_often && self.state == State::AvoidObstacles {
            c.left_nearer_goal = left_nearer_goal(&self.headings);
        }
        if c.progress_made {
            self.since_progress = SinceProgress::default();
        }
        let next = next_state(self.state, &c);
        self.set_state(next);
    }

    /// The one place the state changes.
    fn set_state(&mut self, next: State) {
        if next == self.state {
            return;
        }
        if matches!(next, State::SlideLeft | State::SlideRight) {
            self.best_distance_m = self.best_distance_m.min(self.distance_to_goal_m());
        }
        if next == State::AvoidObstacles {
            self.since_progress.back_offs = self.since_progress.back_offs.saturating_add(1);
        }
        self.state = next;
    }

    fn unicycle_to_differential(&self, c: Command) -> [f64; 2] {
        let (r, l) = (self.wheel_radius_m, self.wheel_base_m);
        [
            ((2.0 * c.v_m_s) - (c.omega_rad_s * l)) / (2.0 * r),
            ((2.0 * c.v_m_s) + (c.omega_rad_s * l)) / (2.0 * r),
        ]
    }

    /// Distance from the estimated position to the goal (m).
    pub fn distance_to_goal_m(&self) -> f64 {
        (self.odometry.pose.position() - self.goal).norm()
    }

    /// Its settings.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The odometry's pose estimate (world frame).
    pub fn estimated_pose(&self) -> Pose {
        self.odometry.pose
    }

    /// The goal (world frame, m).
    pub fn goal(&self) -> Vector2<f64> {
        self.goal
    }

    /// This loop's sensor distances, detections and obstacle points.
    pub fn perception(&self) -> &Perception {
        &self.perception
    }

    /// This loop's raw sensor readings.
    pub fn readings(&self) -> &[u32] {
        &self.readings
    }

    /// Every controller's heading this loop.
    pub fn headings(&self) -> Headings {
        self.headings
    }

    /// Time since the supervisor started (s), advanced by each loop's `dt`.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
}

/// What the two escapes count (neither is in the reference), since the
/// robot last made progress: how far it has slid along walls, and how
/// often it has backed off.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct SinceProgress {
    /// Distance slid (m, by the odometry).
    slid_m: f64,
    /// Entries to avoid-obstacles.
    back_offs: u32,
}

/// Whether `count` has reached a `limit` that is on (0 = off).
fn reached(count: f64, limit: f64) -> bool {
    limit > 0.0 && count >= limit
}

/// Whether sliding left heads nearer the goal's direction than sliding
/// right (the smaller angle between the follow-wall and go-to-goal
/// headings; a tie, or a zero heading, picks left only if it is no worse).
fn left_nearer_goal(h: &Headings) -> bool {
    let towards_goal = |fw: Vector2<f64>| fw.normalize().dot(&h.go_to_goal.normalize());
    towards_goal(h.follow_left.heading) >= towards_goal(h.follow_right.heading)
}

/// The reference's slide test: sliding along `fw` keeps between the
/// avoidance and goal directions when all three cross products agree in sign.
fn slides_towards_goal(gtg: Vector2<f64>, ao: Vector2<f64>, fw: Vector2<f64>) -> bool {
    let ao_gtg = cross(ao, gtg);
    let ao_fw = cross(ao, fw);
    let fw_gtg = cross(fw, gtg);
    (ao_gtg > 0.0 && ao_fw > 0.0 && fw_gtg > 0.0)
        || (ao_gtg <= 0.0 && ao_fw <= 0.0 && fw_gtg <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A robot whose sensors read `reading` and whose wheels have both
    /// turned a whole revolution since the start.
    struct Stuck {
        reading: u32,
        ticks: [i64; 2],
        drive: Option<[f64; 2]>,
    }
    impl crate::hal::ErrorType for Stuck {
        type Error = core::convert::Infallible;
    }
    impl crate::hal::ProximitySensors for Stuck {
        fn read_proximity_sensors(&mut self, r: &mut [u32]) -> Result<(), Self::Error> {
            r.fill(self.reading);
            Ok(())
        }
    }
    impl crate::hal::WheelEncoders for Stuck {
        fn read_wheel_encoders(&mut self) -> Result<[i64; 2], Self::Error> {
            Ok(self.ticks)
        }
    }
    impl crate::hal::WheelDrive for Stuck {
        fn set_wheel_drive_rates(&mut self, l: f64, r: f64) -> Result<(), Self::Error> {
            self.drive = Some([l, r]);
            Ok(())
        }
    }

    /// One revolution of both wheels: a wheel's circumference straight on.
    fn assert_moved_one_revolution(supervisor: &Supervisor) {
        let moved = supervisor.estimated_pose().x;
        assert!(
            (moved - 2.0 * core::f64::consts::PI * 0.021).abs() < 1e-12,
            "{moved}"
        );
    }

    #[test]
    fn an_impossible_reading_stops_the_wheels_but_the_odometry_still_counts_the_ticks() {
        let spec = RobotDescription::khepera_iii();
        let mut supervisor = Supervisor::new(&spec, Pose::default(), [1.0, 0.0]);
        let mut robot = Stuck {
            reading: 5,
            ticks: [2765, 2765],
            drive: None,
        };
        let err = supervisor.control_loop(&mut robot, 0.05).unwrap_err();
        assert_eq!(
            err,
            SupervisorError::ImplausibleReading {
                sensor: 0,
                reading: 5
            }
        );
        assert_eq!(robot.drive, Some([0.0, 0.0]));
        assert_moved_one_revolution(&supervisor);
    }

    #[test]
    fn away_from_go_to_goal_too_an_impossible_reading_leaves_the_ticks_counted() {
        // There the sensors are decoded before the odometry runs.
        let spec = RobotDescription::khepera_iii();
        let mut supervisor = Supervisor::new(&spec, Pose::default(), [1.0, 0.0]);
        let mut robot = Stuck {
            reading: 3960,
            ticks: [0, 0],
            drive: None,
        };
        let report = supervisor.control_loop(&mut robot, 0.05).unwrap();
        assert_eq!(report.state, State::AvoidObstacles);
        (robot.reading, robot.ticks) = (5, [2765, 2765]);
        assert!(matches!(
            supervisor.control_loop(&mut robot, 0.05),
            Err(SupervisorError::ImplausibleReading { reading: 5, .. })
        ));
        assert_eq!(robot.drive, Some([0.0, 0.0]));
        assert_moved_one_revolution(&supervisor);
    }

    /// A supervisor whose escapes are set as given, and a robot that sees nothing.
    fn with_escapes(leave_slide_after_m: f64, wedge_back_offs: f64) -> (Supervisor, Stuck) {
        let spec = RobotDescription::khepera_iii();
        let mut config = SupervisorConfig::for_robot(&spec);
        config.leave_slide_after_m = leave_slide_after_m;
        config.wedge_back_offs = wedge_back_offs;
        // The goal behind the start: driving on makes no progress.
        let supervisor = Supervisor::with_config(&spec, Pose::default(), [-5.0, 0.0], config);
        let robot = Stuck {
            reading: 18,
            ticks: [0, 0],
            drive: None,
        };
        (supervisor, robot)
    }

    #[test]
    fn the_loop_breaker_counts_only_what_is_slid_since_progress() {
        let (mut supervisor, mut robot) = with_escapes(0.1, 0.0);
        supervisor.best_distance_m = 5.0;
        // Straight on, not sliding: nothing counted.
        robot.ticks = [2765, 2765];
        supervisor.sense(&mut robot).unwrap();
        assert_eq!(supervisor.since_progress.slid_m, 0.0);
        assert!(!supervisor.cheap_conditions().slid_too_far);
        // Sliding: one more revolution (0.132 m) counts, past the limit.
        supervisor.state = State::SlideLeft;
        robot.ticks = [2 * 2765, 2 * 2765];
        supervisor.sense(&mut robot).unwrap();
        let slid = supervisor.since_progress.slid_m;
        assert!(
            (slid - 2.0 * core::f64::consts::PI * 0.021).abs() < 1e-12,
            "{slid}"
        );
        assert!(supervisor.cheap_conditions().slid_too_far);
        // Off, the same slide never trips it.
        supervisor.config.leave_slide_after_m = 0.0;
        assert!(!supervisor.cheap_conditions().slid_too_far);
        // Progress starts the count again.
        supervisor.config.leave_slide_after_m = 0.1;
        supervisor.best_distance_m = 10.0;
        supervisor.update_state();
        assert_eq!(supervisor.since_progress, SinceProgress::default());
    }

    #[test]
    fn the_wedge_escape_counts_back_offs_until_progress() {
        let (mut supervisor, mut robot) = with_escapes(0.0, 2.0);
        supervisor.best_distance_m = 5.0;
        supervisor.sense(&mut robot).unwrap();
        for back_offs in 1..=2 {
            supervisor.set_state(State::AvoidObstacles);
            assert_eq!(supervisor.since_progress.back_offs, back_offs);
            supervisor.set_state(State::GoToGoal);
        }
        assert!(supervisor.cheap_conditions().backed_off_too_often);
        // Off, the same count never trips it.
        supervisor.config.wedge_back_offs = 0.0;
        assert!(!supervisor.cheap_conditions().backed_off_too_often);
        // Progress starts the count again.
        supervisor.best_distance_m = 10.0;
        supervisor.update_state();
        assert_eq!(supervisor.since_progress.back_offs, 0);
    }

    #[test]
    fn the_speed_cap_slows_in_proportion_to_the_nearest_forward_distance() {
        let (mut supervisor, mut robot) = with_escapes(0.0, 0.0);
        let v_max = supervisor.v_max;
        // Nothing near: full speed, cap on or off.
        supervisor.config.slow_within_m = 0.1;
        supervisor.sense(&mut robot).unwrap();
        assert!(supervisor.nearest_forward_m() >= 0.1);
        assert_eq!(supervisor.speed_limit_m_s(), v_max);
        // Something near ahead (the nearest reading there is).
        robot.reading = 3960;
        supervisor.sense(&mut robot).unwrap();
        let nearest = supervisor.nearest_forward_m();
        assert!(nearest < 0.1, "{nearest}");
        let capped = v_max * nearest / 0.1;
        assert_eq!(supervisor.speed_limit_m_s(), capped);
        let report = supervisor.control_loop(&mut robot, 0.05).unwrap();
        assert!(report.command.v_m_s.abs() <= capped, "{:?}", report.command);
        // Off (the reference): the top speed, however near.
        supervisor.config.slow_within_m = 0.0;
        assert_eq!(supervisor.speed_limit_m_s(), v_max);
    }
}
