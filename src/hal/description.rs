//! What a robot's body is: geometry, sensors, wheels and limits, as plain
//! data. A different robot is a different description.

use super::response::{IrResponse, SensorResponse};

/// Where a proximity sensor sits on the robot and what it measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorPlacement {
    /// Position in the robot frame (m, +x forward, +y left).
    pub x_m: f64,
    /// Position in the robot frame (m).
    pub y_m: f64,
    /// Direction the sensor looks in, in the robot frame (rad, counter-clockwise from +x).
    pub heading_rad: f64,
    /// How a distance becomes a raw reading and back, with the sensor's range.
    pub response: SensorResponse,
}

/// A differential-drive robot's body: everything the simulator needs to
/// move and sense it, and everything the supervisor needs to interpret its
/// readings.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// A short name, e.g. `"Khepera III"`.
    pub name: String,
    /// The body outline, a convex polygon in the robot frame (m), either winding.
    pub body: Vec<[f64; 2]>,
    /// Wheel radius (m).
    pub wheel_radius_m: f64,
    /// Distance between the two wheels (m).
    pub wheel_base_m: f64,
    /// Encoder ticks per wheel revolution.
    pub ticks_per_revolution: u32,
    /// Upper limit the motors put on a wheel drive rate (rad/s). Only an
    /// upper clamp, as on the reference: negative rates pass unclamped.
    pub max_wheel_rate_rad_s: f64,
    /// The proximity sensors, in reading order.
    pub sensors: Vec<SensorPlacement>,
    /// The supervisor's translational speed limit (m/s).
    pub max_speed_m_s: f64,
    /// The supervisor's turn-rate limit (rad/s).
    pub max_turn_rate_rad_s: f64,
}

/// The Khepera III's body polygon (robot frame, m).
pub const KHEPERA_III_BODY: [[f64; 2]; 12] = [
    [-0.024, 0.064],
    [0.033, 0.064],
    [0.057, 0.043],
    [0.074, 0.010],
    [0.074, -0.010],
    [0.057, -0.043],
    [0.033, -0.064],
    [-0.025, -0.064],
    [-0.042, -0.043],
    [-0.048, -0.010],
    [-0.048, 0.010],
    [-0.042, 0.043],
];

/// The Khepera III's nine infrared sensors: `(x, y, heading in degrees)`.
pub const KHEPERA_III_IR_SENSORS: [(f64, f64, f64); 9] = [
    (-0.038, 0.048, 128.0),
    (0.019, 0.064, 75.0),
    (0.050, 0.050, 42.0),
    (0.070, 0.017, 13.0),
    (0.070, -0.017, -13.0),
    (0.050, -0.050, -42.0),
    (0.019, -0.064, -75.0),
    (-0.038, -0.048, -128.0),
    (-0.048, 0.000, 180.0),
];

impl RobotDescription {
    /// The K-Team Khepera III with the numbers of the reference simulator.
    pub fn khepera_iii() -> Self {
        let sensors = KHEPERA_III_IR_SENSORS
            .iter()
            .map(|&(x_m, y_m, deg)| SensorPlacement {
                x_m,
                y_m,
                heading_rad: deg.to_radians(),
                response: SensorResponse::Infrared(IrResponse::KHEPERA_III),
            })
            .collect();
        RobotDescription {
            name: "Khepera III".to_string(),
            body: KHEPERA_III_BODY.to_vec(),
            wheel_radius_m: 0.021,
            wheel_base_m: 0.0885,
            ticks_per_revolution: 2765,
            max_wheel_rate_rad_s: 15.0,
            sensors,
            max_speed_m_s: 0.3148,
            max_turn_rate_rad_s: 2.2763,
        }
    }

    /// The largest distance of any body vertex from the robot's centre (m).
    pub fn body_radius_m(&self) -> f64 {
        self.body
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max)
    }

    /// Checks what the simulator and supervisor rely on: a convex body of at least three points, positive wheel
    /// geometry and limits, finite numbers and at least one sensor.
    ///
    /// # Errors
    /// A sentence saying which field is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("wheel_radius_m", self.wheel_radius_m),
            ("wheel_base_m", self.wheel_base_m),
            ("max_wheel_rate_rad_s", self.max_wheel_rate_rad_s),
            ("max_speed_m_s", self.max_speed_m_s),
            ("max_turn_rate_rad_s", self.max_turn_rate_rad_s),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name} must be a positive number, not {value}"));
            }
        }
        if self.ticks_per_revolution == 0 {
            return Err("ticks_per_revolution must be positive".into());
        }
        if self.sensors.is_empty() {
            return Err("the robot needs at least one proximity sensor".into());
        }
        for (i, s) in self.sensors.iter().enumerate() {
            if !(s.x_m.is_finite() && s.y_m.is_finite() && s.heading_rad.is_finite()) {
                return Err(format!("sensor {i} has a non-finite placement"));
            }
            s.response
                .validate()
                .map_err(|e| format!("sensor {i}: {e}"))?;
        }
        if !crate::geometry::is_convex(&self.body) {
            return Err("the body must be a convex polygon of at least three points".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn khepera_iii_is_valid() {
        let k = RobotDescription::khepera_iii();
        assert_eq!(k.validate(), Ok(()));
        assert_eq!(k.sensors.len(), 9);
        assert!((k.body_radius_m() - 0.0753).abs() < 1e-3);
    }

    #[test]
    fn eight_ir_and_five_ultrasonic_sensors_are_expressible() {
        let mut robot = RobotDescription::khepera_iii();
        robot.sensors.truncate(8);
        for i in 0..5 {
            robot.sensors.push(SensorPlacement {
                x_m: 0.05,
                y_m: 0.0,
                heading_rad: (i as f64 - 2.0) * 0.5,
                response: SensorResponse::Linear(crate::hal::LinearResponse {
                    min_range_m: 0.02,
                    max_range_m: 3.0,
                    counts_per_m: 1000.0,
                }),
            });
        }
        assert_eq!(robot.validate(), Ok(()));
        assert_eq!(robot.sensors.len(), 13);
    }
}
