//! PNG plots of a run: the map, the robot's true path coloured by
//! supervisor state, its odometry estimate, and the robot at the start and
//! at the end, with a metre grid, a legend and a scale bar.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use sobot::{hal::RobotDescription, map::Map, sim};
//! let map = Map::load("maps/maze.toml")?;
//! let robot = RobotDescription::khepera_iii();
//! let result = sim::run(&map, &robot, sim::RunOptions::default())?;
//! std::fs::write("maze.png", sobot::plot::render_run_png(&map, &robot, &result)?)?;
//! # Ok(())
//! # }
//! ```
//!
//! The picture is a pure function of its inputs: the same map, robot and
//! run give the same bytes. The view frames the true path, the start and
//! the goal, plus whatever obstacles (and odometry estimate) lie within a
//! few metres of them (the size of their bounding box, clamped to
//! 1.5-3 m); anything farther is clipped away, so a far-off obstacle
//! cannot shrink the path to a dot. Metres are square and +y is
//! up. The plot area is 800 px along its longer side, with the legend
//! panel to its right.

mod canvas;
mod view;

use crate::geometry::Pose;
use crate::hal::RobotDescription;
use crate::map::{Map, Obstacle};
use crate::sim::{Outcome, RunResult};
use crate::supervisor::{State, SupervisorConfig};
use canvas::{
    ascii, circle_path, poly_path, rgb, stroke, text_width, truncate, Canvas, Rgba, CELL_PX,
};
use view::{bounds_of, clip_polygon, scale_bar, Bounds, Grid, Polylines, View};

/// Why a plot could not be made.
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
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] image::ImageError),
}

/// The colour of the path while the supervisor is in `state`.
pub fn state_color(state: State) -> [u8; 3] {
    match state {
        State::GoToGoal => [31, 119, 180],
        State::AvoidObstacles => [214, 39, 40],
        State::SlideLeft => [255, 127, 14],
        State::SlideRight => [148, 103, 189],
        State::AtGoal => [23, 190, 207],
    }
}

/// The colour of the robot at the end of a run that ended with `outcome`.
pub fn outcome_color(outcome: Outcome) -> [u8; 3] {
    match outcome {
        Outcome::Goal => [44, 160, 44],
        Outcome::Collision => [214, 39, 40],
        Outcome::Timeout => [230, 150, 0],
        Outcome::Fault => [200, 0, 160],
    }
}

fn with_alpha(c: [u8; 3], a: u8) -> Rgba {
    [c[0], c[1], c[2], a]
}

const WHITE: Rgba = rgb(255, 255, 255);
const INK: Rgba = rgb(30, 30, 30);
const AXIS_TEXT: Rgba = rgb(70, 70, 70);
const GRID_MINOR: Rgba = rgb(236, 236, 236);
const GRID_MAJOR: Rgba = rgb(200, 200, 200);
const FRAME: Rgba = rgb(110, 110, 110);
const OBSTACLE_FILL: Rgba = rgb(168, 168, 168);
const OBSTACLE_EDGE: Rgba = rgb(90, 90, 90);
const GOAL: [u8; 3] = [44, 160, 44];
const ESTIMATE: Rgba = [20, 20, 20, 210];
const ESTIMATE_DASH: [f32; 2] = [3.0, 5.0];
const ESTIMATE_WIDTH: f32 = 1.1;
const PATH_WIDTH: f32 = 3.0;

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
/// Height of a legend row (px).
const ROW: f32 = 26.0;
/// Text scale of titles, labels and the legend.
const TEXT: u32 = 2;
/// The height of text at [`TEXT`] scale (px).
const TEXT_H: f32 = CELL_PX * TEXT as f32;
/// How far beyond the plot area geometry is kept before the clip mask (px).
const CLIP_PAD_PX: f64 = 8.0;

