//! The navigator's control loop: sense, map, plan when the route is
//! blocked, follow it, and know when to stop.

use super::body::BodyCheck;
use super::config::NavigatorSettings;
use super::escape::{Escape, Situation, Steered, FREE_STEPS};
use super::follower::{Follower, Steering};
use super::gaps::GapGuard;
use super::grid::{Grid, BLOCKED, BLOCKED_AGAIN};
use super::mapping::{Forgetting, Mapper, MAX_REACH_M};
use super::path::Plan;
use super::planner::{CostTable, Planner, Query};
use super::sensing::IrInterpretation;
use super::sonar::SonarMapper;
use super::termination::{GiveUp, Progress, Watchdog};
use super::vanished::VanishWatch;
use crate::brain::{
    Annotation, Brain, BrainError, BrainRobot, BrainSetup, ClearanceGuard, GuardSettings,
    StateInfo, Status, StepReport,
};
use crate::controllers::{Command, Perception};
use crate::geometry::Pose;
use crate::supervisor::perceive::{self, Decoders};
use crate::supervisor::Odometry;
use nalgebra::Vector2;

mod annotations;

/// What the navigator is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavState {
    /// Driving along a route that goes straight to the goal.
    Direct,
    /// Driving along a route round mapped obstacles.
    Detour,
    /// Turning on the spot towards the next waypoint.
    Turn,
    /// Driving through a passage narrower than the planning radius allows.
    Squeeze,
    /// Nearer an obstacle than the planning radius: getting away first.
    Escape,
    /// At the goal, stopped.
    AtGoal,
    /// Stopped: the goal is out of reach (see [`NavigatorBrain::verdict`]).
    Unreachable,
}

/// The navigator's states, in legend order, with their colours.
static STATES: [StateInfo; 7] = [
    StateInfo {
        name: "DIRECT",
        label: "straight for the goal",
        color: [31, 119, 180],
    },
    StateInfo {
        name: "DETOUR",
        label: "round mapped obstacles",
        color: [255, 127, 14],
    },
    StateInfo {
        name: "TURN",
        label: "turn on the spot",
        color: [148, 103, 189],
    },
    StateInfo {
        name: "SQUEEZE",
        label: "tight passage",
        color: [140, 86, 75],
    },
    StateInfo {
        name: "ESCAPE",
        label: "away from an obstacle",
        color: [214, 39, 40],
    },
    StateInfo {
        name: "AT_GOAL",
        label: "at goal",
        color: [23, 190, 207],
    },
    StateInfo {
        name: "UNREACHABLE",
        label: "goal unreachable",
        color: [40, 40, 40],
    },
];

impl NavState {
    /// Its name, colour and legend label.
    pub fn info(self) -> &'static StateInfo {
        let i = match self {
            NavState::Direct => 0,
            NavState::Detour => 1,
            NavState::Turn => 2,
            NavState::Squeeze => 3,
            NavState::Escape => 4,
            NavState::AtGoal => 5,
            NavState::Unreachable => 6,
        };
        &STATES[i]
    }
}

/// Counts of what the navigator did, for evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NavigatorStats {
    /// Routes planned.
    pub plans: u64,
    /// Cells the planner expanded, all searches together.
    pub expansions: u64,
    /// Verdict searches (keeping only the tight radius).
    pub tight_searches: u64,
    /// Times the map window moved.
    pub recentres: u64,
    /// Times the robot got stuck and marked the way ahead blocked.
    pub blocks: u64,
    /// Steps on which a manoeuvre replaced the follower's command.
    pub manoeuvres: u64,
    /// Plans made because a newly mapped point blocked the route.
    pub blocked_plans: u64,
    /// Plans made because the robot was off its route.
    pub off_route_plans: u64,
    /// Where its time went: turning on the spot towards its waypoint (ms).
    pub turning_ms: u64,
    /// ...in manoeuvres (slides, the fan of commands when held back, the
    /// look round a cramped start: ms).
    pub manoeuvring_ms: u64,
    /// ...following a route through a squeeze, at the squeeze speed (ms).
    pub squeezing_ms: u64,
    /// The way it would have driven more at its top speed, following its
    /// route, but for the follower slowing for heading errors, squeezes
    /// and waypoints where it stops to turn (mm).
    pub slowed_mm: u64,
    /// The way the clearance checks (the guard's and the map's) cut from
    /// the follower's commands (mm).
    pub held_back_mm: u64,
}

