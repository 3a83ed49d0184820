//! `sobot random`, `sobot batch` and `sobot merge` end to end: determinism
//! across threads, shards that merge into the unsharded file, a killed
//! batch that resumes into the uninterrupted file, and the record beside
//! the results that refuses to resume or merge what does not belong
//! together.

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

#[test]
fn random_maps_for_another_robot_name_it_and_replay_its_batch_rows() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    sobot()
        .args([
            "random",
            "--seed",
            "5",
            "--count",
            "3",
            "--robot",
            "khepera-iv",
            "--out",
        ])
        .arg(&maps)
        .assert()
        .success();
    let text = std::fs::read_to_string(maps.join("random_0006.toml")).unwrap();
    assert!(text.contains("robot = \"khepera-iv\"\n"), "{text}");
    // The written maps give the rows the batch gives for those seeds on that robot.
    let run = |source: &[&str], name: &str| {
        let out = dir.path().join(name);
        sobot()
            .arg("batch")
            .args(source)
            .args(["--max-time", "20", "--out"])
            .arg(&out)
            .assert()
            .success();
        std::fs::read_to_string(out).unwrap()
    };
    let from_files = run(&["--maps", maps.to_str().unwrap()], "files.csv");
    let from_seeds = run(&["--seeds", "5..8", "--robot", "khepera-iv"], "seeds.csv");
    assert_eq!(from_files, from_seeds);
    let khepera_iii = run(&["--seeds", "5..8"], "k3.csv");
    assert_ne!(from_files, khepera_iii, "the robot is not the Khepera III");
    sobot()
        .args(["random", "--seed", "5", "--robot", "khepera-v"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("did you mean `khepera-iv`"));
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
    // What the killed batch had written beside it before its first row.
    std::fs::copy(
        dir.path().join("whole.provenance.json"),
        dir.path().join("resumed.provenance.json"),
    )
    .unwrap();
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

/// Runs `sobot` with `args`, which must fail with exit status 2; returns its stderr.
fn refused(args: &[&std::ffi::OsStr]) -> String {
    let assert = sobot().args(args).assert().code(2);
    let out = assert.get_output();
    assert!(out.stdout.is_empty(), "no partial output");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

#[test]
fn the_record_beside_the_results_says_what_produced_them() {
    let dir = tempfile::tempdir().unwrap();
    batch(dir.path(), "s1.csv", &["--shard", "1/3"]);
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s1.provenance.json")).unwrap())
            .unwrap();
    assert_eq!(
        record["map_set"],
        serde_json::json!({"kind": "seeds", "start": 0, "end": 24})
    );
    assert_eq!(record["shard"]["index"], 1);
    assert_eq!(record["shard"]["count"], 3);
    let rows = std::fs::read_to_string(dir.path().join("s1.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(record["shard"]["maps"], rows);
    assert_eq!(record["max_time_s"], 40.0);
    assert_eq!(record["dt_s"], 0.05);
    assert_eq!(record["robot"]["name"], "Khepera III");
    assert_eq!(
        record["brain"],
        serde_json::json!({"kind": "classic", "changed": {}})
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s1.summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["maps"], rows);
    assert_eq!(summary["maps_in_set"], 24);
}

#[test]
fn resuming_with_other_options_than_the_file_was_written_with_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let whole = batch(dir.path(), "r.csv", &[]);
    let path = dir.path().join("r.csv");
    let record_path = dir.path().join("r.provenance.json");
    let record = std::fs::read(&record_path).unwrap();
    for (options, message) in [
        (
            ["--seeds", "0..24", "--max-time", "60"],
            "max time: 60 s in this batch, 40 s in the file",
        ),
        (
            ["--seeds", "0..30", "--max-time", "40"],
            "maps: seeds 0..30 in this batch, seeds 0..24 in the file",
        ),
        (
            ["--seeds", "0..24", "--max-time", "40"],
            "share: shard 0/2 in this batch, the whole set in the file",
        ),
        (
            ["--seeds", "0..24", "--max-time", "40"],
            "brain: classic (go_to_goal.kp = 4) in this batch, classic in the file",
        ),
    ] {
        let mut args: Vec<&std::ffi::OsStr> = vec![os("batch")];
        args.extend(options.iter().map(|s| os(s)));
        if message.starts_with("share") {
            args.extend([os("--shard"), os("0/2")]);
        }
        if message.starts_with("brain") {
            args.extend([os("--set"), os("go_to_goal.kp=4")]);
        }
        args.extend([os("--resume"), os("--out"), path.as_os_str()]);
        let stderr = refused(&args);
        assert!(stderr.contains(message), "{options:?}: {stderr}");
        assert!(stderr.contains("written by another batch"), "{stderr}");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            whole,
            "the file is left as it was"
        );
        assert_eq!(std::fs::read(&record_path).unwrap(), record);
    }
    // A file without its record cannot be told to be of this batch.
    std::fs::remove_file(&record_path).unwrap();
    let stderr = refused(&[
        os("batch"),
        os("--seeds"),
        os("0..24"),
        os("--max-time"),
        os("40"),
        os("--resume"),
        os("--out"),
        path.as_os_str(),
    ]);
    assert!(
        stderr.contains("no record of what produced its rows"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
    // Without --resume the file is started over, with its record.
    batch_into(&path, &[]);
    assert_eq!(std::fs::read(&record_path).unwrap(), record);
}

/// Seeds 0..24 in three shards in `dir` as s0.csv, s1.csv, s2.csv; returns the unsharded file.
fn three_shards(dir: &Path) -> String {
    for k in 0..3 {
        batch(dir, &format!("s{k}.csv"), &["--shard", &format!("{k}/3")]);
    }
    batch(dir, "whole.csv", &[])
}

fn merge_args<'a>(dir: &'a Path, inputs: &[&str], out: &'a Path) -> Vec<std::ffi::OsString> {
    let mut args: Vec<std::ffi::OsString> = vec!["merge".into()];
    args.extend(inputs.iter().map(|i| dir.join(i).into_os_string()));
    args.push("--out".into());
    args.push(out.as_os_str().to_owned());
    args
}

#[test]
fn merge_refuses_a_set_with_a_missing_duplicated_or_foreign_shard() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = three_shards(d);
    let out = d.join("merged.csv");
    let run = |inputs: &[&str], extra: &[&str]| {
        let mut args = merge_args(d, inputs, &out);
        args.extend(extra.iter().map(|e| e.into()));
        sobot().args(&args).assert()
    };
    let stderr_of = |a: assert_cmd::assert::Assert| {
        let a = a.code(2);
        assert!(a.get_output().stdout.is_empty());
        String::from_utf8_lossy(&a.get_output().stderr).into_owned()
    };
    // Missing.
    let stderr = stderr_of(run(&["s0.csv", "s2.csv"], &[]));
    assert!(
        stderr.contains("shard 1/3 of seeds 0..24 is missing"),
        "{stderr}"
    );
    assert!(stderr.contains("--allow-partial"), "{stderr}");
    assert!(!out.exists(), "nothing written");
    // Duplicated.
    let stderr = stderr_of(run(&["s0.csv", "s1.csv", "s2.csv", "s1.csv"], &[]));
    assert!(stderr.contains("shard 1/3 is given 2 times"), "{stderr}");
    // Unfinished: a shard killed before its end.
    let s1 = std::fs::read_to_string(d.join("s1.csv")).unwrap();
    let cut: String = s1.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("t1.csv"), cut).unwrap();
    std::fs::copy(d.join("s1.provenance.json"), d.join("t1.provenance.json")).unwrap();
    let stderr = stderr_of(run(&["s0.csv", "t1.csv", "s2.csv"], &[]));
    assert!(stderr.contains("t1.csv holds 2 of the"), "{stderr}");
    // Foreign: another max time, another split; refused even when partial is allowed.
    sobot()
        .args([
            "batch",
            "--seeds",
            "0..24",
            "--max-time",
            "30",
            "--shard",
            "1/3",
            "--out",
        ])
        .arg(d.join("f1.csv"))
        .assert()
        .success();
    let stderr = stderr_of(run(&["s0.csv", "f1.csv", "s2.csv"], &["--allow-partial"]));
    assert!(stderr.contains("f1.csv is from another batch"), "{stderr}");
    assert!(stderr.contains("max time: 30 s in"), "{stderr}");
    batch(d, "g1.csv", &["--shard", "1/4"]);
    let stderr = stderr_of(run(&["s0.csv", "g1.csv", "s2.csv"], &["--allow-partial"]));
    assert!(stderr.contains("split the maps differently"), "{stderr}");
    // A row that is not of its file's shard.
    std::fs::copy(d.join("s0.csv"), d.join("x2.csv")).unwrap();
    std::fs::copy(d.join("s2.provenance.json"), d.join("x2.provenance.json")).unwrap();
    let stderr = stderr_of(run(&["s0.csv", "s1.csv", "x2.csv"], &["--allow-partial"]));
    assert!(stderr.contains("is not one of shard 2/3"), "{stderr}");
    assert!(!out.exists(), "nothing written");

    // Partial, when allowed: written, and the summary says how much of the set it holds.
    let a = run(&["s0.csv", "s2.csv"], &["--allow-partial"]).success();
    let output = a.get_output();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("warning: shard 1/3 of seeds 0..24 is missing"),
        "{stderr}"
    );
    let rows = std::fs::read_to_string(&out).unwrap().lines().count() - 1;
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.starts_with(&format!("{rows} of 24 maps: ")),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("merged.summary.json")).unwrap()).unwrap();
    assert_eq!(
        (summary["maps"].clone(), summary["maps_in_set"].clone()),
        (rows.into(), 24.into())
    );

    // Complete: the unsharded file, record and all.
    run(&["s2.csv", "s0.csv", "s1.csv"], &[]).success();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), whole);
    assert_eq!(
        std::fs::read(d.join("merged.provenance.json")).unwrap(),
        std::fs::read(d.join("whole.provenance.json")).unwrap()
    );
}

