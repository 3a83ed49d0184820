//! `--brain`, `--set` and `sobot brain`, end to end: the default brain file
//! reproduces the classic byte for byte, a changed parameter changes the
//! run and is recorded, and mistakes are refused with exit 2 and nothing
//! written.

use assert_cmd::Command;
use std::path::Path;

const MAPS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/maps");

fn sobot() -> Command {
    Command::cargo_bin("sobot").expect("the sobot binary is built")
}

fn run(dir: &Path, extra: &[&str]) -> (String, Vec<u8>) {
    let out = sobot()
        .args([
            "run",
            "--json",
            "--map",
            &format!("{MAPS}/maze.toml"),
            "--out",
        ])
        .arg(dir)
        .args(extra)
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    (stdout, std::fs::read(dir.join("trajectory.csv")).unwrap())
}

#[test]
fn the_default_brain_file_is_the_classic_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let shown = sobot()
        .args(["brain", "show", "classic"])
        .assert()
        .success();
    let file = tmp.path().join("classic.toml");
    std::fs::write(&file, &shown.get_output().stdout).unwrap();
    let (plain_json, plain) = run(&tmp.path().join("plain"), &[]);
    let (_, named) = run(&tmp.path().join("named"), &["--brain", "classic"]);
    let (file_json, from_file) = run(
        &tmp.path().join("file"),
        &["--brain", file.to_str().unwrap()],
    );
    assert!(plain == named && plain == from_file);
    assert_eq!(plain_json, file_json);
    assert!(
        plain_json.contains(r#""brain":{"kind":"classic","changed":{}}"#),
        "{plain_json}"
    );
}

#[test]
fn a_changed_parameter_changes_the_run_and_is_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, plain) = run(&tmp.path().join("plain"), &[]);
    let (json, slow) = run(
        &tmp.path().join("slow"),
        &["--set", "limits.speed_fraction=0.5"],
    );
    assert_ne!(plain, slow);
    assert!(
        json.contains(r#""changed":{"limits.speed_fraction":0.5}"#),
        "{json}"
    );
    // The batch summary records it too.
    let results = tmp.path().join("results.csv");
    sobot()
        .args([
            "batch",
            "--seeds",
            "0..4",
            "--set",
            "go_to_goal.kp=4",
            "--out",
        ])
        .arg(&results)
        .assert()
        .success();
    let summary = std::fs::read_to_string(tmp.path().join("results.summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(v["brain"]["kind"], "classic");
    assert_eq!(v["brain"]["changed"]["go_to_goal.kp"], 4.0);
}

#[test]
fn mistakes_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.toml");
    std::fs::write(
        &bad,
        "kind = \"classic\"\n\n[follow_wall]\ndistanse_m = 0.1\n",
    )
    .unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--set".into(), "go_to_goal.kq=3".into()],
            "--set go_to_goal.kq=3: classic has no parameter `go_to_goal.kq` (did you mean `go_to_goal.kp`?)",
        ),
        (
            vec!["--set".into(), "go_to_goal.kp=inf".into()],
            "--set go_to_goal.kp=inf: `go_to_goal.kp` must be a number from 0 to 50, not inf",
        ),
        (
            vec!["--brain".into(), bad.display().to_string()],
            "bad.toml:4:1: classic has no parameter `distanse_m` under `[follow_wall]` (did you mean `distance_m`?)",
        ),
        (
            vec!["--brain".into(), "clasic".into()],
            "--brain clasic: not a built-in brain",
        ),
    ];
    for (args, message) in cases {
        let out = tmp.path().join("out");
        let assert = sobot()
            .args(["run", "--map", &format!("{MAPS}/a.toml"), "--out"])
            .arg(&out)
            .args(&args)
            .assert()
            .code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote output");
    }
}

#[test]
fn brain_list_names_the_built_in_brains() {
    let out = sobot().args(["brain", "list"]).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(text.starts_with("classic "), "{text}");
}

#[test]
fn a_brain_that_gives_up_says_why_in_the_summary() {
    // The goal inside a closed box 2 m ahead: the navigator maps the box
    // and gives up with its reason; the classic never gives up.
    let tmp = tempfile::tempdir().unwrap();
    let wall = |cx: f64, cy: f64, w: f64, h: f64| {
        format!(
            "[[obstacles]]\nshape = \"rectangle\"\ncenter = [{cx}, {cy}]\nsize = [{w}, {h}]\n\n"
        )
    };
    let map = tmp.path().join("boxed_goal.toml");
    std::fs::write(
        &map,
        String::from("start = [0.0, 0.0, 0.0]\ngoal = [2.0, 0.0]\n\n")
            + &wall(2.0, 0.35, 0.8, 0.1)
            + &wall(2.0, -0.35, 0.8, 0.1)
            + &wall(1.65, 0.0, 0.1, 0.6)
            + &wall(2.35, 0.0, 0.1, 0.6),
    )
    .unwrap();
    let summary = |extra: &[&str]| {
        let out = sobot()
            .args(["run", "--map"])
            .arg(&map)
            .arg("--out")
            .arg(tmp.path().join("out"))
            .args(extra)
            .assert()
            .success();
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    let line = summary(&["--brain", "navigator"]);
    assert!(line.starts_with("boxed_goal: unreachable after"), "{line}");
    let json: serde_json::Value =
        serde_json::from_str(&summary(&["--brain", "navigator", "--json"])).unwrap();
    assert_eq!(json["outcome"], "unreachable", "{json}");
    let reason = json["reason"].as_str().expect("a reason");
    // (From inside, the beams see the box's walls only here and there:
    // no route, or only through gaps too narrow for the body.)
    assert!(
        reason.starts_with("no route") || reason.contains("too narrow"),
        "{json}"
    );
    assert!(line.trim_end().ends_with(&format!(": {reason}")), "{line}");
    // A run that does not end `unreachable` has no reason.
    let json: serde_json::Value =
        serde_json::from_str(&summary(&["--json", "--max-time", "5"])).unwrap();
    assert_eq!(json["outcome"], "timeout", "{json}");
    assert!(json.get("reason").is_none(), "{json}");
}
