//! Evaluates a brain on random maps and the shipped maps, with the run
//! loop's order (world step, collision check, brain step), against each
//! map's ground truth: with `--oracle`, the evaluation oracle's
//! (`sobot::oracle`); with `--truth`, a rough estimate made here (a 2 cm
//! clearance grid), from before the oracle existed.
//!
//! ```sh
//! cargo run --release --example navigator_eval -- --seeds 0..200
//!     [--brain navigator|classic|guarded-classic|both] [--maps DIR]
//!     [--oracle | --truth] [--show all|failures|bad|ratio] [--trace SEED|FILE]
//!     [--robot NAME|FILE] [--noise NAME|FILE] [--noise-scale X] [--noise-seed N]
//!     [--fault sensor_dropout|sensor_stuck]
//! ```
//!
//! `--robot`, `--noise`, `--noise-scale` and `--noise-seed` mean what they
//! mean to `sobot batch` (the same random maps, the same noise streams).
//! `--fault KIND` adds to every map's noise one fault of that kind: sensor
//! `seed mod sensors` fails at `2 + seed mod 20` s (a sensor failing in
//! the middle of a run).
//!
//! For the navigator it also prints where its time went (turning on the
//! spot, manoeuvring, squeezing, as shares of all its runs' time) and what
//! its speed lost (to the follower's slowing and to the clearance checks,
//! as shares of the way its top speed would have covered): its
//! [`NavigatorStats`](sobot::navigator::NavigatorStats).

