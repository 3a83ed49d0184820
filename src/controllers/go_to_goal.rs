//! Go-to-goal: head straight for the goal.

use super::{Command, HeadingTracker};
use crate::geometry::Pose;
use nalgebra::Vector2;

/// Steers towards the goal: heading = the goal in the robot frame; kP 5,
/// `v = v_max/(|ω|+1)^0.5`.
#[derive(Debug, Clone, PartialEq)]
pub struct GoToGoal {
    /// The heading PID and speed law.
    pub tracker: HeadingTracker,
}

impl Default for GoToGoal {
    fn default() -> Self {
        GoToGoal {
            tracker: HeadingTracker::proportional(5.0, 0.5),
        }
    }
}

impl GoToGoal {
    /// The goal (world frame) seen from the estimated pose (robot frame).
    pub fn heading(estimated: &Pose, goal: Vector2<f64>) -> Vector2<f64> {
        Self::heading_and_rotation(estimated, goal).0
    }

    /// [`GoToGoal::heading`], and the `(sin θ, cos θ)` of the estimated
    /// heading it worked out on the way (for the next odometry update).
    pub fn heading_and_rotation(
        estimated: &Pose,
        goal: Vector2<f64>,
    ) -> (Vector2<f64>, (f64, f64)) {
        // `estimated.inverse().transform_point(goal)`, with the inverse
        // rotation's sine and cosine worked out once instead of twice
        // (the same arithmetic, so the same bits).
        let theta = -estimated.theta;
        let (s, c) = (theta.sin(), theta.cos());
        let rotate = |v: Vector2<f64>| Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y);
        // sin is odd and cos even, exactly: sin(-θ) = -sin θ, cos(-θ) = cos θ.
        (
            rotate(goal) + rotate(Vector2::new(-estimated.x, -estimated.y)),
            (-s, c),
        )
    }

    /// The command for a heading from [`GoToGoal::heading`].
    pub fn execute(&mut self, heading: Vector2<f64>, now_s: f64, v_max_m_s: f64) -> Command {
        self.tracker.execute(heading, now_s, v_max_m_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goal_ahead_means_straight_on_at_full_speed() {
        let h = GoToGoal::heading(
            &Pose::new(1.0, 1.0, core::f64::consts::FRAC_PI_2),
            Vector2::new(1.0, 3.0),
        );
        assert!((h - Vector2::new(2.0, 0.0)).norm() < 1e-12);
        let c = GoToGoal::default().execute(h, 0.05, 0.3);
        assert!(c.omega_rad_s.abs() < 1e-12);
        assert!((c.v_m_s - 0.3).abs() < 1e-12);
    }
}
