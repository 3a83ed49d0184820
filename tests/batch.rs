//! `sobot random`, `sobot batch` and `sobot merge` end to end: determinism
//! across threads, shards that merge into the unsharded file, and a killed
//! batch that resumes into the uninterrupted file.

use assert_cmd::Command;
use std::path::Path;
use std::time::{Duration, Instant};

fn sobot() -> Command {
    Command::cargo_bin("sobot").expect("the sobot binary is built")
}

/// `sobot batch` on seeds 0..24 (40 s limit) into `out`, which must succeed.
fn batch_into(out: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    sobot()
        .args(["batch", "--seeds", "0..24", "--max-time", "40", "--out"])
        .arg(out)
        .args(extra)
        .assert()
        .success()
}

/// The results file of [`batch_into`] `dir/name`.
fn batch(dir: &Path, name: &str, extra: &[&str]) -> String {
    let out = dir.join(name);
    batch_into(&out, extra);
    std::fs::read_to_string(out).unwrap()
}

fn deterministic_part(summary: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(summary).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

#[test]
fn random_maps_are_reproducible_and_load() {
    let dir = tempfile::tempdir().unwrap();
    let one = sobot()
        .args(["random", "--seed", "42"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let two = sobot()
        .args(["random", "--seed", "42"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert_eq!(one, two);
    let text = String::from_utf8(one).unwrap();
    assert!(text.starts_with("name = \"random_0042\"\n"), "{text}");
    sobot()
        .args(["random", "--seed", "40", "--count", "3", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let saved = std::fs::read_to_string(dir.path().join("random_0042.toml")).unwrap();
    assert_eq!(
        saved, text,
        "--count writes the same map as a single --seed"
    );
    assert!(
        dir.path().join("random_0040.toml").exists()
            && dir.path().join("random_0041.toml").exists()
    );
    sobot_map::load(&dir.path().join("random_0041.toml"));
}

mod sobot_map {
    pub fn load(path: &std::path::Path) {
        sobot::map::Map::load(path).expect("a generated map loads");
    }
}

#[test]
fn one_and_two_threads_give_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let a = batch(dir.path(), "t1.csv", &["--threads", "1"]);
    let b = batch(dir.path(), "t2.csv", &["--threads", "2"]);
    assert_eq!(a, b);
    assert_eq!(a.lines().count(), 25);
    assert_eq!(
        deterministic_part(&dir.path().join("t1.summary.json")),
        deterministic_part(&dir.path().join("t2.summary.json"))
    );
}

#[test]
fn two_shards_merged_give_the_unsharded_file() {
    let dir = tempfile::tempdir().unwrap();
    let whole = batch(dir.path(), "whole.csv", &[]);
    let s0 = batch(dir.path(), "s0.csv", &["--shard", "0/2"]);
    let s1 = batch(dir.path(), "s1.csv", &["--shard", "1/2"]);
    assert!(
        s0.lines().count() > 1 && s1.lines().count() > 1,
        "both shards have work"
    );
    assert_eq!(
        s0.lines().count() + s1.lines().count(),
        whole.lines().count() + 1
    );
    sobot()
        .arg("merge")
        .arg(dir.path().join("s1.csv"))
        .arg(dir.path().join("s0.csv"))
        .arg("--out")
        .arg(dir.path().join("merged.csv"))
        .assert()
        .success();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("merged.csv")).unwrap(),
        whole
    );
    assert_eq!(
        deterministic_part(&dir.path().join("merged.summary.json")),
        deterministic_part(&dir.path().join("whole.summary.json"))
    );
}

#[test]
fn a_torn_results_file_resumes_into_the_uninterrupted_file() {
    let dir = tempfile::tempdir().unwrap();
    let whole = batch(dir.path(), "whole.csv", &[]);
    // What a kill leaves: some rows in finishing order, then half a line.
    let mut lines: Vec<&str> = whole.lines().collect();
    let header = lines.remove(0);
    let mut torn = format!("{header}\n");
    for l in lines.iter().rev().take(7) {
        torn += l;
        torn.push('\n');
    }
    torn += &lines[0][..lines[0].len() / 2];
    let path = dir.path().join("resumed.csv");
    std::fs::write(&path, torn).unwrap();
    let assert = batch_into(&path, &["--resume"]);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
    assert!(stderr.contains("kept 7 rows, dropped 1"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
}

#[test]
fn a_batch_killed_with_sigkill_resumes_into_the_uninterrupted_file() {
    let dir = tempfile::tempdir().unwrap();
    let whole = batch(dir.path(), "whole.csv", &[]);
    let path = dir.path().join("killed.csv");
    let bin = assert_cmd::cargo::cargo_bin("sobot");
    let mut child = std::process::Command::new(&bin)
        .args([
            "batch",
            "--seeds",
            "0..24",
            "--max-time",
            "40",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once a few rows are on disk (or whenever it gets there).
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let rows = std::fs::read_to_string(&path)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows >= 4 || Instant::now() > deadline || child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill(); // SIGKILL on Unix
    let _ = child.wait();
    batch_into(&path, &["--resume"]);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
}

#[test]
fn plots_are_written_for_the_chosen_outcomes() {
    let dir = tempfile::tempdir().unwrap();
    let results = batch(
        dir.path(),
        "r.csv",
        &["--plots", dir.path().join("plots").to_str().unwrap()],
    );
    let failures: Vec<&str> = results
        .lines()
        .skip(1)
        .filter(|l| !l.contains(",goal,"))
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert!(
        !failures.is_empty(),
        "seeds 0..24 with a 40 s limit have failures"
    );
    for name in &failures {
        let png = std::fs::read(dir.path().join("plots").join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
    }
    let pngs = std::fs::read_dir(dir.path().join("plots")).unwrap().count();
    assert_eq!(pngs, failures.len(), "goal runs are not plotted by default");
}

#[test]
fn bad_batch_requests_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    for (args, message) in [
        (vec!["batch", "--seeds", "5..5"], "must be larger"),
        (
            vec!["batch", "--seeds", "0..18446744073709551615"],
            "split the range",
        ),
        (
            vec!["batch", "--seeds", "0..3", "--shard", "2/2"],
            "0-based",
        ),
        (
            vec![
                "batch",
                "--seeds",
                "0..3",
                "--plots",
                "p",
                "--plots-for",
                "goal,crash",
            ],
            "crash",
        ),
    ] {
        let assert = sobot().current_dir(dir.path()).args(&args).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let assert = sobot()
        .args(["batch", "--maps"])
        .arg(&empty)
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("no *.toml maps"));
}
