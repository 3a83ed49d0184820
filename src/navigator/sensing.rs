//! Telling an obstacle from noise at the floor of the IR sensors' range.
//!
//! Under noise a sensor facing open space does not read its nominal
//! "nothing" (18 on the Khepera III) but a reading scattered above it,
//! lifted by the sensor's own offset: taken at its word, every such count
//! is an obstacle just inside the beam's end, and the map fills with
//! points that are not there. So the navigator learns, online, each
//! sensor's floor and the noise on its readings
//! ([`ReadingFloor`](crate::brain::reading_floor)), and a reading is an
//! obstacle only when
//!
//! - it lies [`CLEAR_WIDTHS`] noise widths or more above its sensor's
//!   floor (noise alone gets there about once in three million readings), or
//! - it lies [`AGREE_WIDTHS`] widths or more above it on this step *and*
//!   on the step before (an obstacle stays in the beam; independent noise
//!   does so about twice in a million pairs).
//!
//! Without noise the estimated noise falls to 0 within a second or so and
//! every count above the floor is an obstacle, as without this stage. The
//! brain starts from a declared expected noise (`sense.ir_noise_sd`, as a
//! fraction of the sensor's reading span), so it is careful from its first
//! step; it never sees the noise model's drawn values.

use crate::brain::reading_floor::ReadingFloor;
use crate::hal::SensorPlacement;

/// A reading this many noise widths above its floor is an obstacle at once.
pub(crate) const CLEAR_WIDTHS: f64 = 5.0;

/// A reading this many noise widths above its floor on two steps running
/// is an obstacle.
pub(crate) const AGREE_WIDTHS: f64 = 3.0;

/// The navigator's reading of its IR sensors under noise.
#[derive(Debug, Clone)]
pub(crate) struct IrInterpretation {
    floor: ReadingFloor,
    /// Whether each sensor's last reading was [`AGREE_WIDTHS`] above its floor.
    was_above: Vec<bool>,
}

impl IrInterpretation {
    /// For `sensors`, expecting noise of `expected_sd` of the reading span.
    pub fn new(sensors: &[SensorPlacement], expected_sd: f64) -> Self {
        IrInterpretation {
            floor: ReadingFloor::new(sensors, expected_sd),
            was_above: vec![false; sensors.len()],
        }
    }

    /// Learns from this step's `readings`, then clears every detection
    /// among `detections` (one per sensor, as decoded) that the readings do
    /// not make an obstacle.
    pub fn confirm(&mut self, readings: &[u32], detections: &mut [bool]) {
        self.floor.observe(readings);
        for (i, (&r, hit)) in readings.iter().zip(detections.iter_mut()).enumerate() {
            let widths = self.floor.widths_above_floor(i, r);
            let above = widths >= AGREE_WIDTHS;
            let was_above = core::mem::replace(&mut self.was_above[i], above);
            *hit &= widths >= CLEAR_WIDTHS || (above && was_above);
        }
    }

    /// The estimated noise on a reading (counts).
    #[cfg(test)]
    pub fn noise_sd(&self) -> f64 {
        self.floor.noise_sd()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    fn interpretation(expected_sd: f64) -> IrInterpretation {
        IrInterpretation::new(&RobotDescription::khepera_iii().sensors, expected_sd)
    }

    #[test]
    fn without_noise_any_count_above_the_floor_is_an_obstacle_once_learned() {
        let mut s = interpretation(1.0 / 60.0);
        let mut hits = [false; 9];
        for _ in 0..60 {
            hits = [true; 9];
            s.confirm(&[18; 9], &mut hits);
        }
        assert_eq!(s.noise_sd(), 0.0);
        let mut r = [18; 9];
        r[4] = 20;
        hits = [true; 9];
        s.confirm(&r, &mut hits);
        assert!(hits[4], "a reading of 20 is an obstacle at once");
    }

    #[test]
    fn under_the_declared_noise_a_weak_reading_needs_a_second_step() {
        let mut s = interpretation(1.0 / 60.0);
        // 66 counts of noise: 18 + 4 widths is weak, 18 + 6 widths clear.
        let weak = 18 + 4 * 66;
        let clear = 18 + 6 * 66;
        let mut r = [18; 9];
        r[2] = weak;
        r[3] = clear;
        let mut hits = [true; 9];
        s.confirm(&r, &mut hits);
        assert!(!hits[2] && hits[3], "{hits:?}");
        let mut hits = [true; 9];
        s.confirm(&r, &mut hits);
        assert!(hits[2] && hits[3], "{hits:?}");
        // A reading at the floor is never an obstacle, whatever decoded.
        assert!(!hits[0]);
    }
}
