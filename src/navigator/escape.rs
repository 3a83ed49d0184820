//! Getting out of tight spots, step by step: what replaces the follower's
//! command when the robot starts cramped or is held back.
//!
//! - **A cramped start.** A robot that starts with a reading within
//!   [`START_NEAR_M`] drives straight out first, [`START_SLIDE_M`] ahead
//!   or back (away from what is near), before it turns: a corner hidden
//!   between two beams beside the body is then behind it. A round body
//!   first looks round, turning on the spot through the widest gap
//!   between its beams and back, so that such a corner is on the map
//!   before it drives out.
//! - **Held back.** Where the clearance checks hold back most of the
//!   follower's command, the fan of slow commands ([`Manoeuvre`]) is
//!   tried; with none that makes progress, the robot slides straight
//!   ahead or back as far as the checks allow ([`SLIDE_M`] at most), and a
//!   slide once begun goes on for [`SLIDE_COMMIT_M`]. Steps with no way at
//!   all are counted ([`Escape::stuck_steps`]): the brain marks such a
//!   place blocked and plans round it.

use super::manoeuvre::Manoeuvre;
use crate::brain::guard::min_range_m;
use crate::controllers::{Command, Perception};
use crate::geometry::Pose;
use crate::hal::RobotDescription;
use nalgebra::Vector2;

/// Driving straight out of a tight spot: at this fraction of the top
/// speed...
const SLIDE_SPEED: f64 = 0.3;
/// ...for at most this far, before the way ahead counts as blocked (m).
const SLIDE_M: f64 = 0.5;

/// A slide, once begun, goes on this far unless the checks stop it (m).
pub(crate) const SLIDE_COMMIT_M: f64 = 0.06;

/// A robot that starts with a reading this near (m)...
const START_NEAR_M: f64 = 0.05;
/// ...drives straight out this far (m), ahead or back as the checks
/// allow, before it turns: the length of its side, so that a corner
/// hidden beside it is behind it before it swings its body round.
const START_SLIDE_M: f64 = 0.12;

/// Free this many steps in a row, the robot has left the tight spot: its
/// next slide may go the full [`SLIDE_M`] again, either way.
pub(crate) const FREE_STEPS: u32 = 20;

/// The escape's state.
#[derive(Debug, Clone)]
pub(crate) struct Escape {
    /// The fan of slow commands tried when held back.
    manoeuvre: Manoeuvre,
    /// The slides' speed (m/s) and the turn rate of the look round (rad/s).
    slide_speed: f64,
    omega_max: f64,
    /// The cosine of each sensor's heading on the robot.
    sensor_cos: Vec<f64>,
    /// Each sensor's minimum range (m): nearer, its reading saturates.
    min_ranges_m: Vec<f64>,
    /// Steps in a row held back with no way forward.
    pub stuck_steps: u32,
    /// How far the robot has driven straight out of this tight spot (m),
    /// and the steps in a row it has not been held back since.
    slid_m: f64,
    pub free_steps: u32,
    /// The way it last slid: 1 ahead, -1 back, 0 not since it was free.
    slide_way: f64,
    /// How much further this slide goes on before manoeuvres may take over (m).
    slide_commit_m: f64,
    /// Whether the first step has looked for something near the body.
    start_checked: bool,
    /// While the robot drives straight out of a start with something near
    /// its body (see [`START_NEAR_M`]): which way, 1 ahead or -1 back.
    start_way: Option<f64>,
    /// How far it has driven straight out of its start (m).
    start_slid_m: f64,
    /// For a round body, how far (rad) it turns on the spot each way
    /// to look round a cramped start before driving out (the widest gap
    /// between neighbouring beams; 0 for a body that is not round), the
    /// way it turns first (1 left, -1 right) and how far it has turned.
    scan_span_rad: f64,
    scan_sign: f64,
    scan_turned_rad: f64,
    /// Steps on which an escape replaced the follower's command.
    pub manoeuvres: u64,
}

/// Where the robot stands this step, for [`Escape::steer`].
pub(crate) struct Situation<'a> {
    /// Its pose by its odometry.
    pub pose: &'a Pose,
    /// Its goal and the waypoint it drives to (odometry frame).
    pub goal: Vector2<f64>,
    pub target: Vector2<f64>,
    /// This step's perception (the cramped start's first look).
    pub perception: &'a Perception,
    /// The follower's command as the checks let it through, and whether
    /// they hold back most of it.
    pub allowed: Command,
    pub held: bool,
    pub dt_s: f64,
}

/// What [`Escape::steer`] chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Steered {
    pub command: Command,
    /// An escape's command replaced the follower's.
    pub manoeuvring: bool,
    /// A slide begun earlier goes on.
    pub committed: bool,
}

