//! Faults through the HAL: a robot written for the test whose sensors,
//! encoders or drive fail, or whose readings mean nothing, driven by the
//! supervisor. Whatever goes wrong, the supervisor must say so and the
//! last thing it tells the wheels must be to stop, never a garbage rate.
//!
//! Needs no simulator: the supervisor is the brain alone.

use sobot::geometry::Pose;
use sobot::hal::{
    ErrorType, ProximitySensors, RobotDescription, SensorResponse, WheelDrive, WheelEncoders,
};
use sobot::supervisor::{State, Supervisor, SupervisorError};

const DT: f64 = 0.05;
/// The Khepera III's "nothing in range" and "touching" readings.
const NOTHING: u32 = 18;
const TOUCHING: u32 = 3960;

/// What the bus reports when it fails.
#[derive(Debug, Clone, PartialEq)]
enum BusError {
    Sensors { at_loop: u32 },
    Encoders { at_loop: u32 },
    Drive { at_loop: u32 },
}

/// When the robot's hardware fails, and what its sensors read.
struct Script {
    sensors_fail_at: Option<u32>,
    encoders_fail_at: Option<u32>,
    /// The loop on which drive commands fail, and how many of them.
    drive_fails_at: Option<(u32, u32)>,
    /// The readings on a given loop (0-based).
    readings: Box<dyn Fn(u32) -> [u32; 9]>,
}

impl Script {
    fn healthy() -> Self {
        Script {
            sensors_fail_at: None,
            encoders_fail_at: None,
            drive_fails_at: None,
            readings: Box::new(|_| [NOTHING; 9]),
        }
    }
}

/// A differential robot with the Khepera III's wheels, moving by the
/// reference's kinematics, with scripted sensors and scripted failures.
/// It records every drive command the supervisor sends, applied or not.
struct FaultBot {
    spec: RobotDescription,
    script: Script,
    loop_no: u32,
    pose: Pose,
    rates: [f64; 2],
    revolutions: [f64; 2],
    sent: Vec<(f64, f64)>,
}

impl FaultBot {
    fn new(script: Script) -> Self {
        FaultBot {
            spec: RobotDescription::khepera_iii(),
            script,
            loop_no: 0,
            pose: Pose::default(),
            rates: [0.0; 2],
            revolutions: [0.0; 2],
            sent: Vec::new(),
        }
    }

    /// The motors turn for one period; the next loop begins.
    fn advance(&mut self) {
        let r = self.spec.wheel_radius_m;
        let angles = self.rates.map(|w| w * DT);
        for (rev, a) in self.revolutions.iter_mut().zip(angles) {
            *rev += a / std::f64::consts::TAU;
        }
        self.pose = self
            .pose
            .drive(r * angles[0], r * angles[1], self.spec.wheel_base_m);
        self.loop_no += 1;
    }

    fn last_sent(&self) -> Option<(f64, f64)> {
        self.sent.last().copied()
    }
}

impl ErrorType for FaultBot {
    type Error = BusError;
}

impl ProximitySensors for FaultBot {
    fn read_proximity_sensors(&mut self, readings: &mut [u32]) -> Result<(), BusError> {
        if self.script.sensors_fail_at == Some(self.loop_no) {
            // A failing bus may leave garbage behind in the buffer, too.
            readings.fill(u32::MAX);
            return Err(BusError::Sensors {
                at_loop: self.loop_no,
            });
        }
        let r = (self.script.readings)(self.loop_no);
        readings.copy_from_slice(&r[..readings.len()]);
        Ok(())
    }
}

impl WheelEncoders for FaultBot {
    fn read_wheel_encoders(&mut self) -> Result<[i64; 2], BusError> {
        if self.script.encoders_fail_at == Some(self.loop_no) {
            return Err(BusError::Encoders {
                at_loop: self.loop_no,
            });
        }
        let n = self.spec.ticks_per_revolution as f64;
        Ok(self.revolutions.map(|r| (r * n) as i64))
    }
}

