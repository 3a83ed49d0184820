//! Broken maps through `sobot run`: every file in `tests/data/bad_maps/`
//! must fail with exit status 2 and a message that names the file and
//! points at the problem, without a panic and without writing anything.
#![cfg(feature = "sim")]

use assert_cmd::Command;
use sobot::map::{Map, MapError, MAX_MAP_BYTES};
use std::path::{Path, PathBuf};

const BAD_MAPS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bad_maps");

/// Each broken map and a fragment its message must contain, right after
/// the file name (so the line, and the column or obstacle, are checked too).
const EXPECTED: &[(&str, &str)] = &[
    ("duplicate_key.toml", ":3:1: duplicate key `goal`"),
    ("empty.toml", ":1:1: the file is empty; a map needs at least `goal = [x, y]` (m)"),
    ("far_goal.toml", ":2: goal: must lie within ±1e6 m, not [10000000, 0]"),
    (
        "inf_center.toml",
        ":9: obstacle 1: a rectangle's center, size and theta must be finite numbers, not center = [inf, 0.5]",
    ),
    ("missing_goal.toml", ":1:1: missing field `goal`: a map needs `goal = [x, y]` (m)"),
    ("misplaced_field.toml", ":8:8: obstacle 0: a circle has no `size` (it takes `center` and `radius`)"),
    ("misspelt_field.toml", ":7:1: unknown field `raduis`, expected one of "),
    ("nan_goal.toml", ":2: goal: must be two finite numbers [x, y], not [nan, 1]"),
    ("negative_radius.toml", ":9: obstacle 1: a circle's radius must be positive, not -1"),
    ("non_convex_polygon.toml", ":4: obstacle 0: the polygon is not convex"),
    ("not_utf8.toml", ":1:23: the file is not UTF-8 text"),
    ("obstacles_not_an_array.toml", ":4:1: invalid type: map, expected a sequence (give each obstacle its own `[[obstacles]]` header"),
    ("start_overlaps_obstacle.toml", ":5: obstacle 0: overlaps the robot at its start pose [0, 0, 0]"),
    ("syntax_error.toml", ":3:1: missing comma between array elements"),
    ("two_point_polygon.toml", ":4: obstacle 0: a polygon needs at least 3 points, not 2"),
    ("unknown_shape.toml", ":5:9: obstacle 0: unknown shape `triangle`, expected `rectangle`, `circle` or `polygon`"),
    ("wrong_length.toml", ":2:8: invalid length 1, expected an array of length 2"),
    ("wrong_type.toml", ":7:10: invalid type: string \"0.1\", expected a number"),
    ("zero_size.toml", ":4: obstacle 0: a rectangle's size must be positive, not [0, 0.3]"),
];

/// Runs `sobot run --map <map> --out <tmp>/out` and checks that it fails
/// as a bad input should; returns stderr.
fn refuses(map: &Path, fragment: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let assert = Command::cargo_bin("sobot")
        .unwrap()
        .arg("run")
        .arg("--map")
        .arg(map)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let output = assert.get_output();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let name = map.display().to_string();
    assert!(!stderr.contains("panicked"), "{name}: panic: {stderr}");
    assert!(
        stderr.contains(&format!("{name}{fragment}")),
        "{name}: stderr {stderr:?} lacks {fragment:?}"
    );
    assert!(
        output.stdout.is_empty(),
        "{name}: printed a summary: {:?}",
        String::from_utf8_lossy(&output.stdout)
    );
    for file in ["trajectory.csv", "plot.png"] {
        assert!(!out.join(file).exists(), "{name}: wrote {file}");
    }
    stderr
}

#[test]
fn every_bad_map_is_refused_with_its_file_and_problem() {
    for (file, fragment) in EXPECTED {
        refuses(&Path::new(BAD_MAPS).join(file), fragment);
    }
}

#[test]
fn a_misspelt_field_gets_a_suggestion() {
    let stderr = refuses(
        &Path::new(BAD_MAPS).join("misspelt_field.toml"),
        ":7:1: unknown field `raduis`",
    );
    assert!(stderr.contains("(did you mean `radius`?)"), "{stderr}");
}

#[test]
fn the_table_covers_every_file_in_the_directory() {
    let mut on_disk: Vec<String> = std::fs::read_dir(BAD_MAPS)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = EXPECTED.iter().map(|(f, _)| f.to_string()).collect();
    listed.sort();
    assert_eq!(
        on_disk, listed,
        "every bad map needs an expected message in EXPECTED"
    );
}

#[test]
fn an_oversized_file_is_refused_without_being_read() {
    let tmp = tempfile::tempdir().unwrap();
    let big: PathBuf = tmp.path().join("big.toml");
    // A sparse file: 1 byte over the limit, created instantly.
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(MAX_MAP_BYTES as u64 + 1).unwrap();
    drop(f);
    refuses(
        &big,
        ": the file is 16777217 bytes, more than the limit of 16777216 bytes (16 MiB)",
    );
    match Map::load(&big) {
        Err(MapError::TooLarge { .. }) => {}
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn a_directory_or_a_missing_file_is_an_io_error_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    refuses(tmp.path(), ": ");
    refuses(
        &tmp.path().join("missing.toml"),
        ": No such file or directory",
    );
}

#[test]
fn a_goal_inside_an_obstacle_is_a_warning_not_an_error() {
    let text = "goal = [1.0, 0.0]\n\
        [[obstacles]]\nshape = \"circle\"\ncenter = [0.0, 1.0]\nradius = 0.2\n\
        [[obstacles]]\nshape = \"rectangle\"\ncenter = [1.0, 0.1]\nsize = [0.5, 0.5]\ntheta = 0.3\n\
        [[obstacles]]\nshape = \"polygon\"\npoints = [[0.8, -0.2], [1.2, -0.2], [1.0, 0.3]]\n";
    let map =
        Map::parse(text, Path::new("inside.toml")).expect("a goal inside an obstacle is legal");
    let warnings = map.warnings();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].starts_with("obstacle 1: the goal [1, 0] is inside the obstacle"),
        "{warnings:?}"
    );
    assert!(warnings[1].starts_with("obstacle 2: "), "{warnings:?}");
    assert!(
        warnings.iter().all(|w| w.contains("can only time out")),
        "{warnings:?}"
    );
    // The shipped maps have none.
    for name in ["a", "box", "bread", "cake", "escape", "maze", "seed_0000"] {
        let map = Map::load(format!("{}/maps/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert!(map.warnings().is_empty(), "{name}: {:?}", map.warnings());
    }
}
