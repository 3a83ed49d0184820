//! The navigator: a brain that maps what its sensors see, plans a route
//! to the goal through its map, follows it behind a clearance guard, and
//! stops with a reason when the goal is out of reach.
//!
//! Like the classic supervisor it has only what a real robot has: its
//! sensor readings and encoder ticks (through the [HAL](crate::hal)), its
//! body description and its goal in its odometry frame. Each control step:
//!
//! 1. **Odometry and sensing** (the supervisor's own: [`Odometry`](crate::supervisor::Odometry) and its
//!    table-driven decoding of readings to distances and points).
//! 2. **Mapping** (`mapping.rs`, `grid.rs`): every beam marks the cells it
//!    crossed as seen; a hit puts an obstacle point in the map, lowering
//!    the clearance (distance to the nearest point, to the millimetre) of
//!    every cell within reach of it. The map is a fixed window of cells
//!    that follows the robot; obstacles are remembered out of sensor range
//!    and never erased, and the cells the robot drove over are marked.
//!    A robot with sonar (`sonar.rs`) also keeps, per cell, the evidence
//!    of its echoes: each echo raises it on the arc at its range and
//!    lowers it in the cone before; never an obstacle point.
//! 3. **Planning** (`planner.rs`, `path.rs`): A* over the window, unknown
//!    cells free, costs rising near obstacles, with the costs to the goal
//!    learned by earlier searches as heuristic (Adaptive A*) and a bucket
//!    open list; its cells are pulled taut into a few straight segments.
//!    Cells the sonar heard echoes from cost more (`sonar.echo_weight`),
//!    a soft cost that never closes the way.
//!    Routes keep the *planning radius* (circumscribed radius plus a
//!    margin) from every obstacle point where there is room, and at least
//!    the *squeeze radius* (the body's half width plus a margin) anywhere:
//!    a short squeeze costs less than a long detour, and is driven slowly.
//!    A new obstacle point near what remains of the route, the sonar's
//!    evidence risen on it, or the robot off its segment, means a replan;
//!    otherwise the route stands (costs only rise, so it is still the
//!    best; with sonar evidence, which can fall, nearly so).
//! 4. **Following** (`follower.rs`): turn on the spot towards the next
//!    waypoint when it is well off the nose, else drive at a speed falling
//!    with the heading error; stop at sharp corners and at the goal.
//! 5. **Staying clear** (`body.rs`, `escape.rs`, `manoeuvre.rs`): each
//!    command is checked against this step's readings (the clearance
//!    guard's test) and against the map (the body swept over two steps
//!    against the mapped points, which the beams may no longer see);
//!    where that would hold most of it back, a fan of slow commands is
//!    tried, then backing away (a cramped start first drives straight
//!    out, and a round body looks round before it does), and a place it
//!    stays stuck in (no command makes progress, or it is held there 3 s
//!    without getting nearer its waypoint) is marked blocked and planned
//!    round.
//! 6. **Termination** (`termination.rs`): no route on what was seen ends
//!    the run as unreachable, soundly; passages too narrow for the body,
//!    a driving budget that grows with the area seen, and a stall watch
//!    are the backstops that make every run end.
//!
//! `brain.rs` runs these phases each step; what the navigator draws on
//! plots and GIFs (its map, plan and waypoint) is in `brain/annotations.rs`.
//!
//! The brain the [`Navigator`] kind builds is a [`NavigatorBrain`] inside a
//! [`Guarded`] layer (`src/brain/guard/`), which
//! scales each wheel command so that no sensor reading says the body
//! would come nearer than the stop distance along the commanded motion,
//! inside a [`FaultMonitored`] layer (`src/brain/fault_monitor/`,
//! `monitor.enabled`), which stops the robot with outcome `fault` when a
//! sensor or an encoder fails. With the monitor on, the navigator adds
//! two rules of its own: a near reading that vanishes while the robot
//! stands still is a failed sensor (`vanished.rs`), and beside a sensor
//! long silent a very near reading is taken to reach into its beam when
//! commands are chosen, and without noise a surface a neighbour traces
//! closing in is carried on straight into a silent beam ahead, which
//! then holds the command back (`gaps.rs`). Under noise, `sensing.rs` tells
//! obstacles from noise at the floor of the IR sensors' range.
//!
//! ```
//! use sobot::brain::{BrainConfig, BrainSetup};
//! use sobot::brains::builtin_kind;
//! use sobot::geometry::Pose;
//! use sobot::hal::RobotDescription;
//!
//! let kind = builtin_kind("navigator").expect("built in");
//! let mut config = BrainConfig::new(kind);
//! config.set("plan.margin_m", 0.03)?;
//! let robot = RobotDescription::khepera_iii();
//! let brain = config.build(&BrainSetup { robot: &robot, start: Pose::default(), goal: [2.0, 0.5] });
//! assert_eq!(brain.state(), "DIRECT");
//! # Ok::<(), sobot::brain::ParamError>(())
//! ```

mod body;
mod brain;
mod config;
mod escape;
mod follower;
mod gaps;
mod grid;
mod manoeuvre;
mod mapping;
mod path;
mod planner;
mod sensing;
mod sonar;
mod termination;
mod vanished;

pub use brain::{NavState, NavigatorBrain, NavigatorStats};
pub use config::NavigatorSettings;
pub use termination::GiveUp;

use crate::brain::{
    Brain, BrainKind, BrainSetup, ClearanceGuard, FaultMonitor, FaultMonitored, GuardSettings,
    Guarded, ParamSpec,
};

/// The navigator's kind: `--brain navigator`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Navigator;

impl Navigator {
    /// The guarded navigator for `setup` with `settings`, as the kind builds it.
    pub fn guarded(setup: &BrainSetup<'_>, settings: NavigatorSettings) -> Guarded<NavigatorBrain> {
        let guard = ClearanceGuard::new(
            setup.robot,
            GuardSettings {
                stop_m: settings.guard_stop_m,
                horizon_s: settings.guard_horizon_s,
            },
        );
        Guarded::new(NavigatorBrain::new(setup, settings), guard)
    }
}

impl BrainKind for Navigator {
    fn name(&self) -> &'static str {
        "navigator"
    }

    fn description(&self) -> &'static str {
        "Maps what its sensors see, plans a route to the goal through its map (A*, replanned as it learns), follows it behind a clearance guard, and stops when the goal is out of reach."
    }

    fn params(&self) -> &'static [ParamSpec] {
        &config::SPECS
    }

    fn goal_radius_key(&self) -> Option<&'static str> {
        Some("goal.radius_m")
    }

    fn build(&self, values: &[f64], setup: &BrainSetup<'_>) -> Box<dyn Brain> {
        let settings = NavigatorSettings::from_values(values);
        let guarded = Navigator::guarded(setup, settings);
        if settings.fault_monitor >= 0.5 {
            let monitor = FaultMonitor::new(setup, settings.ir_noise_sd);
            Box::new(FaultMonitored::new(guarded, monitor))
        } else {
            Box::new(guarded)
        }
    }
}