/// Renders `result` (a run of `robot` on `map`) as a PNG image.
///
/// The plot shows the obstacles (grey), the goal (a green disc of the
/// supervisor's goal radius inside a ring, labelled), the true path
/// coloured by the supervisor state that drove each step, the odometry
/// estimate as a thin dashed line, the robot's outline at the start
/// (hollow) and at the end (filled in the outcome's colour), a grid every
/// 0.2 m with labelled metre lines, and a legend with a scale bar. The
/// title names the map, the outcome, the steps, the simulated time and the
/// path length.
///
/// Non-finite poses are skipped (the path breaks there); a run without
/// samples shows the map, the start and the goal.
///
/// # Errors
/// [`PlotError::NothingToPlot`] when the start, the goal and every pose
/// are non-finite, [`PlotError::Extent`] when the coordinates are too large
/// to map to pixels, [`PlotError::Image`] or [`PlotError::Encode`] when the
/// image cannot be made.
pub fn render_run_png(
    map: &Map,
    robot: &RobotDescription,
    result: &RunResult,
) -> Result<Vec<u8>, PlotError> {
    let plot = Plot::new(map, robot, result)?;
    let canvas = plot.draw()?;
    encode_png(&canvas)
}

/// The image's RGB pixels as PNG bytes. The background is opaque, so the
/// premultiplied pixels are the straight ones.
fn encode_png(canvas: &Canvas) -> Result<Vec<u8>, PlotError> {
    use image::ImageEncoder;
    let (w, h) = (canvas.pixmap.width(), canvas.pixmap.height());
    let rgb: Vec<u8> = canvas
        .pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        &rgb,
        w,
        h,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}

fn finite_pose(p: &Pose) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.theta.is_finite()
}

/// Everything decided before drawing: the view, the layout and the robot's shape.
struct Plot<'a> {
    map: &'a Map,
    result: &'a RunResult,
    view: View,
    /// The plot area's top-left corner in the image (px).
    origin: (f64, f64),
    width: u32,
    height: u32,
    title: Vec<String>,
    goal_radius_m: f64,
    /// The robot's outline (robot frame, m): its body, or a disc when the body is unusable.
    body: Vec<[f64; 2]>,
    /// The farthest body point from the centre (m).
    body_radius_m: f64,
    /// How far the body reaches forward (m), for the heading tick.
    body_front_m: f64,
    start: Option<Pose>,
    end: Option<Pose>,
}

impl<'a> Plot<'a> {
    fn new(
        map: &'a Map,
        robot: &RobotDescription,
        result: &'a RunResult,
    ) -> Result<Plot<'a>, PlotError> {
        let goal_radius_m = SupervisorConfig::for_robot(robot).goal_radius_m;
        let goal_radius_m = if goal_radius_m.is_finite() && goal_radius_m > 0.0 {
            goal_radius_m.min(1e3)
        } else {
            0.05
        };
        let (body, body_radius_m) = robot_outline(&robot.body);
        let body_front_m = body
            .iter()
            .map(|p| p[0])
            .fold(0.0, f64::max)
            .max(0.5 * body_radius_m);

        let [sx, sy, st] = map.start;
        let map_start = Pose::new(sx, sy, st);
        let first = result.samples.iter().map(|s| s.pose).find(finite_pose);
        let last = result
            .samples
            .iter()
            .rev()
            .map(|s| s.pose)
            .find(finite_pose);
        let start = first.or(finite_pose(&map_start).then_some(map_start));

        let mut core = Bounds::EMPTY;
        for p in result.samples.iter().map(|s| s.pose).chain([map_start]) {
            core.add_disc(p.x, p.y, body_radius_m);
        }
        core.add_disc(map.goal[0], map.goal[1], goal_radius_m);
        if !core.is_finite() {
            return Err(PlotError::NothingToPlot);
        }
        let mut context: Vec<Bounds> = map.obstacles.iter().map(obstacle_bounds).collect();
        let mut estimated = Bounds::EMPTY;
        for s in &result.samples {
            estimated.add(s.estimated.x, s.estimated.y);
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
        let height = (top + view.h_px + MARGIN_BOTTOM).max(top + legend_height() as u32 + EDGE);
        Ok(Plot {
            map,
            result,
            view,
            origin: (MARGIN_LEFT as f64, top as f64),
            width,
            height,
            title,
            goal_radius_m,
            body,
            body_radius_m,
            body_front_m,
            start,
            end: last,
        })
    }

    /// A world point in image pixels.
    fn px(&self, p: [f64; 2]) -> (f32, f32) {
        let (x, y) = self.view.project(p[0], p[1]);
        ((self.origin.0 + x) as f32, (self.origin.1 + y) as f32)
    }

    /// The plot area in image pixels: left, top, right, bottom.
    fn area(&self) -> (f32, f32, f32, f32) {
        let (l, t) = (self.origin.0 as f32, self.origin.1 as f32);
        (l, t, l + self.view.w_px as f32, t + self.view.h_px as f32)
    }

