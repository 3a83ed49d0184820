//! What a proximity sensor reads facing open space, learned online: each
//! sensor's *floor* (its reading with nothing in range, which a per-sensor
//! offset may lift above the nominal one) and the *noise* on its readings
//! (one spread for all the robot's sensors).
//!
//! A real robot can do this from its own readings: it knows each sensor's
//! nominal no-detection reading from its body description, and over time
//! sees how far readings near that floor wander. Only *quiet* readings
//! count, those within a band above the floor (four noise widths, and at
//! least four of the declared expected noise): a sensor facing a wall
//! reads far above it and leaves the estimates alone.
//!
//! - **Floor**: each sensor's median quiet reading, tracked by steps
//!   towards every new one (a frugal streaming median), never below the
//!   nominal floor (readings are clamped there, so an offset below it
//!   cannot be seen).
//! - **Noise**: the 3rd quartile of `|r_t − r_{t−1}|` over pairs of
//!   successive quiet readings of one sensor, pooled over the sensors,
//!   divided by what that quartile is for unit Gaussian noise clamped at
//!   the floor ([`CLAMPED_DIFF_Q75`]). Differences cancel each sensor's
//!   offset; a quartile, not a mean, keeps the few pairs where a real
//!   surface came into range from counting. Without noise, readings in
//!   open space repeat exactly, and the estimate falls to 0.
//!
//! - **Noisy or not**: the share of those pairs that read exactly alike.
//!   Without noise a sensor facing open space reads its floor again and
//!   again (a share near 1); under noise only pairs both clamped at the
//!   floor do (a quarter to a half). Below [`NOISY_BELOW_SAME_SHARE`] the
//!   readings are noisy; otherwise the noise counts as 0, whatever spread
//!   surfaces coming into range make.
//!
//! The tracker starts from the declared expected noise and the nominal
//! floors, so a brain is careful from its first step. The declared noise
//! also sets the quiet band's least height: declared as 0, the band starts
//! at the floor itself and noise is never learned (declare 0 only for
//! sensors known to be clean).

use crate::hal::SensorPlacement;

/// The 3rd quartile of `|max(0, X) − max(0, Y)|` for independent
/// `X, Y ~ N(0, 1)` (both below 4): what successive readings of a sensor
/// whose floor sits at the clamp differ by, per unit of noise (by
/// simulation; 0.69 to 1.10 for offsets of ±0.3 noise widths).
pub(crate) const CLAMPED_DIFF_Q75: f64 = 0.906;

/// How fast the share of exact repeats follows (per pair).
const SAME_SHARE_RATE: f64 = 0.002;

/// Readings are noisy when fewer than this share of successive quiet
/// pairs repeat exactly.
pub(crate) const NOISY_BELOW_SAME_SHARE: f64 = 0.6;

/// Readings whose noise is estimated below this (counts) are exact (see
/// [`ReadingFloor::exact`]).
pub(crate) const EXACT_NOISE_COUNTS: f64 = 1.0;

/// Quiet pairs after which [`ReadingFloor::measured_noisy`] trusts the
/// share of repeats (a plain mean over them: 50 to 100 steps of a robot's
/// quiet sensors).
const SETTLED_PAIRS: u64 = 500;

/// The trackers' steps are the estimate over this (a quarter count at
/// least): small enough that neither wanders far from what it tracks.
/// With a sixteenth, the noise estimate dipped to a third of the truth
/// at times and floors strayed by half a noise width, and phantom
/// obstacles got through about once a minute in open space.
const STEP_DIVISOR: f64 = 256.0;

/// The quiet band's height above the floor, in noise widths.
const QUIET_BAND_WIDTHS: f64 = 4.0;

/// Per-sensor floors and the pooled noise, learned from readings.
#[derive(Debug, Clone)]
pub(crate) struct ReadingFloor {
    /// Each sensor's nominal no-detection reading.
    nominal: Vec<f64>,
    /// Each sensor's tracked floor (counts).
    floor: Vec<f64>,
    /// The last readings, for the successive differences.
    last: Vec<u32>,
    has_last: bool,
    /// The tracked 3rd quartile of successive quiet differences (counts).
    diff_q75: f64,
    /// The declared expected noise (counts), which sets the band's least height.
    declared: f64,
    /// The share of successive quiet pairs that read exactly alike (a
    /// moving average): near 1 without noise, a half or less with it.
    same_share: f64,
    /// How many successive quiet pairs it has seen.
    pairs: u64,
}

