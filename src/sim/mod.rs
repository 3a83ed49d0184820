//! The run loop: a map, a world and one supervisor per robot stepped
//! together until every robot has reached its goal, collided or run out of
//! time, with every step recorded as a [`Sample`] and written out as the
//! trajectory CSV.

mod csv;
mod noise;

pub use csv::{write_trajectory_csv, write_trajectory_csv_with, CsvColumns, CSV_FIXED_COLUMNS};

pub use noise::NoiseOptions;

use crate::brain::{
    Annotation, AnyRangingRobot, Brain, BrainConfig, BrainSetup, StateInfo, Status,
};
use crate::controllers::Command;
use crate::geometry::{normalize_angle, Pose};
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::noise::{NoiseConfig, NoiseError, NoisyRobot, RobotNoise};
use crate::world::{SimRobot, World, WorldError};
use rayon::prelude::*;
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
    /// The brain concluded that the goal cannot be reached, and stopped.
    Unreachable,
    /// The brain stopped the robot on a fault: a controller produced a
    /// non-finite command, a sensor an impossible reading, the hardware an
    /// error.
    Fault,
}

impl Outcome {
    /// Every outcome, in the order tables and charts list them.
    pub const ALL: [Outcome; 5] = [
        Outcome::Goal,
        Outcome::Collision,
        Outcome::Timeout,
        Outcome::Unreachable,
        Outcome::Fault,
    ];

    /// `goal`, `collision`, `timeout`, `unreachable` or `fault`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Goal => "goal",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
            Outcome::Unreachable => "unreachable",
            Outcome::Fault => "fault",
        }
    }
}

impl core::fmt::Display for Outcome {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// A word that is not an outcome's name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not an outcome (goal, collision, timeout, unreachable or fault)")]
pub struct UnknownOutcome(pub String);

impl core::str::FromStr for Outcome {
    type Err = UnknownOutcome;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Outcome::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or_else(|| UnknownOutcome(s.to_string()))
    }
}

/// The state of one robot after one step (step 0 is the start).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Step number.
    pub step: u64,
    /// Simulated time (s).
    pub t_s: f64,
    /// Which robot (0 on single-robot maps).
    pub robot: usize,
    /// The robot's true pose.
    pub pose: Pose,
    /// The brain's pose estimate, if it keeps one.
    pub estimated: Option<Pose>,
    /// The name of the brain's state.
    pub state: &'static str,
    /// The last command the brain sent (after its limits).
    pub command: Command,
    /// The wheel rates the robot holds `[left, right]` (rad/s), after its motor limit.
    pub wheel_rates_rad_s: [f64; 2],
    /// The encoder readings `[left, right]` (ticks), as the brain last
    /// read them (through the noise, when there is noise).
    pub ticks: [i64; 2],
    /// The sensor distances the readings stand for (m), by each sensor's response.
    pub distances_m: Vec<f64>,
    /// The raw sensor readings, as the brain last read them (through the
    /// noise, when there is noise).
    pub readings: Vec<u32>,
    /// The ultrasonic ranges (m; infinite when nothing is in range);
    /// empty for a robot without sonar.
    pub ranges_m: Vec<f64>,
    /// What the brain would like drawn at this step.
    pub annotations: Vec<Annotation>,
}

/// How one robot's run went.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotResult {
    /// How it ended.
    pub outcome: Outcome,
    /// The step in which it ended.
    pub steps: u64,
    /// Simulated time when it ended (s).
    pub sim_time_s: f64,
    /// Length of its true path (m).
    pub path_length_m: f64,
    /// The smallest true distance between its body and any other solid (m);
    /// infinite when there was never anything else.
    pub min_clearance_m: f64,
    /// True distance from its final position to its goal (m).
    pub final_distance_to_goal_m: f64,
    /// Distance between its final true position and where its brain
    /// believed it was (m): the odometry's error; `None` when the brain
    /// keeps no estimate.
    pub final_estimate_error_m: Option<f64>,
    /// Its brain's states, with their colours, for legends.
    pub states: &'static [StateInfo],
    /// Why its brain stopped it, when the outcome is `fault`: the brain's
    /// own message (which sensor or encoder failed, and how it showed).
    pub fault: Option<String>,
    /// Why its brain gave up, when the outcome is `unreachable` and the
    /// brain says ([`Brain::unreachable_reason`]).
    pub reason: Option<String>,
}

