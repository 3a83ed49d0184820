//! The controllers: each turns what the robot believes (its estimated pose,
//! the obstacle points its sensors suggest, its goal) into a heading vector
//! in the robot frame, and a heading into a command `(v, ω)`.
//!
//! A controller never sees the world or the robot. The
//! [`Supervisor`](crate::supervisor::Supervisor) computes every heading each
//! loop (the state machine compares them) and runs the active controller.

mod avoid_obstacles;
mod blended;
mod follow_wall;
mod go_to_angle;
mod go_to_goal;
mod pid;
mod speed_law;

pub use avoid_obstacles::AvoidObstacles;
pub use blended::Blended;
pub use follow_wall::{FollowWall, Side, WallEstimate};
pub use go_to_angle::GoToAngle;
pub use go_to_goal::GoToGoal;
pub use pid::Pid;

use nalgebra::Vector2;

/// A unicycle command: forward speed and turn rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Forward speed (m/s).
    pub v_m_s: f64,
    /// Turn rate (rad/s, counter-clockwise positive).
    pub omega_rad_s: f64,
}

impl Command {
    /// The command with both its speed and its turn rate times `s`: the
    /// same motion, `s` times as fast.
    pub fn scaled(self, s: f64) -> Command {
        Command {
            v_m_s: self.v_m_s * s,
            omega_rad_s: self.omega_rad_s * s,
        }
    }

    /// The largest fraction of the command (to 1/128, by seven halvings)
    /// whose [`Command::scaled`] `keeps` accepts, for a test that accepts
    /// standing still (0) and more readily the less of the command it is
    /// given; 0 when only standing still passes.
    pub fn largest_kept_fraction(self, keeps: impl Fn(Command) -> bool) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..7 {
            let mid = 0.5 * (lo + hi);
            if keeps(self.scaled(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// A heading tracker's gains: a PID on the heading angle, and the speed
/// law `v = v_max / (|ω| + 1)^speed_exponent`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerGains {
    /// Proportional gain (rad/s per rad).
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain.
    pub kd: f64,
    /// How strongly turning slows the robot down.
    pub speed_exponent: f64,
}

impl TrackerGains {
    /// A proportional tracker (kI = kD = 0, as in the reference).
    pub const fn proportional(kp: f64, speed_exponent: f64) -> Self {
        TrackerGains {
            kp,
            ki: 0.0,
            kd: 0.0,
            speed_exponent,
        }
    }
}

/// A heading-tracking controller: a PID on the angle of a heading vector,
/// with the forward speed falling as the turn rate grows:
/// `v = v_max / (|ω| + 1)^speed_exponent`.
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingTracker {
    /// The PID on the heading angle (rad → rad/s).
    pub pid: Pid,
    /// How strongly turning slows the robot down.
    pub speed_exponent: f64,
}

impl HeadingTracker {
    /// A tracker with proportional gain `kp` (kI = kD = 0, as the reference).
    pub fn proportional(kp: f64, speed_exponent: f64) -> Self {
        HeadingTracker {
            pid: Pid::new(kp, 0.0, 0.0),
            speed_exponent,
        }
    }

    /// A tracker with these gains.
    pub fn with_gains(gains: TrackerGains) -> Self {
        HeadingTracker {
            pid: Pid::new(gains.kp, gains.ki, gains.kd),
            speed_exponent: gains.speed_exponent,
        }
    }

    /// The command that steers towards `heading` (robot frame) at time `now_s`.
    pub fn execute(&mut self, heading: Vector2<f64>, now_s: f64, v_max_m_s: f64) -> Command {
        let theta_d = heading.y.atan2(heading.x);
        let omega = self.pid.update(theta_d, now_s);
        let v = v_max_m_s / speed_law::powf(omega.abs() + 1.0, self.speed_exponent);
        Command {
            v_m_s: v,
            omega_rad_s: omega,
        }
    }
}

/// What the sensors suggest, in the robot frame: one entry per sensor.
/// Filled in by the supervisor each loop; read by the controllers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Perception {
    /// Distance each sensor reports (m).
    pub distances_m: Vec<f64>,
    /// Whether each sensor sees something (distance inside its range).
    pub detections: Vec<bool>,
    /// The point each sensor's distance puts an obstacle at (robot frame, m).
    pub obstacle_points: Vec<Vector2<f64>>,
}

/// The unit vector along `v`. As in the reference, a zero vector gives NaN
/// components; the supervisor treats a non-finite command as a fault.
pub(crate) fn unit(v: Vector2<f64>) -> Vector2<f64> {
    let m = (v.x * v.x + v.y * v.y).sqrt();
    Vector2::new(v.x / m, v.y / m)
}