impl ReadingFloor {
    /// For `sensors`, expecting noise of `expected_sd` times each sensor's
    /// reading span (the first sensor's span sets the counts).
    pub fn new(sensors: &[SensorPlacement], expected_sd: f64) -> Self {
        let nominal: Vec<f64> = sensors
            .iter()
            .map(|s| s.response.reading(None) as f64)
            .collect();
        let span = sensors.first().map_or(0.0, |s| {
            let (lo, hi) = s.response.reading_range();
            hi.saturating_sub(lo) as f64
        });
        let declared = (expected_sd * span).max(0.0);
        ReadingFloor {
            floor: nominal.clone(),
            nominal,
            last: vec![0; sensors.len()],
            has_last: false,
            diff_q75: declared * CLAMPED_DIFF_Q75,
            declared,
            same_share: if declared > 0.0 { 0.25 } else { 1.0 },
            pairs: 0,
        }
    }

    /// Folds in one step's readings.
    pub fn observe(&mut self, readings: &[u32]) {
        let sd = self.spread();
        let band = QUIET_BAND_WIDTHS * sd.max(self.declared);
        let floor_step = (sd / STEP_DIVISOR).max(0.25);
        for (i, &r) in readings.iter().enumerate().take(self.floor.len()) {
            let r_f = r as f64;
            let quiet = |floor: f64, x: f64| x <= floor + band;
            if quiet(self.floor[i], r_f) {
                if r_f > self.floor[i] {
                    self.floor[i] += floor_step;
                } else if r_f < self.floor[i] {
                    self.floor[i] = (self.floor[i] - floor_step).max(self.nominal[i]);
                }
                let before = self.last[i] as f64;
                if self.has_last && quiet(self.floor[i], before) {
                    self.track_difference((r_f - before).abs());
                }
            }
            self.last[i] = r;
        }
        self.has_last = true;
    }

    /// A frugal streaming 3rd quartile: up by 3 steps when above, down by
    /// one when below; the step a [`STEP_DIVISOR`]th of the estimate (a
    /// quarter count at least), so it follows any scale of noise within a
    /// few hundred readings without wandering far from it.
    fn track_difference(&mut self, d: f64) {
        let same = if d == 0.0 { 1.0 } else { 0.0 };
        // A plain mean over the first pairs, a moving average after.
        self.pairs += 1;
        let rate = (1.0 / self.pairs as f64).max(SAME_SHARE_RATE);
        self.same_share += rate * (same - self.same_share);
        let step = (self.diff_q75 / STEP_DIVISOR).max(0.25);
        if d > self.diff_q75 {
            self.diff_q75 += 3.0 * step;
        } else if d < self.diff_q75 {
            self.diff_q75 = (self.diff_q75 - step).max(0.0);
        }
    }

    /// The estimated noise on a reading (counts, one standard deviation):
    /// 0 while the readings are not [`noisy`](ReadingFloor::noisy) (what
    /// little spread is measured then comes from surfaces coming into
    /// range, not from noise).
    pub fn noise_sd(&self) -> f64 {
        if self.noisy() {
            self.spread()
        } else {
            0.0
        }
    }

    /// Whether the readings are exact: their noise estimated below
    /// [`EXACT_NOISE_COUNTS`]. Only exact hits are trusted to the
    /// millimetre, enough to trace surfaces through two of them.
    pub fn exact(&self) -> bool {
        self.noise_sd() < EXACT_NOISE_COUNTS
    }

    /// The spread of successive quiet readings, as a noise width (counts).
    fn spread(&self) -> f64 {
        self.diff_q75 / CLAMPED_DIFF_Q75
    }

    /// Whether the readings are noisy, by [`SETTLED_PAIRS`] quiet pairs
    /// at least: what [`ReadingFloor::noisy`] says from the first step on
    /// rests on the declared expected noise at first, and on a handful of
    /// pairs soon after (a surface coming into range makes a pair differ).
    pub fn measured_noisy(&self) -> bool {
        self.pairs >= SETTLED_PAIRS && self.noisy()
    }