/// Where the navigator's time went, as [`NavigatorStats`] reports it (s, m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct TimeUse {
    turning_s: f64,
    manoeuvring_s: f64,
    squeezing_s: f64,
    slowed_m: f64,
    held_back_m: f64,
}

impl TimeUse {
    /// Counts a step of `dt_s` in which the follower steered so, the
    /// robot was sent `command` (top speed `v_max`), and it escaped
    /// (`manoeuvring`) or followed a squeeze (`careful`).
    fn add(
        &mut self,
        dt_s: f64,
        manoeuvring: bool,
        steering: &Steering,
        command: Command,
        v_max: f64,
        careful: bool,
    ) {
        if manoeuvring {
            self.manoeuvring_s += dt_s;
        } else if steering.turning {
            self.turning_s += dt_s;
        } else {
            let asked = steering.command.v_m_s;
            self.slowed_m += (v_max - asked).max(0.0) * dt_s;
            self.held_back_m += (asked - command.v_m_s).max(0.0) * dt_s;
            self.squeezing_s += if careful { dt_s } else { 0.0 };
        }
    }
}

/// The navigator: maps what its sensors see, plans a route to the goal
/// through it, follows the route, replans when the route turns out
/// blocked, and gives up only with a reason ([`GiveUp`]).
#[derive(Debug, Clone)]
pub struct NavigatorBrain {
    settings: NavigatorSettings,
    decoders: Decoders,
    readings: Vec<u32>,
    /// Which decoded IR hits are obstacles rather than noise.
    sensing: IrInterpretation,
    /// Near readings that vanish while the robot stands still: a failed
    /// sensor (with `monitor.enabled`).
    vanish: VanishWatch,
    /// The readings the guard chooses commands by: gaps beside near readings guarded.
    gaps: GapGuard,
    /// This step's readings as the guard takes them (gaps guarded, readings
    /// near touching taken as touching).
    guard_readings: Vec<u32>,
    /// The last sonar ranges, one per ranger (m).
    ranges_m: Vec<f64>,
    /// Whether `ranges_m` was read this step (the robot has rangers and
    /// offers them).
    ranged: bool,
    perception: Perception,
    odometry: Odometry,
    goal: Vector2<f64>,
    grid: Grid,
    mapper: Mapper,
    /// The sonar's mapper (echo evidence; nothing for a robot without rangers).
    sonar: SonarMapper,
    planner: Planner,
    /// Costs keeping the squeeze radius, and the planning radius where
    /// there is room.
    normal: CostTable,
    /// Costs keeping only the tight radius: for the verdict.
    tight: CostTable,
    plan: Plan,
    follower: Follower,
    /// The clearance test the guard applies, to choose commands it lets through.
    guard: ClearanceGuard,
    /// The same test against the map.
    body: BodyCheck,
    /// What replaces the follower's command in a cramped start or when
    /// held back.
    escape: Escape,
    /// Since when the robot has been held back here without getting
    /// nearer its waypoint (see [`HELD_LIMIT_S`]), the waypoint, and the
    /// nearest it has come to it since (m).
    held_since_s: Option<f64>,
    held_target: Vector2<f64>,
    held_best_m: f64,
    /// Whether the body is round (`RobotDescription::round_body_radius_m`):
    /// turning on the spot, it sweeps nothing.
    round_body: bool,
    watchdog: Watchdog,
    new_points: Vec<Vector2<f64>>,
    state: NavState,
    verdict: Option<GiveUp>,
    /// How many times it forgot the places it got stuck and tried again
    /// (see `termination.retries`).
    retried: u32,
    time_use: TimeUse,
    driven_m: f64,
    last_position: Vector2<f64>,
    /// The last steering direction (robot frame).
    heading: Vector2<f64>,
    time_s: f64,
    plan_radius_m: f64,
    tight_radius_m: f64,
    prefer_mm: u8,
    /// The body's circumscribed radius (m).
    body_radius_m: f64,
    /// The cost tables' radii as built (mm): squeeze, tight, soft.
    radii_mm: [u8; 3],
    replans: u64,
    tight_searches: u64,
    recentres: u64,
    blocks: u64,
    blocked_plans: u64,
    off_route_plans: u64,
}

