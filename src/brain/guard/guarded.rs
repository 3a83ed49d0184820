//! The clearance guard as a layer: a brain with the guard between it and
//! the wheels, and the robot the wrapped brain drives.

use super::{ClearanceGuard, Intervention};
use crate::brain::{
    Annotation, Brain, BrainError, BrainHardware, BrainRobot, Frame, HardwareError, Importance,
    Shape, StateInfo, StepReport, Style,
};
use crate::controllers::Command;
use crate::geometry::Pose;
use crate::hal::{ErrorType, ProximitySensors, RangeSensors, WheelDrive, WheelEncoders};

/// A brain with a clearance guard between it and the wheels.
#[derive(Debug)]
pub struct Guarded<B> {
    inner: B,
    guard: ClearanceGuard,
    last: Option<Intervention>,
    interventions: u64,
}

impl<B> Guarded<B> {
    /// `inner`, guarded by `guard`.
    pub fn new(inner: B, guard: ClearanceGuard) -> Self {
        Guarded {
            inner,
            guard,
            last: None,
            interventions: 0,
        }
    }

    /// The brain it wraps.
    pub fn inner(&self) -> &B {
        &self.inner
    }

    /// The guard.
    pub fn guard(&self) -> &ClearanceGuard {
        &self.guard
    }

    /// What the guard did to the last command, if it had to limit it.
    pub fn last_intervention(&self) -> Option<Intervention> {
        self.last
    }

    /// How many commands the guard has limited so far.
    pub fn interventions(&self) -> u64 {
        self.interventions
    }
}

/// The robot the wrapped brain drives: the real one, with the guard on
/// the wheel command.
struct Shielded<'g, 'r, 'a> {
    robot: &'r mut BrainRobot<'a>,
    guard: &'g mut ClearanceGuard,
    /// Whether the brain read the sensors this step.
    read: bool,
    /// The command sent, and what the guard did to it.
    sent: Option<(Command, Option<Intervention>)>,
}

impl ErrorType for Shielded<'_, '_, '_> {
    type Error = HardwareError;
}

impl ProximitySensors for Shielded<'_, '_, '_> {
    fn read_proximity_sensors(&mut self, readings: &mut [u32]) -> Result<(), HardwareError> {
        self.robot.read_proximity_sensors(readings)?;
        self.guard.observe(readings);
        self.read = true;
        Ok(())
    }
}

impl BrainHardware for Shielded<'_, '_, '_> {
    /// The robot's rangers, untouched: the guard watches the IR only.
    fn range_sensors(&mut self) -> Option<&mut dyn RangeSensors<Error = HardwareError>> {
        self.robot.range_sensors()
    }
}

impl WheelEncoders for Shielded<'_, '_, '_> {
    fn read_wheel_encoders(&mut self) -> Result<[i64; 2], HardwareError> {
        self.robot.read_wheel_encoders()
    }
}

impl WheelDrive for Shielded<'_, '_, '_> {
    fn set_wheel_drive_rates(&mut self, left: f64, right: f64) -> Result<(), HardwareError> {
        if !self.read {
            // A brain that drives without looking: the guard looks for it.
            let mut readings = core::mem::take(&mut self.guard.readings);
            let read = self.robot.read_proximity_sensors(&mut readings);
            if read.is_ok() {
                self.guard.observe(&readings);
            }
            self.guard.readings = readings;
            read?;
            self.read = true;
        }
        let asked = self.guard.to_command([left, right]);
        let (allowed, intervention) = self.guard.limit(asked);
        let scale = intervention.map_or(1.0, |i| i.scale);
        self.sent = Some((allowed, intervention));
        self.robot
            .set_wheel_drive_rates(left * scale, right * scale)
    }
}

impl<B: Brain> Brain for Guarded<B> {
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError> {
        let mut shielded = Shielded {
            robot,
            guard: &mut self.guard,
            read: false,
            sent: None,
        };
        let report = self.inner.step(&mut shielded, dt_s);
        let sent = shielded.sent;
        self.last = sent.and_then(|(_, i)| i);
        self.interventions += self.last.is_some() as u64;
        let mut report = report?;
        if let (Some(_), Some((allowed, _))) = (report.command, sent) {
            report.command = Some(allowed);
        }
        Ok(report)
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
        if let Some(i) = self.last {
            out.push(Annotation {
                frame: Frame::Robot,
                shape: Shape::Point([i.nearest.x, i.nearest.y]),
                style: Style {
                    color: [220, 20, 60],
                    width_px: 5.0,
                    dashed: false,
                },
                importance: Importance::Primary,
                label: format!("guard: speed cut to {:.0}%", i.scale * 100.0).into(),
            });
        }
    }
}
