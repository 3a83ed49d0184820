//! The fault monitor as a layer: a brain with the monitor between it and
//! the robot.

use super::FaultMonitor;
use crate::brain::{
    Annotation, Brain, BrainError, BrainHardware, BrainRobot, HardwareError, StateInfo, StepReport,
};
use crate::geometry::Pose;
use crate::hal::{ErrorType, ProximitySensors, RangeSensors, WheelDrive, WheelEncoders};

/// A brain with a fault monitor between it and the robot.
#[derive(Debug)]
pub struct FaultMonitored<B> {
    inner: B,
    monitor: FaultMonitor,
}

impl<B> FaultMonitored<B> {
    /// `inner`, watched by `monitor`.
    pub fn new(inner: B, monitor: FaultMonitor) -> Self {
        FaultMonitored { inner, monitor }
    }

    /// The brain it wraps.
    pub fn inner(&self) -> &B {
        &self.inner
    }

    /// The monitor.
    pub fn monitor(&self) -> &FaultMonitor {
        &self.monitor
    }
}

/// The robot the wrapped brain drives: the real one, watched.
struct Watched<'m, 'r, 'a> {
    robot: &'r mut BrainRobot<'a>,
    monitor: &'m mut FaultMonitor,
}

impl ErrorType for Watched<'_, '_, '_> {
    type Error = HardwareError;
}

impl ProximitySensors for Watched<'_, '_, '_> {
    fn read_proximity_sensors(&mut self, readings: &mut [u32]) -> Result<(), HardwareError> {
        self.robot.read_proximity_sensors(readings)?;
        self.monitor.observe_readings(readings);
        Ok(())
    }
}

impl BrainHardware for Watched<'_, '_, '_> {
    fn range_sensors(&mut self) -> Option<&mut dyn RangeSensors<Error = HardwareError>> {
        self.robot.range_sensors()
    }
}

impl WheelEncoders for Watched<'_, '_, '_> {
    fn read_wheel_encoders(&mut self) -> Result<[i64; 2], HardwareError> {
        let ticks = self.robot.read_wheel_encoders()?;
        self.monitor.observe_ticks(ticks);
        Ok(ticks)
    }
}

impl WheelDrive for Watched<'_, '_, '_> {
    fn set_wheel_drive_rates(&mut self, left: f64, right: f64) -> Result<(), HardwareError> {
        self.monitor.check();
        if self.monitor.failure.is_some() {
            return self.robot.set_wheel_drive_rates(0.0, 0.0);
        }
        self.monitor.observe_command(left, right);
        self.robot.set_wheel_drive_rates(left, right)
    }
}

impl<B: Brain> Brain for FaultMonitored<B> {
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError> {
        if let Some(failure) = self.monitor.failure {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(BrainError::Fault(failure.to_string()));
        }
        let mut watched = Watched {
            robot,
            monitor: &mut self.monitor,
        };
        let report = self.inner.step(&mut watched, dt_s)?;
        self.monitor.check();
        match self.monitor.failure {
            Some(failure) => {
                let _ = robot.set_wheel_drive_rates(0.0, 0.0);
                Err(BrainError::Fault(failure.to_string()))
            }
            None => Ok(report),
        }
    }

    fn state(&self) -> &'static str {
        self.inner.state()
    }

    fn states(&self) -> &'static [StateInfo] {
        self.inner.states()
    }

    fn estimated_pose(&self) -> Option<Pose> {
        self.inner.estimated_pose()
    }

    fn unreachable_reason(&self) -> Option<&str> {
        self.inner.unreachable_reason()
    }

    fn annotations(&self, out: &mut Vec<Annotation>) {
        self.inner.annotations(out);
    }
}
