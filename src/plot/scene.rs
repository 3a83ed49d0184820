//! Drawing shared by the still plot and the animation: the world-to-pixel
//! projection, obstacles, goals, the robot's body, its IR rays, heading
//! arrows, and picking samples by robot and by time.

use super::view::{self, bounds_of, clip_polygon, Bounds, Grid, View};
use crate::draw::canvas::{circle_path, poly_path, rgb, stroke, Canvas, Rgba, Stroke};
use crate::geometry::Pose;
use crate::hal::RobotDescription;
use crate::obstacle::Obstacle;
use crate::sim::Sample;
use nalgebra::Vector2;

/// How far beyond the plot area geometry is kept before the clip mask (px).
pub(crate) const CLIP_PAD_PX: f64 = 8.0;

/// An IR ray that sees something: solid red.
pub(crate) const RAY_HIT: Rgba = rgb(228, 26, 28);
/// An IR ray that sees nothing: faint.
pub(crate) const RAY_MISS: Rgba = rgb(246, 176, 176);

/// A view placed in an image: world metres to image pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Proj {
    /// Which part of the world, at what scale.
    pub view: View,
    /// The plot area's top-left corner in the image (px).
    pub origin: (f64, f64),
}

impl Proj {
    /// A world point in image pixels.
    pub fn px(&self, p: [f64; 2]) -> (f32, f32) {
        let (x, y) = self.view.project(p[0], p[1]);
        ((self.origin.0 + x) as f32, (self.origin.1 + y) as f32)
    }

    /// Pixels per metre.
    pub fn ppm(&self) -> f64 {
        self.view.ppm
    }

    /// The plot area in image pixels: left, top, right, bottom.
    pub fn area(&self) -> (f32, f32, f32, f32) {
        let (l, t) = (self.origin.0 as f32, self.origin.1 as f32);
        (l, t, l + self.view.w_px as f32, t + self.view.h_px as f32)
    }

    /// The world box geometry is clipped to before drawing.
    pub fn clip_box(&self) -> Bounds {
        self.view.clip_box(CLIP_PAD_PX)
    }

    /// A world polygon (clipped to the view) as an image-space path.
    pub fn polygon_path(&self, points: &[[f64; 2]]) -> Option<tiny_skia::Path> {
        let clipped = clip_polygon(points, &self.clip_box());
        if clipped.len() < 3 {
            return None;
        }
        let px: Vec<(f32, f32)> = clipped.iter().map(|&p| self.px(p)).collect();
        poly_path(&px, true)
    }

    /// The world segment `a`-`b`, clipped to the view, in image pixels.
    pub fn segment(&self, a: [f64; 2], b: [f64; 2]) -> Option<((f32, f32), (f32, f32))> {
        if !(a.iter().chain(&b).all(|v| v.is_finite())) {
            return None;
        }
        let (a, b, _, _) = view::clip_segment(a, b, &self.clip_box())?;
        Some((self.px(a), self.px(b)))
    }

    /// Whether a world point lies within the clip box.
    pub fn sees(&self, p: [f64; 2]) -> bool {
        let b = self.clip_box();
        p[0] >= b.x0 && p[0] <= b.x1 && p[1] >= b.y0 && p[1] <= b.y1
    }
}

/// The robot's outline for drawing.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// The outline (robot frame, m): the body, or a disc when the body is unusable.
    pub outline: Vec<[f64; 2]>,
    /// The farthest outline point from the centre (m).
    pub radius_m: f64,
    /// How far the body reaches forward (m), for the heading tick.
    pub front_m: f64,
}

impl Body {
    /// The body of `robot`; a 5 cm disc when its polygon is not usable.
    pub fn of(robot: &RobotDescription) -> Body {
        let body = &robot.body;
        let radius = body.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
        let usable = body.len() >= 3
            && body.iter().all(|p| p[0].is_finite() && p[1].is_finite())
            && radius.is_finite()
            && radius > 1e-6
            && radius < 1e3;
        let (outline, radius_m) = if usable {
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
        };
        let front_m = outline
            .iter()
            .map(|p| p[0])
            .fold(0.0, f64::max)
            .max(0.5 * radius_m);
        Body {
            outline,
            radius_m,
            front_m,
        }
    }