impl WheelDrive for FaultBot {
    fn set_wheel_drive_rates(&mut self, left: f64, right: f64) -> Result<(), BusError> {
        self.sent.push((left, right));
        if let Some((at, count)) = &mut self.script.drive_fails_at {
            if *at == self.loop_no && *count > 0 {
                *count -= 1;
                // The command never reached the motors: they keep the old rates.
                return Err(BusError::Drive {
                    at_loop: self.loop_no,
                });
            }
        }
        self.rates = [left, right];
        Ok(())
    }
}

/// A supervisor heading for a goal 1 m ahead from the origin.
fn supervisor(bot: &FaultBot) -> Supervisor {
    Supervisor::new(&bot.spec, Pose::default(), [1.0, 0.0])
}

/// Runs up to `loops` control loops and returns the first error with the loop it came on.
fn run_until_error(bot: &mut FaultBot, loops: u32) -> Option<(u32, SupervisorError<BusError>)> {
    let mut sup = supervisor(bot);
    for _ in 0..loops {
        match sup.control_loop(bot, DT) {
            Ok(report) => {
                if let Some([l, r]) = report.wheel_rates_rad_s {
                    assert!(
                        l.is_finite() && r.is_finite(),
                        "loop {}: sent non-finite rates {l}, {r}",
                        bot.loop_no
                    );
                }
            }
            Err(e) => return Some((bot.loop_no, e)),
        }
        bot.advance();
    }
    None
}

/// The largest wheel rate the supervisor's own limits allow (rad/s).
fn max_rate(spec: &RobotDescription) -> f64 {
    (2.0 * spec.max_speed_m_s + spec.max_turn_rate_rad_s * spec.wheel_base_m)
        / (2.0 * spec.wheel_radius_m)
}

#[test]
fn a_healthy_robot_drives_towards_the_goal() {
    let mut bot = FaultBot::new(Script::healthy());
    assert!(run_until_error(&mut bot, 20).is_none());
    assert!(bot.pose.x > 0.1, "{:?}", bot.pose);
    let limit = max_rate(&bot.spec) + 1e-9;
    assert!(bot
        .sent
        .iter()
        .all(|&(l, r)| l.abs() <= limit && r.abs() <= limit));
    assert!(bot.last_sent().is_some_and(|(l, r)| l > 0.0 && r > 0.0));
}

#[test]
fn a_failed_sensor_read_stops_the_wheels_and_reports_the_error() {
    let mut bot = FaultBot::new(Script {
        sensors_fail_at: Some(5),
        ..Script::healthy()
    });
    let (at, err) = run_until_error(&mut bot, 20).expect("the failure is reported");
    assert_eq!(
        (at, err),
        (
            5,
            SupervisorError::Hardware(BusError::Sensors { at_loop: 5 })
        )
    );
    assert_eq!(
        bot.last_sent(),
        Some((0.0, 0.0)),
        "the wheels are told to stop"
    );
    assert_eq!(bot.rates, [0.0, 0.0]);
    assert!(
        bot.sent[..bot.sent.len() - 1]
            .iter()
            .all(|&(l, r)| l > 0.0 && r > 0.0),
        "it was moving before"
    );
}

#[test]
fn a_failed_encoder_read_stops_the_wheels_and_reports_the_error() {
    let mut bot = FaultBot::new(Script {
        encoders_fail_at: Some(7),
        ..Script::healthy()
    });
    let (at, err) = run_until_error(&mut bot, 20).expect("the failure is reported");
    assert_eq!(
        (at, err),
        (
            7,
            SupervisorError::Hardware(BusError::Encoders { at_loop: 7 })
        )
    );
    assert_eq!(
        bot.last_sent(),
        Some((0.0, 0.0)),
        "the wheels are told to stop"
    );
    assert_eq!(bot.rates, [0.0, 0.0]);
}

