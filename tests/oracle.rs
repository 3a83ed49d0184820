//! The evaluation oracle on maps with answers worked out by hand, and
//! checks of its verdicts on random maps that do not trust its own code:
//! every path it reports is checked against the obstacles' exact shapes,
//! and no map it calls unsolvable is solved by the classic brain.

use sobot::hal::RobotDescription;
use sobot::map::{random_map, Map, Obstacle, RandomMapSpec, RobotPlacement};
use sobot::oracle::{evaluate, OracleVerdict, RobotVerdict, Solvability, MAX_RELATIVE_ERROR};
use sobot::sim::{Outcome, RunOptions, Simulation};
use std::f64::consts::PI;

/// The classic brain's goal radius (m).
const GOAL_RADIUS: f64 = 0.05;

fn khepera() -> RobotDescription {
    RobotDescription::khepera_iii()
}

/// The Khepera III's circumscribed radius `R` (the nose corner) and inscribed radius `r` (the rear edge).
fn big_r() -> f64 {
    0.074f64.hypot(0.010)
}
const SMALL_R: f64 = 0.048;

fn map(start: [f64; 3], goal: [f64; 2], obstacles: Vec<Obstacle>) -> Map {
    Map {
        name: Some("test".into()),
        robot: None,
        start,
        goal,
        robots: Vec::new(),
        obstacles,
        noise: None,
    }
}

fn rect(center: [f64; 2], size: [f64; 2]) -> Obstacle {
    Obstacle::Rectangle {
        center,
        size,
        theta: 0.0,
    }
}

/// The JSON a successful `sobot` command printed (its errors shown if it failed).
fn json_of(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Asserts that `sobot ARGS` is refused (exit 2, nothing on standard
/// output) with a message naming `named`.
fn assert_refused_naming(args: &[&str], named: &str) {
    let out = assert_cmd::Command::cargo_bin("sobot")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains(named));
}

fn only(verdict: &OracleVerdict) -> &RobotVerdict {
    assert_eq!(verdict.robots.len(), 1);
    &verdict.robots[0]
}

/// Asserts a Yes whose length is within 1% of `expected` (and within the
/// oracle's own bracket, which must contain `expected`).
fn assert_yes_with_length(verdict: &OracleVerdict, expected: f64) {
    let r = only(verdict);
    assert_eq!(r.solvable, Solvability::Yes, "{r:?}");
    let (found, lower) = (
        r.shortest_path_m.unwrap(),
        r.shortest_path_lower_bound_m.unwrap(),
    );
    assert!(
        (found - expected).abs() <= MAX_RELATIVE_ERROR * expected,
        "found {found}, expected {expected}"
    );
    // The bracket holds the exact length (up to the margin, 1e-8 m per metre of map).
    assert!(
        lower <= expected + 1e-6 && expected <= found + 1e-6,
        "{lower} ≤ {expected} ≤ {found}"
    );
    assert_eq!(verdict.shortest_path_m, Some(found));
}

/// Four walls 0.05 m thick around the square of side `inner` centred on `center`.
fn closed_box(center: [f64; 2], inner: f64) -> Vec<Obstacle> {
    let (x, y, t) = (center[0], center[1], 0.05);
    let off = (inner + t) / 2.0;
    let long = inner + 2.0 * t;
    vec![
        rect([x, y + off], [long, t]),
        rect([x, y - off], [long, t]),
        rect([x + off, y], [t, long]),
        rect([x - off, y], [t, long]),
    ]
}

/// A box around `center` whose left wall has a gap of `gap` m centred on the box's axis.
fn box_with_gap(center: [f64; 2], inner: f64, gap: f64) -> Vec<Obstacle> {
    let mut walls = closed_box(center, inner);
    let left = walls.pop().unwrap();
    let Obstacle::Rectangle {
        center: c, size, ..
    } = left
    else {
        unreachable!()
    };
    let piece = (size[1] - gap) / 2.0;
    let shift = gap / 2.0 + piece / 2.0;
    walls.push(rect([c[0], c[1] + shift], [size[0], piece]));
    walls.push(rect([c[0], c[1] - shift], [size[0], piece]));
    walls
}

/// The rectangles turned by `angle` about the origin.
fn rotated(obstacles: Vec<Obstacle>, angle: f64) -> Vec<Obstacle> {
    let (s, c) = angle.sin_cos();
    obstacles
        .into_iter()
        .map(|o| match o {
            Obstacle::Rectangle {
                center,
                size,
                theta,
            } => Obstacle::Rectangle {
                center: [c * center[0] - s * center[1], s * center[0] + c * center[1]],
                size,
                theta: theta + angle,
            },
            other => other,
        })
        .collect()
}

#[test]
fn open_floor_is_the_straight_line_less_the_goal_radius() {
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 4.0], vec![]),
        &khepera(),
        GOAL_RADIUS,
    );
    let r = only(&verdict);
    assert_eq!(r.solvable, Solvability::Yes);
    assert!((r.shortest_path_m.unwrap() - 4.95).abs() < 1e-9, "{r:?}");
    assert_eq!(r.path.len(), 2);
    assert!((r.path[1][0] - 3.0 * 4.95 / 5.0).abs() < 1e-9);
    // A start on the goal disc has nothing to drive.
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [0.03, 0.0], vec![]),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.shortest_path_m, Some(0.0));
}

