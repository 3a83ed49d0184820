//! The encoder rule: an encoder that stops counting while its wheel is
//! driven and the other wheel's encoder counts.

use super::{CONFIRM_STEPS, TURNING_RAD_S};

/// What the monitor keeps of the wheels: the last counts, the last
/// command, and the steps each wheel has not counted while driven.
#[derive(Debug, Clone, Default)]
pub(super) struct EncoderWatch {
    ticks: Option<[i64; 2]>,
    still: [u32; 2],
    /// The last wheel command (rad/s).
    command: [f64; 2],
}

impl EncoderWatch {
    /// Folds in this step's counts; returns the first wheel (0 left, 1
    /// right) whose encoder has not counted on [`CONFIRM_STEPS`] steps
    /// running while the wheel was commanded at [`TURNING_RAD_S`] or more
    /// and the other encoder counted.
    pub(super) fn counted(&mut self, ticks: [i64; 2]) -> Option<usize> {
        let mut stopped = None;
        if let Some(before) = self.ticks {
            let counted = [ticks[0] != before[0], ticks[1] != before[1]];
            for w in 0..2 {
                let driven = self.command[w].abs() >= TURNING_RAD_S;
                self.still[w] = if driven && !counted[w] && counted[1 - w] {
                    self.still[w] + 1
                } else {
                    0
                };
                if self.still[w] >= CONFIRM_STEPS && stopped.is_none() {
                    stopped = Some(w);
                }
            }
        }
        self.ticks = Some(ticks);
        stopped
    }

    /// Notes the wheel command sent (rad/s).
    pub(super) fn commanded(&mut self, left: f64, right: f64) {
        self.command = [left, right];
    }
}