#[test]
fn merge_of_files_without_a_record_needs_allow_partial() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = three_shards(d);
    for k in 0..3 {
        std::fs::remove_file(d.join(format!("s{k}.provenance.json"))).unwrap();
    }
    let out = d.join("merged.csv");
    let args = merge_args(d, &["s0.csv", "s1.csv", "s2.csv"], &out);
    let a = sobot().args(&args).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr);
    assert!(stderr.contains("s0.csv has no record"), "{stderr}");
    let mut args = args;
    args.push("--allow-partial".into());
    sobot().args(&args).assert().success();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), whole);
    assert!(
        !d.join("merged.provenance.json").exists(),
        "no record is made up for rows of unknown origin"
    );
}

#[test]
fn errors_say_their_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("people.csv");
    std::fs::write(&csv, "name,age\nbob,3\n").unwrap();
    let stderr = refused(&[
        os("merge"),
        csv.as_os_str(),
        os("--out"),
        dir.path().join("m.csv").as_os_str(),
    ]);
    assert_eq!(
        stderr.matches("not a sobot results file").count(),
        1,
        "{stderr}"
    );
    assert_eq!(stderr.matches("people.csv").count(), 1, "{stderr}");
    let stderr = refused(&[os("run"), os("--map"), dir.path().as_os_str()]);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(stderr.matches("directory").count(), 1, "{stderr}");
}

