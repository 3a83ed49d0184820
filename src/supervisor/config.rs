//! The supervisor's settings: its controllers' gains, its state machine's
//! thresholds, its speed limits, and which sensors play which part.

use crate::controllers::TrackerGains;
use crate::hal::RobotDescription;

/// Everything the classic supervisor can be told: its controllers' gains,
/// its state machine's thresholds, its speed limits and its sensor roles.
#[derive(Debug, Clone, PartialEq)]
pub struct SupervisorConfig {
    /// Go-to-goal's tracker.
    pub go_to_goal: TrackerGains,
    /// Avoid-obstacles' tracker.
    pub avoid_obstacles: TrackerGains,
    /// How much more a sensor looking sideways counts when avoiding: each
    /// sensor's weight is `1 + slope·|heading|/π`.
    pub avoid_sensor_slope: f64,
    /// Follow-wall's tracker.
    pub follow_wall: TrackerGains,
    /// How far from the wall follow-wall keeps the robot's centre (m).
    pub follow_distance_m: f64,
    /// Where follow-wall imagines a wall when its sensors see none: this far
    /// behind the robot (m).
    pub lost_wall_behind_m: f64,
    /// The translational speed limit, as a fraction of the robot's own.
    pub speed_fraction: f64,
    /// The speed cap near obstacles (0 turns it off, as in the reference):
    /// when a forward sensor sees something nearer than this (m), the
    /// forward speed limit shrinks in proportion to that distance.
    pub slow_within_m: f64,
    /// The turn-rate limit, as a fraction of the robot's own.
    pub turn_rate_fraction: f64,
    /// The goal counts as reached within this distance (m).
    pub goal_radius_m: f64,
    /// A forward obstacle closer than this is a danger (m).
    pub danger_distance_m: f64,
    /// A forward obstacle closer than this starts wall following (m).
    pub obstacle_distance_m: f64,
    /// How much closer to the goal counts as progress (m).
    pub progress_epsilon_m: f64,
    /// The loop breaker (0 turns it off, as in the reference): once the
    /// robot has slid this far along walls (m, by its odometry) without
    /// making progress, a slide ends for go-to-goal as soon as its side no
    /// longer leads between the obstacle and the goal, progress or not.
    pub leave_slide_after_m: f64,
    /// The wedge escape (0 turns it off, as in the reference): after this
    /// many back-offs (avoid-obstacles) without progress, leaving
    /// avoid-obstacles slides on the side nearer the goal's direction
    /// even when neither side leads between the obstacle and the goal.
    pub wedge_back_offs: f64,
    /// Sensors whose distances the danger and obstacle conditions check.
    pub forward_sensors: Vec<usize>,
    /// Sensors that see the wall when sliding left (the right-hand side), rear to front.
    pub slide_left_sensors: Vec<usize>,
    /// Sensors that see the wall when sliding right (the left-hand side), rear to front.
    pub slide_right_sensors: Vec<usize>,
}

impl SupervisorConfig {
    /// The reference's settings, with sensor roles taken from the
    /// sensors' headings: forward = looking less than 90° off the nose;
    /// each side's sensors = looking to that side, ordered rear to front.
    /// For the Khepera III this gives the reference's sets (1..=6; 7,6,5,4; 0,1,2,3).
    pub fn for_robot(robot: &RobotDescription) -> Self {
        use core::f64::consts::{FRAC_PI_2, PI};
        let headings: Vec<(usize, f64)> = robot
            .sensors
            .iter()
            .enumerate()
            .map(|(i, s)| (i, crate::geometry::normalize_angle(s.heading_rad)))
            .collect();
        let pick = |keep: &dyn Fn(f64) -> bool| -> Vec<(usize, f64)> {
            headings.iter().copied().filter(|&(_, h)| keep(h)).collect()
        };
        let forward = pick(&|h| h.abs() < FRAC_PI_2)
            .into_iter()
            .map(|(i, _)| i)
            .collect();
        let side_limit = PI - 1e-9;
        let mut right = pick(&|h| h < 0.0 && h > -side_limit);
        right.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut left = pick(&|h| h > 0.0 && h < side_limit);
        left.sort_by(|a, b| b.1.total_cmp(&a.1));
        SupervisorConfig {
            go_to_goal: TrackerGains::proportional(5.0, 0.5),
            avoid_obstacles: TrackerGains::proportional(10.0, 2.0),
            avoid_sensor_slope: 0.4,
            follow_wall: TrackerGains::proportional(10.0, 0.7),
            follow_distance_m: 0.15,
            lost_wall_behind_m: 0.2,
            speed_fraction: 1.0,
            turn_rate_fraction: 1.0,
            slow_within_m: 0.0,
            goal_radius_m: 0.05,
            danger_distance_m: 0.04,
            obstacle_distance_m: 0.15,
            progress_epsilon_m: 0.05,
            leave_slide_after_m: 0.0,
            wedge_back_offs: 0.0,
            forward_sensors: forward,
            slide_left_sensors: right.into_iter().map(|(i, _)| i).collect(),
            slide_right_sensors: left.into_iter().map(|(i, _)| i).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn khepera_sensor_roles_match_the_reference() {
        let c = SupervisorConfig::for_robot(&RobotDescription::khepera_iii());
        assert_eq!(c.forward_sensors, vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(c.slide_left_sensors, vec![7, 6, 5, 4]);
        assert_eq!(c.slide_right_sensors, vec![0, 1, 2, 3]);
    }
}
