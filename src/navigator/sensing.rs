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
//! At the other end of the range, a sensor touching something reads its
//! top reading only if its gain is at least 1: one whose gain falls
//! short (5 % under the `realistic` profile, about three noise widths at
//! the top) reads a little less however near it comes, and decoded as it
//! is, says the surface lies a couple of millimetres out, where the body
//! may still approach it and swing its corners beside it (Khepera III
//! maps 57, 228 and 927 under realistic noise: the robot backed or turned
//! into a wall its rear sensors were touching). So a reading within
//! [`TOUCH_WIDTHS`] noise widths of the touching reading is taken as the
//! touching reading by the navigator's clearance guard, which then treats
//! it as what it may be, a surface at the minimum range or nearer (the map
//! keeps the reading as it is). Only where that band is
//! narrow in distance, [`TOUCH_SPAN_M`] at most beyond the minimum range:
//! a response flat near its top, such as the Khepera IV's (within 3 % of
//! its top from 0 to 3 cm), cannot tell touching from a surface
//! centimetres out, and taking all that as touching would stop the robot
//! well clear of walls.
//!
//! A touch also holds while the robot stands still: what a sensor touched
//! on the last step is still there if the robot has not moved, whatever
//! one noisy reading says. Without that, one reading of a touching
//! sensor that fell just out of the band (a tail of the noise, once in a
//! few hundred readings) let through the very command the touch held
//! back: on Khepera III map 927, boxed in from its start, the robot stood
//! for 15 s touching a wall on its rear left, then backed into it at
//! noise scales 0.05 to 0.25 and 2.
//!
//! Such a flat top is what a Khepera IV starting beside something reads:
//! a sensor whose gain falls short reads about 3 cm whatever the surface's
//! true distance from 0 to 3 cm, and while the robot drives straight out
//! of its start (no way yet mapped, see `navigator::brain`) its guard saw
//! that reading hold still as it closed in (Khepera IV maps 25, 153, 369
//! under realistic noise: it backed or drove into a wall beside it). So
//! while it drives out of its start, a reading within [`START_TOUCH_WIDTHS`]
//! of touching is touching on such a response too; the robot then turns
//! out instead, which a round body may do on the spot. On a steep
//! response the band is wider there, [`START_TOUCH_WIDTHS_STEEP`]: a
//! Khepera III wedged at its start backed into walls that a sensor with
//! a gain two standard deviations short read 2.4 cm away.
//!
//! Without noise the estimated noise falls to 0 within a second or so and
//! every count above the floor is an obstacle, as without this stage. The
//! brain starts from a declared expected noise (`sense.ir_noise_sd`, as a
//! fraction of the sensor's reading span), so it is careful from its first
//! step; it never sees the noise model's drawn values.

use super::vanished::stood_still;
use crate::brain::guard::min_range_m;
use crate::brain::reading_floor::ReadingFloor;
use crate::geometry::Pose;
use crate::hal::{SensorPlacement, SensorResponse};

/// A reading this many noise widths above its floor is an obstacle at once.
pub(crate) const CLEAR_WIDTHS: f64 = 5.0;

/// A reading this many noise widths above its floor on two steps running
/// is an obstacle.
pub(crate) const AGREE_WIDTHS: f64 = 3.0;

/// A reading this many noise widths or fewer short of its sensor's
/// touching reading is taken as touching: about one standard deviation of
/// the noise profiles' gain error at the top reading (5 % of the span is
/// three widths under `realistic`; the profiles scale both together).
/// Six widths (two of the gain's) caught more touches at noise scale 2
/// but held the robot back beside walls it was not touching: 8 more
/// solvable maps lost under `realistic`, 12 at scale 2.
pub(crate) const TOUCH_WIDTHS: f64 = 3.0;

/// ...where a reading that far short decodes to at most this beyond the
/// minimum range (m).
pub(crate) const TOUCH_SPAN_M: f64 = 0.015;

