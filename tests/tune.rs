//! `sobot tune` end to end on a handful of maps: the same seed gives the
//! same bytes on one thread or two, a search resumed from its log (even
//! from a torn last line) ends where an unbroken one does, and bad
//! requests are refused before any work.

use assert_cmd::Command;
use std::path::Path;

fn sobot() -> Command {
    Command::cargo_bin("sobot").expect("the sobot binary is built")
}

fn tune(dir: &Path, extra: &[&str]) {
    sobot()
        .args([
            "tune",
            "--train-seeds",
            "0..5",
            "--validate-seeds",
            "100..103",
            "--params",
            "go_to_goal.kp,follow_wall.distance_m",
            "--max-time",
            "40",
            "--out",
        ])
        .arg(dir.join("tuned.toml"))
        .args(extra)
        .assert()
        .success();
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_brain_on_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    tune(&one, &["--budget", "8", "--threads", "1"]);
    tune(&two, &["--budget", "8", "--threads", "2"]);
    assert_eq!(read(&one, "tuned.toml"), read(&two, "tuned.toml"));
    assert_eq!(read(&one, "tune.csv"), read(&two, "tune.csv"));
    let log = read(&one, "tune.csv");
    assert_eq!(log.lines().count(), 1 + 8, "{log}");
    assert!(log.starts_with("evaluation,generation,go_to_goal.kp,follow_wall.distance_m,score,"));
    let png = std::fs::read(one.join("tune.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(png, std::fs::read(two.join("tune.png")).unwrap());
    // The tuned file reads back as a brain.
    sobot()
        .args(["brain", "show"])
        .arg(one.join("tuned.toml"))
        .assert()
        .success();
}

#[test]
fn the_population_sets_the_generations_and_an_objective_may_be_weights() {
    let tmp = tempfile::tempdir().unwrap();
    tune(
        tmp.path(),
        &[
            "--budget",
            "6",
            "--population",
            "3",
            "--objective",
            "collision=1,time=0.5",
        ],
    );
    let log = read(tmp.path(), "tune.csv");
    let generations: Vec<&str> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(generations, ["0", "0", "0", "1", "1", "1"], "{log}");
    let tuned = read(tmp.path(), "tuned.toml");
    assert!(tuned.contains("objective collision=1,time=0.5)"), "{tuned}");
}

#[test]
fn a_resumed_search_ends_where_an_unbroken_one_does() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, broken) = (tmp.path().join("whole"), tmp.path().join("broken"));
    tune(&whole, &["--budget", "10"]);
    tune(&broken, &["--budget", "5"]);
    // A kill in the middle of writing a row leaves a torn last line.
    let mut log = read(&broken, "tune.csv");
    let keep = log.len() - 7;
    log.truncate(keep);
    std::fs::write(broken.join("tune.csv"), log).unwrap();
    tune(&broken, &["--budget", "10", "--resume"]);
    assert_eq!(read(&whole, "tune.csv"), read(&broken, "tune.csv"));
    assert_eq!(read(&whole, "tuned.toml"), read(&broken, "tuned.toml"));
}

#[test]
fn bad_requests_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tuned.toml");
    for (args, message) in [
        (
            vec!["--params", "go_to_goal.kq"],
            "--params: classic has no parameter `go_to_goal.kq` (did you mean `go_to_goal.kp`?)",
        ),
        (
            vec!["--objective", "fast"],
            "--objective fast: not an objective",
        ),
        (
            vec!["--objective", "collision=-1"],
            "--objective collision=-1: `collision=-1`: the weight must be a number, at least 0",
        ),
        (
            vec!["--population", "1"],
            "--population: 1 cannot rank candidates",
        ),
        (
            vec!["--validate-seeds", "2..4"],
            "map `random_0002` is both a training and a validation map",
        ),
        (vec!["--budget", "0"], "--budget must be at least 1"),
        (
            vec!["--step", "0"],
            "--step: 0 is not a fraction of a range",
        ),
    ] {
        let assert = sobot()
            .args(["tune", "--train-seeds", "0..3", "--out"])
            .arg(&out)
            .args(&args)
            .assert()
            .code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?}");
    }
}