    fn draw(&self) -> Result<Canvas, PlotError> {
        let mut c = Canvas::new(self.width, self.height, WHITE).ok_or(PlotError::Image {
            width: self.width,
            height: self.height,
        })?;
        let (l, t, r, b) = self.area();
        c.set_clip_rect(l, t, r - l, b - t);
        self.draw_grid(&mut c);
        self.draw_obstacles(&mut c);
        self.draw_goal_marker(&mut c);
        self.draw_paths(&mut c);
        if let Some(start) = self.start {
            self.draw_robot(&mut c, start, None);
        }
        if let Some(end) = self.end {
            self.draw_robot(&mut c, end, Some(outcome_color(self.result.outcome)));
        }
        self.draw_goal_label(&mut c);
        if let Some(start) = self.start {
            let reach = (self.body_radius_m * self.view.ppm) as f32 + 8.0;
            self.place_label(
                &mut c,
                self.px([start.x, start.y]),
                reach,
                "start",
                rgb(50, 50, 50),
            );
        }
        if self.end.is_none() {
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
        for (x0, y0, x1, y1) in [
            (l, t, r, t),
            (l, b - 1.0, r, b - 1.0),
            (l, t, l, b),
            (r - 1.0, t, r - 1.0, b),
        ] {
            c.hairline(x0, y0, x1, y1, FRAME, false);
        }
        self.draw_title(&mut c);
        self.draw_legend(&mut c);
        Ok(c)
    }

    fn draw_title(&self, c: &mut Canvas) {
        for (i, line) in self.title.iter().enumerate() {
            c.text(
                EDGE as f32,
                (EDGE + i as u32 * TITLE_LINE) as f32,
                line,
                TEXT,
                INK,
            );
        }
    }

    fn draw_grid(&self, c: &mut Canvas) {
        let grid = Grid::for_view(&self.view);
        let w = self.view.world;
        let (l, t, r, b) = self.area();
        let xs: Vec<(i64, f32)> = grid
            .lines(w.x0, w.x1)
            .map(|k| (k, self.px([k as f64 * grid.minor, 0.0]).0))
            .filter(|&(_, x)| x >= l && x < r)
            .collect();
        let ys: Vec<(i64, f32)> = grid
            .lines(w.y0, w.y1)
            .rev()
            .map(|k| (k, self.px([0.0, k as f64 * grid.minor]).1))
            .filter(|&(_, y)| y >= t && y < b)
            .collect();
        // Minor lines first, major lines over them.
        for major in [false, true] {
            let color = if major { GRID_MAJOR } else { GRID_MINOR };
            for &(_, x) in xs.iter().filter(|(k, _)| (k.rem_euclid(5) == 0) == major) {
                c.hairline(x, t, x, b, color, true);
            }
            for &(_, y) in ys.iter().filter(|(k, _)| (k.rem_euclid(5) == 0) == major) {
                c.hairline(l, y, r, y, color, true);
            }
        }
        // Ticks and labels at the major lines, skipping any that would overlap.
        let mut next_free = f32::NEG_INFINITY;
        for &(k, x) in xs
            .iter()
            .filter(|(k, _)| k.rem_euclid(grid.label_every) == 0)
        {
            c.hairline(x, b, x, b + 5.0, FRAME, false);
            let label = grid.label(k);
            let lw = text_width(&label, TEXT);
            let lx = (x - 0.5 * lw).max(0.0);
            if lx >= next_free && lx + lw <= self.width as f32 {
                c.text(lx, b + 10.0, &label, TEXT, AXIS_TEXT);
                next_free = lx + lw + 10.0;
            }
        }
        let mut next_free = f32::NEG_INFINITY;
        for &(k, y) in ys
            .iter()
            .filter(|(k, _)| k.rem_euclid(grid.label_every) == 0)
        {
            c.hairline(l - 5.0, y, l, y, FRAME, false);
            let label = truncate(&grid.label(k), 4);
            let lw = text_width(&label, TEXT);
            let ly = y - 0.5 * TEXT_H + 1.0;
            if ly >= next_free {
                c.text(l - 9.0 - lw, ly, &label, TEXT, AXIS_TEXT);
                next_free = ly + TEXT_H + 4.0;
            }
        }
    }

    /// A world polygon (clipped to the view) as an image-space path.
    fn polygon_path(&self, points: &[[f64; 2]]) -> Option<tiny_skia::Path> {
        let clipped = clip_polygon(points, &self.view.clip_box(CLIP_PAD_PX));
        if clipped.len() < 3 {
            return None;
        }
        let px: Vec<(f32, f32)> = clipped.iter().map(|&p| self.px(p)).collect();
        poly_path(&px, true)
    }

    fn draw_obstacles(&self, c: &mut Canvas) {
        let clip = self.view.clip_box(CLIP_PAD_PX);
        let edge = stroke(1.2, None);
        for o in &self.map.obstacles {
            let b = obstacle_bounds(o);
            if b.intersect(&clip).is_empty() {
                continue;
            }
            let path = match o {
                Obstacle::Circle { center, radius } if clip.contains(&b) => {
                    let (x, y) = self.px(*center);
                    circle_path(x, y, (radius * self.view.ppm) as f32)
                }
                _ => {
                    // Enough corners that a clipped circle's edge strays under half a pixel.
                    let segments = match o {
                        Obstacle::Circle { radius, .. } => {
                            let r_px = (radius * self.view.ppm).abs().max(1.0);
                            let n =
                                core::f64::consts::PI / (1.0 - 0.5 / r_px).clamp(-1.0, 1.0).acos();
                            if n.is_finite() {
                                n.ceil().clamp(64.0, 8192.0) as usize
                            } else {
                                8192
                            }
                        }
                        _ => 0,
                    };
                    let outline = o.outline(segments);
                    if outline.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
                        self.polygon_path(&outline)
                    } else {
                        None
                    }
                }
            };
            if let Some(path) = path {
                c.fill(&path, OBSTACLE_FILL, true);
                c.stroke(&path, OBSTACLE_EDGE, &edge, true);
            }
        }
    }

