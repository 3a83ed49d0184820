use super::super::style::{GOAL, OBSTACLE_FILL};
use super::*;
use crate::brain::state_color;
use crate::geometry::Pose;
use crate::map::Obstacle;
use crate::sim::Outcome;
use crate::sim::{run, RunOptions};
use crate::supervisor::State;

/// The colour the classic brain gives `state`.
pub(crate) fn classic_color(state: State) -> [u8; 3] {
    state_color(crate::brain::Classic::states(), state.name())
}

fn maze_run() -> (Map, RobotDescription, RunResult) {
    let map = Map::load("maps/maze.toml").unwrap();
    let robot = RobotDescription::khepera_iii();
    let result = run(&map, &robot, RunOptions::default()).unwrap();
    (map, robot, result)
}

fn decode(png: &[u8]) -> image::RgbaImage {
    image::load_from_memory(png).unwrap().to_rgba8()
}

fn has_color(img: &image::RgbaImage, c: [u8; 3]) -> bool {
    img.pixels().any(|p| p.0[..3] == c)
}

#[test]
fn a_run_renders_as_a_png_with_its_path() {
    let (map, robot, result) = maze_run();
    let png = render_run_png(&map, &robot, &result).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let img = decode(&png);
    let plot = Plot::new(&map, std::slice::from_ref(&robot), &result, None, &[]).unwrap();
    assert_eq!((img.width(), img.height()), (plot.width, plot.height));
    assert!(img.width().max(img.height()) >= 1000 && img.width().max(img.height()) <= 1300);
    let states: Vec<&str> = result.samples.iter().map(|s| s.state).collect();
    for state in [
        State::GoToGoal,
        State::SlideLeft,
        State::SlideRight,
        State::AvoidObstacles,
    ] {
        if states[..states.len() - 1].contains(&state.name()) {
            assert!(
                has_color(&img, classic_color(state)),
                "{state} path colour missing"
            );
        }
    }
    assert!(has_color(&img, classic_color(State::GoToGoal)));
    assert!(has_color(&img, [255, 255, 255]));
    assert!(has_color(
        &img,
        [OBSTACLE_FILL[0], OBSTACLE_FILL[1], OBSTACLE_FILL[2]]
    ));
}

#[test]
fn the_same_run_gives_the_same_bytes() {
    let (map, robot, result) = maze_run();
    let a = render_run_png(&map, &robot, &result).unwrap();
    let b = render_run_png(&map, &robot, &result.clone()).unwrap();
    assert_eq!(a, b);
}

/// A run on `map` with no samples, built from a real (short) run so
/// that it keeps up with the fields `RunResult` grows.
fn empty_result(map: &Map) -> RunResult {
    let cake = Map::load("maps/cake.toml").unwrap();
    let options = RunOptions {
        dt_s: 0.05,
        max_time_s: 0.1,
    };
    let mut r = run(&cake, &RobotDescription::khepera_iii(), options).unwrap();
    r.map_name = map.display_name().to_string();
    r.outcome = Outcome::Timeout;
    r.goals = vec![map.goal];
    r.samples.clear();
    r
}

