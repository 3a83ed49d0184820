//! The navigator end to end, in the simulated world: the shipped maps are
//! reached without a collision; a wall with a gap is passed through the
//! gap; a round obstacle is left as soon as the way to the goal is clear;
//! an enclosed goal, an enclosed robot and a gap narrower than the body
//! end the run as unreachable, without a collision and well inside the
//! time limit; and the clearance guard keeps the classic brain from the
//! collisions it has on its own.

use sobot::brain::{
    AnyRangingRobot, AnyRobot, Brain, BrainConfig, BrainSetup, ClearanceGuard, GuardSettings,
    Guarded, Shape, Status,
};
use sobot::brains::builtin_kind;
use sobot::geometry::Pose;
use sobot::hal::RobotDescription;
use sobot::map::{random_map, Map, RandomMapSpec};
use sobot::navigator::{GiveUp, Navigator, NavigatorSettings};
use sobot::sim::{Outcome, RunOptions, RunResult, Simulation};
use sobot::world::World;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// How a run of [`drive`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    Goal,
    Collision,
    Timeout,
    Unreachable(Option<GiveUp>),
}

/// The navigator on `map` in the run loop's order (world step, collision
/// check, brain step) for at most 120 s; how it ended, when, and the true
/// path.
fn drive(map: &Map) -> (End, f64, Vec<Pose>) {
    let (mut world, mut brain) = start_on(map);
    let mut path = vec![world.robots()[0].pose()];
    for step in 1..=2400 {
        world.step(0.05);
        let t = step as f64 * 0.05;
        path.push(world.robots()[0].pose());
        if world.robots()[0].collided() {
            return (End::Collision, t, path);
        }
        let report = brain
            .step(&mut AnyRobot(world.robot_mut(0).unwrap()), 0.05)
            .unwrap();
        match report.status {
            Status::AtGoal => return (End::Goal, t, path),
            Status::Unreachable => return (End::Unreachable(brain.inner().verdict()), t, path),
            Status::Driving => {}
        }
    }
    (End::Timeout, 120.0, path)
}

/// A Khepera III at `map`'s start in a world of its obstacles, and the
/// navigator (guarded, default settings) to drive it.
fn start_on(map: &Map) -> (World, Guarded<sobot::navigator::NavigatorBrain>) {
    start_with(
        map,
        RobotDescription::khepera_iii(),
        NavigatorSettings::default(),
    )
}

/// `robot` at `map`'s start in a world of its obstacles, and the
/// navigator (guarded, with `settings`) to drive it.
fn start_with(
    map: &Map,
    robot: RobotDescription,
    settings: NavigatorSettings,
) -> (World, Guarded<sobot::navigator::NavigatorBrain>) {
    let start = Pose::new(map.start[0], map.start[1], map.start[2]);
    let setup = BrainSetup {
        robot: &robot,
        start,
        goal: map.goal,
    };
    let mut world = World::with_obstacles(&map.obstacles).unwrap();
    world.add_robot(robot.clone(), start).unwrap();
    world.refresh();
    (world, Navigator::guarded(&setup, settings))
}

/// The brain `config` drives `robot` on random map `seed` under the
/// `realistic` noise.
fn run_noisy(seed: u64, robot: &RobotDescription, config: &BrainConfig) -> RunResult {
    run_noisy_seeded(seed, 0, robot, config)
}

/// [`run_noisy`], the noise's streams seeded with `noise_seed`
/// (`--noise-seed`).
fn run_noisy_seeded(
    seed: u64,
    noise_seed: u64,
    robot: &RobotDescription,
    config: &BrainConfig,
) -> RunResult {
    let map = random_map(seed, &RandomMapSpec::default(), robot);
    let noise = sobot::noise::NoiseConfig {
        seed: noise_seed,
        ..sobot::noise::NoiseConfig::realistic()
    };
    Simulation::with_brain(&map, robot, config, RunOptions::default())
        .unwrap()
        .with_noise(&noise)
        .unwrap()
        .run(false)
}

fn length(path: &[Pose]) -> f64 {
    path.windows(2)
        .map(|w| (w[1].position() - w[0].position()).norm())
        .sum()
}

fn parse(text: &str) -> Map {
    Map::parse(text, Path::new("<test>")).unwrap()
}

