//! The PNG (or SVG) plot of a run: its layout, the snapshot moment and
//! the order the layers are drawn in.

mod axes;
mod layers;
mod legend;
#[cfg(test)]
pub(crate) mod tests;

use super::annotations::legend_entries;
use super::scene::{at_time, drawn_paths, finite_pose, obstacle_bounds, Body, Proj};
use super::style::{with_alpha, AXIS_TEXT, FRAME, SHORTEST as SHORTEST_RGB, WHITE};
use super::tracks::{core_bounds, tracks, Robots, Track, GOAL_RADIUS_M};
use super::view::{Bounds, View};
use super::{goals_of, states_of, PlotError};
use crate::draw::canvas::{ascii, poly_path, stroke, text_width, truncate, Canvas, Rgba, CELL_PX};
use crate::draw::ImageFormat;
use crate::hal::RobotDescription;
use crate::map::Map;
use crate::sim::{RunResult, Sample};

const ESTIMATE: Rgba = [20, 20, 20, 210];
const ESTIMATE_DASH: [f32; 2] = [3.0, 5.0];
const ESTIMATE_WIDTH: f32 = 1.1;
const PATH_WIDTH: f32 = 3.0;
/// The oracle's shortest path, when the plot is given one.
const SHORTEST: Rgba = with_alpha(SHORTEST_RGB, 230);
const SHORTEST_DASH: [f32; 2] = [9.0, 5.0];
const SHORTEST_WIDTH: f32 = 2.0;
/// The robot where the snapshot caught it, when that is not its end.
const SNAPSHOT_FILL: Rgba = [255, 255, 255, 170];

/// Space left of the plot area, for the y labels (px).
const MARGIN_LEFT: u32 = 84;
/// Space below the plot area, for the x labels (px).
const MARGIN_BOTTOM: u32 = 40;
/// Gap between the plot area and the legend panel (px).
const GAP: u32 = 16;
/// The legend panel's width (px).
const PANEL_W: u32 = 316;
/// Space right of the panel and around the title (px).
const EDGE: u32 = 16;
/// Height of a title line (px).
const TITLE_LINE: u32 = 24;
/// Em size of the title (px), as a chart's.
const TITLE_SIZE: f32 = 18.0;
/// Height of a legend row (px).
const ROW: f32 = 26.0;
/// Text scale of titles, labels and the legend.
const TEXT: u32 = 2;
/// The height of text at [`TEXT`] scale (px).
const TEXT_H: f32 = CELL_PX * TEXT as f32;
/// The snapshot gets a zoomed view when that magnifies at least this much.
const MIN_ZOOM: f64 = 1.6;
/// At most this many of the brains' annotations get a legend row.
const LEGEND_ANNOTATIONS: usize = 8;
/// At most this many robots get their starts and goals labelled.
const LABEL_ROBOTS: usize = 8;

/// Renders `result` (a run of `robot` on `map`) as a PNG image, with the
/// invisibles at the end of the run: [`render_run_png_at`] with no time.
///
/// # Errors
/// As [`render_run_png_at`].
pub fn render_run_png(
    map: &Map,
    robot: &RobotDescription,
    result: &RunResult,
) -> Result<Vec<u8>, PlotError> {
    render_run_png_at(map, robot, result, None)
}

/// Renders `result` (a run of `robot` on `map`) as a PNG image, showing
/// what the robots sensed and meant at `snapshot` seconds (the last
/// sample at or before it; the end of the run when `None` or beyond it).
///
/// The plot shows the obstacles (grey), each robot's goal (a green disc of
/// the supervisor's goal radius inside a ring, labelled), each robot's
/// true path coloured by the supervisor state that drove each step, the
/// odometry estimate as a thin dashed line, each robot's outline at the
/// start (hollow) and at the end (filled in its outcome's colour), a grid
/// every 0.2 m with labelled metre lines, and a legend with a scale bar.
/// The title names the map, the outcome, the steps, the simulated time and
/// the path length.
///
/// At the snapshot, for every robot: its outline there (when that is not
/// its end), its nine IR rays as long as sensed (red and solid with a dot
/// where they hit, faint where they see nothing), arrows along the
/// go-to-goal and avoid-obstacles headings (directions only: the arrows
/// all have the same length; the active controller's is thicker), and in
/// the follow-wall states the follow-wall heading, the wall as estimated
/// (through its two points), the dashed stand-off line where the robot's
/// centre should run
/// ([`FollowWall::default`](crate::controllers::FollowWall::default)'s
/// 0.15 m from the wall), and
/// the perpendicular to the wall (its length in the legend). Headings are
/// robot-frame vectors drawn at the true pose: where the robot steers.
/// When the plot's scale leaves the robot small, a zoomed view of the
/// snapshot sits below the legend (its extent dashed on the plot).
///
/// Non-finite poses are skipped (the path breaks there); a run without
/// samples shows the map, the start and the goal.
///
/// # Errors
/// [`PlotError::Options`] for a negative or non-finite `snapshot`;
/// [`PlotError::NothingToPlot`] when the start, the goal and every pose
/// are non-finite, [`PlotError::Extent`] when the coordinates are too large
/// to map to pixels, [`PlotError::Image`] or [`PlotError::Encode`] when the
/// image cannot be made.
pub fn render_run_png_at(
    map: &Map,
    robot: &RobotDescription,
    result: &RunResult,
    snapshot: Option<f64>,
) -> Result<Vec<u8>, PlotError> {
    render_run_image(map, robot, result, snapshot, ImageFormat::Png)
}

