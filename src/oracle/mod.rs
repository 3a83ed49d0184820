//! The evaluation oracle: ground truth from a map's geometry alone, for
//! judging a brain's runs (no brain may use it). For each robot of a map,
//! is its goal reachable at all, and how long is the shortest way there?
//!
//! ```
//! use sobot::hal::RobotDescription;
//! use sobot::map::{random_map, RandomMapSpec};
//! use sobot::oracle::{evaluate, Solvability};
//!
//! let robot = RobotDescription::khepera_iii();
//! let map = random_map(0, &RandomMapSpec::default(), &robot);
//! let verdict = evaluate(&map, &robot, 0.05);
//! if verdict.solvable == Solvability::Yes {
//!     let shortest = verdict.shortest_path_m.unwrap();
//!     let straight = map.goal[0].hypot(map.goal[1]) - 0.05;
//!     assert!(shortest >= straight - 1e-9);
//! }
//! ```
//!
//! # What the verdicts mean
//!
//! A robot reaches its goal when its centre comes within the goal radius
//! of the goal point (the *goal disc*, as the classic brain counts it),
//! its body touching no obstacle on the way. The body may turn, so the
//! oracle bounds it by two discs centred on the robot-frame origin: the
//! *circumscribed* disc of radius `R` (the largest distance to a body
//! corner), which holds the body in every orientation, and the
//! *inscribed* disc of radius `r` (the distance to the nearest body edge),
//! which the body holds in every orientation.
//!
//! - [`Solvability::Yes`]: the `R`-disc surely reaches the goal disc, so
//!   the body does too (turning on the spot wherever the path bends).
//!   Where an obstacle comes within `R` of the start but clear of the body
//!   (random maps only keep obstacles off the body), the path may begin
//!   with a straight drive ahead or back along the start heading, the body
//!   as it is, to the nearest place where the `R`-disc is clear.
//! - [`Solvability::No`]: even the `r`-disc surely cannot, so the body
//!   cannot: the start is enclosed, the goal is, or obstacles cover the
//!   goal disc (maps may put a goal inside an obstacle; random maps have no
//!   outer walls, so an open start and goal are always joined round the
//!   outside).
//! - [`Solvability::Unknown`]: neither could be shown, e.g. a passage
//!   narrower than `2R` but wider than `2r`, which the body may or may not
//!   get through depending on how it turns.
//!
//! Both verdicts stay sound under the approximations: see
//! `solvability.rs`. Obstacles are grown by a disc (the configuration
//! space of a disc-shaped robot), the disc approximated by a regular
//! polygon that *circumscribes* it for Yes (obstacles slightly too big)
//! and that is *inscribed* in it for No (obstacles slightly too small).
//!
//! # How exact the shortest path is
//!
//! [`RobotVerdict::shortest_path_m`] is the length of the `R`-disc's
//! centre's path among the obstacles grown from outside (by `R` plus a
//! margin of `1e-8` times the map's extent, at least 10 nm). That path is
//! collision-free for the real disc, so it is no shorter than the exact
//! shortest path `ℓ*`. The same search among the obstacles grown from
//! inside by `R` gives [`RobotVerdict::shortest_path_lower_bound_m`], no
//! longer than `ℓ*` (its obstacles lie inside the true ones). Where the two
//! differ by more than [`MAX_RELATIVE_ERROR`] (1%), or only the inner
//! search found a way, the obstacles near the paths found get four times
//! the corners (16 per robot-sized disc at first, up to 1,024; a large
//! circle obstacle gets more in proportion to the square root of its
//! radius) and both searches run again. A verdict of Yes therefore comes
//! with a certificate: `(found − ℓ*)/ℓ* ≤ (found − lower)/lower ≤ 1%`.
//! (After a cramped start's straight drive, `ℓ*` is the shortest path
//! that begins with that drive.)
//!
//! Why 16 corners already suffice on ordinary maps: an `n`-gon that
//! circumscribes a disc of radius ρ lies within `ρ·(1/cos(π/n) − 1)` of
//! it, and one inscribed in it within `ρ·(1 − cos(π/n))`; together about
//! `ρ·π²/n²`, which is `R·3.9%` at `n = 16` (2.9 mm for the Khepera III,
//! `R` = 74.7 mm). To first order, a taut path that wraps obstacles
//! through a total turning angle Θ lengthens by Θ·δ when they grow by δ
//! (the first variation of length under a normal displacement is the
//! integral of curvature), so the bracket is about Θ·2.9 mm: under 1% for
//! any path longer than 0.3 m per radian of turning. Refinement mostly
//! matters where a passage is about `2R` wide, when one approximation
//! passes it and the other does not. The bracket cannot shrink below 1%
//! of a path of a few millimetres; if 1,024 corners do not close it, the
//! verdict stays Yes with the wider bracket in the lower bound (the
//! reported length is then still an upper bound). On the 500 random maps
//! of seeds 0..500 every Yes closed it (the widest bracket, 0.16%).

