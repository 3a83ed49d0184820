//! Several robots in one world: the `[[robots]]` map form, robots that see
//! each other, per-robot outcomes, and the CLI's CSV and summary.

use assert_cmd::Command;
use sobot::hal::RobotDescription;
use sobot::map::Map;
use sobot::sim::{Outcome, RunOptions, Simulation};
use std::path::Path;

const CROSSING: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/multi/crossing.toml");

fn parse(text: &str) -> Result<Map, String> {
    Map::parse(text, Path::new("m.toml")).map_err(|e| e.to_string())
}

#[test]
fn robots_maps_round_trip_and_list_every_robot() {
    let map = Map::load(CROSSING).unwrap();
    assert_eq!(map.placements().len(), 3);
    assert_eq!(
        map.start, map.robots[0].start,
        "the first robot stands in for start/goal"
    );
    let text = map.to_toml();
    let top = &text[..text.find("[[").unwrap()];
    assert!(
        !top.contains("start =") && !top.contains("goal ="),
        "no top-level start or goal: {text}"
    );
    let back = parse(&text).unwrap();
    assert_eq!(back, map);
}

#[test]
fn bad_robots_maps_are_refused_with_the_robot_named() {
    let both = "goal = [1.0, 0.0]\n[[robots]]\ngoal = [2.0, 0.0]\n";
    assert!(parse(both).unwrap_err().contains("not both"));
    let no_goal = "[[robots]]\nstart = [0.0, 0.0, 0.0]\n";
    assert!(parse(no_goal)
        .unwrap_err()
        .contains("robot 0: missing field `goal`"));
    let touching =
        "[[robots]]\ngoal = [1.0, 0.0]\n\n[[robots]]\nstart = [0.1, 0.0, 0.0]\ngoal = [2.0, 0.0]\n";
    let msg = parse(touching).unwrap_err();
    assert!(msg.contains("m.toml:4: robot 1: overlaps robot 0"), "{msg}");
    let nan =
        "[[robots]]\ngoal = [1.0, 0.0]\n[[robots]]\nstart = [1.0, 1.0, 0.0]\ngoal = [nan, 0.0]\n";
    assert!(parse(nan)
        .unwrap_err()
        .contains("robot 1 goal: must be two finite numbers"));
}

#[test]
fn robots_see_each_other_and_each_has_its_outcome() {
    let map = Map::load(CROSSING).unwrap();
    let result = Simulation::new(
        &map,
        &RobotDescription::khepera_iii(),
        RunOptions::default(),
    )
    .unwrap()
    .run(true);
    assert_eq!(result.robots.len(), 3);
    assert!(
        result.robots.iter().all(|r| r.outcome == Outcome::Goal),
        "{:?}",
        result.robots
    );
    assert_eq!(
        result.steps,
        result.robots.iter().map(|r| r.steps).max().unwrap()
    );
    // A robot's last sample is the step it finished in; none after.
    for (i, r) in result.robots.iter().enumerate() {
        assert_eq!(result.samples_of(i).last().unwrap().step, r.steps);
    }
    // Some robot's IR saw another robot: a reading above "nothing" away from every obstacle.
    let saw_a_robot = result.samples.iter().any(|s| {
        s.readings.iter().any(|&r| r > 18)
            && (s.pose.x.abs() < 1.2 && s.pose.y.abs() < 1.2)
            && (s.pose.x.hypot(s.pose.y) > 0.5)
            && result.samples.iter().any(|o| {
                o.step == s.step
                    && o.robot != s.robot
                    && (o.pose.position() - s.pose.position()).norm() < 0.35
            })
    });
    assert!(saw_a_robot);
}