impl Escape {
    /// The escape of `robot`, whose top speed and turn rate are `v_max`
    /// and `omega_max`.
    pub fn new(robot: &RobotDescription, v_max: f64, omega_max: f64) -> Self {
        Escape {
            manoeuvre: Manoeuvre::new(v_max, omega_max),
            slide_speed: SLIDE_SPEED * v_max,
            omega_max,
            sensor_cos: robot.sensors.iter().map(|s| s.heading_rad.cos()).collect(),
            min_ranges_m: robot
                .sensors
                .iter()
                .map(|s| min_range_m(&s.response))
                .collect(),
            stuck_steps: 0,
            slid_m: 0.0,
            free_steps: 0,
            slide_way: 0.0,
            slide_commit_m: 0.0,
            start_checked: false,
            start_way: None,
            start_slid_m: 0.0,
            scan_span_rad: if robot.round_body_radius_m().is_some() {
                widest_beam_gap_rad(robot)
            } else {
                0.0
            },
            scan_sign: 1.0,
            scan_turned_rad: 0.0,
            manoeuvres: 0,
        }
    }

    /// Whether the robot is driving straight out of a cramped start.
    pub fn starting(&self) -> bool {
        self.start_way.is_some() && self.start_slid_m < START_SLIDE_M
    }

    /// The command this step: `command` (the follower's, kept clear by
    /// the checks where it is not held back), or an escape's. `allow`
    /// gives a command as the checks let it through, `passes` whether
    /// they let it through whole.
    pub fn steer(
        &mut self,
        at: &Situation<'_>,
        mut command: Command,
        allow: impl Fn(Command) -> Command,
        passes: impl Fn(Command) -> bool,
    ) -> Steered {
        let (pose, dt_s, allowed) = (at.pose, at.dt_s, at.allowed);
        let mut manoeuvring = false;
        // Straight on or straight back, as far as the checks allow: the
        // way it last slid while it still can (turning back at every
        // step would shuttle it in place), else the goal's way first.
        let to_goal = at.goal - pose.position();
        let ahead = (to_goal.y.atan2(to_goal.x) - pose.theta).cos() >= 0.0;
        let speed = self.slide_speed;
        let straight = |sign: f64| Command {
            v_m_s: sign * speed,
            omega_rad_s: 0.0,
        };
        let first_way = if self.slide_way != 0.0 {
            self.slide_way
        } else if ahead {
            1.0
        } else {
            -1.0
        };
        // Worked out only when wanted (a slide going on, or held with no
        // manoeuvre that passes): each way is a guard and a body check,
        // bisected when it fails, and most steps want neither.
        let slid_m = self.slid_m;
        let slide = || {
            [first_way, -first_way]
                .into_iter()
                .filter(|_| slid_m < SLIDE_M)
                .map(|way| allow(straight(way)))
                .find(|a| a.v_m_s.abs() >= 0.1 * speed)
        };
        if !self.start_checked {
            self.start_checked = true;
            self.look_at_start(at.perception, pose, to_goal, ahead);
        }
        // The other way too, when that one is closed from the first step.
        let start_ways = match self.start_way {
            Some(way) if self.start_slid_m == 0.0 => [Some(way), Some(-way)],
            way => [way, None],
        };
        // A round body turns on the spot without sweeping anything: from a
        // cramped start it first looks round, turning through the widest
        // gap between its beams and back, so that a corner hidden between
        // two beams is on the map before it drives out (Khepera IV random
        // map 1494 without noise, 228 under `realistic`: the start slide
        // drove into a box's corner that lay between two beams).
        let span = self.scan_span_rad;
        let scan = (self.start_way.is_some()
            && self.start_slid_m == 0.0
            && self.scan_turned_rad < 2.0 * span)
            .then(|| {
                let (sign, left) = if self.scan_turned_rad < span {
                    (self.scan_sign, span - self.scan_turned_rad)
                } else {
                    (-self.scan_sign, 2.0 * span - self.scan_turned_rad)
                };
                Command {
                    v_m_s: 0.0,
                    omega_rad_s: sign * self.omega_max.min(left / dt_s),
                }
            })
            .filter(|&turn| passes(turn));
        if scan.is_none() {
            // Looked round, or turning is held back: no more looking.
            self.scan_turned_rad = 2.0 * span;
        }
        let start_slide = start_ways
            .into_iter()
            .flatten()
            .filter(|_| self.start_slid_m < START_SLIDE_M)
            .map(|way| allow(straight(way)))
            .find(|a| a.v_m_s.abs() >= 0.1 * speed);
        if let Some(a) = start_slide {
            self.start_way = Some(a.v_m_s.signum());
        }
        if start_slide.is_none() {
            // Out, or no further that way: the follower and the
            // manoeuvres below take over for good.
            self.start_way = None;
        }
        // A slide once begun goes on for a while: stopping as soon as a
        // manoeuvre makes a millimetre of progress would have the robot
        // shuttle between the two in place.
        let committed = if self.slide_commit_m > 0.0 {
            slide().filter(|a| a.v_m_s.signum() == self.slide_way)
        } else {
            None
        };
        if committed.is_none() {
            self.slide_commit_m = 0.0;
        }
        if let Some(turn) = scan {
            command = turn;
            manoeuvring = true;
            self.manoeuvres += 1;
            self.scan_turned_rad += turn.omega_rad_s.abs() * dt_s;
        } else if let Some(out) = committed {
            command = out;
            manoeuvring = true;
            self.manoeuvres += 1;
            self.slid_m += command.v_m_s.abs() * dt_s;
            self.slide_commit_m -= command.v_m_s.abs() * dt_s;
        } else if let Some(out) = start_slide {
            // Started with something near that no beam may show the
            // shape of (a corner beside the body, between two beams):
            // turning would swing the body's side into it; driving
            // straight away from what is nearest keeps the body where it
            // is across. (Once out, the robot comes that close only by
            // its own driving, with its beams looking ahead, and the map
            // remembers what they saw.)
            command = out;
            manoeuvring = true;
            self.manoeuvres += 1;
            self.start_slid_m += command.v_m_s.abs() * dt_s;
        } else if at.held {
            self.free_steps = 0;
            match self.manoeuvre.choose(&passes, allowed, pose, at.target) {
                Some(c) => {
                    command = c;
                    manoeuvring = true;
                    self.manoeuvres += 1;
                    self.stuck_steps = 0;
                }
                // No way forward: drive straight out first (a robot pressed
                // against something may not turn, but may slide along it
                // or back away).
                None => match slide() {
                    Some(out) => {
                        command = out;
                        manoeuvring = true;
                        self.manoeuvres += 1;
                        self.slid_m += command.v_m_s.abs() * dt_s;
                        self.slide_way = command.v_m_s.signum();
                        self.slide_commit_m = SLIDE_COMMIT_M;
                    }
                    None => {
                        command = allowed;
                        self.stuck_steps += 1;
                    }
                },
            }
        } else {
            self.stuck_steps = 0;
            self.free_steps += 1;
            if self.free_steps >= FREE_STEPS {
                self.slid_m = 0.0;
                self.slide_way = 0.0;
            }
        }
        Steered {
            command,
            manoeuvring,
            committed: committed.is_some(),
        }
    }

