//! The brain interface: what any robot controller implements so that the
//! run loop, the batch, the plots, the CSV and the GIF can drive it and
//! show it without knowing which brain it is.
//!
//! A [`Brain`] gets what a real robot has — its sensor readings and encoder
//! ticks through the [HAL](crate::hal), its body description and its goal
//! (in a [`BrainSetup`]) — and nothing of the world. Each control step it
//! reads the robot, decides and sets the wheel rates; between steps it can
//! be asked which state it is in, where it believes it is, and what it
//! would like drawn ([`Annotation`]s).
//!
//! A brain with settings is made by a [`BrainKind`], which declares its
//! parameters ([`ParamSpec`]: key, default, bounds, unit, meaning) and
//! builds brains from a [`BrainConfig`] (a kind and a value for every
//! parameter). The built-in kinds are listed by
//! [`brains::builtin_kinds`](crate::brains::builtin_kinds); a brain
//! written in another crate implements the same two traits.
//!
//! ```
//! use sobot::brain::{BrainConfig, BrainSetup};
//! use sobot::geometry::Pose;
//! use sobot::hal::RobotDescription;
//!
//! let robot = RobotDescription::khepera_iii();
//! let mut config = BrainConfig::classic();
//! config.set("go_to_goal.kp", 4.0).unwrap();
//! let brain = config.build(&BrainSetup {
//!     robot: &robot,
//!     start: Pose::default(),
//!     goal: [1.0, 0.0],
//! });
//! assert_eq!(brain.state(), "GO_TO_GOAL");
//! ```

mod annotation;
mod classic;
mod fault_monitor;
#[cfg(feature = "sim")]
mod file;
pub(crate) mod guard;
mod params;
pub(crate) mod reading_floor;

pub use annotation::{Annotation, Frame, Importance, Shape, Style};
pub use classic::{Classic, ClassicBrain};
pub use fault_monitor::{Failure, FaultMonitor, FaultMonitored};
#[cfg(feature = "sim")]
pub use file::{apply_setting, brain_file_text, load_brain_file, parse_brain, BrainFileError};
pub use guard::{ClearanceGuard, GuardSettings, Guarded, Intervention};
pub use params::{BrainConfig, BrainKind, ParamError, ParamSpec};

use crate::controllers::Command;
use crate::geometry::Pose;
use crate::hal::{
    ErrorType, ProximitySensors, RangeSensors, Robot, RobotDescription, WheelDrive, WheelEncoders,
};

/// A robot's hardware error as a brain sees it: the robot's own error,
/// described. (A brain drives robots of any error type, so the error
/// reaches it as text.)
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HardwareError(pub String);

impl core::fmt::Display for HardwareError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for HardwareError {}

/// The robot a brain drives: the HAL traits with errors as [`HardwareError`],
/// and its sonar where it has one ([`BrainHardware::range_sensors`]).
/// Wrap any [`Robot`] in [`AnyRobot`] to get one, or a robot with
/// [`RangeSensors`] in [`AnyRangingRobot`].
pub type BrainRobot<'a> = dyn BrainHardware + 'a;

/// What a brain can ask of its robot beyond the [`Robot`] traits: the
/// capabilities not every robot has, each `None` unless the robot
/// provides it.
pub trait BrainHardware: Robot<Error = HardwareError> {
    /// The robot's ultrasonic rangers, in the order of its description's
    /// `rangers`; `None` (the default) for a robot without them.
    fn range_sensors(&mut self) -> Option<&mut dyn RangeSensors<Error = HardwareError>> {
        None
    }
}

/// Any [`Robot`] seen through [`BrainRobot`]: its errors become
/// [`HardwareError`]s (their `Debug` text). It offers no rangers; wrap a
/// robot that has them in [`AnyRangingRobot`].
#[derive(Debug)]
pub struct AnyRobot<R>(pub R);

impl<R: Robot> BrainHardware for AnyRobot<R> {}

/// Any [`Robot`] with [`RangeSensors`] seen through [`BrainRobot`], its
/// rangers offered by [`BrainHardware::range_sensors`]; errors become
/// [`HardwareError`]s as in [`AnyRobot`].
#[derive(Debug)]
pub struct AnyRangingRobot<R>(pub R);

impl<R: Robot + RangeSensors> BrainHardware for AnyRangingRobot<R> {
    fn range_sensors(&mut self) -> Option<&mut dyn RangeSensors<Error = HardwareError>> {
        Some(self)
    }
}

impl<R: RangeSensors> RangeSensors for AnyRangingRobot<R> {
    fn read_ranges(&mut self, ranges_m: &mut [f64]) -> Result<(), HardwareError> {
        self.0.read_ranges(ranges_m).map_err(described)
    }
}

