//! A PID controller on an error signal, with time passed in.

/// A PID controller. Time is passed in, never read from a clock, so runs
/// are deterministic.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain.
    pub kd: f64,
    integral: f64,
    prev_error: f64,
    prev_time_s: f64,
}

impl Pid {
    /// A controller with the given gains, at rest at time 0.
    pub fn new(kp: f64, ki: f64, kd: f64) -> Self {
        Pid {
            kp,
            ki,
            kd,
            integral: 0.0,
            prev_error: 0.0,
            prev_time_s: 0.0,
        }
    }

    /// The output for `error` at time `now_s` (s). The integral and
    /// derivative use the time since the previous update; two updates at
    /// the same instant leave them out rather than divide by zero.
    pub fn update(&mut self, error: f64, now_s: f64) -> f64 {
        let dt = now_s - self.prev_time_s;
        let (integral, derivative_term) = if dt > 0.0 {
            let change = error - self.prev_error;
            let term = if self.kd.to_bits() == 0 && change.abs() <= dt * 1e300 {
                // kD = +0 and a finite derivative: kD · (change / dt) is a
                // zero with the sign of `change`, without the division.
                0.0 * change
            } else {
                self.kd * (change / dt)
            };
            (self.integral + error * dt, term)
        } else {
            (self.integral, self.kd * 0.0)
        };
        let out = self.kp * error + self.ki * integral + derivative_term;
        self.integral = integral;
        self.prev_error = error;
        self.prev_time_s = now_s;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_only_is_kp_times_error() {
        let mut pid = Pid::new(5.0, 0.0, 0.0);
        assert_eq!(pid.update(0.5, 0.05), 2.5);
        assert_eq!(pid.update(-0.2, 0.10), -1.0);
    }

    #[test]
    fn integral_and_derivative_use_elapsed_time() {
        let mut pid = Pid::new(0.0, 1.0, 0.0);
        pid.update(2.0, 0.5);
        assert!((pid.update(2.0, 1.0) - 2.0).abs() < 1e-12);
        let mut pid = Pid::new(0.0, 0.0, 1.0);
        pid.update(1.0, 0.5);
        assert!((pid.update(2.0, 1.0) - 2.0).abs() < 1e-12);
        assert_eq!(pid.update(3.0, 1.0), 0.0);
    }

    #[test]
    fn no_derivative_gain_gives_the_same_bits_as_multiplying_by_zero() {
        // The sign of a zero output survives as if kD · derivative were added.
        for (e0, e1) in [
            (0.0, -0.0),
            (1.0, -0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (2.0, 2.0),
        ] {
            let mut pid = Pid::new(1.0, 0.0, 0.0);
            pid.update(e0, 0.5);
            let out = pid.update(e1, 1.0);
            let expected = 1.0 * e1 + 0.0 * (0.0 + e0 * 0.5 + e1 * 0.5) + 0.0 * ((e1 - e0) / 0.5);
            assert_eq!(out.to_bits(), expected.to_bits(), "{e0} -> {e1}");
        }
        // A derivative too large for a double still makes 0 · ∞ = NaN.
        let mut pid = Pid::new(1.0, 0.0, 0.0);
        pid.update(-1e300, 1e-300);
        assert!(pid.update(1e300, 2e-300).is_nan());
    }
}
