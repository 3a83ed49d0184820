//! Animated GIFs of runs: every robot moving along its path, with its IR
//! rays and the heading of the controller that drives it, at real time
//! (or faster, or slower).
//!
//! The static part of the picture (grid, obstacles, goals, starts, legend)
//! is drawn once; each robot's path is drawn onto a layer step by step as
//! the frames advance; each frame copies that layer and adds the robots
//! and the caption. Frames are drawn on a fixed palette (the plot's
//! colours and their blends with white and grey): a table lookup per
//! pixel, no colour quantisation. Each frame is stored as the rectangle
//! that changed since the one before (see `writer`).

mod caption;
mod movie;
mod palette;
mod schedule;
#[cfg(test)]
mod tests;
mod writer;

use movie::Movie;

use super::PlotError;
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::sim::RunResult;

/// How a run becomes an animation.
#[derive(Debug, Clone, PartialEq)]
pub struct GifOptions {
    /// Playback speed: 1 plays the run in real time, 2 twice as fast.
    pub speed: f64,
    /// The image's longer side at most (px), at least 200.
    pub max_side_px: u32,
    /// Frames per second of playback to aim for, at most 25: each frame
    /// advances a whole number of steps, as close to this as that allows.
    pub fps: f64,
    /// At most this many frames (at least 2): a longer run advances more
    /// steps per frame, keeping the playback time.
    pub max_frames: usize,
}

impl Default for GifOptions {
    /// Real time, 640 px, 10 frames per second, at most 600 frames.
    fn default() -> Self {
        GifOptions {
            speed: 1.0,
            max_side_px: 640,
            fps: 10.0,
            max_frames: 600,
        }
    }
}

impl GifOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`PlotError::Options`] naming the bad option.
    pub fn check(&self) -> Result<(), PlotError> {
        let bad = |what: String| Err(PlotError::Options(what));
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad(format!(
                "the playback speed must be a positive number, not {}",
                self.speed
            ));
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 25.0) {
            return bad(format!(
                "the frame rate must be above 0 and at most 25 per second, not {}",
                self.fps
            ));
        }
        if !(200..=4096).contains(&self.max_side_px) {
            return bad(format!(
                "the image size must be 200 to 4096 px, not {}",
                self.max_side_px
            ));
        }
        if self.max_frames < 2 {
            return bad(format!(
                "an animation needs at least 2 frames, not {}",
                self.max_frames
            ));
        }
        Ok(())
    }
}

/// Renders `result` (a run of `robot` on `map`) as an animated GIF that
/// loops forever.
///
/// Each frame shows the obstacles, the goals, every robot's outline where
/// it is (filled with a tint of its supervisor state's colour; once it
/// has finished, of its outcome's colour), its nine IR rays as long as
/// sensed (red and solid where they hit, faint where they see nothing),
/// an arrow along the heading of the controller that drives it (a
/// robot-frame vector drawn at the true pose: where the robot steers), its
/// path so far coloured by supervisor state, and a caption with the
/// simulated time and the states. Playback is `options.speed` times real
/// time: see [`GifOptions`]. The same inputs give the same bytes.
///
/// # Errors
/// [`PlotError::Options`] for bad options, else as
/// [`render_run_png`](super::render_run_png).
pub fn render_run_gif(
    map: &Map,
    robot: &RobotDescription,
    result: &RunResult,
    options: &GifOptions,
) -> Result<Vec<u8>, PlotError> {
    render_robots_gif(map, std::slice::from_ref(robot), result, options)
}

/// [`render_run_gif`] for a run of different robots: `robots` holds each
/// robot's description in map order (a single one stands for every
/// robot), and each is drawn with its own body, rays and sonar beams.
///
/// # Errors
/// As [`render_run_gif`]; [`PlotError::Options`] when `robots` is empty.
pub fn render_robots_gif(
    map: &Map,
    robots: &[RobotDescription],
    result: &RunResult,
    options: &GifOptions,
) -> Result<Vec<u8>, PlotError> {
    render_robots_gif_with_shortest(map, robots, result, options, &[])
}

/// [`render_robots_gif`] with each robot's shortest path to its goal as
/// the evaluation oracle found it (world frame, m, a polyline's corners),
/// drawn dashed under the robots, with a legend item `shortest path`. An
/// empty slice (or only empty paths) gives the GIF [`render_robots_gif`]
/// gives, byte for byte.
///
/// # Errors
/// As [`render_robots_gif`].
pub fn render_robots_gif_with_shortest(
    map: &Map,
    robots: &[RobotDescription],
    result: &RunResult,
    options: &GifOptions,
    shortest: &[Vec<[f64; 2]>],
) -> Result<Vec<u8>, PlotError> {
    options.check()?;
    let movie = Movie::new(map, robots, result, options, shortest)?;
    movie.encode()
}
