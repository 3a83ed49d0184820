//! What a robot's body is: geometry, sensors, wheels and limits, as plain
//! data. A different robot is a different description: the Khepera III of
//! the reference simulator and the Khepera IV are built in (their numbers
//! and sources are in `docs/robots.md`).

use super::response::{IrResponse, LookupResponse, SensorResponse};
use super::DescriptionError;

/// Where a proximity sensor sits on the robot and what it measures.
#[derive(Debug, Clone, PartialEq)]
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

/// Where an ultrasonic range sensor (a sonar) sits on the robot and what
/// it measures: the distance to the nearest object anywhere in its beam,
/// a cone of `beam_width_rad` about its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangerPlacement {
    /// Position in the robot frame (m, +x forward, +y left).
    pub x_m: f64,
    /// Position in the robot frame (m).
    pub y_m: f64,
    /// Direction the beam's axis points in, in the robot frame (rad).
    pub heading_rad: f64,
    /// Closer than this the echo comes back before the sensor listens: a
    /// nearer object reads as this distance (m).
    pub min_range_m: f64,
    /// Beyond this nothing comes back: the sensor reports nothing in range (m).
    pub max_range_m: f64,
    /// The full width of the beam (rad), centred on the heading.
    pub beam_width_rad: f64,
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
    /// The ultrasonic range sensors, in reading order; empty on a robot
    /// without sonar (the Khepera III).
    pub rangers: Vec<RangerPlacement>,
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

/// How many corners [`round_body`] gives a round robot's outline.
pub const ROUND_BODY_CORNERS: usize = 32;

/// The outline of a round body of `radius_m`: a regular polygon of
/// [`ROUND_BODY_CORNERS`] corners on the circle, the first straight ahead
/// (+x). Its sides lie within 0.5% of the radius inside the circle.
pub fn round_body(radius_m: f64) -> Vec<[f64; 2]> {
    (0..ROUND_BODY_CORNERS)
        .map(|k| {
            let a = k as f64 * core::f64::consts::TAU / ROUND_BODY_CORNERS as f64;
            [radius_m * a.cos(), radius_m * a.sin()]
        })
        .collect()
}

/// The Khepera IV's body radius (m), as ARGoS models it.
pub const KHEPERA_IV_BODY_RADIUS_M: f64 = 0.0704;

/// The Khepera IV's eight infrared sensors, in K-Team's order (rear left
/// round to rear): `(x, y, heading in degrees)`, as Webots places them.
pub const KHEPERA_IV_IR_SENSORS: [(f64, f64, f64); 8] = [
    (-0.0495, 0.0495, 135.0),
    (0.0, 0.07, 90.0),
    (0.0495, 0.0495, 45.0),
    (0.07, 0.0, 0.0),
    (0.0495, -0.0495, -45.0),
    (0.0, -0.07, -90.0),
    (-0.0495, -0.0495, -135.0),
    (-0.07, 0.0, 180.0),
];

/// The Khepera IV's five ultrasonic sensors, in K-Team's order (left to
/// right): `(x, y, heading in degrees)`, as Webots places them.
pub const KHEPERA_IV_RANGERS: [(f64, f64, f64); 5] = [
    (0.0, 0.07, 90.0),
    (0.05, 0.05, 45.0),
    (0.07, 0.0, 0.0),
    (0.05, -0.05, -45.0),
    (0.0, -0.07, -90.0),
];

impl RobotDescription {
    /// The K-Team Khepera IV: a round body, eight infrared sensors read
    /// through Webots' lookup table and five ultrasonic rangers of
    /// 0.25-2 m. Where the public sources disagree (the encoder resolution,
    /// the top speed) `docs/robots.md` says which was chosen and why.
    pub fn khepera_iv() -> Self {
        let ir = SensorResponse::Lookup(LookupResponse::khepera_iv_infrared());
        let sensors = KHEPERA_IV_IR_SENSORS
            .iter()
            .map(|&(x_m, y_m, deg)| SensorPlacement {
                x_m,
                y_m,
                heading_rad: deg.to_radians(),
                response: ir.clone(),
            })
            .collect();
        let rangers = KHEPERA_IV_RANGERS
            .iter()
            .map(|&(x_m, y_m, deg)| RangerPlacement {
                x_m,
                y_m,
                heading_rad: deg.to_radians(),
                min_range_m: 0.25,
                max_range_m: 2.0,
                beam_width_rad: 30f64.to_radians(),
            })
            .collect();
        RobotDescription {
            name: "Khepera IV".to_string(),
            body: round_body(KHEPERA_IV_BODY_RADIUS_M),
            wheel_radius_m: 0.021,
            wheel_base_m: 0.1054,
            ticks_per_revolution: 19459,
            max_wheel_rate_rad_s: 47.61,
            sensors,
            rangers,
            max_speed_m_s: 0.2,
            max_turn_rate_rad_s: 1.4462,
        }
    }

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
            rangers: Vec::new(),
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