    /// The outline at `pose` (world frame).
    pub fn at(&self, pose: &Pose) -> Vec<[f64; 2]> {
        self.outline.iter().map(|&p| to_world(pose, p)).collect()
    }
}

/// A robot-frame point in the world frame.
pub(crate) fn to_world(pose: &Pose, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = pose.theta.sin_cos();
    [pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1]]
}

/// A robot-frame direction in the world frame.
pub(crate) fn rotate(pose: &Pose, v: Vector2<f64>) -> [f64; 2] {
    let (s, c) = pose.theta.sin_cos();
    [c * v.x - s * v.y, s * v.x + c * v.y]
}

/// Whether every coordinate of a pose is finite.
pub(crate) fn finite_pose(p: &Pose) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.theta.is_finite()
}

/// An obstacle's bounding box (empty when its numbers are not finite).
pub(crate) fn obstacle_bounds(o: &Obstacle) -> Bounds {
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

/// The paths of `paths` with points in them: the oracle's shortest paths
/// a picture draws (a robot without one has an empty path).
pub(crate) fn drawn_paths(paths: &[Vec<[f64; 2]>]) -> Vec<&[[f64; 2]]> {
    paths
        .iter()
        .filter(|p| !p.is_empty())
        .map(|p| p.as_slice())
        .collect()
}

/// Each of `paths` (world frame) as one polyline, stroked in `color`.
pub(crate) fn draw_polylines(
    c: &mut Canvas,
    proj: &Proj,
    paths: &[&[[f64; 2]]],
    color: Rgba,
    st: &Stroke,
    anti_alias: bool,
) {
    for path in paths {
        let px: Vec<(f32, f32)> = path.iter().map(|&p| proj.px(p)).collect();
        if let Some(line) = poly_path(&px, false) {
            c.stroke(&line, color, st, anti_alias);
        }
    }
}

/// The grid lines (no labels): minor ones every 0.2 m, major ones every metre
/// (or coarser in large views). Returns the grid and the visible lines
/// `(index, pixel)` along x and y, for labels.
#[allow(clippy::type_complexity)]
pub(crate) fn draw_grid_lines(
    c: &mut Canvas,
    proj: &Proj,
    minor: Rgba,
    major: Rgba,
) -> (Grid, Vec<(i64, f32)>, Vec<(i64, f32)>) {
    let grid = Grid::for_view(&proj.view);
    let w = proj.view.world;
    let (l, t, r, b) = proj.area();
    let xs: Vec<(i64, f32)> = grid
        .lines(w.x0, w.x1)
        .map(|k| (k, proj.px([k as f64 * grid.minor, 0.0]).0))
        .filter(|&(_, x)| x >= l && x < r)
        .collect();
    let ys: Vec<(i64, f32)> = grid
        .lines(w.y0, w.y1)
        .rev()
        .map(|k| (k, proj.px([0.0, k as f64 * grid.minor]).1))
        .filter(|&(_, y)| y >= t && y < b)
        .collect();
    // Minor lines first, major lines over them.
    for is_major in [false, true] {
        let color = if is_major { major } else { minor };
        for &(_, x) in xs
            .iter()
            .filter(|(k, _)| (k.rem_euclid(5) == 0) == is_major)
        {
            c.hairline(x, t, x, b, color, true);
        }
        for &(_, y) in ys
            .iter()
            .filter(|(k, _)| (k.rem_euclid(5) == 0) == is_major)
        {
            c.hairline(l, y, r, y, color, true);
        }
    }
    (grid, xs, ys)
}

/// The obstacles that reach into the view, filled and outlined.
pub(crate) fn draw_obstacles(
    c: &mut Canvas,
    proj: &Proj,
    obstacles: &[Obstacle],
    fill: Rgba,
    edge: Rgba,
) {
    let clip = proj.clip_box();
    let edge_stroke = stroke(1.2, None);
    for o in obstacles {
        let b = obstacle_bounds(o);
        if b.intersect(&clip).is_empty() {
            continue;
        }
        let path = match o {
            Obstacle::Circle { center, radius } if clip.contains(&b) => {
                let (x, y) = proj.px(*center);
                circle_path(x, y, (radius * proj.ppm()) as f32)
            }
            _ => {
                // Enough corners that a clipped circle's edge strays under half a pixel.
                let segments = match o {
                    Obstacle::Circle { radius, .. } => {
                        let r_px = (radius * proj.ppm()).abs().max(1.0);
                        let n = core::f64::consts::PI / (1.0 - 0.5 / r_px).clamp(-1.0, 1.0).acos();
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
                    proj.polygon_path(&outline)
                } else {
                    None
                }
            }
        };
        if let Some(path) = path {
            c.fill(&path, fill, true);
            c.stroke(&path, edge, &edge_stroke, true);
        }
    }
}

/// The ring around a goal (px): large enough to see at any scale.
pub(crate) fn goal_ring_px(proj: &Proj, goal_radius_m: f64) -> f32 {
    ((goal_radius_m * proj.ppm()) as f32 + 5.0).max(11.0)
}

/// A goal: a disc of the goal radius inside a ring with four ticks.
/// `disc` fills the disc, `line` draws the rest.
pub(crate) fn draw_goal_marker(
    c: &mut Canvas,
    proj: &Proj,
    goal: [f64; 2],
    goal_radius_m: f64,
    disc: Rgba,
    line: Rgba,
) {
    if !(goal[0].is_finite() && goal[1].is_finite()) {
        return;
    }
    let (x, y) = proj.px(goal);
    if let Some(p) = circle_path(x, y, (goal_radius_m * proj.ppm()) as f32) {
        c.fill(&p, disc, true);
        c.stroke(&p, line, &stroke(1.0, None), true);
    }
    let ring = goal_ring_px(proj, goal_radius_m);
    if let Some(path) = circle_path(x, y, ring) {
        c.stroke(&path, line, &stroke(2.0, None), true);
    }
    // Four short ticks outside the ring, like a sight.
    let mut pb = tiny_skia::PathBuilder::new();
    for (dx, dy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
        pb.move_to(x + dx * (ring + 2.0), y + dy * (ring + 2.0));
        pb.line_to(x + dx * (ring + 7.0), y + dy * (ring + 7.0));
    }
    if let Some(path) = pb.finish() {
        c.stroke(&path, line, &stroke(2.0, None), true);
    }
}

/// How a robot's body is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyStyle {
    /// The fill, if any.
    pub fill: Option<Rgba>,
    /// The outline.
    pub edge: Rgba,
    /// The outline's width (px).
    pub width: f32,
    /// The heading tick's colour.
    pub tick: Rgba,
}

/// The robot's body at `pose`, with a tick from its centre to its nose.
pub(crate) fn draw_body(c: &mut Canvas, proj: &Proj, body: &Body, pose: &Pose, style: BodyStyle) {
    if !finite_pose(pose) {
        return;
    }
    if let Some(path) = proj.polygon_path(&body.at(pose)) {
        if let Some(fill) = style.fill {
            c.fill(&path, fill, true);
        }
        c.stroke(&path, style.edge, &stroke(style.width, None), true);
    }
    let tip = to_world(pose, [body.front_m, 0.0]);
    if let Some((a, b)) = proj.segment([pose.x, pose.y], tip) {
        if let Some(path) = poly_path(&[a, b], false) {
            c.stroke(&path, style.tick, &stroke(2.0, None), true);
        }
    }
}

/// One IR ray as the sensor saw it (world frame): from the sensor, as
/// long as the sensed distance (at most the range), and whether it hit.
pub(crate) fn rays(robot: &RobotDescription, s: &Sample) -> Vec<([f64; 2], [f64; 2], bool)> {
    robot
        .sensors
        .iter()
        .zip(&s.distances_m)
        .filter_map(|(sensor, &d)| {
            let range = sensor.response.max_range_m();
            let hit = sensor.response.detects(d);
            let len = if d.is_finite() { d.min(range) } else { range };
            if !(len.is_finite() && finite_pose(&s.pose)) {
                return None;
            }
            let from = to_world(&s.pose, [sensor.x_m, sensor.y_m]);
            let a = s.pose.theta + sensor.heading_rad;
            let to = [from[0] + len * a.cos(), from[1] + len * a.sin()];
            Some((from, to, hit))
        })
        .collect()
}

/// How rays are drawn: widths of hitting and missing rays (px) and the
/// radius of the dot where a ray hits (px).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RayStyle {
    pub hit_width: f32,
    pub miss_width: f32,
    pub dot_px: f32,
}

