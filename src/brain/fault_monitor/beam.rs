//! Each sensor as the monitor sees it: where it looks, what its readings
//! have done, and how far along its beam a surface would read clearly.

use super::{CROSSINGS, EXPECT_WIDTHS};
use crate::brain::reading_floor::ReadingFloor;
use crate::geometry::Pose;
use crate::hal::SensorResponse;
use nalgebra::Vector2;

#[cfg(doc)]
use super::SLACK_M;
/// One sensor as the monitor sees it.
#[derive(Debug, Clone)]
pub(super) struct Beam {
    pub(super) at: Vector2<f64>,
    pub(super) dir: Vector2<f64>,
    pub(super) heading_rad: f64,
    pub(super) response: SensorResponse,
    pub(super) range_m: f64,
    /// The reading a surface [`SLACK_M`] beyond each of the beam's
    /// [`CROSSINGS`] + 1 evenly spaced crossings would give (they depend on
    /// the sensor alone, so they are worked out once).
    pub(super) expected_beyond: [u32; CROSSINGS + 1],
    /// Its hit on the last step (odometry frame).
    pub(super) last_hit: Option<Vector2<f64>>,
    /// Its readings two steps and one step ago.
    pub(super) previous: [u32; 2],
    pub(super) misses: u32,
    /// The reading repeated, for how many steps, from which pose, and the
    /// share of its quiet readings above its floor when the run began.
    pub(super) repeated: (u32, u32, Pose, f64),
    /// The share of its quiet readings above its floor (a moving average),
    /// and how many it has seen.
    pub(super) above_floor_share: f64,
    pub(super) quiet_readings: u64,
    /// The farthest crossing a miss looks for ([`Beam::clear_reach`]),
    /// with the sensor's floor and the noise estimate it was worked out
    /// for.
    pub(super) clear_reach: Option<((f64, f64), Option<f64>)>,
}

impl Beam {
    /// The farthest of the beam's crossings (m) whose reading, [`SLACK_M`]
    /// further, sensor `i` would still read clearly above its floor;
    /// `None` for none. It depends on the sensor's floor and the noise
    /// estimate alone, which seldom change, so it is kept until they do
    /// (it takes up to [`CROSSINGS`] + 1 readings to work out).
    pub(super) fn clear_reach(&mut self, floor: &ReadingFloor, i: usize) -> Option<f64> {
        let key = (floor.floor(i), floor.noise_sd());
        if let Some((kept_for, far)) = self.clear_reach {
            if kept_for == key {
                return far;
            }
        }
        let far = (0..=CROSSINGS)
            .take_while(|&k| floor.widths_above_floor(i, self.expected_beyond[k]) >= EXPECT_WIDTHS)
            .last()
            .map(|k| self.range_m * k as f64 / CROSSINGS as f64);
        self.clear_reach = Some((key, far));
        far
    }
}
