//! Telling a failed IR sensor by a near reading that vanishes while the
//! robot stands still.
//!
//! Without noise a dead sensor reads what a live one facing open space
//! reads, and the [fault monitor](crate::brain::FaultMonitor) finds it
//! only once a surface traced by the other sensors crosses its beam. A
//! robot that starts boxed in and waits, its sensors reading the walls
//! around it, sees one sensor's wall vanish the moment the sensor drops
//! out; the guard and the map take the way for open, and the robot drives
//! into the wall (Khepera III random map 927 with
//! `maps/noise/dropout_sensor2.toml`). A surface within [`NEAR_M`] cannot
//! leave a beam that moved less than [`STILL_M`] and turned less than
//! [`STILL_RAD`] over a step, and under noise a reading that near lies
//! far above the floor, so a sensor that read something that near on the
//! step before and nothing now has failed: the run ends with outcome
//! `fault`, the wheels stopped, before any command is sent on the step.
//!
//! (Checked against the map instead — a sensor reading nothing where the
//! map holds a point in its beam — the same readings gave 6 false alarms
//! in 1000 runs without noise and 66 under `realistic`, 0 and 8 once
//! tightened, and then found none of the collisions the monitor misses:
//! see `docs/noise.md`.)

use crate::controllers::Perception;
use crate::geometry::{normalize_angle, Pose};

/// A reading this near on one step... (m)
pub(crate) const NEAR_M: f64 = 0.05;
/// ...and nothing the next, while the robot moved less than this (m)...
pub(crate) const STILL_M: f64 = 0.0005;
/// ...and turned less than this (rad), is a sensor that failed.
pub(crate) const STILL_RAD: f64 = 0.003;

/// Whether the robot stood still from `last` to `pose` (its odometry on
/// two successive steps): moved less than [`STILL_M`] and turned less
/// than [`STILL_RAD`]. Never on the first step (no `last`).
pub(crate) fn stood_still(last: Option<Pose>, pose: &Pose) -> bool {
    last.is_some_and(|p| {
        (pose.position() - p.position()).norm() < STILL_M
            && normalize_angle(pose.theta - p.theta).abs() < STILL_RAD
    })
}

/// The check's state: each sensor's last distance read, and the last pose.
#[derive(Debug, Clone)]
pub(crate) struct VanishWatch {
    /// Each sensor's distance read on the last step (infinite: nothing).
    last_m: Vec<f64>,
    last_pose: Option<Pose>,
}

impl VanishWatch {
    /// The check for a robot with `sensors` IR sensors.
    pub fn new(sensors: usize) -> Self {
        VanishWatch {
            last_m: vec![f64::INFINITY; sensors],
            last_pose: None,
        }
    }

    /// Checks this step's `perception` (robot at `pose`, by its odometry)
    /// against the last step's; the first sensor found failed, if any.
    pub fn check(&mut self, pose: &Pose, perception: &Perception) -> Option<usize> {
        let still = stood_still(self.last_pose, pose);
        self.last_pose = Some(*pose);
        let mut found = None;
        for (i, last) in self.last_m.iter_mut().enumerate() {
            let read_m = match perception.detections.get(i) {
                Some(true) => perception.distances_m[i],
                _ => f64::INFINITY,
            };
            let before = core::mem::replace(last, read_m);
            if still && before <= NEAR_M && read_m.is_infinite() && found.is_none() {
                found = Some(i);
            }
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn seeing(distances_m: &[Option<f64>]) -> Perception {
        Perception {
            distances_m: distances_m.iter().map(|d| d.unwrap_or(0.2)).collect(),
            detections: distances_m.iter().map(Option::is_some).collect(),
            obstacle_points: vec![Vector2::zeros(); distances_m.len()],
        }
    }

    #[test]
    fn a_near_reading_that_vanishes_while_standing_still_is_a_failed_sensor() {
        let mut watch = VanishWatch::new(3);
        let still = Pose::default();
        let near = seeing(&[Some(0.02), Some(0.03), None]);
        assert_eq!(watch.check(&still, &near), None);
        assert_eq!(watch.check(&still, &near), None, "a steady reading");
        let gone = seeing(&[Some(0.02), None, None]);
        assert_eq!(watch.check(&still, &gone), Some(1));
    }

    #[test]
    fn a_reading_that_vanishes_as_the_robot_moves_or_a_far_one_is_not() {
        let mut watch = VanishWatch::new(2);
        let near = seeing(&[Some(0.02), Some(0.12)]);
        let gone = seeing(&[None, None]);
        assert_eq!(watch.check(&Pose::default(), &near), None);
        // 2 mm on: a corner's tip may leave a beam that far.
        let on = Pose {
            x: 0.002,
            ..Pose::default()
        };
        assert_eq!(watch.check(&on, &gone), None);
        // Standing still, but the reading before was far (0.12 m).
        let mut watch = VanishWatch::new(2);
        let far = seeing(&[None, Some(0.12)]);
        assert_eq!(watch.check(&Pose::default(), &far), None);
        assert_eq!(watch.check(&Pose::default(), &gone), None);
        // Turning on the spot sweeps the beams too.
        let mut watch = VanishWatch::new(2);
        assert_eq!(watch.check(&Pose::default(), &near), None);
        let turned = Pose {
            theta: 0.01,
            ..Pose::default()
        };
        assert_eq!(watch.check(&turned, &gone), None);
    }
}