    /// Half the body's width across its direction of travel: the largest
    /// sideways distance of any body vertex from the robot's centre line (m).
    pub fn half_width_m(&self) -> f64 {
        self.body.iter().map(|p| p[1].abs()).fold(0.0, f64::max)
    }

    /// The radius of the body when it is round: when the outline is
    /// exactly [`round_body`] of its first corner's distance.
    pub fn round_body_radius_m(&self) -> Option<f64> {
        let first = self.body.first()?;
        (first[1] == 0.0 && self.body == round_body(first[0])).then_some(first[0])
    }

    /// Checks what the simulator and supervisor rely on: a convex body of
    /// at least three points, positive wheel geometry and limits, finite
    /// numbers, at least one proximity sensor, and rangers with a range
    /// of `0 <= min < max` and a beam narrower than a half turn.
    ///
    /// # Errors
    /// [`DescriptionError`]: a sentence saying which field is wrong.
    pub fn validate(&self) -> Result<(), DescriptionError> {
        self.problem().map_err(DescriptionError)
    }

    /// What [`RobotDescription::validate`] finds wrong, if anything.
    fn problem(&self) -> Result<(), String> {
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
        for (i, r) in self.rangers.iter().enumerate() {
            r.check().map_err(|e| format!("ranger {i}: {e}"))?;
        }
        if !crate::geometry::is_convex(&self.body) {
            return Err("the body must be a convex polygon of at least three points".into());
        }
        Ok(())
    }
}

impl RangerPlacement {
    /// Checks the ranger: a finite placement, a range of `0 <= min < max`
    /// and a beam width in `[0, π)`.
    ///
    /// # Errors
    /// [`DescriptionError`]: a sentence saying what is wrong.
    pub fn check(&self) -> Result<(), DescriptionError> {
        self.problem().map_err(DescriptionError)
    }

    /// What [`RangerPlacement::check`] finds wrong, if anything.
    fn problem(&self) -> Result<(), String> {
        let (min, max, width) = (self.min_range_m, self.max_range_m, self.beam_width_rad);
        if !(self.x_m.is_finite() && self.y_m.is_finite() && self.heading_rad.is_finite()) {
            Err("has a non-finite placement".into())
        } else if !(min.is_finite() && max.is_finite() && 0.0 <= min && min < max) {
            Err(format!(
                "range must satisfy 0 <= min < max, not {min}..{max}"
            ))
        } else if !(width.is_finite() && (0.0..core::f64::consts::PI).contains(&width)) {
            Err(format!(
                "the beam width must lie in [0, π) rad, not {width}"
            ))
        } else {
            Ok(())
        }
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
    fn khepera_iv_is_round_with_eight_ir_sensors_and_five_rangers() {
        let k = RobotDescription::khepera_iv();
        assert_eq!(k.validate(), Ok(()));
        assert_eq!(k.round_body_radius_m(), Some(KHEPERA_IV_BODY_RADIUS_M));
        assert!((k.body_radius_m() - 0.0704).abs() < 1e-12);
        let degrees = |h: f64| h.to_degrees().round();
        let ir: Vec<f64> = k.sensors.iter().map(|s| degrees(s.heading_rad)).collect();
        assert_eq!(ir, [135.0, 90.0, 45.0, 0.0, -45.0, -90.0, -135.0, 180.0]);
        let us: Vec<f64> = k.rangers.iter().map(|r| degrees(r.heading_rad)).collect();
        assert_eq!(us, [90.0, 45.0, 0.0, -45.0, -90.0]);
        // Every sensor sits on the rim, within a millimetre of the body's edge.
        for (x, y) in k
            .sensors
            .iter()
            .map(|s| (s.x_m, s.y_m))
            .chain(k.rangers.iter().map(|r| (r.x_m, r.y_m)))
        {
            assert!((x.hypot(y) - 0.0704).abs() < 1e-3, "({x}, {y})");
        }
        assert_eq!(RobotDescription::khepera_iii().round_body_radius_m(), None);
    }

    #[test]
    fn bad_rangers_are_refused() {
        let mut k = RobotDescription::khepera_iv();
        k.rangers[2].min_range_m = 3.0;
        assert_eq!(
            k.validate(),
            Err(DescriptionError(
                "ranger 2: range must satisfy 0 <= min < max, not 3..2".into()
            ))
        );
        let mut k = RobotDescription::khepera_iv();
        k.rangers[0].beam_width_rad = 4.0;
        assert!(k
            .validate()
            .unwrap_err()
            .0
            .starts_with("ranger 0: the beam width"));
        k.rangers[0].beam_width_rad = 0.0;
        k.rangers[0].y_m = f64::NAN;
        assert!(k.validate().unwrap_err().0.contains("non-finite"));
    }
}
