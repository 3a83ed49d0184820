//! The run loop: a map, a world and a supervisor stepped together until
//! the robot reaches its goal, collides or runs out of time, with every
//! step recorded as a [`Sample`] and written out as the trajectory CSV.

mod csv;
mod files;

pub use csv::{write_trajectory_csv, CSV_FIXED_COLUMNS};
pub use files::write_atomically;

use crate::controllers::Command;
use crate::geometry::Pose;
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::supervisor::{State, Supervisor, SupervisorError};
use crate::world::{World, WorldError};
use serde::Serialize;

/// How a run is stepped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// World step and control period (s). The reference uses 0.05 (20 Hz).
    pub dt_s: f64,
    /// Simulated time after which the run is a timeout (s).
    pub max_time_s: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            dt_s: 0.05,
            max_time_s: 120.0,
        }
    }
}

impl RunOptions {
    /// The number of steps before a timeout: `max_time / dt`, rounded.
    pub fn max_steps(&self) -> u64 {
        (self.max_time_s / self.dt_s).round().max(0.0) as u64
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The supervisor reached the goal.
    Goal,
    /// The robot touched an obstacle.
    Collision,
    /// Time ran out.
    Timeout,
    /// The supervisor stopped the robot because a controller produced a
    /// non-finite command.
    Fault,
}

impl Outcome {
    /// `goal`, `collision`, `timeout` or `fault`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Goal => "goal",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
            Outcome::Fault => "fault",
        }
    }
}

impl core::fmt::Display for Outcome {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The state of the run after one step (step 0 is the start).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Step number.
    pub step: u64,
    /// Simulated time (s).
    pub t_s: f64,
    /// The robot's true pose.
    pub pose: Pose,
    /// The supervisor's odometry estimate.
    pub estimated: Pose,
    /// The supervisor's state.
    pub state: State,
    /// The last command the supervisor sent (after its limits).
    pub command: Command,
    /// The wheel rates the robot holds `[left, right]` (rad/s), after its motor limit.
    pub wheel_rates_rad_s: [f64; 2],
    /// The encoder readings `[left, right]` (ticks).
    pub ticks: [i64; 2],
    /// The sensor distances as the supervisor infers them from the readings (m).
    pub distances_m: Vec<f64>,
    /// The raw sensor readings.
    pub readings: Vec<u32>,
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The map's name.
    pub map_name: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken (the step that ended the run counts).
    pub steps: u64,
    /// Simulated time (s): `steps × dt`.
    pub sim_time_s: f64,
    /// Length of the true path (m).
    pub path_length_m: f64,
    /// The smallest true distance between the robot's body and any solid
    /// during the run (m); infinite on an empty map.
    pub min_clearance_m: f64,
    /// True distance from the robot's final position to the goal (m).
    pub final_distance_to_goal_m: f64,
    /// Every step, from the start (empty when not recorded).
    pub samples: Vec<Sample>,
}

/// The one-line summary of a run, as `sobot run --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary<'a> {
    /// The map's name.
    pub map: &'a str,
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Length of the true path (m).
    pub path_length_m: f64,
}

impl RunResult {
    /// The summary of this run.
    pub fn summary(&self) -> Summary<'_> {
        Summary {
            map: &self.map_name,
            outcome: self.outcome,
            steps: self.steps,
            sim_time_s: self.sim_time_s,
            path_length_m: self.path_length_m,
        }
    }
}

/// Why a simulation could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The world could not be built from the map.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The options make no sense.
    #[error("{0}")]
    Options(String),
}

/// One robot on one map, under the classic supervisor.
#[derive(Debug)]
pub struct Simulation {
    world: World,
    supervisor: Supervisor,
    options: RunOptions,
    map_name: String,
    step: u64,
    path_length_m: f64,
    min_clearance_m: f64,
    goal: [f64; 2],
    command: Command,
    outcome: Option<Outcome>,
}