#[test]
fn the_summary_counts_one_thread_in_the_singular() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.csv");
    let a = batch_into(&out, &["--threads", "1"]);
    let stdout = String::from_utf8_lossy(&a.get_output().stdout);
    assert!(stdout.contains(" on 1 thread, "), "{stdout}");
}

#[test]
fn a_directory_batch_resumes_only_while_its_maps_are_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    sobot()
        .args(["random", "--seed", "3", "--count", "4", "--out"])
        .arg(&maps)
        .assert()
        .success();
    let out = dir.path().join("r.csv");
    let batch_maps = |maps: &Path| {
        let mut cmd = sobot();
        cmd.args(["batch", "--max-time", "20", "--resume", "--maps"])
            .arg(maps)
            .arg("--out")
            .arg(&out);
        cmd.assert()
    };
    batch_maps(&maps).success();
    let first = std::fs::read_to_string(&out).unwrap();
    // The same maps spelt another way, and a comment added: the same set.
    let map = maps.join("random_0004.toml");
    let text = std::fs::read_to_string(&map).unwrap();
    std::fs::write(&map, format!("# a comment\n{text}")).unwrap();
    batch_maps(&maps.join(".")).success();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
    // Another goal: another set.
    let moved = text.replacen("goal = [", "goal = [0.25, 0.25]\n# was [", 1);
    std::fs::write(&map, moved).unwrap();
    let a = batch_maps(&maps).code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr);
    assert!(stderr.contains("maps: 4 map files of"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
}

#[test]
fn resuming_a_noisy_batch_with_other_noise_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.csv");
    let noisy = |extra: &[&str]| {
        let mut cmd = sobot();
        cmd.args([
            "batch",
            "--seeds",
            "0..4",
            "--max-time",
            "10",
            "--noise",
            "realistic",
        ])
        .args(extra)
        .arg("--out")
        .arg(&out);
        cmd.assert()
    };
    noisy(&[]).success();
    let first = std::fs::read_to_string(&out).unwrap();
    noisy(&["--resume"]).success();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
    let a = noisy(&["--resume", "--noise-seed", "5"]).code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr);
    assert!(
        stderr.contains("noise: one set of options in this batch, another in the file"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
}