/// A rectangle obstacle in map syntax.
fn rect(cx: f64, cy: f64, w: f64, h: f64) -> String {
    format!("[[obstacles]]\nshape = \"rectangle\"\ncenter = [{cx}, {cy}]\nsize = [{w}, {h}]\n")
}

/// A square box of walls 0.1 m thick around `(cx, cy)`, `inner` m inside,
/// with a gap of `gap` m (0 for none) in its left wall.
fn square_box(cx: f64, cy: f64, inner: f64, gap: f64) -> String {
    let (h, t) = (inner / 2.0, 0.1);
    let side = inner + 2.0 * t;
    let mut s = rect(cx, cy + h + t / 2.0, side, t) + &rect(cx, cy - h - t / 2.0, side, t);
    s += &rect(cx + h + t / 2.0, cy, t, side);
    if gap > 0.0 {
        let piece = (side - gap) / 2.0;
        let off = gap / 2.0 + piece / 2.0;
        s += &rect(cx - h - t / 2.0, cy + off, t, piece);
        s += &rect(cx - h - t / 2.0, cy - off, t, piece);
    } else {
        s += &rect(cx - h - t / 2.0, cy, t, side);
    }
    s
}

#[test]
fn every_shipped_map_is_reached_without_a_collision() {
    let robot = RobotDescription::khepera_iii();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    for name in ["a", "box", "bread", "cake", "escape", "maze", "seed_0000"] {
        let map = Map::load(Path::new(ROOT).join("maps").join(format!("{name}.toml"))).unwrap();
        let run = Simulation::with_brain(&map, &robot, &config, RunOptions::default())
            .unwrap()
            .run(false);
        assert_eq!(run.outcome, Outcome::Goal, "{name}");
        assert!(run.min_clearance_m > 0.0, "{name}");
        assert!(run.sim_time_s < 60.0, "{name}: {} s", run.sim_time_s);
    }
}

#[test]
fn a_wall_with_a_gap_is_passed_through_the_gap() {
    // A wall across the way at x = 1 from y = -2 to 2, with a 0.3 m gap
    // centred on y = 0.5: going round an end would be at least 5 m.
    let map = parse(
        &(String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n")
            + &rect(1.0, (-2.0 + 0.35) / 2.0, 0.1, 2.35)
            + &rect(1.0, (0.65 + 2.0) / 2.0, 0.1, 1.35)),
    );
    let (end, t, path) = drive(&map);
    assert_eq!(end, End::Goal, "after {t} s");
    let through = path
        .windows(2)
        .find(|w| w[0].x < 1.0 && w[1].x >= 1.0)
        .expect("it crosses the wall's line");
    assert!(
        (through[1].y - 0.5).abs() < 0.05,
        "crossed at y = {}",
        through[1].y
    );
    // Straight through the gap: 2 × √(1 + 0.25) ≈ 2.24 m.
    assert!(length(&path) < 2.24 * 1.25, "{} m", length(&path));
}

#[test]
fn a_round_obstacle_is_left_as_soon_as_the_way_is_clear() {
    // A disc of 0.4 m between start and goal. The shortest way round for a
    // robot keeping 0.095 m from it: tangent, arc, tangent on the disc of
    // 0.495 m, 2.26 m; a robot that followed the boundary on would go
    // much farther.
    let map = parse(
        "start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n[[obstacles]]\nshape = \"circle\"\ncenter = [1.0, 0.0]\nradius = 0.4\n",
    );
    let (end, t, path) = drive(&map);
    assert_eq!(end, End::Goal, "after {t} s");
    let r: f64 = 0.495;
    let shortest = 2.0 * (1.0 - r * r).sqrt() + r * (core::f64::consts::PI - 2.0 * r.acos());
    assert!(
        length(&path) < shortest * 1.15,
        "{} m against {shortest} m",
        length(&path)
    );
    // Past the disc it heads straight for the goal: the last stretch is
    // a straight line (no point of it more than 2 cm off the chord).
    let past: Vec<&Pose> = path.iter().filter(|p| p.x > 1.4).collect();
    let (a, b) = (past[0].position(), past[past.len() - 1].position());
    let u = (b - a).normalize();
    for p in &past {
        let d = p.position() - a;
        assert!((d.x * u.y - d.y * u.x).abs() < 0.02, "{p:?}");
    }
}

