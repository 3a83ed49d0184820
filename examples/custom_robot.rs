//! A robot written outside sobot, driven by sobot's supervisor, with no
//! simulator: the shape of a real robot's firmware.
//!
//! `ToyBot` implements the three HAL traits by hand. Here its "hardware" is
//! a few lines of kinematics and a wall it measures analytically; on a
//! real robot the same three methods would talk to motor drivers and ADCs.
//! The supervisor neither knows nor cares.
//!
//! Runs without the simulator: `cargo run --no-default-features --example custom_robot`.

use sobot::geometry::Pose;
use sobot::hal::{ErrorType, ProximitySensors, RobotDescription, WheelDrive, WheelEncoders};
use sobot::supervisor::{State, Supervisor};

/// What can go wrong on this robot's bus.
#[derive(Debug)]
enum ToyError {}

/// A differential robot with the Khepera III's geometry, in front of a
/// thin wall along x = 0.6 from y = -0.2 to y = 0.2 that its sensors can see
/// (it has no body to collide with: a toy).
struct ToyBot {
    spec: RobotDescription,
    pose: Pose,
    rates: [f64; 2],
    revolutions: [f64; 2],
}

impl ErrorType for ToyBot {
    type Error = ToyError;
}

impl ProximitySensors for ToyBot {
    fn read_proximity_sensors(&mut self, readings: &mut [u32]) -> Result<(), ToyError> {
        const WALL_X: f64 = 0.6;
        const WALL_Y: (f64, f64) = (-0.2, 0.2);
        for (slot, sensor) in readings.iter_mut().zip(&self.spec.sensors) {
            let mount = self
                .pose
                .compose(&Pose::new(sensor.x_m, sensor.y_m, sensor.heading_rad));
            // Distance along the beam to the wall, if the beam points at it and reaches it.
            let c = mount.theta.cos();
            let d = (WALL_X - mount.x) / c;
            let y = mount.y + d * mount.theta.sin();
            let on_wall = c.abs() > 1e-9 && (WALL_Y.0..=WALL_Y.1).contains(&y);
            let hit = (on_wall && d >= 0.0 && d <= sensor.response.max_range_m()).then_some(d);
            *slot = sensor.response.reading(hit);
        }
        Ok(())
    }
}

impl WheelEncoders for ToyBot {
    fn read_wheel_encoders(&mut self) -> Result<[i64; 2], ToyError> {
        let n = self.spec.ticks_per_revolution as f64;
        Ok(self.revolutions.map(|r| (r * n) as i64))
    }
}

impl WheelDrive for ToyBot {
    fn set_wheel_drive_rates(&mut self, left: f64, right: f64) -> Result<(), ToyError> {
        self.rates = [left, right].map(|r| r.min(self.spec.max_wheel_rate_rad_s));
        Ok(())
    }
}

impl ToyBot {
    /// The motors turn for `dt` seconds.
    fn advance(&mut self, dt: f64) {
        let r = self.spec.wheel_radius_m;
        let angles = self.rates.map(|w| w * dt);
        for (rev, a) in self.revolutions.iter_mut().zip(angles) {
            *rev += a / std::f64::consts::TAU;
        }
        self.pose = self
            .pose
            .drive(r * angles[0], r * angles[1], self.spec.wheel_base_m);
    }
}

fn main() {
    let spec = RobotDescription::khepera_iii();
    let goal = [1.2, 0.0];
    let mut supervisor = Supervisor::new(&spec, Pose::default(), goal);
    let mut bot = ToyBot {
        spec,
        pose: Pose::default(),
        rates: [0.0; 2],
        revolutions: [0.0; 2],
    };
    let dt = 0.05;
    let mut last = State::GoToGoal;
    for step in 1..=400 {
        bot.advance(dt);
        let report = match supervisor.control_loop(&mut bot, dt) {
            Ok(report) => report,
            Err(e) => {
                println!("step {step}: stopped: {e}");
                return;
            }
        };
        if report.state != last {
            println!(
                "step {step}: {last} -> {} at ({:.3}, {:.3})",
                report.state, bot.pose.x, bot.pose.y
            );
            last = report.state;
        }
        if report.state == State::AtGoal {
            let est = supervisor.estimated_pose();
            println!(
                "reached the goal after {step} steps; odometry says ({:.3}, {:.3})",
                est.x, est.y
            );
            return;
        }
    }
    println!(
        "gave up after 400 steps at ({:.3}, {:.3})",
        bot.pose.x, bot.pose.y
    );
}