#[test]
fn a_robot_that_hits_another_is_a_collision_of_that_robot_while_the_rest_go_on() {
    // Two robots nose to nose 0.3 m apart, driving at each other; a third far away.
    let text = "[[robots]]\nstart = [0.0, 0.0, 0.0]\ngoal = [1.0, 0.0]\n\n\
                [[robots]]\nstart = [0.3, 0.0, 3.14159]\ngoal = [-1.0, 0.0]\n\n\
                [[robots]]\nstart = [0.0, 5.0, 0.0]\ngoal = [1.0, 5.0]\n";
    let map = parse(text).unwrap();
    let r = Simulation::new(
        &map,
        &RobotDescription::khepera_iii(),
        RunOptions::default(),
    )
    .unwrap()
    .run(false);
    let outcomes: Vec<Outcome> = r.robots.iter().map(|r| r.outcome).collect();
    assert_eq!(outcomes[2], Outcome::Goal, "{outcomes:?}");
    eprintln!(
        "{outcomes:?} {:?}",
        r.robots.iter().map(|r| r.steps).collect::<Vec<_>>()
    );
    assert_eq!(
        outcomes[..2],
        [Outcome::Collision, Outcome::Collision],
        "{outcomes:?}"
    );
    // The third went on after the others stopped.
    assert!(r.robots[2].steps > r.robots[0].steps);
}

#[test]
fn sobot_run_writes_a_robot_column_and_a_summary_per_robot() {
    let out = tempfile::tempdir().unwrap();
    let assert = Command::cargo_bin("sobot")
        .unwrap()
        .args(["run", "--json", "--map", CROSSING, "--out"])
        .arg(out.path())
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    assert_eq!(v["outcome"], "goal");
    assert_eq!(v["robots"].as_array().unwrap().len(), 3);
    assert_eq!(v["robots"][1]["robot"], 1);
    let csv = std::fs::read_to_string(out.path().join("trajectory.csv")).unwrap();
    assert!(csv.starts_with("step,t,robot,x,y,"));
    for robot in 0..3 {
        assert!(csv
            .lines()
            .skip(1)
            .any(|l| l.split(',').nth(2) == Some(&robot.to_string())));
    }
}

/// 100 robots (above the count from which a step uses every core) on a
/// grid among a few walls, each heading 2 m off in its own direction.
fn crowd_map() -> Map {
    let mut text = String::from("name = \"crowd\"\n");
    for i in 0..100 {
        let (x, y) = ((i % 10) as f64 * 0.5, (i / 10) as f64 * 0.5);
        let a = i as f64 * 2.399_963; // the golden angle: directions spread out
        text.push_str(&format!(
            "[[robots]]\nstart = [{x}, {y}, {a}]\ngoal = [{}, {}]\n",
            x + 2.0 * a.cos(),
            y + 2.0 * a.sin()
        ));
    }
    for (cx, cy, w, h) in [
        (2.25, -0.6, 5.0, 0.1),
        (-0.6, 2.25, 0.1, 5.0),
        (2.25, 2.25, 0.1, 0.1),
    ] {
        text.push_str(&format!(
            "[[obstacles]]\nshape = \"rectangle\"\ncenter = [{cx}, {cy}]\nsize = [{w}, {h}]\n"
        ));
    }
    parse(&text).unwrap()
}

#[test]
fn a_crowd_gives_the_same_run_on_one_thread_as_on_two() {
    let map = crowd_map();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let options = RunOptions {
                max_time_s: 15.0,
                ..RunOptions::default()
            };
            Simulation::new(&map, &RobotDescription::khepera_iii(), options)
                .unwrap()
                .run(true)
        })
    };
    let (one, two) = (run(1), run(2));
    // Robots met robots and walls: not every one of them had a clear run.
    let outcomes: std::collections::HashSet<_> = one.robots.iter().map(|r| r.outcome).collect();
    assert!(outcomes.len() > 1, "{outcomes:?}");
    assert_eq!(one.robots, two.robots);
    assert_eq!(one.samples.len(), two.samples.len());
    for (a, b) in one.samples.iter().zip(&two.samples) {
        assert_eq!(a, b, "step {} robot {}", a.step, a.robot);
    }
}