#[test]
fn a_wall_is_gone_round_by_its_end() {
    // A wall 0.1 m thick and 2 m long across the line from (0, 0) to (3, 0):
    // x in [1.45, 1.55], y in [−1, 1]. The R-disc's centre goes round the
    // wall's two top corners on arcs of radius R: from the start, a tangent
    // to the circle round (1.45, 1), an arc over it, 0.1 m along the top,
    // the mirror image down to the goal, less the goal radius.
    let wall = rect([1.5, 0.0], [0.1, 2.0]);
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], vec![wall]),
        &khepera(),
        GOAL_RADIUS,
    );
    let big = big_r();
    let d = 1.45f64.hypot(1.0);
    let tangent = (d * d - big * big).sqrt();
    // The tangent's heading: the corner's bearing turned away by asin(R/d);
    // the arc turns the path from that heading to level, an angle equal to it.
    let heading = 1.0f64.atan2(1.45) + (big / d).asin();
    let expected = 2.0 * tangent + 2.0 * big * heading + 0.1 - GOAL_RADIUS;
    // By hand: R = 0.074673, d = √3.1025 = 1.761391, tangent = √(d² − R²)
    // = 1.759808, heading = atan(1/1.45) + asin(R/d) = 0.603749 + 0.042407
    // = 0.646156 rad: 3.519616 + 0.096500 + 0.1 − 0.05 = 3.666116 m.
    assert!((expected - 3.666116).abs() < 1e-6, "{expected}");
    assert_yes_with_length(&verdict, expected);
    let path = &only(&verdict).path;
    assert!(path.iter().all(|p| p[1] >= 0.0), "over the top: {path:?}");
}

#[test]
fn a_circle_is_wrapped_along_its_arc() {
    // A disc of radius 0.5 at (2, 0) between the start (0, 0) and the goal
    // (4, 0): the R-disc's centre keeps a = 0.5 + R from its centre; two
    // tangents of √(2² − a²) and the arc of a·(π − 2·acos(a/2)) between them.
    let circle = Obstacle::Circle {
        center: [2.0, 0.0],
        radius: 0.5,
    };
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [4.0, 0.0], vec![circle]),
        &khepera(),
        GOAL_RADIUS,
    );
    let a = 0.5 + big_r();
    let expected = 2.0 * (4.0 - a * a).sqrt() + a * (PI - 2.0 * (a / 2.0).acos()) - GOAL_RADIUS;
    assert_yes_with_length(&verdict, expected);
    // The bracket is much tighter than 1% here.
    let r = only(&verdict);
    assert!(r.shortest_path_m.unwrap() - expected < 2e-3, "{r:?}");
}

#[test]
fn a_closed_box_round_the_goal_is_unsolvable() {
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], closed_box([3.0, 0.0], 0.6)),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
    assert_eq!(verdict.shortest_path_m, None);
    assert!(only(&verdict).path.is_empty());
    // And a box round the start.
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], closed_box([0.0, 0.0], 0.6)),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
}

#[test]
fn a_gap_narrower_than_the_inscribed_disc_is_no() {
    // 1% narrower than 2r: the first, 16-corner polygons inside the r-disc
    // are up to 1.9% smaller than it and let it through, so the verdict
    // needs the refinement.
    let walls = box_with_gap([3.0, 0.0], 0.6, 2.0 * SMALL_R * 0.99);
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], walls),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
}