/// Asserts a run ended `unreachable` for want of a way: no route at all
/// on what it saw, or only passages too narrow for the body. (Between the
/// points beams see of a closed box, a disc a little smaller than the
/// body might seem to slip through, so either verdict is right.)
fn assert_shut_in(end: End, t: f64) {
    assert!(
        matches!(
            end,
            End::Unreachable(Some(GiveUp::NoRoute | GiveUp::Impassable))
        ),
        "{end:?} after {t} s"
    );
}

#[test]
fn an_enclosed_goal_is_unreachable_and_says_so() {
    let map = parse(
        &(String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n")
            + &square_box(2.0, 0.0, 0.6, 0.0)),
    );
    let (end, t, _) = drive(&map);
    assert_shut_in(end, t);
    assert!(t < 90.0, "{t} s");
}

#[test]
fn a_robot_boxed_in_says_so() {
    // From inside, the beams see the walls only here and there.
    let map = parse(
        &(String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n")
            + &square_box(0.0, 0.0, 0.6, 0.0)),
    );
    let (end, t, path) = drive(&map);
    assert_shut_in(end, t);
    assert!(t < 30.0, "{t} s");
    assert!(path.iter().all(|p| p.x.abs() < 0.3 && p.y.abs() < 0.3));
}

#[test]
fn a_gap_narrower_than_the_body_is_not_squeezed_through() {
    // The goal's box has a 0.1 m gap, narrower than the 0.128 m body.
    let map = parse(
        &(String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n")
            + &square_box(2.0, 0.0, 0.6, 0.1)),
    );
    let (end, t, _) = drive(&map);
    assert!(
        matches!(end, End::Unreachable(Some(_))),
        "{end:?} after {t} s"
    );
    // With a 0.3 m gap, the box is entered.
    let map = parse(
        &(String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n")
            + &square_box(2.0, 0.0, 0.6, 0.3)),
    );
    let (end, t, _) = drive(&map);
    assert_eq!(end, End::Goal, "after {t} s");
}

#[test]
fn random_maps_end_without_a_collision() {
    let robot = RobotDescription::khepera_iii();
    for seed in 0..25 {
        let map = random_map(seed, &RandomMapSpec::default(), &robot);
        let (end, t, _) = drive(&map);
        assert_ne!(end, End::Collision, "seed {seed} at {t} s");
        assert_ne!(end, End::Timeout, "seed {seed}");
    }
}

#[test]
fn the_guard_keeps_the_classic_from_colliding_where_it_does_alone() {
    let robot = RobotDescription::khepera_iii();
    let mut collided_alone = 0;
    // Random maps on which the classic brain collides on its own.
    for seed in [0, 19, 24, 39] {
        let map = random_map(seed, &RandomMapSpec::default(), &robot);
        let alone = Simulation::new(&map, &robot, RunOptions::default())
            .unwrap()
            .run(false);
        collided_alone += (alone.outcome == Outcome::Collision) as usize;
        let start = Pose::new(map.start[0], map.start[1], map.start[2]);
        let setup = BrainSetup {
            robot: &robot,
            start,
            goal: map.goal,
        };
        let guard = ClearanceGuard::new(
            &robot,
            GuardSettings {
                stop_m: 0.004,
                horizon_s: 0.25,
            },
        );
        let mut brain = Guarded::new(BrainConfig::classic().build(&setup), guard);
        let mut world = World::with_obstacles(&map.obstacles).unwrap();
        world.add_robot(robot.clone(), start).unwrap();
        world.refresh();
        for _ in 0..2400 {
            world.step(0.05);
            assert!(!world.robots()[0].collided(), "seed {seed}");
            let report = brain
                .step(&mut AnyRobot(world.robot_mut(0).unwrap()), 0.05)
                .unwrap();
            if report.status != Status::Driving {
                break;
            }
        }
        assert!(
            brain.interventions() > 0,
            "seed {seed}: the guard had work to do"
        );
    }
    assert_eq!(collided_alone, 4, "these are maps the classic collides on");
}