/// While driving out of its start, a reading this many noise widths or
/// fewer short of touching is touching where the response is flat near
/// its top: one and a half gain standard deviations (3 widths caught 25
/// and 228 fewer; 6 held it back more: Khepera IV, realistic noise).
pub(crate) const START_TOUCH_WIDTHS: f64 = 4.5;

/// While driving out of its start, a reading this many noise widths or
/// fewer short of touching is touching where the response is steep near
/// its top too: two gain standard deviations. A sensor whose gain falls
/// 10 % short reads 2.4 cm at touching on the Khepera III, and the robot,
/// wedged at its start, backed into what its rear sensors touched (random
/// maps 47, 57 and 153 under `realistic`, noise seeds 2 to 6). Over noise
/// seeds 0..7: 8 collisions in 8000 runs with [`TOUCH_WIDTHS`] at the
/// start, 5 with this, 4 with 9 widths (which cost 8 goals of 7152).
pub(crate) const START_TOUCH_WIDTHS_STEEP: f64 = 6.0;

/// The navigator's reading of its IR sensors under noise.
#[derive(Debug, Clone)]
pub(crate) struct IrInterpretation {
    floor: ReadingFloor,
    /// Each sensor's nominal no-detection reading and its highest reading.
    nothing: Vec<u32>,
    ceiling: Vec<u32>,
    /// Each sensor's reading with something touching it (at its minimum
    /// range or nearer).
    touching: Vec<u32>,
    /// Each sensor's response and minimum range (m), to decode readings.
    responses: Vec<(SensorResponse, f64)>,
    /// Whether each sensor's last reading was [`AGREE_WIDTHS`] above its floor.
    was_above: Vec<bool>,
    /// Whether each sensor's last reading was taken as touching.
    was_touching: Vec<bool>,
    /// Where the robot was (by its odometry) on the last step.
    last_pose: Option<Pose>,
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
            touching: sensors
                .iter()
                .map(|s| s.response.reading(Some(0.0)))
                .collect(),
            responses: sensors
                .iter()
                .map(|s| (s.response.clone(), min_range_m(&s.response)))
                .collect(),
            was_above: vec![false; sensors.len()],
            was_touching: vec![false; sensors.len()],
            last_pose: None,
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

    /// Rewrites interpreted `readings` as the clearance guard takes them:
    /// one near its sensor's touching reading becomes that (see the
    /// module's doc). Only the guard's: the map keeps the readings as they
    /// are, since points moved nearer close passages the robot fits
    /// through (see above). `starting`: the robot is driving straight out
    /// of its start, where a flat response's band counts too. `pose`: the
    /// robot's pose by its odometry; a sensor touching something on the
    /// last step still touches it while the robot has not moved.
    pub fn as_touching(&mut self, readings: &mut [u32], starting: bool, pose: &Pose) {
        let still = stood_still(self.last_pose, pose);
        self.last_pose = Some(*pose);
        let sd = self.floor.noise_sd();
        if sd == 0.0 {
            return;
        }
        let widest = TOUCH_WIDTHS
            .max(START_TOUCH_WIDTHS)
            .max(START_TOUCH_WIDTHS_STEEP)
            * sd;
        for (i, r) in readings.iter_mut().enumerate().take(self.touching.len()) {
            // Held while still only where the band is narrow in distance:
            // on a flat top, the wider band near the start already errs on
            // the near side (holding it too kept Khepera IV starts in
            // place under noise).
            let held = still && self.was_touching[i] && self.plausible(i, *r);
            let touching = self.in_touching_band(i, *r, sd, widest, starting)
                || (held && self.steep_at_top(i, sd));
            self.was_touching[i] = touching;
            if touching {
                *r = self.touching[i];
            }
        }
    }