/// A finished run. With one robot the top-level figures are that robot's;
/// with several, see the field docs and `robots`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The map's name.
    pub map_name: String,
    /// How it ended: with several robots, `goal` when all reached theirs,
    /// else `collision` if any collided, else `fault` if any faulted, else
    /// `unreachable` if any brain gave up, else `timeout`.
    pub outcome: Outcome,
    /// Steps taken (the step that ended the run counts).
    pub steps: u64,
    /// Simulated time (s): `steps × dt`.
    pub sim_time_s: f64,
    /// Length of the true path (m); with several robots, all paths together.
    pub path_length_m: f64,
    /// The smallest true distance between a robot's body and any other
    /// solid during the run (m); infinite on an empty map.
    pub min_clearance_m: f64,
    /// True distance from the final position to the goal (m); with several
    /// robots, the largest.
    pub final_distance_to_goal_m: f64,
    /// The odometry's error at the end (m, see
    /// [`RobotResult::final_estimate_error_m`]); with several robots, the largest.
    pub final_estimate_error_m: Option<f64>,
    /// Each robot's result, in map order.
    pub robots: Vec<RobotResult>,
    /// Each robot's goal (world frame, m), in map order.
    pub goals: Vec<[f64; 2]>,
    /// Every robot's state at every step while it was running, from step 0,
    /// ordered by step, then robot (empty when not recorded).
    pub samples: Vec<Sample>,
    /// The first robot's brain.
    pub brain: BrainRecord,
}

/// Which brain produced a result: its kind and every parameter that
/// differs from the kind's default (so defaults leave the record short).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct BrainRecord {
    /// The brain kind, e.g. `classic`.
    pub kind: String,
    /// Each changed parameter's value, by dotted key.
    pub changed: std::collections::BTreeMap<String, f64>,
}

impl BrainRecord {
    /// The record of `config`.
    pub fn of(config: &BrainConfig) -> Self {
        BrainRecord {
            kind: config.kind_name().to_string(),
            changed: config
                .changed()
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        }
    }
}

/// One robot's line in a run summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSummary {
    /// Index in the map.
    pub robot: usize,
    /// How it ended.
    pub outcome: Outcome,
    /// The step it ended in.
    pub steps: u64,
    /// Simulated time when it ended (s).
    pub sim_time_s: f64,
    /// Length of its path (m).
    pub path_length_m: f64,
    /// Why its brain stopped it, when its outcome is `fault`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
    /// Why its brain gave up, when its outcome is `unreachable`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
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
    /// Why the brain stopped the robot, when the outcome is `fault` (with
    /// several robots, the first that faulted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<&'a str>,
    /// Why the brain gave up, when the outcome is `unreachable` (with
    /// several robots, the first that gave up with a reason).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<&'a str>,
    /// Each robot's outcome, on maps with several robots.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robots: Option<Vec<RobotSummary>>,
    /// The brain (the first robot's, which every robot of a `sobot run` shares).
    pub brain: BrainRecord,
}

