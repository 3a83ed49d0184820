//! How tight a map is for a robot: how much wider than the robot a disc
//! could be and still surely reach the goal.
//!
//! The verdict of Yes says the disc of the body's circumscribed radius `R`
//! reaches the goal disc. The *margin* says by how much: the largest `δ`
//! (to [`MARGIN_RESOLUTION_M`]) for which the body grown about its centre
//! to circumscribed radius `R + δ` still gets a Yes. A margin of 5 mm is a
//! map whose every way to the goal passes a gap only 10 mm wider than the
//! disc (or whose start or goal has no more room); a brain that keeps a
//! few millimetres from what it sees, or maps in cells of centimetres,
//! cannot be expected to find it. The margin is for evaluation only (the
//! brain never sees the map): it sorts a batch's maps by how much room
//! they leave, so that failures can be told apart from maps that leave
//! no room to fail in.

use super::{evaluate_robot, RobotVerdict, Solvability};
use crate::hal::RobotDescription;
use crate::map::{Obstacle, RobotPlacement};

/// How exactly the margin is found (m).
pub const MARGIN_RESOLUTION_M: f64 = 0.001;

/// The largest margin looked for (m): a map that leaves more room than
/// this gets this.
pub const MAX_MARGIN_M: f64 = 0.256;

/// The margin (m) of one robot of body `robot` placed as `placement` among
/// `obstacles`, its goal reached within `goal_radius_m`: `None` unless its
/// verdict is Yes, else a value in `0..=MAX_MARGIN_M`, found by bisection
/// to within [`MARGIN_RESOLUTION_M`] below the exact one (about nine
/// verdicts; a grown disc's verdict is a Yes for every smaller one).
/// `verdict` is the robot's own verdict, if already known.
pub fn margin(
    obstacles: &[Obstacle],
    placement: &RobotPlacement,
    robot: &RobotDescription,
    goal_radius_m: f64,
    verdict: Option<&RobotVerdict>,
) -> Option<f64> {
    let reaches = |extra_m: f64| {
        evaluate_robot(obstacles, placement, &grown(robot, extra_m), goal_radius_m).solvable
            == Solvability::Yes
    };
    let yes = match verdict {
        Some(v) => v.solvable == Solvability::Yes,
        None => reaches(0.0),
    };
    if !yes {
        return None;
    }
    if reaches(MAX_MARGIN_M) {
        return Some(MAX_MARGIN_M);
    }
    // Invariant: `lo` reaches, `hi` does not.
    let (mut lo, mut hi) = (0.0, MAX_MARGIN_M);
    while hi - lo > MARGIN_RESOLUTION_M {
        let mid = 0.5 * (lo + hi);
        if reaches(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// `robot` with its body grown about its centre so that its circumscribed
/// radius is `extra_m` more (its shape kept).
fn grown(robot: &RobotDescription, extra_m: f64) -> RobotDescription {
    let radius = super::inflate::circumscribed_radius(&robot.body);
    let mut bigger = robot.clone();
    if radius > 0.0 && extra_m > 0.0 {
        let k = (radius + extra_m) / radius;
        for p in &mut bigger.body {
            *p = [p[0] * k, p[1] * k];
        }
    }
    bigger
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Map;

    fn rect(center: [f64; 2], size: [f64; 2]) -> Obstacle {
        Obstacle::Rectangle {
            center,
            size,
            theta: 0.0,
        }
    }

    /// A closed 1 m box round the start, with a gap `gap_m` wide in the
    /// middle of its right-hand wall, and the goal outside, 1 m beyond it.
    fn box_with_gap(gap_m: f64) -> Map {
        let (half, wall) = (0.5, 0.05);
        let piece = (2.0 * half + wall - gap_m) / 2.0;
        let offset = gap_m / 2.0 + piece / 2.0;
        Map {
            name: Some("box".into()),
            robot: None,
            start: [0.0, 0.0, 0.0],
            goal: [1.5, 0.0],
            robots: Vec::new(),
            obstacles: vec![
                rect([-half, 0.0], [wall, 2.0 * half + wall]),
                rect([0.0, half], [2.0 * half + wall, wall]),
                rect([0.0, -half], [2.0 * half + wall, wall]),
                rect([half, offset], [wall, piece]),
                rect([half, -offset], [wall, piece]),
            ],
            noise: None,
        }
    }

    fn margin_of(map: &Map, robot: &RobotDescription) -> Option<f64> {
        margin(&map.obstacles, &map.placements()[0], robot, 0.05, None)
    }

    #[test]
    fn a_gap_leaves_a_margin_of_half_its_slack() {
        let robot = RobotDescription::khepera_iv();
        let r = super::super::inflate::circumscribed_radius(&robot.body);
        for slack in [0.004, 0.02, 0.06] {
            let m = margin_of(&box_with_gap(2.0 * r + slack), &robot)
                .expect("the gap is wider than the robot");
            // A disc grown by m passes a gap 2(r + m) wide: m is half the
            // slack, less the search's resolution and the oracle's polygons.
            assert!(
                m <= slack / 2.0 + 1e-9 && m >= slack / 2.0 - 0.003,
                "slack {slack}: margin {m}"
            );
        }
    }

    #[test]
    fn a_gap_too_narrow_gives_no_margin_and_open_floor_the_most() {
        let robot = RobotDescription::khepera_iv();
        let r = super::super::inflate::circumscribed_radius(&robot.body);
        assert_eq!(margin_of(&box_with_gap(2.0 * r - 0.01), &robot), None);
        let mut open = box_with_gap(0.1);
        open.obstacles.clear();
        assert_eq!(margin_of(&open, &robot), Some(MAX_MARGIN_M));
    }
}
