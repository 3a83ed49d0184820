//! Why a control loop could not command the wheels.

use crate::controllers::Command;
use core::fmt;

/// Why a control loop could not command the wheels.
#[derive(Debug, Clone, PartialEq)]
pub enum SupervisorError<E> {
    /// Reading a sensor or encoder, or setting the drive, failed. The
    /// supervisor has tried to stop the wheels (a failed drive command is
    /// followed by a stop request).
    Hardware(E),
    /// A controller produced a non-finite command (e.g. from a non-finite
    /// sensor distance). The wheels were told to stop instead.
    NonFiniteCommand(Command),
    /// A sensor reported a reading its response curve cannot produce (an
    /// infrared reading below the "nothing in range" floor, say): a broken
    /// sensor or bus. The wheels were told to stop.
    ImplausibleReading {
        /// Which sensor (index in the robot description).
        sensor: usize,
        /// What it read.
        reading: u32,
    },
}

impl<E: fmt::Debug> fmt::Display for SupervisorError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SupervisorError::Hardware(e) => write!(f, "robot hardware error: {e:?}"),
            SupervisorError::NonFiniteCommand(c) => write!(
                f,
                "controller produced a non-finite command (v = {}, omega = {}); wheels stopped",
                c.v_m_s, c.omega_rad_s
            ),
            SupervisorError::ImplausibleReading { sensor, reading } => write!(
                f,
                "sensor {sensor} read {reading}, which it cannot produce; wheels stopped"
            ),
        }
    }
}

impl<E: fmt::Debug> std::error::Error for SupervisorError<E> {}
