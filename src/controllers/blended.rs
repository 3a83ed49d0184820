//! Blended go-to-goal and avoid-obstacles (in the reference, but unused by its supervisor).

use super::avoid_obstacles::weighted_sum;
use super::{unit, Command, GoToGoal, HeadingTracker, Perception};
use crate::geometry::Pose;
use crate::hal::SensorPlacement;
use nalgebra::Vector2;

/// Steers along `0.1·unit(go-to-goal) + 0.9·unit(avoid)`, where the
/// avoidance sum weights front sensors more (`1 - 0.4·|heading|/π`); kP 10,
/// `v = v_max/(|ω|+1)^1.5`.
#[derive(Debug, Clone, PartialEq)]
pub struct Blended {
    /// The heading PID and speed law.
    pub tracker: HeadingTracker,
    /// Weight of the go-to-goal direction; avoidance gets `1 - alpha`.
    pub alpha: f64,
    gains: Vec<f64>,
}

impl Blended {
    /// The controller for a robot with these sensors.
    pub fn new(sensors: &[SensorPlacement]) -> Self {
        Blended {
            tracker: HeadingTracker::proportional(10.0, 1.5),
            alpha: 0.1,
            gains: sensors
                .iter()
                .map(|s| 1.0 - (0.4 * s.heading_rad.abs()) / core::f64::consts::PI)
                .collect(),
        }
    }

    /// The blended heading (robot frame).
    pub fn heading(
        &self,
        estimated: &Pose,
        goal: Vector2<f64>,
        perception: &Perception,
    ) -> Vector2<f64> {
        let gtg = unit(GoToGoal::heading(estimated, goal));
        let ao = unit(weighted_sum(&perception.obstacle_points, &self.gains));
        gtg * self.alpha + ao * (1.0 - self.alpha)
    }

    /// The command for a heading from [`Blended::heading`].
    pub fn execute(&mut self, heading: Vector2<f64>, now_s: f64, v_max_m_s: f64) -> Command {
        self.tracker.execute(heading, now_s, v_max_m_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    #[test]
    fn in_open_space_the_blend_leans_towards_the_goal() {
        let robot = RobotDescription::khepera_iii();
        let b = Blended::new(&robot.sensors);
        let perception = Perception {
            obstacle_points: robot
                .sensors
                .iter()
                .map(|s| {
                    Vector2::new(s.x_m, s.y_m)
                        + Vector2::new(s.heading_rad.cos(), s.heading_rad.sin()) * 0.2
                })
                .collect(),
            ..Perception::default()
        };
        let h = b.heading(&Pose::default(), Vector2::new(0.0, 1.0), &perception);
        assert!(h.y > 0.0);
    }
}