/// The navigator's map after three control steps of `robot` facing a
/// wall whose near face is 0.5 m ahead (beyond the infrared range, within
/// the sonar's), its rangers offered to the brain or not: the layer of the
/// map's annotation whose label starts with `layer` (`obstacles`: 255
/// where a cell holds a point; `sonar echoes`: the echo evidence), empty
/// when there is none.
fn mapped_ahead(
    robot: RobotDescription,
    sonar_trust_m: f64,
    offer_rangers: bool,
    layer: &str,
) -> Vec<u8> {
    let map = parse(&format!(
        "start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n{}",
        rect(0.55, 0.0, 0.1, 1.0)
    ));
    let settings = NavigatorSettings {
        sonar_trust_m,
        ..NavigatorSettings::default()
    };
    let (mut world, mut brain) = start_with(&map, robot, settings);
    for _ in 0..3 {
        world.step(0.05);
        let sim = world.robot_mut(0).unwrap();
        let report = if offer_rangers {
            brain.step(&mut AnyRangingRobot(sim), 0.05)
        } else {
            brain.step(&mut AnyRobot(sim), 0.05)
        };
        assert_eq!(report.unwrap().status, Status::Driving);
    }
    let mut notes = Vec::new();
    brain.annotations(&mut notes);
    let label = format!("map: {layer}");
    notes
        .into_iter()
        .find(|a| a.label.starts_with(&label))
        .map(|a| match a.shape {
            Shape::Grid { values, .. } => values,
            _ => unreachable!("the map's layers are grids"),
        })
        .unwrap_or_default()
}

#[test]
fn a_khepera_iv_hears_with_its_sonar_what_lies_beyond_infrared_range() {
    let heard = |v: &[u8]| v.iter().filter(|&&x| x > 0).count();
    let occupied = |v: &[u8]| v.iter().filter(|&&x| x == 255).count();
    let k4 = RobotDescription::khepera_iv();
    // By default (and trusted to 0.6 m), the wall 0.5 m ahead raises the
    // echo evidence, and puts no obstacle point in the map: an echo is a
    // soft cost, never an obstacle.
    let trust = NavigatorSettings::default().sonar_trust_m;
    assert!(trust >= 0.6, "{trust}");
    for t in [0.6, trust] {
        assert!(
            heard(&mapped_ahead(k4.clone(), t, true, "sonar echoes")) > 0,
            "{t}"
        );
        assert_eq!(
            occupied(&mapped_ahead(k4.clone(), t, true, "obstacles")),
            0,
            "{t}"
        );
    }
    // Not when the robot does not offer its rangers, nor when the sonar
    // is trusted less than the wall is far.
    assert_eq!(
        heard(&mapped_ahead(k4.clone(), 0.6, false, "sonar echoes")),
        0
    );
    assert_eq!(heard(&mapped_ahead(k4, 0.4, true, "sonar echoes")), 0);
    // A robot without rangers maps the same whether or not it is asked.
    let k3 = RobotDescription::khepera_iii();
    assert_eq!(
        mapped_ahead(k3.clone(), 0.6, true, "obstacles"),
        mapped_ahead(k3, 0.6, false, "obstacles")
    );
}

#[test]
fn tight_starts_are_driven_out_of_without_a_collision() {
    // Random maps whose start has something touching or nearly touching
    // the body: 1302 (a corner in front of the left flank, read at the
    // side sensor's minimum range: it backs out), 269 (touching on the
    // right, where backing out is closed: it drives ahead instead).
    let robot = RobotDescription::khepera_iii();
    for seed in [1302, 269] {
        let map = random_map(seed, &RandomMapSpec::default(), &robot);
        let (end, t, _) = drive(&map);
        assert_eq!(end, End::Goal, "seed {seed} at {t} s");
    }
}

#[test]
fn boxed_in_starts_under_realistic_noise_end_without_a_collision() {
    // Random maps whose start has walls touching the body ahead and
    // behind. Under the `realistic` noise the rear sensors touching a wall
    // read a little below their top reading (their gain short of 1), and,
    // taken as a wall 2 mm out, let the robot back (228, 927) or turn (57)
    // into it; read as touching, the guard keeps the body off.
    let robot = RobotDescription::khepera_iii();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    for seed in [57, 228, 927] {
        let run = run_noisy(seed, &robot, &config);
        assert_eq!(run.outcome, Outcome::Unreachable, "seed {seed}");
    }
}

