//! Driving to the next waypoint: a heading tracker that turns on the spot
//! when the waypoint lies well off the nose, and otherwise drives on with
//! a speed that falls smoothly to zero as the heading error grows to that
//! limit (from `follow.full_speed_rad` on, full below it); it never
//! passes a waypoint where the route turns sharply (or ends) within one
//! step.
//!
//! Turning on the spot at sharp corners keeps the robot on the taut
//! route, whose inside corners are where the obstacles are; an arc would
//! cut them.

use crate::controllers::Command;
use crate::geometry::{normalize_angle, Pose};
use crate::hal::RobotDescription;
use nalgebra::Vector2;

/// The follower's gains and the robot's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Follower {
    /// Turn rate per radian of heading error (1/s).
    pub kp: f64,
    /// Heading errors beyond this turn on the spot (rad).
    pub turn_in_place_rad: f64,
    /// Heading errors below this drive at full speed (rad).
    pub full_speed_rad: f64,
    /// Top forward speed (m/s).
    pub v_max: f64,
    /// Top turn rate (rad/s).
    pub omega_max: f64,
    wheel_radius_m: f64,
    wheel_base_m: f64,
    max_wheel_rate_rad_s: f64,
}

/// What the follower decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Steering {
    /// The command, within every limit.
    pub command: Command,
    /// Whether it turns on the spot.
    pub turning: bool,
    /// The direction to the waypoint (robot frame, unit length or zero).
    pub heading: Vector2<f64>,
}

impl Follower {
    /// A follower for `robot` with these gains and speed limits.
    pub fn new(
        robot: &RobotDescription,
        kp: f64,
        turn_in_place_rad: f64,
        full_speed_rad: f64,
        v_max: f64,
        omega_max: f64,
    ) -> Self {
        Follower {
            kp,
            turn_in_place_rad,
            full_speed_rad: full_speed_rad.min(turn_in_place_rad),
            v_max,
            omega_max,
            wheel_radius_m: robot.wheel_radius_m,
            wheel_base_m: robot.wheel_base_m,
            max_wheel_rate_rad_s: robot.max_wheel_rate_rad_s,
        }
    }

    /// The command that takes the robot at `pose` towards `target`
    /// (odometry frame); with `stop_there`, never farther than `target`
    /// within a step of `dt_s`; `careful` (in a tight passage): at most
    /// that speed (m/s), and lined up to within a quarter of the usual
    /// heading error before driving on (and slowing from zero error on,
    /// whatever `full_speed_rad`).
    pub fn steer(
        &self,
        pose: &Pose,
        target: Vector2<f64>,
        stop_there: bool,
        dt_s: f64,
        careful: Option<f64>,
    ) -> Steering {
        let to = target - pose.position();
        let distance = to.norm();
        // (A NaN distance stops too.)
        if distance.is_nan() || distance <= 1e-4 {
            return Steering {
                command: Command::default(),
                turning: false,
                heading: Vector2::zeros(),
            };
        }
        let error = normalize_angle(to.y.atan2(to.x) - pose.theta);
        let heading = Vector2::new(error.cos(), error.sin());
        let omega = (self.kp * error).clamp(-self.omega_max, self.omega_max);
        let (v_max, limit, full) = match careful {
            Some(v) => (v.min(self.v_max), self.turn_in_place_rad / 4.0, 0.0),
            None => (self.v_max, self.turn_in_place_rad, self.full_speed_rad),
        };
        let turning = error.abs() >= limit;
        let mut v = if turning {
            0.0
        } else {
            // 0 up to `full`, 1 at `limit`.
            let falloff = ((error.abs() - full) / (limit - full)).max(0.0);
            v_max * (falloff * core::f64::consts::FRAC_PI_2).cos()
        };
        if stop_there {
            v = v.min(distance / dt_s);
        }
        // Keep the faster wheel within the motors' limit by driving slower,
        // not by turning less.
        let wheel_limited =
            self.max_wheel_rate_rad_s * self.wheel_radius_m - omega.abs() * self.wheel_base_m / 2.0;
        v = v.min(wheel_limited.max(0.0)).max(0.0);
        Steering {
            command: Command {
                v_m_s: v,
                omega_rad_s: omega,
            },
            turning,
            heading,
        }
    }

