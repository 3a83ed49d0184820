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
//! An obstacle's reading is then taken as it is, not shifted nearer: the
//! map keeps every point a beam put on a surface and plans on the
//! nearest, so among the many noisy readings of one surface the nearest
//! already errs on the near side; moving every one nearer still (by three
//! noise widths, 1.5 cm at 0.1 m under the `realistic` profile) closed
//! passages the robot fits through, and cost 2 % of the solvable maps.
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
    /// Each sensor's nominal no-detection reading and its highest reading.
    nothing: Vec<u32>,
    ceiling: Vec<u32>,
    /// Whether each sensor's last reading was [`AGREE_WIDTHS`] above its floor.
    was_above: Vec<bool>,
}

impl IrInterpretation {
    /// For `sensors`, expecting noise of `expected_sd` of the reading span.
    pub fn new(sensors: &[SensorPlacement], expected_sd: f64) -> Self {
        IrInterpretation {
            floor: ReadingFloor::new(sensors, expected_sd),
            nothing: sensors.iter().map(|s| s.response.reading(None)).collect(),
            ceiling: sensors
                .iter()
                .map(|s| s.response.reading_range().1)
                .collect(),
            was_above: vec![false; sensors.len()],
        }
    }

    /// Learns from this step's `readings` (one per sensor), then rewrites
    /// them as the navigator takes them: a reading that is not an
    /// obstacle becomes the sensor's nominal "nothing"; one that is stays
    /// as it is. While the readings are not noisy, they all stay as they
    /// are.
    pub fn interpret(&mut self, readings: &mut [u32]) {
        self.floor.observe(readings);
        let sd = self.floor.noise_sd();
        for (i, r) in readings.iter_mut().enumerate().take(self.nothing.len()) {
            let widths = self.floor.widths_above_floor(i, *r);
            let above = widths >= AGREE_WIDTHS;
            let was_above = core::mem::replace(&mut self.was_above[i], above);
            if sd == 0.0 || !self.plausible(i, *r) {
                continue;
            }
            if widths < CLEAR_WIDTHS && !(above && was_above) {
                *r = self.nothing[i];
            }
        }
    }

    /// Whether `r` lies between sensor `i`'s floor and ceiling (an
    /// implausible reading is left for the decoder to report).
    fn plausible(&self, i: usize, r: u32) -> bool {
        let (lo, hi) = (
            self.nothing[i].min(self.ceiling[i]),
            self.ceiling[i].max(self.nothing[i]),
        );
        (lo..=hi).contains(&r)
    }

    /// The estimated noise on a reading (counts).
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
    fn without_noise_readings_pass_unchanged_once_learned() {
        let mut s = interpretation(1.0 / 60.0);
        for _ in 0..60 {
            s.interpret(&mut [18; 9]);
        }
        assert_eq!(s.noise_sd(), 0.0);
        let mut r = [18, 19, 20, 300, 3960, 18, 18, 18, 18];
        let before = r;
        s.interpret(&mut r);
        assert_eq!(r, before);
    }

    #[test]
    fn under_the_declared_noise_a_weak_reading_needs_a_second_step() {
        let mut s = interpretation(1.0 / 60.0);
        // 66 counts of noise expected: 18 + 4 widths is weak, 18 + 6 clear.
        let (weak, clear) = (18 + 4 * 66, 18 + 6 * 66);
        let mut r = [18, 18, weak, clear, 40, 18, 18, 18, 18];
        s.interpret(&mut r);
        assert_eq!(r[2], 18, "a weak reading alone is nothing");
        assert_eq!(r[3], clear, "a clear one is an obstacle, read as it is");
        assert_eq!(r[4], 18, "noise at the floor is nothing");
        let mut r = [18, 18, weak, clear, 40, 18, 18, 18, 18];
        s.interpret(&mut r);
        assert!(r[2] >= weak, "the weak reading again is an obstacle");
    }

    /// A standard normal draw from a small linear congruential generator
    /// (Box-Muller), for open-space readings.
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn gauss(&mut self) -> f64 {
            (-2.0 * self.unit().ln()).sqrt() * (std::f64::consts::TAU * self.unit()).cos()
        }
    }

    #[test]
    fn open_space_under_noise_and_offsets_shows_almost_no_phantoms() {
        // The realistic profile's noise (65.7 counts) and per-sensor offsets
        // (19.7 counts), and twice both; 5 robots of 6000 steps each (5 min).
        for scale in [1.0, 2.0] {
            let mut phantoms = 0;
            for seed in 1..6u64 {
                let mut rng = Lcg(seed);
                let offsets: Vec<f64> = (0..9).map(|_| 19.7 * scale * rng.gauss()).collect();
                let mut s = interpretation(1.0 / 60.0);
                for step in 0..6000 {
                    let mut r: Vec<u32> = offsets
                        .iter()
                        .map(|o| {
                            (18.0 + o + 65.7 * scale * rng.gauss())
                                .round()
                                .clamp(18.0, 3960.0) as u32
                        })
                        .collect();
                    s.interpret(&mut r);
                    // The first second, the noise is still being learned.
                    if step >= 20 {
                        phantoms += r.iter().filter(|&&x| x != 18).count();
                    }
                }
            }
            // Trackers that wander (a step of a sixteenth of the estimate)
            // let 76 through at scale 1; these none in these draws.
            assert!(
                phantoms <= 6,
                "scale {scale}: {phantoms} phantoms in 30000 steps"
            );
        }
    }
}