impl NavigatorBrain {
    /// A navigator for `setup`'s robot and goal with these settings.
    pub fn new(setup: &BrainSetup<'_>, settings: NavigatorSettings) -> Self {
        let robot = setup.robot;
        let n = robot.sensors.len();
        let s = settings;
        let body = robot.body_radius_m();
        let cell = s.cell_m;
        let plan_radius = (body + s.margin_m).min(MAX_REACH_M);
        let soft = (plan_radius + s.soft_band_m).min(MAX_REACH_M);
        let tight_radius = (body - cell * core::f64::consts::FRAC_1_SQRT_2 - s.tight_tolerance_m)
            .clamp(0.0, plan_radius);
        // Turning on the spot, a round body sweeps nothing.
        let round_body = robot.round_body_radius_m().is_some();
        // The narrowest the body can drive through, lined up: its half
        // width across its direction of travel, plus a margin.
        let half_width = robot.half_width_m();
        let squeeze_radius = (half_width + s.squeeze_margin_m).clamp(tight_radius, plan_radius);
        let (plan_mm, soft_mm, squeeze_mm) =
            (mm_up(plan_radius), mm_up(soft), mm_up(squeeze_radius));
        let tight_mm = (tight_radius * 1000.0)
            .floor()
            .clamp(0.0, squeeze_mm as f64) as u8;
        let v_max = robot.max_speed_m_s * s.speed_fraction;
        let omega_max = robot.max_turn_rate_rad_s * s.turn_rate_fraction;
        let side = s.window_cells.round().clamp(16.0, 4096.0) as usize;
        let start = setup.start.position();
        let goal = Vector2::from(setup.goal);
        let forgetting = Forgetting {
            misses: s.forget_misses.round().clamp(0.0, 255.0) as u8,
            limit: s.forget_limit.round().clamp(0.0, 255.0) as u8,
            empty_m: s.forget_empty_m,
        };
        let mut grid = Grid::new(cell, side, window_centre(start, goal, side as f64 * cell));
        if forgetting.misses > 0 {
            grid = grid.keeping_points();
        }
        NavigatorBrain {
            settings: s,
            decoders: perceive::decoders(&robot.sensors),
            readings: vec![0; n],
            sensing: IrInterpretation::new(&robot.sensors, s.ir_noise_sd),
            vanish: VanishWatch::new(n),
            gaps: GapGuard::new(robot),
            guard_readings: Vec::with_capacity(n),
            ranges_m: vec![f64::INFINITY; robot.rangers.len()],
            ranged: false,
            perception: Perception {
                distances_m: vec![0.0; n],
                detections: vec![false; n],
                obstacle_points: vec![Vector2::zeros(); n],
            },
            odometry: Odometry::new(
                setup.start,
                robot.wheel_radius_m,
                robot.wheel_base_m,
                robot.ticks_per_revolution,
            ),
            goal,
            grid,
            mapper: Mapper::new(&robot.sensors, soft).with_forgetting(forgetting),
            sonar: SonarMapper::new(&robot.rangers),
            planner: Planner::default(),
            normal: normal_costs(&s, squeeze_mm, plan_mm, soft_mm),
            tight: tight_costs(&s, tight_mm, plan_mm, soft_mm),
            plan: Plan::default(),
            follower: Follower::new(
                robot,
                s.kp,
                s.turn_in_place_rad,
                s.full_speed_rad,
                v_max,
                omega_max,
            ),
            guard: ClearanceGuard::new(
                robot,
                GuardSettings {
                    stop_m: s.guard_stop_m,
                    horizon_s: s.guard_horizon_s,
                },
            ),
            body: BodyCheck::new(robot, s.map_stop_m),
            escape: Escape::new(robot, v_max, omega_max),
            held_since_s: None,
            held_target: Vector2::zeros(),
            held_best_m: f64::INFINITY,
            round_body,
            watchdog: Watchdog::new(s.budget_base_m, s.budget_per_m2, s.budget_cap_m, s.stall_s),
            new_points: Vec::with_capacity(n),
            state: NavState::Direct,
            verdict: None,
            retried: 0,
            time_use: TimeUse::default(),
            driven_m: 0.0,
            last_position: start,
            heading: Vector2::zeros(),
            time_s: 0.0,
            plan_radius_m: plan_mm as f64 / 1000.0,
            tight_radius_m: tight_mm as f64 / 1000.0,
            prefer_mm: prefer_mm(&s, plan_radius, plan_mm),
            body_radius_m: body,
            radii_mm: [squeeze_mm, tight_mm, soft_mm],
            replans: 0,
            tight_searches: 0,
            recentres: 0,
            blocks: 0,
            blocked_plans: 0,
            off_route_plans: 0,
        }
    }

    /// What it is doing.
    pub fn nav_state(&self) -> NavState {
        self.state
    }