/// The robot's IR rays at `s`: misses faint and thin, hits red and solid
/// with a dot where they end.
pub(crate) fn draw_rays(
    c: &mut Canvas,
    proj: &Proj,
    robot: &RobotDescription,
    s: &Sample,
    style: RayStyle,
) {
    let all = rays(robot, s);
    for hit in [false, true] {
        let (color, width) = if hit {
            (RAY_HIT, style.hit_width)
        } else {
            (RAY_MISS, style.miss_width)
        };
        let mut pb = tiny_skia::PathBuilder::new();
        for (from, to, _) in all.iter().filter(|r| r.2 == hit) {
            if let Some((a, b)) = proj.segment(*from, *to) {
                pb.move_to(a.0, a.1);
                pb.line_to(b.0, b.1);
            }
        }
        if let Some(path) = pb.finish() {
            c.stroke(&path, color, &stroke(width, None), true);
        }
    }
    for (_, to, _) in all.iter().filter(|r| r.2) {
        if proj.sees(*to) {
            let (x, y) = proj.px(*to);
            if let Some(p) = circle_path(x, y, style.dot_px) {
                c.fill(&p, RAY_HIT, true);
            }
        }
    }
}

/// An arrow from `from` to `to` (px), `width` px thick, with a filled head.
pub(crate) fn draw_arrow(
    c: &mut Canvas,
    from: (f32, f32),
    to: (f32, f32),
    color: Rgba,
    width: f32,
    clipped: bool,
) {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = dx.hypot(dy);
    if !(len.is_finite() && len > 1.0) {
        return;
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = (3.2 * width + 5.0).min(0.6 * len);
    let half = 0.55 * head;
    let base = (to.0 - ux * head, to.1 - uy * head);
    if let Some(p) = poly_path(&[from, (base.0 + ux, base.1 + uy)], false) {
        c.stroke(&p, color, &stroke(width, None), clipped);
    }
    let tri = [
        to,
        (base.0 - uy * half, base.1 + ux * half),
        (base.0 + uy * half, base.1 - ux * half),
    ];
    if let Some(p) = poly_path(&tri, true) {
        c.fill(&p, color, clipped);
    }
}

/// An arrow of `len_px` from the robot's centre along the robot-frame
/// vector `v` (rotated by the true heading: where the robot steers); nothing
/// for a zero or non-finite vector.
pub(crate) fn draw_heading(
    c: &mut Canvas,
    proj: &Proj,
    pose: &Pose,
    v: Vector2<f64>,
    len_px: f32,
    color: Rgba,
    width: f32,
) {
    let n = v.norm();
    if !(n.is_finite() && n > 1e-12 && finite_pose(pose) && proj.sees([pose.x, pose.y])) {
        return;
    }
    let w = rotate(pose, v / n);
    let from = proj.px([pose.x, pose.y]);
    // +y is up in the world, down in the image.
    let to = (from.0 + len_px * w[0] as f32, from.1 - len_px * w[1] as f32);
    draw_arrow(c, from, to, color, width, true);
}

/// Each robot's samples, in step order (robots without samples get none).
pub(crate) fn by_robot(samples: &[Sample], robots: usize) -> Vec<Vec<&Sample>> {
    let n = samples
        .iter()
        .map(|s| s.robot + 1)
        .max()
        .unwrap_or(0)
        .max(robots);
    let mut out: Vec<Vec<&Sample>> = vec![Vec::new(); n];
    for s in samples {
        out[s.robot].push(s);
    }
    out
}

/// The last sample of `samples` (one robot's, in step order) at or before
/// `t_s`; the last one when `t_s` is beyond them, the first when before.
pub(crate) fn at_time<'a>(samples: &[&'a Sample], t_s: f64) -> Option<&'a Sample> {
    let k = samples.partition_point(|s| s.t_s <= t_s + 1e-9);
    samples.get(k.saturating_sub(1)).copied()
}

/// The last sample of `samples` (one robot's, in step order) at or before `step`.
pub(crate) fn at_step<'a>(samples: &[&'a Sample], step: u64) -> Option<&'a Sample> {
    let k = samples.partition_point(|s| s.step <= step);
    samples.get(k.saturating_sub(1)).copied()
}