#[test]
fn after_a_hardware_error_the_supervisor_carries_on_when_the_bus_recovers() {
    let mut bot = FaultBot::new(Script {
        sensors_fail_at: Some(3),
        ..Script::healthy()
    });
    let mut sup = supervisor(&bot);
    let mut errors = 0;
    for _ in 0..20 {
        if sup.control_loop(&mut bot, DT).is_err() {
            errors += 1;
        }
        bot.advance();
    }
    assert_eq!(errors, 1);
    assert!(bot
        .last_sent()
        .is_some_and(|(l, r)| l > 0.0 && r > 0.0 && l.is_finite() && r.is_finite()));
}

/// A drive command that fails may or may not have reached the motors. The
/// supervisor reports the error and then asks once more for a stop, so
/// that the last command it sent is a stop, as after any other hardware
/// error.
#[test]
fn a_failed_drive_command_is_reported_and_followed_by_a_stop() {
    // The bus drops one command: the stop that follows gets through.
    let mut bot = FaultBot::new(Script {
        drive_fails_at: Some((6, 1)),
        ..Script::healthy()
    });
    let (at, err) = run_until_error(&mut bot, 20).expect("the failure is reported");
    assert_eq!(
        (at, err),
        (6, SupervisorError::Hardware(BusError::Drive { at_loop: 6 }))
    );
    assert_eq!(
        bot.last_sent(),
        Some((0.0, 0.0)),
        "the supervisor tries to stop the wheels after the failure"
    );
    assert_eq!(bot.rates, [0.0, 0.0]);

    // The bus is down for the whole loop: the stop fails too. The supervisor
    // tried, and reports the first error; the motors keep the old rates.
    let mut bot = FaultBot::new(Script {
        drive_fails_at: Some((6, 2)),
        ..Script::healthy()
    });
    let (at, err) = run_until_error(&mut bot, 20).expect("the failure is reported");
    assert_eq!(
        (at, err),
        (6, SupervisorError::Hardware(BusError::Drive { at_loop: 6 }))
    );
    assert_eq!(bot.last_sent(), Some((0.0, 0.0)));
    assert_eq!(bot.rates.map(|r| r > 0.0), [true, true]);
}

/// A reading of 0 is below the Khepera III's floor of 18: the IR curve
/// would turn it into a distance of +inf. With something touching the
/// front (so that the supervisor would avoid obstacles, whose heading would
/// then be NaN), the supervisor must refuse the reading, stop the wheels
/// and say which sensor.
#[test]
fn an_impossible_reading_while_avoiding_is_a_fault_and_a_stop() {
    let mut bot = FaultBot::new(Script {
        readings: Box::new(|n| {
            if n < 4 {
                [NOTHING; 9]
            } else {
                // Touching ahead (sensors 3, 4); zeros (distance +inf) on both sides.
                [0, 0, 0, TOUCHING, TOUCHING, 0, 0, 0, 0]
            }
        }),
        ..Script::healthy()
    });
    let (at, err) = run_until_error(&mut bot, 20).expect("the fault is reported");
    assert_eq!(
        (at, err),
        (
            4,
            SupervisorError::ImplausibleReading {
                sensor: 0,
                reading: 0
            }
        )
    );
    assert_eq!(bot.last_sent(), Some((0.0, 0.0)));
    assert_eq!(bot.rates, [0.0, 0.0]);
}

/// Zero readings on every sensor while going to the goal: every distance
/// would be +inf, nothing "detected", and go-to-goal would drive on blind.
/// The supervisor must call it a fault.
#[test]
fn impossible_readings_while_going_to_the_goal_are_a_fault() {
    for bad in [0, 17, 3961, u32::MAX] {
        let mut bot = FaultBot::new(Script {
            readings: Box::new(move |n| {
                let mut r = [NOTHING; 9];
                if n >= 4 {
                    r[6] = bad;
                }
                r
            }),
            ..Script::healthy()
        });
        let (at, err) = run_until_error(&mut bot, 20).expect("the fault is reported");
        assert_eq!(
            (at, err),
            (
                4,
                SupervisorError::ImplausibleReading {
                    sensor: 6,
                    reading: bad
                }
            )
        );
        assert_eq!(bot.last_sent(), Some((0.0, 0.0)), "reading {bad}");
    }
}