    /// The ring around the goal (px): large enough to see at any scale.
    fn goal_ring_px(&self) -> f32 {
        ((self.goal_radius_m * self.view.ppm) as f32 + 5.0).max(11.0)
    }

    fn draw_goal_marker(&self, c: &mut Canvas) {
        let (x, y) = self.px(self.map.goal);
        if let Some(disc) = circle_path(x, y, (self.goal_radius_m * self.view.ppm) as f32) {
            c.fill(&disc, with_alpha(GOAL, 150), true);
            c.stroke(&disc, with_alpha(GOAL, 255), &stroke(1.0, None), true);
        }
        let ring = self.goal_ring_px();
        if let Some(path) = circle_path(x, y, ring) {
            c.stroke(&path, with_alpha(GOAL, 255), &stroke(2.0, None), true);
        }
        // Four short ticks outside the ring, like a sight.
        let mut pb = tiny_skia::PathBuilder::new();
        for (dx, dy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            pb.move_to(x + dx * (ring + 2.0), y + dy * (ring + 2.0));
            pb.line_to(x + dx * (ring + 7.0), y + dy * (ring + 7.0));
        }
        if let Some(path) = pb.finish() {
            c.stroke(&path, with_alpha(GOAL, 255), &stroke(2.0, None), true);
        }
    }

    /// Labels the goal beside its ring.
    fn draw_goal_label(&self, c: &mut Canvas) {
        let reach = self
            .goal_ring_px()
            .max((self.body_radius_m * self.view.ppm) as f32)
            + 8.0;
        self.place_label(c, self.px(self.map.goal), reach, "goal", rgb(20, 110, 20));
    }

    /// Writes `label` at `reach` px from `anchor` (px), on whichever side
    /// covers the least of what is already drawn (obstacles, the path, the
    /// robot, other labels), kept inside the plot area.
    fn place_label(
        &self,
        c: &mut Canvas,
        anchor: (f32, f32),
        reach: f32,
        label: &str,
        color: Rgba,
    ) {
        let (x, y) = anchor;
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let (l, t, r, b) = self.area();
        let (w, h) = (text_width(label, TEXT), TEXT_H);
        let d = reach * core::f32::consts::FRAC_1_SQRT_2;
        // Top-left corners: right, upper right, upper left, left, lower left, lower right.
        let candidates = [
            (x + reach, y - 0.5 * h),
            (x + d, y - d - h),
            (x - d - w, y - d - h),
            (x - reach - w, y - 0.5 * h),
            (x - d - w, y + d),
            (x + d, y + d),
        ];
        let pad = 3.0;
        let best = candidates
            .iter()
            .map(|&(lx, ly)| {
                let lx = lx.clamp(l + pad + 2.0, (r - pad - 2.0 - w).max(l + pad + 2.0));
                let ly = ly.clamp(t + pad + 2.0, (b - pad - 2.0 - h).max(t + pad + 2.0));
                (
                    lx,
                    ly,
                    c.ink_in(lx - pad, ly - pad, w + 2.0 * pad, h + 2.0 * pad),
                )
            })
            .min_by_key(|&(_, _, ink)| ink);
        if let Some((lx, ly, _)) = best {
            c.text_boxed((lx, ly), label, TEXT, color, [255, 255, 255, 210], pad);
        }
    }