    /// Why it gave up, once it has.
    pub fn verdict(&self) -> Option<GiveUp> {
        self.verdict
    }

    /// Its settings.
    pub fn settings(&self) -> &NavigatorSettings {
        &self.settings
    }

    /// The radius routes keep from mapped obstacles, and the smaller one
    /// only tight passages use (m).
    pub fn radii_m(&self) -> (f64, f64) {
        (self.plan_radius_m, self.tight_radius_m)
    }

    /// The route it follows: its corners from where it was planned
    /// (odometry frame, m), and the index of the one being driven to.
    pub fn route(&self) -> (&[Vector2<f64>], usize) {
        (&self.plan.waypoints, self.plan.next)
    }

    /// Counts of what it did.
    pub fn stats(&self) -> NavigatorStats {
        NavigatorStats {
            plans: self.replans,
            expansions: self.planner.expansions,
            tight_searches: self.tight_searches,
            recentres: self.recentres,
            blocks: self.blocks,
            manoeuvres: self.escape.manoeuvres,
            blocked_plans: self.blocked_plans,
            off_route_plans: self.off_route_plans,
            turning_ms: (self.time_use.turning_s * 1000.0).round() as u64,
            manoeuvring_ms: (self.time_use.manoeuvring_s * 1000.0).round() as u64,
            squeezing_ms: (self.time_use.squeezing_s * 1000.0).round() as u64,
            slowed_mm: (self.time_use.slowed_m * 1000.0).round() as u64,
            held_back_mm: (self.time_use.held_back_m * 1000.0).round() as u64,
        }
    }

    /// Distance driven by the odometry's account (m).
    pub fn driven_m(&self) -> f64 {
        self.driven_m
    }

    fn sense(&mut self, robot: &mut BrainRobot<'_>) -> Result<(), BrainError> {
        robot
            .read_proximity_sensors(&mut self.readings)
            .map_err(BrainError::Hardware)?;
        self.ranged = false;
        if !self.ranges_m.is_empty() && self.settings.sonar_trust_m > 0.0 {
            if let Some(sonar) = robot.range_sensors() {
                sonar
                    .read_ranges(&mut self.ranges_m)
                    .map_err(BrainError::Hardware)?;
                self.ranged = true;
            }
        }
        let ticks = robot.read_wheel_encoders().map_err(BrainError::Hardware)?;
        self.odometry.update(ticks);
        self.sensing.interpret(&mut self.readings);
        perceive::perceive(&self.decoders, &self.readings, &mut self.perception).map_err(|e| {
            BrainError::Fault(format!(
                "sensor {} read {}, which it cannot produce",
                e.sensor, e.reading
            ))
        })?;
        let trust = self.settings.ir_trust_m;
        for (hit, &d) in self
            .perception
            .detections
            .iter_mut()
            .zip(&self.perception.distances_m)
        {
            *hit &= d <= trust;
        }
        Ok(())
    }

    /// Under noise, widens the planning radius to the body's radius plus
    /// what its sensors cannot tell from touching (see
    /// [`IrInterpretation::touch_span_widest_m`]), where that is more
    /// than the body's radius plus `plan.margin_m`: a route then keeps the
    /// body as far from what is mapped as its sensors can still measure.
    /// It only ever widens (so that every cost only rises, and what the
    /// searches learned of costs to the goal stays a lower bound), and
    /// never beyond the soft band's outer edge, out to which the map
    /// holds clearances.
    fn widen_for_noise(&mut self) {
        let span = self.sensing.touch_span_widest_m();
        let [squeeze_mm, tight_mm, soft_mm] = self.radii_mm;
        let wanted = mm_up(self.body_radius_m + span).min(soft_mm);
        let plan_mm = (self.plan_radius_m * 1000.0).round() as u8;
        if wanted <= plan_mm {
            return;
        }
        let s = &self.settings;
        self.normal = normal_costs(s, squeeze_mm, wanted, soft_mm);
        self.tight = tight_costs(s, tight_mm, wanted, soft_mm);
        self.plan_radius_m = wanted as f64 / 1000.0;
        self.prefer_mm = prefer_mm(s, self.plan_radius_m, wanted);
        self.plan.clear();
    }