/// Plausible readings that a sensor's own curve turns into +inf (a decay so
/// weak that `ln(18/3960) / decay` overflows): with something touching
/// ahead, the avoidance heading is NaN. The supervisor must not drive on
/// it: `NonFiniteCommand`, and a stop.
#[test]
fn non_finite_distances_from_the_curve_are_a_non_finite_command_and_a_stop() {
    let mut bot = FaultBot::new(Script {
        readings: Box::new(|n| {
            if n < 2 {
                [NOTHING; 9]
            } else {
                [
                    NOTHING, NOTHING, NOTHING, TOUCHING, TOUCHING, NOTHING, NOTHING, NOTHING,
                    NOTHING,
                ]
            }
        }),
        ..Script::healthy()
    });
    for s in &mut bot.spec.sensors {
        if let SensorResponse::Infrared(ir) = &mut s.response {
            ir.decay_per_m = 1e-308;
        }
    }
    assert!(bot.spec.sensors[0].response.distance(NOTHING).is_infinite());
    let (at, err) = run_until_error(&mut bot, 20).expect("the fault is reported");
    assert_eq!(at, 2);
    let SupervisorError::NonFiniteCommand(c) = err else {
        panic!("expected NonFiniteCommand, got {err:?}");
    };
    assert!(!(c.v_m_s.is_finite() && c.omega_rad_s.is_finite()), "{c:?}");
    assert_eq!(bot.last_sent(), Some((0.0, 0.0)));
    assert_eq!(bot.rates, [0.0, 0.0]);
}

/// Whatever the readings, a command the supervisor does send is finite
/// and within the robot's limits: zeros (+inf), the maximum reading, and
/// `u32::MAX` (a negative inferred distance), mixed sensor by sensor.
#[test]
fn garbage_readings_never_produce_garbage_rates() {
    const PATTERNS: [[u32; 9]; 6] = [
        [0; 9],
        [u32::MAX; 9],
        [0, NOTHING, 0, TOUCHING, NOTHING, 0, u32::MAX, 1, 17],
        [TOUCHING; 9],
        [
            0, NOTHING, NOTHING, NOTHING, NOTHING, NOTHING, NOTHING, NOTHING, NOTHING,
        ],
        [u32::MAX, 0, u32::MAX, 0, u32::MAX, 0, u32::MAX, 0, u32::MAX],
    ];
    let spec = RobotDescription::khepera_iii();
    let limit = max_rate(&spec) + 1e-9;
    for pattern in PATTERNS {
        for from_loop in [0, 3] {
            // Sensible readings until `from_loop`, then the pattern.
            let readings = Box::new(move |n| if n < from_loop { [NOTHING; 9] } else { pattern });
            let mut bot = FaultBot::new(Script {
                readings,
                ..Script::healthy()
            });
            let mut sup = supervisor(&bot);
            for _ in 0..40 {
                let result = sup.control_loop(&mut bot, DT);
                let last = bot.last_sent();
                match result {
                    Ok(report) => {
                        if let Some([l, r]) = report.wheel_rates_rad_s {
                            assert!(
                                l.abs() <= limit && r.abs() <= limit,
                                "pattern {pattern:?}: rates {l}, {r}"
                            );
                            assert_eq!(last, Some((l, r)));
                        }
                        assert_ne!(
                            report.state,
                            State::AtGoal,
                            "pattern {pattern:?}: cannot be at a goal 1 m away"
                        );
                    }
                    Err(
                        SupervisorError::NonFiniteCommand(_)
                        | SupervisorError::ImplausibleReading { .. },
                    ) => {
                        assert_eq!(last, Some((0.0, 0.0)), "pattern {pattern:?}");
                    }
                    Err(e) => panic!("pattern {pattern:?}: unexpected {e:?}"),
                }
                bot.advance();
            }
        }
    }
}