#[test]
fn a_gap_just_wider_than_the_circumscribed_disc_is_yes_and_straight() {
    // 1% wider than 2R, on the straight line from start to goal: the first
    // 16-corner polygons round the R-disc are up to 2% bigger and close it.
    // Turned by π/16, the walls' faces meet the 16-gon at its corners, where
    // it is 2% wider than the disc (unturned, they would meet its flat sides).
    let turn = PI / 16.0;
    let walls = rotated(box_with_gap([3.0, 0.0], 0.6, 2.0 * big_r() * 1.01), turn);
    let goal = [3.0 * turn.cos(), 3.0 * turn.sin()];
    let verdict = evaluate(&map([0.0, 0.0, 0.0], goal, walls), &khepera(), GOAL_RADIUS);
    assert_yes_with_length(&verdict, 3.0 - GOAL_RADIUS);
    assert_eq!(only(&verdict).path.len(), 2, "straight through the gap");
    // Between 2r and 2R: the body may or may not get through.
    let walls = box_with_gap([3.0, 0.0], 0.6, big_r() + SMALL_R);
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], walls),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::Unknown);
}

#[test]
fn a_goal_inside_an_obstacle() {
    // Deep inside a large rectangle: no.
    let block = rect([3.0, 0.0], [1.0, 1.0]);
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], vec![block]),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
    // Inside a pin of radius 1 mm: the R-disc (R > goal radius) cannot get
    // its centre onto the goal disc, the r-disc (r + 1 mm < goal radius)
    // can, at the disc's edge: unknown.
    let pin = Obstacle::Circle {
        center: [3.0, 0.0],
        radius: 0.001,
    };
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], vec![pin]),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::Unknown);
    // Inside a wall whose face, at x = 2.99, cuts the goal disc: the r-disc's
    // centre stays left of 2.99 − r = 2.942, short of the disc (from 2.95): no.
    let wall = rect([3.49, 0.0], [1.0, 4.0]);
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [3.0, 0.0], vec![wall]),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
}

#[test]
fn a_goal_disc_half_covered_is_reached_where_the_grown_edge_crosses_it() {
    // A wall below the goal whose top face is R − 0.01 m under it: the
    // R-disc's centre keeps above y = 0.01, which cuts the goal disc. From
    // (5, 0.02) the nearest point of the disc, (3.05, 0.0005), is under that
    // line; the nearest reachable is where the line meets the goal circle,
    // (3 + √(0.05² − 0.01²), 0.01).
    let top = 0.01 - big_r();
    let wall = rect([3.0, (top - 1.0) / 2.0], [2.0, top + 1.0]);
    let verdict = evaluate(
        &map([5.0, 0.02, PI], [3.0, 0.0], vec![wall]),
        &khepera(),
        GOAL_RADIUS,
    );
    let landing = [3.0 + (0.05f64.powi(2) - 0.01f64.powi(2)).sqrt(), 0.01];
    let expected = (5.0 - landing[0]).hypot(0.02 - landing[1]);
    assert_yes_with_length(&verdict, expected);
    let end = *only(&verdict).path.last().unwrap();
    assert!(
        (end[0] - landing[0]).abs() < 1e-6 && (end[1] - landing[1]).abs() < 1e-6,
        "{end:?}"
    );
}

#[test]
fn a_cramped_start_drives_out_along_its_heading() {
    // A corridor 0.132 m wide, x in [−0.5, 0.5]: 2 mm either side of the
    // body (0.128 m wide), too narrow for the R-disc (0.149 m) to start in.
    // The robot drives straight out along its heading, where the R-disc is
    // clear √(R² − 0.066²) beyond the corridor's end, then on to the goal:
    // a straight line from start to goal after all.
    let walls = vec![
        rect([0.0, 0.116], [1.0, 0.1]),
        rect([0.0, -0.116], [1.0, 0.1]),
    ];
    for goal in [[2.0, 0.0], [-2.0, 0.0]] {
        let m = map([0.0, 0.0, 0.0], goal, walls.clone());
        let verdict = evaluate(&m, &khepera(), GOAL_RADIUS);
        assert_yes_with_length(&verdict, 2.0 - GOAL_RADIUS);
        let path = &only(&verdict).path;
        let out = 0.5 + (big_r().powi(2) - 0.066f64.powi(2)).sqrt();
        assert_eq!(path[1][1], 0.0, "{path:?}");
        assert!((path[1][0].abs() - out).abs() < 0.002, "{path:?}");
        assert_eq!(path[1][0].signum(), goal[0].signum(), "{path:?}");
    }
    // Closed at both ends, it cannot: the r-disc is shut in too.
    let mut closed = walls.clone();
    closed.push(rect([0.55, 0.0], [0.1, 0.332]));
    closed.push(rect([-0.55, 0.0], [0.1, 0.332]));
    let verdict = evaluate(
        &map([0.0, 0.0, 0.0], [2.0, 0.0], closed),
        &khepera(),
        GOAL_RADIUS,
    );
    assert_eq!(verdict.solvable, Solvability::No);
}

