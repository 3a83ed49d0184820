//! Pictures of runs: a PNG plot of a run with what the robot sensed and
//! meant at one moment, an animated GIF of the whole run, and summary
//! charts of a batch.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use sobot::{hal::RobotDescription, map::Map, plot, sim};
//! let map = Map::load("maps/maze.toml")?;
//! let robot = RobotDescription::khepera_iii();
//! let result = sim::run(&map, &robot, sim::RunOptions::default())?;
//! std::fs::write("maze.png", plot::render_run_png(&map, &robot, &result)?)?;
//! // What the robot sensed and meant 3 s into the run:
//! std::fs::write("maze_3s.png", plot::render_run_png_at(&map, &robot, &result, Some(3.0))?)?;
//! std::fs::write("maze.gif", plot::render_run_gif(&map, &robot, &result, &plot::GifOptions::default())?)?;
//! # Ok(())
//! # }
//! ```
//!
//! The PNG shows the map, every robot's true path coloured by supervisor
//! state, its odometry estimate, and each robot at the start and at the
//! end, with a metre grid, a legend and a scale bar; and, at a chosen
//! moment (the end by default), the "invisibles": the IR rays as sensed,
//! the go-to-goal and avoid-obstacles headings, and when following a
//! wall, the wall as estimated and the stand-off line.
//!
//! Every picture is a pure function of its inputs: the same map, robot and
//! run give the same bytes. The view frames the true paths, the starts and
//! the goals, plus whatever obstacles (and odometry estimate) lie within a
//! few metres of them (the size of their bounding box, clamped to
//! 1.5-3 m); anything farther is clipped away, so a far-off obstacle
//! cannot shrink the path to a dot. Metres are square and +y is
//! up. The PNG's plot area is 800 px along its longer side, with the
//! legend panel to its right.

mod annotations;
mod batch;
mod gif;
mod png;
mod scene;
mod sonar;
mod style;
mod tracks;
mod view;

pub use crate::draw::{ImageFormat, UnknownFormat};
pub use batch::{render_batch_plots, render_batch_run_png};
pub use gif::{render_robots_gif, render_robots_gif_with_shortest, render_run_gif, GifOptions};
pub use png::{
    check_snapshot_time, render_robots_image, render_robots_image_with_shortest, render_run_image,
    render_run_png, render_run_png_at,
};

use crate::brain::StateInfo;
use crate::map::Map;
use crate::sim::RunResult;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The start, the goal and every pose of the path are non-finite:
    /// there is nothing to frame.
    #[error("nothing to plot: the start, the goal and the path have no finite coordinates")]
    NothingToPlot,
    /// The coordinates are finite but so large that metres cannot be
    /// mapped to pixels.
    #[error("the plot's extent is too large to draw")]
    Extent,
    /// The image could not be allocated.
    #[error("cannot allocate a {width}x{height} image")]
    Image {
        /// Width (px).
        width: u32,
        /// Height (px).
        height: u32,
    },
    /// PNG encoding failed.
    #[error("image encoding failed: {0}")]
    Encode(#[from] image::ImageError),
    /// GIF encoding failed.
    #[error("GIF encoding failed: {0}")]
    Gif(#[from] ::gif::EncodingError),
    /// An option makes no sense (a negative snapshot time, a zero speed...).
    #[error("{0}")]
    Options(String),
}

/// Every state the robots' brains have, each once, in legend order (the
/// first robot's states first).
pub(crate) fn states_of(result: &RunResult) -> Vec<StateInfo> {
    let mut out: Vec<StateInfo> = Vec::new();
    for s in result.robots.iter().flat_map(|r| r.states) {
        if !out.iter().any(|o| o.name == s.name) {
            out.push(*s);
        }
    }
    out
}

/// The colour of the robot at the end of a run that ended with `outcome`:
/// the outcome's colour in every picture ([`crate::chart::palette`]).
pub use crate::chart::palette::outcome_color;

/// Each robot's goal (world frame, m), in map order: the run's own list
/// when it has one (`RunResult::goals`), else the map's goals (its
/// `[[robots]]`, or its one goal).
pub fn goals_of(map: &Map, result: &RunResult) -> Vec<[f64; 2]> {
    if result.goals.is_empty() {
        map.placements().iter().map(|p| p.goal).collect()
    } else {
        result.goals.clone()
    }
}