/// A sample at `pose` (a real sample's other fields).
fn sample(step: u64, pose: Pose) -> Sample {
    let cake = Map::load("maps/cake.toml").unwrap();
    let options = RunOptions {
        dt_s: 0.05,
        max_time_s: 0.05,
    };
    let r = run(&cake, &RobotDescription::khepera_iii(), options).unwrap();
    Sample {
        step,
        pose,
        estimated: Some(pose),
        state: State::GoToGoal.name(),
        ..r.samples[0].clone()
    }
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let robot = RobotDescription::khepera_iii();
    let bare = Map {
        name: None,
        robot: None,
        start: [0.0, 0.0, 0.0],
        goal: [0.0, 0.0],
        robots: Vec::new(),
        obstacles: Vec::new(),
        noise: None,
    };
    // No samples, start on the goal, no obstacles.
    let png = render_run_png(&bare, &robot, &empty_result(&bare)).unwrap();
    decode(&png);

    // NaN and infinite poses in the middle of a path.
    let mut result = empty_result(&bare);
    result.samples = vec![
        sample(0, Pose::new(0.0, 0.0, 0.0)),
        sample(1, Pose::new(0.1, 0.0, f64::NAN)),
        sample(2, Pose::new(f64::NAN, 0.0, 0.0)),
        sample(3, Pose::new(f64::INFINITY, 1.0, 0.0)),
        sample(4, Pose::new(0.3, 0.1, 0.2)),
        sample(5, Pose::new(0.4, 0.1, 0.2)),
    ];
    result.samples[4].estimated = Some(Pose::new(f64::NAN, f64::NEG_INFINITY, 0.0));
    decode(&render_run_png(&bare, &robot, &result).unwrap());

    // Everything non-finite: nothing to frame.
    let mut lost = bare.clone();
    lost.start = [f64::NAN; 3];
    lost.goal = [f64::NAN; 2];
    let mut r = empty_result(&lost);
    r.samples = vec![sample(0, Pose::new(f64::NAN, f64::NAN, f64::NAN))];
    assert!(matches!(
        render_run_png(&lost, &robot, &r),
        Err(PlotError::NothingToPlot)
    ));

    // Obstacles far away, huge and non-finite; an odometry estimate gone astray.
    let mut far = bare.clone();
    far.goal = [1.0, 0.5];
    far.obstacles = vec![
        Obstacle::Rectangle {
            center: [1000.0, 0.0],
            size: [1.0, 1.0],
            theta: 0.0,
        },
        Obstacle::Circle {
            center: [0.0, 2000.0],
            radius: 1999.0,
        },
        Obstacle::Circle {
            center: [0.5, -0.5],
            radius: 0.2,
        },
        Obstacle::Rectangle {
            center: [0.0, -1e300],
            size: [1e300, 1e300],
            theta: 0.3,
        },
        Obstacle::Polygon {
            points: vec![[f64::NAN, 0.0], [1.0, 1.0], [0.0, 1.0]],
        },
        Obstacle::Polygon {
            points: vec![[0.0, 0.0]],
        },
        Obstacle::Circle {
            center: [0.0, 0.0],
            radius: f64::INFINITY,
        },
    ];
    let mut r = empty_result(&far);
    r.samples = (0..20)
        .map(|k| sample(k, Pose::new(0.05 * k as f64, 0.0, 0.0)))
        .collect();
    r.samples[10].estimated = Some(Pose::new(5e6, -3e7, 1.0));
    let img = decode(&render_run_png(&far, &robot, &r).unwrap());
    assert!(img.width().max(img.height()) <= 1300);
    assert!(has_color(&img, classic_color(State::GoToGoal)));

    // A robot without a usable body; huge but finite coordinates.
    let mut blob = robot.clone();
    blob.body = vec![[f64::NAN, 1.0]];
    let mut huge = bare.clone();
    huge.goal = [1e300, -1e300];
    let _ = render_run_png(&huge, &blob, &empty_result(&huge));
    huge.goal = [f64::MAX, f64::MAX];
    huge.start = [-f64::MAX, -f64::MAX, 0.0];
    let _ = render_run_png(&huge, &blob, &empty_result(&huge));
    let _ = render_run_png(&bare, &blob, &result);
}

#[test]
fn long_names_wrap_and_truncate() {
    let (mut map, robot, mut result) = maze_run();
    result.map_name =
        "a very long map name \u{2014} with a dash that no font has, and more and more".into();
    map.name = Some(result.map_name.clone());
    let lines = title_lines(&map, &result, 40);
    assert_eq!(lines.len(), 2);
    assert!(lines
        .iter()
        .all(|l| l.chars().count() <= 40 && l.is_ascii()));
    decode(&render_run_png(&map, &robot, &result).unwrap());
}

#[test]
fn a_run_that_gave_up_says_why_under_the_title() {
    let (map, robot, mut result) = maze_run();
    assert_eq!(
        title_lines(&map, &result, 200).len(),
        1,
        "a goal has no reason"
    );
    result.outcome = crate::sim::Outcome::Unreachable;
    result.robots[0].outcome = crate::sim::Outcome::Unreachable;
    result.robots[0].reason =
        Some("no route: mapped obstacles enclose the robot or the goal".into());
    let lines = title_lines(&map, &result, 200);
    assert_eq!(lines.len(), 2);
    assert_eq!(
        lines[1],
        "why: no route: mapped obstacles enclose the robot or the goal"
    );
    let wrapped = title_lines(&map, &result, 40);
    assert_eq!(
        wrapped[wrapped.len() - 2..],
        [
            "why: no route: mapped obstacles enclose",
            "the robot or the goal"
        ],
        "{wrapped:?}"
    );
    let cut = title_lines(&map, &result, 20);
    assert!(cut.iter().all(|l| l.chars().count() <= 20), "{cut:?}");
    decode(&render_run_png(&map, &robot, &result).unwrap());
}