#[test]
fn a_khepera_iv_held_back_where_its_map_shows_the_way_open_moves_on() {
    // Random Khepera IV maps where the guard holds the robot back (a
    // surface its beams see only from the side, traced on into a silent
    // beam ahead) though the route on the map is open: on 719 it shuttled
    // for 15 s (creep up, held, slide back, drive up again) and timed out;
    // on 887 it dithered in place a millimetre at a time until the stall
    // watch gave up after 64 s. Held 3 s without getting nearer its
    // waypoint, it marks the way ahead blocked and plans round it.
    let robot = RobotDescription::khepera_iv();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    let run = |seed: u64| {
        let map = random_map(seed, &RandomMapSpec::default(), &robot);
        Simulation::with_brain(&map, &robot, &config, RunOptions::default())
            .unwrap()
            .run(false)
    };
    assert_eq!(run(719).outcome, Outcome::Goal);
    // 887 no longer dithers: no 10 s of it pass with the robot within
    // 2 cm of where it was (it may still give up, later, after trying
    // the places it got stuck again).
    let map = random_map(887, &RandomMapSpec::default(), &robot);
    let dithered = Simulation::with_brain(&map, &robot, &config, RunOptions::default())
        .unwrap()
        .run(true);
    assert_ne!(dithered.outcome, Outcome::Collision);
    let poses: Vec<Pose> = dithered.samples.iter().map(|s| s.pose).collect();
    let ten_s = 200;
    for (k, w) in poses.windows(ten_s + 1).enumerate() {
        let moved = w
            .iter()
            .map(|p| (p.position() - w[0].position()).norm())
            .fold(0.0, f64::max);
        assert!(moved > 0.02, "stood within 2 cm for 10 s from step {k}");
    }
}

#[test]
fn a_round_robot_looks_round_a_cramped_start_before_driving_out() {
    // Khepera IV held-out random map 1494 without noise and 228 under the
    // `realistic` noise: the start has a wall beside the body and a box's
    // corner between two of the 45°-spaced beams, where no beam sees it.
    // Driving straight out at once, the robot ran into that corner 1 s
    // (1494, ahead) or 0.5 s (228, behind) into the run. Turning on the
    // spot through the gap between its beams and back first (which a
    // round body can do without sweeping anything) maps the corner, and
    // the body check keeps off it.
    let robot = RobotDescription::khepera_iv();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    let map = random_map(1494, &RandomMapSpec::default(), &robot);
    let clear = Simulation::with_brain(&map, &robot, &config, RunOptions::default())
        .unwrap()
        .run(false);
    assert_ne!(clear.outcome, Outcome::Collision);
    assert!(clear.sim_time_s > 2.0, "{}", clear.sim_time_s);
    let noisy = run_noisy(228, &robot, &config);
    assert_ne!(noisy.outcome, Outcome::Collision);
    assert!(noisy.sim_time_s > 2.0, "{}", noisy.sim_time_s);
}

#[test]
fn a_robot_left_with_routes_only_where_it_got_stuck_tries_them_once_more() {
    // Khepera IV random maps 747 and 866 under the `realistic` noise: held
    // back by noisy readings near the start, the robot marks its way out
    // blocked and is left with routes through there only. Giving up then
    // (`termination.retries = 0`) ends the run `unreachable` within 7 s;
    // forgetting where it got stuck and trying again, it gets through and
    // reaches the goal.
    let robot = RobotDescription::khepera_iv();
    for seed in [747, 866] {
        let run = |retries: f64| {
            let mut config = BrainConfig::new(builtin_kind("navigator").unwrap());
            config.set("termination.retries", retries).unwrap();
            run_noisy(seed, &robot, &config)
        };
        let gave_up = run(0.0);
        assert_eq!(gave_up.outcome, Outcome::Unreachable, "seed {seed}");
        let retried = run(1.0);
        assert_eq!(retried.outcome, Outcome::Goal, "seed {seed}");
        assert!(retried.sim_time_s > gave_up.sim_time_s);
    }
}

