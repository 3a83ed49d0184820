//! The stuck rule: under measurable noise a live sensor's reading changes
//! from step to step, so the exact same reading on many steps running,
//! while the robot moves, is a sensor that no longer reads (see the
//! module docs of [`super`] for the rule as a whole).

use super::beam::Beam;
use super::{
    ABOVE_SHARE_RATE, FLICKER_RATE, FLICKER_SHARE, MOVED_M, NOISY_COUNTS, STUCK_AT_FLOOR_STEPS,
    STUCK_STEPS, TURNED_RAD,
};
use crate::geometry::Pose;

/// How many floor readings in a row are stuck for a sensor that reads
/// above its floor `share` of the time facing open space: a run that long
/// happens about once in 10^10 runs of a live sensor (never for a share
/// below 2 %, which cannot be told from a dead sensor).
pub(super) fn floor_run_needed(share: f64) -> u32 {
    if share < 0.02 {
        return u32::MAX;
    }
    let steps = (1e-10f64).ln() / (1.0 - share.min(0.99)).ln();
    (steps.ceil() as u32).max(STUCK_AT_FLOOR_STEPS)
}

/// Whether the readings flicker, as noise makes them: among the sensors'
/// readings at their floor two steps apart, the share with a reading
/// above the floor between them (noise gives about half; a surface coming
/// into range stays), and how many such pairs it has seen.
#[derive(Debug, Clone, Default)]
pub(super) struct Flicker {
    share: f64,
    seen: u64,
}

/// One sensor's reading this step, as the stuck rule needs it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reading {
    /// The reading (counts).
    pub value: u32,
    /// The sensor's learned floor (counts).
    pub floor: f64,
    /// Whether it reads nothing (within a few noise widths of its floor).
    pub reads_nothing: bool,
    /// The noise measured on the readings (counts).
    pub sd: f64,
}

/// Notes `reading` of `beam`'s sensor on `step`, the robot at `pose`
/// (odometry frame), and the flicker it shows; returns whether the sensor
/// is stuck: the readings are noisy ([`NOISY_COUNTS`], [`FLICKER_SHARE`])
/// and this one has repeated exactly on [`STUCK_STEPS`] steps running (at
/// its floor, [`floor_run_needed`]; at its ceiling, never) while the robot
/// moved.
pub(super) fn note(
    beam: &mut Beam,
    flicker: &mut Flicker,
    reading: Reading,
    step: u64,
    pose: &Pose,
) -> bool {
    let r = reading.value;
    let (value, count, since, share) = beam.repeated;
    // At its floor a live sensor's readings repeat now and then
    // even under noise (they are clamped there): how long a run of
    // them is surprising depends on how often the sensor has read
    // above its floor (its share before the run began). A reading
    // at the ceiling (touching) is no sign of a fault.
    let (lo, hi) = beam.response.reading_range();
    // Within a count of the sensor's learned floor.
    let near_floor = |x: u32| (x as f64) <= reading.floor + 1.0;
    let at_floor = r <= lo || near_floor(r);
    if reading.reads_nothing || at_floor {
        // A plain mean over its first quiet readings, a moving average after.
        let above = if at_floor { 0.0 } else { 1.0 };
        beam.quiet_readings += 1;
        let rate = (1.0 / beam.quiet_readings as f64).max(ABOVE_SHARE_RATE);
        beam.above_floor_share += rate * (above - beam.above_floor_share);
    }
    beam.repeated = if r == value {
        (value, count + 1, since, share)
    } else {
        (r, 1, *pose, beam.above_floor_share)
    };
    let (_, count, since, share) = beam.repeated;
    let needed = if r >= hi {
        u32::MAX
    } else if at_floor {
        floor_run_needed(share)
    } else {
        STUCK_STEPS
    };
    let moved = (pose.position() - since.position()).norm() >= MOVED_M
        || crate::geometry::normalize_angle(pose.theta - since.theta).abs() >= TURNED_RAD;
    // Flicker: above the floor for one step between two at it.
    let [before, last] = beam.previous;
    if step > 2 && near_floor(r) && near_floor(before) {
        let flickered = if near_floor(last) { 0.0 } else { 1.0 };
        flicker.seen += 1;
        let rate = (1.0 / flicker.seen as f64).max(FLICKER_RATE);
        flicker.share += rate * (flickered - flicker.share);
    }
    beam.previous = [last, r];
    let noisy = flicker.share >= FLICKER_SHARE && reading.sd >= NOISY_COUNTS;
    noisy && count >= needed && moved
}