/// Renders `result` (a run of `robot` on `map`) as [`render_run_png_at`]
/// does, as a PNG image or as an SVG document (vector shapes, labels as
/// `<text>`): the same picture either way.
///
/// # Errors
/// As [`render_run_png_at`].
pub fn render_run_image(
    map: &Map,
    robot: &RobotDescription,
    result: &RunResult,
    snapshot: Option<f64>,
    format: ImageFormat,
) -> Result<Vec<u8>, PlotError> {
    render_robots_image(map, std::slice::from_ref(robot), result, snapshot, format)
}

/// [`render_run_image`] for a run of different robots: `robots` holds
/// each robot's description in map order (a single one stands for every
/// robot), and each is drawn with its own body, rays and sonar beams.
///
/// # Errors
/// As [`render_run_png_at`]; [`PlotError::Options`] when `robots` is empty.
pub fn render_robots_image(
    map: &Map,
    robots: &[RobotDescription],
    result: &RunResult,
    snapshot: Option<f64>,
    format: ImageFormat,
) -> Result<Vec<u8>, PlotError> {
    render_robots_image_with_shortest(map, robots, result, snapshot, format, &[])
}

/// [`render_robots_image`] with each robot's shortest path to its goal as
/// the evaluation oracle found it (world frame, m, the corners of a
/// polyline; `sobot::oracle::RobotVerdict::path`), drawn dashed under the
/// paths driven, with a legend row `shortest path (oracle)`. An empty
/// slice (or only empty paths) draws the plot [`render_robots_image`]
/// draws, byte for byte. The paths are drawn, never framed: the view is
/// the one the run alone gives.
///
/// # Errors
/// As [`render_robots_image`].
pub fn render_robots_image_with_shortest(
    map: &Map,
    robots: &[RobotDescription],
    result: &RunResult,
    snapshot: Option<f64>,
    format: ImageFormat,
    shortest: &[Vec<[f64; 2]>],
) -> Result<Vec<u8>, PlotError> {
    if let Some(t) = snapshot {
        check_snapshot_time(t)?;
    }
    let plot = Plot::new(map, robots, result, snapshot, shortest)?;
    Ok(plot.draw(format)?.encode()?)
}

/// Checks a snapshot time: finite and not negative.
///
/// # Errors
/// [`PlotError::Options`] saying what is wrong.
pub fn check_snapshot_time(t_s: f64) -> Result<(), PlotError> {
    if t_s.is_finite() && t_s >= 0.0 {
        Ok(())
    } else {
        Err(PlotError::Options(format!(
            "the snapshot time must be a non-negative number of seconds, not {t_s}"
        )))
    }
}

/// What the snapshot shows: the time, and each robot's sample then.
struct Snapshot<'a> {
    t_s: f64,
    samples: Vec<(&'a Sample, bool)>,
}

