//! One supervisor control loop (sensor distances, odometry, every
//! controller's heading, the state machine, the active controller) with
//! fixed sensor and encoder inputs, in open space and with an obstacle ahead.
//!
//! `cargo bench --bench control_loop`

use core::convert::Infallible;
use criterion::{criterion_group, criterion_main, Criterion};
use sobot::geometry::Pose;
use sobot::hal::{ErrorType, ProximitySensors, RobotDescription, WheelDrive, WheelEncoders};
use sobot::supervisor::Supervisor;
use std::hint::black_box;

/// A robot whose sensors and encoders always read the same.
struct Fixed {
    readings: [u32; 9],
    ticks: [i64; 2],
}

impl ErrorType for Fixed {
    type Error = Infallible;
}
impl ProximitySensors for Fixed {
    fn read_proximity_sensors(&mut self, r: &mut [u32]) -> Result<(), Infallible> {
        r.copy_from_slice(&self.readings);
        Ok(())
    }
}
impl WheelEncoders for Fixed {
    fn read_wheel_encoders(&mut self) -> Result<[i64; 2], Infallible> {
        // Advance a little, so odometry has work to do every loop.
        self.ticks[0] += 3;
        self.ticks[1] += 4;
        Ok(self.ticks)
    }
}
impl WheelDrive for Fixed {
    fn set_wheel_drive_rates(&mut self, l: f64, r: f64) -> Result<(), Infallible> {
        black_box((l, r));
        Ok(())
    }
}

fn control_loop(c: &mut Criterion) {
    let spec = RobotDescription::khepera_iii();
    let mut group = c.benchmark_group("control_loop");
    for (name, readings) in [
        ("open_space", [18; 9]),
        ("obstacle_ahead", [18, 18, 120, 900, 850, 100, 18, 18, 18]),
    ] {
        let mut robot = Fixed {
            readings,
            ticks: [0, 0],
        };
        // A far goal, so the supervisor never finishes during the bench.
        let mut supervisor = Supervisor::new(&spec, Pose::default(), [1e6, 1.0]);
        group.bench_function(name, |b| {
            b.iter(|| black_box(supervisor.control_loop(&mut robot, 0.05)))
        });
    }
    group.finish();
}

criterion_group!(benches, control_loop);
criterion_main!(benches);