#[test]
fn a_round_robot_turns_on_the_spot_where_its_map_check_would_hold_it() {
    // Khepera IV random maps 172 and 452 under the `realistic` noise: the
    // robot got held in a tight spot where only a turn on the spot led
    // on. The map's bound of the body's clearance rises and falls as the
    // outline's points cross cells, and held those turns back, so it marked
    // its way out blocked and gave up (`unreachable` at 22.7 s and 15.6 s).
    // A round body's turn on the spot sweeps nothing; only the guard
    // checks it now, and both runs reach the goal.
    let robot = RobotDescription::khepera_iv();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    for seed in [172, 452] {
        let run = run_noisy(seed, &robot, &config);
        assert_eq!(run.outcome, Outcome::Goal, "seed {seed}");
    }
}

#[test]
fn a_khepera_iv_under_noise_keeps_its_routes_as_far_out_as_its_sensors_can_tell() {
    // Khepera IV random maps 530 and 199 under the `realistic` noise (noise
    // seeds 5 and 7): rounding the end of a bar it had driven along, the
    // robot swung its side into the bar's corner, which lay between its
    // 45° and 90° beams, at 21.1 s and 11.4 s. Its response is flat near
    // its top: under that noise a reading cannot tell touching from 3 cm
    // out, so its routes, kept 2 cm beyond the body from what it mapped,
    // led where its sensors could not measure the gap. Keeping them as
    // far out as the sensors can tell, it reaches the goal on both.
    let robot = RobotDescription::khepera_iv();
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    for (seed, noise_seed) in [(530, 5), (199, 7)] {
        let run = run_noisy_seeded(seed, noise_seed, &robot, &config);
        assert_eq!(run.outcome, Outcome::Goal, "seed {seed}");
    }
}

#[test]
fn a_box_corner_in_the_band_between_the_beams_ahead_is_not_driven_into() {
    // Khepera IV random maps without noise, at settings next to the
    // defaults: the 45° beam traced a box's face across the way, closing
    // in, while the 0° beam passed beside the face's corner and read
    // something farther on, and the body drove into the corner 1.5 to
    // 3.5 cm off its axis. Now the beam ahead is taken to read the face
    // where it would cross, until a beam reads past it short of there.
    let robot = RobotDescription::khepera_iv();
    for (seed, key, value) in [
        (1489, "plan.margin_m", 0.015),
        (1418, "follow.kp", 4.5),
        (1467, "guard.horizon_s", 0.3),
    ] {
        let map = random_map(seed, &RandomMapSpec::default(), &robot);
        let mut config = BrainConfig::new(builtin_kind("navigator").unwrap());
        config.set(key, value).unwrap();
        let run = Simulation::with_brain(&map, &robot, &config, RunOptions::default())
            .unwrap()
            .run(false);
        assert_ne!(
            run.outcome,
            Outcome::Collision,
            "seed {seed}, {key} = {value}"
        );
    }
}

#[test]
fn the_stats_say_where_the_time_went() {
    // On `seed_0000` the navigator turns on the spot at the corners of its
    // route and is slowed by heading errors; the shares it reports are
    // parts of its run: the times within the run's time, the way its
    // speed lost within what its top speed would have covered.
    let robot = RobotDescription::khepera_iii();
    let map = Map::load(Path::new(ROOT).join("maps/seed_0000.toml")).unwrap();
    let (mut world, mut brain) = start_on(&map);
    let mut steps = 0u64;
    for _ in 0..2400 {
        world.step(0.05);
        steps += 1;
        let report = brain
            .step(&mut AnyRobot(world.robot_mut(0).unwrap()), 0.05)
            .unwrap();
        if report.status != Status::Driving {
            break;
        }
    }
    let stats = brain.inner().stats();
    let run_ms = steps * 50;
    let spent = stats.turning_ms + stats.manoeuvring_ms;
    assert!(
        stats.turning_ms > 0 && spent <= run_ms,
        "{stats:?}, {run_ms} ms"
    );
    assert!(stats.squeezing_ms <= run_ms - spent, "{stats:?}");
    let top_mm = (run_ms as f64 * robot.max_speed_m_s) as u64;
    let driven_mm = (brain.inner().driven_m() * 1000.0) as u64;
    assert!(stats.slowed_mm > 0, "{stats:?}");
    assert!(
        stats.slowed_mm + stats.held_back_mm + driven_mm <= top_mm + 5,
        "{stats:?}: driven {driven_mm} mm of {top_mm}"
    );
}
