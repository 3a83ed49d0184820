//! The navigator's fault monitor end to end: a fault scheduled in a noise
//! file stops the run with outcome `fault` soon after it happens, and the
//! same runs without the fault (or without the monitor) do not.

use assert_cmd::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `sobot run --brain navigator` on maps/maze.toml with extra arguments:
/// the summary line.
fn run_maze(extra: &[&str]) -> String {
    let out = tempfile::tempdir().unwrap();
    let assert = Command::cargo_bin("sobot")
        .expect("the sobot binary is built")
        .args(["run", "--map", &format!("{ROOT}/maps/maze.toml")])
        .args(["--brain", "navigator", "--out"])
        .arg(out.path())
        .args(extra)
        .assert()
        .success();
    String::from_utf8(assert.get_output().stdout.clone()).unwrap()
}

/// The simulated seconds of a summary line `NAME: OUTCOME after N steps (T s simulated)...`.
fn seconds(summary: &str) -> f64 {
    let open = summary.find('(').unwrap();
    summary[open + 1..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn an_encoder_that_stops_at_5_s_stops_the_run_with_a_fault() {
    let file = format!("{ROOT}/maps/noise/encoder_left_stopped.toml");
    let summary = run_maze(&["--noise", &file]);
    assert!(summary.starts_with("maze: fault after"), "{summary}");
    let t = seconds(&summary);
    assert!((5.0..5.5).contains(&t), "{summary}");
    // The summary says which part failed, as the JSON does.
    assert!(
        summary.contains(": fault monitor: the left encoder stopped"),
        "{summary}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&run_maze(&["--noise", &file, "--json"])).unwrap();
    assert!(
        json["fault"].as_str().unwrap().contains("left encoder"),
        "{json}"
    );
    // Without the monitor the brain drives on, blind to its own motion.
    let summary = run_maze(&["--noise", &file, "--set", "monitor.enabled=0"]);
    assert!(!summary.contains("fault"), "{summary}");
}

#[test]
fn a_sensor_that_drops_out_under_noise_stops_the_run_with_a_fault() {
    let file = format!("{ROOT}/maps/noise/realistic_dropout_sensor3.toml");
    let summary = run_maze(&["--noise", &file]);
    assert!(summary.starts_with("maze: fault after"), "{summary}");
    let t = seconds(&summary);
    assert!((5.0..8.0).contains(&t), "{summary}");
    assert!(
        summary.contains("sensor 3"),
        "the summary names the sensor: {summary}"
    );
    // The same noise without the fault reaches the goal.
    let summary = run_maze(&["--noise", "realistic"]);
    assert!(summary.starts_with("maze: goal after"), "{summary}");
}

/// `sobot run --brain navigator` on the random map of `seed` (drawn with
/// `random_args`, e.g. `--robot khepera-iv`), with `run_args`: the summary line.
fn run_random(seed: u32, random_args: &[&str], run_args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.toml");
    Command::cargo_bin("sobot")
        .unwrap()
        .args(["random", "--seed", &seed.to_string(), "--out"])
        .arg(&map)
        .args(random_args)
        .assert()
        .success();
    let assert = Command::cargo_bin("sobot")
        .unwrap()
        .args(["run", "--brain", "navigator", "--map"])
        .arg(&map)
        .arg("--out")
        .arg(dir.path().join("out"))
        .args(run_args)
        .assert()
        .success();
    String::from_utf8(assert.get_output().stdout.clone()).unwrap()
}

#[test]
fn a_surface_crossing_a_dead_sensors_beam_is_not_driven_into() {
    // Sensor 1 traces a box's face closing in while a dead sensor 2 reads
    // nothing (map 323), and sensor 2 glimpses the edge of a box straight
    // ahead, where a dead sensor 3 looks (map 908): both collided at full
    // speed before the navigator carried the traced surface on into the
    // silent beam (`src/navigator/gaps.rs`).
    for (seed, fault) in [(323, "dropout_sensor2"), (908, "dropout_sensor3")] {
        let file = format!("{ROOT}/maps/noise/{fault}.toml");
        let summary = run_random(seed, &[], &["--noise", &file]);
        assert!(!summary.contains("collision"), "{fault}: {summary}");
    }
}

#[test]
fn healthy_khepera_ivs_under_noise_are_not_stopped_by_the_blind_sensor_rule() {
    // Two noisy hits of a sensor reading 1 to 3 cm, where the Khepera IV's
    // response is flat (990 to 1023), lie up to 2 cm apart along its beam;
    // joined, they made a "surface" that a neighbour's beam crossed while
    // reading nothing (maps 22, 54 and 145 stopped with `fault`).
    for seed in [22, 54, 145] {
        let summary = run_random(seed, &["--robot", "khepera-iv"], &["--noise", "realistic"]);
        assert!(!summary.contains("fault"), "{seed}: {summary}");
    }
}