    /// Whether sensor `i`'s reading `r` lies within its touching band
    /// (see [`IrInterpretation::as_touching`]) under noise `sd` (counts),
    /// no band being wider than `widest` counts.
    fn in_touching_band(&self, i: usize, r: u32, sd: f64, widest: f64, starting: bool) -> bool {
        let short = self.touching[i].abs_diff(r) as f64;
        if short > widest || !self.plausible(i, r) {
            return false;
        }
        let widths = if self.steep_at_top(i, sd) {
            if starting {
                START_TOUCH_WIDTHS_STEEP
            } else {
                TOUCH_WIDTHS
            }
        } else if starting {
            START_TOUCH_WIDTHS
        } else {
            return false;
        };
        short <= widths * sd
    }

    /// Whether sensor `i`'s response is steep near its top under noise
    /// `sd` (counts): a reading [`TOUCH_WIDTHS`] short of touching decodes
    /// to [`TOUCH_SPAN_M`] or less beyond the minimum range.
    fn steep_at_top(&self, i: usize, sd: f64) -> bool {
        self.touch_span_m(i, sd) <= TOUCH_SPAN_M
    }

    /// How far beyond sensor `i`'s minimum range a reading
    /// [`TOUCH_WIDTHS`] short of touching decodes, under noise `sd`
    /// (counts): the distances it cannot tell from touching (m).
    fn touch_span_m(&self, i: usize, sd: f64) -> f64 {
        let touching = self.touching[i];
        let band = TOUCH_WIDTHS * sd;
        let (lo, hi) = (
            self.nothing[i].min(self.ceiling[i]),
            self.ceiling[i].max(self.nothing[i]),
        );
        let towards_nothing = if self.nothing[i] < touching {
            -band
        } else {
            band
        };
        let edge = (touching as f64 + towards_nothing)
            .round()
            .clamp(lo as f64, hi as f64);
        let (response, min_range) = &self.responses[i];
        response.distance(edge as u32) - min_range
    }