    /// The first step's look for something near the body: the way to
    /// drive out (away from what is near: behind it if what the sensors
    /// looking ahead see is nearer than what those looking back see; the
    /// goal's way, `ahead`, when the side sensors alone see it), and the
    /// way a round body looks round first (towards the goal).
    fn look_at_start(&mut self, p: &Perception, pose: &Pose, to_goal: Vector2<f64>, ahead: bool) {
        let near: Vec<usize> = (0..p.detections.len())
            .filter(|&i| p.detections[i] && p.distances_m[i] <= START_NEAR_M)
            .collect();
        let ahead_of_us: f64 = near.iter().map(|&i| self.sensor_cos[i]).sum();
        // A reading at its sensor's minimum range, from a sensor
        // looking ahead of abeam: what it reads may reach ahead of the
        // sensor, in front of the body's flank, between two beams
        // (Khepera III held-out map 1302); behind it, then.
        let touching_ahead = near
            .iter()
            .any(|&i| self.sensor_cos[i] > 0.0 && p.distances_m[i] <= self.min_ranges_m[i] + 1e-9);
        let facing = Vector2::new(pose.theta.cos(), pose.theta.sin());
        self.scan_sign = if facing.perp(&to_goal) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        self.start_way = (!near.is_empty()).then(|| {
            if ahead_of_us > 0.5 || touching_ahead {
                -1.0
            } else if ahead_of_us < -0.5 || ahead {
                1.0
            } else {
                -1.0
            }
        });
    }
}