/// The three [`Robot`] traits of a wrapper `$wrapper(R)`, each call passed
/// to `R` and its error described as a [`HardwareError`].
macro_rules! described_robot {
    ($wrapper:ident) => {
        impl<R: ErrorType> ErrorType for $wrapper<R> {
            type Error = HardwareError;
        }

        impl<R: ProximitySensors> ProximitySensors for $wrapper<R> {
            fn read_proximity_sensors(
                &mut self,
                readings: &mut [u32],
            ) -> Result<(), HardwareError> {
                self.0.read_proximity_sensors(readings).map_err(described)
            }
        }

        impl<R: WheelEncoders> WheelEncoders for $wrapper<R> {
            fn read_wheel_encoders(&mut self) -> Result<[i64; 2], HardwareError> {
                self.0.read_wheel_encoders().map_err(described)
            }
        }

        impl<R: WheelDrive> WheelDrive for $wrapper<R> {
            fn set_wheel_drive_rates(
                &mut self,
                left_rad_s: f64,
                right_rad_s: f64,
            ) -> Result<(), HardwareError> {
                self.0
                    .set_wheel_drive_rates(left_rad_s, right_rad_s)
                    .map_err(described)
            }
        }
    };
}

described_robot!(AnyRobot);
described_robot!(AnyRangingRobot);

fn described<E: core::fmt::Debug>(e: E) -> HardwareError {
    HardwareError(format!("{e:?}"))
}

/// What a brain is given when it is made: what a real robot knows.
#[derive(Debug, Clone, Copy)]
pub struct BrainSetup<'a> {
    /// The robot's body, sensors, wheels and limits.
    pub robot: &'a RobotDescription,
    /// Where the robot believes it starts (the frame its odometry counts in).
    pub start: Pose,
    /// The goal, in the same frame (m).
    pub goal: [f64; 2],
}

/// Where a brain stands after a control step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Still on its way.
    Driving,
    /// It believes it has reached the goal; it has stopped.
    AtGoal,
    /// It has concluded that the goal cannot be reached; it has stopped.
    Unreachable,
}

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Where the brain stands now.
    pub status: Status,
    /// The unicycle command sent this step, after the brain's limits; `None`
    /// when nothing was sent to the wheels.
    pub command: Option<Command>,
}

/// Why a control step failed. The brain has tried to stop the wheels.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BrainError {
    /// The robot's hardware failed.
    #[error("robot hardware error: {0}")]
    Hardware(HardwareError),
    /// The brain could not go on: a non-finite command, an impossible
    /// reading, a broken invariant. The text says which.
    #[error("{0}")]
    Fault(String),
}

/// The name, legend label and colour of one of a brain's states, for the
/// CSV's `state` column and the pictures' colours and legends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateInfo {
    /// As in the CSV, e.g. `GO_TO_GOAL`.
    pub name: &'static str,
    /// As in a legend, e.g. `go to goal`.
    pub label: &'static str,
    /// Its colour in plots and animations (RGB).
    pub color: [u8; 3],
}

/// A robot's brain: one control step at a time, through the HAL only.
pub trait Brain: Send {
    /// Runs one control step of `dt_s` seconds: read the sensors and
    /// encoders, decide, set the wheel rates. Once the status is
    /// [`Status::AtGoal`] or [`Status::Unreachable`], later steps send
    /// nothing.
    ///
    /// # Errors
    /// [`BrainError`] when the hardware fails or the brain cannot go on; it
    /// has asked the wheels to stop.
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError>;

    /// The name of the state it is in: one of [`Brain::states`].
    fn state(&self) -> &'static str;

    /// Every state it can be in, in legend order.
    fn states(&self) -> &'static [StateInfo];

    /// Where it believes the robot is (its odometry), if it keeps track.
    fn estimated_pose(&self) -> Option<Pose> {
        None
    }

    /// What it would like drawn now, appended to `out`: headings, points,
    /// its map and plan. The default draws nothing.
    fn annotations(&self, out: &mut Vec<Annotation>) {
        let _ = out;
    }

    /// Why it concluded that the goal cannot be reached, once it has
    /// reported [`Status::Unreachable`] (a sentence for the run's
    /// summary); `None` if it does not say. The default says nothing.
    fn unreachable_reason(&self) -> Option<&str> {
        None
    }
}

/// A boxed brain is a brain, so that a guard can wrap what a
/// [`BrainConfig`] builds.
impl<B: Brain + ?Sized> Brain for Box<B> {
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError> {
        (**self).step(robot, dt_s)
    }

    fn state(&self) -> &'static str {
        (**self).state()
    }

    fn states(&self) -> &'static [StateInfo] {
        (**self).states()
    }

    fn estimated_pose(&self) -> Option<Pose> {
        (**self).estimated_pose()
    }

    fn unreachable_reason(&self) -> Option<&str> {
        (**self).unreachable_reason()
    }

    fn annotations(&self, out: &mut Vec<Annotation>) {
        (**self).annotations(out)
    }
}

/// The colour of state `name` among `states`; grey for a name not listed.
pub fn state_color(states: &[StateInfo], name: &str) -> [u8; 3] {
    states
        .iter()
        .find(|s| s.name == name)
        .map_or([128, 128, 128], |s| s.color)
}