    fn draw_paths(&self, c: &mut Canvas) {
        let samples = &self.result.samples;
        let clip = self.view.clip_box(CLIP_PAD_PX);
        let mut truth = Polylines::new(clip);
        let mut estimate = Polylines::new(clip);
        for pair in samples.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            truth.push(a.state, [a.pose.x, a.pose.y], [b.pose.x, b.pose.y]);
            estimate.push(
                (),
                [a.estimated.x, a.estimated.y],
                [b.estimated.x, b.estimated.y],
            );
        }
        let thick = stroke(PATH_WIDTH, None);
        for (state, points) in &truth.runs {
            let px: Vec<(f32, f32)> = points.iter().map(|&p| self.px(p)).collect();
            if let Some(path) = poly_path(&px, false) {
                c.stroke(&path, with_alpha(state_color(*state), 255), &thick, true);
            }
        }
        let dashed = stroke(ESTIMATE_WIDTH, Some(ESTIMATE_DASH));
        for (_, points) in &estimate.runs {
            let px: Vec<(f32, f32)> = points.iter().map(|&p| self.px(p)).collect();
            if let Some(path) = poly_path(&px, false) {
                c.stroke(&path, ESTIMATE, &dashed, true);
            }
        }
    }

    /// The robot at `pose`: hollow when `fill` is `None`, else filled
    /// (translucent) and outlined in that colour; with a heading tick.
    fn draw_robot(&self, c: &mut Canvas, pose: Pose, fill: Option<[u8; 3]>) {
        let (s, co) = pose.theta.sin_cos();
        let world: Vec<[f64; 2]> = self
            .body
            .iter()
            .map(|p| [pose.x + co * p[0] - s * p[1], pose.y + s * p[0] + co * p[1]])
            .collect();
        if let Some(path) = self.polygon_path(&world) {
            match fill {
                Some(color) => {
                    c.fill(&path, with_alpha(color, 110), true);
                    c.stroke(&path, with_alpha(color, 255), &stroke(1.8, None), true);
                }
                None => c.stroke(&path, rgb(50, 50, 50), &stroke(1.6, None), true),
            }
        }
        let tip = [
            pose.x + co * self.body_front_m,
            pose.y + s * self.body_front_m,
        ];
        if let Some((a, b, _, _)) =
            view::clip_segment([pose.x, pose.y], tip, &self.view.clip_box(CLIP_PAD_PX))
        {
            if let Some(path) = poly_path(&[self.px(a), self.px(b)], false) {
                c.stroke(&path, INK, &stroke(2.0, None), true);
            }
        }
    }

    fn draw_legend(&self, c: &mut Canvas) {
        let (_, t, r, _) = self.area();
        let (x, y) = (r + GAP as f32, t);
        let h = legend_height();
        let w = PANEL_W as f32;
        c.rect(x, y, w, h, rgb(250, 250, 250), false);
        for (x0, y0, x1, y1) in [
            (x, y, x + w, y),
            (x, y + h - 1.0, x + w, y + h - 1.0),
            (x, y, x, y + h),
            (x + w - 1.0, y, x + w - 1.0, y + h),
        ] {
            c.hairline(x0, y0, x1, y1, rgb(180, 180, 180), false);
        }
        let icon_x = x + 14.0;
        let text_x = icon_x + 46.0;
        let mut cy = y + 12.0 + 0.5 * ROW;
        let label = |c: &mut Canvas, cy: f32, text: &str, color: Rgba| {
            c.text(text_x, cy - 0.5 * TEXT_H + 1.0, text, TEXT, color);
        };
        let line = |c: &mut Canvas, cy: f32, color: Rgba, st: &tiny_skia::Stroke| {
            if let Some(p) = poly_path(&[(icon_x + 2.0, cy), (icon_x + 34.0, cy)], false) {
                c.stroke(&p, color, st, false);
            }
        };
        let drives: Vec<State> = self
            .result
            .samples
            .windows(2)
            .filter(|w| finite_pose(&w[0].pose) && finite_pose(&w[1].pose))
            .map(|w| w[0].state)
            .collect();
        let faint = rgb(165, 165, 165);
        for state in State::ALL {
            let seen = drives.contains(&state);
            line(
                c,
                cy,
                with_alpha(state_color(state), 255),
                &stroke(4.0, None),
            );
            label(c, cy, state.name(), if seen { INK } else { faint });
            cy += ROW;
        }
        line(
            c,
            cy,
            ESTIMATE,
            &stroke(ESTIMATE_WIDTH, Some(ESTIMATE_DASH)),
        );
        label(
            c,
            cy,
            "odometry",
            if drives.is_empty() { faint } else { INK },
        );
        cy += ROW;
        self.legend_robot(c, icon_x + 18.0, cy, None);
        label(c, cy, "start", INK);
        cy += ROW;
        let outcome = self.result.outcome;
        self.legend_robot(c, icon_x + 18.0, cy, Some(outcome_color(outcome)));
        label(
            c,
            cy,
            &format!("end: {}", outcome.name()),
            if self.end.is_some() { INK } else { faint },
        );
        cy += ROW;
        if let Some(p) = circle_path(icon_x + 18.0, cy, 4.0) {
            c.fill(&p, with_alpha(GOAL, 200), false);
        }
        if let Some(p) = circle_path(icon_x + 18.0, cy, 9.0) {
            c.stroke(&p, with_alpha(GOAL, 255), &stroke(2.0, None), false);
        }
        label(c, cy, "goal", INK);
        cy += ROW;
        if let Some(rect) = tiny_skia::Rect::from_xywh(icon_x + 6.0, cy - 8.0, 24.0, 16.0) {
            let p = tiny_skia::PathBuilder::from_rect(rect);
            c.fill(&p, OBSTACLE_FILL, false);
            c.stroke(&p, OBSTACLE_EDGE, &stroke(1.2, None), false);
        }
        label(c, cy, "obstacle", INK);
        cy += ROW;
        // The scale bar.
        let by = cy + 6.0;
        if let Some((len_m, text)) = scale_bar(self.view.ppm, 160.0) {
            let len = (len_m * self.view.ppm) as f32;
            c.rect(icon_x + 2.0, by - 2.0, len, 4.0, INK, false);
            c.rect(icon_x + 2.0, by - 7.0, 2.0, 14.0, INK, false);
            c.rect(icon_x + 2.0 + len - 2.0, by - 7.0, 2.0, 14.0, INK, false);
            c.text(
                icon_x + len + 14.0,
                by - 0.5 * TEXT_H + 1.0,
                &text,
                TEXT,
                INK,
            );
        }
    }

    /// A small robot icon centred on `(x, y)` (px), heading right.
    fn legend_robot(&self, c: &mut Canvas, x: f32, y: f32, fill: Option<[u8; 3]>) {
        let k = 10.5 / self.body_radius_m;
        let pts: Vec<(f32, f32)> = self
            .body
            .iter()
            .map(|p| (x + (p[0] * k) as f32, y - (p[1] * k) as f32))
            .collect();
        if let Some(path) = poly_path(&pts, true) {
            match fill {
                Some(color) => {
                    c.fill(&path, with_alpha(color, 110), false);
                    c.stroke(&path, with_alpha(color, 255), &stroke(1.6, None), false);
                }
                None => c.stroke(&path, rgb(50, 50, 50), &stroke(1.4, None), false),
            }
        }
        if let Some(p) = poly_path(&[(x, y), (x + (self.body_front_m * k) as f32, y)], false) {
            c.stroke(&p, INK, &stroke(2.0, None), false);
        }
    }
}