/// A control period that is not a positive number (NaN, infinite, negative
/// or zero) must not turn into garbage rates either.
#[test]
fn a_nonsense_period_never_produces_garbage_rates() {
    let spec = RobotDescription::khepera_iii();
    let limit = max_rate(&spec) + 1e-9;
    for dt in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.05,
        0.0,
        1e308,
        5e-324,
    ] {
        let mut bot = FaultBot::new(Script {
            readings: Box::new(|n| {
                if n % 2 == 0 {
                    [NOTHING; 9]
                } else {
                    [
                        NOTHING, NOTHING, 300, TOUCHING, 300, NOTHING, NOTHING, NOTHING, NOTHING,
                    ]
                }
            }),
            ..Script::healthy()
        });
        let mut sup = supervisor(&bot);
        for _ in 0..10 {
            match sup.control_loop(&mut bot, dt) {
                Ok(report) => {
                    if let Some([l, r]) = report.wheel_rates_rad_s {
                        assert!(
                            l.abs() <= limit && r.abs() <= limit,
                            "dt {dt}: rates {l}, {r}"
                        );
                    }
                }
                Err(SupervisorError::NonFiniteCommand(_)) => {
                    assert_eq!(bot.last_sent(), Some((0.0, 0.0)), "dt {dt}")
                }
                Err(e) => panic!("dt {dt}: unexpected {e:?}"),
            }
            bot.advance();
        }
    }
}

/// Encoders that jump to the ends of their range (a wrapped counter, a
/// glitch) give a wild pose estimate but no panic and no garbage rates.
#[test]
fn wild_encoder_jumps_never_panic_or_produce_garbage_rates() {
    struct Jumpy {
        inner: FaultBot,
        k: usize,
    }
    impl ErrorType for Jumpy {
        type Error = BusError;
    }
    impl ProximitySensors for Jumpy {
        fn read_proximity_sensors(&mut self, r: &mut [u32]) -> Result<(), BusError> {
            self.inner.read_proximity_sensors(r)
        }
    }
    impl WheelEncoders for Jumpy {
        fn read_wheel_encoders(&mut self) -> Result<[i64; 2], BusError> {
            const TICKS: [[i64; 2]; 6] = [
                [i64::MAX, i64::MIN],
                [i64::MIN, i64::MAX],
                [0, 0],
                [i64::MAX, i64::MAX],
                [-1, 1],
                [i64::MIN, 0],
            ];
            self.k += 1;
            Ok(TICKS[self.k % TICKS.len()])
        }
    }
    impl WheelDrive for Jumpy {
        fn set_wheel_drive_rates(&mut self, l: f64, r: f64) -> Result<(), BusError> {
            self.inner.set_wheel_drive_rates(l, r)
        }
    }
    let mut bot = Jumpy {
        inner: FaultBot::new(Script::healthy()),
        k: 0,
    };
    let mut sup = supervisor(&bot.inner);
    let limit = max_rate(&bot.inner.spec) + 1e-9;
    for _ in 0..30 {
        match sup.control_loop(&mut bot, DT) {
            Ok(report) => {
                if let Some([l, r]) = report.wheel_rates_rad_s {
                    assert!(l.abs() <= limit && r.abs() <= limit, "rates {l}, {r}");
                }
            }
            Err(SupervisorError::NonFiniteCommand(_)) => {
                assert_eq!(bot.inner.last_sent(), Some((0.0, 0.0)))
            }
            Err(e) => panic!("unexpected {e:?}"),
        }
        bot.inner.advance();
    }
}