#[test]
fn several_robots_are_evaluated_alone_and_combined() {
    let mut m = map([0.0; 3], [0.0, 0.0], closed_box([3.0, 0.0], 0.6));
    let free = RobotPlacement {
        robot: None,
        start: [0.0, 0.0, 0.0],
        goal: [0.0, 2.0],
    };
    let boxed = RobotPlacement {
        robot: None,
        start: [0.0, 0.0, 0.0],
        goal: [3.0, 0.0],
    };
    m.robots = vec![free.clone(), free.clone()];
    let both = evaluate(&m, &khepera(), GOAL_RADIUS);
    assert_eq!(both.solvable, Solvability::Yes);
    assert!((both.shortest_path_m.unwrap() - 2.0 * 1.95).abs() < 1e-9);
    m.robots = vec![free.clone(), boxed];
    let one_boxed = evaluate(&m, &khepera(), GOAL_RADIUS);
    assert_eq!(one_boxed.solvable, Solvability::No);
    assert_eq!(one_boxed.shortest_path_m, None);
    assert_eq!(one_boxed.robots[0].solvable, Solvability::Yes);
    assert_eq!(one_boxed.robots[1].solvable, Solvability::No);
    assert_eq!(
        [Solvability::Yes, Solvability::No, Solvability::Unknown].map(Solvability::name),
        ["yes", "no", "unknown"]
    );
}

#[test]
fn nonsense_input_is_unknown_not_a_panic() {
    let open = map([0.0; 3], [1.0, 0.0], vec![]);
    assert_eq!(
        evaluate(&open, &khepera(), f64::NAN).solvable,
        Solvability::Unknown
    );
    assert_eq!(
        evaluate(&open, &khepera(), -1.0).solvable,
        Solvability::Unknown
    );
    let mut robot = khepera();
    robot.body.truncate(2);
    assert_eq!(
        evaluate(&open, &robot, GOAL_RADIUS).solvable,
        Solvability::Unknown
    );
    let bad = map([0.0; 3], [1.0, f64::INFINITY], vec![]);
    assert_eq!(
        evaluate(&bad, &khepera(), GOAL_RADIUS).solvable,
        Solvability::Unknown
    );
    let bad = map(
        [0.0; 3],
        [1.0, 0.0],
        vec![rect([0.5, f64::NAN], [0.1, 0.1])],
    );
    assert_eq!(
        evaluate(&bad, &khepera(), GOAL_RADIUS).solvable,
        Solvability::Unknown
    );
}

