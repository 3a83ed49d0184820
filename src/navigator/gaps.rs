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

use crate::controllers::Perception;
use crate::hal::{RobotDescription, SensorResponse};

/// A reading at most this far (m) is taken to reach into the gaps beside it.
pub(crate) const NEAR_M: f64 = 0.03;

/// ...beside a sensor that has read nothing for this many steps (3 s at
/// 20 Hz; a live sensor next to one that reads a surface this near has
/// mostly read something in that time).
pub(crate) const SILENT_STEPS: u32 = 60;

/// The sensors' neighbours and responses.
#[derive(Debug, Clone)]
pub(crate) struct GapGuard {
    pairs: Vec<(usize, usize)>,
    responses: Vec<SensorResponse>,
    out: Vec<u32>,
    /// Steps since each sensor last read anything.
    silent: Vec<u32>,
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
            out: Vec::new(),
            silent: vec![0; robot.sensors.len()],
        }
    }

    /// This step's `readings` (as `perception` decoded them), with each
    /// sensor that reads nothing beside one that reads a surface within
    /// [`NEAR_M`] given that surface's distance.
    pub fn readings(&mut self, readings: &[u32], perception: &Perception) -> &[u32] {
        self.out.clear();
        self.out.extend_from_slice(readings);
        for (k, silent) in self.silent.iter_mut().enumerate() {
            *silent = if perception.detections.get(k) == Some(&true) {
                0
            } else {
                silent.saturating_add(1)
            };
        }
        let near = |i: usize| {
            (perception.detections.get(i) == Some(&true) && perception.distances_m[i] <= NEAR_M)
                .then(|| perception.distances_m[i])
        };
        for &(i, j) in &self.pairs {
            if perception.detections.get(j) == Some(&false) && self.silent[j] >= SILENT_STEPS {
                if let Some(d) = near(i) {
                    self.out[j] = self.responses[j].reading(Some(d));
                }
            }
        }
        &self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Khepera III: sensor 1 looks at 75°, sensor 2 at 42°.
    fn seeing(distances_m: &[Option<f64>]) -> (Vec<u32>, Perception) {
        let robot = RobotDescription::khepera_iii();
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
            assert_eq!(gaps.readings(&far, &far_seen), &far[..], "nothing near");
        }
        view[1] = Some(0.02);
        let (near, near_seen) = seeing(&view);
        let guarded = gaps.readings(&near, &near_seen).to_vec();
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
        gaps.readings(&seen, &seen_p);
        let mut view = [None; 9];
        view[1] = Some(0.02);
        let (near, near_seen) = seeing(&view);
        for _ in 0..SILENT_STEPS - 1 {
            assert_eq!(gaps.readings(&near, &near_seen), &near[..]);
        }
    }
}