impl RunResult {
    /// The summary of this run.
    pub fn summary(&self) -> Summary<'_> {
        let robots = (self.robots.len() > 1).then(|| {
            self.robots
                .iter()
                .enumerate()
                .map(|(robot, r)| RobotSummary {
                    robot,
                    outcome: r.outcome,
                    steps: r.steps,
                    sim_time_s: r.sim_time_s,
                    path_length_m: r.path_length_m,
                    fault: r.fault.clone(),
                    reason: r.reason.clone(),
                })
                .collect()
        });
        Summary {
            map: &self.map_name,
            outcome: self.outcome,
            steps: self.steps,
            sim_time_s: self.sim_time_s,
            path_length_m: self.path_length_m,
            fault: self.robots.iter().find_map(|r| r.fault.as_deref()),
            reason: self.unreachable_reason(),
            robots,
            brain: self.brain.clone(),
        }
    }

    /// Why the run ended `unreachable`, when a brain said: with several
    /// robots, the first that gave up with a reason; `None` for any other
    /// outcome.
    pub fn unreachable_reason(&self) -> Option<&str> {
        (self.outcome == Outcome::Unreachable)
            .then(|| self.robots.iter().find_map(|r| r.reason.as_deref()))
            .flatten()
    }

    /// The samples of one robot, in step order.
    pub fn samples_of(&self, robot: usize) -> impl Iterator<Item = &Sample> + '_ {
        self.samples.iter().filter(move |s| s.robot == robot)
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
    /// The noise configuration cannot be used on this robot.
    #[error("noise: {0}")]
    Noise(#[from] NoiseError),
}

/// Where one robot starts, what it heads for, and the brain that drives it.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Its body and sensors.
    pub description: RobotDescription,
    /// Start pose (world frame).
    pub start: Pose,
    /// Goal (world frame, m).
    pub goal: [f64; 2],
    /// Its brain.
    pub brain: BrainConfig,
}

impl Map {
    /// The robots to simulate: each placement's start and goal with its
    /// description (one per placement, in order, as
    /// [`Map::descriptions`] or [`Map::load_with_robots`] give them),
    /// every one driven by a brain made from `brain`, for
    /// [`Simulation::with_robots`](crate::sim::Simulation::with_robots).
    pub fn robot_specs(
        &self,
        descriptions: Vec<RobotDescription>,
        brain: &BrainConfig,
    ) -> Vec<RobotSpec> {
        self.placements()
            .iter()
            .zip(descriptions)
            .map(|(p, description)| {
                let [x, y, theta] = p.start;
                RobotSpec {
                    description,
                    start: Pose::new(x, y, theta),
                    goal: p.goal,
                    brain: brain.clone(),
                }
            })
            .collect()
    }
}

/// One robot's brain and bookkeeping.
struct Agent {
    brain: Box<dyn Brain>,
    goal: [f64; 2],
    last_pose: Pose,
    path_length_m: f64,
    min_clearance_m: f64,
    /// Where the clearance was last measured, and a lower bound of it there.
    clearance_at: (Pose, f64),
    body_radius_m: f64,
    command: Command,
    outcome: Option<(Outcome, u64)>,
    /// The brain's message when it stopped on a fault.
    fault: Option<String>,
    /// The brain's reason when it gave up.
    reason: Option<String>,
    /// The noise and faults between its brain and its body; `None` (and
    /// nothing wrapped) without noise. Boxed: the streams' buffers are
    /// large, and most runs have none.
    noise: Option<Box<RobotNoise>>,
}

/// How far beyond the smallest clearance so far a clearance query looks (m).
const CLEARANCE_HORIZON_M: f64 = 0.1;

/// Below this many robots a step runs on one thread: rayon's hand-off costs
/// more than it saves.
const PARALLEL_FROM: usize = 64;

/// Robots on a map, each driven by its own brain.
pub struct Simulation {
    world: World,
    agents: Vec<Agent>,
    options: RunOptions,
    map_name: String,
    step: u64,
    /// The first robot's brain, for the result.
    brain: BrainRecord,
}