/// The legend panel's height (px): ten rows, the scale bar and padding.
fn legend_height() -> f32 {
    12.0 + 10.0 * ROW + 26.0 + 12.0
}

/// The robot's body for drawing and its radius (m); a 5 cm disc when the
/// body is not a usable polygon.
fn robot_outline(body: &[[f64; 2]]) -> (Vec<[f64; 2]>, f64) {
    let radius = body.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
    let usable = body.len() >= 3
        && body.iter().all(|p| p[0].is_finite() && p[1].is_finite())
        && radius.is_finite()
        && radius > 1e-6
        && radius < 1e3;
    if usable {
        (body.to_vec(), radius)
    } else {
        let r = 0.05;
        let disc = (0..24)
            .map(|k| {
                let a = k as f64 * core::f64::consts::TAU / 24.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        (disc, r)
    }
}

/// An obstacle's bounding box (empty when its numbers are not finite).
fn obstacle_bounds(o: &Obstacle) -> Bounds {
    match o {
        Obstacle::Circle { center, radius } => {
            let mut b = Bounds::EMPTY;
            b.add_disc(center[0], center[1], *radius);
            b
        }
        _ => {
            let outline = o.outline(4);
            if outline.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
                bounds_of(&outline)
            } else {
                Bounds::EMPTY
            }
        }
    }
}

/// The title, on one line when it fits in `max_chars`, else the map's name
/// and the run's numbers on two (each cut to fit).
fn title_lines(map: &Map, result: &RunResult, max_chars: usize) -> Vec<String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{run, RunOptions, Sample};

    fn maze_run() -> (Map, RobotDescription, RunResult) {
        let map = Map::load("maps/maze.toml").unwrap();
        let robot = RobotDescription::khepera_iii();
        let result = run(&map, &robot, RunOptions::default()).unwrap();
        (map, robot, result)
    }

    fn decode(png: &[u8]) -> image::RgbaImage {
        image::load_from_memory(png).unwrap().to_rgba8()
    }

    fn has_color(img: &image::RgbaImage, c: [u8; 3]) -> bool {
        img.pixels().any(|p| p.0[..3] == c)
    }

    #[test]
    fn a_run_renders_as_a_png_with_its_path() {
        let (map, robot, result) = maze_run();
        let png = render_run_png(&map, &robot, &result).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let img = decode(&png);
        let plot = Plot::new(&map, &robot, &result).unwrap();
        assert_eq!((img.width(), img.height()), (plot.width, plot.height));
        assert!(img.width().max(img.height()) >= 1000 && img.width().max(img.height()) <= 1300);
        let states: Vec<State> = result.samples.iter().map(|s| s.state).collect();
        for state in [
            State::GoToGoal,
            State::SlideLeft,
            State::SlideRight,
            State::AvoidObstacles,
        ] {
            if states[..states.len() - 1].contains(&state) {
                assert!(
                    has_color(&img, state_color(state)),
                    "{state} path colour missing"
                );
            }
        }
        assert!(has_color(&img, state_color(State::GoToGoal)));
        assert!(has_color(&img, [255, 255, 255]));
        assert!(has_color(
            &img,
            [OBSTACLE_FILL[0], OBSTACLE_FILL[1], OBSTACLE_FILL[2]]
        ));
    }

    #[test]
    fn the_same_run_gives_the_same_bytes() {
        let (map, robot, result) = maze_run();
        let a = render_run_png(&map, &robot, &result).unwrap();
        let b = render_run_png(&map, &robot, &result.clone()).unwrap();
        assert_eq!(a, b);
    }

    /// A run on `map` with no samples, built from a real (short) run so
    /// that it keeps up with the fields `RunResult` grows.
    fn empty_result(map: &Map) -> RunResult {
        let cake = Map::load("maps/cake.toml").unwrap();
        let options = RunOptions {
            dt_s: 0.05,
            max_time_s: 0.1,
        };
        let mut r = run(&cake, &RobotDescription::khepera_iii(), options).unwrap();
        r.map_name = map.display_name().to_string();
        r.outcome = Outcome::Timeout;
        r.samples.clear();
        r
    }

    /// A sample at `pose` (a real sample's other fields).
    fn sample(step: u64, pose: Pose) -> Sample {
        let cake = Map::load("maps/cake.toml").unwrap();
        let options = RunOptions {
            dt_s: 0.05,
            max_time_s: 0.05,
        };
        let r = run(&cake, &RobotDescription::khepera_iii(), options).unwrap();
        Sample {
            step,
            pose,
            estimated: pose,
            state: State::GoToGoal,
            ..r.samples[0].clone()
        }
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let robot = RobotDescription::khepera_iii();
        let bare = Map {
            name: None,
            start: [0.0, 0.0, 0.0],
            goal: [0.0, 0.0],
            obstacles: Vec::new(),
        };
        // No samples, start on the goal, no obstacles.
        let png = render_run_png(&bare, &robot, &empty_result(&bare)).unwrap();
        decode(&png);

        // NaN and infinite poses in the middle of a path.
        let mut result = empty_result(&bare);
        result.samples = vec![
            sample(0, Pose::new(0.0, 0.0, 0.0)),
            sample(1, Pose::new(0.1, 0.0, f64::NAN)),
            sample(2, Pose::new(f64::NAN, 0.0, 0.0)),
            sample(3, Pose::new(f64::INFINITY, 1.0, 0.0)),
            sample(4, Pose::new(0.3, 0.1, 0.2)),
            sample(5, Pose::new(0.4, 0.1, 0.2)),
        ];
        result.samples[4].estimated = Pose::new(f64::NAN, f64::NEG_INFINITY, 0.0);
        decode(&render_run_png(&bare, &robot, &result).unwrap());

        // Everything non-finite: nothing to frame.
        let mut lost = bare.clone();
        lost.start = [f64::NAN; 3];
        lost.goal = [f64::NAN; 2];
        let mut r = empty_result(&lost);
        r.samples = vec![sample(0, Pose::new(f64::NAN, f64::NAN, f64::NAN))];
        assert!(matches!(
            render_run_png(&lost, &robot, &r),
            Err(PlotError::NothingToPlot)
        ));

        // Obstacles far away, huge and non-finite; an odometry estimate gone astray.
        let mut far = bare.clone();
        far.goal = [1.0, 0.5];
        far.obstacles = vec![
            Obstacle::Rectangle {
                center: [1000.0, 0.0],
                size: [1.0, 1.0],
                theta: 0.0,
            },
            Obstacle::Circle {
                center: [0.0, 2000.0],
                radius: 1999.0,
            },
            Obstacle::Circle {
                center: [0.5, -0.5],
                radius: 0.2,
            },
            Obstacle::Rectangle {
                center: [0.0, -1e300],
                size: [1e300, 1e300],
                theta: 0.3,
            },
            Obstacle::Polygon {
                points: vec![[f64::NAN, 0.0], [1.0, 1.0], [0.0, 1.0]],
            },
            Obstacle::Polygon {
                points: vec![[0.0, 0.0]],
            },
            Obstacle::Circle {
                center: [0.0, 0.0],
                radius: f64::INFINITY,
            },
        ];
        let mut r = empty_result(&far);
        r.samples = (0..20)
            .map(|k| sample(k, Pose::new(0.05 * k as f64, 0.0, 0.0)))
            .collect();
        r.samples[10].estimated = Pose::new(5e6, -3e7, 1.0);
        let img = decode(&render_run_png(&far, &robot, &r).unwrap());
        assert!(img.width().max(img.height()) <= 1300);
        assert!(has_color(&img, state_color(State::GoToGoal)));

        // A robot without a usable body; huge but finite coordinates.
        let mut blob = robot.clone();
        blob.body = vec![[f64::NAN, 1.0]];
        let mut huge = bare.clone();
        huge.goal = [1e300, -1e300];
        let _ = render_run_png(&huge, &blob, &empty_result(&huge));
        huge.goal = [f64::MAX, f64::MAX];
        huge.start = [-f64::MAX, -f64::MAX, 0.0];
        let _ = render_run_png(&huge, &blob, &empty_result(&huge));
        let _ = render_run_png(&bare, &blob, &result);
    }

    #[test]
    fn long_names_wrap_and_truncate() {
        let (mut map, robot, mut result) = maze_run();
        result.map_name =
            "a very long map name \u{2014} with a dash that no font has, and more and more".into();
        map.name = Some(result.map_name.clone());
        let lines = title_lines(&map, &result, 40);
        assert_eq!(lines.len(), 2);
        assert!(lines
            .iter()
            .all(|l| l.chars().count() <= 40 && l.is_ascii()));
        decode(&render_run_png(&map, &robot, &result).unwrap());
    }

    /// Writes the plots of the shipped maps to the temporary directory, to look at.
    #[test]
    #[ignore]
    fn write_example_plots() {
        let robot = RobotDescription::khepera_iii();
        for name in ["maze", "seed_0000", "box", "bread", "cake", "escape"] {
            let map = Map::load(format!("maps/{name}.toml")).unwrap();
            let result = run(&map, &robot, RunOptions::default()).unwrap();
            let png = render_run_png(&map, &robot, &result).unwrap();
            std::fs::write(std::env::temp_dir().join(format!("plot_{name}.png")), png).unwrap();
        }
    }
}