    /// Plans a route from `here`: keeping the planning radius where there
    /// is room and at least the squeeze radius everywhere, round the places
    /// marked blocked. With no route, why not: none even for the tight
    /// radius on what was seen ([`GiveUp::NoRoute`]), or only through
    /// passages narrower than the body can drive or where it got stuck
    /// ([`GiveUp::Impassable`]).
    fn replan(&mut self, here: Vector2<f64>) -> Result<(), GiveUp> {
        self.replans += 1;
        let query = Query {
            start: [here.x, here.y],
            goal: [self.goal.x, self.goal.y],
            goal_radius_m: self.settings.goal_radius_m,
            // Sonar evidence can fall, so costs learned with it would not
            // stay lower bounds (see `super::sonar`).
            learn: !self.ranged,
            avoid_blocked: true,
        };
        let Some(route) = self.planner.search(&mut self.grid, &self.normal, &query) else {
            self.plan.clear();
            self.tight_searches += 1;
            // Only what was seen decides that the goal is out of reach.
            let verdict = Query {
                learn: false,
                avoid_blocked: false,
                ..query
            };
            let narrow = self.planner.search(&mut self.grid, &self.tight, &verdict);
            // Routes left only through places it got stuck: those may have
            // held it back for a while only (noise, a manoeuvre that ran
            // out); forget them and try again, a bounded number of times.
            if narrow.is_some() && f64::from(self.retried) < self.settings.retries {
                let through_stuck = Query {
                    avoid_blocked: false,
                    ..verdict
                };
                if self
                    .planner
                    .search(&mut self.grid, &self.normal, &through_stuck)
                    .is_some()
                {
                    self.retried += 1;
                    self.grid.unblock();
                    return self.replan(here);
                }
            }
            return Err(if narrow.is_some() {
                GiveUp::Impassable
            } else {
                GiveUp::NoRoute
            });
        };
        self.plan.pull_taut(
            &self.grid,
            self.planner.path(),
            here,
            self.goal,
            route.leaves_window,
            self.prefer_mm,
        );
        Ok(())
    }

    /// Whether the segment being driven squeezes through a passage
    /// narrower than the planning radius allows.
    fn squeezing(&self) -> bool {
        let k = self.plan.next.max(1) - 1;
        self.plan
            .clearance_mm
            .get(k)
            .is_some_and(|&c| (c as f64) < self.plan_radius_m * 1000.0 - 0.5)
    }

    /// Whether the robot, held back this step or sliding out of a hold
    /// (`engaged`), has been held at `here` for [`HELD_LIMIT_S`] without
    /// coming [`HELD_PROGRESS_M`] nearer `target`: then the way ahead is to
    /// be marked blocked, as when no command makes progress at all.
    ///
    /// Why: the stuck rule counts only steps on which no command of the fan
    /// makes progress, and a slide or a fan command that gains a
    /// millimetre starts it again. Held by the guard where the map shows
    /// the route open (a surface the beams see only from the side, traced
    /// on into a silent beam ahead), the robot could creep up, be held,
    /// back off a slide's length and drive up again, or dither in place a
    /// millimetre at a time, for tens of seconds (Khepera IV maps 167,
    /// 400 and 719 shuttled so for about 15 s, 887 dithered until the
    /// stall watch gave up). The watch ends once the robot has driven
    /// free for a while or its waypoint moved (a new route).
    fn held_without_progress(
        &mut self,
        engaged: bool,
        here: Vector2<f64>,
        target: Vector2<f64>,
    ) -> bool {
        if !engaged {
            if self.escape.free_steps >= FREE_STEPS {
                self.held_since_s = None;
            }
            return false;
        }
        let distance = (target - here).norm();
        let fresh = (target - self.held_target).norm() > HELD_PROGRESS_M
            || distance < self.held_best_m - HELD_PROGRESS_M;
        match self.held_since_s {
            Some(since) if !fresh => {
                self.held_best_m = self.held_best_m.min(distance);
                if self.time_s - since >= HELD_LIMIT_S {
                    self.held_since_s = None;
                    return true;
                }
            }
            _ => {
                self.held_since_s = Some(self.time_s);
                self.held_target = target;
                self.held_best_m = distance;
            }
        }
        false
    }

