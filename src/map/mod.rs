//! The map format: TOML files that say where the robot starts, where its
//! goal is, and what obstacles stand in the way.
//!
//! ```toml
//! name = "corridor"          # optional
//! start = [0.0, 0.0, 0.0]    # optional: x, y (m), theta (rad); default the origin
//! goal = [1.5, 0.0]          # x, y (m)
//!
//! [[obstacles]]
//! shape = "rectangle"        # centre, size = [width, height], optional theta
//! center = [0.8, 0.2]
//! size = [0.1, 0.6]
//! theta = 0.0
//!
//! [[obstacles]]
//! shape = "circle"
//! center = [1.0, -0.4]
//! radius = 0.1
//!
//! [[obstacles]]
//! shape = "polygon"          # convex, world frame, either winding
//! points = [[2.0, 0.5], [2.2, 0.5], [2.1, 0.7]]
//! ```
//!
//! Unknown fields are errors, so a misspelt `raduis` does not silently
//! fall back to a default. Loading and saving round-trips exactly: every
//! float is written in its shortest form that parses back to the same bits.

use crate::geometry::is_convex;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A map: start pose, goal and obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map {
    /// A name for reports and plots; defaults to the file stem when loaded from a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The robot's start pose `[x, y, theta]` (m, m, rad).
    #[serde(default)]
    pub start: [f64; 3],
    /// The goal `[x, y]` (m).
    pub goal: [f64; 2],
    /// The obstacles, in file order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Obstacle>,
}

/// A fixed obstacle, world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub enum Obstacle {
    /// A rectangle of `size = [width, height]` (width along its own x
    /// axis) centred on `center`, rotated by `theta` (rad).
    Rectangle {
        /// Centre `[x, y]` (m).
        center: [f64; 2],
        /// `[width, height]` (m).
        size: [f64; 2],
        /// Rotation (rad).
        #[serde(default)]
        theta: f64,
    },
    /// A disc.
    Circle {
        /// Centre `[x, y]` (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A convex polygon, corners in the world frame (m), either winding.
    Polygon {
        /// The corners `[[x, y], ...]`.
        points: Vec<[f64; 2]>,
    },
}

impl Obstacle {
    /// The corners of the obstacle's outline, world frame; a circle is
    /// approximated by `circle_segments` corners.
    pub fn outline(&self, circle_segments: usize) -> Vec<[f64; 2]> {
        match self {
            Obstacle::Rectangle { center, size, theta } => {
                let (hw, hh) = (size[0] / 2.0, size[1] / 2.0);
                let (s, c) = theta.sin_cos();
                [[hw, hh], [-hw, hh], [-hw, -hh], [hw, -hh]]
                    .iter()
                    .map(|p| [center[0] + c * p[0] - s * p[1], center[1] + s * p[0] + c * p[1]])
                    .collect()
            }
            Obstacle::Circle { center, radius } => (0..circle_segments.max(3))
                .map(|k| {
                    let a = k as f64 * core::f64::consts::TAU / circle_segments.max(3) as f64;
                    [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
                })
                .collect(),
            Obstacle::Polygon { points } => points.clone(),
        }
    }

    /// What is wrong with the obstacle's numbers, if anything.
    fn problem(&self) -> Option<String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Obstacle::Rectangle { center, size, theta } => {
                if !finite(center) || !finite(size) || !theta.is_finite() {
                    Some("a rectangle's center, size and theta must be finite numbers".into())
                } else if size[0] <= 0.0 || size[1] <= 0.0 {
                    Some(format!("a rectangle's size must be positive, not [{}, {}]", size[0], size[1]))
                } else {
                    None
                }
            }
            Obstacle::Circle { center, radius } => {
                if !finite(center) || !radius.is_finite() {
                    Some("a circle's center and radius must be finite numbers".into())
                } else if *radius <= 0.0 {
                    Some(format!("a circle's radius must be positive, not {radius}"))
                } else {
                    None
                }
            }
            Obstacle::Polygon { points } => {
                if points.len() < 3 {
                    Some(format!("a polygon needs at least 3 points, not {}", points.len()))
                } else if !points.iter().all(|p| finite(p)) {
                    Some("a polygon's points must be finite numbers".into())
                } else if !is_convex(points) {
                    Some("the polygon is not convex (or has repeated or collinear-only points); split it into convex polygons".into())
                } else {
                    None
                }
            }
        }
    }
}

/// Why a map could not be loaded or saved.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The text is not a valid map (TOML syntax, unknown or missing fields, wrong types).
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or `<text>` for a string).
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The map parses but its numbers make no sense.
    #[error("{path}: {what}: {message}")]
    Invalid {
        /// The file (or `<text>` for a string).
        path: PathBuf,
        /// Which part: `goal`, `start`, `obstacle 3` (0-based, in file order)...
        what: String,
        /// What is wrong.
        message: String,
    },
}

impl Map {
    /// Reads and validates a map file. A map without a `name` takes the file stem.
    ///
    /// # Errors
    /// [`MapError`], naming the file and the line, column or obstacle.
    pub fn load(path: impl AsRef<Path>) -> Result<Map, MapError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut map = Map::parse(&text, path)?;
        if map.name.is_none() {
            map.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        Ok(map)
    }