impl core::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Simulation")
            .field("map", &self.map_name)
            .field("robots", &self.agents.len())
            .field("step", &self.step)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// A simulation of the map's robots (its `start` and `goal`, or each of
    /// its `[[robots]]`), every one a `robot` under the classic supervisor,
    /// at step 0.
    ///
    /// # Errors
    /// [`SimError`] when the world cannot be built or the options are not
    /// positive and finite.
    pub fn new(map: &Map, robot: &RobotDescription, options: RunOptions) -> Result<Self, SimError> {
        Self::with_brain(map, robot, &BrainConfig::classic(), options)
    }

    /// As [`Simulation::new`], every robot driven by a brain made from `brain`.
    ///
    /// # Errors
    /// As [`Simulation::new`].
    pub fn with_brain(
        map: &Map,
        robot: &RobotDescription,
        brain: &BrainConfig,
        options: RunOptions,
    ) -> Result<Self, SimError> {
        let specs: Vec<RobotSpec> = map
            .placements()
            .iter()
            .map(|p| {
                let [x, y, theta] = p.start;
                RobotSpec {
                    description: robot.clone(),
                    start: Pose::new(x, y, theta),
                    goal: p.goal,
                    brain: brain.clone(),
                }
            })
            .collect();
        Self::with_robots(map, &specs, options)
    }

    /// A simulation of these robots on `map`'s obstacles (the map's own
    /// robots are not used), at step 0.
    ///
    /// # Errors
    /// As [`Simulation::new`].
    pub fn with_robots(
        map: &Map,
        robots: &[RobotSpec],
        options: RunOptions,
    ) -> Result<Self, SimError> {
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
        if robots.is_empty() {
            return Err(SimError::Options(
                "a simulation needs at least one robot".into(),
            ));
        }
        let mut world = World::with_obstacles(&map.obstacles)?;
        for r in robots {
            world.add_robot(r.description.clone(), r.start)?;
        }
        world.refresh();
        let agents = robots
            .iter()
            .enumerate()
            .map(|(i, r)| Agent {
                brain: r.brain.build(&BrainSetup {
                    robot: &r.description,
                    start: r.start,
                    goal: r.goal,
                }),
                goal: r.goal,
                last_pose: r.start,
                path_length_m: 0.0,
                min_clearance_m: world
                    .clearance_below(i, f64::INFINITY)
                    .unwrap_or(f64::INFINITY),
                clearance_at: (r.start, f64::NEG_INFINITY),
                body_radius_m: r.description.body_radius_m(),
                command: Command::default(),
                outcome: None,
                fault: None,
                reason: None,
                noise: None,
            })
            .collect();
        let simulation = Simulation {
            world,
            agents,
            options,
            map_name: map.display_name().to_string(),
            step: 0,
            brain: BrainRecord::of(&robots[0].brain),
        };
        match &map.noise {
            Some(noise) => simulation.with_noise(noise),
            None => Ok(simulation),
        }
    }

    /// The simulation with every robot seen by its brain through `noise`
    /// (instead of the map's `[noise]` table, if it has one). Each robot's
    /// streams are keyed by the noise seed, the map's name and the robot's
    /// index. A configuration that changes nothing (`none`, scale 0) wraps
    /// nothing: the run is the run without noise, byte for byte. Call it
    /// before the first step.
    ///
    /// # Errors
    /// [`SimError::Noise`] when the configuration is out of range or names
    /// a sensor a robot does not have; [`SimError::Options`] after the
    /// first step.
    pub fn with_noise(mut self, noise: &NoiseConfig) -> Result<Self, SimError> {
        if self.step > 0 {
            return Err(SimError::Options(
                "noise must be set before the first step".into(),
            ));
        }
        for (i, (agent, robot)) in self.agents.iter_mut().zip(self.world.robots()).enumerate() {
            noise.validate(robot.description())?;
            agent.noise = noise
                .robot_noise(robot.description(), &self.map_name, i)?
                .map(Box::new);
        }
        Ok(self)
    }

    /// Whether any robot runs with noise or faults.
    pub fn noisy(&self) -> bool {
        self.agents.iter().any(|a| a.noise.is_some())
    }

    /// Advances one step: the world, then every running robot's supervisor.
    /// Returns the run's outcome once every robot has finished (and does
    /// nothing more after that).
    pub fn step(&mut self) -> Option<Outcome> {
        if self.finished() {
            return Some(self.outcome());
        }
        let dt = self.options.dt_s;
        self.world.step(dt);
        self.step += 1;
        let step = self.step;

        // Bookkeeping that reads the world: path length and clearance.
        let world = &self.world;
        let track = |(i, agent): (usize, &mut Agent)| {
            if agent.outcome.is_some() {
                return;
            }
            let robot = &world.robots()[i];
            agent.path_length_m += (robot.pose().position() - agent.last_pose.position()).norm();
            agent.last_pose = robot.pose();
            // The clearance can only have shrunk by as much as the body moved
            // since it was last measured: skip the query while that cannot
            // beat the smallest clearance so far.
            let moved = (robot.pose().position() - agent.clearance_at.0.position()).norm()
                + agent.body_radius_m
                    * normalize_angle(robot.pose().theta - agent.clearance_at.0.theta).abs();
            if agent.clearance_at.1 - moved < agent.min_clearance_m {
                // Measure a little beyond the record, so the bound lasts a few steps.
                let horizon = agent.min_clearance_m + CLEARANCE_HORIZON_M;
                let measured = world.clearance_below(i, horizon);
                if let Some(c) = measured {
                    agent.min_clearance_m = agent.min_clearance_m.min(c);
                }
                agent.clearance_at = (robot.pose(), measured.unwrap_or(horizon));
            }
            if robot.collided() {
                agent.outcome = Some((Outcome::Collision, step));
            }
        };
        if self.agents.len() >= PARALLEL_FROM {
            self.agents.par_iter_mut().enumerate().for_each(track);
        } else {
            self.agents.iter_mut().enumerate().for_each(track);
        }

        // Every running robot's control step, through the HAL.
        let think = |(agent, robot): (&mut Agent, &mut SimRobot)| {
            if agent.outcome.is_some() {
                return;
            }
            let stepped = match agent.noise.as_deref_mut() {
                None => agent.brain.step(&mut AnyRangingRobot(robot), dt),
                Some(noise) => {
                    noise.set_time_s(step_time(step, dt));
                    agent
                        .brain
                        .step(&mut AnyRangingRobot(NoisyRobot::new(robot, noise)), dt)
                }
            };
            match stepped {
                Ok(report) => {
                    if let Some(command) = report.command {
                        agent.command = command;
                    }
                    match report.status {
                        Status::Driving => {}
                        Status::AtGoal => agent.outcome = Some((Outcome::Goal, step)),
                        Status::Unreachable => {
                            agent.outcome = Some((Outcome::Unreachable, step));
                            agent.reason = agent.brain.unreachable_reason().map(str::to_owned);
                        }
                    }
                }
                Err(error) => {
                    agent.outcome = Some((Outcome::Fault, step));
                    agent.fault = Some(error.to_string());
                }
            }
        };
        let robots = self.world.robots_mut();
        if self.agents.len() >= PARALLEL_FROM {
            self.agents
                .par_iter_mut()
                .zip(robots.par_iter_mut())
                .for_each(think);
        } else {
            self.agents
                .iter_mut()
                .zip(robots.iter_mut())
                .for_each(think);
        }

        // A robot that is done stays where it is, as an obstacle for the others.
        let timed_out = self.step >= self.options.max_steps();
        for (i, agent) in self.agents.iter_mut().enumerate() {
            if agent.outcome.is_none() && timed_out {
                agent.outcome = Some((Outcome::Timeout, step));
            }
            if agent.outcome.is_some() {
                self.world.park(i);
            }
        }
        self.finished().then(|| self.outcome())
    }

    fn finished(&self) -> bool {
        self.agents.iter().all(|a| a.outcome.is_some())
    }

    /// The run's outcome so far (see [`RunResult::outcome`]); `timeout`
    /// while robots are still running.
    fn outcome(&self) -> Outcome {
        let has = |o: Outcome| {
            self.agents
                .iter()
                .any(|a| a.outcome.map(|x| x.0) == Some(o))
        };
        if self
            .agents
            .iter()
            .all(|a| a.outcome.map(|x| x.0) == Some(Outcome::Goal))
        {
            Outcome::Goal
        } else if has(Outcome::Collision) {
            Outcome::Collision
        } else if has(Outcome::Fault) {
            Outcome::Fault
        } else if has(Outcome::Unreachable) {
            Outcome::Unreachable
        } else {
            Outcome::Timeout
        }
    }

    /// Robot `robot`'s state now.
    ///
    /// # Panics
    /// When there is no such robot.
    pub fn sample(&self, robot: usize) -> Sample {
        let r = &self.world.robots()[robot];
        let agent = &self.agents[robot];
        // What the brain saw: through the noise once it has read anything.
        let noise = agent.noise.as_deref();
        let readings = noise
            .and_then(RobotNoise::last_readings)
            .unwrap_or(r.readings())
            .to_vec();
        let ticks = noise.and_then(RobotNoise::last_ticks).unwrap_or(r.ticks());
        let mut annotations = Vec::new();
        agent.brain.annotations(&mut annotations);
        let distances_m = readings
            .iter()
            .zip(&r.description().sensors)
            .map(|(&reading, s)| s.response.distance(reading))
            .collect();
        Sample {
            step: self.step,
            t_s: step_time(self.step, self.options.dt_s),
            robot,
            pose: r.pose(),
            estimated: agent.brain.estimated_pose(),
            state: agent.brain.state(),
            command: agent.command,
            wheel_rates_rad_s: r.wheel_rates_rad_s(),
            ticks,
            distances_m,
            readings,
            ranges_m: r.ranges_m().to_vec(),
            annotations,
        }
    }

    /// Steps until every robot has finished. With `record`, every running
    /// robot's [`Sample`] at every step (from step 0) is kept in the result.
    pub fn run(mut self, record: bool) -> RunResult {
        let mut samples = Vec::new();
        let mut running: Vec<usize> = (0..self.agents.len()).collect();
        if record {
            samples.extend(running.iter().map(|&i| self.sample(i)));
        }
        let outcome = loop {
            let outcome = self.step();
            if record {
                // A robot's last sample is the step it finished in.
                samples.extend(running.iter().map(|&i| self.sample(i)));
                running.retain(|&i| self.agents[i].outcome.is_none());
            }
            if let Some(outcome) = outcome {
                break outcome;
            }
        };
        let dt = self.options.dt_s;
        let robots: Vec<RobotResult> = self
            .agents
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let (outcome, steps) = a.outcome.unwrap_or((Outcome::Timeout, self.step));
                let end = self.world.robots()[i].pose();
                let estimate_error = a
                    .brain
                    .estimated_pose()
                    .map(|e| (end.position() - e.position()).norm());
                RobotResult {
                    outcome,
                    steps,
                    sim_time_s: step_time(steps, dt),
                    path_length_m: a.path_length_m,
                    min_clearance_m: a.min_clearance_m,
                    final_distance_to_goal_m: (end.position() - nalgebra::Vector2::from(a.goal))
                        .norm(),
                    final_estimate_error_m: estimate_error,
                    states: a.brain.states(),
                    fault: a.fault.clone(),
                    reason: a.reason.clone(),
                }
            })
            .collect();
        RunResult {
            map_name: self.map_name,
            outcome,
            steps: self.step,
            sim_time_s: step_time(self.step, dt),
            path_length_m: robots.iter().map(|r| r.path_length_m).sum(),
            min_clearance_m: robots
                .iter()
                .map(|r| r.min_clearance_m)
                .fold(f64::INFINITY, f64::min),
            final_distance_to_goal_m: robots
                .iter()
                .map(|r| r.final_distance_to_goal_m)
                .fold(0.0, f64::max),
            final_estimate_error_m: robots
                .iter()
                .filter_map(|r| r.final_estimate_error_m)
                .reduce(f64::max),
            goals: self.agents.iter().map(|a| a.goal).collect(),
            robots,
            samples,
            brain: self.brain,
        }
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Robot `robot`'s brain.
    pub fn brain(&self, robot: usize) -> Option<&dyn Brain> {
        self.agents.get(robot).map(|a| &*a.brain)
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