use rayon::prelude::*;
use sobot::brain::{AnyRangingRobot, Brain, BrainConfig, BrainSetup, Status};
use sobot::geometry::Pose;
use sobot::hal::RobotDescription;
use sobot::map::{random_map, Map, RandomMapSpec};
use sobot::navigator::{GiveUp, Navigator, NavigatorSettings};
use sobot::noise::{Fault, FaultKind, NoiseConfig, NoisyRobot};
use sobot::world::World;
use std::collections::BinaryHeap;
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Outcome {
    Goal,
    Collision,
    Timeout,
    Unreachable,
    Fault,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Solvable {
    Yes,
    No,
    Unknown,
}

#[derive(Debug, Clone)]
struct Row {
    name: String,
    outcome: Outcome,
    steps: u64,
    path_m: f64,
    brain_ns: u128,
    verdict: Option<GiveUp>,
    plans: u64,
    expansions: u64,
    interventions: u64,
    blocks: u64,
    manoeuvres: u64,
    blocked_plans: u64,
    off_route_plans: u64,
    /// Where the navigator's time and speed went (its stats).
    time_use: [u64; 5],
    min_clearance_hint: f64,
}

/// The navigator's settings, with `NAV_SET=key=value,key=value` applied.
fn settings() -> NavigatorSettings {
    let kind = sobot::brains::builtin_kind("navigator").expect("built in");
    let mut config = BrainConfig::new(kind);
    if let Ok(set) = std::env::var("NAV_SET") {
        for kv in set.split(',').filter(|s| !s.is_empty()) {
            let (k, v) = kv.split_once('=').expect("key=value");
            config
                .set(k, v.parse().expect("a number"))
                .expect("a parameter");
        }
    }
    let values: Vec<f64> = config.values().map(|(_, v)| v).collect();
    NavigatorSettings::from_values(&values)
}

/// What every run of an evaluation shares: the robot, its noise, a fault.
struct Setting {
    robot: RobotDescription,
    /// The noise every map gets (a map's own `[noise]` table otherwise).
    noise: Option<NoiseConfig>,
    scale: Option<f64>,
    seed: Option<u64>,
    /// `sensor_dropout` or `sensor_stuck`: one sensor fails mid-run.
    fault: Option<String>,
}

impl Setting {
    /// The noise of a run on `map` (seed `seed`), as `sobot batch` would
    /// make it, plus the fault asked for.
    fn noise_for(&self, map: &Map, seed: u64) -> NoiseConfig {
        let mut config = self
            .noise
            .clone()
            .or_else(|| map.noise.clone())
            .unwrap_or_default();
        if let Some(scale) = self.scale {
            config.scale = scale;
        }
        if let Some(s) = self.seed {
            config.seed = s;
        }
        if let Some(kind) = &self.fault {
            let sensor = (seed % self.robot.sensors.len() as u64) as usize;
            let kind = match kind.as_str() {
                "sensor_dropout" => FaultKind::SensorDropout { sensor },
                "sensor_stuck" => FaultKind::SensorStuck { sensor },
                other => panic!("--fault {other}: sensor_dropout or sensor_stuck"),
            };
            config.profile.faults.push(Fault {
                at_s: 2.0 + (seed % 20) as f64,
                kind,
            });
        }
        config
    }
}

fn run_traced(map: &Map, setting: &Setting, navigator: bool, trace: bool) -> Row {
    run_brain(map, setting, 0, navigator, trace, false)
}

fn run_brain(
    map: &Map,
    setting: &Setting,
    seed: u64,
    navigator: bool,
    trace: bool,
    guarded: bool,
) -> Row {
    let robot = &setting.robot;
    let noise_config = setting.noise_for(map, seed);
    noise_config.validate(robot).expect("a valid noise");
    let mut noise = noise_config
        .robot_noise(robot, map.display_name(), 0)
        .expect("a valid noise");
    let start = Pose::new(map.start[0], map.start[1], map.start[2]);
    let setup = BrainSetup {
        robot,
        start,
        goal: map.goal,
    };
    let mut world = World::with_obstacles(&map.obstacles).expect("a valid map");
    world
        .add_robot(robot.clone(), start)
        .expect("a valid start");
    world.refresh();
    let mut nav = navigator.then(|| Navigator::guarded(&setup, settings()));
    let mut classic = (!navigator).then(|| {
        let brain = BrainConfig::classic().build(&setup);
        if guarded {
            let guard = sobot::brain::ClearanceGuard::new(
                robot,
                sobot::brain::GuardSettings {
                    stop_m: 0.004,
                    horizon_s: 0.25,
                },
            );
            Box::new(sobot::brain::Guarded::new(brain, guard)) as Box<dyn Brain>
        } else {
            brain
        }
    });
    let mut path = 0.0;
    let mut last = start;
    let mut outcome = Outcome::Timeout;
    let mut steps = 0;
    let mut brain_ns = 0u128;
    for step in 1..=2400u64 {
        steps = step;
        world.step(0.05);
        let r = &world.robots()[0];
        path += (r.pose().position() - last.position()).norm();
        last = r.pose();
        if r.collided() {
            outcome = Outcome::Collision;
            break;
        }
        let brain: &mut dyn Brain = match (&mut nav, &mut classic) {
            (Some(n), _) => n,
            (_, Some(c)) => c.as_mut(),
            _ => unreachable!(),
        };
        let sim_robot = world.robot_mut(0).unwrap();
        let t = Instant::now();
        let report = match &mut noise {
            None => brain.step(&mut AnyRangingRobot(sim_robot), 0.05),
            Some(noise) => {
                // The run loop's clock: step × dt, to the nanosecond.
                noise.set_time_s((step as f64 * 0.05 * 1e9).round() / 1e9);
                brain.step(
                    &mut AnyRangingRobot(NoisyRobot::new(sim_robot, noise)),
                    0.05,
                )
            }
        };
        brain_ns += t.elapsed().as_nanos();
        if trace {
            let r = &world.robots()[0];
            let p = r.pose();
            if let Some(n) = &nav {
                let (route, next) = n.inner().route();
                println!(
                    "{step:4} ({:.3},{:.3},{:.2}) {:8} {:?} guard {:?} wp {:?} readings {:?}",
                    p.x,
                    p.y,
                    p.theta,
                    n.state(),
                    report.as_ref().ok().and_then(|r| r.command).map(|c| (
                        (c.v_m_s * 1000.0).round() / 1000.0,
                        (c.omega_rad_s * 100.0).round() / 100.0
                    )),
                    n.last_intervention().map(|i| (
                        (i.scale * 100.0).round() / 100.0,
                        (i.asked.v_m_s * 1000.0).round() / 1000.0,
                        (i.asked.omega_rad_s * 100.0).round() / 100.0
                    )),
                    route.get(next).map(|w| (
                        (w.x * 1000.0).round() / 1000.0,
                        (w.y * 1000.0).round() / 1000.0
                    )),
                    r.readings()
                );
            }
        }
        match report {
            Ok(r) if r.status == Status::AtGoal => {
                outcome = Outcome::Goal;
                break;
            }
            Ok(r) if r.status == Status::Unreachable => {
                outcome = Outcome::Unreachable;
                break;
            }
            Ok(_) => {}
            Err(_) => {
                outcome = Outcome::Fault;
                break;
            }
        }
    }
    let stats = nav.as_ref().map(|n| n.inner().stats()).unwrap_or_default();
    let verdict = nav.as_ref().and_then(|n| n.inner().verdict());
    let interventions = nav.as_ref().map_or(0, |n| n.interventions());
    let (plans, expansions, blocks, manoeuvres) = (
        stats.plans,
        stats.expansions,
        stats.blocks,
        stats.manoeuvres,
    );
    let (blocked_plans, off_route_plans) = (stats.blocked_plans, stats.off_route_plans);
    Row {
        name: map.display_name().to_string(),
        outcome,
        steps,
        path_m: path,
        brain_ns,
        verdict,
        plans,
        expansions,
        interventions,
        blocks,
        manoeuvres,
        blocked_plans,
        off_route_plans,
        time_use: [
            stats.turning_ms,
            stats.manoeuvring_ms,
            stats.squeezing_ms,
            stats.slowed_mm,
            stats.held_back_mm,
        ],
        min_clearance_hint: world.clearance_below(0, 1.0).unwrap_or(1.0),
    }
}

/// The map's geometry on a 2 cm grid: each cell's distance to the nearest obstacle.
struct Truth {
    solvable: Solvable,
    shortest_m: Option<f64>,
}

const H: f64 = 0.02;

fn truth(map: &Map, robot: &RobotDescription) -> Truth {
    let r_body = robot.body_radius_m();
    // The region: start, goal and obstacles, with a margin.
    let mut lo = [map.start[0].min(map.goal[0]), map.start[1].min(map.goal[1])];
    let mut hi = [map.start[0].max(map.goal[0]), map.start[1].max(map.goal[1])];
    let outlines: Vec<Vec<[f64; 2]>> = map.obstacles.iter().map(|o| o.outline(48)).collect();
    for o in &outlines {
        for p in o {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let margin = 0.5;
    let (ox, oy) = (lo[0] - margin, lo[1] - margin);
    let w = ((hi[0] - lo[0] + 2.0 * margin) / H).ceil() as usize + 1;
    let h = ((hi[1] - lo[1] + 2.0 * margin) / H).ceil() as usize + 1;
    let mut clear = vec![f32::INFINITY; w * h];
    let reach = r_body + 0.05;
    for o in &outlines {
        let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in o {
            for k in 0..2 {
                a[k] = a[k].min(p[k]);
                b[k] = b[k].max(p[k]);
            }
        }
        let x0 = (((a[0] - reach - ox) / H).floor().max(0.0)) as usize;
        let x1 = (((b[0] + reach - ox) / H).ceil() as usize).min(w - 1);
        let y0 = (((a[1] - reach - oy) / H).floor().max(0.0)) as usize;
        let y1 = (((b[1] + reach - oy) / H).ceil() as usize).min(h - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let p = [ox + x as f64 * H, oy + y as f64 * H];
                let d = polygon_distance(o, p) as f32;
                let c = &mut clear[y * w + x];
                *c = c.min(d);
            }
        }
    }
    let cell = |p: [f64; 2]| {
        let x = ((p[0] - ox) / H).round() as usize;
        let y = ((p[1] - oy) / H).round() as usize;
        y * w + x
    };
    let start = cell([map.start[0], map.start[1]]);
    let goal = map.goal;
    let in_goal = |i: usize| {
        let (x, y) = ((i % w) as f64 * H + ox, (i / w) as f64 * H + oy);
        (x - goal[0]).hypot(y - goal[1]) <= 0.05
    };
    let slack = H * core::f64::consts::FRAC_1_SQRT_2;
    let yes_r = (r_body + slack) as f32;
    // The body's narrowest width is about 0.122 m: a disc of half that
    // (less the grid's slack) that cannot pass means the body cannot.
    let no_r = (0.061 - slack) as f32;
    let reach_goal = |r: f32| -> Option<f64> {
        let mut dist = vec![f64::INFINITY; w * h];
        let mut heap = BinaryHeap::new();
        // The start cell itself is allowed (the robot is there).
        dist[start] = 0.0;
        heap.push((std::cmp::Reverse(0u64), start));
        let steps: [(isize, isize, f64); 8] = [
            (1, 0, 1.0),
            (-1, 0, 1.0),
            (0, 1, 1.0),
            (0, -1, 1.0),
            (1, 1, 2f64.sqrt()),
            (-1, 1, 2f64.sqrt()),
            (1, -1, 2f64.sqrt()),
            (-1, -1, 2f64.sqrt()),
        ];
        let mut parent = vec![usize::MAX; w * h];
        while let Some((std::cmp::Reverse(dk), i)) = heap.pop() {
            let d = dk as f64 / 1e6;
            if d > dist[i] + 1e-9 {
                continue;
            }
            if in_goal(i) {
                // String-pull the chain for its length.
                let mut chain = vec![i];
                let mut j = i;
                while parent[j] != usize::MAX {
                    j = parent[j];
                    chain.push(j);
                }
                chain.reverse();
                return Some(taut_length(
                    &chain,
                    &clear,
                    w,
                    r,
                    [map.start[0], map.start[1]],
                    goal,
                    ox,
                    oy,
                ));
            }
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            for &(dx, dy, c) in &steps {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                    continue;
                }
                let j = ny as usize * w + nx as usize;
                if clear[j] < r {
                    continue;
                }
                let nd = d + c * H;
                if nd < dist[j] {
                    dist[j] = nd;
                    parent[j] = i;
                    heap.push((std::cmp::Reverse((nd * 1e6) as u64), j));
                }
            }
        }
        None
    };
    // The disc must fit where the robot starts, too (the start cell is
    // allowed in the searches, so check it here, exactly).
    let start_clear = map
        .obstacles
        .iter()
        .zip(&outlines)
        .map(|(_, o)| polygon_distance(o, [map.start[0], map.start[1]]))
        .fold(f64::INFINITY, f64::min);
    match reach_goal(yes_r).filter(|_| start_clear >= r_body) {
        Some(len) => Truth {
            solvable: Solvable::Yes,
            shortest_m: Some(len),
        },
        None => Truth {
            solvable: if reach_goal(no_r).is_none() {
                Solvable::No
            } else {
                Solvable::Unknown
            },
            shortest_m: None,
        },
    }
}

/// The chain of cells pulled taut (greedy line of sight at clearance `r`).
#[allow(clippy::too_many_arguments)]
fn taut_length(
    chain: &[usize],
    clear: &[f32],
    w: usize,
    r: f32,
    start: [f64; 2],
    goal: [f64; 2],
    ox: f64,
    oy: f64,
) -> f64 {
    let pos = |i: usize| [(i % w) as f64 * H + ox, (i / w) as f64 * H + oy];
    let mut pts: Vec<[f64; 2]> = chain.iter().map(|&i| pos(i)).collect();
    pts[0] = start;
    let visible = |a: [f64; 2], b: [f64; 2]| {
        let n = (((b[0] - a[0]).hypot(b[1] - a[1])) / (H / 4.0)).ceil() as usize + 1;
        (0..=n).all(|k| {
            let t = k as f64 / n as f64;
            let p = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            let x = ((p[0] - ox) / H).round() as usize;
            let y = ((p[1] - oy) / H).round() as usize;
            clear[y * w + x] >= r
        })
    };
    let mut len = 0.0;
    let mut i = 0;
    while i + 1 < pts.len() {
        let mut j = pts.len() - 1;
        while j > i + 1 && !visible(pts[i], pts[j]) {
            j -= 1;
        }
        len += (pts[j][0] - pts[i][0]).hypot(pts[j][1] - pts[i][1]);
        i = j;
    }
    // Up to the goal disc's edge.
    let last = pts[pts.len() - 1];
    let to_goal = (last[0] - goal[0]).hypot(last[1] - goal[1]);
    len + (to_goal - 0.05).max(0.0)
}

fn polygon_distance(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = poly.len();
    let mut inside = true;
    let mut best = f64::INFINITY;
    // Winding-independent inside test: all cross products of one sign.
    let mut sign = 0.0;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
        let (vx, vy) = (p[0] - a[0], p[1] - a[1]);
        let cross = ux * vy - uy * vx;
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign && cross != 0.0 {
            inside = false;
        }
        let t = ((vx * ux + vy * uy) / (ux * ux + uy * uy)).clamp(0.0, 1.0);
        best = best.min((vx - t * ux).hypot(vy - t * uy));
    }
    if inside {
        0.0
    } else {
        best
    }
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let i = ((v.len() as f64 - 1.0) * q).round() as usize;
    v[i]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let seeds = arg("--seeds").unwrap_or_else(|| "0..100".into());
    let (a, b) = seeds.split_once("..").expect("--seeds A..B");
    let (a, b): (u64, u64) = (a.parse().unwrap(), b.parse().unwrap());
    let brain = arg("--brain").unwrap_or_else(|| "navigator".into());
    let robot = match arg("--robot") {
        None => RobotDescription::khepera_iii(),
        Some(name) => sobot::robot_file::RobotChoice::parse(&name)
            .expect("a robot name or file")
            .resolve(std::path::Path::new("."))
            .expect("a valid robot"),
    };
    let setting = Setting {
        robot: robot.clone(),
        noise: arg("--noise").map(|n| sobot::map::load_noise(&n).expect("a valid noise")),
        scale: arg("--noise-scale").map(|x| x.parse().expect("--noise-scale X")),
        seed: arg("--noise-seed").map(|x| x.parse().expect("--noise-seed N")),
        fault: arg("--fault"),
    };
    let with_truth = args.iter().any(|a| a == "--truth" || a == "--oracle");
    let oracle = args.iter().any(|a| a == "--oracle");
    let show = arg("--show");
    if let Some(seed) = arg("--trace") {
        let map = match seed.parse::<u64>() {
            Ok(s) => random_map(s, &RandomMapSpec::default(), &robot),
            Err(_) => Map::load(&seed).unwrap(),
        };
        let row = run_traced(&map, &setting, true, true);
        println!(
            "{:?} after {} steps, verdict {:?}",
            row.outcome, row.steps, row.verdict
        );
        return;
    }
    let mut maps: Vec<Map> = (a..b)
        .map(|s| random_map(s, &RandomMapSpec::default(), &robot))
        .collect();
    if let Some(dir) = arg("--maps") {
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        maps.extend(files.iter().map(|f| Map::load(f).unwrap()));
    }
    let t0 = Instant::now();
    let guarded = brain == "guarded-classic";
    let brains: Vec<bool> = match brain.as_str() {
        "navigator" => vec![true],
        "classic" | "guarded-classic" => vec![false],
        _ => vec![true, false],
    };
    let results: Vec<(Option<Truth>, Vec<Row>)> = maps
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let t = with_truth.then(|| {
                if oracle {
                    let v = sobot::oracle::evaluate(m, &robot, 0.05);
                    Truth {
                        solvable: match v.solvable {
                            sobot::oracle::Solvability::Yes => Solvable::Yes,
                            sobot::oracle::Solvability::No => Solvable::No,
                            sobot::oracle::Solvability::Unknown => Solvable::Unknown,
                        },
                        shortest_m: v.shortest_path_m,
                    }
                } else {
                    truth(m, &robot)
                }
            });
            let rows = brains
                .iter()
                .map(|&nav| run_brain(m, &setting, a + i as u64, nav, false, guarded))
                .collect();
            (t, rows)
        })
        .collect();
    let wall = t0.elapsed();
    for (k, &nav) in brains.iter().enumerate() {
        let label = if nav { "navigator" } else { "classic" };
        let mut counts = std::collections::BTreeMap::new();
        let mut by_solv = std::collections::BTreeMap::new();
        let (mut steps, mut ns) = (0u64, 0u128);
        let mut ratios = Vec::new();
        let mut times = Vec::new();
        let mut verdicts = std::collections::BTreeMap::new();
        let (mut plans, mut expansions, mut interventions) = (0u64, 0u64, 0u64);
        let (mut blocked_plans, mut off_route_plans) = (0u64, 0u64);
        let mut time_use = [0u64; 5];
        for (t, rows) in &results {
            let r = &rows[k];
            *counts.entry(r.outcome).or_insert(0) += 1;
            steps += r.steps;
            ns += r.brain_ns;
            plans += r.plans;
            blocked_plans += r.blocked_plans;
            off_route_plans += r.off_route_plans;
            for (sum, x) in time_use.iter_mut().zip(r.time_use) {
                *sum += x;
            }
            expansions += r.expansions;
            interventions += r.interventions;
            if let Some(v) = r.verdict {
                *verdicts.entry(format!("{v:?}")).or_insert(0) += 1;
            }
            if r.outcome == Outcome::Goal {
                times.push(r.steps as f64 * 0.05);
            }
            if let Some(t) = t {
                *by_solv
                    .entry((format!("{:?}", t.solvable), r.outcome))
                    .or_insert(0) += 1;
                if let (Some(s), Outcome::Goal) = (t.shortest_m, r.outcome) {
                    ratios.push(r.path_m / s.max(1e-9));
                }
            }
            let failed = r.outcome != Outcome::Goal;
            let wanted = match show.as_deref() {
                Some("all") => true,
                Some("failures") => failed,
                Some("ratio") => t
                    .as_ref()
                    .and_then(|t| t.shortest_m)
                    .is_some_and(|sh| r.outcome == Outcome::Goal && r.path_m / sh > 1.5),
                Some("bad") => {
                    failed
                        && !(r.outcome == Outcome::Unreachable
                            && t.as_ref().is_some_and(|t| t.solvable == Solvable::No))
                }
                _ => false,
            };
            if wanted {
                println!(
                    "{label} {}: {:?} after {} steps, path {:.2} m{}, verdict {:?}, plans {}, expansions {}, guard {}, blocks {}, manoeuvres {}, clearance {:.3}",
                    r.name,
                    r.outcome,
                    r.steps,
                    r.path_m,
                    t.as_ref()
                        .map(|t| format!(", truth {:?} {:?}", t.solvable, t.shortest_m.map(|s| (s * 100.0).round() / 100.0)))
                        .unwrap_or_default(),
                    r.verdict,
                    r.plans,
                    r.expansions,
                    r.interventions,
                    r.blocks,
                    r.manoeuvres,
                    r.min_clearance_hint
                );
            }
        }
        let n = results.len();
        println!(
            "== {label}: {n} maps, {steps} steps, brain {:.2} µs/step mean",
            ns as f64 / 1e3 / steps as f64
        );
        for (o, c) in &counts {
            println!("  {o:?}: {c} ({:.1}%)", 100.0 * *c as f64 / n as f64);
        }
        if !verdicts.is_empty() {
            println!("  verdicts: {verdicts:?}");
        }
        if !by_solv.is_empty() {
            println!("  by estimated solvability: {by_solv:?}");
            let yes: usize = by_solv
                .iter()
                .filter(|((s, _), _)| s == "Yes")
                .map(|(_, c)| c)
                .sum();
            let yes_goal = by_solv
                .get(&("Yes".to_string(), Outcome::Goal))
                .copied()
                .unwrap_or(0);
            let no: usize = by_solv
                .iter()
                .filter(|((s, _), _)| s == "No")
                .map(|(_, c)| c)
                .sum();
            let no_unr = by_solv
                .get(&("No".to_string(), Outcome::Unreachable))
                .copied()
                .unwrap_or(0);
            println!(
                "  goal on solvable: {yes_goal}/{yes} ({:.1}%), unreachable on unsolvable: {no_unr}/{no}",
                100.0 * yes_goal as f64 / yes.max(1) as f64
            );
            println!(
                "  path ratio: median {:.3}, p90 {:.3} ({} maps)",
                percentile(&mut ratios.clone(), 0.5),
                percentile(&mut ratios.clone(), 0.9),
                ratios.len()
            );
        }
        println!(
            "  time to goal: median {:.2} s, p90 {:.2} s; plans {plans} ({blocked_plans} blocked, {off_route_plans} off route), expansions {expansions}, guard interventions {interventions}",
            percentile(&mut times.clone(), 0.5),
            percentile(&mut times.clone(), 0.9)
        );
        if nav {
            // What it did with its time, and what its speed lost, as
            // shares of all its runs' time and of the way its top speed
            // would have covered in that time.
            let run_s = steps as f64 * 0.05;
            let top_m = run_s * robot.max_speed_m_s;
            let [turning, manoeuvring, squeezing, slowed, held] =
                time_use.map(|x| x as f64 / 1000.0);
            println!(
                "  time: turning on the spot {:.1}%, manoeuvring {:.1}%, squeezing {:.1}% of {run_s:.0} s; \
                 the way lost from {top_m:.0} m at top speed: to the follower's slowing {:.1}%, to the checks {:.1}%",
                100.0 * turning / run_s,
                100.0 * manoeuvring / run_s,
                100.0 * squeezing / run_s,
                100.0 * slowed / top_m,
                100.0 * held / top_m,
            );
        }
    }
    if brains.len() == 2 {
        let mut nav_t = Vec::new();
        let mut cls_t = Vec::new();
        for (_, rows) in &results {
            if rows[0].outcome == Outcome::Goal && rows[1].outcome == Outcome::Goal {
                nav_t.push(rows[0].steps as f64 * 0.05);
                cls_t.push(rows[1].steps as f64 * 0.05);
            }
        }
        println!(
            "both reach {} maps: median time navigator {:.2} s, classic {:.2} s",
            nav_t.len(),
            percentile(&mut nav_t, 0.5),
            percentile(&mut cls_t, 0.5)
        );
    }
    println!("wall time {:.2} s", wall.as_secs_f64());
}