/// Two robots on maps/a.toml, one above the other, with their own goals.
pub(crate) fn two_robots() -> (Map, RobotDescription, RunResult) {
    use crate::sim::{RobotSpec, Simulation};
    let map = Map::load("maps/a.toml").unwrap();
    let robot = RobotDescription::khepera_iii();
    let spec = |start: Pose, goal: [f64; 2]| RobotSpec {
        description: robot.clone(),
        start,
        goal,
        brain: crate::brain::BrainConfig::classic(),
    };
    let specs = [
        spec(Pose::new(0.0, 0.0, 0.0), map.goal),
        spec(Pose::new(0.0, 1.6, 0.0), [1.5, 1.6]),
    ];
    let options = RunOptions {
        max_time_s: 20.0,
        ..RunOptions::default()
    };
    let result = Simulation::with_robots(&map, &specs, options)
        .unwrap()
        .run(true);
    (map, robot, result)
}

/// Pixels within `r` px of `(x, y)` that satisfy `keep`.
pub(crate) fn count_near(
    img: &image::RgbaImage,
    (x, y): (f32, f32),
    r: f32,
    keep: impl Fn([u8; 3]) -> bool,
) -> usize {
    let (x0, x1) = (
        (x - r).max(0.0) as u32,
        ((x + r) as u32).min(img.width() - 1),
    );
    let (y0, y1) = (
        (y - r).max(0.0) as u32,
        ((y + r) as u32).min(img.height() - 1),
    );
    (y0..=y1)
        .flat_map(|py| (x0..=x1).map(move |px| (px, py)))
        .filter(|&(px, py)| (px as f32 - x).hypot(py as f32 - y) <= r)
        .filter(|&(px, py)| {
            let p = img.get_pixel(px, py).0;
            keep([p[0], p[1], p[2]])
        })
        .count()
}

#[test]
fn every_robot_is_drawn_at_its_start_and_its_goal() {
    let (map, robot, result) = two_robots();
    assert_eq!(goals_of(&map, &result), vec![map.goal, [1.5, 1.6]]);
    let plot = Plot::new(&map, std::slice::from_ref(&robot), &result, None, &[]).unwrap();
    assert_eq!(plot.tracks.len(), 2);
    let img = decode(&render_run_png(&map, &robot, &result).unwrap());
    let body_px = (plot.body.radius_m * plot.proj.ppm()) as f32;
    for (track, goal) in plot.tracks.iter().zip(&plot.goals) {
        let start = track.start.unwrap();
        // The hollow outline at the start.
        let dark = count_near(&img, plot.px([start.x, start.y]), body_px + 2.0, |p| {
            p.iter().all(|&v| v < 110)
        });
        assert!(dark > 30, "start {start:?}: {dark} dark pixels");
        let green = count_near(&img, plot.px(*goal), 12.0, |p| p == GOAL);
        assert!(green > 10, "goal {goal:?}: {green}");
        // Each robot's own path leaves its start.
        let blue = count_near(&img, plot.px([start.x + 0.1, start.y]), 4.0, |p| {
            p == classic_color(State::GoToGoal)
        });
        assert!(blue > 0, "no path by {start:?}");
    }
}

#[test]
fn the_oracles_shortest_path_is_drawn_when_given_and_changes_nothing_when_not() {
    let (map, robot, result) = maze_run();
    let robots = std::slice::from_ref(&robot);
    let plain = render_robots_image(&map, robots, &result, None, ImageFormat::Png).unwrap();
    let none = render_robots_image_with_shortest(
        &map,
        robots,
        &result,
        None,
        ImageFormat::Png,
        &[Vec::new()],
    )
    .unwrap();
    assert_eq!(plain, none, "no path: the plot as it was, byte for byte");
    // A made-up path the run never drove: across the lower left of the view.
    let plot = Plot::new(&map, robots, &result, None, &[]).unwrap();
    let w = plot.proj.view.world;
    let (a, b) = (
        [w.x0 + 0.1 * (w.x1 - w.x0), w.y0 + 0.05 * (w.y1 - w.y0)],
        [w.x0 + 0.5 * (w.x1 - w.x0), w.y0 + 0.05 * (w.y1 - w.y0)],
    );
    let path = vec![vec![a, b]];
    let img = decode(
        &render_robots_image_with_shortest(&map, robots, &result, None, ImageFormat::Png, &path)
            .unwrap(),
    );
    let blue = |p: [u8; 3]| p[2] > 120 && p[0] < 90 && p[1] < 120;
    let mid = plot.px([0.5 * (a[0] + b[0]), a[1]]);
    assert!(
        count_near(&img, mid, 12.0, blue) > 5,
        "the dashed path near its middle"
    );
    assert!(count_near(&decode(&plain), mid, 12.0, blue) == 0);
    // Its legend row makes the legend a row taller.
    let with = Plot::new(&map, robots, &result, None, &path).unwrap();
    assert!(
        legend_height(&result, with.snapshot.as_ref(), true)
            > legend_height(&result, with.snapshot.as_ref(), false)
    );
}