    /// Marks blocked the disc just ahead of the robot at `here` on its way
    /// to `target` (never the robot's own cell). When every cell of it is
    /// marked so already, the robot got stuck in the same place again: its
    /// cells are marked blocked again, and the route pulled taut keeps out
    /// of them (see [`super::path`]).
    fn block_towards(&mut self, here: Vector2<f64>, target: Vector2<f64>) {
        self.blocks += 1;
        let to = target - here;
        let d = to.norm();
        let centre = if d > 1e-9 {
            here + to * (0.1f64.min(d) / d)
        } else {
            here
        };
        let r = self.settings.block_radius_m;
        let g = &mut self.grid;
        let own = g.cell_of([here.x, here.y]);
        let lo = g.cell_of([centre.x - r, centre.y - r]);
        let hi = g.cell_of([centre.x + r, centre.y + r]);
        let mut disc = Vec::new();
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                let c = g.centre_of([x, y]);
                if [x, y] == own || (c[0] - centre.x).hypot(c[1] - centre.y) > r {
                    continue;
                }
                if let Some(i) = g.interior_index_of([x, y]) {
                    disc.push((i, [x, y]));
                }
            }
        }
        let again = disc.iter().all(|&(i, _)| g.flags[i] & BLOCKED != 0);
        for (i, c) in disc {
            g.mark(i, c, if again { BLOCKED_AGAIN } else { BLOCKED });
        }
    }

    /// Keeps the map window round the robot at `pose` and folds in this
    /// step's readings; returns whether the sonar heard something new.
    fn update_map(&mut self, pose: &Pose) -> bool {
        let here = pose.position();
        let side = self.grid.side;
        if !self.grid.well_inside([here.x, here.y], side / 8) {
            let window_m = side as f64 * self.grid.cell_m;
            self.grid.recentre(window_centre(here, self.goal, window_m));
            self.plan.clear();
            self.recentres += 1;
        }
        self.new_points.clear();
        self.mapper
            .integrate(&mut self.grid, pose, &self.perception, &mut self.new_points);
        let heard = self.ranged
            && self.sonar.integrate(
                &mut self.grid,
                pose,
                &self.ranges_m,
                self.settings.sonar_trust_m,
            );
        self.mapper.visit(&mut self.grid, pose);
        heard
    }

    /// Replans when the route is gone, blocked, left behind or used up,
    /// for the robot at `here` (`heard`: the sonar heard something new);
    /// why not, when the goal is out of reach.
    fn keep_or_replan(&mut self, here: Vector2<f64>, heard: bool) -> Result<(), GiveUp> {
        let radius = self.plan_radius_m;
        let empty = self.plan.is_empty();
        let blocked = !empty
            && (self
                .new_points
                .iter()
                .any(|&p| self.plan.blocked_by(here, p, radius))
                || heard && self.plan.echo_rose(&self.grid, here, ECHO_REPLAN_RISE));
        let mut replan = empty || blocked;
        if !replan {
            self.plan.advance(here, self.settings.waypoint_radius_m);
            replan = self.plan.distance_from_route(here) > self.settings.off_route_m;
            self.off_route_plans += replan as u64;
        }
        self.blocked_plans += blocked as u64;
        let progress = Progress {
            now_s: self.time_s,
            distance_to_goal_m: (here - self.goal).norm(),
            driven_m: self.driven_m,
            seen_cells: self.grid.seen_cells,
            occupied_cells: self.grid.occupied_cells + self.grid.blocked_cells,
            cell_area_m2: self.grid.cell_m * self.grid.cell_m,
        };
        if let Some(reason) = self.watchdog.check(&progress) {
            return Err(reason);
        }
        if replan {
            self.replan(here)?;
        }
        Ok(())
    }

    /// This step's clearance checks for the robot at `pose`: the readings
    /// the guard chooses commands by (gaps guarded, readings near touching
    /// taken as touching), and the body placed on the map.
    fn prepare_checks(&mut self, pose: &Pose) {
        self.guard_readings.clear();
        if self.settings.fault_monitor >= 0.5 {
            if self.ranged {
                self.gaps.heard(&self.ranges_m, pose);
            }
            self.guard_readings.extend_from_slice(self.gaps.readings(
                &self.readings,
                &self.perception,
                pose,
                self.sensing.exact(),
            ));
        } else {
            self.guard_readings.extend_from_slice(&self.readings);
        }
        // Driving straight out of its start (the way chosen on the first
        // step), a flat response's reading near its top may be touching
        // (see `super::sensing`).
        let starting = self.escape.starting();
        self.sensing
            .as_touching(&mut self.guard_readings, starting, pose);
        self.guard.observe(&self.guard_readings);
        self.body.prepare(&self.grid, pose);
    }

    /// The state to report for the robot at `here` this step.
    fn state_now(&self, here: Vector2<f64>, manoeuvring: bool, turning: bool) -> NavState {
        let here_cell = self
            .grid
            .interior_index_of(self.grid.cell_of([here.x, here.y]));
        let too_close = here_cell
            .is_some_and(|i| (self.grid.clearance_mm(i) as f64) < self.plan_radius_m * 1000.0);
        if too_close || manoeuvring {
            NavState::Escape
        } else if self.squeezing() {
            NavState::Squeeze
        } else if turning {
            NavState::Turn
        } else if self.plan.at_last_leg() && self.plan.waypoints.len() == 2 {
            NavState::Direct
        } else {
            NavState::Detour
        }
    }

    /// Stops the robot and ends the run with `state`.
    fn finish(
        &mut self,
        robot: &mut BrainRobot<'_>,
        state: NavState,
    ) -> Result<StepReport, BrainError> {
        self.state = state;
        self.heading = Vector2::zeros();
        robot
            .set_wheel_drive_rates(0.0, 0.0)
            .map_err(BrainError::Hardware)?;
        Ok(StepReport {
            status: if state == NavState::AtGoal {
                Status::AtGoal
            } else {
                Status::Unreachable
            },
            command: Some(Command::default()),
        })
    }
}