    /// Parses and validates map text; `path` is only used in messages.
    ///
    /// # Errors
    /// [`MapError::Syntax`] or [`MapError::Invalid`].
    pub fn parse(text: &str, path: &Path) -> Result<Map, MapError> {
        let map: Map = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| line_column(text, s.start))
                .unwrap_or((1, 1));
            MapError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        map.validate(path)?;
        Ok(map)
    }

    /// Checks the numbers: finite start and goal, positive sizes, convex polygons.
    ///
    /// # Errors
    /// [`MapError::Invalid`] for the first problem found.
    pub fn validate(&self, path: &Path) -> Result<(), MapError> {
        let invalid = |what: String, message: String| MapError::Invalid {
            path: path.to_path_buf(),
            what,
            message,
        };
        if !self.start.iter().all(|x| x.is_finite()) {
            return Err(invalid("start".into(), "must be three finite numbers [x, y, theta]".into()));
        }
        if !self.goal.iter().all(|x| x.is_finite()) {
            return Err(invalid("goal".into(), "must be two finite numbers [x, y]".into()));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if let Some(message) = o.problem() {
                return Err(invalid(format!("obstacle {i}"), message));
            }
        }
        Ok(())
    }

    /// The map as TOML text that [`Map::parse`] reads back to an equal map.
    pub fn to_toml(&self) -> String {
        // Serialising plain data (finite or not, floats, strings, arrays) cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// Writes the map to `path` (through a temporary file, so a reader
    /// never sees half a map).
    ///
    /// # Errors
    /// [`MapError::Io`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), MapError> {
        let path = path.as_ref();
        crate::sim::write_atomically(path, self.to_toml().as_bytes()).map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The map's name, or `"map"`.
    pub fn display_name(&self) -> &str {
        self.name.as_deref().unwrap_or("map")
    }
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"
name = "sample"
start = [0.1, -0.2, 0.3]
goal = [1.5, 0.0]

[[obstacles]]
shape = "rectangle"
center = [0.8, 0.2]
size = [0.1, 0.6]
theta = 0.1

[[obstacles]]
shape = "circle"
center = [1.0, -0.4]
radius = 0.1

[[obstacles]]
shape = "polygon"
points = [[2.0, 0.5], [2.2, 0.5], [2.1, 0.7]]
"#;

    fn parse(text: &str) -> Result<Map, MapError> {
        Map::parse(text, Path::new("m.toml"))
    }

    #[test]
    fn all_three_shapes_parse() {
        let m = parse(SAMPLE).unwrap();
        assert_eq!(m.obstacles.len(), 3);
        assert_eq!(m.obstacles[1], Obstacle::Circle { center: [1.0, -0.4], radius: 0.1 });
    }

    #[test]
    fn saving_and_loading_round_trips_exactly() {
        let mut m = parse(SAMPLE).unwrap();
        m.goal = [0.1 + 0.2, -1.0 / 3.0];
        m.obstacles.push(Obstacle::Rectangle { center: [1e-300, 123456789.123], size: [5e-324, 0.7], theta: -0.0 });
        let text = m.to_toml();
        let back: Map = toml::from_str(&text).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.to_toml(), text);
    }

    #[test]
    fn start_defaults_to_the_origin_and_theta_to_zero() {
        let m = parse("goal = [1.0, 2.0]\n[[obstacles]]\nshape = \"rectangle\"\ncenter = [0.0, 1.0]\nsize = [1.0, 1.0]\n").unwrap();
        assert_eq!(m.start, [0.0; 3]);
        assert!(matches!(m.obstacles[0], Obstacle::Rectangle { theta, .. } if theta == 0.0));
    }

    #[test]
    fn a_misspelt_field_is_an_error_with_its_line() {
        let err = parse("goal = [1.0, 2.0]\n[[obstacles]]\nshape = \"circle\"\ncenter = [0.0, 1.0]\nraduis = 1.0\n").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("m.toml:"), "{msg}");
        assert!(msg.contains("raduis"), "{msg}");
    }

    #[test]
    fn a_missing_goal_is_an_error() {
        let msg = parse("start = [0.0, 0.0, 0.0]\n").unwrap_err().to_string();
        assert!(msg.contains("goal"), "{msg}");
    }

    #[test]
    fn bad_numbers_name_the_obstacle() {
        let msg = parse("goal = [1.0, 2.0]\n[[obstacles]]\nshape = \"circle\"\ncenter = [0.0, 1.0]\nradius = 1.0\n[[obstacles]]\nshape = \"circle\"\ncenter = [0.0, 1.0]\nradius = -1.0\n")
            .unwrap_err()
            .to_string();
        assert_eq!(msg, "m.toml: obstacle 1: a circle's radius must be positive, not -1");
        let msg = parse("goal = [1.0, 2.0]\n[[obstacles]]\nshape = \"polygon\"\npoints = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]]\n")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("obstacle 0: the polygon is not convex"), "{msg}");
        let msg = parse("goal = [nan, 2.0]\n").unwrap_err().to_string();
        assert!(msg.contains("goal"), "{msg}");
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        match parse("goal = [1.0, 2.0]\nstart = [0.0, 0.0\n") {
            Err(MapError::Syntax { line, .. }) => assert_eq!(line, 2),
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }
}