    /// The wheel rates `[left, right]` (rad/s) for a command.
    pub fn wheel_rates(&self, c: Command) -> [f64; 2] {
        let (r, l) = (self.wheel_radius_m, self.wheel_base_m);
        [
            (2.0 * c.v_m_s - c.omega_rad_s * l) / (2.0 * r),
            (2.0 * c.v_m_s + c.omega_rad_s * l) / (2.0 * r),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn follower() -> Follower {
        let robot = RobotDescription::khepera_iii();
        Follower::new(&robot, 4.0, 0.6, 0.0, 0.3, 2.0)
    }

    #[test]
    fn a_waypoint_ahead_is_driven_to_at_full_speed() {
        let s = follower().steer(&Pose::default(), Vector2::new(1.0, 0.0), false, 0.05, None);
        assert!(!s.turning);
        assert!((s.command.v_m_s - 0.3).abs() < 1e-12 && s.command.omega_rad_s == 0.0);
    }

    #[test]
    fn a_waypoint_behind_turns_on_the_spot_the_short_way() {
        let s = follower().steer(&Pose::default(), Vector2::new(-1.0, 0.1), false, 0.05, None);
        assert!(s.turning);
        assert_eq!(s.command.v_m_s, 0.0);
        assert_eq!(s.command.omega_rad_s, 2.0);
    }

    #[test]
    fn the_speed_falls_with_the_heading_error_and_near_a_stop() {
        let f = follower();
        let small = f.steer(&Pose::default(), Vector2::new(1.0, 0.1), false, 0.05, None);
        let large = f.steer(&Pose::default(), Vector2::new(1.0, 0.5), false, 0.05, None);
        assert!(0.0 < large.command.v_m_s && large.command.v_m_s < small.command.v_m_s);
        let stop = f.steer(&Pose::default(), Vector2::new(0.005, 0.0), true, 0.05, None);
        let careful = f.steer(
            &Pose::default(),
            Vector2::new(1.0, 0.2),
            false,
            0.05,
            Some(0.1),
        );
        assert!(careful.turning, "lined up first in a tight passage");
        assert!(
            (stop.command.v_m_s - 0.1).abs() < 1e-12,
            "0.005 m in 0.05 s"
        );
    }

    #[test]
    fn below_the_full_speed_error_the_speed_is_full_and_falls_beyond_it() {
        let robot = RobotDescription::khepera_iii();
        let f = Follower::new(&robot, 4.0, 0.6, 0.3, 0.1, 2.0);
        let speed = |y: f64| {
            f.steer(&Pose::default(), Vector2::new(1.0, y), false, 0.05, None)
                .command
                .v_m_s
        };
        // atan(0.2) = 0.197 rad, atan(0.5) = 0.46 rad.
        assert!((speed(0.2) - 0.1).abs() < 1e-12, "{}", speed(0.2));
        assert!(0.0 < speed(0.5) && speed(0.5) < 0.1 - 1e-3);
        let careful = f.steer(
            &Pose::default(),
            Vector2::new(1.0, 0.1),
            false,
            0.05,
            Some(0.05),
        );
        assert!(careful.command.v_m_s < 0.05 - 1e-3, "a squeeze still slows");
    }

    #[test]
    fn the_faster_wheel_stays_within_the_motor_limit() {
        let robot = RobotDescription::khepera_iii();
        let f = Follower::new(
            &robot,
            4.0,
            0.6,
            0.0,
            robot.max_speed_m_s,
            robot.max_turn_rate_rad_s,
        );
        let s = f.steer(&Pose::default(), Vector2::new(1.0, 0.3), false, 0.05, None);
        let [l, r] = f.wheel_rates(s.command);
        assert!(l.max(r) <= robot.max_wheel_rate_rad_s + 1e-9, "{l} {r}");
    }
}