/// The route is replanned when the sonar evidence on it has risen by
/// more than this since it was planned.
const ECHO_REPLAN_RISE: u8 = 32;

/// Held back this long (s) without coming [`HELD_PROGRESS_M`] nearer its
/// waypoint, the robot marks the way ahead blocked (see
/// [`NavigatorBrain::held_without_progress`]): long enough for the fan to
/// turn it, or a slide (`escape::SLIDE_COMMIT_M`, about a second) to back it
/// out and the follower to drive it on round what held it; a shuttle of
/// slide and drive up again takes about two seconds.
const HELD_LIMIT_S: f64 = 3.0;

/// Metres as whole millimetres, rounded up, as the map's clearances count
/// them (254 at most).
fn mm_up(m: f64) -> u8 {
    (m * 1000.0).ceil().clamp(0.0, 254.0) as u8
}

/// The costs of routes: none nearer than the squeeze radius, a penalty
/// below the planning radius, a soft cost out to the soft band's edge,
/// and the sonar's evidence (all in mm).
fn normal_costs(s: &NavigatorSettings, squeeze_mm: u8, plan_mm: u8, soft_mm: u8) -> CostTable {
    CostTable::new(squeeze_mm, plan_mm, soft_mm, s.soft_weight, s.tight_penalty)
        .with_echo(s.echo_weight)
}

/// The costs of the verdict's search: none nearer than the tight radius,
/// otherwise as [`normal_costs`] without the sonar (all in mm).
fn tight_costs(s: &NavigatorSettings, tight_mm: u8, plan_mm: u8, soft_mm: u8) -> CostTable {
    CostTable::new(tight_mm, plan_mm, soft_mm, s.soft_weight, s.tight_penalty)
}

/// The clearance straightened routes keep where they can (mm): the
/// planning radius (m, and `plan_mm` as the map counts it) plus
/// `plan.prefer_clearance_m`.
fn prefer_mm(s: &NavigatorSettings, plan_radius_m: f64, plan_mm: u8) -> u8 {
    mm_up(plan_radius_m + s.prefer_clearance_m).max(plan_mm)
}

/// Nearer the waypoint by this (m) is progress out of a hold (creeping
/// in by the fan's millimetres is not).
const HELD_PROGRESS_M: f64 = 0.02;

/// Where to centre the map window: between the robot and the goal, but
/// no more than a quarter of the window from the robot.
fn window_centre(robot: Vector2<f64>, goal: Vector2<f64>, window_m: f64) -> [f64; 2] {
    let to_goal = goal - robot;
    let d = to_goal.norm();
    let c = if d > 0.0 {
        robot + to_goal * ((d / 2.0).min(window_m / 4.0) / d)
    } else {
        robot
    };
    [c.x, c.y]
}

