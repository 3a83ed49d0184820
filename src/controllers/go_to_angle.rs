//! Go-to-angle: turn to face a world-frame heading (in the reference, but unused by its supervisor).

use super::Command;
use crate::geometry::{normalize_angle, Pose};

/// Turns towards `target_rad`: `ω = kP·normalize(target - θ)`, `v = 1`
/// (the supervisor's speed clamp applies), kP 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoToAngle {
    /// The heading to face (rad, world frame).
    pub target_rad: f64,
    /// Proportional gain.
    pub kp: f64,
}

impl GoToAngle {
    /// Face `target_rad` with the reference's gain.
    pub fn new(target_rad: f64) -> Self {
        GoToAngle {
            target_rad,
            kp: 5.0,
        }
    }

    /// The command from the estimated pose.
    pub fn execute(&self, estimated: &Pose) -> Command {
        Command {
            v_m_s: 1.0,
            omega_rad_s: self.kp * normalize_angle(self.target_rad - estimated.theta),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_the_short_way_round() {
        let c = GoToAngle::new(3.0).execute(&Pose::new(0.0, 0.0, -3.0));
        assert!(c.omega_rad_s < 0.0);
    }
}
