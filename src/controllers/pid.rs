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
        let (integral, derivative) = if dt > 0.0 {
            (self.integral + error * dt, (error - self.prev_error) / dt)
        } else {
            (self.integral, 0.0)
        };
        let out = self.kp * error + self.ki * integral + self.kd * derivative;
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
}