//! # How tight a map is
//!
//! [`margin()`] says how much room a solvable map leaves a robot: how much
//! wider than its circumscribed disc a disc could be and still surely
//! reach the goal (the same verdict of Yes for the body grown about its
//! centre), to [`MARGIN_RESOLUTION_M`]. It sorts a batch's failures into
//! those on maps that leave room and those on maps that leave a
//! millimetre or two (`sobot oracle --margin`).
//!
//! # Multi-robot maps
//!
//! Every robot is evaluated alone, as if the others were not there (they
//! move, so they are no fixed obstacle): [`OracleVerdict::robots`]. The
//! map's own verdict combines them: Yes if every robot's is Yes, No if any
//! robot's is No, Unknown otherwise; its shortest path is the sum of the
//! robots' (when all are Yes), the distance the team must cover at least.
//!
//! # The random maps
//!
//! Of the 500 random maps of seeds 0..500 (`random_map(seed,
//! &RandomMapSpec::default(), &RobotDescription::khepera_iii())`, goal
//! radius 0.05 m), `sobot oracle --seeds 0..500` finds 442 Yes (88.4%; 17
//! of them with a cramped start's straight drive), 45 No (9.0%) and 13
//! Unknown (2.6%: starts in pockets whose ways out are between `2r` =
//! 96 mm and `2R` = 149 mm wide). BENCHMARKS.md has the time per map.
//!
//! # Cost
//!
//! The search is A* over the reduced visibility graph (tangent moves
//! between grown obstacles' corners), with moves checked for collisions
//! through a bounding-box tree only when the search is about to take them.
//! Each step of the search looks at every corner of the map, so a search
//! costs up to (corners reached) × (corners): about 0.5 ms for a field of
//! 50 rectangles, 70 ms for one of 1,000 (BENCHMARKS.md).

mod broad_phase;
mod cspace;
mod escape;
mod inflate;
mod margin;
mod search;
mod solvability;
mod stats;

pub use margin::{margin, MARGIN_RESOLUTION_M, MAX_MARGIN_M};
pub use stats::{path_ratio, spl, SplEpisode};

use crate::hal::RobotDescription;
use crate::map::{Map, Obstacle, RobotPlacement};
use search::GoalDisc;
use solvability::{Body, Precision, Problem};

/// A point in the plane, world frame (m).
type Point = [f64; 2];

/// How far from exact (relative) the oracle lets a shortest path be
/// before it refines its polygons: 1%.
pub const MAX_RELATIVE_ERROR: f64 = 0.01;

/// Whether a robot can reach its goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Solvability {
    /// Surely reachable: even a disc holding the body in every orientation gets there.
    Yes,
    /// Surely unreachable: even a disc the body holds in every orientation cannot.
    No,
    /// Neither could be shown.
    Unknown,
}

impl Solvability {
    /// `"yes"`, `"no"` or `"unknown"`, as results files and reports write it.
    pub fn name(self) -> &'static str {
        match self {
            Solvability::Yes => "yes",
            Solvability::No => "no",
            Solvability::Unknown => "unknown",
        }
    }
}

/// A word that is not a verdict (`yes`, `no` or `unknown`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a verdict (yes, no or unknown)")]
pub struct UnknownVerdict(pub String);

impl std::str::FromStr for Solvability {
    type Err = UnknownVerdict;

    /// Reads what [`Solvability::name`] writes.
    fn from_str(s: &str) -> Result<Self, UnknownVerdict> {
        [Solvability::Yes, Solvability::No, Solvability::Unknown]
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| UnknownVerdict(s.to_string()))
    }
}

impl std::fmt::Display for Solvability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The oracle's verdict on one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotVerdict {
    /// Whether its goal is reachable.
    pub solvable: Solvability,
    /// The length (m) of the shortest collision-free path of the
    /// circumscribed disc's centre from the start to the goal disc, within
    /// [`MAX_RELATIVE_ERROR`] of exact (see the module docs); `None`
    /// unless `solvable` is Yes. 0 when the start is on the goal disc.
    pub shortest_path_m: Option<f64>,
    /// A length (m) the exact shortest path is surely no shorter than;
    /// `None` unless `solvable` is Yes.
    pub shortest_path_lower_bound_m: Option<f64>,
    /// That path's corners (m, world frame): the start, where it bends,
    /// and the point where it reaches the goal disc; empty unless Yes.
    pub path: Vec<[f64; 2]>,
}

impl RobotVerdict {
    /// The verdict when nothing can be shown.
    fn unknown() -> Self {
        RobotVerdict {
            solvable: Solvability::Unknown,
            shortest_path_m: None,
            shortest_path_lower_bound_m: None,
            path: Vec::new(),
        }
    }
}

/// The oracle's verdict on a map: every robot's, and their combination.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleVerdict {
    /// Yes if every robot's verdict is Yes, No if any robot's is No,
    /// Unknown otherwise (and for a verdict of no robots).
    pub solvable: Solvability,
    /// The sum of the robots' shortest paths (m), when every robot's
    /// verdict is Yes; otherwise `None`.
    pub shortest_path_m: Option<f64>,
    /// Each robot's verdict, in [`Map::placements`] order, each evaluated
    /// as if the other robots were not there.
    pub robots: Vec<RobotVerdict>,
}