impl<'a> Snapshot<'a> {
    /// Each robot's last sample at or before `t_s` (its last one when
    /// `None`), with whether it is that robot's last.
    fn of(tracks: &[Track<'a>], t_s: Option<f64>) -> Option<Snapshot<'a>> {
        let samples: Vec<(&Sample, bool)> = tracks
            .iter()
            .filter_map(|t| {
                let s = match t_s {
                    Some(t_s) => at_time(&t.samples, t_s)?,
                    None => *t.samples.last()?,
                };
                let last = t.samples.last().is_some_and(|l| core::ptr::eq(*l, s));
                Some((s, last))
            })
            .collect();
        if samples.is_empty() {
            return None;
        }
        // The moment shown: the latest of the samples picked.
        let t_s = samples
            .iter()
            .map(|(s, _)| s.t_s)
            .fold(f64::NEG_INFINITY, f64::max);
        Some(Snapshot { t_s, samples })
    }
}

/// Everything decided before drawing: the view, the layout and the robot's shape.
struct Plot<'a> {
    map: &'a Map,
    robots: Robots<'a>,
    result: &'a RunResult,
    proj: Proj,
    width: u32,
    height: u32,
    title: Vec<String>,
    goal_radius_m: f64,
    body: Body,
    goals: Vec<[f64; 2]>,
    tracks: Vec<Track<'a>>,
    snapshot: Option<Snapshot<'a>>,
    /// The zoomed view of the snapshot, below the legend.
    inset: Option<Proj>,
    /// The oracle's shortest paths, when given (none empty).
    shortest: Vec<&'a [[f64; 2]]>,
}

impl<'a> Plot<'a> {
    fn new(
        map: &'a Map,
        robots: &'a [RobotDescription],
        result: &'a RunResult,
        snapshot: Option<f64>,
        shortest: &'a [Vec<[f64; 2]>],
    ) -> Result<Plot<'a>, PlotError> {
        let robots = Robots::new(robots)?;
        let shortest = drawn_paths(shortest);
        let goal_radius_m = GOAL_RADIUS_M;
        // The first robot's body sizes the labels, arrows and legend icon.
        let body = robots.body(0).clone();
        let goals = goals_of(map, result);
        let tracks = tracks(map, result, goals.len());

        let mut core = core_bounds(&tracks, &goals, body.radius_m, goal_radius_m);
        if !core.is_finite() {
            return Err(PlotError::NothingToPlot);
        }
        let snapshot = Snapshot::of(&tracks, snapshot);
        // The rays and arrows at the snapshot stay in view.
        let reach = robots.reach();
        for (s, _) in snapshot.iter().flat_map(|s| &s.samples) {
            core.add_disc(s.pose.x, s.pose.y, reach);
        }
        let mut context: Vec<Bounds> = map.obstacles.iter().map(obstacle_bounds).collect();
        let mut estimated = Bounds::EMPTY;
        for e in result.samples.iter().filter_map(|s| s.estimated) {
            estimated.add(e.x, e.y);
        }
        context.push(estimated);
        let view = View::frame(&core, &context).ok_or(PlotError::Extent)?;

        let width = MARGIN_LEFT + view.w_px + GAP + PANEL_W + EDGE;
        let title = title_lines(
            map,
            result,
            ((width - 2 * EDGE) as f32 / (CELL_PX * TEXT as f32)) as usize,
        );
        let top = EDGE + title.len() as u32 * TITLE_LINE;
        let legend_h = legend_height(result, snapshot.as_ref(), !shortest.is_empty());
        let mut height = (top + view.h_px + MARGIN_BOTTOM).max(top + legend_h as u32 + EDGE);
        let inset_top = top + legend_h as u32 + GAP;
        let inset_left = MARGIN_LEFT + view.w_px + GAP;
        let inset = snapshot
            .as_ref()
            .and_then(|snap| inset_view(snap, reach))
            // Only when it shows more than the plot does.
            .filter(|v| v.ppm >= MIN_ZOOM * view.ppm)
            .map(|v| Proj {
                origin: (
                    (inset_left + (PANEL_W - v.w_px) / 2) as f64,
                    (inset_top + (PANEL_W - v.h_px) / 2) as f64,
                ),
                view: v,
            });
        if inset.is_some() {
            height = height.max(inset_top + PANEL_W + EDGE);
        }
        Ok(Plot {
            map,
            robots,
            result,
            proj: Proj {
                view,
                origin: (MARGIN_LEFT as f64, top as f64),
            },
            width,
            height,
            title,
            goal_radius_m,
            body,
            goals,
            tracks,
            snapshot,
            inset,
            shortest,
        })
    }

    /// A world point in image pixels.
    fn px(&self, p: [f64; 2]) -> (f32, f32) {
        self.proj.px(p)
    }

    /// The plot area in image pixels: left, top, right, bottom.
    fn area(&self) -> (f32, f32, f32, f32) {
        self.proj.area()
    }