impl Simulation {
    /// A simulation of `robot` on `map`, at step 0.
    ///
    /// # Errors
    /// [`SimError`] when the world cannot be built or the options are not
    /// positive and finite.
    pub fn new(map: &Map, robot: &RobotDescription, options: RunOptions) -> Result<Self, SimError> {
        if !(options.dt_s.is_finite() && options.dt_s > 0.0) {
            return Err(SimError::Options(format!(
                "dt must be a positive number of seconds, not {}",
                options.dt_s
            )));
        }
        if !(options.max_time_s.is_finite() && options.max_time_s >= 0.0) {
            return Err(SimError::Options(format!(
                "the time limit must be a non-negative number of seconds, not {}",
                options.max_time_s
            )));
        }
        let world = World::from_map(map, robot)?;
        let [x, y, theta] = map.start;
        let supervisor = Supervisor::new(robot, Pose::new(x, y, theta), map.goal);
        let min_clearance_m = world
            .clearance_below(0, f64::INFINITY)
            .unwrap_or(f64::INFINITY);
        Ok(Simulation {
            world,
            supervisor,
            options,
            map_name: map.display_name().to_string(),
            step: 0,
            path_length_m: 0.0,
            min_clearance_m,
            goal: map.goal,
            command: Command::default(),
            outcome: None,
        })
    }

    /// Advances one step: world, then supervisor. Returns the outcome once
    /// the run has ended (and does nothing more after that).
    pub fn step(&mut self) -> Option<Outcome> {
        if self.outcome.is_some() {
            return self.outcome;
        }
        let dt = self.options.dt_s;
        let before = self.world.robots()[0].pose();
        let collided = self.world.step(dt);
        self.step += 1;
        let after = self.world.robots()[0].pose();
        self.path_length_m += (after.position() - before.position()).norm();
        if let Some(c) = self.world.clearance_below(0, self.min_clearance_m) {
            self.min_clearance_m = c;
        }
        if collided {
            self.outcome = Some(Outcome::Collision);
        } else if let Some(robot) = self.world.robot_mut(0) {
            match self.supervisor.control_loop(robot, dt) {
                Ok(report) => {
                    if report.wheel_rates_rad_s.is_some() {
                        self.command = report.command;
                    }
                    if report.state == State::AtGoal {
                        self.outcome = Some(Outcome::Goal);
                    }
                }
                Err(SupervisorError::NonFiniteCommand(_)) | Err(SupervisorError::Hardware(_)) => {
                    self.outcome = Some(Outcome::Fault);
                }
            }
        }
        if self.outcome.is_none() && self.step >= self.options.max_steps() {
            self.outcome = Some(Outcome::Timeout);
        }
        self.outcome
    }

    /// The state of the run now.
    pub fn sample(&self) -> Sample {
        let robot = &self.world.robots()[0];
        let readings = robot.readings().to_vec();
        let distances_m = readings
            .iter()
            .zip(&robot.description().sensors)
            .map(|(&r, s)| s.response.distance(r))
            .collect();
        Sample {
            step: self.step,
            t_s: step_time(self.step, self.options.dt_s),
            pose: robot.pose(),
            estimated: self.supervisor.estimated_pose(),
            state: self.supervisor.state(),
            command: self.command,
            wheel_rates_rad_s: robot.wheel_rates_rad_s(),
            ticks: robot.ticks(),
            distances_m,
            readings,
        }
    }

    /// Steps until the run ends. With `record`, every step's [`Sample`]
    /// (from step 0) is kept in the result.
    pub fn run(mut self, record: bool) -> RunResult {
        let mut samples = Vec::new();
        if record {
            samples.push(self.sample());
        }
        let outcome = loop {
            let outcome = self.step();
            if record {
                samples.push(self.sample());
            }
            if let Some(outcome) = outcome {
                break outcome;
            }
        };
        let end = self.world.robots()[0].pose();
        RunResult {
            final_distance_to_goal_m: (end.position() - nalgebra::Vector2::from(self.goal)).norm(),
            min_clearance_m: self.min_clearance_m,
            map_name: self.map_name,
            outcome,
            steps: self.step,
            sim_time_s: step_time(self.step, self.options.dt_s),
            path_length_m: self.path_length_m,
            samples,
        }
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The robot's supervisor.
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.step
    }
}

/// `step × dt`, rounded to the nanosecond so that 254 steps of 0.05 s read 12.7, not 12.700000000000001.
fn step_time(step: u64, dt_s: f64) -> f64 {
    (step as f64 * dt_s * 1e9).round() / 1e9
}

/// Runs `robot` on `map` until it ends, recording every step.
///
/// # Errors
/// [`SimError`] when the simulation cannot start.
pub fn run(
    map: &Map,
    robot: &RobotDescription,
    options: RunOptions,
) -> Result<RunResult, SimError> {
    Ok(Simulation::new(map, robot, options)?.run(true))
}