    /// The widest span, over the sensors, of distances beyond the minimum
    /// range that a reading cannot tell from touching under the noise
    /// measured so far (m; 0 while the readings are exact).
    pub fn touch_span_widest_m(&self) -> f64 {
        let sd = self.floor.noise_sd();
        if sd == 0.0 || !self.floor.measured_noisy() {
            return 0.0;
        }
        (0..self.touching.len())
            .map(|i| self.touch_span_m(i, sd))
            .fold(0.0, f64::max)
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

    /// Whether the readings are exact enough to trace surfaces through
    /// (see `super::gaps` and [`ReadingFloor::exact`]).
    pub fn exact(&self) -> bool {
        self.floor.exact()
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
    fn a_flat_top_cannot_tell_centimetres_from_touching_under_noise_a_steep_one_millimetres() {
        // Under the `realistic` noise (1/60 of each sensor's span): the
        // Khepera IV's response within 3 % of its top from 0 to 3 cm, the
        // Khepera III's steep above its 2 cm minimum range.
        let span = |robot: RobotDescription| {
            let s = IrInterpretation::new(&robot.sensors, 1.0 / 60.0);
            let sd = s.touching[0].abs_diff(s.nothing[0]) as f64 / 60.0;
            s.touch_span_m(0, sd)
        };
        let (k3, k4) = (
            span(RobotDescription::khepera_iii()),
            span(RobotDescription::khepera_iv()),
        );
        assert!((0.001..0.003).contains(&k3), "{k3}");
        assert!((0.025..0.035).contains(&k4), "{k4}");
    }

    #[test]
    fn the_touching_span_counts_only_once_the_noise_is_measured() {
        let mut s = interpretation(1.0 / 60.0);
        assert_eq!(s.touch_span_widest_m(), 0.0, "not before a reading");
        for _ in 0..100 {
            s.interpret(&mut [18; 9]);
        }
        assert_eq!(s.touch_span_widest_m(), 0.0, "exact readings");
        let mut noisy = interpretation(1.0 / 60.0);
        let mut x: u32 = 7;
        for _ in 0..100 {
            let mut r = [0u32; 9];
            for v in r.iter_mut() {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                *v = 18 + (x >> 16) % 130;
            }
            noisy.interpret(&mut r);
        }
        assert!(noisy.touch_span_widest_m() > 0.0);
    }

    #[test]
    fn without_noise_readings_pass_unchanged_once_learned() {
        let mut s = interpretation(1.0 / 60.0);
        for _ in 0..60 {
            s.interpret(&mut [18; 9]);
        }
        assert_eq!(s.floor.noise_sd(), 0.0);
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

    #[test]
    fn under_noise_a_reading_just_short_of_touching_is_touching_for_the_guard() {
        let mut s = interpretation(1.0 / 60.0);
        // 66 counts of noise expected: 3960 less 2 widths is touching, less
        // 4 widths is not; the map's readings stay as they are.
        let (near, short) = (3960 - 2 * 66, 3960 - 4 * 66);
        let mut r = [18, near, short, 3960, 18, 18, 18, 18, 18];
        s.interpret(&mut r);
        assert_eq!(r[1], near, "the map keeps the reading");
        s.as_touching(&mut r, false, &Pose::default());
        assert_eq!(r[1], 3960, "just short of touching is touching");
        assert_eq!(r[2], short, "further short is not");
        assert_eq!(r[3], 3960);
    }

    #[test]
    fn driving_out_of_its_start_a_khepera_iii_takes_a_wider_band_as_touching() {
        let mut s = interpretation(1.0 / 60.0);
        // 66 counts of noise: 5 widths short is touching only at the
        // start, 7 widths short never.
        let (five, seven) = (3960 - 5 * 66, 3960 - 7 * 66);
        let mut r = [18, five, seven, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, true, &Pose::default());
        assert_eq!(r[1], 3960, "5 widths short, starting");
        assert_eq!(r[2], seven, "7 widths short");
        let mut s = interpretation(1.0 / 60.0);
        let mut r = [18, five, 18, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, false, &Pose::default());
        assert_eq!(r[1], five, "5 widths short, once out");
    }

    #[test]
    fn a_touch_holds_while_the_robot_stands_still_and_ends_once_it_moves() {
        let mut s = interpretation(1.0 / 60.0);
        let (near, short) = (3960 - 2 * 66, 3960 - 4 * 66);
        let here = Pose::default();
        // The declared noise (66 counts) stands: the readings go to the
        // guard's stage directly, as the interpretation would pass them.
        let mut r = [18, near, 18, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, false, &here);
        assert_eq!(r[1], 3960);
        // One noisy reading further short, the robot still where it was:
        // what it touched is still there.
        let mut r = [18, short, 18, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, false, &here);
        assert_eq!(r[1], 3960, "standing still, a touch holds");
        // The robot moved: the reading is what it says again.
        let mut r = [18, short, 18, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, false, &Pose::new(0.01, 0.0, 0.0));
        assert_eq!(r[1], short, "moved, the touch is read afresh");
    }

    #[test]
    fn without_noise_or_on_a_flat_response_nothing_is_taken_as_touching() {
        let mut s = interpretation(1.0 / 60.0);
        for _ in 0..60 {
            s.interpret(&mut [18; 9]);
        }
        let mut r = [18, 3900, 18, 18, 18, 18, 18, 18, 18];
        s.as_touching(&mut r, false, &Pose::default());
        assert_eq!(r[1], 3900, "without noise a reading is what it says");
        // The Khepera IV reads within 3 % of its top from 0 to 3 cm: three
        // noise widths there span centimetres, not a touch.
        let k4 = RobotDescription::khepera_iv();
        let mut s = IrInterpretation::new(&k4.sensors, 1.0 / 60.0);
        let top = k4.sensors[0].response.reading(Some(0.0));
        let mut r = vec![top - 20; k4.sensors.len()];
        s.interpret(&mut r);
        s.as_touching(&mut r, false, &Pose::default());
        assert_eq!(r[0], top - 20);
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