impl OracleVerdict {
    /// The map's verdict from its robots' (combined as the fields say).
    pub fn from_robots(robots: Vec<RobotVerdict>) -> Self {
        let any = |s| robots.iter().any(|r| r.solvable == s);
        let solvable = if robots.is_empty() {
            Solvability::Unknown
        } else if any(Solvability::No) {
            Solvability::No
        } else if robots.iter().all(|r| r.solvable == Solvability::Yes) {
            Solvability::Yes
        } else {
            Solvability::Unknown
        };
        let shortest_path_m = if solvable == Solvability::Yes {
            robots.iter().map(|r| r.shortest_path_m).sum()
        } else {
            None
        };
        OracleVerdict {
            solvable,
            shortest_path_m,
            robots,
        }
    }
}

/// The oracle's verdict on every robot of `map`, each with the body of
/// `robot` and counted at its goal within `goal_radius_m` (m) of it (the
/// classic brain's 0.05 m), and on the map as a whole.
///
/// Never panics; input that makes no sense (a non-finite number, a
/// negative goal radius, a body that is not a convex polygon) gives
/// Unknown, which is never wrong.
pub fn evaluate(map: &Map, robot: &RobotDescription, goal_radius_m: f64) -> OracleVerdict {
    let robots = map
        .placements()
        .iter()
        .map(|placement| evaluate_robot(&map.obstacles, placement, robot, goal_radius_m))
        .collect();
    OracleVerdict::from_robots(robots)
}

/// As [`evaluate`], each robot of `map` with its own body: `robots[i]`
/// for the `i`-th of [`Map::placements`] (as [`Map::descriptions`] gives
/// them). A placement without a body in `robots` is Unknown.
pub fn evaluate_each(map: &Map, robots: &[RobotDescription], goal_radius_m: f64) -> OracleVerdict {
    let verdicts = map
        .placements()
        .iter()
        .enumerate()
        .map(|(i, placement)| match robots.get(i) {
            Some(robot) => evaluate_robot(&map.obstacles, placement, robot, goal_radius_m),
            None => RobotVerdict::unknown(),
        })
        .collect();
    OracleVerdict::from_robots(verdicts)
}

/// The oracle's verdict on one robot of body `robot` placed as
/// `placement` among `obstacles` (any other robots of its map left out),
/// its goal counted reached within `goal_radius_m` (m). Input that makes
/// no sense gives Unknown, as in [`evaluate`].
pub fn evaluate_robot(
    obstacles: &[Obstacle],
    placement: &RobotPlacement,
    robot: &RobotDescription,
    goal_radius_m: f64,
) -> RobotVerdict {
    let start = [placement.start[0], placement.start[1]];
    let finite = |p: &[f64]| p.iter().all(|c| c.is_finite());
    let usable = goal_radius_m.is_finite()
        && goal_radius_m >= 0.0
        && finite(&placement.start)
        && finite(&placement.goal)
        && crate::geometry::is_convex(&robot.body)
        && obstacles.iter().all(|o| extent(o).is_finite());
    if !usable {
        return RobotVerdict::unknown();
    }
    let body = Body {
        outline: &robot.body,
        circumscribed_m: inflate::circumscribed_radius(&robot.body),
        inscribed_m: inflate::inscribed_radius(&robot.body),
    };
    let map_extent = obstacles
        .iter()
        .map(extent)
        .chain(start.iter().chain(&placement.goal).map(|c| c.abs()))
        .fold(0.0, f64::max);
    let problem = Problem {
        obstacles,
        start: placement.start,
        goal: GoalDisc {
            center: placement.goal,
            radius_m: goal_radius_m,
        },
        precision: Precision::for_extent(map_extent + body.circumscribed_m + goal_radius_m),
        body,
    };
    problem.evaluate()
}

/// How far the obstacle reaches from the origin along either axis (m);
/// NaN when one of its numbers is not finite.
fn extent(obstacle: &Obstacle) -> f64 {
    let finite = |numbers: &[f64]| numbers.iter().all(|x| x.is_finite());
    let reach = |p: &[f64; 2]| p[0].abs().max(p[1].abs());
    let (usable, reach) = match obstacle {
        Obstacle::Circle { center, radius } => (
            finite(center) && radius.is_finite(),
            reach(center) + radius.abs(),
        ),
        Obstacle::Rectangle {
            center,
            size,
            theta,
        } => (
            finite(center) && finite(size) && theta.is_finite(),
            reach(center) + size[0].hypot(size[1]),
        ),
        Obstacle::Polygon { points } => (
            points.iter().all(|p| finite(p)),
            points.iter().map(reach).fold(0.0, f64::max),
        ),
    };
    if usable {
        reach
    } else {
        f64::NAN
    }
}
