//! The plot's layers: the map, the paths, the robots and the snapshot's
//! invisibles, and the zoomed inset.

use super::super::annotations::draw_annotations;
use super::super::outcome_color;
use super::super::scene::{
    draw_body, draw_goal_marker, draw_grid_lines, draw_obstacles, draw_polylines, draw_rays,
    BodyStyle, Proj, RayStyle,
};
use super::super::sonar;
use super::super::style::{
    with_alpha, GOAL, GRID_MAJOR, GRID_MINOR, INK, OBSTACLE_EDGE, OBSTACLE_FILL,
};
use super::super::view::Polylines;
use super::*;
use crate::brain::state_color;
use crate::draw::canvas::{poly_path, rgb, stroke, Canvas};
use crate::geometry::Pose;

impl Plot<'_> {
    /// Everything in the world: obstacles, goals, paths, the robots at
    /// their starts and ends, and the snapshot (the grid is the caller's).
    pub(super) fn draw_world(&self, c: &mut Canvas, proj: &Proj) {
        draw_obstacles(c, proj, &self.map.obstacles, OBSTACLE_FILL, OBSTACLE_EDGE);
        for &g in &self.goals {
            draw_goal_marker(
                c,
                proj,
                g,
                self.goal_radius_m,
                with_alpha(GOAL, 150),
                with_alpha(GOAL, 255),
            );
        }
        self.draw_shortest(c, proj);
        self.draw_paths(c, proj);
        for (i, track) in self.tracks.iter().enumerate() {
            if let Some(start) = track.start {
                self.draw_robot(c, proj, i, start, None);
            }
        }
        for (i, track) in self.tracks.iter().enumerate() {
            if let Some(end) = track.end {
                self.draw_robot(c, proj, i, end, Some(outcome_color(track.outcome)));
            }
        }
        self.draw_snapshot(c, proj);
    }

    /// The zoomed view of the snapshot, framed, with its magnification.
    pub(super) fn draw_inset(&self, c: &mut Canvas, inset: &Proj) {
        let (l, t, r, b) = inset.area();
        c.set_clip_rect(l, t, r - l, b - t);
        c.rect(l, t, r - l, b - t, WHITE, false);
        draw_grid_lines(c, inset, GRID_MINOR, GRID_MAJOR);
        self.draw_world(c, inset);
        frame_rect(c, (l, t, r, b));
        let zoom = inset.ppm() / self.proj.ppm();
        let text = format!("zoom x{zoom:.1}");
        c.text_boxed(
            (l + 6.0, t + 6.0),
            &text,
            TEXT,
            AXIS_TEXT,
            [255, 255, 255, 220],
            3.0,
        );
    }

    /// The oracle's shortest paths, dashed (under the paths driven).
    fn draw_shortest(&self, c: &mut Canvas, proj: &Proj) {
        let dashed = stroke(SHORTEST_WIDTH, Some(SHORTEST_DASH));
        draw_polylines(c, proj, &self.shortest, SHORTEST, &dashed, true);
    }

    pub(super) fn draw_paths(&self, c: &mut Canvas, proj: &Proj) {
        let clip = proj.clip_box();
        let mut truth = Polylines::new(clip);
        let mut estimate = Polylines::new(clip);
        let nowhere = [f64::NAN; 2];
        for track in &self.tracks {
            for pair in track.samples.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let color = state_color(track.states, a.state);
                truth.push(color, [a.pose.x, a.pose.y], [b.pose.x, b.pose.y]);
                let xy = |e: Option<Pose>| e.map_or(nowhere, |e| [e.x, e.y]);
                estimate.push((), xy(a.estimated), xy(b.estimated));
            }
            // A new robot starts a new polyline.
            truth.push([0; 3], nowhere, nowhere);
            estimate.push((), nowhere, nowhere);
        }
        let thick = stroke(PATH_WIDTH, None);
        for (color, points) in &truth.runs {
            let px: Vec<(f32, f32)> = points.iter().map(|&p| proj.px(p)).collect();
            if let Some(path) = poly_path(&px, false) {
                c.stroke(&path, with_alpha(*color, 255), &thick, true);
            }
        }
        let dashed = stroke(ESTIMATE_WIDTH, Some(ESTIMATE_DASH));
        for (_, points) in &estimate.runs {
            let px: Vec<(f32, f32)> = points.iter().map(|&p| proj.px(p)).collect();
            if let Some(path) = poly_path(&px, false) {
                c.stroke(&path, ESTIMATE, &dashed, true);
            }
        }
    }

    /// Robot `robot` at `pose`: hollow when `fill` is `None`, else filled
    /// (translucent) and outlined in that colour; with a heading tick.
    pub(super) fn draw_robot(
        &self,
        c: &mut Canvas,
        proj: &Proj,
        robot: usize,
        pose: Pose,
        fill: Option<[u8; 3]>,
    ) {
        let style = match fill {
            Some(color) => BodyStyle {
                fill: Some(with_alpha(color, 110)),
                edge: with_alpha(color, 255),
                width: 1.8,
                tick: INK,
            },
            None => BodyStyle {
                fill: None,
                edge: rgb(50, 50, 50),
                width: 1.6,
                tick: INK,
            },
        };
        draw_body(c, proj, self.robots.body(robot), &pose, style);
    }

    /// The length of heading arrows (px).
    pub(super) fn arrow_px(&self, proj: &Proj) -> f32 {
        ((3.0 * self.body.radius_m * proj.ppm()) as f32).clamp(36.0, 110.0)
    }

    /// The invisibles at the snapshot: each robot's IR rays and what its
    /// brain asked to be drawn.
    pub(super) fn draw_snapshot(&self, c: &mut Canvas, proj: &Proj) {
        let Some(snap) = &self.snapshot else {
            return;
        };
        let rays = RayStyle {
            hit_width: 2.2,
            miss_width: 1.2,
            dot_px: 3.2,
        };
        for &(s, last) in &snap.samples {
            if !last {
                let style = BodyStyle {
                    fill: Some(SNAPSHOT_FILL),
                    edge: INK,
                    width: 1.8,
                    tick: INK,
                };
                draw_body(c, proj, self.robots.body(s.robot), &s.pose, style);
            }
            let robot = self.robots.description(s.robot);
            draw_rays(c, proj, robot, s, rays);
            sonar::draw_beams(c, proj, robot, s);
        }
        let len = self.arrow_px(proj);
        for &(s, _) in &snap.samples {
            draw_annotations(c, proj, &s.pose, s.annotations.iter(), len);
        }
    }
}
