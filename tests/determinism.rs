//! Determinism: the same map gives the same bytes, run after run.
#![cfg(feature = "sim")]

use assert_cmd::Command;
use std::path::Path;

const MAPS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/maps");

/// `sobot run --json --map <map> --out <out>`: stdout, trajectory.csv, plot.png.
fn run(map: &str, out: &Path) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let assert = Command::cargo_bin("sobot")
        .unwrap()
        .args(["run", "--json", "--map", &format!("{MAPS}/{map}"), "--out"])
        .arg(out)
        .assert()
        .success();
    let stdout = assert.get_output().stdout.clone();
    let csv = std::fs::read(out.join("trajectory.csv")).unwrap();
    let png = std::fs::read(out.join("plot.png")).unwrap();
    (stdout, csv, png)
}

fn same_bytes_twice(map: &str) {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let first = run(map, a.path());
    let second = run(map, b.path());
    assert!(!first.1.is_empty() && !first.2.is_empty());
    assert!(
        first.0 == second.0,
        "{map}: JSON differs: {:?} vs {:?}",
        String::from_utf8_lossy(&first.0),
        String::from_utf8_lossy(&second.0)
    );
    assert!(first.1 == second.1, "{map}: trajectory.csv differs");
    assert!(first.2 == second.2, "{map}: plot.png differs");
}

#[test]
fn maze_gives_identical_bytes_twice() {
    same_bytes_twice("maze.toml");
}

#[test]
fn the_random_map_gives_identical_bytes_twice() {
    same_bytes_twice("seed_0000.toml");
}