/// The distance from `p` to the segment from `a` to `b`.
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let turn = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let (d1, d2) = (turn(c, d, a), turn(c, d, b));
    let (d3, d4) = (turn(a, b, c), turn(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// The distance from the segment `a`–`b` to the convex polygon `corners` (exact).
fn segment_to_polygon(a: [f64; 2], b: [f64; 2], corners: &[[f64; 2]]) -> f64 {
    let n = corners.len();
    let inside = |p: [f64; 2]| {
        let turns: Vec<f64> = (0..n)
            .map(|i| {
                let (c, e) = (corners[i], corners[(i + 1) % n]);
                (e[0] - c[0]) * (p[1] - c[1]) - (e[1] - c[1]) * (p[0] - c[0])
            })
            .collect();
        turns.iter().all(|&t| t >= 0.0) || turns.iter().all(|&t| t <= 0.0)
    };
    if inside(a) || inside(b) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for i in 0..n {
        let (c, e) = (corners[i], corners[(i + 1) % n]);
        if segments_cross(a, b, c, e) {
            return 0.0;
        }
        d = d
            .min(point_segment(c, a, b))
            .min(point_segment(a, c, e))
            .min(point_segment(b, c, e));
    }
    d
}

/// The distance from the segment `a`–`b` to the obstacle's exact shape.
fn segment_to_obstacle(a: [f64; 2], b: [f64; 2], o: &Obstacle) -> f64 {
    match o {
        Obstacle::Circle { center, radius } => (point_segment(*center, a, b) - radius).max(0.0),
        Obstacle::Rectangle { .. } => segment_to_polygon(a, b, &o.outline(0)),
        Obstacle::Polygon { points } => segment_to_polygon(a, b, points),
    }
}

/// Checks a verdict of Yes against the map without the oracle's code: the
/// path starts at the start, ends on the goal disc, is as long as
/// reported, lies within the bracket, and keeps the R-disc off every
/// obstacle's exact shape (but for a first move along the start heading,
/// which may be a cramped start's drive).
fn check_path(m: &Map, r: &RobotVerdict, what: &str) {
    let (found, lower) = (
        r.shortest_path_m.unwrap(),
        r.shortest_path_lower_bound_m.unwrap(),
    );
    assert!(
        lower <= found && found <= lower * (1.0 + MAX_RELATIVE_ERROR),
        "{what}"
    );
    let straight = (m.goal[0] - m.start[0]).hypot(m.goal[1] - m.start[1]) - GOAL_RADIUS;
    assert!(lower >= straight - 1e-9, "{what}: {lower} < {straight}");
    let path = &r.path;
    assert_eq!(path[0], [m.start[0], m.start[1]], "{what}");
    let last = path[path.len() - 1];
    assert!(
        (last[0] - m.goal[0]).hypot(last[1] - m.goal[1]) <= GOAL_RADIUS + 1e-9,
        "{what}"
    );
    let length: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    assert!((length - found).abs() < 1e-9, "{what}");
    let (s, c) = m.start[2].sin_cos();
    let along_heading =
        |p: [f64; 2]| ((p[0] - m.start[0]) * s - (p[1] - m.start[1]) * c).abs() < 1e-12;
    let skip = usize::from(path.len() > 2 && along_heading(path[1]));
    for w in path[skip..].windows(2) {
        for o in &m.obstacles {
            let d = segment_to_obstacle(w[0], w[1], o);
            assert!(d >= big_r(), "{what}: {d} from {o:?} on {w:?}");
        }
    }
}

#[test]
fn random_map_paths_keep_the_circumscribed_disc_off_every_obstacle() {
    let robot = khepera();
    let mut checked = 0;
    for seed in 0..60 {
        let m = random_map(seed, &RandomMapSpec::default(), &robot);
        let verdict = evaluate(&m, &robot, GOAL_RADIUS);
        let r = only(&verdict);
        if r.solvable == Solvability::Yes {
            check_path(&m, r, &format!("seed {seed}"));
            checked += 1;
        } else {
            assert!(r.path.is_empty() && r.shortest_path_m.is_none());
        }
    }
    assert!(checked > 45, "{checked}");
}

/// Whether the r-disc can get from the start to the goal disc moving
/// between the points of a 3 cm grid through the start: a point counts as
/// free where the disc of radius r + 1.5 cm round it is clear, so every
/// move to a free neighbour keeps the r-disc clear. A path found is a real
/// one; none found proves nothing.
fn grid_reaches_goal(m: &Map) -> bool {
    let (h, half) = (0.03, 150i64);
    let point = |i: i64, j: i64| [m.start[0] + i as f64 * h, m.start[1] + j as f64 * h];
    let clearance = SMALL_R + h / 2.0;
    // Each obstacle's bounding circle, to skip the far ones quickly.
    let bounds: Vec<([f64; 2], f64)> = m
        .obstacles
        .iter()
        .map(|o| {
            let corners = o.outline(16);
            let c = corners
                .iter()
                .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
            let c = [c[0] / corners.len() as f64, c[1] / corners.len() as f64];
            let r = corners
                .iter()
                .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
                .fold(0.0, f64::max);
            // (A circle's 16-gon lies inside it: pad by its radius's 2%.)
            (c, r * 1.02)
        })
        .collect();
    let free = |p: [f64; 2]| {
        m.obstacles.iter().zip(&bounds).all(|(o, (c, r))| {
            (p[0] - c[0]).hypot(p[1] - c[1]) - r >= clearance
                || segment_to_obstacle(p, p, o) >= clearance
        })
    };
    let index = |i: i64, j: i64| ((i + half) * (2 * half + 1) + (j + half)) as usize;
    let mut seen = vec![false; ((2 * half + 1) * (2 * half + 1)) as usize];
    if !free(point(0, 0)) {
        return false;
    }
    let mut stack = vec![(0i64, 0i64)];
    seen[index(0, 0)] = true;
    while let Some((i, j)) = stack.pop() {
        let p = point(i, j);
        if (p[0] - m.goal[0]).hypot(p[1] - m.goal[1]) <= GOAL_RADIUS {
            return true;
        }
        for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (a, b) = (i + di, j + dj);
            if a.abs() > half || b.abs() > half || seen[index(a, b)] {
                continue;
            }
            seen[index(a, b)] = true;
            if free(point(a, b)) {
                stack.push((a, b));
            }
        }
    }
    false
}

#[test]
fn circles_and_polygons_too() {
    // Maps of every shape, drawn from a fixed little generator.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut unit = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let robot = khepera();
    let mut verdicts = [0; 3];
    for case in 0..40 {
        let mut obstacles = Vec::new();
        while obstacles.len() < 70 {
            let center = [unit() * 6.0 - 3.0, unit() * 6.0 - 3.0];
            if center[0].hypot(center[1]) < 0.4 || (center[0] - 2.5).hypot(center[1] - 2.5) < 0.4 {
                continue;
            }
            let size = 0.05 + unit() * 0.8;
            obstacles.push(match obstacles.len() % 3 {
                0 => Obstacle::Circle {
                    center,
                    radius: size / 2.0,
                },
                1 => Obstacle::Rectangle {
                    center,
                    size: [size, 0.05 + unit() * 0.8],
                    theta: unit() * PI,
                },
                _ => {
                    // A convex polygon: corners at increasing angles on an ellipse.
                    let turn = unit() * PI;
                    let mut angles: Vec<f64> = (0..3 + (unit() * 5.0) as usize)
                        .map(|_| unit() * 2.0 * PI)
                        .collect();
                    angles.sort_by(f64::total_cmp);
                    angles.dedup_by(|a, b| (*a - *b).abs() < 0.2);
                    if angles.len() < 3 {
                        continue;
                    }
                    let points = angles
                        .iter()
                        .map(|a| {
                            let (x, y) = (size * a.cos(), 0.5 * size * a.sin());
                            let (s, c) = turn.sin_cos();
                            [center[0] + c * x - s * y, center[1] + s * x + c * y]
                        })
                        .collect();
                    Obstacle::Polygon { points }
                }
            });
        }
        let m = map([0.0, 0.0, unit() * PI], [2.5, 2.5], obstacles);
        let verdict = evaluate(&m, &robot, GOAL_RADIUS);
        let r = only(&verdict);
        match r.solvable {
            Solvability::Yes => check_path(&m, r, &format!("case {case}")),
            Solvability::No => assert!(!grid_reaches_goal(&m), "case {case}"),
            Solvability::Unknown => {}
        }
        verdicts[r.solvable as usize] += 1;
    }
    // (30 yes, 7 no and 3 unknown when written.)
    assert!(verdicts[0] > 20 && verdicts[1] > 2, "{verdicts:?}");
}

#[test]
fn no_map_called_unsolvable_is_solved_by_the_classic_brain() {
    let robot = khepera();
    let mut unsolvable = 0;
    for seed in 0..200 {
        let m = random_map(seed, &RandomMapSpec::default(), &robot);
        if evaluate(&m, &robot, GOAL_RADIUS).solvable != Solvability::No {
            continue;
        }
        unsolvable += 1;
        let run = Simulation::new(&m, &robot, RunOptions::default())
            .unwrap()
            .run(false);
        assert_ne!(run.summary().outcome, Outcome::Goal, "seed {seed}");
    }
    assert!(unsolvable >= 5, "{unsolvable}");
}

#[test]
fn the_cli_prints_the_verdict_of_a_map_and_counts_random_ones() {
    use assert_cmd::Command;
    let maze = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/maze.toml");
    let out = Command::cargo_bin("sobot")
        .unwrap()
        .args(["oracle", "--map", maze, "--json"])
        .output()
        .unwrap();
    let v = json_of(&out);
    let m = Map::load(maze).unwrap();
    let expected = evaluate(&m, &khepera(), GOAL_RADIUS);
    assert_eq!(v["solvable"], expected.solvable.name());
    assert_eq!(v["shortest_path_m"].as_f64(), expected.shortest_path_m);
    assert_eq!(v["robots"][0]["path"][0][0].as_f64(), Some(m.start[0]));
    let text = Command::cargo_bin("sobot")
        .unwrap()
        .args(["oracle", "--map", maze])
        .output()
        .unwrap();
    let line = String::from_utf8(text.stdout).unwrap();
    assert!(
        line.starts_with("maze: solvable yes, shortest path "),
        "{line}"
    );

    let out = Command::cargo_bin("sobot")
        .unwrap()
        .args(["oracle", "--seeds", "0..20", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let total: u64 = ["yes", "no", "unknown"]
        .iter()
        .map(|k| v[k].as_u64().unwrap())
        .sum();
    assert_eq!(total, 20);

    assert_refused_naming(&["oracle", "--map", "no-such-map.toml"], "no-such-map.toml");
}

#[test]
fn run_with_the_oracle_prints_the_verdict_and_draws_the_shortest_path() {
    use assert_cmd::Command;
    let maze = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/maze.toml");
    let dir = tempfile::tempdir().unwrap();
    let (with, without) = (dir.path().join("with"), dir.path().join("without"));
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["run", "--map", maze, "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        Command::cargo_bin("sobot")
            .unwrap()
            .args(&args)
            .output()
            .unwrap()
    };
    let v = json_of(&run(&with, &["--oracle", "--json"]));
    let m = Map::load(maze).unwrap();
    let expected = evaluate(&m, &khepera(), GOAL_RADIUS);
    assert_eq!(v["oracle"]["solvable"], expected.solvable.name());
    assert_eq!(
        v["oracle"]["shortest_path_m"].as_f64(),
        expected.shortest_path_m
    );
    assert_eq!(v["outcome"], "goal");
    let ratio = v["oracle"]["path_ratio"].as_f64().unwrap();
    let driven = v["path_length_m"].as_f64().unwrap();
    assert!((ratio - driven / expected.shortest_path_m.unwrap()).abs() < 1e-9);
    let text = run(&without, &[]);
    assert!(text.status.success());
    assert!(!String::from_utf8_lossy(&text.stdout).contains("oracle"));
    let plot = |dir: &std::path::Path| std::fs::read(dir.join("plot.png")).unwrap();
    assert_ne!(plot(&with), plot(&without), "the shortest path is drawn");
    let sentence = run(&with, &["--oracle"]);
    let line = String::from_utf8(sentence.stdout).unwrap();
    assert!(
        line.contains("\noracle: solvable yes, shortest path "),
        "{line}"
    );
}

#[test]
fn the_cli_counts_a_batchs_outcomes_by_margin() {
    use assert_cmd::Command;
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("results.csv");
    let batch = Command::cargo_bin("sobot")
        .unwrap()
        .args(["batch", "--seeds", "0..20", "--oracle", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(batch.status.success());
    let rows = sobot::batch::read_results(&csv).unwrap().rows;
    let goals_on_yes = rows
        .iter()
        .filter(|r| r.outcome == Outcome::Goal)
        .filter(|r| r.oracle.as_ref().unwrap().solvable == Solvability::Yes)
        .count() as u64;
    let v = json_of(
        &Command::cargo_bin("sobot")
            .unwrap()
            .args(["oracle", "--seeds", "0..20", "--json", "--results"])
            .arg(&csv)
            .output()
            .unwrap(),
    );
    let classes = v["results_by_margin_mm"].as_object().unwrap();
    let sum = |key: &str| -> u64 { classes.values().map(|c| c[key].as_u64().unwrap()).sum() };
    assert_eq!(sum("maps"), v["yes"].as_u64().unwrap());
    assert_eq!(sum("goal"), goals_on_yes);
    assert_eq!(v["yes_not_in_results"], 0);

    assert_refused_naming(
        &[
            "oracle",
            "--seeds",
            "0..5",
            "--results",
            "no-such-results.csv",
        ],
        "no-such-results.csv",
    );
}

#[test]
fn the_cli_gives_margins_of_a_map_and_of_random_ones_by_class() {
    use assert_cmd::Command;
    let maze = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/maze.toml");
    let out = Command::cargo_bin("sobot")
        .unwrap()
        .args(["oracle", "--map", maze, "--json", "--margin"])
        .output()
        .unwrap();
    let v = json_of(&out);
    let m = Map::load(maze).unwrap();
    let expected = sobot::oracle::margin(
        &m.obstacles,
        &m.placements()[0],
        &khepera(),
        GOAL_RADIUS,
        None,
    );
    assert!(expected.is_some());
    assert_eq!(v["robots"][0]["margin_m"].as_f64(), expected);

    // A map per line, then the counts, the solvable maps by margin class.
    let out = Command::cargo_bin("sobot")
        .unwrap()
        .args(["oracle", "--seeds", "0..30", "--json", "--margin"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 31);
    let (maps, summary) = lines.split_at(30);
    let with_margin = maps.iter().filter(|v| v["margin_m"].is_f64()).count() as u64;
    assert_eq!(with_margin, summary[0]["yes"].as_u64().unwrap());
    let by_class: u64 = summary[0]["yes_by_margin_mm"]
        .as_object()
        .unwrap()
        .values()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(by_class, with_margin);
    for v in maps.iter().filter(|v| v["solvable"] != "yes") {
        assert!(v["margin_m"].is_null(), "{v}");
    }
}

/// `run_batch` with the oracle over maps with known answers: open floor
/// (solvable, the straight line less the goal radius), a closed box round
/// the goal and a gap narrower than the body (both unsolvable).
#[test]
fn a_batch_with_the_oracle_writes_verdicts_paths_and_spl() {
    use sobot::batch::{read_results, run_batch, BatchError, BatchOptions, MapSet, RESULTS_HEADER};
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    let write = |name: &str, m: Map| std::fs::write(maps.join(name), m.to_toml()).unwrap();
    write("open.toml", map([0.0, 0.0, 0.0], [1.0, 0.0], Vec::new()));
    write(
        "boxed.toml",
        map([0.0, 0.0, 0.0], [1.0, 0.0], closed_box([1.0, 0.0], 0.4)),
    );
    write(
        "gap.toml",
        map(
            [0.0, 0.0, 0.0],
            [1.0, 0.0],
            box_with_gap([1.0, 0.0], 0.4, 2.0 * SMALL_R - 0.01),
        ),
    );
    let set = MapSet::dir(&maps).unwrap();
    let options = BatchOptions {
        run: RunOptions {
            max_time_s: 20.0,
            ..RunOptions::default()
        },
        oracle: true,
        ..BatchOptions::default()
    };
    let results = dir.path().join("results.csv");
    let report = run_batch(&set, None, &results, &options, &|_, _| {}).unwrap();
    let text = std::fs::read_to_string(&results).unwrap();
    assert!(text.starts_with(&format!(
        "{RESULTS_HEADER},solvable,shortest_path_m,path_ratio\n"
    )));
    let rows = read_results(&results).unwrap().rows;
    let by_name = |n: &str| rows.iter().find(|r| r.map == n).unwrap();

    let open = by_name("open");
    assert_eq!(open.outcome, Outcome::Goal);
    let cells = open.oracle.unwrap();
    assert_eq!(cells.solvable, Solvability::Yes);
    let shortest = cells.shortest_path_m.unwrap();
    assert!((shortest - (1.0 - GOAL_RADIUS)).abs() <= MAX_RELATIVE_ERROR * shortest);
    assert_eq!(cells.path_ratio, Some(open.path_length_m / shortest));
    for name in ["boxed", "gap"] {
        let cells = by_name(name).oracle.unwrap();
        assert_eq!(cells.solvable, Solvability::No, "{name}");
        assert_eq!((cells.shortest_path_m, cells.path_ratio), (None, None));
    }
    assert!(
        text.lines()
            .any(|l| l.starts_with("boxed,") && l.ends_with(",no,,")),
        "{text}"
    );

    let summary = report.summary.oracle.expect("the oracle's summary");
    assert_eq!(
        (summary.solvable, summary.unsolvable, summary.unknown),
        (1, 2, 0)
    );
    assert_eq!(
        (summary.goal_on_solvable, summary.goal_rate_on_solvable),
        (1, 1.0)
    );
    // The classic never says unreachable.
    assert_eq!(summary.unreachable_on_unsolvable, 0);
    let spl = shortest / open.path_length_m.max(shortest);
    assert_eq!(summary.spl, Some(spl));
    assert_eq!(
        summary.path_ratio_median,
        Some(open.path_length_m / shortest)
    );

    // Resuming without the oracle a file written with it is refused...
    let plain = BatchOptions {
        oracle: false,
        resume: true,
        ..options.clone()
    };
    let refused = run_batch(&set, None, &results, &plain, &|_, _| {});
    assert!(
        matches!(&refused, Err(BatchError::Mismatch(m)) if m.contains("oracle")),
        "{refused:?}"
    );
    // ...and without it, the rows and the summary are what they always were.
    let results = dir.path().join("plain.csv");
    let plain = BatchOptions {
        resume: false,
        ..plain
    };
    let report = run_batch(&set, None, &results, &plain, &|_, _| {}).unwrap();
    assert!(report.summary.oracle.is_none());
    let text = std::fs::read_to_string(&results).unwrap();
    assert!(text.starts_with(&format!("{RESULTS_HEADER}\n")));
    assert!(read_results(&results)
        .unwrap()
        .rows
        .iter()
        .all(|r| r.oracle.is_none()));
}