    /// Whether the readings are noisy: fewer than [`NOISY_BELOW_SAME_SHARE`]
    /// of successive quiet readings repeat exactly (without noise, a
    /// sensor facing open space reads its floor again and again; under
    /// noise, only where both readings are clamped at the floor).
    pub fn noisy(&self) -> bool {
        self.same_share < NOISY_BELOW_SAME_SHARE
    }

    /// Sensor `i`'s estimated floor (counts).
    pub fn floor(&self, i: usize) -> f64 {
        self.floor[i]
    }

    /// Sensor `i`'s reading less its floor, in noise widths (with a count
    /// added to the width, so that without noise any count above the floor
    /// is at least one width above it).
    pub fn widths_above_floor(&self, i: usize, reading: u32) -> f64 {
        (reading as f64 - self.floor[i]) / (self.noise_sd() + 1.0 / 3.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::RobotDescription;

    /// A deterministic stand-in for Gaussian noise: the sum of four
    /// uniform draws from a small linear congruential generator, scaled.
    struct Lcg(u64);
    impl Lcg {
        fn gauss(&mut self) -> f64 {
            let mut s = 0.0;
            for _ in 0..4 {
                self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1);
                s += (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
            s * (12.0f64 / 4.0).sqrt()
        }
    }

    fn noisy(rng: &mut Lcg, sd: f64, offset: f64) -> u32 {
        (18.0 + offset + sd * rng.gauss())
            .round()
            .clamp(18.0, 3960.0) as u32
    }

    #[test]
    fn without_noise_the_estimate_falls_to_zero_and_the_floor_stays_nominal() {
        let robot = RobotDescription::khepera_iii();
        let mut f = ReadingFloor::new(&robot.sensors, 1.0 / 60.0);
        assert!((f.noise_sd() - 65.7).abs() < 0.1, "{}", f.noise_sd());
        assert!(f.noisy(), "careful before anything is measured");
        for _ in 0..100 {
            f.observe(&[18; 9]);
        }
        assert_eq!(f.noise_sd(), 0.0);
        assert!(!f.noisy());
        assert_eq!(f.floor(4), 18.0);
        assert!(f.widths_above_floor(4, 19) >= 1.0);
    }

    #[test]
    fn under_noise_it_learns_the_spread_and_each_offset() {
        let robot = RobotDescription::khepera_iii();
        for (sd, start) in [(65.7, 1.0 / 60.0), (131.4, 1.0 / 60.0), (30.0, 1.0 / 60.0)] {
            let mut f = ReadingFloor::new(&robot.sensors, start);
            let mut rng = Lcg(7);
            // Sensor 0 is lifted by 60 counts; the others sit at the clamp.
            for _ in 0..600 {
                let r: Vec<u32> = (0..9)
                    .map(|i| noisy(&mut rng, sd, if i == 0 { 60.0 } else { 0.0 }))
                    .collect();
                f.observe(&r);
            }
            assert!(f.noisy(), "{sd}");
            let est = f.noise_sd();
            // A quartile of clamped differences, pooled over sensors with
            // different offsets, gives the width only roughly.
            assert!(est > 0.5 * sd && est < 1.3 * sd, "{sd}: {est}");
            // The floors wander by a few steps of their tracker.
            assert!((f.floor(0) - 78.0).abs() < 0.5 * sd, "{sd}: {}", f.floor(0));
            assert!(f.floor(1) < 18.0 + 0.5 * sd, "{sd}: {}", f.floor(1));
        }
    }

    #[test]
    fn a_sensor_facing_a_wall_leaves_the_estimates_alone() {
        let robot = RobotDescription::khepera_iii();
        let mut f = ReadingFloor::new(&robot.sensors, 0.0);
        for k in 0..200u32 {
            let mut r = [18u32; 9];
            r[3] = 1500 + (k % 7) * 40;
            f.observe(&r);
        }
        assert_eq!(f.noise_sd(), 0.0);
        assert_eq!(f.floor(3), 18.0);
    }
}