/// The widest angle (rad) between two neighbouring sensors' headings,
/// round the robot (a full turn with fewer than two sensors).
fn widest_beam_gap_rad(robot: &RobotDescription) -> f64 {
    let mut headings: Vec<f64> = robot
        .sensors
        .iter()
        .map(|s| s.heading_rad.rem_euclid(core::f64::consts::TAU))
        .collect();
    headings.sort_by(f64::total_cmp);
    let Some((&first, &last)) = headings.first().zip(headings.last()) else {
        return core::f64::consts::TAU;
    };
    headings
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(first + core::f64::consts::TAU - last, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Khepera III's perception with sensor `i` reading `d` (m), and nothing else.
    fn reading(i: usize, d: f64) -> Perception {
        let n = RobotDescription::khepera_iii().sensors.len();
        let mut p = Perception {
            distances_m: vec![0.2; n],
            detections: vec![false; n],
            obstacle_points: vec![Vector2::zeros(); n],
        };
        p.distances_m[i] = d;
        p.detections[i] = true;
        p
    }

    fn situation<'a>(pose: &'a Pose, perception: &'a Perception, held: bool) -> Situation<'a> {
        Situation {
            pose,
            goal: Vector2::new(1.0, 0.0),
            target: Vector2::new(1.0, 0.0),
            perception,
            allowed: Command::default(),
            held,
            dt_s: 0.05,
        }
    }

    #[test]
    fn a_cramped_start_drives_straight_away_from_what_is_near_then_hands_over() {
        let robot = RobotDescription::khepera_iii();
        // The sensor looking most nearly ahead (13° on the Khepera III).
        let front = (0..robot.sensors.len())
            .max_by(|&a, &b| {
                let cos = |i: usize| robot.sensors[i].heading_rad.cos();
                cos(a).total_cmp(&cos(b))
            })
            .unwrap();
        let mut escape = Escape::new(&robot, 0.3, 2.0);
        let (pose, near) = (Pose::default(), reading(front, 0.03));
        let follower = Command {
            v_m_s: 0.3,
            omega_rad_s: 0.0,
        };
        let first = escape.steer(&situation(&pose, &near, false), follower, |c| c, |_| true);
        assert!(first.manoeuvring && escape.starting());
        assert_eq!(first.command.omega_rad_s, 0.0);
        assert!(first.command.v_m_s < 0.0, "backs away from the wall ahead");
        // 0.12 m at 0.09 m/s: 27 steps, then the follower drives.
        let steps = (0..40)
            .take_while(|_| {
                escape
                    .steer(&situation(&pose, &near, false), follower, |c| c, |_| true)
                    .manoeuvring
            })
            .count();
        assert_eq!(steps, 26);
        assert!(!escape.starting());
        let then = escape.steer(&situation(&pose, &near, false), follower, |c| c, |_| true);
        assert_eq!((then.command, then.manoeuvring), (follower, false));
    }

    #[test]
    fn held_with_no_manoeuvre_it_slides_and_with_no_slide_either_it_is_stuck() {
        let robot = RobotDescription::khepera_iii();
        let mut escape = Escape::new(&robot, 0.3, 2.0);
        let pose = Pose::default();
        let mut open = reading(0, 0.2);
        open.detections[0] = false;
        // No fan command passes, but straight ahead (the goal's way) does.
        let slid = escape.steer(
            &situation(&pose, &open, true),
            Command::default(),
            |c| c,
            |_| false,
        );
        assert!(slid.manoeuvring && slid.command.v_m_s > 0.0 && slid.command.omega_rad_s == 0.0);
        // The slide, once begun, goes on even where it is not held.
        let on = escape.steer(
            &situation(&pose, &open, false),
            Command::default(),
            |c| c,
            |_| false,
        );
        assert!(on.committed && on.command.v_m_s > 0.0);
        // Nothing passes at all: held, with no way out, it counts stuck steps.
        let mut stuck = Escape::new(&robot, 0.3, 2.0);
        for k in 1..=3 {
            let s = stuck.steer(
                &situation(&pose, &open, true),
                Command::default(),
                |_| Command::default(),
                |_| false,
            );
            assert!(!s.manoeuvring);
            assert_eq!(stuck.stuck_steps, k);
        }
    }

    #[test]
    fn only_a_round_body_looks_round_its_start_through_its_widest_beam_gap() {
        let k4 = RobotDescription::khepera_iv();
        let gap = widest_beam_gap_rad(&k4);
        assert!((gap - core::f64::consts::FRAC_PI_4).abs() < 1e-9, "{gap}");
        let looks_round = |robot: &RobotDescription| Escape::new(robot, 0.2, 1.0).scan_span_rad;
        assert_eq!(looks_round(&k4), gap);
        // The Khepera III's outline has flat sides well inside its
        // circumscribed circle: turning on the spot sweeps its corners.
        assert_eq!(looks_round(&RobotDescription::khepera_iii()), 0.0);
        // A single sensor leaves a full turn between its beam and itself.
        let mut one = k4.clone();
        one.sensors.truncate(1);
        assert!((widest_beam_gap_rad(&one) - core::f64::consts::TAU).abs() < 1e-9);
    }
}