impl Brain for NavigatorBrain {
    fn step(&mut self, robot: &mut BrainRobot<'_>, dt_s: f64) -> Result<StepReport, BrainError> {
        if matches!(self.state, NavState::AtGoal | NavState::Unreachable) {
            let status = if self.state == NavState::AtGoal {
                Status::AtGoal
            } else {
                Status::Unreachable
            };
            return Ok(StepReport {
                status,
                command: None,
            });
        }
        self.time_s += dt_s;
        if let Err(e) = self.sense(robot) {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(e);
        }
        self.widen_for_noise();
        let pose = self.odometry.pose;
        if self.settings.fault_monitor >= 0.5 {
            if let Some(i) = self.vanish.check(&pose, &self.perception) {
                let _ = robot.set_wheel_drive_rates(0.0, 0.0);
                return Err(BrainError::Fault(format!(
                    "navigator: sensor {i}'s near reading vanished while the robot stood still"
                )));
            }
        }
        let here = pose.position();
        self.driven_m += (here - self.last_position).norm();
        self.last_position = here;
        if (here - self.goal).norm() < self.settings.goal_radius_m {
            return self.finish(robot, NavState::AtGoal);
        }

        let heard = self.update_map(&pose);

        if let Err(reason) = self.keep_or_replan(here, heard) {
            self.verdict = Some(reason);
            return self.finish(robot, NavState::Unreachable);
        }

        // Follow the route.
        let Some(target) = self.plan.target() else {
            self.verdict = Some(GiveUp::NoRoute);
            return self.finish(robot, NavState::Unreachable);
        };
        let stop_there = self.plan.turn_at_target() > self.settings.turn_in_place_rad;
        let careful = self
            .squeezing()
            .then_some(self.follower.v_max * self.settings.squeeze_speed_fraction);
        let steering = self
            .follower
            .steer(&pose, target, stop_there, dt_s, careful);
        self.heading = steering.heading;
        let command = steering.command;
        // Kept clear of what the sensors read and of what the map holds;
        // where that holds most of the command back, a manoeuvre; with none
        // that makes progress for a while, the way ahead is blocked.
        self.prepare_checks(&pose);
        let (guard, body, grid) = (&self.guard, &self.body, &self.grid);
        // A round body turning on the spot sweeps nothing, so the map's
        // check has nothing to say about it: its bound of the body's
        // clearance rises and falls as the outline's points cross cells,
        // and held such turns back, most of all under noise, where the
        // robot then marked the way blocked and gave up (Khepera IV,
        // `realistic`: 714 of 900 solvable maps reached with the turns
        // checked so, 755 without). The guard still checks them.
        let round = self.round_body;
        let spin = |c: Command| round && c.v_m_s == 0.0;
        let allow = |c: Command| {
            let kept = guard.limit(c).0;
            if spin(kept) {
                kept
            } else {
                body.limit(grid, kept).0
            }
        };
        let passes = |c: Command| guard.keeps(c) && (spin(c) || body.keeps(grid, c));
        let allowed = allow(command);
        let held = allowed.v_m_s.abs() + allowed.omega_rad_s.abs() * 0.05
            < 0.25 * (command.v_m_s.abs() + command.omega_rad_s.abs() * 0.05);
        let situation = Situation {
            pose: &pose,
            goal: self.goal,
            target,
            perception: &self.perception,
            allowed,
            held,
            dt_s,
        };
        let Steered {
            mut command,
            manoeuvring,
            committed,
        } = self.escape.steer(&situation, command, allow, passes);
        let held_too_long = self.held_without_progress(held || committed, here, target);
        if held_too_long || self.escape.stuck_steps as f64 * dt_s >= self.settings.stuck_s {
            self.escape.stuck_steps = 0;
            self.block_towards(here, target);
            self.plan.clear();
        }
        if self.settings.fault_monitor >= 0.5 && self.gaps.guessed() {
            // What a silent sensor is taken to read holds the command back
            // here, before the outer guard, which sees the readings as they are.
            command = self.guard.limit(command).0;
        }
        self.time_use.add(
            dt_s,
            manoeuvring,
            &steering,
            command,
            self.follower.v_max,
            careful.is_some(),
        );
        let rates = self.follower.wheel_rates(command);
        if !(rates[0].is_finite() && rates[1].is_finite()) {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(BrainError::Fault(format!(
                "the follower produced a non-finite command {command:?}"
            )));
        }
        if let Err(e) = robot.set_wheel_drive_rates(rates[0], rates[1]) {
            let _ = robot.set_wheel_drive_rates(0.0, 0.0);
            return Err(BrainError::Hardware(e));
        }
        self.state = self.state_now(here, manoeuvring, steering.turning);
        Ok(StepReport {
            status: Status::Driving,
            command: Some(command),
        })
    }

    fn state(&self) -> &'static str {
        self.state.info().name
    }

    fn states(&self) -> &'static [StateInfo] {
        &STATES
    }

    fn unreachable_reason(&self) -> Option<&str> {
        self.verdict.map(GiveUp::describe)
    }

    fn estimated_pose(&self) -> Option<Pose> {
        Some(self.odometry.pose)
    }

    fn annotations(&self, out: &mut Vec<Annotation>) {
        self.draw(out);
    }
}