    fn draw(&self, format: ImageFormat) -> Result<Canvas, PlotError> {
        let mut c =
            Canvas::for_format(self.width, self.height, WHITE, format).ok_or(PlotError::Image {
                width: self.width,
                height: self.height,
            })?;
        let (l, t, r, b) = self.area();
        c.set_clip_rect(l, t, r - l, b - t);
        self.draw_grid(&mut c);
        self.draw_world(&mut c, &self.proj);
        if let Some(inset) = &self.inset {
            // Where the zoom is.
            let w = inset.view.world;
            let (x0, y0) = self.px([w.x0, w.y1]);
            let (x1, y1) = self.px([w.x1, w.y0]);
            if let Some(p) = poly_path(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)], true) {
                c.stroke(&p, FRAME, &stroke(1.0, Some([4.0, 3.0])), true);
            }
        }
        self.draw_labels(&mut c);
        if self.tracks.iter().all(|t| t.end.is_none()) {
            let note = "no trajectory recorded";
            let x = 0.5 * (l + r - text_width(note, TEXT));
            c.text_boxed(
                (x, b - TEXT_H - 12.0),
                note,
                TEXT,
                AXIS_TEXT,
                [255, 255, 255, 220],
                4.0,
            );
        }
        // The frame last, over anything that touches the plot's edge.
        frame_rect(&mut c, (l, t, r, b));
        self.draw_title(&mut c);
        self.draw_legend(&mut c);
        if let Some(inset) = &self.inset {
            self.draw_inset(&mut c, inset);
        }
        Ok(c)
    }
}

/// The frame around a plot area (left, top, right, bottom, px).
fn frame_rect(c: &mut Canvas, (l, t, r, b): (f32, f32, f32, f32)) {
    for (x0, y0, x1, y1) in [
        (l, t, r, t),
        (l, b - 1.0, r, b - 1.0),
        (l, t, l, b),
        (r - 1.0, t, r - 1.0, b),
    ] {
        c.hairline(x0, y0, x1, y1, FRAME, false);
    }
}

/// The view of the zoom on the snapshot: the robots' reach at the
/// snapshot, or only the first robot's when they are spread wide.
fn inset_view(snap: &Snapshot, reach: f64) -> Option<View> {
    let around = |samples: &mut dyn Iterator<Item = &Sample>| {
        let mut b = Bounds::EMPTY;
        for s in samples {
            b.add_disc(s.pose.x, s.pose.y, reach + 0.02);
        }
        b
    };
    let mut core = around(&mut snap.samples.iter().map(|x| x.0));
    if core.width().max(core.height()) > 1.5 {
        core = around(
            &mut snap
                .samples
                .iter()
                .map(|x| x.0)
                .filter(|s| finite_pose(&s.pose))
                .take(1),
        );
    }
    View::frame_sized(&core, &[], PANEL_W as f64)
}

/// The legend panel's height (px): ten rows, the snapshot's nine, the
/// scale bar and padding.
/// The legend's height (px): a row per state, five for the path, the
/// robot, the goal and the obstacles, the snapshot's heading, two for the
/// rays, one per annotation label, and the scale bar.
fn legend_height(result: &RunResult, snapshot: Option<&Snapshot>, shortest: bool) -> f32 {
    let annotations = snapshot.map_or(0, |s| {
        legend_entries(s.samples.iter().flat_map(|(s, _)| &s.annotations))
            .len()
            .min(LEGEND_ANNOTATIONS)
    });
    let rows = states_of(result).len() + 5 + 1 + 2 + annotations + shortest as usize;
    12.0 + rows as f32 * ROW + 26.0 + 12.0
}

/// The title, on one line when it fits in `max_chars`, else the map's name
/// and the run's numbers on two (each cut to fit); then, for a run that
/// ended `unreachable` with a reason, why (wrapped at spaces onto at most
/// two lines, the second cut to fit).
fn title_lines(map: &Map, result: &RunResult, max_chars: usize) -> Vec<String> {
    let mut lines = name_and_numbers(map, result, max_chars);
    if let Some(why) = result.unreachable_reason() {
        let text = format!("why: {}", ascii(why));
        let mut first = String::new();
        let mut rest = text.as_str();
        for (at, _) in text.match_indices(' ') {
            if at > max_chars {
                break;
            }
            first = text[..at].to_string();
            rest = text[at + 1..].trim_start();
        }
        if text.chars().count() <= max_chars || first.is_empty() {
            lines.push(truncate(&text, max_chars));
        } else {
            lines.push(first);
            lines.push(truncate(rest, max_chars));
        }
    }
    lines
}

/// The title's map name and run numbers, on one line or two.
fn name_and_numbers(map: &Map, result: &RunResult, max_chars: usize) -> Vec<String> {
    let name = if result.map_name.is_empty() {
        map.display_name()
    } else {
        result.map_name.as_str()
    };
    let name = ascii(name);
    let steps = if result.steps == 1 { "step" } else { "steps" };
    let numbers = format!(
        "{} after {} {steps}, {:.2} s, path {:.3} m",
        result.outcome, result.steps, result.sim_time_s, result.path_length_m
    );
    let one = format!("{name} - {numbers}");
    if one.chars().count() <= max_chars {
        vec![one]
    } else {
        vec![truncate(&name, max_chars), truncate(&numbers, max_chars)]
    }
}
